"""The robot drawn: :func:`robot_figure` (bars, springs as zigzags, cables in their colours
through the pulleys, the end effector), :func:`configurations_figure` (the robot at named
configurations, the paths between them) and :func:`cable_paths` (the polylines of the cables,
which the drawings and the players of :mod:`xjoint.view` share)."""

from __future__ import annotations

from collections.abc import Mapping, Sequence
from typing import TYPE_CHECKING, Any

import numpy as np
from numpy.typing import ArrayLike

from ._common import axes_or_new

if TYPE_CHECKING:
    from matplotlib.axes import Axes
    from matplotlib.figure import Figure

    from ..robot import Robot

_BAR = "#222222"
_DIAGONAL = "#777777"
_SPRING = "#b8860b"


def _unit(v: np.ndarray) -> np.ndarray:
    return v / np.linalg.norm(v)


def _fmt(v: np.ndarray, digits: int = 2) -> str:
    return "[" + ", ".join(f"{x:.{digits}f}" for x in np.atleast_1d(v)) + "]"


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


def _draw(ax: Axes, robot: Robot, alpha: np.ndarray, title: str | None, show_springs: bool, show_cables: bool) -> None:
    """The robot at ``alpha`` on ``ax``: the ground, bars, springs, cables, end effector, title, legend."""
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
    # the key under the drawing, never over it
    n = len(ax.get_legend_handles_labels()[0])
    ax.legend(fontsize=9, loc="upper center", bbox_to_anchor=(0.5, -0.13), ncol=min(n, 3), frameon=False)


def robot_figure(robot: Robot, alpha: ArrayLike, *, title: str | None = None, show_springs: bool = True,
                 show_cables: bool = True, ax: Axes | None = None) -> Figure:
    """The robot at joint angles ``alpha`` [rad]: the ground, bars, springs (zigzags), cables in
    their colours through the pulleys, the end effector; ``title`` (default: the robot's name and
    alpha in degrees). Drawn on ``ax``, else on a new figure; returns the figure.

    >>> import matplotlib
    >>> matplotlib.use("Agg")
    >>> import xjoint
    >>> fig = robot_figure(xjoint.Robot.preset("3j3c-prototype"), [0.2, 0.3, -0.4])
    >>> len(fig.axes)
    1
    """
    fig, ax, new = axes_or_new(ax, (4.5, 6.0))
    _draw(ax, robot, np.asarray(alpha, dtype=float), title, show_springs, show_cables)
    if new:
        fig.tight_layout()
    return fig


def configurations_figure(robot: Robot, configurations: Mapping[str, ArrayLike], *,
                          paths: Sequence[tuple[str, str]] = (), title: str | None = None,
                          extra: Mapping[str, ArrayLike] | None = None, wall_x: float | None = None,
                          trace: ArrayLike | None = None, prefix: str = "configuration ") -> Figure:
    """The robot at named configurations (joint angles [rad]), one panel each (titled ``prefix``
    and the name), the straight end-effector paths between them (``paths``: pairs of names) as
    arrows, each end point numbered; ``extra``: other poses drawn dashed (key "K:label" for the
    panel of K); ``wall_x``: a wall drawn at x [m]; ``trace``: an end-effector path [m] (N x 2)
    drawn dotted; ``title`` over the panels. Returns a new figure."""
    import matplotlib.pyplot as plt

    keys = list(configurations)
    angles = {k: np.asarray(a, dtype=float) for k, a in configurations.items()}
    others = {k: np.asarray(a, dtype=float) for k, a in (extra or {}).items()}
    path = None if trace is None else np.asarray(trace, dtype=float)
    fig, axes = plt.subplots(1, len(keys), figsize=(3.3 * len(keys), 4.6), sharex=True, sharey=True, squeeze=False)
    ee = {k: robot.end_effector(a)[:2] for k, a in angles.items()}
    for ax, k in zip(axes[0], keys):
        _draw(ax, robot, angles[k], f"{prefix}{k}\nalpha = {_fmt(np.degrees(angles[k]), 1)} deg", False, True)
        ax.title.set_fontsize(9)
        if wall_x is not None:
            ax.axvline(wall_x, color="0.3", lw=3.0, alpha=0.6, label=f"wall x = {wall_x:g} m")
        if path is not None:
            ax.plot(path[:, 0], path[:, 1], ":", color="tab:purple", lw=1.2, label="end-effector path")
        for name_, a in others.items():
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
    if title is not None:
        fig.suptitle(title, fontsize=11)
    _figure_legend(fig)
    return fig


def _figure_legend(fig: Figure) -> None:
    """One key for every panel of ``fig``, under the panels (not over a drawing): each label once,
    the panels' own legends removed; lays the figure out again. Call it again after drawing more."""
    handles: dict[str, Any] = {}
    for ax in fig.axes:
        for h, label in zip(*ax.get_legend_handles_labels()):
            handles.setdefault(label, h)
        legend = ax.get_legend()
        if legend is not None:
            legend.remove()
    for old in list(fig.legends):
        old.remove()
    rows = -(-len(handles) // 4)
    bottom = (0.15 + 0.22 * rows) / fig.get_figheight()
    fig.legend(list(handles.values()), list(handles), fontsize=9, loc="lower center", ncol=min(len(handles), 4),
               frameon=False)
    fig.tight_layout(rect=(0, bottom, 1, 0.95 if fig.get_suptitle() else 1))


__all__ = ["robot_figure", "configurations_figure", "cable_paths"]
