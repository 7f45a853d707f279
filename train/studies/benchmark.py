"""The training benchmark of docs/benchmarks.md: one resumable command (``airship-gym benchmark``).

Per env: PPO with 3 seeds, SAC with 2, residual PPO (on ``iid-lqr`` / ``pd``) with 2, each
with the shipped hyperparameters and YAML budget (PPO ~10 min, SAC ~20 min wall on the 2-core
machine, one torch thread each) times ``budget_scale``; ``jobs`` runs at a time, each a
``airship-gym train`` subprocess (:mod:`train.studies.launcher`). Complete runs are skipped,
cut ones resumed from their newest checkpoint. Then every complete model and every baseline
is compared on the env's ``full`` suite (per-(policy, condition) results cached, so a cut
comparison resumes too) and the results are written under ``results/<env>/`` (by default
``results/benchmark/<env>/``) and, with ``doc``, into its generated section
(``airship-gym benchmark --write-docs``: ``docs/benchmarks/<env>/`` and ``docs/benchmarks.md``).

SIGINT/SIGTERM: the runs in flight checkpoint and stop; nothing new starts; rerun the same
command to continue.

``ray`` (``"local"`` or a cluster address) runs the same plan as Ray tasks
(:mod:`train.studies.ray_benchmark`): same commands, caches and outputs, gathered to the driver.
"""

from __future__ import annotations

import contextlib
import json
import os
import re
import sys
from concurrent.futures import ThreadPoolExecutor
from dataclasses import dataclass
from pathlib import Path
from typing import Any

from airship_gym.budget import budget_scale as short_run_scale
from airship_gym.budget import is_short_run
from airship_gym.suites import GLIDE_ID, PVTOL_ID, SIXDOF_ID
from train.run.config import build_config, deep_merge, load_hyperparams, parse_overrides
from train.run.training import env_short
from train.studies.launcher import Launches, Training, environment
from train.studies.report import BENCHMARK, run_record, time_to_solve

RESIDUAL_BASE = {PVTOL_ID: "iid-lqr", GLIDE_ID: "pd", SIXDOF_ID: "pd-heading"}
SEEDS = {"ppo": (0, 1, 2), "sac": (0, 1), "ppo-residual": (0, 1)}
SOLVED_AT = {PVTOL_ID: 0.05}
"""Headline value (learning curve, nominal evaluation) that counts as solving the task: the
"time to solve" column is the wall time of the first evaluation at or below it."""


@dataclass(frozen=True)
class BenchmarkRun:
    """One training run of the plan."""

    env_id: str
    algo: str
    seed: int
    residual_on: str | None = None
    plant: str = "ideal"
    """The training plant: ``"ideal"`` (the recipe's env kwargs) or ``"realistic"`` (with
    :func:`airship_gym.suites.realistic_training_kwargs` on top)."""

    @property
    def name(self) -> str:
        tag = f"-res-{self.residual_on}" if self.residual_on else ""
        plant = "" if self.plant == "ideal" else f"-{self.plant}"
        return f"{self.algo}{tag}{plant}-s{self.seed}"


PLANTS = ("ideal", "realistic")


def plan(env_ids: list[str], every_seed: bool = True, plant: str = "ideal"
         ) -> list[BenchmarkRun]:
    """The runs of the benchmark for ``env_ids``, longest first within each env (without
    ``every_seed``: the first seed of each variant), trained on ``plant``."""
    seeds = {k: v if every_seed else v[:1] for k, v in SEEDS.items()}
    runs = []
    for env_id in env_ids:
        runs += [BenchmarkRun(env_id, "sac", s, plant=plant) for s in seeds["sac"]]
        runs += [BenchmarkRun(env_id, "ppo", s, plant=plant) for s in seeds["ppo"]]
        runs += [BenchmarkRun(env_id, "ppo", s, RESIDUAL_BASE[env_id], plant)
                 for s in seeds["ppo-residual"]]
    return runs


def budget(run: BenchmarkRun, scale: float, params: list[str]) -> dict[str, Any]:
    """Timesteps and scaled eval/checkpoint cadence of ``run`` (``-p`` strings)."""
    hp = deep_merge(load_hyperparams(run.algo, run.env_id), parse_overrides(params))
    cfg = build_config(run.algo, run.env_id, hp, short_run=False)  # ``scale`` includes it
    steps = max(int(cfg.total_timesteps * scale), 2 * cfg.n_envs)
    least = max(steps // 4, cfg.n_envs)  # a scaled run keeps its evaluations, at most ~4
    cadence = [f"eval_freq={max(int(cfg.eval_freq * scale), least)}",
               f"checkpoint_freq={max(int(cfg.checkpoint_freq * scale), least)}"]
    if run.algo == "sac" and scale < 1:
        cadence.append(f"learning_starts={min(int(hp.get('learning_starts', 100)), steps // 2)}")
    return {"timesteps": steps, "params": [*cadence, *params] if scale != 1 else list(params)}


def training(run: BenchmarkRun, scale: float, params: list[str],
             env_kwargs: dict[str, Any] | None) -> Training:
    """``run`` at its scaled budget (:func:`budget`) with the plan's ``-p`` and env kwargs."""
    b = budget(run, scale, params)
    flags = ["--residual-on", run.residual_on] if run.residual_on else []
    if run.plant == "realistic":
        from airship_gym.suites import realistic_training_kwargs

        env_kwargs = {**realistic_training_kwargs(run.env_id), **(env_kwargs or {})}
    if env_kwargs:
        flags += ["--env-kwargs", json.dumps(env_kwargs)]
    flags += [x for p in b["params"] for x in ("-p", p)]
    return Training(run.algo, run.env_id, run.seed, b["timesteps"], tuple(flags))


def run_benchmark(
    out: str | Path = "runs/benchmark",
    results: str | Path = "results/benchmark",
    doc: str | Path | None = None,
    budget_scale: float = 1.0,
    jobs: int = 2,
    env_ids: list[str] | None = None,
    suite_name: str = "full",
    episodes: int | None = None,
    params: list[str] | None = None,
    env_kwargs: dict[str, dict[str, Any]] | None = None,
    dry_run: bool = False,
    progress: bool = True,
    only: list[str] | None = None,
    ray: str | None = None,
    plant: str = "ideal",
    baselines: list[str] | None = None,
    conditions: list[str] | None = None,
) -> int:
    """Run (or continue) the benchmark; returns an exit code (``128 + signum`` if cut).

    ``only``: run names of the plan to keep (e.g. ``["ppo-s0"]``); ``ray``: run on Ray;
    ``plant``: the training plant (:data:`PLANTS`, :class:`BenchmarkRun`); ``baselines``: the
    baselines compared (default: the suite's, :func:`baselines.suite_baseline_names`);
    ``conditions``: the suite's conditions compared (default: all).
    """
    import airship_gym
    from airship_gym import suites
    from airship_gym.comparison import PolicySpec, compare, write_outputs
    from baselines import suite_baseline_names

    if not budget_scale > 0:
        raise ValueError(f"--budget-scale must be > 0, got {budget_scale}")
    # AIRSHIP_GYM_BUDGET_SCALE scales the plan here, once; the runs get the scaled budgets
    budget_scale *= short_run_scale()
    env_ids = env_ids or [e for e in (PVTOL_ID, GLIDE_ID, SIXDOF_ID) if e in airship_gym.ENV_IDS]
    params = list(params or [])
    out, results = Path(out), Path(results)
    if plant not in PLANTS:
        raise ValueError(f"--train-plant must be one of {list(PLANTS)}, got {plant!r}")
    for env_id in env_ids:
        suites.select(suites.suite(env_id, suite_name), conditions)  # unknown names: refused
    for env_id in env_ids if baselines is not None else ():
        known = suite_baseline_names(env_id, "realistic")
        unknown = sorted(set(baselines) - set(known))
        if unknown:
            raise ValueError(f"--baselines: {unknown} are not baselines of {env_id} "
                             f"({known})")
    runs = plan(env_ids, every_seed=bool(only) or not is_short_run(),  # --runs: as named
                plant=plant)
    if only:
        unknown = set(only) - {r.name for r in runs}
        if unknown:
            raise ValueError(f"--runs: {sorted(unknown)} not in the plan "
                             f"({sorted({r.name for r in runs})})")
        runs = [r for r in runs if r.name in only]

    trainings = {r: training(r, budget_scale, params, (env_kwargs or {}).get(r.env_id))
                 for r in runs}
    run_dirs = {r: out / env_short(r.env_id) / r.name for r in runs}
    if dry_run:
        for r in runs:
            print(trainings[r].planned(run_dirs[r]))
        return 0

    launches = Launches(environment())  # the plan's budgets are scaled already

    def execute(r: BenchmarkRun) -> int:
        return launches.run(trainings[r], run_dirs[r], f"benchmark: {r.env_id} {r.name}")

    launches.handle_signals()
    try:
        with contextlib.ExitStack() as stack:
            if ray is None:
                with ThreadPoolExecutor(max(jobs, 1)) as pool:
                    codes = dict(zip(runs, pool.map(execute, runs), strict=True))
            else:
                from train.studies.ray_benchmark import fill_compare_cache, train_on_ray
                from train.studies.ray_tasks import ray_session

                session = stack.enter_context(
                    ray_session(None if ray == "local" else ray, num_cpus=max(jobs, 1)))
                launches.handle_signals()  # ours again, over any Ray installed
                todo = {r: trainings[r] for r in runs
                        if trainings[r].status(run_dirs[r]) != "complete"}
                codes = {r: 0 for r in runs}
                codes.update(train_on_ray(session, todo, run_dirs,
                                          lambda: launches.signum is not None))
            if launches.signum is not None:
                print("benchmark: interrupted; rerun the same command to continue",
                      file=sys.stderr)
                return 128 + launches.signum
            failed = [r.name for r, c in codes.items() if c != 0]
            if failed:
                print(f"benchmark: runs failed: {failed} (see their train.log)", file=sys.stderr)
                return 1
            launches.restore_signals()  # the comparison: Ctrl-C stops it, its cache resumes
            sections: dict[str, str] = {}
            for env_id in env_ids:
                short = env_short(env_id)
                env_runs = [r for r in runs if r.env_id == env_id]
                names = (suite_baseline_names(env_id, suite_name) if baselines is None
                         else baselines)
                specs = [PolicySpec.baseline(n) for n in names]
                specs += [PolicySpec.model(f"{r.name}={out / short / r.name}") for r in env_runs]
                chosen = suites.select(suites.suite(env_id, suite_name), conditions)
                if ray is not None:
                    fill_compare_cache(session, env_id, specs, chosen, episodes,
                                       out / short / "compare-cache")
                result = compare(env_id, specs, chosen, episodes=episodes,
                                 jobs=jobs if ray is None else 1, progress=progress,
                                 suite_name=suite_name, cache_dir=out / short / "compare-cache")
                write_outputs(result, results / short)
                sections[env_id] = _section(env_id, result, {r: trainings[r] for r in env_runs},
                                            out, results, suite_name, episodes)
            if doc is not None:
                write_doc_section(Path(doc), sections, budget_scale)
            return 0
    finally:
        launches.restore_signals()


def _section(env_id: str, result: dict[str, Any], runs: dict[BenchmarkRun, Training],
             out: Path, results: Path, suite_name: str, episodes: int | None) -> str:
    from airship_gym.comparison import markdown_tables
    from airship_gym.output import markdown_table

    short = env_short(env_id)
    rows = []
    for r, t in runs.items():
        steps, wall, launches = run_record(out / short / r.name)
        rows.append([r.name, steps, f"{wall / 60:.1f}", f"{steps / wall:.0f}" if wall else "-",
                     launches, time_to_solve(out / short / r.name, SOLVED_AT.get(env_id)),
                     f"`{t.shown()}`"])
    rel = os.path.relpath(results / short, "docs")
    plots = "\n".join(f"![{p.stem}]({rel}/{p.name})"
                      for p in sorted((results / short).glob("*.png")))
    compare_cmd = (f"airship-gym compare --env {env_id} --suite {suite_name} "
                   f"--models {' '.join(r.name + '=' + str(out / short / r.name) for r in runs)}"
                   + (f" --episodes {episodes}" if episodes else "") + f" --out {results / short}")
    return "\n\n".join([
        f"### {env_id}",
        "Training runs (wall time summed over the run's launches, resumes included; steps/s "
        "include evaluations):",
        markdown_table(["run", "timesteps", "wall [min]", "steps/s", "launches",
                        "time to solve [min] (steps)", "command"], rows),
        f"Comparison on the `{suite_name}` suite (`{compare_cmd}`):",
        markdown_tables(result),
        f"Every episode: [`{rel}/episodes.csv`]({rel}/episodes.csv); "
        f"summary: [`{rel}/summary.json`]({rel}/summary.json).",
        plots,
    ])


SMOKE_NOTE = "> budget scale"


def merged_sections(existing: str | None, sections: dict[str, str]) -> str:
    """The generated section's per-env subsections (``### ENV_ID``): ``sections`` (env id ->
    its subsection) in place of those envs' and the other envs' of ``existing`` kept, in
    the registry's order (a benchmark of some envs leaves the others' results as they
    are)."""
    from airship_gym.registry import ENVS

    kept: dict[str, str] = {}
    for part in re.split(r"(?m)^(?=### )", existing or ""):
        head = re.match(r"### (\S+)", part)
        if head:
            lines = [ln for ln in part.strip().splitlines() if not ln.startswith(SMOKE_NOTE)]
            kept[head.group(1)] = "\n".join(lines).strip()
    kept.update({env_id: body.strip() for env_id, body in sections.items()})
    order = [e for e in ENVS if e in kept] + [e for e in kept if e not in ENVS]
    return "\n\n".join(kept[e] for e in order)


def write_doc_section(doc: Path, sections: dict[str, str], scale: float) -> None:
    """Replace the given envs' subsections of the generated benchmark section of ``doc``
    (:func:`merged_sections`; the section is created with a header if absent)."""
    note = "" if scale == 1 else f"\n\n{SMOKE_NOTE} {scale:g}: a smoke run, not the benchmark."
    existing = BENCHMARK.content(doc.read_text(encoding="utf-8")) if doc.is_file() else None
    BENCHMARK.write(doc, merged_sections(existing, sections) + note)

