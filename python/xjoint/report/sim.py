"""Simulation section of the report: every scenario of ``examples/`` run, drawn (paper-style
panels, :func:`xjoint.plots.plot_runs`) and logged as CSV, with the numbers the papers give
beside ours, and seed 003's Table 3 (computed by :mod:`xjoint.papers.seed003`)."""

from __future__ import annotations

import glob
import html
import os
import time

import numpy as np

from ..papers import EXAMPLES, seed003
from ..plots import plot_runs
from ..scenario import Run, Scenario, load
from .document import Findings


def _summary(scenario: Scenario, run: Run) -> str:
    r = run.result
    parts = []
    if r.stopped is not None:
        parts.append(f"stopped at {r.stopped[0]:.2f} s: {html.escape(r.stopped[1])}")
    outs = getattr(run.controller, "outputs", "")
    if outs and r.q_d.shape[1] == len(outs):
        err = np.abs(np.column_stack([r.ee[:, "xyg".index(c)] for c in outs]) - r.q_d)
        parts.append(f"EE error mean {err.mean():.2e} m, max {err.max():.2e} m")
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
    for (model, plant), (e_alpha, e, stopped) in computed.items():
        pa, pe = paper[(model, plant)]
        # the paper's point: pulleys in the control model lower both errors; compare that, cell by cell
        other = computed[("without pulleys" if model == "with pulleys" else "with pulleys", plant)]
        ours_better = (e_alpha < other[0]) == (model == "with pulleys")
        findings.add("seed 003", "Table 3", f"joint CTC {model} in its model, {plant}-cable plant: e_alpha, e [deg]",
                     f"{pa:.2f}, {pe:.2f}", f"{e_alpha:.2f}, {e:.2f}" + (" (stopped)" if stopped else ""),
                     f"{e_alpha - pa:+.2f}, {e - pe:+.2f}", "reproduced" if ours_better and not stopped and
                     abs(e_alpha - pa) <= 0.5 * pa else "differs",
                     "the trajectory's timing and f_max are assumptions; the trend (pulleys help) is "
                     + ("ours too" if ours_better else "not ours"), "seed-003-table-3")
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
            "scenario file).</p><table border='1' cellpadding='4'><tr><th>control</th><th>rigid cables: xjoint</th>"
            f"<th>seed 003</th><th>identified cable model: xjoint</th><th>seed 003</th></tr>{rows}</table>")


def _slug(name: str) -> str:
    return "sim-" + name


# seed 001 §3.3.1: the angles at which the CTC's tensions diverge in Fig. 8
PAPER_FIG8_DIVERGENCE_DEG = (47.2, 47.1)


def _fig8_finding(runs: list[Run], findings: Findings, anchor: str) -> None:
    """Seed 001 Fig. 8: where the CTC run first saturates (its tensions diverge) against the paper's
    angles, and whether the PCTC run stays unsaturated."""
    ctc = next((r.result for r in runs if r.label == "CTC"), None)
    pctc = next((r.result for r in runs if r.label == "PCTC"), None)
    if ctc is None or pctc is None:
        return
    paper = "[" + ", ".join(f"{a:.1f}" for a in PAPER_FIG8_DIVERGENCE_DEG) + "]"
    if ctc.saturated.any():
        at = np.degrees(ctc.alpha[int(np.argmax(ctc.saturated))])
        gap = float(np.abs(at - np.array(PAPER_FIG8_DIVERGENCE_DEG)).max())
        ours = "[" + ", ".join(f"{a:.1f}" for a in at) + "]"
        verdict = "reproduced" if gap <= 2.0 and not pctc.saturated.any() else "differs"
        findings.add("seed 001", "Fig. 8", "2J2C, q = x: where the CTC's tensions diverge (first saturation) [deg]",
                     paper, ours, f"{gap:.1f} deg", verdict,
                     "where the growing tensions reach the 140 N saturation depends on the path's timing, which the "
                     "paper does not give (ours is assumed, see the scenario file); the linearised limit is 45.8 deg in the "
                     "paper (Figs. 6-7; ours in the stability section); the PCTC run "
                     + ("saturates too" if pctc.saturated.any() else "never saturates"), anchor)
    else:
        findings.add("seed 001", "Fig. 8", "2J2C, q = x: where the CTC's tensions diverge [deg]", paper,
                     "no divergence", "-", "differs", "the CTC run stayed below the saturation", anchor)


def sim_section(folder: str, examples: str = EXAMPLES, runs_by_name: dict[str, list[Run]] | None = None,
                findings: Findings | None = None) -> str:
    """Runs every scenario of ``examples`` and writes its figure and CSV logs into ``folder``;
    ``runs_by_name`` (if given) receives the runs of each scenario, by its name; its rows of the
    summary go to ``findings``."""
    findings = Findings() if findings is None else findings
    os.makedirs(folder, exist_ok=True)
    parts = ["<section id='simulation'><h2>Simulation</h2><p>Every scenario file of <code>examples/</code> "
             "(reproduce one with <code>xjoint simulate examples/NAME.toml -o out/</code>). Plant RK4 at "
             "the scenario's substeps, controller at its period with zero-order hold.</p>"]
    for path in sorted(glob.glob(os.path.join(examples, "*.toml"))):
        sc = load(path)
        t0 = time.perf_counter()
        runs = sc.run()
        elapsed = time.perf_counter() - t0
        if runs_by_name is not None:
            runs_by_name[sc.name] = runs
        fig = plot_runs(sc, runs, os.path.join(folder, f"sim-{sc.name}.png"))
        for k, run in enumerate(runs):
            run.result.to_csv(os.path.join(folder, f"sim-{sc.name}-{k}.csv"))
        simulated = sum(float(r.result.t[-1]) if len(r.result.t) else 0.0 for r in runs)
        kw0 = runs[0].settings if runs else {}
        timing = (f"{simulated:.0f} s simulated in {elapsed:.1f} s, {simulated / max(elapsed, 1e-9):.0f}x real time for "
                  f"the {len(runs)} run(s) together: plant {kw0.get('integrator', 'rk4')} at "
                  f"{kw0.get('substeps', 10)} steps per {1e3 * kw0.get('control_period', 1e-3):g} ms control period, "
                  "the scenario's sensors, from Python (the loop in the core), once, on the report's 2-core shared "
                  "host; the README's table times the Fig. 11 path for 30 s with each integrator, best of "
                  "several runs")
        if sc.name == "seed001-fig8-2j2c":
            _fig8_finding(runs, findings, _slug(sc.name))
        items = "".join(f"<li>{html.escape(r.label)}: {_summary(sc, r)}</li>" for r in runs)
        parts.append(f"<h3 id='{_slug(sc.name)}'>{html.escape(sc.name)}</h3><p>{html.escape(sc.description)} "
                     f"({html.escape(str(sc.data.get('source', '')))}; {timing})</p><ul>{items}</ul>"
                     f"<img src='{os.path.basename(fig)}' "
                     f"alt='{html.escape(sc.name + ': ' + sc.description, quote=True)}'>")
    parts.append(_table3())
    parts.append(_table3_identification_trajectory(examples, findings))
    parts.append("</section>")
    return "".join(parts)
