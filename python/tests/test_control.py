"""Controllers and trajectories through the Python API."""

import numpy as np
import pytest

import xjoint
from xjoint import trajectory

RNG = np.random.default_rng(5)


@pytest.fixture(scope="module")
def robot():
    return xjoint.Robot.preset("4j3c-force")


def test_last_holds_the_diagnostics_of_the_last_step(robot):
    eq = robot.equilibrium({"x": -0.12, "y": 0.33}, f_min=10.0)
    q = robot.end_effector(eq.alpha)[:2]
    ctrl = xjoint.Pctc(robot, outputs="xy", omega=12.0)
    assert ctrl.last is None
    ctrl.step(eq.alpha, np.zeros(4), q)
    f2 = ctrl.step(eq.alpha + 0.01, np.zeros(4), q)  # read only after the second step
    np.testing.assert_array_equal(ctrl.last.tensions, f2)
    assert ctrl.last is ctrl.last  # read once per step
    # anything that runs the core afterwards leaves last as the step left it
    ctrl.step(eq.alpha, np.zeros(4), q)
    f3 = ctrl.last.tensions
    ctrl.output(eq.alpha + 0.05, np.zeros(4), q)
    ctrl.reset()
    np.testing.assert_array_equal(ctrl.last.tensions, f3)
    with pytest.raises(Exception):  # noqa: B017 (any error of the binding)
        ctrl.step(eq.alpha, np.zeros(3), q)  # wrong length
    assert ctrl.last is None


def test_every_controller_returns_the_equilibrium_tensions(robot):
    eq = robot.equilibrium({"x": -0.12, "y": 0.33}, f_min=10.0)
    q = robot.end_effector(eq.alpha)[:2]
    for ctrl in (xjoint.TaskCtc(robot, outputs="xy"), xjoint.Pctc(robot, outputs="xy"),
                 xjoint.Admittance(robot, outputs="xy", m_d=1.0, d_d=40.0, k_d=100.0)):
        f = ctrl.step(eq.alpha, np.zeros(4), q)
        np.testing.assert_allclose(f, eq.tensions, atol=1e-9)
        assert ctrl.last.min_cable == eq.min_cable
    wall = [3.0, 0.0]
    eq = robot.equilibrium({"x": -0.15, "y": 0.3}, f_min=10.0, f_ext=wall)
    q = robot.end_effector(eq.alpha)[:2]
    for ctrl in (xjoint.Phfmc(robot, f_desired=3.0), xjoint.ContactSupervisor(robot, f_desired=3.0)):
        f = ctrl.step(eq.alpha, np.zeros(4), {"q": q}, f_ext=wall)
        np.testing.assert_allclose(f, eq.tensions, atol=1e-9)
    assert ctrl.in_contact


def test_joint_ctc_on_the_3x_robot():
    robot = xjoint.Robot.preset("3x-fully-actuated")
    eq = robot.equilibrium({"alpha0": 0.3, "alpha1": -0.2, "alpha2": 0.4}, f_min=8.5)
    ctrl = xjoint.JointCtc(robot, omega=11.0, f_min=2.0, t_min=8.5)
    f = ctrl.step(eq.alpha, np.zeros(3), eq.alpha, dt=2e-3)
    np.testing.assert_allclose(f, eq.tensions, atol=1e-9)
    # moving: Z f = Gamma, and friction raises the lower bounds of the cables that unwind
    tr = trajectory.cycloidal(np.zeros(3), np.radians([50.0, 50.0, 50.0]), 3.0)
    q, qd, qdd = tr(1.5)
    f = ctrl.step(q, qd, (q, qd, qdd), dt=2e-3)
    np.testing.assert_allclose(robot.cable_matrix(q) @ f, ctrl.last.gamma, atol=1e-9)
    assert f.min() >= 2.0 - 1e-12
    no_friction = xjoint.JointCtc(robot, friction_compensation=False)
    f0 = no_friction.step(q, qd, (q, qd, qdd), dt=2e-3)
    assert not np.allclose(f0, f)


def test_task_ctc_gives_w_on_the_model(robot):
    ctrl = xjoint.TaskCtc(robot, outputs="xy", omega=10.0)
    done = 0
    for _ in range(30):
        a, v = RNG.uniform(-0.5, 0.5, 4), RNG.uniform(-0.3, 0.3, 4)
        ref = (robot.end_effector(a)[:2] + 0.01, np.array([0.05, 0.0]), np.array([0.1, -0.2]))
        try:
            f = ctrl.step(a, v, ref)
        except xjoint.XjointError as e:
            assert "not positive" in str(e)  # CTC cannot always keep the cables taut
            continue
        done += 1
        acc = robot.forward_dynamics(a, v, f)
        q_ddot = robot.jacobian(a, "xy") @ acc + robot.jacobian_dot_times(a, v, "xy")
        np.testing.assert_allclose(q_ddot, ctrl.last.w, rtol=1e-9, atol=1e-9)
    assert done >= 5


def test_state_interface(robot):
    ctrl = xjoint.Admittance(robot, outputs="xy", m_d=2.0, d_d=40.0, k_d=0.0)
    eq = robot.equilibrium({"x": -0.12, "y": 0.33}, f_min=10.0)
    q = robot.end_effector(eq.alpha)[:2]
    ctrl.step(eq.alpha, np.zeros(4), q, f_ext=[1.0, 0.0])
    s = ctrl.state
    assert s.shape == (6,)
    dsdt = ctrl.state_derivative(eq.alpha, np.zeros(4), q, f_ext=[1.0, 0.0])
    assert dsdt.shape == (6,) and dsdt[2] > 0  # q_r'' pushed by the force
    ctrl.state = np.zeros(6)
    np.testing.assert_array_equal(ctrl.state, 0.0)
    ctrl.reset()
    with pytest.raises(xjoint.XjointError, match="controller state"):
        ctrl.state = np.zeros(5)


def test_saturation_is_flagged(robot):
    ctrl = xjoint.Pctc(robot, omega=40.0, f_max=40.0)
    eq = robot.equilibrium({"x": -0.12, "y": 0.33}, f_min=10.0)
    f = ctrl.step(eq.alpha, np.zeros(4), robot.end_effector(eq.alpha)[:2] + [0.05, -0.05])
    assert f.max() <= 40.0 and ctrl.last.saturated.any()


def test_errors(robot):
    with pytest.raises(xjoint.XjointError, match="n_cables - 1 = 2"):
        xjoint.Pctc(robot, outputs="xyg")
    with pytest.raises(xjoint.XjointError, match="fully actuated"):
        xjoint.JointCtc(robot)
    ctrl = xjoint.Phfmc(robot)
    with pytest.raises(xjoint.XjointError, match="desired force"):
        ctrl.step(np.zeros(4), np.zeros(4), [0.0, 0.3])
    with pytest.raises(xjoint.XjointError, match="dt"):
        xjoint.Pctc(robot).step(np.zeros(4), np.zeros(4), [0.0, 0.3], dt=0.0)


def test_trajectories():
    tr = trajectory.quintic([0.0], [1.0], 2.0).pause(1.0).then([0.0], 1.0)
    t = np.linspace(0, 4, 401)
    q, qd, qdd = tr(t)
    assert q.shape == (401, 1)
    assert q[0, 0] == 0.0 and q[200, 0] == 1.0 and q[-1, 0] == 0.0
    np.testing.assert_allclose(np.gradient(q[:, 0], t), qd[:, 0], atol=2e-3)
    assert np.all(qd[200:300] == 0.0)
    with pytest.raises(xjoint.XjointError, match="duration"):
        tr.pause(-1.0)
    with pytest.raises(xjoint.XjointError, match="profile"):
        tr.then([1.0], 1.0, "linear")


def test_supervisor_gains_are_one_per_controlled_coordinate(robot):
    eq = robot.equilibrium({"x": -0.15, "y": 0.3}, f_min=10.0)
    q = robot.end_effector(eq.alpha)[:2] + [0.004, -0.003]
    ad = np.array([0.1, -0.2, 0.05, 0.0])
    gains = {"kp": [90.0, 150.0], "kd": [15.0, 25.0], "ki": [60.0, 300.0]}
    sup = xjoint.ContactSupervisor(robot, f_desired=3.0, **gains)
    # free motion: its PCTC with both coordinates' gains
    np.testing.assert_allclose(sup.step(eq.alpha, ad, q), xjoint.Pctc(robot, **gains).step(eq.alpha, ad, q), atol=1e-9)
    # on the wall (x at the wall, the desired x beyond it): its PHFMC with the gains of y
    sup = xjoint.ContactSupervisor(robot, f_desired=3.0, **gains)
    ph = xjoint.Phfmc(robot, f_desired=3.0, **{k: [v[1]] for k, v in gains.items()})
    wall_q = q - [0.01, 0.0]
    np.testing.assert_allclose(sup.step(eq.alpha, ad, wall_q, f_ext=[2.0, 0.0]), ph.step(eq.alpha, ad, wall_q, f_ext=[2.0, 0.0]),
                               atol=1e-9)
    assert sup.in_contact
    with pytest.raises(xjoint.XjointError, match="kp: expected 2 values"):
        xjoint.ContactSupervisor(robot, f_desired=3.0, kp=[100.0])
