"""``airship-gym demo``: the README's main job -- evaluate every baseline on each env's default."""

from __future__ import annotations

import argparse

from airship_gym.commands.output import markdown_table, print_json

DEMO_KEYS = {
    "airship_gym/PVTOLTrack-v0": [
        "rms_tracking_error", "max_tracking_error", "rms_error_y", "rms_error_z",
        "max_abs_phi", "control_effort", "episode_return", "diverged",
    ],
}


def register(sub: argparse._SubParsersAction) -> None:
    p = sub.add_parser("demo", help="evaluate the baselines on the built-in defaults")
    p.add_argument("--json", action="store_true", help="print one JSON object")
    p.set_defaults(func=run)


def run(args: argparse.Namespace) -> int:
    import airship_gym  # noqa: F401
    from airship_gym.evaluation import evaluate
    from baselines import baseline_names, make_baseline

    report: dict[str, dict] = {}
    for env_id, keys in DEMO_KEYS.items():
        rows = []
        for name in baseline_names(env_id):
            res = evaluate(env_id, lambda env, n=name: make_baseline(n, env))["mean"]
            report.setdefault(env_id, {})[name] = res
            rows.append([name, *[res[k] for k in keys]])
        if not args.json:
            print(f"\n## {env_id} (default kwargs, seed 0)\n")
            print(markdown_table(["policy", *keys], rows))
    if args.json:
        print_json(report)
    return 0
