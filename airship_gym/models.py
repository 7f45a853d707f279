"""Saved stable-baselines3 models as :class:`airship_gym.policy.Policy` objects.

A trained model is scored by the same evaluator as a baseline, on the *raw* env: the
:class:`ModelPolicy` returned by :func:`load_model_policy` applies the saved ``VecNormalize``
observation statistics (``training=False``, ``norm_reward=False``) and, for a residual model,
adds the agent's correction to its baseline's action exactly as the training wrapper did
(:func:`residual_action`, the one definition both use).

Files of a model ``DIR/NAME.zip`` (written by ``airship-gym train``, each atomically):

* ``NAME.zip`` -- the SB3 model;
* ``NAME.json`` -- metadata written last (its presence marks the set complete): ``algo``,
  ``env_id``, ``env_kwargs``, ``num_timesteps``, ``vecnormalize`` (file name or null),
  ``replay_buffer`` (checkpoints of off-policy runs), ``residual`` (null or
  ``{"baseline", "scale", "options"}``);
* the ``VecNormalize`` pickle named in the metadata.

A model saved by RL Baselines3 Zoo (``logs/ALGO/ENV_N/ENV.zip`` with ``ENV/vecnormalize.pkl``,
``ENV/config.yml`` and ``ENV/args.yml`` beside it, ``ENV`` the id with ``/`` as ``-``) loads
the same way: :func:`zoo_metadata` reads that folder into the metadata above, and a zoo run
directory resolves to its ``ENV.zip``.
"""

from __future__ import annotations

import os
import pickle
from pathlib import Path
from typing import Any, NamedTuple

import numpy as np

from airship_gym.output import read_json

ALGORITHMS = ("ppo", "sac")
MODEL_FILE = "model.zip"
"""Name of the final model inside a run directory (``load_model_policy(DIR)`` loads it)."""


# --------------------------------------------------------------------------- metadata
def metadata_path(model_path: str | os.PathLike[str]) -> Path:
    """The metadata JSON next to a model zip (``model.zip`` -> ``model.json``)."""
    return Path(model_path).with_suffix(".json")


def resolve_model_path(path: str | os.PathLike[str]) -> Path:
    """A model zip from a zip path or a run directory (its ``model.zip``, or RL Zoo's
    ``ENV.zip`` beside its ``ENV/`` folder)."""
    p = Path(path)
    if p.is_dir():
        zoo = [z for z in sorted(p.glob("*.zip")) if (p / z.stem / ZOO_CONFIG).is_file()]
        p = p / MODEL_FILE if (p / MODEL_FILE).is_file() or not zoo else zoo[0]
    if not p.is_file():
        raise ValueError(f"policy {str(path)!r} is neither a baseline name nor a model file")
    return p


ZOO_CONFIG = "config.yml"
ZOO_RESIDUAL_WRAPPER = "train.run.residual.ResidualActionWrapper"
ZOO_EARLIER_RESIDUAL_WRAPPER = "train.residual.ResidualActionWrapper"
"""The wrapper's path in zoo configs of earlier versions, read as :data:`ZOO_RESIDUAL_WRAPPER`
(those models score with their baseline)."""


def _zoo_yaml(path: Path) -> dict[str, Any]:
    """A YAML file RL Zoo wrote (``yaml.dump`` of an ``OrderedDict``), as a plain dict."""
    import yaml

    class Loader(yaml.SafeLoader):
        pass

    def ordered(loader: yaml.SafeLoader, node: yaml.Node) -> dict[str, Any]:
        return dict(loader.construct_sequence(node.value[0], deep=True))

    Loader.add_constructor("tag:yaml.org,2002:python/object/apply:collections.OrderedDict",
                           ordered)
    try:
        return yaml.load(path.read_text(encoding="utf-8"), Loader=Loader) or {}
    except (OSError, yaml.YAMLError) as exc:
        raise ValueError(f"RL Zoo file {str(path)!r} is unreadable: {exc}") from None


def zoo_residual(env_wrapper: Any) -> dict[str, Any] | None:
    """The residual wrapper of a zoo ``env_wrapper:`` value: ``baseline``, ``scale``,
    ``penalty``, ``gate``, ``units`` and the baseline ``options`` (None without one)."""
    for item in env_wrapper if isinstance(env_wrapper, list) else [env_wrapper]:
        names = (ZOO_RESIDUAL_WRAPPER, ZOO_EARLIER_RESIDUAL_WRAPPER)
        name = next((n for n in names if isinstance(item, dict) and n in item), None)
        if name is not None:
            kw = dict(item[name] or {})
            return {"baseline": kw.pop("baseline"), "scale": float(kw.pop("scale", 0.2)),
                    "penalty": float(kw.pop("penalty", 0.0)), "gate": kw.pop("gate", None),
                    "units": kw.pop("units", None), "options": kw}
    return None


def zoo_metadata(model_path: Path) -> dict[str, Any] | None:
    """Our metadata for a model in RL Zoo's layout (None when ``model_path`` is not one)."""
    folder = model_path.parent / model_path.stem
    if not (folder / ZOO_CONFIG).is_file():
        return None
    config = _zoo_yaml(folder / ZOO_CONFIG)
    args = _zoo_yaml(folder / "args.yml") if (folder / "args.yml").is_file() else {}
    residual = zoo_residual(config.get("env_wrapper"))
    if residual:
        residual.pop("penalty")  # training only
    stats = folder / "vecnormalize.pkl"
    return {"algo": args.get("algo"), "env_id": args.get("env"),
            "env_kwargs": config.get("env_kwargs") or {}, "residual": residual,
            "vecnormalize": f"{folder.name}/{stats.name}" if stats.is_file() else None,
            "source": "rl_zoo3"}


def read_model_metadata(path: str | os.PathLike[str]) -> dict[str, Any]:
    """Metadata of a model (RL Zoo's folder read as such; empty for a bare SB3 zip)."""
    model_path = resolve_model_path(path)
    meta = metadata_path(model_path)
    if meta.is_file():
        return read_json(meta, "model metadata")
    return zoo_metadata(model_path) or {}


def policy_env_kwargs(
    path: str | os.PathLike[str], env_id: str, env_kwargs: dict[str, Any]
) -> dict[str, Any]:
    """``env_kwargs`` of a condition with the model's own values of the env's policy
    interface (its registry record's ``policy_interface``: control period, preview) taken
    from the training run's ``env_kwargs``: a learned policy acts as it was trained to."""
    from airship_gym.registry import ENVS

    record = ENVS.get(env_id)
    if record is None or not record.policy_interface:
        return dict(env_kwargs)
    trained = read_model_metadata(path).get("env_kwargs") or {}
    own = {k: trained[k] for k in record.policy_interface if k in trained}
    return {**env_kwargs, **own}


# --------------------------------------------------------------------------- policies
def action_half_ranges(env: Any) -> np.ndarray:
    """Per input, the mean half-range of ``env``'s current action map (the input change of
    the actions -1 and +1, averaged): a residual's ``units`` are divided by it. PVTOL only
    (its :attr:`task` declares the map; ``bounds_scale_range`` redraws it every reset)."""
    task = getattr(env.unwrapped, "task", None)
    if task is None or not hasattr(task, "u1_below"):
        raise ValueError("residual_units needs an env whose task declares its action map "
                         "(airship_gym/PVTOLTrack-v0)")
    return np.array([0.5 * (task.u1_below + task.u1_above),
                     0.5 * (task.u2_below + task.u2_above)])


def residual_unit_gain(units: Any, env: Any) -> Any:
    """The factor on a residual's normalized correction so that ``agent = +-1`` means
    ``+-units`` of each input whatever the episode's bounds (1.0 without ``units``)."""
    return 1.0 if units is None else np.asarray(units, dtype=float) / action_half_ranges(env)


def residual_action(
    base: np.ndarray, agent: np.ndarray, scale: Any, gate: Any = 1.0
) -> np.ndarray:
    """Residual RL action: ``clip(base + gate * scale * clip(agent, -1, 1), -1, 1)``
    (float32); ``gate`` a factor in [0, 1] (per row for a batch, shape (n, 1)); ``scale`` a
    number or one per input (with a residual's ``units``, :func:`residual_unit_gain`)."""
    a = np.clip(np.asarray(agent, dtype=np.float64), -1.0, 1.0)
    out = np.clip(np.asarray(base, dtype=np.float64) + gate * scale * a, -1.0, 1.0)
    return out.astype(np.float32)


class ResidualGate(NamedTuple):
    """A residual's authority as a function of the tracking error it observes:
    ``e^n / (e^n + error^n)`` with ``e = ||obs[entries]||`` and ``n = power`` (default 1).
    Where the baseline already tracks (``e << error``) the correction vanishes, so the
    residual cannot degrade it there (``power`` 2 makes it vanish quadratically: at
    ``e = error / 1000`` the gate is 1e-6 instead of 1e-3); a growing error (a plant the
    baseline was not designed for) opens it."""

    entries: tuple[int, ...]
    error: float
    power: float = 1.0

    @classmethod
    def from_settings(cls, settings: Any) -> ResidualGate | None:
        """From the residual's ``gate`` setting ``{"entries": [...], "error": e0}`` with an
        optional ``"power": n >= 1`` (None: no gate); ``ValueError`` naming a bad field."""
        if settings is None:
            return None
        if (not isinstance(settings, dict) or not {"entries", "error"} <= set(settings)
                or not set(settings) <= {"entries", "error", "power"}):
            raise ValueError(f"residual_gate must be {{'entries': [indices], 'error': > 0"
                             f"[, 'power': >= 1]}}, got {settings!r}")
        entries = tuple(int(i) for i in settings["entries"])
        error = float(settings["error"])
        power = float(settings.get("power", 1.0))
        if not entries or not error > 0 or not power >= 1:
            raise ValueError(f"residual_gate needs entries, error > 0 and power >= 1, "
                             f"got {settings!r}")
        return cls(entries, error, power)

    def factor(self, observation: np.ndarray) -> Any:
        """The gate of one observation (a float) or a batch ((n, 1))."""
        obs = np.asarray(observation, dtype=np.float64)
        e = np.sqrt(np.sum(obs[..., list(self.entries)] ** 2, axis=-1, keepdims=obs.ndim > 1))
        if self.power != 1.0:
            e, e0 = e ** self.power, self.error ** self.power
        else:
            e0 = self.error
        g = e / (e + e0)
        return float(g) if obs.ndim == 1 else g


class ModelPolicy:
    """An SB3 model acting on raw observations, as the evaluator expects of a policy.

    ``obs_normalizer`` is the training run's ``VecNormalize`` (frozen) or None; with
    ``baseline`` the action is :func:`residual_action` of the baseline's action for the same
    raw observation (its controller state is this policy's ``state``) and the agent's, with
    the ``gate`` (:class:`ResidualGate`) of that observation when there is one.
    """

    def __init__(
        self,
        model: Any,
        obs_normalizer: Any = None,
        baseline: Any = None,
        residual_scale: float = 1.0,
        metadata: dict[str, Any] | None = None,
        gate: ResidualGate | None = None,
        units: Any = None,
    ) -> None:
        self.units = None if units is None else np.asarray(units, dtype=float)
        self._unit_gain: Any = 1.0 if units is None else None  # set by sync_actuators
        self.model = model
        self.obs_normalizer = obs_normalizer
        self.baseline = baseline
        self.residual_scale = float(residual_scale)
        self.metadata = dict(metadata or {})
        self.gate = gate

    def sync_actuators(self, env: Any) -> None:
        """Keep a residual's baseline on ``env``'s current action map (see
        :meth:`baselines.pvtol_coordinates.PVTOLBaseline.sync_actuators`)."""
        sync = getattr(self.baseline, "sync_actuators", None)
        if sync is not None:
            sync(env)
        if self.units is not None:
            self._unit_gain = residual_unit_gain(self.units, env)

    def agent_action(self, observation: np.ndarray, deterministic: bool = True) -> np.ndarray:
        """The network's own action for raw observation(s) (normalized as in training)."""
        obs = np.asarray(observation, dtype=np.float32)
        if self.obs_normalizer is not None:
            obs = np.asarray(self.obs_normalizer.normalize_obs(obs), dtype=np.float32)
        action, _ = self.model.predict(obs, deterministic=deterministic)
        return np.asarray(action, dtype=np.float32)

    def predict(
        self,
        observation: np.ndarray,
        state: Any = None,
        episode_start: np.ndarray | None = None,
        deterministic: bool = True,
    ) -> tuple[np.ndarray, Any]:
        agent = self.agent_action(observation, deterministic)
        if self.baseline is None:
            return agent, None
        if self._unit_gain is None:
            raise RuntimeError("a residual with units needs sync_actuators(env) after each "
                               "reset (the evaluator's run_episode calls it)")
        base, state = self.baseline.predict(observation, state, episode_start, deterministic)
        gate = 1.0 if self.gate is None else self.gate.factor(observation)
        return residual_action(base, agent, self.residual_scale * self._unit_gain, gate), state


def _load_sb3(path: Path, algo: str | None) -> tuple[Any, str]:
    try:
        import stable_baselines3 as sb3
    except ImportError as exc:  # pragma: no cover - depends on the install
        raise ValueError("loading a model needs the 'train' extra (stable-baselines3)") from exc
    if algo is not None and algo.lower() not in ALGORITHMS:
        raise ValueError(f"algo must be one of {list(ALGORITHMS)}, got {algo!r}")
    names = [algo.lower()] if algo else [a for a in ALGORITHMS if a in path.name.lower()] or list(
        ALGORITHMS
    )
    errors = []
    for name in names:
        try:
            return getattr(sb3, name.upper()).load(str(path), device="cpu"), name
        except Exception as exc:
            errors.append(f"{name}: {type(exc).__name__}: {exc}")
    raise ValueError(f"could not load model {str(path)!r} (corrupted?): " + "; ".join(errors))


def _load_vecnormalize(path: Path, env: Any) -> Any:
    from stable_baselines3.common.vec_env import DummyVecEnv, VecNormalize

    if not path.is_file():
        raise ValueError(f"VecNormalize statistics {str(path)!r} are missing")
    try:
        if env is not None:
            vecnorm = VecNormalize.load(str(path), DummyVecEnv([lambda: env]))
        else:
            with open(path, "rb") as fh:
                vecnorm = pickle.load(fh)
    except Exception as exc:
        raise ValueError(f"VecNormalize statistics {str(path)!r} are unreadable: {exc}") from None
    vecnorm.training = False
    vecnorm.norm_reward = False
    return vecnorm


UNNORMALIZED_HINT = ("pass allow_unnormalized=True (--allow-unnormalized) to run it on raw "
                     "observations anyway")


def normalization_evidence(model_path: Path, meta: dict[str, Any]) -> str | None:
    """Why the model at ``model_path`` must have been trained with VecNormalize although no
    statistics file will be loaded (None: nothing says so)."""
    named = meta.get("vecnormalize")
    if named and not (model_path.parent / named).is_file():
        return f"its VecNormalize statistics {str(model_path.parent / named)!r} are missing"
    if named:
        return None
    for sibling in (f"{model_path.stem}_vecnormalize.pkl", "vecnormalize.pkl"):
        if (model_path.parent / sibling).is_file():
            return f"{sibling} lies beside it but its metadata names no statistics"
    run_file = model_path.parent / "run.json"
    if run_file.is_file() and read_json(run_file, "run config").get("normalize"):
        return f"{run_file} says it was trained with VecNormalize"
    return None


def load_model_policy(
    path: str | os.PathLike[str], env: Any = None, algo: str | None = None,
    allow_unnormalized: bool = False, **baseline_options: Any,
) -> ModelPolicy:
    """Load a saved model (zip, or a run directory's ``model.zip``) as a :class:`ModelPolicy`.

    ``env`` is the raw env it will act in (used for the VecNormalize spaces and to build a
    residual model's baseline; its id must match the model's). ``baseline_options`` (e.g.
    ``model_epsilon``) go to a residual model's baseline and are ignored otherwise, so a
    suite condition's policy options apply to baselines and residual models alike.

    A model trained with ``VecNormalize`` whose statistics are missing (or not named by its
    metadata) is refused unless ``allow_unnormalized`` (then it sees raw observations).

    Raises ``ValueError`` for a missing, corrupted or mismatched model.
    """
    model_path = resolve_model_path(path)
    meta = read_model_metadata(model_path)
    missing = normalization_evidence(model_path, meta)
    if missing and not allow_unnormalized:
        raise ValueError(f"model {str(path)!r}: {missing}; {UNNORMALIZED_HINT}")
    spec_id = getattr(getattr(env, "spec", None), "id", None)
    if meta.get("env_id") and spec_id is not None and spec_id != meta["env_id"]:
        raise ValueError(f"model {str(path)!r} was trained on {meta['env_id']}, not {spec_id}")
    model, algo_name = _load_sb3(model_path, algo or meta.get("algo"))
    if env is not None and model.observation_space.shape != env.observation_space.shape:
        raise ValueError(
            f"model {str(path)!r} expects observations of shape "
            f"{model.observation_space.shape}, env gives {env.observation_space.shape}"
        )
    vecnorm = None
    if meta.get("vecnormalize") and not missing:
        vecnorm = _load_vecnormalize(model_path.parent / meta["vecnormalize"], env)
    baseline, scale, gate = None, 1.0, None
    residual = meta.get("residual")
    if residual:
        if env is None:
            raise ValueError(f"residual model {str(path)!r} needs the env to build its baseline")
        from baselines import make_baseline

        options = {**residual.get("options", {}), **baseline_options}
        baseline = make_baseline(residual["baseline"], env, **options)
        scale = float(residual["scale"])
        gate = ResidualGate.from_settings(residual.get("gate"))
        units = residual.get("units")
    else:
        units = None
    policy = ModelPolicy(model, vecnorm, baseline, scale, {**meta, "algo": algo_name}, gate,
                         units)
    if units is not None:  # env's bounds as built (run_episode re-syncs after each reset)
        policy.sync_actuators(env)
    return policy
