"""Glide-path schedule (section 3.1 planned motion, section 4 path, desired inertial path)."""

import math

import numpy as np
import pytest

from airship_gym.airship.equilibrium import TABLE2
from airship_gym.airship.glide_path import (
    build_glide_schedule,
    planned_transition,
    signed_path_deviation,
)
from airship_gym.airship.parameters import TABLE1

PAPER_PATH = (20.0, -20.0, 30.0, -30.0)


def test_planned_transition_has_zero_velocity_at_both_ends():
    for tau in (-1.0, 0.0, 10.0, 12.0):
        _, rate, _ = planned_transition(tau, -0.7, 0.7, 10.0)
        assert rate == 0.0


def test_planned_transition_is_accelerate_then_decelerate():
    tau = np.linspace(0.0, 10.0, 2001)
    value, rate, acc = planned_transition(tau, 1.0, 3.0, 10.0)
    a = 4.0 * 2.0 / 100.0  # section 3.1: 4 (end - start) / t_z^2
    assert np.all(acc[tau < 5.0] == a) and np.all(acc[(tau >= 5.0) & (tau < 10.0)] == -a)
    assert value[0] == 1.0 and value[-1] == 3.0
    assert planned_transition(5.0, 1.0, 3.0, 10.0)[0] == pytest.approx(2.0)  # B: midpoint
    # the rate integrates to the value (trapezoid) and the value is monotone
    integral = 1.0 + np.concatenate([[0.0], np.cumsum(0.5 * (rate[1:] + rate[:-1]) * 0.005)])
    np.testing.assert_allclose(integral, value, atol=1e-5)
    assert np.all(np.diff(value) >= 0.0)


def test_schedule_targets_are_table2_equilibria():
    sched = build_glide_schedule(PAPER_PATH, 2.0, 150.0, 10.0, TABLE1)
    assert sched.switch_times == (150.0, 300.0, 450.0)
    assert sched.duration == 600.0
    np.testing.assert_allclose([s.r_y1 for s in sched.segments], TABLE2["r_y1"], atol=1e-4)
    np.testing.assert_allclose([s.m_q for s in sched.segments], TABLE2["m_q"], atol=1e-3)
    motion = sched.planned_motion(150.0 + 5.0)  # halfway through the first transition
    assert motion.r_y1 == pytest.approx(0.5 * (sched.segments[0].r_y1 + sched.segments[1].r_y1))
    assert sched.planned_motion(160.0).rdot_y1 == 0.0


def test_infeasible_glide_angle_names_the_path_entry():
    with pytest.raises(ValueError, match=r"path\[1\]"):
        build_glide_schedule((20.0, 5.0), 2.0, 150.0, 10.0, TABLE1)


def test_desired_path_follows_the_ground_velocity():
    wind = (-0.4, 0.2)
    sched = build_glide_schedule(PAPER_PATH, 2.0, 100.0, 10.0, TABLE1, wind_velocity=wind)
    v = sched.path_vertices
    xi = math.radians(20.0)
    # eq (6) at the trim: b' = V_a (cos xi, -sin xi) + W (b3 down)
    np.testing.assert_allclose(v[1], 100.0 * np.array([2 * math.cos(xi) - 0.4,
                                                       -2 * math.sin(xi) + 0.2]))
    assert v.shape == (5, 2)


def test_path_deviation_is_signed_distance_positive_above():
    legs = ((0.0, 0.0, 10.0, 0.0), (10.0, 0.0, 10.0, -10.0))  # level, then climbing
    assert signed_path_deviation(5.0, -2.0, legs) == pytest.approx(2.0)  # above (b3 < 0)
    assert signed_path_deviation(5.0, 3.0, legs) == pytest.approx(-3.0)
    assert signed_path_deviation(-3.0, -4.0, legs) == pytest.approx(5.0)  # beyond the start
    # below the climbing leg: distance to the line b3 = -(b1 - 10)
    assert signed_path_deviation(15.0, 0.0, legs) == pytest.approx(-5.0 / math.sqrt(2.0))
