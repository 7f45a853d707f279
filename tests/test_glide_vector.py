"""AirshipGlideVectorEnv: equal to single envs, gymnasium vector semantics, shared rules."""

from __future__ import annotations

import math

import gymnasium as gym
import numpy as np
import pytest
from gymnasium.vector import AutoresetMode
from vector_checks import (
    check_diverged_row,
    check_matches_single_envs,
    check_render_first_or_all,
    check_reset_mask,
    check_threads_match,
    info_checker,
)

import airship_gym  # noqa: F401  (registers the env)
from airship_gym.airship.glide_path import signed_path_deviation
from airship_gym.envs.airship_glide_vector import INFO_KEYS, AirshipGlideVectorEnv
from airship_gym.tasks import glide as task

ENV_ID = "airship_gym/AirshipGlide-v0"
N = 5
# short segments: episodes of 20 s (80 steps); the large actions end some early
SHORT = {"segment_duration": 5.0, "transition_time": 2.0}
CONDITIONS = [
    {},
    {"action_mode": "force", "path": (20.0, -30.0), "substeps": 2},
    {"wind_speed": 0.5, "gust_intensity": [0.0, 0.2, 0.0, 0.1, 0.0]},
    {"gust_intensity": 0.1, "gust_kind": "one-minus-cosine", "action_mode": "force",
     "path": (30.0,)},
    {"path": [(20.0, -20.0), (30.0,), (15.0, -25.0, 25.0), (-20.0, 20.0), (25.0, -15.0)],
     "domain_randomization": {"wind_speed": (0.0, 0.8), "airspeed": (1.8, 2.5),
                              "wind_angle_deg": (-180.0, 180.0)}},
    # the task for learning: action scale (saturated at tighter bounds), reward kernels,
    # random start segments with short episodes (per-env paths: per-config start steps)
    {"action_scale": (8.0, 80.0), "max_balloonet_acceleration": 40.0,
     "reward_angle_tolerance_deg": 1.0, "reward_speed_tolerance": 0.05,
     "start_segment_range": (0, 3), "episode_duration": 12.5, "wind_speed": 0.5},
    {"action_mode": "force", "action_scale": (100.0, 100.0, 5.0),
     "start_segment_range": (1, 1), "start_lead_range": (0.0, 3.0), "episode_duration": 6.0,
     "path": [(20.0, -20.0), (30.0, -30.0), (20.0, -20.0), (25.0, -15.0), (20.0, -30.0)],
     "gust_intensity": [0.0, 0.2, 0.0, 0.1, 0.0], "reward_angle_tolerance_deg": 2.0,
     "reward_trim_weight": 1.0},
    # the realistic plant: sensors, actuators, model error (per-row plants)
    {"sensor_noise": (0.01,) * 14, "sensor_bias": (0.01,) * 14, "sensor_delay": 0.5,
     "sensor_period": 0.5, "actuator_time_constant": (0.3, 0.0, 1.0),
     "actuator_rate_limit": (20.0, 20.0, 100.0), "actuator_delay_range": (0.0, 0.75),
     "model_error": 0.2, "wind_speed": 0.5, "gust_intensity": [0.0, 0.2, 0.0, 0.0, 0.1]},
    {"action_mode": "force", "sensor_noise": (0.01,) * 14, "actuator_delay": 0.25,
     "actuator_time_constant": (0.3, 0.3, 1.0), "model_error_range": (0.0, 0.2),
     "start_segment_range": (0, 2), "episode_duration": 8.0},
]
STEPS = 2 * 80 + 7


def _actions(steps: int, k: int) -> np.ndarray:
    rng = np.random.default_rng(5)
    return rng.uniform(-1.0, 1.0, (steps, N, k)).astype(np.float32) * rng.uniform(
        0.0, 1.0, (steps, N, 1)).astype(np.float32) ** 3


_check_info = info_checker(INFO_KEYS)


@pytest.mark.parametrize("mode", [AutoresetMode.NEXT_STEP, AutoresetMode.SAME_STEP])
@pytest.mark.parametrize("kwargs", CONDITIONS)
def test_vector_env_matches_single_envs(kwargs: dict, mode: AutoresetMode) -> None:
    """The same task step (tasks.glide.step_row) looped over rows: the single envs' bits,
    gusts included."""
    ends, early = check_matches_single_envs(
        ENV_ID, AirshipGlideVectorEnv, N, {**SHORT, **kwargs}, mode,
        lambda k: _actions(STEPS, k), _check_info)
    assert ends >= N and early > 0  # autoresets happened, some after an early termination


def test_path_deviation_of_the_task_is_the_schedules() -> None:
    env = gym.make(ENV_ID, path=(20.0, -20.0, 30.0), wind_speed=0.5).unwrapped
    legs = np.array([env.schedule.legs])
    rng = np.random.default_rng(0)
    verts = env.schedule.path_vertices
    pts = np.concatenate([rng.uniform(-50, 700, (300, 2)) - np.array([0, 100]), verts])
    got = [task.path_deviation_row(b1, b3, legs, 0) for b1, b3 in pts]
    want = [signed_path_deviation(b1, b3, env.schedule.legs) for b1, b3 in pts]
    assert got == want


def test_reset_seeds_and_metadata_and_spaces() -> None:
    kw = {"gust_intensity": 0.2, **SHORT}
    a, b = AirshipGlideVectorEnv(3, **kw), AirshipGlideVectorEnv(3, **kw)
    obs_a, _ = a.reset(seed=3)
    obs_b, _ = b.reset(seed=[3, 4, 5])
    np.testing.assert_array_equal(obs_a, obs_b)
    single, _ = gym.make(ENV_ID, **a.env_kwargs(1)).reset(seed=4)
    np.testing.assert_allclose(obs_a[1], single, rtol=1e-6, atol=1e-6)
    assert a.metadata["autoreset_mode"] == AutoresetMode.NEXT_STEP
    assert a.single_observation_space == gym.make(ENV_ID).observation_space
    obs, reward, *_ , info = a.step(a.action_space.sample())
    assert a.observation_space.contains(obs) and reward.shape == (3,)
    assert info["state"].shape == (3, 12) and info["control"].shape == (3, 2)
    assert info["_state"].all()
    r = AirshipGlideVectorEnv(4, domain_randomization={"wind_speed": (0.0, 1.0)})
    assert len({r.env_kwargs(i)["wind_speed"] for i in range(4)}) == 4


def test_reset_mask_and_state_option() -> None:
    vec = AirshipGlideVectorEnv(3, autoreset_mode="disabled", path=(20.0,),
                                segment_duration=1.0, transition_time=0.5)
    obs, info = check_reset_mask(vec, 4)
    assert obs[0, 16] == 0.0 and info["time"][1] == 0.0
    x = vec.sub_env(0).start_state()
    x2 = np.array(x)
    x2[0] += 0.1
    _, info = vec.reset(options={"state": x2})
    np.testing.assert_array_equal(info["state"], np.broadcast_to(x2, (3, len(x))))


def test_divergence_terminates_like_the_single_env() -> None:
    check_diverged_row(AirshipGlideVectorEnv(2), gym.make(ENV_ID).unwrapped, 2)


def test_baseline_acts_on_the_batched_observations() -> None:
    from baselines import make_baseline

    vec = AirshipGlideVectorEnv(2, path=(20.0, -20.0), segment_duration=20.0)
    single = gym.make(ENV_ID, **vec.env_kwargs(1))
    policy = make_baseline("pd", vec.sub_env(1))
    obs, _ = vec.reset(seed=0)
    obs1, _ = single.reset(seed=1)
    state = state1 = None
    for _ in range(100):
        action, state = policy.predict(obs, state)
        action1, state1 = policy.predict(obs1, state1)
        np.testing.assert_allclose(action[1], action1, rtol=1e-5, atol=1e-6)
        obs, reward, term, _trunc, _ = vec.step(action)
        obs1, reward1, *_ = single.step(action1)
        assert reward[1] == pytest.approx(reward1, rel=1e-6, abs=1e-9)
    assert not term.any()


def test_render_returns_first_or_all_frames() -> None:
    check_render_first_or_all(lambda n, **kw: AirshipGlideVectorEnv(n, **SHORT, **kw))


@pytest.mark.parametrize(
    "kwargs",
    [{"airspeed": [2.0, 2.1]}, {"domain_randomization": {"dt": (0.1, 0.2)}},
     {"domain_randomization": {"wind_speed": (0.5, 0.1)}}, {"autoreset_mode": "later"},
     {"path": [(20.0,), (5.0,), (20.0,)]}],
)
def test_bad_vector_options_raise_naming_the_option(kwargs: dict) -> None:
    with pytest.raises(ValueError, match=r"airspeed|dt|wind_speed|autoreset_mode|path"):
        AirshipGlideVectorEnv(3, **kwargs)


def test_math_and_numpy_degrees_agree() -> None:
    x = np.random.default_rng(0).normal(0.0, 2.0, 1000)
    assert np.array_equal(np.degrees(x), [math.degrees(v) for v in x])


@pytest.mark.parametrize("mode", [AutoresetMode.NEXT_STEP, AutoresetMode.SAME_STEP])
def test_two_threads_step_the_same_bits_as_one_and_as_the_single_envs(mode):
    kwargs = {**SHORT, **CONDITIONS[6]}  # force mode, gusts, random starts, early ends
    ends = check_threads_match(ENV_ID, N, kwargs, _actions(STEPS, 3), mode, _check_info)
    assert ends >= N
