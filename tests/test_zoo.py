"""RL Baselines3 Zoo: our hyperparameter files in zoo's loader, zoo's saved models scored by us."""

import json
import subprocess
import sys

import pytest
from zoo_checks import accepted_by, zoo_hyperparams

import airship_gym
from train.run.config import HYPERPARAMS_DIR, build_config, load_hyperparams, sb3_kwargs
from train.run.zoo_format import flatten, python_value

rl_zoo3 = pytest.importorskip("rl_zoo3")
PVTOL = "airship_gym/PVTOLTrack-v0"
ALGOS = ("ppo", "sac")


@pytest.mark.parametrize("env_id", airship_gym.ENV_IDS)
@pytest.mark.parametrize("algo", ALGOS)
def test_zoo_loader_reads_every_block_into_valid_constructor_arguments(algo, env_id):
    from train.run.callbacks import SharedMetricsZooCallback

    manager, kwargs, wrapper, callbacks = zoo_hyperparams(algo, env_id,
                                                          HYPERPARAMS_DIR / f"{algo}.yml")
    assert not accepted_by(algo, kwargs)
    assert wrapper is None
    assert [type(c) for c in callbacks] == [SharedMetricsZooCallback]
    assert manager.normalize and manager.normalize_kwargs["clip_obs"] == 10.0
    ours = build_config(algo, env_id, load_hyperparams(algo, env_id))
    assert ours.total_timesteps == manager.n_timesteps and ours.n_envs == manager.n_envs
    assert ours.env_kwargs == manager.env_kwargs
    assert {**ours.normalize_kwargs, "gamma": ours.algo_kwargs["gamma"]} == \
        manager.normalize_kwargs
    assert callbacks[0].settings["eval_freq"] == ours.eval_freq
    ours_kwargs = sb3_kwargs(ours)
    assert set(ours_kwargs) == set(kwargs) - {"policy"}
    assert ours_kwargs["policy_kwargs"] == kwargs["policy_kwargs"]  # nn classes, both sides


def test_an_env_without_a_block_gets_the_default_block():
    other = "airship_gym/NoSuchBlock-v0"
    import yaml

    table = yaml.safe_load((HYPERPARAMS_DIR / "ppo.yml").read_text())
    assert other not in table and "airship_gym/Airship6DOF-v0" in table
    assert load_hyperparams("ppo", other) == load_hyperparams("ppo", "Other-v0")
    cfg = build_config("ppo", other, load_hyperparams("ppo", other))
    assert cfg.algo_kwargs["n_steps"] == table["default"]["n_steps"]


def test_missing_block_without_default_is_a_clear_error(tmp_path):
    f = tmp_path / "ppo.yml"
    f.write_text(f"{PVTOL}:\n  n_timesteps: 10\n")
    with pytest.raises(ValueError, match="no block for 'X-v0' and no 'default'"):
        load_hyperparams("ppo", "X-v0", f)


def test_zoo_python_strings_read_without_eval():
    assert python_value("dict(net_arch=[64, 64], activation_fn=nn.Tanh, log_std_init=-2.0)") \
        == {"net_arch": [64, 64], "activation_fn": "tanh", "log_std_init": -2.0}
    assert python_value("{'norm_obs': True, 'norm_reward': False}") == {
        "norm_obs": True, "norm_reward": False}
    assert python_value("dict(net_arch=dict(pi=[64], vf=[64]))") == {
        "net_arch": {"pi": [64], "vf": [64]}}
    with pytest.raises(ValueError, match="as RL Zoo writes it"):
        python_value("__import__('os').system('true')")
    import torch.nn as nn

    from train.run.config import parse_overrides

    cfg = build_config("ppo", PVTOL, load_hyperparams("ppo", PVTOL), parse_overrides(
        ["policy_kwargs=dict(net_arch=[8], activation_fn=nn.ReLU)"]))  # -p in zoo's spelling
    assert sb3_kwargs(cfg)["policy_kwargs"] == {"net_arch": [8], "activation_fn": nn.ReLU}


def test_env_wrapper_entry_is_our_residual_and_others_are_refused():
    flat = flatten({"env_wrapper": [{"train.run.residual.ResidualActionWrapper": {
        "baseline": "iid-lqr", "scale": 0.1, "model_epsilon": 0.5}}], "normalize": True})
    assert flat["residual_baseline"] == "iid-lqr" and flat["residual_scale"] == 0.1
    assert flat["residual_options"] == {"model_epsilon": 0.5} and flat["normalize"] is True
    cfg = build_config("ppo", PVTOL, flat)
    assert cfg.residual == {"baseline": "iid-lqr", "scale": 0.1,
                            "options": {"model_epsilon": 0.5}}
    flat = flatten({"env_wrapper": [{"train.run.residual.ResidualActionWrapper": {
        "baseline": "iid-lqr", "scale": 0.3, "units": [2.5, 10.0]}}]})
    assert build_config("ppo", PVTOL, flat).residual["units"] == [2.5, 10.0]
    with pytest.raises(ValueError, match="not supported by airship-gym train"):
        flatten({"env_wrapper": "rl_zoo3.wrappers.TimeFeatureWrapper"})


def test_earlier_module_paths_of_the_callback_and_the_wrapper_read_as_the_current_ones():
    """Files written before both moved to ``train.run`` (a study's best.yml, a zoo model's
    config.yml) train and score as they did."""
    from airship_gym.models import zoo_residual

    kwargs = {"baseline": "iid-lqr", "scale": 0.1}
    block = {"callback": [{"train.run.callbacks.SharedMetricsZooCallback": {"eval_freq": 64}}],
             "env_wrapper": [{"train.run.residual.ResidualActionWrapper": kwargs}]}
    earlier = {"callback": [{"train.callbacks.SharedMetricsZooCallback": {"eval_freq": 64}}],
               "env_wrapper": [{"train.residual.ResidualActionWrapper": kwargs}]}
    assert flatten(earlier) == flatten(block)
    assert zoo_residual(earlier["env_wrapper"]) == zoo_residual(block["env_wrapper"])


RECORD_VIDEO = ("import runpy, airship_gym; "
                "runpy.run_module('rl_zoo3.record_video', run_name='__main__')")
"""``python -c RECORD_VIDEO ARGS...``: zoo's ``record_video`` with our ids registered."""


def zoo_train(tmp_path, *extra: str) -> subprocess.CompletedProcess:
    cmd = [sys.executable, "-m", "rl_zoo3.train", "--algo", "ppo", "--env", PVTOL,
           "--gym-packages", "airship_gym", "-conf", str(HYPERPARAMS_DIR / "ppo.yml"),
           "-n", "256", "--eval-freq", "-1", "--seed", "0", "--log-folder",
           str(tmp_path / "logs"), "--env-kwargs", "episode_duration:2.0",
           "-params", "n_steps:32", "batch_size:64", "n_epochs:1", *extra]
    return subprocess.run(cmd, capture_output=True, text=True, timeout=300)


@pytest.mark.integration
def test_zoo_trained_model_is_scored_by_evaluate_and_compare(tmp_path, capsys):
    from airship_gym.cli import main

    proc = zoo_train(tmp_path)
    assert proc.returncode == 0, proc.stderr[-2000:]
    run = tmp_path / "logs" / "ppo" / "airship_gym-PVTOLTrack-v0_1"
    assert (run / "airship_gym-PVTOLTrack-v0.zip").is_file()
    assert (run / "airship_gym-PVTOLTrack-v0" / "vecnormalize.pkl").is_file()
    kw = json.dumps({"episode_duration": 2.0})
    assert main(["evaluate", "--env", PVTOL, "--policy", str(run), "--env-kwargs", kw,
                 "--json"]) == 0
    scored = json.loads(capsys.readouterr().out)
    assert scored["episodes"] == 1 and scored["rms_tracking_error"] > 0
    assert main(["compare", "--env", PVTOL, "--suite", "smoke", "--conditions", "nominal",
                 "--baselines", "iid-lqr", "--models", f"zoo={run}", "--no-progress",
                 "--json"]) == 0
    table = json.loads(capsys.readouterr().out)
    assert set(table["summary"]) == {"iid-lqr", "zoo"}
    # zoo's record_video takes no --gym-packages: docs/rl-zoo.md's command imports us first
    video = subprocess.run([sys.executable, "-c", RECORD_VIDEO, "--algo", "ppo", "--env", PVTOL,
                            "-f", str(tmp_path / "logs"), "-n", "20", "-o", str(tmp_path / "v")],
                           capture_output=True, text=True, timeout=300)
    assert video.returncode == 0, video.stderr[-2000:]
    assert list((tmp_path / "v").glob("*.mp4"))


@pytest.mark.integration
def test_zoo_optimize_finishes(tmp_path):
    """Zoo's own ``-optimize`` on our id runs its trials and writes its report (pandas)."""
    proc = zoo_train(tmp_path, "n_envs:1", "-optimize", "--n-trials", "2", "--n-jobs", "1",
                     "--n-evaluations", "1", "--eval-episodes", "1")  # n_envs: into -params
    assert proc.returncode == 0, proc.stderr[-2000:]
    assert list((tmp_path / "logs").rglob("report_*.csv"))


@pytest.mark.integration
def test_zoo_residual_model_is_scored_with_its_baseline(tmp_path):
    import gymnasium as gym

    from airship_gym.models import load_model_policy

    wrapper = ("env_wrapper:[{'train.run.residual.ResidualActionWrapper': "
               "{'baseline': 'iid-lqr', 'scale': 0.1, 'model_epsilon': 0.5}}]")
    proc = zoo_train(tmp_path, wrapper)
    assert proc.returncode == 0, proc.stderr[-2000:]
    run = tmp_path / "logs" / "ppo" / "airship_gym-PVTOLTrack-v0_1"
    policy = load_model_policy(run, gym.make(PVTOL, episode_duration=2.0))
    assert policy.baseline is not None and policy.residual_scale == 0.1
    assert policy.metadata["residual"]["options"] == {"model_epsilon": 0.5}


@pytest.mark.integration
def test_train_cli_on_an_env_without_a_block_uses_the_default(tmp_path):
    from airship_gym.cli import main

    rc = main(["train", "--algo", "ppo", "--env", "airship_gym/Airship6DOF-v0",
               "--timesteps", "64", "--n-envs", "1", "--no-progress-bar",
               "--out", str(tmp_path / "run"), "-p", "n_steps=64", "-p", "batch_size=32",
               "-p", "n_epochs=1", "-p", "eval_freq=1000000",
               "-p", "env_kwargs={segment_duration: 5.0, transition_time: 2.0}"])
    assert rc == 0
    assert json.loads((tmp_path / "run" / "model.json").read_text())["complete"] is True


def test_zoo_callback_scores_a_residual_training_env_with_its_baseline(tmp_path):
    """The callback as zoo builds it (kwargs only) finds env id, kwargs and residual itself."""
    import gymnasium as gym
    from stable_baselines3 import PPO
    from stable_baselines3.common.env_util import make_vec_env

    from airship_gym.models import load_model_policy
    from train.run.callbacks import SharedMetricsZooCallback
    from train.run.residual import ResidualActionWrapper

    venv = make_vec_env(PVTOL, n_envs=2, seed=0, env_kwargs={"episode_duration": 2.0},
                        wrapper_class=ResidualActionWrapper,
                        wrapper_kwargs={"baseline": "iid-lqr", "scale": 0.1})
    model = PPO("MlpPolicy", venv, n_steps=32, batch_size=32, n_epochs=1, seed=0,
                device="cpu")
    callback = SharedMetricsZooCallback(eval_freq=64, eval_episodes=1, out_dir=str(tmp_path))
    model.learn(128, callback=callback)
    curve = (tmp_path / "learning_curve.csv").read_text().splitlines()
    assert [int(r.split(",")[0]) for r in curve[1:]] == [0, 64, 128]
    meta = json.loads((tmp_path / "best_model.json").read_text())
    assert meta["residual"] == {"baseline": "iid-lqr", "scale": 0.1, "options": {},
                                "gate": None}
    assert meta["env_kwargs"]["episode_duration"] == 2.0
    policy = load_model_policy(tmp_path / "best_model.zip", gym.make(PVTOL, episode_duration=2.0))
    assert policy.baseline is not None and policy.residual_scale == 0.1
