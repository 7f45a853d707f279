"""The training benchmark on Ray (``airship-gym benchmark --ray [ADDRESS]``).

The same plan, commands and caches as the local runner (:mod:`train.studies.benchmark`),
scheduled as Ray tasks of one CPU each: a training task gets the run directory as it is on the
driver (an archive: nothing for a new run, the checkpoints of a cut one), launches the same
``airship-gym train`` command (:mod:`train.studies.launcher`) in a scratch copy and returns
the directory, which the driver swaps into ``runs/`` as each task ends. A comparison shard
is one (policy, condition) cell: the task gets the model's files, plays the condition's seeds
with the shared evaluator and returns the rows, which the driver stores in the comparison
cache, so :func:`airship_gym.comparison.compare` then builds the table from the cache exactly
as the local runner's.

A signal on the driver sets a stop flag the training tasks poll: each sends SIGTERM to its
run once the run is training (which then checkpoints, as under the local runner) and
returns the directory, so a cut run resumes from its newest checkpoint.
"""

from __future__ import annotations

import signal
import sys
import tempfile
import time
from collections.abc import Callable
from pathlib import Path
from typing import Any

from train.studies.launcher import Training, environment, start
from train.studies.ray_tasks import pack, replace_folder, unpack

POLL_S = 1.0


class StopFlag:
    """Set by the driver on a signal; training tasks poll it (a Ray actor)."""

    def __init__(self) -> None:
        self.stop = False

    def set(self) -> None:
        self.stop = True

    def is_set(self) -> bool:
        return self.stop


def train_task(name: str, training: Training, archive: bytes | None,
               flag: Any) -> tuple[int, bytes | None]:
    """Train (or resume) ``training`` in a scratch directory ``name`` holding ``archive``;
    exit code and the directory."""
    import ray

    from airship_gym.comparison import LEARNING_CURVE_FILE

    if ray.get(flag.is_set.remote()):
        return -1, None
    with tempfile.TemporaryDirectory() as tmp:
        run_dir = Path(tmp) / name
        if archive:
            unpack(archive, run_dir)
        proc = start(training.command(run_dir), run_dir, environment())  # the plan is scaled
        requested = signalled = False
        while proc.poll() is None:
            requested = requested or ray.get(flag.is_set.remote())
            # signal a new run once it trains (its first evaluation is written): in start-up
            # SIGTERM finds no handler and kills it; a resumed run, signalled at once,
            # loses nothing that way (its checkpoints are the archive's)
            if requested and not signalled and (run_dir / LEARNING_CURVE_FILE).is_file():
                proc.send_signal(signal.SIGTERM)
                signalled = True
            time.sleep(POLL_S)
        return proc.returncode, pack(run_dir)


def train_on_ray(ray: Any, trainings: dict[Any, Training], run_dirs: dict[Any, Path],
                 signalled: Callable[[], bool]) -> dict[Any, int]:
    """Every run (a key of ``trainings``, with ``env_id`` and ``name``) as a Ray task
    training in ``run_dirs[run]``; each returned directory replaces the driver's as it ends.

    ``signalled()`` is polled: once true the stop flag is set and in-flight runs checkpoint.
    """
    flag = ray.remote(num_cpus=0)(StopFlag).remote()
    task = ray.remote(num_cpus=1)(train_task)
    pending = {}
    for r, t in trainings.items():
        d = run_dirs[r]
        archive = pack(d) if d.is_dir() and any(d.iterdir()) else None
        ref = task.remote(r.name, t, archive, flag)
        pending[ref] = r
    codes: dict[Any, int] = {}
    stopped = False
    while pending:
        if signalled() and not stopped:
            flag.set.remote()
            stopped = True
        done, _ = ray.wait(list(pending), num_returns=1, timeout=POLL_S)
        for ref in done:
            r = pending.pop(ref)
            rc, archive = ray.get(ref)
            if archive is not None:
                replace_folder(archive, run_dirs[r])
            codes[r] = rc
            if rc != -1:
                print(f"benchmark[ray]: {r.env_id} {r.name} -> exit {rc}", file=sys.stderr)
    return codes


def model_files(target: str | Path) -> tuple[str, bytes]:
    """The files a model needs to load elsewhere (zip, metadata, statistics): name, archive."""
    from airship_gym.models import read_model_metadata, resolve_model_path

    path = resolve_model_path(target)
    meta = read_model_metadata(path)
    names = [path.name]
    if path.with_suffix(".json").is_file():
        names.append(path.with_suffix(".json").name)
    if meta.get("vecnormalize"):
        names.append(meta["vecnormalize"])
    return path.name, pack(path.parent, names)


def shard_task(env_id: str, spec: Any, condition: Any, episodes: int | None,
               model: tuple[str, bytes] | None) -> tuple[list[dict[str, Any]], Any]:
    """One (policy, condition) cell of the comparison, played where the task runs."""
    from dataclasses import replace

    from airship_gym.comparison import evaluate_condition

    if model is None:
        return evaluate_condition(env_id, spec, condition, episodes)
    with tempfile.TemporaryDirectory() as tmp:
        name, archive = model
        unpack(archive, tmp)
        return evaluate_condition(env_id, replace(spec, target=str(Path(tmp) / name)),
                                  condition, episodes)


def fill_compare_cache(ray: Any, env_id: str, specs: list[Any], conditions: list[Any],
                       episodes: int | None, cache_dir: Path) -> int:
    """Evaluate every uncached (policy, condition) cell as a Ray task; cells computed."""
    from airship_gym.comparison import _cache_file  # the local runner's cache key
    from airship_gym.output import atomic_write_json

    task = ray.remote(num_cpus=1)(shard_task)
    files = {s.label: model_files(s.target) for s in specs if s.kind == "model"}
    refs = {}
    for s in specs:
        for c in conditions:
            path = _cache_file(cache_dir, env_id, s, c, episodes)
            if not path.is_file():
                refs[task.remote(env_id, s, c, episodes, files.get(s.label))] = path
    for ref, path in refs.items():
        rows, traj = ray.get(ref)
        atomic_write_json(path, {"rows": rows, "trajectory": traj})
    return len(refs)
