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
hash of every ``.py`` file of the package (:func:`package_source_stamp`), with numba's own
stamp of the defining file: any edit of the package recompiles every cached function once,
on its next call (an installed package compiles once per install). A function of another
package that uses :func:`jit` (the PVTOL baselines of ``baselines/`` inline each other's
equations across files) is keyed by that package's sources too (:func:`source_stamp` of
its outermost package directory, :func:`top_package`). The cache lives where
numba puts it (``NUMBA_CACHE_DIR`` if set, else ``__pycache__`` beside the source, else the
user-wide cache directory).
"""

from __future__ import annotations

import functools
import hashlib
import types
import warnings
from collections.abc import Callable
from pathlib import Path
from typing import Any, TypeVar

import numba
from numba.core import caching, cgutils
from numba.core import types as nb_types
from numba.extending import intrinsic, overload

PACKAGE_ROOT = Path(__file__).resolve().parent

F = TypeVar("F", bound=Callable[..., Any])


@functools.lru_cache(maxsize=8)
def source_stamp(root: Path) -> str:
    """SHA-256 of the relative paths and contents of every ``.py`` file under ``root``
    (~2 ms for the package)."""
    digest = hashlib.sha256()
    for path in sorted(root.rglob("*.py")):
        digest.update(path.relative_to(root).as_posix().encode())
        digest.update(path.read_bytes())
    return digest.hexdigest()


def package_source_stamp() -> str:
    """:func:`source_stamp` of the package: the source stamp of every cached compiled
    function."""
    return source_stamp(PACKAGE_ROOT)


def top_package(py_file: str | Path) -> Path | None:
    """The outermost package directory (``__init__.py`` in it and in every directory
    between) holding ``py_file``; None for a file outside any package."""
    top = None
    folder = Path(py_file).resolve().parent
    while (folder / "__init__.py").is_file():
        top, folder = folder, folder.parent
    return top


class _PackageStamp:
    """Locator mixin: the package's source stamp with the defining file's (numba's own
    stamp: a function defined outside the package, e.g. a test's env, is keyed by both),
    and for a file of another package that package's :func:`source_stamp`."""

    def get_source_stamp(self) -> tuple[Any, ...]:
        stamp = (super().get_source_stamp(), package_source_stamp())  # type: ignore[misc]
        top = top_package(self._py_file)  # type: ignore[attr-defined]
        if top is not None and top != PACKAGE_ROOT:
            stamp += (source_stamp(top),)
        return stamp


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


def jit(func: F | None = None, *, inline: bool = False, nogil: bool = False) -> Any:
    """``numba.njit(cache=True, error_model="numpy")`` with the package-keyed cache.

    ``inline=True``: inlined into compiled callers at numba's IR level (``inline="always"``):
    the per-row functions of a compiled loop, where a call per row costs up to 2x.
    ``nogil=True``: the compiled call releases the GIL (threads may run it at once). Usable as
    ``@jit`` or ``@jit(inline=True)``. Under ``NUMBA_DISABLE_JIT=1`` it returns ``func``.
    """
    if func is None:
        return functools.partial(jit, inline=inline, nogil=nogil)
    options = {"error_model": "numpy", "inline": "always" if inline else "never"}
    if nogil:
        options["nogil"] = True
    try:
        dispatcher = numba.njit(cache=True, **options)(func)
        if isinstance(dispatcher, numba.core.dispatcher.Dispatcher):
            # numba builds its FunctionCache in enable_caching(); the same cache class with
            # the package stamp replaces it before anything is compiled
            dispatcher._cache = PackageFunctionCache(dispatcher.py_func)
    except RuntimeError:  # no writable cache directory: compiled in every process
        warnings.warn(f"airship_gym.jit: no writable numba cache directory for "
                      f"{func.__qualname__}; set NUMBA_CACHE_DIR", stacklevel=2)
        dispatcher = numba.njit(**options)(func)
    return dispatcher


def borrowed(array: Any) -> Any:
    """``array`` itself, compiled a view of it without an owner (the same data, shape and
    strides; no reference count): what a compiled loop hands its inlined per-row functions.

    numba counts the references of an array on every binding of it, an atomic increment and
    decrement, and inside a loop of inlined functions with branches it cannot prune them: a
    few of them per row cost as much as the row's arithmetic. Only for an array that outlives
    the view (an argument of the compiled caller: its Python caller holds it).
    """
    return array


@intrinsic
def _borrowed_view(typingctx: Any, array: nb_types.Type) -> Any:
    if not isinstance(array, nb_types.Array):
        return None

    def codegen(context, builder, signature, args):
        view = context.make_array(signature.args[0])(context, builder, value=args[0])
        view.meminfo = cgutils.get_null_value(view.meminfo.type)
        view.parent = cgutils.get_null_value(view.parent.type)
        return view._getvalue()

    return array(array), codegen


@overload(borrowed, inline="always")
def _borrowed_compiled(array):
    return lambda array: _borrowed_view(array)


_PYTHON_VERSIONS: dict[int, Callable] = {}


def python_function(func: Callable) -> Callable:
    """A :func:`jit` function as plain Python, the :func:`jit` functions it calls too
    (recursively; itself when not compiled): the same equations evaluated on other number
    types, numpy arrays or symbols (CasADi), through an ``ops`` argument or plain arithmetic.

    Compiled callers inline the physics at numba's IR level; to run it on arrays, a copy of
    its Python function sees the Python copies of its compiled callees (found in its globals,
    no list to keep)."""
    source = getattr(func, "py_func", None)
    if source is None:
        return func
    known = _PYTHON_VERSIONS.get(id(func))
    if known is not None:
        return known
    scope = dict(source.__globals__)
    copy = types.FunctionType(source.__code__, scope, source.__name__, source.__defaults__,
                              source.__closure__)
    copy.__doc__ = source.__doc__
    _PYTHON_VERSIONS[id(func)] = copy
    for name in source.__code__.co_names:
        value = scope.get(name)
        if isinstance(value, numba.core.dispatcher.Dispatcher):
            scope[name] = python_function(value)
    return copy


def disabled() -> bool:
    """True under ``NUMBA_DISABLE_JIT=1`` (every :func:`jit` function runs as Python)."""
    return bool(numba.config.DISABLE_JIT)


@jit
def _ready(x: float) -> float:
    return x + 1.0


def initialize() -> None:
    """Load one cached function: numba's one-time CPU-target set-up (~0.3-0.5 s per
    process), paid at ``import airship_gym`` instead of at the first env step."""
    _ready(0.0)
