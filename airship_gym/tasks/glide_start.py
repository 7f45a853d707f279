"""The glide episode's start (Liu, Wu & Hu 2010, sec 4.1): where, when and in which state.

:class:`GlideStarts` holds the episode starts of one condition
(:class:`~airship_gym.tasks.glide.GlideCondition`): the start segment drawn from
``start_segment_range`` and its first control step, the step and time the episode ends at,
and the start state, the previous segment's air-relative trim at the segment's path vertex
in the wind at the start (the trim in the mean wind when a gust makes it infeasible or puts
it outside the envelope). The env manual's Starting State and Episode End state the rules;
the single env and the vector env both draw their starts here. Pure Python: the trims are
solved once per segment and wind.
"""

from __future__ import annotations

import math
from collections.abc import Mapping, Sequence
from typing import Any

import numpy as np

from airship_gym.airship.equilibrium import glide_equilibrium_in_wind
from airship_gym.airship.glide_path import GlideSchedule, ground_velocity
from airship_gym.airship.transformed import to_transformed_state
from airship_gym.jit import python_function
from airship_gym.tasks.glide import GlideCondition, internal_motion
from airship_gym.wind import WindModel

State = tuple[float, ...]
_internal_motion = python_function(internal_motion)


def segment_start_steps(schedule: GlideSchedule, dt: float) -> tuple[int, ...]:
    """The first control step at which each segment's targets are in force (0 for the
    first): the segment rule of :meth:`~airship_gym.airship.glide_path.GlideSchedule.
    segment_index` at ``step * dt``."""
    steps = [0]
    for k in range(1, len(schedule.segments)):
        j = max(math.ceil(schedule.segments[k].start_time / dt) - 1, steps[-1])
        while schedule.segment_index(j * dt) < k:
            j += 1
        steps.append(j)
    return tuple(steps)


def with_ballast_mass(x: Sequence[float], force: bool, ratio: float) -> State:
    """Start state ``x`` of a plant whose ballast mass is ``ratio`` times the nominal one
    (model error): in force mode the ballast momenta ``Gamma_y = m_y (V + r_y' + Omega x
    r_y)`` scaled by ``ratio`` (the same velocities); the acceleration mode's state holds
    the velocities themselves."""
    if not force or ratio == 1.0:
        return tuple(x)
    return (*x[:6], x[6] * ratio, x[7] * ratio, *x[8:])


class GlideStarts:
    """The episode starts of one condition, from the parsed arguments ``a`` (its
    ``start_segment_range`` and ``episode_duration`` checked here: ``ValueError`` naming
    them)."""

    def __init__(self, condition: GlideCondition, a: Mapping[str, Any]) -> None:
        self.condition = condition
        schedule, self.dt, self.params = condition.schedule, a["dt"], a["params"]
        self.accel = a["action_mode"] == "acceleration"
        self.envelope = (a["max_abs_theta_deg"], a["ballast_travel"], *a["balloonet_mass_range"])
        self.segment_range: tuple[int, int] | None = a["start_segment_range"]
        n = len(schedule.segments)
        if self.segment_range is not None and self.segment_range[1] >= n:
            raise ValueError(f"start_segment_range must hold segment indices <= len(path) - 1 "
                             f"= {n - 1}, got {self.segment_range}")
        duration = a["episode_duration"]
        if duration is not None and duration < self.dt:
            raise ValueError(f"episode_duration must be >= dt ({self.dt}), got {duration!r}")
        self.n_steps = max(1, math.ceil(schedule.duration / self.dt - 1e-9))
        """Control steps of the whole schedule (truncation at its end)."""
        self.episode_steps = self.n_steps if duration is None else max(
            1, math.ceil(duration / self.dt - 1e-9))
        self.segment_steps = segment_start_steps(schedule, self.dt)
        self.lead_range: tuple[float, float] | None = a["start_lead_range"]
        if self.lead_range is not None:
            if self.segment_range is None:
                raise ValueError("start_lead_range needs start_segment_range (the segment "
                                 "whose switch the episode starts before)")
            if self.lead_range[1] > a["segment_duration"]:
                raise ValueError(f"start_lead_range must lie within segment_duration "
                                 f"({a['segment_duration']}), got {self.lead_range}")
        self._mean_wind_trims: dict[tuple[int, int], State] = {}

    def begin(self, rng: np.random.Generator, wind: WindModel | None) -> tuple[int, int]:
        """Draw an episode's start from ``rng`` in the one order of the envs' streams: the
        gust history of a gusty ``wind`` (the env's own model), then the start segment and
        step (:meth:`draw`)."""
        if wind is not None and wind.has_gusts:
            wind.reset(rng)
        return self.draw(rng)

    def draw(self, rng: np.random.Generator) -> tuple[int, int]:
        """An episode's start segment and start step (``(0, 0)`` without
        ``start_segment_range``: nothing drawn): the segment's switch or, with
        ``start_lead_range`` and a segment after the first, a lead drawn from it (after the
        segment) before the switch, in whole control steps, within the previous segment."""
        if self.segment_range is None:
            return 0, 0
        low, high = self.segment_range
        k = int(rng.integers(low, high + 1))
        step = self.segment_steps[k]
        if self.lead_range is not None and k > 0:
            lead = round(float(rng.uniform(*self.lead_range)) / self.dt)
            step = max(step - lead, self.segment_steps[k - 1])
        return k, step

    def lead_steps(self, segment: int, start_step: int | None) -> int:
        """Control steps from ``start_step`` to ``segment``'s switch (0: at the switch)."""
        return 0 if start_step is None else self.segment_steps[segment] - start_step

    def end(self, base: int) -> tuple[int, float]:
        """The step and time an episode starting at step ``base`` ends at (truncation): at
        ``episode_duration`` after the start, at the schedule's end at the latest."""
        end = base + self.episode_steps
        if end >= self.n_steps:
            return self.n_steps, self.condition.schedule.duration
        return end, end * self.dt

    def trim(self, inertial_wind: Sequence[float] | None = None, segment: int = 0,
             lead_steps: int = 0) -> State:
        """The start (the state layout of the action mode) of an episode starting at
        ``segment``: the previous segment's air-relative trim (the first's for segment 0)
        at ``segment``'s path vertex, or ``lead_steps`` control steps before it on the
        previous segment's path, in the wind sample ``(W1, W3, ..)`` at the start (default:
        the mean wind, which a gusty wind has not: ``ValueError``)."""
        wind = self.condition.wind
        if inertial_wind is None:
            if wind.has_gusts:
                raise ValueError("a gusty wind needs its sample at t = 0")
            inertial_wind = (*wind.mean, 0.0, 0.0)
        schedule, params = self.condition.schedule, self.params
        seg = schedule.segments[max(segment - 1, 0)]
        W1, W3 = float(inertial_wind[0]), float(inertial_wind[1])
        if W1 == 0.0 and W3 == 0.0:
            eq = seg.equilibrium
        else:  # same air-relative trim; ground velocity V_a + W (section 4.1's design)
            v1, v3 = ground_velocity(seg.glide_angle_deg, seg.airspeed, (W1, W3))
            eq = glide_equilibrium_in_wind(
                math.degrees(math.atan2(-v3, v1)), math.hypot(v1, v3), math.hypot(W1, W3),
                math.degrees(math.atan2(W3, W1)), params,
            )
        x = eq.to_state(params)
        lead = lead_steps * self.dt
        (b1, b3), (v1, v3) = schedule.segments[segment].start_position, seg.ground_velocity
        x[9:11] = (b1 - lead * v1, b3 - lead * v3)
        if self.accel:
            x = to_transformed_state(x, params)
        return tuple(float(v) for v in x)

    def mean_wind(self, segment: int, lead_steps: int = 0) -> State:
        """:meth:`trim` of ``segment`` in the mean wind (cached; checked feasible and
        inside the envelope by :meth:`check`)."""
        key = (segment, lead_steps)
        if key not in self._mean_wind_trims:
            self._mean_wind_trims[key] = self.trim((*self.condition.wind.mean, 0.0, 0.0),
                                                   segment, lead_steps)
        return self._mean_wind_trims[key]

    def state(self, segment: int, wind: WindModel | None = None,
              start_step: int | None = None) -> State:
        """The start state of an episode at ``segment`` from ``start_step`` (None: its
        switch; :meth:`draw`): the trim in the mean wind, or in a gusty ``wind`` (reset:
        :meth:`begin`) the trim in its sample at the start, unless that gust makes it
        infeasible or puts it outside the envelope (then the mean wind's)."""
        lead = self.lead_steps(segment, start_step)
        if wind is None or not wind.has_gusts:
            return self.mean_wind(segment, lead)
        try:
            x = self.trim(wind.inertial(0.0), segment, lead)
        except (ValueError, ArithmeticError):
            return self.mean_wind(segment, lead)
        return x if self.inside_envelope(x) else self.mean_wind(segment, lead)

    def inside_envelope(self, x: Sequence[float]) -> bool:
        """Whether state ``x`` is inside the termination limits (an episode may start
        there)."""
        r_y1, _, m_q, _, _, _ = _internal_motion(tuple(x), self.params.m_y, 0.0)
        max_theta, travel, lo, hi = self.envelope
        return abs(math.degrees(x[0])) < max_theta and abs(r_y1) <= travel and lo <= m_q <= hi

    def check(self, wind_field: str | None = None) -> None:
        """Solve the start trims in the mean wind now (the first segment's, and with
        ``start_segment_range`` the previous segment's of each start segment), so a wind that
        makes one infeasible or puts it outside the envelope is a construction error naming
        the fields (``wind_field``: the argument the wind speed comes from, ``wind_speed=v``
        by default)."""
        wind = self.condition.wind
        speed = wind_field or f"wind_speed={wind.speed}"
        fields, lower = f"{speed}, wind_angle_deg={wind.angle_deg}", speed.split("=")[0]
        low, high = self.segment_range or (0, 0)
        for k in range(low, high + 1):
            seg = self.condition.schedule.segments[max(k - 1, 0)]
            try:
                start = self.mean_wind(k)
            except ValueError as exc:
                raise ValueError(
                    f"{fields}: segment {seg.index} (glide angle {seg.glide_angle_deg} deg, "
                    f"airspeed {seg.airspeed} m/s) has no trim in this wind ({exc}); lower "
                    f"{lower} or change the path"
                ) from None
            if not self.inside_envelope(start):
                raise ValueError(
                    f"{fields}: segment {seg.index}'s trim in this wind is outside the "
                    f"envelope (ballast_travel, balloonet_mass_range, max_abs_theta_deg); "
                    f"lower {lower} or widen them"
                )
