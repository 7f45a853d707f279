"""3-D aerodynamic force and moment of the airship, eqs (1)-(5) of Liu, Wu & Hu (2010).

The coefficient model of eq (4) (without control surfaces) and the dynamic pressure are those
of :mod:`airship_gym.airship.aerodynamics` (one source of truth); this module adds the
control-surface terms, the sideslip and the velocity-frame (wind-axis) rotation R_ab.

Velocity frame (the paper's "速度系", whose components X_a, Y_a, Z_a eq (1) gives): aerospace
wind axes. With ``alpha = atan2(w_a, u_a)`` and ``beta = atan2(v_a, hypot(u_a, w_a))``
(= asin(v_a/|V_a|)), its axes in body components are the columns of

    R_ab = [[cos a cos b, -cos a sin b, -sin a],
            [sin b,        cos b,        0    ],
            [sin a cos b, -sin a sin b,  cos a]]

so the first axis is V_a/|V_a| (X_a < 0 is a drag along -V_a), and for beta = 0 the body
force is ``(X_a cos a - Z_a sin a, Y_a, X_a sin a + Z_a cos a)`` as in eq (31). At
``V_a = 0``: alpha = beta = 0 and Q = 0 (no force; the viscous moment remains).

Choices shared with the longitudinal module: the viscous terms of eq (3) act on the
air-relative rate Omega_a = Omega - Omega_w, and the quadratic one is ``K2 Omega_a|Omega_a|``
componentwise so that it opposes the rotation. eq (4) has the roll angle phi in C_Y, C_Z, C_l
as printed (phi is the body's RPY roll from R; it is 0 in the longitudinal plane).

Everything broadcasts over leading batch dimensions (vectors ``(..., 3)``).
"""

from __future__ import annotations

import numpy as np

from airship_gym.airship.aerodynamics import aerodynamic_coefficients, dynamic_pressure
from airship_gym.airship.parameters import AirshipParameters


def wind_axes(V_a: np.ndarray) -> tuple[np.ndarray, np.ndarray, np.ndarray, np.ndarray]:
    """``(airspeed, alpha, beta, R_ab)`` for the air-relative body velocity ``V_a``.

    ``R_ab`` (shape ``(..., 3, 3)``) maps velocity-frame components to body components.
    """
    V_a = np.asarray(V_a, dtype=float)
    u_a, v_a, w_a = V_a[..., 0], V_a[..., 1], V_a[..., 2]
    airspeed = np.sqrt(u_a * u_a + v_a * v_a + w_a * w_a)  # eq (5): |V_a|
    alpha = np.arctan2(w_a, u_a)  # angle of attack (as the longitudinal module)
    beta = np.arctan2(v_a, np.hypot(u_a, w_a))  # sideslip, = asin(v_a/|V_a|)
    ca, sa = np.cos(alpha), np.sin(alpha)
    cb, sb = np.cos(beta), np.sin(beta)
    z = np.zeros_like(ca)
    R_ab = np.stack(
        [
            np.stack([ca * cb, -ca * sb, -sa], axis=-1),
            np.stack([sb, cb, z], axis=-1),
            np.stack([sa * cb, -sa * sb, ca], axis=-1),
        ],
        axis=-2,
    )
    return airspeed, alpha, beta, R_ab


def aerodynamic_coefficients_6dof(
    params: AirshipParameters,
    alpha: np.ndarray,
    beta: np.ndarray,
    phi: np.ndarray,
    u_delta: np.ndarray,
) -> tuple[np.ndarray, ...]:
    """``(C_X, C_Y, C_Z, C_l, C_m, C_n)`` of eq (4) with the control-surface terms.

    ``u_delta = (u_dea, u_ded, u_dra, u_drd)`` [rad], last axis of length 4 (section 2.2).
    """
    u_delta = np.asarray(u_delta, dtype=float)
    u_ea, u_ed, u_ra, u_rd = (u_delta[..., i] for i in range(4))
    C_X, C_Y, C_Z, C_l, C_m, C_n = aerodynamic_coefficients(params, alpha, beta, phi)
    C_Y = C_Y + params.C_Ydelta * u_ra  # eq (4): C_Y += C_Ydelta u_dra
    C_Z = C_Z + params.C_Zdelta * u_ea  # eq (4): C_Z += C_Zdelta u_dea
    C_l = C_l + params.C_ldelta * (u_rd + u_ed)  # eq (4): C_l += C_ldelta (u_drd + u_ded)
    C_m = C_m + params.C_mdelta * u_ea  # eq (4): C_m += C_mdelta u_dea
    C_n = C_n + params.C_ndelta * u_ra  # eq (4): C_n += C_ndelta u_dra
    return C_X, C_Y, C_Z, C_l, C_m, C_n


def aerodynamics_6dof(
    params: AirshipParameters,
    V_a: np.ndarray,
    Omega_a: np.ndarray,
    phi: np.ndarray,
    u_delta: np.ndarray,
) -> tuple[np.ndarray, np.ndarray]:
    """Body-frame aerodynamic force ``R_ab F_A`` [N] and moment ``M_A`` [N m] (eqs 1-5).

    ``V_a = V - V_w`` and ``Omega_a = Omega - Omega_w`` are body-frame air-relative rates.
    """
    Omega_a = np.asarray(Omega_a, dtype=float)
    airspeed, alpha, beta, R_ab = wind_axes(V_a)
    Q = dynamic_pressure(params, airspeed)  # eq (5): Q = 0.5 rho |V_a|^2
    C_X, C_Y, C_Z, C_l, C_m, C_n = aerodynamic_coefficients_6dof(params, alpha, beta, phi, u_delta)
    area = params.volume ** (2.0 / 3.0)  # eq (1): reference area A^(2/3)
    C_X, C_Y, C_Z, C_l, C_m, C_n = np.broadcast_arrays(C_X, C_Y, C_Z, C_l, C_m, C_n)
    F_wind = (Q * area)[..., None] * np.stack([C_X, C_Y, C_Z], axis=-1)  # eq (1), velocity frame
    F_body = np.einsum("...ij,...j->...i", R_ab, F_wind)  # eq (16)/(23): R_ab F_A
    # eq (3): M_A = Q A [C_l C_m C_n] + K1 Omega_a + K2 Omega_a|Omega_a| (signed, see module doc)
    M_A = (
        (Q * params.volume)[..., None] * np.stack([C_l, C_m, C_n], axis=-1)
        + np.asarray(params.K1) * Omega_a
        + np.asarray(params.K2) * Omega_a * np.abs(Omega_a)
    )
    return F_body, M_A
