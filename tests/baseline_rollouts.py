"""Fixed-seed rollouts of every analytic baseline: the record that pins them bitwise.

``python -m tests.baseline_rollouts`` (from the repository root) rewrites
``tests/data/baseline_rollouts.npz``; ``tests/test_baseline_rollouts.py`` replays every case
and demands the same actions and states, bit for bit. Regenerate only when a change of a
baseline's behaviour is intended (and say so in the commit).
"""

from __future__ import annotations

from pathlib import Path

import gymnasium as gym
import numpy as np

import airship_gym  # noqa: F401  (registers the envs)
from baselines import make_baseline

RECORD = Path(__file__).parent / "data" / "baseline_rollouts.npz"

PVTOL = "airship_gym/PVTOLTrack-v0"
GLIDE = "airship_gym/AirshipGlide-v0"
SIXDOF = "airship_gym/Airship6DOF-v0"

CASES: dict[str, tuple[str, str, dict, dict, int]] = {
    # name: (baseline, env id, env kwargs, baseline options, steps)
    "iid-lqr": ("iid-lqr", PVTOL, {}, {}, 1500),
    "iid-lqr-maneuver": ("iid-lqr", PVTOL, {"reference": "maneuver", "switch_time": 5.0}, {},
                         1500),
    "iid-lqr-gusts-eps": ("iid-lqr", PVTOL, {"gust_intensity": 0.1, "epsilon": 0.8,
                                             "initial_state_noise": [0.2] * 6},
                          {"model_epsilon": 0.5}, 800),
    "zero-iid-lqr": ("zero-iid-lqr", PVTOL, {}, {}, 800),
    "exact-iid-lqr": ("exact-iid-lqr", PVTOL, {"reference": "maneuver", "switch_time": 5.0},
                      {}, 1500),
    "min-norm": ("min-norm", PVTOL, {}, {}, 800),
    "flatness": ("flatness", PVTOL, {"reference": "maneuver", "switch_time": 5.0}, {}, 1500),
    "flatness-limits": ("flatness", PVTOL, {"u1_bounds": (0.8, 1.2), "u2_bounds": (-0.4, 0.4)},
                        {}, 800),
    "pd": ("pd", GLIDE, {"wind_speed": 0.5}, {}, 120),
    "pd-force": ("pd", GLIDE, {"action_mode": "force"}, {}, 120),
    "planned-transition": ("planned-transition", GLIDE, {"segment_duration": 15.0}, {}, 180),
    "pd-heading": ("pd-heading", SIXDOF, {"segment_duration": 10.0}, {}, 120),
}


def rollout(case: str, seed: int = 3) -> dict[str, np.ndarray]:
    """Actions and info states of ``case`` from ``reset(seed=seed)``."""
    name, env_id, kwargs, options, steps = CASES[case]
    env = gym.make(env_id, **kwargs)
    policy = make_baseline(name, env, **options)
    obs, info = env.reset(seed=seed)
    state, start = None, np.array([True])
    actions, states = [], [np.asarray(info["state"], dtype=np.float64).copy()]
    for _ in range(steps):
        action, state = policy.predict(obs, state, start, True)
        start = np.array([False])
        obs, _, terminated, truncated, info = env.step(action)
        actions.append(np.asarray(action, dtype=np.float32).copy())
        states.append(np.asarray(info["state"], dtype=np.float64).copy())
        if terminated or truncated:
            break
    env.close()
    return {"actions": np.array(actions), "states": np.array(states)}


def record(path: Path = RECORD) -> None:
    """Write every case's rollout to ``path``."""
    arrays = {}
    for case in CASES:
        for key, value in rollout(case).items():
            arrays[f"{case}/{key}"] = value
    path.parent.mkdir(parents=True, exist_ok=True)
    np.savez_compressed(path, **arrays)


if __name__ == "__main__":
    record()
    print(f"wrote {RECORD}")
