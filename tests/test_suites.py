"""Evaluation suites: well-formed for every registered env, every condition constructible."""

import gymnasium as gym
import pytest

import airship_gym
from airship_gym import suites
from baselines import baseline_names, make_baseline


def test_every_registered_env_has_a_suite():
    assert set(airship_gym.ENV_IDS) <= set(suites.suite_env_ids())


@pytest.mark.parametrize("env_id", suites.suite_env_ids())
@pytest.mark.parametrize("name", suites.SUITE_NAMES)
def test_every_condition_builds_its_env_and_baselines(env_id, name):
    conditions = suites.suite(env_id, name)
    assert conditions, f"{env_id} {name} suite is empty"
    assert len({c.name for c in conditions}) == len(conditions)
    for cond in conditions:
        env = gym.make(env_id, **cond.env_kwargs)
        try:
            env.reset(seed=cond.seeds[0])
            for base in baseline_names(env_id):
                make_baseline(base, env, **cond.baseline_kwargs)
            if cond.window is not None:
                assert 0 <= cond.window[0] < cond.window[1]
        finally:
            env.close()


@pytest.mark.parametrize("env_id", suites.suite_env_ids())
def test_full_suite_has_the_issue_conditions(env_id):
    names = {c.name for c in suites.suite(env_id)}
    expected = {"nominal", "gusts", "actuator-limits"}
    expected |= ({"maneuver", "eps-0.3", "eps-0.7", "eps-0.8", "random-start"}
                 if env_id == suites.PVTOL_ID else {"wind", "random-path"})
    assert expected <= names


def test_eps_mismatch_designs_baselines_at_nominal_epsilon():
    for cond in suites.suite(suites.PVTOL_ID):
        if cond.name.startswith("eps-"):
            assert cond.baseline_kwargs == {"model_epsilon": 0.5}
            assert cond.env_kwargs["epsilon"] != 0.5


def test_headline_metric_is_a_key_of_the_env_metrics():
    from airship_gym.evaluation import evaluate

    for env_id in suites.suite_env_ids():
        cond = suites.suite(env_id, "smoke")[0]
        name = baseline_names(env_id)[0]
        res = evaluate(env_id, lambda env, n=name: make_baseline(n, env),
                       env_kwargs=cond.env_kwargs)
        assert suites.headline(env_id).metric in res["episodes"][0]


def test_unknown_suite_or_condition_is_a_clear_error():
    with pytest.raises(ValueError, match="suite must be one of"):
        suites.suite(suites.PVTOL_ID, "nope")
    with pytest.raises(ValueError, match="no evaluation suite"):
        suites.suite("CartPole-v1")
    with pytest.raises(ValueError, match="unknown condition"):
        suites.select(suites.suite(suites.PVTOL_ID), ["nominal", "bogus"])
