"""airship-gym: Gymnasium environments for airship glide control and PVTOL tracking.

Importing the package registers the environments:

* ``airship_gym/PVTOLTrack-v0`` -- planar V/STOL aircraft tracking a circle or a maneuver
  (Zhu & Chen 2019).
* ``airship_gym/AirshipGlide-v0`` -- airship following a glide-path schedule with ballast and
  balloonet only (Liu, Wu & Hu 2010).
* ``airship_gym/Airship6DOF-v0`` -- the full 6-DOF airship following a 3-D path of glide
  segments with heading changes in 3-D wind (Liu, Wu & Hu 2010).
"""

from __future__ import annotations

import gymnasium as gym

from airship_gym import jit

__version__ = "0.1.0"

ENV_IDS = (
    "airship_gym/PVTOLTrack-v0",
    "airship_gym/AirshipGlide-v0",
    "airship_gym/Airship6DOF-v0",
)


_ENTRY_POINTS = {
    # id: (entry_point, vector_entry_point or None)
    "airship_gym/PVTOLTrack-v0": (
        "airship_gym.envs.pvtol_track:PVTOLTrackEnv",
        "airship_gym.envs.pvtol_track_vector:PVTOLTrackVectorEnv",
    ),
    "airship_gym/AirshipGlide-v0": (
        "airship_gym.envs.airship_glide:AirshipGlideEnv",
        "airship_gym.envs.airship_glide_vector:AirshipGlideVectorEnv",
    ),
    "airship_gym/Airship6DOF-v0": ("airship_gym.envs.airship_6dof:Airship6DOFEnv", None),
}


def _register() -> None:
    registry = gym.envs.registration.registry
    for env_id in ENV_IDS:
        if env_id in registry:
            continue
        entry_point, vector_entry_point = _ENTRY_POINTS[env_id]
        gym.register(
            id=env_id,
            entry_point=entry_point,
            vector_entry_point=vector_entry_point,
            disable_env_checker=False,
        )


_register()
jit.initialize()
