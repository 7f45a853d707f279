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
    from train.run.zoo_format import flatten
    from train.studies.tune import TuneConfig
    from train.studies.tune_report import zoo_block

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

    from train.run.zoo_format import flatten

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


def _cfg(tmp_path, **kw):
    from train.studies.tune import TuneConfig

    return TuneConfig("ppo", PVTOL, str(tmp_path / "out"), str(tmp_path / "out" / "s.log"),
                      "ppo-pvtoltrack", **kw)


def test_best_block_trains_exactly_the_trial(tmp_path):
    """best.yml's block with its -p run settings rebuilds the trial's training config:
    the study's --env-kwargs and -p overrides, the sampled keys, the trial budget."""
    import yaml

    from train.run.config import build_config, load_hyperparams, parse_overrides
    from train.studies.tune import trial_config
    from train.studies.tune_report import trial_block

    cfg = _cfg(tmp_path, timesteps=3000, evaluations=3,
               env_kwargs={"episode_duration": 4.0, "epsilon": 0.5},
               overrides=parse_overrides(["eval_window=null", "n_epochs=3",
                                          "eval_env_kwargs={episode_duration: 4.0}",
                                          "policy_kwargs.log_std_init=-2.0",
                                          "normalize_kwargs.clip_obs=5.0",
                                          "residual_scale=0.1", "checkpoint_freq=999"]))
    params = {"n_steps": 256, "learning_rate": 3e-4, "gamma": 0.97,
              "policy_kwargs": {"activation_fn": "relu", "net_arch": [16]}}
    block, run_settings = trial_block(cfg, params)
    assert block["n_timesteps"] == 3000 and block["env_kwargs"]["episode_duration"] == 4.0
    file = tmp_path / "best.yml"
    file.write_text(yaml.safe_dump({PVTOL: block}))
    rebuilt = build_config("ppo", PVTOL, load_hyperparams("ppo", PVTOL, file),
                           parse_overrides(run_settings), seed=cfg.seed).to_dict()
    trial = trial_config(cfg, params).to_dict()
    rebuilt.pop("checkpoint_freq"), trial.pop("checkpoint_freq")  # changes no result
    assert rebuilt == trial
    assert trial["eval_window"] is None and trial["algo_kwargs"]["n_epochs"] == 3
    assert trial["normalize_kwargs"]["clip_obs"] == 5.0


def _add_trials(study, values):
    import optuna

    dist = {"learning_rate": optuna.distributions.FloatDistribution(1e-5, 1e-2, log=True),
            "n_epochs": optuna.distributions.CategoricalDistribution([1, 5, 10])}
    for i, v in enumerate(values):
        params = {"learning_rate": 1e-4 * (i + 1), "n_epochs": [1, 5, 10][i % 3]}
        used = {**params, "n_steps": 128}  # zoo's sampled 512, capped to the trial budget
        study.add_trial(optuna.trial.create_trial(
            params=params, distributions=dist, value=v,
            user_attrs={"hyperparams": used, "n_steps": 512}))


@pytest.mark.parametrize(("values", "best"), [([float("inf")] * 3, None),
                                              ([float("inf"), 2.0, 1.0, 3.0, float("inf")], 2)])
def test_best_block_only_from_a_finite_trial(tmp_path, monkeypatch, values, best):
    import train.studies.tune_report as report
    from train.studies.tune import open_study

    monkeypatch.setattr(report, "shipped_value", lambda cfg: None)
    cfg = _cfg(tmp_path, timesteps=3000)
    _add_trials(open_study(cfg), values)
    summary = report.write_results(cfg)
    out = tmp_path / "out"
    md = (out / "summary.md").read_text()
    assert summary["best_trial"] == best
    assert summary["importance_evaluator"] == "PedAnovaImportanceEvaluator"
    assert "PedAnovaImportanceEvaluator" in md
    if best is None:
        assert summary["best_value"] is None and not (out / "best.yml").exists()
        assert "no trial finished with a finite value" in md and "best value" not in md
    else:
        assert summary["best_value"] == 1.0 and "best value 1 (trial 2)" in md
        assert set(summary["importances"]) == {"learning_rate", "n_epochs"}
        text = (out / "best.yml").read_text()
        assert text.startswith("# best trial 2 ") and "n_timesteps 3000" in text
        assert "n_steps 128 (sampled 512, capped to the budget)" in text
        assert "reproduce the trial: airship-gym train --algo ppo" in text


def test_resumed_study_samples_new_parameters(tmp_path):
    """A study reopened with the same seed (a resumed ``tune``) does not restart its sampler:
    no trial repeats an earlier trial's parameters."""
    from train.studies.tune import open_study, sample

    cfg = _cfg(tmp_path, timesteps=3000)
    seen = []
    for session in range(2):  # --trials 2, then the same command with --trials 3
        study = open_study(cfg)
        for _ in range(2 if session == 0 else 1):
            trial = study.ask()
            sample(trial, cfg)
            seen.append(trial.params)
            study.tell(trial, 1.0)
    assert len(seen) == 3 and seen[2] not in seen[:2]


@pytest.mark.parametrize(("flags", "named"), [
    (["--storage", "nope://x"], "--storage"),
    (["--storage", "sqlite:////nonexistent/d/x.db"], "--storage"),
    (["--env", "nope"], "--env"),
    (["--env-kwargs", '{"bogus": 1}'], "bogus"),
    (["-p", "bogus=1"], "bogus"),
    (["-p", "eval_env_kwargs={episode_duration:2.0}"], "eval_env_kwargs"),  # YAML: no space
    (["--trials", "10001"], "10000"),
    (["--workers", "257", "--ray"], "256"),
    (["--workers", "7"], "[1, 6] without --ray"),  # local workers are training processes
    (["--out", "{file}"], "--out"),
])
def test_bad_study_configuration_is_refused_before_any_trial(tmp_path, monkeypatch, capsys,
                                                             flags, named):
    import train.studies.tune as tune
    from airship_gym.cli import main

    monkeypatch.chdir(tmp_path)
    (tmp_path / "plain-file").write_text("x")
    monkeypatch.setattr(tune, "run_worker", lambda *a, **k: pytest.fail("a trial ran"))
    argv = ["tune", "--env", PVTOL, "--algo", "ppo", "--out", str(tmp_path / "study")]
    flags = [f.replace("{file}", str(tmp_path / "plain-file")) for f in flags]
    assert main([*argv, *flags]) == 2
    err = capsys.readouterr().err.strip().splitlines()
    assert len(err) == 1 and err[0].startswith("airship-gym tune: error:"), err
    assert named in err[0] and ("--" in err[0] or "-p" in err[0])
    assert sorted(p.name for p in tmp_path.iterdir()) == ["plain-file"]  # nothing left
