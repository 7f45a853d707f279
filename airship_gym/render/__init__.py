"""Fast frames of the envs, drawn straight into a numpy pixel array.

Each env has a scene (:mod:`airship_gym.render.pvtol`, :mod:`airship_gym.render.airship`):
the static picture (reference, desired path, legend, header) is drawn once per episode
layout, the flown path is added a few points per frame into a kept layer, and a frame is one
copy of that layer plus the vehicle at its attitude and a status line (under 2 ms at the
default size: ``airship-gym bench --render``). :class:`Renderer` is what an env holds: it
builds the scene on the first frame and, for ``render_mode="human"``, shows the frames in a
pygame window (:mod:`airship_gym.render.window`). Frame timing (which steps a video keeps,
at what rate it plays): :mod:`airship_gym.render.timing`. The print-quality matplotlib
figure of the same state: :func:`figure_frame` (:mod:`airship_gym.render.figures`).

This package imports no env module: a scene reads the attributes its docstring lists.
"""

from __future__ import annotations

from typing import Any

import gymnasium as gym
import numpy as np

from airship_gym.render.timing import (
    MAX_RENDER_FPS,
    RENDER_MODES,
    frame_timing,
    render_metadata,
)

__all__ = [
    "MAX_RENDER_FPS",
    "RENDER_MODES",
    "Renderer",
    "figure_frame",
    "frame_timing",
    "render_metadata",
    "set_frame_size",
]


class Renderer:
    """The frames of one env: ``scene_class(env, width, height)`` built on the first frame
    (again after :func:`set_frame_size`), shown in a window for ``render_mode="human"``
    (checked at construction: a missing pygame or display raises here)."""

    def __init__(
        self, scene_class: type, render_mode: str, metadata: dict[str, Any], title: str
    ) -> None:
        self.scene_class, self.render_mode = scene_class, render_mode
        self.every = int(metadata.get("render_every", 1))
        self.size: tuple[int, int] = tuple(scene_class.size)  # type: ignore[assignment]
        self.scene: Any = None
        self.window: Any = None
        self.title: str | None = None  # the header's first line (None: the scene's)
        if render_mode == "human":
            from airship_gym.render.window import Window, check_display

            check_display()
            self.window = Window(title, metadata["render_fps"])

    def frame(self, env: Any) -> np.ndarray:
        """A new ``(H, W, 3)`` uint8 frame of ``env``'s current state."""
        if self.scene is None:
            self.scene = self.scene_class(env, *self.size, title=self.title)
        return self.scene.frame(env)

    def render(self, env: Any, step: int, started: bool) -> np.ndarray | None:
        """``env.render()``: the frame (``rgb_array``); or (``human``) show it when ``step``
        (control steps since reset) is a multiple of ``render_every``. None before the
        first reset (``started`` false)."""
        if not started:
            return None
        if self.window is None:
            return self.frame(env)
        if step % self.every == 0 or getattr(env, "_episode_over", False):
            self.window.show(self.frame(env))
        return None

    def close(self) -> None:
        if self.window is not None:
            self.window.close()

    def __getstate__(self) -> dict[str, Any]:
        state = self.__dict__.copy()
        state["scene"] = None  # rebuilt on the next frame
        return state


def render_env(env: Any, renderer: Renderer | None, step: int, started: bool) -> np.ndarray | None:
    """The body of an env's ``render()``: warn without a render mode (Gymnasium's rule)."""
    if renderer is None:
        gym.logger.warn("render() called without a render_mode; pass render_mode=...")
        return None
    return renderer.render(env, step, started)


def set_frame_size(env: gym.Env, width: int, height: int, title: str | None = None) -> None:
    """Draw ``env``'s next frames at ``width`` x ``height`` pixels, with ``title`` as the
    header's first line if given (a video's tiles)."""
    renderer = getattr(env.unwrapped, "_renderer", None)
    if renderer is None:
        raise ValueError("set_frame_size: the env has no render_mode")
    renderer.size, renderer.scene = (int(width), int(height)), None
    renderer.title = title


def figure_frame(env: gym.Env) -> np.ndarray:
    """The print-quality matplotlib frame of ``env``'s current state (~40-160 ms; any
    render mode): :func:`airship_gym.render.figures.figure_frame`."""
    from airship_gym.render import figures

    return figures.figure_frame(env.unwrapped)


def declare_constructor(env_class: type, table: Any, note: str = "") -> None:
    """``env_class``'s manual (its docstring's ``{arguments}`` table: ``table``'s rows and the
    ``render_mode`` / ``render_every`` keywords, ``note`` appended to their meanings) and its
    constructor's signature (the table's arguments, then the two keywords)."""
    import inspect

    from airship_gym.arguments import with_arguments_table

    env_class.__doc__ = with_arguments_table(
        env_class.__doc__ or "", table,
        ("``render_mode``", "str or None", "None", "-", '"rgb_array", "human"',
         "gymnasium" + note),
        ("``render_every``", "int or None", "None", "steps", ">= 1",
         "a video frame every k steps" + note))
    env_class.__init__.__signature__ = table.signature(  # type: ignore[attr-defined]
        inspect.Parameter("render_mode", inspect.Parameter.KEYWORD_ONLY, default=None),
        inspect.Parameter("render_every", inspect.Parameter.KEYWORD_ONLY, default=None))
