"""Analytic controllers from the papers, exposed as SB3-style policies.

Every baseline is built from the env it controls, ``make_baseline(name, env, **options)``,
and acts through ``predict(obs, state, episode_start, deterministic)``. The registry maps the
CLI name to the env id it controls and the class implementing it (imported lazily so that
importing :mod:`baselines` stays cheap).
"""

from __future__ import annotations

import importlib
from typing import Any

PVTOL_ID = "airship_gym/PVTOLTrack-v0"
GLIDE_ID = "airship_gym/AirshipGlide-v0"
SIXDOF_ID = "airship_gym/Airship6DOF-v0"

BASELINES: dict[str, tuple[str, str]] = {
    # name: (env id, "module:Class")
    "iid-lqr": (PVTOL_ID, "baselines.pvtol_iid_lqr:IIDLQRPolicy"),
    "zero-iid-lqr": (PVTOL_ID, "baselines.pvtol_iid_lqr:ZeroIIDLQRPolicy"),
    "exact-iid-lqr": (PVTOL_ID, "baselines.pvtol_iid_lqr:ExactIIDLQRPolicy"),
    "min-norm": (PVTOL_ID, "baselines.pvtol_min_norm:MinNormPolicy"),
    "flatness": (PVTOL_ID, "baselines.pvtol_flatness:FlatnessPolicy"),
    "planned-transition": (GLIDE_ID, "baselines.glide_planned:PlannedTransitionPolicy"),
    "pd": (GLIDE_ID, "baselines.glide_pd:PDPolicy"),
    "pd-heading": (SIXDOF_ID, "baselines.sixdof_pd_heading:PDHeadingPolicy"),
}


def baseline_names(env_id: str | None = None) -> list[str]:
    """Names of the baselines (for one env id when given)."""
    return [n for n, (eid, _) in BASELINES.items() if env_id is None or eid == env_id]


def make_baseline(name: str, env: Any, **options: Any) -> Any:
    """Build baseline ``name`` for ``env`` (a gymnasium env, possibly wrapped)."""
    if name not in BASELINES:
        raise ValueError(f"policy must be one of {sorted(BASELINES)}, got {name!r}")
    env_id, target = BASELINES[name]
    spec_id = getattr(getattr(env, "spec", None), "id", None)
    if spec_id is not None and spec_id != env_id:
        raise ValueError(f"baseline {name!r} controls {env_id}, not {spec_id}")
    module_name, cls_name = target.split(":")
    cls = getattr(importlib.import_module(module_name), cls_name)
    return cls.from_env(env, **options)
