"""The ``airship-gym`` console script.

Each subcommand lives in :mod:`airship_gym.commands` as a module with
``register(subparsers)``; every subcommand that reports numbers takes ``--json`` and then
prints exactly one JSON object on stdout.
"""

from __future__ import annotations

import argparse
import importlib
import sys

COMMAND_MODULES = [
    "airship_gym.commands.demo",
    "airship_gym.commands.evaluate",
    "airship_gym.commands.train",
    "airship_gym.commands.compare",
    "airship_gym.commands.benchmark",
    "airship_gym.commands.report",
    "airship_gym.commands.tune",
    "airship_gym.commands.ablation",
    "airship_gym.commands.bench",
    "airship_gym.commands.equilibrium",
    "airship_gym.commands.linearize",
    "airship_gym.commands.reproduce",
]


def build_parser() -> argparse.ArgumentParser:
    parser = argparse.ArgumentParser(
        prog="airship-gym",
        description="Airship glide and PVTOL tracking environments, baselines and tools.",
    )
    sub = parser.add_subparsers(dest="command", required=True, metavar="COMMAND")
    for module_name in COMMAND_MODULES:
        importlib.import_module(module_name).register(sub)
    return parser


def main(argv: list[str] | None = None) -> int:
    parser = build_parser()
    args = parser.parse_args(argv)
    try:
        return int(args.func(args) or 0)
    except (ValueError, OSError) as exc:  # configuration errors: one clear line, exit code 2
        print(f"airship-gym {args.command}: error: {exc}", file=sys.stderr)
        return 2


if __name__ == "__main__":
    sys.exit(main())
