"""``airship-gym equilibrium``: the steady-glide design of section 3.3 (eqs 42-49)."""

from __future__ import annotations

import argparse

from airship_gym.checks import finite_float
from airship_gym.output import markdown_table, print_json

KEYS = ("alpha_deg", "theta_deg", "u", "w", "r_y1", "m_q", "m_bar")


def register(sub: argparse._SubParsersAction) -> None:
    p = sub.add_parser("equilibrium", help="design a steady glide (Table 2; optional wind)")
    p.add_argument("--glide-angle", type=finite_float, required=True, metavar="DEG",
                   help="path angle [deg], positive climbing (ground path angle with wind)")
    p.add_argument("--airspeed", type=finite_float, required=True, metavar="V",
                   help="speed [m/s] (ground speed with wind)")
    p.add_argument("--wind-speed", type=finite_float, default=0.0, metavar="S",
                   help="constant wind speed [m/s]")
    p.add_argument("--wind-angle", type=finite_float, default=0.0, metavar="DEG",
                   help="direction the air moves toward [deg below the forward horizontal]")
    p.add_argument("--json", action="store_true", help="print one JSON object")
    p.set_defaults(func=run)


def run(args: argparse.Namespace) -> int:
    from airship_gym.airship.equilibrium import glide_equilibrium, glide_equilibrium_in_wind
    from airship_gym.validation import check_range

    check_range("--wind-speed", args.wind_speed, 0.0, 20.0)  # the glide envs' ranges
    check_range("--wind-angle", args.wind_angle, -360.0, 360.0)
    if args.wind_speed:
        eq = glide_equilibrium_in_wind(args.glide_angle, args.airspeed, args.wind_speed,
                                       args.wind_angle)
    else:
        eq = glide_equilibrium(args.glide_angle, args.airspeed)
    d = eq.as_dict()
    values = {k: d[k] for k in KEYS}
    if args.json:
        print_json({"glide_angle_deg": args.glide_angle, "airspeed": args.airspeed,
                    "wind_speed": args.wind_speed, "wind_angle_deg": args.wind_angle,
                    **values})
    else:
        print(markdown_table(["quantity", "value"], list(values.items()), digits=6))
    return 0
