"""Training runs cannot overwrite each other: the run directory's lock, no run.json from a
refused configuration, ``--resume`` refusing flags that would change the run."""

from __future__ import annotations

import json
import subprocess
import sys
from pathlib import Path

import pytest

from airship_gym.cli import main as cli_main
from train.run.training import run_lock

PVTOL = "airship_gym/PVTOLTrack-v0"
TINY = ["--algo", "ppo", "--env", PVTOL, "--timesteps", "64", "--no-progress-bar",
        "--env-kwargs", json.dumps({"episode_duration": 0.5}),
        "-p", "n_envs=1", "-p", "n_steps=32", "-p", "batch_size=32", "-p", "n_epochs=1",
        "-p", "eval_freq=64", "-p", "checkpoint_freq=64", "-p", "eval_episodes=1",
        "-p", "eval_window=null"]



def main(argv: list[str]) -> int:
    """``airship-gym train`` with ``argv``."""
    return cli_main(["train", *argv])


BARRIER_RUN = """
import os, sys, time
from pathlib import Path
import stable_baselines3, torch  # imported before the barrier: both start training together
import airship_gym
from airship_gym.cli import main
barrier, me, other = Path(sys.argv[1]), sys.argv[2], sys.argv[3]
(barrier / me).touch()
deadline = time.monotonic() + 120
while not (barrier / other).exists() and time.monotonic() < deadline:
    time.sleep(0.001)
sys.exit(main(["train", *sys.argv[4:]]))
"""


def test_two_trainings_on_one_out_exactly_one_proceeds(tmp_path: Path) -> None:
    out = tmp_path / "run"
    barrier = tmp_path / "barrier"
    barrier.mkdir()
    procs = [
        subprocess.Popen([sys.executable, "-c", BARRIER_RUN, str(barrier), me, other,
                          *TINY, "--seed", seed, "--out", str(out)],
                         stdout=subprocess.PIPE, stderr=subprocess.PIPE, text=True)
        for me, other, seed in (("a", "b", "1"), ("b", "a", "2"))
    ]
    results = [(p.wait(timeout=600), p.stderr.read()) for p in procs]
    codes = sorted(rc for rc, _ in results)
    assert codes == [0, 2], results
    loser = next(err for rc, err in results if rc == 2)
    assert ("in use by another training" in loser or "already holds a run" in loser), loser
    assert "Traceback" not in loser
    winner_seed = json.loads((out / "run.json").read_text())["seed"]
    assert json.loads((out / "model.json").read_text())["seed"] == winner_seed
    for ckpt in (out / "checkpoints").glob("*.json"):
        assert json.loads(ckpt.read_text())["seed"] == winner_seed


def test_a_held_lock_refuses_a_second_training(tmp_path: Path, capsys) -> None:
    out = tmp_path / "run"
    out.mkdir()
    with run_lock(out):
        assert main([*TINY, "--out", str(out)]) == 2
    assert "in use by another training" in capsys.readouterr().err
    assert not (out / "run.json").exists()


def test_refused_configuration_does_not_block_the_corrected_command(tmp_path: Path,
                                                                     capsys) -> None:
    out = tmp_path / "run"
    # passes our checks, refused by SB3 (PPO needs batch_size > 1 with normalized advantages)
    assert main([*TINY, "-p", "batch_size=1", "--out", str(out)]) == 2
    assert "refused" in capsys.readouterr().err
    assert not (out / "run.json").exists()
    assert main([*TINY, "--out", str(out)]) == 0
    assert (out / "model.json").is_file()
    for flag, value in (("--algo", "sac"), ("--env", "airship_gym/AirshipGlide-v0"),
                        ("--seed", "7")):
        assert main(["--resume", str(out), flag, value]) == 2
        err = capsys.readouterr().err
        assert flag in err and "cannot change" in err


@pytest.mark.parametrize("extra", [["-p", "gamma=0.5"], ["--env-kwargs", "{}"]])
def test_resume_refuses_flags_it_would_ignore(tmp_path: Path, capsys, extra) -> None:
    out = tmp_path / "run"
    out.mkdir()
    (out / "run.json").write_text(json.dumps({"algo": "ppo", "env_id": PVTOL}))
    assert main(["--resume", str(out), *extra]) == 2
    assert extra[0] in capsys.readouterr().err


def test_vecnormalize_model_without_its_statistics_is_refused(tmp_path: Path, capsys) -> None:
    import gymnasium as gym

    from airship_gym.models import load_model_policy

    out = tmp_path / "run"
    assert main([*TINY, "--out", str(out)]) == 0
    env = gym.make(PVTOL, episode_duration=0.5)
    (out / "model_vecnormalize.pkl").rename(tmp_path / "stats.pkl")
    with pytest.raises(ValueError, match="allow_unnormalized"):
        load_model_policy(out, env)
    assert load_model_policy(out, env, allow_unnormalized=True).obs_normalizer is None
    evaluate = ["evaluate", "--env", PVTOL, "--policy", str(out), "--env-kwargs",
                '{"episode_duration": 0.5}']
    assert cli_main(evaluate) == 2
    assert "--allow-unnormalized" in capsys.readouterr().err
    assert cli_main([*evaluate, "--allow-unnormalized"]) == 0
    # the statistics beside a bare model zip (metadata lost) are not silently ignored either
    (tmp_path / "stats.pkl").rename(out / "model_vecnormalize.pkl")
    (out / "model.json").unlink()
    with pytest.raises(ValueError, match="vecnormalize"):
        load_model_policy(out / "model.zip", env)
