"""The glide estimator: the longitudinal RK4 step as the filter's model, its sensors and the
baselines' observation of an estimate.

Model: :class:`GlideModel`, the glide env's step (:func:`airship_gym.tasks.glide.
rk4_substep`: the transformed model, eqs 35-38, in ``"acceleration"`` mode, eq 31 in
``"force"`` mode) over the control period ``dt`` (``substeps`` as the env) with the nominal
parameters and the declared mean wind (a gust is the process noise's); input the env's
physical control (acceleration mode ``(U_y1, U_b)``, U_y3 = 0; force mode ``(u_y1, u_y3,
u_b)``); state the env's layout (``state_names``).

Channels (:data:`CHANNELS`, both layouts): pitch ``theta`` and pitch rate ``q``, the body
velocity ``u, w``, the inertial velocity ``v1, v3`` (b1 forward-horizontal, b3 down) and
position ``b1, b3``, the airspeed in the mean wind, the ballast offsets and rates, the
balloonet mass and rate (``mdot_q`` is the input ``u_b`` in force mode, not a channel there).
Default sensors (:func:`default_channels`): an attitude and heading reference (``theta``)
with its rate gyro (``q``); GNSS position and velocity (``b1, b3, v1, v3``); the ballast
track's position encoder (``r_y1``, and ``r_y3`` in force mode, where the ballast moves
vertically) and the balloonet's mass gauge (``m_q``, from its pressure and temperature).
The body velocity follows from the GNSS velocity and the pitch; the rates of the internal
masses, which the baselines feed back, are estimated: the model knows their inputs exactly
(r_y'' = U_y, m_q'' = U_b). Airspeed is left out by default (at 2 m/s a pitot tube reads
little; an anemometer is the ``airspeed`` channel).

Process noise (:func:`glide_design`): white accelerations (std per sqrt(s)) on the body
velocity ``u, w`` (0.01 m/s^2, the gusts' forces), the pitch (0.002 rad/s^2), the ballast
(0.01 m/s^2) and the balloonet (0.5 kg/s^2, their actuators' lag), and a random walk of the
position (0.01 m/sqrt(s)); in acceleration mode the vertical ballast offset is fixed
(U_y3 = 0: no noise, a prior std of 1 mm). In force mode the ballast momentum takes m_y
times the ballast noise and the balloonet mass (whose rate is the input u_b) a random walk
of the balloonet noise times 1 s.
"""

from __future__ import annotations

import math
from collections.abc import Sequence
from typing import Any, NamedTuple

import numpy as np

from airship_gym.airship.longitudinal import STATE_NAMES, LongitudinalConstants
from airship_gym.airship.longitudinal import longitudinal_constants as constants_of
from airship_gym.airship.transformed import TRANSFORMED_STATE_NAMES
from airship_gym.jit import jit
from airship_gym.tasks import glide as task
from baselines.estimation.design import (
    EstimatorDesign,
    Sensors,
    env_sensor_options,
    white_noise_covariance,
)

CHANNELS = (
    "theta", "q", "u", "w", "v1", "v3", "b1", "b3", "airspeed",
    "r_y1", "rdot_y1", "r_y3", "rdot_y3", "m_q", "mdot_q",
)  # fmt: skip
"""The glide channel catalogue (module docstring)."""
DEFAULT_STD = {
    "theta": math.radians(0.5), "q": 0.002, "u": 0.05, "w": 0.05, "v1": 0.05, "v3": 0.05,
    "b1": 0.5, "b3": 1.0, "airspeed": 0.05, "r_y1": 0.005, "rdot_y1": 0.01, "r_y3": 0.005,
    "rdot_y3": 0.01, "m_q": 0.5, "mdot_q": 0.1,
}  # fmt: skip
"""Noise std per channel [rad, rad/s, m/s, m, kg, kg/s]."""
DEFAULT_NOISE = {"velocity": 0.01, "pitch": 0.002, "ballast": 0.01, "balloonet": 0.5,
                 "position": 0.01}  # fmt: skip
"""The process noise's stds per sqrt(s) (module docstring)."""
PRIOR_STD = {"theta": 0.05, "q": 0.01, "u": 0.1, "w": 0.1, "r_y1": 0.1, "r_y3": 0.05,
             "rdot_y1": 0.05, "rdot_y3": 0.05, "Gamma_y1": 5.0, "Gamma_y3": 5.0, "m_q": 5.0,
             "mdot_q": 1.0, "b1": 5.0, "b3": 5.0}  # fmt: skip
"""Std of the start state's prior about the nominal start, per state name."""


def default_channels(action_mode: str = "acceleration") -> tuple[str, ...]:
    """AHRS, GNSS, ballast encoder and balloonet gauge (module docstring)."""
    vertical = ("r_y3",) if action_mode == "force" else ()
    return ("theta", "q", "v1", "v3", "b1", "b3", "r_y1", *vertical, "m_q")


class GlideModel(NamedTuple):
    """The nominal glide step (module docstring); ``like`` a state tuple of the layout
    (12 components: acceleration mode, 11: force mode)."""

    consts: LongitudinalConstants
    dt: float
    substeps: int
    W1: float
    W3: float
    like: tuple
    fd_steps: np.ndarray


@jit
def glide_step(x: np.ndarray, u: np.ndarray, model: GlideModel) -> np.ndarray:
    """One control period of the env's RK4 (the still-air form when the mean wind is 0)."""
    s = task.state_row(x.reshape((1, x.shape[0])), 0, model.like)
    U = task.inputs_of(u.reshape((1, u.shape[0])), 0, u.shape[0])
    h = model.dt / model.substeps
    W = (model.W1, model.W3, 0.0, 0.0)
    for _ in range(model.substeps):
        if model.W1 == 0.0 and model.W3 == 0.0:
            s = task.rk4_substep(s, U, model.consts, None, None, None, h)
        else:
            s = task.rk4_substep(s, U, model.consts, W, W, W, h)
    out = np.empty(len(s))
    for i in range(len(s)):
        out[i] = s[i]
    return out


@jit
def glide_channels(x: np.ndarray, model: GlideModel) -> np.ndarray:
    """:data:`CHANNELS` of state ``x`` (force mode: ``mdot_q`` 0, not a channel there)."""
    s = task.state_row(x.reshape((1, x.shape[0])), 0, model.like)
    theta, q, u, w = s[0], s[1], s[2], s[3]
    r1, dr1, mq, dmq, r3, dr3 = task.internal_motion(s, model.consts.m_y, 0.0)
    airspeed, _ = task.air_relative_glide(theta, u, w, model.W1, model.W3, True)
    c, sn = math.cos(theta), math.sin(theta)
    return np.array([theta, q, u, w, u * c + w * sn, -u * sn + w * c, s[-2], s[-1], airspeed,
                     r1, dr1, r3, dr3, mq, dmq])  # fmt: skip


GlideModel.STEP = glide_step
GlideModel.CHANNELS = glide_channels


def state_names(action_mode: str) -> tuple[str, ...]:
    """The state layout of an action mode (the env's ``state_names``)."""
    return TRANSFORMED_STATE_NAMES if action_mode == "acceleration" else STATE_NAMES


def glide_design(
    params: Any,
    dt: float,
    substeps: int = 1,
    action_mode: str = "acceleration",
    mean_wind: Sequence[float] = (0.0, 0.0),
    channels: Sequence[str] | None = None,
    std: dict[str, float] | Sequence[float] | None = None,
    noise: dict[str, float] | None = None,
    prior: Sequence[float] | None = None,
    prior_std: dict[str, float] | None = None,
    delay: int = 0,
    input_delay: int = 0,
) -> EstimatorDesign:
    """The glide estimator of the nominal parameters ``params`` on the control period ``dt``
    in the declared ``mean_wind`` (W1, W3) (module docstring for the defaults; ``noise``
    and ``prior_std`` override :data:`DEFAULT_NOISE` / :data:`PRIOR_STD` by name).
    ``prior`` the nominal start (required: the trim the env starts at)."""
    names = state_names(action_mode)
    channels = default_channels(action_mode) if channels is None else tuple(channels)
    if action_mode == "force" and "mdot_q" in channels:
        raise ValueError("mdot_q is the input u_b in force mode, not a measured channel")
    if prior is None:
        raise ValueError("prior: the nominal start state is required")
    sensors = Sensors.of(CHANNELS, channels, {} if std is None else std, DEFAULT_STD)
    n = len(names)
    like = (0.0,) * n
    scale = np.array([100.0 if name in ("m_q", "b1", "b3", "Gamma_y1", "Gamma_y3") else 1.0
                      for name in names])  # fmt: skip
    model = GlideModel(constants_of(params), float(dt), int(substeps), float(mean_wind[0]),
                       float(mean_wind[1]), like, 1e-6 * scale)  # fmt: skip
    q = {**DEFAULT_NOISE, **(noise or {})}
    at = names.index
    pairs = [(at("theta"), at("q"), q["pitch"] ** 2)]
    singles = [(at(v), q["velocity"] ** 2) for v in ("u", "w")]
    singles += [(at(b), q["position"] ** 2) for b in ("b1", "b3")]
    if action_mode == "acceleration":
        # r_y3 is fixed in this mode (U_y3 = 0): no noise there, a tight prior
        pairs += [(at("r_y1"), at("rdot_y1"), q["ballast"] ** 2),
                  (at("m_q"), at("mdot_q"), q["balloonet"] ** 2)]  # fmt: skip
    else:  # force mode: the ballast momentum and the balloonet mass take the inputs' errors
        m_y = float(params.m_y)
        singles += [(at(G), (m_y * q["ballast"]) ** 2) for G in ("Gamma_y1", "Gamma_y3")]
        singles += [(at("m_q"), q["balloonet"] ** 2)]  # over 1 s
    Q = white_noise_covariance(n, dt, pairs, singles)
    fixed = {"r_y3": 1e-3, "rdot_y3": 1e-3} if action_mode == "acceleration" else {}
    p_std = {**PRIOR_STD, **fixed, **(prior_std or {})}
    return EstimatorDesign(
        model,
        sensors,
        Q,
        np.array(prior, dtype=float),
        np.array([p_std[s] for s in names]),
        int(delay),
        int(input_delay),
        np.zeros(2 if action_mode == "acceleration" else 3),
    )


def design_for(policy: Any, env: Any, **options: Any) -> EstimatorDesign:
    """:func:`glide_design` for a glide baseline of ``env``: the baseline's declared
    parameters (``policy.params``), the env's control period, substeps, action mode and
    mean wind, and its start trim in the mean wind as the prior."""
    u = env.unwrapped
    options.setdefault("prior", u.starts.mean_wind(0))
    return glide_design(policy.params, u.dt, u.substeps, u.action_mode, tuple(u.wind.mean),
                        **options)  # fmt: skip


class Observation:
    """The env's observation of a state estimate (:func:`airship_gym.tasks.glide.
    observe_rows`, the env's own function, in the declared mean wind): ``obs(x, step,
    control)`` at step ``step`` of the schedule's clock (force mode: the balloonet rate is
    the last control's ``u_b``)."""

    def __init__(self, env: Any) -> None:
        u = env.unwrapped
        self.tables = task.task_tables([u.condition])
        self.like = (0.0,) * len(u.state_names)
        self.task = u.task
        self.wind = np.array([u.wind.mean], dtype=float)
        self.force = u.action_mode == "force"

    def __call__(self, x: np.ndarray, step: int, control: Any = None) -> np.ndarray:
        mdot_q = float(control[2]) if self.force and control is not None else 0.0
        out = task.observation_buffers(1)
        task.observe_rows(
            np.array([x], dtype=float), self.like, np.zeros(1, np.int64), np.array([step]),
            np.array([mdot_q]), self.tables, self.wind, np.ones(1, dtype=bool), self.task,
            *out)  # fmt: skip
        return out[0][0]


ENV_CHANNELS = {"theta": "theta", "q": "q", "u": "u", "w": "w", "V_a": "airspeed",
                "r_y1": "r_y1", "rdot_y1": "rdot_y1", "m_q": "m_q", "mdot_q": "mdot_q",
                "r_y3": "r_y3", "rdot_y3": "rdot_y3"}  # fmt: skip
"""The env's measured channels (:data:`~airship_gym.tasks.airship_arguments.GLIDE_CHANNELS`)
its observation gives back (:func:`~airship_gym.tasks.glide.channels_of_observation`), by
their names in :data:`CHANNELS`. The flow angle ``alpha`` is left out (the filter's airspeed
and body velocity carry it), and so is the position (the observation holds only its path
deviation, which no glide baseline reads)."""


def env_channels(action_mode: str) -> tuple[str, ...]:
    """The env's channels a filter measures (:data:`ENV_CHANNELS`, env names): in
    acceleration mode the vertical ballast is fixed (not measured), in force mode the
    balloonet rate is the input ``u_b`` (not a channel)."""
    skip = ("r_y3", "rdot_y3") if action_mode == "acceleration" else ("mdot_q",)
    return tuple(name for name in ENV_CHANNELS if name not in skip)


def env_sensor_design(policy: Any, env: Any, **options: Any) -> EstimatorDesign:
    """:func:`design_for` of the env's own sensors (:func:`env_channels`, recovered from its
    observation by :class:`MeasurementOfObservation`) with the env's declared noise std per
    channel (a floor of 1e-6 where it declares none) and its declared sensor and actuator
    delays (the filter's ``delay`` and ``input_delay``, in control periods: the glide's plant
    step); never an episode's draw. A declared ``sensor_bias`` is not estimated here (no
    bias states): it stays an error of the estimate."""
    from airship_gym.tasks.airship_arguments import GLIDE_CHANNELS

    u = env.unwrapped
    return design_for(policy, env, **env_sensor_options(
        u.plant, GLIDE_CHANNELS, env_channels(u.action_mode), ENV_CHANNELS, options))


class MeasurementOfObservation:
    """The env's measured channels (:func:`env_channels`) from its observation
    (:func:`airship_gym.tasks.glide.channels_of_observation` with the env's observation
    gains); ``step`` is not needed (no entry depends on the clock)."""

    def __init__(self, env: Any) -> None:
        from airship_gym.tasks.airship_arguments import GLIDE_CHANNELS

        u = env.unwrapped
        self.gains = u.condition.obs_gains
        self.index = [GLIDE_CHANNELS.index(n) for n in env_channels(u.action_mode)]

    def __call__(self, obs: np.ndarray, step: int) -> np.ndarray:
        return task.channels_of_observation(obs, self.gains)[self.index]
