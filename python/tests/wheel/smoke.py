"""Run by test_wheel.py with the python of a fresh virtual environment holding only the built
wheel and its dependencies (no cargo, no rustc on the PATH, not the checkout): what a user who
installed xjoint from the wheel does first. Prints one line per check; any failure raises."""

import os
import shutil
import subprocess
import sys
import tomllib

import numpy as np

import xjoint
from xjoint import trajectory

assert shutil.which("cargo") is None and shutil.which("rustc") is None, "a Rust toolchain is on the PATH"
package = os.path.dirname(xjoint.__file__)
assert package.startswith(sys.prefix), f"xjoint imported from {package}, not from the environment {sys.prefix}"
print(f"import: xjoint {xjoint.__version__} from {package}")

# the scenario and study files come with the wheel (what the report and the tutorials run)
from xjoint.papers import EXAMPLES  # noqa: E402

scenarios = sorted(os.listdir(EXAMPLES))
assert EXAMPLES == os.path.join(package, "examples") and "seed001-fig8-2j2c.toml" in scenarios, (EXAMPLES, scenarios)
assert "seed001-3j3c-springs.toml" in os.listdir(os.path.join(EXAMPLES, "studies"))
print(f"examples: {len([s for s in scenarios if s.endswith('.toml')])} scenario files in {EXAMPLES}")

robot = xjoint.Robot.preset("4j3c-force")
assert {"2j2c", "3j3c-degenerate", "4j3c-force", "3x-fully-actuated"} <= set(xjoint.presets()), xjoint.presets()
description = tomllib.loads(xjoint.preset_toml("4j3c-force"))  # the presets are compiled into the extension
assert description["joints"] == 4 and len(description["cables"]) == 3, description
print(f"preset: {robot.name}, {robot.n_joints} joints, {len(robot.cables)} cables")

eq = robot.equilibrium({"x": -0.20, "y": 0.25}, f_min=10.0)
assert eq.residual < 1e-6 and abs(min(eq.tensions) - 10.0) < 1e-6, (eq.residual, eq.tensions)
assert np.allclose(robot.end_effector(eq.alpha)[:2], [-0.20, 0.25], atol=1e-6)
print(f"equilibrium: alpha = {np.degrees(eq.alpha).round(2).tolist()} deg, tensions {np.round(eq.tensions, 2).tolist()} N")

ctrl = xjoint.Pctc(robot, outputs="xy", omega=12.0, f_min=10.0, f_max=92.3)
target = np.array([-0.20, 0.25])
f = ctrl.step(eq.alpha, np.zeros(robot.n_joints), (target, np.zeros(2), np.zeros(2)), dt=1e-3)
assert f.shape == (len(robot.cables),) and np.all(f >= 10.0 - 1e-9) and np.all(f <= 92.3 + 1e-9), f
print(f"controller step: tensions {np.round(f, 2).tolist()} N")

path = trajectory.cycloidal([-0.20, 0.25], [-0.22, 0.25], 0.5)
run = xjoint.simulate(robot, xjoint.Pctc(robot, outputs="xy"), path, duration=0.6, alpha0=eq.alpha)
assert run.stopped is None and len(run.t) > 500, (run.stopped, len(run.t))
err = np.max(np.abs(run.ee[-1, :2] - [-0.22, 0.25]))
assert err < 2e-3, err
print(f"simulation: {len(run.t)} periods, final error {err * 1e3:.3f} mm")

# the 3D player's three.js comes with the wheel (no npm, no checkout): a spatial run's page
from xjoint import view3d  # noqa: E402

spatial = xjoint.SpatialRobot.preset("4j3c-spatial")
spatial_ctrl = xjoint.SpatialController(spatial, outputs=("x", "y", "z"))
q0 = np.r_[0.0, spatial.rest_pose()]
spatial_start = spatial_ctrl.task_values(q0, np.zeros(spatial.n_dof))[0]
spatial_run = xjoint.simulate_spatial(spatial, spatial_ctrl, trajectory.Trajectory(spatial_start).pause(0.2), q0=q0)
page = view3d.spatial_player_html(spatial, spatial_run, title="smoke")
assert os.path.isfile(os.path.join(package, "_vendor", view3d.SCRIPT_NAME)) and "XJOINT_THREE" in page
print(f"3d player: {len(page)} characters, three.js from {os.path.join(package, '_vendor')}")

out = os.path.join(sys.argv[1] if len(sys.argv) > 1 else ".", "report")
xjoint_cli = os.path.join(os.path.dirname(sys.executable), "xjoint")
subprocess.run([xjoint_cli, "report", "--section", "statics", "-o", out], check=True)
index = open(os.path.join(out, "index.html"), encoding="utf-8").read()
assert "id='statics'" in index and "id='simulation'" not in index and "id='appendix'" not in index
assert "<a href='#findings-seed-001'>seed 001</a>" in index  # the section's findings in the summary
print(f"report: {out}/index.html, {len(os.listdir(out))} files")
