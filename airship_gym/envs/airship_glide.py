"""Airship glide-path following by ballast and balloonet only (Liu, Wu & Hu 2010, secs 3-4).

A thin Gymnasium layer over the task of :mod:`airship_gym.tasks.glide` (every rule of a
step, compiled once; the condition record and the info) and its episode starts
(:mod:`airship_gym.tasks.glide_start`): this module holds the checks of the arguments
beyond their table, the spaces, the episode bookkeeping and the rendering.
"""

from __future__ import annotations

import dataclasses
from collections.abc import Sequence
from typing import Any, ClassVar

import numpy as np
from gymnasium import spaces

from airship_gym import metrics
from airship_gym.airship.longitudinal import STATE_NAMES
from airship_gym.airship.transformed import TRANSFORMED_STATE_NAMES
from airship_gym.airship.uncertain_parameters import UNCERTAIN, perturbed
from airship_gym.arguments import ArgumentTable
from airship_gym.envs.airship_common import (
    AirshipPathEnv,
    check_episode_length,
    check_segments_fit,
    check_timing_arguments,
    checked_action,
    observation_box,
    wind_arguments,
)
from airship_gym.envs.step_info import StepInfo
from airship_gym.realism.plant import NO_NOISE, RealisticPlant
from airship_gym.render import declare_constructor
from airship_gym.render.airship import GlideScene
from airship_gym.tasks import glide as task
from airship_gym.tasks.airship_arguments import GLIDE_ARGUMENTS, GLIDE_CHANNELS, GLIDE_INPUTS
from airship_gym.tasks.glide_start import GlideStarts, with_ballast_mass
from airship_gym.validation import check_seed
from airship_gym.wind import WindModel, body_wind, draw_stage_winds

State = Sequence[float]
TRIM_INPUTS = (0.0,) * len(GLIDE_INPUTS)
"""The actuators' outputs before an episode: the trim inputs, zero in both action modes (at
an equilibrium the ballast and balloonet are at rest, and eq 34's ballast force vanishes)."""


def glide_angle_trajectory(
    infos: Sequence[dict[str, Any]],
) -> tuple[np.ndarray, np.ndarray, tuple[str, str], bool]:
    """The comparison plot of an episode (the glide and the 6-DOF env's records): the flown
    glide angle over its target, vs time."""
    t = np.array([i["time"] for i in infos], dtype=float)
    actual = np.stack([t, [i["glide_angle_deg"] for i in infos]], axis=1)
    ref = np.stack([t, [i["target_glide_angle_deg"] for i in infos]], axis=1)
    return actual, ref, ("t [s]", "glide angle [deg]"), False


class AirshipGlideEnv(AirshipPathEnv):
    """Airship following a glide-path schedule with ballast motion and balloonet mass only.

    ## Description

    The longitudinal airship of Liu, Wu & Hu (2010) (Table 1 parameters, no thrust, no
    control surfaces) glides along a schedule of steady segments, by default section 4's
    path xi = 20, -20, 30, -30 deg at airspeed 2 m/s. Each segment's target is the
    equilibrium glide of section 3.3 (eqs 42-49: pitch, body velocity, ballast position
    r_y1e, balloonet mass m_qe; Table 2). The airship starts at the first segment's
    equilibrium. At each segment boundary the targets switch to the next equilibrium; the
    *planned* references of section 3.1 move r_y1 and m_q to it in ``transition_time`` t_z
    (constant acceleration then deceleration), which the ``planned-transition`` baseline
    follows; a policy may move the masses any way it likes. The ballast's vertical offset
    r_y3 = 3 m is fixed in the default ``"acceleration"`` mode (the transformed model,
    eqs 35-38, with inputs U_y1 = r_y1'' and U_b = m_q''); ``"force"`` mode exposes eq (31)'s
    raw inputs (ballast force u_y1, u_y3 and balloonet rate u_b). The state is integrated by
    classical RK4 (``substeps`` per control period ``dt``), the input held over the period.

    In wind (constant ``wind_speed`` toward ``wind_angle_deg``, convention of
    :mod:`airship_gym.wind`, plus optional seeded gusts) the targets are air-relative, the
    paper's design of section 4.1 (V_a keeps its magnitude and direction): the equilibria are
    those of still air, and the desired inertial path uses the ground velocity
    V_a + mean wind. Frames: b1 forward-horizontal, b3 down; theta nose-up; glide angle
    xi = theta - alpha (air-relative), positive climbing.

    ## Action Space

    ``Box(-1, 1, (k,), float32)`` mapped linearly to symmetric physical bounds:

    * ``"acceleration"`` (k = 2): ``(U_y1, U_b) = a * (max_ballast_acceleration,
      max_balloonet_acceleration)`` [m/s^2, kg/s^2]; U_y3 = 0.
    * ``"force"`` (k = 3): ``(u_y1, u_y3, u_b) = a * (max_ballast_force, max_ballast_force,
      max_balloonet_rate)`` [N, N, kg/s].

    ``action_scale`` (k values, the mode's inputs in the units above) instead makes ``a = +-1``
    the command ``+-action_scale``, saturated at the bounds (the actuator's limits, which the
    suites' ``actuator-limits`` condition tightens): ``clip(a * action_scale, -bound,
    bound)``. It is a policy's resolution: the baselines command at most 0.12-2.9 m/s^2 and
    1-25 kg/s^2 of the default 5 m/s^2 and 50 kg/s^2 (note 4 of the arguments), so with the
    default map a learner must resolve actions of ~1e-3 under its exploration noise. The
    baselines map their commands through the same scale (their actions stay the same
    commands, up to the saturation at ``+-action_scale``).

    :meth:`action_to_control` / :meth:`control_to_action` implement the map (vectorized).
    Actions outside [-1, 1] are clipped (the effort term uses the clipped action); a NaN/inf
    action raises ``ValueError``.

    ## Observation Space

    ``Box((22,), float32)``. ``V`` = the ``airspeed`` argument; ``m_mid``, ``m_half`` = centre
    and half-width of ``balloonet_mass_range``; "target" = the current segment's equilibrium.

    | index | observation                                          | unit   | min  | max |
    |-------|------------------------------------------------------|--------|------|-----|
    | 0     | pitch theta / 0.5                                    | rad    |  -B  |  B  |
    | 1     | pitch rate q / 0.1                                   | rad/s  |  -B  |  B  |
    | 2     | body velocity u (ground-relative, forward) / V       | m/s    |  -B  |  B  |
    | 3     | body velocity w (ground-relative, down) / V          | m/s    |  -B  |  B  |
    | 4     | airspeed V_a / V                                     | m/s    |  -B  |  B  |
    | 5     | air-relative glide angle xi / 0.5                    | rad    |  -B  |  B  |
    | 6     | ballast position r_y1 / ballast_travel               | m      |  -B  |  B  |
    | 7     | ballast velocity r_y1' / 0.5                         | m/s    |  -B  |  B  |
    | 8     | balloonet mass (m_q - m_mid) / m_half                | kg     |  -B  |  B  |
    | 9     | balloonet rate m_q' / 10                             | kg/s   |  -B  |  B  |
    | 10    | (r_y3 - params.r_y3) / ballast_vertical_travel       | m      |  -B  |  B  |
    | 11    | ballast vertical velocity r_y3' / 0.5                | m/s    |  -B  |  B  |
    | 12    | target glide angle xi_e / 0.5                        | rad    |  -B  |  B  |
    | 13    | target airspeed / V                                  | m/s    | 0    |  B  |
    | 14    | next segment's glide angle / 0.5 (= 12 on the last)  | rad    |  -B  |  B  |
    | 15    | next segment's airspeed / V                          | m/s    | 0    |  B  |
    | 16    | time to the next switch / segment_duration           | s      | 0    | 1   |
    | 17    | (r_y1 - r_y1e) / ballast_travel                      | m      |  -B  |  B  |
    | 18    | (m_q - m_qe) / m_half                                | kg     |  -B  |  B  |
    | 19    | signed distance to the desired path / 20 (+ above)   | m      |  -B  |  B  |
    | 20    | glide-angle error xi - xi_e / 1 deg                  | deg    |  -B  |  B  |
    | 21    | airspeed error V_a - V_e / 0.05                      | m/s    |  -B  |  B  |

    Entries are clipped to [-100, 100] (the observation space's bounds, shown as -B/B); inside
    the envelope they are O(1), the errors 20-21 in units of the target (1 deg, 0.05 m/s).
    The observation holds the tracking situation only: the state, the current and next
    targets, the errors to them and the time to the next switch relative to the segment (no
    absolute clock: a policy acts the same at every switch). In ``"force"`` mode m_q'
    (index 9) is the last applied u_b (0 after reset); in ``"acceleration"`` mode indices
    10-11 are 0.

    ## Rewards

    :func:`airship_gym.metrics.glide_step_reward`: per step
    ``-dt * (min(|e_xi|/10 deg, 1) + min(|e_V|/0.2 m/s, 1) + min(|d|/20 m, 1) + 0.01 ||a||^2)``
    with the glide-angle and airspeed errors against the target in force and ``d`` the
    distance to the desired inertial path, plus ``dt * (exp(-|e_xi| / reward_angle_tolerance_deg)
    + exp(-|e_V| / reward_speed_tolerance))``, kernels that keep pulling below the target's
    1 deg and 0.05 m/s where the linear terms are flat (a tolerance of 0, the default, drops
    its kernel), minus ``dt * reward_trim_weight * (min(|o17|, 1) + min(|o18|, 1))``
    (:func:`airship_gym.metrics.glide_trim_cost`: the ballast and balloonet distances to the
    segment's equilibrium, observations 17-18; the glide angle and above all the airspeed
    follow the masses slowly, ~37 s, and the linear glide-angle term is flat beyond 10 deg,
    so this dense term says at once which way a transition goes; 0, the default: off),
    minus ``dt * reward_angle_quadratic_weight * min((e_xi / 10 deg)^2, 36)``
    (:func:`airship_gym.metrics.glide_quadratic_cost`: the rms metric's trade-off, which the
    saturated linear term lacks; 0, the default: off). On termination
    :func:`airship_gym.metrics.glide_termination_penalty` charges the worst per-second cost
    (the trim and quadratic terms' included) for the time left in the episode, so ending
    early never pays (the kernels are >= 0).

    ## Starting State

    The first segment's equilibrium (Table 2's first column by default) at b = (0, 0),
    exactly; ``reset`` is deterministic except for the gust history, drawn from the seed.
    With gusts the start is the trim in the gust at t = 0; when that gust makes the trim
    infeasible (e.g. it tilts the ground path beyond 90 deg) or puts it outside the envelope,
    the episode starts from the trim in the mean wind instead (always feasible: checked at
    construction), the gust still blowing; ``reset`` never raises for a valid configuration.
    ``options={"state": x}`` starts from ``x`` instead (layout :attr:`state_names`, each
    ``|x_i| <= 1e6``); any other option key raises ``ValueError``.

    ``start_segment_range = (low, high)`` (training): the episode starts at a segment ``k``
    drawn uniformly from ``low..high`` (from the seed, after the gust history), at the first
    control step in which ``k``'s targets are in force (its switch), in the previous
    segment's equilibrium (in the mean wind, or the gust then) at ``k``'s path vertex: the
    beginning of ``k``'s transition as a whole episode would meet it from a perfect
    equilibrium (``k = 0``: the default start). ``start_lead_range = (low, high)`` [s] (with
    ``start_segment_range``, ``high <= segment_duration``) starts the episode of a segment
    ``k >= 1`` a lead drawn uniformly from it (after ``k``, rounded to control steps, within
    the previous segment) before ``k``'s switch, in the previous segment's equilibrium on
    the previous segment's path: the episode meets the switch, so a policy can learn to
    start a transition before it. ``episode_duration`` [s] shortens the episode
    (it ends at the schedule's end at the latest). ``info["time"]`` and the segment rule use
    the schedule's clock (absolute time); the gusts are stationary and drawn from the
    episode's start. ``wind_speed_range`` (training) draws each episode's mean wind speed
    uniformly (first, from the seed; direction ``wind_angle_deg``), in place of
    ``wind_speed``: a policy trained in one wind sees ground-relative velocities
    (observations 2-3) it never saw in another (single env only: the vector env randomizes
    ``wind_speed`` per sub-env, ``domain_randomization``). Baselines start their clock from
    the reset's ``info["time"]`` (:meth:`~baselines.glide_pd.GlideController.start_step`).

    ## Episode End

    * Termination: |theta| > ``max_abs_theta_deg``; |r_y1| > ``ballast_travel``; m_q
      outside ``balloonet_mass_range``; (force mode) |r_y3 - params.r_y3| >
      ``ballast_vertical_travel``; a diverged step (:mod:`airship_gym.divergence`: a pitch,
      rate, velocity, ballast offset, balloonet mass or rate, or distance to the desired path
      non-finite or beyond its bound, e.g. an RK4 step too long for the dynamics;
      ``info["diverged"] = True``, the last finite observation and ``info`` numbers are
      returned).
    * Truncation: at the end of the last segment (``len(path) * segment_duration``), or
      ``episode_duration`` after the start.

    Stepping after either raises ``RuntimeError`` (call ``reset``). The segment in force at
    step k is ``schedule.segment_index(k * dt)`` (a switch time reached up to round-off
    counts as reached), the rule the baselines and the vector env use too.

    ## Info

    ``time``, ``state``, ``segment``; the segment's target equilibrium
    ``target_glide_angle_deg``, ``target_airspeed``, ``target_r_y1``, ``target_m_q``,
    ``target_theta`` [rad], ``target_u``, ``target_w`` [m/s] (still-air body velocity,
    Table 2); the flown ``glide_angle_deg`` / ``glide_angle_rad``, ``airspeed`` and their
    errors, ``position`` (b1, b3), ``path_deviation``, the commanded ``control``, the
    ``measured_state`` (the sensors' channels :data:`~airship_gym.tasks.airship_arguments.
    GLIDE_CHANNELS`, the true ones without a sensor model) and the ``applied_control`` (the
    inputs the dynamics received, ``control`` without an actuator model; 0 after reset),
    ``diverged``. Every entry but these two is of the true state.

    ## Arguments

    {arguments}

    Notes. ``path``: each glide angle feasible (eq 44: |xi| >= 8.98 deg for Table 1) with
    its trim inside the ballast travel and balloonet range. ``segment_duration``: the
    slowest closed-loop mode (airspeed) decays with a time constant of ~37 s: 150 s after
    each switch of the paper's path both baselines are within 0.05 deg and 0.015 m/s of the
    segment's targets. ``wind_angle_deg``: :mod:`airship_gym.wind`; 155 is Table 3's wind.
    The input bounds: the acceleration bounds in "acceleration" mode, the force/rate bounds
    in "force" mode; they leave >= 1.7x margin over the largest command of the baselines on
    the paper's path (pd with |w| = 1: U_y1 2.9 m/s^2, U_b 25 kg/s^2; force mode 260 N,
    14 kg/s). With |w| = 0.1 the pd baseline overshoots to theta ~ 67 deg and |r_y1| ~ 3.3 m
    and leaves the default envelope in the third segment (``ballast_travel=4,
    max_abs_theta_deg=89`` completes it). ``action_scale``: one value per input (2 or 3); a
    learned policy is scored with the value it was trained with (the registry record's
    ``policy_interface``), as with ``dt`` and ``substeps``: ``dt = 1.0, substeps = 4`` holds
    the action for 1 s over the suites' RK4 step of 0.25 s (the segment ends are multiples
    of 1 s; the rms metrics are then sampled every 1 s instead of every 0.25 s).

    ``render_mode`` (keyword; None, "rgb_array" or "human") and ``render_every`` (keyword;
    None or an int >= 1): ``"rgb_array"``: ``render()`` returns a 720 x 360 frame drawn in
    ~1 ms (:mod:`airship_gym.render.airship`: the path, the hull at its pitch with the
    ballast and the balloonet); ``"human"``: a pygame window (the ``render`` extra), refused
    at construction where no display exists. A video keeps every ``render_every``-th step and
    plays 10x faster than flown (``metadata["render_speedup"]``): ``metadata["render_fps"]``
    is ``10 / (render_every * dt)``, at most 50 (``None``: the smallest ``render_every``
    within it that gives whole-centisecond frame delays, :mod:`airship_gym.render.timing`:
    2 at ``dt = 0.25``, 20 frames/s). ``airship_gym.render.figure_frame(env)`` draws the
    same state as a matplotlib figure.

    Realistic plant (:mod:`airship_gym.realism`; every argument off by default, the plant
    then is the ideal one bit for bit). The plant step is ``dt`` (delays and the sensor
    period are multiples of it). Sensors: the observation is built from the measured
    channels ``(theta, q, u, w, V_a, alpha, r_y1, r_y1', m_q, m_q', r_y3, r_y3', b1, b3)``
    [rad, rad/s, m/s, m/s, m/s, rad, m, m/s, kg, kg/s, m, m/s, m, m]
    (``info["measured_state"]``): the true channels of ``sensor_delay`` ago, sampled every
    ``sensor_period``, plus a bias drawn each reset (std ``sensor_bias``) and white noise
    (std ``sensor_noise``); the glide angle is ``theta - alpha`` and the path deviation that
    of the measured position; in acceleration mode r_y3 is fixed and not measured (its
    channels stay exact). Reward, termination, ``info["state"]`` and every metric use the
    true state. Actuators: each of the model inputs ``(U_y1, U_y3, U_b)`` (acceleration
    mode, U_y3 = 0) or ``(u_y1, u_y3, u_b)`` (force mode) passes a transport delay
    (``actuator_delay``), a rate limit (``actuator_rate_limit``, the mode's input units per
    second) and a first-order lag (``actuator_time_constant``), starting each episode at the
    trim inputs (zero in both modes).
    Model error: each reset draws one factor ``1 + model_error U(-1, 1)`` per group of
    :data:`~airship_gym.airship.uncertain_parameters.UNCERTAIN` (hull mass, added masses and
    inertias, buoyancy at a tenth of the spread, force and moment coefficients, ballast mass;
    :attr:`model_factors`) and flies :attr:`plant_params`; :attr:`params`, :attr:`task`,
    the targets and the starts stay nominal (what a baseline reads and designs from; in force
    mode the start's ballast momenta are the plant's, at the same velocities). The ``*_range``
    forms draw per episode. Draws come after the ones above, from the reset's generator
    (sensor noise from a generator seeded by it): the same seed gives the same episode.
    :data:`~airship_gym.tasks.airship_arguments.GLIDE_REALISTIC` (``GLIDE_REALISTIC_FORCE``
    in force mode) is a realistic 500 m^3 airship: a GNSS receiver (u-blox NEO-M8: 2.5 m
    CEP horizontal, 0.05 m/s velocity, 5-10 Hz, faster than the 4 Hz control: position noise
    2 m along b1, 1 m in altitude with a barometric altimeter, 1 m biases per flight), a MEMS
    AHRS (Xsens MTi-30 class: pitch 0.2 deg noise, 0.3 deg alignment bias; gyro 0.1 deg/s
    noise and bias), an ultrasonic anemometer for the low airspeeds (a pitot is useless at
    2 m/s: 2.4 Pa; Trisonica Mini class: 0.1 m/s, 1 deg; here 0.2 m/s with a 0.1 m/s bias
    and 1 deg flow angle with a 0.5 deg mounting bias), ballast encoders (1 mm, rates by
    differencing 5 mm/s), the balloonet mass from its pressure and volume (0.5 kg noise, 1 kg
    bias) and a flow meter (0.05 kg/s), a sensor latency of 0.1-0.2 s rounded up to one
    control period (0.25 s); a ballast drive of 0.3 s time constant and 20 m/s^3 (force mode
    2000 N/s) rate limit, a balloonet blower of 1 s and 100 kg/s^3 (20 kg/s^2); the command
    latency (tens of ms) is below the plant step and left out; +-10 % on the parameters (the
    spread of identified airship added masses and aerodynamic derivatives).

    Every argument is checked at construction against the table above (its declaration,
    :data:`airship_gym.tasks.airship_arguments.GLIDE_ARGUMENTS`; the rules of
    :mod:`airship_gym.validation`): a wrong type raises ``TypeError``, a non-finite or
    out-of-range value ``ValueError``, each naming the field and its range; an unknown name
    raises ``TypeError``. Besides: ``transition_time <= segment_duration``,
    ``dt <= transition_time``, at most 1e6 steps of ``dt`` per episode, ``action_scale``
    with one entry per input, ``start_segment_range`` inside the path, ``episode_duration
    >= dt``, and the trims at both ends of ``wind_speed_range`` must exist, as for
    ``wind_speed``. Every segment's trim, and the start segments' in the mean wind, must lie
    inside the envelope (ballast travel, balloonet range, ``|theta| < max_abs_theta_deg``):
    an episode never starts outside it. ``reset`` refuses option keys other than ``state``
    and a state with an entry beyond 1e6; ``step`` takes an action of shape ``(k,)`` only
    (``(1, k)`` raises).

    ## Vectorized environment

    ``gym.make_vec("airship_gym/AirshipGlide-v0", num_envs=8, vectorization_mode="sync")``,
    or ``vectorization_mode="vector_entry_point"`` for
    :class:`~airship_gym.envs.airship_glide_vector.AirshipGlideVectorEnv`, which steps all
    sub-envs in one batched numpy computation (per-env path / airspeed / wind, domain
    randomization).

    ## Version History

    * v0 (changed in place, unreleased): the task for learning: ``action_scale``
      (the command of a = +-1, saturated at the bounds), the reward kernels
      ``reward_angle_tolerance_deg`` / ``reward_speed_tolerance`` and the trim cost
      ``reward_trim_weight``, random episode starts at
      segment switches (``start_segment_range``, ``episode_duration``; ``info["time"]`` on
      the schedule's clock), per-episode wind speeds (``wind_speed_range``), observations
      20-21 (the glide-angle and airspeed errors, was ``Box((20,))``). Initial version
      before that.
    """

    ARGUMENTS: ClassVar[ArgumentTable] = GLIDE_ARGUMENTS

    def __init__(self, *, render_mode: str | None = None, render_every: int | None = None,
                 **arguments: Any) -> None:
        """See the Arguments table (:data:`~airship_gym.tasks.airship_arguments.
        GLIDE_ARGUMENTS`); every argument is an attribute of its name."""
        super().__init__()
        a = self._arguments = GLIDE_ARGUMENTS.parse(arguments, type(self).__name__)
        check_timing_arguments(a)
        vars(self).update(a)
        self.task = task.glide_task(a)  # the step's constants (tasks.glide.GlideTask)
        self.control_bounds, self.action_scales = self.task.bounds, self.task.scales
        self.reward_tolerances = self.task.tolerances
        self._fly_in(WindModel(**wind_arguments(a)))
        check_segments_fit(self.schedule.segments, self.ballast_travel, self.balloonet_mass_range,
                           self.max_abs_theta_deg)
        check_episode_length(self.schedule.duration, self.dt)
        self._setup_rendering(render_mode, render_every, GlideScene, "airship_gym AirshipGlide")
        self.state_names = STATE_NAMES if self.action_mode == "force" else TRANSFORMED_STATE_NAMES
        self.action_space = spaces.Box(-1.0, 1.0, (len(self.control_bounds),), np.float32)
        self.observation_space = observation_box(task.OBS_DIM, (13, 15, 16), 16)
        self._step_consts = task.step_constants(self.params)
        self._task_fields = tuple(self.task)  # (single_step takes a plain tuple)
        self.plant = RealisticPlant.from_arguments(a, self.dt, len(GLIDE_CHANNELS),
                                                   len(GLIDE_INPUTS), len(UNCERTAIN))
        """The realistic plant (sensors, actuators, model error; off by default)."""
        self._plant_row, self.model_factors = self.plant.nominal()
        self._plant_state = self.plant.start(self._plant_row, (0.0,) * len(GLIDE_CHANNELS),
                                             TRIM_INPUTS)
        self._noise_rng: np.random.Generator | None = None
        self._actuating = self.plant.actuating
        self._ideal_rows = (self._plant_row, self._plant_state, NO_NOISE)
        self._plant_active = self.plant.active
        self.plant_params = self.params
        """The parameters the episode's plant flies with (:attr:`params`, the nominal ones a
        baseline reads, times the model-error factors :attr:`model_factors`)."""
        self._nominal_consts = self._step_consts
        self._stage_winds = np.zeros((1, self.substeps, 3, 4))  # a gusty wind's, each step
        self._channels_size = len(GLIDE_CHANNELS) + len(GLIDE_INPUTS)
        # the state, control steps since the episode start, its start step on the schedule's
        # clock, the last u_b (force mode), the last observation, the flown path
        self._state, self._step_count, self._base, self._mdot_q = (), 0, 0, 0.0
        self._last_obs, self._flown = np.zeros(task.OBS_DIM, np.float32), []
        self.starts.check()
        for v in self.wind_speed_range or ():  # the trims at both ends of the range
            self._fly_in(dataclasses.replace(self.wind, speed=v))
            self.starts.check(f"wind_speed_range={self.wind_speed_range!r} (at {v:g} m/s)")

    def _fly_in(self, wind: WindModel) -> None:
        """Fly the next episodes in ``wind`` (``wind_speed_range``: each episode's own): the
        condition (:class:`~airship_gym.tasks.glide.GlideCondition`: the schedule's inertial
        path), its episode starts (:class:`~airship_gym.tasks.glide_start.GlideStarts`) and
        the task tables."""
        self.condition = task.glide_condition(self._arguments, wind)
        self.wind, self.schedule = wind, self.condition.schedule
        self.starts = GlideStarts(self.condition, self._arguments)
        self._tables = task.task_tables([self.condition])
        self._target_entries = [task.target_entries(t) for t in self.condition.segment_info]

    # ------------------------------------------------------------------ public helpers
    def start_state(self, inertial_wind: np.ndarray | None = None, segment: int = 0) -> State:
        """:meth:`~airship_gym.tasks.glide_start.GlideStarts.trim` (layout
        :attr:`state_names`)."""
        return self.starts.trim(inertial_wind, segment)

    def wind_sample(self, t: float, theta: float, q: float) -> np.ndarray:
        """The rhs's body-frame wind ``(u_w, w_w, q_w, du_w, dw_w, dq_w)`` at time ``t``."""
        return body_wind(self.wind.inertial(t), theta, q)

    # ------------------------------------------------------------------ gym API
    @property
    def time(self) -> float:
        """Simulated time [s] on the schedule's clock (the episode's start plus since reset)."""
        return (self._base + self._step_count) * self.dt

    def reset(
        self, *, seed: int | None = None, options: dict[str, Any] | None = None
    ) -> tuple[np.ndarray, dict[str, Any]]:
        super().reset(seed=check_seed("seed", seed))
        if self.wind_speed_range is not None:  # this episode's mean wind
            speed = self.np_random.uniform(*self.wind_speed_range)
            self._fly_in(dataclasses.replace(self.wind, speed=float(speed)))
        segment, self._base = self.starts.begin(self.np_random, self.wind)
        self._end_step, self._end_time = self.starts.end(self._base)
        state = self._state_option(options)
        state = self.starts.state(segment, self.wind, self._base) if state is None else state
        if self._plant_active:  # after every draw above: their streams stay as is
            state = self._start_plant(state)
        self._state, self._mdot_q, self._flown = state, 0.0, [(state[-2], state[-1])]
        self._start_episode()
        obs, measured = np.empty(task.OBS_DIM, np.float32), np.empty(len(GLIDE_CHANNELS))
        rows = ((self._plant_row, self._plant_state, self._noise()) if self._plant_active
                else self._ideal_rows)
        W1, W3 = task.observed_wind(self.wind, 0.0)
        seg, V_a, xi, dev = task.single_start(
            state, self._base, self._task_fields, self._tables, W1, W3,
            self.condition.has_wind, *rows, obs, measured)
        self._last_obs = obs
        zeros = (0.0,) * len(self.control_bounds)
        return obs, self._info(self.time, state, seg, V_a, xi, dev, zeros, False, measured,
                               zeros)

    def step(self, action: np.ndarray) -> tuple[np.ndarray, float, bool, bool, dict[str, Any]]:
        """One control period (:func:`airship_gym.tasks.glide.single_step`)."""
        self._check_can_step()
        a = checked_action(action, len(self.control_bounds))
        if self.wind.has_gusts:
            draw_stage_winds(self.wind.inertial, self._step_count * self.dt, self.dt,
                             self.substeps, self._stage_winds[0])
        self._step_count += 1
        now = self._base + self._step_count  # the schedule's clock
        W1, W3 = task.observed_wind(self.wind, self._step_count * self.dt)
        obs, channels = np.empty(task.OBS_DIM, np.float32), np.empty(self._channels_size)
        if self._plant_active:
            (s, mdot_q, idx, V_a, xi, dev, reward, terminated, truncated, finite,
             control) = task.realistic_single_step(
                self._state, a, self._mdot_q, now, self._task_fields, self._step_consts,
                self._tables, self.wind.has_gusts, self._stage_winds, W1, W3,
                self.condition.has_wind, self._end_time, self._end_step, self._base,
                self._plant_row, self._plant_state, self._noise(), obs, channels)
        else:
            (s, mdot_q, idx, V_a, xi, dev, reward, terminated, truncated, finite,
             control) = task.single_step(
                self._state, a, self._mdot_q, now, self._task_fields, self._step_consts,
                self._tables, self.wind.has_gusts, self._stage_winds, W1, W3,
                self.condition.has_wind, self._end_time, self._end_step, self._base, obs,
                channels)
        reward, terminated, truncated = float(reward), bool(terminated), bool(truncated)  # numpy
        self._end_if_done(terminated, truncated)
        if finite:
            self._state, self._mdot_q, self._last_obs = s, mdot_q, obs
            self._flown.append((s[-2], s[-1]))
        n = len(GLIDE_CHANNELS)
        applied = control  # without an actuator model (and its effectiveness gains: none)
        if self._actuating:
            applied = tuple((channels[n:] if len(a) == 3 else channels[n::2]).tolist())
        info = self._info(now * self.dt, s, idx, V_a, xi, dev, control, not finite,
                          channels[:n], applied)
        return (obs if finite else self._last_obs.copy()), reward, terminated, truncated, info

    def _start_plant(self, state: State) -> State:
        """The episode's realistic plant from the start ``state``: its draws
        (:meth:`RealisticPlant.draw`, from the reset's generator), the plant's parameters
        (:attr:`plant_params`, the step's model constants and ballast mass), fresh rings (the
        actuators at the trim inputs) and, with sensor noise, the noise
        generator (seeded from the reset's generator). Returns the start state of the plant
        (force mode: the ballast momenta of its ballast mass, the same velocities). The ring
        of the true channels is filled at the start's observation (:func:`~airship_gym.
        tasks.glide.start_row`)."""
        self._plant_row, self.model_factors = self.plant.draw(self.np_random)
        self.plant_params = perturbed(self.params, self.model_factors)
        self._step_consts = (self._nominal_consts if self.plant_params is self.params
                             else task.step_constants(self.plant_params))
        self._task_fields = tuple(self.task._replace(m_y=self.plant_params.m_y))
        state = with_ballast_mass(state, self.action_mode == "force",
                                  self.plant_params.m_y / self.params.m_y)
        self._plant_state = self.plant.start(self._plant_row, (0.0,) * len(GLIDE_CHANNELS),
                                             TRIM_INPUTS)
        if self.plant.noisy:
            self._noise_rng = np.random.default_rng(int(self.np_random.integers(2**63)))
        return state

    def _noise(self) -> np.ndarray:
        """Standard normals for one measurement (none without sensor noise)."""
        if self._noise_rng is None:
            return NO_NOISE
        return self._noise_rng.standard_normal(len(GLIDE_CHANNELS))

    # ------------------------------------------------------------------ internals
    def _internal(self, s: State) -> tuple[float, float, float, float, float, float]:
        """(r_y1, r_y1', m_q, m_q', r_y3, r_y3') from either state layout."""
        return task.internal_motion(tuple(s), self.params.m_y, self._mdot_q)

    def _info(
        self, t: float, s: State, idx: int, V_a: float, xi: float, dev: float,
        control: tuple[float, ...], diverged: bool, measured: np.ndarray,
        applied: tuple[float, ...],
    ) -> dict[str, Any]:
        """The step's info (:func:`~airship_gym.tasks.glide.step_info`)."""
        return StepInfo(task.step_info(t, np.array(s), idx, self._target_entries[idx], V_a,
                                       xi, dev, (s[-2], s[-1]), control, diverged, measured,
                                       applied))

    # ------------------------------------------------------------------ metrics
    def episode_metrics(
        self, infos: Sequence[dict[str, Any]], actions: np.ndarray, rewards: np.ndarray,
        window: tuple[float, float] | None = None,
    ) -> dict[str, Any]:
        """Shared glide metrics of one episode (:func:`metrics.summarize_glide_episode`)."""
        series = {key: np.array([i[key] for i in infos]) for key in (
            "time", "glide_angle_error_deg", "glide_angle_deg", "airspeed", "path_deviation")}
        return metrics.summarize_glide_episode(
            times=series.pop("time"), **series, actions=np.asarray(actions),
            rewards=np.asarray(rewards), diverged=any(i["diverged"] for i in infos),
            **self._segment_targets(), window=window)

    def _info_segment(self) -> int:
        return self.schedule.segment_index(self.time)


declare_constructor(AirshipGlideEnv, GLIDE_ARGUMENTS)
