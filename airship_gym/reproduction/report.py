"""Plumbing shared by the reproduction targets: episodes, progress, figures, report files.

Every target lists its episodes as :class:`RunSpec`, runs them through :func:`run_baseline`
(the shared evaluator) behind a :func:`progress_bar` on stderr, draws headless figures with
:func:`new_figure` / :func:`save_figure` and writes ``<target>.json`` and ``<target>.md`` with
:func:`write_report`.
"""

from __future__ import annotations

import json
import os
from collections.abc import Iterable
from dataclasses import dataclass, field
from typing import Any

from airship_gym.evaluation import EpisodeRecord


@dataclass
class RunSpec:
    """One episode: a policy on one env configuration."""

    group: str
    label: str
    policy: str
    env_kwargs: dict[str, Any]
    policy_kwargs: dict[str, Any] = field(default_factory=dict)


def run_baseline(
    env_id: str, policy: str, env_kwargs: dict[str, Any],
    policy_kwargs: dict[str, Any] | None = None,
) -> tuple[dict[str, Any], EpisodeRecord]:
    """One episode (seed 0) of baseline ``policy``: its shared metrics and its record."""
    from airship_gym.evaluation import evaluate
    from baselines import make_baseline

    res = evaluate(env_id, lambda env: make_baseline(policy, env, **(policy_kwargs or {})),
                   env_kwargs=env_kwargs, keep_records=True)
    return res["episodes"][0], res["records"][0]


def progress_bar(items: Iterable[Any], desc: str, unit: str, enabled: bool = True) -> Iterable[Any]:
    """``items`` wrapped in a tqdm bar on stderr (plain ``items`` without tqdm)."""
    try:  # tqdm comes with the ``train`` extra; without it, no progress bar
        from tqdm import tqdm
    except ImportError:  # pragma: no cover
        return items
    return tqdm(items, desc=desc, unit=unit, disable=not enabled)


def new_figure(rows: int, cols: int = 1, size: tuple[float, float] = (8.0, 6.0)) -> Any:
    """A headless (Agg) figure and its ``(rows, cols)`` array of axes."""
    from matplotlib.backends.backend_agg import FigureCanvasAgg
    from matplotlib.figure import Figure

    fig = Figure(figsize=size)
    FigureCanvasAgg(fig)
    return fig, fig.subplots(rows, cols, squeeze=False)


def save_figure(fig: Any, path: str, files: list[str]) -> None:
    """Lay out ``fig``, write it as a PNG to ``path`` and append ``path`` to ``files``."""
    fig.tight_layout()
    fig.savefig(path, dpi=100)
    files.append(path)


def write_report(result: dict[str, Any], text: str, out_dir: str, target: str) -> None:
    """Write ``<target>.json`` (``result``, NaN -> null) and ``<target>.md`` (``text``)."""
    from airship_gym.output import to_jsonable

    with open(os.path.join(out_dir, f"{target}.json"), "w") as fh:
        json.dump(to_jsonable(result), fh, indent=2, allow_nan=False)
    with open(os.path.join(out_dir, f"{target}.md"), "w") as fh:
        fh.write(text + "\n")
