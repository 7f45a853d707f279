"""Reproductions of the papers' simulations (``airship-gym reproduce TARGET``).

Each target is a module with ``DEFAULT_OUT`` (output directory), ``default_config()``,
``run(config, out_dir, progress=True) -> dict`` (writes figures, ``<target>.md`` and
``<target>.json`` into ``out_dir``) and ``markdown(result) -> str``. Adding a target is one
line in :data:`TARGETS`.
"""

from __future__ import annotations

import importlib
from types import ModuleType

TARGETS: dict[str, str] = {
    "pvtol": "airship_gym.reproduction.pvtol",  # Zhu & Chen 2019, Sims 1-3 and the eps sweep
    "airship": "airship_gym.reproduction.airship",  # Liu, Wu & Hu 2010, Tables 2-3, Figs 4-8
}


def load_target(name: str) -> ModuleType:
    """The reproduction module of target ``name``."""
    if name not in TARGETS:
        raise ValueError(f"target must be one of {sorted(TARGETS)}, got {name!r}")
    return importlib.import_module(TARGETS[name])
