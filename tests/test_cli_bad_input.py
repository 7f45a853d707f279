"""Every subcommand with each bad flag: a non-zero exit, one message naming the
problem, no traceback; checks run before any long work (writable ``--out`` first)."""

from __future__ import annotations

import subprocess
import sys
from pathlib import Path

import pytest

from airship_gym.cli import main

PVTOL = "airship_gym/PVTOLTrack-v0"
EVAL = ["evaluate", "--env", PVTOL, "--policy", "iid-lqr"]
TRAIN = ["train", "--algo", "ppo", "--env", PVTOL]

# (argv with {file} for an existing plain file, the text the error must contain)
CASES = [
    (["evaluate", "--env", "nope/Nope-v0", "--policy", "iid-lqr"], "nope/Nope-v0"),
    ([*EVAL, "--env-kwargs", '{"bogus": 1}'], "bogus"),
    ([*EVAL, "--env-kwargs", '{"omega": 1e20}'], "omega"),
    ([*EVAL, "--env-kwargs", '{"epsilon": "0.5"}'], "epsilon"),
    ([*EVAL, "--policy-kwargs", '{"bogus": 1}'], "bogus"),
    ([*EVAL, "--env-kwargs", '{"render_mode": "bad"}'], "render_mode"),
    ([*EVAL, "--seed", "-1"], "--seed"),
    ([*EVAL, "--episodes", "0"], "--episodes"),
    ([*TRAIN, "--timesteps", "inf", "--out", "{tmp}/t"], "--timesteps"),
    ([*TRAIN, "-p", "bogus=1", "--out", "{tmp}/t"], "bogus"),
    ([*TRAIN, "-p", "n_steps=abc", "--out", "{tmp}/t"], "n_steps"),
    ([*TRAIN, "-p", "n_steps=-5", "--out", "{tmp}/t"], "n_steps"),
    ([*TRAIN, "-p", "gamma=2", "--out", "{tmp}/t"], "gamma"),
    ([*TRAIN, "--env-kwargs", '{"bogus": 1}', "--out", "{tmp}/t"], "bogus"),
    ([*TRAIN, "--torch-threads", "0", "--out", "{tmp}/t"], "--torch-threads"),
    ([*TRAIN, "--n-envs", "0", "--out", "{tmp}/t"], "--n-envs"),
    ([*TRAIN, "--out", "{file}"], "is a file"),
    ([*TRAIN, "--out", "{file}/sub"], "not writable"),
    (["train", "--env", PVTOL], "--algo"),
    (["compare", "--env", PVTOL, "--suite", "smoke", "--baselines", "min-norm", "--out",
      "{file}/sub", "--no-progress"], "not writable"),
    (["compare", "--env", PVTOL, "--jobs", "0"], "--jobs"),
    (["compare", "--env", PVTOL, "--episodes", "0"], "--episodes"),
    (["compare", "--env", PVTOL, "--models", "=somewhere"], "LABEL=PATH"),
    (["compare", "--env", PVTOL, "--models", "label="], "LABEL=PATH"),
    (["reproduce", "pvtol", "--out", "{file}"], "is a file"),
    (["equilibrium", "--glide-angle", "20", "--airspeed", "1e200"], "airspeed"),
    (["equilibrium", "--glide-angle", "20", "--airspeed", "nan"], "airspeed"),
    (["linearize", "--glide-angle", "20", "--airspeed", "1e200"], "airspeed"),
    (["benchmark", "--dry-run", "--envs", "nope/Nope-v0"], "nope/Nope-v0"),
    (["benchmark", "--jobs", "0"], "--jobs"),
    (["benchmark", "--suite", "nope"], "--suite"),
    (["benchmark", "--episodes", "0"], "--episodes"),
    (["benchmark", "--budget-scale", "0"], "--budget-scale"),
    (["bench", "--sizes", "0"], "--sizes"),
    (["bench", "--repeats", "0"], "--repeats"),
    (["bench", "--envs", "nope"], "nope"),
    (["demo", "--timesteps", "0"], "--timesteps"),
    (["tune", "--env", PVTOL, "--algo", "ppo", "--workers", "0"], "--workers"),
]


def _argv(argv: list[str], tmp_path: Path) -> list[str]:
    plain = tmp_path / "plain-file"
    plain.write_text("x")
    return [a.replace("{file}", str(plain)).replace("{tmp}", str(tmp_path)) for a in argv]


@pytest.mark.parametrize(("argv", "named"), CASES, ids=lambda v: " ".join(v)
                         if isinstance(v, list) else None)
def test_bad_flag_exits_nonzero_naming_it(argv, named, tmp_path, capsys):
    try:
        rc = main(_argv(argv, tmp_path))
    except SystemExit as exc:  # argparse's usage and error lines
        rc = exc.code
    err = capsys.readouterr().err
    assert rc != 0
    assert named in err, err
    assert "Traceback" not in err
    assert not (tmp_path / "t" / "run.json").exists()  # a refused run leaves no run.json


@pytest.mark.parametrize("argv", [
    ["evaluate", "--env", "nope/Nope-v0", "--policy", "iid-lqr"],
    [*TRAIN, "--timesteps", "inf", "--out", "{tmp}/t"],
    ["equilibrium", "--glide-angle", "20", "--airspeed", "1e200"],
])
def test_console_script_prints_no_traceback(argv, tmp_path):
    done = subprocess.run([sys.executable, "-m", "airship_gym.cli", *_argv(argv, tmp_path)],
                          capture_output=True, text=True, timeout=300)
    assert done.returncode != 0
    assert "error:" in done.stderr and "Traceback" not in done.stderr


def test_unwritable_compare_out_fails_before_the_evaluation(tmp_path, capsys, monkeypatch):
    import airship_gym.comparison as comparison

    def must_not_run(*args, **kwargs):
        raise AssertionError("the evaluation ran before --out was checked")

    monkeypatch.setattr(comparison, "compare", must_not_run)
    rc = main(_argv(["compare", "--env", PVTOL, "--suite", "smoke", "--baselines",
                     "min-norm", "--out", "{file}/sub", "--no-progress"], tmp_path))
    assert rc == 2 and "--out" in capsys.readouterr().err
