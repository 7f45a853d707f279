"""SO(3) helpers: hat map, RPY angles, orthonormalization."""

import numpy as np

from airship_gym.airship.rotations import (
    hat,
    orthonormality_error,
    orthonormalize,
    rotation_from_rpy,
    rpy_from_rotation,
    vee,
)

RNG = np.random.default_rng(1)


def _random_rpy(n: int) -> np.ndarray:
    return np.column_stack([
        RNG.uniform(-np.pi, np.pi, n), RNG.uniform(-1.5, 1.5, n), RNG.uniform(-np.pi, np.pi, n)
    ])


def test_hat_is_cross_product_and_vee_inverts_it():
    a, b = RNG.normal(size=(20, 3)), RNG.normal(size=(20, 3))
    np.testing.assert_allclose(np.einsum("nij,nj->ni", hat(a), b), np.cross(a, b), atol=1e-15)
    np.testing.assert_allclose(vee(hat(a)), a, atol=0)
    np.testing.assert_array_equal(hat(a[0]), hat(a)[0])


def test_rpy_rotation_is_proper_and_round_trips():
    rpy = _random_rpy(50)
    R = rotation_from_rpy(*rpy.T)
    assert np.max(orthonormality_error(R)) < 1e-15
    np.testing.assert_allclose(np.linalg.det(R), 1.0, atol=1e-14)
    np.testing.assert_allclose(np.column_stack(rpy_from_rotation(R)), rpy, atol=1e-12)


def test_gravity_direction_in_body_frame():
    """R^T k = (-sin theta, sin phi cos theta, cos phi cos theta) with k down."""
    phi, theta, psi = _random_rpy(30).T
    R = rotation_from_rpy(phi, theta, psi)
    expected = np.column_stack(
        [-np.sin(theta), np.sin(phi) * np.cos(theta), np.cos(phi) * np.cos(theta)]
    )
    np.testing.assert_allclose(R[:, 2, :], expected, atol=1e-15)


def test_pitch_up_points_the_nose_up():
    R = rotation_from_rpy(0.0, 0.3, 0.0)
    assert R[2, 0] < 0  # body e1 has a negative k (down) component: it points up


def test_orthonormalize_is_quadratic_and_keeps_rotations():
    R = rotation_from_rpy(*_random_rpy(40).T)
    np.testing.assert_allclose(orthonormalize(R), R, atol=1e-15)
    for eps in (1e-4, 1e-6, 1e-8):
        R_bad = R + eps * RNG.normal(size=R.shape)
        before = orthonormality_error(R_bad)
        after = orthonormality_error(orthonormalize(R_bad))
        assert np.all(after <= 10 * before**2 + 1e-15)
        np.testing.assert_allclose(orthonormalize(R_bad), R, atol=5 * eps)
