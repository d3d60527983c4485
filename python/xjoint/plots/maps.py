"""Stability maps (:class:`xjoint.stability.StabilityMap`) drawn: :func:`map_figure` (a map over
two reduced angles, in joint space and in the task space, with the singularity curve and marked
points), :func:`map_line_figure` (a map over one angle) and :func:`map_sections_figure` (a map
over three angles, one panel per value of the first). Yellow: stable, dark blue: unstable,
white: no result."""

from __future__ import annotations

import os
from collections.abc import Mapping, Sequence
from typing import TYPE_CHECKING, Any, overload

import numpy as np
from numpy.typing import ArrayLike

from ._common import axes_or_new, panels_or_new

if TYPE_CHECKING:
    from matplotlib.axes import Axes
    from matplotlib.figure import Figure

    from ..robot import Robot
    from ..stability import StabilityMap

STABLE = "#fde725"
"""The colour of a map's stable points (white where there is no result)."""
UNSTABLE = "#2c3e7a"
"""The colour of a map's unstable points."""

MapStar = tuple[str, float, float, str]
"""A point marked on a map: (label, first angle [deg], second angle [deg], colour)."""


def _key_handles(singular: bool) -> list[Any]:
    """The maps' colour key: stable, unstable, no result, and the singularity curve if drawn."""
    from matplotlib.lines import Line2D
    from matplotlib.patches import Patch

    handles: list[Any] = [Patch(color=STABLE, label="stable"), Patch(color=UNSTABLE, label="unstable"),
                          Patch(facecolor="white", edgecolor="0.6", label="no result (see text)")]
    if singular:
        handles.append(Line2D([], [], color="red", lw=1.2, label="det(J_c) = 0 at the equilibria"))
    return handles


#: the width one entry of the colour key takes at 9 pt [in] (the widest: the singularity curve's)
KEY_ENTRY_WIDTH = 2.4


def _key_rows(fig: Figure, singular: bool) -> int:
    """Rows of the colour key: as many entries a row as the figure's width holds."""
    n = len(_key_handles(singular))
    per_row = max(1, min(n, int(fig.get_figwidth() // KEY_ENTRY_WIDTH)))
    return -(-n // per_row)


def _map_key(fig: Figure, singular: bool = True) -> None:
    """The maps' colour key, under the panels, in as many rows as the figure's width needs (the
    caller leaves 0.3 in + 0.25 in a row at the bottom: :func:`_key_height`)."""
    handles = _key_handles(singular)
    rows = _key_rows(fig, singular)
    fig.legend(handles=handles, fontsize=9, loc="lower center", ncol=-(-len(handles) // rows), frameon=False)


def _key_height(fig: Figure, singular: bool) -> float:
    """The share of the figure's height the colour key takes at its bottom."""
    return (0.25 + 0.25 * _key_rows(fig, singular)) / fig.get_figheight()


def _separate_labels(fig: Figure, labels: Sequence[Any]) -> None:
    """Places the star labels of one panel (annotations of a star, offsets in points) where none
    overlaps a label placed before it or another star (two stars close on a map: two rest poses):
    the first of a few places around its star that is free, else the default one."""
    if not labels:
        return
    from matplotlib.transforms import Bbox

    fig.canvas.draw()
    renderer = fig.canvas.get_renderer()  # type: ignore[attr-defined]
    half = 13 * fig.dpi / 72 / 2  # a star's half size (ms = 13 points) in pixels
    stars = [label.axes.transData.transform(label.xy) for label in labels]
    marks = [Bbox.from_extents(x - half, y - half, x + half, y + half) for x, y in stars]
    # right-up (the default), right-down, left-up, left-down, above, below
    places = [((6, 4), "left"), ((6, -14), "left"), ((-6, 4), "right"), ((-6, -14), "right"), ((0, 9), "center"),
              ((0, -20), "center")]
    placed: list[Any] = []
    for k, label in enumerate(labels):
        others = placed + [m for i, m in enumerate(marks) if i != k]
        for offset, align in places:
            label.set_horizontalalignment(align)
            label.xyann = offset
            box = label.get_window_extent(renderer)
            if not any(box.overlaps(b) for b in others):
                break
        else:
            label.xyann = places[0][0]
            label.set_horizontalalignment(places[0][1])
        placed.append(label.get_window_extent(renderer))


def _stable_mesh(ax: Axes, a1: np.ndarray, a2: np.ndarray, stable: np.ndarray) -> None:
    from matplotlib.colors import ListedColormap

    ax.pcolormesh(a1, a2, stable.T, cmap=ListedColormap([UNSTABLE, STABLE]), vmin=0, vmax=1, shading="nearest",
                  rasterized=True)  # the SVG keeps its text and lines as vectors, the cells as one picture


def _singular(m: StabilityMap, law: str, singular: Mapping[str, ArrayLike] | None) -> np.ndarray | None:
    """det(J_c) of map ``law``: the caller's, or (no mapping given) the map's own."""
    if singular is None:
        return np.asarray(m.det_jc, dtype=float)
    return None if law not in singular else np.asarray(singular[law], dtype=float)


def _stability_map_figure(robot: Robot, maps: Mapping[str, StabilityMap], *,
                          singular: Mapping[str, ArrayLike] | None = None,
                          labels: tuple[str, str] = ("alpha_I", "alpha_II"), stars: Sequence[MapStar] | None = None,
                          ax: Axes | Sequence[Axes] | None = None) -> Figure:
    from matplotlib.colors import ListedColormap
    from scipy.interpolate import RegularGridInterpolator

    if ax is None:
        # one row per map (joint space, task space), 10 in wide: shown at the report's 1100 px column
        # (110 dpi) without shrinking, so that its 9-10 pt fonts print at their size
        import matplotlib.pyplot as plt

        fig, grid_axes = plt.subplots(len(maps), 2, figsize=(10.0, 4.5 * len(maps) + 0.5), squeeze=False)
        axes, new = list(grid_axes.ravel()), True
    else:
        fig, axes, new = panels_or_new(ax, 2 * len(maps), (10.0, 4.9),
                                       "two per map: its joint-space and its task-space panel")
    any_curve = False
    star_labels: dict[int, list[Any]] = {id(a): [] for a in axes}
    for col, (law, m) in enumerate(maps.items()):
        a1, a2 = (np.degrees(a) for a in m.axes)
        stable = m.stable
        det = _singular(m, law, singular)
        ax1 = axes[2 * col]
        _stable_mesh(ax1, a1, a2, stable)
        segs: list[np.ndarray] = []
        if det is not None and np.nanmin(det) < 0 < np.nanmax(det):
            curve = ax1.contour(a1, a2, det.T, levels=[0.0], colors="red", linewidths=1.2)
            segs = [np.asarray(v) for v in curve.allsegs[0]]
        ax1.set_xlabel(f"{labels[0]} [deg]")
        ax1.set_ylabel(f"{labels[1]} [deg]")
        ax1.set_title(f"{law}: {100 * m.unstable_share:.1f} % of the feasible points unstable", fontsize=10)
        ax2 = axes[2 * col + 1]
        ee = m.end_effector(robot)
        flat = ee.reshape(-1, 2)
        ax2.scatter(flat[:, 0], flat[:, 1], c=np.where(np.isfinite(stable.ravel()), stable.ravel(), np.nan),
                    cmap=ListedColormap([UNSTABLE, STABLE]), vmin=0, vmax=1, s=2, rasterized=True)
        # the singularity curve in the task space: its points carried by the map's own equilibria
        interp = [RegularGridInterpolator((a1, a2), ee[..., k], bounds_error=False) for k in range(2)]
        for seg in segs:
            pts = np.column_stack([f(seg) for f in interp])
            ax2.plot(pts[:, 0], pts[:, 1], color="red", lw=1.0)
        for label, s1, s2, colour in stars or []:
            ax1.plot(s1, s2, "*", color=colour, ms=13, mec="black", mew=0.6)
            star_labels[id(ax1)].append(ax1.annotate(label, (s1, s2), textcoords="offset points", xytext=(6, 4),
                                                     fontsize=9, color="black", fontweight="bold"))
            p = np.array([f([[s1, s2]])[0] for f in interp])
            if np.all(np.isfinite(p)):
                ax2.plot(*p, "*", color=colour, ms=13, mec="black", mew=0.6)
                star_labels[id(ax2)].append(ax2.annotate(label, tuple(p), textcoords="offset points", xytext=(6, 4),
                                                         fontsize=9, fontweight="bold"))
        ax2.set_aspect("equal")
        ax2.set_xlabel("x [m]")
        ax2.set_ylabel("y [m]")
        ax2.set_title(f"{law} in the task space", fontsize=10)
        ax2.grid(alpha=0.3)
        any_curve = any_curve or bool(segs)
    if new:
        fig.tight_layout(rect=(0, _key_height(fig, any_curve), 1, 1))
        _map_key(fig, singular=any_curve)
    elif axes:
        axes[0].legend(handles=_key_handles(any_curve), fontsize=9, loc="best")
    for texts in star_labels.values():
        _separate_labels(fig, texts)
    return fig


@overload
def map_figure(robot: Robot, maps: Mapping[str, StabilityMap], *, singular: Mapping[str, ArrayLike] | None = None,
               labels: tuple[str, str] = ("alpha_I", "alpha_II"), stars: Sequence[MapStar] | None = None,
               ax: Axes | Sequence[Axes] | None = None) -> Figure: ...


@overload
def map_figure(folder: str, robot: Robot, maps: Mapping[str, StabilityMap], name: str,
               labels: tuple[str, str] = ("alpha_I", "alpha_II"), *, outputs: str = "xy",
               stars: Sequence[MapStar] | None = None) -> str: ...


def map_figure(*args: Any, **kwargs: Any) -> Figure | str:
    """Stability maps over two reduced angles (their ``axes``, drawn in degrees), by label: per map a joint-space
    panel (yellow: stable, dark blue: unstable, white: no result) and a task-space one (the
    end effector at each point's equilibrium, coloured alike), with a colour key.

    ``singular``: det(J_c) over each map's grid, by the maps' labels, whose zero level (the
    singularity curve) is drawn in red in both panels (e.g.
    :func:`xjoint.papers.det_jc_at_equilibria`, at the map's equilibria; a label missing: no
    curve); default: each map's own ``det_jc`` (at alpha = T alpha_R). ``labels``: the names of the
    two angles. ``stars``: points marked in the joint-space panels and at their end-effector
    points (:data:`MapStar`: label, the two angles [deg], colour). ``ax``: the axes to draw into,
    two per map (joint space, task space; the colour key then goes into the first), else a new
    figure. Returns the figure.

    Deprecated: ``map_figure(folder, robot, maps, name, labels, outputs=, stars=)`` (which wrote
    ``folder/name`` and its SVG, the curve computed at the equilibria for ``outputs``, and
    returned ``name``) still works for one release with a :class:`DeprecationWarning`.
    """
    if args and isinstance(args[0], (str, os.PathLike)):
        from ._deprecated import map_figure_to_file

        return map_figure_to_file(*args, **kwargs)
    return _stability_map_figure(*args, **kwargs)


def map_line_figure(m: StabilityMap, *, title: str | None = None, ax: Axes | None = None) -> Figure:
    """A map over one reduced angle (its ``axes[0]``, drawn in degrees): the largest real part of the poles
    against the angle, the zero line; drawn on ``ax``, else on a new figure; returns the figure."""
    fig, ax, new = axes_or_new(ax, (6, 3.5))
    ax.plot(np.degrees(m.axes[0]), m.max_real)
    ax.axhline(0.0, color="black", lw=0.8)
    ax.set_xlabel("reduced angle [deg]")
    ax.set_ylabel("max real part of the poles [1/s]")
    if title is not None:
        ax.set_title(title, fontsize=9)
    if new:
        fig.tight_layout()
    return fig


def map_sections_figure(maps: Mapping[str, StabilityMap], *, singular: Mapping[str, ArrayLike] | None = None,
                        labels: tuple[str, str, str] = ("alpha_I", "alpha_II", "alpha_III")) -> Figure:
    """Stability maps over three reduced angles, by label: one row per map, one panel per value
    of the first angle (a section) over the other two, each titled with its unstable share, and
    the colour key. ``singular``: det(J_c) over each map's grid (as in :func:`map_figure`), its
    zero level drawn in red where it changes sign; default: each map's own ``det_jc``.
    ``labels``: the names of the three angles. Returns a new figure."""
    import matplotlib.pyplot as plt

    first = np.degrees(next(iter(maps.values())).axes[0])
    # one column per map, one row per section: about 8 in wide, shown unshrunk in the report (9 pt fonts)
    fig, axes = plt.subplots(len(first), len(maps), figsize=(3.9 * len(maps) + 0.2, 3.2 * len(first) + 0.5),
                             squeeze=False)
    any_curve = False
    for col_map, (law, m) in enumerate(maps.items()):
        sections, a2, a3 = (np.degrees(a) for a in m.axes)
        det = _singular(m, law, singular)
        for col, sec in enumerate(sections):
            ax = axes[col, col_map]
            _stable_mesh(ax, a2, a3, m.stable[col])
            if det is not None and np.nanmin(det[col]) < 0 < np.nanmax(det[col]):
                ax.contour(a2, a3, det[col].T, levels=[0.0], colors="red", linewidths=1.1)
                any_curve = True
            share = float(np.nanmean(1.0 - m.stable[col])) if np.isfinite(m.stable[col]).any() else float("nan")
            ax.set_title(f"{law}, {labels[0]} = {sec:g} deg: {100 * share:.0f} % unstable", fontsize=9)
            ax.set_xlabel(f"{labels[1]} [deg]")
            ax.set_ylabel(f"{labels[2]} [deg]")
    fig.tight_layout(rect=(0, _key_height(fig, any_curve), 1, 1))
    _map_key(fig, singular=any_curve)
    return fig


__all__ = ["map_figure", "map_line_figure", "map_sections_figure", "MapStar", "STABLE", "UNSTABLE"]
