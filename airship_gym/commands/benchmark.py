"""``airship-gym benchmark``: train the benchmark plan, compare (:mod:`train.studies.benchmark`)."""

from __future__ import annotations

import argparse
from pathlib import Path

from airship_gym.checks import (
    MAX_EPISODES,
    MAX_TRAINING_PROCESSES,
    check_env_ids,
    check_not_a_file,
    check_writable_dir,
    int_in,
    positive_float,
)

RESULTS = "results/benchmark"
DOCS_RESULTS, DOCS_REPORT = "docs/benchmarks", "docs/benchmarks.md"
"""Where ``--write-docs`` regenerates the committed report (in the repository root)."""


def register(sub: argparse._SubParsersAction) -> None:
    p = sub.add_parser("benchmark", help="train PPO/SAC/residual runs and compare them "
                                         "(resumable: rerun to continue)")
    p.add_argument("--out", default="runs/benchmark", help="run directories (not committed)")
    p.add_argument("--results", default=None,
                   help=f"tables/plots/JSON per env (default {RESULTS})")
    p.add_argument("--doc", default=None,
                   help="markdown file whose generated section is rewritten (default: none)")
    p.add_argument("--write-docs", action="store_true",
                   help=f"regenerate the committed report: --results {DOCS_RESULTS} --doc "
                        f"{DOCS_REPORT} (run in the repository root)")
    p.add_argument("--budget-scale", type=positive_float, default=1.0,
                   help="multiply every run's timesteps (0.01: a quick smoke version)")
    p.add_argument("--jobs", type=int_in(1, MAX_TRAINING_PROCESSES), default=2,
                   help="runs at a time (one core each)")
    p.add_argument("--envs", nargs="*", default=None, help="env ids (default: all registered)")
    p.add_argument("--suite", default="full", choices=("full", "demo", "smoke", "realistic"),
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
    p.add_argument("--train-plant", default="ideal", choices=("ideal", "realistic"),
                   help="train on the recipe's plant, or on the realistic plant drawn per "
                        "episode (airship_gym.suites.realistic_training_kwargs; run names "
                        "NAME-realistic-sN)")
    p.add_argument("--baselines", nargs="*", default=None, metavar="NAME",
                   help="baselines compared (default: every one of the suite, on realistic "
                        "each also behind its estimator)")
    p.add_argument("--conditions", nargs="*", default=None, metavar="NAME",
                   help="compare on these conditions of the suite only (default: all)")
    p.add_argument("--dry-run", action="store_true", help="print each run's status and command")
    p.add_argument("--no-progress", action="store_true")
    p.set_defaults(func=run)


def run(args: argparse.Namespace) -> int:
    from train.studies.benchmark import run_benchmark

    env_ids = check_env_ids("--envs", args.envs) if args.envs else None
    results, doc = args.results or RESULTS, args.doc or None
    if args.write_docs:
        if args.results or args.doc:
            raise ValueError(f"--write-docs writes {DOCS_RESULTS}/ and {DOCS_REPORT}: "
                             "drop --results / --doc")
        if not Path(DOCS_REPORT).is_file():
            raise ValueError(f"--write-docs regenerates the committed {DOCS_REPORT}: run it in "
                             f"the repository root (no {DOCS_REPORT} in {Path.cwd()})")
        results, doc = DOCS_RESULTS, DOCS_REPORT
    # a dry run creates nothing; a run checks that its directory takes files
    (check_not_a_file if args.dry_run else check_writable_dir)("--out", args.out)
    status = run_benchmark(
        out=args.out, results=results, doc=doc,
        budget_scale=args.budget_scale, jobs=args.jobs, env_ids=env_ids,
        suite_name=args.suite, episodes=args.episodes, params=args.param,
        dry_run=args.dry_run, progress=not args.no_progress, only=args.runs, ray=args.ray,
        plant=args.train_plant, baselines=args.baselines, conditions=args.conditions,
    )
    if status == 0 and args.write_docs and not args.dry_run:
        from train.studies.benchmark_report import write_reports

        # the answer tables and the README's expectations, from the summaries just written
        write_reports(Path(DOCS_RESULTS), Path(DOCS_REPORT), Path("README.md"))
    return status
