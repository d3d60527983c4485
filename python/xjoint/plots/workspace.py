"""The feasible workspace drawn (:class:`xjoint.workspace.FeasibleWorkspace`):
:func:`workspace_figure`."""

from __future__ import annotations

from collections.abc import Sequence
from typing import TYPE_CHECKING

import numpy as np

from ._common import panels_or_new

if TYPE_CHECKING:
    from matplotlib.axes import Axes
    from matplotlib.figure import Figure

    from ..workspace import FeasibleWorkspace


def workspace_figure(ws: FeasibleWorkspace, *, title: str | None = None,
                     ax: Axes | Sequence[Axes] | None = None) -> Figure:
    """The feasible workspace: on a two-dimensional grid the tension margin over the grid's
    angles (grey: infeasible), and the feasible poses of the end effector in the (x, y) plane
    coloured by the margin (on another grid, the poses only). ``ax``: the axes to draw into, one
    per panel (two on a two-dimensional grid, else one), else a new figure, titled ``title``
    (given ``ax``, ``title`` heads the first panel's). Returns the figure."""
    two_d = ws.feasible.ndim == 2
    fig, axes, new = panels_or_new(ax, 2 if two_d else 1, (11.0 if two_d else 5.5, 4.5),
                                   "the margin over the angles and the poses" if two_d else "the poses")
    margin = np.where(ws.feasible, ws.margin, np.nan)
    vmax = float(np.nanmax(margin)) if np.any(ws.feasible) else 1.0
    if two_d:
        ax0 = axes[0]
        a1, a2 = (np.degrees(a) for a in ws.axes)
        ax0.pcolormesh(a1, a2, np.where(ws.feasible, 1.0, np.nan).T * 0.0, cmap="Greys", shading="nearest")
        mesh = ax0.pcolormesh(a1, a2, margin.T, cmap="viridis", vmin=0.0, vmax=vmax, shading="nearest")
        ax0.set_facecolor("0.85")
        names = ("alpha_1", "alpha_2") if ws.kind == "wrench-feasible" else ("alpha_I", "alpha_II")
        ax0.set_xlabel(f"{names[0]} [deg]")
        ax0.set_ylabel(f"{names[1]} [deg]")
        ax0.set_title("tension margin [N] (grey: infeasible)", fontsize=10)
        fig.colorbar(mesh, ax=ax0, label="margin [N]")
    last = axes[-1]
    ee = ws.ee.reshape(-1, 3)
    ok = ws.feasible.ravel()
    last.scatter(ee[~ok, 0], ee[~ok, 1], s=3, c="0.8", label="infeasible")
    points = last.scatter(ee[ok, 0], ee[ok, 1], s=4, c=ws.margin.ravel()[ok], cmap="viridis", vmin=0.0, vmax=vmax,
                          label="feasible")
    if not two_d:
        fig.colorbar(points, ax=last, label="margin [N]")
    last.set_aspect("equal")
    last.set_xlabel("x [m]")
    last.set_ylabel("y [m]")
    area = "" if ws.area is None else f", {1e4 * ws.area:.1f} cm^2"
    last.set_title(f"{ws.kind}: {100 * ws.share:.1f} % of the grid{area}", fontsize=10)
    last.legend(fontsize=9, loc="best")
    if new:
        if title is not None:
            fig.suptitle(title, fontsize=11)
        fig.tight_layout()
    elif title is not None:
        axes[0].set_title(f"{title}\n{axes[0].get_title()}", fontsize=10)
    return fig


__all__ = ["workspace_figure"]
