"""Stability section of the report: the 2J2C with q = x under CTC and PCTC (seed 001 §3.3.1,
§4.3.1, Figs. 6-7 and 12-13), the stability maps of seed 001 (Figs. 9, 10, 14, 15, 18, 19)
and the force control of the 4J3C (seed 000 Figs. 5, 7, 8 and its DC-gain identities).
The studies are computed by :mod:`xjoint.papers` and drawn by :mod:`xjoint.plots` (the maps,
the robot's poses) and :mod:`xjoint.report.figures` (the papers' sweeps); this module saves the
figures, writes their data files and assembles the HTML."""

from __future__ import annotations

import os
import re
from typing import Any

import numpy as np

from ..papers import det_jc_at_equilibria, seed000, seed001, unstable_near_singularity
from ..papers.seed001 import PAPER_2J2C_DEG, unstable_interval
from ..plots import MapStar, configurations_figure, map_figure, map_sections_figure
from ..robot import Robot
from ..stability import StabilityMap
from ._output import save_figure, save_map, write_arrays
from .document import Findings, fact, grid, own, printed
from .figures import friction_map_figure, sweep_2j2c_figure, wall_paths_figure


def stability_section(folder: str, map_points: int = 181, quick: bool = False, findings: Findings | None = None) -> str:
    """Writes the stability figures and data into ``folder`` and returns the HTML section
    (``quick``: coarse grids); its rows of the summary go to ``findings``."""
    findings = Findings() if findings is None else findings
    step = 0.5 if quick else 0.1
    s = seed001.sweep_2j2c(step_deg=step)
    a = s["alpha_deg"]

    def zeros(v: np.ndarray) -> str:
        idx = np.nonzero(np.diff(np.sign(v)))[0]
        return ", ".join(f"{a[i]:.1f}" for i in idx) or "none"

    zeros_of = zeros
    rows = []
    for name, fig in (("CTC", "Figs. 6-7"), ("PCTC", "Figs. 12-13")):
        lo, hi = PAPER_2J2C_DEG[name]
        ours = unstable_interval(a, s[name])
        rows.append(f"<tr><td>{name}</td><td>[{lo}, {hi}]</td><td>"
                    + (f"[{ours[0]:.1f}, {ours[1]:.1f}]" if ours else "none") + "</td></tr>")
        width = f"width {ours[1] - ours[0]:.1f} deg against {hi - lo:.1f}; " if ours else ""
        why = ("where B_q changes sign (ours at " + zeros(s["B_q"]) + " deg), which depends on the bars' inertia: ours "
               "are uniform slender rods (assumed; the paper gives their masses only)") if name == "CTC" else (
               f"the paper's own interval ({hi - lo:.1f} deg, {100 * (hi - lo) / 90:.1f} % of 0-90 deg) disagrees with "
               "the 5.1 % it prints; omega and f_v are ours (the analysis does not state them); the bars' inertia is "
               "assumed")
        findings.add("seed 001", fig, f"2J2C, q = x: unstable interval of alpha_l under {name} [deg]", (lo, hi),
                     ours, printed(1, "printed to 0.1 deg") + grid(step, f"our sweep's step {step:g} deg"),
                     anchor="stability", unit="deg", digits=1, explained=why,
                     note=f"{width}omega = 10, f_v = 0.1")
    save_figure(sweep_2j2c_figure(s, PAPER_2J2C_DEG), os.path.join(folder, "stability-2j2c.png"), dpi=120, svg=True)
    np.savetxt(os.path.join(folder, "stability-2j2c.csv"), np.column_stack([s[k] for k in s]), delimiter=",",
               header=",".join(s), comments="", fmt="%.9g")

    fv = seed001.pctc_over_friction(step_deg=3.0 if quick else 0.5, n_friction=7 if quick else 41)
    unstable = (fv["max_real"] > -1e-9).astype(float)
    save_figure(friction_map_figure(fv, PAPER_2J2C_DEG["PCTC"]), os.path.join(folder, "stability-2j2c-friction.png"),
                dpi=120, svg=True)
    arrays: dict[str, Any] = dict(fv)
    write_arrays(os.path.join(folder, "stability-2j2c-friction.npz"), arrays)
    share = unstable.mean(axis=1)
    threshold = next((f for f, u in zip(fv["f_v"], share) if u <= share[-1] + 1e-12), float("nan"))
    findings.add("seed 001", "Fig. 12", "2J2C PCTC over (alpha, f_v): a minimal viscous friction is needed",
                 True, bool(share[0] > 2 * share[-1]), fact("ours: the unstable share at the lowest f_v more than twice "
                                                          "the one at the highest"), anchor="stability",
                 paper_text="unstable without friction, stable but for a band with it",
                 ours_text=f"{100 * share[0]:.0f} % unstable at f_v = {fv['f_v'][0]:.0e}, {100 * share[-1]:.1f} % from "
                 f"f_v = {threshold:.3g}", note="the threshold is not printed in the paper")
    pctc_fine = unstable_interval(a, s["PCTC"])
    fine_share = 100 * float(np.mean(s["PCTC"] > -1e-9))
    fv_step = float(fv["alpha_deg"][1] - fv["alpha_deg"][0])
    friction_text = (
        f"<p>PCTC over (alpha, f_v) (seed 001 Fig. 12), on a {fv_step:g}-deg grid of alpha and {len(fv['f_v'])} values of "
        f"f_v from {fv['f_v'][0]:.0e} to {fv['f_v'][-1]:g}: the unstable share of alpha in (0, 90) deg is "
        f"{100 * share[0]:.0f} % at f_v = {fv['f_v'][0]:.0e} and falls to {100 * share[-1]:.1f} % (the interval "
        f"near 72-76 deg) from f_v = {threshold:.3g} N m s/rad on: a minimal viscous friction is needed, as the paper "
        f"says. The same share on the {step:g}-deg sweep above (f_v = 0.1) is {fine_share:.1f} %"
        + (f" ([{pctc_fine[0]:.1f}, {pctc_fine[1]:.1f}] deg)" if pctc_fine else "")
        + f": the two differ by the grid ({fv_step:g} against {step:g} deg: one grid point of this map is "
        f"{100 * fv_step / 90:.2f} % of the axis) and by f_v. The paper prints 5.1 %.</p>"
        "<img src='stability-2j2c-friction.png' alt='2J2C under PCTC: the largest real part of the closed-loop "
        "poles over alpha_l and the joint viscous friction f_v (seed 001 Fig. 12)'>"
    )
    # the presets of seed 001 §3 have no motor inertia (decided); how the band moves with Table I's motors
    table_i = Robot.preset("3j3c-prototype").parameters().motor_inertia
    with_motor = seed001.pctc_interval_2j2c(Robot.preset("2j2c").replace(motor_inertia=table_i), step_deg=0.5 if quick else 0.1)
    lo, hi = PAPER_2J2C_DEG["PCTC"]
    motor_text = (
        "<p>Sensitivity to the motor inertia: seed 001 writes the dynamics of its theoretical robots with the robot's "
        f"inertia only, so the preset has none; with the prototype's motors of Table I ({table_i:g} kg m^2, reflected as "
        "I_a Z Z^T / r_d^2, seed 003 Eq. 24) the PCTC interval is "
        + (f"[{with_motor[0]:.1f}, {with_motor[1]:.1f}]" if with_motor else "empty")
        + f" deg. The paper's own figures disagree by a little: [{lo}, {hi}] deg is {hi - lo:.1f} deg wide, "
        f"{100 * (hi - lo) / 90:.1f} % of its 0-90 deg axis, where it prints 5.1 % (4.6 deg, e.g. [71.6, 76.2] or "
        "[72.5, 77.1]); its CTC interval gives the 30.7 % it prints.</p>"
    )
    ctc_v = s["CTC"]
    ctc_interval = unstable_interval(a, ctc_v)
    ctc_off = (f"The CTC curve leaves the figure's +-12 1/s axis on {100 * np.mean(ctc_v > 12):.0f} % of the sweep, up to "
               f"{np.nanmax(ctc_v):.2g} 1/s (drawn at the edge): a real pole that enters the right half-plane through "
               f"infinity where B_q changes sign (B_q = 0 at {zeros_of(s['B_q'])} deg, the CTC unstable from "
               f"{ctc_interval[0]:.1f} deg): B_q (Eq. 27), the cables' instantaneous effect on the acceleration of "
               "x, goes through zero there, and with it (our reading) the loop's high-frequency gain (seed 001's zone "
               "1 -> 2 boundary, Fig. 7)." if ctc_interval else "")
    others = seed001.worst_pole_other_outputs(step_deg=5.0 if quick else 1.0)
    others_rows = "".join(f"<tr><td>{k}</td><td>{v:.3f}</td></tr>" for k, v in others.items())


    return (
        "<section id='stability'><h2>Stability</h2>"
        "<p>Closed loop of the 2J2C (degenerate, no gravity, r = 0) with q = x, omega = 10 (the gains of seed 001 "
        "Fig. 8; the analysis figures do not state them), f_v = 0.1, f_min = 10 N, linearised from the controllers' "
        "own code. Unstable intervals of alpha_l [deg]:</p>"
        f"<table><tr><th>law</th><th>seed 001</th><th>xjoint</th></tr>{''.join(rows)}</table>"
        f"<p>Sign changes: B_q at {zeros(s['B_q'])} deg, K_q at {zeros(s['K_q'])} deg, B_q' at "
        f"{zeros(s['B_q_prime'])} deg. The PCTC interval barely moves with f_v in [0.02, 100] or omega in "
        "[5, 20]. " + ctc_off + "</p>"
        "<p>q = y and q = gamma: largest real part of the poles over alpha_l in [-89, 89] deg (seed 001: stable "
        f"everywhere):</p><table>{others_rows}</table>"
        "<img src='stability-2j2c.png' alt='2J2C with q = x: the largest real part of the closed-loop poles of CTC and "
        "PCTC against alpha_l (seed 001 Figs. 6-7 and 12-13), with the paper&#x27;s unstable intervals'>"
        + motor_text + friction_text +
        "<p>Data: <a href='stability-2j2c.csv'>stability-2j2c.csv</a>.</p>"
        + maps_section(folder, points=map_points, points_6j4c=15 if quick else 121, quick=quick, findings=findings)
        + seed000_section(folder, quick=quick, findings=findings)
        + "</section>"
    )




def _at_equilibria(robot: Robot, maps: dict[str, StabilityMap], outputs: str = "xy") -> dict[str, np.ndarray]:
    """det(J_c) at each map point's equilibrium, by map: the singularity curve the figures draw."""
    return {law: det_jc_at_equilibria(robot, m, outputs) for law, m in maps.items()}


def _star(label: str, angles_deg: Any, colour: str) -> MapStar:
    """A point marked on a map: its label, its two reduced angles [deg] and its colour."""
    first, second = angles_deg
    return (label, float(first), float(second), colour)


def maps_section(folder: str, points: int = 181, points_6j4c: int = 121, quick: bool = False,
                 findings: Findings | None = None) -> str:
    """Seed 001 Figs. 9/14 (3J3C degenerate), 18/19 (3J3C prototype) and 10/15 (6J4C sections)."""
    findings = Findings() if findings is None else findings
    html_parts = []
    shares: dict[str, dict[str, float]] = {}
    for name, figs, label in (("3j3c-degenerate", "Figs. 9 and 14", "degenerate: no gravity, r = 0"),
                              ("3j3c-prototype", "Figs. 18 and 19", "prototype: gravity, Table I springs and pulleys"),
                              (seed001.CALIBRATED_PRESET, "Figs. 18 and 19", "prototype, calibrated: the base lean and "
                               "the springs' free length fitted to the paper's rest pose (statics section)")):
        prototype = name.startswith("3j3c-prototype")
        who = "3J3C prototype" + (", calibrated" if name == seed001.CALIBRATED_PRESET else "")
        robot = Robot.preset(name)
        maps, seconds = seed001.maps_3j3c(name, points)
        shares[name] = {law: m.unstable_share for law, m in maps.items()}
        stars: list[MapStar] | None = None
        if prototype:
            conf = seed001.prototype_configurations(preset=name)
            stars = [_star(k, c["reduced_deg"], "red") for k, c in conf["configurations"].items() if k != "5"]
            stars.append(_star("rest", conf["rest_reduced_deg"], "black"))
            stars.append(_star("rest, seed 001", seed001.REST_3J3C_PAPER_DEG[[0, 2]], "white"))
            stars.append(_star("CTC onset, seed 001", seed001.PROTOTYPE_CTC_UNSTABLE_DEG, "limegreen"))
        fig = f"stability-{name}.png"
        save_figure(map_figure(robot, maps, singular=_at_equilibria(robot, maps), stars=stars), os.path.join(folder, fig),
                    dpi=110, svg=True)
        for law, m in maps.items():
            save_map(m, os.path.join(folder, f"stability-{name}-{law.lower()}.npz"))
        counts = maps["PCTC"].status_counts()
        total = sum(counts.values())
        why = ", ".join(f"{c} points ({100 * c / total:.1f} %) {name}" for name, c in counts.items() if name != "ok" and c)
        if counts["no equilibrium"]:
            why += " (no taut equilibrium within the joint limits)"
        stated = ""
        if prototype:
            b = seed001.prototype_ctc_boundary(maps["CTC"])
            (a1, a3), (n1, n3) = seed001.PROTOTYPE_CTC_UNSTABLE_DEG, b["nearest_unstable_deg"]
            stated = (f" Seed 001 §5.2 reports the CTC becoming unstable at (alpha_1, alpha_3) = ({a1}, {a3}) deg on "
                      "the way from configuration 1 to 3, and notes that this point is 'not yet within the unstable "
                      "zone' of its map (it blames dynamic effects and friction, and alpha_2 = 19.4 deg measured "
                      f"against 26.7 deg from the statics); our CTC map gives {b['max_real']:.2f} 1/s there ("
                      + ("stable, as the paper's" if b["max_real"] < -1e-9 else "unstable, unlike the paper's")
                      + f"), its nearest unstable point being ({n1:.0f}, {n3:.0f}) deg. "
                      + ("Our preset's statics differ from the paper's rest pose (see the statics section)."
                         if name == "3j3c-prototype" else "This robot's rest pose is the paper's (the fit).")
                      + f" At the rest pose (black star) det(J_c) = {conf['rest_det_jc']:+.2e} m^2 (on the "
                      "singularity curve: " + ("yes" if conf["rest_on_singularity"] else "no") + ").")
        if prototype:
            def at(m: Any, deg: tuple[float, float]) -> str:
                i = int(np.argmin(np.abs(np.degrees(m.axes[0]) - deg[0])))
                j = int(np.argmin(np.abs(np.degrees(m.axes[1]) - deg[1])))
                v = m.stable[i, j]
                return "no result" if not np.isfinite(v) else ("stable" if v > 0.5 else "unstable")

            looked = {k: (at(maps["CTC"], c["reduced_deg"]), at(maps["PCTC"], c["reduced_deg"]))
                      for k, c in conf["configurations"].items() if k != "5"}
            ours_stars = "; ".join(f"{k}: CTC {c}, PCTC {p}" for k, (c, p) in looked.items())
            meets = all(p == "stable" for _, p in looked.values()) and looked["1"][0] == looked["2"][0] == "stable" \
                and looked["3"][0] == looked["4"][0] == "unstable"
            chosen_here = name == "3j3c-prototype"
            findings.add("seed 001", "Figs. 17-19", f"{who}: the numbered configurations (stars) on the maps",
                         True, meets, own(0.0, "Fig. 17 gives no numbers: our configurations were chosen on this map "
                                          "to meet the stated facts (scenario file)") if chosen_here else
                         fact("the scenario's end-effector points, chosen on the stated preset's map, on this robot"),
                         anchor=f"maps-{name}",
                         paper_text="1, 2 stable under both laws; 3, 4 unstable under CTC; all stable under PCTC",
                         ours_text=ours_stars, note="agreement by construction, not a result" if chosen_here else
                         "the same end-effector points as on the stated preset; configuration 1 from the same reduced "
                         "angles (35, -30) deg",
                         explained=None if meets or chosen_here else "configurations 1-4 were chosen on the stated "
                         "preset's map (Fig. 17 gives no numbers)")
            findings.add("seed 001", "§5.2", f"{who}: the point ({a1}, {a3}) deg where the CTC became unstable on "
                         "the way 1 -> 3 lies in the stable zone of the CTC map", True, bool(b["max_real"] < -1e-9),
                         fact(), anchor=f"maps-{name}",
                         paper_text="yes: 'not yet within the unstable zone on the graph' (dynamic effects and friction)",
                         ours_text=f"yes: {b['max_real']:.2f} 1/s there; nearest unstable point ({n1:.0f}, {n3:.0f}) deg, "
                         f"{np.hypot(n1 - a1, n3 - a3):.0f} deg away" if b["max_real"] < -1e-9 else
                         f"no: {b['max_real']:.2f} 1/s there",
                         explained=None if b["max_real"] < -1e-9 else "the paper blames dynamic effects and friction "
                         "for its own CTC going unstable here, and measures alpha_2 = 19.4 deg where its statics give "
                         "26.7 deg",
                         note="our map of our preset, whose statics differ from the paper's (its rest pose, §5.1)"
                         if name == "3j3c-prototype" else "our map of the calibrated preset, whose rest pose is the "
                         "paper's")
        coarse_points = (points + 1) // 2
        coarse_maps, _ = seed001.maps_3j3c(name, coarse_points)  # the grid's effect on the shares
        for law in ("CTC", "PCTC"):
            printed_share = seed001.PAPER_SHARES["3J3C"][law] if name == "3j3c-degenerate" else None
            grid_change = 100 * abs(shares[name][law] - coarse_maps[law].unstable_share)
            findings.add("seed 001", figs, f"{name}: unstable share of the feasible map under {law} [%]",
                         printed_share, 100 * shares[name][law],
                         printed(1, "printed to 0.1 %") + grid(grid_change, f"the share's change from the "
                                                               f"{coarse_points}^2 to the {points}^2 grid"),
                         anchor=f"maps-{name}", unit="%", digits=1,
                         paper_text="" if printed_share is not None else "not printed (the maps only)",
                         explained=("omega and f_v are ours (10 and 0.1: the paper states neither for the CTC's "
                                    "maps)" if law == "CTC" else "omega is ours (10: not stated; f_v = 0.1 as stated)")
                         + "; the bars' inertia is assumed (uniform slender rods); the section shows how the shares move "
                         "with omega and f_v",
                         note=f"{points} x {points} grid, omega = 10, f_v = 0.1")
        html_parts.append(
            f"<h4 id='maps-{name}'>3J3C {label} (seed 001 {figs})</h4>"
            f"<p>{points} x {points} grid of (alpha_I, alpha_II) in [-90, 90] "
            f"deg, both maps (CTC and PCTC) computed in {seconds:.2f} s together, including the equilibria (alpha_2 from "
            f"seed 001 Eq. 39 for the prototype), timed once from Python on the report's shared 2-core host (the "
            "README's table times PCTC alone, best of several runs). "
            f"Not a stability result under PCTC (white): {why or 'none'}. "
            f"Unstable: CTC {100 * shares[name]['CTC']:.1f} %, PCTC {100 * shares[name]['PCTC']:.1f} % of the "
            f"feasible points. Data: <a href='stability-{name}-ctc.npz'>CTC</a>, "
            f"<a href='stability-{name}-pctc.npz'>PCTC</a> (NPZ, float32).{stated}</p><img src='{fig}' alt='3J3C {label}: where "
            f"CTC and PCTC are stable over the reduced angles and in the task space (seed 001 {figs}); red: det(J_c) = 0 "
            "at the equilibria"
            + ("; stars: the configurations 1-4 of Fig. 17 (ours, red), our rest pose (black), the paper&#x27;s rest "
               "pose (white) and the point where its CTC became unstable on the way 1 -> 3 (green)" if stars else "")
            + "'>")
    # the gains of the maps are not stated in seed 001: how the shares move with omega and f_v
    n_coarse = 31 if quick else 61
    sens = seed001.gain_sensitivity_3j3c(n_coarse)
    sens_rows = [f"<tr><td>{setting}</td><td>{100 * ctc:.1f} %</td><td>{100 * pctc:.1f} %</td></tr>"
                 for setting, ctc, pctc in sens]
    base = next(r for r in sens if r[0] == "omega = 10, f_v = 0.1")
    sens_note = (f"<p>The row omega = 10, f_v = 0.1 is the setting of the map above: on this {n_coarse}^2 grid it gives "
                 f"CTC {100 * base[1]:.1f} %, PCTC {100 * base[2]:.1f} %, on the map's {points}^2 grid "
                 f"{100 * shares['3j3c-degenerate']['CTC']:.1f} % and {100 * shares['3j3c-degenerate']['PCTC']:.1f} %"
                 + (": the difference is the grid alone (the boundary cells weigh more on a coarse grid).</p>"
                    if n_coarse != points else " (the same grid here).</p>"))
    # 6J4C degenerate: sections of alpha_I (seed 001 Figs. 10 and 15) and the share over the 3-D grid
    sections = seed001.SECTIONS_6J4C_DEG
    axis6 = np.linspace(-90.0, 90.0, points_6j4c)
    maps6, seconds6 = seed001.maps_6j4c([np.array(sections), axis6, axis6])
    cube = np.linspace(-90.0, 90.0, 13 if quick else 37)
    cube_maps, _ = seed001.maps_6j4c([cube, cube, cube])
    coarse_cube = np.linspace(-90.0, 90.0, (len(cube) + 1) // 2)
    coarse_cube_maps, _ = seed001.maps_6j4c([coarse_cube, coarse_cube, coarse_cube])  # the grid's effect on the shares
    save_figure(map_sections_figure(maps6, singular=_at_equilibria(Robot.preset("6j4c-degenerate"), maps6, "xyg")),
                os.path.join(folder, "stability-6j4c-sections.png"), dpi=100, svg=True)
    for law, m in maps6.items():
        save_map(m, os.path.join(folder, f"stability-6j4c-sections-{law.lower()}.npz"))
    for law in ("CTC", "PCTC"):
        findings.add("seed 001", "Figs. 10 and 15", f"6J4C degenerate: unstable share of the joint space under {law} [%]",
                     seed001.PAPER_SHARES["6J4C"][law], 100 * cube_maps[law].unstable_share,
                     printed(1, "'approximately', printed to 0.1 %") + grid(
                         100 * abs(cube_maps[law].unstable_share - coarse_cube_maps[law].unstable_share),
                         f"the share's change from the {len(coarse_cube)}^3 to the {len(cube)}^3 grid"),
                     anchor="6j4c-sections", unit="%", digits=1,
                     explained="omega = 10 and f_v = 0.1 are ours (not stated for these maps); the bars' inertia is "
                     "assumed", note=f"{len(cube)}^3 grid of (alpha_I, alpha_II, alpha_III), omega = 10")
    paper_shares = seed001.PAPER_SHARES
    rows = "".join(
        f"<tr><td>{law}</td><td>{paper_shares['3J3C'][law]:.1f} %</td><td>{100 * shares['3j3c-degenerate'][law]:.1f} %</td>"
        f"<td>not printed</td><td>{100 * shares['3j3c-prototype'][law]:.1f} %</td>"
        f"<td>{100 * shares[seed001.CALIBRATED_PRESET][law]:.1f} %</td><td>{paper_shares['6J4C'][law]:.1f} %</td>"
        f"<td>{100 * cube_maps[law].unstable_share:.1f} %</td></tr>" for law in ("CTC", "PCTC"))
    return (
        "<h3>Stability maps (seed 001 Figs. 9, 14, 18, 19, 10, 15)</h3>"
        "<p>q = [x, y] for the 3J3C, q = [x, y, gamma] for the 6J4C; omega = 10 (the gains of these maps are not "
        "stated in seed 001; the gains of its Fig. 8), f_v = 0.1, f_min = 10 N. Red: the singularity curve "
        "det(J_c) = 0, J_c = J_q(alpha) T, at each point's equilibrium alpha (for the prototype alpha_2 comes from "
        "the statics, so the curve is not the one of alpha = T alpha_R; <code>xjoint.papers.det_jc_at_equilibria</code>"
        "); yellow: stable, dark blue: unstable, white: no result. "
        "The maps run in the Rust core, in parallel, with the closed-form linearisation "
        "(checked against the differenced controller code in the tests). Unstable share of the feasible "
        "points, the paper's (§4.3.2-4.3.3; the prototype's maps, Figs. 18-19, have no printed share) beside ours:</p>"
        "<table><tr><th>law</th><th>seed 001, 3J3C</th><th>xjoint, 3J3C degenerate</th><th>seed 001, prototype</th>"
        "<th>xjoint, 3J3C prototype</th><th>xjoint, 3J3C prototype calibrated"
        f"</th><th>seed 001, 6J4C</th><th>xjoint, 6J4C ({len(cube)}^3 grid)</th></tr>{rows}</table>"
        + "".join(html_parts)
        + "<h4>Sensitivity to the unstated gains (3J3C degenerate, "
        f"{n_coarse}^2 grid)</h4><table><tr><th>setting</th><th>CTC unstable</th><th>PCTC unstable</th></tr>"
        + "".join(sens_rows) + "</table>" + sens_note +
        "<h4 id='6j4c-sections'>6J4C degenerate, sections of alpha_I (seed 001 Figs. 10 and 15)</h4>"
        f"<p>{points_6j4c} x {points_6j4c} "
        f"grid of (alpha_II, alpha_III) at alpha_I in {sections} deg ({seconds6:.1f} s for both laws; the paper's "
        "section values are not legible in our copy, these are ours).</p>"
        "<img src='stability-6j4c-sections.png' alt='6J4C degenerate: the largest real part of the closed-loop poles of "
        "CTC and PCTC over (alpha_II, alpha_III) at fixed alpha_I (seed 001 Figs. 10 and 15)'>"
    )


def _column(label: str) -> str:
    """A CSV column name of a curve's label: no commas or spaces ("admittance, M_d = 0.1 (Fig. 7)" ->
    "max_real_admittance_M_d=0.1")."""
    return "max_real_" + "_".join(re.sub(r"\(.*?\)", "", label).replace(",", " ").split()).replace("_=_", "=")


def _matrix(m: np.ndarray) -> str:
    return "[" + "; ".join(", ".join(f"{v:.4g}" for v in row) for row in np.asarray(m)) + "]"


def seed000_section(folder: str, quick: bool = False, findings: Findings | None = None) -> str:
    """Seed 000 Figs. 5, 7 and 8 and its DC-gain identities (Eqs. 30, 43, after Eq. 53)."""
    findings = Findings() if findings is None else findings
    robot = Robot.preset("4j3c-force")
    wall = seed000.wall_paths(26 if quick else 500)
    ys, curves = wall["y"], wall["curves"]
    save_figure(wall_paths_figure(ys, curves, seed000.WALL_X), os.path.join(folder, "stability-4j3c-wall.png"), dpi=110, svg=True)
    np.savetxt(os.path.join(folder, "stability-4j3c-wall.csv"), np.column_stack([ys] + list(curves.values())),
               delimiter=",", header="y," + ",".join(_column(k) for k in curves), comments="", fmt="%.9g")
    rows = "".join(f"<tr><td>{k}</td><td>{seed000.PAPER_WALL[k]}</td><td>{seed000.wall_verdict(ys, v)}</td></tr>"
                   for k, v in curves.items())

    def pole(z: complex) -> str:
        return f"{z.real:.3g} 1/s (real)" if abs(z.imag) < 1e-9 else f"{z.real:.3g} +- {abs(z.imag):.3g}j 1/s"

    nature = []
    jump: tuple[float, float] | None = None
    top_value = float(max(np.nanmax(v) for v in curves.values()))
    for label, info in seed000.wall_unstable_poles(ys, curves).items():
        for iv in info["intervals"]:
            txt = (f"{label.split(' (')[0]}, y in [{iv['y'][0]:.3f}, {iv['y'][1]:.3f}] m: the leading pole is "
                   f"{pole(iv['worst'])} at y = {iv['y_worst']:.3f} m")
            fb = iv["fastest_before"]
            if fb is not None and abs(fb.imag) < 1e-9 and fb.real < -1e3:
                if jump is None and abs(iv["at_start"].imag) < 1e-9:
                    jump = (fb.real, iv["at_start"].real)
                txt += (f"; at the stable point just before, the fastest pole is {fb.real:.3g} 1/s: the pole enters "
                        "the right half-plane through infinity, not through zero")
            nature.append(txt)
    stable_values = np.concatenate([v[np.isfinite(v) & (v < -1e-9)] for v in curves.values()])
    wall_text = (
        "<p>Reading the figure: the axis is linear over +-15 1/s (the stable side is decided by the slow poles, "
        f"{stable_values.max():.1f} to {stable_values.min():.1f} 1/s where stable); values beyond it are drawn"
        " at its edge and their largest printed. Those values are not "
        "oscillations: "
        + "; ".join(nature)
        + (f". A real pole that jumps from {jump[0]:.2g} to {jump[1]:+.2g} 1/s between two neighbouring equilibria is a "
        "sign change of the leading coefficient of the characteristic polynomial (our reading: the closed loop's "
        "apparent inertia along the wall goes through zero); near that point its magnitude is arbitrary, "
        "which is where the grid's "
        f"values up to {top_value:.2g} 1/s come from. Seed 000 plots the sign only, so the magnitudes are not "
        "compared.</p>" if jump else ". Seed 000 plots the sign only, so the magnitudes are not compared.</p>"))
    for k, v in curves.items():
        ours = seed000.wall_verdict(ys, v)
        findings.add("seed 000", k.split("(")[-1].rstrip(")"), f"4J3C along the wall: {k.split(' (')[0]}: stable "
                     "everywhere?", seed000.PAPER_WALL[k].startswith("stable"), ours == "stable everywhere", fact(),
                     anchor="force-control-4j3c", paper_text=seed000.PAPER_WALL[k], ours_text=ours,
                     note=f"{len(ys)} equilibria on the wall, rigid-wall constraint manifold")
    # Fig. 4: the robot against the wall at both ends of the path
    ends = seed000.wall_end_poses()
    end_fig = "stability-4j3c-wall-ends.png"
    save_figure(configurations_figure(
        ends["robot"], {f"y_EE = {y:g} m": p["alpha"] for y, p in ends["poses"].items()},
        title="4J3C pressing the wall with 5 N at both ends of the path (seed 000 Fig. 4)", wall_x=seed000.WALL_X,
        prefix=""), os.path.join(folder, end_fig), dpi=110, svg=True)
    end_text = "; ".join(f"y_EE = {y:g} m: alpha = [{', '.join(f'{v:.1f}' for v in np.degrees(p['alpha']))}] deg, "
                         f"tensions [{', '.join(f'{v:.1f}' for v in p['tensions'])}] N" for y, p in ends["poses"].items())
    top = max(float(p["tensions"].max()) for p in ends["poses"].values())
    findings.add("seed 000", "Fig. 4", "4J3C in contact with the wall at y_EE = 0.1 and 0.35 m", None, None, fact(),
                 anchor="force-control-4j3c", paper_text="not printed (two poses drawn)",
                 ours_text=f"both equilibria exist (Eq. 29, f_min = 10 N); largest tension {top:.1f} N",
                 note="the paper draws the poses and gives no angles: ours are drawn beside them")
    # §VI: the computation time of a control step
    timings = seed000.step_timings()
    paper_us = seed000.PAPER_STEP_US
    findings.add("seed 000", "§VI", "computation time of a control step: PHFMC, admittance, the dynamic terms [us]: "
                 "a low cost against the 1 ms period", True,
                 bool(timings["PHFMC"] <= paper_us["PHFMC"] and timings["admittance"] <= paper_us["admittance"]),
                 fact("ours no slower than the paper's 40 and 60 us; different language and machine, so only the "
                      "order compares"), anchor="force-control-4j3c",
                 paper_text=", ".join(f"{paper_us[k]:g}" for k in paper_us) + " us (MATLAB, Core Ultra 7 165H)",
                 ours_text=", ".join(f"{timings[k]:.1f}" for k in paper_us) + " us (from Python, this host)",
                 note="the README gives the Rust step alone")
    timing_text = (
        "<p>Computation time (seed 000 §VI: 'the PHFMC is computed in approximately 40 us and the admittance control "
        "in 60 us, including about 30 us required for the computation of the dynamic terms', MATLAB on a Core Ultra 7 "
        f"165H): here, called from Python at the middle of the wall, median of 3000 calls, one step of PHFMC takes "
        f"{timings['PHFMC']:.1f} us, of the admittance {timings['admittance']:.1f} us (the dynamic terms inside the "
        f"step), and <code>Robot.evaluate</code>, which returns M, d, Z, J and J_dot alpha_dot to Python, "
        f"{timings['dynamic terms']:.1f} us (most of it building the NumPy arrays). The README's performance table "
        "gives the Rust step alone.</p>")
    # DC gains at the middle of the path
    gains = seed000.dc_gains(wall["middle"])
    y, g30, g43 = gains["y"], gains["phfmc"], gains["admittance"]
    # Fig. 8: cobot over (alpha_1, alpha_3), alpha_2 and alpha_4 from Eq. 52
    cob = seed000.cobot_maps(21 if quick else 100)
    grid, coarse, cobot_maps, seconds = cob["grid"], cob["coarse"], cob["maps"], cob["seconds"]
    eq0 = seed000.cobot_equilibrium()
    g_cobot = seed000.cobot_dc_gain(eq0)
    # sampled at the control period (seed 000 §VI discusses 10 ms): what continuous time cannot see
    sampled_rows = [f"<tr><td>{m_d:g}</td>" + "".join(f"<td>{v:.2f}</td>" for v in rates) + "</tr>"
                    for m_d, rates in seed000.sampled_cobot(eq0)]
    fig8 = "stability-4j3c-cobot.png"
    cobot_det = det_jc_at_equilibria(robot, cobot_maps[40.0])
    save_figure(map_figure(robot, {"cobot, M_d = 2, D_d = 40": cobot_maps[40.0]},
                           singular={"cobot, M_d = 2, D_d = 40": cobot_det}, labels=("alpha_1", "alpha_3")),
                os.path.join(folder, fig8), dpi=110, svg=True)
    cobot_step = float(grid[1] - grid[0])
    near_cells = max(1, int(round(5.0 / cobot_step)))  # about 5 deg of the reduced angles
    near = unstable_near_singularity(cobot_maps[40.0], cobot_det, near_cells)
    near_deg = near_cells * cobot_step
    save_map(cobot_maps[40.0], os.path.join(folder, "stability-4j3c-cobot.npz"))

    expected = {"Eq. 30": (g30, np.eye(2)), "Eq. 43": (g43, np.array([[1.0, 0.0], [0.0, -100.0]])),
                "after Eq. 53": (g_cobot, np.eye(2) / 40.0)}
    for item, (got, want) in expected.items():
        err = float(np.abs(np.asarray(got) - want).max())
        findings.add("seed 000", item, "DC gain of the closed loop (an identity of the paper)",
                     np.asarray(want, dtype=float).ravel(), np.asarray(got, dtype=float).ravel(),
                     own(1e-6, "numerical: the controller is built to have this gain"), anchor="force-control-4j3c",
                     paper_text=_matrix(want), ours_text=_matrix(np.asarray(got)),
                     note=f"largest error {err:.1e}, from the linearised closed loop at the wall's middle")
    cobot_share = cobot_maps[40.0].unstable_share
    findings.add("seed 000", "Fig. 8", "cobot (admittance, K_d = 0): 'a few' unstable configurations, near the "
                 "singularities", True, bool(cobot_share < 0.05 and near > 0.8),
                 fact(f"ours: under 5 % of the feasible map, over 80 % of them within {near_deg:.1f} deg of det(J_c) = 0"),
                 anchor="force-control-4j3c", paper_text="'a few', near the singularities",
                 ours_text=f"{100 * cobot_share:.1f} % of the feasible map (D_d = 40); {100 * near:.0f} % of them within "
                 f"{near_deg:.1f} deg of det(J_c) = 0",
                 note="the caption's M_q = 2I, 40I read as M_d = 2, D_d = 40; the singularity curve at the equilibria "
                 "(alpha_2, alpha_4 from Eq. 52)")

    def fmt(g: np.ndarray) -> str:
        return "[" + "; ".join(", ".join(f"{v:.6g}" for v in row) for row in g) + "]"

    shares = ", ".join(f"D_d = {d:g}: {100 * m.unstable_share:.1f} %" + ("" if d == 40.0 else f" ({len(coarse)}^2 grid)")
                       for d, m in cobot_maps.items())
    return (
        "<h3 id='force-control-4j3c'>Force control of the 4J3C (seed 000 Figs. 5, 7, 8)</h3>"
        "<p>Wall at x = -0.22 m pushing the end effector with 5 N, f_min = 10 N, omega = 12, K_p2 = 0.1, K_i2 = 10, "
        f"{len(ys)} points of y_EE in [0.1, 0.35] m, each equilibrium from seed 000 Eq. 29. The closed loop is taken "
        "on the constraint manifold of a rigid wall (3 tangent coordinates), with the contact force solved together "
        "with the tensions; admittance: K_d = 100, D_d = 20, the desired x 0.05 m behind the wall (K_d delta = 5 N).</p>"
        f"<table><tr><th>controller</th><th>seed 000</th><th>xjoint</th></tr>{rows}</table>"
        "<img src='stability-4j3c-wall.png' alt='4J3C against the wall: the largest real part of the closed-loop poles of "
        "PHFMC and of the admittance (M_d = 0.1, 1, 10) along the wall (seed 000 Figs. 5 and 7); red: unstable'>"
        + wall_text + f"<p>The two ends of the path (seed 000 Fig. 4): {end_text}.</p>"
        f"<img src='{end_fig}' alt='The 4J3C against the wall x = -0.22 m with 5 N at y_EE = 0.1 and 0.35 m (seed 000 "
        "Fig. 4)'>" + timing_text +
        f"<p>DC gains at y = {y:.3f} m: PHFMC [y; f_contact] / [y_d; f_d] = {fmt(g30)} (Eq. 30: I); admittance "
        f"[y; f_contact] / [y_d; x_d] = {fmt(g43)} (Eq. 43: [1, 0; 0, -K_d]); cobot [x_dot; y_dot] / [f_x; f_y] "
        f"= {fmt(g_cobot)} (after Eq. 53: D_d^-1 = 0.025 I).</p>"
        f"<p>Cobot (seed 000 Fig. 8): K_d = 0, {len(grid)} x {len(grid)} grid of (alpha_1, alpha_3), alpha_2 and "
        "alpha_4 from Eq. 52; the two zero poles of the free end-effector position are left out. The caption of "
        "Fig. 8 reads 'M_q = 2I and M_q = 40I'; we read it as M_d = 2 I and D_d = 40 I (the experiments' values) and "
        f"show how the share moves with D_d: {shares} unstable of the feasible points ({seconds:.1f} s for the three "
        "maps). The paper reports 'a few' unstable configurations, near the singularities; "
        f"{100 * near:.0f} % of our unstable points lie within {near_deg:.1f} deg ({near_cells} grid cells) of "
        "det(J_c) = 0, computed at the "
        "equilibria (alpha_2, alpha_4 from Eq. 52; computed at alpha_2 = alpha_1, alpha_4 = alpha_3 instead, the "
        "curve runs beside the unstable band).</p>"
        f"<img src='{fig8}' alt='4J3C cobot (admittance with K_d = 0, M_d = 2, D_d = 40): the largest real part of the "
        "closed-loop poles over (alpha_1, alpha_3) (seed 000 Fig. 8)'>"
        "<p>The same cobot (D_d = 40, at alpha_1 = 17.2, alpha_3 = -22.9 deg) in continuous time and sampled at the "
        "control period (the controller's own discrete step, seed 000 Eq. 33, and the plant with zero-order hold): "
        "decay rate max Re(s), or ln(max |z|) / T, in 1/s. At T = 10 ms the Eq. 33 integration has the pole "
        "1 - D_d T / M_d and is unstable for M_d < D_d T / 2 = 0.2, which continuous time cannot see (seed 000 "
        "cites a related discrete-time limit on M_d).</p>"
        "<table><tr><th>M_d</th><th>continuous</th><th>T = 1 ms</th><th>T = 10 ms</th></tr>"
        + "".join(sampled_rows) + "</table>"
    )
