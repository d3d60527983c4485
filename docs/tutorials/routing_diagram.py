"""The routing words drawn (the robot description page shows the picture and the routes): one
6-joint robot cut into metamodules of 2 joints with the three generated routing strategies, and
the 3J3C prototype, whose green cable crosses its first two joints along their diagonal bars.
Run by ``make docs`` in ``target/docs/src/_generated/tutorials/``: it writes
``routing_diagram.png`` and ``routing_diagram-routes.txt``."""

import matplotlib

matplotlib.use("Agg")
import matplotlib.pyplot as plt  # noqa: E402
import numpy as np  # noqa: E402

import xjoint  # noqa: E402
from xjoint.plots import robot_figure  # noqa: E402

neck = xjoint.Robot.chain(6, 4)
robots = {strategy: neck.with_routing(strategy, [2, 2, 2]) for strategy in xjoint.routing_strategies()}
robots["3j3c-prototype"] = xjoint.Robot.preset("3j3c-prototype")
poses = {name: np.radians([14.0, 14.0, -12.0, -12.0, 10.0, 10.0]) for name in xjoint.routing_strategies()}
poses["3j3c-prototype"] = np.radians([15.0, 10.0, -20.0])
fig, axes = plt.subplots(1, len(robots), figsize=(15.0, 6.2))
for ax, (name, robot) in zip(axes, robots.items()):
    robot_figure(robot, poses[name], ax=ax, show_springs=False, title=name)
fig.tight_layout()
fig.savefig("routing_diagram.png", dpi=100)
with open("routing_diagram-routes.txt", "w", encoding="utf-8") as f:
    for name, robot in robots.items():
        f.write(f"{name}:\n")
        for c in robot.cables:
            f.write(f"  {c.name:8s} route = {list(c.route)}\n")
