"""The divergence rule (:mod:`airship_gym.divergence`): a blowing-up step terminates with
``info["diverged"]``, the last finite observation and finite ``info`` numbers, in every env
and vector env; the longest valid episode and extreme valid configurations, flown by the
baselines and by random actions, are never flagged."""

from __future__ import annotations

import math
from typing import Any

import gymnasium as gym
import numpy as np
import pytest

import airship_gym  # noqa: F401  (registers the envs)
from airship_gym import divergence
from airship_gym.envs.airship_6dof import Airship6DOFEnv
from airship_gym.envs.airship_glide import AirshipGlideEnv
from airship_gym.envs.airship_glide_vector import AirshipGlideVectorEnv
from airship_gym.envs.pvtol_track import PVTOLTrackEnv
from airship_gym.evaluation import run_episode
from airship_gym.tasks import glide, sixdof
from baselines import make_baseline

# one control step of 10 s in 4 RK4 steps of 2.5 s: far too long for the airship's fast
# modes, the integration blows up within the first step
BLOW_UP = {"dt": 10.0, "segment_duration": 20.0, "transition_time": 10.0, "substeps": 4}
BLOW_UP_CASES = [{}, {"gust_intensity": 0.5, "action_scale": (5.0, 50.0)},
                 {"action_mode": "force"}]


def finite_numbers(info: dict[str, Any]) -> bool:
    """Every number in ``info`` (scalars, tuples, arrays) is finite."""
    for value in info.values():
        arr = np.asarray(value)
        if arr.dtype.kind in "fiu" and not np.all(np.isfinite(arr)):
            return False
    return True


def test_within_is_the_rule() -> None:
    lim = (1.0, math.inf)
    assert divergence.within((0.5, 1e300), lim)
    assert not divergence.within((1.0, 0.0), lim)  # the bound itself is beyond
    assert not divergence.within((0.0, math.inf), lim)  # an infinite limit: finite only
    assert not divergence.within((math.nan, 0.0), lim)


@pytest.mark.parametrize("kwargs", BLOW_UP_CASES)
def test_blowing_up_glide_step_terminates_diverged_with_finite_info(kwargs: dict) -> None:
    env = AirshipGlideEnv(**BLOW_UP, **kwargs)
    obs0, info0 = env.reset(seed=0)
    obs, reward, terminated, truncated, info = env.step(-np.ones(env.action_space.shape))
    assert terminated and not truncated and info["diverged"]
    assert np.array_equal(obs, obs0) and math.isfinite(reward)
    assert finite_numbers(info)
    assert info["state"].tolist() == info0["state"].tolist()  # the last state that held


@pytest.mark.parametrize("kwargs", BLOW_UP_CASES)
def test_blowing_up_glide_vector_step_is_the_single_envs(kwargs: dict) -> None:
    envs = AirshipGlideVectorEnv(2, **BLOW_UP, **kwargs)
    single = AirshipGlideEnv(**BLOW_UP, **kwargs)
    obs0, _ = envs.reset(seed=0)
    single.reset(seed=0)
    a = np.zeros(envs.action_space.shape)
    a[0] = -1.0
    obs, reward, terminated, _, info = envs.step(a)
    obs1, reward1, *_ = single.step(a[0])
    assert terminated[0] and info["diverged"][0]
    np.testing.assert_array_equal(obs[0], obs0[0])
    np.testing.assert_array_equal(obs[0], obs1)
    assert reward[0] == pytest.approx(reward1, rel=1e-12)
    assert finite_numbers(info)


@pytest.mark.parametrize("quantity", [1, 2, 3, 6])  # q, u, w, r_y1'
def test_glide_state_beyond_a_bound_is_diverged(quantity: int) -> None:
    """Each rate, speed and ballast velocity has its bound (a finite state beyond it is
    diverged: ``within_limits`` on the kept state's quantities)."""
    x = list(AirshipGlideEnv().start_state())
    r_y3 = AirshipGlideEnv().params.r_y3
    assert glide.within_limits(tuple(x), 0.0, 100.0, r_y3, 0.0)
    x[quantity] = 2.0 * divergence.SPEED_LIMIT
    assert not glide.within_limits(tuple(x), 0.0, 100.0, r_y3, 0.0)
    assert not glide.within_limits(tuple(AirshipGlideEnv().start_state()), 0.0, 100.0, r_y3,
                                   2.0 * divergence.PATH_DISTANCE_LIMIT)


def test_sixdof_quantities_have_their_bounds() -> None:
    env = Airship6DOFEnv()
    env.reset(seed=0)
    z = list(env.state)
    assert not sixdof.diverged(z, env.task)
    for i, limit in ((12, divergence.SPEED_LIMIT), (16, divergence.ANGULAR_RATE_LIMIT),
                     (24, divergence.MASS_LIMIT)):
        bad = list(z)
        bad[i] = 1.01 * limit
        assert sixdof.diverged(bad, env.task)
    bad = list(z)
    bad[9] = 1e300  # a position is only measured from the path
    assert not sixdof.diverged(bad, env.task)
    assert sixdof.off_path({"path_deviation": 1e300})


def test_sixdof_step_beyond_a_bound_terminates_diverged() -> None:
    env = Airship6DOFEnv()
    obs0, _ = env.reset(seed=0)
    z = env.state
    z[15] = 0.999 * divergence.ANGULAR_RATE_LIMIT  # rolling at the bound: beyond it next
    env._state = z.tolist()
    obs, reward, terminated, _, info = env.step(np.zeros(5))
    assert terminated and info["diverged"] and math.isfinite(reward)
    assert np.array_equal(obs, obs0) and finite_numbers(info)


def test_pvtol_positions_are_measured_from_the_reference() -> None:
    """The PVTOL bound is on the tracking error, not on the position."""
    from airship_gym.tasks import pvtol

    far = (2e6, 0.0, -3e6, 0.0, 0.0, 0.0)
    assert pvtol.within_limits(far, 2e6 - 1.0, -3e6 + 1.0)
    assert not pvtol.within_limits(far, 0.0, 0.0)
    assert not pvtol.within_limits((0.0, 1e6, 0.0, 0.0, 0.0, 0.0), 0.0, 0.0)


# ------------------------------------------------------------------ valid episodes
def random_episode(env: gym.Env, seed: int, steps: int | None = None) -> list[dict]:
    """Uniform random actions in [-1, 1] until the episode ends (or ``steps``)."""
    rng = np.random.default_rng(seed)
    env.reset(seed=seed)
    infos = []
    while steps is None or len(infos) < steps:
        *_, terminated, truncated, info = env.step(
            rng.uniform(-1.0, 1.0, env.action_space.shape))
        infos.append(info)
        if terminated or truncated:
            break
    return infos


def assert_never_diverged(infos: list[dict]) -> None:
    assert infos and not any(bool(i["diverged"]) for i in infos)
    assert all(finite_numbers(i) for i in infos)


GLIDE_EXTREMES = [
    {},
    {"max_ballast_acceleration": 100.0, "max_balloonet_acceleration": 1000.0},
    {"action_mode": "force", "max_ballast_force": 1e5, "max_balloonet_rate": 1000.0},
    {"action_mode": "force", "ballast_vertical_travel": 3.0},
    {"gust_intensity": 5.0, "gust_kind": "one-minus-cosine"},
    {"gust_intensity": 5.0, "wind_speed": 1.5},
    {"ballast_travel": 10.0, "max_abs_theta_deg": 90.0, "balloonet_mass_range": (0.0, 1e4)},
    {"airspeed": 0.05},
    {"dt": 10.0, "substeps": 40},
]


@pytest.mark.parametrize("kwargs", GLIDE_EXTREMES)
def test_glide_extreme_configurations_are_never_flagged(kwargs: dict) -> None:
    env = AirshipGlideEnv(**kwargs)
    for seed in range(3):
        assert_never_diverged(random_episode(env, seed, steps=2000))
    for name in ("pd", "planned-transition"):
        record = run_episode(env, make_baseline(name, env), seed=0)
        assert_never_diverged(record.infos)


SIXDOF_EXTREMES = [
    {},
    {"ballast_axes": 3, "thrust": True, "max_ballast_acceleration": 100.0,
     "max_balloonet_acceleration": 1000.0, "max_elevator_deg": 45.0, "max_rudder_deg": 45.0,
     "max_thrust": 1e4},
    {"gust_intensity": 5.0, "wind_speed": 1.0, "max_abs_roll_deg": 90.0,
     "max_abs_theta_deg": 90.0, "ballast_travel": 10.0, "ballast_lateral_travel": 3.0},
]


@pytest.mark.parametrize("kwargs", SIXDOF_EXTREMES)
def test_sixdof_extreme_configurations_are_never_flagged(kwargs: dict) -> None:
    env = Airship6DOFEnv(**kwargs)
    for seed in range(2):
        assert_never_diverged(random_episode(env, seed, steps=600))
    if not kwargs.get("thrust"):
        record = run_episode(env, make_baseline("pd-heading", env), seed=0)
        assert_never_diverged(record.infos)


PVTOL_EXTREMES = [
    {},
    {"epsilon": 10.0, "u1_bounds": (-100.0, 100.0), "u2_bounds": (-100.0, 100.0),
     "max_position_error": 1000.0, "max_abs_phi": math.pi},
    {"radius": 100.0, "omega": 10.0, "max_position_error": 1000.0, "dt": 0.001},
    {"dt": 1.0, "substeps": 100, "gust_intensity": 10.0, "disturbance_constant": (10.0, -10.0),
     "max_position_error": 1000.0, "episode_duration": 1e4, "preview_period": 1.0},
]


@pytest.mark.parametrize("kwargs", PVTOL_EXTREMES)
def test_pvtol_extreme_configurations_are_never_flagged(kwargs: dict) -> None:
    env = PVTOLTrackEnv(**kwargs)
    for seed in range(3):
        assert_never_diverged(random_episode(env, seed, steps=5000))
    record = run_episode(env, make_baseline("iid-lqr", env), seed=0)
    assert_never_diverged(record.infos)


def test_longest_glide_flight_goes_far_without_being_flagged() -> None:
    """A 1e6 s episode (10 segments of 1e5 s at the longest control period) flies ~2e6 m from
    its start; the zero action holds the first trim, so after each switch the airship flies
    away from the path at its glide speed: positions and path distances grow, the rates,
    speeds and masses stay at the trim, and the episode runs to its end unflagged."""
    env = AirshipGlideEnv(path=[20.0, -20.0] * 5, segment_duration=1e5, dt=10.0,
                          substeps=40)
    env.reset(seed=0)
    zero = np.zeros(env.action_space.shape)
    steps = 0
    while True:
        _, _, terminated, truncated, info = env.step(zero)
        steps += 1
        assert not info["diverged"]
        if terminated or truncated:
            break
    assert truncated and steps == 100_000
    assert info["position"][0] > 1e6 and abs(info["path_deviation"]) > 1e4
    assert finite_numbers(info)
