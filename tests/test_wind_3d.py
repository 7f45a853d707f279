"""3-D wind extension: reduction to the longitudinal wind, body transform, seeded 3-axis gusts."""

import pickle

import numpy as np
import pytest

from airship_gym.airship import sixdof as sd
from airship_gym.airship.parameters import TABLE1
from airship_gym.airship.rotations import rotation_from_rpy
from airship_gym.airship.wind_direction import wind_vector, wind_vector_3d
from airship_gym.wind import WindModel, WindModel3D, body_wind, body_wind_3d, inertial_from_body_3d


def test_zero_heading_is_the_longitudinal_wind():
    for angle in (0.0, 30.0, 155.0, -90.0):
        W1, W3 = wind_vector(0.7, angle)
        np.testing.assert_allclose(wind_vector_3d(0.7, angle, 0.0), (W1, 0.0, W3), atol=1e-15)
    assert WindModel3D(speed=0.5, angle_deg=155.0).mean == pytest.approx(
        (*wind_vector(0.5, 155.0)[:1], 0.0, wind_vector(0.5, 155.0)[1]))


def test_heading_rotates_the_horizontal_part_clockwise_from_above():
    W = wind_vector_3d(1.0, 0.0, 90.0)  # toward east (j)
    np.testing.assert_allclose(W, (0.0, 1.0, 0.0), atol=1e-15)
    W = wind_vector_3d(2.0, 30.0, 45.0)
    assert np.hypot(W[0], W[1]) == pytest.approx(2.0 * np.cos(np.radians(30.0)))
    assert W[2] == pytest.approx(1.0) and W[0] == pytest.approx(W[1])


def test_body_wind_3d_in_the_plane_is_the_longitudinal_body_wind():
    rng = np.random.default_rng(3)
    theta, q = rng.uniform(-1.0, 1.0, 40), rng.normal(size=40) * 0.1
    s2 = rng.normal(size=(40, 4))
    s3 = np.column_stack([s2[:, 0], np.zeros(40), s2[:, 1], s2[:, 2], np.zeros(40), s2[:, 3]])
    R = rotation_from_rpy(0.0, theta, 0.0)
    Om = np.column_stack([np.zeros(40), q, np.zeros(40)])
    np.testing.assert_allclose(body_wind_3d(s3, R, Om),
                               sd.from_longitudinal_wind(body_wind(s2, theta, q)), atol=1e-15)


def test_body_wind_3d_rate_is_the_body_frame_derivative():
    """d/dt (R^T W) along R' = R Omega^ (eq 6), by finite differences of a rotating body."""
    rng = np.random.default_rng(4)
    R0 = rotation_from_rpy(*rng.uniform(-1, 1, 3))
    Om, W, dW = rng.normal(size=3) * 0.2, rng.normal(size=3), rng.normal(size=3) * 0.1
    from scipy.linalg import expm

    from airship_gym.airship.rotations import hat

    def vw(t):
        return (R0 @ expm(hat(Om) * t)).T @ (W + dW * t)

    h = 1e-6
    fd = (vw(h) - vw(-h)) / (2 * h)
    b = body_wind_3d(np.r_[W, dW], R0, Om)
    np.testing.assert_allclose(b[0:3], vw(0.0), atol=1e-14)
    np.testing.assert_allclose(b[6:9], fd, atol=1e-8)
    np.testing.assert_array_equal(b[[3, 4, 5, 9, 10, 11]], 0.0)
    np.testing.assert_allclose(inertial_from_body_3d(b[0:3], R0), W, atol=1e-14)


def test_uniform_3d_wind_is_moving_air_for_the_6dof_model():
    """A yawed trim in a constant 3-D wind (V = V_a + R^T W) is a fixed point of eq (23)."""
    from airship_gym.airship.equilibrium import glide_equilibrium

    eq = glide_equilibrium(-20.0, 2.0)
    R = rotation_from_rpy(0.0, eq.theta, 0.7)
    W = np.array(wind_vector_3d(0.5, 20.0, -60.0))
    x = sd.make_state(TABLE1, rpy=(0.0, eq.theta, 0.7), V=np.array([eq.u, 0, eq.w]) + R.T @ W,
                      r_y=(eq.r_y1, 0.0, eq.r_y3), m_q=eq.m_q)
    d = sd.sixdof_rhs(x, np.zeros(11), TABLE1, body_wind_3d(np.r_[W, 0, 0, 0], R, x[15:18]))
    np.testing.assert_allclose(d[12:], 0.0, atol=1e-9)


@pytest.mark.parametrize("kind", ["dryden", "one-minus-cosine"])
def test_gusts_are_seeded_three_axis_and_stationary(kind):
    def history(seed):
        m = WindModel3D(speed=0.3, angle_deg=10.0, heading_deg=40.0, gust_intensity=0.2,
                        kind=kind)
        m.reset(np.random.default_rng(seed))
        return np.array([m.inertial(t) for t in np.arange(0.0, 2000.0, 0.5)])

    a, b, c = history(1), history(1), history(2)
    np.testing.assert_array_equal(a, b)
    assert not np.array_equal(a, c)
    g = a[:, 0:3] - np.array(wind_vector_3d(0.3, 10.0, 40.0))
    assert np.all(g.std(axis=0) > 0.02)  # all three axes gust
    if kind == "dryden":
        np.testing.assert_allclose(g.std(axis=0), 0.2, rtol=0.35)


def test_batched_gusts_and_pickling():
    m = WindModel3D(gust_intensity=0.1)
    m.reset(np.random.default_rng(0), num_envs=3)
    assert m.inertial(1.0).shape == (3, 6)
    clone = pickle.loads(pickle.dumps(m))
    np.testing.assert_array_equal(clone.inertial(5.0), m.inertial(5.0))


def test_longitudinal_wind_model_is_unchanged_by_the_extension():
    m = WindModel(gust_intensity=0.2, kind="one-minus-cosine")
    m.reset(np.random.default_rng(0))
    assert m.inertial(300.0).shape == (4,)
    with pytest.raises(ValueError, match="heading_deg"):
        WindModel3D(heading_deg=float("nan"))
