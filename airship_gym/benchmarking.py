"""Speed of the envs against gymnasium's CartPole, in one process and one run.

Three measurements, each repeated with the envs interleaved (so drifting load on a shared
machine hits all of them alike), reported as the median with the min-max over repeats, and a
ratio to CartPole taken per repeat:

* single env: ``gym.make(id)`` steps per second. Every env gets CartPole-v1's wrapper stack
  (``TimeLimit(OrderEnforcing(PassiveEnvChecker(env)))``): the airship_gym envs count time
  themselves, so theirs is made with ``max_episode_steps`` equal to their own episode length.
  Uniform random actions (pre-drawn), reset when an episode ends.
* vector env: ``gym.make_vec(id, num_envs=N, vectorization_mode="vector_entry_point")``
  env-steps per second beside ``CartPoleVectorEnv`` at the same ``N``; then the same with
  ``num_threads=T`` (default: the cores) for the envs whose vector env takes it, by the wall
  clock (the CPU time of T threads is no faster), beside ``CartPoleVectorEnv`` (one thread)
  by the wall clock too: the parallel rows (``vector_env N parallel``). They need the T
  cores to themselves.
* PPO: SB3 ``PPO("MlpPolicy")`` on ``make_vec_env(id, n_envs=8)`` (DummyVecEnv), torch on 1
  thread; frames per second of ``learn``. CartPole's discrete action gives a categorical
  policy head instead of the Gaussian one, and its observation has 4 entries, not 14: the
  network differs slightly. ``Pendulum-v1`` (Gaussian head, 1 action) is measured beside them
  to separate SB3's cost of a continuous action head from the env's. Each airship_gym env
  is also measured wrapped in :class:`EmptyInfo` (row ``id [info={}]``): ``DummyVecEnv``
  returns ``copy.deepcopy`` of every step's infos, so the info dicts' cost shows as the gap
  between the two rows (the envs' infos are :class:`~airship_gym.envs.pvtol_track.StepInfo`,
  whose deepcopy is cheap, but building and copying them is not free).

* render: milliseconds per ``env.render()`` frame of ``gym.make(id, render_mode="rgb_array")``
  at the default frame size, along the episodes of the env's first baseline (what a video
  shows; the steps between frames are not timed), and along random actions (whose episodes
  end within seconds: every end redraws the picture), by the wall clock
  (``time.perf_counter``) over many frames; a row is the best repeat's mean (and the
  median, max over repeats), against :data:`RENDER_BUDGET_MS`.

Time is the process CPU time (``time.process_time``), so other jobs on the machine do not
count (the parallel rows: the wall clock, ``time.perf_counter``); each repeat's loop is sized
to take a fixed time budget. Every row also gives the nanoseconds per env step (per frame
for PPO) of its median rate.
"""

from __future__ import annotations

import os
import statistics
import time
from collections.abc import Callable
from typing import Any

import gymnasium as gym
import numpy as np

from airship_gym.registry import ENVS
from airship_gym.validation import MAX_NUM_ENVS

CARTPOLE_ID = "CartPole-v1"
PENDULUM_ID = "Pendulum-v1"
"""PPO reference with a continuous (Gaussian) action head like the airship_gym envs'."""
VECTOR_SIZES = (1, 16, 256, 4096)
MAX_VECTOR_SIZE = MAX_NUM_ENVS
"""The largest vector env size measured (the native vector envs' own limit): ``bench --quick
--no-ppo --sizes 100000`` (every env) took 3 min and 0.7 GB on the 2-core machine, under load;
larger sizes are refused before anything is built."""
PARALLEL = "parallel"
"""Suffix of the vector rows with ``num_threads`` (``vector_env 4096 parallel``)."""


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


def vector_env_rate(
    envs: gym.vector.VectorEnv, actions: list[Any], budget: float,
    clock: Callable[[], float] = time.process_time,
) -> float:
    """Env-steps (``num_envs`` per call) per second of ``clock`` (CPU time) over about
    ``budget`` seconds."""
    calls = 0
    start = clock()
    elapsed = 0.0
    while elapsed < budget:
        for a in actions:
            envs.step(a)
        calls += len(actions)
        elapsed = clock() - start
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


def _vector_rates(
    names: list[str], size: int, repeats: int, budget: float, errors: dict[str, str],
    threads: int = 1,
) -> dict[str, dict[str, Any]]:
    """:func:`vector_env_rate` of each env at ``size`` sub-envs (interleaved repeats, ratios
    to CartPole's): on one thread by CPU time, or with ``num_threads=threads`` (CartPole on
    its one) by the wall clock."""
    vecs: dict[str, tuple[gym.vector.VectorEnv, list[Any]]] = {}
    for env_id in names:
        kwargs = {"num_threads": threads} if threads > 1 and env_id != CARTPOLE_ID else {}
        try:
            v = gym.make_vec(env_id, num_envs=size, vectorization_mode="vector_entry_point",
                             **kwargs)
        except Exception as exc:
            errors[f"{env_id} vector{' ' + PARALLEL if kwargs else ''}"] = (
                f"{type(exc).__name__}: {exc}")
            continue
        v.reset(seed=0)
        actions = _random_actions(v.action_space, 16, 0)
        for a in actions:  # compiled kernels and lazy caches: not timed
            v.step(a)
        vecs[env_id] = (v, actions)
    clock = time.perf_counter if threads > 1 else time.process_time
    runs = _interleaved(
        list(vecs), lambda n: vector_env_rate(*vecs[n], budget, clock), repeats
    )
    for v, _ in vecs.values():
        v.close()
    return _with_ratios(runs, CARTPOLE_ID) if len(runs) > 1 else {}


def run_benchmark(
    env_ids: list[str], quick: bool = False, repeats: int | None = None,
    sizes: tuple[int, ...] = VECTOR_SIZES, ppo: bool = True, ppo_diagnostics: bool = True,
    threads: int | None = None, render: bool = True,
) -> dict[str, Any]:
    """All three measurements for ``env_ids`` beside CartPole; plain-data result.

    ``threads``: of the parallel vector rows (default the cores; 1: none)."""
    import airship_gym  # noqa: F401  (registers the envs)

    repeats = repeats or (2 if quick else 7)
    budget = 0.05 if quick else 0.4
    threads = threads or os.cpu_count() or 1
    result: dict[str, Any] = {"repeats": repeats, "quick": quick, "clock": "process_time",
                              "threads": threads, "parallel_clock": "perf_counter",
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
    result["vector_env_parallel"] = {}
    for size in sizes:
        result["vector_env"][str(size)] = _vector_rates(names, size, repeats, budget,
                                                        result["errors"])
        if threads > 1:  # the envs measured on one thread
            result["vector_env_parallel"][str(size)] = _vector_rates(
                list(result["vector_env"][str(size)]), size, repeats, budget,
                result["errors"], threads)

    if render:
        result["render"] = {}
        for env_id in env_ids:
            for policy in ("first", None):
                try:
                    row = render_ms(env_id, 100 if quick else 300, repeats, policy=policy)
                except Exception as exc:
                    result["errors"][f"{env_id} render"] = f"{type(exc).__name__}: {exc}"
                    continue
                result["render"][f"{env_id} ({row['actions']})"] = row
    if ppo:
        steps = 2048 if quick else 8192
        ppo_names = [*names, PENDULUM_ID]
        if ppo_diagnostics:
            ppo_names += [n + EMPTY_INFO_SUFFIX for n in names if n != CARTPOLE_ID]
        runs = _interleaved(ppo_names, lambda n: ppo_fps(n, steps), max(1, repeats // 2))
        result["ppo"] = {"total_timesteps": steps, **_with_ratios(runs, CARTPOLE_ID)}
    return result


RENDER_BUDGET_MS = 2.0
"""Most milliseconds a frame of the default size may take (``render_mode="rgb_array"``)."""


def render_ms(env_id: str, frames: int = 300, repeats: int = 5, seed: int = 0,
              policy: str | None = "first") -> dict[str, Any]:
    """Milliseconds per ``render()`` of ``env_id`` (``rgb_array``, default size): the mean
    over ``frames`` frames, each after one step, per repeat. The steps are the env's first
    baseline's (``policy="first"``; a video of a policy), another baseline's by name, or
    uniform random actions (``None``; most episodes end within seconds, each end redraws
    the picture). The first frame, which builds the scene and loads the font, and the steps
    are not timed."""
    env = gym.make(env_id, render_mode="rgb_array")
    obs, _ = env.reset(seed=seed)
    names = list(ENVS[env_id].baselines) if env_id in ENVS else []
    name = (names[0] if names else None) if policy == "first" else policy
    agent = None
    if name is not None:
        from baselines import make_baseline

        agent = make_baseline(name, env)
    actions = _random_actions(env.action_space, frames, seed)
    shape = env.render().shape
    per_repeat = []
    state, start = None, True
    for _ in range(repeats):
        total = 0.0
        for a in actions:
            if agent is not None:
                a, state = agent.predict(obs, state=state, episode_start=np.array([start]),
                                         deterministic=True)
            obs, _, terminated, truncated, _ = env.step(a)
            start = terminated or truncated
            if start:
                obs, _ = env.reset()
            begin = time.perf_counter()
            env.render()
            total += time.perf_counter() - begin
        per_repeat.append(1e3 * total / frames)
    env.close()
    return {"ms_per_frame": {"best": min(per_repeat), **_summary(per_repeat)},
            "frames": frames, "repeats": repeats, "size": [shape[1], shape[0]],
            "actions": name or "random", "budget_ms": RENDER_BUDGET_MS}


RENDER_COLUMNS = ["env (actions)", "frame [px]", "ms per frame (best repeat) [median, max]",
                  "budget"]
"""The header of :func:`render_rows`."""


def render_rows(result: dict[str, Any]) -> list[list[Any]]:
    """Table rows (:data:`RENDER_COLUMNS`) of the render measurement."""
    rows = []
    for env_id, e in result.get("render", {}).items():
        ms = e["ms_per_frame"]
        met = "met" if ms["best"] <= e["budget_ms"] else "NOT met"
        rows.append([env_id, f"{e['size'][0]} x {e['size'][1]}",
                     f"{ms['best']:.3f} [{ms['median']:.3f}, {ms['max']:.3f}]",
                     f"<= {e['budget_ms']:g} ms ({met})"])
    return rows


def _wrapper_names(env: gym.Env) -> list[str]:
    names = []
    while isinstance(env, gym.Wrapper):
        names.append(type(env).__name__)
        env = env.env
    return [*names, type(env).__name__]




RESULT_COLUMNS = ["measurement", "env", "steps/s median [min-max]", "ns per step",
                  "ratio to CartPole [min-max]", "target"]
"""The header of :func:`result_rows`."""


def result_rows(result: dict[str, Any]) -> list[list[Any]]:
    """Table rows (:data:`RESULT_COLUMNS`): measurement, env, rate median [min-max],
    nanoseconds per step of the median, ratio median [min-max], target. A parallel row's
    measurement names its thread count and clock."""
    sections: list[tuple[str, str, dict[str, Any]]] = [
        ("single_env", "single_env", result["single_env"])]
    sections += [(f"vector_env {n}",) * 2 + (r,) for n, r in result["vector_env"].items()]
    threads = result.get("threads")
    sections += [(f"vector_env {n} {PARALLEL}",
                  f"vector_env {n} {PARALLEL} ({threads} threads, wall clock)", r)
                 for n, r in result.get("vector_env_parallel", {}).items()]
    if "ppo" in result:
        sections.append(("ppo", "ppo", {k: v for k, v in result["ppo"].items()
                                        if k != "total_timesteps"}))
    rows = []
    for key, label, entries in sections:
        for env_id, e in entries.items():
            r = e["rate"]
            ratio = e.get("ratio")
            record = ENVS.get(env_id)
            target = record.speed_targets.get(key) if record else None
            rows.append([
                label, env_id, f"{r['median']:.4g} [{r['min']:.3g}-{r['max']:.3g}]",
                f"{1e9 / r['median']:.4g}",
                "" if ratio is None else
                f"{ratio['median']:.3f} [{ratio['min']:.3f}-{ratio['max']:.3f}]",
                "" if target is None else
                f">= {target} ({'met' if ratio['median'] >= target else 'NOT met'})",
            ])
    return rows

