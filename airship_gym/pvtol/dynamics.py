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
:func:`accelerations` is eq (5) in plain arithmetic (``sin(phi)``, ``cos(phi)`` passed in), so
the same function evaluates floats, numpy arrays (:func:`pvtol_rhs`, through
:func:`~airship_gym.jit.python_function`) and symbolic types such as CasADi's. The RK4 stepper
:func:`rk4_substeps` calls it at its four stages; both are :func:`~airship_gym.jit.jit`
functions (compiled, cached, inlined into the env steps of :mod:`airship_gym.tasks.pvtol`).
"""

from __future__ import annotations

import math
from collections.abc import Sequence
from typing import Any

import numpy as np

from airship_gym.jit import jit, python_function

HOVER_CONTROL: tuple[float, float] = (1.0, 0.0)
"""Trim input at hover with ``phi = 0``: thrust equals weight, no roll moment."""

@jit(inline=True)
def accelerations(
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


@jit(inline=True)
def rk4_substeps(
    x: tuple[float, ...], u1: float, u2: float, epsilon: float, d_y: float, d_z: float,
    dt: float, substeps: int, sin_phi: float, cos_phi: float,
) -> tuple[tuple[float, ...], float, float]:
    """``substeps`` classical RK4 steps of eq (11) with the input held; returns the new state
    and ``sin``, ``cos`` of its roll.

    Stage ``i`` evaluates the derivative ``(vy_i, ay_i, vz_i, az_i, w_i, u2)`` at the stage
    state. ``phi'' = u2`` is constant over a step, so RK4 is exact for the roll: the roll-rate
    update is ``w + h u2`` and the roll update ``phi + h/6 (w + 4 w2 + w4)`` equals
    ``phi + h w2`` (``w2 = w + h/2 u2``), which is the fourth stage's roll ``p4``: the step
    ends at ``p4`` and its ``sin``/``cos`` (stage 4's) are the next substep's first stage and
    the returned pair (3 ``sin``/``cos`` pairs per substep, not 4). ``sin_phi, cos_phi`` are
    those of ``x``'s roll (the caller has them from the last step).
    """
    y, vy, z, vz, phi, w = x
    h = dt / substeps
    hh = 0.5 * h
    h6 = h / 6.0
    eps_u2 = epsilon * u2
    hh_u2 = hh * u2
    h_u2 = h * u2
    s1, c1 = sin_phi, cos_phi
    for _ in range(substeps):
        # the stage rolls do not depend on the translational state (phi'' = u2)
        w2 = w + hh_u2
        p2 = phi + hh * w
        p3 = phi + hh * w2
        p4 = phi + h * w2
        s2, c2 = math.sin(p2), math.cos(p2)
        s3, c3 = math.sin(p3), math.cos(p3)
        s4, c4 = math.sin(p4), math.cos(p4)
        ay1, az1 = accelerations(u1, eps_u2, s1, c1, d_y, d_z)
        ay2, az2 = accelerations(u1, eps_u2, s2, c2, d_y, d_z)
        ay3, az3 = accelerations(u1, eps_u2, s3, c3, d_y, d_z)
        ay4, az4 = accelerations(u1, eps_u2, s4, c4, d_y, d_z)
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
    return (y, vy, z, vz, phi, w), s1, c1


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
    ay, az = python_function(accelerations)(  # eq (5) on arrays
        u[..., 0], eps_u2, np.sin(phi), np.cos(phi), d[..., 0], d[..., 1])
    xdot = (x[..., 1], ay, x[..., 3], az, x[..., 5], u2)  # eq (11)
    return np.stack(np.broadcast_arrays(*xdot), axis=-1)


def rk4_step(
    x: Sequence[float],
    u: Sequence[float],
    epsilon: float,
    dt: float,
    substeps: int = 1,
    disturbance: Sequence[float] = (0.0, 0.0),
) -> tuple[float, ...]:
    """Advance one state by ``dt`` (input and disturbance held): :func:`rk4_substeps` on
    floats. Returns the new state tuple."""
    x = tuple(float(v) for v in x)
    phi = x[4]
    return rk4_substeps(
        x, float(u[0]), float(u[1]), float(epsilon), float(disturbance[0]),
        float(disturbance[1]), float(dt), int(substeps), math.sin(phi), math.cos(phi),
    )[0]


def zero_dynamics_control(phi: float, epsilon: float) -> tuple[float, float]:
    """Input that holds ``y = z = 0`` at roll ``phi`` (eq 6): ``(cos(phi), sin(phi)/eps)``."""
    return math.cos(phi), math.sin(phi) / epsilon  # eq (6)


def zero_dynamics_rhs(phi: float, omega_phi: float, epsilon: float) -> tuple[float, float]:
    """Zero dynamics of the roll angle (eq 7): ``phi'' = sin(phi) / eps``."""
    return omega_phi, math.sin(phi) / epsilon  # eq (7)
