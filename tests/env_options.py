"""The documented option combinations of each env: every parametrized check (check_env,
determinism, the task against the public rhs) runs each."""

from __future__ import annotations

from typing import Any

OPTIONS: dict[str, list[dict[str, Any]]] = {
    "airship_gym/PVTOLTrack-v0": [
        {"reference": "maneuver"},
        {"reference": "maneuver", "continuous_phase": True, "substeps": 2},
        {"initial_state_noise": (0.1, 0.05, 0.1, 0.05, 0.05, 0.05),
         "gust_intensity": 0.05, "disturbance_constant": (0.01, -0.02)},
    ],
    "airship_gym/AirshipGlide-v0": [
        {"action_mode": "force"},
        {"wind_speed": 0.5},
        {"wind_speed": 0.5, "gust_intensity": 0.1},
        {"gust_intensity": 0.1, "gust_kind": "one-minus-cosine", "action_mode": "force"},
    ],
    "airship_gym/Airship6DOF-v0": [
        {"ballast_axes": 3, "thrust": True},
        {"wind_speed": 0.5, "wind_heading_deg": 70.0},
        {"wind_speed": 0.3, "gust_intensity": 0.1},
        {"gust_intensity": 0.1, "gust_kind": "one-minus-cosine", "headings_deg": (0, -45, 0, 45)},
        {"action_scale": (0.2, 0.05, 2.0, 0.35, 0.17), "dt": 1.0, "substeps": 4,
         "reward_angle_tolerance_deg": 1.0, "reward_speed_tolerance": 0.05,
         "reward_trim_weight": 1.0, "episode_duration": 120.0},
    ],
}


def option_sets(env_id: str) -> list[dict[str, Any]]:
    """The default arguments, then ``env_id``'s documented combinations."""
    return [{}, *OPTIONS.get(env_id, [])]
