"""Scenario files: every example loads, bad files name the field, the CLI writes CSV and PNG."""

import glob
import os

import numpy as np
import pytest

from xjoint import scenario
from xjoint.cli import main

EXAMPLES = os.path.join(os.path.dirname(__file__), "..", "..", "examples")

BASE = """
name = "t"
[robot]
preset = "2j2c"
[controller]
kind = "pctc"
outputs = "x"
[trajectory]
moves = [{ to_pose_deg = [10.0, 10.0], duration = 0.5 }]
[simulation]
duration = 0.6
"""


def test_every_example_loads():
    files = sorted(glob.glob(os.path.join(EXAMPLES, "*.toml")))
    assert len(files) >= 7
    for f in files:
        s = scenario.load(f)
        assert s.variants()


@pytest.mark.parametrize("patch, field", [
    (("omega", 'omega = "fast"'), "controller.omega"),
    (('kind = "pctc"', 'kind = "pid"'), "controller.kind"),
    (("duration = 0.6", "duration = -1.0"), "simulation.duration"),
    (("duration = 0.6", "duration = 0.6\nsubsteps = 0"), "simulation.substeps"),
    (("duration = 0.6", "duration = 0.6\nintegrator = \"euler\""), "simulation.integrator"),
    (("[simulation]", "[sensors]\njoints = \"camera\"\n[simulation]"), "sensors.joints"),
    (("[simulation]", "[plant]\njoint_stops = [{ joint = 7, upper = 0.1 }]\n[simulation]"), "plant.joint_stops[0].joint"),
    (("[simulation]", "[environment.wall]\nnormal_sign = 1.0\n[simulation]"), "environment.wall.position"),
    (("[simulation]", "[environment]\nwind = 3.0\n[simulation]"), "environment.wind"),
    (("duration = 0.5 }", "duration = 0.5, speed = 2 }"), "trajectory.moves[0].speed"),
    (("preset = \"2j2c\"", "preset = \"nope\""), "robot.preset"),
    (("outputs = \"x\"", "outputs = \"x\"\nmodel = { pulley_radius = -1.0 }"), "controller.model"),
    (("outputs = \"x\"", "outputs = \"x\"\nmodel = { wheels = 4 }"), "controller.model"),
])
def test_bad_scenarios_name_the_field(patch, field):
    old, new = patch
    text = BASE.replace("outputs = \"x\"", "outputs = \"x\"\nomega = 10.0") if old == "omega" else BASE
    text = text.replace("omega = 10.0", new) if old == "omega" else text.replace(old, new)
    with pytest.raises(scenario.ScenarioError, match=field.replace("[", r"\[").replace("]", r"\]")):
        scenario.loads(text, origin="bad.toml")


def test_controller_model_drives_the_controller_and_the_estimator():
    """[controller] model: seed 003 Table 3's control without pulleys on the robot with them."""
    text = """
name = "t"
[robot]
preset = "3x-fully-actuated"
[controller]
kind = "joint-ctc"
f_max = 100.0
[trajectory]
moves = [{ to_deg = [30.0, 20.0, 10.0], duration = 1.0 }]
[plant]
motor_friction = true
f_max = 100.0
[sensors]
joints = "motor-encoders"
[simulation]
control_period = 0.002
duration = 1.5
"""
    same = scenario.loads(text).run()[0]
    without_pulleys = text.replace('f_max = 100.0\n[trajectory]', 'f_max = 100.0\nmodel = { pulley_radius = 0.0 }\n[trajectory]')
    other = scenario.loads(without_pulleys).run()[0]
    assert other.controller.robot.description()["geometry"]["pulley_radius"] == 0.0
    assert same.robot.description()["geometry"]["pulley_radius"] > 0.0  # the plant keeps its pulleys
    e_same = np.abs(same.result.alpha - same.result.alpha_measured).mean()
    e_other = np.abs(other.result.alpha - other.result.alpha_measured).mean()
    assert e_same < 1e-3 < e_other  # the estimate of Eq. 35 with Z of r = 0 is off


def test_variants_override_and_run():
    text = BASE + '\n[[variants]]\nlabel = "a"\n[[variants]]\nlabel = "b"\ncontroller = { kind = "task-ctc" }\n'
    runs = scenario.loads(text).run()
    assert [r.label for r in runs] == ["a", "b"]
    assert type(runs[1].controller).__name__ == "TaskCtc"
    np.testing.assert_allclose(np.degrees(runs[0].result.alpha[-1]), [10.0, 10.0], atol=0.5)


def test_cli_simulate_writes_csv_and_png(tmp_path, capsys):
    f = tmp_path / "s.toml"
    f.write_text(BASE)
    assert main(["simulate", str(f), "-o", str(tmp_path / "out")]) == 0
    csv = tmp_path / "out" / "t-0.csv"
    header = csv.read_text().splitlines()[0].split(",")
    for col in ("t", "alpha0", "x", "q_d0", "f0", "theta0", "lambda", "w0", "Gamma0", "f_ext_x"):
        assert col in header
    assert (tmp_path / "out" / "t.png").stat().st_size > 1000
    bad = tmp_path / "bad.toml"
    bad.write_text(BASE.replace('kind = "pctc"', 'kind = 3'))
    assert main(["simulate", str(bad)]) == 2
    assert "controller.kind" in capsys.readouterr().err


def test_prototype_runs_keep_the_papers_outcomes():
    """seed 001 §5.2 (Figs. 20-23): CTC follows 1 -> 2 but goes unstable on the way 1 -> 3; PCTC follows
    1 -> 2 and the whole sequence 1 -> 3 -> 4 -> 1 -> 2 (configurations chosen on our stability map)."""
    runs = scenario.load(os.path.join(EXAMPLES, "seed001-fig20-23-3j3c.toml")).run()
    outcome = {run.label.split(":")[0]: run.result.stopped for run in runs}
    assert outcome["Fig. 20"] is None and outcome["Fig. 22"] is None and outcome["Fig. 23"] is None
    assert outcome["Fig. 21"] is not None and "tension" in outcome["Fig. 21"][1]


def test_obstacle_blocks_joint_1_and_the_end_effector_still_tracks():
    """seed 001 §5.3 (Fig. 26): alpha_1 stops at the obstacle, joints 2 and 3 keep the end effector on its path."""
    (run,) = scenario.load(os.path.join(EXAMPLES, "seed001-fig26-obstacle-3j3c.toml")).run()
    r = run.result
    assert r.stopped is None
    a1 = np.degrees(r.alpha[:, 0])
    blocked = np.nonzero(a1 > 47.5)[0]
    assert blocked.size and np.ptp(a1[blocked[0]:]) < 1.0  # alpha_1 no longer moves once at the stop
    assert np.max(np.abs(r.ee[-1, :2] - r.q_d[-1])) < 1e-3


def test_one_name_per_controller():
    from xjoint.control import CONTROLLERS

    assert {k: c.__name__ for k, c in CONTROLLERS.items()} == {
        "task-ctc": "TaskCtc", "pctc": "Pctc", "phfmc": "Phfmc", "admittance": "Admittance",
        "contact-supervisor": "ContactSupervisor", "joint-ctc": "JointCtc"}


@pytest.mark.parametrize("old, new", [("ctc", "task-ctc"), ("supervisor", "contact-supervisor")])
def test_former_controller_names_are_refused_with_the_new_one(old, new):
    with pytest.raises(scenario.ScenarioError, match=f"controller.kind: '{old}' is now called '{new}'"):
        scenario.loads(BASE.replace('kind = "pctc"', f'kind = "{old}"'))
