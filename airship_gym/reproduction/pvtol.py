"""Reproduction of Zhu & Chen (2019), sec 3: Sims 1-3 and the coupling sweep (Figs. 6-25).

* Sim 1 -- circle ``R = 1, omega = 0.1``: ``zero-iid-lqr`` (Figs. 6-9) vs ``iid-lqr``
  (Figs. 10-13), plus the ``exact-iid-lqr`` and ``flatness`` baselines (not in the paper);
* Sim 2 -- maneuver to ``R = 1.2, omega = 0.2`` at 60 s, same four policies (Figs. 14-17, 19);
* Sim 3 -- the maneuver, ``iid-lqr`` vs ``min-norm`` (Figs. 20-23);
* eps sweep -- Sim 2's conditions with ``eps`` in {0.2, 0.4, 0.6, 0.8, 0.9} (Figs. 24-25), in
  both readings: (a) the controller redesigned for each ``eps``, (b) the controller fixed at
  the design ``eps = 0.5`` with only the plant changing (``model_epsilon``).

Every run goes through the shared evaluator (:func:`airship_gym.evaluation.evaluate`) and is
scored with the shared metrics over the whole episode and the steady-state windows.
"""

from __future__ import annotations

import os
from dataclasses import asdict, dataclass, field
from typing import Any

import numpy as np

from airship_gym.reproduction.report import (
    RunSpec,
    new_figure,
    progress_bar,
    run_baseline,
    save_figure,
    write_report,
)

ENV_ID = "airship_gym/PVTOLTrack-v0"
DEFAULT_OUT = os.path.join("results", "reproduce", "pvtol")
SIM_POLICIES = {
    "sim1": ("zero-iid-lqr", "iid-lqr", "exact-iid-lqr", "flatness"),
    "sim2": ("zero-iid-lqr", "iid-lqr", "exact-iid-lqr", "flatness"),
    "sim3": ("iid-lqr", "min-norm"),
}
SIM_TITLES = {
    "sim1": "Sim 1: circle R = 1, omega = 0.1 (Figs. 6-13, 18)",
    "sim2": "Sim 2: maneuver to R = 1.2, omega = 0.2 at the switch (Figs. 14-17, 19)",
    "sim3": "Sim 3: maneuver, iid-lqr vs min-norm (Figs. 20-23)",
}
TABLE_KEYS = ("rms_error_y", "max_error_y", "rms_error_z", "max_abs_phi")


@dataclass(frozen=True)
class PVTOLReproductionConfig:
    """What to run; the defaults are the paper's (120 s episodes, switch at 60 s)."""

    episode_duration: float = 120.0
    switch_time: float = 60.0
    epsilon: float = 0.5
    epsilons: tuple[float, ...] = (0.2, 0.4, 0.6, 0.8, 0.9)
    windows: tuple[tuple[float, float], ...] = ((20.0, 60.0), (80.0, 120.0))
    dt: float = 0.01
    sweep_policy: str = "iid-lqr"
    env_kwargs: dict[str, Any] = field(default_factory=dict)


def default_config() -> PVTOLReproductionConfig:
    return PVTOLReproductionConfig()


def window_key(window: tuple[float, float] | None) -> str:
    return "all" if window is None else f"[{window[0]:g},{window[1]:g})"


def run_specs(cfg: PVTOLReproductionConfig) -> list[RunSpec]:
    """Every episode the reproduction needs."""
    base = {"dt": cfg.dt, "episode_duration": cfg.episode_duration, "epsilon": cfg.epsilon,
            **cfg.env_kwargs}
    circle = {**base, "reference": "circle"}
    maneuver = {**base, "reference": "maneuver", "switch_time": cfg.switch_time}
    specs = [RunSpec("sim1", p, p, circle) for p in SIM_POLICIES["sim1"]]
    specs += [RunSpec("sim2", p, p, maneuver) for p in SIM_POLICIES["sim2"]]
    specs += [RunSpec("sim3", p, p, maneuver) for p in SIM_POLICIES["sim3"]]
    for eps in cfg.epsilons:
        plant = {**maneuver, "epsilon": eps}
        specs.append(RunSpec("sweep_redesigned", f"{eps:g}", cfg.sweep_policy, plant))
        specs.append(RunSpec("sweep_fixed_design", f"{eps:g}", cfg.sweep_policy, plant,
                             {"model_epsilon": cfg.epsilon}))
    return specs


def trace_of(record: Any) -> dict[str, np.ndarray]:
    """Time series of one recorded episode (samples after each step)."""
    infos = record.infos
    state = np.array([i["state"] for i in infos], dtype=float)
    ref = np.array([i["reference"] for i in infos], dtype=float)
    err = np.array([i["tracking_error"] for i in infos], dtype=float)
    return {"t": np.array([i["time"] for i in infos], dtype=float), "y": state[:, 0],
            "z": state[:, 2], "phi": state[:, 4], "y_d": ref[:, 0], "z_d": ref[:, 1],
            "e_y": err[:, 0], "e_z": err[:, 1]}


def run_one(spec: RunSpec, windows: tuple[tuple[float, float], ...]) -> dict[str, Any]:
    """Evaluate one spec; metrics per window and the trace."""
    import gymnasium as gym

    from airship_gym.evaluation import episode_metrics

    _, record = run_baseline(ENV_ID, spec.policy, spec.env_kwargs, spec.policy_kwargs)
    env = gym.make(ENV_ID, **spec.env_kwargs)
    try:
        metrics = {window_key(w): episode_metrics(env, record, w)
                   for w in (None, *windows)}
    finally:
        env.close()
    trace = trace_of(record)
    end_time = float(trace["t"][-1])
    for w, m in zip((None, *windows), metrics.values(), strict=True):
        m.pop("seed", None)
        m["lost"] = bool(record.terminated)  # left the error / roll envelope before the end
        m["end_time"] = end_time
        if w is not None and end_time < w[1] - 1e-9:  # window not fully simulated
            for k in ("rms_tracking_error", "max_tracking_error", "rms_error_y", "max_error_y",
                      "rms_error_z", "max_error_z", "max_abs_phi", "control_effort"):
                m[k] = float("nan")
    return {"spec": asdict(spec), "metrics": metrics, "trace": trace}


def lqr_gains(cfg: PVTOLReproductionConfig) -> dict[str, list[float]]:
    """The LQR gain eq (29) for the design eps and every swept eps (same Q, R)."""
    from baselines.pvtol_coordinates import lqr_design

    eps_all = sorted({cfg.epsilon, *cfg.epsilons})
    return {f"{e:g}": lqr_design(e).gain.tolist() for e in eps_all}


def run(cfg: PVTOLReproductionConfig, out_dir: str, progress: bool = True) -> dict[str, Any]:
    """Run everything, write figures, ``pvtol.md`` and ``pvtol.json`` into ``out_dir``."""
    import airship_gym  # noqa: F401  (registers the env)

    os.makedirs(out_dir, exist_ok=True)
    specs = run_specs(cfg)
    runs: dict[str, dict[str, dict[str, Any]]] = {}
    for spec in progress_bar(specs, "reproduce pvtol", "episode", enabled=progress):
        runs.setdefault(spec.group, {})[spec.label] = run_one(spec, cfg.windows)
    figures = write_figures(runs, out_dir)
    result = {
        "target": "pvtol",
        "paper": "Zhu & Chen, Acta Automatica Sinica 45(6), 2019",
        "config": asdict(cfg),
        "lqr_gains": lqr_gains(cfg),
        "results": {g: {label: {"policy": r["spec"]["policy"],
                                "policy_kwargs": r["spec"]["policy_kwargs"],
                                "epsilon": r["spec"]["env_kwargs"]["epsilon"],
                                "metrics": r["metrics"]}
                        for label, r in group.items()}
                    for g, group in runs.items()},
        "figures": figures,
        "out_dir": out_dir,
    }
    write_report(result, markdown(result), out_dir, "pvtol")
    return result


# ----------------------------------------------------------------------- tables
def _lost(m: dict[str, Any]) -> str:
    return f"{m['end_time']:.4g}" if m["lost"] or m["diverged"] else "-"


def markdown(result: dict[str, Any]) -> str:
    """The reproduction as markdown tables."""
    from airship_gym.output import markdown_table

    cfg = result["config"]
    wins = [window_key(tuple(w)) for w in cfg["windows"]]
    cols = [(k, w) for k in TABLE_KEYS for w in ("all", *wins)
            if not (k == "max_abs_phi" and w != "all")]
    header = ["policy", *[f"{k} {w}" for k, w in cols], "lost at t"]
    out = [f"# PVTOL reproduction ({result['paper']})", ""]
    out.append("LQR gain eq (29), Q = diag(10, 0.02, 0.02, 0.02), R = 1 "
               "(paper, eps = 0.5: [-3.1623, 5.3487, 8.7283, 12.3428]):")
    out.append("")
    out.append(markdown_table(["eps", "k1", "k2", "k3", "k4"],
                              [[e, *g] for e, g in result["lqr_gains"].items()], digits=5))
    res = result["results"]
    for sim in ("sim1", "sim2", "sim3"):
        if sim not in res:
            continue
        out += ["", f"## {SIM_TITLES[sim]}", ""]
        rows = [[label, *[r["metrics"][w][k] for k, w in cols], _lost(r["metrics"]["all"])]
                for label, r in res[sim].items()]
        out.append(markdown_table(header, rows, digits=3))
    for group, title in (("sweep_redesigned", "(a) controller redesigned for each eps"),
                         ("sweep_fixed_design",
                          f"(b) controller fixed at eps = {cfg['epsilon']:g}, plant eps varies")):
        if group not in res:
            continue
        out += ["", f"## eps sweep on Sim 2, {cfg['sweep_policy']}: {title} (Figs. 24-25)", ""]
        rows = [[label, *[r["metrics"][w][k] for k, w in cols], _lost(r["metrics"]["all"])]
                for label, r in res[group].items()]
        out.append(markdown_table(["eps", *header[1:]], rows, digits=3))
    out += ["", "Figures: " + ", ".join(os.path.basename(f) for f in result["figures"])]
    return "\n".join(out)


# ---------------------------------------------------------------------- figures
def write_figures(runs: dict[str, dict[str, dict[str, Any]]], out_dir: str) -> list[str]:
    """PNG figures like the paper's: errors, Y/Z tracks, the plane, phi; the eps sweep."""
    files: list[str] = []
    for sim in ("sim1", "sim2", "sim3"):
        group = runs.get(sim)
        if not group:
            continue
        traces = {label: r["trace"] for label, r in group.items()}
        first = next(iter(traces.values()))
        fig, ax = new_figure(3)
        for label, tr in traces.items():
            ax[0, 0].plot(tr["t"], tr["e_y"], label=label)
            ax[1, 0].plot(tr["t"], tr["e_z"], label=label)
            ax[2, 0].semilogy(tr["t"], np.maximum(np.abs(tr["e_y"]), 1e-12), label=label)
        for a, name in zip(ax[:, 0], ("e_y", "e_z", "|e_y| (log)"), strict=True):
            a.set_ylabel(name)
            a.grid(True)
        ax[2, 0].set_xlabel("t [s]")
        ax[0, 0].legend(fontsize=8)
        ax[0, 0].set_title(f"{sim}: tracking errors")
        save_figure(fig, os.path.join(out_dir, f"{sim}_errors.png"), files)

        fig, ax = new_figure(2)
        for i, key in enumerate(("y", "z")):
            ax[i, 0].plot(first["t"], first[f"{key}_d"], "k--", label="reference")
            for label, tr in traces.items():
                ax[i, 0].plot(tr["t"], tr[key], label=label)
            ax[i, 0].set_ylabel(key)
            ax[i, 0].grid(True)
        ax[1, 0].set_xlabel("t [s]")
        ax[0, 0].legend(fontsize=8)
        ax[0, 0].set_title(f"{sim}: Y and Z tracks vs reference")
        save_figure(fig, os.path.join(out_dir, f"{sim}_tracks.png"), files)

        fig, ax = new_figure(1, 1, (6.0, 6.0))
        ax[0, 0].plot(first["y_d"], first["z_d"], "k--", label="reference")
        for label, tr in traces.items():
            ax[0, 0].plot(tr["y"], tr["z"], label=label)
        ax[0, 0].set_xlabel("y")
        ax[0, 0].set_ylabel("z")
        ax[0, 0].set_aspect("equal", adjustable="datalim")
        ax[0, 0].grid(True)
        ax[0, 0].legend(fontsize=8)
        ax[0, 0].set_title(f"{sim}: trajectory in the plane")
        save_figure(fig, os.path.join(out_dir, f"{sim}_plane.png"), files)

        fig, ax = new_figure(1, 1, (8.0, 3.5))
        for label, tr in traces.items():
            ax[0, 0].plot(tr["t"], tr["phi"], label=label)
        ax[0, 0].set_xlabel("t [s]")
        ax[0, 0].set_ylabel("phi [rad]")
        ax[0, 0].grid(True)
        ax[0, 0].legend(fontsize=8)
        ax[0, 0].set_title(f"{sim}: roll angle")
        save_figure(fig, os.path.join(out_dir, f"{sim}_phi.png"), files)

    sweeps = [g for g in ("sweep_redesigned", "sweep_fixed_design") if runs.get(g)]
    if sweeps:
        for key, ylabel in (("y", "y"), ("phi", "phi [rad]")):
            fig, ax = new_figure(len(sweeps), 1, (8.0, 3.5 * len(sweeps)))
            for i, g in enumerate(sweeps):
                traces = {label: r["trace"] for label, r in runs[g].items()}
                if key == "y":
                    first = next(iter(traces.values()))
                    ax[i, 0].plot(first["t"], first["y_d"], "k--", label="reference")
                for label, tr in traces.items():
                    ax[i, 0].plot(tr["t"], tr[key], label=f"eps = {label}")
                ax[i, 0].set_ylabel(ylabel)
                ax[i, 0].grid(True)
                ax[i, 0].legend(fontsize=8)
                ax[i, 0].set_title(g.replace("_", " "))
            ax[-1, 0].set_xlabel("t [s]")
            save_figure(fig, os.path.join(out_dir, f"eps_sweep_{key}.png"), files)
    return files
