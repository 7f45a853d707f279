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

The airship bounds (SI, both airship envs) lie 10-100x beyond the largest state a valid
argument can command in one control period (Table 1's 100 kg ballast pushed by the largest
``max_ballast_force``, 1e5 N, or ``max_ballast_acceleration``, 100 m/s^2, for the longest
``dt``, 10 s: 1e4 m/s and 5e4 m; the largest ``max_balloonet_acceleration``, 1000 kg/s^2:
1e4 kg/s and 5e4 kg); a valid glide flies at an airspeed <= 20 m/s in a wind <= 20 m/s with
gusts of sigma <= 5 m/s and pitches at < 1 rad/s, and the model's incompressible
aerodynamics end far below the speed of sound (~340 m/s).
"""

from __future__ import annotations

import math

from airship_gym.jit import jit

SPEED_LIMIT = 1e5
"""|velocity| [m/s]: the hull's body velocity and the ballast's velocity in the body
frame."""
ANGULAR_RATE_LIMIT = 1e3
"""|angular rate| [rad/s]."""
BALLAST_OFFSET_LIMIT = 1e6
"""|ballast position - its nominal position| [m] in the body frame (``ballast_travel`` <=
10 m ends the episode long before)."""
MASS_LIMIT = 1e6
"""|balloonet mass| [kg] (``balloonet_mass_range`` <= 1e4 kg ends the episode long
before)."""
MASS_RATE_LIMIT = 1e6
"""|balloonet mass rate| [kg/s]."""
PATH_DISTANCE_LIMIT = 1e12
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
