"""Controller math shared by the PVTOL baselines (Zhu & Chen 2019, sec 2).

One source of truth for the equations every PVTOL policy uses:

* :func:`error_coordinates` -- the coordinate transform eq (12) into external errors
  ``e = (e1..e4)`` and internal states ``eta = (eta1, eta2)``;
* :func:`error_dynamics` -- eq (14) (used by the tests to pin eq 12 against eq 5);
* :func:`pseudo_controls` / :func:`inputs_from_pseudo_controls` -- eq (13) and its inverse
  eq (31);
* :func:`nonminimum_phase_linearization`, :func:`lqr_design` -- the LQR of eqs (28)-(29);
* :func:`internal_error_nonlinearity` -- ``Omega = (alpha1, alpha2 - beta)`` of eqs (17), (24);
* :func:`high_gain_z` -- the minimum-phase loop eq (27);
* :class:`PVTOLBaseline` -- the policy plumbing (observation decoding, time, action mapping)
  the five baselines share.

Every controller quantity uses the *model* coupling ``epsilon`` (``model_epsilon`` option),
which defaults to the env's declared one, so model/plant mismatch can be studied.

Why compiled. A residual policy runs a baseline inside every env step (``train/run/residual.py``),
so a baseline step costs as much as the env step or more. The equations a step evaluates are
:func:`~airship_gym.jit.jit` functions on floats and tuples (no array per step; inlined
into the baselines' compiled steps, ``NUMBA_DISABLE_JIT=1`` runs the same source as Python);
the numpy functions around them serve the tests and the set-up. Each keeps the operation
order of the numpy code it replaced, so every rollout stays bitwise what it was
(``tests/test_baseline_rollouts.py``): :func:`dot4` and :func:`matvec4` add the products in
the order numpy's dot and 4x4 matrix-vector product do.
"""

from __future__ import annotations

import math
from dataclasses import dataclass
from typing import Any, NamedTuple

import numpy as np
import scipy.linalg

from airship_gym.jit import jit, python_function
from airship_gym.policy import AnalyticPolicy
from airship_gym.tasks.pvtol import action_from_control
from airship_gym.validation import check_range

PAPER_EPSILON = 0.5
"""Coupling used throughout the paper's simulations (sec 3)."""
PAPER_LQR_Q = (10.0, 0.02, 0.02, 0.02)
"""Diagonal of the LQR state weight that reproduces the printed gains (sec 3, with R = 1)."""
PAPER_LQR_R = 1.0
PAPER_LQR_GAIN = (-3.1623, 5.3487, 8.7283, 12.3428)
"""``[k1^, k2^, k3^, k4^]`` printed in sec 3 for ``epsilon = 0.5``."""
PAPER_Z_GAINS = (1.5, 4.0)
"""``(k1, k2)`` printed in sec 3 for the high-gain loop eq (27)."""


# --------------------------------------------------------------------- coordinates
def error_coordinates(
    x: np.ndarray, y_ref: tuple[float, float], z_ref: tuple[float, float], epsilon: float
) -> tuple[np.ndarray, np.ndarray]:
    """Eq (12): state ``x = (y, y', z, z', phi, phi')`` -> ``(e1..e4)``, ``(eta1, eta2)``.

    ``y_ref = (y_d, y_d')`` and ``z_ref = (z_d, z_d')``.
    """
    e = np.array([x[0] - y_ref[0], x[1] - y_ref[1], x[2] - z_ref[0], x[3] - z_ref[1]])
    return e, np.array(_internal_coordinates(e, x[4], x[5], epsilon))


@jit(inline=True)
def internal_coordinates(
    e: tuple[float, ...], phi: float, phi_dot: float, epsilon: float
) -> tuple[float, float]:
    """Eq (12), last two rows: ``eta1 = x5``, ``eta2 = eps x6 - e2 cos x5 - e4 sin x5``."""
    return phi, epsilon * phi_dot - e[1] * math.cos(phi) - e[3] * math.sin(phi)


@jit(inline=True)
def observed_coordinates(
    o: np.ndarray, epsilon: float
) -> tuple[tuple[float, float, float, float], tuple[float, float], float]:
    """Eq (12) of an observation (float64): ``(e1..e4)``, ``(eta1, eta2)`` and ``phi'``.

    ``obs[0:4] = (e_y, e_z, e_y', e_z')`` give ``e = (e_y, e_y', e_z, e_z')``,
    ``phi = atan2(obs[4], obs[5])`` (``sin``, ``cos``) and ``phi' = obs[6]``.
    """
    e = (o[0], o[2], o[1], o[3])
    phi = math.atan2(o[4], o[5])
    return e, internal_coordinates(e, phi, o[6], epsilon), o[6]


_internal_coordinates = python_function(internal_coordinates)
_observed_coordinates = python_function(observed_coordinates)


def error_dynamics(
    e: np.ndarray, eta: np.ndarray, v: np.ndarray, yd_dd: float, zd_dd: float, epsilon: float
) -> tuple[np.ndarray, np.ndarray]:
    """Eq (14): ``(de/dt, deta/dt)`` for pseudo-controls ``v = (v1, v2)``."""
    c, s = math.cos(eta[0]), math.sin(eta[0])
    eta1_dot = (eta[1] + e[1] * c + e[3] * s) / epsilon  # eq (14), row 5
    eta2_dot = (
        eta1_dot * (e[1] * s - e[3] * c) + yd_dd * c + (1.0 + zd_dd) * s  # eq (14), row 6
    )
    return np.array([e[1], v[0], e[3], v[1]]), np.array([eta1_dot, eta2_dot])


def pseudo_controls(
    u: np.ndarray, phi: float, yd_dd: float, zd_dd: float, epsilon: float
) -> np.ndarray:
    """Eq (13): physical inputs ``(u1, u2)`` -> pseudo-controls ``(v1, v2) = (e2', e4')``."""
    c, s = math.cos(phi), math.sin(phi)
    return np.array([
        u[1] * epsilon * c - u[0] * s - yd_dd,  # eq (13), v1
        u[0] * c + u[1] * epsilon * s - 1.0 - zd_dd,  # eq (13), v2
    ])


@jit(inline=True)
def inputs_from_pseudo_controls(
    v: tuple[float, float], phi: float, yd_dd: float, zd_dd: float, epsilon: float
) -> tuple[float, float]:
    """Eq (31): pseudo-controls ``(v1, v2)`` -> physical inputs ``(u1, u2)``."""
    c, s = math.cos(phi), math.sin(phi)
    ay = v[0] + yd_dd
    az = v[1] + zd_dd + 1.0
    return (
        az * c - ay * s,  # eq (31), u1
        (az * s + ay * c) / epsilon,  # eq (31), u2
    )


@jit(inline=True)
def tracking_inputs(
    v1: float, e: tuple[float, ...], phi: float, yd_dd: float, zd_dd: float,
    z_gains: tuple[float, float], epsilon: float,
) -> tuple[float, float]:
    """The inputs eq (31) of the lateral pseudo-control ``v1`` with ``v2`` of the
    minimum-phase loop eq (27) (:func:`high_gain_z`)."""
    v2 = high_gain_z(e[2], e[3], z_gains)  # eq (27)
    return inputs_from_pseudo_controls((v1, v2), phi, yd_dd, zd_dd, epsilon)  # eq (31)


# ------------------------------------------------------- non-minimum-phase subsystem
def internal_matrix(epsilon: float) -> np.ndarray:
    """Eq (22): ``Q1 = A_phi = [[0, 1/eps], [1, 0]]``, the linear part of eqs (16), (19)."""
    return np.array([[0.0, 1.0 / epsilon], [1.0, 0.0]])


def nonminimum_phase_linearization(epsilon: float) -> tuple[np.ndarray, np.ndarray]:
    """``(A, b)`` of eq (28) for ``z = (e1, e2, d_eta1, d_eta2)`` (linear part of eq 26)."""
    a = np.zeros((4, 4))
    a[0, 1] = 1.0  # eq (26): e1' = e2
    a[2, 1] = a[2, 3] = 1.0 / epsilon  # eq (26): d_eta1' = e2/eps + d_eta2/eps (+ alpha1)
    a[3, 2] = 1.0  # eq (26): d_eta2' = d_eta1 (+ alpha2 - beta)
    b = np.array([[0.0], [1.0], [0.0], [0.0]])  # eq (26): e2' = v1
    return a, b


@dataclass(frozen=True)
class LQRDesign:
    """The LQR of eq (29): gain ``k = R^-1 b^T P`` and the Riccati solution ``P``."""

    epsilon: float
    gain: np.ndarray
    riccati: np.ndarray
    a: np.ndarray
    b: np.ndarray


def lqr_design(
    epsilon: float,
    q: tuple[float, ...] = PAPER_LQR_Q,
    r: float = PAPER_LQR_R,
) -> LQRDesign:
    """Solve ``A^T P + P A + Q - P b R^-1 b^T P = 0`` (eq 29) for the model ``epsilon``."""
    a, b = nonminimum_phase_linearization(epsilon)
    p = scipy.linalg.solve_continuous_are(a, b, np.diag(q), np.array([[r]]))
    gain = (b.T @ p / r).ravel()  # eq (29): k^ = R^-1 B^T P
    return LQRDesign(epsilon, gain, p, a, b)


@jit(inline=True)
def tracking_error(
    e: tuple[float, ...], eta: tuple[float, float], eta_d: tuple[float, float]
) -> tuple[float, float, float, float]:
    """``z = (e1, e2, eta1 - eta1d, eta2 - eta2d)``, the state of eq (28)."""
    return e[0], e[1], eta[0] - eta_d[0], eta[1] - eta_d[1]


@jit(inline=True)
def dot4(a: tuple[float, ...], b: tuple[float, ...]) -> float:
    """``a @ b`` of two 4-vectors as numpy computes it: the products added in order."""
    return a[0] * b[0] + a[1] * b[1] + a[2] * b[2] + a[3] * b[3]


@jit(inline=True)
def matvec4(m: tuple[tuple[float, ...], ...], z: tuple[float, ...]) -> tuple[float, ...]:
    """``m @ z`` of a C-ordered 4x4 matrix as numpy computes it here (OpenBLAS's dgemv
    kernel, measured: each row adds the products of columns 0, 2 and of 1, 3, then the two)."""
    return (
        (m[0][0] * z[0] + m[0][2] * z[2]) + (m[0][1] * z[1] + m[0][3] * z[3]),
        (m[1][0] * z[0] + m[1][2] * z[2]) + (m[1][1] * z[1] + m[1][3] * z[3]),
        (m[2][0] * z[0] + m[2][2] * z[2]) + (m[2][1] * z[1] + m[2][3] * z[3]),
        (m[3][0] * z[0] + m[3][2] * z[2]) + (m[3][1] * z[1] + m[3][3] * z[3]),
    )


@jit(inline=True)
def lqr_pseudo_control(negative_gain: tuple[float, ...], z: tuple[float, ...]) -> float:
    """Eq (30): ``v1 = -k^ . z`` (``negative_gain = -k^``)."""
    return dot4(negative_gain, z)  # eq (30)


@jit(inline=True)
def internal_error_nonlinearity(
    e: tuple[float, ...], eta: tuple[float, float], eta1_d: float, yd_dd: float, zd_dd: float,
    epsilon: float,
) -> tuple[float, float]:
    """``Omega = (alpha1, alpha2 - beta)``, the nonlinear part of eq (28) (eqs 17, 19, 24)."""
    c, s = math.cos(eta[0]), math.sin(eta[0])
    alpha1 = (e[1] * c + e[3] * s - e[1]) / epsilon  # eq (17)
    alpha2 = (
        (eta[1] + e[1] * c + e[3] * s) * (e[1] * s - e[3] * c) / epsilon
        + yd_dd * c + (1.0 + zd_dd) * s - eta[0]  # eq (17)
    )
    return alpha1, alpha2 - ideal_internal_forcing(eta1_d, yd_dd, zd_dd)


@jit(inline=True)
def ideal_internal_forcing(eta1_d: float, yd_dd: float, zd_dd: float) -> float:
    """``beta`` of eq (19): ``y_d'' cos(eta1d) + (1 + z_d'') sin(eta1d) - eta1d``."""
    return yd_dd * math.cos(eta1_d) + (1.0 + zd_dd) * math.sin(eta1_d) - eta1_d  # eq (19)


@jit(inline=True)
def high_gain_z(e3: float, e4: float, gains: tuple[float, float] = PAPER_Z_GAINS) -> float:
    """Minimum-phase loop eq (27), ``v2 = -k1 e3 - k2 e4``.

    ``gains = (k1, k2)`` as printed (1.5, 4). We follow the polynomial statement under
    eq (27), ``p^2 + k2 p + k1`` (k1 on the error, k2 on its rate); the print of eq (27)
    itself swaps them (``-k1 e4 - k2 e3``) -- both assignments are Hurwitz, the polynomial one
    is overdamped (poles -0.42, -3.58) and is the usual convention; pass ``(4.0, 1.5)`` for
    the literal print (poles -0.75 +- 1.85j).
    """
    k1, k2 = gains
    return -k1 * e3 - k2 * e4  # eq (27), with the polynomial's k1/k2 assignment


# ------------------------------------------------------------------ policy plumbing
OBSERVED_STATE = 7
"""The observation entries the baselines read: ``obs[0:7]`` = ``(e_y, e_z, e_y', e_z', sin phi,
cos phi, phi')`` (the rest, feedforward and preview, is for learned policies)."""

class ActionScales(NamedTuple):
    """The env's action map: the input change of the actions -1 and +1 of each input (the
    first fields of :class:`~airship_gym.tasks.pvtol.PVTOLTask`)."""

    u1_below: float
    u1_above: float
    u2_below: float
    u2_above: float


NO_ACTION_SCALES = (1.0, 1.0, 1.0, 1.0)
"""What a compiled step gets without the env's scales (its action is then not used)."""


@jit(inline=True)
def step_outputs(
    u: tuple[float, float], scales: tuple[float, float, float, float]
) -> tuple[float, float, float, float]:
    """A compiled step's ``(u1, u2, a1, a2)``: the inputs and their normalized action (the
    env's map, :func:`~airship_gym.tasks.pvtol.action_from_control`)."""
    a1, a2 = action_from_control(u[0], u[1],
                                 ActionScales(scales[0], scales[1], scales[2], scales[3]))
    return u[0], u[1], a1, a2


@dataclass
class PVTOLStep:
    """One decoded observation: time, eq (12) coordinates and the reference sample."""

    t: float
    e: np.ndarray
    eta: np.ndarray
    phi: float
    phi_dot: float
    ref: Any


class PVTOLBaseline(AnalyticPolicy):
    """Shared plumbing of the PVTOL baselines.

    Reads only the observation and the env's declared parameters: ``epsilon``, the control
    period ``dt`` (the env's ``control_period``), ``episode_duration``, ``reference`` and the
    action mapping ``control_to_action``, whose scales ``action_scales`` (:class:`ActionScales`)
    let the compiled steps map the inputs themselves (:meth:`step_action`). Time is the
    policy's own clock, ``t = step * dt`` (:class:`~airship_gym.policy.AnalyticPolicy` counts
    the steps from the episode start; :meth:`start_step` reads a later start from the reset's
    ``info["time"]``), and the exact reference derivatives are taken from
    ``reference.sample(t)``; the observation gives the errors ``obs[0:4]``,
    ``phi = atan2(obs[4], obs[5])`` and ``phi' = obs[6]``.
    """

    obs_shape = (OBSERVED_STATE,)  # 1-D observations (the length varies with the preview)

    def __init__(
        self,
        epsilon: float,
        dt: float,
        episode_duration: float,
        reference: Any,
        control_to_action: Any,
        model_epsilon: float | None = None,
        action_scales: tuple[float, float, float, float] | None = None,
    ) -> None:
        self.plant_epsilon = float(epsilon)
        # the env's epsilon range (0, 10], by the envs' own rule (a number, not a string)
        self.epsilon = (float(epsilon) if model_epsilon is None else
                        check_range("model_epsilon", model_epsilon, 0.0, 10.0, open_low=True))
        self.dt = float(dt)
        self.episode_duration = float(episode_duration)
        self.reference = reference
        self.control_to_action = control_to_action
        self.action_scales = None if action_scales is None else ActionScales(
            *map(float, action_scales))
        self.step_scales = NO_ACTION_SCALES if action_scales is None else tuple(
            self.action_scales)
        """The scales a compiled step gets (:func:`step_outputs`)."""

    def sync_actuators(self, env: Any) -> None:
        """Follow ``env``'s current action map (an env with ``bounds_scale_range`` draws new
        input bounds at every reset; the evaluator's ``run_episode`` and the residual wrapper
        call this after each reset)."""
        if self.action_scales is not None:
            self.action_scales = ActionScales(*map(float, env.unwrapped.task[:4]))
            self.step_scales = tuple(self.action_scales)

    @classmethod
    def env_parameters(cls, env: Any) -> dict[str, Any]:
        """The declared parameters of ``env`` (possibly wrapped) a baseline may use."""
        u = env.unwrapped
        return {
            "epsilon": u.epsilon,
            "dt": u.control_period,
            "episode_duration": u.episode_duration,
            "reference": u.reference,
            "control_to_action": u.control_to_action,
            "action_scales": ActionScales(*u.task[:4]),
        }

    @classmethod
    def from_env(cls, env: Any, **options: Any) -> PVTOLBaseline:
        """Build the policy for ``env`` (options: ``model_epsilon`` and the class's own)."""
        return cls(**cls.env_parameters(env), **options)

    def start_step(self, info: dict[str, Any]) -> int:
        """The control step of an episode start at ``info["time"]`` (0 without one)."""
        return round(float(info.get("time", 0.0)) / self.dt)

    def decode(self, observation: np.ndarray, step: int) -> PVTOLStep:
        """Eq (12) coordinates of one observation at control step ``step`` (with the model
        ``epsilon``; :func:`observed_coordinates`)."""
        e, eta, phi_dot = _observed_coordinates(
            np.asarray(observation, dtype=float).tolist(), self.epsilon)
        t = step * self.dt
        return PVTOLStep(t, np.array(e), np.array(eta), eta[0], phi_dot,
                         self.reference.sample(t))

    def action(self, u: Any) -> np.ndarray:
        """Physical ``(u1, u2)`` -> normalized action, clipped to [-1, 1]."""
        a = np.asarray(self.control_to_action(np.asarray(u, dtype=float)), dtype=float)
        return np.minimum(np.maximum(a, -1.0), 1.0)  # np.clip's values (NaN kept), ~2 us less

    def step_action(self, outputs: tuple[float, ...]) -> np.ndarray:
        """The action of a compiled step's ``(u1, u2, a1, a2, ...)`` (:func:`step_outputs`):
        its own ``(a1, a2)`` with the env's scales, else :meth:`action` of ``(u1, u2)``."""
        if self.action_scales is None:
            return self.action(outputs[:2])
        return np.array(outputs[2:4])
