"""Hyperparameter search on the shared metric (``airship-gym tune``).

An Optuna study: RL Zoo's search space of the algorithm (``rl_zoo3.hyperparams_opt``: the
same sampler functions and zoo-spelled results as ``rl_zoo3.train -optimize``), the TPE
sampler and the median pruner that zoo uses. The objective is *ours*: each trial is a
:func:`train.run.training.train` run of the env's shipped block with the sampled keys on top, whose
:class:`~train.run.callbacks.SharedMetricsEvalCallback` reports the headline metric (the suite's
unit, failed evaluations infinitely bad) to the pruner; the trial's value is its last
evaluation. Zoo's own ``-optimize`` cannot take this metric: its objective returns the mean
episode return of its ``TrialEvalCallback`` (docs/rl-zoo.md).

Workers share one storage: a journal file (``*.log``, one machine; SQLite locks under
parallel writers) or an RDB URL (``postgresql://...``, a cluster). ``workers`` processes, or
Ray tasks with ``ray``, each run trials until ``trials`` are finished or running.
Rerunning with the same storage continues the study. The driver then writes the results
(:mod:`train.studies.tune_report`, which builds on this module).
"""

from __future__ import annotations

import sys
from dataclasses import asdict, dataclass, field
from pathlib import Path
from typing import Any

from train.run.config import build_config, deep_merge, load_hyperparams

STUDY_COUNTED = ("COMPLETE", "PRUNED", "RUNNING")
"""Trial states that count toward ``trials`` (a FAIL, e.g. an interrupted trial, is rerun)."""
MAX_TRIALS = 10_000
"""Largest study (TPE's cost per sampled trial grows with the trials before it)."""
MAX_WORKERS = 256
"""Most workers of one study (each a process or a Ray task of one CPU)."""


@dataclass
class TuneConfig:
    """One study: what is tuned, on what budget, where it is stored."""

    algo: str
    env_id: str
    out: str
    storage: str
    study_name: str
    trials: int = 20
    timesteps: int | None = None
    evaluations: int = 4
    seed: int = 0
    overrides: dict[str, Any] = field(default_factory=dict)
    env_kwargs: dict[str, Any] = field(default_factory=dict)
    timeout: float | None = None
    startup_trials: int = 5


def open_study(cfg: TuneConfig, worker: int = 0):
    """Create or load the study (TPE sampler, median pruner; direction of the headline).

    The sampler is seeded from ``(seed, worker, trials already in the study)``: equally
    seeded parallel workers would draw the same start-up trials, and a resumed study whose
    sampler restarted from ``seed`` would draw trial 0's parameters again.
    """
    import numpy as np
    import optuna

    from airship_gym.suites import headline

    storage: Any = cfg.storage
    if storage.endswith(".log"):
        Path(storage).parent.mkdir(parents=True, exist_ok=True)
        storage = optuna.storages.JournalStorage(
            optuna.storages.journal.JournalFileBackend(storage))
    budget = trial_budget(cfg)
    study = optuna.create_study(
        storage=storage, study_name=cfg.study_name, load_if_exists=True,
        direction="minimize" if headline(cfg.env_id).lower_is_better else "maximize",
        pruner=optuna.pruners.MedianPruner(n_startup_trials=cfg.startup_trials,
                                           n_warmup_steps=budget // 3),
    )
    existing = len(study.get_trials(deepcopy=False))
    seed = int(np.random.SeedSequence([cfg.seed, worker, existing]).generate_state(1)[0])
    study.sampler = optuna.samplers.TPESampler(n_startup_trials=cfg.startup_trials, seed=seed,
                                               multivariate=True)
    return study


def check_study(cfg: TuneConfig, workers: int = 1, ray: str | None = None) -> None:
    """``ValueError`` naming the flag of a study that cannot run, checked before any trial:
    trial and worker counts, the env id and kwargs, the ``-p`` overrides (the training and
    evaluation envs built once), ``--out``, the storage (last; a refused study leaves no file
    or folder behind)."""
    from airship_gym.checks import (
        MAX_TRAINING_PROCESSES,
        check_env_kwargs,
        check_writable_dir,
    )

    if not 1 <= cfg.trials <= MAX_TRIALS:
        raise ValueError(f"--trials must be in [1, {MAX_TRIALS}], got {cfg.trials}")
    most = MAX_WORKERS if ray else MAX_TRAINING_PROCESSES  # local workers are processes here
    if not 1 <= workers <= most:
        raise ValueError(f"--workers must be in [1, {most}]"
                         f"{'' if ray else ' without --ray'}, got {workers}")
    check_env_kwargs("--env-kwargs", cfg.env_id, cfg.env_kwargs)
    try:
        run = trial_config(cfg)
    except ValueError as exc:
        raise ValueError(f"-p: {exc}") from None
    check_env_kwargs("-p env_kwargs", cfg.env_id, run.env_kwargs)  # the block's, merged
    check_env_kwargs("-p eval_env_kwargs", cfg.env_id, {**run.env_kwargs, **run.eval_env_kwargs})
    out, journal = Path(cfg.out).absolute(), Path(cfg.storage).absolute()
    made = sorted({p for p in (out, *out.parents, journal, *journal.parents) if not p.exists()},
                  key=lambda p: len(p.parts), reverse=True)
    try:
        check_writable_dir("--out", out)
        open_study(cfg)
    except Exception as exc:  # sqlalchemy, optuna, OS: any unusable out or storage
        for p in made:  # what this check created, innermost first
            if p.is_file():
                p.unlink()
            elif p.is_dir() and not any(p.iterdir()):
                p.rmdir()
        if isinstance(exc, ValueError) and str(exc).startswith("--out"):
            raise
        first = str(exc).strip().splitlines()[0] if str(exc).strip() else ""
        raise ValueError(f"--storage {cfg.storage!r} cannot be opened: "
                         f"{type(exc).__name__}: {first}") from None


def trial_budget(cfg: TuneConfig) -> int:
    """Timesteps of one trial: ``cfg.timesteps``, else the block's ``n_timesteps``."""
    base = build_config(cfg.algo, cfg.env_id, _base_hyperparams(cfg))
    return int(cfg.timesteps or base.total_timesteps)


def _base_hyperparams(cfg: TuneConfig) -> dict[str, Any]:
    return deep_merge(load_hyperparams(cfg.algo, cfg.env_id), cfg.overrides)


def sample(trial: Any, cfg: TuneConfig) -> dict[str, Any]:
    """Zoo's sampled hyperparameters as flat JSON keys (activation names, not classes).

    PPO's rollout (``n_steps`` x ``n_envs``) is capped to the trial budget (``n_steps`` to
    the power of two below ``timesteps / n_envs``) so a short study's trial is not one
    oversized rollout; the value used is what the trial records.
    """
    from rl_zoo3.hyperparams_opt import HYPERPARAMS_SAMPLER

    from train.run.zoo_format import ACTIVATION_NAMES

    base = build_config(cfg.algo, cfg.env_id, _base_hyperparams(cfg))
    extra = {"using_her_replay_buffer": False, "her_kwargs": {}}
    params = HYPERPARAMS_SAMPLER[cfg.algo](trial, 0, base.n_envs, extra)
    pk = dict(params.pop("policy_kwargs", {}) or {})
    if "activation_fn" in pk:
        pk["activation_fn"] = ACTIVATION_NAMES[pk["activation_fn"].__name__]
    params["policy_kwargs"] = pk
    if "n_steps" in params:  # capped at a power of two, as zoo samples it
        cap = 1 << max(3, (trial_budget(cfg) // base.n_envs).bit_length() - 1)
        params["n_steps"] = min(params["n_steps"], cap)
        params["batch_size"] = min(params["batch_size"], params["n_steps"] * base.n_envs)
    return params


def trial_config(cfg: TuneConfig, params: dict[str, Any] | None = None):
    """The training run of a trial with ``params`` (none: the shipped block) at the budget,
    evaluated ``cfg.evaluations`` times and checkpointed at the end."""
    budget = trial_budget(cfg)
    cadence = max(budget // max(cfg.evaluations, 1), 1)
    overrides = deep_merge(params or {}, {"eval_freq": cadence, "checkpoint_freq": budget})
    return build_config(cfg.algo, cfg.env_id, _base_hyperparams(cfg), overrides,
                        seed=cfg.seed, timesteps=budget, env_kwargs=cfg.env_kwargs)


def objective(trial: Any, cfg: TuneConfig) -> float:
    """Train one trial; its last evaluation's value (pruned trials raise ``TrialPruned``)."""
    import optuna

    from train.run.training import train

    params = sample(trial, cfg)
    trial.set_user_attr("hyperparams", params)
    run_dir = Path(cfg.out) / "trials" / f"trial_{trial.number}"
    summary = train(trial_config(cfg, params), run_dir, progress_bar=False, trial=trial)
    if summary["status"] == "interrupted":
        raise KeyboardInterrupt  # the trial is marked FAIL and rerun by the next session
    if summary["status"] == "pruned":
        raise optuna.TrialPruned()
    return row_value(cfg, summary["final_eval"])


def row_value(cfg: TuneConfig, row: dict[str, float]) -> float:
    """An evaluation row as the study's value (:func:`train.run.callbacks.trial_value`)."""
    from airship_gym.suites import headline
    from train.run.callbacks import trial_value

    return trial_value(row, headline(cfg.env_id).lower_is_better)


def counted(study: Any) -> int:
    """Trials that count toward the study's size."""
    import optuna

    states = [getattr(optuna.trial.TrialState, s) for s in STUDY_COUNTED]
    return len(study.get_trials(deepcopy=False, states=states))


def run_worker(cfg_dict: dict[str, Any], worker: int = 0) -> int:
    """Worker number ``worker``: trials until ``trials`` are counted in the study; returns
    that count."""
    import optuna
    import torch

    torch.set_num_threads(1)
    optuna.logging.set_verbosity(optuna.logging.WARNING)
    _sigterm_interrupts()
    cfg = TuneConfig(**cfg_dict)
    study = open_study(cfg, worker)
    if counted(study) < cfg.trials:
        states = tuple(getattr(optuna.trial.TrialState, s) for s in STUDY_COUNTED)
        study.optimize(lambda t: objective(t, cfg), timeout=cfg.timeout, gc_after_trial=True,
                       callbacks=[optuna.study.MaxTrialsCallback(cfg.trials, states=states)],
                       catch=(ValueError,))
    return counted(study)


def _sigterm_interrupts() -> None:
    """SIGTERM between trials ends the worker as Ctrl-C does (a running trial -> FAIL, so a
    rerun repeats it); during training :class:`~train.run.callbacks.SignalStop` handles it."""
    import signal
    import threading

    def interrupt(signum: int, frame: Any) -> None:
        raise KeyboardInterrupt

    if threading.current_thread() is threading.main_thread():
        signal.signal(signal.SIGTERM, interrupt)


def run_tune(cfg: TuneConfig, workers: int = 1, ray: str | None = None) -> int:
    """Run the study's workers (processes, or Ray tasks with ``ray`` = ``"local"`` or a
    cluster address); 130 when interrupted. The results are
    :func:`train.studies.tune_report.write_results`'s."""
    payload = asdict(cfg)
    try:
        if ray is not None:
            from train.studies.ray_tasks import ray_map

            ray_map(run_worker, [(payload, i) for i in range(max(workers, 1))],
                    None if ray == "local" else ray)
        elif workers <= 1:
            run_worker(payload)
        else:
            import multiprocessing as mp
            from concurrent.futures import ProcessPoolExecutor

            with ProcessPoolExecutor(workers, mp_context=mp.get_context("spawn")) as pool:
                list(pool.map(run_worker, [payload] * workers, range(workers)))
    except KeyboardInterrupt:
        print("tune: interrupted; rerun the same command to continue the study",
              file=sys.stderr)
        return 130
    return 0
