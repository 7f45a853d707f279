"""Headless rendering helpers shared by the envs: matplotlib figures as RGB arrays.

Figures for ``render_mode="rgb_array"`` are built on the Agg canvas directly (no pyplot, no
global figure registry, works without a display); :func:`figure_to_rgb_array` turns one into
the ``(H, W, 3)`` uint8 frame Gymnasium expects.
"""

from __future__ import annotations

import numpy as np
from matplotlib.backends.backend_agg import FigureCanvasAgg
from matplotlib.figure import Figure


def agg_figure(width_px: int = 480, height_px: int = 480, dpi: int = 96) -> Figure:
    """A figure of ``width_px`` x ``height_px`` pixels attached to an Agg canvas."""
    fig = Figure(figsize=(width_px / dpi, height_px / dpi), dpi=dpi)
    FigureCanvasAgg(fig)
    return fig


def figure_to_rgb_array(fig: Figure) -> np.ndarray:
    """Draw ``fig`` and return its pixels as a new ``(H, W, 3)`` uint8 array."""
    canvas = fig.canvas
    if not isinstance(canvas, FigureCanvasAgg):
        canvas = FigureCanvasAgg(fig)
    canvas.draw()
    return np.array(canvas.buffer_rgba(), dtype=np.uint8)[..., :3].copy()
