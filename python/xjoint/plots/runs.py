"""The panels of simulated runs: :func:`runs_figure` (a scenario's runs, the panels its
``[output]`` asks for, the wall, contacts and rests of the reference marked) and
:func:`two_plants_figure` (one run on two plants, and their differences)."""

from __future__ import annotations

from collections.abc import Sequence
from typing import TYPE_CHECKING, Any

import numpy as np

from ..scenario import Run, Scenario, ScenarioError

if TYPE_CHECKING:
    from matplotlib.axes import Axes
    from matplotlib.figure import Figure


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


def runs_figure(scenario: Scenario, runs: Sequence[Run], *, columns: int = 3) -> Figure:
    """The panels of every run (the scenario's ``output.panels``; "q" becomes one panel per
    coordinate with its reference, and the tracking error, or for a run without a reference
    such as the cobot, its path in the plane with the user's hand), ``columns`` panels a row,
    each run's rows titled; the wall, the contact instants (seed 001 Fig. 26), the desired force
    and the reference's rests (seed 001 Fig. 23's shading) marked. Returns a new figure.

    Raises:
        ScenarioError: a panel of ``output.panels`` that is not one of these.
    """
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
    return fig


def two_plants_figure(ours: Any, theirs: Any) -> Figure:
    """The same run on the xjoint plant (``ours``) and on the MuJoCo plant (``theirs``, e.g.
    :func:`xjoint.mujoco.simulate`'s): the end-effector coordinates and the force on the wall
    against time, and their differences. Each run has ``t``, ``ee`` and ``f_ext`` (an
    :class:`xjoint.SimResult` or a :class:`xjoint.mujoco.MujocoRun`). Returns a new figure."""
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
    return fig


__all__ = ["runs_figure", "two_plants_figure"]
