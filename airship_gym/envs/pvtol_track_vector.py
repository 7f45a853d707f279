"""Native batched ``PVTOLTrack-v0``: all sub-envs stepped in one numpy computation.

``gym.make_vec("airship_gym/PVTOLTrack-v0", num_envs=N, vectorization_mode="vector_entry_point",
**kwargs)`` returns :class:`PVTOLTrackVectorEnv`. It shares every rule with the single env
(:mod:`airship_gym.envs.pvtol_track`): the physics (:func:`~airship_gym.pvtol.dynamics.
rk4_step_batch`, the same code as the single env's ``rk4_step``), the reference, observation,
loss and divergence tests (the module functions there, run with ``ARRAY_OPS``), the episode
start (``draw_episode_start``, one generator per sub-env) and the reward
(:func:`airship_gym.metrics.pvtol_step_reward` on arrays). ``tests/test_pvtol_vector.py`` pins
it to a ``SyncVectorEnv`` of single envs with the same seeds and actions.

SB3 training keeps ``make_vec_env`` + ``DummyVecEnv`` of single envs: SB3's ``VecEnv`` API
autoresets in the same step and returns per-env ``info`` dicts, so a thin adapter would
rebuild N dicts per step in Python, and at SB3's usual 4-16 envs the env step is a few percent
of PPO's time (``airship-gym bench`` measures PPO fps); the vector env pays off for
evaluation sweeps and for samplers with thousands of envs.
"""

from __future__ import annotations

from collections.abc import Mapping, Sequence
from typing import Any, ClassVar

import gymnasium as gym
import numpy as np
from gymnasium import spaces
from gymnasium.utils import seeding
from gymnasium.vector import AutoresetMode, VectorEnv
from gymnasium.vector.utils import batch_space

from airship_gym import metrics
from airship_gym.envs.pvtol_track import (
    _MAX_TABLE_STEPS,
    ARRAY_OPS,
    PVTOLTrackEnv,
    control_from_action,
    draw_episode_start,
    is_lost,
    reference_table,
    reference_terms,
    tracking_observation,
    within_limits,
)
from airship_gym.pvtol.dynamics import HOVER_CONTROL, rk4_step_batch

PER_ENV_OPTIONS: dict[str, int] = {
    # option name: length of one value (0: a scalar)
    "epsilon": 0, "radius": 0, "omega": 0, "switch_time": 0, "radius2": 0, "omega2": 0,
    "initial_state": 6, "initial_state_noise": 6, "disturbance_constant": 2,
    "gust_intensity": 0, "gust_time_constant": 0,
}
"""Single-env options that may differ between sub-envs (a value per env, or randomized)."""


def parse_autoreset_mode(autoreset_mode: AutoresetMode | str) -> AutoresetMode:
    """An ``AutoresetMode`` from itself, its value or its name (case-insensitive)."""
    modes = {m.value.lower(): m for m in AutoresetMode}
    modes.update({m.name.lower(): m for m in AutoresetMode})
    key = autoreset_mode.value if isinstance(autoreset_mode, AutoresetMode) else autoreset_mode
    if str(key).lower() not in modes:
        raise ValueError(
            f"autoreset_mode must be one of {sorted(m.name.lower() for m in AutoresetMode)}"
            f", got {autoreset_mode!r}"
        )
    return modes[str(key).lower()]


def sub_env_seeds(seed: int | Sequence[int | None] | None, n: int) -> list[int | None]:
    """Per-sub-env seeds of ``reset(seed=...)``: ``seed + i`` for an int, or the list."""
    if seed is None:
        return [None] * n
    if isinstance(seed, (int, np.integer)):
        return [int(seed) + i for i in range(n)]
    seeds = list(seed)
    if len(seeds) != n:
        raise ValueError(f"seed holds {len(seeds)} values for {n} envs")
    return seeds


def reset_indices(options: dict[str, Any], n: int, started: bool) -> np.ndarray | None:
    """Indices of ``options.pop("reset_mask")`` (None: all envs), validated."""
    mask = options.pop("reset_mask", None)
    if mask is None:
        return None
    mask = np.asarray(mask)
    if mask.shape != (n,) or mask.dtype != np.bool_ or not mask.any():
        raise ValueError(f"reset_mask must be a bool array of shape ({n},), not all False")
    if not started:
        raise RuntimeError("call reset() without reset_mask first")
    return np.flatnonzero(mask)

_INFO_KEYS = ("time", "state", "reference", "tracking_error", "control", "phi", "diverged")


def _per_env_values(
    name: str, value: Any, num_envs: int, options: Mapping[str, int] = PER_ENV_OPTIONS
) -> list[Any] | None:
    """``value`` split per env when it holds one entry per env, else None (shared).

    ``options[name]`` is the length of one value: 0 a scalar, -1 a sequence of any length.
    """
    if value is None:
        return None
    width = options[name]
    if width < 0:  # per env: a sequence of sequences (may be ragged)
        if isinstance(value, str) or not len(value) or np.ndim(value[0]) == 0:
            return None
        if len(value) != num_envs:
            raise ValueError(f"{name} holds {len(value)} per-env values for {num_envs} envs")
        return [tuple(float(v) for v in row) for row in value]
    arr = np.asarray(value, dtype=float)
    if arr.ndim == (2 if width else 1):
        if arr.shape[0] != num_envs:
            raise ValueError(f"{name} holds {arr.shape[0]} per-env values for {num_envs} envs")
        return [tuple(v) if width else float(v) for v in arr.tolist()]
    return None


def _draw_randomization(
    config: Mapping[str, Any], num_envs: int, seed: int | None,
    options: Mapping[str, int] = PER_ENV_OPTIONS,
) -> dict[str, list[Any]]:
    """Per-env values drawn uniformly from ``{option: (low, high)}`` (vectors element-wise)."""
    rng = np.random.default_rng(seed)
    drawn: dict[str, list[Any]] = {}
    for name in sorted(config):
        if name not in options:
            raise ValueError(
                f"domain_randomization: {name!r} cannot vary per env; allowed: "
                f"{sorted(options)}"
            )
        try:
            low, high = (np.asarray(b, dtype=float) for b in config[name])
        except (TypeError, ValueError):
            raise ValueError(f"domain_randomization[{name!r}] must be (low, high)") from None
        width = options[name]
        if width < 0:  # a sequence of any length: the bounds' length
            width = max(1, int(np.prod(np.broadcast_shapes(low.shape, high.shape))))
        shape = (num_envs, width) if width else (num_envs,)
        if np.any(high < low) or np.broadcast_shapes(low.shape, high.shape) not in {(), shape[1:]}:
            raise ValueError(f"domain_randomization[{name!r}] must be (low, high), low <= high")
        values = rng.uniform(low, high, size=shape).tolist()
        drawn[name] = [tuple(v) for v in values] if width else values
    return drawn


class PVTOLTrackVectorEnv(VectorEnv):
    """``num_envs`` PVTOL tracking envs stepped together; see :class:`PVTOLTrackEnv`.

    Observation, action, reward, termination and truncation of sub-env ``i`` are those of
    ``PVTOLTrackEnv(**vec.env_kwargs(i))``; ``info`` holds the single env's keys batched along
    the first axis, each with its ``_key`` mask (gymnasium's convention).

    Arguments beyond the single env's: ``autoreset_mode`` (``AutoresetMode`` or its value;
    default next-step: the step after an episode ends returns the reset observation, reward
    0 and ignores the action), ``domain_randomization`` (``{option: (low, high)}``, each
    sub-env's value drawn uniformly once at construction from ``domain_randomization_seed``)
    and ``render_all`` (``render()`` draws every sub-env instead of the first). The options in
    :data:`PER_ENV_OPTIONS` also accept one value per env (a length-``num_envs`` sequence,
    ``(num_envs, 6)`` for ``initial_state``). The other options are shared. Sub-env ``i`` is
    reset with seed ``seed + i`` (``reset(seed=seed)``, like ``SyncVectorEnv``) or
    ``seed[i]`` for a list; ``reset(options={"initial_state": x0})`` takes (6,) or
    (num_envs, 6), ``options={"reset_mask": mask}`` resets only some envs.

    Gust paths are drawn per episode like the single env's and held in memory:
    ``16 * round(episode_duration / dt)`` bytes per sub-env with gusts on.

    Example::

        envs = gym.make_vec("airship_gym/PVTOLTrack-v0", num_envs=1024,
                            vectorization_mode="vector_entry_point",
                            domain_randomization={"epsilon": (0.3, 0.7)})
        obs, info = envs.reset(seed=0)                    # obs: (1024, 14) float32
        obs, reward, terminated, truncated, info = envs.step(envs.action_space.sample())
    """

    metadata: ClassVar[dict[str, Any]] = {
        "render_modes": ["rgb_array"],
        "render_fps": 30,
        "autoreset_mode": AutoresetMode.NEXT_STEP,
    }

    def __init__(
        self,
        num_envs: int = 1,
        *,
        autoreset_mode: AutoresetMode | str = AutoresetMode.NEXT_STEP,
        domain_randomization: Mapping[str, Sequence[Any]] | None = None,
        domain_randomization_seed: int | None = 0,
        render_mode: str | None = None,
        render_all: bool = False,
        **env_kwargs: Any,
    ) -> None:
        if isinstance(num_envs, bool) or not isinstance(num_envs, (int, np.integer)):
            raise ValueError(f"num_envs must be an integer >= 1, got {num_envs!r}")
        if num_envs < 1:
            raise ValueError(f"num_envs must be an integer >= 1, got {num_envs!r}")
        self.num_envs = n = int(num_envs)
        self.autoreset_mode = parse_autoreset_mode(autoreset_mode)
        self.metadata = {**self.metadata, "autoreset_mode": self.autoreset_mode}
        if render_mode is not None and render_mode not in self.metadata["render_modes"]:
            raise ValueError(
                f"render_mode must be one of {self.metadata['render_modes']}, got {render_mode!r}"
            )
        self.render_mode = render_mode
        if "render_mode" in env_kwargs:
            raise ValueError("pass render_mode to the vector env only")

        # per-env options: explicit per-env values, then randomized ones
        per_env: dict[str, list[Any]] = {}
        shared = dict(env_kwargs)
        for name in PER_ENV_OPTIONS:
            values = _per_env_values(name, shared.get(name), n)
            if values is not None:
                per_env[name] = values
                shared.pop(name)
        for name, values in _draw_randomization(
            domain_randomization or {}, n, domain_randomization_seed
        ).items():
            if name in per_env:
                raise ValueError(f"{name} is given per env and in domain_randomization")
            shared.pop(name, None)
            per_env[name] = values
        self._shared_kwargs = shared
        self._per_env_kwargs = per_env
        # one validated single env per distinct condition: the single source of parameters
        template = PVTOLTrackEnv(**shared)
        if per_env:
            configs = [PVTOLTrackEnv(**self.env_kwargs(i)) for i in range(n)]
        else:
            configs = [template] * n
        self._configs = configs
        self.dt, self.n_steps, self.substeps = template.dt, template.n_steps, template.substeps
        self.episode_duration = template.episode_duration
        self.max_position_error = template.max_position_error
        self.max_abs_phi = template.max_abs_phi
        self._a_scale = template._a_scale

        def column(get: Any) -> Any:
            """A per-env array of ``get(config)``, or the shared scalar."""
            if not per_env:
                return get(template)
            values = np.array([get(c) for c in configs])
            return values if np.any(values != values[0]) else values[0].item()

        self.epsilon = column(lambda c: c.epsilon)
        self.reference_parameters = tuple(
            column(lambda c, j=j: c.reference_parameters[j]) for j in range(6)
        )
        self._ref_table: np.ndarray | None = None
        if all(np.ndim(p) == 0 for p in self.reference_parameters) and (
            self.n_steps <= _MAX_TABLE_STEPS
        ):  # (10, n_steps + 1): rows contiguous for the per-step gather
            table = reference_table(self.n_steps, self.dt, self.reference_parameters)
            self._ref_table = np.ascontiguousarray(table.T)
        self._initial_states = np.array([c.initial_state for c in configs])
        self._random_start = [
            c.initial_state_noise is not None or c.disturbance.has_gusts for c in configs
        ]
        self._any_random_start = any(self._random_start)
        constants = np.array([c.disturbance.constant for c in configs])
        self._constant_disturbance = constants if np.any(constants) else None
        self._gusty = np.array([c.disturbance.has_gusts for c in configs])
        self._gust_paths = np.zeros((n, self.n_steps, 2)) if self._gusty.any() else None

        self.single_action_space = template.action_space
        self.action_space = batch_space(self.single_action_space, n)
        distinct = configs if per_env else [template]
        low = np.min([c.observation_space.low for c in distinct], axis=0)
        high = np.max([c.observation_space.high for c in distinct], axis=0)
        self.single_observation_space = spaces.Box(low, high, dtype=np.float32)
        self.observation_space = batch_space(self.single_observation_space, n)

        self._rngs: list[np.random.Generator | None] = [None] * n
        self._x = np.asfortranarray(self._initial_states)
        self._k = np.zeros(n, dtype=np.int64)
        self._obs = np.zeros((n, 14), dtype=np.float32)
        self._sin_cos_phi = np.empty((2, n))  # of self._x's rolls (set at reset)
        self._autoreset = np.zeros(n, dtype=bool)
        self._started = False
        self.render_all = bool(render_all)
        self._renderers: dict[int, PVTOLTrackEnv] = {}

    # ------------------------------------------------------------------ conditions
    def env_kwargs(self, i: int) -> dict[str, Any]:
        """Single-env kwargs of sub-env ``i`` (``PVTOLTrackEnv(**vec.env_kwargs(i))``)."""
        if not 0 <= i < self.num_envs:
            raise IndexError(f"sub-env index {i} out of range for {self.num_envs} envs")
        return {**self._shared_kwargs, **{k: v[i] for k, v in self._per_env_kwargs.items()}}

    def sub_env(self, i: int) -> PVTOLTrackEnv:
        """A single env with sub-env ``i``'s conditions (e.g. to build a baseline from)."""
        return PVTOLTrackEnv(**self.env_kwargs(i))

    # ------------------------------------------------------------------ core
    def _reference(self, k: np.ndarray, idx: np.ndarray | None = None) -> tuple[Any, ...]:
        """Reference terms of sub-envs ``idx`` (all when None) at steps ``k``."""
        if self._ref_table is not None:
            return tuple(self._ref_table[:, k])
        params = self.reference_parameters
        if idx is not None:
            params = tuple(p if np.ndim(p) == 0 else p[idx] for p in params)
        with np.errstate(invalid="ignore"):  # inf - inf in the unused branch of a circle
            return reference_terms(k * self.dt, *params, ARRAY_OPS)

    def _observe(
        self, x: np.ndarray, k: np.ndarray, ref: tuple[Any, ...]
    ) -> tuple[np.ndarray, np.ndarray]:
        """Observations of states ``x`` at steps ``k`` and ``(sin, cos)`` of their rolls (2, m),
        kept for the next step's first RK4 stage."""
        sc = np.empty((2, len(k)))
        np.sin(x[:, 4], out=sc[0])
        np.cos(x[:, 4], out=sc[1])
        cols = tracking_observation(
            tuple(x.T), ref, k / self.n_steps, self.max_position_error, ARRAY_OPS,
            (sc[0], sc[1]),
        )
        rows = np.empty((14, len(k)), dtype=np.float32)
        for j, col in enumerate(cols):
            rows[j] = col
        return np.ascontiguousarray(rows.T), sc

    @staticmethod
    def _info(
        n: int, t: np.ndarray, x: np.ndarray, ref: tuple[Any, ...], control: np.ndarray,
        diverged: np.ndarray,
    ) -> dict[str, Any]:
        y_d = np.broadcast_to(ref[0], (n,))
        z_d = np.broadcast_to(ref[3], (n,))
        info: dict[str, Any] = {
            "time": t,
            "state": x.copy(),
            "reference": np.stack((y_d, z_d), axis=1),
            "tracking_error": np.stack((x[:, 0] - y_d, x[:, 2] - z_d), axis=1),
            "control": control,
            "phi": x[:, 4].copy(),
            "diverged": diverged,
        }
        mask = np.ones(n, dtype=bool)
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
        if self._any_random_start:
            x0 = np.array(x0)
            for j, i in enumerate(idx.tolist()):
                if not self._random_start[i]:
                    continue
                c = self._configs[i]
                if self._rngs[i] is None:
                    self._rngs[i] = seeding.np_random(None)[0]
                start, path = draw_episode_start(
                    self._rngs[i], tuple(x0[j]), c.initial_state_noise, c.disturbance,
                    self.n_steps, self.dt,
                )
                x0[j] = start
                if path is not None and self._gust_paths is not None and self._gusty[i]:
                    self._gust_paths[i] = path
        if copy:  # earlier steps returned these arrays
            self._x = self._x.copy(order="K")
            self._obs, self._k = self._obs.copy(), self._k.copy()
        self._x[idx] = x0
        self._k[idx] = 0
        m = len(idx)
        k = np.zeros(m, dtype=np.int64)
        ref = self._reference(k, idx)
        obs, sc = self._observe(x0, k, ref)
        self._obs[idx] = obs
        self._sin_cos_phi[:, idx] = sc
        for i in idx.tolist():
            if i in self._renderers:
                self._renderers[i]._trace = [(self._x[i, 0], self._x[i, 2])]
        control = np.tile(np.asarray(HOVER_CONTROL), (m, 1))
        return obs, self._info(m, np.zeros(m), np.array(x0), ref, control, np.zeros(m, bool))

    def reset(
        self, *, seed: int | Sequence[int | None] | None = None,
        options: dict[str, Any] | None = None,
    ) -> tuple[np.ndarray, dict[str, Any]]:
        """Reset all sub-envs (or ``options["reset_mask"]``); sub-env ``i`` gets ``seed + i``."""
        n = self.num_envs
        super().reset(seed=seed if isinstance(seed, int) else None)
        seeds = sub_env_seeds(seed, n)
        options = dict(options or {})
        masked = reset_indices(options, n, self._started)
        idx = np.arange(n) if masked is None else masked
        x0 = None
        if "initial_state" in options:
            x0 = np.broadcast_to(np.asarray(options["initial_state"], dtype=float), (n, 6))
            for i in idx.tolist():
                c = self._configs[i]
                c._check_start("options['initial_state']", tuple(x0[i]), c.initial_state_noise)
        for i in idx.tolist():
            if seeds[i] is not None or self._rngs[i] is None:
                self._rngs[i] = seeding.np_random(seeds[i])[0]
        obs, info = self._start(idx, x0)
        self._autoreset[idx] = False
        self._started = True
        if masked is None:
            return obs, info
        return self._obs.copy(), self._scatter_info(idx, info)

    def _scatter_info(self, idx: np.ndarray, part: dict[str, Any]) -> dict[str, Any]:
        """Batched info with ``part``'s rows at ``idx`` (other envs masked out)."""
        n = self.num_envs
        info: dict[str, Any] = {}
        mask = np.zeros(n, dtype=bool)
        mask[idx] = True
        for key in _INFO_KEYS:
            v = part[key]
            full = np.zeros((n, *np.shape(v)[1:]), dtype=np.asarray(v).dtype)
            full[idx] = v
            info[key] = full
            info["_" + key] = mask
        return info

    def step(
        self, actions: np.ndarray
    ) -> tuple[np.ndarray, np.ndarray, np.ndarray, np.ndarray, dict[str, Any]]:
        if not self._started:
            raise RuntimeError("call reset() before step()")
        n = self.num_envs
        a = np.asarray(actions, dtype=np.float64)
        if a.shape != (n, 2):
            raise ValueError(f"actions must have shape ({n}, 2), got {a.shape}")
        if not np.isfinite(a).all():
            raise ValueError("actions must be finite")
        if self.autoreset_mode == AutoresetMode.DISABLED and self._autoreset.any():
            raise RuntimeError("autoreset_mode is disabled: reset the finished envs first")
        a = np.clip(a, -1.0, 1.0)
        a1, a2 = a.T
        u = np.stack(control_from_action(a1, a2, self._a_scale, ARRAY_OPS), axis=1)
        k_old = self._k
        d = self._constant_disturbance
        if self._gust_paths is not None:
            rows = np.minimum(k_old, self.n_steps - 1)
            gust = self._gust_paths[np.arange(n), rows]
            d = np.where(self._gusty[:, None], gust, 0.0 if d is None else d)
        with np.errstate(over="ignore", invalid="ignore"):
            # Fortran order: the state columns the batched RK4 works on are contiguous
            x_new = np.asfortranarray(
                rk4_step_batch(self._x, u, self.epsilon, self.dt, self.substeps, d,
                               (self._sin_cos_phi[0], self._sin_cos_phi[1]))
            )
            ok = within_limits(tuple(x_new.T))
        k = k_old + 1
        t = k * self.dt
        ref = self._reference(np.minimum(k, self.n_steps))
        if ok.all():
            x = x_new
            obs, sc = self._observe(x, k, ref)
        else:  # diverged envs keep their last finite state and observation
            x = np.where(ok[:, None], x_new, self._x)
            obs, sc = self._observe(x, k, ref)
            obs = np.where(ok[:, None], obs, self._obs)
        self._sin_cos_phi = sc
        e_y = x[:, 0] - ref[0]
        e_z = x[:, 2] - ref[3]
        terminated = ~ok | is_lost(e_y, e_z, x[:, 4], self.max_position_error, self.max_abs_phi)
        reward = metrics.pvtol_step_reward(e_y, e_z, (a1, a2), self.dt)
        for i in np.flatnonzero(terminated & ~self._autoreset).tolist():
            reward[i] += metrics.pvtol_termination_penalty(
                self.episode_duration - t[i], self.max_position_error
            )
        truncated = ~terminated & (k >= self.n_steps)
        self._x, self._k, self._obs = x, k, obs
        info = self._info(n, t, x, ref, u, ~ok)
        for i, r in self._renderers.items():
            r._trace.append((x[i, 0], x[i, 2]))

        if self.autoreset_mode == AutoresetMode.NEXT_STEP:
            idx = np.flatnonzero(self._autoreset)
            if idx.size:
                _, r_info = self._start(idx, None, copy=False)
                reward[idx] = 0.0
                terminated[idx] = False
                truncated[idx] = False
                for key in _INFO_KEYS:  # fresh arrays of this step
                    info[key][idx] = r_info[key]
            self._autoreset = terminated | truncated
        elif self.autoreset_mode == AutoresetMode.SAME_STEP:
            idx = np.flatnonzero(terminated | truncated)
            if idx.size:
                final_obs = np.full(n, None, dtype=object)
                for i in idx.tolist():
                    final_obs[i] = obs[i].copy()
                info["final_info"] = self._scatter_info(
                    idx, {key: np.asarray(info[key])[idx] for key in _INFO_KEYS}
                )
                info["final_obs"] = final_obs
                info["_final_info"] = info["_final_obs"] = np.isin(np.arange(n), idx)
                _, r_info = self._start(idx, None, copy=False)
                for key in _INFO_KEYS:  # fresh arrays of this step
                    info[key][idx] = r_info[key]
        else:
            self._autoreset = terminated | truncated
        return obs, reward, terminated, truncated, info

    # ------------------------------------------------------------------ rendering
    def render(self) -> tuple[np.ndarray, ...] | None:
        """Frames (``rgb_array``) of the first sub-env, or of all with ``render_all``."""
        if self.render_mode is None:
            gym.logger.warn("render() called without a render_mode; pass render_mode=...")
            return None
        frames = []
        for i in range(self.num_envs if self.render_all else 1):
            r = self._renderers.get(i)
            if r is None:
                r = PVTOLTrackEnv(**self.env_kwargs(i), render_mode="rgb_array")
                r._trace = [(self._x[i, 0], self._x[i, 2])]
                self._renderers[i] = r
            r.state = tuple(self._x[i].tolist())
            r.time = float(self._k[i] * self.dt)
            frames.append(r.render())
        return tuple(frames)

    def close_extras(self, **kwargs: Any) -> None:
        for r in self._renderers.values():
            r.close()
        self._renderers = {}
