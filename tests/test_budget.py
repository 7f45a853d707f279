"""The short-run setting (airship_gym.budget): budgets shrink, no stage or condition goes."""

from __future__ import annotations

import pytest

from airship_gym import suites
from airship_gym.budget import BUDGET_SCALE_VARIABLE, budget_scale, scaled_count
from train.run.config import build_config, load_hyperparams


def test_unset_changes_nothing(monkeypatch: pytest.MonkeyPatch) -> None:
    monkeypatch.delenv(BUDGET_SCALE_VARIABLE, raising=False)
    assert budget_scale() == 1.0
    assert scaled_count(1_500_000) == 1_500_000
    assert suites.suite(suites.PVTOL_ID, "full")[0].seeds == (0,)
    assert len(suites.suite(suites.PVTOL_ID, "full")[5].seeds) == 10


@pytest.mark.parametrize("raw", ["0", "-0.1", "1.5", "nan", "fast"])
def test_a_bad_scale_names_the_variable_and_its_range(monkeypatch, raw: str) -> None:
    monkeypatch.setenv(BUDGET_SCALE_VARIABLE, raw)
    with pytest.raises(ValueError, match=rf"{BUDGET_SCALE_VARIABLE} must be a number in \(0, 1\]"):
        budget_scale()


def test_counts_shrink_rounded_up_with_a_floor(monkeypatch: pytest.MonkeyPatch) -> None:
    monkeypatch.setenv(BUDGET_SCALE_VARIABLE, "0.002")
    assert scaled_count(1_500_000) == 3000
    assert scaled_count(40, minimum=2) == 2
    assert scaled_count(1, minimum=2) == 1  # never above the count itself


def test_a_short_run_keeps_every_condition_at_smoke_length(monkeypatch) -> None:
    full = suites.suite(suites.GLIDE_ID, "full")
    monkeypatch.setenv(BUDGET_SCALE_VARIABLE, "0.01")
    short = suites.suite(suites.GLIDE_ID, "full")
    assert [c.name for c in short] == [c.name for c in full]
    assert all(len(c.seeds) <= 2 for c in short)
    smoke = suites.suite(suites.GLIDE_ID, "smoke")[0].env_kwargs["segment_duration"]
    assert all(c.env_kwargs["segment_duration"] == smoke for c in short)


def test_training_budget_and_cadence_scale_together(monkeypatch) -> None:
    hp = load_hyperparams("ppo", suites.PVTOL_ID)
    full = build_config("ppo", suites.PVTOL_ID, hp, timesteps=1_500_000)
    monkeypatch.setenv(BUDGET_SCALE_VARIABLE, "0.01")
    short = build_config("ppo", suites.PVTOL_ID, hp, timesteps=1_500_000)
    assert short.total_timesteps == 15_000
    # the cadence shrinks with the budget, to at most ~4 evaluations / checkpoints per run
    assert short.eval_freq == max(scaled_count(full.eval_freq), 15_000 // 4)
    assert short.checkpoint_freq == max(scaled_count(full.checkpoint_freq), 15_000 // 4)
    assert short.eval_freq < full.eval_freq
    unscaled = build_config("ppo", suites.PVTOL_ID, hp, timesteps=1_500_000, short_run=False)
    assert unscaled == full  # the benchmark's plan scales itself
