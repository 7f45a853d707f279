"""The benchmark report's answer and the README's expectations come from the committed
summaries (train.studies.benchmark_report)."""

from __future__ import annotations

from pathlib import Path

import pytest

from train.studies import benchmark_report as report
from train.studies.report import ANSWER, EXPECTATIONS, Section

ROOT = Path(__file__).resolve().parents[1]


def _block(text: str, section: Section) -> str:
    return text.split(section.begin, 1)[1].split(section.end, 1)[0].strip()


def test_committed_report_and_readme_agree_with_the_summaries() -> None:
    summaries = report.load_summaries()
    assert len(summaries) == 3
    doc = (ROOT / "docs" / "benchmarks.md").read_text()
    readme = (ROOT / "README.md").read_text()
    assert _block(doc, ANSWER) == report.answer_section(summaries)
    assert _block(readme, EXPECTATIONS) == report.expectations(summaries)


def _summary(results: dict[str, dict[str, tuple[float, int, int]]]) -> dict:
    """A comparison summary: label -> condition -> (mean, lost, episodes)."""
    conditions = sorted({c for per in results.values() for c in per})
    return {
        "env_id": "airship_gym/PVTOLTrack-v0",
        "headline": {"metric": "rms_tracking_error", "lower_is_better": True},
        "conditions": [{"name": c, "seeds": [0], "window": [20.0, 120.0]} for c in conditions],
        "policies": [{"label": label, "kind": "baseline" if "-s" not in label else "model"}
                     for label in results],
        "summary": {label: {c: {"mean": m, "failure_rate": lost / n, "episodes": n}
                            for c, (m, lost, n) in per.items()}
                    for label, per in results.items()},
    }


SUMMARY = _summary({
    "iid-lqr": {"a": (1e-5, 0, 1), "b": (2.0, 1, 1)},
    "mpc": {"a": (9e-6, 0, 1), "b": (1e-3, 0, 1)},
    "ppo-s0": {"a": (0.01, 0, 1), "b": (0.02, 0, 1)},
    "ppo-s1": {"a": (0.03, 0, 1), "b": (1.5, 1, 1)},
    "sac-s0": {"a": (0.2, 0, 1), "b": (0.3, 0, 1)},
})


def test_a_recipe_is_its_seeds_mean_with_its_worst_seed_and_losses() -> None:
    assert report.recipes(SUMMARY) == {"ppo": ["ppo-s0", "ppo-s1"], "sac": ["sac-s0"]}
    score = report.recipe_score(SUMMARY, ["ppo-s0", "ppo-s1"], "b")
    assert score.mean == pytest.approx(0.76)
    assert (score.lost, score.episodes, score.worst) == (1, 2, 1.5)


def test_the_best_recipe_loses_fewest_episodes_before_it_is_most_precise() -> None:
    assert report.best_recipe(SUMMARY) == "sac"  # ppo is more precise but loses one episode


def test_verdicts_compare_with_the_best_baseline_and_the_mpc_per_condition() -> None:
    v = report.verdicts(SUMMARY, "sac")
    assert v["beats baseline"] == ["b"] and v["behind baseline"] == ["a"]
    assert v["beats mpc"] == [] and v["behind mpc"] == ["a", "b"]
    table = report.env_answer(SUMMARY)
    assert "`mpc` **9e-06**" in table and "**lost 1/2**" in table


def test_a_section_without_a_heading_needs_both_markers() -> None:
    text = f"head\n{ANSWER.begin}\nold\n{ANSWER.end}\ntail"
    assert ANSWER.replace(text, "new") == f"head\n{ANSWER.begin}\n\nnew\n\n{ANSWER.end}\ntail"
    with pytest.raises(ValueError, match="not found"):
        ANSWER.replace("no markers", "new")


def test_a_section_with_a_heading_is_appended_once_then_replaced(tmp_path) -> None:
    section = Section("<!-- s:begin -->", "<!-- s:end -->", "## S")
    doc = tmp_path / "doc.md"
    section.write(doc, "one")
    assert doc.read_text() == "# Benchmarks\n\n## S\n\n<!-- s:begin -->\n\none\n\n<!-- s:end -->\n"
    section.write(doc, "two")
    assert doc.read_text() == "# Benchmarks\n\n## S\n\n<!-- s:begin -->\n\ntwo\n\n<!-- s:end -->\n"
