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
        self, widths: Mapping[str, int] | None = None, into: Callable[..., dict] = dict
    ) -> InfoReader:
        """:meth:`read` with the tuple ``widths`` and the dict type ``into`` bound, as one
        function made once (the single env's per-step call: a dict display of the row's
        values, no loop over the fields)."""
        return InfoReader(self.fields, dict(widths or {}), into)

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
        widths = dict(widths or {})
        info: dict[str, np.ndarray] = {}
        for f in self.fields:
            part = self.field_slice(f.name, widths.get(f.name))
            if f.kind in ("array", "tuple"):
                info[f.name] = rows[:, part]
            elif f.kind == "int":
                info[f.name] = rows[:, part.start].astype(np.int64)
            elif f.kind == "bool":
                info[f.name] = rows[:, part.start] != 0.0
            else:
                info[f.name] = rows[:, part.start]
        return info


class InfoReader:
    """A row's ``info`` dict (:meth:`InfoLayout.reader`): a function of the row written for the
    layout (``v = row.tolist()``, then one dict display); picklable, as the env holding it (the
    function is made again from the fields)."""

    __slots__ = ("_read", "_spec")

    def __init__(
        self, fields: Sequence[InfoField], widths: dict[str, int], into: Callable[..., dict]
    ) -> None:
        self._spec = (tuple(fields), widths, into)
        self._read = _reader_function(*self._spec)

    def __call__(self, row: np.ndarray) -> dict[str, Any]:
        return self._read(row)

    def __getstate__(self) -> tuple:
        return self._spec

    def __setstate__(self, spec: tuple) -> None:
        self._spec = spec
        self._read = _reader_function(*spec)


def _reader_function(
    fields: Sequence[InfoField], widths: Mapping[str, int], into: Callable[..., dict]
) -> Callable[[np.ndarray], dict[str, Any]]:
    """The function of :class:`InfoReader`, its source generated from the fields."""
    entries, offset = [], 0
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
        entries.append(f"{f.name!r}: {value}")
        offset += f.size
    source = "def read(row):\n    v = row.tolist()\n    return into({" + ", ".join(entries) + "})\n"
    namespace: dict[str, Any] = {"into": into}
    exec(source, namespace)
    return namespace["read"]
