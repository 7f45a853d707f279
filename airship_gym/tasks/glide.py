"""The airship glide task (Liu, Wu & Hu 2010, secs 3-4), every rule written once.

Two frozen parameter records, built from the parsed arguments
(:data:`~airship_gym.tasks.airship_arguments.GLIDE_ARGUMENTS`): :class:`GlideTask` (the
step's constants: the action map's scales and bounds, the envelope, the reward's
tolerances) and :class:`GlideCondition` (one condition's schedule and wind, the rows of the
per-segment :data:`Tables` that :func:`task_tables` stacks: the equilibrium targets of eqs
42-49, the path legs, the observation gains, the info's targets); the episode starts are
:mod:`airship_gym.tasks.glide_start`'s. Plain scalar functions: the action map
(:func:`control_from_action`), airspeed and glide angle (:func:`air_relative_glide`), the
observation (:func:`glide_observation`), the time to the switch, the envelope test, the
segment index, the path deviation, the truncation (:func:`is_truncated`) and the step
(:func:`step_row`: RK4 of :mod:`airship_gym.airship.glide_rk4` on the shared rates of eqs
31 / 35-38, observation, reward of :mod:`airship_gym.metrics`, termination); the info of a
step, one env's or batched (:func:`step_info`, keys :data:`INFO_KEYS`). Every runtime is a
call or a loop around :func:`step_row`: :func:`single_step` for
:class:`~airship_gym.envs.airship_glide.AirshipGlideEnv`, :func:`advance_rows` (with
next-step autoresets) for :class:`~airship_gym.envs.airship_glide_vector.
AirshipGlideVectorEnv`; :func:`observe_rows` observes episode starts.

The state layout is the length of the state tuple: 12 components in ``"acceleration"`` mode
(the transformed model, eqs 35-38), 11 in ``"force"`` mode (eq 31); :func:`rk4_substep` and
:func:`state_row` pick theirs by it (numba overloads), so one compiled function serves both.
The physics runs with :data:`~airship_gym.airship.aerodynamics.COMPILED_MATH`.

Wind: a gusty env's inertial samples ``(W1, W3, dW1, dW3)`` at the start, middle and end of
every RK4 substep, (substeps, 3, 4) per env, are drawn in Python
(:func:`~airship_gym.wind.draw_stage_winds`) before the step; the other envs fly in their
mean wind ``(W1, W3, 0, 0)``, or in still air the rates' ``None`` wind.

Model constants: ``consts`` is a :class:`~airship_gym.airship.longitudinal.
LongitudinalConstants`, or ``None`` for Table 1's (:data:`TABLE1_CONSTANTS`, a module
constant the compiled code folds: the default envs' RK4 runs ~30 % faster than with the
constants passed in).
"""

from __future__ import annotations

import math
from collections.abc import Mapping, Sequence
from typing import Any, NamedTuple

import numpy as np
from numba.core import types
from numba.extending import overload

from airship_gym.airship.aerodynamics import COMPILED_MATH, AeroConstants
from airship_gym.airship.glide_path import GlideSchedule, build_glide_schedule, leg_offset
from airship_gym.airship.glide_rk4 import rk4_substep_accel, rk4_substep_force
from airship_gym.airship.longitudinal import LongitudinalConstants, longitudinal_constants
from airship_gym.airship.parameters import TABLE1, AirshipParameters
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
from airship_gym.elementwise import obs_entry
from airship_gym.jit import borrowed, jit
from airship_gym.metrics import (
    GLIDE_QUADRATIC_CAP,
    glide_loss_cost_rate,
    glide_quadratic_cost,
    glide_step_reward,
    glide_termination_penalty,
    glide_trim_cost,
)
from airship_gym.realism.kernels import (
    actuate,
    actuating,
    measure,
    plant_row,
    record_state,
    sensing,
)
from airship_gym.realism.layout import HEADER as REALISM_HEADER
from airship_gym.wind import WindModel

OBS_DIM = 22
TARGET_INFO_KEYS = ("target_glide_angle_deg", "target_airspeed", "target_r_y1", "target_m_q",
                    "target_theta", "target_u", "target_w")
"""The info's entries of the segment's target equilibrium: glide angle [deg], airspeed,
r_y1e, m_qe, theta_e, u_e, w_e (a row of the tables' ``segment_info``)."""
SEGMENT_INFO_SIZE = len(TARGET_INFO_KEYS)
INFO_KEYS = ("time", "state", "segment", *TARGET_INFO_KEYS, "glide_angle_deg",
             "glide_angle_rad", "airspeed", "glide_angle_error_deg", "airspeed_error",
             "position", "path_deviation", "control", "measured_state", "applied_control",
             "diverged")
"""The keys of a step's info (:func:`step_info`), in order. ``state`` is the true state,
``measured_state`` the sensors' channels (:func:`measured_channels`; the observation is built
from them, the true channels without a sensor model), ``control`` the commanded and
``applied_control`` the input the dynamics received over the step (after the actuator
model)."""
MEASURED_SIZE = 14
"""Channels of :func:`measured_channels` (:data:`~airship_gym.tasks.airship_arguments.
GLIDE_CHANNELS`)."""
INPUT_SIZE = 3
"""The actuated inputs: the model's ``(U_y1, U_y3, U_b)`` or ``(u_y1, u_y3, u_b)``."""

# Observation scales (the observation table of AirshipGlideEnv divides by these; the step
# multiplies by their reciprocals).
THETA_SCALE = 0.5  # rad
Q_SCALE = 0.1  # rad/s
ANGLE_SCALE = 0.5  # rad, glide angles
BALLAST_RATE_SCALE = 0.5  # m/s
BALLOONET_RATE_SCALE = 10.0  # kg/s
PATH_SCALE = 20.0  # m (metrics.GLIDE_PATH_SCALE)
ANGLE_ERROR_SCALE_DEG = 1.0  # deg: the glide-angle error in units of the target's 1 deg
SPEED_ERROR_SCALE = 0.05  # m/s: the airspeed error in units of the target's 0.05 m/s
_INV_THETA, _INV_Q, _INV_ANGLE = 1.0 / THETA_SCALE, 1.0 / Q_SCALE, 1.0 / ANGLE_SCALE
_INV_BALLAST_RATE, _INV_BALLOONET_RATE = 1.0 / BALLAST_RATE_SCALE, 1.0 / BALLOONET_RATE_SCALE
_INV_PATH = 1.0 / PATH_SCALE
_INV_ANGLE_ERROR = 1.0 / math.radians(ANGLE_ERROR_SCALE_DEG)  # from rad
_INV_SPEED_ERROR = 1.0 / SPEED_ERROR_SCALE

DIVERGENCE_LIMITS = (
    ATTITUDE_LIMIT, ANGULAR_RATE_LIMIT, SPEED_LIMIT, SPEED_LIMIT, BALLAST_OFFSET_LIMIT,
    BALLAST_OFFSET_LIMIT, SPEED_LIMIT, SPEED_LIMIT, MASS_LIMIT, MASS_RATE_LIMIT,
    PATH_DISTANCE_LIMIT,
)
"""Bounds of :func:`within_limits`'s quantities ``(theta, q, u, w, r_y1, r_y3 - params.r_y3,
r_y1', r_y3', m_q, m_q', path deviation)`` (:mod:`airship_gym.divergence`)."""

TABLE1_CONSTANTS = longitudinal_constants(TABLE1)
"""The model constants of Table 1 (``consts=None``)."""


def step_constants(params: AirshipParameters) -> LongitudinalConstants | None:
    """The compiled step's model constants of ``params``: ``None`` for Table 1's
    (:data:`TABLE1_CONSTANTS`, folded into the compiled code)."""
    consts = longitudinal_constants(params)
    return None if consts == TABLE1_CONSTANTS else consts


Tables = tuple[np.ndarray, ...]
"""``(targets (C, S, 5), last (C,), thresholds (T,), legs (C, S, 4), gains (C, 6),
segment_info (C, S, 7), config_of (N,))``: the per-segment tables of the C distinct
conditions, padded to S segments, and each sub-env's condition (shared tables stay in cache;
per-env copies were ~2 MB at N = 4096). ``targets`` rows are ``(xi_e [rad], V_e, r_y1e,
m_qe, end time)``."""


class GlideTask(NamedTuple):
    """The step's constants, shared by the sub-envs of a vector env (frozen;
    :func:`glide_task`)."""

    dt: float
    substeps: int
    segment_duration: float
    m_y: float
    """The ballast mass (:func:`internal_motion`)."""
    limits: tuple[float, ...]
    """:func:`left_envelope`'s ``(max_abs_theta_deg, ballast_travel, m_q low, m_q high,
    params.r_y3, ballast_vertical_travel)``."""
    tolerances: tuple[float, float, float, float]
    """The reward's ``(angle kernel [deg], speed kernel [m/s], trim weight, quadratic
    glide-angle weight)``."""
    scales: tuple[float, ...]
    """The command of ``a = +-1`` per input (``action_scale``, by default the bounds)."""
    bounds: tuple[float, ...]
    """The action mode's input bounds (:func:`control_from_action`)."""


def glide_task(a: Mapping[str, Any]) -> GlideTask:
    """The :class:`GlideTask` of parsed arguments ``a`` (:data:`~airship_gym.tasks.
    airship_arguments.GLIDE_ARGUMENTS`); ``ValueError`` unless ``action_scale`` holds one
    entry per input of the action mode."""
    if a["action_mode"] == "acceleration":
        bounds = (a["max_ballast_acceleration"], a["max_balloonet_acceleration"])
    else:
        bounds = (a["max_ballast_force"], a["max_ballast_force"], a["max_balloonet_rate"])
    scale, params = a["action_scale"], a["params"]
    if scale is not None and len(scale) != len(bounds):
        raise ValueError(f"action_scale must have {len(bounds)} entries (one per input of "
                         f"action_mode={a['action_mode']!r}), got {len(scale)}")
    return GlideTask(
        a["dt"], a["substeps"], a["segment_duration"], params.m_y,
        (a["max_abs_theta_deg"], a["ballast_travel"], *a["balloonet_mass_range"], params.r_y3,
         a["ballast_vertical_travel"]),
        (a["reward_angle_tolerance_deg"], a["reward_speed_tolerance"], a["reward_trim_weight"],
         a["reward_angle_quadratic_weight"]),
        scale or bounds, bounds)


class GlideCondition(NamedTuple):
    """One condition's task parameters (frozen; :func:`glide_condition`): what its rows of
    the :data:`Tables` and its episode starts (:mod:`airship_gym.tasks.glide_start`) are
    built from."""

    schedule: GlideSchedule
    """The path's schedule in the mean wind (the desired inertial path)."""
    wind: WindModel
    has_wind: bool
    """Whether the airspeed is measured against a wind (any mean wind, gusts or wind speed
    range; else the still-air form)."""
    targets: tuple[tuple[float, ...], ...]
    """Per segment ``(xi_e [rad], V_e, r_y1e, m_qe, end time)``."""
    segment_info: tuple[tuple[float, ...], ...]
    """Per segment, the info's :data:`TARGET_INFO_KEYS` entries."""
    obs_gains: tuple[float, ...]
    """:func:`observation_gains`."""


def glide_condition(a: Mapping[str, Any], wind: WindModel) -> GlideCondition:
    """The condition of parsed arguments ``a`` (:data:`~airship_gym.tasks.airship_arguments.
    GLIDE_ARGUMENTS`) flown in ``wind``: the schedule of its path (``ValueError`` naming
    ``path[i]`` for an infeasible glide angle) and its targets, which are the air-relative
    equilibria, the same in every wind (section 4.1)."""
    schedule = build_glide_schedule(a["path"], a["airspeed"], a["segment_duration"],
                                    a["transition_time"], a["params"], wind_velocity=wind.mean)
    segs, (lo, hi), speeds = schedule.segments, a["balloonet_mass_range"], a["wind_speed_range"]
    return GlideCondition(
        schedule, wind,
        a["gust_intensity"] > 0.0 or a["wind_speed"] > 0.0 or (
            speeds is not None and speeds[1] > 0.0),
        tuple((math.radians(g.glide_angle_deg), g.airspeed, g.r_y1, g.m_q, g.end_time)
              for g in segs),
        tuple((g.glide_angle_deg, g.airspeed, g.r_y1, g.m_q, float(g.equilibrium.theta),
               float(g.equilibrium.u), float(g.equilibrium.w)) for g in segs),
        observation_gains(a["airspeed"], a["ballast_travel"], 0.5 * (lo + hi),
                          0.5 * (hi - lo), a["params"].r_y3, a["ballast_vertical_travel"]),
    )


def task_tables(conditions: Sequence[GlideCondition]) -> Tables:
    """:data:`Tables` of the conditions of the sub-envs, one each (the same object: one
    condition; schedules padded with repeats of their last segment: the first nearest leg
    and the clamped segment index are unchanged)."""
    distinct = list({id(c): c for c in conditions}.values())
    index = {id(c): j for j, c in enumerate(distinct)}
    width = max(len(c.targets) for c in distinct)

    def padded(rows: Sequence[Any]) -> list[Any]:
        return [*rows, *[rows[-1]] * (width - len(rows))]

    longest = max(distinct, key=lambda c: len(c.targets)).schedule
    return (
        np.array([padded(c.targets) for c in distinct], dtype=float),
        np.array([len(c.targets) - 1 for c in distinct], dtype=np.int64),
        np.array(longest.switch_thresholds, dtype=float),
        np.array([padded(c.schedule.legs) for c in distinct], dtype=float),
        np.array([c.obs_gains for c in distinct], dtype=float),
        np.array([padded(c.segment_info) for c in distinct], dtype=float),
        np.array([index[id(c)] for c in conditions], dtype=np.int64),
    )


def observed_wind(wind: WindModel, t: float) -> tuple[float, float]:
    """The inertial wind ``(W1, W3)`` an observation at time ``t`` (since the episode start)
    sees: the mean wind, or the gusty wind's sample."""
    if not wind.has_gusts:
        return wind.mean
    sample = wind.inertial(t)
    return float(sample[0]), float(sample[1])


def observation_buffers(m: int) -> tuple[np.ndarray, ...]:
    """The outputs of :func:`observe_rows` for ``m`` rows: the observations (m, 22) float32,
    the segments (int64), V_a, xi, the path deviations and the :data:`TARGET_INFO_KEYS`
    entries (m, 7)."""
    return (np.empty((m, OBS_DIM), dtype=np.float32), np.empty(m, dtype=np.int64),
            np.empty(m), np.empty(m), np.empty(m), np.empty((m, SEGMENT_INFO_SIZE)))


def target_entries(targets: Sequence[Any]) -> dict[str, Any]:
    """The info's target entries (:data:`TARGET_INFO_KEYS`) of one segment's ``targets`` (a
    row of the tables' ``segment_info``), or of many (its columns)."""
    return dict(zip(TARGET_INFO_KEYS, targets, strict=True))


def step_info(
    time: Any, state: Any, segment: Any, targets: Mapping[str, Any], V_a: Any, xi: Any,
    dev: Any, position: Any, control: Any, diverged: Any, measured: Any, applied: Any,
) -> dict[str, Any]:
    """A step's info (:data:`INFO_KEYS`; the env manual's Info) of one env, or of many
    batched along the first axis (then every argument an array): ``targets`` the
    :func:`target_entries` of the segment in force, ``V_a`` the airspeed, ``xi`` the glide
    angle [rad], ``dev`` the path deviation, ``measured`` the measured channels, ``applied``
    the applied control (the action mode's inputs)."""
    xi_deg = np.degrees(xi) if isinstance(xi, np.ndarray) else math.degrees(xi)
    return {
        "time": time, "state": state, "segment": segment, **targets,
        "glide_angle_deg": xi_deg, "glide_angle_rad": xi, "airspeed": V_a,
        "glide_angle_error_deg": xi_deg - targets["target_glide_angle_deg"],
        "airspeed_error": V_a - targets["target_airspeed"],
        "position": position, "path_deviation": dev, "control": control,
        "measured_state": measured, "applied_control": applied, "diverged": diverged,
    }


# ------------------------------------------------------------------------ state layouts
@jit
def accel_substep(x: tuple, U: tuple, k: Any, w0: Any, wm: Any, w1: Any, h: float) -> tuple:
    """:func:`~airship_gym.airship.glide_rk4.rk4_substep_accel` with ``COMPILED_MATH``: a
    compiled call of its own (one per wind form: a sample, or ``None`` for still air)."""
    return rk4_substep_accel(x, U, k, w0, wm, w1, h, COMPILED_MATH)


@jit
def force_substep(x: tuple, U: tuple, k: Any, w0: Any, wm: Any, w1: Any, h: float) -> tuple:
    """:func:`~airship_gym.airship.glide_rk4.rk4_substep_force` with ``COMPILED_MATH``."""
    return rk4_substep_force(x, U, k, w0, wm, w1, h, COMPILED_MATH)


def rk4_substep(x: tuple, U: tuple, k: Any, w0: Any, wm: Any, w1: Any, h: float) -> tuple:
    """One RK4 substep of ``x``'s layout: :func:`accel_substep` for 12 components,
    :func:`force_substep` for 11."""
    return (accel_substep if len(x) == 12 else force_substep)(x, U, k, w0, wm, w1, h)


@overload(rk4_substep, inline="always")
def _rk4_substep_of_layout(x, U, k, w0, wm, w1, h):
    if len(x) == 12:
        return lambda x, U, k, w0, wm, w1, h: accel_substep(x, U, k, w0, wm, w1, h)
    return lambda x, U, k, w0, wm, w1, h: force_substep(x, U, k, w0, wm, w1, h)


def state_row(x: np.ndarray, i: int, like: tuple) -> tuple:
    """Row ``i`` of an (m, dim) state array as a tuple of ``like``'s length (dim)."""
    return tuple(float(v) for v in x[i, : len(like)])


@overload(state_row, inline="always")
def _state_row_of_layout(x, i, like):
    if len(like) == 12:
        return lambda x, i, like: (x[i, 0], x[i, 1], x[i, 2], x[i, 3], x[i, 4], x[i, 5],
                                   x[i, 6], x[i, 7], x[i, 8], x[i, 9], x[i, 10], x[i, 11])
    return lambda x, i, like: (x[i, 0], x[i, 1], x[i, 2], x[i, 3], x[i, 4], x[i, 5], x[i, 6],
                               x[i, 7], x[i, 8], x[i, 9], x[i, 10])


def action_row(a: np.ndarray, i: int, like: tuple) -> tuple:
    """Row ``i`` of an (m, k) action array clipped to [-1, 1], a tuple of ``like``'s length."""
    return tuple(min(max(float(v), -1.0), 1.0) for v in a[i, : len(like)])


@overload(action_row, inline="always")
def _action_row_of_layout(a, i, like):
    if len(like) == 2:
        return lambda a, i, like: (min(max(a[i, 0], -1.0), 1.0), min(max(a[i, 1], -1.0), 1.0))
    return lambda a, i, like: (min(max(a[i, 0], -1.0), 1.0), min(max(a[i, 1], -1.0), 1.0),
                               min(max(a[i, 2], -1.0), 1.0))


# ------------------------------------------------------------------------------ task rules
@jit(inline=True)
def control_from_action(a: float, scale: float, bound: float) -> float:
    """The action map of one input: the normalized action ``a`` clipped to [-1, 1], times the
    input's ``scale`` (the env's ``action_scales``), saturated at ``+-bound`` (its
    ``control_bounds``)."""
    return min(max(min(max(a, -1.0), 1.0) * scale, -bound), bound)


@jit(inline=True)
def internal_motion(s: tuple, m_y: float, mdot_q: float) -> tuple[float, ...]:
    """``(r_y1, r_y1', m_q, m_q', r_y3, r_y3')`` from either state layout (``mdot_q``: the
    last u_b, force mode only)."""
    if len(s) == 12:
        return s[4], s[6], s[8], s[9], s[5], s[7]
    q, u, w, r1, r3, G1, G3 = s[1], s[2], s[3], s[4], s[5], s[6], s[7]
    # eq (31): r_y' = Gamma_y/m_y - V + r_y x Omega (longitudinal components)
    return r1, G1 / m_y - u - r3 * q, s[8], mdot_q, r3, G3 / m_y - w + r1 * q


@jit(inline=True)
def air_relative_glide(theta: float, u: float, w: float, W1: float, W3: float,
                       has_wind: bool) -> tuple[float, float]:
    """Airspeed V_a [m/s] and air-relative glide angle xi = theta - alpha [rad] in the
    inertial wind ``(W1, W3)`` (ignored unless ``has_wind``)."""
    if has_wind:
        c, sn = math.cos(theta), math.sin(theta)
        u = u - (c * W1 - sn * W3)  # V_a = V - R^T W (section 2.2)
        w = w - (sn * W1 + c * W3)
    return COMPILED_MATH.hypot(u, w), theta - math.atan2(w, u)


@jit(inline=True)
def glide_observation(
    s: tuple, internal: tuple, V_a: float, xi: float, target: tuple, following: tuple,
    to_switch: float, path_deviation: float, gains: tuple,
) -> tuple[float, ...]:
    """The 22 observation components (the env's docstring table), before clipping.

    ``target`` / ``following`` are the current / next segment's ``(xi_e [rad], V_e, r_y1e,
    m_qe)``; ``gains`` is :func:`observation_gains`. Each division by a scale is a product
    with its reciprocal (the observation is float32).
    """
    inv_V, inv_travel, m_mid, inv_m_half, r_y3, inv_vtravel = gains
    r1, dr1, mq, dmq, r3, dr3 = internal
    xi_e, v_e, r1_e, mq_e = target[0], target[1], target[2], target[3]
    return (
        s[0] * _INV_THETA, s[1] * _INV_Q, s[2] * inv_V, s[3] * inv_V, V_a * inv_V,
        xi * _INV_ANGLE, r1 * inv_travel, dr1 * _INV_BALLAST_RATE, (mq - m_mid) * inv_m_half,
        dmq * _INV_BALLOONET_RATE, (r3 - r_y3) * inv_vtravel, dr3 * _INV_BALLAST_RATE,
        xi_e * _INV_ANGLE, v_e * inv_V, following[0] * _INV_ANGLE, following[1] * inv_V,
        to_switch, (r1 - r1_e) * inv_travel, (mq - mq_e) * inv_m_half,
        path_deviation * _INV_PATH, (xi - xi_e) * _INV_ANGLE_ERROR,
        (V_a - v_e) * _INV_SPEED_ERROR,
    )


def channels_of_observation(obs: np.ndarray, gains: Sequence[float]) -> np.ndarray:
    """The inverse of :func:`glide_observation` on entries 0-11: the channels ``(theta, q, u,
    w, V_a, alpha, r_y1, r_y1', m_q, m_q', r_y3, r_y3')`` (:data:`~airship_gym.tasks.
    airship_arguments.GLIDE_CHANNELS` but the position) an observation was built from
    (float32-rounded; an entry clipped at the observation bound is not recovered)."""
    inv_V, inv_travel, m_mid, inv_m_half, r_y3, inv_vtravel = gains
    o = np.asarray(obs, dtype=float)
    theta = o[0] / _INV_THETA
    return np.array([
        theta, o[1] / _INV_Q, o[2] / inv_V, o[3] / inv_V, o[4] / inv_V,
        theta - o[5] / _INV_ANGLE, o[6] / inv_travel, o[7] / _INV_BALLAST_RATE,
        o[8] / inv_m_half + m_mid, o[9] / _INV_BALLOONET_RATE, o[10] / inv_vtravel + r_y3,
        o[11] / _INV_BALLAST_RATE,
    ])


def observation_gains(
    airspeed: float, travel: float, m_mid: float, m_half: float, r_y3: float,
    vertical_travel: float,
) -> tuple[float, ...]:
    """The per-env factors of :func:`glide_observation`: ``(1/V, 1/ballast_travel, m_mid,
    1/m_half, r_y3, 1/vertical_travel)``."""
    return (1.0 / airspeed, 1.0 / travel, m_mid, 1.0 / m_half, r_y3, 1.0 / vertical_travel)


@jit(inline=True)
def time_to_switch(t: float, end: float, last: bool, segment_duration: float) -> float:
    """Observation 16: time to the next switch / segment_duration in [0, 1] (0 on the last)."""
    return 0.0 if last else min(max((end - t) / segment_duration, 0.0), 1.0)


@jit(inline=True)
def left_envelope(theta: float, r1: float, mq: float, r3: float, limits: tuple) -> bool:
    """Termination test; ``limits`` = ``(max_abs_theta_deg, ballast_travel, m_q low, m_q high,
    params.r_y3, ballast_vertical_travel)``."""
    max_theta, travel, lo, hi, r_y3, vtravel = limits
    return (abs(math.degrees(theta)) > max_theta or abs(r1) > travel or mq < lo or mq > hi
            or abs(r3 - r_y3) > vtravel)


@jit(inline=True)
def within_limits(s: tuple, mdot_q: float, m_y: float, r_y3: float, dev: float) -> bool:
    """The divergence rule (:func:`airship_gym.divergence.within`) on state ``s`` of either
    layout (``mdot_q``: the last u_b, force mode only; ``r_y3`` the nominal vertical ballast
    offset) at path deviation ``dev``: :data:`DIVERGENCE_LIMITS`."""
    r1, dr1, mq, dmq, r3, dr3 = internal_motion(s, m_y, mdot_q)
    return within((s[0], s[1], s[2], s[3], r1, r3 - r_y3, dr1, dr3, mq, dmq, dev),
                  DIVERGENCE_LIMITS)


@jit(inline=True)
def path_deviation_row(b1: float, b3: float, legs: np.ndarray, i: int) -> float:
    """Signed distance [m] from (b1, b3) to condition ``i``'s path ``legs[i]`` (L, 4); positive
    above it (:func:`~airship_gym.airship.glide_path.leg_offset` per leg, the first nearest
    leg wins; :func:`~airship_gym.airship.glide_path.signed_path_deviation` is this loop)."""
    best, best_sign = math.inf, 1.0
    for j in range(legs.shape[1]):
        d2, sign = leg_offset(b1, b3, legs[i, j, 0], legs[i, j, 1], legs[i, j, 2],
                              legs[i, j, 3])
        if d2 < best:
            best, best_sign = d2, sign
    best = math.sqrt(best)
    return best_sign * best


@jit(inline=True)
def segment_of(thresholds: np.ndarray, t: float, last: int) -> int:
    """The segment whose targets apply at time ``t``: ``bisect_right`` on the switch
    thresholds (:meth:`~airship_gym.airship.glide_path.GlideSchedule.segment_index`), clamped
    to the env's ``last`` segment."""
    seg = 0
    while seg < thresholds.shape[0] and thresholds[seg] <= t:
        seg += 1
    return min(seg, last)


@jit(inline=True)
def row_tables(tables: Tables, i: int, seg: int) -> tuple[Any, ...]:
    """Condition ``i``'s table entries at segment ``seg`` as tuples: ``(target (xi_e, V_e,
    r_y1e, m_qe, end time), following (4), observation gains (6), (target glide angle deg,
    target airspeed), is the last segment)`` (scalar reads: no array reference counting)."""
    targets, last, _, _, gains, info, _ = tables
    nxt = min(seg + 1, last[i])
    return (
        (targets[i, seg, 0], targets[i, seg, 1], targets[i, seg, 2], targets[i, seg, 3],
         targets[i, seg, 4]),
        (targets[i, nxt, 0], targets[i, nxt, 1], targets[i, nxt, 2], targets[i, nxt, 3]),
        (gains[i, 0], gains[i, 1], gains[i, 2], gains[i, 3], gains[i, 4], gains[i, 5]),
        (info[i, seg, 0], info[i, seg, 1]),
        seg == last[i],
    )


@jit(inline=True)
def observe_values(
    s: tuple, t: float, mdot_q: float, tables: tuple, dev: float, W1: float, W3: float,
    has_wind: bool, m_y: float, segment_duration: float,
) -> tuple[Any, float, float]:
    """The observation of state ``s`` at time ``t`` (``tables`` from :func:`row_tables`,
    ``dev`` the path deviation, ``(W1, W3)`` the inertial wind then): ``(20 values before
    clipping, V_a, xi)``."""
    target, following, gains, _, is_last = tables
    V_a, xi = air_relative_glide(s[0], s[2], s[3], W1, W3, has_wind)
    values = glide_observation(
        s, internal_motion(s, m_y, mdot_q), V_a, xi,
        (target[0], target[1], target[2], target[3]), following,
        time_to_switch(t, target[4], is_last, segment_duration), dev, gains,
    )
    return values, V_a, xi


@jit(inline=True)
def stage_wind(winds: np.ndarray, i: int, j: int, stage: int) -> tuple[float, ...]:
    """The inertial wind sample of env ``i``'s substep ``j`` at ``stage`` (0, 1, 2)."""
    return (winds[i, j, stage, 0], winds[i, j, stage, 1], winds[i, j, stage, 2],
            winds[i, j, stage, 3])


# ------------------------------------------------------------------- the realistic plant
@jit(inline=True)
def measured_channels(s: tuple, mdot_q: float, m_y: float, V_a: float, xi: float
                      ) -> tuple[float, ...]:
    """The physical channels the sensors measure (:data:`~airship_gym.tasks.
    airship_arguments.GLIDE_CHANNELS`) of state ``s`` with airspeed ``V_a`` and glide angle
    ``xi`` (:func:`air_relative_glide`): ``(theta, q, u, w, V_a, alpha = theta - xi, r_y1,
    r_y1', m_q, m_q', r_y3, r_y3', b1, b3)``."""
    r1, dr1, mq, dmq, r3, dr3 = internal_motion(s, m_y, mdot_q)
    return (s[0], s[1], s[2], s[3], V_a, s[0] - xi, r1, dr1, mq, dmq, r3, dr3, s[-2], s[-1])


@jit(inline=True)
def sense(ch: tuple, s: tuple, rp: np.ndarray, rs: np.ndarray, j: int, base: int,
          z: np.ndarray) -> tuple[float, ...]:
    """The true channels ``ch`` of state ``s`` after plant step ``j`` into the sensor ring,
    and the measurement then (:func:`airship_gym.realism.kernels.measure`; the episode
    started at ``base``, noise ``z``). In acceleration mode r_y3 is fixed (not measured):
    its channels stay the true ones."""
    record_state(rp, rs, j, ch)
    o = measure(rp, rs, j, base, z)
    if len(s) == 12:
        return (rs[o], rs[o + 1], rs[o + 2], rs[o + 3], rs[o + 4], rs[o + 5], rs[o + 6],
                rs[o + 7], rs[o + 8], rs[o + 9], ch[10], ch[11], rs[o + 12], rs[o + 13])
    return (rs[o], rs[o + 1], rs[o + 2], rs[o + 3], rs[o + 4], rs[o + 5], rs[o + 6],
            rs[o + 7], rs[o + 8], rs[o + 9], rs[o + 10], rs[o + 11], rs[o + 12], rs[o + 13])


@jit(inline=True)
def measured_observation(
    ch: tuple, t: float, tables: tuple, legs: np.ndarray, ci: int, segment_duration: float,
) -> tuple[float, ...]:
    """The observation values (:func:`glide_observation`) of the measured channels ``ch``
    at time ``t`` (``tables`` from :func:`row_tables`): the glide angle ``theta - alpha``
    and the path deviation of the measured position."""
    target, following, gains, _, is_last = tables
    return glide_observation(
        ch, (ch[6], ch[7], ch[8], ch[9], ch[10], ch[11]), ch[4], ch[0] - ch[5],
        (target[0], target[1], target[2], target[3]), following,
        time_to_switch(t, target[4], is_last, segment_duration),
        path_deviation_row(ch[12], ch[13], legs, ci), gains,
    )


@jit(inline=True)
def applied_inputs(U: tuple, rp: np.ndarray, rs: np.ndarray, j: int) -> tuple:
    """The model inputs ``U`` (3) commanded over plant step ``j`` through the actuator model
    of the realistic-plant rows ``rp`` / ``rs`` (:func:`airship_gym.realism.kernels.actuate`;
    ``U`` itself without one)."""
    if not actuating(rp):
        return U
    return (actuate(rp, rs, j, 0, U[0]), actuate(rp, rs, j, 1, U[1]),
            actuate(rp, rs, j, 2, U[2]))


CONSTANTS_SIZE = 29
"""Floats of a :class:`~airship_gym.airship.longitudinal.LongitudinalConstants` row
(:func:`constants_row`)."""


def constants_row(k: LongitudinalConstants) -> np.ndarray:
    """``k`` as a float row (its :class:`~airship_gym.airship.aerodynamics.AeroConstants`
    inline, the Munk flag 0 / 1): a vector env's per-row plant model
    (:func:`constants_of_row`)."""
    return np.array([*k[:14], *k.aero, *k[15:]], dtype=float)


@jit(inline=True)
def constants_of_row(c: np.ndarray, i: int) -> LongitudinalConstants:
    """Row ``i`` of :func:`constants_row` rows ``c`` as the record."""
    aero = AeroConstants(c[i, 14], c[i, 15], c[i, 16], c[i, 17], c[i, 18], c[i, 19],
                         c[i, 20], c[i, 21], c[i, 22], c[i, 23], c[i, 24])
    return LongitudinalConstants(
        c[i, 0], c[i, 1], c[i, 2], c[i, 3], c[i, 4], c[i, 5], c[i, 6], c[i, 7], c[i, 8],
        c[i, 9], c[i, 10], c[i, 11] != 0.0, c[i, 12], c[i, 13], aero, c[i, 25], c[i, 26],
        c[i, 27], c[i, 28])


def row_model(consts: Any, k: Any, p: GlideTask, i: int) -> tuple[Any, GlideTask]:
    """Sub-env ``i``'s plant model and step record: ``(k, p)`` itself, or with per-row
    model rows ``consts`` (an array: each episode's model error) row ``i``'s constants and
    ``p`` with their ballast mass."""
    if not isinstance(consts, np.ndarray):
        return k, p
    k = LongitudinalConstants(*constants_row_values(consts[i]))
    return k, p._replace(m_y=k.m_y)


def constants_row_values(row: np.ndarray) -> tuple[Any, ...]:
    """:func:`constants_of_row` in Python (the record's fields of one row)."""
    v = [float(x) for x in row]
    return (*v[:11], v[11] != 0.0, v[12], v[13], AeroConstants(*v[14:25]), *v[25:])


@overload(row_model, inline="always")
def _row_model_of_type(consts, k, p, i):
    if isinstance(consts, types.Array):
        def per_row(consts, k, p, i):
            c = constants_of_row(consts, i)
            return c, GlideTask(p.dt, p.substeps, p.segment_duration, c.m_y, p.limits,
                                p.tolerances, p.scales, p.bounds)
        return per_row
    return lambda consts, k, p, i: (k, p)


def shared_constants(consts: Any) -> Any:
    """The model constants every row shares: Table 1's (``consts`` None), ``consts``, or
    none (0) with per-row model rows (an array, :func:`row_model`)."""
    if consts is None:
        return TABLE1_CONSTANTS
    return 0 if isinstance(consts, np.ndarray) else consts


@overload(shared_constants, inline="always")
def _shared_constants_of_type(consts):
    if consts is None or isinstance(consts, types.NoneType):
        return lambda consts: TABLE1_CONSTANTS
    if isinstance(consts, types.Array):
        return lambda consts: 0
    return lambda consts: consts


# ------------------------------------------------------------------------------ the step
@jit(inline=True)
def step_row(
    s: tuple, act: tuple, U: tuple, mdot_q: float, step: int, p: GlideTask, consts: Any,
    tables: tuple, legs: np.ndarray, ci: int, gusty: bool, winds: np.ndarray, i: int,
    W1: float, W3: float, has_wind: bool, duration: float,
) -> tuple[Any, ...]:
    """One env's step from its clipped action ``act`` and inputs ``U`` to the absolute step
    count ``step`` (time ``step * p.dt`` on the schedule's clock; ``duration`` is the time
    the episode ends at); ``tables`` are :func:`row_tables` at that step's segment,
    ``legs[ci]`` its path, ``winds[i]`` (substeps, 3, 4) its RK4 stage winds if ``gusty``
    (else its mean wind ``(W1, W3)``), ``(W1, W3)`` the inertial wind after the step (the
    observation's). RK4, observation, reward (the termination penalty included) and
    envelope test; the step diverged when the state it reached breaks :func:`within_limits`.
    Returns ``(state kept, m_q' kept, observation values (of the kept state when the step
    diverged: the caller keeps the last observation), V_a, xi, path deviation, reward,
    terminated, within the limits)``."""
    dt, m_y, limits, tolerances = p.dt, p.m_y, p.limits, p.tolerances
    h = dt / p.substeps
    new = s
    still = not gusty and W1 == 0.0 and W3 == 0.0
    for j in range(p.substeps):
        if still:  # the rates' still-air form (~10 % faster compiled than a zero sample)
            new = rk4_substep(new, U, consts, None, None, None, h)
            continue
        if gusty:
            w0, wm, w1 = (stage_wind(winds, i, j, 0), stage_wind(winds, i, j, 1),
                          stage_wind(winds, i, j, 2))
        else:
            w0 = wm = w1 = (W1, W3, 0.0, 0.0)
        new = rk4_substep(new, U, consts, w0, wm, w1, h)
    mdot_new = U[2] if len(act) == 3 else mdot_q  # force mode: m_q' is the input u_b
    dev = path_deviation_row(new[-2], new[-1], legs, ci)
    ok = within_limits(new, mdot_new, m_y, limits[4], dev)
    if ok:
        s, mdot_q = new, mdot_new
    else:
        dev = path_deviation_row(s[-2], s[-1], legs, ci)
    values, V_a, xi = observe_values(s, step * dt, mdot_q, tables, dev, W1, W3, has_wind, m_y,
                                     p.segment_duration)
    target_deg, target_speed = tables[3]
    reward = glide_step_reward(math.degrees(xi) - target_deg, V_a - target_speed, dev, act,
                               dt, tolerances[0], tolerances[1])
    trim_weight, quadratic_weight = tolerances[2], tolerances[3]
    if trim_weight > 0.0:  # the masses' distance to the equilibrium (observations 17-18)
        reward -= dt * trim_weight * glide_trim_cost(values[17], values[18])
    if quadratic_weight > 0.0:
        reward -= dt * quadratic_weight * glide_quadratic_cost(math.degrees(xi) - target_deg)
    r1, _, mq, _, r3, _ = internal_motion(s, m_y, mdot_q)
    lost = not ok or left_envelope(s[0], r1, mq, r3, limits)
    if lost:
        if not ok:  # a diverged step costs the worst rate
            reward = -dt * (glide_loss_cost_rate(len(act)) + 2.0 * trim_weight
                            + GLIDE_QUADRATIC_CAP * quadratic_weight)
        reward += glide_termination_penalty(duration - step * dt, len(act), trim_weight,
                                            quadratic_weight)
    return s, mdot_q, values, V_a, xi, dev, reward, lost, ok


@jit(inline=True)
def is_truncated(lost: bool, step: int, end_step: int) -> bool:
    """The episode's time limit: the absolute step ``end_step`` (the episode's end on the
    schedule's clock) reached and not lost."""
    return not lost and step >= end_step


@jit(inline=True)
def inputs_of(control: np.ndarray, i: int, k: int) -> tuple[float, float, float]:
    """The model inputs of row ``i``'s control: ``(U_y1, 0, U_b)`` in acceleration mode
    (``k = 2``: U_y3 = 0, r_y3 fixed), ``(u_y1, u_y3, u_b)`` in force mode."""
    if k == 2:
        return control[i, 0], 0.0, control[i, 1]
    return control[i, 0], control[i, 1], control[i, 2]


@jit(inline=True)
def write_observation(obs: np.ndarray, j: int, values: tuple) -> None:
    """Row ``j`` of ``obs``: the observation of ``values`` (each clipped,
    :func:`~airship_gym.elementwise.obs_entry`)."""
    for c in range(len(values)):
        obs[j, c] = obs_entry(values[c])


@jit(inline=True)
def observed_state(
    s: tuple, t: float, mdot_q: float, ci: int, tables: Tables, W1: float, W3: float,
    has_wind: bool, p: GlideTask,
) -> tuple[Any, ...]:
    """The observation of state ``s`` at time ``t`` (condition ``ci``, in the inertial wind
    ``(W1, W3)``): ``(values, segment, V_a, xi, path deviation)``."""
    _, last, thresholds, legs, _, _, _ = tables
    seg = segment_of(thresholds, t, last[ci])
    dev = path_deviation_row(s[-2], s[-1], legs, ci)
    values, V_a, xi = observe_values(s, t, mdot_q, row_tables(tables, ci, seg), dev, W1, W3,
                                     has_wind, p.m_y, p.segment_duration)
    return values, seg, V_a, xi, dev


@jit(inline=True)
def observe_row(
    s: tuple, t: float, mdot_q: float, j: int, ci: int, tables: Tables, wind: np.ndarray,
    has_wind: bool, p: GlideTask, obs: np.ndarray, seg: np.ndarray, V_a: np.ndarray,
    xi: np.ndarray, dev: np.ndarray, segment_info: np.ndarray,
) -> None:
    """:func:`observed_state` into output row ``j`` (the inertial wind ``wind[j]``), with the
    segment's info columns."""
    values, seg[j], V_a[j], xi[j], dev[j] = observed_state(
        s, t, mdot_q, ci, tables, wind[j, 0], wind[j, 1], has_wind, p)
    write_observation(obs, j, values)
    segment_info[j] = tables[5][ci, seg[j]]


@jit
def observe_rows(
    x: np.ndarray, like: tuple, idx: np.ndarray, steps: np.ndarray, mdot_q: np.ndarray,
    tables: Tables, wind: np.ndarray, has_wind: np.ndarray, p: GlideTask, obs: np.ndarray,
    seg: np.ndarray, V_a: np.ndarray, xi: np.ndarray, dev: np.ndarray,
    segment_info: np.ndarray,
) -> None:
    """Observations (and info columns) of sub-envs ``idx`` at absolute steps ``steps``:
    output row ``j`` and ``x[j]``, ``steps[j]``, ``mdot_q[j]``, ``wind[j]`` (the inertial wind
    then) are sub-env ``idx[j]``'s; ``like`` a state tuple of the layout."""
    for j in range(idx.shape[0]):
        i = idx[j]
        observe_row(state_row(x, j, like), steps[j] * p.dt, mdot_q[j], j, tables[6][i], tables,
                    wind, has_wind[i], p, obs, seg, V_a, xi, dev, segment_info)


@jit(inline=True)
def started_state(
    s: tuple, step: int, ci: int, tables: Tables, W1: float, W3: float, has_wind: bool,
    p: GlideTask, rp: np.ndarray, rs: np.ndarray, z: np.ndarray,
) -> tuple[Any, ...]:
    """An episode start in state ``s`` at step ``step``: :func:`observed_state` and the
    measured channels; with a sensor model in the realistic-plant rows ``rp`` / ``rs`` (the
    episode's fresh rows), the observation is the measurement's (noise ``z``). Returns
    ``(values, segment, V_a, xi, path deviation, channels)``."""
    t = step * p.dt
    values, seg, V_a, xi, dev = observed_state(s, t, 0.0, ci, tables, W1, W3, has_wind, p)
    ch = measured_channels(s, 0.0, p.m_y, V_a, xi)
    if sensing(rp):
        ch = sense(ch, s, rp, rs, step, step, z)
        values = measured_observation(ch, t, row_tables(tables, ci, seg), tables[3], ci,
                                      p.segment_duration)
    return values, seg, V_a, xi, dev, ch


@jit(inline=True)
def start_row(
    s: tuple, step: int, j: int, ci: int, tables: Tables, wind: np.ndarray, has_wind: bool,
    p: GlideTask, obs: np.ndarray, seg: np.ndarray, V_a: np.ndarray, xi: np.ndarray,
    dev: np.ndarray, segment_info: np.ndarray, rp: np.ndarray, rs: np.ndarray, z: np.ndarray,
    measured: np.ndarray,
) -> None:
    """:func:`started_state` into output row ``j`` (the inertial wind ``wind[j]``), the
    measured channels into ``measured[j]``."""
    values, seg[j], V_a[j], xi[j], dev[j], ch = started_state(
        s, step, ci, tables, wind[j, 0], wind[j, 1], has_wind, p, rp, rs, z)
    write_observation(obs, j, values)
    segment_info[j] = tables[5][ci, seg[j]]
    for c in range(MEASURED_SIZE):
        measured[j, c] = ch[c]


@jit
def start_rows(
    x: np.ndarray, like: tuple, idx: np.ndarray, steps: np.ndarray, tables: Tables,
    wind: np.ndarray, has_wind: np.ndarray, p: GlideTask, consts: Any, obs: np.ndarray,
    seg: np.ndarray, V_a: np.ndarray, xi: np.ndarray, dev: np.ndarray,
    segment_info: np.ndarray, rp: np.ndarray, rs: np.ndarray, z: np.ndarray,
    measured: np.ndarray,
) -> None:
    """The episode starts of sub-envs ``idx`` (:func:`start_row` of each; rows ``j`` as
    :func:`observe_rows`, ``rp`` / ``rs`` / ``z`` / ``measured`` (m, .) theirs too;
    ``consts`` as :func:`advance_rows`'s, for the ballast mass of each row's plant)."""
    for j in range(idx.shape[0]):
        i = idx[j]
        pi = row_model(consts, None, p, i)[1]
        start_row(state_row(x, j, like), steps[j], j, tables[6][i], tables, wind,
                  has_wind[i], pi, obs, seg, V_a, xi, dev, segment_info, plant_row(rp, j),
                  plant_row(rs, j), plant_row(z, j),
                  measured)


@jit
def single_start(
    s: tuple, step: int, task_fields: tuple, tables: Tables, W1: float, W3: float,
    has_wind: bool, rp: np.ndarray, rs: np.ndarray, z: np.ndarray, obs: np.ndarray,
    measured: np.ndarray,
) -> tuple[int, float, float, float]:
    """The single env's episode start (:func:`started_state` of condition 0): the
    observation into ``obs`` (22,), the measured channels into ``measured`` (14,); returns
    ``(segment, V_a, xi, path deviation)``."""
    values, seg, V_a, xi, dev, ch = started_state(s, step, 0, tables, W1, W3, has_wind,
                                                  GlideTask(*task_fields), rp, rs, z)
    for c in range(len(values)):
        obs[c] = obs_entry(values[c])
    for c in range(MEASURED_SIZE):
        measured[c] = ch[c]
    return seg, V_a, xi, dev


@jit(inline=True)
def sensed_row(
    s: tuple, mdot_q: float, values: tuple, step: int, base: int, p: GlideTask, rt: tuple,
    legs: np.ndarray, ci: int, V_a: float, xi: float, rp: np.ndarray, rs: np.ndarray,
    z: np.ndarray,
) -> tuple[Any, Any]:
    """After a step to ``step`` (the episode started at ``base``; ``rt`` the
    :func:`row_tables` then; ``V_a``, ``xi`` of the state ``s`` reached): ``(observation
    values, measured channels)``, the step's true ``values`` and channels without a sensor
    model, else those of the measurement
    (:func:`sense`, :func:`measured_observation`)."""
    ch = measured_channels(s, mdot_q, p.m_y, V_a, xi)
    if not sensing(rp):
        return values, ch
    ch = sense(ch, s, rp, rs, step, base, z)
    return measured_observation(ch, step * p.dt, rt, legs, ci, p.segment_duration), ch


@jit
def single_step(
    s: tuple, act: tuple, mdot_q: float, step: int, task_fields: tuple, consts: Any,
    tables: Tables, gusty: bool, winds: np.ndarray, W1: float, W3: float, has_wind: bool,
    duration: float, end_step: int, base: int, obs: np.ndarray, out: np.ndarray,
) -> tuple[Any, ...]:
    """:func:`realistic_single_step` of the ideal plant (sensors and actuators off: the
    rows are made here, three arguments fewer to unbox per call)."""
    rp = np.zeros(REALISM_HEADER)
    return single_step_rows(s, act, mdot_q, step, task_fields, consts, tables, gusty, winds,
                            W1, W3, has_wind, duration, end_step, base, rp, rp[:1], rp[:0], obs,
                            out)


@jit
def realistic_single_step(
    s: tuple, act: tuple, mdot_q: float, step: int, task_fields: tuple, consts: Any,
    tables: Tables, gusty: bool, winds: np.ndarray, W1: float, W3: float, has_wind: bool,
    duration: float, end_step: int, base: int, rp: np.ndarray, rs: np.ndarray, z: np.ndarray,
    obs: np.ndarray, out: np.ndarray,
) -> tuple[Any, ...]:
    """:func:`single_step_rows` of a realistic plant (rows ``rp``, ``rs``, noise ``z``)."""
    return single_step_rows(s, act, mdot_q, step, task_fields, consts, tables, gusty, winds,
                            W1, W3, has_wind, duration, end_step, base, rp, rs, z, obs, out)


def action_control(act: tuple, p: GlideTask) -> tuple[float, ...]:
    """The command of the clipped action ``act`` (:func:`control_from_action` per input)."""
    return tuple(control_from_action(a, c, b) for a, c, b in
                 zip(act, p.scales, p.bounds, strict=True))


@overload(action_control)  # (not inlined: numba 0.68 lost the lag's writes of applied_inputs)
def _action_control_of_layout(act, p):
    if len(act) == 2:
        return lambda act, p: (control_from_action(act[0], p.scales[0], p.bounds[0]),
                               control_from_action(act[1], p.scales[1], p.bounds[1]))
    return lambda act, p: (control_from_action(act[0], p.scales[0], p.bounds[0]),
                           control_from_action(act[1], p.scales[1], p.bounds[1]),
                           control_from_action(act[2], p.scales[2], p.bounds[2]))


def model_inputs(control: tuple) -> tuple[float, float, float]:
    """The model inputs of a command: ``(U_y1, 0, U_b)`` in acceleration mode (``control``
    of 2: U_y3 = 0, r_y3 fixed), ``(u_y1, u_y3, u_b)`` in force mode."""
    return (control[0], 0.0, control[1]) if len(control) == 2 else tuple(control)


@overload(model_inputs)
def _model_inputs_of_layout(control):
    if len(control) == 2:
        return lambda control: (control[0], 0.0, control[1])
    return lambda control: control


@jit(inline=True)
def single_step_rows(
    s: tuple, act: tuple, mdot_q: float, step: int, task_fields: tuple, consts: Any,
    tables: Tables, gusty: bool, winds: np.ndarray, W1: float, W3: float, has_wind: bool,
    duration: float, end_step: int, base: int, rp: np.ndarray, rs: np.ndarray, z: np.ndarray,
    obs: np.ndarray, out: np.ndarray,
) -> tuple[Any, ...]:
    """:func:`step_row` for the single env (condition 0 of ``tables``, ``winds[0]``; the
    clipped action ``act``; the episode started at step ``base`` and ends at step
    ``end_step``, time ``duration``); returns ``(state kept, m_q' kept, segment, V_a, xi,
    path deviation, reward, terminated, truncated, within the limits, command)`` and writes
    the observation into ``obs`` (22,) float32 (unless the step diverged) and into ``out``
    (17,) the measured channels, then the applied inputs (3, :func:`applied_inputs`).
    ``task_fields`` is ``tuple(GlideTask)`` (numba types a plain tuple faster than a
    NamedTuple; the record is rebuilt here); ``rp`` / ``rs`` / ``z``: the realistic-plant
    rows and this step's sensor noise."""
    p = GlideTask(*task_fields)
    k = TABLE1_CONSTANTS if consts is None else consts
    _, last, thresholds, legs, _, _, _ = tables
    seg = segment_of(thresholds, step * p.dt, last[0])
    rt = row_tables(tables, 0, seg)
    control = action_control(act, p)
    V = applied_inputs(model_inputs(control), rp, rs, step - 1)
    s, mdot_q, values, V_a, xi, dev, reward, lost, ok = step_row(
        s, act, V, mdot_q, step, p, k, rt, legs, 0, gusty, winds, 0, W1, W3, has_wind,
        duration)
    values, ch = sensed_row(s, mdot_q, values, step, base, p, rt, legs, 0, V_a, xi, rp, rs,
                            z)
    if ok:
        for c in range(len(values)):
            obs[c] = obs_entry(values[c])
    for c in range(MEASURED_SIZE):
        out[c] = ch[c]
    for c in range(INPUT_SIZE):
        out[MEASURED_SIZE + c] = V[c]
    return (s, mdot_q, seg, V_a, xi, dev, reward, lost, is_truncated(lost, step, end_step),
            ok, control)


@jit(nogil=True)
def advance_rows(
    lo: int, hi: int, x: np.ndarray, like: tuple, act_like: tuple, k: np.ndarray, a: np.ndarray,
    p: GlideTask, consts: Any, mdot_q: np.ndarray, obs_prev: np.ndarray, tables: Tables,
    gusty: np.ndarray, winds: np.ndarray, wind: np.ndarray, has_wind: np.ndarray,
    n_steps: np.ndarray, duration: np.ndarray, restart: np.ndarray, starts: np.ndarray,
    start_step: np.ndarray, x_out: np.ndarray, k_out: np.ndarray, mdot_q_out: np.ndarray,
    obs: np.ndarray, reward: np.ndarray, terminated: np.ndarray, truncated: np.ndarray,
    control: np.ndarray, diverged: np.ndarray, seg: np.ndarray, V_a: np.ndarray,
    xi: np.ndarray, dev: np.ndarray, segment_info: np.ndarray, base: np.ndarray,
    rp: np.ndarray, rs: np.ndarray, z: np.ndarray, measured: np.ndarray,
    applied: np.ndarray,
) -> None:
    """:func:`step_row` of rows ``lo <= i < hi`` of ``x`` (N, dim) with action ``a[i]``, into
    the output rows (``segment_info``: the info's 7 target entries of the row's segment).
    ``k`` are the rows' absolute step counts (time ``k * p.dt`` on the schedule's clock),
    ``n_steps`` / ``duration`` the step and time their episodes end at; the command is
    :func:`control_from_action` of ``a`` and ``p``'s scales and bounds. ``like`` /
    ``act_like`` are a state / action tuple of the layout, ``winds`` (N, substeps, 3, 4) the
    stage winds of the ``gusty`` rows, ``wind`` (N, 2) the inertial wind after the step (the
    observation's; the mean wind of the others), ``obs_prev`` the observations diverged rows
    keep. Rows with ``restart[i]`` start an episode from ``starts[i]`` at step
    ``start_step[i]`` instead (a next-step autoreset: reward 0, not done, zero control;
    ``wind[i]`` then the wind at the start). ``consts``: the model constants (None: Table
    1's), or with model error (N, :data:`CONSTANTS_SIZE`) rows of each sub-env's plant
    (:func:`row_model`). ``base`` the rows' episode-start steps (the restarting rows':
    ``start_step``), ``rp`` (N, P) / ``rs`` (N, S) their realistic-plant rows (a restarting
    row's ``rs`` already fresh), ``z`` (N, 14) or (N, 0) their sensor noise; ``measured``
    (N, 14) / ``applied`` (N, k) receive the measured channels and the applied control.
    Without the GIL: threads may run disjoint row ranges at once."""
    # every other array argument too: no reference count (atomic, shared by the threads)
    x, k, a, mdot_q = borrowed(x), borrowed(k), borrowed(a), borrowed(mdot_q)
    gusty, wind = borrowed(gusty), borrowed(wind)
    has_wind, n_steps = borrowed(has_wind), borrowed(n_steps)
    duration, restart = borrowed(duration), borrowed(restart)
    starts, start_step = borrowed(starts), borrowed(start_step)
    x_out, k_out = borrowed(x_out), borrowed(k_out)
    mdot_q_out, reward = borrowed(mdot_q_out), borrowed(reward)
    terminated, truncated = borrowed(terminated), borrowed(truncated)
    control, diverged = borrowed(control), borrowed(diverged)
    seg, V_a = borrowed(seg), borrowed(V_a)
    xi, dev, segment_info = borrowed(xi), borrowed(dev), borrowed(segment_info)
    base, rp, rs, z = borrowed(base), borrowed(rp), borrowed(rs), borrowed(z)
    measured, applied = borrowed(measured), borrowed(applied)
    k_model = shared_constants(consts)
    tables = (borrowed(tables[0]), borrowed(tables[1]), borrowed(tables[2]),
              borrowed(tables[3]), borrowed(tables[4]), borrowed(tables[5]),
              borrowed(tables[6]))
    winds, obs, obs_prev = borrowed(winds), borrowed(obs), borrowed(obs_prev)
    _, last, thresholds, legs, _, info, config_of = tables
    n_act = a.shape[1]
    for i in range(lo, hi):
        ci = config_of[i]
        k_i, p_i = row_model(consts, k_model, p, i)
        rpi, rsi, zi = plant_row(rp, i), plant_row(rs, i), plant_row(z, i)
        if restart[i]:
            s = state_row(starts, i, like)
            start_row(s, start_step[i], i, ci, tables, wind, has_wind[i], p_i, obs, seg, V_a,
                      xi, dev, segment_info, rpi, rsi, zi, measured)
            for c in range(len(s)):
                x_out[i, c] = s[c]
            for c in range(n_act):
                control[i, c] = applied[i, c] = 0.0
            k_out[i] = start_step[i]
            mdot_q_out[i] = reward[i] = 0.0
            terminated[i] = truncated[i] = diverged[i] = False
            continue
        act = action_row(a, i, act_like)
        for c in range(len(act)):
            control[i, c] = control_from_action(act[c], p.scales[c], p.bounds[c])
        step = k[i] + 1
        k_out[i] = step
        seg[i] = segment_of(thresholds, step * p.dt, last[ci])
        rt = row_tables(tables, ci, seg[i])
        U = applied_inputs(inputs_of(control, i, n_act), rpi, rsi, step - 1)
        s, mdot_q_out[i], values, V_a[i], xi[i], dev[i], reward[i], lost, ok = step_row(
            state_row(x, i, like), act, U, mdot_q[i], step, p_i, k_i, rt, legs, ci, gusty[i],
            winds, i, wind[i, 0], wind[i, 1], has_wind[i], duration[i])
        values, ch = sensed_row(s, mdot_q_out[i], values, step, base[i], p_i, rt, legs, ci,
                                V_a[i], xi[i], rpi, rsi, zi)
        for c in range(MEASURED_SIZE):
            measured[i, c] = ch[c]
        applied[i, 0] = U[0]
        if n_act == 2:  # acceleration mode: (U_y1, U_b)
            applied[i, 1] = U[2]
        else:
            applied[i, 1], applied[i, 2] = U[1], U[2]
        if ok:
            write_observation(obs, i, values)
        else:
            obs[i] = obs_prev[i]
        for c in range(len(s)):
            x_out[i, c] = s[c]
        terminated[i] = lost
        truncated[i] = is_truncated(lost, step, n_steps[i])
        diverged[i] = not ok
        segment_info[i] = info[ci, seg[i]]
