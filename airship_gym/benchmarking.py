"""Speed of the envs against gymnasium's CartPole, in one process and one run.

Three measurements, each repeated with the envs interleaved (so drifting load on a shared
machine hits all of them alike), reported as the median with the min-max over repeats, and a
ratio to CartPole taken per repeat:

* single env: ``gym.make(id)`` steps per second. Every env gets CartPole-v1's wrapper stack
  (``TimeLimit(OrderEnforcing(PassiveEnvChecker(env)))``): the airship_gym envs count time
  themselves, so theirs is made with ``max_episode_steps`` equal to their own episode length.
  Uniform random actions (pre-drawn), reset when an episode ends.
* vector env: ``gym.make_vec(id, num_envs=N, vectorization_mode="vector_entry_point")``
  env-steps per second beside ``CartPoleVectorEnv`` at the same ``N``.
* PPO: SB3 ``PPO("MlpPolicy")`` on ``make_vec_env(id, n_envs=8)`` (DummyVecEnv), torch on 1
  thread; frames per second of ``learn``. CartPole's discrete action gives a categorical
  policy head instead of the Gaussian one, and its observation has 4 entries, not 14: the
  network differs slightly. ``Pendulum-v1`` (Gaussian head, 1 action) is measured beside them
  to separate SB3's cost of a continuous action head from the env's. Each airship_gym env
  is also measured wrapped in :class:`EmptyInfo` (row ``id [info={}]``): ``DummyVecEnv``
  returns ``copy.deepcopy`` of every step's infos, so the info dicts' cost shows as the gap
  between the two rows (the envs' infos are :class:`~airship_gym.envs.pvtol_track.StepInfo`,
  whose deepcopy is cheap, but building and copying them is not free).

Time is the process CPU time (``time.process_time``), so other jobs on the machine do not
count; each repeat's loop is sized to take a fixed time budget.
"""

from __future__ import annotations

import statistics
import time
from collections.abc import Callable
from typing import Any

import gymnasium as gym

from airship_gym.registry import ENVS

CARTPOLE_ID = "CartPole-v1"
PENDULUM_ID = "Pendulum-v1"
"""PPO reference with a continuous (Gaussian) action head like the airship_gym envs'."""
VECTOR_SIZES = (1, 16, 256, 4096)


def _summary(values: list[float]) -> dict[str, float]:
    return {"median": statistics.median(values), "min": min(values), "max": max(values)}


def _make_single(env_id: str) -> gym.Env:
    """``gym.make`` with CartPole-v1's wrapper stack (see the module docstring)."""
    if env_id == CARTPOLE_ID:
        return gym.make(env_id)
    probe = gym.make(env_id)
    u = probe.unwrapped
    n_steps = int(getattr(u, "n_steps", 0) or getattr(u, "_n_steps", 0) or 0)
    probe.close()
    return gym.make(env_id, max_episode_steps=n_steps) if n_steps else gym.make(env_id)


def _random_actions(space: gym.Space, count: int, seed: int) -> list[Any]:
    space.seed(seed)
    return [space.sample() for _ in range(count)]


def single_env_rate(env: gym.Env, actions: list[Any], budget: float) -> float:
    """Steps per CPU second of ``env`` (already reset) over about ``budget`` seconds."""
    steps = 0
    start = time.process_time()
    elapsed = 0.0
    while elapsed < budget:
        for a in actions:
            _, _, terminated, truncated, _ = env.step(a)
            if terminated or truncated:
                env.reset()
        steps += len(actions)
        elapsed = time.process_time() - start
    return steps / elapsed


def _warm_up(env: gym.Env, actions: list[Any]) -> None:
    """Step ``env`` through ``actions`` (resetting at episode ends), then reset it."""
    for a in actions:
        _, _, terminated, truncated, _ = env.step(a)
        if terminated or truncated:
            env.reset()
    env.reset(seed=0)


def vector_env_rate(envs: gym.vector.VectorEnv, actions: list[Any], budget: float) -> float:
    """Env-steps (``num_envs`` per call) per CPU second over about ``budget`` seconds."""
    calls = 0
    start = time.process_time()
    elapsed = 0.0
    while elapsed < budget:
        for a in actions:
            envs.step(a)
        calls += len(actions)
        elapsed = time.process_time() - start
    return calls * envs.num_envs / elapsed


class EmptyInfo(gym.Wrapper):
    """Diagnostic wrapper: the env with ``info = {}`` (as Pendulum's), to measure what the
    info dicts cost SB3 (``DummyVecEnv`` deep-copies every step's infos)."""

    def reset(self, **kwargs: Any) -> tuple[Any, dict[str, Any]]:
        return self.env.reset(**kwargs)[0], {}

    def step(self, action: Any) -> tuple[Any, Any, bool, bool, dict[str, Any]]:
        obs, reward, terminated, truncated, _ = self.env.step(action)
        return obs, reward, terminated, truncated, {}


EMPTY_INFO_SUFFIX = " [info={}]"
"""PPO row of an env wrapped in :class:`EmptyInfo` (diagnostic)."""


def ppo_fps(env_id: str, total_timesteps: int, seed: int = 0) -> float:
    """SB3 PPO frames per CPU second of ``learn`` (8 DummyVecEnv envs, torch 1 thread).

    ``env_id`` ending in :data:`EMPTY_INFO_SUFFIX` measures the env wrapped in
    :class:`EmptyInfo`.
    """
    import torch
    from stable_baselines3 import PPO
    from stable_baselines3.common.env_util import make_vec_env

    torch.set_num_threads(1)
    wrapper = None
    if env_id.endswith(EMPTY_INFO_SUFFIX):
        env_id, wrapper = env_id[: -len(EMPTY_INFO_SUFFIX)], EmptyInfo
    vec = make_vec_env(env_id, n_envs=8, seed=seed, wrapper_class=wrapper)
    model = PPO("MlpPolicy", vec, n_steps=128, batch_size=256, n_epochs=4, seed=seed,
                device="cpu", verbose=0)
    start = time.process_time()
    model.learn(total_timesteps=total_timesteps)
    elapsed = time.process_time() - start
    vec.close()
    return model.num_timesteps / elapsed


def _interleaved(
    names: list[str], measure: Callable[[str], float], repeats: int
) -> dict[str, list[float]]:
    out: dict[str, list[float]] = {n: [] for n in names}
    for _ in range(repeats):
        for n in names:
            out[n].append(measure(n))
    return out


def _with_ratios(runs: dict[str, list[float]], baseline: str) -> dict[str, dict[str, Any]]:
    result = {}
    for name, values in runs.items():
        entry: dict[str, Any] = {"rate": _summary(values)}
        if name != baseline:
            entry["ratio"] = _summary(
                [v / b for v, b in zip(values, runs[baseline], strict=True)]
            )
        result[name] = entry
    return result


def run_benchmark(
    env_ids: list[str], quick: bool = False, repeats: int | None = None,
    sizes: tuple[int, ...] = VECTOR_SIZES, ppo: bool = True, ppo_diagnostics: bool = True,
) -> dict[str, Any]:
    """All three measurements for ``env_ids`` beside CartPole; plain-data result."""
    import airship_gym  # noqa: F401  (registers the envs)

    repeats = repeats or (2 if quick else 7)
    budget = 0.05 if quick else 0.4
    result: dict[str, Any] = {"repeats": repeats, "quick": quick, "clock": "process_time",
                              "errors": {}}
    names = [CARTPOLE_ID]
    singles: dict[str, tuple[gym.Env, list[Any]]] = {}
    for env_id in [CARTPOLE_ID, *env_ids]:
        try:
            env = _make_single(env_id)
            env.reset(seed=0)
            actions = _random_actions(env.action_space, 2000, 0)
            _warm_up(env, actions[:200])  # compiled kernels and lazy caches: not timed
            singles[env_id] = (env, actions)
        except Exception as exc:  # an unfinished env must not hide the others
            result["errors"][env_id] = f"{type(exc).__name__}: {exc}"
            continue
        if env_id != CARTPOLE_ID:
            names.append(env_id)
    runs = _interleaved(names, lambda n: single_env_rate(*singles[n], budget), repeats)
    result["single_env"] = _with_ratios(runs, CARTPOLE_ID)
    result["wrappers"] = {n: _wrapper_names(singles[n][0]) for n in names}

    result["vector_env"] = {}
    for size in sizes:
        vecs: dict[str, tuple[gym.vector.VectorEnv, list[Any]]] = {}
        for env_id in names:
            try:
                v = gym.make_vec(env_id, num_envs=size, vectorization_mode="vector_entry_point")
            except Exception as exc:
                result["errors"][f"{env_id} vector"] = f"{type(exc).__name__}: {exc}"
                continue
            v.reset(seed=0)
            actions = _random_actions(v.action_space, 16, 0)
            for a in actions:  # compiled kernels and lazy caches: not timed
                v.step(a)
            vecs[env_id] = (v, actions)
        runs = _interleaved(
            list(vecs), lambda n, vecs=vecs: vector_env_rate(*vecs[n], budget), repeats
        )
        result["vector_env"][str(size)] = _with_ratios(runs, CARTPOLE_ID)
        for v, _ in vecs.values():
            v.close()

    if ppo:
        steps = 2048 if quick else 8192
        ppo_names = [*names, PENDULUM_ID]
        if ppo_diagnostics:
            ppo_names += [n + EMPTY_INFO_SUFFIX for n in names if n != CARTPOLE_ID]
        runs = _interleaved(ppo_names, lambda n: ppo_fps(n, steps), max(1, repeats // 2))
        result["ppo"] = {"total_timesteps": steps, **_with_ratios(runs, CARTPOLE_ID)}
    return result


def _wrapper_names(env: gym.Env) -> list[str]:
    names = []
    while isinstance(env, gym.Wrapper):
        names.append(type(env).__name__)
        env = env.env
    return [*names, type(env).__name__]




def result_rows(result: dict[str, Any]) -> list[list[Any]]:
    """Table rows: measurement, env, rate median [min-max], ratio median [min-max], target."""
    sections: list[tuple[str, dict[str, Any]]] = [("single_env", result["single_env"])]
    sections += [(f"vector_env {n}", r) for n, r in result["vector_env"].items()]
    if "ppo" in result:
        sections.append(("ppo", {k: v for k, v in result["ppo"].items() if k != "total_timesteps"}))
    rows = []
    for section, entries in sections:
        for env_id, e in entries.items():
            r = e["rate"]
            ratio = e.get("ratio")
            record = ENVS.get(env_id)
            target = record.speed_targets.get(section) if record else None
            rows.append([
                section, env_id, f"{r['median']:.4g} [{r['min']:.3g}-{r['max']:.3g}]",
                "" if ratio is None else
                f"{ratio['median']:.3f} [{ratio['min']:.3f}-{ratio['max']:.3f}]",
                "" if target is None else
                f">= {target} ({'met' if ratio['median'] >= target else 'NOT met'})",
            ])
    return rows

