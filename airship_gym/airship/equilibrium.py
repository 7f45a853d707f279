"""Equilibrium (steady straight) glides of the longitudinal model: section 3.3, eqs (39)-(49).

Given a glide (path) angle xi and an airspeed V_a, eqs (42)-(49) give the trim angle of attack,
pitch, body velocity, ballast position and balloonet mass with q = 0 and the ballast at rest
(eq 39). Frames and signs: :mod:`airship_gym.airship.parameters` (xi > 0 climbing).

Three entry points:

* :func:`glide_equilibrium` -- the paper's design in still air (reproduces Table 2).
* :func:`glide_equilibrium_in_wind` -- the physical trim in a constant wind: the air-relative
  trim is the still-air design at the air-relative path angle and airspeed, and the body
  (ground) velocity adds the wind, V = V_a + R^T W. Wind convention:
  :mod:`airship_gym.airship.wind_direction`.
* :func:`table3_paper_reading` -- how the paper's Table 3 was evidently computed (not
  physics, kept to reproduce the print): the air velocity and the wind are added in the
  inertial frame and eqs (42)-(49) are evaluated at the resulting *ground* velocity as if it
  were the airspeed.

Reproduction notes (see tests/test_airship_equilibrium.py):

* Table 2 reproduces to the printed digits for alpha, theta, u, w, r_y1; m_q only to ~5e-4 kg
  (the paper's m_bar is ~4e-5 relative off ours). Table 3 (paper reading, wind 0.5 m/s toward
  155 deg, i.e. blowing backward 25 deg below the horizontal, not the 75 deg of section 4)
  reproduces u, w, r_y1 to the printed digits, alpha/theta to 1.6e-4 deg and m_q to 2.5e-4 kg.
* Every printed digit of both tables (m_q of Table 2 to 7e-5 kg) is reproduced if the Table-1
  coefficients are taken as the rounded values of exact ratios, C_X0 = 0.1 C_X1 and
  C_Z1 = 4 C_X1 with C_X1 = -2.46108 (which print as -0.2461, -2.4611, -9.8443):
  :data:`TABLE1_EXACT_RATIOS`.
"""

from __future__ import annotations

import math
from dataclasses import dataclass, replace

import numpy as np

from airship_gym.airship.parameters import TABLE1, AirshipParameters
from airship_gym.airship.wind_direction import wind_vector
from airship_gym.validation import check_finite, check_nonnegative, check_range

STATE_SIZE = 11  # eq (31) state incl. the inertial position (b1, b3)
MAX_SPEED = 1000.0
"""Largest airspeed / ground speed [m/s] a trim is solved for (far above any feasible one:
Table 1's airship trims no glide above ~4.5 m/s; beyond it the formulas overflow)."""

TABLE2: dict[str, tuple[float, ...]] = {
    "glide_angle_deg": (20.0, -20.0, 30.0, -30.0),
    "airspeed": (2.0, 2.0, 2.0, 2.0),
    "alpha_deg": (-4.141, 4.141, -2.5293, 2.5293),
    "theta_deg": (15.859, -15.859, 27.4707, -27.4707),
    "u": (1.9948, 1.9948, 1.9981, 1.9981),
    "w": (-0.1444, 0.1444, -0.0883, 0.0883),
    "r_y1": (-0.6989, 0.6989, -1.4582, 1.4582),
    "m_q": (52.4427, 77.5573, 56.6776, 73.3224),
}
"""Table 2 as printed (still air); columns: up, down, up, down."""

TABLE3: dict[str, tuple[float, ...]] = {
    # Table 3 prints no xi row; the columns are the Table-2 segments with the wind added.
    "glide_angle_deg": (20.0, -20.0, 30.0, -30.0),
    "airspeed": (2.0, 2.0, 2.0, 2.0),
    "alpha_deg": (-4.6001, 2.3191, -2.3622, 1.5230),
    "theta_deg": (13.7379, -29.8004, 29.2998, -41.9223),
    "u": (1.4977, 1.6826, 1.5013, 1.7609),
    "w": (-0.1205, 0.0681, -0.0619, 0.0468),
    "r_y1": (-0.6382, 1.6507, -1.6291, 2.6373),
    "m_q": (57.2060, 70.5316, 60.5367, 69.6368),
}
"""Table 3 as printed (with the disturbing wind V_w = 0.5 m/s)."""

TABLE3_WIND_SPEED = 0.5
"""Wind speed of Table 3 [m/s] (section 4.1)."""
TABLE3_WIND_ANGLE_DEG = 155.0
"""Wind direction that reproduces Table 3 (air moving backward, 25 deg below the horizontal;
convention of :mod:`airship_gym.airship.wind_direction`). Section 4 states a 75 deg
inclination, which does not reproduce any column."""

TABLE1_EXACT_RATIOS = replace(TABLE1, C_X1=-2.46108, C_X0=-0.246108, C_Z1=-9.84432)
"""Table 1 with C_X0 = 0.1 C_X1, C_Z1 = 4 C_X1 (same printed digits): reproduces all digits."""


@dataclass(frozen=True)
class GlideEquilibrium:
    """A steady straight glide of eq (31) (q = 0, ballast at rest, eq 39).

    Angles in rad. ``u, w`` are the body components of the inertial velocity (the eq-31
    state); ``u_a, w_a = u - wind_u, w - wind_w`` are air-relative (equal in still air);
    ``glide_angle`` and ``airspeed`` are air-relative (for :func:`table3_paper_reading`, the
    ground values the paper used in their place).
    """

    glide_angle: float
    airspeed: float
    alpha: float
    theta: float
    u: float
    w: float
    r_y1: float
    r_y3: float
    m_q: float
    m_bar: float
    wind_u: float = 0.0
    wind_w: float = 0.0

    @property
    def alpha_deg(self) -> float:
        return math.degrees(self.alpha)

    @property
    def theta_deg(self) -> float:
        return math.degrees(self.theta)

    @property
    def glide_angle_deg(self) -> float:
        return math.degrees(self.glide_angle)

    @property
    def wind_body(self) -> np.ndarray:
        """The eq-(31) wind sample ``(u_w, w_w, q_w, du_w, dw_w, dq_w)`` at this trim.

        A constant uniform wind seen from a body at q = 0 has zero body-frame rates.
        """
        return np.array([self.wind_u, self.wind_w, 0.0, 0.0, 0.0, 0.0])

    def to_state(self, params: AirshipParameters = TABLE1) -> np.ndarray:
        """The eq-(31) state (11,): q = 0, Gamma_y = m_y (u, w) (eq 39), b = 0."""
        x = np.zeros(STATE_SIZE)
        x[0] = self.theta
        x[2], x[3] = self.u, self.w
        x[4], x[5] = self.r_y1, self.r_y3
        x[6] = params.m_y * self.u  # eq (39): Gamma_y1 = m_y u
        x[7] = params.m_y * self.w  # eq (39): Gamma_y3 = m_y w
        x[8] = self.m_q
        return x

    def as_dict(self) -> dict[str, float]:
        """The design in API units (angles in deg), for printing."""
        return {
            "glide_angle_deg": self.glide_angle_deg,
            "airspeed": self.airspeed,
            "alpha_deg": self.alpha_deg,
            "theta_deg": self.theta_deg,
            "u": self.u,
            "w": self.w,
            "r_y1": self.r_y1,
            "r_y3": self.r_y3,
            "m_q": self.m_q,
            "m_bar": self.m_bar,
        }


def _tan_bounds(params: AirshipParameters) -> tuple[float, float] | None:
    """Roots in tan(xi) of Delta(xi) = 0 (eq 43), ascending; None if Delta > 0 everywhere."""
    # eq (44): tan xi = (2 C_X1/C_Z1)(C_Z0/C_Z1 +- sqrt(C_Z0^2/C_Z1^2 + C_X0/C_X1))
    if params.C_Z1 == 0:
        # Delta = -4 (C_X0 + C_Z0 tan xi)/C_X1: linear in tan xi (eq 44 divides by C_Z1)
        return None
    disc = (params.C_Z0 / params.C_Z1) ** 2 + params.C_X0 / params.C_X1
    if disc < 0:
        return None
    k = 2.0 * params.C_X1 / params.C_Z1
    roots = sorted(
        k * (params.C_Z0 / params.C_Z1 + s * math.sqrt(disc)) for s in (1.0, -1.0)
    )
    return roots[0], roots[1]


def feasible_glide_angle_range_deg(
    params: AirshipParameters = TABLE1,
) -> tuple[tuple[float, float], ...]:
    """Closed intervals of feasible glide angles [deg] (eq 44); cos xi = 0 is eq (46).

    Table 1: ((-90, -8.98), (8.98, 90)). Steady level flight is impossible: without thrust
    the drag has to be balanced by gravity along the path.
    """
    if params.C_Z1 == 0:
        raise ValueError("C_Z1 = 0: eq (44) is undefined (no lift slope)")
    bounds = _tan_bounds(params)
    if bounds is None:
        return ((-90.0, 90.0),)
    low, high = (math.degrees(math.atan(t)) for t in bounds)
    return ((-90.0, low), (high, 90.0))


def _trim_alpha(xi: float, params: AirshipParameters) -> float:
    """Trim angle of attack [rad] for glide angle ``xi`` [rad] (eqs 42, 45, 46)."""
    c = math.cos(xi)
    if abs(c) < 1e-12:
        return -params.C_Z0 / params.C_Z1  # eq (46): cos xi = 0
    t = math.tan(xi)
    b = params.C_Z1 * t / params.C_X1  # eq (42): alpha^2 + b alpha + c0 = 0
    c0 = (params.C_X0 + params.C_Z0 * t) / params.C_X1
    delta = b * b - 4.0 * c0  # eq (43)
    if delta < 0:
        raise ValueError("infeasible")
    # eq (45) takes "+sqrt", the smaller-|alpha| root only for b < 0 (xi > 0 with Table 1);
    # paper typo: for xi < 0 it gives the large root (|alpha| ~ 70 deg, far outside the
    # small-angle range of eq 4), while Table 2 prints the small one. We take the root of
    # smaller |alpha| for every xi, in the cancellation-free form c0/q (q the large root).
    if b == 0.0:
        return 0.5 * math.sqrt(delta)  # tie (+-): eq (45) as printed
    big = -0.5 * (b + math.copysign(math.sqrt(delta), b))
    return c0 / big


def _design(
    xi: float, airspeed: float, params: AirshipParameters, r_y3: float, label: str
) -> GlideEquilibrium:
    """Eqs (42)-(49) at air-relative glide angle ``xi`` [rad] and ``airspeed`` [m/s]."""
    if not -math.pi / 2 <= xi <= math.pi / 2:
        raise ValueError(f"{label} must be in [-90, 90] deg, got {math.degrees(xi):.6g}")
    try:
        alpha = _trim_alpha(xi, params)
    except ValueError:
        ranges = " or ".join(f"[{lo:.4g}, {hi:.4g}]" for lo, hi in
                             feasible_glide_angle_range_deg(params))
        raise ValueError(
            f"{label} {math.degrees(xi):.6g} deg is infeasible: eq (42) has no real angle of "
            f"attack (eq 43, Delta < 0); feasible glide angles are {ranges} deg"
        ) from None
    Q = 0.5 * params.rho * airspeed**2  # eq (5)
    area = params.volume ** (2.0 / 3.0)
    # eq (47): m_bar = Q A^(2/3) g^-1 [(C_X0 + C_X1 a^2) sin xi - (C_Z0 + C_Z1 a) cos xi]
    m_bar = Q * area / params.g * (
        (params.C_X0 + params.C_X1 * alpha**2) * math.sin(xi)
        - (params.C_Z0 + params.C_Z1 * alpha) * math.cos(xi)
    )
    m_q = m_bar - params.m_j - params.m_y + params.m_w  # section 2.5: m_bar = m_j+m_q+m_y-m_w
    if m_q < 0:
        raise ValueError(
            f"{label} {math.degrees(xi):.6g} deg at airspeed {airspeed:.6g} m/s needs a "
            f"negative balloonet mass m_q = {m_q:.6g} kg (net heaviness {m_bar:.6g} kg); "
            "lower the airspeed"
        )
    theta = xi + alpha  # Fig. 2: theta = xi + alpha
    u_a, w_a = airspeed * math.cos(alpha), airspeed * math.sin(alpha)
    # eq (39), third line: moment balance (M3 - M1) u w + M_a = m_y g (r_y3 sin + r_y1 cos).
    # The Munk term uses the air-relative velocity (identical in still air, and the
    # Galilean-invariant choice in wind; it vanishes for Table 1 where M1 = M3).
    moment = float((params.M[2] - params.M[0]) * u_a * w_a) + Q * params.volume * (
        params.C_m0 + params.C_m1 * alpha
    )
    if abs(math.cos(theta)) > 1e-12:
        # eq (48): r_y1 = (m_y g cos th)^-1 [(M3 - M1) u w + Q A (C_m0 + C_m1 a)] - r_y3 tan th
        r_y1 = moment / (params.m_y * params.g * math.cos(theta)) - r_y3 * math.tan(theta)
    else:
        r_y3_needed = moment / (params.m_y * params.g) * math.copysign(1.0, math.sin(theta))
        # eq (49) (sign of sin theta restored: the print assumes theta = +90 deg)
        if abs(r_y3_needed - r_y3) > 1e-9:
            raise ValueError(
                f"{label} {math.degrees(xi):.6g} deg gives theta = +-90 deg, which needs "
                f"r_y3 = {r_y3_needed:.6g} m (eq 49), got {r_y3:.6g} m"
            )
        r_y1 = 0.0  # eq (49): r_y1 is then a free parameter; we centre the ballast
    return GlideEquilibrium(
        glide_angle=xi, airspeed=airspeed, alpha=alpha, theta=theta, u=u_a, w=w_a,
        r_y1=r_y1, r_y3=r_y3, m_q=m_q, m_bar=m_bar,
    )


def glide_equilibrium(
    glide_angle_deg: float,
    airspeed: float,
    params: AirshipParameters = TABLE1,
    r_y3: float | None = None,
) -> GlideEquilibrium:
    """Still-air steady glide at ``glide_angle_deg`` (positive climbing) and ``airspeed``.

    Eqs (42)-(49); ``r_y3`` defaults to ``params.r_y3``. Raises ``ValueError`` for glide
    angles outside :func:`feasible_glide_angle_range_deg` (|xi| < 8.98 deg for Table 1), a
    non-positive airspeed, or a trim that needs a negative balloonet mass.
    """
    xi_deg = check_finite("glide_angle_deg", glide_angle_deg)
    V = check_range("airspeed", airspeed, 0.0, MAX_SPEED, open_low=True)
    ry3 = params.r_y3 if r_y3 is None else check_nonnegative("r_y3", r_y3)
    return _design(math.radians(xi_deg), V, params, ry3, "glide angle")


def _inertial_velocity(speed: float, path_angle: float) -> np.ndarray:
    """(i, k) components of a velocity at ``path_angle`` [rad] above the horizontal (k down)."""
    return speed * np.array([math.cos(path_angle), -math.sin(path_angle)])


def _wind_vector(wind_speed: float, wind_angle_deg: float) -> np.ndarray:
    return np.asarray(wind_vector(wind_speed, wind_angle_deg), dtype=float)


def glide_equilibrium_in_wind(
    ground_path_angle_deg: float,
    ground_speed: float,
    wind_speed: float,
    wind_angle_deg: float,
    params: AirshipParameters = TABLE1,
    r_y3: float | None = None,
) -> GlideEquilibrium:
    """Trim in a constant wind for a desired *ground* path angle and speed.

    The air-relative velocity is V_ground - W (inertial frame); the trim is the still-air
    design (eqs 42-49) at its path angle and magnitude, and the body velocity is
    V = V_a + R^T W (section 2.2). ``wind_angle_deg`` follows
    :mod:`airship_gym.airship.wind_direction` (the direction the air moves toward, from the
    forward horizontal, positive downward).
    """
    xi_g = math.radians(check_finite("ground_path_angle_deg", ground_path_angle_deg))
    if not -math.pi / 2 <= xi_g <= math.pi / 2:
        raise ValueError(f"ground_path_angle_deg must be in [-90, 90], got {ground_path_angle_deg}")
    Vg = check_range("ground_speed", ground_speed, 0.0, MAX_SPEED, open_low=True)
    W = _wind_vector(check_nonnegative("wind_speed", wind_speed),
                     check_finite("wind_angle_deg", wind_angle_deg))
    ry3 = params.r_y3 if r_y3 is None else check_nonnegative("r_y3", r_y3)
    V_air = _inertial_velocity(Vg, xi_g) - W  # section 2.2: V_a = V - V_w (inertial frame)
    airspeed = float(np.hypot(*V_air))
    if airspeed <= 0 or V_air[0] <= 0:
        raise ValueError(
            f"wind {wind_speed} m/s at {wind_angle_deg} deg leaves no forward airspeed for a "
            f"ground velocity of {Vg} m/s at {ground_path_angle_deg} deg"
        )
    xi_a = math.atan2(-V_air[1], V_air[0])
    eq = _design(xi_a, airspeed, params, ry3, "air-relative glide angle")
    c, s = math.cos(eq.theta), math.sin(eq.theta)
    wind_u = float(c * W[0] - s * W[1])  # R^T W, R the pitch rotation of eq (6)
    wind_w = float(s * W[0] + c * W[1])
    return replace(eq, u=eq.u + wind_u, w=eq.w + wind_w, wind_u=wind_u, wind_w=wind_w)


def table3_paper_reading(
    glide_angle_deg: float,
    airspeed: float = 2.0,
    wind_speed: float = TABLE3_WIND_SPEED,
    wind_angle_deg: float = TABLE3_WIND_ANGLE_DEG,
    params: AirshipParameters = TABLE1,
) -> GlideEquilibrium:
    """Table 3 the way the paper computed it -- a reproduction option, *not* physics.

    V_e = V_ae + V_we is added in the inertial frame (air velocity ``airspeed`` at
    ``glide_angle_deg`` plus the wind), and eqs (42)-(49) are evaluated in still air at the
    ground velocity's path angle and magnitude (so Table 3's u_e = 1.4977 is a ground speed
    component although its row says V_a = 2.0). The returned design has no wind fields: it is
    a still-air trim at the ground velocity. The physical trim is
    :func:`glide_equilibrium_in_wind`.
    """
    xi = math.radians(check_finite("glide_angle_deg", glide_angle_deg))
    V = check_range("airspeed", airspeed, 0.0, MAX_SPEED, open_low=True)
    W = _wind_vector(check_nonnegative("wind_speed", wind_speed),
                     check_finite("wind_angle_deg", wind_angle_deg))
    V_ground = _inertial_velocity(V, xi) + W  # section 4.1: V_e = V_ae + V_we
    xi_g = math.atan2(-V_ground[1], V_ground[0])
    return _design(xi_g, float(np.hypot(*V_ground)), params, params.r_y3, "ground path angle")
