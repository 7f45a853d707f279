"""``airship-gym linearize``: eigenvalues and controllability of eq (51) at a steady glide."""

from __future__ import annotations

import argparse

from airship_gym.checks import finite_float
from airship_gym.output import markdown_table, print_json


def register(sub: argparse._SubParsersAction) -> None:
    p = sub.add_parser("linearize", help="stability and controllability at a steady glide")
    p.add_argument("--glide-angle", type=finite_float, required=True, metavar="DEG",
                   help="path angle [deg], positive climbing")
    p.add_argument("--airspeed", type=finite_float, required=True, metavar="V",
                   help="airspeed [m/s]")
    p.add_argument("--json", action="store_true", help="print one JSON object")
    p.set_defaults(func=run)


def run(args: argparse.Namespace) -> int:
    from airship_gym.airship.equilibrium import glide_equilibrium
    from airship_gym.airship.linearization import stability_report

    report = stability_report(glide_equilibrium(args.glide_angle, args.airspeed))
    if args.json:
        print_json({"glide_angle_deg": args.glide_angle, "airspeed": args.airspeed, **report})
    else:
        rows = [[k, report[k]] for k in
                ("max_real_part", "unstable", "zero_eigenvalues", "controllability_rank")]
        print(markdown_table(["quantity", "value"], rows))
        print()
        print(markdown_table(["eigenvalue", "re", "im"],
                             [[i + 1, re, im] for i, (re, im) in
                              enumerate(report["eigenvalues"])]))
    return 0
