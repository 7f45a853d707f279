"""Fixed-step Runge-Kutta integration shared by every model.

``rk4_step`` works on numpy arrays of shape ``(n,)`` or ``(batch, n)``: the right-hand side
is evaluated once per stage on the whole batch, so the single-env and the batched paths run
the same arithmetic (bit-identical results for a batch of one).
"""

from __future__ import annotations

from collections.abc import Callable

import numpy as np

RHS = Callable[[float, np.ndarray], np.ndarray]


def rk4_step(f: RHS, t: float, x: np.ndarray, dt: float, substeps: int = 1) -> np.ndarray:
    """Advance ``x' = f(t, x)`` by ``dt`` with ``substeps`` classical RK4 steps."""
    if substeps < 1:
        raise ValueError(f"substeps must be >= 1, got {substeps}")
    h = dt / substeps
    for i in range(substeps):
        ti = t + i * h
        k1 = f(ti, x)
        k2 = f(ti + 0.5 * h, x + (0.5 * h) * k1)
        k3 = f(ti + 0.5 * h, x + (0.5 * h) * k2)
        k4 = f(ti + h, x + h * k3)
        x = x + (h / 6.0) * (k1 + 2.0 * k2 + 2.0 * k3 + k4)
    return x
