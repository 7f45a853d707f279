"""Shared pieces of the realistic-plant tests (tests/test_realism*.py): one rollout that
records the true and measured state, the commanded and applied control."""

from __future__ import annotations

from typing import Any

import gymnasium as gym
import numpy as np


def realistic_rollout(env_id: str, steps: int, seed: int = 4, action_seed: int = 1,
                      amplitude: float = 0.2, **kwargs: Any) -> dict[str, np.ndarray]:
    """``steps`` steps of ``gym.make(env_id, **kwargs)`` from ``reset(seed=seed)`` with
    uniform actions of half-width ``amplitude`` (from ``action_seed``), until the episode
    ends: the observations, true and measured states, commanded and applied controls and
    rewards (the reset's first entries where it has them)."""
    env = gym.make(env_id, **kwargs)
    obs, info = env.reset(seed=seed)
    rng = np.random.default_rng(action_seed)
    out: dict[str, list] = {"obs": [obs], "state": [np.array(info["state"])],
                            "measured": [np.array(info["measured_state"])], "control": [],
                            "applied": [], "reward": []}
    for _ in range(steps):
        a = amplitude * rng.uniform(-1.0, 1.0, env.action_space.shape)
        obs, reward, term, trunc, info = env.step(a.astype(np.float32))
        out["obs"].append(obs)
        out["state"].append(np.array(info["state"]))
        out["measured"].append(np.array(info["measured_state"]))
        out["control"].append(np.array(info["control"]))
        out["applied"].append(np.array(info["applied_control"]))
        out["reward"].append(reward)
        if term or trunc:
            break
    return {k: np.array(v) for k, v in out.items()}


def estimator_errors(env_id: str, name: str, channels: tuple[str, ...],
                     catalogue: tuple[str, ...], steps: int = 300,
                     **kwargs: Any) -> tuple[np.ndarray, np.ndarray, np.ndarray]:
    """``steps`` steps of baseline ``name`` (``NAME+ekf``: behind its filter on the env's
    sensors) on ``gym.make(env_id, **kwargs)`` from ``reset(seed=0)``: the filter's estimate
    minus the true state (empty without a filter) and the env's measurement minus the true
    state, on ``channels`` (names of both the env's ``state_names`` and its measured
    ``catalogue``), and the actions."""
    from baselines import make_baseline

    env = gym.make(env_id, **kwargs)
    policy = make_baseline(name, env)
    names = env.unwrapped.state_names
    at_state = [names.index(c) for c in channels]
    at_channel = [catalogue.index(c) for c in channels]
    obs, info = env.reset(seed=0)
    state, start, est, raw, actions = None, np.array([True]), [], [], []
    for _ in range(steps):
        a, state = policy.predict(obs, state=state, episode_start=start)
        start = np.array([False])
        truth = np.asarray(info["state"])[at_state]
        if hasattr(state, "filter"):
            est.append(state.filter.estimate[at_state] - truth)
        raw.append(np.asarray(info["measured_state"])[at_channel] - truth)
        actions.append(a)
        obs, _, term, _, info = env.step(a)
        assert not term
    return np.array(est), np.array(raw), np.array(actions)


def check_the_estimator_on_the_env_sensors(env_id: str, base: str, channels: tuple[str, ...],
                                           catalogue: tuple[str, ...],
                                           sensor_noise: tuple[float, ...]) -> None:
    """``base+ekf``: on the noise-free plant its estimate is the true state and its actions
    are ``base``'s; with ``sensor_noise`` its estimate's error is below the raw
    measurement's on every channel (after its first 100 steps)."""
    _, _, bare = estimator_errors(env_id, base, channels, catalogue)
    est, _, filtered = estimator_errors(env_id, base + "+ekf", channels, catalogue)
    np.testing.assert_allclose(filtered, bare, atol=1e-6)
    scale = np.maximum(np.abs(est).max(0), 1e-300)
    assert np.all(scale < 1e-5), scale
    est, raw, _ = estimator_errors(env_id, base + "+ekf", channels, catalogue,
                                   sensor_noise=sensor_noise)
    rms_est = np.sqrt((est[100:] ** 2).mean(0))
    rms_raw = np.sqrt((raw[100:] ** 2).mean(0))
    assert np.all(rms_est < rms_raw), (rms_est, rms_raw)
