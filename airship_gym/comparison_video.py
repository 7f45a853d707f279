"""Videos of a comparison: every policy flies the same episode (a condition's first seed),
and the frames of all of them play side by side in one MP4 or GIF.

Each policy gets its own env (the condition's kwargs; a model's own policy interface, as in
:func:`airship_gym.comparison.evaluate_condition`) drawn by the fast renderer
(:mod:`airship_gym.render`) at a tile size, its label in the tile's header. The episodes
advance in lockstep on one video clock: a frame every ``render_speedup / render_fps``
simulated seconds of the coarsest policy's frame timing (PVTOL: 0.02 s for the baselines,
0.05 s with a learned policy acting at 20 Hz; the airship: 10x faster than flown). A policy
whose episode ended (lost, or a shorter one) keeps its last frame. Frames stream to the
writer (:class:`airship_gym.render.video.VideoWriter`): memory stays one frame per policy.
"""

from __future__ import annotations

import math
from pathlib import Path
from typing import Any

import gymnasium as gym
import numpy as np

from airship_gym.comparison import PolicySpec, make_policy
from airship_gym.render import set_frame_size
from airship_gym.render.video import VideoWriter, grid, grid_columns
from airship_gym.suites import Condition

TILES = {"airship_gym/PVTOLTrack-v0": (320, 320)}
"""Tile size [px] per env id (others: :data:`DEFAULT_TILE`)."""
DEFAULT_TILE = (540, 270)
MAX_WIDTH = 1280
"""Widest video [px]: the tiles wrap into rows beyond it."""


class _Flight:
    """One policy's episode, stepped on the video clock."""

    def __init__(
        self, env_id: str, spec: PolicySpec, condition: Condition, seed: int, tile: tuple[int, int]
    ) -> None:
        kwargs = dict(condition.env_kwargs)
        if spec.kind == "model":
            from airship_gym.models import policy_env_kwargs

            kwargs = policy_env_kwargs(spec.target, env_id, kwargs)
        self.label = spec.label
        self.env = gym.make(env_id, render_mode="rgb_array", **kwargs)
        set_frame_size(self.env, *tile, title=f"{spec.label} ({condition.name})")
        self.policy = make_policy(spec, self.env, dict(condition.baseline_kwargs))
        meta = self.env.metadata
        self.frame_time = meta["render_speedup"] / meta["render_fps"]  # simulated s / frame
        self.period = self.frame_time / meta["render_every"]  # the control period
        self.speedup = meta["render_speedup"]
        self.obs, _ = self.env.reset(seed=seed)
        sync = getattr(self.policy, "sync_actuators", None)
        if callable(sync):
            sync(self.env)
        self.state: Any = None
        self.steps, self.done, self.lost = 0, False, False
        self.frame = self.env.render()

    def advance_to(self, t: float) -> np.ndarray:
        """Step until ``t`` simulated seconds since the start (or the episode's end); the
        frame then."""
        stepped = False
        while not self.done and self.steps * self.period < t - 1e-9:
            action, self.state = self.policy.predict(
                self.obs,
                state=self.state,
                episode_start=np.array([self.steps == 0]),
                deterministic=True,
            )
            self.obs, _, terminated, truncated, _ = self.env.step(action)
            self.steps += 1
            self.done, self.lost = bool(terminated or truncated), bool(terminated)
            stepped = True
        if stepped:
            self.frame = self.env.render()
        return self.frame

    def close(self) -> None:
        self.env.close()


def policy_video(
    env_id: str,
    specs: list[PolicySpec],
    condition: Condition,
    path: str | Path,
    seed: int | None = None,
    tile: tuple[int, int] | None = None,
    speedup: float = 1.0,
) -> dict[str, Any]:
    """Write the video of every policy of ``specs`` flying ``condition`` (its first seed,
    or ``seed``) side by side to ``path`` (``.mp4`` or ``.gif``); what was written.
    ``speedup`` multiplies the env's declared ``render_speedup`` (the same frame rate, a
    frame every ``speedup`` times more simulated time)."""
    import airship_gym  # noqa: F401  (registers the envs)

    if not specs:
        raise ValueError("a video needs at least one policy")
    tile = tile or TILES.get(env_id, DEFAULT_TILE)
    seed = int(condition.seeds[0] if seed is None else seed)
    flights: list[_Flight] = []
    try:
        for spec in specs:
            flights.append(_Flight(env_id, spec, condition, seed, tile))
        if not (math.isfinite(speedup) and 0.0 < speedup <= 1e3):
            raise ValueError(f"video speed-up must be in (0, 1000], got {speedup!r}")
        base_frame_time = max(f.frame_time for f in flights)
        fps = flights[0].speedup / base_frame_time
        frame_time = base_frame_time * speedup
        columns = grid_columns(len(flights), tile, MAX_WIDTH)
        out = None
        with VideoWriter(path, fps) as writer:
            j = 0
            while True:
                frames = [f.advance_to(j * frame_time) for f in flights]
                out = grid(frames, columns, out)
                writer.append(out)
                if all(f.done for f in flights):
                    break
                j += 1
        return {
            "path": str(path),
            "condition": condition.name,
            "seed": seed,
            "policies": [f.label for f in flights],
            "lost": [f.label for f in flights if f.lost],
            "frames": writer.frames,
            "fps": fps,
            "speedup": flights[0].speedup * speedup,
            "duration_s": writer.frames / fps,
            "simulated_s": max(f.steps * f.period for f in flights),
            "size": [columns * tile[0], math.ceil(len(flights) / columns) * tile[1]],
        }
    finally:
        for f in flights:
            f.close()
