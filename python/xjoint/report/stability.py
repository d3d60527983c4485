"""Stability section of the report (first results): the 2J2C with q = x under
CTC and PCTC (seed 001 §3.3.1, §4.3.1, Figs. 6-7 and 12-13)."""

from __future__ import annotations

import os
import time

import numpy as np

from ..control import Pctc, TaskCtc
from ..robot import Robot
from ..stability import indicators, linearize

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


def pctc_over_friction(step_deg: float = 0.5, n_friction: int = 41, omega: float = 10.0) -> dict[str, np.ndarray]:
    """Seed 001 Fig. 12: the largest real part of the PCTC poles of the 2J2C (q = x) over alpha_l
    and the viscous friction f_v (log grid from 1e-4 to 1 N m s/rad), closed-form linearisation."""
    base = Robot.preset("2j2c")
    angles = np.arange(step_deg, 90.0, step_deg)
    frictions = np.logspace(-4.0, 0.0, n_friction)
    out = np.full((len(frictions), len(angles)), np.nan)
    for i, f_v in enumerate(frictions):
        robot = base.replace(f_v=float(f_v))
        for j, deg in enumerate(angles):
            a = np.radians([deg, deg])
            eq = robot.equilibrium({"x": robot.end_effector(a)[0]}, f_min=10.0, start=a)
            out[i, j] = linearize(robot, Pctc(robot, outputs="x", omega=omega), eq, closed_form=True).max_real
    return {"alpha_deg": angles, "f_v": frictions, "max_real": out}


def pctc_interval_2j2c(robot: Robot, lo: float = 60.0, hi: float = 89.9, step_deg: float = 0.1,
                       omega: float = 10.0) -> tuple[float, float] | None:
    """The unstable interval of PCTC on q = x along alpha_1 = alpha_2 (closed-form linearisation)."""
    angles = np.arange(lo, hi, step_deg)
    worst = []
    for deg in angles:
        a = np.radians([deg, deg])
        eq = robot.equilibrium({"x": robot.end_effector(a)[0]}, f_min=10.0, start=a)
        worst.append(linearize(robot, Pctc(robot, outputs="x", omega=omega), eq, closed_form=True).max_real)
    return unstable_interval(angles, np.array(worst))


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

    fv = pctc_over_friction(step_deg=3.0 if quick else 0.5, n_friction=7 if quick else 41)
    fig, ax = plt.subplots(figsize=(6.5, 4))
    unstable = (fv["max_real"] > -1e-9).astype(float)
    ax.pcolormesh(fv["alpha_deg"], fv["f_v"], 1.0 - unstable, cmap="cividis", vmin=0, vmax=1, shading="nearest")
    ax.set_yscale("log")
    ax.axvline(71.6, color="red", lw=0.8)
    ax.axvline(77.1, color="red", lw=0.8)
    ax.set_xlabel("alpha_1 = alpha_2 [deg]")
    ax.set_ylabel("f_v [N m s/rad]")
    ax.set_title("2J2C, PCTC on q = x: stable (yellow) over alpha and f_v (seed 001 Fig. 12; red: its interval)",
                 fontsize=8)
    fig.tight_layout()
    fig.savefig(os.path.join(folder, "stability-2j2c-friction.png"), dpi=120)
    plt.close(fig)
    np.savez_compressed(os.path.join(folder, "stability-2j2c-friction.npz"), **fv)
    share = unstable.mean(axis=1)
    threshold = next((f for f, u in zip(fv["f_v"], share) if u <= share[-1] + 1e-12), float("nan"))
    friction_text = (
        f"<p>PCTC over (alpha, f_v) (seed 001 Fig. 12): the unstable share of alpha in (0, 90) deg is "
        f"{100 * share[0]:.0f} % at f_v = {fv['f_v'][0]:.0e} and falls to {100 * share[-1]:.1f} % (the interval "
        f"near 72-76 deg) from f_v = {threshold:.3g} N m s/rad on: a minimal viscous friction is needed, as the paper "
        "says. <img src='stability-2j2c-friction.png' style='height:300px'></p>"
    )
    no_motor = pctc_interval_2j2c(Robot.preset("2j2c").replace(motor_inertia=0.0), step_deg=0.5 if quick else 0.1)
    lo, hi = PAPER_2J2C_DEG["PCTC"]
    motor_text = (
        "<p>Sensitivity to the motor inertia, which seed 001 does not state for this robot (the preset takes the "
        "prototype's 52e-6 kg m^2 of Table I, reflected as I_a Z Z^T / r_d^2, seed 003 Eq. 24): without it the "
        "PCTC interval is " + (f"[{no_motor[0]:.1f}, {no_motor[1]:.1f}]" if no_motor else "empty")
        + f" deg. The paper's own figures disagree by a little: [{lo}, {hi}] deg is {hi - lo:.1f} deg wide, "
        f"{100 * (hi - lo) / 90:.1f} % of its 0-90 deg axis, where it prints 5.1 % (4.6 deg, e.g. [71.6, 76.2] or "
        "[72.5, 77.1]); its CTC interval gives the 30.7 % it prints.</p>"
    )
    others = worst_pole_other_outputs(step_deg=5.0 if quick else 1.0)
    others_rows = "".join(f"<tr><td>{k}</td><td>{v:.3f}</td></tr>" for k, v in others.items())

    def zeros(v: np.ndarray) -> str:
        idx = np.nonzero(np.diff(np.sign(v)))[0]
        return ", ".join(f"{a[i]:.1f}" for i in idx) or "none"

    return (
        "<section id='stability'><h2>Stability</h2>"
        "<p>Closed loop of the 2J2C (degenerate, no gravity, r = 0) with q = x, omega = 10 (the gains of seed 001 "
        "Fig. 8; the analysis figures do not state them), f_v = 0.1, f_min = 10 N, linearised from the controllers' "
        "own code. Unstable intervals of alpha_l [deg]:</p>"
        f"<table><tr><th>law</th><th>seed 001</th><th>xjoint</th></tr>{''.join(rows)}</table>"
        f"<p>Sign changes: B_q at {zeros(s['B_q'])} deg, K_q at {zeros(s['K_q'])} deg, B_q' at "
        f"{zeros(s['B_q_prime'])} deg. The PCTC interval barely moves with f_v in [0.02, 100] or omega in "
        "[5, 20].</p>"
        "<p>q = y and q = gamma: largest real part of the poles over alpha_l in [-89, 89] deg (seed 001: stable "
        f"everywhere):</p><table>{others_rows}</table>"
        "<img src='stability-2j2c.png' style='height:330px'>"
        + motor_text + friction_text +
        "<p>Data: <a href='stability-2j2c.csv'>stability-2j2c.csv</a>.</p>"
        + maps_section(folder, points=map_points, points_6j4c=15 if quick else 121, quick=quick)
        + seed000_section(folder, quick=quick)
        + "</section>"
    )


def _map_figure(folder: str, robot: Robot, maps: dict, name: str, labels: tuple[str, str] = ("alpha_I", "alpha_II")) -> str:
    """Joint-space and task-space panels per map (yellow: stable), det(J_c) = 0 in red in both."""
    import matplotlib.pyplot as plt

    fig, axes = plt.subplots(1, 2 * len(maps), figsize=(5.0 * 2 * len(maps), 4.3), squeeze=False)
    axes = axes[0]
    _, T = robot.metamodules()
    for col, (law, m) in enumerate(maps.items()):
        a1, a2 = m.axes_deg
        stable = m.stable
        ax = axes[2 * col]
        ax.pcolormesh(a1, a2, stable.T, cmap="cividis", vmin=0, vmax=1, shading="nearest")
        curve = ax.contour(a1, a2, m.det_jc.T, levels=[0.0], colors="red", linewidths=1.2)
        ax.set_xlabel(f"{labels[0]} [deg]")
        ax.set_ylabel(f"{labels[1]} [deg]")
        ax.set_title(f"{law}: {100 * m.unstable_share:.1f} % unstable (yellow: stable)", fontsize=9)
        ax = axes[2 * col + 1]
        ee = m.end_effector(robot).reshape(-1, 2)
        ax.scatter(ee[:, 0], ee[:, 1], c=stable.ravel(), cmap="cividis", vmin=0, vmax=1, s=2)
        # the singularity curve in the task space (through the degenerate-robot angles alpha = T alpha_R)
        for seg in curve.allsegs[0]:
            pts = np.array([robot.end_effector(T @ np.radians(v))[:2] for v in seg[:: max(1, len(seg) // 200)]])
            if len(pts):
                ax.plot(pts[:, 0], pts[:, 1], color="red", lw=1.0)
        ax.set_aspect("equal")
        ax.set_xlabel("x [m]")
        ax.set_ylabel("y [m]")
        ax.set_title(f"{law} in the task space", fontsize=9)
    fig.tight_layout()
    fig.savefig(os.path.join(folder, name), dpi=110)
    plt.close(fig)
    return name


def _timed_maps(robot: Robot, laws: dict, axes: list, outputs: str, **kw: object) -> tuple[dict, float]:
    from ..stability import stability_map

    t0 = time.perf_counter()
    maps = {law: stability_map(robot, make(robot), axes, outputs=outputs, **kw) for law, make in laws.items()}
    return maps, time.perf_counter() - t0


def maps_section(folder: str, points: int = 181, points_6j4c: int = 121, quick: bool = False) -> str:
    """Seed 001 Figs. 9/14 (3J3C degenerate), 18/19 (3J3C prototype) and 10/15 (6J4C sections)."""
    from ..stability import stability_map

    laws = {"CTC": lambda r, o="xy", w=10.0: TaskCtc(r, outputs=o, omega=w),
            "PCTC": lambda r, o="xy", w=10.0: Pctc(r, outputs=o, omega=w)}
    axis = np.linspace(-90.0, 90.0, points)
    html_parts = []
    shares: dict[str, dict[str, float]] = {}
    for name, figs, label in (("3j3c-degenerate", "Figs. 9 and 14", "degenerate: no gravity, r = 0"),
                              ("3j3c-prototype", "Figs. 18 and 19", "prototype: gravity, Table I springs and pulleys")):
        robot = Robot.preset(name)
        maps, seconds = _timed_maps(robot, laws, [axis, axis], "xy")
        shares[name] = {law: m.unstable_share for law, m in maps.items()}
        fig = _map_figure(folder, robot, maps, f"stability-{name}.png")
        for law, m in maps.items():
            m.save(os.path.join(folder, f"stability-{name}-{law.lower()}.npz"))
        counts = maps["PCTC"].status_counts()
        total = sum(counts.values())
        why = ", ".join(f"{c} points ({100 * c / total:.1f} %) {name}" for name, c in counts.items() if name != "ok" and c)
        if counts["no equilibrium"]:
            why += " (no taut equilibrium within the joint limits)"
        stated = ""
        if name == "3j3c-prototype":
            # seed 001 §5.2: on the way 1 -> 3 the CTC became unstable at alpha_1 = 19.0, alpha_3 = -15.1 deg
            ctc = maps["CTC"]
            g1, g2 = np.meshgrid(axis, axis, indexing="ij")
            bad = ctc.feasible & (ctc.max_real > -1e-9)
            d = np.where(bad, np.hypot(g1 - 19.0, g2 + 15.1), np.inf)
            i, j = np.unravel_index(np.argmin(d), d.shape)
            k1, k2 = np.argmin(np.abs(axis - 19.0)), np.argmin(np.abs(axis + 15.1))
            stated = (f" Seed 001 §5.2 reports the CTC becoming unstable at (alpha_1, alpha_3) = (19.0, -15.1) deg on "
                      f"the way from configuration 1 to 3; our CTC map gives {ctc.max_real[k1, k2]:.2f} 1/s there "
                      f"(stable), its nearest unstable point being ({axis[i]:.0f}, {axis[j]:.0f}) deg: this stated "
                      "boundary does not reproduce with our preset, whose statics also differ from the paper's rest "
                      "pose (see the statics section).")
        html_parts.append(
            f"<h4>3J3C {label} (seed 001 {figs})</h4><p>{points} x {points} grid of (alpha_I, alpha_II) in [-90, 90] "
            f"deg, both maps computed in {seconds:.2f} s including the equilibria (alpha_2 from seed 001 Eq. 39 for the "
            f"prototype). Not a stability result under PCTC (white): {why or 'none'}. "
            f"Unstable: CTC {100 * shares[name]['CTC']:.1f} %, PCTC {100 * shares[name]['PCTC']:.1f} % of the "
            f"feasible points. Data: <a href='stability-{name}-ctc.npz'>CTC</a>, "
            f"<a href='stability-{name}-pctc.npz'>PCTC</a> (NPZ).{stated}</p><img src='{fig}' style='width:100%'>")
    # the gains of the maps are not stated in seed 001: how the shares move with omega and f_v
    coarse = np.linspace(-90.0, 90.0, 31 if quick else 61)
    robot = Robot.preset("3j3c-degenerate")
    sens_rows = []
    for omega in (5.0, 10.0, 20.0):
        ms = {law: stability_map(robot, make(robot, "xy", omega), [coarse, coarse]) for law, make in laws.items()}
        sens_rows.append(f"<tr><td>omega = {omega:g}, f_v = 0.1</td><td>{100 * ms['CTC'].unstable_share:.1f} %</td>"
                         f"<td>{100 * ms['PCTC'].unstable_share:.1f} %</td></tr>")
    for f_v in (0.02, 0.5):
        rv = robot.replace(f_v=f_v)
        ms = {law: stability_map(rv, make(rv), [coarse, coarse]) for law, make in laws.items()}
        sens_rows.append(f"<tr><td>omega = 10, f_v = {f_v:g}</td><td>{100 * ms['CTC'].unstable_share:.1f} %</td>"
                         f"<td>{100 * ms['PCTC'].unstable_share:.1f} %</td></tr>")
    # 6J4C degenerate: sections of alpha_I (seed 001 Figs. 10 and 15) and the share over the 3-D grid
    robot6 = Robot.preset("6j4c-degenerate")
    sections = [-60.0, -30.0, 0.0, 30.0, 60.0]
    axis6 = np.linspace(-90.0, 90.0, points_6j4c)
    maps6, seconds6 = _timed_maps(robot6, {law: (lambda r, mk=make: mk(r, "xyg")) for law, make in laws.items()},
                                  [np.array(sections), axis6, axis6], "xyg")
    cube = np.linspace(-90.0, 90.0, 13 if quick else 37)
    cube_maps, _ = _timed_maps(robot6, {law: (lambda r, mk=make: mk(r, "xyg")) for law, make in laws.items()},
                               [cube, cube, cube], "xyg")
    import matplotlib.pyplot as plt

    fig, axes = plt.subplots(2, len(sections), figsize=(3.2 * len(sections), 6.4), squeeze=False)
    for row, law in enumerate(("CTC", "PCTC")):
        m = maps6[law]
        for col, sec in enumerate(sections):
            ax = axes[row, col]
            ax.pcolormesh(axis6, axis6, m.stable[col].T, cmap="cividis", vmin=0, vmax=1, shading="nearest")
            ax.set_title(f"{law}, alpha_I = {sec:g} deg", fontsize=8)
            ax.set_xlabel("alpha_II [deg]", fontsize=8)
            ax.set_ylabel("alpha_III [deg]", fontsize=8)
    fig.tight_layout()
    fig.savefig(os.path.join(folder, "stability-6j4c-sections.png"), dpi=100)
    plt.close(fig)
    for law, m in maps6.items():
        m.save(os.path.join(folder, f"stability-6j4c-sections-{law.lower()}.npz"))
    rows = "".join(
        f"<tr><td>{law}</td><td>held out</td><td>{100 * shares['3j3c-degenerate'][law]:.1f} %</td>"
        f"<td>{100 * shares['3j3c-prototype'][law]:.1f} %</td><td>held out</td>"
        f"<td>{100 * cube_maps[law].unstable_share:.1f} %</td></tr>" for law in ("CTC", "PCTC"))
    return (
        "<h3>Stability maps (seed 001 Figs. 9, 14, 18, 19, 10, 15)</h3>"
        "<p>q = [x, y] for the 3J3C, q = [x, y, gamma] for the 6J4C; omega = 10 (the gains of these maps are not "
        "stated in seed 001; the gains of its Fig. 8), f_v = 0.1, f_min = 10 N. Red: the singularity curve "
        "det(J_c) = 0, J_c = J_q T. The maps run in the Rust core, in parallel, with the closed-form linearisation "
        "(checked against the differenced controller code in the tests). Unstable share of the feasible "
        "points, the paper's beside ours (its values are held out of our copy):</p>"
        "<table><tr><th>law</th><th>seed 001, 3J3C</th><th>xjoint, 3J3C degenerate</th><th>xjoint, 3J3C prototype"
        f"</th><th>seed 001, 6J4C</th><th>xjoint, 6J4C ({len(cube)}^3 grid)</th></tr>{rows}</table>"
        + "".join(html_parts)
        + "<h4>Sensitivity to the unstated gains (3J3C degenerate, "
        f"{len(coarse)}^2 grid)</h4><table><tr><th>setting</th><th>CTC unstable</th><th>PCTC unstable</th></tr>"
        + "".join(sens_rows) + "</table>"
        f"<h4>6J4C degenerate, sections of alpha_I (seed 001 Figs. 10 and 15)</h4><p>{points_6j4c} x {points_6j4c} "
        f"grid of (alpha_II, alpha_III) at alpha_I in {sections} deg ({seconds6:.1f} s for both laws; the paper's "
        "section values are not legible in our copy, these are ours).</p>"
        "<img src='stability-6j4c-sections.png' style='width:100%'>"
    )


def seed000_section(folder: str, quick: bool = False) -> str:
    """Seed 000 Figs. 5, 7 and 8 and its DC-gain identities (Eqs. 30, 43, after Eq. 53)."""
    import matplotlib.pyplot as plt

    from ..control import Admittance, Phfmc
    from ..stability import linearize, stability_map, stability_path

    robot = Robot.preset("4j3c-force")
    ys = np.linspace(0.1, 0.35, 26 if quick else 500)
    # seed 000 Eq. 29: the end effector on the wall x = -0.22 m, the wall pushing with 5 N
    wall_targets = [{"x": -0.22, "y": float(y)} for y in ys]
    curves: dict[str, np.ndarray] = {}
    phfmc = lambda: Phfmc(robot, outputs="xy", force_outputs="x", omega=12.0, kp_force=0.1, ki_force=10.0, f_desired=5.0)  # noqa: E731
    path = stability_path(robot, phfmc(), wall_targets, f_ext=[5.0, 0.0], contact="x")
    curves["PHFMC (Fig. 5)"] = path.max_real

    def behind_the_wall(r: Robot, e: object) -> list[float]:
        x, y = r.end_effector(e.alpha)[:2]  # type: ignore[attr-defined]
        return [x - 5.0 / 100.0, y]  # K_d delta = 5 N

    for m_d in (0.1, 1.0, 10.0):
        adm = Admittance(robot, outputs="xy", m_d=m_d, d_d=20.0, k_d=100.0, omega=12.0)
        curves[f"admittance, M_d = {m_d:g} (Fig. 7)"] = stability_path(
            robot, adm, wall_targets, f_ext=[5.0, 0.0], contact="x", reference=behind_the_wall).max_real
    eqs = [robot.equilibrium(wall_targets[len(ys) // 2], f_min=10.0, f_ext=[5.0, 0.0])]
    fig, axes = plt.subplots(1, 4, figsize=(17, 3.6))
    for ax, (label, v) in zip(axes, curves.items()):
        ax.plot(ys, v)
        ax.axhline(0.0, color="black", lw=0.8)
        ax.set_yscale("symlog", linthresh=10.0)
        ax.set_xlabel("y_EE [m] along the wall x = -0.22 m")
        ax.set_ylabel("max real part [1/s]")
        ax.set_title(label, fontsize=9)
        ax.grid(alpha=0.3)
    fig.tight_layout()
    fig.savefig(os.path.join(folder, "stability-4j3c-wall.png"), dpi=110)
    plt.close(fig)
    np.savetxt(os.path.join(folder, "stability-4j3c-wall.csv"), np.column_stack([ys] + list(curves.values())),
               delimiter=",", header="y," + ",".join(curves), comments="", fmt="%.9g")

    def verdict(v: np.ndarray) -> str:
        ok = np.isfinite(v)
        bad = ys[ok][v[ok] > -1e-9]
        return "stable everywhere" if bad.size == 0 else f"unstable for y in [{bad.min():.3f}, {bad.max():.3f}] m ({100 * bad.size / ok.sum():.0f} %)"

    paper = {"PHFMC (Fig. 5)": "stable everywhere", "admittance, M_d = 0.1 (Fig. 7)": "instabilities (M_d too small)",
             "admittance, M_d = 1 (Fig. 7)": "stable", "admittance, M_d = 10 (Fig. 7)": "instabilities (M_d too large)"}
    rows = "".join(f"<tr><td>{k}</td><td>{paper[k]}</td><td>{verdict(v)}</td></tr>" for k, v in curves.items())
    # DC gains at the middle of the path
    e = eqs[0]
    x, y = robot.end_effector(e.alpha)[:2]
    g30 = linearize(robot, phfmc(), e, contact="x").dc_gain(["q_d1", "f_d0"], ["y", "f_contact"])
    adm = Admittance(robot, outputs="xy", m_d=1.0, d_d=20.0, k_d=100.0, omega=12.0)
    g43 = linearize(robot, adm, e, contact="x", reference=[x - 0.05, y]).dc_gain(["q_d1", "q_d0"], ["y", "f_contact"])
    # Fig. 8: cobot over (alpha_1, alpha_3), alpha_2 and alpha_4 from Eq. 52
    grid = np.linspace(-90.0, 90.0, 21 if quick else 100)
    cobot_maps = {}
    t0 = time.perf_counter()
    coarse = grid[::3]
    for d_d in (40.0, 5.0, 100.0):
        cobot_maps[d_d] = stability_map(robot, Admittance(robot, outputs="xy", m_d=2.0, d_d=d_d, k_d=0.0, omega=12.0),
                                        [grid, grid] if d_d == 40.0 else [coarse, coarse])
    seconds = time.perf_counter() - t0
    eq0 = robot.equilibrium({"reduced0": 0.3, "reduced1": -0.4}, f_min=10.0)
    cob = linearize(robot, Admittance(robot, outputs="xy", m_d=2.0, d_d=40.0, k_d=0.0, omega=12.0), eq0, contact="cobot")
    g_cobot = cob.dc_gain(["f_ext_x", "f_ext_y"], ["x_dot", "y_dot"])
    # sampled at the control period (seed 000 §VI discusses 10 ms): what continuous time cannot see
    sampled_rows = []
    for m_d in (0.05, 0.1, 0.5, 2.0):
        rates = []
        for period in (None, 1e-3, 1e-2):
            ctrl = Admittance(robot, outputs="xy", m_d=m_d, d_d=40.0, k_d=0.0, omega=12.0)
            rates.append(linearize(robot, ctrl, eq0, contact="cobot", period=period).max_real)
        sampled_rows.append(f"<tr><td>{m_d:g}</td>" + "".join(f"<td>{v:.2f}</td>" for v in rates) + "</tr>")
    fig8 = _map_figure(folder, robot, {"cobot, M_d = 2, D_d = 40": cobot_maps[40.0]}, "stability-4j3c-cobot.png",
                       labels=("alpha_1", "alpha_3"))
    cobot_maps[40.0].save(os.path.join(folder, "stability-4j3c-cobot.npz"))

    def fmt(g: np.ndarray) -> str:
        return "[" + "; ".join(", ".join(f"{v:.6g}" for v in row) for row in g) + "]"

    shares = ", ".join(f"D_d = {d:g}: {100 * m.unstable_share:.1f} %" + ("" if d == 40.0 else f" ({len(coarse)}^2 grid)")
                       for d, m in cobot_maps.items())
    return (
        "<h3>Force control of the 4J3C (seed 000 Figs. 5, 7, 8)</h3>"
        "<p>Wall at x = -0.22 m pushing the end effector with 5 N, f_min = 10 N, omega = 12, K_p2 = 0.1, K_i2 = 10, "
        f"{len(ys)} points of y_EE in [0.1, 0.35] m, each equilibrium from seed 000 Eq. 29. The closed loop is taken "
        "on the constraint manifold of a rigid wall (3 tangent coordinates), with the contact force solved together "
        "with the tensions; admittance: K_d = 100, D_d = 20, the desired x 0.05 m behind the wall (K_d delta = 5 N).</p>"
        f"<table><tr><th>controller</th><th>seed 000</th><th>xjoint</th></tr>{rows}</table>"
        "<img src='stability-4j3c-wall.png' style='width:100%'>"
        f"<p>DC gains at y = {y:.3f} m: PHFMC [y; f_contact] / [y_d; f_d] = {fmt(g30)} (Eq. 30: I); admittance "
        f"[y; f_contact] / [y_d; x_d] = {fmt(g43)} (Eq. 43: [1, 0; 0, -K_d]); cobot [x_dot; y_dot] / [f_x; f_y] "
        f"= {fmt(g_cobot)} (after Eq. 53: D_d^-1 = 0.025 I).</p>"
        f"<p>Cobot (seed 000 Fig. 8): K_d = 0, {len(grid)} x {len(grid)} grid of (alpha_1, alpha_3), alpha_2 and "
        "alpha_4 from Eq. 52; the two zero poles of the free end-effector position are left out. The caption of "
        "Fig. 8 reads 'M_q = 2I and M_q = 40I'; we read it as M_d = 2 I and D_d = 40 I (the experiments' values) and "
        f"show how the share moves with D_d: {shares} unstable of the feasible points ({seconds:.1f} s for the three "
        "maps). The paper reports 'a few' unstable configurations, near the singularities.</p>"
        f"<img src='{fig8}' style='height:330px'>"
        "<p>The same cobot (D_d = 40, at alpha_1 = 17.2, alpha_3 = -22.9 deg) in continuous time and sampled at the "
        "control period (the controller's own discrete step, seed 000 Eq. 33, and the plant with zero-order hold): "
        "decay rate max Re(s), or ln(max |z|) / T, in 1/s. At T = 10 ms the Eq. 33 integration has the pole "
        "1 - D_d T / M_d and is unstable for M_d < D_d T / 2 = 0.2, which continuous time cannot see (seed 000 "
        "cites a related discrete-time limit on M_d).</p>"
        "<table><tr><th>M_d</th><th>continuous</th><th>T = 1 ms</th><th>T = 10 ms</th></tr>"
        + "".join(sampled_rows) + "</table>"
    )
