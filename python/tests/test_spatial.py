"""Spatial robots from Python: the API (construction, pickling, errors naming the field), the
planar special case against :class:`xjoint.Robot`, and the dynamics against independent
references: SciPy's DOP853 for the energy of a frictionless free spin, finite differences of
the potential energy and of the end effector's position. (MuJoCo is the reference of
``test_mujoco_spatial.py``.)"""

from __future__ import annotations

import pickle

import numpy as np
import pytest
from scipy.integrate import solve_ivp

import xjoint
from xjoint import SpatialRobot, XjointError


def test_presets_load_and_describe_themselves() -> None:
    assert set(xjoint.spatial_presets()) == {"4j3c-spatial", "neck-6j4c-spatial"}
    for name in xjoint.spatial_presets():
        robot = SpatialRobot.preset(name)
        assert robot.n_dof == robot.n_joints + 1 and robot.has_base
        p = robot.parameters()
        assert p.joint_planes.shape == (robot.n_joints,) and p.gravity.shape == (3,)
        assert p.base is not None and np.isclose(np.linalg.norm(p.base.axis), 1.0)
        assert len(p.tendons) == robot.n_cables
        again = SpatialRobot.from_toml_string(robot.to_toml())
        assert again == robot and hash(again) == hash(robot)
        assert pickle.loads(pickle.dumps(robot)) == robot
    neck = SpatialRobot.preset("neck-6j4c-spatial")
    assert np.allclose(np.degrees(neck.parameters().joint_planes), [0, 90, 0, 90, 0, 90])
    assert all(c.side == "around" and set(c.route) == {"around"} for c in neck.cables)
    tendons = neck.parameters().tendons
    assert [round(float(np.degrees(t.angle))) for t in tendons if t is not None] == [45, 135, 225, 315]


def test_a_planar_robot_is_the_special_case() -> None:
    rng = np.random.default_rng(1)
    for name in xjoint.presets():
        planar = xjoint.Robot.preset(name)
        spatial = SpatialRobot.from_planar(planar)
        assert spatial.n_dof == planar.n_joints and not spatial.has_base
        for _ in range(5):
            a, v = rng.uniform(-0.7, 0.7, planar.n_joints), rng.uniform(-2, 2, planar.n_joints)
            ours, ref = spatial.evaluate(a, v), planar.evaluate(a, v)
            np.testing.assert_allclose(ours.mass, ref.mass, rtol=1e-12, atol=1e-15)
            np.testing.assert_allclose(ours.bias, ref.bias, rtol=1e-10, atol=1e-12)
            np.testing.assert_allclose(ours.z, ref.z, rtol=1e-13, atol=1e-15)
            np.testing.assert_allclose(ours.ee_position[:2], ref.ee[:2], atol=1e-14)
            np.testing.assert_allclose(ours.jacobian[[0, 1, 5]], ref.jacobian, atol=1e-13)


def test_a_spatial_description_is_refused_by_the_planar_robot() -> None:
    with pytest.raises(XjointError) as e:
        xjoint.Robot.from_toml_string(xjoint.spatial_preset_toml("4j3c-spatial"))
    assert e.value.field == "spatial" and "SpatialRobot" in str(e.value)


@pytest.mark.parametrize(
    ("old", "new", "field"),
    [
        ("axis = [0.0, 1.0, 0.0]", "axis = [0.0, 0.0, 0.0]", "spatial.base.axis"),
        ("inertia = 5e-3", "inertia = -5e-3", "spatial.base.inertia"),
        ("torque_max = 5.0", "torque_max = 0.0", "spatial.base.torque_max"),
        ("radius = 0.020 }", "radius = 0.5 }", "cables[0] ('north-east').around.radius"),
        ('route = ["around", "around",', 'route = ["left", "around",', "cables[0] ('north-east').route[0]"),
    ],
)
def test_bad_spatial_descriptions_name_the_field(old: str, new: str, field: str) -> None:
    text = xjoint.spatial_preset_toml("neck-6j4c-spatial")
    assert old in text
    with pytest.raises(XjointError) as e:
        SpatialRobot.from_toml_string(text.replace(old, new, 1))
    assert e.value.field == field, str(e.value)


def test_bad_states_name_the_quantity() -> None:
    robot = SpatialRobot.preset("4j3c-spatial")
    with pytest.raises(XjointError, match="q"):
        robot.evaluate(np.zeros(4))
    with pytest.raises(XjointError, match="q_dot"):
        robot.evaluate(np.zeros(5), [0.0, 0.0, np.nan, 0.0, 0.0])
    with pytest.raises(XjointError, match="tensions"):
        robot.forward_dynamics(np.zeros(5), np.zeros(5), [10.0, 10.0])
    with pytest.raises(XjointError, match="omega"):
        SpatialRobot.from_planar(xjoint.Robot.preset("2j2c")).relative_equilibrium(1.0)


def _frictionless(name: str) -> SpatialRobot:
    text = xjoint.spatial_preset_toml(name)
    text = text.replace("viscous = 0.01", "viscous = 0.0").replace("f_v = 0.1", "f_v = 0.0")
    return SpatialRobot.from_toml_string(text)


@pytest.mark.parametrize("name", ["4j3c-spatial", "neck-6j4c-spatial"])
def test_energy_is_conserved_in_a_free_spin_by_an_independent_integrator(name: str) -> None:
    """SciPy's DOP853 (rtol 1e-12) on the core's forward dynamics: the frictionless neck spun at
    2 rad/s and let swing keeps its energy to 1e-9 over 10 s."""
    robot = _frictionless(name)
    nd, nc = robot.n_dof, robot.n_cables
    q0 = np.r_[0.0, 0.15 * np.sin(np.arange(1, nd))]
    v0 = np.r_[2.0, 0.5, np.zeros(nd - 2)]
    zero = np.zeros(nc)

    def rhs(_t: float, x: np.ndarray) -> np.ndarray:
        return np.r_[x[nd:], robot.forward_dynamics(x[:nd], x[nd:], zero)]

    sol = solve_ivp(rhs, (0.0, 10.0), np.r_[q0, v0], method="DOP853", rtol=1e-12, atol=1e-12)
    assert sol.success
    e0 = robot.energy(q0, v0)
    e1 = robot.energy(sol.y[:nd, -1], sol.y[nd:, -1])
    assert abs(e1 - e0) / abs(e0) < 1e-9, (e0, e1)
    assert abs(sol.y[0, -1]) > 1.0  # the base turned


def test_gravity_and_springs_are_the_gradient_of_the_potential() -> None:
    robot = SpatialRobot.preset("neck-6j4c-spatial")
    rng = np.random.default_rng(5)
    for _ in range(5):
        q = rng.uniform(-0.6, 0.6, robot.n_dof)
        h = 1e-6
        grad = np.array([(robot.evaluate(q + h * e).potential_energy - robot.evaluate(q - h * e).potential_energy) / (2 * h)
                         for e in np.eye(robot.n_dof)])
        np.testing.assert_allclose(robot.evaluate(q).bias, grad, rtol=1e-7, atol=1e-8)


def test_the_base_turns_the_robot_about_its_axis() -> None:
    robot = SpatialRobot.preset("4j3c-spatial")
    alpha = np.array([0.2, -0.1, 0.3, 0.1])
    a = robot.end_effector(np.r_[0.0, alpha])
    b = robot.end_effector(np.r_[np.pi / 2, alpha])
    # a quarter turn about y: (x, y, z) -> (z, y, -x)
    np.testing.assert_allclose(b, [a[2], a[1], -a[0]], atol=1e-15)
    frames = robot.link_frames(np.r_[np.pi / 2, alpha])
    assert frames.shape == (5, 4, 4)
    np.testing.assert_allclose(frames[-1][:3, :3] @ frames[-1][:3, :3].T, np.eye(3), atol=1e-14)


def test_a_faster_spin_leans_the_neck_further_out() -> None:
    """The relative equilibrium in steady rotation: the centrifugal load moves the end effector
    away from the axis as Omega grows, and the rows of d vanish there."""
    robot = SpatialRobot.preset("4j3c-spatial")
    np.testing.assert_allclose(robot.rest_pose(), xjoint.Robot.preset("4j3c-force").rest_pose(), atol=1e-8)
    start = None
    radii = []
    for omega in (0.0, 2.0, 4.0):
        eq = robot.relative_equilibrium(omega, start=start)
        q, v = np.r_[0.0, eq.alpha], np.r_[omega, np.zeros(robot.n_joints)]
        assert np.abs(robot.evaluate(q, v).bias[1:]).max() < 1e-9
        p = robot.end_effector(q)
        radii.append(np.hypot(p[0], p[2]))
        start = eq.alpha
    assert radii[0] < radii[1] < radii[2], radii


def test_a_pick_and_place_in_3d_follows_within_the_tension_bounds() -> None:
    """The 4J3C robot on its base picks 60 degrees around the axis, 3 cm lower, and places
    back, under PCTC on (x, y, z) with the base motor."""
    robot = SpatialRobot.preset("4j3c-spatial")
    ctrl = xjoint.SpatialController(robot, outputs=("x", "y", "z"))
    q0 = np.r_[0.0, robot.rest_pose()]
    start = ctrl.task_values(q0, np.zeros(5))[0]
    radius, angle = np.hypot(start[0], start[2]) - 0.02, np.arctan2(-start[2], start[0]) + np.radians(60)
    pick = np.array([radius * np.cos(angle), start[1] - 0.03, -radius * np.sin(angle)])
    traj = xjoint.trajectory.Trajectory(start).pause(0.5).then(pick, 1.5, "quintic").pause(0.5).then(start, 1.5, "quintic")
    run = xjoint.simulate_spatial(robot, ctrl, traj, q0=q0)
    p = robot.parameters().planar
    assert run.tensions.min() >= p.f_min - 1e-9 and run.tensions.max() <= p.f_max
    assert run.tracking_error[500:].max() < 2e-3
    assert np.degrees(run.q[:, 0].max()) == pytest.approx(60.0, abs=0.5)
    assert np.abs(run.ee[2000] - pick).max() < 1e-3  # at the pick: 2 s, the end of the first motion
    with pytest.raises(XjointError, match="outputs"):
        xjoint.SpatialController(robot, outputs=("x", "y"))


def test_the_linearisation_in_steady_rotation_and_the_map_over_omega() -> None:
    robot = SpatialRobot.preset("4j3c-spatial")
    ctrl = xjoint.SpatialController(robot, outputs=("psi", "xl", "yl"))
    q0 = np.r_[0.0, robot.rest_pose()]
    y = ctrl.task_values(q0, np.zeros(5))[0]
    targets = [0.0, y[1], y[2]]
    at_rest = xjoint.linearize_spatial(robot, ctrl, targets)
    assert at_rest.stable and at_rest.a.shape == (13, 13)
    # python-control as the reference of the poles
    import control

    theirs = np.sort_complex(control.ss(at_rest.a, np.zeros((13, 1)), np.eye(13), 0).poles())
    ours = np.sort_complex(at_rest.poles)
    # psi's designed triple pole at -10 is defective: two eigensolvers place its copies within
    # the cube root of the rounding (3e-4 here); every other pole agrees to rounding
    apart = np.abs(ours + 10.0) > 0.1
    np.testing.assert_allclose(theirs[apart], ours[apart], rtol=1e-9)
    np.testing.assert_allclose(theirs[~apart], ours[~apart], atol=1e-3)
    assert np.sum(~apart) >= 3
    m = xjoint.omega_map(robot, ctrl, targets, [0.0, 1.0, 2.0, 4.0])
    assert np.all(np.isfinite(m.max_real_part)) and m.reasons == [None] * 4
    spin = m.models[2]
    assert spin is not None and spin.omega == 2.0
    with pytest.raises(XjointError, match="omega"):
        xjoint.linearize_spatial(robot, xjoint.SpatialController(robot, outputs=("x", "y", "z")), y, 1.0)


def test_the_equilibrium_with_minimum_tension_for_any_redundancy() -> None:
    """Redundancy 1 (4J3C on its base, targets xl, yl): the planar robot's equilibrium; redundancy 2
    (the neck's 4 tendons, 2 targets): two cables at f_min, the torques balanced."""
    spatial = SpatialRobot.preset("4j3c-spatial")
    ours = spatial.equilibrium({"xl": -0.19, "yl": 0.34})
    planar = xjoint.Robot.preset("4j3c-force").equilibrium({"x": -0.19, "y": 0.34})
    np.testing.assert_allclose(ours.q[1:], planar.alpha, atol=1e-7)
    np.testing.assert_allclose(ours.tensions, planar.tensions, atol=1e-5)
    neck = SpatialRobot.preset("neck-6j4c-spatial")
    eq = neck.equilibrium({"xl": 0.06, "zl": -0.04}, f_max=np.inf)
    assert np.sum(np.abs(eq.tensions - 10.0) < 1e-6) >= 2
    ev = neck.evaluate(eq.q)
    np.testing.assert_allclose(ev.z[1:] @ eq.tensions, ev.bias[1:], atol=1e-8)
    with pytest.raises(XjointError, match="twice|targets"):
        neck.equilibrium({"xl": 0.06, "XL": 0.06})
    with pytest.raises(XjointError):
        spatial.equilibrium({"xl": 2.0, "yl": 0.3})
