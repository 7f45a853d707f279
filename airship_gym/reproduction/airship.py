"""Reproduction of Liu, Wu & Hu (2010), secs 3.3-4.2: Tables 2-3, stability, Figs. 4-8.

* Table 2 -- the still-air glide equilibria (eqs 42-49), every cell against the print;
* Table 3 -- under the paper's own, *non-physical* reading
  (:func:`airship_gym.airship.equilibrium.table3_paper_reading`: air velocity and wind added
  in the inertial frame, eqs 42-49 evaluated at the ground velocity as if it were airspeed);
* sec 3.4 -- eigenvalues and controllability rank of eq (51) at every Table 2 and Table 3
  segment (:func:`airship_gym.airship.linearization.stability_report`);
* sec 4.1 (Figs. 4-6) -- the ``planned-transition`` baseline (t_z = 10 s) along the path
  20, -20, 30, -30 deg at 2 m/s, in still air and in the physical 0.5 m/s wind of the env;
* sec 4.2 (Figs. 7-8) -- the ``pd`` baseline (eq 55) with |w| = 1 and 0.1, still air.

Tolerances against the print: half a unit of the last printed digit, except m_q of Table 2
(5e-4 kg) and, for Table 3, alpha/theta (2e-4 deg) and m_q (3e-4 kg). The paper evidently
used slightly different constants: with the Table-1 coefficients taken as the exact ratios
they print as (``TABLE1_EXACT_RATIOS``: C_X0 = 0.1 C_X1, C_Z1 = 4 C_X1) every cell of both
tables is within half a printed digit except Table 2's m_q, within 7.3e-5 kg (1.5 half-digits).

Every episode goes through the shared evaluator (:func:`airship_gym.evaluation.evaluate`,
via :func:`airship_gym.reproduction.report.run_baseline`) and is scored by the env's shared
metrics.
"""

from __future__ import annotations

import math
import os
from dataclasses import asdict, dataclass, field
from pathlib import Path
from typing import Any

import numpy as np

from airship_gym.airship.equilibrium import (
    TABLE1_EXACT_RATIOS,
    TABLE2,
    TABLE3,
    TABLE3_WIND_ANGLE_DEG,
    TABLE3_WIND_SPEED,
    GlideEquilibrium,
    glide_equilibrium,
    glide_equilibrium_in_wind,
    table3_paper_reading,
)
from airship_gym.airship.parameters import TABLE1, AirshipParameters
from airship_gym.reproduction.report import (
    RunSpec,
    new_figure,
    progress_bar,
    run_baseline,
    save_figure,
    write_report,
)

ENV_ID = "airship_gym/AirshipGlide-v0"
DEFAULT_OUT = os.path.join("results", "reproduce", "airship")
PAPER = "Liu, Wu & Hu, Control Theory & Applications 27(8), 2010"
TABLE_VARS = ("alpha_deg", "theta_deg", "u", "w", "r_y1", "m_q")
"""The rows of Tables 2 and 3 that are computed (xi and V_a are their inputs)."""
PRINTED_DECIMALS: dict[str, dict[str, tuple[int, ...]]] = {
    "table2": {"alpha_deg": (3, 3, 4, 4), "theta_deg": (3, 3, 4, 4)},  # "-4.141", "15.859"
    "table3": {},
}
"""Decimals printed per cell where not 4 (trailing zeros count: "57.2060" has 4)."""
TOLERANCES: dict[str, dict[str, float]] = {
    "table2": {"m_q": 5e-4},
    "table3": {"alpha_deg": 2e-4, "theta_deg": 2e-4, "m_q": 3e-4},
}
"""Looser tolerances where the paper's constants evidently differed (module doc)."""
STATED_WIND_ANGLE_DEG = 75.0
"""Section 4's wind inclination as printed ("75 deg, from right to left", Fig. 3)."""
WIND_ANGLE_CANDIDATES_DEG = (75.0, 105.0, 255.0, 285.0, TABLE3_WIND_ANGLE_DEG)
"""Readings of the stated wind in our convention (toward 75 deg below/above the horizontal,
forward or backward) and the direction Table 3 implies."""
REPRODUCTION_ENVELOPE = {"ballast_travel": 4.0, "max_abs_theta_deg": 89.0}
"""Env envelope for every run: the PD |w| = 0.1 run overshoots the default one (3 m, 60 deg)
in the third segment, as the paper's Figs. 7-8 oscillate; the envelope only terminates, it
does not change the dynamics."""
SIM_TITLES = {
    "sec41": "Sec 4.1: planned transitions, t_z = 10 s (Figs. 4-6)",
    "sec42": "Sec 4.2: PD stabilization, eq (55), still air (Figs. 7-8)",
}


@dataclass(frozen=True)
class AirshipReproductionConfig:
    """What to simulate; the defaults are the paper's path and the env's segment length."""

    path: tuple[float, ...] = TABLE2["glide_angle_deg"]
    airspeed: float = 2.0
    segment_duration: float = 150.0
    transition_time: float = 10.0
    dt: float = 0.25
    wind_speed: float = TABLE3_WIND_SPEED
    wind_angle_deg: float = TABLE3_WIND_ANGLE_DEG
    pd_gains: tuple[str, ...] = ("paper-1", "paper-0.1")
    env_kwargs: dict[str, Any] = field(default_factory=lambda: dict(REPRODUCTION_ENVELOPE))
    sixdof: str = "full"
    """6-DOF section: "full", "quick" (40 s segments) or "off"."""


def default_config() -> AirshipReproductionConfig:
    return AirshipReproductionConfig()


# ----------------------------------------------------------------------- tables
def half_printed_digit(table: str, var: str, column: int) -> float:
    """Half a unit of the last digit printed in one cell of ``table2`` / ``table3``."""
    return 0.5 * 10.0 ** -PRINTED_DECIMALS[table].get(var, (4,) * 4)[column]


def printed_tolerance(table: str, var: str, column: int) -> float:
    """Allowed |computed - printed| of one cell (module doc)."""
    return TOLERANCES[table].get(var, half_printed_digit(table, var, column))


def _design(table: str, xi: float, V: float, params: AirshipParameters) -> GlideEquilibrium:
    if table == "table2":
        return glide_equilibrium(xi, V, params)
    return table3_paper_reading(xi, V, params=params)


def table_comparison(table: str) -> dict[str, Any]:
    """Every computed cell of Table 2 or 3 (``table2`` / ``table3``) against the print."""
    printed = TABLE2 if table == "table2" else TABLE3
    xis, Vs = printed["glide_angle_deg"], printed["airspeed"]
    designs = [_design(table, xi, V, TABLE1) for xi, V in zip(xis, Vs, strict=True)]
    exact = [_design(table, xi, V, TABLE1_EXACT_RATIOS) for xi, V in zip(xis, Vs, strict=True)]
    rows: dict[str, dict[str, list[float]]] = {}
    ok = True
    for var in TABLE_VARS:
        comp = [d.as_dict()[var] for d in designs]
        diff = [c - p for c, p in zip(comp, printed[var], strict=True)]
        tol = [printed_tolerance(table, var, j) for j in range(len(xis))]
        ok &= all(abs(d) <= t for d, t in zip(diff, tol, strict=True))
        diff_exact = [e.as_dict()[var] - p for e, p in zip(exact, printed[var], strict=True)]
        rows[var] = {
            "computed": comp, "printed": list(printed[var]), "difference": diff,
            "tolerance": tol, "difference_exact_ratios": diff_exact,
            "exact_ratios_in_half_digits": [abs(d) / half_printed_digit(table, var, j)
                                            for j, d in enumerate(diff_exact)],
        }
    out: dict[str, Any] = {"glide_angle_deg": list(xis), "airspeed": list(Vs), "rows": rows,
                           "within_tolerance": bool(ok)}
    if table == "table3":  # where eqs 42-49 were evaluated under the paper's reading
        out["evaluated_at_glide_angle_deg"] = [d.glide_angle_deg for d in designs]
        out["evaluated_at_speed"] = [d.airspeed for d in designs]
        out["wind"] = {"speed": TABLE3_WIND_SPEED, "angle_deg": TABLE3_WIND_ANGLE_DEG}
    return out


def wind_direction_check() -> dict[str, list[float | None]]:
    """Per candidate wind direction, max |theta - printed| [deg] of each Table 3 column under
    the paper's reading (None: that column's ground path angle is infeasible, eq 44)."""
    out: dict[str, list[float | None]] = {}
    for angle in WIND_ANGLE_CANDIDATES_DEG:
        errs: list[float | None] = []
        for j, xi in enumerate(TABLE3["glide_angle_deg"]):
            try:
                eq = table3_paper_reading(xi, TABLE3["airspeed"][j], wind_angle_deg=angle)
            except ValueError:
                errs.append(None)
                continue
            errs.append(abs(eq.theta_deg - TABLE3["theta_deg"][j]))
        out[f"{angle:g}"] = errs
    return out


def stability_table() -> list[dict[str, Any]]:
    """Eq (51) at every Table 2 and Table 3 (paper reading) segment: eigenvalues, rank."""
    from airship_gym.airship.linearization import stability_report

    rows = []
    for table, printed in (("table2", TABLE2), ("table3", TABLE3)):
        for xi, V in zip(printed["glide_angle_deg"], printed["airspeed"], strict=True):
            rep = stability_report(_design(table, xi, V, TABLE1))
            rows.append({"table": table, "glide_angle_deg": xi, "airspeed": V, **rep})
    return rows


# ------------------------------------------------------------------- simulation
def run_specs(cfg: AirshipReproductionConfig) -> list[RunSpec]:
    """The four episodes: planned transitions without / with wind, PD with both gains."""
    base = {"path": list(cfg.path), "airspeed": cfg.airspeed,
            "segment_duration": cfg.segment_duration, "transition_time": cfg.transition_time,
            "dt": cfg.dt, **cfg.env_kwargs}
    wind = {**base, "wind_speed": cfg.wind_speed, "wind_angle_deg": cfg.wind_angle_deg}
    specs = [RunSpec("sec41", "still air", "planned-transition", base),
             RunSpec("sec41", f"wind {cfg.wind_speed:g} m/s @ {cfg.wind_angle_deg:g} deg",
                     "planned-transition", wind)]
    specs += [RunSpec("sec42", f"pd {g}", "pd", base, {"gain": g}) for g in cfg.pd_gains]
    return specs


def trace_of(record: Any) -> dict[str, np.ndarray]:
    """Time series of one recorded episode (acceleration mode: transformed state eqs 35-38)."""
    infos = record.infos
    s = np.array([i["state"] for i in infos], dtype=float)
    U = np.array([i["control"] for i in infos], dtype=float)
    return {"t": np.array([i["time"] for i in infos], dtype=float),
            "theta_deg": np.degrees(s[:, 0]), "q": s[:, 1], "u": s[:, 2], "w": s[:, 3],
            "r_y1": s[:, 4], "rdot_y1": s[:, 6], "U_y1": U[:, 0],
            "m_q": s[:, 8], "mdot_q": s[:, 9], "U_b": U[:, 1], "b1": s[:, 10], "b3": s[:, 11],
            "glide_angle_deg": np.array([i["glide_angle_deg"] for i in infos], dtype=float),
            "airspeed": np.array([i["airspeed"] for i in infos], dtype=float)}


def segment_end_states(trace: dict[str, np.ndarray], end_times: list[float]) -> list[dict]:
    """theta, u, w, r_y1, m_q at each segment's end (last sample at or before it)."""
    out = []
    for end in end_times:
        idx = np.flatnonzero(trace["t"] <= end + 1e-9)
        k = int(idx[-1]) if idx.size else None
        reached = k is not None and trace["t"][k] > end - 1e-6 * max(1.0, end)
        out.append({key: float(trace[key][k]) if reached else math.nan
                    for key in ("theta_deg", "u", "w", "r_y1", "m_q")})
    return out


def run_one(spec: RunSpec) -> dict[str, Any]:
    """Evaluate one spec: shared metrics, envelope extremes, segment-end states, trace."""
    import gymnasium as gym

    metrics, record = run_baseline(ENV_ID, spec.policy, spec.env_kwargs, spec.policy_kwargs)
    metrics.pop("seed", None)
    env = gym.make(ENV_ID, **spec.env_kwargs)
    schedule = env.unwrapped.schedule
    env.close()
    trace = trace_of(record)
    ends = [s.end_time for s in schedule.segments]
    metrics.update({
        "lost": bool(record.terminated),  # left the envelope before the end
        "end_time": float(trace["t"][-1]),
        "max_abs_theta_deg": float(np.max(np.abs(trace["theta_deg"]))),
        "max_abs_r_y1": float(np.max(np.abs(trace["r_y1"]))),
        "m_q_range": [float(trace["m_q"].min()), float(trace["m_q"].max())],
        "max_abs_U_y1": float(np.max(np.abs(trace["U_y1"]))),
        "max_abs_U_b": float(np.max(np.abs(trace["U_b"]))),
    })
    return {"spec": asdict(spec), "metrics": metrics,
            "segment_end_state": segment_end_states(trace, ends),
            "segment_times": [(s.start_time, s.end_time) for s in schedule.segments],
            "desired_path": schedule.path_vertices, "trace": trace}


def wind_trims(cfg: AirshipReproductionConfig) -> list[dict[str, float]]:
    """Physical trim of each segment in the constant wind (air-relative Table 2 design, body
    velocity V_a + R^T W): what the with-wind run should settle to."""
    from airship_gym.airship.glide_path import ground_velocity
    from airship_gym.airship.wind_direction import wind_vector

    W = wind_vector(cfg.wind_speed, cfg.wind_angle_deg)
    out = []
    for xi in cfg.path:
        v1, v3 = ground_velocity(xi, cfg.airspeed, W)
        eq = glide_equilibrium_in_wind(math.degrees(math.atan2(-v3, v1)), math.hypot(v1, v3),
                                       cfg.wind_speed, cfg.wind_angle_deg)
        out.append({"theta_deg": eq.theta_deg, "u": eq.u, "w": eq.w, "r_y1": eq.r_y1,
                    "m_q": eq.m_q, "ground_path_angle_deg": math.degrees(math.atan2(-v3, v1)),
                    "ground_speed": math.hypot(v1, v3)})
    return out


def run(cfg: AirshipReproductionConfig, out_dir: str, progress: bool = True) -> dict[str, Any]:
    """Tables, stability, the four episodes; figures, ``airship.md``, ``airship.json``."""
    import airship_gym  # noqa: F401  (registers the env)

    os.makedirs(out_dir, exist_ok=True)
    steps = [("table2", lambda: table_comparison("table2")),
             ("table3_paper_reading", lambda: table_comparison("table3")),
             ("wind_direction_check", wind_direction_check),
             ("stability", stability_table)]
    specs = run_specs(cfg)
    tables: dict[str, Any] = {}
    runs: dict[str, dict[str, dict[str, Any]]] = {}
    for item in progress_bar(steps + specs, "reproduce airship", "step", enabled=progress):
        if isinstance(item, RunSpec):
            runs.setdefault(item.group, {})[item.label] = run_one(item)
        else:
            tables[item[0]] = item[1]()
    figures = write_figures(runs, cfg, out_dir)
    result = {
        "target": "airship",
        "paper": PAPER,
        "config": asdict(cfg),
        **tables,
        "wind": {"speed": cfg.wind_speed, "angle_deg": cfg.wind_angle_deg,
                 "stated_angle_deg": STATED_WIND_ANGLE_DEG, "trims": wind_trims(cfg)},
        "results": {g: {label: {k: r[k] for k in ("metrics", "segment_end_state")}
                        | {"policy": r["spec"]["policy"],
                           "policy_kwargs": r["spec"]["policy_kwargs"]}
                        for label, r in group.items()}
                    for g, group in runs.items()},
        "figures": figures,
        "out_dir": out_dir,
    }
    result["findings"] = findings(result)
    if cfg.sixdof != "off":
        from airship_gym.reproduction.airship_6dof import reproduce_sixdof

        _, result["sixdof"] = reproduce_sixdof(Path(out_dir), quick=cfg.sixdof == "quick")
    write_report(result, markdown(result), out_dir, "airship")
    return result


# --------------------------------------------------------------------- findings
def findings(result: dict[str, Any]) -> list[str]:
    """Plain statements of what the reproduction found, with the numbers."""
    out = []
    for key, name in (("table2", "Table 2"), ("table3_paper_reading", "Table 3 (paper reading)")):
        t = result[key]
        worst = {v: max(abs(d) for d in r["difference"]) for v, r in t["rows"].items()}
        beyond = [f"{v} at xi = {xi:g} deg ({abs(d):.2g}, {h:.2f} half-digits)"
                  for v, r in t["rows"].items()
                  for xi, d, h in zip(t["glide_angle_deg"], r["difference_exact_ratios"],
                                      r["exact_ratios_in_half_digits"], strict=True) if h > 1.0]
        out.append(
            f"{name} {'reproduces' if t['within_tolerance'] else 'does NOT reproduce'} at the "
            f"stated tolerances (max |diff|: " + ", ".join(f"{v} {w:.2g}" for v, w in
                                                          worst.items())
            + "); with TABLE1_EXACT_RATIOS every cell is within half a printed digit"
            + (" except " + "; ".join(beyond) if beyond else "") + "."
        )
    stab = result["stability"]
    stable = [r for r in stab if not r["unstable"]]
    out.append(
        "Sec 3.4 says every segment is unstable (an eigenvalue in the right half-plane) and "
        "controllable. Controllability holds: rank "
        + ("9 at every segment" if all(r["controllability_rank"] == 9 for r in stab)
           else "< 9 at some segment")
        + ". Instability does not: "
        + ("; ".join(f"{r['table'].replace('table', 'Table ')} xi = {r['glide_angle_deg']:g} "
                     f"deg has no right-half-plane eigenvalue (max real part "
                     f"{r['max_real_part']:.1e}, the 4-fold zero of the integrators; the rest "
                     "have negative real parts)" for r in stable) or "(none stable)")
        + "."
    )
    wc = result["wind_direction_check"]
    ang = f"{result['wind']['angle_deg']:g}"
    out.append(
        f"Wind direction: sec 4 states {STATED_WIND_ANGLE_DEG:g} deg ('from right to left'); "
        "read in our convention as "
        + ", ".join(f"{a}" for a in wc if a != f"{TABLE3_WIND_ANGLE_DEG:g}")
        + " deg it makes at least one Table 3 column infeasible (eq 44) or off by degrees in "
        "theta ("
        + ", ".join(f"{a}: " + "/".join("infeasible" if e is None else f"{e:.2g}" for e in errs)
                    for a, errs in wc.items() if a != f"{TABLE3_WIND_ANGLE_DEG:g}")
        + f"), while {TABLE3_WIND_ANGLE_DEG:g} deg (backward, 25 deg below the horizontal) "
        "matches every column (" + "/".join(f"{e:.1g}" for e in wc[f"{TABLE3_WIND_ANGLE_DEG:g}"])
        + f" deg). The with-wind run uses {ang} deg, the direction the paper's numbers imply."
    )
    sec41 = result["results"].get("sec41", {})
    if len(sec41) == 2:
        (_, still), (_, windy) = sec41.items()
        dxi = max(abs(a - b) for a, b in zip(still["metrics"]["final_glide_angle_error_deg"],
                                             windy["metrics"]["final_glide_angle_error_deg"],
                                             strict=True))
        trims = result["wind"]["trims"]
        cols = range(len(trims))

        def gap(ends: list[dict], refs: Any, keys: tuple[str, ...]) -> float:
            return max(abs(ends[i][k] - refs(i, k)) for i in cols for k in keys)

        d_wind = gap(windy["segment_end_state"], lambda i, k: trims[i][k], ("u", "w"))
        still_trims = [glide_equilibrium(xi, result["config"]["airspeed"]).as_dict()
                       for xi in result["config"]["path"]]
        d_still = gap(still["segment_end_state"], lambda i, k: still_trims[i][k], ("u", "w"))
        text = (
            "Physical wind: a constant wind leaves the air-relative motion unchanged (Galilean "
            f"invariance): the end-of-segment glide-angle errors with and without wind agree "
            f"to {dxi:.1e} deg, and the wind run's ground-relative u, w end within "
            f"{d_wind:.1e} m/s of the physical trim (Table 2's air-relative design + R^T W; the "
            f"still-air run ends {d_still:.1e} m/s from Table 2: the same unsettled slow mode)"
        )
        if tuple(result["config"]["path"]) == TABLE3["glide_angle_deg"]:
            ends = windy["segment_end_state"]
            d_uw = gap(ends, lambda i, k: TABLE3[k][i], ("u", "w"))
            d_th = gap(ends, lambda i, k: TABLE3[k][i], ("theta_deg",))
            text += (f", not at Table 3's printed values (off by up to {d_uw:.2g} m/s in u, w "
                     f"and {d_th:.3g} deg in theta), which are a still-air design at the ground "
                     "velocity")
        out.append(
            text + ". The paper's 'the wind changes the equilibrium path, lowers the flight "
            "speed and worsens the transition oscillations' holds for the ground path and "
            "ground speed only; the air-relative transients are identical."
        )
    sec42 = result["results"].get("sec42", {})
    planned = sec41.get("still air")
    if sec42 and planned:
        parts = [f"{lab}: max |r_y1''| {r['metrics']['max_abs_U_y1']:.3g} m/s^2, "
                 f"max |m_q''| {r['metrics']['max_abs_U_b']:.3g} kg/s^2, max |theta| "
                 f"{r['metrics']['max_abs_theta_deg']:.3g} deg, max |r_y1| "
                 f"{r['metrics']['max_abs_r_y1']:.3g} m" for lab, r in sec42.items()]
        pm = planned["metrics"]
        out.append(
            "Sec 4.2 vs 4.1 (Fig. 8 vs Fig. 5): planned transitions need max |r_y1''| "
            f"{pm['max_abs_U_y1']:.3g} m/s^2, max |m_q''| {pm['max_abs_U_b']:.3g} kg/s^2 "
            f"(max |theta| {pm['max_abs_theta_deg']:.3g} deg); " + "; ".join(parts)
            + ". Default env envelope: |theta| <= 60 deg, |r_y1| <= 3 m."
        )
    return out


# ----------------------------------------------------------------------- markdown
def _cell(c: float, p: float, d: float) -> str:
    return f"{c:.5f} / {p:g} / {d:+.1e}"


def _eigs(eigenvalues: list[list[float]], zero_tol: float = 1e-6) -> str:
    """Eigenvalues as text, conjugate pairs as a +- b i, the zeros counted."""
    parts, zeros = [], 0
    for re, im in eigenvalues:
        if abs(re) <= zero_tol and abs(im) <= zero_tol:
            zeros += 1
        elif im > zero_tol:
            parts.append(f"{re:.4f}±{im:.4f}i")
        elif abs(im) <= zero_tol:
            parts.append(f"{re:.4f}")
    return ", ".join(parts) + (f", 0 (x{zeros})" if zeros else "")


def markdown(result: dict[str, Any]) -> str:
    """The reproduction as markdown tables."""
    from airship_gym.output import markdown_table

    out = [f"# Airship glide reproduction ({result['paper']})", ""]
    for key, title in (("table2", "Table 2: steady glides, still air (eqs 42-49)"),
                       ("table3_paper_reading",
                        "Table 3 under the paper's reading (NOT physics: air velocity + wind "
                        "added in the inertial frame, eqs 42-49 evaluated at the ground "
                        "velocity as if airspeed; wind 0.5 m/s toward 155 deg)")):
        t = result[key]
        out += [f"## {title}", "",
                "Cells: computed / printed / difference. Tolerance: half a unit of the last "
                "printed digit, except the tolerance column's loosened entries.", ""]
        header = ["quantity", *[f"xi = {x:g} deg" for x in t["glide_angle_deg"]], "tolerance"]
        rows = [[v, *[_cell(c, p, d) for c, p, d in
                      zip(r["computed"], r["printed"], r["difference"], strict=True)],
                 ", ".join(f"{x:.0e}" for x in r["tolerance"][:1 if
                                                         len(set(r["tolerance"])) == 1 else None])]
                for v, r in t["rows"].items()]
        if "evaluated_at_glide_angle_deg" in t:
            rows.insert(0, ["(evaluated at xi_g / V_g)",
                            *[f"{a:.4f} deg / {s:.4f} m/s" for a, s in
                              zip(t["evaluated_at_glide_angle_deg"], t["evaluated_at_speed"],
                                  strict=True)], ""])
        out.append(markdown_table(header, rows))
        out += ["", f"Within tolerance: {t['within_tolerance']}.", ""]
    out += ["Why m_q (and Table 3's alpha/theta) get looser tolerances: the paper evidently "
            "used slightly different constants. With TABLE1_EXACT_RATIOS (C_X0 = 0.1 C_X1, "
            "C_Z1 = 4 C_X1, C_X1 = -2.46108; the same printed digits) the cells close up to "
            "half a printed digit (see Findings).", ""]
    out += ["## Sec 3.4: eq (51) eigenvalues and controllability", ""]
    rows = [[r["table"], r["glide_angle_deg"], r["max_real_part"], r["unstable"],
             r["controllability_rank"], _eigs(r["eigenvalues"])] for r in result["stability"]]
    out.append(markdown_table(["table", "xi [deg]", "max Re", "unstable (Re > 1e-6)",
                               "rank", "eigenvalues"], rows))
    out += ["", "## Findings", ""] + [f"- {f}" for f in result["findings"]]
    out += ["", "## Wind trims (physical, the env's model)", ""]
    trims = result["wind"]["trims"]
    out.append(markdown_table(
        ["xi [deg]", "ground path [deg]", "ground speed", "theta [deg]", "u", "w", "r_y1",
         "m_q"],
        [[xi, t["ground_path_angle_deg"], t["ground_speed"], t["theta_deg"], t["u"], t["w"],
          t["r_y1"], t["m_q"]] for xi, t in zip(result["config"]["path"], trims, strict=True)],
        digits=5))
    res = result["results"]
    cfg = result["config"]
    out += ["", "## Simulation setup", "",
            f"AirshipGlide-v0, acceleration mode (eqs 35-38, RK4, dt = {cfg['dt']:g} s), path "
            f"{', '.join(f'{x:g}' for x in cfg['path'])} deg at {cfg['airspeed']:g} m/s, "
            f"{cfg['segment_duration']:g} s per segment (the paper gives none; the env's "
            f"default), t_z = {cfg['transition_time']:g} s, one episode per run through the "
            f"shared evaluator. Envelope widened to {cfg['env_kwargs']} for every run (the "
            "PD |w| = 0.1 run leaves the default 3 m / 60 deg; termination only, same "
            f"dynamics). Wind run: {cfg['wind_speed']:g} m/s toward {cfg['wind_angle_deg']:g} "
            "deg, the physical wind of the env (targets air-relative, Table 2)."]
    n_seg = len(cfg["path"])
    segs = [f"s{i + 1}" for i in range(n_seg)]
    for group in ("sec41", "sec42"):
        if group not in res:
            continue
        out += ["", f"## {SIM_TITLES[group]}", ""]
        out.append(markdown_table(
            ["run", *[f"e_xi {s} [deg]" for s in segs], *[f"e_V {s} [m/s]" for s in segs]],
            [[lab, *r["metrics"]["final_glide_angle_error_deg"],
              *r["metrics"]["final_speed_error"]] for lab, r in res[group].items()], digits=3))
        out.append("")
        out.append(markdown_table(
            ["run", "rms e_xi [deg]", "max path dev [m]", "rms path dev [m]", "max abs(a)",
             "max abs(r_y1'') [m/s^2]", "max abs(m_q'') [kg/s^2]", "max abs(theta) [deg]",
             "max abs(r_y1) [m]", "lost at t"],
            [[lab, m["rms_glide_angle_error_deg"], m["max_path_deviation"],
              m["rms_path_deviation"], m["max_abs_action"], m["max_abs_U_y1"],
              m["max_abs_U_b"], m["max_abs_theta_deg"], m["max_abs_r_y1"],
              f"{m['end_time']:.4g}" if m["lost"] or m["diverged"] else "-"]
             for lab, m in ((lab, r["metrics"]) for lab, r in res[group].items())], digits=3))
        if group == "sec41":
            out += ["", "End-of-segment state (theta [deg], u, w [m/s], r_y1 [m], m_q [kg]) "
                    "against Table 2, the physical wind trim and Table 3 as printed:", ""]
            rows = []
            for i, xi in enumerate(result["config"]["path"]):
                for lab, r in res[group].items():
                    s = r["segment_end_state"][i]
                    rows.append([xi, lab, s["theta_deg"], s["u"], s["w"], s["r_y1"], s["m_q"]])
                t = trims[i]
                rows.append([xi, "physical wind trim", t["theta_deg"], t["u"], t["w"],
                             t["r_y1"], t["m_q"]])
                if xi in TABLE2["glide_angle_deg"]:
                    j = TABLE2["glide_angle_deg"].index(xi)
                    for name, tab in (("Table 2", TABLE2), ("Table 3 (printed)", TABLE3)):
                        rows.append([xi, name, *[tab[k][j] for k in
                                                 ("theta_deg", "u", "w", "r_y1", "m_q")]])
            out.append(markdown_table(["xi [deg]", "", "theta", "u", "w", "r_y1", "m_q"],
                                      rows, digits=6))
    out += ["", "Figures: " + ", ".join(os.path.basename(f) for f in result["figures"])]
    if "sixdof" in result:
        from airship_gym.reproduction import airship_6dof

        out += ["", airship_6dof.markdown(result["sixdof"])]
    return "\n".join(out)


# ---------------------------------------------------------------------- figures
def _steps(times: list[tuple[float, float]], values: list[float]) -> tuple[list, list]:
    """A piecewise-constant target as plottable (t, v) points."""
    t = [x for seg in times for x in seg]
    v = [x for x in values for _ in range(2)]
    return t, v


def write_figures(
    runs: dict[str, dict[str, dict[str, Any]]], cfg: AirshipReproductionConfig, out_dir: str
) -> list[str]:
    """PNGs like the paper's Figs. 4-8: states, ballast/balloonet, inertial path."""
    styles = ("-", "--", ":", "-.")
    targets = [glide_equilibrium(xi, cfg.airspeed) for xi in cfg.path]
    table3 = {}
    if tuple(cfg.path) == tuple(TABLE3["glide_angle_deg"]):
        table3 = {k: list(TABLE3[k]) for k in ("theta_deg", "u", "w", "r_y1", "m_q")}
    files: list[str] = []
    for group, group_runs in runs.items():
        first = next(iter(group_runs.values()))
        seg_times = first["segment_times"]
        fig, ax = new_figure(4, 1, (8.0, 9.0))
        for k, (key, label) in enumerate((("theta_deg", "theta [deg]"), ("u", "u [m/s]"),
                                          ("w", "w [m/s]"), ("q", "q [rad/s]"))):
            a = ax[k, 0]
            for style, (lab, r) in zip(styles, group_runs.items(), strict=False):
                a.plot(r["trace"]["t"], r["trace"][key], style, label=lab)
            if key != "q":
                vals = [getattr(e, key) if key != "theta_deg" else e.theta_deg for e in targets]
                a.plot(*_steps(seg_times, vals), "k:", lw=1, label="Table 2")
                if group == "sec41" and table3:
                    a.plot(*_steps(seg_times, table3[key]), "r:", lw=1, label="Table 3")
            a.set_ylabel(label)
            a.grid(True)
        ax[0, 0].legend(fontsize=7, ncol=2)
        ax[0, 0].set_title(f"{SIM_TITLES[group]}: vertical-plane states")
        ax[-1, 0].set_xlabel("t [s]")
        save_figure(fig, os.path.join(out_dir, f"{group}_states.png"), files)

        fig, ax = new_figure(3, 2, (11.0, 8.0))
        for c, (base, unit, name) in enumerate((("r_y1", "m", "ballast r_y1"),
                                                ("m_q", "kg", "balloonet m_q"))):
            keys = (base, "rdot_y1" if c == 0 else "mdot_q", "U_y1" if c == 0 else "U_b")
            for k, key in enumerate(keys):
                a = ax[k, c]
                for style, (lab, r) in zip(styles, group_runs.items(), strict=False):
                    a.plot(r["trace"]["t"], r["trace"][key], style, label=lab)
                if k == 0:
                    a.plot(*_steps(seg_times, [getattr(e, base) for e in targets]), "k:",
                           lw=1, label="Table 2")
                a.set_ylabel(f"{name}{chr(39) * k} [{unit}{('', '/s', '/s^2')[k]}]")
                a.grid(True)
            ax[-1, c].set_xlabel("t [s]")
        ax[0, 0].legend(fontsize=7)
        ax[0, 0].set_title("ballast: position, velocity, acceleration")
        ax[0, 1].set_title("balloonet: mass, rate, acceleration")
        save_figure(fig, os.path.join(out_dir, f"{group}_internal.png"), files)

        fig, ax = new_figure(1, 1, (9.0, 5.0))
        a = ax[0, 0]
        for style, (lab, r) in zip(styles, group_runs.items(), strict=False):
            line = a.plot(r["trace"]["b1"], -r["trace"]["b3"], style, label=lab)[0]
            v = np.asarray(r["desired_path"])
            a.plot(v[:, 0], -v[:, 1], ":", color=line.get_color(), lw=1,
                   label=f"desired ({lab})")
        a.set_xlabel("b1 [m]")
        a.set_ylabel("altitude -b3 [m]")
        a.grid(True)
        a.legend(fontsize=7)
        a.set_title(f"{SIM_TITLES[group]}: position in inertial coordinates")
        save_figure(fig, os.path.join(out_dir, f"{group}_path.png"), files)
    return files
