"""Residual RL: the agent learns a bounded correction on top of an analytic baseline.

:class:`ResidualActionWrapper` executes ``clip(base + scale * clip(agent, -1, 1), -1, 1)``
where ``base`` is the baseline's ``predict`` on the observation the agent saw, with the
baseline's own controller state and clock (started at every reset from the reset's ``info``,
:meth:`~airship_gym.policy.AnalyticPolicy.start_state`, so episodes that start at a random
time are served). ``penalty`` (training only)
subtracts ``penalty * dt * ||clip(agent, -1, 1)||^2`` from each step's reward, so a correction
is paid for and stays near zero where the baseline already does well. ``gate`` (a
:class:`~airship_gym.models.ResidualGate` setting) scales the correction by the observed
tracking error, so it vanishes where the baseline tracks. ``units`` (PVTOL) fixes what the
agent's +-1 means physically, ``+-units`` of each input whatever the episode's bounds (an
env with ``bounds_scale_range`` redraws them every reset; without ``units`` the correction
is a share of the episode's own range). The same formula,
:func:`airship_gym.models.residual_action`, rebuilds the policy at evaluation time, so a saved
residual model scores on the raw env exactly as it trained.
"""

from __future__ import annotations

from typing import Any

import gymnasium as gym
import numpy as np

from airship_gym.models import ResidualGate, residual_action, residual_unit_gain


class ResidualActionWrapper(gym.Wrapper):
    """Adds the agent's scaled action to baseline ``name``'s action (same observation).

    Observation space is unchanged; the action space is the env's normalized [-1, 1] box,
    read as a correction of at most ``scale`` per channel.
    """

    def __init__(
        self, env: gym.Env, baseline: str, scale: float = 0.2, penalty: float = 0.0,
        gate: dict[str, Any] | None = None, units: Any = None, **options: Any,
    ) -> None:
        super().__init__(env)
        from baselines import make_baseline

        if not scale > 0:
            raise ValueError(f"residual_scale must be > 0, got {scale}")
        if not penalty >= 0:
            raise ValueError(f"residual_penalty must be >= 0, got {penalty}")
        self.penalty = float(penalty)
        self._dt = float(env.unwrapped.dt)
        self.baseline_name = baseline
        self.scale = float(scale)
        self.baseline = make_baseline(baseline, env, **options)
        self.gate = ResidualGate.from_settings(gate)
        self.units = None if units is None else [float(u) for u in units]
        if self.units is not None and not all(0.0 < u < 1e6 for u in self.units):
            raise ValueError(f"residual_units must be positive input ranges, got {units!r}")
        residual_unit_gain(self.units, env)  # a clear error for an env without an action map
        self._scale: Any = self.scale
        self.residual_settings = {"baseline": baseline, "scale": self.scale,
                                  "options": dict(options), "gate": gate}
        if self.units is not None:
            self.residual_settings["units"] = self.units
        """What an evaluator needs to rebuild the policy (as :mod:`airship_gym.models` does)."""
        self._obs: np.ndarray | None = None
        self._state: Any = None
        self._start = True

    def reset(self, **kwargs: Any) -> tuple[np.ndarray, dict[str, Any]]:
        obs, info = self.env.reset(**kwargs)
        sync = getattr(self.baseline, "sync_actuators", None)
        if sync is not None:  # the episode's input bounds (bounds_scale_range draws them)
            sync(self.env)
        self._scale = self.scale * residual_unit_gain(self.units, self.env)
        # the baseline's clock starts where the episode does (a random start time: info)
        self._obs, self._state, self._start = obs, self.baseline.start_state(info), False
        return obs, info

    def base_action(self) -> np.ndarray:
        """The baseline's action for the current observation (advances its state)."""
        if self._obs is None:
            raise RuntimeError("call reset() before step()")
        action, self._state = self.baseline.predict(
            self._obs, self._state, np.array([self._start]), True
        )
        self._start = False
        return np.asarray(action, dtype=np.float32)

    def step(self, action: np.ndarray):
        gate = 1.0 if self.gate is None else self.gate.factor(self._obs)
        combined = residual_action(self.base_action(), action, self._scale, gate)
        obs, reward, terminated, truncated, info = self.env.step(combined)
        if self.penalty:
            a = np.clip(np.asarray(action, dtype=np.float64), -1.0, 1.0)
            reward = float(reward) - self.penalty * self._dt * float(a @ a)
        self._obs = obs
        return obs, reward, terminated, truncated, info
