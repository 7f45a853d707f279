"""PVTOL trajectory tracking env (Zhu & Chen 2019, Acta Automatica Sinica 45(6)).

A thin Gymnasium layer over :mod:`airship_gym.pvtol.dynamics` (eq 5, RK4 with zero-order-hold
input), :mod:`airship_gym.pvtol.references` (circle, Sim-2 maneuver) and
:mod:`airship_gym.pvtol.disturbance`; the reward comes from :mod:`airship_gym.metrics`.

The task rules (action map, reference terms, observation, loss and divergence tests, episode
start) are module functions written once with plain arithmetic and generic over Python floats
(:data:`FLOAT_OPS`: the single env's Python step; compiled by numba, its one-call step
:mod:`airship_gym.envs.pvtol_track_kernel`) and numpy columns
(:data:`ARRAY_OPS`, :class:`~airship_gym.envs.pvtol_track_vector.PVTOLTrackVectorEnv`), so
both envs execute the same IEEE operations in the same order, like the dynamics module.
"""

from __future__ import annotations

import copy
import functools
import math
from collections.abc import Callable, Sequence
from typing import Any, ClassVar, NamedTuple

import gymnasium as gym
import numpy as np
from gymnasium import spaces

from airship_gym import metrics
from airship_gym.pvtol.disturbance import ForceDisturbance
from airship_gym.pvtol.dynamics import HOVER_CONTROL, rk4_step
from airship_gym.pvtol.references import REFERENCES, make_reference
from airship_gym.validation import (
    EPISODE_OVER,
    check_choice,
    check_interval,
    check_nonnegative,
    check_positive,
    check_range,
    check_vector,
)

PAPER_INITIAL_STATE = (1.5, 0.0, -0.5, 0.2, 0.28, 0.0)
"""x(0) of the paper's simulations (sec 3)."""

_DIVERGENCE_LIMIT = 1e6
"""A state component beyond this magnitude (or non-finite) counts as diverged."""

_NO_DISTURBANCE = (0.0, 0.0)

_MAX_TABLE_STEPS = 200_000
"""Episodes up to this many steps look the reference up in a table (~0.4 kB per step)."""


class StepInfo(dict):
    """A step's ``info`` dict with a fast ``copy.deepcopy``.

    SB3's ``DummyVecEnv`` deep-copies every step's infos; ``copy.deepcopy`` walks a plain
    dict of numpy arrays and floats in Python (~17 calls per PVTOL step, a tenth of PPO's
    time per frame). This copies numeric arrays with ``ndarray.copy`` and shares immutable
    scalars and tuples of them, the same result; anything else (e.g. wrappers' additions)
    goes through ``copy.deepcopy``.
    """

    __slots__ = ()

    def __deepcopy__(self, memo: dict[int, Any]) -> StepInfo:
        out = StepInfo(self)  # shallow; then replace what is not immutable
        memo[id(self)] = out
        immutable = _IMMUTABLE
        for key, value in self.items():
            kind = type(value)
            if kind in immutable:  # most entries: nothing to do
                continue
            if kind is np.ndarray and not value.dtype.hasobject:
                out[key] = value.copy()
            elif not (kind is tuple and immutable.issuperset(map(type, value))):
                out[key] = copy.deepcopy(value, memo)
        return out


_IMMUTABLE = frozenset({float, int, bool, str, type(None), np.float64, np.float32, np.int64,
                        np.bool_})


# ------------------------------------------------------------------------------ task rules
class ElementOps(NamedTuple):
    """The element-wise functions the task rules need, for floats or for numpy arrays."""

    sin: Callable[[Any], Any]
    cos: Callable[[Any], Any]
    where: Callable[[Any, Any, Any], Any]
    clip: Callable[[Any, Any, Any], Any]


def _where_float(cond: bool, a: float, b: float) -> float:
    return a if cond else b


def _clip_float(v: float, low: float, high: float) -> float:
    return low if v < low else (high if v > high else v)


FLOAT_OPS = ElementOps(math.sin, math.cos, _where_float, _clip_float)
"""Python-float path (the single env)."""
ARRAY_OPS = ElementOps(np.sin, np.cos, np.where, np.clip)
"""numpy-column path (the vector env)."""


def control_from_action(
    a1: Any, a2: Any, scales: tuple[tuple[float, float], tuple[float, float]], ops: ElementOps
) -> tuple[Any, Any]:
    """Clipped normalized action ``(a1, a2)`` to physical ``(u1, u2)`` (piecewise linear).

    ``scales`` is ``((trim - low, high - trim)`` for u1, the same for u2``)``.
    """
    (b1, t1), (b2, t2) = scales
    return (
        HOVER_CONTROL[0] + a1 * ops.where(a1 >= 0.0, t1, b1),
        HOVER_CONTROL[1] + a2 * ops.where(a2 >= 0.0, t2, b2),
    )


def reference_terms(
    t: Any, radius: Any, omega: Any, switch_time: Any, radius2: Any, omega2: Any,
    continuous_phase: Any, ops: ElementOps,
) -> tuple[Any, ...]:
    """``(y_d, y_d', y_d'', z_d, z_d', z_d'', sin, cos of phase, omega, R)`` at time ``t``.

    The arithmetic of ``CircleReference`` / ``ManeuverReference.sample`` (a circle is a
    maneuver with ``switch_time = inf``); tests pin the two against each other.
    """
    second = t >= switch_time
    w = ops.where(second, omega2, omega)
    r = ops.where(second, radius2, radius)
    phase = ops.where(
        second & continuous_phase, omega * switch_time + omega2 * (t - switch_time), w * t
    )
    s = ops.sin(phase)
    c = ops.cos(phase)
    r1 = r * w
    r2 = r1 * w
    # y_d = R cos(omega t), z_d = R sin(omega t) (sec 3) and their derivatives
    return (r * c, -r1 * s, -r2 * c, r * s, r1 * c, -r2 * s, s, c, w, r)


def tracking_observation(
    x: Sequence[Any], ref: Sequence[Any], frac: Any, max_position_error: float, ops: ElementOps,
    sin_cos_phi: tuple[Any, Any] | None = None,
) -> tuple[Any, ...]:
    """The 14 observation components (class docstring table) from state and reference.

    ``sin_cos_phi``: ``(sin(phi), cos(phi))`` if the caller has them (it keeps them for the
    next step's first RK4 stage, :func:`~airship_gym.pvtol.dynamics.rk4_step`).
    """
    y, vy, z, vz, phi, w = x
    y_d, vy_d, ay_d, z_d, vz_d, az_d, s, c, omega, radius = ref
    lim = max_position_error
    sp, cp = (ops.sin(phi), ops.cos(phi)) if sin_cos_phi is None else sin_cos_phi
    return (
        ops.clip(y - y_d, -lim, lim), ops.clip(z - z_d, -lim, lim), vy - vy_d, vz - vz_d,
        sp, cp, w, ay_d, az_d, s, c, omega, radius, frac,
    )


def within_limits(x: Sequence[Any]) -> Any:
    """True where every state component is finite and below the divergence limit 1e6."""
    lim = _DIVERGENCE_LIMIT
    y, vy, z, vz, phi, w = x
    return (
        (abs(y) < lim) & (abs(vy) < lim) & (abs(z) < lim)
        & (abs(vz) < lim) & (abs(phi) < lim) & (abs(w) < lim)
    )


def is_lost(
    e_y: Any, e_z: Any, phi: Any, max_position_error: float, max_abs_phi: float
) -> Any:
    """Loss (termination) test: ``||e|| > max_position_error`` or ``|phi| > max_abs_phi``."""
    return (e_y * e_y + e_z * e_z > max_position_error**2) | (abs(phi) > max_abs_phi)


def draw_episode_start(
    rng: np.random.Generator,
    initial_state: tuple[float, ...],
    noise: tuple[float, ...] | None,
    disturbance: ForceDisturbance,
    n_steps: int,
    dt: float,
) -> tuple[tuple[float, ...], np.ndarray | None]:
    """Initial state (with uniform noise) and disturbance path (None if zero) of an episode.

    Draws from ``rng`` in a fixed order (noise, then gusts), so equal seeds give equal starts.
    """
    x0 = initial_state
    if noise is not None:
        w = np.asarray(noise)
        x0 = tuple((np.asarray(x0) + rng.uniform(-w, w)).tolist())
    path = None if disturbance.is_zero else disturbance.sample_path(rng, n_steps, dt)
    return tuple(float(v) for v in x0), path


def reference_parameters(reference: Any) -> tuple[float, float, float, float, float, bool]:
    """``(radius, omega, switch_time, radius2, omega2, continuous_phase)`` of a reference
    object, a circle as a maneuver that never switches (the arguments of
    :func:`reference_terms`)."""
    r = reference
    if hasattr(r, "switch_time"):
        return (r.radius, r.omega, r.switch_time, r.radius2, r.omega2, r.continuous_phase)
    return (r.radius, r.omega, math.inf, r.radius, r.omega, False)


def reference_table(n_steps: int, dt: float, parameters: Sequence[Any]) -> np.ndarray:
    """:func:`reference_terms` at ``t = k dt`` for ``k = 0..n_steps``, shape (n_steps + 1, 10).

    The reference depends on the step index only, so the envs look it up instead of
    evaluating it every step (computed by the same function, bit for bit: ``np.sin`` and
    ``math.sin`` agree, ``k * dt`` is the same product).
    """
    t = np.arange(n_steps + 1) * dt
    with np.errstate(invalid="ignore"):  # inf - inf in the unused branch of a circle
        cols = reference_terms(t, *parameters, ARRAY_OPS)
    return np.stack(np.broadcast_arrays(*cols), axis=-1)


@functools.lru_cache(maxsize=4)
def reference_array(n_steps: int, dt: float, parameters: tuple[Any, ...]) -> np.ndarray:
    """:func:`reference_table`, read-only and shared by the envs with the same reference
    (the compiled steps read one row per step)."""
    table = reference_table(n_steps, dt, parameters)
    table.flags.writeable = False
    return table


@functools.lru_cache(maxsize=4)
def reference_rows(
    n_steps: int, dt: float, parameters: tuple[Any, ...]
) -> tuple[tuple[float, ...], ...]:
    """:func:`reference_table` as tuples of floats, shared by the envs with the same
    reference (read-only; building it takes ~10 ms for the default 12 000 steps, which
    every one of SB3's ``n_envs`` single envs would otherwise pay on its first reset)."""
    return tuple(map(tuple, reference_table(n_steps, dt, parameters).tolist()))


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
    classical RK4 (``substeps`` per control period ``dt``), input and disturbance held over the
    period. Units, frames and signs: :mod:`airship_gym.pvtol.dynamics`.

    ## Action Space

    ``Box(-1, 1, (2,), float32)``: normalized ``(a1, a2)`` for ``(u1, u2)``. Each channel is
    piecewise linear with ``a = 0`` the hover trim ``(u1, u2) = (1, 0)``, ``a = +1`` the upper
    and ``a = -1`` the lower bound of ``u1_bounds`` / ``u2_bounds``:
    ``u = trim + a (high - trim)`` for ``a >= 0``, ``u = trim + a (trim - low)`` for ``a < 0``.
    :meth:`action_to_control` / :meth:`control_to_action` implement the map (vectorized over
    leading dims). Actions outside [-1, 1] are clipped; the reward's effort term uses the
    clipped action. A NaN/inf action raises ``ValueError``.

    ## Observation Space

    ``Box((14,), float32)``; errors are *actual minus desired*:

    | index | observation                                  | min          | max         |
    |-------|----------------------------------------------|--------------|-------------|
    | 0     | ``e_y = y - y_d``                            | -max_pos_err | max_pos_err |
    | 1     | ``e_z = z - z_d``                            | -max_pos_err | max_pos_err |
    | 2     | ``y' - y_d'``                                | -v_max       | v_max       |
    | 3     | ``z' - z_d'``                                | -v_max       | v_max       |
    | 4     | ``sin(phi)``                                 | -1           | 1           |
    | 5     | ``cos(phi)``                                 | -1           | 1           |
    | 6     | ``phi'`` [rad/s]                             | -1e6         | 1e6         |
    | 7     | ``y_d''`` (reference acceleration)           | -max R w^2   | max R w^2   |
    | 8     | ``z_d''``                                    | -max R w^2   | max R w^2   |
    | 9     | ``sin(phase)`` of the reference point        | -1           | 1           |
    | 10    | ``cos(phase)``                               | -1           | 1           |
    | 11    | ``omega``, current reference rate [rad/s]    | 0            | max omega   |
    | 12    | ``R``, current reference radius              | 0            | max R       |
    | 13    | ``t / episode_duration``                     | 0            | 1           |

    ``max_pos_err`` is ``max_position_error``; indices 0-1 are clipped to it, which only binds on
    the terminating step. Maxima are over the reference's segments (7, 8, 11, 12);
    ``v_max = 1e6 + max R omega`` follows from the divergence limit 1e6 on the state (below).

    ## Rewards

    Each step ``metrics.pvtol_step_reward(e_y, e_z, a, dt) = -dt (||e|| + 0.01 ||a||^2)``
    (errors after the step, ``a`` the clipped normalized action). When the aircraft is lost
    (terminated) ``metrics.pvtol_termination_penalty(time_left, max_position_error)`` is added,
    so leaving early never raises the return.

    ## Starting State

    ``initial_state`` (default the paper's ``x(0) = (1.5, 0, -0.5, 0.2, 0.28, 0)``), plus, if
    ``initial_state_noise`` is given, independent uniform offsets in ``[-w_i, w_i]`` per
    component drawn from ``self.np_random``. ``reset(options={"initial_state": x0})`` overrides
    the initial state for one episode. With gusts on, the episode's gust path is drawn at reset.

    ## Episode End

    * Terminated: ``||(e_y, e_z)|| > max_position_error`` (default 5, i.e. 5 reference radii
      and 7x the paper's initial error 0.71; the paper's controller stays below 0.77),
      or ``|phi| > max_abs_phi`` (default pi/2: beyond it the thrust points below the horizon
      and altitude cannot be held; the paper's controller stays below 0.50 rad), or the state is
      non-finite or exceeds 1e6 (``info["diverged"] = True``; the observation and
      ``info["state"]`` are then the last finite ones).
    * Truncated: ``t`` reaches ``episode_duration`` after exactly
      ``round(episode_duration / dt)`` steps. The env counts time itself (no ``TimeLimit``
      wrapper is registered).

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
    | ``dt``                   | float > 0    | 0.01        | control period [s]                  |
    | ``substeps``             | int >= 1     | 1           | RK4 steps per control period        |
    | ``episode_duration``     | float > 0    | 120.0       | a multiple of ``dt`` [s]            |
    | ``u1_bounds``            | (low, high)  | (-1.0, 4.0) | thrust/weight range, contains 1     |
    | ``u2_bounds``            | (low, high)  | (-10, 10)   | roll accel. [rad/s^2], contains 0   |
    | ``disturbance_constant`` | 2 floats     | (0, 0)      | constant (d_y, d_z) [g]             |
    | ``gust_intensity``       | float >= 0   | 0.0         | stationary std of OU gusts [g]      |
    | ``gust_time_constant``   | float > 0    | 1.0         | gust correlation time [s]           |
    | ``max_position_error``   | float > 0    | 5.0         | loss limit on ``||e||``             |
    | ``max_abs_phi``          | (0, pi]      | pi/2        | loss limit on ``|phi|`` [rad]       |
    | ``render_mode``          | str or None  | None        | "rgb_array" or "human"              |

    Default ``substeps = 1``: against DOP853 (rtol 1e-10) over the 120 s closed loop the RK4
    state stays within 2e-10 relative. Default input bounds: the paper's controller (eqs 13,
    27, 29, 31; LQR gain of sec 3; eta_d = 0; both readings of the k1/k2 assignment; Sim 1 and
    Sim 2; eps in 0.2..0.8) needs ``u1`` in [-0.26, 2.89] (negative thrust right after the
    Sim-2 jump with eq (27) as printed) and ``|u2| <= 6.2`` (2.0 at eps = 0.5), so the bounds
    leave margin and the nominal controller never saturates. Pass ``u1_bounds=(0, 4)`` for a
    physical non-negative thrust.

    ## Vectorized environment

    ``gym.make_vec("airship_gym/PVTOLTrack-v0", num_envs=1024,
    vectorization_mode="vector_entry_point", domain_randomization={"epsilon": (0.3, 0.7)})``
    steps all envs in one pass (compiled with numba, else numpy columns;
    :class:`~airship_gym.envs.pvtol_track_vector.PVTOLTrackVectorEnv`, same rules as this
    class, per-env conditions); ``vectorization_mode="sync"`` / ``"async"`` also work (the env
    pickles).

    ## Version History

    * v0: initial version.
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
        episode_duration: float = 120.0,
        u1_bounds: Sequence[float] = (-1.0, 4.0),
        u2_bounds: Sequence[float] = (-10.0, 10.0),
        disturbance_constant: Sequence[float] = (0.0, 0.0),
        gust_intensity: float = 0.0,
        gust_time_constant: float = 1.0,
        max_position_error: float = 5.0,
        max_abs_phi: float = math.pi / 2,
        render_mode: str | None = None,
    ) -> None:
        self.epsilon = check_positive("epsilon", epsilon)
        self.epsilon_range = None if epsilon_range is None else self._check_epsilon_range(
            epsilon_range)
        check_choice("reference", reference, list(REFERENCES))
        if not isinstance(continuous_phase, (bool, np.bool_)):
            raise ValueError(f"continuous_phase must be a bool, got {continuous_phase!r}")
        ref_fields: dict[str, Any] = {
            "radius": check_positive("radius", radius),
            "omega": check_positive("omega", omega),
        }
        maneuver_fields = {
            "switch_time": check_nonnegative("switch_time", switch_time),
            "radius2": check_positive("radius2", radius2),
            "omega2": check_positive("omega2", omega2),
            "continuous_phase": bool(continuous_phase),
        }
        if reference == "maneuver":
            ref_fields.update(maneuver_fields)
        self.reference_name = reference
        self.reference = make_reference(reference, **ref_fields)

        self.dt = check_positive("dt", dt)
        if isinstance(substeps, bool) or not isinstance(substeps, (int, np.integer)):
            raise ValueError(f"substeps must be an integer >= 1, got {substeps!r}")
        if substeps < 1:
            raise ValueError(f"substeps must be an integer >= 1, got {substeps!r}")
        self.substeps = int(substeps)
        self.episode_duration = check_positive("episode_duration", episode_duration)
        n_steps = round(self.episode_duration / self.dt)
        if n_steps < 1 or abs(n_steps * self.dt - self.episode_duration) > 1e-6 * self.dt:
            raise ValueError(
                f"episode_duration must be a positive multiple of dt={self.dt}, "
                f"got {episode_duration!r}"
            )
        self.n_steps = int(n_steps)

        self.u1_bounds = check_interval("u1_bounds", u1_bounds)
        self.u2_bounds = check_interval("u2_bounds", u2_bounds)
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
        self.max_position_error = check_positive("max_position_error", max_position_error)
        check_positive("max_abs_phi", max_abs_phi)
        self.max_abs_phi = check_range("max_abs_phi", max_abs_phi, 0.0, math.pi)

        self.initial_state = check_vector("initial_state", initial_state, 6)
        if initial_state_noise is None:
            self.initial_state_noise: tuple[float, ...] | None = None
        else:
            noise = check_vector("initial_state_noise", initial_state_noise, 6)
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
        rate = _DIVERGENCE_LIMIT  # non-diverged states are below it (see step)
        vel = rate + max(r * w for r, w in segments)
        e = self.max_position_error
        low = [-e, -e, -vel, -vel, -1, -1, -rate, -acc, -acc, -1, -1, 0.0, 0.0, 0.0]
        high = [e, e, vel, vel, 1, 1, rate, acc, acc, 1, 1,
                max(w for _, w in segments), max(r for r, _ in segments), 1.0]
        self.observation_space = spaces.Box(
            np.array(low, dtype=np.float32), np.array(high, dtype=np.float32), dtype=np.float32
        )
        # precomputed for the hot path
        self._a_scale = (
            (HOVER_CONTROL[0] - self.u1_bounds[0], self.u1_bounds[1] - HOVER_CONTROL[0]),
            (HOVER_CONTROL[1] - self.u2_bounds[0], self.u2_bounds[1] - HOVER_CONTROL[1]),
        )
        self.reference_parameters = reference_parameters(self.reference)
        self._reference_rows: Sequence[tuple[float, ...]] | None = None  # on first reset
        self._step_constants = (
            self.epsilon, self.dt, self.substeps, self.n_steps, self.max_position_error,
            self.max_abs_phi,
        )
        self._step_kernel: Any = None  # _build_step_kernel(), looked up on the first step
        self.use_compiled_step = True
        """Step by the one-call compiled step when numba is there (False: the Python float
        step, the same functions; tests compare the two)."""

        self.state: tuple[float, ...] = self.initial_state
        self._phi_trig: tuple[float, Any] = (math.nan, None)  # (phi, (sin phi, cos phi))
        self.time = 0.0
        self._step_count = 0
        self._disturbance_path: list[tuple[float, float]] | None = None
        self._last_obs: np.ndarray | None = None
        self._episode_over = False
        self._trace: list[tuple[float, float]] = []
        self._figure: Any = None
        self._artists: dict[str, Any] = {}

    # ----------------------------------------------------------------- validation
    @staticmethod
    def _check_epsilon_range(epsilon_range: Sequence[float]) -> tuple[float, float]:
        """``(low, high)`` with ``0 < low <= high``."""
        low, high = check_vector("epsilon_range", epsilon_range, 2)
        if not 0.0 < low <= high:
            raise ValueError(f"epsilon_range must satisfy 0 < low <= high, got {(low, high)}")
        return low, high

    def _check_start(
        self, name: str, x0: tuple[float, ...], noise: tuple[float, ...] | None
    ) -> None:
        """Reject initial states (with the worst noise) that are already lost."""
        w = noise or (0.0,) * 6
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

    # ------------------------------------------------------------ action mapping
    def action_to_control(self, action: np.ndarray) -> np.ndarray:
        """Normalized action(s) ``(..., 2)`` to physical ``(u1, u2)``; clips to [-1, 1] first."""
        a = np.clip(np.asarray(action, dtype=np.float64), -1.0, 1.0)
        return np.stack(control_from_action(a[..., 0], a[..., 1], self._a_scale, ARRAY_OPS), -1)

    def control_to_action(self, control: np.ndarray) -> np.ndarray:
        """Inverse of :meth:`action_to_control` for ``(..., 2)`` inputs, clipped to [-1, 1]."""
        du = np.asarray(control, dtype=np.float64) - np.asarray(HOVER_CONTROL)
        below = np.array([s[0] for s in self._a_scale])
        above = np.array([s[1] for s in self._a_scale])
        return np.clip(du / np.where(du >= 0.0, above, below), -1.0, 1.0)

    # ---------------------------------------------------------------- core loop
    def _reference(self, k: int) -> tuple[float, ...]:
        """:func:`reference_terms` at step ``k`` (table lookup when the table exists)."""
        rows = self._reference_rows
        if rows:
            return rows[k]
        return reference_terms(k * self.dt, *self.reference_parameters, FLOAT_OPS)

    def _info(
        self, x: tuple[float, ...], ref: tuple[float, ...], control: tuple[float, float],
        diverged: bool,
    ) -> dict[str, Any]:
        y_d, z_d = ref[0], ref[3]
        # one allocation; the four arrays are views of a fresh buffer each step
        buf = np.array((*x, y_d, z_d, x[0] - y_d, x[2] - z_d, *control))
        return StepInfo({
            "time": self.time,
            "state": buf[0:6],
            "reference": buf[6:8],
            "tracking_error": buf[8:10],
            "control": buf[10:12],
            "phi": x[4],
            "diverged": diverged,
        })

    def reset(
        self, *, seed: int | None = None, options: dict[str, Any] | None = None
    ) -> tuple[np.ndarray, dict[str, Any]]:
        """Start an episode; ``options={"initial_state": x0}`` overrides the initial state."""
        super().reset(seed=seed)
        x0 = self.initial_state
        if options and "initial_state" in options:
            x0 = check_vector("options['initial_state']", options["initial_state"], 6)
            self._check_start("options['initial_state']", x0, self.initial_state_noise)
        self.state, path = draw_episode_start(
            self.np_random, x0, self.initial_state_noise, self.disturbance, self.n_steps, self.dt
        )
        self._disturbance_path = None if path is None else list(map(tuple, path.tolist()))
        if self.epsilon_range is not None:  # after the start draws: their streams stay as is
            self.epsilon = float(self.np_random.uniform(*self.epsilon_range))
            self._step_constants = (self.epsilon, *self._step_constants[1:])
            self._step_kernel = None  # its constants hold eps
        self.time = 0.0
        self._step_count = 0
        if self._reference_rows is None:
            if self.n_steps <= _MAX_TABLE_STEPS:
                self._reference_rows = reference_rows(
                    self.n_steps, self.dt, self.reference_parameters
                )
            else:
                self._reference_rows = ()
        ref = self._reference(0)
        phi = self.state[4]
        sc = (math.sin(phi), math.cos(phi))
        self._phi_trig = (phi, sc)
        obs = np.array(
            tracking_observation(self.state, ref, 0.0, self.max_position_error, FLOAT_OPS, sc),
            dtype=np.float32,
        )
        self._last_obs = obs
        self._episode_over = False
        if self.render_mode is not None:
            self._trace = [(self.state[0], self.state[2])]
            if self.render_mode == "human":
                self.render()
        return obs, self._info(self.state, ref, HOVER_CONTROL, False)

    def step(
        self, action: np.ndarray
    ) -> tuple[np.ndarray, float, bool, bool, dict[str, Any]]:
        if self._last_obs is None:
            raise RuntimeError("call reset() before step()")
        if self._episode_over:
            raise RuntimeError(EPISODE_OVER)
        if type(action) is np.ndarray and action.shape == (2,):
            a1, a2 = action.tolist()
        else:
            arr = np.asarray(action, dtype=np.float64)
            if arr.shape != (2,):
                raise ValueError(f"action must have shape (2,), got {arr.shape}")
            a1, a2 = arr.tolist()
        if not (math.isfinite(a1) and math.isfinite(a2)):
            raise ValueError(f"action must be finite, got {action!r}")
        kernel = self._step_kernel
        if kernel is None:
            kernel = self._step_kernel = self._build_step_kernel()
        if kernel and self.use_compiled_step:
            return self._run_step_kernel(kernel, a1, a2)
        a1 = -1.0 if a1 < -1.0 else (1.0 if a1 > 1.0 else a1)  # clip to [-1, 1]
        a2 = -1.0 if a2 < -1.0 else (1.0 if a2 > 1.0 else a2)
        u = control_from_action(a1, a2, self._a_scale, FLOAT_OPS)
        eps, dt, substeps, n_steps, lim, max_phi = self._step_constants
        k = self._step_count
        d = _NO_DISTURBANCE if self._disturbance_path is None else self._disturbance_path[k]
        # sin/cos of the roll, kept from the last observation (keyed by the roll itself, so
        # a state set from outside is safe); the first RK4 stage reuses them
        phi_kept, sc = self._phi_trig
        x_new = rk4_step(self.state, u, eps, dt, substeps, d,
                         sc if phi_kept == self.state[4] else None)
        k += 1
        self._step_count = k
        self.time = t = k * dt
        rows = self._reference_rows
        ref = rows[k] if rows else self._reference(k)
        diverged = not within_limits(x_new)
        if diverged:  # keep the last finite state and observation (within bounds)
            x = self.state
            obs = self._last_obs
        else:
            self.state = x = x_new
            phi = x[4]
            sc = (math.sin(phi), math.cos(phi))
            self._phi_trig = (phi, sc)
            obs = np.array(
                tracking_observation(x, ref, k / n_steps, lim, FLOAT_OPS, sc), np.float32
            )
            self._last_obs = obs
        e_y = x[0] - ref[0]
        e_z = x[2] - ref[3]
        terminated = diverged or is_lost(e_y, e_z, x[4], lim, max_phi)
        reward = metrics.pvtol_step_reward(e_y, e_z, (a1, a2), dt)
        if terminated:
            reward += metrics.pvtol_termination_penalty(self.episode_duration - t, lim)
        truncated = not terminated and k >= n_steps
        self._episode_over = terminated or truncated
        if self.render_mode is not None:
            self._trace.append((x[0], x[2]))
            if self.render_mode == "human":
                self.render()
        return obs, reward, terminated, truncated, self._info(x, ref, u, diverged)

    def _build_step_kernel(self) -> Any:
        """``(kernel, constants, reference table)`` of the one-call compiled step
        (:func:`~airship_gym.envs.pvtol_track_kernel.single_step`, the vector env's
        ``step_row``); False without numba or without a reference table."""
        from airship_gym.envs.pvtol_track_kernel import compiled_single_step

        kernel = compiled_single_step()
        if kernel is None or self.n_steps > _MAX_TABLE_STEPS:
            return False
        constants = (self._a_scale, *self._step_constants, self.episode_duration)
        table = reference_array(self.n_steps, self.dt, self.reference_parameters)
        return kernel, constants, table

    def _run_step_kernel(
        self, compiled: Any, a1: float, a2: float
    ) -> tuple[np.ndarray, float, bool, bool, dict[str, Any]]:
        """:meth:`step` (after the action check) in one compiled call: the same functions
        as the Python float step of :meth:`step`, bitwise (tests)."""
        kernel, constants, table = compiled
        k = self._step_count
        d = _NO_DISTURBANCE if self._disturbance_path is None else self._disturbance_path[k]
        phi_kept, sc = self._phi_trig
        x = self.state
        if type(x) is not tuple or phi_kept != x[4]:  # a state set from outside
            x = tuple(map(float, x))  # (the kernel is compiled for a tuple of floats)
            sc = (math.sin(x[4]), math.cos(x[4]))
        k += 1
        obs = np.empty(14, dtype=np.float32)
        buf = np.empty(12)
        x, s, c, reward, terminated, finite = kernel(
            x, sc, a1, a2, k, constants, d, table, obs, buf
        )
        self._step_count = k
        self.time = t = k * self.dt
        if finite:
            self.state = x
            self._phi_trig = (x[4], (s, c))
            self._last_obs = obs
        else:  # the last finite state and observation
            obs = self._last_obs
        truncated = not terminated and k >= self.n_steps
        self._episode_over = terminated or truncated
        if self.render_mode is not None:
            self._trace.append((x[0], x[2]))
            if self.render_mode == "human":
                self.render()
        info = StepInfo({
            "time": t, "state": buf[0:6], "reference": buf[6:8], "tracking_error": buf[8:10],
            "control": buf[10:12], "phi": x[4], "diverged": not finite,
        })
        return obs, reward, terminated, truncated, info

    # ----------------------------------------------------------------- metrics
    def episode_metrics(
        self,
        infos: Sequence[dict[str, Any]],
        actions: np.ndarray,
        rewards: np.ndarray,
        window: tuple[float, float] | None = None,
    ) -> dict[str, float | bool]:
        """Shared PVTOL metrics (:func:`airship_gym.metrics.summarize_pvtol_episode`)."""
        times = np.array([i["time"] for i in infos], dtype=float)
        errors = np.array([i["tracking_error"] for i in infos], dtype=float).reshape(-1, 2)
        phi = np.array([i["phi"] for i in infos], dtype=float)
        return metrics.summarize_pvtol_episode(
            times, errors[:, 0], errors[:, 1], phi, np.asarray(actions), np.asarray(rewards),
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
        state["_reference_rows"] = None  # rebuilt on the next reset()
        state["_step_kernel"] = None  # compiled: looked up again on the next step
        return state
