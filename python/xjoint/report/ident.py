"""Identification section of the report (seed 003 §5, Tables 1-2, Figs. 4-8): the friction and
cable stiffness identified from a simulated run of the identification trajectory, beside the
paper's values and the parameters the simulated plant really has, and the joint angles from
the motor encoders with the identified cable models. Computed by :mod:`xjoint.papers.seed003`,
drawn by :func:`xjoint.plots.identification_figure` and :func:`xjoint.report.figures.tension_error_figure`."""

from __future__ import annotations

import os

import numpy as np

from .. import ident
from ..papers import seed003
from ..papers.seed003 import CAMERA_NOISE_DEG, IDENTIFICATION_SCENARIO, PAPER_TABLE1, PAPER_TABLE2
from ..plots import identification_figure
from ..robot import Robot
from ..sim import SimResult
from ._output import save_figure
from .document import Findings, fact, own, printed
from .figures import tension_error_figure


def _cell(res: ident.Identification, name: str) -> str:
    i = res.names.index(name)
    return f"{res.values[i]:.4g} ({res.relative_sigma[i]:.1f} %)"


def ident_section(folder: str, robot: Robot, result: SimResult, findings: Findings | None = None) -> str:
    """Identifies the 3-X robot from ``result`` (a run of examples/seed003-sec5-identification.toml)
    with a perfect camera and with 1 deg of camera noise; writes a figure into ``folder``; its
    rows of the summary go to ``findings``."""
    findings = Findings() if findings is None else findings
    truth = seed003.plant_parameters(robot)
    truth_fs, truth_k, truth_lam, truth_ca = truth["f_s"], truth["k"], truth["lambda"], truth["c_a"]
    nc = robot.n_cables
    done = seed003.identify_run(robot, result)
    fits, measured, errors = done["fits"], done["measured"], done["errors"]
    heads = "".join(f"<th>xjoint, camera noise {n:g} deg</th>" for n in CAMERA_NOISE_DEG)
    rows1 = []
    for j in range(nc):
        name = f"f_s({j + 1})"
        ours = "".join(f"<td>{_cell(fits[n][2], name)} / {_cell(fits[n][1], name)}</td>" for n in CAMERA_NOISE_DEG)
        rows1.append(f"<tr><td>{name} [N]</td><td>{PAPER_TABLE1['f_s'][0][j]:g} / {PAPER_TABLE1['f_s'][1][j]:g}</td>"
                     f"<td>{truth_fs[j]:g}</td>{ours}</tr>")
    for key, unit in (("k", "N/m"), ("c_a", "N s/m")):
        for j in range(nc):
            name = f"{key}({j + 1})"
            ours = "".join(f"<td>{_cell(fits[n][2], name)}</td>" for n in CAMERA_NOISE_DEG)
            plant = "(model 2)" if key == "k" else f"{truth_ca[j]:g}"
            rows1.append(f"<tr><td>{name} [{unit}]</td><td>{PAPER_TABLE1[key][j]:g}</td><td>{plant}</td>{ours}</tr>")
    rows2 = []
    for key, unit, values in (("k", "N/m", truth_k), ("lambda", "1/m", truth_lam), ("c_a", "N s/m", truth_ca)):
        for j in range(nc):
            name = f"{key}({j + 1})"
            ours = "".join(f"<td>{_cell(fits[n][3], name)}</td>" for n in CAMERA_NOISE_DEG)
            rows2.append(f"<tr><td>{name} [{unit}]</td><td>{PAPER_TABLE2[key][j]:g}</td><td>{values[j]:g}</td>{ours}</tr>")
    # figure: seed 003 Figs. 4, 5 and 7 for the noisy camera
    noisy_camera = CAMERA_NOISE_DEG[-1]
    gm, grf, gr, lin, var = done["reconstructions"][noisy_camera]
    fig = identification_figure(fits[noisy_camera][0], (gm, grf, gr), lin, var,
                                title=f"seed 003 Fig. 4 style, camera noise {noisy_camera:g} deg")
    fig.axes[1].set_title("Fig. 5 style: constant stiffness", fontsize=9)
    fig.axes[2].set_title("Fig. 7 style: stiffness growing with tension", fontsize=9)
    save_figure(fig, os.path.join(folder, "ident-3x.png"), dpi=110)
    # seed 003 Fig. 6: the constant-stiffness model's tension error grows with the tension
    lin_forces, lin_model = done["reconstructions"][noisy_camera][3]
    var_forces, var_model = done["reconstructions"][noisy_camera][4]
    by_t = seed003.tension_error_by_tension(lin_forces, lin_model)
    by_t2 = seed003.tension_error_by_tension(var_forces, var_model)
    fig6 = "ident-3x-fig6.png"
    save_figure(tension_error_figure(lin_forces, lin_model, var_model, [c.color for c in robot.cables]),
                os.path.join(folder, fig6), dpi=110)
    lo, hi = by_t["t_mid_low"], by_t["t_mid_high"]
    findings.add("seed 003", "Fig. 6", "tension reconstruction error of the constant-stiffness model against the "
                 "tension: grows at high tension (hence model 2)", True,
                 bool(by_t["high"] > 1.5 * by_t["mid"] and by_t2["high"] < by_t["high"]),
                 own(0.0, "our plant's cables follow model 2, so a constant k must fail at high tension; ours: the top "
                     "tenth's error over 1.5 x the middle half's, model 2 below it"), anchor="identification",
                 paper_text="grows at high tension (hence model 2)",
                 ours_text=f"mean |error| {by_t['mid']:.2f} N for the middle half of the tensions ({lo:.0f}-{hi:.0f} N), "
                 f"{by_t['high']:.2f} N above {by_t['t_high']:.0f} N (model 2: {by_t2['mid']:.2f}, {by_t2['high']:.2f} N)",
                 note=f"camera noise {noisy_camera:g} deg")
    fig6_text = (f"<p>Seed 003 Fig. 6: the constant-stiffness model's tension error against the tension (from the "
                 f"forces), all cables: mean |error| {by_t['low']:.2f} N over the lowest tenth of the tensions (below "
                 f"{by_t['t_low']:.0f} N), {by_t['mid']:.2f} N over the middle half ({lo:.0f}-{hi:.0f} N), "
                 f"{by_t['high']:.2f} N over the highest tenth (above {by_t['t_high']:.0f} N); with model 2 "
                 f"{by_t2['low']:.2f}, {by_t2['mid']:.2f} and {by_t2['high']:.2f} N. A constant k fitted to the run is "
                 "right in the middle and wrong at both ends, most at high tension, as the paper says.</p>"
                 f"<img src='{fig6}' alt='Tension reconstruction error against the tension, constant stiffness and "
                 "model 2, per cable in its colour (seed 003 Fig. 6)'>")
    recovered = seed003.recovery(robot, fits)
    recovery = [f"camera noise {noise:g} deg: f_s {rel['f_s']:.1f} % (friction-alone fit; {rel['f_s_joint']:.1f} % "
                f"from the joint fit with constant stiffness), k {rel['k']:.1f} %, lambda {rel['lambda']:.1f} %, "
                f"c_a {rel['c_a']:.1f} %" for noise, rel in recovered.items()]
    exact, noisy = recovered[CAMERA_NOISE_DEG[0]], recovered[CAMERA_NOISE_DEG[-1]]
    for item, key, what in (("Table 1", "f_s", "motor dry friction f_s, friction-alone fit (rigid cables, Eqs. 46-47)"),
                            ("Table 2", "k", "cable stiffness k of model 2 (Eqs. 54-57)"),
                            ("Table 2", "lambda", "tension dependence lambda of model 2")):
        findings.add("seed 003", item, f"identification of the {what}: the method on a simulated plant with the "
                     "paper's values: largest error against the plant [%]", 0.0, exact[key],
                     own(5.0, "the method recovers the plant it is given within 5 % with an exact camera (our threshold)"),
                     anchor="identification", unit="%", digits=1, paper_text="0 (the paper's values are the plant's)",
                     ours_text=f"{exact[key]:.1f} % (exact camera), {noisy[key]:.1f} % ({CAMERA_NOISE_DEG[-1]:g} deg noise)",
                     note=(f"1 deg of camera noise biases it by {noisy[key]:.0f} % (errors in variables, see the section); "
                           if noisy[key] > 10.0 else "") + "the trajectory's timing and the filter are assumptions")
    # Table 1's two f_s columns: the joint fit with a constant stiffness (Eqs. 44-45) against friction alone
    paper_joint, paper_alone = (np.asarray(v) for v in PAPER_TABLE1["f_s"])
    paper_gap = float(100 * np.max(np.abs(paper_joint - paper_alone) / paper_alone))
    ours_gap = {n: float(100 * np.max(np.abs(fits[n][2].group("f_s") - fits[n][1].group("f_s")) / fits[n][1].group("f_s")))
                for n in CAMERA_NOISE_DEG}
    findings.add("seed 003", "Table 1", "f_s from the joint fit with constant cable stiffness (Eqs. 44-45) against "
                 "the friction-alone fit (Eqs. 46-47): 'similar' (§5.3)", True, bool(ours_gap[CAMERA_NOISE_DEG[0]] < 5.0),
                 fact(f"ours: within 5 % of each other (our threshold); the paper's two columns are within {paper_gap:.1f} %"),
                 anchor="identification", paper_text=f"similar: within {paper_gap:.1f} % (Table 1's columns)",
                 ours_text=f"within {ours_gap[CAMERA_NOISE_DEG[0]]:.1f} % (exact camera), "
                 f"{ours_gap[CAMERA_NOISE_DEG[-1]]:.1f} % ({CAMERA_NOISE_DEG[-1]:g} deg noise); the joint fit is "
                 f"{exact['f_s_joint']:.1f} % ({noisy['f_s_joint']:.1f} %) off the plant",
                 note="our plant's cables follow model 2, so the constant-stiffness model is the wrong one and biases its "
                 "f_s (the friction-alone fit is the row above)")
    # seed 003 §5.3-5.4: the mean reconstruction errors, the paper's robot against our simulated plant
    noisy_errors = next(e for e in errors if e[0] == noisy_camera)
    ideal = (f"ideal plant: ours is the model being identified (its friction and cable model 2 exactly), with "
             f"{noisy_camera:g} deg of camera noise; the paper's is the real robot")
    findings.add("seed 003", "§5.3", "mean torque reconstruction error Z f against the model, with and without the "
                 "friction [N m]", seed003.PAPER_TORQUE_ERROR, noisy_errors[1:3], printed(2, "printed to 0.01"),
                 anchor="identification", unit="N m", digits=3,
                 paper_text=f"{seed003.PAPER_TORQUE_ERROR[0]:.2f}, {seed003.PAPER_TORQUE_ERROR[1]:.2f} "
                 "(printed 'Nm rad^-1')", explained=ideal, note="the friction-alone fit (Eqs. 46-47)")
    findings.add("seed 003", "§5.4", "mean tension reconstruction error, constant stiffness and model 2 [N]",
                 seed003.PAPER_TENSION_ERROR, noisy_errors[3:5], printed(2, "printed to 0.01 N"),
                 anchor="identification", unit="N", explained=ideal, note="Eqs. 43-45 and 54-57")
    # seed 003 §5.5, Fig. 8: alpha from the motor encoders, the elongations predicted by Eq. 58 from the
    # forces with the models just identified (c_a = 3000 N s/m for all, §5.3), against the camera
    rec_rows = []
    estimates = seed003.encoder_estimates(robot, result, measured[noisy_camera], fits[noisy_camera])
    for label, e33, t33, e35, t35 in estimates:
        p33, p35 = (f"{v:.2f}" for v in seed003.PAPER_FIG8[label]) if label in seed003.PAPER_FIG8 else ("-", "-")
        if label in seed003.PAPER_FIG8:
            w33, w35 = seed003.PAPER_FIG8[label]
            findings.add("seed 003", "Fig. 8", f"mean |alpha_hat - alpha_camera| from the motor encoders, {label}: "
                         "Eq. 33, Eq. 35 [deg]", (w33, w35), (e33, e35), printed(2, "printed to 0.01 deg"),
                         anchor="identification", unit="deg",
                         explained="a simulated plant with 1 deg of camera noise replaces the prototype and its camera")
        rec_rows.append(f"<tr><td>{label}</td><td>{e33:.2f} (true {t33:.2f})</td><td>{p33}</td>"
                        f"<td>{e35:.2f} (true {t35:.2f})</td><td>{p35}</td></tr>")
    by_model = {label: e35 for label, _, _, e35, _ in estimates}
    one, two = "model 1 (k of Table 1 style, lambda = 0)", "model 2 (k, lambda of Table 2 style)"
    if one in by_model and two in by_model:
        paper_better = seed003.PAPER_FIG8[two][1] < seed003.PAPER_FIG8[one][1]
        ours_better = by_model[two] < by_model[one]
        findings.add("seed 003", "Fig. 8", "is cable model 2 better than model 1 for alpha_hat (Eq. 35)?",
                     bool(paper_better), bool(ours_better), fact(), anchor="identification",
                     paper_text=f"{'yes' if paper_better else 'no'} ({seed003.PAPER_FIG8[two][1]:.2f} vs "
                     f"{seed003.PAPER_FIG8[one][1]:.2f})",
                     ours_text=f"{'yes' if ours_better else 'no'} ({by_model[two]:.2f} vs {by_model[one]:.2f})",
                     explained="Eq. 58 takes the stiffness at the motor force, our plant stretches its cables by the "
                     "cable tension; taken at the tension, model 2 follows the plant (the section's discussion)")
    # why model 2 is no better here: the same estimate with the exact camera's fits (model 2 within 1 % of the plant)
    exact_camera = CAMERA_NOISE_DEG[0]
    exact_est = {label: e35 for label, _, _, e35, _ in
                 seed003.encoder_estimates(robot, result, measured[noisy_camera], fits[exact_camera])}
    at_tension = "model 2, stiffness at t_c instead of f in Eq. 58"
    discussion = ""
    k_over_l = [k / lam for k, lam in zip(truth_k, truth_lam)]
    stiff_err = [100 * lam * f / k for k, lam, f in zip(truth_k, truth_lam, truth_fs)]
    if one in by_model and two in by_model:
        discussion = (
            "<h4 id='alpha-hat-discussion'>Discussion: cable model 2 is no better than model 1 here</h4>"
            f"<p>Seed 003 Fig. 8 finds model 2 better for alpha_hat by Eq. 35 ({seed003.PAPER_FIG8[two][1]:.2f} against "
            f"{seed003.PAPER_FIG8[one][1]:.2f} deg); ours is {by_model[two]:.2f} against {by_model[one]:.2f} deg. "
            f"Tried: (1) the camera noise, which biases model 2's k and lambda by {noisy['k']:.0f} % and "
            f"{noisy['lambda']:.0f} %: with the exact camera's fits, model 2 within {exact['k']:.1f} % and "
            f"{exact['lambda']:.1f} % of the plant, the errors are {exact_est[two]:.2f} (model 2) against "
            f"{exact_est[one]:.2f} deg (model 1), "
            + ("model 2 still the worse, so the noisy fit is not the cause" if exact_est[two] >= exact_est[one] else
               "model 2 now the better, so the noisy fit is part of the cause")
            + "; (2) the argument of "
            "the stiffness in Eq. 58: our plant stretches its cables by the cable tension t_c = f - friction "
            "(Eq. 54), while Eq. 58 evaluates model 2's stiffness k + lambda t at the motor force f; with the "
            f"friction ({min(truth_fs):.0f}-{max(truth_fs):.0f} N) of the order of k / lambda "
            f"({min(k_over_l):.0f}-{max(k_over_l):.0f} N), the stiffness is then off by up to {max(stiff_err):.0f} % "
            "(lambda f_s / k, per cable), "
            f"and taken at t_c the error falls to {by_model.get(at_tension, float('nan')):.2f} deg "
            f"({exact_est.get(at_tension, float('nan')):.2f} with the exact fits). Model 1, a constant k fitted to "
            "the same run, averages that offset away. Best explanation: the difference comes from how the plant "
            "and the estimator read the stiffness (tension or motor force), which the paper does not state for "
            "its real cables; if the prototype's cables stretch with the motor force, Eq. 58 is right there and "
            "model 2 would win, as in the paper (untested: our plant has no such option).</p>")
    err_rows = "".join(f"<tr><td>{n:g}</td><td>{a:.3f}</td><td>{b:.3f}</td><td>{c:.2f}</td><td>{d:.2f}</td></tr>"
                       for n, a, b, c, d in errors)
    s0 = fits[CAMERA_NOISE_DEG[0]][0]
    return (
        "<section id='identification'><h2>Identification</h2>"
        "<p>Seed 003 §5: the run of <code>examples/seed003-sec5-identification.toml</code> (the identification "
        "trajectory of §5.2.2; its plant has the preset's friction, Table 1, and cable model 2: k and lambda of "
        "Table 2, c_a = 3000 N s/m of §5.3) gives the "
        "data: motor forces and 12-bit motor encoders at 500 Hz, joint angles from a 30 Hz camera, exact or with "
        f"Gaussian noise. <code>xjoint.ident.prepare</code>: 4th-order Butterworth at {seed003.CUTOFF_HZ:g} Hz forward and "
        f"backward, 31.25 Hz, central differences ({len(s0.t)} samples of the 3 + 4 equations); the elongations "
        "start from the straight pose. Cells: value "
        "(relative sigma of Eq. 50). The cutoff of Ref. [37] and the trajectory's timing are not in the paper: ours "
        "are assumptions.</p>"
        "<h3>Table 1 style: friction, constant cable stiffness (Eqs. 43-45) / friction alone (rigid cables)</h3>"
        f"<table border='1' cellpadding='3'><tr><th>parameter</th><th>seed 003 (experiment)</th>"
        f"<th>simulated plant</th>{heads}</tr>{''.join(rows1)}</table>"
        "<p>The simulated plant has cable model 2, so the constant stiffness has no true value: like the paper's, "
        "it comes out higher than the k of model 2, an average of k + lambda t over the run.</p>"
        "<h3>Table 2 style: stiffness growing with tension (Eqs. 54-57, f_s from the friction-alone fit)</h3>"
        f"<table border='1' cellpadding='3'><tr><th>parameter</th><th>seed 003 (experiment)</th>"
        f"<th>simulated plant</th>{heads}</tr>{''.join(rows2)}</table>"
        f"<p>Mean reconstruction errors (seed 003 §5.3-5.4: torques {seed003.PAPER_TORQUE_ERROR[0]:.2f} with friction and "
        f"{seed003.PAPER_TORQUE_ERROR[1]:.2f} without, printed in 'Nm rad^-1'; tensions {seed003.PAPER_TENSION_ERROR[0]:.2f} N "
        f"with constant stiffness and {seed003.PAPER_TENSION_ERROR[1]:.2f} N with model 2; the paper's robot against our "
        "ideal simulated plant):</p>"
        "<table border='1' cellpadding='3'><tr><th>camera noise [deg]</th><th>torque, with friction [N m]</th>"
        "<th>torque, without [N m]</th><th>tension, constant stiffness [N]</th><th>tension, model 2 [N]</th></tr>"
        f"{err_rows}</table>"
        f"<p>Largest error against the simulated plant: {'; '.join(recovery)}. With a perfect camera the "
        "friction comes out within a fraction of a percent and model 2 within a few percent (the 3 Hz low-pass "
        "and the differences leave a small bias). With camera noise the friction holds, but the stiffnesses, fed "
        "by elongations of a few millimetres that an angle error of 1 deg shifts by up to a millimetre, are "
        "biased beyond their relative sigma: the noise is in W as well as in Y (errors in variables), which "
        "Eq. 50 does not cover, and the x_c and x_c t_c columns of Eq. 57 are nearly collinear. The damping is "
        "badly identified, and pulled down by the noise, as on the paper's prototype.</p>"
        f"<img src='ident-3x.png' alt='Identification of the 3-X robot with {noisy_camera:g} deg of camera noise: the "
        "joint torques and cable tensions measured and rebuilt from the identified models (seed 003 Figs. 4, 5, 7)'>"
        + fig6_text +
        "<h3>Seed 003 §5.5 (Fig. 8): alpha from the motor encoders with the identified cable models</h3>"
        f"<p>Mean |alpha_hat - alpha_camera| [deg] over the run (camera noise {seed003.CAMERA_NOISE_DEG[-1]:g} deg; 'true': "
        "against the plant's alpha), the elongations predicted by Eq. 58 from the forces with the models fitted "
        "above and c_a = 3000 N s/m (§5.3); Eq. 33 solves the joints in turn from the blue, yellow and red "
        "cables, Eq. 35 takes all four by the pseudo-inverse (<code>ident.reconstruct_alpha</code>). Eq. 58 takes "
        "the stiffness at the motor force f; at the cable tension t_c = f - friction (last row, not in the paper) "
        "it follows the plant far better, the friction being of the order of k / lambda.</p>"
        "<table border='1' cellpadding='3'><tr><th>cable model</th><th>Eq. 33: xjoint</th><th>seed 003</th>"
        f"<th>Eq. 35: xjoint</th><th>seed 003</th></tr>{''.join(rec_rows)}</table>{discussion}</section>"
    )


__all__ = ["IDENTIFICATION_SCENARIO", "ident_section"]
