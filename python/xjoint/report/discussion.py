"""Discussion section of the report: where our results disagree with the papers, what was tried
and the best explanation we could test, each computed when the report is written (the studies in
:mod:`xjoint.papers.seed000`, drawn by :mod:`xjoint.report.figures`). The third disagreement (seed 003
Fig. 8, cable model 2 against model 1) is discussed in the identification section, which holds
the fits it needs."""

from __future__ import annotations

import os

from ..papers import seed000
from ._output import save_figure
from .document import Findings, fact
from .figures import cobot_steps_figure, contact_spikes_figure


def _spike_part(folder: str, findings: Findings) -> str:
    rows = seed000.contact_spike_study()
    save_figure(contact_spikes_figure(rows), os.path.join(folder, "discussion-contact-spike.png"), dpi=110)
    by = {(r["law"], r["setting"]): r for r in rows}
    base = {law: next(r for r in rows if r["law"] == law) for law in seed000.WALL_SCENARIOS}
    same = {law: by[(law, "first move to x = -0.25 m in 1 s")] for law in seed000.WALL_SCENARIOS}
    ratios = [by[("admittance", s)]["spike"] / by[("PHFMC", s)]["spike"]
              for (law, s) in by if law == "PHFMC" and "duration" in by[(law, s)]]
    md = [r["spike"] for r in rows if r["setting"].startswith("M_d")] + [base["admittance"]["spike"]]
    walls = {law: [r for r in rows if r["law"] == law and r["setting"].startswith("wall")] for law in seed000.WALL_SCENARIOS}
    ph, ad = base["PHFMC"], base["admittance"]
    per_speed = [r["spike"] / r["speed"] for r in rows if "duration" in r]
    wall_text = ", ".join(f"{r['spike']:.1f} N at {r['setting'][15:]}" for r in walls["PHFMC"])
    findings.add("seed 000", "Figs. 11-12", "contact with the wall: the admittance makes it with less impact than PHFMC",
                 True, bool(ad["spike"] < ph["spike"]), fact("ours: the admittance's contact force spike the lower"),
                 anchor="discussion-spike", paper_text="less impact (force and tensions)",
                 ours_text=f"spike {ad['spike']:.1f} N (admittance) vs {ph['spike']:.1f} N (PHFMC); with the same approach "
                 f"{same['admittance']['spike']:.1f} vs {same['PHFMC']['spike']:.1f} N",
                 explained="in our plant the spike is set by the approach speed (assumed paths), not by the law")
    table = "".join(
        f"<tr><td>{r['law']}</td><td>{r['setting']}</td><td>{r['speed']:.3f}</td><td>{r['spike']:.1f}</td>"
        f"<td>{r['tension_swing']:.1f}</td></tr>" for r in rows)
    return (
        "<h3 id='discussion-spike'>The contact spike: admittance against PHFMC (seed 000 Figs. 11-12)</h3>"
        "<p>Seed 000 §V-C1: 'there is less impact on the tendon tensions and the force applied to the EE when the "
        "robot makes or breaks contact with the wall, compared to the PHFMC', because PHFMC switches from PCTC and "
        f"the admittance does not. Our scenarios give the opposite: {ad['spike']:.1f} N for the admittance against "
        f"{ph['spike']:.1f} N for PHFMC at the first contact (breaking contact gives no spike in either). What was "
        f"tried (3 s runs of the two scenario files, one change at a time): the end effector meets the wall at "
        f"{ad['speed']:.3f} m/s under the admittance and {ph['speed']:.3f} m/s under PHFMC, because the admittance's "
        f"reference must go {100 * abs(ad['x_first'] - ad['wall']):.0f} cm behind the wall to press with K_d times "
        f"that (the paper's 3 N) where the contact supervisor's goes {100 * abs(ph['x_first'] - ph['wall']):.0f} cm, in "
        f"{ad['t_first']:g} and {ph['t_first']:g} s (assumed paths). "
        f"Given the same first move (to x = -0.25 m, {100 * abs(-0.25 - ad['wall']):.0f} cm behind the wall) the spikes are "
        f"{same['admittance']['spike']:.1f} and {same['PHFMC']['spike']:.1f} N, and over approach durations of 1-3 s "
        f"their ratio stays within {min(ratios):.2f}-{max(ratios):.2f}; the spike is nearly proportional to the speed "
        f"(spike / speed within {min(per_speed):.0f}-{max(per_speed):.0f} N s/m over those runs), "
        f"and M_d (0.5-5) moves it by {max(md) - min(md):.1f} N only; the wall's stiffness sets it "
        f"(PHFMC: {wall_text}, "
        f"{ph['spike']:.1f} N at 1e5). Best explanation: in our plant the spike is the passive impact of the robot's "
        "inertia on a stiff wall, before either law can act on a force measured through a "
        "30 Hz filter; the law does not set it, the approach speed does, and that speed is an assumption of our "
        "scenarios (seed 000 gives neither the wall's stiffness nor the approach). The tension swing after contact "
        f"is {same['admittance']['tension_swing']:.1f} N (admittance) against {same['PHFMC']['tension_swing']:.1f} N "
        "(PHFMC) for the same first move, and about equal for slower approaches: nor do we see PHFMC's switch "
        "disturb the tensions more. The paper's observation may come from its real switching (untested) (a contact detected "
        "late, the integral terms of the PHFMC starting from zero on a real sensor), which our supervisor, "
        "switching at a 0.5 N threshold on a clean contact, does not reproduce.</p>"
        "<img src='discussion-contact-spike.png' alt='The wall force at the first contact (left) and the tension swing "
        "after it (right) against the end effector&#x27;s speed towards the wall, PHFMC and admittance, for several "
        "approach durations, wall stiffnesses and M_d'>"
        "<table><tr><th>law</th><th>what was changed</th><th>speed at contact [m/s]</th><th>spike [N]</th>"
        f"<th>tension swing [N]</th></tr>{table}</table>"
    )


def _oscillation_part(folder: str, findings: Findings) -> str:
    study = seed000.cobot_oscillation_study()
    save_figure(cobot_steps_figure(study["steps"]), os.path.join(folder, "discussion-cobot-oscillation.png"), dpi=110)
    rows = study["rows"]
    low, mid = rows[0], rows[1]
    findings.add("seed 000", "Figs. 15-17", "cobot: with low damping (D_d = 5) the end effector oscillates in the hand, "
                 "on the scenario's hand path", True, bool(low["path_gap_mm"] > mid["path_gap_mm"] + 1.0),
                 fact("ours: with D_d = 5 the end effector strays over 1 mm further from the hand than with D_d = 40 "
                      "(our threshold)"), anchor="discussion-cobot",
                 paper_text="oscillates significantly with D_d = 5, not with 40 or 100",
                 ours_text=f"on our assumed smooth hand path no oscillation (within {low['path_gap_mm']:.1f} mm of the "
                 f"hand); a 2 cm hand move in 0.15 s: overshoot {low['overshoot_mm']:.1f} mm, {low['swings']} half-swings "
                 f"(D_d = {low['d_d']:g}) vs {mid['overshoot_mm']:.1f} mm, {mid['swings']} (D_d = {mid['d_d']:g})",
                 explained="the hand's motion and its stiffness are not given: our smooth hand path does not excite the "
                 "oscillation, a quick hand move does (the section)")
    table = "".join(
        f"<tr><td>{r['d_d']:g}</td><td>{r['zeta']:.2f}</td><td>{r['path_gap_mm']:.1f}</td><td>{r['overshoot_mm']:.1f}"
        f"</td><td>{r['swings']}</td><td>{r['overshoot_mm_stiff']:.1f}</td><td>{r['swings_stiff']}</td></tr>"
        for r in rows)
    return (
        "<h3 id='discussion-cobot'>The cobot's oscillation at low damping (seed 000 Figs. 15-17)</h3>"
        "<p>Seed 000: with D_d = 5 'the EE motion oscillates significantly in the user hand', less with 40 and 100. "
        f"Our Figs. 15-17 runs show no oscillation: with D_d = {low['d_d']:g} the end effector stays within "
        f"{low['path_gap_mm']:.1f} mm of the hand's anchor. What was tried: the hand is our assumption (a "
        f"spring-damper of {study['hand_k']:g} N/m and {study['hand_c']:g} N s/m on a path of quintic moves of a few "
        "seconds, scenario file). On the end effector "
        f"the admittance and the hand make M_d s^2 + (D_d + c_hand) s + k_hand, whose damping ratio is "
        f"{low['zeta']:.2f} for D_d = {low['d_d']:g}: underdamped, ringing near "
        f"sqrt(k_hand / M_d) / 2 pi = {study['f_n']:.1f} Hz, which a smooth move of seconds hardly excites. Moving "
        f"the hand's anchor {100 * study['jerk_m']:g} cm in {study['jerk_s']:g} s and holding it, "
        f"D_d = {low['d_d']:g} overshoots by {low['overshoot_mm']:.1f} mm with "
        f"{low['swings']} half-swings above 0.2 mm, D_d = {mid['d_d']:g} by {mid['overshoot_mm']:.1f} mm: the "
        "paper's trend appears. Best explanation: the oscillation is there in our closed loop, and our assumed "
        f"hand path, smoother than a person's hand, does not excite it; a stiffer grip ({study['stiff_hand']:g} N/m, right-hand "
        f"columns) makes it larger; with that grip even D_d = {rows[-1]['d_d']:g} swings "
        f"({rows[-1]['overshoot_mm_stiff']:.1f} mm, {rows[-1]['swings_stiff']} half-swings), where the ideal "
        "admittance on the hand would not: there the robot's own loop (PCTC, omega = 12) rings. The paper gives "
        "neither the user's motion nor the grip.</p>"
        "<table><tr><th>D_d [N s/m]</th><th>damping ratio on the hand</th><th>largest |EE - hand| on the scenario's "
        "path [mm]</th><th>overshoot after a quick 2 cm move [mm]</th><th>half-swings > 0.2 mm</th>"
        f"<th>same, hand 1000 N/m [mm]</th><th>half-swings</th></tr>{table}</table>"
        "<img src='discussion-cobot-oscillation.png' alt='The cobot&#x27;s end effector when the hand&#x27;s anchor "
        "moves 2 cm in 0.15 s, for D_d = 5, 40 and 100 (seed 000 Figs. 15-17: the low damping oscillates)'>"
    )


def discussion_section(folder: str, findings: Findings | None = None, identification: bool = True) -> str:
    """Writes the discussion's figures into ``folder`` and returns its HTML; its rows of the
    summary go to ``findings``; ``identification``: the report has the identification section
    (where the third disagreement is discussed)."""
    findings = Findings() if findings is None else findings
    third = ("Discussed in the identification section, beside the fits it needs: <a href='#alpha-hat-discussion'>"
             "alpha_hat with the identified cable models</a>." if identification else
             "Not discussed in this report: its identification run stopped early.")
    return (
        "<section id='discussion'><h2>Discussion: where we disagree with the papers</h2>"
        "<p>Each disagreement below is computed again when the report is written: what the paper says, what we "
        "get, what was changed to find out why, and the best explanation those runs support. The runs are the "
        "scenario files of <code>examples/</code> with one setting changed at a time "
        "(<code>xjoint.papers.seed000.contact_spike_study</code>, <code>cobot_oscillation_study</code>).</p>"
        + _spike_part(folder, findings) + _oscillation_part(folder, findings)
        + f"<h3>Cable model 2 against model 1 for alpha_hat (seed 003 Fig. 8)</h3><p>{third}</p></section>"
    )


__all__ = ["discussion_section"]
