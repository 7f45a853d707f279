"""The one evaluator: failures are flagged, windows are honest, applied actions are scored."""

import math

import numpy as np
import pytest

import airship_gym  # noqa: F401
from airship_gym.evaluation import aggregate, evaluate
from baselines import make_baseline

PVTOL = "airship_gym/PVTOLTrack-v0"


class ConstantPolicy:
    def __init__(self, action):
        self.action = np.asarray(action, dtype=np.float32)

    def predict(self, obs, state=None, episode_start=None, deterministic=True):
        return self.action, state


def test_a_lost_aircraft_is_a_failure_even_without_divergence():
    res = evaluate(PVTOL, lambda env: ConstantPolicy([1.0, 1.0]),
                   env_kwargs={"episode_duration": 20.0})
    ep = res["episodes"][0]
    assert ep["failed"] and not ep["diverged"]
    assert ep["end_time"] < 20.0


def test_a_baseline_that_tracks_is_not_a_failure():
    res = evaluate(PVTOL, lambda env: make_baseline("iid-lqr", env),
                   env_kwargs={"episode_duration": 5.0})
    assert not res["episodes"][0]["failed"]
    assert res["episodes"][0]["end_time"] == pytest.approx(5.0)


def test_episode_lost_before_the_window_is_scored_over_all_its_steps():
    res = evaluate(PVTOL, lambda env: ConstantPolicy([1.0, 1.0]),
                   env_kwargs={"episode_duration": 20.0}, window=(15.0, 20.0))
    ep = res["episodes"][0]
    assert ep["end_time"] < 15.0 and ep["rms_tracking_error"] > 0.1  # not NaN, not 0


def test_a_window_no_sample_falls_in_scores_nan():
    res = evaluate(PVTOL, lambda env: make_baseline("iid-lqr", env),
                   env_kwargs={"episode_duration": 2.0}, window=(10.0, 20.0))
    assert math.isnan(res["episodes"][0]["rms_tracking_error"])


def test_bad_window_is_rejected_before_any_rollout():
    def never(env):
        raise AssertionError("policy built before the window was checked")

    with pytest.raises(ValueError, match="T0 < T1"):
        evaluate(PVTOL, never, window=(5.0, 1.0))


def test_effort_metrics_score_the_clipped_action():
    res = evaluate(PVTOL, lambda env: ConstantPolicy([0.0, 3.0]),
                   env_kwargs={"episode_duration": 0.1})
    assert res["episodes"][0]["control_effort"] == pytest.approx(1.0)


def test_aggregate_means_numbers_rates_booleans_and_lists_elementwise():
    out = aggregate([{"seed": 0, "x": 1.0, "ok": True, "seg": [1.0, 3.0]},
                     {"seed": 1, "x": 3.0, "ok": False, "seg": [3.0, 5.0]}])
    assert out == {"episodes": 2, "x": 2.0, "ok": 0.5, "seg": [2.0, 4.0]}


def test_aggregate_leaves_out_an_entry_some_episodes_lack():
    # a cached row of an earlier version has no `fallback_solves`; the new one has
    out = aggregate([{"seed": 0, "x": 1.0}, {"seed": 5, "x": 3.0, "fallback_solves": 1}])
    assert out == {"episodes": 2, "x": 2.0}
    out = aggregate([{"seed": 5, "x": 3.0, "fallback_solves": 1}, {"seed": 0, "x": 1.0}])
    assert out == {"episodes": 2, "x": 2.0}


def test_run_episode_syncs_a_baseline_to_the_episode_input_bounds():
    import gymnasium as gym

    from airship_gym.evaluation import run_episode

    env = gym.make("airship_gym/PVTOLTrack-v0", episode_duration=0.05,
                   bounds_scale_range=(0.05, 0.5))
    policy = make_baseline("iid-lqr", env)
    run_episode(env, policy, seed=3)
    assert policy.step_scales == tuple(env.unwrapped.task[:4]) != (2.0, 3.0, 10.0, 10.0)
