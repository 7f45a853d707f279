"""3-D glide path: the paper's glide segments (sections 3.1, 4) flown on changing headings.

A :class:`Path3D` is a longitudinal :class:`airship_gym.airship.glide_path.GlideSchedule`
(glide angles, airspeeds, equilibria of eqs 42-49, section 3.1's planned ballast/balloonet
transitions; one source of truth for all of it) plus one heading psi_i per segment. Segment
i is the steady glide of its equilibrium with the body yawed to psi_i (a yawed copy of the
longitudinal trim is a trim of the 6-DOF model: nothing in eq 23 depends on psi), so its
desired inertial velocity is

    b' = V_a (cos xi cos psi, cos xi sin psi, -sin xi) + W          (eq 6, k down)

with W the mean wind (the air-relative design of section 4.1, as the glide schedule). The
heading changes at the segment switches; :meth:`Path3D.planned_heading` moves it with the
same constant-acceleration / constant-deceleration profile as the masses (section 3.1's
motion applied to psi), for controllers that want a smooth turn. The desired path is the
polyline through the segments' ground paths from the start position.

Path deviation (:func:`path_deviation_3d`): the offset e from the nearest point of the
polyline, its length (the 3-D distance), and its components on the nearest leg's frame:
*lateral* along the horizontal normal to the right of the leg (positive: the airship is to
starboard of the path) and *vertical* along the leg-normal pointing up (positive: above).

Inertial coordinates: b1 forward (north), b2 starboard (east), b3 down [m]; headings are
yaw angles psi [deg in the API, rad internally], positive nose-right seen from above.
"""

from __future__ import annotations

import math
from collections.abc import Sequence
from dataclasses import dataclass

import numpy as np

from airship_gym.airship.glide_path import GlideSchedule, build_glide_schedule, planned_transition
from airship_gym.airship.parameters import AirshipParameters
from airship_gym.elementwise import norm2
from airship_gym.jit import jit, python_function

Leg = tuple[float, float, float, float, float, float]  # (b1_0, b2_0, b3_0, db1, db2, db3)


def wrap_angle(a: float) -> float:
    """Angle ``a`` [rad] wrapped to [-pi, pi) (Python's float ``%``; the compiled steps call
    :data:`compiled_wrap_angle`, the same function)."""
    return (a + math.pi) % (2.0 * math.pi) - math.pi


compiled_wrap_angle = jit(inline=True)(wrap_angle)
""":func:`wrap_angle` compiled (numba's float ``%`` is Python's)."""


def ground_velocity_3d(
    glide_angle_deg: float, heading_deg: float, airspeed: float,
    wind_velocity: Sequence[float] = (0.0, 0.0, 0.0),
) -> tuple[float, float, float]:
    """Inertial velocity (db1, db2, db3) [m/s] of a steady glide at ``glide_angle_deg``
    (climbing > 0) on heading ``heading_deg`` in a mean wind ``wind_velocity`` (module doc)."""
    xi, psi = math.radians(glide_angle_deg), math.radians(heading_deg)
    h = airspeed * math.cos(xi)
    return (h * math.cos(psi) + wind_velocity[0], h * math.sin(psi) + wind_velocity[1],
            -airspeed * math.sin(xi) + wind_velocity[2])


@dataclass(frozen=True)
class PathDeviation:
    """Offset of a point from the desired 3-D path (module doc): ``distance`` [m] (>= 0),
    ``lateral`` [m] (+ starboard of the path), ``vertical`` [m] (+ above), ``leg`` index."""

    distance: float
    lateral: float
    vertical: float
    leg: int


@jit(inline=True)
def leg_offset_3d(
    b1: float, b2: float, b3: float, x0: float, y0: float, z0: float, dx: float, dy: float,
    dz: float,
) -> tuple[float, float, float, float]:
    """Squared distance and offset ``(d2, ex, ey, ez)`` from (b1, b2, b3) to the nearest
    point of the leg from (x0, y0, z0) along (dx, dy, dz)."""
    px, py, pz = b1 - x0, b2 - y0, b3 - z0
    length2 = dx * dx + dy * dy + dz * dz
    along = px * dx + py * dy + pz * dz
    s = 0.0
    if not (along <= 0.0 or length2 == 0.0):
        s = along / length2
        if s > 1.0:
            s = 1.0
    ex, ey, ez = px - s * dx, py - s * dy, pz - s * dz
    return ex * ex + ey * ey + ez * ez, ex, ey, ez


@jit(inline=True)
def leg_frame_components(
    d2: float, ex: float, ey: float, ez: float, dx: float, dy: float, dz: float
) -> tuple[float, float, float]:
    """``(distance, lateral, vertical)`` of the offset (ex, ey, ez) (squared length d2) from
    the leg along (dx, dy, dz) (module doc)."""
    h = norm2(dx, dy)
    if h > 0.0:
        nx, ny = -dy / h, dx / h  # horizontal right-hand normal of the leg
        L = math.sqrt(dx * dx + dy * dy + dz * dz)
        # up-normal m = n x d / |d| (perpendicular to the leg and to n, m3 < 0: up)
        mx, my, mz = ny * dz / L, -nx * dz / L, (nx * dy - ny * dx) / L
        return math.sqrt(d2), ex * nx + ey * ny, ex * mx + ey * my + ez * mz
    return math.sqrt(d2), 0.0, -ez  # vertical leg: only "above" is defined


@jit(inline=True)
def nearest_leg_deviation(
    b1: float, b2: float, b3: float, legs: np.ndarray, i: int, c: int = 0
) -> tuple[float, float, float, int]:
    """``(distance, lateral, vertical, leg)`` of (b1, b2, b3) from path ``i`` of ``legs``
    (paths, legs, columns; a leg ``(b1_0, b2_0, b3_0, db1, db2, db3)`` from column ``c``): the
    first nearest leg wins (a path padded with repeats of its last leg is the same path)."""
    best, bx, by, bz, leg = math.inf, 0.0, 0.0, 0.0, 0
    for j in range(legs.shape[1]):
        d2, ex, ey, ez = leg_offset_3d(b1, b2, b3, legs[i, j, c], legs[i, j, c + 1],
                                       legs[i, j, c + 2], legs[i, j, c + 3],
                                       legs[i, j, c + 4], legs[i, j, c + 5])
        if d2 < best:
            best, bx, by, bz, leg = d2, ex, ey, ez, j
    distance, lateral, vertical = leg_frame_components(
        best, bx, by, bz, legs[i, leg, c + 3], legs[i, leg, c + 4], legs[i, leg, c + 5])
    return distance, lateral, vertical, leg


def path_deviation_3d(b1: float, b2: float, b3: float, legs: Sequence[Leg]) -> PathDeviation:
    """Deviation of (b1, b2, b3) from the polyline of ``legs``: :func:`nearest_leg_deviation`
    (the compiled steps' rule) run as Python."""
    distance, lateral, vertical, leg = python_function(nearest_leg_deviation)(
        float(b1), float(b2), float(b3), np.array([legs], dtype=float), 0)
    return PathDeviation(float(distance), float(lateral), float(vertical), int(leg))


@dataclass(frozen=True)
class Path3D:
    """Glide segments on headings (module doc). ``glide`` holds the longitudinal schedule
    (targets, equilibria, planned transitions); ``headings`` [rad] one per segment;
    ``ground_velocities`` and ``vertices`` the desired inertial path."""

    glide: GlideSchedule
    headings: tuple[float, ...]
    ground_velocities: tuple[tuple[float, float, float], ...]
    vertices: tuple[tuple[float, float, float], ...]

    @property
    def segments(self) -> tuple:
        """The longitudinal :class:`airship_gym.airship.glide_path.GlideSegment` s."""
        return self.glide.segments

    @property
    def duration(self) -> float:
        return self.glide.duration

    @property
    def transition_time(self) -> float:
        return self.glide.transition_time

    @property
    def legs(self) -> tuple[Leg, ...]:
        """Desired path legs ``(b1_0, b2_0, b3_0, db1, db2, db3)`` [m], one per segment."""
        v = self.vertices
        return tuple((*v[i], *(v[i + 1][k] - v[i][k] for k in range(3)))  # type: ignore[misc]
                     for i in range(len(v) - 1))

    def segment_index(self, t: float) -> int:
        return self.glide.segment_index(t)

    def planned_heading(self, t: float) -> tuple[float, float, float]:
        """Planned heading ``(psi, psi', psi'')`` [rad, rad/s, rad/s^2] at ``t``: section 3.1's
        transition from the previous segment's heading over ``transition_time``."""
        i = self.segment_index(t)
        seg = self.segments[i]
        prev = self.headings[max(i - 1, 0)]
        target = prev + wrap_angle(self.headings[i] - prev)  # the short way round
        return planned_transition(t - seg.start_time, prev, target, self.transition_time)

    def deviation(self, b1: float, b2: float, b3: float) -> PathDeviation:
        return path_deviation_3d(b1, b2, b3, self.legs)


def build_path_3d(
    path_deg: Sequence[float],
    headings_deg: Sequence[float],
    airspeed: float,
    segment_duration: float,
    transition_time: float,
    params: AirshipParameters,
    wind_velocity: Sequence[float] = (0.0, 0.0, 0.0),
    start_position: Sequence[float] = (0.0, 0.0, 0.0),
) -> Path3D:
    """The 3-D path of glide angles ``path_deg`` on headings ``headings_deg`` [deg].

    The longitudinal part is :func:`airship_gym.airship.glide_path.build_glide_schedule`
    (its ``ValueError`` names ``path[i]``); ``headings_deg`` must have one finite entry per
    segment.
    """
    if len(headings_deg) != len(path_deg):
        raise ValueError(
            f"headings_deg must have one heading per segment ({len(path_deg)}), "
            f"got {len(headings_deg)}"
        )
    headings = []
    for i, h in enumerate(headings_deg):
        h = float(h)
        if not math.isfinite(h):
            raise ValueError(f"headings_deg[{i}] must be a finite number, got {h!r}")
        headings.append(h)
    W = tuple(float(w) for w in wind_velocity)
    glide = build_glide_schedule(path_deg, airspeed, segment_duration, transition_time, params,
                                 wind_velocity=(W[0], W[2]))
    vels = tuple(ground_velocity_3d(s.glide_angle_deg, h, s.airspeed, W)
                 for s, h in zip(glide.segments, headings, strict=True))
    p = tuple(float(v) for v in start_position)
    vertices = [p]
    for seg, v in zip(glide.segments, vels, strict=True):
        T = seg.end_time - seg.start_time
        p = (p[0] + v[0] * T, p[1] + v[1] * T, p[2] + v[2] * T)
        vertices.append(p)
    return Path3D(glide=glide, headings=tuple(math.radians(h) for h in headings),
                  ground_velocities=vels, vertices=tuple(vertices))


def vertices_array(path: Path3D) -> np.ndarray:
    """The desired path's vertices as an ``(n_segments + 1, 3)`` array [m] (for plotting)."""
    return np.array(path.vertices)
