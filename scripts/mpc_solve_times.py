"""MPC solve times against the control period on each condition of the ``realistic``
suite, interpreted and compiled (``codegen=True``), behind the estimator on the env's
sensors: one process, the first ``--seconds`` of each condition's first seed (each
transcription built once, before the clock starts).

    python scripts/mpc_solve_times.py --env airship_gym/PVTOLTrack-v0 --seconds 10

Prints a markdown table: per condition, the median and 99th-percentile solve time [ms] of
both, the control period [ms] and the compiled solver's speed-up of the median; then the
compiled transcription's build time.
"""

from __future__ import annotations

import argparse
import time
from typing import Any

import gymnasium as gym
import numpy as np

import airship_gym  # noqa: F401  (registers the envs)
from airship_gym import suites
from airship_gym.budget import is_short_run
from baselines import make_baseline
from baselines.estimation.policy import EstimatedPolicy


def solve_times(mpc: Any, env_id: str, env_kwargs: dict, seed: int, seconds: float
                ) -> tuple[np.ndarray, float]:
    """Per-solve wall times [ms] of ``mpc`` behind the filter of the env's sensors over the
    first ``seconds`` of an episode (the first solve left out), and the control period [ms]."""
    env = gym.make(env_id, **env_kwargs)
    policy = EstimatedPolicy.on_env_sensors(mpc, env)
    obs, info = env.reset(seed=seed)
    u = env.unwrapped
    period = u.dt * getattr(u, "hold", 1)
    state = policy.start_state(info)
    for _ in range(max(round(seconds / period), 2)):
        action, state = policy.predict(obs, state)
        obs, _, terminated, truncated, _ = env.step(action)
        if terminated or truncated:
            break
    return 1e3 * np.array(state.policy_state.controller.log.times[1:]), 1e3 * period


def main() -> None:
    parser = argparse.ArgumentParser(description=(__doc__ or "").splitlines()[0])
    parser.add_argument("--env", default="airship_gym/PVTOLTrack-v0")
    parser.add_argument("--mpc", default="mpc", help="mpc or linear-mpc")
    parser.add_argument("--seconds", type=float, default=10.0)
    args = parser.parse_args()
    seconds = 0.05 if is_short_run() else args.seconds  # (the docs' smoke runs)
    conditions = suites.suite(args.env, "realistic")
    template = gym.make(args.env, **conditions[0].env_kwargs)
    plain = make_baseline(args.mpc, template)
    compiled = make_baseline(args.mpc, template, codegen=True)
    start = time.perf_counter()
    _ = compiled.problem  # the transcription, compiled to C
    build = time.perf_counter() - start
    print(f"| {args.mpc}+ekf | median [ms] | p99 [ms] | compiled median [ms] | "
          "compiled p99 [ms] | control period [ms] | speed-up |")
    print("| --- | --- | --- | --- | --- | --- | --- |")
    for c in conditions:
        slow, period = solve_times(plain, args.env, c.env_kwargs, c.seeds[0], seconds)
        fast, _ = solve_times(compiled, args.env, c.env_kwargs, c.seeds[0], seconds)
        m0, m1 = np.median(slow), np.median(fast)
        print(f"| {c.name} | {m0:.2f} | {np.percentile(slow, 99):.2f} | {m1:.2f} | "
              f"{np.percentile(fast, 99):.2f} | {period:g} | {m0 / m1:.1f}x |", flush=True)
    print(f"\ncompiled transcription built in {build:.0f} s")


if __name__ == "__main__":
    main()
