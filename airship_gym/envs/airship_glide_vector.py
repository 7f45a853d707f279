"""Native batched ``AirshipGlide-v0``: all sub-envs stepped in one compiled pass.

``gym.make_vec("airship_gym/AirshipGlide-v0", num_envs=N,
vectorization_mode="vector_entry_point", **kwargs)`` returns :class:`AirshipGlideVectorEnv`:
the single env's task (:mod:`airship_gym.tasks.glide`), its step
:func:`~airship_gym.tasks.glide.step_row` looped over the sub-envs by
:func:`~airship_gym.tasks.glide.advance_rows` (next-step autoresets in the same pass), the
episode start the single env's :meth:`~airship_gym.envs.airship_glide.AirshipGlideEnv.
start_state`. The tests pin it to a ``SyncVectorEnv`` of single envs with the same seeds and
actions.

Gusty sub-envs sample their own :class:`~airship_gym.wind.WindModel` (one generator each, as
the single env) in Python before each step, three samples per RK4 substep, so gusts cost far
more than the mean wind. SB3 training keeps ``make_vec_env`` + ``DummyVecEnv`` (see
:mod:`airship_gym.envs.pvtol_track_vector`).
"""

from __future__ import annotations

import math
from typing import Any

import numpy as np
from gymnasium.vector.utils import batch_space

from airship_gym.airship.longitudinal import longitudinal_constants
from airship_gym.envs.airship_common import AirshipVectorEnv
from airship_gym.envs.airship_glide import AirshipGlideEnv
from airship_gym.envs.batched_vector import OutputBuffers, read_only_view
from airship_gym.tasks import glide as task
from airship_gym.tasks.glide import OBS_DIM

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


class AirshipGlideVectorEnv(AirshipVectorEnv):
    """``num_envs`` airship glide envs stepped together; see :class:`AirshipGlideEnv`.

    Observation, action, reward, termination and truncation of sub-env ``i`` are those of
    ``AirshipGlideEnv(**vec.env_kwargs(i))`` (to float32 precision: the single env runs the
    same stepper code on floats, with ``math`` for numpy's element functions); ``info`` holds
    the single env's keys (:data:`INFO_KEYS`) batched along the first axis, each with its
    ``_key`` mask.

    Arguments beyond the single env's, as :class:`~airship_gym.envs.pvtol_track_vector.
    PVTOLTrackVectorEnv`: ``autoreset_mode`` (default next-step), ``domain_randomization``
    (``{option: (low, high)}`` drawn once per sub-env from ``domain_randomization_seed``;
    for ``path`` the bounds are per segment), ``render_all``, ``num_threads``. The options in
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

    single_env_class = AirshipGlideEnv
    per_env_options = PER_ENV_OPTIONS
    _info_keys = INFO_KEYS
    _info_rows_writable = False

    def _build(self) -> None:
        """The sub-envs' conditions, spaces and state arrays."""
        n = self.num_envs
        if self._shared_kwargs.get("wind_speed_range") is not None:
            raise ValueError("wind_speed_range is the single env's only: randomize wind_speed "
                             "per sub-env with domain_randomization={'wind_speed': (low, high)}")
        # the gusty rows' RK4 stage winds (N, substeps, 3, 4), drawn before each step
        template, configs = self._build_conditions(4)
        self.action_mode, self._accel = template.action_mode, template._accel
        self.segment_duration = template.segment_duration
        self.control_bounds = np.asarray(template.control_bounds)
        self._scales = np.asarray(template.action_scales)
        self._tolerances = template.reward_tolerances
        self._limits = template._limits
        # each row's episode: its start step and the step / time it ends at (the schedule's
        # clock); drawn at every (re)start when the starts are random
        self._random_starts = template.start_segment_range is not None
        self._base = np.zeros(n, dtype=np.int64)
        self._n_steps = np.array([c._episode_end(0)[0] for c in configs])
        self._duration = np.array([c._episode_end(0)[1] for c in configs])
        self._has_wind = any(c._has_wind for c in configs)
        self._starts = np.array([
            c.start_state() if not c.wind.has_gusts else (math.nan,) * len(c.state_names)
            for c in configs
        ])
        self._consts = longitudinal_constants(self.params)
        self._step_consts = None if self._consts == task.TABLE1_CONSTANTS else self._consts
        self.single_action_space = template.action_space
        self.action_space = batch_space(self.single_action_space, n)
        self.single_observation_space = template.observation_space
        self.observation_space = batch_space(self.single_observation_space, n)

        self._tables = task.task_tables(configs)
        self._no_restart = np.zeros(n, dtype=bool)
        self._has_wind_rows = np.array([c._has_wind for c in configs])
        self._state_like = (0.0,) * len(self.state_names)
        self._action_like = (0.0,) * len(self.control_bounds)

        self._x = self._starts.copy()
        self._k = np.zeros(n, dtype=np.int64)
        self._mdot_q = np.zeros(n)
        self._obs = np.zeros((n, OBS_DIM), dtype=np.float32)
        self._outputs = OutputBuffers([  # of _advance
            (self._x.shape, float), (n, float), (n, float), ((n, OBS_DIM), np.float32),
            (n, bool), (n, bool), ((n, len(self.control_bounds)), float), (n, bool),
            (n, np.int64), (n, float), (n, float), (n, float),
            ((n, task.SEGMENT_INFO_SIZE), float), (n, np.int64),
        ])

    # ------------------------------------------------------------------ conditions
    def env_kwargs(self, i: int) -> dict[str, Any]:
        """Single-env kwargs of sub-env ``i`` (``AirshipGlideEnv(**vec.env_kwargs(i))``)."""
        return super().env_kwargs(i)

    def sub_env(self, i: int) -> AirshipGlideEnv:
        """A single env with sub-env ``i``'s conditions (e.g. to build a baseline from)."""
        return super().sub_env(i)

    # ------------------------------------------------------------------ core
    def _info(
        self, t: np.ndarray, x: np.ndarray, seg: np.ndarray, V_a: np.ndarray, xi: np.ndarray,
        dev: np.ndarray, control: np.ndarray, diverged: np.ndarray, seg_info: np.ndarray,
        keep: bool = False,
    ) -> dict[str, Any]:
        """The batched info (the single env's ``_info_dict``); ``keep``: ``x`` is the env's
        state array, returned (and its position columns) as read-only views instead of
        copies; ``seg_info``: the 7 target entries of each row's segment."""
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
        mask = np.ones(len(t), dtype=bool)
        for key in INFO_KEYS:
            info["_" + key] = mask
        return info

    def _start(
        self, idx: np.ndarray, states: np.ndarray | None, copy: bool = True
    ) -> tuple[np.ndarray, dict[str, Any]]:
        """Reset sub-envs ``idx`` (fresh state arrays, whatever ``copy``); their observations
        and info (:func:`~airship_gym.tasks.glide.observe_rows`)."""
        x0, base = self._start_states(idx, states)
        self._x, self._k = self._x.copy(), self._k.copy()
        self._mdot_q = self._mdot_q.copy()
        self._obs = self._obs.copy()
        self._x[idx] = x0
        self._mdot_q[idx] = 0.0
        m = len(idx)
        self._base = self._base.copy()
        self._n_steps, self._duration = self._n_steps.copy(), self._duration.copy()
        self._k[idx] = self._base[idx] = base
        self._n_steps[idx], self._duration[idx] = self._episode_ends(idx, base)
        obs = np.empty((m, OBS_DIM), dtype=np.float32)
        seg = np.empty(m, dtype=np.int64)
        V_a, xi, dev, seg_info = np.empty(m), np.empty(m), np.empty(m), np.empty((m, 7))
        task.observe_rows(
            np.ascontiguousarray(x0), self._state_like, idx, base, self.dt, np.zeros(m),
            self._tables, self._inertial_wind(np.zeros(m), idx), self._has_wind_rows,
            self.params.m_y, self.segment_duration, obs, seg, V_a, xi, dev, seg_info,
        )
        self._obs[idx] = obs
        control = np.zeros((m, len(self.control_bounds)))
        return obs, self._info(base * self.dt, x0, seg, V_a, xi, dev, control,
                               np.zeros(m, bool), seg_info)

    def _episode_ends(self, idx: np.ndarray, base: np.ndarray) -> tuple[np.ndarray, np.ndarray]:
        """The end steps and times of episodes of sub-envs ``idx`` starting at steps ``base``."""
        ends = [self._configs[i]._episode_end(int(b)) for i, b in zip(idx.tolist(), base.tolist(),
                                                                    strict=True)]
        return np.array([e[0] for e in ends], dtype=np.int64), np.array([e[1] for e in ends])

    def _episode_starts(
        self, idx: np.ndarray, x0: np.ndarray, given: bool
    ) -> tuple[np.ndarray, np.ndarray]:
        """Draw the episode starts of sub-envs ``idx``, each from its generator in the single
        env's order: the gust history (gusty sub-envs), then the start segment
        (``start_segment_range``); unless the states are ``given``, their starts are the
        trims of :meth:`~airship_gym.envs.airship_glide.AirshipGlideEnv.start_state` (in the
        gust at the start). Returns the states and the start steps."""
        base = np.zeros(len(idx), dtype=np.int64)
        for j, i in enumerate(idx.tolist()):
            wind = self._winds[i]
            if wind is None and not self._random_starts:
                continue
            rng = self._generator(i)
            if wind is not None:
                wind.reset(rng)  # type: ignore[arg-type]
            config = self._configs[i]
            segment, base[j] = config.draw_start(rng)  # type: ignore[arg-type]
            if not given:
                x0[j] = config.segment_start_state(
                    segment, None if wind is None else wind.inertial(0.0))
        return x0, base

    def _advance(
        self, a: np.ndarray
    ) -> tuple[np.ndarray, np.ndarray, np.ndarray, np.ndarray, dict[str, Any]]:
        """Every sub-env's step by :func:`~airship_gym.tasks.glide.advance_rows` into output
        arrays nothing else refers to (:class:`~airship_gym.envs.batched_vector.
        OutputBuffers`); next-step autoresets in the same pass."""
        n = self.num_envs
        restart = self._autoreset if self._restarts_in_advance() else self._no_restart
        starts = self._starts
        start_step = self._base  # (read for the restarting rows only)
        gusty = np.flatnonzero(self._gusty)
        drawn = (np.flatnonzero(restart) if self._random_starts
                 else gusty[restart[gusty]])  # the restarts that draw (winds, start segments)
        if drawn.size:
            starts, start_step = starts.copy(), np.zeros(n, dtype=np.int64)
            starts[drawn], start_step[drawn] = self._episode_starts(drawn, starts[drawn], False)
            self._base, self._n_steps = self._base.copy(), self._n_steps.copy()
            self._duration = self._duration.copy()
            self._base[drawn] = start_step[drawn]
            self._n_steps[drawn], self._duration[drawn] = self._episode_ends(
                drawn, start_step[drawn])
        wind = self._step_winds(restart)
        (x, mdot_q, reward, obs, terminated, truncated, control, diverged, seg, V_a, xi, dev,
         seg_info, k) = self._outputs.take()
        self._run_rows(task.advance_rows, (
            np.ascontiguousarray(self._x), self._state_like, self._action_like, self._k, a,
            self._scales, self.control_bounds, self._step_consts, self.dt, self.substeps,
            self._mdot_q, self._obs, self._tables, self._gusty, self._stage_winds, wind,
            self._has_wind_rows, self.params.m_y, self.segment_duration, self._limits,
            self._n_steps, self._duration, self._tolerances, restart, starts, start_step, x,
            k, mdot_q, obs, reward, terminated, truncated, control, diverged, seg, V_a, xi,
            dev, seg_info,
        ))
        self._x, self._k, self._mdot_q, self._obs = x, k, mdot_q, obs
        info = self._info(k * self.dt, x, seg, V_a, xi, dev, control, diverged, seg_info,
                          keep=True)
        return obs, reward, terminated, truncated, info

    def _trace_point(self, i: int) -> tuple[Any, Any]:
        return self._x[i, -2], self._x[i, -1]

    def _sync_renderer(self, r: AirshipGlideEnv, i: int) -> None:
        r._state = tuple(self._x[i].tolist())
        r._step_count = int(self._k[i] - self._base[i])
        r._base = int(self._base[i])
        r._mdot_q = float(self._mdot_q[i])
