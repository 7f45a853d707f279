"""``airship-gym train``: one PPO or SAC run (:mod:`train.run.training`), new or resumed."""

from __future__ import annotations

import argparse
import json
import sys
from pathlib import Path
from typing import TYPE_CHECKING

from airship_gym.checks import int_in, nonnegative_int, positive_float, positive_int

if TYPE_CHECKING:
    from train.run.config import TrainConfig


def register(sub: argparse._SubParsersAction) -> None:
    from train.run.config import MAX_N_ENVS
    from train.run.training import ALGOS

    p = sub.add_parser("train", help="train PPO/SAC (resumable; see train/hyperparams)")
    p.add_argument("--algo", choices=ALGOS, help="ppo or sac (required unless --resume)")
    p.add_argument("--env", help="env id, e.g. airship_gym/PVTOLTrack-v0")
    p.add_argument("--env-kwargs", default=None, help="JSON object of env kwargs")
    p.add_argument("--timesteps", type=positive_float, default=None,
                   help="total budget (default: YAML)")
    p.add_argument("--seed", type=nonnegative_int, default=None, help="default 0")
    p.add_argument("--n-envs", type=int_in(1, MAX_N_ENVS), default=None,
                   help=f"parallel envs, at most {MAX_N_ENVS} (default: YAML)")
    p.add_argument("--out", default=None, help="run directory (default runs/<algo>-<env>-s<seed>)")
    p.add_argument("--resume", default=None, metavar="DIR",
                   help="continue the run in DIR from its newest checkpoint")
    p.add_argument("--residual-on", default=None, metavar="BASELINE",
                   help="learn a residual on top of this baseline (e.g. iid-lqr)")
    p.add_argument("--hyperparams", default=None, metavar="FILE",
                   help="YAML file (default train/hyperparams/<algo>.yml)")
    p.add_argument("-p", "--param", action="append", default=[], metavar="KEY=VALUE",
                   help="override a hyperparameter (YAML value; dotted keys nest)")
    p.add_argument("--torch-threads", type=positive_int, default=1,
                   help="torch threads (1: fastest per process on 2 shared cores)")
    p.add_argument("--no-progress-bar", action="store_true")
    p.add_argument("--json", action="store_true", help="print one JSON summary at the end")
    p.set_defaults(func=run)


def config_from_args(args: argparse.Namespace) -> tuple[TrainConfig, Path]:
    """The run's config and directory: a new run's from the flags, ``--resume``'s from its
    ``run.json`` (only ``--timesteps`` and ``--torch-threads`` may change it)."""
    from airship_gym.checks import check_writable_dir
    from train.run.config import check_timesteps, new_run_config
    from train.run.training import default_out, saved_config

    if args.resume:
        cfg = saved_config(args.resume)
        check_resume_flags(args, cfg)
        if args.timesteps is not None:  # extend (or set) the budget
            cfg.total_timesteps = check_timesteps(args.timesteps)
        cfg.torch_threads = args.torch_threads
        return cfg, Path(args.resume)
    if not args.algo or not args.env:
        raise ValueError("--algo and --env are required (or --resume DIR)")
    cfg = new_run_config(
        args.algo, args.env, seed=0 if args.seed is None else args.seed,
        timesteps=args.timesteps, n_envs=args.n_envs, env_kwargs=args.env_kwargs,
        residual_on=args.residual_on, hyperparams=args.hyperparams, params=args.param,
    )
    cfg.torch_threads = args.torch_threads
    out = Path(args.out) if args.out else default_out(cfg)
    check_writable_dir("--out", out)
    return cfg, out


def check_resume_flags(args: argparse.Namespace, cfg: TrainConfig) -> None:
    """``ValueError`` for a flag given with ``--resume`` that would change the saved run
    (only ``--timesteps``, ``--torch-threads`` and output flags may be given)."""
    kept = {"--algo": (args.algo, cfg.algo), "--env": (args.env, cfg.env_id),
            "--seed": (args.seed, cfg.seed), "--n-envs": (args.n_envs, cfg.n_envs)}
    problems = [f"{flag} {new!r} (the run has {old!r})" for flag, (new, old) in kept.items()
                if new is not None and new != old]
    problems += [flag for flag, value in (("--env-kwargs", args.env_kwargs), ("-p", args.param),
                                          ("--hyperparams", args.hyperparams),
                                          ("--residual-on", args.residual_on),
                                          ("--out", args.out)) if value]
    if problems:
        raise ValueError(f"--resume {args.resume}: cannot change the saved run "
                         f"({', '.join(problems)}); start a new run with another --out")


def run(args: argparse.Namespace) -> int:
    from train.run.training import train

    cfg, run_dir = config_from_args(args)
    summary = train(cfg, run_dir, resume=bool(args.resume),
                    progress_bar=not args.no_progress_bar)
    if args.json:
        print(json.dumps(summary, indent=2, default=str))
    else:
        print(f"{summary['status']}: {summary['num_timesteps']} timesteps in {run_dir}",
              file=sys.stderr)
    return int(summary["exit_code"])
