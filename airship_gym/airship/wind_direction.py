"""The wind's direction convention, stated once for the whole package: a constant wind as
inertial components.

The wind is the velocity of the air in the inertial frame {o} (i forward-horizontal, k
*down*, see :mod:`airship_gym.airship.parameters`), given by a speed and the direction the
air moves *toward*, ``angle_deg`` measured from the forward horizontal i, **positive
downward** (toward k)::

    W1 = speed cos(angle),  W3 = speed sin(angle)      (inertial components, W3 down)

so 0 deg is a tailwind, 180 deg a headwind, 90 deg a downdraft, -90 deg an updraft. The
paper's Table-3 wind (blowing backward, 25 deg below the horizontal) is 155 deg.

In 3-D (inertial frame i forward (north), j starboard (east), k down) ``heading_deg`` is the
azimuth of the vertical plane the air moves in, from i toward j (clockwise seen from above);
``angle_deg`` is the inclination *in that plane*, with the 2-D meaning, so
``heading_deg = 0`` is exactly the longitudinal wind with W2 = 0::

    W1 = speed cos(angle) cos(heading),  W2 = speed cos(angle) sin(heading),
    W3 = speed sin(angle)

The physics (the equilibria in wind) needs only these components; the wind model with its
gusts is :mod:`airship_gym.wind`.
"""

from __future__ import annotations

import math


def wind_vector(speed: float, angle_deg: float) -> tuple[float, float]:
    """Inertial components ``(W1, W3)`` [m/s] (W3 down) of a wind of ``speed`` toward
    ``angle_deg`` below the forward horizontal (module convention)."""
    a = math.radians(angle_deg)
    return speed * math.cos(a), speed * math.sin(a)


def wind_vector_3d(speed: float, angle_deg: float, heading_deg: float = 0.0) -> tuple[float, ...]:
    """Inertial components ``(W1, W2, W3)`` [m/s] (W3 down) of a wind of ``speed`` moving
    toward azimuth ``heading_deg`` (from i toward j) at ``angle_deg`` below the horizontal in
    that vertical plane (module convention; ``heading_deg = 0`` is :func:`wind_vector`)."""
    W_h, W3 = wind_vector(speed, angle_deg)  # in the vertical plane of the heading
    h = math.radians(heading_deg)
    return W_h * math.cos(h), W_h * math.sin(h), W3
