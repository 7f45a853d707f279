"""``airship-gym ablation``: the PVTOL task-design ablation (:mod:`train.studies.ablation`)."""

from __future__ import annotations

import argparse
from pathlib import Path

from airship_gym.checks import MAX_TRAINING_PROCESSES, int_in


def register(sub: argparse._SubParsersAction) -> None:
    p = sub.add_parser(
        "ablation",
        help="the PVTOL task design, one change at a time: train, "
        "compare, write the table (resumable: rerun to continue)",
    )
    p.add_argument("--out", type=Path, default=Path("runs/ablation"), help="run directories")
    p.add_argument(
        "--results",
        type=Path,
        default=Path("docs/benchmarks/ablation"),
        help="the table, CSV and JSON of the comparison",
    )
    p.add_argument(
        "--doc",
        type=Path,
        default=Path("docs/benchmarks.md"),
        help="markdown file whose generated ablation section is rewritten",
    )
    p.add_argument(
        "--jobs",
        type=int_in(1, MAX_TRAINING_PROCESSES),
        default=1,
        help="runs at a time (one core each)",
    )
    p.add_argument("--dry-run", action="store_true", help="print each run's status and command")
    p.set_defaults(func=run)


def run(args: argparse.Namespace) -> int:
    from airship_gym.checks import check_not_a_file, check_writable_dir
    from train.studies.ablation import run_ablation

    # a dry run creates nothing; a run checks that its directory takes files
    (check_not_a_file if args.dry_run else check_writable_dir)("--out", args.out)
    return run_ablation(args.out, args.results, args.doc, args.jobs, args.dry_run)
