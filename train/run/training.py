"""One training run of PPO or SAC on an airship-gym env (``airship-gym train``).

Thin RL-Zoo-style run: the config (:mod:`train.run.config`), the vec env (``make_vec_env`` +
``Monitor``, optional ``VecNormalize`` and residual wrapper), learning with checkpoint /
shared-metric eval / signal callbacks, the saved model. Output directory::

    OUT/run.json                  the full config (--resume rebuilds the run from it)
    OUT/model.zip, model.json     final model; model.json (written last) marks completion
    OUT/model_vecnormalize.pkl    VecNormalize statistics of the final model
    OUT/best_model.*              best eval (fewest failures, then lowest headline metric)
    OUT/learning_curve.csv        timesteps -> eval headline metric on fixed seeds
    OUT/checkpoints/ckpt_*        model, VecNormalize, replay buffer (SAC), metadata
    OUT/tb/                       TensorBoard logs

SIGINT/SIGTERM save a checkpoint and exit with ``128 + signum``; ``resume`` continues from
the newest checkpoint with ``reset_num_timesteps=False``. Every file is written atomically
(temp + ``os.replace``). A training holds an exclusive lock on ``OUT/.lock`` while it runs
(released by the OS if the process dies): a second training on the same ``OUT`` fails at
once. A configuration the checks or SB3 refuse leaves no ``run.json``, so the corrected
command starts afresh.
"""

from __future__ import annotations

import time
from pathlib import Path
from typing import Any

from airship_gym.models import MODEL_FILE, metadata_path
from airship_gym.output import atomic_write_json, read_json
from train.run.config import TrainConfig

ALGOS = ("ppo", "sac")
RUN_FILE = "run.json"
SESSIONS_FILE = "sessions.json"
"""One entry per training session of a run (steps, wall time, steps/s, how it ended)."""
CHECKPOINT_DIR = "checkpoints"
LOCK_FILE = ".lock"


def env_short(env_id: str) -> str:
    """``airship_gym/PVTOLTrack-v0`` -> ``pvtoltrack``."""
    return env_id.split("/")[-1].split("-")[0].lower()


def default_out(cfg: TrainConfig) -> Path:
    """A new run's directory when none is given: ``runs/<algo>[-res-<baseline>]-<env>-s<seed>``."""
    tag = f"-res-{cfg.residual['baseline']}" if cfg.residual else ""
    return Path("runs") / f"{cfg.algo}{tag}-{env_short(cfg.env_id)}-s{cfg.seed}"


def saved_config(run_dir: str | Path) -> TrainConfig:
    """The config of the run in ``run_dir`` (its ``run.json``), to resume it."""
    if not (Path(run_dir) / RUN_FILE).is_file():
        raise ValueError(f"--resume {str(run_dir)!r}: no {RUN_FILE} there")
    return TrainConfig.from_dict(read_json(Path(run_dir) / RUN_FILE, "run config"))


def run_status(run_dir: str | Path, total_timesteps: int | None = None) -> str:
    """``"complete"`` (final model with the budget reached), ``"partial"`` or ``"new"``."""
    run_dir = Path(run_dir)
    if not (run_dir / RUN_FILE).is_file():
        return "new"
    meta_file = metadata_path(run_dir / MODEL_FILE)
    if meta_file.is_file():
        try:
            meta = read_json(meta_file)
        except ValueError:
            return "partial"
        target = total_timesteps
        if target is None:
            target = read_json(run_dir / RUN_FILE).get("total_timesteps", 0)
        if meta.get("num_timesteps", 0) >= int(target):
            return "complete"
    return "partial"


def _model_metadata(cfg: TrainConfig) -> dict[str, Any]:
    return {"algo": cfg.algo, "env_id": cfg.env_id, "env_kwargs": cfg.env_kwargs,
            "seed": cfg.seed, "residual": cfg.residual, "total_timesteps": cfg.total_timesteps}


def _make_venv(cfg: TrainConfig, seed: int):
    from stable_baselines3.common.env_util import make_vec_env

    import airship_gym  # noqa: F401  (registers the envs)
    from train.run.residual import ResidualActionWrapper

    wrapper, wrapper_kwargs = None, None
    if cfg.residual:
        wrapper = ResidualActionWrapper
        wrapper_kwargs = {"baseline": cfg.residual["baseline"], "scale": cfg.residual["scale"],
                          "penalty": cfg.residual.get("penalty", 0.0),
                          "gate": cfg.residual.get("gate"), "units": cfg.residual.get("units"),
                          **cfg.residual.get("options", {})}
    return make_vec_env(cfg.env_id, n_envs=cfg.n_envs, seed=seed, env_kwargs=cfg.env_kwargs,
                        wrapper_class=wrapper, wrapper_kwargs=wrapper_kwargs)


def zero_action_layer(model: Any) -> None:
    """Zero the weights and bias of the policy's action output (PPO's ``action_net``, SAC's
    ``actor.mu``): the deterministic action is 0 for every observation, so a residual policy
    starts as exactly its baseline (``residual_action(base, 0) == base``)."""
    import torch

    layer = getattr(model.policy, "action_net", None)
    if layer is None:
        layer = model.actor.mu
    with torch.no_grad():
        layer.weight.zero_()
        layer.bias.zero_()


def _build_model(cfg: TrainConfig, run_dir: Path, checkpoint: Path | None):
    import stable_baselines3 as sb3
    from stable_baselines3.common.vec_env import VecNormalize

    from train.run.config import sb3_kwargs

    cls = getattr(sb3, cfg.algo.upper())
    tb = str(run_dir / "tb")
    if checkpoint is None:
        venv = _make_venv(cfg, cfg.seed)
        if cfg.normalize:
            nk = {"gamma": cfg.algo_kwargs.get("gamma", 0.99), **cfg.normalize_kwargs}
            venv = VecNormalize(venv, **nk)
        model = cls(cfg.policy, venv, seed=cfg.seed, device="cpu", tensorboard_log=tb,
                    verbose=0, **sb3_kwargs(cfg))
        if cfg.residual and cfg.residual.get("zero_init", True):
            zero_action_layer(model)
        return model, False
    meta = read_json(metadata_path(checkpoint), "checkpoint metadata")
    venv = _make_venv(cfg, cfg.seed + int(meta["num_timesteps"]))  # fresh episodes on resume
    if meta.get("vecnormalize"):
        venv = VecNormalize.load(str(checkpoint.parent / meta["vecnormalize"]), venv)
        venv.training = True
    model = cls.load(str(checkpoint), env=venv, device="cpu", tensorboard_log=tb)
    if meta.get("replay_buffer") and hasattr(model, "load_replay_buffer"):
        model.load_replay_buffer(str(checkpoint.parent / meta["replay_buffer"]))
    return model, True


def _record_session(run_dir: Path, entry: dict[str, Any]) -> None:
    path = run_dir / SESSIONS_FILE
    sessions = read_json(path, "sessions").get("sessions", []) if path.is_file() else []
    atomic_write_json(path, {"sessions": [*sessions, entry]})


def read_sessions(run_dir: str | Path) -> list[dict[str, Any]]:
    """The recorded training sessions of a run (empty when none)."""
    path = Path(run_dir) / SESSIONS_FILE
    return read_json(path, "sessions").get("sessions", []) if path.is_file() else []


def run_lock(run_dir: Path) -> Any:
    """The exclusive lock of a run directory (``with run_lock(d):``); ``ValueError`` at once
    when another training holds it."""
    import contextlib

    from filelock import FileLock, Timeout

    lock = FileLock(str(run_dir / LOCK_FILE), timeout=0)

    @contextlib.contextmanager
    def held() -> Any:
        try:
            lock.acquire()
        except Timeout:
            raise ValueError(f"{run_dir} is in use by another training ({run_dir / LOCK_FILE} "
                             "is locked); wait for it or choose another --out") from None
        try:
            yield
        finally:
            lock.release()

    return held()


def train(cfg: TrainConfig, run_dir: str | Path, resume: bool = False,
          progress_bar: bool = True, verbose: int = 0, trial: Any = None) -> dict[str, Any]:
    """Run (or continue) training; returns a summary with ``status`` and ``exit_code``.

    Holds the run directory's lock throughout (:func:`run_lock`). With an Optuna ``trial``
    every evaluation is reported to it and a pruned run ends with status ``"pruned"`` (no
    final model).
    """
    run_dir = Path(run_dir)
    run_dir.mkdir(parents=True, exist_ok=True)
    with run_lock(run_dir):
        return _train_locked(cfg, run_dir, resume, progress_bar, verbose, trial)


def _train_locked(cfg: TrainConfig, run_dir: Path, resume: bool, progress_bar: bool,
                  verbose: int, trial: Any) -> dict[str, Any]:
    """:func:`train` with the run directory's lock held."""
    import torch
    from stable_baselines3.common.callbacks import CallbackList

    from train.run.callbacks import (
        AtomicCheckpointCallback,
        SharedMetricsEvalCallback,
        SignalStop,
        StopOnSignalCallback,
        latest_checkpoint,
        save_model_files,
    )

    torch.set_num_threads(cfg.torch_threads)
    if not resume and run_status(run_dir) != "new":
        raise ValueError(f"{run_dir} already holds a run; pass --resume {run_dir} to continue it")
    if resume:
        atomic_write_json(run_dir / RUN_FILE, cfg.to_dict())
    if resume and run_status(run_dir, cfg.total_timesteps) == "complete":
        meta = read_json(metadata_path(run_dir / MODEL_FILE))
        return {"status": "complete", "exit_code": 0, "run_dir": str(run_dir),
                "num_timesteps": meta["num_timesteps"], "steps_per_second": None}
    checkpoint = latest_checkpoint(run_dir / CHECKPOINT_DIR) if resume else None
    metadata = _model_metadata(cfg)
    stop = SignalStop()
    model = evaluator = None
    try:  # the model, its envs and the evaluation env, before any file of the run is written
        model, resumed = _build_model(cfg, run_dir, checkpoint)
        evaluator = SharedMetricsEvalCallback(
            cfg.env_id, {**cfg.env_kwargs, **cfg.eval_env_kwargs},
            list(range(cfg.eval_seed, cfg.eval_seed + cfg.eval_episodes)),
            max(cfg.eval_freq // cfg.n_envs, 1), run_dir, metadata, cfg.residual, stop,
            window=cfg.eval_window, verbose=verbose, trial=trial,
        )
    except (TypeError, ValueError, AssertionError, RuntimeError, MemoryError) as exc:
        # SB3's and torch's checks of the values (a layer too large to allocate)
        stop.close()
        for built in (model.get_env() if model else None,
                      evaluator.raw_eval_env if evaluator else None):
            if built is not None:
                built.close()
        raise ValueError(f"the configuration is refused: {type(exc).__name__}: {exc}") from None
    if not resume:  # only a configuration that built is saved (nothing blocks a retry)
        atomic_write_json(run_dir / RUN_FILE, cfg.to_dict())
    start_steps = int(model.num_timesteps)
    ckpt = AtomicCheckpointCallback(
        max(cfg.checkpoint_freq // cfg.n_envs, 1), run_dir / CHECKPOINT_DIR, metadata,
        save_replay_buffer=hasattr(model, "replay_buffer"),
    )
    t0 = time.monotonic()
    try:
        remaining = max(cfg.total_timesteps - start_steps, 0)  # 0: just finalize
        model.learn(remaining, callback=CallbackList([ckpt, evaluator, StopOnSignalCallback(stop)]),
                    progress_bar=progress_bar, reset_num_timesteps=not resumed,
                    tb_log_name="run")
        elapsed = time.monotonic() - t0
        ckpt.save_checkpoint()
        steps = int(model.num_timesteps) - start_steps
        summary: dict[str, Any] = {
            "run_dir": str(run_dir), "num_timesteps": int(model.num_timesteps),
            "steps_this_session": steps,
            "steps_per_second": steps / elapsed if elapsed > 0 else None,
        }
        if stop.requested:
            summary.update(status="interrupted", exit_code=128 + int(stop.signum))
        elif evaluator.pruned:
            summary.update(status="pruned", exit_code=0, final_eval=evaluator.rows[-1])
        else:
            if not evaluator.rows or evaluator.rows[-1]["timesteps"] < model.num_timesteps:
                evaluator.evaluate_now()
            save_model_files(model, run_dir / MODEL_FILE, {**metadata, "complete": True})
            summary.update(status="complete", exit_code=0,
                           final_eval=evaluator.rows[-1] if evaluator.rows else {})
        _record_session(run_dir, {"start_steps": start_steps, "wall_time_s": elapsed,
                                  **{k: summary[k] for k in ("num_timesteps", "status",
                                                             "steps_per_second")}})
        return summary
    finally:
        stop.close()
        model.get_env().close()
        evaluator.raw_eval_env.close()
