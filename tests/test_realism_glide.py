"""The realistic glide plant (airship_gym.realism on AirshipGlide-v0): sensor noise, bias,
delay and period on the measured channels, actuator lag, rate limit and delay on the model
inputs, model error on the airship parameters; the nominal model stays what the baselines
read."""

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
from airship_gym.airship.uncertain_parameters import perturbed
from airship_gym.realism.arguments import REALISM_NAMES
from airship_gym.tasks.airship_arguments import (
    GLIDE_CHANNELS,
    GLIDE_REALISTIC,
    GLIDE_REALISTIC_FORCE,
)

GLIDE = "airship_gym/AirshipGlide-v0"
DT = 0.25
N_CH = len(GLIDE_CHANNELS)


def _rollout(steps: int, seed: int = 4, action_seed: int = 1, amplitude: float = 0.05,
             **kwargs: Any) -> dict[str, np.ndarray]:
    return realistic_rollout(GLIDE, steps, seed, action_seed, amplitude, **kwargs)


def test_the_glide_declares_the_realistic_arguments() -> None:
    table = gym.make(GLIDE).unwrapped.ARGUMENTS
    assert set(REALISM_NAMES) <= set(table.names)
    assert len(GLIDE_REALISTIC["sensor_noise"]) == N_CH == 14


@pytest.mark.parametrize("mode", ["acceleration", "force"])
def test_default_plant_measures_the_true_channels_and_applies_the_command(mode: str) -> None:
    env = gym.make(GLIDE, action_mode=mode)
    env.reset(seed=0)
    for _ in range(20):
        _, _, term, trunc, info = env.step(0.05 * np.ones(env.action_space.shape, np.float32))
        m, s = info["measured_state"], info["state"]
        np.testing.assert_array_equal(m[:4], s[:4])
        np.testing.assert_array_equal(m[12:], info["position"])
        assert m[4] == info["airspeed"] and m[6] == s[4]
        assert m[0] - m[5] == pytest.approx(info["glide_angle_rad"], abs=1e-15)
        assert info["applied_control"] == info["control"]
        if term or trunc:
            break


def test_sensor_noise_leaves_the_true_trajectory_and_adds_the_declared_noise() -> None:
    std = np.array(GLIDE_REALISTIC["sensor_noise"])
    clean = _rollout(2400, amplitude=0.0)
    noisy = _rollout(2400, amplitude=0.0, sensor_noise=tuple(std))
    np.testing.assert_array_equal(noisy["state"], clean["state"])
    np.testing.assert_array_equal(noisy["reward"], clean["reward"])
    err = noisy["measured"] - clean["measured"]  # the default measures the true channels
    n = len(err)
    assert n == 2401
    np.testing.assert_array_equal(err[:, 10:12], 0.0)  # acceleration mode: r_y3 fixed
    keep = np.r_[0:10, 12:14]
    np.testing.assert_allclose(err[:, keep].std(axis=0), std[keep], rtol=4 / math.sqrt(n))
    assert np.all(np.abs(err[:, keep].mean(axis=0)) < 4 * std[keep] / math.sqrt(n))
    # the observation is built from the measurement
    m = noisy["measured"]
    np.testing.assert_array_equal(noisy["obs"][:, 0], (m[:, 0] * 2.0).astype(np.float32))
    np.testing.assert_array_equal(noisy["obs"][:, 4], (m[:, 4] * 0.5).astype(np.float32))
    np.testing.assert_allclose(noisy["obs"][:, 5], (m[:, 0] - m[:, 5]) * 2.0, rtol=1e-6,
                               atol=1e-6)


def test_a_bias_is_constant_over_an_episode_and_drawn_per_seed() -> None:
    bias = (0.05,) * N_CH
    clean = _rollout(20)
    a = _rollout(20, sensor_bias=bias)
    b = _rollout(20, seed=5, sensor_bias=bias)
    bias_a, bias_b = a["measured"] - clean["measured"], b["measured"] - clean["measured"]
    np.testing.assert_allclose(bias_a, np.broadcast_to(bias_a[0], bias_a.shape), atol=1e-12)
    assert not np.allclose(bias_a[0], bias_b[0])


@pytest.mark.parametrize("delay_steps", [1, 3])
def test_sensor_delay_shifts_the_measurement_by_its_steps(delay_steps: int) -> None:
    clean = _rollout(40)["measured"]
    r = _rollout(40, sensor_delay=DT * delay_steps)["measured"]
    np.testing.assert_array_equal(r[delay_steps:], clean[:-delay_steps])
    np.testing.assert_array_equal(r[:delay_steps],
                                  np.broadcast_to(clean[0], (delay_steps, N_CH)))


def test_sensor_period_holds_each_sample() -> None:
    clean = _rollout(40)["measured"]
    r = _rollout(40, sensor_period=4 * DT)["measured"]
    for k in range(41):
        np.testing.assert_array_equal(r[k], clean[4 * (k // 4)])


@pytest.mark.parametrize("delay_steps", [1, 4])
def test_actuator_delay_shifts_the_applied_input_by_its_steps(delay_steps: int) -> None:
    r = _rollout(40, actuator_delay=DT * delay_steps)
    np.testing.assert_array_equal(r["applied"][delay_steps:], r["control"][:-delay_steps])
    np.testing.assert_array_equal(r["applied"][:delay_steps], 0.0)  # the trim inputs


def test_an_input_step_through_the_lag_follows_one_minus_exp() -> None:
    tau = (0.5, 0.0, 2.0)
    env = gym.make(GLIDE, actuator_time_constant=tau)
    env.reset(seed=0)
    action = np.array([0.01, 0.01], np.float32)
    t = np.arange(1, 21) * DT
    applied = np.array([env.step(action)[4]["applied_control"] for _ in t])
    command = env.unwrapped.action_to_control(action)
    # the applied value is the lag output's mean over the plant step [t - dt, t]; trim 0
    for i, tau_i in enumerate((tau[0], tau[2])):
        exact_mean = 1 - tau_i / DT * (np.exp(-(t - DT) / tau_i) - np.exp(-t / tau_i))
        np.testing.assert_allclose(applied[:, i] / command[i], exact_mean, rtol=1e-12,
                                   atol=1e-12)
    # and the dynamics see it: with the lag the ballast lags the ballast without it
    free = gym.make(GLIDE)
    free.reset(seed=0)
    for _ in t:
        free.step(action)
    assert env.unwrapped.state[6] < free.unwrapped.state[6]


def test_rate_limit_ramps_the_applied_input() -> None:
    env = gym.make(GLIDE, actuator_rate_limit=(4.0, 1e6, 1e6))
    env.reset(seed=0)
    applied = [env.step(np.array([0.5, 0.0], np.float32))[4]["applied_control"][0]
               for _ in range(5)]
    # a ramp of 4 m/s^3 from the trim 0 to the command 2.5: 1 per plant step, mid-point applied
    np.testing.assert_allclose(applied[:2], [0.5, 1.5], rtol=1e-12)
    assert applied[-1] == 2.5


@pytest.mark.parametrize("mode", ["acceleration", "force"])
def test_model_error_is_drawn_from_the_seed_and_keeps_the_nominal_model(mode: str) -> None:
    env = gym.make(GLIDE, model_error=0.1, action_mode=mode)
    u = env.unwrapped
    _, info = env.reset(seed=1)
    f1 = u.model_factors.copy()
    env.reset(seed=1)
    np.testing.assert_array_equal(u.model_factors, f1)
    env.reset(seed=2)
    assert not np.array_equal(u.model_factors, f1)
    assert np.all(np.abs(f1 - 1) <= 0.1)
    assert u.params is TABLE1 and u.task.m_y == TABLE1.m_y
    assert u.plant_params == perturbed(TABLE1, u.model_factors)
    assert u.plant_params.m_y != TABLE1.m_y
    # the start is the nominal trim: the ballast at rest relative to the hull (force mode:
    # its momenta of the plant's ballast mass)
    assert info["measured_state"][7] == pytest.approx(0.0, abs=1e-12)
    nominal = _rollout(20, seed=2, action_mode=mode)
    drawn = _rollout(20, seed=2, action_mode=mode, model_error=0.1)
    np.testing.assert_array_equal(drawn["state"][0][:6], nominal["state"][0][:6])
    assert not np.allclose(drawn["state"][-1], nominal["state"][-1], rtol=1e-9, atol=0)


@pytest.mark.parametrize("name", ["pd", "planned-transition"])
def test_the_glide_baselines_keep_the_nominal_model(name: str) -> None:
    from baselines import make_baseline

    kw = {"path": (20.0, -20.0), "segment_duration": 20.0}
    real = gym.make(GLIDE, **kw, model_error=0.3)
    ideal = gym.make(GLIDE, **kw)
    real.reset(seed=3)
    obs, _ = ideal.reset(seed=3)
    assert real.unwrapped.plant_params != real.unwrapped.params
    p_real, p_ideal = make_baseline(name, real), make_baseline(name, ideal)
    assert p_real.params is TABLE1 and p_real.params == p_ideal.params
    state_r = state_i = None
    for _ in range(30):
        a_r, state_r = p_real.predict(obs, state_r)
        a_i, state_i = p_ideal.predict(obs, state_i)
        np.testing.assert_array_equal(a_r, a_i)
        obs, *_ = ideal.step(a_i)


def test_ranges_draw_per_episode() -> None:
    env = gym.make(GLIDE, sensor_delay_range=(0.0, 1.0), actuator_delay_range=(0.0, 1.0),
                   sensor_noise=(0.01,) * N_CH, sensor_noise_range=(0.5, 2.0),
                   actuator_time_constant=(0.5, 0.5, 0.5), actuator_time_constant_range=(0.5, 2),
                   model_error_range=(0.0, 0.3))
    rows, factors = [], []
    for seed in range(4):
        env.reset(seed=seed)
        rows.append(env.unwrapped._plant_row.copy())
        factors.append(env.unwrapped.model_factors.copy())
    env.reset(seed=0)
    np.testing.assert_array_equal(env.unwrapped._plant_row, rows[0])
    np.testing.assert_array_equal(env.unwrapped.model_factors, factors[0])
    assert len({r.tobytes() for r in rows}) == 4
    assert len({f.tobytes() for f in factors}) == 4


def test_vectors_of_the_wrong_length_are_refused_naming_the_field() -> None:
    with pytest.raises(ValueError, match="sensor_noise"):
        gym.make(GLIDE, sensor_noise=(0.1,) * 12)
    with pytest.raises(ValueError, match="actuator_time_constant"):
        gym.make(GLIDE, actuator_time_constant=(0.1, 0.1))


@pytest.mark.parametrize("preset", [GLIDE_REALISTIC, GLIDE_REALISTIC_FORCE])
def test_the_realistic_preset_passes_the_env_checker(preset: dict) -> None:
    env = gym.make(GLIDE, **preset)
    check_env(env.unwrapped, skip_render_check=True)
    r = _rollout(40, amplitude=0.005, **preset)
    assert len(r["reward"]) >= 10 and np.all(np.isfinite(r["obs"]))
    ideal = _rollout(len(r["reward"]), amplitude=0.005,
                     action_mode=preset.get("action_mode", "acceleration"))
    assert not np.array_equal(r["measured"], ideal["measured"])


@pytest.mark.parametrize("name", ["mpc", "linear-mpc"])
def test_the_glide_mpc_designs_from_the_nominal_model(name: str) -> None:
    pytest.importorskip("casadi")
    from baselines import make_baseline

    env = gym.make(GLIDE, model_error=0.3)
    env.reset(seed=3)
    policy = make_baseline(name, env)
    assert env.unwrapped.plant_params != TABLE1
    assert policy.params is TABLE1


def test_the_estimator_on_the_env_sensors_is_exact_without_noise_and_filters_noise() -> None:
    check_the_estimator_on_the_env_sensors(
        GLIDE, "pd", ("theta", "q", "u", "w", "r_y1", "rdot_y1", "m_q", "mdot_q"),
        GLIDE_CHANNELS, GLIDE_REALISTIC["sensor_noise"])
