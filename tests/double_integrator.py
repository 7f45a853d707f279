"""A test-only env: the double integrator ``x'' = u``, brought in as a new env would be.

One file holds its task (a frozen parameter record and compiled scalar rules), its env, its
native vector env and its registry record; ``tests/test_registered_envs.py`` runs it through
the same checks as the package's envs. It proves the layering: a new env is a task, an env
over the shared scaffolding and one :class:`~airship_gym.registry.EnvRecord`.
"""

from __future__ import annotations

from typing import Any, NamedTuple

import gymnasium as gym
import numpy as np
from gymnasium import spaces

from airship_gym.envs.batched_vector import BatchedVectorEnv
from airship_gym.jit import jit
from airship_gym.registry import EnvRecord, register_env

ENV_ID = "airship_gym_test/DoubleIntegrator-v0"


# ------------------------------------------------------------------------------ the task
class DoubleIntegratorTask(NamedTuple):
    max_force: float
    dt: float
    n_steps: int
    max_position: float


@jit(inline=True)
def step_row(x: float, v: float, a: float, step: int,
             p: DoubleIntegratorTask) -> tuple[float, float, float, bool, bool]:
    """One step: exact zero-order-hold update, reward, loss, truncation."""
    a = min(max(a, -1.0), 1.0)
    u = a * p.max_force
    x = x + p.dt * v + 0.5 * p.dt * p.dt * u
    v = v + p.dt * u
    reward = -p.dt * (x * x + 0.1 * v * v + 0.01 * a * a)
    lost = abs(x) > p.max_position
    return x, v, reward, lost, not lost and step >= p.n_steps


@jit
def advance_rows(state: np.ndarray, k: np.ndarray, a: np.ndarray, p: DoubleIntegratorTask,
                 restart: np.ndarray, starts: np.ndarray, state_out: np.ndarray,
                 k_out: np.ndarray, reward: np.ndarray, terminated: np.ndarray,
                 truncated: np.ndarray) -> None:
    """:func:`step_row` of every row (next-step autoresets from ``starts``)."""
    for i in range(state.shape[0]):
        if restart[i]:
            state_out[i, 0], state_out[i, 1] = starts[i, 0], starts[i, 1]
            k_out[i] = 0
            reward[i] = 0.0
            terminated[i] = truncated[i] = False
            continue
        k_out[i] = k[i] + 1
        state_out[i, 0], state_out[i, 1], reward[i], terminated[i], truncated[i] = step_row(
            state[i, 0], state[i, 1], a[i, 0], k_out[i], p)


# ------------------------------------------------------------------------------ the envs
class DoubleIntegratorEnv(gym.Env):
    """Drive ``x'' = u`` to the origin; observation ``(x, v)``, action ``u / max_force``."""

    metadata = {"render_modes": []}  # noqa: RUF012

    def __init__(self, max_force: float = 1.0, dt: float = 0.05, episode_steps: int = 200,
                 initial_spread: float = 1.0, render_mode: str | None = None) -> None:
        self.task = DoubleIntegratorTask(float(max_force), float(dt), int(episode_steps), 10.0)
        self.initial_spread = float(initial_spread)
        self.render_mode = render_mode
        self.action_space = spaces.Box(-1.0, 1.0, (1,), np.float32)
        self.observation_space = spaces.Box(-20.0, 20.0, (2,), np.float32)
        self.state = (0.0, 0.0)
        self._step = 0

    def reset(self, *, seed: int | None = None,
              options: dict[str, Any] | None = None) -> tuple[np.ndarray, dict]:
        super().reset(seed=seed)
        x0 = self.np_random.uniform(-self.initial_spread, self.initial_spread)
        self.state, self._step = (float(x0), 0.0), 0
        return np.array(self.state, np.float32), {}

    def step(self, action: np.ndarray) -> tuple[np.ndarray, float, bool, bool, dict]:
        self._step += 1
        x, v, reward, lost, done = step_row(*self.state, float(np.asarray(action)[0]),
                                            self._step, self.task)
        self.state = (x, v)
        obs = np.clip(np.array(self.state), -20.0, 20.0).astype(np.float32)
        return obs, float(reward), bool(lost), bool(done), {}


class DoubleIntegratorVectorEnv(BatchedVectorEnv):
    """``num_envs`` double integrators in one compiled pass (:func:`advance_rows`)."""

    metadata = {"render_modes": [], "autoreset_mode": gym.vector.AutoresetMode.NEXT_STEP}  # noqa: RUF012
    single_env_class = DoubleIntegratorEnv
    per_env_options = {}  # noqa: RUF012
    _info_keys = ()
    _trace_attr = "_trace"

    def _build(self) -> None:
        self._template = DoubleIntegratorEnv(**self._shared_kwargs)
        self.single_action_space = self._template.action_space
        self.single_observation_space = self._template.observation_space
        self.action_space = gym.vector.utils.batch_space(self.single_action_space, self.num_envs)
        self.observation_space = gym.vector.utils.batch_space(self.single_observation_space,
                                                              self.num_envs)
        self._x = np.zeros((self.num_envs, 2))
        self._k = np.zeros(self.num_envs, dtype=np.int64)
        self._obs = np.zeros((self.num_envs, 2), np.float32)
        self._starts = np.zeros((self.num_envs, 2))

    def _draw_starts(self, idx: np.ndarray) -> None:
        spread = self._template.initial_spread
        for i in idx.tolist():
            self._starts[i] = (self._rngs[i].uniform(-spread, spread), 0.0)

    def _reset_states(self, options: dict[str, Any], idx: np.ndarray) -> None:
        return None

    def _start(self, idx: np.ndarray, states: Any, copy: bool = True) -> tuple[np.ndarray, dict]:
        self._draw_starts(idx)
        self._x, self._k = self._x.copy(), self._k.copy()
        self._x[idx], self._k[idx] = self._starts[idx], 0
        self._obs = self._x.astype(np.float32)
        return self._obs[idx], {}

    def _advance(self, a: np.ndarray) -> tuple[np.ndarray, np.ndarray, np.ndarray,
                                                np.ndarray, dict]:
        n = self.num_envs
        restart = self._autoreset.copy()
        self._draw_starts(np.flatnonzero(restart))
        x, k = np.empty((n, 2)), np.empty(n, dtype=np.int64)
        reward, terminated, truncated = np.empty(n), np.empty(n, bool), np.empty(n, bool)
        advance_rows(self._x, self._k, a, self._template.task, restart, self._starts, x, k,
                     reward, terminated, truncated)
        self._x, self._k = x, k
        self._obs = np.clip(x, -20.0, 20.0).astype(np.float32)
        return self._obs, reward, terminated, truncated, {}


register_env(EnvRecord(
    id=ENV_ID,
    entry_point="double_integrator:DoubleIntegratorEnv",
    vector_entry_point="double_integrator:DoubleIntegratorVectorEnv",
))
