"""Planned ballast and balloonet transitions, section 3.1 of Liu, Wu & Hu (2010) (sec 4.1).

At each segment switch the ballast r_y1 and the balloonet mass m_q move to the next
segment's equilibrium along :func:`airship_gym.airship.glide_path.planned_transition`:
constant acceleration over the first half of t_z, constant deceleration over the second,
zero velocity at both ends. The command is the plan's acceleration (in the transformed model
r_y1'' = U_y1, m_q'' = U_b exactly, eq 38), taken as the plan's *mean* acceleration over each
control period so that the zero-order hold reproduces the planned velocity at every sample.

Stabilizing feedback: the command adds eq (55)'s PD law on the deviation from the plan (gains
``tracking_gain``, default |w| = 1). In acceleration mode the deviation is zero up to
round-off, so this term is inert; in force mode it corrects the zero-order-hold error of
eq (34) and the unknown gusts, and it holds r_y3 at its design value.
"""

from __future__ import annotations

from typing import Any

import numpy as np

from airship_gym.envs.airship_glide import AirshipGlideEnv
from baselines.glide_pd import (
    GlideController,
    GlideDeclaration,
    InternalState,
    PDGains,
    pd_acceleration,
)


class PlannedTransitionPolicy(GlideController):
    """Section 3.1's planned transitions along the env's declared schedule.

    Time is the policy's step count since the episode start times ``env.dt``
    (:class:`~airship_gym.policy.AnalyticPolicy`'s clock). Options: ``tracking_gain`` (as
    :class:`baselines.glide_pd.PDPolicy`'s ``gain``; default ``"paper-1"``).
    """

    def __init__(
        self, env: AirshipGlideEnv | GlideDeclaration,
        tracking_gain: str | float | dict | PDGains = "paper-1",
    ) -> None:
        super().__init__(env)
        self.gains = PDGains.resolve(tracking_gain)

    @classmethod
    def from_env(cls, env: Any, **options: Any) -> PlannedTransitionPolicy:
        return cls(GlideDeclaration.from_env(cls.unwrap(env)), **options)

    def acceleration(
        self, obs: np.ndarray, s: InternalState, step: int
    ) -> tuple[float, float, float]:
        t = step * self.dt
        now = self.schedule.planned_motion(t)
        nxt = self.schedule.planned_motion(t + self.dt)
        g = self.gains
        # section 3.1: the plan's mean acceleration over [t, t + dt] (exact under the hold)
        U1 = (nxt.rdot_y1 - now.rdot_y1) / self.dt
        Ub = (nxt.mdot_q - now.mdot_q) / self.dt
        # eq (55) on the deviation from the plan (inert when the plan is followed exactly)
        U1 += pd_acceleration(s.r_y1 - now.r_y1, s.rdot_y1 - now.rdot_y1, g.p1, g.d1)
        Ub += pd_acceleration(s.m_q - now.m_q, s.mdot_q - now.mdot_q, g.p4, g.d4)
        U3 = pd_acceleration(s.r_y3 - self.params.r_y3, s.rdot_y3, g.p3, g.d3)
        return U1, U3, Ub
