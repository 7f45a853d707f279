"""Model-predictive glide-path following: nonlinear MPC (``mpc``) on the longitudinal model and
linear MPC (``linear-mpc``) on its eq-(51) linearization, Liu, Wu & Hu (2010).

Beyond the paper. The prediction model is the env's own: the RK4 substep of the
transformed model (eqs 35-38, :func:`airship_gym.airship.glide_rk4.rk4_substep_accel`) in
``"acceleration"`` mode, of eq (31) (:func:`~airship_gym.airship.glide_rk4.rk4_substep_force`)
in ``"force"`` mode, evaluated on CasADi symbols through
:func:`~airship_gym.jit.python_function` with :func:`~baselines.mpc_common.casadi_math`, in
the declared mean wind (gusts are not observed). The inertial position does not enter the
rates and is left out of the prediction state.

Targets: at each node the equilibrium (eqs 42-49) of the segment in force at that node's
time along the declared schedule (:meth:`GlideSchedule.segment_index`): the horizon (default
30 s in 1 s intervals, one RK4 step each (the fastest open-loop mode is ~0.5 1/s), a new
solve every control period) sees a switch
coming and moves the masses early. Cost per node (normalized errors, ``weights``):
air-relative glide angle error [deg], airspeed error [0.05 m/s], pitch rate [0.01 rad/s],
ballast and balloonet errors from the segment's trim [ballast travel, balloonet half-range],
their rates, and the inputs [their bounds]; ``terminal`` times the node terms at the end.
Constraints: the env's action bounds in its action mode (``U_y1``, ``U_b`` in acceleration
mode; ``u_y1``, ``u_y3``, ``u_b`` in force mode) as input bounds; the envelope -- pitch
``|theta| <= max_abs_theta_deg``, ballast travel ``|r_y1| <= ballast_travel`` (force mode also
``|r_y3 - r_y3e| <= ballast_vertical_travel``), balloonet mass range -- each tightened by
``margin`` (a fraction of its range) as state bounds on every node.

:class:`GlideLinearMPCPolicy` (``linear-mpc``): the same prediction step linearized at each
node's segment equilibrium (eq 51's ``A1, B1``, here by CasADi's AD of the RK4 step at the
trim in the mean wind), the tracked outputs linearized there too: a QP (``qrqp``).

Options: ``horizon`` [s], ``prediction_step`` [s], ``substeps``, ``weights`` (keys of
:data:`DEFAULT_WEIGHTS`), ``margin``, ``preview`` (default True: the horizon sees the next
segment's targets), ``warm_start``, ``solver`` (``mpc``: ``"sqpmethod"`` default or
``"ipopt"``; ``linear-mpc``: ``"qrqp"`` or ``"osqp"``), ``max_iterations``, ``fallback``
(``mpc`` with SQP: a failed solve is re-solved by IPOPT from the cold guess, counted in the
episode's ``fallback_solves``; ``False``: the failure stands), ``codegen`` (``mpc``: the
transcription's functions compiled to C, :data:`~baselines.mpc_common.CODEGEN_OPTIONS`).

Ranges, checked at construction by the package's validation rules (a number is an int, float
or numpy scalar, never a bool or a string; a bad value raises ``ValueError`` naming the
option): ``horizon`` and ``prediction_step`` > 0 with ``dt <= prediction_step <= horizon``
and at most :data:`~baselines.mpc_common.MAX_HORIZON_NODES` (100) RK4 steps
``horizon / prediction_step * substeps``; ``substeps`` an integer >= 1; ``max_iterations`` an
integer in [1, 100]; ``margin`` in [0, 0.5); ``preview``, ``warm_start`` and ``fallback`` True
or False; each weight one number >= 0 (``glide_angle`` and ``input`` > 0).

Force mode is served (its bounds, ``r_y3`` travel and target) but not tuned: with the
default 1 s prediction step the ballast force's fast vertical motion is mispredicted and a
30 s-segment test leaves the vertical travel at t = 34 s (docs/benchmarks.md); the suites use
acceleration mode.
"""

from __future__ import annotations

import math
from typing import Any

import numpy as np

from airship_gym.airship.equilibrium import glide_equilibrium_in_wind
from airship_gym.airship.glide_path import ground_velocity
from airship_gym.airship.glide_rk4 import body_wind, rk4_substep_accel, rk4_substep_force
from airship_gym.airship.longitudinal import longitudinal_constants
from airship_gym.airship.transformed import to_transformed_state
from airship_gym.envs.airship_common import action_from_control
from airship_gym.envs.airship_glide import AirshipGlideEnv
from airship_gym.jit import python_function
from airship_gym.tasks.glide import Q_SCALE, THETA_SCALE
from airship_gym.validation import check_bool, check_int, check_range
from baselines.glide_pd import GlideController, GlideDeclaration
from baselines.mpc_common import (
    MAX_HORIZON_NODES,
    RecedingHorizon,
    ShootingProblem,
    casadi,
    casadi_math,
    check_horizon,
    check_weights,
    positive_weights,
    solver_options,
)

REQUIRES = ("casadi",)
"""Optional dependencies (the ``mpc`` extra): without them the baselines are not listed."""

OUTPUTS = ("glide_angle", "airspeed", "pitch_rate", "ballast", "ballast_rate", "balloonet",
           "balloonet_rate", "ballast_vertical")
"""The tracked quantities, in the order of the output vector."""

DEFAULT_WEIGHTS: dict[str, float] = {
    "glide_angle": 1.0,  # per deg of air-relative glide-angle error
    "airspeed": 1.0,  # per 0.05 m/s
    "pitch_rate": 0.1,  # per 0.01 rad/s
    "ballast": 1.0,  # per ballast_travel of r_y1 - r_y1e
    "ballast_rate": 1.0,  # per 0.1 m/s
    "balloonet": 1.0,  # per half-range of m_q - m_qe
    "balloonet_rate": 1.0,  # per 1 kg/s (force mode: the input u_b)
    "ballast_vertical": 1.0,  # per ballast_vertical_travel of r_y3 - r_y3e (force mode)
    "input": 0.1,  # per bound of each input
    "terminal": 10.0,
}

ACCEL_STATES = 10  # theta, q, u, w, r_y1, r_y3, r_y1', r_y3', m_q, m_q' (eqs 35-38, no b)
FORCE_STATES = 9  # theta, q, u, w, r_y1, r_y3, Gamma_y1, Gamma_y3, m_q (eq 31, no b)


class GlideMPCBase(RecedingHorizon, GlideController):
    """Shared set-up of the two glide MPCs: the prediction model, bounds, cost and loop."""

    qp = False

    def __init__(
        self,
        env: AirshipGlideEnv | GlideDeclaration,
        max_abs_theta_deg: float = 60.0,
        horizon: float = 30.0,
        prediction_step: float = 1.0,
        substeps: int = 1,
        weights: dict[str, float] | None = None,
        margin: float = 0.02,
        preview: bool = True,
        warm_start: bool = True,
        solver: str = "sqpmethod",
        max_iterations: int = 100,
        fallback: bool = True,
        codegen: bool = False,
    ) -> None:
        super().__init__(env)
        d = self.declared
        self.intervals = check_horizon(horizon, prediction_step, self.dt)
        self.h = float(prediction_step)
        self.shift = self.dt / self.h
        self.warm_start = check_bool("warm_start", warm_start)
        self.preview = check_bool("preview", preview)
        self.substeps = check_int("substeps", substeps, 1, MAX_HORIZON_NODES)
        if self.intervals * self.substeps > MAX_HORIZON_NODES:
            raise ValueError(f"horizon / prediction_step * substeps must be at most "
                             f"{MAX_HORIZON_NODES} RK4 steps of the prediction, got "
                             f"{self.intervals} * {self.substeps}")
        w = check_weights(weights, DEFAULT_WEIGHTS)
        self.weights = {k: float(positive_weights(f"weights[{k!r}]", v, 1,
                                                  k not in ("glide_angle", "input"))[0])
                        for k, v in w.items()}
        margin = check_range("margin", margin, 0.0, 0.5, open_high=True)
        max_abs_theta_deg = check_range("max_abs_theta_deg", max_abs_theta_deg, 0.0, 90.0,
                                        open_low=True, open_high=True)
        self.accel = d.action_mode == "acceleration"
        self.n_x = ACCEL_STATES if self.accel else FORCE_STATES
        self.n_u = 2 if self.accel else 3
        self.consts = longitudinal_constants(self.params)
        W1, W3 = d.mean_wind
        self.inertial_wind = None if (W1 == 0.0 and W3 == 0.0) else (W1, W3, 0.0, 0.0)
        self.u_bound = np.asarray(d.control_bounds, dtype=float)
        self.output_scales = np.array([
            math.radians(1.0), 0.05, 0.01, d.ballast_travel, 0.1, d.m_half, 1.0,
            d.ballast_vertical_travel])
        self.trims = [self.segment_trim(i) for i in range(len(self.schedule.segments))]
        self.bounds = self.state_bounds(float(max_abs_theta_deg), float(margin))
        self.solver_options = solver_options(solver, max_iterations, fallback, codegen,
                                             self.qp)

    def build_problem(self) -> ShootingProblem:
        return ShootingProblem(
            self.make_step(), self.stage_cost, self.terminal_cost, self.n_x, self.n_u,
            self.n_parameters, self.intervals, (-self.u_bound, self.u_bound), self.bounds,
            qp=self.qp, **self.solver_options)

    @classmethod
    def from_env(cls, env: Any, **options: Any) -> GlideMPCBase:
        base = cls.unwrap(env)
        return cls(GlideDeclaration.from_env(base), max_abs_theta_deg=base.max_abs_theta_deg,
                   **options)

    # -------------------------------------------------------------------- the model
    def rates_step(self) -> Any:
        """``F(x, u) -> x+``: ``substeps`` RK4 steps of the env's model over the prediction
        step (the inertial position, which no rate depends on, set to 0 and dropped)."""
        ca = casadi()
        x, u = ca.SX.sym("x", self.n_x), ca.SX.sym("u", self.n_u)
        ops = casadi_math()
        substep = python_function(rk4_substep_accel if self.accel else rk4_substep_force)
        U = (u[0], 0.0, u[1]) if self.accel else (u[0], u[1], u[2])  # accel mode: U_y3 = 0
        s = (*(x[i] for i in range(self.n_x)), 0.0, 0.0)
        W = self.inertial_wind
        for _ in range(self.substeps):
            s = substep(s, U, self.consts, W, W, W, self.h / self.substeps, ops)
        return ca.Function("F", [x, u], [ca.vertcat(*s[:self.n_x])])

    def outputs(self, x: Any, u: Any) -> Any:
        """The tracked quantities :data:`OUTPUTS` of a node state and its input."""
        ca = casadi()
        ops = casadi_math()
        c, s = ca.cos(x[0]), ca.sin(x[0])
        u_w, w_w, *_ = python_function(body_wind)(c, s, x[1], self.inertial_wind)
        u_a, w_a = x[2] - u_w, x[3] - w_w  # section 2.2: V_a = V - V_w
        xi = x[0] - ca.atan2(w_a, u_a)  # Fig. 2: xi = theta - alpha
        V_a = ops.hypot(u_a, w_a)
        if self.accel:
            r_rate, m_rate = x[6], x[9]
        else:  # eq (31): r_y1' = Gamma_y1/m_y - u - r_y3 q; m_q' = u_b
            r_rate, m_rate = x[6] / self.params.m_y - x[2] - x[5] * x[1], u[2]
        return ca.vertcat(xi, V_a, x[1], x[4], r_rate, x[8], m_rate, x[5])

    def make_step(self) -> Any:
        F = self.rates_step()
        return lambda x, u, p: F(x, u)

    n_parameters = len(OUTPUTS)
    """Node parameters of the nonlinear MPC: the output targets."""

    def node_outputs(self, x: Any, u: Any, p: Any) -> Any:
        return self.outputs(x, u)

    def node_cost(self, x: Any, u: Any, p: Any) -> Any:
        y = self.node_outputs(x, u, p)
        target = p[-len(OUTPUTS):]
        wt = self.weights
        return sum(wt[name] * ((y[i] - target[i]) / self.output_scales[i]) ** 2
                   for i, name in enumerate(OUTPUTS))

    def stage_cost(self, x: Any, u: Any, du: Any, p: Any) -> Any:
        return (self.node_cost(x, u, p)
                + self.weights["input"] * sum((u[i] / self.u_bound[i]) ** 2
                                              for i in range(self.n_u)))

    def terminal_cost(self, x: Any, p: Any) -> Any:
        ca = casadi()
        return self.weights["terminal"] * self.node_cost(x, ca.DM.zeros(self.n_u), p)

    # -------------------------------------------------------------------- bounds, targets
    def state_bounds(self, max_abs_theta_deg: float, margin: float
                     ) -> tuple[np.ndarray, np.ndarray]:
        """The envelope as state bounds, each tightened by ``margin`` of its range."""
        d = self.declared
        lo, hi = np.full(self.n_x, -np.inf), np.full(self.n_x, np.inf)
        theta = math.radians(max_abs_theta_deg) * (1.0 - margin)
        lo[0], hi[0] = -theta, theta
        lo[4], hi[4] = -d.ballast_travel * (1.0 - margin), d.ballast_travel * (1.0 - margin)
        m_low, m_high = d.balloonet_mass_range
        lo[8], hi[8] = m_low + margin * (m_high - m_low), m_high - margin * (m_high - m_low)
        if not self.accel:
            travel = d.ballast_vertical_travel * (1.0 - margin)
            lo[5], hi[5] = self.params.r_y3 - travel, self.params.r_y3 + travel
        return lo, hi

    def segment_trim(self, index: int) -> np.ndarray:
        """The prediction state of segment ``index``'s trim in the mean wind (eqs 42-49; as
        the env's start state, section 4.1's air-relative design)."""
        seg = self.schedule.segments[index]
        W1, W3 = self.declared.mean_wind
        if W1 == 0.0 and W3 == 0.0:
            eq = seg.equilibrium
        else:
            v1, v3 = ground_velocity(seg.glide_angle_deg, seg.airspeed, (W1, W3))
            eq = glide_equilibrium_in_wind(
                math.degrees(math.atan2(-v3, v1)), math.hypot(v1, v3), math.hypot(W1, W3),
                math.degrees(math.atan2(W3, W1)), self.params)
        x = eq.to_state(self.params)
        if self.accel:
            return to_transformed_state(x, self.params)[:ACCEL_STATES]
        return x[:FORCE_STATES]

    def segment_targets(self, index: int) -> np.ndarray:
        """The output targets of segment ``index``: its glide angle, airspeed and trim, at
        rest."""
        seg = self.schedule.segments[index]
        return np.array([math.radians(seg.glide_angle_deg), seg.airspeed, 0.0, seg.r_y1, 0.0,
                         seg.m_q, 0.0, self.params.r_y3])

    def node_segments(self, t: float) -> list[int]:
        """The segment in force at each node (``preview=False``: the current one at every
        node, the MPC reacts to a switch instead of preparing it)."""
        now = self.schedule.segment_index(t)
        return [self.schedule.segment_index(t + k * self.h) if self.preview else now
                for k in range(self.intervals + 1)]

    def node_parameters(self, segments: list[int]) -> np.ndarray:
        return np.array([self.segment_targets(i) for i in segments])

    # -------------------------------------------------------------------- the loop
    def prediction_state(self, observation: np.ndarray) -> np.ndarray:
        """The prediction state from the observation (layout of the action mode)."""
        s = self.internal_state(observation)
        if not self.accel:
            return self._eq31_state(observation, s)[:FORCE_STATES]
        o, V = observation, self.declared.airspeed
        return np.array([o[0] * THETA_SCALE, o[1] * Q_SCALE, o[2] * V, o[3] * V, s.r_y1,
                         s.r_y3, s.rdot_y1, s.rdot_y3, s.m_q, s.mdot_q])

    def act(self, observation: np.ndarray, state: Any, step: int) -> tuple[np.ndarray, Any]:
        x0 = self.prediction_state(observation)
        segments = self.node_segments(step * self.dt)
        cold = (np.array([self.trims[i] for i in segments]), np.zeros((self.intervals,
                                                                       self.n_u)))
        if state.applied is None and not self.accel:  # the applied u_b is observed
            state.applied = np.array([0.0, 0.0, self.internal_state(observation).mdot_q])
        u = self.receding_step(state, x0, self.node_parameters(segments), cold, step)
        return action_from_control(u, self.u_bound), state


class GlideMPCPolicy(GlideMPCBase):
    """Nonlinear MPC on the env's longitudinal model (module docstring)."""


class GlideLinearMPCPolicy(GlideMPCBase):
    """Linear MPC on eq (51) at each node's segment equilibrium (module docstring): a QP."""

    qp = True

    def __init__(self, env: AirshipGlideEnv | GlideDeclaration, solver: str = "qrqp",
                 **options: Any) -> None:
        self._segment_models: list[np.ndarray] | None = None
        super().__init__(env, solver=solver, **options)

    @property
    def n_parameters(self) -> int:  # type: ignore[override]
        n, m, ny = self.n_x, self.n_u, len(OUTPUTS)
        return n + n * n + n * m + n + ny * n + ny * m + ny + ny

    def segment_models(self) -> list[np.ndarray]:
        """Per segment: ``F(x_e, 0)``, ``A``, ``B`` (eq 51 discretized by the prediction
        step), ``x_e``, the outputs' Jacobians ``C``, ``D``, their value ``y_e`` at the
        trim, and the targets, flattened column-major (the node parameters)."""
        if self._segment_models is None:
            ca = casadi()
            F = self.rates_step()
            x, u = ca.SX.sym("x", self.n_x), ca.SX.sym("u", self.n_u)
            fx, y = F(x, u), self.outputs(x, u)
            lin = ca.Function("lin", [x, u], [fx, ca.jacobian(fx, x), ca.jacobian(fx, u), y,
                                              ca.jacobian(y, x), ca.jacobian(y, u)])
            rows = []
            for i, xe in enumerate(self.trims):
                f0, A, B, ye, C, D = (np.asarray(m) for m in lin(xe, np.zeros(self.n_u)))
                rows.append(np.concatenate([f0.ravel(), A.ravel("F"), B.ravel("F"), xe,
                                            C.ravel("F"), D.ravel("F"), ye.ravel(),
                                            self.segment_targets(i)]))
            self._segment_models = rows
        return self._segment_models

    def _unpack(self, p: Any) -> tuple[Any, ...]:
        ca = casadi()
        n, m, ny = self.n_x, self.n_u, len(OUTPUTS)
        sizes = [n, n * n, n * m, n, ny * n, ny * m, ny]
        parts, at = [], 0
        for size in sizes:
            parts.append(p[at:at + size])
            at += size
        f0, A, B, xe, C, D, ye = parts
        return (f0, ca.reshape(A, n, n), ca.reshape(B, n, m), xe, ca.reshape(C, ny, n),
                ca.reshape(D, ny, m), ye)

    def make_step(self) -> Any:
        def step(x: Any, u: Any, p: Any) -> Any:
            f0, A, B, xe, *_ = self._unpack(p)
            return f0 + A @ (x - xe) + B @ u  # eq (51) about the trim (zero input)

        return step

    def node_outputs(self, x: Any, u: Any, p: Any) -> Any:
        _, _, _, xe, C, D, ye = self._unpack(p)
        return ye + C @ (x - xe) + D @ u

    def node_parameters(self, segments: list[int]) -> np.ndarray:
        models = self.segment_models()
        return np.array([models[i] for i in segments])
