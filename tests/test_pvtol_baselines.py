"""PVTOL baselines: the paper's gains, the coordinate transform, the IID, closed-loop facts."""

import math

import gymnasium as gym
import numpy as np
import pytest

import airship_gym  # noqa: F401
from airship_gym.evaluation import evaluate
from airship_gym.pvtol.dynamics import pvtol_rhs
from airship_gym.pvtol.references import CircleReference
from airship_gym.registry import analytic_baselines
from baselines import make_baseline
from baselines.pvtol_coordinates import (
    PAPER_LQR_GAIN,
    error_coordinates,
    error_dynamics,
    inputs_from_pseudo_controls,
    lqr_design,
    pseudo_controls,
)
from baselines.pvtol_ideal_internal_dynamics import (
    ExactInternalDynamics,
    StableSystemCenter,
    linear_steady_state,
)

ENV_ID = "airship_gym/PVTOLTrack-v0"
PVTOL_BASELINES = analytic_baselines(ENV_ID)
"""The registry's analytic PVTOL baselines (the MPCs have tests of their own)."""


def test_lqr_gain_matches_paper():
    np.testing.assert_allclose(lqr_design(0.5).gain, PAPER_LQR_GAIN, atol=5e-5)


def test_lqr_redesign_is_stabilizing_for_other_epsilons():
    for eps in (0.2, 0.9):
        d = lqr_design(eps)
        assert np.all(np.linalg.eigvals(d.a - d.b @ d.gain[None, :]).real < 0)


def test_inputs_invert_pseudo_controls():
    v = np.array([0.3, -0.2])
    u = inputs_from_pseudo_controls(v, 0.4, -0.01, 0.02, 0.5)
    np.testing.assert_allclose(pseudo_controls(u, 0.4, -0.01, 0.02, 0.5), v, atol=1e-14)


@pytest.mark.parametrize("seed", [0, 1, 2])
def test_error_dynamics_match_chain_rule_of_coordinates(seed):
    """d/dt of eq (12) along eq (5) equals eq (14) with v from eq (13)."""
    rng = np.random.default_rng(seed)
    eps = 0.5
    ref = CircleReference(radius=1.0, omega=0.3)
    x = rng.normal(size=6) * np.array([1, 1, 1, 1, 0.5, 1])
    u = np.array([1.0 + rng.normal() * 0.3, rng.normal()])
    t, h = float(rng.uniform(0, 20)), 1e-5

    def coords(tt, xx):
        s = ref.sample(tt)
        e, eta = error_coordinates(xx, s.y[:2], s.z[:2], eps)
        return np.concatenate([e, eta])

    xdot = pvtol_rhs(x, u, eps)
    numeric = (coords(t + h, x + h * xdot) - coords(t - h, x - h * xdot)) / (2 * h)
    s = ref.sample(t)
    e, eta = error_coordinates(x, s.y[:2], s.z[:2], eps)
    v = pseudo_controls(u, x[4], s.y[2], s.z[2], eps)
    e_dot, eta_dot = error_dynamics(e, eta, v, s.y[2], s.z[2], eps)
    np.testing.assert_allclose(numeric, np.concatenate([e_dot, eta_dot]), atol=1e-8)


def test_ssc_filter_reproduces_linear_steady_state_of_eq19():
    eps, dt = 0.5, 0.01
    ref = CircleReference(radius=1.0, omega=0.3)
    ssc = StableSystemCenter(eps, dt, forcing="linear", init="zero")
    state, t = None, 0.0
    for k in range(3000):
        t = k * dt
        eta_d, state = ssc.update(state, t, ref.sample(t))
    s = ref.sample(t)
    expected, _ = linear_steady_state(s.y[2], s.y[3], s.omega, eps)
    np.testing.assert_allclose(eta_d, expected, atol=1e-7)
    assert np.max(np.abs(expected)) > 0.05  # a non-trivial response


def test_exact_iid_is_a_bounded_solution_of_the_internal_dynamics():
    eps = 0.5
    ref = CircleReference(radius=1.0, omega=0.1)
    iid = ExactInternalDynamics(ref, eps)
    for t in (3.0, 17.0, 50.0):
        s = ref.sample(t)
        d = iid.derivatives(t, s, order=2)
        rhs = s.y[2] * math.cos(d[0]) + (1 + s.z[2]) * math.sin(d[0])
        assert abs(eps * d[2] - rhs) < 1e-12  # eps eta'' = y'' cos + (1 + z'') sin
    period = 2 * math.pi / 0.1
    s = ref.sample(5.0)
    assert abs(iid.derivatives(5.0, s)[0] - iid.derivatives(5.0 + period, s)[0]) < 1e-12


@pytest.fixture(scope="module")
def circle_results():
    return {
        name: evaluate(ENV_ID, lambda env, n=name: make_baseline(n, env),
                       env_kwargs={"reference": "circle"}, window=(80.0, 120.0))["mean"]
        for name in PVTOL_BASELINES
    }


def test_nobody_diverges_on_the_nominal_circle(circle_results):
    for name, m in circle_results.items():
        assert m["diverged"] == 0.0, name
        assert m["rms_error_y"] < 0.05 and m["rms_error_z"] < 1e-3, name


def test_iid_lqr_steady_error_much_smaller_than_zero_iid(circle_results):
    assert circle_results["zero-iid-lqr"]["rms_error_y"] > 0.01  # Sim 1: steady Y error
    assert circle_results["iid-lqr"]["rms_error_y"] < circle_results["zero-iid-lqr"][
        "rms_error_y"] / 100


def test_exact_iid_lqr_much_smaller_than_iid_lqr(circle_results):
    assert circle_results["exact-iid-lqr"]["rms_error_y"] < 1e-7
    assert circle_results["exact-iid-lqr"]["rms_error_y"] < circle_results["iid-lqr"][
        "rms_error_y"] / 100


def test_flatness_tracks_the_physical_output_exactly(circle_results):
    # default flat reference: the flat image of the exact IID trajectory
    assert circle_results["flatness"]["rms_error_y"] < 1e-5


def test_flatness_on_the_flat_output_keeps_the_eps_sin_phi_offset():
    # MDP 1996 reading: the flat output tracks exactly, y - y_d = eps sin(phi) ~ 5e-3 remains
    m = evaluate(ENV_ID, lambda env: make_baseline("flatness", env, flat_reference="output"),
                 env_kwargs={"episode_duration": 40.0}, window=(30.0, 40.0))["mean"]
    assert 1e-3 < m["rms_error_y"] < 0.006


def _observations(n=40):
    env = gym.make(ENV_ID)
    obs, _ = env.reset(seed=0)
    policy = make_baseline("iid-lqr", env)
    out, state = [obs], None
    for _ in range(n):
        a, state = policy.predict(obs, state)
        obs, *_ = env.step(a)
        out.append(obs)
    env.close()
    return env, out


@pytest.mark.parametrize("name", PVTOL_BASELINES)
def test_batched_predict_equals_single_predict(name):
    env, obs = _observations()
    policy = make_baseline(name, env)
    batch = np.stack([obs[0], obs[10], obs[20]])
    states, singles = None, [None, None, None]
    for _ in range(3):
        actions, states = policy.predict(batch, states)
        for i in range(3):
            a, singles[i] = policy.predict(batch[i], singles[i])
            np.testing.assert_array_equal(actions[i], a)


@pytest.mark.parametrize("name", PVTOL_BASELINES)
def test_episode_start_resets_controller_state(name):
    env, obs = _observations()
    policy = make_baseline(name, env)
    fresh, _ = policy.predict(obs[0])
    state = None
    for o in obs[:30]:
        _, state = policy.predict(o, state)
    again, _ = policy.predict(obs[0], state, episode_start=np.array([True]))
    np.testing.assert_array_equal(fresh, again)


def test_model_epsilon_mismatch_option():
    env = gym.make(ENV_ID, epsilon=0.8)
    nominal = make_baseline("iid-lqr", env)
    fixed = make_baseline("iid-lqr", env, model_epsilon=0.5)
    assert nominal.epsilon == 0.8 and fixed.epsilon == 0.5 and fixed.plant_epsilon == 0.8
    np.testing.assert_allclose(fixed.lqr.gain, PAPER_LQR_GAIN, atol=5e-5)
    obs, _ = env.reset(seed=0)
    assert not np.allclose(nominal.predict(obs)[0], fixed.predict(obs)[0])
    env.close()


@pytest.mark.parametrize(("value", "error"), [("0.5", TypeError), (0.0, ValueError),
                                              (11.0, ValueError), (float("nan"), ValueError)])
def test_model_epsilon_is_checked_by_the_envs_rule(value, error):
    env = gym.make("airship_gym/PVTOLTrack-v0")
    with pytest.raises(error, match=r"model_epsilon must be"):
        make_baseline("iid-lqr", env, model_epsilon=value)
