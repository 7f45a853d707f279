"""6-DOF airship model (eqs 6-30): the properties that pin its physics.

Consistency with the longitudinal eq-(31) model and its transformed form, conservation laws of
the Kirchhoff (body-fluid-ballast) dynamics, SO(3) preservation, Table-2 fixed points, the
feedback transform r_y'' = U, batching, and RK4 against a tight DOP853 reference.
"""

from dataclasses import replace

import numpy as np
import pytest
from scipy.integrate import solve_ivp

from airship_gym.airship import longitudinal as lg
from airship_gym.airship import sixdof as sd
from airship_gym.airship import transformed as tr
from airship_gym.airship.aero_6dof import aerodynamics_6dof, wind_axes
from airship_gym.airship.equilibrium import TABLE2, glide_equilibrium
from airship_gym.airship.parameters import TABLE1
from airship_gym.airship.rotations import cross, orthonormality_error, rotation_from_rpy
from airship_gym.integrators import rk4_step

P = TABLE1
RNG = np.random.default_rng(6)


def _random_longitudinal(n: int) -> tuple[np.ndarray, np.ndarray, np.ndarray]:
    """Random eq-(31) states, inputs and wind samples over a generous envelope."""
    x = np.column_stack([
        RNG.uniform(-1.2, 1.2, n), RNG.uniform(-0.3, 0.3, n), RNG.uniform(-1, 3, n),
        RNG.uniform(-1, 1, n), RNG.uniform(-2, 2, n), RNG.uniform(0, 4, n),
        RNG.uniform(-300, 300, n), RNG.uniform(-100, 100, n), RNG.uniform(30, 90, n),
        RNG.uniform(-50, 50, n), RNG.uniform(-50, 50, n),
    ])
    u = RNG.normal(size=(n, 3)) * [50.0, 50.0, 1.0]
    w = RNG.normal(size=(n, 6)) * [0.5, 0.5, 0.05, 0.1, 0.1, 0.01]
    return x, u, w


def _random_3d(n: int, velocity_scale: float = 1.0) -> np.ndarray:
    """Random 6-DOF states (attitude anywhere, ballast moving)."""
    rpy = np.column_stack([
        RNG.uniform(-1, 1, n), RNG.uniform(-1.2, 1.2, n), RNG.uniform(-np.pi, np.pi, n)
    ])
    return sd.make_state(
        P, rpy=rpy, b=RNG.normal(size=(n, 3)) * 20,
        V=velocity_scale * (RNG.normal(size=(n, 3)) + np.array([2.0, 0, 0])),
        Omega=velocity_scale * RNG.normal(size=(n, 3)) * 0.1,
        r_y=RNG.normal(size=(n, 3)) + np.array([0, 0, 3.0]),
        rdot_y=velocity_scale * RNG.normal(size=(n, 3)) * 0.2,
        m_q=RNG.uniform(30, 90, n),
    )


def _random_inputs(n: int) -> np.ndarray:
    return np.column_stack([
        RNG.normal(size=(n, 4)) * 0.2, RNG.normal(size=(n, 3)) * 20,
        RNG.normal(size=(n, 3)) * 50, RNG.normal(size=n),
    ])


def _random_wind(n: int) -> np.ndarray:
    return RNG.normal(size=(n, 12)) * np.repeat([0.5, 0.05, 0.1, 0.01], 3)


def _rel(a: np.ndarray, b: np.ndarray) -> float:
    return float(np.max(np.abs(a - b) / (1.0 + np.abs(b))))


# --- (1) consistency with the longitudinal model -----------------------------------------


@pytest.mark.parametrize("munk", ["air-relative", "paper"])
@pytest.mark.parametrize("with_wind", [False, True])
def test_longitudinal_restriction_matches_eq31(with_wind, munk):
    params = replace(P, wind_munk_moment=munk)
    x, u, w = _random_longitudinal(500)
    wind = w if with_wind else None
    dl = lg.longitudinal_rhs(x, u, params, wind)
    d6 = sd.sixdof_rhs(
        sd.from_longitudinal_state(x), sd.from_longitudinal_inputs(u), params,
        None if wind is None else sd.from_longitudinal_wind(wind),
    )
    # R' = dR_y(theta)/dtheta * theta'
    th = x[:, 0]
    s, c, z = np.sin(th), np.cos(th), np.zeros_like(th)
    dR = np.column_stack([-s, z, c, z, z, z, -c, z, -s]) * dl[:, :1]
    np.testing.assert_array_equal(d6[:, 0:9], dR)
    for name, i in {"b1": 9, "b3": 11, "u": 12, "w": 14, "q": 16, "r_y1": 18, "r_y3": 20,
                    "Gamma_y1": 21, "Gamma_y3": 23, "m_q": 24}.items():
        assert _rel(d6[:, i], dl[:, lg.STATE_NAMES.index(name)]) < 1e-14, name
    # the plane is invariant: no lateral motion is generated (b2, v, p, r, r_y2, Gamma_y2)
    np.testing.assert_array_equal(d6[:, [10, 13, 15, 17, 19, 22]], 0.0)


def test_transformed_restriction_matches_longitudinal_transformed():
    x, u, w = _random_longitudinal(300)
    zl = tr.to_transformed_state(x, P, mdot_q=u[:, 2])
    U = RNG.normal(size=(300, 3)) * [0.05, 0.05, 0.5]
    dl = tr.transformed_rhs(zl, U, P, w)
    z6 = sd.to_transformed_state(sd.from_longitudinal_state(x), P, mdot_q=u[:, 2])
    U6 = np.zeros((300, 11))
    U6[:, 7], U6[:, 9], U6[:, 10] = U[:, 0], U[:, 1], U[:, 2]
    d6 = sd.transformed_sixdof_rhs(z6, U6, P, sd.from_longitudinal_wind(w))
    for name, i in {"u": 12, "w": 14, "q": 16, "r_y1": 18, "r_y3": 20, "rdot_y1": 21,
                    "rdot_y3": 23, "m_q": 24, "mdot_q": 25, "b1": 9, "b3": 11}.items():
        assert _rel(d6[:, i], dl[:, tr.TRANSFORMED_STATE_NAMES.index(name)]) < 1e-12, name
    np.testing.assert_allclose(d6[:, [10, 13, 15, 17, 19, 22]], 0.0, atol=1e-15)


# --- (2) conservation laws of the Kirchhoff dynamics -------------------------------------


def _free_ballast_inputs(x: np.ndarray, gravity: bool) -> np.ndarray:
    """u_y for a ballast on which the hull exerts no force (eq 16 with f_y = 0)."""
    u = np.zeros((*x.shape[:-1], 11))
    u[..., 7:10] = -cross(x[..., 15:18], x[..., 21:24])  # -Omega^ Gamma_y
    if gravity:
        u[..., 7:10] += P.m_y * P.g * x[..., 6:9]  # + R^T m_y g k
    return u


def _energy_rate(x: np.ndarray, dx: np.ndarray) -> np.ndarray:
    """dT_h/dt along dx (T_h = V.MV/2 + Omega.J Omega/2 + |Gamma_y|^2/(2 m_y), still air)."""
    return (np.sum(P.M * x[:, 12:15] * dx[:, 12:15], 1)
            + np.sum(P.J * x[:, 15:18] * dx[:, 15:18], 1)
            + np.sum(x[:, 21:24] * dx[:, 21:24], 1) / P.m_y)


def test_power_balance_of_internal_and_thrust_forces():
    """dT_h/dt = (force on the ballast) . rdot_y + F_p . (velocity of r_p), exactly."""
    params = replace(P, r_p=(-4.0, 0.5, 1.0))
    x, u = _random_3d(200), _random_inputs(200)
    dx = sd.sixdof_rhs(x, u, params, aerodynamics=False, gravity=False)
    f_y = u[:, 7:10] + cross(x[:, 15:18], x[:, 21:24])  # R^T f_y = u_y + Omega^ Gamma_y
    v_p = x[:, 12:15] + cross(x[:, 15:18], np.asarray(params.r_p))
    power = np.sum(f_y * dx[:, 18:21], 1) + np.sum(u[:, 4:7] * v_p, 1)
    np.testing.assert_allclose(_energy_rate(x, dx), power, rtol=1e-11, atol=1e-9)
    T = sd.kinetic_energy(x, params)
    np.testing.assert_allclose(
        T, 0.5 * np.sum(P.M * x[:, 12:15] ** 2 + P.J * x[:, 15:18] ** 2, 1)
        + 0.5 * np.sum(x[:, 21:24] ** 2, 1) / P.m_y, rtol=1e-14)


def test_energy_with_gravity_is_conserved_for_a_free_ballast():
    x = _random_3d(200)
    u = _free_ballast_inputs(x, gravity=True)
    u[:, 10] = 0.0
    dx = sd.sixdof_rhs(x, u, P, aerodynamics=False, gravity=True)
    h = 1e-6  # potential rate by central difference along dx (it is linear in b, R and r_y)
    dV = (sd.potential_energy(x + h * dx, P) - sd.potential_energy(x - h * dx, P)) / (2 * h)
    np.testing.assert_allclose(_energy_rate(x, dx) + dV, 0.0, atol=1e-6 * np.max(np.abs(dV)))


def _momentum_rates(x: np.ndarray, dx: np.ndarray) -> tuple[np.ndarray, np.ndarray]:
    """d/dt of the inertial momenta (tau, pi) of eq (15) along dx, analytically."""
    R, dR = x[:, 0:9].reshape(-1, 3, 3), dx[:, 0:9].reshape(-1, 3, 3)
    Gamma, Pi = sd.body_momenta(x, P)
    dGamma = P.M * dx[:, 12:15] + dx[:, 21:24]
    dPi = (P.J * dx[:, 15:18] + cross(dx[:, 18:21], x[:, 21:24])
           + cross(x[:, 18:21], dx[:, 21:24]))
    mv = np.einsum
    tau = mv("nij,nj->ni", R, Gamma)
    dtau = mv("nij,nj->ni", dR, Gamma) + mv("nij,nj->ni", R, dGamma)
    dpi = (mv("nij,nj->ni", dR, Pi) + mv("nij,nj->ni", R, dPi) + cross(dx[:, 9:12], tau)
           + cross(x[:, 9:12], dtau))
    return dtau, dpi


def test_momenta_are_conserved_by_the_continuous_dynamics():
    """Any internal ballast force u_y (and balloonet rate) leaves tau and pi constant."""
    x, u = _random_3d(200), _random_inputs(200)
    u[:, 0:7] = 0.0  # no surfaces, no thrust
    dx = sd.sixdof_rhs(x, u, P, aerodynamics=False, gravity=False)
    dtau, dpi = _momentum_rates(x, dx)
    tau, pi = sd.inertial_momenta(x, P)
    assert np.max(np.abs(dtau)) < 1e-12 * np.max(np.abs(tau)) * 100
    assert np.max(np.abs(dpi)) < 1e-12 * np.max(np.abs(pi)) * 100


def _drifts(x0: np.ndarray, x1: np.ndarray) -> tuple[float, float, float]:
    T0, T1 = sd.kinetic_energy(x0, P), sd.kinetic_energy(x1, P)
    (t0, p0), (t1, p1) = sd.inertial_momenta(x0, P), sd.inertial_momenta(x1, P)
    return (abs(T1 - T0) / T0, float(np.linalg.norm(t1 - t0) / np.linalg.norm(t0)),
            float(np.linalg.norm(p1 - p0) / np.linalg.norm(p0)))


_X0_3D = sd.make_state(
    P, rpy=(0.2, -0.3, 1.0), b=(5.0, -3.0, 2.0), V=(2.0, 0.3, -0.2), Omega=(0.05, -0.08, 0.1),
    r_y=(0.5, -0.2, 3.0), rdot_y=(0.1, 0.05, -0.02), m_q=60.0,
)


def test_rk4_drift_of_energy_and_momenta_over_100s_free_ballast():
    """Free ballast (no internal force), no aero/gravity: RK4 dt = 0.1 s for 100 s."""
    def f(_t, x):
        return sd.sixdof_rhs(x, _free_ballast_inputs(x, False), P, aerodynamics=False,
                             gravity=False)

    x = _X0_3D.copy()
    for _ in range(1000):
        x = sd.renormalize_attitude(rk4_step(f, 0.0, x, 0.1))
    dT, dtau, dpi = _drifts(_X0_3D, x)
    # measured: 8.7e-11, 4.4e-11, 3.2e-9
    assert dT < 1e-9 and dtau < 1e-9 and dpi < 3e-8


def test_rk4_drift_of_energy_and_momenta_over_100s_locked_ballast():
    """Transformed model with U = 0 and the ballast at rest: a rigid body (Kirchhoff)."""
    z0 = sd.to_transformed_state(_X0_3D, P)
    z0[21:24] = 0.0
    z = z0.copy()
    for _ in range(1000):
        z = sd.sixdof_step(z, np.zeros(11), P, 0.1, transformed=True, aerodynamics=False,
                           gravity=False)
    np.testing.assert_allclose(z[18:24], z0[18:24], atol=1e-12)
    dT, dtau, dpi = _drifts(sd.from_transformed_state(z0, P), sd.from_transformed_state(z, P))
    assert dT < 1e-9 and dtau < 1e-9 and dpi < 3e-8


# --- (3) SO(3) over an episode -----------------------------------------------------------


def test_attitude_stays_orthonormal_over_300s():
    """300 s, three 3-D runs batched (rudder turns, ballast moved sideways by a PD loop on the
    transformed model, wind), RK4 at dt = 0.2 s with the per-step renormalization."""
    eq = glide_equilibrium(-30.0, 2.0, P)
    z = sd.to_transformed_state(sd.from_longitudinal_state(eq.to_state(P)), P)
    z = np.repeat(z[None], 3, 0)
    u = np.zeros((3, 11))
    u[:, 2] = (0.1, -0.2, 0.3)  # rudder
    r_target = np.array([[eq.r_y1, 0.3, 3.0], [eq.r_y1, -0.5, 2.5], [0.0, 0.8, 3.0]])
    wind = np.zeros((3, 12))
    wind[:, 0:3] = (-0.3, 0.2, 0.1)
    for _ in range(1500):
        u[:, 7:10] = -0.05 * (z[:, 18:21] - r_target) - 0.5 * z[:, 21:24]  # PD on U_y
        z = sd.sixdof_step(z, u, P, 0.2, wind=wind, transformed=True)
    assert np.all(np.isfinite(z))
    err = orthonormality_error(sd.attitude(z))
    assert np.all(err < 1e-9)  # measured ~3e-16 (about 1e-10 without renormalization)
    phi, _, _ = sd.attitude_rpy(z)
    assert np.all(np.abs(phi) > 1e-3)  # really three-dimensional


# --- (4) equilibria ----------------------------------------------------------------------


@pytest.mark.parametrize("xi", TABLE2["glide_angle_deg"])
def test_table2_equilibrium_is_fixed_point(xi):
    """Table-2 trims (any heading) are fixed points of V, Omega, R, r_y, Gamma_y, m_q."""
    eq = glide_equilibrium(xi, 2.0, P)
    x = sd.from_longitudinal_state(eq.to_state(P))
    psi = RNG.uniform(-np.pi, np.pi, 8)
    R = rotation_from_rpy(0.0, eq.theta, psi)
    xs = np.repeat(x[None], 8, 0)
    xs[:, 0:9] = R.reshape(8, 9)
    dx = sd.sixdof_rhs(xs, np.zeros(11), P)
    scale = {12: 2.0, 15: 1.0, 18: 1.0, 21: 200.0}
    for i, ref in scale.items():
        assert np.max(np.abs(dx[:, i:i + 3])) < 1e-12 * ref, sd.STATE_NAMES[i]
    np.testing.assert_array_equal(dx[:, 0:9], 0.0)
    assert np.max(np.abs(dx[:, 24])) == 0.0
    # the CB flies along the glide path at the airspeed, on the heading psi
    np.testing.assert_allclose(np.linalg.norm(dx[:, 9:12], axis=1), 2.0, rtol=1e-12)
    np.testing.assert_allclose(np.arctan2(dx[:, 10], dx[:, 9]), psi, atol=1e-12)
    np.testing.assert_allclose(-dx[:, 11] / 2.0, np.sin(np.radians(xi)), atol=1e-12)


# --- (5) feedback transform --------------------------------------------------------------


@pytest.mark.parametrize("with_wind", [False, True])
def test_transformed_model_gives_commanded_ballast_acceleration(with_wind):
    """r_y'' = U (eq 27): by eq (24) from the force model's derivatives, and numerically."""
    n = 100
    x, u = _random_3d(n), _random_inputs(n)
    wind = _random_wind(n) if with_wind else None
    U = RNG.normal(size=(n, 3)) * 0.1
    u_y = sd.ballast_force_for_acceleration(x, U, u[:, 0:4], u[:, 4:7], P, wind)
    u[:, 7:10] = u_y
    dx = sd.sixdof_rhs(x, u, P, wind)
    Om, r_y, dr_y = x[:, 15:18], x[:, 18:21], dx[:, 18:21]
    # eq (24): r_y'' = Gamma_y'/m_y - V' - Omega' x r_y - Omega x r_y'
    ddr = u_y / P.m_y - dx[:, 12:15] - cross(dx[:, 15:18], r_y) - cross(Om, dr_y)
    np.testing.assert_allclose(ddr, U, rtol=0, atol=1e-13)
    # independently: derivative of rdot_y(x) along the flow (central difference)
    h = 1e-5
    fd = (sd.ballast_velocity(x + h * dx, P) - sd.ballast_velocity(x - h * dx, P)) / (2 * h)
    np.testing.assert_allclose(fd, U, atol=1e-8)
    # the transformed right-hand side is the force model under this feedback
    z = sd.to_transformed_state(x, P, mdot_q=u[:, 10])
    ut = u.copy()
    ut[:, 7:10], ut[:, 10] = U, RNG.normal(size=n)
    dz = sd.transformed_sixdof_rhs(z, ut, P, wind)
    np.testing.assert_allclose(dz[:, :21], dx[:, :21], rtol=1e-12, atol=1e-14)
    np.testing.assert_array_equal(dz[:, 21:24], U)
    np.testing.assert_array_equal(dz[:, 24], u[:, 10])
    np.testing.assert_array_equal(dz[:, 25], ut[:, 10])


def test_ballast_coupling_is_symmetric_positive_definite():
    C = sd.ballast_coupling(RNG.normal(size=(50, 3)) * 3, P)
    np.testing.assert_allclose(C, np.swapaxes(C, 1, 2), atol=1e-18)
    assert np.all(np.linalg.eigvalsh(C) > 0)


def test_state_round_trip_through_transformed_form():
    x = _random_3d(20)
    np.testing.assert_allclose(
        sd.from_transformed_state(sd.to_transformed_state(x, P), P), x, rtol=1e-14, atol=1e-12
    )


# --- wind --------------------------------------------------------------------------------


def test_uniform_steady_wind_is_moving_air():
    """A constant inertial wind W: seen from the air, the airship obeys the still-air model.

    Body-frame wind V_w = R^T W has V_w' = V_w x Omega; the air-frame state has V - V_w and
    Gamma_y - m_y V_w and the air-frame ballast force u_y - m_y V_w'. Then V' - V_w' and
    Omega' equal the still-air ones (default Munk moment; the printed one fails this).
    """
    n = 100
    x, u = _random_3d(n), _random_inputs(n)
    W = RNG.normal(size=(n, 3)) * 0.5
    R = sd.attitude(x)
    V_w = np.einsum("nji,nj->ni", R, W)
    dV_w = cross(V_w, x[:, 15:18])
    wind = np.concatenate([V_w, np.zeros((n, 3)), dV_w, np.zeros((n, 3))], axis=1)
    dx = sd.sixdof_rhs(x, u, P, wind)
    xa, ua = x.copy(), u.copy()
    xa[:, 12:15] -= V_w
    xa[:, 21:24] -= P.m_y * V_w
    ua[:, 7:10] -= P.m_y * dV_w
    dxa = sd.sixdof_rhs(xa, ua, P)
    np.testing.assert_allclose(dx[:, 12:15] - dV_w, dxa[:, 12:15], rtol=1e-12, atol=1e-12)
    np.testing.assert_allclose(dx[:, 15:18], dxa[:, 15:18], rtol=1e-12, atol=1e-13)
    np.testing.assert_allclose(dx[:, 18:21], dxa[:, 18:21], rtol=1e-12, atol=1e-13)
    dxp = sd.sixdof_rhs(x, u, replace(P, wind_munk_moment="paper"), wind)
    assert np.max(np.abs(dxp[:, 15:18] - dxa[:, 15:18])) > 1e-3


# --- aerodynamics ------------------------------------------------------------------------


def test_wind_axes_drag_opposes_air_velocity():
    V_a = RNG.normal(size=(50, 3)) + np.array([2.0, 0, 0])
    airspeed, _, _, R_ab = wind_axes(V_a)
    np.testing.assert_allclose(R_ab[:, :, 0] * airspeed[:, None], V_a, atol=1e-14)
    assert np.max(orthonormality_error(R_ab)) < 1e-15
    np.testing.assert_allclose(np.linalg.det(R_ab), 1.0, atol=1e-14)
    params = replace(P, C_X1=-1e-9, C_Y1=0.0, C_Z1=0.0, C_Ydelta=0.0, C_Zdelta=0.0)
    F, _ = aerodynamics_6dof(params, V_a, np.zeros(3), 0.0, np.zeros(4))
    np.testing.assert_allclose(np.cross(F, V_a), 0.0, atol=1e-9)
    assert np.all(np.sum(F * V_a, 1) < 0)


def test_zero_airspeed_gives_no_force_and_no_nan():
    F, M = aerodynamics_6dof(P, np.zeros(3), np.array([0.1, -0.2, 0.3]), 0.0, np.ones(4))
    np.testing.assert_array_equal(F, 0.0)
    np.testing.assert_allclose(M, np.asarray(P.K1) * [0.1, -0.2, 0.3]
                               + np.asarray(P.K2) * [0.01, -0.04, 0.09])


def test_control_surface_signs():
    """Elevator u_dea > 0: lift up, nose down; rudder u_dra > 0: tail to starboard, nose left."""
    V = np.array([2.0, 0.0, 0.0])
    base_F, base_M = aerodynamics_6dof(P, V, np.zeros(3), 0.0, np.zeros(4))
    F, M = aerodynamics_6dof(P, V, np.zeros(3), 0.0, np.array([0.1, 0, 0, 0]))
    assert F[2] < base_F[2] and M[1] < base_M[1]
    F, M = aerodynamics_6dof(P, V, np.zeros(3), 0.0, np.array([0, 0, 0.1, 0]))
    assert F[1] > 0 and M[2] < 0
    F, M = aerodynamics_6dof(P, V, np.zeros(3), 0.0, np.array([0, 0.1, 0, 0.1]))
    assert M[0] > 0


# --- (6) batching and integrator accuracy ------------------------------------------------


def test_batched_rhs_equals_rows():
    n = 7
    x, u, w = _random_3d(n), _random_inputs(n), _random_wind(n)
    d = sd.sixdof_rhs(x, u, P, w)
    z = sd.to_transformed_state(x, P, 0.3)
    dz = sd.transformed_sixdof_rhs(z, u, P, w)
    for i in range(n):
        np.testing.assert_array_equal(sd.sixdof_rhs(x[i], u[i], P, w[i]), d[i])
        np.testing.assert_array_equal(sd.transformed_sixdof_rhs(z[i], u[i], P, w[i]), dz[i])
    np.testing.assert_array_equal(sd.sixdof_rhs(x, u[0], P), sd.sixdof_rhs(x, u[:1], P))
    step = sd.sixdof_step(x, u, P, 0.1, 2, w)
    np.testing.assert_array_equal(step[3], sd.sixdof_step(x[3], u[3], P, 0.1, 2, w[3]))


def test_bad_shapes_raise():
    with pytest.raises(ValueError, match="x must have shape"):
        sd.sixdof_rhs(np.zeros(24), np.zeros(11), P)
    with pytest.raises(ValueError, match="inputs"):
        sd.sixdof_rhs(np.zeros(25), np.zeros(3), P)
    with pytest.raises(ValueError, match="wind"):
        sd.sixdof_rhs(np.zeros(25), np.zeros(11), P, np.zeros(6))


def test_rk4_matches_dop853_in_a_turn():
    """30 s from the 20-deg Table-2 trim with rudder and differential elevator, the ballast held
    near its trim by a PD loop on the transformed model: RK4 dt = 0.1 s vs DOP853 rtol 1e-10.

    (With the ballast force u_y = 0 the ballast is free in the hull and the airship tumbles
    within 20 s -- the open-loop trim is unstable, section 3.4 -- so that is no accuracy test.)
    """
    eq = glide_equilibrium(20.0, 2.0, P)
    z0 = sd.to_transformed_state(sd.from_longitudinal_state(eq.to_state(P)), P)
    r_e = z0[18:21].copy()

    def f(_t, z):
        u = np.zeros(11)
        u[1], u[2] = 0.05, 0.2  # differential elevator, rudder
        u[7:10] = -0.1 * (z[18:21] - r_e) - 0.5 * z[21:24]  # PD ballast acceleration
        return sd.transformed_sixdof_rhs(z, u, P)

    ref = solve_ivp(f, (0.0, 30.0), z0, method="DOP853", rtol=1e-10, atol=1e-12).y[:, -1]
    z = z0.copy()
    for _ in range(300):
        z = sd.renormalize_attitude(rk4_step(f, 0.0, z, 0.1))
    err = np.abs(z - ref) / np.maximum(np.abs(ref), 1.0)
    assert np.max(err) < 1e-6, np.max(err)  # measured 1.9e-8
    assert sd.attitude_rpy(ref)[2] < -0.3  # positive rudder turned the nose left (-0.45 rad)
