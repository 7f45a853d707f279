"""The PVTOL tracking task (Zhu & Chen 2019), every rule written once.

A frozen parameter record (:class:`PVTOLTask`, built by the env from its validated
arguments) and plain scalar functions: the action map (:func:`control_from_action`), the
reference (:func:`reference_terms`), the observation (:func:`tracking_observation`), the
divergence and loss tests, the episode start (:func:`draw_episode_start`) and the step
(:func:`step_row`: action map, RK4 of :mod:`airship_gym.pvtol.dynamics`, reference,
observation, reward of :mod:`airship_gym.metrics`, termination). All but the episode start are
:func:`~airship_gym.jit.jit` functions; every runtime is a call or a loop around
:func:`step_row`: :func:`single_step` for :class:`~airship_gym.envs.pvtol_track.PVTOLTrackEnv`,
:func:`advance_rows` (with next-step autoresets) for
:class:`~airship_gym.envs.pvtol_track_vector.PVTOLTrackVectorEnv`.

A reward change is an edit of :func:`step_row` (or of the metrics it calls) and nothing else.
"""

from __future__ import annotations

import math
from typing import Any, NamedTuple

import numpy as np

from airship_gym.elementwise import clip
from airship_gym.jit import jit
from airship_gym.metrics import pvtol_step_reward, pvtol_termination_penalty
from airship_gym.pvtol.dynamics import HOVER_CONTROL, rk4_substeps

OBSERVATION_SIZE = 14
INFO_SIZE = 12
"""Floats per step the compiled step writes for ``info``: state (6), ``y_d, z_d``,
``e_y, e_z``, ``u1, u2``."""

DIVERGENCE_LIMIT = 1e6
"""A state component beyond this magnitude (or non-finite) counts as diverged."""

MAX_TABLE_STEPS = 200_000
"""Episodes up to this many steps look the reference up in a table (80 B per step)."""


class PVTOLTask(NamedTuple):
    """The step's constants, built from an env's validated arguments (frozen)."""

    u1_below: float
    """``trim - low`` of ``u1_bounds`` (the scale of negative ``a1``)."""
    u1_above: float
    u2_below: float
    u2_above: float
    epsilon: float
    dt: float
    substeps: int
    n_steps: int
    max_position_error: float
    max_abs_phi: float
    episode_duration: float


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
    ``a = 0`` the hover trim, ``a = +-1`` the bounds."""
    return (
        HOVER_CONTROL[0] + a1 * (p.u1_above if a1 >= 0.0 else p.u1_below),
        HOVER_CONTROL[1] + a2 * (p.u2_above if a2 >= 0.0 else p.u2_below),
    )


@jit(inline=True)
def reference_terms(
    t: float, radius: float, omega: float, switch_time: float, radius2: float, omega2: float,
    continuous_phase: bool,
) -> tuple[float, float, float, float, float, float, float, float, float, float]:
    """``(y_d, y_d', y_d'', z_d, z_d', z_d'', sin, cos of phase, omega, R)`` at time ``t``.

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
    return (r * c, -r1 * s, -r2 * c, r * s, r1 * c, -r2 * s, s, c, w, r)


@jit
def reference_table(n_steps: int, dt: float, ref: ReferenceParameters) -> np.ndarray:
    """:func:`reference_terms` at ``t = k dt`` for ``k = 0..n_steps``, (n_steps + 1, 10):
    the reference depends on the step index only, so the steps look it up."""
    table = np.empty((n_steps + 1, 10))
    for k in range(n_steps + 1):
        row = reference_terms(k * dt, ref[0], ref[1], ref[2], ref[3], ref[4], ref[5])
        for j in range(10):
            table[k, j] = row[j]
    return table


@jit(inline=True)
def reference_at(
    table: np.ndarray, refs: np.ndarray, i: int, step: int, dt: float
) -> tuple[float, ...]:
    """Reference terms at ``step``: the row of ``table`` (n_steps + 1, 10) when it has rows,
    else :func:`reference_terms` of row ``i`` of ``refs`` (m, 6) (per-env references)."""
    if table.shape[0]:
        k = min(step, table.shape[0] - 1)
        return (table[k, 0], table[k, 1], table[k, 2], table[k, 3], table[k, 4], table[k, 5],
                table[k, 6], table[k, 7], table[k, 8], table[k, 9])
    return reference_terms(step * dt, refs[i, 0], refs[i, 1], refs[i, 2], refs[i, 3],
                           refs[i, 4], refs[i, 5] != 0.0)


@jit(inline=True)
def tracking_observation(
    x: tuple[float, ...], r: tuple[float, ...], frac: float, lim: float, sin_phi: float,
    cos_phi: float,
) -> tuple[float, ...]:
    """The 14 observation components (the env's docstring table) from state and reference."""
    y, vy, z, vz, _, w = x
    y_d, vy_d, ay_d, z_d, vz_d, az_d, s, c, omega, radius = r
    return (
        clip(y - y_d, -lim, lim), clip(z - z_d, -lim, lim), vy - vy_d, vz - vz_d,
        sin_phi, cos_phi, w, ay_d, az_d, s, c, omega, radius, frac,
    )


@jit(inline=True)
def within_limits(x: tuple[float, ...]) -> bool:
    """True when every state component is finite and below :data:`DIVERGENCE_LIMIT`."""
    lim = DIVERGENCE_LIMIT
    y, vy, z, vz, phi, w = x
    return (abs(y) < lim and abs(vy) < lim and abs(z) < lim and abs(vz) < lim
            and abs(phi) < lim and abs(w) < lim)


@jit(inline=True)
def is_lost(e_y: float, e_z: float, phi: float, max_position_error: float,
            max_abs_phi: float) -> bool:
    """Loss (termination): ``||e|| > max_position_error`` or ``|phi| > max_abs_phi``."""
    return e_y * e_y + e_z * e_z > max_position_error**2 or abs(phi) > max_abs_phi


def draw_episode_start(
    rng: np.random.Generator, initial_state: tuple[float, ...],
    noise: tuple[float, ...] | None, disturbance: Any, n_steps: int, dt: float,
) -> tuple[tuple[float, ...], np.ndarray | None]:
    """Initial state (with uniform noise) and disturbance path (None if zero) of an episode,
    drawn from ``rng`` in a fixed order (noise, then gusts): equal seeds, equal starts."""
    x0 = initial_state
    if noise is not None:
        w = np.asarray(noise)
        x0 = tuple((np.asarray(x0) + rng.uniform(-w, w)).tolist())
    path = None if disturbance.is_zero else disturbance.sample_path(rng, n_steps, dt)
    return tuple(float(v) for v in x0), path


# ------------------------------------------------------------------------------ the step
@jit(inline=True)
def step_row(
    x: tuple[float, ...], sin_phi: float, cos_phi: float, a1: float, a2: float, step: int,
    p: PVTOLTask, epsilon: float, d_y: float, d_z: float, r: tuple[float, ...],
) -> tuple[Any, ...]:
    """One env's step to step count ``step``: ``x`` the state, ``sin_phi, cos_phi`` of its
    roll, ``epsilon`` the plant's (``p.epsilon`` in the single env), ``r`` the reference
    terms after the step, ``(d_y, d_z)`` the disturbance held.

    Returns ``(state kept, sin, cos of its roll, observation (14 floats; unused when the
    state diverged), u1, u2, e_y, e_z, reward, terminated, finite)``; a diverged step keeps
    the last finite state and the termination penalty is included.
    """
    a1 = clip(a1, -1.0, 1.0)
    a2 = clip(a2, -1.0, 1.0)
    u1, u2 = control_from_action(a1, a2, p)
    xn, sn, cn = rk4_substeps(x, u1, u2, epsilon, d_y, d_z, p.dt, p.substeps, sin_phi,
                              cos_phi)
    ok = within_limits(xn)
    s, c = sin_phi, cos_phi
    if ok:
        x = xn
        s, c = sn, cn
    lim = p.max_position_error
    o = tracking_observation(x, r, step / p.n_steps, lim, s, c)
    e_y = x[0] - r[0]
    e_z = x[2] - r[3]
    lost = not ok or is_lost(e_y, e_z, x[4], lim, p.max_abs_phi)
    reward = pvtol_step_reward(e_y, e_z, (a1, a2), p.dt)
    if lost:
        reward += pvtol_termination_penalty(p.episode_duration - step * p.dt, lim)
    return x, s, c, o, u1, u2, e_y, e_z, reward, lost, ok


@jit(inline=True)
def start_row(
    x: tuple[float, ...], r: tuple[float, ...], lim: float, obs: np.ndarray,
    sin_cos: np.ndarray, j: int,
) -> None:
    """An episode start's observation of state ``x`` (reference ``r`` at t = 0) into
    ``obs[j]``, and sin/cos of its roll into ``sin_cos[:, j]``."""
    s, c = math.sin(x[4]), math.cos(x[4])
    o = tracking_observation(x, r, 0.0, lim, s, c)
    for i in range(OBSERVATION_SIZE):
        obs[j, i] = o[i]
    sin_cos[0, j] = s
    sin_cos[1, j] = c


@jit(inline=True)
def state_row(x: np.ndarray, i: int) -> tuple[float, float, float, float, float, float]:
    """Row ``i`` of an (m, 6) state array as a tuple."""
    return (x[i, 0], x[i, 1], x[i, 2], x[i, 3], x[i, 4], x[i, 5])


@jit
def observe_rows(
    x: np.ndarray, table: np.ndarray, refs: np.ndarray, lim: float, obs: np.ndarray,
    sin_cos: np.ndarray, info: np.ndarray,
) -> None:
    """Episode starts of the states ``x`` (m, 6): observations into ``obs`` (m, 14), sin/cos
    of their rolls into ``sin_cos`` (2, m) and the info rows of :func:`single_step` into
    ``info`` (m, 12; hover control); references as :func:`reference_at` at step 0."""
    for j in range(x.shape[0]):
        xs = state_row(x, j)
        r = reference_at(table, refs, j, 0, 0.0)
        start_row(xs, r, lim, obs, sin_cos, j)
        for i in range(6):
            info[j, i] = xs[i]
        info[j, 6], info[j, 7] = r[0], r[3]
        info[j, 8], info[j, 9] = xs[0] - r[0], xs[2] - r[3]
        info[j, 10], info[j, 11] = HOVER_CONTROL


@jit
def single_step(
    x: tuple[float, ...], sin_phi: float, cos_phi: float, a1: float, a2: float, step: int,
    p: PVTOLTask, d_y: float, d_z: float, table: np.ndarray, refs: np.ndarray,
    obs: np.ndarray, info: np.ndarray,
) -> tuple[Any, ...]:
    """:func:`step_row` for the single env: writes the observation into ``obs`` (14; when the
    state is finite) and ``(state, y_d, z_d, e_y, e_z, u1, u2)`` into ``info`` (12); returns
    ``(state kept, sin, cos, reward, terminated, finite)``."""
    r = reference_at(table, refs, 0, step, p.dt)
    x, s, c, o, u1, u2, e_y, e_z, reward, lost, ok = step_row(
        x, sin_phi, cos_phi, a1, a2, step, p, p.epsilon, d_y, d_z, r)
    if ok:
        for j in range(OBSERVATION_SIZE):
            obs[j] = o[j]
    for j in range(6):
        info[j] = x[j]
    info[6], info[7], info[8], info[9], info[10], info[11] = r[0], r[3], e_y, e_z, u1, u2
    return x, s, c, reward, lost, ok


@jit
def advance_rows(
    x: np.ndarray, sin_cos: np.ndarray, k: np.ndarray, a: np.ndarray, p: PVTOLTask,
    epsilon: np.ndarray, d: np.ndarray, table: np.ndarray, refs: np.ndarray,
    obs_prev: np.ndarray, restart: np.ndarray, starts: np.ndarray,
    x_out: np.ndarray, sin_cos_out: np.ndarray, k_out: np.ndarray, obs: np.ndarray,
    reward: np.ndarray, terminated: np.ndarray, truncated: np.ndarray, u: np.ndarray,
    diverged: np.ndarray, reference: np.ndarray, error: np.ndarray,
) -> None:
    """:func:`step_row` of every row ``i`` of ``x`` (N, 6) with action ``a[i]`` and plant
    ``epsilon[i]``, into the ``*_out`` rows; rows with ``restart[i]`` start an episode from
    ``starts[i]`` instead (a next-step autoreset: step 0, reward 0, not done, hover control).

    ``sin_cos`` (2, N): sin/cos of each row's roll; ``k`` the step counts before the step;
    ``table`` / ``refs`` as :func:`reference_at`; ``d`` (N, 2) the disturbances held;
    ``obs_prev`` the observations a diverged row keeps.
    """
    lim = p.max_position_error
    for i in range(x.shape[0]):
        if restart[i]:
            xs = state_row(starts, i)
            r = reference_at(table, refs, i, 0, p.dt)
            start_row(xs, r, lim, obs, sin_cos_out, i)
            for j in range(6):
                x_out[i, j] = xs[j]
            k_out[i] = 0
            reward[i] = 0.0
            terminated[i] = truncated[i] = diverged[i] = False
            u[i, 0], u[i, 1] = HOVER_CONTROL
            reference[i, 0], reference[i, 1] = r[0], r[3]
            error[i, 0], error[i, 1] = xs[0] - r[0], xs[2] - r[3]
            continue
        step = k[i] + 1
        k_out[i] = step
        r = reference_at(table, refs, i, step, p.dt)
        xi, s, c, o, u1, u2, e_y, e_z, rew, lost, ok = step_row(
            state_row(x, i), sin_cos[0, i], sin_cos[1, i], a[i, 0], a[i, 1], step,
            p, epsilon[i], d[i, 0], d[i, 1], r)
        if ok:
            for j in range(OBSERVATION_SIZE):
                obs[i, j] = o[j]
        else:
            obs[i] = obs_prev[i]
        for j in range(6):
            x_out[i, j] = xi[j]
        sin_cos_out[0, i] = s
        sin_cos_out[1, i] = c
        reward[i] = rew
        terminated[i] = lost
        truncated[i] = not lost and step >= p.n_steps
        u[i, 0] = u1
        u[i, 1] = u2
        diverged[i] = not ok
        reference[i, 0] = r[0]
        reference[i, 1] = r[3]
        error[i, 0] = e_y
        error[i, 1] = e_z
