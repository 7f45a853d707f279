"""Airship parameters: Table 1 of Liu, Wu & Hu (2010), SI units.

Frames and signs (stated once for the whole airship package): the body frame {O} sits at the
centre of buoyancy with e1 forward, e3 *down* (e2 to starboard); the inertial frame {o} has
k pointing *down* (gravity is +g k). Pitch theta is positive nose-up, the angle of attack
alpha = atan2(w_a, u_a) with w the body-down velocity, and the glide (path) angle
xi = theta - alpha, positive climbing. The ballast (point mass m_y) sits at r_y in the body
frame; r_y3 > 0 is *below* the centre of buoyancy ("bottom-heavy"). The balloonet mass m_q is
at r_q = 0 (the paper's simplified model, eq 23). Net heaviness m_bar = m_h - m_w with
m_h = m_j + m_q + m_y (section 2.1): m_bar < 0 means net lift.
"""

from __future__ import annotations

from dataclasses import asdict, dataclass, fields

import numpy as np


@dataclass(frozen=True)
class AirshipParameters:
    """Validated airship parameter set (defaults: the paper's Table 1).

    Attributes (SI): ``g`` gravity [m/s^2]; ``m_y`` ballast mass [kg]; ``m_j`` hull mass [kg];
    ``m_w`` displaced air mass [kg]; ``volume`` hull volume A [m^3]; ``rho`` air density
    [kg/m^3]; ``M_f``/``J_f`` added masses [kg] / added inertias [kg m^2] (diagonal);
    ``J_j`` hull inertia (diagonal; *not given in the paper*: default 0 so J = J_f);
    ``K1``/``K2`` linear/quadratic rotational damping (diagonal, eq 3); ``r_y3`` fixed
    vertical ballast offset [m]; aerodynamic coefficients ``C_*`` of eq (4) [-].
    ``J_w`` (kinetic-energy tensor of the displaced air, eq 8) is not given either: default 0,
    so J_wf = J_f.

    6-DOF additions (not used by the longitudinal model): ``C_Ydelta, C_Zdelta, C_ldelta,
    C_mdelta, C_ndelta`` multiply u_delta = (d_el + d_er, d_el - d_er, d_rb + d_rt,
    d_rb - d_rt) in eq (4) [1/rad]. The paper gives no values (it points to Gomes & Ramos 1998
    and Roskam 1971); the defaults are *plausible placeholders scaled to Table 1*, not data:
    force derivatives 10 % of the hull slope per unit u_delta (C_Zdelta = 0.1 C_Z1,
    C_Ydelta = -0.1 C_Y1: a trailing-edge-left rudder pushes the tail to starboard), moment
    derivatives = force derivative x tail arm / A^(1/3) = 1.134 (a fineness-4 hull of
    500 m^3 is ~20 m long, control surfaces ~9 m aft of the CB), so C_mdelta = 1.134 C_Zdelta
    (nose down) and C_ndelta = -1.134 C_Ydelta (nose left); C_ldelta = 0.1 |C_l1|, with the
    surface sign conventions chosen so that positive differential elevator and rudder both
    roll starboard-down. ``r_p`` is the thrust point (default: the CB; thrust is off by
    default anyway).
    """

    g: float = 9.8
    m_y: float = 100.0
    m_j: float = 385.0
    m_w: float = 550.0
    volume: float = 500.0
    rho: float = 1.29
    r_y3: float = 3.0
    C_X0: float = -0.2461
    C_X1: float = -2.4611
    C_Y0: float = 0.0
    C_Y1: float = -4.9222
    C_Z0: float = 0.0
    C_Z1: float = -9.8443
    C_l0: float = 0.0
    C_l1: float = -1.5504
    C_m0: float = 0.0
    C_m1: float = -1.5504
    C_n0: float = 0.0
    C_n1: float = 1.5504
    M_f: tuple[float, float, float] = (1250.0, 1250.0, 1250.0)
    J_f: tuple[float, float, float] = (14700.0, 14700.0, 14700.0)
    J_j: tuple[float, float, float] = (0.0, 0.0, 0.0)
    J_w: tuple[float, float, float] = (0.0, 0.0, 0.0)
    K1: tuple[float, float, float] = (-300.0, -300.0, -300.0)
    K2: tuple[float, float, float] = (-300.0, -300.0, -300.0)
    # 6-DOF model only (airship_gym.airship.sixdof): control-surface derivatives of eq (4)
    # per unit u_delta [1/rad] and the thruster position r_p [m]. Not in Table 1:
    # placeholders, see the class docstring.
    C_Ydelta: float = 0.4922
    C_Zdelta: float = -0.9844
    C_ldelta: float = 0.1550
    C_mdelta: float = -1.116
    C_ndelta: float = -0.5582
    r_p: tuple[float, float, float] = (0.0, 0.0, 0.0)
    # Model choice, not data: which wind Munk moment the pitch equation uses (see
    # airship_gym.airship.longitudinal). "air-relative" (default, Galilean invariant):
    # (M_f V_a) x V_a; "paper": eq (23)'s (M V - M_wf V_w) x V as printed (typo-corrected).
    wind_munk_moment: str = "air-relative"

    def __post_init__(self) -> None:
        for name in ("g", "m_y", "m_j", "m_w", "volume", "rho"):
            value = getattr(self, name)
            if not (np.isfinite(value) and value > 0):
                raise ValueError(f"{name} must be a finite number > 0, got {value!r}")
        for f in fields(self):
            value = getattr(self, f.name)
            if isinstance(value, tuple):
                if len(value) != 3 or not all(np.isfinite(v) for v in value):
                    raise ValueError(f"{f.name} must be 3 finite numbers, got {value!r}")
                object.__setattr__(self, f.name, tuple(float(v) for v in value))
            elif isinstance(value, str):
                continue  # model choices, validated below
            elif not np.isfinite(value):
                raise ValueError(f"{f.name} must be finite, got {value!r}")
        for name in ("M_f", "J_f"):
            if min(getattr(self, name)) <= 0:
                raise ValueError(f"{name} entries must be > 0, got {getattr(self, name)!r}")
        for name in ("J_j", "J_w"):
            if min(getattr(self, name)) < 0:
                raise ValueError(f"{name} entries must be >= 0, got {getattr(self, name)!r}")
        if self.r_y3 < 0:
            raise ValueError(f"r_y3 must be >= 0 (ballast below the CB), got {self.r_y3}")
        if self.wind_munk_moment not in ("air-relative", "paper"):
            raise ValueError(
                "wind_munk_moment must be one of ['air-relative', 'paper'], "
                f"got {self.wind_munk_moment!r}"
            )
        if self.C_X1 == 0:
            raise ValueError("C_X1 must be non-zero (eq 42 divides by it)")

    # Derived quantities (section 2.5): M = M_f + m_j I, J = J_f + J_j, M_wf = M_f + m_w I,
    # J_wf = J_f + J_w.
    @property
    def M(self) -> np.ndarray:
        return np.asarray(self.M_f) + self.m_j

    @property
    def J(self) -> np.ndarray:
        return np.asarray(self.J_f) + np.asarray(self.J_j)

    @property
    def M_wf(self) -> np.ndarray:
        return np.asarray(self.M_f) + self.m_w

    @property
    def J_wf(self) -> np.ndarray:
        return np.asarray(self.J_f) + np.asarray(self.J_w)

    def m_bar(self, m_q: float) -> float:
        """Net heaviness m_h - m_w for balloonet mass ``m_q`` (section 2.5)."""
        return self.m_j + m_q + self.m_y - self.m_w

    def as_dict(self) -> dict:
        return asdict(self)


TABLE1 = AirshipParameters()
"""The paper's Table 1."""
