"""6-DOF airship with a moving ballast and a balloonet: eqs (6)-(30) of Liu, Wu & Hu (2010).

The model is the simplified (balloonet at the centre of buoyancy, r_q = 0) model of eq (23)
and its feedback-transformed form (eqs 24-30), both derived again from the Kirchhoff /
Leonard-Graver momentum equations (eqs 13-18) as written out below. Frames and signs:
:mod:`airship_gym.airship.parameters` (body e3 down, inertial k down) and
:mod:`airship_gym.airship.rotations` (RPY); aerodynamics: :mod:`airship_gym.airship.aero_6dof`.

State ``x`` (:data:`STATE_NAMES`, 25 entries)::

    R11 R12 R13 R21 R22 R23 R31 R32 R33   attitude R (body -> inertial), row-major
    b1 b2 b3                              inertial position of the CB [m] (b3 down)
    u v w                                 body velocity V [m/s]
    p q r                                 body angular velocity Omega [rad/s]
    r_y1 r_y2 r_y3                        ballast position in the body [m]
    Gamma_y1 Gamma_y2 Gamma_y3            ballast momentum, body components [kg m/s]
    m_q                                   balloonet mass [kg]

Input (:data:`INPUT_NAMES`, 11 entries; eqs 4, 20, 21)::

    u_dea u_ded u_dra u_drd   (d_el + d_er, d_el - d_er, d_rb + d_rt, d_rb - d_rt) [rad]
    u_p1 u_p2 u_p3            thrust F_p at r_p (params.r_p), body frame [N]
    u_y1 u_y2 u_y3            u_y = dGamma_y/dt (body-frame rate) [N]
    u_b                       dm_q/dt [kg/s]

Wind (:data:`WIND_NAMES`, 12 entries, body frame, ``None`` = still air): V_w, Omega_w and their
time derivatives *as seen in the body frame* (as the longitudinal module's wind sample).

Transformed model (eqs 24-30): state :data:`TRANSFORMED_STATE_NAMES` (Gamma_y replaced by
rdot_y, plus mdot_q) and input :data:`TRANSFORMED_INPUT_NAMES` (u_y, u_b replaced by the
ballast acceleration U_y = r_y'' [m/s^2] and the balloonet acceleration U_b = m_q''
[kg/s^2]).

Derivation (r_q = 0; wind V_w, Omega_w; M = M_f + m_j I, J = J_f + J_j, M_wf, J_wf as in
section 2.5). Kinetic energy eq (13) (T_s + T_y + T_f + T_w, eqs 7-12; T_q = 0 as the paper
sets it for r_q = 0, so m_q has no inertia and enters only the weight m_bar g, like the
longitudinal module). Eq (17) gives the momenta

    Gamma = dT/dV     = M V - M_wf V_w + Gamma_y
    Pi    = dT/dOmega = J Omega - J_wf Omega_w + r_y x Gamma_y
    Gamma_y = dT/drdot_y = m_y (V + rdot_y + Omega x r_y)             (eq 11)

whose inverse is eq (18) with (paper typo: the printed H has five block rows and a stray "M";
derived from the three lines above)

    H = [[ M^-1,   0,           -M^-1                                ],
         [ 0,      J^-1,        -J^-1 r_y^                           ],
         [-M^-1,   r_y^ J^-1,    m_y^-1 + M^-1 - r_y^ J^-1 r_y^      ]],
    U = [[M_wf, 0], [0, J_wf], [0, 0]]   (the wind columns of eq 18).

The body-frame momentum equations eq (16), Gamma' = Gamma x Omega + F_ext and
Pi' = Pi x Omega + Gamma x V + T_ext (F_ext: m_bar g R^T k, R_ab F_A, F_p; T_ext about the CB:
m_y g r_y x R^T k, M_A, r_p x F_p), with Gamma_y' = u_y and
rdot_y x Gamma_y = -(V + Omega x r_y) x Gamma_y give

    M V'     = F_s - u_y,          J Omega' = T_s - r_y x u_y,

with F_s, T_s exactly as printed in eq (23) (no external f_e, iota_fe here). The feedback
transform: eq (24) (paper typo: "Omega^ r" for the Omega' x r_y term) with the above gives

    r_y'' = P + C u_y,   C = m_y^-1 I + M^-1 - r_y^ J^-1 r_y^   (symmetric positive definite),
    P = -M^-1 F0 + r_y^ J^-1 T0 - Omega x rdot_y,

F0, T0 = F_s, T_s without their u_y terms, and u_y = C^-1 (U_y - P) (eqs 25-28). In the plane
C reduces to [[d1 + b3, -s], [-s, d3 + b1]] (eq 33 prints +s; see
:mod:`airship_gym.airship.transformed`).

Wind Munk moment (deviation from the print, selected by ``params.wind_munk_moment`` exactly as
in :mod:`airship_gym.airship.longitudinal`): eq (23)'s (M V - M_wf V_w) x V equals
(M_f V_a) x V_a + (M_wf V_a) x V_w; the second part is not Galilean invariant (a uniform,
steady wind would torque the hull). Default ``"air-relative"``: (M_f V_a) x V_a (Fossen's
added-mass Coriolis moment in a current); ``"paper"``: as printed. The translational equation
as printed *is* invariant for a uniform steady wind (V_w' = V_w x Omega cancels the V_w terms
of M V - M_wf V_w up to (m_j - m_w) V_w x Omega - (m_j - m_w) V_w x Omega = 0), and so are the
ballast terms (Jacobi identity), so nothing else changes. The J_wf Omega_w terms are kept as
printed (they vanish in air that does not rotate).

Attitude: R is integrated as a matrix (eq 6, R' = R Omega^) and projected back onto SO(3)
after every step by :func:`airship_gym.airship.rotations.orthonormalize` (in
:func:`sixdof_step`); the right-hand side itself does not renormalize.

Everything broadcasts over leading batch dimensions: ``x`` (25,) or (N, 25), ``inputs`` (11,)
or (N, 11), ``wind`` (12,) or (N, 12).
"""

from __future__ import annotations

import numpy as np

from airship_gym.airship import longitudinal as _long
from airship_gym.airship import sixdof_rates as _rates
from airship_gym.airship.aerodynamics import ARRAY_MATH
from airship_gym.airship.parameters import AirshipParameters
from airship_gym.airship.rotations import (
    cross,
    hat,
    orthonormalize,
    rotation_from_rpy,
    rpy_from_rotation,
)
from airship_gym.integrators import rk4_step
from airship_gym.jit import python_function

STATE_NAMES = (
    "R11", "R12", "R13", "R21", "R22", "R23", "R31", "R32", "R33",
    "b1", "b2", "b3", "u", "v", "w", "p", "q", "r",
    "r_y1", "r_y2", "r_y3", "Gamma_y1", "Gamma_y2", "Gamma_y3", "m_q",
)
INPUT_NAMES = (
    "u_dea", "u_ded", "u_dra", "u_drd", "u_p1", "u_p2", "u_p3", "u_y1", "u_y2", "u_y3", "u_b",
)
WIND_NAMES = (
    "u_w", "v_w", "w_w", "p_w", "q_w", "r_w",
    "du_w", "dv_w", "dw_w", "dp_w", "dq_w", "dr_w",
)
TRANSFORMED_STATE_NAMES = (
    *STATE_NAMES[:21], "rdot_y1", "rdot_y2", "rdot_y3", "m_q", "mdot_q",
)
TRANSFORMED_INPUT_NAMES = (*INPUT_NAMES[:7], "U_y1", "U_y2", "U_y3", "U_b")

# slices of the state vector (shared by both forms up to index 24)
_R, _B, _V, _OM, _RY, _GY, _MQ = (
    slice(0, 9), slice(9, 12), slice(12, 15), slice(15, 18), slice(18, 21), slice(21, 24), 24,
)


def _rows(name: str, value: np.ndarray, width: int) -> np.ndarray:
    arr = np.asarray(value, dtype=float)
    if arr.ndim == 0 or arr.shape[-1] != width:
        raise ValueError(f"{name} must have shape ({width},) or (N, {width}), got {arr.shape}")
    return arr


def _mv(A: np.ndarray, v: np.ndarray) -> np.ndarray:
    return np.einsum("...ij,...j->...i", A, v)


def _wind(wind: np.ndarray | None, like: np.ndarray) -> tuple[np.ndarray, ...]:
    """``(V_w, Omega_w, dV_w, dOmega_w)``, zeros for still air."""
    if wind is None:
        z = np.zeros_like(like)
        return z, z, z, z
    wind = _rows("wind", wind, len(WIND_NAMES))
    return wind[..., 0:3], wind[..., 3:6], wind[..., 6:9], wind[..., 9:12]


def attitude(x: np.ndarray) -> np.ndarray:
    """The rotation matrix R (body -> inertial), shape ``(..., 3, 3)``."""
    x = np.asarray(x, dtype=float)
    return x[..., _R].reshape(*x.shape[:-1], 3, 3)


def attitude_rpy(x: np.ndarray) -> tuple[np.ndarray, np.ndarray, np.ndarray]:
    """RPY angles ``(phi, theta, psi)`` [rad] of the state's attitude (output only)."""
    return rpy_from_rotation(attitude(x))


def _batch(*arrays: np.ndarray) -> tuple[int, ...]:
    return np.broadcast_shapes(*(np.shape(a)[:-1] for a in arrays))


def make_state(
    params: AirshipParameters,
    rpy: np.ndarray = (0.0, 0.0, 0.0),
    b: np.ndarray = (0.0, 0.0, 0.0),
    V: np.ndarray = (0.0, 0.0, 0.0),
    Omega: np.ndarray = (0.0, 0.0, 0.0),
    r_y: np.ndarray = (0.0, 0.0, 3.0),
    rdot_y: np.ndarray = (0.0, 0.0, 0.0),
    m_q: float | np.ndarray = 0.0,
) -> np.ndarray:
    """Assemble a 6-DOF state from physical pieces (vectors broadcast over a batch).

    ``rpy = (phi, theta, psi)`` [rad]; the ballast momentum follows from its body-relative
    velocity ``rdot_y`` (eq 11).
    """
    rpy, b, V, Omega, r_y, rdot_y = (
        np.asarray(a, dtype=float) for a in (rpy, b, V, Omega, r_y, rdot_y)
    )
    m_q = np.asarray(m_q, dtype=float)[..., None]
    batch = _batch(rpy, b, V, Omega, r_y, rdot_y, m_q)
    R = rotation_from_rpy(rpy[..., 0], rpy[..., 1], rpy[..., 2])
    G_y = ballast_momentum(V, Omega, r_y, rdot_y, params)
    parts = [R.reshape(*R.shape[:-2], 9), b, V, Omega, r_y, G_y, m_q]
    return np.concatenate(
        [np.broadcast_to(p, (*batch, p.shape[-1])) for p in parts], axis=-1
    )


def ballast_momentum(
    V: np.ndarray, Omega: np.ndarray, r_y: np.ndarray, rdot_y: np.ndarray,
    params: AirshipParameters,
) -> np.ndarray:
    """Gamma_y = m_y (V + rdot_y + Omega x r_y) (eqs 11, 17)."""
    return params.m_y * (np.asarray(V) + np.asarray(rdot_y) + cross(Omega, r_y))


def ballast_velocity(x: np.ndarray, params: AirshipParameters) -> np.ndarray:
    """rdot_y = Gamma_y/m_y - V + r_y x Omega (eq 23: V_y), body frame [m/s]."""
    x = np.asarray(x, dtype=float)
    V, Om, r_y, G_y = x[..., _V], x[..., _OM], x[..., _RY], x[..., _GY]
    return G_y / params.m_y - V + cross(r_y, Om)  # eq (23): V_y = Gamma_y/m_y - V + r_y^ Omega


def _columns(a: np.ndarray) -> tuple[np.ndarray, ...]:
    """The components of ``a`` (last axis) as a tuple of arrays (or floats)."""
    return tuple(np.moveaxis(np.asarray(a, dtype=float), -1, 0))


def _wind_columns(wind: np.ndarray | None, like: np.ndarray) -> tuple:
    if wind is None:
        return (0.0,) * len(WIND_NAMES)
    return _columns(_rows("wind", wind, len(WIND_NAMES)))


def _stacked(cols: tuple, like: np.ndarray) -> np.ndarray:
    """Components back along a last axis, broadcast to ``like``'s batch."""
    cols = np.broadcast_arrays(*cols, like[..., 0])[:-1]
    return np.stack(cols, axis=-1)


def _broadcast_pair(x: np.ndarray, u: np.ndarray) -> tuple[np.ndarray, np.ndarray]:
    batch = _batch(x, u)
    return np.broadcast_to(x, (*batch, x.shape[-1])), np.broadcast_to(u, (*batch, u.shape[-1]))


def sixdof_rhs(
    x: np.ndarray,
    inputs: np.ndarray,
    params: AirshipParameters,
    wind: np.ndarray | None = None,
    *,
    aerodynamics: bool = True,
    gravity: bool = True,
) -> np.ndarray:
    """Time derivative of the 6-DOF state (eq 23), shape of ``x`` broadcast with ``inputs``:
    :func:`airship_gym.airship.sixdof_rates.force_form_rates` on numpy columns.

    ``aerodynamics=False`` drops R_ab F_A and M_A (with the viscous damping);
    ``gravity=False`` drops gravity and buoyancy (m_bar g and the ballast's moment). Both off
    leaves the Kirchhoff (body-fluid-ballast) dynamics, used to check conservation laws.
    """
    x, inputs = _broadcast_pair(
        _rows("x", x, len(STATE_NAMES)), _rows("inputs", inputs, len(INPUT_NAMES))
    )
    cols = python_function(_rates.force_form_rates)(
        _columns(x), _columns(inputs), _rates.sixdof_constants(params),
        _wind_columns(wind, x), aerodynamics, gravity, ARRAY_MATH)
    return _stacked(cols, x)


# --------------------------------------------------------------------------------------------
# Feedback-transformed model, eqs (24)-(30)


def to_transformed_state(
    x: np.ndarray, params: AirshipParameters, mdot_q: np.ndarray | float = 0.0
) -> np.ndarray:
    """Force-form state -> transformed state (Gamma_y -> rdot_y; ``mdot_q`` = u_b is passed)."""
    x = _rows("x", x, len(STATE_NAMES))
    mdot = np.broadcast_to(np.asarray(mdot_q, dtype=float), x.shape[:-1])[..., None]
    return np.concatenate([x[..., :21], ballast_velocity(x, params), x[..., 24:25], mdot], -1)


def from_transformed_state(z: np.ndarray, params: AirshipParameters) -> np.ndarray:
    """Transformed state -> force-form state (mdot_q dropped: it is the force form's u_b)."""
    z = _rows("z", z, len(TRANSFORMED_STATE_NAMES))
    G_y = ballast_momentum(z[..., _V], z[..., _OM], z[..., _RY], z[..., 21:24], params)
    return np.concatenate([z[..., :21], G_y, z[..., 24:25]], axis=-1)  # eq (11)


def ballast_coupling(r_y: np.ndarray, params: AirshipParameters) -> np.ndarray:
    """C(x) of eq (25) for r_q = 0: m_y^-1 I + M^-1 - r_y^ J^-1 r_y^, shape ``(..., 3, 3)``."""
    r_y = np.asarray(r_y, dtype=float)
    rh = hat(r_y)
    J_inv = 1.0 / np.asarray(params.J)
    C = np.diag(1.0 / params.m_y + 1.0 / np.asarray(params.M)) - (rh * J_inv) @ rh
    return C


def ballast_force_for_acceleration(
    x: np.ndarray,
    U_y: np.ndarray,
    u_delta: np.ndarray,
    u_p: np.ndarray,
    params: AirshipParameters,
    wind: np.ndarray | None = None,
    *,
    aerodynamics: bool = True,
    gravity: bool = True,
) -> np.ndarray:
    """Ballast force u_y [N] that gives r_y'' = U_y in the force-form state ``x`` (eq 26/28):
    :func:`airship_gym.airship.sixdof_rates.ballast_force` on numpy columns."""
    x = _rows("x", x, len(STATE_NAMES))
    z = to_transformed_state(x, params)
    U_y, u_delta, u_p = (np.asarray(a, dtype=float) for a in (U_y, u_delta, u_p))
    batch = _batch(z, U_y, u_delta, u_p)
    inputs = np.concatenate([np.broadcast_to(a, (*batch, a.shape[-1]))
                             for a in (u_delta, u_p, U_y, np.zeros((*batch, 1)))], axis=-1)
    z = np.broadcast_to(z, (*batch, z.shape[-1]))
    c = _rates.sixdof_constants(params)
    zc, uc = _columns(z), _columns(inputs)
    F0, T0 = python_function(_rates.generalized_forces)(
        zc, python_function(_rates.ballast_momentum)(zc, c.m_y), uc, c,
        _wind_columns(wind, z), aerodynamics, gravity, ARRAY_MATH)
    u_y = python_function(_rates.ballast_force)(zc, uc[7:10], F0, T0, c)
    return _stacked(u_y, z)


def transformed_sixdof_rhs(
    z: np.ndarray,
    inputs: np.ndarray,
    params: AirshipParameters,
    wind: np.ndarray | None = None,
    *,
    aerodynamics: bool = True,
    gravity: bool = True,
) -> np.ndarray:
    """Time derivative of the transformed state (eq 30), shape of ``z`` with ``inputs``:
    :func:`airship_gym.airship.sixdof_rates.transformed_rates` on numpy columns."""
    z, inputs = _broadcast_pair(
        _rows("z", z, len(TRANSFORMED_STATE_NAMES)),
        _rows("inputs", inputs, len(TRANSFORMED_INPUT_NAMES)),
    )
    cols = python_function(_rates.transformed_rates)(
        _columns(z), _columns(inputs), _rates.sixdof_constants(params),
        _wind_columns(wind, z), aerodynamics, gravity, ARRAY_MATH)
    return _stacked(cols, z)


# --------------------------------------------------------------------------------------------
# Integration with attitude renormalization


def renormalize_attitude(x: np.ndarray) -> np.ndarray:
    """Copy of ``x`` with its R block projected back onto SO(3) (either state form)."""
    x = np.array(x, dtype=float)
    Rn = orthonormalize(attitude(x))
    x[..., _R] = Rn.reshape(*x.shape[:-1], 9)
    return x


def sixdof_step(
    x: np.ndarray,
    inputs: np.ndarray,
    params: AirshipParameters,
    dt: float,
    substeps: int = 1,
    wind: np.ndarray | None = None,
    *,
    transformed: bool = False,
    aerodynamics: bool = True,
    gravity: bool = True,
) -> np.ndarray:
    """Advance ``dt`` with RK4 (inputs and wind held over the step), then renormalize R.

    ``transformed=True`` integrates :func:`transformed_sixdof_rhs` (``x`` and ``inputs`` in
    the transformed layout). R is renormalized once per call, after the ``substeps``.
    ``aerodynamics`` / ``gravity``: as in :func:`sixdof_rhs`.
    """
    rhs = transformed_sixdof_rhs if transformed else sixdof_rhs

    def f(_t: float, s: np.ndarray) -> np.ndarray:
        return rhs(s, inputs, params, wind, aerodynamics=aerodynamics, gravity=gravity)

    x_next = rk4_step(f, 0.0, np.asarray(x, dtype=float), dt, substeps)
    return renormalize_attitude(x_next)


# --------------------------------------------------------------------------------------------
# Energy and momenta (eqs 13-17) and the longitudinal embedding (section 3.2)


def kinetic_energy(
    x: np.ndarray, params: AirshipParameters, wind: np.ndarray | None = None
) -> np.ndarray:
    """Total kinetic energy T_h = T_s + T_y + T_f + T_w of eq (13) [J] (T_q = 0, r_q = 0)."""
    x = _rows("x", x, len(STATE_NAMES))
    V, Om, G_y = x[..., _V], x[..., _OM], x[..., _GY]
    V_w, Om_w, _, _ = _wind(wind, V)
    V_a, Om_a = V - V_w, Om - Om_w  # section 2.4.1: x_a = x - x_w
    J_j, M_f, J_f, J_w = (np.asarray(a) for a in (params.J_j, params.M_f, params.J_f, params.J_w))

    def quad(d: np.ndarray, v: np.ndarray) -> np.ndarray:
        return 0.5 * np.sum(d * v * v, axis=-1)

    T_s = 0.5 * params.m_j * np.sum(V * V, -1) + quad(J_j, Om)  # eq (9), r_s = 0, J_s = J_j
    T_y = 0.5 * np.sum(G_y * G_y, -1) / params.m_y  # eq (12): 0.5 m_y |v_y|^2, v_y = G_y/m_y
    T_f = quad(M_f, V_a) + quad(J_f, Om_a)  # eq (7), Theta_f = 0
    T_w = (0.5 * params.m_w * (np.sum(V_a * V_a, -1) - np.sum(V * V, -1))
           + quad(J_w, Om_a) - quad(J_w, Om))  # eq (8), Theta_w = 0
    return T_s + T_y + T_f + T_w


def body_momenta(
    x: np.ndarray, params: AirshipParameters, wind: np.ndarray | None = None
) -> tuple[np.ndarray, np.ndarray]:
    """Body-frame momenta ``(Gamma, Pi)`` of the body-fluid-ballast system (eq 17)."""
    x = _rows("x", x, len(STATE_NAMES))
    V, Om, r_y, G_y = x[..., _V], x[..., _OM], x[..., _RY], x[..., _GY]
    V_w, Om_w, _, _ = _wind(wind, V)
    Gamma = np.asarray(params.M) * V - np.asarray(params.M_wf) * V_w + G_y  # eq (17)
    Pi = np.asarray(params.J) * Om - np.asarray(params.J_wf) * Om_w + cross(r_y, G_y)
    return Gamma, Pi


def inertial_momenta(
    x: np.ndarray, params: AirshipParameters, wind: np.ndarray | None = None
) -> tuple[np.ndarray, np.ndarray]:
    """Inertial linear and angular (about o) momenta ``(tau, pi)`` of eq (15)."""
    Gamma, Pi = body_momenta(x, params, wind)
    Rm = attitude(x)
    tau = _mv(Rm, Gamma)  # eq (15): tau = R Gamma
    return tau, _mv(Rm, Pi) + cross(np.asarray(x)[..., _B], tau)  # eq (15): pi


def potential_energy(x: np.ndarray, params: AirshipParameters) -> np.ndarray:
    """Gravity-buoyancy potential [J] (k down): -m_bar g b3 - m_y g (R r_y)_3."""
    x = _rows("x", x, len(STATE_NAMES))
    b3 = x[..., 11]
    ry_down = np.sum(x[..., 6:9] * x[..., _RY], axis=-1)  # k . R r_y
    return -params.m_bar(x[..., _MQ]) * params.g * b3 - params.m_y * params.g * ry_down


def from_longitudinal_state(x_long: np.ndarray) -> np.ndarray:
    """Embed an eq-(31) state (:data:`airship_gym.airship.longitudinal.STATE_NAMES`) in the
    6-DOF state: psi = phi = v = p = r = r_y2 = Gamma_y2 = b2 = 0 (section 3.2)."""
    x_long = _rows("x_long", x_long, len(_long.STATE_NAMES))
    c = {n: x_long[..., i] for i, n in enumerate(_long.STATE_NAMES)}
    th = c["theta"]
    ct, st = np.cos(th), np.sin(th)
    z = np.zeros_like(th)
    one = np.ones_like(th)
    cols = [ct, z, st, z, one, z, -st, z, ct,  # R = R_y(theta)
            c["b1"], z, c["b3"], c["u"], z, c["w"], z, c["q"], z,
            c["r_y1"], z, c["r_y3"], c["Gamma_y1"], z, c["Gamma_y3"], c["m_q"]]
    return np.stack(cols, axis=-1)


def from_longitudinal_inputs(u_long: np.ndarray) -> np.ndarray:
    """Eq-(31) input (u_y1, u_y3, u_b) -> 6-DOF input (surfaces neutral, no thrust)."""
    u_long = _rows("u_long", u_long, len(_long.INPUT_NAMES))
    z = np.zeros_like(u_long[..., 0])
    cols = [z, z, z, z, z, z, z, u_long[..., 0], z, u_long[..., 1], u_long[..., 2]]
    return np.stack(cols, axis=-1)


def from_longitudinal_wind(w_long: np.ndarray) -> np.ndarray:
    """Eq-(31) wind sample (u_w, w_w, q_w, du_w, dw_w, dq_w) -> 6-DOF wind sample."""
    w_long = _rows("w_long", w_long, len(_long.WIND_NAMES))
    c = {n: w_long[..., i] for i, n in enumerate(_long.WIND_NAMES)}
    z = np.zeros_like(c["u_w"])
    cols = [c["u_w"], z, c["w_w"], z, c["q_w"], z, c["du_w"], z, c["dw_w"], z, c["dq_w"], z]
    return np.stack(cols, axis=-1)
