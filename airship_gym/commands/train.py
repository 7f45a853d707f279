"""``airship-gym train``: the same flags as ``python -m train.train`` (see :mod:`train.train`)."""

from __future__ import annotations

import argparse


def register(sub: argparse._SubParsersAction) -> None:
    from train.train import add_train_arguments

    p = sub.add_parser("train", help="train PPO/SAC (resumable; see train/hyperparams)")
    add_train_arguments(p)
    p.set_defaults(func=run)


def run(args: argparse.Namespace) -> int:
    from train.train import run as train_run

    return train_run(args)
