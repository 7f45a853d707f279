"""Wind model: convention, body-frame transform, seeded gusts, Galilean invariance of eq (31)."""

from dataclasses import replace

import numpy as np
import pytest

from airship_gym.airship.equilibrium import glide_equilibrium
from airship_gym.airship.longitudinal import longitudinal_rhs
from airship_gym.airship.parameters import TABLE1
from airship_gym.airship.wind_direction import wind_vector
from airship_gym.integrators import rk4_step
from airship_gym.wind import WindModel, body_wind, inertial_from_body


def test_convention_angle_toward_below_horizontal():
    np.testing.assert_allclose(wind_vector(1.0, 0.0), (1.0, 0.0), atol=1e-15)  # tailwind
    np.testing.assert_allclose(wind_vector(1.0, 90.0), (0.0, 1.0), atol=1e-15)  # downdraft
    np.testing.assert_allclose(wind_vector(1.0, 180.0), (-1.0, 0.0), atol=1e-15)  # headwind
    W1, W3 = wind_vector(0.5, 155.0)  # Table 3: backward, 25 deg below the horizontal
    assert W1 < 0 and W3 > 0 and np.degrees(np.arctan2(W3, -W1)) == pytest.approx(25.0)


def test_constant_wind_has_zero_inertial_rate():
    m = WindModel(speed=0.7, angle_deg=30.0)
    for t in (0.0, 1.3, 100.0):
        s = m.inertial(t)
        np.testing.assert_allclose(s, [*wind_vector(0.7, 30.0), 0.0, 0.0], atol=1e-15)


def test_body_transform_round_trips():
    rng = np.random.default_rng(1)
    W = rng.normal(size=(50, 2))
    theta = rng.uniform(-np.pi, np.pi, 50)
    sample = np.concatenate([W, np.zeros((50, 2))], axis=1)
    b = body_wind(sample, theta, 0.0)
    np.testing.assert_allclose(inertial_from_body(b[:, 0], b[:, 1], theta), W, atol=1e-14)
    np.testing.assert_allclose(np.hypot(b[:, 0], b[:, 1]), np.hypot(*W.T), atol=1e-14)
    # batched = row by row
    np.testing.assert_array_equal(b[7], body_wind(sample[7], theta[7], 0.0))


def test_body_rate_of_constant_wind_is_rotation():
    # d/dt (R^T W) for a body pitching at q, by finite differences in theta(t) = th0 + q t
    W, q, th0, h = np.array([0.4, -0.3, 0.0, 0.0]), 0.2, 0.3, 1e-6
    b = body_wind(W, th0, q)
    fd = (body_wind(W, th0 + q * h, q)[:2] - body_wind(W, th0 - q * h, q)[:2]) / (2 * h)
    np.testing.assert_allclose(b[3:5], fd, atol=1e-9)
    np.testing.assert_allclose(b[3:5], [-q * b[1], q * b[0]], atol=1e-15)
    assert b[2] == 0.0 and b[5] == 0.0


@pytest.mark.parametrize("kind", ["dryden", "one-minus-cosine"])
def test_gusts_reproducible_for_a_seed(kind):
    m = WindModel(gust_intensity=0.3, gust_length_scale=20.0, kind=kind)
    times = np.linspace(0.0, 60.0, 301)
    m.reset(np.random.default_rng(5))
    a = np.array([m.inertial(t) for t in times])
    m.reset(np.random.default_rng(5))
    b = np.array([m.inertial(t) for t in times[::-1]])[::-1]  # sampling order is irrelevant
    np.testing.assert_array_equal(a, b)
    m.reset(np.random.default_rng(6))
    assert not np.allclose(a, [m.inertial(t) for t in times])
    assert np.abs(a[:, :2]).max() > 0


def test_dryden_mean_zero_std_sigma():
    sigma, L, V = 0.4, 10.0, 2.0
    m = WindModel(gust_intensity=sigma, gust_length_scale=L, airspeed_for_gusts=V,
                  gust_sample_time=0.5)
    m.reset(np.random.default_rng(0), num_envs=64)
    g = np.array([m.inertial(t)[:, :2] for t in np.arange(0.0, 2000.0, 1.0)])  # T = 5 s
    assert np.abs(g.mean()) < 0.02
    np.testing.assert_allclose(g.std(axis=(0, 1)), sigma, rtol=0.03)
    # correlation time ~ L/V: lag-1 s autocorrelation of the longitudinal gust = exp(-1/5)
    x = g[:, :, 0]
    rho = np.mean(x[1:] * x[:-1]) / np.mean(x * x)
    assert rho == pytest.approx(np.exp(-V / L), abs=0.02)


def test_dryden_rate_integrates_to_the_gust():
    m = WindModel(gust_intensity=0.3, gust_sample_time=0.2)
    m.reset(np.random.default_rng(3))
    t = np.linspace(0.0, 10.0, 2001)  # 0.2 s = 40 steps: midpoints never hit a sample time
    s = np.array([m.inertial(ti) for ti in t])
    mid = np.array([m.inertial(ti) for ti in 0.5 * (t[1:] + t[:-1])])
    integral = np.vstack([[0.0, 0.0], np.cumsum(mid[:, 2:] * np.diff(t)[:, None], axis=0)])
    np.testing.assert_allclose(s[:, :2] - s[0, :2], integral, atol=1e-12)


def test_one_minus_cosine_rate_is_derivative():
    m = WindModel(gust_intensity=0.5, gust_length_scale=4.0, kind="one-minus-cosine")
    m.reset(np.random.default_rng(2))
    h = 1e-5
    for t in np.linspace(0.1, 30.0, 97):
        fd = (m.inertial(t + h)[:2] - m.inertial(t - h)[:2]) / (2 * h)
        np.testing.assert_allclose(m.inertial(t)[2:], fd, atol=1e-6)


def test_gusts_need_reset_and_validation():
    with pytest.raises(ValueError, match="reset"):
        WindModel(gust_intensity=0.1).inertial(0.0)
    with pytest.raises(ValueError, match="kind"):
        WindModel(kind="karman")
    with pytest.raises(ValueError, match="speed"):
        WindModel(speed=-1.0)


def _shift(x, W, params, sign=1.0):
    """Galilean shift: V -> V + R^T W and Gamma_y -> Gamma_y + m_y R^T W."""
    y = x.copy()
    b = body_wind(W, x[0], x[1])
    y[2:4] += sign * b[:2]
    y[6:8] += sign * params.m_y * b[:2]
    return y


@pytest.mark.parametrize("params", [TABLE1, replace(TABLE1, M_f=(1000.0, 1250.0, 1500.0))],
                         ids=["table1", "anisotropic"])
def test_constant_wind_is_galilean(params):
    # A uniform constant wind is a moving inertial frame: the air-relative motion must not
    # change. Same physical internal force on the ballast in both runs: u_y = dGamma_y/dt of
    # the body-frame momentum, and Gamma_y,wind = Gamma_y + m_y R^T W, so
    # u_y,wind = u_y,still - m_y Omega x (R^T W) = u_y,still + m_y (-q w_w, q u_w).
    W = np.array([*wind_vector(0.8, 155.0), 0.0, 0.0])

    def still(t, x):
        return longitudinal_rhs(x, np.zeros(3), params)

    def windy(t, x):
        b = body_wind(W, x[0], x[1])
        inputs = params.m_y * np.array([-x[1] * b[1], x[1] * b[0], 0.0])
        return longitudinal_rhs(x, inputs, params, b)

    # the open-loop stable descent (tests/test_airship_linearization.py), so that RK4's
    # truncation error (different in the two coordinate systems) is not amplified
    x_still = glide_equilibrium(-30.0, 2.0, params).to_state(params)
    x_still[1] += 0.02
    x_still[4] += 0.05
    x_still[8] += 0.5
    x_wind = _shift(x_still, W, params)
    dt = 0.05
    for k in range(600):  # 30 s
        x_still = rk4_step(still, k * dt, x_still, dt)
        x_wind = rk4_step(windy, k * dt, x_wind, dt)
    back = _shift(x_wind, W, params, -1.0)
    idx = [0, 1, 2, 3, 4, 5, 8]  # theta, q, u_a, w_a, r_y1, r_y3, m_q
    np.testing.assert_allclose(back[idx], x_still[idx], atol=1e-9)
    np.testing.assert_allclose(back[6:8], x_still[6:8], atol=1e-8)
