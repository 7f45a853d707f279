"""Airship6DOFVectorEnv: equal to single envs, gymnasium vector semantics, shared rules."""

from __future__ import annotations

import gymnasium as gym
import numpy as np
import pytest
import vector_checks as checks
from gymnasium.vector import AutoresetMode

import airship_gym  # noqa: F401  (registers the env)
from airship_gym.envs.airship_6dof_vector import INFO_KEYS, Airship6DOFVectorEnv

ENV_ID = "airship_gym/Airship6DOF-v0"
N = 5
# short segments: episodes of 20 s (80 steps); the large actions end most early
SHORT = {"segment_duration": 5.0, "transition_time": 2.0}
CONDITIONS = [
    {},
    {
        "ballast_axes": 3,
        "thrust": True,
        "path": (20.0, -30.0),
        "headings_deg": (0.0, 20.0),
        "substeps": 2,
    },
    {"wind_speed": 0.5, "wind_heading_deg": 60.0, "gust_intensity": [0.0, 0.2, 0.0, 0.1, 0.0]},
    {
        "gust_intensity": 0.1,
        "gust_kind": "one-minus-cosine",
        "path": (30.0,),
        "headings_deg": (45.0,),
    },
    {
        "path": [(20.0, -20.0), (30.0,), (15.0, -25.0, 25.0), (-20.0, 20.0), (25.0, -15.0)],
        "headings_deg": [(0.0, 30.0), (10.0,), (0.0, -30.0, 0.0), (90.0, 60.0), (0.0, 0.0)],
        "domain_randomization": {
            "wind_speed": (0.0, 0.8),
            "airspeed": (1.8, 2.5),
            "wind_heading_deg": (-180.0, 180.0),
        },
    },
    {  # a realistic plant: per-sub-env draws, noise, rings and model-error constants
        "sensor_noise": (0.1,) * 23,
        "sensor_bias": (0.05,) * 23,
        "sensor_delay": 0.5,
        "sensor_period": 0.5,
        "actuator_time_constant": (0.2, 0.2, 0.2, 1.0, 0.1, 0.1, 0.2),
        "actuator_rate_limit": (20.0, 20.0, 20.0, 100.0, 1.0, 1.0, 100.0),
        "actuator_delay_range": (0.0, 0.5),
        "model_error": 0.2,
        "gust_intensity": [0.0, 0.2, 0.0, 0.1, 0.0],
    },
    {  # the learning arguments: action scales, a 1 s control period, shaping, short episodes
        "action_scale": (0.2, 2.0, 2.0, 0.35, 0.17),  # the lateral ballast leaves its travel
        "dt": 1.0,
        "substeps": 4,
        "reward_angle_tolerance_deg": 1.0,
        "reward_speed_tolerance": 0.05,
        "reward_trim_weight": 1.0,
        "episode_duration": 30.0,
        "wind_speed": [0.0, 0.5, 0.3, 0.0, 0.2],
    },
]
STEPS = 2 * 80 + 7


def _actions(steps: int, k: int, scale: float = 0.3) -> np.ndarray:
    rng = np.random.default_rng(5)
    return (
        scale
        * rng.uniform(-1.0, 1.0, (steps, N, k)).astype(np.float32)
        * rng.uniform(0.0, 1.0, (steps, N, 1)).astype(np.float32) ** 3
    )


_check_info = checks.info_checker(INFO_KEYS)


@pytest.mark.parametrize("mode", [AutoresetMode.NEXT_STEP, AutoresetMode.SAME_STEP])
@pytest.mark.parametrize("kwargs", CONDITIONS)
def test_vector_env_matches_single_envs(kwargs: dict, mode: AutoresetMode) -> None:
    """The same task step (tasks.sixdof.step_row) looped over rows: the single envs' bits,
    gusts, per-env paths and autoresets included."""
    ends, early = checks.check_matches_single_envs(
        ENV_ID,
        Airship6DOFVectorEnv,
        N,
        {**SHORT, **kwargs},
        mode,
        lambda k: _actions(STEPS, k),
        _check_info,
    )
    assert ends >= N and early > 0  # autoresets happened, some after an early termination


def test_info_types_are_the_single_envs() -> None:
    vec = Airship6DOFVectorEnv(3, ballast_axes=3)
    _, info = vec.reset(seed=0)
    _, _, _, _, info = vec.step(np.zeros((3, 6), np.float32))
    assert set(INFO_KEYS) <= set(info)
    assert info["state"].shape == (3, 26) and info["position"].shape == (3, 3)
    assert info["control"].shape == (3, 6)
    assert info["segment"].dtype == np.int64 and info["diverged"].dtype == np.bool_
    assert info["_state"].all() and not info["diverged"].any()
    np.testing.assert_array_equal(info["position"], info["state"][:, 9:12])


def test_reset_seeds_and_spaces_and_randomization() -> None:
    kw = {"gust_intensity": 0.2, **SHORT}
    vec = Airship6DOFVectorEnv(3, **kw)
    obs, _ = vec.reset(seed=3)
    for i, seed in enumerate((3, 4, 5)):  # sub-env i: seed + i (SyncVectorEnv's rule)
        single = gym.make(ENV_ID, **vec.env_kwargs(i))
        np.testing.assert_array_equal(obs[i], single.reset(seed=seed)[0])
    np.testing.assert_array_equal(Airship6DOFVectorEnv(3, **kw).reset(seed=[3, 4, 5])[0], obs)
    assert vec.single_observation_space == gym.make(ENV_ID).observation_space
    for _ in range(3):
        out = vec.step(vec.action_space.sample())
        assert vec.observation_space.contains(out[0]) and out[1].shape == (3,)
    drawn = Airship6DOFVectorEnv(4, domain_randomization={"wind_heading_deg": (0.0, 90.0)})
    assert len({drawn.env_kwargs(i)["wind_heading_deg"] for i in range(4)}) == 4


def test_reset_mask_and_state_option() -> None:
    vec = Airship6DOFVectorEnv(
        3,
        autoreset_mode="disabled",
        path=(20.0,),
        headings_deg=(0.0,),
        segment_duration=1.0,
        transition_time=0.5,
    )
    obs, info = checks.check_reset_mask(_Padded(vec), 4)
    assert obs[0, 25] == 0.0 and info["time"][1] == 0.0
    x = np.array(vec.sub_env(0).trim_state())
    x[16] += 0.01
    _, info = vec.reset(options={"state": x})
    np.testing.assert_array_equal(info["state"], np.broadcast_to(x, (3, 26)))


class _Padded:
    """``vec`` stepped with the 2-action arrays of :func:`vector_checks.check_reset_mask`
    (zeros in the other entries)."""

    def __init__(self, vec: Airship6DOFVectorEnv) -> None:
        self.vec = vec

    def __getattr__(self, name: str):
        return getattr(self.vec, name)

    def step(self, a: np.ndarray):
        full = np.zeros((len(a), self.vec.single_action_space.shape[0]), np.float32)
        full[:, : a.shape[1]] = a
        return self.vec.step(full)


def test_divergence_terminates_like_the_single_env() -> None:
    checks.check_diverged_row(Airship6DOFVectorEnv(2), gym.make(ENV_ID).unwrapped, 12)


def test_baseline_acts_on_the_batched_observations() -> None:
    from baselines import make_baseline

    vec = Airship6DOFVectorEnv(2, **SHORT)
    single = gym.make(ENV_ID, **vec.env_kwargs(1))
    policy = make_baseline("pd-heading", vec.sub_env(1))
    obs, _ = vec.reset(seed=0)
    obs1, _ = single.reset(seed=1)
    for _ in range(60):
        action = np.array([policy.predict(o, None)[0] for o in obs])
        action1 = policy.predict(obs1, None)[0]
        np.testing.assert_array_equal(action[1], action1)
        obs, reward, term, _trunc, _ = vec.step(action)
        obs1, reward1, *_ = single.step(action1)
        assert reward[1] == reward1
    assert not term.any()


def test_render_returns_first_or_all_frames() -> None:
    checks.check_render_first_or_all(
        lambda n, **kw: _Padded(Airship6DOFVectorEnv(n, **SHORT, **kw))
    )


@pytest.mark.parametrize(
    "kwargs",
    [
        {"airspeed": [2.0, 2.1]},
        {"domain_randomization": {"dt": (0.1, 0.2)}},
        {"domain_randomization": {"wind_speed": (0.5, 0.1)}},
        {"autoreset_mode": "later"},
        {"headings_deg": [(0.0,), (0.0,), (0.0,)]},
    ],
)
def test_bad_vector_options_raise_naming_the_option(kwargs: dict) -> None:
    with pytest.raises(ValueError, match=r"airspeed|dt|wind_speed|autoreset_mode|headings_deg"):
        Airship6DOFVectorEnv(3, **kwargs)


@pytest.mark.parametrize("mode", [AutoresetMode.NEXT_STEP, AutoresetMode.SAME_STEP])
def test_two_threads_step_the_same_bits_as_one_and_as_the_single_envs(mode):
    kwargs = {**SHORT, **CONDITIONS[2]}  # gusts in some sub-envs, early ends
    ends = checks.check_threads_match(ENV_ID, N, kwargs, _actions(STEPS, 5, 1.0), mode, _check_info)
    assert ends >= N
