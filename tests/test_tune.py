"""Hyperparameter search: an Optuna study on the shared metric, interrupted and resumed."""

import json
import signal
import subprocess
import sys
import time

import pytest

pytest.importorskip("optuna")
pytest.importorskip("rl_zoo3")
PVTOL = "airship_gym/PVTOLTrack-v0"
SMOKE = ["--env", PVTOL, "--algo", "ppo", "--trials", "2", "--timesteps", "2000",
         "--evaluations", "2", "--env-kwargs", json.dumps({"episode_duration": 2.0}),
         "-p", "eval_window=null", "-p", "eval_env_kwargs={episode_duration: 2.0}"]


def test_best_trial_becomes_a_zoo_block_with_our_spelling(tmp_path):
    from train.tune import TuneConfig
    from train.tune_report import zoo_block
    from train.zoo_format import flatten

    cfg = TuneConfig("ppo", PVTOL, str(tmp_path), str(tmp_path / "s.log"), "s")
    block = zoo_block(cfg, {"n_steps": 256, "policy_kwargs": {"activation_fn": "relu",
                                                              "net_arch": [8]}})
    assert block["policy_kwargs"] == "dict(net_arch=[8], activation_fn=nn.ReLU, log_std_init=-1.0)"
    flat = flatten(block)
    assert flat["n_steps"] == 256 and flat["policy_kwargs"]["activation_fn"] == "relu"
    assert flat["eval_window"] == [20.0, 120.0]  # the shipped block's callback settings kept


def _study(storage):
    import optuna

    return optuna.load_study(study_name="ppo-pvtoltrack", storage=optuna.storages.JournalStorage(
        optuna.storages.journal.JournalFileBackend(str(storage))))


@pytest.mark.integration
def test_study_interrupted_and_resumed_from_its_storage(tmp_path):
    out = tmp_path / "tune"
    cmd = [sys.executable, "-m", "airship_gym.cli", "tune", *SMOKE, "--out", str(out)]
    proc = subprocess.Popen(cmd, stdout=subprocess.DEVNULL, stderr=subprocess.PIPE, text=True)
    curve = out / "trials" / "trial_0" / "learning_curve.csv"
    deadline = time.monotonic() + 120
    while not curve.is_file():  # trial 0 is training (its first evaluation is written)
        assert proc.poll() is None, proc.stderr.read()
        assert time.monotonic() < deadline, "trial 0 did not start within 120 s"
        time.sleep(0.1)
    proc.send_signal(signal.SIGTERM)
    assert proc.wait(timeout=120) == 130
    first = _study(out / "study.log")
    assert [t.state.name for t in first.trials] == ["FAIL"]

    from airship_gym.cli import main

    assert main(["tune", *SMOKE, "--out", str(out), "--json"]) == 0
    study = _study(out / "study.log")
    states = [t.state.name for t in study.trials]
    assert states[0] == "FAIL" and len(study.trials) >= 3  # continued, not restarted
    assert sum(s in ("COMPLETE", "PRUNED") for s in states) == 2
    summary = json.loads((out / "summary.json").read_text())
    assert summary["trials"]["fail"] == 1 and summary["direction"] == "minimize"
    assert summary["best_value"] == min(t.value for t in study.trials if t.value is not None)
    assert summary["shipped"]["metric"] > 0
    assert len(json.loads((out / "trials.json").read_text())) == len(study.trials)
    assert "| trial | state | value |" in (out / "summary.md").read_text()
    import yaml

    from train.zoo_format import flatten

    (env_id, block), = yaml.safe_load((out / "best.yml").read_text()).items()
    best = study.best_trial.user_attrs["hyperparams"]
    assert env_id == PVTOL and flatten(block)["n_steps"] == best["n_steps"]
    from zoo_checks import accepted_by, zoo_hyperparams

    _, kwargs, _, _ = zoo_hyperparams("ppo", PVTOL, out / "best.yml")  # zoo reads it as is
    assert not accepted_by("ppo", kwargs) and kwargs["n_steps"] == best["n_steps"]
    again = main(["tune", *SMOKE, "--out", str(out), "--json"])  # complete: no new trial
    assert again == 0 and len(_study(out / "study.log").trials) == len(study.trials)


@pytest.mark.integration
def test_study_workers_as_ray_tasks_share_one_storage(tmp_path):
    ray = pytest.importorskip("ray")
    from airship_gym.cli import main

    ray.init(num_cpus=2, include_dashboard=False, log_to_driver=False)
    try:
        rc = main(["tune", *SMOKE, "--out", str(tmp_path), "--ray", "--workers", "2", "--json"])
    finally:
        ray.shutdown()
    assert rc == 0
    study = _study(tmp_path / "study.log")
    assert [t.state.name for t in study.trials] == ["COMPLETE", "COMPLETE"]
    assert study.trials[0].params != study.trials[1].params  # the workers' samplers differ
    assert sorted(p.name for p in (tmp_path / "trials").iterdir()) == ["trial_0", "trial_1"]
