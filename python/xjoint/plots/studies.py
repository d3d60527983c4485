"""The figures of design studies (the rows of :func:`xjoint.study.run`): a study over two
spring stiffnesses (:func:`spring_study_figure`), routing strategies and their Pareto front
(:func:`routing_study_figure`), routings against force limits (:func:`cable_count_study_figure`)."""

from __future__ import annotations

from collections.abc import Mapping, Sequence
from typing import TYPE_CHECKING, Any

import numpy as np

from ._common import axes_or_new

if TYPE_CHECKING:
    from matplotlib.axes import Axes
    from matplotlib.figure import Figure


def spring_study_figure(rows: Sequence[Mapping[str, Any]]) -> Figure:
    """A spring study (rows of :func:`xjoint.study.run` over the parameters ``k_left`` and
    ``k_right``, the same on every joint, e.g. the seed 001 spring study of the 3J3C degenerate
    robot): its PCTC unstable share and its tension-feasible share over (k_left, k_right), each
    design's value printed in its cell; the rows with an error left out. Returns a new figure."""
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
    return fig


def routing_study_figure(rows: Sequence[Mapping[str, Any]], front: Sequence[Mapping[str, Any]], *,
                         title: str | None = None, ax: Axes | None = None) -> Figure:
    """A routing study (rows of :func:`xjoint.study.run` whose ``routing`` parameter is generated
    by :meth:`xjoint.Robot.with_routing`, e.g. seed 003 §8's): each design's tension-feasible
    share against its PCTC unstable share, by strategy, the designs that completed the motion
    circled, the Pareto front (``front``) joined and labelled with its splits into metamodules.
    Drawn on ``ax``, else on a new figure; returns the figure."""
    import json

    colours = {"side-routed": "tab:orange", "hybrid": "tab:blue", "strut-routed": "tab:green"}
    fig, ax, new = axes_or_new(ax, (8.0, 5.0))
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
    if title is not None:
        ax.set_title(title, fontsize=11)
    ax.grid(alpha=0.3)
    ax.legend(fontsize=9)
    if new:
        fig.tight_layout()
    return fig


def cable_count_study_figure(rows: Sequence[Mapping[str, Any]], *, title: str | None = None,
                             ax: Axes | None = None) -> Figure:
    """A study of routings and force limits (rows of :func:`xjoint.study.run` over a named
    ``routing`` and ``f_max``, e.g. seed 003 §2.2's robots with 3 to 6 cables): the
    wrench-feasible share of each routing, one bar per f_max, its value printed. Drawn on
    ``ax``, else on a new figure; returns the figure."""
    import json

    designs = sorted({json.loads(r["parameters"])["routing"]["name"] for r in rows})
    f_maxes = sorted({json.loads(r["parameters"])["f_max"] for r in rows})
    fig, ax, new = axes_or_new(ax, (8.0, 4.2))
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
    if title is not None:
        ax.set_title(title, fontsize=11)
    ax.legend(fontsize=9)
    if new:
        fig.tight_layout()
    return fig


__all__ = ["spring_study_figure", "routing_study_figure", "cable_count_study_figure"]
