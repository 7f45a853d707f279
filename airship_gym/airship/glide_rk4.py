"""Classical RK4 of the longitudinal models, generic over number types.

The right-hand sides are the shared ones, :func:`airship_gym.airship.transformed.
acceleration_mode_rates` (eqs 35-38) and :func:`airship_gym.airship.longitudinal.
force_mode_rates` (eq 31): the same code as the numpy
:func:`~airship_gym.airship.transformed.transformed_rhs` / :func:`~airship_gym.airship.
longitudinal.longitudinal_rhs`. The substeps :func:`rk4_substep_accel` /
:func:`rk4_substep_force` are :func:`airship_gym.integrators.rk4_step` unrolled over the state
components: the stage states are ``x + (h/2) k`` etc. component by component (the same IEEE
operations as on the array), and the rates that are states or held inputs (eq 31 / eq 38)
are not recomputed; each stage evaluates cos/sin(theta) once (shared by the body wind, the
forces and eq 6). The glide task's compiled step (:mod:`airship_gym.tasks.glide`) inlines them
with ``COMPILED_MATH``; :func:`rk4_steps` runs their Python source
(:func:`~airship_gym.jit.python_function`) with ``FLOAT_MATH`` or ``ARRAY_MATH``.
"""

from __future__ import annotations

from collections.abc import Callable, Sequence
from typing import Any

from airship_gym.airship.aerodynamics import MathOps
from airship_gym.airship.longitudinal import STILL_AIR, LongitudinalConstants, force_mode_rates
from airship_gym.airship.transformed import acceleration_mode_rates
from airship_gym.jit import jit, python_function

WindSample = tuple[Any, Any, Any, Any] | None
"""``(W1, W3, dW1, dW3)`` of floats or (N,) arrays; ``None``: still air."""


@jit(inline=True)
def body_wind(c: Any, s: Any, q: Any, W: WindSample) -> tuple[Any, ...]:
    """Body-frame wind sample of a uniform inertial wind ``W = (W1, W3, dW1, dW3)``, as
    :func:`airship_gym.wind.body_wind` (V_w = R^T W, its body-frame rate -Omega x V_w + R^T W');
    ``c, s`` = cos, sin(theta); ``W = None`` gives still air."""
    if W is None:
        return STILL_AIR
    W1, W3, dW1, dW3 = W
    u_w = c * W1 - s * W3
    w_w = s * W1 + c * W3
    return (u_w, w_w, 0.0, -q * w_w + (c * dW1 - s * dW3), q * u_w + (s * dW1 + c * dW3),
            0.0)


@jit(inline=True)
def _accel_rates(th, q, u, w, r1, r3, v1, v3, m, U1, U3, W, k, ops):
    c, s = ops.cos(th), ops.sin(th)
    return acceleration_mode_rates(c, s, q, u, w, r1, r3, v1, v3, m, U1, U3,
                                   body_wind(c, s, q, W), k, ops)


@jit(inline=True)
def _force_rates(th, q, u, w, r1, r3, G1, G3, m, U1, U3, W, k, ops):
    c, s = ops.cos(th), ops.sin(th)
    return force_mode_rates(c, s, q, u, w, r1, r3, G1, G3, m, U1, U3,
                            body_wind(c, s, q, W), k, ops)


@jit(inline=True)
def rk4_substep_accel(
    x: Sequence[Any], U: Sequence[Any], k: LongitudinalConstants, w0: WindSample,
    wm: WindSample, w1: WindSample, h: float, ops: MathOps,
) -> tuple[Any, ...]:
    """One classical RK4 step of length ``h`` of the transformed state (eqs 35-38), input
    ``U = (U_y1, U_y3, U_b)`` held, wind samples ``w0, wm, w1`` at the step's start, middle
    and end; floats or arrays, as ``ops``."""
    U1, U3, Ub = U
    h2, h6 = 0.5 * h, h / 6.0
    th, q, u, w, r1, r3, v1, v3, m, dm, b1, b3 = x  # v = r_y', dm = m_q'
    dq1, du1, dw1, e1, f1 = _accel_rates(
        th, q, u, w, r1, r3, v1, v3, m, U1, U3, w0, k, ops)
    q2, v12, v32, dm2 = q + h2 * dq1, v1 + h2 * U1, v3 + h2 * U3, dm + h2 * Ub
    dq2, du2, dw2, e2, f2 = _accel_rates(
        th + h2 * q, q2, u + h2 * du1, w + h2 * dw1, r1 + h2 * v1, r3 + h2 * v3,
        v12, v32, m + h2 * dm, U1, U3, wm, k, ops)
    q3 = q + h2 * dq2
    dq3, du3, dw3, e3, f3 = _accel_rates(
        th + h2 * q2, q3, u + h2 * du2, w + h2 * dw2, r1 + h2 * v12,
        r3 + h2 * v32, v12, v32, m + h2 * dm2, U1, U3, wm, k, ops)
    q4, v14, v34, dm4 = q + h * dq3, v1 + h * U1, v3 + h * U3, dm + h * Ub
    dq4, du4, dw4, e4, f4 = _accel_rates(
        th + h * q3, q4, u + h * du3, w + h * dw3, r1 + h * v12, r3 + h * v32,
        v14, v34, m + h * dm2, U1, U3, w1, k, ops)
    return (
        th + h6 * (q + 2.0 * q2 + 2.0 * q3 + q4),
        q + h6 * (dq1 + 2.0 * dq2 + 2.0 * dq3 + dq4),
        u + h6 * (du1 + 2.0 * du2 + 2.0 * du3 + du4),
        w + h6 * (dw1 + 2.0 * dw2 + 2.0 * dw3 + dw4),
        r1 + h6 * (v1 + 2.0 * v12 + 2.0 * v12 + v14),
        r3 + h6 * (v3 + 2.0 * v32 + 2.0 * v32 + v34),
        v1 + h6 * (U1 + 2.0 * U1 + 2.0 * U1 + U1),
        v3 + h6 * (U3 + 2.0 * U3 + 2.0 * U3 + U3),
        m + h6 * (dm + 2.0 * dm2 + 2.0 * dm2 + dm4),
        dm + h6 * (Ub + 2.0 * Ub + 2.0 * Ub + Ub),
        b1 + h6 * (e1 + 2.0 * e2 + 2.0 * e3 + e4),
        b3 + h6 * (f1 + 2.0 * f2 + 2.0 * f3 + f4),
    )


@jit(inline=True)
def rk4_substep_force(
    x: Sequence[Any], U: Sequence[Any], k: LongitudinalConstants, w0: WindSample,
    wm: WindSample, w1: WindSample, h: float, ops: MathOps,
) -> tuple[Any, ...]:
    """One classical RK4 step of length ``h`` of the eq-(31) state, input
    ``U = (u_y1, u_y3, u_b)`` held; otherwise as :func:`rk4_substep_accel`."""
    U1, U3, Ub = U
    h2, h6 = 0.5 * h, h / 6.0
    th, q, u, w, r1, r3, G1, G3, m, b1, b3 = x
    dq1, du1, dw1, v11, v31, e1, f1 = _force_rates(
        th, q, u, w, r1, r3, G1, G3, m, U1, U3, w0, k, ops)
    q2, G12, G32, m2 = q + h2 * dq1, G1 + h2 * U1, G3 + h2 * U3, m + h2 * Ub
    dq2, du2, dw2, v12, v32, e2, f2 = _force_rates(
        th + h2 * q, q2, u + h2 * du1, w + h2 * dw1, r1 + h2 * v11, r3 + h2 * v31,
        G12, G32, m2, U1, U3, wm, k, ops)
    q3 = q + h2 * dq2
    dq3, du3, dw3, v13, v33, e3, f3 = _force_rates(
        th + h2 * q2, q3, u + h2 * du2, w + h2 * dw2, r1 + h2 * v12, r3 + h2 * v32,
        G12, G32, m2, U1, U3, wm, k, ops)
    q4 = q + h * dq3
    dq4, du4, dw4, v14, v34, e4, f4 = _force_rates(
        th + h * q3, q4, u + h * du3, w + h * dw3, r1 + h * v13, r3 + h * v33,
        G1 + h * U1, G3 + h * U3, m + h * Ub, U1, U3, w1, k, ops)
    return (
        th + h6 * (q + 2.0 * q2 + 2.0 * q3 + q4),
        q + h6 * (dq1 + 2.0 * dq2 + 2.0 * dq3 + dq4),
        u + h6 * (du1 + 2.0 * du2 + 2.0 * du3 + du4),
        w + h6 * (dw1 + 2.0 * dw2 + 2.0 * dw3 + dw4),
        r1 + h6 * (v11 + 2.0 * v12 + 2.0 * v13 + v14),
        r3 + h6 * (v31 + 2.0 * v32 + 2.0 * v33 + v34),
        G1 + h6 * (U1 + 2.0 * U1 + 2.0 * U1 + U1),
        G3 + h6 * (U3 + 2.0 * U3 + 2.0 * U3 + U3),
        m + h6 * (Ub + 2.0 * Ub + 2.0 * Ub + Ub),
        b1 + h6 * (e1 + 2.0 * e2 + 2.0 * e3 + e4),
        b3 + h6 * (f1 + 2.0 * f2 + 2.0 * f3 + f4),
    )


def stage_winds(
    inertial: WindSample | Callable[[Any], WindSample], t: Any, h: float, i: int
) -> tuple[WindSample, WindSample, WindSample]:
    """The wind samples at the start, middle and end of RK4 substep ``i`` (of length ``h``,
    from ``t``): the rule of every stepper's stage winds
    (:func:`airship_gym.wind.draw_stage_winds`)."""
    if not callable(inertial):
        return inertial, inertial, inertial
    ti = t + i * h
    return inertial(ti), inertial(ti + 0.5 * h), inertial(ti + h)


def rk4_steps(
    x: Sequence[Any], U: Sequence[Any], k: LongitudinalConstants, accel: bool,
    inertial: WindSample | Callable[[Any], WindSample], t: Any, dt: float, substeps: int,
    ops: MathOps,
) -> tuple[Any, ...]:
    """``substeps`` RK4 steps over ``dt`` of the state components ``x`` (transformed layout
    if ``accel``, else eq 31) with the input ``U = (U_y1, U_y3, U_b)`` / ``(u_y1, u_y3, u_b)``
    held; floats or arrays, as ``ops``.

    ``inertial``: the wind sample (constant tuple, ``None`` for still air) or a function of
    the time ``t`` (float or array) returning one.
    """
    h = dt / substeps
    substep = python_function(rk4_substep_accel if accel else rk4_substep_force)
    x = tuple(x)
    for i in range(substeps):
        x = substep(x, U, k, *stage_winds(inertial, t, h, i), h, ops)
    return x
