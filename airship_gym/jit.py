"""Compiled (numba) runs of the generic float physics: the same source, no transcription.

The physics is written once, generic over Python floats and numpy arrays (the ``ops``
arguments, e.g. :class:`~airship_gym.airship.aerodynamics.MathOps`). :func:`compile_chain`
njit-compiles *copies of the same function objects* (their code objects, with the globals
they call rebound to the compiled callees), so a compiled kernel executes the IEEE
operations of the Python float path in the same order; tests pin the two bitwise.

numba is optional. Compilation is off when it is not installed or when the environment
variable ``AIRSHIP_GYM_JIT=0`` is set (read when a kernel is first looked up; the kernels
are cached per process, so set it before the first env steps). Float errors
follow numpy's model (overflow gives inf, 0/0 NaN, no exception), which the envs' divergence
tests catch like the Python path's exceptions.
"""

from __future__ import annotations

import functools
import math
import os
import types
from collections.abc import Callable, Collection, Sequence
from typing import Any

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
