"""Compiled glide RK4 (the legacy compile chain of airship_gym.jit): the same source as the
Python float path."""

import math

import numpy as np
import pytest

from airship_gym import jit
from airship_gym.airship import glide_rk4
from airship_gym.airship.aerodynamics import FLOAT_MATH
from airship_gym.airship.longitudinal import longitudinal_constants
from airship_gym.airship.parameters import TABLE1

pytestmark = pytest.mark.skipif(not jit.enabled(), reason="numba not installed")

K = longitudinal_constants(TABLE1)


def _cases(accel: bool, n: int = 60):
    rng = np.random.default_rng(7)
    dim = 12 if accel else 11
    for i in range(n):
        x = rng.normal(0.0, 1.0, dim) + np.r_[0.0, 0.0, 2.0, np.zeros(dim - 3)]
        x[8] = 300.0 + 50.0 * rng.normal()  # balloonet mass [kg]
        U = tuple(rng.normal(0.0, 1.0, 3).tolist())
        W = None if i % 3 == 0 else tuple(rng.normal(0.0, 0.5, 4).tolist())
        yield tuple(x.tolist()), U, W


@pytest.mark.parametrize("accel", [True, False])
def test_compiled_substep_is_the_python_substep_bitwise(accel):
    """Same source, same IEEE operations and the same C library sin/cos/atan2 (the airspeed
    is ``sqrt(u*u + w*w)`` on both paths, not CPython's own ``math.hypot``)."""
    kernel = glide_rk4.compiled_substep(K, accel)
    python = glide_rk4.rk4_substep_accel if accel else glide_rk4.rk4_substep_force
    for x, U, W in _cases(accel):
        got = kernel(x, U, W, W, W, 0.25)
        want = python(x, U, K, W, W, W, 0.25, FLOAT_MATH)
        assert all(type(v) is float for v in got)
        assert got == want


def _numpy_trig_is_libm() -> bool:
    """Whether numpy's float64 sin/cos/arctan2 give the C library's bits on this CPU (numpy
    dispatches its own SIMD versions on some, e.g. AVX-512: numpy issue 23523)."""
    x = np.random.default_rng(0).uniform(-4.0, 4.0, 4096)
    y = np.random.default_rng(1).uniform(-4.0, 4.0, 4096)
    return (np.array_equal(np.sin(x), [math.sin(v) for v in x])
            and np.array_equal(np.cos(x), [math.cos(v) for v in x])
            and np.array_equal(np.arctan2(y, x),
                               [math.atan2(b, a) for b, a in zip(y, x, strict=True)]))


def test_airspeed_rule_is_one_function_within_an_ulp_of_hypot():
    """Every path's airspeed is ``hypot_float`` (compiled: the same function), an ulp or
    less from the correctly rounded ``math.hypot`` at flight speeds."""
    from airship_gym.airship.aerodynamics import ARRAY_MATH, FLOAT_MATH, hypot_float

    compiled = jit.scalar_math()["hypot"]
    rng = np.random.default_rng(2)
    u, w = rng.uniform(-20.0, 20.0, 2000), rng.uniform(-5.0, 5.0, 2000)
    want = [hypot_float(a, b) for a, b in zip(u, w, strict=True)]
    assert FLOAT_MATH.hypot is hypot_float
    assert [compiled(a, b) for a, b in zip(u, w, strict=True)] == want
    np.testing.assert_array_equal(ARRAY_MATH.hypot(u, w), want)
    ulps = np.abs(np.array(want) - np.hypot(u, w)) / np.spacing(np.hypot(u, w))
    assert ulps.max() <= 1.0


@pytest.mark.parametrize("accel", [True, False])
def test_compiled_substep_matches_the_array_stepper(accel):
    """The compiled float path against the vector env's numpy path, column by column."""
    kernel = glide_rk4.compiled_substep(K, accel)
    cases = [c for c in _cases(accel) if c[2] is not None]
    xs = np.array([c[0] for c in cases]).T.copy()
    Us = tuple(np.array([c[1][j] for c in cases]) for j in range(3))
    Ws = tuple(np.array([c[2][j] for c in cases]) for j in range(4))
    cols = glide_rk4.rk4_step_columns(xs, Us, K, accel, Ws, np.zeros(len(cases)), 0.25, 1)
    exact = _numpy_trig_is_libm()
    for j, (x, U, W) in enumerate(cases):
        got = kernel(x, U, W, W, W, 0.25)
        if exact:  # the same IEEE operations and the same libm: the same bits
            np.testing.assert_array_equal(got, cols[:, j])
        else:  # numpy's own SIMD sin/cos/arctan2 (AVX-512 builds) differ by an ulp
            np.testing.assert_allclose(got, cols[:, j], rtol=1e-13, atol=1e-13)


@pytest.mark.parametrize("accel", [True, False])
def test_float_stepper_with_gusts_and_substeps_matches_the_python_path(accel, monkeypatch):
    x, U, _ = next(_cases(accel))

    def gust(t: float) -> tuple[float, ...]:
        return (0.3 + 0.1 * math.sin(t), -0.1, 0.1 * math.cos(t), 0.0)

    compiled = glide_rk4.float_stepper(K, accel)(x, U, gust, 2.0, 0.5, 3)
    monkeypatch.setenv(jit.JIT_ENV_VAR, "0")
    glide_rk4.float_stepper.cache_clear()
    try:
        assert glide_rk4.compiled_substep.__wrapped__(K, accel) is None  # switched off
        python = glide_rk4.float_stepper(K, accel)(x, U, gust, 2.0, 0.5, 3)
    finally:
        glide_rk4.float_stepper.cache_clear()
    assert compiled == python  # libm on both paths: the same bits


def test_overflow_gives_a_nonfinite_state_not_an_exception():
    x = (0.1, 0.0, 1e200, 1e200, 0.0, 3.0, 0.0, 0.0, 300.0, 0.0, 0.0, 0.0)
    out = glide_rk4.float_stepper(K, True)(x, (0.0, 0.0, 0.0), (0.0, 0.0, 0.0, 0.0), 0.0,
                                          0.25, 1)
    assert not all(map(math.isfinite, out))


def test_glide_env_rollout_compiled_vs_python_agree(monkeypatch):
    import gymnasium as gym

    import airship_gym  # noqa: F401

    def rollout() -> np.ndarray:
        env = gym.make("airship_gym/AirshipGlide-v0", wind_speed=0.5)
        env.reset(seed=0)
        rng = np.random.default_rng(0)
        states = []
        for _ in range(200):
            a = rng.uniform(-0.01, 0.01, env.action_space.shape).astype(np.float32)
            _, _, terminated, _, info = env.step(a)
            states.append(info["state"])
            if terminated:
                break
        return np.array(states)

    compiled = rollout()
    monkeypatch.setenv(jit.JIT_ENV_VAR, "0")
    glide_rk4.float_stepper.cache_clear()
    try:
        python = rollout()
    finally:
        glide_rk4.float_stepper.cache_clear()
    np.testing.assert_array_equal(compiled, python)
