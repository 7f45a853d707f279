"""``airship-gym benchmark``: train the benchmark plan and compare (see :mod:`train.benchmark`)."""

from __future__ import annotations

import argparse

from airship_gym.commands.checks import (
    MAX_EPISODES,
    check_env_ids,
    check_not_a_file,
    check_writable_dir,
    int_in,
    positive_float,
    positive_int,
)


def register(sub: argparse._SubParsersAction) -> None:
    p = sub.add_parser("benchmark", help="train PPO/SAC/residual runs, compare, write docs "
                                         "(resumable: rerun to continue)")
    p.add_argument("--out", default="runs/benchmark", help="run directories (not committed)")
    p.add_argument("--results", default="docs/benchmarks", help="tables/plots/JSON per env")
    p.add_argument("--doc", default="docs/benchmarks.md",
                   help="markdown file whose generated section is rewritten ('' for none)")
    p.add_argument("--budget-scale", type=positive_float, default=1.0,
                   help="multiply every run's timesteps (0.01: a quick smoke version)")
    p.add_argument("--jobs", type=positive_int, default=2,
                   help="runs at a time (one core each)")
    p.add_argument("--envs", nargs="*", default=None, help="env ids (default: all registered)")
    p.add_argument("--suite", default="full", choices=("full", "demo", "smoke"),
                   help="evaluation suite of the comparison")
    p.add_argument("--episodes", type=int_in(1, MAX_EPISODES), default=None,
                   help=f"at most N seeds per condition (N <= {MAX_EPISODES})")
    p.add_argument("-p", "--param", action="append", default=[], metavar="KEY=VALUE",
                   help="hyperparameter override passed to every run")
    p.add_argument("--runs", nargs="*", default=None, metavar="NAME",
                   help="only these runs of the plan (e.g. ppo-s0 sac-s1)")
    p.add_argument("--ray", nargs="?", const="local", default=None, metavar="ADDRESS",
                   help="each run and comparison shard a Ray task: a local Ray instance "
                        "(--jobs CPUs), or join ADDRESS (auto, ray://host:port)")
    p.add_argument("--dry-run", action="store_true", help="print each run's status and command")
    p.add_argument("--no-progress", action="store_true")
    p.set_defaults(func=run)


def run(args: argparse.Namespace) -> int:
    from train.benchmark import run_benchmark

    env_ids = check_env_ids("--envs", args.envs) if args.envs else None
    # a dry run creates nothing; a run checks that its directory takes files
    (check_not_a_file if args.dry_run else check_writable_dir)("--out", args.out)
    return run_benchmark(
        out=args.out, results=args.results, doc=args.doc or None,
        budget_scale=args.budget_scale, jobs=args.jobs, env_ids=env_ids,
        suite_name=args.suite, episodes=args.episodes, params=args.param,
        dry_run=args.dry_run, progress=not args.no_progress, only=args.runs, ray=args.ray,
    )
