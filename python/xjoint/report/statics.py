"""Statics section of the report: rest poses, the 3J3C prototype at rest
(seed 001 §5.1) and the 6J4C f_min sweep (seed 001 Figs. 3-4)."""

from __future__ import annotations

import html
import os

import numpy as np

from ..papers.seed001 import fmin_sweep_6j4c, rest_pose_3j3c_study, rest_poses
from ..robot import Robot, presets

_METAMODULE_COLORS = ["tab:blue", "tab:red", "tab:green", "tab:orange", "tab:purple"]


def _fmt(v: np.ndarray, digits: int = 2) -> str:
    return "[" + ", ".join(f"{x:.{digits}f}" for x in np.atleast_1d(v)) + "]"


def _sweep_figures(folder: str, sweep: dict[str, np.ndarray], robot: Robot) -> list[str]:
    import matplotlib.pyplot as plt

    from ..plots import draw_robot

    groups, _ = robot.metamodules()
    f = sweep["f_min"]
    fig, (ax1, ax2) = plt.subplots(1, 2, figsize=(11, 4))
    for g, joints in enumerate(groups):
        for k, i in enumerate(joints):
            ax1.plot(f, np.degrees(sweep["alpha"][:, i]), color=_METAMODULE_COLORS[g % 5], ls="-" if k == 0 else "--",
                     label=f"alpha{i + 1}")
    ax1.set_xlabel("f_min [N]")
    ax1.set_ylabel("joint angle [deg]")
    ax1.set_title("6J4C at [x, y] = [-0.26, 0.36] m, gamma = pi/4 (seed 001 Fig. 3)", fontsize=9)
    ax1.legend(fontsize=7, ncol=3)
    ax1.grid(alpha=0.3)
    ax2.semilogy(f[1:], sweep["sigma_ratio"][1:], color="black")
    ax2.set_xlabel("f_min [N]")
    ax2.set_ylabel("sigma_min(Z) / sigma_max(Z)")
    ax2.set_title("smallest singular value of Z", fontsize=9)
    ax2.grid(alpha=0.3, which="both")
    fig.tight_layout()
    names = ["statics-6j4c-angles.png"]
    fig.savefig(os.path.join(folder, names[0]), dpi=130)
    fig.savefig(os.path.join(folder, "statics-6j4c-angles.svg"))
    plt.close(fig)
    fig, axes = plt.subplots(1, 2, figsize=(9, 4.5))
    for ax, idx in zip(axes, (0, len(f) - 1)):
        draw_robot(robot, sweep["alpha"][idx], ax=ax, show_springs=False,
                   title=f"f_min = {f[idx]:.0f} N, alpha = {_fmt(np.degrees(sweep['alpha'][idx]), 1)} deg")
        ax.title.set_fontsize(7)
    fig.tight_layout()
    names.append("statics-6j4c-poses.png")
    fig.savefig(os.path.join(folder, names[1]), dpi=130)
    plt.close(fig)
    return names


def statics_section(folder: str) -> str:
    """Writes the statics figures and data into ``folder`` and returns the HTML section."""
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
    robot = Robot.preset("6j4c")
    sweep = fmin_sweep_6j4c(robot=robot)
    figures = _sweep_figures(folder, sweep, robot)
    header = "f_min," + ",".join(f"alpha{i + 1}_deg" for i in range(6)) + "," + ",".join(
        f"f_{c.name}" for c in robot.cables) + ",sigma_min,sigma_ratio,min_cable"
    data = np.column_stack([sweep["f_min"], np.degrees(sweep["alpha"]), sweep["tensions"], sweep["sigma_min"],
                            sweep["sigma_ratio"], sweep["min_cable"]])
    np.savetxt(os.path.join(folder, "statics-6j4c-sweep.csv"), data, delimiter=",", header=header, comments="", fmt="%.9g")
    first, last = np.degrees(sweep["alpha"][0]), np.degrees(sweep["alpha"][-1])
    drift = np.degrees(np.abs(sweep["alpha"][-1] - sweep["alpha"][-11]))
    return (
        "<section id='statics'><h2>Statics</h2>"
        "<h3>Rest poses (no tension)</h3><p>Stable rest poses reached from the straight pose and from uniform "
        "bends of +-0.5 rad (degrees).</p>"
        f"<table><tr><th>preset</th><th>rest pose(s) [deg]</th></tr>{''.join(rows)}</table>"
        "<h3>3J3C prototype at rest (seed 001 §5.1)</h3>"
        f"<table><tr><td>paper</td><td>{_fmt(study['paper_deg'])}</td></tr>"
        f"<tr><td>xjoint, preset as stated</td><td>{_fmt(study['ours_deg'])}</td></tr>"
        f"<tr><td>difference</td><td>{_fmt(study['difference_deg'])}</td></tr></table>"
        "<p>The preset is not tuned. Sensitivity of our rest pose to parameters the paper does not state:</p>"
        f"<table>{sens}{cases}</table>"
        f"<p>A base lean of {ex['base_lean_deg']:.2f} deg together with an effective spring free length of "
        f"{1000 * ex['free_length_m']:.0f} mm (instead of 46 mm, e.g. spring hooks and attachment points) gives "
        f"{_fmt(ex['alpha_deg'])} deg, {ex['error_deg']:.2f} deg from the paper's value: the paper's pose is "
        "consistent with the model once these unstated details are allowed, and is most likely a measurement.</p>"
        "<h3>6J4C equilibria against f_min (seed 001 Figs. 3-4)</h3>"
        + "".join(f"<img src='{n}' alt='{n}' style='height:330px'>" for n in figures)
        + f"<p>At f_min = 0 N: {_fmt(first, 1)} deg; at 1000 N: {_fmt(last, 1)} deg; change over the last 100 N: "
        f"at most {drift.max():.2f} deg: the angles converge as f_min grows, and sigma_min(Z)/sigma_max(Z) falls from "
        f"{sweep['sigma_ratio'][0]:.2e} to {sweep['sigma_ratio'][-1]:.2e} (Z loses rank), as seed 001 §2.3 says. "
        "With 5 mm pulleys the angles of a metamodule do not become equal; with r = 0 they do (see the tests). "
        "Data: <a href='statics-6j4c-sweep.csv'>statics-6j4c-sweep.csv</a>.</p></section>"
    )
