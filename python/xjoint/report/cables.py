"""The report's cable-physics section: where the papers' pulley model (every cable in contact
with every pulley on its route, seed 003 Eqs. 3-6) holds, computed by
:mod:`xjoint.papers.pulley_contact` and drawn by :func:`xjoint.plots.plot_pulley_contact`."""

from __future__ import annotations

import html
import os

from ..papers.pulley_contact import contact_map, contact_shares
from ..plots import plot_pulley_contact
from ..robot import Robot, presets


def cables_section(folder: str, *, quick: bool = False) -> str:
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
    picture = os.path.basename(plot_pulley_contact(folder, maps, "cables-contact-3x.png"))
    return (
        "<section id='cables'><h2>Cable physics: pulley contact</h2>"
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
        f"Eqs. 3-6 hold)'></figure></section>"
    )
