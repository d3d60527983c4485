"""Simulation section of the report: every scenario of ``examples/`` run, drawn (paper-style
panels, :func:`xjoint.plots.runs_figure`) and logged as CSV, with the numbers the papers give
beside ours, and seed 003's Table 3 (computed by :mod:`xjoint.papers.seed003`)."""

from __future__ import annotations

import glob
import html
import os
import time
from typing import Any

import numpy as np

from .. import view
from ..papers import EXAMPLES, seed000, seed001, seed003
from ..plots import configurations_figure, runs_figure
from ..plots.robot import _figure_legend
from ..scenario import Run, Scenario, load
from ._output import LOG_STRIDE, has_pyarrow, save_figure, write_log
from .document import Findings, Tolerance, fact, own, printed
from .figures import friction_error_figure
from .real_plant import real_plant_section


def _summary(scenario: Scenario, run: Run) -> str:
    r = run.result
    parts = []
    if r.stopped is not None:
        parts.append(f"stopped at {r.stopped[0]:.2f} s: {html.escape(r.stopped[1])}")
    outs = getattr(run.controller, "outputs", "")
    k_d = getattr(run.controller, "k_d", None)
    cobot = k_d is not None and bool(np.all(np.asarray(k_d) == 0.0))
    if outs and r.q_d.shape[1] == len(outs) and not cobot:
        # along a wall's normal the force is controlled (x_d lies behind the wall): its error is not tracking
        tracked = [c for c in outs if not (run.settings.get("wall") is not None and c == "x")]
        if tracked:
            err = np.abs(np.column_stack([r.ee[:, "xyg".index(c)] - r.q_d[:, outs.index(c)] for c in tracked]))
            parts.append(f"tracking error of {', '.join(tracked)}: mean {1e3 * err.mean():.2f} mm, max "
                         f"{1e3 * err.max():.2f} mm")
    if r.saturated.any():
        first = np.argmax(r.saturated)
        parts.append(f"first saturation at t = {r.t[first]:.2f} s, alpha = "
                     f"[{', '.join(f'{v:.1f}' for v in np.degrees(r.alpha[first]))}] deg")
    contact = r.f_ext[:, 0] != 0
    if contact.any():
        fx = r.f_ext[contact, 0]
        parts.append(f"wall/user force x: median {np.median(fx):.2f} N, range [{fx.min():.2f}, {fx.max():.2f}] N "
                     f"over {contact.mean() * 100:.0f} % of the run")
    return "; ".join(parts) or "completed"


def _table3() -> str:
    """Seed 003 Table 3 style: tests 1-3 on a rigid-cable and an elastic-cable plant."""
    t3 = seed003.table3_tests()
    if t3 is None:
        return ""
    rows, paper = t3["rows"], t3["paper"]
    out = ["<table border='1' cellpadding='4'><tr><th>control</th><th>rigid-cable plant: e_alpha, e [deg]</th>"
           "<th>elastic-cable plant (Table 2): e_alpha, e [deg]</th><th>paper, experiment (§7): e_alpha, e [deg]</th></tr>"]
    tests = [lbl for p, lbl, *_ in rows if p == "rigid"]
    for k, label in enumerate(tests):
        cells = []
        for plant in ("rigid", "elastic"):
            _, _, ea, e, et, stopped = [row for row in rows if row[0] == plant][k]
            cells.append(f"{ea:.2f}, {e:.2f} (true {et:.2f})" + (" stopped" if stopped else ""))
        pe = (f"{paper['estimation_deg'][k]:.2f}, {paper['tracking_deg'][k]:.2f}"
              if k < len(paper.get("estimation_deg", [])) else "-")
        out.append(f"<tr><td>{html.escape(label)}</td><td>{cells[0]}</td><td>{cells[1]}</td><td>{pe}</td></tr>")
    out.append("</table>")
    return ("<h3>Seed 003 Table 3 style: 3-X joint CTC, tests 1-3</h3><p>e_alpha = mean |alpha - alpha_hat| "
            "(estimation from the motor encoders, Eq. 35), e = mean |alpha_d - alpha_hat| (tracking as the "
            "controller sees it); 'true' = mean |alpha_d - alpha|. The right-hand column is the §7 experiments "
            "(Figs. 15-16) on the §7 trajectory. Seed 003 Table 3 (rigid-cable simulation e_alpha = 0.35, "
            "e = 0.08 deg; identified-cable simulation 1.68, 0.11 deg; experiment 2.69, 0.64 deg) is on another "
            "trajectory, the identification one, and is reproduced in the next table. "
            "Our trajectory timing, I_a and encoder resolution are "
            "assumptions (see the scenario file), so only the trends compare. The last row is not in the paper: "
            "Eq. 58 with its stiffness at the cable tension t_c = f - friction (Eq. 54's) instead of the motor "
            "force f.</p>" + "".join(out))




def _table3_identification_trajectory(examples: str, findings: Findings) -> str:
    """Seed 003 Table 3 itself: the identification trajectory, the control's model with the
    pulleys or with r = 0, on the plant with rigid or with elastic cables (Table 2)."""
    computed = seed003.table3_identification_trajectory(examples)
    if computed is None:
        return ""
    cells = {key: f"{e_alpha:.2f}, {e:.2f}" + (" (stopped)" if stopped else "")
             for key, (e_alpha, e, stopped) in computed.items()}
    paper = seed003.PAPER_TABLE3
    assumed = "the trajectory's timing and f_max are ours (the paper gives neither)"
    for (model, plant), (e_alpha, e, stopped) in computed.items():
        findings.add("seed 003", "Table 3", f"joint CTC {model} in its model, {plant}-cable plant: e_alpha, e [deg]",
                     paper[(model, plant)], None if stopped else (e_alpha, e), printed(2, "printed to 0.01 deg"),
                     anchor="seed-003-table-3", unit="deg", paper_text=", ".join(f"{v:.2f}" for v in paper[(model, plant)]),
                     ours_text=f"{e_alpha:.2f}, {e:.2f}" + (" (stopped)" if stopped else ""),
                     explained=assumed, note="the identification trajectory under the joint CTC, alpha from Eq. 35")
    if all(not computed[k][2] for k in computed):
        helps = {plant: computed[("with pulleys", plant)][0] < computed[("without pulleys", plant)][0]
                 for plant in ("rigid", "elastic")}
        findings.add("seed 003", "Table 3", "pulleys in the control's model lower e_alpha, on both plants",
                     all(paper[("with pulleys", p)][0] < paper[("without pulleys", p)][0] for p in ("rigid", "elastic")),
                     all(helps.values()), fact(), anchor="seed-003-table-3", explained=assumed,
                     note=", ".join(f"{p}: {'yes' if h else 'no'}" for p, h in helps.items()))
    coupling = seed003.pulley_coupling()
    for key, what in (("torque", "joint torques Z f with and without the pulleys: mean relative difference"),
                      ("alpha_step", "Eq. 35's step alpha(t + dt) - alpha(t) for a motor displacement, with and "
                       "without the pulleys: mean relative difference")):
        want, got = seed003.PAPER_PULLEY_COUPLING[key], coupling[key]
        findings.add("seed 003", "§5.6", f"pulley coupling: {what} [%]", want, got, printed(0, "printed as 16 % and 13 %"),
                     anchor="seed-003-table-3", unit="%", digits=1,
                     note=f"{coupling['samples']:.0f} random poses in (-90, 90) deg",
                     explained=(f"forces uniform in [{coupling['f_min']:g}, {coupling['f_max']:g}] N: the paper gives no f_max"
                                if key == "torque" else "the law of the motor displacements is not stated (ours: normal)"))
    coupling_text = (
        "<p>Seed 003 §5.6's first two indicators of the pulleys, computed on the preset against the same robot "
        f"with r = 0 over {coupling['samples']:.0f} random poses in (-90, 90) deg: the joint torques Z f differ by "
        f"{coupling['torque']:.1f} % on average (paper: {seed003.PAPER_PULLEY_COUPLING['torque']:g} %; forces uniform "
        f"in [{coupling['f_min']:g}, {coupling['f_max']:g}] N, f_max assumed), and Eq. 35's step of alpha for a "
        f"random motor displacement by {coupling['alpha_step']:.1f} % (paper: "
        f"{seed003.PAPER_PULLEY_COUPLING['alpha_step']:g} %; normal displacements, every motor alike, assumed). The "
        "third indicator is the table below.</p>")
    rows = "".join(
        f"<tr><td>{m}</td>" + "".join(
            f"<td>{cells[(m, p)]}</td><td>{paper[(m, p)][0]:.2f}, {paper[(m, p)][1]:.2f}</td>"
            for p in ("rigid", "elastic")) + "</tr>"
        for m in ("with pulleys", "without pulleys"))
    return ("<h3 id='seed-003-table-3'>Seed 003 Table 3: pulleys in the control model, on the identification trajectory</h3>"
            "<p>e_alpha = mean |alpha - alpha_hat|, e = mean |alpha_d - alpha_hat| [deg]. The run of "
            "<code>examples/seed003-sec5-identification.toml</code> under the joint CTC with friction compensation "
            "and alpha from the motor encoders by Eq. 35 without elasticity. Which control Table 3 used, the paper "
            "says twice and differently: §5.6 first runs the identification trajectory 'with the trajectory and "
            "control law used for the identification ... detailed in Sec. 6 as test1' (test 1: friction and cable "
            "elasticity neglected) for Fig. 9, then introduces Table 3's pulley indicator with 'the two controls "
            "consider the friction model and use the pseudoinverse computation of alpha from theta neglecting "
            "cable elasticity' (test 2's model). We follow the second sentence, the one that describes Table 3; its "
            "own numbers also differ from the table's (1.65 and 0.12 deg in the text for 1.68 and 0.11 in the "
            "table; 0.32 deg for 0.26). The control's model (and its estimator's, "
            "<code>[controller] model</code>) has the pulleys or r = 0; the plant has the pulleys, the friction, and "
            "rigid or elastic (Table 2) cables. The trajectory's timing and f_max are assumptions (see the "
            "scenario file).</p>" + coupling_text + "<table border='1' cellpadding='4'><tr><th>control</th>"
            "<th>rigid cables: xjoint</th>"
            f"<th>seed 003</th><th>identified cable model: xjoint</th><th>seed 003</th></tr>{rows}</table>")


#: the frames of the robot in the report's players (``xjoint view`` keeps :data:`xjoint.view.MAX_FRAMES`)
PLAYER_FRAMES = 80
_LOG_FORMAT = (f"every {LOG_STRIDE}th control period; " + ("Parquet, float32" if has_pyarrow() else
               "gzip-compressed CSV: pyarrow, of the 'study' extra, is not installed")
               + "; the full log: <code>xjoint simulate examples/NAME.toml -o out/</code>")


def _players(folder: str, name: str, runs: list[Run]) -> list[tuple[str, str, str, float, str]]:
    """One player per run (``anim-NAME-K.html``), as :func:`xjoint.view.write_run_players` writes
    them but with :data:`PLAYER_FRAMES` frames, and its still at the moment that matters
    (``anim-NAME-K.png``, :func:`xjoint.view.write_still`); (file, label, still, its time, what) each."""
    out = []
    for k, run in enumerate(runs):
        wall = run.settings.get("wall")
        k_d = getattr(run.controller, "k_d", None)
        cobot = k_d is not None and bool(np.all(np.asarray(k_d) == 0.0))  # no reference to show
        file = f"anim-{name}-{k}.html"
        view.write_player(os.path.join(folder, file), run.robot, run.result,
                          title=name if run.label == name else f"{name}: {run.label}",
                          outputs="" if cobot else getattr(run.controller, "outputs", ""),
                          wall=None if wall is None else wall.position, hand=run.settings.get("hand"),
                          stops=getattr(run.settings.get("plant"), "joint_stops", None), max_frames=PLAYER_FRAMES)
        still = f"anim-{name}-{k}.png"
        _, t, what = view.write_still(os.path.join(folder, still), run.robot, run.result,
                                      title=run.label, outputs="" if cobot else getattr(run.controller, "outputs", ""),
                                      wall=None if wall is None else wall.position, dpi=80)
        out.append((file, run.label, still, t, what))
    return out


def _slug(name: str) -> str:
    return "sim-" + name


def _fig8_finding(sc: Scenario, runs: list[Run], findings: Findings, anchor: str) -> str:
    """Seed 001 Fig. 8: where the CTC run first saturates (its tensions diverge) against the paper's
    angles, how it gets there (from its log), the continuous-time boundary and the same run at
    other control periods; the PCTC run should stay unsaturated. Returns the section's text."""
    ctc = next((r for r in runs if r.label == "CTC"), None)
    pctc = next((r for r in runs if r.label == "PCTC"), None)
    if ctc is None or pctc is None:
        return ""
    paper = seed001.PAPER_FIG8_DIVERGENCE_DEG
    tol = printed(1, "printed to 0.1 deg, 'approximately'")
    what = "2J2C, q = x: where the CTC's tensions diverge (first saturation) [deg]"
    end = seed001.fig8_divergence(ctc.result)
    if end is None:
        findings.add("seed 001", "Fig. 8", what, paper, None, tol, anchor=anchor, unit="deg", digits=1,
                     ours_text="no saturation", note="the CTC run stayed below the saturation")
        return ""
    s = seed001.sweep_2j2c(step_deg=0.1)
    interval = seed001.unstable_interval(s["alpha_deg"], s["CTC"])
    boundary = interval[0] if interval else float("nan")
    period = float(ctc.settings.get("control_period", 1e-3))
    others = seed001.fig8_control_periods(sc)
    at = end["alpha_deg"]
    finest = min((p, a) for p, a in others if a is not None) if any(a is not None for _, a in others) else None
    explained = (f"our run saturates at {at[0]:.1f} deg, {boundary - at[0]:.1f} deg before the continuous-time boundary "
                 f"({boundary:.1f} deg): its tensions alternate from one {1e3 * period:g} ms control period to the next "
                 f"from {end['alpha_start_deg'][0]:.1f} deg on, a divergence of the sampled loop"
                 + (f" (at {1e3 * finest[0]:g} ms it saturates at {finest[1][0]:.1f} deg)" if finest else "")
                 + "; saturation ends the run")
    findings.add("seed 001", "Fig. 8", what, paper, at, tol, anchor=anchor, unit="deg", digits=1, explained=explained,
                 note="the path's timing is assumed (scenario file); the PCTC run "
                 + ("saturates too" if pctc.result.saturated.any() else "never saturates"))
    ends = [a[0] for _, a in sorted(others, reverse=True) if a is not None]  # from the longest period down
    trend = ("The shorter the period, the closer the divergence to the continuous-time boundary." if len(ends) > 1 and
             all(b > a for a, b in zip(ends, ends[1:])) and ends[-1] < boundary else
             "The divergence does not move steadily toward the continuous-time boundary as the period shrinks.")
    rows = "".join(f"<tr><td>{1e3 * p:g}</td><td>" + ("no saturation" if a is None else
                   ", ".join(f"{v:.2f}" for v in a)) + "</td></tr>" for p, a in others)
    return (
        f"<p>Seed 001 Fig. 8, how our CTC run ends (from its log): the tension of cable {end['cable'] + 1} is "
        f"{end['f_start']:.1f} N at t = {end['t_start']:.3f} s (alpha_1 = {end['alpha_start_deg'][0]:.2f} deg); from there "
        f"it changes sign from one control period ({1e3 * period:g} ms) to the next, the swing growing by a factor "
        f"{end['growth']:.2f} per period, and reaches the {end['f_end']:.0f} N saturation {end['periods']} periods later, "
        f"at t = {end['t']:.3f} s, alpha = [{', '.join(f'{v:.2f}' for v in at)}] deg. The linearised continuous-time "
        f"loop (stability section) is unstable from {boundary:.1f} deg on, {boundary - at[0]:.1f} deg further: the run "
        "is stopped by the saturation of an oscillation at half the control frequency, which the continuous-time "
        "analysis cannot see (our reading: a divergence of the sampled loop as B_q, and with it the loop's "
        "high-frequency gain, approaches its zero). The same run at other control periods, alpha at the first "
        "saturation [deg]:</p><table><tr><th>control period [ms]</th><th>alpha at the first saturation [deg]</th></tr>"
        f"{rows}</table><p>{trend} Seed 001 "
        f"reads its divergence at [{paper[0]}, {paper[1]}] deg, past its boundary (45.8 deg), as the linear instability "
        "delayed by dynamic effects; it does not give its control period.</p>")


def _draw_stop(ax: Any, robot: Any, stop: Any, beyond_deg: float = 40.0) -> None:
    """The obstacle of a joint stop (the plant's model of seed 001 Fig. 24's obstacle): hatched, the
    region the joint's top bar would sweep beyond the stop (``beyond_deg`` past it)."""
    from matplotlib.patches import Polygon

    limit = stop.upper if np.isfinite(stop.upper) else stop.lower
    if not np.isfinite(limit):
        return
    side = 1.0 if np.isfinite(stop.upper) else -1.0
    alpha = np.zeros(robot.n_joints)
    tops = []
    for a in np.linspace(limit, limit + side * np.radians(beyond_deg), 8):
        alpha[stop.joint] = a
        tops.append(robot.joint_points(alpha)[stop.joint][2:])
    edge_c = [t[0] for t in tops]
    edge_d = [t[1] for t in tops]
    ax.add_patch(Polygon(np.array(edge_c + edge_d[::-1]), closed=True, facecolor="0.7", edgecolor="0.2", hatch="xx",
                         lw=0.8, zorder=1.5, alpha=0.8, label=f"obstacle: joint {stop.joint + 1} stops at "
                         f"{np.degrees(limit):.0f} deg"))



def _extras(sc: Scenario, runs: list[Run], folder: str, findings: Findings, anchor: str) -> str:
    """The paper items drawn from a scenario's runs beside its figure: seed 000 Figs. 13 and 14,
    seed 001 Figs. 17 and 25, seed 003 Fig. 10."""
    name = sc.name
    if not runs:
        return ""
    if name == "seed000-fig12-13-admittance-wall":
        fe = seed000.friction_error(runs[0])
        fig = "sim-seed000-fig13.png"
        save_figure(friction_error_figure(fe), os.path.join(folder, fig), dpi=110)
        findings.add("seed 000", "Fig. 13", "admittance on the wall: the vertical error follows the friction force, "
                     "y_d - y_r = -f_y / K_d: the slope of y_d - y against f_y [mm/N]", 1e3 * fe["expected"],
                     1e3 * fe["slope"], own(0.2 * abs(1e3 * fe["expected"]), "20 % of 1/K_d, our threshold: y carries "
                                            "PCTC's tracking error"), anchor=anchor, unit="mm/N",
                     paper_text=f"-1/K_d = {1e3 * fe['expected']:.1f} mm/N (the admittance's own equation)",
                     note=f"correlation {fe['correlation']:.2f} over the contact; our wall's Coulomb friction 0.1 is "
                     "assumed; the paper's figure shows the relation, no number")
        return (f"<p>Seed 000 Fig. 13: over the contact, y_d - y against the sensor's f_y: least-squares slope "
                f"{1e3 * fe['slope']:.2f} mm/N against -1/K_d = {1e3 * fe['expected']:.1f} mm/N (correlation "
                f"{fe['correlation']:.2f}). y is the end effector's: the admittance's own reference y_r, which PCTC "
                "tracks, is not logged, so the slope also carries PCTC's tracking error.</p>"
                f"<img src='{fig}' alt='Admittance on the wall: the vertical error y_d - y and -f_y / K_d against time, "
                "and the error against the friction force f_y (seed 000 Fig. 13)'>")
    if name == "seed000-fig15-17-cobot":
        run = next((r for r in runs if "40" in r.label), runs[0])
        hand = run.settings.get("hand")
        r = run.result
        if hand is None:
            return ""
        moves = sc.data.get("environment", {}).get("hand", {}).get("path", {}).get("moves", [])
        ends = np.cumsum([float(m.get("duration", m.get("pause", 0.0))) for m in moves])
        times = [0.0] + [float(t) for t, m in zip(ends, moves) if "to" in m]  # the hand's waypoints
        idx = [int(np.argmin(np.abs(r.t - t))) for t in times]
        poses = {f"{k + 1} (t = {r.t[i]:.1f} s)": r.alpha[i] for k, i in enumerate(idx)}
        fig = "sim-seed000-fig14.png"
        save_figure(configurations_figure(
            run.robot, poses, title=f"{run.label}: the poses along the user's assumed path (seed 000 Fig. 14)",
            trace=r.ee[:, :2], prefix="pose "), os.path.join(folder, fig), dpi=110)
        findings.add("seed 000", "Fig. 14", "cobot: the trajectory the user imposes (configurations 1 to 6)",
                     None, None, fact(), anchor=anchor, paper_text="not printed (six configurations drawn)",
                     ours_text=f"{len(poses)} poses of our assumed hand path",
                     note="our hand path is an assumption (scenario file)")
        return (f"<img src='{fig}' alt='The cobot at {len(poses)} instants of the run with D_d = 40 and its "
                "end-effector path: our assumed stand-in for the user&#x27;s trajectory of seed 000 Fig. 14'>")
    if name == "seed001-fig20-23-3j3c":
        for law, label in (("CTC", "Fig. 20: CTC 1 -> 2"), ("PCTC", "Fig. 22: PCTC 1 -> 2")):
            law_run = next((r for r in runs if r.label == label), None)
            if law_run is None:
                continue
            mean, top = seed001.ee_errors_mm(law_run.result)
            want = seed001.PAPER_EE_ERRORS_MM[law]
            findings.add("seed 001", "§5.2", f"{law} from configuration 1 to 2 ({label.split(':')[0]}): mean and maximum "
                         "end-effector position error [mm]", want, None if law_run.result.stopped else (mean, top),
                         Tolerance((("printed precision", 0.05, "printed as 4.0e-4, 2.0e-3, 5.0e-4, 1.9e-3 m: half of "
                                     "the coarser digit, 1e-4 m"),)),
                         anchor=anchor, unit="mm", paper_text=f"{want[0]:.1f} / {want[1]:.1f} mm (experiment)",
                         ours_text=f"{mean:.2f} / {top:.2f} mm (simulation)",
                         explained="ideal plant: no dry friction in the motors and joints, which the paper holds "
                         "responsible for its oscillations, and the controller's model is the plant; omega = 10 is "
                         "ours (the paper tuned omega on the prototype)",
                         note="the distance from (x, y) to (x_d, y_d) over the run")
        conf = seed001.prototype_configurations()
        configs = {k: c["alpha"] for k, c in conf["configurations"].items() if k != "5"}
        fig = "sim-seed001-fig17.png"
        save_figure(configurations_figure(
            conf["robot"], configs, paths=conf["fig17_paths"],
            title="3J3C prototype: configurations 1-4 and the paths 1->2, 1->3, 3->4, 4->1 (seed 001 Fig. 17)"),
            os.path.join(folder, fig), dpi=110)
        return (f"<img src='{fig}' alt='The 3J3C prototype at our configurations 1-4 (taut equilibria at the "
                "scenario&#x27;s end-effector points) with the straight paths of seed 001 Fig. 17'>")
    if name == "seed001-fig26-obstacle-3j3c":
        conf = seed001.prototype_configurations()
        configs = {k: conf["configurations"][k]["alpha"] for k in ("1", "5")}
        end = runs[0].result.alpha[-1]
        gap = float(1e3 * np.linalg.norm(conf["robot"].end_effector(end)[:2] - conf["configurations"]["5"]["ee"]))
        fig = "sim-seed001-fig25.png"
        figure = configurations_figure(
            conf["robot"], configs, paths=conf["fig25_paths"],
            title="3J3C prototype: from configuration 1 to 5 (seed 001 Fig. 25)",
            extra={"5:where the run ends (joint 1 on the obstacle)": end})
        stops = getattr(runs[0].settings.get("plant"), "joint_stops", None) or ()
        for ax in figure.axes:
            for st in stops:
                _draw_stop(ax, conf["robot"], st)
        _figure_legend(figure)  # the key under the panels, with the obstacle
        save_figure(figure, os.path.join(folder, fig), dpi=110)
        findings.add("seed 001", "Fig. 25", "3J3C prototype: the desired path 1 -> 5 into contact with an obstacle",
                     None, None, fact(), anchor=anchor, paper_text="not printed (drawn)",
                     ours_text=f"configuration 5 (our choice) reached within {gap:.1f} mm with joint 1 held by the obstacle",
                     note="configuration 5 and the obstacle are ours (scenario file)")
        return (f"<img src='{fig}' alt='The 3J3C prototype at configurations 1 and 5 with the path of seed 001 Fig. 25, "
                "and (dashed) where the run ends with joint 1 on the obstacle'>")
    if name == "seed003-sec5-identification":
        r = runs[0].result
        findings.add("seed 003", "Fig. 9", "the motor forces of the identification run, experiment against simulation "
                     "(with the identified friction and cables)", True, None, fact(), anchor=anchor,
                     paper_text="the models bring the simulated force peaks closer to the measured ones",
                     ours_text=f"simulation only: forces {r.tensions.min():.1f}-{r.tensions.max():.1f} N over the run",
                     note="needs the prototype's measured forces, which the paper does not publish; our plant is the "
                     "identified model itself")
        return ""
    if name == "seed003-sec7-3x-joint-ctc":
        r = runs[0].result
        idx = [int(np.argmin(np.abs(r.t - t))) for t in (0.0, 4.0, 7.0, 10.0)]
        poses = {f"{k + 1} (t = {r.t[i]:g} s)": r.q_d[i] for k, i in enumerate(idx)}
        stated = np.radians([[0, 0, 0], [50, 50, 50], [0, 0, 0], [-30, -40, -50]])
        gap = float(np.degrees(np.abs(np.array(list(poses.values())) - stated)).max())
        fig = "sim-seed003-fig10.png"
        save_figure(configurations_figure(
            runs[0].robot, poses, title="3-X robot: the desired poses at 0, 4, 7 and 10 s (seed 003 Fig. 10)",
            prefix="pose "), os.path.join(folder, fig), dpi=110)
        findings.add("seed 003", "Fig. 10", "3-X robot: the main configurations of the control test at 0, 4, 7, 10 s "
                     "[deg]", np.degrees(stated).ravel(), np.degrees(np.array(list(poses.values()))).ravel(),
                     own(0.01, "our trajectory was written to pass these configurations at these instants"),
                     anchor=anchor, unit="deg", paper_text="straight, [50, 50, 50], straight, [-30, -40, -50] deg (§7 text)",
                     ours_text=f"alpha_d within {gap:.2f} deg of those at those instants",
                     note="the configurations are the paper's, put into our scenario file with an assumed timing "
                     "(2.5 s moves, 1 s pauses): it checks the trajectory, not the paper")
        return (f"<img src='{fig}' alt='The 3-X robot at the desired configurations of the control test at 0, 4, 7 and "
                "10 s (seed 003 Fig. 10)'>")
    return ""


def sim_section(folder: str, examples: str = EXAMPLES, runs_by_name: dict[str, list[Run]] | None = None,
                findings: Findings | None = None, quick: bool = False) -> str:
    """Runs every scenario of ``examples`` and writes its figure and CSV logs into ``folder``;
    ``runs_by_name`` (if given) receives the runs of each scenario, by its name; its rows of the
    summary go to ``findings``. Then the experiments on the calibrated prototype and the
    ablations of :mod:`.real_plant` (``quick``: fewer of their runs)."""
    findings = Findings() if findings is None else findings
    runs_by_name = {} if runs_by_name is None else runs_by_name
    os.makedirs(folder, exist_ok=True)
    parts = ["<section id='simulation'><h2>Simulation</h2><p>Every scenario file of <code>examples/</code> "
             "(reproduce one with <code>xjoint simulate examples/NAME.toml -o out/</code>). Plant RK4 at "
             "the scenario's substeps, controller at its period with zero-order hold.</p>"]
    for path in sorted(glob.glob(os.path.join(examples, "*.toml"))):
        sc = load(path)
        if sc.spatial:  # spatial robots' scenarios (examples/spatial-*.toml): run by `xjoint simulate`, not this section
            continue
        t0 = time.perf_counter()
        runs = sc.run()
        elapsed = time.perf_counter() - t0
        runs_by_name[sc.name] = runs
        fig = save_figure(runs_figure(sc, runs), os.path.join(folder, f"sim-{sc.name}.png"), dpi=100)
        logs = [write_log(folder, f"sim-{sc.name}-{k}", run.result) for k, run in enumerate(runs)]
        simulated = sum(float(r.result.t[-1]) if len(r.result.t) else 0.0 for r in runs)
        kw0 = runs[0].settings if runs else {}
        timing = (f"{simulated:.0f} s simulated in {elapsed:.1f} s, {simulated / max(elapsed, 1e-9):.0f}x real time for "
                  f"the {len(runs)} run(s) together: plant {kw0.get('integrator', 'rk4')} at "
                  f"{kw0.get('substeps', 10)} steps per {1e3 * kw0.get('control_period', 1e-3):g} ms control period, "
                  "the scenario's sensors, from Python (the loop in the core), once, on the report's 2-core shared "
                  "host; the README's table times the Fig. 11 path for 30 s with each integrator, best of "
                  "several runs")
        items = "".join(f"<li>{html.escape(r.label)}: {_summary(sc, r)}</li>" for r in runs)
        extra = _fig8_finding(sc, runs, findings, _slug(sc.name)) if sc.name == "seed001-fig8-2j2c" else ""
        extra += _extras(sc, runs, folder, findings, _slug(sc.name))
        players = _players(folder, sc.name, runs)
        extra += ("<p>Animations (the robot with its cables, springs, wall and force, beside the time plots; play/pause "
                  f"and a time slider; {PLAYER_FRAMES} frames of the robot; <code>xjoint view</code> writes the same for "
                  "any run, with more): "
                  + ", ".join(f"<a href='{f}'>{html.escape(label)}</a>" for f, label, *_ in players) + ". Logs ("
                  + _LOG_FORMAT + "): " + ", ".join(f"<a href='{f}'>{html.escape(r.label)}</a>" for f, r in zip(logs, runs))
                  + ".</p><div class='stills'>"
                  + "".join(f"<img src='{still}' alt='{html.escape(label, quote=True)}: the robot at "
                            f"{html.escape(what, quote=True)}, t = {t:.2f} s (the still of its player, which opens "
                            "there)'>" for _, label, still, t, what in players) + "</div>")
        if sc.name == "seed000-fig11-phfmc-wall" and runs:
            wall = runs[0].settings.get("wall")
            gif = f"anim-{sc.name}-0.gif"
            view.write_gif(os.path.join(folder, gif), runs[0].robot, runs[0].result, title=sc.name, frames=40,
                           wall=None if wall is None else wall.position)
            extra += (f"<img src='{gif}' alt='{html.escape(sc.name)} as an animated GIF (matplotlib): the robot going "
                      "to the wall, pressing it with 3 N while moving along it, and leaving it; red arrow: the wall&#x27;s "
                      "force'>")
        parts.append(f"<h3 id='{_slug(sc.name)}'>{html.escape(sc.name)}</h3><p>{html.escape(sc.description)} "
                     f"({html.escape(str(sc.data.get('source', '')))}; {timing})</p><ul>{items}</ul>"
                     f"<img src='{os.path.basename(fig)}' "
                     f"alt='{html.escape(sc.name + ': ' + sc.description, quote=True)}'>" + extra)
    parts.append(_table3())
    parts.append(_table3_identification_trajectory(examples, findings))
    if examples == EXAMPLES:
        parts.append(real_plant_section(findings, runs_by_name, quick=quick))
    parts.append("</section>")
    return "".join(parts)
