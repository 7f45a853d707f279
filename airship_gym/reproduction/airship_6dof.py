"""6-DOF section of ``airship-gym reproduce airship`` (Liu, Wu & Hu 2010, sections 2 and 4).

Two runs, both through the shared evaluator (:func:`airship_gym.evaluation.run_episode`) and
scored with the shared metrics:

* **Planar consistency** -- section 4's glide (xi = 20, -20, 30, -30 deg at 2 m/s) flown by
  the 6-DOF model (``airship_gym/Airship6DOF-v0`` with every heading 0, baseline
  ``pd-heading``) and by the planar eq (35-38) model (``airship_gym/AirshipGlide-v0``,
  baseline ``planned-transition``, the same longitudinal law). The end-of-segment values must
  agree: the right-hand sides are equal to round-off, so what is left is RK4's
  coordinate-dependent truncation error (R integrated as a matrix vs theta as an angle).
* **3-D run with turns** -- the default env (a +30 deg heading change at each switch) with
  ``pd-heading``, in still air and in a 3-D wind with gusts; figures of the path (top view
  and profile), the attitude (RPY) and the internal masses against time.
"""

from __future__ import annotations

import math
from pathlib import Path
from typing import Any

import gymnasium as gym
import numpy as np

SIXDOF_ID = "airship_gym/Airship6DOF-v0"
GLIDE_ID = "airship_gym/AirshipGlide-v0"
END_KEYS = ("theta_deg", "u", "w", "r_y1", "m_q", "glide_angle_deg", "airspeed", "b1", "b3")
WINDY = {"wind_speed": 0.5, "wind_angle_deg": 170.0, "wind_heading_deg": 60.0,
         "gust_intensity": 0.1}
"""The wind of the second 3-D run: 0.5 m/s moving toward azimuth 240 deg, 10 deg below the
horizontal (170 deg in the vertical plane of azimuth 60 deg, :mod:`airship_gym.wind`), plus
Dryden gusts of 0.1 m/s on all three axes."""
METRIC_KEYS = ("final_glide_angle_error_deg", "final_speed_error", "final_heading_error_deg",
               "rms_path_deviation", "max_path_deviation", "rms_lateral_deviation",
               "rms_heading_error_deg", "max_abs_roll_deg", "control_effort", "episode_return")


def _run(env_id: str, policy: str, env_kwargs: dict[str, Any]) -> tuple[Any, dict, Any]:
    from airship_gym.evaluation import episode_metrics, run_episode
    from baselines import make_baseline

    env = gym.make(env_id, **env_kwargs)
    rec = run_episode(env, make_baseline(policy, env), seed=0)
    return rec, episode_metrics(env, rec), env.unwrapped


def _segment_end_values(rec: Any, env: Any, sixdof: bool) -> list[dict[str, float]]:
    """:data:`END_KEYS` at each segment's end (the last sample with t <= end)."""
    times = np.array([i["time"] for i in rec.infos])
    out = []
    for seg in env.schedule.segments:
        k = int(np.flatnonzero(times <= seg.end_time + 1e-9)[-1])
        info, s = rec.infos[k], rec.infos[k]["state"]
        if sixdof:  # transformed 6-DOF state
            vals = (info["pitch_deg"], s[12], s[14], s[18], s[24], s[9], s[11])
        else:  # planar transformed state
            vals = (math.degrees(s[0]), s[2], s[3], s[4], s[8], s[10], s[11])
        theta, u, w, r1, mq, b1, b3 = vals
        out.append({"theta_deg": theta, "u": u, "w": w, "r_y1": r1, "m_q": mq,
                    "glide_angle_deg": info["glide_angle_deg"], "airspeed": info["airspeed"],
                    "b1": b1, "b3": b3})
    return out


def planar_consistency(segment_duration: float) -> dict[str, Any]:
    """Section 4's glide in both models; end-of-segment values and their differences."""
    kw = {"segment_duration": segment_duration}
    rec6, m6, env6 = _run(SIXDOF_ID, "pd-heading", {**kw, "headings_deg": (0.0,) * 4})
    recg, mg, envg = _run(GLIDE_ID, "planned-transition", kw)
    end6, endg = _segment_end_values(rec6, env6, True), _segment_end_values(recg, envg, False)
    diff = {k: max(abs(a[k] - b[k]) for a, b in zip(end6, endg, strict=True)) for k in END_KEYS}
    S6 = np.array([i["state"] for i in rec6.infos])
    Sg = np.array([i["state"] for i in recg.infos])
    traj = float(np.max(np.abs(S6[:, [16, 12, 14, 18, 24]] - Sg[:, [1, 2, 3, 4, 8]])))
    lateral = float(np.max(np.abs(S6[:, [10, 13, 15, 17, 19, 22]])))
    return {"segment_duration": segment_duration, "sixdof_end": end6, "planar_end": endg,
            "max_end_difference": diff, "max_end_difference_overall": max(diff.values()),
            "max_state_difference_over_episode": traj, "max_lateral_state": lateral,
            "metrics_sixdof": {k: m6[k] for k in METRIC_KEYS[:2]},
            "metrics_planar": {k: mg[k] for k in METRIC_KEYS[:2]}}


def _figures(rec: Any, env: Any, out_dir: Path, tag: str) -> list[str]:
    from airship_gym.render.figures import agg_figure

    infos = rec.infos
    t = np.array([i["time"] for i in infos])
    S = np.array([i["state"] for i in infos])
    ctrl = np.array([i["control"] for i in infos])
    v = np.array(env.schedule.vertices)
    names = []

    fig = agg_figure(960, 400)
    ax_top, ax_side = fig.subplots(1, 2)
    ax_top.plot(v[:, 1], v[:, 0], "k--", lw=1, label="desired")
    ax_top.plot(S[:, 10], S[:, 9], "b-", lw=1.2, label="flown")
    ax_top.set(xlabel="b2 east [m]", ylabel="b1 north [m]", title="top view")
    ax_top.set_aspect("equal", adjustable="datalim")
    ax_top.legend(fontsize=8)
    along_v = np.concatenate([[0.0], np.cumsum(np.hypot(*np.diff(v[:, :2], axis=0).T))])
    along_f = np.concatenate([[0.0], np.cumsum(np.hypot(*np.diff(S[:, 9:11], axis=0).T))])
    ax_side.plot(along_v, -v[:, 2], "k--", lw=1)
    ax_side.plot(along_f, -S[:, 11], "b-", lw=1.2)
    ax_side.set(xlabel="horizontal distance flown [m]", ylabel="altitude -b3 [m]",
                title="profile")
    fig.tight_layout()
    names.append(f"sixdof_{tag}_path.png")
    fig.savefig(out_dir / names[-1])

    fig = agg_figure(960, 360)
    ax = fig.subplots()
    for key, label in (("roll_deg", "phi"), ("pitch_deg", "theta"), ("heading_deg", "psi")):
        ax.plot(t, [i[key] for i in infos], label=label)
    ax.plot(t, [i["target_heading_deg"] for i in infos], "k:", lw=1, label="psi target")
    ax.set(xlabel="t [s]", ylabel="[deg]", title="attitude (RPY)")
    ax.legend(fontsize=8, ncol=4)
    fig.tight_layout()
    names.append(f"sixdof_{tag}_attitude.png")
    fig.savefig(out_dir / names[-1])

    fig = agg_figure(960, 480)
    a1, a2 = fig.subplots(2, 1, sharex=True)
    a1.plot(t, S[:, 18], label="r_y1 [m]")
    a1.plot(t, S[:, 19], label="r_y2 [m]")
    a1.plot(t, np.degrees(ctrl[:, env.ballast_axes + 2]), label="rudder delta_r [deg]")
    a1.legend(fontsize=8)
    a1.set_title("ballast, rudder")
    a2.plot(t, S[:, 24], "g", label="m_q [kg]")
    a2.set(xlabel="t [s]", ylabel="m_q [kg]", title="balloonet")
    fig.tight_layout()
    names.append(f"sixdof_{tag}_internal.png")
    fig.savefig(out_dir / names[-1])
    return names


def turning_runs(out_dir: Path, segment_duration: float) -> dict[str, Any]:
    """The default 3-D path with turns, in still air and in :data:`WINDY`, with figures."""
    out: dict[str, Any] = {}
    for tag, extra in (("still_air", {}), ("wind", WINDY)):
        kw = {"segment_duration": segment_duration, **extra}
        rec, m, env = _run(SIXDOF_ID, "pd-heading", kw)
        out[tag] = {"env_kwargs": kw, "metrics": {k: m[k] for k in METRIC_KEYS},
                    "truncated": rec.truncated, "diverged": m["diverged"],
                    "figures": _figures(rec, env, out_dir, tag)}
    return out


def _fmt(v: Any) -> str:
    if isinstance(v, list):
        return "[" + ", ".join(f"{x:.3g}" for x in v) + "]"
    return f"{v:.4g}" if isinstance(v, float) else str(v)


def markdown(result: dict[str, Any]) -> str:
    c = result["planar_consistency"]
    lines = [
        "## 6-DOF model",
        "",
        "### Longitudinal glide: 6-DOF vs planar model (section 4's path, headings 0)",
        "",
        f"Segment duration {c['segment_duration']:g} s; 6-DOF ``pd-heading`` vs planar "
        "``planned-transition`` (same longitudinal law). End-of-segment values (6-DOF):",
        "",
        "| segment | " + " | ".join(END_KEYS) + " |",
        "|---" * (len(END_KEYS) + 1) + "|",
    ]
    for i, row in enumerate(c["sixdof_end"]):
        lines.append(f"| {i} | " + " | ".join(f"{row[k]:.6g}" for k in END_KEYS) + " |")
    lines += [
        "| max abs diff vs planar | "
        + " | ".join(f"{c['max_end_difference'][k]:.2e}" for k in END_KEYS) + " |",
        "",
        f"Largest end-of-segment difference: {c['max_end_difference_overall']:.2e}; largest "
        f"state difference over the episode: {c['max_state_difference_over_episode']:.2e} "
        "(RK4's coordinate-dependent truncation error; the rhs agree to round-off); largest "
        f"lateral state: {c['max_lateral_state']:.1e}.",
        "",
        "### 3-D path with a +30 deg turn at each switch (``pd-heading``)",
        "",
        "| metric | still air | 3-D wind + gusts |",
        "|---|---|---|",
    ]
    runs = result["turning"]
    for k in METRIC_KEYS:
        lines.append(f"| {k} | {_fmt(runs['still_air']['metrics'][k])} | "
                     f"{_fmt(runs['wind']['metrics'][k])} |")
    lines += ["", "Wind run: " + ", ".join(f"{k}={v}" for k, v in WINDY.items()), ""]
    for tag in ("still_air", "wind"):
        lines += [f"![{f}]({f})" for f in runs[tag]["figures"]]
    return "\n".join(lines) + "\n"


def reproduce_sixdof(out_dir: Path, quick: bool = False) -> tuple[str, dict]:
    """Run both parts, write the figures into ``out_dir``; ``(markdown, json-able dict)``.

    ``quick`` shortens every segment from 150 s to 40 s (same checks, ~4x faster).
    """
    import airship_gym  # noqa: F401  (registers the envs)

    out_dir = Path(out_dir)
    out_dir.mkdir(parents=True, exist_ok=True)
    duration = 40.0 if quick else 150.0
    result = {"planar_consistency": planar_consistency(duration),
              "turning": turning_runs(out_dir, duration), "quick": quick}
    return markdown(result), result
