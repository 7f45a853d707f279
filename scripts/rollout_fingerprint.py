"""Record fixed-seed, fixed-action rollouts of every env (single and vector) to an .npz, or
compare two such files: the check that a refactor leaves the physics where it was.

    python scripts/rollout_fingerprint.py record OUT.npz
    python scripts/rollout_fingerprint.py compare OLD.npz NEW.npz
"""

from __future__ import annotations

import sys

import gymnasium as gym
import numpy as np

import airship_gym  # noqa: F401  (registers the envs)

CASES: dict[str, tuple[str, dict, int]] = {
    # name: (env id, kwargs, steps)
    "pvtol": ("airship_gym/PVTOLTrack-v0", {}, 400),
    "pvtol-maneuver-gusts": ("airship_gym/PVTOLTrack-v0", {
        "reference": "maneuver", "switch_time": 1.0, "gust_intensity": 0.05,
        "initial_state_noise": [0.1] * 6, "epsilon_range": (0.3, 0.8)}, 400),
    "pvtol-long": ("airship_gym/PVTOLTrack-v0", {"episode_duration": 2001.0, "dt": 0.01}, 50),
    "glide": ("airship_gym/AirshipGlide-v0", {}, 200),
    "glide-wind": ("airship_gym/AirshipGlide-v0", {"wind_speed": 0.5}, 200),
    "glide-force": ("airship_gym/AirshipGlide-v0", {"action_mode": "force"}, 200),
    "glide-gusts": ("airship_gym/AirshipGlide-v0", {"gust_intensity": 0.2}, 100),
    "sixdof": ("airship_gym/Airship6DOF-v0", {}, 100),
}
VECTOR_CASES: dict[str, tuple[str, dict, int]] = {
    "pvtol-vec": ("airship_gym/PVTOLTrack-v0", {
        "domain_randomization": {"epsilon": (0.3, 0.8), "omega": (0.1, 0.3)},
        "initial_state_noise": [0.2] * 6, "episode_duration": 1.0}, 250),
    "pvtol-vec-plain": ("airship_gym/PVTOLTrack-v0", {"episode_duration": 1.0}, 250),
    "glide-vec": ("airship_gym/AirshipGlide-v0", {"wind_speed": 0.5}, 100),
    "sixdof-vec": ("airship_gym/Airship6DOF-v0", {
        "wind_speed": 0.3, "gust_intensity": [0.0, 0.2, 0.0, 0.0],
        "domain_randomization": {"wind_heading_deg": (-90.0, 90.0)},
        "segment_duration": 10.0, "transition_time": 5.0}, 100),
}


def _flat_info(info: dict) -> dict[str, np.ndarray]:
    out = {}
    for key, value in info.items():
        arr = np.asarray(value)
        if arr.dtype.kind in "fiub":
            out[key] = arr.astype(np.float64)
    return out


def record(path: str) -> None:
    data: dict[str, np.ndarray] = {}
    for name, (env_id, kwargs, steps) in CASES.items():
        env = gym.make(env_id, **kwargs)
        rng = np.random.default_rng(1)
        obs, info = env.reset(seed=3)
        rows = [np.concatenate([obs.astype(np.float64), [0.0]])]
        for _ in range(steps):
            a = rng.uniform(-0.3, 0.3, env.action_space.shape)
            obs, r, term, trunc, info = env.step(a)
            rows.append(np.concatenate([obs.astype(np.float64), [r]]))
            for key, v in _flat_info(info).items():
                data.setdefault(f"{name}/info/{key}", []).append(v.ravel())
            if term or trunc:
                obs, info = env.reset()
        data[f"{name}/obs_reward"] = np.array(rows)
    for name, (env_id, kwargs, steps) in VECTOR_CASES.items():
        envs = gym.make_vec(env_id, num_envs=4, vectorization_mode="vector_entry_point",
                            **kwargs)
        rng = np.random.default_rng(2)
        obs, info = envs.reset(seed=5)
        rows = []
        for _ in range(steps):
            a = rng.uniform(-0.3, 0.3, envs.action_space.shape)
            obs, r, term, trunc, info = envs.step(a)
            rows.append(np.concatenate([obs.astype(np.float64).ravel(), r, term, trunc]))
        data[f"{name}/obs_reward"] = np.array(rows)
    np.savez(path, **{k: np.asarray(v) for k, v in data.items()})
    print(f"recorded {len(data)} arrays to {path}")


def compare(old_path: str, new_path: str) -> int:
    old, new = np.load(old_path), np.load(new_path)
    worst = 0.0
    bad = 0
    for key in sorted(set(old.files) | set(new.files)):
        if key not in old.files or key not in new.files:
            print(f"{key}: only in {'old' if key in old.files else 'new'}")
            continue
        a, b = old[key], new[key]
        if a.shape != b.shape:
            print(f"{key}: shape {a.shape} -> {b.shape}")
            bad += 1
            continue
        same = np.array_equal(a, b, equal_nan=True)
        scale = np.maximum(np.abs(a), 1e-300)
        rel = float(np.nanmax(np.abs(a - b) / scale)) if a.size and not same else 0.0
        worst = max(worst, rel)
        print(f"{key}: {'bitwise' if same else f'max rel diff {rel:.3g}'}")
    print(f"worst relative difference {worst:.3g}; {bad} shape mismatches")
    return 1 if bad else 0


if __name__ == "__main__":
    if sys.argv[1] == "record":
        record(sys.argv[2])
    else:
        sys.exit(compare(sys.argv[2], sys.argv[3]))
