"""Every analytic baseline's rollouts stay bitwise what they were (tests/baseline_rollouts.py).

The baselines read only the observation and the env's declared parameters; a change of the
observation layout, of the policy plumbing or of the env's time keeping must not move a
single bit of their actions or of the states they produce.
"""

from __future__ import annotations

import numpy as np
import pytest

from tests.baseline_rollouts import CASES, RECORD, rollout


@pytest.fixture(scope="module")
def recorded() -> dict[str, np.ndarray]:
    with np.load(RECORD) as data:
        return {k: data[k] for k in data.files}


@pytest.mark.parametrize("case", list(CASES))
def test_rollout_is_bitwise_the_recorded_one(case: str, recorded: dict[str, np.ndarray]):
    now = rollout(case)
    for key, value in now.items():
        old = recorded[f"{case}/{key}"]
        assert value.shape == old.shape, f"{case}/{key}: {value.shape} != {old.shape}"
        assert np.array_equal(value, old), (
            f"{case}/{key} differs, max |diff| {np.max(np.abs(value - old)):.3g}")
