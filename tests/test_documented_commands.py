"""Every command README.md and docs/*.md show runs as shown.

* A fenced shell line runs through ``bash`` in a scratch directory per document (in document
  order, so a ``compare`` finds the model the ``train`` above it wrote), with ``.venv/bin``
  first on PATH and ``AIRSHIP_GYM_BUDGET_SCALE`` set (:mod:`airship_gym.budget`: every
  budget shrunk, no stage skipped). It must exit 0, print no ``Traceback`` and write the
  files it promises (:func:`promised_outputs`). Placeholders run against local stand-ins
  (:data:`STAND_INS`); the commands that cannot run here are in
  :data:`documented_commands.NOT_RUN` with the reason.
* A fenced python block runs as a script.
* A command table's cell is a usage line: its program answers ``--help`` and lists every flag
  the cell shows; the generated benchmark tables' training commands are the ones
  ``airship-gym benchmark --dry-run`` prints.

Set ``DOC_COMMAND_TIMES=FILE`` to append each command's wall time to FILE (JSON lines).
"""

from __future__ import annotations

import functools
import json
import os
import re
import shlex
import shutil
import subprocess
import sys
import time
from pathlib import Path

import pytest
from documented_commands import ROOT, DocCommand, documented_commands, not_run_reason

BUDGET_SCALE = "0.002"
TIMEOUT = 900
COMMANDS = documented_commands()
RUNNABLE = [c for c in COMMANDS if c.kind in ("shell", "python")]
SYNOPSES = [c for c in COMMANDS if c.kind == "synopsis"]
VENV_BIN = Path(sys.executable).parent
LINKED = ("Makefile", "pyproject.toml", "scripts", "train", "airship_gym", "baselines", ".venv")
"""Checkout entries linked into each scratch directory (``make demo`` and ``-conf
train/hyperparams/ppo.yml`` resolve as in a checkout; outputs land in the scratch dir)."""
COPIED = ("README.md", "docs")
"""Checkout entries copied into it: ``benchmark --write-docs`` rewrites the copies."""


class Scratch:
    """One document's working directory and the state its commands share."""

    def __init__(self, path: Path) -> None:
        self.path = path
        for name in LINKED:
            if (ROOT / name).exists():
                (path / name).symlink_to(ROOT / name)
        for name in COPIED:
            copy = shutil.copytree if (ROOT / name).is_dir() else shutil.copy2
            copy(ROOT / name, path / name)
        self.previous: dict[str, str] = {}  # program + subcommand -> its last full arguments
        self.ray_started = False

    def env(self) -> dict[str, str]:
        return {**os.environ, "PATH": f"{VENV_BIN}{os.pathsep}{os.environ.get('PATH', '')}",
                "AIRSHIP_GYM_BUDGET_SCALE": BUDGET_SCALE, "MPLBACKEND": "Agg",
                "OMP_NUM_THREADS": "1", "PYTHONUNBUFFERED": "1"}


STAND_INS: list[tuple[str, str, str]] = [
    # (pattern, replacement, why); the replacement may use {scratch} and {root}
    (r"<repo>", "{root}", "the checkout stands in for the repository"),
    (r"postgresql://\S+", "sqlite:///{scratch}/optuna.db",
     "an SQLite file stands in for the database server"),
    (r"<head-host>", "127.0.0.1", "this machine stands in for the head node (a local "
                                  "`ray start --head`, see ensure_ray_cluster)"),
    (r"<cores>", "1", "one CPU per node keeps the stand-in cluster small"),
]
APPENDED: list[tuple[str, str, str]] = [
    # (command prefix, appended flags, why)
    ("tensorboard ", "--inspect", "prints the logs' summary and exits instead of serving"),
    ("python -m rl_zoo3.train ", "-n 2000",
     "RL Zoo's own budget flag (it reads no AIRSHIP_GYM_BUDGET_SCALE)"),
    ("ray start ", "--disable-usage-stats", "no usage-stats prompt"),
]


def runnable(command: DocCommand, scratch: Scratch) -> str:
    """The shell text the test runs for ``command`` (stand-ins applied)."""
    text = command.text
    words = text.split()
    key = " ".join(words[:2])
    if len(words) > 2 and words[2] == "...":  # "airship-gym tune ... --workers 2"
        text = text.replace(" ... ", f" {scratch.previous[key]} ", 1)
    elif len(words) > 2 and words[0] == "airship-gym":
        scratch.previous[key] = " ".join(words[2:])
    for pattern, replacement, _ in STAND_INS:
        text = re.sub(pattern, replacement.format(scratch=scratch.path, root=ROOT), text)
    for prefix, flags, _ in APPENDED:
        if text.startswith(prefix):
            text = f"{text} {flags}"
    return text


def _flag(args: list[str], name: str) -> str | None:
    return args[args.index(name) + 1] if name in args and args.index(name) + 1 < len(args) \
        else None


def promised_outputs(text: str, cwd: Path) -> list[Path]:
    """The files ``text`` promises to write (README's and the commands' own --help)."""
    args = shlex.split(text) if "&&" not in text else []
    out = _flag(args, "--out")
    if args[:2] == ["airship-gym", "reproduce"]:
        base = cwd / (out or f"results/reproduce/{args[2]}")
        figures = sorted(base.glob("*.png"))
        return [base / f"{args[2]}.json", base / f"{args[2]}.md", *(figures or [base / "*.png"])]
    if args[:2] == ["airship-gym", "compare"] and out:
        return [cwd / out / name for name in ("episodes.csv", "episodes.json", "summary.json",
                                              "table.md")]
    if args[:2] == ["airship-gym", "train"]:
        run = _flag(args, "--resume") or out
        return [cwd / run / "model.zip", cwd / run / "model.json"] if run else []
    if args[:2] == ["make", "demo"]:
        return [cwd / "results" / "demo"]
    if args[:3] == ["python", "-m", "rl_zoo3.train"]:
        return [cwd / "logs" / _flag(args, "--algo")]
    if args[:2] == ["airship-gym", "tune"] and out:
        return [Path(out) if Path(out).is_absolute() else cwd / out]
    return []


SCRATCH: dict[str, Scratch] = {}


@pytest.fixture(scope="module")
def scratch_dirs(tmp_path_factory: pytest.TempPathFactory):
    def scratch(doc: str) -> Scratch:
        if doc not in SCRATCH:
            SCRATCH[doc] = Scratch(tmp_path_factory.mktemp(re.sub(r"\W", "_", doc)))
        return SCRATCH[doc]

    yield scratch
    if any(s.ray_started for s in SCRATCH.values()):
        subprocess.run(["ray", "stop", "--force"], env=next(iter(SCRATCH.values())).env(),
                       capture_output=True, timeout=120)


def ensure_ray_cluster(scratch: Scratch) -> None:
    """A Ray head on this machine (port 6379, client port 10001) for a command that joins
    one, started as docs/ray.md starts it unless one runs already."""
    env = scratch.env()
    if subprocess.run(["ray", "status"], env=env, capture_output=True, timeout=120).returncode:
        token = subprocess.run(["ray", "get-auth-token", "--generate"], env=env,
                               capture_output=True, text=True, timeout=120)
        assert token.returncode == 0, token.stderr  # Ray >= 2.59 starts no head without it
        started = subprocess.run(["ray", "start", "--head", "--port=6379", "--num-cpus=2",
                                  "--disable-usage-stats"], env=env, capture_output=True,
                                 text=True, timeout=300)
        assert started.returncode == 0, started.stderr
        scratch.ray_started = True


def _record_time(command: DocCommand, seconds: float) -> None:
    if os.environ.get("DOC_COMMAND_TIMES"):
        with open(os.environ["DOC_COMMAND_TIMES"], "a") as fh:
            fh.write(json.dumps({"command": command.id, "text": command.text[:200],
                                 "seconds": round(seconds, 1)}) + "\n")


@pytest.mark.integration
@pytest.mark.parametrize("command", RUNNABLE, ids=[c.id for c in RUNNABLE])
def test_documented_command_runs(command: DocCommand, scratch_dirs) -> None:
    reason = not_run_reason(command.text)
    if reason:
        pytest.skip(f"not run: {reason}")
    scratch = scratch_dirs(command.doc)
    if command.kind == "python":
        script = scratch.path / f"block_{command.line}.py"
        script.write_text(command.text)
        argv = [sys.executable, str(script)]
        shown = command.text
    else:
        shown = runnable(command, scratch)
        argv = ["bash", "-c", shown]
        if shown.startswith("ray start --head"):  # this machine becomes the head
            subprocess.run(["ray", "stop", "--force"], env=scratch.env(), capture_output=True,
                           timeout=120)
        elif re.search(r"--ray (auto|ray://)|ray start --address", shown):
            ensure_ray_cluster(scratch)
        scratch.ray_started |= shown.startswith("ray start")
    start = time.perf_counter()
    result = subprocess.run(argv, cwd=scratch.path, env=scratch.env(), capture_output=True,
                            text=True, timeout=TIMEOUT, stdin=subprocess.DEVNULL)
    _record_time(command, time.perf_counter() - start)
    context = f"{command.id}: {shown}\n--- stdout\n{result.stdout[-3000:]}\n--- stderr\n" \
              f"{result.stderr[-3000:]}"
    assert result.returncode == 0, context
    assert "Traceback" not in result.stderr, context
    if command.kind == "python":  # a script, not a command line (shlex would refuse a "'")
        return
    for path in promised_outputs(shown, scratch.path):
        assert path.exists(), f"{path} not written\n{context}"


def test_the_readme_python_example_runs(tmp_path: Path) -> None:
    block = next(c for c in COMMANDS if c.doc == "README.md" and c.kind == "python")
    script = tmp_path / "example.py"
    script.write_text(block.text)
    result = subprocess.run([sys.executable, str(script)], capture_output=True, text=True,
                            timeout=300, cwd=ROOT)
    assert result.returncode == 0, result.stderr


def _usage_flags(text: str) -> list[str]:
    return sorted(set(re.findall(r"(?<![\w-])--[a-z][\w-]*", text)))


def _program(text: str) -> list[str]:
    words = text.replace("\\|", "|").split()
    if words[0] == "airship-gym":
        sub = words[1] if len(words) > 1 and re.fullmatch(r"[a-z]+", words[1]) else None
        return ["airship-gym", *([sub] if sub else [])]
    if words[:2] == ["python", "-m"]:
        return ["python", "-m", words[2]]
    return words[:1]


@functools.cache
def _help(program: tuple[str, ...]) -> subprocess.CompletedProcess:
    env = {**os.environ, "PATH": f"{VENV_BIN}{os.pathsep}{os.environ.get('PATH', '')}"}
    return subprocess.run([*program, "--help"], capture_output=True, text=True, env=env,
                          timeout=120, cwd=ROOT)


@pytest.mark.parametrize("command", SYNOPSES, ids=[c.id for c in SYNOPSES])
def test_documented_usage_line_matches_the_commands_help(command: DocCommand) -> None:
    program = _program(command.text)
    result = _help(tuple(program))
    assert result.returncode == 0, f"{command.id}: {' '.join(program)} --help\n{result.stderr}"
    missing = [f for f in _usage_flags(command.text) if f not in result.stdout]
    assert not missing, f"{command.id}: {' '.join(program)} has no {missing}"


def test_every_document_is_read() -> None:
    docs = {c.doc for c in COMMANDS}
    assert "README.md" in docs
    assert {"docs/tuning.md", "docs/ray.md", "docs/rl-zoo.md"} <= docs
    assert any(c.kind == "python" for c in COMMANDS)
    assert any(c.text.startswith("airship-gym reproduce") for c in COMMANDS)


def test_extraction_joins_continuations_and_drops_comments(tmp_path: Path) -> None:
    from documented_commands import _shell_commands

    block = "a --x 1 \\\n    --y '#not' # comment\n# only a comment\n\nb"
    commands = _shell_commands(block, "doc.md", 10)
    assert [c.text for c in commands] == ["a --x 1 --y '#not'", "b"]
    assert [c.line for c in commands] == [10, 14]


def test_generated_training_commands_are_the_ones_the_benchmark_runs() -> None:
    """The commands of the generated benchmark tables are what ``benchmark --dry-run``
    plans (its own flags and output paths aside)."""
    doc = (ROOT / "docs" / "benchmarks.md").read_text()
    block = doc.split("<!-- training-benchmark:begin", 1)[1].split("<!-- training-benchmark:end")[0]
    shown = [c.text for c in SYNOPSES if c.doc == "docs/benchmarks.md"
             and c.text.startswith("airship-gym train") and c.text in block]
    assert shown
    env = {k: v for k, v in os.environ.items() if k != "AIRSHIP_GYM_BUDGET_SCALE"}
    result = subprocess.run([sys.executable, "-m", "airship_gym.cli", "benchmark", "--dry-run"],
                            capture_output=True, text=True, env=env, timeout=300, cwd=ROOT)
    assert result.returncode == 0, result.stderr
    planned = [set(line.split()) for line in result.stdout.splitlines()
               if " airship-gym train " in line]
    for text in shown:
        words = set(text.split()) - {"airship-gym"}
        assert any(words <= plan for plan in planned), f"not in the benchmark's plan: {text}"
