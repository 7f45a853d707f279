"""Ideal internal dynamics (IID) of the PVTOL: the bounded roll the outputs' tracking demands.

With the external errors at zero, eq (14) leaves ``eps eta1'' = y_d'' cos(eta1) + (1 + z_d'')
sin(eta1)`` (eqs 18-19; ``eta2 = eps eta1'``), unstable forward and backward in time (eq 10),
so its bounded solution must be computed rather than integrated. Three providers, one
interface ``update(state, t, sample) -> (eta_d, state)``:

* :class:`ZeroInternalDynamics` -- ``eta_d = 0`` (Sim 1's foil);
* :class:`StableSystemCenter` -- the paper's causal stable-system-center filter (eqs 20-23,
  Shkolnikov & Shtessel 2002 = paper ref [9]) driven by the exosystem of the reference
  frequency; exact for the linear part of eq (19), so a small residual remains;
* :class:`ExactInternalDynamics` -- the exact periodic bounded solution of the nonlinear IID
  for each circle segment (Fourier collocation + Newton), computed at construction.

``eta_d = (eta1d, eta2d)`` in the coordinates of eq (12).
"""

from __future__ import annotations

import math
from dataclasses import dataclass
from typing import Any

import numpy as np

from baselines.pvtol_coordinates import ideal_internal_forcing, internal_matrix

SSC_POLES = (1.0, 2.0)
"""``(c0, c1)`` of eq (20): ``lambda^2 + 2 lambda + 1``, the paper's double pole at -1."""


# ----------------------------------------------------------------------- exosystem
def exosystem_propagate(
    a: float, a_dot: float, omega: float, tau: float
) -> tuple[float, float]:
    """Eq (23): advance a sinusoid of frequency ``omega`` (value ``a``, rate ``a_dot``) by tau."""
    if omega == 0.0:
        return a + a_dot * tau, a_dot
    c, s = math.cos(omega * tau), math.sin(omega * tau)
    return a * c + a_dot / omega * s, a_dot * c - a * omega * s


def linear_steady_state(
    yd_dd: float, yd_ddd: float, omega: float, epsilon: float
) -> tuple[np.ndarray, np.ndarray]:
    """Bounded response ``(eta_d, eta_d')`` of eq (19) linearized (``beta = y_d''``).

    ``y_d''`` is a sinusoid of frequency ``omega`` with the given value and rate at this
    instant: phasor ``A = y_d'' - j y_d'''/omega``, ``eta_d = Re[(j omega I - Q1)^-1 b A]``.
    """
    q1 = internal_matrix(epsilon)
    s = 1j * omega
    phasor = yd_dd - 1j * yd_ddd / omega if omega != 0.0 else complex(yd_dd)
    x = np.linalg.solve(s * np.eye(2) - q1, np.array([0.0, 1.0]) * phasor)
    return x.real, (s * x).real


def system_center_gains(
    epsilon: float, omega: float, poles: tuple[float, float] = SSC_POLES
) -> tuple[np.ndarray, np.ndarray]:
    """``(P0, P1)`` of eq (21) for the exosystem ``lambda^2 + omega^2`` (eq 23).

    With ``N = (I + p0 Q1^-2)^-1``: ``P1 = (I + c1 Q1^-1 + c0 Q1^-2) N - I`` and
    ``P0 = c0 Q1^-1 - (P1 + I) p0 Q1^-1``, ``p0 = omega^2`` (exosystem coefficient).
    """
    c0, c1 = poles
    eye = np.eye(2)
    qi = np.linalg.inv(internal_matrix(epsilon))  # eq (22)
    p0 = omega**2  # eq (23): P(lambda) = lambda^2 + omega^2, p1 = 0
    # eq (21); the print's "I + 2 Q1^-1 + Q1^-2" is this with the paper's c1 = 2, c0 = 1
    # (derivation: steady state of eq 20 equals the bounded solution of eq 19 modulo P)
    n = np.linalg.inv(eye + p0 * qi @ qi)
    p1_mat = (eye + c1 * qi + c0 * qi @ qi) @ n - eye  # eq (21)
    # paper typo: eq (21) writes "p0" for both the filter matrix and, on the right, the
    # exosystem coefficient omega^2 (derivation as above)
    p0_mat = c0 * qi - (p1_mat + eye) @ (p0 * qi)  # eq (21)
    return p0_mat, p1_mat


# ------------------------------------------------------------------------ providers
class ZeroInternalDynamics:
    """``eta_d = 0``: the internal dynamics regulated to zero (Sim 1, Figs. 6-9)."""

    def initial_state(self) -> None:
        return None

    def update(self, state: Any, t: float, sample: Any) -> tuple[np.ndarray, Any]:
        return np.zeros(2), None


@dataclass
class SystemCenterState:
    """Filter state of eq (20) and the exosystem it was designed for."""

    t: float
    segment: int
    p0: np.ndarray
    p1: np.ndarray
    x: np.ndarray  # (eta1d, eta2d, eta1d', eta2d')


class StableSystemCenter:
    """Causal IID filter eq (20), ``eta'' + c1 eta' + c0 eta = -(P1 theta' + P0 theta)``.

    ``theta = (0, beta)`` is the forcing of eq (19) with ``beta`` evaluated on the filter's
    own ``eta1d`` (``forcing="nonlinear"``, the paper's) or its linear part ``y_d''``
    (``"linear"``). Inside a step the reference accelerations are propagated by the exosystem
    eq (23) from ``sample(t)``; when the reference segment (and so ``omega``) changes, the
    gains eq (21) are recomputed and the filter is re-initialized at the linear steady state
    of the new segment (``init="steady"``) or at zero (``init="zero"``).
    """

    def __init__(
        self,
        epsilon: float,
        dt: float,
        poles: tuple[float, float] = SSC_POLES,
        forcing: str = "nonlinear",
        init: str = "steady",
    ) -> None:
        if forcing not in ("nonlinear", "linear"):
            raise ValueError(f"forcing must be 'nonlinear' or 'linear', got {forcing!r}")
        if init not in ("steady", "zero"):
            raise ValueError(f"init must be 'steady' or 'zero', got {init!r}")
        self.epsilon, self.dt, self.poles = epsilon, dt, poles
        self.forcing, self.init = forcing, init

    def initial_state(self) -> None:
        return None

    def start(self, t: float, sample: Any) -> SystemCenterState:
        """Design eq (21) for ``sample.omega`` and initialize the filter at time ``t``."""
        p0, p1 = system_center_gains(self.epsilon, sample.omega, self.poles)
        x = np.zeros(4)
        if self.init == "steady":
            eta, eta_dot = linear_steady_state(sample.y[2], sample.y[3], sample.omega,
                                               self.epsilon)
            x = np.concatenate([eta, eta_dot])
        return SystemCenterState(t, sample.segment, p0, p1, x)

    def rhs(self, st: SystemCenterState, x: np.ndarray, acc: tuple[float, ...]) -> np.ndarray:
        """``d/dt (eta_d, eta_d')`` of eq (20); ``acc = (y'', y''', z'', z''')`` of the ref."""
        yd2, yd3, zd2, zd3 = acc
        c0, c1 = self.poles
        eta1, eta1_dot = x[0], x[2]
        if self.forcing == "nonlinear":
            beta = ideal_internal_forcing(eta1, yd2, zd2)  # eq (19)
            c, s = math.cos(eta1), math.sin(eta1)
            beta_dot = yd3 * c + zd3 * s + (-yd2 * s + (1.0 + zd2) * c - 1.0) * eta1_dot
        else:
            beta, beta_dot = yd2, yd3
        theta = np.array([0.0, beta])  # eq (19): forcing b * beta
        theta_dot = np.array([0.0, beta_dot])
        # paper typo: eq (20) prints eta_d' as the first term; it is eta_d'' (second order)
        eta_dd = -c1 * x[2:] - c0 * x[:2] - (st.p1 @ theta_dot + st.p0 @ theta)  # eq (20)
        return np.concatenate([x[2:], eta_dd])

    def update(
        self, state: SystemCenterState | None, t: float, sample: Any
    ) -> tuple[np.ndarray, SystemCenterState]:
        """``eta_d(t)``, then advance the filter to ``t + dt`` (RK4, exosystem-driven)."""
        if state is None or state.segment != sample.segment or abs(state.t - t) > 0.5 * self.dt:
            state = self.start(t, sample)
        omega, h = sample.omega, self.dt

        def acc(tau: float) -> tuple[float, ...]:
            y2, y3 = exosystem_propagate(sample.y[2], sample.y[3], omega, tau)  # eq (23)
            z2, z3 = exosystem_propagate(sample.z[2], sample.z[3], omega, tau)
            return y2, y3, z2, z3

        x = state.x
        a0, am, a1 = acc(0.0), acc(0.5 * h), acc(h)
        k1 = self.rhs(state, x, a0)
        k2 = self.rhs(state, x + 0.5 * h * k1, am)
        k3 = self.rhs(state, x + 0.5 * h * k2, am)
        k4 = self.rhs(state, x + h * k3, a1)
        x_next = x + h / 6.0 * (k1 + 2.0 * k2 + 2.0 * k3 + k4)
        eta_d = x[:2].copy()
        return eta_d, SystemCenterState(t + h, state.segment, state.p0, state.p1, x_next)


@dataclass(frozen=True)
class PeriodicInternalDynamics:
    """Exact bounded IID of one circle segment as a Fourier series in ``t - t0``."""

    t0: float
    omega: float
    harmonics: np.ndarray  # integer wavenumbers k
    coefficients: np.ndarray  # complex c_k: eta1d(t) = sum_k c_k exp(j k omega (t - t0))
    residual: float

    def derivatives(self, t: float, order: int = 1) -> np.ndarray:
        """``(eta1d, eta1d', ..., eta1d^(order))`` at time ``t``."""
        jk = 1j * self.harmonics * self.omega
        phasors = self.coefficients * np.exp(jk * (t - self.t0))
        return np.array([float(np.real(np.sum(phasors * jk**m))) for m in range(order + 1)])


def periodic_internal_dynamics(
    t0: float,
    accelerations: tuple[float, float, float, float],
    omega: float,
    epsilon: float,
    n: int = 64,
    tol: float = 1e-13,
) -> PeriodicInternalDynamics:
    """Periodic solution of ``eps eta'' = y_d'' cos(eta) + (1 + z_d'') sin(eta)`` (eqs 14, 19).

    ``accelerations = (y_d'', y_d''', z_d'', z_d''')`` at ``t0``; the circle's accelerations
    are sinusoids of frequency ``omega > 0`` (eq 23). Collocation on ``n`` points of one
    period with the spectral second derivative, solved by Newton from the linear solution.
    """
    if not omega > 0.0:
        raise ValueError(f"the exact IID needs a periodic reference (omega > 0), got {omega}")
    period = 2.0 * math.pi / omega
    tau = np.arange(n) * period / n
    yd2 = np.array([exosystem_propagate(accelerations[0], accelerations[1], omega, s)[0]
                    for s in tau])
    zd2 = np.array([exosystem_propagate(accelerations[2], accelerations[3], omega, s)[0]
                    for s in tau])
    k = np.fft.fftfreq(n, d=1.0 / n)
    k[n // 2] = 0.0  # drop the Nyquist mode (its amplitude is ~1e-30 here)
    d2 = np.real(np.fft.ifft(-(k * omega)[:, None] ** 2 * np.fft.fft(np.eye(n), axis=0),
                             axis=0))
    eta = -yd2 / (1.0 + epsilon * omega**2)  # linear IID: eps eta'' - eta = y_d''
    for _ in range(50):
        c, s = np.cos(eta), np.sin(eta)
        residual = epsilon * d2 @ eta - (yd2 * c + (1.0 + zd2) * s)  # eq (14) with e = 0
        jac = epsilon * d2 - np.diag(-yd2 * s + (1.0 + zd2) * c)
        step = np.linalg.solve(jac, residual)
        eta = eta - step
        if np.max(np.abs(step)) < tol:
            break
    c, s = np.cos(eta), np.sin(eta)
    res = float(np.max(np.abs(epsilon * d2 @ eta - (yd2 * c + (1.0 + zd2) * s))))
    coeffs = np.fft.fft(eta) / n
    coeffs[n // 2] = 0.0
    return PeriodicInternalDynamics(t0, omega, k, coeffs, res)


class ExactInternalDynamics:
    """Exact periodic IID for each circle segment of ``reference`` (computed at construction).

    Segment starts are ``0`` and ``reference.switch_times``; each segment's accelerations are
    taken from ``reference.sample`` at its start. ``eta_d = (eta1d, eps eta1d')`` (eq 19).
    """

    def __init__(self, reference: Any, epsilon: float, n: int = 64) -> None:
        self.epsilon = epsilon
        self.segments: dict[int, PeriodicInternalDynamics] = {}
        for t0 in (0.0, *reference.switch_times):
            s = reference.sample(t0)
            self.segments[s.segment] = periodic_internal_dynamics(
                t0, (s.y[2], s.y[3], s.z[2], s.z[3]), s.omega, epsilon, n
            )

    def initial_state(self) -> None:
        return None

    def derivatives(self, t: float, sample: Any, order: int = 1) -> np.ndarray:
        """``eta1d`` and its time derivatives up to ``order`` at ``t``."""
        return self.segments[sample.segment].derivatives(t, order)

    def update(self, state: Any, t: float, sample: Any) -> tuple[np.ndarray, Any]:
        d = self.derivatives(t, sample)
        return np.array([d[0], self.epsilon * d[1]]), None  # eq (19): eta1d' = eta2d / eps
