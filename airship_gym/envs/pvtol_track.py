"""PVTOL trajectory tracking env (Zhu & Chen 2019, Acta Automatica Sinica 45(6)).

A thin Gymnasium layer over the task of :mod:`airship_gym.tasks.pvtol` (every rule of the
episode, compiled once): this module holds the arguments and their validation, the spaces,
the episode bookkeeping, the info dict and the rendering.
"""

from __future__ import annotations

import functools
import math
from collections.abc import Sequence
from typing import Any, ClassVar

import gymnasium as gym
import numpy as np
from gymnasium import spaces

from airship_gym import metrics
from airship_gym.envs.step_info import StepInfo
from airship_gym.jit import python_function
from airship_gym.pvtol.disturbance import ForceDisturbance
from airship_gym.pvtol.dynamics import HOVER_CONTROL
from airship_gym.pvtol.references import REFERENCES, make_reference
from airship_gym.tasks import pvtol as task
from airship_gym.validation import (
    EPISODE_OVER,
    MAX_SUBSTEPS,
    check_action,
    check_choice,
    check_episode_steps,
    check_int,
    check_interval,
    check_interval_closed,
    check_nonnegative,
    check_options,
    check_positive,
    check_range,
    check_seed,
    check_state,
    check_vector,
    multiple_of,
)

PAPER_INITIAL_STATE = (1.5, 0.0, -0.5, 0.2, 0.28, 0.0)
"""x(0) of the paper's simulations (sec 3)."""
STATE_NAMES = ("y", "y'", "z", "z'", "phi", "phi'")
STATE_BOUND = task.DIVERGENCE_LIMIT
"""Bound on |x_i| of a start state (``initial_state`` plus the worst ``initial_state_noise``,
or ``options["initial_state"]``): a start is not diverged already (1e6, normalized units)."""

_action_from_control = python_function(task.action_from_control)
"""The action map's inverse as Python (the baselines' one control a step: no dispatch)."""

_NO_TABLE = np.zeros((0, task.REFERENCE_TERMS))
"""The reference "table" of an episode too long for one: the steps evaluate the terms."""

NO_DISTURBANCE = np.zeros((0, 2))
"""The disturbance path of an episode without one."""

DEFAULT_PREVIEW_STEPS = 10
DEFAULT_PREVIEW_PERIOD = 0.2
DEFAULT_REWARD_TOLERANCE = 0.05
MAX_PREVIEW_STEPS = 100

POLICY_INTERFACE = ("control_period", "preview_steps", "preview_period", "action_scale")
"""Arguments that define what a policy sees and how often it acts: a learned policy is
scored with the values it was trained with (:func:`airship_gym.comparison.policy_env_kwargs`),
whatever the suite's condition."""


@functools.lru_cache(maxsize=8)
def shared_reference_table(
    n_rows: int, dt: float, reference: task.ReferenceParameters
) -> np.ndarray:
    """:func:`~airship_gym.tasks.pvtol.reference_table`, read-only and shared by the envs
    with the same reference; an empty table beyond ``MAX_TABLE_STEPS``."""
    if n_rows > task.MAX_TABLE_STEPS:
        return _NO_TABLE
    table = task.reference_table(n_rows, dt, reference)
    table.flags.writeable = False
    return table


def reference_rows(reference: task.ReferenceParameters, n: int = 1) -> np.ndarray:
    """``n`` rows (n, 6) of a reference's parameters (the steps' per-env references)."""
    return np.tile(np.array(reference, dtype=float), (n, 1))


def plant_samples(
    infos: Sequence[dict[str, Any]], dt: float
) -> tuple[np.ndarray, np.ndarray, np.ndarray]:
    """Times (m,), ``(e_y, e_z, phi)`` rows (m, 3) of every plant step of an episode's step
    infos (the finite rows of ``info["plant_path"]``), and the number of plant steps of each
    step (a step without any counts as one sample, at ``info["time"]``)."""
    times, rows, held = [], [], []
    for info in infos:
        path = info.get("plant_path")
        if path is not None:
            path = np.asarray(path, dtype=float)
            path = path[np.isfinite(path[:, 0])]
        if path is None or len(path) == 0:
            e = info["tracking_error"]
            times.append(float(info["time"]))
            rows.append((float(e[0]), float(e[1]), float(info["phi"])))
            held.append(1)
            continue
        n = len(path)
        end = float(info["time"])
        times.extend(end - (n - 1 - m) * dt for m in range(n))
        rows.extend(map(tuple, np.asarray(path, dtype=float).tolist()))
        held.append(n)
    return (np.array(times, dtype=float), np.array(rows, dtype=float).reshape(-1, 3),
            np.array(held, dtype=int))


def plane_trajectory(
    infos: Sequence[dict[str, Any]],
) -> tuple[np.ndarray, np.ndarray, tuple[str, str], bool]:
    """The comparison plot of an episode: flown ``(y, z)`` over the reference ``(y_d, z_d)``
    (equal axes)."""
    actual = np.array([(i["state"][0], i["state"][2]) for i in infos], dtype=float)
    return actual, np.array([i["reference"] for i in infos], dtype=float), ("y", "z"), True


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

    | parameter                | type         | default     | description                         |
    |--------------------------|--------------|-------------|-------------------------------------|
    | ``epsilon``              | float > 0    | 0.5         | coupling eps of eq (5)              |
    | ``epsilon_range``        | (low, high)  | None        | draw eps ~ U(low, high) each reset  |
    | ``reference``            | str          | "circle"    | "circle" Sim 1, "maneuver" Sim 2   |
    | ``radius``               | float > 0    | 1.0         | circle radius R                     |
    | ``omega``                | float > 0    | 0.1         | circle rate [rad/s]                 |
    | ``switch_time``          | float >= 0   | 60.0        | maneuver switch instant [s]         |
    | ``radius2``              | float > 0    | 1.2         | radius after the switch             |
    | ``omega2``               | float > 0    | 0.2         | rate after the switch [rad/s]       |
    | ``continuous_phase``     | bool         | False       | 2nd circle starts at 1st's phase    |
    | ``initial_state``        | 6 floats     | paper x(0)  | (y, y', z, z', phi, phi')           |
    | ``initial_state_noise``  | 6 floats >=0 | None        | uniform half-widths per component   |
    | ``dt``                   | float > 0    | 0.01        | plant (integration) step [s]        |
    | ``substeps``             | int >= 1     | 1           | RK4 steps per plant step            |
    | ``control_period``       | float > 0    | ``dt``      | action hold, a multiple of ``dt``   |
    | ``episode_duration``     | float > 0    | 120.0       | multiple of ``control_period`` [s]  |
    | ``start_time_range``     | (low, high)  | None        | random episode start time [s]       |
    | ``preview_steps``        | int >= 0     | 10          | future reference points observed    |
    | ``preview_period``       | float > 0    | 0.2         | their spacing, a multiple of ``dt`` |
    | ``reward_tolerance``     | float >= 0   | 0.05        | reward kernel width (0: none)       |
    | ``u1_bounds``            | (low, high)  | (-1.0, 4.0) | thrust/weight range, contains 1     |
    | ``u2_bounds``            | (low, high)  | (-10, 10)   | roll accel. [rad/s^2], contains 0   |
    | ``action_scale``         | 2 floats > 0 | None        | ``u - trim`` at ``a = +-1``         |
    | ``bounds_scale_range``   | (low, high)  | None        | random input bounds each reset (1)  |
    | ``disturbance_constant`` | 2 floats     | (0, 0)      | constant (d_y, d_z) [g]             |
    | ``gust_intensity``       | float >= 0   | 0.0         | stationary std of OU gusts [g]      |
    | ``gust_time_constant``   | float > 0    | 1.0         | gust correlation time [s]           |
    | ``max_position_error``   | float > 0    | 5.0         | loss limit on ``||e||``             |
    | ``max_abs_phi``          | (0, pi]      | pi/2        | loss limit on ``|phi|`` [rad]       |
    | ``render_mode``          | str or None  | None        | "rgb_array" or "human"              |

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

    Every argument is checked at construction (:mod:`airship_gym.validation`, the same rules
    in every env): numbers are int/float (a bool or a string raises ``TypeError``), int fields
    take ints only (``substeps=2.0`` raises), sequences are lists/tuples/arrays (never a
    string); a non-finite or out-of-range value raises ``ValueError`` naming the field and its
    range. Ranges: ``epsilon`` (0, 10] (``epsilon_range`` 0 < low <= high <= 10);
    ``radius``, ``radius2`` (0, 100]; ``omega``, ``omega2`` (0, 10] rad/s; ``switch_time``
    [0, 1e6]; ``dt`` (0, 1]; ``substeps`` 1..1000; ``control_period`` (0, 10] and
    ``preview_period`` (0, 100], each a multiple of ``dt``; ``episode_duration`` (0, 1e6], a
    multiple of ``control_period``, and at most 1e6 steps of ``dt`` (bounds the gust path
    drawn at reset: 16 bytes a step); ``start_time_range`` 0 <= low <= high <= 1e6, holding a
    multiple of ``control_period``; ``preview_steps`` 0..100; ``reward_tolerance`` [0, 100];
    ``action_scale`` (0, 100] each;
    ``u1_bounds``, ``u2_bounds`` inside [-100, 100]; ``disturbance_constant`` [-10, 10] each;
    ``gust_intensity`` [0, 10]; ``gust_time_constant`` (0, 1e4]; ``max_position_error``
    (0, 1000]; ``max_abs_phi`` (0, pi]. The start (``initial_state`` with the worst
    ``initial_state_noise``, or ``options["initial_state"]``) must lie within
    ``max_position_error`` of the reference, with ``|phi| < max_abs_phi`` and every
    ``|x_i| <= 1e6`` (not diverged): so every observation is finite and inside the
    observation space. ``reset`` refuses option keys other than ``initial_state``; ``step``
    takes an action of shape ``(2,)`` only (``(1, 2)`` raises).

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

    metadata: ClassVar[dict[str, Any]] = {"render_modes": ["rgb_array", "human"], "render_fps": 30}

    def __init__(
        self,
        epsilon: float = 0.5,
        epsilon_range: Sequence[float] | None = None,
        reference: str = "circle",
        radius: float = 1.0,
        omega: float = 0.1,
        switch_time: float = 60.0,
        radius2: float = 1.2,
        omega2: float = 0.2,
        continuous_phase: bool = False,
        initial_state: Sequence[float] = PAPER_INITIAL_STATE,
        initial_state_noise: Sequence[float] | None = None,
        dt: float = 0.01,
        substeps: int = 1,
        control_period: float | None = None,
        episode_duration: float = 120.0,
        start_time_range: Sequence[float] | None = None,
        preview_steps: int = DEFAULT_PREVIEW_STEPS,
        preview_period: float = DEFAULT_PREVIEW_PERIOD,
        reward_tolerance: float = DEFAULT_REWARD_TOLERANCE,
        u1_bounds: Sequence[float] = (-1.0, 4.0),
        u2_bounds: Sequence[float] = (-10.0, 10.0),
        action_scale: Sequence[float] | None = None,
        bounds_scale_range: Sequence[float] | None = None,
        disturbance_constant: Sequence[float] = (0.0, 0.0),
        gust_intensity: float = 0.0,
        gust_time_constant: float = 1.0,
        max_position_error: float = 5.0,
        max_abs_phi: float = math.pi / 2,
        render_mode: str | None = None,
    ) -> None:
        self.epsilon = check_range("epsilon", epsilon, 0.0, 10.0, open_low=True)
        self.epsilon_range = None if epsilon_range is None else (
            self._check_positive_interval("epsilon_range", epsilon_range, 10.0))
        self.bounds_scale_range = None if bounds_scale_range is None else (
            self._check_positive_interval("bounds_scale_range", bounds_scale_range, 1.0))
        check_choice("reference", reference, list(REFERENCES))
        if not isinstance(continuous_phase, (bool, np.bool_)):
            raise ValueError(f"continuous_phase must be a bool, got {continuous_phase!r}")
        ref_fields: dict[str, Any] = {
            "radius": check_range("radius", radius, 0.0, 100.0, open_low=True),
            "omega": check_range("omega", omega, 0.0, 10.0, open_low=True),
        }
        maneuver_fields = {
            "switch_time": check_range("switch_time", switch_time, 0.0, 1e6),
            "radius2": check_range("radius2", radius2, 0.0, 100.0, open_low=True),
            "omega2": check_range("omega2", omega2, 0.0, 10.0, open_low=True),
            "continuous_phase": bool(continuous_phase),
        }
        if reference == "maneuver":
            ref_fields.update(maneuver_fields)
        self.reference_name = reference
        self.reference = make_reference(reference, **ref_fields)

        self.dt = check_range("dt", dt, 0.0, 1.0, open_low=True)
        self.substeps = check_int("substeps", substeps, 1, MAX_SUBSTEPS)
        self.hold = 1 if control_period is None else multiple_of(
            "control_period", check_range("control_period", control_period, 0.0, 10.0,
                                          open_low=True), self.dt, "dt")
        self.control_period = self.hold * self.dt
        self.episode_duration = check_range("episode_duration", episode_duration, 0.0, 1e6,
                                            open_low=True)
        check_episode_steps("episode_duration / dt", self.episode_duration / self.dt)
        self.n_steps = multiple_of("episode_duration", episode_duration, self.control_period,
                                   "control_period")
        self.n_plant_steps = self.n_steps * self.hold
        self.start_steps: tuple[int, int] | None = None
        if start_time_range is not None:
            low, high = check_interval_closed("start_time_range", start_time_range)
            if not 0.0 <= low <= high <= 1e6:
                raise ValueError(f"start_time_range must satisfy 0 <= low <= high <= 1e6, "
                                 f"got {(low, high)}")
            self.start_steps = (math.ceil(low / self.control_period - 1e-9) * self.hold,
                                math.floor(high / self.control_period + 1e-9) * self.hold)
            if self.start_steps[0] > self.start_steps[1]:
                raise ValueError(f"start_time_range {(low, high)} holds no control instant "
                                 f"(multiples of control_period={self.control_period})")
        self.preview_steps = check_int("preview_steps", preview_steps, 0, MAX_PREVIEW_STEPS)
        self.preview_stride = multiple_of(
            "preview_period", check_range("preview_period", preview_period, 0.0, 100.0,
                                          open_low=True), self.dt, "dt")
        self.preview_period = self.preview_stride * self.dt
        self.reward_tolerance = check_range("reward_tolerance", reward_tolerance, 0.0, 100.0)

        self.u1_bounds = check_interval("u1_bounds", u1_bounds, 100.0)
        self.u2_bounds = check_interval("u2_bounds", u2_bounds, 100.0)
        self.action_scale: tuple[float, float] | None = None
        if action_scale is not None:
            scale = check_vector("action_scale", action_scale, 2, 100.0)
            for i, v in enumerate(scale):
                check_positive(f"action_scale[{i}]", v)
            self.action_scale = scale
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
            constant=disturbance_constant,  # type: ignore[arg-type]
            gust_intensity=gust_intensity,
            gust_time_constant=gust_time_constant,
        )
        self.max_position_error = check_range("max_position_error", max_position_error, 0.0,
                                              1000.0, open_low=True)
        check_positive("max_abs_phi", max_abs_phi)
        self.max_abs_phi = check_range("max_abs_phi", max_abs_phi, 0.0, math.pi)

        self.initial_state = check_vector("initial_state", initial_state, 6, STATE_BOUND)
        if initial_state_noise is None:
            self.initial_state_noise: tuple[float, ...] | None = None
        else:
            noise = check_vector("initial_state_noise", initial_state_noise, 6, STATE_BOUND)
            for i, w in enumerate(noise):
                check_nonnegative(f"initial_state_noise[{i}]", w)
            self.initial_state_noise = noise
        self._check_start("initial_state", self.initial_state, self.initial_state_noise)

        if render_mode is not None:
            check_choice("render_mode", render_mode, self.metadata["render_modes"])
        self.render_mode = render_mode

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
        self.task = self._make_task(self.epsilon)

        self.state: tuple[float, ...] = self.initial_state
        self._phi_trig: tuple[float, float, float] = (math.nan, 0.0, 1.0)  # phi, sin, cos
        self.time = 0.0
        self._step_count = 0
        self._table: np.ndarray = _NO_TABLE  # the reference table, set at reset
        self._refs = reference_rows(self.reference_parameters)
        self._base = 0  # the episode's start plant step
        self._disturbance_path: np.ndarray = NO_DISTURBANCE
        self._last_obs: np.ndarray | None = None
        self._episode_over = False
        self._trace: list[tuple[float, float]] = []
        self._figure: Any = None
        self._artists: dict[str, Any] = {}

    # ----------------------------------------------------------------- validation
    @staticmethod
    def _check_positive_interval(name: str, value: Sequence[float], upper: float
                                 ) -> tuple[float, float]:
        """``(low, high)`` with ``0 < low <= high <= upper``, or an error naming ``name``."""
        lo, hi = check_vector(name, value, 2)
        if not 0.0 < lo <= hi <= upper:
            raise ValueError(f"{name} must satisfy 0 < low <= high <= {upper:g}, got {(lo, hi)}")
        return lo, hi

    def _check_start(
        self, name: str, x0: tuple[float, ...], noise: tuple[float, ...] | None
    ) -> None:
        """Reject initial states (with the worst noise) that are already lost or beyond
        :data:`STATE_BOUND`."""
        w = noise or (0.0,) * 6
        worst = max(abs(x) + wi for x, wi in zip(x0, w, strict=True))
        if worst > STATE_BOUND:
            raise ValueError(
                f"{name} (with initial_state_noise) must satisfy |x_i| <= {STATE_BOUND:g}, "
                f"worst case {worst:.3g}"
            )
        r = self.reference.sample(0.0)
        ey = abs(x0[0] - r.y[0]) + w[0]
        ez = abs(x0[2] - r.z[0]) + w[2]
        if math.hypot(ey, ez) >= self.max_position_error:
            raise ValueError(
                f"{name} (with initial_state_noise) must start within max_position_error="
                f"{self.max_position_error} of the reference, worst case {math.hypot(ey, ez):.3g}"
            )
        if abs(x0[4]) + w[4] >= self.max_abs_phi:
            raise ValueError(
                f"{name}[4] (phi, with initial_state_noise) must satisfy |phi| < max_abs_phi="
                f"{self.max_abs_phi}, worst case {abs(x0[4]) + w[4]:.3g}"
            )

    def _make_task(self, epsilon: float, bounds_scale: tuple[float, float] = (1.0, 1.0)
                   ) -> task.PVTOLTask:
        """The step's constants (:class:`~airship_gym.tasks.pvtol.PVTOLTask`) for plant
        ``epsilon``, each input's bounds shrunk toward the hover trim by ``bounds_scale``."""
        (low1, high1), (low2, high2) = (
            bounds if s == 1.0 else tuple(trim + s * (b - trim) for b in bounds)  # exact at 1
            for bounds, trim, s in zip((self.u1_bounds, self.u2_bounds), HOVER_CONTROL,
                                       bounds_scale, strict=True))
        if self.action_scale is None:
            scales = (HOVER_CONTROL[0] - low1, high1 - HOVER_CONTROL[0],
                      HOVER_CONTROL[1] - low2, high2 - HOVER_CONTROL[1])
        else:
            s1, s2 = self.action_scale
            scales = (s1, s1, s2, s2)
        return task.PVTOLTask(
            *scales, low1, high1, low2, high2, float(epsilon), self.dt, self.substeps,
            self.hold, self.n_steps,
            self.max_position_error, self.max_abs_phi, self.episode_duration,
            self.reward_tolerance, self.preview_steps, self.preview_stride, self.preview_bound,
        )

    @property
    def task(self) -> task.PVTOLTask:
        """The step's constants (:class:`airship_gym.tasks.pvtol.PVTOLTask`)."""
        return self._task

    @task.setter
    def task(self, value: task.PVTOLTask) -> None:
        self._task = value
        self._task_fields = tuple(value)  # what the compiled step receives (single_step)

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
        """The step's info from the 12 floats the task step wrote (fresh views each step) and
        the ``(e_y, e_z, phi)`` rows of its plant steps (``path`` (hold, 3), the metrics'
        samples; NaN rows for the plant steps after a loss)."""
        return StepInfo({
            "time": self.time, "state": buf[0:6], "reference": buf[6:8],
            "tracking_error": buf[8:10], "control": buf[10:12], "phi": self.state[4],
            "diverged": diverged, "plant_path": path,
        })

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
            self._check_start("options['initial_state']", x0, self.initial_state_noise)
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
        self.time = self._base * self.dt
        self._step_count = 0
        self._table = shared_reference_table(self.table_rows, self.dt, self.reference_parameters)
        obs = np.empty((1, self.observation_size), dtype=np.float32)
        sin_cos = np.empty((2, 1))
        buf = np.empty((1, task.INFO_SIZE))
        task.observe_rows(np.array([self.state]), np.array([self._base]), self.task,
                          self._table, self._refs, obs, sin_cos, buf)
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
        x, s, c, reward, terminated, finite, taken, obs, buf, path = task.single_step(
            x, s, c, a1, a2, k, self._base, self._task_fields, self._disturbance_path, self._table,
            self._refs)
        self.time = (self._base + k * self.hold + taken) * self.dt
        k += 1
        self._step_count = k
        if finite:
            self.state = x
            self._phi_trig = (x[4], s, c)
            self._last_obs = obs
        else:  # the last finite state and observation
            obs = self._last_obs
        truncated = not terminated and k >= self.n_steps
        self._episode_over = terminated or truncated
        if self.render_mode is not None:
            self._trace.append((x[0], x[2]))
            if self.render_mode == "human":
                self.render()
        return obs, reward, terminated, truncated, self._info(buf, not finite, path)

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
    def _draw(self, fig: Any) -> None:
        """Create (first call) or update the artists on ``fig``."""
        y, _, z, _, phi, _ = self.state
        if not self._artists:
            ax = fig.add_subplot(1, 1, 1)
            ref = self.reference
            th = np.linspace(0.0, 2.0 * np.pi, 200)
            radii = [ref.radius] + ([ref.radius2] if self.reference_name == "maneuver" else [])
            for i, rad in enumerate(radii):
                ax.plot(rad * np.cos(th), rad * np.sin(th), "--", color="0.6" if i else "0.4",
                        lw=1, label="reference" if i == 0 else None)
            lim = max(max(radii), abs(self.initial_state[0]), abs(self.initial_state[2])) + 0.8
            ax.set_xlim(-lim, lim)
            ax.set_ylim(-lim, lim)
            ax.set_aspect("equal")
            ax.set_xlabel("y")
            ax.set_ylabel("z")
            (trace,) = ax.plot([], [], "-", color="tab:blue", lw=1.2, label="trace")
            (target,) = ax.plot([], [], "o", color="tab:red", ms=4, label="y_d, z_d")
            (wing,) = ax.plot([], [], "-", color="k", lw=3, solid_capstyle="round")
            thrust = ax.annotate("", xy=(0, 0), xytext=(0, 0),
                                 arrowprops={"arrowstyle": "->", "color": "tab:orange", "lw": 2})
            title = ax.set_title("")
            ax.legend(loc="upper right", fontsize=7)
            self._artists = {"trace": trace, "target": target, "wing": wing,
                             "thrust": thrust, "title": title, "scale": 0.12 * lim}
        art = self._artists
        s = art["scale"]
        # body axes: wing along (cos phi, sin phi), thrust along (-sin phi, cos phi) (eq 5)
        cy, sy = math.cos(phi), math.sin(phi)
        art["wing"].set_data([y - 1.5 * s * cy, y + 1.5 * s * cy],
                             [z - 1.5 * s * sy, z + 1.5 * s * sy])
        art["thrust"].xy = (y - 2.0 * s * sy, z + 2.0 * s * cy)
        art["thrust"].set_position((y, z))
        if self._trace:
            ty, tz = zip(*self._trace, strict=True)
            art["trace"].set_data(ty, tz)
        r = self.reference.sample(self.time)
        art["target"].set_data([r.y[0]], [r.z[0]])
        art["title"].set_text(f"t = {self.time:6.2f} s   phi = {phi:+.3f} rad")

    def render(self) -> np.ndarray | None:
        """``rgb_array``: an (H, W, 3) uint8 frame; ``human``: update a pyplot window."""
        if self.render_mode is None:
            gym.logger.warn("render() called without a render_mode; pass render_mode=...")
            return None
        if self.render_mode == "rgb_array":
            from airship_gym.rendering import agg_figure, figure_to_rgb_array

            if self._figure is None:
                self._figure = agg_figure()
            self._draw(self._figure)
            return figure_to_rgb_array(self._figure)
        import matplotlib.pyplot as plt

        if self._figure is None:
            plt.ion()
            self._figure = plt.figure(figsize=(5, 5))
        self._draw(self._figure)
        self._figure.canvas.draw_idle()
        plt.pause(1.0 / self.metadata["render_fps"])
        return None

    def close(self) -> None:
        if self._figure is not None:
            if self.render_mode == "human":
                import matplotlib.pyplot as plt

                plt.close(self._figure)
            self._figure = None
            self._artists = {}

    def __getstate__(self) -> dict[str, Any]:
        state = self.__dict__.copy()
        state["_figure"] = None  # figures are rebuilt on the next render()
        state["_artists"] = {}
        return state
