"""Training: config merging, smoke runs that save/reload, resume, residual wrapper, errors."""

import json
import signal
import subprocess
import sys
import time

import gymnasium as gym
import numpy as np
import pytest

from airship_gym.models import load_model_policy, residual_action
from airship_gym.output import atomic_path
from train.run.config import build_config, load_hyperparams, parse_overrides
from train.run.training import run_status, train

PVTOL = "airship_gym/PVTOLTrack-v0"
GLIDE = "airship_gym/AirshipGlide-v0"
SHORT = {PVTOL: {"episode_duration": 2.0}, GLIDE: {"segment_duration": 5.0,
                                                   "transition_time": 2.0}}
FAST = {  # a ~1-2k-step smoke run: small rollouts, frequent evals and checkpoints
    "ppo": {"n_steps": 64, "batch_size": 64, "n_epochs": 2, "eval_freq": 512,
            "checkpoint_freq": 512, "eval_window": None},
    "sac": {"learning_starts": 100, "batch_size": 64, "eval_freq": 300, "checkpoint_freq": 300,
            "eval_window": None, "policy_kwargs": {"net_arch": [32, 32]}},
}


def smoke_config(algo, env_id, steps, **kw):
    return build_config(algo, env_id, load_hyperparams(algo, env_id), FAST[algo], seed=0,
                        timesteps=steps, env_kwargs=SHORT[env_id], **kw)


def test_overrides_nest_and_parse_yaml():
    assert parse_overrides(["gamma=0.9", "policy_kwargs.net_arch=[8, 8]", "normalize=false"]) \
        == {"gamma": 0.9, "policy_kwargs": {"net_arch": [8, 8]}, "normalize": False}
    with pytest.raises(ValueError, match="key=value"):
        parse_overrides(["gamma"])


def test_config_splits_run_keys_from_sb3_kwargs():
    cfg = build_config("ppo", PVTOL, load_hyperparams("ppo", PVTOL), {"n_steps": 32},
                       timesteps=1000, n_envs=2, env_kwargs={"epsilon": 0.6})
    assert cfg.n_envs == 2 and cfg.total_timesteps == 1000
    assert cfg.algo_kwargs["n_steps"] == 32 and "n_envs" not in cfg.algo_kwargs
    assert cfg.env_kwargs["epsilon"] == 0.6 and "initial_state_noise" in cfg.env_kwargs
    # an id without a block gets the file's `default:` block (RL Zoo's rule; test_zoo.py)
    assert load_hyperparams("ppo", "CartPole-v1")["n_steps"] == 1024


@pytest.mark.parametrize("env_id", [PVTOL, GLIDE])
@pytest.mark.parametrize("algo", ["ppo", "sac"])
def test_smoke_training_saves_and_reloads(tmp_path, algo, env_id):
    steps = 1024 if algo == "ppo" else 400
    summary = train(smoke_config(algo, env_id, steps), tmp_path / "run", progress_bar=False)
    assert summary["status"] == "complete" and summary["num_timesteps"] >= steps
    assert run_status(tmp_path / "run") == "complete"
    meta = json.loads((tmp_path / "run" / "model.json").read_text())
    assert meta["algo"] == algo and meta["vecnormalize"] == "model_vecnormalize.pkl"
    n = summary["num_timesteps"]
    names = {p.name for p in (tmp_path / "run" / "checkpoints").iterdir()}
    assert {f"ckpt_{n}_steps.zip", f"ckpt_vecnormalize_{n}_steps.pkl",
            f"ckpt_{n}_steps.json"} <= names
    assert (f"ckpt_replay_buffer_{n}_steps.pkl" in names) == (algo == "sac")
    assert not [x for x in names if x.startswith(".")]  # no temp file left behind
    curve = (tmp_path / "run" / "learning_curve.csv").read_text().splitlines()
    assert curve[0].startswith("timesteps,") and len(curve) >= 3
    env = gym.make(env_id, **SHORT[env_id])
    policy = load_model_policy(tmp_path / "run", env)
    obs, _ = env.reset(seed=0)
    action, _ = policy.predict(obs)
    assert action.shape == env.action_space.shape and np.all(np.abs(action) <= 1)


def test_ppo_sigterm_checkpoints_and_resume_continues_the_count(tmp_path):
    out = tmp_path / "run"
    cmd = [sys.executable, "-m", "airship_gym.cli", "train", "--algo", "ppo", "--env", PVTOL,
           "--env-kwargs", json.dumps(SHORT[PVTOL]), "--timesteps", "1000000",
           "--no-progress-bar", "--out", str(out)]
    for k, v in FAST["ppo"].items():
        cmd += ["-p", f"{k}={json.dumps(v)}"]
    proc = subprocess.Popen(cmd, stdout=subprocess.DEVNULL, stderr=subprocess.PIPE, text=True)
    deadline = time.monotonic() + 90
    while not list((out / "checkpoints").glob("ckpt_*_steps.json")):
        assert proc.poll() is None, proc.stderr.read()
        assert time.monotonic() < deadline, "no checkpoint within 90 s"
        time.sleep(0.2)
    proc.send_signal(signal.SIGTERM)
    assert proc.wait(timeout=60) == 128 + signal.SIGTERM
    assert run_status(out) == "partial"
    cut = max(int(p.name.split("_")[1]) for p in (out / "checkpoints").glob("ckpt_*_steps.json"))
    assert cut > 0
    summary = train(*_resume_args(out, cut + 1024), resume=True, progress_bar=False)
    assert summary["status"] == "complete"
    assert summary["num_timesteps"] >= cut + 1024
    assert summary["steps_this_session"] == summary["num_timesteps"] - cut
    times = [float(r.split(",")[0]) for r in
             (out / "learning_curve.csv").read_text().splitlines()[1:]]
    assert times == sorted(times) and times[-1] == summary["num_timesteps"]


def _resume_args(out, total):
    from airship_gym.output import read_json
    from train.run.config import TrainConfig

    cfg = TrainConfig.from_dict(read_json(out / "run.json"))
    cfg.total_timesteps = total
    return cfg, out


def test_starting_over_an_existing_run_needs_resume(tmp_path):
    cfg = smoke_config("ppo", PVTOL, 256)
    train(cfg, tmp_path, progress_bar=False)
    with pytest.raises(ValueError, match="--resume"):
        train(cfg, tmp_path, progress_bar=False)
    again = train(cfg, tmp_path, resume=True, progress_bar=False)  # already complete: no-op
    assert again["status"] == "complete"


def test_residual_wrapper_with_zero_agent_action_is_the_baseline():
    from baselines import make_baseline
    from train.run.residual import ResidualActionWrapper

    wrapped = ResidualActionWrapper(gym.make(PVTOL, **SHORT[PVTOL]), "iid-lqr", scale=0.3)
    plain = gym.make(PVTOL, **SHORT[PVTOL])
    base = make_baseline("iid-lqr", plain)
    obs_w, _ = wrapped.reset(seed=3)
    obs_p, _ = plain.reset(seed=3)
    state, start = None, np.array([True])
    for _ in range(150):
        action, state = base.predict(obs_p, state, start)
        start = np.array([False])
        obs_p, r_p, *_ = plain.step(action)
        obs_w, r_w, *_ = wrapped.step(np.zeros(2, dtype=np.float32))
        np.testing.assert_array_equal(obs_w, obs_p)
        assert r_w == r_p


def test_residual_penalty_charges_the_agent_correction_only():
    from train.run.residual import ResidualActionWrapper

    free = ResidualActionWrapper(gym.make(PVTOL, **SHORT[PVTOL]), "iid-lqr", scale=0.2)
    paid = ResidualActionWrapper(gym.make(PVTOL, **SHORT[PVTOL]), "iid-lqr", scale=0.2,
                                 penalty=0.5)
    free.reset(seed=1)
    paid.reset(seed=1)
    a = np.array([0.5, -3.0], dtype=np.float32)  # clipped to (0.5, -1) before charging
    obs_f, r_f, *_ = free.step(a)
    obs_p, r_p, *_ = paid.step(a)
    np.testing.assert_array_equal(obs_f, obs_p)
    assert r_p == pytest.approx(r_f - 0.5 * 0.01 * (0.25 + 1.0), rel=1e-12)
    zero = paid.step(np.zeros(2, dtype=np.float32))[1]
    assert zero == free.step(np.zeros(2, dtype=np.float32))[1]
    with pytest.raises(ValueError, match="residual_penalty"):
        ResidualActionWrapper(gym.make(PVTOL), "iid-lqr", penalty=-1.0)
    cfg = build_config("ppo", PVTOL, load_hyperparams("ppo", PVTOL), {"residual_penalty": 0.1},
                       residual_on="iid-lqr")
    assert cfg.residual["penalty"] == 0.1


def test_residual_action_is_bounded_and_scaled():
    np.testing.assert_allclose(residual_action(np.array([0.5, -0.9]), np.array([1.0, -5.0]),
                                               0.2), [0.7, -1.0], rtol=1e-6)


def assert_scores_as_trained(policy, raw, wrapped, steps: int = 100) -> None:
    """The saved residual ``policy`` on the ``raw`` env retraces its agent's actions through
    the training ``wrapped`` env (same seed, same observations)."""
    obs_r, _ = raw.reset(seed=1)
    policy.sync_actuators(raw)  # as run_episode does
    obs_w, _ = wrapped.reset(seed=1)
    state, start = None, np.array([True])
    for _ in range(steps):
        action, state = policy.predict(obs_r, state, start)
        start = np.array([False])
        obs_r, *_ = raw.step(action)
        obs_w, *_ = wrapped.step(policy.agent_action(obs_w))
        np.testing.assert_allclose(obs_r, obs_w, rtol=1e-6, atol=1e-7)


def test_residual_model_on_the_raw_env_matches_training_wrapper(tmp_path):
    from train.run.residual import ResidualActionWrapper

    cfg = smoke_config("ppo", PVTOL, 256, residual_on="iid-lqr")
    train(cfg, tmp_path, progress_bar=False)
    policy = load_model_policy(tmp_path, gym.make(PVTOL, **SHORT[PVTOL]))
    assert policy.baseline is not None and policy.residual_scale == cfg.residual["scale"]
    raw = gym.make(PVTOL, **SHORT[PVTOL])
    wrapped = ResidualActionWrapper(gym.make(PVTOL, **SHORT[PVTOL]), "iid-lqr",
                                    cfg.residual["scale"], gate=cfg.residual.get("gate"))
    assert_scores_as_trained(policy, raw, wrapped)


def test_residual_units_fix_the_physical_size_of_the_correction():
    from train.run.residual import ResidualActionWrapper

    agent = np.array([0.5, -0.5], dtype=np.float32)
    full = ResidualActionWrapper(gym.make(PVTOL, **SHORT[PVTOL]), "iid-lqr", 0.3)
    fixed = ResidualActionWrapper(gym.make(PVTOL, **SHORT[PVTOL]), "iid-lqr", 0.3,
                                  units=[2.5, 10.0])
    for env in (full, fixed):
        env.reset(seed=2)
    # at the default bounds (half-ranges 2.5 and 10) the units change nothing
    for _ in range(20):
        np.testing.assert_array_equal(full.step(agent)[0], fixed.step(agent)[0])
    # at bounds 4x tighter the same agent action is the same physical correction (4x the
    # share of the range), while without units it shrinks with the range
    tight = {"u1_bounds": (0.5, 1.75), "u2_bounds": (-2.5, 2.5)}
    plain = ResidualActionWrapper(gym.make(PVTOL, **SHORT[PVTOL], **tight), "iid-lqr", 0.05)
    units = ResidualActionWrapper(gym.make(PVTOL, **SHORT[PVTOL], **tight), "iid-lqr", 0.05,
                                  units=[2.5, 10.0])
    for env in (plain, units):
        env.reset(seed=2)
        env.base_action = lambda: np.zeros(2, dtype=np.float32)  # the correction alone
    u_plain = plain.step(agent)[4]["control"]
    u_units = units.step(agent)[4]["control"]
    np.testing.assert_allclose(np.array(u_units) - [1.0, 0.0],
                               4.0 * (np.array(u_plain) - [1.0, 0.0]), rtol=1e-6)
    # ... the one it is at the default bounds: u1 above hover by 0.05 * 0.5 of 3, u2 below 0
    # by 0.05 * 0.5 of 10 (the bounds shrink uniformly toward hover, 4x: each side's scale)
    np.testing.assert_allclose(np.array(u_units) - [1.0, 0.0], [0.05 * 0.5 * 3.0,
                                                                -0.05 * 0.5 * 10.0], rtol=1e-6)
    with pytest.raises(ValueError, match="residual_units"):
        ResidualActionWrapper(gym.make(PVTOL, **SHORT[PVTOL]), "iid-lqr", units=[0.0, 1.0])
    with pytest.raises(ValueError, match="residual_units"):
        ResidualActionWrapper(gym.make(GLIDE, **SHORT[GLIDE]), "pd", units=[1.0, 1.0])


def test_a_residual_model_with_units_scores_as_it_trained(tmp_path):
    from train.run.residual import ResidualActionWrapper

    kwargs = {**SHORT[PVTOL], "bounds_scale_range": (0.05, 1.0)}
    cfg = build_config("ppo", PVTOL, load_hyperparams("ppo", PVTOL),
                       {**FAST["ppo"], "residual_units": [2.5, 10.0]}, seed=0, timesteps=256,
                       env_kwargs=SHORT[PVTOL], residual_on="iid-lqr")
    train(cfg, tmp_path, progress_bar=False)
    assert cfg.residual["units"] == [2.5, 10.0]
    raw = gym.make(PVTOL, **kwargs)
    policy = load_model_policy(tmp_path, raw)
    wrapped = ResidualActionWrapper(gym.make(PVTOL, **kwargs), "iid-lqr", cfg.residual["scale"],
                                    gate=cfg.residual.get("gate"), units=[2.5, 10.0],
                                    **cfg.residual["options"])
    assert_scores_as_trained(policy, raw, wrapped)


def test_missing_or_corrupted_model_is_a_clear_error(tmp_path):
    env = gym.make(PVTOL, **SHORT[PVTOL])
    with pytest.raises(ValueError, match="neither a baseline name nor a model file"):
        load_model_policy(tmp_path / "nope.zip", env)
    bad = tmp_path / "ppo_model.zip"
    bad.write_bytes(b"not a zip at all")
    with pytest.raises(ValueError, match="could not load model"):
        load_model_policy(bad, env)
    bad.with_suffix(".json").write_text("{truncated")
    with pytest.raises(ValueError, match=r"metadata .* unreadable"):
        load_model_policy(bad, env)


def test_atomic_path_leaves_no_partial_file(tmp_path):
    target = tmp_path / "out.json"
    with pytest.raises(RuntimeError), atomic_path(target) as tmp:
        tmp.write_text("half")
        raise RuntimeError("killed")
    assert not target.exists() and list(tmp_path.iterdir()) == []


def test_torch_uses_one_thread_in_training(tmp_path):
    import torch

    train(smoke_config("ppo", PVTOL, 128), tmp_path, progress_bar=False)
    assert torch.get_num_threads() == 1


def test_train_cli_parses_and_reports_bad_input(capsys):
    from airship_gym.cli import main

    assert main(["train", "--algo", "ppo", "--env", PVTOL, "--env-kwargs", "{bad"]) == 2
    assert "--env-kwargs" in capsys.readouterr().err
    assert main(["train", "--resume", "/nonexistent/run"]) == 2


@pytest.mark.parametrize("algo", ["ppo", "sac"])
def test_a_residual_model_starts_as_exactly_its_baseline(algo):
    """Zeroed action layer: the untrained residual policy's deterministic action is its
    baseline's, bit for bit (residual RL improves on the base controller from there)."""
    import stable_baselines3 as sb3

    from airship_gym.models import ModelPolicy
    from baselines import make_baseline
    from train.run.training import zero_action_layer

    env = gym.make(PVTOL, **SHORT[PVTOL])
    model = getattr(sb3, algo.upper())("MlpPolicy", env, seed=0, device="cpu")
    zero_action_layer(model)
    policy = ModelPolicy(model, None, make_baseline("iid-lqr", env), 0.2)
    base = make_baseline("iid-lqr", env)
    obs, _ = env.reset(seed=0)
    s_p = s_b = None
    start = np.array([True])
    for _ in range(50):
        a_p, s_p = policy.predict(obs, s_p, start)
        a_b, s_b = base.predict(obs, s_b, start)
        start = np.array([False])
        np.testing.assert_array_equal(a_p, a_b)
        obs, *_ = env.step(a_p)


def test_residual_wrapper_starts_its_baseline_at_the_episode_start_time():
    from train.run.residual import ResidualActionWrapper

    env = ResidualActionWrapper(gym.make(PVTOL, start_time_range=(10.0, 20.0),
                                         episode_duration=1.0), "iid-lqr")
    _, info = env.reset(seed=4)
    assert env._state.step == round(info["time"] / 0.01) and info["time"] >= 10.0


def test_residual_wrapper_baseline_follows_the_episode_input_bounds():
    # bounds_scale_range: new bounds every reset; the baseline's action map follows them, so
    # with a zero correction the wrapper is exactly the baseline built on those bounds
    from baselines import make_baseline
    from train.run.residual import ResidualActionWrapper

    kwargs = {**SHORT[PVTOL], "bounds_scale_range": (0.05, 1.0)}
    wrapped = ResidualActionWrapper(gym.make(PVTOL, **kwargs), "iid-lqr")
    for seed in (1, 2):
        wrapped.reset(seed=seed)
        task = wrapped.env.unwrapped.task
        assert wrapped.baseline.step_scales == tuple(task[:4])
        plain = gym.make(PVTOL, **SHORT[PVTOL], u1_bounds=(task.u1_low, task.u1_high),
                         u2_bounds=(task.u2_low, task.u2_high))
        base = make_baseline("iid-lqr", plain)
        obs_p, _ = plain.reset(seed=seed)
        state, start = None, np.array([True])
        for _ in range(50):
            action, state = base.predict(obs_p, state, start)
            start = np.array([False])
            obs_p, *_ = plain.step(action)
            obs_w, *_ = wrapped.step(np.zeros(2, dtype=np.float32))
            np.testing.assert_allclose(obs_w, obs_p, rtol=1e-6, atol=1e-7)


def test_mpc_refuses_an_env_that_draws_new_input_bounds():
    pytest.importorskip("casadi")
    from baselines import make_baseline

    env = gym.make(PVTOL, **SHORT[PVTOL], bounds_scale_range=(0.05, 0.5))
    policy = make_baseline("mpc", env)
    env.reset(seed=0)
    with pytest.raises(ValueError, match="bounds_scale_range"):
        policy.sync_actuators(env)


def test_residual_gate_scales_the_correction_by_the_observed_error():
    from airship_gym.models import ResidualGate

    gate = ResidualGate.from_settings({"entries": [0, 1], "error": 0.01})
    assert gate.factor(np.array([3e-3, 4e-3, 9.0])) == pytest.approx(0.005 / 0.015)
    np.testing.assert_allclose(gate.factor(np.array([[0.0, 0.0, 1.0], [1.0, 0.0, 0.0]])),
                               [[0.0], [1.0 / 1.01]])
    base = np.array([0.1, -0.2])
    np.testing.assert_allclose(residual_action(base, np.ones(2), 0.2, 0.5), [0.2, -0.1],
                               rtol=1e-6)
    quadratic = ResidualGate.from_settings({"entries": [0, 1], "error": 0.01, "power": 2})
    assert quadratic.factor(np.array([1e-5, 0.0, 9.0])) == pytest.approx(1e-6, rel=1e-5)
    assert quadratic.factor(np.array([0.0, 0.01, 9.0])) == pytest.approx(0.5)
    for bad in ({"entries": [], "error": 0.1}, {"entries": [0], "error": 0.0}, {"e": 1},
                {"entries": [0], "error": 0.1, "power": 0.5},
                {"entries": [0], "error": 0.1, "scale": 2}):
        with pytest.raises(ValueError, match="residual_gate"):
            ResidualGate.from_settings(bad)
    cfg = build_config("ppo", PVTOL, load_hyperparams("ppo", PVTOL), residual_on="iid-lqr")
    assert cfg.residual["gate"] == {"entries": [0, 1], "error": 0.05, "power": 4}
    assert cfg.env_kwargs["epsilon_range"] == [0.3, 0.9]  # the residual's training env


@pytest.mark.parametrize(("algo", "override", "message"), [
    ("sac", {"train_freq": 0}, "train_freq must be an integer in [1,"),
    ("sac", {"train_freq": [0, "episode"]}, "train_freq"),
    ("sac", {"train_freq": [1, "hour"]}, "train_freq"),
    ("sac", {"train_freq": True}, "train_freq"),
    ("sac", {"target_update_interval": 0}, "target_update_interval"),
    ("sac", {"buffer_size": 10**10}, "buffer_size must be an integer in [1, 5e6]"),
    ("sac", {"replay_buffer_class": "ReplayBuffer"}, "replay_buffer_class"),
    ("ppo", {"n_steps": 4096, "n_envs": 500}, "n_steps * n_envs must be at most 1e6"),
    ("ppo", {"n_epochs": 10**6}, "n_epochs must be an integer in [1, 1000]"),
    ("ppo", {"normalize_advantage": "yes please"}, "normalize_advantage"),
    ("ppo", {"eval_window": [5.0, 1.0]}, "eval_window"),
])
def test_settings_refused_before_anything_is_built(algo, override, message):
    with pytest.raises(ValueError) as info:
        build_config(algo, PVTOL, load_hyperparams(algo, PVTOL), override)
    assert message in str(info.value)


def test_sb3_train_freq_forms_are_accepted():
    for value in (4, [4, "step"], [2, "episode"]):
        cfg = build_config("sac", PVTOL, load_hyperparams("sac", PVTOL), {"train_freq": value})
        assert cfg.algo_kwargs["train_freq"] == value


def test_a_configuration_refused_at_construction_writes_no_file(tmp_path, monkeypatch, capsys):
    import train.run.training as train_module
    from airship_gym.cli import main

    def refuse(*args, **kwargs):  # as torch refuses a layer too large to allocate
        raise RuntimeError("DefaultCPUAllocator: can't allocate memory")

    monkeypatch.setattr(train_module, "_build_model", refuse)
    out = tmp_path / "run"
    assert main(["train", "--algo", "ppo", "--env", PVTOL, "--out", str(out)]) == 2
    err = capsys.readouterr().err
    assert "refused: RuntimeError" in err and "Traceback" not in err
    assert {p.name for p in out.iterdir()} <= {".lock"}  # the lock only: nothing blocks a retry
    assert run_status(out) == "new"


def test_resume_bounds_the_timesteps_too(tmp_path, capsys):
    from airship_gym.cli import main

    out = tmp_path / "run"
    out.mkdir()
    cfg = smoke_config("ppo", PVTOL, 64)
    (out / "run.json").write_text(json.dumps(cfg.to_dict()))
    assert main(["train", "--resume", str(out), "--timesteps", "1e11"]) == 2
    assert "--timesteps" in capsys.readouterr().err
