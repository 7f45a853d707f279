"""Microseconds per control step of every PVTOL baseline: ``predict`` + ``env.step``.

For each baseline and control period, one env and one baseline (as ``make_baseline`` builds
them) run ``--steps`` steps after a warm-up (compiled code loaded, caches hot); the best of
``--repeats`` such runs is reported (the least disturbed by other load), with the env step
alone (zero action) as the floor. It is the cost a residual policy pays per env step
(``train/run/residual.py`` calls the baseline inside every step). Prints a markdown table (and
``--json``).

    OMP_NUM_THREADS=1 python scripts/baseline_step_times.py [--steps 500] [--repeats 10]
        [--baselines iid-lqr min-norm] [--control-periods 0.01 0.05] [--json]

``--against DIR`` compares with another checkout (e.g. a worktree of ``main``): both run in
fresh processes, the script's own tree (``PYTHONPATH``) and ``DIR``, alternating for
``--rounds`` rounds so that both see the same machine load; the table gives both and the
ratio.
"""

from __future__ import annotations

import argparse
import json
import os
import subprocess
import sys
import time
from pathlib import Path

import gymnasium as gym
import numpy as np

import airship_gym
from baselines import baseline_names, make_baseline

ENV_ID = "airship_gym/PVTOLTrack-v0"
ANALYTIC = ("zero-iid-lqr", "iid-lqr", "exact-iid-lqr", "min-norm", "flatness")
"""The PVTOL baselines timed by default (the MPCs solve an optimization per step: ms, not us;
name them with ``--baselines`` to time them too)."""
ROOT = Path(__file__).resolve().parents[1]


def step_time(name: str | None, control_period: float, steps: int, repeats: int) -> float:
    """Best microseconds per step over ``repeats`` runs of ``steps`` steps (``name=None``:
    the env step alone with the zero action, restarted when it loses the reference)."""
    env = gym.make(ENV_ID, control_period=control_period)
    policy = None if name is None else make_baseline(name, env)
    zero = np.zeros(2, dtype=np.float32)
    best = float("inf")
    for r in range(repeats + 1):  # run 0 warms up
        obs, _ = env.reset(seed=r)
        state, start = None, np.array([True])
        t0 = time.perf_counter()
        for _ in range(steps):
            if policy is None:
                action = zero
            else:
                action, state = policy.predict(obs, state, start, True)
                start = np.array([False])
            obs, _, terminated, truncated, _ = env.step(action)
            if terminated or truncated:
                if policy is not None:
                    raise RuntimeError(f"{name} ended its episode inside the timed steps")
                obs, _ = env.reset()  # the zero action (hover trim) drifts off: start again
        if r:
            best = min(best, (time.perf_counter() - t0) / steps * 1e6)
    env.close()
    return best


def measure(names: list[str], periods: list[float], steps: int, repeats: int) -> list[dict]:
    """Rows ``{baseline, control_period, step_us, env_step_us}`` of every case."""
    rows = []
    for period in periods:
        env_only = step_time(None, period, steps, repeats)
        rows += [{"baseline": name, "control_period": period, "env_step_us": env_only,
                  "step_us": step_time(name, period, steps, repeats)} for name in names]
    return rows


def measure_in(source: Path, args: argparse.Namespace, names: list[str]) -> list[dict]:
    """:func:`measure` in a fresh process importing the package from ``source``."""
    command = [sys.executable, __file__, "--json", "--steps", str(args.steps), "--repeats",
               str(args.repeats), "--baselines", *names, "--control-periods",
               *map(str, args.control_periods)]
    env = {**os.environ, "PYTHONPATH": str(source)}
    out = subprocess.run(command, env=env, check=True, capture_output=True, text=True).stdout
    result = json.loads(out.strip().splitlines()[-1])
    if Path(result["source"]).resolve().parent.parent != source.resolve():
        raise RuntimeError(f"{source} did not provide the package ({result['source']})")
    return result["rows"]


def table(header: list[str], lines: list[list[str]]) -> str:
    return "\n".join(["| " + " | ".join(header) + " |", "|" + " --- |" * len(header)]
                     + ["| " + " | ".join(cells) + " |" for cells in lines])


def main() -> None:
    p = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    p.add_argument("--steps", type=int, default=500, help="steps per timed run")
    p.add_argument("--repeats", type=int, default=10, help="timed runs per case (best)")
    p.add_argument("--baselines", nargs="+", default=None,
                   help=f"baselines to time (default: the analytic ones, {', '.join(ANALYTIC)})")
    p.add_argument("--control-periods", nargs="+", type=float, default=[0.01, 0.05])
    p.add_argument("--against", type=Path, default=None,
                   help="another checkout to compare with, interleaved in fresh processes")
    p.add_argument("--rounds", type=int, default=3, help="with --against: alternations")
    p.add_argument("--json", action="store_true")
    args = p.parse_args()
    names = args.baselines or [n for n in ANALYTIC if n in baseline_names(ENV_ID)]
    if args.against is None:
        rows = measure(names, args.control_periods, args.steps, args.repeats)
        if args.json:
            print(json.dumps({"source": airship_gym.__file__, "rows": rows}))
            return
        print(f"source: {airship_gym.__file__}")
        print(table(["baseline", "control period [s]", "predict + step [us]", "env step [us]",
                     "predict [us]"],
                    [[r["baseline"], f"{r['control_period']:g}", f"{r['step_us']:.1f}",
                      f"{r['env_step_us']:.1f}", f"{r['step_us'] - r['env_step_us']:.1f}"]
                     for r in rows]))
        return
    best: dict[Path, list[dict]] = {}
    for _ in range(args.rounds):
        for source in (ROOT, args.against):
            rows = measure_in(source, args, names)
            kept = best.setdefault(source, rows)
            for k, r in zip(kept, rows, strict=True):
                k["step_us"] = min(k["step_us"], r["step_us"])
                k["env_step_us"] = min(k["env_step_us"], r["env_step_us"])
    ours, theirs = best[ROOT], best[args.against]
    if args.json:
        print(json.dumps({"source": str(ROOT), "against": str(args.against), "rows": ours,
                          "against_rows": theirs}))
        return
    print(f"this tree: {ROOT}; against: {args.against} ({args.rounds} interleaved rounds)")
    print(table(["baseline", "control period [s]", "against: predict + step [us]",
                 "this tree: predict + step [us]", "ratio", "predict ratio"],
                [[a["baseline"], f"{a['control_period']:g}", f"{b['step_us']:.1f}",
                  f"{a['step_us']:.1f}", f"{b['step_us'] / a['step_us']:.1f}x",
                  f"{(b['step_us'] - b['env_step_us']) / (a['step_us'] - a['env_step_us']):.1f}x"]
                 for a, b in zip(ours, theirs, strict=True)]))


if __name__ == "__main__":
    main()
