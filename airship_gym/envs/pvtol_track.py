"""PVTOL trajectory tracking env (Zhu & Chen 2019, Acta Automatica Sinica 45(6)).

A thin Gymnasium layer over the task of :mod:`airship_gym.tasks.pvtol` (every rule of the
episode, compiled once): this module holds the arguments and their validation, the spaces,
the episode bookkeeping, the info dict and the rendering.
"""

from __future__ import annotations

import math
from collections.abc import Sequence
from typing import Any, ClassVar

import gymnasium as gym
import numpy as np
from gymnasium import spaces

from airship_gym import metrics
from airship_gym.arguments import ArgumentTable
from airship_gym.envs.step_info import StepInfo
from airship_gym.jit import python_function
from airship_gym.pvtol.disturbance import ForceDisturbance
from airship_gym.pvtol.dynamics import HOVER_CONTROL
from airship_gym.pvtol.references import make_reference
from airship_gym.realism.plant import NO_NOISE, RealisticPlant
from airship_gym.render import (
    RENDER_MODES,
    Renderer,
    declare_constructor,
    render_env,
    render_metadata,
)
from airship_gym.render.pvtol import PVTOLScene
from airship_gym.tasks import pvtol as task
from airship_gym.tasks.pvtol_arguments import (
    ARGUMENTS,
    INPUT_NAMES,
    MODEL_PARAMETERS,
    STATE_BOUND,
    STATE_NAMES,
)
from airship_gym.tasks.pvtol_episode import (
    NO_DISTURBANCE,
    NO_TABLE,
    check_start,
    plant_samples,
    reference_rows,
    shared_reference_table,
)
from airship_gym.validation import (
    EPISODE_OVER,
    check_action,
    check_choice,
    check_episode_steps,
    check_options,
    check_seed,
    check_state,
    multiple_of,
)

_INFO_EXTRA = ("time", "phi", "diverged", "plant_path")
_READ_INFO = task.INFO.reader(into=StepInfo, extra=_INFO_EXTRA).function
_READ_IDEAL_INFO = task.INFO.reader(into=StepInfo, aliases=task.IDEAL_INFO_ALIASES,
                                    extra=_INFO_EXTRA).function
_action_from_control = python_function(task.action_from_control)
"""The action map's inverse as Python (the baselines' one control a step: no dispatch)."""

class PVTOLTrackEnv(gym.Env):
    """Planar V/STOL aircraft tracking a circle or a maneuvering circle.

    ## Description

    The normalized PVTOL model of Zhu & Chen (2019), eq (5):

        y'' = -u1 sin(phi) + eps u2 cos(phi) + d_y,
        z'' =  u1 cos(phi) + eps u2 sin(phi) - 1 + d_z,
        phi'' = u2,

    with positions divided by g (``y = -Y/g``, ``z = -Z/g``; ``z`` up), thrust-to-weight ratio
    ``u1`` (hover trim 1), roll acceleration ``u2`` [rad/s^2] and the roll-moment / lateral-force
    coupling ``eps`` that makes the system non-minimum phase (unstable zero dynamics
    ``phi'' = sin(phi)/eps``, eq 7). The aircraft must follow ``(y_d(t), z_d(t))``: the circle
    ``y_d = R cos(omega t), z_d = R sin(omega t)`` (Sim 1) or the Sim-2 maneuver, which switches
    to radius ``radius2`` and rate ``omega2`` at ``switch_time``. The state is integrated with
    classical RK4 (``substeps`` per plant step ``dt``, input and disturbance held over it); the
    action is held for ``control_period`` (default ``dt``; a multiple of it), and the metrics
    are sampled at every plant step whatever the control period, so a policy acting every
    0.05 s and one acting every 0.01 s are scored at the same instants. Units, frames and
    signs: :mod:`airship_gym.pvtol.dynamics`.

    ## Action Space

    ``Box(-1, 1, (2,), float32)``: normalized ``(a1, a2)`` for ``(u1, u2)``. Each channel is
    piecewise linear with ``a = 0`` the hover trim ``(u1, u2) = (1, 0)``, ``a = +1`` the upper
    and ``a = -1`` the lower bound of ``u1_bounds`` / ``u2_bounds``:
    ``u = trim + a (high - trim)`` for ``a >= 0``, ``u = trim + a (trim - low)`` for ``a < 0``.
    ``action_scale = (s1, s2)`` instead makes ``a = +-1`` the trim ``+- s`` (a policy's
    resolution: the paper's controller needs ``|u2| <= 0.56`` of the default +-10 on the
    nominal circle) and the command saturates at the bounds (the actuator's limits, which
    the suites' ``actuator-limits`` condition tightens).
    :meth:`action_to_control` / :meth:`control_to_action` implement the map (vectorized over
    leading dims). Actions outside [-1, 1] are clipped; the reward's effort term uses the
    clipped action. A NaN/inf action raises ``ValueError``.

    ## Observation Space

    ``Box((9 + 2 * preview_steps,), float32)`` (29 by default): the tracking situation, not the
    clock. Errors are *actual minus desired*, in the inertial frame (gravity is fixed in it;
    the PVTOL is not invariant under rotations, so no other frame removes the reference's
    phase from the dynamics):

    | index      | observation                                            | bound       |
    |------------|--------------------------------------------------------|-------------|
    | 0          | ``e_y = y - y_d``                                      | max_pos_err |
    | 1          | ``e_z = z - z_d``                                      | max_pos_err |
    | 2          | ``y' - y_d'``                                          | v_max       |
    | 3          | ``z' - z_d'``                                          | v_max       |
    | 4          | ``sin(phi)``                                           | 1           |
    | 5          | ``cos(phi)``                                           | 1           |
    | 6          | ``phi'`` [rad/s]                                       | 1e6         |
    | 7          | ``y_d''`` (reference acceleration, the feedforward)    | max R w^2   |
    | 8          | ``z_d''``                                              | max R w^2   |
    | 9 + 2m     | ``y_d(t + (m+1) preview_period) - y``, m < preview_steps | p_max     |
    | 10 + 2m    | ``z_d(t + (m+1) preview_period) - z``                  | p_max       |

    Bounds are symmetric. ``max_pos_err`` is ``max_position_error``; indices 0-1 are clipped
    to it, which only binds on the terminating step; the preview (the future reference
    relative to the aircraft: the non-minimum-phase aircraft must roll ahead of the path, and
    the maneuver's switch is seen ``preview_steps * preview_period`` seconds early) is
    clipped to ``p_max = max_pos_err + 2 max R``. ``v_max = 1e6 + max R omega`` follows
    from the divergence limit 1e6 on the state (below). The analytic baselines read indices
    0-6 and count time themselves (:class:`~airship_gym.policy.AnalyticPolicy`).

    ## Rewards

    Each plant step of a control step (:func:`airship_gym.tasks.pvtol.step_row`) adds
    ``metrics.pvtol_step_reward(e_y, e_z, a, dt, reward_tolerance) =
    dt (exp(-||e|| / reward_tolerance) - ||e|| - 0.01 ||a||^2)``
    (errors after the plant step, ``a`` the clipped normalized action): the linear term pulls
    from far, the exponential kernel keeps pulling below 1e-2 (``reward_tolerance = 0``
    drops it). When the aircraft is lost (terminated)
    ``metrics.pvtol_termination_penalty(time_left, max_position_error)`` is added, so leaving
    early never raises the return. The evaluation scores the shared metrics, not the return.

    ## Starting State

    ``initial_state`` (default the paper's ``x(0) = (1.5, 0, -0.5, 0.2, 0.28, 0)``), plus, if
    ``initial_state_noise`` is given, independent uniform offsets in ``[-w_i, w_i]`` per
    component drawn from ``self.np_random``. ``reset(options={"initial_state": x0})`` overrides
    the initial state for one episode. With gusts on, the episode's gust path is drawn at reset.

    ``start_time_range=(low, high)`` (training: many short episodes from different parts of
    the reference) starts each episode at a time drawn uniformly from the control instants in
    ``[low, high]``, after the draws above; ``initial_state`` (and its noise) then means the
    same errors from the reference as at ``t = 0`` (position and velocity moved along with the
    reference, :func:`~airship_gym.tasks.pvtol.start_offset`). ``info["time"]`` is the
    absolute time. The suites start at ``t = 0``.

    ## Episode End

    * Terminated: ``||(e_y, e_z)|| > max_position_error`` (default 5, i.e. 5 reference radii
      and 7x the paper's initial error 0.71; the paper's controller stays below 0.77),
      or ``|phi| > max_abs_phi`` (default pi/2: beyond it the thrust points below the horizon
      and altitude cannot be held; the paper's controller stays below 0.50 rad), or a plant
      step diverges (:mod:`airship_gym.divergence`: a position error to the reference,
      velocity, roll or roll rate non-finite or beyond 1e6; ``info["diverged"] = True``, the
      observation and ``info`` numbers are then the last finite ones).
    * Truncated: ``episode_duration`` after the episode start, after exactly
      ``round(episode_duration / control_period)`` steps. The env counts time itself (no
      ``TimeLimit`` wrapper is registered). A loss inside a control period ends the step at
      that plant step.

    ## Arguments

    {arguments}

    (2) ``render_mode`` (keyword; None, "rgb_array" or "human") and ``render_every``
    (keyword; None or an int >= 1): ``"rgb_array"``: ``render()`` returns a 480 x 480 frame
    drawn in ~1 ms (:mod:`airship_gym.render.pvtol`); ``"human"``: a pygame window (the
    ``render`` extra), refused at construction where no display exists. A video keeps every
    ``render_every``-th step and plays in real time: ``metadata["render_fps"]`` is ``1 /
    (render_every * control_period)``, at most 50 (``render_every=None``: the smallest within
    it with whole-centisecond frame delays, :mod:`airship_gym.render.timing`: 2 at the 100 Hz
    default; ``metadata["render_every"]``, ``metadata["render_speedup"]`` = 1).
    ``airship_gym.render.figure_frame(env)`` draws the same state as a matplotlib figure.

    (1) Actuator randomization for training: each reset draws, per input, s ~ log-uniform
    (low, high) and shrinks that input's bounds toward the hover trim, ``bounds = trim +
    s (bounds - trim)`` (``action_scale=None``: the action map follows them); 0 < low <=
    high <= 1. The episode's bounds are in :attr:`task` (``u1_low`` .. ``u2_high``). A
    baseline reads the bounds when it is built: the evaluator's ``run_episode`` and the
    residual wrapper (:mod:`train.run.residual`) resync it after every reset
    (``sync_actuators``).

    Default ``substeps = 1``: against DOP853 (rtol 1e-10) over the 120 s closed loop the RK4
    state stays within 2e-10 relative. Default input bounds: the paper's controller (eqs 13,
    27, 29, 31; LQR gain of sec 3; eta_d = 0; both readings of the k1/k2 assignment; Sim 1 and
    Sim 2; eps in 0.2..0.8) needs ``u1`` in [-0.26, 2.89] (negative thrust right after the
    Sim-2 jump with eq (27) as printed) and ``|u2| <= 6.2`` (2.0 at eps = 0.5), so the bounds
    leave margin and the nominal controller never saturates. Pass ``u1_bounds=(0, 4)`` for a
    physical non-negative thrust.

    Every argument is checked at construction against the table above (its declaration,
    :data:`airship_gym.tasks.pvtol_arguments.ARGUMENTS`; the rules of
    :mod:`airship_gym.validation`): a wrong type raises ``TypeError``, a non-finite or
    out-of-range value ``ValueError``, each naming the field and its range; an unknown name
    raises ``TypeError``. Besides: ``control_period`` and ``preview_period`` are multiples of
    ``dt``; ``episode_duration`` is a multiple of ``control_period`` and at most 1e6 steps of
    ``dt`` (bounds the gust path drawn at reset: 16 bytes a step); ``start_time_range`` holds
    a multiple of ``control_period``; ``u1_bounds`` / ``u2_bounds`` contain the hover trim.
    The start (``initial_state`` with the worst ``initial_state_noise``, or
    ``options["initial_state"]``) must lie within ``max_position_error`` of the reference,
    with ``|phi| < max_abs_phi`` and every ``|x_i| <= 1e6`` (not diverged): so every
    observation is finite and inside the observation space. ``reset`` refuses option keys
    other than ``initial_state``; ``step`` takes an action of shape ``(2,)`` only (``(1, 2)``
    raises).

    (2) ``start_time_range`` (training: many short episodes from different parts of the
    reference) is described under Starting State.

    (3) Realistic plant (:mod:`airship_gym.realism`; every argument off by default, the
    plant then is the ideal one bit for bit). Sensors: the policy's observation is built
    from the measured state (``info["measured_state"]``): the true state of
    ``sensor_delay`` ago, sampled every ``sensor_period``, plus a bias drawn each reset
    (std ``sensor_bias``) and white noise (std ``sensor_noise``), per channel
    ``(y, y', z, z', phi, phi')`` in the normalized units (a length unit is ``g (1 s)^2 =
    9.81 m``, a speed unit 9.81 m/s). Reward, termination, ``info["state"]`` and every
    metric use the true state. Actuators: each command passes a transport delay
    (``actuator_delay``), a rate limit (``actuator_rate_limit``) and a first-order lag
    (``actuator_time_constant``) before the saturation-free plant receives it
    (``info["applied_control"]``, the input's mean over the last plant step). Model error:
    each reset draws the plant's eps and the effectiveness of ``u1`` and ``u2`` as nominal
    times ``1 + model_error U(-1, 1)`` (:attr:`model_factors`, :attr:`plant_epsilon`);
    :attr:`epsilon` and :attr:`task` stay nominal, and they are what a baseline reads.
    The ``*_range`` forms draw per episode. Draws come after the ones above, from the
    reset's generator (sensor noise from a generator seeded by it): the same seed gives the
    same episode, and without sensor noise the noise draws change nothing.
    :data:`~airship_gym.tasks.pvtol_arguments.REALISTIC` is the realistic preset of the
    ``realistic`` suite: a motion-capture system at 100 Hz (position 1 mm, attitude
    0.3 deg, 20 ms latency: Vicon and OptiTrack specify sub-millimetre position noise and
    2-10 ms system latency; velocities by differencing, 1 cm/s), a MEMS rate gyro
    (InvenSense MPU-6000: rate noise density 0.005 deg/s/sqrt(Hz), 0.1 deg/s at 100 Hz;
    bias 0.3 deg/s per flight), electric rotors (20-50 ms time constant of small
    multirotor motors, 10 ms command latency, thrust-to-weight rate 50 /s, roll
    acceleration rate 1000 rad/s^3) and +-10 % on eps and on the thrust and roll-moment
    effectiveness (the spread of identified multirotor thrust and drag coefficients).

    ## Vectorized environment

    ``gym.make_vec("airship_gym/PVTOLTrack-v0", num_envs=1024,
    vectorization_mode="vector_entry_point", domain_randomization={"epsilon": (0.3, 0.7)})``
    steps all envs in one compiled pass over the same task functions
    (:class:`~airship_gym.envs.pvtol_track_vector.PVTOLTrackVectorEnv`, per-env
    conditions); ``vectorization_mode="sync"`` / ``"async"`` also work (the env
    pickles).

    ## Version History

    * v0 (unreleased, changed in place): the observation holds the tracking situation (errors,
      attitude, feedforward, a preview of the reference) instead of the clock, the reference
      phase, rate and radius (was ``Box((14,))`` with ``t / episode_duration`` last); the
      reward gained the exponential kernel ``reward_tolerance``; ``control_period``,
      ``start_time_range``, ``preview_steps``, ``preview_period``, ``action_scale`` added;
      metrics sampled at every plant step; ``epsilon_range`` and ``bounds_scale_range``
      (randomized plants and actuators for training) added. Initial version before that.
    """

    metadata: ClassVar[dict[str, Any]] = {"render_modes": ["rgb_array", "human"], "render_fps": 50,
                                          "render_every": 2, "render_speedup": 1}
    ARGUMENTS: ClassVar[ArgumentTable] = ARGUMENTS

    def __init__(self, *, render_mode: str | None = None, render_every: int | None = None,
                 **arguments: Any) -> None:
        """See the Arguments table (:data:`~airship_gym.tasks.pvtol_arguments.ARGUMENTS`)."""
        self.arguments = a = ARGUMENTS.parse(arguments, type(self).__name__)
        """The checked arguments (:data:`~airship_gym.tasks.pvtol_arguments.ARGUMENTS`)."""
        self.epsilon = a["epsilon"]
        self.epsilon_range = a["epsilon_range"]
        self.bounds_scale_range = a["bounds_scale_range"]
        reference = a["reference"]
        ref_fields = {k: a[k] for k in ("radius", "omega")}
        if reference == "maneuver":
            ref_fields |= {k: a[k] for k in ("switch_time", "radius2", "omega2",
                                               "continuous_phase")}
        self.reference_name = reference
        self.reference = make_reference(reference, **ref_fields)

        self.dt, self.substeps = a["dt"], a["substeps"]
        self.hold = 1 if a["control_period"] is None else multiple_of(
            "control_period", a["control_period"], self.dt, "dt")
        self.control_period = self.hold * self.dt
        self.episode_duration = a["episode_duration"]
        check_episode_steps("episode_duration / dt", self.episode_duration / self.dt)
        self.n_steps = multiple_of("episode_duration", self.episode_duration,
                                   self.control_period, "control_period")
        self.n_plant_steps = self.n_steps * self.hold
        self.start_steps: tuple[int, int] | None = None
        if a["start_time_range"] is not None:
            low, high = a["start_time_range"]
            self.start_steps = (math.ceil(low / self.control_period - 1e-9) * self.hold,
                                math.floor(high / self.control_period + 1e-9) * self.hold)
            if self.start_steps[0] > self.start_steps[1]:
                raise ValueError(f"start_time_range {(low, high)} holds no control instant "
                                 f"(multiples of control_period={self.control_period})")
        self.preview_steps = a["preview_steps"]
        self.preview_stride = multiple_of("preview_period", a["preview_period"], self.dt, "dt")
        self.preview_period = self.preview_stride * self.dt
        self.reward_tolerance = a["reward_tolerance"]

        self.u1_bounds, self.u2_bounds = a["u1_bounds"], a["u2_bounds"]
        self.action_scale: tuple[float, float] | None = a["action_scale"]
        for name, (low, high), trim in (
            ("u1_bounds", self.u1_bounds, HOVER_CONTROL[0]),
            ("u2_bounds", self.u2_bounds, HOVER_CONTROL[1]),
        ):
            if not low < trim < high:
                raise ValueError(
                    f"{name} must satisfy low < {trim} < high (contain the hover trim), "
                    f"got {(low, high)}"
                )
        self.disturbance = ForceDisturbance(
            constant=a["disturbance_constant"], gust_intensity=a["gust_intensity"],
            gust_time_constant=a["gust_time_constant"])
        self.max_position_error, self.max_abs_phi = a["max_position_error"], a["max_abs_phi"]
        self.initial_state = a["initial_state"]
        self.initial_state_noise: tuple[float, ...] | None = a["initial_state_noise"]
        check_start("initial_state", self.initial_state, self.initial_state_noise, self.reference,
                    self.max_position_error, self.max_abs_phi)

        self.render_mode = check_choice("render_mode", render_mode, (None, *RENDER_MODES))
        self.metadata = render_metadata(type(self).metadata, self.control_period,
                                        type(self).metadata["render_speedup"], render_every)
        self._renderer = None if render_mode is None else Renderer(
            PVTOLScene, render_mode, self.metadata, "airship_gym PVTOLTrack")

        self.action_space = spaces.Box(-1.0, 1.0, shape=(2,), dtype=np.float32)
        segments = [(self.reference.radius, self.reference.omega)]
        if reference == "maneuver":
            segments.append((self.reference.radius2, self.reference.omega2))
        acc = max(r * w * w for r, w in segments)
        rate = task.DIVERGENCE_LIMIT  # non-diverged states are below it (see step)
        vel = rate + max(r * w for r, w in segments)
        e = self.max_position_error
        self.preview_bound = e + 2.0 * max(r for r, _ in segments)
        high = np.array([e, e, vel, vel, 1, 1, rate, acc, acc]
                        + [self.preview_bound] * (2 * self.preview_steps), dtype=np.float32)
        self.observation_space = spaces.Box(-high, high, dtype=np.float32)
        self.reference_parameters = task.reference_parameters(self.reference)
        self.plant = RealisticPlant.from_arguments(a, self.dt, len(STATE_NAMES),
                                                   len(INPUT_NAMES), len(MODEL_PARAMETERS))
        """The realistic plant (sensors, actuators, model error; off by default)."""
        self._plant_row, self.model_factors = self.plant.nominal()
        self._plant_state = self.plant.start(self._plant_row, self.initial_state, HOVER_CONTROL)
        self._noise_rng: np.random.Generator | None = None
        self._plant_active = self.plant.active
        self._ideal_start_rows = (self._plant_row[None], self._plant_state[None], NO_NOISE[None])
        self.task = self._make_task(self.epsilon)

        self.state: tuple[float, ...] = self.initial_state
        self._phi_trig: tuple[float, float, float] = (math.nan, 0.0, 1.0)  # phi, sin, cos
        self.time = 0.0
        self._step_count = 0
        self._table: np.ndarray = NO_TABLE  # the reference table, set at reset
        self._refs = reference_rows(self.reference_parameters)
        self._base = 0  # the episode's start plant step
        self._disturbance_path: np.ndarray = NO_DISTURBANCE
        self._last_obs: np.ndarray | None = None
        self._episode_over = False
        self._trace: list[tuple[float, float]] = []

    # ----------------------------------------------------------------- validation
    def _make_task(self, epsilon: float, bounds_scale: tuple[float, float] = (1.0, 1.0)
                   ) -> task.PVTOLTask:
        """The step's constants (:class:`~airship_gym.tasks.pvtol.PVTOLTask`) for plant
        ``epsilon``, each input's bounds shrunk toward the hover trim by ``bounds_scale``."""
        return task.task_record(
            self.arguments, epsilon=float(epsilon), hold=self.hold, n_steps=self.n_steps,
            preview_stride=self.preview_stride, preview_bound=self.preview_bound,
            **task.actuator_fields(self.u1_bounds, self.u2_bounds, self.action_scale,
                                   bounds_scale))

    @property
    def task(self) -> task.PVTOLTask:
        """The step's constants (:class:`airship_gym.tasks.pvtol.PVTOLTask`)."""
        return self._task

    @task.setter
    def task(self, value: task.PVTOLTask) -> None:
        """The nominal record (what a baseline may read); the compiled step receives it
        with the episode's plant eps (``model_error``)."""
        self._task = value
        eps = value.epsilon * self.model_factors[0]
        self._task_fields = tuple(value if eps == value.epsilon else value._replace(epsilon=eps))

    @property
    def plant_epsilon(self) -> float:
        """The eps the episode's plant flies with (``epsilon`` times its model-error
        factor)."""
        return self._task_fields[task.PVTOLTask._fields.index("epsilon")]

    @property
    def table_rows(self) -> int:
        """Plant steps the reference table covers: the latest start, the episode and the
        preview beyond its end."""
        latest = 0 if self.start_steps is None else self.start_steps[1]
        return latest + self.n_plant_steps + self.preview_steps * self.preview_stride + 1

    @property
    def observation_size(self) -> int:
        return task.STATE_OBSERVATION_SIZE + 2 * self.preview_steps

    # ------------------------------------------------------------ action mapping
    def action_to_control(self, action: np.ndarray) -> np.ndarray:
        """Normalized action(s) ``(..., 2)`` to physical ``(u1, u2)``; clips to [-1, 1] first
        (:func:`~airship_gym.tasks.pvtol.control_from_action` per action)."""
        a = np.clip(np.asarray(action, dtype=np.float64), -1.0, 1.0)
        rows = [task.control_from_action(a1, a2, self.task) for a1, a2 in a.reshape(-1, 2)]
        return np.array(rows, dtype=np.float64).reshape(a.shape)

    def control_to_action(self, control: np.ndarray) -> np.ndarray:
        """Inverse of :meth:`action_to_control` for ``(..., 2)`` inputs within the bounds,
        clipped to [-1, 1] (:func:`~airship_gym.tasks.pvtol.action_from_control` per row, as
        scalar Python: a baseline maps one control per step, ~1 us)."""
        u = np.asarray(control, dtype=np.float64)
        rows = [_action_from_control(u1, u2, self.task) for u1, u2 in u.reshape(-1, 2).tolist()]
        return np.array(rows, dtype=np.float64).reshape(u.shape)

    # ---------------------------------------------------------------- core loop
    def _info(self, buf: np.ndarray, diverged: bool, path: np.ndarray) -> StepInfo:
        """The step's info from the 20 floats the task step wrote (fresh views each step) and
        the ``(e_y, e_z, phi)`` rows of its plant steps (``path`` (hold, 3), the metrics'
        samples; NaN rows for the plant steps after a loss). On the ideal plant the measured
        state is the state and the applied control the control (the same views)."""
        read = _READ_INFO if self._plant_active else _READ_IDEAL_INFO
        return read(buf, self.time, self.state[4], diverged, path)

    def reset(
        self, *, seed: int | None = None, options: dict[str, Any] | None = None
    ) -> tuple[np.ndarray, dict[str, Any]]:
        """Start an episode; ``options={"initial_state": x0}`` overrides the initial state."""
        super().reset(seed=check_seed("seed", seed))
        x0 = self.initial_state
        options = check_options(options, ("initial_state",))
        if "initial_state" in options:
            x0 = check_state("options['initial_state']", options["initial_state"],
                             STATE_NAMES, STATE_BOUND)
            check_start("options['initial_state']", x0, self.initial_state_noise, self.reference,
                        self.max_position_error, self.max_abs_phi)
        x0, path, self._base = task.draw_episode_start(
            self.np_random, x0, self.initial_state_noise, self.disturbance,
            self.n_plant_steps, self.dt, self.start_steps, self.hold,
        )
        self.state = task.start_offset(x0, self.reference, self._base * self.dt)
        self._disturbance_path = NO_DISTURBANCE if path is None else np.ascontiguousarray(path)
        if self.epsilon_range is not None:  # after the start draws: their streams stay as is
            self.epsilon = float(self.np_random.uniform(*self.epsilon_range))
        if self.bounds_scale_range is not None:  # after eps: its stream stays as is
            low, high = np.log(self.bounds_scale_range)
            scale = tuple(np.exp(self.np_random.uniform(low, high, size=2)).tolist())
            self.task = self._make_task(self.epsilon, scale)
        elif self.epsilon_range is not None:
            self.task = self._make_task(self.epsilon)
        if self._plant_active:  # after every draw above: their streams stay as is
            self._start_plant()
        self.time = self._base * self.dt
        self._step_count = 0
        self._table = shared_reference_table(self.table_rows, self.dt, self.reference_parameters)
        obs = np.empty((1, self.observation_size), dtype=np.float32)
        sin_cos = np.empty((2, 1))
        buf = np.empty((1, task.INFO_SIZE))
        rows = ((self._plant_row[None], self._plant_state[None], self._noise()[None])
                if self._plant_active else self._ideal_start_rows)
        task.observe_rows(np.array([self.state]), np.array([self._base]), self.task,
                          self._table, self._refs, obs, sin_cos, buf, *rows)
        self._phi_trig = (self.state[4], sin_cos[0, 0], sin_cos[1, 0])
        self._last_obs = obs = obs[0]
        self._episode_over = False
        if self.render_mode is not None:
            self._trace = [(self.state[0], self.state[2])]
            if self.render_mode == "human":
                self.render()
        return obs, self._info(buf[0], False, np.full((self.hold, task.PATH_SIZE), np.nan))

    def step(
        self, action: np.ndarray
    ) -> tuple[np.ndarray, float, bool, bool, dict[str, Any]]:
        """One control period (:func:`airship_gym.tasks.pvtol.single_step`)."""
        if self._last_obs is None:
            raise RuntimeError("call reset() before step()")
        if self._episode_over:
            raise RuntimeError(EPISODE_OVER)
        a1, a2 = check_action(action, 2)
        k = self._step_count
        x = self.state
        phi_kept, s, c = self._phi_trig
        if type(x) is not tuple or phi_kept != x[4]:  # a state set from outside
            x = tuple(map(float, x))  # (the step is compiled for a tuple of floats)
            s, c = math.sin(x[4]), math.cos(x[4])
        if self._plant_active:
            x, s, c, reward, terminated, truncated, finite, taken, obs, buf, path = (
                task.realistic_single_step(
                    x, s, c, a1, a2, k, self._base, self._task_fields, self._disturbance_path,
                    self._table, self._refs, self._plant_row, self._plant_state, self._noise()))
        else:
            x, s, c, reward, terminated, truncated, finite, taken, obs, buf, path = (
                task.single_step(x, s, c, a1, a2, k, self._base, self._task_fields,
                                 self._disturbance_path, self._table, self._refs))
        self.time = (self._base + k * self.hold + taken) * self.dt
        k += 1
        self._step_count = k
        if finite:
            self.state = x
            self._phi_trig = (x[4], s, c)
            self._last_obs = obs
        else:  # the last finite state and observation
            obs = self._last_obs
        self._episode_over = terminated or truncated
        if self.render_mode is not None:
            self._trace.append((x[0], x[2]))
            if self.render_mode == "human":
                self.render()
        return obs, reward, terminated, truncated, self._info(buf, not finite, path)

    def _start_plant(self) -> None:
        """The episode's realistic plant: its draws (:meth:`RealisticPlant.draw`, from the
        reset's generator), the plant eps and input gains of the model error, fresh rings
        and, with sensor noise, the noise generator (seeded from the reset's generator)."""
        self._plant_row, self.model_factors = self.plant.draw(self.np_random)
        self.plant.set_input_gains(self._plant_row, self.model_factors[1:])
        self.task = self._task  # the plant eps of the new factors
        self._plant_state = self.plant.start(self._plant_row, self.state, HOVER_CONTROL)
        if self.plant.noisy:
            self._noise_rng = np.random.default_rng(int(self.np_random.integers(2**63)))

    def _noise(self) -> np.ndarray:
        """Standard normals for one measurement (none without sensor noise)."""
        if self._noise_rng is None:
            return NO_NOISE
        return self._noise_rng.standard_normal(len(STATE_NAMES))

    # ----------------------------------------------------------------- metrics
    def episode_metrics(
        self,
        infos: Sequence[dict[str, Any]],
        actions: np.ndarray,
        rewards: np.ndarray,
        window: tuple[float, float] | None = None,
    ) -> dict[str, float | bool]:
        """Shared PVTOL metrics (:func:`airship_gym.metrics.summarize_pvtol_episode`),
        sampled at every plant step (``info["plant_path"]``), whatever the control period;
        each action counts once per plant step it was held."""
        times, samples, held = plant_samples(infos, self.dt)
        acts = np.repeat(np.asarray(actions, dtype=float).reshape(len(infos), -1), held, axis=0)
        return metrics.summarize_pvtol_episode(
            times, samples[:, 0], samples[:, 1], samples[:, 2], acts, np.asarray(rewards),
            any(bool(i["diverged"]) for i in infos), window,
        )

    # ---------------------------------------------------------------- rendering
    def render(self) -> np.ndarray | None:
        """``rgb_array``: an (H, W, 3) uint8 frame; ``human``: update the window (every
        ``render_every``-th step)."""
        return render_env(self, self._renderer, self._step_count, bool(self._trace))

    def close(self) -> None:
        if self._renderer is not None:
            self._renderer.close()


declare_constructor(PVTOLTrackEnv, ARGUMENTS, " (2)")
