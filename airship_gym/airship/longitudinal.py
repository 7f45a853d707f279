"""Longitudinal airship model with ballast and balloonet: eq (31) of Liu, Wu & Hu (2010).

Eq (31) is model (23) (``r_q = 0``) restricted to the vertical plane, plus the inertial
position from eq (6). Frames and signs: :mod:`airship_gym.airship.parameters`.

State ``x`` (:data:`STATE_NAMES`; the first 9 are x1 of eq 51)::

    theta, q, u, w, r_y1, r_y3, Gamma_y1, Gamma_y3, m_q, b1, b3

pitch [rad], pitch rate [rad/s], body velocity forward/down [m/s], ballast position [m],
ballast momentum in the body frame [kg m/s], balloonet mass [kg], inertial position
(b1 forward-horizontal, b3 down) [m].

Input (:data:`INPUT_NAMES`, eqs 20-21): ``u_y1, u_y3`` = dGamma_y/dt [N] (body-frame rate
of the ballast momentum) and ``u_b`` = dm_q/dt [kg/s].

Wind sample (:data:`WIND_NAMES`, body frame, ``None`` = still air)::

    u_w, w_w, q_w, du_w, dw_w, dq_w

the wind velocity and pitch rate in body axes and their time derivatives *as seen in the body
frame* (so a wind that is uniform and constant in the inertial frame has du_w = -q w_w,
dw_w = q u_w, q_w = dq_w = 0). ``q_w`` only enters the viscous damping (see
:mod:`airship_gym.airship.aerodynamics`); in the plane, the J_wf Omega_w x Omega term of (23)
vanishes.

Everything broadcasts over leading batch dimensions: ``x`` of shape (11,) or (N, 11),
``inputs`` (3,) or (N, 3), ``wind`` (6,) or (N, 6); a (11,) state gives bitwise the row of a
(1, 11) batch.

Modelling notes (the paper's, kept): M = M_f + m_j I excludes the balloonet mass (r_q = 0 and
the paper sets T_q = 0, section 2.5), so m_q enters only through the net heaviness
m_bar = m_j + m_q + m_y - m_w; the momentum carried by the air pumped into the balloonet is
neglected.

Wind Munk moment -- a deliberate deviation from the print, selectable by
``params.wind_munk_moment``. Eq (23)'s (M V - M_wf V_w) x V equals
(M_f V_a) x V_a + (M_wf V_a) x V_w. The second part makes the pitch equation depend on the
wind even when the wind is uniform and constant, which is not Galilean invariant (a frame
moving with such a wind is inertial, so only V_a may matter; the translational equations *are*
invariant). With Table 1 and |V_w| = 0.5 m/s at V_a = 2 m/s it is up to ~1800 N m
(~0.12 rad/s^2 in q'), and it would make the physical wind trim (the still-air design at the
air-relative velocity) a non-equilibrium. Default ``"air-relative"``: the Munk moment of the
air-relative velocity, e2 of (M_f V_a) x V_a = (M_f3 - M_f1) u_a w_a (rigid-body m_j V x V
vanishes, and a uniform steady flow exerts no further moment). ``"paper"``: the printed form
(with its Y_q typo fixed). tests/test_airship_longitudinal.py::test_uniform_wind_is_moving_air
pins both.

One source of truth: :func:`generalized_forces` and :func:`force_mode_rates` are written
once, generic over Python floats and numpy arrays (:class:`~airship_gym.airship.aerodynamics.
MathOps`), on the components of the state and the constants :func:`longitudinal_constants`;
the public array functions below call their Python source with ``ARRAY_MATH``
(:func:`~airship_gym.jit.python_function`), the glide task's compiled step
(:mod:`airship_gym.tasks.glide`) inlines them with ``COMPILED_MATH``. cos/sin(theta) are
passed in (computed once per stage) and hypot/atan2 of the air velocity evaluated once.
"""

from __future__ import annotations

import functools
from typing import Any, NamedTuple

import numpy as np

from airship_gym.airship.aerodynamics import (
    ARRAY_MATH,
    AeroConstants,
    MathOps,
    aero_constants,
    aero_from_air_data,
)
from airship_gym.airship.parameters import AirshipParameters
from airship_gym.jit import jit, python_function

STATE_NAMES = (
    "theta", "q", "u", "w", "r_y1", "r_y3", "Gamma_y1", "Gamma_y3", "m_q", "b1", "b3",
)
INPUT_NAMES = ("u_y1", "u_y3", "u_b")
WIND_NAMES = ("u_w", "w_w", "q_w", "du_w", "dw_w", "dq_w")


class LongitudinalConstants(NamedTuple):
    """Python floats of eq (31) and eq (33) (from the parameters; see :func:`_coupling`)."""

    m_y: float
    M1: float
    M3: float
    Mwf1: float
    Mwf3: float
    Jwf2: float
    J2: float
    g: float
    m_j: float
    m_w: float
    dMf: float  # M_f3 - M_f1 (the air-relative Munk moment)
    paper_munk: bool  # params.wind_munk_moment == "paper"
    d1: float  # eq (33)
    d3: float
    aero: AeroConstants
    # reciprocals: the eq (35)-(37) rates multiply by them (transformed.py; eq 31 divides as
    # printed, bitwise equal to the numpy helpers of eq 32)
    inv_m_y: float
    inv_M1: float
    inv_M3: float
    inv_J2: float


@functools.lru_cache(maxsize=64)
def longitudinal_constants(params: AirshipParameters) -> LongitudinalConstants:
    """:class:`LongitudinalConstants` of ``params`` (cached: the parameters are frozen)."""
    m_y, M, Mwf = params.m_y, params.M, params.M_wf
    M1, M3 = float(M[0]), float(M[2])
    return LongitudinalConstants(
        float(m_y), M1, M3, float(Mwf[0]), float(Mwf[2]), float(params.J_wf[1]),
        float(params.J[1]), float(params.g), float(params.m_j), float(params.m_w),
        float(params.M_f[2] - params.M_f[0]), params.wind_munk_moment == "paper",
        (m_y + M1) / (m_y * M1), (m_y + M3) / (m_y * M3),  # eq (33): d1, d3
        aero_constants(params), 1.0 / float(m_y), 1.0 / M1, 1.0 / M3, 1.0 / float(params.J[1]),
    )


@jit(inline=True)
def generalized_forces(
    c: Any, s: Any, q: Any, u: Any, w: Any, r_y1: Any, r_y3: Any, G1: Any, G3: Any, m_q: Any,
    wind: tuple[Any, ...], k: LongitudinalConstants, ops: MathOps,
) -> tuple[Any, Any, Any]:
    """``(X_u, X_w, Y_q)`` of eq (31), generic over floats and arrays.

    ``c, s`` = cos, sin(theta); ``wind`` = the body-frame sample ``(u_w, w_w, q_w, du_w,
    dw_w, dq_w)`` (:data:`WIND_NAMES`).
    """
    m_y, M1, M3, Mwf1, Mwf3, Jwf2, _, g, m_j, m_w, dMf, paper_munk, _, _, aero, _, _, _, _ = k
    u_w, w_w, q_w, du_w, dw_w, dq_w = wind
    u_a = u - u_w  # section 2.2: V_a = V - V_w
    w_a = w - w_w
    V_a = ops.hypot(u_a, w_a)
    # alpha = atan2(w_a, u_a), positive with the relative wind from below; at V_a = 0 alpha = 0
    X_a, Z_a, M_a = aero_from_air_data(V_a, ops.atan2(w_a, u_a), q - q_w, aero, ops)
    ca, sa = ops.direction(u_a, w_a, V_a)  # cos, sin of alpha
    mg = (m_j + m_q + m_y - m_w) * g  # section 2.5: m_bar = m_j + m_q + m_y - m_w varies with m_q

    # eq (31): X_u; aero rotated from the velocity frame (R_ab F_A), gravity-buoyancy m_bar g R^T k
    X_u = (-M3 * w * q + Mwf3 * w_w * q - G3 * q + Mwf1 * du_w
           + X_a * ca - Z_a * sa - mg * s)
    # eq (31): X_w
    X_w = (M1 * u * q - Mwf1 * u_w * q + G1 * q + Mwf3 * dw_w
           + X_a * sa + Z_a * ca + mg * c)
    # eq (31): Y_q. paper typo: the print has "+ M_wf1 u_w u"; the e2 component of
    # (M V - M_wf V_w) x V (eq 23) is (M3 w - M_wf3 w_w) u - (M1 u - M_wf1 u_w) w, so the
    # term is + M_wf1 u_w w.
    if paper_munk:
        munk = (M3 - M1) * u * w - Mwf3 * w_w * u + Mwf1 * u_w * w
    else:  # deviation (module docstring): e2 of (M_f V_a) x V_a, Galilean invariant
        munk = dMf * u_a * w_a
    Y_q = (munk + Jwf2 * dq_w + M_a
           - (r_y1 * G1 + r_y3 * G3) * q - m_y * g * (r_y3 * s + r_y1 * c))
    return X_u, X_w, Y_q


@jit(inline=True)
def force_mode_rates(
    c: Any, s: Any, q: Any, u: Any, w: Any, r_y1: Any, r_y3: Any, G1: Any, G3: Any, m_q: Any,
    u_y1: Any, u_y3: Any, wind: tuple[Any, ...], k: LongitudinalConstants, ops: MathOps,
) -> tuple[Any, ...]:
    """``(q', u', w', r_y1', r_y3', b1', b3')`` of eq (31) (the other rates are states or
    inputs), generic over floats and arrays; arguments as :func:`generalized_forces`."""
    m_y, M1, M3, J2 = k.m_y, k.M1, k.M3, k.J2
    X_u, X_w, Y_q = generalized_forces(c, s, q, u, w, r_y1, r_y3, G1, G3, m_q, wind, k, ops)
    return (
        (Y_q + (r_y1 * u_y3 - r_y3 * u_y1)) / J2,  # eq (31): q' = (Y_q + Y'_q)/J2
        (X_u - u_y1) / M1,  # eq (31): u' = (X_u - u_y1)/M1
        (X_w - u_y3) / M3,  # eq (31): w' = (X_w - u_y3)/M3
        G1 / m_y - u - r_y3 * q,  # eq (31): r_y1' = Gamma_y1/m_y - u - r_y3 q
        G3 / m_y - w + r_y1 * q,  # eq (31): r_y3' = Gamma_y3/m_y - w + r_y1 q
        u * c + w * s, -u * s + w * c,  # eq (6): b' = R V (b3 down)
    )


STILL_AIR = (0.0, 0.0, 0.0, 0.0, 0.0, 0.0)
"""The body-frame wind sample of still air."""


def _as_rows(name: str, value: np.ndarray, width: int) -> np.ndarray:
    """``value`` as a float array whose last axis has ``width`` entries, else ValueError."""
    arr = np.asarray(value, dtype=float)
    if arr.ndim == 0 or arr.shape[-1] != width:
        raise ValueError(f"{name} must have shape ({width},) or (N, {width}), got {arr.shape}")
    return arr


def _stack(*columns: np.ndarray) -> np.ndarray:
    """Stack per-component arrays (or scalars) into rows along a last axis."""
    return np.stack(np.broadcast_arrays(*columns), axis=-1)


def _wind_columns(wind: np.ndarray | None) -> tuple:
    if wind is None:
        return STILL_AIR
    wind = _as_rows("wind", wind, len(WIND_NAMES))
    return tuple(wind[..., i] for i in range(len(WIND_NAMES)))


def position_rate(theta: np.ndarray, u: np.ndarray, w: np.ndarray) -> tuple:
    """Inertial velocity ``(db1, db3)`` [m/s] of the centre of buoyancy (eq 6, b3 down)."""
    c, s = np.cos(theta), np.sin(theta)
    # eq (6): b' = R V, R = rotation by theta about e2 (nose-up positive, e3/k down)
    return u * c + w * s, -u * s + w * c


def ballast_velocity(x: np.ndarray, params: AirshipParameters) -> tuple:
    """Ballast velocity relative to the body ``(dr_y1, dr_y3)`` [m/s] (eq 31, kinematic lines)."""
    x = _as_rows("x", x, len(STATE_NAMES))
    q, u, w, r_y1, r_y3, G1, G3 = (x[..., i] for i in (1, 2, 3, 4, 5, 6, 7))
    dr_y1 = G1 / params.m_y - u - r_y3 * q  # eq (31): r_y1' = Gamma_y1/m_y - u - r_y3 q
    dr_y3 = G3 / params.m_y - w + r_y1 * q  # eq (31): r_y3' = Gamma_y3/m_y - w + r_y1 q
    return dr_y1, dr_y3


def longitudinal_forces(
    x: np.ndarray, params: AirshipParameters, wind: np.ndarray | None = None
) -> tuple:
    """Generalized forces ``(X_u, X_w, Y_q)`` of eq (31) [N, N, N m] (no control inputs)."""
    x = _as_rows("x", x, len(STATE_NAMES))
    theta, q, u, w, r_y1, r_y3, G1, G3, m_q = (x[..., i] for i in range(9))
    return python_function(generalized_forces)(
        np.cos(theta), np.sin(theta), q, u, w, r_y1, r_y3, G1, G3, m_q, _wind_columns(wind),
        longitudinal_constants(params), ARRAY_MATH,
    )


def longitudinal_rhs(
    x: np.ndarray,
    inputs: np.ndarray,
    params: AirshipParameters,
    wind: np.ndarray | None = None,
) -> np.ndarray:
    """Time derivative of the eq-(31) state, same shape as ``x`` broadcast with ``inputs``."""
    x = _as_rows("x", x, len(STATE_NAMES))
    inputs = _as_rows("inputs", inputs, len(INPUT_NAMES))
    theta, q, u, w, r_y1, r_y3, G1, G3, m_q = (x[..., i] for i in range(9))
    u_y1, u_y3, u_b = (inputs[..., i] for i in range(3))
    dq, du, dw, dr_y1, dr_y3, db1, db3 = python_function(force_mode_rates)(
        np.cos(theta), np.sin(theta), q, u, w, r_y1, r_y3, G1, G3, m_q, u_y1, u_y3,
        _wind_columns(wind), longitudinal_constants(params), ARRAY_MATH,
    )
    # eq (31): theta' = q, Gamma_y' = u_y, m_q' = u_b
    return _stack(q, dq, du, dw, dr_y1, dr_y3, u_y1, u_y3, u_b, db1, db3)
