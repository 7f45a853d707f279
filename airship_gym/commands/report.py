"""``airship-gym report``: the benchmark's answer from the committed summaries
(:mod:`train.studies.benchmark_report`)."""

from __future__ import annotations

import argparse
from pathlib import Path


def register(sub: argparse._SubParsersAction) -> None:
    p = sub.add_parser(
        "report",
        help="rewrite the answer tables of docs/benchmarks.md, the "
        "README's expectations and its first screen (the GIF) from the committed summaries",
    )
    p.add_argument(
        "--results",
        type=Path,
        default=None,
        help="directory of <env>/summary.json (default docs/benchmarks)",
    )
    p.add_argument("--doc", type=Path, default=None, help="default docs/benchmarks.md")
    p.add_argument("--readme", type=Path, default=None, help="default README.md")
    p.add_argument("--gif-model", type=Path, default=None, metavar="RUN",
                   help="the learned PVTOL policy of the README's GIF (default: the "
                        "benchmark's best recipe, else the make demo run, else none)")
    p.add_argument("--no-gif", action="store_true",
                   help="keep the README's GIF; rewrite the text only")
    p.set_defaults(func=run)


def run(args: argparse.Namespace) -> int:
    from train.studies.benchmark_report import RESULTS, ROOT, write_reports

    doc = args.doc or ROOT / "docs" / "benchmarks.md"
    readme = args.readme or ROOT / "README.md"
    if args.gif_model is not None and not args.gif_model.is_dir():
        raise ValueError(f"--gif-model: no run directory {args.gif_model}")
    record = write_reports(args.results or RESULTS, doc, readme, gif=not args.no_gif,
                           gif_model_path=args.gif_model)
    print(f"wrote the answer of {doc} and the expectations of {readme}")
    if record and not args.no_gif:
        print(f"wrote {record['file']}: {record['frames']} frames, {record['bytes']:,} bytes, "
              + " beside ".join(q["label"] for q in record["policies"]))
    return 0
