"""PD stabilization of the glide equilibria, eq (55) of Liu, Wu & Hu (2010), section 3.5.

The feedback-transformed model has r_y'' = U_y and m_q'' = U_b (eq 38), so the outputs
chi = (r_y1 - r_y1e, r_y3 - r_y3e, m_q - m_qe) obey chi'' = gamma (eq 52) and the PD law

    U_y1 = w_p1 (r_y1 - r_y1e) + w_d1 r_y1',                                   eq (55)
    U_y3 = w_p3 (r_y3 - r_y3e) + w_d3 r_y3',
    U_b  = w_p4 (m_q  - m_qe ) + w_d4 m_q',

gives each channel e'' - w_d e' - w_p e = 0, Hurwitz iff w_p < 0 and w_d < 0; by Theorem 1
(minimum phase, bottom-heavy airship) the glide equilibrium is then locally exponentially
stable. Section 4.2 reports |w| = 1 and |w| = 0.1 as "w = 1" and "w = 0.1"; the text says
"w negative constants", so the presets use -1 and -0.1 (paper typo in section 4.2's signs).

This module also holds :class:`GlideController`, the part shared with the
planned-transition baseline: reading the internal-mass state from the observation and turning
the acceleration commands (U_y1, U_y3, U_b) into the env's action in either action mode. It
acts on a :class:`GlideDeclaration` (the env's declared schedule, parameters, bounds and
observation scales, copied at ``from_env``), never on the env itself: a policy pickles
without an env, and the 6-DOF baseline builds one from its own env's declaration.
"""

from __future__ import annotations

from dataclasses import dataclass
from typing import Any

import numpy as np

from airship_gym.airship.glide_path import GlideSchedule
from airship_gym.airship.parameters import AirshipParameters
from airship_gym.airship.transformed import force_from_acceleration
from airship_gym.envs.airship_common import action_from_control
from airship_gym.envs.airship_glide import AirshipGlideEnv
from airship_gym.policy import AnalyticPolicy
from airship_gym.tasks.glide import (
    BALLAST_RATE_SCALE,
    BALLOONET_RATE_SCALE,
    OBS_DIM,
    Q_SCALE,
    THETA_SCALE,
)
from airship_gym.wind import body_wind

GAIN_PRESETS = {"paper-1": 1.0, "paper-0.1": 0.1}
"""Section 4.2's gain magnitudes |w|; the gains are their negatives (see module doc)."""


@dataclass(frozen=True)
class PDGains:
    """Gains of eq (55) (all < 0): ballast r_y1 (p1, d1), r_y3 (p3, d3), balloonet (p4, d4)."""

    p1: float = -1.0
    d1: float = -1.0
    p3: float = -1.0
    d3: float = -1.0
    p4: float = -1.0
    d4: float = -1.0

    def __post_init__(self) -> None:
        for name in ("p1", "d1", "p3", "d3", "p4", "d4"):
            v = float(getattr(self, name))
            if not (np.isfinite(v) and v < 0.0):
                raise ValueError(
                    f"gains.{name} must be a finite number < 0 (e'' = w_p e + w_d e' is Hurwitz "
                    f"iff w_p < 0 and w_d < 0), got {getattr(self, name)!r}"
                )
            object.__setattr__(self, name, v)

    @classmethod
    def preset(cls, name: str) -> PDGains:
        """Gains of section 4.2's ``"paper-1"`` (|w| = 1) or ``"paper-0.1"`` (|w| = 0.1)."""
        if name not in GAIN_PRESETS:
            raise ValueError(f"gain must be one of {sorted(GAIN_PRESETS)}, got {name!r}")
        k = -GAIN_PRESETS[name]
        return cls(k, k, k, k, k, k)

    @classmethod
    def resolve(cls, gain: str | float | dict | PDGains) -> PDGains:
        """A preset name, one magnitude |w| for every gain, a dict of gains, or PDGains."""
        if isinstance(gain, PDGains):
            return gain
        if isinstance(gain, str):
            return cls.preset(gain)
        if isinstance(gain, dict):
            try:
                return cls(**gain)
            except TypeError as exc:
                raise ValueError(f"gain: {exc}") from None
        try:
            k = -abs(float(gain))
        except (TypeError, ValueError):
            raise ValueError(f"gain must be a preset name, number or dict, got {gain!r}") from None
        if k == 0.0:
            raise ValueError("gain must be non-zero")
        return cls(k, k, k, k, k, k)


def pd_acceleration(error: float, rate: float, p: float, d: float) -> float:
    """One channel of eq (55): ``p * error + d * rate``."""
    return p * error + d * rate  # eq (55)


@dataclass(frozen=True)
class InternalState:
    """Ballast and balloonet state read from an AirshipGlide observation."""

    r_y1: float
    rdot_y1: float
    r_y3: float
    rdot_y3: float
    m_q: float
    mdot_q: float
    r_y1_error: float  # r_y1 - r_y1e of the current segment
    m_q_error: float  # m_q - m_qe


@dataclass(frozen=True)
class GlideDeclaration:
    """What a glide controller may know of its env: the declared configuration only.

    ``control_bounds`` are the commands of the env's actions ``+-1`` (layout of
    ``action_mode``: its ``action_scales``, by default the symmetric action bounds);
    ``airspeed``, ``ballast_travel``, ``ballast_vertical_travel`` and
    ``balloonet_mass_range`` are the observation scales; ``mean_wind`` the inertial mean
    wind (W1, W3) [m/s].
    """

    schedule: GlideSchedule
    params: AirshipParameters
    dt: float
    action_mode: str
    control_bounds: tuple[float, ...]
    airspeed: float
    ballast_travel: float
    ballast_vertical_travel: float
    balloonet_mass_range: tuple[float, float]
    mean_wind: tuple[float, float] = (0.0, 0.0)

    @classmethod
    def from_env(cls, env: AirshipGlideEnv) -> GlideDeclaration:
        return cls(
            schedule=env.schedule, params=env.params, dt=env.dt, action_mode=env.action_mode,
            control_bounds=tuple(env.action_scales), airspeed=env.airspeed,
            ballast_travel=env.ballast_travel,
            ballast_vertical_travel=env.ballast_vertical_travel,
            balloonet_mass_range=tuple(env.balloonet_mass_range),
            mean_wind=tuple(env.wind.mean),
        )

    @property
    def m_mid(self) -> float:
        """Centre of the balloonet mass range [kg] (observation scale)."""
        return 0.5 * sum(self.balloonet_mass_range)

    @property
    def m_half(self) -> float:
        """Half-width of the balloonet mass range [kg] (observation scale)."""
        return 0.5 * (self.balloonet_mass_range[1] - self.balloonet_mass_range[0])


class GlideController(AnalyticPolicy):
    """Shared base of the glide baselines: observation decoding and action synthesis.

    Built from the env's declared configuration only (:class:`GlideDeclaration`: scales,
    bounds, parameters, mean wind); acts on the observation. Subclasses implement
    :meth:`acceleration`.
    """

    obs_shape = (OBS_DIM,)

    def __init__(self, env: AirshipGlideEnv | GlideDeclaration) -> None:
        if not isinstance(env, GlideDeclaration):
            env = GlideDeclaration.from_env(self.unwrap(env))
        self.declared = env
        self.params = env.params
        self.dt = env.dt
        self.action_mode = env.action_mode
        self.schedule = env.schedule
        self._m_mid = env.m_mid
        self._m_half = env.m_half
        self._mean_wind = np.array([*env.mean_wind, 0.0, 0.0])

    def start_step(self, info: dict[str, Any]) -> int:
        """The control step of an episode start at ``info["time"]`` (the schedule's clock;
        0 without one): an episode that starts at a later segment (``start_segment_range``)
        starts the clock there."""
        return round(float(info.get("time", 0.0)) / self.dt)

    def internal_state(self, obs: np.ndarray) -> InternalState:
        """Internal-mass state from the observation (inverse of the documented scaling)."""
        env = self.declared
        return InternalState(
            r_y1=obs[6] * env.ballast_travel,
            rdot_y1=obs[7] * BALLAST_RATE_SCALE,
            r_y3=obs[10] * env.ballast_vertical_travel + self.params.r_y3,
            rdot_y3=obs[11] * BALLAST_RATE_SCALE,
            m_q=obs[8] * self._m_half + self._m_mid,
            mdot_q=obs[9] * BALLOONET_RATE_SCALE,
            r_y1_error=obs[17] * env.ballast_travel,
            m_q_error=obs[18] * self._m_half,
        )

    def acceleration(
        self, obs: np.ndarray, s: InternalState, step: int
    ) -> tuple[float, float, float]:
        """Commanded (U_y1, U_y3, U_b) [m/s^2, m/s^2, kg/s^2] at control step ``step``."""
        raise NotImplementedError

    def act(self, observation: np.ndarray, state: Any, step: int) -> tuple[np.ndarray, Any]:
        s = self.internal_state(observation)
        U1, U3, Ub = self.acceleration(observation, s, step)
        bounds = self.declared.control_bounds
        if self.action_mode == "acceleration":
            return action_from_control(np.array([U1, Ub]), bounds), state
        # force mode: eq (34) gives the ballast force realizing (U_y1, U_y3); the balloonet
        # input is the rate u_b = m_q', advanced by U_b over the control period (eq 29)
        x = self._eq31_state(observation, s)
        wind = body_wind(self._mean_wind, x[0], x[1])
        u_y1, u_y3 = force_from_acceleration(x, np.array([U1, U3]), self.params, wind)
        u_b = s.mdot_q + Ub * self.dt
        return action_from_control(np.array([float(u_y1), float(u_y3), u_b]), bounds), state

    def _eq31_state(self, obs: np.ndarray, s: InternalState) -> np.ndarray:
        """Eq-(31) state from the observation (b is irrelevant to eq 34 and set to 0)."""
        V, m_y = self.declared.airspeed, self.params.m_y
        theta, q, u, w = obs[0] * THETA_SCALE, obs[1] * Q_SCALE, obs[2] * V, obs[3] * V
        G1 = m_y * (u + s.rdot_y1 + s.r_y3 * q)  # Gamma_y = m_y (V + r_y' + Omega x r_y)
        G3 = m_y * (w + s.rdot_y3 - s.r_y1 * q)
        return np.array([theta, q, u, w, s.r_y1, s.r_y3, G1, G3, s.m_q, 0.0, 0.0])

    @staticmethod
    def unwrap(env: Any) -> AirshipGlideEnv:
        base = getattr(env, "unwrapped", env)
        if not isinstance(base, AirshipGlideEnv):
            raise ValueError(f"env must be an AirshipGlide env, got {type(base).__name__}")
        return base


class PDPolicy(GlideController):
    """Eq (55) toward the current segment's equilibrium (section 4.2).

    Options: ``gain`` -- ``"paper-1"`` (default, |w| = 1), ``"paper-0.1"``, one magnitude,
    a dict of :class:`PDGains` fields, or a :class:`PDGains`.
    """

    def __init__(
        self, env: AirshipGlideEnv | GlideDeclaration,
        gain: str | float | dict | PDGains = "paper-1",
    ) -> None:
        super().__init__(env)
        self.gains = PDGains.resolve(gain)

    @classmethod
    def from_env(cls, env: Any, **options: Any) -> PDPolicy:
        return cls(GlideDeclaration.from_env(cls.unwrap(env)), **options)

    def acceleration(
        self, obs: np.ndarray, s: InternalState, step: int
    ) -> tuple[float, float, float]:
        g = self.gains
        U1 = pd_acceleration(s.r_y1_error, s.rdot_y1, g.p1, g.d1)
        U3 = pd_acceleration(s.r_y3 - self.params.r_y3, s.rdot_y3, g.p3, g.d3)
        Ub = pd_acceleration(s.m_q_error, s.mdot_q, g.p4, g.d4)
        return U1, U3, Ub
