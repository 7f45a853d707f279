"""numba compilation of the task functions: one source, compiled once per install.

Every function a compiled step runs is a module-level function decorated with :func:`jit`:
``numba.njit`` with its on-disk cache (``cache=True``) and numpy's float error model
(overflow gives inf, 0/0 NaN, no exception; the envs' divergence tests catch them). The
functions call each other by their module names, as plain Python does, so numba's own
``NUMBA_DISABLE_JIT=1`` runs exactly the same source uncompiled (for debugging; about 50x
slower).

Why the cache is keyed on the whole package. numba's cache checks the source of the *file
that defines* a compiled function, but a compiled step inlines or links its callees from
other files (the reward in :mod:`airship_gym.metrics`, eq (5) in
:mod:`airship_gym.pvtol.dynamics`): an edit there would leave the step's cached machine code
stale. :func:`jit` therefore gives each dispatcher a cache whose source stamp is a content
hash of every ``.py`` file of the package (:func:`package_source_stamp`): any edit of the
package recompiles every cached function once, on its next call. The cache lives where
numba puts it (``NUMBA_CACHE_DIR`` if set, else ``__pycache__`` beside the source, else the
user-wide cache directory).
"""

from __future__ import annotations

import functools
import hashlib
import math
import os
import types
from collections.abc import Callable, Collection, Sequence
from pathlib import Path
from typing import Any, TypeVar

import numba
from numba.core import caching

PACKAGE_ROOT = Path(__file__).resolve().parent

F = TypeVar("F", bound=Callable[..., Any])


@functools.lru_cache(maxsize=1)
def package_source_stamp() -> str:
    """SHA-256 of the relative paths and contents of every ``.py`` file of the package
    (~2 ms); the source stamp of every cached compiled function."""
    digest = hashlib.sha256()
    for path in sorted(PACKAGE_ROOT.rglob("*.py")):
        digest.update(path.relative_to(PACKAGE_ROOT).as_posix().encode())
        digest.update(path.read_bytes())
    return digest.hexdigest()


class _PackageStamp:
    """Locator mixin: the package's source stamp instead of the defining file's."""

    def get_source_stamp(self) -> str:
        return package_source_stamp()


def _locator(name: str) -> type:
    """numba's locator class ``name`` (public since numba 0.61, ``_name`` before)."""
    return getattr(caching, name, None) or getattr(caching, "_" + name)


class _UserProvidedLocator(_PackageStamp, _locator("UserProvidedCacheLocator")):
    pass


class _InTreeLocator(_PackageStamp, _locator("InTreeCacheLocator")):
    pass


class _UserWideLocator(_PackageStamp, _locator("UserWideCacheLocator")):
    pass


class _PackageCacheImpl(caching.CompileResultCacheImpl):
    _locator_classes = [_UserProvidedLocator, _InTreeLocator, _UserWideLocator]  # noqa: RUF012


class PackageFunctionCache(caching.FunctionCache):
    """numba's function cache, invalidated by any edit of the package's sources."""

    _impl_class = _PackageCacheImpl


def jit(func: F | None = None, *, inline: bool = False) -> Any:
    """``numba.njit(cache=True, error_model="numpy")`` with the package-keyed cache.

    ``inline=True``: inlined into compiled callers at numba's IR level (``inline="always"``):
    the per-row functions of a compiled loop, where a call per row costs up to 2x. Usable as
    ``@jit`` or ``@jit(inline=True)``. Under ``NUMBA_DISABLE_JIT=1`` it returns ``func``.
    """
    if func is None:
        return functools.partial(jit, inline=inline)
    dispatcher = numba.njit(
        cache=True, error_model="numpy", inline="always" if inline else "never"
    )(func)
    if isinstance(dispatcher, numba.core.dispatcher.Dispatcher):
        # numba builds its FunctionCache in enable_caching(); the same cache class with
        # the package stamp replaces it before anything is compiled
        dispatcher._cache = PackageFunctionCache(dispatcher.py_func)
    return dispatcher


def python_function(func: Callable) -> Callable:
    """The Python source function of a :func:`jit` function (itself when not compiled):
    to evaluate the same equations on other number types (numpy arrays, CasADi symbols)."""
    return getattr(func, "py_func", func)


def disabled() -> bool:
    """True under ``NUMBA_DISABLE_JIT=1`` (every :func:`jit` function runs as Python)."""
    return bool(numba.config.DISABLE_JIT)


# ------------------------------------------------------------------------------------------
# Legacy compile chain: the glide env's kernels (airship_glide_kernel, glide_rk4) still use it
# until their task module is written like airship_gym.tasks.pvtol (issue 12, in progress).
JIT_ENV_VAR = "AIRSHIP_GYM_JIT"


@functools.lru_cache(maxsize=1)
def _numba() -> Any:
    try:
        import numba
    except ImportError:
        return None
    return numba


def enabled() -> bool:
    """True when kernels are compiled (numba importable and ``AIRSHIP_GYM_JIT`` not ``0``)."""
    return os.environ.get(JIT_ENV_VAR, "1") != "0" and _numba() is not None


def njit(func: Callable, inline: bool = False) -> Any:
    """``numba.njit`` with numpy's float error model (inf/NaN instead of exceptions);
    ``inline``: inlined into compiled callers (numba IR), not called."""
    return _numba().njit(error_model="numpy", inline="always" if inline else "never")(func)


def compile_chain(
    functions: Sequence[Callable], extra: dict[str, Any] | None = None,
    inline: Collection[str] = (),
) -> dict:
    """Compiled copies of ``functions``, callees first: each one's globals see the compiled
    versions of the functions before it (and ``extra``); returns ``{name: dispatcher}``.
    The functions named in ``inline`` are inlined into their compiled callers (a per-row
    step returning ~30 values, called in a loop, runs ~2x faster inlined)."""
    table: dict[str, Any] = dict(extra or {})
    for f in functions:
        f = python_function(f)
        scope = {**f.__globals__, **table}
        copy = types.FunctionType(f.__code__, scope, f.__name__, f.__defaults__, f.__closure__)
        table[f.__name__] = njit(copy, f.__name__ in inline)
    return table


@functools.lru_cache(maxsize=1)
def scalar_math() -> dict[str, Any]:
    """Compiled ``sin, cos, hypot, atan2, abs`` of floats (the ``math`` functions, libm;
    ``hypot`` is the physics' :func:`~airship_gym.airship.aerodynamics.hypot_float`)."""
    from airship_gym.airship import aerodynamics

    def sin(x: float) -> float:
        return math.sin(x)

    def cos(x: float) -> float:
        return math.cos(x)

    def atan2(y: float, x: float) -> float:
        return math.atan2(y, x)

    def absolute(x: float) -> float:
        return abs(x)

    return {"sin": njit(sin), "cos": njit(cos), "hypot": njit(aerodynamics.hypot_float),
            "atan2": njit(atan2), "abs": njit(absolute)}


@functools.lru_cache(maxsize=1)
def math_ops() -> Any:
    """:class:`~airship_gym.airship.aerodynamics.MathOps` of compiled scalar functions,
    the compiled counterpart of ``FLOAT_MATH``."""
    from airship_gym.airship import aerodynamics

    f = scalar_math()
    return aerodynamics.MathOps(
        f["sin"], f["cos"], f["hypot"], f["atan2"], f["abs"],
        compile_chain([aerodynamics._direction_float])["_direction_float"],
    )


@jit
def _ready(x: float) -> float:
    return x + 1.0


def initialize() -> None:
    """Load one cached function: numba's one-time CPU-target set-up (~0.3-0.5 s per
    process), paid at ``import airship_gym`` instead of at the first env step."""
    _ready(0.0)
