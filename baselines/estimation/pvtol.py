"""The PVTOL estimator: eq (5)'s RK4 step as the filter's model, its sensors and the
baselines' observation of an estimate.

Model: :class:`PVTOLModel`, the RK4 of :func:`airship_gym.pvtol.dynamics.rk4_substeps` over
the plant step ``dt`` (``substeps`` as the env), the nominal coupling ``epsilon``, no
disturbance; input the physical ``(u1, u2)`` (the env's action map applied and saturated);
state ``x = (y, y', z, z', phi, phi')``.

Channels (:data:`CHANNELS`): the six states. Default sensors (:data:`DEFAULT_CHANNELS`):
a motion-capture system giving the position ``y, z`` and the roll ``phi``, and a rate gyro
giving ``phi'``; the velocities are estimated (pass ``channels`` to measure them as well).
Default stds (:data:`DEFAULT_STD`, normalized units: a position of 0.01 is ~10 cm) are
placeholders for the env's sensor configuration.

Process noise (:func:`pvtol_design`): continuous white accelerations on ``y''`` and ``z''``
of std ``acceleration_noise[0]`` (g per sqrt(s)) and on ``phi''`` of std
``acceleration_noise[1]`` (rad/s^2 per sqrt(s)), default (0.05, 0.1): they stand for the
gusts (``gust_intensity`` 0.05 g of correlation time 1 s has a density ~2 * 0.05^2 * 1), the
model error of ``epsilon`` and the actuators' lag.
"""

from __future__ import annotations

import dataclasses
import math
from collections.abc import Sequence
from typing import Any, NamedTuple

import numpy as np

from airship_gym.jit import jit
from airship_gym.pvtol.dynamics import HOVER_CONTROL, rk4_substeps
from airship_gym.realism.plant import ideal_rows
from airship_gym.tasks import pvtol as task
from baselines.estimation.design import EstimatorDesign, Sensors, white_noise_covariance

CHANNELS = ("y", "y'", "z", "z'", "phi", "phi'")
"""The PVTOL channel catalogue: the state."""
DEFAULT_CHANNELS = ("y", "z", "phi", "phi'")
"""Motion capture (y, z, phi) and a rate gyro (phi')."""
DEFAULT_STD = {"y": 0.01, "y'": 0.01, "z": 0.01, "z'": 0.01, "phi": 0.01, "phi'": 0.01}
"""Noise std per channel [normalized units, rad, rad/s]."""
DEFAULT_ACCELERATION_NOISE = (0.05, 0.1)
DEFAULT_PRIOR_STD = (0.5, 0.5, 0.5, 0.5, 0.2, 0.2)
"""Std of the start state's prior about the nominal start (the first measurement pins the
measured channels)."""


class PVTOLModel(NamedTuple):
    """The nominal PVTOL plant step (module docstring)."""

    epsilon: float
    dt: float
    substeps: int
    fd_steps: np.ndarray


@jit
def pvtol_step(x: np.ndarray, u: np.ndarray, model: PVTOLModel) -> np.ndarray:
    """One plant step of eq (5): the env's RK4 (:func:`rk4_substeps`), no disturbance."""
    phi = x[4]
    xn, _, _ = rk4_substeps(
        (x[0], x[1], x[2], x[3], x[4], x[5]),
        u[0],
        u[1],
        model.epsilon,
        0.0,
        0.0,
        model.dt,
        model.substeps,
        math.sin(phi),
        math.cos(phi),
    )
    out = np.empty(6)
    for i in range(6):
        out[i] = xn[i]
    return out


@jit
def pvtol_channels(x: np.ndarray, model: PVTOLModel) -> np.ndarray:
    """:data:`CHANNELS`: the state itself."""
    return x.copy()


PVTOLModel.STEP = pvtol_step
PVTOLModel.CHANNELS = pvtol_channels


class PVTOLBiasModel(NamedTuple):
    """:class:`PVTOLModel` with a constant bias per channel: state ``(x, b)`` (12), the
    channels ``x + b``; the biases' error states start at the declared bias stds (a zero std:
    a channel without bias, its state stays 0)."""

    epsilon: float
    dt: float
    substeps: int
    fd_steps: np.ndarray


@jit
def pvtol_bias_step(x: np.ndarray, u: np.ndarray, model: PVTOLBiasModel) -> np.ndarray:
    """:func:`pvtol_step` of the state, the biases held."""
    out = x.copy()
    out[:6] = pvtol_step(x[:6].copy(), u, PVTOLModel(model.epsilon, model.dt, model.substeps,
                                                     model.fd_steps[:6]))
    return out


@jit
def pvtol_bias_channels(x: np.ndarray, model: PVTOLBiasModel) -> np.ndarray:
    """:data:`CHANNELS` as biased sensors report them: state plus bias."""
    return x[:6] + x[6:]


PVTOLBiasModel.STEP = pvtol_bias_step
PVTOLBiasModel.CHANNELS = pvtol_bias_channels


def pvtol_model(epsilon: float, dt: float, substeps: int = 1) -> PVTOLModel:
    """The nominal model record (finite-difference steps 1e-6 per state)."""
    return PVTOLModel(float(epsilon), float(dt), int(substeps), np.full(6, 1e-6))


def pvtol_design(
    epsilon: float,
    dt: float,
    substeps: int = 1,
    channels: Sequence[str] = DEFAULT_CHANNELS,
    std: dict[str, float] | Sequence[float] | None = None,
    acceleration_noise: Sequence[float] = DEFAULT_ACCELERATION_NOISE,
    prior: Sequence[float] = (0.0,) * 6,
    prior_std: Sequence[float] = DEFAULT_PRIOR_STD,
    delay: int = 0,
    input_delay: int = 0,
) -> EstimatorDesign:
    """The PVTOL estimator of the nominal ``epsilon`` on the plant step ``dt`` (module
    docstring for the defaults). ``delay`` / ``input_delay`` in plant steps; before the first
    command the plant holds the hover trim."""
    sensors = Sensors.of(CHANNELS, channels, {} if std is None else std, DEFAULT_STD)
    qa, qr = (float(s) ** 2 for s in acceleration_noise)
    Q = white_noise_covariance(6, dt, pairs=((0, 1, qa), (2, 3, qa), (4, 5, qr)))
    return EstimatorDesign(
        pvtol_model(epsilon, dt, substeps),
        sensors,
        Q,
        np.array(prior, dtype=float),
        np.array(prior_std, dtype=float),
        int(delay),
        int(input_delay),
        np.array(HOVER_CONTROL, dtype=float),
    )


def design_for(policy: Any, env: Any, **options: Any) -> EstimatorDesign:
    """:func:`pvtol_design` for a PVTOL baseline of ``env``: the baseline's nominal model
    ``epsilon`` (never an episode's draw), the env's plant step and substeps, the env's
    declared start state as the prior."""
    u = env.unwrapped
    options.setdefault("prior", u.initial_state)
    return pvtol_design(policy.epsilon, u.dt, u.substeps, **options)


class Observation:
    """The env's observation of a state estimate (:func:`airship_gym.tasks.pvtol.
    observe_rows`, the env's own function): ``obs(x, step)`` at control step ``step`` on
    the baselines' clock (the reference at plant step ``step * hold``)."""

    def __init__(self, env: Any) -> None:
        from airship_gym.envs.pvtol_track import reference_rows, shared_reference_table

        u = env.unwrapped
        self.task, self.hold = u.task, u.hold
        self.table = shared_reference_table(u.table_rows, u.dt, u.reference_parameters)
        self.refs = reference_rows(u.reference_parameters)
        self.size = u.observation_size

    def __call__(self, x: np.ndarray, step: int, control: Any = None) -> np.ndarray:
        obs = np.empty((1, self.size), dtype=np.float32)
        task.observe_rows(
            np.array([x[:6]], dtype=float),  # (a bias model's estimate: the state part)
            np.array([step * self.hold]),
            self.task,
            self.table,
            self.refs,
            obs,
            np.empty((2, 1)),
            np.empty((1, task.INFO_SIZE)),
            *ideal_rows(1),
        )
        return obs[0]


def env_sensor_design(policy: Any, env: Any, **options: Any) -> EstimatorDesign:
    """:func:`design_for` of the env's own sensors: every channel measured (the env's
    measured state, recovered from its observation by :class:`MeasurementOfObservation`),
    with the env's declared noise std per channel (a floor of 1e-6 where it declares none)
    and its declared sensor and actuator delays (the filter's ``delay`` and
    ``input_delay``), all the sensor and actuator datasheet values a practitioner has;
    never an episode's draw (bias, ranges, model error). A declared ``sensor_bias`` adds a
    bias state per channel (:class:`PVTOLBiasModel`, prior std the declared one): the filter
    estimates the episode's bias."""
    plant = env.unwrapped.plant
    options.setdefault("channels", CHANNELS)
    options.setdefault("std", tuple(max(s, 1e-6) for s in plant.noise))
    options.setdefault("delay", plant.sensor_delay)
    options.setdefault("input_delay", plant.actuator_delay)
    design = design_for(policy, env, **options)
    if not any(plant.bias):
        return design
    # a declared bias: estimate it (a constant of the declared std per channel, a slow walk)
    bias_std = np.array(plant.bias, dtype=float)
    Q = np.zeros((12, 12))
    Q[:6, :6] = design.process_noise
    Q[6:, 6:] = np.diag((1e-4 * bias_std) ** 2 * design.model.dt)
    return dataclasses.replace(
        design, model=PVTOLBiasModel(*design.model[:3], np.full(12, 1e-6)),
        process_noise=Q, prior=np.concatenate([design.prior, np.zeros(6)]),
        prior_std=np.concatenate([design.prior_std, bias_std]))


class MeasurementOfObservation:
    """The env's measured state from its observation (the inverse of
    :func:`airship_gym.tasks.pvtol.write_observation` on indices 0-6): ``y = e_y + y_d``,
    ``z = e_z + z_d``, the velocities likewise, ``phi = atan2(sin, cos)``, ``phi'``; the
    reference at control step ``step`` of the baselines' clock."""

    def __init__(self, env: Any) -> None:
        from airship_gym.envs.pvtol_track import reference_rows, shared_reference_table

        u = env.unwrapped
        self.hold, self.dt = u.hold, u.dt
        self.table = shared_reference_table(u.table_rows, u.dt, u.reference_parameters)
        self.refs = reference_rows(u.reference_parameters)

    def __call__(self, obs: np.ndarray, step: int) -> np.ndarray:
        r = task.reference_at(self.table, self.refs, 0, step * self.hold, self.dt)
        o = np.asarray(obs, dtype=float)
        return np.array([o[0] + r[0], o[2] + r[1], o[1] + r[3], o[3] + r[4],
                         math.atan2(o[4], o[5]), o[6]])
