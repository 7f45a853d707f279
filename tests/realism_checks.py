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
