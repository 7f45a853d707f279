"""Every registered env (the registry's records, a test-only env included) through the same
checks: gymnasium's and SB3's check_env, determinism, pickling mid-episode, the native vector
env against single envs, and the uncompiled source against the compiled steps."""

from __future__ import annotations

import pickle
import warnings

import double_integrator
import gymnasium as gym
import numpy as np
import pytest
from env_options import option_sets
from gymnasium.vector import AutoresetMode, SyncVectorEnv
from uncompiled import as_json, uncompiled

import airship_gym  # noqa: F401
from airship_gym.registry import ENVS

IDS = list(ENVS)
VECTOR_IDS = [env_id for env_id, record in ENVS.items() if record.vector_entry_point]
SHORT = {  # short episodes, so that the checks see episode ends
    "airship_gym/PVTOLTrack-v0": {"episode_duration": 0.5},
    "airship_gym/AirshipGlide-v0": {"segment_duration": 5.0, "transition_time": 2.0},
    "airship_gym/Airship6DOF-v0": {"segment_duration": 5.0, "transition_time": 2.0},
    double_integrator.ENV_ID: {"episode_steps": 20},
}


CHECKED = [(env_id, kwargs) for env_id in IDS for kwargs in option_sets(env_id)]
BASELINES = [(env_id, name) for env_id in IDS for name in ENVS[env_id].baselines]


def _actions(env: gym.Env, n: int, seed: int = 0) -> np.ndarray:
    rng = np.random.default_rng(seed)
    shape = (n, *env.action_space.shape)
    return (rng.uniform(-1.0, 1.0, shape) * rng.uniform(0.0, 1.0, (n, 1)) ** 3).astype(
        np.float32)


def _rollout(env: gym.Env, actions: np.ndarray, seed: int) -> list:
    out = [env.reset(seed=seed)[0].tolist()]
    for a in actions:
        obs, reward, terminated, truncated, _ = env.step(a)
        out.append((obs.tolist(), float(reward), bool(terminated), bool(truncated)))
        if terminated or truncated:
            out.append(env.reset()[0].tolist())
    return out


@pytest.mark.parametrize(("env_id", "kwargs"), CHECKED,
                         ids=[f"{e.split('/')[-1]}-{k}" for e, k in CHECKED])
def test_check_env_is_clean(env_id: str, kwargs: dict) -> None:
    from gymnasium.utils.env_checker import check_env as gym_check_env
    from stable_baselines3.common.env_checker import check_env as sb3_check_env

    with warnings.catch_warnings():
        warnings.simplefilter("error")
        gym_check_env(gym.make(env_id, **kwargs).unwrapped, skip_render_check=True)
        sb3_check_env(gym.make(env_id, **kwargs), warn=True)


@pytest.mark.parametrize(("env_id", "name"), BASELINES, ids=[f"{e.split('/')[-1]}-{n}"
                                                            for e, n in BASELINES])
def test_every_registered_baseline_flies_a_short_episode(env_id: str, name: str) -> None:
    """Each baseline of each record, built by name and stepped through the shared
    evaluator's episode: finite actions inside the action space, the episode's metrics."""
    from airship_gym.evaluation import run_episode
    from baselines import make_baseline

    env = gym.make(env_id, **SHORT[env_id])
    policy = make_baseline(name, env.unwrapped)
    record = run_episode(env, policy, seed=0)
    actions = np.asarray(record.actions, dtype=np.float32)
    assert len(actions) > 0 and np.isfinite(actions).all()
    assert all(env.action_space.contains(a) for a in actions)
    assert record.terminated or record.truncated
    env.close()


@pytest.mark.parametrize("env_id", [e for e in IDS if ENVS[e].trajectory])
def test_trajectory_of_the_record_plots_a_short_episode(env_id: str) -> None:
    """The comparison's trajectory plot (the record's ``"module:function"``) on the infos of
    a short episode: the flown and the reference curve, one point per step."""
    from airship_gym.registry import load

    env = gym.make(env_id, **SHORT[env_id])
    infos = [env.reset(seed=0)[1]]
    for a in _actions(env, 10):
        _, _, terminated, truncated, info = env.step(a)
        infos.append(info)
        if terminated or truncated:
            break
    actual, reference, labels, equal = load(ENVS[env_id].trajectory)(infos)
    assert np.shape(actual) == np.shape(reference) == (len(infos), 2)
    assert np.isfinite(actual).all() and len(labels) == 2 and isinstance(equal, bool)
    env.close()


@pytest.mark.parametrize("env_id", IDS)
def test_same_seed_and_actions_give_the_same_episode(env_id: str) -> None:
    env_a, env_b = gym.make(env_id, **SHORT[env_id]), gym.make(env_id, **SHORT[env_id])
    actions = _actions(env_a, 60)
    assert _rollout(env_a, actions, 7) == _rollout(env_b, actions, 7)


@pytest.mark.parametrize("env_id", IDS)
def test_pickled_env_continues_the_same_episode(env_id: str) -> None:
    env = gym.make(env_id).unwrapped
    actions = _actions(env, 20)
    env.reset(seed=3)
    for a in actions[:10]:
        env.step(a)
    clone = pickle.loads(pickle.dumps(env))
    for a in actions[10:]:
        out, out_clone = env.step(a), clone.step(a)
        np.testing.assert_array_equal(out[0], out_clone[0])
        assert out[1:4] == out_clone[1:4]


@pytest.mark.parametrize("mode", [AutoresetMode.NEXT_STEP, AutoresetMode.SAME_STEP])
@pytest.mark.parametrize("env_id", VECTOR_IDS)
def test_vector_env_rows_are_the_single_envs(env_id: str, mode: AutoresetMode) -> None:
    vec = gym.make_vec(env_id, num_envs=3, vectorization_mode="vector_entry_point",
                       autoreset_mode=mode, **SHORT[env_id])
    ref = SyncVectorEnv([lambda: gym.make(env_id, **SHORT[env_id])] * 3, autoreset_mode=mode)
    np.testing.assert_array_equal(vec.reset(seed=5)[0], ref.reset(seed=5)[0])
    ends = 0
    for a in _batched_actions(vec, 90):
        out_v, out_s = vec.step(a), ref.step(a)
        for j in range(4):
            np.testing.assert_array_equal(out_v[j], out_s[j])
        ends += int(np.sum(out_s[2] | out_s[3]))
    assert ends > 0


def _batched_actions(vec: gym.vector.VectorEnv, n: int) -> np.ndarray:
    rng = np.random.default_rng(1)
    return rng.uniform(-0.5, 0.5, (n, *vec.action_space.shape)).astype(np.float32)


def uncompiled_rollout(env_id: str) -> list:
    """A short episode of ``env_id`` (steps with actions of :func:`_actions`)."""
    env = gym.make(env_id, **SHORT[env_id])
    return _rollout(env, _actions(env, 25), 2)


@pytest.mark.parametrize("env_id", IDS)
def test_uncompiled_source_runs_the_same_episode(env_id: str) -> None:
    """``NUMBA_DISABLE_JIT=1`` (numba's switch) runs the same task source as Python."""
    compiled = as_json(uncompiled_rollout(env_id))
    python = uncompiled("test_registered_envs", "uncompiled_rollout", env_id)
    assert len(python) == len(compiled)
    for got, want in zip(python, compiled, strict=True):
        if isinstance(want[0], list):  # a step: (obs, reward, terminated, truncated)
            assert got[0] == want[0] and got[2:] == want[2:]
            assert got[1] == pytest.approx(want[1], rel=3e-16, abs=0.0)  # numba: ** 0.5 as sqrt
        else:
            assert got == want
