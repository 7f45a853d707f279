"""Minimum-norm PVTOL tracking controller (Huang & Yuan 2002, paper refs [6], [10]; Sim 3).

The paper describes it only in words (sec 0 and Sim 3): after input-output linearization the
internal dynamics are split into a linear and a nonlinear part, and a Lyapunov-based
*minimum-norm* nonlinear auxiliary input stabilizes the closed loop; in Sim 3 it tracks the
same SSC ideal internal dynamics as the paper's LQR. Our reconstruction, on the
non-minimum-phase subsystem eq (28) ``z' = A z + b v1 + Omega(z)``:

* control-Lyapunov function ``V = z^T P z`` of the paper's LQR closed loop:
  ``(A - b k^)^T P + P (A - b k^) = -I`` (same LQR design, so the two controllers share the
  linear analysis and differ only in the feedback law);
* ``v1`` is the pointwise minimum-norm input achieving ``V' <= -gamma V`` along the *full
  nonlinear* drift ``A z + Omega`` (Freeman & Kokotovic): with ``a = 2 z^T P (A z + Omega)``,
  ``c = 2 z^T P b``, ``v1 = -max(0, a + gamma V) c / (c^2 + delta)`` -- zero whenever the
  drift alone decays fast enough (a "lazy" law);
* ``gamma`` is ``decay_fraction`` (0.5) of the rate the LQR certifies for ``V``
  (``1 / max eig P``), which keeps the linear part feasible on the singular set ``c = 0``;
  ``delta`` (1e-10) regularizes what the nonlinear ``Omega`` leaves of the singularity the
  paper criticizes (refs [10-11] add a switching law there).

The minimum-phase loop eq (27) and the inputs eq (31) are the paper's.
"""

from __future__ import annotations

from typing import Any

import numpy as np
import scipy.linalg

from baselines.pvtol_coordinates import PVTOLStep, internal_error_nonlinearity
from baselines.pvtol_iid_lqr import IIDLQRPolicy


class MinNormPolicy(IIDLQRPolicy):
    """Lyapunov min-norm ``v1`` tracking the SSC ideal internal dynamics.

    Options as :class:`~baselines.pvtol_iid_lqr.IIDLQRPolicy` plus ``decay_fraction`` (0.5)
    and ``regularization`` (1e-10).
    """

    def __init__(
        self, *, decay_fraction: float = 0.5, regularization: float = 1e-10, **kwargs: Any
    ) -> None:
        super().__init__(**kwargs)
        closed_loop = self.lqr.a - self.lqr.b @ self.lqr.gain[None, :]
        # (A - b k)^T P + P (A - b k) = -I: under the LQR, V' = -|z|^2 <= -V / max eig(P)
        self.clf = scipy.linalg.solve_continuous_lyapunov(closed_loop.T, -np.eye(4))
        certified = 1.0 / float(np.linalg.eigvalsh(self.clf)[-1])
        self.gamma = float(decay_fraction) * certified
        self.regularization = float(regularization)

    def lateral_pseudo_control(self, step: PVTOLStep, eta_d: np.ndarray) -> float:
        """Pointwise min-norm ``v1`` for ``V = z^T P z`` along eq (28)'s nonlinear drift."""
        z = np.array([step.e[0], step.e[1], step.eta[0] - eta_d[0], step.eta[1] - eta_d[1]])
        omega = internal_error_nonlinearity(
            step.e, step.eta, eta_d[0], step.ref.y[2], step.ref.z[2], self.epsilon
        )
        drift = self.lqr.a @ z + np.concatenate([[0.0, 0.0], omega])  # eq (28), v1 = 0
        pz = self.clf @ z
        a = 2.0 * pz @ drift
        c = 2.0 * float(pz @ self.lqr.b[:, 0])
        need = a + self.gamma * float(z @ pz)
        return -max(0.0, need) * c / (c * c + self.regularization)
