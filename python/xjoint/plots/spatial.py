"""Spatial robots drawn: :func:`spatial_robot_figure` (the links and bars of a pose in two
projections), :func:`spatial_run_figure` (a run: the end effector's path in two projections
against the reference, tensions and base torque), :func:`omega_map_figure` (the closed loop's
largest real part over the base rate) and :func:`target_map_figure` (stability over two
outputs' targets, the task space)."""

from __future__ import annotations

from collections.abc import Sequence
from typing import TYPE_CHECKING

import numpy as np
from numpy.typing import ArrayLike

from ._common import axes_or_new, panels_or_new

if TYPE_CHECKING:
    from matplotlib.axes import Axes
    from matplotlib.figure import Figure

    from ..spatial import OmegaMap, SpatialRobot, SpatialRun, TargetMap

#: the two projections: (horizontal axis, vertical axis, title) as indices of (x, y, z)
PROJECTIONS = ((0, 1, "front (x, y)"), (0, 2, "top (x, z)"))


def spatial_robot_figure(robot: SpatialRobot, q: ArrayLike, ax: Axes | Sequence[Axes] | None = None) -> Figure:
    """The chain at ``q`` in two projections (front and top): each link's bar through its
    centre along its plane's x axis, the chain's axis through the link centres, the end effector."""
    fig, axes, new = panels_or_new(ax, 2, (9.0, 4.2), "two axes (front and top)")
    frames = robot.link_frames(q)
    b = robot.parameters().planar.short_length
    centres = frames[:, :3, 3]
    ee = robot.end_effector(q)
    planes = robot.parameters().joint_planes
    for a, (i, j, title) in zip(axes, PROJECTIONS):
        a.plot(centres[:, i], centres[:, j], "-", color="0.5", lw=1, label="chain axis")
        for k, f in enumerate(frames):
            # the bar of link k in the plane of the joint above it (the top link: the last plane)
            phi = planes[min(k, len(planes) - 1)]
            direction = f[:3, :3] @ np.array([np.cos(phi), 0.0, -np.sin(phi)])
            ends = np.array([f[:3, 3] - b / 2 * direction, f[:3, 3] + b / 2 * direction])
            a.plot(ends[:, i], ends[:, j], "-", color="k", lw=2)
        a.plot([centres[-1, i], ee[i]], [centres[-1, j], ee[j]], "-", color="tab:purple", lw=1.5)
        a.plot(ee[i], ee[j], "o", color="tab:purple", ms=5)
        a.set_aspect("equal")
        a.set_title(title)
        a.set_xlabel("xyz"[i] + " [m]")
        a.set_ylabel("xyz"[j] + " [m]")
    if new:
        fig.tight_layout()
    return fig


def spatial_run_figure(run: SpatialRun, ax: Sequence[Axes] | None = None) -> Figure:
    """A run of a spatial robot: the end effector's path in two projections with the reference
    (when the outputs are x, y, z), the tensions and the base torque over time."""
    fig, axes, new = panels_or_new(ax, 4, (15.0, 3.6), "four axes (front, top, tensions, base torque)")
    position_outputs = run.outputs.shape[1] == 3
    for a, (i, j, title) in zip(axes[:2], PROJECTIONS):
        a.plot(run.ee[:, i], run.ee[:, j], "-", color="tab:blue", lw=1.5, label="end effector")
        if position_outputs:
            a.plot(run.reference[:, i], run.reference[:, j], "--", color="tab:orange", lw=1, label="reference")
        a.plot(run.ee[0, i], run.ee[0, j], "o", color="tab:blue", ms=4)
        a.set_aspect("equal", adjustable="datalim")
        a.set_title(title)
        a.set_xlabel("xyz"[i] + " [m]")
        a.set_ylabel("xyz"[j] + " [m]")
    axes[0].legend(fontsize=8)
    axes[2].plot(run.t, run.tensions)
    axes[2].set_xlabel("t [s]")
    axes[2].set_ylabel("tensions [N]")
    axes[2].set_title("cable tensions")
    axes[3].plot(run.t, run.base_torque, color="tab:green")
    axes[3].set_xlabel("t [s]")
    axes[3].set_ylabel("torque [N m]")
    axes[3].set_title("base motor")
    if new:
        fig.tight_layout()
    return fig


def omega_map_figure(omega_map: OmegaMap, ax: Axes | None = None, label: str | None = None) -> Figure:
    """The closed loop's largest real part over the base rate (negative: stable), the boundary
    marked."""
    fig, a, new = axes_or_new(ax, (6.0, 3.6))
    a.plot(omega_map.omegas, omega_map.max_real_part, "-o", ms=3, label=label)
    a.axhline(0.0, color="0.4", lw=0.8)
    first = omega_map.first_unstable
    if first is not None:
        a.axvline(first, color="tab:red", lw=1, ls="--", label=f"unstable from {first:.2f} rad/s")
    a.set_xlabel("base rate Omega [rad/s]")
    a.set_ylabel("largest real part [1/s]")
    a.set_title("closed loop in steady rotation")
    if label is not None or first is not None:
        a.legend(fontsize=8)
    if new:
        fig.tight_layout()
    return fig


def target_map_figure(target_map: TargetMap, ax: Axes | None = None, title: str | None = None) -> Figure:
    """Stable (yellow) and unstable (dark blue) targets of a :class:`xjoint.spatial.TargetMap`
    (white: no equilibrium within the limits), the axes in millimetres for positions."""
    from matplotlib.colors import ListedColormap

    from .maps import STABLE, UNSTABLE

    fig, a, new = axes_or_new(ax, (5.0, 4.2))
    grid = np.where(np.isnan(target_map.max_real_part), np.nan, (target_map.max_real_part < 0.0).astype(float))
    scale = [1.0 if n == "psi" else 1e3 for n in target_map.names]
    x, y = (target_map.axes[0] * scale[0], target_map.axes[1] * scale[1])
    a.pcolormesh(x, y, grid.T, cmap=ListedColormap([UNSTABLE, STABLE]).with_extremes(bad="white"), vmin=0, vmax=1,
                 shading="nearest")
    units = ["rad" if n == "psi" else "mm" for n in target_map.names]
    a.set_xlabel(f"{target_map.names[0]} [{units[0]}]")
    a.set_ylabel(f"{target_map.names[1]} [{units[1]}]")
    a.set_title(title or f"Omega = {target_map.omega:g} rad/s: stable share {target_map.stable_share:.0%}")
    a.set_aspect("equal", adjustable="box")
    if new:
        fig.tight_layout()
    return fig
