"""Every argument of every registered env, from its argument table: each value the rule must
refuse is refused by the single env and the native vector env, naming the field; the manual
shows every row; the signature and the defaults are the table's. A new argument is covered
the day it is declared."""

from __future__ import annotations

import inspect

import double_integrator
import gymnasium as gym
import pytest

import airship_gym  # noqa: F401
from airship_gym.arguments import Argument, ArgumentTable
from airship_gym.checks import env_class
from airship_gym.registry import ENVS

TABLES = {env_id: env_class(env_id).ARGUMENTS for env_id in ENVS
          if hasattr(env_class(env_id), "ARGUMENTS")}
BAD = [(env_id, a.name, value) for env_id, table in TABLES.items() for a in table
       for value in a.rule.bad_values()]


def test_every_env_but_the_test_env_declares_a_table() -> None:
    missing = sorted(set(ENVS) - set(TABLES) - {double_integrator.ENV_ID})
    assert not missing, f"envs without an argument table: {missing}"


@pytest.mark.parametrize(("env_id", "name", "value"), BAD,
                         ids=[f"{e.split('/')[1]}-{n}-{v!r}" for e, n, v in BAD])
def test_bad_value_is_refused_naming_the_field(env_id: str, name: str, value: object) -> None:
    with pytest.raises((TypeError, ValueError), match=name):
        env_class(env_id)(**{name: value})
    if ENVS[env_id].vector_entry_point:
        with pytest.raises((TypeError, ValueError), match=name):
            gym.make_vec(env_id, num_envs=2, vectorization_mode="vector_entry_point",
                         **{name: value})


@pytest.mark.parametrize("env_id", list(TABLES))
def test_unknown_argument_is_a_type_error_listing_the_known(env_id: str) -> None:
    with pytest.raises(TypeError, match=r"no_such_argument.*known"):
        env_class(env_id)(no_such_argument=1)


@pytest.mark.parametrize("env_id", list(TABLES))
def test_manual_shows_every_argument_with_its_range(env_id: str) -> None:
    table: ArgumentTable = TABLES[env_id]
    doc = env_class(env_id).__doc__
    for row in table.markdown().splitlines()[2:]:
        assert row.strip() in doc, row


@pytest.mark.parametrize("env_id", list(TABLES))
def test_signature_and_defaults_are_the_table(env_id: str) -> None:
    cls, table = env_class(env_id), TABLES[env_id]
    params = inspect.signature(cls).parameters
    render_keywords = ("render_mode", "render_every")  # gymnasium's, beside the table
    assert [p for p in params if p not in render_keywords] == list(table.names)
    env = cls()
    for a in table:
        assert params[a.name].default == a.default
        assert a.check(a.default) == table.parse({})[a.name]
    env.close()


def test_a_new_argument_is_one_table_entry() -> None:
    """The table drives the checks: an entry added to a copy is parsed, checked and shown."""
    from airship_gym.arguments import Real

    table = TABLES["airship_gym/PVTOLTrack-v0"]
    extended = ArgumentTable((*table.arguments, Argument(
        "reward_scale", Real(0.0, 1.0), 0.0, "reward factor")))
    assert extended.parse({"reward_scale": 0.25})["reward_scale"] == 0.25
    with pytest.raises(ValueError, match=r"reward_scale must be in \[0, 1\]"):
        extended.parse({"reward_scale": 2.0})
    assert "``reward_scale``" in extended.markdown()
