"""Planned fast motions drawn: :func:`velocity_profile_figure` (a time-optimal path's ds/dt over
s), :func:`strike_figure` (a plan's end-effector path and speed, planned and run in closed loop),
:func:`tracking_tensions_figure` (the tensions of a plan and of its closed-loop runs against the
bounds) and :func:`stability_along_figure` (the frozen-time largest real part along a run)."""

from __future__ import annotations

from collections.abc import Mapping, Sequence
from typing import TYPE_CHECKING

import numpy as np

from ._common import axes_or_new, panels_or_new

if TYPE_CHECKING:
    from matplotlib.axes import Axes
    from matplotlib.figure import Figure

    from ..plan import TimeOptimal
    from ..strike import Plan, Tracking


def velocity_profile_figure(profiles: Mapping[str, TimeOptimal], ax: Axes | None = None) -> Figure:
    """ds/dt over s of time-optimal parameterisations (one line per label)."""
    fig, ax, new = axes_or_new(ax, (6.0, 3.6))
    for label, p in profiles.items():
        ax.plot(p.s, p.s_dot, label=f"{label} ({p.duration:.3f} s)")
    ax.set_xlabel("s")
    ax.set_ylabel("ds/dt [1/s]")
    ax.legend(fontsize=8)
    ax.grid(alpha=0.3)
    if new:
        fig.tight_layout()
    return fig


def strike_figure(plan: Plan, runs: Mapping[str, Tracking] | None = None,
                  ax: Axes | Sequence[Axes] | None = None) -> Figure:
    """Two panels: the end-effector path (x, y) of the plan (its collocation points) and of each
    closed-loop run, the target marked; the end-effector speed over time."""
    fig, (a, b), new = panels_or_new(ax, 2, (10.0, 4.0), "two axes (path, speed)")
    a.plot(plan.ee[:, 0], plan.ee[:, 1], "o-", ms=3, color="k", label="plan")
    b.plot(plan.t, np.linalg.norm(plan.ee_velocity, axis=1), "o-", ms=3, color="k", label="plan")
    for label, run in (runs or {}).items():
        a.plot(run.ee[:, 0], run.ee[:, 1], "-", lw=1.2, label=label)
        b.plot(run.t, np.linalg.norm(run.ee_velocity, axis=1), "-", lw=1.2, label=label)
    if plan.hit is not None:
        a.plot(*plan.ee[plan.hit, :2], "x", ms=10, mew=2, color="tab:red", label="target")
        b.axvline(plan.t[plan.hit], color="tab:red", lw=0.8, ls="--")
    a.set_xlabel("x [m]")
    a.set_ylabel("y [m]")
    a.set_aspect("equal", adjustable="datalim")
    b.set_xlabel("t [s]")
    b.set_ylabel("end-effector speed [m/s]")
    for p in (a, b):
        p.grid(alpha=0.3)
        p.legend(fontsize=8)
    if new:
        fig.tight_layout()
    return fig


def tracking_tensions_figure(plan: Plan, runs: Mapping[str, Tracking] | None = None,
                             ax: Axes | Sequence[Axes] | None = None) -> Figure:
    """The planned tensions (left) and the commanded ones of each run (one panel per run), the
    plan's bounds dashed."""
    runs = dict(runs or {})
    fig, axes, new = panels_or_new(ax, 1 + len(runs), (4.0 * (1 + len(runs)), 3.4), "one axes for the plan, one per run")
    lo, hi = plan.t_bounds
    for a, (title, t, f) in zip(axes, [("plan", plan.t, plan.tensions)]
                                + [(k, r.t, r.tensions) for k, r in runs.items()]):
        for j in range(f.shape[1]):
            a.plot(t, f[:, j], lw=1.0, label=f"cable {j}")
        for v in (lo.min(), hi.max()):
            a.axhline(v, color="0.4", ls="--", lw=0.8)
        a.set_title(title, fontsize=9)
        a.set_xlabel("t [s]")
        a.grid(alpha=0.3)
    axes[0].set_ylabel("tension [N]")
    axes[0].legend(fontsize=7)
    if new:
        fig.tight_layout()
    return fig


def stability_along_figure(curves: Mapping[str, tuple[np.ndarray, np.ndarray, float]], phase_ends: Sequence[float] = (),
                           ax: Axes | None = None) -> Figure:
    """The frozen-time largest real part along runs: ``curves`` maps a label to (t, largest real
    part, its value at rest at the start); the phases' ends dashed, zero solid."""
    fig, ax, new = axes_or_new(ax, (7.0, 3.8))
    for label, (t, re, rest) in curves.items():
        line = ax.plot(t, re, ".-", ms=3, lw=1.0, label=f"{label} (at rest: {rest:+.1f} 1/s)")
        ax.axhline(rest, color=line[0].get_color(), ls=":", lw=0.8)
    for e in phase_ends:
        ax.axvline(e, color="tab:red", ls="--", lw=0.8)
    ax.axhline(0.0, color="k", lw=0.8)
    ax.set_yscale("symlog", linthresh=10.0)
    ax.set_xlabel("t [s]")
    ax.set_ylabel("largest real part [1/s]")
    ax.grid(alpha=0.3)
    ax.legend(fontsize=8)
    if new:
        fig.tight_layout()
    return fig


__all__ = ["velocity_profile_figure", "strike_figure", "tracking_tensions_figure", "stability_along_figure"]
