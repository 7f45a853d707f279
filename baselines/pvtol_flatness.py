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

The predict ``state`` holds the extension ``(w, w')`` and the time it refers to. A step is the
exact IID's derivatives and one compiled law, :func:`flatness_step` (why compiled:
:mod:`baselines.pvtol_coordinates`); powers are the C library's ``pow``
(:func:`~airship_gym.elementwise.power`) and the phasor products numpy's
(:func:`~airship_gym.elementwise.complex_product`), as in the numpy code they replaced.
"""

from __future__ import annotations

import math
from dataclasses import dataclass
from typing import Any

import numpy as np

from airship_gym.elementwise import complex_product, power
from airship_gym.jit import jit
from baselines.pvtol_coordinates import (
    PVTOLBaseline,
    dot4,
    observed_coordinates,
    step_outputs,
)
from baselines.pvtol_ideal_internal_dynamics import ExactInternalDynamics

FLAT_REFERENCES = ("output", "exact-iid")

Vector5 = tuple[float, float, float, float, float]


@jit(inline=True)
def unit_phasor_derivatives(eta: Any) -> tuple[complex, ...]:
    """Derivatives 0..4 of ``exp(j eta(t))`` from those of ``eta`` (Faa di Bruno)."""
    e0, e1, e2, e3, e4 = eta[0], eta[1], eta[2], eta[3], eta[4]
    g = complex(math.cos(e0), math.sin(e0))
    j = 1j
    terms = (
        complex(1.0, 0.0),
        j * e1,
        j * e2 - power(e1, 2.0),
        j * e3 - 3.0 * e1 * e2 - j * power(e1, 3.0),
        j * e4 - 4.0 * e1 * e3 - 3.0 * power(e2, 2.0) - 6.0 * j * power(e1, 2.0) * e2
        + power(e1, 4.0),
    )
    d0 = complex_product(g.real, g.imag, terms[0].real, terms[0].imag)  # g * terms
    d1 = complex_product(g.real, g.imag, terms[1].real, terms[1].imag)
    d2 = complex_product(g.real, g.imag, terms[2].real, terms[2].imag)
    d3 = complex_product(g.real, g.imag, terms[3].real, terms[3].imag)
    d4 = complex_product(g.real, g.imag, terms[4].real, terms[4].imag)
    return (complex(d0[0], d0[1]), complex(d1[0], d1[1]), complex(d2[0], d2[1]),
            complex(d3[0], d3[1]), complex(d4[0], d4[1]))


@jit(inline=True)
def flat_reference(
    eta: Any, y_d: Vector5, z_d: Vector5, epsilon: float
) -> tuple[Vector5, Vector5]:
    """Flat-output reference ``(y_fd, z_fd)`` and derivatives 0..4 of the output reference
    ``y_d, z_d`` (0..4) and the roll ``eta`` (0..4): ``y_d - eps Im g``, ``z_d + eps Re g``,
    ``g = exp(j eta)`` (:func:`unit_phasor_derivatives`)."""
    g = unit_phasor_derivatives(eta)  # exp(j eta1d): cos + j sin
    y_fd = (y_d[0] - epsilon * g[0].imag, y_d[1] - epsilon * g[1].imag,
            y_d[2] - epsilon * g[2].imag, y_d[3] - epsilon * g[3].imag,
            y_d[4] - epsilon * g[4].imag)
    z_fd = (z_d[0] + epsilon * g[0].real, z_d[1] + epsilon * g[1].real,
            z_d[2] + epsilon * g[2].real, z_d[3] + epsilon * g[3].real,
            z_d[4] + epsilon * g[4].real)
    return y_fd, z_fd


@jit
def flatness_step(
    o: np.ndarray, eta: np.ndarray, y_d: Vector5, z_d: Vector5, restart: bool, w: float,
    w_dot: float, gains: tuple[float, ...], eps: float, h: float,
    scales: tuple[float, float, float, float],
) -> tuple[float, float, float, float, float, float]:
    """Physical ``(u1, u2)`` and the action (env scales ``scales``) for observation ``o``
    (float64), and the extension ``(w, w')`` after the step ``h`` (``restart``: started at
    the reference's thrust instead of ``w, w_dot``)."""
    e, internal, w_phi = observed_coordinates(o, eps)
    phi = internal[0]
    s, c = math.sin(phi), math.cos(phi)
    y_fd, z_fd = flat_reference(eta, y_d, z_d, eps)
    if restart:
        # start the extension at the thrust that best matches the reference acceleration
        w, w_dot = max(-s * y_fd[2] + c * (z_fd[2] + 1.0), 0.1), 0.0
    # flat-output errors 0..3 from the observation (errors are actual - desired)
    ey, ez, ey_dot, ez_dot = e[0], e[2], e[1], e[3]
    err_y = (
        ey + y_d[0] - eps * s - y_fd[0],
        ey_dot + y_d[1] - eps * c * w_phi - y_fd[1],
        -w * s - y_fd[2],
        -w_dot * s - w * c * w_phi - y_fd[3],
    )
    err_z = (
        ez + z_d[0] + eps * c - z_fd[0],
        ez_dot + z_d[1] - eps * s * w_phi - z_fd[1],
        w * c - 1.0 - z_fd[2],
        w_dot * c - w * s * w_phi - z_fd[3],
    )
    nu = (y_fd[4] - dot4(gains, err_y), z_fd[4] - dot4(gains, err_z))
    # y_f'''' = -w'' s - 2 w' c phi' + w s phi'^2 - w c phi''
    # z_f'''' =  w'' c - 2 w' s phi' - w c phi'^2 - w s phi''
    r1 = nu[0] - (-2.0 * w_dot * c * w_phi + w * s * power(w_phi, 2.0))
    r2 = nu[1] - (-2.0 * w_dot * s * w_phi - w * c * power(w_phi, 2.0))
    w_ddot = -s * r1 + c * r2
    phi_ddot = (-c * r1 - s * r2) / max(w, 1e-3)  # decoupling matrix singular at w = 0
    u = (w + eps * power(w_phi, 2.0), phi_ddot)  # u1 = w + eps phi'^2, u2 = phi'' (eq 5)
    u1, u2, a1, a2 = step_outputs(u, scales)
    return u1, u2, a1, a2, w + h * w_dot + 0.5 * h * h * w_ddot, w_dot + h * w_ddot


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
        self._gains = tuple(self.gains.tolist())
        self.iid = (ExactInternalDynamics(self.reference, self.epsilon, int(iid_points))
                    if flat_reference == "exact-iid" else None)

    def roll_reference(self, t: float, ref: Any) -> np.ndarray:
        """``eta1d`` and its derivatives 0..4 (zeros for the ``"output"`` flat reference)."""
        return np.zeros(5) if self.iid is None else self.iid.derivatives(t, ref, order=4)

    def flat_reference_derivatives(self, t: float, ref: Any) -> tuple[np.ndarray, np.ndarray]:
        """Flat-output reference ``(y_fd, z_fd)`` and derivatives 0..4."""
        y_fd, z_fd = flat_reference(self.roll_reference(t, ref), ref.y, ref.z, self.epsilon)
        return np.array(y_fd), np.array(z_fd)

    def act(self, observation: np.ndarray, state: Any, k: int) -> tuple[np.ndarray, Any]:
        t = k * self.dt
        ref = self.reference.sample(t)
        restart = state is None or abs(state.t - t) > 0.5 * self.dt
        w, w_dot = (0.0, 0.0) if restart else (state.w, state.w_dot)
        outputs = flatness_step(
            np.asarray(observation, dtype=np.float64), self.roll_reference(t, ref), ref.y,
            ref.z, restart, w, w_dot, self._gains, self.epsilon, self.dt, self.step_scales)
        return self.step_action(outputs), ExtensionState(t + self.dt, *outputs[4:])
