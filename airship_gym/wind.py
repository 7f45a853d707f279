"""Wind in the longitudinal plane: a constant mean wind plus seeded gusts.

Direction convention (speed, and the angle the air moves toward, positive downward: 0 deg a
tailwind, 90 deg a downdraft, 155 deg the paper's Table-3 wind): stated once, in
:mod:`airship_gym.airship.wind_direction` (:func:`wind_vector`, :func:`wind_vector_3d`).

Gusts are added to the inertial components and depend on time only (uniform in space, so
the air does not rotate: q_w = 0):

* ``"dryden"``: Dryden turbulence, longitudinal (along i) with the first-order shaping
  filter sigma sqrt(2 T) / (1 + T s) and vertical (along k) with the second-order filter
  (1 + sqrt(3) T s) / (1 + T s)^2, T = L / V (L = ``gust_length_scale``, V =
  ``airspeed_for_gusts``), both scaled to a stationary standard deviation sigma
  (``gust_intensity``). Filters are discretized exactly (x_{k+1} = Phi x_k + N(0, P - Phi P
  Phi^T), P the stationary covariance) on the fixed grid t_k = k ``gust_sample_time``, the
  first sample drawn from the stationary law; between samples the gust is linear in time and
  its rate is the secant slope, so the rate integrates exactly to the gust (Dryden gusts have
  no finite derivative; the rate's variance grows as the sample time shrinks).
* ``"one-minus-cosine"``: discrete gusts W = (A/2)(1 - cos(2 pi (t - t0)/D)), duration
  D = 2 L / V, each with components A ~ N(0, sigma^2) along i and k, separated by gaps drawn
  from an exponential law of mean D; the rate is analytic.

Samples are generated lazily and kept, so the wind is a function of time fixed by the seed:
it does not depend on how (or in which order) the caller steps its integrator.

3-D extension (for the 6-DOF model, :mod:`airship_gym.airship.sixdof`): inertial frame i
forward (north), j starboard (east), k down. :class:`WindModel3D` adds the horizontal
direction ``heading_deg`` (:func:`wind_vector_3d`). Gusts get a third, lateral component
along j (Dryden: the second-order filter of the vertical gust, MIL-F-8785C's lateral form;
1-cosine: a third N(0, sigma^2) amplitude). :func:`body_wind_3d` turns the inertial sample
into the 6-DOF rhs's body-frame sample.
"""

from __future__ import annotations

import functools
import math
from collections.abc import Callable
from dataclasses import dataclass, field
from typing import Any, ClassVar

import numpy as np
import scipy.linalg

from airship_gym.airship.glide_rk4 import stage_winds
from airship_gym.airship.wind_direction import wind_vector, wind_vector_3d
from airship_gym.validation import check_choice, check_finite, check_nonnegative, check_positive

GUST_KINDS = ("dryden", "one-minus-cosine")
BODY_WIND_NAMES = ("u_w", "w_w", "q_w", "du_w", "dw_w", "dq_w")
"""Layout of :func:`body_wind` (= the wind sample of
:func:`airship_gym.airship.longitudinal.longitudinal_rhs`)."""


def body_wind(inertial_sample: np.ndarray, theta: np.ndarray, q: np.ndarray) -> np.ndarray:
    """Body-frame wind sample ``(u_w, w_w, q_w, du_w, dw_w, dq_w)`` for the eq-(31) rhs.

    ``inertial_sample`` is ``(W1, W3, dW1, dW3)`` (shape (4,) or (N, 4)); ``theta``, ``q``
    scalars or (N,). V_w = R^T W, and its body-frame rate is
    d/dt(R^T W) = -Omega x (R^T W) + R^T dW/dt (eq 6: R' = R Omega^), i.e.
    du_w = -q w_w + (R^T W')_1, dw_w = q u_w + (R^T W')_3. q_w = dq_w = 0 (uniform wind).
    """
    s = np.asarray(inertial_sample, dtype=float)
    W1, W3, dW1, dW3 = (s[..., i] for i in range(4))
    c, sn = np.cos(theta), np.sin(theta)
    u_w = c * W1 - sn * W3  # R^T W, R the pitch rotation of eq (6) (k down)
    w_w = sn * W1 + c * W3
    du_w = -q * w_w + (c * dW1 - sn * dW3)  # -Omega x V_w + R^T W'
    dw_w = q * u_w + (sn * dW1 + c * dW3)
    zero = np.zeros_like(u_w)
    return np.stack(np.broadcast_arrays(u_w, w_w, zero, du_w, dw_w, zero), axis=-1)


def inertial_from_body(u_w: np.ndarray, w_w: np.ndarray, theta: np.ndarray) -> np.ndarray:
    """Inverse of the velocity part of :func:`body_wind`: ``(W1, W3) = R (u_w, w_w)``."""
    c, s = np.cos(theta), np.sin(theta)
    return np.stack(np.broadcast_arrays(c * u_w + s * w_w, -s * u_w + c * w_w), axis=-1)


def _psd_sqrt(S: np.ndarray) -> np.ndarray:
    """A matrix L with L L^T = S for symmetric positive semi-definite S (robust to round-off)."""
    vals, vecs = np.linalg.eigh(0.5 * (S + S.T))
    return vecs * np.sqrt(np.clip(vals, 0.0, None))


def _dryden_filters(T: float) -> list[tuple[np.ndarray, np.ndarray, np.ndarray, np.ndarray]]:
    """(A, B, C, P) of the unit-variance Dryden filters (longitudinal, vertical).

    ``x' = A x + B n`` (n unit-intensity white noise), output ``C x`` of stationary variance
    1, stationary state covariance ``P``.
    """
    # longitudinal: 1 / (1 + T s)
    lon = (np.array([[-1.0 / T]]), np.array([[1.0]]), np.array([[1.0 / T]]))
    # vertical: (1 + sqrt(3) T s) / (1 + T s)^2, controllable canonical form
    ver = (
        np.array([[0.0, 1.0], [-1.0 / T**2, -2.0 / T]]),
        np.array([[0.0], [1.0]]),
        np.array([[1.0 / T**2, math.sqrt(3.0) / T]]),
    )
    filters = []
    for A, B, C in (lon, ver):
        P = scipy.linalg.solve_continuous_lyapunov(A, -B @ B.T)  # A P + P A^T + B B^T = 0
        gain = 1.0 / math.sqrt(float((C @ P @ C.T)[0, 0]))
        filters.append((A, B * gain, C, P * gain**2))
    return filters


@functools.lru_cache(maxsize=256)
def _discrete_filters(
    model: type, time_constant: float, sample_time: float, intensity: float
) -> tuple[tuple[np.ndarray, ...], ...]:
    """``(Phi, L, C, L_P)`` of each Dryden filter of ``model`` (its ``_gust_filters``) on the
    sample grid: the exact discretization ``x_{k+1} = Phi x_k + L n_k`` (L L^T = P - Phi P
    Phi^T), the output row scaled to ``intensity`` and ``L_P`` (L_P L_P^T = P, the
    stationary law of the first state). A reset's design, the same for every episode of a
    wind: computed once (read-only arrays)."""
    out = []
    for A, _, C, P in model._gust_filters(time_constant):
        Phi = scipy.linalg.expm(A * sample_time)
        Qd = P - Phi @ P @ Phi.T  # exact discretization of the stationary process
        arrays = (Phi, _psd_sqrt(Qd), C * intensity, _psd_sqrt(P))
        for a in arrays:
            a.setflags(write=False)
        out.append(arrays)
    return tuple(out)


@dataclass(frozen=True)
class WindModel:
    """Constant wind plus seeded gusts in the longitudinal plane (see the module doc).

    Arguments: ``speed`` [m/s] and ``angle_deg`` (direction the air moves toward, positive
    below the forward horizontal) of the mean wind; ``gust_intensity`` sigma [m/s] (0: no
    gusts); ``gust_length_scale`` L [m]; ``airspeed_for_gusts`` V [m/s] (time scale L/V);
    ``kind`` in :data:`GUST_KINDS`; ``gust_sample_time`` [s] (Dryden grid).

    Call :meth:`reset` with a ``np.random.Generator`` before sampling gusts; then
    :meth:`inertial` gives ``(W1, W3, dW1, dW3)`` at any time t >= 0 (shape (4,), or
    (num_envs, 4) after ``reset(rng, num_envs)``) and :meth:`body` the eq-(31) sample.
    """

    _gust_axes: ClassVar[int] = 2  # gust components: (i, k); WindModel3D: (i, j, k)

    speed: float = 0.0
    angle_deg: float = 0.0
    gust_intensity: float = 0.0
    gust_length_scale: float = 50.0
    airspeed_for_gusts: float = 2.0
    kind: str = "dryden"
    gust_sample_time: float = 0.1
    _state: dict = field(default_factory=dict, init=False, repr=False, compare=False)

    def __post_init__(self) -> None:
        object.__setattr__(self, "speed", check_nonnegative("speed", self.speed))
        object.__setattr__(self, "angle_deg", check_finite("angle_deg", self.angle_deg))
        object.__setattr__(
            self, "gust_intensity", check_nonnegative("gust_intensity", self.gust_intensity)
        )
        for name in ("gust_length_scale", "airspeed_for_gusts", "gust_sample_time"):
            object.__setattr__(self, name, check_positive(name, getattr(self, name)))
        check_choice("kind", self.kind, GUST_KINDS)

    @property
    def mean(self) -> tuple[float, float]:
        """Inertial components ``(W1, W3)`` of the constant wind [m/s]."""
        return wind_vector(self.speed, self.angle_deg)

    @property
    def time_constant(self) -> float:
        """Gust time scale L / V [s]."""
        return self.gust_length_scale / self.airspeed_for_gusts

    @property
    def has_gusts(self) -> bool:
        return self.gust_intensity > 0.0

    def reset(self, rng: np.random.Generator, num_envs: int | None = None) -> None:
        """Start a new gust history drawn from ``rng`` (``num_envs`` independent ones)."""
        if not isinstance(rng, np.random.Generator):
            raise ValueError(f"rng must be a numpy.random.Generator, got {type(rng).__name__}")
        shape = () if num_envs is None else (int(check_positive("num_envs", num_envs)),)
        st: dict = {"rng": rng, "shape": shape}
        if self.kind == "dryden":
            st["filters"], st["x"] = [], []
            for Phi, L, C, L_P in _discrete_filters(type(self), self.time_constant,
                                                    self.gust_sample_time, self.gust_intensity):
                st["filters"].append((Phi, L, C))
                # first state from the stationary law: the gust is stationary from t = 0
                st["x"].append(rng.standard_normal((*shape, len(Phi))) @ L_P.T)
            st["samples"] = [self._dryden_output(st)]
        else:
            st["gusts"] = []  # (t0, amplitude (…, 2)) per gust, in time order
            st["t_end"] = 0.0
        self._state.clear()
        self._state.update(st)

    @staticmethod
    def _gust_filters(time_constant: float) -> list[tuple[np.ndarray, ...]]:
        """Dryden filters, one per gust component (longitudinal i, vertical k)."""
        return _dryden_filters(time_constant)

    @staticmethod
    def _dryden_output(st: dict) -> np.ndarray:
        return np.stack([(x @ C.T)[..., 0] for x, (_, _, C) in zip(st["x"], st["filters"],
                                                                   strict=True)], axis=-1)

    def _dryden(self, t: np.ndarray) -> tuple[np.ndarray, np.ndarray]:
        st = self._state
        h = self.gust_sample_time
        k = math.floor(t / h)
        samples = st["samples"]
        while len(samples) < k + 2:
            rng = st["rng"]
            st["x"] = [
                x @ Phi.T + rng.standard_normal(x.shape) @ L.T
                for x, (Phi, L, _) in zip(st["x"], st["filters"], strict=True)
            ]
            samples.append(self._dryden_output(st))
        g0, g1 = samples[k], samples[k + 1]
        frac = t / h - k
        return g0 + frac * (g1 - g0), (g1 - g0) / h  # linear between samples, secant rate

    def _one_minus_cosine(self, t: float) -> tuple[np.ndarray, np.ndarray]:
        st = self._state
        D = 2.0 * self.time_constant  # duration 2 L / V (gradient distance L)
        rng = st["rng"]
        while st["t_end"] <= t:
            t0 = st["t_end"] + rng.exponential(D)
            amp = self.gust_intensity * rng.standard_normal((*st["shape"], self._gust_axes))
            st["gusts"].append((t0, amp))
            st["t_end"] = t0 + D
        g = np.zeros((*st["shape"], self._gust_axes))
        dg = np.zeros((*st["shape"], self._gust_axes))
        for t0, amp in reversed(st["gusts"]):
            if t0 <= t <= t0 + D:
                ph = 2.0 * math.pi * (t - t0) / D
                g = 0.5 * amp * (1.0 - math.cos(ph))
                dg = 0.5 * amp * math.sin(ph) * 2.0 * math.pi / D
                break
            if t0 + D < t:
                break
        return g, dg

    def inertial(self, t: float) -> np.ndarray:
        """``(W1, W3, dW1, dW3)`` [m/s, m/s^2] at time ``t`` >= 0 (inertial frame, W3 down)."""
        t = check_nonnegative("t", t)
        W1, W3 = self.mean
        if not self.has_gusts:
            return np.array([W1, W3, 0.0, 0.0])
        if not self._state:
            raise ValueError("WindModel with gusts needs reset(rng) before sampling")
        g, dg = self._dryden(t) if self.kind == "dryden" else self._one_minus_cosine(t)
        out = np.empty((*self._state["shape"], 4))
        out[..., 0] = W1 + g[..., 0]
        out[..., 1] = W3 + g[..., 1]
        out[..., 2] = dg[..., 0]
        out[..., 3] = dg[..., 1]
        return out

    def body(self, t: float, theta: np.ndarray, q: np.ndarray) -> np.ndarray:
        """The eq-(31) body-frame sample at time ``t`` for pitch ``theta`` and rate ``q``."""
        return body_wind(self.inertial(t), theta, q)


def draw_stage_winds(
    sample: Callable[[float], Any], t0: float, dt: float, substeps: int, out: np.ndarray
) -> None:
    """The wind samples ``sample(t)`` (e.g. :meth:`WindModel.inertial`) at the start, middle
    and end of each of the ``substeps`` RK4 substeps of the control period ``dt`` from
    ``t0`` (:func:`~airship_gym.airship.glide_rk4.stage_winds`) into ``out`` (substeps, 3,
    ...): what a gusty wind's compiled step integrates in."""
    h = dt / substeps
    for j in range(substeps):
        out[j] = stage_winds(sample, t0, h, j)


# --------------------------------------------------------------------------- 3-D extension
BODY_WIND_3D_NAMES = (
    "u_w", "v_w", "w_w", "p_w", "q_w", "r_w", "du_w", "dv_w", "dw_w", "dp_w", "dq_w", "dr_w",
)
"""Layout of :func:`body_wind_3d` (= :data:`airship_gym.airship.sixdof.WIND_NAMES`)."""


def body_wind_3d(inertial_sample: np.ndarray, R: np.ndarray, Omega: np.ndarray) -> np.ndarray:
    """Body-frame 6-DOF wind sample (:data:`BODY_WIND_3D_NAMES`) of a uniform wind.

    ``inertial_sample`` is ``(W1, W2, W3, dW1, dW2, dW3)`` (shape (6,) or (N, 6)), ``R``
    (body -> inertial, (3, 3) or (N, 3, 3)) and ``Omega`` ((3,) or (N, 3)) the body attitude
    and rate. V_w = R^T W with body-frame rate d/dt(R^T W) = -Omega x V_w + R^T W' (eq 6:
    R' = R Omega^); Omega_w = Omega_w' = 0 (uniform wind). In the vertical plane it is
    :func:`body_wind` embedded by :func:`airship_gym.airship.sixdof.from_longitudinal_wind`.
    """
    from airship_gym.airship.sixdof_rates import uniform_body_wind
    from airship_gym.jit import python_function

    s = np.asarray(inertial_sample, dtype=float)
    R = np.asarray(R, dtype=float)
    Om = np.asarray(Omega, dtype=float)
    batch = np.broadcast_shapes(s.shape[:-1], R.shape[:-2], Om.shape[:-1])
    cols = python_function(uniform_body_wind)(
        np.moveaxis(R.reshape(*R.shape[:-2], 9), -1, 0), np.moveaxis(Om, -1, 0),
        np.moveaxis(s, -1, 0))
    cols = [np.broadcast_to(c, batch) for c in cols]
    return np.stack(cols, axis=-1)


def inertial_from_body_3d(V_w: np.ndarray, R: np.ndarray) -> np.ndarray:
    """Inverse of the velocity part of :func:`body_wind_3d`: ``W = R V_w``."""
    return np.einsum("...ij,...j->...i", np.asarray(R, float), np.asarray(V_w, float))


@dataclass(frozen=True)
class WindModel3D(WindModel):
    """3-D constant wind plus seeded gusts (module doc, "3-D extension").

    Arguments as :class:`WindModel` plus ``heading_deg``, the azimuth of the mean wind's
    vertical plane (from i toward j). :meth:`inertial` gives ``(W1, W2, W3, dW1, dW2, dW3)``
    (shape (6,), or (num_envs, 6)); :meth:`body` the 6-DOF body-frame sample.
    """

    heading_deg: float = 0.0

    _gust_axes: ClassVar[int] = 3

    def __post_init__(self) -> None:
        super().__post_init__()
        object.__setattr__(self, "heading_deg", check_finite("heading_deg", self.heading_deg))

    @property
    def mean(self) -> tuple[float, ...]:  # type: ignore[override]
        """Inertial components ``(W1, W2, W3)`` of the constant wind [m/s]."""
        return wind_vector_3d(self.speed, self.angle_deg, self.heading_deg)

    @staticmethod
    def _gust_filters(time_constant: float) -> list[tuple[np.ndarray, ...]]:
        """Dryden filters along (i, j, k): longitudinal, lateral (vertical form), vertical."""
        lon, ver = _dryden_filters(time_constant)
        return [lon, ver, ver]

    def inertial(self, t: float) -> np.ndarray:
        """``(W1, W2, W3, dW1, dW2, dW3)`` [m/s, m/s^2] at time ``t`` >= 0 (W3 down)."""
        t = check_nonnegative("t", t)
        W = np.array(self.mean)
        if not self.has_gusts:
            return np.concatenate([W, np.zeros(3)])
        if not self._state:
            raise ValueError("WindModel3D with gusts needs reset(rng) before sampling")
        g, dg = self._dryden(t) if self.kind == "dryden" else self._one_minus_cosine(t)
        return np.concatenate([W + g, dg], axis=-1)

    def body(self, t: float, R: np.ndarray, Omega: np.ndarray) -> np.ndarray:  # type: ignore[override]
        """The 6-DOF body-frame sample at time ``t`` for attitude ``R`` and rate ``Omega``."""
        return body_wind_3d(self.inertial(t), R, Omega)
