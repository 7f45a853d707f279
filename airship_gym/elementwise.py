"""Element-wise scalar functions of the compiled task rules (one definition each)."""

from __future__ import annotations

import math

from airship_gym.jit import jit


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
