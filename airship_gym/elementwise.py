"""Element-wise scalar functions of the compiled task rules (one definition each).

Some of them pin the rounding of what Python or numpy computes, where numba would round
differently: :func:`power` (the C library's ``pow``, as Python's and numpy's ``**`` on floats;
numba strength-reduces a constant exponent 2 to ``x * x``, which differs from ``pow`` in the
last bit for ~0.1% of ``x``), :func:`fused_multiply_add` (one rounding, as numpy's complex
multiply on CPUs with FMA, :func:`complex_product`) and :func:`norm2` / :func:`norm3` (the
rounding of CPython's ``math.hypot``, which numba's ``math.hypot`` does not have).
"""

from __future__ import annotations

import math
from fractions import Fraction

from llvmlite import ir
from numba.core import cgutils, types
from numba.extending import intrinsic, overload

from airship_gym.jit import jit, python_function


@jit(inline=True)
def clip(value: float, low: float, high: float) -> float:
    """``value`` limited to ``[low, high]`` (``low`` for NaN-free values below it)."""
    return low if value < low else (high if value > high else value)


@jit(inline=True)
def sin(x: float) -> float:
    return math.sin(x)


@jit(inline=True)
def cos(x: float) -> float:
    return math.cos(x)


@jit(inline=True)
def atan2(y: float, x: float) -> float:
    return math.atan2(y, x)


@jit(inline=True)
def absolute(x: float) -> float:
    return abs(x)


@jit(inline=True)
def sqrt(x: float) -> float:
    return math.sqrt(x)


_SPLIT = 134217729.0
"""2**27 + 1: Veltkamp's split of a double into two 26-bit halves."""


@jit(inline=True)
def _split_square(csum: float, x: float, sign: float) -> tuple[float, float, float, float]:
    """``csum + sign * x * x`` as CPython's ``vector_norm`` adds it: ``x`` split into halves
    ``hi + lo``, ``sign * hi * hi`` and ``sign * 2 hi lo`` added with their rounding errors;
    ``(new csum, error of the first sum, error of the second, sign * lo * lo)``."""
    t = x * _SPLIT
    hi = t - (t - x)
    lo = x - hi
    term = sign * hi * hi
    old = csum
    csum += term
    err1 = (old - csum) + term
    term = sign * 2.0 * hi * lo
    old = csum
    csum += term
    err2 = (old - csum) + term
    return csum, err1, err2, sign * lo * lo


@jit(inline=True)
def _vector_norm(values: tuple, largest: float) -> float:
    """CPython 3.10-3.11's ``vector_norm`` (``Modules/mathmodule.c``) of the finite
    magnitudes ``values`` with their maximum ``largest``: the sum of squares scaled by a power
    of two and accumulated with its rounding errors, its square root with one differential
    correction."""
    if largest == 0.0:
        return largest
    _, exponent = math.frexp(largest)
    if exponent < -1023:  # a subnormal maximum: ldexp(1, -exponent) would overflow
        csum, frac1 = 1.0, 0.0
        for v in values:
            x = v / largest
            x = x * x
            old = csum
            csum += x
            frac1 += (old - csum) + x
        return largest * math.sqrt(csum - 1.0 + frac1)
    scale = math.ldexp(1.0, -exponent)
    csum, frac1, frac2, frac3 = 1.0, 0.0, 0.0, 0.0
    for v in values:
        csum, e1, e2, e3 = _split_square(csum, v * scale, 1.0)
        frac1 += e1
        frac2 += e2
        frac3 += e3
    h = math.sqrt(csum - 1.0 + (frac1 + frac2 + frac3))
    csum, e1, e2, e3 = _split_square(csum, h, -1.0)
    frac1 += e1
    frac2 += e2
    # the last term enters as an addition to csum with its error, unlike the loop's lo * lo
    old = csum
    csum += e3
    frac3 += (old - csum) + e3
    x = csum - 1.0 + (frac1 + frac2 + frac3)
    return (h + x / (2.0 * h)) / scale


@jit(inline=True)
def _norm(values: tuple) -> float:
    """``math.hypot(*values)`` of CPython 3.10-3.11, bit for bit (inf before NaN)."""
    largest = 0.0
    nan = False
    for v in values:
        if v > largest:
            largest = v
        nan = nan or v != v
    if math.isinf(largest):
        return largest
    if nan:
        return math.nan
    return _vector_norm(values, largest)


@jit(inline=True)
def norm2(x: float, y: float) -> float:
    """``math.hypot(x, y)`` with CPython 3.10-3.11's rounding (its own algorithm, not the C
    library's ``hypot``), compiled or not."""
    return _norm((abs(x), abs(y)))


@jit(inline=True)
def norm3(x: float, y: float, z: float) -> float:
    """``math.hypot(x, y, z)`` with CPython 3.10-3.11's rounding, compiled or not."""
    return _norm((abs(x), abs(y), abs(z)))


OBS_BOUND = 100.0
"""Every airship observation entry is clipped to [-OBS_BOUND, OBS_BOUND] (O(1) inside the
flight envelope)."""


@jit(inline=True)
def obs_entry(v: float) -> float:
    """One observation entry clipped to [-OBS_BOUND, OBS_BOUND], NaN to 0."""
    return min(max(v, -OBS_BOUND), OBS_BOUND) if v == v else 0.0


def clip_observation(values: list[float]) -> list[float]:
    """:func:`obs_entry` of every entry (``values`` itself when all are inside the bounds)."""
    total = sum(values)  # NaN when any entry is (NaN != NaN)
    if total == total and max(values) <= OBS_BOUND and min(values) >= -OBS_BOUND:
        return values
    return [python_function(obs_entry)(v) for v in values]


def power(x: float, y: float) -> float:
    """``x ** y`` by the C library's ``pow`` (Python's and numpy's ``**`` on floats); compiled,
    a call of the same ``pow`` that LLVM may not rewrite (``x * x`` for ``y = 2``)."""
    return math.pow(x, y)


def fused_multiply_add(x: float, y: float, z: float) -> float:
    """``x * y + z`` rounded once (``math.fma`` of Python 3.13; compiled, ``llvm.fma``)."""
    fma = getattr(math, "fma", None)
    if fma is not None:
        return fma(x, y, z)
    if not (math.isfinite(x) and math.isfinite(y) and math.isfinite(z)):
        return x * y + z  # inf / NaN: no rounding to keep
    exact = Fraction(x) * Fraction(y) + Fraction(z)
    if exact == 0:
        return x * y + z  # exact in floats too, with IEEE's sign of a zero sum
    try:
        return float(exact)  # one rounding
    except OverflowError:
        return x * y + z  # beyond the float range: inf, as the fused operation


@intrinsic
def _libm_pow(typingctx: object, x: types.Type, y: types.Type) -> tuple:
    def codegen(context, builder, signature, args):
        double = ir.DoubleType()
        fn = cgutils.get_or_insert_function(builder.module,
                                            ir.FunctionType(double, [double, double]), "pow")
        fn.attributes.add("nobuiltin")  # a call of pow itself, never simplified
        return builder.call(fn, args)

    return types.float64(types.float64, types.float64), codegen


@intrinsic
def _llvm_fma(typingctx: object, x: types.Type, y: types.Type, z: types.Type) -> tuple:
    def codegen(context, builder, signature, args):
        double = ir.DoubleType()
        fn = builder.module.declare_intrinsic("llvm.fma", [double],
                                              ir.FunctionType(double, [double] * 3))
        return builder.call(fn, args)

    return types.float64(types.float64, types.float64, types.float64), codegen


@overload(power, inline="always")
def _power_compiled(x, y):  # (numba compares the signature with the lambda's)
    return lambda x, y: _libm_pow(x, y)


@overload(fused_multiply_add, inline="always")
def _fused_multiply_add_compiled(x, y, z):
    return lambda x, y, z: _llvm_fma(x, y, z)


@jit(inline=True)
def complex_product(ar: float, ai: float, br: float, bi: float) -> tuple[float, float]:
    """``(ar + j ai) (br + j bi)`` as numpy multiplies complex arrays on CPUs with FMA (its
    AVX2 / AVX-512 loops: ``fmaddsub``), real and imaginary part."""
    return (fused_multiply_add(ar, br, -(ai * bi)), fused_multiply_add(ar, bi, ai * br))
