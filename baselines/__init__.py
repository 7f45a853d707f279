"""Analytic controllers from the papers, exposed as SB3-style policies.

Every baseline is built from the env it controls, ``make_baseline(name, env, **options)``,
and acts through ``predict(obs, state, episode_start, deterministic)``. Each env's registry
record (:mod:`airship_gym.registry`) maps the CLI names of its baselines to the classes
implementing them (imported lazily so that importing :mod:`baselines` stays cheap).
"""

from __future__ import annotations

from typing import Any

import airship_gym  # noqa: F401  (registers the envs' records)
from airship_gym.registry import ENVS, load

PVTOL_ID = "airship_gym/PVTOLTrack-v0"
GLIDE_ID = "airship_gym/AirshipGlide-v0"
SIXDOF_ID = "airship_gym/Airship6DOF-v0"


def baseline_targets() -> dict[str, tuple[str, str]]:
    """``{name: (env id, "module:Class")}`` of every registered env's baselines."""
    return {name: (env_id, target) for env_id, record in ENVS.items()
            for name, target in record.baselines.items()}


BASELINES = baseline_targets()
"""The package's baselines (at import; :func:`baseline_targets` sees later records too)."""


def baseline_names(env_id: str | None = None) -> list[str]:
    """Names of the baselines (for one env id when given)."""
    return [n for n, (eid, _) in baseline_targets().items() if env_id is None or eid == env_id]


def make_baseline(name: str, env: Any, **options: Any) -> Any:
    """Build baseline ``name`` for ``env`` (a gymnasium env, possibly wrapped)."""
    targets = baseline_targets()
    if name not in targets:
        raise ValueError(f"policy must be one of {sorted(targets)}, got {name!r}")
    env_id, target = targets[name]
    spec_id = getattr(getattr(env, "spec", None), "id", None)
    if spec_id is not None and spec_id != env_id:
        raise ValueError(f"baseline {name!r} controls {env_id}, not {spec_id}")
    return load(target).from_env(env, **options)
