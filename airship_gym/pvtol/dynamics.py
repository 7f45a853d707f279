"""PVTOL aircraft dynamics (Zhu & Chen 2019, eq 5 / eq 11): pure functions, no gym.

Units, frames and signs (stated once for the PVTOL package)
-----------------------------------------------------------
The paper normalizes the rigid-body model (eq 4) by the weight ``mg`` and the roll inertia
``J``: ``y = -Y/g``, ``z = -Z/g`` (positions divided by ``g``, so their unit is s^2 and the
accelerations ``y''``, ``z''`` are in units of ``g``), ``u1 = ((F1 + F2) cos(delta) + T)/(mg)``
(thrust-to-weight ratio, hover trim ``u1 = 1``), ``u2 = L/J`` (roll acceleration, rad/s^2) and
the coupling ``epsilon = J sin(delta) / (mg (l1 cos(delta) - l2 sin(delta)))`` (> 0 makes the
system non-minimum phase; the paper uses 0.5). Time is in seconds, ``phi`` in radians.

In these coordinates ``z`` points up (gravity is ``-1`` in ``z''``), ``y`` is lateral, and a
positive roll ``phi`` tilts the thrust towards ``-y`` (``y'' = -u1 sin(phi) + ...``).

State ``x = (y, y', z, z', phi, phi')`` (eq 11 order ``x1..x6``), input ``u = (u1, u2)``.
The optional force disturbance ``d = (d_y, d_z)`` is an additive acceleration in units of
``g`` (normalized like ``u1``); it is zero in the paper.

One source of truth
-------------------
:func:`_accelerations` (eq 5, used by :func:`pvtol_rhs`) and the RK4 stepper
:func:`_rk4_substeps` are written once with plain arithmetic and take the ``sin``/``cos``
functions as arguments, so the same code runs on Python floats (``math``; the env's hot path
:func:`rk4_step`) and on numpy columns (:func:`rk4_step_batch`, :func:`pvtol_rhs`). Both paths
execute the same IEEE operations in the same order. The stepper writes eq (5) inline at its
four stages (a function call per stage is a tenth of the scalar step); the RK4-vs-``solve_ivp``
test on :func:`pvtol_rhs` pins the two forms together.
"""

from __future__ import annotations

import functools
import math
from collections.abc import Callable, Sequence
from typing import Any

import numpy as np

from airship_gym import jit

HOVER_CONTROL: tuple[float, float] = (1.0, 0.0)
"""Trim input at hover with ``phi = 0``: thrust equals weight, no roll moment."""

_SinCos = Callable[[Any], Any]


def _accelerations(
    u1: Any, eps_u2: Any, s: Any, c: Any, d_y: Any, d_z: Any
) -> tuple[Any, Any]:
    """Translational accelerations ``(y'', z'')`` of eq (5), generic over floats and arrays.

    ``eps_u2`` is ``epsilon * u2``, ``s, c`` are ``sin(phi), cos(phi)``; ``phi'' = u2`` and the
    kinematic rows of eq (11) are written where they are used.
    """
    return (
        -u1 * s + eps_u2 * c + d_y,  # eq (5): y'' = -u1 sin(phi) + eps u2 cos(phi) (+ d_y)
        u1 * c + eps_u2 * s - 1.0 + d_z,  # eq (5): z'' = u1 cos(phi) + eps u2 sin(phi) - 1 (+ d_z)
    )


def _rk4_substeps(
    x: Sequence[Any], u1: Any, u2: Any, epsilon: Any, d_y: Any, d_z: Any,
    dt: float, substeps: int, sin: _SinCos, cos: _SinCos,
    sin_cos_phi: tuple[Any, Any] | None = None,
) -> tuple[tuple[Any, ...], tuple[Any, Any]]:
    """``substeps`` classical RK4 steps of eq (11) with the input held, generic arithmetic;
    returns the new state and ``(sin, cos)`` of its roll.

    Stage ``i`` evaluates the derivative ``(vy_i, ay_i, vz_i, az_i, w_i, u2)`` at the stage
    state. ``phi'' = u2`` is constant over a step, so RK4 is exact for the roll: the roll-rate
    update is ``w + h u2`` and the roll update ``phi + h/6 (w + 4 w2 + w4)`` equals
    ``phi + h w2`` (``w2 = w + h/2 u2``), which is the fourth stage's roll ``p4``: the step
    ends at ``p4`` and its ``sin``/``cos`` (stage 4's) are the next substep's first stage and
    the returned pair (3 ``sin``/``cos`` pairs per substep, not 4). ``sin_cos_phi`` may pass
    ``(sin(phi), cos(phi))`` of ``x``'s roll (the caller has them from the last step): the
    first stage then reuses them, bitwise the same as evaluating them again.
    """
    y, vy, z, vz, phi, w = x
    h = dt / substeps
    hh = 0.5 * h
    h6 = h / 6.0
    eps_u2 = epsilon * u2
    hh_u2 = hh * u2
    h_u2 = h * u2
    s1, c1 = (sin(phi), cos(phi)) if sin_cos_phi is None else sin_cos_phi
    for _ in range(substeps):
        # the stage rolls do not depend on the translational state (phi'' = u2)
        w2 = w + hh_u2
        p2 = phi + hh * w
        p3 = phi + hh * w2
        p4 = phi + h * w2
        s2, c2, s3, c3, s4, c4 = sin(p2), cos(p2), sin(p3), cos(p3), sin(p4), cos(p4)
        # eq (5) at the four stages, inlined (the hot path; same expression as
        # _accelerations, which pvtol_rhs uses; tests pin the two)
        ay1 = -u1 * s1 + eps_u2 * c1 + d_y
        az1 = u1 * c1 + eps_u2 * s1 - 1.0 + d_z
        ay2 = -u1 * s2 + eps_u2 * c2 + d_y
        az2 = u1 * c2 + eps_u2 * s2 - 1.0 + d_z
        ay3 = -u1 * s3 + eps_u2 * c3 + d_y
        az3 = u1 * c3 + eps_u2 * s3 - 1.0 + d_z
        ay4 = -u1 * s4 + eps_u2 * c4 + d_y
        az4 = u1 * c4 + eps_u2 * s4 - 1.0 + d_z
        vy2 = vy + hh * ay1
        vz2 = vz + hh * az1
        vy3 = vy + hh * ay2
        vz3 = vz + hh * az2
        vy4 = vy + h * ay3
        vz4 = vz + h * az3
        w4 = w + h_u2
        y = y + h6 * (vy + 2.0 * vy2 + 2.0 * vy3 + vy4)
        vy = vy + h6 * (ay1 + 2.0 * ay2 + 2.0 * ay3 + ay4)
        z = z + h6 * (vz + 2.0 * vz2 + 2.0 * vz3 + vz4)
        vz = vz + h6 * (az1 + 2.0 * az2 + 2.0 * az3 + az4)
        phi = p4  # = phi + h/6 (w + 4 w2 + w4) exactly (docstring): RK4's roll update
        w = w4
        s1, c1 = s4, c4
    return (y, vy, z, vz, phi, w), (s1, c1)


def pvtol_rhs(
    x: np.ndarray,
    u: np.ndarray,
    epsilon: float | np.ndarray,
    disturbance: Sequence[float] | np.ndarray = (0.0, 0.0),
) -> np.ndarray:
    """``dx/dt`` of eq (11) for ``x`` of shape (6,) or (N, 6) and ``u`` (2,) or (N, 2).

    ``epsilon`` is a scalar or shape (N,); ``disturbance`` is (d_y, d_z), shape (2,) or (N, 2).
    """
    x = np.asarray(x, dtype=np.float64)
    u = np.asarray(u, dtype=np.float64)
    d = np.asarray(disturbance, dtype=np.float64)
    u2 = u[..., 1]
    eps_u2 = np.asarray(epsilon, dtype=np.float64) * u2
    phi = x[..., 4]
    ay, az = _accelerations(u[..., 0], eps_u2, np.sin(phi), np.cos(phi), d[..., 0], d[..., 1])
    xdot = (x[..., 1], ay, x[..., 3], az, x[..., 5], u2)  # eq (11)
    return np.stack(np.broadcast_arrays(*xdot), axis=-1)


def rk4_step(
    x: Sequence[float],
    u: Sequence[float],
    epsilon: float,
    dt: float,
    substeps: int = 1,
    disturbance: Sequence[float] = (0.0, 0.0),
    sin_cos_phi: tuple[float, float] | None = None,
) -> tuple[float, ...]:
    """Advance one state by ``dt`` (input and disturbance held), on plain floats.

    This is the env's hot path: no numpy array is created; compiled by numba when it is
    installed (:func:`_compiled_rk4`, bitwise the same). Returns the new state tuple.
    ``sin_cos_phi``: ``(sin, cos)`` of ``x``'s roll if the caller has them
    (:func:`_rk4_substeps`).
    """
    kernel = _compiled_rk4()
    if kernel is not None:
        # (numba compiles one version per argument-type combination; floats are the usual)
        return kernel(tuple(x), u[0], u[1], epsilon, disturbance[0], disturbance[1], dt,
                      substeps, sin_cos_phi)[0]
    return _rk4_substeps(
        x, u[0], u[1], epsilon, disturbance[0], disturbance[1], dt, substeps,
        math.sin, math.cos, sin_cos_phi,
    )[0]


@functools.lru_cache(maxsize=1)
def _compiled_rk4() -> Callable | None:
    """:func:`_rk4_substeps` compiled by numba (:mod:`airship_gym.jit`) with libm's sin/cos,
    the functions ``math`` calls: bitwise the Python float path (tests); None without numba
    or with ``AIRSHIP_GYM_JIT=0``."""
    if not jit.enabled():
        return None
    substeps_ = jit.compile_chain([_rk4_substeps])["_rk4_substeps"]
    sin, cos = jit.scalar_math()["sin"], jit.scalar_math()["cos"]

    def kernel(x, u1, u2, epsilon, d_y, d_z, dt, substeps, sin_cos_phi):  # numba types them
        return substeps_(x, u1, u2, epsilon, d_y, d_z, dt, substeps, sin, cos, sin_cos_phi)

    return jit.njit(kernel)


def rk4_step_batch(
    x: np.ndarray,
    u: np.ndarray,
    epsilon: float | np.ndarray,
    dt: float,
    substeps: int = 1,
    disturbance: np.ndarray | None = None,
    sin_cos_phi: tuple[np.ndarray, np.ndarray] | None = None,
) -> np.ndarray:
    """Advance a batch of states ``x`` (N, 6) with inputs ``u`` (N, 2) by ``dt``.

    ``epsilon`` is a scalar or (N,); ``disturbance`` is None (zero), (2,) or (N, 2);
    ``sin_cos_phi`` as in :func:`rk4_step`, (N,) each. Same arithmetic as :func:`rk4_step`
    row by row.
    """
    x = np.asarray(x, dtype=np.float64)
    u = np.asarray(u, dtype=np.float64)
    if x.ndim != 2 or x.shape[1] != 6:
        raise ValueError(f"x must have shape (N, 6), got {x.shape}")
    if u.shape != (x.shape[0], 2):
        raise ValueError(f"u must have shape ({x.shape[0]}, 2), got {u.shape}")
    if disturbance is None:
        d_y = d_z = 0.0
    else:
        d = np.asarray(disturbance, dtype=np.float64)
        d_y, d_z = d[..., 0], d[..., 1]
    eps = np.asarray(epsilon, dtype=np.float64)
    cols, _ = _rk4_substeps(
        tuple(x.T), u[:, 0], u[:, 1], eps, d_y, d_z, dt, substeps, np.sin, np.cos, sin_cos_phi
    )
    return np.stack(np.broadcast_arrays(*cols), axis=-1)


def zero_dynamics_control(phi: float, epsilon: float) -> tuple[float, float]:
    """Input that holds ``y = z = 0`` at roll ``phi`` (eq 6): ``(cos(phi), sin(phi)/eps)``."""
    return math.cos(phi), math.sin(phi) / epsilon  # eq (6)


def zero_dynamics_rhs(phi: float, omega_phi: float, epsilon: float) -> tuple[float, float]:
    """Zero dynamics of the roll angle (eq 7): ``phi'' = sin(phi) / eps``."""
    return omega_phi, math.sin(phi) / epsilon  # eq (7)
