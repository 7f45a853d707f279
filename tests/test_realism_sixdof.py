"""Realistic plants on the 6-DOF airship (airship_gym.realism through tasks.sixdof): sensor
noise, bias, delay and rate on the measured channels; actuator lag, rate limit and delay on
the physical inputs; model error on the airship parameters, the nominal model kept for the
baselines. Checked through the env's info (true and measured channels, commanded and
applied control)."""

from __future__ import annotations

import math
from typing import Any

import gymnasium as gym
import numpy as np
import pytest
from gymnasium.utils.env_checker import check_env
from realism_checks import check_the_estimator_on_the_env_sensors, realistic_rollout

import airship_gym  # noqa: F401  (registers the envs)
from airship_gym.airship.parameters import TABLE1
from airship_gym.airship.uncertain_parameters import UNCERTAIN, perturbed
from airship_gym.realism.arguments import REALISM_NAMES
from airship_gym.tasks.airship_arguments import SIXDOF_CHANNELS, SIXDOF_REALISTIC

SIXDOF = "airship_gym/Airship6DOF-v0"
DT = 0.25
# a sensor model that changes nothing: the measurement path with the true channels
IDEAL_SENSOR = {"sensor_delay_range": (0.0, 0.0)}


def _rollout(steps: int, seed: int = 4, action_seed: int = 1, scale: float = 0.05,
             **kwargs: Any) -> dict[str, np.ndarray]:
    return realistic_rollout(SIXDOF, steps, seed, action_seed, scale, **kwargs)


def test_the_sixdof_env_declares_the_realistic_arguments() -> None:
    table = gym.make(SIXDOF).unwrapped.ARGUMENTS
    assert set(REALISM_NAMES) <= set(table.names)
    assert len(SIXDOF_REALISTIC["sensor_noise"]) == len(SIXDOF_CHANNELS) == 23


def test_default_plant_measures_the_true_channels_and_applies_the_command() -> None:
    r = _rollout(40)
    x, m = r["state"], r["measured"]
    np.testing.assert_array_equal(m[:, 0:3], x[:, 9:12])  # position
    np.testing.assert_array_equal(m[:, 9:], x[:, 12:])  # V, Omega, r_y, rdot_y, m_q, mdot_q
    np.testing.assert_allclose(m[:, 3], np.arctan2(x[:, 7], x[:, 8]), rtol=0, atol=1e-15)
    np.testing.assert_allclose(m[:, 5], np.arctan2(x[:, 3], x[:, 0]), rtol=0, atol=1e-15)
    np.testing.assert_array_equal(m[:, 6:9], x[:, 12:15])  # no wind: V_a = V
    np.testing.assert_array_equal(r["applied"], r["control"])
    # the measurement path with the true channels: the same channels, the same observation
    ideal = _rollout(40, **IDEAL_SENSOR)
    np.testing.assert_array_equal(ideal["measured"], m)
    np.testing.assert_array_equal(ideal["state"], x)
    np.testing.assert_allclose(ideal["obs"], r["obs"], rtol=0, atol=2e-6)


def test_the_measured_air_data_are_air_relative_in_wind() -> None:
    env = gym.make(SIXDOF, wind_speed=0.5, **IDEAL_SENSOR)
    _, info = env.reset(seed=0)
    va = info["measured_state"][6:9]
    assert abs(np.linalg.norm(va) - info["airspeed"]) < 1e-12
    assert np.linalg.norm(va - info["state"][12:15]) > 0.1


def test_sensor_noise_leaves_the_true_trajectory_and_adds_the_declared_noise() -> None:
    std = np.array(SIXDOF_REALISTIC["sensor_noise"])
    errors = []
    for seed in range(3):
        clean = _rollout(800, seed=seed, scale=0.0)  # at the trim: no early end
        noisy = _rollout(800, seed=seed, scale=0.0, sensor_noise=tuple(std))
        np.testing.assert_array_equal(noisy["state"], clean["state"])
        np.testing.assert_array_equal(noisy["reward"], clean["reward"])
        np.testing.assert_array_equal(noisy["control"], clean["control"])
        errors.append(noisy["measured"] - clean["measured"])
    err = np.concatenate(errors)
    n = len(err)
    assert n > 2000
    np.testing.assert_allclose(err.std(axis=0), std, rtol=4 / math.sqrt(n))
    assert np.all(np.abs(err.mean(axis=0)) < 4 * std / math.sqrt(n))
    # the observation is the measurement's: roll / 0.5, u / V, p / 0.1
    np.testing.assert_allclose(noisy["obs"][:, 0], noisy["measured"][:, 3] / 0.5, atol=1e-5)
    np.testing.assert_allclose(noisy["obs"][:, 3], noisy["measured"][:, 9] / 2.0, atol=1e-5)
    np.testing.assert_allclose(noisy["obs"][:, 6], noisy["measured"][:, 12] / 0.1, atol=1e-4)


def test_a_bias_is_constant_over_an_episode_and_drawn_per_seed() -> None:
    bias = (0.05,) * len(SIXDOF_CHANNELS)
    clean = _rollout(20)
    a = _rollout(20, sensor_bias=bias)
    b = _rollout(20, seed=5, sensor_bias=bias)
    bias_a = a["measured"] - clean["measured"]
    np.testing.assert_allclose(bias_a, np.broadcast_to(bias_a[0], bias_a.shape), atol=1e-12)
    assert not np.allclose(bias_a[0], b["measured"][0] - _rollout(0, seed=5)["measured"][0])


@pytest.mark.parametrize("delay_steps", [1, 3])
def test_sensor_delay_shifts_the_measurement_by_its_steps(delay_steps: int) -> None:
    ideal = _rollout(30, **IDEAL_SENSOR)
    r = _rollout(30, sensor_delay=DT * delay_steps)
    np.testing.assert_array_equal(r["state"], ideal["state"])
    np.testing.assert_array_equal(r["measured"][delay_steps:], ideal["measured"][:-delay_steps])
    np.testing.assert_array_equal(r["measured"][:delay_steps],
                                  np.broadcast_to(ideal["measured"][0], (delay_steps, 23)))


def test_sensor_period_holds_each_sample() -> None:
    ideal = _rollout(30, **IDEAL_SENSOR)
    r = _rollout(30, sensor_period=3 * DT)
    for k in range(31):
        np.testing.assert_array_equal(r["measured"][k], ideal["measured"][3 * (k // 3)])


@pytest.mark.parametrize("delay_steps", [1, 4])
def test_actuator_delay_shifts_the_applied_input_by_its_steps(delay_steps: int) -> None:
    r = _rollout(30, actuator_delay=DT * delay_steps)
    np.testing.assert_array_equal(r["applied"][delay_steps:], r["control"][:-delay_steps])
    np.testing.assert_array_equal(r["applied"][:delay_steps], 0.0)


def test_an_input_step_through_the_lag_follows_one_minus_exp() -> None:
    tau = (0.3, 0.6, 0.0, 1.0, 0.08, 0.5, 0.0)  # U_y1, U_y2, (U_y3), U_b, delta_e, delta_r
    env = gym.make(SIXDOF, actuator_time_constant=tau)
    env.reset(seed=0)
    action = np.array([0.02, -0.02, 0.02, 0.1, -0.1], np.float32)
    t = np.arange(1, 17) * DT
    applied = np.array([env.step(action)[4]["applied_control"] for _ in t])
    command = env.unwrapped.action_to_control(action)
    # the applied value is the lag output's mean over the step [t - dt, t] (trim: 0)
    for c, i in enumerate((0, 1, 3, 4, 5)):
        tau_i = tau[i]
        exact_mean = 1 - tau_i / DT * (np.exp(-(t - DT) / tau_i) - np.exp(-t / tau_i))
        np.testing.assert_allclose(applied[:, c] / command[c], exact_mean, rtol=1e-12,
                                   atol=1e-12)
    # and the dynamics see it
    free = gym.make(SIXDOF)
    free.reset(seed=0)
    for _ in t:
        free.step(action)
    assert not np.allclose(env.unwrapped.state, free.unwrapped.state)


def test_rate_limit_ramps_the_applied_input() -> None:
    rate = math.radians(10.0)  # rad/s of the elevator
    env = gym.make(SIXDOF, actuator_rate_limit=(1e6, 1e6, 1e6, 1e6, rate, 1e6, 1e6))
    env.reset(seed=0)
    applied = [env.step(np.array([0, 0, 0, 1.0, 0], np.float32))[4]["applied_control"][3]
               for _ in range(10)]
    # a ramp of 10 deg/s to the command of 20 deg: 2.5 deg per step, its mid-point applied
    np.testing.assert_allclose(applied[:7], np.radians(2.5 * (np.arange(7) + 0.5)),
                               rtol=1e-12)
    assert applied[-1] == pytest.approx(math.radians(20.0), rel=1e-7)


def test_model_error_is_drawn_from_the_seed_and_keeps_the_nominal_model() -> None:
    env = gym.make(SIXDOF, model_error=0.2)
    u = env.unwrapped
    env.reset(seed=1)
    f1 = u.model_factors.copy()
    env.reset(seed=1)
    np.testing.assert_array_equal(u.model_factors, f1)
    env.reset(seed=2)
    f2 = u.model_factors.copy()
    assert not np.array_equal(f2, f1) and f1.shape == (len(UNCERTAIN),)
    assert np.all(np.abs(f1 - 1) <= 0.2)
    assert u.params is TABLE1 and u.plant_params == perturbed(TABLE1, f2)
    assert u.plant_params.m_j != TABLE1.m_j
    # the plant flies the perturbed model: the trajectory leaves the nominal one
    nominal, drawn = _rollout(10, seed=2), _rollout(10, seed=2, model_error=0.2)
    np.testing.assert_array_equal(drawn["state"][0], nominal["state"][0])  # nominal start
    assert not np.allclose(drawn["state"][-1], nominal["state"][-1])


def test_the_baselines_keep_the_nominal_model_under_model_error() -> None:
    from baselines import make_baseline

    env = gym.make(SIXDOF, model_error=0.3)
    ideal = gym.make(SIXDOF)
    obs, _ = env.reset(seed=3)
    policy = make_baseline("pd-heading", env)
    reference = make_baseline("pd-heading", ideal)
    assert policy.declared.params is TABLE1
    assert env.unwrapped.plant_params != TABLE1
    for K, K0 in zip(policy.gains, reference.gains, strict=True):
        np.testing.assert_array_equal(K, K0)
    for _ in range(20):
        a = policy.predict(obs, None)[0]
        np.testing.assert_array_equal(a, reference.predict(obs, None)[0])
        obs, *_ = env.step(a)


def test_ranges_draw_per_episode() -> None:
    env = gym.make(SIXDOF, sensor_delay_range=(0.0, 1.0), actuator_delay_range=(0.0, 1.0),
                   sensor_noise=(0.01,) * 23, sensor_noise_range=(0.5, 2.0),
                   actuator_time_constant=(0.3,) * 7, actuator_time_constant_range=(0.5, 2),
                   model_error_range=(0.0, 0.3))
    rows = []
    for seed in range(4):
        env.reset(seed=seed)
        rows.append(env.unwrapped._plant_row.copy())
    env.reset(seed=0)
    np.testing.assert_array_equal(env.unwrapped._plant_row, rows[0])
    assert len({r.tobytes() for r in rows}) == 4


def test_the_realistic_preset_passes_the_env_checker() -> None:
    env = gym.make(SIXDOF, **SIXDOF_REALISTIC)
    check_env(env.unwrapped, skip_render_check=True)
    # the baseline (nominal model, noisy delayed observation) flies the realistic plant
    from baselines import make_baseline

    policy = make_baseline("pd-heading", env)
    obs, _ = env.reset(seed=0)
    for _ in range(200):
        obs, _, term, trunc, info = env.step(policy.predict(obs, None)[0])
        assert not (term or trunc) and np.isfinite(obs).all()
    assert info["applied_control"] != info["control"]
    assert not np.array_equal(info["measured_state"][9:], info["state"][12:])


def test_the_estimator_on_the_env_sensors_is_exact_without_noise_and_filters_noise() -> None:
    check_the_estimator_on_the_env_sensors(
        SIXDOF, "pd-heading",
        ("u", "v", "w", "p", "q", "r", "r_y1", "r_y2", "rdot_y1", "m_q", "mdot_q"),
        SIXDOF_CHANNELS, SIXDOF_REALISTIC["sensor_noise"])
