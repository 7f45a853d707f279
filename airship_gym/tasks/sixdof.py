"""The 6-DOF airship's 3-D path task (Liu, Wu & Hu 2010), every rule written once.

A frozen parameter record (:class:`SixdofTask`, built by the env from its validated
arguments) and plain functions: the input map (:func:`model_inputs`), the air data and the
step's info (:func:`step_info`), the observation (:func:`observation`), the envelope test
(:func:`left_envelope`) and the reward (:func:`step_reward`, the scoring rule of
:mod:`airship_gym.metrics`). The physics step is the compiled RK4 of the one 6-DOF
right-hand side, :func:`airship_gym.airship.sixdof_rates.transformed_rk4_step`; the rest runs
in Python (the env has no vector env: one step costs ~0.1 ms, the RK4 ~10 us of it).
"""

from __future__ import annotations

import math
from collections.abc import Sequence
from typing import Any, NamedTuple

import numpy as np

from airship_gym import metrics
from airship_gym.airship.path_3d import path_deviation_3d, wrap_angle
from airship_gym.divergence import (
    ANGULAR_RATE_LIMIT,
    ATTITUDE_LIMIT,
    BALLAST_OFFSET_LIMIT,
    MASS_LIMIT,
    MASS_RATE_LIMIT,
    PATH_DISTANCE_LIMIT,
    SPEED_LIMIT,
    within,
)
from airship_gym.elementwise import clip_observation
from airship_gym.jit import python_function

# Observation scales (the observation table of Airship6DOFEnv divides by these); the shared
# ones have the glide env's values.
ANGLE_SCALE = 0.5  # rad: roll, pitch, heading error, glide angles, sideslip
RATE_SCALE = 0.1  # rad/s: p, q, r
BALLAST_RATE_SCALE = 0.5  # m/s
BALLOONET_RATE_SCALE = 10.0  # kg/s
PATH_SCALE = metrics.GLIDE_PATH_SCALE  # m
OBS_DIM = 30
_within = python_function(within)  # the rule as Python: the 6-DOF step runs in Python
DIVERGENCE_LIMITS = (
    (ATTITUDE_LIMIT,) * 12 + (SPEED_LIMIT,) * 3 + (ANGULAR_RATE_LIMIT,) * 3
    + (BALLAST_OFFSET_LIMIT,) * 3 + (SPEED_LIMIT,) * 3 + (MASS_LIMIT, MASS_RATE_LIMIT)
)
"""Bounds of :func:`diverged`'s quantities: the state (26) with ``r_y3`` taken from its
nominal value, the position b only finite (it is measured by the path distance,
:data:`~airship_gym.divergence.PATH_DISTANCE_LIMIT`) (:mod:`airship_gym.divergence`)."""


class SixdofTask(NamedTuple):
    """The task's constants, built from an env's validated arguments."""

    airspeed: float
    segment_duration: float
    ballast_axes: int
    thrust: bool
    ballast_travel: float
    ballast_lateral_travel: float
    ballast_vertical_travel: float
    r_y3: float  # the parameters' nominal vertical ballast offset
    balloonet_mass_range: tuple[float, float]
    max_abs_theta_deg: float
    max_abs_roll_deg: float

    @property
    def m_mid(self) -> float:
        return 0.5 * (self.balloonet_mass_range[0] + self.balloonet_mass_range[1])

    @property
    def m_half(self) -> float:
        return 0.5 * (self.balloonet_mass_range[1] - self.balloonet_mass_range[0])


def model_inputs(control: Sequence[float], p: SixdofTask) -> tuple[float, ...]:
    """Physical control -> the 11 inputs of eq (30) (the env's action table)."""
    n = p.ballast_axes
    U_y = (control[0], control[1], control[2] if n == 3 else 0.0)
    U_b, d_e, d_r = control[n], control[n + 1], control[n + 2]
    u_p1 = control[n + 3] if p.thrust else 0.0
    # section 2.2: u_dea = d_el + d_er = 2 d_e, u_dra = d_rb + d_rt = 2 d_r
    return (2.0 * d_e, 0.0, 2.0 * d_r, 0.0, u_p1, 0.0, 0.0, *U_y, U_b)


def diverged(state: Sequence[float], p: SixdofTask) -> bool:
    """The divergence rule (:func:`airship_gym.divergence.within`) broken by ``state``'s
    quantities (:data:`DIVERGENCE_LIMITS`); its path distance is :func:`off_path`'s."""
    s = list(state)
    s[20] -= p.r_y3
    return not _within(tuple(s), DIVERGENCE_LIMITS)


def off_path(info: dict[str, Any]) -> bool:
    """The divergence rule on a step's path distance (``info["path_deviation"]``, of a state
    that passed :func:`diverged`)."""
    return not info["path_deviation"] < PATH_DISTANCE_LIMIT


def step_info(
    t: float, s: Sequence[float], idx: int, segment: Any, psi_e: float, W: Sequence[float],
    legs: Any, control: tuple[float, ...], is_diverged: bool,
) -> dict[str, Any]:
    """The step's info at time ``t`` and state ``s`` in segment ``idx`` (``segment`` its
    schedule entry, ``psi_e`` its heading), inertial wind ``W``: air data, attitude, errors,
    path deviation."""
    R = s[0:9]
    # V_a = V - R^T W (section 2.2), body frame; its inertial direction gives xi
    Va = [s[12 + i] - (R[i] * W[0] + R[3 + i] * W[1] + R[6 + i] * W[2]) for i in range(3)]
    V_a = math.hypot(Va[0], Va[1], Va[2])
    down = R[6] * Va[0] + R[7] * Va[1] + R[8] * Va[2]
    xi = math.asin(max(-1.0, min(1.0, -down / V_a))) if V_a > 0.0 else 0.0
    beta = math.atan2(Va[1], math.hypot(Va[0], Va[2]))  # aero_6dof.wind_axes
    phi = math.atan2(R[7], R[8])  # rotations.rpy_from_rotation
    theta = math.asin(max(-1.0, min(1.0, -R[6])))
    psi = math.atan2(R[3], R[0])
    dev = path_deviation_3d(s[9], s[10], s[11], legs)
    xi_deg = math.degrees(xi)
    return {
        "time": t,
        "state": np.array(s),
        "segment": idx,
        "target_glide_angle_deg": segment.glide_angle_deg,
        "target_airspeed": segment.airspeed,
        "target_r_y1": segment.r_y1,
        "target_m_q": segment.m_q,
        "target_theta": float(segment.equilibrium.theta),
        "target_u": float(segment.equilibrium.u),
        "target_w": float(segment.equilibrium.w),
        "target_heading_deg": math.degrees(psi_e),
        "glide_angle_deg": xi_deg,
        "glide_angle_rad": xi,
        "airspeed": V_a,
        "glide_angle_error_deg": xi_deg - segment.glide_angle_deg,
        "airspeed_error": V_a - segment.airspeed,
        "roll_deg": math.degrees(phi),
        "pitch_deg": math.degrees(theta),
        "heading_deg": math.degrees(psi),
        "heading_error_deg": math.degrees(wrap_angle(psi - psi_e)),
        "sideslip_deg": math.degrees(beta),
        "position": (s[9], s[10], s[11]),
        "path_deviation": dev.distance,
        "lateral_deviation": dev.lateral,
        "vertical_deviation": dev.vertical,
        "control": control,
        "diverged": is_diverged,
    }


def observation(
    s: Sequence[float], info: dict[str, Any], target: Sequence[float],
    following: Sequence[float], is_last: bool, p: SixdofTask,
) -> Sequence[float]:
    """The 30 observation components (the env's docstring table), clipped; ``target`` /
    ``following`` the current / next segment's ``(xi_e, V_e, r_y1e, m_qe, end, psi_e)``."""
    V = p.airspeed
    xi_e, v_e, r1_e, mq_e, end, psi_e = target
    to_switch = 0.0 if is_last else min(max((end - info["time"]) / p.segment_duration, 0.0),
                                        1.0)
    rad = math.radians
    values = [
        rad(info["roll_deg"]) / ANGLE_SCALE, rad(info["pitch_deg"]) / ANGLE_SCALE,
        rad(info["heading_error_deg"]) / ANGLE_SCALE,
        s[12] / V, s[13] / V, s[14] / V,
        s[15] / RATE_SCALE, s[16] / RATE_SCALE, s[17] / RATE_SCALE,
        info["airspeed"] / V, info["glide_angle_rad"] / ANGLE_SCALE,
        rad(info["sideslip_deg"]) / ANGLE_SCALE,
        s[18] / p.ballast_travel, s[19] / p.ballast_lateral_travel,
        (s[20] - p.r_y3) / p.ballast_vertical_travel,
        s[21] / BALLAST_RATE_SCALE, s[22] / BALLAST_RATE_SCALE, s[23] / BALLAST_RATE_SCALE,
        (s[24] - p.m_mid) / p.m_half, s[25] / BALLOONET_RATE_SCALE,
        xi_e / ANGLE_SCALE, v_e / V, following[0] / ANGLE_SCALE, following[1] / V,
        wrap_angle(following[5] - psi_e) / ANGLE_SCALE, to_switch,
        (s[18] - r1_e) / p.ballast_travel, (s[24] - mq_e) / p.m_half,
        info["lateral_deviation"] / PATH_SCALE, info["vertical_deviation"] / PATH_SCALE,
    ]
    return clip_observation(values)


def left_envelope(s: Sequence[float], info: dict[str, Any], p: SixdofTask) -> bool:
    """Termination: attitude, ballast travel or balloonet mass outside the envelope."""
    lo, hi = p.balloonet_mass_range
    return (
        abs(info["pitch_deg"]) > p.max_abs_theta_deg
        or abs(info["roll_deg"]) > p.max_abs_roll_deg
        or abs(s[18]) > p.ballast_travel
        or abs(s[19]) > p.ballast_lateral_travel
        or abs(s[20] - p.r_y3) > p.ballast_vertical_travel
        or not lo <= s[24] <= hi
    )


def step_reward(info: dict[str, Any], action: tuple[float, ...], dt: float) -> float:
    """The step's reward: :func:`airship_gym.metrics.sixdof_step_reward` of its errors."""
    return metrics.sixdof_step_reward(
        info["glide_angle_error_deg"], info["airspeed_error"], info["path_deviation"],
        info["heading_error_deg"], action, dt,
    )
