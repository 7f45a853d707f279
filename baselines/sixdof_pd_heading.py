"""``pd-heading``: the glide baselines' longitudinal laws plus an LQR heading controller.

Longitudinal part (imported, not copied): the ballast r_y1 / balloonet m_q law of the glide
env's baselines, section 3.1's planned transitions (:class:`baselines.glide_planned.
PlannedTransitionPolicy`, default) or eq (55)'s PD toward the segment equilibria
(:class:`baselines.glide_pd.PDPolicy`), run on the equivalent longitudinal schedule; in the
6-DOF transformed model r_y1'' = U_y1 and m_q'' = U_b exactly as in the planar one (eq 30 vs
38). The elevator stays at 0 and there is no thrust: the glide is flown on the internal masses.

Lateral part, designed from the linearized lateral dynamics. At each segment's trim (the
Table-2 equilibrium, symmetric, so the lateral and longitudinal perturbations decouple to
first order) :func:`lateral_linearization` differentiates the 6-DOF transformed model
(eq 30) numerically in x_lat = (v, p, r, phi, psi, r_y2, r_y2') with inputs
u_lat = (delta_r, U_y2) (rudder per surface [rad], lateral ballast acceleration [m/s^2]);
phi' and psi' come from the RPY kinematics phi' = p + (q sin phi + r cos phi) tan theta,
psi' = (q sin phi + r cos phi) / cos theta. The pair is discretized with the env's
zero-order hold (dt) and a discrete LQR (Bryson weights: 1/scale^2 of
:data:`LATERAL_SCALES` and :data:`INPUT_SCALES`) gives u_lat = -K (x_lat - x_ref). The
reference heading is the path's planned heading (section 3.1's profile over t_z, see
:meth:`airship_gym.airship.path_3d.Path3D.planned_heading`) corrected by line-of-sight
guidance toward the path, psi_ref = psi_plan - atan(e_lat / lookahead) (e_lat > 0: starboard
of the path), with r_ref = psi_plan'. Open loop at Table 2's trims (Table 1, placeholder control
derivatives) the lateral modes are a lightly damped roll pendulum (~0.6 rad/s; real part
-0.054 ... +0.005 1/s, slightly unstable at xi = 30 deg), a damped roll-yaw pair
(~0.35 rad/s) and three integrators (psi, r_y2, r_y2'); the discrete closed loop is checked
per segment (:attr:`PDHeadingPolicy.closed_loop_eigenvalues`, spectral radius ~0.96 at
dt = 0.25 s).
"""

from __future__ import annotations

import math
from dataclasses import dataclass
from typing import Any

import numpy as np
import scipy.linalg

from airship_gym.airship import sixdof as sd
from airship_gym.airship.equilibrium import GlideEquilibrium
from airship_gym.airship.parameters import AirshipParameters
from airship_gym.airship.path_3d import Path3D, wrap_angle
from airship_gym.envs.airship_6dof import (
    ANGLE_SCALE,
    BALLAST_RATE_SCALE,
    BALLOONET_RATE_SCALE,
    OBS_DIM,
    PATH_SCALE,
    RATE_SCALE,
    Airship6DOFEnv,
)
from airship_gym.envs.airship_common import action_from_control
from airship_gym.policy import AnalyticPolicy
from baselines.glide_pd import GlideDeclaration, InternalState, PDPolicy
from baselines.glide_planned import PlannedTransitionPolicy

LATERAL_STATES = ("v", "p", "r", "phi", "psi", "r_y2", "rdot_y2")
LATERAL_INPUTS = ("delta_r", "U_y2")
LATERAL_SCALES = np.array([0.1, 0.02, 0.02, math.radians(5.0), math.radians(3.0), 0.3, 0.1])
"""Bryson scales of x_lat [m/s, rad/s, rad/s, rad, rad, m, m/s] (LQR state weights 1/s^2)."""
INPUT_SCALES = np.array([math.radians(10.0), 0.05])
"""Bryson scales of u_lat [rad, m/s^2] (LQR input weights 1/s^2)."""
LONGITUDINAL = {"planned-transition": PlannedTransitionPolicy, "pd": PDPolicy}


def _lateral_state(eq: GlideEquilibrium, params: AirshipParameters, x_lat: np.ndarray
                   ) -> np.ndarray:
    """Transformed 6-DOF states (N, 26) at trim ``eq`` perturbed by rows of ``x_lat``."""
    v, p, r, phi, psi, ry2, rd2 = (x_lat[:, i] for i in range(7))
    n = len(x_lat)
    one, z = np.ones(n), np.zeros(n)
    x = sd.make_state(
        params, rpy=np.column_stack([phi, eq.theta * one, psi]),
        V=np.column_stack([eq.u * one, v, eq.w * one]), Omega=np.column_stack([p, z, r]),
        r_y=np.column_stack([eq.r_y1 * one, ry2, eq.r_y3 * one]),
        rdot_y=np.column_stack([z, rd2, z]), m_q=eq.m_q * one,
    )
    return sd.to_transformed_state(x, params)


def lateral_linearization(
    eq: GlideEquilibrium, params: AirshipParameters, relative_step: float = 1e-4
) -> tuple[np.ndarray, np.ndarray]:
    """``(A, B)`` of the lateral dynamics (:data:`LATERAL_STATES`, :data:`LATERAL_INPUTS`)
    at trim ``eq`` by central differences of eq (30) (module doc); one batched rhs call."""
    steps = relative_step * np.concatenate([LATERAL_SCALES, INPUT_SCALES])
    nx, nu = len(LATERAL_STATES), len(LATERAL_INPUTS)
    dz = np.diag(steps)
    zz = np.concatenate([dz, -dz])  # (2(nx+nu), nx+nu)
    states = _lateral_state(eq, params, zz[:, :nx])
    inputs = np.zeros((len(zz), len(sd.TRANSFORMED_INPUT_NAMES)))
    inputs[:, 2] = 2.0 * zz[:, nx]  # u_dra = 2 delta_r (env action table)
    inputs[:, 8] = zz[:, nx + 1]  # U_y2
    d = sd.transformed_sixdof_rhs(states, inputs, params)
    phi, theta, _ = sd.attitude_rpy(states)
    q, r = states[:, 16], states[:, 17]
    turn = q * np.sin(phi) + r * np.cos(phi)
    rates = np.column_stack([
        d[:, 13], d[:, 15], d[:, 17],
        states[:, 15] + turn * np.tan(theta),  # RPY kinematics: phi'
        turn / np.cos(theta),  # psi'
        d[:, 19], d[:, 22],
    ])
    n = nx + nu
    J = (rates[:n] - rates[n:]).T / (2.0 * steps)
    return J[:, :nx], J[:, nx:]


def discrete_lqr(A: np.ndarray, B: np.ndarray, dt: float, Q: np.ndarray, R: np.ndarray
                 ) -> tuple[np.ndarray, np.ndarray, np.ndarray]:
    """``(K, Ad, Bd)``: zero-order-hold discretization of (A, B) over ``dt`` and the
    discrete LQR gain of u = -K x for the weights Q, R."""
    n, m = B.shape
    M = scipy.linalg.expm(np.block([[A, B], [np.zeros((m, n + m))]]) * dt)
    Ad, Bd = M[:n, :n], M[:n, n:]
    P = scipy.linalg.solve_discrete_are(Ad, Bd, Q, R)
    K = np.linalg.solve(R + Bd.T @ P @ Bd, Bd.T @ P @ Ad)
    return K, Ad, Bd


@dataclass(frozen=True)
class SixDOFDeclaration:
    """What the heading controller may know of its env: the declared configuration only
    (path, parameters, action layout and bounds, observation scales)."""

    path: Path3D
    params: AirshipParameters
    dt: float
    airspeed: float
    ballast_axes: int
    thrust: bool
    control_bounds: tuple[float, ...]
    ballast_travel: float
    ballast_lateral_travel: float
    ballast_vertical_travel: float
    balloonet_mass_range: tuple[float, float]

    @classmethod
    def from_env(cls, env: Airship6DOFEnv) -> SixDOFDeclaration:
        return cls(
            path=env.schedule, params=env.params, dt=env.dt, airspeed=env.airspeed,
            ballast_axes=env.ballast_axes, thrust=env.thrust,
            control_bounds=tuple(env.action_scales), ballast_travel=env.ballast_travel,
            ballast_lateral_travel=env.ballast_lateral_travel,
            ballast_vertical_travel=env.ballast_vertical_travel,
            balloonet_mass_range=tuple(env.balloonet_mass_range),
        )

    def longitudinal(self) -> GlideDeclaration:
        """The equivalent glide env's declaration: same schedule, internal masses and bounds
        (acceleration mode; the longitudinal laws only use the schedule and the masses)."""
        return GlideDeclaration(
            schedule=self.path.glide, params=self.params, dt=self.dt,
            action_mode="acceleration",
            control_bounds=(self.control_bounds[0], self.control_bounds[self.ballast_axes]),
            airspeed=self.airspeed, ballast_travel=self.ballast_travel,
            ballast_vertical_travel=self.ballast_vertical_travel,
            balloonet_mass_range=self.balloonet_mass_range,
        )


class PDHeadingPolicy(AnalyticPolicy):
    """Glide baseline (longitudinal) + LQR heading controller (lateral) for Airship6DOF-v0.

    Options: ``longitudinal`` -- ``"planned-transition"`` (default) or ``"pd"``;
    ``longitudinal_gain`` -- the glide baseline's gain (``tracking_gain`` / ``gain``, default
    ``"paper-1"``); ``lookahead`` [m] -- line-of-sight distance (default 40; ``None``: hold
    the planned heading only). Time is the policy's step count times ``dt``
    (:class:`~airship_gym.policy.AnalyticPolicy`'s clock).
    """

    obs_shape = (OBS_DIM,)

    def __init__(
        self, env: Airship6DOFEnv | SixDOFDeclaration, longitudinal: str = "planned-transition",
        longitudinal_gain: Any = "paper-1", lookahead: float | None = 40.0,
    ) -> None:
        if longitudinal not in LONGITUDINAL:
            raise ValueError(
                f"longitudinal must be one of {sorted(LONGITUDINAL)}, got {longitudinal!r}"
            )
        if lookahead is not None and not (math.isfinite(lookahead) and lookahead > 0):
            raise ValueError(f"lookahead must be a number > 0 or None, got {lookahead!r}")
        if not isinstance(env, SixDOFDeclaration):
            env = SixDOFDeclaration.from_env(env)
        self.declared = env
        self.lookahead = lookahead
        self.path = env.path
        gain_kw = "tracking_gain" if longitudinal == "planned-transition" else "gain"
        self.longitudinal = LONGITUDINAL[longitudinal](
            env.longitudinal(), **{gain_kw: longitudinal_gain}
        )
        Q = np.diag(1.0 / LATERAL_SCALES**2)
        R = np.diag(1.0 / INPUT_SCALES**2)
        self.gains, self.closed_loop_eigenvalues = [], []
        for seg in self.path.segments:
            A, B = lateral_linearization(seg.equilibrium, env.params)
            K, Ad, Bd = discrete_lqr(A, B, env.dt, Q, R)
            self.gains.append(K)
            self.closed_loop_eigenvalues.append(np.linalg.eigvals(Ad - Bd @ K))
        self._m_mid = 0.5 * sum(env.balloonet_mass_range)
        self._m_half = 0.5 * (env.balloonet_mass_range[1] - env.balloonet_mass_range[0])

    @classmethod
    def from_env(cls, env: Any, **options: Any) -> PDHeadingPolicy:
        base = getattr(env, "unwrapped", env)
        if not isinstance(base, Airship6DOFEnv):
            raise ValueError(f"env must be an Airship6DOF env, got {type(base).__name__}")
        return cls(SixDOFDeclaration.from_env(base), **options)

    def internal_state(self, obs: np.ndarray) -> InternalState:
        """The glide baselines' internal-mass state from the observation (inverse scaling)."""
        env = self.declared
        return InternalState(
            r_y1=obs[12] * env.ballast_travel, rdot_y1=obs[15] * BALLAST_RATE_SCALE,
            r_y3=obs[14] * env.ballast_vertical_travel + env.params.r_y3,
            rdot_y3=obs[17] * BALLAST_RATE_SCALE,
            m_q=obs[18] * self._m_half + self._m_mid, mdot_q=obs[19] * BALLOONET_RATE_SCALE,
            r_y1_error=obs[26] * env.ballast_travel, m_q_error=obs[27] * self._m_half,
        )

    def lateral_error(self, obs: np.ndarray, t: float) -> np.ndarray:
        """x_lat - x_ref (module doc) from the observation at time ``t``."""
        env = self.declared
        idx = self.path.segment_index(t)
        psi_plan, rate_plan, _ = self.path.planned_heading(t)
        # obs[2] = psi - psi_e; psi - psi_ref = (psi - psi_e) + (psi_e - psi_plan) + LOS
        e_psi = obs[2] * ANGLE_SCALE + wrap_angle(self.path.headings[idx] - psi_plan)
        if self.lookahead is not None:
            e_psi += math.atan(obs[28] * PATH_SCALE / self.lookahead)
        return np.array([
            obs[4] * env.airspeed, obs[6] * RATE_SCALE, obs[8] * RATE_SCALE - rate_plan,
            obs[0] * ANGLE_SCALE, wrap_angle(e_psi), obs[13] * env.ballast_lateral_travel,
            obs[16] * BALLAST_RATE_SCALE,
        ])

    def act(self, observation: np.ndarray, state: Any, step: int) -> tuple[np.ndarray, Any]:
        env = self.declared
        t = step * env.dt
        U1, U3, Ub = self.longitudinal.acceleration(
            observation, self.internal_state(observation), step
        )
        K = self.gains[self.path.segment_index(t)]
        delta_r, U2 = -K @ self.lateral_error(observation, t)
        ballast = [U1, U2, U3][: env.ballast_axes]
        control = [*ballast, Ub, 0.0, delta_r] + ([0.0] if env.thrust else [])
        return action_from_control(np.array(control), env.control_bounds), state
