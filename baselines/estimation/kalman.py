"""The Kalman filters: an extended Kalman filter on a discrete step ``x' = f(x, u)``, aware of
measurement and input delays, and the linear Kalman filter as its special case.

The model protocol
------------------
A model is a ``NamedTuple`` whose class names its compiled functions (:func:`~airship_gym.jit.
jit`), so one compiled filter serves every model (numba specializes it per model class, as
:func:`model_step` and its siblings dispatch on it):

* ``STEP(x, u, model)`` -> the state one plant step later (the model's own integrator over
  the plant step, input ``u`` held); required;
* ``CHANNELS(x, model)`` -> every quantity a sensor of this model may measure (the model's
  channel catalogue, names in its module); required;
* ``RETRACT(x, dx, model)`` / ``LOCAL(a, b, model)`` -> ``x`` moved by the error-state vector
  ``dx`` / the error-state vector from ``b`` to ``a`` (default ``x + dx`` and ``a - b``; the
  6-DOF model moves its rotation matrix by a rotation vector);
* ``JACOBIAN(x, u, model)`` -> ``(STEP(x, u), dSTEP/dx)`` in error-state coordinates
  (default :func:`difference_transition`, central differences of ``STEP`` with the model's
  field ``fd_steps``, one step per error-state component).

Why finite differences of the step: the Jacobian is that of the very RK4 step the env
integrates (its stages and substeps), from the same compiled equations, with no second
(symbolic) copy of the model; central differences with steps ~1e-6 of the state's scale are
accurate to ~1e-9 relative (``tests/test_estimation.py`` checks them against the exact
Jacobian of the linear parts and against a Richardson-extrapolated reference), and 2n
compiled RK4 steps cost ~1-2 us for the 6-state PVTOL.

The filter
----------
Measurements are channels of the catalogue with independent white Gaussian noise
(variances ``variance``); an angle channel's innovation is wrapped to (-pi, pi]. The update is
Joseph's form, ``P = (I - K H) P (I - K H)^T + K R K^T`` (symmetric and positive whatever
the rounding).

Delays (:func:`advance`). A measurement delay of ``d`` plant steps means the measurement that
arrives at step ``k`` is of the state ``x_{k-d}``: the filter keeps its estimate of
``x_{k-d}`` (the *lagged* estimate, with its covariance) and the inputs of the last ``d``
steps, updates the lagged estimate with the measurement, moves it one step on with the oldest
buffered input, and predicts the current state from it through the buffered inputs (the mean
only: d model steps per plant step; the lagged covariance is the one the updates use). An
input (transport) delay of ``d_u`` steps means the plant applies over step ``k`` the command
issued at step ``k - d_u``: the filter keeps the commands of the last ``d + d_u + 1`` steps
(the history, oldest first, filled with the model's trim input at the start) and applies
each as the plant receives it. A measurement that arrives before ``d`` steps have passed is
taken as one of the start state (the sensor's delay line holds the start's measurement). A
sensor slower than the control is a measurement on some steps only: every step predicts,
only a step with a measurement updates.
"""

from __future__ import annotations

import math
from typing import Any, NamedTuple

import numpy as np
from numba.extending import overload

from airship_gym.jit import jit

NO_MEASUREMENT = np.zeros(0)
"""The measurement argument of a step without one."""


# ------------------------------------------------------------------ model protocol
def model_step(x: np.ndarray, u: np.ndarray, model: Any) -> np.ndarray:
    """``model``'s step ``STEP(x, u, model)`` (compiled callers: the same, inlined)."""
    return type(model).STEP(x, u, model)


def model_channels(x: np.ndarray, model: Any) -> np.ndarray:
    """``model``'s channel catalogue ``CHANNELS(x, model)`` at state ``x``."""
    return type(model).CHANNELS(x, model)


def model_retract(x: np.ndarray, dx: np.ndarray, model: Any) -> np.ndarray:
    """``x`` moved by the error-state vector ``dx`` (``RETRACT``, default ``x + dx``)."""
    f = getattr(type(model), "RETRACT", None)
    return x + dx if f is None else f(x, dx, model)


def model_local(a: np.ndarray, b: np.ndarray, model: Any) -> np.ndarray:
    """The error-state vector from ``b`` to ``a`` (``LOCAL``, default ``a - b``)."""
    f = getattr(type(model), "LOCAL", None)
    return a - b if f is None else f(a, b, model)


def model_transition(x: np.ndarray, u: np.ndarray, model: Any) -> tuple[np.ndarray, np.ndarray]:
    """``(STEP(x, u), its Jacobian)`` (``JACOBIAN``, default :func:`difference_transition`)."""
    f = getattr(type(model), "JACOBIAN", None)
    return difference_transition(x, u, model) if f is None else f(x, u, model)


@overload(model_step, inline="always")
def _model_step(x, u, model):
    step = model.instance_class.STEP
    return lambda x, u, model: step(x, u, model)


@overload(model_channels, inline="always")
def _model_channels(x, model):
    channels = model.instance_class.CHANNELS
    return lambda x, model: channels(x, model)


@overload(model_retract, inline="always")
def _model_retract(x, dx, model):
    f = getattr(model.instance_class, "RETRACT", None)
    if f is None:
        return lambda x, dx, model: x + dx
    return lambda x, dx, model: f(x, dx, model)


@overload(model_local, inline="always")
def _model_local(a, b, model):
    f = getattr(model.instance_class, "LOCAL", None)
    if f is None:
        return lambda a, b, model: a - b
    return lambda a, b, model: f(a, b, model)


@overload(model_transition, inline="always")
def _model_transition(x, u, model):
    f = getattr(model.instance_class, "JACOBIAN", None)
    if f is None:
        return lambda x, u, model: difference_transition(x, u, model)
    return lambda x, u, model: f(x, u, model)


# ------------------------------------------------------------------ Jacobians
@jit
def difference_transition(
    x: np.ndarray, u: np.ndarray, model: Any
) -> tuple[np.ndarray, np.ndarray]:
    """``(STEP(x, u), F)``: ``F[:, i]`` the central difference of the step along error-state
    component ``i`` (step ``model.fd_steps[i]``), in error-state coordinates (``LOCAL``)."""
    fx = model_step(x, u, model)
    h = model.fd_steps
    n = h.shape[0]
    F = np.empty((n, n))
    dx = np.zeros(n)
    for i in range(n):
        dx[i] = h[i]
        ahead = model_step(model_retract(x, dx, model), u, model)
        dx[i] = -h[i]
        behind = model_step(model_retract(x, dx, model), u, model)
        dx[i] = 0.0
        F[:, i] = model_local(ahead, behind, model) / (2.0 * h[i])
    return fx, F


@jit(inline=True)
def wrap_angle(a: float) -> float:
    """``a`` wrapped to (-pi, pi]."""
    return a - 2.0 * math.pi * math.ceil((a - math.pi) / (2.0 * math.pi))


@jit(inline=True)
def channel_difference(a: np.ndarray, b: np.ndarray, angle: np.ndarray) -> np.ndarray:
    """``a - b`` of two measurement vectors, the angle channels wrapped."""
    d = a - b
    for i in range(d.shape[0]):
        if angle[i]:
            d[i] = wrap_angle(d[i])
    return d


@jit
def measurement_jacobian(
    x: np.ndarray, idx: np.ndarray, angle: np.ndarray, model: Any
) -> tuple[np.ndarray, np.ndarray]:
    """``(h(x), H)`` of the measured channels ``idx`` of the catalogue: central differences
    along the error-state components (steps ``model.fd_steps``)."""
    zx = model_channels(x, model)[idx]
    h = model.fd_steps
    n = h.shape[0]
    H = np.empty((idx.shape[0], n))
    dx = np.zeros(n)
    for i in range(n):
        dx[i] = h[i]
        ahead = model_channels(model_retract(x, dx, model), model)[idx]
        dx[i] = -h[i]
        behind = model_channels(model_retract(x, dx, model), model)[idx]
        dx[i] = 0.0
        H[:, i] = channel_difference(ahead, behind, angle) / (2.0 * h[i])
    return zx, H


# ------------------------------------------------------------------ filter steps
@jit
def predict(
    x: np.ndarray, P: np.ndarray, u: np.ndarray, Q: np.ndarray, model: Any
) -> tuple[np.ndarray, np.ndarray]:
    """One plant step of the filter: ``x = f(x, u)``, ``P = F P F^T + Q``."""
    xn, F = model_transition(x, u, model)
    Pn = F @ P @ F.T + Q
    return xn, 0.5 * (Pn + Pn.T)


@jit
def update(
    x: np.ndarray,
    P: np.ndarray,
    z: np.ndarray,
    idx: np.ndarray,
    variance: np.ndarray,
    angle: np.ndarray,
    model: Any,
) -> tuple[np.ndarray, np.ndarray]:
    """The measurement update with ``z`` (channels ``idx``, noise variances ``variance``,
    angle channels ``angle``): gain ``K = P H^T S^-1``, Joseph's covariance form."""
    zx, H = measurement_jacobian(x, idx, angle, model)
    innovation = channel_difference(z, zx, angle)
    PHt = P @ H.T
    S = H @ PHt + np.diag(variance)
    K = np.linalg.solve(S, PHt.T).T  # S symmetric: (S^-1 H P)^T = P H^T S^-1
    xn = model_retract(x, K @ innovation, model)
    A = np.eye(P.shape[0]) - K @ H
    Pn = A @ P @ A.T + (K * variance) @ K.T
    return xn, 0.5 * (Pn + Pn.T)


@jit
def propagate(x: np.ndarray, history: np.ndarray, first: int, last: int, model: Any) -> np.ndarray:
    """``x`` moved through the inputs ``history[first:last]`` (the mean only)."""
    for i in range(first, last):
        x = model_step(x, history[i], model)
    return x


@jit
def advance(
    x_lag: np.ndarray,
    P_lag: np.ndarray,
    history: np.ndarray,
    count: int,
    command: np.ndarray,
    steps: int,
    z: np.ndarray,
    idx: np.ndarray,
    variance: np.ndarray,
    angle: np.ndarray,
    Q: np.ndarray,
    delay: int,
    model: Any,
) -> tuple[np.ndarray, np.ndarray, np.ndarray, int]:
    """``steps`` plant steps under ``command``, then the measurement ``z`` (none when empty),
    delays as the module docstring: returns ``(lagged estimate, its covariance, current
    estimate, plant steps so far)``. ``history`` (delay + input delay + 1, inputs), oldest
    first, is shifted in place."""
    last = history.shape[0] - 1
    for _ in range(steps):
        for i in range(last):
            history[i, :] = history[i + 1, :]
        history[last, :] = command
        if count >= delay:  # the lagged estimate moves from k - d to k - d + 1
            x_lag, P_lag = predict(x_lag, P_lag, history[0], Q, model)
        count += 1
    if z.shape[0]:
        x_lag, P_lag = update(x_lag, P_lag, z, idx, variance, angle, model)
    n = min(count, delay)
    return x_lag, P_lag, propagate(x_lag, history, delay + 1 - n, delay + 1, model), count


# ------------------------------------------------------------------ the filter object
class ExtendedKalmanFilter:
    """The delay-aware extended Kalman filter (module docstring) of one episode.

    ``model`` a model record (the protocol above), ``idx`` / ``variance`` / ``angle`` the
    measured channels of its catalogue, their noise variances and which are angles
    (:class:`~baselines.estimation.design.Sensors` gives them), ``process_noise`` Q per plant
    step (error-state coordinates), ``x0``, ``P0`` the prior of the start state, ``delay`` /
    ``input_delay`` in plant steps, ``initial_input`` the input the plant holds before the
    first command reaches it (the model's trim; None: zeros).
    """

    def __init__(
        self,
        model: Any,
        idx: np.ndarray,
        variance: np.ndarray,
        angle: np.ndarray,
        process_noise: np.ndarray,
        x0: np.ndarray,
        P0: np.ndarray,
        delay: int = 0,
        input_delay: int = 0,
        initial_input: np.ndarray | None = None,
    ) -> None:
        self.model = model
        self.idx = np.ascontiguousarray(idx, dtype=np.int64)
        self.variance = np.ascontiguousarray(variance, dtype=np.float64)
        self.angle = np.ascontiguousarray(angle, dtype=np.bool_)
        self.process_noise = np.ascontiguousarray(process_noise, dtype=np.float64)
        self.delay = int(delay)
        self.input_delay = int(input_delay)
        if self.delay < 0 or self.input_delay < 0:
            raise ValueError(f"delays must be >= 0 plant steps, got {delay}, {input_delay}")
        n = self.process_noise.shape[0]
        P0 = np.ascontiguousarray(P0, dtype=np.float64)
        if self.process_noise.shape != (n, n) or P0.shape != (n, n):
            raise ValueError(
                f"process_noise and P0 must be ({n}, {n}) error-state matrices, "
                f"got {self.process_noise.shape}, {P0.shape}"
            )
        if not len(self.idx) == len(self.variance) == len(self.angle):
            raise ValueError("idx, variance and angle must have one entry per measured channel")
        u0 = np.zeros(0) if initial_input is None else np.asarray(initial_input, dtype=float)
        self.history = np.tile(u0, (self.delay + self.input_delay + 1, 1))
        self.x_lag = np.array(x0, dtype=np.float64)
        self.P_lag = P0.copy()
        self.estimate = self.x_lag.copy()
        """The estimate of the current state (the lagged one moved through the buffer)."""
        self.count = 0
        """Plant steps taken since the start."""

    @property
    def covariance(self) -> np.ndarray:
        """Covariance of the lagged estimate (of the current one without a delay)."""
        return self.P_lag

    def advance(
        self, command: np.ndarray, measurement: np.ndarray | None = None, steps: int = 1
    ) -> np.ndarray:
        """``steps`` plant steps with ``command`` (as issued: the input delay is the
        filter's), then ``measurement`` (the measured channels' values, None: no
        measurement arrived); the current estimate. ``steps=0`` with a measurement: the
        measurement at the current instant (an episode's first)."""
        command = np.asarray(command, dtype=float)
        if self.history.shape[1] != command.size:  # no initial_input given: zeros
            if self.history.shape[1]:
                raise ValueError(f"command must have {self.history.shape[1]} inputs, "
                                 f"got {command.shape}")  # fmt: skip
            self.history = np.zeros((self.history.shape[0], command.size))
        z = NO_MEASUREMENT if measurement is None else np.asarray(measurement, dtype=float)
        if measurement is not None and z.shape != self.idx.shape:
            raise ValueError(f"measurement must have {len(self.idx)} channels, got {z.shape}")
        self.x_lag, self.P_lag, self.estimate, self.count = advance(
            self.x_lag,
            self.P_lag,
            self.history,
            self.count,
            command,
            int(steps),
            z,
            self.idx,
            self.variance,
            self.angle,
            self.process_noise,
            self.delay,
            self.model,
        )
        return self.estimate


# ------------------------------------------------------------------ linear models
@jit
def linear_step(x: np.ndarray, u: np.ndarray, model: Any) -> np.ndarray:
    """``F x + B u``."""
    return model.F @ x + model.B @ u


@jit
def linear_transition(x: np.ndarray, u: np.ndarray, model: Any) -> tuple[np.ndarray, np.ndarray]:
    """``(F x + B u, F)``."""
    return model.F @ x + model.B @ u, model.F.copy()


@jit
def linear_channels(x: np.ndarray, model: Any) -> np.ndarray:
    """``C x``: the linear model's channels are the rows of C."""
    return model.C @ x


class LinearModel(NamedTuple):
    """``x' = F x + B u`` with the channels ``C x`` (a linear or linearized model; the
    filter's Jacobian is F itself)."""

    F: np.ndarray
    B: np.ndarray
    C: np.ndarray
    fd_steps: np.ndarray
    """Unused by the linear steps but read by the measurement Jacobian (exact for C x)."""


LinearModel.STEP = linear_step
LinearModel.JACOBIAN = linear_transition
LinearModel.CHANNELS = linear_channels


def linear_kalman_filter(
    F: np.ndarray,
    B: np.ndarray,
    H: np.ndarray,
    Q: np.ndarray,
    R_std: np.ndarray,
    x0: np.ndarray,
    P0: np.ndarray,
    **delays: int,
) -> ExtendedKalmanFilter:
    """The discrete-time Kalman filter of ``x' = F x + B u + w`` (``w ~ N(0, Q)``),
    ``z = H x + v`` (independent noises of std ``R_std``): the same filter on a
    :class:`LinearModel`; ``delays``: ``delay`` and ``input_delay`` as
    :class:`ExtendedKalmanFilter`'s."""
    F, B, H = (np.ascontiguousarray(a, dtype=float) for a in (F, B, H))
    n, m = F.shape[0], B.shape[1]
    model = LinearModel(F, B, H, np.ones(n))
    std = np.asarray(R_std, dtype=float)
    return ExtendedKalmanFilter(model, np.arange(H.shape[0]), std * std,
                                np.zeros(H.shape[0], dtype=bool), Q, x0, P0,
                                initial_input=np.zeros(m), **delays)  # fmt: skip
