"""What the airship envs share: argument checks, the action map, the episode bookkeeping.

:class:`~airship_gym.envs.airship_glide.AirshipGlideEnv` (longitudinal, eq 31 / 35-38) and
:class:`~airship_gym.envs.airship_6dof.Airship6DOFEnv` (eq 23 / 30) fly the same glide-path
schedule with the same internal masses, so they validate the same arguments the same way,
map actions to controls by the same symmetric bounds and check ``options["state"]`` and an
ended episode the same way; their vector envs (:class:`AirshipVectorEnv`) build their
conditions, sample their sub-envs' gusts and take a start state the same way. Those parts
live here, once; the env modules keep their physics, observation and info.
"""

from __future__ import annotations

import math
from collections.abc import Mapping, Sequence
from dataclasses import replace
from typing import Any, ClassVar

import gymnasium as gym
import numpy as np
from gymnasium import spaces
from gymnasium.utils import seeding
from gymnasium.vector import AutoresetMode

from airship_gym.elementwise import OBS_BOUND
from airship_gym.envs.batched_vector import BatchedVectorEnv
from airship_gym.render import RENDER_MODES, Renderer, render_env, render_metadata
from airship_gym.validation import (
    EPISODE_OVER,
    check_action,
    check_allocation,
    check_choice,
    check_episode_steps,
    check_options,
    check_range,
    check_state,
    check_state_rows,
)

STATE_BOUND = 1e6
"""Bound on every entry of a start state given to ``reset(options={"state": ...})``."""


# ---------------------------------------------------------------------- argument checks
def check_timing_arguments(a: Mapping[str, Any]) -> tuple[float, float, float, float, int]:
    """``(airspeed, segment_duration, transition_time, dt, substeps)`` of parsed arguments
    (an argument table's), with ``dt <= transition_time <= segment_duration``."""
    V, D, tz, h = (a[k] for k in ("airspeed", "segment_duration", "transition_time", "dt"))
    if tz > D:
        raise ValueError(f"transition_time must be in (0, {D}] (segment_duration), got {tz}")
    if h > tz:
        raise ValueError(f"dt must be <= transition_time ({tz}), got {h}")
    return V, D, tz, h, a["substeps"]


def wind_arguments(a: Mapping[str, Any]) -> dict[str, Any]:
    """The wind model's keyword arguments (``WindModel`` / ``WindModel3D``) from parsed
    arguments."""
    return {"speed": a["wind_speed"], "angle_deg": a["wind_angle_deg"],
            "gust_intensity": a["gust_intensity"], "gust_length_scale": a["gust_length_scale"],
            "airspeed_for_gusts": a["airspeed"], "kind": a["gust_kind"]}


def check_segments_fit(
    segments: Sequence[Any], ballast_travel: float, balloonet_mass_range: tuple[float, float],
    max_abs_theta_deg: float = 90.0,
) -> None:
    """Each segment's trim inside the envelope (ballast travel, balloonet range, pitch
    limit: the start is the first one's), else ValueError naming ``path[i]``."""
    lo, hi = balloonet_mass_range
    for seg in segments:
        theta = math.degrees(float(seg.equilibrium.theta))
        if abs(theta) >= max_abs_theta_deg:
            raise ValueError(
                f"path[{seg.index}] = {seg.glide_angle_deg} deg needs theta = {theta:.4g} deg,"
                f" outside max_abs_theta_deg = {max_abs_theta_deg} deg"
            )
        if abs(seg.r_y1) > ballast_travel:
            raise ValueError(
                f"path[{seg.index}] = {seg.glide_angle_deg} deg needs r_y1 = {seg.r_y1:.4g} m,"
                f" outside ballast_travel = {ballast_travel} m"
            )
        if not lo <= seg.m_q <= hi:
            raise ValueError(
                f"path[{seg.index}] = {seg.glide_angle_deg} deg needs m_q = {seg.m_q:.4g} kg,"
                f" outside balloonet_mass_range = {balloonet_mass_range}"
            )


def checked_action(action: Any, k: int) -> tuple[float, ...]:
    """The action as k floats clipped to [-1, 1]; ValueError unless of shape (k,) and finite
    (:func:`airship_gym.validation.check_action`)."""
    vals = check_action(action, k)
    return tuple([-1.0 if v < -1.0 else (1.0 if v > 1.0 else float(v)) for v in vals])


def check_episode_length(duration: float, dt: float) -> None:
    """``ValueError`` when ``len(path) * segment_duration / dt`` exceeds the step limit."""
    check_episode_steps("len(path) * segment_duration / dt", duration / dt)


# ---------------------------------------------------------------------- action map
def control_from_action(action: np.ndarray, scales: Sequence[float],
                        bounds: Sequence[float] | None = None) -> np.ndarray:
    """Normalized action(s) -> physical control, last axis k: the action clipped to [-1, 1]
    times ``scales``, saturated at ``+-bounds`` (None: the scales are the bounds)."""
    a = np.clip(np.asarray(action, dtype=float), -1.0, 1.0) * np.asarray(scales)
    if bounds is None:
        return a
    b = np.asarray(bounds, dtype=float)
    return np.minimum(np.maximum(a, -b), b)


def action_from_control(control: np.ndarray, scales: Sequence[float]) -> np.ndarray:
    """Physical control(s) -> normalized action ``control / scales``, clipped to [-1, 1]
    (float32)."""
    u = np.asarray(control, dtype=float) / np.asarray(scales)
    return np.clip(u, -1.0, 1.0).astype(np.float32)


def check_action_scale(scale: Sequence[float] | None,
                       bounds: Sequence[float]) -> tuple[float, ...]:
    """The command of ``a = +-1`` per input: ``action_scale`` (one entry per input, else
    ``ValueError`` naming it) or, when None, the bounds."""
    if scale is None:
        return tuple(bounds)
    if len(scale) != len(bounds):
        raise ValueError(f"action_scale must have {len(bounds)} entries (one per action "
                         f"entry), got {len(scale)}")
    return tuple(float(v) for v in scale)


def episode_end(schedule_duration: float, dt: float,
                episode_duration: float | None) -> tuple[int, float]:
    """The control step and time an episode from t = 0 ends at (truncation): after
    ``episode_duration`` (``ValueError`` when shorter than ``dt``), at the end of the
    schedule at the latest."""
    n_steps = max(1, math.ceil(schedule_duration / dt - 1e-9))
    if episode_duration is None:
        return n_steps, schedule_duration
    if episode_duration < dt:
        raise ValueError(f"episode_duration must be >= dt ({dt}), got {episode_duration!r}")
    end = max(1, math.ceil(episode_duration / dt - 1e-9))
    if end >= n_steps:
        return n_steps, schedule_duration
    return end, end * dt


def observation_box(dim: int, nonnegative: Sequence[int], unit: int) -> spaces.Box:
    """``Box((dim,), float32)`` with bounds +-OBS_BOUND, low 0 at ``nonnegative`` and [0, 1]
    at ``unit`` (the time to the switch)."""
    low = np.full(dim, -OBS_BOUND, dtype=np.float32)
    high = np.full(dim, OBS_BOUND, dtype=np.float32)
    low[list(nonnegative)] = 0.0
    high[unit] = 1.0
    return spaces.Box(low, high, dtype=np.float32)


def refuse_single_env_draws(kwargs: Mapping[str, Any], names: Sequence[str]) -> None:
    """``ValueError`` when ``kwargs`` sets one of the single env's per-episode draws
    ``names`` (``wind_speed_range``, ...): a vector env randomizes the quantity per sub-env
    with ``domain_randomization`` instead."""
    for name in names:
        if kwargs.get(name) is not None:
            option = name.replace("_range", "")
            raise ValueError(f"{name} is the single env's only: randomize {option} per "
                             f"sub-env with domain_randomization={{{option!r}: (low, high)}}")


# ---------------------------------------------------------------------- the env base
class AirshipPathEnv(gym.Env):
    """Base of the airship envs: bookkeeping shared by the glide and the 6-DOF env.

    Subclasses set ``dt``, ``control_bounds``, ``state_names``, ``schedule`` (with
    ``duration``) and keep ``_state`` (empty before the first reset), ``_step_count``,
    ``_last_obs``, ``_flown`` (the flown path the frames draw); they call
    :meth:`_start_episode` in ``reset`` and :meth:`_check_can_step` / :meth:`_end_if_done`
    in ``step``.
    """

    metadata: ClassVar[dict[str, Any]] = {"render_modes": ["rgb_array", "human"], "render_fps": 20,
                                          "render_every": 2, "render_speedup": 10}

    dt: float
    control_bounds: tuple[float, ...]
    action_scales: tuple[float, ...]
    state_names: tuple[str, ...]
    _state: Sequence[float]
    _step_count: int
    _episode_over: bool = False
    _renderer: Renderer | None = None
    _flown: list

    @property
    def time(self) -> float:
        """Simulated time [s] since reset."""
        return self._step_count * self.dt

    @property
    def state(self) -> np.ndarray:
        """Physical state, layout :attr:`state_names`."""
        return np.array(self._state)

    def action_to_control(self, action: np.ndarray) -> np.ndarray:
        """Normalized action(s) -> physical command, last axis k: ``clip(a, -1, 1) *
        action_scales`` saturated at the bounds (:func:`control_from_action`)."""
        return control_from_action(action, self.action_scales, self.control_bounds)

    def control_to_action(self, control: np.ndarray) -> np.ndarray:
        """Physical command(s) -> normalized action ``control / action_scales``, clipped to
        [-1, 1] (float32)."""
        return action_from_control(control, self.action_scales)

    def _state_option(self, options: dict[str, Any] | None) -> tuple[float, ...] | None:
        """``options["state"]`` as a validated tuple (None when not given); other keys
        are refused."""
        options = check_options(options, ("state",))
        if "state" not in options:
            return None
        return check_state("options['state']", options["state"], self.state_names,
                           STATE_BOUND)

    def _start_episode(self) -> None:
        self._step_count = 0
        self._episode_over = False

    def _check_can_step(self) -> None:
        if not self._state:
            raise RuntimeError("call reset() before step()")
        if self._episode_over:
            raise RuntimeError(EPISODE_OVER)

    def _end_if_done(self, terminated: bool, truncated: bool) -> None:
        if terminated or truncated:
            self._episode_over = True
        if self.render_mode == "human":
            self.render()

    def _wind_arguments(
        self, wind_speed: float, wind_angle_deg: float, gust_intensity: float,
        gust_length_scale: float, gust_kind: str,
    ) -> dict[str, Any]:
        """The validated keyword arguments of the wind model (``WindModel``/``WindModel3D``)
        shared by the airship envs (``self.airspeed`` set first)."""
        from airship_gym.wind import GUST_KINDS

        return {
            "speed": check_range("wind_speed", wind_speed, 0.0, 20.0),
            "angle_deg": check_range("wind_angle_deg", wind_angle_deg, -360.0, 360.0),
            "gust_intensity": check_range("gust_intensity", gust_intensity, 0.0, 5.0),
            "gust_length_scale": check_range("gust_length_scale", gust_length_scale, 1.0,
                                             1e4),
            "airspeed_for_gusts": self.airspeed,
            "kind": check_choice("gust_kind", gust_kind, GUST_KINDS),
        }

    def _segment_targets(self) -> dict[str, list[float]]:
        """The schedule's segment end times, glide angles and airspeeds (the episode
        summaries' per-segment arguments)."""
        segs = self.schedule.segments
        return {"segment_end_times": [s.end_time for s in segs],
                "segment_glide_angles_deg": [s.glide_angle_deg for s in segs],
                "segment_airspeeds": [s.airspeed for s in segs]}

    # ------------------------------------------------------------------ rendering
    def _setup_rendering(self, render_mode: str | None, render_every: int | None,
                         scene_class: type, title: str) -> None:
        """``render_mode``, the frame timing in ``metadata`` (control period ``dt``, the
        class's ``render_speedup``) and the renderer (:mod:`airship_gym.render`)."""
        self.render_mode = check_choice("render_mode", render_mode, (None, *RENDER_MODES))
        self.metadata = render_metadata(type(self).metadata, self.dt,
                                        type(self).metadata["render_speedup"], render_every)
        self._renderer = None if render_mode is None else Renderer(
            scene_class, render_mode, self.metadata, title)

    def render(self) -> np.ndarray | None:
        """``rgb_array``: an (H, W, 3) uint8 frame; ``human``: update the window (every
        ``render_every``-th step)."""
        return render_env(self, self._renderer, self._step_count, bool(self._flown))

    def close(self) -> None:
        if self._renderer is not None:
            self._renderer.close()


# ---------------------------------------------------------------------- the vector env base
class AirshipVectorEnv(BatchedVectorEnv):
    """Base of the airship vector envs: conditions, gusty sub-envs, the state option.

    :meth:`_build_conditions` builds the template single env (the shared kwargs'), bounds the
    RK4 stage winds, and makes one single env per distinct condition (``_configs``, one per
    sub-env) and the wind rows: each sub-env's mean wind ``_mean_wind`` (N, 2 or 3),
    ``_gusty`` flags, a copy of each gusty sub-env's wind model (its own gust history, drawn
    from the sub-env's generator as the single env draws it) and the RK4 stage winds
    ``_stage_winds`` (N, substeps, 3, sample size; the mean-wind rows hold their mean wind).
    The subclass keeps ``_k`` (steps on the schedule's clock), ``_base`` (each episode's
    start step) and ``_starts`` (each sub-env's start state without gusts) and draws its
    episode starts (:meth:`_episode_starts`).
    """

    metadata: ClassVar[dict[str, Any]] = {
        "render_modes": ["rgb_array"],
        "render_fps": 10,
        "autoreset_mode": AutoresetMode.NEXT_STEP,
    }
    _trace_attr = "_flown"
    _reset_options = ("state",)
    single_env_only: ClassVar[tuple[str, ...]] = ()
    """The single env's per-episode draws the vector env refuses
    (:func:`refuse_single_env_draws`)."""
    state_names: tuple[str, ...]
    dt: float
    substeps: int
    _k: np.ndarray
    _base: np.ndarray
    _starts: np.ndarray

    def _build_conditions(self, sample_size: int) -> tuple[Any, list[Any]]:
        """The template single env and the sub-envs' condition envs (class doc); the stage
        winds hold ``sample_size`` floats each (the inertial sample of the env's wind)."""
        n = self.num_envs
        refuse_single_env_draws(self._shared_kwargs, self.single_env_only)
        template = self.single_env_class(**self._shared_kwargs)
        # the RK4 stage winds, bounded before anything else is built
        check_allocation("RK4 stage winds (num_envs x substeps)",
                         24.0 * sample_size * n * template.substeps)
        configs = self._condition_envs(template)
        self._configs = configs
        self.dt, self.substeps, self.params = template.dt, template.substeps, template.params
        self.state_names = template.state_names
        self._mean_wind = np.array([c.wind.mean for c in configs], dtype=float)
        self._gusty = np.array([c.wind.has_gusts for c in configs])
        self._winds = [replace(c.wind) if c.wind.has_gusts else None for c in configs]
        self._stage_winds = np.zeros((n, self.substeps, 3, sample_size))
        self._stage_winds[..., : self._mean_wind.shape[1]] = self._mean_wind[:, None, None, :]
        return template, configs

    def _generator(self, i: int) -> np.random.Generator:
        """Sub-env ``i``'s generator (a fresh unseeded one before its first seed)."""
        if self._rngs[i] is None:
            self._rngs[i] = seeding.np_random(None)[0]
        return self._rngs[i]  # type: ignore[return-value]

    def _inertial_wind(self, t: np.ndarray, idx: np.ndarray) -> np.ndarray:
        """The inertial wind (the mean wind's components) of sub-envs ``idx`` at their times
        ``t`` since their episode starts (the observations' wind)."""
        out = np.array(self._mean_wind[idx], dtype=float)
        width = out.shape[1]
        for j in np.flatnonzero(self._gusty[idx]).tolist():
            out[j] = self._winds[idx[j]].inertial(float(t[j]))[:width]  # type: ignore[union-attr]
        return out

    def _draw_stage_winds(self, rows: np.ndarray) -> None:
        """The gusty sub-envs' (``rows``) inertial samples at the start, middle and end of
        each RK4 substep of this step (from their own times)."""
        h = self.dt / self.substeps
        for i in rows.tolist():
            wind, t0 = self._winds[i], float((self._k[i] - self._base[i]) * self.dt)
            for j in range(self.substeps):
                tj = t0 + j * h
                for stage, t in enumerate((tj, tj + 0.5 * h, tj + h)):
                    self._stage_winds[i, j, stage] = wind.inertial(t)  # type: ignore[union-attr]

    def _step_winds(self, restart: np.ndarray) -> np.ndarray:
        """Before a step: the stage winds of the gusty sub-envs that do not restart, and the
        inertial wind of every sub-env after the step (a restarting one's at its start)."""
        gusty = np.flatnonzero(self._gusty)
        if not gusty.size:
            return self._mean_wind
        self._draw_stage_winds(gusty[~restart[gusty]])
        t_next = np.where(restart, 0, self._k + 1 - self._base) * self.dt  # since the start
        return self._inertial_wind(t_next, np.arange(self.num_envs))

    def _episode_starts(
        self, idx: np.ndarray, x0: np.ndarray, given: bool
    ) -> tuple[np.ndarray, np.ndarray]:
        """Draw the episode starts of sub-envs ``idx`` from their generators, as their single
        envs' resets do, from the start states ``x0`` (unless ``given``, the ones drawn):
        the states and the start steps."""
        raise NotImplementedError

    def _start_states(
        self, idx: np.ndarray, states: np.ndarray | None
    ) -> tuple[np.ndarray, np.ndarray]:
        """The episode starts (states, start steps) of sub-envs ``idx``: from the given
        ``states`` (rows of all sub-envs) or their conditions' starts
        (:meth:`_episode_starts`)."""
        x0 = self._starts[idx] if states is None else np.array(states[idx], dtype=float)
        return self._episode_starts(idx, x0, given=states is not None)

    def _reset_states(self, options: dict[str, Any], idx: np.ndarray) -> np.ndarray | None:
        """``options["state"]`` (one state or (num_envs, dim)) as (num_envs, dim)."""
        if "state" not in options:
            return None
        return check_state_rows("options['state']", options["state"], self.state_names,
                                self.num_envs, STATE_BOUND)
