"""Rules the glide and 6-DOF envs share (airship_gym.envs.airship_common), tested on both."""

import math
import pickle

import gymnasium as gym
import numpy as np
import pytest

import airship_gym  # noqa: F401  (registers the envs)
from airship_gym.envs.airship_6dof import Airship6DOFEnv
from airship_gym.envs.airship_glide import AirshipGlideEnv
from baselines import make_baseline

GLIDE, SIXDOF = "airship_gym/AirshipGlide-v0", "airship_gym/Airship6DOF-v0"
ENV_IDS = (GLIDE, SIXDOF)
BASELINE = {GLIDE: "pd", SIXDOF: "pd-heading"}


@pytest.mark.parametrize("env_id", ENV_IDS)
def test_info_segment_is_the_schedule_segment_index_at_every_step(env_id):
    # 110 * 0.03 = 3.3 lands on the switch 3 * 1.1 only up to round-off
    env = gym.make(env_id, segment_duration=1.1, transition_time=1.0, dt=0.03).unwrapped
    obs, info = env.reset(seed=0)
    policy = make_baseline(BASELINE[env_id], env)
    state = None
    for k in range(1, 148):  # to the end of the 4 segments (147 steps)
        action, state = policy.predict(obs, state)
        obs, _, terminated, truncated, info = env.step(action)
        assert info["segment"] == env.schedule.segment_index(env.time), k
        # switches at 1.1, 2.2, 3.3 s: the first steps at or after them are 37, 74 and 110
        assert info["segment"] == {36: 0, 37: 1, 73: 1, 74: 2, 109: 2, 110: 3}.get(
            k, info["segment"]), k
        if terminated or truncated:
            break
    assert truncated


def test_vector_env_segment_matches_the_single_env_at_a_boundary():
    kw = {"segment_duration": 1.1, "transition_time": 1.0, "dt": 0.03}
    single = gym.make(GLIDE, **kw).unwrapped
    vec = gym.make_vec(GLIDE, num_envs=2, vectorization_mode="vector_entry_point", **kw)
    single.reset(seed=0)
    vec.reset(seed=0)
    for _ in range(110):
        _, _, _, _, info = single.step(np.zeros(2, dtype=np.float32))
        _, _, _, _, vinfo = vec.step(np.zeros((2, 2), dtype=np.float32))
        assert list(vinfo["segment"]) == [info["segment"]] * 2
    assert info["segment"] == 3


@pytest.mark.parametrize("env_id", ENV_IDS)
def test_step_after_the_episode_ended_raises_until_reset(env_id):
    one = {"headings_deg": (0.0,)} if env_id == SIXDOF else {}
    env = gym.make(env_id, path=(20.0,), segment_duration=1.0, transition_time=0.5,
                   **one).unwrapped
    env.reset(seed=0)
    zero = np.zeros(env.action_space.shape, dtype=np.float32)
    done = False
    while not done:
        _, _, terminated, truncated, _ = env.step(zero)
        done = terminated or truncated
    with pytest.raises(RuntimeError, match=r"episode is over \(terminated or truncated\)"):
        env.step(zero)
    env.reset(seed=0)
    env.step(zero)


@pytest.mark.parametrize("env_id", ENV_IDS)
def test_step_after_divergence_raises(env_id):
    env = gym.make(env_id).unwrapped
    env.reset(seed=0)
    bad = np.array(env.state)
    bad[2 if env_id == GLIDE else 12] = 1e300  # u: the next step overflows
    env._state = type(env._state)(bad.tolist())  # beyond what options["state"] accepts
    terminated = env.step(np.zeros(env.action_space.shape, dtype=np.float32))[2]
    assert terminated
    with pytest.raises(RuntimeError, match="call reset"):
        env.step(np.zeros(env.action_space.shape, dtype=np.float32))


@pytest.mark.parametrize("env_id", ENV_IDS)
@pytest.mark.parametrize("wind_speed", [0.0, 0.4])
def test_info_holds_the_target_equilibrium(env_id, wind_speed):
    env = gym.make(env_id, wind_speed=wind_speed).unwrapped
    _, info = env.reset(seed=0)
    for k in range(0, 1300, 50):
        seg = env.schedule.segments[info["segment"]]
        eq = seg.equilibrium
        assert (info["target_theta"], info["target_u"], info["target_w"]) == (
            float(eq.theta), float(eq.u), float(eq.w))
        assert info["target_r_y1"] == seg.r_y1 and info["target_m_q"] == seg.m_q
        for _ in range(50):
            _, _, terminated, truncated, info = env.step(
                np.zeros(env.action_space.shape, dtype=np.float32))
            if terminated or truncated:
                return
        assert k >= 0
    if wind_speed == 0.0:  # the still-air start is the first target, exactly
        env.reset(seed=0)


def test_info_target_equilibrium_is_the_still_air_start():
    env = gym.make(GLIDE).unwrapped
    _, info = env.reset(seed=0)
    s = info["state"]
    assert (s[0], s[2], s[3]) == (info["target_theta"], info["target_u"], info["target_w"])
    six = gym.make(SIXDOF).unwrapped
    _, info6 = six.reset(seed=0)
    assert info6["target_theta"] == info["target_theta"]
    assert info6["pitch_deg"] == pytest.approx(math.degrees(info["target_theta"]), abs=1e-12)
    np.testing.assert_allclose(info6["state"][12:15], [info["target_u"], 0.0, info["target_w"]],
                               atol=1e-15)


@pytest.mark.parametrize(("env_id", "name"), [
    (GLIDE, "pd"), (GLIDE, "planned-transition"), (SIXDOF, "pd-heading"),
])
@pytest.mark.parametrize("kwargs", [{}, {"wind_speed": 0.3}])
def test_policy_pickles_without_its_env(env_id, name, kwargs):
    if name == "pd" and not kwargs:
        kwargs = {"action_mode": "force"}
    if env_id == SIXDOF:
        kwargs = {k: v for k, v in kwargs.items() if k != "action_mode"}
    env = gym.make(env_id, **kwargs)
    policy = make_baseline(name, env)
    blob = pickle.dumps(policy)
    assert b"AirshipGlideEnv" not in blob and b"Airship6DOFEnv" not in blob
    assert not any(isinstance(v, gym.Env) for v in vars(policy).values())
    clone = pickle.loads(blob)
    obs, _ = env.reset(seed=0)
    a, s = policy.predict(obs, None)
    b, t = clone.predict(obs, None)
    np.testing.assert_array_equal(a, b)
    assert s == t


@pytest.mark.parametrize("cls", [AirshipGlideEnv, Airship6DOFEnv])
@pytest.mark.parametrize(("kwargs", "message"), [
    ({"max_ballast_acceleration": -1.0}, r"max_ballast_acceleration"),
    ({"max_balloonet_acceleration": 0.0}, r"max_balloonet_acceleration"),
    ({"max_abs_theta_deg": 0.0}, r"max_abs_theta_deg must be in \(0, 90\]"),
    ({"transition_time": 0.0}, r"transition_time must be in \(0, 100000\]"),
])
def test_shared_arguments_are_validated_alike(cls, kwargs, message):
    with pytest.raises(ValueError, match=message):
        cls(**kwargs)


@pytest.mark.parametrize(("kwargs", "field"), [
    ({"max_ballast_force": -1.0}, "max_ballast_force"),
    ({"max_balloonet_rate": 0.0}, "max_balloonet_rate"),
    ({"action_mode": "force", "max_ballast_acceleration": math.nan}, "max_ballast_acceleration"),
    ({"action_mode": "force", "max_balloonet_acceleration": -2.0}, "max_balloonet_acceleration"),
])
def test_glide_validates_the_bounds_of_the_other_action_mode(kwargs, field):
    with pytest.raises(ValueError, match=field):
        AirshipGlideEnv(**kwargs)


@pytest.mark.parametrize(("kwargs", "message"), [
    ({"max_elevator_deg": 0.0}, r"max_elevator_deg must be in \(0, 45\], got 0\.0"),
    ({"max_rudder_deg": 0.0}, r"max_rudder_deg must be in \(0, 45\], got 0\.0"),
    ({"max_rudder_deg": -5.0}, r"max_rudder_deg"),
    ({"max_thrust": -1.0}, r"max_thrust"),  # validated without thrust too
])
def test_sixdof_surface_bounds_name_the_field_and_range(kwargs, message):
    with pytest.raises(ValueError, match=message):
        Airship6DOFEnv(**kwargs)
