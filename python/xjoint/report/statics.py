"""Statics section of the report: the rest poses of every preset, the 3J3C prototype at rest
(seed 001 §5.1) and the 6J4C f_min sweep (seed 001 Figs. 3-4), computed by
:mod:`xjoint.papers.seed001` and drawn by :mod:`xjoint.report.figures`."""

from __future__ import annotations

import html
import os
from typing import Any

import numpy as np

from ..papers.seed001 import fmin_sweep_6j4c, rest_pose_3j3c_study
from ..robot import Robot, presets
from ..statics import rest_poses
from ._output import save_figure
from .document import Findings, fact, own, printed
from .figures import fmin_poses_figure, fmin_sweep_figure


def _fmt(v: np.ndarray, digits: int = 2) -> str:
    return "[" + ", ".join(f"{x:.{digits}f}" for x in np.atleast_1d(v)) + "]"


def _calibration_html(study: dict[str, Any]) -> str:
    """The calibrated prototype: the data, the two fitted parameters with their standard deviations and
    correlation, the residual, and where the values are kept."""
    fit = study["fit"]
    stated = {"base_angle": "0 deg (base bar horizontal, assumed)", "free_length": "46 mm (Table I)"}
    scale = {"base_angle": (180.0 / np.pi, "deg", 3), "free_length": (1000.0, "mm", 2)}
    rows = "".join(
        f"<tr><td>{k}</td><td>{stated[k]}</td><td>{scale[k][0] * v:.{scale[k][2]}f} {scale[k][1]}</td>"
        f"<td>{scale[k][0] * sd:.{scale[k][2] + 1}f} {scale[k][1]}</td></tr>"
        for k, v, sd in zip(fit.names, fit.values, fit.sigma))
    res = np.degrees(fit.residual)
    spare = ("" if fit.residual_noise is None else
             f" The residual alone (one spare angle) would put the noise at {np.degrees(fit.residual_noise):.3f} deg, "
             f"{fit.residual_noise / fit.noise:.1f} times the assumed one, and the standard deviations with it.")
    return (
        "<h4 id='3j3c-prototype-calibrated-fit'>The calibrated prototype (<code>3j3c-prototype-calibrated</code>)</h4>"
        "<p>Two parameters the paper does not state, identified from its measured rest pose: data, the three angles "
        f"of §5.1, {_fmt(study['paper_deg'], 1)} deg; model, the core's rest pose (no tension) of the stated preset "
        "with the two parameters changed; fit, SciPy's bounded least squares "
        "(<code>xjoint.ident.fit_rest_pose</code>, bounds: lean within +-10 deg, free length 30-80 mm), started "
        "from the stated values. With three angles for two parameters the covariance needs the angles' noise: "
        f"assumed {np.degrees(fit.noise):.3f} deg each, the printed precision (0.1 deg, a uniform rounding: "
        "0.1 / sqrt(12)); it is the linearisation at the solution, noise^2 (J^T J)^-1, J the rest pose's Jacobian "
        "(seed 003 Eq. 50 with J for W).</p>"
        "<table><tr><th>parameter</th><th>stated preset</th><th>fitted</th><th>standard deviation</th></tr>"
        f"{rows}</table>"
        f"<p>Correlation of the two: {fit.correlation[0, 1]:+.3f}; condition number of the scaled Jacobian "
        f"{fit.condition:.1f}. Residual (calibrated rest pose minus the paper's): {_fmt(res, 3)} deg, largest "
        f"{np.abs(res).max():.3f} deg.{spare} The values are kept in <code>robots/3j3c-prototype-calibrated.toml</code>, "
        "whose header names the data and the command that prints them (<code>python -c \"import "
        "xjoint.papers.seed001 as s; print(s.calibration_text())\"</code>); its test re-runs the fit. Every other "
        "value of the calibrated preset is the stated one's. The maps of Figs. 18-19 and the experiments of §5.2 are "
        "shown on both robots.</p>")


def statics_section(folder: str, findings: Findings | None = None) -> str:
    """Writes the statics figures and data into ``folder`` and returns the HTML section;
    its rows of the summary go to ``findings``."""
    findings = Findings() if findings is None else findings
    rows = []
    for name in presets():
        robot = Robot.preset(name)
        poses = rest_poses(robot)
        text = "<br>".join(
            f"{_fmt(np.degrees(p))} (smallest stiffness {robot.rest_pose_info(p).min_stiffness:.3f} N m/rad)" for p in poses
        )
        rows.append(f"<tr><td>{name}</td><td>{text}</td></tr>")
    study = rest_pose_3j3c_study()
    sens = "".join(f"<tr><td>{html.escape(k)}</td><td>{_fmt(v)}</td></tr>" for k, v in study["sensitivities"].items())
    cases = "".join(f"<tr><td>{html.escape(k)}</td><td>{_fmt(v)}</td></tr>" for k, v in study["cases"].items())
    ex = study["explanation"]
    fit = study["fit"]
    robot = Robot.preset("6j4c")
    sweep = fmin_sweep_6j4c(robot=robot)
    figures = ["statics-6j4c-angles.png", "statics-6j4c-poses.png"]
    save_figure(fmin_sweep_figure(sweep, robot), os.path.join(folder, figures[0]), dpi=130, svg=True)
    save_figure(fmin_poses_figure(sweep, robot), os.path.join(folder, figures[1]), dpi=130)
    header = "f_min," + ",".join(f"alpha{i + 1}_deg" for i in range(6)) + "," + ",".join(
        f"f_{c.name}" for c in robot.cables) + ",sigma_min,sigma_ratio,min_cable"
    data = np.column_stack([sweep["f_min"], np.degrees(sweep["alpha"]), sweep["tensions"], sweep["sigma_min"],
                            sweep["sigma_ratio"], sweep["min_cable"]])
    np.savetxt(os.path.join(folder, "statics-6j4c-sweep.csv"), data, delimiter=",", header=header, comments="", fmt="%.9g")
    first, last = np.degrees(sweep["alpha"][0]), np.degrees(sweep["alpha"][-1])
    drift = np.degrees(np.abs(sweep["alpha"][-1] - sweep["alpha"][-11]))
    gap = np.abs(np.asarray(study["difference_deg"])).max()
    findings.add("seed 001", "§5.1", "3J3C prototype rest pose [deg]", study["paper_deg"], study["ours_deg"],
                 printed(1, "printed to 0.1 deg"), anchor="3j3c-prototype-at-rest", unit="deg",
                 explained=f"a base lean and the springs' effective free length are not stated: fitted (the "
                 f"calibrated preset), a lean of {ex['base_lean_deg']:.2f} deg and {1000 * ex['free_length_m']:.1f} mm "
                 f"bring it within {np.abs(np.degrees(fit.residual)).max():.2f} deg",
                 note=f"the preset as stated, not tuned; up to {gap:.2f} deg off")
    findings.add("seed 001", "§5.1", "3J3C prototype, calibrated: rest pose [deg]", study["paper_deg"],
                 study["calibrated_deg"], own(0.1, "fitted to this pose (two parameters for three angles): a check of "
                                              "the fit and of the preset file, within 0.1 deg"),
                 anchor="3j3c-prototype-at-rest", unit="deg",
                 note=f"base lean {ex['base_lean_deg']:.3f} +- {np.degrees(fit.sigma[0]):.3f} deg, free length "
                 f"{1000 * ex['free_length_m']:.2f} +- {1000 * fit.sigma[1]:.2f} mm (1 sigma, noise "
                 f"{np.degrees(fit.noise):.3f} deg per angle assumed)")
    converges = drift.max() < 0.5 and sweep["sigma_ratio"][-1] < 0.1 * sweep["sigma_ratio"][0]
    findings.add("seed 001", "Figs. 3-4", "6J4C angles and rank of Z as f_min grows to 1000 N: the angles converge, "
                 "Z loses rank", True, bool(converges),
                 fact("ours: the last 100 N move the angles by under 0.5 deg, sigma_min / sigma_max falls tenfold"),
                 anchor="6j4c-equilibria-against-f-min", paper_text="angles converge; Z loses rank",
                 ours_text=f"last 100 N move the angles <= {drift.max():.2f} deg; sigma ratio "
                 f"{sweep['sigma_ratio'][0]:.1e} -> {sweep['sigma_ratio'][-1]:.1e}",
                 note="the paper's curves are not digitised: the trend is compared")
    return (
        "<section id='statics'><h2>Statics</h2>"
        "<h3>Rest poses (no tension)</h3><p>Stable rest poses reached from the straight pose and from uniform "
        "bends of +-0.5 rad (degrees).</p>"
        f"<table><tr><th>preset</th><th>rest pose(s) [deg]</th></tr>{''.join(rows)}</table>"
        "<h3 id='3j3c-prototype-at-rest'>3J3C prototype at rest (seed 001 §5.1)</h3>"
        f"<table><tr><td>paper</td><td>{_fmt(study['paper_deg'])}</td></tr>"
        f"<tr><td>xjoint, preset as stated</td><td>{_fmt(study['ours_deg'])}</td></tr>"
        f"<tr><td>difference</td><td>{_fmt(study['difference_deg'])}</td></tr>"
        f"<tr><td>xjoint, calibrated preset</td><td>{_fmt(study['calibrated_deg'])}</td></tr>"
        f"<tr><td>difference</td><td>{_fmt(study['calibrated_deg'] - study['paper_deg'])}</td></tr></table>"
        "<p>The preset is not tuned. Sensitivity of our rest pose to parameters the paper does not state:</p>"
        f"<table>{sens}{cases}</table>"
        + _calibration_html(study) +
        "<h3 id='6j4c-equilibria-against-f-min'>6J4C equilibria against f_min (seed 001 Figs. 3-4)</h3>"
        + f"<img src='{figures[0]}' alt='6J4C at [x, y, gamma] = [-0.26 m, 0.36 m, 45 deg] against f_min: the joint angles "
        "(seed 001 Fig. 3; colour: metamodule, dashed: its second joint) and the conditioning of Z (Fig. 4)'>"
        + f"<img src='{figures[1]}' alt='The 6J4C at the first and the last f_min of the sweep'>"
        + f"<p>At f_min = 0 N: {_fmt(first, 1)} deg; at 1000 N: {_fmt(last, 1)} deg; change over the last 100 N: "
        f"at most {drift.max():.2f} deg: the angles converge as f_min grows, and sigma_min(Z)/sigma_max(Z) falls from "
        f"{sweep['sigma_ratio'][0]:.2e} to {sweep['sigma_ratio'][-1]:.2e} (Z loses rank), as seed 001 §2.3 says. "
        "With 5 mm pulleys the angles of a metamodule do not become equal; with r = 0 they do (see the tests). "
        "Data: <a href='statics-6j4c-sweep.csv'>statics-6j4c-sweep.csv</a>.</p></section>"
    )
