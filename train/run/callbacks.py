"""SB3 callbacks of a training run: shared-metric evaluation, atomic checkpoints, signals.

* :class:`SharedMetricsEvalCallback` -- an ``EvalCallback`` whose evaluation is
  :mod:`airship_gym.evaluation` on the raw env (the model wrapped as the same
  :class:`~airship_gym.models.ModelPolicy` the comparison uses) over a fixed seed set, so the
  learning curve (``learning_curve.csv``: timesteps -> headline metric) is in the table's units.
* :class:`AtomicCheckpointCallback` -- a ``CheckpointCallback`` (model, VecNormalize, replay
  buffer) whose files are written temp + ``os.replace`` and committed by a metadata JSON
  written last; old checkpoints are pruned.
* :class:`SharedMetricsZooCallback` -- the same evaluation built as RL Zoo builds a
  ``callback:`` of a hyperparameter file: from keyword arguments only (env id and env kwargs
  are read from the training env).
* :class:`SignalStop` -- SIGINT/SIGTERM set a flag; training stops at the next step so the
  caller can checkpoint and exit (a second signal aborts at once).
"""

from __future__ import annotations

import csv
import io
import math
import re
import signal
import threading
import time
from pathlib import Path
from typing import Any

import gymnasium as gym
import numpy as np
from stable_baselines3.common.callbacks import BaseCallback, CheckpointCallback, EvalCallback

from airship_gym.comparison import LEARNING_CURVE_FILE, read_learning_curve, score_episode
from airship_gym.evaluation import run_episode
from airship_gym.models import ModelPolicy, ResidualGate, metadata_path
from airship_gym.output import atomic_path, atomic_write_json

CHECKPOINT_PREFIX = "ckpt"
CURVE_FIELDS = (
    "timesteps", "wall_time_s", "metric", "metric_std", "failure_rate", "episode_return",
    "episodes",
)
_CKPT_RE = re.compile(rf"^{CHECKPOINT_PREFIX}_(\d+)_steps\.json$")


def save_model_files(
    model: Any,
    model_path: Path,
    metadata: dict[str, Any],
    vecnormalize_path: Path | None = None,
    replay_buffer_path: Path | None = None,
) -> dict[str, Any]:
    """Save model (+ VecNormalize, + replay buffer) atomically, then the metadata JSON.

    The metadata is written last, so its presence means the whole set is on disk. Returns it.
    """
    model_path = Path(model_path)
    with atomic_path(model_path) as tmp:
        model.save(tmp)
    meta = {**metadata, "num_timesteps": int(model.num_timesteps), "vecnormalize": None,
            "replay_buffer": None}
    vecnorm = model.get_vec_normalize_env()
    if vecnorm is not None:
        vn = vecnormalize_path or model_path.with_name(f"{model_path.stem}_vecnormalize.pkl")
        with atomic_path(vn) as tmp:
            vecnorm.save(tmp)
        meta["vecnormalize"] = vn.name
    if replay_buffer_path is not None and getattr(model, "replay_buffer", None) is not None:
        with atomic_path(replay_buffer_path) as tmp:
            model.save_replay_buffer(tmp)
        meta["replay_buffer"] = Path(replay_buffer_path).name
    atomic_write_json(metadata_path(model_path), meta)
    return meta


def trial_value(row: dict[str, float], lower_is_better: bool = True) -> float:
    """An evaluation row as one number for Optuna: the headline metric when no episode
    failed, else infinitely bad (``inf``, or ``-inf`` for a higher-is-better metric)."""
    if row["failure_rate"] == 0:
        return row["metric"]
    return math.inf if lower_is_better else -math.inf


def checkpoint_steps(checkpoint_dir: Path) -> list[int]:
    """Timesteps of the committed checkpoints in ``checkpoint_dir``, ascending."""
    if not Path(checkpoint_dir).is_dir():
        return []
    steps = []
    for p in Path(checkpoint_dir).iterdir():
        m = _CKPT_RE.match(p.name)
        if m and p.with_suffix(".zip").is_file():
            steps.append(int(m.group(1)))
    return sorted(steps)


def latest_checkpoint(checkpoint_dir: Path) -> Path | None:
    """The zip of the newest committed checkpoint, or None."""
    steps = checkpoint_steps(checkpoint_dir)
    if not steps:
        return None
    return Path(checkpoint_dir) / f"{CHECKPOINT_PREFIX}_{steps[-1]}_steps.zip"


class SignalStop:
    """Turn SIGINT/SIGTERM into a stop request (``signum`` set); restore on :meth:`close`."""

    def __init__(self) -> None:
        self.signum: int | None = None
        self._previous: dict[int, Any] = {}
        if threading.current_thread() is not threading.main_thread():
            return  # signals reach the main thread only (e.g. a Ray or Optuna worker thread)
        for sig in (signal.SIGINT, signal.SIGTERM):
            self._previous[sig] = signal.signal(sig, self._handle)

    def _handle(self, signum: int, frame: Any) -> None:
        if self.signum is not None:  # second signal: stop now
            self.close()
            raise KeyboardInterrupt
        self.signum = signum

    @property
    def requested(self) -> bool:
        return self.signum is not None

    def close(self) -> None:
        for sig, handler in self._previous.items():
            signal.signal(sig, handler)
        self._previous = {}


class StopOnSignalCallback(BaseCallback):
    """Ends ``learn`` at the next env step once :class:`SignalStop` caught a signal."""

    def __init__(self, stop: SignalStop) -> None:
        super().__init__()
        self.stop = stop

    def _on_step(self) -> bool:
        return not self.stop.requested


class AtomicCheckpointCallback(CheckpointCallback):
    """SB3's ``CheckpointCallback`` with atomic files, a commit marker and pruning.

    Files per checkpoint (SB3 names): ``ckpt_<N>_steps.zip``, ``ckpt_vecnormalize_<N>_steps.pkl``,
    ``ckpt_replay_buffer_<N>_steps.pkl`` and the metadata ``ckpt_<N>_steps.json`` last.
    ``keep`` newest checkpoints are kept.
    """

    def __init__(
        self,
        save_freq: int,
        save_path: str | Path,
        metadata: dict[str, Any],
        save_replay_buffer: bool = False,
        keep: int = 2,
        verbose: int = 0,
    ) -> None:
        super().__init__(save_freq, str(save_path), CHECKPOINT_PREFIX, save_replay_buffer,
                         True, verbose)
        self.metadata = metadata
        self.keep = keep

    def save_checkpoint(self) -> Path:
        """Save a checkpoint at the current timestep (no-op if it exists); return its zip."""
        Path(self.save_path).mkdir(parents=True, exist_ok=True)
        model_path = Path(self._checkpoint_path(extension="zip"))
        if metadata_path(model_path).is_file():
            return model_path
        save_model_files(
            self.model,
            model_path,
            self.metadata,
            vecnormalize_path=Path(self._checkpoint_path("vecnormalize_", extension="pkl")),
            replay_buffer_path=(Path(self._checkpoint_path("replay_buffer_", extension="pkl"))
                                if self.save_replay_buffer else None),
        )
        if self.verbose >= 2:
            print(f"Saving model checkpoint to {model_path}")
        self._prune()
        return model_path

    def _prune(self) -> None:
        for steps in checkpoint_steps(Path(self.save_path))[: -self.keep]:
            base = Path(self.save_path)
            (base / f"{CHECKPOINT_PREFIX}_{steps}_steps.json").unlink(missing_ok=True)
            for kind, ext in (("", "zip"), ("vecnormalize_", "pkl"), ("replay_buffer_", "pkl")):
                (base / f"{CHECKPOINT_PREFIX}_{kind}{steps}_steps.{ext}").unlink(missing_ok=True)

    def _on_step(self) -> bool:
        if self.n_calls % self.save_freq == 0:
            self.save_checkpoint()
        return True


class SharedMetricsEvalCallback(EvalCallback):
    """``EvalCallback`` scored by :mod:`airship_gym.evaluation` on fixed seeds.

    Every ``eval_freq`` calls (and once at the start of a fresh run) the current model --
    with the live ``VecNormalize`` statistics and, for a residual run, its baseline -- plays
    ``len(seeds)`` episodes of the raw env; the headline metric (lower is better), failure
    rate and return are appended to ``learning_curve.csv`` and TensorBoard (``eval/*``). The
    best model (fewest failures, then lowest metric) is saved as ``best_model.zip``. On
    resume, rows past the resumed timestep are dropped and the best score is restored.
    ``out_dir=None`` writes no file. With an Optuna ``trial`` each evaluation is reported to
    it (:func:`trial_value`) and training stops once the trial's pruner says so (``pruned``).
    """

    def __init__(
        self,
        env_id: str,
        env_kwargs: dict[str, Any],
        seeds: list[int],
        eval_freq: int,
        out_dir: Path | None,
        metadata: dict[str, Any],
        residual: dict[str, Any] | None = None,
        stop: SignalStop | None = None,
        window: tuple[float, float] | None = None,
        verbose: int = 0,
        trial: Any = None,
    ) -> None:
        from airship_gym.suites import headline

        self.raw_eval_env = gym.make(env_id, **env_kwargs)
        super().__init__(self.raw_eval_env, n_eval_episodes=len(seeds), eval_freq=eval_freq,
                         best_model_save_path=None if out_dir is None else str(out_dir),
                         deterministic=True, verbose=verbose, warn=False)
        self.seeds = list(seeds)
        self.out_dir = None if out_dir is None else Path(out_dir)
        self.trial = trial
        self.pruned = False
        self.metadata = metadata
        self.residual = residual
        self.stop = stop
        self.window = window
        self.headline = headline(env_id)
        self._sign = 1.0 if self.headline.lower_is_better else -1.0
        self.curve_path = None if self.out_dir is None else self.out_dir / LEARNING_CURVE_FILE
        self.rows: list[dict[str, float]] = []
        self.best_score: tuple[float, float] = (np.inf, np.inf)
        self._t0 = time.monotonic()
        self._wall_offset = 0.0

    def _init_callback(self) -> None:  # the eval env is raw on purpose: no type warning
        if self.out_dir is None:
            return
        self.out_dir.mkdir(parents=True, exist_ok=True)
        resumed = int(self.model.num_timesteps)
        self.rows = [r for r in read_learning_curve(self.curve_path) if r["timesteps"] <= resumed]
        for r in self.rows:
            self.best_score = min(self.best_score, (r["failure_rate"], self._sign * r["metric"]))
        self._wall_offset = self.rows[-1]["wall_time_s"] if self.rows else 0.0
        self._t0 = time.monotonic()

    def _on_training_start(self) -> None:
        if not self.rows:
            self.evaluate_now()

    def policy(self) -> ModelPolicy:
        """The model as the evaluator's policy, with the live observation statistics."""
        baseline, scale, gate, units = None, 1.0, None, None
        if self.residual:
            from baselines import make_baseline

            baseline = make_baseline(self.residual["baseline"], self.raw_eval_env,
                                     **self.residual.get("options", {}))
            scale = self.residual["scale"]
            gate = ResidualGate.from_settings(self.residual.get("gate"))
            units = self.residual.get("units")
        policy = ModelPolicy(self.model, self.model.get_vec_normalize_env(), baseline, scale,
                             gate=gate, units=units)
        if units is not None:
            policy.sync_actuators(self.raw_eval_env)
        return policy

    def evaluate_now(self) -> dict[str, float] | None:
        """Run the seed set now; record and return the row (None if a stop cut it short)."""
        policy = self.policy()
        episodes = []
        for seed in self.seeds:
            if self.stop is not None and self.stop.requested:
                return None
            rec = run_episode(self.raw_eval_env, policy, seed=seed, deterministic=True)
            episodes.append(score_episode(self.raw_eval_env, rec, self.window))
        key, fail = self.headline.metric, self.headline.failure
        values = np.array([e[key] for e in episodes], dtype=float)
        row = {
            "timesteps": float(self.num_timesteps),
            "wall_time_s": self._wall_offset + time.monotonic() - self._t0,
            "metric": float(np.mean(values)),
            "metric_std": float(np.std(values)),
            "failure_rate": float(np.mean([bool(e.get(fail, False)) for e in episodes])),
            "episode_return": float(np.mean([e["episode_return"] for e in episodes])),
            "episodes": float(len(episodes)),
        }
        self.rows.append(row)
        self._write_curve()
        self.last_mean_reward = row["episode_return"]
        for k in ("metric", "failure_rate", "episode_return"):
            self.logger.record(f"eval/{key if k == 'metric' else k}", row[k])
        score = (row["failure_rate"], self._sign * row["metric"])
        if score < self.best_score:
            self.best_score = score
            self.best_mean_reward = row["episode_return"]
            if self.out_dir is not None:
                save_model_files(self.model, self.out_dir / "best_model.zip",
                                 {**self.metadata, "selected_by": key})
        if self.verbose >= 1:
            print(f"eval t={self.num_timesteps}: {key}={row['metric']:.4g} "
                  f"fail={row['failure_rate']:.2f}")
        return row

    def _report(self, row: dict[str, float]) -> bool:
        """Report ``row`` to the trial (:func:`trial_value`); False when the pruner stops it."""
        self.trial.report(trial_value(row, self.headline.lower_is_better),
                          int(row["timesteps"]))
        self.pruned = bool(self.trial.should_prune())
        return not self.pruned

    def _write_curve(self) -> None:
        if self.curve_path is None:
            return
        buf = io.StringIO()
        writer = csv.DictWriter(buf, fieldnames=CURVE_FIELDS)
        writer.writeheader()
        for r in self.rows:
            writer.writerow({k: (int(r[k]) if k in ("timesteps", "episodes") else r[k])
                             for k in CURVE_FIELDS})
        with atomic_path(self.curve_path) as tmp:
            tmp.write_text(buf.getvalue(), encoding="utf-8")

    def _on_step(self) -> bool:
        if self.eval_freq > 0 and self.n_calls % self.eval_freq == 0:
            row = self.evaluate_now()
            if row is not None and self.trial is not None:
                return self._report(row)
        return True


class SharedMetricsZooCallback(BaseCallback):
    """:class:`SharedMetricsEvalCallback` as a ``callback:`` entry of an RL Zoo file.

    Zoo builds callbacks from keyword arguments only, before it knows the env, so the
    evaluation is built at training start from the training env: its id and kwargs, plus
    ``eval_env_kwargs``; a residual training env (``env_wrapper:``
    :class:`~train.run.residual.ResidualActionWrapper`) is scored with its baseline. Seeds are
    ``eval_seed .. eval_seed + eval_episodes - 1``; ``eval_freq`` counts env steps (divided by
    ``n_envs`` as zoo does); ``out_dir`` (default none) receives the learning curve.
    """

    def __init__(
        self,
        eval_freq: int = 10_000,
        eval_episodes: int = 3,
        eval_seed: int = 10_000,
        eval_env_kwargs: dict[str, Any] | None = None,
        eval_window: tuple[float, float] | list[float] | None = None,
        out_dir: str | None = None,
        verbose: int = 0,
    ) -> None:
        super().__init__(verbose)
        self.settings = {
            "eval_freq": int(float(eval_freq)), "eval_episodes": int(eval_episodes),
            "eval_seed": int(eval_seed), "eval_env_kwargs": dict(eval_env_kwargs or {}),
            "eval_window": tuple(eval_window) if eval_window else None,
        }
        self.out_dir = out_dir
        self.evaluation: SharedMetricsEvalCallback | None = None

    def _init_callback(self) -> None:
        from train.run.residual import ResidualActionWrapper

        env = self.training_env
        spec = env.get_attr("spec", [0])[0]
        s = self.settings
        residual = None
        if env.env_is_wrapped(ResidualActionWrapper, [0])[0]:
            residual = dict(env.get_attr("residual_settings", [0])[0])
        self.evaluation = SharedMetricsEvalCallback(
            spec.id, {**spec.kwargs, **s["eval_env_kwargs"]},
            list(range(s["eval_seed"], s["eval_seed"] + s["eval_episodes"])),
            max(s["eval_freq"] // env.num_envs, 1), None if self.out_dir is None else
            Path(self.out_dir), {"algo": type(self.model).__name__.lower(), "env_id": spec.id,
                                 "env_kwargs": dict(spec.kwargs), "residual": residual},
            residual, window=s["eval_window"], verbose=self.verbose)
        self.evaluation.init_callback(self.model)

    def _on_training_start(self) -> None:
        self.evaluation.on_training_start(self.locals, self.globals)

    def _on_step(self) -> bool:
        return self.evaluation.on_step()

    def _on_training_end(self) -> None:
        self.evaluation.raw_eval_env.close()
