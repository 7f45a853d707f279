"""The PVTOL task as a learner sees it: control period, preview, reward kernel, start times.

Each property that must hold: a held action equals the same action repeated at the plant
rate (bit for bit), the metrics sample every plant step whatever the control period, the
preview is the future reference relative to the aircraft, an episode that starts later
starts in the same tracking situation, and the baselines' clock follows it.
"""

from __future__ import annotations

import numpy as np
import pytest

from airship_gym.envs.pvtol_track import PVTOLTrackEnv
from airship_gym.evaluation import episode_metrics, run_episode
from baselines import make_baseline


def _rollout(env: PVTOLTrackEnv, actions: np.ndarray, seed: int = 0):
    obs, info = env.reset(seed=seed)
    out = []
    for a in actions:
        obs, reward, terminated, truncated, info = env.step(a)
        out.append((obs, reward, info))
        if terminated or truncated:
            break
    return out


def test_a_held_action_is_the_same_action_repeated_at_the_plant_rate():
    rng = np.random.default_rng(0)
    actions = rng.uniform(-0.3, 0.3, size=(40, 2)).astype(np.float32)
    kw = {"episode_duration": 2.0, "gust_intensity": 0.05, "initial_state_noise": [0.1] * 6}
    held = _rollout(PVTOLTrackEnv(control_period=0.05, **kw), actions)
    fine = _rollout(PVTOLTrackEnv(**kw), np.repeat(actions, 5, axis=0))
    for k, (obs, reward, info) in enumerate(held):
        f_obs, _, f_info = fine[5 * k + 4]
        np.testing.assert_array_equal(obs, f_obs)
        np.testing.assert_array_equal(info["state"], f_info["state"])
        assert info["time"] == pytest.approx(f_info["time"], abs=1e-12)
        paths = np.array([fine[5 * k + h][2]["plant_path"][0] for h in range(5)])
        np.testing.assert_array_equal(info["plant_path"], paths)
        assert reward == pytest.approx(sum(fine[5 * k + h][1] for h in range(5)), rel=1e-12)


def test_metrics_sample_every_plant_step_whatever_the_control_period():
    """A policy acting every 0.05 s is scored at the same 0.01 s instants as one acting
    every 0.01 s with the same (held) actions: the same numbers."""
    kw = {"episode_duration": 4.0}
    coarse, fine = PVTOLTrackEnv(control_period=0.05, **kw), PVTOLTrackEnv(**kw)

    class Hold:
        def __init__(self, every: int) -> None:
            self.every, self.k = every, 0

        def predict(self, obs, state=None, episode_start=None, deterministic=True):
            a = np.array([0.02 * np.sin(0.1 * (self.k // self.every)), 0.0], np.float32)
            self.k += 1
            return a, None

    m_coarse = episode_metrics(coarse, run_episode(coarse, Hold(1), 0), (1.0, 4.0))
    m_fine = episode_metrics(fine, run_episode(fine, Hold(5), 0), (1.0, 4.0))
    for key in ("rms_tracking_error", "max_tracking_error", "max_abs_phi", "control_effort"):
        assert m_coarse[key] == pytest.approx(m_fine[key], rel=1e-12), key


def test_preview_is_the_future_reference_relative_to_the_aircraft():
    env = PVTOLTrackEnv(preview_steps=4, preview_period=0.3, control_period=0.05)
    obs, info = env.reset(seed=0)
    assert obs.shape == (9 + 8,) and env.observation_space.contains(obs)
    for _ in range(7):
        obs, _, _, _, info = env.step(np.zeros(2, np.float32))
    y, z = info["state"][0], info["state"][2]
    for m in range(4):
        r = env.reference.sample(info["time"] + (m + 1) * 0.3)
        np.testing.assert_allclose(obs[9 + 2 * m: 11 + 2 * m], (r.y[0] - y, r.z[0] - z),
                                   rtol=1e-6, atol=1e-6)
    assert PVTOLTrackEnv(preview_steps=0).observation_space.shape == (9,)


def test_a_later_start_starts_in_the_same_tracking_situation():
    env = PVTOLTrackEnv(start_time_range=(0.0, 60.0), control_period=0.05,
                        episode_duration=5.0)
    ref = PVTOLTrackEnv().reset(seed=0)[0]
    times = set()
    for seed in range(6):
        obs, info = env.reset(seed=seed)
        times.add(info["time"])
        assert 0.0 <= info["time"] <= 60.0
        assert info["time"] / 0.05 == pytest.approx(round(info["time"] / 0.05))
        np.testing.assert_allclose(obs[:4], ref[:4], atol=1e-6)  # the same errors
        steps = 0
        while True:
            _, _, terminated, truncated, last = env.step(np.zeros(2, np.float32))
            steps += 1
            if terminated or truncated:
                break
        assert truncated and steps == 100 and last["time"] == pytest.approx(info["time"] + 5.0)
    assert len(times) > 1


def test_baselines_follow_a_later_start_through_the_reset_info():
    """A baseline counts its own steps; from ``start_state(info)`` it tracks an episode that
    starts at t0 exactly as one that starts at 0 tracks from t0 (the same errors)."""
    env = PVTOLTrackEnv(start_time_range=(30.0, 30.0), episode_duration=5.0)
    policy = make_baseline("iid-lqr", env)
    obs, info = env.reset(seed=0)
    state = policy.start_state(info)
    assert state.step == 3000
    for _ in range(300):
        action, state = policy.predict(obs, state, np.array([False]), True)
        obs, _, terminated, _, info = env.step(action)
        assert not terminated
    assert np.hypot(*info["tracking_error"]) < 0.5


@pytest.mark.parametrize(("field", "value", "match"), [
    ("control_period", 0.015, "control_period must be a positive multiple of dt"),
    ("episode_duration", 1.02, "multiple of control_period"),
    ("preview_period", 0.013, "preview_period"), ("preview_steps", -1, "preview_steps"),
    ("preview_steps", 1.5, "preview_steps"), ("reward_tolerance", -0.1, "reward_tolerance"),
    ("start_time_range", (5.0, 1.0), "start_time_range"),
    ("start_time_range", (-1.0, 1.0), "start_time_range"),
])
def test_task_design_arguments_are_validated(field, value, match):
    kw = {"control_period": 0.05} if field == "episode_duration" else {}
    with pytest.raises(ValueError, match=match):
        PVTOLTrackEnv(**{field: value, **kw})


def test_action_scale_sets_the_resolution_and_the_bounds_saturate():
    env = PVTOLTrackEnv(action_scale=(0.5, 2.0), u1_bounds=(0.8, 1.2), u2_bounds=(-0.4, 0.4))
    u = env.action_to_control(np.array([[0.2, -0.1], [1.0, -1.0], [-1.0, 0.05]]))
    np.testing.assert_allclose(u, [[1.1, -0.2], [1.2, -0.4], [0.8, 0.1]], rtol=1e-12)
    np.testing.assert_allclose(env.control_to_action(np.array([1.1, -0.2])), [0.2, -0.1])
    with pytest.raises(ValueError, match=r"action_scale\[1\]"):
        PVTOLTrackEnv(action_scale=(0.5, 0.0))


def test_a_model_is_scored_with_the_policy_interface_it_was_trained_with(tmp_path):
    """The comparison builds a learned policy's env from the condition plus the model's own
    control period, preview and action scale (the env record's policy_interface)."""
    from airship_gym.models import policy_env_kwargs
    from airship_gym.output import atomic_write_json

    trained = {"control_period": 0.05, "preview_steps": 4, "action_scale": [0.5, 2.0],
               "epsilon": 0.8, "start_time_range": [0.0, 100.0]}
    (tmp_path / "model.zip").write_bytes(b"")
    atomic_write_json(tmp_path / "model.json", {"env_kwargs": trained})
    kw = policy_env_kwargs(tmp_path, "airship_gym/PVTOLTrack-v0", {"epsilon": 0.3})
    assert kw == {"epsilon": 0.3, "control_period": 0.05, "preview_steps": 4,
                  "action_scale": [0.5, 2.0]}
    assert policy_env_kwargs(tmp_path, "CartPole-v1", {"x": 1}) == {"x": 1}
