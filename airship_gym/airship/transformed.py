"""Feedback-transformed longitudinal model, eqs (32)-(38) of Liu, Wu & Hu (2010).

The ballast force (u_y1, u_y3) of eq (31) is replaced by the ballast acceleration relative to
the body, U_y = r_y'' (eq 34 gives the force that realises it), and the balloonet rate u_b by
its acceleration U_b = m_q'' (eq 29).

State ``z`` (:data:`TRANSFORMED_STATE_NAMES`)::

    theta, q, u, w, r_y1, r_y3, rdot_y1, rdot_y3, m_q, mdot_q, b1, b3

Input ``U`` (:data:`TRANSFORMED_INPUT_NAMES`): ``U_y1, U_y3`` [m/s^2], ``U_b`` [kg/s^2].
Wind: as :func:`airship_gym.airship.longitudinal.longitudinal_rhs`. Shapes broadcast over a
leading batch dimension.

Derivation (eq 32 with eq 31 substituted; the print's signs corrected):
r_y'' = -P_y + C u_y with

    C = [[d1 + b3, -s], [-s, d3 + b1]]               (paper typo: off-diagonal printed +s)
    P_y1 = X_u/M1 + rdot_y3 q + r_y3 Y_q/J2          (paper typo: printed "X_u  rdot_y3 q ..."
    P_y3 = X_w/M3 - rdot_y1 q - r_y1 Y_q/J2           with X_w/M1 in the second row)

b1 = r_y1^2/J2, b3 = r_y3^2/J2, s = r_y1 r_y3/J2, d_i = (m_y + M_i)/(m_y M_i); the u_y1 terms
come from u' (+u_y1/M1), Gamma_y1' (+u_y1/m_y) and r_y3 q' (+r_y3^2 u_y1/J2); the cross term
from r_y3 q' (-r_y3 r_y1 u_y3/J2), hence -s.

:func:`acceleration_mode_rates` is written once, generic over floats and arrays (as
:func:`airship_gym.airship.longitudinal.force_mode_rates`): :func:`transformed_rhs` runs it on
numpy columns (through :func:`~airship_gym.jit.python_function`), the glide task's compiled
step on one state (:mod:`airship_gym.tasks.glide`).
"""

from __future__ import annotations

from typing import Any

import numpy as np

from airship_gym.airship.aerodynamics import ARRAY_MATH, MathOps
from airship_gym.airship.longitudinal import (
    STATE_NAMES,
    LongitudinalConstants,
    _as_rows,
    _stack,
    _wind_columns,
    ballast_velocity,
    generalized_forces,
    longitudinal_constants,
    longitudinal_forces,
)
from airship_gym.airship.parameters import AirshipParameters
from airship_gym.jit import jit, python_function

TRANSFORMED_STATE_NAMES = (
    "theta", "q", "u", "w", "r_y1", "r_y3", "rdot_y1", "rdot_y3", "m_q", "mdot_q", "b1", "b3",
)
TRANSFORMED_INPUT_NAMES = ("U_y1", "U_y3", "U_b")


def to_transformed_state(
    x: np.ndarray, params: AirshipParameters, mdot_q: np.ndarray | float = 0.0
) -> np.ndarray:
    """Eq-(31) state -> transformed state; ``mdot_q`` (= u_b) is not in x, so it is passed."""
    x = _as_rows("x", x, len(STATE_NAMES))
    dr_y1, dr_y3 = ballast_velocity(x, params)  # eq (31) kinematic lines
    c = [x[..., i] for i in range(len(STATE_NAMES))]
    return _stack(*c[:6], dr_y1, dr_y3, c[8], mdot_q, c[9], c[10])


def from_transformed_state(z: np.ndarray, params: AirshipParameters) -> np.ndarray:
    """Transformed state -> eq-(31) state (``mdot_q`` is dropped: it is eq 31's input u_b)."""
    z = _as_rows("z", z, len(TRANSFORMED_STATE_NAMES))
    theta, q, u, w, r_y1, r_y3, dr_y1, dr_y3, m_q, _, b1, b3 = (
        z[..., i] for i in range(len(TRANSFORMED_STATE_NAMES))
    )
    # eq (11)/(17) in the plane: Gamma_y = m_y (V + r_y' + Omega x r_y)
    G1 = params.m_y * (u + dr_y1 + r_y3 * q)
    G3 = params.m_y * (w + dr_y3 - r_y1 * q)
    return _stack(theta, q, u, w, r_y1, r_y3, G1, G3, m_q, b1, b3)


def _coupling(r_y1: np.ndarray, r_y3: np.ndarray, params: AirshipParameters) -> tuple:
    """``(b1, b3, s, d1, d3, det C)`` of eq (33)."""
    m_y, M1, M3, J2 = params.m_y, params.M[0], params.M[2], params.J[1]
    b1 = r_y1 * r_y1 / J2  # eq (33): b1
    b3 = r_y3 * r_y3 / J2  # eq (33): b3
    s = r_y1 * r_y3 / J2  # eq (33): s
    d1 = (m_y + M1) / (m_y * M1)  # eq (33): d1
    d3 = (m_y + M3) / (m_y * M3)  # eq (33): d3
    det = (d1 + b3) * (d3 + b1) - s * s  # |C| (= d1 d3 + d1 b1 + d3 b3 > 0: C invertible)
    return b1, b3, s, d1, d3, det


def force_from_acceleration(
    x: np.ndarray, U: np.ndarray, params: AirshipParameters, wind: np.ndarray | None = None
) -> tuple:
    """Ballast force ``(u_y1, u_y3)`` [N] giving r_y'' = (U_y1, U_y3) in eq (31) (eq 34).

    ``x`` is the eq-(31) state; ``U`` has last axis (U_y1, U_y3[, U_b]).
    """
    x = _as_rows("x", x, len(STATE_NAMES))
    U = np.asarray(U, dtype=float)
    if U.ndim == 0 or U.shape[-1] not in (2, 3):
        raise ValueError(f"U must have shape (2,), (3,), (N, 2) or (N, 3), got {U.shape}")
    q, r_y1, r_y3 = x[..., 1], x[..., 4], x[..., 5]
    X_u, X_w, Y_q = longitudinal_forces(x, params, wind)
    dr_y1, dr_y3 = ballast_velocity(x, params)
    J2 = params.J[1]
    # eq (33), corrected (module docstring): drift P_y
    P1 = X_u / params.M[0] + dr_y3 * q + r_y3 * Y_q / J2
    P3 = X_w / params.M[2] - dr_y1 * q - r_y1 * Y_q / J2
    b1, b3, s, d1, d3, det = _coupling(r_y1, r_y3, params)
    e1, e3 = P1 + U[..., 0], P3 + U[..., 1]
    # eq (34): u_y = C^-1 (U_y + P_y); paper typo: printed -s off-diagonal, C^-1 has +s
    u_y1 = ((d3 + b1) * e1 + s * e3) / det
    u_y3 = (s * e1 + (d1 + b3) * e3) / det
    return u_y1, u_y3


@jit(inline=True)
def acceleration_mode_rates(
    c: Any, s: Any, q: Any, u: Any, w: Any, r_y1: Any, r_y3: Any, dr_y1: Any, dr_y3: Any,
    m_q: Any, U1: Any, U3: Any, wind: tuple[Any, ...], k: LongitudinalConstants, ops: MathOps,
) -> tuple[Any, Any, Any, Any, Any]:
    """``(q', u', w', b1', b3')`` of the transformed model (eqs 35-38; the other rates are
    states or inputs, eq 38), generic over floats and arrays. ``c, s`` = cos, sin(theta);
    ``wind`` the body-frame sample (:data:`~airship_gym.airship.longitudinal.WIND_NAMES`)."""
    m_y, d1, d3 = k.m_y, k.d1, k.d3
    # x / M is written x * (1/M) (LongitudinalConstants' reciprocals, one 1/|C| per call)
    inv_m_y, inv_M1, inv_M3, inv_J2 = k.inv_m_y, k.inv_M1, k.inv_M3, k.inv_J2
    # eq (11)/(17) in the plane: Gamma_y = m_y (V + r_y' + Omega x r_y)
    G1 = m_y * (u + dr_y1 + r_y3 * q)
    G3 = m_y * (w + dr_y3 - r_y1 * q)
    X_u, X_w, Y_q = generalized_forces(c, s, q, u, w, r_y1, r_y3, G1, G3, m_q, wind, k, ops)
    b1 = r_y1 * r_y1 * inv_J2  # eq (33): b1 = r_y1^2 / J2
    b3 = r_y3 * r_y3 * inv_J2  # eq (33): b3 = r_y3^2 / J2
    sc = r_y1 * r_y3 * inv_J2  # eq (33): s = r_y1 r_y3 / J2
    det = (d1 + b3) * (d3 + b1) - sc * sc  # |C| (= d1 d3 + d1 b1 + d3 b3 > 0)
    inv_det = 1.0 / det
    a1 = dr_y3 * q + U1  # recurring group (r_y3' q + U_y1)
    a3 = dr_y1 * q - U3  # recurring group (r_y1' q - U_y3)
    # eq (35); paper typo: the print has +s/M3 X_w and -s(r_y1' q - U_y3) (sign of the
    # off-diagonal of C, see module docstring; derived from (31) with (34) substituted)
    du = ((d3 + m_y * d3 * b3 + b1) * inv_m_y * X_u - sc * inv_M3 * X_w
          - d3 * r_y3 * inv_J2 * Y_q - (d3 + b1) * a1 + sc * a3) * (inv_M1 * inv_det)
    # eq (36); paper typo: the print has +s/M1 X_u and +s(r_y3' q + U_y1) (same reason)
    dw = (-sc * inv_M1 * X_u + (d1 + m_y * d1 * b1 + b3) * inv_m_y * X_w
          + d1 * r_y1 * inv_J2 * Y_q + (d1 + b3) * a3 - sc * a1) * (inv_M3 * inv_det)
    # eq (37), as printed
    dq = (-d3 * r_y3 * inv_M1 * X_u + d1 * r_y1 * inv_M3 * X_w + d1 * d3 * Y_q
          - d1 * r_y1 * a3 - d3 * r_y3 * a1) * (inv_J2 * inv_det)
    return dq, du, dw, u * c + w * s, -u * s + w * c  # eq (6): b' = R V


def transformed_rhs(
    z: np.ndarray, U: np.ndarray, params: AirshipParameters, wind: np.ndarray | None = None
) -> np.ndarray:
    """Time derivative of the transformed state (closed forms 35-38), shape of ``z``."""
    z = _as_rows("z", z, len(TRANSFORMED_STATE_NAMES))
    U = _as_rows("U", U, len(TRANSFORMED_INPUT_NAMES))
    theta, q, u, w, r_y1, r_y3, dr_y1, dr_y3, m_q, dm_q = (z[..., i] for i in range(10))
    U1, U3, Ub = U[..., 0], U[..., 1], U[..., 2]
    dq, du, dw, db1, db3 = python_function(acceleration_mode_rates)(
        np.cos(theta), np.sin(theta), q, u, w, r_y1, r_y3, dr_y1, dr_y3, m_q, U1, U3,
        _wind_columns(wind), longitudinal_constants(params), ARRAY_MATH,
    )
    # eq (38): theta' = q, r_y'' = U_y, m_q'' = U_b
    return _stack(q, dq, du, dw, dr_y1, dr_y3, U1, U3, dm_q, Ub, db1, db3)
