"""Scalar (Python-float) fast path of the 6-DOF right-hand sides, for one state.

The shared :func:`airship_gym.airship.sixdof.sixdof_rhs` / ``transformed_sixdof_rhs`` are
numpy-broadcast (~0.6 ms per call for one state, most of it array overhead); an env step
needs four calls. This module transcribes exactly those equations (eqs 4, 6, 23, 25-30 with
the aerodynamics of :mod:`airship_gym.airship.aero_6dof`) for one state of Python floats, in
a uniform wind given by its *inertial* sample ``(W1, W2, W3, dW1, dW2, dW3)``
(:func:`airship_gym.wind.body_wind_3d`: Omega_w = 0), plus a classical RK4 step with the same
SO(3) projection as :func:`airship_gym.airship.sixdof.sixdof_step`. The numpy functions stay
the one source of truth: ``tests/test_sixdof_env.py`` pins this module to them at random
states, inputs and winds (relative agreement ~1e-13), and
:func:`fast_rhs_mismatch` lets a caller check it at run time.
"""

from __future__ import annotations

import math
from collections.abc import Callable, Sequence
from typing import NamedTuple

import numpy as np

from airship_gym.airship.parameters import AirshipParameters

Vec = list[float]


class SixdofConstants(NamedTuple):
    """Parameter values the scalar rhs needs (built once by :func:`sixdof_constants`)."""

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
    m_rest: float  # m_j + m_y - m_w (m_bar = m_rest + m_q)
    half_rho: float
    area: float  # A^(2/3)
    volume: float
    coeffs: tuple[float, ...]  # C_X0 C_X1 C_Y0 C_Y1 C_Z0 C_Z1 C_l0 C_l1 C_m0 C_m1 C_n0 C_n1
    deltas: tuple[float, ...]  # C_Ydelta C_Zdelta C_ldelta C_mdelta C_ndelta
    paper_munk: bool


def sixdof_constants(p: AirshipParameters) -> SixdofConstants:
    """The :class:`SixdofConstants` of parameter set ``p``."""
    def t3(a: np.ndarray | tuple) -> tuple[float, float, float]:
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


def _cross(a: Sequence[float], b: Sequence[float]) -> Vec:
    return [a[1] * b[2] - a[2] * b[1], a[2] * b[0] - a[0] * b[2], a[0] * b[1] - a[1] * b[0]]


def _generalized_forces(
    R: Sequence[float], V: Sequence[float], Om: Sequence[float], r_y: Sequence[float],
    G_y: Sequence[float], m_q: float, u: Sequence[float], c: SixdofConstants,
    W: Sequence[float],
) -> tuple[Vec, Vec]:
    """``(F0, T0)`` of eq (23) without the u_y terms (sixdof._generalized_forces), written
    out in scalars (x = a1 b2 - ... spelled out for speed; same operations)."""
    (M1, M2, M3), (J1, J2, J3), (Mw1, Mw2, Mw3) = c.M, c.J, c.M_wf
    R11, R12, R13, R21, R22, R23, R31, R32, R33 = R[0:9]
    u_, v_, w_ = V[0], V[1], V[2]
    p_, q_, r_ = Om[0], Om[1], Om[2]
    y1, y2, y3 = r_y[0], r_y[1], r_y[2]
    g1, g2, g3 = G_y[0], G_y[1], G_y[2]
    W1, W2, W3, dW1, dW2, dW3 = W[0:6]
    # body wind of a uniform wind (wind.body_wind_3d): V_w = R^T W, V_w' = V_w x Om + R^T W'
    uw = R11 * W1 + R21 * W2 + R31 * W3
    vw = R12 * W1 + R22 * W2 + R32 * W3
    ww = R13 * W1 + R23 * W2 + R33 * W3
    duw = (vw * r_ - ww * q_) + (R11 * dW1 + R21 * dW2 + R31 * dW3)
    dvw = (ww * p_ - uw * r_) + (R12 * dW1 + R22 * dW2 + R32 * dW3)
    dww = (uw * q_ - vw * p_) + (R13 * dW1 + R23 * dW2 + R33 * dW3)
    l1, l2, l3 = M1 * u_ - Mw1 * uw, M2 * v_ - Mw2 * vw, M3 * w_ - Mw3 * ww  # M V - M_wf V_w
    # Pi of eq (17) (Omega_w = 0): J Omega + r_y x Gamma_y
    a1 = J1 * p_ + (y2 * g3 - y3 * g2)
    a2 = J2 * q_ + (y3 * g1 - y1 * g3)
    a3 = J3 * r_ + (y1 * g2 - y2 * g1)
    up1, up2, up3 = u[4], u[5], u[6]
    k1, k2, k3 = l1 + g1, l2 + g2, l3 + g3
    # eq (23): F_s = (M V - M_wf V_w + Gamma_y) x Omega + u_p + M_wf V_w'
    F1 = (k2 * r_ - k3 * q_) + up1 + Mw1 * duw
    F2 = (k3 * p_ - k1 * r_) + up2 + Mw2 * dvw
    F3 = (k1 * q_ - k2 * p_) + up3 + Mw3 * dww
    ua, va, wa = u_ - uw, v_ - vw, w_ - ww  # section 2.2: V_a = V - V_w
    if c.paper_munk:  # eq (23) as printed: (M V - M_wf V_w) x V
        n1, n2, n3 = l2 * w_ - l3 * v_, l3 * u_ - l1 * w_, l1 * v_ - l2 * u_
    else:  # sixdof module doc: (M_f V_a) x V_a
        f1, f2, f3 = c.M_f[0] * ua, c.M_f[1] * va, c.M_f[2] * wa
        n1, n2, n3 = f2 * wa - f3 * va, f3 * ua - f1 * wa, f1 * va - f2 * ua
    # eq (23): T_s = Pi x Omega + (Omega x r_y) x Gamma_y + r_p x u_p + Munk  (J_wf Om_w' = 0)
    o1, o2, o3 = q_ * y3 - r_ * y2, r_ * y1 - p_ * y3, p_ * y2 - q_ * y1
    rp1, rp2, rp3 = c.r_p
    T1 = (a2 * r_ - a3 * q_) + (o2 * g3 - o3 * g2) + (rp2 * up3 - rp3 * up2) + n1
    T2 = (a3 * p_ - a1 * r_) + (o3 * g1 - o1 * g3) + (rp3 * up1 - rp1 * up3) + n2
    T3 = (a1 * q_ - a2 * p_) + (o1 * g2 - o2 * g1) + (rp1 * up2 - rp2 * up1) + n3
    # gravity-buoyancy: m_bar g R^T k and m_y g r_y^ R^T k (eq 23), R^T k = third row of R
    mg = (c.m_rest + m_q) * c.g
    myg = c.m_y * c.g
    F1, F2, F3 = F1 + mg * R31, F2 + mg * R32, F3 + mg * R33
    T1 += myg * (y2 * R33 - y3 * R32)
    T2 += myg * (y3 * R31 - y1 * R33)
    T3 += myg * (y1 * R32 - y2 * R31)
    # aerodynamics eqs (1)-(5) (aero_6dof.aerodynamics_6dof), Omega_a = Omega
    airspeed = math.sqrt(ua * ua + va * va + wa * wa)
    alpha = math.atan2(wa, ua)
    beta = math.atan2(va, math.hypot(ua, wa))
    phi = math.atan2(R32, R33)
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
    ca, sa, cb, sb = math.cos(alpha), math.sin(alpha), math.cos(beta), math.sin(beta)
    K1, K2 = c.K1, c.K2
    # R_ab F_A (aero_6dof.wind_axes) and M_A of eq (3)
    return ([F1 + (ca * cb * X - ca * sb * Y - sa * Z), F2 + (sb * X + cb * Y),
             F3 + (sa * cb * X - sa * sb * Y + ca * Z)],
            [T1 + (QV * C_l + K1[0] * p_ + K2[0] * p_ * abs(p_)),
             T2 + (QV * C_m + K1[1] * q_ + K2[1] * q_ * abs(q_)),
             T3 + (QV * C_n + K1[2] * r_ + K2[2] * r_ * abs(r_))])


def _kinematics(R: Sequence[float], V: Sequence[float], Om: Sequence[float]) -> Vec:
    """``(R' row-major, b')`` of eq (6): rows of R x Omega, b' = R V."""
    dR = _cross(R[0:3], Om) + _cross(R[3:6], Om) + _cross(R[6:9], Om)
    return [*dR, R[0] * V[0] + R[1] * V[1] + R[2] * V[2],
            R[3] * V[0] + R[4] * V[1] + R[5] * V[2], R[6] * V[0] + R[7] * V[1] + R[8] * V[2]]


def _solve_coupling(r: Sequence[float], rhs: Sequence[float], c: SixdofConstants) -> Vec:
    """``C^-1 rhs`` with C = m_y^-1 I + M^-1 - r^ J^-1 r^ of eq (25) (Cramer's rule)."""
    r1, r2, r3 = r
    j1, j2, j3 = 1.0 / c.J[0], 1.0 / c.J[1], 1.0 / c.J[2]
    d = [1.0 / c.m_y + 1.0 / c.M[i] for i in range(3)]
    # -r^ diag(1/J) r^ (symmetric): diagonal sums of r_k^2/J_l, off-diagonal -r_i r_j / J_k
    a11 = d[0] + r3 * r3 * j2 + r2 * r2 * j3
    a22 = d[1] + r3 * r3 * j1 + r1 * r1 * j3
    a33 = d[2] + r2 * r2 * j1 + r1 * r1 * j2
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
    b1, b2, b3 = rhs
    return [(c11 * b1 + c12 * b2 + c13 * b3) / det, (c12 * b1 + c22 * b2 + c23 * b3) / det,
            (c13 * b1 + c23 * b2 + c33 * b3) / det]


def transformed_rhs_fast(
    z: Sequence[float], U: Sequence[float], c: SixdofConstants, W: Sequence[float]
) -> Vec:
    """:func:`airship_gym.airship.sixdof.transformed_sixdof_rhs` for one state (eq 30).

    ``z`` (26 floats, TRANSFORMED_STATE_NAMES), ``U`` (11, TRANSFORMED_INPUT_NAMES), ``W``
    the inertial wind sample ``(W1, W2, W3, dW1, dW2, dW3)``.
    """
    R, V, Om, r_y, rdot = z[0:9], z[12:15], z[15:18], z[18:21], z[21:24]
    m_y = c.m_y
    Omr = _cross(Om, r_y)
    G_y = [m_y * (V[i] + rdot[i] + Omr[i]) for i in range(3)]  # eq (11)
    F0, T0 = _generalized_forces(R, V, Om, r_y, G_y, z[24], U, c, W)
    M, J = c.M, c.J
    TJ = [T0[i] / J[i] for i in range(3)]
    rT, Omv = _cross(r_y, TJ), _cross(Om, rdot)
    # eq (25): P = -M^-1 F0 + r_y^ J^-1 T0 - Omega x rdot_y; eq (28): u_y = C^-1 (U_y - P)
    u_y = _solve_coupling(r_y, [U[7 + i] + F0[i] / M[i] - rT[i] + Omv[i] for i in range(3)], c)
    ru = _cross(r_y, u_y)
    dV = [(F0[i] - u_y[i]) / M[i] for i in range(3)]  # eq (30)
    dOm = [(T0[i] - ru[i]) / J[i] for i in range(3)]
    return _kinematics(R, V, Om) + dV + dOm + list(rdot) + list(U[7:10]) + [z[25], U[10]]


def sixdof_rhs_fast(
    x: Sequence[float], u: Sequence[float], c: SixdofConstants, W: Sequence[float]
) -> Vec:
    """:func:`airship_gym.airship.sixdof.sixdof_rhs` for one state (eq 23), inertial wind W."""
    R, V, Om, r_y, G_y = x[0:9], x[12:15], x[15:18], x[18:21], x[21:24]
    F0, T0 = _generalized_forces(R, V, Om, r_y, G_y, x[24], u, c, W)
    u_y = u[7:10]
    ru = _cross(r_y, u_y)
    rO = _cross(r_y, Om)
    dr_y = [G_y[i] / c.m_y - V[i] + rO[i] for i in range(3)]  # eq (23): V_y
    dV = [(F0[i] - u_y[i]) / c.M[i] for i in range(3)]
    dOm = [(T0[i] - ru[i]) / c.J[i] for i in range(3)]
    return _kinematics(R, V, Om) + dV + dOm + dr_y + list(u_y) + [u[10]]


def _orthonormalize(x: Vec) -> Vec:
    """``R <- R (3 I - R^T R) / 2`` on the R block (rotations.orthonormalize)."""
    a, b, c_, d, e, f, g, h, i = x[0:9]
    # S = R^T R (symmetric), A = 3 I - S
    s11, s22, s33 = a * a + d * d + g * g, b * b + e * e + h * h, c_ * c_ + f * f + i * i
    s12, s13, s23 = a * b + d * e + g * h, a * c_ + d * f + g * i, b * c_ + e * f + h * i
    A11, A22, A33 = 3.0 - s11, 3.0 - s22, 3.0 - s33
    return [0.5 * (a * A11 - b * s12 - c_ * s13), 0.5 * (-a * s12 + b * A22 - c_ * s23),
            0.5 * (-a * s13 - b * s23 + c_ * A33),
            0.5 * (d * A11 - e * s12 - f * s13), 0.5 * (-d * s12 + e * A22 - f * s23),
            0.5 * (-d * s13 - e * s23 + f * A33),
            0.5 * (g * A11 - h * s12 - i * s13), 0.5 * (-g * s12 + h * A22 - i * s23),
            0.5 * (-g * s13 - h * s23 + i * A33), *x[9:]]


def rk4_step_fast(
    x: Sequence[float], U: Sequence[float], c: SixdofConstants,
    wind: Sequence[float] | Callable[[float], Sequence[float]], t: float, dt: float,
    substeps: int = 1, transformed: bool = True,
) -> Vec:
    """Classical RK4 (as :func:`airship_gym.integrators.rk4_step`), then the SO(3) projection.

    ``wind`` is a constant inertial sample or a function of time returning one. Returns nan
    everywhere if the arithmetic overflows or fails.
    """
    rhs = transformed_rhs_fast if transformed else sixdof_rhs_fast
    h = dt / substeps
    h2, h6 = 0.5 * h, h / 6.0
    constant = not callable(wind)
    s = list(x)
    try:
        for i in range(substeps):
            ti = t + i * h
            if constant:
                w0 = wm = w1 = wind
            else:
                w0, wm, w1 = wind(ti), wind(ti + h2), wind(ti + h)
            k1 = rhs(s, U, c, w0)
            k2 = rhs([a + h2 * b for a, b in zip(s, k1, strict=True)], U, c, wm)
            k3 = rhs([a + h2 * b for a, b in zip(s, k2, strict=True)], U, c, wm)
            k4 = rhs([a + h * b for a, b in zip(s, k3, strict=True)], U, c, w1)
            s = [a + h6 * (b1 + 2.0 * b2 + 2.0 * b3 + b4)
                 for a, b1, b2, b3, b4 in zip(s, k1, k2, k3, k4, strict=True)]
        return _orthonormalize(s)
    except (OverflowError, ValueError, ZeroDivisionError):
        return [math.nan] * len(s)


def fast_rhs_mismatch(params: AirshipParameters, n: int = 3, seed: int = 12345) -> float:
    """Largest relative difference between the fast and the shared rhs (both forms) on ``n``
    pseudo-random states, inputs and uniform winds (round-off when they agree)."""
    from airship_gym.airship import sixdof as sd
    from airship_gym.wind import body_wind_3d

    rng = np.random.default_rng(seed)
    c = sixdof_constants(params)
    worst = 0.0
    for _ in range(n):
        x = sd.make_state(
            params, rpy=rng.uniform(-1.0, 1.0, 3), b=rng.normal(size=3) * 10,
            V=rng.normal(size=3) + np.array([2.0, 0.0, 0.0]), Omega=rng.normal(size=3) * 0.1,
            r_y=rng.normal(size=3) + np.array([0.0, 0.0, 3.0]), rdot_y=rng.normal(size=3) * 0.2,
            m_q=rng.uniform(30, 90),
        )
        u = np.concatenate([rng.normal(size=4) * 0.2, rng.normal(size=3) * 20,
                            rng.normal(size=3) * 2, rng.normal(size=1)])
        W = rng.normal(size=6) * 0.5
        wind = body_wind_3d(W, sd.attitude(x), x[15:18])
        z = sd.to_transformed_state(x, params, mdot_q=rng.normal())
        pairs = (
            (transformed_rhs_fast(z.tolist(), u.tolist(), c, W.tolist()),
             sd.transformed_sixdof_rhs(z, u, params, wind)),
            (sixdof_rhs_fast(x.tolist(), u.tolist(), c, W.tolist()),
             sd.sixdof_rhs(x, u, params, wind)),
        )
        for fast, ref in pairs:
            worst = max(worst, float(np.max(np.abs(np.array(fast) - ref) / (1.0 + np.abs(ref)))))
    return worst
