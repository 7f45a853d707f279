"""The launch of one training as an ``airship-gym train`` subprocess, for every study.

A study names a run by its flags (:class:`Training`): :meth:`Training.command` is the
command of a new run (``--out``) or of a started one (``--resume``), :meth:`Training.shown`
the command as the docs show it. :func:`start` runs a command with its output appended to
``RUN/train.log`` after a ``$ command`` line, in a process group of its own, so a signal
reaches it only through the study: :class:`Launches` sends SIGTERM to the live trainings on
SIGINT/SIGTERM (each checkpoints and exits with ``128 + 15``); a Ray task signals its own
(:mod:`train.studies.ray_benchmark`). A cut run resumes from its newest checkpoint.
"""

from __future__ import annotations

import os
import shlex
import signal
import subprocess
import sys
import threading
from dataclasses import dataclass
from pathlib import Path
from typing import Any

from airship_gym.budget import unscaled_environment
from train.run.training import run_status

LOG_FILE = "train.log"


@dataclass(frozen=True)
class Training:
    """One training of a study: ``airship-gym train`` with these flags (``timesteps`` None:
    the block's budget; ``flags``: ``--residual-on``, ``--env-kwargs``, ``-p``, ...)."""

    algo: str
    env_id: str
    seed: int
    timesteps: int | None = None
    flags: tuple[str, ...] = ()

    def _run(self) -> list[str]:
        return ["--algo", self.algo, "--env", self.env_id, "--seed", str(self.seed)]

    def _budget(self) -> list[str]:
        return ["--timesteps", str(self.timesteps)] if self.timesteps else []

    def shown(self) -> str:
        """The command as the docs show it (without its output flags)."""
        return f"airship-gym train {shlex.join([*self._run(), *self._budget(), *self.flags])}"

    def command(self, run_dir: Path) -> list[str]:
        """The command that trains the run in ``run_dir``: new, or ``--resume`` once started."""
        cmd = [sys.executable, "-m", "airship_gym.cli", "train", "--no-progress-bar", "--json"]
        cmd += self._budget()
        if run_status(run_dir) == "new":
            return [*cmd, *self._run(), "--out", str(run_dir), *self.flags]
        return [*cmd, "--resume", str(run_dir)]

    def status(self, run_dir: Path) -> str:
        """``"new"``, ``"partial"`` or ``"complete"`` (:func:`train.run.training.run_status`)."""
        return run_status(run_dir, self.timesteps or None)

    def planned(self, run_dir: Path) -> str:
        """A dry run's line: ``[status] command``."""
        return f"[{self.status(run_dir)}] {shown_command(self.command(run_dir))}"


def shown_command(cmd: list[str]) -> str:
    """A :meth:`Training.command` as typed: ``airship-gym train ...``."""
    return shlex.join(["airship-gym", *cmd[3:]])


def environment(budget_scaled: bool = True) -> dict[str, str]:
    """A training's environment: this process's with one BLAS thread, without
    ``AIRSHIP_GYM_BUDGET_SCALE`` when the study's budgets are ``budget_scaled`` already."""
    env = unscaled_environment(dict(os.environ)) if budget_scaled else dict(os.environ)
    return {**env, "OMP_NUM_THREADS": "1", "MKL_NUM_THREADS": "1"}


def start(cmd: list[str], run_dir: Path, env: dict[str, str]) -> subprocess.Popen:
    """``cmd`` running in a process group of its own, its output appended to the run's log."""
    run_dir.mkdir(parents=True, exist_ok=True)
    with open(run_dir / LOG_FILE, "a", encoding="utf-8") as log:
        log.write(f"$ {shlex.join(cmd)}\n")
        log.flush()
        return subprocess.Popen(
            cmd, stdout=log, stderr=subprocess.STDOUT, env=env, start_new_session=True
        )


class Launches:
    """The trainings a study runs, from any thread. While its handlers are in place
    (:meth:`handle_signals`), SIGINT/SIGTERM stop new launches and send SIGTERM to the live
    ones; :attr:`signum` is the signal received."""

    def __init__(self, env: dict[str, str]) -> None:
        self.env = env
        self.procs: set[subprocess.Popen] = set()
        self.lock = threading.Lock()
        self.signum: int | None = None
        self.previous: dict[int, Any] = {}

    def handle(self, signum: int, frame: Any) -> None:
        self.signum = signum
        with self.lock:
            for p in self.procs:
                if p.poll() is None:
                    p.send_signal(signal.SIGTERM)

    def handle_signals(self) -> None:
        """Ours for SIGINT and SIGTERM (again over any handler installed since)."""
        for s in (signal.SIGINT, signal.SIGTERM):
            self.previous.setdefault(s, signal.signal(s, self.handle))

    def restore_signals(self) -> None:
        """The handlers from before :meth:`handle_signals`."""
        for s, h in self.previous.items():
            signal.signal(s, h)

    def run(self, training: Training, run_dir: Path, name: str | None = None) -> int:
        """Train ``training`` in ``run_dir`` to its end (nothing when complete); its exit code
        (-1: not launched, a signal came first), announced on stderr as ``name -> exit N``."""
        if self.signum is not None:
            return -1
        if training.status(run_dir) == "complete":
            return 0
        proc = start(training.command(run_dir), run_dir, self.env)
        with self.lock:
            self.procs.add(proc)
        rc = proc.wait()
        with self.lock:
            self.procs.discard(proc)
        if name is not None:
            print(f"{name} -> exit {rc}", file=sys.stderr)
        return rc
