"""Drawings of a robot: bars, springs, cables in their colours, end effector.

>>> import matplotlib
>>> matplotlib.use("Agg")
>>> import xjoint
>>> from xjoint.plots import draw_robot
>>> ax = draw_robot(xjoint.Robot.preset("3j3c-prototype"), [0.2, 0.3, -0.4])
"""

from __future__ import annotations

from typing import TYPE_CHECKING, Any

import numpy as np
from numpy.typing import ArrayLike

if TYPE_CHECKING:
    from matplotlib.axes import Axes

    from .robot import Robot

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
        _, ax = plt.subplots(figsize=(4.5, 6.0))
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
    for i, (a, b, c, d) in enumerate(pts):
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
    ax.legend(fontsize=7, loc="best", frameon=False)
    return ax


def save_drawing(robot: Robot, alpha: ArrayLike, path: str, **kwargs: Any) -> None:
    """Draws the robot and writes the picture (PNG, SVG, PDF by extension)."""
    import matplotlib.pyplot as plt

    ax = draw_robot(robot, alpha, **kwargs)
    ax.figure.tight_layout()
    ax.figure.savefig(path, dpi=150)
    plt.close(ax.figure)
