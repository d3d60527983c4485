"""The spatial joint CTC and force laws from Python (xjoint.spatial): the joint controller on a
fully actuated robot on a base, the tilted-wall example (examples/spatial_tilted_wall.py), the
PHFMC on the same wall, and the errors that name their field."""

import importlib.util
import os

import numpy as np
import pytest

import xjoint
from xjoint.trajectory import Trajectory

EXAMPLE = os.path.join(os.path.dirname(__file__), "..", "..", "examples", "spatial_tilted_wall.py")


def fully_actuated_on_a_base() -> xjoint.SpatialRobot:
    """seed 003's 3-X robot (3 joints, 4 cables) on 4j3c-spatial's base."""
    text = xjoint.preset_toml("3x-fully-actuated") + (
        "\n[spatial]\njoint_planes_deg = 0.0\n\n[spatial.base]\naxis = [0.0, 1.0, 0.0]\n"
        "inertia = 5e-3\nviscous = 0.01\ntorque_max = 5.0\n")
    return xjoint.SpatialRobot.from_toml_string(text)


def test_joint_controller_tracks_psi_and_the_bending_with_the_designed_poles():
    robot = fully_actuated_on_a_base()
    q0 = np.r_[0.0, robot.rest_pose()]
    goal = q0 + np.array([np.radians(45.0), 0.1, -0.1, 0.15])
    ctrl = xjoint.SpatialJointController(robot, omega=15.0, f_min=2.0, f_max=150.0)
    run = xjoint.simulate_spatial(robot, ctrl, Trajectory(q0).then(goal, 1.5, "quintic").pause(0.5), q0=q0)
    error = np.abs(run.outputs - run.reference).max()
    assert error < 5e-3, error
    assert run.tensions.min() >= 2.0 - 1e-9 and run.tensions.max() <= 150.0 + 1e-9
    assert abs(run.q[-1, 0] - goal[0]) < 1e-3
    # the loop's linearisation (the whole plant, by differences) has the designed poles
    model = xjoint.linearize_spatial(robot, ctrl, np.r_[0.0, goal[1:]])
    ours, designed = np.sort_complex(model.poles), np.sort_complex(ctrl.designed_poles())
    assert np.allclose(ours, designed, rtol=1e-3, atol=1e-3), (ours, designed)


def test_the_tilted_wall_example_holds_the_set_force():
    spec = importlib.util.spec_from_file_location("spatial_tilted_wall", EXAMPLE)
    assert spec is not None and spec.loader is not None
    example = importlib.util.module_from_spec(spec)
    spec.loader.exec_module(example)
    figures = example.run()
    assert abs(figures["force"] - figures["set_force"]) < 0.05 * figures["set_force"], figures
    assert 10.0 - 1e-9 <= figures["tension_min"] and figures["tension_max"] <= 92.3 + 1e-9, figures
    assert figures["psi"] > 0.1, figures  # the base turned to the wall's point, 4 cm out of the chain's plane
    assert figures["max_real_part"] < 0.0, figures


def test_phfmc_holds_the_normal_force_and_the_sensor_reads_the_wall():
    robot = xjoint.SpatialRobot.preset("4j3c-spatial")
    tilt = np.radians(25.0)
    wall = xjoint.SpatialWall([-0.22, 0.34, 0.04], [np.cos(tilt), 0.0, np.sin(tilt)])
    start = wall.point + 0.002 * wall.normal
    held = robot.equilibrium({"x": start[0], "y": start[1], "z": start[2]}, f_min=10.0, f_max=92.3)
    ctrl = xjoint.SpatialPhfmc(robot, wall, f_min=10.0, f_max=92.3)
    s0 = ctrl.coordinates(held.q)
    assert np.allclose(s0, [0.0, 0.0, 0.002], atol=1e-6)
    run = xjoint.simulate_spatial(robot, ctrl, Trajectory(s0).pause(3.0), q0=held.q, wall=wall, desired_force=3.0)
    steady = run.t > run.t[-1] - 0.5
    force = run.force[steady] @ wall.normal
    assert abs(force.mean() - 3.0) < 0.05 * 3.0, force.mean()
    # the sensor reads the wall's spring k e n (e from the logged end effector), nothing tangential
    e = wall.penetration(run.ee[-1])
    assert np.allclose(run.force[-1], wall.stiffness * e * wall.normal, rtol=1e-3, atol=1e-6)
    model = xjoint.linearize_spatial_contact(robot, ctrl, wall, s0, np.r_[run.q[-1], run.q_dot[-1], ctrl.state],
                                             desired_force=3.0)
    assert model.stable, model.max_real_part


def test_errors_name_the_field():
    robot = xjoint.SpatialRobot.preset("4j3c-spatial")
    with pytest.raises(xjoint.XjointError, match="fully actuated"):
        xjoint.SpatialJointController(robot)
    with pytest.raises(xjoint.XjointError, match="wall.normal"):
        xjoint.SpatialWall([0.0, 0.0, 0.0], [0.0, 0.0, 0.0])
    with pytest.raises(xjoint.XjointError, match="wall.stiffness"):
        xjoint.SpatialWall([0.0, 0.0, 0.0], [1.0, 0.0, 0.0], stiffness=-1.0)
    wall = xjoint.SpatialWall([-0.22, 0.34, 0.04], [1.0, 0.0, 0.0])
    with pytest.raises(xjoint.XjointError, match="M_d"):
        xjoint.SpatialAdmittance(robot, wall, m_d=0.0)
    ctrl = xjoint.SpatialPhfmc(robot, wall)
    s0 = ctrl.coordinates(np.r_[0.0, robot.rest_pose()])
    with pytest.raises(xjoint.XjointError, match="desired_force"):
        xjoint.simulate_spatial(robot, ctrl, Trajectory(s0).pause(0.01), wall=wall)
