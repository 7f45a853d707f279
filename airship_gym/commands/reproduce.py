"""``airship-gym reproduce TARGET``: rerun a paper's simulations, write figures and tables."""

from __future__ import annotations

import argparse

from airship_gym.output import print_json
from airship_gym.reproduction import TARGETS


def register(sub: argparse._SubParsersAction) -> None:
    p = sub.add_parser("reproduce", help="reproduce a paper's simulations (figures + tables)")
    p.add_argument("target", choices=sorted(TARGETS), help="which paper to reproduce")
    p.add_argument("--out", default=None,
                   help="output directory (default: results/reproduce/TARGET)")
    p.add_argument("--json", action="store_true", help="print one JSON object")
    p.add_argument("--no-progress", action="store_true", help="no progress bar on stderr")
    p.set_defaults(func=run)


def run(args: argparse.Namespace) -> int:
    from airship_gym.checks import check_writable_dir
    from airship_gym.reproduction import load_target

    target = load_target(args.target)
    out = check_writable_dir("--out", args.out or target.DEFAULT_OUT)
    result = target.run(target.default_config(), str(out), progress=not args.no_progress)
    if args.json:
        print_json(result)
    else:
        print(target.markdown(result))
    return 0
