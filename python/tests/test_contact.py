"""Contact along the body through the Python API: obstacles from a robot file and as dicts,
contact Jacobians against finite differences of the gaps, the supported rest pose
(complementarity, force balance), the minimum tensions with a set push, a passive run whose
logged obstacle force balances the supported statics, and errors that name the field."""

import numpy as np
import pytest

import xjoint
from xjoint import contact


def _disc_at_middle_link(robot: xjoint.Robot, joint: int, overlap: float = 0.003) -> list[dict]:
    """A disc beyond the right tip of joint `joint`'s top bar, along the bar, overlapping it."""
    alpha = robot.rest_pose()
    tips = _top_tips(robot, alpha, joint)
    d = tips[1] - tips[0]
    u = d / np.linalg.norm(d)
    radius = 0.01
    centre = tips[1] + u * (radius + contact.ContactParams().bar_radius - overlap)
    return [{"shape": "circle", "center": centre.tolist(), "radius": radius}]


def _top_tips(robot: xjoint.Robot, alpha, joint: int) -> tuple[np.ndarray, np.ndarray]:
    """C and D of a joint's top bar: the ends of its 'top bar' body's contact points."""
    bodies = contact.bodies(robot, contact.ContactParams(pulleys=False))
    index = [b["label"] for b in bodies].index(f"joint {joint + 1} top bar")
    far = [{"shape": "half-plane", "point": [0.0, 10.0], "normal": [0.0, -1.0]}]
    found = contact.contacts(robot, alpha, obstacles=far, params=contact.ContactParams(pulleys=False), margin=np.inf)
    ends = sorted((c for c in found if c.body == index), key=lambda c: c.feature)
    radius = contact.ContactParams().bar_radius
    # the contact point is the core point less the radius along the normal (0, -1)
    return tuple(c.point - radius * np.array([0.0, 1.0]) for c in ends)  # type: ignore[return-value]


def test_obstacles_from_the_robot_file_and_errors_name_the_field():
    text = xjoint.preset_toml("3j3c-prototype") + (
        '\n[[obstacles]]\nshape = "box"\ncenter = [0.1, 0.1]\nhalf_extents = [0.02, 0.05]\nangle_deg = 10.0\n'
    )
    robot = xjoint.Robot.from_toml_string(text)
    assert robot.description()["obstacles"][0]["shape"] == "box"
    near = contact.contacts(robot, np.zeros(3), margin=np.inf)
    assert near and all(c.obstacle == 0 for c in near)
    with pytest.raises(xjoint.XjointError) as err:
        xjoint.Robot.from_toml_string(text.replace("half_extents = [0.02, 0.05]", "half_extents = [0.02, -0.05]"))
    assert err.value.field == "obstacles[0].half_extents"
    with pytest.raises(xjoint.XjointError) as err:
        contact.contacts(robot, np.zeros(3), obstacles=[{"shape": "circle", "center": [0, 0], "radius": 0.0}])
    assert err.value.field == "obstacles[0].radius"
    with pytest.raises(xjoint.XjointError) as err:
        contact.contacts(robot, np.zeros(3), params=contact.ContactParams(stiffness=-1.0))
    assert err.value.field == "contact.stiffness"


def test_normal_jacobians_are_the_gradients_of_the_gaps():
    robot = xjoint.Robot.preset("3j3c-prototype")
    obstacles = [
        {"shape": "circle", "center": [-0.07, 0.09], "radius": 0.012},
        {"shape": "capsule", "a": [-0.1, 0.2], "b": [0.1, 0.16], "radius": 0.003},
        {"shape": "half-plane", "point": [0.06, 0.0], "normal": [-1.0, 0.2]},
    ]
    alpha = np.array([0.2, -0.3, 0.25])
    found = contact.contacts(robot, alpha, obstacles=obstacles, margin=np.inf)
    h = 1e-7
    worst = 0.0
    for j in range(3):
        step = np.zeros(3)
        step[j] = h
        up = contact.contacts(robot, alpha + step, obstacles=obstacles, margin=np.inf)
        down = contact.contacts(robot, alpha - step, obstacles=obstacles, margin=np.inf)
        for c, u, d in zip(found, up, down, strict=True):
            worst = max(worst, abs((u.gap - d.gap) / (2 * h) - c.normal_jacobian[j]))
            assert np.allclose(c.normal @ c.jacobian, c.normal_jacobian, atol=1e-14)
    assert worst < 1e-7


def test_supported_rest_pose_meets_complementarity_and_force_balance():
    robot = xjoint.Robot.preset("3j3c-prototype")
    disc = _disc_at_middle_link(robot, 1)
    params = contact.ContactParams(pulleys=False)
    pose = contact.supported_pose(robot, start=robot.rest_pose(), obstacles=disc, params=params)
    forces = [s.force for s in pose.supports]
    assert max(forces) > 0.0 and min(forces) >= 0.0
    assert pose.residual < 1e-9
    assert pose.complementarity < 1e-9
    assert pose.min_gap > -1e-12
    # the support force is the multiplier: grad Phi = sum lambda a^T (checked here from the contacts' Jacobians)
    grad = robot.static_residual(pose.alpha, np.zeros(3))
    found = contact.contacts(robot, pose.alpha, obstacles=disc, params=params, margin=0.02)
    by_key = {(c.body, c.obstacle, c.feature): c for c in found}
    torque = sum(s.force * by_key[(s.body, s.obstacle, s.feature)].normal_jacobian for s in pose.supports)
    assert np.max(np.abs(grad - torque)) < 1e-9


def test_a_passive_run_settles_on_the_supported_pose_with_its_force_logged():
    robot = xjoint.Robot.preset("2j2c")
    disc = _disc_at_middle_link(robot, 0)
    stiff = contact.ContactParams(stiffness=1e6, damping=200.0, pulleys=False)
    pose = contact.supported_pose(robot, start=robot.rest_pose(), obstacles=disc, params=stiff)
    run = contact.simulate_contact(robot, pose.alpha, duration=1.0, step=1e-3, obstacles=disc, params=stiff)
    assert run.stopped is None
    assert run.obstacle_forces.shape == (1000, 2)
    assert np.max(np.abs(run.alpha[-1] - pose.alpha)) < 1e-4
    logged = np.linalg.norm(run.obstacle_forces[-1])
    statics = sum(s.force for s in pose.supports)
    assert abs(logged - statics) < 0.01 * statics


def test_minimum_tensions_hold_a_set_push_of_the_middle_link():
    robot = xjoint.Robot.preset("3x-fully-actuated")
    alpha = np.array([0.2, -0.1, 0.15])
    params = contact.ContactParams(pulleys=False)
    _, d = _top_tips(robot, alpha, 1)
    half = np.array([0.01, 0.03])
    # a box whose left face touches the right tip of joint 2's top bar (the bar cap's radius away)
    centre = d + np.array([params.bar_radius + half[0], 0.0])
    box = [{"shape": "box", "center": centre.tolist(), "half_extents": half.tolist()}]
    labels = [b["label"] for b in contact.bodies(robot, params)]
    top = labels.index("joint 2 top bar")
    for push in (0.0, 2.0, 5.0):
        held = contact.supported_tensions(robot, alpha, [(top, 0, push)], obstacles=box, params=params,
                                          f_min=2.0, f_max=200.0, touch_tolerance=1e-6)
        assert held.residual < 1e-9
        assert abs(next(s.force for s in held.supports if s.body == top) - push) < 1e-9
        assert np.all(held.tensions >= 2.0 - 1e-9)
    with pytest.raises(xjoint.XjointError) as err:
        contact.supported_tensions(robot, alpha, [(top, 0, -1.0)], obstacles=box, params=params, f_min=2.0, f_max=200.0)
    assert err.value.field == "pushes[0].force"


@pytest.mark.parametrize("name, joint", [("2j2c", 0), ("3j3c-prototype", 1)])
def test_supported_rest_pose_agrees_with_mujoco(name, joint):
    """The same scene in MuJoCo (to_mjcf's round obstacle: a frictionless, stiff cylinder the 4 mm
    bar capsules and the 2 mm end-effector sphere touch) comes to rest in the supported pose."""
    pytest.importorskip("mujoco")
    from xjoint.mujoco import Plant

    robot = xjoint.Robot.preset(name)
    disc = _disc_at_middle_link(robot, joint)
    params = contact.ContactParams(bar_radius=0.004, ee_radius=0.002, pulleys=False)
    free = robot.rest_pose()
    pose = contact.supported_pose(robot, start=free, obstacles=disc, params=params)
    assert max(s.force for s in pose.supports) > 0.0
    centre, radius = disc[0]["center"], disc[0]["radius"]
    plant = Plant(robot, obstacle=(centre[0], centre[1], radius))
    plant.reset(free)
    plant.step(np.zeros(robot.n_cables), 3.0)
    assert plant.data.ncon > 0 and np.max(np.abs(plant.alpha_dot)) < 1e-3
    gap_deg = np.degrees(np.max(np.abs(plant.alpha - pose.alpha)))
    # MuJoCo's contact is soft (solref 2 ms): its penetration turns the pose by a little
    assert gap_deg < 0.5, f"{name}: MuJoCo rests {gap_deg:.3f} deg from the supported pose"
    print(f"{name}: MuJoCo at rest {gap_deg:.4f} deg from the supported pose ({len(pose.supports)} candidates)")


def test_a_middle_link_holds_a_set_push_in_a_closed_loop_run():
    """The link admittance on joint 2's top bar of the 3-X robot pushes a box with 5 N through
    ``xjoint.simulate`` with body contacts, the force sensor on that bar: the logged contacts,
    the obstacle's force and the measured force agree, and the push is held within 5 %.
    The bar's tip D is also the end of joint 2's diagonal A-D and of joint 3's B-C: the pivot is
    one contact, the top bar's."""
    robot = xjoint.Robot.preset("3x-fully-actuated")
    alpha = np.array([0.2, -0.1, 0.15])
    params = contact.ContactParams(pulleys=False)
    _, d = _top_tips(robot, alpha, 1)
    half = np.array([0.01, 0.03])
    centre = d + np.array([params.bar_radius + half[0], 0.0])
    box = [{"shape": "box", "center": centre.tolist(), "half_extents": half.tolist()}]
    top = [b["label"] for b in contact.bodies(robot, params)].index("joint 2 top bar")
    law = contact.LinkAdmittance(robot, top, (-1.0, 0.0), f_min=2.0, f_max=200.0, f_desired=5.0, params=params)
    run = xjoint.simulate(robot, law, xjoint.trajectory.quintic(alpha, alpha, 3.0), alpha0=alpha, duration=3.0,
                          obstacles=box, contact=params, obstacle_sensor=0)
    assert run.stopped is None
    assert run.contacts is not None and run.obstacle_forces is not None and run.contact_power is not None
    rows = len(run.t)
    assert run.obstacle_forces.shape == (rows, 2)
    pushed = -run.obstacle_forces[:, 0]  # along the normal (-1, 0) from the box to the bar
    assert np.all(np.abs(pushed[-1000:] - 5.0) < 0.05 * 5.0)
    assert set(run.contacts.body[run.contacts.on_row(rows - 1)]) >= {top}
    # the box's force on the robot is the sum of its contacts' forces, and the sensor measured it
    last = run.contacts.on_row(rows - 1)
    np.testing.assert_allclose(run.obstacle_forces[-1], run.contacts.force()[last].sum(axis=0), atol=1e-12)
    np.testing.assert_allclose(run.f_measured[-1], run.obstacle_forces[-1], atol=1e-12)
    assert np.all(run.contact_power <= 1e-12)
    assert np.all((run.cable_tensions >= 2.0 - 1e-9) & (run.cable_tensions <= 200.0 + 1e-9))
    names, table = run.columns()
    assert "f_obs0_x" in names and "contact_power" in names and table.shape == (rows, len(names))
    # without body contacts the log has none
    plain = xjoint.simulate(robot, xjoint.JointCtc(robot), xjoint.trajectory.quintic(alpha, alpha, 0.1), alpha0=alpha,
                            duration=0.1)
    assert plain.contacts is None and "contact_power" not in plain.columns()[0]
    with pytest.raises(xjoint.XjointError) as err:
        xjoint.simulate(robot, law, xjoint.trajectory.quintic(alpha, alpha, 0.1), alpha0=alpha, duration=0.1,
                        obstacle_sensor=0)
    assert err.value.field == "force_sensor"


def _box_at_middle_link(robot: xjoint.Robot, joint: int, overlap: float = 0.003) -> list[dict]:
    """A box beyond the right tip of joint `joint`'s top bar, a face across the bar, overlapping it."""
    tips = _top_tips(robot, robot.rest_pose(), joint)
    d = tips[1] - tips[0]
    u = d / np.linalg.norm(d)
    half = np.array([0.01, 0.02])
    centre = tips[1] + u * (half[0] + contact.ContactParams().bar_radius - overlap)
    angle = float(np.degrees(np.arctan2(u[1], u[0])))
    return [{"shape": "box", "center": centre.tolist(), "half_extents": half.tolist(), "angle_deg": angle}]


@pytest.mark.parametrize("name, joint", [("2j2c", 0), ("3j3c-prototype", 1)])
def test_supported_rest_pose_on_a_box_agrees_with_mujoco(name, joint):
    """A second shape exported by to_mjcf(obstacles=...): a turned box pressed by the middle
    link's tip, in MuJoCo at rest within 0.5 deg per joint of the supported pose."""
    pytest.importorskip("mujoco")
    from xjoint.mujoco import Plant

    robot = xjoint.Robot.preset(name)
    box = _box_at_middle_link(robot, joint)
    params = contact.ContactParams(bar_radius=0.004, ee_radius=0.002, pulleys=False)
    free = robot.rest_pose()
    pose = contact.supported_pose(robot, start=free, obstacles=box, params=params)
    assert max(s.force for s in pose.supports) > 0.0
    plant = Plant(robot, obstacles=box)
    plant.reset(free)
    plant.step(np.zeros(robot.n_cables), 3.0)
    assert plant.data.ncon > 0 and np.max(np.abs(plant.alpha_dot)) < 1e-3
    gap_deg = np.degrees(np.max(np.abs(plant.alpha - pose.alpha)))
    moved_deg = np.degrees(np.max(np.abs(pose.alpha - free)))
    assert moved_deg > 5 * gap_deg, f"{name}: the box moves the pose by {moved_deg:.3f} deg only"
    assert gap_deg < 0.5, f"{name}: MuJoCo rests {gap_deg:.3f} deg from the supported pose"
    print(f"{name}: box, MuJoCo at rest {gap_deg:.4f} deg from the supported pose (moved {moved_deg:.3f} deg)")


def test_every_obstacle_shape_is_exported_as_mujoco_geoms():
    """to_mjcf's obstacles: a half-plane is a plane along its normal, a circle a cylinder, a box a
    turned box, a capsule or a segment a box between two cylinders; a bad table names its field."""
    mujoco = pytest.importorskip("mujoco")
    from xjoint.mujoco import to_mjcf

    robot = xjoint.Robot.preset("2j2c")
    tables = [
        {"shape": "half-plane", "point": [0.0, -0.01], "normal": [0.0, 2.0]},
        {"shape": "circle", "center": [-0.08, 0.09], "radius": 0.01},
        {"shape": "capsule", "a": [-0.1, 0.2], "b": [0.1, 0.2], "radius": 0.002},
        {"shape": "segment", "a": [0.1, 0.0], "b": [0.1, 0.1]},
        {"shape": "box", "center": [0.1, 0.1], "half_extents": [0.02, 0.05], "angle_deg": 90.0},
    ]
    model = mujoco.MjModel.from_xml_string(to_mjcf(robot, obstacles=tables))
    data = mujoco.MjData(model)
    mujoco.mj_forward(model, data)

    def geom(name: str) -> int:
        g = mujoco.mj_name2id(model, mujoco.mjtObj.mjOBJ_GEOM, name)
        assert g >= 0, name
        return g

    kinds = mujoco.mjtGeom
    assert model.geom_type[geom("obstacle0")] == kinds.mjGEOM_PLANE
    np.testing.assert_allclose(data.geom_xmat[geom("obstacle0")].reshape(3, 3)[:, 2], [0.0, 1.0, 0.0], atol=1e-12)
    assert model.geom_type[geom("obstacle1")] == kinds.mjGEOM_CYLINDER
    np.testing.assert_allclose(model.geom_size[geom("obstacle1")][0], 0.01)
    for name, radius, length in (("obstacle2", 0.002, 0.2), ("obstacle3", 1e-4, 0.1)):
        assert model.geom_type[geom(name)] == kinds.mjGEOM_BOX
        np.testing.assert_allclose(model.geom_size[geom(name)][:2], [length / 2, radius])
        for end in ("a", "b"):
            assert model.geom_type[geom(f"{name}_{end}")] == kinds.mjGEOM_CYLINDER
    np.testing.assert_allclose(data.geom_xpos[geom("obstacle3_b")][:2], [0.1, 0.1], atol=1e-12)
    box = geom("obstacle4")
    # turned by 90 degrees: the box's own x axis along the world's y
    np.testing.assert_allclose(data.geom_xmat[box].reshape(3, 3)[:, 0], [0.0, 1.0, 0.0], atol=1e-12)
    with pytest.raises(xjoint.XjointError) as err:
        to_mjcf(robot, obstacles=[{"shape": "circle", "center": [0.0, 0.1], "radius": -1.0}])
    assert "obstacles[0].radius" in str(err.value)
