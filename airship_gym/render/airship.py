"""The airship frames: the glide env's path in its vertical plane, the 6-DOF env's top view
and profile, each with the hull at its attitude, the ballast and the balloonet.

The attitude view draws the hull (the ellipsoid of the hull volume, fineness 4) at its pitch
with the ballast (the point mass at ``(r_y1, r_y3)`` in the body frame, to scale) and the
balloonet, whose disc fills with its air mass ``m_q`` over ``balloonet_mass_range``; the
glide env's also shows the target glide direction of the segment (green) and the flown one
(blue). Status line: time, segment, distance to the desired path, attitude angles.

Glide (720 x 360) reads the env's ``state`` (theta first; r_y1, r_y3 at 4, 5, m_q at 8, b1,
b3 last, in both state layouts), ``time``, ``schedule`` (``path_vertices``,
``segment_index``, ``segments``, ``path_deviation``), ``params.volume``,
``balloonet_mass_range`` and its flown trace ``_flown`` (a list of ``(b1, b3)``). 6-DOF
(720 x 360) reads ``state`` (R row-major at 0-8, b at 9-11, r_y at 18-20, m_q at 24),
``time``, ``schedule`` (``vertices``, ``segment_index``, ``segments``), ``params.volume``,
``balloonet_mass_range`` and ``_flown`` (a list of ``(b1, b2, b3)``).
"""

from __future__ import annotations

import math
from typing import Any

import numpy as np

from airship_gym.render import panel as ui
from airship_gym.render.raster import Canvas, finite_prefix

SIZE = (720, 360)
FINENESS = 4.0
"""Hull length over diameter of the drawn ellipsoid (the hull volume's)."""


def hull_length(volume: float) -> float:
    """Length [m] of the fineness-4 ellipsoid of ``volume`` [m^3]."""
    semi_b = (3.0 * volume / (16.0 * math.pi)) ** (1.0 / 3.0)
    return 2.0 * FINENESS * semi_b


def draw_hull(
    canvas: Canvas,
    center: tuple[float, float],
    length_px: float,
    angle: float,
    color: tuple[int, int, int] = ui.HULL,
    ballast: tuple[float, float] | None = None,
    px_per_m: float = 0.0,
    fill: float | None = None,
) -> None:
    """The hull ``length_px`` long at screen angle ``angle`` (counter-clockwise, radians)
    centered at ``center``; optionally the ballast at body ``(x forward, z down)`` [m] and
    the balloonet filled to ``fill`` in [0, 1]."""
    semi = length_px / 2.0
    canvas.ellipse(center, semi, semi / FINENESS, color, angle=angle, outline=ui.BLACK)
    cx, cy = center
    fwd = (math.cos(angle), -math.sin(angle))
    down = (math.sin(angle), math.cos(angle))
    if fill is not None:
        r_max = 0.75 * semi / FINENESS
        canvas.disc(center, r_max, ui.WHITE, outline=ui.GREY)
        f = min(max(fill, 0.0), 1.0)
        if f > 0.0:
            canvas.disc(center, r_max * math.sqrt(f), ui.SKY)
    if ballast is not None:
        r1, r3 = ballast
        bx = cx + px_per_m * (r1 * fwd[0] + r3 * down[0])
        by = cy + px_per_m * (r1 * fwd[1] + r3 * down[1])
        canvas.segment((cx, cy), (bx, by), ui.GREY, 1.0)
        canvas.disc((bx, by), max(3.0, 0.03 * length_px), ui.RED)
    if length_px >= 60:  # a nose mark: which end is forward
        canvas.disc((cx + 0.8 * semi * fwd[0], cy + 0.8 * semi * fwd[1]), 1.8, ui.BLACK)


def _bounds(xs: np.ndarray, ys: np.ndarray, pad: float) -> tuple[tuple[float, float], ...]:
    span = max(float(np.ptp(xs)), float(np.ptp(ys)), 1.0)
    m = pad * span
    return ((float(xs.min()) - m, float(xs.max()) + m), (float(ys.min()) - m, float(ys.max()) + m))


def _fill(mass: float, mass_range: tuple[float, float]) -> float:
    lo, hi = mass_range
    return (mass - lo) / (hi - lo) if hi > lo else 0.0


class _AirshipScene:
    """Shared parts: the canvases, the flown-path layer, the attitude view."""

    size = SIZE
    arrows = False

    def __init__(
        self, env: Any, width: int = SIZE[0], height: int = SIZE[1], title: str | None = None
    ) -> None:
        self.width, self.height, self.title = width, height, title
        self.attitude_width = max(60, round(0.28 * width))  # 200 of the default 720
        self.base = Canvas(width, height)
        self.layer = Canvas(width, height)
        self.canvas = Canvas(width, height)
        self.trace = ui.Trace(self.base, self.layer, ui.BLUE, 1.5)
        self._follower = ui.Follower()
        self._schedule = None
        self._last: dict[int, np.ndarray] = {}
        self.attitude = (width - self.attitude_width, ui.HEADER, width, height)
        self.hull_m = hull_length(float(env.params.volume))
        self.attitude_px = 0.8 * (self.attitude_width - 20)
        self.px_per_m = self.attitude_px / self.hull_m

    def _begin(self, env: Any) -> tuple[bool, Any]:
        """(Re)build the static picture when the schedule changed; the new flown points."""
        if env.schedule is not self._schedule:
            self._schedule = env.schedule
            self.base.pixels[...] = ui.WHITE
            self._build(env)

            self._follower = ui.Follower()
        restart, new = self._follower.new_points(env._flown)
        if restart:
            self.trace.clear()
            self._last = {}
            self._restart()
        return restart, new

    def _stroke(self, key: int, px: np.ndarray, clip: tuple[int, ...]) -> None:
        """Continue flown path ``key`` through pixels ``px``."""
        if key in self._last:
            px = np.concatenate([self._last[key], px])
        px = finite_prefix(px)
        if len(px):
            self.trace.draw_pixels(px, clip)
            self._last[key] = px[-1:].copy()

    def _attitude_view(
        self,
        c: Canvas,
        theta: float,
        ballast: tuple[float, float],
        fill: float,
        mass: float,
        target: float | None = None,
    ) -> None:
        left, top, right, bottom = self.attitude
        cx, cy = (left + right) / 2, top + 0.42 * (bottom - top)
        if math.isfinite(theta):
            draw_hull(
                c,
                (cx, cy),
                self.attitude_px,
                theta,
                ballast=ballast,
                px_per_m=self.px_per_m,
                fill=fill,
            )
            if target is not None:
                arrow = 0.45 * self.attitude_px
                c.arrow(
                    (cx, cy),
                    (cx + arrow * math.cos(target), cy - arrow * math.sin(target)),
                    ui.GREEN,
                    2.0,
                    8.0,
                )
        y = bottom - 50
        c.text(
            left + 10, y, f"theta  {math.degrees(theta):+6.1f} deg", ui.BLACK, background=ui.WHITE
        )
        c.text(left + 10, y + 15, f"ballast {ballast[0]:+5.2f} m", ui.RED, background=ui.WHITE)
        c.text(left + 10, y + 30, f"balloonet {mass:5.1f} kg", ui.BLUE, background=ui.WHITE)
        if self.arrows:
            c.text(left + 10, y - 15, "glide: target / flown", ui.GREEN, background=ui.WHITE)

    def _static_attitude(self) -> None:
        left, top, right, bottom = self.attitude
        self.base.rect(left, top + 6, left + 1, bottom - 6, ui.LIGHT)
        self.base.text(left + 10, top + 4, "attitude (to scale)", ui.GREY)
        cx = (left + right) / 2
        cy = top + 0.42 * (bottom - top)
        self.base.dashed(np.array([[left + 10, cy], [right - 10, cy]]), ui.LIGHT, 1.0)
        del cx

    def _build(self, env: Any) -> None:  # pragma: no cover - each scene builds its own
        raise NotImplementedError

    def _restart(self) -> None:
        """A new flown path begins (a scene with running sums resets them)."""


class GlideScene(_AirshipScene):
    """Frames of one glide env (see the module docstring)."""

    arrows = True

    def _build(self, env: Any) -> None:
        v = np.asarray(env.schedule.path_vertices, dtype=np.float64)
        self.vertices = v
        self.n_segments = len(env.schedule.segments)
        rect = (0, ui.HEADER, self.width - self.attitude_width, self.height)
        self.view = ui.Panel(rect, *_bounds(v[:, 0], -v[:, 1], 0.06), margin=10)
        base = self.base
        base.dashed(self.view.px(v[:, 0], -v[:, 1]), ui.BLACK, 1.2)
        ui.scale_bar(base, self.view, "m")
        ui.legend(
            base,
            10,
            ui.HEADER + 6,
            [("dashed", "desired path", ui.BLACK), ("line", "flown", ui.BLUE)],
        )
        self._static_attitude()
        ui.header(base, self.title or f"Airship glide ({self.n_segments} segments)")
        self.trace.clear()

    def frame(self, env: Any) -> np.ndarray:
        """The frame of ``env``'s current state (a new array)."""
        _restart, new = self._begin(env)
        if len(new):
            pts = np.asarray(new, dtype=np.float64).reshape(-1, 2)
            self._stroke(0, self.view.px(pts[:, 0], -pts[:, 1]), self.view.rect)
        frame = self.layer.pixels.copy()
        c = self.canvas.on(frame)
        s = env.state
        theta, r1, r3, m_q, b1, b3 = (float(s[i]) for i in (0, 4, 5, 8, -2, -1))
        t = float(env.time)
        seg = env.schedule.segment_index(t)
        target = math.radians(env.schedule.segments[seg].glide_angle_deg)
        if math.isfinite(b1 + b3 + theta) and self.view.contains(self.view.point(b1, -b3)):
            draw_hull(c, self.view.point(b1, -b3), 30.0, theta)
        self._attitude_view(c, theta, (r1, r3), _fill(m_q, env.balloonet_mass_range), m_q, target)
        left, top, right, bottom = self.attitude
        cx, cy = (left + right) / 2, top + 0.42 * (bottom - top)
        arrow = 0.45 * self.attitude_px
        flown = env._flown
        if len(flown) >= 2:
            (x0, z0), (x1, z1) = flown[-2], flown[-1]
            if math.hypot(x1 - x0, z1 - z0) > 1e-9:
                xi = math.atan2(-(z1 - z0), x1 - x0)
                c.arrow(
                    (cx, cy),
                    (cx + arrow * math.cos(xi), cy - arrow * math.sin(xi)),
                    ui.BLUE,
                    1.5,
                    7.0,
                )
        dev = env.schedule.path_deviation(b1, b3) if math.isfinite(b1 + b3) else math.nan
        ui.status(
            c,
            f"t {t:6.1f} s   segment {seg + 1}/{self.n_segments} (xi "
            f"{math.degrees(target):+.0f} deg)   path error {dev:+7.2f} m",
        )
        return frame


class SixdofScene(_AirshipScene):
    """Frames of one 6-DOF env (see the module docstring)."""

    def _build(self, env: Any) -> None:
        v = np.asarray(env.schedule.vertices, dtype=np.float64)
        self.vertices = v
        self._legs_start, self._legs_end = v[:-1].tolist(), v[1:].tolist()
        self.n_segments = len(env.schedule.segments)
        split = (self.width - self.attitude_width) // 2
        self.top = ui.Panel(
            (0, ui.HEADER, split, self.height), *_bounds(v[:, 1], v[:, 0], 0.08), margin=10
        )
        along = np.concatenate([[0.0], np.cumsum(np.hypot(*np.diff(v[:, :2], axis=0).T))])
        self.side = ui.Panel(
            (split, ui.HEADER, self.width - self.attitude_width, self.height),
            *_bounds(along, -v[:, 2], 0.08),
            margin=10,
        )
        base = self.base
        base.dashed(self.top.px(v[:, 1], v[:, 0]), ui.BLACK, 1.2)
        base.dashed(self.side.px(along, -v[:, 2]), ui.BLACK, 1.2)
        base.rect(split, ui.HEADER + 6, split + 1, self.height - 6, ui.LIGHT)
        base.text(10, ui.HEADER + 4, "top view (north up)", ui.GREY)
        base.text(split + 10, ui.HEADER + 4, "profile", ui.GREY)
        ui.scale_bar(base, self.top, "m")
        ui.scale_bar(base, self.side, "m")
        ui.legend(
            base,
            10,
            self.height - 36,
            [("dashed", "desired", ui.BLACK), ("line", "flown", ui.BLUE)],
        )
        self._static_attitude()
        ui.header(base, self.title or f"Airship 6-DOF ({self.n_segments} segments)")
        self.trace.clear()
        self._restart()

    def _restart(self) -> None:
        self._along = 0.0
        self._prev: tuple[float, float] | None = None

    def frame(self, env: Any) -> np.ndarray:
        """The frame of ``env``'s current state (a new array)."""
        _restart, new = self._begin(env)
        if len(new):
            pts = np.asarray(new, dtype=np.float64).reshape(-1, 3)
            self._stroke(0, self.top.px(pts[:, 1], pts[:, 0]), self.top.rect)
            horiz = pts[:, :2]
            if self._prev is not None:
                horiz = np.concatenate([[self._prev], horiz])
                steps = np.hypot(*np.diff(horiz, axis=0).T)
            else:
                steps = np.concatenate([[0.0], np.hypot(*np.diff(horiz, axis=0).T)])
            along = self._along + np.cumsum(steps)
            self._stroke(1, self.side.px(along, -pts[:, 2]), self.side.rect)
            if np.isfinite(along[-1]):
                self._along = float(along[-1])
                self._prev = (float(pts[-1, 0]), float(pts[-1, 1]))
        frame = self.layer.pixels.copy()
        c = self.canvas.on(frame)
        s = env.state
        R31, R32, R33 = float(s[6]), float(s[7]), float(s[8])
        psi = math.atan2(float(s[3]), float(s[0]))
        theta = -math.asin(min(max(R31, -1.0), 1.0)) if math.isfinite(R31) else math.nan
        phi = math.atan2(R32, R33)
        b = (float(s[9]), float(s[10]), float(s[11]))
        r1, r3, m_q = float(s[18]), float(s[20]), float(s[24])
        if all(math.isfinite(x) for x in (*b, psi, theta)):
            for view, point, angle in (
                (self.top, (b[1], b[0]), math.pi / 2 - psi),
                (self.side, (self._along, -b[2]), theta),
            ):
                if view.contains(view.point(*point)):
                    draw_hull(c, view.point(*point), 24.0, angle)
        self._attitude_view(c, theta, (r1, r3), _fill(m_q, env.balloonet_mass_range), m_q)
        t = float(env.time)
        seg = env.schedule.segment_index(t)
        ui.status(
            c,
            f"t {t:6.1f} s   segment {seg + 1}/{self.n_segments}   path error "
            f"{self._distance(b):6.2f} m   heading {math.degrees(psi):+6.1f}   roll "
            f"{math.degrees(phi):+5.1f} deg",
        )
        return frame

    def _distance(self, b: tuple[float, float, float]) -> float:
        """Distance [m] from ``b`` to the desired 3-D polyline."""
        best = math.inf
        for a, e in zip(self._legs_start, self._legs_end, strict=True):
            d = [e[k] - a[k] for k in range(3)]
            ll = d[0] * d[0] + d[1] * d[1] + d[2] * d[2]
            t = 0.0 if ll <= 0 else sum((b[k] - a[k]) * d[k] for k in range(3)) / ll
            t = min(max(t, 0.0), 1.0)
            best = min(best, math.dist(b, [a[k] + t * d[k] for k in range(3)]))
        return best
