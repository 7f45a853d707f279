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
SAC = ["train", "--algo", "sac", "--env", PVTOL]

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
    # SB3 settings it would refuse only inside learn(), or not at all
    ([*SAC, "-p", "train_freq=0", "--out", "{tmp}/t"], "train_freq must be an integer in [1,"),
    ([*SAC, "-p", 'train_freq=[1,"hour"]', "--out", "{tmp}/t"], "train_freq"),
    ([*SAC, "-p", "target_update_interval=0", "--out", "{tmp}/t"], "target_update_interval"),
    ([*SAC, "-p", "action_noise=1", "--out", "{tmp}/t"], "action_noise"),
    ([*TRAIN, "-p", "use_sde=maybe", "--out", "{tmp}/t"], "use_sde must be true or false"),
    ([*TRAIN, "-p", "eval_window=[1]", "--out", "{tmp}/t"], "eval_window"),
    ([*TRAIN, "-p", "eval_env_kwargs.bogus=1", "--out", "{tmp}/t"], "-p eval_env_kwargs"),
    (["train", "--algo", "ppo", "--env", "nope/Nope-v0", "--out", "{tmp}/t"], "nope/Nope-v0"),
    # bounds: every count and size, the bound in the message
    ([*TRAIN, "--n-envs", "1000000", "--out", "{tmp}/t"], "--n-envs: must be an integer in "
                                                          "[1, 1000]"),
    ([*TRAIN, "-p", "n_envs=5000", "--out", "{tmp}/t"], "n_envs must be an integer in [1, 1000]"),
    ([*TRAIN, "-p", "n_steps=2048", "--n-envs", "1000", "--out", "{tmp}/t"],
     "n_steps * n_envs must be at most 1e6"),
    ([*TRAIN, "--timesteps", "1e20", "--out", "{tmp}/t"], "--timesteps / n_timesteps must be in "
                                                          "[1, 1e10]"),
    ([*SAC, "-p", "buffer_size=10000000000", "--out", "{tmp}/t"], "buffer_size must be an "
                                                                  "integer in [1, 5e6]"),
    ([*TRAIN, "-p", "batch_size=1000000", "--out", "{tmp}/t"], "batch_size"),
    ([*TRAIN, "-p", "eval_episodes=1000", "--out", "{tmp}/t"], "eval_episodes must be an "
                                                               "integer in [1, 100]"),
    ([*EVAL, "--episodes", "100000000000000000000"], "--episodes: must be an integer in [1, 100]"),
    (["compare", "--env", PVTOL, "--episodes", "101"], "--episodes: must be an integer in "
                                                       "[1, 100]"),
    (["compare", "--env", PVTOL, "--jobs", "1000"], "--jobs: must be an integer in [1, 8]"),
    (["compare", "--env", "nope/Nope-v0"], "--env: unknown env id(s) ['nope/Nope-v0']"),
    (["compare", "--env", PVTOL, "--baselines", "pd"], "--baselines: ['pd']"),
    (["benchmark", "--dry-run", "--out", "{file}"], "--out"),
    (["benchmark", "--episodes", "101"], "--episodes"),
    (["benchmark", "--jobs", "7"], "--jobs: must be an integer in [1, 6]"),
    (["equilibrium", "--glide-angle", "20", "--airspeed", "2", "--wind-angle", "inf"],
     "--wind-angle: must be a finite number"),
    (["equilibrium", "--glide-angle", "20", "--airspeed", "2", "--wind-angle", "nan"],
     "--wind-angle"),
    (["equilibrium", "--glide-angle", "20", "--airspeed", "2", "--wind-speed", "1",
      "--wind-angle", "1e200"], "--wind-angle must be in [-360, 360]"),
    (["equilibrium", "--glide-angle", "20", "--airspeed", "2", "--wind-speed", "nan"],
     "--wind-speed"),
    (["equilibrium", "--glide-angle", "20", "--airspeed", "2", "--wind-speed", "25"],
     "--wind-speed must be in [0, 20]"),
    (["equilibrium", "--glide-angle", "inf", "--airspeed", "2"], "--glide-angle"),
    (["linearize", "--glide-angle", "nan", "--airspeed", "2"], "--glide-angle"),
    (["linearize", "--glide-angle", "20", "--airspeed", "inf"], "--airspeed"),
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
    assert err.count("error:") == 1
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


def test_benchmark_dry_run_out_is_checked_without_creating_it(tmp_path, capsys):
    out = tmp_path / "not-yet"
    assert main(["benchmark", "--dry-run", "--envs", PVTOL, "--runs", "ppo-s0", "--out",
                 str(out)]) == 0
    assert not out.exists()
