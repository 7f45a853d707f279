"""Simulated sensors and an estimator-in-the-loop episode, until the envs measure themselves.

:class:`SimulatedSensors` turns the true states of a control loop into a design's measurement
vectors: white Gaussian noise of the design's stds (optionally a per-episode bias, drawn at
:meth:`~SimulatedSensors.start`), a delay of ``delay`` control steps (the delay line holds the
start's measurement at first) and one measurement every ``period`` control steps (NaN
otherwise: no measurement arrived). Every draw comes from its own ``numpy.random.Generator``.

:func:`run_episode` flies one episode of an env under an :class:`~baselines.estimation.
policy.EstimatedPolicy` fed by such sensors, and returns the true states, the estimates and
the measurements of every control step (the tests' and the figures' runs).
"""

from __future__ import annotations

from collections import deque
from dataclasses import dataclass
from typing import Any

import numpy as np

from baselines.estimation.design import EstimatorDesign


class SimulatedSensors:
    """The measurements of ``design``'s channels (module docstring); ``delay`` and
    ``period`` in control steps, ``bias_std`` per channel (0: none) or one number,
    ``noise=False``: the channels' exact values (plus the bias)."""

    def __init__(
        self,
        design: EstimatorDesign,
        rng: np.random.Generator,
        delay: int = 0,
        period: int = 1,
        bias_std: float | np.ndarray = 0.0,
        noise: bool = True,
    ) -> None:
        if delay < 0 or period < 1:
            raise ValueError(f"delay must be >= 0 and period >= 1, got {delay}, {period}")
        self.design, self.rng, self.noise = design, rng, bool(noise)
        self.delay, self.period = int(delay), int(period)
        self.bias_std = np.broadcast_to(np.asarray(bias_std, dtype=float),
                                        (len(design.sensors.channels),))  # fmt: skip
        self.bias = np.zeros_like(self.bias_std)
        self._line: deque[np.ndarray] = deque()
        self._step = 0

    def start(self, x0: np.ndarray) -> np.ndarray:
        """The measurement of an episode's start state ``x0`` (draws the episode's bias)."""
        self.bias = self.bias_std * self.rng.standard_normal(len(self.bias_std))
        z = self._measure(x0)
        self._line = deque([z] * (self.delay + 1), maxlen=self.delay + 1)
        self._step = 0
        return z

    def after_step(self, x: np.ndarray) -> np.ndarray:
        """The measurement vector after a control step that reached the true state ``x``
        (NaN when none arrives)."""
        self._line.append(self._measure(x))
        self._step += 1
        if self._step % self.period:
            return np.full(len(self.bias), np.nan)
        return self._line[0]

    def _measure(self, x: np.ndarray) -> np.ndarray:
        return self.design.measure(x, self.rng if self.noise else None) + self.bias


@dataclass
class EstimatedEpisode:
    """One episode's control steps: ``states`` / ``estimates`` (steps + 1, n) and
    ``measurements`` (steps + 1, m; NaN rows: none arrived)."""

    states: np.ndarray
    estimates: np.ndarray
    measurements: np.ndarray
    terminated: bool
    model: Any
    """The design's model (its error-state coordinates)."""

    def error(self, start: int = 0) -> np.ndarray:
        """Estimate minus true state from control step ``start`` on (error-state
        coordinates of the design's model)."""
        from baselines.estimation.kalman import model_local

        pairs = zip(self.estimates[start:], self.states[start:], strict=True)
        return np.array([model_local(e, s, self.model) for e, s in pairs])


def run_episode(
    env: Any,
    policy: Any,
    sensors: SimulatedSensors,
    steps: int,
    seed: int = 0,
    prior: np.ndarray | None = None,
) -> EstimatedEpisode:
    """``steps`` control steps of ``env`` (reset with ``seed``) under ``policy`` (an
    :class:`~baselines.estimation.policy.EstimatedPolicy`) fed by ``sensors``; ``prior``
    overrides the filter's start estimate (e.g. a wrong one)."""
    _, info = env.reset(seed=seed)
    u = env.unwrapped
    state = policy.start_state(info)
    if prior is not None:
        state = state._replace(filter=policy.design.make_filter(prior))
    x = np.array(u.state, dtype=float)
    states, estimates, measurements = [x], [], [sensors.start(x)]
    terminated = False
    for _ in range(steps):
        action, state = policy.predict(measurements[-1], state)
        estimates.append(state.filter.estimate.copy())
        _, _, terminated, truncated, _ = env.step(action)
        states.append(np.array(u.state, dtype=float))
        measurements.append(sensors.after_step(states[-1]))
        if terminated or truncated:
            break
    last = policy.estimate(measurements[-1], state)
    estimates.append(last.copy())
    return EstimatedEpisode(np.array(states), np.array(estimates), np.array(measurements),
                            bool(terminated), policy.design.model)  # fmt: skip
