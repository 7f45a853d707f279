"""Flatness-based PVTOL tracking with dynamic extension (Martin, Devasia & Paden 1996).

Beyond the paper. The outputs ``y_f = y - eps sin(phi)``, ``z_f = z + eps cos(phi)`` are flat:
with ``w = u1 - eps phi'^2`` eq (5) becomes ``y_f'' = -w sin(phi)``, ``z_f'' = w cos(phi) - 1``
(no ``u2``: the non-minimum-phase coupling disappears). Extending ``w`` by two integrators
(``w'' `` a new input), the fourth derivatives of ``(y_f, z_f)`` are affine in ``(w'', phi'')``
with decoupling matrix ``[[-sin, -w cos], [cos, -w sin]]`` (determinant ``w``), and a linear
fourth-order loop tracks the flat reference exactly (needs reference derivatives to order 4).

Flat reference (option ``flat_reference``, default ``"exact-iid"``):

* ``"output"`` (MDP 1996): ``(y_d, z_d + eps)``, i.e. track the flat output as if ``phi = 0``;
  the physical output then keeps the bounded error ``y - y_d = eps sin(phi)``;
* ``"exact-iid"``: ``(y_d - eps sin(eta1d), z_d + eps cos(eta1d))`` with the exact periodic IID
  ``eta1d`` of :mod:`baselines.pvtol_ideal_internal_dynamics` -- the flat image of the exact
  output-tracking trajectory, so the physical output tracks exactly too.

The predict ``state`` holds the extension ``(w, w')`` and the time it refers to.
"""

from __future__ import annotations

import math
from dataclasses import dataclass
from typing import Any

import numpy as np

from baselines.pvtol_coordinates import PVTOLBaseline
from baselines.pvtol_ideal_internal_dynamics import ExactInternalDynamics

FLAT_REFERENCES = ("output", "exact-iid")


def unit_phasor_derivatives(eta: np.ndarray) -> np.ndarray:
    """Derivatives 0..4 of ``exp(j eta(t))`` from those of ``eta`` (Faa di Bruno)."""
    e0, e1, e2, e3, e4 = eta
    g = complex(math.cos(e0), math.sin(e0))
    j = 1j
    return g * np.array([
        1.0,
        j * e1,
        j * e2 - e1**2,
        j * e3 - 3.0 * e1 * e2 - j * e1**3,
        j * e4 - 4.0 * e1 * e3 - 3.0 * e2**2 - 6.0 * j * e1**2 * e2 + e1**4,
    ])


@dataclass
class ExtensionState:
    """Dynamic-extension states ``w = u1 - eps phi'^2`` and ``w'`` at time ``t``."""

    t: float
    w: float
    w_dot: float


class FlatnessPolicy(PVTOLBaseline):
    """Exact tracking of the flat output through dynamic extension.

    Options: ``model_epsilon``, ``flat_reference`` ("exact-iid" | "output", default
    "exact-iid": exact tracking of the physical output), ``pole`` (1.0: the error dynamics
    ``(s + pole)^4``), ``iid_points`` (64).
    """

    def __init__(
        self,
        *,
        flat_reference: str = "exact-iid",
        pole: float = 1.0,
        iid_points: int = 64,
        **params: Any,
    ) -> None:
        super().__init__(**params)
        if flat_reference not in FLAT_REFERENCES:
            raise ValueError(f"flat_reference must be one of {FLAT_REFERENCES}, "
                             f"got {flat_reference!r}")
        if not pole > 0.0:
            raise ValueError(f"pole must be > 0, got {pole!r}")
        self.flat_reference = flat_reference
        lam = float(pole)
        self.gains = np.array([lam**4, 4 * lam**3, 6 * lam**2, 4 * lam])  # (s + lam)^4
        self.iid = (ExactInternalDynamics(self.reference, self.epsilon, int(iid_points))
                    if flat_reference == "exact-iid" else None)

    def flat_reference_derivatives(self, t: float, ref: Any) -> tuple[np.ndarray, np.ndarray]:
        """Flat-output reference ``(y_fd, z_fd)`` and derivatives 0..4."""
        eta = np.zeros(5) if self.iid is None else self.iid.derivatives(t, ref, order=4)
        g = unit_phasor_derivatives(eta)  # exp(j eta1d): cos + j sin
        y_fd = np.asarray(ref.y, dtype=float) - self.epsilon * g.imag
        z_fd = np.asarray(ref.z, dtype=float) + self.epsilon * g.real
        return y_fd, z_fd

    def act(self, observation: np.ndarray, state: Any, k: int) -> tuple[np.ndarray, Any]:
        step = self.decode(observation, k)
        eps, phi, w_phi = self.epsilon, step.phi, step.phi_dot
        s, c = math.sin(phi), math.cos(phi)
        y_fd, z_fd = self.flat_reference_derivatives(step.t, step.ref)
        if state is None or abs(state.t - step.t) > 0.5 * self.dt:
            # start the extension at the thrust that best matches the reference acceleration
            state = ExtensionState(step.t, max(-s * y_fd[2] + c * (z_fd[2] + 1.0), 0.1), 0.0)
        w, w_dot = state.w, state.w_dot
        # flat-output errors 0..3 from the observation (errors are actual - desired)
        ey, ez, ey_dot, ez_dot = step.e[0], step.e[2], step.e[1], step.e[3]
        y_d, z_d = step.ref.y, step.ref.z
        err_y = np.array([
            ey + y_d[0] - eps * s - y_fd[0],
            ey_dot + y_d[1] - eps * c * w_phi - y_fd[1],
            -w * s - y_fd[2],
            -w_dot * s - w * c * w_phi - y_fd[3],
        ])
        err_z = np.array([
            ez + z_d[0] + eps * c - z_fd[0],
            ez_dot + z_d[1] - eps * s * w_phi - z_fd[1],
            w * c - 1.0 - z_fd[2],
            w_dot * c - w * s * w_phi - z_fd[3],
        ])
        nu = np.array([y_fd[4] - self.gains @ err_y, z_fd[4] - self.gains @ err_z])
        # y_f'''' = -w'' s - 2 w' c phi' + w s phi'^2 - w c phi''
        # z_f'''' =  w'' c - 2 w' s phi' - w c phi'^2 - w s phi''
        r1 = nu[0] - (-2.0 * w_dot * c * w_phi + w * s * w_phi**2)
        r2 = nu[1] - (-2.0 * w_dot * s * w_phi - w * c * w_phi**2)
        w_ddot = -s * r1 + c * r2
        phi_ddot = (-c * r1 - s * r2) / max(w, 1e-3)  # decoupling matrix singular at w = 0
        u = np.array([w + eps * w_phi**2, phi_ddot])  # u1 = w + eps phi'^2, u2 = phi'' (eq 5)
        h = self.dt
        nxt = ExtensionState(step.t + h, w + h * w_dot + 0.5 * h * h * w_ddot, w_dot + h * w_ddot)
        return self.action(u), nxt
