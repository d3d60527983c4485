"""Identification section of the report (seed 003 §5, Tables 1-2, Figs. 4-7): the friction and
cable stiffness identified from a simulated run of the identification trajectory, beside the
paper's values and the parameters the simulated plant really has."""

from __future__ import annotations

import os
from typing import Any

import numpy as np

from .. import ident
from ..robot import Robot
from ..sim import SimResult

# seed 003 Table 1 (identification with Eqs. 44-45, and with Eqs. 46-47) and Table 2
PAPER_TABLE1: dict[str, Any] = {
    "f_s": ([14.42, 17.65, 18.77, 16.18], [14.13, 17.70, 18.97, 16.29]),
    "k": [10454.0, 9256.0, 8319.0, 5336.0],
    "c_a": [805.0, 333.0, -218.0, 370.0],
}
PAPER_TABLE2: dict[str, list[float]] = {"k": [5378.0, 5364.0, 6231.0, 1908.0], "lambda": [103.3, 88.7, 53.2, 120.9],
                "c_a": [516.8, 185.9, -273.3, 241.5]}
#: the scenario of examples/ whose run is identified
IDENTIFICATION_SCENARIO = "seed003-sec5-identification"
CAMERA_NOISE_DEG = (0.0, 1.0)
CUTOFF_HZ = 3.0


def _cell(res: ident.Identification, name: str) -> str:
    i = res.names.index(name)
    return f"{res.values[i]:.4g} ({res.relative_sigma[i]:.1f} %)"


def ident_section(folder: str, robot: Robot, result: SimResult) -> str:
    """Identifies the 3-X robot from ``result`` (a run of examples/seed003-sec5-identification.toml)
    with a perfect camera and with 1 deg of camera noise; writes a figure into ``folder``."""
    import matplotlib.pyplot as plt

    desc = robot.description()
    truth_fs = desc["friction"]["f_s"]
    el = desc["elasticity"]
    nc = robot.n_cables
    truth_k, truth_lam = el["k"], el["lambda"]
    truth_ca = el["c_a"] if isinstance(el["c_a"], list) else [el["c_a"]] * nc
    fits: dict[float, tuple[ident.Samples, ident.Identification, ident.Identification, ident.Identification]] = {}
    measured: dict[float, ident.Measurements] = {}
    for noise in CAMERA_NOISE_DEG:
        data = measured[noise] = ident.measurements_from_simulation(result, camera_noise_deg=noise, seed=1)
        s = ident.prepare(robot, data, cutoff_hz=CUTOFF_HZ)
        friction = ident.identify_friction(robot, s)
        linear = ident.identify_linear_cables(robot, s)
        variable = ident.identify_variable_stiffness(robot, s, friction.values)
        fits[noise] = (s, friction, linear, variable)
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
    for key, unit, truth in (("k", "N/m", truth_k), ("lambda", "1/m", truth_lam), ("c_a", "N s/m", truth_ca)):
        for j in range(nc):
            name = f"{key}({j + 1})"
            ours = "".join(f"<td>{_cell(fits[n][3], name)}</td>" for n in CAMERA_NOISE_DEG)
            rows2.append(f"<tr><td>{name} [{unit}]</td><td>{PAPER_TABLE2[key][j]:g}</td><td>{truth[j]:g}</td>{ours}</tr>")
    errors = []
    for noise in CAMERA_NOISE_DEG:
        s, friction, linear, variable = fits[noise]
        gm, grf, gr = ident.torque_reconstruction(robot, s, friction.values)
        lin = ident.tension_reconstruction(robot, s, linear.group("f_s"), linear)
        var = ident.tension_reconstruction(robot, s, friction.values, variable)
        errors.append((noise, np.abs(gm - grf).mean(), np.abs(gm - gr).mean(), np.abs(lin[0] - lin[1]).mean(),
                       np.abs(var[0] - var[1]).mean()))
    # figure: seed 003 Figs. 4, 5 and 7 for the noisy camera (the last of the loop above)
    fig, axes = plt.subplots(3, 1, figsize=(10, 8.5), sharex=True)
    axes[0].plot(s.t, gm[:, 0], color="tab:blue", lw=2.5, alpha=0.6, label="Gamma_m = Z f")
    axes[0].plot(s.t, grf[:, 0], color="tab:green", lw=0.9, label="Gamma_rf (with friction)")
    axes[0].plot(s.t, gr[:, 0], color="tab:red", lw=0.9, label="Gamma_r (no friction)")
    axes[0].set_ylabel("joint 1 torque [N m]")
    axes[0].set_title(f"seed 003 Fig. 4 style, camera noise {noise:g} deg", fontsize=9)
    for ax, (forces, model), title in ((axes[1], lin, "Fig. 5 style: constant stiffness"),
                                       (axes[2], var, "Fig. 7 style: stiffness growing with tension")):
        ax.plot(s.t, forces[:, 0], color="black", lw=0.9, label="from the forces (Eq. 55)")
        ax.plot(s.t, model[:, 0], color="tab:orange", lw=0.9, label="from the cable model")
        ax.set_ylabel("cable 1 tension [N]")
        ax.set_title(title, fontsize=9)
    for ax in axes:
        ax.legend(fontsize=7, loc="upper right")
        ax.grid(alpha=0.3)
    axes[-1].set_xlabel("t [s]")
    fig.tight_layout()
    fig.savefig(os.path.join(folder, "ident-3x.png"), dpi=110)
    plt.close(fig)
    recovery = []
    for noise in CAMERA_NOISE_DEG:
        _, friction, _, variable = fits[noise]
        rel = lambda got, want: 100.0 * np.max(np.abs(np.asarray(got) - want) / np.abs(want))  # noqa: E731
        recovery.append(f"camera noise {noise:g} deg: f_s {rel(friction.values, truth_fs):.1f} %, k "
                        f"{rel(variable.group('k'), truth_k):.1f} %, lambda {rel(variable.group('lambda'), truth_lam):.1f} %, "
                        f"c_a {rel(variable.group('c_a'), truth_ca):.1f} %")
    # seed 003 §5.5, Fig. 8: alpha from the motor encoders, the elongations predicted by Eq. 58 from the
    # forces with the models just identified (c_a = 3000 N s/m for all, §5.3), against the camera
    noisy = measured[CAMERA_NOISE_DEG[-1]]
    _, friction, linear, variable = fits[CAMERA_NOISE_DEG[-1]]
    camera = np.column_stack([np.interp(noisy.t, noisy.t_camera, a) for a in noisy.alpha_camera.T])
    every = np.arange(0, len(noisy.t), 16)  # Eq. 33 at 31.25 Hz
    models = {
        "inelastic (x_c = 0)": None,
        "model 1 (k of Table 1 style, lambda = 0)": dict(k=linear.group("k"), lambda_=0.0),
        "model 2 (k, lambda of Table 2 style)": dict(k=variable.group("k"), lambda_=variable.group("lambda")),
        "model 2, stiffness at t_c instead of f in Eq. 58": dict(k=variable.group("k"), lambda_=variable.group("lambda"),
                                                                 stiffness_at_tension=True),
    }
    paper_fig8 = {"inelastic (x_c = 0)": (7.87, 2.79), "model 1 (k of Table 1 style, lambda = 0)": (1.67, 1.84),
                  "model 2 (k, lambda of Table 2 style)": (1.51, 1.36)}
    rec_rows = []
    for label, kw in models.items():
        x = None if kw is None else ident.predicted_elongation(robot, noisy.t, noisy.theta, noisy.f, c_a=3000.0,
                                                               f_s=friction.values, **kw)
        tri = ident.reconstruct_alpha(robot, noisy.theta[every], None if x is None else x[every], method="triangular")
        pinv = ident.reconstruct_alpha(robot, noisy.theta, x)
        e33 = np.degrees(np.abs(tri - camera[every])).mean()
        e35 = np.degrees(np.abs(pinv - camera)).mean()
        t33 = np.degrees(np.abs(tri - result.alpha[every])).mean()
        t35 = np.degrees(np.abs(pinv - result.alpha)).mean()
        p33, p35 = (f"{v:.2f}" for v in paper_fig8[label]) if label in paper_fig8 else ("-", "-")
        rec_rows.append(f"<tr><td>{label}</td><td>{e33:.2f} (true {t33:.2f})</td><td>{p33}</td>"
                        f"<td>{e35:.2f} (true {t35:.2f})</td><td>{p35}</td></tr>")
    err_rows = "".join(f"<tr><td>{n:g}</td><td>{a:.3f}</td><td>{b:.3f}</td><td>{c:.2f}</td><td>{d:.2f}</td></tr>"
                       for n, a, b, c, d in errors)
    s0 = fits[CAMERA_NOISE_DEG[0]][0]
    return (
        "<section id='identification'><h2>Identification</h2>"
        "<p>Seed 003 §5: the run of <code>examples/seed003-sec5-identification.toml</code> (the identification "
        "trajectory of §5.2.2; its plant has the preset's friction, Table 1, and cable model 2: k and lambda of "
        "Table 2, c_a = 3000 N s/m of §5.3) gives the "
        "data: motor forces and 12-bit motor encoders at 500 Hz, joint angles from a 30 Hz camera, exact or with "
        f"Gaussian noise. <code>xjoint.ident.prepare</code>: 4th-order Butterworth at {CUTOFF_HZ:g} Hz forward and "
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
        "<p>Mean reconstruction errors (seed 003 §5.3-5.4: torques 0.18 N m with friction and 0.55 without; "
        "tensions 6.88 N with constant stiffness and 4.75 N with model 2):</p>"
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
        f"<img src='ident-3x.png' style='width:100%;height:auto'>"
        "<h3>Seed 003 §5.5 (Fig. 8): alpha from the motor encoders with the identified cable models</h3>"
        f"<p>Mean |alpha_hat - alpha_camera| [deg] over the run (camera noise {CAMERA_NOISE_DEG[-1]:g} deg; 'true': "
        "against the plant's alpha), the elongations predicted by Eq. 58 from the forces with the models fitted "
        "above and c_a = 3000 N s/m (§5.3); Eq. 33 solves the joints in turn from the blue, yellow and red "
        "cables, Eq. 35 takes all four by the pseudo-inverse (<code>ident.reconstruct_alpha</code>). Eq. 58 takes "
        "the stiffness at the motor force f; at the cable tension t_c = f - friction (last row, not in the paper) "
        "it follows the plant far better, the friction being of the order of k / lambda.</p>"
        "<table border='1' cellpadding='3'><tr><th>cable model</th><th>Eq. 33: xjoint</th><th>seed 003</th>"
        f"<th>Eq. 35: xjoint</th><th>seed 003</th></tr>{''.join(rec_rows)}</table></section>"
    )


__all__ = ["IDENTIFICATION_SCENARIO", "ident_section"]
