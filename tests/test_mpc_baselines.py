"""The MPC baselines (baselines/pvtol_mpc.py, baselines/glide_mpc.py): short episodes,
constraints on every applied input, warm start, unserviceable configurations, reported
solver failures; the evaluator's diagnostics hook and the per-episode comparison cache."""

from __future__ import annotations

import math

import gymnasium as gym
import numpy as np
import pytest

pytest.importorskip("casadi")

from airship_gym import comparison
from airship_gym.evaluation import episode_metrics, run_episode
from airship_gym.suites import GLIDE_ACTUATOR_LIMITS, PVTOL_ACTUATOR_LIMITS, Condition
from baselines import baseline_names, make_baseline

PVTOL = "airship_gym/PVTOLTrack-v0"
GLIDE = "airship_gym/AirshipGlide-v0"
SHORT_GLIDE = {"path": (20.0, -20.0), "segment_duration": 5.0, "transition_time": 2.0}
FAST_GLIDE = {"horizon": 8.0}


def applied_inputs(env: gym.Env, record) -> np.ndarray:
    return np.array([info["control"] for info in record.infos], dtype=float)


def play(env_id: str, name: str, env_kwargs: dict, options: dict | None = None):
    env = gym.make(env_id, **env_kwargs)
    policy = make_baseline(name, env, **(options or {}))
    record = run_episode(env, policy, seed=0)
    return env, policy, record, episode_metrics(env, record)


def test_mpc_baselines_are_registered_for_both_envs():
    for env_id in (PVTOL, GLIDE):
        assert {"mpc", "linear-mpc"} <= set(baseline_names(env_id))


@pytest.mark.parametrize("name", ["mpc", "linear-mpc"])
def test_pvtol_mpc_keeps_every_input_in_the_bounds_and_the_roll_limit(name):
    env, policy, record, m = play(PVTOL, name, {"episode_duration": 1.0, **PVTOL_ACTUATOR_LIMITS})
    u = applied_inputs(env, record)
    (lo1, hi1), (lo2, hi2) = PVTOL_ACTUATOR_LIMITS["u1_bounds"], PVTOL_ACTUATOR_LIMITS["u2_bounds"]
    assert np.all((u[:, 0] >= lo1 - 1e-9) & (u[:, 0] <= hi1 + 1e-9))
    assert np.all((u[:, 1] >= lo2 - 1e-9) & (u[:, 1] <= hi2 + 1e-9))
    assert m["solves"] == len(record.actions) == 100 and m["solver_failures"] == 0
    assert not m["failed"] and m["max_abs_phi"] <= policy.roll_limit
    assert m["solve_ms_median"] > 0 and m["solve_ms_p99"] >= m["solve_ms_median"]
    assert m["warm_started_solves"] == m["solves"] - 1  # every solve after the first


def test_pvtol_mpc_reduces_the_initial_error():
    _, _, record, _ = play(PVTOL, "mpc", {"episode_duration": 2.0})
    e0 = np.hypot(*record.infos[0]["tracking_error"])
    assert np.hypot(*record.infos[-1]["tracking_error"]) < 0.75 * e0


def test_warm_start_saves_iterations():
    kwargs = {"episode_duration": 0.5}
    _, _, _, warm = play(PVTOL, "mpc", kwargs)
    _, _, _, cold = play(PVTOL, "mpc", kwargs, {"warm_start": False})
    assert warm["warm_started_solves"] == 49 and cold["warm_started_solves"] == 0
    assert warm["solver_iterations_mean"] < cold["solver_iterations_mean"]


def test_an_infeasible_start_is_a_reported_failure():
    # rolling at 2 rad/s toward the limit with |u2| <= 0.4: no input keeps |phi| in bounds
    env = gym.make(PVTOL, episode_duration=0.03, **PVTOL_ACTUATOR_LIMITS)
    policy = make_baseline("mpc", env, max_iterations=5, horizon=0.5)
    obs, _ = env.reset(seed=0, options={"initial_state": (1.5, 0.0, -0.5, 0.2, 1.2, 2.0)})
    state, steps = None, 0
    while True:
        action, state = policy.predict(obs, state)
        obs, _, terminated, truncated, _ = env.step(action)
        steps += 1
        if terminated or truncated:
            break
    report = policy.episode_diagnostics(state)
    assert report["policy_failed"] and report["solver_failures"] >= 1
    assert report["first_failed_solve"] == 0
    # IPOPT's fallback was tried and failed too: nothing hides the failure
    assert report["fallback_solves"] == report["solver_failures"]


def test_a_failed_sqp_solve_is_resolved_by_the_ipopt_fallback():
    # one SQP iteration cannot solve the cold start (4-6 needed): IPOPT re-solves it
    _, _, _, report = play(PVTOL, "mpc", {"episode_duration": 0.03}, {"max_iterations": 1})
    assert report["fallback_solves"] >= 1
    assert report["solver_failures"] == 0 and not report["policy_failed"]
    assert "Maximum_Iterations_Exceeded->ipopt_Solve_Succeeded" in report["solver_status"]
    # without the fallback the failure stands
    _, _, _, report = play(PVTOL, "mpc", {"episode_duration": 0.03},
                           {"max_iterations": 1, "fallback": False})
    assert report["fallback_solves"] == 0 and report["solver_failures"] >= 1
    assert report["policy_failed"] and report["failed"]


def test_evaluator_counts_a_reported_policy_failure():
    class Reporting:
        def predict(self, obs, state=None, episode_start=None, deterministic=True):
            return np.zeros(2, dtype=np.float32), (state or 0) + 1

        def episode_diagnostics(self, state):
            return {"policy_failed": True, "solves": state, "solver_status": "x:1"}

    env = gym.make(PVTOL, episode_duration=0.05)
    record = run_episode(env, Reporting(), seed=0)
    m = episode_metrics(env, record)
    assert m["failed"] and m["solves"] == 5 and not record.terminated


@pytest.mark.parametrize("bad", [
    {"horizon": 0.005}, {"horizon": 1.0, "prediction_step": 2.0},
    {"weights": {"position": -1.0}}, {"weights": {"position": 0.0}},
    {"weights": {"input": (0.0, 0.0), "input_rate": (0.0, 1.0)}}, {"weights": {"speed": 1.0}},
    {"solver": "simplex"},
])
def test_unserviceable_pvtol_configurations_are_clear_errors(bad):
    env = gym.make(PVTOL, episode_duration=1.0)
    with pytest.raises(ValueError):
        make_baseline("mpc", env, **bad)


@pytest.mark.parametrize("bad", [{"horizon": 0.1}, {"weights": {"glide_angle": 0.0}},
                                 {"weights": {"input": -1.0}}, {"margin": 0.7}])
def test_unserviceable_glide_configurations_are_clear_errors(bad):
    env = gym.make(GLIDE, **SHORT_GLIDE)
    with pytest.raises(ValueError):
        make_baseline("mpc", env, **bad)


@pytest.mark.parametrize("name", ["mpc", "linear-mpc"])
def test_glide_mpc_keeps_the_inputs_and_the_envelope(name):
    env, _, record, m = play(GLIDE, name, {**SHORT_GLIDE, **GLIDE_ACTUATOR_LIMITS},
                                  FAST_GLIDE)
    u = applied_inputs(env, record)
    bounds = np.array([GLIDE_ACTUATOR_LIMITS["max_ballast_acceleration"],
                       GLIDE_ACTUATOR_LIMITS["max_balloonet_acceleration"]])
    assert np.all(np.abs(u) <= bounds + 1e-12)
    assert not m["failed"] and m["solver_failures"] == 0 and m["solves"] == 40
    states = np.array([info["state"] for info in record.infos])
    assert np.all(np.abs(states[:, 0]) <= math.radians(60.0))
    assert np.all(np.abs(states[:, 4]) <= 3.0)
    assert m["warm_started_solves"] == 39


def test_glide_mpc_moves_toward_the_next_segment():
    _, _, record, _ = play(GLIDE, "mpc", SHORT_GLIDE, FAST_GLIDE)
    # the ballast moves from the first trim (r_y1 < 0) toward the second's (> 0)
    r = [info["state"][4] for info in record.infos]
    assert r[0] < 0 and r[-1] > r[0] + 0.05


def test_missing_casadi_is_a_clear_error(monkeypatch):
    import importlib.util
    import sys

    from baselines import mpc_common

    monkeypatch.setitem(sys.modules, "casadi", None)
    with pytest.raises(ImportError, match="mpc"):
        mpc_common.casadi()
    real = importlib.util.find_spec
    monkeypatch.setattr(importlib.util, "find_spec",
                        lambda n, *a: None if n == "casadi" else real(n, *a))
    assert "mpc" not in baseline_names(PVTOL) and "iid-lqr" in baseline_names(PVTOL)


def test_comparison_resumes_within_a_condition(tmp_path, monkeypatch):
    condition = Condition("short", {"episode_duration": 0.05}, seeds=(0, 1, 2))
    spec = comparison.PolicySpec.baseline("iid-lqr")
    played: list[int] = []
    real = comparison.run_episode

    def counting(env, policy, seed, deterministic=True):
        played.append(seed)
        if seed == 2 and len(played) == 3:
            raise KeyboardInterrupt  # the run is cut in its third episode
        return real(env, policy, seed, deterministic)

    monkeypatch.setattr(comparison, "run_episode", counting)
    with pytest.raises(KeyboardInterrupt):
        comparison.compare(PVTOL, [spec], [condition], progress=False, cache_dir=tmp_path)
    result = comparison.compare(PVTOL, [spec], [condition], progress=False, cache_dir=tmp_path)
    assert played == [0, 1, 2, 2]  # the rerun plays only the unfinished seed
    assert [r["seed"] for r in result["episodes"]] == [0, 1, 2]


# every option checked at construction by the validation rules: (options, text of the error)
BAD_OPTIONS = [
    ({"max_iterations": -5}, "max_iterations must be an integer in [1, 100]"),
    ({"max_iterations": 0}, "max_iterations"),
    ({"max_iterations": 2.5}, "max_iterations"),
    ({"max_iterations": 101}, "max_iterations"),
    ({"max_iterations": True}, "max_iterations"),
    ({"horizon": True}, "horizon"),
    ({"horizon": "8"}, "horizon"),
    ({"horizon": math.inf}, "horizon"),
    ({"prediction_step": math.nan}, "prediction_step"),
    ({"warm_start": "no"}, "warm_start must be True or False"),
    ({"fallback": 1}, "fallback"),
    ({"solver": 3}, "solver must be one of"),
    ({"codegen": "yes"}, "codegen"),
    ({"weights": [1.0]}, "weights must be a dict"),
    ({"weights": {"input": "1"}}, "weights['input']"),
    ({"weights": {"input": True}}, "weights['input']"),
    ({"weights": {"terminal": (1.0, 2.0)}}, "weights['terminal'] must be one number or 1"),
]
PVTOL_BAD = [
    ({"roll_margin": -1.0}, "roll_margin must be in [0,"),
    ({"roll_margin": 5.0}, "roll_margin"),
    ({"weights": {"input": (1.0,)}}, "weights['input'] must be one number or 2 numbers"),
    ({"weights": {"input_rate": (1.0, 1.0, 1.0)}}, "weights['input_rate']"),
    ({"horizon": 2000.0, "prediction_step": 0.01}, "at most 100 prediction intervals"),
    ({"horizon": 1e7, "prediction_step": 0.01}, "at most 100 prediction intervals"),
]
GLIDE_BAD = [
    ({"margin": -0.1}, "margin must be in [0, 0.5)"),
    ({"preview": "yes"}, "preview"),
    ({"substeps": 0}, "substeps"),
    ({"substeps": 2.0}, "substeps"),
    ({"substeps": 20}, "horizon / prediction_step * substeps must be at most 100"),
    ({"weights": {"airspeed": (1.0, 2.0)}}, "weights['airspeed']"),
    ({"horizon": 1e7}, "at most 100 prediction intervals"),
]
ENV_KWARGS = {PVTOL: {"episode_duration": 1.0}, GLIDE: SHORT_GLIDE}


@pytest.mark.parametrize("name", ["mpc", "linear-mpc"])
@pytest.mark.parametrize(("env_id", "bad", "message"),
                         [(e, b, m) for e in (PVTOL, GLIDE) for b, m in BAD_OPTIONS]
                         + [(PVTOL, b, m) for b, m in PVTOL_BAD]
                         + [(GLIDE, b, m) for b, m in GLIDE_BAD])
def test_every_mpc_option_is_checked_at_construction(name, env_id, bad, message):
    env = gym.make(env_id, **ENV_KWARGS[env_id])
    with pytest.raises(ValueError) as info:
        make_baseline(name, env, **bad)
    assert message in str(info.value)


@pytest.mark.parametrize("name", ["mpc", "linear-mpc"])
@pytest.mark.parametrize(("env_id", "options"), [
    (PVTOL, {"horizon": np.float32(2.0), "prediction_step": np.float64(0.05),
             "max_iterations": np.int64(10), "roll_margin": np.float32(0.1),
             "warm_start": np.bool_(True), "weights": {"input": np.array([1.0, 2.0])}}),
    (PVTOL, {"horizon": 5.0, "prediction_step": 0.05}),  # the largest: 100 intervals
    (GLIDE, {"horizon": np.float32(8.0), "max_iterations": np.int32(100),
             "margin": np.float64(0.1), "substeps": np.int64(2),
             "weights": {"airspeed": np.float32(2.0)}}),
])
def test_numpy_scalars_are_numbers_for_the_mpc_options(name, env_id, options):
    policy = make_baseline(name, gym.make(env_id, **ENV_KWARGS[env_id]), **options)
    assert policy.intervals == round(float(options["horizon"]) / float(
        options.get("prediction_step", 0.05 if env_id == PVTOL else 1.0)))


def test_linear_mpc_refuses_code_generation():
    with pytest.raises(ValueError, match="codegen"):
        make_baseline("linear-mpc", gym.make(PVTOL, episode_duration=1.0), codegen=True)


@pytest.mark.slow  # compiles the transcription with the system C compiler (~1 min)
def test_the_compiled_mpc_flies_as_the_interpreted_one():
    _, _, plain, _ = play(PVTOL, "mpc", {"episode_duration": 0.1})
    _, _, compiled, _ = play(PVTOL, "mpc", {"episode_duration": 0.1}, {"codegen": True})
    np.testing.assert_allclose(applied_inputs(None, compiled), applied_inputs(None, plain),
                               rtol=1e-8, atol=1e-10)
