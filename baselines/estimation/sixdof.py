"""The 6-DOF estimator: the env's compiled RK4 of eq (30) as the filter's model, on an error
state with a rotation vector for the attitude, its sensors and the baseline's observation.

Model: :class:`SixdofModel`, :func:`airship_gym.airship.sixdof_rates.transformed_rk4_step`
(the env's step: ``substeps`` RK4 steps over the control period ``dt`` and the SO(3)
projection) with the nominal parameters and the declared mean wind; input the 11 model
inputs of eq (30) (:func:`airship_gym.tasks.sixdof.model_inputs` of the env's physical
control); state the env's transformed state (26: R row-major, b, V, Omega, r_y, rdot_y,
m_q, mdot_q).

Error state (20, a multiplicative EKF): ``R = R_hat exp(dtheta^)`` (``dtheta`` a body-frame
rotation vector, components 0-2), the other 17 state components additive (3-19): the
covariance never spans the 9 entries of R, and an update keeps R a rotation.

Channels (:data:`CHANNELS`): the roll, pitch and yaw (RPY z-y-x, angles: wrapped), the body
rates, the inertial position and velocity (b1 north, b2 east, b3 down), the ballast offsets
and rates, the balloonet mass and rate. Default sensors (:data:`DEFAULT_CHANNELS`): an AHRS
(roll, pitch, yaw) with its rate gyros (p, q, r), GNSS position and velocity, the ballast
encoders (r_y) and the balloonet gauge (m_q); the body velocity and the internal masses'
rates are estimated.

Process noise (:func:`sixdof_design`): white angular accelerations (0.002 rad/s^2 per
sqrt(s)), body accelerations (0.01 m/s^2), ballast (0.01 m/s^2) and balloonet (0.5 kg/s^2)
accelerations, a position random walk (0.01 m/sqrt(s)), as the glide estimator; with
``ballast_axes=2`` (the default env) the vertical ballast offset is fixed (U_y3 = 0): no noise
on it and a prior std of 1 mm.
"""

from __future__ import annotations

import math
from collections.abc import Sequence
from typing import Any, NamedTuple

import numpy as np

from airship_gym.airship.sixdof_rates import SixdofConstants, sixdof_constants, transformed_rk4_step
from airship_gym.jit import jit
from airship_gym.tasks import sixdof as task
from baselines.estimation.design import (
    EstimatorDesign,
    Sensors,
    env_sensor_options,
    white_noise_covariance,
)
from baselines.estimation.glide import DEFAULT_NOISE

CHANNELS = (
    "roll", "pitch", "yaw", "p", "q", "r", "b1", "b2", "b3", "v1", "v2", "v3",
    "r_y1", "r_y2", "r_y3", "rdot_y1", "rdot_y2", "rdot_y3", "m_q", "mdot_q", "u", "v", "w",
)  # fmt: skip
"""The 6-DOF channel catalogue (module docstring)."""
ANGLES = ("roll", "pitch", "yaw")
DEFAULT_CHANNELS = (
    "roll", "pitch", "yaw", "p", "q", "r", "b1", "b2", "b3", "v1", "v2", "v3",
    "r_y1", "r_y2", "r_y3", "m_q",
)  # fmt: skip
"""AHRS, rate gyros, GNSS, ballast encoders and the balloonet gauge."""
DEFAULT_STD = {
    "roll": math.radians(0.5), "pitch": math.radians(0.5), "yaw": math.radians(1.0),
    "p": 0.002, "q": 0.002, "r": 0.002, "b1": 0.5, "b2": 0.5, "b3": 1.0,
    "v1": 0.05, "v2": 0.05, "v3": 0.05, "r_y1": 0.005, "r_y2": 0.005, "r_y3": 0.005,
    "rdot_y1": 0.01, "rdot_y2": 0.01, "rdot_y3": 0.01, "m_q": 0.5, "mdot_q": 0.1,
    "u": 0.05, "v": 0.05, "w": 0.05,
}  # fmt: skip
"""Noise std per channel [rad, rad/s, m, m/s, kg, kg/s]."""
PRIOR_STD = (
    (0.05,) * 3 + (5.0,) * 3 + (0.1,) * 3 + (0.01,) * 3 + (0.1,) * 3 + (0.05,) * 3 + (5.0, 1.0)
)
"""Error-state std of the start state's prior (attitude, b, V, Omega, r_y, rdot_y, m_q,
mdot_q)."""
ERROR_DIM = 20


class SixdofModel(NamedTuple):
    """The nominal 6-DOF step (module docstring); ``winds`` the RK4 stage winds of the
    mean wind (substeps, 3, 6)."""

    consts: SixdofConstants
    dt: float
    substeps: int
    winds: np.ndarray
    fd_steps: np.ndarray


@jit
def sixdof_step(x: np.ndarray, u: np.ndarray, model: SixdofModel) -> np.ndarray:
    """One control period of the env's step (:func:`transformed_rk4_step`)."""
    U = (u[0], u[1], u[2], u[3], u[4], u[5], u[6], u[7], u[8], u[9], u[10])
    return transformed_rk4_step(x, U, model.consts, model.winds, model.dt, model.substeps)


@jit(inline=True)
def rotation_vector_exp(w: np.ndarray) -> np.ndarray:
    """``exp(w^)`` (Rodrigues), row-major (9)."""
    t2 = w[0] * w[0] + w[1] * w[1] + w[2] * w[2]
    t = math.sqrt(t2)
    if t < 1e-6:
        a, b = 1.0 - t2 / 6.0, 0.5 - t2 / 24.0
    else:
        a, b = math.sin(t) / t, (1.0 - math.cos(t)) / t2
    x, y, z = w[0], w[1], w[2]
    return np.array([
        1.0 - b * (y * y + z * z), b * x * y - a * z, b * x * z + a * y,
        b * x * y + a * z, 1.0 - b * (x * x + z * z), b * y * z - a * x,
        b * x * z - a * y, b * y * z + a * x, 1.0 - b * (x * x + y * y),
    ])  # fmt: skip


@jit(inline=True)
def product(A: np.ndarray, B: np.ndarray, transpose_a: bool) -> np.ndarray:
    """``A B`` (or ``A^T B``) of two row-major 3x3 matrices given as 9 components."""
    out = np.zeros(9)
    for i in range(3):
        for j in range(3):
            s = 0.0
            for k in range(3):
                s += (A[3 * k + i] if transpose_a else A[3 * i + k]) * B[3 * k + j]
            out[3 * i + j] = s
    return out


@jit
def sixdof_retract(x: np.ndarray, dx: np.ndarray, model: SixdofModel) -> np.ndarray:
    """``R exp(dtheta^)`` and the additive rest (module docstring)."""
    out = np.empty(x.shape[0])
    out[:9] = product(x[:9], rotation_vector_exp(dx[:3]), False)
    out[9:] = x[9:] + dx[3:]
    return out


@jit
def sixdof_local(a: np.ndarray, b: np.ndarray, model: SixdofModel) -> np.ndarray:
    """The error state from ``b`` to ``a``: ``log(R_b^T R_a)`` and the additive rest."""
    M = product(b[:9], a[:9], True)
    c = min(max(0.5 * (M[0] + M[4] + M[8] - 1.0), -1.0), 1.0)
    t = math.acos(c)
    k = 0.5 if t < 1e-6 else 0.5 * t / math.sin(t)
    out = np.empty(ERROR_DIM)
    out[0], out[1], out[2] = k * (M[7] - M[5]), k * (M[2] - M[6]), k * (M[3] - M[1])
    out[3:] = a[9:] - b[9:]
    return out


@jit
def sixdof_channels(x: np.ndarray, model: SixdofModel) -> np.ndarray:
    """:data:`CHANNELS` of state ``x`` (RPY as the env's info: atan2 / asin of R)."""
    roll = math.atan2(x[7], x[8])
    pitch = math.asin(min(max(-x[6], -1.0), 1.0))
    yaw = math.atan2(x[3], x[0])
    v = (x[0] * x[12] + x[1] * x[13] + x[2] * x[14], x[3] * x[12] + x[4] * x[13] + x[5] * x[14],
         x[6] * x[12] + x[7] * x[13] + x[8] * x[14])  # fmt: skip
    return np.array([roll, pitch, yaw, x[15], x[16], x[17], x[9], x[10], x[11], v[0], v[1],
                     v[2], x[18], x[19], x[20], x[21], x[22], x[23], x[24], x[25], x[12],
                     x[13], x[14]])  # fmt: skip


SixdofModel.STEP = sixdof_step
SixdofModel.CHANNELS = sixdof_channels
SixdofModel.RETRACT = sixdof_retract
SixdofModel.LOCAL = sixdof_local


def sixdof_design(
    params: Any,
    dt: float,
    model_inputs: Any,
    substeps: int = 1,
    mean_wind: Sequence[float] = (0.0, 0.0, 0.0),
    channels: Sequence[str] = DEFAULT_CHANNELS,
    std: dict[str, float] | Sequence[float] | None = None,
    noise: dict[str, float] | None = None,
    prior: Sequence[float] | None = None,
    prior_std: Sequence[float] = PRIOR_STD,
    delay: int = 0,
    input_delay: int = 0,
    ballast_axes: int = 3,
) -> EstimatorDesign:
    """The 6-DOF estimator of the nominal ``params`` on the control period ``dt`` in the
    declared ``mean_wind`` (W1, W2, W3); ``model_inputs`` maps the env's physical control to
    the 11 model inputs (the env's action table); ``prior`` the nominal start (required);
    ``noise`` overrides the glide estimator's :data:`~baselines.estimation.glide.
    DEFAULT_NOISE` by name; ``ballast_axes=2``: the vertical ballast offset is fixed (U_y3 =
    0: no noise on it, a prior std of 1 mm)."""
    if prior is None:
        raise ValueError("prior: the nominal start state is required")
    sensors = Sensors.of(CHANNELS, channels, {} if std is None else std, DEFAULT_STD, ANGLES)
    winds = np.zeros((int(substeps), 3, 6))
    winds[..., :3] = np.asarray(mean_wind, dtype=float)[:3]
    steps = np.full(ERROR_DIM, 1e-6)
    steps[3:6] = steps[18] = 1e-4  # position and balloonet mass: their scale is ~100
    model = SixdofModel(sixdof_constants(params), float(dt), int(substeps), winds, steps)
    q = {**DEFAULT_NOISE, **(noise or {})}
    pairs = [(i, 9 + i, q["pitch"] ** 2) for i in range(3)]
    pairs += [(12 + i, 15 + i, q["ballast"] ** 2) for i in range(ballast_axes)]
    pairs += [(18, 19, q["balloonet"] ** 2)]
    singles = [(6 + i, q["velocity"] ** 2) for i in range(3)]
    singles += [(3 + i, q["position"] ** 2) for i in range(3)]
    Q = white_noise_covariance(ERROR_DIM, dt, pairs, singles)
    p_std = np.array(prior_std, dtype=float)
    if ballast_axes == 2:
        p_std[[14, 17]] = 1e-3
    return EstimatorDesign(
        model,
        sensors,
        Q,
        np.array(prior, dtype=float),
        p_std,
        int(delay),
        int(input_delay),
        np.zeros(11),
        model_inputs,
    )


def design_for(policy: Any, env: Any, **options: Any) -> EstimatorDesign:
    """:func:`sixdof_design` for the 6-DOF baseline of ``env``: the baseline's declared
    parameters, the env's control period, substeps, action table and mean wind, its start
    trim in the mean wind as the prior."""
    u = env.unwrapped
    mean = tuple(u.wind.mean)
    options.setdefault("prior", u.trim_state((*mean, 0.0, 0.0, 0.0)))
    options.setdefault("ballast_axes", u.ballast_axes)
    return sixdof_design(policy.declared.params, u.dt, u.model_inputs, u.substeps, mean,
                         **options)  # fmt: skip


class Observation:
    """The env's observation of a state estimate (:func:`airship_gym.tasks.sixdof.
    single_observe`, the env's own compiled function, in the declared mean wind):
    ``obs(x, step, control)`` at control step ``step``."""

    def __init__(self, env: Any) -> None:
        u = env.unwrapped
        self.fields, self.tables = u._task_fields, u._tables
        self.wind = tuple(float(v) for v in u.wind.mean[:3])

    def __call__(self, x: np.ndarray, step: int, control: Any = None) -> np.ndarray:
        obs = np.empty(task.OBS_DIM, dtype=np.float32)
        task.single_observe(tuple(float(v) for v in x), int(step), self.fields, self.tables,
                            self.wind, obs, np.empty(task.INFO_SIZE))  # fmt: skip
        return obs


ENV_CHANNELS = {"phi": "roll", "theta": "pitch", "psi": "yaw", "u": "u", "v": "v", "w": "w",
                "p": "p", "q": "q", "r": "r", "r_y1": "r_y1", "r_y2": "r_y2", "r_y3": "r_y3",
                "rdot_y1": "rdot_y1", "rdot_y2": "rdot_y2", "rdot_y3": "rdot_y3",
                "m_q": "m_q", "mdot_q": "mdot_q"}  # fmt: skip
"""The env's measured channels (:data:`~airship_gym.tasks.airship_arguments.SIXDOF_CHANNELS`)
its observation gives back (:func:`~airship_gym.tasks.sixdof.channels_of_observation`), by
their names in :data:`CHANNELS`; the position and the air-relative velocity are left out
(the observation holds them only as path deviations and air data)."""


def env_channels(ballast_axes: int) -> tuple[str, ...]:
    """The env's channels a filter measures (:data:`ENV_CHANNELS`, env names); with
    ``ballast_axes=2`` the vertical ballast is fixed (not measured)."""
    skip = ("r_y3", "rdot_y3") if ballast_axes == 2 else ()
    return tuple(name for name in ENV_CHANNELS if name not in skip)


def env_sensor_design(policy: Any, env: Any, **options: Any) -> EstimatorDesign:
    """:func:`design_for` of the env's own sensors (:func:`env_channels`, recovered from its
    observation by :class:`MeasurementOfObservation`) with the env's declared noise std per
    channel (a floor of 1e-6 where it declares none) and its declared sensor and actuator
    delays, in control periods (the 6-DOF's plant step); never an episode's draw. A
    declared ``sensor_bias`` is not estimated (no bias states): it stays an error of the
    estimate."""
    from airship_gym.tasks.airship_arguments import SIXDOF_CHANNELS

    u = env.unwrapped
    return design_for(policy, env, **env_sensor_options(
        u.plant, SIXDOF_CHANNELS, env_channels(u.ballast_axes), ENV_CHANNELS, options))


class MeasurementOfObservation:
    """The env's measured channels (:func:`env_channels`) from its observation at control
    step ``step`` (:func:`airship_gym.tasks.sixdof.channels_of_observation`: the heading
    from its error and the segment's heading on the clock)."""

    def __init__(self, env: Any) -> None:
        from airship_gym.tasks.airship_arguments import SIXDOF_CHANNELS

        u = env.unwrapped
        self.task, self.tables = u.task, u._tables
        self.index = [SIXDOF_CHANNELS.index(n) for n in env_channels(u.ballast_axes)]

    def __call__(self, obs: np.ndarray, step: int) -> np.ndarray:
        return task.channels_of_observation(obs, step, self.task, self.tables)[self.index]
