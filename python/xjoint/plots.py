"""Figures, drawn with matplotlib from what the API and :mod:`xjoint.papers` compute:
the robot itself (:func:`draw_robot`, :func:`save_drawing`, :func:`cable_paths`: bars,
springs, cables in their colours, end effector), the panels of simulated runs
(:func:`plot_runs`), stability maps in joint and task space (:func:`map_figure`), and the
figures of the papers' studies in the report (``plot_*``). Each ``plot_*`` function writes
its picture into a folder and returns the file name.

>>> import matplotlib
>>> matplotlib.use("Agg")
>>> import xjoint
>>> from xjoint.plots import draw_robot
>>> ax = draw_robot(xjoint.Robot.preset("3j3c-prototype"), [0.2, 0.3, -0.4])
"""

from __future__ import annotations

import os
from typing import TYPE_CHECKING, Any, cast

import numpy as np
from numpy.typing import ArrayLike

from .papers import det_jc_at_equilibria
from .scenario import Run, Scenario, ScenarioError

if TYPE_CHECKING:
    from matplotlib.axes import Axes
    from matplotlib.figure import Figure

    from .ident import Samples
    from .papers.pulley_contact import ContactMap
    from .robot import Robot
    from .stability import StabilityMap
    from .workspace import FeasibleWorkspace

def _save(fig: Figure, path: str, *, dpi: int, **options: Any) -> None:
    """Writes ``fig`` to ``path`` and, for a PNG, an SVG beside it (the report's figure style),
    then closes it."""
    import matplotlib.pyplot as plt

    fig.savefig(path, dpi=dpi, **options)
    if path.endswith(".png"):
        fig.savefig(path[:-4] + ".svg", **options)
    plt.close(fig)


_BAR = "#222222"
_DIAGONAL = "#777777"
_SPRING = "#b8860b"


def _unit(v: np.ndarray) -> np.ndarray:
    return v / np.linalg.norm(v)


def _zigzag(p: np.ndarray, q: np.ndarray, turns: int = 8, width: float = 0.004) -> np.ndarray:
    """A spring drawn as a zigzag from p to q, straight near both ends."""
    d = q - p
    n = np.array([-d[1], d[0]]) / np.linalg.norm(d)
    s = np.linspace(0.15, 0.85, 2 * turns + 1)
    offsets = np.where(np.arange(s.size) % 2 == 0, 0.0, 1.0) * width * np.where((np.arange(s.size) // 2) % 2 == 0, 1, -1)
    pts = [p, p + 0.15 * d]
    pts += [p + si * d + oi * n for si, oi in zip(s, offsets)]
    pts += [p + 0.85 * d, q]
    return np.array(pts)


def cable_paths(robot: Robot, alpha: ArrayLike, spacing: float = 0.003) -> list[np.ndarray]:
    """Polylines of every cable through the pulleys at the bar tips (drawing only).

    Each joint contributes the segment its route names: a side (A-C or B-D) or a
    diagonal bar (B-C for "diagonal-right", A-D for "diagonal-left"). Cables are
    shifted outwards, one ``spacing`` per cable, so that they do not overlap.
    """
    pts = robot.joint_points(alpha)
    paths = []
    rank = {"left": 0, "right": 0}
    for cable in robot.cables:
        rank[cable.side] += 1
        shift = spacing * rank[cable.side]
        line: list[np.ndarray] = []
        for i, word in enumerate(cable.route):
            a, b, c, d = (np.asarray(p) for p in pts[i])
            base_dir, top_dir = _unit(b - a), _unit(d - c)
            left_bottom, right_bottom = a - shift * base_dir, b + shift * base_dir
            left_top, right_top = c - shift * top_dir, d + shift * top_dir
            seg = {
                "left": (left_bottom, left_top),
                "right": (right_bottom, right_top),
                "diagonal-right": (right_bottom, left_top),
                "diagonal-left": (left_bottom, right_top),
            }.get(word)
            if seg is None:
                break
            if not line:
                # the cable comes up from its motor, below the base bar
                normal = np.array([-base_dir[1], base_dir[0]])
                line.append(seg[0] - 0.03 * normal)
            line.extend(seg)
        paths.append(np.array(line))
    return paths


def draw_robot(
    robot: Robot,
    alpha: ArrayLike,
    *,
    ax: Axes | None = None,
    title: str | None = None,
    show_springs: bool = True,
    show_cables: bool = True,
    **_: Any,
) -> Axes:
    """Draws the robot at joint angles ``alpha`` (radians) on ``ax`` (a new figure if None)."""
    import matplotlib.pyplot as plt

    alpha = np.asarray(alpha, dtype=float)
    if ax is None:
        ax = plt.subplots(figsize=(4.5, 6.0))[1]
    pts = robot.joint_points(alpha)
    # ground under the base bar
    a0, b0 = pts[0][0], pts[0][1]
    base_dir = _unit(b0 - a0)
    normal = np.array([-base_dir[1], base_dir[0]])
    g0, g1 = a0 - 0.03 * base_dir - 0.005 * normal, b0 + 0.03 * base_dir - 0.005 * normal
    ax.plot(*np.array([g0, g1]).T, color="black", lw=1.0)
    for k in range(9):
        p = g0 + (g1 - g0) * k / 8
        ax.plot(*np.array([p, p - 0.008 * normal - 0.006 * base_dir]).T, color="black", lw=0.6)
    for a, b, c, d in pts:
        if show_springs:
            for p, q in ((a, c), (b, d)):
                ax.plot(*_zigzag(p, q).T, color=_SPRING, lw=0.9, zorder=1)
        ax.plot(*np.array([a, d]).T, color=_DIAGONAL, lw=2.2, solid_capstyle="round", zorder=2)
        ax.plot(*np.array([b, c]).T, color=_DIAGONAL, lw=2.2, solid_capstyle="round", zorder=2)
        ax.plot(*np.array([a, b]).T, color=_BAR, lw=3.5, solid_capstyle="round", zorder=3)
        ax.plot(*np.array([c, d]).T, color=_BAR, lw=3.5, solid_capstyle="round", zorder=3)
        ax.plot(*np.array([a, b, c, d]).T, "o", color="white", mec=_BAR, ms=3.5, zorder=4)
    if show_cables:
        for cable, path in zip(robot.cables, cable_paths(robot, alpha)):
            ax.plot(*path.T, color=cable.color, lw=1.3, zorder=5, label=cable.name)
    ee = robot.end_effector(alpha)
    c, d = pts[-1][2], pts[-1][3]
    top_centre = (c + d) / 2
    ax.plot([top_centre[0], ee[0]], [top_centre[1], ee[1]], color=_BAR, lw=2.0, zorder=3)
    ax.plot(ee[0], ee[1], "o", color="crimson", ms=6, zorder=6, label="end effector")
    ax.set_aspect("equal")
    ax.set_xlabel("x [m]")
    ax.set_ylabel("y [m]")
    ax.grid(alpha=0.25)
    deg = ", ".join(f"{v:.1f}" for v in np.degrees(alpha))
    ax.set_title(title if title is not None else f"{robot.name}\nalpha = [{deg}] deg", fontsize=10)
    ax.legend(fontsize=9, loc="best", frameon=False)
    return ax


def save_drawing(robot: Robot, alpha: ArrayLike, path: str, **kwargs: Any) -> None:
    """Draws the robot and writes the picture (PNG, SVG, PDF by extension)."""
    import matplotlib.pyplot as plt

    fig = cast("Figure", draw_robot(robot, alpha, **kwargs).figure)
    fig.tight_layout()
    fig.savefig(path, dpi=150)
    plt.close(fig)


_METAMODULE_COLORS = ["tab:blue", "tab:red", "tab:green", "tab:orange", "tab:purple"]

def _fmt(v: np.ndarray, digits: int = 2) -> str:
    return "[" + ", ".join(f"{x:.{digits}f}" for x in np.atleast_1d(v)) + "]"


def _events(run: Run) -> dict[str, Any]:
    """What a simulation figure marks, from the run and its settings: the wall, the contact
    instants (wall: the plant's contact flag; obstacle: a joint reaching its stop), the intervals
    where the reference rests (a configuration reached, seed 001 Fig. 23's shading), the desired
    force, the user's hand."""
    r, s = run.result, run.settings
    ctrl = run.controller
    out: dict[str, Any] = {"wall": s.get("wall"), "hand": s.get("hand"), "contacts": [], "rests": [],
                           "f_desired": None, "stops": []}
    k_d = getattr(ctrl, "k_d", None)
    outs = getattr(ctrl, "outputs", "")
    out["reference"] = bool(outs) and r.q_d.ndim == 2 and r.q_d.shape[1] == len(outs) and not (
        k_d is not None and np.all(np.asarray(k_d) == 0.0))
    if len(r.t) < 2:
        return out
    contact = np.asarray(r.in_contact, dtype=bool)
    if out["wall"] is not None and contact.any():
        # the first contact and the last loss (the contact chatters for a few periods as it is made or broken)
        first, last = int(np.argmax(contact)), len(contact) - 1 - int(np.argmax(contact[::-1]))
        out["contacts"] = [(float(r.t[first]), "contact")]
        if last + 1 < len(contact):
            out["contacts"].append((float(r.t[last + 1]), "contact lost"))
    plant = s.get("plant")
    for stop in getattr(plant, "joint_stops", []) or []:
        a = r.alpha[:, stop.joint]
        hit = np.flatnonzero((a >= stop.upper - 1e-3) | (a <= stop.lower + 1e-3))
        out["stops"].append(stop)
        if len(hit):
            out["contacts"].append((float(r.t[hit[0]]), f"joint {stop.joint + 1} on the obstacle"))
    if out["reference"]:
        moving = np.any(np.abs(np.diff(r.q_d, axis=0)) > 1e-12, axis=1)
        rest = np.concatenate([[False], ~moving])
        rest[0] = False
        edges = np.flatnonzero(np.diff(np.concatenate([[0], rest.astype(int), [0]])))
        dt = float(r.t[1] - r.t[0])
        ever_moved = np.flatnonzero(moving)
        for a, b in zip(edges[::2], edges[1::2]):
            if len(ever_moved) and a > ever_moved[0] and b < len(r.t) and (b - a) * dt >= 0.2:
                out["rests"].append((float(r.t[a]), float(r.t[b - 1])))
    f_des = getattr(ctrl, "_f_desired", None)
    if f_des is not None:
        out["f_desired"] = np.where(contact, float(f_des[0]), np.nan)  # the PHFMC's, once in contact
    elif out["wall"] is not None and k_d is not None and out["reference"] and float(np.asarray(k_d).ravel()[0]) > 0:
        w = out["wall"]
        beyond = w.normal_sign * (w.position - r.q_d[:, 0])
        out["f_desired"] = np.float64(np.asarray(k_d).ravel()[0]) * np.clip(beyond, 0.0, None)
    return out


def _mark(ax: Axes, ev: dict[str, Any], legend: bool) -> None:
    """The contact instants (black vertical lines) and the reference's rests (light blue)."""
    for k, (a, b) in enumerate(ev["rests"]):
        ax.axvspan(a, b, color="#cfe8ff", alpha=0.6, lw=0, zorder=0,
                   label="reference at rest" if legend and k == 0 else None)
    for k, (t, what) in enumerate(ev["contacts"]):
        ax.axvline(t, color="black", lw=0.9, ls="-" if "lost" not in what else ":",
                   label=(what if legend and k < 2 else None))


def _panels_of(scenario: Scenario, run: Run, ev: dict[str, Any]) -> list[str]:
    """The scenario's ``output.panels`` with "q" expanded: one panel per coordinate, and the
    tracking error (a reference) or the path in the plane (no reference: the cobot and its hand)."""
    out: list[str] = []
    coords = str(scenario.output.get("coordinates", "xy"))
    for p in scenario.output.get("panels", ["q", "tensions", "alpha"]):
        if p == "q":
            out += [f"q:{c}" for c in coords]
            out.append("error" if ev["reference"] else "path")
        else:
            out.append(str(p))
        if p == "force" and ev["reference"] and ev["wall"] is not None:
            out.append("force_error")  # seed 000 Figs. 11-12 (d): the force against the position error
    return out


_COORD = {"x": ("x [m]", 0), "y": ("y [m]", 1), "g": ("gamma [deg]", 2)}


def _run_panel(ax: Axes, panel: str, run: Run, ev: dict[str, Any], scenario: Scenario) -> None:
    r, robot = run.result, run.robot
    outs = getattr(run.controller, "outputs", "")
    wall = ev["wall"]
    if panel.startswith("q:"):
        c = panel[2:]
        label, k = _COORD[c]
        scale = np.degrees(1.0) if c == "g" else 1.0
        ax.plot(r.t, scale * r.ee[:, k], color="tab:blue", label=f"{c if c != 'g' else 'gamma'}")
        if ev["reference"] and c in outs:
            ax.plot(r.t, scale * r.q_d[:, outs.index(c)], "--", color="tab:orange", lw=1.1, label=f"{c}_d")
        if wall is not None and c == "x":
            ax.axhline(wall.position, color="0.35", lw=2.0, alpha=0.6, label=f"wall x = {wall.position:g} m")
        if ev["hand"] is not None and c in "xy":
            ax.plot(r.t, ev["hand"].path(r.t)[0][:, k], ":", color="tab:green", label=f"hand {c}")
        ax.set_ylabel(label)
        _mark(ax, ev, legend=(c == "x"))
    elif panel == "error":
        for c in outs:
            if c not in "xyg" or (wall is not None and c == "x"):
                continue  # along the wall normal the force is controlled, not the position
            k = "xyg".index(c)
            scale = np.degrees(1.0) if c == "g" else 1e3
            ax.plot(r.t, scale * (r.q_d[:, outs.index(c)] - r.ee[:, k]), label=f"{c}_d - {c}")
        ax.axhline(0.0, color="black", lw=0.6)
        ax.set_ylabel("tracking error [mm]" + (" / [deg]" if "g" in outs else ""))
        _mark(ax, ev, legend=False)
    elif panel == "path":
        ax.plot(r.ee[:, 0], r.ee[:, 1], color="tab:blue", label="end effector")
        ax.plot(r.ee[0, 0], r.ee[0, 1], "o", color="tab:blue", ms=5)
        if ev["hand"] is not None:
            hp = ev["hand"].path(r.t)[0]
            ax.plot(hp[:, 0], hp[:, 1], ":", color="tab:green", lw=1.5, label="hand anchor (assumed path)")
        if wall is not None:
            ax.axvline(wall.position, color="0.35", lw=2.0, alpha=0.6, label="wall")
        ax.set_aspect("equal", adjustable="datalim")
        ax.set_xlabel("x [m]")
        ax.set_ylabel("y [m]")
        ax.set_title("path in the plane (start: dot)", fontsize=9)
        ax.grid(alpha=0.3)
        ax.legend(fontsize=9)
        return
    elif panel == "tensions":
        for j, cable in enumerate(robot.cables):
            ax.plot(r.t, r.tensions[:, j], color=cable.color, label=cable.name)
        f_max = getattr(run.settings.get("plant"), "f_max", None)
        if f_max is not None and np.nanmax(r.tensions) > 0.8 * f_max:
            ax.axhline(f_max, color="black", ls="--", lw=0.8, label=f"f_max = {f_max:g} N")
        ax.set_ylabel("tensions f [N]")
        _mark(ax, ev, legend=False)
    elif panel in ("alpha", "alpha_d"):
        for i in range(robot.n_joints):
            line = ax.plot(r.t, np.degrees(r.alpha[:, i]), label=f"alpha_{i + 1}")[0]
            if panel == "alpha_d" and r.q_d.shape[1] == robot.n_joints:
                ax.plot(r.t, np.degrees(r.q_d[:, i]), "--", color=line.get_color(), lw=0.8)
        for stop in ev["stops"]:
            for v in (stop.lower, stop.upper):
                if np.isfinite(v):
                    ax.axhline(np.degrees(v), color="black", ls="--", lw=0.8, label=f"stop of joint {stop.joint + 1}")
        ax.set_ylabel("alpha [deg]" if panel == "alpha" else "alpha, alpha_d [deg]")
        _mark(ax, ev, legend=False)
    elif panel == "force":
        ax.plot(r.t, r.f_measured[:, 0], color="tab:blue", label="f_x (sensor)")
        ax.plot(r.t, r.f_measured[:, 1], color="tab:orange", label="f_y (sensor)")
        ax.plot(r.t, r.f_ext[:, 0], "k:", lw=0.8, label="f_x (true)")
        if ev["f_desired"] is not None:
            ax.plot(r.t, ev["f_desired"], "--", color="tab:red", lw=1.1, label="f_x^d")
        ax.set_ylabel("force on the EE [N]")
        _mark(ax, ev, legend=False)
    elif panel == "force_error":
        contact = r.f_ext[:, 0] != 0
        for c, colour in (("x", "tab:blue"), ("y", "tab:orange")):
            if c not in outs:
                continue
            k = "xy".index(c)
            err = 1e3 * (r.ee[contact, k] - r.q_d[contact, outs.index(c)])
            ax.plot(err, r.f_measured[contact, k], ".", ms=1.5, color=colour, label=f"f_{c} against {c} - {c}_d")
        k_d = getattr(run.controller, "k_d", None)
        if k_d is not None and "x" in outs and contact.any():
            e = 1e3 * (r.ee[contact, 0] - r.q_d[contact, outs.index("x")])
            span = np.linspace(float(e.min()), float(e.max()), 2)
            kx = float(np.asarray(k_d).ravel()[0])
            ax.plot(span, kx * 1e-3 * span, "k--", lw=0.9, label=f"K_d (x - x_d), K_d = {kx:g} N/m")
        ax.set_xlabel("position error during contact [mm]")
        ax.set_ylabel("force on the EE [N]")
        ax.set_title("force against the position error", fontsize=9)
        ax.grid(alpha=0.3)
        ax.legend(fontsize=9, markerscale=6)
        return
    elif panel == "estimate":
        for i in range(robot.n_joints):
            ax.plot(r.t, np.degrees(r.alpha_measured[:, i] - r.alpha[:, i]), label=f"joint {i + 1}")
        ax.set_ylabel("alpha_hat - alpha [deg]")
    ax.set_xlabel("t [s]")
    ax.grid(alpha=0.3)
    ax.legend(fontsize=9, loc="best")


_KNOWN_PANELS = ("q", "tensions", "alpha", "force", "alpha_d", "estimate")


def plot_runs(scenario: Scenario, runs: list[Run], path: str, *, columns: int = 3) -> str:
    """The panels of every run (the scenario's ``output.panels``; "q" becomes one panel per
    coordinate with its reference, and the tracking error, or for a run without a reference
    such as the cobot, its path in the plane with the user's hand), ``columns`` panels a row,
    each run's rows titled; the wall, the contact instants (seed 001 Fig. 26), the desired force
    and the reference's rests (seed 001 Fig. 23's shading) marked. Written to ``path`` (PNG) and
    beside it as SVG; returns ``path``."""
    import matplotlib

    matplotlib.use("Agg")
    import matplotlib.pyplot as plt

    bad = [p for p in scenario.output.get("panels", ["q", "tensions", "alpha"]) if p not in _KNOWN_PANELS]
    if bad:
        raise ScenarioError(f"{scenario.origin}: output.panels: unknown panel {bad[0]!r} (known: {sorted(_KNOWN_PANELS)})")
    layout = []
    for run in runs:
        ev = _events(run)
        layout.append((run, ev, _panels_of(scenario, run, ev)))
    rows_per = [-(-len(p) // columns) for _, _, p in layout]
    fig = plt.figure(figsize=(4.6 * columns, 2.75 * sum(rows_per) + 0.35 * len(runs)))
    grid = fig.add_gridspec(sum(rows_per), columns)
    row0 = 0
    for (run, ev, panels), n_rows in zip(layout, rows_per):
        first = None
        for k, panel in enumerate(panels):
            ax = fig.add_subplot(grid[row0 + k // columns, k % columns])
            first = first or ax
            _run_panel(ax, panel, run, ev, scenario)
        r = run.result
        stop = "" if r.stopped is None else f" - stopped at {r.stopped[0]:.2f} s"
        if first is not None:
            first.set_title(run.label + stop, fontsize=10, loc="left", fontweight="bold")
        row0 += n_rows
    fig.tight_layout()
    _save(fig, path, dpi=100)
    return path


#: the colours of the stability maps: stable, unstable (no equilibrium, or singular: white)
_STABLE, _UNSTABLE = "#fde725", "#2c3e7a"


def _map_key(fig: Figure, singular: bool = True) -> None:
    """The maps' colour key, under the panels."""
    from matplotlib.lines import Line2D
    from matplotlib.patches import Patch

    handles: list[Any] = [Patch(color=_STABLE, label="stable"), Patch(color=_UNSTABLE, label="unstable"),
                          Patch(facecolor="white", edgecolor="0.6", label="no result (see text)")]
    if singular:
        handles.append(Line2D([], [], color="red", lw=1.2, label="det(J_c) = 0 at the equilibria"))
    fig.legend(handles=handles, fontsize=9, loc="lower center", ncol=len(handles), frameon=False)


def _stable_mesh(ax: Axes, a1: np.ndarray, a2: np.ndarray, stable: np.ndarray) -> None:
    from matplotlib.colors import ListedColormap

    ax.pcolormesh(a1, a2, stable.T, cmap=ListedColormap([_UNSTABLE, _STABLE]), vmin=0, vmax=1, shading="nearest",
                  rasterized=True)  # the SVG keeps its text and lines as vectors, the cells as one picture


MapStar = tuple[str, float, float, str]
"""A point marked on a map: (label, first angle [deg], second angle [deg], colour)."""


def map_figure(folder: str, robot: Robot, maps: dict[str, StabilityMap], name: str,
               labels: tuple[str, str] = ("alpha_I", "alpha_II"), *, outputs: str = "xy",
               stars: list[MapStar] | None = None) -> str:
    """Joint-space and task-space panels per map over two reduced angles (yellow: stable, dark
    blue: unstable, white: no result), the singularity curve det(J_c) = 0 computed at the map's
    equilibria (:func:`det_jc_at_equilibria`) in red in both, with a colour key; ``stars``:
    (label, first angle, second angle [deg], colour) marked in the joint-space panels (seed 001
    Figs. 18-19: the numbered configurations, the rest pose) and at their end-effector points.
    Written to ``folder/name`` and as SVG; returns ``name``."""
    import matplotlib.pyplot as plt
    from scipy.interpolate import RegularGridInterpolator

    fig, axes = plt.subplots(1, 2 * len(maps), figsize=(5.0 * 2 * len(maps), 4.9), squeeze=False)
    axes = axes[0]
    any_curve = False
    for col, (law, m) in enumerate(maps.items()):
        a1, a2 = m.axes_deg
        stable = m.stable
        det = det_jc_at_equilibria(robot, m, outputs)
        ax = axes[2 * col]
        _stable_mesh(ax, a1, a2, stable)
        segs: list[np.ndarray] = []
        if np.nanmin(det) < 0 < np.nanmax(det):
            curve = ax.contour(a1, a2, det.T, levels=[0.0], colors="red", linewidths=1.2)
            segs = [np.asarray(v) for v in curve.allsegs[0]]
        ax.set_xlabel(f"{labels[0]} [deg]")
        ax.set_ylabel(f"{labels[1]} [deg]")
        ax.set_title(f"{law}: {100 * m.unstable_share:.1f} % of the feasible points unstable", fontsize=10)
        ax2 = axes[2 * col + 1]
        ee = m.end_effector(robot)
        flat = ee.reshape(-1, 2)
        ax2.scatter(flat[:, 0], flat[:, 1], c=np.where(np.isfinite(stable.ravel()), stable.ravel(), np.nan),
                    cmap=plt.matplotlib.colors.ListedColormap([_UNSTABLE, _STABLE]), vmin=0, vmax=1, s=2, rasterized=True)
        # the singularity curve in the task space: its points carried by the map's own equilibria
        interp = [RegularGridInterpolator((a1, a2), ee[..., k], bounds_error=False) for k in range(2)]
        for seg in segs:
            pts = np.column_stack([f(seg) for f in interp])
            ax2.plot(pts[:, 0], pts[:, 1], color="red", lw=1.0)
        for label, s1, s2, colour in stars or []:
            ax.plot(s1, s2, "*", color=colour, ms=13, mec="black", mew=0.6)
            ax.annotate(label, (s1, s2), textcoords="offset points", xytext=(6, 4), fontsize=9, color="black",
                        fontweight="bold")
            p = np.array([f([[s1, s2]])[0] for f in interp])
            if np.all(np.isfinite(p)):
                ax2.plot(*p, "*", color=colour, ms=13, mec="black", mew=0.6)
                ax2.annotate(label, tuple(p), textcoords="offset points", xytext=(6, 4), fontsize=9, fontweight="bold")
        ax2.set_aspect("equal")
        ax2.set_xlabel("x [m]")
        ax2.set_ylabel("y [m]")
        ax2.set_title(f"{law} in the task space", fontsize=10)
        ax2.grid(alpha=0.3)
        any_curve = any_curve or bool(segs)
    fig.tight_layout(rect=(0, 0.07, 1, 1))
    _map_key(fig, singular=any_curve)
    _save(fig, os.path.join(folder, name), dpi=110)
    return name


def plot_workspace(path: str, ws: FeasibleWorkspace, title: str) -> str:
    """The feasible workspace: on a two-dimensional grid the tension margin over the grid's
    angles (grey: infeasible), and the feasible poses of the end effector in the (x, y) plane
    coloured by the margin; written to ``path``, returned."""
    import matplotlib.pyplot as plt

    two_d = ws.feasible.ndim == 2
    fig, axes = plt.subplots(1, 2 if two_d else 1, figsize=(11.0 if two_d else 5.5, 4.5), squeeze=False)
    axes = axes[0]
    margin = np.where(ws.feasible, ws.margin, np.nan)
    vmax = float(np.nanmax(margin)) if np.any(ws.feasible) else 1.0
    if two_d:
        ax = axes[0]
        a1, a2 = ws.axes_deg
        ax.pcolormesh(a1, a2, np.where(ws.feasible, 1.0, np.nan).T * 0.0, cmap="Greys", shading="nearest")
        mesh = ax.pcolormesh(a1, a2, margin.T, cmap="viridis", vmin=0.0, vmax=vmax, shading="nearest")
        ax.set_facecolor("0.85")
        names = ("alpha_1", "alpha_2") if ws.kind == "wrench-feasible" else ("alpha_I", "alpha_II")
        ax.set_xlabel(f"{names[0]} [deg]")
        ax.set_ylabel(f"{names[1]} [deg]")
        ax.set_title("tension margin [N] (grey: infeasible)", fontsize=10)
        fig.colorbar(mesh, ax=ax, label="margin [N]")
    ax = axes[-1]
    ee = ws.ee.reshape(-1, 3)
    ok = ws.feasible.ravel()
    ax.scatter(ee[~ok, 0], ee[~ok, 1], s=3, c="0.8", label="infeasible")
    points = ax.scatter(ee[ok, 0], ee[ok, 1], s=4, c=ws.margin.ravel()[ok], cmap="viridis", vmin=0.0, vmax=vmax,
                        label="feasible")
    if not two_d:
        fig.colorbar(points, ax=ax, label="margin [N]")
    ax.set_aspect("equal")
    ax.set_xlabel("x [m]")
    ax.set_ylabel("y [m]")
    area = "" if ws.area is None else f", {1e4 * ws.area:.1f} cm^2"
    ax.set_title(f"{ws.kind}: {100 * ws.share:.1f} % of the grid{area}", fontsize=10)
    ax.legend(fontsize=9, loc="best")
    fig.suptitle(title, fontsize=11)
    fig.tight_layout()
    fig.savefig(path, dpi=110)
    plt.close(fig)
    return path


def plot_spring_study(folder: str, rows: list[dict[str, Any]], name: str = "study-3j3c-springs.png") -> str:
    """The spring study of the 3J3C degenerate robot: the PCTC unstable share and the
    tension-feasible workspace over (k_left, k_right); written to ``folder/name``."""
    import json

    import matplotlib.pyplot as plt

    ok = [r for r in rows if r["error"] is None]
    k_l = sorted({json.loads(r["parameters"])["k_left"][0] for r in ok})
    k_r = sorted({json.loads(r["parameters"])["k_right"][0] for r in ok})
    fig, axes = plt.subplots(1, 2, figsize=(11.0, 4.3))
    for ax, (metric, label) in zip(axes, (("pctc_unstable_share", "PCTC unstable share [%]"),
                                          ("workspace_share", "tension-feasible share [%]"))):
        grid = np.full((len(k_r), len(k_l)), np.nan)
        for r in ok:
            p = json.loads(r["parameters"])
            grid[k_r.index(p["k_right"][0]), k_l.index(p["k_left"][0])] = 100.0 * r[metric]
        mesh = ax.pcolormesh(k_l, k_r, grid, shading="nearest", cmap="viridis")
        digits = 2 if metric == "pctc_unstable_share" else 1
        for (i, j), v in np.ndenumerate(grid):
            ax.text(k_l[j], k_r[i], f"{v:.{digits}f}", ha="center", va="center", fontsize=9, color="w")
        fig.colorbar(mesh, ax=ax, label=label)
        ax.set_xlabel("k_left [N/m] (every joint)")
        ax.set_ylabel("k_right [N/m] (every joint)")
        ax.set_title(label, fontsize=10)
    fig.tight_layout()
    _save(fig, os.path.join(folder, name), dpi=110)
    return name


def plot_routing_study(folder: str, rows: list[dict[str, Any]], front: list[dict[str, Any]],
                       name: str = "study-10j4c-routing.png") -> str:
    """The seed 003 §8 routing study: each design's tension-feasible share against its PCTC
    unstable share, by strategy, the Pareto front (``front``) joined and labelled with its
    splits; written to ``folder/name``."""
    import json

    import matplotlib.pyplot as plt

    colours = {"side-routed": "tab:orange", "hybrid": "tab:blue", "strut-routed": "tab:green"}
    fig, ax = plt.subplots(figsize=(8.0, 5.0))
    for strategy, colour in colours.items():
        mine = [r for r in rows if json.loads(r["parameters"])["routing"]["strategy"] == strategy
                and r["workspace_share"] is not None and r["pctc_unstable_share"] is not None]
        done = [r for r in mine if r.get("motion_max_tension") is not None]
        ax.scatter([100 * r["pctc_unstable_share"] for r in mine], [100 * r["workspace_share"] for r in mine], s=28,
                   color=colour, label=f"{strategy} ({len(mine)} splits)")
        ax.scatter([100 * r["pctc_unstable_share"] for r in done], [100 * r["workspace_share"] for r in done], s=110,
                   facecolors="none", edgecolors="black", lw=1.0)
    ordered = sorted(front, key=lambda r: r["pctc_unstable_share"])
    ax.plot([100 * r["pctc_unstable_share"] for r in ordered], [100 * r["workspace_share"] for r in ordered], "k--", lw=0.8,
            label="Pareto front")
    for r in ordered:
        split = json.loads(r["parameters"])["routing"]["split"]
        ax.annotate("-".join(map(str, split)), (100 * r["pctc_unstable_share"], 100 * r["workspace_share"]),
                    textcoords="offset points", xytext=(5, 4), fontsize=9)
    ax.scatter([], [], s=110, facecolors="none", edgecolors="black", label="bird-neck motion completed")
    ax.set_xlabel("PCTC unstable share of the stability map [%]")
    ax.set_ylabel("tension-feasible share of the reduced-angle grid [%]")
    ax.set_title("Ten X-joints, four cables: routing strategies and splits into metamodules", fontsize=11)
    ax.grid(alpha=0.3)
    ax.legend(fontsize=9)
    fig.tight_layout()
    _save(fig, os.path.join(folder, name), dpi=110)
    return name


def plot_cable_count_study(folder: str, rows: list[dict[str, Any]], name: str = "study-3x-cables.png") -> str:
    """The seed 003 §2.2 study: the wrench-feasible share of the 3-X robot against its number
    of cables, one bar per f_max; written to ``folder/name``."""
    import json

    import matplotlib.pyplot as plt

    designs = sorted({json.loads(r["parameters"])["routing"]["name"] for r in rows})
    f_maxes = sorted({json.loads(r["parameters"])["f_max"] for r in rows})
    fig, ax = plt.subplots(figsize=(8.0, 4.2))
    width = 0.8 / max(len(f_maxes), 1)
    for k, f_max in enumerate(f_maxes):
        shares = []
        for d in designs:
            match = [r for r in rows if (json.loads(r["parameters"])["f_max"], json.loads(r["parameters"])["routing"]["name"])
                     == (f_max, d) and r["workspace_share"] is not None]
            shares.append(100 * match[0]["workspace_share"] if match else np.nan)
        x = np.arange(len(designs)) + (k - (len(f_maxes) - 1) / 2) * width
        bars = ax.bar(x, shares, width, label=f"f_max = {f_max:g} N")
        ax.bar_label(bars, fmt="%.1f", fontsize=9)
    ax.set_xticks(np.arange(len(designs)), designs, fontsize=9)
    ax.set_ylabel("wrench-feasible share of the joint grid [%]")
    ax.set_ylim(0, 110)
    ax.set_title("The 3-X robot with 3 to 6 cables (tensions >= 2 N, a +-3 N force box)", fontsize=11)
    ax.legend(fontsize=9)
    fig.tight_layout()
    _save(fig, os.path.join(folder, name), dpi=110)
    return name


def plot_two_plants(folder: str, ours: Any, theirs: Any, name: str = "mujoco-fig11-two-plants.png") -> str:
    """The same run on the xjoint plant and on the MuJoCo plant: the end-effector coordinates and
    the force on the wall against time, and their differences; written to ``folder/name``."""
    import matplotlib.pyplot as plt

    fig, axes = plt.subplots(3, 1, figsize=(9.0, 7.5), sharex=True)
    for label, run, style in (("xjoint plant", ours, "-"), ("MuJoCo plant", theirs, "--")):
        axes[0].plot(run.t, run.ee[:, 0], style, color="tab:blue", label=f"x, {label}")
        axes[0].plot(run.t, run.ee[:, 1], style, color="tab:orange", label=f"y, {label}")
        axes[1].plot(run.t, run.f_ext[:, 0], style, color="black", label=label)
    axes[0].set_ylabel("end effector [m]")
    axes[0].legend(fontsize=9, ncol=2)
    axes[1].set_ylabel("force on the wall, x [N]")
    axes[1].legend(fontsize=9)
    axes[2].plot(ours.t, 1e3 * np.hypot(*(theirs.ee[:, :2] - ours.ee[:, :2]).T), color="tab:purple",
                 label="end-effector distance [mm]")
    axes[2].plot(ours.t, theirs.f_ext[:, 0] - ours.f_ext[:, 0], color="tab:red", label="wall force difference [N]")
    axes[2].set_ylabel("MuJoCo - xjoint")
    axes[2].set_xlabel("t [s]")
    axes[2].legend(fontsize=9)
    for ax in axes:
        ax.grid(alpha=0.3)
    fig.tight_layout()
    _save(fig, os.path.join(folder, name), dpi=110)
    return name


def plot_latency(hist_csv: str, out: str) -> str:
    """The latency histograms of ``xjoint-rt-latency --histogram FILE`` (the C ABI): one panel
    per timing (the controller step alone, the sensor chain plus the step), one line per case,
    the share of the control periods per log-spaced bin against the latency, both axes
    logarithmic so that the tail's few periods in a million show; written to ``out``."""
    import csv
    from collections import defaultdict

    import matplotlib.pyplot as plt

    data: dict[tuple[str, str], list[tuple[float, float, int]]] = defaultdict(list)
    with open(hist_csv) as f:
        for row in csv.DictReader(f):
            data[(row["timing"], row["case"])].append((float(row["bin_low_us"]), float(row["bin_high_us"]), int(row["count"])))
    present = {t for t, _ in data}
    timings = [t for t in ("step", "sensors+step") if t in present] + sorted(present - {"step", "sensors+step"})
    fig, axes = plt.subplots(1, max(len(timings), 1), figsize=(6 * max(len(timings), 1), 4.4), sharey=True, squeeze=False)
    for ax, timing in zip(axes[0], timings):
        for (t, case), bins in sorted(data.items()):
            if t != timing:
                continue
            total = sum(c for _, _, c in bins)
            centres = [(lo * hi) ** 0.5 for lo, hi, _ in bins]
            ax.step(centres, [c / total for _, _, c in bins], where="mid", label=case)
        ax.set_xscale("log")
        ax.set_yscale("log")
        ax.set_xlabel("latency [us]")
        ax.set_title(f"{timing} (C ABI)", fontsize=10)
        ax.grid(True, which="both", alpha=0.3)
    axes[0][0].set_ylabel("share of control periods per bin")
    axes[0][-1].legend(fontsize=9)
    fig.tight_layout()
    fig.savefig(out, dpi=110)
    plt.close(fig)
    return out


def plot_configurations(folder: str, robot: Robot, configurations: dict[str, np.ndarray],
                        paths: list[tuple[str, str]], name: str, title: str,
                        extra: dict[str, np.ndarray] | None = None, *, wall_x: float | None = None,
                        trace: np.ndarray | None = None, prefix: str = "configuration ") -> str:
    """Seed 001 Figs. 17 and 25 (and seed 000 Figs. 4, 14, seed 003 Fig. 10): the robot drawn at
    numbered configurations (joint angles [rad]), the straight end-effector paths between them as
    arrows, each end point numbered; ``extra``: other poses drawn dashed (key "K:label" for panel
    K); ``wall_x``: a wall drawn at x; ``trace``: an end-effector path [m] (N x 2) drawn dotted.
    Written to ``folder/name`` and as SVG; returns ``name``."""
    import matplotlib.pyplot as plt

    keys = list(configurations)
    fig, axes = plt.subplots(1, len(keys), figsize=(3.3 * len(keys), 4.6), sharex=True, sharey=True, squeeze=False)
    ee = {k: robot.end_effector(a)[:2] for k, a in configurations.items()}
    for ax, k in zip(axes[0], keys):
        draw_robot(robot, configurations[k], ax=ax, show_springs=False,
                   title=f"{prefix}{k}\nalpha = {_fmt(np.degrees(configurations[k]), 1)} deg")
        ax.title.set_fontsize(9)
        if wall_x is not None:
            ax.axvline(wall_x, color="0.3", lw=3.0, alpha=0.6, label=f"wall x = {wall_x:g} m")
        if trace is not None:
            ax.plot(trace[:, 0], trace[:, 1], ":", color="tab:purple", lw=1.2, label="end-effector path")
        for name_, a in (extra or {}).items():
            if name_.startswith(k + ":"):
                pts = robot.joint_points(a)
                for a_, b_, c_, d_ in pts:
                    ax.plot(*np.array([a_, b_, d_, c_, a_]).T, "--", color="tab:purple", lw=1.0)
                e = robot.end_effector(a)
                ax.plot(e[0], e[1], "s", color="tab:purple", ms=5, label=name_.split(":", 1)[1])
        for a_, b_ in paths:
            p, q = ee[a_], ee[b_]
            ax.annotate("", q, p, arrowprops={"arrowstyle": "->", "color": "tab:green", "lw": 1.2})
        for j, e in ee.items():
            if not paths and j != k:
                continue
            ax.plot(*e, "*", color="red" if j != k else "crimson", ms=9, mec="black", mew=0.5)
            ax.annotate(j, tuple(e), textcoords="offset points", xytext=(4, 3), fontsize=9, fontweight="bold")
        if ax is axes[0][0]:
            ax.legend(fontsize=9, loc="lower left", frameon=False)
        elif any(n.startswith(k + ":") for n in (extra or {})):
            handles = [h for h in ax.get_legend_handles_labels()[0] if h.get_label().startswith("where")
                       or h.get_label() in {n.split(":", 1)[1] for n in (extra or {})}]
            ax.legend(handles=handles, fontsize=9, loc="lower left", frameon=False)
        else:
            legend = ax.get_legend()
            if legend is not None:
                legend.remove()
    fig.suptitle(title, fontsize=11)
    fig.tight_layout(rect=(0, 0, 1, 0.95))
    _save(fig, os.path.join(folder, name), dpi=110)
    return name


def plot_contact_spikes(folder: str, rows: list[dict[str, Any]], name: str = "discussion-contact-spike.png") -> str:
    """The wall force's spike at the first contact against the end effector's speed towards the
    wall, for PHFMC and the admittance (rows of :func:`xjoint.papers.seed000.contact_spike_study`):
    the scenarios as they are (large marks), the approach durations (joined), the wall stiffness and
    M_d (small marks, labelled); and the tensions' swing after contact. Written with its SVG."""
    import matplotlib.pyplot as plt

    fig, axes = plt.subplots(1, 2, figsize=(12, 4.6))
    colours = {"PHFMC": "tab:red", "admittance": "tab:blue"}
    for law, colour in colours.items():
        mine = [r for r in rows if r["law"] == law]
        sweep = [r for r in mine if "duration" in r]
        for ax, key in zip(axes, ("spike", "tension_swing")):
            ax.plot([r["speed"] for r in sweep], [r[key] for r in sweep], "o-", color=colour,
                    label=f"{law}: first move to x = -0.25 m in 1-3 s")
            base = mine[0]
            ax.plot(base["speed"], base[key], "*", color=colour, ms=16, mec="black", label=f"{law}: the scenario")
            m_d = [r for r in mine[1:] if r["setting"].startswith("M_d")]
            others = [r for r in mine[1:] if "duration" not in r]
            for k, r in enumerate(others):
                ax.plot(r["speed"], r[key], "s", color=colour, ms=5, mfc="white")
                if key == "spike" and r in m_d:
                    continue  # the spikes of the M_d runs fall on one another: one label below
                ax.annotate(r["setting"], (r["speed"], r[key]), textcoords="offset points", xytext=(5, -3 - 10 * (k % 2)),
                            fontsize=9, color=colour)
            if key == "spike" and m_d:
                ax.annotate(", ".join(r["setting"] for r in m_d), (m_d[0]["speed"], min(r[key] for r in m_d)),
                            textcoords="offset points", xytext=(-150, -22), fontsize=9, color=colour)
    axes[0].set_ylabel("largest wall force in the 0.5 s after contact [N]")
    axes[1].set_ylabel("largest tension swing (peak to peak) in that 0.5 s [N]")
    for ax in axes:
        ax.set_xlabel("end-effector speed towards the wall at contact [m/s]")
        ax.grid(alpha=0.3)
    axes[0].legend(fontsize=9, loc="upper left")
    axes[0].set_title("contact spike against the approach speed", fontsize=10)
    axes[1].set_title("tension swing at contact", fontsize=10)
    fig.tight_layout()
    _save(fig, os.path.join(folder, name), dpi=110)
    return name


def plot_cobot_steps(folder: str, steps: dict[float, tuple[np.ndarray, np.ndarray, np.ndarray]],
                     name: str = "discussion-cobot-oscillation.png") -> str:
    """The cobot's end effector when the hand's anchor jumps 2 cm in 0.15 s, one line per D_d
    (``steps``: D_d -> (t, x_EE, x_anchor) from :func:`xjoint.papers.seed000.cobot_oscillation_study`)."""
    import matplotlib.pyplot as plt

    fig, ax = plt.subplots(figsize=(8, 4))
    first = True
    for d_d, (t, x, anchor) in steps.items():
        if first:
            ax.plot(t, 1e3 * anchor, "k:", lw=1.5, label="hand anchor")
            first = False
        ax.plot(t, 1e3 * x, label=f"end effector, D_d = {d_d:g} N s/m")
    ax.set_xlabel("t [s]")
    ax.set_ylabel("x [mm]")
    ax.set_title("cobot (M_d = 2, K_d = 0), hand 300 N/m, 5 N s/m: a quick 2 cm move of the hand", fontsize=10)
    ax.grid(alpha=0.3)
    ax.legend(fontsize=9)
    fig.tight_layout()
    _save(fig, os.path.join(folder, name), dpi=110)
    return name


def plot_friction_error(folder: str, fe: dict[str, Any], name: str = "sim-seed000-fig13.png") -> str:
    """Seed 000 Fig. 13: under the admittance on the wall, the error y_d - y against time beside
    -f_y / K_d (the steady error a friction force f_y leaves), and the error against f_y with the
    fitted and the expected slopes (``fe``: :func:`xjoint.papers.seed000.friction_error`)."""
    import matplotlib.pyplot as plt

    fig, (ax1, ax2) = plt.subplots(1, 2, figsize=(12, 4.2))
    ax1.plot(fe["t"], 1e3 * fe["error"], ".", ms=1.5, color="tab:blue", label="y_d - y")
    ax1.plot(fe["t"], -1e3 * fe["f_y"] / fe["k_d"], ".", ms=1.5, color="tab:red", label="-f_y / K_d")
    ax1.set_xlabel("t [s] (in contact)")
    ax1.set_ylabel("[mm]")
    ax1.set_title("vertical error and friction along the wall (seed 000 Fig. 13)", fontsize=10)
    ax1.legend(fontsize=9, markerscale=6)
    ax1.grid(alpha=0.3)
    ax2.plot(fe["f_y"], 1e3 * fe["error"], ".", ms=1.5, color="tab:blue", label="samples")
    f = np.linspace(float(np.min(fe["f_y"])), float(np.max(fe["f_y"])), 2)
    ax2.plot(f, 1e3 * fe["expected"] * f, "k--", label=f"-1/K_d = {1e3 * fe['expected']:.1f} mm/N")
    ax2.plot(f, 1e3 * fe["slope"] * f, color="tab:red",
             label=f"fit: {1e3 * fe['slope']:.2f} mm/N (r = {fe['correlation']:.2f})")
    ax2.set_xlabel("f_y (sensor) [N]")
    ax2.set_ylabel("y_d - y [mm]")
    ax2.legend(fontsize=9, markerscale=6)
    ax2.grid(alpha=0.3)
    fig.tight_layout()
    _save(fig, os.path.join(folder, name), dpi=110)
    return name


def plot_tension_error(folder: str, forces: np.ndarray, constant: np.ndarray, model2: np.ndarray,
                       colours: list[str], name: str = "ident-3x-fig6.png") -> str:
    """Seed 003 Fig. 6: the tension rebuilt by the constant-stiffness model minus the tension from
    the forces, against the latter, per cable in its colour; beside it the same for model 2."""
    import matplotlib.pyplot as plt

    fig, axes = plt.subplots(1, 2, figsize=(12, 4.2), sharey=True)
    for ax, model, title in ((axes[0], constant, "constant stiffness (seed 003 Fig. 6)"),
                             (axes[1], model2, "stiffness growing with tension (model 2)")):
        for j, colour in enumerate(colours):
            ax.plot(forces[::5, j], (model - forces)[::5, j], ".", ms=1.5, color=colour, label=f"cable {j + 1}")
        ax.axhline(0.0, color="black", lw=0.6)
        ax.set_xlabel("tension from the forces [N]")
        ax.set_title(title, fontsize=10)
        ax.grid(alpha=0.3)
    axes[0].set_ylabel("model - forces [N]")
    axes[0].legend(fontsize=9, markerscale=6)
    fig.tight_layout()
    _save(fig, os.path.join(folder, name), dpi=110)
    return name


def plot_map_line(path: str, axis_deg: np.ndarray, m: StabilityMap, title: str) -> str:
    """A map over one reduced angle: the largest real part of the poles, written to ``path``."""
    import matplotlib.pyplot as plt

    fig, ax = plt.subplots(figsize=(6, 3.5))
    ax.plot(axis_deg, m.max_real)
    ax.axhline(0.0, color="black", lw=0.8)
    ax.set_xlabel("reduced angle [deg]")
    ax.set_ylabel("max real part of the poles [1/s]")
    ax.set_title(title, fontsize=9)
    fig.tight_layout()
    fig.savefig(path, dpi=130)
    plt.close(fig)
    return path


def plot_fmin_sweep(folder: str, sweep: dict[str, np.ndarray], robot: Robot) -> list[str]:
    """Seed 001 Figs. 3-4: the 6J4C's angles and sigma_min(Z) / sigma_max(Z) against f_min, and
    its poses at the first and the last f_min; returns the two file names."""
    import matplotlib.pyplot as plt

    groups, _ = robot.metamodules()
    f = sweep["f_min"]
    fig, (ax1, ax2) = plt.subplots(1, 2, figsize=(11, 4))
    for g, joints in enumerate(groups):
        for k, i in enumerate(joints):
            ax1.plot(f, np.degrees(sweep["alpha"][:, i]), color=_METAMODULE_COLORS[g % 5], ls="-" if k == 0 else "--",
                     label=f"alpha{i + 1}")
    ax1.set_xlabel("f_min [N]")
    ax1.set_ylabel("joint angle [deg]")
    ax1.set_title("6J4C at [x, y] = [-0.26, 0.36] m, gamma = pi/4 (seed 001 Fig. 3)", fontsize=10)
    ax1.legend(fontsize=9, ncol=3)
    ax1.grid(alpha=0.3)
    ax2.semilogy(f, sweep["sigma_ratio"], color="black", marker=".", ms=3)
    ax2.set_xlabel("f_min [N]")
    ax2.set_ylabel("sigma_min(Z) / sigma_max(Z)")
    ax2.set_title("conditioning of Z: smallest over largest singular value (seed 001 Fig. 4)", fontsize=10)
    ax2.grid(alpha=0.3, which="both")
    fig.tight_layout()
    names = ["statics-6j4c-angles.png"]
    _save(fig, os.path.join(folder, names[0]), dpi=130)
    fig, axes = plt.subplots(1, 2, figsize=(9, 4.5))
    for ax, idx in zip(axes, (0, len(f) - 1)):
        draw_robot(robot, sweep["alpha"][idx], ax=ax, show_springs=False,
                   title=f"f_min = {f[idx]:.0f} N, alpha = {_fmt(np.degrees(sweep['alpha'][idx]), 1)} deg")
        ax.title.set_fontsize(9)
    fig.tight_layout()
    names.append("statics-6j4c-poses.png")
    _save(fig, os.path.join(folder, names[1]), dpi=130)
    return names


def plot_sweep_2j2c(folder: str, s: dict[str, np.ndarray], paper_deg: dict[str, tuple[float, float]],
                    clip: float = 12.0) -> str:
    """Seed 001 Figs. 6-7 and 12-13: the 2J2C's largest real part under CTC and PCTC (the paper's
    unstable intervals shaded) on a linear axis of +-``clip`` 1/s, the values beyond it drawn at its
    edge with their largest printed; the indicators B_q, K_q, B_q' along alpha_1 = alpha_2 each on
    its own linear axis with its unit (B_q' has a pole: the axis holds 4x its median magnitude and
    the rest is marked), their sign changes dotted."""
    import matplotlib.pyplot as plt

    a = s["alpha_deg"]
    fig = plt.figure(figsize=(12, 5.6))
    grid = fig.add_gridspec(3, 2, width_ratios=(1.25, 1.0))
    ax1 = fig.add_subplot(grid[:, 0])
    notes = []
    for name, color in (("CTC", "tab:red"), ("PCTC", "tab:blue")):
        v = s[name]
        ax1.plot(a, np.clip(v, -clip, clip), color=color, label=f"{name}, xjoint")
        off = np.isfinite(v) & (np.abs(v) > clip)
        if off.any():
            ax1.plot(a[off], np.clip(v[off], -clip, clip), ".", color=color, ms=3)
            notes.append(f"{name} beyond +{clip:g} 1/s on {100 * off.mean():.0f} % of the axis, up to {np.nanmax(v):.2g} 1/s")
        lo, hi = paper_deg[name]
        ax1.axvspan(lo, hi, color=color, alpha=0.12, label=f"{name} unstable, seed 001")
    ax1.axhline(0.0, color="black", lw=0.8)
    ax1.set_ylim(-clip * 1.05, clip * 1.05)
    ax1.set_xlabel("alpha_1 = alpha_2 [deg]")
    ax1.set_ylabel("largest real part of the poles [1/s]")
    ax1.set_title("2J2C, q = x, omega = 10 (seed 001 Figs. 6 and 12)", fontsize=10)
    if notes:
        ax1.text(0.02, 0.02, "\n".join(notes) + "\n(dots: drawn at the axis edge)", transform=ax1.transAxes,
                 fontsize=9, va="bottom")
    ax1.legend(fontsize=9, loc="upper left")
    ax1.grid(alpha=0.3)
    units = {"B_q": ("B_q = J_q M^-1 T", "[1/(kg m)]", "tab:red"), "K_q": ("K_q = J_q K^-1 T", "[1/N]", "black"),
             "B_q_prime": ("B_q' = (P M J_q^+)^-1 P T", "[1/(kg m)]", "tab:blue")}
    for row, (k, (label, unit, color)) in enumerate(units.items()):
        ax = fig.add_subplot(grid[row, 1])
        v = s[k]
        lim = 4.0 * float(np.median(np.abs(v))) if k == "B_q_prime" else 1.1 * float(np.nanmax(np.abs(v)))
        ax.plot(a, np.clip(v, -lim, lim), color=color, label=label)
        off = np.abs(v) > lim
        if off.any():
            ax.plot(a[off], np.clip(v[off], -lim, lim), ".", color=color, ms=2, label=f"beyond +-{lim:.3g} (a pole)")
        for i in np.flatnonzero(np.diff(np.sign(v))):
            if abs(v[i]) < lim and abs(v[i + 1]) < lim:
                ax.axvline(a[i], color=color, ls=":", lw=0.9)
        ax.axhline(0.0, color="black", lw=0.6)
        ax.set_ylim(-lim * 1.05, lim * 1.05)
        ax.set_ylabel(unit)
        ax.legend(fontsize=9, loc="upper left")
        ax.grid(alpha=0.3)
        if row == 0:
            ax.set_title("indicators (seed 001 Figs. 7 and 13; dotted: sign changes)", fontsize=10)
        if row == 2:
            ax.set_xlabel("alpha_1 = alpha_2 [deg]")
    fig.tight_layout()
    _save(fig, os.path.join(folder, "stability-2j2c.png"), dpi=120)
    return "stability-2j2c.png"


def plot_friction_map(folder: str, fv: dict[str, np.ndarray], paper_deg: tuple[float, float]) -> str:
    """Seed 001 Fig. 12: where PCTC is stable over (alpha, f_v), the paper's interval in red."""
    import matplotlib.pyplot as plt
    from matplotlib.colors import ListedColormap
    from matplotlib.lines import Line2D
    from matplotlib.patches import Patch

    fig, ax = plt.subplots(figsize=(6.5, 4.4))
    unstable = (fv["max_real"] > -1e-9).astype(float)
    ax.pcolormesh(fv["alpha_deg"], fv["f_v"], 1.0 - unstable, cmap=ListedColormap([_UNSTABLE, _STABLE]), vmin=0, vmax=1,
                  shading="nearest", rasterized=True)
    ax.legend(handles=[Patch(color=_STABLE, label="stable"), Patch(color=_UNSTABLE, label="unstable"),
                       Line2D([], [], color="red", lw=0.8, label="seed 001's interval")], fontsize=9, loc="lower left")
    ax.set_yscale("log")
    ax.axvline(paper_deg[0], color="red", lw=0.8)
    ax.axvline(paper_deg[1], color="red", lw=0.8)
    ax.set_xlabel("alpha_1 = alpha_2 [deg]")
    ax.set_ylabel("f_v [N m s/rad]")
    ax.set_title("2J2C, PCTC on q = x over alpha and f_v (seed 001 Fig. 12)", fontsize=10)
    fig.tight_layout()
    _save(fig, os.path.join(folder, "stability-2j2c-friction.png"), dpi=120)
    return "stability-2j2c-friction.png"


def plot_map_sections(folder: str, axis_deg: np.ndarray, maps: dict[str, StabilityMap], sections: list[float],
                      name: str, robot: Robot | None = None, outputs: str = "xyg") -> str:
    """Seed 001 Figs. 10 and 15: one panel per law and section of alpha_I over (alpha_II, alpha_III),
    with the colour key and (given ``robot``) the singularity curve det(J_c) = 0 at the equilibria."""
    import matplotlib.pyplot as plt

    fig, axes = plt.subplots(len(maps), len(sections), figsize=(3.4 * len(sections), 3.3 * len(maps) + 0.5),
                             squeeze=False)
    any_curve = False
    for row, (law, m) in enumerate(maps.items()):
        det = det_jc_at_equilibria(robot, m, outputs) if robot is not None else None
        for col, sec in enumerate(sections):
            ax = axes[row, col]
            _stable_mesh(ax, axis_deg, axis_deg, m.stable[col])
            if det is not None and np.nanmin(det[col]) < 0 < np.nanmax(det[col]):
                ax.contour(axis_deg, axis_deg, det[col].T, levels=[0.0], colors="red", linewidths=1.1)
                any_curve = True
            share = float(np.nanmean(1.0 - m.stable[col])) if np.isfinite(m.stable[col]).any() else float("nan")
            ax.set_title(f"{law}, alpha_I = {sec:g} deg: {100 * share:.0f} % unstable", fontsize=9)
            ax.set_xlabel("alpha_II [deg]")
            ax.set_ylabel("alpha_III [deg]")
    fig.tight_layout(rect=(0, 0.06, 1, 1))
    _map_key(fig, singular=any_curve)
    _save(fig, os.path.join(folder, name), dpi=100)
    return name


def plot_wall_paths(folder: str, ys: np.ndarray, curves: dict[str, np.ndarray], wall_x: float,
                    clip: float = 15.0) -> str:
    """Seed 000 Figs. 5 and 7: one panel per curve of the largest real part along the wall, on a
    linear axis of +-``clip`` 1/s (the slow poles, which decide the stable side, stay readable);
    the unstable intervals shaded red, the values beyond the axis drawn at its edge and their
    largest printed (the unstable pole there is real and fast)."""
    import matplotlib.pyplot as plt

    fig, axes = plt.subplots(1, len(curves), figsize=(4.2 * len(curves), 3.9), squeeze=False, sharey=True)
    for ax, (label, v) in zip(axes[0], curves.items()):
        v = np.asarray(v, dtype=float)
        unstable = np.isfinite(v) & (v > -1e-9)
        edges = np.flatnonzero(np.diff(np.concatenate([[0], unstable.astype(int), [0]])))
        for k, (a, b) in enumerate(zip(edges[::2], edges[1::2])):
            ax.axvspan(ys[a], ys[b - 1], color="tab:red", alpha=0.15, lw=0, label="unstable" if k == 0 else None)
        ax.plot(ys, np.clip(v, -clip, clip), color="tab:blue", label="max Re(pole)")
        off = np.isfinite(v) & (np.abs(v) > clip)
        if off.any():
            ax.plot(ys[off], np.clip(v[off], -clip, clip), ".", color="tab:red", ms=3, label=f"beyond +-{clip:g} 1/s")
            top = float(np.nanmax(np.abs(v[off])))
            ax.annotate(f"up to {np.sign(v[off][np.argmax(np.abs(v[off]))]) * top:+.2g} 1/s", (0.03, 0.93),
                        xycoords="axes fraction", fontsize=9, color="tab:red")
        ax.axhline(0.0, color="black", lw=0.8)
        ax.set_ylim(-clip * 1.05, clip * 1.05)
        ax.set_xlabel(f"y_EE [m] on the wall x = {wall_x:g} m")
        ax.set_title(label, fontsize=10)
        ax.grid(alpha=0.3)
        ax.legend(fontsize=9, loc="lower right")
    axes[0][0].set_ylabel("largest real part of the poles [1/s]")
    fig.tight_layout()
    _save(fig, os.path.join(folder, "stability-4j3c-wall.png"), dpi=110)
    return "stability-4j3c-wall.png"


def plot_identification(folder: str, s: Samples, reconstruction: tuple[Any, ...], noise: float) -> str:
    """Seed 003 Figs. 4, 5 and 7 style: joint 1's torque reconstructed with and without friction,
    cable 1's tension from the forces and from the constant-stiffness and the model-2 cable law."""
    import matplotlib.pyplot as plt

    gm, grf, gr, lin, var = reconstruction
    fig, axes = plt.subplots(3, 1, figsize=(10, 8.5), sharex=True)
    axes[0].plot(s.t, gm[:, 0], color="tab:blue", lw=2.5, alpha=0.6, label="Gamma_m = Z f")
    axes[0].plot(s.t, grf[:, 0], color="tab:green", lw=0.9, label="Gamma_rf (with friction)")
    axes[0].plot(s.t, gr[:, 0], color="tab:red", lw=0.9, label="Gamma_r (no friction)")
    axes[0].set_ylabel("joint 1 torque [N m]")
    axes[0].set_title(f"seed 003 Fig. 4 style, camera noise {noise:g} deg", fontsize=9)
    for ax, (forces, model), title in ((axes[1], lin, "Fig. 5 style: constant stiffness"),
                                       (axes[2], var, "Fig. 7 style: stiffness growing with tension")):
        ax.plot(s.t, forces[:, 0], color="black", lw=0.9, label="from the forces (Eq. 55)")
        ax.plot(s.t, model[:, 0], color="tab:orange", lw=0.9, label="from the cable model")
        ax.set_ylabel("cable 1 tension [N]")
        ax.set_title(title, fontsize=9)
    for ax in axes:
        ax.legend(fontsize=9, loc="upper right")
        ax.grid(alpha=0.3)
    axes[-1].set_xlabel("t [s]")
    fig.tight_layout()
    _save(fig, os.path.join(folder, "ident-3x.png"), dpi=110)
    return "ident-3x.png"


__all__ = ["plot_contact_spikes", "plot_cobot_steps", "plot_configurations", "det_jc_at_equilibria",
           "plot_routing_study", "plot_cable_count_study", "plot_two_plants", "plot_latency",
           "draw_robot", "save_drawing", "cable_paths", "plot_runs", "map_figure", "plot_map_line", "plot_fmin_sweep",
           "plot_sweep_2j2c", "plot_friction_map", "plot_map_sections", "plot_wall_paths", "plot_identification"]


def plot_pulley_contact(folder: str, maps: list[ContactMap], name: str) -> str:
    """Which pulleys each cable touches over a map of two joint angles
    (:func:`xjoint.papers.pulley_contact.contact_map`): one panel per cable, the colour the
    number of its pulleys a taut cable leaves (0: the papers' model holds), grey where the
    taut path is not defined; written to ``folder/name``."""
    import matplotlib.pyplot as plt
    from matplotlib.colors import BoundaryNorm, ListedColormap

    most = max(len(m.pulleys) for m in maps)
    colours = ["#ffffff", "#fdd49e", "#fc8d59", "#d7301f", "#7f0000", "#3f007d", "#000000"][: most + 1]
    cmap = ListedColormap(colours)
    cmap.set_bad("#bbbbbb")
    norm = BoundaryNorm(np.arange(-0.5, len(colours) + 0.5), len(colours))
    fig, axes = plt.subplots(1, len(maps), figsize=(3.6 * len(maps) + 1.2, 3.8), squeeze=False)
    image = None
    for ax, m in zip(axes[0], maps):
        lost = np.where(m.defined, (~m.touched).sum(axis=2), np.nan).astype(float)
        deg = np.degrees(m.angles)
        image = ax.pcolormesh(deg, deg, np.ma.masked_invalid(lost.T), cmap=cmap, norm=norm, shading="nearest")
        ax.set_xlabel(f"alpha_{m.joints[0] + 1} [deg]")
        ax.set_title(f"{m.cable}: {len(m.pulleys)} pulley{'' if len(m.pulleys) == 1 else 's'}", fontsize=10)
        ax.set_aspect("equal")
    axes[0][0].set_ylabel(f"alpha_{maps[0].joints[1] + 1} [deg]")
    if image is not None:
        bar = fig.colorbar(image, ax=list(axes[0]), ticks=range(len(colours)), fraction=0.03)
        bar.set_label("pulleys left by the taut cable")
    fig.suptitle(f"{maps[0].robot}: pulleys a taut cable leaves (other joints at 0)", fontsize=11)
    path = os.path.join(folder, name)
    _save(fig, path, dpi=110, bbox_inches="tight")
    return path


def plot_capstan_hysteresis(folder: str, sweep: dict[str, np.ndarray], title: str, cable: str,
                            name: str = "cables-capstan-hysteresis.png") -> str:
    """The static hysteresis of capstan friction (:func:`xjoint.papers.capstan.hysteresis_sweep`):
    one panel per joint, its angle against the swept cable's motor tension, reeling in and paying
    out (the two ends of the band of static poses) and without the friction; written to
    ``folder/name``."""
    import matplotlib.pyplot as plt

    n = sweep["without"].shape[1]
    fig, axes = plt.subplots(1, n, figsize=(3.8 * n, 3.6), squeeze=False)
    for i, ax in enumerate(axes[0]):
        ax.fill_between(sweep["tension"], np.degrees(sweep["reeling-in"][:, i]), np.degrees(sweep["paying-out"][:, i]),
                        color="#fdd49e", alpha=0.6, label="static band")
        for key, style in (("reeling-in", "-"), ("paying-out", "--"), ("without", ":")):
            ax.plot(sweep["tension"], np.degrees(sweep[key][:, i]), style, color="#333333" if key == "without" else "#d7301f",
                    label="without friction" if key == "without" else key)
        ax.set_xlabel(f"{cable} tension [N]")
        ax.set_ylabel(f"alpha_{i + 1} [deg]")
        ax.grid(True, alpha=0.3)
    axes[0][0].legend(fontsize=9)
    fig.suptitle(title, fontsize=11)
    fig.tight_layout()
    path = os.path.join(folder, name)
    _save(fig, path, dpi=110)
    return path
