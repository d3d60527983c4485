"""Scenario files of spatial robots: a scenario run equals the same run built by hand through
the Python API bit for bit; its log, summary and 3D player from ``xjoint simulate``; the log read
back by ``xjoint view``; bad files name the field (exit 2 on the command line)."""

import json
import math
import os

import numpy as np
import pytest

import xjoint
from xjoint import scenario
from xjoint.cli import main
from xjoint.trajectory import Trajectory

EXAMPLES = os.path.join(os.path.dirname(__file__), "..", "..", "examples")
PICK = os.path.join(EXAMPLES, "spatial-4j3c-pick-and-place.toml")
NECK = os.path.join(EXAMPLES, "spatial-neck-6j3c-look-around.toml")

BASE = """
name = "s"
[robot]
preset = "4j3c-spatial"
[controller]
kind = "pctc"
outputs = ["psi", "xl", "yl"]
[trajectory]
moves = [{ to = [0.3, 0.3, 0.18], duration = 0.3 }]
[simulation]
duration = 0.4
"""


def _fields(run: xjoint.SpatialRun) -> dict:
    return {k: getattr(run, k) for k in ("t", "q", "q_dot", "outputs", "reference", "tensions", "base_torque", "ee",
                                          "saturated")}


def test_the_pick_and_place_file_is_the_run_built_by_hand():
    sc = scenario.load(PICK)
    assert sc.spatial
    (run,) = sc.run_spatial()
    robot = xjoint.SpatialRobot.preset("4j3c-spatial")
    ctrl = xjoint.SpatialController(robot, law="pctc", outputs=("x", "y", "z"), omega=10.0)
    q0 = np.r_[0.0, robot.rest_pose()]
    start = ctrl.task_values(q0, np.zeros(robot.n_dof))[0]
    pick, back = [0.151922, 0.151930, -0.263136], [0.323843, 0.181930, 0.0]
    traj = Trajectory(start).pause(0.5).then(pick, 1.5, "quintic").pause(0.5).then(back, 1.5, "quintic").pause(0.5)
    by_hand = xjoint.simulate_spatial(robot, ctrl, traj, q0=q0, duration=4.5, control_period=1e-3, plant_step=2e-4)
    for name, value in _fields(by_hand).items():
        assert np.array_equal(getattr(run.result, name), value), name
    # and the run does what the file asks: it ends back at the start, tensions within the robot's limits
    s = run.summary()
    p = robot.parameters().planar
    assert s["tension_min"] >= p.f_min - 1e-9 and s["tension_max"] <= p.f_max + 1e-9
    assert np.abs(run.result.ee[-1] - start).max() < 2e-3
    assert s["tracking_error_max"] == pytest.approx(float(np.linalg.norm(run.result.outputs - run.result.reference,
                                                                          axis=1).max()))
    # the file's "back" point is the rest pose's end effector (to the 6 digits written)
    np.testing.assert_allclose(start, back, atol=1e-6)


def test_the_neck_file_holds_its_tip_while_the_base_turns():
    sc = scenario.load(NECK)
    look, spin = sc.run_spatial()
    assert [look.label, spin.label] == ["look around", "steady rotation at 2 rad/s"]
    robot = look.robot
    assert robot.n_cables == 3 and robot.has_base
    # the start is the equilibrium of the file's targets, built by hand
    eq = robot.equilibrium({"xl": 0.06, "zl": -0.04, "psi": 0.0})
    assert np.abs(look.result.outputs[0] - [0.0, 0.06, -0.04]).max() < 1e-6
    np.testing.assert_allclose(look.settings["q0"], eq.q, atol=0.0)
    # a quarter turn of the base, then back; the spin variant's base angle follows 2 rad/s
    assert look.result.q[:, 0].max() == pytest.approx(math.pi / 2, abs=0.02)
    t_end = spin.result.t[-1]
    assert spin.result.q[-1, 0] == pytest.approx(2.0 * t_end, rel=0.02)
    assert np.abs(spin.result.outputs[-1, 1:] - [0.06, -0.04]).max() < 2e-3  # the tip held in the turning frame


def test_cli_simulate_writes_the_log_the_summary_and_the_player(tmp_path, capsys):
    out = tmp_path / "out"
    assert main(["simulate", BASE_FILE(tmp_path), "-o", str(out)]) == 0
    printed = capsys.readouterr().out
    assert "tracking error" in printed and "tensions in" in printed
    for name in ("s-0.csv", "s-0.png", "s-0.html", "s-summary.json"):
        assert (out / name).stat().st_size > 100, name
    (run,) = scenario.load(BASE_FILE(tmp_path)).run_spatial()
    summary = json.loads((out / "s-summary.json").read_text())
    assert summary["runs"][0] == json.loads(json.dumps(run.summary()))
    # the log holds the run exactly (17 digits) and xjoint view reads it back into the 3D player
    back, outputs = scenario.read_spatial_csv(str(out / "s-0.csv"), run.robot)
    assert outputs == ["psi", "xl", "yl"]
    for name, value in _fields(run.result).items():
        assert np.array_equal(getattr(back, name), value), name
    assert "three" in (out / "s-0.html").read_text().lower()
    page = tmp_path / "view.html"
    assert main(["view", str(out / "s-0.csv"), "--robot", "4j3c-spatial", "-o", str(page)]) == 0
    assert page.stat().st_size > 1000
    # the log of another robot is refused by its column
    assert main(["view", str(out / "s-0.csv"), "--robot", "neck-6j4c-spatial", "-o", str(page)]) == 2
    assert "alpha4" in capsys.readouterr().err


def BASE_FILE(tmp_path) -> str:  # noqa: N802 - a file of BASE
    f = tmp_path / "s.toml"
    f.write_text(BASE)
    return str(f)


@pytest.mark.parametrize("patch, field", [
    (('kind = "pctc"', 'kind = "phfmc"'), "controller.kind"),
    (('outputs = ["psi", "xl", "yl"]', 'outputs = ["psi", "xl", "w"]'), "controller.outputs"),
    (('outputs = ["psi", "xl", "yl"]', 'outputs = ["xl", "yl"]'), "controller.outputs"),
    (('outputs = ["psi", "xl", "yl"]', 'outputs = "xy"'), "controller.outputs"),
    (('kind = "pctc"', 'kind = "pctc"\nm_d = 2.0'), "controller.m_d"),
    (('kind = "pctc"', 'kind = "pctc"\nmodel = { f_v = 0.2 }'), "controller.model"),
    (('kind = "pctc"', 'kind = "pctc"\nomega = -1.0'), "controller.omega"),
    (('kind = "pctc"', 'kind = "pctc"\nwings = 2'), "controller.wings"),
    (("[simulation]", '[plant]\ncables = "springy"\n[simulation]'), "plant.cables"),
    (("[simulation]", '[plant]\nmotor_friction = 1\n[simulation]'), "plant.motor_friction"),
    (("[simulation]", '[plant]\njoint_stops = [{ joint = 5, upper = 10.0 }]\n[simulation]'), "plant.joint_stops[0].joint"),
    (("[simulation]", '[plant]\nengine = "mujoco"\n[simulation]'), "plant.engine"),
    (("[simulation]", '[sensors]\njoints = "cameras"\n[simulation]'), "sensors.joints"),
    (("[simulation]", '[sensors]\nvelocity_filter_hz = -30.0\n[simulation]'), "sensors.velocity_filter_hz"),
    (("[simulation]", "[environment.wall]\nposition = 0.1\n[simulation]"), "environment.wall"),
    (("duration = 0.4", "duration = 0.4\nsubsteps = 5"), "simulation.substeps"),
    (("duration = 0.4", "duration = 0.4\nplant_step = 0.01"), "simulation.plant_step"),
    (("duration = 0.4", "duration = 0.4\nspin = \"fast\""), "simulation.spin"),
    (('preset = "4j3c-spatial"', 'preset = "4j3c-spatial"\nchanges = { f_v = 0.2 }'), "robot.changes"),
    (('preset = "4j3c-spatial"', 'preset = "4j3c-spatial"\nstart = { w = 1.0 }'), "robot.start.w"),
    (('preset = "4j3c-spatial"', 'preset = "4j3c-spatial"\nstart = { xl = 5.0 }'), "robot.start"),
    (('preset = "4j3c-spatial"', 'preset = "4j3c-spatial"\nalpha0 = [0.1, 0.1]'), "robot.alpha0"),
    (("to = [0.3, 0.3, 0.18]", "to = [0.3, 0.3]"), "trajectory.moves[0].to"),
    (("to = [0.3, 0.3, 0.18]", "to_deg = [10.0, 0.3, 0.18]"), "trajectory.moves[0].to_deg"),
    (("to = [0.3, 0.3, 0.18]", "to_pose = [0.1, 0.2]"), "trajectory.moves[0].to_pose"),
])
def test_bad_spatial_scenarios_name_the_field(patch, field, tmp_path, capsys):
    old, new = patch
    assert old in BASE
    text = BASE.replace(old, new, 1)
    with pytest.raises(scenario.ScenarioError, match=field.replace("[", r"\[").replace("]", r"\]")):
        scenario.loads(text, origin="bad.toml")
    f = tmp_path / "bad.toml"
    f.write_text(text)
    assert main(["simulate", str(f), "-o", str(tmp_path / "out")]) == 2
    assert field in capsys.readouterr().err


def test_a_spatial_robot_file_and_the_planar_entry_points():
    robot_file = os.path.abspath(os.path.join(EXAMPLES, "studies", "spatial-neck-6j3c.toml"))
    text = BASE.replace('preset = "4j3c-spatial"', f'file = "{robot_file}"\nstart = {{ xl = 0.06, zl = -0.04 }}')
    text = text.replace('["psi", "xl", "yl"]', '["psi", "xl", "zl"]').replace("to = [0.3, 0.3, 0.18]", "to = [0.0, 0.06, -0.03]")
    sc = scenario.loads(text)
    assert sc.spatial and sc.run_spatial()[0].robot == xjoint.SpatialRobot.from_toml(robot_file)
    with pytest.raises(scenario.ScenarioError, match="run_spatial"):
        sc.run()  # a planar run of a spatial robot is refused by name
    planar = scenario.loads(BASE.replace('preset = "4j3c-spatial"', 'preset = "2j2c"').replace('["psi", "xl", "yl"]', '"x"')
                            .replace("to = [0.3, 0.3, 0.18]", "to = [0.1]"))
    assert not planar.spatial
