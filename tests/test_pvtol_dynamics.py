"""Properties of the pure PVTOL dynamics (eq 5 / eq 11) and its RK4 stepping."""

from __future__ import annotations

import math

import numpy as np
import pytest
from scipy.integrate import solve_ivp

from airship_gym.pvtol.dynamics import (
    HOVER_CONTROL,
    pvtol_rhs,
    rk4_step,
    zero_dynamics_control,
    zero_dynamics_rhs,
)
from airship_gym.pvtol.references import ManeuverReference, ReferenceSample

PAPER_X0 = (1.5, 0.0, -0.5, 0.2, 0.28, 0.0)
PAPER_LQR_GAIN = (-3.1623, 5.3487, 8.7283, 12.3428)  # sec 3, on (e1, e2, eta1 - 0, eta2 - 0)


def paper_feedback(
    x: tuple[float, ...], r: ReferenceSample, eps: float, k1: float = 1.5, k2: float = 4.0
) -> tuple[float, float]:
    """Eqs (12), (27), (29), (31) with eta_d = 0: a smooth stabilizing closed loop."""
    e1, e2 = x[0] - r.y[0], x[1] - r.y[1]
    e3, e4 = x[2] - r.z[0], x[3] - r.z[1]
    s, c = math.sin(x[4]), math.cos(x[4])
    eta1, eta2 = x[4], eps * x[5] - e2 * c - e4 * s  # eq (12)
    kh = PAPER_LQR_GAIN
    v1 = -(kh[0] * e1 + kh[1] * e2 + kh[2] * eta1 + kh[3] * eta2)  # eq (29)
    v2 = -k1 * e4 - k2 * e3  # eq (27)
    u1 = (r.z[2] + 1.0 + v2) * c - (v1 + r.y[2]) * s  # eq (31)
    u2 = ((v2 + r.z[2] + 1.0) * s + (v1 + r.y[2]) * c) / eps  # eq (31)
    return u1, u2


def test_rhs_shapes_and_single_row_match_batch() -> None:
    rng = np.random.default_rng(1)
    x = rng.normal(size=(5, 6))
    u = rng.normal(size=(5, 2))
    batch = pvtol_rhs(x, u, 0.5, (0.1, -0.2))
    assert batch.shape == (5, 6)
    assert np.array_equal(pvtol_rhs(x[2], u[2], 0.5, (0.1, -0.2)), batch[2])


def test_rhs_matches_eq_5() -> None:
    y, vy, z, vz, phi, w = 0.3, -0.1, 0.2, 0.4, 0.7, -0.3
    u1, u2, eps = 1.3, 0.8, 0.5
    xdot = pvtol_rhs(np.array([y, vy, z, vz, phi, w]), np.array([u1, u2]), eps)
    expected = [
        vy, -u1 * math.sin(phi) + eps * u2 * math.cos(phi),
        vz, u1 * math.cos(phi) + eps * u2 * math.sin(phi) - 1.0,
        w, u2,
    ]
    np.testing.assert_allclose(xdot, expected, rtol=0, atol=1e-15)


def test_hover_equilibrium_is_fixed_point() -> None:
    x = (0.7, 0.0, -0.3, 0.0, 0.0, 0.0)
    assert rk4_step(x, HOVER_CONTROL, 0.5, 0.01, 4) == x
    np.testing.assert_array_equal(pvtol_rhs(np.array(x), np.array(HOVER_CONTROL), 0.5), 0.0)


@pytest.mark.parametrize("eps", [0.2, 0.5, 0.8])
def test_zero_dynamics_appear_when_outputs_are_held_at_zero(eps: float) -> None:
    """With u from eq (6) y'' = z'' = 0 and phi'' is eq (7): an unstable saddle at phi = 0."""
    phi, w = 0.05, 0.0
    u = zero_dynamics_control(phi, eps)
    xdot = pvtol_rhs(np.array([0.0, 0.0, 0.0, 0.0, phi, w]), np.array(u), eps)
    np.testing.assert_allclose(xdot[[1, 3]], 0.0, atol=1e-15)
    assert xdot[5] == pytest.approx(zero_dynamics_rhs(phi, w, eps)[1], rel=1e-15)
    # held continuously (feedback inside the RHS), the outputs stay at zero and phi follows
    # eq (7), which near phi = 0 is the saddle of eq (10): phi(t) = phi0 cosh(t / sqrt(eps))
    def f(_t: float, s: np.ndarray) -> np.ndarray:
        return pvtol_rhs(s, np.array(zero_dynamics_control(s[4], eps)), eps)

    sol = solve_ivp(f, (0.0, 1.0), [0.0, 0.0, 0.0, 0.0, 1e-6, 0.0], rtol=1e-12, atol=1e-16)
    assert np.max(np.abs(sol.y[[0, 1, 2, 3]])) < 1e-14
    assert sol.y[4, -1] == pytest.approx(1e-6 * math.cosh(1.0 / math.sqrt(eps)), rel=1e-6)


def test_rk4_at_env_step_matches_dop853_over_120s_closed_loop() -> None:
    """Default env step (dt = 0.01 s, substeps = 1), zero-order-hold input, Sim-2 maneuver."""
    eps, dt, n = 0.5, 0.01, 12000
    ref = ManeuverReference()

    def held(u: tuple[float, float]):
        def f(_t: float, s: np.ndarray) -> np.ndarray:
            return pvtol_rhs(s, np.asarray(u), eps)
        return f

    x = PAPER_X0
    x_ref = np.array(PAPER_X0)
    worst = 0.0
    for k in range(n):
        r = ref.sample(k * dt)
        x = rk4_step(x, paper_feedback(x, r, eps), eps, dt)
        u_ref = paper_feedback(tuple(x_ref.tolist()), r, eps)
        sol = solve_ivp(held(u_ref), (0.0, dt), x_ref, method="DOP853", rtol=1e-10, atol=1e-12)
        x_ref = sol.y[:, -1]
        worst = max(worst, np.max(np.abs(np.array(x) - x_ref)) / max(1.0, np.max(np.abs(x_ref))))
    assert worst < 1e-6
    assert abs(x[0] - ref.sample(n * dt).y[0]) < 0.1  # the loop really tracked


def test_rk4_roll_update_is_the_exact_double_integrator_step() -> None:
    """RK4's roll update phi + h/6 (w + 4 w2 + w4) is phi + h (w + h/2 u2) exactly for
    phi'' = u2 held; the stepper ends at stage 4's roll, that expression, and returns the
    sin/cos of it (the next step's first stage)."""
    from airship_gym.integrators import rk4_step as generic_rk4
    from airship_gym.pvtol.dynamics import pvtol_rhs, rk4_substeps

    rng = np.random.default_rng(7)
    for _ in range(200):
        x = tuple(rng.normal(0.0, 1.0, 6).tolist())
        u1, u2, h = rng.uniform(0.0, 3.0), rng.uniform(-20.0, 20.0), 0.01
        new, s, c = rk4_substeps(x, u1, u2, 0.5, 0.0, 0.0, h, 1, math.sin(x[4]), math.cos(x[4]))
        assert new[4] == x[4] + h * (x[5] + 0.5 * h * u2)
        assert (s, c) == (math.sin(new[4]), math.cos(new[4]))
        u = np.array([u1, u2])
        ref = generic_rk4(lambda t, z, u=u: pvtol_rhs(z, u, 0.5), 0.0, np.array(x), h, 1)
        np.testing.assert_allclose(new, ref, rtol=1e-15, atol=1e-15)
