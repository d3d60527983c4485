"""Where the cables can hold the robot: the wrench-feasible workspace of fully actuated
robots (poses where tensions in [f_min, f_max] balance gravity, the springs and every force
of a set, as CASPR defines it) and the tension-feasible workspace of underactuated robots
(targets of the reduced angles whose equilibrium with minimum tension has every tension in
[f_min, f_max] under each force), computed in the Rust core in parallel
(``crates/xjoint/src/analysis/feasible_workspace.rs``).

>>> import numpy as np, xjoint
>>> robot = xjoint.Robot.preset("3j3c-prototype")
>>> ws = xjoint.feasible_workspace(robot, axes=[np.radians(np.linspace(-60, 60, 5))] * 2, f_max=60.0)
>>> ws.kind, ws.feasible.shape
('tension-feasible', (5, 5))
>>> bool(0.0 < ws.share <= 1.0)
True
"""

from __future__ import annotations

from collections.abc import Sequence
from dataclasses import dataclass
from typing import Any

import numpy as np
from numpy.typing import ArrayLike, NDArray

from . import _native
from ._deprecation import grid_in_radians, warn_renamed
from ._progress import Progress, reporter
from .errors import count
from .robot import Robot

Array = NDArray[np.float64]


@dataclass(frozen=True)
class FeasibleWorkspace:
    """A workspace map over a grid (axes in radians: the joint angles of a fully actuated
    robot, the reduced angles of an underactuated one)."""

    kind: str
    """ "wrench-feasible" (fully actuated) or "tension-feasible" (underactuated)."""
    axes: list[Array]
    """Grid values of each angle [rad]."""
    feasible: NDArray[np.bool_]
    margin: Array
    """Tension margin [N], the smallest over the force set (>= 0 where feasible): the largest t
    with tensions in [f_min + t, f_max - t] (fully actuated), f_max - the largest tension
    (underactuated, one cable at f_min)."""
    max_tension: Array
    """Largest tension [N] over the force set (the smallest achievable peak when fully actuated)."""
    stiffness: Array
    """Smallest eigenvalue [N/m] of the end-effector translational stiffness at constant tensions."""
    alpha: Array
    """Joint angles [rad] at each point (grid shape + (n_joints,))."""
    ee: Array
    """End-effector pose [x, y, gamma] at each point (grid shape + (3,))."""
    share: float
    """Share of the grid points that are feasible."""
    area: float | None
    """Area [m^2] in the (x, y) plane of the feasible grid cells (two-dimensional grids)."""
    evaluated: NDArray[np.bool_] | None = None
    """True at the grid points computed; False at those an adaptive map (``refine=``) filled from
    the agreeing corners of their cell (feasible or not; margin, peak tension, stiffness and angles
    interpolated between the corners, the pose at those angles)."""

    @property
    def axes_deg(self) -> list[Array]:
        """Deprecated: :attr:`axes`, in radians (degrees: ``np.degrees(ws.axes[k])``)."""
        warn_renamed("FeasibleWorkspace.axes_deg", "FeasibleWorkspace.axes (radians)")
        return [np.degrees(a) for a in self.axes]

    def save(self, path: str) -> None:
        """Writes every array and the axes (``axis<k>`` [rad]) to an NPZ file."""
        arrays: dict[str, Any] = {f"axis{k}": a for k, a in enumerate(self.axes)}
        np.savez(path, kind=self.kind, feasible=self.feasible, margin=self.margin, max_tension=self.max_tension,
                 stiffness=self.stiffness, alpha=self.alpha, ee=self.ee, **arrays)


def box_forces(f_x: float, f_y: float) -> list[list[float]]:
    """The vertices of the force box [-f_x, f_x] x [-f_y, f_y] [N]: holding them holds the box."""
    return _native.box_vertices(float(f_x), float(f_y)).tolist()


def feasible_workspace(robot: Robot, *deprecated_axes_deg: list[ArrayLike], axes: Sequence[ArrayLike] | None = None,
                       f_min: float = 10.0, f_max: float = 100.0, forces: Sequence[ArrayLike] | None = None,
                       threads: int = 0, progress: Progress = None,
                       axes_deg: list[ArrayLike] | None = None, refine: int | None = None) -> FeasibleWorkspace:
    """The wrench-feasible workspace (more cables than joints: one axis per joint) or the
    tension-feasible workspace (one axis per metamodule, the reduced angles) over the grid
    ``axes`` [rad]; the grid in degrees (the second argument without keyword, or ``axes_deg=``)
    is the former form, deprecated.
    ``forces``: the end-effector forces to hold at every point ([f_x, f_y] or with m_z; the
    vertices of a polytope, e.g. :func:`box_forces`); none: gravity and the springs only.
    Ctrl-C stops it; ``progress`` (True or ``progress(done, total)``) follows its grid points.
    ``refine=step`` (>= 2): adaptive, as :func:`xjoint.stability_map` (a coarse grid of every
    ``step``-th point, then only the cells whose computed points disagree on feasibility are
    bisected; each point solved without a warm start; ``evaluated`` says which were computed).
    A feasible or infeasible region that crosses no computed point of a cell, smaller than
    ``step`` grid steps, is not seen; ``None``: every point."""
    grid = grid_in_radians("feasible_workspace", deprecated_axes_deg, axes, axes_deg)
    if refine is not None:
        refine = count("refine", refine, 2)
    with reporter(progress, "workspace map") as report:
        raw = _native.feasible_workspace(robot._native, grid, f_min=f_min, f_max=f_max,
                                         forces=forces, threads=count("threads", threads), progress=report,
                                         refine=refine)
    return FeasibleWorkspace(
        kind=raw["kind"], axes=grid, feasible=raw["feasible"], margin=raw["margin"], max_tension=raw["max_tension"],
        stiffness=raw["stiffness"], alpha=raw["alpha"], ee=raw["ee"], share=float(raw["share"]), area=raw["area"],
        evaluated=raw["evaluated"],
    )


__all__ = ["FeasibleWorkspace", "box_forces", "feasible_workspace"]
