"""The airship envs' arguments (Liu, Wu & Hu 2010), declared once.

:data:`GLIDE_ARGUMENTS` (the longitudinal glide env) and :data:`SIXDOF_ARGUMENTS` (the
6-DOF env) share the rows of the path, the timing, the wind and the envelope, written once
here (:func:`shared`). Each table is the single source of its env's constructor checks,
its manual's Arguments table and the values its task record is built from.
"""

from __future__ import annotations

import math
from dataclasses import replace
from typing import Any

from airship_gym.airship.equilibrium import TABLE3_WIND_ANGLE_DEG
from airship_gym.airship.glide_path import PAPER_PATH_DEG
from airship_gym.airship.parameters import TABLE1, AirshipParameters
from airship_gym.airship.uncertain_parameters import UNCERTAIN_NAMES
from airship_gym.arguments import (
    Argument,
    ArgumentTable,
    Choice,
    Custom,
    Flag,
    Integer,
    Interval,
    Real,
    Vector,
)
from airship_gym.realism.arguments import realism_arguments
from airship_gym.validation import (
    MAX_PATH_SEGMENTS,
    MAX_SUBSTEPS,
    ArgumentTypeError,
    check_finite,
    check_vector,
)
from airship_gym.wind import GUST_KINDS

AIRSPEED_RANGE = (0.05, 20.0)
"""Target airspeed [m/s]: above ~4.5 m/s Table 1's airship cannot trim any feasible glide
(it would need a negative balloonet mass)."""
ACTION_MODES = ("acceleration", "force")
PAPER_HEADINGS_DEG = (0.0, 30.0, 60.0, 90.0)
"""Default headings of the 6-DOF env's four segments: a +30 deg turn at every switch."""


def resolve_params(name: str, params: AirshipParameters | dict | None) -> AirshipParameters:
    """Table 1 (None), the given parameters, or Table 1 with a dict of overrides."""
    if params is None:
        return TABLE1
    if isinstance(params, AirshipParameters):
        return params
    if isinstance(params, dict):
        return replace(TABLE1, **{k: _param_override(k, v) for k, v in params.items()})
    raise ValueError(f"{name} must be AirshipParameters, a dict or None, got {params!r}")


def _param_override(name: str, value: Any) -> Any:
    """A Table-1 override checked by the kind of its default (a 3-vector, a model choice
    string or a number), else an error naming ``params[name]``."""
    if name not in TABLE1.__dataclass_fields__:
        raise ValueError(f"params: unknown parameter {name!r}; known: {sorted(TABLE1.as_dict())}")
    default, field = getattr(TABLE1, name), f"params[{name!r}]"
    if isinstance(default, tuple):
        return check_vector(field, value, len(default))
    if isinstance(default, str):  # a model choice: the dataclass checks the value
        if not isinstance(value, str):
            raise ArgumentTypeError(f"{field} must be a string, got {value!r}")
        return value
    return check_finite(field, value)


OPEN = {"open_low": True}
PATH = Argument("path", Vector((1, MAX_PATH_SEGMENTS), Real(-90.0, 90.0)), PAPER_PATH_DEG,
                "glide angle xi of each segment", "deg", per_env=True)
TIMING = (
    Argument("airspeed", Real(*AIRSPEED_RANGE), 2.0, "target airspeed V of every segment",
             "m/s", per_env=True),
    Argument("segment_duration", Real(0.0, 1e5, **OPEN), 150.0, "time per segment", "s"),
    Argument("transition_time", Real(0.0, 1e5, **OPEN), 10.0,
         "planned transition after a switch, <= ``segment_duration``", "s"),
)
WIND = (
    Argument("wind_speed", Real(0.0, 20.0), 0.0, "mean horizontal wind", "m/s", per_env=True),
    Argument("wind_angle_deg", Real(-360.0, 360.0), TABLE3_WIND_ANGLE_DEG,
         "direction the air moves toward, below the forward horizontal", "deg", per_env=True),
)
GUSTS = (
    Argument("gust_intensity", Real(0.0, 5.0), 0.0, "gust std (0: steady wind)", "m/s",
             per_env=True),
    Argument("gust_length_scale", Real(1.0, 1e4), 50.0, "Dryden length scale", "m",
             per_env=True),
    Argument("gust_kind", Choice(GUST_KINDS), "dryden", "turbulence model"),
)
STEPPING = (
    Argument("dt", Real(0.0, 10.0, **OPEN), 0.25, "control period, <= ``transition_time``", "s"),
    Argument("substeps", Integer(1, MAX_SUBSTEPS), 1, "RK4 steps per control period"),
)
BALLOONET = Argument("balloonet_mass_range", Interval(0.0, 1e4, strict=True), (0.0, 150.0),
                 "allowed balloonet mass m_q", "kg")
PITCH_LIMIT = Argument("max_abs_theta_deg", Real(0.0, 90.0, **OPEN), 60.0,
                   "loss limit on the pitch |theta|", "deg")
ACCELERATIONS = (
    Argument("max_ballast_acceleration", Real(0.0, 100.0, **OPEN), 5.0,
         "ballast acceleration U_y at ``a = +-1``", "m/s^2"),
    Argument("max_balloonet_acceleration", Real(0.0, 1000.0, **OPEN), 50.0,
         "balloonet acceleration U_b at ``a = +-1``", "kg/s^2"),
)
PARAMS = Argument("params", Custom(resolve_params, "None (Table 1), AirshipParameters or a dict "
                               "of Table-1 overrides", "AirshipParameters, dict"),
              None, "the airship's parameters")



def action_scale(sizes: tuple[int, int]) -> Argument:
    """The learning argument ``action_scale``: one command per input, ``sizes`` entries."""
    return Argument("action_scale", Vector(sizes, Real(0.0, math.inf, **OPEN)), None,
                    "command at ``a = +-1`` per input (None: the bounds)", optional=True)


REWARD_SHAPING = (
    Argument("reward_angle_tolerance_deg", Real(0.0, math.inf), 0.0,
             "glide-angle reward kernel width (0: none)", "deg"),
    Argument("reward_speed_tolerance", Real(0.0, math.inf), 0.0,
             "airspeed reward kernel width (0: none)", "m/s"),
    Argument("reward_trim_weight", Real(0.0, math.inf), 0.0, "weight of the trim cost"),
)
"""The learning arguments of the reward (defaults: the suites' reward, no shaping)."""
WIND_SPEED_RANGE = Argument("wind_speed_range", Interval(0.0, 20.0), None,
                            "wind speed drawn each reset", "m/s", optional=True)
EPISODE_DURATION = Argument("episode_duration", Real(0.0, math.inf, **OPEN), None,
                            "episode length, >= ``dt`` (None: the whole path)", "s",
                            optional=True)

GLIDE_CHANNELS = ("theta", "q", "u", "w", "V_a", "alpha", "r_y1", "rdot_y1", "m_q",
                  "mdot_q", "r_y3", "rdot_y3", "b1", "b3")
"""The glide's measured physical channels (the order of ``sensor_noise``): pitch and pitch
rate (IMU), ground-relative body velocity (GNSS), airspeed and flow angle of attack (air
data), ballast position and rate (encoders), balloonet mass and rate, position (GNSS,
altitude ``-b3``). The observation is built from them (:func:`~airship_gym.tasks.glide.
measured_observation`)."""
GLIDE_INPUTS = ("U_y1 | u_y1", "U_y3 | u_y3", "U_b | u_b")
"""The actuated inputs (the order of ``actuator_time_constant``): the mode's physical
commands, acceleration mode's (U_y1, U_y3 = 0, U_b) or force mode's (u_y1, u_y3, u_b)."""


def travel(name: str, high: float, default: float, meaning: str) -> Argument:
    """A ballast travel limit [m] in (0, high]."""
    return Argument(name, Real(0.0, high, **OPEN), default, meaning, "m")


GLIDE_ARGUMENTS = ArgumentTable((
    PATH, *TIMING, *WIND, *GUSTS, *STEPPING,
    Argument("action_mode", Choice(ACTION_MODES), "acceleration",
         "inputs: accelerations (eqs 50-52) or force and rate (eq 31)"),
    *ACCELERATIONS,
    Argument("max_ballast_force", Real(0.0, 1e5, **OPEN), 1000.0,
         "ballast force at ``a = +-1`` (force mode)", "N"),
    Argument("max_balloonet_rate", Real(0.0, 1000.0, **OPEN), 30.0,
         "balloonet mass rate at ``a = +-1`` (force mode)", "kg/s"),
    travel("ballast_travel", 10.0, 3.0, "ballast travel |r_y1|"),
    travel("ballast_vertical_travel", 3.0, 0.5, "ballast vertical travel (force mode)"),
    BALLOONET, PITCH_LIMIT,
    action_scale((2, 3)), *REWARD_SHAPING,
    Argument("reward_angle_quadratic_weight", Real(0.0, math.inf), 0.0,
             "weight of the quadratic glide-angle cost (0: none)"),
    Argument("start_segment_range", Interval(0, MAX_PATH_SEGMENTS - 1, integer=True), None,
         "random start segment, indices <= ``len(path) - 1``", optional=True),
    Argument("start_lead_range", Interval(0.0, 1e5), None,
             "random start before the segment's switch, <= ``segment_duration``", "s",
             optional=True),
    EPISODE_DURATION, WIND_SPEED_RANGE,
    PARAMS,
    *realism_arguments(GLIDE_CHANNELS, GLIDE_INPUTS,
                       "the airship parameters (Realistic plant, below)", "SI, rad",
                       "input units"),
), default_texts={"path": "(20, -20, 30, -30)", "params": "None"})

GLIDE_REALISTIC = {
    "sensor_noise": (math.radians(0.2), math.radians(0.1), 0.05, 0.05, 0.2, math.radians(1.0),
                     0.001, 0.005, 0.5, 0.05, 0.001, 0.005, 2.0, 1.0),
    "sensor_bias": (math.radians(0.3), math.radians(0.1), 0.0, 0.0, 0.1, math.radians(0.5),
                    0.0, 0.0, 1.0, 0.0, 0.0, 0.0, 1.0, 1.0),
    "sensor_delay": 0.25,
    "actuator_time_constant": (0.3, 0.3, 1.0),
    "actuator_rate_limit": (20.0, 20.0, 100.0),
    "model_error": 0.1,
}
"""The realistic glide plant in the default ``"acceleration"`` mode (sources in the glide
manual's Realistic plant note): GNSS position 2 m horizontal, 1 m vertical (barometric
altitude) with 1 m biases, GNSS velocity 0.05 m/s, AHRS pitch 0.2 deg (0.3 deg alignment
bias), MEMS gyro 0.1 deg/s (0.1 deg/s bias), an ultrasonic anemometer's airspeed 0.2 m/s
(0.1 m/s bias) and flow angle 1 deg (0.5 deg mounting bias), ballast encoders 1 mm (rates by
differencing 5 mm/s), balloonet mass 0.5 kg (1 kg bias) and flow 0.05 kg/s; one control
period (0.25 s) of sensor latency; ballast drive and balloonet blower lags of 0.3 s and 1 s,
jerk limits of 20 m/s^3 and 100 kg/s^3; +-10 % on the airship parameters
(:mod:`~airship_gym.airship.uncertain_parameters`)."""
GLIDE_REALISTIC_FORCE = {**GLIDE_REALISTIC, "action_mode": "force",
                         "actuator_rate_limit": (2000.0, 2000.0, 20.0)}
""":data:`GLIDE_REALISTIC` in ``"force"`` mode: the rate limits of the ballast force
(2000 N/s) and of the balloonet rate (20 kg/s^2)."""

SIXDOF_CHANNELS = (
    "b1", "b2", "b3", "phi", "theta", "psi", "u_a", "v_a", "w_a", "u", "v", "w", "p", "q",
    "r", "r_y1", "r_y2", "r_y3", "rdot_y1", "rdot_y2", "rdot_y3", "m_q", "mdot_q",
)
"""The 6-DOF env's measured channels (``sensor_noise`` order, ``info["measured_state"]``):
GNSS position b [m], AHRS attitude (roll, pitch, heading) [rad], air-relative body velocity
V_a = V - R^T W (3-axis air-data probe) [m/s], body velocity V (GNSS velocity in body axes)
[m/s], gyro rates Omega [rad/s], ballast position r_y [m] and velocity [m/s], balloonet mass
m_q [kg] and rate [kg/s]. Attitude is measured as Euler angles (an AHRS's outputs): noise and
bias perturb the angles, so the measured attitude is always a rotation."""
SIXDOF_INPUTS = ("U_y1", "U_y2", "U_y3", "U_b", "delta_e", "delta_r", "u_p1")
"""The 6-DOF env's actuated inputs (``actuator_time_constant`` order), the physical inputs
of the action table: ballast accelerations [m/s^2], balloonet acceleration [kg/s^2],
elevator and rudder deflections (per surface) [rad], thrust [N]. An input the action layout
lacks (U_y3 with ``ballast_axes=2``, u_p1 without ``thrust``) ignores its entries."""

MAX_SIXDOF_ACTIONS = 7
"""The longest 6-DOF action: three ballast axes, balloonet, elevator, rudder, thrust."""

SIXDOF_ARGUMENTS = ArgumentTable((
    PATH,
    Argument("headings_deg", Vector((1, MAX_PATH_SEGMENTS), Real(-360.0, 360.0)),
         PAPER_HEADINGS_DEG, "heading psi of each segment, one per ``path`` entry", "deg",
             per_env=True),
    *TIMING, *WIND,
    Argument("wind_heading_deg", Real(-360.0, 360.0), 0.0, "wind heading", "deg",
             per_env=True),
    *GUSTS, *STEPPING,
    Argument("ballast_axes", Choice((2, 3), type_name="int"), 2,
         "ballast on a 2-D (x, y) or 3-D track"),
    Argument("thrust", Flag(), False, "a thrust input (last action)"),
    *ACCELERATIONS,
    Argument("max_elevator_deg", Real(0.0, 45.0, **OPEN), 20.0, "elevator at ``a = +-1``", "deg"),
    Argument("max_rudder_deg", Real(0.0, 45.0, **OPEN), 20.0, "rudder at ``a = +-1``", "deg"),
    Argument("max_thrust", Real(0.0, 1e4, **OPEN), 50.0, "thrust at ``a = +1``", "N"),
    travel("ballast_travel", 10.0, 3.0, "ballast travel |r_y1|"),
    travel("ballast_lateral_travel", 3.0, 1.0, "ballast lateral travel |r_y2|"),
    travel("ballast_vertical_travel", 3.0, 0.5, "ballast vertical travel |r_y3|"),
    BALLOONET, PITCH_LIMIT,
    Argument("max_abs_roll_deg", Real(0.0, 90.0, **OPEN), 45.0, "loss limit on the roll", "deg"),
    action_scale((5, MAX_SIXDOF_ACTIONS)), *REWARD_SHAPING, EPISODE_DURATION, WIND_SPEED_RANGE,
    Argument("wind_angle_range_deg", Interval(-360.0, 360.0), None,
             "wind angle below the horizontal drawn each reset", "deg", optional=True),
    Argument("wind_heading_range_deg", Interval(-360.0, 360.0), None,
             "wind heading drawn each reset", "deg", optional=True),
    PARAMS,
    *realism_arguments(SIXDOF_CHANNELS, SIXDOF_INPUTS,
                       "the uncertain parameter groups (" + ", ".join(UNCERTAIN_NAMES) + ")",
                       "SI (4)", "SI"),
), default_texts={"path": "(20, -20, 30, -30)", "headings_deg": "(0, 30, 60, 90)",
                  "params": "None"})

_DEG = math.pi / 180.0
SIXDOF_REALISTIC = {
    "sensor_noise": (0.5, 0.5, 1.0, 0.2 * _DEG, 0.2 * _DEG, 0.5 * _DEG, 0.2, 0.2, 0.2,
                     0.08, 0.08, 0.08, 0.01 * _DEG, 0.01 * _DEG, 0.01 * _DEG,
                     0.001, 0.001, 0.001, 0.005, 0.005, 0.005, 0.5, 0.2),
    "sensor_bias": (1.0, 1.0, 2.0, 0.3 * _DEG, 0.3 * _DEG, 1.0 * _DEG, 0.1, 0.1, 0.1,
                    0.0, 0.0, 0.0, 0.05 * _DEG, 0.05 * _DEG, 0.05 * _DEG,
                    0.005, 0.005, 0.005, 0.0, 0.0, 0.0, 2.0, 0.0),
    "sensor_delay": 0.25,
    "actuator_time_constant": (0.2, 0.2, 0.2, 0.3, 0.08, 0.08, 0.2),
    "actuator_rate_limit": (20.0, 20.0, 20.0, 100.0, 60.0 * _DEG, 60.0 * _DEG, 100.0),
    "actuator_delay": 0.0,
    "model_error": 0.1,
}
"""The realistic 6-DOF plant of a 500 m^3 airship at the default ``dt = 0.25 s`` (its delays
are multiples of it; sources in the env manual, note (4)): GNSS position (0.5 m noise, 1 m
horizontal / 2 m vertical bias per episode) and velocity (0.08 m/s in body axes), an AHRS
(roll and pitch 0.2 deg noise and 0.3 deg bias, heading 0.5 deg and 1 deg; gyro 0.01 deg/s
noise, 0.05 deg/s bias), a 3-axis air-data probe (0.2 m/s noise, 0.1 m/s bias per axis),
ballast encoders (1 mm, 5 mm bias; 5 mm/s) and the balloonet mass from its pressure and
volume (0.5 kg noise, 2 kg bias; 0.2 kg/s), measured one control period late; ballast drives
(0.2 s lag, 20 m/s^3), the balloonet blower (0.3 s, 100 kg/s^3), tail-surface servos (0.08 s,
60 deg/s), the thrust motor (0.2 s, 100 N/s); +-10 % model error."""
