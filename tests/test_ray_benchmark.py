"""The benchmark on Ray: the same plan gives the local runner's table; cut runs resume."""

import json
from pathlib import Path

import pytest

from train.studies.benchmark import run_benchmark

ray = pytest.importorskip("ray")
PVTOL = "airship_gym/PVTOLTrack-v0"


def smoke(tmp_path, name, **kw):
    return {"out": tmp_path / name / "runs", "results": tmp_path / name / "results",
            "doc": tmp_path / name / "benchmarks.md", "budget_scale": 0.002, "jobs": 2,
            "env_ids": [PVTOL], "suite_name": "smoke", "params": ["eval_window=null"],
            "env_kwargs": {PVTOL: {"episode_duration": 2.0}}, "progress": False,
            "only": ["ppo-s0", "ppo-s1"], **kw}


def training_rows(doc):
    """The doc's training table without its wall-time and steps/s columns."""
    lines = [line for line in doc.read_text().splitlines() if "`airship-gym train" in line]
    return [[c for i, c in enumerate(line.split("|")) if i not in (3, 4)] for line in lines]


@pytest.fixture(scope="module")
def local_ray():
    ray.init(num_cpus=2, include_dashboard=False, log_to_driver=False)
    yield
    ray.shutdown()


def test_pack_and_replace_folder_round_trip(tmp_path):
    from train.studies.ray_tasks import pack, replace_folder

    src = tmp_path / "src"
    (src / "sub").mkdir(parents=True)
    (src / "a.txt").write_text("a")
    (src / "sub" / "b.bin").write_bytes(b"\x00\x01")
    dst = tmp_path / "dst"
    dst.mkdir()
    (dst / "stale.txt").write_text("old")
    replace_folder(pack(src), dst)
    assert sorted(p.relative_to(dst).as_posix() for p in dst.rglob("*")) == [
        "a.txt", "sub", "sub/b.bin"]
    assert (dst / "sub" / "b.bin").read_bytes() == b"\x00\x01"
    assert not list(tmp_path.glob(".dst*"))  # no scratch folder left


def test_unknown_run_name_is_a_clear_error(tmp_path):
    with pytest.raises(ValueError, match="not in the plan"):
        run_benchmark(**smoke(tmp_path, "x", only=["ppo-s9"]))


def _episodes(results: Path) -> list[dict[str, str]]:
    """The comparison's per-episode rows without the wall-clock solve times (an MPC's
    ``solve_ms_*`` diagnostics differ from run to run; every outcome must not)."""
    import csv

    with open(results / "episodes.csv", newline="", encoding="utf-8") as fh:
        return [{k: v for k, v in row.items() if not k.startswith("solve_ms_")}
                for row in csv.DictReader(fh)]


@pytest.mark.integration
def test_ray_benchmark_gives_the_local_runners_table(tmp_path, local_ray):
    """What docs/ray.md states: the same metrics (summary.json's ``summary``, table.md, every
    episodes.csv row but the MPC solve times) and the same training table but for its
    wall-time and steps/s columns; summary.json's model paths differ."""
    assert run_benchmark(**smoke(tmp_path, "local")) == 0
    assert run_benchmark(**smoke(tmp_path, "ray", ray="local")) == 0
    res = {k: tmp_path / k / "results" / "pvtoltrack" for k in ("local", "ray")}
    summaries = {k: json.loads((r / "summary.json").read_text())["summary"]
                 for k, r in res.items()}
    from baselines import baseline_names

    # every baseline of the env (the MPCs too, when their casadi extra is installed)
    assert set(summaries["ray"]) == {"ppo-s0", "ppo-s1", *baseline_names(PVTOL)}
    assert summaries["ray"] == summaries["local"]
    assert _episodes(res["ray"]) == _episodes(res["local"])
    assert (res["ray"] / "table.md").read_text() == (res["local"] / "table.md").read_text()
    rows = {k: training_rows(tmp_path / k / "benchmarks.md") for k in ("local", "ray")}
    assert len(rows["ray"]) == 2 and rows["ray"] == rows["local"]
    run = tmp_path / "ray" / "runs" / "pvtoltrack" / "ppo-s0"
    assert (run / "model.json").is_file() and (run / "train.log").is_file()
    cache = sorted((tmp_path / "ray" / "runs" / "pvtoltrack" / "compare-cache").iterdir())
    assert run_benchmark(**smoke(tmp_path, "ray", ray="local")) == 0  # all cached: no task
    assert sorted((tmp_path / "ray" / "runs" / "pvtoltrack" / "compare-cache").iterdir()) == cache


@pytest.mark.integration
def test_ray_run_cut_by_the_stop_flag_resumes_from_its_checkpoint(tmp_path, local_ray):
    """A run stopped mid-way comes back to the driver with its checkpoints; the rerun resumes."""
    from train.run.training import read_sessions
    from train.studies.benchmark import BenchmarkRun, training
    from train.studies.ray_benchmark import train_on_ray

    run = BenchmarkRun(PVTOL, "ppo", 0)
    run_dir = tmp_path / "runs" / run.name
    params = ["eval_window=null", "checkpoint_freq=512", "eval_freq=512", "n_steps=64"]
    env_kwargs = {PVTOL: {"episode_duration": 2.0}}
    polls = iter(range(10**6))

    def trainings(scale):
        return {run: training(run, scale, params, env_kwargs[PVTOL])}

    cut = train_on_ray(ray, trainings(0.2), {run: run_dir},
                       lambda: next(polls) >= 8)  # stop after ~8 s of training
    assert cut[run] == 143  # 128 + SIGTERM: the run checkpointed and stopped
    ckpts = sorted((run_dir / "checkpoints").glob("ckpt_*_steps.json"))
    assert ckpts and not (run_dir / "model.json").exists()
    # the rerun (a smaller budget, so the test is short) continues from the checkpoint
    done = train_on_ray(ray, trainings(0.01), {run: run_dir}, lambda: False)
    assert done[run] == 0 and (run_dir / "model.json").is_file()
    sessions = read_sessions(run_dir)
    assert [s["status"] for s in sessions] == ["interrupted", "complete"]
    assert sessions[1]["start_steps"] == sessions[0]["num_timesteps"] > 0
