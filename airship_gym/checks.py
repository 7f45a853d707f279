"""Checks of command-line values, done before any long work starts.

argparse ``type=`` converters (:func:`positive_int`, :func:`nonnegative_int`,
:func:`int_in`, :func:`positive_float`, :func:`finite_float`) turn a bad flag into argparse's
usage-and-error lines; the others raise ``ValueError`` naming the flag, which
:func:`airship_gym.cli.main` prints as one line (exit code 2), never a traceback.
"""

from __future__ import annotations

import argparse
import inspect
import math
import os
import tempfile
from collections.abc import Callable, Iterable, Mapping
from pathlib import Path
from typing import Any

MAX_EPISODES = 100
"""Episodes of one evaluation (``evaluate --episodes``, ``compare`` / ``benchmark
--episodes`` per condition, a training's ``eval_episodes``): 100 PVTOL or 6-DOF episodes of a
baseline take 2-3 min (1.2-1.4 s each, measured)."""
MAX_JOBS = 8
"""Worker processes of ``compare`` (each holds its envs and compiled steps, ~0.3 GB)."""
MAX_TRAINING_PROCESSES = 6
"""Trainings at once on this machine (``benchmark --jobs``, ``tune --workers`` without
``--ray``): each is a process of 0.5-0.7 GB, so 6 stay within 4 GiB."""


def positive_int(text: str) -> int:
    """An integer >= 1 (argparse type)."""
    return _int_in(text, 1)


def nonnegative_int(text: str) -> int:
    """An integer >= 0 (argparse type)."""
    return _int_in(text, 0)


def int_in(low: int, high: int) -> Callable[[str], int]:
    """The argparse type of an integer in ``[low, high]``."""
    return lambda text: _int_in(text, low, high)


def _int_in(text: str, low: int, high: int | None = None) -> int:
    allowed = f">= {low}" if high is None else f"in [{low}, {high}]"
    try:
        value = int(text)
    except ValueError:
        raise argparse.ArgumentTypeError(f"must be an integer {allowed}, got {text!r}") from None
    if value < low or (high is not None and value > high):
        raise argparse.ArgumentTypeError(f"must be an integer {allowed}, got {text!r}")
    return value


def _float_where(text: str, ok: Callable[[float], bool], allowed: str) -> float:
    try:
        value = float(text)
    except ValueError:
        raise argparse.ArgumentTypeError(f"must be {allowed}, got {text!r}") from None
    if not (math.isfinite(value) and ok(value)):
        raise argparse.ArgumentTypeError(f"must be {allowed}, got {text!r}")
    return value


def positive_float(text: str) -> float:
    """A finite number > 0 (argparse type); ``1e6`` and ``2.5e5`` are fine, ``inf`` is not."""
    return _float_where(text, lambda v: v > 0, "a finite number > 0")


def finite_float(text: str) -> float:
    """A finite number (argparse type): ``nan`` and ``inf`` are refused."""
    return _float_where(text, lambda v: True, "a finite number")


def check_env_ids(flag: str, env_ids: Iterable[str]) -> list[str]:
    """``env_ids`` unchanged, or ``ValueError`` naming ``flag``, the unknown ids and the
    registered ones."""
    import airship_gym  # noqa: F401  (registers the envs)
    from airship_gym.registry import ENVS

    env_ids = list(env_ids)
    unknown = [e for e in env_ids if e not in ENVS]
    if unknown:
        raise ValueError(f"{flag}: unknown env id(s) {unknown}; registered: {sorted(ENVS)}")
    return env_ids


def env_class(env_id: str) -> type:
    """The single-env class of a registered id."""
    from airship_gym.registry import env_record, load

    return load(env_record(env_id).entry_point)


def check_env_kwargs(flag: str, env_id: str, kwargs: Mapping[str, Any]) -> dict[str, Any]:
    """``kwargs`` unchanged once the env accepts them: unknown keys listed with the known
    ones, and the env built once, so a bad value fails here naming ``flag`` and its field."""
    check_env_ids("--env", [env_id])
    cls = env_class(env_id)
    known = sorted(inspect.signature(cls).parameters)
    unknown = sorted(set(kwargs) - set(known))
    if unknown:
        raise ValueError(f"{flag}: {env_id} has no argument(s) {unknown}; known: {known}")
    try:
        cls(**kwargs).close()
    except (TypeError, ValueError) as exc:
        raise ValueError(f"{flag}: {exc}") from None
    return dict(kwargs)


def check_not_a_file(flag: str, path: str | os.PathLike[str]) -> Path:
    """``path`` as a Path unless it exists and is not a directory (``ValueError`` naming
    ``flag``); nothing is created."""
    out = Path(path)
    if out.exists() and not out.is_dir():
        raise ValueError(f"{flag} {str(out)!r} is a file, not a directory")
    return out


def check_writable_dir(flag: str, path: str | os.PathLike[str]) -> Path:
    """``path`` as a directory that exists (created if needed) and takes new files, else
    ``ValueError`` naming ``flag`` (checked before a long evaluation or training)."""
    out = check_not_a_file(flag, path)
    try:
        out.mkdir(parents=True, exist_ok=True)
        with tempfile.NamedTemporaryFile(dir=out, prefix=".write-test-"):
            pass
    except OSError as exc:
        raise ValueError(f"{flag} {str(out)!r} is not writable: {exc.strerror or exc}") from None
    return out
