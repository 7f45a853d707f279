"""Training configuration: RL Zoo hyperparameter files, CLI overrides, SB3 kwargs.

``train/hyperparams/{ppo,sac}.yml`` are RL Baselines3 Zoo files (zoo trains with them as
they are): one block per env id, and a ``default:`` block for any id without one (zoo's
convention, followed here). :func:`load_hyperparams` reads a block into flat keys
(:func:`train.run.zoo_format.flatten`: the SB3 constructor arguments plus the run keys of
:data:`RUN_KEYS`; evaluation settings come from the ``callback`` entry's arguments, a
residual from ``env_wrapper``) and adds ``train/hyperparams/run.yml``, the run keys zoo has
no name for (checkpoint cadence, residual options). ``-p key=value`` overrides any flat key
(values parsed as YAML; ``policy_kwargs.net_arch=[64,64]`` sets a nested key). Schedules are
written ``lin_3e-4`` (linear decay to 0, as zoo), activations by name.
"""

from __future__ import annotations

import math
from dataclasses import asdict, dataclass, field
from pathlib import Path
from typing import Any

import yaml

from airship_gym.arguments import Interval
from airship_gym.budget import scaled_cadence, scaled_count
from airship_gym.checks import MAX_EPISODES, check_env_kwargs
from airship_gym.output import parse_json_dict

HYPERPARAMS_DIR = Path(__file__).resolve().parents[1] / "hyperparams"
RUN_SETTINGS_FILE = HYPERPARAMS_DIR / "run.yml"
DEFAULT_BLOCK = "default"

RUN_KEYS = {
    "n_envs": 1,
    "n_timesteps": 100_000,
    "policy": "MlpPolicy",
    "normalize": False,
    "normalize_kwargs": {},
    "env_kwargs": {},
    "eval_freq": 10_000,
    "eval_episodes": 3,
    "eval_seed": 10_000,
    "eval_env_kwargs": {},
    "eval_window": None,
    "checkpoint_freq": 50_000,
    "residual_baseline": None,
    "residual_scale": 0.2,
    "residual_options": {},
    "residual_penalty": 0.0,
    "residual_zero_init": True,
    "residual_env_kwargs": {},
    "residual_gate": None,
    "residual_units": None,
}
"""Keys of a hyperparameter block that configure the run, not the SB3 constructor (defaults)."""

ACTIVATIONS = ("tanh", "relu", "elu", "leaky_relu", "gelu")

MAX_N_ENVS = 1000
"""Envs of a training run (each a Python env in SB3's ``DummyVecEnv``): 1000 6-DOF envs
take 0.5 GB and ~2 min to build, reset and step ten times (measured)."""
MAX_ROLLOUT = 1_000_000
"""Samples per rollout, ``n_steps * n_envs`` (a PPO rollout buffer: ~0.2 GB at the 6-DOF
env's 30 observations)."""
MAX_BUFFER_SIZE = 5_000_000
"""Transitions of SAC's replay buffer (up to 272 bytes each: 1.4 GB, written whole to each
checkpoint)."""
MAX_TIMESTEPS = 10**10
"""A run's training budget (memory does not grow with it: SAC's buffer has ``buffer_size``
rows; 1e10 steps is weeks at the measured 70-5000 steps/s)."""
UNBOUNDED = 10**12
"""The upper end of a count whose size costs no memory (e.g. ``eval_freq``)."""

INT_KEYS = {"n_steps": (1, MAX_ROLLOUT), "batch_size": (1, 100_000), "n_epochs": (1, 1000),
            "buffer_size": (1, MAX_BUFFER_SIZE), "learning_starts": (0, UNBOUNDED),
            "gradient_steps": (-1, 1000), "n_envs": (1, MAX_N_ENVS),
            "eval_freq": (1, UNBOUNDED), "eval_episodes": (1, MAX_EPISODES),
            "eval_seed": (0, 2**32 - 1), "checkpoint_freq": (1, UNBOUNDED),
            "n_timesteps": (1, MAX_TIMESTEPS), "target_update_interval": (1, UNBOUNDED),
            "sde_sample_freq": (-1, UNBOUNDED), "stats_window_size": (1, 1_000_000)}
"""Integer hyperparameters and run keys: their allowed [low, high] (``batch_size`` bounds
the memory of a gradient step, ``n_epochs`` and ``gradient_steps`` its time)."""
BOOL_KEYS = ("normalize_advantage", "use_sde", "use_sde_at_warmup", "optimize_memory_usage",
             "residual_zero_init")
"""Hyperparameters that are True or False."""
OBJECT_KEYS = ("action_noise", "replay_buffer_class", "rollout_buffer_class")
"""SB3 arguments that take Python objects: a hyperparameter file or ``-p`` leaves them null."""
TRAIN_FREQ_UNITS = ("step", "episode")
REAL_KEYS = {"learning_rate": (0.0, 1.0), "gamma": (0.0, 1.0), "gae_lambda": (0.0, 1.0),
             "clip_range": (0.0, 10.0), "ent_coef": (0.0, 10.0), "vf_coef": (0.0, 1e3),
             "max_grad_norm": (0.0, 1e6), "tau": (0.0, 1.0), "residual_scale": (0.0, 1.0),
             "residual_penalty": (0.0, 1e6)}
"""Real hyperparameters (``lin_X`` schedules and SAC's ``auto`` entropy allowed): [low,
high]."""


def check_hyperparameters(algo: str, hp: dict[str, Any]) -> None:
    """``ValueError`` naming a key of ``hp`` (flat keys: run keys and the SB3 constructor's)
    that SB3 does not take or whose value is out of range, before anything is built."""
    known = sb3_parameters(algo) | set(RUN_KEYS)
    unknown = sorted(set(hp) - known)
    if unknown:
        raise ValueError(f"unknown hyperparameter(s) {unknown} for {algo}; known: "
                         f"{sorted(known)}")
    for key, value in hp.items():
        if key in INT_KEYS:
            _check_int_key(key, value, *INT_KEYS[key])
        elif key in REAL_KEYS:
            _check_real_key(key, value, *REAL_KEYS[key])
        elif key in BOOL_KEYS and not isinstance(value, bool):
            raise ValueError(f"{key} must be true or false, got {value!r}")
        elif key in OBJECT_KEYS and value is not None:
            raise ValueError(f"{key} takes a Python object: it cannot be set here (only "
                             f"null), got {value!r}")
    if "train_freq" in hp:
        check_train_freq(hp["train_freq"])
    if hp.get("eval_window") is not None:
        Interval(strict=True).check("eval_window", hp["eval_window"])


def check_train_freq(value: Any) -> None:
    """``ValueError`` unless ``value`` is SB3's ``train_freq``: an integer >= 1 (steps) or
    ``[n, "step" | "episode"]`` with ``n >= 1``."""
    freq = value
    if isinstance(value, (list, tuple)):
        if len(value) != 2 or value[1] not in TRAIN_FREQ_UNITS:
            raise ValueError(f"train_freq must be an integer >= 1 or [n, 'step' | "
                             f"'episode'], got {value!r}")
        freq = value[0]
    _check_int_key("train_freq", freq, 1, UNBOUNDED)


def sb3_parameters(algo: str) -> set[str]:
    """The keyword arguments of SB3's ``algo`` class (not ``policy``/``env``)."""
    import inspect

    import stable_baselines3 as sb3

    params = set(inspect.signature(getattr(sb3, algo.upper())).parameters)
    return {p for p in params if not p.startswith("_")} - {"policy", "env"}


def _check_int_key(key: str, value: Any, low: int, high: int) -> None:
    number = isinstance(value, (int, float)) and not isinstance(value, bool)
    if not (number and math.isfinite(value) and float(value).is_integer()
            and low <= value <= high):
        raise ValueError(f"{key} must be an integer in [{low}, {_int_text(high)}], got "
                         f"{value!r}")


def _int_text(n: int) -> str:
    """``n`` as ``1e6`` when it is a power-of-ten multiple written exactly so, else digits."""
    short = f"{n:.0e}".replace("e+0", "e").replace("e+", "e")
    return short if n >= 10**6 and float(short) == n else str(n)


def _check_real_key(key: str, value: Any, low: float, high: float) -> None:
    if isinstance(value, str) and value.startswith("lin_"):
        text = value[4:]
    elif isinstance(value, str) and key == "ent_coef" and value.startswith("auto"):
        text = value[5:] or "1.0"
    else:
        text = value
    try:
        number = float(text) if not isinstance(text, bool) else None
    except (TypeError, ValueError):
        number = None
    if number is None or not low <= number <= high:
        raise ValueError(f"{key} must be a number in [{low:g}, {high:g}], got {value!r}")


def _read_yaml(file: Path) -> dict[str, Any]:
    try:
        return yaml.safe_load(file.read_text(encoding="utf-8")) or {}
    except (OSError, yaml.YAMLError) as exc:
        raise ValueError(f"hyperparameter file {str(file)!r} is unreadable: {exc}") from None


def env_block(table: dict[str, Any], env_id: str, where: str) -> dict[str, Any]:
    """The block of ``env_id`` in ``table``, else its ``default:`` block (RL Zoo's rule)."""
    if env_id in table:
        return dict(table[env_id] or {})
    if DEFAULT_BLOCK in table:
        return dict(table[DEFAULT_BLOCK] or {})
    raise ValueError(f"{where} has no block for {env_id!r} and no {DEFAULT_BLOCK!r} block "
                     f"(has: {sorted(table)}); add one or pass --hyperparams FILE")


def load_hyperparams(algo: str, env_id: str, path: str | Path | None = None) -> dict[str, Any]:
    """Flat keys of ``env_id``'s block in the zoo file ``path`` (default
    ``train/hyperparams/<algo>.yml``) with its run settings from ``run.yml``."""
    from train.run.zoo_format import flatten

    file = Path(path) if path else HYPERPARAMS_DIR / f"{algo}.yml"
    block = flatten(env_block(_read_yaml(file), env_id, file.name))
    settings = _read_yaml(RUN_SETTINGS_FILE).get(algo, {})
    extra = env_block(settings, env_id, f"{RUN_SETTINGS_FILE.name} [{algo}]") if settings else {}
    return {**extra, **block}


def parse_overrides(items: list[str] | None) -> dict[str, Any]:
    """``["a=1", "policy_kwargs.net_arch=[64,64]"]`` -> nested dict (values parsed as YAML)."""
    out: dict[str, Any] = {}
    for item in items or []:
        key, sep, text = item.partition("=")
        if not sep or not key:
            raise ValueError(f"-p expects key=value, got {item!r}")
        try:
            value = yaml.safe_load(text)
        except yaml.YAMLError as exc:
            raise ValueError(f"-p {key}: value {text!r} is not valid YAML: {exc}") from None
        node = out
        *parents, leaf = key.split(".")
        for part in parents:
            node = node.setdefault(part, {})
        node[leaf] = value
    return out


def deep_merge(base: dict[str, Any], extra: dict[str, Any]) -> dict[str, Any]:
    """``base`` updated by ``extra``, merging nested dicts."""
    out = dict(base)
    for k, v in extra.items():
        nested = isinstance(v, dict) and isinstance(out.get(k), dict)
        out[k] = deep_merge(out[k], v) if nested else v
    return out


@dataclass
class TrainConfig:
    """Everything a run needs; saved as ``run.json`` so ``--resume`` rebuilds it exactly."""

    algo: str
    env_id: str
    seed: int = 0
    total_timesteps: int = 100_000
    n_envs: int = 1
    env_kwargs: dict[str, Any] = field(default_factory=dict)
    policy: str = "MlpPolicy"
    algo_kwargs: dict[str, Any] = field(default_factory=dict)
    normalize: bool = False
    normalize_kwargs: dict[str, Any] = field(default_factory=dict)
    eval_freq: int = 10_000
    eval_episodes: int = 3
    eval_seed: int = 10_000
    eval_env_kwargs: dict[str, Any] = field(default_factory=dict)
    eval_window: tuple[float, float] | None = None
    checkpoint_freq: int = 50_000
    residual: dict[str, Any] | None = None
    torch_threads: int = 1

    def to_dict(self) -> dict[str, Any]:
        return asdict(self)

    @classmethod
    def from_dict(cls, data: dict[str, Any]) -> TrainConfig:
        names = set(cls.__dataclass_fields__)
        unknown = set(data) - names
        if unknown:
            raise ValueError(f"run config has unknown keys {sorted(unknown)}")
        data = dict(data)
        if data.get("eval_window"):
            data["eval_window"] = tuple(data["eval_window"])
        return cls(**data)


def build_config(
    algo: str,
    env_id: str,
    hyperparams: dict[str, Any],
    overrides: dict[str, Any] | None = None,
    *,
    seed: int = 0,
    timesteps: int | None = None,
    n_envs: int | None = None,
    env_kwargs: dict[str, Any] | None = None,
    residual_on: str | None = None,
    short_run: bool = True,
) -> TrainConfig:
    """Merge YAML block, ``-p`` overrides and explicit flags (flags win) into a config;
    ``short_run``: apply ``AIRSHIP_GYM_BUDGET_SCALE`` (a caller that scales the budget
    itself, as the benchmark's plan does, passes False)."""
    hp = deep_merge(hyperparams, overrides or {})
    check_hyperparameters(algo, hp)
    run = {k: hp.pop(k, default) for k, default in RUN_KEYS.items()}
    residual = None
    residual_on = residual_on or run["residual_baseline"]
    base_env_kwargs = run["env_kwargs"] or {}
    if residual_on:  # the residual's training env (e.g. randomized plants) over the block's
        base_env_kwargs = deep_merge(base_env_kwargs, run["residual_env_kwargs"] or {})
    merged_env_kwargs = deep_merge(base_env_kwargs, env_kwargs or {})
    if residual_on:
        residual = {
            "baseline": residual_on,
            "scale": float(run["residual_scale"]),
            "options": dict(run["residual_options"] or {}),
        }
        if run["residual_penalty"]:  # checked (>= 0) by the wrapper, the one place that uses it
            residual["penalty"] = float(run["residual_penalty"])
        if run["residual_gate"] is not None:
            residual["gate"] = dict(run["residual_gate"])
        if run["residual_units"] is not None:  # checked by the wrapper
            residual["units"] = [float(u) for u in run["residual_units"]]
        if not run["residual_zero_init"]:  # default: the policy starts as its baseline
            residual["zero_init"] = False
    total = check_timesteps(timesteps if timesteps is not None else run["n_timesteps"])
    if short_run:  # AIRSHIP_GYM_BUDGET_SCALE (airship_gym.budget); unset: total as it is
        total = scaled_count(total)
    n = int(n_envs if n_envs is not None else run["n_envs"])
    if not 1 <= n <= MAX_N_ENVS:
        raise ValueError(f"--n-envs / n_envs must be an integer in [1, {MAX_N_ENVS}], got {n}")
    rollout = int(hp.get("n_steps", 1)) * n
    if rollout > MAX_ROLLOUT:
        raise ValueError(f"n_steps * n_envs must be at most {_int_text(MAX_ROLLOUT)} samples "
                         f"per rollout, got {hp.get('n_steps', 1)} * {n} = {rollout}")
    return TrainConfig(
        algo=algo,
        env_id=env_id,
        seed=int(seed),
        total_timesteps=total,
        n_envs=n,
        env_kwargs=merged_env_kwargs,
        policy=str(run["policy"]),
        algo_kwargs=hp,
        normalize=bool(run["normalize"]),
        normalize_kwargs=dict(run["normalize_kwargs"] or {}),
        eval_freq=scaled_cadence(int(float(run["eval_freq"])), total) if short_run
        else int(float(run["eval_freq"])),
        eval_episodes=int(run["eval_episodes"]),
        eval_seed=int(run["eval_seed"]),
        eval_env_kwargs=dict(run["eval_env_kwargs"] or {}),
        eval_window=tuple(float(t) for t in run["eval_window"]) if run["eval_window"] else None,
        checkpoint_freq=scaled_cadence(int(float(run["checkpoint_freq"])), total) if short_run
        else int(float(run["checkpoint_freq"])),
        residual=residual,
    )


def new_run_config(
    algo: str,
    env_id: str,
    *,
    seed: int = 0,
    timesteps: float | None = None,
    n_envs: int | None = None,
    env_kwargs: str | None = None,
    residual_on: str | None = None,
    hyperparams: str | Path | None = None,
    params: list[str] | None = None,
) -> TrainConfig:
    """A new run's config from ``airship-gym train``'s values: the env id checked first, then
    the block of the zoo file ``hyperparams`` (default the shipped one), the ``-p`` strings
    ``params``, the JSON object ``env_kwargs`` and the flags (:func:`build_config`); the env
    kwargs the run will build its envs with are checked before anything is built."""
    check_env_kwargs("--env-kwargs", env_id, {})  # the id first
    hp = load_hyperparams(algo, env_id, hyperparams)
    cfg = build_config(
        algo, env_id, hp, parse_overrides(params), seed=seed, timesteps=timesteps,
        n_envs=n_envs, env_kwargs=parse_json_dict("--env-kwargs", env_kwargs),
        residual_on=residual_on,
    )
    # the YAML block's env kwargs merged with the flag's, as the run will build its envs
    check_env_kwargs("--env-kwargs", env_id, cfg.env_kwargs)
    if cfg.eval_env_kwargs:
        check_env_kwargs("-p eval_env_kwargs", env_id, {**cfg.env_kwargs, **cfg.eval_env_kwargs})
    return cfg


def check_timesteps(value: float) -> int:
    """A training budget as an int in [1, :data:`MAX_TIMESTEPS`], else ``ValueError``."""
    total = float(value)
    if not 1 <= total <= MAX_TIMESTEPS:
        raise ValueError(f"--timesteps / n_timesteps must be in [1, {_int_text(MAX_TIMESTEPS)}]"
                         f", got {total:g}")
    return int(total)


def linear_schedule(initial: float):
    """SB3 schedule decaying linearly from ``initial`` (progress 1) to 0 (progress 0)."""

    def schedule(progress_remaining: float) -> float:
        return progress_remaining * initial

    return schedule


def _value(v: Any) -> Any:
    if isinstance(v, str) and v.startswith("lin_"):
        return linear_schedule(float(v[4:]))
    return v


def sb3_kwargs(cfg: TrainConfig) -> dict[str, Any]:
    """Constructor kwargs for the SB3 algorithm (schedules and activations resolved)."""
    import torch.nn as nn

    kwargs = {k: _value(v) for k, v in cfg.algo_kwargs.items()}
    for k in ("buffer_size", "learning_starts", "n_steps", "batch_size", "train_freq"):
        if isinstance(kwargs.get(k), float):
            kwargs[k] = int(kwargs[k])
    from train.run.zoo_format import python_value

    # zoo's spelling also from -p policy_kwargs="dict(...)"
    policy_kwargs = dict(python_value(kwargs.pop("policy_kwargs", None)) or {})
    act = policy_kwargs.get("activation_fn")
    if isinstance(act, str):
        classes = {"tanh": nn.Tanh, "relu": nn.ReLU, "elu": nn.ELU,
                   "leaky_relu": nn.LeakyReLU, "gelu": nn.GELU}
        if act not in classes:
            raise ValueError(f"activation_fn must be one of {ACTIVATIONS}, got {act!r}")
        policy_kwargs["activation_fn"] = classes[act]
    if policy_kwargs:
        kwargs["policy_kwargs"] = policy_kwargs
    return kwargs
