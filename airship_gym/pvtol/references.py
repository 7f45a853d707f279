"""Reference trajectories for PVTOL tracking (Zhu & Chen 2019, sec 2.2 and sec 3).

A reference is a frozen, validated object with ``sample(t) -> ReferenceSample`` (the desired
outputs and their first four time derivatives, as the ideal-internal-dynamics filter eq (20)
and the control law eq (31) need) and ``switch_times`` (the instants where the trajectory
changes, empty for a single circle). Units follow :mod:`airship_gym.pvtol.dynamics`.

* :class:`CircleReference` -- ``y_d = R cos(omega t)``, ``z_d = R sin(omega t)`` (sec 2.2,
  Sim 1; paper values ``R = 1``, ``omega = 0.1`` rad/s).
* :class:`ManeuverReference` -- Sim 2: the first circle until ``switch_time``, then
  ``R2 = 1.2``, ``omega2 = 0.2``. The paper writes the second circle with the same formula
  ``y_d = R cos(omega t)`` and the new constants, i.e. with *absolute* time, so the reference
  position jumps at the switch (the transient of its Figs. 14-15); that is the default.
  ``continuous_phase=True`` instead starts the second circle at the first circle's phase
  (``theta = omega t_s + omega2 (t - t_s)``), so only the radius and rate jump.
"""

from __future__ import annotations

import math
from dataclasses import dataclass, fields
from typing import Any, NamedTuple

from airship_gym.validation import check_nonnegative, check_positive


class ReferenceSample(NamedTuple):
    """Desired outputs at one instant.

    ``y`` and ``z`` are ``(value, 1st, 2nd, 3rd, 4th derivative)``; ``phase`` is the angle of
    the point on the current circle (continuous in time within a segment), ``omega`` the
    current angular rate (the exosystem frequency of eq 23), ``radius`` the current radius and
    ``segment`` the index of the current piece (0 before the first switch).
    """

    y: tuple[float, float, float, float, float]
    z: tuple[float, float, float, float, float]
    phase: float
    omega: float
    radius: float
    segment: int


def circle_sample(radius: float, omega: float, phase: float, segment: int) -> ReferenceSample:
    """Sample of ``(R cos(theta), R sin(theta))`` moving at ``theta' = omega``."""
    c = math.cos(phase)
    s = math.sin(phase)
    r1 = radius * omega
    r2 = r1 * omega
    r3 = r2 * omega
    r4 = r3 * omega
    return ReferenceSample(
        (radius * c, -r1 * s, -r2 * c, r3 * s, r4 * c),  # y_d = R cos(omega t) (sec 3)
        (radius * s, r1 * c, -r2 * s, -r3 * c, r4 * s),  # z_d = R sin(omega t) (sec 3)
        phase,
        omega,
        radius,
        segment,
    )


def _validate(obj: Any) -> None:
    for f in fields(obj):
        value = getattr(obj, f.name)
        if f.name == "switch_time":
            object.__setattr__(obj, f.name, check_nonnegative(f.name, value))
        elif f.type in ("float", float):
            object.__setattr__(obj, f.name, check_positive(f.name, value))


@dataclass(frozen=True)
class CircleReference:
    """Circle ``y_d = R cos(omega t)``, ``z_d = R sin(omega t)`` (sec 2.2 / Sim 1).

    ``radius`` > 0 and ``omega`` > 0 (rad/s, counter-clockwise in the (y, z) plane).
    """

    radius: float = 1.0
    omega: float = 0.1

    def __post_init__(self) -> None:
        _validate(self)

    @property
    def switch_times(self) -> tuple[float, ...]:
        """No switches."""
        return ()

    def sample(self, t: float) -> ReferenceSample:
        """Desired outputs and derivatives at time ``t`` [s]."""
        return circle_sample(self.radius, self.omega, self.omega * t, 0)


@dataclass(frozen=True)
class ManeuverReference:
    """Sim 2 maneuver: circle (radius, omega) until ``switch_time``, then (radius2, omega2).

    For ``t >= switch_time`` the second circle is used (``segment = 1``). With the default
    ``continuous_phase=False`` its phase is ``omega2 t`` (the paper's absolute-time formula,
    the reference jumps); with ``True`` it is ``omega switch_time + omega2 (t - switch_time)``.
    Radii and rates must be > 0, ``switch_time`` >= 0.
    """

    radius: float = 1.0
    omega: float = 0.1
    switch_time: float = 60.0
    radius2: float = 1.2
    omega2: float = 0.2
    continuous_phase: bool = False

    def __post_init__(self) -> None:
        if not isinstance(self.continuous_phase, bool):
            raise ValueError(
                f"continuous_phase must be a bool, got {self.continuous_phase!r}"
            )
        _validate(self)

    @property
    def switch_times(self) -> tuple[float, ...]:
        """The single switch instant."""
        return (self.switch_time,)

    def sample(self, t: float) -> ReferenceSample:
        """Desired outputs and derivatives at time ``t`` [s]."""
        ts = self.switch_time
        if t < ts:
            return circle_sample(self.radius, self.omega, self.omega * t, 0)
        if self.continuous_phase:
            phase = self.omega * ts + self.omega2 * (t - ts)
        else:
            phase = self.omega2 * t  # Sim 2: y_d = R cos(omega t) with the new R, omega
        return circle_sample(self.radius2, self.omega2, phase, 1)


Reference = CircleReference | ManeuverReference

REFERENCES: dict[str, type] = {"circle": CircleReference, "maneuver": ManeuverReference}
"""Reference names accepted by :func:`make_reference` (and the env's ``reference`` kwarg)."""


def make_reference(name: str, **kwargs: Any) -> CircleReference | ManeuverReference:
    """Build the reference called ``name`` ("circle" | "maneuver") from its fields.

    Unknown field names raise ``ValueError`` naming them.
    """
    if name not in REFERENCES:
        raise ValueError(f"reference must be one of {list(REFERENCES)}, got {name!r}")
    cls = REFERENCES[name]
    allowed = {f.name for f in fields(cls)}
    unknown = sorted(set(kwargs) - allowed)
    if unknown:
        raise ValueError(
            f"reference {name!r} has no field(s) {unknown}; allowed: {sorted(allowed)}"
        )
    return cls(**kwargs)
