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

from airship_gym import jit
from airship_gym.registry import ENVS, EnvRecord, register_env

__version__ = "0.1.0"

_PVTOL_BASELINES = {
    "iid-lqr": "baselines.pvtol_iid_lqr:IIDLQRPolicy",
    "zero-iid-lqr": "baselines.pvtol_iid_lqr:ZeroIIDLQRPolicy",
    "exact-iid-lqr": "baselines.pvtol_iid_lqr:ExactIIDLQRPolicy",
    "min-norm": "baselines.pvtol_min_norm:MinNormPolicy",
    "flatness": "baselines.pvtol_flatness:FlatnessPolicy",
    "mpc": "baselines.pvtol_mpc:MPCPolicy",
    "linear-mpc": "baselines.pvtol_mpc:LinearMPCPolicy",
}
_GLIDE_BASELINES = {
    "planned-transition": "baselines.glide_planned:PlannedTransitionPolicy",
    "pd": "baselines.glide_pd:PDPolicy",
    "mpc": "baselines.glide_mpc:GlideMPCPolicy",
    "linear-mpc": "baselines.glide_mpc:GlideLinearMPCPolicy",
}

for _record in (
    EnvRecord(
        id="airship_gym/PVTOLTrack-v0",
        entry_point="airship_gym.envs.pvtol_track:PVTOLTrackEnv",
        vector_entry_point="airship_gym.envs.pvtol_track_vector:PVTOLTrackVectorEnv",
        suite="airship_gym.suites:pvtol_suite", suite_durations=(40.0, 2.0),
        headline=("rms_tracking_error", True), baselines=_PVTOL_BASELINES,
        trajectory="airship_gym.tasks.pvtol_episode:plane_trajectory",
        realistic_preset="airship_gym.tasks.pvtol_arguments:REALISTIC",
        policy_interface=("control_period", "preview_steps", "preview_period", "action_scale"),
        speed_targets={"single_env": 1.0, "vector_env 4096": 0.5,
                       "vector_env 4096 parallel": 1.0, "ppo": 0.9},
    ),
    EnvRecord(
        id="airship_gym/AirshipGlide-v0",
        entry_point="airship_gym.envs.airship_glide:AirshipGlideEnv",
        vector_entry_point="airship_gym.envs.airship_glide_vector:AirshipGlideVectorEnv",
        suite="airship_gym.suites:glide_suite", suite_durations=(60.0, 5.0),
        headline=("rms_glide_angle_error_deg", True), baselines=_GLIDE_BASELINES,
        trajectory="airship_gym.envs.airship_glide:glide_angle_trajectory",
        realistic_preset="airship_gym.tasks.airship_arguments:GLIDE_REALISTIC",
        policy_interface=("action_scale", "dt", "substeps"),
        speed_targets={"single_env": 0.6, "vector_env 4096": 0.2,
                       "vector_env 4096 parallel": 0.4, "ppo": 0.9},
    ),
    EnvRecord(
        id="airship_gym/Airship6DOF-v0",
        entry_point="airship_gym.envs.airship_6dof:Airship6DOFEnv",
        vector_entry_point="airship_gym.envs.airship_6dof_vector:Airship6DOFVectorEnv",
        suite="airship_gym.suites:sixdof_suite", suite_durations=(60.0, 5.0),
        headline=("rms_path_deviation", True),
        baselines={"pd-heading": "baselines.sixdof_pd_heading:PDHeadingPolicy"},
        trajectory="airship_gym.envs.airship_glide:glide_angle_trajectory",
        realistic_preset="airship_gym.tasks.airship_arguments:SIXDOF_REALISTIC",
        policy_interface=("action_scale", "dt", "substeps"),
        speed_targets={"single_env": 0.5},
    ),
):
    register_env(_record)

ENV_IDS = tuple(ENVS)
"""The package's env ids (the registry's records: :data:`airship_gym.registry.ENVS`)."""

jit.initialize()
