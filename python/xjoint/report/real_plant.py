"""The experiments on the calibrated prototype and on a plant with what a real robot adds: seed 001
§5.2's runs (Figs. 20-23) on the calibrated 3J3C prototype beside the stated one, and the ablation of
the experiments' errors (seed 001 §5.2 and seed 003 §7): each effect alone on the ideal plant, then
all together, beside the papers' measured errors. Computed by :mod:`xjoint.papers.seed001` and
:mod:`xjoint.papers.seed003`; this module assembles the HTML and the findings."""

from __future__ import annotations

import html

import numpy as np

from ..papers import seed001, seed003
from ..scenario import Run
from .document import Findings, Tolerance, fact, printed

ANCHOR = "real-plant"
_EE_TOLERANCE = Tolerance((("printed precision", 0.05, "printed as 4.0e-4, 2.0e-3, 5.0e-4, 1.9e-3 m: half of the "
                            "coarser digit, 1e-4 m"),))
#: the seed 001 §5.2 runs, their label in the scenario file
LABELS = ("Fig. 20: CTC 1 -> 2", "Fig. 21: CTC 1 -> 3", "Fig. 22: PCTC 1 -> 2", "Fig. 23: PCTC 1 -> 3 -> 4 -> 1 -> 2")


def _outcome(run: Run | None) -> str:
    if run is None:
        return "not run"
    r = run.result
    mean, top = seed001.ee_errors_mm(r)
    text = f"error {mean:.2f} / {top:.2f} mm (mean / max)"
    if r.saturated.any():
        i = int(np.argmax(r.saturated))
        text += f"; saturates at t = {r.t[i]:.2f} s, (alpha_1, alpha_3) = ({np.degrees(r.alpha[i, 0]):.1f}, " \
                f"{np.degrees(r.alpha[i, 2]):.1f}) deg"
    if r.stopped is not None:
        text += f"; stopped at {r.stopped[0]:.2f} s: {html.escape(r.stopped[1][:120])}"
    return text


def _unstable(run: Run) -> bool:
    """A run the papers would call unstable: it stopped, or its tensions reached the saturation."""
    return run.result.stopped is not None or bool(run.result.saturated.any())


def _calibrated_runs(findings: Findings, stated_runs: list[Run]) -> str:
    stated = {r.label: r for r in stated_runs}
    try:
        calibrated = seed001.experiment_runs(seed001.CALIBRATED_PRESET, LABELS)
        failure = ""
    except Exception as e:  # the scenario's configuration 1 may have no taut equilibrium on this robot
        calibrated, failure = {}, str(e)
    rows = "".join(f"<tr><td>{html.escape(label)}</td><td>{_outcome(stated.get(label))}</td>"
                   f"<td>{_outcome(calibrated.get(label))}</td></tr>" for label in LABELS)
    for who, runs in (("3J3C prototype", stated), ("3J3C prototype, calibrated", calibrated)):
        ctc, pctc = runs.get(LABELS[1]), runs.get(LABELS[3])
        if ctc is not None:
            findings.add("seed 001", "Fig. 21", f"{who}: the CTC from configuration 1 to 3 becomes unstable (the "
                         "tensions saturate)", True, _unstable(ctc), fact(), anchor=ANCHOR,
                         paper_text="yes: 'instability arises, leading to cable tensions reaching saturation'",
                         ours_text=_outcome(ctc), note="the scenario's configurations (end-effector points), chosen on "
                         "the stated preset's map", explained=None if _unstable(ctc) else
                         "the configurations are ours (Fig. 17 gives no numbers)")
        if pctc is not None:
            findings.add("seed 001", "Fig. 23", f"{who}: the PCTC on 1 -> 3 -> 4 -> 1 -> 2 stays stable", True,
                         not _unstable(pctc), fact(), anchor=ANCHOR, paper_text="yes: 'the control remains stable'",
                         ours_text=_outcome(pctc), note="the scenario's configurations and timings (Fig. 23's)",
                         explained=None if not _unstable(pctc) else "the configurations are ours (Fig. 17 gives no "
                         "numbers)")
    return ("<h4 id='real-plant-calibrated'>Seed 001 §5.2 on the calibrated prototype</h4>"
            "<p>The runs of <code>examples/seed001-fig20-23-3j3c.toml</code> (its plant: rigid cables, no dry friction, "
            "19-bit joint encoders with the 30 Hz velocity filter, 1 kHz control) on the stated preset and on "
            "<code>3j3c-prototype-calibrated</code>, with the same end-effector targets and configuration 1 from the "
            "same reduced angles (35, -30) deg. These configurations were chosen on the stated preset's map; Fig. 17 "
            "gives no numbers, so on the calibrated robot they are the same points, not re-chosen.</p>"
            + (f"<p>The calibrated runs could not start: {html.escape(failure)}</p>" if failure else "")
            + "<table><tr><th>run</th><th>3j3c-prototype (stated)</th><th>3j3c-prototype-calibrated</th></tr>"
            f"{rows}</table>")


def _mm(v: tuple[float, float] | None) -> str:
    return "stopped" if v is None else f"{v[0]:.2f} / {v[1]:.2f}"


def _seed001_effects(findings: Findings, quick: bool) -> str:
    laws = ("CTC",) if quick else ("CTC", "PCTC")
    only = ("ideal plant", "1 kHz sampling", "motor dry friction", "all together") if quick else None
    out = seed001.experiment_effects(seed001.CALIBRATED_PRESET, laws=laws, only=only)
    rows, effects, paper = out["rows"], out["effects"], out["paper"]
    body = []
    for name, e in effects.items():
        if name in rows:
            cells = "".join(f"<td>{_mm(rows[name][law])}</td>" for law in laws)
        elif not e["modelled"]:
            cells = "".join("<td>not in the plant</td>" for _ in laws)
        else:
            cells = "".join("<td>not run in the quick report</td>" for _ in laws)
        body.append(f"<tr><td>{html.escape(name)}</td>{cells}<td>{html.escape(e['source'])}</td></tr>")
    body.append("<tr><td><b>seed 001, experiment</b></td>" + "".join(f"<td>{paper[law][0]:.1f} / {paper[law][1]:.1f}</td>"
                                                                     for law in laws) + "<td>§5.2 (Figs. 20, 22)</td></tr>")
    notes = []
    for law in laws:
        ideal, every = rows["ideal plant"][law], rows["all together"][law]
        alone = {n: r[law] for n, r in rows.items() if n not in ("ideal plant", "all together") and r[law] is not None}
        if ideal is None or every is None or not alone:
            notes.append(f"{law}: a run stopped, no ablation.")
            continue
        biggest = max(alone, key=lambda n: alone[n][0])
        shares = ", ".join(f"{n} {alone[n][0] - ideal[0]:+.2f} mm" for n in alone)
        left = paper[law][0] - every[0]
        notes.append(
            f"{law}: the ideal plant tracks within {ideal[0]:.3f} mm on average; each effect alone adds to the mean "
            f"error {shares}; the largest, {biggest}, gives {alone[biggest][0]:.2f} mm against the paper's "
            f"{paper[law][0]:.1f} mm; all together {every[0]:.2f} mm, "
            + (f"which leaves {left:.2f} mm of the paper's mean unexplained" if left > 0.05 else
               f"{-left:.2f} mm more than the paper's: the assumed motor friction (seed 003's geared motors) is most "
               "likely larger than the prototype's gearless ones" if left < -0.05 else "the paper's within its "
               "printed precision") + ".")
        findings.add("seed 001", "§5.2", f"{law} from configuration 1 to 2 on the calibrated prototype with what a real "
                     "robot adds (1 kHz, encoders, elastic cables, motor dry friction): mean and maximum end-effector "
                     "error [mm]", paper[law], every, _EE_TOLERANCE, anchor="real-plant-seed001", unit="mm",
                     paper_text=f"{paper[law][0]:.1f} / {paper[law][1]:.1f} mm (experiment)",
                     ours_text=f"{every[0]:.2f} / {every[1]:.2f} mm (simulation)",
                     explained="the cables' stiffness and the motors' dry friction are seed 003's 3-X robot's "
                     "(assumed: the prototype's are not identified); no sensor noise beyond quantisation and no control "
                     "delay in the plant; omega = 10 is ours",
                     note="each effect alone in the section's table")
    return ("<h4 id='real-plant-seed001'>Seed 001 §5.2: what a real robot adds to the end-effector error</h4>"
            "<p>The runs from configuration 1 to 2 (Fig. 20: CTC, Fig. 22: PCTC) on the calibrated prototype, first on "
            "an ideal plant, then with each effect alone, then with all of them: the mean / maximum end-effector "
            "error [mm] (the distance from (x, y) to (x_d, y_d) over the run). Every parameter is stated with its "
            "source; none is tuned to the papers' errors."
            + (" The quick report runs the CTC and four rows; the full report all of them." if quick else "") + "</p>"
            "<table><tr><th>plant</th>" + "".join(f"<th>{law} [mm]</th>" for law in laws) + "<th>parameters</th></tr>"
            + "".join(body) + "</table><p>" + " ".join(notes) + "</p>")


def _seed003_effects(findings: Findings, quick: bool, test_runs: list[Run]) -> str:
    test1 = next((r for r in test_runs if r.label == seed003.SEC7_TEST), None)
    out = seed003.sec7_effects(all_together=test1, elastic_alone=not quick)
    if out is None:
        return ""
    rows, sources, (p_est, p_track) = out["rows"], out["sources"], out["paper"]
    body = "".join(f"<tr><td>{html.escape(n)}</td><td>" + ("stopped" if v is None else f"{v[0]:.2f}") + "</td><td>"
                   + ("stopped" if v is None else f"{v[1]:.2f}") + f"</td><td>{html.escape(sources[n])}</td></tr>"
                   for n, v in rows.items())
    if quick:
        body += ("<tr><td>cable elasticity</td><td colspan='2'>not run in the quick report (a 9.1e-6 s RK4 step)"
                 "</td><td>Table 2's cable model 2</td></tr>")
    body += ("<tr><td>sensor noise, control delay</td><td colspan='2'>not in the plant</td><td>the motor encoders' "
             "quantisation is their only error; the controller acts within its period</td></tr>")
    body += (f"<tr><td><b>seed 003, experiment</b></td><td>{p_est:.2f}</td><td>{p_track:.2f}</td><td>§7, test 1 "
             "(alpha_IP from the camera)</td></tr>")
    every = rows.get("all together")
    if every is not None:
        findings.add("seed 003", "§7", "joint CTC test 1 on the plant with the identified friction, elastic cables and "
                     "motor encoders: estimation and tracking errors e_alpha, e [deg]", (p_est, p_track), every,
                     printed(2, "printed to 0.01 deg"), anchor="real-plant-seed003", unit="deg",
                     explained="the trajectory's timing and the encoders' resolution are ours (not stated); the "
                     "paper's e_alpha is against the camera's alpha_IP, ours against the true alpha; no sensor noise "
                     "or control delay in the plant", note="each effect alone in the section's table")
    ideal = rows.get("ideal plant")
    note = ""
    if every is not None and ideal is not None:
        alone = {n: v for n, v in rows.items() if n not in ("ideal plant", "all together") and v is not None}
        biggest = max(alone, key=lambda n: alone[n][0]) if alone else None
        note = (f"<p>e_alpha: {ideal[0]:.2f} deg on the ideal plant, {every[0]:.2f} deg with everything (the paper "
                f"{p_est:.2f}); " + (f"the largest single effect is {biggest} ({alone[biggest][0]:.2f} deg). " if biggest
                                     else "")
                + f"e: {ideal[1]:.2f} deg ideal, {every[1]:.2f} deg with everything (the paper {p_track:.2f}).</p>")
    return ("<h4 id='real-plant-seed003'>Seed 003 §7: what the real robot adds to the estimation and tracking errors</h4>"
            "<p>Test 1 of <code>examples/seed003-sec7-3x-joint-ctc.toml</code> (joint CTC, alpha estimated from the "
            "motor encoders by Eq. 35 without elasticity, no friction compensation): e_alpha = mean |alpha - "
            "alpha_hat|, e = mean |alpha_d - alpha_hat| [deg].</p>"
            "<table><tr><th>plant</th><th>e_alpha [deg]</th><th>e [deg]</th><th>parameters</th></tr>"
            + body + "</table>" + note)


def real_plant_section(findings: Findings, runs_by_name: dict[str, list[Run]], quick: bool = False) -> str:
    """The HTML of the experiments on the calibrated prototype and of the ablations (a part of the
    simulation section); its rows of the summary go to ``findings``."""
    return ("<h3 id='real-plant'>The experiments on the calibrated robot and on a real robot's plant</h3>"
            + _calibrated_runs(findings, runs_by_name.get("seed001-fig20-23-3j3c", []))
            + _seed001_effects(findings, quick)
            + _seed003_effects(findings, quick, runs_by_name.get("seed003-sec7-3x-joint-ctc", [])))


__all__ = ["real_plant_section"]
