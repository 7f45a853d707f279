"""The glide step compiled (numba), in mean wind: one call per step for the single env
(``compiled_kernels(...)[2]``, used by :meth:`~airship_gym.envs.airship_glide.
AirshipGlideEnv.step`) and one pass over all sub-envs for :class:`~airship_gym.envs.
airship_glide_vector.AirshipGlideVectorEnv` (:func:`advance_rows`); gusts and installs without
numba use the Python / numpy paths.

:func:`step_row` is the single env's step (:meth:`~airship_gym.envs.airship_glide.
AirshipGlideEnv.step`) for one env, :func:`observe_rows` the observation of resets: they
call the same functions — the RK4 substeps of :mod:`airship_gym.airship.
glide_rk4`, the task rules of :mod:`airship_gym.envs.airship_glide`, the path deviation of
:mod:`airship_gym.airship.glide_path` and the rewards of :mod:`airship_gym.metrics` — compiled
by :func:`airship_gym.jit.compile_chain`. Two rules are restated in loop form, each equal by
construction and pinned by the vector-vs-single tests: the segment index (``bisect_right`` on
the switch thresholds, :meth:`~airship_gym.airship.glide_path.GlideSchedule.segment_index`)
and :func:`~airship_gym.envs.airship_common.clip_observation` (entry by entry: inside the
bounds ``min(max(v, -B), B) == v``). Why: the numpy step makes ~600 passes over (N,)
temporaries (~1.6 us per env) and ~1 ms of call overhead; compiled, the RK4 is ~0.35 us per
env.
"""

from __future__ import annotations

import functools
import math
from collections.abc import Callable, Sequence
from typing import Any

import numpy as np

from airship_gym import jit
from airship_gym.airship import glide_rk4
from airship_gym.airship.glide_path import leg_offset
from airship_gym.envs.airship_common import OBS_BOUND
from airship_gym.envs.airship_glide import (
    ElementOps,
    _where_float,
    air_relative_glide,
    glide_observation,
    internal_motion,
    left_envelope,
    time_to_switch,
)
from airship_gym.metrics import (
    glide_loss_cost_rate,
    glide_step_reward,
    glide_termination_penalty,
    termination_penalty,
)

Task = tuple[np.ndarray, ...]
"""``(targets (C, S, 5), last (C,), thresholds (T,), legs (C, S, 4), gains (C, 6),
segment_info (C, S, 7), config_of (N,))``: the per-segment tables of the C distinct
conditions, padded to S segments, and each sub-env's condition (shared tables stay in cache;
per-env copies were ~2 MB at N = 4096)."""


def task_tables(envs: Sequence[Any]) -> Task:
    """:data:`Task` of single glide envs, one per sub-env (equal objects share a condition;
    schedules padded with repeats of their last segment: the first nearest leg and the
    clamped segment index are unchanged)."""
    distinct = list({id(e): e for e in envs}.values())
    index = {id(e): j for j, e in enumerate(distinct)}
    width = max(len(e._targets) for e in distinct)

    def padded(rows: Sequence[Any]) -> list[Any]:
        return [*rows, *[rows[-1]] * (width - len(rows))]

    longest = max(distinct, key=lambda e: len(e._targets)).schedule
    return (
        np.array([padded(e._targets) for e in distinct], dtype=float),
        np.array([len(e._targets) - 1 for e in distinct], dtype=np.int64),
        np.array(longest.switch_thresholds, dtype=float),
        np.array([padded(e._legs) for e in distinct], dtype=float),
        np.array([e._obs_gains for e in distinct], dtype=float),
        np.array([padded([tuple(d.values()) for d in e._segment_info]) for e in distinct],
                 dtype=float),
        np.array([index[id(e)] for e in envs], dtype=np.int64),
    )


def path_deviation_row(b1: float, b3: float, legs: np.ndarray, i: int) -> float:
    """:func:`~airship_gym.airship.glide_path.signed_path_deviation` of condition ``i``'s
    legs ``legs[i]`` (its loop, read by scalars; the per-leg rule is the same ``leg_offset``)."""
    best, best_sign = math.inf, 1.0
    for j in range(legs.shape[1]):
        d2, sign = leg_offset(b1, b3, legs[i, j, 0], legs[i, j, 1], legs[i, j, 2],
                              legs[i, j, 3])
        if d2 < best:
            best, best_sign = d2, sign
    best = math.sqrt(best)
    return best_sign * best


def segment_of(thresholds: np.ndarray, t: float, last: int) -> int:
    """The segment whose targets apply at time ``t``: ``bisect_right`` on the switch
    thresholds (:meth:`~airship_gym.airship.glide_path.GlideSchedule.segment_index`), clamped
    to the env's ``last`` segment."""
    seg = 0
    while seg < thresholds.shape[0] and thresholds[seg] <= t:
        seg += 1
    return min(seg, last)


def row_tables(task: Task, i: int, seg: int) -> tuple[Any, ...]:
    """Condition ``i``'s table entries at segment ``seg`` as tuples: ``(target (xi_e, V_e,
    r_y1e, m_qe, end time), following (4), observation gains (6), (target glide angle deg, target
    airspeed), is the last segment)``. Straight-line scalar reads: inlined, numba's
    reference-count pruning removes the increments of the arrays it is given."""
    targets, last, _, _, gains, info, _ = task
    nxt = min(seg + 1, last[i])
    return (
        (targets[i, seg, 0], targets[i, seg, 1], targets[i, seg, 2], targets[i, seg, 3],
         targets[i, seg, 4]),
        (targets[i, nxt, 0], targets[i, nxt, 1], targets[i, nxt, 2], targets[i, nxt, 3]),
        (gains[i, 0], gains[i, 1], gains[i, 2], gains[i, 3], gains[i, 4], gains[i, 5]),
        (info[i, seg, 0], info[i, seg, 1]),
        seg == last[i],
    )


def observe_values(
    s: Any, t: float, mdot_q: float, tables: Any, dev: float, wind: tuple[float, float],
    has_wind: bool, accel: bool, m_y: float, segment_duration: float, ops: ElementOps,
) -> tuple[Any, float, float]:
    """The single env's ``_observe`` of state ``s`` at time ``t`` (``tables`` from
    :func:`row_tables`, ``dev`` the path deviation, ``wind`` the mean inertial wind, used if
    ``has_wind``): ``(20 values before clipping, V_a, xi)``. Scalars and tuples only, so the
    per-env loops bind no array here (each bound array costs two atomic reference-count
    operations per env and step)."""
    target, following, gains, _, is_last = tables
    if has_wind:
        V_a, xi = air_relative_glide(s[0], s[2], s[3], wind, ops)
    else:
        V_a, xi = air_relative_glide(s[0], s[2], s[3], None, ops)
    values = glide_observation(
        s, internal_motion(s, accel, m_y, mdot_q), V_a, xi,
        (target[0], target[1], target[2], target[3]), following,
        time_to_switch(t, target[4], is_last, segment_duration, ops), dev, gains,
    )
    return values, V_a, xi


def obs_entry(v: float) -> float:
    """One entry of :func:`~airship_gym.envs.airship_common.clip_observation` (inside the
    bounds ``min(max(v, -B), B) == v``; NaN -> 0)."""
    return min(max(v, -OBS_BOUND), OBS_BOUND) if v == v else 0.0


def observe_rows(
    x: np.ndarray, idx: np.ndarray, step: int, dt: float, mdot_q: np.ndarray, task: Task,
    wind: np.ndarray, has_wind: np.ndarray, accel: bool, m_y: float, segment_duration: float,
    row: Callable, ops: ElementOps, obs: np.ndarray, seg: np.ndarray, V_a: np.ndarray,
    xi: np.ndarray, dev: np.ndarray,
) -> None:
    """Observations (and info columns) of sub-envs ``idx`` at step ``step``: output row ``j``
    and ``x[j]``, ``mdot_q[j]`` are sub-env ``idx[j]``'s."""
    _, last, thresholds, legs, _, _, config_of = task
    t = step * dt
    for j in range(idx.shape[0]):
        i = idx[j]
        ci = config_of[i]
        s = row(x, j)
        seg[j] = segment_of(thresholds, t, last[ci])
        dev[j] = path_deviation_row(s[-2], s[-1], legs, ci)
        values, V_a[j], xi[j] = observe_values(
            s, t, mdot_q[j], row_tables(task, ci, seg[j]), dev[j], (wind[i, 0], wind[i, 1]),
            has_wind[i], accel, m_y, segment_duration, ops)
        for c in range(len(values)):
            obs[j, c] = obs_entry(values[c])


def step_row(
    s: Any, act: Any, U: Any, mdot_q: float, step: int, dt: float, substeps: int,
    consts: Any, tables: Any, legs: np.ndarray, ci: int, wind: tuple[float, float],
    has_wind: bool, accel: bool, m_y: float, segment_duration: float, limits: Any,
    duration: float, substep: Callable, math_ops: Any, ops: ElementOps,
) -> tuple[Any, ...]:
    """One env's step (the single env's ``step`` from its clipped action ``act`` and
    inputs ``U``) to step count ``step``; ``tables`` are :func:`row_tables` at that step's
    segment, ``legs[ci]`` its path. RK4, observation, reward (the termination penalty
    included) and envelope test; returns ``(state kept, m_q' kept, observation values (of
    the kept state when the step diverged: the caller keeps the last observation), V_a,
    xi, path deviation, reward, terminated, finite)``."""
    h = dt / substeps
    new = s
    if wind[0] != 0.0 or wind[1] != 0.0:
        w = (wind[0], wind[1], 0.0, 0.0)
        for _ in range(substeps):
            new = substep(new, U, consts, w, w, w, h, math_ops)
    else:  # _sample_or_still: an all-zero sample is still air
        for _ in range(substeps):
            new = substep(new, U, consts, None, None, None, h, math_ops)
    ok = True
    for v in new:
        ok = ok and math.isfinite(v)
    if ok:
        s = new
        if not accel:
            mdot_q = U[2]
    dev = path_deviation_row(s[-2], s[-1], legs, ci)
    values, V_a, xi = observe_values(s, step * dt, mdot_q, tables, dev, wind, has_wind, accel,
                                     m_y, segment_duration, ops)
    target_deg, target_speed = tables[3]
    reward = glide_step_reward(ops.degrees(xi) - target_deg, V_a - target_speed, dev, act, dt)
    r1, _, mq, _, r3, _ = internal_motion(s, accel, m_y, mdot_q)
    lost = not ok or left_envelope(s[0], r1, mq, r3, limits, ops)
    if lost:
        if not ok:  # a diverged step costs the worst rate
            reward = -dt * glide_loss_cost_rate(len(act))
        reward += glide_termination_penalty(duration - step * dt, len(act))
    return s, mdot_q, values, V_a, xi, dev, reward, lost, ok


def advance_rows(
    x: np.ndarray, k: np.ndarray, a: np.ndarray, bounds: np.ndarray, accel: bool,
    consts: Any, dt: float, substeps: int, mdot_q: np.ndarray, obs_prev: np.ndarray,
    task: Task, wind: np.ndarray, has_wind: np.ndarray, m_y: float, segment_duration: float,
    limits: Any, n_steps: np.ndarray, duration: np.ndarray,
    restart: np.ndarray, starts: np.ndarray,
    row: Callable, clipped: Callable, substep: Callable, math_ops: Any, ops: ElementOps,
    x_out: np.ndarray, k_out: np.ndarray, mdot_q_out: np.ndarray, obs: np.ndarray,
    reward: np.ndarray,
    terminated: np.ndarray, truncated: np.ndarray, control: np.ndarray,
    diverged: np.ndarray, seg: np.ndarray, V_a: np.ndarray, xi: np.ndarray,
    dev: np.ndarray, segment_info: np.ndarray,
) -> None:
    """:func:`step_row` of every row ``i`` of ``x`` (N, dim) with action ``a[i]``, into the
    output rows (``segment_info``: the info's 7 target entries of the row's segment).
    ``row(x, i)`` reads a state tuple, ``clipped(a, i)`` the clipped action tuple,
    ``substep`` is the RK4 substep of the layout (``accel``), ``wind`` (N, 2) the mean
    inertial winds, ``obs_prev`` the observations diverged rows keep. Rows with
    ``restart[i]`` start an episode from ``starts[i]`` instead (a next-step autoreset:
    step 0, reward 0, not done, zero control)."""
    _, last, thresholds, legs, _, info, config_of = task
    for i in range(x.shape[0]):
        wind_i = (wind[i, 0], wind[i, 1])
        ci = config_of[i]
        if restart[i]:
            s = row(starts, i)
            seg[i] = segment_of(thresholds, 0.0, last[ci])
            dev[i] = path_deviation_row(s[-2], s[-1], legs, ci)
            values, V_a[i], xi[i] = observe_values(
                s, 0.0, 0.0, row_tables(task, ci, seg[i]), dev[i], wind_i, has_wind[i], accel,
                m_y, segment_duration, ops)
            for c in range(len(values)):
                obs[i, c] = obs_entry(values[c])
            for c in range(len(s)):
                x_out[i, c] = s[c]
            for c in range(a.shape[1]):
                control[i, c] = 0.0
            k_out[i] = 0
            mdot_q_out[i] = reward[i] = 0.0
            terminated[i] = truncated[i] = diverged[i] = False
            for c in range(7):
                segment_info[i, c] = info[ci, seg[i], c]
            continue
        act = clipped(a, i)  # checked_action's clip
        for c in range(len(act)):
            control[i, c] = act[c] * bounds[c]
        U = (control[i, 0], 0.0, control[i, 1]) if accel else (
            control[i, 0], control[i, 1], control[i, 2])  # accel: U_y3 = 0, r_y3 fixed
        step = k[i] + 1
        k_out[i] = step
        seg[i] = segment_of(thresholds, step * dt, last[ci])
        s, mdot_q_out[i], values, V_a[i], xi[i], dev[i], reward[i], lost, ok = step_row(
            row(x, i), act, U, mdot_q[i], step, dt, substeps, consts,
            row_tables(task, ci, seg[i]), legs, ci, wind_i, has_wind[i], accel, m_y,
            segment_duration, limits, duration[i], substep, math_ops, ops)
        if ok:
            for c in range(len(values)):
                obs[i, c] = obs_entry(values[c])
        else:
            obs[i] = obs_prev[i]
        for c in range(len(s)):
            x_out[i, c] = s[c]
        terminated[i] = lost
        truncated[i] = not lost and step >= n_steps[i]
        diverged[i] = not ok
        for c in range(7):
            segment_info[i, c] = info[ci, seg[i], c]


def _row12(x: np.ndarray, i: int) -> tuple[float, ...]:
    return (x[i, 0], x[i, 1], x[i, 2], x[i, 3], x[i, 4], x[i, 5], x[i, 6], x[i, 7], x[i, 8],
            x[i, 9], x[i, 10], x[i, 11])


def _row11(x: np.ndarray, i: int) -> tuple[float, ...]:
    return (x[i, 0], x[i, 1], x[i, 2], x[i, 3], x[i, 4], x[i, 5], x[i, 6], x[i, 7], x[i, 8],
            x[i, 9], x[i, 10])


def _clipped2(a: np.ndarray, i: int) -> tuple[float, float]:
    return (min(max(a[i, 0], -1.0), 1.0), min(max(a[i, 1], -1.0), 1.0))


def _clipped3(a: np.ndarray, i: int) -> tuple[float, float, float]:
    return (min(max(a[i, 0], -1.0), 1.0), min(max(a[i, 1], -1.0), 1.0),
            min(max(a[i, 2], -1.0), 1.0))


def _degrees(v: float) -> float:
    return math.degrees(v)


def _minimum(a: float, b: float) -> float:
    return min(a, b)


def _maximum(a: float, b: float) -> float:
    return max(a, b)


@functools.lru_cache(maxsize=8)
def compiled_kernels(consts: Any, accel: bool) -> tuple[Callable, Callable, Callable] | None:
    """``(advance, observe, single)``: :func:`advance_rows`, :func:`observe_rows` and
    :func:`step_row` of sub-env 0 (the single env's step), compiled for
    the model constants ``consts`` and the state layout ``accel`` (built in: LLVM folds
    them, ~0.15 us per env of RK4), with the arguments but ``consts``, ``row``, ``clipped``,
    ``substep``, the ops and ``accel``; None without numba or with ``AIRSHIP_GYM_JIT=0``."""
    if not jit.enabled():
        return None
    inlined = [
        _where_float, _degrees, _minimum, _maximum, _row12, _row11, _clipped2, _clipped3,
        air_relative_glide, leg_offset, path_deviation_row, internal_motion,
        glide_observation, time_to_switch, left_envelope, termination_penalty,
        glide_loss_cost_rate, glide_step_reward, glide_termination_penalty, segment_of,
        row_tables, observe_values, obs_entry, step_row,
    ]  # inlined into the loops (numba IR)
    chain = jit.compile_chain([*inlined, observe_rows, advance_rows],
                              inline={f.__name__ for f in inlined})
    f = jit.scalar_math()
    ops = ElementOps(f["sin"], f["cos"], f["hypot"], f["atan2"], chain["_degrees"],
                     chain["_minimum"], chain["_maximum"], chain["_where_float"])
    math_ops = jit.math_ops()
    substep = glide_rk4._compiled_substeps()["rk4_substep_accel" if accel else
                                            "rk4_substep_force"]
    row = chain["_row12" if accel else "_row11"]
    clipped = chain["_clipped2" if accel else "_clipped3"]
    advance, observe = chain["advance_rows"], chain["observe_rows"]

    def advance_kernel(x, k, a, bounds, dt, substeps, mdot_q, obs_prev, task, wind,
                       has_wind, m_y, segment_duration, limits, n_steps, duration, restart,
                       starts, x_out, k_out, mdot_q_out, obs, reward, terminated, truncated,
                       control, diverged, seg, V_a, xi, dev, segment_info):  # numba types them
        advance(x, k, a, bounds, accel, consts, dt, substeps, mdot_q, obs_prev, task, wind,
                has_wind, m_y, segment_duration, limits, n_steps, duration, restart, starts,
                row, clipped, substep, math_ops, ops, x_out, k_out, mdot_q_out, obs, reward,
                terminated, truncated, control, diverged, seg, V_a, xi, dev, segment_info)

    def observe_kernel(x, idx, step, dt, mdot_q, task, wind, has_wind, m_y, segment_duration,
                       obs, seg, V_a, xi, dev):
        observe(x, idx, step, dt, mdot_q, task, wind, has_wind, accel, m_y, segment_duration,
                row, ops, obs, seg, V_a, xi, dev)

    one_step, segment_of_ = chain["step_row"], chain["segment_of"]
    row_tables_, obs_entry_ = chain["row_tables"], chain["obs_entry"]

    def single_kernel(s, act, U, mdot_q, step, dt, substeps, task, wind, has_wind, m_y,
                      segment_duration, limits, duration, obs):
        _, last, thresholds, legs, _, _, _ = task
        seg = segment_of_(thresholds, step * dt, last[0])
        s, mdot_q, values, V_a, xi, dev, reward, lost, ok = one_step(
            s, act, U, mdot_q, step, dt, substeps, consts, row_tables_(task, 0, seg), legs, 0,
            wind, has_wind, accel, m_y, segment_duration, limits, duration, substep, math_ops,
            ops)
        if ok:
            for c in range(len(values)):
                obs[0, c] = obs_entry_(values[c])
        return s, mdot_q, seg, V_a, xi, dev, reward, lost, ok

    return jit.njit(advance_kernel), jit.njit(observe_kernel), jit.njit(single_kernel)
