"""The files and functions of the package one env step runs through, traced in Python
(``NUMBA_DISABLE_JIT=1``: the compiled functions run as their source), after a reset and
one warm-up step:

    NUMBA_DISABLE_JIT=1 python scripts/step_trace.py [ENV_ID] [--kwargs JSON]
"""

from __future__ import annotations

import argparse
import json
import os
import sys
from pathlib import Path

import gymnasium as gym
import numpy as np

import airship_gym  # registers the envs

ROOT = Path(airship_gym.__file__).resolve().parents[1]


def trace_step(env_id: str, kwargs: dict) -> dict[str, set[str]]:
    """``{file: {function}}`` of the package's code one ``step`` calls."""
    env = gym.make(env_id, **kwargs).unwrapped
    env.reset(seed=0)
    action = np.zeros(env.action_space.shape, dtype=np.float32)
    env.step(action)
    seen: dict[str, set[str]] = {}

    def profile(frame: object, event: str, arg: object) -> None:
        if event == "call":  # frame: a frame object
            path = Path(frame.f_code.co_filename)
            if path.is_relative_to(ROOT) and ".venv" not in path.parts:
                seen.setdefault(str(path.relative_to(ROOT)), set()).add(frame.f_code.co_name)

    sys.setprofile(profile)
    env.step(action)
    sys.setprofile(None)
    return seen


def main() -> None:
    parser = argparse.ArgumentParser(description=__doc__.split("\n\n")[0])
    parser.add_argument("env_id", nargs="?", default="airship_gym/AirshipGlide-v0")
    parser.add_argument("--kwargs", default="{}", help="env arguments as JSON")
    args = parser.parse_args()
    if os.environ.get("NUMBA_DISABLE_JIT") != "1":
        print("note: without NUMBA_DISABLE_JIT=1 the compiled functions are not traced")
    seen = trace_step(args.env_id, json.loads(args.kwargs))
    for path in sorted(seen):
        print(f"{path}: {', '.join(sorted(seen[path]))}")
    print(f"{len(seen)} files, {sum(map(len, seen.values()))} functions")


if __name__ == "__main__":
    main()
