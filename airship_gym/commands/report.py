"""``airship-gym report``: the benchmark's answer from the committed summaries
(:mod:`train.studies.benchmark_report`)."""

from __future__ import annotations

import argparse
from pathlib import Path


def register(sub: argparse._SubParsersAction) -> None:
    p = sub.add_parser(
        "report",
        help="rewrite the answer tables of docs/benchmarks.md and the "
        "README's expectations from the committed summaries",
    )
    p.add_argument(
        "--results",
        type=Path,
        default=None,
        help="directory of <env>/summary.json (default docs/benchmarks)",
    )
    p.add_argument("--doc", type=Path, default=None, help="default docs/benchmarks.md")
    p.add_argument("--readme", type=Path, default=None, help="default README.md")
    p.set_defaults(func=run)


def run(args: argparse.Namespace) -> int:
    from train.studies.benchmark_report import RESULTS, ROOT, write_reports

    doc = args.doc or ROOT / "docs" / "benchmarks.md"
    readme = args.readme or ROOT / "README.md"
    write_reports(args.results or RESULTS, doc, readme)
    print(f"wrote the answer of {doc} and the expectations of {readme}")
    return 0
