"""Tutorial 3, force control on a wall (seed 000): the 4J3C robot moves to a rigid wall at
x = -0.22 m under PCTC, pushes on it with 3 N under the pseudo hybrid force/motion control
(PHFMC, seed 000 Eqs. 7-12) while sliding down along it (the contact supervisor switches
from one law to the other on contact). Before simulating, the linearised closed loop in contact (seed 000 Eq. 29)
gives the stability along the wall and the static gains.

Run by ``make docs`` in ``target/docs/src/_generated/tutorials/``: it writes ``force_wall-*.png`` and
``force_wall-output.txt``, which the page shows.
"""

import matplotlib

matplotlib.use("Agg")
import matplotlib.pyplot as plt  # noqa: E402
import numpy as np  # noqa: E402

import xjoint  # noqa: E402
from xjoint import trajectory  # noqa: E402

robot = xjoint.Robot.preset("4j3c-force")
WALL_X = -0.22  # [m], the wall's plane x = WALL_X, the robot on its + side
F_DESIRED = 3.0  # [N] pushed on the wall (the wall pushes back: f_ext = +3 N along x)
lines = []

# --- 1. in contact: the closed loop linearised on the wall (states on the constraint manifold) -----------------------
phfmc = xjoint.Phfmc(robot, outputs="xy", force_outputs="x", f_desired=F_DESIRED, omega=12.0)
on_wall = robot.equilibrium({"x": WALL_X, "y": 0.25}, f_min=10.0, f_ext=[F_DESIRED, 0.0])
model = xjoint.linearize(robot, phfmc, on_wall, contact="x")
gain = model.dc_gain(["q_d1", "f_d0"], ["y", "f_contact"])
lines.append(f"PHFMC on the wall at y = 0.25 m: largest real part {model.max_real:+.3f} 1/s (stable: {model.stable}); "
             f"static gain from (y_d, f_d) to (y, f_contact) = {np.round(gain, 6).tolist()} (identity: seed 000 Eq. 30)")
ys = np.linspace(0.12, 0.36, 49)
path_of_eq = xjoint.stability_path(robot, phfmc, [{"x": WALL_X, "y": y} for y in ys], f_ext=[F_DESIRED, 0.0], contact="x")
worst = np.nanmax(path_of_eq.max_real)
lines.append(f"along the wall, y in [{ys[0]:.2f}, {ys[-1]:.2f}] m: largest real part at most {worst:+.3f} 1/s")

# --- 2. simulate: to the wall, push 3 N, slide down 10 cm along it ----------------------------------------------------
start = robot.equilibrium({"x": -0.19, "y": 0.30}, f_min=10.0)
path = (trajectory.cycloidal([-0.19, 0.30], [-0.23, 0.30], 1.0).pause(1.0)  # aims 1 cm behind the wall
        .then([-0.23, 0.20], 3.0).pause(1.0))
supervisor = xjoint.ContactSupervisor(robot, f_desired=F_DESIRED, omega=12.0, f_max=92.3)
wall = xjoint.Wall(position=WALL_X, normal_sign=1.0, stiffness=1e5, damping=200.0)
run = xjoint.simulate(robot, supervisor, path, duration=6.5, alpha0=start.alpha, wall=wall)
sliding = (run.t > 2.5) & (run.t < 5.0)
lines.append(f"simulation: {len(run.t)} periods, stopped: {run.stopped}; in contact while sliding: "
             f"{bool(run.in_contact[sliding].all())}; contact force {run.f_ext[sliding, 0].min():.3f} to "
             f"{run.f_ext[sliding, 0].max():.3f} N (desired {F_DESIRED} N); final y {run.ee[-1, 1]:.4f} m (reference 0.20 m)")

fig, (ax1, ax2, ax3) = plt.subplots(3, 1, figsize=(7, 7), sharex=True)
ax1.plot(run.t, run.ee[:, 0], label="x")
ax1.plot(run.t, run.q_d[:, 0], "k--", lw=0.8, label="x reference")
ax1.axhline(WALL_X, color="0.5", lw=3, label="wall")
ax1.set_ylabel("x [m]")
ax1.legend(loc="upper right")
ax2.plot(run.t, run.ee[:, 1], label="y")
ax2.plot(run.t, run.q_d[:, 1], "k--", lw=0.8, label="y reference")
ax2.set_ylabel("y [m]")
ax2.legend(loc="upper right")
ax3.plot(run.t, run.f_ext[:, 0], label="contact force on the robot (x)")
ax3.axhline(F_DESIRED, color="k", ls="--", lw=0.8, label="desired")
ax3.set_ylabel("force [N]")
ax3.set_xlabel("t [s]")
ax3.legend(loc="upper right")
fig.tight_layout()
fig.savefig("force_wall-run.png", dpi=110)
plt.close(fig)

fig, ax = plt.subplots(figsize=(7, 3))
ax.plot(ys, path_of_eq.max_real)
ax.axhline(0.0, color="k", lw=0.8)
ax.set_xlabel("y on the wall [m]")
ax.set_ylabel("largest real part [1/s]")
ax.set_title("PHFMC in contact, linearised along the wall")
fig.tight_layout()
fig.savefig("force_wall-stability.png", dpi=110)
plt.close(fig)

with open("force_wall-output.txt", "w") as fh:
    fh.write("\n".join(lines) + "\n")
print("\n".join(lines))
assert run.stopped is None and run.in_contact[sliding].all()
assert np.abs(run.f_ext[sliding, 0] - F_DESIRED).max() < 0.1
