"""Classical RK4 of the longitudinal models, generic over Python floats and numpy arrays.

The right-hand sides are the shared ones, :func:`airship_gym.airship.transformed.
acceleration_mode_rates` (eqs 35-38) and :func:`airship_gym.airship.longitudinal.
force_mode_rates` (eq 31): the same code as the numpy
:func:`~airship_gym.airship.transformed.transformed_rhs` / :func:`~airship_gym.airship.
longitudinal.longitudinal_rhs`, so there is no transcription to keep in step. The stepper
:func:`rk4_steps` is :func:`airship_gym.integrators.rk4_step` unrolled over the state
components: the stage states are ``x + (h/2) k`` etc. component by component (the same IEEE
operations as on the array), and the rates that are states or held inputs (eq 31 / eq 38)
are not recomputed; each stage evaluates cos/sin(theta) once (shared by the body wind, the
forces and eq 6). It runs with ``FLOAT_MATH`` on one state of Python floats
(:func:`rk4_step_float`, the glide env's step) and with ``ARRAY_MATH`` on numpy columns of a
batch (:func:`rk4_step_columns`, :class:`~airship_gym.envs.airship_glide_vector.
AirshipGlideVectorEnv`'s step).
"""

from __future__ import annotations

import functools
import math
from collections.abc import Callable, Sequence
from typing import Any

import numpy as np

from airship_gym import jit
from airship_gym.airship import aerodynamics, longitudinal, transformed
from airship_gym.airship.aerodynamics import ARRAY_MATH, FLOAT_MATH, MathOps
from airship_gym.airship.longitudinal import STILL_AIR, LongitudinalConstants, force_mode_rates
from airship_gym.airship.transformed import acceleration_mode_rates

InertialWind = tuple[float, float, float, float] | Callable[[float], Sequence[float]]
"""``(W1, W3, dW1, dW3)`` [m/s, m/s^2], constant, or a function of time returning it."""

WindSample = tuple[Any, Any, Any, Any] | None
"""``(W1, W3, dW1, dW3)`` of floats or (N,) arrays; ``None``: still air."""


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


def _accel_rates(th, q, u, w, r1, r3, v1, v3, m, U1, U3, W, k, ops=FLOAT_MATH):
    c, s = ops.cos(th), ops.sin(th)
    return acceleration_mode_rates(c, s, q, u, w, r1, r3, v1, v3, m, U1, U3,
                                   body_wind(c, s, q, W), k, ops)


def _force_rates(th, q, u, w, r1, r3, G1, G3, m, U1, U3, W, k, ops=FLOAT_MATH):
    c, s = ops.cos(th), ops.sin(th)
    return force_mode_rates(c, s, q, u, w, r1, r3, G1, G3, m, U1, U3,
                            body_wind(c, s, q, W), k, ops)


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


def _stage_winds(
    inertial: WindSample | Callable[[Any], WindSample], t: Any, h: float, i: int
) -> tuple[WindSample, WindSample, WindSample]:
    """The wind samples at the start, middle and end of substep ``i`` (from ``t``)."""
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
    substep = rk4_substep_accel if accel else rk4_substep_force
    x = tuple(x)
    for i in range(substeps):
        x = substep(x, U, k, *_stage_winds(inertial, t, h, i), h, ops)
    return x


def _sample_or_still(W: Sequence[float]) -> WindSample:
    W1, W3, dW1, dW3 = W
    return None if not (W1 or W3 or dW1 or dW3) else W  # the same values up to the sign of 0


@functools.lru_cache(maxsize=1)
def _compiled_substeps() -> dict[str, Any]:
    """The two RK4 substeps and their callees, compiled from this source (:mod:`jit`). The
    rates are inlined into the substeps (numba IR): called, each of the 4 stages passed ~50
    flattened scalars (the wind, the constants) and the substep took ~310 ns instead of
    ~230 ns (perf: 33 % of a glide vector step in ``acceleration_mode_rates``' frame)."""
    chain = [aerodynamics.aero_from_air_data, longitudinal.generalized_forces,
             longitudinal.force_mode_rates, transformed.acceleration_mode_rates, body_wind,
             _accel_rates, _force_rates, rk4_substep_accel, rk4_substep_force]
    return jit.compile_chain(chain, inline={f.__name__ for f in chain[:-2]})


@functools.lru_cache(maxsize=32)
def compiled_substep(k: LongitudinalConstants, accel: bool) -> Callable | None:
    """``kernel(x, U, w0, wm, w1, h)``: :func:`rk4_substep_accel` (or ``_force``) compiled
    with the constants ``k`` and the compiled ``FLOAT_MATH`` built in; None without numba
    (or with ``AIRSHIP_GYM_JIT=0``)."""
    if not jit.enabled():
        return None
    step = _compiled_substeps()["rk4_substep_accel" if accel else "rk4_substep_force"]
    ops = jit.math_ops()

    def kernel(x, U, w0, wm, w1, h):  # types inferred by numba
        return step(x, U, k, w0, wm, w1, h, ops)

    return jit.njit(kernel)


FloatStepper = Callable[[Sequence[float], Sequence[float], InertialWind, float, float, int],
                        tuple[float, ...]]
"""``stepper(x, U, inertial, t, dt, substeps)``: :func:`rk4_step_float` with ``k, accel`` bound."""


@functools.lru_cache(maxsize=32)
def float_stepper(k: LongitudinalConstants, accel: bool) -> FloatStepper:
    """:func:`rk4_step_float` for the constants ``k`` and layout ``accel``, with the compiled
    kernel looked up once (the env's step holds this; hashing ``k`` per step costs ~1 us)."""
    kernel = compiled_substep(k, accel)
    if kernel is None:
        def python_step(x: Sequence[float], U: Sequence[float], inertial: InertialWind,
                        t: float, dt: float, substeps: int) -> tuple[float, ...]:
            return _python_float_step(x, U, k, accel, inertial, t, dt, substeps)
        return python_step

    def compiled_step(x: Sequence[float], U: Sequence[float], inertial: InertialWind,
                      t: float, dt: float, substeps: int) -> tuple[float, ...]:
        if substeps == 1 and not callable(inertial):  # the common case, one kernel call
            w = _sample_or_still(inertial)
            return kernel(tuple(x), tuple(U), w, w, w, dt)
        wind = _float_wind(inertial)
        h = dt / substeps
        x, U = tuple(x), tuple(U)
        for i in range(substeps):
            x = kernel(x, U, *_stage_winds(wind, t, h, i), h)
        return x

    return compiled_step


def _float_wind(inertial: InertialWind) -> WindSample | Callable[[float], WindSample]:
    """The wind of :func:`rk4_steps` (samples that are all zero read as still air)."""
    if callable(inertial):
        sample = inertial

        def wind(ti: float) -> WindSample:
            return _sample_or_still(sample(ti))
        return wind
    return _sample_or_still(inertial)


def _python_float_step(
    x: Sequence[float], U: Sequence[float], k: LongitudinalConstants, accel: bool,
    inertial: InertialWind, t: float, dt: float, substeps: int,
) -> tuple[float, ...]:
    try:
        return rk4_steps(x, U, k, accel, _float_wind(inertial), t, dt, substeps, FLOAT_MATH)
    except (OverflowError, ValueError, ZeroDivisionError):
        return (math.nan,) * len(x)


def rk4_step_float(
    x: Sequence[float], U: Sequence[float], k: LongitudinalConstants, accel: bool,
    inertial: InertialWind, t: float, dt: float, substeps: int,
) -> tuple[float, ...]:
    """:func:`rk4_steps` on one state of Python floats (``FLOAT_MATH``), compiled when numba
    is available (:func:`compiled_substep`: the same source, IEEE operations and C library
    ``sin``/``cos``/``atan2``, so the same bits, tests).

    ``inertial``: the wind sample (constant tuple) or a function of time. A float overflow or
    domain error gives a non-finite state (the env's divergence test): NaN everywhere on the
    Python path, inf/NaN entries on the compiled one.
    """
    return float_stepper(k, accel)(x, U, inertial, t, dt, substeps)


def rk4_step_columns(
    x: np.ndarray, U: Sequence[Any], k: LongitudinalConstants, accel: bool,
    inertial: WindSample | Callable[[np.ndarray], WindSample], t: np.ndarray, dt: float,
    substeps: int, out: np.ndarray | None = None,
) -> np.ndarray:
    """:func:`rk4_steps` on a batch (``ARRAY_MATH``): ``x`` is (dim, N) (one row per state
    component; C-contiguous rows are fastest), ``U`` three (N,) arrays or floats, ``t`` the
    (N,) times; returns the (dim, N) new states (into ``out`` if given). Overflow gives
    inf/NaN entries (no warning)."""
    with np.errstate(all="ignore"):
        cols = rk4_steps(tuple(x), U, k, accel, inertial, t, dt, substeps, ARRAY_MATH)
    if out is None:
        out = np.empty(x.shape)
    for j, c in enumerate(cols):
        out[j] = c
    return out
