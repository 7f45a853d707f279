"""``airship-gym bench``: its bound on ``--sizes`` and its table (ns per step, parallel rows)."""

from __future__ import annotations

import subprocess
import sys
import time

import gymnasium as gym
import numpy as np

from airship_gym.benchmarking import (
    CARTPOLE_ID,
    MAX_VECTOR_SIZE,
    RESULT_COLUMNS,
    result_rows,
    vector_env_rate,
)
from airship_gym.validation import MAX_NUM_ENVS

PVTOL = "airship_gym/PVTOLTrack-v0"


def test_sizes_above_the_bound_are_refused_at_once_with_one_error_line():
    start = time.perf_counter()
    done = subprocess.run(
        [sys.executable, "-m", "airship_gym.cli", "bench", "--quick", "--no-ppo", "--sizes",
         "16", "1000000000"], capture_output=True, text=True, timeout=120)
    assert done.returncode == 2
    errors = [line for line in done.stderr.splitlines() if "error:" in line]
    assert len(errors) == 1 and "--sizes" in errors[0] and str(MAX_VECTOR_SIZE) in errors[0]
    assert "Traceback" not in done.stderr and not done.stdout
    assert time.perf_counter() - start < 60  # refused before any env is built


def test_the_bound_is_what_the_vector_envs_accept():
    assert MAX_VECTOR_SIZE == MAX_NUM_ENVS


def _entry(rate: float, ratio: float | None = None) -> dict:
    entry = {"rate": {"median": rate, "min": rate, "max": rate}}
    if ratio is not None:
        entry["ratio"] = {"median": ratio, "min": ratio, "max": ratio}
    return entry


def test_rows_give_ns_per_step_and_parallel_rows_name_threads_and_their_target():
    result = {
        "threads": 2,
        "single_env": {CARTPOLE_ID: _entry(1e5), PVTOL: _entry(1.2e5, 1.2)},
        "vector_env": {"4096": {CARTPOLE_ID: _entry(1.6e7), PVTOL: _entry(8e6, 0.5)}},
        "vector_env_parallel": {"4096": {CARTPOLE_ID: _entry(1.6e7),
                                         PVTOL: _entry(1.44e7, 0.9)}},
    }
    rows = result_rows(result)
    assert len(rows[0]) == len(RESULT_COLUMNS)
    ns = {(r[0], r[1]): float(r[3]) for r in rows}
    assert ns[("single_env", CARTPOLE_ID)] == 1e4
    assert ns[("vector_env 4096", PVTOL)] == 125.0
    parallel = [r for r in rows if "parallel" in r[0]]
    assert [r[0] for r in parallel] == ["vector_env 4096 parallel (2 threads, wall clock)"] * 2
    assert parallel[1][-1] == ">= 1.0 (NOT met)"
    assert rows[3][-1] == ">= 0.5 (met)"


def test_vector_rate_counts_env_steps_by_the_given_clock():
    vec = gym.make_vec(CARTPOLE_ID, num_envs=8, vectorization_mode="vector_entry_point")
    vec.reset(seed=0)
    ticks = iter(np.arange(0.0, 100.0, 0.5))
    rate = vector_env_rate(vec, [vec.action_space.sample()] * 4, 1.0, lambda: next(ticks))
    assert rate == 4 * 8 * 2 / 1.0  # two passes of 4 calls over 1 tick-second
