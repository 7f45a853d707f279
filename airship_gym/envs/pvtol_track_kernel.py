"""The PVTOL step compiled (numba): one call per step for the single env
(:func:`single_step`, used by :meth:`~airship_gym.envs.pvtol_track.PVTOLTrackEnv.step`) and one
pass over all sub-envs for :class:`~airship_gym.envs.pvtol_track_vector.PVTOLTrackVectorEnv`
(:func:`advance_rows`); without numba both envs use their Python / numpy paths.

:func:`step_row` is the single env's step (:meth:`~airship_gym.envs.pvtol_track.
PVTOLTrackEnv.step`) for one env: it calls the task rules of
:mod:`airship_gym.envs.pvtol_track` and the RK4 of :mod:`airship_gym.pvtol.dynamics` on floats
(the same functions, compiled by :func:`airship_gym.jit.compile_chain`), so every sub-env
executes the single env's IEEE operations in its order. Why a loop instead of numpy columns:
the batched numpy step makes ~80 passes over (N,) temporaries (~0.45 us per env at N = 4096)
and ~300 us of call overhead per step at any N; one compiled pass keeps each env's state in
registers, and numba's libm ``sin``/``cos`` pair costs ~14 ns per env here (numpy's ~31 ns).
"""

from __future__ import annotations

import functools
from collections.abc import Callable
from typing import Any

import numpy as np

from airship_gym import jit
from airship_gym.envs.pvtol_track import (
    ElementOps,
    _clip_float,
    _where_float,
    control_from_action,
    is_lost,
    tracking_observation,
    within_limits,
)
from airship_gym.metrics import (
    pvtol_step_reward,
    pvtol_termination_penalty,
    termination_penalty,
)
from airship_gym.pvtol.dynamics import HOVER_CONTROL, _rk4_substeps


def reference_row(ref: np.ndarray, row: int) -> tuple[float, ...]:
    """Row ``row`` of an (m, 10) array of :func:`~airship_gym.envs.pvtol_track.
    reference_terms` as a tuple (one row: one or two cache lines, wherever the sub-envs'
    steps are)."""
    return (ref[row, 0], ref[row, 1], ref[row, 2], ref[row, 3], ref[row, 4], ref[row, 5],
            ref[row, 6], ref[row, 7], ref[row, 8], ref[row, 9])


def state_row(x: np.ndarray, i: int) -> tuple[float, ...]:
    """Row ``i`` of an (m, 6) state array as a tuple."""
    return (x[i, 0], x[i, 1], x[i, 2], x[i, 3], x[i, 4], x[i, 5])


def start_row(
    x: Any, r: Any, lim: float, obs: np.ndarray, sin_cos: np.ndarray, j: int, ops: ElementOps,
) -> None:
    """An episode start's observation of state ``x`` (reference ``r`` at t = 0) into
    ``obs[j]``, and sin/cos of its roll into ``sin_cos[:, j]`` (the single env's reset)."""
    s, c = ops.sin(x[4]), ops.cos(x[4])
    o = tracking_observation(x, r, 0.0, lim, ops, (s, c))
    for i in range(14):
        obs[j, i] = o[i]
    sin_cos[0, j] = s
    sin_cos[1, j] = c


def observe_rows(
    x: np.ndarray, ref: np.ndarray, ref_by_step: bool, lim: float, ops: ElementOps,
    obs: np.ndarray, sin_cos: np.ndarray,
) -> None:
    """Observations at step 0 of the states ``x`` (m, 6) (resets), with the reference
    row 0 of ``ref`` when ``ref_by_step`` (a table), else row ``j`` for state ``j``."""
    for j in range(x.shape[0]):
        start_row(state_row(x, j), reference_row(ref, 0 if ref_by_step else j), lim, obs,
                  sin_cos, j, ops)


def step_row(
    x: Any, sin_cos: tuple[float, float], a1: float, a2: float, step: int, scales: Any,
    epsilon: float, d_y: float, d_z: float, r: Any, dt: float, substeps: int, n_steps: int,
    lim: float, max_phi: float, duration: float, ops: ElementOps,
) -> tuple[Any, ...]:
    """One env's step (:meth:`PVTOLTrackEnv.step` after the action check) to step count
    ``step``: ``x`` the state, ``sin_cos`` of its roll, ``r`` the reference terms after the
    step, the termination penalty included. Returns ``(state kept, sin, cos of its
    roll, observation (14 floats; of the new state, unused when it diverged), u1, u2, e_y,
    e_z, reward, terminated, finite)``."""
    a1 = ops.clip(a1, -1.0, 1.0)
    a2 = ops.clip(a2, -1.0, 1.0)
    u1, u2 = control_from_action(a1, a2, scales, ops)
    xn, sc = _rk4_substeps(x, u1, u2, epsilon, d_y, d_z, dt, substeps, ops.sin, ops.cos,
                           sin_cos)
    ok = within_limits(xn)
    s, c = sin_cos
    if ok:  # else: the last finite state (and observation) are kept
        x = xn
        s, c = sc
    o = tracking_observation(x, r, step / n_steps, lim, ops, (s, c))
    e_y = x[0] - r[0]
    e_z = x[2] - r[3]
    lost = not ok or is_lost(e_y, e_z, x[4], lim, max_phi)
    reward = pvtol_step_reward(e_y, e_z, (a1, a2), dt)
    if lost:
        reward += pvtol_termination_penalty(duration - step * dt, lim)
    return x, s, c, o, u1, u2, e_y, e_z, reward, lost, ok


def advance_rows(
    x: np.ndarray, sin_cos: np.ndarray, k: np.ndarray, a: np.ndarray, scales: Any,
    epsilon: np.ndarray, d: np.ndarray, ref: np.ndarray, ref_by_step: bool,
    dt: float, substeps: int, n_steps: int, lim: float, max_phi: float, duration: float,
    obs_prev: np.ndarray, restart: np.ndarray, starts: np.ndarray,
    ops: ElementOps, x_out: np.ndarray, sin_cos_out: np.ndarray, k_out: np.ndarray,
    obs: np.ndarray, reward: np.ndarray, terminated: np.ndarray, truncated: np.ndarray,
    u: np.ndarray, diverged: np.ndarray, reference: np.ndarray, error: np.ndarray,
) -> None:
    """:func:`step_row` of every row ``i`` of ``x`` (N, 6) with action ``a[i]``, into the
    ``*_out`` rows; rows with ``restart[i]`` start an episode from ``starts[i]`` instead
    (a next-step autoreset: step count 0, reward 0, not done, hover control, the reference
    at t = 0: row 0 of a table, else ``ref[i]``).

    ``sin_cos`` (2, N): sin/cos of each row's roll; ``k`` the step counts before the step;
    ``ref`` (n_steps + 1, 10) a reference table indexed by step when ``ref_by_step``, else
    (N, 10) each row's reference after the step; ``d`` (N, 2) the disturbances held;
    ``obs_prev`` the observations a diverged row keeps.
    """
    for i in range(x.shape[0]):
        if restart[i]:
            xs = state_row(starts, i)
            r = reference_row(ref, 0 if ref_by_step else i)
            start_row(xs, r, lim, obs, sin_cos_out, i, ops)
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
        r = reference_row(ref, min(step, n_steps) if ref_by_step else i)
        xi, s, c, o, u1, u2, e_y, e_z, rew, lost, ok = step_row(
            state_row(x, i), (sin_cos[0, i], sin_cos[1, i]), a[i, 0], a[i, 1], step, scales,
            epsilon[i], d[i, 0], d[i, 1], r, dt, substeps, n_steps, lim, max_phi, duration, ops)
        if ok:
            for j in range(14):
                obs[i, j] = o[j]
        else:
            obs[i] = obs_prev[i]
        for j in range(6):
            x_out[i, j] = xi[j]
        sin_cos_out[0, i] = s
        sin_cos_out[1, i] = c
        reward[i] = rew
        terminated[i] = lost
        truncated[i] = not lost and step >= n_steps
        u[i, 0] = u1
        u[i, 1] = u2
        diverged[i] = not ok
        reference[i, 0] = r[0]
        reference[i, 1] = r[3]
        error[i, 0] = e_y
        error[i, 1] = e_z


def single_step(
    x: Any, sin_cos: tuple[float, float], a1: float, a2: float, step: int, constants: Any,
    d: tuple[float, float], table: np.ndarray, ops: ElementOps, obs: np.ndarray,
    info: np.ndarray,
) -> tuple[Any, float, float, float, bool, bool]:
    """:func:`step_row` for the single env: ``constants`` its ``(scales, eps, dt, substeps,
    n_steps, lim, max_phi, duration)``, ``table`` its (n_steps + 1, 10) reference table;
    writes the observation into ``obs`` (when finite) and ``(state, y_d, z_d, e_y, e_z, u1,
    u2)`` into ``info`` (12); returns ``(state kept, sin, cos, reward, terminated, finite)``."""
    scales, eps, dt, substeps, n_steps, lim, max_phi, duration = constants
    r = reference_row(table, min(step, n_steps))
    x, s, c, o, u1, u2, e_y, e_z, reward, lost, ok = step_row(
        x, sin_cos, a1, a2, step, scales, eps, d[0], d[1], r, dt, substeps, n_steps, lim,
        max_phi, duration, ops)
    if ok:
        for j in range(14):
            obs[j] = o[j]
    for j in range(6):
        info[j] = x[j]
    info[6], info[7], info[8], info[9], info[10], info[11] = r[0], r[3], e_y, e_z, u1, u2
    return x, s, c, reward, lost, ok


@functools.lru_cache(maxsize=1)
def _chain() -> tuple[dict[str, Any], ElementOps]:
    """The compiled functions and ops (numba must be enabled)."""
    per_row = [
        _clip_float, _where_float, control_from_action, tracking_observation, within_limits,
        is_lost, pvtol_step_reward, termination_penalty, pvtol_termination_penalty,
        _rk4_substeps, reference_row, state_row, start_row, step_row,
    ]
    chain = jit.compile_chain([*per_row, observe_rows, advance_rows, single_step],
                              inline={f.__name__ for f in per_row})
    f = jit.scalar_math()
    return chain, ElementOps(f["sin"], f["cos"], chain["_where_float"], chain["_clip_float"])


@functools.lru_cache(maxsize=1)
def compiled_single_step() -> Callable | None:
    """:func:`single_step` compiled, the ops built in (same arguments without ``ops``);
    None without numba or with ``AIRSHIP_GYM_JIT=0``."""
    if not jit.enabled():
        return None
    chain, ops = _chain()
    run = chain["single_step"]

    def kernel(x, sin_cos, a1, a2, step, constants, d, table, obs, info):  # numba types them
        return run(x, sin_cos, a1, a2, step, constants, d, table, ops, obs, info)

    return jit.njit(kernel)


@functools.lru_cache(maxsize=1)
def compiled_observe() -> Callable | None:
    """:func:`observe_rows` compiled, the ops built in (same arguments without ``ops``);
    None without numba or with ``AIRSHIP_GYM_JIT=0``."""
    if not jit.enabled():
        return None
    chain, ops = _chain()
    run = chain["observe_rows"]

    def kernel(x, ref, ref_by_step, lim, obs, sin_cos):  # numba types them
        run(x, ref, ref_by_step, lim, ops, obs, sin_cos)

    return jit.njit(kernel)


@functools.lru_cache(maxsize=1)
def compiled_advance() -> Callable | None:
    """:func:`advance_rows` compiled with the compiled float rules and libm ``sin``/``cos``
    built in (same arguments without ``ops``); None without numba or with
    ``AIRSHIP_GYM_JIT=0``."""
    if not jit.enabled():
        return None
    chain, ops = _chain()
    run = chain["advance_rows"]

    def kernel(x, sin_cos, k, a, scales, epsilon, d, ref, ref_by_step, dt, substeps, n_steps,
               lim, max_phi, duration, obs_prev, restart, starts, x_out,
               sin_cos_out, k_out, obs, reward, terminated, truncated, u, diverged,
               reference, error):  # numba types them
        run(x, sin_cos, k, a, scales, epsilon, d, ref, ref_by_step, dt, substeps, n_steps,
            lim, max_phi, duration, obs_prev, restart, starts, ops, x_out,
            sin_cos_out, k_out, obs, reward, terminated, truncated, u, diverged, reference,
            error)

    return jit.njit(kernel)
