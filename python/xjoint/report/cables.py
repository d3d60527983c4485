"""The report's cable-physics section: where the papers' pulley model (every cable in contact
with every pulley on its route, seed 003 Eqs. 3-6) holds, computed by
:mod:`xjoint.papers.pulley_contact` and drawn by :func:`xjoint.report.figures.pulley_contact_figure`."""

from __future__ import annotations

import html
import os

import numpy as np

from ..papers import capstan, motor_friction
from ..papers.pulley_contact import contact_map, contact_shares
from ..robot import Robot, presets
from ._output import save_figure
from .figures import capstan_hysteresis_figure, pulley_contact_figure


def cables_section(folder: str, *, quick: bool = False) -> str:
    """The cable physics section's HTML: per preset and cable, the shares of random poses (100
    with ``quick``, else 400) in which it touches its pulleys, and the 3-X robot's contact maps
    (31 or 81 points per axis, the figure into ``folder``)."""
    poses = 100 if quick else 400
    rows = []
    for name in presets():
        robot = Robot.preset(name)
        s = contact_shares(robot, poses=poses, bound=1.2, seed=0)
        for j, cable in enumerate(s.cables):
            touched = ", ".join(f"{100 * v:.0f}" for v in s.touched[j])
            rows.append(
                f"<tr><td>{html.escape(name)}</td><td>{html.escape(cable)}</td><td>{touched}</td>"
                f"<td>{100 * s.lost[j]:.0f} %</td><td>{1000 * s.max_shortening[j]:.1f}</td>"
                f"<td>{s.max_z_change[j]:.4f}</td>"
                + (f"<td rowspan='{len(s.cables)}'>{s.undefined}</td>" if j == 0 else "") + "</tr>")
    robot = Robot.preset("3x-fully-actuated")
    points = 31 if quick else 81
    maps = [contact_map(robot, j, joints=(0, 1), points=points, bound=1.2) for j in range(robot.n_cables)]
    picture = "cables-contact-3x.png"
    save_figure(pulley_contact_figure(maps), os.path.join(folder, picture), dpi=110, bbox_inches="tight")
    return (
        "<section id='cables'><h2>Cable physics</h2><h3 id='cables-contact'>Pulley contact</h3>"
        "<p>Seed 003 (Eqs. 3-6) takes every cable in contact with every pulley on its route, for both bending "
        "directions; all the papers' results use that model (<code>geometry.pulley_contact = \"wrapped\"</code>, the "
        "default). A taut cable leaves a pulley on the inside of a bend, where that model's wrap angle is negative, and "
        "runs straight to the next contact. <code>Robot.pulley_contact(alpha)</code> tells which pulleys a taut cable "
        "touches, and <code>pulley_contact = \"taut\"</code> models it: lengths, Z and its derivative, the statics and "
        "the dynamics then follow the taut path (see the README). Assumed where the papers are silent: a cable passes a "
        "pulley on the outside of the robot (left pivots on their left, right pivots on their right), reaches the base "
        "pulley along the base bar's normal from a guide far below, and ends at the tip of the top bar it is attached "
        "to; its pulleys are those of the pivots it passes below its attachment, one per joint.</p>"
        f"<p>Below, {poses} random poses per preset with |alpha_i| &lt;= 1.2 rad (seeded): for each cable, the share "
        "of poses where a taut cable touches each of its pulleys (base first), the share where it leaves at least one, "
        "and the largest change the taut model makes to its length (same zero at alpha = 0) and to its column of Z. "
        "Seed 003 §2.2 says its routing was adjusted so that its cables never lose contact, its green cable making a "
        "full turn on the two intermediate pulleys: a full turn keeps a pulley in contact, which the routing words "
        "do not say, so the 3-X robot's figures here are those of its routing without such turns. The last column "
        "counts the poses where the chain curls back so far that the taut path crosses a pulley it left (the model "
        "refuses them).</p>"
        "<table><tr><th>robot</th><th>cable</th><th>touched per pulley [%]</th><th>leaves one or more</th>"
        "<th>max shortening [mm]</th><th>max |Z change| [m]</th><th>undefined poses</th></tr>"
        + "".join(rows) + "</table>"
        f"<figure><img src='{picture}' alt='3-X robot: for each cable, the number of pulleys a taut cable leaves over "
        f"alpha_1 and alpha_2 in [-69, 69] deg with alpha_3 = 0, white where every pulley is touched (where seed 003 "
        f"Eqs. 3-6 hold)'></figure>" + _capstan(folder, quick) + _motor_friction(quick) + "</section>"
    )


def _capstan(folder: str, quick: bool) -> str:
    robot = Robot.preset("3x-fully-actuated")
    mu = 0.1
    pose = np.radians([10.0, 10.0, 10.0])
    eq = robot.equilibrium({"alpha0": pose[0], "alpha1": pose[1], "alpha2": pose[2]}, f_min=5.0)
    cable = robot.n_cables - 1
    f = eq.tensions[cable]
    sweep = capstan.hysteresis_sweep(robot.replace(capstan_mu=mu), cable, np.linspace(0.6 * f, 1.4 * f, 9 if quick else 33),
                                     eq.tensions)
    middle = int(np.argmin(np.abs(sweep["tension"] - f)))
    band = np.degrees(np.abs(sweep["reeling-in"][middle] - sweep["paying-out"][middle]))
    name = robot.cables[cable].name
    picture = "cables-capstan-hysteresis.png"
    save_figure(capstan_hysteresis_figure(sweep, f"3-X robot, capstan friction mu = {mu} on every pulley", name),
                os.path.join(folder, picture), dpi=110)
    text = (
        "<h3 id='cables-capstan'>Capstan friction on the pulleys</h3><p>Not in the papers: a cable sliding over a pulley "
        "it wraps by theta loses tension as t_out = t_in exp(-mu theta) in the direction it slides "
        "(<code>friction.capstan_mu</code>, per cable; <code>model/capstan.rs</code>). The joints then see "
        "Z_mu f, from the forces the cable applies to each pulley and to its tip (Z_mu = Z when mu = 0, and the model keeps "
        "Z itself then, to the last bit); the sliding direction over each pulley comes from the joint velocities, its sign "
        "regularised over <code>friction.capstan_velocity</code> (1 mm/s). At rest the direction the cables last slid "
        "decides the pose: reeling in and paying out are the two ends of a band of static poses "
        f"(<code>Robot.pose_under_tensions</code>). Below, the 3-X robot with mu = {mu} on every pulley: its {name} "
        f"cable's tension swept by +-40 % around the one holding alpha = [10, 10, 10] deg without friction (the others at "
        f"theirs, {', '.join(f'{t:.1f}' for t in eq.tensions)} N); there the band is "
        f"[{', '.join(f'{b:.1f}' for b in band)}] deg wide. A test checks one joint's band against its closed form.</p>"
        f"<figure><img src='{picture}' alt='3-X robot with capstan friction: each joint angle against the {name} "
        "tension, reeling in, paying out and without friction; the band between the first two holds the robot at rest'>"
        "</figure>")
    rows = capstan.table3_with_capstan(mus=(0.0, 0.1) if quick else (0.0, 0.05, 0.1, 0.2))
    if rows:
        cells = "".join(
            f"<tr><td>{m:g}</td><td>{html.escape(label)}</td><td>{ea:.3f}</td><td>{e:.3f}</td><td>{et:.3f}</td>"
            f"<td>{'stopped' if stopped is not None else 'ran'}</td></tr>" for m, label, ea, e, et, stopped in rows)
        text += (
            "<p>Seed 003 Table 3's control (the identification trajectory; the joint CTC compensating the motor friction, "
            "alpha estimated from the motor encoders by Eq. 35, its model with the pulleys) on a rigid-cable plant whose "
            "pulleys have capstan friction mu, the controller's model without it (it transmits through Z) or with it "
            "(Z_mu at the desired velocities, as seed 003 compensates the motors' friction). e_alpha = mean |alpha - "
            "alpha_hat|, e = mean |alpha_d - alpha_hat| as in Table 3, and the true tracking error mean |alpha_d - alpha| "
            "[deg]. The elastic-cable plant is left out here: with capstan friction its 450 substeps per period take "
            "several minutes per run.</p><table><tr><th>mu</th><th>controller</th><th>e_alpha</th><th>e</th>"
            f"<th>mean |alpha_d - alpha|</th><th>run</th></tr>{cells}</table>")
    ident = None if quick else capstan.identification()
    if ident:
        truth = ident["truth"]
        lines = []
        for noise, fit in ident["per_cable"].items():
            got = fit.group("mu")
            lines.append(f"<tr><td>per cable</td><td>{noise:g}</td><td>{', '.join(f'{v:.3f}' for v in got)}</td>"
                         f"<td>{', '.join(f'{100 * abs(g - t) / t:.1f}' for g, t in zip(got, truth, strict=True))}</td>"
                         f"<td>{', '.join(f'{v:.2f}' for v in fit.group('f_s'))}</td>"
                         f"<td>{', '.join(f'{v:.2f}' for v in ident['friction_alone'][noise].values)}</td></tr>")
        for noise, fit in ident["shared"].items():
            lines.append(f"<tr><td>one for all ({truth[1]:g})</td><td>{noise:g}</td><td>{fit['mu']:.3f}</td>"
                         f"<td>{100 * abs(fit['mu'] - truth[1]) / truth[1]:.1f}</td>"
                         f"<td>{', '.join(f'{v:.2f}' for v in fit.group('f_s'))}</td><td>-</td></tr>")
        text += (
            "<p>Identification (<code>ident.identify_capstan</code>): mu and the motor friction f_s fitted together on "
            "seed 003 Eq. 38 with Z_mu (rigid cables), from the identification trajectory of §5 simulated on a rigid-cable "
            f"plant with the preset's f_s ({', '.join(f'{v:.2f}' for v in ident['f_s'])} N) and mu = "
            f"[{', '.join(f'{v:g}' for v in truth)}] per cable, then one mu for all; 12-bit motor encoders, the camera "
            "exact or with 1 deg of noise. The last column is the fit of the motor friction alone: it takes the pulleys' "
            "friction for motor friction that grows with the pulleys a cable meets, the pattern seed 003 §5.3 attributes to "
            "pulley friction. The blue cable wraps only its base pulley, by a few degrees: its mu is weakly excited. With "
            "the camera's noise the sliding directions and the accelerations are noisy and mu is not recovered; the "
            "velocities from the motor encoders (Eq. 35) would be the next step.</p>"
            "<table><tr><th>mu</th><th>camera noise [deg]</th><th>mu identified</th><th>error [%]</th><th>f_s identified [N]"
            f"</th><th>f_s, friction alone [N]</th></tr>{''.join(lines)}</table>")
    return text


def _motor_friction(quick: bool) -> str:
    study = motor_friction.lugre_study(fast=not quick)
    if study is None:
        return ""
    truth = study["truth"]
    cells = "".join(f"<tr><td>{html.escape(label)}</td><td>{all_:.3f}</td><td>{slow:.3f}</td></tr>"
                    for label, all_, slow in study["rows"])
    text = (
        "<h3 id='cables-motor-friction'>Motor friction at low velocity</h3><p>Seed 003 §5 finds its motor friction law "
        "(Eq. 37, f_s (2/pi) atan(c_s theta')) \"not efficient\" at low velocities. The plant may take a Stribeck "
        "law (a breakaway level f_b above f_s at low speed, its sign regularised over v_s / 100: LuGre's steady state "
        "beyond it, so what it misses at low speed is the bristles' state) or LuGre (bristles of stiffness sigma_0 "
        "and damping sigma_1: friction with a state; <code>friction.motor_model</code>), and "
        "<code>ident.identify_motor_friction</code> fits either. "
        "Below, seed 003 §5's identification rerun on a rigid-cable plant whose motors follow LuGre with the preset's f_s "
        f"and assumed f_b = {truth['f_breakaway']} N, v_s = {truth['stribeck_velocity']} rad/s, sigma_0 = "
        f"{truth['lugre_sigma0']} N/rad, sigma_1 = {truth['lugre_sigma1']} N s/rad, viscous {truth['motor_viscous']} N s/rad: "
        "each law fitted from seed 003's data (31.25 Hz, a 30 Hz camera, 12-bit encoders), and how well it reconstructs "
        "the joint torques (mean |Z (f - f_friction) - (M alpha'' + c + g)| [N m]), over all samples and over the "
        f"{100 * study['slow_share']:.0f} % where a motor turns slower than {study['slow_below']:g} rad/s. The plant's own "
        "parameters do no better than the LuGre fit there: at 31.25 Hz the motor rate is held between samples, which the "
        "fit absorbs.</p><table><tr><th>law</th><th>all samples</th><th>slow samples</th></tr>" + cells + "</table>")
    fit = study.get("recovered")
    if fit is not None:
        rows = []
        for key in ("f_s", "f_breakaway", "motor_viscous", "lugre_sigma0", "lugre_sigma1"):
            want = np.broadcast_to(np.asarray(truth[key], dtype=float), (len(fit.group(key)),))
            got = fit.group(key)
            rows.append(f"<tr><td>{key}</td><td>{', '.join(f'{v:.3g}' for v in want)}</td>"
                        f"<td>{', '.join(f'{v:.3g}' for v in got)}</td>"
                        f"<td>{', '.join(f'{100 * abs(g - w) / w:.0f}' for g, w in zip(got, want, strict=True))}</td></tr>")
        v_s, v_s_fit = truth["stribeck_velocity"], fit["stribeck_velocity"]
        rows.append(f"<tr><td>stribeck_velocity</td><td>{v_s:g}</td><td>{v_s_fit:.3g}</td>"
                    f"<td>{100 * abs(v_s_fit - v_s) / v_s:.0f}</td></tr>")
        text += (
            "<p>LuGre's bristle dynamics are fast (g / (sigma_0 |v|), tens of ms): seed 003's 31.25 Hz barely see them. "
            "From the same run sampled at 125 Hz with exact sensors (its first 25 s), the fit recovers the plant's "
            "parameters as below; sigma_1 and the viscous term are the least excited.</p><table><tr><th>parameter</th>"
            "<th>plant</th><th>identified</th><th>error [%]</th></tr>" + "".join(rows) + "</table>")
    return text

