"""Longitudinal airship model: eq (31) and its feedback-transformed form, eqs (32)-(38)."""

from __future__ import annotations

from dataclasses import replace

import numpy as np
import pytest
from scipy.integrate import solve_ivp

from airship_gym.airship.aerodynamics import air_relative, longitudinal_aero
from airship_gym.airship.longitudinal import (
    INPUT_NAMES,
    STATE_NAMES,
    WIND_NAMES,
    ballast_velocity,
    longitudinal_forces,
    longitudinal_rhs,
)
from airship_gym.airship.parameters import TABLE1
from airship_gym.airship.transformed import (
    TRANSFORMED_STATE_NAMES,
    force_from_acceleration,
    from_transformed_state,
    to_transformed_state,
    transformed_rhs,
)
from airship_gym.integrators import rk4_step

# Table 1 with every symmetry broken, so that no term can hide behind M1 = M3 or C_Z0 = 0.
ASYM = replace(
    TABLE1, M_f=(1000.0, 1250.0, 1600.0), J_j=(0.0, 2300.0, 0.0), J_w=(0.0, 900.0, 0.0),
    C_Z0=0.05, C_m0=0.02,
)
PARAMS = pytest.mark.parametrize("params", [TABLE1, ASYM], ids=["table1", "asym"])


def _glide_equilibrium(xi_deg: float, V_a: float = 2.0, p=TABLE1) -> np.ndarray:
    """Eq-(31) state of the still-air glide, from eqs (42)-(48) (r_y3 = 3, q = 0, r_y' = 0)."""
    xi = np.deg2rad(xi_deg)
    t = np.tan(xi)
    # eq (42): alpha^2 + b alpha + c = 0; the paper takes the root of smaller |alpha| (the
    # printed eq (45), "+sqrt", is that root only for xi > 0 with Table 1's signs)
    b, c = p.C_Z1 * t / p.C_X1, (p.C_X0 + p.C_Z0 * t) / p.C_X1
    alpha = min(-0.5 * b + np.sqrt(0.25 * b * b - c), -0.5 * b - np.sqrt(0.25 * b * b - c),
                key=abs)
    theta = xi + alpha
    u, w = V_a * np.cos(alpha), V_a * np.sin(alpha)
    Q = 0.5 * p.rho * V_a**2
    m_bar = Q * p.volume ** (2 / 3) / p.g * (  # eq (47)
        (p.C_X0 + p.C_X1 * alpha**2) * np.sin(xi) - (p.C_Z0 + p.C_Z1 * alpha) * np.cos(xi)
    )
    m_q = m_bar - p.m_j - p.m_y + p.m_w
    r_y1 = ((p.M[2] - p.M[0]) * u * w + Q * p.volume * (p.C_m0 + p.C_m1 * alpha)) / (  # eq (48)
        p.m_y * p.g * np.cos(theta)
    ) - p.r_y3 * np.tan(theta)
    return np.array([theta, 0.0, u, w, r_y1, p.r_y3, p.m_y * u, p.m_y * w, m_q, 0.0, 0.0])


def _random_states(n: int, seed: int) -> tuple[np.ndarray, np.ndarray, np.ndarray]:
    """Random eq-(31) states, inputs and wind samples around a glide."""
    rng = np.random.default_rng(seed)
    x = _glide_equilibrium(20.0) + rng.normal(size=(n, 11)) * [
        0.5, 0.3, 0.5, 0.5, 1.0, 1.0, 80.0, 80.0, 10.0, 5.0, 5.0
    ]
    inputs = rng.normal(size=(n, 3)) * [50.0, 50.0, 0.5]
    wind = rng.normal(size=(n, 6)) * [0.5, 0.5, 0.05, 0.1, 0.1, 0.01]
    return x, inputs, wind


# --- eq (31) -------------------------------------------------------------------------------


def test_names_and_shapes():
    assert len(STATE_NAMES) == 11 and STATE_NAMES[:9] == (
        "theta", "q", "u", "w", "r_y1", "r_y3", "Gamma_y1", "Gamma_y3", "m_q"
    )
    assert INPUT_NAMES == ("u_y1", "u_y3", "u_b")
    assert WIND_NAMES == ("u_w", "w_w", "q_w", "du_w", "dw_w", "dq_w")
    x, inputs, wind = _random_states(4, 0)
    assert longitudinal_rhs(x, inputs, TABLE1, wind).shape == (4, 11)
    assert longitudinal_rhs(x[0], inputs[0], TABLE1).shape == (11,)
    assert longitudinal_rhs(x, inputs[0], TABLE1).shape == (4, 11)  # inputs broadcast
    with pytest.raises(ValueError, match="x must have shape"):
        longitudinal_rhs(x[:, :9], inputs, TABLE1)
    with pytest.raises(ValueError, match="wind must have shape"):
        longitudinal_rhs(x, inputs, TABLE1, wind[:, :5])


@pytest.mark.parametrize("xi_deg", [20.0, -20.0, 30.0, -30.0])
def test_table2_equilibria_reproduced_and_fixed_points(xi_deg):
    """Eqs (42)-(48) give Table 2 to its printed digits, and eq (31) is stationary there."""
    table2 = {  # alpha [deg], theta [deg], u, w, r_y1, m_q (Table 2)
        20.0: (-4.141, 15.859, 1.9948, -0.1444, -0.6989, 52.4427),
        -20.0: (4.141, -15.859, 1.9948, 0.1444, 0.6989, 77.5573),
        30.0: (-2.5293, 27.4707, 1.9981, -0.0883, -1.4582, 56.6776),
        -30.0: (2.5293, -27.4707, 1.9981, 0.0883, 1.4582, 73.3224),
    }[xi_deg]
    x = _glide_equilibrium(xi_deg)
    theta, _, u, w, r_y1, _, _, _, m_q = x[:9]
    alpha = np.arctan2(w, u)
    np.testing.assert_allclose(np.rad2deg([alpha, theta]), table2[:2], atol=6e-4)
    np.testing.assert_allclose([u, w, r_y1], table2[2:5], atol=6e-5)
    assert m_q == pytest.approx(table2[5], abs=1e-3)  # the print is off by ~5e-4 kg
    f = longitudinal_rhs(x, np.zeros(3), TABLE1)
    np.testing.assert_allclose(f[:9], 0.0, atol=1e-12)
    np.testing.assert_allclose(  # b' = inertial velocity along the glide path (b3 down)
        f[9:], [2.0 * np.cos(np.deg2rad(xi_deg)), -2.0 * np.sin(np.deg2rad(xi_deg))], rtol=1e-14
    )


def test_table2_printed_digits_are_nearly_stationary():
    """Plugging the printed Table 2 row (xi = 20 deg) in: residual limited by its digits."""
    th, u, w, r_y1, m_q = np.deg2rad(15.859), 1.9948, -0.1444, -0.6989, 52.4427
    x = np.array([th, 0.0, u, w, r_y1, 3.0, 100 * u, 100 * w, m_q, 0.0, 0.0])
    f = longitudinal_rhs(x, np.zeros(3), TABLE1)
    assert np.abs(f[1:4]).max() < 2e-4
    np.testing.assert_array_equal(f[4:9], 0.0)


def _eq23_forces(x, wind, p):
    """Eq (23) transcribed in 3-D vectors (np.cross), evaluated in the plane: (F1, F3, T2)."""
    th, q, u, w, r1, r3, G1, G3, m_q = x[:9]
    u_w, w_w, q_w, du_w, dw_w, dq_w = wind
    V, Om, Vw = np.array([u, 0, w]), np.array([0, q, 0]), np.array([u_w, 0, w_w])
    Omw, r, G = np.array([0, q_w, 0]), np.array([r1, 0, r3]), np.array([G1, 0, G3])
    M, J, Mwf, Jwf = np.diag(p.M), np.diag(p.J), np.diag(p.M_wf), np.diag(p.J_wf)
    RTk = np.array([-np.sin(th), 0, np.cos(th)])  # R^T k, R = pitch rotation, k down
    _, _, _, alpha = air_relative(u, w, u_w, w_w)
    X_a, Z_a, M_a = longitudinal_aero(p, u - u_w, w - w_w, q - q_w)
    ca, sa = np.cos(alpha), np.sin(alpha)
    R_ab = np.array([[ca, 0, -sa], [0, 1, 0], [sa, 0, ca]])  # velocity -> body frame
    F = (np.cross(M @ V - Mwf @ Vw + G, Om) + R_ab @ [X_a, 0, Z_a]
         + Mwf @ [du_w, 0, dw_w] + p.m_bar(m_q) * p.g * RTk)
    T = (np.cross(J @ Om - Jwf @ Omw + np.cross(r, G), Om) + np.cross(np.cross(Om, r), G)
         + Jwf @ [0, dq_w, 0] + p.m_y * p.g * np.cross(r, RTk) + [0, M_a, 0]
         + np.cross(M @ V - Mwf @ Vw, V))
    return F[0], F[2], T[1]


@PARAMS
def test_forces_match_vector_form_of_eq23(params):
    """X_u, X_w, Y_q are eq (23) in the plane (pins the Y_q typo fix: M_wf1 u_w w), with the
    printed wind Munk moment selected."""
    params = replace(params, wind_munk_moment="paper")
    x, _, wind = _random_states(20, 1)
    got = np.stack(longitudinal_forces(x, params, wind), axis=-1)
    want = np.array([_eq23_forces(xi, wi, params) for xi, wi in zip(x, wind, strict=True)])
    np.testing.assert_allclose(got, want, rtol=1e-12, atol=1e-12 * np.abs(want).max())


def _free_ballast_input(x, p):
    """u_y of a ballast with no internal force: Gamma_y' = m_y g R^T k - Omega x Gamma_y (16)."""
    th, q, G1, G3 = x[..., 0], x[..., 1], x[..., 6], x[..., 7]
    return np.stack([-p.m_y * p.g * np.sin(th) - q * G3, p.m_y * p.g * np.cos(th) + q * G1,
                     0 * th], axis=-1)


@PARAMS
def test_energy_rate_equals_aerodynamic_power(params):
    """Free ballast, still air: d/dt(T + potential) = F_A . V + M_a q exactly (eq 31 is a
    consistent mechanical system: Kirchhoff terms, gravity moment and coupling signs)."""
    p = params
    x, _, _ = _random_states(20, 2)
    f = longitudinal_rhs(x, _free_ballast_input(x, p), p)
    th, q, u, w, r1, r3, G1, G3, m_q = x.T[:9]
    # E = (M1 u^2 + M3 w^2 + J2 q^2)/2 + |Gamma_y|^2/(2 m_y) - m_bar g b3
    #     - m_y g (R r_y).k,   (R r_y).k = -r1 sin(theta) + r3 cos(theta)
    grad = np.stack([
        p.m_y * p.g * (r1 * np.cos(th) + r3 * np.sin(th)), p.J[1] * q, p.M[0] * u, p.M[2] * w,
        p.m_y * p.g * np.sin(th), -p.m_y * p.g * np.cos(th), G1 / p.m_y, G3 / p.m_y,
        0 * th, 0 * th, -p.m_bar(m_q) * p.g,
    ], axis=-1)
    _, _, _, alpha = air_relative(u, w, 0.0, 0.0)
    X_a, Z_a, M_a = longitudinal_aero(p, u, w, q)
    power = ((X_a * np.cos(alpha) - Z_a * np.sin(alpha)) * u
             + (X_a * np.sin(alpha) + Z_a * np.cos(alpha)) * w + M_a * q)
    np.testing.assert_allclose((grad * f).sum(-1), power, rtol=1e-11, atol=1e-9)


@PARAMS
@pytest.mark.parametrize("munk", ["air-relative", "paper"])
def test_uniform_wind_is_moving_air(params, munk):
    """A uniform, constant inertial wind W: with V = V_a + R^T W (and the ballast carried along),
    the translational equations are those of still air plus the body-frame rate of R^T W. The
    default (air-relative) Munk moment is Galilean invariant; the printed one differs by the
    wind Munk term M_wf V_a x V_w (from (M V - M_wf V_w) x V)."""
    p = replace(params, wind_munk_moment=munk)
    x, _, _ = _random_states(20, 3)
    th, q, u, w = x.T[:4]
    W1, W3 = 0.5 * np.cos(np.deg2rad(75.0)), -0.5 * np.sin(np.deg2rad(75.0))
    u_w, w_w = W1 * np.cos(th) - W3 * np.sin(th), W1 * np.sin(th) + W3 * np.cos(th)
    du_w, dw_w = -q * w_w, q * u_w  # d/dt (R^T W) = -Omega x R^T W
    wind = np.stack([u_w, w_w, 0 * q, du_w, dw_w, 0 * q], axis=-1)
    u_still = _free_ballast_input(x, p)
    x_wind = x.copy()
    x_wind[:, 2:4] += np.stack([u_w, w_w], -1)
    x_wind[:, 6:8] += p.m_y * np.stack([u_w, w_w], -1)
    u_wind = u_still + p.m_y * np.stack([du_w, dw_w, 0 * q], -1)
    f0 = longitudinal_rhs(x, u_still, p)
    fw = longitudinal_rhs(x_wind, u_wind, p, wind)
    np.testing.assert_allclose(fw[:, 2] - f0[:, 2], du_w, atol=1e-13)
    np.testing.assert_allclose(fw[:, 3] - f0[:, 3], dw_w, atol=1e-13)
    np.testing.assert_allclose(fw[:, 4:6], f0[:, 4:6], atol=1e-13)
    if munk == "paper":
        expected = (p.M_wf[2] * w * u_w - p.M_wf[0] * u * w_w) / p.J[1]
    else:
        expected = np.zeros_like(q)
    np.testing.assert_allclose(fw[:, 1] - f0[:, 1], expected, rtol=1e-9, atol=1e-12)


def test_scalar_and_batched_rhs_are_bitwise_equal():
    x, inputs, wind = _random_states(8, 4)
    batched = longitudinal_rhs(x, inputs, ASYM, wind)
    for i in range(8):
        np.testing.assert_array_equal(longitudinal_rhs(x[i], inputs[i], ASYM, wind[i]), batched[i])
        np.testing.assert_array_equal(
            longitudinal_rhs(x[i : i + 1], inputs[i : i + 1], ASYM, wind[i : i + 1])[0],
            longitudinal_rhs(x[i], inputs[i], ASYM, wind[i]),
        )
    zero_wind = longitudinal_rhs(x, inputs, ASYM, np.zeros(6))
    np.testing.assert_array_equal(zero_wind, longitudinal_rhs(x, inputs, ASYM))


# --- eqs (32)-(38) -------------------------------------------------------------------------


@PARAMS
def test_transformed_state_round_trip(params):
    x, inputs, _ = _random_states(10, 5)
    z = to_transformed_state(x, params, mdot_q=inputs[:, 2])
    assert z.shape == (10, len(TRANSFORMED_STATE_NAMES))
    np.testing.assert_allclose(from_transformed_state(z, params), x, rtol=1e-14, atol=1e-12)
    np.testing.assert_array_equal(z[:, 9], inputs[:, 2])
    np.testing.assert_allclose(np.stack(ballast_velocity(x, params), -1), z[:, 6:8], rtol=0)


@PARAMS
def test_force_from_acceleration_gives_commanded_ballast_acceleration(params):
    """Eq (31) driven by the force of eq (34): r_y'' = U (chain rule of eq 31's kinematic lines,
    i.e. eq 32, evaluated with eq 31's derivatives)."""
    p = params
    x, _, wind = _random_states(20, 6)
    U = np.random.default_rng(7).normal(size=(20, 3)) * [0.05, 0.05, 0.5]
    u_y1, u_y3 = force_from_acceleration(x, U, p, wind)
    f = longitudinal_rhs(x, np.stack([u_y1, u_y3, U[:, 2]], -1), p, wind)
    q, r1, r3 = x[:, 1], x[:, 4], x[:, 5]
    dr1, dr3 = ballast_velocity(x, p)
    ddr1 = f[:, 6] / p.m_y - f[:, 2] - f[:, 5] * q - r3 * f[:, 1]  # eq (32)
    ddr3 = f[:, 7] / p.m_y - f[:, 3] + f[:, 4] * q + r1 * f[:, 1]
    np.testing.assert_allclose(f[:, 4:6], np.stack([dr1, dr3], -1), rtol=0, atol=0)
    np.testing.assert_allclose(ddr1, U[:, 0], rtol=0, atol=1e-13)
    np.testing.assert_allclose(ddr3, U[:, 1], rtol=0, atol=1e-13)


@PARAMS
def test_closed_form_35_37_equals_eq31_with_eq34(params):
    """transformed_rhs (closed forms 35-38, signs corrected) = eq (31) + eq (34) + eq (38)."""
    p = params
    x, inputs, wind = _random_states(50, 8)
    U = np.random.default_rng(9).normal(size=(50, 3)) * [0.05, 0.05, 0.5]
    z = to_transformed_state(x, p, mdot_q=inputs[:, 2])
    dz = transformed_rhs(z, U, p, wind)
    u_y1, u_y3 = force_from_acceleration(x, U, p, wind)
    f = longitudinal_rhs(x, np.stack([u_y1, u_y3, z[:, 9]], -1), p, wind)
    for name, i_z, i_x in (("theta", 0, 0), ("q", 1, 1), ("u", 2, 2), ("w", 3, 3),
                           ("r_y", 4, 4), ("r_y3", 5, 5), ("m_q", 8, 8), ("b1", 10, 9),
                           ("b3", 11, 10)):
        np.testing.assert_allclose(dz[:, i_z], f[:, i_x], rtol=1e-12, atol=1e-14, err_msg=name)
    np.testing.assert_array_equal(dz[:, 6:8], U[:, :2])  # eq (38): r_y'' = U_y
    np.testing.assert_array_equal(dz[:, 9], U[:, 2])  # eq (38): m_q'' = U_b


def test_transformed_equilibrium_is_fixed_point_and_r_y3_held():
    z = to_transformed_state(_glide_equilibrium(-30.0), TABLE1)
    dz = transformed_rhs(z, np.zeros(3), TABLE1)
    np.testing.assert_allclose(dz[:10], 0.0, atol=1e-12)
    # r_y3 held by U_y3 = 0, rdot_y3 = 0 (the paper's use): it stays exactly 3 under RK4
    f = lambda t, s: transformed_rhs(s, np.array([0.01, 0.0, 0.1]), TABLE1)  # noqa: E731
    for _ in range(50):
        z = rk4_step(f, 0.0, z, 0.1)
    assert z[5] == 3.0 and z[7] == 0.0


def test_rk4_matches_dop853_and_batch_is_bitwise():
    """60 s of the transformed model under constant U from the xi = 20 deg glide, in a uniform
    75-degree wind (wind sample computed from the state at each stage)."""
    z0 = to_transformed_state(_glide_equilibrium(20.0), TABLE1)
    z0[6] = 0.02  # ballast moving
    U = np.array([-1e-3, 0.0, 0.02])
    W1, W3 = 0.5 * np.cos(np.deg2rad(75.0)), -0.5 * np.sin(np.deg2rad(75.0))

    def f(t, z):
        th, q = z[..., 0], z[..., 1]
        u_w, w_w = W1 * np.cos(th) - W3 * np.sin(th), W1 * np.sin(th) + W3 * np.cos(th)
        wind = np.stack([u_w, w_w, 0 * q, -q * w_w, q * u_w, 0 * q], axis=-1)
        return transformed_rhs(z, U, TABLE1, wind)

    ref = solve_ivp(f, (0.0, 60.0), z0, method="DOP853", rtol=1e-10, atol=1e-12).y[:, -1]
    z, zb = z0.copy(), np.stack([z0, z0 + 1e-3])
    for k in range(600):
        z = rk4_step(f, 0.1 * k, z, 0.1)
        zb = rk4_step(f, 0.1 * k, zb, 0.1)
    assert np.linalg.norm(z - ref) <= 1e-6 * np.linalg.norm(ref)  # ~5e-9 observed
    np.testing.assert_array_equal(zb[0], z)
    assert abs(z[6] - (0.02 - 1e-3 * 60.0)) < 1e-12  # rdot_y1 = rdot_y1(0) + U_y1 t
