"""Aerodynamics of the airship, eqs (1)-(5)."""

from __future__ import annotations

import numpy as np
import pytest
from hypothesis import given, settings
from hypothesis import strategies as st

from airship_gym.airship.aerodynamics import (
    aerodynamic_coefficients,
    air_relative,
    dynamic_pressure,
    longitudinal_aero,
)
from airship_gym.airship.parameters import TABLE1

speeds = st.floats(-5.0, 5.0, allow_nan=False)
rates = st.floats(-2.0, 2.0, allow_nan=False)


def _body_force(u_a, w_a, q_a=0.0):
    """Body-frame (forward, down) aerodynamic force, as eq (31) rotates it."""
    _, _, _, alpha = air_relative(u_a, w_a, 0.0, 0.0)
    X_a, Z_a, _ = longitudinal_aero(TABLE1, u_a, w_a, q_a)
    return X_a * np.cos(alpha) - Z_a * np.sin(alpha), X_a * np.sin(alpha) + Z_a * np.cos(alpha)


def test_air_relative_velocity_and_angle_of_attack():
    u_a, w_a, V_a, alpha = air_relative(2.0, 0.3, 0.5, -0.2)
    assert (u_a, w_a) == (1.5, 0.5)
    assert V_a == pytest.approx(np.hypot(1.5, 0.5), rel=1e-15)
    assert alpha == pytest.approx(np.arctan(0.5 / 1.5), rel=1e-15)  # w_a > 0 (down): alpha > 0
    assert air_relative(0.0, 0.0, 0.0, 0.0)[3] == 0.0


def test_table1_point_values():
    """Q A^(2/3) C_X, Q A^(2/3) C_Z and Q A C_m at V_a = 2 m/s, alpha = -4.141 deg (Table 2)."""
    alpha = np.deg2rad(-4.141)
    X_a, Z_a, M_a = longitudinal_aero(TABLE1, 2.0 * np.cos(alpha), 2.0 * np.sin(alpha), 0.0)
    Q = 0.5 * 1.29 * 2.0**2
    assert dynamic_pressure(TABLE1, 2.0) == pytest.approx(Q, rel=1e-15)
    assert X_a == pytest.approx(Q * 500 ** (2 / 3) * (-0.2461 - 2.4611 * alpha**2), rel=1e-13)
    assert Z_a == pytest.approx(Q * 500 ** (2 / 3) * (-9.8443 * alpha), rel=1e-13)
    assert M_a == pytest.approx(Q * 500 * (-1.5504 * alpha), rel=1e-13)
    assert X_a < 0 and Z_a > 0  # drag; alpha < 0 gives lift along +e3 of the velocity frame


def test_no_force_without_relative_motion():
    assert longitudinal_aero(TABLE1, 0.0, 0.0, 0.0) == (0.0, 0.0, 0.0)


@settings(max_examples=200, deadline=None)
@given(u_a=speeds, w_a=speeds)
def test_drag_opposes_air_relative_velocity(u_a, w_a):
    F1, F3 = _body_force(u_a, w_a)
    assert F1 * u_a + F3 * w_a <= 0.0  # power of F_A along V_a is X_a V_a, X_a = Q A^2/3 C_X < 0


@settings(max_examples=200, deadline=None)
@given(q_a=rates)
def test_rotational_damping_opposes_rotation(q_a):
    """K12 q + K22 q|q| (eq 3, signed quadratic term) is odd in q and dissipative."""
    _, _, M_pos = longitudinal_aero(TABLE1, 0.0, 0.0, q_a)
    _, _, M_neg = longitudinal_aero(TABLE1, 0.0, 0.0, -q_a)
    assert M_pos == -M_neg
    assert M_pos * q_a <= 0.0
    assert M_pos == pytest.approx(-300.0 * q_a - 300.0 * q_a * abs(q_a), rel=1e-15, abs=0)


def test_coefficients_reduce_to_longitudinal_and_broadcast():
    alpha = np.linspace(-0.3, 0.3, 7)
    C_X, C_Y, C_Z, C_l, C_m, C_n = aerodynamic_coefficients(TABLE1, alpha)
    np.testing.assert_array_equal(C_X, TABLE1.C_X0 + TABLE1.C_X1 * alpha**2)
    np.testing.assert_array_equal(C_Z, TABLE1.C_Z1 * alpha)
    np.testing.assert_array_equal(C_m, TABLE1.C_m1 * alpha)
    assert C_Y == C_l == C_n == 0.0
    beta, phi = 0.1, -0.05
    C = aerodynamic_coefficients(TABLE1, 0.2, beta, phi)
    assert C[0] == pytest.approx(TABLE1.C_X0 + TABLE1.C_X1 * (0.04 + 0.01), rel=1e-15)
    assert C[1] == pytest.approx(TABLE1.C_Y1 * (phi + beta), rel=1e-15)
    assert C[2] == pytest.approx(TABLE1.C_Z1 * (0.2 + phi), rel=1e-15)
    assert C[3] == pytest.approx(TABLE1.C_l1 * phi, rel=1e-15)
    assert C[5] == pytest.approx(TABLE1.C_n1 * beta, rel=1e-15)


def test_batched_aero_equals_scalar_calls():
    rng = np.random.default_rng(3)
    u_a, w_a, q_a = rng.normal(size=(3, 50))
    batched = longitudinal_aero(TABLE1, u_a, w_a, q_a)
    for i in range(50):
        scalar = longitudinal_aero(TABLE1, u_a[i], w_a[i], q_a[i])
        assert all(b[i] == s for b, s in zip(batched, scalar, strict=True))
