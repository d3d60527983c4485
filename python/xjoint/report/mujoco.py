"""The report's MuJoCo section: every preset exported to MJCF (:mod:`xjoint.mujoco`) and held to
MuJoCo's own evaluation (the cross-validation table), the convergence of free trajectories as
MuJoCo's step halves, and the seed 000 Fig. 11 wall scenario run with both plants (drawn by
:func:`xjoint.plots.two_plants_figure`)."""

from __future__ import annotations

import html
import os
import time
from typing import Any

import numpy as np

from ..papers import EXAMPLES
from ..plots import two_plants_figure
from ..robot import Robot, presets
from ._output import save_figure


def mujoco_section(folder: str, quick: bool = False) -> str:
    """The MuJoCo section's HTML (the cross-validation of the export, the Fig. 11 run on both
    plants, rendered frames); its figures go into ``folder``; a note when MuJoCo is missing."""
    try:
        from .. import mujoco as xmj
        from ..mujoco.model import _mujoco

        _mujoco()
    except Exception as e:  # MuJoCo is a test dependency; the report says when it is absent
        return f"<section id='mujoco'><h2>MuJoCo</h2><p>MuJoCo is not installed ({e}): this section is skipped.</p></section>"
    from .. import scenario
    from ..sim import SensorOptions, simulate

    rows, worst_ratio = [], 0.0
    for name in presets():
        for check in xmj.cross_validation(Robot.preset(name), states=3 if quick else 10):
            rows.append(check)
            worst_ratio = max(worst_ratio, check.difference / check.tolerance)
    quantities = list(dict.fromkeys(c.quantity for c in rows))
    table = ["<table><tr><th>quantity</th><th>largest difference (robot)</th><th>tolerance</th><th>every preset within</th></tr>"]
    for q in quantities:
        mine = [c for c in rows if c.quantity == q]
        top = max(mine, key=lambda c: c.difference)
        table.append(f"<tr><td>{q}</td><td>{top.difference:.1e} ({top.robot})</td><td>{top.tolerance:.0e}</td>"
                     f"<td>{'yes' if all(c.passed for c in mine) else 'NO'}</td></tr>")
    table.append("</table>")
    # convergence of a free motion as MuJoCo's step halves
    steps = (4e-4, 2e-4, 1e-4) if quick else (4e-4, 2e-4, 1e-4, 5e-5)
    conv = []
    for name in ("3j3c-prototype", "4j3c-force"):
        robot = Robot.preset(name)
        rng = np.random.default_rng(11)
        alpha0 = robot.rest_pose() + rng.uniform(-0.2, 0.2, robot.n_joints)
        errors = xmj.trajectory_errors(robot, alpha0, rng.uniform(-1.0, 1.0, robot.n_joints), np.zeros(robot.n_cables), 0.5,
                                       steps)
        conv.append(f"<tr><td>{name}</td>" + "".join(f"<td>{e:.1e}</td>" for e in errors) + "</tr>")
    # seed 000 Fig. 11 with both plants
    sc = scenario.load(os.path.join(EXAMPLES, "seed000-fig11-phfmc-wall.toml"))
    _, data = sc.variants()[0]
    robot, ctrl, ref, kw = sc.build(data)
    kw["sensors"] = SensorOptions()
    start = time.perf_counter()
    ours = simulate(robot, ctrl, ref, **kw)
    t_ours = time.perf_counter() - start
    robot2, ctrl2, ref2, kw2 = sc.build(data)
    start = time.perf_counter()
    theirs = xmj.simulate(robot2, ctrl2, ref2, duration=kw2["duration"], alpha0=kw2["alpha0"],
                          control_period=kw2["control_period"], wall=kw2["wall"])
    t_theirs = time.perf_counter() - start
    both = (ours.f_ext[:, 0] != 0) & theirs.in_contact
    touch, leave = ours.t[both][0], ours.t[both][-1]
    steady = both & (ours.t > touch + 0.4) & (ours.t < leave - 0.1)  # after the impact, before leaving the wall
    gap = float(np.abs(ours.f_ext[steady, 0] - theirs.f_ext[steady, 0]).max())
    mean_ours, mean_theirs = float(ours.f_ext[steady, 0].mean()), float(theirs.f_ext[steady, 0].mean())
    peaks = float(ours.f_ext[:, 0].max()), float(theirs.f_ext[:, 0].max())
    moved = 1e3 * float(np.hypot(*(theirs.ee[:, :2] - ours.ee[:, :2]).T).max())
    picture = "mujoco-fig11-two-plants.png"
    save_figure(two_plants_figure(ours, theirs), os.path.join(folder, picture), dpi=110)
    renders = _renders(folder, xmj, theirs, kw2["wall"])
    return (
        "<section id='mujoco'><h2>MuJoCo</h2>"
        "<p>Every preset exported to MJCF by <code>xjoint.mujoco.to_mjcf</code> (<code>xjoint export-mjcf</code>: three "
        "bodies per X-joint closed by an equality <code>connect</code>, springs and cables as spatial tendons, pulleys as "
        "wrapping cylinders; see the README for what maps to what and the solver settings) and evaluated by MuJoCo at "
        f"{3 if quick else 10} random states each: the largest differences against xjoint, over the presets.</p>"
        + "".join(table)
        + f"<p>Every difference is within its tolerance: {'yes' if worst_ratio <= 1.0 else 'NO'} (largest ratio "
        f"{worst_ratio:.2g}). Free motion of 0.5 s from near the rest pose: the largest |alpha| difference between "
        "MuJoCo (RK4) and xjoint's rigid dynamics (DOP853 to 1e-12) as MuJoCo's step halves (about 4x per halving: "
        "MuJoCo's soft loop constraints, solref = 2 steps):</p><table><tr><th>preset</th>"
        + "".join(f"<th>{dt:g} s</th>" for dt in steps) + "</tr>" + "".join(conv) + "</table>"
        + "<h3>Seed 000 Fig. 11 with both plants</h3><p>The contact supervisor of "
        "<code>examples/seed000-fig11-phfmc-wall.toml</code> (ideal sensors) on xjoint's plant (a spring-damper wall) "
        "and on MuJoCo's (a contact with an elliptic friction cone, <code>xjoint.mujoco.simulate</code>). In contact, "
        f"from 0.4 s after the impact at t = {touch:.2f} s until 0.1 s before leaving at {leave:.2f} s, the wall force "
        f"differs by at most {gap:.3f} N (means {mean_ours:.3f} and {mean_theirs:.3f} N, the desired force 3 N); the "
        f"impact peaks differ, {peaks[0]:.1f} N on xjoint's spring-damper wall and {peaks[1]:.1f} N on MuJoCo's soft "
        f"contact, whose stiffnesses are not the same; the end effectors stay within {moved:.2f} mm. The runs took "
        f"{t_ours:.2f} s (xjoint) and {t_theirs:.2f} s (MuJoCo, stepped from Python).</p>"
        f"<img src='{picture}' alt='Seed 000 Fig. 11 (PCTC to the wall, PHFMC at 3 N along it) on the xjoint plant and "
        "on the MuJoCo plant: the end effector and the force on the wall'>"
        + renders + "</section>"
    )


def _renders(folder: str, xmj: Any, run: Any, wall: Any) -> str:
    """Pictures by MuJoCo's offscreen renderer: each preset bent as in the appendix, and frames of
    the MuJoCo run of Fig. 11 at the wall; or why there are none."""
    import matplotlib.pyplot as plt

    from . import _EXAMPLE_DEG

    try:
        names = presets()
        pictures = [xmj.render(Robot.preset(n), [np.radians(_EXAMPLE_DEG.get(n, [20.0] * Robot.preset(n).n_joints))],
                               width=320, height=320)[0] for n in names]
        times = np.linspace(0.0, float(run.t[-1]), 6)
        frames = xmj.render(Robot.preset("4j3c-force"), [run.alpha[np.searchsorted(run.t, t)] for t in times],
                            width=320, height=320, wall=wall)
    except Exception as e:
        return f"<p>No MuJoCo pictures: {html.escape(str(e))}.</p>"
    out = []
    for stem, images, titles in (("mujoco-presets", pictures, names),
                                 ("mujoco-fig11-frames", frames, [f"t = {t:.1f} s" for t in times])):
        cols = 4 if len(images) > 6 else len(images)
        rows = -(-len(images) // cols)
        fig, axes = plt.subplots(rows, cols, figsize=(2.6 * cols, 2.8 * rows), squeeze=False)
        for ax in axes.ravel():
            ax.axis("off")
        for ax, image, title in zip(axes.ravel(), images, titles):
            ax.imshow(image)
            ax.set_title(title, fontsize=10)
        fig.tight_layout()
        save_figure(fig, os.path.join(folder, f"{stem}.png"), dpi=100, svg=False)
        out.append(f"{stem}.png")
    return (f"<img src='{out[0]}' alt='The presets exported to MJCF, rendered by MuJoCo (offscreen EGL), bent as in the "
            "appendix: bars, springs and cables as MuJoCo draws them'>"
            f"<img src='{out[1]}' alt='Seed 000 Fig. 11 on the MuJoCo plant, six frames of the run rendered by MuJoCo: "
            "to the wall, along it at 3 N and back'>")


__all__ = ["mujoco_section"]
