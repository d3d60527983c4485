"""Stability section of the report (first results): the 2J2C with q = x under
CTC and PCTC (seed 001 §3.3.1, §4.3.1, Figs. 6-7 and 12-13)."""

from __future__ import annotations

import os

import numpy as np

from .control import Pctc, TaskCtc
from .robot import Robot
from .stability import indicators, linearize

#: seed 001 §3.3.1 and §4.3.1: unstable intervals of alpha_l for q = x [deg]
PAPER_2J2C_DEG = {"CTC": (45.8, 73.4), "PCTC": (71.6, 77.1)}


def sweep_2j2c(step_deg: float = 0.1, omega: float = 10.0, robot: Robot | None = None) -> dict[str, np.ndarray]:
    """Max real part of the closed-loop poles and the indicators along alpha_1 = alpha_2."""
    robot = robot or Robot.preset("2j2c")
    angles = np.arange(step_deg, 90.0, step_deg)
    out: dict[str, list[float]] = {"CTC": [], "PCTC": [], "B_q": [], "K_q": [], "B_q_prime": []}
    for deg in angles:
        a = np.radians([deg, deg])
        x = robot.end_effector(a)[0]
        # start at the pose itself: beyond dx/dalpha = 0 (73.3 deg) the same x has two poses
        eq = robot.equilibrium({"x": x}, f_min=10.0, start=a)
        for name, cls in (("CTC", TaskCtc), ("PCTC", Pctc)):
            out[name].append(linearize(robot, cls(robot, outputs="x", omega=omega), eq).max_real)
        ind = indicators(robot, eq.alpha, "x")
        for k in ("B_q", "K_q", "B_q_prime"):
            out[k].append(float(ind[k][0, 0]))
    return {"alpha_deg": angles, **{k: np.array(v) for k, v in out.items()}}


def worst_pole_other_outputs(step_deg: float = 1.0, omega: float = 10.0) -> dict[str, float]:
    """Largest real part of the poles of the 2J2C for q = y and q = gamma over alpha_l in
    [-89, 89] deg (alpha = 0 skipped for y: dy/dalpha = 0 there, a singularity)."""
    robot = Robot.preset("2j2c")
    out: dict[str, float] = {}
    for coord in ("y", "g"):
        for law, cls in (("CTC", TaskCtc), ("PCTC", Pctc)):
            worst = -np.inf
            for deg in np.arange(-89.0, 89.01, step_deg):
                if coord == "y" and abs(deg) < 1e-9:
                    continue
                a = np.radians([deg, deg])
                eq = robot.equilibrium({coord: robot.end_effector(a)["xyg".index(coord)]}, f_min=10.0, start=a)
                worst = max(worst, linearize(robot, cls(robot, outputs=coord, omega=omega), eq).max_real)
            out[f"{law}, q = {'gamma' if coord == 'g' else coord}"] = worst
    return out


def unstable_interval(alpha_deg: np.ndarray, max_real: np.ndarray) -> tuple[float, float] | None:
    bad = alpha_deg[max_real > 1e-9]
    return (float(bad[0]), float(bad[-1])) if bad.size else None


def stability_section(folder: str, map_points: int = 181, quick: bool = False) -> str:
    import matplotlib.pyplot as plt

    s = sweep_2j2c(step_deg=0.5 if quick else 0.1)
    a = s["alpha_deg"]
    fig, (ax1, ax2) = plt.subplots(1, 2, figsize=(11, 4))
    rows = []
    for name, color in (("CTC", "tab:red"), ("PCTC", "tab:blue")):
        ax1.plot(a, s[name], color=color, label=f"{name}, xjoint")
        lo, hi = PAPER_2J2C_DEG[name]
        ax1.axvspan(lo, hi, color=color, alpha=0.12, label=f"{name} unstable, seed 001")
        ours = unstable_interval(a, s[name])
        rows.append(f"<tr><td>{name}</td><td>[{lo}, {hi}]</td><td>"
                    + (f"[{ours[0]:.1f}, {ours[1]:.1f}]" if ours else "none") + "</td></tr>")
    ax1.axhline(0.0, color="black", lw=0.8)
    ax1.set_ylim(-12, 12)
    ax1.set_xlabel("alpha_1 = alpha_2 [deg]")
    ax1.set_ylabel("max real part of the poles [1/s]")
    ax1.set_title("2J2C, q = x, omega = 10 (seed 001 Figs. 6 and 12)", fontsize=9)
    ax1.legend(fontsize=7)
    ax1.grid(alpha=0.3)
    for k, color in (("B_q", "tab:red"), ("K_q", "black"), ("B_q_prime", "tab:blue")):
        v = s[k]
        # arctan scaling keeps the signs readable across poles of B_q'
        ax2.plot(a, 2 / np.pi * np.arctan(v / np.median(np.abs(v))), color=color, label=k.replace("_prime", "'"))
    ax2.axhline(0.0, color="black", lw=0.8)
    ax2.set_xlabel("alpha_1 = alpha_2 [deg]")
    ax2.set_ylabel("(2/pi) atan(indicator / median |indicator|)")
    ax2.set_title("B_q, K_q, B_q' (seed 001 Figs. 7 and 13)", fontsize=9)
    ax2.legend(fontsize=7)
    ax2.grid(alpha=0.3)
    fig.tight_layout()
    fig.savefig(os.path.join(folder, "stability-2j2c.png"), dpi=130)
    fig.savefig(os.path.join(folder, "stability-2j2c.svg"))
    plt.close(fig)
    np.savetxt(os.path.join(folder, "stability-2j2c.csv"), np.column_stack([s[k] for k in s]), delimiter=",",
               header=",".join(s), comments="", fmt="%.9g")

    others = worst_pole_other_outputs(step_deg=5.0 if quick else 1.0)
    others_rows = "".join(f"<tr><td>{k}</td><td>{v:.3f}</td></tr>" for k, v in others.items())

    def zeros(v: np.ndarray) -> str:
        idx = np.nonzero(np.diff(np.sign(v)))[0]
        return ", ".join(f"{a[i]:.1f}" for i in idx) or "none"

    return (
        "<section id='stability'><h2>Stability (first results)</h2>"
        "<p>Closed loop of the 2J2C (degenerate, no gravity, r = 0) with q = x, omega = 10 (the gains of seed 001 "
        "Fig. 8; the analysis figures do not state them), f_v = 0.1, f_min = 10 N, linearised from the controllers' "
        "own code. Unstable intervals of alpha_l [deg]:</p>"
        f"<table><tr><th>law</th><th>seed 001</th><th>xjoint</th></tr>{''.join(rows)}</table>"
        f"<p>Sign changes: B_q at {zeros(s['B_q'])} deg, K_q at {zeros(s['K_q'])} deg, B_q' at "
        f"{zeros(s['B_q_prime'])} deg. The PCTC interval barely moves with f_v in [0.02, 0.5], omega in "
        "[5, 20] or without motor inertia (see the note of this session).</p>"
        "<p>q = y and q = gamma: largest real part of the poles over alpha_l in [-89, 89] deg (seed 001: stable "
        f"everywhere):</p><table>{others_rows}</table>"
        "<img src='stability-2j2c.png' style='height:330px'>"
        "<p>Data: <a href='stability-2j2c.csv'>stability-2j2c.csv</a>.</p>"
        + maps_section(folder, points=map_points, points_6j4c=7 if quick else 19)
        + "</section>"
    )


def _map_figure(folder: str, robot: Robot, maps: dict, name: str) -> str:
    import matplotlib.pyplot as plt

    fig, axes = plt.subplots(1, 2 * len(maps), figsize=(5.2 * 2 * len(maps), 4.4))
    _, T = robot.metamodules()
    for col, (law, m) in enumerate(maps.items()):
        a1, a2 = m.axes_deg
        stable = np.where(m.feasible, (m.max_real < -1e-9).astype(float), np.nan)
        ax = axes[2 * col]
        ax.pcolormesh(a1, a2, stable.T, cmap="cividis", vmin=0, vmax=1, shading="nearest")
        ax.contour(a1, a2, m.det_jc.T, levels=[0.0], colors="red", linewidths=1.2)
        ax.set_xlabel("alpha_I [deg]")
        ax.set_ylabel("alpha_II [deg]")
        ax.set_title(f"{law}: {100 * m.unstable_share:.1f} % unstable (yellow: stable)", fontsize=9)
        ax = axes[2 * col + 1]
        g1, g2 = np.meshgrid(np.radians(a1), np.radians(a2), indexing="ij")
        pts = np.array([robot.end_effector(T @ np.array([u, v]))[:2] for u, v in zip(g1.ravel(), g2.ravel())])
        ax.scatter(pts[:, 0], pts[:, 1], c=stable.ravel(), cmap="cividis", vmin=0, vmax=1, s=2)
        ax.set_aspect("equal")
        ax.set_xlabel("x [m]")
        ax.set_ylabel("y [m]")
        ax.set_title(f"{law} in the task space", fontsize=9)
    fig.tight_layout()
    fig.savefig(os.path.join(folder, name), dpi=110)
    plt.close(fig)
    return name


def maps_section(folder: str, points: int = 181, points_6j4c: int = 19) -> str:
    """Seed 001 Figs. 9a/14a (3J3C degenerate) and the 6J4C unstable shares (Figs. 10, 15)."""
    from .stability import stability_map

    robot = Robot.preset("3j3c-degenerate")
    axis = np.linspace(-90.0, 90.0, points)
    maps = {law: stability_map(robot, lambda r, c=cls: c(r, outputs="xy", omega=10.0), [axis, axis])
            for law, cls in (("CTC", TaskCtc), ("PCTC", Pctc))}
    fig = _map_figure(folder, robot, maps, "stability-3j3c-degenerate.png")
    np.savez_compressed(os.path.join(folder, "stability-3j3c-degenerate.npz"), alpha_deg=axis,
                        **{f"{k}_max_real": m.max_real for k, m in maps.items()},
                        **{f"{k}_feasible": m.feasible for k, m in maps.items()}, det_jc=maps["CTC"].det_jc)
    robot6 = Robot.preset("6j4c-degenerate")
    axis6 = np.linspace(-90.0, 90.0, points_6j4c)
    maps6 = {law: stability_map(robot6, lambda r, c=cls: c(r, outputs="xyg", omega=10.0), [axis6] * 3,
                                outputs="xyg")
             for law, cls in (("CTC", TaskCtc), ("PCTC", Pctc))}
    rows = "".join(
        f"<tr><td>{law}</td><td>{100 * maps[law].unstable_share:.1f} %</td><td>{100 * maps6[law].unstable_share:.1f} %</td>"
        f"<td>{100 * np.mean(~maps6[law].feasible):.1f} %</td></tr>" for law in ("CTC", "PCTC"))
    return (
        "<h3>Stability maps of degenerate robots (seed 001 Figs. 9, 14, 10, 15)</h3>"
        f"<p>3J3C degenerate, q = [x, y], {points} x {points} grid of (alpha_I, alpha_II) in [-90, 90] deg; "
        f"6J4C degenerate, q = [x, y, gamma], {points_6j4c}^3 grid of the reduced angles. omega = 10, f_v = 0.1, f_min = 10 N "
        "(seed 001 does not state the gains of these maps). Red: det(J_c) = 0. The paper's shares are held out of "
        "our copy; ours:</p>"
        "<table><tr><th>law</th><th>3J3C unstable</th><th>6J4C unstable</th><th>6J4C points without a taut "
        f"equilibrium or controller</th></tr>{rows}</table><img src='{fig}' style='width:100%'>"
        "<p>Data: <a href='stability-3j3c-degenerate.npz'>stability-3j3c-degenerate.npz</a>.</p>"
    )
