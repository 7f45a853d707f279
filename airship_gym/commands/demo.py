"""``airship-gym demo``: the README's main job.

1. every baseline on each env's default (one episode, seed 0): the metrics table;
2. a short PPO run on PVTOL (:data:`DEMO_TIMESTEPS` steps, a few minutes on 2 cores; a
   finished run in ``OUT/ppo-pvtol`` is reused, a cut one resumed);
3. the comparison of that model against the PVTOL baselines on the ``demo`` suite: the
   table printed, CSV/JSON and plots written under ``OUT`` (default ``results/demo``).

4. a video of that comparison's first condition (first seed): the PPO model and the
   baselines side by side, ``OUT/comparison/video_nominal.mp4`` (:data:`DEMO_VIDEO_SPEEDUP`
   times real time; ``--no-video`` skips it).

``--quick`` shrinks all four to seconds (2 s episodes, 2k PPO steps, ``smoke`` suite).
"""

from __future__ import annotations

import argparse
import sys
from pathlib import Path
from typing import Any

from airship_gym.checks import positive_int
from airship_gym.output import markdown_table, print_json

PVTOL_ID = "airship_gym/PVTOLTrack-v0"
GLIDE_ID = "airship_gym/AirshipGlide-v0"

DEMO_KEYS = {
    PVTOL_ID: [
        "rms_tracking_error", "max_tracking_error", "rms_error_y", "rms_error_z",
        "max_abs_phi", "control_effort", "episode_return", "diverged",
    ],
    GLIDE_ID: [
        "rms_glide_angle_error_deg", "final_glide_angle_error_deg", "final_speed_error",
        "max_path_deviation", "max_abs_action", "episode_return", "diverged",
    ],
}
NOT_IN_DEMO = ("mpc", "linear-mpc")
"""Baselines the demo leaves out: one solve per control step makes a PVTOL episode take
minutes (`airship-gym compare --baselines mpc linear-mpc` scores them, docs/benchmarks.md)."""

QUICK_ENV_KWARGS = {PVTOL_ID: {"episode_duration": 2.0}, GLIDE_ID: {"segment_duration": 5.0,
                                                             "transition_time": 2.0}}

DEMO_TIMESTEPS = 300_000
"""PPO budget of the demo: ~2-4 min at 1.5-2.5k steps/s (8 envs, one torch thread)."""
DEMO_ENV_KWARGS = {"epsilon_range": None}
"""The recipe's task on its nominal plant: the recipe's new plant per episode (eps ~ U(0.3,
0.9)) buys robustness with steps, rms 0.08-0.13 at the demo's 300k in three seeds against
~0.03 on one plant (docs/benchmarks.md)."""
DEMO_EVAL_KWARGS = {"episode_duration": 40.0}
"""The demo's learning curve: the recipe's nominal evaluation, 40 s as the demo suite."""
QUICK_TIMESTEPS = 2048
DEMO_VIDEO_SPEEDUP = 2.0
"""The demo video plays the 40 s episode in 20 s (400 frames at 20 frames/s: ~10-15 s to
make on the 2-core machine, under the 20 s the main job allows it)."""


def register(sub: argparse._SubParsersAction) -> None:
    p = sub.add_parser("demo", help="baselines, a short PPO run and the comparison table")
    p.add_argument("--quick", action="store_true", help="seconds-long version (tests)")
    p.add_argument("--out", default="results/demo", help="plots, tables and the PPO run")
    p.add_argument("--timesteps", type=positive_int, default=None,
                   help=f"PPO budget (default {DEMO_TIMESTEPS}, {QUICK_TIMESTEPS} with --quick)")
    p.add_argument("--no-train", action="store_true", help="baselines table only")
    p.add_argument("--no-video", action="store_true", help="skip the comparison's video")
    p.add_argument("--json", action="store_true", help="print one JSON object")
    p.set_defaults(func=run)


def baseline_report(quick: bool, show: bool) -> dict[str, dict[str, Any]]:
    """Every baseline on each registered env's default kwargs (seed 0)."""
    import airship_gym
    from airship_gym.evaluation import evaluate
    from baselines import baseline_names, make_baseline

    report: dict[str, dict[str, Any]] = {}
    for env_id, keys in DEMO_KEYS.items():
        if env_id not in airship_gym.ENV_IDS:
            continue
        kwargs = QUICK_ENV_KWARGS[env_id] if quick else {}
        rows = []
        for name in [n for n in baseline_names(env_id) if n not in NOT_IN_DEMO]:
            res = evaluate(env_id, lambda env, n=name: make_baseline(n, env), env_kwargs=kwargs)
            report.setdefault(env_id, {})[name] = res["mean"]
            rows.append([name, *[res["mean"].get(k) for k in keys]])
        if show:
            print(f"\n## {env_id} baselines ({kwargs or 'default kwargs'}, seed 0)\n")
            print(markdown_table(["policy", *keys], rows))
    return report


def train_demo_model(out: Path, quick: bool, timesteps: int | None) -> dict[str, Any]:
    """Train (or reuse / resume) the demo's PPO run in ``out/ppo-pvtol``."""
    from train.run.config import build_config, load_hyperparams
    from train.run.training import run_status, train

    run_dir = out / "ppo-pvtol"
    env_kwargs = QUICK_ENV_KWARGS[PVTOL_ID] if quick else DEMO_ENV_KWARGS  # the recipe's task
    steps = timesteps or (QUICK_TIMESTEPS if quick else DEMO_TIMESTEPS)
    overrides: dict[str, Any] = {"eval_window": None if quick else [20.0, 40.0],
                                 "eval_freq": max(steps // 6, 1024),
                                 "checkpoint_freq": max(steps // 6, 1024)}
    if quick:
        overrides.update(n_steps=128, eval_env_kwargs=QUICK_ENV_KWARGS[PVTOL_ID])
    else:
        overrides["eval_env_kwargs"] = DEMO_EVAL_KWARGS
    cfg = build_config("ppo", PVTOL_ID, load_hyperparams("ppo", PVTOL_ID), overrides,
                       seed=0, timesteps=steps, env_kwargs=env_kwargs)
    status = run_status(run_dir, steps)
    print(f"\n## PPO on {PVTOL_ID}: {steps} timesteps, {cfg.n_envs} envs, "
          f"1 torch thread ({'reusing the finished run' if status == 'complete' else status}"
          f" in {run_dir})\n", file=sys.stderr)
    return train(cfg, run_dir, resume=status != "new", progress_bar=not quick)


def demo_video(specs: list[Any], condition: Any, out: Path, quick: bool) -> dict[str, Any]:
    """The video of the demo's comparison on ``condition`` (``out/video_<name>.mp4``) with
    the wall time it took."""
    import time

    from airship_gym.comparison_video import policy_video

    start = time.perf_counter()
    video = policy_video(PVTOL_ID, specs, condition, out / f"video_{condition.name}.mp4",
                         speedup=1.0 if quick else DEMO_VIDEO_SPEEDUP)
    return {**video, "wall_s": time.perf_counter() - start}


def run(args: argparse.Namespace) -> int:
    report: dict[str, Any] = {"baselines": baseline_report(args.quick, show=not args.json)}
    if not args.no_train:
        from airship_gym import suites
        from airship_gym.comparison import PolicySpec, compare, markdown_tables, write_outputs
        from baselines import baseline_names

        out = Path(args.out)
        summary = train_demo_model(out, args.quick, args.timesteps)
        if summary["exit_code"] != 0:
            print("demo: training interrupted; rerun to resume it", file=sys.stderr)
            return int(summary["exit_code"])
        suite_name = "smoke" if args.quick else "demo"
        specs = [PolicySpec.baseline(n) for n in baseline_names(PVTOL_ID)
                 if n not in NOT_IN_DEMO]
        specs.append(PolicySpec.model(f"ppo={out / 'ppo-pvtol'}"))
        result = compare(PVTOL_ID, specs, suites.suite(PVTOL_ID, suite_name),
                         progress=not args.json, suite_name=suite_name)
        written = write_outputs(result, out / "comparison")
        report["training"] = summary
        report["comparison"] = {"suite": suite_name, "summary": result["summary"],
                                "files": [str(p) for p in written]}
        if not args.no_video:
            conditions = suites.suite(PVTOL_ID, suite_name)
            report["video"] = demo_video(specs, conditions[0], out / "comparison", args.quick)
        if not args.json:
            rate = summary.get("steps_per_second")
            print(f"\n## PPO ({summary['num_timesteps']} steps"
                  + (f", {rate:.0f} steps/s" if rate else "")
                  + f") vs the baselines on the `{suite_name}` suite\n")
            print(markdown_tables(result))
            print(f"\nplots and per-episode CSV/JSON: {out / 'comparison'}")
            if "video" in report:
                v = report["video"]
                print(f"video of the `{v['condition']}` episode (seed {v['seed']}), every "
                      f"policy side by side, {v['speedup']:g}x real time: {v['path']} "
                      f"({v['wall_s']:.1f} s to make)")
    if args.json:
        print_json(report)
    return 0
