"""Aerodynamic force and moment of the airship, eqs (1)-(5) of Liu, Wu & Hu (2010).

Frames and signs are those of :mod:`airship_gym.airship.parameters`. All functions are numpy
elementwise: scalars, or arrays of any (broadcastable) shape, in and out.

Choices made where the print leaves room (stated once, used everywhere):

* Velocity frame: its first axis is along the air-relative velocity V_a; in the longitudinal
  plane the body components of F_A are ``X_a cos(alpha) - Z_a sin(alpha)`` (forward) and
  ``X_a sin(alpha) + Z_a cos(alpha)`` (down), as eq (31) uses them. With Table 1 (C_X < 0,
  C_Z1 < 0) X_a is a drag and Z_a a lift.
* Quadratic rotational damping: eq (3) prints ``Omega K2 Omega``, which as a quadratic form
  has a single sign whatever the rotation direction. We use ``K2 Omega|Omega|`` componentwise
  (Fossen's quadratic damping): with K2 < 0 it opposes the rotation, as the linear K1 term.
* Viscous terms use the *air-relative* rate Omega_a = Omega - Omega_w (section 2.4.1), not the
  Omega printed in eq (3): the damping of ref. [10] is for still air, and the paper's own
  added-mass energies (7)-(8) are written in the air-relative x_a. The two agree whenever the
  air does not rotate (Omega_w = 0: every wind the paper simulates, a uniform flow).
"""

from __future__ import annotations

import functools
import math
from collections.abc import Callable
from typing import Any, NamedTuple

import numpy as np

from airship_gym import elementwise
from airship_gym.airship.parameters import AirshipParameters
from airship_gym.jit import jit, python_function

ArrayLike = float | np.ndarray


# ------------------------------------------------------------------ floats or arrays
# The longitudinal equations (here, in longitudinal.py and transformed.py) are written once
# with plain arithmetic and the element functions of a MathOps: COMPILED_MATH in the compiled
# task steps (airship_gym.tasks), FLOAT_MATH on one state of Python floats, ARRAY_MATH on numpy
# columns with any leading batch shape (the public functions). All run the same IEEE
# operations in the same order (the 6-DOF rates in sixdof_rates.py too).
class MathOps(NamedTuple):
    """Element functions for Python floats or numpy arrays."""

    sin: Callable[[Any], Any]
    cos: Callable[[Any], Any]
    hypot: Callable[[Any, Any], Any]
    """``sqrt(x*x + y*y)`` (:func:`hypot_float`)."""
    atan2: Callable[[Any, Any], Any]
    abs: Callable[[Any], Any]
    direction: Callable[[Any, Any, Any], tuple[Any, Any]]
    """``(u/V, w/V)``, the cosine and sine of atan2(w, u) for V = hypot(u, w); (1, 0) at V = 0."""
    sqrt: Callable[[Any], Any]


@jit(inline=True)
def hypot_float(x: float, y: float) -> float:
    """The airspeed rule of every path: ``sqrt(x*x + y*y)``, not the C library's ``hypot``.

    Why: ``hypot`` guards against overflow and underflow (|x| > 1e154, < 1e-154), which the
    body velocities never reach (:mod:`airship_gym.divergence` ends a step beyond 1e5 m/s), and in
    the RK4's dependency chain it cost ~18 % of the compiled glide RK4 (perf); ``sqrt`` and
    the products are correctly rounded, so the float and compiled paths agree bitwise (CPython's
    own ``math.hypot`` differs from the C library's by an ulp), and the numpy path too where
    numpy's sin/cos/arctan2 are the C library's (not on AVX-512 builds: numpy gh-23523)."""
    return math.sqrt(x * x + y * y)


def hypot_array(x: np.ndarray, y: np.ndarray) -> np.ndarray:
    """:func:`hypot_float` on numpy arrays (the same IEEE operations)."""
    return np.sqrt(x * x + y * y)


@jit(inline=True)
def direction_float(u: float, w: float, V: float) -> tuple[float, float]:
    if V > 0.0:
        inv = 1.0 / V  # one division
        return u * inv, w * inv
    return 1.0, 0.0


def _direction_array(u: np.ndarray, w: np.ndarray, V: np.ndarray) -> tuple[Any, Any]:
    moving = V > 0.0
    if moving.all():  # the usual case: the same values without the masks
        inv = 1.0 / V
        return u * inv, w * inv
    inv = 1.0 / np.where(moving, V, 1.0)
    return np.where(moving, u * inv, 1.0), np.where(moving, w * inv, 0.0)


FLOAT_MATH = MathOps(math.sin, math.cos, hypot_float, math.atan2, abs, direction_float,
                     math.sqrt)
ARRAY_MATH = MathOps(np.sin, np.cos, hypot_array, np.arctan2, np.abs, _direction_array,
                     np.sqrt)
COMPILED_MATH = MathOps(elementwise.sin, elementwise.cos, hypot_float, elementwise.atan2,
                        elementwise.absolute, direction_float, elementwise.sqrt)
"""``FLOAT_MATH`` as compiled functions: the ``ops`` of the compiled glide steps (a module
constant of theirs: numba's cache cannot store a function taking functions as arguments)."""


class AeroConstants(NamedTuple):
    """Python floats of eqs (1)-(5) in the longitudinal plane (from the parameters)."""

    rho: float
    area: float  # eq (1): A^(2/3)
    volume: float
    C_X0: float
    C_X1: float
    C_Z0: float
    C_Z1: float
    C_m0: float
    C_m1: float
    K1: float  # K1[1]
    K2: float  # K2[1]


@functools.lru_cache(maxsize=64)
def aero_constants(params: AirshipParameters) -> AeroConstants:
    """:class:`AeroConstants` of ``params`` (cached: the parameters are frozen)."""
    return AeroConstants(*(float(v) for v in (
        params.rho, params.volume ** (2.0 / 3.0), params.volume, params.C_X0, params.C_X1,
        params.C_Z0, params.C_Z1, params.C_m0, params.C_m1, params.K1[1], params.K2[1],
    )))


@jit(inline=True)
def aero_from_air_data(
    V_a: Any, alpha: Any, q_a: Any, k: AeroConstants, ops: MathOps
) -> tuple[Any, Any, Any]:
    """``(X_a, Z_a, M_a)`` of eqs (1)-(5) (beta = phi = 0) from airspeed, angle of attack and
    air-relative pitch rate, generic over floats and arrays (``ops``)."""
    rho, area, vol, CX0, CX1, CZ0, CZ1, Cm0, Cm1, K1, K2 = k
    Q = 0.5 * rho * V_a * V_a  # eq (5)
    X_a = Q * area * (CX0 + CX1 * (alpha * alpha))  # eqs (1), (4): drag (beta = 0)
    Z_a = Q * area * (CZ0 + CZ1 * alpha)  # eqs (1), (4): lift (phi = 0)
    # eq (3): M_a = Q A C_m + K12 q_a + K22 q_a|q_a| (quadratic term signed, see module doc)
    M_a = Q * vol * (Cm0 + Cm1 * alpha) + K1 * q_a + K2 * q_a * ops.abs(q_a)
    return X_a, Z_a, M_a


def air_relative(
    u: ArrayLike, w: ArrayLike, u_w: ArrayLike, w_w: ArrayLike
) -> tuple[ArrayLike, ArrayLike, ArrayLike, ArrayLike]:
    """Air-relative body velocity: ``(u_a, w_a, V_a, alpha)`` [m/s, m/s, m/s, rad].

    V_a = V - V_w (section 2.2); alpha = atan2(w_a, u_a), positive with the relative wind
    from below (w_a > 0, e3 down). At V_a = 0, alpha = 0 (and Q = 0, so no force).
    """
    u_a = u - u_w  # section 2.2: V_a = V - V_w
    w_a = w - w_w
    V_a = hypot_array(u_a, w_a)
    alpha = np.arctan2(w_a, u_a)
    return u_a, w_a, V_a, alpha


def dynamic_pressure(params: AirshipParameters, V_a: ArrayLike) -> ArrayLike:
    """Q = 0.5 rho V_a^2 [Pa] (eq 5)."""
    return 0.5 * params.rho * V_a * V_a  # eq (5)


def aerodynamic_coefficients(
    params: AirshipParameters, alpha: ArrayLike, beta: ArrayLike = 0.0, phi: ArrayLike = 0.0
) -> tuple[ArrayLike, ...]:
    """``(C_X, C_Y, C_Z, C_l, C_m, C_n)`` of eq (4) with the control surfaces neutral.

    The elevator/rudder terms of eq (4) (C_Yδ ... C_nδ, not in Table 1) are added on top of
    these by :func:`airship_gym.airship.aero_6dof.aerodynamic_coefficients_6dof`.
    """
    C_X = params.C_X0 + params.C_X1 * (alpha * alpha + beta * beta)  # eq (4): C_X
    C_Y = params.C_Y0 + params.C_Y1 * (phi + beta)  # eq (4): C_Y
    C_Z = params.C_Z0 + params.C_Z1 * (alpha + phi)  # eq (4): C_Z
    C_l = params.C_l0 + params.C_l1 * phi  # eq (4): C_l
    C_m = params.C_m0 + params.C_m1 * alpha  # eq (4): C_m
    C_n = params.C_n0 + params.C_n1 * beta  # eq (4): C_n
    return C_X, C_Y, C_Z, C_l, C_m, C_n


def longitudinal_aero(
    params: AirshipParameters, u_a: ArrayLike, w_a: ArrayLike, q_a: ArrayLike
) -> tuple[ArrayLike, ArrayLike, ArrayLike]:
    """Longitudinal aerodynamics ``(X_a, Z_a, M_a)`` [N, N, N m] (eqs 1-5, beta = phi = 0).

    ``X_a`` (drag) and ``Z_a`` (lift) are *velocity-frame* components (eq 1); ``M_a`` is the
    body pitching moment including viscous damping (eq 3). ``q_a`` is the air-relative pitch
    rate q - q_w (= q in air that does not rotate).
    """
    return python_function(aero_from_air_data)(
        hypot_array(u_a, w_a), np.arctan2(w_a, u_a), q_a, aero_constants(params), ARRAY_MATH
    )
