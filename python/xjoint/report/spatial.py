"""The report's spatial section: the spatial presets drawn in two projections, the 3D
pick-and-place of seed 000's 4J3C robot on a revolute base (:func:`xjoint.papers.spatial.pick_and_place`)
and its stability in steady rotation over the base rate
(:func:`xjoint.papers.spatial.rotation_stability`), drawn by :mod:`xjoint.plots.spatial`."""

from __future__ import annotations

import html
import os

import numpy as np

from .. import view3d
from ..papers import spatial as study
from ..plots import omega_map_figure, spatial_robot_figure, spatial_run_figure, target_map_figure
from ..spatial import SpatialRobot, spatial_presets
from ._output import save_figure
from .sim import PLAYER_FRAMES

#: a bent pose per spatial preset for the drawings (degrees: psi, then alpha)
_BENT_DEG = {"4j3c-spatial": [30, 15, 15, 20, 20], "neck-6j4c-spatial": [0, 20, 20, -15, 25, 20, -20]}


def spatial_section(folder: str, quick: bool = False) -> str:
    """The spatial section's HTML; its figures go into ``folder``."""
    parts = ["<section id='spatial'><h2>Spatial robots (beyond the papers: seed 000 §VII)</h2>"
             "<p>Seed 000 §VII plans a revolute joint at the base to enable spatial motion. xjoint models spatial "
             "robots (the conventions: the documentation's page <em>Spatial robots</em>): a base joint, X-joints bending "
             "in planes turned about the chain's axis, tendons placed around the axis. The model is checked against the "
             "planar evaluation (its special case), finite differences, the energy of a frictionless spin and an "
             "independent 3D computation of the tendon lengths (<code>make test</code>). None of the numbers below is "
             "in a paper: they are xjoint's own, and the base's inertia, friction and torque limit are assumed "
             "(<code>robots/4j3c-spatial.toml</code>).</p>"]
    for name in spatial_presets():
        robot = SpatialRobot.preset(name)
        q = np.radians(_BENT_DEG.get(name, [20.0] * robot.n_dof))
        picture = f"{name}-projections.png"
        save_figure(spatial_robot_figure(robot, q), os.path.join(folder, picture), dpi=110)
        parts.append(f"<figure><img src='{picture}' alt='{html.escape(name)} in two projections'><figcaption>"
                     f"{html.escape(name)} at q = [{', '.join(f'{v:.0f}' for v in np.degrees(q))}] deg (psi, then alpha): "
                     "front and top views of the links, the chain's axis and the end effector.</figcaption></figure>")
    pp = study.pick_and_place()
    picture = "spatial-pick-and-place.png"
    save_figure(spatial_run_figure(pp.run), os.path.join(folder, picture), dpi=110)
    player = "anim-spatial-pick-and-place.html"
    view3d.write_spatial_player(os.path.join(folder, player), SpatialRobot.preset(study.PRESET), pp.run,
                                title="4j3c-spatial: a pick-and-place in 3D (PCTC on x, y, z)", frames=PLAYER_FRAMES)
    f_min, f_max = pp.limits
    parts.append(
        "<h3>A pick-and-place in 3D</h3><p>4j3c-spatial from its rest pose to a point 60 deg around the axis, 3 cm "
        "lower and 2 cm nearer the axis (1.5 s, quintic), a stop, and back, under PCTC on (x, y, z) with the base motor "
        "as one more input (triple poles at -10 rad/s; RK4 at 0.2 ms, control at 1 ms, ideal sensors).</p>"
        f"<table><tr><th>end-effector error, mean / max</th><td>{pp.mean_error * 1e3:.3f} / {pp.max_error * 1e3:.3f} mm</td></tr>"
        f"<tr><th>tensions</th><td>{pp.tension_range[0]:.1f} to {pp.tension_range[1]:.1f} N (limits {f_min:.1f} to "
        f"{'none' if f_max is None else f'{f_max:.1f}'} N)</td></tr>"
        f"<tr><th>base torque, largest</th><td>{pp.max_base_torque:.3f} N m (limit "
        f"{'none' if pp.base_limit is None else f'{pp.base_limit:.1f} N m'})</td></tr>"
        f"<tr><th>base turn</th><td>{np.degrees(pp.turn):.1f} deg</td></tr></table>"
        f"<figure><img src='{picture}' alt='the pick-and-place: paths in two projections, tensions, base torque'>"
        "<figcaption>The end effector's path against the reference (front and top views), the tensions and the base "
        f"motor's torque. In 3D, with a camera to turn: <a href='{player}'>the player</a> (three.js).</figcaption></figure>")
    rs = study.rotation_stability(np.arange(0.0, 40.0 + 1e-9, 2.0 if quick else 0.5))
    picture = "spatial-omega-map.png"
    import matplotlib.pyplot as plt

    fig, ax = plt.subplots(figsize=(7.0, 3.8))
    omega_map_figure(rs.unlimited, ax=ax, label="f_max lifted")
    ax.plot(rs.limited.omegas, rs.limited.max_real_part, "s", ms=3, color="tab:orange", label="within [f_min, f_max]")
    ax.legend(fontsize=8)
    fig.tight_layout()
    save_figure(fig, os.path.join(folder, picture), dpi=110)
    reached = rs.limit_reached
    unstable = rs.unlimited.first_unstable
    lost = [w for w, r in zip(rs.unlimited.omegas, rs.unlimited.reasons) if r is not None]
    limit_text = "(never)" if reached is None else f"{reached:.1f} rad/s"
    unstable_text = "(never, up to 40 rad/s)" if unstable is None else f"{unstable:.1f} rad/s"
    lost_text = ""
    if lost:
        more = " ..." if len(lost) > 6 else ""
        lost_text = f" (no equilibrium found at {', '.join(f'{w:.1f}' for w in lost[:6])}{more} rad/s)"
    parts.append(
        "<h3>Stability in steady rotation (seed 000 §VI: stability at high velocities)</h3>"
        "<p>PCTC on (psi, xl, yl), xl and yl the end effector in the frame turning with the base, holds the rest pose's "
        "point while psi follows Omega t: in the turning frame the steady rotation is an equilibrium of the closed loop "
        "(gravity is along the axis). Its largest real part over Omega, from the linearisation at that equilibrium "
        "(centrifugal and gyroscopic terms included):</p><ul>"
        f"<li>within the robot's tension limits the loop stays stable as long as the targets can be held; from {limit_text} "
        "a cable would need more than f_max: the centrifugal load, not the linear instability, ends the range;</li>"
        f"<li>with f_max lifted the loop becomes unstable from {unstable_text}{lost_text}.</li></ul>"
        f"<figure><img src='{picture}' alt='largest real part over the base rate'><figcaption>The closed loop's largest "
        "real part over the base rate, with and without the tension limit (missing points: no equilibrium)."
        "</figcaption></figure>")
    maps = study.task_space_maps(points=9 if quick else 25)
    fig, axes = plt.subplots(1, len(maps), figsize=(5.0 * len(maps), 4.2))
    for a, tm in zip(np.atleast_1d(axes), maps):
        target_map_figure(tm, ax=a)
    fig.tight_layout()
    picture = "spatial-task-maps.png"
    save_figure(fig, os.path.join(folder, picture), dpi=110)
    shares = ", ".join(f"{tm.stable_share:.0%} at {tm.omega:g} rad/s" for tm in maps)
    parts.append(
        "<p>Over the task space: the same loop holding targets (xl, yl) on a grid around the rest pose's point, within "
        f"the tension limits, stable at {shares} of the grid (white: no equilibrium within the limits; dark: "
        "unstable).</p>"
        f"<figure><img src='{picture}' alt='stability over the targets (xl, yl) at two base rates'><figcaption>Stable "
        "(yellow) and unstable (dark blue) targets of PCTC on (psi, xl, yl) at rest and in steady rotation."
        "</figcaption></figure></section>")
    return "".join(parts)
