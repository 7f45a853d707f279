"""The airship's uncertain parameters: what ``model_error`` draws each episode.

A realistic plant (:mod:`airship_gym.realism`) draws one factor ``f = 1 + e U(-1, 1)`` per
entry of :data:`UNCERTAIN` (``e`` the env's ``model_error``); :func:`perturbed` applies
``1 + spread (f - 1)`` to the parameters of that entry. The spreads scale the common
half-width to each parameter's typical uncertainty: the masses, added masses and
aerodynamic coefficients at the full half-width (identified added masses and derivatives of
airships differ from their estimates by tens of percent), the buoyancy (displaced air
mass, set by temperature and pressure; its error moves the net heaviness the balloonet
trims) at a tenth of it (1 % at ``model_error = 0.1``). The nominal parameters stay what
the baselines and the MPC are built from.
"""

from __future__ import annotations

import dataclasses

import numpy as np

from airship_gym.airship.parameters import AirshipParameters

FORCE_COEFFICIENTS = ("C_X0", "C_X1", "C_Y0", "C_Y1", "C_Z0", "C_Z1", "C_Ydelta", "C_Zdelta")
MOMENT_COEFFICIENTS = ("C_l0", "C_l1", "C_m0", "C_m1", "C_n0", "C_n1", "C_ldelta", "C_mdelta",
                       "C_ndelta")

UNCERTAIN: tuple[tuple[str, tuple[str, ...], float], ...] = (
    ("hull mass", ("m_j",), 1.0),
    ("added masses", ("M_f",), 1.0),
    ("added inertias", ("J_f",), 1.0),
    ("buoyancy", ("m_w",), 0.1),
    ("force coefficients", FORCE_COEFFICIENTS, 1.0),
    ("moment coefficients", MOMENT_COEFFICIENTS, 1.0),
    ("ballast mass", ("m_y",), 1.0),
)
"""Per drawn factor: its name, the parameters it scales, its spread."""
UNCERTAIN_NAMES = tuple(name for name, _, _ in UNCERTAIN)


def perturbed(params: AirshipParameters, factors: np.ndarray) -> AirshipParameters:
    """``params`` with each group of :data:`UNCERTAIN` scaled by ``1 + spread (f - 1)``
    (``factors`` one per group; all 1: ``params`` itself)."""
    if np.all(np.asarray(factors) == 1.0):
        return params
    changes: dict[str, object] = {}
    for (_, names, spread), f in zip(UNCERTAIN, np.asarray(factors, dtype=float), strict=True):
        scale = 1.0 + spread * (f - 1.0)
        for name in names:
            value = getattr(params, name)
            changes[name] = (tuple(v * scale for v in value) if isinstance(value, tuple)
                             else value * scale)
    return dataclasses.replace(params, **changes)
