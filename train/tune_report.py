"""Results of a study (:mod:`train.tune`), written by the driver under its ``out`` folder.

``best.yml`` (the best trial as a ready RL Zoo block), ``summary.json`` / ``summary.md``
(best value and trial, the shipped block's value at the same budget, parameter importances,
trial counts by state) and ``trials.csv`` / ``trials.json`` (every trial).
"""

from __future__ import annotations

from pathlib import Path
from typing import Any

from airship_gym.output import atomic_write_json, atomic_write_text
from train.config import HYPERPARAMS_DIR, env_block
from train.tune import TuneConfig, open_study, row_value, trial_budget, trial_config


def shipped_value(cfg: TuneConfig) -> dict[str, Any] | None:
    """The shipped block's last evaluation at the study's budget (trained once, then cached)."""
    from airship_gym.comparison import LEARNING_CURVE_FILE, read_learning_curve
    from train.train import run_status, train

    run_dir = Path(cfg.out) / "shipped"
    status = run_status(run_dir, trial_budget(cfg))
    summary = train(trial_config(cfg), run_dir, resume=status != "new", progress_bar=False)
    if summary["status"] != "complete":
        return None
    last = read_learning_curve(run_dir / LEARNING_CURVE_FILE)[-1]
    return {"value": row_value(cfg, last), "metric": last["metric"],
            "failure_rate": last["failure_rate"]}


def zoo_block(cfg: TuneConfig, params: dict[str, Any]) -> dict[str, Any]:
    """The env's shipped zoo block with ``params`` in zoo's spelling (ready for ``-conf``)."""
    import yaml

    from train.zoo_format import ACTIVATION_NAMES

    file = HYPERPARAMS_DIR / f"{cfg.algo}.yml"
    block = env_block(yaml.safe_load(file.read_text(encoding="utf-8")), cfg.env_id, file.name)
    params = dict(params)
    pk = params.pop("policy_kwargs", {}) or {}
    if pk:
        from train.zoo_format import python_value

        old = python_value(block.get("policy_kwargs") or "dict()")
        merged = {**old, **pk}
        names = {v: k for k, v in ACTIVATION_NAMES.items()}
        text = ", ".join(f"{k}=nn.{names[v]}" if k == "activation_fn" else f"{k}={v!r}"
                         for k, v in merged.items())
        block["policy_kwargs"] = f"dict({text})"
    return {**block, **params}


def write_results(cfg: TuneConfig) -> dict[str, Any]:
    """``best.yml``, ``summary.json``/``.md``, ``trials.csv``/``.json`` under ``cfg.out``."""
    import optuna
    import yaml

    from airship_gym.comparison import _csv_text  # rows of dicts as CSV, as episodes.csv
    from airship_gym.output import markdown_table

    study = open_study(cfg)
    out = Path(cfg.out)
    complete = study.get_trials(deepcopy=False,
                                states=[optuna.trial.TrialState.COMPLETE])
    table = trials_table(study)
    atomic_write_text(out / "trials.csv", _csv_text(table))
    atomic_write_json(out / "trials.json", table)
    summary: dict[str, Any] = {
        "study": cfg.study_name, "storage": cfg.storage, "algo": cfg.algo,
        "env_id": cfg.env_id, "direction": study.direction.name.lower(),
        "timesteps_per_trial": trial_budget(cfg),
        "trials": {s.name.lower(): len(study.get_trials(deepcopy=False, states=[s]))
                   for s in optuna.trial.TrialState},
        "shipped": shipped_value(cfg),
    }
    if complete:
        best = study.best_trial
        summary.update(best_value=best.value, best_trial=best.number, best_params=best.params,
                       best_hyperparams=best.user_attrs.get("hyperparams", {}))
        try:
            importances = optuna.importance.get_param_importances(study)
        except (RuntimeError, ValueError):  # fewer than 2 finite complete trials
            importances = {}
        summary["importances"] = {k: float(v) for k, v in importances.items()}
        block = zoo_block(cfg, summary["best_hyperparams"])
        header = (f"# best trial {best.number} of study {cfg.study_name!r} "
                  f"({cfg.storage}): value {best.value:.6g} at {trial_budget(cfg)} timesteps\n")
        atomic_write_text(out / "best.yml",
                          header + yaml.safe_dump({cfg.env_id: block}, sort_keys=False))
    atomic_write_json(out / "summary.json", summary)
    keys = sorted({k for t in study.trials for k in t.params})
    md = [f"# Tuning {cfg.algo} on {cfg.env_id}", "",
          f"best value {summary.get('best_value')} (trial {summary.get('best_trial')}); "
          f"the shipped block at the same budget: {summary['shipped']}", "",
          markdown_table(["parameter", "importance"],
                         list(summary.get("importances", {}).items())), "",
          markdown_table(["trial", "state", "value", "seconds", *keys],
                         [[r["number"], r["state"], r["value"], r["seconds"],
                           *(r.get(k) for k in keys)] for r in table])]
    atomic_write_text(out / "summary.md", "\n".join(md) + "\n")
    return summary


def trials_table(study: Any) -> list[dict[str, Any]]:
    """One row per trial: number, state, value, wall seconds, sampled parameters."""
    rows = []
    for t in study.trials:
        seconds = ((t.datetime_complete - t.datetime_start).total_seconds()
                   if t.datetime_complete and t.datetime_start else None)
        rows.append({"number": t.number, "state": t.state.name, "value": t.value,
                     "seconds": seconds, **t.params})
    return rows
