"""Native batched ``AirshipGlide-v0``: all sub-envs stepped in one compiled pass.

``gym.make_vec("airship_gym/AirshipGlide-v0", num_envs=N,
vectorization_mode="vector_entry_point", **kwargs)`` returns :class:`AirshipGlideVectorEnv`:
the single env's task (:mod:`airship_gym.tasks.glide`), its step
:func:`~airship_gym.tasks.glide.step_row` looped over the sub-envs by
:func:`~airship_gym.tasks.glide.advance_rows` (next-step autoresets in the same pass), the
episode starts its :class:`~airship_gym.tasks.glide_start.GlideStarts` (one per distinct
condition, with its :class:`~airship_gym.tasks.glide.GlideCondition`, from a validated single
env). The tests pin it to a ``SyncVectorEnv`` of single envs with the same seeds and actions.

Gusty sub-envs sample their own :class:`~airship_gym.wind.WindModel` (one generator each, as
the single env) in Python before each step, three samples per RK4 substep, so gusts cost far
more than the mean wind. SB3 training keeps ``make_vec_env`` + ``DummyVecEnv`` (see
:mod:`airship_gym.envs.pvtol_track_vector`).
"""

from __future__ import annotations

import dataclasses
import math
from typing import Any, ClassVar

import numpy as np
from gymnasium.utils import seeding
from gymnasium.vector import AutoresetMode
from gymnasium.vector.utils import batch_space

from airship_gym.airship.uncertain_parameters import perturbed
from airship_gym.envs.airship_common import STATE_BOUND, refuse_single_env_draws
from airship_gym.envs.airship_glide import TRIM_INPUTS, AirshipGlideEnv
from airship_gym.envs.batched_vector import BatchedVectorEnv, OutputBuffers, read_only_view
from airship_gym.realism.plant import rows_of, store_rows, vector_rows
from airship_gym.tasks import glide as task
from airship_gym.tasks.airship_arguments import GLIDE_ARGUMENTS
from airship_gym.tasks.glide import MEASURED_SIZE, OBS_DIM
from airship_gym.tasks.glide_start import with_ballast_mass
from airship_gym.validation import check_allocation, check_state_rows
from airship_gym.wind import draw_stage_winds

PER_ENV_OPTIONS: dict[str, int] = GLIDE_ARGUMENTS.per_env_options()
"""Single-env options that may differ between sub-envs (a value per env, or randomized):
the table's ``per_env`` entries."""

INFO_KEYS = task.INFO_KEYS
"""The single env's info keys; batched along the first axis (``position``: (N, 2),
``control``: (N, k))."""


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
    for ``path`` the bounds are per segment), ``render_all``, ``num_threads``. The options in
    :data:`PER_ENV_OPTIONS` also accept one value per env (``path``: one path per env,
    lengths may differ); the others are shared. Sub-env ``i`` is reset with seed ``seed + i``
    (or ``seed[i]``); ``reset(options={"state": x})`` takes one state or (num_envs, dim),
    ``options={"reset_mask": mask}`` resets only some envs.

    The realistic plant (the single env's manual, Realistic plant) runs per sub-env: each
    draws its episode's plant (delays, bias, model-error factors: :attr:`model_factors`) and
    its sensor noise from its own generator, as the single env with its seed.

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
    _reset_options = ("state",)

    def _build(self) -> None:
        """The sub-envs' conditions, spaces and state arrays."""
        n, shared, per_env = self.num_envs, self._shared_kwargs, self._per_env_kwargs
        refuse_single_env_draws(shared, ("wind_speed_range",))
        # one validated single env per distinct condition: its condition record and starts
        template = AirshipGlideEnv(**shared)
        # the RK4 stage winds of the gusty rows (below), bounded before anything is built
        check_allocation("RK4 stage winds (num_envs x substeps)", 96.0 * n * template.substeps)
        distinct: dict[str, AirshipGlideEnv] = {}
        envs = [template] * n
        for i in range(n if per_env else 0):
            kw = self.env_kwargs(i)
            key = repr(sorted(kw.items()))
            if key not in distinct:
                distinct[key] = AirshipGlideEnv(**kw)
            envs[i] = distinct[key]
        conditions = [e.condition for e in envs]
        self._glide_starts = [e.starts for e in envs]  # each sub-env's episode starts
        for name in ("task", "dt", "substeps", "params", "action_mode", "segment_duration",
                     "state_names", "_step_consts"):
            setattr(self, name, getattr(template, name))
        self.control_bounds = np.asarray(template.control_bounds)
        # each row's episode: its start step and the step / time it ends at (the schedule's
        # clock); drawn at every (re)start when the starts are random
        self._random_starts = template.start_segment_range is not None
        self._base = np.zeros(n, dtype=np.int64)
        self._n_steps, self._duration = self._episode_ends(np.arange(n), self._base)
        self._mean_wind = np.array([c.wind.mean for c in conditions])  # (N, 2) inertial
        self._gusty = np.array([c.wind.has_gusts for c in conditions])
        self._winds = [dataclasses.replace(c.wind) if c.wind.has_gusts else None
                       for c in conditions]
        self._starts = np.array([  # the trims in the mean wind (gusty rows: drawn)
            (math.nan,) * len(self.state_names) if g else s.mean_wind(0)
            for s, g in zip(self._glide_starts, self._gusty.tolist(), strict=True)])
        self.single_action_space = template.action_space
        self.action_space = batch_space(self.single_action_space, n)
        self.single_observation_space = template.observation_space
        self.observation_space = batch_space(self.single_observation_space, n)

        self._tables = task.task_tables(conditions)
        self._no_restart = np.zeros(n, dtype=bool)
        self._has_wind_rows = np.array([c.has_wind for c in conditions])
        self._state_like = (0.0,) * len(self.state_names)
        self._action_like = (0.0,) * len(self.control_bounds)
        # the gusty rows' RK4 stage winds (N, substeps, 3, 4), drawn before each step
        self._stage_winds = np.zeros((n, self.substeps, 3, 4))

        self.plant = template.plant
        """The realistic plant (the same arguments for every sub-env; per-episode draws
        from each sub-env's generator, as the single env's)."""
        self._plant_rows, self._plant_states, self._no_noise = vector_rows(
            self.plant, n, (0.0,) * MEASURED_SIZE, TRIM_INPUTS)
        self._noise_rngs: list[np.random.Generator | None] = [None] * n
        self._params = [e.params for e in envs]  # each sub-env's nominal parameters
        self._plant_consts = (  # each sub-env's plant model (model error), else shared
            np.tile(task.constants_row(task.longitudinal_constants(template.params)), (n, 1))
            if self.plant.model_errors else self._step_consts)
        self.model_factors = np.ones((n, self.plant.n_parameters))
        """Each sub-env's model-error factors of its episode (the single env's
        :attr:`~airship_gym.envs.airship_glide.AirshipGlideEnv.model_factors`)."""

        self._x = self._starts.copy()
        self._k = np.zeros(n, dtype=np.int64)
        self._mdot_q = np.zeros(n)
        self._obs = np.zeros((n, OBS_DIM), dtype=np.float32)
        self._outputs = OutputBuffers([  # of _advance
            (self._x.shape, float), (n, float), (n, float), ((n, OBS_DIM), np.float32),
            (n, bool), (n, bool), ((n, len(self.control_bounds)), float), (n, bool),
            (n, np.int64), (n, float), (n, float), (n, float),
            ((n, task.SEGMENT_INFO_SIZE), float), (n, np.int64), ((n, MEASURED_SIZE), float),
            ((n, len(self.control_bounds)), float),
        ])

    # ------------------------------------------------------------------ conditions
    def env_kwargs(self, i: int) -> dict[str, Any]:
        """Single-env kwargs of sub-env ``i`` (``AirshipGlideEnv(**vec.env_kwargs(i))``)."""
        return super().env_kwargs(i)

    def sub_env(self, i: int) -> AirshipGlideEnv:
        """A single env with sub-env ``i``'s conditions (e.g. to build a baseline from)."""
        return super().sub_env(i)

    # ------------------------------------------------------------------ core
    def _inertial_wind(self, t: np.ndarray, idx: np.ndarray) -> np.ndarray:
        """``(W1, W3)`` of sub-envs ``idx`` at their times ``t`` (the observations' wind)."""
        out = np.array(self._mean_wind[idx], dtype=float)
        for j in np.flatnonzero(self._gusty[idx]).tolist():
            out[j] = task.observed_wind(self._winds[idx[j]], float(t[j]))  # type: ignore[arg-type]
        return out

    def _info(
        self, t: np.ndarray, x: np.ndarray, seg: np.ndarray, V_a: np.ndarray, xi: np.ndarray,
        dev: np.ndarray, control: np.ndarray, diverged: np.ndarray, seg_info: np.ndarray,
        measured: np.ndarray, applied: np.ndarray, keep: bool = False,
    ) -> dict[str, Any]:
        """The batched info (:func:`~airship_gym.tasks.glide.step_info`); ``keep``: ``x`` is
        the env's state array, returned (and its position columns) as read-only views
        instead of copies; ``seg_info``: the 7 target entries of each row's segment."""
        state, position = ((read_only_view(x), read_only_view(x[:, -2:])) if keep
                           else (x.copy(), x[:, -2:].copy()))
        info = task.step_info(t, state, seg, task.target_entries(seg_info.T), V_a, xi, dev,
                              position, control, diverged, measured, applied)
        mask = np.ones(len(t), dtype=bool)
        for key in INFO_KEYS:
            info["_" + key] = mask
        return info

    def _start(
        self, idx: np.ndarray, states: np.ndarray | None, copy: bool = True
    ) -> tuple[np.ndarray, dict[str, Any]]:
        """Reset sub-envs ``idx`` (fresh state arrays, whatever ``copy``); their observations
        and info (:func:`~airship_gym.tasks.glide.observe_rows`)."""
        x0 = self._starts[idx] if states is None else np.array(states[idx], dtype=float)
        x0, base = self._episode_starts(idx, x0, given=states is not None)
        self._start_plants(idx, x0)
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
        obs, seg, V_a, xi, dev, seg_info = out = task.observation_buffers(m)
        measured = np.empty((m, MEASURED_SIZE))
        rs = rows_of(self._plant_states, idx)
        task.start_rows(
            np.ascontiguousarray(x0), self._state_like, idx, base, self._tables,
            self._inertial_wind(np.zeros(m), idx), self._has_wind_rows, self.task,
            self._plant_consts, *out, rows_of(self._plant_rows, idx), rs, self._noise(idx),
            measured)
        store_rows(self._plant_states, idx, rs)
        self._obs[idx] = obs
        control = np.zeros((m, len(self.control_bounds)))
        return obs, self._info(base * self.dt, x0, seg, V_a, xi, dev, control,
                               np.zeros(m, bool), seg_info, measured, control.copy())

    def _episode_ends(self, idx: np.ndarray, base: np.ndarray) -> tuple[np.ndarray, np.ndarray]:
        """The end steps and times of episodes of sub-envs ``idx`` starting at steps ``base``."""
        ends = [self._glide_starts[i].end(b) for i, b in zip(idx.tolist(), base.tolist(),
                                                             strict=True)]
        return np.array([e[0] for e in ends], dtype=np.int64), np.array([e[1] for e in ends])

    def _episode_starts(
        self, idx: np.ndarray, x0: np.ndarray, given: bool
    ) -> tuple[np.ndarray, np.ndarray]:
        """Draw the episode starts of sub-envs ``idx``, each from its generator
        (:meth:`~airship_gym.tasks.glide_start.GlideStarts.begin`, as the single env); unless
        the states are ``given``, their starts are the trims of :meth:`~airship_gym.tasks.
        glide_start.GlideStarts.state` (in the gust at the start). Returns the states and the
        start steps."""
        base = np.zeros(len(idx), dtype=np.int64)
        for j, i in enumerate(idx.tolist()):
            wind = self._winds[i]
            if wind is None and not self._random_starts:
                continue
            if self._rngs[i] is None:
                self._rngs[i] = seeding.np_random(None)[0]
            starts = self._glide_starts[i]
            segment, base[j] = starts.begin(self._rngs[i], wind)  # type: ignore[arg-type]
            if not given:
                x0[j] = starts.state(segment, wind, int(base[j]))
        return x0, base

    def _start_plants(self, idx: np.ndarray, x0: np.ndarray) -> None:
        """The realistic plants of sub-envs ``idx`` starting from ``x0`` (their rows updated
        in place to the plants' starts): as the single env's (:meth:`~airship_gym.envs.
        airship_glide.AirshipGlideEnv._start_plant`), from each one's generator."""
        if not self.plant.active:
            return
        force = self.action_mode == "force"
        for j, i in enumerate(idx.tolist()):
            if self._rngs[i] is None:
                self._rngs[i] = seeding.np_random(None)[0]
            rng = self._rngs[i]
            row, factors = self.plant.draw(rng)
            self._plant_rows[i], self.model_factors[i] = row, factors
            nominal = self._params[i]
            if self.plant.model_errors:  # the plant's model; its ballast momenta (force mode)
                plant = perturbed(nominal, factors)
                self._plant_consts[i] = task.constants_row(task.longitudinal_constants(plant))
                x0[j] = with_ballast_mass(x0[j], force, plant.m_y / nominal.m_y)
            self._plant_states[i] = self.plant.start(row, (0.0,) * MEASURED_SIZE, TRIM_INPUTS)
            if self.plant.noisy:
                self._noise_rngs[i] = np.random.default_rng(int(rng.integers(2**63)))

    def _noise(self, idx: np.ndarray | None = None) -> np.ndarray:
        """Standard normals for one measurement of sub-envs ``idx`` (all: None), (m, 14),
        from each one's noise generator; (m, 0) without sensor noise."""
        rows = range(self.num_envs) if idx is None else idx.tolist()
        if not self.plant.noisy:
            return self._no_noise[:len(rows)]
        return np.array([self._noise_rngs[i].standard_normal(MEASURED_SIZE) for i in rows])

    def _reset_states(self, options: dict[str, Any], idx: np.ndarray) -> np.ndarray | None:
        """``options["state"]`` (one state or (num_envs, dim)) as (num_envs, dim)."""
        if "state" not in options:
            return None
        return check_state_rows("options['state']", options["state"], self.state_names,
                                self.num_envs, STATE_BOUND)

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
        drawn = (np.flatnonzero(restart) if self._random_starts or self.plant.active
                 else gusty[restart[gusty]])  # the restarts that draw (winds, start segments)
        if drawn.size:
            starts, start_step = starts.copy(), np.zeros(n, dtype=np.int64)
            x0, start_step[drawn] = self._episode_starts(drawn, starts[drawn], False)
            self._start_plants(drawn, x0)
            starts[drawn] = x0
            self._base, self._n_steps = self._base.copy(), self._n_steps.copy()
            self._duration = self._duration.copy()
            self._base[drawn] = start_step[drawn]
            self._n_steps[drawn], self._duration[drawn] = self._episode_ends(
                drawn, start_step[drawn])
        for i in gusty[~restart[gusty]].tolist():  # their own times since their starts
            draw_stage_winds(self._winds[i].inertial,  # type: ignore[union-attr]
                             float((self._k[i] - self._base[i]) * self.dt), self.dt,
                             self.substeps, self._stage_winds[i])
        t_next = np.where(restart, 0, self._k + 1 - self._base) * self.dt  # since the start
        wind = (self._inertial_wind(t_next, np.arange(n)) if gusty.size
                else self._mean_wind)
        (x, mdot_q, reward, obs, terminated, truncated, control, diverged, seg, V_a, xi, dev,
         seg_info, k, measured, applied) = self._outputs.take()
        self._run_rows(task.advance_rows, (
            np.ascontiguousarray(self._x), self._state_like, self._action_like, self._k, a,
            self.task, self._plant_consts, self._mdot_q, self._obs, self._tables, self._gusty,
            self._stage_winds, wind, self._has_wind_rows, self._n_steps, self._duration,
            restart, starts, start_step, x, k, mdot_q, obs, reward, terminated, truncated,
            control, diverged, seg, V_a, xi, dev, seg_info, self._base, self._plant_rows,
            self._plant_states, self._noise(), measured, applied,
        ))
        self._x, self._k, self._mdot_q, self._obs = x, k, mdot_q, obs
        info = self._info(k * self.dt, x, seg, V_a, xi, dev, control, diverged, seg_info,
                          measured, applied, keep=True)
        return obs, reward, terminated, truncated, info

    def _trace_point(self, i: int) -> tuple[Any, Any]:
        return self._x[i, -2], self._x[i, -1]

    def _sync_renderer(self, r: AirshipGlideEnv, i: int) -> None:
        r._state = tuple(self._x[i].tolist())
        r._step_count = int(self._k[i] - self._base[i])
        r._base = int(self._base[i])
        r._mdot_q = float(self._mdot_q[i])
