"""Compare baselines and trained models on an evaluation suite, with one evaluator.

Every (policy, condition) pair plays the condition's seeds through
:func:`airship_gym.evaluation.run_episode` / :func:`~airship_gym.evaluation.episode_metrics`
-- a baseline built by :func:`baselines.make_baseline`, a model by
:func:`airship_gym.models.load_model_policy`, both with the condition's ``baseline_kwargs`` --
and is summarized by the env's headline metric (:mod:`airship_gym.suites`): mean ± std over
seeds, failure rate (episodes lost before the end) and CVaR 10 % (mean of the worst 10 %).

:func:`write_outputs` writes, atomically: ``episodes.csv`` / ``episodes.json`` (every episode,
every metric), ``summary.json``, ``table.md`` and the plots ``trajectories_<condition>.png``
(each policy over the reference, first seed), ``metric_by_condition.png`` and, when a model
directory holds a ``learning_curve.csv``, ``learning_curves.png``.
"""

from __future__ import annotations

import csv
import io
import json
import sys
from collections.abc import Sequence
from concurrent.futures import ProcessPoolExecutor, as_completed
from dataclasses import asdict, dataclass
from pathlib import Path
from typing import Any

import gymnasium as gym
import numpy as np

from airship_gym.evaluation import EpisodeRecord, episode_metrics, run_episode
from airship_gym.metrics import cvar
from airship_gym.output import atomic_path, atomic_write_json, atomic_write_text
from airship_gym.registry import ENVS, load
from airship_gym.suites import Condition, Headline, headline

CVAR_ALPHA = 0.1
MAX_TRAJECTORY_POINTS = 2000
LEARNING_CURVE_FILE = "learning_curve.csv"
"""Written by ``airship-gym train`` in a run directory: eval timesteps -> headline metric."""


@dataclass(frozen=True)
class PolicySpec:
    """A table row: ``label`` and a baseline name or a model path (``kind``)."""

    label: str
    kind: str  # "baseline" | "model"
    target: str

    @classmethod
    def baseline(cls, name: str) -> PolicySpec:
        return cls(name, "baseline", name)

    @classmethod
    def model(cls, text: str) -> PolicySpec:
        """``PATH`` or ``LABEL=PATH``; the default label is the run directory's name."""
        label, sep, path = text.partition("=")
        if not sep:
            path = text
            p = Path(text)
            label = p.name if p.is_dir() else (p.parent.name if p.stem == "model" else p.stem)
        return cls(label, "model", path)


def score_episode(
    env: gym.Env, record: EpisodeRecord, window: tuple[float, float] | None = None
) -> dict[str, Any]:
    """The shared metrics of an episode (:func:`airship_gym.evaluation.episode_metrics`)."""
    return episode_metrics(env, record, window)


def make_policy(spec: PolicySpec, env: gym.Env, options: dict[str, Any]) -> Any:
    """Build the policy of ``spec`` for ``env`` with the condition's baseline options."""
    if spec.kind == "baseline":
        from baselines import make_baseline

        return make_baseline(spec.target, env, **options)
    from airship_gym.models import load_model_policy

    return load_model_policy(spec.target, env, **options)


def trajectory(env: gym.Env, record: EpisodeRecord) -> dict[str, list[float]] | None:
    """Actual and reference path of an episode for plotting (``None`` if the env has none):
    the function its registry record names (PVTOL: ``(y, z)`` over ``(y_d, z_d)``; airship:
    glide angle over its target, vs time)."""
    infos = record.infos
    env_id = getattr(getattr(env, "spec", None), "id", None)
    target = ENVS[env_id].trajectory if env_id in ENVS else None
    if not infos or target is None:
        return None
    actual, ref, labels, equal = load(target)(infos)
    step = max(1, len(infos) // MAX_TRAJECTORY_POINTS)
    return {
        "x": actual[::step, 0].tolist(), "y": actual[::step, 1].tolist(),
        "ref_x": ref[::step, 0].tolist(), "ref_y": ref[::step, 1].tolist(),
        "labels": list(labels), "equal_aspect": equal,
    }


def evaluate_condition(
    env_id: str,
    spec: PolicySpec,
    condition: Condition,
    max_episodes: int | None = None,
    episode_cache: Path | None = None,
) -> tuple[list[dict[str, Any]], dict[str, list[float]] | None]:
    """Play ``condition``'s seeds with ``spec``; per-episode rows and the first trajectory.

    With ``episode_cache`` every finished episode is stored there as it ends
    (:func:`_episode_file`) and a stored one is not played again: a cut condition resumes
    at its first unfinished seed (an MPC's condition can take hours). The env and the policy
    are built only if some seed is left to play.
    """
    try:
        import torch

        torch.set_num_threads(1)
    except ImportError:  # pragma: no cover - baselines-only install
        pass
    seeds = condition.seeds[:max_episodes] if max_episodes else condition.seeds
    env_kwargs = dict(condition.env_kwargs)
    if spec.kind == "model":
        from airship_gym.models import policy_env_kwargs

        env_kwargs = policy_env_kwargs(spec.target, env_id, env_kwargs)
    rows, traj = [], None
    env = policy = None
    try:
        for i, seed in enumerate(seeds):
            path = (None if episode_cache is None
                    else _episode_file(episode_cache, env_id, spec, condition, int(seed)))
            stored = _read_cached(path)
            if stored is not None:
                row, episode_traj = stored
            else:
                if env is None:
                    env = gym.make(env_id, **env_kwargs)
                    policy = make_policy(spec, env, dict(condition.baseline_kwargs))
                rec = run_episode(env, policy, seed=int(seed), deterministic=True)
                row = {"policy": spec.label, "condition": condition.name,
                       **score_episode(env, rec, condition.window), "steps": len(rec.actions)}
                episode_traj = trajectory(env, rec) if i == 0 else None
                if path is not None:
                    atomic_write_json(path, {"rows": [row], "trajectory": episode_traj})
            rows.append(row)
            if i == 0:
                traj = episode_traj
    finally:
        if env is not None:
            env.close()
    return rows, traj


def _cache_key(env_id: str, spec: PolicySpec, condition: Condition, extra: Any) -> str:
    """Hash of what a cached result depends on; a model's file stamp is in the key."""
    import hashlib

    stamp = None
    if spec.kind == "model":
        from airship_gym.models import resolve_model_path

        st = resolve_model_path(spec.target).stat()
        stamp = (st.st_size, st.st_mtime_ns)
    key = json.dumps([env_id, asdict(spec), asdict(condition), extra, stamp], default=str)
    return hashlib.sha1(key.encode()).hexdigest()[:16]


def _cache_file(cache_dir: Path, env_id: str, spec: PolicySpec, condition: Condition,
                episodes: int | None) -> Path:
    """Cache entry of one (policy, condition) evaluation."""
    return cache_dir / f"{_cache_key(env_id, spec, condition, episodes)}.json"


def _episode_file(cache_dir: Path, env_id: str, spec: PolicySpec, condition: Condition,
                  seed: int) -> Path:
    """Cache entry of one finished episode (seed) of a (policy, condition) evaluation."""
    return cache_dir / f"{_cache_key(env_id, spec, condition, ['seed', seed])}.json"


def _read_cached(path: Path | None) -> tuple[Any, Any] | None:
    """``(rows or row, trajectory)`` of a cache entry; None if absent or unreadable."""
    if path is None or not path.is_file():
        return None
    try:
        data = json.loads(path.read_text(encoding="utf-8"))
        rows = data["rows"]
        return (rows[0] if len(rows) == 1 else rows), data["trajectory"]
    except (OSError, ValueError, KeyError, IndexError):
        return None


EPISODE_CACHE = "episodes"
"""Subdirectory of a comparison cache holding its finished episodes."""


def _evaluate_cached(env_id: str, spec: PolicySpec, condition: Condition,
                     episodes: int | None, cache_dir: Path | None):
    if cache_dir is None:
        return evaluate_condition(env_id, spec, condition, episodes)
    path = _cache_file(cache_dir, env_id, spec, condition, episodes)
    if path.is_file():
        try:
            data = json.loads(path.read_text(encoding="utf-8"))
            return data["rows"], data["trajectory"]
        except (OSError, ValueError, KeyError):
            pass
    rows, traj = evaluate_condition(env_id, spec, condition, episodes,
                                    episode_cache=cache_dir / EPISODE_CACHE)
    atomic_write_json(path, {"rows": rows, "trajectory": traj})
    return rows, traj


def summarize(rows: list[dict[str, Any]], head: Headline) -> dict[str, Any]:
    """Headline statistics of one (policy, condition) cell."""
    values = np.array([r[head.metric] for r in rows], dtype=float)
    return {
        "episodes": len(rows),
        "mean": float(np.mean(values)),
        "std": float(np.std(values)),
        "failure_rate": float(np.mean([bool(r.get(head.failure, False)) for r in rows])),
        "cvar10": cvar(values, CVAR_ALPHA, "high" if head.lower_is_better else "low"),
        "episode_return": float(np.mean([r["episode_return"] for r in rows])),
    }


def compare(
    env_id: str,
    policies: Sequence[PolicySpec],
    conditions: Sequence[Condition],
    episodes: int | None = None,
    jobs: int = 1,
    progress: bool = True,
    suite_name: str = "",
    cache_dir: str | Path | None = None,
) -> dict[str, Any]:
    """Evaluate every policy on every condition; rows, summaries and trajectories.

    With ``cache_dir`` each (policy, condition) result is stored there and reused by a later
    call with the same policy file, condition and episode count, and so is each finished
    episode (a cut comparison resumes, within a condition too).
    """
    import airship_gym  # noqa: F401  (registers the envs)

    if not policies:
        raise ValueError("nothing to compare: give --models and/or --baselines")
    labels = [p.label for p in policies]
    if len(set(labels)) != len(labels):
        raise ValueError(f"policy labels must be unique, got {labels}")
    for p in policies:  # fail fast on a bad model path, before any episode runs
        if p.kind == "model":
            from airship_gym.models import resolve_model_path

            resolve_model_path(p.target)
    head = headline(env_id)
    cache = Path(cache_dir) if cache_dir is not None else None
    tasks = [(p, c) for p in policies for c in conditions]
    n_eps = sum(len(c.seeds[:episodes] if episodes else c.seeds) for _, c in tasks)
    results: dict[tuple[str, str], tuple[list[dict[str, Any]], Any]] = {}
    from tqdm.auto import tqdm

    with tqdm(total=n_eps, desc=f"compare {env_id}", unit="ep", file=sys.stderr,
              disable=not progress) as bar:
        if jobs <= 1:
            for p, c in tasks:
                results[(p.label, c.name)] = _evaluate_cached(env_id, p, c, episodes, cache)
                bar.update(len(results[(p.label, c.name)][0]))
        else:
            import multiprocessing as mp

            with ProcessPoolExecutor(jobs, mp_context=mp.get_context("spawn")) as pool:
                futures = {pool.submit(_evaluate_cached, env_id, p, c, episodes, cache): (p, c)
                           for p, c in tasks}
                for fut in as_completed(futures):
                    p, c = futures[fut]
                    results[(p.label, c.name)] = fut.result()
                    bar.update(len(results[(p.label, c.name)][0]))
    rows = [r for p, c in tasks for r in results[(p.label, c.name)][0]]
    summary = {p.label: {c.name: summarize(results[(p.label, c.name)][0], head)
                         for c in conditions} for p in policies}
    trajectories = {c.name: {p.label: results[(p.label, c.name)][1] for p in policies}
                    for c in conditions}
    return {
        "env_id": env_id,
        "suite": suite_name,
        "headline": asdict(head),
        "conditions": [asdict(c) for c in conditions],
        "policies": [asdict(p) for p in policies],
        "summary": summary,
        "episodes": rows,
        "trajectories": trajectories,
    }


# --------------------------------------------------------------------------- tables
def _best_labels(result: dict[str, Any], condition: str) -> set[str]:
    cells = {label: s[condition] for label, s in result["summary"].items()}
    sign = 1.0 if result["headline"]["lower_is_better"] else -1.0
    best = min((c["failure_rate"], sign * c["mean"]) for c in cells.values())
    return {label for label, c in cells.items() if (c["failure_rate"], sign * c["mean"]) == best}


def markdown_tables(result: dict[str, Any], digits: int = 3) -> str:
    """Three tables (rows = policies, columns = conditions): mean ± std, failure, CVaR 10 %.

    The best cell of each column (fewest failures, then best mean) is bold.
    """
    from airship_gym.output import markdown_table

    metric = result["headline"]["metric"]
    conds = [c["name"] for c in result["conditions"]]
    best = {c: _best_labels(result, c) for c in conds}
    labels = list(result["summary"])

    def table(cell) -> str:
        return markdown_table(["policy", *conds],
                              [[lab, *[cell(lab, c) for c in conds]] for lab in labels])

    def mean_std(lab: str, c: str) -> str:
        s = result["summary"][lab][c]
        text = f"{s['mean']:.{digits}g} ± {s['std']:.2g}"
        return f"**{text}**" if lab in best[c] else text

    def fail(lab: str, c: str) -> str:
        s = result["summary"][lab][c]
        return f"{round(s['failure_rate'] * s['episodes'])}/{s['episodes']}"

    def tail(lab: str, c: str) -> str:
        return f"{result['summary'][lab][c]['cvar10']:.{digits}g}"

    windows = sorted({tuple(c["window"]) for c in result["conditions"] if c.get("window")})
    spans = ", ".join(f"[{a:g}, {b:g}) s" for a, b in windows)
    wtext = f", error window {spans}" if windows else ""
    return "\n\n".join([
        f"**{metric}** (mean ± std over seeds{wtext}; bold: best of the column)\n\n"
        + table(mean_std),
        "**failures** (episodes lost before the end / episodes)\n\n" + table(fail),
        f"**CVaR 10 % of {metric}** (mean of the worst 10 % of episodes)\n\n" + table(tail),
    ])


def _csv_text(rows: list[dict[str, Any]]) -> str:
    fields: list[str] = []
    for r in rows:
        fields += [k for k in r if k not in fields]
    buf = io.StringIO()
    writer = csv.DictWriter(buf, fieldnames=fields)
    writer.writeheader()
    for r in rows:
        writer.writerow({k: json.dumps(v) if isinstance(v, (list, tuple)) else v
                         for k, v in r.items()})
    return buf.getvalue()


# --------------------------------------------------------------------------- plots
def _save_fig(fig: Any, path: Path) -> None:
    import matplotlib.pyplot as plt

    with atomic_path(path) as tmp:
        fig.savefig(tmp, dpi=110, bbox_inches="tight")
    plt.close(fig)


def plot_trajectories(result: dict[str, Any], out_dir: Path) -> list[Path]:
    """One figure per condition: each policy's path (first seed) over the reference."""
    import matplotlib

    matplotlib.use("Agg")
    import matplotlib.pyplot as plt

    paths = []
    for cond, by_policy in result["trajectories"].items():
        trajs = {k: v for k, v in by_policy.items() if v}
        if not trajs:
            continue
        fig, ax = plt.subplots(figsize=(5.5, 5))
        ref = next(iter(trajs.values()))
        ax.plot(ref["ref_x"], ref["ref_y"], "k--", lw=1.5, label="reference")
        for label, t in trajs.items():
            ax.plot(t["x"], t["y"], lw=1, label=label)
        ax.set_xlabel(ref["labels"][0])
        ax.set_ylabel(ref["labels"][1])
        ax.set_title(f"{result['env_id']} — {cond}")
        if ref.get("equal_aspect", True):
            ax.set_aspect("equal", adjustable="datalim")
        ax.legend(fontsize=7, loc="best")
        path = out_dir / f"trajectories_{cond}.png"
        _save_fig(fig, path)
        paths.append(path)
    return paths


def plot_metric_bars(result: dict[str, Any], out_dir: Path) -> Path:
    """Grouped bars of the headline metric per condition (hatched: some episodes failed)."""
    import matplotlib

    matplotlib.use("Agg")
    import matplotlib.pyplot as plt

    conds = [c["name"] for c in result["conditions"]]
    labels = list(result["summary"])
    width = 0.8 / max(len(labels), 1)
    fig, ax = plt.subplots(figsize=(max(6, 1.2 * len(conds) * max(1, len(labels) / 3)), 4))
    x = np.arange(len(conds))
    for i, lab in enumerate(labels):
        cells = [result["summary"][lab][c] for c in conds]
        bars = ax.bar(x + i * width - 0.4 + width / 2, [c["mean"] for c in cells], width,
                      yerr=[c["std"] for c in cells], label=lab, capsize=2)
        for bar, cell in zip(bars, cells, strict=True):
            if cell["failure_rate"] > 0:
                bar.set_hatch("//")
    ax.set_xticks(x, conds, rotation=20)
    metric = result["headline"]["metric"]
    if result["headline"]["lower_is_better"] and all(
        s[c]["mean"] > 0 for s in result["summary"].values() for c in conds
    ):
        ax.set_yscale("log")
    ax.set_ylabel(metric)
    ax.set_title(f"{result['env_id']}: {metric} per condition (hatched: failures)")
    ax.legend(fontsize=7, ncol=2)
    path = out_dir / "metric_by_condition.png"
    _save_fig(fig, path)
    return path


def read_learning_curve(path: str | Path) -> list[dict[str, float]]:
    """Rows of a ``learning_curve.csv`` as floats (empty list when absent)."""
    if not Path(path).is_file():
        return []
    with open(path, newline="", encoding="utf-8") as fh:
        return [{k: float(v) for k, v in row.items()} for row in csv.DictReader(fh)]


def learning_curve_files(result: dict[str, Any]) -> dict[str, Path]:
    """``learning_curve.csv`` of each model row whose run directory has one."""
    out = {}
    for p in result["policies"]:
        if p["kind"] != "model":
            continue
        target = Path(p["target"])
        run_dir = target if target.is_dir() else target.parent
        for d in (run_dir, run_dir.parent):
            if (d / LEARNING_CURVE_FILE).is_file():
                out[p["label"]] = d / LEARNING_CURVE_FILE
                break
    return out


def plot_learning_curves(result: dict[str, Any], out_dir: Path) -> Path | None:
    """Timesteps -> eval headline metric of each model, baselines' nominal value dashed."""
    curves = learning_curve_files(result)
    if not curves:
        return None
    import matplotlib

    matplotlib.use("Agg")
    import matplotlib.pyplot as plt

    fig, ax = plt.subplots(figsize=(6.5, 4))
    for label, path in curves.items():
        rows = read_learning_curve(path)
        if rows:
            ax.plot([r["timesteps"] for r in rows], [r["metric"] for r in rows], marker=".",
                    label=label)
    baselines = [p["label"] for p in result["policies"] if p["kind"] == "baseline"]
    if baselines and "nominal" in result["summary"][baselines[0]]:
        best = min(baselines, key=lambda b: (result["summary"][b]["nominal"]["failure_rate"],
                                             result["summary"][b]["nominal"]["mean"]))
        ax.axhline(result["summary"][best]["nominal"]["mean"], ls="--", color="gray",
                   label=f"{best} (best baseline, nominal)")
    metric = result["headline"]["metric"]
    if result["headline"]["lower_is_better"]:
        ax.set_yscale("log")
    ax.set_xlabel("timesteps")
    ax.set_ylabel(f"eval {metric}")
    ax.set_title("learning curves (eval on the training env's eval seeds)")
    ax.legend(fontsize=7)
    path = out_dir / "learning_curves.png"
    _save_fig(fig, path)
    return path


def write_outputs(result: dict[str, Any], out_dir: str | Path, plots: bool = True) -> list[Path]:
    """Write episodes (CSV, JSON), summary JSON, markdown table and plots into ``out_dir``."""
    out = Path(out_dir)
    out.mkdir(parents=True, exist_ok=True)
    written = [out / "episodes.csv", out / "episodes.json", out / "summary.json", out / "table.md"]
    atomic_write_text(written[0], _csv_text(result["episodes"]))
    atomic_write_json(written[1], result["episodes"])
    atomic_write_json(written[2], {k: v for k, v in result.items()
                                   if k not in ("episodes", "trajectories")})
    atomic_write_text(written[3], markdown_tables(result) + "\n")
    if plots:
        written += plot_trajectories(result, out)
        written.append(plot_metric_bars(result, out))
        lc = plot_learning_curves(result, out)
        if lc is not None:
            written.append(lc)
    return written
