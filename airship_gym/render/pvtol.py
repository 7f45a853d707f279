"""The PVTOL frame: the aircraft at its roll angle over the reference circle(s).

Drawn (480 x 480 by default): the reference (dashed; the maneuver's second circle lighter),
the flown path, the reference point ``(y_d, z_d)`` now, the aircraft -- its wing along the
body axis ``(cos phi, sin phi)`` and its thrust arrow along ``(-sin phi, cos phi)`` (eq 5)
-- and a status line: time, tracking error, roll angle and the plant's epsilon.

Reads the env's ``state`` (y, y', z, z', phi, phi'), ``time``, ``reference`` (``radius``,
``radius2``, ``sample``), ``reference_name``, ``initial_state``, ``epsilon`` and its flown
trace ``_trace`` (a list of ``(y, z)``, kept while a render mode is set).
"""

from __future__ import annotations

import math
from typing import Any

import numpy as np

from airship_gym.render import panel as ui
from airship_gym.render.raster import Canvas, finite_prefix

SIZE = (480, 480)


class PVTOLScene:
    """Frames of one PVTOL env (see the module docstring)."""

    size = SIZE

    def __init__(
        self, env: Any, width: int = SIZE[0], height: int = SIZE[1], title: str | None = None
    ) -> None:
        self.width, self.height = width, height
        self.title = title
        self._reference = None
        self._follower = ui.Follower()
        self.base = Canvas(width, height)
        self.layer = Canvas(width, height)
        self.canvas = Canvas(width, height)  # draws into each new frame
        self.trace = ui.Trace(self.base, self.layer, ui.BLUE, 1.5)
        self._build(env)

    def _build(self, env: Any) -> None:
        """The static picture of ``env``'s reference."""
        ref = env.reference
        self._reference = ref
        radii = [ref.radius] + ([ref.radius2] if env.reference_name == "maneuver" else [])
        y0, z0 = env.initial_state[0], env.initial_state[2]
        lim = max(max(radii), abs(y0), abs(z0)) + 0.8
        self.view = ui.Panel(
            (0, ui.HEADER, self.width, self.height), (-lim, lim), (-lim, lim), margin=4
        )
        self.clip = self.view.rect
        self.size_unit = 0.12 * lim  # the aircraft's drawing scale [world units]
        base = self.base
        base.pixels[...] = ui.WHITE
        axes = self.view.px(np.array([-lim, lim]), np.array([0.0, 0.0]))
        base.polyline(axes, ui.LIGHT, 1.0)
        base.polyline(self.view.px(np.array([0.0, 0.0]), np.array([-lim, lim])), ui.LIGHT, 1.0)
        th = np.linspace(0.0, 2.0 * np.pi, 361)
        for i, r in enumerate(radii):
            base.dashed(
                self.view.px(r * np.cos(th), r * np.sin(th)), (170, 170, 170) if i else ui.GREY, 1.2
            )
        ui.scale_bar(base, self.view, "")
        ui.legend(
            base,
            10,
            self.height - 52,
            [
                ("dashed", "reference", ui.GREY),
                ("line", "flown", ui.BLUE),
                ("dot", "reference now", ui.RED),
            ],
        )
        title = self.title or f"PVTOL tracking ({env.reference_name})"
        ui.header(base, title)
        self.trace.clear()
        self._follower = ui.Follower()

    def frame(self, env: Any) -> np.ndarray:
        """The frame of ``env``'s current state (a new array)."""
        if env.reference is not self._reference:
            self._build(env)
        restart, new = self._follower.new_points(env._trace)
        if restart:
            self.trace.clear()
            self._last = None
        if len(new):
            px = self.view.px(*np.asarray(new, dtype=np.float64).reshape(-1, 2).T)
            if not restart and self._last is not None:
                px = np.concatenate([self._last, px])
            px = finite_prefix(px)
            if len(px):
                self.trace.draw_pixels(px, self.clip)
                self._last = px[-1:].copy()
        frame = self.layer.pixels.copy()
        c = self.canvas.on(frame)
        y, _, z, _, phi, _ = (float(v) for v in env.state)
        t = float(env.time)
        r = env.reference.sample(t)
        yd, zd = float(r.y[0]), float(r.z[0])
        c.disc(self.view.point(yd, zd), 4.0, ui.RED)
        if math.isfinite(y + z + phi) and self.view.contains(self.view.point(y, z)):
            s = self.size_unit
            cp, sp = math.cos(phi), math.sin(phi)
            wing = self.view.px(
                np.array([y - 1.5 * s * cp, y + 1.5 * s * cp]),
                np.array([z - 1.5 * s * sp, z + 1.5 * s * sp]),
            )
            c.arrow(
                self.view.point(y, z),
                self.view.point(y - 2.0 * s * sp, z + 2.0 * s * cp),
                ui.ORANGE,
                2.0,
                8.0,
            )
            c.polyline(wing, ui.BLACK, 4.0)
            c.disc(self.view.point(y, z), 2.5, ui.BLACK)
        err = math.hypot(y - yd, z - zd)
        text = f"t {t:7.2f} s   |e| {err:8.2e}   phi {phi:+6.3f} rad"
        if self.width >= 400:  # (the tiles of a video are narrower)
            text += f"   eps {float(env.epsilon):.2f}"
        ui.status(c, text)
        return frame
