"""The text of :meth:`xjoint.Robot.summary`: the robot's name and source, geometry, masses,
actuation, friction, elasticity, and the table of springs and cable routing per joint.

>>> import xjoint
>>> from xjoint._summary import summary
>>> summary(xjoint.Robot.preset("2j2c")).splitlines()[2].startswith("2 joints, 2 cables")
True
"""

from __future__ import annotations

from typing import TYPE_CHECKING

import numpy as np

if TYPE_CHECKING:
    from .robot import Robot


def summary(robot: Robot) -> str:
    """A readable summary: joints, springs, masses, routing table (``Robot.summary()``)."""
    d = robot.description()
    g, m, s, act, fr = d["geometry"], d["mass"], d["springs"], d["actuation"], d.get("friction", {})
    n = robot.n_joints

    def per_joint(v: object) -> list[float]:
        return list(v) if isinstance(v, list) else [float(v)] * n  # type: ignore[arg-type]

    lines = [
        f"{robot.name}: {d.get('description', '')}",
        f"source: {d.get('source', '')}",
        f"{n} joints, {robot.n_cables} cables; L = {g['diagonal_length']} m, b = {g['short_length']} m, "
        f"pulley radius {g.get('pulley_radius', 0.0)} m",
        f"base angle {g.get('base_angle_deg', np.degrees(g.get('base_angle', 0.0)))} deg, gravity {g['gravity']} m/s^2",
        f"masses: short bar {m['short_bar']} kg, diagonal bars left {m['left_diagonal_bar']} / right "
        f"{m['right_diagonal_bar']} kg, inertia model '{m.get('inertia', 'rod')}'",
    ]
    ee = d.get("end_effector", {})
    if ee:
        lines.append(f"end effector: offset {ee.get('offset', 0.0)} m, mass {ee.get('mass', 0.0)} kg")
    lines.append(
        f"actuation: drum {act['drum_radius']} m, gear ratio {act.get('gear_ratio', 1.0)}, motor inertia "
        f"{act.get('motor_inertia', 0.0)} kg m^2, f_min {act.get('f_min', 0.0)} N, f_max {act.get('f_max', 'none')}"
    )
    lines.append(f"friction: f_v {fr.get('f_v', 0.0)} N m s/rad, f_s {fr.get('f_s', 'none')} N, c_s {fr.get('c_s', 0.5)}")
    if "elasticity" in d:
        e = d["elasticity"]
        lines.append(f"elastic cables: k {e['k']} N/m, lambda {e.get('lambda', 0)} 1/m, c_a {e.get('c_a', 0)} N s/m")
    kl, kr = per_joint(s["k_left"]), per_joint(s["k_right"])
    fl = per_joint(s.get("free_length_left", s["free_length"]))
    frr = per_joint(s.get("free_length_right", s["free_length"]))
    cables = robot.cables
    header = f"{'joint':>5} {'k_left':>8} {'k_right':>8} {'l0_l':>6} {'l0_r':>6}  " + " ".join(f"{c.name:>15}" for c in cables)
    lines += ["", "springs [N/m, m] and routing (seed 003 Fig. 3 case in brackets):", header]
    for i in range(n):
        route = " ".join(f"{c.route[i] + ' (' + c.cases[i] + ')':>15}" for c in cables)
        lines.append(f"{i + 1:>5} {kl[i]:>8.1f} {kr[i]:>8.1f} {fl[i]:>6.3f} {frr[i]:>6.3f}  {route}")
    lines.append("attached to joint: " + ", ".join(f"{c.name} {c.attach + 1} ({c.side})" for c in cables))
    return "\n".join(lines)
