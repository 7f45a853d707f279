"""The compiled PVTOL baseline steps round as the numpy code they replaced.

The baselines' rollouts are pinned bitwise (tests/test_baseline_rollouts.py); these tests pin
the pieces where numba would round differently from numpy or Python unless told: the order
of numpy's dot and matrix-vector sums, numpy's pairwise summation, its fused complex product,
the C library's ``pow``. A failure here names the piece a rollout difference comes from (a
numpy or BLAS build that adds in another order, a CPU without FMA).
"""

from __future__ import annotations

import math

import gymnasium as gym
import numpy as np
import pytest

import airship_gym  # noqa: F401  (registers the envs)
from airship_gym.elementwise import complex_product, fused_multiply_add, power
from airship_gym.jit import jit, python_function
from baselines import make_baseline
from baselines.pvtol_coordinates import dot4, matvec4
from baselines.pvtol_ideal_internal_dynamics import fourier_derivatives, pairwise_sum


@jit
def _compiled_power(x: float, y: float) -> float:
    return power(x, y)


@jit
def _compiled_square(x: float) -> float:
    return power(x, 2.0)  # a constant exponent: numba alone would emit x * x


@jit
def _compiled_fma(x: float, y: float, z: float) -> float:
    return fused_multiply_add(x, y, z)


@jit
def _compiled_dot4(a: tuple, b: tuple) -> float:
    return dot4(a, b)


@jit
def _compiled_matvec4(m: tuple, z: tuple) -> tuple:
    return matvec4(m, z)


def _numpy_fuses_complex_products() -> bool:
    """Whether numpy's complex multiply rounds as :func:`complex_product` (FMA) here."""
    rng = np.random.default_rng(6)
    a = rng.normal(size=64) + 1j * rng.normal(size=64)
    b = rng.normal(size=64) + 1j * rng.normal(size=64)
    fused = [complex(*python_function(complex_product)(p.real, p.imag, q.real, q.imag))
             for p, q in zip(a, b, strict=True)]
    return fused == list(a * b)


def test_power_is_the_c_library_pow_as_python_and_numpy_take_it():
    rng = np.random.default_rng(0)
    x = rng.normal(size=20000) * rng.choice([1e-3, 1.0, 10.0], size=20000)
    for exponent in (2.0, 3.0, 4.0):
        expected = [float(np.float64(v) ** int(exponent)) for v in x]
        assert [v ** int(exponent) for v in x.tolist()] == expected  # Python floats too
        assert [_compiled_power(v, exponent) for v in x] == expected
        assert [python_function(_compiled_power)(v, exponent) for v in x] == expected
    # glibc's pow(x, 2) differs from x * x for ~0.1% of x, so this fails if LLVM rewrites it
    assert [_compiled_square(v) for v in x] == [float(np.float64(v) ** 2) for v in x]


def test_fused_multiply_add_rounds_once_compiled_and_in_python():
    rng = np.random.default_rng(1)
    x, y, z = rng.normal(size=(3, 5000))
    compiled = np.array([_compiled_fma(*v) for v in zip(x, y, z, strict=True)])
    python = np.array([python_function(_compiled_fma)(*v) for v in zip(x, y, z, strict=True)])
    assert np.array_equal(compiled, python)
    assert np.any(compiled != x * y + z)
    assert math.copysign(1.0, python_function(_compiled_fma)(-1.0, 0.0, -0.0)) == -1.0


@pytest.mark.skipif(not _numpy_fuses_complex_products(),
                    reason="numpy's complex multiply does not use FMA on this CPU")
def test_complex_product_is_numpys():
    rng = np.random.default_rng(2)
    for n in (1, 5, 64, 67):
        a = rng.normal(size=n) + 1j * rng.normal(size=n)
        b = rng.normal(size=n) + 1j * rng.normal(size=n)
        ours = [complex(*python_function(complex_product)(p.real, p.imag, q.real, q.imag))
                for p, q in zip(a, b, strict=True)]
        assert ours == list(a * b)
        g = complex(rng.normal(), rng.normal())  # a scalar times an array (broadcast loop)
        assert [complex(*python_function(complex_product)(g.real, g.imag, q.real, q.imag))
                for q in b] == list(g * b)


def test_pairwise_sum_is_numpys_sum_of_a_complex_array():
    rng = np.random.default_rng(3)
    for n in [*range(0, 140), 255, 256, 1000, 4097]:
        c = rng.normal(size=n) * rng.uniform(0.0, 1e3, n) + 1j * rng.normal(size=n)
        assert 0.0 + pairwise_sum(np.ascontiguousarray(c.real), 0, n) == float(np.sum(c).real)


def test_dot_and_matrix_vector_products_add_as_numpy_does():
    rng = np.random.default_rng(4)
    for _ in range(500):
        a, b = rng.normal(size=(2, 4)) * rng.uniform(0.0, 10.0, (2, 4))
        m = rng.normal(size=(4, 4))
        assert _compiled_dot4(tuple(a), tuple(b)) == a @ b
        assert _compiled_matvec4(tuple(map(tuple, m)), tuple(b)) == tuple(m @ b)


def test_fourier_derivatives_match_the_numpy_series():
    rng = np.random.default_rng(5)
    n, omega, t0 = 64, 0.2, 5.0
    k = np.fft.fftfreq(n, d=1.0 / n)
    coefficients = (rng.normal(size=n) + 1j * rng.normal(size=n)) / (1.0 + k**2)
    jk = 1j * k * omega
    powers = np.array([jk**m for m in range(5)])
    for t in rng.uniform(0.0, 120.0, 50):
        phasors = coefficients * np.exp(jk * (t - t0))
        expected = [float(np.real(np.sum(phasors * jk**m))) for m in range(5)]
        got = fourier_derivatives(float(t), t0, np.ascontiguousarray(jk.imag), coefficients,
                                  powers, 4)
        if _numpy_fuses_complex_products():
            assert got.tolist() == expected
        else:
            np.testing.assert_allclose(got, expected, rtol=1e-12, atol=1e-15)


@pytest.mark.parametrize("name", ["zero-iid-lqr", "iid-lqr", "exact-iid-lqr", "min-norm",
                                  "flatness"])
def test_the_compiled_action_map_is_the_envs_control_to_action(name):
    """With the env's action scales a compiled step maps its inputs itself; without them
    ``control_to_action`` does: the same actions (saturating ones too)."""
    env = gym.make("airship_gym/PVTOLTrack-v0", u1_bounds=(0.8, 1.2), u2_bounds=(-0.4, 0.4),
                   initial_state_noise=[0.3] * 6)
    compiled = make_baseline(name, env)
    cls = type(compiled)
    mapped = cls(**{**cls.env_parameters(env), "action_scales": None})
    assert compiled.action_scales is not None and mapped.action_scales is None
    obs, _ = env.reset(seed=2)
    states = [None, None]
    saturated = 0
    for _ in range(200):
        (a, states[0]), (b, states[1]) = (p.predict(obs, s) for p, s in
                                          zip((compiled, mapped), states, strict=True))
        assert np.array_equal(a, b)
        saturated += int(np.any(np.abs(a) == 1.0))
        obs, _, terminated, truncated, _ = env.step(a)
        if terminated or truncated:
            break
    assert saturated > 0
