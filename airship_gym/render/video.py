"""Videos of the envs' frames: Gymnasium's ``RecordVideo`` at the envs' frame timing, a
streaming MP4/GIF writer and the grid of side-by-side tiles.

MP4 goes through imageio-ffmpeg's ffmpeg (H.264, streamed: a frame is encoded as it comes,
nothing is kept), GIF through Pillow (one palette from the first frame, only each frame's
changed box stored; the frames are kept until the file is written). Both are in the
``render`` extra (Pillow comes with matplotlib).
"""

from __future__ import annotations

import math
from collections.abc import Sequence
from pathlib import Path
from typing import Any

import gymnasium as gym
import numpy as np
from gymnasium.error import DependencyNotInstalled

VIDEO_FORMATS = ("mp4", "gif")


class RecordVideo(gym.wrappers.RecordVideo):
    """Gymnasium's ``RecordVideo`` keeping every ``metadata["render_every"]``-th step of the
    env (and the state after reset), at ``metadata["render_fps"]``: the video plays
    ``metadata["render_speedup"]`` times faster than flown. Gymnasium's own keeps every
    step (right for ``render_every=1``)."""

    def __init__(self, env: gym.Env, video_folder: str, **kwargs: Any) -> None:
        super().__init__(env, video_folder, **kwargs)
        self.render_every = int(env.metadata.get("render_every", 1))
        self._since_reset = 0

    def reset(self, **kwargs: Any) -> Any:
        self._since_reset = 0
        return super().reset(**kwargs)

    def step(self, action: Any) -> Any:
        self._since_reset += 1
        return super().step(action)

    def _capture_frame(self) -> None:
        if self._since_reset % self.render_every == 0:
            super()._capture_frame()


def grid(frames: Sequence[np.ndarray], columns: int, out: np.ndarray | None = None) -> np.ndarray:
    """Tiles of equal size side by side, ``columns`` per row (the last row padded white),
    into ``out`` when it has the grid's shape (a video's frames: one buffer)."""
    h, w, _ = frames[0].shape
    rows = math.ceil(len(frames) / columns)
    shape = (rows * h, columns * w, 3)
    if out is None or out.shape != shape:
        out = np.full(shape, 255, dtype=np.uint8)
    for i, f in enumerate(frames):
        r, c = divmod(i, columns)
        out[r * h : (r + 1) * h, c * w : (c + 1) * w] = f
    return out


def grid_columns(n: int, tile: tuple[int, int], width: int = 1280) -> int:
    """Columns of a grid of ``n`` tiles of ``tile`` (w, h) at most ``width`` pixels wide,
    as square as that allows."""
    most = max(1, width // tile[0])
    return min(most, max(1, math.ceil(math.sqrt(n * tile[1] / tile[0]))), n)


class VideoWriter:
    """Frames to an MP4 (H.264 via ffmpeg, streamed) or a GIF (Pillow) at ``fps``; the
    format is the path's suffix. Use as a context manager; :attr:`frames` counts them."""

    def __init__(self, path: str | Path, fps: float) -> None:
        self.path = Path(path)
        self.format = self.path.suffix.lower().lstrip(".")
        if self.format not in VIDEO_FORMATS:
            raise ValueError(f"video path must end with .mp4 or .gif, got {self.path.name!r}")
        self.fps = float(fps)
        self.frames = 0
        self._writer: Any = None
        self._gif: list[Any] = []
        self._palette: Any = None

    def __enter__(self) -> VideoWriter:
        self.path.parent.mkdir(parents=True, exist_ok=True)
        return self

    def append(self, frame: np.ndarray) -> None:
        frame = np.ascontiguousarray(frame, dtype=np.uint8)
        if self.format == "gif":
            self._append_gif(frame)
        else:
            if self._writer is None:
                self._writer = _ffmpeg_writer(self.path, frame.shape, self.fps)
            self._writer.send(frame)
        self.frames += 1

    def _append_gif(self, frame: np.ndarray) -> None:
        from PIL import Image

        image = Image.fromarray(frame)
        if self._palette is None:
            self._palette = image.quantize(colors=96, method=Image.Quantize.MEDIANCUT)
        self._gif.append(image.quantize(palette=self._palette, dither=Image.Dither.NONE))

    def close(self) -> None:
        if self._writer is not None:
            self._writer.close()
            self._writer = None
        if self._gif:
            delay = round(1000.0 / self.fps)
            self._gif[0].save(
                self.path,
                save_all=True,
                append_images=self._gif[1:],
                duration=delay,
                loop=0,
                optimize=False,
            )
            self._gif = []

    def __exit__(self, *exc: Any) -> None:
        self.close()


def _ffmpeg_writer(path: Path, shape: tuple[int, ...], fps: float) -> Any:
    try:
        import imageio_ffmpeg
    except ImportError as exc:
        raise DependencyNotInstalled(
            "MP4 videos need imageio-ffmpeg: pip install 'airship-gym[render]' (or write a .gif)"
        ) from exc
    h, w = shape[:2]
    writer = imageio_ffmpeg.write_frames(
        str(path),
        (w, h),
        fps=fps,
        codec="libx264",
        macro_block_size=2,
        ffmpeg_log_level="error",
        output_params=["-preset", "ultrafast", "-crf", "28"],
    )
    writer.send(None)  # start ffmpeg
    return writer


def video_info(path: str | Path) -> dict[str, float]:
    """``frames``, ``fps`` and ``duration`` [s] of an MP4 or GIF file (tests, reports)."""
    path = Path(path)
    if path.suffix.lower() == ".gif":
        from PIL import Image

        with Image.open(path) as im:
            n, total = 0, 0.0
            for i in range(im.n_frames):
                im.seek(i)
                n += 1
                total += im.info.get("duration", 0) / 1000.0
        return {"frames": n, "fps": n / total if total else math.nan, "duration": total}
    import imageio_ffmpeg

    reader = imageio_ffmpeg.read_frames(str(path))
    meta = next(reader)
    reader.close()
    frames, _ = imageio_ffmpeg.count_frames_and_secs(str(path))
    fps = float(meta["fps"])
    return {"frames": frames, "fps": fps, "duration": frames / fps}
