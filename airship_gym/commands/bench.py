"""``airship-gym bench``: env step rates against CartPole (:mod:`airship_gym.benchmarking`)."""

from __future__ import annotations

import argparse

from airship_gym.checks import check_env_ids, positive_int


def register(sub: argparse._SubParsersAction) -> None:
    p = sub.add_parser("bench", help="single/vector env step rates and PPO fps vs CartPole, "
                                     "ms per rendered frame")
    p.add_argument("--envs", nargs="*", default=None, help="env ids (default: all airship_gym)")
    p.add_argument("--quick", action="store_true", help="a test-sized run (seconds)")
    p.add_argument("--repeats", type=positive_int, default=None,
                   help="repeats (default 7, quick 2)")
    p.add_argument("--sizes", type=positive_int, nargs="*", default=None,
                   help="vector env sizes (default 1 16 256 4096; at most 100000)")
    p.add_argument("--threads", type=positive_int, default=None,
                   help="threads of the parallel vector rows (default: the cores; 1: none)")
    p.add_argument("--no-ppo", action="store_true", help="skip the PPO fps measurement")
    p.add_argument("--no-render", action="store_true",
                   help="skip the milliseconds per rgb_array frame")
    p.add_argument("--no-ppo-diagnostics", action="store_true",
                   help="skip the PPO rows of the envs with info={}")
    p.add_argument("--json", action="store_true", help="print one JSON object")
    p.set_defaults(func=run)


def run(args: argparse.Namespace) -> int:
    import airship_gym
    from airship_gym.benchmarking import (
        MAX_VECTOR_SIZE,
        RENDER_COLUMNS,
        RESULT_COLUMNS,
        VECTOR_SIZES,
        render_rows,
        result_rows,
        run_benchmark,
    )
    from airship_gym.output import markdown_table, print_json

    sizes = tuple(args.sizes) if args.sizes else ((1, 16) if args.quick else VECTOR_SIZES)
    if max(sizes) > MAX_VECTOR_SIZE:
        raise ValueError(f"--sizes: at most {MAX_VECTOR_SIZE} envs, got {max(sizes)}")
    env_ids = check_env_ids("--envs", args.envs) if args.envs else list(airship_gym.ENV_IDS)
    result = run_benchmark(env_ids, quick=args.quick,
                           repeats=args.repeats, sizes=sizes, ppo=not args.no_ppo,
                           ppo_diagnostics=not args.no_ppo_diagnostics, threads=args.threads,
                           render=not args.no_render)
    if args.json:
        print_json(result)
        return 0
    print(markdown_table(RESULT_COLUMNS, result_rows(result)))
    if result.get("render"):
        print("\nrender (rgb_array frames, wall clock)\n")
        print(markdown_table(RENDER_COLUMNS, render_rows(result)))
    for name, err in result["errors"].items():
        print(f"\n{name}: not measured ({err})")
    return 0
