"""Element-wise scalar functions of the compiled task rules (one definition each)."""

from __future__ import annotations

import math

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
