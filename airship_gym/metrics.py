"""Shared metrics: the one place that defines how tracking is scored.

The environments build their per-step reward from these functions and the evaluator
(:mod:`airship_gym.evaluation`) summarizes episodes with them, so a learned policy and an
analytic baseline are always scored by the same numbers.

Conventions
-----------
* Errors are *actual minus desired*, in the env's physical units (PVTOL: the paper's
  normalized length unit; airship: metres, degrees for angles where the key says ``_deg``).
* ``control_effort`` is the mean over steps of the squared norm of the *normalized* action
  (the [-1, 1] action the agent emits), so it is comparable across actuator bounds.
* ``cvar`` is the conditional value at risk: the mean of the worst ``alpha`` fraction.
"""

from __future__ import annotations

from collections.abc import Sequence

import numpy as np

PVTOL_EFFORT_WEIGHT = 0.01
"""Weight of ``||a||^2`` (normalized action) against the position error in the PVTOL reward."""


def rms(values: np.ndarray) -> float:
    """Root mean square of a 1-D array (0.0 for an empty array)."""
    values = np.asarray(values, dtype=float)
    return float(np.sqrt(np.mean(values**2))) if values.size else 0.0


def max_abs(values: np.ndarray) -> float:
    """Largest absolute value of an array (0.0 for an empty array)."""
    values = np.asarray(values, dtype=float)
    return float(np.max(np.abs(values))) if values.size else 0.0


def cvar(values: Sequence[float], alpha: float = 0.1, worst: str = "high") -> float:
    """Mean of the worst ``alpha`` fraction of ``values`` (at least one value).

    ``worst="high"`` treats large values as bad (errors); ``"low"`` treats small ones as bad
    (returns).
    """
    if not 0.0 < alpha <= 1.0:
        raise ValueError(f"alpha must be in (0, 1], got {alpha}")
    arr = np.sort(np.asarray(values, dtype=float))
    if arr.size == 0:
        return float("nan")
    k = max(1, int(np.ceil(alpha * arr.size)))
    tail = arr[-k:] if worst == "high" else arr[:k]
    return float(np.mean(tail))


def window_mask(times: np.ndarray, window: tuple[float, float] | None) -> np.ndarray:
    """Boolean mask of the samples with ``t0 <= t < t1`` (all samples when ``window`` is None)."""
    times = np.asarray(times, dtype=float)
    if window is None:
        return np.ones(times.shape, dtype=bool)
    t0, t1 = window
    if not t1 > t0:
        raise ValueError(f"window must satisfy T0 < T1, got [{t0}, {t1})")
    return (times >= t0) & (times < t1)


# --------------------------------------------------------------------------- PVTOL
def pvtol_step_reward(
    error_y: float, error_z: float, action: np.ndarray, dt: float
) -> float:
    """PVTOL per-step reward: ``-dt * (||e|| + 0.01 ||a||^2)``.

    ``||e||`` is the Euclidean position error and ``a`` the normalized action in [-1, 1]^2, so
    a policy that tracks with error 0.05 everywhere earns about ``-0.05`` per simulated
    second; the effort term costs at most ``0.02`` per second at full deflection.
    """
    a = np.asarray(action, dtype=float)
    return -dt * (float(np.hypot(error_y, error_z)) + PVTOL_EFFORT_WEIGHT * float(a @ a))


def pvtol_termination_penalty(time_left: float, error_limit: float) -> float:
    """Reward charged once when the aircraft is lost: the error limit for the time left.

    Without it ending an episode early would *raise* the (negative) return; with it a lost
    aircraft scores as if it had stayed at the loss threshold until the episode end.
    """
    return -max(time_left, 0.0) * error_limit


def summarize_pvtol_episode(
    times: np.ndarray,
    error_y: np.ndarray,
    error_z: np.ndarray,
    phi: np.ndarray,
    actions: np.ndarray,
    rewards: np.ndarray,
    diverged: bool,
    window: tuple[float, float] | None = None,
) -> dict[str, float | bool]:
    """Episode metrics for PVTOL tracking (keys of ``airship-gym evaluate --json``).

    ``times`` are the times at which the errors were *observed* (after each step). Error and
    attitude metrics use the samples inside ``window``; ``episode_return`` is always the whole
    episode's.
    """
    mask = window_mask(times, window)
    ey = np.asarray(error_y, dtype=float)[mask]
    ez = np.asarray(error_z, dtype=float)[mask]
    acts = np.asarray(actions, dtype=float).reshape(len(times), -1)[mask]
    dist = np.hypot(ey, ez)
    return {
        "rms_tracking_error": rms(dist),
        "max_tracking_error": max_abs(dist),
        "rms_error_y": rms(ey),
        "max_error_y": max_abs(ey),
        "rms_error_z": rms(ez),
        "max_error_z": max_abs(ez),
        "max_abs_phi": max_abs(np.asarray(phi, dtype=float)[mask]),
        "control_effort": float(np.mean(np.sum(acts**2, axis=1))) if acts.size else 0.0,
        "episode_return": float(np.sum(rewards)),
        "diverged": bool(diverged),
    }
