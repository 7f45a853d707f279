"""A step's ``info`` as one declared row of floats: the compiled step writes it, the env reads it.

An :class:`InfoLayout` is the ordered list of a task's info fields (:class:`InfoField`: name,
number of floats, kind). Its :attr:`~InfoLayout.offsets` (a named tuple of ints, a module
constant of the task) are where the compiled step writes each field; :meth:`InfoLayout.read`
turns one written row into the single env's ``info`` dict and :meth:`InfoLayout.read_rows`
(m, size) rows into a vector env's batched info, by the same list: a field is declared once.

Kinds: ``"float"`` (a float), ``"int"`` (an int: a segment index), ``"bool"`` (written as 0 or
1), ``"array"`` (a float64 array of ``size`` entries), ``"tuple"`` (a tuple of floats; its
width may be less than ``size``, given per env: an action of fewer entries).
"""

from __future__ import annotations

import collections
import functools
from collections.abc import Callable, Mapping, Sequence
from typing import Any, NamedTuple

import numpy as np

KINDS = ("float", "int", "bool", "array", "tuple")


class InfoField(NamedTuple):
    """One entry of ``info``: ``size`` floats of the row read as ``kind``."""

    name: str
    size: int = 1
    kind: str = "float"


class InfoLayout:
    """The fields of a task's info row, in ``info``'s key order (module doc)."""

    def __init__(self, fields: Sequence[InfoField]) -> None:
        names = [f.name for f in fields]
        if len(set(names)) != len(names):
            raise ValueError(f"info fields must have distinct names, got {names}")
        starts, offset = [], 0
        for f in fields:
            if (
                f.kind not in KINDS
                or f.size < 1
                or (f.size > 1 and f.kind not in ("array", "tuple"))
            ):
                raise ValueError(f"info field {f!r}: one float, or an array or tuple of them")
            starts.append(offset)
            offset += f.size
        self.fields = tuple(fields)
        self.size = offset
        """Floats per row."""
        self.offsets = collections.namedtuple("InfoOffsets", names)(*starts)
        """Each field's first float in the row (by name: ``offsets.time``)."""

    def field_slice(self, name: str, width: int | None = None) -> slice:
        """The row entries of field ``name`` (its first ``width`` when given)."""
        f = self.fields[self.offsets._fields.index(name)]
        start = getattr(self.offsets, name)
        return slice(start, start + (f.size if width is None else width))

    def reader(
        self, widths: Mapping[str, int] | None = None, into: Callable[..., dict] = dict,
        aliases: Mapping[str, str] | None = None, extra: Sequence[str] = (),
    ) -> InfoReader:
        """:meth:`read` with the tuple ``widths`` and the dict type ``into`` bound, as one
        function made once (the single env's per-step call: a dict display of the row's
        values, no loop over the fields). ``aliases`` maps a field to another one whose value
        it hands out instead of its own columns' (the same object). ``extra`` names entries
        that are not in the row: the function takes their values after the row, in that
        order, and adds them after the fields."""
        return InfoReader(self.fields, dict(widths or {}), into, dict(aliases or {}),
                          tuple(extra))

    def read(
        self,
        row: np.ndarray,
        widths: Mapping[str, int] | None = None,
        into: Callable[..., dict] = dict,
    ) -> dict[str, Any]:
        """The ``info`` dict of one row (size,): floats, ints, bools, tuples (their first
        ``widths[name]`` entries) and arrays (views of ``row``)."""
        return self.reader(widths, into)(row)

    def read_rows(
        self, rows: np.ndarray, widths: Mapping[str, int] | None = None
    ) -> dict[str, np.ndarray]:
        """The batched info of (m, size) ``rows``: a float, array or tuple field as a view of
        its columns ((m,) or (m, width)), an int field as int64, a bool field as bool."""
        info: dict[str, np.ndarray] = {}
        for name, kind, part in self._columns(tuple(sorted((widths or {}).items()))):
            if kind == "array":
                info[name] = rows[:, part]
            elif kind == "int":
                info[name] = rows[:, part].astype(np.int64)
            elif kind == "bool":
                info[name] = rows[:, part] != 0.0
            else:
                info[name] = rows[:, part]
        return info

    @functools.lru_cache(maxsize=8)  # noqa: B019 (a few layouts, module constants)
    def _columns(self, widths: tuple[tuple[str, int], ...]) -> tuple[tuple[str, str, Any], ...]:
        """Each field's name, kind (``"array"`` for tuples too) and row index (a slice, or
        one column) under ``widths``."""
        given = dict(widths)
        out = []
        for f in self.fields:
            part = self.field_slice(f.name, given.get(f.name))
            if f.kind in ("array", "tuple"):
                out.append((f.name, "array", part))
            else:
                out.append((f.name, f.kind, part.start))
        return tuple(out)


class InfoReader:
    """A row's ``info`` dict (:meth:`InfoLayout.reader`): a function of the row written for the
    layout (``v = row.tolist()``, then one dict display); picklable, as the env holding it (the
    function is made again from the fields)."""

    __slots__ = ("_spec", "function")

    def __init__(
        self, fields: Sequence[InfoField], widths: dict[str, int], into: Callable[..., dict],
        aliases: dict[str, str], extra: tuple[str, ...],
    ) -> None:
        self._spec = (tuple(fields), widths, into, aliases, extra)
        self.function = _reader_function(*self._spec)
        """The generated function itself (a per-step caller saves the forwarding call)."""

    def __call__(self, row: np.ndarray, *extra: Any) -> dict[str, Any]:
        return self.function(row, *extra)

    def __getstate__(self) -> tuple:
        return self._spec

    def __setstate__(self, spec: tuple) -> None:
        self._spec = spec
        self.function = _reader_function(*spec)


def _reader_function(
    fields: Sequence[InfoField], widths: Mapping[str, int], into: Callable[..., dict],
    aliases: Mapping[str, str], extra: Sequence[str],
) -> Callable[..., dict[str, Any]]:
    """The function of :class:`InfoReader`, its source generated from the fields."""
    names = [f.name for f in fields]
    for alias, name in aliases.items():
        if alias not in names or name not in names or name in aliases:
            raise ValueError(f"info alias {alias!r} -> {name!r}: both must be fields, the "
                             "second not an alias")
    values, offset = {}, 0
    for f in fields:
        width = widths.get(f.name, f.size)
        if not 1 <= width <= f.size:
            raise ValueError(f"info field {f.name!r}: width {width} outside [1, {f.size}]")
        if f.kind == "array":
            value = f"row[{offset}:{offset + width}]"
        elif f.kind == "tuple":
            value = "(" + "".join(f"v[{offset + j}], " for j in range(width)) + ")"
        elif f.kind == "int":
            value = f"int(v[{offset}])"
        elif f.kind == "bool":
            value = f"v[{offset}] != 0.0"
        else:
            value = f"v[{offset}]"
        values[f.name] = value
        offset += f.size
    shared = set(aliases.values())
    parameters = [f"x{i}" for i in range(len(extra))]
    lines = [f"def read({', '.join(['row', *parameters])}):"]
    if any(f.kind != "array" and f.name not in aliases for f in fields):
        lines.append("    v = row.tolist()")
    for i, name in enumerate(names):
        if name in shared:
            lines.append(f"    f{i} = {values[name]}")
            values[name] = f"f{i}"
    entries = [f"{name!r}: {values[aliases.get(name, name)]}" for name in names]
    entries += [f"{name!r}: {x}" for name, x in zip(extra, parameters, strict=True)]
    lines.append("    return into({" + ", ".join(entries) + "})")
    namespace: dict[str, Any] = {"into": into}
    exec("\n".join(lines) + "\n", namespace)
    return namespace["read"]
