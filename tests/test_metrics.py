"""Shared metrics: the numbers both the rewards and the evaluator are built from."""

import math

import numpy as np
import pytest

from airship_gym import metrics
from airship_gym.jit import python_function


def test_rms_and_max_of_known_values():
    assert metrics.rms(np.array([3.0, -4.0])) == pytest.approx(math.sqrt(12.5))
    assert metrics.max_abs(np.array([0.5, -2.0, 1.0])) == 2.0


def test_empty_samples_score_nan_not_a_perfect_zero():
    assert math.isnan(metrics.rms(np.array([])))
    assert math.isnan(metrics.max_abs(np.array([])))


def test_window_is_half_open_and_validated():
    t = np.array([0.0, 1.0, 2.0, 3.0])
    np.testing.assert_array_equal(metrics.window_mask(t, (1.0, 3.0)), [False, True, True, False])
    assert metrics.window_mask(t, None).all()
    with pytest.raises(ValueError, match="T0 < T1"):
        metrics.window_mask(t, (3.0, 1.0))


def test_cvar_is_the_mean_of_the_worst_tail():
    values = list(range(1, 21))  # 1..20
    assert metrics.cvar(values, 0.1) == pytest.approx(19.5)  # worst 2 of 20
    assert metrics.cvar(values, 0.1, worst="low") == pytest.approx(1.5)
    with pytest.raises(ValueError, match="alpha"):
        metrics.cvar(values, 0.0)


def test_pvtol_reward_float_and_batched_paths_agree():
    ey, ez, a = 0.3, -0.4, (0.5, -1.0)
    r = metrics.pvtol_step_reward(ey, ez, a, 0.01, 0.0)
    assert r == pytest.approx(-0.01 * (0.5 + metrics.PVTOL_EFFORT_WEIGHT * 1.25))
    reward = python_function(metrics.pvtol_step_reward)
    batch = np.array([[0.5, -1.0], [0.0, 0.0]])
    for tol in (0.0, 0.05):
        one = metrics.pvtol_step_reward(ey, ez, a, 0.01, tol)
        rb = reward(np.array([ey, 0.0]), np.array([ez, 0.0]), batch.T, 0.01, tol)
        np.testing.assert_allclose(rb, [one, 0.01 if tol else 0.0], rtol=1e-15, atol=1e-15)


def test_pvtol_reward_kernel_keeps_pulling_below_a_hundredth():
    """The exponential kernel's slope at small errors is ~1/tolerance, 20x the linear one."""
    def gain(e_small: float, e_large: float, tol: float) -> float:
        r = [metrics.pvtol_step_reward(e, 0.0, (0.0, 0.0), 1.0, tol) for e in (e_small, e_large)]
        return (r[0] - r[1]) / (e_large - e_small)

    assert gain(0.005, 0.01, 0.0) == pytest.approx(1.0)
    assert gain(0.005, 0.01, 0.05) > 15.0
    assert metrics.pvtol_step_reward(0.0, 0.0, (0.0, 0.0), 0.01, 0.05) == pytest.approx(0.01)


def test_termination_penalty_makes_ending_early_no_better():
    # staying at the loss limit for the rest of the episode costs the same as the penalty
    limit, left, dt = 5.0, 10.0, 0.01
    stay = sum(metrics.pvtol_step_reward(limit, 0.0, (0.0, 0.0), dt, 0.0) for _ in range(1000))
    assert metrics.pvtol_termination_penalty(left, limit) == pytest.approx(stay)


def test_pvtol_summary_respects_the_window():
    t = np.arange(1, 11) * 0.1
    ey = np.where(t < 0.5, 1.0, 0.0)
    out = metrics.summarize_pvtol_episode(t, ey, 0 * t, 0 * t, np.zeros((10, 2)),
                                          np.zeros(10), False, window=(0.55, 2.0))
    assert out["rms_tracking_error"] == 0.0 and out["max_error_y"] == 0.0
    full = metrics.summarize_pvtol_episode(t, ey, 0 * t, 0 * t, np.zeros((10, 2)),
                                           np.zeros(10), False)
    assert full["max_error_y"] == 1.0
