"""Model-predictive PVTOL tracking: nonlinear MPC (``mpc``) and linear time-varying MPC
(``linear-mpc``) on eq (5) of Zhu & Chen (2019), with the env's input bounds and roll limit.

Beyond the paper. Both predict with the package's own model: eq (5)
(:func:`airship_gym.pvtol.dynamics.accelerations`, through
:func:`~airship_gym.jit.python_function`) in the state form of eq (11), integrated by the
package's RK4 (:func:`airship_gym.integrators.rk4_step`), evaluated on CasADi symbols -- not a
second transcription. Direct multiple shooting (:class:`~baselines.mpc_common.ShootingProblem`)
over ``horizon`` seconds in ``prediction_step`` intervals (default 2.5 s in 0.05 s: the
zero dynamics' time constant is sqrt(eps) ~ 0.7 s, so the horizon sees about three of them,
enough to roll ahead of the path); the input is piecewise constant on the prediction grid
(move blocking: one input per 0.05 s in the prediction, a new solve every control period,
0.01 s by default). The input bounds ``u1_bounds``, ``u2_bounds`` (intersected with
``action_scale``'s reach) are hard constraints, ``|phi| <= max_abs_phi - roll_margin`` a state
constraint on every node. Each solve is warm-started from the previous solution shifted by
one control period (:func:`~baselines.mpc_common.shifted_guess`).

Cost per node ``k = 1..N`` (weights ``weights``, diagonal):
``q_pos |p - p_r|^2 + q_vel |p' - p_r'|^2 + q_roll (phi - phi_r)^2
+ q_roll_rate (phi' - phi_r')^2
+ r (u - u_r)^2 + r_rate (u_k - u_{k-1})^2``, and ``terminal`` times the node terms at the
end. The reference state ``x_r`` and input ``u_r`` along the path are those of eq (5) with
the ``eps u2`` coupling neglected: ``phi_r = atan2(-y_d'', 1 + z_d'')``,
``u1_r = |(y_d'', 1 + z_d'')|``, ``u2_r = phi_r''`` (:func:`reference_trajectory`; exact up to
O(eps phi_r''), ~1e-4 of the nominal circle's u1).

:class:`LinearMPCPolicy` (``linear-mpc``) is the linear time-varying MPC: the RK4 prediction
step linearized along that reference trajectory, ``x_{k+1} = F(x_r,k, u_r,k) + A_k (x_k -
x_r,k) + B_k (u_k - u_r,k)`` (Jacobians by CasADi's AD, evaluated for the horizon before each
solve), the same cost and constraints: a QP (``qrqp``). It is the cheap option: exact where
the aircraft is near the path, wrong far from it (a roll of 0.28 rad at the paper's x(0)).

Options (both): ``horizon`` [s], ``prediction_step`` [s], ``weights`` (dict of the keys of
:data:`DEFAULT_WEIGHTS`), ``model_epsilon``, ``roll_margin`` [rad], ``warm_start``;
``mpc``: ``solver`` (``"sqpmethod"`` default: CasADi's SQP with the ``qrqp`` QP solver and
the exact Hessian, warm-started it needs 1-2 iterations and measured ~5x faster than
``"ipopt"``, the other choice; docs/benchmarks.md; a failed SQP solve is re-solved by
IPOPT from the cold guess, :mod:`baselines.mpc_common`, unless ``fallback=False``: counted
in the episode's ``fallback_solves``, the input is still the MPC's own), ``max_iterations``
(default 25
for SQP, whose cold start takes 4-6 and a failing one ~0.3 s per iteration; 100 for IPOPT),
``codegen`` (default False: the transcription's functions compiled to C by the system
compiler when the solver is built, :data:`~baselines.mpc_common.CODEGEN_OPTIONS`: 12 s of
compilation, then each solve 1.2 times faster on the benchmark machine, docs/benchmarks.md
"Realistic plants"); ``linear-mpc``:
``solver`` (``"qrqp"`` or ``"osqp"``).

Ranges, checked at construction by the package's validation rules (a number is an int, float
or numpy scalar, never a bool or a string; a bad value raises ``ValueError`` naming the
option): ``horizon`` and ``prediction_step`` > 0 with ``control period <= prediction_step <=
horizon`` and at most :data:`~baselines.mpc_common.MAX_HORIZON_NODES` (100) intervals
``horizon / prediction_step``; ``max_iterations`` an integer in [1, 100]; ``roll_margin`` in
[0, max_abs_phi); ``warm_start`` and ``fallback`` True or False; each weight one number
>= 0 or exactly as many as its quantity has entries (2 for ``position``, ``velocity``,
``input``, ``input_rate``; ``position`` and ``terminal`` > 0); ``model_epsilon`` > 0.
"""

from __future__ import annotations

import math
from typing import Any

import numpy as np

from airship_gym.integrators import rk4_step
from airship_gym.jit import python_function
from airship_gym.pvtol.dynamics import accelerations
from airship_gym.validation import check_bool, check_range
from baselines.mpc_common import (
    MPCState,
    RecedingHorizon,
    ShootingProblem,
    casadi,
    check_horizon,
    check_weights,
    positive_weights,
    solver_options,
)
from baselines.pvtol_coordinates import PVTOLBaseline

REQUIRES = ("casadi",)
"""Optional dependencies (the ``mpc`` extra): without them the baselines are not listed."""

N_X, N_U = 6, 2
REF_SIZE = N_X + N_U
"""Node parameters of the nonlinear MPC: the reference state and input there."""

DEFAULT_WEIGHTS: dict[str, Any] = {
    "position": 100.0,  # on (y - y_d, z - z_d)
    "velocity": 10.0,  # on (y' - y_d', z' - z_d')
    "roll": 20.0,  # on phi - phi_r (the unstable zero dynamics: no roll left at the end)
    "roll_rate": 2.0,  # on phi' - phi_r'
    "input": (1.0, 10.0),  # on u - u_r (u2 dear: robust to an eps mismatch, docs)
    "input_rate": (1.0, 1.0),  # on u_k - u_{k-1}
    "terminal": 10.0,  # multiplies the node terms at the last node
}


def reference_trajectory(reference: Any, times: np.ndarray) -> np.ndarray:
    """Rows ``(y_d, y_d', z_d, z_d', phi_r, phi_r', u1_r, u2_r)`` at ``times``: eq (5) along
    the reference with ``eps u2`` neglected (module docstring)."""
    rows = np.empty((len(times), REF_SIZE))
    for i, t in enumerate(times):
        r = reference.sample(float(t))
        a, da, dda = -r.y[2], -r.y[3], -r.y[4]  # thrust direction: u1 (-sin, cos) = (y'', 1+z'')
        b, db, ddb = 1.0 + r.z[2], r.z[3], r.z[4]
        d = a * a + b * b
        n = da * b - a * db
        dn, dd = dda * b - a * ddb, 2.0 * (a * da + b * db)
        rows[i] = (r.y[0], r.y[1], r.z[0], r.z[1], math.atan2(a, b), n / d,
                   math.sqrt(d), (dn * d - n * dd) / (d * d))
    return rows


def prediction_step(epsilon: float, h: float, substeps: int = 1) -> Any:
    """The CasADi function ``F(x, u) -> x+``: eq (11) with eq (5)'s accelerations over ``h``
    by the package's RK4, input held (no disturbance: it is not observed)."""
    ca = casadi()
    x, u = ca.SX.sym("x", N_X), ca.SX.sym("u", N_U)
    eq5 = python_function(accelerations)

    def rhs(_t: float, s: Any) -> Any:
        ay, az = eq5(u[0], epsilon * u[1], ca.sin(s[4]), ca.cos(s[4]), 0.0, 0.0)  # eq (5)
        return ca.vertcat(s[1], ay, s[3], az, s[5], u[1])  # eq (11)

    return ca.Function("F", [x, u], [rk4_step(rhs, 0.0, x, h, substeps)], ["x", "u"], ["x+"])


class PVTOLMPCBase(RecedingHorizon, PVTOLBaseline):
    """Shared set-up of the two PVTOL MPCs: options, bounds, cost, the solve loop."""

    qp = False

    def __init__(
        self,
        *,
        u_bounds: tuple[tuple[float, float], tuple[float, float]],
        max_abs_phi: float,
        horizon: float = 2.5,
        prediction_step: float = 0.05,
        weights: dict[str, Any] | None = None,
        roll_margin: float = 0.05,
        warm_start: bool = True,
        solver: str = "sqpmethod",
        max_iterations: int | None = None,
        fallback: bool = True,
        codegen: bool = False,
        **params: Any,
    ) -> None:
        super().__init__(**params)
        self.intervals = check_horizon(horizon, prediction_step, self.dt)
        self.h = float(prediction_step)
        w = check_weights(weights, DEFAULT_WEIGHTS)
        self.weights = {
            "position": positive_weights("weights['position']", w["position"], 2, False),
            "velocity": positive_weights("weights['velocity']", w["velocity"], 2),
            "roll": positive_weights("weights['roll']", w["roll"], 1),
            "roll_rate": positive_weights("weights['roll_rate']", w["roll_rate"], 1),
            "input": positive_weights("weights['input']", w["input"], 2),
            "input_rate": positive_weights("weights['input_rate']", w["input_rate"], 2),
            "terminal": positive_weights("weights['terminal']", w["terminal"], 1, False),
        }
        if not np.all(self.weights["input"] + self.weights["input_rate"] > 0):
            raise ValueError("weights['input'] + weights['input_rate'] must be > 0 per input "
                             "(else the cost is not positive definite in the inputs)")
        self.u_low = np.array([u_bounds[0][0], u_bounds[1][0]], dtype=float)
        self.u_high = np.array([u_bounds[0][1], u_bounds[1][1]], dtype=float)
        self.roll_limit = float(max_abs_phi) - check_range(
            "roll_margin", roll_margin, 0.0, float(max_abs_phi), open_high=True)
        self.warm_start = check_bool("warm_start", warm_start)
        self.shift = self.dt / self.h
        if max_iterations is None:  # a cold SQP start takes 4-6 (measured); IPOPT more
            max_iterations = 25 if solver == "sqpmethod" else 100
        self.solver_options = solver_options(solver, max_iterations, fallback, codegen,
                                             self.qp)

    def build_problem(self) -> ShootingProblem:
        x_low = np.full(N_X, -np.inf)
        x_high = np.full(N_X, np.inf)
        x_low[4], x_high[4] = -self.roll_limit, self.roll_limit  # the roll limit (a state
        # constraint on every node)
        return ShootingProblem(
            self.make_step(), self.stage_cost, self.terminal_cost, N_X, N_U, self.n_parameters,
            self.intervals, (self.u_low, self.u_high), (x_low, x_high), qp=self.qp,
            **self.solver_options)

    n_parameters = REF_SIZE

    def sync_actuators(self, env: Any) -> None:
        """The MPC's input box is its transcription's (built once): refuse other bounds."""
        reach = env.unwrapped.action_to_control(np.array([[-1.0, -1.0], [1.0, 1.0]]))
        if not (np.allclose(reach[0], self.u_low) and np.allclose(reach[1], self.u_high)):
            raise ValueError("the MPC baselines are built for one input box; an env with "
                             "bounds_scale_range draws new bounds each episode")

    @classmethod
    def env_parameters(cls, env: Any) -> dict[str, Any]:
        """The baselines' parameters plus the reachable input box (the bounds, within
        ``action_scale``'s reach: the inputs of actions -1 and +1) and the roll limit."""
        u = env.unwrapped
        reach = u.action_to_control(np.array([[-1.0, -1.0], [1.0, 1.0]]))
        return {**super().env_parameters(env),
                "u_bounds": ((reach[0, 0], reach[1, 0]), (reach[0, 1], reach[1, 1])),
                "max_abs_phi": u.max_abs_phi}

    # ------------------------------------------------------------------------ the model
    def make_step(self) -> Any:
        raise NotImplementedError

    def reference_part(self, p: Any) -> tuple[Any, Any]:
        """The reference state and input in a node's parameter vector (its last 8)."""
        return p[-REF_SIZE:-N_U], p[-N_U:]

    def node_cost(self, x: Any, p: Any) -> Any:
        xr, _ = self.reference_part(p)
        w = self.weights
        e = x - xr
        return (w["position"][0] * e[0] ** 2 + w["position"][1] * e[2] ** 2
                + w["velocity"][0] * e[1] ** 2 + w["velocity"][1] * e[3] ** 2
                + w["roll"][0] * e[4] ** 2 + w["roll_rate"][0] * e[5] ** 2)

    def stage_cost(self, x: Any, u: Any, du: Any, p: Any) -> Any:
        _, ur = self.reference_part(p)
        w = self.weights
        return (self.node_cost(x, p)
                + sum(w["input"][i] * (u[i] - ur[i]) ** 2 for i in range(N_U))
                + sum(w["input_rate"][i] * du[i] ** 2 for i in range(N_U)))

    def terminal_cost(self, x: Any, p: Any) -> Any:
        return self.weights["terminal"][0] * self.node_cost(x, p)

    def node_parameters(self, reference: np.ndarray) -> np.ndarray:
        """Node parameters ``(N+1, n_p)`` from the reference rows there."""
        return reference

    # ------------------------------------------------------------------------ the loop
    def state_from(self, observation: np.ndarray, step: int) -> tuple[float, np.ndarray]:
        """Time and absolute state ``(y, y', z, z', phi, phi')`` from the observation."""
        s = self.decode(observation, step)
        r = s.ref
        return s.t, np.array([s.e[0] + r.y[0], s.e[1] + r.y[1], s.e[2] + r.z[0],
                              s.e[3] + r.z[1], s.phi, s.phi_dot])

    def act(self, observation: np.ndarray, state: MPCState, k: int) -> tuple[np.ndarray, Any]:
        t, x0 = self.state_from(observation, k)
        ref = reference_trajectory(self.reference, t + self.h * np.arange(self.intervals + 1))
        cold = (ref[:, :N_X], ref[:-1, N_X:])  # the reference trajectory
        u = self.receding_step(state, x0, self.node_parameters(ref), cold, k)
        return self.action(u), state


class MPCPolicy(PVTOLMPCBase):
    """Nonlinear MPC on eq (5) (module docstring), SQP (``qrqp``) by default."""

    def make_step(self) -> Any:
        F = prediction_step(self.epsilon, self.h)
        return lambda x, u, p: F(x, u)


class LinearMPCPolicy(PVTOLMPCBase):
    """Linear time-varying MPC on eq (5) linearized along the reference trajectory (module
    docstring): a QP per step (``solver`` ``"qrqp"`` default, or ``"osqp"``)."""

    qp = True
    n_parameters = N_X + N_X * N_X + N_X * N_U + REF_SIZE  # F(x_r, u_r), A, B, reference

    def __init__(self, *, solver: str = "qrqp", **kwargs: Any) -> None:
        ca = casadi()
        super().__init__(solver=solver, **kwargs)
        F = prediction_step(self.epsilon, self.h)
        x, u = ca.SX.sym("x", N_X), ca.SX.sym("u", N_U)
        fx = F(x, u)
        lin = ca.Function("lin", [x, u], [fx, ca.jacobian(fx, x), ca.jacobian(fx, u)])
        self._linearize = lin.map(self.intervals + 1)

    def make_step(self) -> Any:
        def step(x: Any, u: Any, p: Any) -> Any:
            ca = casadi()
            f0 = p[:N_X]
            A = ca.reshape(p[N_X:N_X + N_X * N_X], N_X, N_X)
            B = ca.reshape(p[N_X + N_X * N_X:N_X + N_X * N_X + N_X * N_U], N_X, N_U)
            xr, ur = self.reference_part(p)
            return f0 + A @ (x - xr) + B @ (u - ur)

        return step

    def node_parameters(self, reference: np.ndarray) -> np.ndarray:
        """Per node: ``F(x_r, u_r)``, ``A`` and ``B`` (column-major) and the reference."""
        f0, A, B = (np.asarray(m) for m in self._linearize(reference[:, :N_X].T,
                                                           reference[:, N_X:].T))
        n = len(reference)
        A = A.reshape(N_X, n, N_X).transpose(1, 2, 0).reshape(n, -1)  # column-major per node
        B = B.reshape(N_X, n, N_U).transpose(1, 2, 0).reshape(n, -1)
        return np.hstack([f0.T, A, B, reference])
