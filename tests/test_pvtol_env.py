"""Properties of the PVTOLTrack-v0 env: API conformance, determinism, limits, validation."""

from __future__ import annotations

import math
import pickle

import gymnasium as gym
import numpy as np
import pytest
from env_options import option_sets
from hypothesis import HealthCheck, given, settings
from hypothesis import strategies as st
from uncompiled import as_json, uncompiled

import airship_gym  # noqa: F401  (registers the env)
from airship_gym.envs.pvtol_track import PVTOLTrackEnv

ENV_ID = "airship_gym/PVTOLTrack-v0"
OPTION_SETS = option_sets(ENV_ID)

def _rollout(env: gym.Env, seed: int, n: int) -> tuple[list[np.ndarray], list[float]]:
    obs, _ = env.reset(seed=seed)
    rng = np.random.default_rng(123)
    observations, rewards = [obs], []
    for _ in range(n):
        obs, r, term, trunc, _ = env.step(rng.uniform(-0.3, 0.3, 2).astype(np.float32))
        observations.append(obs)
        rewards.append(r)
        if term or trunc:
            break
    return observations, rewards


@pytest.mark.parametrize("kwargs", OPTION_SETS)
def test_same_seed_gives_identical_episodes(kwargs: dict) -> None:
    a = _rollout(gym.make(ENV_ID, **kwargs), seed=7, n=200)
    b = _rollout(gym.make(ENV_ID, **kwargs), seed=7, n=200)
    assert len(a[0]) == len(b[0]) > 1
    assert all(np.array_equal(x, y) for x, y in zip(a[0], b[0], strict=True))
    assert a[1] == b[1]


def test_different_seeds_differ_when_noise_is_on() -> None:
    kwargs = OPTION_SETS[-1]
    a = _rollout(gym.make(ENV_ID, **kwargs), seed=1, n=50)
    b = _rollout(gym.make(ENV_ID, **kwargs), seed=2, n=50)
    assert not np.array_equal(a[0][-1], b[0][-1])


def test_pickle_round_trip_mid_episode_continues_identically() -> None:
    env = PVTOLTrackEnv(gust_intensity=0.05, render_mode="rgb_array")
    env.reset(seed=3)
    for _ in range(50):
        env.step(np.array([0.1, -0.05], dtype=np.float32))
    env.render()  # a cached figure must not break pickling
    clone = pickle.loads(pickle.dumps(env))
    for _ in range(50):
        a = np.array([0.05, 0.02], dtype=np.float32)
        o1, r1, *_ = env.step(a)
        o2, r2, *_ = clone.step(a)
        assert np.array_equal(o1, o2) and r1 == r2


@pytest.mark.parametrize("bad", [np.nan, np.inf, -np.inf])
def test_non_finite_action_raises_naming_the_action(bad: float) -> None:
    env = PVTOLTrackEnv()
    env.reset(seed=0)
    with pytest.raises(ValueError, match="action"):
        env.step(np.array([0.0, bad], dtype=np.float32))


def test_out_of_range_action_is_clipped() -> None:
    env1, env2 = PVTOLTrackEnv(), PVTOLTrackEnv()
    env1.reset(seed=0)
    env2.reset(seed=0)
    o1, r1, _, _, i1 = env1.step(np.array([5.0, -7.0], dtype=np.float32))
    o2, r2, *_ = env2.step(np.array([1.0, -1.0], dtype=np.float32))
    assert np.array_equal(o1, o2) and r1 == r2
    np.testing.assert_array_equal(i1["control"], [env1.u1_bounds[1], env1.u2_bounds[0]])


def test_action_map_puts_trim_at_zero_and_bounds_at_plus_minus_one() -> None:
    env = PVTOLTrackEnv(u1_bounds=(0.0, 4.0), u2_bounds=(-5.0, 20.0))
    a = np.array([[0.0, 0.0], [1.0, 1.0], [-1.0, -1.0], [0.5, -0.5], [3.0, -3.0]])
    u = env.action_to_control(a)
    np.testing.assert_allclose(u, [[1, 0], [4, 20], [0, -5], [2.5, -2.5], [4, -5]])
    np.testing.assert_allclose(env.control_to_action(u[:4]), a[:4], atol=1e-15)
    np.testing.assert_array_equal(env.control_to_action(np.array([100.0, -100.0])), [1, -1])
    env.reset(seed=0)
    _, _, _, _, info = env.step(np.array([0.3, -0.7], dtype=np.float32))
    np.testing.assert_array_equal(
        info["control"], env.action_to_control(np.array([0.3, -0.7], dtype=np.float32))
    )


@pytest.mark.parametrize(
    ("kwargs", "action"),
    [({}, (1.0, 1.0)), ({"max_abs_phi": 0.3}, (0.0, 1.0)), ({"max_position_error": 1.0}, (-1, 0))],
)
def test_loss_terminates_with_penalty_and_finite_observation(kwargs: dict, action) -> None:
    env = PVTOLTrackEnv(**kwargs)
    obs, _ = env.reset(seed=0)
    for _ in range(env.n_steps):
        obs, reward, terminated, truncated, info = env.step(np.array(action, dtype=np.float32))
        assert np.all(np.isfinite(obs)) and env.observation_space.contains(obs)
        if terminated or truncated:
            break
    assert terminated and not truncated
    assert reward < -env.max_position_error * (env.episode_duration - info["time"]) + 1e-9


def test_divergence_sets_info_flag_and_keeps_last_finite_observation() -> None:
    env = PVTOLTrackEnv()
    obs0, _ = env.reset(seed=0)
    env.state = state0 = (1.5, 1e300, -0.5, 0.2, 0.28, 0.0)  # beyond any accepted argument
    obs, reward, terminated, truncated, info = env.step(np.array([0.0, 1.0], dtype=np.float32))
    assert terminated and not truncated and info["diverged"]
    assert np.array_equal(obs, obs0) and env.state == state0
    assert math.isfinite(reward)
    assert all(np.all(np.isfinite(info[k])) for k in ("state", "tracking_error", "reference"))


def test_truncation_exactly_at_episode_duration() -> None:
    env = PVTOLTrackEnv(episode_duration=1.0, dt=0.02)
    env.reset(seed=0)
    steps = 0
    while True:
        _, _, terminated, truncated, info = env.step(np.zeros(2, dtype=np.float32))
        steps += 1
        if terminated or truncated:
            break
    assert truncated and not terminated
    assert steps == 50 and info["time"] == pytest.approx(1.0)


@pytest.mark.parametrize("action", [(0.0, 0.0), (-1.0, 1.0)])  # truncated / terminated
def test_step_after_the_episode_ended_raises_until_reset(action) -> None:
    env = PVTOLTrackEnv(episode_duration=1.0, dt=0.02)
    env.reset(seed=0)
    a = np.array(action, dtype=np.float32)
    while True:
        _, _, terminated, truncated, _ = env.step(a)
        if terminated or truncated:
            break
    with pytest.raises(RuntimeError, match=r"episode is over \(terminated or truncated\)"):
        env.step(a)
    env.reset(seed=0)
    env.step(a)


def test_info_keys_and_physical_values() -> None:
    env = PVTOLTrackEnv()
    obs, info = env.reset(seed=0)
    keys = {"time", "state", "reference", "tracking_error", "control", "measured_state",
            "applied_control", "phi", "diverged", "plant_path"}
    assert set(info) == keys
    np.testing.assert_array_equal(info["state"], (1.5, 0.0, -0.5, 0.2, 0.28, 0.0))
    obs, _, _, _, info = env.step(np.zeros(2, dtype=np.float32))
    assert set(info) == keys
    np.testing.assert_allclose(obs[:2], info["tracking_error"], rtol=1e-6)
    np.testing.assert_allclose(info["state"][[0, 2]] - info["reference"], info["tracking_error"])
    assert info["time"] == env.time == pytest.approx(0.01)
    assert info["phi"] == env.state[4]


BAD_KWARGS = [
    ("epsilon", 0.0), ("epsilon", float("nan")), ("reference", "square"), ("radius", -1.0),
    ("omega", 0.0), ("switch_time", -5.0), ("radius2", 0.0), ("omega2", -0.2),
    ("continuous_phase", "no"), ("initial_state", (1.0, 2.0)),
    ("initial_state", (9.0, 0, 0, 0, 0, 0)), ("initial_state", (1.5, 0, -0.5, 0.2, 2.0, 0)),
    ("initial_state_noise", (0.1,) * 5), ("initial_state_noise", (-0.1,) + (0.0,) * 5),
    ("initial_state_noise", (10.0,) + (0.0,) * 5), ("dt", 0.0), ("dt", 0.007),
    ("substeps", 0), ("substeps", 1.5), ("episode_duration", -1.0),
    ("u1_bounds", (2.0, 4.0)), ("u1_bounds", (4.0, 0.0)), ("u2_bounds", (0.0, 20.0)),
    ("u2_bounds", (-np.inf, 1.0)), ("disturbance_constant", (0.0, np.nan)),
    ("gust_intensity", -0.1), ("gust_time_constant", 0.0), ("max_position_error", 0.0),
    ("max_abs_phi", 0.0), ("max_abs_phi", 4.0), ("render_mode", "ansi"),
]


@pytest.mark.parametrize(("field", "value"), BAD_KWARGS)
def test_every_kwarg_is_validated_naming_the_field(field: str, value) -> None:
    expected = {"initial_state_noise": "initial_state", "dt": "dt|control_period"}.get(field, field)
    with pytest.raises(ValueError, match=expected):
        PVTOLTrackEnv(**{field: value})


def test_reset_option_initial_state_is_used_and_validated() -> None:
    env = PVTOLTrackEnv()
    _, info = env.reset(seed=0, options={"initial_state": (1.0, 0, 0, 0, 0, 0)})
    np.testing.assert_array_equal(info["state"], (1.0, 0, 0, 0, 0, 0))
    with pytest.raises(ValueError, match="initial_state"):
        env.reset(options={"initial_state": (1.0, 0, 0)})


@settings(max_examples=15, deadline=None, suppress_health_check=[HealthCheck.too_slow])
@given(
    epsilon=st.floats(0.05, 2.0),
    reference=st.sampled_from(["circle", "maneuver"]),
    radius=st.floats(0.1, 3.0),
    omega=st.floats(0.01, 2.0),
    switch_time=st.floats(0.0, 1.0),
    gust=st.floats(0.0, 1.0),
    substeps=st.integers(1, 3),
    seed=st.integers(0, 2**31 - 1),
    actions=st.lists(
        st.tuples(st.floats(-3, 3), st.floats(-3, 3)), min_size=1, max_size=150
    ),
)
def test_random_configs_and_actions_never_give_non_finite_observations(
    epsilon, reference, radius, omega, switch_time, gust, substeps, seed, actions
) -> None:
    env = PVTOLTrackEnv(
        epsilon=epsilon, reference=reference, radius=radius, omega=omega,
        switch_time=switch_time, gust_intensity=gust, substeps=substeps,
        initial_state=(radius, 0.0, 0.0, 0.0, 0.0, 0.0),
        initial_state_noise=(0.1, 0.1, 0.1, 0.1, 0.1, 0.1),
    )
    obs, _ = env.reset(seed=seed)
    for a in actions:
        obs, r, terminated, truncated, _ = env.step(np.array(a, dtype=np.float32))
        assert np.all(np.isfinite(obs)) and math.isfinite(r)
        assert env.observation_space.contains(obs)
        if terminated or truncated:
            break


def test_render_returns_rgb_frame() -> None:
    env = PVTOLTrackEnv(reference="maneuver", render_mode="rgb_array")
    env.reset(seed=0)
    for _ in range(20):
        env.step(np.array([0.0, 0.1], dtype=np.float32))
    frame = env.render()
    assert isinstance(frame, np.ndarray) and frame.dtype == np.uint8
    assert frame.ndim == 3 and frame.shape[2] == 3 and frame.shape[0] > 100
    assert frame.std() > 0  # something was drawn
    env.close()


def test_episode_metrics_has_the_shared_keys() -> None:
    env = PVTOLTrackEnv(episode_duration=0.5)
    env.reset(seed=0)
    infos, actions, rewards = [], [], []
    while True:
        a = np.array([0.01, 0.0], dtype=np.float32)
        _, r, terminated, truncated, info = env.step(a)
        infos.append(info)
        actions.append(a)
        rewards.append(r)
        if terminated or truncated:
            break
    m = env.episode_metrics(infos, np.array(actions), np.array(rewards), None)
    assert set(m) == {
        "rms_tracking_error", "max_tracking_error", "rms_error_y", "max_error_y", "rms_error_z",
        "max_error_z", "max_abs_phi", "control_effort", "episode_return", "diverged",
    }
    assert m["episode_return"] == pytest.approx(sum(rewards))
    assert m["diverged"] is False
    assert m["max_tracking_error"] == pytest.approx(
        max(np.hypot(*i["tracking_error"]) for i in infos)
    )


def test_epsilon_range_draws_a_plant_per_episode_from_the_seed():
    env = PVTOLTrackEnv(epsilon_range=(0.3, 0.8))
    drawn = []
    for seed in (0, 1, 0):
        env.reset(seed=seed)
        drawn.append(env.epsilon)
        assert 0.3 <= env.epsilon <= 0.8
    assert drawn[0] == drawn[2] != drawn[1]
    # the dynamics use the drawn plant: same action, same start, different eps -> different y''
    fixed = PVTOLTrackEnv(epsilon=drawn[0])
    fixed.reset(seed=0)
    env.reset(seed=0)
    a = np.array([0.3, 0.5], np.float32)
    np.testing.assert_array_equal(env.step(a)[0], fixed.step(a)[0])


@pytest.mark.parametrize("bad", [(0.0, 0.5), (0.6, 0.5), (0.5,)])
def test_epsilon_range_rejects_bad_bounds(bad):
    with pytest.raises(ValueError, match="epsilon_range"):
        PVTOLTrackEnv(epsilon_range=bad)


def test_bounds_scale_range_draws_input_bounds_per_episode_from_the_seed():
    env = PVTOLTrackEnv(bounds_scale_range=(0.04, 0.5))
    drawn = []
    for seed in (0, 1, 0):
        env.reset(seed=seed)
        t = env.task
        drawn.append((t.u1_low, t.u1_high, t.u2_low, t.u2_high))
        # u1 bounds (-1, 4) shrunk toward 1 by s1 in [0.04, 0.5], u2 (-10, 10) toward 0
        s1 = (t.u1_high - 1.0) / 3.0
        assert 0.04 <= s1 <= 0.5 and t.u1_low == pytest.approx(1.0 - 2.0 * s1)
        assert 0.4 <= t.u2_high <= 5.0 and t.u2_low == -t.u2_high
        # action_scale=None: a = +-1 commands the episode's bounds
        np.testing.assert_allclose(env.action_to_control(np.array([1.0, -1.0])),
                                   [t.u1_high, t.u2_low])
    assert drawn[0] == drawn[2] != drawn[1]
    # the plant streams are unchanged: the same start as without randomized bounds
    plain = PVTOLTrackEnv(initial_state_noise=(0.1,) * 6, epsilon_range=(0.3, 0.8))
    random_bounds = PVTOLTrackEnv(initial_state_noise=(0.1,) * 6, epsilon_range=(0.3, 0.8),
                                  bounds_scale_range=(0.1, 1.0))
    np.testing.assert_array_equal(plain.reset(seed=5)[0], random_bounds.reset(seed=5)[0])
    assert plain.epsilon == random_bounds.epsilon


@pytest.mark.parametrize("bad", [(0.0, 0.5), (0.6, 0.5), (0.5, 1.5), (0.5,)])
def test_bounds_scale_range_rejects_bad_bounds(bad):
    with pytest.raises(ValueError, match="bounds_scale_range"):
        PVTOLTrackEnv(bounds_scale_range=bad)


def test_vector_env_refuses_bounds_scale_range():
    with pytest.raises(ValueError, match="bounds_scale_range"):
        gym.make_vec(ENV_ID, num_envs=2, vectorization_mode="vector_entry_point",
                     bounds_scale_range=(0.3, 0.8))


def test_vector_env_points_epsilon_range_to_domain_randomization():
    with pytest.raises(ValueError, match="domain_randomization"):
        gym.make_vec(ENV_ID, num_envs=2, vectorization_mode="vector_entry_point",
                     epsilon_range=(0.3, 0.8))


LOSSY = {"u2_bounds": (-40.0, 40.0), "max_abs_phi": 0.8}


PATH_CONDITIONS = [
    {}, {"gust_intensity": 0.3, "disturbance_constant": (0.01, -0.02), "substeps": 2},
    {"reference": "maneuver", "switch_time": 0.5, **LOSSY},
    {"epsilon_range": (0.3, 0.8), **LOSSY},
]


def episodes_with_losses(kwargs: dict) -> list:
    """Five short episodes: losses, a divergence, resets and states set from outside
    (tuple, list, array); every step's outputs as plain lists."""
    env = PVTOLTrackEnv(episode_duration=2.0, **kwargs)
    rng = np.random.default_rng(2)
    starts = {1: (1.0, 0.1, -0.4, 0.0, 0.3, 0.2), 2: [1.2, 0.0, -0.5, 0.1, 0.2, 0.0],
              3: np.array([1.5, 0.0, -0.5, 0.2, 0.28, 1e6 - 0.1])}  # 3: diverges (phi')
    out: list = []
    for episode in range(5):
        out.append(env.reset(seed=episode)[0].tolist())
        if episode in starts:
            env.state = starts[episode]
        for _ in range(env.n_steps):
            obs, reward, terminated, truncated, info = env.step(
                rng.uniform(-1.5, 1.5, 2).astype(np.float32))
            out.append([obs.tolist(), reward, terminated, truncated,
                        {k: np.asarray(v).tolist() for k, v in info.items()}])
            if terminated or truncated:
                out.append("end")
                break
    return out


@pytest.mark.parametrize("kwargs", PATH_CONDITIONS)
def test_uncompiled_step_is_the_compiled_step(kwargs: dict) -> None:
    """``NUMBA_DISABLE_JIT=1`` runs the task's source as Python: equal bits (the reward to an
    ulp: numba takes ``** 0.5`` as sqrt), across losses, a divergence, resets and states set
    from outside."""
    compiled = as_json(episodes_with_losses(kwargs))
    assert compiled.count("end") == 5
    python = uncompiled("test_pvtol_env", "episodes_with_losses", kwargs)
    assert len(python) == len(compiled)
    for got, want in zip(python, compiled, strict=True):
        if isinstance(want, list) and len(want) == 5 and isinstance(want[4], dict):
            assert got[1] == pytest.approx(want[1], rel=3e-16, abs=0.0)
            got[1] = want[1]
        assert got == want
