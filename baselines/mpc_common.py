"""What the model-predictive baselines share: CasADi, the shooting problem, the solve log.

* :func:`casadi` -- the lazily imported CasADi module (the ``mpc`` extra), a clear error
  naming the extra when it is missing: importing :mod:`baselines` never needs it.
* :func:`casadi_math` -- the :class:`~airship_gym.airship.aerodynamics.MathOps` record of
  CasADi's element functions, so the airship's equations (written once over ``ops``) evaluate
  on symbols.
* :class:`ShootingProblem` -- a direct multiple-shooting transcription: nodes ``X_0..X_N``
  and piecewise-constant inputs ``U_0..U_{N-1}`` as decision variables, the prediction step
  ``X_{k+1} = F(X_k, U_k, p_k)`` as equality constraints, box bounds on inputs and states
  (``X_0`` fixed to the measured state), solved by ``nlpsol`` (IPOPT or ``sqpmethod``) or,
  for a linear model and a quadratic cost, by ``qpsol``; warm-started from the previous
  solution shifted by one control period (:func:`shifted_guess`).
* :class:`SolveLog` -- per episode: the solver's status counts, iterations and wall times,
  summarized by :meth:`SolveLog.diagnostics` into the evaluator's per-episode record
  (:func:`airship_gym.evaluation.run_episode` reads ``policy.episode_diagnostics``). When
  ``sqpmethod`` fails, IPOPT re-solves the step from the cold guess (counted as a fallback,
  both solves' time the step's); a solve that still does not succeed is counted, the input
  the solver returned is applied as it is and the episode counts as failed.
"""

from __future__ import annotations

import math
import time
from collections import Counter
from collections.abc import Callable, Mapping
from dataclasses import dataclass, field, replace
from typing import Any

import numpy as np

from airship_gym.airship.aerodynamics import MathOps
from airship_gym.validation import (
    check_bool,
    check_choice,
    check_finite,
    check_int,
    check_mapping,
    check_positive,
    check_sequence,
    is_real,
)

SOLVERS = ("ipopt", "sqpmethod")
"""Nonlinear MPC solvers: IPOPT (interior point, in CasADi's wheel) or CasADi's SQP with the
``qrqp`` active-set QP solver."""
QP_SOLVERS = ("qrqp", "osqp")
"""QP solvers of the linear MPCs (``osqp`` only if CasADi's plugin loads)."""


def casadi() -> Any:
    """The ``casadi`` module; ``ImportError`` naming the ``mpc`` extra if it is missing."""
    try:
        import casadi as ca
    except ImportError as exc:  # pragma: no cover - depends on the install
        raise ImportError(
            "the MPC baselines need CasADi: pip install 'airship-gym[mpc]' (or casadi>=3.6)"
        ) from exc
    return ca


def casadi_math() -> MathOps:
    """:class:`MathOps` on CasADi symbols (``direction`` assumes a non-zero airspeed, which
    the glide envelope guarantees)."""
    ca = casadi()

    def hypot(x: Any, y: Any) -> Any:
        return ca.sqrt(x * x + y * y)  # the airspeed rule of every path (hypot_float)

    def direction(u: Any, w: Any, V: Any) -> tuple[Any, Any]:
        return u / V, w / V

    return MathOps(ca.sin, ca.cos, hypot, ca.atan2, ca.fabs, direction, ca.sqrt)


# ------------------------------------------------------------------------- validation
MAX_HORIZON_NODES = 100
"""Prediction intervals ``horizon / prediction_step`` of an MPC (the transcription's size;
the defaults are 50 (PVTOL) and 30 (glide)). Measured on the shared 2-core machine, a PVTOL
``mpc`` whose first solve fails (an infeasible start) with 100 iterations: 13 min at 250
intervals (1.3-7.8 s per SQP iteration, by load), several s per iteration at 500-1000; a
glide ``mpc`` at 500 intervals builds in 42 s and holds 1.6 GB."""
MAX_SOLVER_ITERATIONS = 100
"""``max_iterations`` of an MPC's solver (the glide and IPOPT default)."""


def check_horizon(horizon: float, prediction_step: float, control_period: float) -> int:
    """Number of prediction intervals of ``horizon`` [s]; ``ValueError`` unless
    ``control_period <= prediction_step <= horizon`` (the first predicted input is the one
    applied for a control period) and the intervals are at most :data:`MAX_HORIZON_NODES`."""
    horizon = check_positive("horizon", horizon)
    prediction_step = check_positive("prediction_step", prediction_step)
    if horizon < control_period:
        raise ValueError(f"horizon={horizon} s is shorter than one control period "
                         f"({control_period} s): the MPC would predict no applied input")
    if not control_period - 1e-12 <= prediction_step <= horizon + 1e-12:
        raise ValueError(f"prediction_step must be in [control period {control_period}, "
                         f"horizon {horizon}] s, got {prediction_step}")
    intervals = max(1, round(horizon / prediction_step))
    if intervals > MAX_HORIZON_NODES:
        raise ValueError(f"horizon / prediction_step must be at most {MAX_HORIZON_NODES} "
                         f"prediction intervals, got {horizon} / {prediction_step} = "
                         f"{intervals}: shorten the horizon or lengthen the step")
    return intervals


def check_max_iterations(value: Any) -> int:
    """``max_iterations`` as an int in [1, :data:`MAX_SOLVER_ITERATIONS`]."""
    return check_int("max_iterations", value, 1, MAX_SOLVER_ITERATIONS)


def check_solver(solver: str, qp: bool) -> str:
    """``solver`` if it is one of :data:`QP_SOLVERS` (``qp``) or :data:`SOLVERS`."""
    return check_choice("solver", solver, QP_SOLVERS if qp else SOLVERS)


def solver_options(solver: str, max_iterations: int, fallback: bool, codegen: bool,
                   qp: bool) -> dict[str, Any]:
    """The checked solver keywords of a :class:`ShootingProblem` (``fallback`` and
    ``codegen`` for the nonlinear solvers only)."""
    options: dict[str, Any] = {"solver": check_solver(solver, qp),
                               "max_iterations": check_max_iterations(max_iterations)}
    fallback, codegen = check_bool("fallback", fallback), check_bool("codegen", codegen)
    if not qp:
        options.update(fallback=fallback, codegen=codegen)
    elif codegen:
        raise ValueError("codegen: the QP solvers take no code generation (nonlinear MPC only)")
    return options


def check_weights(values: Any, known: Mapping[str, Any]) -> dict[str, Any]:
    """``known`` (the defaults) updated by the dict ``values`` (None: the defaults);
    ``ValueError`` for a key not in ``known``."""
    if values is None:
        return dict(known)
    check_mapping("weights", values)
    unknown = sorted(str(k) for k in values if k not in known)
    if unknown:
        raise ValueError(f"unknown weights {unknown}; known: {sorted(known)}")
    return {**known, **values}


def positive_weights(name: str, values: Any, size: int, allow_zero: bool = True) -> np.ndarray:
    """A diagonal weight of ``size`` entries, each finite and >= 0 (> 0 unless
    ``allow_zero``): one number (every entry) or exactly ``size`` numbers; ``ValueError``
    otherwise (the cost would not be positive (semi)definite and the MPC could not be
    served)."""
    if is_real(values):
        w = np.full(size, check_finite(name, values))
    else:
        items = check_sequence(name, values)
        if len(items) != size:
            raise ValueError(f"{name} must be one number or {size} numbers (a diagonal "
                             f"weight), got {len(items)}: {values!r}")
        w = np.array([check_finite(f"{name}[{i}]", v) for i, v in enumerate(items)])
    if np.any(w < 0) or (not allow_zero and np.any(w == 0)):
        need = ">= 0" if allow_zero else "> 0"
        raise ValueError(f"{name} must be finite and {need} (a positive "
                         f"{'semi' if allow_zero else ''}definite diagonal weight), got "
                         f"{w.tolist()}")
    return w


def positive_definite(name: str, matrix: np.ndarray) -> np.ndarray:
    """A symmetric positive-definite weight matrix, ``ValueError`` otherwise."""
    m = np.atleast_2d(np.asarray(matrix, dtype=float))
    if m.shape[0] != m.shape[1] or not np.allclose(m, m.T) or not np.all(np.isfinite(m)):
        raise ValueError(f"{name} must be a finite symmetric matrix, got {m.tolist()}")
    if np.linalg.eigvalsh(m).min() <= 0.0:
        raise ValueError(f"{name} must be positive definite, eigenvalues "
                         f"{np.linalg.eigvalsh(m).tolist()}")
    return m


# -------------------------------------------------------------------------- solve log
@dataclass
class SolveLog:
    """One episode's solves: wall time [s], iterations and status of each."""

    times: list[float] = field(default_factory=list)
    iterations: list[int] = field(default_factory=list)
    statuses: Counter = field(default_factory=Counter)
    failures: int = 0
    first_failure_step: int | None = None
    fallbacks: int = 0
    """Solves the primary solver failed and IPOPT re-solved (their time and iterations are
    the step's: both solves')."""

    def add(self, seconds: float, iterations: int, status: str, success: bool,
            step: int) -> None:
        self.times.append(seconds)
        self.iterations.append(iterations)
        self.statuses[status] += 1
        if not success:
            self.failures += 1
            if self.first_failure_step is None:
                self.first_failure_step = step

    def diagnostics(self) -> dict[str, Any]:
        """Flat per-episode entries: solves, failures (``policy_failed``: the evaluator counts
        the episode as failed), wall-time median,
        99th percentile and max [ms], mean iterations, the status counts as one string."""
        t = np.asarray(self.times) * 1e3
        have = t.size > 0
        return {
            "solves": len(self.times),
            "solver_failures": self.failures,
            "fallback_solves": self.fallbacks,
            "policy_failed": self.failures > 0,
            "first_failed_solve": -1 if self.first_failure_step is None
            else self.first_failure_step,
            "solve_ms_median": float(np.median(t)) if have else math.nan,
            "solve_ms_p99": float(np.percentile(t, 99)) if have else math.nan,
            "solve_ms_max": float(t.max()) if have else math.nan,
            "solver_iterations_mean": float(np.mean(self.iterations)) if have else math.nan,
            "solver_status": ";".join(f"{k}:{v}" for k, v in sorted(self.statuses.items())),
        }


@dataclass
class MPCState:
    """The controller state an MPC carries between steps: the last solution (the warm
    start) and the episode's :class:`SolveLog`."""

    guess: tuple[np.ndarray, np.ndarray] | None = None
    multipliers: tuple[np.ndarray, np.ndarray] | None = None
    applied: np.ndarray | None = None
    """The input applied at the last step (the first ``du`` of the cost is taken from it)."""
    log: SolveLog = field(default_factory=SolveLog)
    warm_started: int = 0
    """Solves that started from the shifted previous solution."""


CODEGEN_OPTIONS = {"jit": True, "compiler": "shell",
                   "jit_options": {"flags": ["-O1"], "verbose": False}}
"""CasADi's code generation of the problem's functions (the cost, constraints, their
derivatives), compiled by the system C compiler at the solver's construction (``-O1``: a
fraction of ``-O2``'s compile time for these long straight-line functions)."""


def nlp_solver(name: str, problem: dict[str, Any], max_iterations: int, tolerance: float,
               warm: bool = True, codegen: bool = False) -> Any:
    """CasADi ``nlpsol`` ``name`` (one of :data:`SOLVERS`) on ``problem``, quiet, returning
    on failure (``error_on_fail`` off) so the caller logs the status; ``warm=False``: IPOPT
    with its default (cold) start, for solves without multipliers; ``codegen``: the
    problem's functions compiled to C (:data:`CODEGEN_OPTIONS`)."""
    ca = casadi()
    compiled = CODEGEN_OPTIONS if codegen else {}
    if name == "ipopt":
        start = ({"warm_start_init_point": "yes", "mu_init": 1e-3,
                  "warm_start_bound_push": 1e-9, "warm_start_mult_bound_push": 1e-9}
                 if warm else {})
        return ca.nlpsol("mpc", "ipopt", problem, {
            **compiled, "print_time": False, "error_on_fail": False,
            "ipopt": {"print_level": 0, "sb": "yes", "max_iter": max_iterations,
                      "tol": tolerance, "acceptable_tol": 1e3 * tolerance, **start,
                      "linear_solver": "mumps", "hessian_approximation": "exact"}})
    if name == "sqpmethod":
        return ca.nlpsol("mpc", "sqpmethod", problem, {
            **compiled, "print_time": False, "print_header": False, "print_iteration": False,
            "print_status": False, "error_on_fail": False, "max_iter": max_iterations,
            "tol_pr": tolerance, "tol_du": 1e2 * tolerance, "qpsol": "qrqp",
            "qpsol_options": {"print_iter": False, "print_header": False,
                              "print_info": False, "error_on_fail": False}})
    raise ValueError(f"solver must be one of {list(SOLVERS)}, got {name!r}")


# ---------------------------------------------------------------------- the transcription
@dataclass(frozen=True)
class Solution:
    """One solve: the nodes ``(N+1, n_x)``, inputs ``(N, n_u)`` and how it went."""

    states: np.ndarray
    inputs: np.ndarray
    vector: np.ndarray
    multipliers: tuple[np.ndarray, np.ndarray]
    status: str
    success: bool
    iterations: int
    seconds: float


class ShootingProblem:
    """Direct multiple shooting of ``N`` intervals over a one-step prediction model.

    ``step(x, u, p)`` is a CasADi function of the node state (n_x), the interval's input
    (n_u) and the interval's parameters (n_p, e.g. the reference there); ``stage_cost(x, u,
    du, p)`` the cost of a node after its interval's input, ``du`` the change from the
    previous interval's input (the applied one for ``k = 0``); ``terminal_cost(x, p)``.
    Decision vector ``[X_0..X_N, U_0..U_{N-1}]``; ``X_0`` is bounded to the measured state.
    ``qp=True`` (linear ``step``, quadratic costs) solves with ``qpsol``; ``fallback``
    (``sqpmethod`` only): a failed solve is re-solved by IPOPT (:meth:`fallback_solver`).
    """

    def __init__(
        self,
        step: Callable[[Any, Any, Any], Any],
        stage_cost: Callable[[Any, Any, Any, Any], Any],
        terminal_cost: Callable[[Any, Any], Any],
        n_x: int, n_u: int, n_p: int, intervals: int,
        input_bounds: tuple[np.ndarray, np.ndarray],
        state_bounds: tuple[np.ndarray, np.ndarray],
        solver: str = "ipopt", qp: bool = False, max_iterations: int = 100,
        tolerance: float = 1e-8, fallback: bool = True, codegen: bool = False,
    ) -> None:
        ca = casadi()
        self.n_x, self.n_u, self.n_p, self.N = n_x, n_u, n_p, intervals
        N = intervals
        X = ca.SX.sym("X", n_x, N + 1)
        U = ca.SX.sym("U", n_u, N)
        P = ca.SX.sym("P", n_p, N + 1)
        u_applied = ca.SX.sym("u_prev", n_u)
        cost, gaps = 0, []
        for k in range(N):
            du = U[:, k] - (u_applied if k == 0 else U[:, k - 1])
            gaps.append(X[:, k + 1] - step(X[:, k], U[:, k], P[:, k]))
            cost += stage_cost(X[:, k + 1], U[:, k], du, P[:, k + 1])
        cost += terminal_cost(X[:, N], P[:, N])
        w = ca.vertcat(ca.vec(X), ca.vec(U))
        p = ca.vertcat(ca.vec(P), u_applied)
        problem = {"x": w, "f": cost, "g": ca.vertcat(*gaps), "p": p}
        self.solver_name = solver
        self.uses_multipliers = not qp  # the QP solvers start from the primal guess only
        if qp:
            if solver not in QP_SOLVERS:
                raise ValueError(f"qp solver must be one of {list(QP_SOLVERS)}, got {solver!r}")
            opts = {"error_on_fail": False}
            if solver == "qrqp":
                opts.update({"print_iter": False, "print_header": False, "print_info": False})
            else:
                opts.update({"verbose": False, "osqp": {"verbose": False, "eps_abs": 1e-9,
                                                          "eps_rel": 1e-9, "polish": True}})
            self.solver = ca.qpsol("mpc", solver, problem, opts)
        else:
            self.solver = nlp_solver(solver, problem, max_iterations, tolerance,
                                     codegen=codegen)
        self._fallback_setup = (None if qp or solver == "ipopt" or not fallback
                                else (problem, max(max_iterations, 100), tolerance))
        self._fallback: Any = None
        lo_u, hi_u = (np.asarray(b, dtype=float) for b in input_bounds)
        lo_x, hi_x = (np.asarray(b, dtype=float) for b in state_bounds)
        self.input_bounds = (lo_u, hi_u)
        self._lbw = np.concatenate([np.tile(lo_x, N + 1), np.tile(lo_u, N)])
        self._ubw = np.concatenate([np.tile(hi_x, N + 1), np.tile(hi_u, N)])
        self._n_g = N * n_x

    def split(self, w: np.ndarray) -> tuple[np.ndarray, np.ndarray]:
        """Decision vector -> nodes ``(N+1, n_x)``, inputs ``(N, n_u)``."""
        n = (self.N + 1) * self.n_x
        return (w[:n].reshape(self.N + 1, self.n_x), w[n:].reshape(self.N, self.n_u))

    def join(self, states: np.ndarray, inputs: np.ndarray) -> np.ndarray:
        return np.concatenate([np.ravel(states), np.ravel(inputs)])

    @property
    def has_fallback(self) -> bool:
        """True when a failed solve is retried by IPOPT (the primary is ``sqpmethod``)."""
        return self._fallback_setup is not None

    def fallback_solver(self) -> Any:
        """IPOPT on the same transcription, built at the first failed solve (0.5-8 s)."""
        if self._fallback is None:
            if self._fallback_setup is None:
                raise RuntimeError(f"no fallback for solver {self.solver_name!r}")
            self._fallback = nlp_solver("ipopt", *self._fallback_setup, warm=False)
        return self._fallback

    def solve(self, x0: np.ndarray, parameters: np.ndarray, u_applied: np.ndarray,
              guess: np.ndarray, multipliers: tuple[np.ndarray, np.ndarray] | None = None,
              fallback: bool = False) -> Solution:
        """Solve from the measured ``x0`` with the node parameters ``(N+1, n_p)``
        (``fallback``: by :meth:`fallback_solver`)."""
        lbw, ubw = self._lbw.copy(), self._ubw.copy()
        lbw[:self.n_x] = ubw[:self.n_x] = x0
        p = np.concatenate([np.ravel(np.asarray(parameters, dtype=float)),  # node-major
                            np.asarray(u_applied, dtype=float)])
        args: dict[str, Any] = {"x0": guess, "p": p, "lbx": lbw, "ubx": ubw,
                                "lbg": 0.0, "ubg": 0.0}
        if multipliers is not None:
            args["lam_x0"], args["lam_g0"] = multipliers
        start = time.perf_counter()  # a fallback's first use builds it: that time counts
        solver = self.fallback_solver() if fallback else self.solver
        out = solver(**args)
        seconds = time.perf_counter() - start
        stats = solver.stats()
        w = np.asarray(out["x"]).ravel()
        states, inputs = self.split(w)
        status = str(stats.get("return_status", "unknown"))
        iterations = int(stats.get("iter_count", stats.get("iter", 0)) or 0)
        success = bool(stats.get("success", False)) and bool(np.all(np.isfinite(w)))
        return Solution(states, inputs, w,
                        (np.asarray(out["lam_x"]).ravel(), np.asarray(out["lam_g"]).ravel()),
                        status.replace(" ", "_"), success, iterations, seconds)


def shifted_guess(states: np.ndarray, inputs: np.ndarray, fraction: float
                  ) -> tuple[np.ndarray, np.ndarray]:
    """The previous solution moved ``fraction`` of a prediction interval forward in time
    (one control period / prediction step): nodes linearly interpolated, inputs taken from
    the interval the shifted instant falls in, the last ones held."""
    n = len(states) - 1
    grid = np.arange(n + 1) + fraction
    idx = np.clip(np.floor(grid).astype(int), 0, n - 1)
    frac = np.clip(grid - idx, 0.0, 1.0)[:, None]
    new_states = (1.0 - frac) * states[idx] + frac * states[idx + 1]
    new_inputs = inputs[np.clip(np.floor(np.arange(n) + fraction + 1e-9).astype(int), 0, n - 1)]
    return new_states, new_inputs


# ------------------------------------------------------------------- the receding horizon
class RecedingHorizon:
    """The step of every MPC baseline (a mixin of an :class:`~airship_gym.policy.
    AnalyticPolicy`): warm start, solve, log, the first input to apply; and the episode's
    diagnostics for the evaluator.

    Subclasses implement :meth:`build_problem` (a :class:`ShootingProblem`, built at the
    first step: building the solver takes 0.5-8 s, so constructing a policy to check its
    options stays cheap) and set ``warm_start`` and ``shift`` (a control period in
    prediction intervals)."""

    warm_start: bool = True
    shift: float = 1.0
    _problem: ShootingProblem | None = None

    def build_problem(self) -> ShootingProblem:
        raise NotImplementedError

    @property
    def problem(self) -> ShootingProblem:
        """The transcription, built once on first use."""
        if self._problem is None:
            self._problem = self.build_problem()
        return self._problem

    def initial_state(self) -> MPCState:
        return MPCState()

    def receding_step(self, state: MPCState, x0: np.ndarray, parameters: np.ndarray,
                      cold: tuple[np.ndarray, np.ndarray], step: int) -> np.ndarray:
        """Solve from ``x0`` (node parameters ``(N+1, n_p)``), warm-started from the last
        solution shifted by a control period (``cold``: the guess of the first solve);
        returns the first input within the input box (what the actuator applies). A failed
        SQP solve is re-solved by IPOPT from ``cold`` (status ``"<sqp>->ipopt_<ipopt>"``);
        a solve that still fails is logged and its input applied as it is."""
        lo, hi = self.problem.input_bounds
        if state.guess is not None and self.warm_start:
            states, inputs = shifted_guess(*state.guess, self.shift)
            multipliers = state.multipliers
            state.warm_started += 1
        else:
            states, inputs = (np.array(a, dtype=float) for a in cold)
            multipliers = None
        states[0] = x0
        inputs = np.clip(inputs, lo, hi)
        u_applied = inputs[0] if state.applied is None else state.applied
        sol = first = self.problem.solve(x0, parameters, u_applied,
                                         self.problem.join(states, inputs), multipliers)
        seconds, iterations = sol.seconds, sol.iterations
        if not sol.success and self.problem.has_fallback:
            # IPOPT from the cold guess: the failed SQP's point (and a warm start shifted from
            # it) is no start for the next solve (measured: PVTOL random-start seed 5, every
            # SQP solve of the episode failed after the first one did; IPOPT solved them all)
            states, inputs = (np.array(a, dtype=float) for a in cold)
            states[0] = x0
            sol = self.problem.solve(x0, parameters, u_applied,
                                     self.problem.join(states, np.clip(inputs, lo, hi)),
                                     fallback=True)
            seconds, iterations = seconds + sol.seconds, iterations + sol.iterations
            state.log.fallbacks += 1
            sol = replace(sol, status=f"{first.status}->ipopt_{sol.status}")
        state.log.add(seconds, iterations, sol.status, sol.success, step)
        state.guess = (sol.states, sol.inputs)
        state.multipliers = sol.multipliers if self.problem.uses_multipliers else None
        state.applied = np.clip(sol.inputs[0], lo, hi)
        return state.applied

    def episode_diagnostics(self, state: Any) -> dict[str, Any]:
        """The solver record of the episode that ended in ``state`` (the evaluator's
        per-episode entries, :meth:`SolveLog.diagnostics`)."""
        controller = getattr(state, "controller", state)
        if not isinstance(controller, MPCState):
            return {}
        return {**controller.log.diagnostics(), "warm_started_solves": controller.warm_started}
