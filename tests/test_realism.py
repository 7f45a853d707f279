"""Realistic plants (airship_gym.realism): sensor noise, bias, delay and rate; actuator lag,
rate limit and delay; model error. Every env takes the same arguments; these tests check
the rules on each env through its info (true and measured state, commanded and applied
control)."""

from __future__ import annotations

import math
from typing import Any

import gymnasium as gym
import numpy as np
import pytest
from realism_checks import realistic_rollout

import airship_gym  # noqa: F401  (registers the envs)
from airship_gym.realism.arguments import REALISM_NAMES, realism_arguments

PVTOL = "airship_gym/PVTOLTrack-v0"


def _rollout(env_id: str, steps: int, seed: int = 4, action_seed: int = 1,
             **kwargs: Any) -> dict[str, np.ndarray]:
    return realistic_rollout(env_id, steps, seed, action_seed, 0.2, **kwargs)


def test_every_env_declares_the_same_realistic_arguments() -> None:
    for env_id in (PVTOL,):
        table = gym.make(env_id).unwrapped.ARGUMENTS
        assert set(REALISM_NAMES) <= set(table.names), env_id
    assert len(REALISM_NAMES) == len(realism_arguments(("a", "b"), ("u",), "p"))


def test_default_plant_measures_the_true_state_and_applies_the_command() -> None:
    r = _rollout(PVTOL, 50)
    np.testing.assert_array_equal(r["measured"], r["state"])
    np.testing.assert_array_equal(r["applied"], r["control"])


def test_sensor_noise_leaves_the_true_trajectory_and_adds_the_declared_noise() -> None:
    std = np.array([0.01, 0.02, 0.01, 0.02, 0.005, 0.01])
    errors = []
    for seed in range(8):
        clean = _rollout(PVTOL, 400, seed=seed)
        noisy = _rollout(PVTOL, 400, seed=seed, sensor_noise=tuple(std))
        np.testing.assert_array_equal(noisy["state"], clean["state"])
        np.testing.assert_array_equal(noisy["reward"], clean["reward"])
        errors.append(noisy["measured"] - noisy["state"])
    err = np.concatenate(errors)
    n = len(err)
    assert n > 2000
    np.testing.assert_allclose(err.std(axis=0), std, rtol=4 / math.sqrt(n))
    assert np.all(np.abs(err.mean(axis=0)) < 4 * std / math.sqrt(n))
    # the observation is built from the measurement: e_y is the measured y minus y_d
    e_y = clean["obs"][:, 0] + (noisy["measured"][:, 0] - clean["state"][:, 0])
    np.testing.assert_allclose(noisy["obs"][:, 0], e_y, atol=1e-6)


def test_a_bias_is_constant_over_an_episode_and_drawn_per_seed() -> None:
    a = _rollout(PVTOL, 20, sensor_bias=(0.05,) * 6)
    b = _rollout(PVTOL, 20, seed=5, sensor_bias=(0.05,) * 6)
    bias_a, bias_b = a["measured"] - a["state"], b["measured"] - b["state"]
    np.testing.assert_allclose(bias_a, np.broadcast_to(bias_a[0], bias_a.shape), atol=1e-15)
    assert not np.allclose(bias_a[0], bias_b[0])


@pytest.mark.parametrize("delay_steps", [1, 3])
def test_sensor_delay_shifts_the_measurement_by_its_steps(delay_steps: int) -> None:
    r = _rollout(PVTOL, 40, sensor_delay=0.01 * delay_steps)
    np.testing.assert_array_equal(r["measured"][delay_steps:], r["state"][:-delay_steps])
    np.testing.assert_array_equal(r["measured"][:delay_steps],
                                  np.broadcast_to(r["state"][0], (delay_steps, 6)))


def test_sensor_period_holds_each_sample() -> None:
    r = _rollout(PVTOL, 40, sensor_period=0.04)
    for k in range(41):
        np.testing.assert_array_equal(r["measured"][k], r["state"][4 * (k // 4)])


@pytest.mark.parametrize("delay_steps", [1, 4])
def test_actuator_delay_shifts_the_applied_input_by_its_steps(delay_steps: int) -> None:
    r = _rollout(PVTOL, 40, actuator_delay=0.01 * delay_steps)
    np.testing.assert_array_equal(r["applied"][delay_steps:], r["control"][:-delay_steps])
    np.testing.assert_array_equal(r["applied"][:delay_steps],
                                  np.broadcast_to((1.0, 0.0), (delay_steps, 2)))


def test_an_input_step_through_the_lag_follows_one_minus_exp() -> None:
    tau = (0.05, 0.2)
    env = gym.make(PVTOL, actuator_time_constant=tau)
    env.reset(seed=0)
    t = np.arange(1, 41) * 0.01
    applied = np.array([env.step(np.array([0.1, 0.1], np.float32))[4]["applied_control"]
                        for _ in t])
    command = env.unwrapped.action_to_control(np.array([0.1, 0.1], np.float32))
    trim = np.array([1.0, 0.0])
    # the applied value is the lag output's mean over the plant step [t - dt, t]
    for i in range(2):
        tau_i, dt = tau[i], 0.01
        exact_mean = 1 - tau_i / dt * (np.exp(-(t - dt) / tau_i) - np.exp(-t / tau_i))
        np.testing.assert_allclose((applied[:, i] - trim[i]) / (command[i] - trim[i]),
                                   exact_mean, rtol=1e-12, atol=1e-12)
    # and the dynamics see it: with the lag the climb lags the climb without it
    free = gym.make(PVTOL)
    free.reset(seed=0)
    for _ in t:
        free.step(np.array([0.1, 0.1], np.float32))
    assert env.unwrapped.state[3] < free.unwrapped.state[3]


def test_rate_limit_ramps_the_applied_input() -> None:
    env = gym.make(PVTOL, actuator_rate_limit=(10.0, 1e6))
    env.reset(seed=0)
    applied = [env.step(np.array([1.0, 0.0], np.float32))[4]["applied_control"][0]
               for _ in range(40)]
    # a ramp of 10/s from the trim 1 to the command 4: 0.1 per plant step, mid-point applied
    np.testing.assert_allclose(applied[:29], 1.0 + 0.1 * (np.arange(29) + 0.5), rtol=1e-12)
    assert applied[-1] == 4.0


def test_model_error_is_drawn_from_the_seed_and_keeps_the_nominal_record() -> None:
    env = gym.make(PVTOL, model_error=0.2)
    u = env.unwrapped
    env.reset(seed=1)
    f1 = u.model_factors.copy()
    env.reset(seed=1)
    np.testing.assert_array_equal(u.model_factors, f1)
    env.reset(seed=2)
    assert not np.array_equal(u.model_factors, f1)
    assert np.all(np.abs(f1 - 1) <= 0.2) and u.epsilon == 0.5 and u.task.epsilon == 0.5
    assert u.plant_epsilon == 0.5 * u.model_factors[0]
    r = _rollout(PVTOL, 5, seed=2, model_error=0.2)
    np.testing.assert_allclose(r["applied"], r["control"] * u.model_factors[1:], rtol=1e-15)


def test_ranges_draw_per_episode() -> None:
    env = gym.make(PVTOL, sensor_delay_range=(0.0, 0.1), actuator_delay_range=(0.0, 0.1),
                   sensor_noise=(0.01,) * 6, sensor_noise_range=(0.5, 2.0),
                   actuator_time_constant=(0.05, 0.05), actuator_time_constant_range=(0.5, 2),
                   model_error_range=(0.0, 0.3))
    rows = []
    for seed in range(4):
        env.reset(seed=seed)
        rows.append(env.unwrapped._plant_row.copy())
    env.reset(seed=0)
    np.testing.assert_array_equal(env.unwrapped._plant_row, rows[0])
    assert len({r.tobytes() for r in rows}) == 4


OFF_GRID = [(PVTOL, "sensor_delay", 0.015), (PVTOL, "actuator_delay", 0.005),
            (PVTOL, "sensor_period", 0.025)] + [
    (env_id, name, value) for env_id in ("airship_gym/AirshipGlide-v0",
                                         "airship_gym/Airship6DOF-v0")
    for name, value in (("sensor_delay", 0.1), ("actuator_delay", 0.3), ("sensor_period", 0.6))]


@pytest.mark.parametrize(("env_id", "name", "value"), OFF_GRID)
def test_delays_off_the_plant_grid_are_refused_naming_the_field(env_id: str, name: str,
                                                                value: float) -> None:
    with pytest.raises(ValueError, match=name):
        gym.make(env_id, **{name: value})


def test_airship_parameter_draws_scale_their_groups() -> None:
    from airship_gym.airship.parameters import AirshipParameters
    from airship_gym.airship.uncertain_parameters import UNCERTAIN, perturbed

    p = AirshipParameters()
    assert perturbed(p, np.ones(len(UNCERTAIN))) is p
    f = np.ones(len(UNCERTAIN))
    f[3] = 1.1  # buoyancy, spread 0.1: +1 %
    f[4] = 0.8  # force coefficients: -20 %
    q = perturbed(p, f)
    assert q.m_w == pytest.approx(p.m_w * 1.01) and q.C_X1 == pytest.approx(p.C_X1 * 0.8)
    assert q.m_j == p.m_j and q.C_m1 == p.C_m1


def test_the_realistic_suite_splits_the_preset_and_adds_gusts_to_combined() -> None:
    from airship_gym import suites
    from airship_gym.tasks.pvtol_arguments import REALISTIC

    conditions = {c.name: c for c in suites.suite(PVTOL, "realistic")}
    assert list(conditions) == ["sensor-noise", "delay-lag", "model-error", "combined"]
    assert all(c.seeds == suites.RANDOM_SEEDS for c in conditions.values())
    assert conditions["sensor-noise"].env_kwargs == {
        k: REALISTIC[k] for k in ("sensor_noise", "sensor_bias")}
    assert conditions["model-error"].env_kwargs == {"model_error": REALISTIC["model_error"]}
    assert conditions["combined"].env_kwargs == {**REALISTIC, "gust_intensity": 0.1}
    for c in conditions.values():
        gym.make(PVTOL, **c.env_kwargs)  # every condition is a valid env


def test_baselines_keep_the_nominal_model_under_model_error() -> None:
    from airship_gym.evaluation import run_episode
    from baselines import baseline_names, make_baseline

    env = gym.make(PVTOL, model_error=0.3, episode_duration=0.2)
    for name in baseline_names(PVTOL):
        policy = make_baseline(name, env)
        for seed in (0, 1):
            run_episode(env, policy, seed)
            assert env.unwrapped.plant_epsilon != 0.5
            assert policy.epsilon == 0.5, name


def test_the_estimator_on_the_env_sensors_is_exact_without_noise_and_filters_noise() -> None:
    from baselines import make_baseline

    def run(name: str, **kw: Any) -> tuple[np.ndarray, np.ndarray, list]:
        env = gym.make(PVTOL, episode_duration=20.0, **kw)
        policy = make_baseline(name, env)
        obs, info = env.reset(seed=0)
        state, start, est, raw, actions = None, np.array([True]), [], [], []
        for _ in range(2000):
            a, state = policy.predict(obs, state=state, episode_start=start)
            start = np.array([False])
            if hasattr(state, "filter"):
                est.append(state.filter.estimate[:6] - info["state"])
            raw.append(info["measured_state"] - info["state"])
            actions.append(a)
            obs, _, term, trunc, info = env.step(a)
            assert not term
        assert trunc
        return np.array(est), np.array(raw), actions

    _, _, bare = run("iid-lqr")
    est, _, filtered = run("iid-lqr+ekf")
    np.testing.assert_allclose(np.array(filtered), np.array(bare), atol=1e-4)
    assert np.abs(est).max() < 1e-5
    noise = (1e-3, 1e-2, 1e-3, 1e-2, 5e-3, 2e-3)
    est, raw, _ = run("iid-lqr+ekf", sensor_noise=noise)
    rms_est, rms_raw = np.sqrt((est[200:] ** 2).mean(0)), np.sqrt((raw[200:] ** 2).mean(0))
    assert np.all(rms_est < rms_raw), (rms_est, rms_raw)
    from airship_gym import suites

    sensing = next(c for c in suites.suite(PVTOL, "realistic") if c.name == "sensor-noise")
    est, raw, _ = run("iid-lqr+ekf", **sensing.env_kwargs)  # noise and a bias per episode
    rms_est, rms_raw = np.sqrt((est[200:] ** 2).mean(0)), np.sqrt((raw[200:] ** 2).mean(0))
    assert np.all(rms_est < rms_raw), (rms_est, rms_raw)


def test_the_estimator_compensates_a_declared_sensor_delay() -> None:
    from airship_gym.evaluation import episode_metrics, run_episode
    from baselines import make_baseline

    errors = {}
    for name in ("iid-lqr", "iid-lqr+ekf"):
        env = gym.make(PVTOL, episode_duration=30.0, sensor_delay=0.03)
        rec = run_episode(env, make_baseline(name, env), 0)
        errors[name] = episode_metrics(env, rec, (20.0, 30.0))["rms_tracking_error"]
    assert errors["iid-lqr+ekf"] < 0.1 * errors["iid-lqr"]


@pytest.mark.parametrize(("env_id", "baselines"), [
    (PVTOL, ("iid-lqr", "iid-lqr+ekf")),
    ("airship_gym/AirshipGlide-v0", ("pd", "planned-transition")),
    ("airship_gym/Airship6DOF-v0", ("pd-heading",)),
])
def test_compare_runs_the_realistic_suite(env_id: str, baselines: tuple[str, ...],
                                          tmp_path: Any, monkeypatch: Any) -> None:
    from airship_gym.cli import main

    monkeypatch.setenv("AIRSHIP_GYM_BUDGET_SCALE", "0.01")
    code = main(["compare", "--env", env_id, "--suite", "realistic", "--episodes", "1",
                 "--baselines", *baselines, "--no-progress", "--json", "--no-plots",
                 "--out", str(tmp_path)])
    assert code == 0
    rows = (tmp_path / "episodes.csv").read_text()
    for label in baselines:
        for condition in ("sensor-noise", "delay-lag", "model-error", "combined"):
            assert f"{label},{condition}" in rows or f"{condition},{label}" in rows


def test_check_env_passes_on_the_realistic_plant() -> None:
    from gymnasium.utils.env_checker import check_env
    from stable_baselines3.common.env_checker import check_env as sb3_check_env

    from airship_gym.tasks.pvtol_arguments import REALISTIC

    env = gym.make(PVTOL, **REALISTIC, sensor_delay_range=(0.0, 0.05),
                   sensor_noise_range=(0.5, 1.5))
    check_env(env.unwrapped, skip_render_check=True)
    sb3_check_env(env.unwrapped)


def test_an_mpc_behind_its_estimator_reports_its_solve_times() -> None:
    pytest.importorskip("casadi")
    from airship_gym.evaluation import run_episode
    from baselines import make_baseline

    env = gym.make(PVTOL, episode_duration=0.1, sensor_noise=(1e-3,) * 6)
    record = run_episode(env, make_baseline("mpc+ekf", env), 0)
    assert record.diagnostics, "no solver record"
    assert any("solve" in key for key in record.diagnostics)
