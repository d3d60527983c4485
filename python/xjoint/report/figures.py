"""The figures of the papers' items in the report: each draws data computed by
:mod:`xjoint.papers` (the paper's values and labels in its titles) and returns the Matplotlib
``Figure``; the sections save them. The figures of the API's own data are
:mod:`xjoint.plots`'s."""

from __future__ import annotations

from typing import TYPE_CHECKING, Any

import numpy as np

from ..plots import robot_figure
from ..plots.maps import STABLE, UNSTABLE

if TYPE_CHECKING:
    from matplotlib.figure import Figure

    from ..papers.pulley_contact import ContactMap
    from ..robot import Robot

#: the colour of each metamodule's joints
METAMODULE_COLORS = ["tab:blue", "tab:red", "tab:green", "tab:orange", "tab:purple"]


def _fmt(v: np.ndarray, digits: int = 2) -> str:
    return "[" + ", ".join(f"{x:.{digits}f}" for x in np.atleast_1d(v)) + "]"


def fmin_sweep_figure(sweep: dict[str, np.ndarray], robot: Robot) -> Figure:
    """Seed 001 Figs. 3-4: the 6J4C's angles (colour: metamodule, dashed: its second joint) and
    sigma_min(Z) / sigma_max(Z) against f_min (``sweep``: :func:`xjoint.papers.seed001.fmin_sweep_6j4c`)."""
    import matplotlib.pyplot as plt

    groups, _ = robot.metamodules()
    f = sweep["f_min"]
    fig, (ax1, ax2) = plt.subplots(1, 2, figsize=(11, 4))
    for g, joints in enumerate(groups):
        for k, i in enumerate(joints):
            ax1.plot(f, np.degrees(sweep["alpha"][:, i]), color=METAMODULE_COLORS[g % 5], ls="-" if k == 0 else "--",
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
    return fig


def fmin_poses_figure(sweep: dict[str, np.ndarray], robot: Robot) -> Figure:
    """The 6J4C of :func:`fmin_sweep_figure` at the first and the last f_min of the sweep."""
    import matplotlib.pyplot as plt

    f = sweep["f_min"]
    fig, axes = plt.subplots(1, 2, figsize=(9, 4.5))
    for ax, idx in zip(axes, (0, len(f) - 1)):
        robot_figure(robot, sweep["alpha"][idx], ax=ax, show_springs=False,
                     title=f"f_min = {f[idx]:.0f} N, alpha = {_fmt(np.degrees(sweep['alpha'][idx]), 1)} deg")
        ax.title.set_fontsize(9)
    fig.tight_layout()
    return fig


def sweep_2j2c_figure(s: dict[str, np.ndarray], paper_deg: dict[str, tuple[float, float]], *,
                      clip: float = 12.0) -> Figure:
    """Seed 001 Figs. 6-7 and 12-13: the 2J2C's largest real part under CTC and PCTC (the paper's
    unstable intervals shaded) on a linear axis of +-``clip`` 1/s, the values beyond it drawn at its
    edge with their largest printed; the indicators B_q, K_q, B_q' along alpha_1 = alpha_2 each on
    its own linear axis with its unit (B_q' has a pole: the axis holds 4x its median magnitude and
    the rest is marked), their sign changes dotted (``s``: :func:`xjoint.papers.seed001.sweep_2j2c`,
    ``paper_deg``: :data:`xjoint.papers.seed001.PAPER_2J2C_DEG`)."""
    import matplotlib.pyplot as plt

    a = s["alpha_deg"]
    fig = plt.figure(figsize=(9.0, 6.4))  # 1080 px at the report's 120 dpi: shown at its size, 9 pt stays 9 pt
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
    ax1.set_title("2J2C, q = x, omega = 10\n(seed 001 Figs. 6 and 12)", fontsize=10)
    ax1.grid(alpha=0.3)
    units = {"B_q": ("B_q = J_q M^-1 T", "[1/(kg m)]", "tab:red"), "K_q": ("K_q = J_q K^-1 T", "[1/N]", "black"),
             "B_q_prime": ("B_q' = (P M J_q^+)^-1 P T", "[1/(kg m)]", "tab:blue")}
    for row, (k, (label, unit, color)) in enumerate(units.items()):
        ax = fig.add_subplot(grid[row, 1])
        v = s[k]
        lim = 4.0 * float(np.median(np.abs(v))) if k == "B_q_prime" else 1.1 * float(np.nanmax(np.abs(v)))
        ax.plot(a, np.clip(v, -lim, lim), color=color)
        off = np.abs(v) > lim
        if off.any():
            notes.append(f"{label.split(' =')[0]} beyond +-{lim:.3g} (a pole) on {100 * off.mean():.0f} % of the axis")
            ax.plot(a[off], np.clip(v[off], -lim, lim), ".", color=color, ms=2)
        for i in np.flatnonzero(np.diff(np.sign(v))):
            if abs(v[i]) < lim and abs(v[i + 1]) < lim:
                ax.axvline(a[i], color=color, ls=":", lw=0.9)
        ax.axhline(0.0, color="black", lw=0.6)
        ax.set_ylim(-lim * 1.05, lim * 1.05)
        ax.set_ylabel(unit)
        ax.set_title(label, fontsize=9, loc="left")  # a title, not a legend over the curve
        ax.grid(alpha=0.3)
        if row == 2:
            ax.set_xlabel("alpha_1 = alpha_2 [deg]")
    # the legend and the notes below the panels, not over the curves
    handles, labels = ax1.get_legend_handles_labels()
    fig.legend(handles, labels, fontsize=9, loc="lower center", ncol=4, bbox_to_anchor=(0.5, 0.0))
    text = ["right: the indicators of seed 001 Figs. 7 and 13, their sign changes dotted"] + [
        n + " (dots: drawn at the axis edge)" for n in notes]
    fig.text(0.01, 0.06, "\n".join(text), fontsize=9, ha="left", va="bottom")
    fig.tight_layout(rect=(0.0, 0.06 + 0.035 * len(text), 1.0, 1.0))
    return fig


def friction_map_figure(fv: dict[str, np.ndarray], paper_deg: tuple[float, float]) -> Figure:
    """Seed 001 Fig. 12: where PCTC is stable over (alpha, f_v) (``fv``:
    :func:`xjoint.papers.seed001.pctc_over_friction`), the paper's interval ``paper_deg`` in red."""
    import matplotlib.pyplot as plt
    from matplotlib.colors import ListedColormap
    from matplotlib.lines import Line2D
    from matplotlib.patches import Patch

    fig, ax = plt.subplots(figsize=(6.5, 4.6))
    unstable = (fv["max_real"] > -1e-9).astype(float)
    ax.pcolormesh(fv["alpha_deg"], fv["f_v"], 1.0 - unstable, cmap=ListedColormap([UNSTABLE, STABLE]), vmin=0, vmax=1,
                  shading="nearest", rasterized=True)
    fig.legend(handles=[Patch(color=STABLE, label="stable"), Patch(color=UNSTABLE, label="unstable"),
                        Line2D([], [], color="red", lw=0.8, label="seed 001's interval")], fontsize=9, loc="lower center",
               ncol=3)  # below the map, not over it
    ax.set_yscale("log")
    ax.axvline(paper_deg[0], color="red", lw=0.8)
    ax.axvline(paper_deg[1], color="red", lw=0.8)
    ax.set_xlabel("alpha_1 = alpha_2 [deg]")
    ax.set_ylabel("f_v [N m s/rad]")
    ax.set_title("2J2C, PCTC on q = x over alpha and f_v (seed 001 Fig. 12)", fontsize=10)
    fig.tight_layout(rect=(0.0, 0.07, 1.0, 1.0))
    return fig


def wall_paths_figure(ys: np.ndarray, curves: dict[str, np.ndarray], wall_x: float, *, clip: float = 15.0) -> Figure:
    """Seed 000 Figs. 5 and 7: one panel per curve of the largest real part along the wall, on a
    linear axis of +-``clip`` 1/s (the slow poles, which decide the stable side, stay readable);
    the unstable intervals shaded red, the values beyond the axis drawn at its edge and their
    largest printed (the unstable pole there is real and fast); ``ys``, ``curves``:
    :func:`xjoint.papers.seed000.wall_paths`."""
    import matplotlib.pyplot as plt

    columns = min(2, len(curves))
    rows = -(-len(curves) // columns)
    # at most two panels a row: 1100 px at the report's 110 dpi, shown at its size (9 pt stays 9 pt)
    fig, axes = plt.subplots(rows, columns, figsize=(10.0, 3.3 * rows + 0.5), squeeze=False, sharey=True, sharex=True)
    for ax, (label, v) in zip(axes.ravel(), curves.items()):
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
            label += f"; beyond the axis up to {np.sign(v[off][np.argmax(np.abs(v[off]))]) * top:+.2g} 1/s"
        ax.axhline(0.0, color="black", lw=0.8)
        ax.set_ylim(-clip * 1.05, clip * 1.05)
        ax.set_title(label, fontsize=10)  # the largest value in the title, not over the curve
        ax.grid(alpha=0.3)
    for ax in axes[-1]:
        ax.set_xlabel(f"y_EE [m] on the wall x = {wall_x:g} m")
    for ax in axes[:, 0]:
        ax.set_ylabel("max Re(pole) [1/s]")
    for ax in axes.ravel()[len(curves):]:
        ax.set_visible(False)
    legend: dict[str, Any] = {}
    for ax in axes.ravel():
        for handle, text in zip(*ax.get_legend_handles_labels()):
            legend.setdefault(text, handle)
    fig.legend(list(legend.values()), list(legend.keys()), fontsize=9, loc="lower center", ncol=len(legend))
    fig.tight_layout(rect=(0.0, 0.06, 1.0, 1.0))
    return fig


def contact_spikes_figure(rows: list[dict[str, Any]]) -> Figure:
    """The wall force's spike at the first contact against the end effector's speed towards the
    wall, for PHFMC and the admittance (rows of :func:`xjoint.papers.seed000.contact_spike_study`):
    the scenarios as they are (large marks), the approach durations (joined), the wall stiffness and
    M_d (small marks, labelled); and the tensions' swing after contact."""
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
    return fig


def cobot_steps_figure(steps: dict[float, tuple[np.ndarray, np.ndarray, np.ndarray]]) -> Figure:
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
    return fig


def friction_error_figure(fe: dict[str, Any]) -> Figure:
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
    return fig


def tension_error_figure(forces: np.ndarray, constant: np.ndarray, model2: np.ndarray, colours: list[str]) -> Figure:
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
    return fig


def pulley_contact_figure(maps: list[ContactMap]) -> Figure:
    """Which pulleys each cable touches over a map of two joint angles
    (:func:`xjoint.papers.pulley_contact.contact_map`): one panel per cable, the colour the
    number of its pulleys a taut cable leaves (0: the papers' model holds), grey where the
    taut path is not defined (the report saves it with ``bbox_inches="tight"``: its colour bar
    stands beside the panels)."""
    import matplotlib.pyplot as plt
    from matplotlib.colors import BoundaryNorm, ListedColormap

    most = max(len(m.pulleys) for m in maps)
    colours = ["#ffffff", "#fdd49e", "#fc8d59", "#d7301f", "#7f0000", "#3f007d", "#000000"][: most + 1]
    cmap = ListedColormap(colours).with_extremes(bad="#bbbbbb")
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
    return fig


def capstan_hysteresis_figure(sweep: dict[str, np.ndarray], title: str, cable: str) -> Figure:
    """The static hysteresis of capstan friction (:func:`xjoint.papers.capstan.hysteresis_sweep`):
    one panel per joint, its angle against the swept cable's motor tension, reeling in and paying
    out (the two ends of the band of static poses) and without the friction."""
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
    return fig


__all__ = ["fmin_sweep_figure", "fmin_poses_figure", "sweep_2j2c_figure", "friction_map_figure", "wall_paths_figure",
           "contact_spikes_figure", "cobot_steps_figure", "friction_error_figure", "tension_error_figure",
           "pulley_contact_figure", "capstan_hysteresis_figure"]
