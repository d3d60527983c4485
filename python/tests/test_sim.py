"""Simulation: seed 001 Fig. 8 behaviour, the link with the linear analysis, cobot motion."""

import numpy as np

import xjoint
from xjoint import trajectory


def _eq(robot, deg):
    a = np.radians([deg, deg])
    return robot.equilibrium({"x": robot.end_effector(a)[0]}, f_min=10.0, start=a)


def test_fig8_ctc_diverges_and_pctc_does_not():
    robot = xjoint.Robot.preset("2j2c")
    x_end = robot.end_effector(np.radians([60.0, 60.0]))[0]
    path = trajectory.cycloidal([0.0], [x_end], 6.0)
    ctc = xjoint.simulate(robot, xjoint.TaskCtc(robot, outputs="x", omega=10.0, f_max=140.0), path, duration=8.0)
    assert ctc.stopped is not None and ctc.saturated.any()
    first = np.degrees(ctc.alpha[np.argmax(ctc.saturated)])
    assert np.all((first > 38.0) & (first < 48.0)), first
    last = np.degrees(ctc.alpha[-1])
    assert np.all((last > 40.0) & (last < 50.0)), last
    pctc = xjoint.simulate(robot, xjoint.Pctc(robot, outputs="x", omega=10.0, f_max=140.0), path, duration=8.0)
    assert pctc.stopped is None and not pctc.saturated.any()
    np.testing.assert_allclose(np.degrees(pctc.alpha[-1]), [60.0, 60.0], atol=0.05)


def test_simulated_decay_matches_the_dominant_pole():
    robot = xjoint.Robot.preset("2j2c")
    eq = _eq(robot, 20.0)
    x = robot.end_effector(eq.alpha)[0]
    model = xjoint.linearize(robot, xjoint.Pctc(robot, outputs="x", omega=10.0), eq)
    rate = model.poles.real.max()
    run = xjoint.simulate(robot, xjoint.Pctc(robot, outputs="x", omega=10.0), trajectory.Trajectory([x]), duration=3.0,
                          alpha0=eq.alpha + [1e-4, -1e-4], control_period=1e-4, substeps=2)
    dev = np.linalg.norm(run.alpha - eq.alpha, axis=1)
    sel = (run.t > 0.8) & (run.t < 2.5)
    fitted = np.polyfit(run.t[sel], np.log(dev[sel]), 1)[0]
    assert abs(fitted - rate) < 0.1 * abs(rate), (fitted, rate)
    # a configuration the analysis calls unstable grows
    eq = _eq(robot, 60.0)
    x = robot.end_effector(eq.alpha)[0]
    assert not xjoint.linearize(robot, xjoint.TaskCtc(robot, outputs="x"), eq).stable
    run = xjoint.simulate(robot, xjoint.TaskCtc(robot, outputs="x"), trajectory.Trajectory([x]), duration=1.0,
                          alpha0=eq.alpha + [1e-6, -1e-6])
    grew = np.linalg.norm(run.alpha[-1] - eq.alpha) > 1e-3 or run.stopped is not None
    assert grew


def test_cobot_moves_at_force_over_damping():
    robot = xjoint.Robot.preset("4j3c-force")
    eq = robot.equilibrium({"x": -0.12, "y": 0.33}, f_min=10.0)
    q = robot.end_effector(eq.alpha)[:2]
    ctrl = xjoint.Admittance(robot, m_d=1.0, d_d=40.0, k_d=0.0, omega=12.0)
    run = xjoint.simulate(robot, ctrl, trajectory.Trajectory(q), duration=1.5, alpha0=eq.alpha, user_force=[1.0, 0.0])
    assert run.stopped is None
    v = np.gradient(run.ee[:, 0], run.t)
    assert abs(v[-100:].mean() - 1.0 / 40.0) < 0.05 / 40.0, v[-100:].mean()


def test_admittance_and_phfmc_on_the_wall():
    robot = xjoint.Robot.preset("4j3c-force")
    eq = robot.equilibrium({"x": -0.20, "y": 0.25}, f_min=10.0)
    wall = xjoint.Wall(position=-0.22, normal_sign=1.0, stiffness=1e5, damping=200.0)
    # admittance: desired position 0.03 m behind the wall, K_d = 100 N/m -> 3 N (seed 000 §IV-A)
    path = trajectory.cycloidal([-0.20, 0.25], [-0.25, 0.25], 2.0)
    run = xjoint.simulate(robot, xjoint.Admittance(robot, m_d=1.0, d_d=40.0, k_d=100.0, omega=12.0), path,
                          duration=5.0, alpha0=eq.alpha, wall=wall)
    assert run.stopped is None
    assert abs(run.f_ext[-1, 0] - 3.0) < 0.05 * 3.0
    # contact supervisor: PCTC to the wall, then PHFMC holds 3 N while moving down along it
    path = trajectory.cycloidal([-0.20, 0.25], [-0.23, 0.25], 1.0).pause(1.0).then([-0.23, 0.15], 3.0).pause(1.0)
    run = xjoint.simulate(robot, xjoint.ContactSupervisor(robot, f_desired=3.0, omega=12.0), path, duration=6.0,
                          alpha0=eq.alpha, wall=wall)
    moving = (run.t > 2.5) & (run.t < 5.0)
    assert run.in_contact[moving].all()
    assert np.abs(run.f_ext[moving, 0] - 3.0).max() < 0.1
    assert abs(run.ee[-1, 1] - 0.15) < 1e-3
