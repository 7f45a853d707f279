"""Native batched ``AirshipGlide-v0``: all sub-envs stepped in one pass.

With numba and no gusts the pass is compiled (:mod:`airship_gym.envs.airship_glide_kernel`:
the single env's own compiled step, looped over the sub-envs, next-step autoresets included);
otherwise numpy columns as described below.

``gym.make_vec("airship_gym/AirshipGlide-v0", num_envs=N,
vectorization_mode="vector_entry_point", **kwargs)`` returns :class:`AirshipGlideVectorEnv`.
The physics is the single env's stepper, :func:`airship_gym.airship.glide_rk4.rk4_steps`
(the shared rates of eqs 31 / 35-38, RK4 unrolled over the state components), run on numpy
columns (:func:`~airship_gym.airship.glide_rk4.rk4_step_columns`): the same code the single
env runs on floats. Observation, airspeed and glide
angle, envelope test and time to the switch are the single env's module functions
(:mod:`airship_gym.envs.airship_glide`) run with ``ARRAY_OPS``; the episode start is the
single env's :meth:`~airship_gym.envs.airship_glide.AirshipGlideEnv.start_state`. Three
array forms sit here, each pinned by ``tests/test_glide_vector.py`` to its scalar source:
:func:`path_deviation` (:func:`airship_gym.airship.glide_path.signed_path_deviation`),
:func:`step_reward` and :func:`termination_penalty` (:mod:`airship_gym.metrics`). The tests
also pin the env to a ``SyncVectorEnv`` of single envs with the same seeds and actions.

Gusty sub-envs sample their own :class:`~airship_gym.wind.WindModel` (one generator each, as
the single env): a Python call per gusty env per RK4 stage, so gusts cost far more than the
mean wind. SB3 training keeps ``make_vec_env`` + ``DummyVecEnv`` (see
:mod:`airship_gym.envs.pvtol_track_vector`).
"""

from __future__ import annotations

import dataclasses
import math
from collections.abc import Sequence
from typing import Any, ClassVar

import numpy as np
from gymnasium.utils import seeding
from gymnasium.vector import AutoresetMode
from gymnasium.vector.utils import batch_space

from airship_gym import metrics
from airship_gym.airship.glide_rk4 import WindSample, rk4_step_columns
from airship_gym.airship.longitudinal import longitudinal_constants
from airship_gym.envs.airship_common import OBS_BOUND
from airship_gym.envs.airship_glide import (
    ARRAY_OPS,
    OBS_DIM,
    AirshipGlideEnv,
    air_relative_glide,
    glide_observation,
    internal_motion,
    left_envelope,
    time_to_switch,
)
from airship_gym.envs.airship_glide_kernel import compiled_kernels, task_tables
from airship_gym.envs.batched_vector import BatchedVectorEnv, read_only_view

PER_ENV_OPTIONS: dict[str, int] = {
    # option name: length of one value (0: a scalar, -1: a sequence of any length)
    "path": -1, "airspeed": 0, "wind_speed": 0, "wind_angle_deg": 0, "gust_intensity": 0,
    "gust_length_scale": 0,
}
"""Single-env options that may differ between sub-envs (a value per env, or randomized)."""

INFO_KEYS = (
    "time", "state", "segment", "target_glide_angle_deg", "target_airspeed", "target_r_y1",
    "target_m_q", "target_theta", "target_u", "target_w", "glide_angle_deg", "glide_angle_rad",
    "airspeed", "glide_angle_error_deg", "airspeed_error", "position", "path_deviation",
    "control", "diverged",
)
"""The single env's info keys; batched along the first axis (``position``: (N, 2),
``control``: (N, k))."""


def path_deviation(b1: np.ndarray, b3: np.ndarray, legs: np.ndarray) -> np.ndarray:
    """:func:`~airship_gym.airship.glide_path.signed_path_deviation` on arrays: ``legs`` is
    (N, L, 4) (pad with repeats of a leg: the first nearest leg wins, as there)."""
    return _path_deviation_columns(b1, b3, leg_columns(legs))


def leg_columns(legs: np.ndarray) -> tuple[tuple[np.ndarray, ...], ...]:
    """Per leg ``(x0, z0, dx, dz, dx^2 + dz^2)`` as contiguous (N,) arrays, from (N, L, 4)."""
    cols = np.ascontiguousarray(np.moveaxis(np.asarray(legs, dtype=float), 0, -1))  # (L, 4, N)
    return tuple((*leg, leg[2] * leg[2] + leg[3] * leg[3]) for leg in cols)


def _path_deviation_columns(
    b1: np.ndarray, b3: np.ndarray, legs: Sequence[Sequence[np.ndarray]]
) -> np.ndarray:
    """:func:`path_deviation` on :func:`leg_columns` (the same operations)."""
    best = sign = None
    for x0, z0, dx, dz, length2 in legs:
        px, pz = b1 - x0, b3 - z0
        along = px * dx + pz * dz
        with np.errstate(divide="ignore", invalid="ignore"):
            s = np.clip(along / length2, 0.0, 1.0)
        if not (length2 > 0.0).all():
            s = np.where(length2 > 0.0, s, 0.0)
        ex, ez = px - s * dx, pz - s * dz  # s = 0 / 1 give px / px - dx exactly
        d2 = ex * ex + ez * ez
        side = np.where(dx * ez - dz * ex <= 0.0, 1.0, -1.0)
        if best is None:  # d2 < inf: the first leg wins unless d2 is not finite
            closer = d2 < np.inf
            best = np.where(closer, d2, np.inf)
            sign = np.where(closer, side, 1.0)
            continue
        closer = d2 < best
        best = np.where(closer, d2, best)
        sign = np.where(closer, side, sign)
    return sign * np.sqrt(best)


def step_reward(
    glide_angle_error_deg: np.ndarray, speed_error: np.ndarray, deviation: np.ndarray,
    action: np.ndarray, dt: float,
) -> np.ndarray:
    """:func:`airship_gym.metrics.glide_step_reward` for (N,) errors and (N, k) actions."""
    effort = action[:, 0] * action[:, 0]
    for j in range(1, action.shape[1]):
        effort = effort + action[:, j] * action[:, j]
    cost = (
        np.minimum(abs(glide_angle_error_deg) / metrics.GLIDE_ANGLE_SCALE_DEG, 1.0)
        + np.minimum(abs(speed_error) / metrics.GLIDE_SPEED_SCALE, 1.0)
        + np.minimum(abs(deviation) / metrics.GLIDE_PATH_SCALE, 1.0)
        + metrics.GLIDE_EFFORT_WEIGHT * effort
    )
    return -dt * cost


def termination_penalty(time_left: np.ndarray, action_dim: int) -> np.ndarray:
    """:func:`airship_gym.metrics.glide_termination_penalty` for (N,) ``time_left``."""
    return -np.maximum(time_left, 0.0) * metrics.glide_loss_cost_rate(action_dim)


class AirshipGlideVectorEnv(BatchedVectorEnv):
    """``num_envs`` airship glide envs stepped together; see :class:`AirshipGlideEnv`.

    Observation, action, reward, termination and truncation of sub-env ``i`` are those of
    ``AirshipGlideEnv(**vec.env_kwargs(i))`` (to float32 precision: the single env runs the
    same stepper code on floats, with ``math`` for numpy's element functions); ``info`` holds
    the single env's keys (:data:`INFO_KEYS`) batched along the first axis, each with its
    ``_key`` mask.

    Arguments beyond the single env's, as :class:`~airship_gym.envs.pvtol_track_vector.
    PVTOLTrackVectorEnv`: ``autoreset_mode`` (default next-step), ``domain_randomization``
    (``{option: (low, high)}`` drawn once per sub-env from ``domain_randomization_seed``;
    for ``path`` the bounds are per segment), ``render_all``. The options in
    :data:`PER_ENV_OPTIONS` also accept one value per env (``path``: one path per env,
    lengths may differ); the others are shared. Sub-env ``i`` is reset with seed ``seed + i``
    (or ``seed[i]``); ``reset(options={"state": x})`` takes one state or (num_envs, dim),
    ``options={"reset_mask": mask}`` resets only some envs.

    Example::

        envs = gym.make_vec("airship_gym/AirshipGlide-v0", num_envs=256,
                            vectorization_mode="vector_entry_point",
                            domain_randomization={"wind_speed": (0.0, 0.8)})
        obs, info = envs.reset(seed=0)                    # obs: (256, 20) float32
    """

    metadata: ClassVar[dict[str, Any]] = {
        "render_modes": ["rgb_array"],
        "render_fps": 10,
        "autoreset_mode": AutoresetMode.NEXT_STEP,
    }
    single_env_class = AirshipGlideEnv
    per_env_options = PER_ENV_OPTIONS
    _info_keys = INFO_KEYS
    _trace_attr = "_flown"
    _info_rows_writable = False

    def _build(self) -> None:
        """The sub-envs' conditions, spaces and state arrays."""
        n, shared, per_env = self.num_envs, self._shared_kwargs, self._per_env_kwargs
        # one validated single env per distinct condition: the single source of parameters
        template = AirshipGlideEnv(**shared)
        distinct: dict[str, AirshipGlideEnv] = {}
        configs = []
        for i in range(n if per_env else 0):
            kw = self.env_kwargs(i)
            key = repr(sorted(kw.items()))
            if key not in distinct:
                distinct[key] = AirshipGlideEnv(**kw)
            configs.append(distinct[key])
        self._configs = configs or [template] * n
        configs = self._configs
        self.dt, self.substeps, self.params = template.dt, template.substeps, template.params
        self.action_mode, self._accel = template.action_mode, template._accel
        self.segment_duration = template.segment_duration
        self.control_bounds = np.asarray(template.control_bounds)
        self._limits = template._limits
        self._obs_gains = (
            np.array([c._obs_gains[0] for c in configs]) if per_env else template._obs_gains[0],
            *template._obs_gains[1:],
        )
        n_seg = np.array([len(c._targets) for c in configs])
        width = int(n_seg.max())

        def padded(rows: Sequence[Sequence[float]]) -> list[Sequence[float]]:
            return [*rows, *[rows[-1]] * (width - len(rows))]

        self._targets = np.array([padded(c._targets) for c in configs])  # (N, S, 5)
        self._segment_info = np.array([padded([tuple(d.values()) for d in c._segment_info])
                                       for c in configs])  # (N, S, 7)
        # every sub-env has the same segment duration, so the same switch times (a prefix
        # of the longest schedule's): GlideSchedule.segment_index's rule on arrays
        longest = configs[int(np.argmax(n_seg))].schedule
        self._switch_thresholds = np.asarray(longest.switch_thresholds)
        self._legs = np.array([padded(c._legs) for c in configs])  # (N, S, 4)
        self._leg_columns = leg_columns(self._legs)
        self._last = n_seg - 1
        self._n_steps = np.array([c._n_steps for c in configs])
        self._duration = np.array([c.schedule.duration for c in configs])
        self._mean_wind = np.array([c.wind.mean for c in configs])  # (N, 2) inertial
        self._has_wind = any(c._has_wind for c in configs)
        self._gusty = np.array([c.wind.has_gusts for c in configs])
        self._winds = [dataclasses.replace(c.wind) if c.wind.has_gusts else None for c in configs]
        self._starts = np.array([
            c.start_state() if not c.wind.has_gusts else (math.nan,) * len(c.state_names)
            for c in configs
        ])
        self._consts = longitudinal_constants(self.params)
        # the mean wind as contiguous columns (W1, W3, dW1, dW3) for the stepper
        self._mean_wind_columns: WindSample = (
            (*np.ascontiguousarray(self._mean_wind.T), 0.0, 0.0) if self._has_wind else None
        )

        self.single_action_space = template.action_space
        self.action_space = batch_space(self.single_action_space, n)
        self.single_observation_space = template.observation_space
        self.observation_space = batch_space(self.single_observation_space, n)
        self.state_names = template.state_names

        # the compiled passes (mean wind only: a gust is a Python call per env and stage)
        self._kernels = None if self._gusty.any() else compiled_kernels(self._consts, self._accel)
        self._task = task_tables(configs)
        self._wind_rows = np.ascontiguousarray(self._mean_wind, dtype=float)
        self._no_restart = np.zeros(n, dtype=bool)
        self._has_wind_rows = np.array([c._has_wind for c in configs])

        self._x = self._starts.copy()
        self._k = np.zeros(n, dtype=np.int64)
        self._mdot_q = np.zeros(n)
        self._obs = np.zeros((n, OBS_DIM), dtype=np.float32)

    # ------------------------------------------------------------------ conditions
    def env_kwargs(self, i: int) -> dict[str, Any]:
        """Single-env kwargs of sub-env ``i`` (``AirshipGlideEnv(**vec.env_kwargs(i))``)."""
        return super().env_kwargs(i)

    def sub_env(self, i: int) -> AirshipGlideEnv:
        """A single env with sub-env ``i``'s conditions (e.g. to build a baseline from)."""
        return super().sub_env(i)

    # ------------------------------------------------------------------ core
    def _inertial_wind(self, t: np.ndarray, idx: np.ndarray, rates: bool) -> np.ndarray:
        """``(W1, W3[, dW1, dW3])`` of sub-envs ``idx`` at their times ``t``."""
        m = len(idx)
        out = np.zeros((m, 4 if rates else 2))
        out[:, :2] = self._mean_wind[idx]
        # envs about to be reset (next-step autoreset) must not draw gusts from their rng
        gusty = np.flatnonzero(self._gusty[idx] & ~self._autoreset[idx])
        if gusty.size:
            winds, tl = self._winds, t.tolist()
            for j in gusty.tolist():
                out[j] = winds[idx[j]].inertial(tl[j])[: out.shape[1]]  # type: ignore[union-attr]
        return out

    def _observe(
        self, x: np.ndarray, k: np.ndarray, mdot_q: np.ndarray, idx: np.ndarray,
        control: np.ndarray, diverged: np.ndarray, x_info: np.ndarray | None = None,
    ) -> tuple[np.ndarray, dict[str, Any]]:
        """Observations and info of sub-envs ``idx`` at states ``x`` (rows of ``idx``), steps
        ``k``; ``x_info`` is the state info describes (default ``x``)."""
        m = len(idx)
        t = k * self.dt
        last = self._last[idx]
        seg = np.minimum(np.searchsorted(self._switch_thresholds, t, side="right"), last)
        targets = self._targets[idx, seg]
        following = self._targets[idx, np.minimum(seg + 1, last)]
        gains = tuple(g if np.ndim(g) == 0 else g[idx] for g in self._obs_gains)
        obs_x = x if x_info is None else x_info
        cols = tuple(obs_x.T)
        wind = tuple(self._inertial_wind(t, idx, False).T) if self._has_wind else None
        with np.errstate(all="ignore"):
            V_a, xi = air_relative_glide(cols[0], cols[2], cols[3], wind, ARRAY_OPS)
            legs = self._leg_columns if m == self.num_envs else tuple(
                tuple(c[idx] for c in leg) for leg in self._leg_columns)  # idx: arange(N)
            dev = _path_deviation_columns(cols[-2], cols[-1], legs)
            values = glide_observation(
                cols, internal_motion(cols, self._accel, self.params.m_y, mdot_q), V_a, xi,
                tuple(targets.T), tuple(following.T),
                time_to_switch(t, targets[:, 4], seg == last, self.segment_duration, ARRAY_OPS),
                dev, gains,
            )
        obs = np.empty((OBS_DIM, m))
        for j, v in enumerate(values):
            obs[j] = v
        if not (np.all(obs <= OBS_BOUND) and np.all(obs >= -OBS_BOUND)):  # far outside
            obs = np.where(np.isnan(obs), 0.0, np.clip(obs, -OBS_BOUND, OBS_BOUND))
        info = self._info(idx, t, obs_x, seg, V_a, xi, dev, control, diverged)
        return obs.T.astype(np.float32), info

    def _info(
        self, idx: np.ndarray, t: np.ndarray, x: np.ndarray, seg: np.ndarray, V_a: np.ndarray,
        xi: np.ndarray, dev: np.ndarray, control: np.ndarray, diverged: np.ndarray,
        keep: bool = False, seg_info: np.ndarray | None = None,
    ) -> dict[str, Any]:
        """The batched info of sub-envs ``idx`` (the single env's ``_info_dict``); ``keep``:
        ``x`` is the env's state array, returned (and its position columns) as read-only
        views instead of copies; ``seg_info``: the 7 target entries of each row's segment
        (default: looked up)."""
        m = len(idx)
        if seg_info is None:
            seg_info = self._segment_info[idx, seg]
        xi_deg = np.degrees(xi)
        info: dict[str, Any] = {
            "time": t, "state": read_only_view(x) if keep else x.copy(), "segment": seg,
            "target_glide_angle_deg": seg_info[:, 0], "target_airspeed": seg_info[:, 1],
            "target_r_y1": seg_info[:, 2], "target_m_q": seg_info[:, 3],
            "target_theta": seg_info[:, 4], "target_u": seg_info[:, 5],
            "target_w": seg_info[:, 6],
            "glide_angle_deg": xi_deg, "glide_angle_rad": xi, "airspeed": V_a,
            "glide_angle_error_deg": xi_deg - seg_info[:, 0],
            "airspeed_error": V_a - seg_info[:, 1],
            "position": read_only_view(x[:, -2:]) if keep else x[:, -2:].copy(),
            "path_deviation": dev, "control": control, "diverged": diverged,
        }
        mask = np.ones(m, dtype=bool)
        for key in INFO_KEYS:
            info["_" + key] = mask
        return info

    def _observe_compiled(
        self, x: np.ndarray, step: int, mdot_q: np.ndarray, idx: np.ndarray,
        control: np.ndarray, diverged: np.ndarray,
    ) -> tuple[np.ndarray, dict[str, Any]]:
        """:meth:`_observe` of sub-envs ``idx``, all at step ``step``, by the compiled pass."""
        m = len(idx)
        obs = np.empty((m, OBS_DIM), dtype=np.float32)
        seg = np.empty(m, dtype=np.int64)
        V_a, xi, dev = np.empty(m), np.empty(m), np.empty(m)
        self._kernels[1](  # type: ignore[index]
            np.ascontiguousarray(x), idx, step, self.dt, mdot_q, self._task, self._wind_rows,
            self._has_wind_rows, self.params.m_y, self.segment_duration, obs, seg, V_a, xi,
            dev,
        )
        t = np.full(m, step * self.dt)
        return obs, self._info(idx, t, x, seg, V_a, xi, dev, control, diverged)

    def _start(
        self, idx: np.ndarray, states: np.ndarray | None, copy: bool = True
    ) -> tuple[np.ndarray, dict[str, Any]]:
        """Reset sub-envs ``idx`` (fresh state arrays, whatever ``copy``); their observations
        and info."""
        x0 = self._starts[idx] if states is None else np.array(states[idx], dtype=float)
        for j, i in enumerate(idx.tolist()):
            wind = self._winds[i]
            if wind is None:
                continue
            if self._rngs[i] is None:
                self._rngs[i] = seeding.np_random(None)[0]
            wind.reset(self._rngs[i])  # type: ignore[arg-type]
            w0 = wind.inertial(0.0)
            if states is None:  # the trim depends on the gust at t = 0
                x0[j] = self._configs[i].start_state(w0)
        # order="K": the state keeps the stepper's column layout (see step)
        self._x, self._k = self._x.copy(order="K"), self._k.copy()
        self._mdot_q = self._mdot_q.copy()
        self._obs = self._obs.copy()
        self._x[idx] = x0
        self._k[idx] = 0
        self._mdot_q[idx] = 0.0
        m = len(idx)
        control, diverged = np.zeros((m, len(self.control_bounds))), np.zeros(m, bool)
        if self._kernels is not None:
            obs, info = self._observe_compiled(x0, 0, np.zeros(m), idx, control, diverged)
        else:
            obs, info = self._observe(x0, np.zeros(m, np.int64), np.zeros(m), idx, control,
                                      diverged)
        self._obs[idx] = obs
        return obs, info

    def _restarts_in_advance(self) -> bool:
        return self._kernels is not None and self.autoreset_mode == AutoresetMode.NEXT_STEP

    def _reset_states(self, options: dict[str, Any], idx: np.ndarray) -> np.ndarray | None:
        """``options["state"]`` (one state or (num_envs, dim)) as (num_envs, dim)."""
        if "state" not in options:
            return None
        n = self.num_envs
        dim = len(self.state_names)
        states = np.asarray(options["state"], dtype=float)
        if states.shape not in {(dim,), (n, dim)} or not np.all(np.isfinite(states)):
            raise ValueError(
                f"options['state'] must be {dim} finite numbers or ({n}, {dim}) "
                f"({', '.join(self.state_names)})"
            )
        return np.broadcast_to(states, (n, dim))

    def _gust_wind(self, t: np.ndarray) -> WindSample:
        """Inertial ``(W1, W3, dW1, dW3)`` columns of every sub-env at its own time ``t``."""
        sample = self._inertial_wind(t, np.arange(self.num_envs), True)
        return tuple(np.ascontiguousarray(sample.T))

    def _advance(
        self, a: np.ndarray
    ) -> tuple[np.ndarray, np.ndarray, np.ndarray, np.ndarray, dict[str, Any]]:
        """Every sub-env's step (:meth:`AirshipGlideEnv.step`); obs, reward, terminated,
        truncated, info. One compiled pass (:mod:`.airship_glide_kernel`) or numpy columns."""
        if self._kernels is not None:
            return self._advance_compiled(a)
        n = self.num_envs
        k_dim = len(self.control_bounds)
        a = np.clip(a, -1.0, 1.0)
        control = a * self.control_bounds
        u_cols = tuple(np.ascontiguousarray(control.T))
        inputs = (u_cols[0], 0.0, u_cols[1]) if self._accel else u_cols  # U_y3 = 0: r_y3 fixed
        k_old = self._k
        x_cols = self._x.T  # (dim, N): C-contiguous rows after the first step
        if not x_cols.flags.c_contiguous:
            x_cols = np.ascontiguousarray(x_cols)
        wind = self._gust_wind if self._gusty.any() else self._mean_wind_columns
        x_new = rk4_step_columns(
            x_cols, inputs, self._consts, self._accel, wind, k_old * self.dt, self.dt,
            self.substeps,
        ).T  # (N, dim), Fortran order
        ok = np.isfinite(x_new).all(axis=1)
        k = k_old + 1
        x = x_new if ok.all() else np.where(ok[:, None], x_new, self._x)
        mdot_q = self._mdot_q if self._accel else np.where(ok, control[:, 2], self._mdot_q)
        everyone = np.arange(n)
        obs, info = self._observe(x, k, mdot_q, everyone, control, ~ok)
        if not ok.all():  # diverged envs keep their last finite observation
            obs = np.where(ok[:, None], obs, self._obs)
        reward = step_reward(
            info["glide_angle_error_deg"], info["airspeed_error"], info["path_deviation"], a,
            self.dt,
        )
        cols = tuple(x.T)
        r1, _, mq, _, r3, _ = internal_motion(cols, self._accel, self.params.m_y, mdot_q)
        with np.errstate(invalid="ignore"):
            terminated = ~ok | left_envelope(cols[0], r1, mq, r3, self._limits, ARRAY_OPS)
        ends = terminated & ~self._autoreset
        if ends.any():
            if not ok.all():  # a diverged step costs the worst rate
                reward = np.where(ok, reward, -self.dt * metrics.glide_loss_cost_rate(k_dim))
            reward = np.where(
                ends, reward + termination_penalty(self._duration - info["time"], k_dim), reward
            )
        truncated = ~terminated & (k >= self._n_steps)
        self._x, self._k, self._mdot_q, self._obs = x, k, mdot_q, obs
        return obs, reward, terminated, truncated, info

    def _advance_compiled(
        self, a: np.ndarray
    ) -> tuple[np.ndarray, np.ndarray, np.ndarray, np.ndarray, dict[str, Any]]:
        """:meth:`_advance` by :func:`~.airship_glide_kernel.advance_rows` (fresh arrays)."""
        n = self.num_envs
        x = np.empty(self._x.shape)
        mdot_q, reward = np.empty(n), np.empty(n)
        obs = np.empty((n, OBS_DIM), dtype=np.float32)
        terminated, truncated = np.empty(n, dtype=bool), np.empty(n, dtype=bool)
        control = np.empty((n, len(self.control_bounds)))
        diverged = np.empty(n, dtype=bool)
        seg = np.empty(n, dtype=np.int64)
        V_a, xi, dev = np.empty(n), np.empty(n), np.empty(n)
        seg_info = np.empty((n, 7))
        k = np.empty(n, dtype=np.int64)
        # the next-step autoresets in the same pass (starts are the trims: no gusts here)
        restart = self._autoreset if self._restarts_in_advance() else self._no_restart
        self._kernels[0](  # type: ignore[index]
            np.ascontiguousarray(self._x), self._k, a, self.control_bounds,
            self.dt, self.substeps, self._mdot_q, self._obs, self._task, self._wind_rows,
            self._has_wind_rows, self.params.m_y, self.segment_duration, self._limits,
            self._n_steps, self._duration, restart, self._starts, x, k,
            mdot_q, obs, reward, terminated, truncated, control, diverged, seg, V_a, xi, dev,
            seg_info,
        )
        self._x, self._k, self._mdot_q, self._obs = x, k, mdot_q, obs
        info = self._info(np.arange(n), k * self.dt, x, seg, V_a, xi, dev, control, diverged,
                          keep=True, seg_info=seg_info)
        return obs, reward, terminated, truncated, info

    # ------------------------------------------------------------------ rendering
    def _trace_point(self, i: int) -> tuple[Any, Any]:
        return self._x[i, -2], self._x[i, -1]

    def _sync_renderer(self, r: AirshipGlideEnv, i: int) -> None:
        r._state = tuple(self._x[i].tolist())
        r._step_count = int(self._k[i])
        r._mdot_q = float(self._mdot_q[i])
