"""The PVTOL tracking env's arguments (Zhu & Chen 2019), declared once.

:data:`ARGUMENTS` is the single source of the constructor's checks, the manual's Arguments
table (:class:`~airship_gym.envs.pvtol_track.PVTOLTrackEnv`) and the values the task record
(:class:`~airship_gym.tasks.pvtol.PVTOLTask`) is built from; the vector env's per-env
options are its entries marked ``per_env``.
"""

from __future__ import annotations

import math

from airship_gym.arguments import (
    Argument,
    ArgumentTable,
    Choice,
    Flag,
    Integer,
    Interval,
    Real,
    Vector,
)
from airship_gym.pvtol.references import REFERENCES
from airship_gym.realism.arguments import realism_arguments
from airship_gym.tasks.pvtol import DIVERGENCE_LIMIT
from airship_gym.validation import MAX_SUBSTEPS

PAPER_INITIAL_STATE = (1.5, 0.0, -0.5, 0.2, 0.28, 0.0)
"""x(0) of the paper's simulations (sec 3)."""
STATE_NAMES = ("y", "y'", "z", "z'", "phi", "phi'")
STATE_BOUND = DIVERGENCE_LIMIT
"""Bound on |x_i| of a start state (``initial_state`` plus the worst ``initial_state_noise``,
or ``options["initial_state"]``): a start is not diverged already (1e6, normalized units)."""
MAX_PREVIEW_STEPS = 100
INPUT_NAMES = ("u1", "u2")
MODEL_PARAMETERS = ("epsilon", "u1 gain", "u2 gain")
"""What ``model_error`` draws each episode, in the order of the factors: the plant's eps
and the effectiveness of the thrust and of the roll moment (the plant applies
``gain * u``)."""

ARGUMENTS = ArgumentTable((
    Argument("epsilon", Real(0.0, 10.0, open_low=True), 0.5,
             "coupling eps of eq (5)", per_env=True),
    Argument("epsilon_range", Interval(0.0, 10.0, open_low=True), None,
             "draw eps ~ U(low, high) each reset", optional=True),
    Argument("reference", Choice(tuple(REFERENCES)), "circle",
             '"circle" Sim 1, "maneuver" Sim 2'),
    Argument("radius", Real(0.0, 100.0, open_low=True), 1.0, "circle radius R", per_env=True),
    Argument("omega", Real(0.0, 10.0, open_low=True), 0.1, "circle rate", "rad/s", per_env=True),
    Argument("switch_time", Real(0.0, 1e6), 60.0, "maneuver switch instant", "s", per_env=True),
    Argument("radius2", Real(0.0, 100.0, open_low=True), 1.2,
             "radius after the switch", per_env=True),
    Argument("omega2", Real(0.0, 10.0, open_low=True), 0.2,
             "rate after the switch", "rad/s", per_env=True),
    Argument("continuous_phase", Flag(), False, "2nd circle starts at the 1st's phase"),
    Argument("initial_state", Vector(6, Real(-STATE_BOUND, STATE_BOUND)), PAPER_INITIAL_STATE,
             "(y, y', z, z', phi, phi')", per_env=True),
    Argument("initial_state_noise", Vector(6, Real(0.0, STATE_BOUND)), None,
             "uniform half-widths per component", optional=True, per_env=True),
    Argument("dt", Real(0.0, 1.0, open_low=True), 0.01, "plant (integration) step", "s"),
    Argument("substeps", Integer(1, MAX_SUBSTEPS), 1, "RK4 steps per plant step"),
    Argument("control_period", Real(0.0, 10.0, open_low=True), None,
             "action hold, a multiple of ``dt`` (None: ``dt``)", "s", optional=True),
    Argument("episode_duration", Real(0.0, 1e6, open_low=True), 120.0,
             "a multiple of ``control_period``", "s"),
    Argument("start_time_range", Interval(0.0, 1e6), None,
             "random episode start time (2)", "s", optional=True),
    Argument("preview_steps", Integer(0, MAX_PREVIEW_STEPS), 10,
             "future reference points observed"),
    Argument("preview_period", Real(0.0, 100.0, open_low=True), 0.2,
             "their spacing, a multiple of ``dt``", "s"),
    Argument("reward_tolerance", Real(0.0, 100.0), 0.05, "reward kernel width (0: none)"),
    Argument("u1_bounds", Interval(-100.0, 100.0, strict=True), (-1.0, 4.0),
             "thrust/weight range, contains 1"),
    Argument("u2_bounds", Interval(-100.0, 100.0, strict=True), (-10.0, 10.0),
             "roll acceleration range, contains 0", "rad/s^2"),
    Argument("action_scale", Vector(2, Real(0.0, 100.0, open_low=True)), None,
             "``u - trim`` at ``a = +-1``", optional=True),
    Argument("bounds_scale_range", Interval(0.0, 1.0, open_low=True), None,
             "random input bounds each reset (1)", optional=True),
    Argument("disturbance_constant", Vector(2, Real(-10.0, 10.0)), (0.0, 0.0),
             "constant (d_y, d_z)", "g", per_env=True),
    Argument("gust_intensity", Real(0.0, 10.0), 0.0,
             "stationary std of OU gusts", "g", per_env=True),
    Argument("gust_time_constant", Real(0.0, 1e4, open_low=True), 1.0,
             "gust correlation time", "s", per_env=True),
    Argument("max_position_error", Real(0.0, 1000.0, open_low=True), 5.0,
             "loss limit on ``||e||``"),
    Argument("max_abs_phi", Real(0.0, math.pi, open_low=True), math.pi / 2,
             "loss limit on ``|phi|``", "rad"),
    *realism_arguments(STATE_NAMES, INPUT_NAMES, "eps and the u1, u2 gains",
                       "normalized (3)", "u"),
), default_texts={"initial_state": "paper x(0)"})

G = 9.81
"""m/s^2: one normalized length unit of eq (5) is ``g * (1 s)^2`` (``y = -Y/g``)."""

REALISTIC = {
    "sensor_noise": (1e-3 / G, 1e-2 / G, 1e-3 / G, 1e-2 / G, 0.005, 0.002),
    "sensor_bias": (0.0, 0.0, 0.0, 0.0, 0.002, 0.005),
    "sensor_delay": 0.02,
    "actuator_time_constant": (0.03, 0.03),
    "actuator_rate_limit": (50.0, 1000.0),
    "actuator_delay": 0.01,
    "model_error": 0.1,
}
"""The realistic PVTOL plant (the ``realistic`` suite's values; sources in the manual, note
(3)): a motion-capture system at the 100 Hz control rate (position 1 mm, velocity by
differencing 1 cm/s, attitude 0.3 deg white noise, 20 ms latency), a MEMS rate gyro (0.1 deg/s
noise, 0.3 deg/s bias per flight, and a 0.1 deg attitude-alignment bias), electric rotors
(30 ms time constant, 10 ms command latency, thrust-to-weight rate 50 /s, roll-acceleration
rate 1000 rad/s^3) and +-10 % on eps and on the thrust and roll-moment effectiveness."""
