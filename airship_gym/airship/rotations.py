"""SO(3) helpers for the 6-DOF airship: hat map, RPY angles, orthonormalization.

Conventions (those of :mod:`airship_gym.airship.parameters`): ``R`` maps body components to
inertial components (``b' = R V``, eq 6), body e1 forward / e2 starboard / e3 down, inertial
k down. RPY angles are the aerospace z-y-x sequence, ``R = R_z(psi) R_y(theta) R_x(phi)``:
roll ``phi`` positive starboard-down, pitch ``theta`` positive nose-up, yaw ``psi`` positive
nose-right (seen from above). Then ``R^T k = (-sin theta, sin phi cos theta,
cos phi cos theta)``.

Every function broadcasts over leading batch dimensions: vectors ``(..., 3)``, matrices
``(..., 3, 3)``.
"""

from __future__ import annotations

from typing import Any

import numpy as np

from airship_gym.jit import jit, python_function

_I1 = np.array([1, 2, 0])
_I2 = np.array([2, 0, 1])


def cross(a: np.ndarray, b: np.ndarray) -> np.ndarray:
    """``a x b`` over the last axis, broadcasting (a faster ``np.cross`` for small arrays).

    Two single vectors take a Python-float path; it performs the same IEEE operations as the
    array path, so a batch row and the single vector give bitwise the same result.
    """
    a = np.asarray(a, dtype=float)
    b = np.asarray(b, dtype=float)
    if a.shape == (3,) and b.shape == (3,):
        a1, a2, a3 = a.tolist()
        b1, b2, b3 = b.tolist()
        return np.array([a2 * b3 - a3 * b2, a3 * b1 - a1 * b3, a1 * b2 - a2 * b1])
    return a[..., _I1] * b[..., _I2] - a[..., _I2] * b[..., _I1]


def hat(a: np.ndarray) -> np.ndarray:
    """Skew matrix with ``hat(a) @ b = a x b`` (section 2.3), shape ``(..., 3, 3)``."""
    a = np.asarray(a, dtype=float)
    z = np.zeros_like(a[..., 0])
    a1, a2, a3 = a[..., 0], a[..., 1], a[..., 2]
    return np.stack(
        [
            np.stack([z, -a3, a2], axis=-1),
            np.stack([a3, z, -a1], axis=-1),
            np.stack([-a2, a1, z], axis=-1),
        ],
        axis=-2,
    )


def vee(S: np.ndarray) -> np.ndarray:
    """Inverse of :func:`hat` (uses the antisymmetric part of ``S``)."""
    S = np.asarray(S, dtype=float)
    return 0.5 * np.stack(
        [S[..., 2, 1] - S[..., 1, 2], S[..., 0, 2] - S[..., 2, 0], S[..., 1, 0] - S[..., 0, 1]],
        axis=-1,
    )


def rotation_from_rpy(phi: np.ndarray, theta: np.ndarray, psi: np.ndarray) -> np.ndarray:
    """``R = R_z(psi) R_y(theta) R_x(phi)`` (body -> inertial), shape ``(..., 3, 3)``."""
    phi, theta, psi = np.broadcast_arrays(
        np.asarray(phi, float), np.asarray(theta, float), np.asarray(psi, float)
    )
    cf, sf = np.cos(phi), np.sin(phi)
    ct, st = np.cos(theta), np.sin(theta)
    cp, sp = np.cos(psi), np.sin(psi)
    return np.stack(
        [
            np.stack([cp * ct, cp * st * sf - sp * cf, cp * st * cf + sp * sf], axis=-1),
            np.stack([sp * ct, sp * st * sf + cp * cf, sp * st * cf - cp * sf], axis=-1),
            np.stack([-st, ct * sf, ct * cf], axis=-1),
        ],
        axis=-2,
    )


def rpy_from_rotation(R: np.ndarray) -> tuple[np.ndarray, np.ndarray, np.ndarray]:
    """``(phi, theta, psi)`` [rad] of :func:`rotation_from_rpy`; theta in [-pi/2, pi/2].

    At theta = +-pi/2 (gimbal lock) roll and yaw are not separately defined; the split
    returned there is whatever ``atan2`` gives.
    """
    R = np.asarray(R, dtype=float)
    phi = np.arctan2(R[..., 2, 1], R[..., 2, 2])
    theta = np.arcsin(np.clip(-R[..., 2, 0], -1.0, 1.0))
    psi = np.arctan2(R[..., 1, 0], R[..., 0, 0])
    return phi, theta, psi


def orthonormalize(R: np.ndarray) -> np.ndarray:
    """Project a nearly orthonormal ``R`` back onto SO(3).

    One Newton step of the polar decomposition, ``R <- R (3 I - R^T R) / 2``: if
    ``R^T R = I + E`` then the result has ``R^T R = I + O(E^2)``, so applied after every
    integration step (where ``|E|`` is ~1e-12 or smaller) it restores orthonormality to
    rounding error. It is the nearest-rotation (polar) projection to first order, so it does
    not bias the attitude; it leaves an exactly orthonormal ``R`` unchanged up to rounding.
    """
    R = np.asarray(R, dtype=float)
    rows = python_function(orthonormalized)(np.moveaxis(R.reshape(*R.shape[:-2], 9), -1, 0))
    return np.stack(np.broadcast_arrays(*rows), axis=-1).reshape(R.shape)


@jit(inline=True)
def orthonormalized(R: Any) -> tuple[Any, ...]:
    """:func:`orthonormalize` of a row-major R given as its 9 components (floats or arrays):
    ``R (3 I - R^T R) / 2``."""
    a, b, c_, d, e, f, g, h, i = R[0], R[1], R[2], R[3], R[4], R[5], R[6], R[7], R[8]
    # S = R^T R (symmetric), A = 3 I - S
    s11, s22, s33 = a * a + d * d + g * g, b * b + e * e + h * h, c_ * c_ + f * f + i * i
    s12, s13, s23 = a * b + d * e + g * h, a * c_ + d * f + g * i, b * c_ + e * f + h * i
    A11, A22, A33 = 3.0 - s11, 3.0 - s22, 3.0 - s33
    return (0.5 * (a * A11 - b * s12 - c_ * s13), 0.5 * (-a * s12 + b * A22 - c_ * s23),
            0.5 * (-a * s13 - b * s23 + c_ * A33),
            0.5 * (d * A11 - e * s12 - f * s13), 0.5 * (-d * s12 + e * A22 - f * s23),
            0.5 * (-d * s13 - e * s23 + f * A33),
            0.5 * (g * A11 - h * s12 - i * s13), 0.5 * (-g * s12 + h * A22 - i * s23),
            0.5 * (-g * s13 - h * s23 + i * A33))


def orthonormality_error(R: np.ndarray) -> np.ndarray:
    """``max |R^T R - I|`` over the matrix entries (per batch element)."""
    R = np.asarray(R, dtype=float)
    E = np.swapaxes(R, -1, -2) @ R - np.eye(3)
    return np.max(np.abs(E), axis=(-2, -1))
