"""Glide-path schedule of Liu, Wu & Hu (2010), sections 3.1 and 4: steady glides joined by
planned transitions, and the desired inertial path they trace.

A :class:`GlideSchedule` is a sequence of steady segments (one equilibrium each, section 3.3)
of equal duration. At each segment boundary the targets switch to the next equilibrium and
the *planned* internal motion (section 3.1) moves the ballast r_y1 and the balloonet mass m_q
from the old equilibrium to the new one in ``transition_time`` t_z: constant acceleration
over the first half, constant deceleration over the second, zero velocity at both ends.

In wind the design is the paper's air-relative one (section 4.1: V_a keeps its magnitude and
direction): the equilibria are those of still air, since a uniform, constant wind leaves the
air-relative equilibrium of eq (39) unchanged, and the ground velocity of each segment is the
air velocity plus the mean wind. The desired inertial path is the polyline through the
segments' ground paths, started at the start position.

Inertial coordinates are the paper's (b1 forward-horizontal, b3 *down*), in metres.
"""

from __future__ import annotations

import bisect
import math
from collections.abc import Sequence
from dataclasses import dataclass
from typing import Any

import numpy as np

from airship_gym.airship.parameters import AirshipParameters
from airship_gym.jit import jit

SWITCH_TOLERANCE = 1e-9
"""Relative tolerance (of a segment's duration) of the switch test (:meth:`GlideSchedule.
segment_index`)."""


PAPER_PATH_DEG = (20.0, -20.0, 30.0, -30.0)
"""Section 4's glide path: four steady segments (Table 2)."""

@dataclass(frozen=True)
class GlideSegment:
    """One steady glide of the schedule.

    ``glide_angle_deg`` and ``airspeed`` are the air-relative targets (xi_e, V_a);
    ``equilibrium`` is :func:`airship_gym.airship.equilibrium.glide_equilibrium`'s result;
    ``ground_velocity`` the desired inertial velocity (db1, db3) [m/s] including the mean
    wind; ``start_position`` the desired path's vertex (b1, b3) [m] at ``start_time``.
    """

    index: int
    start_time: float
    end_time: float
    glide_angle_deg: float
    airspeed: float
    equilibrium: Any
    ground_velocity: tuple[float, float]
    start_position: tuple[float, float]

    @property
    def r_y1(self) -> float:
        """Equilibrium ballast position r_y1e [m] (eq 48)."""
        return float(self.equilibrium.r_y1)

    @property
    def m_q(self) -> float:
        """Equilibrium balloonet mass m_qe [kg] (eq 47 via m_bar)."""
        return float(self.equilibrium.m_q)


@dataclass(frozen=True)
class PlannedMotion:
    """Planned ballast and balloonet motion at one time (section 3.1)."""

    r_y1: float
    rdot_y1: float
    rddot_y1: float
    m_q: float
    mdot_q: float
    mddot_q: float


def planned_transition(
    tau: float | np.ndarray, start: float, end: float, transition_time: float
) -> tuple[Any, Any, Any]:
    """Section 3.1's motion from ``start`` to ``end``: ``(value, rate, acceleration)`` at ``tau``.

    ``tau`` is the time since the switch. Constant acceleration ``a = 4 (end - start) / t_z^2``
    on ``[0, t_z/2)``, ``-a`` on ``[t_z/2, t_z)``; before 0 the motion rests at ``start`` and
    from ``t_z`` on at ``end``, so the rate is zero at both ends. Works elementwise on arrays.
    """
    tz = float(transition_time)
    tau_arr = np.asarray(tau, dtype=float)
    a = 4.0 * (end - start) / (tz * tz)  # section 3.1: A->B accelerate, B->C decelerate
    first = tau_arr < 0.5 * tz
    left = np.clip(tau_arr, 0.0, tz)  # time travelled, clamped to the transition
    rest = tz - left  # time left
    value = np.where(first, start + 0.5 * a * left * left, end - 0.5 * a * rest * rest)
    rate = np.where(first, a * left, a * rest)
    moving = (tau_arr >= 0.0) & (tau_arr < tz)
    acc = np.where(moving, np.where(first, a, -a), 0.0)
    if tau_arr.ndim == 0:
        return float(value), float(rate), float(acc)
    return value, rate, acc


@dataclass(frozen=True)
class GlideSchedule:
    """Steady segments and the planned transitions between them (section 4's flight path)."""

    segments: tuple[GlideSegment, ...]
    transition_time: float

    @property
    def duration(self) -> float:
        """End time of the last segment [s]."""
        return self.segments[-1].end_time

    @property
    def switch_times(self) -> tuple[float, ...]:
        """Times [s] at which the targets switch to the next segment."""
        return tuple(s.start_time for s in self.segments[1:])

    @property
    def path_vertices(self) -> np.ndarray:
        """Desired inertial path: ``(n_segments + 1, 2)`` vertices (b1, b3) [m]."""
        last = self.segments[-1]
        end = _advance(last.start_position, last.ground_velocity, last.end_time - last.start_time)
        return np.array([s.start_position for s in self.segments] + [end])

    @property
    def switch_thresholds(self) -> tuple[float, ...]:
        """Times from which the next segment's targets apply: each switch time less
        :data:`SWITCH_TOLERANCE` of its segment's duration, so that a time ``k * dt`` that
        lands on a switch up to round-off (e.g. 110 * 0.03 vs 3 * 1.1) counts as switched."""
        return tuple(
            s.end_time - SWITCH_TOLERANCE * (s.end_time - s.start_time)
            for s in self.segments[:-1]
        )

    def segment_index(self, t: float) -> int:
        """Index of the segment whose targets apply at time ``t`` (clamped to the schedule).

        The one rule of the envs, the vector env, the baselines and the rendering (see
        :attr:`switch_thresholds`; :meth:`segment_indices` is its array form)."""
        return bisect.bisect_right(self._thresholds, t)

    def segment_indices(self, t: np.ndarray) -> np.ndarray:
        """:meth:`segment_index` elementwise on an array of times (int64)."""
        return np.searchsorted(np.asarray(self._thresholds), t, side="right").astype(np.int64)

    def planned_motion(self, t: float) -> PlannedMotion:
        """Planned r_y1 and m_q (with rates and accelerations) at time ``t`` (section 3.1)."""
        seg = self.segments[self.segment_index(t)]
        prev = self.segments[max(seg.index - 1, 0)]
        tau = t - seg.start_time
        r = planned_transition(tau, prev.r_y1, seg.r_y1, self.transition_time)
        m = planned_transition(tau, prev.m_q, seg.m_q, self.transition_time)
        return PlannedMotion(*r, *m)

    def path_deviation(self, b1: float, b3: float) -> float:
        """Signed distance [m] from (b1, b3) to the desired path; positive above it (b3 < path)."""
        return signed_path_deviation(b1, b3, self._legs)

    @property
    def legs(self) -> tuple[tuple[float, float, float, float], ...]:
        """Desired path legs ``(b1_0, b3_0, db1, db3)`` [m], one per segment."""
        v = self.path_vertices
        return tuple(
            (float(v[i, 0]), float(v[i, 1]), float(v[i + 1, 0] - v[i, 0]),
             float(v[i + 1, 1] - v[i, 1]))
            for i in range(len(v) - 1)
        )

    def __post_init__(self) -> None:
        object.__setattr__(self, "_legs", self.legs)
        object.__setattr__(self, "_thresholds", self.switch_thresholds)


def _advance(p: tuple[float, float], v: tuple[float, float], dt: float) -> tuple[float, float]:
    return (p[0] + v[0] * dt, p[1] + v[1] * dt)


def signed_path_deviation(
    b1: float, b3: float, legs: Sequence[tuple[float, float, float, float]]
) -> float:
    """Signed distance from (b1, b3) to the polyline of ``legs`` (x0, z0, dx, dz), b3 down.

    The magnitude is the distance to the nearest point of the polyline; the sign is positive
    when the point lies above (smaller b3 than) the nearest leg's line. Pure Python: the env
    calls it every step.
    """
    best, best_sign = math.inf, 1.0
    for x0, z0, dx, dz in legs:
        d2, sign = leg_offset(b1, b3, x0, z0, dx, dz)
        if d2 < best:
            best, best_sign = d2, sign
    best = math.sqrt(best)
    return best_sign * best


@jit(inline=True)
def leg_offset(
    b1: float, b3: float, x0: float, z0: float, dx: float, dz: float
) -> tuple[float, float]:
    """Squared distance from (b1, b3) to the leg from (x0, z0) along (dx, dz), and the sign
    of :func:`signed_path_deviation` for it (+1 above the leg's line)."""
    px, pz = b1 - x0, b3 - z0
    along = px * dx + pz * dz
    length2 = dx * dx + dz * dz
    if along <= 0.0 or length2 == 0.0:
        ex, ez = px, pz
    elif along >= length2:
        ex, ez = px - dx, pz - dz
    else:
        s = along / length2
        ex, ez = px - s * dx, pz - s * dz
    # cross(d, e) < 0 <=> e points above the leg (b3 down, travel toward +b1)
    return ex * ex + ez * ez, (1.0 if dx * ez - dz * ex <= 0.0 else -1.0)


def ground_velocity(
    glide_angle_deg: float, airspeed: float, wind_velocity: tuple[float, float] = (0.0, 0.0)
) -> tuple[float, float]:
    """Inertial velocity (db1, db3) [m/s] of a glide at ``glide_angle_deg`` (xi, climbing > 0)
    and ``airspeed`` in a mean inertial wind ``wind_velocity`` (db1, db3 components)."""
    xi = math.radians(glide_angle_deg)
    # eq (6) at equilibrium: b' = R V = V_a (cos xi, -sin xi) + V_w (b3 down)
    return (airspeed * math.cos(xi) + wind_velocity[0], -airspeed * math.sin(xi) + wind_velocity[1])


def build_glide_schedule(
    path_deg: Sequence[float],
    airspeed: float,
    segment_duration: float,
    transition_time: float,
    params: AirshipParameters,
    wind_velocity: tuple[float, float] = (0.0, 0.0),
    start_position: tuple[float, float] = (0.0, 0.0),
) -> GlideSchedule:
    """The schedule for glide angles ``path_deg`` [deg] at ``airspeed`` [m/s].

    Each segment lasts ``segment_duration``; the equilibria come from
    :func:`airship_gym.airship.equilibrium.glide_equilibrium` (still-air, i.e. air-relative,
    design; see the module docstring). Raises ``ValueError`` naming ``path[i]`` for an
    infeasible glide angle (eq 44).
    """
    from airship_gym.airship.equilibrium import glide_equilibrium

    if not 0.0 < transition_time <= segment_duration:
        raise ValueError(
            f"transition_time must be in (0, segment_duration={segment_duration}], "
            f"got {transition_time!r}"
        )
    segments = []
    position = (float(start_position[0]), float(start_position[1]))
    for i, angle in enumerate(path_deg):
        try:
            eq = glide_equilibrium(float(angle), float(airspeed), params)
        except ValueError as exc:
            raise ValueError(f"path[{i}]: {exc}") from None
        v = ground_velocity(float(angle), float(airspeed), wind_velocity)
        t0 = i * float(segment_duration)
        segments.append(GlideSegment(
            index=i, start_time=t0, end_time=t0 + float(segment_duration),
            glide_angle_deg=float(angle), airspeed=float(airspeed), equilibrium=eq,
            ground_velocity=v, start_position=position,
        ))
        position = _advance(position, v, float(segment_duration))
    return GlideSchedule(segments=tuple(segments), transition_time=float(transition_time))
