"""One evaluator for every policy: run episodes, score them with :mod:`airship_gym.metrics`.

A policy is anything with SB3's ``predict`` (analytic baselines and trained models alike).
Each env's unwrapped class provides ``episode_metrics(infos, actions, rewards, window)``,
which delegates to the shared metrics module, so the reward the agent trained on and the
numbers in the table come from the same code.

A policy may report on its own episode: ``episode_diagnostics(state)`` (optional), called with
the last ``predict`` state when the episode ends, returns flat scalar entries (e.g. an MPC's
solver status counts and solve times) that join the per-episode record; a true
``policy_failed`` among them makes the episode a failure (a solve that found no feasible
input is a failed episode, whatever the plant did).
"""

from __future__ import annotations

from collections.abc import Callable
from dataclasses import dataclass, field
from typing import Any

import gymnasium as gym
import numpy as np

from airship_gym.metrics import window_mask
from airship_gym.policy import Policy


@dataclass
class EpisodeRecord:
    """Everything one episode produced, one entry per env step."""

    seed: int
    observations: list[np.ndarray] = field(default_factory=list)
    actions: list[np.ndarray] = field(default_factory=list)
    rewards: list[float] = field(default_factory=list)
    infos: list[dict[str, Any]] = field(default_factory=list)
    terminated: bool = False
    truncated: bool = False
    diagnostics: dict[str, Any] = field(default_factory=dict)
    """The policy's ``episode_diagnostics(state)`` at the episode's end (empty without)."""


POLICY_FAILED = "policy_failed"
"""The diagnostics entry that makes an episode a failure (module docstring)."""


def run_episode(
    env: gym.Env, policy: Policy, seed: int, deterministic: bool = True
) -> EpisodeRecord:
    """Roll out one episode of ``policy`` in ``env`` from ``reset(seed=seed)``."""
    obs, info = env.reset(seed=seed)
    sync = getattr(policy, "sync_actuators", None)
    if callable(sync):  # a baseline follows the episode's input bounds (bounds_scale_range)
        sync(env)
    record = EpisodeRecord(seed=seed)
    record.observations.append(obs)
    state: Any = None
    start = np.array([True])
    while True:
        action, state = policy.predict(
            obs, state=state, episode_start=start, deterministic=deterministic
        )
        start = np.array([False])
        obs, reward, terminated, truncated, info = env.step(action)
        record.observations.append(obs)
        record.actions.append(_as_applied(env.action_space, action))
        record.rewards.append(float(reward))
        record.infos.append(info)
        if terminated or truncated:
            record.terminated, record.truncated = bool(terminated), bool(truncated)
            report = getattr(policy, "episode_diagnostics", None)
            if callable(report):
                record.diagnostics = dict(report(state))
            return record


def _as_applied(space: gym.Space, action: Any) -> np.ndarray:
    """The action as the env applies it: clipped to a Box space (the envs clip, documented),
    so effort metrics score what was applied, not what the policy asked for."""
    a = np.asarray(action, dtype=np.float32)
    if isinstance(space, gym.spaces.Box):
        a = np.clip(a, space.low, space.high)
    return a


def episode_metrics(
    env: gym.Env, record: EpisodeRecord, window: tuple[float, float] | None = None
) -> dict[str, Any]:
    """The shared metrics of one recorded episode plus ``failed``, ``end_time`` and the
    policy's diagnostics (:attr:`EpisodeRecord.diagnostics`).

    ``failed``: the episode ended by termination (aircraft lost, envelope left), diverged, or
    the policy reported ``policy_failed`` (e.g. an MPC solve without a feasible input).
    An episode lost before ``window`` opens is scored over all its steps (its window would be
    empty); a window no sample falls in gives NaN error metrics (``null`` in JSON), never a
    perfect 0. Envs without ``episode_metrics`` (e.g. ``Pendulum-v1``) get
    ``episode_return`` only.
    """
    end_time = float(record.infos[-1].get("time", np.nan)) if record.infos else 0.0
    if hasattr(env.unwrapped, "episode_metrics"):
        if window is not None and record.terminated and end_time < window[0]:
            window = None  # lost before the window opened: score the whole (short) episode
        metrics = env.unwrapped.episode_metrics(  # type: ignore[attr-defined]
            record.infos, np.asarray(record.actions), np.asarray(record.rewards), window
        )
    else:
        metrics = {"episode_return": float(np.sum(record.rewards))}
    failed = (bool(record.terminated) or bool(metrics.get("diverged", False))
              or bool(record.diagnostics.get(POLICY_FAILED, False)))
    return {"seed": record.seed, **metrics, **record.diagnostics, "failed": failed,
            "end_time": end_time}


def aggregate(episodes: list[dict[str, Any]]) -> dict[str, Any]:
    """Mean of each scalar metric over episodes; booleans become rates (``diverged`` -> share);
    text entries (a solver's status counts) and entries some episodes lack (rows cached by an
    earlier version) are left out."""
    out: dict[str, Any] = {"episodes": len(episodes)}
    keys = [k for k in episodes[0] if k != "seed" and not isinstance(episodes[0][k], str)
            and all(k in e for e in episodes)] if episodes else []
    for k in keys:
        vals = [e[k] for e in episodes]
        if all(isinstance(v, bool) for v in vals):
            out[k] = float(np.mean(vals))
        elif all(isinstance(v, (int, float)) for v in vals):
            out[k] = float(np.mean(vals))
        else:  # lists (e.g. per-segment errors): element-wise mean
            out[k] = np.mean(np.asarray(vals, dtype=float), axis=0).tolist()
    return out


def evaluate(
    env_id: str,
    make_policy: Callable[[gym.Env], Policy],
    env_kwargs: dict[str, Any] | None = None,
    episodes: int = 1,
    seed: int = 0,
    window: tuple[float, float] | None = None,
    deterministic: bool = True,
    keep_records: bool = False,
) -> dict[str, Any]:
    """Evaluate a policy on ``episodes`` episodes with seeds ``seed, seed+1, ...``.

    Returns ``{"env_id", "episodes": [per-episode metrics], "mean": {...}}`` and, with
    ``keep_records``, the raw :class:`EpisodeRecord` list under ``"records"``.
    """
    if episodes < 1:
        raise ValueError(f"episodes must be >= 1, got {episodes}")
    if window is not None:
        window_mask(np.zeros(0), window)  # validates T0 < T1 before any rollout
    env = gym.make(env_id, **(env_kwargs or {}))
    try:
        policy = make_policy(env)
        per_episode, records = [], []
        for i in range(episodes):
            rec = run_episode(env, policy, seed=seed + i, deterministic=deterministic)
            per_episode.append(episode_metrics(env, rec, window))
            if keep_records:
                records.append(rec)
    finally:
        env.close()
    result: dict[str, Any] = {
        "env_id": env_id,
        "episodes": per_episode,
        "mean": aggregate(per_episode),
    }
    if keep_records:
        result["records"] = records
    return result
