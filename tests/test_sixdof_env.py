"""Airship6DOF-v0: API conformance, fixed point, planar consistency, fast path, validation."""

import math
import pickle
from dataclasses import replace

import gymnasium as gym
import numpy as np
import pytest
from env_options import option_sets

import airship_gym  # noqa: F401  (registers the envs)
from airship_gym.airship import sixdof as sd
from airship_gym.airship.parameters import TABLE1
from airship_gym.airship.path_3d import build_path_3d, path_deviation_3d
from airship_gym.airship.sixdof_rates import (
    force_form_rates,
    sixdof_constants,
    transformed_rates,
)
from airship_gym.envs.airship_6dof import Airship6DOFEnv
from airship_gym.integrators import rk4_step
from airship_gym.wind import body_wind_3d

ENV_ID = "airship_gym/Airship6DOF-v0"
OPTION_SETS = option_sets(ENV_ID)
SHORT = {"segment_duration": 30.0, "transition_time": 5.0}





@pytest.mark.parametrize("kwargs", [{}, {"wind_speed": 0.5, "wind_heading_deg": 120.0},
                                    {"headings_deg": (-100.0, 0, 0, 0)}])
def test_yawed_equilibrium_is_fixed_point_for_60_s(kwargs):
    env = gym.make(ENV_ID, **kwargs)
    _, info0 = env.reset(seed=0)
    assert info0["glide_angle_deg"] == pytest.approx(20.0, abs=1e-9)
    assert info0["airspeed"] == pytest.approx(2.0, abs=1e-12)
    zero = np.zeros(env.action_space.shape, dtype=np.float32)
    for _ in range(round(60.0 / env.unwrapped.dt)):
        _, _, terminated, truncated, info = env.step(zero)
        assert not (terminated or truncated)
    dyn = np.r_[0:9, 12:26]  # everything but the inertial position
    np.testing.assert_allclose(info["state"][dyn], info0["state"][dyn], atol=1e-9)
    assert abs(info["glide_angle_error_deg"]) < 1e-8 and abs(info["heading_error_deg"]) < 1e-8
    assert info["path_deviation"] < 1e-6


def _planar_and_6dof_runs(substeps: int) -> tuple[dict, dict]:
    """Same small random ballast/balloonet actions in AirshipGlide-v0 and (headings 0)
    Airship6DOF-v0 for 30 s; the last infos."""
    kw = {"path": (20.0, -20.0), "substeps": substeps, **SHORT}
    glide = gym.make("airship_gym/AirshipGlide-v0", **kw)
    six = gym.make(ENV_ID, headings_deg=(0.0, 0.0), **kw)
    glide.reset(seed=0)
    six.reset(seed=0)
    rng = np.random.default_rng(0)
    for _ in range(120):
        a = rng.uniform(-0.02, 0.02, 2).astype(np.float32)
        ig = glide.step(a)[-1]
        i6 = six.step(np.array([a[0], 0.0, a[1], 0.0, 0.0], dtype=np.float32))[-1]
    return ig, i6


def _planar_difference(ig: dict, i6: dict) -> float:
    g, s = ig["state"], i6["state"]
    # glide transformed state: theta q u w r_y1 r_y3 rdot_y1 rdot_y3 m_q mdot_q b1 b3
    return float(np.max(np.abs(s[[16, 12, 14, 18, 20, 21, 23, 24, 25, 9, 11]]
                               - g[[1, 2, 3, 4, 5, 6, 7, 8, 9, 10, 11]])))


def test_straight_glide_matches_the_planar_glide_env():
    """Headings 0, no lateral input: the 6-DOF env reproduces AirshipGlide-v0.

    The right-hand sides agree to round-off (tests/test_airship_sixdof.py); the trajectories
    differ only by RK4's truncation error, which depends on the coordinates (R integrated as
    a matrix vs theta as an angle): O(h^4), so halving the step divides it by ~16.
    """
    ig, i6 = _planar_and_6dof_runs(1)
    diff1 = _planar_difference(ig, i6)
    assert diff1 < 1e-6
    assert _planar_difference(*_planar_and_6dof_runs(2)) < diff1 / 8.0
    s = i6["state"]
    assert i6["pitch_deg"] == pytest.approx(math.degrees(ig["state"][0]), abs=1e-5)
    np.testing.assert_array_equal(s[[10, 13, 15, 17, 19, 22]], 0.0)
    for key in ("glide_angle_deg", "airspeed"):
        assert i6[key] == pytest.approx(ig[key], abs=1e-6)
    assert i6["path_deviation"] == pytest.approx(abs(ig["path_deviation"]), abs=1e-5)


@pytest.mark.parametrize("kwargs", OPTION_SETS[:4])
def test_seeded_episodes_are_deterministic(kwargs):
    def rollout(seed):
        env = gym.make(ENV_ID, **kwargs)
        env.action_space.seed(seed)
        obs, _ = env.reset(seed=seed)
        out = [obs]
        for _ in range(60):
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
    a = np.array([0.01, -0.01, 0.01, 0.0, 0.05], dtype=np.float32)  # stays in the envelope
    for _ in range(10):
        assert not env.step(a)[2]
    clone = pickle.loads(pickle.dumps(env))
    for _ in range(10):
        o1, r1, term1, trunc1, _ = env.step(a)
        o2, r2, term2, trunc2, _ = clone.step(a)
        np.testing.assert_array_equal(o1, o2)
        assert (r1, term1, trunc1) == (r2, term2, trunc2) == (r1, False, False)


@pytest.mark.parametrize(
    ("kwargs", "field"),
    [
        ({"path": (20.0, 5.0), "headings_deg": (0, 0)}, r"path\[1\]"),
        ({"path": ()}, "path"),
        ({"headings_deg": (0.0, 30.0)}, "headings_deg"),
        ({"headings_deg": (0.0, 30.0, math.nan, 0.0)}, r"headings_deg\[2\]"),
        ({"airspeed": 0.0}, "airspeed"),
        ({"transition_time": 0.0}, "transition_time"),
        ({"wind_speed": -0.1}, "wind_speed"),
        ({"wind_heading_deg": math.inf}, "wind_heading_deg"),
        ({"gust_kind": "karman"}, "gust_kind"),
        ({"dt": 0.0}, "dt"),
        ({"substeps": 1.5}, "substeps"),
        ({"ballast_axes": 1}, "ballast_axes"),
        ({"thrust": "yes"}, "thrust"),
        ({"thrust": True, "max_thrust": -1.0}, "max_thrust"),
        ({"max_rudder_deg": 60.0}, "max_rudder_deg"),
        ({"max_elevator_deg": 0.0}, "max_elevator_deg"),
        ({"ballast_travel": 0.5}, r"path\[0\].*ballast_travel"),
        ({"ballast_lateral_travel": 0.0}, "ballast_lateral_travel"),
        ({"balloonet_mass_range": (60.0, 150.0)}, r"path\[0\].*balloonet_mass_range"),
        ({"max_abs_roll_deg": 0.0}, "max_abs_roll_deg"),
        ({"params": {"m_y": -1.0}}, "m_y"),
        ({"render_mode": "ansi"}, "render_mode"),
    ],
)
def test_bad_kwargs_name_the_field(kwargs, field):
    with pytest.raises(ValueError, match=field):
        Airship6DOFEnv(**kwargs)


@pytest.mark.parametrize("bad", [[math.nan, 0, 0, 0, 0], [0, 0, 0, 0, math.inf], [0.0, 0.0]])
def test_bad_action_raises_value_error(bad):
    env = gym.make(ENV_ID)
    env.reset(seed=0)
    with pytest.raises(ValueError, match="action"):
        env.unwrapped.step(np.array(bad))


def test_action_map_and_clipping():
    env = Airship6DOFEnv(ballast_axes=3, thrust=True)
    env.reset(seed=0)
    info = env.step(np.array([7.0, -3.0, 0.0, 0.0, 0.0, 1.0, 0.0]))[-1]
    assert info["control"][:2] == (env.control_bounds[0], -env.control_bounds[1])
    u = env.model_inputs((1.0, 2.0, 3.0, 4.0, 0.1, 0.2, 30.0))
    assert u == (0.2, 0.0, 0.4, 0.0, 30.0, 0.0, 0.0, 1.0, 2.0, 3.0, 4.0)
    np.testing.assert_allclose(env.control_to_action(env.action_to_control([[0.3, -0.5] * 3
                                                                             + [0.1]])),
                               [[0.3, -0.5] * 3 + [0.1]], rtol=1e-6)


LEARNING_SCALES = (0.2, 0.05, 2.0, math.radians(20.0), math.radians(10.0))


def test_action_scale_sets_the_command_of_a_unit_action_saturated_at_the_bounds():
    env = Airship6DOFEnv(action_scale=(*LEARNING_SCALES[:4], 1.0))  # rudder scale > bound
    env.reset(seed=0)
    info = env.step(np.array([1.0, -0.5, 1.0, -1.0, 1.0], np.float32))[-1]
    expected = (0.2, -0.025, 2.0, -math.radians(20.0), env.control_bounds[4])
    np.testing.assert_allclose(info["control"], expected, rtol=1e-7)
    np.testing.assert_allclose(env.action_to_control([1.0, -0.5, 1.0, -1.0, 1.0]), expected,
                               rtol=1e-7)
    np.testing.assert_allclose(env.control_to_action([0.1, 0.0, -1.0, 0.0, 0.0]),
                               [0.5, 0.0, -0.5, 0.0, 0.0], rtol=1e-6)
    with pytest.raises(ValueError, match="action_scale must have 5 entries"):
        Airship6DOFEnv(action_scale=(1.0,) * 6)


def test_action_scale_lets_random_exploration_survive():
    """Uniform random actions leave the ballast travel within seconds at the bounds' scale
    (5 m/s^2); at the learning scales the airship flies on ten times as long."""

    def mean_length(**kwargs):
        env, rng, lengths = Airship6DOFEnv(**kwargs), np.random.default_rng(0), []
        for seed in range(5):
            env.reset(seed=seed)
            n, done = 0, False
            while not done:
                a = rng.uniform(-1, 1, env.action_space.shape).astype(np.float32)
                done = any(env.step(a)[2:4])
                n += 1
            lengths.append(n)
        return float(np.mean(lengths))

    assert mean_length(action_scale=LEARNING_SCALES) > 5.0 * mean_length()


def test_episode_duration_truncates_and_charges_the_time_left_to_its_end():
    env = Airship6DOFEnv(episode_duration=10.1)
    env.reset(seed=0)
    zero = np.zeros(5, np.float32)
    for _ in range(40):
        assert not any(env.step(zero)[2:4])
    *_, terminated, truncated, info = env.step(zero)
    assert truncated and not terminated and info["time"] == pytest.approx(10.25)
    with pytest.raises(ValueError, match="episode_duration must be >= dt"):
        Airship6DOFEnv(episode_duration=0.1)
    assert Airship6DOFEnv(episode_duration=1e5)._n_steps == Airship6DOFEnv()._n_steps


def test_reward_kernels_and_trim_cost_are_the_glide_terms():
    """From one off-trim state and action: the kernels add ``dt (exp(-|e_xi|/tol) +
    exp(-|e_V|/tol))`` and the trim cost takes ``dt w sixdof_trim_cost``: the glide's of
    observations 26-27 plus the heading error over 180 deg."""
    z = Airship6DOFEnv(headings_deg=(10.0, 30.0, 60.0, 90.0)).trim_state()  # 10 deg off
    z[18] += 0.3  # ballast off its trim
    a = np.array([0.1, 0.0, -0.2, 0.0, 0.0], np.float32)
    shaped = {"reward_angle_tolerance_deg": 1.0, "reward_speed_tolerance": 0.05,
              "reward_trim_weight": 2.0}
    rewards, infos = {}, {}
    for name, kw in (("plain", {}), ("shaped", shaped)):
        env = Airship6DOFEnv(**kw)
        env.reset(seed=0, options={"state": z})
        _, rewards[name], *_, infos[name] = env.step(a)
    info, dt, m_half = infos["shaped"], 0.25, 75.0
    kernels = (math.exp(-abs(info["glide_angle_error_deg"]) / 1.0)
               + math.exp(-abs(info["airspeed_error"]) / 0.05))
    trim = (min(abs(info["state"][18] - info["target_r_y1"]) / 3.0, 1.0)
            + min(abs(info["state"][24] - info["target_m_q"]) / m_half, 1.0)
            + abs(info["heading_error_deg"]) / 180.0)
    assert trim > 0.05 and abs(info["heading_error_deg"]) > 5.0
    assert rewards["shaped"] - rewards["plain"] == pytest.approx(dt * (kernels - 2.0 * trim),
                                                                 rel=1e-9, abs=1e-12)


WIND_RANGES = {"wind_speed_range": (0.1, 0.5), "wind_angle_range_deg": (0.0, 90.0),
               "wind_heading_range_deg": (-180.0, 180.0)}


def test_wind_ranges_fly_each_episode_in_a_mean_wind_drawn_from_the_seed():
    """An episode of the ranges is, bit for bit, the episode of the env built in the wind
    it drew (path, start trim and all); the draws repeat with the seed and lie in the
    ranges."""
    env = Airship6DOFEnv(**WIND_RANGES, **SHORT)
    winds = []
    for seed in (3, 3, 4):
        obs, _ = env.reset(seed=seed)
        w = env.wind
        winds.append((w.speed, w.angle_deg, w.heading_deg))
        fixed = Airship6DOFEnv(wind_speed=w.speed, wind_angle_deg=w.angle_deg,
                               wind_heading_deg=w.heading_deg, **SHORT)
        np.testing.assert_array_equal(fixed.reset(seed=seed)[0], obs)
        action = np.array([0.05, 0.0, -0.05, 0.0, 0.1], np.float32)
        for _ in range(20):
            np.testing.assert_array_equal(fixed.step(action)[0], env.step(action)[0])
    assert winds[0] == winds[1] != winds[2]
    for speed, angle, heading in winds:
        assert 0.1 <= speed <= 0.5 and 0.0 <= angle <= 90.0 and -180.0 <= heading <= 180.0
    with pytest.raises(ValueError, match="wind_heading_range_deg is the single env's only"):
        gym.make_vec(ENV_ID, num_envs=2, vectorization_mode="vector_entry_point",
                     wind_heading_range_deg=(0.0, 90.0))


def test_divergence_terminates_with_diverged_flag():
    env = Airship6DOFEnv()
    env.reset(seed=0)
    z = env.state
    z[12] = 1e200  # absurd forward speed (beyond options["state"]): the dynamic pressure
    env._state = z.tolist()  # overflows
    obs, reward, terminated, truncated, info = env.step(np.zeros(5, dtype=np.float32))
    assert terminated and not truncated and info["diverged"]
    assert np.all(np.isfinite(obs)) and math.isfinite(reward)
    assert reward < -4.0 * (env.schedule.duration - env.time)


def test_leaving_envelope_terminates_and_costs_more_than_flying_on():
    env = Airship6DOFEnv(**SHORT)
    env.reset(seed=0)
    total, terminated = 0.0, False
    while not terminated:
        _, r, terminated, truncated, info = env.step(np.array([0, 1.0, 0, 0, 0], np.float32))
        total += r
        assert not truncated
    assert not info["diverged"] and abs(info["state"][19]) > env.ballast_lateral_travel
    assert total < -4.0 * env.schedule.duration + 1.0


@pytest.mark.parametrize("munk", ["air-relative", "paper"])
def test_compiled_rates_are_the_numpy_rhs_at_random_states(munk):
    """The env's compiled rates (sixdof_rates, COMPILED_MATH) and the public numpy rhs (the
    same source on columns, ARRAY_MATH) at random states, inputs and uniform winds."""
    from airship_gym.airship.aerodynamics import COMPILED_MATH

    params = replace(TABLE1, wind_munk_moment=munk, r_p=(-3.0, 0.2, 1.0))
    c = sixdof_constants(params)
    rng = np.random.default_rng(2)
    for _ in range(10):
        x = sd.make_state(params, rpy=rng.uniform(-1.0, 1.0, 3), V=rng.normal(size=3) + 1.5,
                          Omega=rng.normal(size=3) * 0.1,
                          r_y=rng.normal(size=3) + np.array([0.0, 0.0, 2.5]),
                          rdot_y=rng.normal(size=3) * 0.1, m_q=70.0)
        u, W = rng.normal(size=11), rng.normal(size=6)
        wind = body_wind_3d(W, sd.attitude(x), x[15:18])
        z = sd.to_transformed_state(x, params, mdot_q=0.3)
        compiled = transformed_rates(z, tuple(u), c, tuple(wind), True, True, COMPILED_MATH)
        np.testing.assert_allclose(compiled, sd.transformed_sixdof_rhs(z, u, params, wind),
                                   rtol=1e-13, atol=1e-13)
        compiled = force_form_rates(x, tuple(u), c, tuple(wind), True, True, COMPILED_MATH)
        np.testing.assert_allclose(compiled, sd.sixdof_rhs(x, u, params, wind),
                                   rtol=1e-13, atol=1e-13)


@pytest.mark.parametrize("kwargs", [{}, {"wind_speed": 0.4, "gust_intensity": 0.2}])
def test_env_step_is_rk4_of_the_numpy_rhs(kwargs):
    """Each compiled step equals the generic RK4 of the public numpy rhs in the env's wind,
    then the SO(3) projection (sixdof_step's rule), to round-off."""
    env = Airship6DOFEnv(**kwargs)
    env.reset(seed=4)
    rng = np.random.default_rng(1)
    for _ in range(20):
        a = rng.uniform(-0.3, 0.3, env.action_space.shape)
        z0, t0 = env.state, env.time
        u = np.asarray(env.model_inputs(tuple(np.clip(a, -1, 1) * env.control_bounds)))
        env.step(a)

        def f(t, z, u=u):
            return sd.transformed_sixdof_rhs(
                z, u, env.params, body_wind_3d(np.asarray(env.wind_sample(t)), sd.attitude(z),
                                               z[15:18]))

        expected = sd.renormalize_attitude(rk4_step(f, t0, z0, env.dt, env.substeps))
        np.testing.assert_allclose(env.state, expected, rtol=1e-11, atol=1e-11)


def test_attitude_stays_orthonormal_over_an_episode_with_turns():
    from baselines import make_baseline

    env = Airship6DOFEnv(**SHORT)
    obs, _ = env.reset(seed=0)
    policy, state = make_baseline("pd-heading", env), None
    for _ in range(400):  # three +30 deg turns, the episode does not end
        action, state = policy.predict(obs, state)
        obs, _, terminated, truncated, info = env.step(action)
        assert not (terminated or truncated)
    assert info["heading_deg"] == pytest.approx(90.0, abs=5.0)
    R = info["state"][:9].reshape(3, 3)
    assert np.max(np.abs(R.T @ R - np.eye(3))) < 1e-12


def test_path_deviation_components():
    path = build_path_3d((20.0, -20.0), (0.0, 90.0), 2.0, 10.0, 5.0, TABLE1)
    legs = path.legs
    x0, y0, z0, dx, dy, dz = legs[0]
    mid = np.array([x0 + dx / 2, y0 + dy / 2, z0 + dz / 2])
    d = path_deviation_3d(*(mid + np.array([0.0, 3.0, 0.0])), legs)  # 3 m to starboard (east)
    assert d.distance == pytest.approx(3.0) and d.lateral == pytest.approx(3.0)
    assert d.vertical == pytest.approx(0.0, abs=1e-12) and d.leg == 0
    d = path_deviation_3d(*(mid + np.array([0.0, 0.0, -2.0])), legs)  # 2 m up (b3 down)
    assert d.vertical > 0 and d.lateral == pytest.approx(0.0, abs=1e-12)
    assert d.distance == pytest.approx(2.0 * np.cos(np.radians(20.0)))
    end = np.array(path.vertices[-1])
    assert path_deviation_3d(*end, legs).distance == pytest.approx(0.0, abs=1e-12)
    psi, rate, _ = path.planned_heading(10.0 + 2.5)  # mid-turn
    assert psi == pytest.approx(np.radians(45.0)) and rate > 0


def test_render_rgb_array_is_an_image():
    env = gym.make(ENV_ID, render_mode="rgb_array")
    env.reset(seed=0)
    for _ in range(5):
        env.step(np.array([0.1, 0.1, 0.1, 0.0, 0.2], dtype=np.float32))
    frame = env.render()
    assert frame.dtype == np.uint8 and frame.ndim == 3 and frame.shape[2] == 3
    assert frame.std() > 0


def test_vector_env_runs():
    envs = gym.make_vec(ENV_ID, num_envs=2, vectorization_mode="sync")
    obs, _ = envs.reset(seed=0)
    assert obs.shape == (2, 30)
    obs, *_ = envs.step(np.zeros((2, 5), dtype=np.float32))
    assert np.all(np.isfinite(obs))
