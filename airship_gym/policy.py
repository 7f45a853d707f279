"""The policy interface shared by analytic baselines and learned (SB3) models.

Anything with ``predict(obs, state=None, episode_start=None, deterministic=True)`` returning
``(action, state)`` -- the signature of ``stable_baselines3.common.base_class.BaseAlgorithm
.predict`` -- is a :class:`Policy`. Baselines subclass :class:`AnalyticPolicy`, which handles
single vs batched observations and per-episode controller state, so one evaluator scores
both kinds.
"""

from __future__ import annotations

from typing import Any, Protocol, runtime_checkable

import numpy as np


@runtime_checkable
class Policy(Protocol):
    """SB3-compatible policy: maps observations (and recurrent state) to actions."""

    def predict(
        self,
        observation: np.ndarray,
        state: Any = None,
        episode_start: np.ndarray | None = None,
        deterministic: bool = True,
    ) -> tuple[np.ndarray, Any]: ...


class AnalyticPolicy:
    """Base class of the analytic baselines.

    Subclasses implement :meth:`initial_state` (the controller's internal state at an
    episode start, e.g. an SSC filter state) and :meth:`act` (one observation and state in,
    one normalized action and the next state out). ``predict`` accepts one observation of
    shape ``obs_shape`` or a batch ``(n, *obs_shape)``; for a batch ``state`` is a list of
    per-env controller states. ``episode_start[i]`` (as SB3 passes it) resets env ``i``'s
    controller state; ``state=None`` starts fresh.
    """

    obs_shape: tuple[int, ...] = ()

    def initial_state(self) -> Any:
        """Controller state at an episode start (``None`` for a static feedback law)."""
        return None

    def act(self, observation: np.ndarray, state: Any) -> tuple[np.ndarray, Any]:
        """One step of the control law: normalized action in [-1, 1] and next state."""
        raise NotImplementedError

    def predict(
        self,
        observation: np.ndarray,
        state: Any = None,
        episode_start: np.ndarray | None = None,
        deterministic: bool = True,
    ) -> tuple[np.ndarray, Any]:
        obs = np.asarray(observation, dtype=np.float64)
        batched = obs.ndim == len(self.obs_shape) + 1
        if not batched:
            if episode_start is not None and bool(np.ravel(episode_start)[0]):
                state = None
            st = self.initial_state() if state is None else state
            action, st = self.act(obs, st)
            return np.asarray(action, dtype=np.float32), st
        n = obs.shape[0]
        states = list(state) if state is not None else [None] * n
        if len(states) != n:
            raise ValueError(f"state holds {len(states)} entries for a batch of {n}")
        starts = np.zeros(n, dtype=bool) if episode_start is None else np.asarray(episode_start)
        actions = []
        for i in range(n):
            st = self.initial_state() if (states[i] is None or starts[i]) else states[i]
            a, states[i] = self.act(obs[i], st)
            actions.append(a)
        return np.asarray(actions, dtype=np.float32), states
