"""``airship-gym compare``: baselines and trained models on a fixed-seed suite, one evaluator."""

from __future__ import annotations

import argparse
import sys
from pathlib import Path

from airship_gym.checks import (
    MAX_EPISODES,
    MAX_JOBS,
    check_env_ids,
    check_writable_dir,
    int_in,
    positive_float,
)
from airship_gym.render.video import VIDEO_FORMATS

MAX_VIDEO_SPEEDUP = 1000.0


def register(sub: argparse._SubParsersAction) -> None:
    p = sub.add_parser("compare", help="compare models and baselines on an evaluation suite")
    p.add_argument("--env", required=True, help="env id, e.g. airship_gym/PVTOLTrack-v0")
    p.add_argument("--models", nargs="*", default=[], metavar="[LABEL=]PATH",
                   help="model zips or run directories")
    p.add_argument("--baselines", nargs="*", default=None, metavar="NAME",
                   help="baseline names (default: every baseline of the env; none: --baselines)")
    p.add_argument("--suite", default="full",
                   help="full | demo | smoke | realistic (airship_gym.suites); on realistic the "
                        "baselines run with and without their estimator (NAME+ekf)")
    p.add_argument("--conditions", nargs="*", default=None, help="subset of the suite")
    p.add_argument("--episodes", type=int_in(1, MAX_EPISODES), default=None,
                   help=f"at most N seeds per condition (N <= {MAX_EPISODES})")
    p.add_argument("--out", default=None, help="write CSV/JSON/markdown/plots here")
    p.add_argument("--jobs", type=int_in(1, MAX_JOBS), default=1,
                   help=f"worker processes (at most {MAX_JOBS})")
    p.add_argument("--cache", default=None, metavar="DIR",
                   help="keep every finished episode and condition here; a rerun of the same "
                        "command resumes (within a condition too)")
    p.add_argument("--video", nargs="*", default=None, metavar="CONDITION",
                   help="also write a video of every policy flying the condition's first seed "
                        "side by side (default: the first condition) into --out")
    p.add_argument("--video-format", choices=VIDEO_FORMATS, default="mp4",
                   help="mp4 (H.264) or gif (default mp4)")
    p.add_argument("--video-speedup", type=positive_float, default=1.0,
                   metavar="X", help="X times the env's own speed-up (PVTOL real time, "
                                     "airship 10x; default 1)")
    p.add_argument("--no-plots", action="store_true")
    p.add_argument("--no-progress", action="store_true")
    p.add_argument("--json", action="store_true", help="print one JSON object")
    p.set_defaults(func=run)


def run(args: argparse.Namespace) -> int:
    from airship_gym import suites
    from airship_gym.comparison import PolicySpec, compare, markdown_tables, write_outputs
    from airship_gym.output import print_json
    from baselines import ESTIMATOR_SUFFIX, baseline_names, suite_baseline_names

    check_env_ids("--env", [args.env])
    known = baseline_names(args.env)
    names = suite_baseline_names(args.env, args.suite) if args.baselines is None else args.baselines
    unknown = [n for n in names if n.removesuffix(ESTIMATOR_SUFFIX) not in known]
    if unknown:
        raise ValueError(f"--baselines: {unknown} serve no policy for {args.env}; known: {known}")
    specs = [PolicySpec.baseline(n) for n in names] + [PolicySpec.model(m) for m in args.models]
    for spec, text in zip(specs[len(names):], args.models, strict=True):
        if not spec.label or not spec.target:
            raise ValueError(f"--models {text!r}: expected PATH or LABEL=PATH with both parts")
    conditions = suites.select(suites.suite(args.env, args.suite), args.conditions)
    filmed = None
    if args.video is not None:
        if not args.out:
            raise ValueError("--video: the video is written into --out; give --out DIR")
        if args.video_speedup > MAX_VIDEO_SPEEDUP:
            raise ValueError(f"--video-speedup: at most {MAX_VIDEO_SPEEDUP:g}, got "
                             f"{args.video_speedup:g}")
        filmed = suites.select(conditions, args.video) if args.video else conditions[:1]
    if args.out:  # before the evaluation, not after it
        check_writable_dir("--out", args.out)
    result = compare(args.env, specs, conditions, episodes=args.episodes, jobs=args.jobs,
                     progress=not args.no_progress, suite_name=args.suite,
                     cache_dir=args.cache)
    if args.out:
        write_outputs(result, args.out, plots=not args.no_plots)
    if filmed:
        from airship_gym.comparison_video import policy_video

        result["videos"] = [
            policy_video(args.env, specs, c, Path(args.out) / f"video_{c.name}.{args.video_format}",
                         speedup=args.video_speedup)
            for c in filmed]
        if not args.json:
            for v in result["videos"]:
                print(f"video: {v['path']} ({v['frames']} frames at {v['fps']:g} fps, "
                      f"{v['speedup']:g}x real time)", file=sys.stderr)
    if args.json:
        print_json({k: v for k, v in result.items() if k != "trajectories"})
    else:
        print(markdown_tables(result))
    return 0
