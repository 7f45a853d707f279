"""The one launch of a training subprocess (train/studies/launcher.py): its command, its log,
its environment and the signal forwarding of a study."""

from __future__ import annotations

import shlex
import signal
import sys
import threading
import time

from train.studies.launcher import Launches, Training, environment, shown_command, start

PVTOL = "airship_gym/PVTOLTrack-v0"


def test_a_training_is_launched_new_and_then_resumed(tmp_path):
    t = Training("ppo", PVTOL, 0, 64, ("--residual-on", "iid-lqr", "-p", "n_steps=32"))
    run = tmp_path / "run"
    cmd = t.command(run)
    assert cmd[:4] == [sys.executable, "-m", "airship_gym.cli", "train"]
    assert " ".join(cmd[4:]) == (
        f"--no-progress-bar --json --timesteps 64 --algo ppo --env {PVTOL} --seed 0 "
        f"--out {run} --residual-on iid-lqr -p n_steps=32"
    )
    assert t.shown() == (
        f"airship-gym train --algo ppo --env {PVTOL} --seed 0 --timesteps 64 "
        "--residual-on iid-lqr -p n_steps=32"
    )
    assert t.planned(run) == f"[new] {shown_command(cmd)}"
    assert shown_command(cmd).startswith("airship-gym train --no-progress-bar --json")
    run.mkdir()
    (run / "run.json").write_text("{}")
    resume = t.command(run)[4:]
    assert resume == ["--no-progress-bar", "--json", "--timesteps", "64", "--resume", str(run)]
    no_budget = Training("ppo", PVTOL, 1)  # the block's own budget
    assert no_budget.shown() == f"airship-gym train --algo ppo --env {PVTOL} --seed 1"


def test_start_appends_the_command_and_its_output_to_the_runs_log(tmp_path):
    cmd = [sys.executable, "-c", "print('trained')"]
    for _ in range(2):
        assert start(cmd, tmp_path / "run", environment()).wait() == 0
    assert (tmp_path / "run" / "train.log").read_text() == f"$ {shlex.join(cmd)}\ntrained\n" * 2


def test_the_budget_scale_reaches_a_training_only_when_its_study_did_not_apply_it(monkeypatch):
    monkeypatch.setenv("AIRSHIP_GYM_BUDGET_SCALE", "0.1")
    assert "AIRSHIP_GYM_BUDGET_SCALE" not in environment()
    assert environment(budget_scaled=False)["AIRSHIP_GYM_BUDGET_SCALE"] == "0.1"
    assert environment()["OMP_NUM_THREADS"] == environment()["MKL_NUM_THREADS"] == "1"


def test_a_signal_stops_the_live_trainings_and_every_later_launch(tmp_path, monkeypatch):
    sleep = [sys.executable, "-c", "import time; time.sleep(60)"]
    monkeypatch.setattr(Training, "command", lambda self, run_dir: sleep)
    launches = Launches(environment())
    codes = []

    def launch() -> None:
        codes.append(launches.run(Training("ppo", PVTOL, 0), tmp_path / "run", "test"))

    worker = threading.Thread(target=launch)
    worker.start()
    deadline = time.monotonic() + 60
    while not launches.procs:
        assert time.monotonic() < deadline
        time.sleep(0.05)
    launches.handle(signal.SIGINT, None)
    worker.join(timeout=60)
    assert codes == [-signal.SIGTERM] and launches.signum == signal.SIGINT
    assert launches.run(Training("ppo", PVTOL, 1), tmp_path / "other") == -1
    assert not (tmp_path / "other").exists()
