"""Tutorial 1, from the paper to your robot: describe a new robot in TOML, draw it, find an
equilibrium, choose a controller, map its stability, simulate it, identify it.

Run by ``make docs`` in ``target/docs/src/_generated/tutorials/``: it writes the pictures and the text
outputs (``paper_to_robot-*.png``, ``paper_to_robot-*.txt``) that the page shows.
"""

import matplotlib

matplotlib.use("Agg")
import matplotlib.pyplot as plt  # noqa: E402
import numpy as np  # noqa: E402

import xjoint  # noqa: E402
from xjoint import ident, trajectory  # noqa: E402
from xjoint.plots import robot_figure  # noqa: E402

# --- 1. the robot, in TOML ---------------------------------------------------------------------------------------------
# Three X-joints of 10 cm diagonal bars, two cables: "blue" on the left of every joint, "red" on
# the right (a degenerate robot: both joints of the one metamodule bend alike). Every key is on
# the "Robot description" page; a misspelt key is refused with its name.
DESCRIPTION = """
name = "3j2c-mine"
description = "3 X-joints, 2 cables, my lab's robot"
joints = 3

[geometry]
diagonal_length = 0.100   # L [m]
short_length = 0.050      # b [m]
gravity = [0.0, -9.81]    # [m/s^2] in the base frame

[mass]
short_bar = 0.120          # [kg]
left_diagonal_bar = 0.020
right_diagonal_bar = 0.020

[springs]
k_left = 600.0             # [N/m], every joint
k_right = 600.0
free_length = 0.046        # [m]

[[cables]]
name = "blue"
route = ["left", "left", "left"]

[[cables]]
name = "red"
route = ["right", "right", "right"]

[actuation]
drum_radius = 0.013        # [m]
f_min = 10.0               # [N]
f_max = 150.0

[friction]
f_v = 0.1                  # joint viscous friction [N m s/rad]
f_s = [0.8, 0.6]           # motor dry friction at each cable [N] (seed 003 Eq. 37)
"""
with open("3j2c-mine.toml", "w") as fh:
    fh.write(DESCRIPTION)
robot = xjoint.Robot.from_toml("3j2c-mine.toml")
summary = robot.summary()

# --- 2. draw it --------------------------------------------------------------------------------------------------------
fig, axes = plt.subplots(1, 2, figsize=(8, 4.5))
for ax, deg in zip(axes, ([0, 0, 0], [20, 20, 20])):
    robot_figure(robot, np.radians(deg), ax=ax, title=f"alpha = {deg} deg")
fig.tight_layout()
fig.savefig("paper_to_robot-drawing.png", dpi=110)
plt.close(fig)

# --- 3. an equilibrium: the end effector at x = -0.08 m with the least tension ----------------------------------------
eq = robot.equilibrium({"x": -0.08}, f_min=10.0)
lines = [summary, "",
         f"equilibrium for x = -0.08 m: alpha = {np.degrees(eq.alpha).round(2).tolist()} deg, "
         f"tensions = {eq.tensions.round(2).tolist()} N (cable {robot.cables[eq.min_cable].name} at f_min), "
         f"residual {eq.residual:.1e} N m"]

# --- 4. choose a controller: the task-space CTC (seed 001 Eq. 11) or the PCTC (seed 001 §3.2) --------------------------
for name, ctrl in (("task-space CTC", xjoint.TaskCtc(robot, outputs="x")), ("PCTC", xjoint.Pctc(robot, outputs="x"))):
    model = xjoint.linearize(robot, ctrl, eq)
    lines.append(f"{name}: closed loop linearised at the equilibrium, largest real part of the poles "
                 f"{model.max_real:+.3f} 1/s, stable: {model.stable}")

# --- 5. map its stability over the reduced angle of the metamodule -----------------------------------------------------
axis = np.linspace(-80.0, 80.0, 81)
maps = {name: xjoint.stability_map(robot, law, axes=np.radians([axis])) for name, law in
        (("task-space CTC", xjoint.TaskCtc(robot, outputs="x")), ("PCTC", xjoint.Pctc(robot, outputs="x")))}
fig, ax = plt.subplots(figsize=(7, 3.5))
for name, smap in maps.items():
    ax.plot(axis, smap.max_real, label=name)
    lines.append(f"{name}: unstable on {100 * smap.unstable_share:.0f} % of the feasible equilibria")
ax.axhline(0.0, color="k", lw=0.8)
ax.set_xlabel("reduced angle of the metamodule [deg]")
ax.set_ylabel("largest real part of the poles [1/s]")
ax.set_yscale("symlog", linthresh=1.0)
ax.legend()
fig.tight_layout()
fig.savefig("paper_to_robot-stability.png", dpi=110)
plt.close(fig)

# --- 6. simulate it: PCTC, x from -0.08 m to -0.12 m in 1.5 s, motor friction in the plant ------------------------------
path = trajectory.cycloidal([-0.08], [-0.12], 1.5).pause(0.5).then([-0.04], 1.5)
run = xjoint.simulate(robot, xjoint.Pctc(robot, outputs="x", f_max=150.0), path, duration=4.0, alpha0=eq.alpha,
                      plant=xjoint.PlantOptions(motor_friction=True))
fig, (ax1, ax2) = plt.subplots(2, 1, figsize=(7, 5), sharex=True)
ax1.plot(run.t, run.q_d[:, 0], "k--", label="reference")
ax1.plot(run.t, run.ee[:, 0], label="x")
ax1.set_ylabel("x [m]")
ax1.legend()
ax2.plot(run.t, run.tensions, label=[c.name for c in robot.cables])
ax2.set_ylabel("tension [N]")
ax2.set_xlabel("t [s]")
ax2.legend()
fig.tight_layout()
fig.savefig("paper_to_robot-simulation.png", dpi=110)
plt.close(fig)
error = np.max(np.abs(run.ee[:, 0] - run.q_d[:, 0]))
lines.append(f"simulation: {len(run.t)} control periods, stopped: {run.stopped}, largest tracking error {error * 1e3:.2f} mm")

# --- 7. identify it: the motor dry friction f_s from the run, as seed 003 §5 does on the 3-X robot ---------------------
data = ident.measurements_from_simulation(run, camera_noise=0.0)
samples = ident.prepare(robot, data, alpha0=eq.alpha)
fit = ident.identify_friction(robot, samples)
for name, value, sigma, truth in zip(fit.names, fit.values, fit.sigma, [0.8, 0.6]):
    lines.append(f"identified {name} = {value:.3f} N +- {2 * sigma:.3f} (2 sigma), plant {truth} N")
with open("paper_to_robot-output.txt", "w") as fh:
    fh.write("\n".join(lines) + "\n")
print("\n".join(lines[1:]))
assert run.stopped is None and error < 5e-3, (run.stopped, error)
assert np.allclose(fit.values, [0.8, 0.6], rtol=0.2), fit.values
