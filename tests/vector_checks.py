"""Checks shared by the native vector env tests: a vector env against single envs."""

from __future__ import annotations

from collections.abc import Callable, Iterable, Sequence
from typing import Any

import gymnasium as gym
import numpy as np
import pytest
from gymnasium.vector import AutoresetMode, SyncVectorEnv


def single_envs(env_id: str, vec: Any, mode: AutoresetMode) -> SyncVectorEnv:
    """A ``SyncVectorEnv`` of the single envs of ``vec``'s sub-envs."""
    return SyncVectorEnv(
        [lambda i=i: gym.make(env_id, **vec.env_kwargs(i)) for i in range(vec.num_envs)],
        autoreset_mode=mode,
        observation_mode="different",
    )


def step_both(
    vec: Any, ref: SyncVectorEnv, actions: Iterable[np.ndarray], mode: AutoresetMode, *,
    obs_tol: tuple[float, float], reward_tol: tuple[float, float],
    check_info: Callable[[dict, dict], None],
) -> tuple[int, int]:
    """Step ``vec`` and ``ref`` with the same actions, asserting equal outputs (``obs_tol`` and
    ``reward_tol``: (rtol, atol); final obs to ``obs_tol``); episode ends and early ends."""
    ends = early = 0
    for a in actions:
        out_v, out_s = vec.step(a), ref.step(a)
        np.testing.assert_allclose(out_v[0], out_s[0], *obs_tol)
        np.testing.assert_allclose(out_v[1], out_s[1], *reward_tol)
        np.testing.assert_array_equal(out_v[2], out_s[2])
        np.testing.assert_array_equal(out_v[3], out_s[3])
        check_info(out_v[4], out_s[4])
        if mode == AutoresetMode.SAME_STEP and "final_obs" in out_s[4]:
            np.testing.assert_array_equal(out_v[4]["_final_obs"], out_s[4]["_final_obs"])
            for i in np.flatnonzero(out_s[4]["_final_obs"]):
                np.testing.assert_allclose(out_v[4]["final_obs"][i], out_s[4]["final_obs"][i],
                                           *obs_tol)
        ends += int(np.sum(out_s[2] | out_s[3]))
        early += int(np.sum(out_s[2]))
    return ends, early


def check_reset_mask(vec: Any, steps: int) -> tuple[np.ndarray, dict[str, Any]]:
    """Run a disabled-autoreset ``vec`` of 3 envs (2 actions) to truncation, check ``step``
    refuses, reset envs 0 and 2 by mask; the reset's obs and info."""
    vec.reset(seed=0)
    for _ in range(steps):
        _, _, _term, trunc, _ = vec.step(np.zeros((3, 2), np.float32))
    assert trunc.all()
    with pytest.raises(RuntimeError, match="reset"):
        vec.step(np.zeros((3, 2), np.float32))
    mask = np.array([True, False, True])
    obs, info = vec.reset(options={"reset_mask": mask})
    np.testing.assert_array_equal(info["_time"], mask)
    return obs, info


def check_render_first_or_all(make: Callable[..., Any]) -> None:
    """``render()`` of ``make(2, render_mode="rgb_array", ...)``: the first frame, or all."""
    vec = make(2, render_mode="rgb_array")
    vec.reset(seed=0)
    vec.step(np.zeros((2, 2), np.float32))
    (frame,) = vec.render()
    assert frame.dtype == np.uint8 and frame.ndim == 3
    vec_all = make(2, render_mode="rgb_array", render_all=True)
    vec_all.reset(seed=0)
    assert len(vec_all.render()) == 2
    vec.close()
    vec_all.close()


def check_threads_match(
    env_id: str, num_envs: int, kwargs: dict[str, Any], actions: Iterable[np.ndarray],
    mode: AutoresetMode, check_info: Callable[[dict, dict], None],
) -> int:
    """A vector env on 1 and on 2 threads and the ``SyncVectorEnv`` of its single envs,
    stepped with the same seeds and actions: the three equal bit for bit (``check_info``
    compares the vector env's info with the single envs'). Returns the episode ends."""
    serial, parallel = (gym.make_vec(env_id, num_envs=num_envs, num_threads=t,
                                     vectorization_mode="vector_entry_point",
                                     autoreset_mode=mode, **kwargs) for t in (1, 2))
    assert (serial.num_threads, parallel.num_threads) == (1, 2)
    ref = single_envs(env_id, serial, mode)
    starts = [serial.reset(seed=3), parallel.reset(seed=3), ref.reset(seed=3)]
    for obs, _ in starts[1:]:
        np.testing.assert_array_equal(obs, starts[0][0])
    ends = 0
    for a in actions:
        s, p, r = serial.step(a), parallel.step(a), ref.step(a)
        for k in range(4):
            np.testing.assert_array_equal(p[k], s[k])
            np.testing.assert_array_equal(p[k], r[k])
        assert p[4].keys() == s[4].keys()
        for key, value in s[4].items():
            if key not in ("final_obs", "final_info"):
                np.testing.assert_array_equal(p[4][key], value, err_msg=key)
        check_info(p[4], r[4])
        ends += int(np.sum(r[2] | r[3]))
    parallel.close()
    return ends


def info_checker(keys: Sequence[str]) -> Callable[[dict, dict], None]:
    """A ``check_info`` of :func:`step_both`: the vector env's info arrays of ``keys`` equal
    the single envs' entries (tuples and scalars as floats) bit for bit, masks too."""

    def check(info_v: dict, info_s: dict) -> None:
        for key in keys:
            v = np.asarray(info_v[key], dtype=float)
            s = np.array([np.asarray(e, dtype=float) for e in info_s[key]]).reshape(v.shape)
            np.testing.assert_array_equal(v, s, err_msg=key)
            np.testing.assert_array_equal(info_v["_" + key], info_s["_" + key])

    return check


def check_matches_single_envs(
    env_id: str, vec_class: type, num_envs: int, kwargs: dict[str, Any], mode: AutoresetMode,
    actions: Callable[[int], np.ndarray], check_info: Callable[[dict, dict], None],
) -> tuple[int, int]:
    """``gym.make_vec`` of ``env_id`` (a ``vec_class``) against the ``SyncVectorEnv`` of its
    sub-envs' single envs, reset with the same seeds and stepped with ``actions(k)`` (k the
    action size): equal observations, rewards, flags and info (``check_info``) bit for bit,
    the reset's too. Returns :func:`step_both`'s episode ends and early ends."""
    vec = gym.make_vec(env_id, num_envs=num_envs, vectorization_mode="vector_entry_point",
                       autoreset_mode=mode, **kwargs)
    assert isinstance(vec, vec_class)
    ref = single_envs(env_id, vec, mode)
    obs_v, info_v = vec.reset(seed=11)
    obs_s, info_s = ref.reset(seed=11)
    np.testing.assert_array_equal(obs_v, obs_s)
    check_info(info_v, info_s)
    return step_both(vec, ref, actions(vec.single_action_space.shape[0]), mode,
                     obs_tol=(0.0, 0.0), reward_tol=(0.0, 0.0), check_info=check_info)


def check_diverged_row(vec: Any, single: gym.Env, quantity: int) -> None:
    """Sub-env 0 of ``vec`` (2 sub-envs) and ``single`` (its single env), both reset with
    seed 0, their state's ``quantity`` set to 1e200 (beyond what ``options["state"]``
    accepts), one zero step: both terminate diverged with the same reward, the same last
    observation and state; sub-env 1 flies on."""
    x = np.array(single.reset(seed=0)[1]["state"])
    x[quantity] = 1e200
    vec.reset(seed=0)
    vec._x[0] = x
    single._state = tuple(x)
    zero = np.zeros(single.action_space.shape, np.float32)
    obs, reward, term, _, info = vec.step(np.stack([zero, zero]))
    obs1, reward1, term1, _, info1 = single.step(zero)
    assert term[0] and term1 and info["diverged"][0] and not info["diverged"][1]
    assert reward[0] == reward1 and np.all(np.isfinite(obs))
    np.testing.assert_array_equal(obs[0], obs1)
    np.testing.assert_array_equal(info["state"][0], info1["state"])
