"""The ``info`` dict of a step, with a fast ``copy.deepcopy`` (all envs)."""

from __future__ import annotations

import copy
from typing import Any

import numpy as np

_IMMUTABLE = frozenset({float, int, bool, str, type(None), np.float64, np.float32, np.int64,
                        np.bool_})


class StepInfo(dict):
    """A step's ``info`` dict with a fast ``copy.deepcopy``.

    SB3's ``DummyVecEnv`` deep-copies every step's infos; ``copy.deepcopy`` walks a plain
    dict of numpy arrays and floats in Python (~17 calls per PVTOL step, a tenth of PPO's
    time per frame). This copies numeric arrays with ``ndarray.copy`` and shares immutable
    scalars and tuples of them, the same result; anything else (e.g. wrappers' additions)
    goes through ``copy.deepcopy``.
    """

    __slots__ = ()

    def __deepcopy__(self, memo: dict[int, Any]) -> StepInfo:
        out = StepInfo(self)  # shallow; then replace what is not immutable
        memo[id(self)] = out
        immutable = _IMMUTABLE
        for key, value in self.items():
            kind = type(value)
            if kind in immutable:  # most entries: nothing to do
                continue
            if kind is np.ndarray and not value.dtype.hasobject:
                out[key] = value.copy()
            elif not (kind is tuple and immutable.issuperset(map(type, value))):
                out[key] = copy.deepcopy(value, memo)
        return out
