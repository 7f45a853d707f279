"""Results of a study (:mod:`train.studies.tune`), written by the driver under its ``out`` folder.

``best.yml`` (the best trial as a ready RL Zoo block), ``summary.json`` / ``summary.md``
(best value and trial, the shipped block's value at the same budget, parameter importances,
trial counts by state) and ``trials.csv`` / ``trials.json`` (every trial).
"""

from __future__ import annotations

from pathlib import Path
from typing import Any

from airship_gym.output import atomic_write_json, atomic_write_text
from train.run.config import HYPERPARAMS_DIR, deep_merge, env_block, load_hyperparams
from train.studies.tune import TuneConfig, open_study, row_value, trial_budget, trial_config


def shipped_value(cfg: TuneConfig) -> dict[str, Any] | None:
    """The shipped block's last evaluation at the study's budget (trained once, then cached)."""
    from airship_gym.comparison import LEARNING_CURVE_FILE, read_learning_curve
    from train.run.training import run_status, train

    run_dir = Path(cfg.out) / "shipped"
    status = run_status(run_dir, trial_budget(cfg))
    summary = train(trial_config(cfg), run_dir, resume=status != "new", progress_bar=False)
    if summary["status"] != "complete":
        return None
    last = read_learning_curve(run_dir / LEARNING_CURVE_FILE)[-1]
    return {"value": row_value(cfg, last), "metric": last["metric"],
            "failure_rate": last["failure_rate"]}


RUN_SETTINGS = ("checkpoint_freq", "residual_")
"""Flat keys a zoo block has no place for (``run.yml``'s): passed as ``-p`` to ``train``."""
CALLBACK_SETTINGS = ("eval_freq", "eval_episodes", "eval_seed", "eval_env_kwargs", "eval_window")
"""Flat keys that are arguments of the block's ``callback:`` entry."""


def _policy_kwargs_text(kwargs: dict[str, Any]) -> str:
    """``policy_kwargs`` in zoo's spelling: ``dict(net_arch=[64, 64], activation_fn=nn.Tanh)``."""
    from train.run.zoo_format import ACTIVATION_NAMES

    names = {v: k for k, v in ACTIVATION_NAMES.items()}
    return "dict(" + ", ".join(f"{k}=nn.{names[v]}" if k == "activation_fn" else f"{k}={v!r}"
                               for k, v in kwargs.items()) + ")"


def with_flat_keys(block: dict[str, Any], flat: dict[str, Any]) -> tuple[dict[str, Any],
                                                                          list[str]]:
    """Zoo block ``block`` with the flat keys ``flat`` (``-p`` keys, merged as ``train``
    merges them) written in zoo's places: evaluation settings into the callback entry,
    ``normalize``/``normalize_kwargs`` and ``policy_kwargs`` into their Python strings, the
    rest at the top; the keys a block cannot hold (:data:`RUN_SETTINGS`) as ``-p`` strings."""
    import json

    from train.run.zoo_format import EVAL_CALLBACK, entries, python_value

    block, run_settings = dict(block), []
    callbacks = entries(block.get("callback"))
    if not any(name == EVAL_CALLBACK for name, _ in callbacks):
        callbacks.append((EVAL_CALLBACK, {}))
    norm = python_value(block.get("normalize", False))
    normalize = {"on": bool(norm), "kwargs": norm if isinstance(norm, dict) else {}}
    for key, value in flat.items():
        if key.startswith(RUN_SETTINGS):
            run_settings.append(f"{key}={json.dumps(value)}")
        elif key in CALLBACK_SETTINGS:
            callbacks = [(n, deep_merge(kw, {key: value}) if n == EVAL_CALLBACK else kw)
                         for n, kw in callbacks]
        elif key == "normalize":
            normalize["on"] = bool(value)
        elif key == "normalize_kwargs":
            normalize["kwargs"] = deep_merge(normalize["kwargs"], value or {})
        elif key == "policy_kwargs":
            old = python_value(block.get("policy_kwargs") or "dict()")
            block[key] = _policy_kwargs_text(deep_merge(old, value or {}))
        elif isinstance(value, dict) and isinstance(block.get(key), dict):
            block[key] = deep_merge(block[key], value)
        else:
            block[key] = value
    block["callback"] = [{n: kw} for n, kw in callbacks]
    if "normalize" in block or "normalize" in flat or "normalize_kwargs" in flat:
        block["normalize"] = (repr(normalize["kwargs"]) if normalize["on"] and normalize["kwargs"]
                              else normalize["on"])
    return block, run_settings


def trial_block(cfg: TuneConfig, params: dict[str, Any]) -> tuple[dict[str, Any], list[str]]:
    """The zoo block (and the ``-p`` run settings it cannot hold) that trains exactly the
    trial with sampled ``params``: the env's shipped block, the study's ``-p`` overrides and
    ``--env-kwargs``, ``params``, the trial budget (``n_timesteps``) and its evaluation
    cadence (:func:`train.studies.tune.trial_config`; the checkpoint cadence changes no result)."""
    import yaml

    file = HYPERPARAMS_DIR / f"{cfg.algo}.yml"
    block = env_block(yaml.safe_load(file.read_text(encoding="utf-8")), cfg.env_id, file.name)
    budget = trial_budget(cfg)
    flat = deep_merge(deep_merge(cfg.overrides, params), {
        "n_timesteps": budget, "eval_freq": trial_config(cfg, params).eval_freq,
        "env_kwargs": deep_merge(cfg.overrides.get("env_kwargs") or {}, cfg.env_kwargs)})
    if not flat["env_kwargs"]:
        del flat["env_kwargs"]
    return with_flat_keys(block, flat)


def zoo_block(cfg: TuneConfig, params: dict[str, Any]) -> dict[str, Any]:
    """The env's shipped zoo block with ``params`` in zoo's spelling (ready for ``-conf``)."""
    return trial_block(cfg, params)[0]


def _best_header(cfg: TuneConfig, trial: Any, run_settings: list[str]) -> str:
    """``best.yml``'s comment: the trial, its budget-capped values, the command that trains it."""
    import shlex

    budget = trial_budget(cfg)
    shipped = load_hyperparams(cfg.algo, cfg.env_id)["n_timesteps"]
    capped = [f"n_timesteps {budget} (the study's trial budget; the shipped block's "
              f"{float(shipped):g})",
              f"eval_freq {trial_config(cfg).eval_freq} (--evaluations {cfg.evaluations})"]
    used = trial.user_attrs.get("hyperparams", {})
    capped += [f"{k} {used[k]} (sampled {trial.user_attrs[k]}, capped to the budget)"
               for k in ("n_steps", "batch_size")
               if k in used and trial.user_attrs.get(k, used[k]) != used[k]]
    command = ["airship-gym", "train", "--algo", cfg.algo, "--env", cfg.env_id, "--seed",
               str(cfg.seed), "--hyperparams", str(Path(cfg.out) / "best.yml"),
               *(x for p in run_settings for x in ("-p", p))]
    return "".join(f"# {line}\n" for line in [
        f"best trial {trial.number} of study {cfg.study_name!r} ({cfg.storage}): value "
        f"{trial.value:.6g} at {budget} timesteps",
        "budget-capped values: " + "; ".join(capped),
        f"reproduce the trial: {shlex.join(command)}"])


IMPORTANCE_EVALUATOR = "PedAnovaImportanceEvaluator"
"""Optuna's importance evaluator the summary uses (PED-ANOVA), named rather than left to the
installed Optuna's default."""


def best_finite_trial(study: Any) -> Any | None:
    """The best complete trial with a finite value (None when no trial has one: a failed
    evaluation counts as infinitely bad, and such a trial is no best)."""
    import math

    import optuna

    finite = [t for t in study.get_trials(deepcopy=False,
                                          states=[optuna.trial.TrialState.COMPLETE])
              if t.value is not None and math.isfinite(t.value)]
    if not finite:
        return None
    sign = 1.0 if study.direction == optuna.study.StudyDirection.MINIMIZE else -1.0
    return min(finite, key=lambda t: (sign * t.value, t.number))


def write_results(cfg: TuneConfig) -> dict[str, Any]:
    """``best.yml`` (only when a trial has a finite value), ``summary.json``/``.md``,
    ``trials.csv``/``.json`` under ``cfg.out``."""
    import optuna
    import yaml

    from airship_gym.comparison import _csv_text  # rows of dicts as CSV, as episodes.csv
    from airship_gym.output import markdown_table

    study = open_study(cfg)
    out = Path(cfg.out)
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
        "best_value": None, "best_trial": None, "importance_evaluator": IMPORTANCE_EVALUATOR,
        "importances": {},
    }
    best = best_finite_trial(study)
    if best is None:
        headline = "no trial finished with a finite value: no best block written"
    else:
        summary.update(best_value=best.value, best_trial=best.number, best_params=best.params,
                       best_hyperparams=best.user_attrs.get("hyperparams", {}))
        evaluator = getattr(optuna.importance, IMPORTANCE_EVALUATOR)()
        try:
            importances = optuna.importance.get_param_importances(study, evaluator=evaluator)
        except (RuntimeError, ValueError):  # fewer than 2 finite complete trials
            importances = {}
        summary["importances"] = {k: float(v) for k, v in importances.items()}
        block, run_settings = trial_block(cfg, summary["best_hyperparams"])
        atomic_write_text(out / "best.yml", _best_header(cfg, best, run_settings)
                          + yaml.safe_dump({cfg.env_id: block}, sort_keys=False))
        headline = f"best value {best.value:.6g} (trial {best.number})"
    atomic_write_json(out / "summary.json", summary)
    keys = sorted({k for t in study.trials for k in t.params})
    md = [f"# Tuning {cfg.algo} on {cfg.env_id}", "",
          f"{headline}; the shipped block at the same budget: {summary['shipped']}", "",
          f"Parameter importances ({IMPORTANCE_EVALUATOR}):", "",
          markdown_table(["parameter", "importance"], list(summary["importances"].items())), "",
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
