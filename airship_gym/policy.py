"""The policy interface shared by analytic baselines and learned (SB3) models.

Anything with ``predict(obs, state=None, episode_start=None, deterministic=True)`` returning
``(action, state)`` -- the signature of ``stable_baselines3.common.base_class.BaseAlgorithm
.predict`` -- is a :class:`Policy`. Baselines subclass :class:`AnalyticPolicy`, which handles
single vs batched observations and per-episode controller state, so one evaluator scores
both kinds.
"""

from __future__ import annotations

from typing import Any, NamedTuple, Protocol, runtime_checkable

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


class EpisodeState(NamedTuple):
    """What :class:`AnalyticPolicy` carries between steps for one env."""

    step: int
    """Control steps taken since the episode start (the baselines' own clock)."""
    controller: Any
    """The controller's internal state (``None`` for a static feedback law)."""


class AnalyticPolicy:
    """Base class of the analytic baselines.

    Subclasses implement :meth:`initial_state` (the controller's internal state at an
    episode start, e.g. an SSC filter state) and :meth:`act` (one observation, controller
    state and step count in, one normalized action and the next controller state out).
    ``predict`` accepts one observation of shape ``obs_shape`` or a batch
    ``(n, *obs_shape)``; for a batch ``state`` is a list of per-env states.

    **The baselines' clock.** A baseline counts its own control steps from the episode start
    (:class:`EpisodeState`), so it needs no time in the observation: ``episode_start[i]`` (as
    SB3 passes it) or ``state=None`` starts env ``i`` at step 0, which is where every
    episode of the evaluation suites starts. An episode that starts later (training starts
    at a random time) begins from :meth:`start_state` of the reset's ``info``, as the
    residual wrapper does.
    """

    obs_shape: tuple[int, ...] = ()

    def initial_state(self) -> Any:
        """Controller state at an episode start (``None`` for a static feedback law)."""
        return None

    def act(self, observation: np.ndarray, state: Any, step: int) -> tuple[np.ndarray, Any]:
        """One step of the control law at control step ``step`` of the episode: normalized
        action in [-1, 1] and next controller state."""
        raise NotImplementedError

    def start_step(self, info: dict[str, Any]) -> int:
        """The control step an episode starts at, from its reset ``info`` (0 here; envs
        whose episodes may start later override it)."""
        return 0

    def start_state(self, info: dict[str, Any] | None = None) -> EpisodeState:
        """The state of an episode start; ``info`` is the reset's info (None: step 0)."""
        step = 0 if info is None else int(self.start_step(info))
        return EpisodeState(step, self.initial_state())

    def _advance(self, observation: np.ndarray, state: Any) -> tuple[np.ndarray, EpisodeState]:
        if state is None:
            state = self.start_state()
        elif not isinstance(state, EpisodeState):
            raise TypeError(
                f"state must be None or the EpisodeState this policy returned, got {state!r}")
        action, controller = self.act(observation, state.controller, state.step)
        return np.asarray(action), EpisodeState(state.step + 1, controller)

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
            action, st = self._advance(obs, state)
            return np.asarray(action, dtype=np.float32), st
        n = obs.shape[0]
        states = list(state) if state is not None else [None] * n
        if len(states) != n:
            raise ValueError(f"state holds {len(states)} entries for a batch of {n}")
        starts = np.zeros(n, dtype=bool) if episode_start is None else np.asarray(episode_start)
        actions = []
        for i in range(n):
            a, states[i] = self._advance(obs[i], None if starts[i] else states[i])
            actions.append(a)
        return np.asarray(actions, dtype=np.float32), states
