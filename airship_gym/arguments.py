"""Argument tables: every constructor argument of an env declared once.

An :class:`Argument` carries a name, a rule (the type and allowed range), a default, a unit
and a one-line meaning. An env's :class:`ArgumentTable` is the one place they are written:

* :meth:`ArgumentTable.parse` checks the keyword arguments of a constructor (through the
  rules of :mod:`airship_gym.validation`; one interval rule for every ``(low, high)`` pair)
  and returns them checked and canonical (tuples of floats, ints, bools), defaults filled in;
* :meth:`ArgumentTable.markdown` writes the Arguments table of the env's manual (its class
  docstring, so ``help()`` shows it), ranges included;
* :meth:`ArgumentTable.signature` is the constructor's signature (``inspect``, ``help()``);
* :meth:`ArgumentTable.bad_values` lists values each rule must refuse (the tests fuzz every
  argument of every env from it).

Rules that tie two arguments together (a period that must be a multiple of ``dt``, bounds
that must contain the trim) are the env's own checks, after ``parse``.
"""

from __future__ import annotations

import inspect
import math
from collections.abc import Callable, Iterable, Mapping
from dataclasses import dataclass, field
from typing import Any

from airship_gym.validation import (
    ArgumentTypeError,
    check_bool,
    check_choice,
    check_finite,
    check_int,
    check_range,
    check_sequence,
)


def _number(x: float) -> str:
    if math.isinf(x):
        return "inf" if x > 0 else "-inf"
    if x == math.pi:
        return "pi"
    if x == math.pi / 2:
        return "pi/2"
    return f"{x:g}".replace("e+0", "e").replace("e+", "e")


def interval_text(low: float, high: float, open_low: bool = False, open_high: bool = False
                  ) -> str:
    """``[low, high]`` with ``(`` / ``)`` for an open end."""
    return (f"{'(' if open_low else '['}{_number(low)}, {_number(high)}"
            f"{')' if open_high else ']'}")


@dataclass(frozen=True)
class Real:
    """A finite real number in ``[low, high]`` (``open_low`` / ``open_high`` exclude an end)."""

    low: float = -math.inf
    high: float = math.inf
    open_low: bool = False
    open_high: bool = False
    type_name: str = "float"

    def check(self, name: str, value: Any) -> float:
        return check_range(name, value, self.low, self.high, open_low=self.open_low,
                           open_high=self.open_high)

    def range_text(self) -> str:
        return interval_text(self.low, self.high, self.open_low, self.open_high)

    def bad_values(self) -> list[Any]:
        bad: list[Any] = [True, "1", math.nan, math.inf]
        if math.isfinite(self.low):
            bad.append(self.low if self.open_low else self.low - max(1.0, abs(self.low)))
        if math.isfinite(self.high):
            bad.append(self.high if self.open_high else self.high + max(1.0, abs(self.high)))
        return bad

    def good_value(self) -> float:
        lo = self.low if math.isfinite(self.low) else min(-1.0, self.high - 1.0)
        hi = self.high if math.isfinite(self.high) else max(1.0, lo + 1.0)
        return 0.5 * (lo + hi)


@dataclass(frozen=True)
class Integer:
    """An ``int`` (or numpy integer, never a bool or a float) in ``[low, high]``."""

    low: int
    high: int
    type_name: str = "int"

    def check(self, name: str, value: Any) -> int:
        return check_int(name, value, self.low, self.high)

    def range_text(self) -> str:
        return f"{self.low}..{self.high}"

    def bad_values(self) -> list[Any]:
        return [True, float(self.low), "1", self.low - 1, self.high + 1]

    def good_value(self) -> int:
        return self.low


@dataclass(frozen=True)
class Flag:
    """``True`` or ``False`` (a bool or numpy bool)."""

    type_name: str = "bool"

    def check(self, name: str, value: Any) -> bool:
        return check_bool(name, value)

    def range_text(self) -> str:
        return "True, False"

    def bad_values(self) -> list[Any]:
        return [1, "True", None]

    def good_value(self) -> bool:
        return False


@dataclass(frozen=True)
class Choice:
    """One of ``choices`` (by value and kind)."""

    choices: tuple[Any, ...]
    type_name: str = "str"

    def check(self, name: str, value: Any) -> Any:
        return check_choice(name, value, self.choices)

    def range_text(self) -> str:
        return ", ".join(f'"{c}"' if isinstance(c, str) else repr(c) for c in self.choices)

    def bad_values(self) -> list[Any]:
        return ["no-such-choice", 1.5, None]

    def good_value(self) -> Any:
        return self.choices[0]


@dataclass(frozen=True)
class Vector:
    """``length`` finite floats (a list, tuple or 1-D array, never a string), each inside
    ``element``'s range; ``length = (min, max)`` for a variable length."""

    length: int | tuple[int, int]
    element: Real = Real()
    type_name: str = ""

    @property
    def lengths(self) -> tuple[int, int]:
        n = self.length
        return (n, n) if isinstance(n, int) else n

    def check(self, name: str, value: Any) -> tuple[float, ...]:
        items = check_sequence(name, value)
        lo, hi = self.lengths
        if not lo <= len(items) <= hi:
            want = str(lo) if lo == hi else f"{lo} to {hi}"
            raise ValueError(f"{name} must have {want} entries, got {len(items)}")
        return tuple(self.element.check(f"{name}[{i}]", v) for i, v in enumerate(items))

    def range_text(self) -> str:
        lo, hi = self.lengths
        n = str(lo) if lo == hi else f"{lo}-{hi}"
        return f"{n} in {self.element.range_text()}"

    def bad_values(self) -> list[Any]:
        lo, hi = self.lengths
        good = self.element.good_value()
        bad: list[Any] = ["12", good, [good] * (hi + 1), [math.nan] * lo]
        if lo > 0:
            bad.append([good] * (lo - 1))
        return bad + [[b] * lo for b in self.element.bad_values()[2:] if lo > 0]

    def good_value(self) -> tuple[float, ...]:
        return (self.element.good_value(),) * self.lengths[0]

    def __post_init__(self) -> None:
        if not self.type_name:
            lo, hi = self.lengths
            object.__setattr__(self, "type_name",
                               f"{lo} floats" if lo == hi else f"{lo}-{hi} floats")


@dataclass(frozen=True)
class Interval:
    """A ``(low, high)`` pair of finite floats inside ``bounds`` (``open_low`` /
    ``open_high`` exclude an end of it), with ``low < high`` (``strict``) or
    ``low <= high``: the one interval rule."""

    low: float = -math.inf
    high: float = math.inf
    open_low: bool = False
    open_high: bool = False
    strict: bool = False
    integer: bool = False
    """Both ends are ints (``check_int``: ``1.0`` is refused)."""
    type_name: str = "(low, high)"

    def check(self, name: str, value: Any) -> tuple[float, float]:
        items = check_sequence(name, value)
        if len(items) != 2:
            raise ValueError(f"{name} must have 2 entries (low, high), got {len(items)}")
        if self.integer:
            lo, hi = (check_int(f"{name}[{i}]", v, int(self.low), int(self.high))
                      for i, v in enumerate(items))
        else:
            lo, hi = (check_finite(f"{name}[{i}]", v) for i, v in enumerate(items))
        order = "<" if self.strict else "<="
        inside = Real(self.low, self.high, self.open_low, self.open_high)
        try:
            inside.check(name, lo)
            inside.check(name, hi)
            if not (lo < hi if self.strict else lo <= hi):
                raise ValueError
        except ValueError:
            raise ValueError(f"{name} must satisfy low {order} high, both in "
                             f"{self.range_text()}, got {(lo, hi)}") from None
        return lo, hi

    def range_text(self) -> str:
        return (f"{'ints ' if self.integer else ''}low {'<' if self.strict else '<='} high in "
                f"{interval_text(self.low, self.high, self.open_low, self.open_high)}")

    def bad_values(self) -> list[Any]:
        a, b = self.good_value()
        bad: list[Any] = ["01", a, (a, b, b), (b, a), (math.nan, b)]
        if self.integer:
            bad.append((float(a), b))
        if self.strict:
            bad.append((a, a))
        if math.isfinite(self.low):
            bad.append((self.low if self.open_low else self.low - max(1.0, abs(self.low)), b))
        if math.isfinite(self.high):
            bad.append((a, self.high if self.open_high else self.high + max(1.0, abs(self.high))))
        return bad

    def _inside(self) -> tuple[float, float]:
        mid = Real(self.low, self.high).good_value()
        lo = self.low if math.isfinite(self.low) else mid - 1.0
        hi = self.high if math.isfinite(self.high) else mid + 1.0
        return mid - 0.25 * (mid - lo), mid + 0.25 * (hi - mid)

    def good_value(self) -> tuple[float, float]:
        if self.integer:
            return int(self.low), int(self.low) + 1
        return self._inside()


@dataclass(frozen=True)
class Custom:
    """A rule written as a function (``check(name, value) -> value``), for a value no
    other rule describes (a parameter record)."""

    check_function: Callable[[str, Any], Any]
    range_description: str
    type_name: str

    def check(self, name: str, value: Any) -> Any:
        return self.check_function(name, value)

    def range_text(self) -> str:
        return self.range_description

    def bad_values(self) -> list[Any]:
        return [1.5, "x"]

    def good_value(self) -> Any:
        return None


Rule = Real | Integer | Flag | Choice | Vector | Interval | Custom


@dataclass(frozen=True)
class Argument:
    """One constructor argument: its rule, default, unit and meaning; ``optional``: None is
    allowed (and means what ``meaning`` says)."""

    name: str
    rule: Rule
    default: Any
    meaning: str
    unit: str = ""
    optional: bool = False
    per_env: bool = False
    """The native vector env takes a value per sub-env (or draws it, domain randomization)."""

    def check(self, value: Any, name: str | None = None) -> Any:
        """The checked, canonical value (a ``ValueError`` / ``TypeError`` naming the field
        and its allowed range otherwise)."""
        if value is None and self.optional:
            return None
        return self.rule.check(name or self.name, value)

    @property
    def type_text(self) -> str:
        return self.rule.type_name + (" or None" if self.optional else "")

    def default_text(self) -> str:
        d = self.default
        if isinstance(d, str):
            return f'"{d}"'
        if isinstance(d, float):
            return _number(d)
        if isinstance(d, tuple):
            return "(" + ", ".join(_number(x) if isinstance(x, float) else repr(x)
                                   for x in d) + ")"
        return repr(d)


@dataclass(frozen=True)
class ArgumentTable:
    """An env's arguments, in constructor order."""

    arguments: tuple[Argument, ...]
    default_texts: Mapping[str, str] = field(default_factory=dict)
    """Manual text of a default that is not a literal (``"paper x(0)"``)."""

    def __post_init__(self) -> None:
        names = [a.name for a in self.arguments]
        if len(set(names)) != len(names):
            raise ValueError(f"argument names repeat: {names}")

    def __iter__(self) -> Iterable[Argument]:  # type: ignore[override]
        return iter(self.arguments)

    def __getitem__(self, name: str) -> Argument:
        for a in self.arguments:
            if a.name == name:
                return a
        raise KeyError(name)

    @property
    def names(self) -> tuple[str, ...]:
        return tuple(a.name for a in self.arguments)

    def per_env_options(self) -> dict[str, int]:
        """The ``per_env`` arguments: name to the length of one value (0: a scalar, -1: a
        sequence of any length)."""
        def length(rule: Rule) -> int:
            if not isinstance(rule, Vector):
                return 0
            lo, hi = rule.lengths
            return lo if lo == hi else -1

        return {a.name: length(a.rule) for a in self.arguments if a.per_env}

    def defaults(self) -> dict[str, Any]:
        return {a.name: a.default for a in self.arguments}

    def parse(self, kwargs: Mapping[str, Any], owner: str = "env") -> dict[str, Any]:
        """Every argument checked, defaults filled in; ``TypeError`` for an unknown name
        (listing the known ones)."""
        unknown = sorted(set(kwargs) - set(self.names))
        if unknown:
            raise ArgumentTypeError(
                f"{owner} got unexpected argument(s) {unknown}; known: {list(self.names)}")
        return {a.name: a.check(kwargs.get(a.name, a.default)) for a in self.arguments}

    def signature(self, *extra: inspect.Parameter) -> inspect.Signature:
        """The constructor's signature: ``self``, the arguments (keyword, with defaults),
        then ``extra``."""
        params = [inspect.Parameter("self", inspect.Parameter.POSITIONAL_OR_KEYWORD)]
        params += [inspect.Parameter(a.name, inspect.Parameter.POSITIONAL_OR_KEYWORD,
                                     default=a.default) for a in self.arguments]
        return inspect.Signature(params + list(extra))

    def markdown(self, extra_rows: Iterable[tuple[str, ...]] = ()) -> str:
        """The manual's Arguments table (parameter, type, default, unit, range, meaning)."""
        rows = [("parameter", "type", "default", "unit", "allowed", "description")]
        for a in self.arguments:
            default = self.default_texts.get(a.name, a.default_text())
            rows.append((f"``{a.name}``", a.type_text, default, a.unit or "-",
                         a.rule.range_text(), a.meaning))
        rows += [tuple(r) for r in extra_rows]
        widths = [max(len(r[i]) for r in rows) for i in range(len(rows[0]))]
        lines = ["| " + " | ".join(c.ljust(w) for c, w in zip(r, widths, strict=True)) + " |"
                 for r in rows]
        lines.insert(1, "|" + "|".join("-" * (w + 2) for w in widths) + "|")
        return "\n".join(lines)


def with_arguments_table(doc: str, table: ArgumentTable, *extra_rows: tuple[str, ...],
                         indent: str = "    ") -> str:
    """``doc`` with its ``{arguments}`` placeholder replaced by ``table``'s markdown
    (indented like the docstring)."""
    text = table.markdown(extra_rows).replace("\n", "\n" + indent)
    return doc.replace("{arguments}", text)
