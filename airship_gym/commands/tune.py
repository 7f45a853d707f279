"""``airship-gym tune``: Optuna search of a block's hyperparameters (:mod:`train.studies.tune`)."""

from __future__ import annotations

import argparse
from pathlib import Path

from airship_gym.budget import scaled_count
from airship_gym.checks import nonnegative_int, positive_float, positive_int


def register(sub: argparse._SubParsersAction) -> None:
    p = sub.add_parser("tune", help="hyperparameter search on the shared metric (Optuna; "
                                    "resumable: rerun with the same storage)")
    p.add_argument("--env", required=True, help="env id, e.g. airship_gym/PVTOLTrack-v0")
    p.add_argument("--algo", required=True, choices=("ppo", "sac"))
    p.add_argument("--trials", type=positive_int, default=20,
                   help="trials of the study (all workers)")
    p.add_argument("--timeout", type=positive_float, default=None, metavar="S",
                   help="stop starting trials after S seconds (per worker)")
    p.add_argument("--timesteps", type=positive_float, default=None,
                   help="budget per trial (default: the block's n_timesteps)")
    p.add_argument("--evaluations", type=positive_int, default=4,
                   help="evaluations per trial, each reported to the median pruner")
    p.add_argument("--storage", default=None, metavar="URL",
                   help="Optuna storage: FILE.log (journal, one machine) or an RDB URL "
                        "(default OUT/study.log)")
    p.add_argument("--study-name", default=None, help="default <algo>-<env>")
    p.add_argument("--workers", type=positive_int, default=1,
                   help="parallel workers sharing the storage (processes, or Ray tasks)")
    p.add_argument("--ray", nargs="?", const="local", default=None, metavar="ADDRESS",
                   help="run the workers as Ray tasks: a local instance, or join ADDRESS "
                        "(auto, ray://host:port)")
    p.add_argument("--out", default=None, help="trials and results (default runs/tune/...)")
    p.add_argument("--seed", type=nonnegative_int, default=0, help="sampler and training seed")
    p.add_argument("--env-kwargs", default=None, help="JSON object of training env kwargs")
    p.add_argument("-p", "--param", action="append", default=[], metavar="KEY=VALUE",
                   help="fixed hyperparameter override under every trial")
    p.add_argument("--json", action="store_true", help="print the summary as one JSON object")
    p.set_defaults(func=run)


def run(args: argparse.Namespace) -> int:
    from airship_gym.output import parse_json_dict, print_json
    from train.run.config import parse_overrides
    from train.run.training import env_short
    from train.studies.tune import TuneConfig, check_study, run_tune
    from train.studies.tune_report import write_results

    try:
        import optuna  # noqa: F401
        import rl_zoo3  # noqa: F401
    except ImportError:
        raise ValueError("tune needs the 'tune' extra: pip install -e '.[tune]'") from None
    name = args.study_name or f"{args.algo}-{env_short(args.env)}"
    out = Path(args.out or Path("runs") / "tune" / name).resolve()
    cfg = TuneConfig(
        algo=args.algo, env_id=args.env, out=str(out),
        storage=args.storage or str(out / "study.log"), study_name=name,
        trials=scaled_count(args.trials, minimum=min(args.trials, 2)),  # AIRSHIP_GYM_BUDGET_SCALE
        timesteps=int(args.timesteps) if args.timesteps else None,
        evaluations=args.evaluations, seed=args.seed, overrides=parse_overrides(args.param),
        env_kwargs=parse_json_dict("--env-kwargs", args.env_kwargs), timeout=args.timeout,
    )
    check_study(cfg, args.workers, args.ray)
    rc = run_tune(cfg, workers=args.workers, ray=args.ray)
    if rc != 0:
        return rc
    summary = write_results(cfg)
    if args.json:
        print_json(summary)
    else:
        print((out / "summary.md").read_text(encoding="utf-8"))
        if summary.get("best_trial") is not None:
            print(f"best block: {out / 'best.yml'}")
    return 0
