"""Validation of configuration values: every bad value names its field and allowed range."""

from __future__ import annotations

import math
from collections.abc import Sequence
from typing import Any

EPISODE_OVER = "episode is over (terminated or truncated): call reset()"
"""The RuntimeError message of a step after the episode ended (every env of the package)."""


def check_finite(name: str, value: float) -> float:
    """``value`` as float, or ``ValueError`` if it is not a finite number."""
    try:
        v = float(value)
    except (TypeError, ValueError):
        raise ValueError(f"{name} must be a finite number, got {value!r}") from None
    if not math.isfinite(v):
        raise ValueError(f"{name} must be a finite number, got {value!r}")
    return v


def check_positive(name: str, value: float) -> float:
    """``value`` as float, or ``ValueError`` unless it is finite and > 0."""
    v = check_finite(name, value)
    if v <= 0.0:
        raise ValueError(f"{name} must be > 0, got {value!r}")
    return v


def check_nonnegative(name: str, value: float) -> float:
    """``value`` as float, or ``ValueError`` unless it is finite and >= 0."""
    v = check_finite(name, value)
    if v < 0.0:
        raise ValueError(f"{name} must be >= 0, got {value!r}")
    return v


def check_range(
    name: str, value: float, low: float, high: float, *, inclusive: bool = True
) -> float:
    """``value`` as float, or ``ValueError`` unless ``low <= value <= high`` (or strict)."""
    v = check_finite(name, value)
    ok = (low <= v <= high) if inclusive else (low < v < high)
    if not ok:
        brackets = ("[", "]") if inclusive else ("(", ")")
        raise ValueError(
            f"{name} must be in {brackets[0]}{low}, {high}{brackets[1]}, got {value!r}"
        )
    return v


def check_choice(name: str, value: Any, choices: Sequence[Any]) -> Any:
    """``value`` unchanged, or ``ValueError`` unless it is one of ``choices``."""
    if value not in choices:
        raise ValueError(f"{name} must be one of {list(choices)}, got {value!r}")
    return value


def check_vector(name: str, value: Sequence[float], length: int) -> tuple[float, ...]:
    """A tuple of ``length`` finite floats, or ``ValueError`` naming the field."""
    try:
        items = [float(v) for v in value]
    except TypeError:
        raise ValueError(f"{name} must be a sequence of {length} numbers, got {value!r}") from None
    if len(items) != length:
        raise ValueError(f"{name} must have {length} entries, got {len(items)}")
    for i, v in enumerate(items):
        check_finite(f"{name}[{i}]", v)
    return tuple(items)


def check_interval(name: str, value: Sequence[float]) -> tuple[float, float]:
    """A (low, high) pair of finite floats with low < high, or ``ValueError``."""
    low, high = check_vector(name, value, 2)
    if not low < high:
        raise ValueError(f"{name} must satisfy low < high, got {value!r}")
    return low, high


def check_interval_closed(name: str, value: Sequence[float]) -> tuple[float, float]:
    """A (low, high) pair of finite floats with low <= high, or ``ValueError``."""
    low, high = check_vector(name, value, 2)
    if not low <= high:
        raise ValueError(f"{name} must satisfy low <= high, got {value!r}")
    return low, high


def multiple_of(name: str, value: float, unit: float, unit_name: str) -> int:
    """``round(value / unit)`` when ``value`` is a positive multiple of ``unit`` (to 1e-6 of
    ``unit``), else ``ValueError`` naming both."""
    v = check_positive(name, value)
    n = round(v / unit)
    if n < 1 or abs(n * unit - v) > 1e-6 * unit:
        raise ValueError(f"{name} must be a positive multiple of {unit_name}={unit}, got {value!r}")
    return int(n)
