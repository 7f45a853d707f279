"""Airship 3-D path following on the full 6-DOF model (Liu, Wu & Hu 2010, sections 2-4).

A thin Gymnasium layer over the task of :mod:`airship_gym.tasks.sixdof` (every rule of the
episode, compiled once: the RK4 of the feedback-transformed 6-DOF model,
:mod:`airship_gym.airship.sixdof_rates`, eqs 24-30, the observation, reward, termination and
info): this module holds the arguments and their validation, the equilibrium design
(:mod:`airship_gym.airship.equilibrium`, eqs 39-49) of the 3-D glide path
(:mod:`airship_gym.airship.path_3d`), the 3-D wind (:class:`airship_gym.wind.WindModel3D`), the
spaces, the episode bookkeeping and the rendering. Conventions follow the glide env
(:mod:`airship_gym.envs.airship_glide`) wherever both apply.
"""

from __future__ import annotations

import math
from collections.abc import Sequence
from dataclasses import replace
from typing import Any, ClassVar

import numpy as np
from gymnasium import spaces

from airship_gym import metrics
from airship_gym.airship import sixdof as sd
from airship_gym.airship.parameters import AirshipParameters
from airship_gym.airship.path_3d import Path3D, build_path_3d
from airship_gym.airship.sixdof_rates import sixdof_constants
from airship_gym.airship.uncertain_parameters import UNCERTAIN, perturbed
from airship_gym.arguments import ArgumentTable
from airship_gym.envs.airship_common import (
    AirshipPathEnv,
    check_action_scale,
    check_episode_length,
    check_segments_fit,
    check_timing_arguments,
    episode_end,
    observation_box,
    wind_arguments,
)
from airship_gym.envs.step_info import StepInfo
from airship_gym.realism.plant import RealisticPlant
from airship_gym.render import declare_constructor
from airship_gym.render.airship import SixdofScene
from airship_gym.tasks import sixdof as task
from airship_gym.tasks.airship_arguments import SIXDOF_ARGUMENTS
from airship_gym.tasks.sixdof import (  # noqa: F401  (the observation scales, for baselines)
    ANGLE_SCALE,
    BALLAST_RATE_SCALE,
    BALLOONET_RATE_SCALE,
    OBS_DIM,
    PATH_SCALE,
    RATE_SCALE,
)
from airship_gym.validation import (
    check_action,
    check_seed,
)
from airship_gym.wind import WindModel3D

WIND_RANGES = (("speed", ""), ("angle", "_deg"), ("heading", "_deg"))
"""The mean wind's per-episode draws: ``wind_{name}_range{unit}`` sets ``{name}{unit}``."""


class Airship6DOFEnv(AirshipPathEnv):
    """Airship following a 3-D path of glide segments with heading changes, in 3-D wind.

    ## Description

    The 6-DOF airship of Liu, Wu & Hu (2010) (eq 23 in its feedback-transformed form, eqs
    24-30: Table 1 parameters, ballast on a 2-D or 3-D track, balloonet, elevators, rudders,
    thrust off) follows a path of steady glide segments, by default section 4's schedule
    xi = 20, -20, 30, -30 deg at airspeed 2 m/s on headings 0, 30, 60, 90 deg (a +30 deg turn
    at every switch). Segment i's target is the equilibrium glide of section 3.3 (Table 2:
    pitch, body velocity, ballast r_y1e, balloonet mass m_qe) yawed to psi_i; the desired
    inertial path is the polyline of those glides (plus the mean wind), see
    :mod:`airship_gym.airship.path_3d`. The airship starts at the first segment's
    equilibrium; the glide itself needs only the ballast and the balloonet (the paper's
    point), turning needs the rudder (or lateral ballast). Ballast and balloonet inputs are
    accelerations (U_y = r_y'', U_b = m_q'', eqs 28-29); the state is integrated by
    classical RK4 (``substeps`` per control period ``dt``, inputs held) and R is projected
    back onto SO(3) after each period.

    Wind (:class:`airship_gym.wind.WindModel3D`): ``wind_speed`` toward ``wind_angle_deg``
    below the horizontal in the vertical plane of azimuth ``wind_heading_deg``, plus seeded
    3-axis gusts. Targets are air-relative (section 4.1's design, as in the glide env).
    Frames: inertial b1 north, b2 east, b3 down; body e1 forward, e2 starboard, e3 down; RPY
    (phi, theta, psi) z-y-x; xi = air-relative flight-path angle (climbing > 0).

    ## Action Space

    ``Box(-1, 1, (k,), float32)``: entry j commands ``a_j * action_scale[j]`` (by default
    the bound: the map is linear onto the bounds), saturated at the bound, in this order:

    | entry            | physical input                               | bound                    |
    |------------------|----------------------------------------------|--------------------------|
    | U_y1, U_y2 [, U_y3] | ballast acceleration r_y'' [m/s^2] (1)    | max_ballast_acceleration |
    | U_b              | balloonet mass acceleration m_q'' [kg/s^2]   | max_balloonet_acceleration |
    | delta_e          | elevator deflection, both surfaces [rad] (2) | max_elevator_deg         |
    | delta_r          | rudder deflection, both surfaces [rad] (2)   | max_rudder_deg           |
    | [u_p1]           | forward thrust at params.r_p [N] (3)         | max_thrust               |

    k = 5 by default, +1 with ``ballast_axes=3``, +1 with ``thrust=True``. (1) with
    ``ballast_axes=2`` U_y3 = 0 and r_y3 stays at params.r_y3; (2) section 2.2's inputs are
    u_dea = 2 delta_e, u_ded = 0, u_dra = 2 delta_r, u_drd = 0 (the surfaces of a pair move
    together); with Table 1's placeholder derivatives positive delta_e pitches nose-down and
    positive delta_r yaws nose-left; (3) only with ``thrust=True``.
    :meth:`action_to_control` / :meth:`control_to_action` implement the map; actions outside
    [-1, 1] are clipped (the effort term uses the clipped action); NaN/inf raises ValueError.
    ``action_scale`` (one entry per action entry, in its units) is a learning argument, as in
    the glide env: the default bounds let uniform random actions drive the ballast out of its
    travel in about 7 control steps, scales of (0.2, 0.05) m/s^2, 2 kg/s^2 and 20, 10 deg
    keep them flying about 14 times as long (``tests/test_sixdof_env.py``); a learned policy
    is scored with the scales it was trained with (the registry's ``policy_interface``, with
    ``dt`` and ``substeps``).

    ## Observation Space

    ``Box((30,), float32)``. ``V`` = the ``airspeed`` argument; ``m_mid``, ``m_half`` = centre
    and half-width of ``balloonet_mass_range``; "target" = the current segment's.

    | index | observation                                          | unit   | min  | max |
    |-------|------------------------------------------------------|--------|------|-----|
    | 0     | roll phi / 0.5                                       | rad    |  -B  |  B  |
    | 1     | pitch theta / 0.5                                    | rad    |  -B  |  B  |
    | 2     | heading error wrap(psi - psi_e) / 0.5                | rad    |  -B  |  B  |
    | 3-5   | body velocity u, v, w (ground-relative) / V          | m/s    |  -B  |  B  |
    | 6-8   | body rates p, q, r / 0.1                             | rad/s  |  -B  |  B  |
    | 9     | airspeed V_a / V                                     | m/s    |  -B  |  B  |
    | 10    | air-relative flight-path angle xi / 0.5              | rad    |  -B  |  B  |
    | 11    | sideslip beta / 0.5                                  | rad    |  -B  |  B  |
    | 12    | ballast r_y1 / ballast_travel                        | m      |  -B  |  B  |
    | 13    | ballast r_y2 / ballast_lateral_travel                | m      |  -B  |  B  |
    | 14    | (r_y3 - params.r_y3) / ballast_vertical_travel       | m      |  -B  |  B  |
    | 15-17 | ballast velocity r_y' / 0.5                          | m/s    |  -B  |  B  |
    | 18    | balloonet mass (m_q - m_mid) / m_half                | kg     |  -B  |  B  |
    | 19    | balloonet rate m_q' / 10                             | kg/s   |  -B  |  B  |
    | 20    | target glide angle xi_e / 0.5                        | rad    |  -B  |  B  |
    | 21    | target airspeed / V                                  | m/s    | 0    |  B  |
    | 22    | next segment's glide angle / 0.5 (= 20 on the last)  | rad    |  -B  |  B  |
    | 23    | next segment's airspeed / V                          | m/s    | 0    |  B  |
    | 24    | next heading change wrap(psi_next - psi_e) / 0.5     | rad    |  -B  |  B  |
    | 25    | time to the next switch / segment_duration           | s      | 0    | 1   |
    | 26    | (r_y1 - r_y1e) / ballast_travel                      | m      |  -B  |  B  |
    | 27    | (m_q - m_qe) / m_half                                | kg     |  -B  |  B  |
    | 28    | lateral path deviation / 20 (+ starboard of path)    | m      |  -B  |  B  |
    | 29    | vertical path deviation / 20 (+ above the path)      | m      |  -B  |  B  |

    Entries are clipped to [-100, 100] (shown as -B/B). Indices 0, 1, 3, 5, 7, 9, 10, 12, 15,
    18-23, 25-27 are the glide env's (20-dim) observation quantities with the same scales.

    ## Rewards

    :func:`airship_gym.metrics.sixdof_step_reward`: per step ``-dt * (min(|e_xi|/10 deg, 1) +
    min(|e_V|/0.2 m/s, 1) + min(d/20 m, 1) + min(|e_psi|/20 deg, 1) + 0.01 ||a||^2)`` with
    the glide-angle, airspeed and heading errors against the segment in force and d the 3-D
    distance to the desired path. On termination
    :func:`airship_gym.metrics.sixdof_termination_penalty` charges the worst per-second cost
    for the time left, so ending early never pays. The glide env's learning terms, off by
    default: exponential kernels ``+dt (exp(-|e_xi| / reward_angle_tolerance_deg) +
    exp(-|e_V| / reward_speed_tolerance))`` and the trim cost ``-dt reward_trim_weight
    sixdof_trim_cost``: the ballast and balloonet distances to the segment's trim
    (observations 26-27, :func:`airship_gym.metrics.glide_trim_cost`) plus the heading error
    over 180 deg (:func:`airship_gym.metrics.sixdof_trim_cost`: the heading term above is
    flat beyond 20 deg, so a 30 deg turn has no signal without it; 3 ``reward_trim_weight``
    in the termination penalty).

    ## Starting State

    The first segment's equilibrium yawed to its heading, at b = 0, exactly (in wind: the
    air-relative trim, V = V_a + R^T W). ``reset`` is deterministic except for the gust
    history, drawn from the seed, and (training) the mean wind: ``wind_speed_range``,
    ``wind_angle_range_deg`` and ``wind_heading_range_deg`` draw its speed, angle and
    heading uniformly each reset, in that order and before the gust history, and the
    episode is then the one of the env built in that wind (its desired path and start;
    a vector env refuses them: ``domain_randomization`` draws per sub-env);
    ``options={"state": z}`` starts from ``z`` instead (26 numbers,
    :data:`airship_gym.airship.sixdof.TRANSFORMED_STATE_NAMES`).

    ## Episode End

    * Termination: |theta| > ``max_abs_theta_deg``; |phi| > ``max_abs_roll_deg``;
      |r_y1| > ``ballast_travel``; |r_y2| > ``ballast_lateral_travel``;
      |r_y3 - params.r_y3| > ``ballast_vertical_travel``; m_q outside
      ``balloonet_mass_range``; a diverged step (:mod:`airship_gym.divergence`: a rate,
      velocity, ballast offset, balloonet mass or rate, or distance to the desired path
      non-finite or beyond its bound, e.g. an RK4 step too long for the dynamics;
      ``info["diverged"] = True``, the last finite observation and ``info`` numbers are
      returned).
    * Truncation: at the end of the last segment (``len(path) * segment_duration``), or
      after ``episode_duration`` (rounded up to a control step) when it is shorter.

    Stepping after either raises ``RuntimeError`` (call ``reset``); the segment in force at
    step k is ``schedule.segment_index(k * dt)``, as in the glide env.

    ## Info

    The glide env's keys (``target_theta``, ``target_u``, ``target_w``: the segment's
    Table-2 trim in body axes, v = 0) plus ``target_heading_deg``, ``roll_deg``,
    ``pitch_deg``, ``heading_deg``, ``heading_error_deg``, ``sideslip_deg``, ``position``
    (b1, b2, b3), ``path_deviation`` (3-D distance), ``lateral_deviation``,
    ``vertical_deviation``, ``applied_control`` (the control the plant received, note (4);
    ``control`` without an actuator model), ``measured_state`` (the measured channels, note
    (4); the true ones without a sensor model); in the order of
    :data:`airship_gym.tasks.sixdof.INFO`, the row the compiled step writes.

    ## Arguments

    {arguments}

    Notes. ``path``: each glide angle feasible (eq 44) with its trim inside the ballast
    travel and balloonet range, as in the glide env. ``wind_angle_deg``,
    ``wind_heading_deg``: :mod:`airship_gym.wind` (155 deg with heading 0 is Table 3's wind,
    blowing backward and down along the first segment). ``ballast_axes = 3`` adds the U_y3
    action, ``thrust`` the u_p1 action; the elevator and rudder bounds hold per surface.

    ``render_mode`` (keyword; None, "rgb_array" or "human") and ``render_every`` (keyword;
    None or an int >= 1): ``"rgb_array"``: ``render()`` returns a 720 x 360 frame drawn in
    ~1 ms (:mod:`airship_gym.render.airship`: top view, profile, the hull at its pitch with
    the ballast and the balloonet); ``"human"``: a pygame window (the ``render`` extra),
    refused at construction where no display exists. A video keeps every
    ``render_every``-th step and plays 10x faster than flown (``metadata["render_speedup"]``):
    ``metadata["render_fps"]`` is ``10 / (render_every * dt)``, at most 50 (``None``: the
    smallest ``render_every`` within it that gives whole-centisecond frame delays,
    :mod:`airship_gym.render.timing`: 2 at ``dt = 0.25``, 20 frames/s).
    ``airship_gym.render.figure_frame(env)`` draws the same state as a matplotlib figure.

    (4) Realistic plant (:mod:`airship_gym.realism`; every argument off by default, the
    plant then is the ideal one bit for bit). The plant step is the control period ``dt``:
    delays and ``sensor_period`` are multiples of it, the actuators act once per step (their
    mean output over the step held in the RK4 substeps). Sensors: the policy's observation
    is built from the measured channels (``info["measured_state"]``,
    :data:`~airship_gym.tasks.airship_arguments.SIXDOF_CHANNELS`: GNSS position b [m], AHRS
    attitude as Euler angles (phi, theta, psi) [rad], the air-relative body velocity V_a of
    an air-data probe [m/s], the body velocity V [m/s], gyro rates [rad/s], ballast position
    [m] and velocity [m/s], balloonet mass [kg] and rate [kg/s]): the true channels of
    ``sensor_delay`` ago, sampled every ``sensor_period``, plus a bias drawn each reset
    (std ``sensor_bias``) and white noise (std ``sensor_noise``). Noise and bias perturb the
    Euler angles, so the measured attitude is always a rotation; roll, pitch, the heading
    error and the flight-path angle (V_a's direction through the measured attitude) use
    them, airspeed and sideslip the measured V_a, the path deviations the measured position,
    the schedule's entries the clock. Without a sensor model ``measured_state`` holds the
    true channels. Reward, termination, ``info["state"]``, every other info entry and every
    metric use the true state. Actuators: each physical input
    (:data:`~airship_gym.tasks.airship_arguments.SIXDOF_INPUTS`: U_y1, U_y2, U_y3, U_b,
    delta_e, delta_r, u_p1; the entries of inputs the action lacks are ignored) passes a
    transport delay (``actuator_delay``), a rate limit (``actuator_rate_limit``) and a
    first-order lag (``actuator_time_constant``) from the zero control of the start
    (``info["applied_control"]``: the input's mean over the step, in the action's layout).
    Model error: each reset draws one factor per parameter group of
    :data:`~airship_gym.airship.uncertain_parameters.UNCERTAIN` (:attr:`model_factors`, ``1
    + model_error U(-1, 1)``); the plant flies with :attr:`plant_params` (``perturbed(params,
    factors)``) while :attr:`params`, the schedule's trims and the start stay nominal: what a
    baseline reads. The ``*_range`` forms draw per episode. Draws come after the gust
    history, from the reset's generator (sensor noise from a generator seeded by it): the
    same seed gives the same episode, and without sensor noise the noise draws change
    nothing. :data:`~airship_gym.tasks.airship_arguments.SIXDOF_REALISTIC` is the realistic
    preset of a 500 m^3 airship at the default ``dt = 0.25 s``: a standalone multi-band GNSS
    receiver (u-blox ZED-F9P class: 1.5 m CEP horizontal, 0.05 m/s velocity; 0.5 m white
    noise and a 1 m horizontal, 2 m vertical bias per episode, the slowly varying part of
    the error over a flight; body velocity 0.08 m/s, the GNSS velocity rotated by the AHRS
    attitude at 2 m/s); an AHRS (Xsens MTi-630 / VectorNav VN-100 class: roll and pitch
    0.2-0.5 deg, magnetic heading 1-2 deg; 0.2 deg noise and 0.3 deg bias on roll and pitch,
    0.5 deg and 1 deg on heading); MEMS gyros (rate noise density ~0.007 deg/s/sqrt(Hz): 0.01
    deg/s at the 4 Hz sample rate; 0.05 deg/s bias per episode); a 3-axis ultrasonic
    anemometer or multi-hole probe on a boom (Gill WindMaster class: 0.01 m/s resolution,
    1.5 % RMS; at 2 m/s the hull's flow distortion dominates: 0.2 m/s noise, 0.1 m/s bias per
    axis); ballast track encoders (1 mm noise, 5 mm bias; speed by differencing 5 mm/s); the
    balloonet air mass from its pressure difference, temperature and volume (0.5 kg noise, 2
    kg bias; rate from the blower flow, 0.2 kg/s); a 50-100 ms GNSS and AHRS latency, which
    in the 4 Hz loop delivers the previous period's sample (``sensor_delay = dt``);
    tail-surface servos (0.08 s lag, 60 deg/s: loaded fins through linkages, slower than the
    0.1-0.2 s per 60 deg of unloaded servos), ballast drives (0.2 s lag, 20 m/s^3: the 5
    m/s^2 bound in 0.25 s), the balloonet blower (0.3 s, a small brushless blower's
    spin-up; 100 kg/s^3), the thrust motor (0.2 s, 100 N/s), the ~20 ms command latency
    inside a step (``actuator_delay = 0``);
    ``model_error = 0.1`` (+-10 % masses, added masses and inertias, aerodynamic
    coefficients and ballast mass, +-1 % buoyancy).

    Every argument is checked at construction against the table above (its declaration,
    :data:`airship_gym.tasks.airship_arguments.SIXDOF_ARGUMENTS`; the rules of
    :mod:`airship_gym.validation`): a wrong type raises ``TypeError``, a non-finite or
    out-of-range value ``ValueError``, each naming the field and its range; an unknown name
    raises ``TypeError``. Besides: ``transition_time <= segment_duration``,
    ``dt <= transition_time``, at most 1e6 steps of ``dt`` per episode, one entry of
    ``headings_deg`` per segment of ``path``. Every segment's trim must lie inside the
    envelope (ballast travel, balloonet range, ``|theta_e| < max_abs_theta_deg``): an
    episode never starts outside it. ``reset`` refuses option keys other than ``state`` and
    a state with an entry beyond 1e6; ``step`` takes an action of shape ``(k,)`` only
    (``(1, k)`` raises).

    Gusts change only the body velocity of the start (V = V_a + R^T W), never its
    feasibility: ``reset`` never raises for a valid configuration.

    ## Vectorized environment

    ``gym.make_vec("airship_gym/Airship6DOF-v0", num_envs=256,
    vectorization_mode="vector_entry_point", domain_randomization={"wind_speed": (0.0, 0.8)})``
    steps all envs in one compiled pass over the same task step
    (:class:`~airship_gym.envs.airship_6dof_vector.Airship6DOFVectorEnv`: per-env path,
    headings, airspeed and wind, domain randomization, ``num_threads``; each row bit for bit
    the single env's); ``vectorization_mode="sync"`` / ``"async"`` also work (the env
    pickles).

    ## Version History

    * v0: initial version.
    """


    ARGUMENTS: ClassVar[ArgumentTable] = SIXDOF_ARGUMENTS

    def __init__(self, *, render_mode: str | None = None, render_every: int | None = None,
                 **arguments: Any) -> None:
        """See the Arguments table (:data:`~airship_gym.tasks.airship_arguments.
        SIXDOF_ARGUMENTS`)."""
        super().__init__()
        a = SIXDOF_ARGUMENTS.parse(arguments, type(self).__name__)
        self.params: AirshipParameters = a["params"]
        (self.airspeed, self.segment_duration, self.transition_time, self.dt,
         self.substeps) = check_timing_arguments(a)
        self.ballast_axes, self.thrust = a["ballast_axes"], a["thrust"]
        for name in ("ballast_travel", "ballast_lateral_travel", "ballast_vertical_travel",
                     "balloonet_mass_range", "max_abs_theta_deg", "max_abs_roll_deg"):
            setattr(self, name, a[name])
        bounds = [a["max_ballast_acceleration"]] * self.ballast_axes + [
            a["max_balloonet_acceleration"], math.radians(a["max_elevator_deg"]),
            math.radians(a["max_rudder_deg"])]
        if self.thrust:
            bounds.append(a["max_thrust"])
        self.control_bounds = tuple(bounds)
        self.action_scales = check_action_scale(a["action_scale"], self.control_bounds)
        self.reward_tolerances = (a["reward_angle_tolerance_deg"], a["reward_speed_tolerance"],
                                  a["reward_trim_weight"])
        self.path, self._headings_argument = a["path"], a["headings_deg"]
        if len(self._headings_argument) != len(self.path):
            raise ValueError(f"headings_deg must have {len(self.path)} entries (one per "
                             f"segment of path), got {len(self._headings_argument)}")
        self.wind_ranges = {name + unit: a[f"wind_{name}_range{unit}"]
                            for name, unit in WIND_RANGES
                            if a[f"wind_{name}_range{unit}"] is not None}
        """The mean wind's parts drawn each reset (``speed``, ``angle_deg``, ``heading_deg``
        of :class:`~airship_gym.wind.WindModel3D`: uniform in the given ranges)."""
        self._fly_in(WindModel3D(heading_deg=a["wind_heading_deg"], **wind_arguments(a)))
        check_segments_fit(self.schedule.segments, self.ballast_travel, self.balloonet_mass_range,
                           self.max_abs_theta_deg)
        check_episode_length(self.schedule.duration, self.dt)
        self._setup_rendering(render_mode, render_every, SixdofScene, "airship_gym Airship6DOF")

        self.state_names = sd.TRANSFORMED_STATE_NAMES
        self.action_space = spaces.Box(-1.0, 1.0, shape=(len(bounds),), dtype=np.float32)
        self.observation_space = observation_box(OBS_DIM, (21, 23, 25), 25)

        self._episode_duration = a["episode_duration"]
        self._setup_task()
        self.plant = RealisticPlant.from_arguments(a, self.dt, task.N_CHANNELS, task.N_INPUTS,
                                                   len(UNCERTAIN))
        """The realistic plant (sensors, actuators, model error; off by default; note (4))."""
        self._plant_row, self.model_factors = self.plant.nominal()
        self._plant_state = self.plant.start(self._plant_row, _NO_CHANNELS, _TRIM_INPUTS)
        self._noise_rng: np.random.Generator | None = None
        self.plant_params: AirshipParameters = self.params
        """The parameters the episode's plant flies with (:attr:`params` perturbed by the
        model error's :attr:`model_factors`); :attr:`params` stays nominal."""
        self._plant_constants = task.NO_CONSTANTS
        self._plant_active = self.plant.active

    def _fly_in(self, wind: WindModel3D) -> None:
        """Fly the next episodes in ``wind``: the desired path (the glides plus its mean
        wind) and, once the task is set up, the task's tables and start
        (:meth:`_setup_task`)."""
        self.wind = wind
        self.schedule: Path3D = build_path_3d(
            self.path, self._headings_argument, self.airspeed, self.segment_duration,
            self.transition_time, self.params, wind_velocity=wind.mean,
        )
        self.headings_deg = tuple(math.degrees(h) for h in self.schedule.headings)
        if hasattr(self, "task"):
            self._setup_task()

    def _draw_wind(self) -> None:
        """This episode's mean wind: each part of :attr:`wind_ranges` drawn from the reset's
        generator (speed, angle, heading: their order)."""
        drawn = {name: float(self.np_random.uniform(*self.wind_ranges[name]))
                 for name in ("speed", "angle_deg", "heading_deg") if name in self.wind_ranges}
        self._fly_in(replace(self.wind, **drawn))

    def _setup_task(self) -> None:
        """The task's record and tables, the start design and the episode bookkeeping, from
        the validated arguments and the wind flown in."""
        self._n_steps, self._duration = episode_end(self.schedule.duration, self.dt,
                                                    self._episode_duration)
        k, (lo, hi) = len(self.control_bounds), self.balloonet_mass_range
        self._consts = sixdof_constants(self.params)
        self._gusty = self.wind.has_gusts
        self._mean_wind = (*self.wind.mean, 0.0, 0.0, 0.0)
        # the RK4 stage winds (1, substeps, 3, 6): the mean wind, or gusts drawn each step
        self._stage_winds = np.zeros((1, self.substeps, 3, task.WIND_SIZE))
        self._stage_winds[...] = self._mean_wind
        self.task = task.SixdofTask(
            self.segment_duration, self.ballast_axes, self.thrust, self.ballast_travel,
            self.ballast_lateral_travel, self.ballast_vertical_travel, float(self.params.r_y3),
            lo, hi, 0.5 * (lo + hi), 0.5 * (hi - lo), self.max_abs_theta_deg,
            self.max_abs_roll_deg, self.dt, self.substeps, k,
            (*self.control_bounds, *(0.0,) * (task.MAX_ACTION_DIM - k)),
            (*self.action_scales, *(0.0,) * (task.MAX_ACTION_DIM - k)), self.reward_tolerances,
        )
        # plain tuples for the compiled calls (numba types them in C, a NamedTuple in Python);
        # Table 1's constants are the compiled step's own (None)
        self._task_fields = tuple(self.task)
        self._consts_fields = (None if self._consts == task.TABLE1_CONSTANTS
                               else tuple(self._consts))
        self._tables = task.task_tables([self])[0]
        self._action_dim, self._action_padding = k, (0.0,) * (task.MAX_ACTION_DIM - k)
        self._read_info = task.INFO.reader({"control": k, "applied_control": k}, into=StepInfo)
        # the start: the first segment's trim, designed once; in the mean wind, the state
        self._start_design = task.start_design(self.schedule.segments[0],
                                               self.schedule.headings[0], self.params)
        self._mean_wind_start = task.start_state(self._start_design, self._mean_wind)
        self._state: tuple[float, ...] = ()
        self._wind_memo: dict[float, tuple[float, ...]] = {}
        self._step_count = 0
        self._last_obs = np.zeros(OBS_DIM, dtype=np.float32)
        self._flown: list[tuple[float, float, float]] = []

    # ------------------------------------------------------------------ public helpers
    @property
    def state(self) -> np.ndarray:
        """Transformed 6-DOF state (26,), layout :attr:`state_names`."""
        return np.array(self._state)

    def model_inputs(self, control: Sequence[float]) -> tuple[float, ...]:
        """Physical control -> the 11 inputs of ``transformed_sixdof_rhs`` (action table)."""
        return task.python_model_inputs(control, self.task)

    def wind_sample(self, t: float) -> tuple[float, ...]:
        """Inertial wind ``(W1, W2, W3, dW1, dW2, dW3)`` at time ``t``."""
        if not self._gusty:
            return self._mean_wind
        memo = self._wind_memo  # the gust is a fixed function of t: RK4 stages repeat times
        if t not in memo:
            if len(memo) > 8:
                memo.clear()
            memo[t] = tuple(self.wind.inertial(t).tolist())
        return memo[t]

    # ------------------------------------------------------------------ gym API
    def reset(
        self, *, seed: int | None = None, options: dict[str, Any] | None = None
    ) -> tuple[np.ndarray, dict[str, Any]]:
        super().reset(seed=check_seed("seed", seed))
        if self.wind_ranges:
            self._draw_wind()
        self._wind_memo.clear()
        if self._gusty:  # without gusts the wind draws nothing and needs no reset
            self.wind.reset(self.np_random)
        z = self._state_option(options)
        if z is not None:
            self._state = tuple(float(v) for v in z)
        elif self._gusty:  # the trim's body velocity in the gust at the start
            self._state = task.start_state(self._start_design, self.wind_sample(0.0))
        else:
            self._state = self._mean_wind_start
        if self._plant_active:  # after every draw above: their streams stay as is
            self._start_plant()
        self._start_episode()
        self._flown = [tuple(self._state[9:12])]
        if not self._plant_active:
            obs, info = self._observe(self._state)
            self._last_obs = obs
            return obs, info
        obs = np.empty(OBS_DIM, dtype=np.float32)
        row = np.empty(task.INFO_SIZE)
        task.single_start(self._state, 0, self._task_fields, self._tables,
                          self.wind_sample(0.0), obs, row, self._plant_row, self._plant_state,
                          self._noise())
        self._last_obs = obs
        return obs, self._read_info(row)

    def step(self, action: np.ndarray) -> tuple[np.ndarray, float, bool, bool, dict[str, Any]]:
        """One control period (:func:`airship_gym.tasks.sixdof.single_step`)."""
        self._check_can_step()
        a = check_action(action, self._action_dim)  # clipped in the step
        if self._gusty:
            self._draw_stage_winds(self._step_count * self.dt)
        step = self._step_count + 1
        state = self._state if type(self._state) is tuple else tuple(self._state)
        obs = np.empty(OBS_DIM, dtype=np.float32)
        row = np.empty(task.INFO_SIZE)
        if self._plant_active:
            reward, terminated, truncated, finite = task.single_step_plant(
                state, a + self._action_padding, step, self._task_fields, self._consts_fields,
                self._tables, self._stage_winds, self.wind_sample(step * self.dt),
                self._n_steps, self._duration, obs, row, self._plant_row, self._plant_state,
                self._noise(), self._plant_constants)
        else:
            reward, terminated, truncated, finite = task.single_step(
                state, a + self._action_padding, step, self._task_fields, self._consts_fields,
                self._tables, self._stage_winds, self.wind_sample(step * self.dt),
                self._n_steps, self._duration, obs, row)
        self._step_count = step
        info = self._read_info(row)
        reward = float(reward)  # (numpy scalars uncompiled)
        if not finite:
            self._episode_over = True
            return self._last_obs.copy(), reward, True, False, info
        self._state = tuple(info["state"].tolist())
        self._flown.append(info["position"])
        self._last_obs = obs
        terminated, truncated = bool(terminated), bool(truncated)
        self._end_if_done(terminated, truncated)
        return obs, reward, terminated, truncated, info

    # ------------------------------------------------------------------ internals
    def _start_plant(self) -> None:
        """The episode's realistic plant: its draws (:meth:`RealisticPlant.draw`, from the
        reset's generator), the plant's parameters and constants of the model error, fresh
        rings and, with sensor noise, the noise generator (seeded from the reset's
        generator)."""
        self._plant_row, self.model_factors = self.plant.draw(self.np_random)
        self._plant_state = self.plant.start(self._plant_row, _NO_CHANNELS, _TRIM_INPUTS)
        if self.plant.model_errors:
            self.plant_params = perturbed(self.params, self.model_factors)
            self._plant_constants = task.constants_row(sixdof_constants(self.plant_params))
        if self.plant.noisy:
            self._noise_rng = np.random.default_rng(int(self.np_random.integers(2**63)))

    def _noise(self) -> np.ndarray:
        """Standard normals for one measurement (none without sensor noise)."""
        if self._noise_rng is None:
            return task.NO_NOISE
        return self._noise_rng.standard_normal(task.N_CHANNELS)

    def trim_state(self, wind: Sequence[float] = (0.0,) * 6) -> np.ndarray:
        """Transformed state of the first segment's air-relative trim in inertial wind
        ``(W1, W2, W3, ...)``: the Table-2 equilibrium yawed to psi_0, V = V_a + R^T W
        (:func:`airship_gym.tasks.sixdof.start_state`)."""
        return np.array(task.start_state(self._start_design, wind))

    def _draw_stage_winds(self, t0: float) -> None:
        """A gusty wind's samples at the start, middle and end of each RK4 substep of the
        control period from ``t0``."""
        h = self.dt / self.substeps
        for j in range(self.substeps):
            tj = t0 + j * h
            for stage, t in enumerate((tj, tj + 0.5 * h, tj + h)):
                self._stage_winds[0, j, stage] = self.wind_sample(t)

    def _observe(self, s: Sequence[float]) -> tuple[np.ndarray, dict[str, Any]]:
        """Observation and info of state ``s`` at the current step, zero control
        (:func:`airship_gym.tasks.sixdof.single_observe`)."""
        obs = np.empty(OBS_DIM, dtype=np.float32)
        row = np.empty(task.INFO_SIZE)
        task.single_observe(tuple(s), self._step_count, self._task_fields, self._tables,
                            self.wind_sample(self._step_count * self.dt), obs, row)
        return obs, self._read_info(row)

    def _info(
        self, s: Sequence[float], control: tuple[float, ...], diverged: bool
    ) -> dict[str, Any]:
        """The info of state ``s`` at the current step with ``control`` and ``diverged``."""
        info = self._observe(s)[1]
        info["control"], info["diverged"] = control, diverged
        return info

    # ------------------------------------------------------------------ metrics
    def episode_metrics(
        self,
        infos: Sequence[dict[str, Any]],
        actions: np.ndarray,
        rewards: np.ndarray,
        window: tuple[float, float] | None = None,
    ) -> dict[str, Any]:
        """Shared 6-DOF metrics of one episode (:func:`metrics.summarize_sixdof_episode`)."""

        def col(key: str) -> np.ndarray:
            return np.array([i[key] for i in infos], dtype=float)

        return metrics.summarize_sixdof_episode(
            times=col("time"), glide_angle_error_deg=col("glide_angle_error_deg"),
            glide_angle_deg=col("glide_angle_deg"), airspeed=col("airspeed"),
            path_distance=col("path_deviation"), lateral_deviation=col("lateral_deviation"),
            vertical_deviation=col("vertical_deviation"),
            heading_error_deg=col("heading_error_deg"), heading_deg=col("heading_deg"),
            roll_deg=col("roll_deg"),
            actions=np.asarray(actions), rewards=np.asarray(rewards),
            diverged=any(i["diverged"] for i in infos),
            **self._segment_targets(),
            segment_headings_deg=self.headings_deg,
            window=window,
        )


_NO_CHANNELS = np.zeros(task.N_CHANNELS)  # (the compiled start fills the sensor ring)
_TRIM_INPUTS = np.zeros(task.N_INPUTS)  # zero control: the actuators' start

declare_constructor(Airship6DOFEnv, SIXDOF_ARGUMENTS)
