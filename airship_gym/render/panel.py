"""Layout pieces shared by the scenes: a panel mapping world coordinates to pixels with
equal scales, the flown-path layer drawn incrementally, the legend and the header."""

from __future__ import annotations

import math
from collections.abc import Sequence

import numpy as np

from airship_gym.render import font, kernels
from airship_gym.render.raster import Canvas, Color

WHITE: Color = (255, 255, 255)
BLACK: Color = (0, 0, 0)
GREY: Color = (110, 110, 110)
LIGHT: Color = (225, 225, 225)
BLUE: Color = (31, 119, 180)
ORANGE: Color = (255, 127, 14)
GREEN: Color = (44, 160, 44)
RED: Color = (214, 39, 40)
SKY: Color = (158, 202, 225)
HULL: Color = (205, 205, 205)

HEADER = 34
"""Height of the header [px]: the title line and the status line."""


class Panel:
    """A rectangle of the canvas showing the world box ``(x0, x1) x (y0, y1)`` at one scale
    on both axes (centered; world y up), with ``margin`` pixels kept free inside it."""

    def __init__(
        self,
        rect: Sequence[int],
        x_range: Sequence[float],
        y_range: Sequence[float],
        margin: int = 12,
    ) -> None:
        self.rect = tuple(int(v) for v in rect)  # (left, top, right, bottom) [px]
        left, top, right, bottom = self.rect
        w = max(right - left - 2 * margin, 1)
        h = max(bottom - top - 2 * margin, 1)
        (x0, x1), (y0, y1) = x_range, y_range
        span_x, span_y = max(x1 - x0, 1e-9), max(y1 - y0, 1e-9)
        self.scale = min(w / span_x, h / span_y)  # pixels per world unit
        self.cx = (left + right) / 2 - self.scale * (x0 + x1) / 2
        self.cy = (top + bottom) / 2 + self.scale * (y0 + y1) / 2

    def px(self, x: np.ndarray | float, y: np.ndarray | float) -> np.ndarray:
        """Pixel coordinates ``(..., 2)`` of world points."""
        x, y = np.asarray(x, dtype=np.float64), np.asarray(y, dtype=np.float64)
        return np.stack([self.cx + self.scale * x, self.cy - self.scale * y], axis=-1)

    def point(self, x: float, y: float) -> tuple[float, float]:
        """Pixel coordinates of one world point (plain floats)."""
        return self.cx + self.scale * x, self.cy - self.scale * y

    def contains(self, point: tuple[float, float]) -> bool:
        """Whether the pixel ``point`` lies inside the panel."""
        left, top, right, bottom = self.rect
        x, y = point
        return left <= x < right and top <= y < bottom

    def frame(self, canvas: Canvas, color: Color = LIGHT) -> None:
        """A one-pixel border around the panel."""
        left, top, right, bottom = self.rect
        canvas.rect(left, top, right, top + 1, color)
        canvas.rect(left, bottom - 1, right, bottom, color)
        canvas.rect(left, top, left + 1, bottom, color)
        canvas.rect(right - 1, top, right, bottom, color)


def nice_step(span: float, target: int = 5) -> float:
    """A 1, 2 or 5 times a power of ten step giving about ``target`` intervals over ``span``."""
    raw = max(span, 1e-12) / target
    power = 10.0 ** math.floor(math.log10(raw))
    return next(m * power for m in (1.0, 2.0, 5.0, 10.0) if m * power >= raw)


def scale_bar(canvas: Canvas, panel: Panel, unit: str, color: Color = GREY) -> None:
    """A bar of a round length in the panel's bottom-right corner, labelled."""
    left, _top, right, bottom = panel.rect
    length = nice_step((right - left) / panel.scale / 4, 1)
    px = length * panel.scale
    x1, y = right - 10, bottom - 10
    canvas.polyline(np.array([[x1 - px, y], [x1, y]]), color, 2.0)
    canvas.polyline(np.array([[x1 - px, y - 3], [x1 - px, y + 3]]), color, 1.0)
    canvas.polyline(np.array([[x1, y - 3], [x1, y + 3]]), color, 1.0)
    canvas.text(x1 - px / 2, y - 17, f"{length:g} {unit}".strip(), color, anchor="center")


def legend(canvas: Canvas, x: int, y: int, entries: Sequence[tuple[str, str, Color]]) -> None:
    """Legend lines at ``(x, y)`` (top-left): ``(kind, label, color)`` with kind ``"line"``,
    ``"dashed"`` or ``"dot"``."""
    line_h = font.metrics()[1] + 2
    for i, (kind, label, color) in enumerate(entries):
        cy = y + i * line_h + line_h / 2
        if kind == "dot":
            canvas.disc((x + 9, cy), 3.5, color)
        elif kind == "dashed":
            canvas.dashed(np.array([[x, cy], [x + 18, cy]]), color, 1.5, dash=5, gap=3)
        else:
            canvas.polyline(np.array([[x, cy], [x + 18, cy]]), color, 2.0)
        canvas.text(x + 24, cy - line_h / 2 + 1, label, GREY)


def header(canvas: Canvas, title: str) -> None:
    """The header's title line (the status line goes under it, :func:`status`)."""
    canvas.rect(0, 0, canvas.width, HEADER, WHITE)
    canvas.text(8, 3, title, BLACK, background=WHITE)


def status(canvas: Canvas, text: str) -> None:
    """The header's status line."""
    canvas.text(8, 3 + font.metrics()[1], text, BLACK, background=WHITE)


class Follower:
    """Follows a growing list of points (an env's flown trace): :meth:`new_points` gives the
    points added since the last call, and whether the list was replaced (a new episode) or
    shortened since, in which case all of it is new."""

    def __init__(self) -> None:
        self._source: object = None
        self._seen = 0

    def new_points(self, points: Sequence) -> tuple[bool, Sequence]:
        restart = points is not self._source or len(points) < self._seen
        if restart:
            self._source, self._seen = points, 0
        new = points[self._seen :]
        self._seen = len(points)
        return restart, new


class Trace:
    """Flown paths drawn into the canvas ``layer`` over the canvas ``base``, a few points at
    a time: the coverage of every pixel drawn so far is kept, so a pixel is blended once from
    ``base`` however many pieces cross it (a path looks as if drawn in one stroke)."""

    def __init__(self, base: Canvas, layer: Canvas, color: Color, width: float = 1.5) -> None:
        self.base, self.layer = base, layer
        self.color = tuple(float(c) for c in color)
        self.width = width
        self.coverage = np.zeros((base.height, base.width), dtype=np.float32)

    def clear(self) -> None:
        """Back to ``base``, nothing drawn."""
        self.layer.copy_from(self.base)
        self.coverage[...] = 0.0

    def draw_pixels(self, px: np.ndarray, clip: Sequence[int]) -> None:
        """Add the stroke through pixel points ``px`` ``(n, 2)`` to the layer, inside the
        rectangle ``clip`` ``(left, top, right, bottom)`` (it ends at a non-finite point)."""
        pts = np.ascontiguousarray(px, dtype=np.float64).reshape(-1, 2)
        left, top, right, bottom = (int(v) for v in clip)
        kernels.trace(
            self.layer.pixels,
            self.base.pixels,
            self.coverage,
            pts,
            max(self.width, 1.0) / 2.0,
            min(self.width, 1.0),
            *self.color,
            left,
            top,
            right,
            bottom,
        )
