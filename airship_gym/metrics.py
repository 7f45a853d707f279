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

import math
from collections.abc import Sequence
from typing import Any

import numpy as np

from airship_gym.jit import jit

PVTOL_EFFORT_WEIGHT = 0.01
"""Weight of ``||a||^2`` (normalized action) against the position error in the PVTOL reward."""


def rms(values: np.ndarray) -> float:
    """Root mean square of a 1-D array (NaN for an empty one: no sample is no score)."""
    values = np.asarray(values, dtype=float)
    return float(np.sqrt(np.mean(values**2))) if values.size else float("nan")


def max_abs(values: np.ndarray) -> float:
    """Largest absolute value of an array (NaN for an empty one)."""
    values = np.asarray(values, dtype=float)
    return float(np.max(np.abs(values))) if values.size else float("nan")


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
@jit(inline=True)
def pvtol_step_reward(
    error_y: Any, error_z: Any, action: Sequence[Any], dt: float, tolerance: float
) -> Any:
    """PVTOL reward of one plant step ``dt``:
    ``dt * (exp(-||e|| / tolerance) - ||e|| - 0.01 ||a||^2)``.

    ``||e||`` is the Euclidean position error and ``a`` the normalized action in [-1, 1]^2.
    The linear term pulls from any distance (-0.05 per simulated second at error 0.05); the
    exponential kernel (at most +1 per second, at ``||e|| = 0``) keeps pulling where the
    linear one is flat: its slope is ``1 / tolerance`` at zero error, 20x the linear one at the
    default ``tolerance = 0.05``, still 13x at ``||e|| = 0.02``. Annealing ``tolerance``
    sharpens it; ``tolerance = 0`` drops the kernel (``-dt (||e|| + 0.01 ||a||^2)``). The
    effort term costs at most ``0.02`` per second at full deflection.

    Compiled (:func:`~airship_gym.jit.jit`) into the env steps; on arrays, call
    ``jit.python_function(pvtol_step_reward)`` with ``action`` as its two component arrays.
    """
    a1, a2 = action[0], action[1]
    distance = (error_y * error_y + error_z * error_z) ** 0.5
    cost = distance + PVTOL_EFFORT_WEIGHT * (a1 * a1 + a2 * a2)
    if tolerance > 0.0:
        return dt * (np.exp(-distance / tolerance) - cost)
    return -dt * cost


@jit(inline=True)
def termination_penalty(time_left: float, worst_cost_rate: float) -> float:
    """Reward charged once when an episode is lost: the worst per-second cost for the time left.

    Without it ending an episode early would *raise* the (negative) return; with it a lost
    episode scores as if the worst cost had lasted until the episode end. Every env's penalty
    is this rule with its own worst cost rate.
    """
    return -max(time_left, 0.0) * worst_cost_rate


@jit(inline=True)
def pvtol_termination_penalty(time_left: float, error_limit: float) -> float:
    """PVTOL: the loss threshold ``error_limit`` as the error for the time left."""
    return termination_penalty(time_left, error_limit)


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
        "control_effort": float(np.mean(np.sum(acts**2, axis=1))) if acts.size else float("nan"),
        "episode_return": float(np.sum(rewards)),
        "diverged": bool(diverged),
    }


# --------------------------------------------------------------------------- Airship glide
# Per-step cost terms of the glide reward, each |error| / scale saturated at 1, so a lost
# airship costs at most GLIDE_LOSS_COST_RATE per simulated second.
GLIDE_ANGLE_SCALE_DEG = 10.0
"""Glide-angle error [deg] at which the glide-angle cost term saturates (at 1)."""
GLIDE_SPEED_SCALE = 0.2
"""Airspeed error [m/s] at which the speed cost term saturates."""
GLIDE_PATH_SCALE = 20.0
"""Distance from the desired inertial path [m] at which the path cost term saturates."""
GLIDE_EFFORT_WEIGHT = 0.01
"""Weight of ``||a||^2`` (normalized action) in the glide reward."""


@jit(inline=True)
def glide_loss_cost_rate(action_dim: int) -> float:
    """Largest possible glide cost per second: three saturated terms plus full deflection."""
    return 3.0 + GLIDE_EFFORT_WEIGHT * action_dim


@jit(inline=True)
def glide_step_reward(
    glide_angle_error_deg: float,
    speed_error: float,
    path_deviation: float,
    action: tuple[float, ...],
    dt: float,
    angle_tolerance_deg: float,
    speed_tolerance: float,
) -> float:
    """Glide per-step reward ``dt * (b_xi + b_V - c_xi - c_V - c_path - 0.01 ||a||^2)``.

    ``c_xi = min(|e_xi| / 10 deg, 1)``, ``c_V = min(|e_V| / 0.2 m/s, 1)``,
    ``c_path = min(|d| / 20 m, 1)``; ``a`` is the normalized action. Tracking within 1 deg,
    0.02 m/s and 2 m costs about 0.3 per simulated second.

    The exponential kernels ``b_xi = exp(-|e_xi| / angle_tolerance_deg)`` and
    ``b_V = exp(-|e_V| / speed_tolerance)`` (each at most +1 per second, at zero error; a
    tolerance of 0 drops its kernel: both 0 is the linear cost alone) keep pulling below the
    targets' 1 deg and 0.05 m/s, where the linear terms are flat: their slope at zero error
    is ``1 / tolerance``, 10x (glide angle, tolerance 1 deg) and 4x (speed, 0.05 m/s) the
    linear ones. The kernels are >= 0, so :func:`glide_termination_penalty` (the worst cost
    rate for the time left) still makes ending early never pay. Compiled into the glide step.
    """
    effort = 0.0
    for a in action:  # a loop, no list: compiled by numba (the vector env) it allocates none
        effort += a * a
    cost = (
        min(abs(glide_angle_error_deg) / GLIDE_ANGLE_SCALE_DEG, 1.0)
        + min(abs(speed_error) / GLIDE_SPEED_SCALE, 1.0)
        + min(abs(path_deviation) / GLIDE_PATH_SCALE, 1.0)
        + GLIDE_EFFORT_WEIGHT * effort
    )
    bonus = 0.0
    if angle_tolerance_deg > 0.0:
        bonus += math.exp(-abs(glide_angle_error_deg) / angle_tolerance_deg)
    if speed_tolerance > 0.0:
        bonus += math.exp(-abs(speed_error) / speed_tolerance)
    return dt * (bonus - cost)


@jit(inline=True)
def glide_trim_cost(ballast_error: float, balloonet_error: float) -> float:
    """The trim cost rate ``min(|e_r|, 1) + min(|e_m|, 1)`` of the ballast and balloonet
    distances to the segment's equilibrium (``(r_y1 - r_y1e) / ballast_travel``,
    ``(m_q - m_qe) / m_half``, observations 17-18): the reward's optional dense term (weight
    ``reward_trim_weight`` of the glide env), at most 2 per second."""
    return min(abs(ballast_error), 1.0) + min(abs(balloonet_error), 1.0)


GLIDE_QUADRATIC_CAP = 36.0
"""Cap of the quadratic glide-angle cost ``(e_xi / 10 deg)^2``: 60 deg of error, the largest
transition of a feasible path."""


@jit(inline=True)
def glide_quadratic_cost(glide_angle_error_deg: float) -> float:
    """The glide reward's optional quadratic term ``min((e_xi / 10 deg)^2, 36)`` (weight
    ``reward_angle_quadratic_weight``): unlike the linear term, flat beyond 10 deg, it keeps
    the rms metric's trade-off, so an early transition that halves the error at the switch
    pays."""
    return min((glide_angle_error_deg / GLIDE_ANGLE_SCALE_DEG) ** 2, GLIDE_QUADRATIC_CAP)


@jit(inline=True)
def glide_termination_penalty(time_left: float, action_dim: int, trim_weight: float,
                              quadratic_weight: float = 0.0) -> float:
    """Reward charged once when the airship leaves its envelope: the worst cost for the time left.

    Each step costs at most :func:`glide_loss_cost_rate` per second, plus ``2 trim_weight``
    for the weighted :func:`glide_trim_cost`, so with this penalty ending an episode early is
    never better than flying on, however badly.
    """
    return termination_penalty(time_left, glide_loss_cost_rate(action_dim) + 2.0 * trim_weight
                               + GLIDE_QUADRATIC_CAP * quadratic_weight)


def segment_end_errors(
    times: np.ndarray,
    values: np.ndarray,
    segment_end_times: Sequence[float],
    targets: Sequence[float],
) -> list[float]:
    """``value - target`` at each segment's end (last sample with time <= end; nan if none)."""
    times = np.asarray(times, dtype=float)
    values = np.asarray(values, dtype=float)
    out = []
    for end, target in zip(segment_end_times, targets, strict=True):
        idx = np.flatnonzero(times <= end + 1e-9)
        ok = idx.size and times[idx[-1]] > end - 1e-6 * max(1.0, abs(end))
        out.append(float(values[idx[-1]] - target) if ok else float("nan"))
    return out


def summarize_glide_episode(
    times: np.ndarray,
    glide_angle_error_deg: np.ndarray,
    glide_angle_deg: np.ndarray,
    airspeed: np.ndarray,
    path_deviation: np.ndarray,
    actions: np.ndarray,
    rewards: np.ndarray,
    diverged: bool,
    segment_end_times: Sequence[float],
    segment_glide_angles_deg: Sequence[float],
    segment_airspeeds: Sequence[float],
    window: tuple[float, float] | None = None,
) -> dict[str, float | bool | list[float]]:
    """Episode metrics for glide-path following (keys of ``airship-gym evaluate --json``).

    ``final_glide_angle_error_deg`` / ``final_speed_error``: per segment, actual minus target
    at the segment's end (nan for a segment the episode did not reach; not windowed).
    ``glide_angle_error_deg`` is against the target in force at each sample (so it includes
    the transients after each switch). Path metrics are distances [m] to the desired inertial
    path. Windowed like :func:`summarize_pvtol_episode`; ``episode_return`` is the whole
    episode's.
    """
    times = np.asarray(times, dtype=float)
    mask = window_mask(times, window)
    acts = np.asarray(actions, dtype=float).reshape(len(times), -1)[mask]
    dev = np.asarray(path_deviation, dtype=float)[mask]
    return {
        "final_glide_angle_error_deg": segment_end_errors(
            times, glide_angle_deg, segment_end_times, segment_glide_angles_deg
        ),
        "final_speed_error": segment_end_errors(
            times, airspeed, segment_end_times, segment_airspeeds
        ),
        "rms_glide_angle_error_deg": rms(np.asarray(glide_angle_error_deg, dtype=float)[mask]),
        "max_path_deviation": max_abs(dev),
        "rms_path_deviation": rms(dev),
        "max_abs_action": max_abs(acts),
        "control_effort": float(np.mean(np.sum(acts**2, axis=1))) if acts.size else float("nan"),
        "episode_return": float(np.sum(rewards)),
        "diverged": bool(diverged),
    }


# --------------------------------------------------------------------------- Airship 6-DOF
# The 3-D path-following reward adds a heading term to the glide terms; the path term uses the
# 3-D distance to the desired path (airship_gym.airship.path_3d).
SIXDOF_HEADING_SCALE_DEG = 20.0
"""Heading error [deg] at which the heading cost term saturates."""


@jit(inline=True)
def sixdof_loss_cost_rate(action_dim: int) -> float:
    """Largest possible 6-DOF cost per second: four saturated terms plus full deflection."""
    return 4.0 + GLIDE_EFFORT_WEIGHT * action_dim


@jit(inline=True)
def sixdof_step_reward(
    glide_angle_error_deg: float,
    speed_error: float,
    path_distance: float,
    heading_error_deg: float,
    action: tuple[float, ...],
    dt: float,
    angle_tolerance_deg: float = 0.0,
    speed_tolerance: float = 0.0,
) -> float:
    """6-DOF per-step reward: :func:`glide_step_reward` (with the 3-D path distance and the
    reward kernels of its tolerances) minus ``dt * min(|e_psi| / 20 deg, 1)``. Compiled into
    the 6-DOF step."""
    return glide_step_reward(glide_angle_error_deg, speed_error, path_distance, action, dt,
                             angle_tolerance_deg, speed_tolerance) - (
        dt * min(abs(heading_error_deg) / SIXDOF_HEADING_SCALE_DEG, 1.0)
    )


SIXDOF_TRIM_HEADING_SCALE_DEG = 180.0
"""Heading error of the 6-DOF trim cost's saturation: linear over every heading error, so
a turn of any size has a signal (the step reward's heading term is flat beyond 20 deg)."""


@jit(inline=True)
def sixdof_trim_cost(ballast_error: float, balloonet_error: float,
                     heading_error_deg: float) -> float:
    """The 6-DOF trim cost rate: :func:`glide_trim_cost` plus ``min(|e_psi| / 180 deg, 1)``,
    the distance to the segment's trim yawed to its heading; at most 3 per second."""
    return glide_trim_cost(ballast_error, balloonet_error) + min(
        abs(heading_error_deg) / SIXDOF_TRIM_HEADING_SCALE_DEG, 1.0)


@jit(inline=True)
def sixdof_termination_penalty(time_left: float, action_dim: int,
                               trim_weight: float = 0.0) -> float:
    """Worst 6-DOF cost for the time left, the weighted :func:`sixdof_trim_cost`'s included
    (as :func:`glide_termination_penalty`)."""
    return termination_penalty(time_left,
                               sixdof_loss_cost_rate(action_dim) + 3.0 * trim_weight)


def summarize_sixdof_episode(
    times: np.ndarray,
    glide_angle_error_deg: np.ndarray,
    glide_angle_deg: np.ndarray,
    airspeed: np.ndarray,
    path_distance: np.ndarray,
    lateral_deviation: np.ndarray,
    vertical_deviation: np.ndarray,
    heading_error_deg: np.ndarray,
    heading_deg: np.ndarray,
    roll_deg: np.ndarray,
    actions: np.ndarray,
    rewards: np.ndarray,
    diverged: bool,
    segment_end_times: Sequence[float],
    segment_glide_angles_deg: Sequence[float],
    segment_airspeeds: Sequence[float],
    segment_headings_deg: Sequence[float],
    window: tuple[float, float] | None = None,
) -> dict[str, float | bool | list[float]]:
    """Episode metrics for 3-D path following (keys of ``airship-gym evaluate --json``).

    The glide keys of :func:`summarize_glide_episode`, with ``max/rms_path_deviation`` the
    3-D distance [m] to the desired path, plus ``rms/max_lateral_deviation`` and
    ``rms/max_vertical_deviation`` [m] (components on the nearest leg), ``rms/max
    _heading_error_deg`` (yaw minus the heading in force, wrapped), ``final_heading_error_deg``
    (per segment, yaw ``heading_deg`` minus the segment's heading at its end, wrapped to
    [-180, 180), like the glide ``final_*`` keys) and ``max_abs_roll_deg``.
    """
    times = np.asarray(times, dtype=float)
    mask = window_mask(times, window)
    out = summarize_glide_episode(
        times, glide_angle_error_deg, glide_angle_deg, airspeed, path_distance, actions,
        rewards, diverged, segment_end_times, segment_glide_angles_deg, segment_airspeeds,
        window,
    )
    lat = np.asarray(lateral_deviation, dtype=float)[mask]
    ver = np.asarray(vertical_deviation, dtype=float)[mask]
    head = np.asarray(heading_error_deg, dtype=float)
    tail = {k: out.pop(k) for k in ("max_abs_action", "control_effort", "episode_return",
                                    "diverged")}
    out.update({
        "final_heading_error_deg": [
            (e + 180.0) % 360.0 - 180.0 for e in segment_end_errors(
                times, heading_deg, segment_end_times, segment_headings_deg)
        ],
        "rms_heading_error_deg": rms(head[mask]),
        "max_heading_error_deg": max_abs(head[mask]),
        "rms_lateral_deviation": rms(lat),
        "max_lateral_deviation": max_abs(lat),
        "rms_vertical_deviation": rms(ver),
        "max_vertical_deviation": max_abs(ver),
        "max_abs_roll_deg": max_abs(np.asarray(roll_deg, dtype=float)[mask]),
        **tail,
    })
    return out
