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

__version__ = "0.1.0"

ENV_IDS = (
    "airship_gym/PVTOLTrack-v0",
    "airship_gym/AirshipGlide-v0",
    "airship_gym/Airship6DOF-v0",
)


def _register() -> None:
    registry = gym.envs.registration.registry
    if "airship_gym/PVTOLTrack-v0" not in registry:
        gym.register(
            id="airship_gym/PVTOLTrack-v0",
            entry_point="airship_gym.envs.pvtol_track:PVTOLTrackEnv",
            vector_entry_point="airship_gym.envs.pvtol_track_vector:PVTOLTrackVectorEnv",
            disable_env_checker=False,
        )
    if "airship_gym/AirshipGlide-v0" not in registry:
        gym.register(
            id="airship_gym/AirshipGlide-v0",
            entry_point="airship_gym.envs.airship_glide:AirshipGlideEnv",
            vector_entry_point="airship_gym.envs.airship_glide_vector:AirshipGlideVectorEnv",
            disable_env_checker=False,
        )
    if "airship_gym/Airship6DOF-v0" not in registry:
        gym.register(
            id="airship_gym/Airship6DOF-v0",
            entry_point="airship_gym.envs.airship_6dof:Airship6DOFEnv",
            disable_env_checker=False,
        )


_register()
