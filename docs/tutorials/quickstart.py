"""The first lines to run (the docs' front page shows this file; ``make docs`` runs it in
``target/docs/src/_generated/tutorials/`` and shows what it prints)."""

import numpy as np

import xjoint

robot = xjoint.Robot.preset("4j3c-force")  # seed 000's robot: 4 X-joints, 3 cables
print(robot.name, robot.n_joints, "joints,", robot.n_cables, "cables")

# the equilibrium with minimum tension that puts the end effector at (x, y) [m]
eq = robot.equilibrium({"x": -0.19, "y": 0.34}, f_min=10.0)
print("alpha [deg]:", np.round(np.degrees(eq.alpha), 2), " tensions [N]:", np.round(eq.tensions, 2))

# PCTC on (x, y), linearised there: the closed loop's largest real part
ctrl = xjoint.Pctc(robot, outputs="xy", omega=10.0)
lin = xjoint.linearize(robot, ctrl, eq.alpha)
print("largest real part [1/s]:", round(float(np.max(lin.poles().real)), 3))

# 2 s of closed loop from that pose to a point 3 cm lower
ref = xjoint.trajectory.Trajectory(robot.end_effector(eq.alpha)[:2]).then([-0.19, 0.31], 1.5, "quintic")
run = xjoint.simulate(robot, ctrl, ref, duration=2.0, alpha0=eq.alpha)
print("end effector at 2 s [m]:", np.round(run.ee[-1, :2], 4), " tensions", np.round(run.tensions[-1], 1))
