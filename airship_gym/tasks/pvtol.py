"""The PVTOL tracking task (Zhu & Chen 2019), every rule written once.

A frozen parameter record (:class:`PVTOLTask`, built by the env from its validated
arguments) and plain scalar functions: the action map (:func:`control_from_action`), the
reference (:func:`reference_terms`), the observation (:func:`tracking_observation`), the
divergence and loss tests, the episode start (:func:`draw_episode_start`) and the step
(:func:`step_row`: action map, RK4 of :mod:`airship_gym.pvtol.dynamics`, reference,
observation, reward of :mod:`airship_gym.metrics`, termination) and its inverse action map
(:func:`action_from_control`, for the baselines). All but the episode start are
:func:`~airship_gym.jit.jit` functions; every runtime is a call or a loop around
:func:`step_row`: :func:`single_step` for :class:`~airship_gym.envs.pvtol_track.PVTOLTrackEnv`,
:func:`advance_rows` (with next-step autoresets) for
:class:`~airship_gym.envs.pvtol_track_vector.PVTOLTrackVectorEnv`.

A reward change is an edit of :func:`step_row` (or of the metrics it calls) and nothing else.
"""

from __future__ import annotations

import math
from collections.abc import Mapping
from typing import Any, NamedTuple

import numpy as np

from airship_gym.divergence import within
from airship_gym.elementwise import clip
from airship_gym.jit import borrowed, jit
from airship_gym.metrics import pvtol_step_reward, pvtol_termination_penalty
from airship_gym.pvtol.dynamics import HOVER_CONTROL, rk4_substeps
from airship_gym.realism.kernels import (
    actuate,
    actuating,
    measure,
    plant_row,
    record_state,
    sensing,
)
from airship_gym.realism.layout import HEADER as REALISM_HEADER
from airship_gym.tasks.info_layout import InfoField, InfoLayout

STATE_OBSERVATION_SIZE = 9
"""Observation entries before the preview: errors (4), sin/cos of the roll, roll rate and the
reference's feedforward accelerations ``y_d'', z_d''``."""

INFO = InfoLayout((
    InfoField("state", 6, "array"), InfoField("reference", 2, "array"),
    InfoField("tracking_error", 2, "array"), InfoField("control", 2, "array"),
    InfoField("measured_state", 6, "array"), InfoField("applied_control", 2, "array"),
))
"""The info row a step writes (:func:`write_info`) and the envs read. ``state`` is the true
state, ``measured_state`` what the sensors report (the observation is built from it; the
true state without a sensor model), ``control`` the commanded and ``applied_control`` the
input the dynamics received over the last plant step (after the actuator model)."""
IDEAL_INFO_ALIASES = {"measured_state": "state", "applied_control": "control"}
"""On the ideal plant these info entries equal those (the env hands out the same views)."""
INFO_SIZE = INFO.size
"""Floats per step of the info row."""

PATH_SIZE = 3
"""Floats per plant step of the path the compiled step writes: ``e_y, e_z, phi``."""

DIVERGENCE_LIMIT = 1e6
"""The divergence rule's bound (:mod:`airship_gym.divergence`) on every quantity of
:func:`within_limits`, in the normalized units of eq (5): a valid episode stays far below
it (inputs <= 100, ``epsilon`` <= 10 and the loss at ``||e|| > max_position_error`` <= 1000
keep its speeds below ~1e4 and its roll rate below ~1e3)."""

MAX_TABLE_STEPS = 200_000
"""Episodes up to this many plant steps look the reference up in a table (48 B per step)."""

REFERENCE_TERMS = 6
"""Columns of the reference table: ``(y_d, y_d', y_d'', z_d, z_d', z_d'')``."""


class PVTOLTask(NamedTuple):
    """The step's constants, built from an env's validated arguments (frozen).

    Time runs on the plant grid ``dt``; one control step holds the action for ``hold`` plant
    steps (``control_period = hold * dt``); step counts ``k`` are control steps.
    """

    u1_below: float
    """The ``u1`` change of ``a1 = -1`` (``trim - low`` of ``u1_bounds`` by default)."""
    u1_above: float
    u2_below: float
    u2_above: float
    u1_low: float
    """Actuator bounds: the commanded inputs saturate at them."""
    u1_high: float
    u2_low: float
    u2_high: float
    epsilon: float
    dt: float
    substeps: int
    hold: int
    n_steps: int
    """Control steps per episode."""
    max_position_error: float
    max_abs_phi: float
    episode_duration: float
    reward_tolerance: float
    preview_steps: int
    preview_stride: int
    """Plant steps between two preview points."""
    preview_bound: float
    """Clip of the preview entries (reference point minus aircraft position)."""


def task_record(arguments: Mapping[str, Any], **derived: Any) -> PVTOLTask:
    """The record of an env's checked ``arguments`` (a field named like an argument of
    :data:`~airship_gym.tasks.pvtol_arguments.ARGUMENTS` takes its value) and the values
    ``derived`` from them (which win)."""
    return PVTOLTask(*(derived[f] if f in derived else arguments[f] for f in PVTOLTask._fields))


def actuator_fields(
    u1_bounds: tuple[float, float], u2_bounds: tuple[float, float],
    action_scale: tuple[float, float] | None, bounds_scale: tuple[float, float] = (1.0, 1.0),
) -> dict[str, float]:
    """The action map's fields of :class:`PVTOLTask`: each input's bounds shrunk toward the
    hover trim by ``bounds_scale`` (exactly the bounds at 1), and the command changes of
    ``a = -1`` / ``a = +1`` (the distances to the bounds, or ``action_scale``)."""
    (low1, high1), (low2, high2) = (
        bounds if s == 1.0 else tuple(trim + s * (b - trim) for b in bounds)
        for bounds, trim, s in zip((u1_bounds, u2_bounds), HOVER_CONTROL, bounds_scale,
                                   strict=True))
    if action_scale is None:
        below1, above1 = HOVER_CONTROL[0] - low1, high1 - HOVER_CONTROL[0]
        below2, above2 = HOVER_CONTROL[1] - low2, high2 - HOVER_CONTROL[1]
    else:
        (below1, above1), (below2, above2) = ((s, s) for s in action_scale)
    return {"u1_below": below1, "u1_above": above1, "u2_below": below2, "u2_above": above2,
            "u1_low": low1, "u1_high": high1, "u2_low": low2, "u2_high": high2}


class ReferenceParameters(NamedTuple):
    """A reference as a maneuver; a circle never switches (``switch_time = inf``)."""

    radius: float
    omega: float
    switch_time: float
    radius2: float
    omega2: float
    continuous_phase: bool


def reference_parameters(reference: Any) -> ReferenceParameters:
    """:class:`ReferenceParameters` of a ``CircleReference`` or ``ManeuverReference``."""
    r = reference
    if hasattr(r, "switch_time"):
        return ReferenceParameters(float(r.radius), float(r.omega), float(r.switch_time),
                                   float(r.radius2), float(r.omega2), bool(r.continuous_phase))
    return ReferenceParameters(float(r.radius), float(r.omega), math.inf, float(r.radius),
                               float(r.omega), False)


# ------------------------------------------------------------------------------ task rules
@jit(inline=True)
def control_from_action(a1: float, a2: float, p: PVTOLTask) -> tuple[float, float]:
    """Clipped normalized action ``(a1, a2)`` to physical ``(u1, u2)``: piecewise linear,
    ``a = 0`` the hover trim, ``a = +-1`` the trim plus or minus the action scale (by default
    the bounds), saturated at the actuator bounds."""
    u1 = HOVER_CONTROL[0] + a1 * (p.u1_above if a1 >= 0.0 else p.u1_below)
    u2 = HOVER_CONTROL[1] + a2 * (p.u2_above if a2 >= 0.0 else p.u2_below)
    return clip(u1, p.u1_low, p.u1_high), clip(u2, p.u2_low, p.u2_high)


@jit(inline=True)
def action_from_control(u1: float, u2: float, p: PVTOLTask) -> tuple[float, float]:
    """Physical ``(u1, u2)`` to the normalized action, clipped to [-1, 1]: the inverse of
    :func:`control_from_action` within the bounds (NaN stays NaN)."""
    du1 = u1 - HOVER_CONTROL[0]
    du2 = u2 - HOVER_CONTROL[1]
    return (clip(du1 / (p.u1_above if du1 >= 0.0 else p.u1_below), -1.0, 1.0),
            clip(du2 / (p.u2_above if du2 >= 0.0 else p.u2_below), -1.0, 1.0))


@jit(inline=True)
def reference_terms(
    t: float, radius: float, omega: float, switch_time: float, radius2: float, omega2: float,
    continuous_phase: bool,
) -> tuple[float, float, float, float, float, float]:
    """``(y_d, y_d', y_d'', z_d, z_d', z_d'')`` at time ``t``.

    The arithmetic of ``CircleReference`` / ``ManeuverReference.sample`` (tests pin the two).
    """
    second = t >= switch_time
    w = omega2 if second else omega
    r = radius2 if second else radius
    if second and continuous_phase:
        phase = omega * switch_time + omega2 * (t - switch_time)
    else:
        phase = w * t
    s = math.sin(phase)
    c = math.cos(phase)
    r1 = r * w
    r2 = r1 * w
    # y_d = R cos(omega t), z_d = R sin(omega t) (sec 3) and their derivatives
    return (r * c, -r1 * s, -r2 * c, r * s, r1 * c, -r2 * s)


@jit
def reference_table(n_rows: int, dt: float, ref: ReferenceParameters) -> np.ndarray:
    """:func:`reference_terms` at ``t = j dt`` for plant steps ``j = 0..n_rows - 1``,
    (n_rows, 6): the reference depends on the plant step index only, so the steps look it
    up."""
    table = np.empty((n_rows, REFERENCE_TERMS))
    for j in range(n_rows):
        row = reference_terms(j * dt, ref[0], ref[1], ref[2], ref[3], ref[4], ref[5])
        for c in range(REFERENCE_TERMS):
            table[j, c] = row[c]
    return table


@jit(inline=True)
def reference_at(
    table: np.ndarray, refs: np.ndarray, i: int, j: int, dt: float
) -> tuple[float, float, float, float, float, float]:
    """Reference terms at plant step ``j``: the row of ``table`` (n, 6) when it has rows,
    else :func:`reference_terms` of row ``i`` of ``refs`` (m, 6) (per-env references)."""
    if table.shape[0]:
        k = min(j, table.shape[0] - 1)
        return (table[k, 0], table[k, 1], table[k, 2], table[k, 3], table[k, 4], table[k, 5])
    return reference_terms(j * dt, refs[i, 0], refs[i, 1], refs[i, 2], refs[i, 3],
                           refs[i, 4], refs[i, 5] != 0.0)


@jit(inline=True)
def write_observation(
    obs: np.ndarray, row: int, x: tuple[float, ...], sin_phi: float, cos_phi: float, j: int,
    p: PVTOLTask, table: np.ndarray, refs: np.ndarray, i: int,
) -> None:
    """The observation (the env's docstring table) of state ``x`` at plant step ``j`` into
    ``obs[row]``: tracking errors, attitude, feedforward, then ``preview_steps`` future
    reference points relative to the aircraft (``preview_stride`` plant steps apart)."""
    y, vy, z, vz, _, w = x
    y_d, vy_d, ay_d, z_d, vz_d, az_d = reference_at(table, refs, i, j, p.dt)
    lim = p.max_position_error
    obs[row, 0] = clip(y - y_d, -lim, lim)
    obs[row, 1] = clip(z - z_d, -lim, lim)
    obs[row, 2] = vy - vy_d
    obs[row, 3] = vz - vz_d
    obs[row, 4] = sin_phi
    obs[row, 5] = cos_phi
    obs[row, 6] = w
    obs[row, 7] = ay_d
    obs[row, 8] = az_d
    b = p.preview_bound
    for m in range(p.preview_steps):
        r = reference_at(table, refs, i, j + (m + 1) * p.preview_stride, p.dt)
        obs[row, STATE_OBSERVATION_SIZE + 2 * m] = clip(r[0] - y, -b, b)
        obs[row, STATE_OBSERVATION_SIZE + 2 * m + 1] = clip(r[3] - z, -b, b)


_LIMITS = (DIVERGENCE_LIMIT,) * 6


@jit(inline=True)
def within_limits(x: tuple[float, ...], y_d: float, z_d: float) -> bool:
    """The divergence rule (:func:`airship_gym.divergence.within`) on state ``x`` with the
    reference at ``(y_d, z_d)``: the position errors, velocities, roll and roll rate within
    :data:`DIVERGENCE_LIMIT`."""
    y, vy, z, vz, phi, w = x
    return within((y - y_d, vy, z - z_d, vz, phi, w), _LIMITS)


@jit(inline=True)
def is_lost(e_y: float, e_z: float, phi: float, max_position_error: float,
            max_abs_phi: float) -> bool:
    """Loss (termination): ``||e|| > max_position_error`` or ``|phi| > max_abs_phi``."""
    return e_y * e_y + e_z * e_z > max_position_error**2 or abs(phi) > max_abs_phi


def start_offset(
    initial_state: tuple[float, ...], reference: Any, start_time: float
) -> tuple[float, ...]:
    """``initial_state`` moved along with the reference from ``t = 0`` to ``start_time``:
    the same position and velocity errors, the same roll (an episode that starts later
    starts in the same tracking situation)."""
    if start_time == 0.0:
        return initial_state
    r0, r1 = reference.sample(0.0), reference.sample(start_time)
    shift = (r1.y[0] - r0.y[0], r1.y[1] - r0.y[1], r1.z[0] - r0.z[0], r1.z[1] - r0.z[1])
    x = initial_state
    return (x[0] + shift[0], x[1] + shift[1], x[2] + shift[2], x[3] + shift[3], x[4], x[5])


def draw_episode_start(
    rng: np.random.Generator, initial_state: tuple[float, ...],
    noise: tuple[float, ...] | None, disturbance: Any, n_plant_steps: int, dt: float,
    start_steps: tuple[int, int] | None = None, hold: int = 1,
) -> tuple[tuple[float, ...], np.ndarray | None, int]:
    """Initial state (with uniform noise), disturbance path (per plant step; None if zero)
    and start plant step of an episode, drawn from ``rng`` in a fixed order (noise, gusts,
    then the start step when ``start_steps = (low, high)`` plant steps, a multiple of
    ``hold``, is given): equal seeds, equal starts. The state is still the one at ``t = 0``
    (the env moves it to the start time with :func:`start_offset`)."""
    x0 = initial_state
    if noise is not None:
        w = np.asarray(noise)
        x0 = tuple((np.asarray(x0) + rng.uniform(-w, w)).tolist())
    path = None if disturbance.is_zero else disturbance.sample_path(rng, n_plant_steps, dt)
    start = 0
    if start_steps is not None:
        low, high = start_steps[0] // hold, start_steps[1] // hold
        start = int(rng.integers(low, high + 1)) * hold
    return tuple(float(v) for v in x0), path, start


# ------------------------------------------------------------------------------ the step
@jit(inline=True)
def observed(
    x: tuple[float, ...], sin_phi: float, cos_phi: float, rp: np.ndarray, rs: np.ndarray,
    j: int, base: int, z: np.ndarray,
) -> tuple[Any, ...]:
    """What the policy's observation is built from at plant step ``j``: the true state ``x``
    (with sin/cos of its roll), or, with a sensor model in the realistic-plant row ``rp``,
    the measurement (:func:`airship_gym.realism.kernels.measure`, noise ``z``)."""
    if not sensing(rp):
        return x, sin_phi, cos_phi
    o = measure(rp, rs, j, base, z)
    xm = (rs[o], rs[o + 1], rs[o + 2], rs[o + 3], rs[o + 4], rs[o + 5])
    return xm, math.sin(xm[4]), math.cos(xm[4])


@jit(inline=True)
def step_row(
    x: tuple[float, ...], sin_phi: float, cos_phi: float, a1: float, a2: float, k: int,
    base: int, p: PVTOLTask, epsilon: float, dist: np.ndarray, table: np.ndarray,
    refs: np.ndarray, i: int, path: np.ndarray, rp: np.ndarray, rs: np.ndarray,
) -> tuple[Any, ...]:
    """One env's control step ``k -> k + 1``: the clipped action held for ``p.hold`` plant
    steps, each an RK4 of :mod:`airship_gym.pvtol.dynamics` under the disturbance
    ``dist[j]`` (``dist`` (L, 2) per plant step ``j`` of the episode, the last row held;
    empty: none), the reward of :mod:`airship_gym.metrics` summed over the plant steps and
    the loss checked after each. ``x`` the state, ``sin_phi, cos_phi`` of its roll,
    ``epsilon`` the plant's; the reference of row ``i`` at absolute plant step
    ``base + j``; ``path`` (hold, 3) receives ``(e_y, e_z, phi)`` of each plant step taken.
    ``rp`` / ``rs`` the realistic-plant parameter and state rows
    (:mod:`airship_gym.realism`): the commands pass through the actuator model and each
    plant step's true state enters the sensor ring when they are on.

    Returns ``(state kept, sin, cos of its roll, u1, u2, e_y, e_z, reward, terminated,
    finite, plant steps taken, applied u1, applied u2)``; a diverged plant step keeps the
    last finite state, a lost one ends the control step there, and the termination penalty
    is included.
    """
    a1 = clip(a1, -1.0, 1.0)
    a2 = clip(a2, -1.0, 1.0)
    u1, u2 = control_from_action(a1, a2, p)
    lim = p.max_position_error
    j0 = k * p.hold
    n_dist = dist.shape[0]
    reward = 0.0
    ok = True
    lost = False
    e_y = e_z = 0.0
    taken = 0
    v1, v2 = u1, u2
    for h in range(p.hold):
        j = j0 + h
        d_y = d_z = 0.0
        if n_dist:
            d_y, d_z = dist[min(j, n_dist - 1), 0], dist[min(j, n_dist - 1), 1]
        if actuating(rp):
            v1 = actuate(rp, rs, base + j, 0, u1)
            v2 = actuate(rp, rs, base + j, 1, u2)
        xn, sn, cn = rk4_substeps(x, v1, v2, epsilon, d_y, d_z, p.dt, p.substeps, sin_phi,
                                  cos_phi)
        r = reference_at(table, refs, i, base + j + 1, p.dt)
        if not within_limits(xn, r[0], r[3]):
            ok = False
            lost = True
            break
        x, sin_phi, cos_phi = xn, sn, cn
        taken = h + 1
        if sensing(rp):
            record_state(rp, rs, base + j + 1, x)
        e_y = x[0] - r[0]
        e_z = x[2] - r[3]
        path[h, 0], path[h, 1], path[h, 2] = e_y, e_z, x[4]
        reward += pvtol_step_reward(e_y, e_z, (a1, a2), p.dt, p.reward_tolerance)
        if is_lost(e_y, e_z, x[4], lim, p.max_abs_phi):
            lost = True
            break
    if taken == 0:  # diverged on the first plant step: the kept state's errors
        r = reference_at(table, refs, i, base + j0 + 1, p.dt)
        e_y = x[0] - r[0]
        e_z = x[2] - r[3]
    if lost:
        reward += pvtol_termination_penalty(p.episode_duration - (j0 + taken) * p.dt, lim)
    return x, sin_phi, cos_phi, u1, u2, e_y, e_z, reward, lost, ok, taken, v1, v2


@jit(inline=True)
def state_row(x: np.ndarray, i: int) -> tuple[float, float, float, float, float, float]:
    """Row ``i`` of an (m, 6) state array as a tuple."""
    return (x[i, 0], x[i, 1], x[i, 2], x[i, 3], x[i, 4], x[i, 5])


@jit(inline=True)
def write_info(
    info: np.ndarray, i: int, x: tuple[float, ...], r: tuple[float, ...], e_y: float,
    e_z: float, u1: float, u2: float, xm: tuple[float, ...], v1: float, v2: float,
) -> None:
    """Row ``i`` of ``info`` in the layout :data:`INFO`: the state, the reference
    position ``(y_d, z_d)`` of ``r`` (:func:`reference_at`), the errors, the control, the
    measured state ``xm`` and the applied control ``(v1, v2)``."""
    for m in range(6):
        info[i, m] = x[m]
        info[i, 12 + m] = xm[m]
    info[i, 6], info[i, 7], info[i, 8], info[i, 9] = r[0], r[3], e_y, e_z
    info[i, 10], info[i, 11] = u1, u2
    info[i, 18], info[i, 19] = v1, v2


@jit(inline=True)
def is_truncated(lost: bool, steps: int, p: PVTOLTask) -> bool:
    """The episode's time limit: ``p.n_steps`` control steps taken and not lost."""
    return not lost and steps >= p.n_steps


@jit(inline=True)
def start_row(
    x: tuple[float, ...], base: int, p: PVTOLTask, table: np.ndarray, refs: np.ndarray,
    i: int, obs: np.ndarray, sin_cos: np.ndarray, info: np.ndarray, rp: np.ndarray,
    rs: np.ndarray, z: np.ndarray,
) -> None:
    """An episode start at plant step ``base`` in state ``x``: its observation (of the
    measurement, :func:`observed`) into ``obs[i]``, sin/cos of its roll into
    ``sin_cos[:, i]`` and the info row of :func:`single_step` (hover control) into
    ``info[i]``. ``rs`` is the episode's fresh realistic-plant state row."""
    s, c = math.sin(x[4]), math.cos(x[4])
    xm, sm, cm = observed(x, s, c, rp, rs, base, base, z)
    write_observation(obs, i, xm, sm, cm, base, p, table, refs, i)
    sin_cos[0, i] = s
    sin_cos[1, i] = c
    r = reference_at(table, refs, i, base, p.dt)
    u1, u2 = HOVER_CONTROL
    write_info(info, i, x, r, x[0] - r[0], x[2] - r[3], u1, u2, xm, u1, u2)


@jit
def observe_rows(
    x: np.ndarray, base: np.ndarray, p: PVTOLTask, table: np.ndarray, refs: np.ndarray,
    obs: np.ndarray, sin_cos: np.ndarray, info: np.ndarray, rp: np.ndarray, rs: np.ndarray,
    z: np.ndarray,
) -> None:
    """Episode starts of the states ``x`` (m, 6) at plant steps ``base`` (m,) (references as
    :func:`reference_at`, row ``j`` of ``refs``; realistic-plant rows ``rp`` (m, P), fresh
    state rows ``rs`` (m, S), noise ``z`` (m, 6) or (m, 0)): :func:`start_row` of each."""
    for j in range(x.shape[0]):
        start_row(state_row(x, j), base[j], p, table, refs, j, obs, sin_cos, info,
                  plant_row(rp, j), plant_row(rs, j), plant_row(z, j))


@jit
def single_step(
    x: tuple[float, ...], sin_phi: float, cos_phi: float, a1: float, a2: float, k: int,
    base: int, task_fields: tuple[Any, ...], dist: np.ndarray, table: np.ndarray,
    refs: np.ndarray,
) -> tuple[Any, ...]:
    """:func:`realistic_single_step` of the ideal plant (sensors and actuators off: the
    rows are made here, three arguments fewer to unbox per call, ~1 us of a ~9 us step)."""
    rp = np.zeros(REALISM_HEADER)
    return single_step_rows(x, sin_phi, cos_phi, a1, a2, k, base, task_fields, dist, table,
                            refs, rp, rp[:1], rp[:0])


@jit
def realistic_single_step(
    x: tuple[float, ...], sin_phi: float, cos_phi: float, a1: float, a2: float, k: int,
    base: int, task_fields: tuple[Any, ...], dist: np.ndarray, table: np.ndarray,
    refs: np.ndarray, rp: np.ndarray, rs: np.ndarray, z: np.ndarray,
) -> tuple[Any, ...]:
    """:func:`single_step_rows` of a realistic plant (rows ``rp``, ``rs``, noise ``z``)."""
    return single_step_rows(x, sin_phi, cos_phi, a1, a2, k, base, task_fields, dist, table,
                            refs, rp, rs, z)


@jit(inline=True)
def single_step_rows(
    x: tuple[float, ...], sin_phi: float, cos_phi: float, a1: float, a2: float, k: int,
    base: int, task_fields: tuple[Any, ...], dist: np.ndarray, table: np.ndarray,
    refs: np.ndarray, rp: np.ndarray, rs: np.ndarray, z: np.ndarray,
) -> tuple[Any, ...]:
    """:func:`step_row` for the single env, with its outputs allocated here (fresh arrays each
    step, no Python-side allocation).

    ``task_fields`` is ``tuple(PVTOLTask)``: numba types a NamedTuple argument in Python on
    every call (~3.5 us, a fifth of a step), a plain tuple in C (~0.8 us); the record is
    rebuilt inside the compiled code. Returns ``(state kept, sin, cos, reward, terminated,
    truncated, finite, plant steps taken, obs, info, path)``: ``obs`` the observation (n,)
    float32 (unset when the state is not finite), ``info`` (20) the row of
    :data:`INFO`, ``path`` (hold, 3) the plant steps' ``(e_y, e_z, phi)``, NaN after a
    loss. ``rp`` / ``rs`` / ``z``: the realistic-plant rows and this step's sensor noise
    (:func:`observed`)."""
    p = PVTOLTask(*task_fields)
    obs = np.empty((1, STATE_OBSERVATION_SIZE + 2 * p.preview_steps), dtype=np.float32)
    info = np.empty((1, INFO_SIZE))
    path = np.full((p.hold, PATH_SIZE), np.nan)
    x, s, c, u1, u2, e_y, e_z, reward, lost, ok, taken, v1, v2 = step_row(
        x, sin_phi, cos_phi, a1, a2, k, base, p, p.epsilon, dist, table, refs, 0, path, rp, rs)
    j = base + k * p.hold + taken
    xm, sm, cm = observed(x, s, c, rp, rs, j, base, z)
    if ok:
        write_observation(obs, 0, xm, sm, cm, j, p, table, refs, 0)
    write_info(info, 0, x, reference_at(table, refs, 0, j, p.dt), e_y, e_z, u1, u2, xm, v1,
               v2)
    return (x, s, c, reward, lost, is_truncated(lost, k + 1, p), ok, taken, obs[0], info[0],
            path)


@jit(nogil=True)
def advance_rows(
    lo: int, hi: int,
    x: np.ndarray, sin_cos: np.ndarray, k: np.ndarray, base: np.ndarray, a: np.ndarray,
    p: PVTOLTask, epsilon: np.ndarray, dist: np.ndarray, table: np.ndarray, refs: np.ndarray,
    obs_prev: np.ndarray, restart: np.ndarray, starts: np.ndarray, start_base: np.ndarray,
    x_out: np.ndarray, sin_cos_out: np.ndarray, k_out: np.ndarray, base_out: np.ndarray,
    obs: np.ndarray, reward: np.ndarray, terminated: np.ndarray, truncated: np.ndarray,
    info: np.ndarray, diverged: np.ndarray, rp: np.ndarray, rs: np.ndarray, z: np.ndarray,
) -> None:
    """:func:`step_row` of rows ``lo <= i < hi`` of ``x`` (N, 6) with action ``a[i]`` and
    plant ``epsilon[i]``, into the ``*_out`` rows; rows with ``restart[i]`` start an episode
    from ``starts[i]`` at plant step ``start_base[i]`` instead (a next-step autoreset: step
    0, reward 0, not done, hover control).

    ``sin_cos`` (2, N): sin/cos of each row's roll; ``k`` the control step counts before the
    step and ``base`` the rows' episode-start plant steps; ``dist`` (N, L, 2) the rows'
    disturbance paths (L = 0: none); ``table`` / ``refs`` as :func:`reference_at`;
    ``obs_prev`` the observations a diverged row keeps; ``info`` (N, 20) as
    :func:`single_step`'s; ``rp`` (N, P) / ``rs`` (N, S) the rows' realistic-plant rows (a
    restarted row's ``rs`` already fresh) and ``z`` (N, 6) or (N, 0) their sensor noise.
    Without the GIL: threads may run disjoint row ranges at once.
    """
    # owner-less views (jit.borrowed): no reference counting in the loop
    dist, table, refs, obs, obs_prev = (borrowed(dist), borrowed(table), borrowed(refs),
                                        borrowed(obs), borrowed(obs_prev))
    info, sin_cos_out = borrowed(info), borrowed(sin_cos_out)
    # every other array argument too: no reference count (atomic, shared by the threads)
    x, sin_cos, k, base = borrowed(x), borrowed(sin_cos), borrowed(k), borrowed(base)
    a, epsilon = borrowed(a), borrowed(epsilon)
    restart, starts = borrowed(restart), borrowed(starts)
    start_base, x_out = borrowed(start_base), borrowed(x_out)
    k_out, base_out = borrowed(k_out), borrowed(base_out)
    reward, terminated = borrowed(reward), borrowed(terminated)
    truncated, diverged = borrowed(truncated), borrowed(diverged)
    rp, rs, z = borrowed(rp), borrowed(rs), borrowed(z)
    path = np.empty((p.hold, PATH_SIZE))
    for i in range(lo, hi):
        rpi, rsi, zi = plant_row(rp, i), plant_row(rs, i), plant_row(z, i)
        if restart[i]:
            xs = state_row(starts, i)
            start_row(xs, start_base[i], p, table, refs, i, obs, sin_cos_out, info, rpi, rsi,
                      zi)
            for m in range(6):
                x_out[i, m] = xs[m]
            k_out[i] = 0
            base_out[i] = start_base[i]
            reward[i] = 0.0
            terminated[i] = truncated[i] = diverged[i] = False
            continue
        xi, s, c, u1, u2, e_y, e_z, rew, lost, ok, taken, v1, v2 = step_row(
            state_row(x, i), sin_cos[0, i], sin_cos[1, i], a[i, 0], a[i, 1], k[i], base[i],
            p, epsilon[i], dist[i], table, refs, i, path, rpi, rsi)
        step = k[i] + 1
        k_out[i] = step
        base_out[i] = base[i]
        j = base[i] + k[i] * p.hold + taken
        xm, sm, cm = observed(xi, s, c, rpi, rsi, j, base[i], zi)
        if ok:
            write_observation(obs, i, xm, sm, cm, j, p, table, refs, i)
        else:
            obs[i] = obs_prev[i]
        for m in range(6):
            x_out[i, m] = xi[m]
        write_info(info, i, xi, reference_at(table, refs, i, j, p.dt), e_y, e_z, u1, u2, xm,
                   v1, v2)
        sin_cos_out[0, i] = s
        sin_cos_out[1, i] = c
        reward[i] = rew
        terminated[i] = lost
        truncated[i] = is_truncated(lost, step, p)
        diverged[i] = not ok
