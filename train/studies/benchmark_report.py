"""The benchmark's answer: per env, each learned recipe against the best analytic baseline
and the MPC on every suite condition, from the comparison's ``summary.json``.

A *recipe* is a training configuration run with several seeds (run labels ``NAME-sSEED``).
Its score on a condition is the mean over its seeds of the per-seed mean headline metric,
with its worst seed and the episodes lost over all seeds. One score beats another when it
loses a smaller share of its episodes, or the same share at a lower headline metric. The
*best learned recipe* of an env is the one that loses the smallest share of its episodes
over the whole suite, ties broken by the lower mean headline metric over the conditions.

``airship-gym report`` rewrites the generated blocks of ``docs/benchmarks.md``
and ``README.md`` from the committed summaries (``airship-gym benchmark --write-docs`` does
the same after a benchmark); a test checks that both agree with the summaries.
"""

from __future__ import annotations

import json
import re
from dataclasses import dataclass
from pathlib import Path
from typing import Any

from train.studies.report import ANSWER, EXPECTATIONS

ROOT = Path(__file__).resolve().parents[2]
RESULTS = ROOT / "docs" / "benchmarks"
ENV_DIRS = {"airship_gym/PVTOLTrack-v0": "pvtoltrack",
            "airship_gym/AirshipGlide-v0": "airshipglide",
            "airship_gym/Airship6DOF-v0": "airship6dof"}
TITLES = {"airship_gym/PVTOLTrack-v0": "PVTOL tracking",
          "airship_gym/AirshipGlide-v0": "Airship glide (longitudinal)",
          "airship_gym/Airship6DOF-v0": "Airship 6-DOF"}
METRIC_TEXT = {"rms_tracking_error": "rms tracking error (normalized units)",
               "rms_glide_angle_error_deg": "rms glide-angle error [deg]",
               "rms_path_deviation": "rms deviation from the desired path [m]"}
MPC_NAMES = ("mpc", "linear-mpc")
SEED_SUFFIX = re.compile(r"^(?P<recipe>.+)-s(?P<seed>\d+)$")


@dataclass(frozen=True)
class Score:
    """A policy's (or recipe's) result on one condition."""

    mean: float
    lost: int
    episodes: int
    worst: float | None = None  # a recipe's worst seed (its per-seed mean)

    @property
    def key(self) -> tuple[float, float]:
        return (self.lost / self.episodes, self.mean)

    def beats(self, other: Score) -> bool:
        return self.key < other.key

    def cell(self, name: str | None = None, bold: bool = False) -> str:
        text = _number(self.mean)
        if self.worst is not None and self.worst != self.mean:
            text += f" (worst seed {_number(self.worst)})"
        if self.lost:
            text += f", **lost {self.lost}/{self.episodes}**"
        text = f"**{text}**" if bold and not self.lost else text
        return f"`{name}` {text}" if name else text


def _number(x: float) -> str:
    return f"{x:.3g}"


def _score(entry: dict[str, Any]) -> Score:
    episodes = int(entry["episodes"])
    return Score(float(entry["mean"]), round(float(entry["failure_rate"]) * episodes), episodes)


def recipes(summary: dict[str, Any]) -> dict[str, list[str]]:
    """Learned recipe -> its run labels (``NAME-sSEED``), in the summary's order."""
    found: dict[str, list[str]] = {}
    for policy in summary["policies"]:
        if policy["kind"] != "model":
            continue
        match = SEED_SUFFIX.match(policy["label"])
        found.setdefault(match["recipe"] if match else policy["label"], []).append(
            policy["label"])
    return found


def recipe_score(summary: dict[str, Any], labels: list[str], condition: str) -> Score:
    """Mean over the seeds of a recipe, with its worst seed and its lost episodes."""
    seeds = [_score(summary["summary"][label][condition]) for label in labels]
    worst = max(seeds, key=lambda s: s.key)
    return Score(sum(s.mean for s in seeds) / len(seeds), sum(s.lost for s in seeds),
                 sum(s.episodes for s in seeds), worst.mean if len(seeds) > 1 else None)


def best_baseline(summary: dict[str, Any], condition: str,
                  mpc: bool) -> tuple[str, Score] | None:
    """The best analytic baseline (``mpc=False``) or MPC (``mpc=True``) on ``condition``."""
    scores = [(p["label"], _score(summary["summary"][p["label"]][condition]))
              for p in summary["policies"] if p["kind"] == "baseline"
              and (p["label"] in MPC_NAMES) == mpc]
    return min(scores, key=lambda item: item[1].key) if scores else None


def best_recipe(summary: dict[str, Any]) -> str | None:
    """The learned recipe with the smallest share of lost episodes, then the lowest mean."""
    conditions = [c["name"] for c in summary["conditions"]]

    def key(name: str) -> tuple[float, float]:
        scores = [recipe_score(summary, labels_of[name], c) for c in conditions]
        return (sum(s.lost for s in scores) / sum(s.episodes for s in scores),
                sum(s.mean for s in scores) / len(scores))

    labels_of = recipes(summary)
    return min(labels_of, key=key) if labels_of else None


def verdicts(summary: dict[str, Any], recipe: str) -> dict[str, list[str]]:
    """Conditions where ``recipe`` beats / loses to the best analytic baseline and the MPC."""
    labels = recipes(summary)[recipe]
    out: dict[str, list[str]] = {"beats baseline": [], "behind baseline": [],
                                 "beats mpc": [], "behind mpc": []}
    for condition in (c["name"] for c in summary["conditions"]):
        score = recipe_score(summary, labels, condition)
        for kind, mpc in (("baseline", False), ("mpc", True)):
            other = best_baseline(summary, condition, mpc)
            if other is not None:
                out[("beats " if score.beats(other[1]) else "behind ") + kind].append(condition)
    return out


def env_answer(summary: dict[str, Any]) -> str:
    """The answer table of one env (markdown)."""
    env_id = summary["env_id"]
    metric = summary["headline"]["metric"]
    window = summary["conditions"][0].get("window")
    over = f" over t ∈ [{window[0]:g}, {window[1]:g}) s" if window else " over the episode"
    labels_of = recipes(summary)
    best = best_recipe(summary)
    header = ["condition", *[f"`{r}` ({len(v)} seeds)" for r, v in labels_of.items()],
              "best analytic baseline", "MPC"]
    rows = []
    for condition in summary["conditions"]:
        name = condition["name"]
        seeds = len(condition["seeds"])
        learned = {r: recipe_score(summary, v, name) for r, v in labels_of.items()}
        baseline = best_baseline(summary, name, mpc=False)
        mpc = best_baseline(summary, name, mpc=True)
        everyone = [s for s in learned.values()] + [b[1] for b in (baseline, mpc) if b]
        top = min(everyone, key=lambda s: s.key)
        cells = [s.cell(bold=s is top) for s in learned.values()]
        cells += [b[1].cell(b[0], bold=b[1] is top) if b else "n/a" for b in (baseline, mpc)]
        rows.append([f"{name} ({seeds} seed{'s' if seeds > 1 else ''})", *cells])
    lines = [f"### {TITLES.get(env_id, env_id)} (`{env_id}`)", "",
             f"Headline metric: {METRIC_TEXT.get(metric, metric)}{over}; lower is better. "
             "Each learned cell: mean over seeds (worst seed), episodes lost over all seeds. "
             "Bold: the best of the row.", "",
             "| " + " | ".join(header) + " |", "| " + " | ".join("---" for _ in header) + " |",
             *["| " + " | ".join(r) + " |" for r in rows], ""]
    if best:
        lines.append(_verdict_sentence(summary, best))
    return "\n".join(lines)


def _verdict_sentence(summary: dict[str, Any], recipe: str) -> str:
    conditions = [c["name"] for c in summary["conditions"]]
    scores = [recipe_score(summary, recipes(summary)[recipe], c) for c in conditions]
    lost, episodes = sum(s.lost for s in scores), sum(s.episodes for s in scores)
    v = verdicts(summary, recipe)
    text = (f"Best learned recipe: **`{recipe}`** ({len(recipes(summary)[recipe])} seeds), "
            f"{lost} of {episodes} episodes lost. Against the best analytic baseline of each "
            f"condition it is ahead on {_listing(v['beats baseline'], len(conditions))} and "
            f"behind on {_listing(v['behind baseline'], len(conditions))}")
    if v["beats mpc"] or v["behind mpc"]:
        text += (f"; against the MPC ahead on {_listing(v['beats mpc'], len(conditions))} "
                 f"and behind on {_listing(v['behind mpc'], len(conditions))}")
    return text + "."


def _listing(names: list[str], total: int) -> str:
    if not names:
        return f"none of the {total} conditions"
    return f"{len(names)} of {total} ({', '.join(names)})"


def load_summaries(results: Path = RESULTS) -> list[dict[str, Any]]:
    """The committed comparison summaries, in the registry's env order."""
    paths = [results / d / "summary.json" for d in ENV_DIRS.values()]
    return [json.loads(p.read_text()) for p in paths if p.exists()]


def answer_section(summaries: list[dict[str, Any]]) -> str:
    """The answer tables of every env."""
    return "\n\n".join(env_answer(s) for s in summaries)


def expectations(summaries: list[dict[str, Any]]) -> str:
    """The README's short version: one line per env, the same verdicts as the report."""
    lines = []
    for s in summaries:
        best = best_recipe(s)
        if best:
            lines.append(f"* **{TITLES.get(s['env_id'], s['env_id'])}**: "
                         + _verdict_sentence(s, best)[len("Best learned recipe: "):])
    return "\n".join(lines)


def write_reports(results: Path = RESULTS, doc: Path = ROOT / "docs" / "benchmarks.md",
                  readme: Path = ROOT / "README.md") -> None:
    """Rewrite the answer block of ``doc`` and the expectations block of ``readme``."""
    summaries = load_summaries(results)
    ANSWER.write(doc, answer_section(summaries))
    EXPECTATIONS.write(readme, expectations(summaries))
