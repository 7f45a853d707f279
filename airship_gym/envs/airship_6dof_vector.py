"""Native batched ``Airship6DOF-v0``: all sub-envs stepped in one compiled pass.

``gym.make_vec("airship_gym/Airship6DOF-v0", num_envs=N,
vectorization_mode="vector_entry_point", **kwargs)`` returns :class:`Airship6DOFVectorEnv`:
the single env's task (:mod:`airship_gym.tasks.sixdof`), its step
:func:`~airship_gym.tasks.sixdof.step_row` looped over the sub-envs by
:func:`~airship_gym.tasks.sixdof.advance_rows` (next-step autoresets in the same pass), the
info the task's declared row (:data:`~airship_gym.tasks.sixdof.INFO`) read as columns, the
episode start the single env's design (:func:`~airship_gym.tasks.sixdof.start_state`). The
conditions, the gusty sub-envs' winds and the state option are the airship vector envs'
(:class:`~airship_gym.envs.airship_common.AirshipVectorEnv`), the Gymnasium scaffolding
:class:`~airship_gym.envs.batched_vector.BatchedVectorEnv`'s. ``tests/test_sixdof_vector.py``
pins it to a ``SyncVectorEnv`` of single envs with the same seeds and actions.
"""

from __future__ import annotations

import math
from typing import Any

import numpy as np
from gymnasium.vector.utils import batch_space

from airship_gym.airship.sixdof_rates import sixdof_constants
from airship_gym.airship.uncertain_parameters import perturbed
from airship_gym.envs.airship_6dof import _NO_CHANNELS, _TRIM_INPUTS, Airship6DOFEnv
from airship_gym.envs.airship_common import AirshipVectorEnv
from airship_gym.envs.batched_vector import OutputBuffers, with_masks
from airship_gym.realism.plant import rows_of, store_rows, vector_rows
from airship_gym.tasks import sixdof as task
from airship_gym.tasks.airship_arguments import SIXDOF_ARGUMENTS
from airship_gym.tasks.sixdof import INFO, MAX_ACTION_DIM, OBS_DIM, STATE_DIM

PER_ENV_OPTIONS: dict[str, int] = SIXDOF_ARGUMENTS.per_env_options()
"""Single-env options that may differ between sub-envs (a value per env, or randomized)."""

INFO_KEYS = tuple(f.name for f in INFO.fields)
"""The single env's info keys (:data:`airship_gym.tasks.sixdof.INFO`); batched along the
first axis (``state``: (N, 26), ``position``: (N, 3), ``control``: (N, k))."""


class Airship6DOFVectorEnv(AirshipVectorEnv):
    """``num_envs`` 6-DOF airship envs stepped together; see :class:`Airship6DOFEnv`.

    Observation, action, reward, termination and truncation of sub-env ``i`` are those of
    ``Airship6DOFEnv(**vec.env_kwargs(i))``, bit for bit (the same compiled step); ``info``
    holds the single env's keys (:data:`INFO_KEYS`) batched along the first axis, each with
    its ``_key`` mask.

    Arguments beyond the single env's, as the other vector envs' (:class:`~airship_gym.envs.
    airship_glide_vector.AirshipGlideVectorEnv`): ``autoreset_mode`` (default next-step),
    ``domain_randomization`` (``{option: (low, high)}`` drawn once per sub-env from
    ``domain_randomization_seed``; for ``path`` and ``headings_deg`` the bounds are per
    segment), ``render_all``, ``num_threads``. The options in :data:`PER_ENV_OPTIONS` also
    accept one value per env (``path`` and ``headings_deg``: one sequence per env, of one
    length per env); the others are shared. Sub-env ``i`` is reset with seed ``seed + i`` (or
    ``seed[i]``); ``reset(options={"state": x})`` takes one state or (num_envs, 26),
    ``options={"reset_mask": mask}`` resets only some envs.

    Gusty sub-envs sample their own :class:`~airship_gym.wind.WindModel3D` (one generator
    each, as the single env) in Python before each step, three samples per RK4 substep.

    Example::

        envs = gym.make_vec("airship_gym/Airship6DOF-v0", num_envs=256,
                            vectorization_mode="vector_entry_point",
                            domain_randomization={"wind_speed": (0.0, 0.8),
                                                  "wind_heading_deg": (-180.0, 180.0)})
        obs, info = envs.reset(seed=0)                    # obs: (256, 30) float32
    """

    single_env_class = Airship6DOFEnv
    per_env_options = PER_ENV_OPTIONS
    single_env_only = ("wind_speed_range", "wind_angle_range_deg", "wind_heading_range_deg")
    _info_keys = INFO_KEYS

    def _build(self) -> None:
        """The sub-envs' conditions, spaces and state arrays."""
        n = self.num_envs
        template, configs = self._build_conditions(task.WIND_SIZE)
        self.segment_duration = template.segment_duration
        self.control_bounds = np.asarray(template.control_bounds)
        self._action_dim = len(template.control_bounds)
        self._task_fields, self._consts_fields = template._task_fields, template._consts_fields
        self._tables, self._config_of = task.task_tables(configs)
        self._n_steps = np.array([c._n_steps for c in configs], dtype=np.int64)
        self._duration = np.array([c._duration for c in configs])
        self._starts = np.array(
            [
                c._mean_wind_start if not c.wind.has_gusts else (math.nan,) * STATE_DIM
                for c in configs
            ]
        )
        self.single_action_space = template.action_space
        self.action_space = batch_space(self.single_action_space, n)
        self.single_observation_space = template.observation_space
        self.observation_space = batch_space(self.single_observation_space, n)
        self._widths = {"control": self._action_dim, "applied_control": self._action_dim}
        self._no_restart = np.zeros(n, dtype=bool)
        self.plant = template.plant
        """The realistic plant (the same arguments for every sub-env; per-episode draws
        from each sub-env's generator, as the single env's)."""
        self._plant_rows, self._plant_states, self._no_noise = vector_rows(
            self.plant, n, _NO_CHANNELS, _TRIM_INPUTS)
        self._noise_rngs: list[np.random.Generator | None] = [None] * n
        self._plant_constants = np.empty(
            (n, task.CONSTANTS_SIZE if self.plant.model_errors else 0))
        self._plant_active = self.plant.active
        self.model_factors = np.ones((n, self.plant.n_parameters))
        """Each sub-env's model-error factors of its episode (the single env's)."""

        self._x = self._starts.copy()
        self._k = np.zeros(n, dtype=np.int64)
        self._base = np.zeros(n, dtype=np.int64)  # (episodes start at step 0)
        self._obs = np.zeros((n, OBS_DIM), dtype=np.float32)
        self._outputs = OutputBuffers(
            [  # of _advance
                (self._x.shape, float),
                (n, np.int64),
                ((n, OBS_DIM), np.float32),
                (n, float),
                (n, bool),
                (n, bool),
                ((n, INFO.size), float),
            ]
        )

    # ------------------------------------------------------------------ conditions
    def env_kwargs(self, i: int) -> dict[str, Any]:
        """Single-env kwargs of sub-env ``i`` (``Airship6DOFEnv(**vec.env_kwargs(i))``)."""
        return super().env_kwargs(i)

    def sub_env(self, i: int) -> Airship6DOFEnv:
        """A single env with sub-env ``i``'s conditions (e.g. to build a baseline from)."""
        return super().sub_env(i)

    # ------------------------------------------------------------------ core
    def _info(self, rows: np.ndarray) -> dict[str, Any]:
        """The batched info of the (m, :data:`INFO` size) rows the task wrote."""
        return with_masks(INFO.read_rows(rows, self._widths), INFO_KEYS, len(rows))

    def _episode_starts(
        self, idx: np.ndarray, x0: np.ndarray, given: bool
    ) -> tuple[np.ndarray, np.ndarray]:
        """Draw the gust histories of the gusty sub-envs among ``idx`` (each from its
        generator, as the single env's reset); unless the states are ``given``, their starts
        are the trim in the gust at the start (:func:`~airship_gym.tasks.sixdof.
        start_state`). Returns the states and the start steps (0)."""
        for j, i in enumerate(idx.tolist()):
            wind = self._winds[i]
            if wind is None:
                continue
            wind.reset(self._generator(i))
            if not given:
                x0[j] = task.start_state(self._configs[i]._start_design, wind.inertial(0.0))
        return x0, np.zeros(len(idx), dtype=np.int64)

    def _start(
        self, idx: np.ndarray, states: np.ndarray | None, copy: bool = True
    ) -> tuple[np.ndarray, dict[str, Any]]:
        """Reset sub-envs ``idx`` (fresh state arrays, whatever ``copy``); their observations
        and info (:func:`~airship_gym.tasks.sixdof.observe_rows`)."""
        x0 = np.ascontiguousarray(self._start_states(idx, states)[0])
        self._start_plants(idx)
        self._x, self._k, self._obs = self._x.copy(), self._k.copy(), self._obs.copy()
        self._x[idx] = x0
        self._k[idx] = 0
        m = len(idx)
        obs = np.empty((m, OBS_DIM), dtype=np.float32)
        rows = np.empty((m, INFO.size))
        rs = rows_of(self._plant_states, idx)
        task.observe_rows(
            x0,
            idx,
            self._task_fields,
            self._tables,
            self._config_of,
            self._inertial_wind(np.zeros(m), idx),
            obs,
            rows,
            rows_of(self._plant_rows, idx),
            rs,
            self._noise(idx),
        )
        store_rows(self._plant_states, idx, rs)
        self._obs[idx] = obs
        return obs, self._info(rows)

    def _advance(
        self, a: np.ndarray
    ) -> tuple[np.ndarray, np.ndarray, np.ndarray, np.ndarray, dict[str, Any]]:
        """Every sub-env's step by :func:`~airship_gym.tasks.sixdof.advance_rows` into output
        arrays nothing else refers to (:class:`~airship_gym.envs.batched_vector.
        OutputBuffers`); next-step autoresets in the same pass."""
        restart = self._autoreset if self._restarts_in_advance() else self._no_restart
        starts = self._starts
        drawn = np.flatnonzero(restart & self._gusty)  # the restarts that draw their gusts
        if drawn.size:
            starts = starts.copy()
            starts[drawn] = self._episode_starts(drawn, starts[drawn], False)[0]
        if self._plant_active and restart.any():  # after the gusts, as the single env
            self._start_plants(np.flatnonzero(restart))
        wind = self._step_winds(restart)
        if a.shape[1] < MAX_ACTION_DIM:  # the task's padded layout
            a = np.concatenate([a, np.zeros((len(a), MAX_ACTION_DIM - a.shape[1]))], axis=1)
        x, k, obs, reward, terminated, truncated, rows = self._outputs.take()
        self._run_rows(
            task.advance_rows,
            (
                np.ascontiguousarray(self._x),
                self._k,
                a,
                self._task_fields,
                self._consts_fields,
                self._tables,
                self._config_of,
                self._stage_winds,
                wind,
                self._n_steps,
                self._duration,
                self._obs,
                restart,
                starts,
                x,
                k,
                obs,
                reward,
                terminated,
                truncated,
                rows,
                self._plant_rows,
                self._plant_states,
                self._noise(),
                self._plant_constants,
            ),
        )
        self._x, self._k, self._obs = x, k, obs
        return obs, reward, terminated, truncated, self._info(rows)

    def _start_plants(self, idx: np.ndarray) -> None:
        """The realistic plants of sub-envs ``idx``: as the single env's
        (:meth:`Airship6DOFEnv._start_plant`), from each one's generator."""
        if not self._plant_active:
            return
        for i in idx.tolist():
            rng = self._generator(i)
            row, factors = self.plant.draw(rng)
            self._plant_rows[i] = row
            self._plant_states[i] = self.plant.start(row, _NO_CHANNELS, _TRIM_INPUTS)
            self.model_factors[i] = factors
            if self.plant.model_errors:
                self._plant_constants[i] = task.constants_row(
                    sixdof_constants(perturbed(self.params, factors)))
            if self.plant.noisy:
                self._noise_rngs[i] = np.random.default_rng(int(rng.integers(2**63)))

    def _noise(self, idx: np.ndarray | None = None) -> np.ndarray:
        """Standard normals for one measurement of sub-envs ``idx`` (all: None), (m,
        N_CHANNELS), from each one's noise generator; (m, 0) without sensor noise."""
        rows = range(self.num_envs) if idx is None else idx.tolist()
        if not self.plant.noisy:
            return self._no_noise[:len(rows)]
        return np.array([self._noise_rngs[i].standard_normal(task.N_CHANNELS)  # type: ignore[union-attr]
                         for i in rows])

    # ------------------------------------------------------------------ rendering
    def _trace_point(self, i: int) -> tuple[Any, ...]:
        return tuple(self._x[i, 9:12].tolist())

    def _sync_renderer(self, r: Airship6DOFEnv, i: int) -> None:
        r._state = tuple(self._x[i].tolist())
        r._step_count = int(self._k[i])
