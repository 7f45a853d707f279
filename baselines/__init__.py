"""Analytic controllers from the papers, exposed as SB3-style policies.

Every baseline is built from the env it controls, ``make_baseline(name, env, **options)``,
and acts through ``predict(obs, state, episode_start, deterministic)``. Each env's registry
record (:mod:`airship_gym.registry`) maps the CLI names of its baselines to the classes
implementing them (imported lazily so that importing :mod:`baselines` stays cheap). A name
may serve several envs (``mpc``, ``linear-mpc``): the env decides which class it is.

A baseline module may declare ``REQUIRES`` (import names of optional dependencies, e.g.
``("casadi",)`` for the MPCs, the ``mpc`` extra): :func:`baseline_names` lists only the
baselines whose requirements are installed, so the suites, ``compare`` and ``benchmark`` run
without the extra; asking for such a baseline by name gives an error naming the extra.
"""

from __future__ import annotations

import importlib.util
from typing import Any

import airship_gym  # noqa: F401  (registers the envs' records)
from airship_gym.registry import ENVS, load

PVTOL_ID = "airship_gym/PVTOLTrack-v0"
GLIDE_ID = "airship_gym/AirshipGlide-v0"
SIXDOF_ID = "airship_gym/Airship6DOF-v0"


def baseline_targets() -> dict[str, tuple[str, str]]:
    """``{name: (env id, "module:Class")}`` of every registered env's baselines (a name
    several envs share maps to the first env's; :func:`make_baseline` picks by env)."""
    out: dict[str, tuple[str, str]] = {}
    for env_id, record in ENVS.items():
        for name, target in record.baselines.items():
            out.setdefault(name, (env_id, target))
    return out


BASELINES = baseline_targets()
"""The package's baselines (at import; :func:`baseline_targets` sees later records too)."""


def installed(target: str) -> bool:
    """Whether the optional dependencies a baseline's module declares (``REQUIRES``) are
    importable."""
    module = importlib.import_module(target.partition(":")[0])
    return all(importlib.util.find_spec(m) is not None for m in getattr(module, "REQUIRES", ()))


def baseline_names(env_id: str | None = None, available: bool = True) -> list[str]:
    """Names of the baselines (for one env id when given); with ``available`` only those
    whose optional dependencies are installed."""
    names: list[str] = []
    for eid, record in ENVS.items():
        if env_id is not None and eid != env_id:
            continue
        names += [n for n, target in record.baselines.items()
                  if n not in names and (not available or installed(target))]
    return names


def _env_record_of(env: Any) -> Any:
    """The registry record of ``env`` (its spec id, else its unwrapped class), or None."""
    spec_id = getattr(getattr(env, "spec", None), "id", None)
    if spec_id in ENVS:
        return ENVS[spec_id]
    cls = type(getattr(env, "unwrapped", env))
    entry = f"{cls.__module__}:{cls.__name__}"
    return next((r for r in ENVS.values() if r.entry_point == entry), None)


ESTIMATOR_SUFFIX = "+ekf"
"""A baseline name with this suffix is the baseline behind its estimator (``estimator="ekf"``)."""


def estimated_baseline_names(env_id: str) -> list[str]:
    """``NAME+ekf`` of every baseline of ``env_id`` that an estimator on the env's own sensors
    can front (the analytic baselines and MPCs of the env families with one)."""
    from airship_gym.registry import env_record
    from baselines.estimation.policy import ESTIMATOR_MODULES, estimator_module

    entry_point = env_record(env_id).entry_point
    if entry_point not in ESTIMATOR_MODULES:
        return []
    if not hasattr(estimator_module(entry_point), "MeasurementOfObservation"):
        return []
    return [n + ESTIMATOR_SUFFIX for n in baseline_names(env_id)]


def suite_baseline_names(env_id: str, suite_name: str) -> list[str]:
    """The baselines a comparison on suite ``suite_name`` scores: every available one, and on
    ``realistic`` each also behind its estimator (:func:`estimated_baseline_names`)."""
    names = baseline_names(env_id)
    return [*names, *estimated_baseline_names(env_id)] if suite_name == "realistic" else names


def make_baseline(name: str, env: Any, estimator: str | dict[str, Any] | None = None,
                  **options: Any) -> Any:
    """Build baseline ``name`` for ``env`` (a gymnasium env, possibly wrapped).

    ``estimator="ekf"`` (or a dict of the design's options, or the name suffix ``+ekf``)
    puts the env family's (extended) Kalman filter of the nominal model on the env's own
    sensors in front of it (:meth:`baselines.estimation.policy.EstimatedPolicy.on_env_sensors`);
    None: the baseline reads the observation as it is.
    """
    if name.endswith(ESTIMATOR_SUFFIX):
        name, estimator = name[: -len(ESTIMATOR_SUFFIX)], estimator or "ekf"
    if estimator is not None:
        if not (estimator == "ekf" or isinstance(estimator, dict)):
            raise ValueError(f'estimator must be None, "ekf" or a dict of design options, '
                             f"got {estimator!r}")
        from baselines.estimation.policy import EstimatedPolicy

        return EstimatedPolicy.on_env_sensors(make_baseline(name, env, **options), env,
                                              None if estimator == "ekf" else estimator)
    targets = baseline_targets()
    if name not in targets:
        raise ValueError(f"policy must be one of {sorted(targets)}, got {name!r}")
    record = _env_record_of(env)
    if record is not None and name in record.baselines:
        return load(record.baselines[name]).from_env(env, **options)
    env_id, target = targets[name]
    spec_id = getattr(getattr(env, "spec", None), "id", None)
    if spec_id is not None and spec_id != env_id:
        raise ValueError(f"baseline {name!r} controls {env_id}, not {spec_id}")
    return load(target).from_env(env, **options)
