"""One compiled pass over all sub-envs for :class:`~airship_gym.envs.pvtol_track_vector.
PVTOLTrackVectorEnv` (numba; the numpy path is used without it).

:func:`advance_rows` is the single env's step (:meth:`~airship_gym.envs.pvtol_track.
PVTOLTrackEnv.step`) written as a loop over rows: it calls the task rules of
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
from airship_gym.pvtol.dynamics import _rk4_substeps


def advance_rows(
    x: np.ndarray, sin_cos: np.ndarray, k: np.ndarray, a: np.ndarray, scales: Any,
    epsilon: np.ndarray, d: np.ndarray, ref: np.ndarray, ref_by_step: bool,
    dt: float, substeps: int, n_steps: int, lim: float, max_phi: float, duration: float,
    no_penalty: np.ndarray, obs_prev: np.ndarray, ops: ElementOps,
    x_out: np.ndarray, sin_cos_out: np.ndarray, obs: np.ndarray, reward: np.ndarray,
    terminated: np.ndarray, truncated: np.ndarray, u: np.ndarray, diverged: np.ndarray,
    reference: np.ndarray, error: np.ndarray,
) -> None:
    """Step row ``i`` of ``x`` (N, 6) with action ``a[i]``; write the ``*_out`` rows.

    ``sin_cos`` (2, N): sin/cos of each row's roll; ``k`` the step counts before the step;
    ``ref`` (10, n_steps + 1) a reference table indexed by step when ``ref_by_step``, else
    (10, N) each row's reference after the step; ``d`` (N, 2) the disturbances held;
    ``no_penalty`` rows whose termination is not charged (they autoreset next step);
    ``obs_prev`` the observations a diverged row keeps.
    """
    for i in range(x.shape[0]):
        a1 = ops.clip(a[i, 0], -1.0, 1.0)
        a2 = ops.clip(a[i, 1], -1.0, 1.0)
        u1, u2 = control_from_action(a1, a2, scales, ops)
        xi = (x[i, 0], x[i, 1], x[i, 2], x[i, 3], x[i, 4], x[i, 5])
        xn = _rk4_substeps(xi, u1, u2, epsilon[i], d[i, 0], d[i, 1], dt, substeps,
                           ops.sin, ops.cos, (sin_cos[0, i], sin_cos[1, i]))
        step = k[i] + 1
        col = min(step, n_steps) if ref_by_step else i
        r = (ref[0, col], ref[1, col], ref[2, col], ref[3, col], ref[4, col], ref[5, col],
             ref[6, col], ref[7, col], ref[8, col], ref[9, col])
        ok = within_limits(xn)
        if ok:  # else: the last finite state and observation are kept
            xi = xn
            s, c = ops.sin(xn[4]), ops.cos(xn[4])
            o = tracking_observation(xn, r, step / n_steps, lim, ops, (s, c))
            for j in range(14):
                obs[i, j] = o[j]
        else:
            s, c = sin_cos[0, i], sin_cos[1, i]
            obs[i] = obs_prev[i]
        for j in range(6):
            x_out[i, j] = xi[j]
        sin_cos_out[0, i] = s
        sin_cos_out[1, i] = c
        e_y = xi[0] - r[0]
        e_z = xi[2] - r[3]
        lost = not ok or is_lost(e_y, e_z, xi[4], lim, max_phi)
        rew = pvtol_step_reward(e_y, e_z, (a1, a2), dt)
        if lost and not no_penalty[i]:
            rew += pvtol_termination_penalty(duration - step * dt, lim)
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


@functools.lru_cache(maxsize=1)
def compiled_advance() -> Callable | None:
    """:func:`advance_rows` compiled with the compiled float rules and libm ``sin``/``cos``
    built in (same arguments without ``ops``); None without numba or with
    ``AIRSHIP_GYM_JIT=0``."""
    if not jit.enabled():
        return None
    chain = jit.compile_chain([
        _clip_float, _where_float, control_from_action, tracking_observation, within_limits,
        is_lost, pvtol_step_reward, termination_penalty, pvtol_termination_penalty,
        _rk4_substeps, advance_rows,
    ])
    f = jit.scalar_math()
    ops = ElementOps(f["sin"], f["cos"], chain["_where_float"], chain["_clip_float"])
    run = chain["advance_rows"]

    def kernel(x, sin_cos, k, a, scales, epsilon, d, ref, ref_by_step, dt, substeps, n_steps,
               lim, max_phi, duration, no_penalty, obs_prev, x_out, sin_cos_out, obs, reward,
               terminated, truncated, u, diverged, reference, error):  # numba types them
        run(x, sin_cos, k, a, scales, epsilon, d, ref, ref_by_step, dt, substeps, n_steps,
            lim, max_phi, duration, no_penalty, obs_prev, ops, x_out, sin_cos_out, obs,
            reward, terminated, truncated, u, diverged, reference, error)

    return jit.njit(kernel)
