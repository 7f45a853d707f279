"""The ablation's rows (train/studies/ablation.py): valid overrides, cumulative, ending at the
recipe."""

from __future__ import annotations

import itertools

import gymnasium as gym
import pytest

from airship_gym.suites import PVTOL_ID
from train.run.config import build_config, load_hyperparams, parse_overrides
from train.studies import ablation


def _config(row: ablation.Row):
    hp = load_hyperparams("ppo", PVTOL_ID)
    return build_config("ppo", PVTOL_ID, hp, parse_overrides(list(row.params)),
                        timesteps=row.timesteps or None)


@pytest.fixture(scope="module")
def configs():
    return {r.name: _config(r) for r in ablation.rows()}


def test_every_row_builds_a_config_and_an_env(configs):
    for name, cfg in configs.items():
        env = gym.make(PVTOL_ID, **cfg.env_kwargs)  # every override is an env argument
        env.reset(seed=0)
        env.close()
        assert cfg.algo_kwargs["n_steps"] * cfg.n_envs % cfg.algo_kwargs["batch_size"] == 0, name


def test_rows_go_from_the_earlier_setup_to_the_shipped_recipe(configs):
    first, *_, sixth, seventh, last = configs.values()
    assert first.env_kwargs["preview_steps"] == 0 and first.env_kwargs["reward_tolerance"] == 0
    assert first.env_kwargs["epsilon"] == 0.8 and first.env_kwargs["epsilon_range"] is None
    assert first.algo_kwargs["target_kl"] is None and first.algo_kwargs["gamma"] == 0.99
    recipe = build_config("ppo", PVTOL_ID, load_hyperparams("ppo", PVTOL_ID))
    assert sixth.env_kwargs["epsilon_range"] is None and sixth.algo_kwargs["target_kl"] is None
    assert {k: v for k, v in sixth.algo_kwargs.items() if k != "target_kl"} == {
        k: v for k, v in recipe.algo_kwargs.items() if k != "target_kl"}
    assert seventh.env_kwargs == recipe.env_kwargs and seventh.algo_kwargs == recipe.algo_kwargs
    assert seventh.total_timesteps == ablation.ROW_TIMESTEPS
    assert last == recipe  # the shipped block at its own budget


def test_each_row_changes_something(configs):
    cfgs = list(configs.values())
    for before, after in itertools.pairwise(cfgs):
        assert before != after
