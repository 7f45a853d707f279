"""One record per env: everything the package needs to know about it, in one place.

:func:`register_env` registers a record's id with gymnasium and adds it to :data:`ENVS`;
``airship_gym/__init__`` registers the package's three. The rest of the package reads the
records: gymnasium registration, the evaluation suites (:mod:`airship_gym.suites`), the
baselines (:mod:`baselines`), the comparison's headline metric and trajectory plot
(:mod:`airship_gym.comparison`), ``airship-gym bench`` and the training scripts (the
hyperparameter block's key). Adding an env is its env module, its task module, its manual
(the env class docstring) and one record.

Values name code as ``"module:attribute"`` strings, imported when used, so importing the
registry imports no env.
"""

from __future__ import annotations

import importlib
from collections.abc import Mapping
from dataclasses import dataclass, field
from typing import Any

import gymnasium as gym


@dataclass(frozen=True)
class EnvRecord:
    """What the package knows about one env id."""

    id: str
    entry_point: str
    """``"module:Class"`` of the single env."""
    vector_entry_point: str | None = None
    """``"module:Class"`` of its native vector env (``gym.make_vec(..., "vector_entry_point")``)."""
    suite: str | None = None
    """``"module:function"`` building its evaluation conditions:
    ``builder(episode_duration or None, random seeds, condition names or None)``."""
    suite_durations: tuple[float, float] = (60.0, 5.0)
    """Episode durations [s] of the ``demo`` and ``smoke`` suites."""
    headline: tuple[str, bool] = ("episode_return", False)
    """The per-episode metric tables rank by, and whether lower is better."""
    baselines: Mapping[str, str] = field(default_factory=dict)
    """Baseline name to ``"module:Class"`` (built by ``Class.from_env(env, **options)``)."""
    trajectory: str | None = None
    """``"module:function"``: ``(infos) -> (actual (T, 2), reference (T, 2), axis labels,
    equal aspect)`` for the comparison's trajectory plots."""
    hyperparameters: str | None = None
    """Key of its blocks in ``train/hyperparams/*.yml`` (default: the id; a missing block
    falls back to the files' ``default:`` block)."""
    policy_interface: tuple[str, ...] = ()
    """Env arguments that set what a policy observes and how often it acts (e.g. the
    control period): a learned policy is scored with the values it was trained with, on
    every condition (:func:`airship_gym.models.policy_env_kwargs`)."""
    realistic_preset: str | None = None
    """``"module:NAME"`` of the dict of realistic-plant arguments (sensors, actuators, model
    error; :mod:`airship_gym.realism`) the ``realistic`` suite splits into its conditions."""
    speed_targets: Mapping[str, float] = field(default_factory=dict)
    """``airship-gym bench`` targets: row name (``single_env``, ``vector_env 4096``,
    ``vector_env 4096 parallel`` (on all cores, by the wall clock), ``ppo``) to the minimum
    ratio against CartPole."""

    @property
    def hyperparameter_key(self) -> str:
        return self.hyperparameters or self.id


ENVS: dict[str, EnvRecord] = {}
"""The registered records, by id (registration order)."""


def register_env(record: EnvRecord) -> None:
    """Add ``record`` to :data:`ENVS` and register its id with gymnasium (once)."""
    ENVS[record.id] = record
    if record.id not in gym.envs.registration.registry:
        gym.register(id=record.id, entry_point=record.entry_point,
                     vector_entry_point=record.vector_entry_point, disable_env_checker=False)


def env_record(env_id: str) -> EnvRecord:
    """The record of ``env_id``; ``ValueError`` naming the registered ids otherwise."""
    if env_id not in ENVS:
        raise ValueError(f"unknown env id {env_id!r}; registered: {sorted(ENVS)}")
    return ENVS[env_id]


def load(target: str) -> Any:
    """The object a ``"module:attribute"`` string names."""
    module_name, _, attribute = target.partition(":")
    return getattr(importlib.import_module(module_name), attribute)


def analytic_baselines(env_id: str) -> tuple[str, ...]:
    """The names of ``env_id``'s baselines that solve no optimization online (every one but
    the model-predictive controllers of ``baselines/*_mpc.py``)."""
    return tuple(name for name, target in env_record(env_id).baselines.items()
                 if not target.split(":")[0].endswith("_mpc"))
