"""The short-run setting: ``AIRSHIP_GYM_BUDGET_SCALE`` in (0, 1] shrinks every budget.

Set, it multiplies training timesteps (the evaluation and checkpoint cadence with them, at
most ~4 of each per run), tuning trials and the benchmark plan (which keeps the first seed of
each variant), and builds every evaluation suite at its ``smoke`` episode length with at most
two seeds per condition (every condition kept). No stage is skipped: a scaled command trains,
evaluates, compares and writes what it writes at full budget, only sooner. The
documented-commands test runs every command of the README and the docs with it set.
Unset (the default) or ``1`` changes nothing.
"""

from __future__ import annotations

import math
import os

BUDGET_SCALE_VARIABLE = "AIRSHIP_GYM_BUDGET_SCALE"


def budget_scale() -> float:
    """The scale from the environment (1.0 when unset); a bad value raises ``ValueError``."""
    raw = os.environ.get(BUDGET_SCALE_VARIABLE, "").strip()
    if not raw:
        return 1.0
    try:
        scale = float(raw)
    except ValueError:
        scale = math.nan
    if not (0.0 < scale <= 1.0):
        raise ValueError(f"{BUDGET_SCALE_VARIABLE} must be a number in (0, 1], got {raw!r}")
    return scale


def is_short_run() -> bool:
    """Whether the budget scale is below 1."""
    return budget_scale() < 1.0


def scaled_count(count: int, minimum: int = 1) -> int:
    """``count`` times the budget scale, rounded up, at least ``minimum`` (never above
    ``count``)."""
    scale = budget_scale()
    if scale == 1.0:
        return int(count)
    return min(int(count), max(int(minimum), math.ceil(count * scale)))


def scaled_cadence(every: int, scaled_total: int) -> int:
    """An evaluation or checkpoint cadence of a scaled run: ``every`` times the scale, but at
    most four per run (a short run keeps the stage, not its count)."""
    if budget_scale() == 1.0:
        return int(every)
    return max(scaled_count(every), math.ceil(scaled_total / 4))


def unscaled_environment(env: dict[str, str]) -> dict[str, str]:
    """``env`` without the variable: for a child process whose budgets the parent has
    already scaled."""
    return {k: v for k, v in env.items() if k != BUDGET_SCALE_VARIABLE}
