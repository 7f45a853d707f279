"""An estimator's configuration: which channels are measured and how well, the process noise,
the prior and the delays (:class:`EstimatorDesign`, which builds a filter per episode).

The measurement vector of a design is the values of its measured channels, in the order of
``Sensors.channels`` (names of the model's channel catalogue, e.g.
:data:`baselines.estimation.pvtol.CHANNELS`), each with independent white Gaussian noise of
its std. :meth:`Sensors.measure` simulates it from a true state (the sensors the coming
realistic envs model; the tests use it).
"""

from __future__ import annotations

from collections.abc import Mapping, Sequence
from dataclasses import dataclass, field
from typing import Any

import numpy as np

from baselines.estimation.kalman import ExtendedKalmanFilter, model_channels


@dataclass(frozen=True)
class Sensors:
    """Measured channels ``channels`` of a model's ``catalogue`` with noise stds ``std``
    (one each, > 0) and the catalogue's angle channels ``angles`` (their innovations are
    wrapped)."""

    catalogue: tuple[str, ...]
    channels: tuple[str, ...]
    std: tuple[float, ...]
    angles: tuple[str, ...] = ()

    def __post_init__(self) -> None:
        unknown = [c for c in self.channels if c not in self.catalogue]
        if unknown:
            raise ValueError(f"unknown channels {unknown}: the catalogue is {self.catalogue}")
        if len(set(self.channels)) != len(self.channels) or not self.channels:
            raise ValueError(f"channels must be distinct and not empty, got {self.channels}")
        std = tuple(float(s) for s in self.std)
        if len(std) != len(self.channels) or not all(np.isfinite(s) and s > 0 for s in std):
            raise ValueError(
                f"std must be one finite number > 0 per channel "
                f"({len(self.channels)}), got {self.std}"
            )
        object.__setattr__(self, "std", std)

    @classmethod
    def of(
        cls,
        catalogue: Sequence[str],
        channels: Sequence[str],
        std: dict[str, float] | Sequence[float],
        defaults: dict[str, float],
        angles: Sequence[str] = (),
    ) -> Sensors:
        """Sensors of ``channels`` with ``std`` per channel (a sequence, or a dict
        overriding ``defaults`` by name)."""
        channels = tuple(channels)
        if isinstance(std, dict):
            unknown = sorted(set(std) - set(channels))
            if unknown:
                raise ValueError(f"std names channels not measured: {unknown}")
            std = [std.get(c, defaults.get(c, np.nan)) for c in channels]
        return cls(tuple(catalogue), channels, tuple(std), tuple(angles))

    @property
    def idx(self) -> np.ndarray:
        """Catalogue index of each measured channel."""
        return np.array([self.catalogue.index(c) for c in self.channels], dtype=np.int64)

    @property
    def variance(self) -> np.ndarray:
        return np.square(np.array(self.std))

    @property
    def angle(self) -> np.ndarray:
        return np.array([c in self.angles for c in self.channels], dtype=bool)

    def measure(
        self, model: Any, x: np.ndarray, rng: np.random.Generator | None = None
    ) -> np.ndarray:
        """The measurement vector of state ``x``: its channels plus white noise drawn from
        ``rng`` (None: noise-free)."""
        z = model_channels(np.asarray(x, dtype=float), model)[self.idx]
        if rng is not None:
            z = z + np.array(self.std) * rng.standard_normal(len(z))
        return z


def white_noise_covariance(
    n: int,
    dt: float,
    pairs: Sequence[tuple[int, int, float]] = (),
    singles: Sequence[tuple[int, float]] = (),
) -> np.ndarray:
    """Q over one plant step ``dt`` of continuous white noise: each ``(i, j, q)`` of
    ``pairs`` a white acceleration of spectral density ``q`` on the position ``i`` / rate
    ``j`` pair (``q [dt^3/3, dt^2/2; dt^2/2, dt]``), each ``(i, q)`` of ``singles`` a random
    walk of density ``q`` on component ``i`` (``q dt``)."""
    Q = np.zeros((n, n))
    for i, j, q in pairs:
        Q[i, i] += q * dt**3 / 3.0
        Q[i, j] += q * dt**2 / 2.0
        Q[j, i] += q * dt**2 / 2.0
        Q[j, j] += q * dt
    for i, q in singles:
        Q[i, i] += q * dt
    return Q


@dataclass(frozen=True)
class EstimatorDesign:
    """A filter's whole configuration; :meth:`make_filter` builds one per episode.

    ``model`` (the nominal model record), ``sensors``, ``process_noise`` (Q per plant step,
    error-state coordinates), ``prior`` (the nominal start state) and ``prior_std`` (its
    error-state std, diagonal P0), ``delay`` / ``input_delay`` (plant steps),
    ``initial_input`` (the model input the plant holds before the first command),
    ``input_of`` (an env's physical control -> the model input; None: the same vector).
    """

    model: Any
    sensors: Sensors
    process_noise: np.ndarray
    prior: np.ndarray
    prior_std: np.ndarray
    delay: int = 0
    input_delay: int = 0
    initial_input: np.ndarray = field(default_factory=lambda: np.zeros(0))
    input_of: Any = None

    def model_input(self, control: np.ndarray) -> np.ndarray:
        """The model input of an env's physical control."""
        u = control if self.input_of is None else self.input_of(control)
        return np.asarray(u, dtype=float)

    def make_filter(
        self, x0: np.ndarray | None = None, P0: np.ndarray | None = None
    ) -> ExtendedKalmanFilter:
        """A filter at its start: prior ``x0`` (default :attr:`prior`), ``P0`` (default
        ``diag(prior_std^2)``)."""
        s = self.sensors
        return ExtendedKalmanFilter(
            self.model,
            s.idx,
            s.variance,
            s.angle,
            self.process_noise,
            self.prior if x0 is None else x0,
            np.diag(np.square(self.prior_std)) if P0 is None else P0,
            self.delay,
            self.input_delay,
            self.initial_input,
        )

    def measure(self, x: np.ndarray, rng: np.random.Generator | None = None) -> np.ndarray:
        """:meth:`Sensors.measure` of this design's model."""
        return self.sensors.measure(self.model, x, rng)


def env_sensor_options(plant: Any, env_catalogue: Sequence[str], names: Sequence[str],
                       rename: Mapping[str, str], options: Mapping[str, Any]) -> dict[str, Any]:
    """``options`` with the defaults of a filter on an env's own sensors: the env's channels
    ``names`` (of its measured catalogue ``env_catalogue``; the filter's name of each is
    ``rename[name]``) with the std the env declares for each (a floor of 1e-6 where it
    declares none), and the env's declared sensor and actuator delays (the filter's
    ``delay`` and ``input_delay``), never an episode's draw."""
    std = dict(zip(env_catalogue, plant.noise, strict=True))
    out = dict(options)
    out.setdefault("channels", tuple(rename[n] for n in names))
    out.setdefault("std", {rename[n]: max(std[n], 1e-6) for n in names})
    out.setdefault("delay", plant.sensor_delay)
    out.setdefault("input_delay", plant.actuator_delay)
    return out
