"""The spatial plant's options (issue 29 item 4): the planar plant's PlantOptions and SensorOptions
taken by ``simulate_spatial`` and by spatial scenario files; checked against invariants and limits
(the Rust tests hold the plant to the planar plant at phi = 0 and to its energy)."""

from __future__ import annotations

import numpy as np
import pytest
from scipy import signal

import xjoint
from xjoint import _native, scenario
from xjoint.errors import XjointError
from xjoint.trajectory import Trajectory

PERIOD, STEP = 1e-3, 2e-4


def _hold(duration: float = 0.3):
    robot = xjoint.SpatialRobot.preset("4j3c-spatial")
    ctrl = xjoint.SpatialController(robot, law="pctc", outputs=("x", "y", "z"), omega=10.0)
    q0 = np.r_[0.0, robot.rest_pose()]
    start = ctrl.task_values(q0, np.zeros(robot.n_dof))[0]
    traj = Trajectory(start).then(start + np.array([0.0, -0.01, 0.01]), duration, "quintic")
    return robot, ctrl, q0, traj


def test_stiff_elastic_cables_approach_the_rigid_run():
    """Elastic cables of growing stiffness converge on the rigid-cable run (the motors'
    inertia moves from M to the motor states, the tension from the command to k x_c)."""
    robot, ctrl, q0, traj = _hold()
    rigid = xjoint.simulate_spatial(robot, ctrl, traj, q0=q0, control_period=PERIOD, plant_step=STEP)
    gaps = []
    for k, step in ((2e3, 1e-4), (2e4, 2e-5), (2e5, 5e-6)):
        ctrl = xjoint.SpatialController(robot, law="pctc", outputs=("x", "y", "z"), omega=10.0)
        plant = xjoint.PlantOptions(cables="elastic", k=[k] * 3, c_a=[2.0] * 3)
        run = xjoint.simulate_spatial(robot, ctrl, traj, q0=q0, control_period=PERIOD, plant_step=step, plant=plant)
        # the run starts with every elongation zero (slack), then the motors stretch the cables
        assert run.elongation.shape == (len(run.t), 3) and np.all(run.elongation[0] == 0.0)
        assert np.all(run.elongation[-1] > 0.0) and np.all(run.cable_tensions[-1] > 0.0)
        gaps.append(float(np.abs(run.q - rigid.q).max()))
    # measured: 9.8e-3, 3.6e-3, 4.0e-4 rad
    assert gaps[0] > gaps[1] > gaps[2], gaps
    assert gaps[2] < 1e-3, gaps


@pytest.mark.parametrize("law", ["atan", "stribeck", "lugre"])
def test_motor_friction_takes_the_tension_the_controller_does_not_know(law, tmp_path):
    """The motors' friction, in the robot's law, lowers the cables' tension below the commands
    while the cables reel in and raises none above them (rigid cables)."""
    base = _native.spatial_preset_toml("4j3c-spatial")
    extra = {"atan": "f_s = 3.0\nc_s = 5.0",
             "stribeck": 'f_s = 3.0\nmotor_model = "stribeck"\nf_breakaway = 4.0\nstribeck_velocity = 2.0',
             "lugre": 'f_s = 3.0\nmotor_model = "lugre"\nf_breakaway = 4.0\nstribeck_velocity = 2.0\nlugre_sigma0 = 500.0'}
    text = base.replace("[friction]\n", f"[friction]\n{extra[law]}\n", 1)
    assert text != base
    robot = xjoint.SpatialRobot.from_toml_string(text)
    ctrl = xjoint.SpatialController(robot, law="pctc", outputs=("x", "y", "z"), omega=10.0)
    q0 = np.r_[0.0, robot.rest_pose()]
    start = ctrl.task_values(q0, np.zeros(robot.n_dof))[0]
    traj = Trajectory(start).then(start + np.array([0.02, -0.02, 0.03]), 0.5, "quintic")
    run = xjoint.simulate_spatial(robot, ctrl, traj, q0=q0, control_period=PERIOD, plant_step=5e-5,
                                  plant=xjoint.PlantOptions(motor_friction=True))
    loss = run.tensions - run.cable_tensions
    assert loss.max() > 1.0 and loss.max() <= 4.0 + 1e-6, loss.max()
    ideal = xjoint.simulate_spatial(robot, xjoint.SpatialController(robot, law="pctc", outputs=("x", "y", "z"),
                                                                     omega=10.0),
                                    traj, q0=q0, control_period=PERIOD, plant_step=5e-5)
    np.testing.assert_array_equal(ideal.cable_tensions, ideal.tensions)
    assert run.tracking_error.max() > ideal.tracking_error.max()


def test_sensors_quantise_the_angles_and_filter_the_rates():
    robot, ctrl, q0, traj = _hold()
    res = 2 * np.pi / 2**12
    sensors = xjoint.SensorOptions(joints="encoders", joint_resolution=res, velocity_filter_hz=30.0)
    run = xjoint.simulate_spatial(robot, ctrl, traj, q0=q0, control_period=PERIOD, plant_step=STEP, sensors=sensors)
    # the base encoder: multiples of the resolution, within half of it of the true angle
    psi = run.q_measured[:, 0]
    np.testing.assert_allclose(psi / res, np.round(psi / res), atol=1e-9)
    assert np.abs(psi - run.q[:, 0]).max() <= res / 2 + 1e-12
    # the joints' encoders (seed 001 Eq. 38 on quantised bar angles): close to the truth, not equal
    err = np.abs(run.q_measured[:, 1:] - run.q[:, 1:])
    assert 0 < err.max() < 4 * res
    # the rates: SciPy's third-order Butterworth (bilinear, prewarped) on the backward differences of
    # the measured angles, started at steady state on the true rate of the first sample
    b, a = signal.butter(3, 30.0, fs=1.0 / PERIOD)
    u = np.vstack([run.q_dot[:1], np.diff(run.q_measured, axis=0) / PERIOD])
    for c in range(robot.n_dof):
        expected = signal.lfilter(b, a, u[:, c], zi=signal.lfilter_zi(b, a) * u[0, c])[0]
        np.testing.assert_allclose(run.q_dot_measured[:, c], expected, rtol=0, atol=1e-9 * np.abs(expected).max())
    ideal = xjoint.simulate_spatial(robot, xjoint.SpatialController(robot, law="pctc", outputs=("x", "y", "z"),
                                                                     omega=10.0),
                                    traj, q0=q0, control_period=PERIOD, plant_step=STEP)
    np.testing.assert_array_equal(ideal.q_measured, ideal.q)
    np.testing.assert_array_equal(ideal.q_dot_measured, ideal.q_dot)


def test_bad_plant_options_are_named_for_spatial_robots():
    robot, ctrl, q0, traj = _hold(0.05)
    with pytest.raises(XjointError, match="plant.cables"):
        xjoint.simulate_spatial(robot, ctrl, traj, q0=q0, plant=xjoint.PlantOptions(cables="elastic"))
    stop = xjoint.JointStop(joint=4, lower=-0.1, upper=0.1, stiffness=10.0, damping=0.0)
    with pytest.raises(XjointError, match=r"plant.joint_stops\[0\]"):
        xjoint.simulate_spatial(robot, ctrl, traj, q0=q0, plant=xjoint.PlantOptions(joint_stops=[stop]))
    with pytest.raises(XjointError, match="plant_step"):
        xjoint.simulate_spatial(robot, ctrl, traj, q0=q0, plant_step=1e-3,
                                plant=xjoint.PlantOptions(cables="elastic", k=[1e7] * 3, c_a=[3000.0] * 3))
    with pytest.raises(XjointError, match="sensors.velocity_filter_hz"):
        xjoint.simulate_spatial(robot, ctrl, traj, q0=q0, sensors=xjoint.SensorOptions(velocity_filter_hz=900.0))


SCENARIO = """
name = "s"
[robot]
preset = "4j3c-spatial"
[controller]
kind = "pctc"
outputs = ["x", "y", "z"]
[trajectory]
moves = [{ pause = 0.2 }]
[plant]
cables = "elastic"
k = [20000.0, 20000.0, 20000.0]
c_a = [2.0, 2.0, 2.0]
motor_friction = true
f_max = 80.0
joint_stops = [{ joint = 2, lower_deg = -30.0, upper_deg = 30.0 }]
[sensors]
joints = "encoders"
joint_resolution_bits = 14
velocity_filter_hz = 30.0
[simulation]
duration = 0.2
plant_step = 0.00005
"""


def test_a_spatial_scenario_takes_the_plant_and_sensor_tables():
    """The planar scenario's [plant] and [sensors] tables, with their names, on a spatial robot:
    the run equals the one built by hand."""
    (run,) = scenario.loads(SCENARIO, origin="s.toml").run_spatial()
    robot = xjoint.SpatialRobot.preset("4j3c-spatial")
    ctrl = xjoint.SpatialController(robot, law="pctc", outputs=("x", "y", "z"), omega=10.0)
    q0 = np.r_[0.0, robot.rest_pose()]
    traj = Trajectory(ctrl.task_values(q0, np.zeros(robot.n_dof))[0]).pause(0.2)
    plant = xjoint.PlantOptions(cables="elastic", k=[2e4] * 3, c_a=[2.0] * 3, motor_friction=True, f_max=80.0,
                                joint_stops=[xjoint.JointStop(joint=1, lower=-np.radians(30.0), upper=np.radians(30.0),
                                                              stiffness=100.0, damping=1.0)])
    sensors = xjoint.SensorOptions(joints="encoders", joint_resolution=2 * np.pi / 2**14, velocity_filter_hz=30.0)
    by_hand = xjoint.simulate_spatial(robot, ctrl, traj, q0=q0, duration=0.2, control_period=1e-3, plant_step=5e-5,
                                      plant=plant, sensors=sensors)
    for name in ("q", "q_measured", "tensions", "cable_tensions", "elongation"):
        assert np.array_equal(getattr(run.result, name), getattr(by_hand, name)), name
    assert np.all(run.result.elongation[-1] > 0.0)
