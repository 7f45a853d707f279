"""Element-wise scalar helpers of the compiled task rules (one definition each)."""

from __future__ import annotations

from airship_gym.jit import jit


@jit(inline=True)
def clip(value: float, low: float, high: float) -> float:
    """``value`` limited to ``[low, high]`` (``low`` for NaN-free values below it)."""
    return low if value < low else (high if value > high else value)
