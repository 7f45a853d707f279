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


def test_readme_opens_with_the_gif_and_the_one_line_answer() -> None:
    from airship_gym.render.video import video_info

    summaries = report.load_summaries()
    readme = (ROOT / "README.md").read_text()
    assert readme.split("\n", 2)[2].startswith(report.FIRST_SCREEN.begin)
    record = report.read_gif_record()
    assert _block(readme, report.FIRST_SCREEN) == report.first_screen(summaries, record)
    gif = ROOT / record["file"]
    assert gif.stat().st_size == record["bytes"] <= report.MAX_GIF_BYTES
    info = video_info(gif)
    assert info["fps"] == pytest.approx(record["fps"]) and info["frames"] <= record["frames"]
    assert info["duration"] == pytest.approx(record["frames"] / record["fps"])
    labels = [p["label"] for p in record["policies"]]
    assert "iid-lqr" in labels and record["condition"] == "maneuver"
    assert record["simulated_s"] == 120.0 and not record["lost"]


def test_the_gif_without_a_model_says_so(tmp_path, monkeypatch) -> None:
    import airship_gym.comparison_video as video

    monkeypatch.setattr(video, "policy_video", lambda env_id, specs, condition, path, **kw: (
        path.write_bytes(b"GIF89a"), {"seed": 0, "simulated_s": 120.0, "speedup": 8.0,
                                      "fps": 20.0, "frames": 301, "size": [640, 320],
                                      "lost": [], "labels": [s.label for s in specs]})[1])
    record = report.make_gif(None, tmp_path / "g.gif")
    assert [p["label"] for p in record["policies"]] == list(report.GIF_BASELINES)
    screen = report.first_screen([], record)
    assert "No trained PVTOL model was found" in screen and "no learned policy" in screen
    assert report.read_gif_record(tmp_path / "g.gif") == record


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


def test_a_benchmark_of_one_env_rewrites_its_section_and_keeps_the_others():
    from train.studies.benchmark import merged_sections

    glide, sixdof = "airship_gym/AirshipGlide-v0", "airship_gym/Airship6DOF-v0"
    pvtol = "airship_gym/PVTOLTrack-v0"
    existing = (f"### {glide}\n\nold glide\n\n### {pvtol}\n\nold pvtol\n\n"
                "> budget scale 0.01: a smoke run, not the benchmark.")
    merged = merged_sections(existing, {sixdof: f"### {sixdof}\n\nnew 6-DOF", glide:
                                        f"### {glide}\n\nnew glide"})
    assert merged == (f"### {pvtol}\n\nold pvtol\n\n### {glide}\n\nnew glide\n\n"
                      f"### {sixdof}\n\nnew 6-DOF")
    assert merged_sections(None, {pvtol: f"### {pvtol}\n\nx"}) == f"### {pvtol}\n\nx"
