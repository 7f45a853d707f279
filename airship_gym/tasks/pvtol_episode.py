"""The PVTOL episode's Python side (Zhu & Chen 2019): the start check, the shared reference
table, and the samples and trajectory of an episode's step infos.

The compiled steps are :mod:`airship_gym.tasks.pvtol`'s; this module holds what runs once
per episode (or per evaluation), in Python.
"""

from __future__ import annotations

import functools
import math
from collections.abc import Sequence
from typing import Any

import numpy as np

from airship_gym.tasks import pvtol as task
from airship_gym.tasks.pvtol_arguments import STATE_BOUND

NO_TABLE = np.zeros((0, task.REFERENCE_TERMS))
"""The reference "table" of an episode too long for one: the steps evaluate the terms."""

NO_DISTURBANCE = np.zeros((0, 2))
"""The disturbance path of an episode without one."""


def check_start(
    name: str, x0: tuple[float, ...], noise: tuple[float, ...] | None, reference: Any,
    max_position_error: float, max_abs_phi: float,
) -> None:
    """Reject a start state (with the worst of the uniform ``noise``) that is already lost
    (beyond ``max_position_error`` of the reference at ``t = 0``, or ``|phi| >=
    max_abs_phi``) or beyond :data:`~airship_gym.tasks.pvtol_arguments.STATE_BOUND`."""
    w = noise or (0.0,) * 6
    worst = max(abs(x) + wi for x, wi in zip(x0, w, strict=True))
    if worst > STATE_BOUND:
        raise ValueError(
            f"{name} (with initial_state_noise) must satisfy |x_i| <= {STATE_BOUND:g}, "
            f"worst case {worst:.3g}"
        )
    r = reference.sample(0.0)
    error = math.hypot(abs(x0[0] - r.y[0]) + w[0], abs(x0[2] - r.z[0]) + w[2])
    if error >= max_position_error:
        raise ValueError(
            f"{name} (with initial_state_noise) must start within max_position_error="
            f"{max_position_error} of the reference, worst case {error:.3g}"
        )
    if abs(x0[4]) + w[4] >= max_abs_phi:
        raise ValueError(
            f"{name}[4] (phi, with initial_state_noise) must satisfy |phi| < max_abs_phi="
            f"{max_abs_phi}, worst case {abs(x0[4]) + w[4]:.3g}"
        )


@functools.lru_cache(maxsize=8)
def shared_reference_table(
    n_rows: int, dt: float, reference: task.ReferenceParameters
) -> np.ndarray:
    """:func:`~airship_gym.tasks.pvtol.reference_table`, read-only and shared by the envs
    with the same reference; an empty table beyond ``MAX_TABLE_STEPS``."""
    if n_rows > task.MAX_TABLE_STEPS:
        return NO_TABLE
    table = task.reference_table(n_rows, dt, reference)
    table.flags.writeable = False
    return table


def reference_rows(reference: task.ReferenceParameters, n: int = 1) -> np.ndarray:
    """``n`` rows (n, 6) of a reference's parameters (the steps' per-env references)."""
    return np.tile(np.array(reference, dtype=float), (n, 1))


def plant_samples(
    infos: Sequence[dict[str, Any]], dt: float
) -> tuple[np.ndarray, np.ndarray, np.ndarray]:
    """Times (m,), ``(e_y, e_z, phi)`` rows (m, 3) of every plant step of an episode's step
    infos (the finite rows of ``info["plant_path"]``), and the number of plant steps of each
    step (a step without any counts as one sample, at ``info["time"]``)."""
    times, rows, held = [], [], []
    for info in infos:
        path = info.get("plant_path")
        if path is not None:
            path = np.asarray(path, dtype=float)
            path = path[np.isfinite(path[:, 0])]
        if path is None or len(path) == 0:
            e = info["tracking_error"]
            times.append(float(info["time"]))
            rows.append((float(e[0]), float(e[1]), float(info["phi"])))
            held.append(1)
            continue
        n = len(path)
        end = float(info["time"])
        times.extend(end - (n - 1 - m) * dt for m in range(n))
        rows.extend(map(tuple, np.asarray(path, dtype=float).tolist()))
        held.append(n)
    return (np.array(times, dtype=float), np.array(rows, dtype=float).reshape(-1, 3),
            np.array(held, dtype=int))


def plane_trajectory(
    infos: Sequence[dict[str, Any]],
) -> tuple[np.ndarray, np.ndarray, tuple[str, str], bool]:
    """The comparison plot of an episode: flown ``(y, z)`` over the reference ``(y_d, z_d)``
    (equal axes)."""
    actual = np.array([(i["state"][0], i["state"][2]) for i in infos], dtype=float)
    return actual, np.array([i["reference"] for i in infos], dtype=float), ("y", "z"), True
