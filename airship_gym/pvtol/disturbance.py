"""Force disturbance for the PVTOL model: a constant vector plus seeded gusts.

The paper simulates without disturbance ("不考虑外部扰动", sec 3); this module adds the
optional ``d = (d_y, d_z)`` of :mod:`airship_gym.pvtol.dynamics` (accelerations in units of
``g``, added to ``y''`` and ``z''``). Off by default.

Gusts are two independent Ornstein-Uhlenbeck processes (first-order low-pass filtered white
noise) with stationary standard deviation ``gust_intensity`` and correlation time
``gust_time_constant`` [s], sampled once per control period and held over it (zero-order hold,
like the input). The exact discretization is used,

    g[k+1] = a g[k] + gust_intensity sqrt(1 - a^2) n[k],   a = exp(-dt / gust_time_constant),

with ``n[k]`` standard normal and ``g[0]`` drawn from the stationary distribution, so the
statistics do not depend on ``dt``. The whole episode's path is drawn at reset from the
generator the env passes in (``env.np_random``), so ``reset(seed=s)`` reproduces it.
"""

from __future__ import annotations

import math
from dataclasses import dataclass

import numpy as np

from airship_gym.validation import check_range, check_vector


@dataclass(frozen=True)
class ForceDisturbance:
    """Validated disturbance configuration (defaults: no disturbance, as in the paper).

    ``constant`` is ``(d_y, d_z)`` [g]; ``gust_intensity`` >= 0 the stationary std of each gust
    component [g]; ``gust_time_constant`` > 0 their correlation time [s].
    """

    constant: tuple[float, float] = (0.0, 0.0)
    gust_intensity: float = 0.0
    gust_time_constant: float = 1.0

    def __post_init__(self) -> None:
        object.__setattr__(
            self, "constant", check_vector("disturbance_constant", self.constant, 2, 10.0)
        )
        object.__setattr__(
            self, "gust_intensity", check_range("gust_intensity", self.gust_intensity, 0.0, 10.0)
        )
        object.__setattr__(
            self,
            "gust_time_constant",
            check_range("gust_time_constant", self.gust_time_constant, 0.0, 1e4, open_low=True),
        )

    @property
    def is_zero(self) -> bool:
        """True when the disturbance is identically zero (the paper's setting)."""
        return self.gust_intensity == 0.0 and self.constant == (0.0, 0.0)

    @property
    def has_gusts(self) -> bool:
        """True when the random gust part is on."""
        return self.gust_intensity > 0.0

    def sample_path(self, rng: np.random.Generator, n_steps: int, dt: float) -> np.ndarray:
        """Disturbance held over each of ``n_steps`` control periods, shape (n_steps, 2).

        Draws random numbers from ``rng`` only when gusts are on.
        """
        path = np.empty((n_steps, 2))
        path[:] = self.constant
        if self.has_gusts:
            a = math.exp(-dt / self.gust_time_constant)
            noise = rng.standard_normal((n_steps, 2))
            noise[1:] *= self.gust_intensity * math.sqrt(1.0 - a * a)
            noise[0] *= self.gust_intensity  # stationary start
            from scipy.signal import lfilter  # only for gusts: scipy.signal takes ~1 s to import

            path += lfilter([1.0], [1.0, -a], noise, axis=0)  # g[k] = a g[k-1] + noise[k]
        return path
