"""Anti-aliased drawing into an ``(H, W, 3)`` uint8 numpy array: the pixels of the fast
renderer (:mod:`airship_gym.render`), with no drawing library.

Coordinates are pixels, x to the right and y down; pixel ``(i, j)`` covers
``[i, i + 1) x [j, j + 1)``. A shape's coverage of a pixel comes from the signed distance of
the pixel's center to the shape (one pixel of anti-aliased edge); the loops are compiled
(:mod:`airship_gym.render.kernels`), so a primitive costs microseconds and touches only the
pixels of its box: a frame costs what is drawn on it, not its size. Text comes from
:mod:`airship_gym.render.font`.
"""

from __future__ import annotations

import math
from collections.abc import Sequence

import numpy as np

from airship_gym.render import font, kernels

Color = tuple[int, int, int]


def _rgb(color: Color) -> tuple[float, float, float]:
    r, g, b = color
    return float(r), float(g), float(b)


class Canvas:
    """An RGB image to draw on (``pixels``, ``(height, width, 3)`` uint8, C-contiguous)."""

    def __init__(self, width: int, height: int, background: Color = (255, 255, 255)) -> None:
        self.width, self.height = int(width), int(height)
        self.pixels = np.empty((self.height, self.width, 3), dtype=np.uint8)
        self.pixels[...] = background
        self._coverage = np.zeros((self.height, self.width), dtype=np.float32)
        self.clip = (0, 0, self.width, self.height)

    def copy_from(self, other: Canvas) -> None:
        """Make this canvas a copy of ``other`` (same size)."""
        np.copyto(self.pixels, other.pixels)

    def on(self, pixels: np.ndarray) -> Canvas:
        """This canvas drawing into ``pixels`` (same shape, C-contiguous) instead: the frame
        being made."""
        self.pixels = pixels
        return self

    # ------------------------------------------------------------------ strokes
    def polyline(
        self,
        points: np.ndarray,
        color: Color,
        width: float = 1.0,
        clip: Sequence[int] | None = None,
    ) -> None:
        """A stroke of ``width`` pixels through ``points`` ``(N, 2)`` (round joints and caps;
        the polyline ends at its first non-finite point)."""
        pts = np.ascontiguousarray(points, dtype=np.float64).reshape(-1, 2)
        left, top, right, bottom = self.clip if clip is None else clip
        kernels.stroke(
            self.pixels,
            self._coverage,
            pts,
            max(width, 1.0) / 2.0,
            min(width, 1.0),
            *_rgb(color),
            int(left),
            int(top),
            int(right),
            int(bottom),
        )

    def segment(
        self, p0: Sequence[float], p1: Sequence[float], color: Color, width: float = 1.0
    ) -> None:
        """A straight stroke (round caps) from ``p0`` to ``p1``, ``width`` pixels wide."""
        self.polyline(np.array([p0, p1], dtype=np.float64), color, width)

    def dashed(
        self,
        points: np.ndarray,
        color: Color,
        width: float = 1.0,
        dash: float = 6.0,
        gap: float = 4.0,
    ) -> None:
        """A dashed stroke through ``points``: ``dash`` pixels drawn, ``gap`` left out."""
        pts = finite_prefix(np.asarray(points, dtype=np.float64).reshape(-1, 2))
        if len(pts) < 2:
            return
        along = np.concatenate([[0.0], np.cumsum(np.hypot(*np.diff(pts, axis=0).T))])
        period = dash + gap
        for start in np.arange(0.0, along[-1], period):
            stop = min(start + dash, along[-1])
            inner = (along > start) & (along < stop)
            piece = np.concatenate([[_at(pts, along, start)], pts[inner], [_at(pts, along, stop)]])
            self.polyline(piece, color, width)

    def arrow(
        self,
        start: Sequence[float],
        end: Sequence[float],
        color: Color,
        width: float = 2.0,
        head: float = 7.0,
    ) -> None:
        """A stroke from ``start`` to ``end`` with a filled head of length ``head``."""
        (x0, y0), (x1, y1) = start, end
        length = math.hypot(x1 - x0, y1 - y0)
        if not math.isfinite(length) or length < 1e-9:
            return
        ux, uy = (x1 - x0) / length, (y1 - y0) / length
        h = min(head, 0.6 * length)
        bx, by = x1 - h * ux, y1 - h * uy
        self.segment((x0, y0), (bx, by), color, width)
        half = 0.45 * h + 0.5 * width
        self.polygon(
            [(x1, y1), (bx - half * uy, by + half * ux), (bx + half * uy, by - half * ux)], color
        )

    # ------------------------------------------------------------------ filled shapes
    def ellipse(
        self,
        center: Sequence[float],
        semi_x: float,
        semi_y: float,
        color: Color | None,
        angle: float = 0.0,
        outline: Color | None = None,
        outline_width: float = 1.0,
    ) -> None:
        """An ellipse with semi-axes ``semi_x`` (along the direction ``angle``, radians
        counter-clockwise on the screen) and ``semi_y``, filled with ``color`` (None: not
        filled), optionally outlined."""
        cx, cy = (float(v) for v in center)
        if not (math.isfinite(cx) and math.isfinite(cy) and math.isfinite(angle)):
            return
        fill = (0, 0, 0) if color is None else color
        ring = (0, 0, 0) if outline is None else outline
        kernels.ellipse(
            self.pixels,
            cx,
            cy,
            max(float(semi_x), 0.5),
            max(float(semi_y), 0.5),
            float(angle),
            color is not None,
            *_rgb(fill),
            outline is not None,
            float(outline_width),
            *_rgb(ring),
            *self.clip,
        )

    def disc(
        self,
        center: Sequence[float],
        radius: float,
        color: Color | None,
        outline: Color | None = None,
    ) -> None:
        """A filled (``color``) and/or outlined circle."""
        self.ellipse(center, radius, radius, color, outline=outline)

    def polygon(self, vertices: Sequence[Sequence[float]], color: Color) -> None:
        """A filled convex polygon (vertices in either order)."""
        v = np.asarray(vertices, dtype=np.float64).reshape(-1, 2)
        if len(v) < 3 or not np.isfinite(v).all():
            return
        kernels.polygon(
            self.pixels,
            np.ascontiguousarray(v[:, 0]),
            np.ascontiguousarray(v[:, 1]),
            *_rgb(color),
            *self.clip,
        )

    def rect(self, x0: float, y0: float, x1: float, y1: float, color: Color) -> None:
        """A filled axis-aligned rectangle (pixel-aligned, no anti-aliasing)."""
        xa, ya = max(round(x0), 0), max(round(y0), 0)
        xb, yb = min(round(x1), self.width), min(round(y1), self.height)
        if xa < xb and ya < yb:
            self.pixels[ya:yb, xa:xb] = color

    # ------------------------------------------------------------------ text
    def text(
        self,
        x: float,
        y: float,
        text: str,
        color: Color = (0, 0, 0),
        size: int = font.DEFAULT_SIZE,
        anchor: str = "left",
        background: Color | None = None,
    ) -> int:
        """Draw ``text`` with its top-left (``anchor="left"``; ``"right"``: top-right,
        ``"center"``: top-center) at ``(x, y)``; the width drawn [px]. With ``background``
        (the uniform color under the text, e.g. a header's) the text box is written in one
        look-up instead of blended."""
        w = font.text_width(text, size)
        left = round({"left": x, "right": x - w, "center": x - w / 2}[anchor])
        cells, codes = font.atlas_codes(text, size)
        table = _blend_table(color, (255, 255, 255) if background is None else background)
        kernels.text(
            self.pixels, left, round(y), cells, codes, table, background is None, *_rgb(color)
        )
        return w


def finite_prefix(pts: np.ndarray) -> np.ndarray:
    """The rows of ``pts`` before its first non-finite one (a lost episode's last point),
    the coordinates bounded (a stroke far off the canvas stays off it)."""
    finite = np.isfinite(pts).all(axis=1)
    if not finite.all():
        pts = pts[: int(np.argmin(finite))]
    return np.clip(pts, -1e6, 1e6)


def _at(pts: np.ndarray, along: np.ndarray, s: float) -> np.ndarray:
    """The point at arc length ``s`` of the polyline ``pts`` (arc lengths ``along``)."""
    i = min(max(int(np.searchsorted(along, s, side="right")) - 1, 0), len(pts) - 2)
    span = along[i + 1] - along[i]
    t = 0.0 if span <= 0 else (s - along[i]) / span
    return pts[i] + t * (pts[i + 1] - pts[i])


_TABLES: dict[tuple[Color, Color], np.ndarray] = {}


def _blend_table(color: Color, background: Color) -> np.ndarray:
    """``(256, 3)`` uint8: ``color`` over ``background`` at coverage ``i / 255``."""
    key = (tuple(color), tuple(background))
    if key not in _TABLES:
        a = np.arange(256, dtype=np.float64)[:, None] / 255.0
        fg, bg = np.asarray(color, np.float64), np.asarray(background, np.float64)
        _TABLES[key] = (bg + (fg - bg) * a + 0.5).astype(np.uint8)
    return _TABLES[key]
