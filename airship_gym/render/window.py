"""The ``render_mode="human"`` window: frames shown with pygame (the ``render`` extra), at
the env's ``render_fps``.

Without pygame the window is refused with the install command; without a display (no
``DISPLAY`` / ``WAYLAND_DISPLAY`` and no SDL video driver that opens one) it is refused with
a message naming the missing display, at the env's construction, not at its first step.
``SDL_VIDEODRIVER=dummy`` opens a window with no screen (the tests' way).
"""

from __future__ import annotations

import os
from typing import Any

import numpy as np
from gymnasium.error import DependencyNotInstalled

INSTALL_HINT = "pip install 'airship-gym[render]'"


class NoDisplayError(RuntimeError):
    """``render_mode="human"`` on a machine where no window can be opened."""


def _pygame() -> Any:
    os.environ.setdefault("PYGAME_HIDE_SUPPORT_PROMPT", "1")  # no banner on stdout
    try:
        import pygame
    except ImportError as exc:
        raise DependencyNotInstalled(
            f'render_mode="human" needs pygame: {INSTALL_HINT} (pygame-ce); '
            'render_mode="rgb_array" needs nothing more'
        ) from exc
    return pygame


HEADLESS_DRIVERS = ("offscreen", "dummy")
"""SDL video drivers that open no window on a screen: SDL falls back to them where it finds
no display, so one of them is accepted only when ``SDL_VIDEODRIVER`` asks for it."""


def check_display() -> None:
    """Raise unless a window can be opened on a screen (pygame installed, a display
    reachable), or ``SDL_VIDEODRIVER`` names a headless driver on purpose."""
    pygame = _pygame()
    asked = os.environ.get("SDL_VIDEODRIVER", "")
    problem = None
    try:
        pygame.display.init()
        driver = pygame.display.get_driver()
        if driver in HEADLESS_DRIVERS and driver not in asked.split(","):
            problem = f"SDL found no display and fell back to its {driver!r} driver"
    except pygame.error as exc:
        problem = f"SDL found no display: {exc}"
    if problem is None:
        return
    pygame.display.quit()
    shown = {k: os.environ.get(k) for k in ("DISPLAY", "WAYLAND_DISPLAY", "SDL_VIDEODRIVER")}
    raise NoDisplayError(
        f'render_mode="human" needs a display to open its window: {problem} ('
        + ", ".join(f"{k}={v!r}" for k, v in shown.items())
        + '). Run it where DISPLAY or WAYLAND_DISPLAY is set, use render_mode="rgb_array" '
        "for frames, or set SDL_VIDEODRIVER=dummy for a window without a screen"
    )


class Window:
    """A pygame window showing ``(H, W, 3)`` frames, paced to ``fps`` frames per second."""

    def __init__(self, title: str, fps: float) -> None:
        self.title, self.fps = title, float(fps)
        self._screen: Any = None
        self._clock: Any = None

    def show(self, frame: np.ndarray) -> None:
        pygame = _pygame()
        if self._screen is None:
            check_display()
            self._screen = pygame.display.set_mode((frame.shape[1], frame.shape[0]))
            pygame.display.set_caption(self.title)
            self._clock = pygame.time.Clock()
        pygame.event.pump()  # keep the window responsive
        surface = pygame.surfarray.make_surface(np.ascontiguousarray(frame.transpose(1, 0, 2)))
        self._screen.blit(surface, (0, 0))
        pygame.display.flip()
        self._clock.tick(self.fps)

    @property
    def is_open(self) -> bool:
        return self._screen is not None

    def close(self) -> None:
        if self._screen is not None:
            pygame = _pygame()
            pygame.display.quit()
            self._screen = self._clock = None

    def __getstate__(self) -> dict[str, Any]:
        return {"title": self.title, "fps": self.fps, "_screen": None, "_clock": None}
