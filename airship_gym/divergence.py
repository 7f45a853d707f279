"""The divergence rule of every env, written once.

A plant step diverged when a quantity of the state it reached is non-finite or beyond its
bound (:func:`within`); the env then terminates with ``info["diverged"] = True`` and keeps
the last finite state, observation and ``info`` numbers. The bounds are per kind of
quantity, from the physics: far beyond what a valid episode reaches (its envelope or loss
test ends it long before) and far below float64 overflow, so a blowing-up integration is
caught while its numbers are still finite. Positions are measured from the desired path or
reference, never from the origin: a valid long flight goes far from its start, not from its
path. Each task checks its state with :func:`within` after every plant step
(:func:`airship_gym.tasks.pvtol.within_limits`, :func:`airship_gym.tasks.glide.within_limits`,
:func:`airship_gym.tasks.sixdof.diverged`).

The airship bounds (SI, both airship envs): a valid glide flies at an airspeed <= 20 m/s in a
wind <= 20 m/s with gusts of sigma <= 5 m/s, its ballast moves within <= 10 m of its
nominal position and its balloonet holds <= 1e4 kg, and the incompressible aerodynamics of
the model end far below the speed of sound (~340 m/s).
"""

from __future__ import annotations

import math

from airship_gym.jit import jit

SPEED_LIMIT = 1e3
"""|velocity| [m/s]: the hull's body velocity and the ballast's velocity in the body frame
(3x the speed of sound)."""
ANGULAR_RATE_LIMIT = 1e2
"""|angular rate| [rad/s] (16 turns a second; a valid glide pitches at < 1 rad/s)."""
BALLAST_OFFSET_LIMIT = 1e3
"""|ballast position - its nominal position| [m] in the body frame (100x the largest
``ballast_travel``)."""
MASS_LIMIT = 1e6
"""|balloonet mass| [kg] (100x the largest ``balloonet_mass_range``)."""
MASS_RATE_LIMIT = 1e6
"""|balloonet mass rate| [kg/s] (1000x the largest ``max_balloonet_rate``)."""
PATH_DISTANCE_LIMIT = 1e10
"""Distance from the desired path [m]: what ``SPEED_LIMIT`` covers in the longest episode
(1e6 control periods of at most 10 s)."""
ATTITUDE_LIMIT = math.inf
"""Angles and rotation-matrix entries: finite only (the rate bound and the envelope bound
them)."""


@jit(inline=True)
def within(values: tuple, limits: tuple) -> bool:
    """True when every ``|values[i]| < limits[i]`` (a NaN is never within; an infinite
    limit asks for a finite value)."""
    ok = True
    for i in range(len(values)):
        ok = ok and abs(values[i]) < limits[i]
    return ok
