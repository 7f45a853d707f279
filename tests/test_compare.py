"""Comparison: baselines and a saved model scored by one evaluator on a suite; outputs; CLI."""

import json

import gymnasium as gym
import pytest

from airship_gym import suites
from airship_gym.cli import main
from airship_gym.comparison import PolicySpec, compare, markdown_tables, write_outputs
from train.run.config import build_config, load_hyperparams
from train.run.training import train

PVTOL = "airship_gym/PVTOLTrack-v0"


@pytest.fixture(scope="module")
def model_dir(tmp_path_factory):
    out = tmp_path_factory.mktemp("ppo")
    cfg = build_config("ppo", PVTOL, load_hyperparams("ppo", PVTOL),
                       {"n_steps": 32, "batch_size": 64, "n_epochs": 1, "eval_freq": 256,
                        "eval_window": None}, timesteps=512,
                       env_kwargs={"episode_duration": 2.0})
    train(cfg, out, progress_bar=False)
    return out


def test_model_and_baselines_are_scored_on_the_same_seeds(model_dir, tmp_path):
    conditions = suites.suite(PVTOL, "smoke")
    specs = [PolicySpec.baseline("iid-lqr"), PolicySpec.model(f"ppo={model_dir}")]
    result = compare(PVTOL, specs, conditions, progress=False, cache_dir=tmp_path / "cache")
    by = {(r["policy"], r["condition"], r["seed"]) for r in result["episodes"]}
    for c in conditions:
        for s in c.seeds:
            assert {("iid-lqr", c.name, s), ("ppo", c.name, s)} <= by
    cell = result["summary"]["ppo"]["nominal"]
    assert set(cell) >= {"mean", "std", "failure_rate", "cvar10", "episodes"}
    table = markdown_tables(result)
    assert "rms_tracking_error" in table and "| ppo |" in table and "CVaR" in table
    written = {p.name for p in write_outputs(result, tmp_path / "out")}
    assert {"episodes.csv", "episodes.json", "summary.json", "table.md",
            "metric_by_condition.png", "trajectories_nominal.png",
            "learning_curves.png"} <= written
    again = compare(PVTOL, specs, conditions, progress=False, cache_dir=tmp_path / "cache")
    assert again["summary"] == result["summary"]  # served from the cache


def test_model_policy_matches_the_evaluate_command(model_dir, capsys):
    from airship_gym.evaluation import evaluate
    from airship_gym.models import load_model_policy, policy_env_kwargs

    kw = {"episode_duration": 2.0}
    trained = policy_env_kwargs(model_dir, PVTOL, kw)  # the model's control period etc.
    assert trained["control_period"] == 0.05
    direct = evaluate(PVTOL, lambda env: load_model_policy(model_dir, env), env_kwargs=trained)
    assert main(["evaluate", "--env", PVTOL, "--policy", str(model_dir),
                 "--env-kwargs", json.dumps(kw), "--json"]) == 0
    out = json.loads(capsys.readouterr().out)
    assert out["rms_tracking_error"] == pytest.approx(direct["mean"]["rms_tracking_error"])


def test_compare_cli_json_and_bad_model_path(model_dir, capsys, tmp_path):
    rc = main(["compare", "--env", PVTOL, "--suite", "smoke", "--conditions", "nominal",
               "--baselines", "min-norm", "--models", str(model_dir), "--no-progress",
               "--no-plots", "--out", str(tmp_path), "--json"])
    assert rc == 0
    data = json.loads(capsys.readouterr().out)
    assert set(data["summary"]) == {"min-norm", model_dir.name}
    assert (tmp_path / "episodes.csv").read_text().count("\n") == 3  # header + 2 episodes
    rc = main(["compare", "--env", PVTOL, "--suite", "smoke", "--models",
               str(tmp_path / "missing.zip"), "--no-progress"])
    assert rc == 2
    assert "neither a baseline name nor a model file" in capsys.readouterr().err


def test_model_on_the_wrong_env_is_a_clear_error(model_dir):
    from airship_gym.models import load_model_policy

    env = gym.make("airship_gym/AirshipGlide-v0")
    with pytest.raises(ValueError, match="trained on"):
        load_model_policy(model_dir, env)


def test_demo_quick_trains_compares_and_plots(tmp_path, capsys):
    assert main(["demo", "--quick", "--out", str(tmp_path)]) == 0
    out = capsys.readouterr().out
    assert "| ppo |" in out and "failures" in out
    assert (tmp_path / "comparison" / "metric_by_condition.png").is_file()
    assert (tmp_path / "ppo-pvtol" / "model.json").is_file()
    assert (tmp_path / "comparison" / "video_nominal.mp4").is_file()


def test_compare_video_puts_every_policy_side_by_side(model_dir, tmp_path, capsys):
    from airship_gym.render.video import video_info

    rc = main(["compare", "--env", PVTOL, "--suite", "smoke", "--conditions", "nominal",
               "--baselines", "iid-lqr", "--models", f"ppo={model_dir}", "--no-progress",
               "--no-plots", "--out", str(tmp_path), "--video", "--video-format", "gif",
               "--json"])
    assert rc == 0
    (video,) = json.loads(capsys.readouterr().out)["videos"]
    assert video["policies"] == ["iid-lqr", "ppo"] and video["size"] == [640, 320]
    # 2 s flown in real time; the model acts every 0.05 s, so a frame every 0.05 s
    info = video_info(tmp_path / "video_nominal.gif")
    assert video["fps"] == 20 and info["fps"] == pytest.approx(20)
    assert info["duration"] == pytest.approx(2.0 + 1 / 20)
    assert main(["compare", "--env", PVTOL, "--suite", "smoke", "--video"]) == 2
    assert "--out" in capsys.readouterr().err


def test_the_demo_video_adds_at_most_20_s(model_dir, tmp_path):
    """The demo's video step on its real comparison: the demo suite's first condition (40 s)
    with every demo baseline and a PPO model (this one trained briefly; the same network
    and control period as the demo's)."""
    from airship_gym.commands.demo import NOT_IN_DEMO, demo_video
    from baselines import baseline_names

    specs = [PolicySpec.baseline(n) for n in baseline_names(PVTOL) if n not in NOT_IN_DEMO]
    specs.append(PolicySpec.model(f"ppo={model_dir}"))
    video = demo_video(specs, suites.suite(PVTOL, "demo")[0], tmp_path, quick=False)
    assert video["simulated_s"] == pytest.approx(40.0) and video["frames"] == 401
    assert video["wall_s"] <= 20.0, video


def test_benchmark_dry_run_lists_the_plan(tmp_path, capsys):
    assert main(["benchmark", "--dry-run", "--out", str(tmp_path)]) == 0
    lines = capsys.readouterr().out.splitlines()
    assert len(lines) == 21 and all(line.startswith("[new]") for line in lines)  # 3 envs x 7
    assert sum("--residual-on" in line for line in lines) == 6


def test_benchmark_trains_on_the_realistic_plant_drawn_per_episode(tmp_path, capsys):
    import json
    import shlex

    from airship_gym.suites import realistic_training_kwargs

    assert main(["benchmark", "--dry-run", "--envs", PVTOL, "--train-plant", "realistic",
                 "--out", str(tmp_path)]) == 0
    lines = capsys.readouterr().out.splitlines()
    assert len(lines) == 7 and all("-realistic-s" in line for line in lines)
    argv = shlex.split(lines[0].split("] ", 1)[1])
    kwargs = json.loads(argv[argv.index("--env-kwargs") + 1])
    assert kwargs == json.loads(json.dumps(realistic_training_kwargs(PVTOL)))
    assert kwargs["model_error_range"] == pytest.approx([0.0, 0.15])
    # each condition of the suite lies inside the training distribution
    for condition in suites.suite(PVTOL, "realistic"):
        for key in ("sensor_delay", "actuator_delay", "model_error"):
            if key in condition.env_kwargs:
                assert condition.env_kwargs[key] <= kwargs[f"{key}_range"][1]


def test_benchmark_refuses_unknown_conditions_before_training(tmp_path, capsys):
    rc = main(["benchmark", "--envs", PVTOL, "--runs", "ppo-s0", "--suite", "realistic",
               "--conditions", "nope", "--out", str(tmp_path)])
    assert rc == 2 and "nope" in capsys.readouterr().err
    assert not (tmp_path / "pvtoltrack").exists()


def test_benchmark_refuses_unknown_baselines_before_training(tmp_path, capsys):
    rc = main(["benchmark", "--envs", PVTOL, "--runs", "ppo-s0", "--baselines", "nope",
               "--out", str(tmp_path)])
    assert rc == 2 and "nope" in capsys.readouterr().err
    assert not (tmp_path / "pvtoltrack").exists()


def test_benchmark_ctrl_c_stops_its_comparison(tmp_path, monkeypatch):
    """The trainings' signal handler (forward to the children, finish scheduling) is gone
    once the comparison starts: Ctrl-C interrupts it (the comparison cache resumes)."""
    import signal

    import airship_gym.comparison
    import train.studies.benchmark

    seen = []

    def fake_compare(*args, **kwargs):
        seen.append(signal.getsignal(signal.SIGINT))
        raise KeyboardInterrupt

    monkeypatch.setattr(train.studies.benchmark, "plan", lambda *args, **kwargs: [])
    monkeypatch.setattr(airship_gym.comparison, "compare", fake_compare)
    before = signal.getsignal(signal.SIGINT)
    with pytest.raises(KeyboardInterrupt):
        train.studies.benchmark.run_benchmark(out=tmp_path / "runs", results=tmp_path / "res",
                                      doc=None, env_ids=[PVTOL], progress=False)
    assert seen == [before] and signal.getsignal(signal.SIGINT) == before


@pytest.mark.slow
def test_benchmark_smoke_runs_resumes_and_writes_docs(tmp_path):
    from train.studies.benchmark import run_benchmark

    kw = {"out": tmp_path / "runs", "results": tmp_path / "results",
          "doc": tmp_path / "benchmarks.md", "budget_scale": 0.002, "jobs": 2,
          "env_ids": [PVTOL], "suite_name": "smoke", "params": ["eval_window=null"],
          "env_kwargs": {PVTOL: {"episode_duration": 2.0}}, "progress": False}
    assert run_benchmark(**kw) == 0
    doc = (tmp_path / "benchmarks.md").read_text()
    assert "training-benchmark:begin" in doc and "ppo-res-iid-lqr-s1" in doc
    assert (tmp_path / "results" / "pvtoltrack" / "summary.json").is_file()
    assert run_benchmark(**kw) == 0  # everything complete: skipped, compare from cache


@pytest.mark.slow
def test_benchmark_cli_budget_scale_001(tmp_path):
    rc = main(["benchmark", "--budget-scale", "0.01", "--envs", PVTOL, "--suite", "smoke",
               "--out", str(tmp_path / "runs"), "--results", str(tmp_path / "res"),
               "--doc", str(tmp_path / "b.md"), "--no-progress"])
    assert rc == 0
