"""Validation of configuration values: every bad value names its field and allowed range.

One set of rules for every env, vector env and command of the package:

* a real number is an ``int``/``float`` or a numpy integer/floating scalar: never a bool
  (``dt=True``) nor a string (``epsilon="0.5"``); the wrong type raises
  :class:`ArgumentTypeError` (a ``TypeError`` and a ``ValueError``), a non-finite or
  out-of-range value ``ValueError``, each naming the field and its allowed range;
* an integer field takes an ``int`` or numpy integer only: ``substeps=2.0`` is refused;
* a sequence is a list, tuple or 1-D array of real numbers, never a string
  (``u1_bounds="04"``);
* an action is an array (or sequence) of integers or floats of exactly the action space's
  shape ``(k,)`` (``(1, k)`` is refused; a bool, complex, string or object dtype raises
  ``TypeError``, a NaN/inf ``ValueError``);
* a ``reset`` seed is None or an int in [0, 2**63 - 1] (:func:`check_seed`);
  ``reset(options=...)`` refuses keys it does not know, listing the known ones;
* the work an argument can ask for is bounded: :data:`MAX_SUBSTEPS` integrator steps per
  control period, :data:`MAX_EPISODE_STEPS` control periods per episode,
  :data:`MAX_NUM_ENVS` sub-envs, :data:`MAX_ALLOCATION` bytes of buffers.
"""

from __future__ import annotations

import math
import numbers
from collections.abc import Iterable, Mapping, Sequence
from typing import Any

import numpy as np

EPISODE_OVER = "episode is over (terminated or truncated): call reset()"
"""The RuntimeError message of a step after the episode ended (every env of the package)."""

MAX_SUBSTEPS = 1000
"""Integrator substeps per control period (a step's work is bounded by it)."""
MAX_EPISODE_STEPS = 1_000_000
"""Control periods per episode (bounds the per-episode memory, e.g. a drawn gust path)."""
MAX_NUM_ENVS = 100_000
"""Sub-envs of a native vector env."""
MAX_PATH_SEGMENTS = 100
"""Segments of an airship glide path."""
MAX_ALLOCATION = 2**30
"""Bytes an env may allocate for its per-episode or per-step buffers (1 GiB)."""


class ArgumentTypeError(TypeError, ValueError):
    """A value of the wrong type (both a ``TypeError`` and a ``ValueError``, so callers
    catching configuration errors as ``ValueError`` see it too)."""


def _interval(low: float, high: float, open_low: bool, open_high: bool) -> str:
    return f"{'(' if open_low else '['}{low:g}, {high:g}{')' if open_high else ']'}"


def is_real(value: Any) -> bool:
    """True for a real number that is not a bool (int, float, numpy scalars)."""
    return isinstance(value, numbers.Real) and not isinstance(value, (bool, np.bool_))


def check_finite(name: str, value: float) -> float:
    """``value`` as float; ``ArgumentTypeError`` unless a real number (no bool, no string),
    ``ValueError`` unless finite."""
    if not is_real(value):
        raise ArgumentTypeError(f"{name} must be a finite number, got {value!r}")
    try:
        v = float(value)
    except OverflowError:
        v = math.inf
    if not math.isfinite(v):
        raise ValueError(f"{name} must be a finite number, got {value!r}")
    return v


def check_positive(name: str, value: float) -> float:
    """``value`` as float, or ``ValueError`` unless it is finite and > 0."""
    v = check_finite(name, value)
    if v <= 0.0:
        raise ValueError(f"{name} must be > 0, got {value!r}")
    return v


def check_nonnegative(name: str, value: float) -> float:
    """``value`` as float, or ``ValueError`` unless it is finite and >= 0."""
    v = check_finite(name, value)
    if v < 0.0:
        raise ValueError(f"{name} must be >= 0, got {value!r}")
    return v


def check_range(
    name: str, value: float, low: float, high: float, *, inclusive: bool = True,
    open_low: bool = False, open_high: bool = False,
) -> float:
    """``value`` as float, or ``ValueError`` unless inside ``[low, high]`` (``open_low`` /
    ``open_high`` exclude an end, ``inclusive=False`` both)."""
    v = check_finite(name, value)
    open_low, open_high = open_low or not inclusive, open_high or not inclusive
    if v < low or v > high or (open_low and v == low) or (open_high and v == high):
        raise ValueError(
            f"{name} must be in {_interval(low, high, open_low, open_high)}, got {value!r}"
        )
    return v


def check_int(name: str, value: Any, low: int, high: int) -> int:
    """``value`` as int: ``ArgumentTypeError`` unless an int or numpy integer (no bool, no
    float such as ``2.0``), ``ValueError`` unless in ``[low, high]``."""
    if isinstance(value, (bool, np.bool_)) or not isinstance(value, numbers.Integral):
        raise ArgumentTypeError(
            f"{name} must be an integer in [{low}, {high}], got {value!r}"
        )
    if not low <= int(value) <= high:
        raise ValueError(f"{name} must be an integer in [{low}, {high}], got {value!r}")
    return int(value)


MAX_SEED = 2**63 - 1
"""The largest ``reset`` seed (a vector env's sub-env ``i`` takes ``seed + i``)."""


def check_seed(name: str, seed: Any) -> int | None:
    """A ``reset`` seed: None, or an int (numpy integers too, no bool) in [0, MAX_SEED];
    else ``ArgumentTypeError`` / ``ValueError`` naming ``name`` (every env and vector env:
    gymnasium's own check raises its ``gymnasium.error.Error``)."""
    return None if seed is None else check_int(name, seed, 0, MAX_SEED)


def check_bool(name: str, value: Any) -> bool:
    """``value`` as bool, or ``ArgumentTypeError`` unless a bool (or numpy bool)."""
    if not isinstance(value, (bool, np.bool_)):
        raise ArgumentTypeError(f"{name} must be True or False, got {value!r}")
    return bool(value)


def _matches(value: Any, choice: Any) -> bool:
    """``value`` is ``choice`` by value and kind (``2.0`` and ``True`` are not ``2``)."""
    if choice is None or isinstance(choice, str):
        return value is choice or (isinstance(value, str) and value == choice)
    if isinstance(choice, numbers.Integral) and not isinstance(choice, bool):
        integral = isinstance(value, numbers.Integral)
        return integral and not isinstance(value, (bool, np.bool_)) and value == choice
    return bool(value == choice)


def check_choice(name: str, value: Any, choices: Sequence[Any]) -> Any:
    """The matching choice, or ``ValueError`` unless ``value`` is one of ``choices`` (by
    kind too: ``2.0`` or ``True`` is not the choice ``2``, ``b"x"`` not ``"x"``)."""
    for choice in choices:
        if _matches(value, choice):
            return choice
    raise ValueError(f"{name} must be one of {list(choices)}, got {value!r}")


def check_sequence(name: str, value: Any) -> list[Any]:
    """The items of a list, tuple or 1-D array; ``ArgumentTypeError`` for anything else
    (a string is not a sequence of numbers)."""
    if isinstance(value, np.ndarray) and value.ndim == 1:
        return value.tolist()
    if not isinstance(value, (list, tuple)):
        raise ArgumentTypeError(f"{name} must be a list or tuple of numbers, got {value!r}")
    return list(value)


def check_vector(
    name: str, value: Sequence[float], length: int, bound: float = math.inf
) -> tuple[float, ...]:
    """A tuple of ``length`` finite floats (each ``|v| <= bound``), or an error naming the
    field."""
    items = check_sequence(name, value)
    if len(items) != length:
        raise ValueError(f"{name} must have {length} entries, got {len(items)}")
    return tuple(_bounded(f"{name}[{i}]", v, bound) for i, v in enumerate(items))


def _bounded(name: str, value: Any, bound: float) -> float:
    if math.isinf(bound):
        return check_finite(name, value)
    return check_range(name, value, -bound, bound)


def multiple_of(name: str, value: float, unit: float, unit_name: str) -> int:
    """``round(value / unit)`` when ``value`` is a positive multiple of ``unit`` (to 1e-6 of
    ``unit``), else ``ValueError`` naming both."""
    v = check_positive(name, value)
    n = round(v / unit)
    if n < 1 or abs(n * unit - v) > 1e-6 * unit:
        raise ValueError(f"{name} must be a positive multiple of {unit_name}={unit}, got {value!r}")
    return int(n)


def check_mapping(name: str, value: Any) -> Mapping[str, Any]:
    """``value`` unchanged, or ``ArgumentTypeError`` unless a dict-like mapping."""
    if not isinstance(value, Mapping):
        raise ArgumentTypeError(f"{name} must be a dict, got {value!r}")
    return value


def check_options(options: Mapping[str, Any] | None, known: Iterable[str]) -> dict[str, Any]:
    """``reset``'s ``options`` as a dict; ``ValueError`` for a key not in ``known``."""
    if options is None:
        return {}
    check_mapping("options", options)
    known = sorted(known)
    unknown = sorted(str(k) for k in options if k not in known)
    if unknown:
        raise ValueError(f"reset options {unknown} are unknown; known options: {known}")
    return dict(options)


NUMBER_KINDS = "iuf"
"""numpy dtype kinds of an action: signed and unsigned integers, floating point (never bool,
complex, string or object)."""


def check_actions(name: str, actions: Any, shape: tuple[int, ...]) -> np.ndarray:
    """``actions`` (an array or nested sequence) as a float64 array of exactly ``shape``:
    ``ArgumentTypeError`` (a ``TypeError``) naming the dtype unless it holds integers or
    floats (:data:`NUMBER_KINDS`), ``ValueError`` unless of ``shape`` and finite. The rule of
    every env's and vector env's ``step``."""
    arr = actions if isinstance(actions, np.ndarray) else _as_array(name, actions)
    if arr.dtype.kind not in NUMBER_KINDS:
        raise ArgumentTypeError(f"{name} must hold integers or floats, got dtype {arr.dtype}")
    if arr.shape != shape:
        raise ValueError(f"{name} must have shape {shape}, got {arr.shape}")
    arr = arr.astype(np.float64, copy=False)
    if not np.isfinite(arr).all():
        raise ValueError(f"{name} must be finite, got {arr!r}")  # numpy abbreviates
    return arr


def _as_array(name: str, value: Any) -> np.ndarray:
    try:
        return np.asarray(value)
    except (TypeError, ValueError):  # ragged
        raise ValueError(f"{name} must be an array of numbers, got {value!r}") from None


def check_action(action: Any, k: int) -> tuple[float, ...]:
    """The action as ``k`` finite floats (not clipped): :func:`check_actions` of shape
    ``(k,)`` (a list of k numbers, or an array; ``(1, k)`` is refused)."""
    if type(action) is np.ndarray and action.shape == (k,) and action.dtype.kind == "f":
        vals = action.tolist()
        if not all(map(math.isfinite, vals)):
            raise ValueError(f"action must be finite, got {vals}")
        return tuple(vals)
    return tuple(check_actions("action", action, (k,)).tolist())


def check_state(
    name: str, value: Any, names: Sequence[str], bound: float
) -> tuple[float, ...]:
    """A start state: ``len(names)`` finite floats with ``|x_i| <= bound``, else an error
    naming the field, its layout and the bound."""
    try:
        return check_vector(name, value, len(names), bound)
    except ValueError as exc:
        raise type(exc)(f"{exc} (layout {', '.join(names)}; |x_i| <= {bound:g})") from None


def check_episode_steps(name: str, steps: float, limit: int = MAX_EPISODE_STEPS) -> None:
    """``ValueError`` when an episode of ``steps`` control periods exceeds ``limit``."""
    if steps > limit:
        raise ValueError(
            f"{name} asks for {steps:.4g} control periods per episode, more than the limit "
            f"{limit}: raise dt or shorten the episode"
        )


def check_state_rows(
    name: str, value: Any, names: Sequence[str], num_envs: int, bound: float
) -> np.ndarray:
    """A vector env's start states: one state for all or one per env, as a
    ``(num_envs, len(names))`` array, each checked by :func:`check_state`."""
    if isinstance(value, np.ndarray):
        rows, per_env = list(value), value.ndim == 2
    else:
        rows = check_sequence(name, value)
        per_env = bool(rows) and not is_real(rows[0])
    if per_env:
        if len(rows) != num_envs:
            raise ValueError(f"{name} holds {len(rows)} states for {num_envs} envs")
        return np.array([check_state(f"{name}[{i}]", r, names, bound)
                         for i, r in enumerate(rows)])
    return np.tile(np.array(check_state(name, value, names, bound)), (num_envs, 1))


def check_allocation(what: str, nbytes: float, limit: int = MAX_ALLOCATION) -> None:
    """``ValueError`` when the buffers ``what`` would take more than ``limit`` bytes."""
    if nbytes > limit:
        raise ValueError(
            f"{what} would allocate {nbytes / 2**30:.3g} GiB, more than the limit "
            f"{limit / 2**30:.3g} GiB: use fewer envs, substeps or steps per episode"
        )
