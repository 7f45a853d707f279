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

The minimum-phase loop eq (27) and the inputs eq (31) are the paper's. A step is compiled,
:func:`min_norm_step` (why: :mod:`baselines.pvtol_coordinates`).
"""

from __future__ import annotations

from typing import Any

import numpy as np
import scipy.linalg

from airship_gym.jit import jit
from baselines.pvtol_coordinates import (
    dot4,
    internal_error_nonlinearity,
    matvec4,
    observed_coordinates,
    step_outputs,
    tracking_error,
    tracking_inputs,
)
from baselines.pvtol_iid_lqr import IIDLQRPolicy

Matrix4 = tuple[tuple[float, float, float, float], ...]


@jit(inline=True)
def min_norm_pseudo_control(
    z: tuple[float, ...], omega: tuple[float, float], a: Matrix4, clf: Matrix4,
    b: tuple[float, ...], gamma: float, regularization: float,
) -> float:
    """Pointwise min-norm ``v1`` for ``V = z^T P z`` (``P = clf``) along eq (28)'s drift
    ``A z + (0, 0, Omega)``."""
    az = matvec4(a, z)
    drift = (az[0] + 0.0, az[1] + 0.0, az[2] + omega[0], az[3] + omega[1])  # eq (28), v1 = 0
    pz = matvec4(clf, z)
    two_pz = (2.0 * pz[0], 2.0 * pz[1], 2.0 * pz[2], 2.0 * pz[3])
    a_lie = dot4(two_pz, drift)
    c = 2.0 * dot4(pz, b)
    need = a_lie + gamma * dot4(z, pz)
    return -max(0.0, need) * c / (c * c + regularization)


@jit
def min_norm_step(
    o: np.ndarray, eta_d: tuple[float, float], yd_dd: float, zd_dd: float, a: Matrix4,
    clf: Matrix4, b: tuple[float, ...], gamma: float, regularization: float,
    z_gains: tuple[float, float], epsilon: float, scales: tuple[float, float, float, float],
) -> tuple[float, float, float, float]:
    """Physical ``(u1, u2)`` and the action (env scales ``scales``) for observation ``o``
    (float64) tracking ``eta_d``: eq (12), :func:`min_norm_pseudo_control` with ``Omega`` of
    eqs (17), (19), (24), the loop eq (27) and the inputs eq (31)."""
    e, eta, _ = observed_coordinates(o, epsilon)  # eq (12)
    omega = internal_error_nonlinearity(e, eta, eta_d[0], yd_dd, zd_dd, epsilon)
    v1 = min_norm_pseudo_control(tracking_error(e, eta, eta_d), omega, a, clf, b, gamma,
                                 regularization)
    u = tracking_inputs(v1, e, eta[0], yd_dd, zd_dd, z_gains, epsilon)  # eqs (27), (31)
    return step_outputs(u, scales)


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
        self._law = (tuple(map(tuple, self.lqr.a.tolist())), tuple(map(tuple, self.clf.tolist())),
                     tuple(self.lqr.b[:, 0].tolist()), self.gamma, self.regularization)

    def step(self, o: np.ndarray, eta_d: tuple[float, float], ref: Any) -> tuple[float, ...]:
        """``(u1, u2, a1, a2)`` for the float64 observation ``o`` (:func:`min_norm_step`)."""
        return min_norm_step(o, eta_d, ref.y[2], ref.z[2], *self._law, self.z_gains,
                             self.epsilon, self.step_scales)
