"""A realistic plant's configuration (from an env's checked arguments) and its episodes.

:class:`RealisticPlant` holds the checked realistic arguments of an env
(:mod:`~airship_gym.realism.arguments`) in plant steps; :meth:`RealisticPlant.draw` makes
an episode's parameter row (the ``*_range`` draws, the bias, the model-error factors) from
the reset's generator, :meth:`RealisticPlant.start` its state row (the rings filled with the
start state and the trim command). Draws happen only for the arguments that are set, after
the env's own draws, so the default plant consumes nothing and stays bitwise the ideal one.
"""

from __future__ import annotations

import math
from collections.abc import Mapping, Sequence
from dataclasses import dataclass
from functools import cached_property
from typing import Any

import numpy as np

from airship_gym.jit import python_function
from airship_gym.realism import layout as L
from airship_gym.validation import multiple_of

_parameter_offsets = python_function(L.parameter_offsets)
_state_offsets = python_function(L.state_offsets)

NO_NOISE = np.empty(0)
"""The standard normals of a step without sensor noise."""


def delay_steps(name: str, seconds: float, dt: float) -> int:
    """Plant steps of a delay that must be 0 or a multiple of ``dt`` (``ValueError`` naming
    ``name`` otherwise)."""
    return 0 if seconds == 0.0 else multiple_of(name, seconds, dt, "dt")


@dataclass(frozen=True)
class RealisticPlant:
    """The realistic-plant arguments of an env, per plant step ``dt``."""

    n_channels: int
    n_inputs: int
    n_parameters: int
    dt: float
    noise: tuple[float, ...]
    bias: tuple[float, ...]
    noise_range: tuple[float, float] | None
    sensor_delay: int
    sensor_delay_range: tuple[float, float] | None
    """In seconds (drawn, then rounded down to a plant step)."""
    sensor_period: int
    time_constant: tuple[float, ...]
    time_constant_range: tuple[float, float] | None
    rate_limit: tuple[float, ...]
    actuator_delay: int
    actuator_delay_range: tuple[float, float] | None
    model_error: float
    model_error_range: tuple[float, float] | None

    @classmethod
    def from_arguments(cls, a: Mapping[str, Any], dt: float, n_channels: int, n_inputs: int,
                       n_parameters: int) -> RealisticPlant:
        """From an env's checked arguments ``a`` (the rows of
        :func:`~airship_gym.realism.arguments.realism_arguments`)."""
        zeros_n, zeros_m = (0.0,) * n_channels, (0.0,) * n_inputs
        return cls(
            n_channels, n_inputs, n_parameters, dt,
            a["sensor_noise"] or zeros_n, a["sensor_bias"] or zeros_n, a["sensor_noise_range"],
            delay_steps("sensor_delay", a["sensor_delay"], dt), a["sensor_delay_range"],
            1 if a["sensor_period"] is None else multiple_of(
                "sensor_period", a["sensor_period"], dt, "dt"),
            a["actuator_time_constant"] or zeros_m, a["actuator_time_constant_range"],
            a["actuator_rate_limit"] or (math.inf,) * n_inputs,
            delay_steps("actuator_delay", a["actuator_delay"], dt), a["actuator_delay_range"],
            a["model_error"], a["model_error_range"])

    # ------------------------------------------------------------------ what is on
    # (computed once: the arguments are frozen, and an env's reset asks)
    @cached_property
    def noisy(self) -> bool:
        """White noise on some channel (a step draws standard normals)."""
        return any(self.noise)

    @cached_property
    def sensing(self) -> bool:
        return (self.noisy or any(self.bias) or self.sensor_delay > 0 or self.sensor_period > 1
                or self.sensor_delay_range is not None)

    @cached_property
    def actuating(self) -> bool:
        """The actuator chain runs (an effectiveness error alone also switches it on, per
        episode: :meth:`draw`)."""
        return (any(self.time_constant) or any(math.isfinite(r) for r in self.rate_limit)
                or self.actuator_delay > 0 or self.actuator_delay_range is not None)

    @cached_property
    def model_errors(self) -> bool:
        return self.model_error > 0.0 or self.model_error_range is not None

    @cached_property
    def active(self) -> bool:
        return self.sensing or self.actuating or self.model_errors

    # ------------------------------------------------------------------ sizes
    def _longest(self, steps: int, seconds: tuple[float, float] | None) -> int:
        return max(steps, 0 if seconds is None else math.floor(seconds[1] / self.dt + 1e-9))

    @property
    def sensor_ring(self) -> int:
        return self._longest(self.sensor_delay, self.sensor_delay_range) + self.sensor_period

    @property
    def actuator_ring(self) -> int:
        return self._longest(self.actuator_delay, self.actuator_delay_range) + 1

    @property
    def parameter_size(self) -> int:
        return _parameter_offsets(self.n_channels, self.n_inputs)[-1]

    @property
    def state_size(self) -> int:
        return _state_offsets(self.n_channels, self.n_inputs, self.sensor_ring,
                              self.actuator_ring)[-1]

    # ------------------------------------------------------------------ episodes
    def nominal(self) -> tuple[np.ndarray, np.ndarray]:
        """The parameter row without draws (ranges at their low ends, no bias) and unit
        model factors: what :meth:`draw` gives when nothing is drawn."""
        return self._row(1.0, (0.0,) * self.n_channels, self.sensor_delay,
                         1.0, self.actuator_delay), np.ones(self.n_parameters)

    def draw(self, rng: np.random.Generator) -> tuple[np.ndarray, np.ndarray]:
        """An episode's parameter row and model factors ``1 + e U(-1, 1)`` (one per uncertain
        parameter), drawn from ``rng`` in a fixed order, each only when its argument is set:
        noise factor, bias, sensor delay, time-constant factor, actuator delay, model-error
        half-width, model factors."""
        if not self.active:
            return self.nominal()
        noise_factor = 1.0 if self.noise_range is None else float(rng.uniform(*self.noise_range))
        bias = (tuple((noise_factor * np.asarray(self.bias) * rng.standard_normal(
            self.n_channels)).tolist()) if any(self.bias) else (0.0,) * self.n_channels)
        sensor_delay = self._draw_delay(rng, self.sensor_delay, self.sensor_delay_range)
        tau_factor = (1.0 if self.time_constant_range is None
                      else float(rng.uniform(*self.time_constant_range)))
        actuator_delay = self._draw_delay(rng, self.actuator_delay, self.actuator_delay_range)
        half_width = (self.model_error if self.model_error_range is None
                      else float(rng.uniform(*self.model_error_range)))
        factors = np.ones(self.n_parameters)
        if self.model_errors:
            factors = 1.0 + half_width * rng.uniform(-1.0, 1.0, self.n_parameters)
        row = self._row(noise_factor, bias, sensor_delay, tau_factor, actuator_delay)
        row[L.SENSING] = float(self.sensing)
        return row, factors

    def _draw_delay(self, rng: np.random.Generator, steps: int,
                    seconds: tuple[float, float] | None) -> int:
        if seconds is None:
            return steps
        return math.floor(float(rng.uniform(*seconds)) / self.dt + 1e-9)

    def _row(self, noise_factor: float, bias: Sequence[float], sensor_delay: int,
             tau_factor: float, actuator_delay: int) -> np.ndarray:
        n, m = self.n_channels, self.n_inputs
        std, bias_at, alpha, mean, max_step, gain, size = _parameter_offsets(n, m)
        row = np.zeros(size)
        row[L.SENSING], row[L.ACTUATION] = float(self.sensing), float(self.actuating)
        row[L.SENSOR_DELAY], row[L.SENSOR_PERIOD] = sensor_delay, self.sensor_period
        row[L.ACTUATOR_DELAY], row[L.CHANNELS], row[L.INPUTS] = actuator_delay, n, m
        row[L.SENSOR_RING], row[L.ACTUATOR_RING] = self.sensor_ring, self.actuator_ring
        row[std:std + n] = noise_factor * np.asarray(self.noise)
        row[bias_at:bias_at + n] = bias
        for i, tau in enumerate(self.time_constant):
            tau *= tau_factor
            a = 1.0 if tau == 0.0 else -math.expm1(-self.dt / tau)
            row[alpha + i] = a
            row[mean + i] = 1.0 if tau == 0.0 else _mean_factor(tau, self.dt, a)
            row[max_step + i] = self.rate_limit[i] * self.dt
            row[gain + i] = 1.0
        return row

    @staticmethod
    def set_input_gains(row: np.ndarray, gains: Sequence[float]) -> None:
        """Effectiveness errors of the inputs (the plant applies ``gain * u``): written into
        the parameter row; a gain other than 1 switches the actuator chain on."""
        n, m = int(row[L.CHANNELS]), int(row[L.INPUTS])
        gain = _parameter_offsets(n, m)[5]
        row[gain:gain + m] = gains
        if any(g != 1.0 for g in gains):
            row[L.ACTUATION] = 1.0

    def start(self, row: np.ndarray, state: Sequence[float], command: Sequence[float]
              ) -> np.ndarray:
        """An episode's state row: the true-state ring filled with the start ``state``, the
        command ring and the actuator outputs with the trim ``command``, no sample yet."""
        n, m = self.n_channels, self.n_inputs
        output, measurement, commands, states, size = _state_offsets(
            n, m, int(row[L.SENSOR_RING]), int(row[L.ACTUATOR_RING]))
        rs = np.empty(size)
        rs[0] = math.nan
        rs[output:output + m] = command
        rs[measurement:measurement + n] = state
        rs[commands:states] = np.tile(np.asarray(command, dtype=float), int(row[L.ACTUATOR_RING]))
        rs[states:] = np.tile(np.asarray(state, dtype=float), int(row[L.SENSOR_RING]))
        return rs


def _mean_factor(tau: float, dt: float, alpha: float) -> float:
    """Mean over a plant step of the lag's output change, per unit of its change over the
    step: ``(1 - (tau / dt) alpha) / alpha`` with ``alpha = 1 - exp(-dt / tau)``."""
    return (1.0 - tau / dt * alpha) / alpha


def ideal_rows(m: int) -> tuple[np.ndarray, np.ndarray, np.ndarray]:
    """Parameter, state and noise rows of ``m`` ideal plants (sensors and actuators off):
    what a task function that takes realistic-plant rows gets to observe a state exactly."""
    return np.zeros((m, L.HEADER)), np.zeros((m, 1)), np.empty((m, 0))


def vector_rows(plant: RealisticPlant, n: int, channels: Sequence[float],
                inputs: Sequence[float]) -> tuple[np.ndarray, np.ndarray, np.ndarray]:
    """A vector env's realistic-plant rows of ``n`` sub-envs: parameter rows (the nominal
    plant's), state rows (its start at the true ``channels`` and ``inputs``) and the noise of
    no measurement, (n, 0). The ideal plant keeps one row of each that every sub-env shares
    (:func:`~airship_gym.realism.kernels.plant_row`; nothing writes them)."""
    row = plant.nominal()[0]
    m = n if plant.active else 1
    return (np.tile(row, (m, 1)), np.tile(plant.start(row, channels, inputs), (m, 1)),
            np.empty((m, 0)))


def rows_of(rows: np.ndarray, idx: np.ndarray) -> np.ndarray:
    """``rows[idx]`` of a vector env's plant rows (:func:`vector_rows`), or the shared row
    itself."""
    return rows if rows.shape[0] == 1 else rows[idx]


def store_rows(rows: np.ndarray, idx: np.ndarray, values: np.ndarray) -> None:
    """``rows[idx] = values`` unless ``values`` are :func:`rows_of`'s ``rows`` themselves."""
    if values is not rows:
        rows[idx] = values
