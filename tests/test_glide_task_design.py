"""The glide task as a learner sees it: action scale, reward kernels, random start segments.

Each property that must hold: ``a = +-1`` is the action scale's command saturated at the
actuator bounds (and the baselines command the same through it), the reward kernels keep
pulling below the target while ending early still never pays, an episode that starts at a
later segment starts in the previous segment's equilibrium on the schedule's clock -- the
situation a whole episode meets there, bit for bit -- and the baselines' clock follows it.
The vector env's equality with single envs under these arguments is in
``tests/test_glide_vector.py``; the baselines' bitwise rollouts in
``tests/test_baseline_rollouts.py``.
"""

from __future__ import annotations

import math

import numpy as np
import pytest

from airship_gym import metrics
from airship_gym.airship.transformed import to_transformed_state
from airship_gym.envs.airship_glide import AirshipGlideEnv
from baselines import make_baseline

SHORT = {"segment_duration": 5.0, "transition_time": 2.0}  # 20 steps per segment


def _reward(e_xi_deg: float, e_V: float, tol: tuple[float, float], dev: float = 0.0,
            action: tuple[float, ...] = (0.0, 0.0), dt: float = 0.25) -> float:
    return metrics.glide_step_reward(e_xi_deg, e_V, dev, action, dt, *tol)


# ---------------------------------------------------------------------- action scale
def test_action_scale_maps_plus_minus_one_and_saturates_at_the_bounds():
    env = AirshipGlideEnv(action_scale=(0.2, 2.0), max_ballast_acceleration=0.1)
    np.testing.assert_allclose(env.action_to_control([1.0, -0.5]), [0.1, -1.0])
    np.testing.assert_allclose(env.action_to_control([0.25, 2.0]), [0.05, 2.0])
    np.testing.assert_allclose(env.control_to_action([0.05, 1.0]), [0.25, 0.5])
    env.reset(seed=0)
    _, _, _, _, info = env.step(np.array([1.0, -0.5], np.float32))
    assert info["control"] == pytest.approx((0.1, -1.0))  # saturated at 0.1 m/s^2
    # the default is today's map: a * bounds
    default = AirshipGlideEnv()
    assert default.action_scales == default.control_bounds == (5.0, 50.0)
    np.testing.assert_array_equal(default.action_to_control([0.3, -1.0]), [1.5, -50.0])
    force = AirshipGlideEnv(action_mode="force", action_scale=(50.0, 50.0, 2.0))
    np.testing.assert_allclose(force.action_to_control([1.0, -1.0, 0.5]), [50.0, -50.0, 1.0])


def test_baselines_command_the_same_through_an_action_scale():
    """The pd baseline's commands (<= 2.9 m/s^2, 25 kg/s^2 on the paper's path) fit inside a
    scale of (3, 30): the same commands, up to the round-off of the map."""
    def controls(**kw):
        env = AirshipGlideEnv(**SHORT, **kw)
        policy = make_baseline("pd", env)
        obs, info = env.reset(seed=0)
        state, out = policy.start_state(info), []
        for _ in range(60):
            a, state = policy.predict(obs, state)
            obs, _, terminated, _truncated, info = env.step(a)
            out.append(info["control"])
            assert not terminated
        return np.array(out)

    np.testing.assert_allclose(controls(action_scale=(3.0, 30.0)), controls(), rtol=1e-5,
                               atol=1e-9)


# ---------------------------------------------------------------------- reward kernels
def test_reward_kernels_keep_pulling_below_the_target():
    tol = (1.0, 0.05)
    # glide angle: between 0.2 and 0.4 deg the linear cost moves by 0.02 / s, the kernel
    # by ~0.15 / s
    linear = _reward(0.2, 0.0, (0.0, 0.0)) - _reward(0.4, 0.0, (0.0, 0.0))
    kernel = _reward(0.2, 0.0, tol) - _reward(0.4, 0.0, tol)
    assert linear > 0 and kernel > 5 * linear
    # airspeed: between 0.01 and 0.02 m/s
    linear = _reward(0.0, 0.01, (0.0, 0.0)) - _reward(0.0, 0.02, (0.0, 0.0))
    kernel = _reward(0.0, 0.01, tol) - _reward(0.0, 0.02, tol)
    assert linear > 0 and kernel > 3 * linear
    # the kernels' values: dt * (exp(-|e_xi| / tol) + exp(-|e_V| / tol) - linear cost)
    want = 0.25 * (math.exp(-0.5) + math.exp(-0.4) - (0.05 + 0.1 + 0.1 + 0.01 * 0.25))
    assert _reward(0.5, -0.02, tol, dev=2.0, action=(0.5, 0.0)) == pytest.approx(want)
    # tolerance 0 drops the kernel: today's linear reward, bit for bit
    assert _reward(0.5, -0.02, (0.0, 0.0), dev=2.0) == -0.25 * (0.05 + 0.1 + 0.1)


def test_ending_early_still_never_pays():
    """Every step's reward is >= the worst cost rate (the kernels are >= 0), so the
    termination penalty (the worst rate for the time left in the episode) makes a lost
    episode's return <= that of any flight to the episode's end."""
    rng = np.random.default_rng(0)
    rate = metrics.glide_loss_cost_rate(2)
    for _ in range(500):
        e, v, d = rng.normal(0, 20), rng.normal(0, 1), rng.normal(0, 50)
        a = tuple(rng.uniform(-1, 1, 2))
        tol = (rng.uniform(0, 3), rng.uniform(0, 0.2))
        assert -0.25 * rate <= _reward(e, v, tol, d, a) <= 0.25 * 2.0
    assert 0.0 <= metrics.glide_trim_cost(-3.0, 0.4) == 1.4 <= 2.0
    # in the env: the lost step pays the worst rate (the trim term's included) for the time
    # left in *its* episode
    for trim in (0.0, 0.5):
        env = AirshipGlideEnv(**SHORT, start_segment_range=(1, 1), episode_duration=12.5,
                              reward_angle_tolerance_deg=1.0, reward_speed_tolerance=0.05,
                              reward_trim_weight=trim)
        env.reset(seed=0)
        for _ in range(50):
            a = np.array([1.0, 1.0], np.float32)
            obs, reward, terminated, _truncated, info = env.step(a)
            if terminated:
                break
        assert terminated and not info["diverged"]
        step = metrics.glide_step_reward(info["glide_angle_error_deg"], info["airspeed_error"],
                                         info["path_deviation"], (1.0, 1.0), 0.25, 1.0, 0.05)
        step -= 0.25 * trim * metrics.glide_trim_cost(obs[17], obs[18])
        time_left = 5.0 + 12.5 - info["time"]
        assert time_left > 0
        assert reward == pytest.approx(step - time_left * (rate + 2 * trim), rel=1e-6)


def test_the_quadratic_glide_angle_cost_is_the_rms_metric_s_trade_off():
    """``reward_angle_quadratic_weight`` charges ``dt w min((e_xi / 10 deg)^2, 36)`` per
    step (the transition at a switch: 40 deg, 16 per second) and joins the worst rate of
    the termination penalty."""
    rewards = {}
    for w in (0.0, 0.5):
        env = AirshipGlideEnv(**SHORT, start_segment_range=(1, 1),
                              reward_angle_quadratic_weight=w)
        env.reset(seed=0)
        *_, rewards[w], _, _, info = env.step(np.zeros(2, np.float32))
    e = info["glide_angle_error_deg"]
    assert abs(e) > 30.0
    assert rewards[0.0] - rewards[0.5] == pytest.approx(0.25 * 0.5 * (e / 10.0) ** 2, rel=1e-9)
    assert metrics.glide_quadratic_cost(90.0) == 36.0
    assert (metrics.glide_termination_penalty(10.0, 2, 0.0, 0.5)
            == pytest.approx(metrics.glide_termination_penalty(10.0, 2, 0.0) - 180.0))


# ---------------------------------------------------------------------- random starts
def test_a_start_segment_starts_at_its_switch_in_the_previous_equilibrium():
    env = AirshipGlideEnv(**SHORT, start_segment_range=(0, 3), episode_duration=7.5,
                          wind_speed=0.0)
    seen = set()
    for seed in range(40):
        obs, info = env.reset(seed=seed)
        k = info["segment"]
        seen.add(k)
        segs = env.schedule.segments
        assert info["time"] == k * 5.0 == segs[k].start_time
        prev = segs[max(k - 1, 0)]
        x = prev.equilibrium.to_state(env.params)
        x[9:11] = segs[k].start_position
        np.testing.assert_allclose(info["state"], to_transformed_state(x, env.params),
                                   rtol=1e-12, atol=1e-12)
        assert info["target_glide_angle_deg"] == segs[k].glide_angle_deg
        # the errors to the new target: the previous equilibrium's
        assert obs[20] == pytest.approx(prev.glide_angle_deg - segs[k].glide_angle_deg,
                                        rel=1e-5, abs=1e-4)
        assert obs[17] == pytest.approx((prev.r_y1 - segs[k].r_y1) / env.ballast_travel,
                                        rel=1e-5, abs=1e-6)
        n = 0
        truncated = False
        while not truncated:
            _, _, terminated, truncated, info = env.step(np.zeros(2, np.float32))
            assert not terminated
            n += 1
        assert n == (30 if k < 3 else 20)  # 7.5 s, or the schedule's end
        assert info["time"] == pytest.approx(min(k * 5.0 + 7.5, 20.0))
    assert seen == {0, 1, 2, 3}


def test_a_lead_start_flies_the_previous_equilibrium_into_the_switch():
    """With ``start_lead_range`` an episode at segment k starts a drawn lead before k's
    switch, in the previous segment's equilibrium on its own path (zero deviation), and
    meets the switch inside the episode; segment 0 has no switch before it."""
    env = AirshipGlideEnv(**SHORT, start_segment_range=(0, 3), start_lead_range=(1.0, 3.0),
                          episode_duration=5.0, wind_speed=0.5)
    leads = set()
    for seed in range(30):
        _, info = env.reset(seed=seed)
        k = info["segment"] + (info["time"] % 5.0 > 0)  # the segment whose switch comes
        lead = k * 5.0 - info["time"] if k else 0.0
        leads.add(round(lead, 6))
        assert (lead == 0.0) if k == 0 else (1.0 <= lead <= 3.0)
        assert info["path_deviation"] == pytest.approx(0.0, abs=1e-9)
        assert info["glide_angle_error_deg"] == pytest.approx(0.0, abs=1e-6)
        for _ in range(round(lead / 0.25)):
            *_, info = env.step(np.zeros(2, np.float32))
            assert info["path_deviation"] == pytest.approx(0.0, abs=1e-6)
        assert info["time"] == pytest.approx(k * 5.0)
    assert len(leads) > 4
    for kwargs, match in (({"start_lead_range": (0.0, 1.0)}, "needs start_segment_range"),
                          ({"start_segment_range": (1, 2), "start_lead_range": (0.0, 6.0)},
                           "within segment_duration")):
        with pytest.raises(ValueError, match=match):
            AirshipGlideEnv(**SHORT, **kwargs)


def test_a_later_start_is_the_situation_a_whole_episode_meets_there():
    """From the whole episode's state at the first switch, an episode that starts at
    segment 1 observes, steps and is rewarded bit for bit as the whole episode does."""
    kw = {**SHORT, "wind_speed": 0.5, "reward_angle_tolerance_deg": 1.0,
          "reward_speed_tolerance": 0.05, "action_scale": (0.5, 5.0)}
    whole = AirshipGlideEnv(**kw)
    later = AirshipGlideEnv(**kw, start_segment_range=(1, 1), episode_duration=10.0)
    rng = np.random.default_rng(1)
    actions = rng.uniform(-0.2, 0.2, (40, 2)).astype(np.float32)
    obs, info = whole.reset(seed=0)
    for a in actions[:20]:
        obs, _, _, _, info = whole.step(a)
    obs_l, info_l = later.reset(seed=0, options={"state": info["state"]})
    np.testing.assert_array_equal(obs_l, obs)
    assert info_l["time"] == info["time"] == 5.0 and info_l["segment"] == info["segment"] == 1
    for a in actions[20:]:
        o, r, _, _, i = whole.step(a)
        o_l, r_l, _, _, i_l = later.step(a)
        np.testing.assert_array_equal(o_l, o)
        np.testing.assert_array_equal(i_l["state"], i["state"])
        assert r_l == r and i_l["time"] == i["time"]


@pytest.mark.parametrize("name", ["planned-transition", "pd"])
def test_baselines_start_their_clock_at_a_later_start(name: str):
    """The planned transition is a function of time: from a start at segment 2 with the
    whole episode's state there, the baseline (started from the reset's info) acts as it
    does in the whole episode."""
    whole = AirshipGlideEnv(**SHORT)
    later = AirshipGlideEnv(**SHORT, start_segment_range=(2, 2))
    policy = make_baseline(name, whole)
    obs, info = whole.reset(seed=0)
    state = policy.start_state(info)
    for _ in range(40):
        a, state = policy.predict(obs, state)
        obs, _, _, _, info = whole.step(a)
    obs_l, info_l = later.reset(seed=0, options={"state": info["state"]})
    state_l = policy.start_state(info_l)
    assert state_l.step == state.step == 40
    for _ in range(25):
        a, state = policy.predict(obs, state)
        a_l, state_l = policy.predict(obs_l, state_l)
        np.testing.assert_array_equal(a_l, a)
        obs, _, _, _, info = whole.step(a)
        obs_l, _, _, _, info_l = later.step(a_l)
        np.testing.assert_array_equal(info_l["state"], info["state"])


def test_the_default_start_is_todays():
    env = AirshipGlideEnv(start_segment_range=(0, 0))
    obs, info = env.reset(seed=0)
    obs_d, info_d = AirshipGlideEnv().reset(seed=0)
    np.testing.assert_array_equal(obs, obs_d)
    np.testing.assert_array_equal(info["state"], info_d["state"])
    assert info["time"] == 0.0


# ---------------------------------------------------------------------- control period
def test_dt_with_substeps_is_a_control_period_over_the_suites_plant_step():
    """dt = 1 with 4 substeps: the action held over four RK4 steps of 0.25 s, the states of
    the suites' plant at every second, bit for bit (the policy interface keeps dt and
    substeps)."""
    from airship_gym.registry import env_record

    assert {"dt", "substeps"} <= set(env_record("airship_gym/AirshipGlide-v0").policy_interface)
    kw = {**SHORT, "wind_speed": 0.5, "start_segment_range": (2, 2)}
    held, fine = AirshipGlideEnv(dt=1.0, substeps=4, **kw), AirshipGlideEnv(**kw)
    _, info_h = held.reset(seed=0)
    _, info_f = fine.reset(seed=0)
    assert info_h["time"] == info_f["time"] == 10.0
    for a in np.random.default_rng(3).uniform(-0.02, 0.02, (8, 2)).astype(np.float32):
        _, _, _, _, info_h = held.step(a)
        for _ in range(4):
            _, _, _, _, info_f = fine.step(a)
        np.testing.assert_array_equal(info_h["state"], info_f["state"])
        assert info_h["time"] == info_f["time"] and info_h["segment"] == info_f["segment"]


# ---------------------------------------------------------------------- wind speeds
def test_a_wind_speed_range_draws_each_episodes_wind():
    """Each episode flies in the wind of a fixed-wind env of the drawn speed, bit for bit."""
    env = AirshipGlideEnv(**SHORT, wind_speed_range=(0.0, 0.6))
    speeds = set()
    actions = np.random.default_rng(2).uniform(-0.3, 0.3, (8, 2)).astype(np.float32)
    for seed in range(6):
        obs, _ = env.reset(seed=seed)
        speed = env.wind.speed
        assert 0.0 <= speed <= 0.6
        speeds.add(speed)
        fixed = AirshipGlideEnv(**SHORT, wind_speed=speed)
        obs_f, _ = fixed.reset(seed=seed)
        np.testing.assert_array_equal(obs, obs_f)
        for a in actions:
            o, r, _, _, _ = env.step(a)
            o_f, r_f, _, _, _ = fixed.step(a)
            np.testing.assert_array_equal(o, o_f)
            assert r == r_f
    assert len(speeds) == 6


def test_the_vector_env_refuses_a_wind_speed_range():
    from airship_gym.envs.airship_glide_vector import AirshipGlideVectorEnv

    with pytest.raises(ValueError, match="wind_speed_range"):
        AirshipGlideVectorEnv(2, wind_speed_range=(0.0, 0.5))


# ---------------------------------------------------------------------- validation
@pytest.mark.parametrize(("kwargs", "field"), [
    ({"action_scale": (1.0,)}, "action_scale"),
    ({"action_scale": (1.0, 0.0)}, "action_scale[1]"),
    ({"action_mode": "force", "action_scale": (1.0, 1.0)}, "action_scale"),
    ({"reward_angle_tolerance_deg": -1.0}, "reward_angle_tolerance_deg"),
    ({"reward_speed_tolerance": float("nan")}, "reward_speed_tolerance"),
    ({"reward_trim_weight": -0.1}, "reward_trim_weight"),
    ({"start_segment_range": (0, 4)}, "start_segment_range"),
    ({"start_segment_range": (2, 1)}, "start_segment_range"),
    ({"start_segment_range": (0.5, 1)}, "start_segment_range"),
    ({"start_segment_range": 1}, "start_segment_range"),
    ({"episode_duration": 0.0}, "episode_duration"),
    ({"episode_duration": 0.1}, "episode_duration"),
    ({"wind_speed_range": (0.5, 0.1)}, "wind_speed_range"),
    ({"wind_speed_range": (-0.1, 0.1)}, "wind_speed_range"),
])
def test_invalid_task_arguments_name_the_field(kwargs: dict, field: str):
    with pytest.raises(ValueError, match=field.replace("[", r"\[").replace("]", r"\]")):
        AirshipGlideEnv(**kwargs)
