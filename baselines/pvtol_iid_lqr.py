"""The paper's PVTOL tracking controller (Zhu & Chen 2019, sec 2.3) and its two IID variants.

``v1`` is the LQR eq (30) on ``z = (e1, e2, eta1 - eta1d, eta2 - eta2d)`` (eq 28), ``v2`` the
high-gain loop eq (27), the inputs follow from eq (31). The three policies differ only in the
ideal internal dynamics ``eta_d`` they track:

* :class:`IIDLQRPolicy` (``iid-lqr``) -- the stable system center, eqs (20)-(23) (the paper's);
* :class:`ZeroIIDLQRPolicy` (``zero-iid-lqr``) -- ``eta_d = 0`` (Sim 1's foil);
* :class:`ExactIIDLQRPolicy` (``exact-iid-lqr``) -- the exact periodic IID of each segment.

A step is the IID provider's update and one compiled law, :func:`iid_lqr_step` (why
compiled: :mod:`baselines.pvtol_coordinates`).
"""

from __future__ import annotations

from typing import Any

import numpy as np

from airship_gym.jit import jit
from baselines.pvtol_coordinates import (
    PAPER_LQR_Q,
    PAPER_LQR_R,
    PAPER_Z_GAINS,
    PVTOLBaseline,
    lqr_design,
    lqr_pseudo_control,
    observed_coordinates,
    step_outputs,
    tracking_error,
    tracking_inputs,
)
from baselines.pvtol_ideal_internal_dynamics import (
    SSC_POLES,
    ExactInternalDynamics,
    StableSystemCenter,
    ZeroInternalDynamics,
)


@jit
def iid_lqr_step(
    o: np.ndarray, eta_d: tuple[float, float], yd_dd: float, zd_dd: float,
    negative_gain: tuple[float, ...], z_gains: tuple[float, float], epsilon: float,
    scales: tuple[float, float, float, float],
) -> tuple[float, float, float, float]:
    """Physical ``(u1, u2)`` and the action (env scales ``scales``) for observation ``o``
    (float64) tracking ``eta_d``: eq (12), the LQR eq (30) (``negative_gain = -k^``), the
    loop eq (27) and the inputs eq (31)."""
    e, eta, _ = observed_coordinates(o, epsilon)  # eq (12)
    v1 = lqr_pseudo_control(negative_gain, tracking_error(e, eta, eta_d))  # eq (30)
    u = tracking_inputs(v1, e, eta[0], yd_dd, zd_dd, z_gains, epsilon)  # eqs (27), (31)
    return step_outputs(u, scales)


class IIDLQRPolicy(PVTOLBaseline):
    """LQR tracking of the ideal internal dynamics (the paper's controller).

    Options: ``model_epsilon`` (default: the env's), ``lqr_q`` (diagonal, default
    ``(10, 0.02, 0.02, 0.02)``), ``lqr_r`` (1), ``z_gains`` ((k1, k2) = (1.5, 4), see
    :func:`~baselines.pvtol_coordinates.high_gain_z`), ``ssc_poles`` ((c0, c1) = (1, 2)),
    ``ssc_forcing`` ("nonlinear"), ``ssc_init`` ("steady"). The LQR is redesigned for the
    model ``epsilon`` from the same weights. The predict ``state`` is the IID provider's
    (the SSC filter state for this class).
    """

    def __init__(
        self,
        *,
        lqr_q: tuple[float, ...] = PAPER_LQR_Q,
        lqr_r: float = PAPER_LQR_R,
        z_gains: tuple[float, float] = PAPER_Z_GAINS,
        ssc_poles: tuple[float, float] = SSC_POLES,
        ssc_forcing: str = "nonlinear",
        ssc_init: str = "steady",
        **params: Any,
    ) -> None:
        super().__init__(**params)
        self.lqr = lqr_design(self.epsilon, tuple(lqr_q), float(lqr_r))
        self.negative_gain = tuple((-self.lqr.gain).tolist())
        self.z_gains = (float(z_gains[0]), float(z_gains[1]))
        self.iid = self.make_internal_dynamics(
            ssc_poles=tuple(ssc_poles), ssc_forcing=ssc_forcing, ssc_init=ssc_init
        )

    def make_internal_dynamics(self, **ssc: Any) -> Any:
        """The IID provider: the stable system center eq (20)."""
        return StableSystemCenter(self.epsilon, self.dt, ssc["ssc_poles"],
                                  ssc["ssc_forcing"], ssc["ssc_init"])

    def initial_state(self) -> Any:
        return self.iid.initial_state()

    def step(self, o: np.ndarray, eta_d: tuple[float, float], ref: Any) -> tuple[float, ...]:
        """``(u1, u2, a1, a2)`` for the float64 observation ``o`` (:func:`iid_lqr_step`)."""
        return iid_lqr_step(o, eta_d, ref.y[2], ref.z[2], self.negative_gain, self.z_gains,
                            self.epsilon, self.step_scales)

    def act(self, observation: np.ndarray, state: Any, k: int) -> tuple[np.ndarray, Any]:
        t = k * self.dt
        ref = self.reference.sample(t)
        eta_d, state = self.iid.update(state, t, ref)
        outputs = self.step(np.asarray(observation, dtype=np.float64), eta_d, ref)
        return self.step_action(outputs), state


class ZeroIIDLQRPolicy(IIDLQRPolicy):
    """The same LQR with ``eta_d = 0`` (Sim 1: leaves a steady lateral error)."""

    def make_internal_dynamics(self, **ssc: Any) -> Any:
        return ZeroInternalDynamics()


class ExactIIDLQRPolicy(IIDLQRPolicy):
    """The same LQR tracking the exact periodic IID (Fourier collocation, per segment).

    Extra option ``iid_points`` (64): collocation points per period.
    """

    def __init__(self, *, iid_points: int = 64, **kwargs: Any) -> None:
        self.iid_points = int(iid_points)
        super().__init__(**kwargs)

    def make_internal_dynamics(self, **ssc: Any) -> Any:
        return ExactInternalDynamics(self.reference, self.epsilon, self.iid_points)
