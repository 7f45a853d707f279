"""The PVTOL task-design ablation of docs/benchmarks.md: one change at a time, resumable.

Each row adds one change to the row before it, from the earlier setup (the clock in the
observation, no preview, the linear reward, the input bounds as the action scale, one 120 s
circle episode on the eps-0.8 plant, the earlier PPO settings) to the shipped recipe
(``train/hyperparams/ppo.yml``). Every row is an ``airship-gym train`` run of the shipped
PVTOL block with the row's ``-p`` overrides (one seed, ``ROW_TIMESTEPS`` steps; the final row
is the headline budget), scored by the shared evaluator on the ``full`` suite with at most
``EPISODES`` seeds per condition. Runs resume where they stopped (``--resume``), comparisons
are cached per episode; the table goes to ``docs/benchmarks/ablation/`` and into the
generated ablation section of ``docs/benchmarks.md``. SIGINT/SIGTERM: the runs in flight
checkpoint and stop, nothing new starts; rerun the same command to continue.

    airship-gym ablation [--dry-run] [--jobs 2]
"""

from __future__ import annotations

import sys
from concurrent.futures import ThreadPoolExecutor
from dataclasses import dataclass
from pathlib import Path

from airship_gym.output import atomic_write_text
from airship_gym.suites import PVTOL_ID
from train.studies.launcher import Launches, Training, environment
from train.studies.report import ABLATION, run_record, time_to_solve

ROW_TIMESTEPS = 300_000
EPISODES = 3
SEED = 0

EARLIER_SETUP = [
    # the earlier task: no preview, linear reward, action = input bounds, 120 s circle
    # episodes from the paper's x(0) (+ noise) on the eps-0.8 plant
    "env_kwargs.preview_steps=0", "env_kwargs.reward_tolerance=0.0",
    "env_kwargs.action_scale=null", "env_kwargs.reference=circle",
    "env_kwargs.start_time_range=null", "env_kwargs.episode_duration=120.0",
    "env_kwargs.epsilon=0.8", "env_kwargs.epsilon_range=null",
    # the earlier PPO block
    "n_steps=1024", "batch_size=512", "learning_rate=lin_1e-3", "gamma=0.99",
    "policy_kwargs=dict(net_arch=[64, 64], activation_fn=nn.Tanh, log_std_init=-2.0)",
    "target_kl=null",
]


@dataclass(frozen=True)
class Row:
    """One ablation row: its name, what it changes and its ``-p`` overrides."""

    name: str
    change: str
    params: tuple[str, ...]
    timesteps: int = ROW_TIMESTEPS

    @property
    def training(self) -> Training:
        """The row as a run of the shipped PVTOL PPO block (``timesteps`` 0: its budget)."""
        return Training("ppo", PVTOL_ID, SEED, self.timesteps or None,
                        tuple(x for p in self.params for x in ("-p", p)))


def _without(params: list[str], *prefixes: str) -> list[str]:
    return [p for p in params if not p.startswith(prefixes)]


def rows() -> list[Row]:
    """The cumulative rows, earlier setup first."""
    p = list(EARLIER_SETUP)
    out = [Row("1-no-clock", "clock and reference phase out of the observation; control "
               "period 0.05 over plant dt 0.01 (was: dt 0.05)", tuple(p))]
    p = _without(p, "env_kwargs.preview_steps")
    out.append(Row("2-preview", "+ 10-point, 2 s preview of the reference", tuple(p)))
    p = _without(p, "env_kwargs.reward_tolerance")
    out.append(Row("3-reward-kernel", "+ exponential reward kernel, tolerance 0.05", tuple(p)))
    p = _without(p, "env_kwargs.action_scale")
    out.append(Row("4-action-scale", "+ action scale u1 = 1 +- 0.5, u2 = +-2", tuple(p)))
    p = _without(p, "env_kwargs.reference", "env_kwargs.start_time_range",
                 "env_kwargs.episode_duration", "env_kwargs.epsilon=")
    out.append(Row("5-random-starts", "+ 20 s episodes from random start times of the "
                   "maneuver, nominal plant", tuple(p)))
    p = ["env_kwargs.epsilon_range=null", "target_kl=null"]
    out.append(Row("6-ppo-settings", "+ PPO settings of the recipe (128x128, lr 5e-4, "
                   "gamma 0.98, log_std -1, 512 x 8 samples per update)", tuple(p)))
    out.append(Row("7-randomized-plants", "+ a new plant each episode (eps ~ U(0.3, 0.9)) "
                   "and target_kl 0.015", ()))
    out.append(Row("8-recipe", "the shipped recipe at its budget", (), 0))
    return out


def run_ablation(out: Path, results: Path, doc: Path | None, jobs: int, dry_run: bool) -> int:
    """Train every row (``jobs`` at a time), compare, write the table; an exit code."""
    from airship_gym import suites
    from airship_gym.comparison import PolicySpec, compare, markdown_tables, write_outputs

    table = rows()
    if dry_run:
        for r in table:
            print(r.training.planned(out / r.name))
        return 0
    launches = Launches(environment(budget_scaled=False))  # each run scales its own budget
    launches.handle_signals()
    try:
        with ThreadPoolExecutor(max(jobs, 1)) as pool:
            codes = list(pool.map(lambda r: launches.run(r.training, out / r.name), table))
    finally:
        launches.restore_signals()
    if launches.signum is not None:
        print("ablation: interrupted; rerun the same command to continue", file=sys.stderr)
        return 128 + launches.signum
    failed = [r.name for r, c in zip(table, codes, strict=True) if c]
    if failed:
        print(f"ablation: runs failed: {failed} (see their train.log)", file=sys.stderr)
        return 1
    specs = [PolicySpec.model(f"{r.name}={out / r.name}") for r in table]
    result = compare(PVTOL_ID, specs, suites.suite(PVTOL_ID, "full"), episodes=EPISODES,
                     jobs=jobs, progress=True, suite_name="full", cache_dir=out / "compare-cache")
    write_outputs(result, results, plots=False)
    body = section(table, out, result, markdown_tables(result))
    atomic_write_text(results / "ablation.md", body + "\n")
    if doc is not None:
        ABLATION.write(doc, body.strip())
    return 0


def section(table: list[Row], out: Path, result: dict, tables: str) -> str:
    """The ablation's markdown: one row per change with its command and wall time."""
    from airship_gym.output import markdown_table

    lines = []
    for r in table:
        steps, wall, _ = run_record(out / r.name)
        cells = result["summary"].get(r.name, {})
        nominal = cells.get("nominal", {}).get("mean")
        lines.append([r.name, r.change, steps, f"{wall / 60:.1f}",
                      "-" if nominal is None else f"{nominal:.3g}",
                      time_to_solve(out / r.name, 0.05),
                      f"`{r.training.shown()}`"])
    head = markdown_table(["row", "change", "timesteps", "wall [min]", "nominal rms",
                           "time to rms 0.05 [min] (steps)", "command"], lines)
    return "\n\n".join([
        f"Seed {SEED}; each row adds its change to the row above; {ROW_TIMESTEPS} steps "
        f"per row except the last (the recipe's budget); suite `full` with at most "
        f"{EPISODES} seeds per condition.", head, tables])
