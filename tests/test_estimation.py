"""The estimators of ``baselines/estimation/``: the filter's algebra against the textbook
(steady-state Riccati gain, a delayed filter equal to the undelayed one shifted), the
finite-difference Jacobians, and per env (PVTOL, glide, 6-DOF) in closed loop with a
baseline acting on the estimate: convergence on the noise-free plant from a wrong estimate,
rms error below the raw measurements' under sensor noise, the current state under a
measurement delay (far below the naive use of the delayed measurement), reproducibility."""

from __future__ import annotations

import math

import gymnasium as gym
import numpy as np
import pytest
import scipy.linalg

import airship_gym  # noqa: F401  (registers the envs)
from baselines import make_baseline
from baselines.estimation import pvtol, sixdof
from baselines.estimation.design import Sensors
from baselines.estimation.glide import glide_design
from baselines.estimation.kalman import (
    difference_transition,
    linear_kalman_filter,
    model_channels,
    model_local,
    model_retract,
)
from baselines.estimation.policy import EstimatedPolicy
from baselines.estimation.simulation import SimulatedSensors, run_episode

PVTOL, GLIDE, SIXDOF = ("airship_gym/PVTOLTrack-v0", "airship_gym/AirshipGlide-v0",
                        "airship_gym/Airship6DOF-v0")  # fmt: skip
CASES = {"pvtol": (PVTOL, "iid-lqr"), "glide": (GLIDE, "pd"), "sixdof": (SIXDOF, "pd-heading")}


def rms(a: np.ndarray) -> np.ndarray:
    return np.sqrt(np.mean(np.square(a), axis=0))


def episode(case: str, steps: int, delay: int = 0, period: int = 1, noise: bool = True,
            seed: int = 0, prior_offset: np.ndarray | None = None, env_kwargs=None,
            estimator=None):  # fmt: skip
    """One closed-loop episode: the case's baseline behind its estimator, simulated sensors
    (``delay`` / ``period`` in control steps; the filter's delay in plant steps)."""
    env_id, name = CASES[case]
    env = gym.make(env_id, **(env_kwargs or {}))
    hold = getattr(env.unwrapped, "hold", 1)
    policy = EstimatedPolicy.from_env(name, env, estimator={"delay": delay * hold,
                                                            **(estimator or {})})  # fmt: skip
    sensors = SimulatedSensors(policy.design, np.random.default_rng(seed + 1), delay, period,
                               noise=noise)  # fmt: skip
    prior = None
    if prior_offset is not None:
        design = policy.design
        prior = model_retract(design.prior, prior_offset, design.model)
    return policy, run_episode(env, policy, sensors, steps, seed=seed, prior=prior)


def measured(policy: EstimatedPolicy, states: np.ndarray) -> np.ndarray:
    """The measured channels' exact values of each state."""
    design = policy.design
    return np.array([model_channels(s, design.model)[design.sensors.idx] for s in states])


def angle_error(a: np.ndarray, policy: EstimatedPolicy) -> np.ndarray:
    """``a`` with the angle channels wrapped to (-pi, pi]."""
    a = a.copy()
    wrap = policy.design.sensors.angle
    a[:, wrap] = (a[:, wrap] + math.pi) % (2 * math.pi) - math.pi
    return a


# ------------------------------------------------------------------ filter algebra
def constant_velocity(dt: float = 0.1):
    F = np.array([[1.0, dt], [0.0, 1.0]])
    B = np.array([[0.5 * dt * dt], [dt]])
    H = np.array([[1.0, 0.0]])
    Q = 0.01 * np.array([[dt**3 / 3, dt**2 / 2], [dt**2 / 2, dt]])
    return F, B, H, Q


def test_linear_filter_is_the_textbook_filter_and_reaches_the_riccati_covariance() -> None:
    F, B, H, Q = constant_velocity()
    R = np.array([[0.04]])
    rng = np.random.default_rng(0)
    f = linear_kalman_filter(F, B, H, Q, [0.2], np.zeros(2), np.eye(2))
    x, P = np.zeros(2), np.eye(2)  # the textbook recursion beside it
    truth = np.array([1.0, -0.5])
    for k in range(400):
        u = np.array([math.sin(0.05 * k)])
        truth = F @ truth + B @ u
        z = H @ truth + 0.2 * rng.standard_normal(1)
        est = f.advance(u, z)
        x, P = F @ x + B @ u, F @ P @ F.T + Q
        K = P @ H.T @ np.linalg.inv(H @ P @ H.T + R)
        x, P = x + K @ (z - H @ x), (np.eye(2) - K @ H) @ P
        np.testing.assert_allclose(est, x, rtol=1e-10, atol=1e-12)
    prior = scipy.linalg.solve_discrete_are(F.T, H.T, Q, R)  # the steady prior covariance
    posterior = prior - prior @ H.T @ np.linalg.inv(H @ prior @ H.T + R) @ H @ prior
    np.testing.assert_allclose(f.covariance, posterior, rtol=1e-8)


def test_a_delayed_filter_is_the_undelayed_one_shifted_and_applies_inputs_when_received() -> None:
    F, B, H, Q = constant_velocity()
    d, du, steps = 7, 3, 120
    rng = np.random.default_rng(1)
    commands = rng.standard_normal((steps, 1))
    applied = np.vstack([np.zeros((du, 1)), commands])[:steps]  # transport delay du
    truth, zs = [np.array([0.3, 0.1])], []
    for k in range(steps):
        zs.append(H @ truth[-1] + 0.1 * rng.standard_normal(1))
        truth.append(F @ truth[-1] + B @ applied[k])
    zs.append(H @ truth[-1])
    plain = linear_kalman_filter(F, B, H, Q, [0.1], np.zeros(2), np.eye(2))
    late = linear_kalman_filter(F, B, H, Q, [0.1], np.zeros(2), np.eye(2), delay=d,
                                input_delay=du)  # fmt: skip
    plain_x, plain_P = [plain.advance(np.zeros(1), zs[0], steps=0).copy()], [plain.covariance]
    # the late filter's first measurement (of x_0) arrives at step d
    for k in range(1, steps + 1):
        plain_x.append(plain.advance(applied[k - 1], zs[k]).copy())
        plain_P.append(plain.covariance.copy())
        # the late filter is handed the command as issued and the measurement of k - d
        current = late.advance(commands[k - 1], zs[k - d] if k >= d else None)
        if k >= d:
            np.testing.assert_allclose(late.x_lag, plain_x[k - d], rtol=1e-10, atol=1e-12)
            np.testing.assert_allclose(late.covariance, plain_P[k - d], rtol=1e-10)
            x = plain_x[k - d]
            for j in range(k - d, k):
                x = F @ x + B @ applied[j]
            np.testing.assert_allclose(current, x, rtol=1e-10, atol=1e-12)


def test_finite_difference_jacobians_are_exact_where_the_step_is_linear_and_converged() -> None:
    m = pvtol.pvtol_model(0.5, 0.01)
    x, u = np.array([0.3, -0.2, 0.1, 0.4, 0.25, -0.3]), np.array([1.2, 0.7])
    fx, F = difference_transition(x, u, m)
    np.testing.assert_array_equal(fx, pvtol.pvtol_step(x, u, m))
    assert F[0, 1] == pytest.approx(0.01, abs=1e-10)  # y' -> y: dt (rounding ~1e-11)
    assert F[4, 5] == pytest.approx(0.01, abs=1e-10) and F[5, 5] == pytest.approx(1, abs=1e-10)
    assert np.all(np.abs(F[:, [0, 2]] - np.eye(6)[:, [0, 2]]) < 1e-10)  # positions enter nowhere
    # against steps 10x larger (truncation error ~h^2): agreement to ~1e-9
    _, F_coarse = difference_transition(x, u, m._replace(fd_steps=np.full(6, 1e-5)))
    assert np.max(np.abs(F - F_coarse)) < 1e-8


def test_sixdof_error_state_moves_rotations_and_differences_invert_them() -> None:
    env = gym.make(SIXDOF)
    design = sixdof.design_for(make_baseline("pd-heading", env), env)
    x = design.prior
    d = np.random.default_rng(2).standard_normal(sixdof.ERROR_DIM) * 0.05
    y = model_retract(x, d, design.model)
    R = y[:9].reshape(3, 3)
    np.testing.assert_allclose(R @ R.T, np.eye(3), atol=1e-14)
    np.testing.assert_allclose(model_local(y, x, design.model), d, rtol=1e-9, atol=1e-12)
    u = design.model_input(np.array([0.1, 0.0, 2.0, 0.0, 0.05]))
    _, F = difference_transition(x, u, design.model)
    coarse = design.model._replace(fd_steps=design.model.fd_steps * 10)
    _, F_coarse = difference_transition(x, u, coarse)
    assert np.max(np.abs(F - F_coarse)) < 1e-6 * max(1.0, np.max(np.abs(F)))


# ------------------------------------------------------------------ per env
WRONG = {  # error-state offsets of the prior, measured and unmeasured channels
    "pvtol": np.array([0.2, 0.3, -0.1, -0.3, 0.05, 0.1]),
    "glide": np.array([0.02, 0.005, 0.1, -0.05, 0.05, 0.0, 0.05, 0.0, 3.0, 1.0, 2.0, -2.0]),
    "sixdof": np.concatenate([[0.03, -0.02, 0.04], [2.0, -2.0, 1.0], [0.1, 0.05, -0.05],
                              [0.005, 0.0, -0.005], [0.05, 0.02, 0.0], [0.03, 0.0, 0.0],
                              [3.0, 0.5]]),
}  # fmt: skip
STEPS = {"pvtol": 1500, "glide": 400, "sixdof": 400}


@pytest.mark.parametrize("case", list(CASES))
def test_converges_to_the_true_state_on_the_noise_free_plant(case: str) -> None:
    _, run = episode(case, STEPS[case], noise=False, prior_offset=WRONG[case])
    error = np.abs(run.error())
    assert not run.terminated
    assert error[0].max() > 0.04  # it starts wrong
    assert error[-1].max() < 1e-4 * error[0].max(), error[-1]


NOISY_STEPS = {"pvtol": 12_000, "glide": 2_400, "sixdof": 1_200}  # a whole PVTOL/glide episode


@pytest.mark.parametrize("case", list(CASES))
def test_sensor_noise_is_reduced_below_the_raw_measurements(case: str) -> None:
    policy, run = episode(case, NOISY_STEPS[case])
    half = len(run.states) // 2
    truth = measured(policy, run.states[half:])
    raw = rms(angle_error(run.measurements[half:] - truth, policy))
    estimated = rms(angle_error(measured(policy, run.estimates[half:]) - truth, policy))
    assert not run.terminated
    assert np.all(estimated < 0.8 * raw), (policy.design.sensors.channels, estimated, raw)
    assert np.median(estimated / raw) < 0.5


SWITCHING = {  # conditions whose states keep moving (a delayed measurement is then wrong)
    "pvtol": {"reference": "maneuver", "switch_time": 10.0},
    "glide": {"segment_duration": 40.0},
    "sixdof": {"segment_duration": 40.0},
}


@pytest.mark.parametrize(("case", "delay", "steps"), [("pvtol", 50, 3000), ("glide", 8, 400),
                                                      ("sixdof", 8, 400)])  # fmt: skip
def test_a_measurement_delay_still_gives_the_current_state(case: str, delay: int,
                                                           steps: int) -> None:  # fmt: skip
    policy, run = episode(case, steps, delay=delay, noise=False, prior_offset=WRONG[case],
                          env_kwargs=SWITCHING[case])  # fmt: skip
    start = len(run.states) // 2
    truth = measured(policy, run.states[start:])
    naive = rms(angle_error(run.measurements[start:] - truth, policy))  # delayed, as if now
    estimated = rms(angle_error(measured(policy, run.estimates[start:]) - truth, policy))
    moving = naive > 1e-6
    assert moving.sum() >= 3 and not run.terminated
    assert np.all(estimated[moving] < 1e-2 * naive[moving]), (estimated, naive)
    assert np.all(estimated < 1e-3 * np.array(policy.design.sensors.std)), estimated


def test_delay_slow_sensor_and_noise_together_on_pvtol() -> None:
    """A 0.2 s measurement delay, one measurement every 0.05 s and sensor noise: the
    estimate of the current state beats the delayed measurement (where one arrived)."""
    kw = {"env_kwargs": {"reference": "maneuver", "switch_time": 10.0}}
    policy, run = episode("pvtol", 3000, delay=20, period=5, **kw)
    arrived = ~np.isnan(run.measurements[:, 0])
    start = len(run.states) // 2
    keep = arrived[start:]
    truth = measured(policy, run.states[start:])
    naive = rms((run.measurements[start:] - truth)[keep])
    estimated = rms(measured(policy, run.estimates[start:]) - truth)
    assert np.all(estimated[:3] < 0.5 * naive[:3]), (estimated, naive)


@pytest.mark.parametrize("case", ["pvtol", "glide"])
def test_runs_are_reproducible_and_use_no_global_random_state(case: str) -> None:
    _, a = episode(case, 300, delay=3, period=2, seed=5)
    np.random.seed(123)  # noqa: NPY002  (the global state, disturbed on purpose)
    np.random.standard_normal(100)  # noqa: NPY002
    _, b = episode(case, 300, delay=3, period=2, seed=5)
    np.testing.assert_array_equal(a.estimates, b.estimates)
    np.testing.assert_array_equal(a.measurements, b.measurements)


@pytest.mark.parametrize("case", list(CASES))
def test_exact_measurements_and_prior_give_the_bare_baselines_actions(case: str) -> None:
    env_id, name = CASES[case]
    env, bare_env = gym.make(env_id), gym.make(env_id)
    policy, bare = EstimatedPolicy.from_env(name, env), make_baseline(name, bare_env)
    env.reset(seed=0)
    obs, _ = bare_env.reset(seed=0)
    state = bare_state = None
    for _ in range(50):
        action, state = policy.predict(policy.design.measure(env.unwrapped.state), state)
        bare_action, bare_state = bare.predict(obs, bare_state)
        np.testing.assert_array_equal(action, bare_action)
        env.step(action)
        obs, *_ = bare_env.step(bare_action)


def test_a_control_period_of_several_plant_steps() -> None:
    """Control every 0.05 s (5 plant steps), a 0.1 s delay (10 plant steps, 2 controls)."""
    kw = {"env_kwargs": {"control_period": 0.05}}
    policy, run = episode("pvtol", 600, delay=2, noise=False, prior_offset=WRONG["pvtol"], **kw)
    assert policy.plant_steps == 5 and policy.design.delay == 10
    assert np.abs(run.error()[-1]).max() < 1e-6


def test_sensors_and_measurements_are_checked() -> None:
    with pytest.raises(ValueError, match="unknown channels"):
        pvtol.pvtol_design(0.5, 0.01, channels=("y", "x"))
    with pytest.raises(ValueError, match="std must be"):
        Sensors(pvtol.CHANNELS, ("y",), (0.0,))
    with pytest.raises(ValueError, match="not measured"):
        pvtol.pvtol_design(0.5, 0.01, std={"y'": 0.1})
    env = gym.make(GLIDE, action_mode="force")
    with pytest.raises(ValueError, match="input u_b"):
        glide_design(env.unwrapped.params, 0.25, action_mode="force", channels=("mdot_q",),
                     prior=env.unwrapped.starts.mean_wind(0))  # fmt: skip
    policy = EstimatedPolicy.from_env("iid-lqr", gym.make(PVTOL))
    with pytest.raises(ValueError, match="measurement must have shape"):
        policy.predict(np.zeros(3))


def test_a_batch_of_measurements_is_each_env_on_its_own() -> None:
    envs = [gym.make(PVTOL) for _ in range(2)]
    policy = EstimatedPolicy.from_env("iid-lqr", envs[0])
    rng = np.random.default_rng(3)
    for i, env in enumerate(envs):
        env.reset(seed=i)
    z = np.array([policy.design.measure(e.unwrapped.state, rng) for e in envs])
    actions, states = policy.predict(z, None, np.array([True, True]))
    for i in range(2):
        alone, _ = policy.predict(z[i], None)
        np.testing.assert_array_equal(actions[i], alone)
    assert len(states) == 2 and states[0].filter is not states[1].filter
