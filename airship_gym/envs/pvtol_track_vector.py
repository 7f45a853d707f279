"""Native batched ``PVTOLTrack-v0``: all sub-envs stepped in one compiled pass.

``gym.make_vec("airship_gym/PVTOLTrack-v0", num_envs=N, vectorization_mode="vector_entry_point",
**kwargs)`` returns :class:`PVTOLTrackVectorEnv`: the single env's task
(:mod:`airship_gym.tasks.pvtol`), its step :func:`~airship_gym.tasks.pvtol.step_row` looped
over the sub-envs by :func:`~airship_gym.tasks.pvtol.advance_rows` (next-step autoresets in the
same pass); the Gymnasium scaffolding is :class:`~airship_gym.envs.batched_vector.
BatchedVectorEnv`'s. ``tests/test_pvtol_vector.py`` pins it to a ``SyncVectorEnv`` of single
envs with the same seeds and actions.

SB3 training keeps ``make_vec_env`` + ``DummyVecEnv`` of single envs: SB3's ``VecEnv`` API
autoresets in the same step and returns per-env ``info`` dicts, so a thin adapter would
rebuild N dicts per step in Python, and at SB3's usual 4-16 envs the env step is a few percent
of PPO's time (``airship-gym bench`` measures PPO fps); the vector env pays off for
evaluation sweeps and for samplers with thousands of envs.
"""

from __future__ import annotations

from typing import Any, ClassVar

import numpy as np
from gymnasium import spaces
from gymnasium.utils import seeding
from gymnasium.vector import AutoresetMode
from gymnasium.vector.utils import batch_space

from airship_gym.envs.batched_vector import BatchedVectorEnv, OutputBuffers, read_only_view
from airship_gym.envs.pvtol_track import PVTOLTrackEnv
from airship_gym.pvtol.dynamics import HOVER_CONTROL
from airship_gym.realism.plant import rows_of, store_rows, vector_rows
from airship_gym.tasks import pvtol as task
from airship_gym.tasks.pvtol_arguments import ARGUMENTS, STATE_BOUND, STATE_NAMES
from airship_gym.tasks.pvtol_episode import check_start, shared_reference_table
from airship_gym.validation import check_allocation, check_state_rows

PER_ENV_OPTIONS: dict[str, int] = ARGUMENTS.per_env_options()
"""Single-env options that may differ between sub-envs (a value per env, or randomized)."""


_INFO_KEYS = ("time", *task.INFO.offsets._fields, "phi", "diverged")


def info_columns(rows: np.ndarray) -> dict[str, np.ndarray]:
    """The (m, 20) info rows of the task's steps as views per key (:data:`~airship_gym.tasks.
    pvtol.INFO`)."""
    return task.INFO.read_rows(rows)


class PVTOLTrackVectorEnv(BatchedVectorEnv):
    """``num_envs`` PVTOL tracking envs stepped together; see :class:`PVTOLTrackEnv`.

    Observation, action, reward, termination and truncation of sub-env ``i`` are those of
    ``PVTOLTrackEnv(**vec.env_kwargs(i))``; ``info`` holds the single env's keys batched along
    the first axis, each with its ``_key`` mask (gymnasium's convention).

    Arguments beyond the single env's: ``autoreset_mode`` (``AutoresetMode`` or its value;
    default next-step: the step after an episode ends returns the reset observation, reward
    0 and ignores the action), ``domain_randomization`` (``{option: (low, high)}``, each
    sub-env's value drawn uniformly once at construction from ``domain_randomization_seed``),
    ``render_all`` (``render()`` draws every sub-env instead of the first) and
    ``num_threads`` (default 1, up to 256; ``None``: the cores, ``os.cpu_count()``): the
    compiled step runs on that many threads at once, each on a range of the sub-envs, the
    same results bit for bit. The options in
    :data:`PER_ENV_OPTIONS` also accept one value per env (a length-``num_envs`` sequence,
    ``(num_envs, 6)`` for ``initial_state``). The other options are shared. Sub-env ``i`` is
    reset with seed ``seed + i`` (``reset(seed=seed)``, like ``SyncVectorEnv``) or
    ``seed[i]`` for a list; ``reset(options={"initial_state": x0})`` takes (6,) or
    (num_envs, 6), ``options={"reset_mask": mask}`` resets only some envs.

    Gust paths are drawn per episode like the single env's and held in memory:
    ``16 * round(episode_duration / dt)`` bytes per sub-env with gusts on. ``info["time"]``
    is the time of the control instant (a loss inside a control period ends the row's
    episode there; the single env's ``info["time"]`` is that plant step's time).

    Example::

        envs = gym.make_vec("airship_gym/PVTOLTrack-v0", num_envs=1024,
                            vectorization_mode="vector_entry_point",
                            domain_randomization={"epsilon": (0.3, 0.7)})
        obs, info = envs.reset(seed=0)                    # obs: (1024, 29) float32
        obs, reward, terminated, truncated, info = envs.step(envs.action_space.sample())
    """

    metadata: ClassVar[dict[str, Any]] = {
        "render_modes": ["rgb_array"],
        "render_fps": 30,
        "autoreset_mode": AutoresetMode.NEXT_STEP,
    }
    single_env_class = PVTOLTrackEnv
    per_env_options = PER_ENV_OPTIONS
    _info_keys = _INFO_KEYS
    _trace_attr = "_trace"
    _reset_options = ("initial_state",)

    def _build(self) -> None:
        """The sub-envs' conditions, spaces and state arrays."""
        n, shared, per_env = self.num_envs, self._shared_kwargs, self._per_env_kwargs
        # one validated single env per distinct condition: the single source of parameters
        template = PVTOLTrackEnv(**shared)
        if template.epsilon_range is not None:
            raise ValueError(
                "epsilon_range (a new eps each episode) is a single-env option; the vector env "
                "takes domain_randomization={'epsilon': (low, high)} (one eps per sub-env)"
            )
        if template.bounds_scale_range is not None:
            raise ValueError(
                "bounds_scale_range (new input bounds each episode) is a single-env option; "
                "the vector env takes per-env u1_bounds / u2_bounds")
        if per_env:
            configs = [PVTOLTrackEnv(**self.env_kwargs(i)) for i in range(n)]
        else:
            configs = [template] * n
        self._configs = configs
        self.dt, self.n_steps, self.substeps = template.dt, template.n_steps, template.substeps
        self.hold, self.control_period = template.hold, template.control_period
        self.n_plant_steps, self.start_steps = template.n_plant_steps, template.start_steps
        self.episode_duration = template.episode_duration
        self.max_position_error = template.max_position_error
        self.max_abs_phi = template.max_abs_phi

        def column(get: Any) -> Any:
            """A per-env array of ``get(config)``, or the shared scalar."""
            if not per_env:
                return get(template)
            values = np.array([get(c) for c in configs])
            return values if np.any(values != values[0]) else values[0].item()

        self.epsilon = column(lambda c: c.epsilon)
        self.reference_parameters = tuple(
            column(lambda c, j=j: float(c.reference_parameters[j])) for j in range(6)
        )
        # one reference table for all (shared references), else per-env terms each step
        self._refs = np.array([c.reference_parameters for c in configs], dtype=float)
        shared_reference = all(c.reference_parameters == template.reference_parameters
                               for c in configs)
        rows = max(c.table_rows for c in configs)
        self._table = (shared_reference_table(rows, self.dt, template.reference_parameters)
                       if shared_reference else np.zeros((0, task.REFERENCE_TERMS)))
        self._task = template.task
        self._initial_states = np.array([c.initial_state for c in configs], dtype=float)
        self._no_restart = np.zeros(n, dtype=bool)
        self._random_start = [
            c.initial_state_noise is not None or c.disturbance.has_gusts
            or c.start_steps is not None for c in configs
        ]
        self._any_random_start = any(self._random_start)
        # disturbance paths per plant step (N, L, 2): L = 0 none, 1 constant, else gusts
        gusty = any(c.disturbance.has_gusts for c in configs)
        constant = any(not c.disturbance.is_zero for c in configs)
        length = self.n_plant_steps if gusty else int(constant)
        check_allocation("gust paths (num_envs x episode_duration / dt)", 16.0 * n * length)
        self._dist = np.zeros((n, length, 2))
        for i, c in enumerate(configs):
            if length:
                self._dist[i, :] = c.disturbance.constant
        self._nominal_epsilon = np.broadcast_to(np.asarray(self.epsilon, float), (n,)).copy()
        self._epsilon_column = self._nominal_epsilon.copy()  # the plants' (model error)
        self.plant = template.plant
        """The realistic plant (the same arguments for every sub-env; per-episode draws
        from each sub-env's generator, as the single env's)."""
        self._plant_rows, self._plant_states, self._no_noise = vector_rows(
            self.plant, n, template.initial_state, HOVER_CONTROL)
        self._noise_rngs: list[np.random.Generator | None] = [None] * n
        self._base = np.zeros(n, dtype=np.int64)

        self.single_action_space = template.action_space
        self.action_space = batch_space(self.single_action_space, n)
        distinct = configs if per_env else [template]
        low = np.min([c.observation_space.low for c in distinct], axis=0)
        high = np.max([c.observation_space.high for c in distinct], axis=0)
        self.single_observation_space = spaces.Box(low, high, dtype=np.float32)
        self.observation_space = batch_space(self.single_observation_space, n)

        self._x = np.ascontiguousarray(self._initial_states)
        self._k = np.zeros(n, dtype=np.int64)
        self._obs = np.zeros((n, template.observation_size), dtype=np.float32)
        self._sin_cos_phi = np.empty((2, n))  # of self._x's rolls (set at reset)
        self._outputs = OutputBuffers([  # of _advance
            ((n, 6), float), ((2, n), float), (n, np.int64), (n, np.int64),
            (self._obs.shape, np.float32), (n, float), (n, bool), (n, bool),
            ((n, task.INFO_SIZE), float), (n, bool), (n, float), (n, float),
        ])

    # ------------------------------------------------------------------ conditions
    def env_kwargs(self, i: int) -> dict[str, Any]:
        """Single-env kwargs of sub-env ``i`` (``PVTOLTrackEnv(**vec.env_kwargs(i))``)."""
        return super().env_kwargs(i)

    def sub_env(self, i: int) -> PVTOLTrackEnv:
        """A single env with sub-env ``i``'s conditions (e.g. to build a baseline from)."""
        return super().sub_env(i)

    # ------------------------------------------------------------------ core
    @staticmethod
    def _info(t: np.ndarray, rows: np.ndarray, diverged: np.ndarray) -> dict[str, Any]:
        """Batched info from the (m, 20) rows the task wrote."""
        info: dict[str, Any] = {"time": t, **info_columns(rows), "phi": rows[:, 4].copy(),
                                "diverged": diverged}
        mask = np.ones(len(t), dtype=bool)
        for key in _INFO_KEYS:
            info["_" + key] = mask
        return info

    def _start(
        self, idx: np.ndarray, initial_state: np.ndarray | None, copy: bool = True
    ) -> tuple[np.ndarray, dict[str, Any]]:
        """Reset sub-envs ``idx``; their observations and info.

        ``copy=False`` writes into the current state arrays (only ``step`` does, on arrays
        it created and has not returned yet).
        """
        x0 = self._initial_states[idx] if initial_state is None else initial_state[idx]
        x0, base = self._drawn_starts(idx, x0)
        x0 = np.ascontiguousarray(x0, dtype=float)
        self._start_plants(idx, x0)
        if copy:  # earlier steps returned these arrays
            self._x = self._x.copy()
            self._obs, self._k, self._base = self._obs.copy(), self._k.copy(), self._base.copy()
        self._x[idx] = x0
        self._k[idx] = 0
        self._base[idx] = base
        m = len(idx)
        obs = np.empty((m, self._obs.shape[1]), dtype=np.float32)
        sc = np.empty((2, m))
        rows = np.empty((m, task.INFO_SIZE))
        rs = rows_of(self._plant_states, idx)
        task.observe_rows(x0, base, self._task, self._table,
                          np.ascontiguousarray(self._refs[idx]), obs, sc, rows,
                          rows_of(self._plant_rows, idx), rs, self._noise(idx))
        store_rows(self._plant_states, idx, rs)
        self._obs[idx] = obs
        self._sin_cos_phi[:, idx] = sc
        return obs, self._info(base * self.dt, rows, np.zeros(m, bool))

    def _drawn_starts(self, idx: np.ndarray, x0: np.ndarray) -> tuple[np.ndarray, np.ndarray]:
        """Episode starts of sub-envs ``idx`` from their start states ``x0`` (rows of
        ``idx``): initial-state noise, gust paths and start steps drawn from each one's
        generator; the states (moved to the start times) and the start plant steps."""
        base = np.zeros(len(idx), dtype=np.int64)
        if not self._any_random_start:
            return x0, base
        x0 = np.array(x0)
        for j, i in enumerate(idx.tolist()):
            if not self._random_start[i]:
                continue
            c = self._configs[i]
            if self._rngs[i] is None:
                self._rngs[i] = seeding.np_random(None)[0]
            start, path, base[j] = task.draw_episode_start(
                self._rngs[i], tuple(x0[j]), c.initial_state_noise, c.disturbance,
                self.n_plant_steps, self.dt, c.start_steps, self.hold,
            )
            x0[j] = task.start_offset(start, c.reference, base[j] * self.dt)
            if path is not None and c.disturbance.has_gusts:
                self._dist[i] = path
        return x0, base

    def _start_plants(self, idx: np.ndarray, x0: np.ndarray) -> None:
        """The realistic plants of sub-envs ``idx`` starting from ``x0``: as the single env's
        (:meth:`PVTOLTrackEnv._start_plant`), from each one's generator."""
        if not self.plant.active:
            return
        for j, i in enumerate(idx.tolist()):
            if self._rngs[i] is None:
                self._rngs[i] = seeding.np_random(None)[0]
            rng = self._rngs[i]
            row, factors = self.plant.draw(rng)
            self.plant.set_input_gains(row, factors[1:])
            self._plant_rows[i] = row
            self._epsilon_column[i] = self._nominal_epsilon[i] * factors[0]
            self._plant_states[i] = self.plant.start(row, x0[j], HOVER_CONTROL)
            if self.plant.noisy:
                self._noise_rngs[i] = np.random.default_rng(int(rng.integers(2**63)))

    def _noise(self, idx: np.ndarray | None = None) -> np.ndarray:
        """Standard normals for one measurement of sub-envs ``idx`` (all: None), (m, 6), from
        each one's noise generator; (m, 0) without sensor noise."""
        rows = range(self.num_envs) if idx is None else idx.tolist()
        if not self.plant.noisy:
            return self._no_noise[:len(rows)]
        return np.array([self._noise_rngs[i].standard_normal(6) for i in rows])

    def _reset_states(self, options: dict[str, Any], idx: np.ndarray) -> np.ndarray | None:
        """``options["initial_state"]`` as (num_envs, 6), checked for sub-envs ``idx``."""
        if "initial_state" not in options:
            return None
        x0 = check_state_rows("options['initial_state']", options["initial_state"],
                              STATE_NAMES, self.num_envs, STATE_BOUND)
        for i in idx.tolist():
            c = self._configs[i]
            check_start("options['initial_state']", tuple(x0[i]), c.initial_state_noise,
                        c.reference, c.max_position_error, c.max_abs_phi)
        return x0

    def _advance(
        self, a: np.ndarray
    ) -> tuple[np.ndarray, np.ndarray, np.ndarray, np.ndarray, dict[str, Any]]:
        """Every sub-env's step by :func:`~airship_gym.tasks.pvtol.advance_rows` into output
        arrays nothing else refers to (:class:`~airship_gym.envs.batched_vector.
        OutputBuffers`: the arrays returned by earlier steps are the caller's)."""
        n = self.num_envs
        restart, starts = self._no_restart, self._initial_states
        start_base = self._base
        if self._restarts_in_advance():  # the next-step autoresets, in the same pass
            restart = self._autoreset
            random_start = self._any_random_start or self.plant.active
            idx = np.flatnonzero(restart) if random_start else restart[:0]
            if idx.size:
                starts, start_base = starts.copy(), self._base.copy()
                starts[idx], start_base[idx] = self._drawn_starts(idx, starts[idx])
                self._start_plants(idx, starts[idx])
        x, sc, k, base, obs, reward, terminated, truncated, rows, diverged, t, phi = (
            self._outputs.take())
        args = (self._x, self._sin_cos_phi, self._k, self._base, a, self._task,
                self._epsilon_column, self._dist, self._table, self._refs, self._obs, restart,
                starts, start_base, x, sc, k, base, obs, reward, terminated, truncated, rows,
                diverged, self._plant_rows, self._plant_states, self._noise())
        self._run_rows(task.advance_rows, args)
        self._x, self._k, self._base, self._obs, self._sin_cos_phi = x, k, base, obs, sc
        mask = np.ones(n, dtype=bool)
        np.multiply(k * self.hold + base, self.dt, out=t)
        np.copyto(phi, x[:, 4])
        # "state": the env's state array (no copy), read-only to the caller
        info = {"time": t, **info_columns(rows), "state": read_only_view(x), "phi": phi,
                "diverged": diverged}
        for key in _INFO_KEYS:
            info["_" + key] = mask
        return obs, reward, terminated, truncated, info

    # ------------------------------------------------------------------ rendering
    def _trace_point(self, i: int) -> tuple[Any, Any]:
        return self._x[i, 0], self._x[i, 2]

    def _sync_renderer(self, r: PVTOLTrackEnv, i: int) -> None:
        r.state = tuple(self._x[i].tolist())
        r.time = float((self._base[i] + self._k[i] * self.hold) * self.dt)
