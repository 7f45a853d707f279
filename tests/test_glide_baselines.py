"""Glide baselines: planned-transition (section 3.1) and PD (eq 55) on AirshipGlide-v0."""

import gymnasium as gym
import numpy as np
import pytest

import airship_gym  # noqa: F401
from airship_gym.evaluation import episode_metrics, run_episode
from airship_gym.registry import analytic_baselines
from baselines import make_baseline
from baselines.glide_pd import PDGains, PDPolicy

ENV_ID = "airship_gym/AirshipGlide-v0"


def _metrics(policy, policy_kwargs=None, **env_kwargs):
    env = gym.make(ENV_ID, **env_kwargs)
    rec = run_episode(env, make_baseline(policy, env, **(policy_kwargs or {})), seed=0)
    return rec, episode_metrics(env, rec)


@pytest.mark.parametrize("policy", analytic_baselines(ENV_ID))
@pytest.mark.parametrize("env_kwargs", [{}, {"action_mode": "force"}])
def test_baseline_reaches_each_segment_in_still_air(policy, env_kwargs):
    rec, m = _metrics(policy, **env_kwargs)
    assert rec.truncated and not rec.terminated and not m["diverged"]
    assert np.all(np.abs(m["final_glide_angle_error_deg"]) < 1.0)
    assert np.all(np.abs(m["final_speed_error"]) < 0.05)
    assert m["max_abs_action"] <= 1.0


def test_planned_motion_has_zero_velocity_at_both_ends_of_the_transition():
    rec, _ = _metrics("planned-transition")
    env = gym.make(ENV_ID).unwrapped
    times = np.array([i["time"] for i in rec.infos])
    rdot = np.array([i["state"][6] for i in rec.infos])  # r_y1' (transformed state)
    mdot = np.array([i["state"][9] for i in rec.infos])  # m_q'
    r = np.array([i["state"][4] for i in rec.infos])
    for seg in env.schedule.segments[1:]:
        for t in (seg.start_time, seg.start_time + env.transition_time):
            k = int(np.argmin(np.abs(times - t)))
            assert abs(rdot[k]) < 1e-6 and abs(mdot[k]) < 1e-6  # float32 action round-off
        k_end = int(np.argmin(np.abs(times - seg.start_time - env.transition_time)))
        assert r[k_end] == pytest.approx(seg.r_y1, abs=1e-6)  # arrived at the equilibrium
        mid = int(np.argmin(np.abs(times - seg.start_time - 0.5 * env.transition_time)))
        assert abs(rdot[mid]) > 0.1  # it did move in between


def test_pd_gains_must_be_negative():
    with pytest.raises(ValueError, match=r"gains\.p1"):
        PDGains(p1=1.0)
    with pytest.raises(ValueError, match=r"gains\.d4"):
        PDGains(d4=0.0)
    assert PDGains.preset("paper-0.1").p4 == -0.1
    env = gym.make(ENV_ID)
    with pytest.raises(ValueError, match="gain"):
        make_baseline("pd", env, gain="paper-2")
    assert make_baseline("pd", env, gain={"p1": -2.0, "d1": -3.0}).gains.d1 == -3.0


def test_pd_drives_the_ballast_toward_the_current_equilibrium():
    env = gym.make(ENV_ID)
    obs, _ = env.reset(seed=0)
    policy = PDPolicy.from_env(env)
    obs = obs.copy()
    obs[17] = 0.5 / env.unwrapped.ballast_travel  # r_y1 0.5 m behind its target
    action, _ = policy.predict(obs)
    u = env.unwrapped.action_to_control(action)
    assert u[0] == pytest.approx(-0.5, rel=1e-5)  # eq (55): w_p1 (r_y1 - r_y1e), w_p1 = -1


def test_batched_predict_matches_single():
    env = gym.make(ENV_ID)
    obs, _ = env.reset(seed=0)
    policy = make_baseline("planned-transition", env)
    single, state = policy.predict(obs)
    batch, states = policy.predict(np.stack([obs, obs]))
    np.testing.assert_array_equal(batch[0], single)
    assert states == [state, state] and state.step == 1


def test_evaluate_cli_runs_for_the_glide_env(capsys):
    from airship_gym.cli import main

    rc = main(["evaluate", "--env", ENV_ID, "--policy", "pd", "--json",
               "--env-kwargs", '{"path": [20, -20], "segment_duration": 60}'])
    assert rc == 0
    assert "final_glide_angle_error_deg" in capsys.readouterr().out
