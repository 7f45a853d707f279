"""Frame timing of the envs' videos: which steps become frames and how fast they play.

A video keeps every ``render_every``-th control step (and the episode's first state), played
at ``render_fps = render_speedup / (render_every * control_period)``: in real time when
``render_speedup`` is 1 (PVTOL), ``render_speedup`` times faster than flown for the slow
airship (10). ``render_fps`` is at most :data:`MAX_RENDER_FPS` (50: browsers clamp GIF frame
delays under 20 ms); ``render_every=None`` picks the smallest ``render_every`` within it
whose frame delay is a whole number of centiseconds (a GIF's unit: the GIF plays at the
same rate as the MP4), or the smallest within it when none is. The three numbers are in
the env's ``metadata``.

Gymnasium's ``RecordVideo`` keeps every step, so its video plays ``render_every`` times
slower than declared: :class:`airship_gym.render.video.RecordVideo` keeps every
``render_every``-th (or pass ``render_every=1``, when the control period allows it).
"""

from __future__ import annotations

import math
from typing import Any

from airship_gym.validation import check_int

MAX_RENDER_FPS = 50.0
RENDER_MODES = ("rgb_array", "human")
MAX_RENDER_EVERY = 1_000_000


def frame_timing(
    control_period: float, speedup: float, render_every: int | None = None
) -> tuple[int, float]:
    """``(render_every, render_fps)`` of an env stepping every ``control_period`` seconds
    whose video plays ``speedup`` times faster than flown (``render_every=None``: the
    smallest within :data:`MAX_RENDER_FPS`)."""
    least = max(1, math.ceil(speedup / (MAX_RENDER_FPS * control_period) - 1e-9))
    if render_every is None:
        every = next(
            (
                k
                for k in range(least, 100 * least + 1)
                if _whole_centiseconds(k * control_period / speedup)
            ),
            least,
        )
    else:
        every = check_int("render_every", render_every, 1, MAX_RENDER_EVERY)
        if every < least:
            raise ValueError(
                f"render_every={every} plays {speedup / (every * control_period):g} frames per "
                f"second (a frame every {every} control period(s) of {control_period:g} s, "
                f"{speedup:g}x real time); at most {MAX_RENDER_FPS:g}: render_every must be "
                f">= {least}"
            )
    fps = speedup / (every * control_period)
    return every, (round(fps) if abs(fps - round(fps)) < 1e-9 else fps)


def _whole_centiseconds(seconds: float) -> bool:
    cs = seconds * 100.0
    return abs(cs - round(cs)) < 1e-6 * max(cs, 1.0)


def render_metadata(
    metadata: dict[str, Any], control_period: float, speedup: float, render_every: int | None = None
) -> dict[str, Any]:
    """``metadata`` with the frame timing: ``render_fps``, ``render_every``,
    ``render_speedup`` (:func:`frame_timing`)."""
    every, fps = frame_timing(control_period, speedup, render_every)
    return {**metadata, "render_fps": fps, "render_every": every, "render_speedup": speedup}
