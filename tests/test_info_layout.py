"""The declared info row (tasks/info_layout.py) and the 6-DOF task's use of it: one list of
fields, written by the compiled step, read by the single and the vector env."""

from __future__ import annotations

import pickle

import numpy as np
import pytest

from airship_gym.envs.airship_6dof import Airship6DOFEnv
from airship_gym.envs.step_info import StepInfo
from airship_gym.tasks import sixdof as task
from airship_gym.tasks.info_layout import InfoField, InfoLayout

LAYOUT = InfoLayout(
    (
        InfoField("time"),
        InfoField("state", 3, "array"),
        InfoField("segment", 1, "int"),
        InfoField("control", 4, "tuple"),
        InfoField("diverged", 1, "bool"),
    )
)


def test_offsets_follow_the_declared_order() -> None:
    assert LAYOUT.size == 10
    assert tuple(LAYOUT.offsets) == (0, 1, 4, 5, 9)
    assert LAYOUT.offsets.control == 5 and LAYOUT.offsets._fields[0] == "time"
    assert LAYOUT.field_slice("control", 2) == slice(5, 7)


@pytest.mark.parametrize(
    "fields",
    [
        (InfoField("a"), InfoField("a")),  # a name twice
        (InfoField("a", 2),),  # several floats need an array or a tuple
        (InfoField("a", 1, "matrix"),),  # an unknown kind
    ],
)
def test_bad_layouts_are_refused(fields: tuple) -> None:
    with pytest.raises(ValueError, match="info field"):
        InfoLayout(fields)


def test_one_row_and_rows_read_the_same_fields() -> None:
    rows = np.array(
        [
            [0.5, 1.0, 2.0, 3.0, 2.0, 0.1, 0.2, 0.3, 0.4, 1.0],
            [0.75, 4.0, 5.0, 6.0, 0.0, -0.1, -0.2, -0.3, -0.4, 0.0],
        ]
    )
    info = LAYOUT.read(rows[0], {"control": 2}, into=StepInfo)
    assert type(info) is StepInfo and list(info) == [
        "time",
        "state",
        "segment",
        "control",
        "diverged",
    ]
    assert info["time"] == 0.5 and info["segment"] == 2 and type(info["segment"]) is int
    assert info["control"] == (0.1, 0.2) and info["diverged"] is True
    np.testing.assert_array_equal(info["state"], [1.0, 2.0, 3.0])
    batched = LAYOUT.read_rows(rows, {"control": 2})
    assert batched["segment"].dtype == np.int64 and batched["diverged"].dtype == np.bool_
    np.testing.assert_array_equal(batched["control"], rows[:, 5:7])
    np.testing.assert_array_equal(batched["state"], rows[:, 1:4])
    for key, value in LAYOUT.read(rows[1], {"control": 2}).items():
        np.testing.assert_array_equal(
            np.asarray(batched[key][1], dtype=float), np.asarray(value, dtype=float), err_msg=key
        )
    reader = pickle.loads(pickle.dumps(LAYOUT.reader({"control": 2})))
    assert reader(rows[1]).keys() == info.keys()


@pytest.mark.parametrize(
    "kwargs", [{}, {"ballast_axes": 3, "thrust": True}, {"gust_intensity": 0.2}]
)
def test_the_sixdof_info_is_the_declared_row(kwargs: dict) -> None:
    """Its keys in the declared order, of the declared kinds; the control of the action's
    width."""
    env = Airship6DOFEnv(**kwargs)
    _, info0 = env.reset(seed=0)
    info = env.step(np.full(env.action_space.shape, 0.1, np.float32))[-1]
    kinds = {"float": float, "int": int, "bool": bool, "array": np.ndarray, "tuple": tuple}
    for i in (info0, info):
        assert list(i) == [f.name for f in task.INFO.fields]
        for f in task.INFO.fields:
            assert type(i[f.name]) is kinds[f.kind], f.name
    assert (
        len(info["control"]) == env.action_space.shape[0]
        and info0["control"] == (0.0,) * (env.action_space.shape[0])
    )
    assert info["state"].shape == (26,) and info["position"] == tuple(info["state"][9:12])


def test_the_compiled_step_writes_every_entry_of_the_row() -> None:
    """Rows full of NaN before the step and the episode start: none left after either."""
    env = Airship6DOFEnv()
    env.reset(seed=0)
    obs = np.full(task.OBS_DIM, np.nan, np.float32)
    row = np.full(task.INFO.size, np.nan)
    task.single_observe(
        env._state, 0, env._task_fields, env._tables, env.wind_sample(0.0), obs, row
    )
    assert not np.isnan(row).any() and not np.isnan(obs).any()
    obs[:], row[:] = np.nan, np.nan
    task.single_step(
        env._state,
        (0.1,) * task.MAX_ACTION_DIM,
        1,
        env._task_fields,
        env._consts_fields,
        env._tables,
        env._stage_winds,
        env.wind_sample(0.25),
        env._n_steps,
        env.schedule.duration,
        obs,
        row,
    )
    assert not np.isnan(row).any() and not np.isnan(obs).any()
