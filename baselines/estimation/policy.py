"""A baseline behind an estimator: :class:`EstimatedPolicy` acts on measurements.

Per call it takes the measurement vector (the measured channels of its design, in the order
of ``design.sensors.channels``; all NaN: no measurement arrived this control step), moves
its filter over the control period with the control it applied last (none at an episode's
first call: the measurement of the start), builds the baseline's observation of the state
estimate (the env's own observation functions, :mod:`baselines.estimation.pvtol` etc.) and
returns the baseline's action. The nominal model is the baseline's own (its ``epsilon`` or
``params``), never an episode's draw.

Two sources of measurements: :meth:`EstimatedPolicy.on_env_sensors` (``make_baseline(name,
env, estimator="ekf")``) takes the env's observation, built from the env's own measurement
(a realistic plant, :mod:`airship_gym.realism`), and recovers the measurement from it;
:meth:`EstimatedPolicy.from_env` takes a measurement vector, e.g. simulated from the true
state by ``design.measure(env.unwrapped.state, rng)``
(:meth:`~baselines.estimation.design.Sensors.measure`), as the filter's tests do.
"""

from __future__ import annotations

from collections.abc import Callable
from typing import Any, NamedTuple

import numpy as np

from airship_gym.policy import AnalyticPolicy
from baselines.estimation.design import EstimatorDesign
from baselines.estimation.kalman import ExtendedKalmanFilter


class EstimatedState(NamedTuple):
    """What :class:`EstimatedPolicy` carries between steps for one env."""

    filter: ExtendedKalmanFilter
    """The episode's filter (updated in place)."""
    policy_state: Any
    """The baseline's own state (its :class:`~airship_gym.policy.EpisodeState`)."""
    control: np.ndarray | None
    """The physical control applied last (None before the first action)."""


class EstimatedPolicy(AnalyticPolicy):
    """``policy`` acting on the estimate of ``design``'s filter (module docstring).

    ``predict(measurement, state, episode_start)`` as every baseline's (one vector, or a
    batch ``(n, m)`` with ``state`` a list of per-env states), the measurement in the place
    of the observation.

    ``observe(x, step, control)`` builds the baseline's observation of state ``x`` at the
    baseline's control step ``step`` (``control`` the last physical control);
    ``action_to_control`` is the env's action map (the plant's physical control);
    ``plant_steps`` the plant steps per control period (the filter's steps between two
    calls). ``measurement_of(obs, step)``, when given, recovers the measurement from the
    env's observation at the baseline's control step ``step`` (the env's own sensors:
    ``predict`` then takes the env's observation, as every policy's).
    """

    def __init__(
        self,
        policy: Any,
        design: EstimatorDesign,
        observe: Callable[[np.ndarray, int, Any], np.ndarray],
        action_to_control: Callable[[np.ndarray], np.ndarray],
        plant_steps: int = 1,
        measurement_of: Callable[[np.ndarray, int], np.ndarray] | None = None,
    ) -> None:
        self.policy = policy
        self.measurement_of = measurement_of
        self.design = design
        self.observe = observe
        self.action_to_control = action_to_control
        self.plant_steps = int(plant_steps)
        self.measurement_size = len(design.sensors.channels)
        self.obs_shape = (self.measurement_size,) if measurement_of is None else policy.obs_shape

    @classmethod
    def from_env(
        cls, name: str, env: Any, estimator: dict[str, Any] | None = None, **options: Any
    ) -> EstimatedPolicy:
        """Baseline ``name`` of ``env`` (``make_baseline(name, env, **options)``) behind the
        env's estimator (``design_for`` of its module, options ``estimator``), fed
        simulated measurements."""
        from baselines import make_baseline

        policy = make_baseline(name, env, **options)
        family = estimator_module(env)
        u = env.unwrapped
        return cls(policy, family.design_for(policy, env, **(estimator or {})),
                   family.Observation(env), u.action_to_control,
                   getattr(u, "hold", 1))  # fmt: skip

    @classmethod
    def on_env_sensors(
        cls, policy: Any, env: Any, estimator: dict[str, Any] | None = None
    ) -> EstimatedPolicy:
        """``policy`` (a baseline of ``env``) behind the filter of the env's own sensors
        (``env_sensor_design`` of its module, options ``estimator``): ``predict`` takes the
        env's observation, built from its measurement."""
        family = estimator_module(env)
        if not hasattr(family, "MeasurementOfObservation"):
            raise ValueError(f"estimator: no estimator on the env's sensors for "
                             f"{type(env.unwrapped).__name__}")
        u = env.unwrapped
        return cls(policy, family.env_sensor_design(policy, env, **(estimator or {})),
                   family.Observation(env), u.action_to_control, getattr(u, "hold", 1),
                   family.MeasurementOfObservation(env))

    def start_state(self, info: dict[str, Any] | None = None) -> EstimatedState:
        """An episode start (``info`` the reset's: the baseline's clock starts there)."""
        return EstimatedState(self.design.make_filter(), self.policy.start_state(info), None)

    def sync_actuators(self, env: Any) -> None:
        """Forwarded to the baseline (the PVTOL baselines follow a redrawn action map)."""
        sync = getattr(self.policy, "sync_actuators", None)
        if sync is not None:
            sync(env)

    def episode_diagnostics(self, state: Any) -> dict[str, Any]:
        """The baseline's own report on the episode that ended in ``state`` (an MPC's solve
        times; empty for a baseline without one)."""
        report = getattr(self.policy, "episode_diagnostics", None)
        if report is None or not isinstance(state, EstimatedState):
            return {}
        return report(state.policy_state)

    def estimate(self, measurement: np.ndarray, state: EstimatedState) -> np.ndarray:
        """The filter's current estimate after ``measurement`` (module docstring)."""
        z = np.asarray(measurement, dtype=float)
        if z.shape != (self.measurement_size,):
            channels = self.design.sensors.channels
            raise ValueError(
                f"measurement must have shape ({self.measurement_size},) (channels {channels}), "
                f"got {z.shape}"
            )
        arrived = None if np.all(np.isnan(z)) else z
        f = state.filter
        if state.control is None:
            return f.advance(self.design.initial_input, arrived, steps=0)
        return f.advance(self.design.model_input(state.control), arrived, self.plant_steps)

    def _advance(self, measurement: np.ndarray, state: Any) -> tuple[np.ndarray, EstimatedState]:
        """One control step (the hook :meth:`~airship_gym.policy.AnalyticPolicy.predict`
        calls per env)."""
        if state is None:
            state = self.start_state()
        elif not isinstance(state, EstimatedState):
            raise TypeError(f"state must be None or the EstimatedState this policy returned, "
                            f"got {type(state).__name__}")  # fmt: skip
        if self.measurement_of is not None:  # the env's observation of its measurement
            measurement = self.measurement_of(measurement, state.policy_state.step)
        x = self.estimate(measurement, state)
        obs = self.observe(x, state.policy_state.step, state.control)
        action, policy_state = self.policy.predict(obs, state.policy_state)
        control = np.asarray(self.action_to_control(action), dtype=float)
        return np.asarray(action), EstimatedState(state.filter, policy_state, control)


ESTIMATOR_MODULES = {
    "airship_gym.envs.pvtol_track:PVTOLTrackEnv": "baselines.estimation.pvtol",
    "airship_gym.envs.airship_glide:AirshipGlideEnv": "baselines.estimation.glide",
    "airship_gym.envs.airship_6dof:Airship6DOFEnv": "baselines.estimation.sixdof",
}
"""The estimation module of each env class (by its registry entry point)."""


def estimator_module(env: Any) -> Any:
    """The estimation module of ``env``'s family (PVTOL, glide or 6-DOF), or of the env class
    of an entry point ``"module:Class"``."""
    import importlib

    if isinstance(env, str):
        key = env
    else:
        u = getattr(env, "unwrapped", env)
        key = f"{type(u).__module__}:{type(u).__name__}"
    if key not in ESTIMATOR_MODULES:
        raise ValueError(f"no estimator for {key}: PVTOL, glide and 6-DOF envs only")
    return importlib.import_module(ESTIMATOR_MODULES[key])
