"""Properties of the PVTOL reference trajectories (sec 2.2, Sim 1 and Sim 2)."""

from __future__ import annotations

import math

import numpy as np
import pytest

from airship_gym.pvtol.references import (
    CircleReference,
    ManeuverReference,
    make_reference,
)


@pytest.mark.parametrize(
    "ref", [CircleReference(), CircleReference(2.0, 0.7), ManeuverReference()]
)
@pytest.mark.parametrize("t", [0.0, 3.3, 59.0, 75.0])
def test_derivatives_match_finite_differences(ref, t: float) -> None:
    h = 1e-4
    for axis in ("y", "z"):
        def f(s: float, axis: str = axis) -> tuple[float, ...]:
            return getattr(ref.sample(s), axis)

        for order in range(4):
            fd = (f(t + h)[order] - f(t - h)[order]) / (2 * h)
            assert fd == pytest.approx(f(t)[order + 1], rel=1e-6, abs=1e-9), (axis, order)


def test_circle_is_the_papers_formula() -> None:
    ref = CircleReference(radius=1.0, omega=0.1)
    s = ref.sample(7.0)
    assert s.y[0] == pytest.approx(math.cos(0.7))
    assert s.z[0] == pytest.approx(math.sin(0.7))
    assert s.y[2] == pytest.approx(-0.01 * s.y[0])  # y_d'' = -omega^2 y_d
    assert (s.phase, s.omega, s.radius, s.segment) == (pytest.approx(0.7), 0.1, 1.0, 0)
    assert ref.switch_times == ()


def test_maneuver_switches_at_switch_time_with_absolute_time_phase() -> None:
    ref = ManeuverReference()
    before, after = ref.sample(59.999), ref.sample(60.0)
    assert (before.segment, before.radius, before.omega) == (0, 1.0, 0.1)
    assert (after.segment, after.radius, after.omega) == (1, 1.2, 0.2)
    assert after.y[0] == pytest.approx(1.2 * math.cos(0.2 * 60.0))
    assert after.z[0] == pytest.approx(1.2 * math.sin(0.2 * 60.0))
    jump = math.hypot(after.y[0] - before.y[0], after.z[0] - before.z[0])
    assert jump > 0.3  # the paper's Sim 2 transient
    assert ref.switch_times == (60.0,)


def test_continuous_phase_maneuver_keeps_the_phase() -> None:
    ref = ManeuverReference(continuous_phase=True)
    before, after = ref.sample(60.0 - 1e-9), ref.sample(60.0)
    assert after.phase == pytest.approx(before.phase, abs=1e-8)
    assert math.atan2(after.z[0], after.y[0]) == pytest.approx(
        math.atan2(before.z[0], before.y[0]), abs=1e-8
    )
    assert ref.sample(70.0).phase == pytest.approx(6.0 + 0.2 * 10.0)


def test_phase_is_continuous_within_a_segment() -> None:
    ref = ManeuverReference()
    phases = np.array([ref.sample(t).phase for t in np.arange(60.0, 120.0, 0.01)])
    assert np.max(np.abs(np.diff(phases))) < 0.2 * 0.01 + 1e-12


def test_references_are_frozen() -> None:
    ref = CircleReference()
    with pytest.raises(AttributeError):
        ref.radius = 2.0  # type: ignore[misc]


@pytest.mark.parametrize(
    ("name", "kwargs", "field"),
    [
        ("circle", {"radius": 0.0}, "radius"),
        ("circle", {"omega": -0.1}, "omega"),
        ("circle", {"omega": float("nan")}, "omega"),
        ("maneuver", {"switch_time": -1.0}, "switch_time"),
        ("maneuver", {"radius2": -1.0}, "radius2"),
        ("maneuver", {"omega2": 0.0}, "omega2"),
        ("maneuver", {"continuous_phase": "yes"}, "continuous_phase"),
        ("circle", {"radius2": 1.0}, "radius2"),
        ("spiral", {}, "reference"),
    ],
)
def test_make_reference_validates_fields(name: str, kwargs: dict, field: str) -> None:
    with pytest.raises(ValueError, match=field):
        make_reference(name, **kwargs)


def test_make_reference_builds_each_kind() -> None:
    assert make_reference("circle", radius=2.0) == CircleReference(radius=2.0)
    assert make_reference("maneuver", switch_time=30.0).switch_times == (30.0,)
