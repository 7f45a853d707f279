"""The 6-DOF airship's 3-D path task (Liu, Wu & Hu 2010), every rule written once.

A frozen record of the shared constants (:class:`SixdofTask`), the per-condition tables
(:data:`Tables`, built by :func:`task_tables` from validated single envs: each segment's
targets and heading, its info entries and path leg, the airspeed), the start-state design
(:func:`start_design` / :func:`start_state`: the first segment's trim yawed to its heading,
designed once per configuration) and plain scalar functions: the input map
(:func:`model_inputs`), the divergence rule (:func:`within_limits`), the air data, info and
observation of a state (:func:`observe_row`), the envelope test (:func:`left_envelope`) and
the step (:func:`step_row`: the compiled RK4 of the one 6-DOF right-hand side,
:func:`airship_gym.airship.sixdof_rates.transformed_rk4_step`, with its SO(3) projection,
then the divergence rule, the observation, the reward of :mod:`airship_gym.metrics` with its
termination penalty and divergence cost, termination and truncation). Every runtime is a
call or a loop around :func:`step_row`: :func:`single_step` / :func:`single_observe` (the
ideal plant) and :func:`single_step_plant` / :func:`single_start` (a realistic plant) for
:class:`~airship_gym.envs.airship_6dof.Airship6DOFEnv`, :func:`advance_rows` (with next-step
autoresets) / :func:`observe_rows` for :class:`~airship_gym.envs.airship_6dof_vector.
Airship6DOFVectorEnv`.

The step writes its ``info`` as one row of floats, :data:`INFO` (an
:class:`~airship_gym.tasks.info_layout.InfoLayout`: the single env reads it with
:meth:`~airship_gym.tasks.info_layout.InfoLayout.reader`, the vector env with
:meth:`~airship_gym.tasks.info_layout.InfoLayout.read_rows`). Actions are padded to
:data:`MAX_ACTION_DIM` entries with zeros (one compiled step for every action layout; a zero
adds nothing to the effort term), ``p.action_dim`` of them real.

Realistic plant (:mod:`airship_gym.realism`, rows ``rp`` / ``rs`` per env): the plant step is
the control period; the physical control passes the actuator model before the RK4
(:func:`applied_control`), the true channels (:data:`N_CHANNELS`, written by
:func:`observe_row` into ``info["measured_state"]``) enter the sensor ring after the step and
the observation is built from the measurement (:func:`measured`, :func:`observe_measured`);
a model-error episode's constants are a :func:`constants_row`. Reward, termination and info
stay on the true state.

Wind: the RK4 stage winds ``(W1, W2, W3, dW1, dW2, dW3)`` at the start, middle and end of
every substep, (substeps, 3, 6) per env, are the mean wind or a gusty wind's samples drawn
in Python (:meth:`~airship_gym.wind.WindModel3D.inertial`) before the step, as the inertial
wind after the step (the air data's).
"""

from __future__ import annotations

import math
from collections.abc import Sequence
from typing import Any, NamedTuple

import numpy as np

from airship_gym import metrics
from airship_gym.airship import sixdof as sd
from airship_gym.airship.parameters import TABLE1
from airship_gym.airship.path_3d import compiled_wrap_angle, nearest_leg_deviation
from airship_gym.airship.sixdof_rates import (
    SixdofConstants,
    sixdof_constants,
    transformed_rk4_step,
)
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
from airship_gym.elementwise import clip, norm2, norm3, obs_entry
from airship_gym.jit import borrowed, jit, python_function
from airship_gym.metrics import (
    sixdof_loss_cost_rate,
    sixdof_step_reward,
    sixdof_termination_penalty,
    sixdof_trim_cost,
)
from airship_gym.realism import layout as plant_layout
from airship_gym.realism.kernels import (
    actuate,
    actuating,
    measure,
    plant_row,
    record_state,
    sensing,
)
from airship_gym.tasks.airship_arguments import (
    MAX_SIXDOF_ACTIONS,
    SIXDOF_CHANNELS,
    SIXDOF_INPUTS,
)
from airship_gym.tasks.glide import control_from_action, segment_of, time_to_switch
from airship_gym.tasks.info_layout import InfoField, InfoLayout

# Observation scales (the observation table of Airship6DOFEnv divides by these); the shared
# ones have the glide env's values.
ANGLE_SCALE = 0.5  # rad: roll, pitch, heading error, glide angles, sideslip
RATE_SCALE = 0.1  # rad/s: p, q, r
BALLAST_RATE_SCALE = 0.5  # m/s
BALLOONET_RATE_SCALE = 10.0  # kg/s
PATH_SCALE = metrics.GLIDE_PATH_SCALE  # m
OBS_DIM = 30
STATE_DIM = 26
MAX_ACTION_DIM = MAX_SIXDOF_ACTIONS
"""Actions: 2 or 3 ballast axes, balloonet, elevator, rudder, optional thrust."""
N_CHANNELS = len(SIXDOF_CHANNELS)
"""The measured channels (:data:`~airship_gym.tasks.airship_arguments.SIXDOF_CHANNELS`): b,
(phi, theta, psi), V_a (body), then the state's entries 12-25 (V, Omega, r_y, rdot_y, m_q,
mdot_q)."""
N_INPUTS = len(SIXDOF_INPUTS)
"""The actuated inputs (:data:`~airship_gym.tasks.airship_arguments.SIXDOF_INPUTS`)."""
TAIL = 12
"""The state's entries from ``TAIL`` on are channels ``TAIL - 3`` on."""
WIND_SIZE = 6
"""An inertial wind sample ``(W1, W2, W3, dW1, dW2, dW3)``."""
SEGMENT_INFO = ("target_glide_angle_deg", "target_airspeed", "target_r_y1", "target_m_q",
                "target_theta", "target_u", "target_w", "target_heading_deg")
"""A segment's entries of ``info``."""
INFO_COLUMN, LEG_COLUMN, SEGMENT_SIZE = 6, 14, 20
"""A segment's row of :data:`Tables` ``segments``: its targets ``(xi_e [rad], V_e, r_y1e,
m_qe, end time, psi_e [rad])``, its :data:`SEGMENT_INFO` from ``INFO_COLUMN``, its path leg
``(b1_0, b2_0, b3_0, db1, db2, db3)`` from ``LEG_COLUMN``."""

INFO = InfoLayout((
    InfoField("time"), InfoField("state", STATE_DIM, "array"), InfoField("segment", 1, "int"),
    *(InfoField(name) for name in SEGMENT_INFO),
    InfoField("glide_angle_deg"), InfoField("glide_angle_rad"), InfoField("airspeed"),
    InfoField("glide_angle_error_deg"), InfoField("airspeed_error"), InfoField("roll_deg"),
    InfoField("pitch_deg"), InfoField("heading_deg"), InfoField("heading_error_deg"),
    InfoField("sideslip_deg"), InfoField("position", 3, "tuple"),
    InfoField("path_deviation"), InfoField("lateral_deviation"),
    InfoField("vertical_deviation"), InfoField("control", MAX_ACTION_DIM, "tuple"),
    InfoField("applied_control", MAX_ACTION_DIM, "tuple"),
    InfoField("measured_state", N_CHANNELS, "array"), InfoField("diverged", 1, "bool"),
))
"""The step's ``info`` row, in the env's key order (its manual's Info section)."""
_AT = INFO.offsets  # where the compiled writes go (module constants of the compiled code)
INFO_SIZE = INFO.size

DIVERGENCE_LIMITS = (
    (ATTITUDE_LIMIT,) * 12 + (SPEED_LIMIT,) * 3 + (ANGULAR_RATE_LIMIT,) * 3
    + (BALLAST_OFFSET_LIMIT,) * 3 + (SPEED_LIMIT,) * 3 + (MASS_LIMIT, MASS_RATE_LIMIT)
)
"""Bounds of :func:`within_limits`'s quantities: the state (26) with ``r_y3`` taken from its
nominal value, the position b only finite (it is measured by the path distance,
:data:`~airship_gym.divergence.PATH_DISTANCE_LIMIT`) (:mod:`airship_gym.divergence`)."""
_STATE_LIMITS = (*DIVERGENCE_LIMITS[:20], ATTITUDE_LIMIT, *DIVERGENCE_LIMITS[21:])
""":data:`DIVERGENCE_LIMITS` on the state itself: ``r_y3`` only finite there (its offset from
the nominal value has the bound)."""


TABLE1_CONSTANTS = sixdof_constants(TABLE1)
"""The model constants of Table 1: a compiled step's module constant (``consts=None``: no
per-call typing of a nested tuple, ~2 us of a single step's call)."""


CONSTANTS_SIZE = 48
"""Floats of a :func:`constants_row`."""
NO_CONSTANTS = np.empty(0)
"""The plant-constants row of an env without model error (its task's constants)."""


def constants_row(c: SixdofConstants) -> np.ndarray:
    """``c`` as one float row (:func:`constants_from_row` rebuilds it in compiled code): a
    model-error episode's plant constants, a row per sub-env in the vector env."""
    row = np.array([*c.M, *c.J, *c.M_wf, *c.J_wf, *c.M_f, *c.K1, *c.K2, *c.r_p, c.m_y, c.g,
                    c.m_rest, c.half_rho, c.area, c.volume, *c.coeffs, *c.deltas,
                    float(c.paper_munk)], dtype=float)
    assert row.shape == (CONSTANTS_SIZE,)
    return row


@jit(inline=True)
def _triple(r: np.ndarray, k: int) -> tuple[float, float, float]:
    return (r[k], r[k + 1], r[k + 2])


@jit(inline=True)
def constants_from_row(r: np.ndarray) -> SixdofConstants:
    """The :class:`SixdofConstants` of a :func:`constants_row`."""
    return SixdofConstants(
        _triple(r, 0), _triple(r, 3), _triple(r, 6), _triple(r, 9), _triple(r, 12),
        _triple(r, 15), _triple(r, 18), _triple(r, 21), r[24], r[25], r[26], r[27], r[28],
        r[29], (r[30], r[31], r[32], r[33], r[34], r[35], r[36], r[37], r[38], r[39], r[40],
                r[41]), (r[42], r[43], r[44], r[45], r[46]), r[47] != 0.0)


class SixdofTask(NamedTuple):
    """The step's constants shared by every sub-env, built from an env's validated arguments
    (``m_mid``, ``m_half``: centre and half-width of the balloonet mass range; ``bounds``:
    the action bounds, padded with zeros to :data:`MAX_ACTION_DIM`; the action map of an
    entry is :func:`~airship_gym.tasks.glide.control_from_action` of its scale and bound)."""

    segment_duration: float
    ballast_axes: int
    thrust: bool
    ballast_travel: float
    ballast_lateral_travel: float
    ballast_vertical_travel: float
    r_y3: float  # the parameters' nominal vertical ballast offset
    m_low: float
    m_high: float
    m_mid: float
    m_half: float
    max_abs_theta_deg: float
    max_abs_roll_deg: float
    dt: float
    substeps: int
    action_dim: int
    bounds: tuple[float, ...]
    scales: tuple[float, ...]
    """The command of ``a = +-1`` per input (``action_scale``, by default the bounds;
    padded with zeros as ``bounds``)."""
    tolerances: tuple[float, float, float]
    """The reward's ``(angle kernel [deg], speed kernel [m/s], trim weight)``."""


Tables = tuple[np.ndarray, np.ndarray, np.ndarray]
"""``(segments (C, S, SEGMENT_SIZE), conditions (C, 2), thresholds (T,))``: the segments of
the C distinct conditions padded to S (repeats of the last: the first nearest leg and the
clamped segment index are unchanged), each condition's ``(airspeed argument (the
observation's scale V), last segment)`` and the switch thresholds of the longest schedule
(three arrays: each argument of a call from Python is typed on every call)."""


def task_tables(envs: Sequence[Any]) -> tuple[Tables, np.ndarray]:
    """:data:`Tables` of single 6-DOF envs, one per sub-env (equal objects share a
    condition), and each sub-env's condition (N,)."""
    distinct = list({id(e): e for e in envs}.values())
    index = {id(e): j for j, e in enumerate(distinct)}
    width = max(len(e.schedule.segments) for e in distinct)

    def padded(rows: Sequence[Any]) -> list[Any]:
        return [*rows, *[rows[-1]] * (width - len(rows))]

    def segments(e: Any) -> list[tuple[float, ...]]:
        return [(math.radians(s.glide_angle_deg), s.airspeed, s.r_y1, s.m_q, s.end_time, psi,
                 s.glide_angle_deg, s.airspeed, s.r_y1, s.m_q, float(s.equilibrium.theta),
                 float(s.equilibrium.u), float(s.equilibrium.w), math.degrees(psi), *leg)
                for s, psi, leg in zip(e.schedule.segments, e.schedule.headings,
                                       e.schedule.legs, strict=True)]

    longest = max(distinct, key=lambda e: len(e.schedule.segments)).schedule
    tables = (
        np.array([padded(segments(e)) for e in distinct], dtype=float),
        np.array([(e.airspeed, len(e.schedule.segments) - 1) for e in distinct], dtype=float),
        np.array(longest.glide.switch_thresholds, dtype=float).reshape(-1),
    )
    return tables, np.array([index[id(e)] for e in envs], dtype=np.int64)


# ------------------------------------------------------------------------------ start state
class StartDesign(NamedTuple):
    """The first segment's air-relative trim yawed to its heading (Table 2's equilibrium):
    what :func:`start_state` needs besides the wind, designed once per configuration."""

    R: np.ndarray  # (3, 3), body -> inertial
    V_air: np.ndarray  # (u_e, 0, w_e), body frame
    r_y: np.ndarray  # (r_y1e, 0, r_y3e)
    m_q: float
    params: Any


_ZERO3 = np.zeros(3)


def start_design(segment: Any, heading: float, params: Any) -> StartDesign:
    """:class:`StartDesign` of ``segment`` (a glide segment: its equilibrium) on ``heading``
    [rad]."""
    eq = segment.equilibrium
    return StartDesign(sd.rotation_from_rpy(0.0, eq.theta, heading),
                       np.array([eq.u, 0.0, eq.w], dtype=float),
                       np.array([eq.r_y1, 0.0, eq.r_y3], dtype=float), float(eq.m_q), params)


def start_state(design: StartDesign, wind: Sequence[float]) -> tuple[float, ...]:
    """The transformed start state (26) of ``design`` in the inertial wind ``(W1, W2, W3,
    ...)``: the trim at b = 0 with the same airspeed, V = V_a + R^T W, Omega = 0, the ballast
    at rest (:func:`airship_gym.airship.sixdof.make_state` then
    :func:`~airship_gym.airship.sixdof.to_transformed_state` of those pieces)."""
    V = design.V_air + design.R.T @ np.asarray(wind[:3], dtype=float)
    G_y = sd.ballast_momentum(V, _ZERO3, design.r_y, _ZERO3, design.params)
    x = np.concatenate([design.R.reshape(9), _ZERO3, V, _ZERO3, design.r_y, G_y,
                        [design.m_q]])
    return tuple(sd.to_transformed_state(x, design.params).tolist())


# ------------------------------------------------------------------------------ task rules
@jit(inline=True)
def model_inputs(control: tuple, p: SixdofTask) -> tuple[float, ...]:
    """Physical control (the env's action table, padded) -> the 11 inputs of eq (30)."""
    n = p.ballast_axes
    U_y3 = control[2] if n == 3 else 0.0
    U_b, d_e, d_r = control[n], control[n + 1], control[n + 2]
    u_p1 = control[n + 3] if p.thrust else 0.0
    # section 2.2: u_dea = d_el + d_er = 2 d_e, u_dra = d_rb + d_rt = 2 d_r
    return (2.0 * d_e, 0.0, 2.0 * d_r, 0.0, u_p1, 0.0, 0.0, control[0], control[1], U_y3,
            U_b)


def python_model_inputs(control: Sequence[float], p: SixdofTask) -> tuple[float, ...]:
    """:func:`model_inputs` run as Python (the env's public helper)."""
    return python_function(model_inputs)(tuple(control), p)


@jit(inline=True)
def input_index(c: int, p: SixdofTask) -> int:
    """The :data:`~airship_gym.tasks.airship_arguments.SIXDOF_INPUTS` index of action entry
    ``c`` (with two ballast axes the action has no U_y3)."""
    return c if p.ballast_axes == 3 or c < 2 else c + 1


@jit(inline=True)
def applied_entry(rp: np.ndarray, rs: np.ndarray, j: int, c: int, command: float,
                  p: SixdofTask) -> float:
    """Action entry ``c``'s physical command through its actuator at step ``j`` (a padding
    entry stays as it is)."""
    if c >= p.action_dim:
        return command
    return actuate(rp, rs, j, input_index(c, p), command)


@jit(inline=True)
def applied_control(control: tuple, p: SixdofTask, rp: np.ndarray, rs: np.ndarray,
                    j: int) -> tuple:
    """The padded physical control through the actuator model
    (:func:`airship_gym.realism.kernels.actuate`, once per input at plant step ``j``): what
    the dynamics receive over the step."""
    return (applied_entry(rp, rs, j, 0, control[0], p),
            applied_entry(rp, rs, j, 1, control[1], p),
            applied_entry(rp, rs, j, 2, control[2], p),
            applied_entry(rp, rs, j, 3, control[3], p),
            applied_entry(rp, rs, j, 4, control[4], p),
            applied_entry(rp, rs, j, 5, control[5], p),
            applied_entry(rp, rs, j, 6, control[6], p))


@jit(inline=True)
def clipped_action(a: tuple) -> tuple:
    """A padded action (:data:`MAX_ACTION_DIM` floats) clipped to [-1, 1]."""
    return (clip(a[0], -1.0, 1.0), clip(a[1], -1.0, 1.0), clip(a[2], -1.0, 1.0),
            clip(a[3], -1.0, 1.0), clip(a[4], -1.0, 1.0), clip(a[5], -1.0, 1.0),
            clip(a[6], -1.0, 1.0))


@jit(inline=True)
def within_limits(z: Any, r_y3: float) -> bool:
    """The divergence rule (:func:`airship_gym.divergence.within`) on the state ``z``'s
    quantities (:data:`DIVERGENCE_LIMITS`; ``r_y3`` the nominal vertical ballast offset)."""
    return within(z, _STATE_LIMITS) and within((z[20] - r_y3,), (DIVERGENCE_LIMITS[20],))


def diverged(state: Sequence[float], p: SixdofTask) -> bool:
    """Whether ``state``'s quantities break the divergence rule (:func:`within_limits`); its
    path distance is :func:`off_path`'s."""
    return not python_function(within_limits)(tuple(float(v) for v in state), p.r_y3)


def off_path(info: dict[str, Any]) -> bool:
    """The divergence rule on a step's path distance (``info["path_deviation"]``, of a state
    within :func:`within_limits`)."""
    return not within((info["path_deviation"],), (PATH_DISTANCE_LIMIT,))


@jit(inline=True)
def unit_clamp(v: float) -> float:
    """``max(-1.0, min(1.0, v))`` as Python evaluates it (an asin's argument)."""
    m = v if v < 1.0 else 1.0
    return m if m > -1.0 else -1.0


@jit(inline=True)
def left_envelope(s: Any, pitch_deg: float, roll_deg: float, p: SixdofTask) -> bool:
    """Termination: attitude, ballast travel or balloonet mass outside the envelope."""
    return (
        abs(pitch_deg) > p.max_abs_theta_deg
        or abs(roll_deg) > p.max_abs_roll_deg
        or abs(s[18]) > p.ballast_travel
        or abs(s[19]) > p.ballast_lateral_travel
        or abs(s[20] - p.r_y3) > p.ballast_vertical_travel
        or not p.m_low <= s[24] <= p.m_high
    )


@jit(inline=True)
def air_data(
    r31: float, r32: float, r33: float, va0: float, va1: float, va2: float,
) -> tuple[float, float, float]:
    """``(V_a, xi, beta)`` of the body-frame air-relative velocity ``va`` at an attitude whose
    rotation has the third row ``(r31, r32, r33)`` (its inertial direction gives xi)."""
    V_a = norm3(va0, va1, va2)
    down = r31 * va0 + r32 * va1 + r33 * va2
    xi = math.asin(unit_clamp(-down / V_a)) if V_a > 0.0 else 0.0
    beta = math.atan2(va1, norm2(va0, va2))  # aero_6dof.wind_axes
    return V_a, xi, beta


@jit(inline=True)
def write_observation(
    obs: np.ndarray, i: int, tail: np.ndarray, roll_deg: float, pitch_deg: float,
    heading_error_deg: float, V_a: float, xi: float, sideslip_deg: float, lateral: float,
    vertical: float, t: float, seg: int, p: SixdofTask, tables: Tables, ci: int,
) -> None:
    """The observation (the env's docstring table, clipped) into ``obs[i]`` from the
    attitude, air data and path deviation given and ``tail`` (14: V, Omega, r_y, rdot_y,
    m_q, mdot_q), at time ``t`` in segment ``seg`` of condition ``ci``."""
    segments, conditions, _ = tables
    last = int(conditions[ci, 1])
    V = conditions[ci, 0]
    nxt = min(seg + 1, last)
    xi_e, v_e, r1_e, mq_e, end, psi_e = (segments[ci, seg, 0], segments[ci, seg, 1],
                                         segments[ci, seg, 2], segments[ci, seg, 3],
                                         segments[ci, seg, 4], segments[ci, seg, 5])
    rad = math.radians
    values = (
        rad(roll_deg) / ANGLE_SCALE, rad(pitch_deg) / ANGLE_SCALE,
        rad(heading_error_deg) / ANGLE_SCALE,
        tail[0] / V, tail[1] / V, tail[2] / V,
        tail[3] / RATE_SCALE, tail[4] / RATE_SCALE, tail[5] / RATE_SCALE,
        V_a / V, xi / ANGLE_SCALE, rad(sideslip_deg) / ANGLE_SCALE,
        tail[6] / p.ballast_travel, tail[7] / p.ballast_lateral_travel,
        (tail[8] - p.r_y3) / p.ballast_vertical_travel,
        tail[9] / BALLAST_RATE_SCALE, tail[10] / BALLAST_RATE_SCALE,
        tail[11] / BALLAST_RATE_SCALE,
        (tail[12] - p.m_mid) / p.m_half, tail[13] / BALLOONET_RATE_SCALE,
        xi_e / ANGLE_SCALE, v_e / V, segments[ci, nxt, 0] / ANGLE_SCALE,
        segments[ci, nxt, 1] / V,
        compiled_wrap_angle(segments[ci, nxt, 5] - psi_e) / ANGLE_SCALE,
        time_to_switch(t, end, seg == last, p.segment_duration),
        (tail[6] - r1_e) / p.ballast_travel, (tail[12] - mq_e) / p.m_half,
        lateral / PATH_SCALE, vertical / PATH_SCALE,
    )
    for c in range(OBS_DIM):
        obs[i, c] = obs_entry(values[c])


def channels_of_observation(
    obs: np.ndarray, step: int, p: SixdofTask, tables: Tables, ci: int = 0,
) -> np.ndarray:
    """The inverse of :func:`write_observation` on its physical entries: the channels
    (:data:`~airship_gym.tasks.airship_arguments.SIXDOF_CHANNELS`) an observation at step
    ``step`` of condition ``ci`` was built from: the Euler angles (the heading from its error
    and the segment's heading then), the body velocity and rates, the ballast and balloonet
    channels; NaN for the position and the air-relative velocity, which the observation
    holds only as path deviations and air data (float32-rounded; an entry clipped at the
    observation bound is not recovered)."""
    segments, conditions, thresholds = tables
    seg = segment_of(thresholds, step * p.dt, int(conditions[ci, 1]))
    o = np.asarray(obs, dtype=float)
    V = conditions[ci, 0]
    psi = compiled_wrap_angle(o[2] * ANGLE_SCALE + segments[ci, seg, 5])
    return np.array([
        *(math.nan,) * 3, o[0] * ANGLE_SCALE, o[1] * ANGLE_SCALE, psi, *(math.nan,) * 3,
        *(o[3:6] * V), *(o[6:9] * RATE_SCALE), o[12] * p.ballast_travel,
        o[13] * p.ballast_lateral_travel, o[14] * p.ballast_vertical_travel + p.r_y3,
        *(o[15:18] * BALLAST_RATE_SCALE), o[18] * p.m_half + p.m_mid,
        o[19] * BALLOONET_RATE_SCALE,
    ])


@jit
def observe_row(
    s: Any, step: int, p: SixdofTask, tables: Tables, ci: int, W: Any,
    dev: tuple[float, float, float], obs: np.ndarray, info: np.ndarray, i: int,
    write_obs: bool,
) -> tuple[float, float, float, float, float]:
    """The info of state ``s`` (26,) at step ``step`` of condition ``ci`` in the inertial wind
    ``W = (W1, W2, W3)`` then, at path deviation ``dev`` (distance, lateral, vertical), into
    ``info[i]`` (every field but ``control``, ``applied_control`` and ``diverged``;
    ``measured_state`` the true channels), and its observation
    (:func:`write_observation`) into ``obs[i]`` when ``write_obs``. Returns the reward's and
    the envelope's inputs ``(glide-angle error [deg], airspeed error, heading error [deg],
    pitch [deg], roll [deg])``. A compiled call of its own (as :func:`path_deviation_row`):
    inlined into each step and start it took most of their compile time."""
    segments, conditions, thresholds = tables
    last = int(conditions[ci, 1])
    t = step * p.dt
    seg = segment_of(thresholds, t, last)
    # V_a = V - R^T W (section 2.2), body frame
    va0 = s[12] - (s[0] * W[0] + s[3] * W[1] + s[6] * W[2])
    va1 = s[13] - (s[1] * W[0] + s[4] * W[1] + s[7] * W[2])
    va2 = s[14] - (s[2] * W[0] + s[5] * W[1] + s[8] * W[2])
    V_a, xi, beta = air_data(s[6], s[7], s[8], va0, va1, va2)
    phi = math.atan2(s[7], s[8])  # rotations.rpy_from_rotation
    theta = math.asin(unit_clamp(-s[6]))
    psi = math.atan2(s[3], s[0])
    distance, lateral, vertical = dev
    psi_e = segments[ci, seg, 5]
    xi_deg = math.degrees(xi)
    glide_error = xi_deg - segments[ci, seg, INFO_COLUMN]
    speed_error = V_a - segments[ci, seg, INFO_COLUMN + 1]
    roll_deg, pitch_deg = math.degrees(phi), math.degrees(theta)
    heading_error_deg = math.degrees(compiled_wrap_angle(psi - psi_e))
    sideslip_deg = math.degrees(beta)
    info[i, _AT.time] = t
    for m in range(STATE_DIM):
        info[i, _AT.state + m] = s[m]
    info[i, _AT.segment] = seg
    for m in range(len(SEGMENT_INFO)):
        info[i, _AT.target_glide_angle_deg + m] = segments[ci, seg, INFO_COLUMN + m]
    info[i, _AT.glide_angle_deg] = xi_deg
    info[i, _AT.glide_angle_rad] = xi
    info[i, _AT.airspeed] = V_a
    info[i, _AT.glide_angle_error_deg] = glide_error
    info[i, _AT.airspeed_error] = speed_error
    info[i, _AT.roll_deg] = roll_deg
    info[i, _AT.pitch_deg] = pitch_deg
    info[i, _AT.heading_deg] = math.degrees(psi)
    info[i, _AT.heading_error_deg] = heading_error_deg
    info[i, _AT.sideslip_deg] = sideslip_deg
    info[i, _AT.position] = s[9]
    info[i, _AT.position + 1] = s[10]
    info[i, _AT.position + 2] = s[11]
    info[i, _AT.path_deviation] = distance
    info[i, _AT.lateral_deviation] = lateral
    info[i, _AT.vertical_deviation] = vertical
    ms = _AT.measured_state  # the true channels (SIXDOF_CHANNELS)
    info[i, ms], info[i, ms + 1], info[i, ms + 2] = s[9], s[10], s[11]
    info[i, ms + 3], info[i, ms + 4], info[i, ms + 5] = phi, theta, psi
    info[i, ms + 6], info[i, ms + 7], info[i, ms + 8] = va0, va1, va2
    for m in range(STATE_DIM - TAIL):
        info[i, ms + TAIL - 3 + m] = s[TAIL + m]
    if write_obs:
        write_observation(obs, i, s[TAIL:], roll_deg, pitch_deg, heading_error_deg, V_a, xi,
                          sideslip_deg, lateral, vertical, t, seg, p, tables, ci)
    return glide_error, speed_error, heading_error_deg, pitch_deg, roll_deg


@jit
def observe_measured(
    m: np.ndarray, step: int, p: SixdofTask, tables: Tables, ci: int, obs: np.ndarray, i: int,
) -> None:
    """The observation of the measured channels ``m`` (:data:`N_CHANNELS`) at step ``step``
    into ``obs[i]`` (:func:`write_observation`): attitude from the measured Euler angles, air
    data from the measured air-relative velocity, the path deviation of the measured
    position; the schedule's entries from the clock."""
    segments, conditions, thresholds = tables
    last = int(conditions[ci, 1])
    t = step * p.dt
    seg = segment_of(thresholds, t, last)
    phi, theta, psi = m[3], m[4], m[5]
    ct = math.cos(theta)
    V_a, xi, beta = air_data(-math.sin(theta), math.sin(phi) * ct, math.cos(phi) * ct, m[6],
                             m[7], m[8])
    _, lateral, vertical, _ = nearest_leg_deviation(m[0], m[1], m[2], segments, ci,
                                                    LEG_COLUMN)
    heading_error_deg = math.degrees(compiled_wrap_angle(psi - segments[ci, seg, 5]))
    write_observation(obs, i, m[TAIL - 3:], math.degrees(phi), math.degrees(theta),
                      heading_error_deg, V_a, xi, math.degrees(beta), lateral, vertical, t,
                      seg, p, tables, ci)


@jit(inline=True)
def measured(
    rp: np.ndarray, rs: np.ndarray, step: int, noise: np.ndarray, record: bool,
    write_obs: bool, p: SixdofTask, tables: Tables, ci: int, obs: np.ndarray,
    info: np.ndarray, i: int,
) -> None:
    """With a sensor model (``rp``): the true channels ``observe_row`` wrote into ``info[i]``
    enter the sensor ring at step ``step`` (when ``record``), the measurement
    (:func:`airship_gym.realism.kernels.measure`, standard normals ``noise``) replaces them
    in ``info[i]`` and the observation is built from it (when ``write_obs``)."""
    ms = _AT.measured_state
    if record:
        record_state(rp, rs, step, info[i, ms:ms + N_CHANNELS])
    o = measure(rp, rs, step, 0, noise)
    m = rs[o:o + N_CHANNELS]
    if write_obs:
        observe_measured(m, step, p, tables, ci, obs, i)
    for c in range(N_CHANNELS):
        info[i, ms + c] = m[c]


@jit
def path_deviation_row(s: Any, segments: np.ndarray, ci: int) -> tuple[float, float, float]:
    """``(distance, lateral, vertical)`` of state ``s``'s position from condition ``ci``'s
    path (:func:`~airship_gym.airship.path_3d.nearest_leg_deviation` on the segments'
    legs)."""
    distance, lateral, vertical, _ = nearest_leg_deviation(s[9], s[10], s[11], segments, ci,
                                                           LEG_COLUMN)
    return distance, lateral, vertical


@jit(inline=True)
def start_row(
    s: Any, step: int, p: SixdofTask, tables: Tables, ci: int, W: Any, obs: np.ndarray,
    info: np.ndarray, i: int, rp: np.ndarray, rs: np.ndarray, noise: np.ndarray,
) -> None:
    """State ``s`` at step ``step`` with zero control, not diverged (an episode start at step
    0): its observation into ``obs[i]``, its info into ``info[i]``. ``rp`` / ``rs`` the
    episode's realistic-plant rows (``rs`` fresh: with a sensor model its ring is filled
    with the start's channels), ``noise`` the measurement's standard normals."""
    sensor = sensing(rp)
    observe_row(s, step, p, tables, ci, W, path_deviation_row(s, tables[0], ci), obs, info,
                i, not sensor)
    for c in range(MAX_ACTION_DIM):
        info[i, _AT.control + c] = 0.0
        info[i, _AT.applied_control + c] = 0.0
    info[i, _AT.diverged] = 0.0
    if sensor:
        ms = _AT.measured_state
        for j in range(1, int(rp[plant_layout.SENSOR_RING])):
            record_state(rp, rs, step + j, info[i, ms:ms + N_CHANNELS])
        measured(rp, rs, step, noise, True, True, p, tables, ci, obs, info, i)


@jit(inline=True)
def trim_cost(s: Any, seg: int, heading_error_deg: float, p: SixdofTask,
              segments: np.ndarray, ci: int) -> float:
    """:func:`~airship_gym.metrics.sixdof_trim_cost` of state ``s`` against segment
    ``seg``'s trim (observations 26-27: the ballast ``r_y1`` and the balloonet mass ``m_q``;
    the heading error)."""
    return sixdof_trim_cost((s[18] - segments[ci, seg, 2]) / p.ballast_travel,
                            (s[24] - segments[ci, seg, 3]) / p.m_half, heading_error_deg)


@jit(inline=True)
def step_row(
    z: np.ndarray, action: tuple, step: int, p: SixdofTask, consts: SixdofConstants,
    tables: Tables, ci: int, winds: np.ndarray, W: Any, n_steps: int, duration: float,
    obs: np.ndarray, info: np.ndarray, i: int, rp: np.ndarray, rs: np.ndarray,
    noise: np.ndarray,
) -> tuple[np.ndarray, float, bool, bool, bool]:
    """One env's control period from state ``z`` (26) with the padded action ``action`` (not
    yet clipped) to step ``step`` (time ``step * dt``): the physical control through the
    actuator model of ``rp`` / ``rs`` when it is on (:func:`applied_control`: the plant step
    is the control period), the RK4 with the inputs held in the stage winds ``winds``
    (substeps, 3, 6) and the SO(3) projection, the divergence rule on the state reached and
    its path distance, then the info of the state kept (the new one, or ``z`` when the step
    diverged) in the wind ``W`` after the step into ``info[i]``, its observation into
    ``obs[i]`` (not when diverged: the caller keeps the last one; with a sensor model the
    observation of the measurement, :func:`measured`, noise ``noise``), the reward with the
    termination penalty (a diverged step costs the worst rate), termination (envelope,
    divergence) and truncation (at ``n_steps``; ``duration`` is the episode's end time): all
    of the true state. Returns ``(state kept, reward, terminated, truncated, within the
    limits)``."""
    act = clipped_action(action)
    b, sc = p.bounds, p.scales
    control = (control_from_action(act[0], sc[0], b[0]),
               control_from_action(act[1], sc[1], b[1]),
               control_from_action(act[2], sc[2], b[2]),
               control_from_action(act[3], sc[3], b[3]),
               control_from_action(act[4], sc[4], b[4]),
               control_from_action(act[5], sc[5], b[5]),
               control_from_action(act[6], sc[6], b[6]))
    applied = control
    if actuating(rp):
        applied = applied_control(control, p, rp, rs, step - 1)
    new = transformed_rk4_step(z, model_inputs(applied, p), consts, winds, p.dt, p.substeps)
    legs = tables[0]
    ok = within_limits(new, p.r_y3)
    dev = (0.0, 0.0, 0.0)
    if ok:
        dev = path_deviation_row(new, legs, ci)
        ok = within((dev[0],), (PATH_DISTANCE_LIMIT,))
    kept = new
    if not ok:
        kept = z
        dev = path_deviation_row(z, legs, ci)
    sensor = sensing(rp)
    glide_error, speed_error, heading_error, pitch, roll = observe_row(
        kept, step, p, tables, ci, W, dev, obs, info, i, ok and not sensor)
    for c in range(MAX_ACTION_DIM):
        info[i, _AT.control + c] = control[c]
        info[i, _AT.applied_control + c] = applied[c]
    info[i, _AT.diverged] = 0.0 if ok else 1.0
    if sensor:
        measured(rp, rs, step, noise, ok, ok, p, tables, ci, obs, info, i)
    k = p.action_dim
    angle_tolerance, speed_tolerance, trim_weight = p.tolerances
    time_left = duration - step * p.dt
    if ok:
        reward = sixdof_step_reward(glide_error, speed_error, dev[0], heading_error, act, p.dt,
                                    angle_tolerance, speed_tolerance)
        if trim_weight > 0.0:
            reward -= p.dt * trim_weight * trim_cost(kept, int(info[i, _AT.segment]),
                                                     heading_error, p, legs, ci)
        terminated = left_envelope(kept, pitch, roll, p)
        if terminated:
            reward += sixdof_termination_penalty(time_left, k, trim_weight)
    else:  # a diverged step costs the worst rate
        reward = (-p.dt * (sixdof_loss_cost_rate(k) + 3.0 * trim_weight)
                  + sixdof_termination_penalty(time_left, k, trim_weight))
        terminated = True
    return kept, reward, terminated, not terminated and step >= n_steps, ok


# ------------------------------------------------------------------------------ runtimes
NO_NOISE = np.empty(0)


@jit(inline=True)
def ideal_plant() -> tuple[np.ndarray, np.ndarray, np.ndarray]:
    """Realistic-plant rows with every model off and no noise (the ideal plant's: fresh
    arrays, a compiled global would be read-only)."""
    return np.zeros(plant_layout.HEADER), np.zeros(1), np.empty(0)


@jit
def single_start(
    state: tuple, step: int, fields: tuple, tables: Tables, W: tuple, obs: np.ndarray,
    info: np.ndarray, rp: np.ndarray, rs: np.ndarray, noise: np.ndarray,
) -> None:
    """:func:`start_row` of the single env (condition 0) into ``obs`` (30,) and ``info``
    (:data:`INFO` size,), with the episode's realistic-plant rows ``rp`` / ``rs`` and the
    measurement's standard normals ``noise``; ``fields`` is ``tuple(SixdofTask)``: numba
    types a plain tuple argument in C, a NamedTuple in Python (~3 us per call)."""
    z = np.empty(STATE_DIM)
    for m in range(STATE_DIM):
        z[m] = state[m]
    start_row(z, step, SixdofTask(*fields), tables, 0, (W[0], W[1], W[2]),
              obs.reshape((1, OBS_DIM)), info.reshape((1, INFO_SIZE)), 0, rp, rs, noise)


@jit
def single_observe(
    state: tuple, step: int, fields: tuple, tables: Tables, W: tuple, obs: np.ndarray,
    info: np.ndarray,
) -> None:
    """:func:`single_start` of the ideal plant: the env's observation and info of a state
    (its resets without a realistic plant; the estimators' observation function)."""
    rp, rs, noise = ideal_plant()
    z = np.empty(STATE_DIM)
    for m in range(STATE_DIM):
        z[m] = state[m]
    start_row(z, step, SixdofTask(*fields), tables, 0, (W[0], W[1], W[2]),
              obs.reshape((1, OBS_DIM)), info.reshape((1, INFO_SIZE)), 0, rp, rs, noise)


@jit(inline=True)
def plant_constants(consts: tuple | None, plant: np.ndarray) -> SixdofConstants:
    """The constants the plant flies with: the episode's row ``plant`` (model error), else
    ``consts`` (``tuple(SixdofConstants)``; ``None``: :data:`TABLE1_CONSTANTS`)."""
    if plant.shape[0] > 0:
        return constants_from_row(plant)
    return TABLE1_CONSTANTS if consts is None else SixdofConstants(*consts)


@jit
def single_step(
    state: tuple, action: tuple, step: int, fields: tuple, consts: tuple | None, tables: Tables,
    winds: np.ndarray, W: tuple, n_steps: int, duration: float, obs: np.ndarray,
    info: np.ndarray,
) -> tuple[float, bool, bool, bool]:
    """:func:`step_row` of the single env (condition 0, ``winds[0]``) into ``obs`` (30,) and
    ``info`` (:data:`INFO` size,; the state kept is its ``state``) with the ideal plant;
    ``fields`` / ``consts`` are ``tuple(SixdofTask)`` / ``tuple(SixdofConstants)``
    (``None``: :data:`TABLE1_CONSTANTS`). Returns ``(reward, terminated, truncated, within
    the limits)``. (Without the realistic plant's four array arguments: each costs a
    call's unboxing.)"""
    c = TABLE1_CONSTANTS if consts is None else SixdofConstants(*consts)
    rp, rs, noise = ideal_plant()
    z = np.empty(STATE_DIM)
    for m in range(STATE_DIM):
        z[m] = state[m]
    _, reward, terminated, truncated, ok = step_row(
        z, action, step, SixdofTask(*fields), c, tables, 0, winds[0], (W[0], W[1], W[2]),
        n_steps, duration, obs.reshape((1, OBS_DIM)), info.reshape((1, INFO_SIZE)), 0, rp, rs,
        noise)
    return reward, terminated, truncated, ok


@jit
def single_step_plant(
    state: tuple, action: tuple, step: int, fields: tuple, consts: tuple | None, tables: Tables,
    winds: np.ndarray, W: tuple, n_steps: int, duration: float, obs: np.ndarray,
    info: np.ndarray, rp: np.ndarray, rs: np.ndarray, noise: np.ndarray,
    plant: np.ndarray,
) -> tuple[float, bool, bool, bool]:
    """:func:`single_step` with a realistic plant: ``rp`` / ``rs`` / ``noise`` its rows and
    the step's standard normals, ``plant`` the episode's :func:`constants_row` (model error;
    empty: ``consts``)."""
    c = plant_constants(consts, plant)
    z = np.empty(STATE_DIM)
    for m in range(STATE_DIM):
        z[m] = state[m]
    _, reward, terminated, truncated, ok = step_row(
        z, action, step, SixdofTask(*fields), c, tables, 0, winds[0], (W[0], W[1], W[2]),
        n_steps, duration, obs.reshape((1, OBS_DIM)), info.reshape((1, INFO_SIZE)), 0, rp, rs,
        noise)
    return reward, terminated, truncated, ok


@jit(inline=True)
def wind_row(wind: np.ndarray, i: int) -> tuple[float, float, float]:
    """``(W1, W2, W3)`` of row ``i`` of an (N, 3) inertial wind array (the air data's)."""
    return (wind[i, 0], wind[i, 1], wind[i, 2])


@jit
def observe_rows(
    x: np.ndarray, idx: np.ndarray, fields: tuple, tables: Tables, config_of: np.ndarray,
    wind: np.ndarray, obs: np.ndarray, info: np.ndarray, rp: np.ndarray, rs: np.ndarray,
    noise: np.ndarray,
) -> None:
    """Episode starts of sub-envs ``idx`` (of conditions ``config_of``): :func:`start_row` of
    state ``x[j]`` in the wind ``wind[j]`` with the plant rows ``rp[j]`` / ``rs[j]`` (fresh)
    and the normals ``noise[j]`` ((m, N_CHANNELS) or (m, 0)) into output row ``j``
    (:func:`~airship_gym.realism.kernels.plant_row`: one row shared by every row too)."""
    p = SixdofTask(*fields)
    for j in range(idx.shape[0]):
        start_row(x[j], 0, p, tables, config_of[idx[j]], wind_row(wind, j), obs, info, j,
                  plant_row(rp, j), plant_row(rs, j), plant_row(noise, j))


@jit(nogil=True)
def advance_rows(
    lo: int, hi: int, x: np.ndarray, k: np.ndarray, a: np.ndarray, fields: tuple,
    consts: tuple | None, tables: Tables, config_of: np.ndarray, winds: np.ndarray,
    wind: np.ndarray, n_steps: np.ndarray,
    duration: np.ndarray, obs_prev: np.ndarray, restart: np.ndarray, starts: np.ndarray,
    x_out: np.ndarray, k_out: np.ndarray, obs: np.ndarray, reward: np.ndarray,
    terminated: np.ndarray, truncated: np.ndarray, info: np.ndarray, rp: np.ndarray,
    rs: np.ndarray, noise: np.ndarray, plant: np.ndarray,
) -> None:
    """:func:`step_row` of rows ``lo <= i < hi`` of ``x`` (N, 26) with action ``a[i]`` (N,
    :data:`MAX_ACTION_DIM`, padded) from step ``k[i]``, in the stage winds ``winds[i]`` (N,
    substeps, 3, 6) and the wind after the step ``wind[i]`` (N, 3), into the output rows;
    ``n_steps`` / ``duration`` the step and time each row's episode ends at, ``obs_prev`` the
    observations diverged rows keep. Rows with ``restart[i]`` start an episode from
    ``starts[i]`` instead (a next-step autoreset: step 0, reward 0, not done, zero control;
    ``wind[i]`` then the wind at the start; its plant rows already fresh). ``rp`` (N, P) /
    ``rs`` (N, S) the rows' realistic plants, ``noise`` (N, N_CHANNELS) or (N, 0) their
    measurements' normals, ``plant`` (N, CONSTANTS_SIZE) or (N, 0) their model-error
    constants. Without the GIL: threads may run disjoint row ranges at once. ``consts`` as
    :func:`single_step`'s."""
    # owner-less views (jit.borrowed): no reference counting in the loop
    x, k, a, winds, wind = borrowed(x), borrowed(k), borrowed(a), borrowed(winds), borrowed(wind)
    n_steps, duration, obs_prev = borrowed(n_steps), borrowed(duration), borrowed(obs_prev)
    restart, starts, x_out = borrowed(restart), borrowed(starts), borrowed(x_out)
    k_out, obs, reward = borrowed(k_out), borrowed(obs), borrowed(reward)
    terminated, truncated, info = borrowed(terminated), borrowed(truncated), borrowed(info)
    rp, rs, noise, plant = borrowed(rp), borrowed(rs), borrowed(noise), borrowed(plant)
    tables = (borrowed(tables[0]), borrowed(tables[1]), borrowed(tables[2]))
    config_of = borrowed(config_of)
    p = SixdofTask(*fields)
    c = TABLE1_CONSTANTS if consts is None else SixdofConstants(*consts)
    for i in range(lo, hi):
        ci = config_of[i]
        if restart[i]:
            start_row(starts[i], 0, p, tables, ci, wind_row(wind, i), obs, info, i,
                      plant_row(rp, i), plant_row(rs, i), plant_row(noise, i))
            for m in range(STATE_DIM):
                x_out[i, m] = starts[i, m]
            k_out[i] = 0
            reward[i] = 0.0
            terminated[i] = truncated[i] = False
            continue
        step = k[i] + 1
        action = (a[i, 0], a[i, 1], a[i, 2], a[i, 3], a[i, 4], a[i, 5], a[i, 6])
        ck = constants_from_row(plant[i]) if plant.shape[1] > 0 else c
        s, reward[i], terminated[i], truncated[i], ok = step_row(
            x[i], action, step, p, ck, tables, ci, winds[i], wind_row(wind, i), n_steps[i],
            duration[i], obs, info, i, plant_row(rp, i), plant_row(rs, i),
            plant_row(noise, i))
        if not ok:
            obs[i] = obs_prev[i]
        for m in range(STATE_DIM):
            x_out[i, m] = s[m]
        k_out[i] = step
