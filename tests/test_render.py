"""The fast frames (airship_gym.render): Gymnasium's checks with the render check, frames
that leave the rollout alone, videos at the declared timing, the human window (dummy SDL
driver) and its refusal without a display, the frame budget."""

from __future__ import annotations

import os
import pickle
import subprocess
import sys
import warnings

import gymnasium as gym
import numpy as np
import pytest

import airship_gym
from airship_gym.benchmarking import RENDER_BUDGET_MS, render_ms
from airship_gym.render import figure_frame, frame_timing, set_frame_size
from airship_gym.render.video import RecordVideo, VideoWriter, grid, video_info

IDS = list(airship_gym.ENV_IDS)
SHORT = {
    "airship_gym/PVTOLTrack-v0": {"episode_duration": 1.0},
    "airship_gym/AirshipGlide-v0": {"segment_duration": 5.0, "transition_time": 2.0},
    "airship_gym/Airship6DOF-v0": {"segment_duration": 5.0, "transition_time": 2.0},
}


@pytest.fixture(autouse=True)
def _dummy_video(monkeypatch: pytest.MonkeyPatch) -> None:
    monkeypatch.setenv("SDL_VIDEODRIVER", "dummy")


def _actions(env: gym.Env, n: int, seed: int = 0) -> np.ndarray:
    rng = np.random.default_rng(seed)
    return (0.3 * rng.uniform(-1, 1, (n, *env.action_space.shape))).astype(np.float32)


@pytest.mark.parametrize("env_id", IDS)
def test_check_env_passes_with_the_render_check(env_id: str) -> None:
    from gymnasium.utils.env_checker import check_env

    with warnings.catch_warnings():
        warnings.simplefilter("error")
        env = gym.make(env_id, render_mode="rgb_array", **SHORT[env_id])
        check_env(env.unwrapped)  # rgb_array, then every mode of metadata (human too)
        env.close()


@pytest.mark.parametrize("env_id", IDS)
def test_rendering_leaves_the_rollout_bitwise_alone(env_id: str) -> None:
    plain = gym.make(env_id, **SHORT[env_id])
    drawn = gym.make(env_id, render_mode="rgb_array", **SHORT[env_id])
    actions = _actions(plain, 60)

    def rollout(env: gym.Env, render: bool) -> list[bytes]:
        obs, _ = env.reset(seed=3)
        out = [obs.tobytes()]
        for a in actions:
            obs, reward, terminated, truncated, info = env.step(a)
            if render:
                frame = env.render()
                assert frame.dtype == np.uint8 and frame.ndim == 3
            out.append(
                obs.tobytes()
                + np.float64(reward).tobytes()
                + np.asarray(info["state"], dtype=np.float64).tobytes()
            )
            if terminated or truncated:
                obs, _ = env.reset()
                out.append(obs.tobytes())
        return out

    assert rollout(plain, False) == rollout(drawn, True)


@pytest.mark.parametrize("env_id", IDS)
def test_record_video_plays_the_episode_at_render_fps_and_the_declared_speedup(
    env_id: str, tmp_path
) -> None:
    env = RecordVideo(
        gym.make(env_id, render_mode="rgb_array", **SHORT[env_id]),
        str(tmp_path / "videos"),
        episode_trigger=lambda e: True,
    )
    meta = env.metadata
    env.reset(seed=0)
    steps = 0
    while True:
        _, _, terminated, truncated, _ = env.step(np.zeros(env.action_space.shape, np.float32))
        steps += 1
        if terminated or truncated:
            break
    simulated = steps * meta["render_speedup"] / (meta["render_fps"] * meta["render_every"])
    assert simulated == pytest.approx(float(env.unwrapped.time))  # the episode's flown time
    env.close()
    (video,) = (tmp_path / "videos").glob("*.mp4")
    info = video_info(video)
    assert info["fps"] == pytest.approx(meta["render_fps"])
    assert meta["render_fps"] <= 50
    assert info["frames"] == steps // meta["render_every"] + 1  # the reset state and every k-th
    # the episode's simulated time at the declared speed-up (plus the reset frame)
    assert info["duration"] == pytest.approx(
        simulated / meta["render_speedup"] + 1 / meta["render_fps"], abs=1e-6
    )


def test_gymnasiums_record_video_keeps_every_step(tmp_path) -> None:
    env = gym.wrappers.RecordVideo(
        gym.make(
            "airship_gym/AirshipGlide-v0",
            render_mode="rgb_array",
            render_every=1,
            **SHORT["airship_gym/AirshipGlide-v0"],
        ),
        str(tmp_path / "videos"),
    )
    assert env.metadata["render_fps"] == 40 and env.metadata["render_speedup"] == 10
    env.reset(seed=0)
    for _ in range(40):
        env.step(np.zeros(env.action_space.shape, np.float32))
    env.close()
    (video,) = (tmp_path / "videos").glob("*.mp4")
    assert video_info(video)["duration"] == pytest.approx(41 / 40)  # 10 s flown, 10x


def test_frame_timing_is_real_time_or_declared_and_at_most_50_fps() -> None:
    assert frame_timing(0.01, 1.0) == (2, 50)  # PVTOL at 100 Hz: every 2nd step
    assert frame_timing(0.05, 1.0) == (1, 20)  # the learned policies' 20 Hz
    assert frame_timing(0.25, 10.0) == (2, 20)  # the airship: whole-centisecond delays
    assert frame_timing(0.25, 10.0, 1) == (1, 40)
    with pytest.raises(ValueError, match="render_every must be >= 2"):
        frame_timing(0.01, 1.0, 1)
    with pytest.raises(ValueError, match="render_every"):
        gym.make("airship_gym/PVTOLTrack-v0", render_every=1)
    env = gym.make("airship_gym/PVTOLTrack-v0", control_period=0.05, render_mode="rgb_array")
    assert (env.metadata["render_fps"], env.metadata["render_every"]) == (20, 1)


@pytest.mark.parametrize("env_id", IDS)
def test_human_mode_shows_the_frames_in_a_window(env_id: str) -> None:
    env = gym.make(env_id, render_mode="human", **SHORT[env_id])
    env.reset(seed=0)
    for _ in range(3):
        env.step(np.zeros(env.action_space.shape, np.float32))
    window = env.unwrapped._renderer.window
    assert window.is_open and env.render() is None
    env.close()
    assert not window.is_open


def test_human_mode_without_a_display_is_refused_naming_it() -> None:
    environ = {
        k: v
        for k, v in os.environ.items()
        if k not in ("DISPLAY", "WAYLAND_DISPLAY", "SDL_VIDEODRIVER")
    }
    code = (
        "import gymnasium as gym, airship_gym\n"
        "from airship_gym.render.window import NoDisplayError\n"
        "try:\n    gym.make('airship_gym/AirshipGlide-v0', render_mode='human')\n"
        "except NoDisplayError as e:\n    print(e)\n"
    )
    done = subprocess.run(
        [sys.executable, "-c", code], capture_output=True, text=True, env=environ, timeout=300
    )
    assert done.returncode == 0, done.stderr
    assert "needs a display" in done.stdout and "DISPLAY" in done.stdout
    assert "SDL_VIDEODRIVER=dummy" in done.stdout


@pytest.mark.parametrize("env_id", IDS)
def test_a_frame_takes_at_most_2_ms(env_id: str) -> None:
    # the best of 3 repeats of 150 frames along the env's first baseline (bench's rows)
    result = render_ms(env_id, frames=150, repeats=3)
    assert result["ms_per_frame"]["best"] <= RENDER_BUDGET_MS, result


@pytest.mark.parametrize("env_id", IDS)
def test_frames_pickle_mid_episode_and_resize(env_id: str) -> None:
    env = gym.make(env_id, render_mode="rgb_array", **SHORT[env_id])
    env.reset(seed=0)
    env.step(np.zeros(env.action_space.shape, np.float32))
    first = env.render()
    copy = pickle.loads(pickle.dumps(env.unwrapped))
    np.testing.assert_array_equal(copy.render(), first)  # the scene is rebuilt the same
    set_frame_size(env, 240, 200)
    assert env.render().shape == (200, 240, 3)
    assert figure_frame(env).dtype == np.uint8  # the matplotlib frame of the same state


def test_vector_env_frames_have_the_single_envs_timing() -> None:
    vec = gym.make_vec(
        "airship_gym/PVTOLTrack-v0",
        num_envs=2,
        vectorization_mode="vector_entry_point",
        render_mode="rgb_array",
        episode_duration=1.0,
    )
    single = gym.make("airship_gym/PVTOLTrack-v0", render_mode="rgb_array")
    for key in ("render_fps", "render_every", "render_speedup"):
        assert vec.metadata[key] == single.metadata[key]
    assert vec.render() is None  # before reset
    vec.reset(seed=0)
    (frame,) = vec.render()
    assert frame.shape == (480, 480, 3)
    vec.close()


def test_video_writer_grid_mp4_and_gif(tmp_path) -> None:
    tiles = [np.full((60, 80, 3), v, np.uint8) for v in (0, 100, 200)]
    frame = grid(tiles, 2)
    assert frame.shape == (120, 160, 3) and (frame[60:, 80:] == 255).all()
    for suffix in ("mp4", "gif"):
        with VideoWriter(tmp_path / f"v.{suffix}", fps=25) as writer:
            for i in range(10):
                moving = frame.copy()
                moving[:8, 8 * i : 8 * i + 8] = (200, 30, 30)
                writer.append(moving)
        info = video_info(tmp_path / f"v.{suffix}")
        assert info["frames"] == 10 and info["fps"] == pytest.approx(25)
        assert info["duration"] == pytest.approx(0.4)
    with pytest.raises(ValueError, match=r"\.mp4 or \.gif"):
        VideoWriter(tmp_path / "v.avi", fps=25)
