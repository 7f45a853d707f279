"""PVTOLTrackVectorEnv: equal to single envs, gymnasium vector semantics, shared task rules."""

from __future__ import annotations

import gymnasium as gym
import numpy as np
import pytest
from gymnasium.vector import AutoresetMode
from vector_checks import (
    check_render_first_or_all,
    check_reset_mask,
    check_threads_match,
    single_envs,
    step_both,
)

import airship_gym  # noqa: F401  (registers the env)
from airship_gym.envs.batched_vector import OutputBuffers
from airship_gym.envs.pvtol_track import PVTOLTrackEnv
from airship_gym.envs.pvtol_track_vector import PVTOLTrackVectorEnv
from airship_gym.tasks import pvtol as task
from airship_gym.tasks.pvtol_arguments import PAPER_INITIAL_STATE

ENV_ID = "airship_gym/PVTOLTrack-v0"
N = 6
# short episodes; the large eps/omega and loose u2 bounds make some terminate early
SHORT = {"episode_duration": 0.5, "u2_bounds": (-40.0, 40.0), "max_abs_phi": 0.8}
CONDITIONS = [
    {},
    {"reference": "maneuver", "switch_time": 0.2, "continuous_phase": True, "substeps": 2},
    {"initial_state_noise": (0.1, 0.05, 0.1, 0.05, 0.2, 0.05), "gust_intensity": 0.3,
     "disturbance_constant": (0.01, -0.02)},
    {"domain_randomization": {"epsilon": (0.2, 0.9), "radius": (0.8, 1.6), "omega": (0.1, 3.0),
                              "initial_state": ((1.0, -0.1, -0.6, 0, -0.2, -0.3),
                                                (1.6, 0.1, 0.4, 0.3, 0.6, 0.3))},
     "gust_intensity": [0.0, 0.2, 0.0, 0.5, 0.1, 0.0]},
    {"sensor_noise": (0.01,) * 6, "sensor_bias": (0.01,) * 6, "sensor_delay": 0.03,
     "sensor_period": 0.02, "actuator_time_constant": (0.03, 0.05),
     "actuator_rate_limit": (30.0, 300.0), "actuator_delay_range": (0.0, 0.04),
     "model_error": 0.2, "initial_state_noise": (0.1,) * 6},
]


def _actions(steps: int) -> np.ndarray:
    return np.random.default_rng(5).uniform(-1.2, 1.2, (steps, N, 2)).astype(np.float32)


def _check_info(info_v: dict, info_s: dict) -> None:
    for key in ("time", "state", "reference", "tracking_error", "control", "measured_state",
                "applied_control", "phi", "diverged"):
        np.testing.assert_array_equal(info_v[key], info_s[key])
        np.testing.assert_array_equal(info_v["_" + key], info_s["_" + key])


@pytest.mark.parametrize("mode", [AutoresetMode.NEXT_STEP, AutoresetMode.SAME_STEP])
@pytest.mark.parametrize("kwargs", CONDITIONS)
def test_vector_env_matches_single_envs(kwargs: dict, mode: AutoresetMode) -> None:
    """The same task step (tasks.pvtol.step_row) looped over rows: the single envs' bits."""
    vec = gym.make_vec(ENV_ID, num_envs=N, vectorization_mode="vector_entry_point",
                       autoreset_mode=mode, **SHORT, **kwargs)
    assert isinstance(vec, PVTOLTrackVectorEnv)
    ref = single_envs(ENV_ID, vec, mode)
    obs_v, _info_v = vec.reset(seed=11)
    obs_s, _info_s = ref.reset(seed=11)
    np.testing.assert_array_equal(obs_v, obs_s)
    ends, early = step_both(vec, ref, _actions(3 * 50 + 7), mode, obs_tol=(0.0, 0.0),
                            reward_tol=(0.0, 0.0), check_info=_check_info)
    assert ends > N and early > 0  # autoresets happened, some after an early termination


def test_reset_seeds_sub_envs_with_consecutive_seeds_and_conditions_are_seeded() -> None:
    kw = {"initial_state_noise": (0.1,) * 6, "domain_randomization": {"epsilon": (0.2, 0.9)}}
    a, b = PVTOLTrackVectorEnv(4, **kw), PVTOLTrackVectorEnv(4, **kw)
    obs_a, _ = a.reset(seed=3)
    obs_b, _ = b.reset(seed=[3, 4, 5, 6])
    np.testing.assert_array_equal(obs_a, obs_b)
    single, _ = gym.make(ENV_ID, **a.env_kwargs(2)).reset(seed=5)
    np.testing.assert_array_equal(obs_a[2], single)
    assert len(set(a.epsilon.tolist())) == 4
    np.testing.assert_array_equal(a.epsilon, b.epsilon)
    c = PVTOLTrackVectorEnv(4, **{**kw, "domain_randomization_seed": 1})
    assert not np.array_equal(a.epsilon, c.epsilon)


def test_vector_env_has_gymnasium_spaces_and_metadata() -> None:
    vec = gym.make_vec(ENV_ID, num_envs=3, vectorization_mode="vector_entry_point")
    single = gym.make(ENV_ID)
    assert vec.metadata["autoreset_mode"] == AutoresetMode.NEXT_STEP
    assert vec.single_observation_space == single.observation_space
    assert vec.single_action_space == single.action_space
    obs, info = vec.reset(seed=0)
    assert vec.observation_space.contains(obs)
    obs, reward, _term, _trunc, info = vec.step(vec.action_space.sample())
    assert obs.shape == (3, 29) and obs.dtype == np.float32 and reward.shape == (3,)
    assert info["state"].shape == (3, 6) and info["_state"].all()


def test_reset_mask_resets_only_those_envs() -> None:
    vec = PVTOLTrackVectorEnv(3, autoreset_mode="disabled", episode_duration=0.05)
    obs, _info = check_reset_mask(vec, 5)
    start = PVTOLTrackEnv(episode_duration=0.05).reset(seed=0)[0]
    np.testing.assert_array_equal(obs[0], start)  # reset: the start observation
    assert not np.array_equal(obs[1], start)  # kept: the truncated episode's last one


def test_reference_terms_match_the_reference_objects() -> None:
    for kwargs in ({}, {"reference": "maneuver", "switch_time": 0.3},
                   {"reference": "maneuver", "continuous_phase": True, "switch_time": 0.3}):
        env = PVTOLTrackEnv(episode_duration=1.0, **kwargs)
        table = task.reference_table(env.n_steps + 1, env.dt, env.reference_parameters)
        for k in range(env.n_steps + 1):
            s = env.reference.sample(k * env.dt)
            expected = (*s.y[:3], *s.z[:3])
            assert task.reference_terms(k * env.dt, *env.reference_parameters) == expected
            assert tuple(table[k].tolist()) == expected


def test_baseline_acts_on_the_batched_observations() -> None:
    from baselines import make_baseline

    vec = PVTOLTrackVectorEnv(3, episode_duration=1.0, domain_randomization={"epsilon": (0.4, 0.6)})
    single = gym.make(ENV_ID, **vec.env_kwargs(2))
    policy = make_baseline("iid-lqr", vec.sub_env(2))  # built from a single env's config
    obs, _ = vec.reset(seed=0)
    obs1, _ = single.reset(seed=2)
    state = state1 = None
    for _ in range(100):
        action, state = policy.predict(obs, state)
        action1, state1 = policy.predict(obs1, state1)
        np.testing.assert_allclose(action[2], action1, rtol=1e-6, atol=1e-7)
        obs, reward, term, _trunc, _ = vec.step(action)
        obs1, reward1, *_ = single.step(action1)
        assert reward[2] == pytest.approx(reward1, rel=1e-6)
    assert not term.any()


def test_render_returns_first_or_all_frames() -> None:
    check_render_first_or_all(lambda n, **kw: PVTOLTrackVectorEnv(n, episode_duration=1.0, **kw))


@pytest.mark.parametrize(
    "kwargs",
    [{"epsilon": [0.5, 0.6]}, {"domain_randomization": {"dt": (0.01, 0.02)}},
     {"domain_randomization": {"epsilon": (0.5, 0.1)}}, {"autoreset_mode": "later"},
     {"domain_randomization": {"epsilon": (-1.0, 0.1)}}],
)
def test_bad_vector_options_raise_naming_the_option(kwargs: dict) -> None:
    with pytest.raises(ValueError, match=r"epsilon|dt|autoreset_mode"):
        PVTOLTrackVectorEnv(3, **kwargs)


def test_step_info_deepcopy_is_a_deep_copy() -> None:
    import copy

    env = gym.make(ENV_ID)
    _, info = env.reset(seed=0)
    info["episode"] = {"r": [1.0]}  # a wrapper's mutable addition
    clone = copy.deepcopy(info)
    assert type(clone) is type(info) and isinstance(clone, dict) and clone.keys() == info.keys()
    for key, value in info.items():
        if isinstance(value, np.ndarray):
            np.testing.assert_array_equal(clone[key], value)
            assert not np.shares_memory(clone[key], value)
        else:
            assert clone[key] == value
    assert clone["episode"] is not info["episode"]
    assert clone["episode"]["r"] is not info["episode"]["r"]


def test_a_state_set_from_outside_does_not_reuse_the_kept_roll_trig() -> None:
    # a state set from outside (another roll) does not reuse the kept sin/cos
    a = PVTOLTrackEnv()
    a.reset(seed=0)
    a.step(np.array([0.3, -0.2], np.float32))
    a.state = (1.0, 0.1, -0.2, 0.0, 0.4, 0.1)
    fresh = PVTOLTrackEnv()
    fresh.reset(seed=0, options={"initial_state": a.state})
    out_a, out_f = a.step(np.zeros(2, np.float32)), fresh.step(np.zeros(2, np.float32))
    assert out_a[4]["state"].tolist() == out_f[4]["state"].tolist()


def test_divergence_terminates_like_the_single_env() -> None:
    """A sub-env whose state leaves the 1e6 limit ends like the single env: the last finite
    state and observation, the penalty, ``diverged``; the others step on."""
    x_bad = (1.5, 0.0, -0.5, 0.2, 0.28, 1e6 - 0.1)  # phi' crosses 1e6 with a2 = +1
    vec = PVTOLTrackVectorEnv(2, u2_bounds=(-40.0, 40.0))
    single = gym.make(ENV_ID, u2_bounds=(-40.0, 40.0)).unwrapped
    x0 = np.array([x_bad, PAPER_INITIAL_STATE])
    obs0, _ = vec.reset(seed=0, options={"initial_state": x0})
    single.reset(seed=0, options={"initial_state": x_bad})
    a = np.array([[0.0, 1.0], [0.0, 1.0]], np.float32)
    obs, reward, term, _, info = vec.step(a)
    obs1, reward1, term1, _, info1 = single.step(a[0])
    assert term[0] and term1 and info["diverged"][0] and info1["diverged"]
    assert not term[1] and not info["diverged"][1]
    np.testing.assert_array_equal(obs[0], obs1)
    np.testing.assert_array_equal(obs[0], obs0[0])
    np.testing.assert_array_equal(info["state"][0], x_bad)
    assert reward[0] == pytest.approx(reward1, rel=1e-12)


@pytest.mark.parametrize("mode", list(AutoresetMode))
def test_returned_arrays_are_not_the_env_state(mode: AutoresetMode) -> None:
    """Writing into a returned array (obs, reward, info) never changes the simulation, and
    later steps never change an array already returned."""
    def run(poke: bool) -> list[np.ndarray]:
        vec = PVTOLTrackVectorEnv(3, autoreset_mode=mode, **SHORT)
        vec.reset(seed=1)
        seen, returned = [], []
        for a in _actions(40)[:, :3]:
            out = vec.step(a)
            if mode == AutoresetMode.DISABLED and (out[2] | out[3]).any():
                break
            returned.append((*out[:4], out[4]["state"]))
            seen.append([np.array(v) for v in returned[-1]])
            if poke:
                for arr in (out[0], out[1], *(v for v in out[4].values()
                                              if isinstance(v, np.ndarray))):
                    if arr.flags.writeable and arr.dtype.kind == "f":
                        arr[...] = 7.0
        if not poke:  # what the env returned earlier is as it was returned
            for r, c in zip(returned, seen, strict=True):
                for u, v in zip(r, c, strict=True):
                    np.testing.assert_array_equal(u, v)
        return seen

    clean, poked = run(False), run(True)
    assert len(clean) == len(poked) > 5
    for c, p in zip(clean, poked, strict=True):
        for u, v in zip(c, p, strict=True):
            np.testing.assert_array_equal(u, v)


@pytest.mark.parametrize("mode", [AutoresetMode.NEXT_STEP, AutoresetMode.SAME_STEP])
def test_two_threads_step_the_same_bits_as_one_and_as_the_single_envs(mode):
    kwargs = {**SHORT, **CONDITIONS[3]}  # per-env conditions, gusts, early ends, restarts
    ends = check_threads_match(ENV_ID, N, kwargs, _actions(120), mode, _check_info)
    assert ends > N


@pytest.mark.parametrize(("value", "error"), [(0, ValueError), (257, ValueError),
                                              (True, TypeError), (2.0, TypeError)])
def test_num_threads_is_checked(value, error):
    with pytest.raises(error, match="num_threads"):
        PVTOLTrackVectorEnv(2, num_threads=value)


def test_num_threads_none_takes_the_cores():
    import os

    assert PVTOLTrackVectorEnv(2, num_threads=None).num_threads == os.cpu_count()


def test_output_buffers_come_back_once_nothing_refers_to_them():
    buffers = OutputBuffers([((3, 2), float), (3, bool)])
    first = buffers.take()
    held = buffers.take()
    assert held[0] is not first[0]  # the first set is still referred to
    address = first[0].__array_interface__["data"][0]
    del first
    again = buffers.take()
    assert again[0].__array_interface__["data"][0] == address  # dropped: the same memory
    view = again[1][1:]  # a view keeps its base, so the whole set, in use
    del again
    assert buffers.take()[1].base is not view.base


def test_steps_reuse_dropped_outputs_but_never_one_still_held():
    vec = PVTOLTrackVectorEnv(3, **SHORT)
    vec.reset(seed=0)
    a = np.zeros((3, 2), np.float32)
    address = vec.step(a)[0].__array_interface__["data"][0]
    vec.step(a)  # the env's state is the last step's: the step after it writes the first's
    assert vec.step(a)[0].__array_interface__["data"][0] == address
    state = vec.step(a)[4]["state"]  # a view of the state array: its set stays untouched
    kept = np.array(state)
    for _ in range(4):
        out = vec.step(a)
        assert not np.shares_memory(out[4]["state"], state)
    np.testing.assert_array_equal(state, kept)
