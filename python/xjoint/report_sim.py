"""Simulation section of the report: seed 001 Fig. 8 (2J2C, CTC and PCTC on q = x)
and seed 000 Figs. 11-12 style runs (4J3C on the wall)."""

from __future__ import annotations

import os

import numpy as np

from . import trajectory
from .control import Admittance, ContactSupervisor, Pctc, TaskCtc
from .robot import Robot
from .sim import SimResult, Wall, simulate


def _panels(folder: str, name: str, runs: dict[str, SimResult], robot: Robot, coord: str = "x") -> str:
    import matplotlib.pyplot as plt

    fig, axes = plt.subplots(len(runs), 3, figsize=(13, 3.2 * len(runs)), squeeze=False)
    k = "xyg".index(coord)
    for row, (label, run) in enumerate(runs.items()):
        ax = axes[row]
        ax[0].plot(run.t, run.ee[:, k], label=coord)
        ax[0].plot(run.t, run.q_d[:, 0], "--", label=f"{coord}_d")
        ax[0].set_ylabel(f"{coord} [m]")
        for j, cable in enumerate(robot.cables):
            ax[1].plot(run.t, run.tensions[:, j], color=cable.color, label=cable.name)
        ax[1].set_ylabel("tensions [N]")
        ax[2].plot(run.t, np.degrees(run.alpha))
        ax[2].set_ylabel("alpha [deg]")
        for a in ax:
            a.set_xlabel("t [s]")
            a.grid(alpha=0.3)
        ax[0].legend(fontsize=7)
        ax[1].legend(fontsize=7)
        stop = "" if run.stopped is None else f" - stopped at {run.stopped[0]:.2f} s"
        ax[0].set_title(label + stop, fontsize=9)
    fig.tight_layout()
    fig.savefig(os.path.join(folder, name), dpi=110)
    plt.close(fig)
    return name


def sim_section(folder: str) -> str:
    robot = Robot.preset("2j2c")
    x_end = robot.end_effector(np.radians([60.0, 60.0]))[0]
    path = trajectory.cycloidal([0.0], [x_end], 6.0)
    runs = {law: simulate(robot, cls(robot, outputs="x", omega=10.0, f_min=10.0, f_max=140.0), path, duration=8.0)
            for law, cls in (("CTC", TaskCtc), ("PCTC", Pctc))}
    fig8 = _panels(folder, "sim-2j2c-fig8.png", runs, robot)
    ctc = runs["CTC"]
    first = np.degrees(ctc.alpha[np.argmax(ctc.saturated)]) if ctc.saturated.any() else None
    last = np.degrees(ctc.alpha[-1])
    for law, run in runs.items():
        run.to_csv(os.path.join(folder, f"sim-2j2c-{law.lower()}.csv"))

    robot4 = Robot.preset("4j3c-force")
    eq = robot4.equilibrium({"x": -0.20, "y": 0.25}, f_min=10.0)
    wall = Wall(position=-0.22, normal_sign=1.0, stiffness=1e5, damping=200.0)
    adm = simulate(robot4, Admittance(robot4, m_d=1.0, d_d=40.0, k_d=100.0, omega=12.0),
                   trajectory.cycloidal([-0.20, 0.25], [-0.25, 0.25], 2.0), duration=5.0, alpha0=eq.alpha, wall=wall)
    sup_path = trajectory.cycloidal([-0.20, 0.25], [-0.23, 0.25], 1.0).pause(1.0).then([-0.23, 0.15], 3.0).pause(1.0)
    sup = simulate(robot4, ContactSupervisor(robot4, f_desired=3.0, omega=12.0), sup_path, duration=6.0,
                   alpha0=eq.alpha, wall=wall)
    wall_fig = _panels(folder, "sim-4j3c-wall.png", {"admittance, x_d 0.03 m behind the wall": adm,
                                                     "contact supervisor (PCTC -> PHFMC, 3 N)": sup}, robot4)
    moving = (sup.t > 2.5) & (sup.t < 5.0)
    return (
        "<section id='simulation'><h2>Simulation</h2>"
        "<h3>2J2C, q = x (seed 001 Fig. 8)</h3><p>Cycloidal path of x from the straight pose to alpha = 60 deg in "
        "6 s (the paper's path and timing are not stated), omega = 10, f_min = 10 N, saturation 140 N, control at "
        "1 kHz, plant RK4 at 10 kHz. "
        + (f"CTC saturates first at alpha = [{first[0]:.1f}, {first[1]:.1f}] deg" if first is not None else "CTC never saturates")
        + (f"; the run stops at {ctc.stopped[0]:.2f} s with alpha = [{last[0]:.1f}, {last[1]:.1f}] deg ({ctc.stopped[1]})"
           if ctc.stopped else "")
        + ". Seed 001 reports the divergence at [47.2, 47.1] deg. PCTC follows the whole path"
        + (" without saturation." if not runs["PCTC"].saturated.any() else ".")
        + f"</p><img src='{fig8}' style='width:100%'>"
        "<h3>4J3C on a wall at x = -0.22 m (seed 000 §V)</h3>"
        f"<p>Admittance (M_d = 1, D_d = 40, K_d = 100, desired x 0.03 m behind the wall): final wall force "
        f"{adm.f_ext[-1, 0]:.3f} N (K_d delta = 3 N). Contact supervisor with PHFMC at 3 N while moving down along "
        f"the wall: force between {sup.f_ext[moving, 0].min():.3f} and {sup.f_ext[moving, 0].max():.3f} N. Wall "
        f"stiffness 1e5 N/m, damping 200 N s/m, no friction; ideal sensors.</p><img src='{wall_fig}' style='width:100%'>"
        "</section>"
    )
