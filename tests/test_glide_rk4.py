"""The glide RK4 substeps (airship_gym.airship.glide_rk4): compiled as the glide task inlines
them, they run the same source, IEEE operations and C library functions as in Python."""

import math

import numba
import numpy as np
import pytest

from airship_gym.airship import glide_rk4
from airship_gym.airship.aerodynamics import (
    ARRAY_MATH,
    COMPILED_MATH,
    FLOAT_MATH,
    hypot_float,
)
from airship_gym.airship.longitudinal import longitudinal_constants
from airship_gym.airship.parameters import TABLE1
from airship_gym.jit import python_function

K = longitudinal_constants(TABLE1)
STILL = (0.0, 0.0, 0.0, 0.0)


@numba.njit(error_model="numpy")
def compiled_accel(x, U, k, w, h):
    return glide_rk4.rk4_substep_accel(x, U, k, w, w, w, h, COMPILED_MATH)


@numba.njit(error_model="numpy")
def compiled_force(x, U, k, w, h):
    return glide_rk4.rk4_substep_force(x, U, k, w, w, w, h, COMPILED_MATH)


def _cases(accel: bool, n: int = 60):
    rng = np.random.default_rng(7)
    dim = 12 if accel else 11
    for i in range(n):
        x = rng.normal(0.0, 1.0, dim) + np.r_[0.0, 0.0, 2.0, np.zeros(dim - 3)]
        x[8] = 300.0 + 50.0 * rng.normal()  # balloonet mass [kg]
        U = tuple(rng.normal(0.0, 1.0, 3).tolist())
        W = STILL if i % 3 == 0 else tuple(rng.normal(0.0, 0.5, 4).tolist())
        yield tuple(x.tolist()), U, W


def _substeps(accel: bool):
    compiled = compiled_accel if accel else compiled_force
    python = python_function(glide_rk4.rk4_substep_accel if accel else
                             glide_rk4.rk4_substep_force)
    return compiled, python


@pytest.mark.parametrize("accel", [True, False])
def test_compiled_substep_is_the_python_substep_bitwise(accel):
    """Same source, same IEEE operations and the same C library sin/cos/atan2 (the airspeed
    is ``sqrt(u*u + w*w)`` on both paths, not CPython's own ``math.hypot``)."""
    compiled, python = _substeps(accel)
    for x, U, W in _cases(accel):
        got = compiled(x, U, K, W, 0.25)
        want = python(x, U, K, W, W, W, 0.25, FLOAT_MATH)
        assert all(type(v) is float for v in got)
        assert got == want


def _numpy_trig_is_libm() -> bool:
    """Whether numpy's float64 sin/cos/arctan2 give the C library's bits on this CPU (numpy
    dispatches its own SIMD versions on some, e.g. AVX-512: numpy gh-23523)."""
    x = np.random.default_rng(0).uniform(-4.0, 4.0, 4096)
    y = np.random.default_rng(1).uniform(-4.0, 4.0, 4096)
    return (np.array_equal(np.sin(x), [math.sin(v) for v in x])
            and np.array_equal(np.cos(x), [math.cos(v) for v in x])
            and np.array_equal(np.arctan2(y, x),
                               [math.atan2(b, a) for b, a in zip(y, x, strict=True)]))


def test_airspeed_rule_is_one_function_within_an_ulp_of_hypot():
    """Every path's airspeed is ``hypot_float`` (compiled: the same function), an ulp or
    less from the correctly rounded ``math.hypot`` at flight speeds."""
    rng = np.random.default_rng(2)
    u, w = rng.uniform(-20.0, 20.0, 2000), rng.uniform(-5.0, 5.0, 2000)
    want = [python_function(hypot_float)(a, b) for a, b in zip(u, w, strict=True)]
    assert FLOAT_MATH.hypot is hypot_float and COMPILED_MATH.hypot is hypot_float
    assert [hypot_float(a, b) for a, b in zip(u, w, strict=True)] == want
    np.testing.assert_array_equal(ARRAY_MATH.hypot(u, w), want)
    ulps = np.abs(np.array(want) - np.hypot(u, w)) / np.spacing(np.hypot(u, w))
    assert ulps.max() <= 1.0


@pytest.mark.parametrize("accel", [True, False])
def test_compiled_substep_matches_the_source_on_numpy_columns(accel):
    """The compiled step against the same source run on numpy columns (``ARRAY_MATH``, the
    public numpy rhs's element functions), column by column."""
    compiled, python = _substeps(accel)
    cases = [c for c in _cases(accel) if c[2] is not STILL]
    xs = tuple(np.array([c[0][j] for c in cases]) for j in range(len(cases[0][0])))
    Us = tuple(np.array([c[1][j] for c in cases]) for j in range(3))
    Ws = tuple(np.array([c[2][j] for c in cases]) for j in range(4))
    cols = np.array(python(xs, Us, K, Ws, Ws, Ws, 0.25, ARRAY_MATH))
    exact = _numpy_trig_is_libm()
    for j, (x, U, W) in enumerate(cases):
        got = compiled(x, U, K, W, 0.25)
        if exact:  # the same IEEE operations and the same libm: the same bits
            np.testing.assert_array_equal(got, cols[:, j])
        else:  # numpy's own SIMD sin/cos/arctan2 (AVX-512 builds) differ by an ulp
            np.testing.assert_allclose(got, cols[:, j], rtol=1e-13, atol=1e-13)


def test_overflow_gives_a_nonfinite_state_not_an_exception():
    x = (0.1, 0.0, 1e200, 1e200, 0.0, 3.0, 0.0, 0.0, 300.0, 0.0, 0.0, 0.0)
    out = compiled_accel(x, (0.0, 0.0, 0.0), K, STILL, 0.25)
    assert not all(map(math.isfinite, out))
