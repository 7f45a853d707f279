"""The 6-DOF right-hand sides (eqs 23 and 30), written once in state components.

The equations and their derivation are in :mod:`airship_gym.airship.sixdof` (its public numpy
functions evaluate the functions here on numpy columns with ``ARRAY_MATH``); the 6-DOF env's
compiled step (:func:`transformed_rk4_step`) runs them with ``COMPILED_MATH``. Arguments are
indexable components: a state ``x`` (force form, 25: R row-major, b, V, Omega, r_y, Gamma_y,
m_q) or ``z`` (transformed, 26: rdot_y for Gamma_y, plus mdot_q), inputs ``u`` (11), the
body-frame wind sample ``w`` (12: V_w, Omega_w, V_w', Omega_w'), the constants ``c``
(:class:`SixdofConstants`), ``aerodynamics`` / ``gravity`` flags (both on in flight; off for
the conservation checks) and ``ops`` (:class:`~airship_gym.airship.aerodynamics.MathOps`).
"""

from __future__ import annotations

import functools
from typing import Any, NamedTuple

import numpy as np

from airship_gym.airship.aerodynamics import COMPILED_MATH
from airship_gym.airship.parameters import AirshipParameters
from airship_gym.airship.rotations import orthonormalized
from airship_gym.jit import jit


class SixdofConstants(NamedTuple):
    """Parameter values the rates need (built once by :func:`sixdof_constants`)."""

    M: tuple[float, float, float]
    J: tuple[float, float, float]
    M_wf: tuple[float, float, float]
    J_wf: tuple[float, float, float]
    M_f: tuple[float, float, float]
    K1: tuple[float, float, float]
    K2: tuple[float, float, float]
    r_p: tuple[float, float, float]
    m_y: float
    g: float
    m_rest: float  # m_j + m_y - m_w (m_bar = m_rest + m_q, section 2.5)
    half_rho: float
    area: float  # A^(2/3)
    volume: float
    coeffs: tuple[float, ...]  # C_X0 C_X1 C_Y0 C_Y1 C_Z0 C_Z1 C_l0 C_l1 C_m0 C_m1 C_n0 C_n1
    deltas: tuple[float, ...]  # C_Ydelta C_Zdelta C_ldelta C_mdelta C_ndelta
    paper_munk: bool


@functools.lru_cache(maxsize=64)
def sixdof_constants(p: AirshipParameters) -> SixdofConstants:
    """The :class:`SixdofConstants` of parameter set ``p`` (cached: ``p`` is frozen)."""
    def t3(a: Any) -> tuple[float, float, float]:
        return tuple(float(v) for v in np.asarray(a, dtype=float))  # type: ignore[return-value]

    return SixdofConstants(
        M=t3(p.M), J=t3(p.J), M_wf=t3(p.M_wf), J_wf=t3(p.J_wf), M_f=t3(p.M_f), K1=t3(p.K1),
        K2=t3(p.K2), r_p=t3(p.r_p), m_y=float(p.m_y), g=float(p.g),
        m_rest=float(p.m_j + p.m_y - p.m_w), half_rho=0.5 * float(p.rho),
        area=float(p.volume ** (2.0 / 3.0)), volume=float(p.volume),
        coeffs=tuple(float(getattr(p, n)) for n in (
            "C_X0", "C_X1", "C_Y0", "C_Y1", "C_Z0", "C_Z1", "C_l0", "C_l1", "C_m0", "C_m1",
            "C_n0", "C_n1")),
        deltas=tuple(float(getattr(p, n)) for n in (
            "C_Ydelta", "C_Zdelta", "C_ldelta", "C_mdelta", "C_ndelta")),
        paper_munk=p.wind_munk_moment == "paper",
    )


@jit(inline=True)
def cross(a: Any, b: Any) -> tuple[Any, Any, Any]:
    """``a x b`` of two 3-component sequences."""
    return (a[1] * b[2] - a[2] * b[1], a[2] * b[0] - a[0] * b[2], a[0] * b[1] - a[1] * b[0])


@jit(inline=True)
def uniform_body_wind(R: Any, Om: Any, W: Any) -> tuple[Any, ...]:
    """Body-frame wind sample (12) of a uniform inertial wind ``W = (W1, W2, W3, dW1, dW2,
    dW3)`` at attitude ``R`` (row-major, its first 9 components) and rate ``Om``: V_w = R^T W,
    its body-frame rate V_w x Omega + R^T W' (eq 6: R' = R Omega^), Omega_w = Omega_w' = 0."""
    R11, R12, R13, R21, R22, R23, R31, R32, R33 = (R[0], R[1], R[2], R[3], R[4], R[5], R[6],
                                                   R[7], R[8])
    p_, q_, r_ = Om[0], Om[1], Om[2]
    W1, W2, W3, dW1, dW2, dW3 = W[0], W[1], W[2], W[3], W[4], W[5]
    uw = R11 * W1 + R21 * W2 + R31 * W3
    vw = R12 * W1 + R22 * W2 + R32 * W3
    ww = R13 * W1 + R23 * W2 + R33 * W3
    duw = (vw * r_ - ww * q_) + (R11 * dW1 + R21 * dW2 + R31 * dW3)
    dvw = (ww * p_ - uw * r_) + (R12 * dW1 + R22 * dW2 + R32 * dW3)
    dww = (uw * q_ - vw * p_) + (R13 * dW1 + R23 * dW2 + R33 * dW3)
    zero = 0.0 * uw
    return (uw, vw, ww, zero, zero, zero, duw, dvw, dww, zero, zero, zero)


@jit(inline=True)
def generalized_forces(
    x: Any, G: Any, u: Any, c: SixdofConstants, w: Any, aerodynamics: bool, gravity: bool,
    ops: Any,
) -> tuple[tuple[Any, Any, Any], tuple[Any, Any, Any]]:
    """``(F0, T0)``: F_s and T_s of eq (23) without their ballast-force (u_y) terms, at the
    state components ``x`` with ballast momentum ``G`` (Gamma_y)."""
    (M1, M2, M3), (J1, J2, J3), (Mw1, Mw2, Mw3) = c.M, c.J, c.M_wf
    Jw1, Jw2, Jw3 = c.J_wf
    R31, R32, R33 = x[6], x[7], x[8]
    u_, v_, w_ = x[12], x[13], x[14]
    p_, q_, r_ = x[15], x[16], x[17]
    y1, y2, y3 = x[18], x[19], x[20]
    g1, g2, g3 = G[0], G[1], G[2]
    m_q = x[24]
    uw, vw, ww, pw, qw, rw = w[0], w[1], w[2], w[3], w[4], w[5]
    duw, dvw, dww, dpw, dqw, drw = w[6], w[7], w[8], w[9], w[10], w[11]
    l1, l2, l3 = M1 * u_ - Mw1 * uw, M2 * v_ - Mw2 * vw, M3 * w_ - Mw3 * ww  # M V - M_wf V_w
    # Pi of eq (17): J Omega - J_wf Omega_w + r_y x Gamma_y
    a1 = J1 * p_ - Jw1 * pw + (y2 * g3 - y3 * g2)
    a2 = J2 * q_ - Jw2 * qw + (y3 * g1 - y1 * g3)
    a3 = J3 * r_ - Jw3 * rw + (y1 * g2 - y2 * g1)
    up1, up2, up3 = u[4], u[5], u[6]
    k1, k2, k3 = l1 + g1, l2 + g2, l3 + g3
    # eq (23): F_s = (M V - M_wf V_w + Gamma_y) x Omega + u_p + M_wf V_w'
    F1 = (k2 * r_ - k3 * q_) + up1 + Mw1 * duw
    F2 = (k3 * p_ - k1 * r_) + up2 + Mw2 * dvw
    F3 = (k1 * q_ - k2 * p_) + up3 + Mw3 * dww
    ua, va, wa = u_ - uw, v_ - vw, w_ - ww  # section 2.2: V_a = V - V_w
    if c.paper_munk:  # eq (23) as printed: (M V - M_wf V_w) x V
        n1, n2, n3 = l2 * w_ - l3 * v_, l3 * u_ - l1 * w_, l1 * v_ - l2 * u_
    else:  # deviation (sixdof module doc): (M_f V_a) x V_a, Galilean invariant
        f1, f2, f3 = c.M_f[0] * ua, c.M_f[1] * va, c.M_f[2] * wa
        n1, n2, n3 = f2 * wa - f3 * va, f3 * ua - f1 * wa, f1 * va - f2 * ua
    # eq (23): T_s = Pi x Omega + (Omega x r_y) x Gamma_y + r_p x u_p + Munk + J_wf Omega_w'
    o1, o2, o3 = q_ * y3 - r_ * y2, r_ * y1 - p_ * y3, p_ * y2 - q_ * y1
    rp1, rp2, rp3 = c.r_p
    T1 = (a2 * r_ - a3 * q_) + (o2 * g3 - o3 * g2) + (rp2 * up3 - rp3 * up2) + n1 + Jw1 * dpw
    T2 = (a3 * p_ - a1 * r_) + (o3 * g1 - o1 * g3) + (rp3 * up1 - rp1 * up3) + n2 + Jw2 * dqw
    T3 = (a1 * q_ - a2 * p_) + (o1 * g2 - o2 * g1) + (rp1 * up2 - rp2 * up1) + n3 + Jw3 * drw
    if gravity:  # m_bar g R^T k and m_y g r_y^ R^T k (eq 23), R^T k = third row of R
        mg = (c.m_rest + m_q) * c.g
        myg = c.m_y * c.g
        F1, F2, F3 = F1 + mg * R31, F2 + mg * R32, F3 + mg * R33
        T1 = T1 + myg * (y2 * R33 - y3 * R32)
        T2 = T2 + myg * (y3 * R31 - y1 * R33)
        T3 = T3 + myg * (y1 * R32 - y2 * R31)
    if aerodynamics:  # eqs (1)-(5) with Omega_a = Omega - Omega_w (aero_6dof module doc)
        pa, qa, ra = p_ - pw, q_ - qw, r_ - rw
        airspeed = ops.sqrt(ua * ua + va * va + wa * wa)  # eq (5): |V_a|
        alpha = ops.atan2(wa, ua)  # angle of attack
        beta = ops.atan2(va, ops.hypot(ua, wa))  # sideslip, = asin(v_a/|V_a|)
        phi = ops.atan2(R32, R33)  # RPY roll, enters eq (4)
        CX0, CX1, CY0, CY1, CZ0, CZ1, Cl0, Cl1, Cm0, Cm1, Cn0, Cn1 = c.coeffs
        CYd, CZd, Cld, Cmd, Cnd = c.deltas
        u_ea, u_ed, u_ra, u_rd = u[0], u[1], u[2], u[3]
        C_X = CX0 + CX1 * (alpha * alpha + beta * beta)  # eq (4)
        C_Y = CY0 + CY1 * (phi + beta) + CYd * u_ra
        C_Z = CZ0 + CZ1 * (alpha + phi) + CZd * u_ea
        C_l = Cl0 + Cl1 * phi + Cld * (u_rd + u_ed)
        C_m = Cm0 + Cm1 * alpha + Cmd * u_ea
        C_n = Cn0 + Cn1 * beta + Cnd * u_ra
        Q = c.half_rho * airspeed * airspeed  # eq (5)
        QA, QV = Q * c.area, Q * c.volume
        X, Y, Z = QA * C_X, QA * C_Y, QA * C_Z  # eq (1), velocity frame
        ca, sa, cb, sb = ops.cos(alpha), ops.sin(alpha), ops.cos(beta), ops.sin(beta)
        K1, K2 = c.K1, c.K2
        # eq (23): R_ab F_A (velocity frame to body) and M_A of eq (3)
        F1 = F1 + (ca * cb * X - ca * sb * Y - sa * Z)
        F2 = F2 + (sb * X + cb * Y)
        F3 = F3 + (sa * cb * X - sa * sb * Y + ca * Z)
        T1 = T1 + (QV * C_l + K1[0] * pa + K2[0] * pa * ops.abs(pa))
        T2 = T2 + (QV * C_m + K1[1] * qa + K2[1] * qa * ops.abs(qa))
        T3 = T3 + (QV * C_n + K1[2] * ra + K2[2] * ra * ops.abs(ra))
    return (F1, F2, F3), (T1, T2, T3)


@jit(inline=True)
def kinematics(x: Any) -> tuple[Any, ...]:
    """``(R' row-major (9), b' (3))`` of eq (6): rows of R x Omega, b' = R V."""
    Om = (x[15], x[16], x[17])
    d1, d2, d3 = cross((x[0], x[1], x[2]), Om)
    d4, d5, d6 = cross((x[3], x[4], x[5]), Om)
    d7, d8, d9 = cross((x[6], x[7], x[8]), Om)
    u_, v_, w_ = x[12], x[13], x[14]
    return (d1, d2, d3, d4, d5, d6, d7, d8, d9, x[0] * u_ + x[1] * v_ + x[2] * w_,
            x[3] * u_ + x[4] * v_ + x[5] * w_, x[6] * u_ + x[7] * v_ + x[8] * w_)


@jit(inline=True)
def solve_coupling(r: Any, rhs: Any, c: SixdofConstants) -> tuple[Any, Any, Any]:
    """``C^-1 rhs`` with C = m_y^-1 I + M^-1 - r^ J^-1 r^ of eq (25) (Cramer's rule)."""
    r1, r2, r3 = r[0], r[1], r[2]
    j1, j2, j3 = 1.0 / c.J[0], 1.0 / c.J[1], 1.0 / c.J[2]
    d1, d2, d3 = 1.0 / c.m_y + 1.0 / c.M[0], 1.0 / c.m_y + 1.0 / c.M[1], 1.0 / c.m_y + 1.0 / c.M[2]
    # -r^ diag(1/J) r^ (symmetric): diagonal sums of r_k^2/J_l, off-diagonal -r_i r_j / J_k
    a11 = d1 + r3 * r3 * j2 + r2 * r2 * j3
    a22 = d2 + r3 * r3 * j1 + r1 * r1 * j3
    a33 = d3 + r2 * r2 * j1 + r1 * r1 * j2
    a12 = -r1 * r2 * j3
    a13 = -r1 * r3 * j2
    a23 = -r2 * r3 * j1
    c11 = a22 * a33 - a23 * a23
    c12 = a13 * a23 - a12 * a33
    c13 = a12 * a23 - a13 * a22
    c22 = a11 * a33 - a13 * a13
    c23 = a12 * a13 - a11 * a23
    c33 = a11 * a22 - a12 * a12
    det = a11 * c11 + a12 * c12 + a13 * c13
    b1, b2, b3 = rhs[0], rhs[1], rhs[2]
    return ((c11 * b1 + c12 * b2 + c13 * b3) / det, (c12 * b1 + c22 * b2 + c23 * b3) / det,
            (c13 * b1 + c23 * b2 + c33 * b3) / det)


@jit(inline=True)
def force_form_rates(x: Any, u: Any, c: SixdofConstants, w: Any, aerodynamics: bool,
                     gravity: bool, ops: Any) -> tuple[Any, ...]:
    """Time derivative of the force-form state (eq 23), 25 components."""
    G = (x[21], x[22], x[23])
    F0, T0 = generalized_forces(x, G, u, c, w, aerodynamics, gravity, ops)
    r_y, Om = (x[18], x[19], x[20]), (x[15], x[16], x[17])
    u_y = (u[7], u[8], u[9])
    ru, rO = cross(r_y, u_y), cross(r_y, Om)
    M, J, m_y = c.M, c.J, c.m_y
    return (
        *kinematics(x),
        (F0[0] - u_y[0]) / M[0], (F0[1] - u_y[1]) / M[1], (F0[2] - u_y[2]) / M[2],  # V'
        (T0[0] - ru[0]) / J[0], (T0[1] - ru[1]) / J[1], (T0[2] - ru[2]) / J[2],  # Omega'
        G[0] / m_y - x[12] + rO[0], G[1] / m_y - x[13] + rO[1],  # eq (23): r_y' = V_y
        G[2] / m_y - x[14] + rO[2],
        u_y[0], u_y[1], u_y[2], u[10],  # eq (23): Gamma_y' = u_y, m_q' = u_b
    )


@jit(inline=True)
def ballast_momentum(z: Any, m_y: float) -> tuple[Any, Any, Any]:
    """Gamma_y = m_y (V + rdot_y + Omega x r_y) (eq 11) of a transformed state."""
    Omr = cross((z[15], z[16], z[17]), (z[18], z[19], z[20]))
    return (m_y * (z[12] + z[21] + Omr[0]), m_y * (z[13] + z[22] + Omr[1]),
            m_y * (z[14] + z[23] + Omr[2]))


@jit(inline=True)
def ballast_force(z: Any, U_y: Any, F0: Any, T0: Any, c: SixdofConstants) -> tuple:
    """u_y = C^-1 (U_y - P) (eqs 25-28) at a transformed state ``z``, P = -M^-1 F0 +
    r_y^ J^-1 T0 - Omega x rdot_y."""
    r_y, Om, rdot = (z[18], z[19], z[20]), (z[15], z[16], z[17]), (z[21], z[22], z[23])
    M, J = c.M, c.J
    rT = cross(r_y, (T0[0] / J[0], T0[1] / J[1], T0[2] / J[2]))
    Omv = cross(Om, rdot)
    return solve_coupling(r_y, (U_y[0] + F0[0] / M[0] - rT[0] + Omv[0],
                                U_y[1] + F0[1] / M[1] - rT[1] + Omv[1],
                                U_y[2] + F0[2] / M[2] - rT[2] + Omv[2]), c)


@jit(inline=True)
def transformed_rates(z: Any, U: Any, c: SixdofConstants, w: Any, aerodynamics: bool,
                      gravity: bool, ops: Any) -> tuple[Any, ...]:
    """Time derivative of the transformed state (eq 30), 26 components."""
    G = ballast_momentum(z, c.m_y)
    F0, T0 = generalized_forces(z, G, U, c, w, aerodynamics, gravity, ops)
    u_y = ballast_force(z, (U[7], U[8], U[9]), F0, T0, c)
    ru = cross((z[18], z[19], z[20]), u_y)
    M, J = c.M, c.J
    return (
        *kinematics(z),
        (F0[0] - u_y[0]) / M[0], (F0[1] - u_y[1]) / M[1], (F0[2] - u_y[2]) / M[2],  # eq (30)
        (T0[0] - ru[0]) / J[0], (T0[1] - ru[1]) / J[1], (T0[2] - ru[2]) / J[2],
        z[21], z[22], z[23], U[7], U[8], U[9], z[25], U[10],  # r_y' .. m_q'' = U_b (eq 29)
    )


@jit
def rates_in_uniform_wind(z: np.ndarray, U: tuple, c: SixdofConstants,
                          W: np.ndarray) -> tuple:
    """:func:`transformed_rates` (flight: aerodynamics and gravity on) in the uniform
    inertial wind ``W`` (6), compiled (a call of its own per RK4 stage)."""
    w = uniform_body_wind(z, (z[15], z[16], z[17]), W)
    return transformed_rates(z, U, c, w, True, True, COMPILED_MATH)


@jit
def transformed_rk4_step(
    z: np.ndarray, U: tuple, c: SixdofConstants, winds: np.ndarray, dt: float, substeps: int,
) -> np.ndarray:
    """``substeps`` classical RK4 steps of eq (30) over ``dt`` with ``U`` held, in the
    uniform inertial winds ``winds[j, stage]`` (substeps, 3, 6: start, middle, end of each
    substep), then the SO(3) projection of R; the new state (26). The 6-DOF env's step."""
    n = z.shape[0]
    h = dt / substeps
    h2, h6 = 0.5 * h, h / 6.0
    s = z.copy()
    stage = np.empty(n)
    for j in range(substeps):
        k1 = rates_in_uniform_wind(s, U, c, winds[j, 0])
        for m in range(n):
            stage[m] = s[m] + h2 * k1[m]
        k2 = rates_in_uniform_wind(stage, U, c, winds[j, 1])
        for m in range(n):
            stage[m] = s[m] + h2 * k2[m]
        k3 = rates_in_uniform_wind(stage, U, c, winds[j, 1])
        for m in range(n):
            stage[m] = s[m] + h * k3[m]
        k4 = rates_in_uniform_wind(stage, U, c, winds[j, 2])
        for m in range(n):
            s[m] = s[m] + h6 * (k1[m] + 2.0 * k2[m] + 2.0 * k3[m] + k4[m])
    R = orthonormalized(s)
    for m in range(9):
        s[m] = R[m]
    return s
