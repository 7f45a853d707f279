"""Print-quality frames: the state of an env as a matplotlib figure on the Agg canvas (no
pyplot, no display), ~40 ms (PVTOL) to ~160 ms (airship) a frame where the fast scenes take
~1 ms. :func:`figure_frame` dispatches on the env's class; the figure of an env is kept and
redrawn (a weak reference: it goes with the env).
"""

from __future__ import annotations

import math
import weakref
from typing import Any

import numpy as np

_FIGURES: weakref.WeakKeyDictionary = weakref.WeakKeyDictionary()


def agg_figure(width_px: int = 480, height_px: int = 480, dpi: int = 96) -> Any:
    """A figure of ``width_px`` x ``height_px`` pixels attached to an Agg canvas."""
    from matplotlib.backends.backend_agg import FigureCanvasAgg
    from matplotlib.figure import Figure

    fig = Figure(figsize=(width_px / dpi, height_px / dpi), dpi=dpi)
    FigureCanvasAgg(fig)
    return fig


def figure_to_rgb_array(fig: Any) -> np.ndarray:
    """Draw ``fig`` and return its pixels as a new ``(H, W, 3)`` uint8 array."""
    fig.canvas.draw()
    return np.array(fig.canvas.buffer_rgba(), dtype=np.uint8)[..., :3].copy()


def figure_frame(env: Any) -> np.ndarray:
    """The figure frame of ``env`` (an unwrapped airship_gym env, after ``reset``)."""
    drawers = {
        "PVTOLTrackEnv": (_pvtol, (480, 480)),
        "AirshipGlideEnv": (_glide, (720, 360)),
        "Airship6DOFEnv": (_sixdof, (720, 360)),
    }
    name = type(env).__name__
    if name not in drawers:
        raise ValueError(f"figure_frame: no figure for {name}; known: {sorted(drawers)}")
    draw, size = drawers[name]
    entry = _FIGURES.get(env)
    if entry is None:
        entry = _FIGURES[env] = {"figure": agg_figure(*size), "artists": {}}
    draw(env, entry)
    return figure_to_rgb_array(entry["figure"])


def _pvtol(env: Any, entry: dict[str, Any]) -> None:
    """Create (first call) or update the artists of the PVTOL figure."""
    fig, art = entry["figure"], entry["artists"]
    y, _, z, _, phi, _ = env.state
    if not art:
        ax = fig.add_subplot(1, 1, 1)
        ref = env.reference
        th = np.linspace(0.0, 2.0 * np.pi, 200)
        radii = [ref.radius] + ([ref.radius2] if env.reference_name == "maneuver" else [])
        for i, rad in enumerate(radii):
            ax.plot(
                rad * np.cos(th),
                rad * np.sin(th),
                "--",
                color="0.6" if i else "0.4",
                lw=1,
                label="reference" if i == 0 else None,
            )
        lim = max(max(radii), abs(env.initial_state[0]), abs(env.initial_state[2])) + 0.8
        ax.set_xlim(-lim, lim)
        ax.set_ylim(-lim, lim)
        ax.set_aspect("equal")
        ax.set_xlabel("y")
        ax.set_ylabel("z")
        (trace,) = ax.plot([], [], "-", color="tab:blue", lw=1.2, label="trace")
        (target,) = ax.plot([], [], "o", color="tab:red", ms=4, label="y_d, z_d")
        (wing,) = ax.plot([], [], "-", color="k", lw=3, solid_capstyle="round")
        thrust = ax.annotate(
            "",
            xy=(0, 0),
            xytext=(0, 0),
            arrowprops={"arrowstyle": "->", "color": "tab:orange", "lw": 2},
        )
        title = ax.set_title("")
        ax.legend(loc="upper right", fontsize=7)
        art.update(
            {
                "trace": trace,
                "target": target,
                "wing": wing,
                "thrust": thrust,
                "title": title,
                "scale": 0.12 * lim,
            }
        )
    s = art["scale"]
    # body axes: wing along (cos phi, sin phi), thrust along (-sin phi, cos phi) (eq 5)
    cy, sy = math.cos(phi), math.sin(phi)
    art["wing"].set_data([y - 1.5 * s * cy, y + 1.5 * s * cy], [z - 1.5 * s * sy, z + 1.5 * s * sy])
    art["thrust"].xy = (y - 2.0 * s * sy, z + 2.0 * s * cy)
    art["thrust"].set_position((y, z))
    trace = getattr(env, "_trace", None)
    if trace:
        ty, tz = zip(*trace, strict=True)
        art["trace"].set_data(ty, tz)
    r = env.reference.sample(env.time)
    art["target"].set_data([r.y[0]], [r.z[0]])
    art["title"].set_text(f"t = {env.time:6.2f} s   phi = {phi:+.3f} rad")


def _glide(env: Any, entry: dict[str, Any]) -> None:
    """The glide figure: the path in its plane and the hull at its attitude."""
    from matplotlib.patches import Ellipse

    fig = entry["figure"]
    fig.clear()
    ax_path, ax_hull = fig.subplots(1, 2, gridspec_kw={"width_ratios": [2, 1]})
    v = env.schedule.path_vertices
    flown = np.asarray(env._flown)
    segment = env.schedule.segment_index(env.time)
    ax_path.plot(v[:, 0], -v[:, 1], "k--", lw=1, label="desired")
    ax_path.plot(flown[:, 0], -flown[:, 1], "b-", lw=1.5, label="flown")
    ax_path.plot(flown[-1, 0], -flown[-1, 1], "bo", ms=4)
    ax_path.set_xlabel("b1 [m]")
    ax_path.set_ylabel("altitude -b3 [m]")
    ax_path.set_title(f"t = {env.time:.1f} s, segment {segment}")
    ax_path.legend(loc="best", fontsize=7)
    ax_path.set_aspect("equal", adjustable="datalim")
    # hull (ellipsoid of the hull volume, fineness 4) at attitude theta, ballast dot
    state = env.state
    theta, r1, r3 = float(state[0]), float(state[4]), float(state[5])
    semi_b = (3.0 * env.params.volume / (16.0 * math.pi)) ** (1.0 / 3.0)
    ax_hull.add_patch(
        Ellipse(
            (0.0, 0.0), 8.0 * semi_b, 2.0 * semi_b, angle=math.degrees(theta), fc="0.85", ec="k"
        )
    )
    c, s = math.cos(theta), math.sin(theta)
    # ballast in the inertial frame: R r_y (eq 6), shown with altitude up
    ax_hull.plot([r1 * c + r3 * s], [-(-r1 * s + r3 * c)], "rs", ms=6, label="ballast")
    xi = math.radians(env.schedule.segments[segment].glide_angle_deg)
    ax_hull.arrow(0, 0, 6 * math.cos(xi), 6 * math.sin(xi), color="g", width=0.15)
    ax_hull.set_xlim(-10, 10)
    ax_hull.set_ylim(-10, 10)
    ax_hull.set_aspect("equal")
    ax_hull.set_title(f"theta = {math.degrees(theta):.1f} deg", fontsize=9)
    ax_hull.legend(loc="lower right", fontsize=7)
    fig.tight_layout()


def _sixdof(env: Any, entry: dict[str, Any]) -> None:
    """The 6-DOF figure: top view (b2 east, b1 north) and profile (altitude vs horizontal
    distance flown)."""
    fig = entry["figure"]
    fig.clear()
    ax_top, ax_side = fig.subplots(1, 2)
    v = np.array(env.schedule.vertices)
    flown = np.asarray(env._flown)
    ax_top.plot(v[:, 1], v[:, 0], "k--", lw=1, label="desired")
    ax_top.plot(flown[:, 1], flown[:, 0], "b-", lw=1.5, label="flown")
    state = env.state
    psi = math.atan2(state[3], state[0])
    b = flown[-1]
    ax_top.arrow(b[1], b[0], 8 * math.sin(psi), 8 * math.cos(psi), color="g", width=0.8)
    ax_top.set_xlabel("b2 east [m]")
    ax_top.set_ylabel("b1 north [m]")
    ax_top.set_aspect("equal", adjustable="datalim")
    ax_top.set_title(f"top view, t = {env.time:.1f} s", fontsize=9)
    ax_top.legend(loc="best", fontsize=7)
    along_v = np.concatenate([[0.0], np.cumsum(np.hypot(*np.diff(v[:, :2], axis=0).T))])
    along_f = np.concatenate([[0.0], np.cumsum(np.hypot(*np.diff(flown[:, :2], axis=0).T))])
    ax_side.plot(along_v, -v[:, 2], "k--", lw=1)
    ax_side.plot(along_f, -flown[:, 2], "b-", lw=1.5)
    ax_side.set_xlabel("horizontal distance [m]")
    ax_side.set_ylabel("altitude -b3 [m]")
    theta = -math.asin(max(-1.0, min(1.0, float(state[6]))))
    phi = math.atan2(float(state[7]), float(state[8]))
    ax_side.set_title(
        f"profile, seg {env.schedule.segment_index(env.time)}: phi {math.degrees(phi):.1f}, "
        f"theta {math.degrees(theta):.1f}, psi {math.degrees(psi):.1f} deg",
        fontsize=9,
    )
    fig.tight_layout()
