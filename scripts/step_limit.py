"""The floor under a vector env step: operation counts of one env's step and what its parts
cost compiled on this CPU, beside the whole compiled pass (docs/speed.md).

    python scripts/step_limit.py            # ~1 min (compiles its loops on first use)

Counts: the RK4 (and the PVTOL reward) run once in Python on a float type that counts its
arithmetic (``+ - * /``, comparisons, ``abs``) and a math module that counts the C library
calls. Times: CPU nanoseconds per env of loops over 4096 rows compiled like the env step (no
fastmath), best of 15 repeats: the C library calls alone, the bare RK4 loop (state arrays in,
state arrays out) and the vector env's compiled pass (``advance_rows``) at its state after
16 random steps.
"""

from __future__ import annotations

import math
import time
import types
from collections import Counter
from collections.abc import Callable
from typing import Any

import gymnasium as gym
import numba
import numpy as np

import airship_gym  # noqa: F401  (registers the envs)
from airship_gym.airship.aerodynamics import FLOAT_MATH, MathOps
from airship_gym.airship.glide_rk4 import rk4_substep_accel
from airship_gym.jit import borrowed, python_function
from airship_gym.metrics import pvtol_step_reward
from airship_gym.pvtol.dynamics import rk4_substeps
from airship_gym.tasks import glide

N = 4096
COUNTS: Counter[str] = Counter()


class Counted(float):
    """A float counting its arithmetic in :data:`COUNTS` (``flop``, ``compare``)."""


def _arith(name: str) -> Callable[..., Any]:
    op = getattr(float, name)

    def method(self: float, *other: Any) -> Any:
        COUNTS["flop"] += 1
        return Counted(op(self, *other))
    return method


def _compare(name: str) -> Callable[..., Any]:
    op = getattr(float, name)

    def method(self: float, other: Any) -> Any:
        COUNTS["compare"] += 1
        return op(self, other)
    return method


for _name in ("__add__", "__radd__", "__sub__", "__rsub__", "__mul__", "__rmul__",
              "__truediv__", "__rtruediv__", "__neg__", "__abs__", "__pow__"):
    setattr(Counted, _name, _arith(_name))
for _name in ("__lt__", "__le__", "__gt__", "__ge__"):
    setattr(Counted, _name, _compare(_name))


def _counting(name: str, f: Callable[..., float]) -> Callable[..., float]:
    def call(*args: Any) -> Counted:
        COUNTS[name] += 1
        return Counted(f(*(float(a) for a in args)))
    return call


COUNTING_MATH = types.SimpleNamespace(
    sin=_counting("sin", math.sin), cos=_counting("cos", math.cos),
    exp=_counting("exp", math.exp), sqrt=_counting("sqrt", math.sqrt),
    atan2=_counting("atan2", math.atan2), isfinite=math.isfinite)


def counted(func: Any, *args: Any) -> Counter[str]:
    """Operation counts of one call of ``func``'s Python source (its ``math`` and ``np``
    calls counted)."""
    source = python_function(func)
    scope = dict(source.__globals__, math=COUNTING_MATH,
                 np=types.SimpleNamespace(exp=COUNTING_MATH.exp))
    copy = types.FunctionType(source.__code__, scope)
    COUNTS.clear()
    copy(*args)
    return Counter(COUNTS)


def pvtol_counts() -> Counter[str]:
    c = Counted
    x = tuple(c(v) for v in (1.0, 0.1, -0.5, 0.2, 0.3, -0.1))
    counts = counted(rk4_substeps, x, c(1.2), c(0.1), c(0.5), c(0.0), c(0.0), 0.01, 1,
                     c(math.sin(0.3)), c(math.cos(0.3)))
    counts.update(counted(pvtol_step_reward, c(0.01), c(-0.02), (c(0.3), c(-0.2)), 0.01, 0.05))
    return counts


def glide_counts() -> Counter[str]:
    env = gym.make("airship_gym/AirshipGlide-v0").unwrapped
    env.reset(seed=0)
    x = tuple(Counted(v) for v in env._state)
    k = glide.TABLE1_CONSTANTS
    ops = MathOps(*(_counting(n, f) if callable(f) and n in ("sin", "cos", "atan2", "sqrt")
                    else f for n, f in zip(MathOps._fields, FLOAT_MATH, strict=True)))
    ops = ops._replace(hypot=lambda a, b: ops.sqrt(a * a + b * b))
    COUNTS.clear()
    python_function(rk4_substep_accel)(x, (Counted(0.1), Counted(0.0), Counted(0.01)), k,
                                       None, None, None, env.dt, ops)
    return Counter(COUNTS)


# ------------------------------------------------------------------------ compiled loops
@numba.njit(error_model="numpy")
def libm_loop(v: np.ndarray, out: np.ndarray, which: int) -> None:
    for i in range(v.shape[0]):
        a = v[i]
        if which == 0:
            out[i] = math.sin(a) + math.cos(a)
        elif which == 1:
            out[i] = math.exp(-a)
        else:
            out[i] = math.atan2(a, 1.5 - a)


@numba.njit(error_model="numpy")
def pvtol_rk4_loop(x: np.ndarray, sc: np.ndarray, u: np.ndarray, out: np.ndarray) -> None:
    x, sc, u, out = borrowed(x), borrowed(sc), borrowed(u), borrowed(out)
    for i in range(x.shape[0]):
        xn, _, _ = rk4_substeps((x[i, 0], x[i, 1], x[i, 2], x[i, 3], x[i, 4], x[i, 5]),
                                u[i, 0], u[i, 1], 0.5, 0.0, 0.0, 0.01, 1, sc[0, i], sc[1, i])
        for m in range(6):
            out[i, m] = xn[m]


@numba.njit(error_model="numpy")
def glide_rk4_loop(x: np.ndarray, u: np.ndarray, out: np.ndarray, h: float) -> None:
    x, u, out = borrowed(x), borrowed(u), borrowed(out)
    for i in range(x.shape[0]):
        s = glide.state_row(x, i, (0.0,) * 12)
        xn = glide.rk4_substep(s, (u[i, 0], 0.0, u[i, 1]), glide.TABLE1_CONSTANTS, None,
                               None, None, h)
        for m in range(12):
            out[i, m] = xn[m]


def best_ns(f: Callable[[], Any], repeats: int = 15, inner: int = 20) -> float:
    """CPU nanoseconds per row of ``f`` (one pass over :data:`N` rows), best repeat."""
    f()
    best = math.inf
    for _ in range(repeats):
        start = time.process_time()
        for _ in range(inner):
            f()
        best = min(best, (time.process_time() - start) / inner)
    return best / N * 1e9


def kernel_ns(env_id: str) -> float:
    """The vector env's compiled pass alone (inputs and outputs fixed) at its state after 16
    random steps."""
    vec = gym.make_vec(env_id, num_envs=N, vectorization_mode="vector_entry_point")
    vec.reset(seed=0)
    vec.action_space.seed(0)
    for _ in range(16):
        vec.step(vec.action_space.sample())
    captured: dict[str, Any] = {}
    kernel = vec.unwrapped._run_rows

    def capture(f: Callable[..., None], args: tuple[Any, ...]) -> None:
        captured["call"] = (f, args)
        kernel(f, args)
    vec.unwrapped._run_rows = capture
    vec.step(vec.action_space.sample())
    f, args = captured["call"]
    return best_ns(lambda: f(0, N, *args))


def main() -> None:
    rng = np.random.default_rng(0)
    v = rng.uniform(-3.0, 3.0, N)
    out = np.empty(N)
    libm = {name: best_ns(lambda w=w: libm_loop(v, out, w))
            for w, name in enumerate(("sin+cos", "exp", "atan2"))}
    x = rng.uniform(-1.0, 1.0, (N, 6))
    sc = np.array([np.sin(x[:, 4]), np.cos(x[:, 4])])
    u = rng.uniform(-1.0, 1.0, (N, 2))
    x_out = np.empty_like(x)
    env = gym.make("airship_gym/AirshipGlide-v0").unwrapped
    env.reset(seed=0)
    xg = np.tile(np.array(env._state), (N, 1))
    xg_out = np.empty_like(xg)
    ug = rng.uniform(-0.1, 0.1, (N, 2))
    rows = {
        "PVTOL": (pvtol_counts(), best_ns(lambda: pvtol_rk4_loop(x, sc, u, x_out)),
                  kernel_ns("airship_gym/PVTOLTrack-v0")),
        "glide": (glide_counts(), best_ns(lambda: glide_rk4_loop(xg, ug, xg_out, env.dt)),
                  kernel_ns("airship_gym/AirshipGlide-v0")),
    }
    print("C library, ns per call (compiled loop): "
          + ", ".join(f"{k} {t:.1f}" for k, t in libm.items()))
    for name, (counts, rk4, kernel) in rows.items():
        calls = {k: counts[k] for k in ("sin", "cos", "exp", "sqrt", "atan2") if counts[k]}
        print(f"{name}: RK4{' + reward' if name == 'PVTOL' else ''}: {counts['flop']} flops, "
              f"{counts['compare']} comparisons, calls {calls}; bare RK4 loop {rk4:.1f} ns "
              f"per env; compiled pass (advance_rows) {kernel:.1f} ns per env")


if __name__ == "__main__":
    main()
