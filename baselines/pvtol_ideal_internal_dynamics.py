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

``eta_d = (eta1d, eta2d)`` in the coordinates of eq (12), a tuple of floats.

The per-step work is compiled (:func:`system_center_step`, :func:`fourier_derivatives`; why:
:mod:`baselines.pvtol_coordinates`) with the operation order of the numpy code it replaced:
the exact IID's complex products round as numpy's
(:func:`~airship_gym.elementwise.complex_product`) and its sums add up as numpy's pairwise
summation (:func:`pairwise_sum`).
"""

from __future__ import annotations

import math
from dataclasses import dataclass, field
from typing import Any

import numpy as np

from airship_gym.elementwise import complex_product, fused_multiply_add
from airship_gym.jit import jit, python_function
from baselines.pvtol_coordinates import ideal_internal_forcing, internal_matrix

SSC_POLES = (1.0, 2.0)
"""``(c0, c1)`` of eq (20): ``lambda^2 + 2 lambda + 1``, the paper's double pole at -1."""


# ----------------------------------------------------------------------- exosystem
@jit(inline=True)
def exosystem_propagate(
    a: float, a_dot: float, omega: float, tau: float
) -> tuple[float, float]:
    """Eq (23): advance a sinusoid of frequency ``omega`` (value ``a``, rate ``a_dot``) by tau."""
    if omega == 0.0:
        return a + a_dot * tau, a_dot
    c, s = math.cos(omega * tau), math.sin(omega * tau)
    return a * c + a_dot / omega * s, a_dot * c - a * omega * s


@jit(inline=True)
def exosystem_accelerations(
    acc: tuple[float, float, float, float], omega: float, tau: float
) -> tuple[float, float, float, float]:
    """Eq (23) for both outputs: ``acc = (y_d'', y_d''', z_d'', z_d''')`` advanced by tau."""
    y2, y3 = exosystem_propagate(acc[0], acc[1], omega, tau)  # eq (23)
    z2, z3 = exosystem_propagate(acc[2], acc[3], omega, tau)
    return y2, y3, z2, z3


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

    def update(self, state: Any, t: float, sample: Any) -> tuple[tuple[float, float], Any]:
        return (0.0, 0.0), None


Matrix2 = tuple[tuple[float, float], tuple[float, float]]
Vector4 = tuple[float, float, float, float]


@dataclass
class SystemCenterState:
    """Filter state of eq (20) and the exosystem it was designed for (gains as row tuples)."""

    t: float
    segment: int
    p0: Matrix2
    p1: Matrix2
    x: Vector4  # (eta1d, eta2d, eta1d', eta2d')


@jit(inline=True)
def system_center_rhs(
    x: Vector4, acc: Vector4, p0: Matrix2, p1: Matrix2, poles: tuple[float, float],
    nonlinear: bool,
) -> Vector4:
    """``d/dt (eta_d, eta_d')`` of eq (20); ``acc = (y'', y''', z'', z''')`` of the ref.

    ``theta = (0, beta)`` (eq 19) is the forcing, with ``beta`` evaluated on the filter's own
    ``eta1d`` (``nonlinear``) or its linear part ``y_d''``.
    """
    yd2, yd3, zd2, zd3 = acc
    c0, c1 = poles
    eta1, eta1_dot = x[0], x[2]
    if nonlinear:
        beta = ideal_internal_forcing(eta1, yd2, zd2)  # eq (19)
        c, s = math.cos(eta1), math.sin(eta1)
        beta_dot = yd3 * c + zd3 * s + (-yd2 * s + (1.0 + zd2) * c - 1.0) * eta1_dot
    else:
        beta, beta_dot = yd2, yd3
    theta = (0.0, beta)  # eq (19): forcing b * beta
    theta_dot = (0.0, beta_dot)
    # P1 theta' + P0 theta, each row's products added in order (numpy's 2x2 @ 2)
    f1 = ((p1[0][0] * theta_dot[0] + p1[0][1] * theta_dot[1])
          + (p0[0][0] * theta[0] + p0[0][1] * theta[1]))
    f2 = ((p1[1][0] * theta_dot[0] + p1[1][1] * theta_dot[1])
          + (p0[1][0] * theta[0] + p0[1][1] * theta[1]))
    # paper typo: eq (20) prints eta_d' as the first term; it is eta_d'' (second order)
    return (x[2], x[3], -c1 * x[2] - c0 * x[0] - f1, -c1 * x[3] - c0 * x[1] - f2)  # eq (20)


@jit(inline=True)
def _axpy(x: Vector4, a: float, k: Vector4) -> Vector4:
    """``x + a k`` of 4-vectors."""
    return (x[0] + a * k[0], x[1] + a * k[1], x[2] + a * k[2], x[3] + a * k[3])


@jit
def system_center_step(
    x: Vector4, acc: Vector4, omega: float, h: float, p0: Matrix2, p1: Matrix2,
    poles: tuple[float, float], nonlinear: bool,
) -> Vector4:
    """The filter eq (20) advanced by ``h`` (classical RK4); the reference accelerations
    ``acc = (y_d'', y_d''', z_d'', z_d''')`` at the step's start are propagated to the stages
    by the exosystem eq (23)."""
    a0 = exosystem_accelerations(acc, omega, 0.0)
    am = exosystem_accelerations(acc, omega, 0.5 * h)
    a1 = exosystem_accelerations(acc, omega, h)
    k1 = system_center_rhs(x, a0, p0, p1, poles, nonlinear)
    k2 = system_center_rhs(_axpy(x, 0.5 * h, k1), am, p0, p1, poles, nonlinear)
    k3 = system_center_rhs(_axpy(x, 0.5 * h, k2), am, p0, p1, poles, nonlinear)
    k4 = system_center_rhs(_axpy(x, h, k3), a1, p0, p1, poles, nonlinear)
    return _axpy(x, h / 6.0, (k1[0] + 2.0 * k2[0] + 2.0 * k3[0] + k4[0],
                              k1[1] + 2.0 * k2[1] + 2.0 * k3[1] + k4[1],
                              k1[2] + 2.0 * k2[2] + 2.0 * k3[2] + k4[2],
                              k1[3] + 2.0 * k2[3] + 2.0 * k3[3] + k4[3]))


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
        self.epsilon, self.dt, self.poles = epsilon, dt, (float(poles[0]), float(poles[1]))
        self.forcing, self.init = forcing, init
        self.nonlinear = forcing == "nonlinear"

    def initial_state(self) -> None:
        return None

    def start(self, t: float, sample: Any) -> SystemCenterState:
        """Design eq (21) for ``sample.omega`` and initialize the filter at time ``t``."""
        p0, p1 = system_center_gains(self.epsilon, sample.omega, self.poles)
        x = (0.0, 0.0, 0.0, 0.0)
        if self.init == "steady":
            eta, eta_dot = linear_steady_state(sample.y[2], sample.y[3], sample.omega,
                                               self.epsilon)
            x = (*eta.tolist(), *eta_dot.tolist())
        return SystemCenterState(t, sample.segment, tuple(map(tuple, p0.tolist())),
                                 tuple(map(tuple, p1.tolist())), x)

    def update(
        self, state: SystemCenterState | None, t: float, sample: Any
    ) -> tuple[tuple[float, float], SystemCenterState]:
        """``eta_d(t)``, then advance the filter to ``t + dt`` (:func:`system_center_step`)."""
        if state is None or state.segment != sample.segment or abs(state.t - t) > 0.5 * self.dt:
            state = self.start(t, sample)
        x, y, z = state.x, sample.y, sample.z
        x_next = system_center_step(x, (y[2], y[3], z[2], z[3]), sample.omega, self.dt,
                                    state.p0, state.p1, self.poles, self.nonlinear)
        return (x[0], x[1]), SystemCenterState(t + self.dt, state.segment, state.p0, state.p1,
                                               x_next)


@jit(inline=True)
def _pairwise_run(values: np.ndarray, start: int, n: int) -> float:
    """numpy's pairwise sum of a run of at most 64 complex entries' real parts: four
    accumulators (entries ``i mod 4``) from 4 entries on, the rest added in order."""
    if n < 4:
        total = 0.0
        for i in range(start, start + n):
            total += values[i]
        return total
    r0, r1, r2, r3 = values[start], values[start + 1], values[start + 2], values[start + 3]
    i = 4
    while i < n - n % 4:
        r0 += values[start + i]
        r1 += values[start + i + 1]
        r2 += values[start + i + 2]
        r3 += values[start + i + 3]
        i += 4
    total = (r0 + r1) + (r2 + r3)
    while i < n:
        total += values[start + i]
        i += 1
    return total


@jit
def pairwise_sum(values: np.ndarray, start: int, n: int) -> float:
    """``values[start:start + n]`` summed as numpy sums the real parts of a complex array of
    ``n`` entries (``np.sum``): runs of at most 64 entries (:func:`_pairwise_run`), a longer
    run halved at a multiple of 4 entries and its halves' sums added.

    numpy recurses; here an explicit stack of the runs waiting for their right half does (a
    cached numba function that calls a recursive one crashes when loaded from the cache)."""
    if n <= 64:
        return _pairwise_run(values, start, n)
    run_start = np.empty(64, np.int64)  # the stack of runs (depth log2(n / 64) + 1)
    run_n = np.empty(64, np.int64)
    left = np.empty(64)  # a run's left-half sum, once has_left
    has_left = np.zeros(64, np.bool_)
    top = 0
    run_start[0], run_n[0] = start, n
    while True:
        m = run_n[top]
        if m > 64:  # descend into the left half
            run_start[top + 1], run_n[top + 1] = run_start[top], (m - m % 8) // 2
            has_left[top + 1] = False
            top += 1
            continue
        value = _pairwise_run(values, run_start[top], m)
        top -= 1
        while top >= 0 and has_left[top]:  # a right half: its run is summed
            value = left[top] + value
            top -= 1
        if top < 0:
            return value
        left[top], has_left[top] = value, True  # a left half: descend into the right one
        half = (run_n[top] - run_n[top] % 8) // 2
        run_start[top + 1], run_n[top + 1] = run_start[top] + half, run_n[top] - half
        has_left[top + 1] = False
        top += 1


@jit
def fourier_derivatives(
    t: float, t0: float, rates: np.ndarray, coefficients: np.ndarray, powers: np.ndarray,
    order: int,
) -> np.ndarray:
    """``Re sum_k c_k (j w_k)^m exp(j w_k (t - t0))`` for ``m = 0..order`` (``rates`` the
    ``w_k = k omega``, ``powers[m]`` the ``(j w_k)^m`` numpy computed).

    numpy's ``exp(j w_k (t - t0))`` is ``cos + j sin`` of ``w_k (t - t0)`` (a zero real
    part); its complex products are :func:`~airship_gym.elementwise.complex_product`."""
    n = rates.size
    tau = t - t0
    phasor_re = np.empty(n)
    phasor_im = np.empty(n)
    for k in range(n):
        angle = rates[k] * tau
        c = coefficients[k]
        phasor_re[k], phasor_im[k] = complex_product(c.real, c.imag, math.cos(angle),
                                                     math.sin(angle))
    out = np.empty(order + 1)
    terms = np.empty(n)
    for m in range(order + 1):
        for k in range(n):
            p = powers[m, k]
            # the real part of complex_product(phasor, p)
            terms[k] = fused_multiply_add(phasor_re[k], p.real, -(phasor_im[k] * p.imag))
        out[m] = 0.0 + pairwise_sum(terms, 0, n)
    return out


@dataclass(frozen=True)
class PeriodicInternalDynamics:
    """Exact bounded IID of one circle segment as a Fourier series in ``t - t0``."""

    t0: float
    omega: float
    harmonics: np.ndarray  # integer wavenumbers k
    coefficients: np.ndarray  # complex c_k: eta1d(t) = sum_k c_k exp(j k omega (t - t0))
    residual: float
    rates: np.ndarray = field(init=False, repr=False, compare=False)
    """``j k omega`` (zero real part, ``k omega`` as numpy rounds it)."""
    powers: np.ndarray = field(init=False, repr=False, compare=False)
    """``(j k omega)^m`` for ``m = 0..4`` (the derivatives the baselines ask for)."""

    def __post_init__(self) -> None:
        jk = 1j * self.harmonics * self.omega
        object.__setattr__(self, "rates", np.ascontiguousarray(jk.imag))
        object.__setattr__(self, "powers", self.jk_powers(4))

    def jk_powers(self, order: int) -> np.ndarray:
        """``(j k omega)^m`` for ``m = 0..order``, rows (numpy's complex powers)."""
        jk = 1j * self.harmonics * self.omega
        return np.array([jk**m for m in range(order + 1)])

    def derivatives(self, t: float, order: int = 1) -> np.ndarray:
        """``(eta1d, eta1d', ..., eta1d^(order))`` at time ``t`` (:func:`fourier_derivatives`)."""
        powers = self.powers if order < len(self.powers) else self.jk_powers(order)
        return fourier_derivatives(float(t), self.t0, self.rates, self.coefficients, powers,
                                   order)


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
    propagate = python_function(exosystem_propagate)
    yd2 = np.array([propagate(accelerations[0], accelerations[1], omega, s)[0] for s in tau])
    zd2 = np.array([propagate(accelerations[2], accelerations[3], omega, s)[0] for s in tau])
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

    def update(self, state: Any, t: float, sample: Any) -> tuple[tuple[float, float], Any]:
        d = self.derivatives(t, sample)
        return (float(d[0]), self.epsilon * float(d[1])), None  # eq (19): eta1d' = eta2d / eps
