"""AirshipGlide-v0: API conformance, fixed point, determinism, validation, the task step."""

import math
import pickle

import gymnasium as gym
import numpy as np
import pytest
from env_options import option_sets
from hypothesis import HealthCheck, given, settings
from hypothesis import strategies as st
from uncompiled import as_json, uncompiled

import airship_gym  # noqa: F401  (registers the envs)
from airship_gym.airship.aerodynamics import FLOAT_MATH
from airship_gym.airship.longitudinal import longitudinal_constants, longitudinal_rhs
from airship_gym.airship.parameters import TABLE1
from airship_gym.airship.transformed import transformed_rhs
from airship_gym.envs.airship_glide import AirshipGlideEnv
from airship_gym.integrators import rk4_step
from airship_gym.jit import python_function
from airship_gym.wind import body_wind

ENV_ID = "airship_gym/AirshipGlide-v0"
OPTION_SETS = option_sets(ENV_ID)
@pytest.mark.parametrize("kwargs", [{}, {"action_mode": "force"}, {"wind_speed": 0.5}])
def test_equilibrium_is_a_fixed_point(kwargs):
    env = gym.make(ENV_ID, **kwargs)
    _, info0 = env.reset(seed=0)
    assert info0["glide_angle_deg"] == pytest.approx(20.0, abs=1e-9)
    assert info0["airspeed"] == pytest.approx(2.0, abs=1e-12)
    zero = np.zeros(env.action_space.shape, dtype=np.float32)
    # force mode with zero ballast force leaves the ballast free: eq (31)'s trim has a real
    # eigenvalue ~ +0.26 1/s there (e^26 over 100 s turns the round-off residual of the
    # trim, ~5e-16, into ~2e-6, in the numpy and the float path alike), so it is held 20 s
    horizon = 20.0 if kwargs.get("action_mode") == "force" else 100.0
    for _ in range(round(horizon / env.unwrapped.dt)):
        _, _, terminated, truncated, info = env.step(zero)
        assert not (terminated or truncated)
    dyn = slice(0, -2)  # everything but the inertial position (b1, b3)
    np.testing.assert_allclose(info["state"][dyn], info0["state"][dyn], atol=1e-9)
    assert abs(info["glide_angle_error_deg"]) < 1e-9 and abs(info["airspeed_error"]) < 1e-9
    assert abs(info["path_deviation"]) < 1e-6


@pytest.mark.parametrize("kwargs", OPTION_SETS)
def test_seeded_episodes_are_deterministic(kwargs):
    def rollout(seed):
        env = gym.make(ENV_ID, **kwargs)
        env.action_space.seed(seed)
        obs, _ = env.reset(seed=seed)
        out = [obs]
        for _ in range(100):
            obs, r, term, trunc, _ = env.step(0.2 * env.action_space.sample())
            out.append(np.append(obs, r))
            if term or trunc:
                break
        return out

    a, b = rollout(3), rollout(3)
    assert all(np.array_equal(x, y) for x, y in zip(a, b, strict=True))


def test_env_pickles_mid_episode():
    env = gym.make(ENV_ID, gust_intensity=0.1, wind_speed=0.3)
    env.reset(seed=1)
    for _ in range(20):
        assert not env.step(np.array([0.02, -0.02], dtype=np.float32))[2]
    clone = pickle.loads(pickle.dumps(env))
    for _ in range(20):
        o1, r1, term1, trunc1, _ = env.step(np.array([-0.02, 0.02], dtype=np.float32))
        o2, r2, term2, trunc2, _ = clone.step(np.array([-0.02, 0.02], dtype=np.float32))
        np.testing.assert_array_equal(o1, o2)
        assert (r1, term1, trunc1) == (r2, term2, trunc2) == (r1, False, False)


@pytest.mark.parametrize(
    ("kwargs", "field"),
    [
        ({"path": (20.0, 5.0)}, r"path\[1\]"),
        ({"path": (20.0, 95.0)}, r"path\[1\]"),
        ({"path": ()}, "path"),
        ({"airspeed": 0.0}, "airspeed"),
        ({"segment_duration": -1.0}, "segment_duration"),
        ({"transition_time": 0.0}, "transition_time"),
        ({"transition_time": 500.0}, "transition_time"),
        ({"wind_speed": -0.1}, "wind_speed"),
        ({"wind_angle_deg": math.nan}, "wind_angle_deg"),
        ({"gust_intensity": -1.0}, "gust_intensity"),
        ({"gust_length_scale": 0.0}, "gust_length_scale"),
        ({"gust_kind": "karman"}, "gust_kind"),
        ({"dt": 0.0}, "dt"),
        ({"substeps": 0}, "substeps"),
        ({"action_mode": "thrust"}, "action_mode"),
        ({"max_ballast_acceleration": 0.0}, "max_ballast_acceleration"),
        ({"max_balloonet_acceleration": -1.0}, "max_balloonet_acceleration"),
        ({"action_mode": "force", "max_ballast_force": 0.0}, "max_ballast_force"),
        ({"action_mode": "force", "max_balloonet_rate": math.inf}, "max_balloonet_rate"),
        ({"ballast_travel": 0.5}, r"path\[0\].*ballast_travel"),
        ({"ballast_vertical_travel": 0.0}, "ballast_vertical_travel"),
        ({"balloonet_mass_range": (60.0, 150.0)}, r"path\[0\].*balloonet_mass_range"),
        ({"balloonet_mass_range": (10.0, 5.0)}, "balloonet_mass_range"),
        ({"max_abs_theta_deg": 0.0}, "max_abs_theta_deg"),
        ({"params": {"m_y": -1.0}}, "m_y"),
        ({"params": {"no_such_field": 1.0}}, "params"),
        ({"render_mode": "ansi"}, "render_mode"),
    ],
)
def test_bad_kwargs_name_the_field(kwargs, field):
    with pytest.raises(ValueError, match=field):
        AirshipGlideEnv(**kwargs)


@pytest.mark.parametrize("bad", [[math.nan, 0.0], [0.0, math.inf], [0.0]])
def test_bad_action_raises_value_error(bad):
    env = gym.make(ENV_ID)
    env.reset(seed=0)
    with pytest.raises(ValueError, match="action"):
        env.unwrapped.step(np.array(bad))


def test_out_of_range_action_is_clipped():
    env = AirshipGlideEnv()
    env.reset(seed=0)
    info = env.step(np.array([7.0, -3.0]))[-1]
    assert info["control"] == (env.control_bounds[0], -env.control_bounds[1])
    np.testing.assert_allclose(env.control_to_action(env.action_to_control([[0.3, -0.5]])),
                               [[0.3, -0.5]], rtol=1e-6)


def test_divergence_terminates_with_diverged_flag():
    env = AirshipGlideEnv()
    env.reset(seed=0)
    x = env.state
    x[2] = 1e200  # absurd forward speed (beyond options["state"]): the dynamic pressure
    env._state = tuple(x)  # overflows
    obs, reward, terminated, truncated, info = env.step(np.zeros(2, dtype=np.float32))
    assert terminated and not truncated and info["diverged"]
    assert np.all(np.isfinite(obs)) and math.isfinite(reward)
    assert reward < -3.0 * (env.schedule.duration - env.time)  # the termination penalty


def test_leaving_envelope_terminates_and_costs_more_than_flying_on():
    env = AirshipGlideEnv()
    env.reset(seed=0)
    total, terminated = 0.0, False
    while not terminated:
        _, r, terminated, truncated, info = env.step(np.array([1.0, 0.0], dtype=np.float32))
        total += r
        assert not truncated
    assert not info["diverged"] and abs(info["state"][4]) > env.ballast_travel
    assert total < -3.0 * env.schedule.duration + 1.0  # no better than the worst full episode


@pytest.mark.parametrize("accel", [True, False])
@pytest.mark.parametrize("munk", ["air-relative", "paper"])
def test_float_path_rates_match_the_array_rhs(accel, munk):
    """The env's stepper runs the shared rates on floats: they agree with the public numpy
    rhs (the same code on arrays) to round-off, with and without wind."""
    from dataclasses import replace

    from airship_gym.airship import glide_rk4

    params = replace(TABLE1, wind_munk_moment=munk)
    k = longitudinal_constants(params)
    rng = np.random.default_rng(0)
    n = 12 if accel else 11
    for i in range(20):
        x = rng.normal(0.0, 1.0, n) + np.r_[0, 0, 2.0, np.zeros(n - 3)]
        U = rng.normal(0.0, 1.0, 3)
        W = rng.normal(0.0, 0.5, 4) if i % 4 else np.zeros(4)
        rhs = transformed_rhs if accel else longitudinal_rhs
        ref = rhs(x, U, params, body_wind(W, x[0], x[1]))
        args = (*x[:9].tolist(), U[0], U[1], tuple(W.tolist()), k, FLOAT_MATH)
        if accel:
            dq, du, dw, db1, db3 = python_function(glide_rk4._accel_rates)(*args)
            fast = [x[1], dq, du, dw, x[6], x[7], U[0], U[1], x[9], U[2], db1, db3]
        else:
            dq, du, dw, dr1, dr3, db1, db3 = python_function(glide_rk4._force_rates)(*args)
            fast = [x[1], dq, du, dw, dr1, dr3, U[0], U[1], U[2], db1, db3]
        np.testing.assert_allclose(fast, ref, rtol=1e-13, atol=1e-13)


@pytest.mark.parametrize("kwargs", OPTION_SETS)
def test_task_step_is_rk4_of_the_public_rhs(kwargs):
    """Each step of the compiled task equals the generic RK4 (integrators.rk4_step) of the
    public numpy rhs in the env's wind, to round-off, along a closed-loop run."""
    env = AirshipGlideEnv(**kwargs)
    env.reset(seed=4)
    rng = np.random.default_rng(1)
    from baselines import make_baseline

    policy = make_baseline("pd", env)  # random actions about a stabilizing law: no end
    rhs = transformed_rhs if env.action_mode == "acceleration" else longitudinal_rhs
    state = None
    for _ in range(40):
        a, state = policy.predict(env._last_obs, state)
        a = a + rng.uniform(-0.1, 0.1, env.action_space.shape)
        x0, t0 = env.state, env.time
        _, _, terminated, _, info = env.step(a)
        assert not terminated
        c = np.asarray(info["control"])
        u = np.array([c[0], 0.0, c[1]]) if env.action_mode == "acceleration" else c
        expected = rk4_step(lambda t, x, u=u: rhs(x, u, env.params,
                                                  env.wind_sample(t, x[0], x[1])),
                            t0, x0, env.dt, env.substeps)
        np.testing.assert_allclose(env.state, expected, rtol=1e-12, atol=1e-12)


def episodes(kwargs: dict) -> list:
    """Three episodes of random actions (ends included); every step's outputs as lists."""
    env = AirshipGlideEnv(**kwargs)
    rng = np.random.default_rng(3)
    out: list = []
    for episode in range(3):
        out.append(env.reset(seed=episode)[0].tolist())
        for _ in range(200):
            a = rng.uniform(-1.0, 1.0, env.action_space.shape) * rng.uniform() ** 3
            obs, reward, terminated, truncated, info = env.step(a)
            out.append([obs.tolist(), reward, terminated, truncated,
                        {k: np.asarray(v).tolist() for k, v in info.items()}])
            if terminated or truncated:
                out.append("end")
                break
    return out


@pytest.mark.parametrize("kwargs", OPTION_SETS)
def test_uncompiled_step_is_the_compiled_step(kwargs):
    """``NUMBA_DISABLE_JIT=1`` runs the task's source as Python: the same functions, IEEE
    operations and C library sin/cos/atan2, so the same bits."""
    compiled = as_json(episodes(kwargs))
    assert "end" in compiled
    assert uncompiled("test_glide_env", "episodes", kwargs) == compiled


@settings(max_examples=25, deadline=None, suppress_health_check=[HealthCheck.too_slow])
@given(
    path=st.lists(st.sampled_from([-40.0, -30.0, -20.0, -12.0, 12.0, 20.0, 30.0, 40.0]),
                  min_size=1, max_size=3),
    airspeed=st.floats(1.0, 3.0),
    wind=st.floats(0.0, 0.8),
    angle=st.floats(-180.0, 180.0),
    gust=st.sampled_from([0.0, 0.2]),
    mode=st.sampled_from(["acceleration", "force"]),
    dt=st.sampled_from([0.1, 0.5]),
    seed=st.integers(0, 2**16),
)
def test_random_configs_and_actions_never_yield_nonfinite_obs(
    path, airspeed, wind, angle, gust, mode, dt, seed
):
    try:
        env = AirshipGlideEnv(path=path, airspeed=airspeed, wind_speed=wind,
                              wind_angle_deg=angle, gust_intensity=gust, action_mode=mode,
                              dt=dt, segment_duration=20.0, transition_time=5.0)
    except ValueError:
        return  # an infeasible trim for this airspeed: rejected by validation, fine
    env.action_space.seed(seed)
    obs, _ = env.reset(seed=seed)
    assert np.all(np.isfinite(obs))
    for _ in range(60):
        obs, r, term, trunc, _ = env.step(env.action_space.sample())
        assert np.all(np.isfinite(obs)) and math.isfinite(r)
        if term or trunc:
            break


def test_render_rgb_array_is_an_image():
    env = gym.make(ENV_ID, render_mode="rgb_array")
    env.reset(seed=0)
    for _ in range(5):
        env.step(np.array([0.1, 0.1], dtype=np.float32))
    frame = env.render()
    assert frame.dtype == np.uint8 and frame.ndim == 3 and frame.shape[2] == 3
    assert frame.std() > 0


def test_episode_metrics_report_per_segment_end_errors():
    from airship_gym.evaluation import episode_metrics, run_episode
    from baselines import make_baseline

    env = gym.make(ENV_ID, path=(20.0, -20.0), segment_duration=60.0)
    rec = run_episode(env, make_baseline("pd", env), seed=0)
    m = episode_metrics(env, rec)
    assert len(m["final_glide_angle_error_deg"]) == 2 and len(m["final_speed_error"]) == 2
    assert m["final_glide_angle_error_deg"][0] == pytest.approx(0.0, abs=1e-9)
    assert not m["diverged"] and m["max_abs_action"] <= 1.0
    for key in ("rms_glide_angle_error_deg", "max_path_deviation", "rms_path_deviation",
                "episode_return"):
        assert math.isfinite(m[key])


def test_wind_without_a_start_trim_is_a_construction_error_naming_the_wind():
    """Found by hypothesis: a 40 deg descent at 1 m/s in a 0.8 m/s wind toward 165 deg has
    a ground path steeper than -90 deg, so no trim to start from; reset used to raise."""
    with pytest.raises(ValueError, match=r"wind_speed=0\.796875, wind_angle_deg=165\.0"):
        AirshipGlideEnv(path=(-40.0,), airspeed=1.0, wind_speed=0.796875,
                        wind_angle_deg=165.0)


@pytest.mark.parametrize("mode", ["acceleration", "force"])
def test_observation_entries_follow_the_documented_table(mode):
    """Each observation entry against the class docstring's table, from the step's state and
    info, with non-default scales (the step multiplies by reciprocals: observation_gains)."""
    V, travel, masses, vtravel = 2.3, 4.0, (10.0, 160.0), 0.3
    env = AirshipGlideEnv(airspeed=V, ballast_travel=travel, balloonet_mass_range=masses,
                          ballast_vertical_travel=vtravel, action_mode=mode, wind_speed=0.3)
    env.reset(seed=1)
    rng = np.random.default_rng(0)
    for _ in range(12):
        a = rng.uniform(-1.0, 1.0, env.action_space.shape)
        obs, _, terminated, _, info = env.step(a * (0.05 if mode == "acceleration" else 0.002))
        assert not terminated
    x = dict(zip(env.state_names, info["state"], strict=True))
    m_mid, m_half = sum(masses) / 2, (masses[1] - masses[0]) / 2
    expected = {
        0: x["theta"] / 0.5, 1: x["q"] / 0.1, 2: x["u"] / V, 3: x["w"] / V,
        4: info["airspeed"] / V, 5: info["glide_angle_rad"] / 0.5, 6: x["r_y1"] / travel,
        8: (x["m_q"] - m_mid) / m_half, 10: (x["r_y3"] - env.params.r_y3) / vtravel,
        12: math.radians(info["target_glide_angle_deg"]) / 0.5,
        13: info["target_airspeed"] / V, 17: (x["r_y1"] - info["target_r_y1"]) / travel,
        18: (x["m_q"] - info["target_m_q"]) / m_half, 19: info["path_deviation"] / 20.0,
    }
    if mode == "acceleration":
        expected |= {7: x["rdot_y1"] / 0.5, 9: x["mdot_q"] / 10.0, 11: x["rdot_y3"] / 0.5}
    for index, value in expected.items():
        assert obs[index] == pytest.approx(value, rel=1e-6, abs=1e-6), index
