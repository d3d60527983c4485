"""Cross-validation against MuJoCo: every preset exported by xjoint.mujoco.to_mjcf and
evaluated by MuJoCo itself (kinematics, cable and spring lengths, Z, M, energies, forward
dynamics, rest pose, trajectories as MuJoCo's step shrinks), a generated chain, the
export command and the argument checks.

MuJoCo closes the X-joint loops by soft constraints (the stiffest it allows), so the
instantaneous quantities are compared on the loop manifold (MuJoCo's M, bias, passive
and actuator forces projected with G = d qvel / d alpha_dot), and the time integration
by the convergence of MuJoCo's trajectory to xjoint's as its step is halved.
"""

from __future__ import annotations

import numpy as np
import pytest

import xjoint
from xjoint.cli import main

mujoco = pytest.importorskip("mujoco")

from xjoint.mujoco import (  # noqa: E402
    MujocoError,
    MujocoRobot,
    Plant,
    cross_validation,
    forward_dynamics,
    rigid_trajectory_end,
    simulate,
    to_mjcf,
    trajectory_errors,
)

PRESETS = xjoint.presets()
WITH_PULLEYS = [p for p in PRESETS if xjoint.Robot.preset(p).description()["geometry"].get("pulley_radius", 0.0) > 0]


ROBOTS = PRESETS + [f"{p}@r=0" for p in WITH_PULLEYS]
"""The presets, and those with pulleys also with r = 0 (no wrap, no motor joints: another export)."""


def robot_of(name: str) -> xjoint.Robot:
    preset, _, variant = name.partition("@")
    robot = xjoint.Robot.preset(preset)
    return robot.replace(pulley_radius=0.0) if variant == "r=0" else robot


def states(robot: xjoint.Robot, count: int, seed: int) -> list[tuple[np.ndarray, np.ndarray, np.ndarray]]:
    rng = np.random.default_rng(seed)
    n, m = robot.n_joints, robot.n_cables
    return [(rng.uniform(-1.2, 1.2, n), rng.uniform(-3.0, 3.0, n), rng.uniform(0.0, 40.0, m)) for _ in range(count)]


def rel(a: np.ndarray, b: np.ndarray) -> float:
    return float(np.abs(np.asarray(a) - np.asarray(b)).max() / max(np.abs(b).max(), 1e-300))


@pytest.mark.parametrize("name", ROBOTS)
def test_kinematics_lengths_and_z(name):
    robot = robot_of(name)
    mj = MujocoRobot(robot)
    m = mj.model
    site = {mujoco.mj_id2name(m, mujoco.mjtObj.mjOBJ_SITE, s): s for s in range(m.nsite)}
    for alpha, alpha_dot, _ in states(robot, 4, seed=1):
        data = mj.make_data(alpha, alpha_dot)
        assert np.abs(mj.alpha(data.qpos) - alpha).max() < 1e-15
        assert np.abs(mj.alpha_dot(data.qvel) - alpha_dot).max() < 1e-14
        # every bar tip where xjoint draws it, and the loops closed by the geometry alone
        pts = robot.joint_points(alpha)
        for i in range(robot.n_joints):
            for tip, p in zip(("left", "right"), pts[i][:2]):
                assert np.abs(data.site_xpos[site[f"t{i}_{tip}"]][:2] - p).max() < 1e-12
            for tip, p in zip(("left", "right"), pts[i][2:]):
                assert np.abs(data.site_xpos[site[f"t{i + 1}_{tip}"]][:2] - p).max() < 1e-12
        assert np.abs(data.efc_pos[: data.nefc]).max() < 1e-12
        assert np.abs(mj.end_effector(data) - robot.end_effector(alpha)).max() < 1e-12
        # qvel = G alpha_dot is tangent to the loops: point C moves alike on the right bar and on the top bar
        g = mj.tangent(alpha)
        for i in range(1, robot.n_joints + 1):
            c = data.site_xpos[site[f"t{i}_left"]]
            jr, jt = np.zeros((3, m.nv)), np.zeros((3, m.nv))
            mujoco.mj_jac(m, data, jr, None, c, mujoco.mj_name2id(m, mujoco.mjtObj.mjOBJ_BODY, f"j{i}_right"))
            mujoco.mj_jac(m, data, jt, None, c, mujoco.mj_name2id(m, mujoco.mjtObj.mjOBJ_BODY, f"j{i}_top"))
            assert np.abs((jr - jt) @ g).max() < 1e-12
        # cable lengths (variable part) and Z = -dl/dalpha from MuJoCo's tendons
        ev = robot.evaluate(alpha, alpha_dot)
        assert np.abs(mj.cable_lengths(data) - ev.lengths).max() < 1e-12
        z = -(mj.cable_jacobian(data) @ g).T
        assert np.abs(z - ev.z).max() < 1e-12
        # springs along the sides
        geo = robot.joint_geometry(alpha)
        for i in range(robot.n_joints):
            for side in ("left", "right"):
                t = mujoco.mj_name2id(m, mujoco.mjtObj.mjOBJ_TENDON, f"spring{i + 1}_{side}")
                assert abs(data.ten_length[t] - geo[i][f"l_{side}"][0]) < 1e-12


@pytest.mark.parametrize("name", ROBOTS)
def test_mass_matrix_energies_and_forward_dynamics(name):
    robot = robot_of(name)
    mj = MujocoRobot(robot)
    rng = np.random.default_rng(7)
    for alpha, alpha_dot, tensions in states(robot, 4, seed=2):
        f_ext = rng.uniform(-5.0, 5.0, 3)
        data = mj.make_data(alpha, alpha_dot)
        m_alpha, _ = mj.reduced(data, alpha, alpha_dot)
        assert rel(m_alpha, robot.mass_matrix(alpha)) < 1e-9
        kinetic = robot.kinetic_energy(alpha, alpha_dot)
        assert abs(data.energy[1] - kinetic) < 1e-9 * max(kinetic, 1e-12)
        potential = robot.potential_energy(alpha)
        assert abs(data.energy[0] - potential) < 1e-9 * max(abs(potential), 1.0)
        expected = robot.forward_dynamics(alpha, alpha_dot, tensions, f_ext)
        assert rel(forward_dynamics(mj, alpha, alpha_dot, tensions, f_ext), expected) < 1e-9
        expected = robot.forward_dynamics(alpha, alpha_dot, tensions, f_ext[:2])
        assert rel(forward_dynamics(mj, alpha, alpha_dot, tensions, f_ext[:2]), expected) < 1e-9


@pytest.mark.parametrize("name", WITH_PULLEYS)
def test_pulley_law_over_the_joint_range(name):
    """The wrap at the attachment joint and the fixed tendon of the linear terms give seed 003
    Eqs. 3-6 over the whole joint range; pulleys="ignore" gives the r = 0 law."""
    robot = xjoint.Robot.preset(name)
    mj = MujocoRobot(robot)
    ignored = MujocoRobot(robot, pulleys="ignore")
    zero = robot.replace(pulley_radius=0.0)
    rng = np.random.default_rng(3)
    n = robot.n_joints
    for alpha in [np.full(n, np.radians(89.0)), np.full(n, np.radians(-89.0))] + [rng.uniform(-1.55, 1.55, n) for _ in range(20)]:
        data = mj.make_data(alpha)
        ev = robot.evaluate(alpha)
        assert np.abs(mj.cable_lengths(data) - ev.lengths).max() < 1e-12
        assert np.abs(-(mj.cable_jacobian(data) @ mj.tangent(alpha)).T - ev.z).max() < 1e-12
        change = ignored.cable_lengths(ignored.make_data(alpha)) - ignored.cable_lengths(ignored.make_data())
        assert np.abs(change - (zero.cable_lengths(alpha) - zero.cable_lengths(0 * alpha))).max() < 1e-12
        assert np.abs(change - (ev.lengths - robot.cable_lengths(0 * alpha))).max() > 1e-4  # the pulleys matter
    # with motor inertia the motors are slide joints tied to their cables by equalities
    motors = robot.description()["actuation"].get("motor_inertia", 0.0) > 0
    assert (mj.model.neq == n + robot.n_cables) == motors and (ignored.model.neq == n)


@pytest.mark.parametrize("name", PRESETS)
def test_rest_pose(name):
    """MuJoCo's forces balance at xjoint's rest pose, and MuJoCo's model stays there."""
    robot = xjoint.Robot.preset(name)
    rest = robot.rest_pose()
    mj = MujocoRobot(robot, timestep=2e-4)
    data = mj.make_data(rest)
    _, tau = mj.reduced(data, rest, np.zeros(robot.n_joints))
    assert np.abs(tau).max() < 1e-9
    for _ in range(2500):  # 0.5 s; the soft loops sag by O(timestep^2): 1.2e-6 rad at 5e-4 s, 1.9e-7 at 2e-4 (4j3c-force)
        mujoco.mj_step(mj.model, data)
    assert np.abs(mj.alpha(data.qpos) - rest).max() < 1e-6
    # and a pose that is not at rest moves: the check can fail
    moved = mj.make_data(rest + 0.05)
    for _ in range(100):
        mujoco.mj_step(mj.model, moved)
    assert np.abs(mj.alpha(moved.qpos) - rest - 0.05).max() > 1e-4


def chain_10_4() -> xjoint.Robot:
    """Robot.chain(10, 4) with 3000 N/m springs: its own 600 N/m do not hold ten joints of the
    prototype's bars within the joint range under gravity (rest_pose refuses the pose it finds),
    3000 N/m do, bent by 65 deg at the base."""
    return xjoint.Robot.chain(10, 4).replace(k_left=3000.0, k_right=3000.0)


def test_generated_chain_rests_where_xjoint_says():
    robot = chain_10_4()
    xml = to_mjcf(robot, timestep=2e-4)
    model = mujoco.MjModel.from_xml_string(xml)  # as a user would load the file
    assert (model.njnt, model.neq, model.nu) == (30 + 4, 10 + 4, 4)  # r > 0 and motor inertia: 4 motor joints
    mj = MujocoRobot(robot, timestep=2e-4)
    rest = robot.rest_pose()
    assert np.abs(rest[0]) > np.radians(45.0)  # a real bend
    data = mujoco.MjData(model)
    data.qpos[:] = mj.qpos(rest)
    mujoco.mj_step(model, data, 2500)  # 0.5 s; the loops' sag is O(timestep^2): 1.4e-6 rad at 5e-4 s
    assert np.abs(mj.alpha(data.qpos) - rest).max() < 1e-6
    assert np.abs(data.qvel).max() < 1e-5
    # a pose off the rest pose does not rest
    data.qpos[:] = mj.qpos(rest + 0.02)
    data.qvel[:] = 0.0
    mujoco.mj_step(model, data, 250)
    assert np.abs(mj.alpha(data.qpos) - rest - 0.02).max() > 1e-4


CONVERGENCE_STEPS = (2e-4, 1e-4, 5e-5)


def convergence_case(name, motion):
    robot = xjoint.Robot.preset(name)
    rng = np.random.default_rng(11)
    alpha0 = robot.rest_pose() + rng.uniform(-0.2, 0.2, robot.n_joints)
    alpha_dot0 = rng.uniform(-1.0, 1.0, robot.n_joints)
    tensions = np.zeros(robot.n_cables) if motion == "free" else rng.uniform(5.0, 20.0, robot.n_cables)
    return robot, alpha0, alpha_dot0, tensions, (0.5 if motion == "free" else 0.25)


@pytest.mark.parametrize("motion", ["free", "tensions"])
@pytest.mark.parametrize("name", PRESETS)
def test_trajectories_converge_as_the_step_halves(name, motion):
    robot, alpha0, alpha_dot0, tensions, duration = convergence_case(name, motion)
    errors = trajectory_errors(robot, alpha0, alpha_dot0, tensions, duration, CONVERGENCE_STEPS)
    assert np.abs(rigid_trajectory_end(robot, alpha0, alpha_dot0, tensions, duration) - alpha0).max() > 1e-2  # it moved
    for coarse, fine in zip(errors, errors[1:]):
        assert fine < coarse / 2.5 or fine < 2e-8, errors  # (below 2e-8 rad the signed errors may cross zero)
    assert errors[-1] < 1e-6, errors


OTHER_ROBOTS = ["strut-routed", "hybrid", "written-routes", "point-inertia", "massless-bar", "tilted"]


def other_robot(name: str) -> xjoint.Robot:
    """Robots that are not presets: generated routings (strut-routed: diagonal-left cases), routes
    written out, point inertia, a massless bar, an end-effector inertia with a base angle and an
    oblique gravity."""
    proto = xjoint.Robot.preset("3j3c-prototype")
    if name == "strut-routed":
        return xjoint.Robot.preset("6j4c").with_routing("strut-routed", [2, 2, 2])
    if name == "hybrid":
        return proto.with_routing("hybrid", [1, 1, 1])
    if name == "written-routes":
        return proto.with_cables([{"name": "a", "route": ["diagonal-left", "left", "none"]},
                                  {"name": "b", "route": ["right", "right", "right"]},
                                  {"name": "c", "route": ["diagonal", "diagonal", "left"]}])
    if name == "point-inertia":
        return proto.replace(inertia="point")
    if name == "massless-bar":
        return proto.replace(left_diagonal_mass=0.0, motor_inertia=0.0)
    assert name == "tilted"
    return xjoint.Robot.preset("4j3c-force").replace(ee_inertia=1e-3, base_angle=0.7, gravity=(3.0, -9.0))


@pytest.mark.parametrize("name", PRESETS + ["chain-10j4c"] + OTHER_ROBOTS)
def test_cross_validation_table(name):
    if name in OTHER_ROBOTS:
        robot = other_robot(name)
    else:
        robot = chain_10_4() if name == "chain-10j4c" else xjoint.Robot.preset(name)
    rows = cross_validation(robot, states=3, seed=5)
    assert len(rows) == 11
    failed = [(c.quantity, c.difference, c.tolerance) for c in rows if not c.passed]
    assert failed == []


def test_export_command(tmp_path, capsys):
    out = tmp_path / "robot.xml"
    assert main(["export-mjcf", "4j3c-force", "-o", str(out), "--timestep", "1e-4", "--wall", "-0.22"]) == 0
    # 4 loops closed, 3 motors tied to their cables (pulleys and motor inertia)
    assert "15 joints, 7 equality constraints" in capsys.readouterr().out
    model = mujoco.MjModel.from_xml_path(str(out))
    assert model.opt.timestep == 1e-4 and model.neq == 7
    assert mujoco.mj_name2id(model, mujoco.mjtObj.mjOBJ_GEOM, "wall") >= 0
    toml = tmp_path / "mine.toml"
    toml.write_text(xjoint.preset_toml("2j2c"))
    assert main(["export-mjcf", str(toml), "-o", str(tmp_path / "mine.xml"), "--pulleys", "ignore",
                 "--obstacle=-0.07,0.15,0.01"]) == 0  # (with "=": a value that starts with "-")
    model = mujoco.MjModel.from_xml_path(str(tmp_path / "mine.xml"))
    assert model.njnt == 6 and mujoco.mj_name2id(model, mujoco.mjtObj.mjOBJ_GEOM, "obstacle") >= 0


@pytest.mark.parametrize(
    "argv, message",
    [
        (["export-mjcf", "2j2c", "-o", "robot.txt"], "-o: an MJCF model is written as a .xml file"),
        (["export-mjcf", "no-such-robot", "-o", "r.xml"], "neither a preset"),
        (["export-mjcf", "2j2c", "-o", "r.xml", "--wall", "1,2"], "--wall: expected one x position"),
        (["export-mjcf", "2j2c", "-o", "r.xml", "--wall", "x"], "--wall: expected numbers"),
        (["export-mjcf", "2j2c", "-o", "r.xml", "--obstacle", "0.1,0.2"], "--obstacle: expected X,Y,RADIUS"),
    ],
)
def test_export_command_errors(argv, message, capsys, tmp_path, monkeypatch):
    monkeypatch.chdir(tmp_path)
    assert main(argv) == 2
    assert message in capsys.readouterr().err
    assert list(tmp_path.iterdir()) == []  # nothing written


def test_export_command_refuses_a_bad_timestep(capsys):
    with pytest.raises(SystemExit):
        main(["export-mjcf", "2j2c", "--timestep", "0"])
    assert "positive, finite time step" in capsys.readouterr().err


@pytest.mark.parametrize(
    "kwargs, field",
    [
        (dict(timestep=0.0), "timestep"),
        (dict(timestep=float("nan")), "timestep"),
        (dict(integrator="rk45"), "integrator"),
        (dict(pulleys="split"), "pulleys"),
        (dict(wall="left"), "wall"),
        (dict(wall=float("inf")), "wall.position"),
        (dict(wall=xjoint.Wall(position=0.1, normal_sign=1.0, stiffness=1e5)), None),
        (dict(tolerance=-1.0), "tolerance"),
    ],
)
def test_bad_export_arguments_name_the_field(kwargs, field):
    robot = xjoint.Robot.preset("2j2c")
    if field is None:
        assert "<geom name=\"wall\"" in to_mjcf(robot, **kwargs)
        return
    with pytest.raises(MujocoError) as e:
        to_mjcf(robot, **kwargs)
    assert e.value.field == field
    assert isinstance(e.value, xjoint.XjointError)


def test_bad_state_arguments_name_the_field():
    mj = MujocoRobot(xjoint.Robot.preset("2j2c"))
    with pytest.raises(MujocoError, match="alpha: expected 2 values"):
        mj.qpos([0.1])
    with pytest.raises(MujocoError, match="alpha_dot: must be finite"):
        mj.qvel([0.1, 0.2], [np.nan, 0.0])
    with pytest.raises(MujocoError, match="tensions: expected 2 values"):
        mj.set_tensions(mj.make_data(), [1.0])
    with pytest.raises(MujocoError, match="robot: expected an xjoint.Robot"):
        to_mjcf("2j2c")  # type: ignore[arg-type]


def test_fig11_wall_scenario_with_the_mujoco_plant():
    """Seed 000 Fig. 11 (contact supervisor: PCTC to the wall, PHFMC at 3 N along it): the force on
    the wall with MuJoCo's contact is the xjoint plant's within 5 % (ideal sensors in both)."""
    import os

    from xjoint import scenario

    here = os.path.dirname(__file__)
    sc = scenario.load(os.path.join(here, "..", "..", "examples", "seed000-fig11-phfmc-wall.toml"))
    _, data = sc.variants()[0]
    robot, ctrl, ref, kw = sc.build(data)
    kw["sensors"] = xjoint.SensorOptions()
    run = xjoint.simulate(robot, ctrl, ref, **kw)
    robot2, ctrl2, ref2, kw2 = sc.build(data)
    mrun = simulate(robot2, ctrl2, ref2, duration=kw2["duration"], alpha0=kw2["alpha0"],
                    control_period=kw2["control_period"], wall=kw2["wall"])
    assert np.array_equal(mrun.t, run.t)
    f_xj, f_mj = run.f_ext[:, 0], mrun.f_ext[:, 0]
    for start, end in [(1.0, 2.0), (2.0, 5.0), (5.0, 6.0), (6.0, 9.0), (9.0, 10.0)]:  # in contact, still and sliding
        s = (run.t >= start) & (run.t < end)
        assert np.all(mrun.in_contact[s]) and np.all(run.in_contact[s])
        assert abs(f_mj[s].mean() - f_xj[s].mean()) < 0.05 * f_xj[s].mean()
        assert np.abs(f_mj[s] - f_xj[s]).max() < 0.05 * 3.0
        assert np.abs(mrun.ee[s, :2] - run.ee[s, :2]).max() < 2e-3
    # Coulomb friction 0.1 along the wall while sliding down (2-5 s) and up (6-9 s)
    s = (run.t >= 2.5) & (run.t < 4.5)
    assert abs(mrun.f_ext[s, 1].mean() - 0.1 * f_mj[s].mean()) < 0.01
    assert not np.any(mrun.in_contact[run.t > 11.0]) and abs(mrun.ee[-1, 0] + 0.19) < 1e-3


def test_an_obstacle_blocks_the_bars():
    """Seed 001 §5.3: an obstacle in the way of the bending robot stops its bars (MuJoCo contacts)."""
    robot = xjoint.Robot.preset("2j2c")
    obstacle = (-0.07, 0.15, 0.01)
    free, blocked = Plant(robot), Plant(robot, obstacle=obstacle)
    for plant in (free, blocked):
        plant.reset([0.0, 0.0])
        plant.step([30.0, 0.0], 0.5)  # the left cable bends both joints to the left
    assert free.alpha.min() > np.radians(40.0) and free.data.ncon == 0
    assert blocked.alpha.sum() < free.alpha.sum() - np.radians(30.0) and blocked.data.ncon > 0
    # no bar passes into the obstacle: its centre stays a radius and a bar's radius (4 mm) from every bar
    centre = np.array(obstacle[:2])

    def distance(p, q):
        t = np.clip(np.dot(centre - p, q - p) / np.dot(q - p, q - p), 0.0, 1.0)
        return np.linalg.norm(centre - (p + t * (q - p)))

    for a, b, c, d in robot.joint_points(blocked.alpha):
        for p, q in ((a, d), (b, c), (c, d)):
            assert distance(p, q) > obstacle[2] + 0.004 - 1e-3
    with pytest.raises(MujocoError) as e:
        to_mjcf(robot, obstacle=(0.0, 0.1, -0.01))
    assert e.value.field == "obstacle"


def test_plant_holds_the_tensions_and_checks_its_arguments():
    robot = xjoint.Robot.preset("2j2c")
    plant = Plant(robot, timestep=1e-4)
    eq = robot.equilibrium({"x": robot.end_effector(np.radians([20.0, 20.0]))[0]}, f_min=10.0)
    plant.reset(eq.alpha)
    plant.step(eq.tensions, 0.2)  # the equilibrium's tensions hold the robot still
    assert np.abs(plant.alpha - eq.alpha).max() < 1e-6 and abs(plant.time - 0.2) < 1e-12
    plant.step(eq.tensions * 1.5, 0.05)  # and others move it
    assert np.abs(plant.alpha - eq.alpha).max() > 1e-3
    with pytest.raises(MujocoError, match="duration: 1.5e-05 s is not a whole number"):
        plant.step(eq.tensions, 1.5e-5)
    with pytest.raises(MujocoError) as e:
        simulate(robot, xjoint.Pctc(robot, outputs="x"), None, duration=-1.0)
    assert e.value.field == "duration"
    with pytest.raises(MujocoError) as e:
        simulate(robot, xjoint.Pctc(robot, outputs="x"), None, duration=1.0)
    assert e.value.field == "reference"


def test_offscreen_pictures_of_the_export():
    """MuJoCo's offscreen renderer (EGL from Debian's Mesa) draws the exported robot: a picture
    per pose, not blank, the bent pose unlike the straight one, the wall in the scene."""
    from xjoint.mujoco import render

    robot = xjoint.Robot.preset("4j3c-force")
    straight, bent = render(robot, [np.zeros(4), np.radians([15, 15, 20, 20])], width=200, height=200)
    assert straight.shape == bent.shape == (200, 200, 3) and straight.dtype == np.uint8
    assert straight.std() > 5.0 and bent.std() > 5.0  # the bars, springs and cables are drawn
    assert np.abs(straight.astype(int) - bent.astype(int)).mean() > 1.0
    (with_wall,) = render(robot, [np.radians([15, 15, 20, 20])], width=200, height=200, wall=-0.22)
    assert np.abs(with_wall.astype(int) - bent.astype(int)).mean() > 0.1
    with pytest.raises(xjoint.XjointError, match="poses"):
        render(robot, [])


def _fig11_text(engine: str) -> str:
    import os

    here = os.path.dirname(__file__)
    text = open(os.path.join(here, "..", "..", "examples", "seed000-fig11-phfmc-wall.toml")).read()
    start = text.index("[sensors]")
    text = text[:start] + text[text.index("\n[", start + 1) + 1:]  # ideal sensors on both plants
    return text.replace("[plant]\n", f"[plant]\nengine = \"{engine}\"\n")


def test_a_scenario_runs_on_the_mujoco_plant(tmp_path):
    """`[plant] engine = "mujoco"`: the scenario runner drives MuJoCo's model and logs what it logs
    for its own plant (the same CSV columns); the wall force in steady contact is the xjoint plant's
    within 5 %; what the MuJoCo plant does not model is refused by name."""
    import os

    from xjoint import scenario

    base = os.path.join(os.path.dirname(__file__), "..", "..", "examples")
    ours = scenario.loads(_fig11_text("xjoint"), origin="fig11", base_dir=base).run()[0].result
    theirs = scenario.loads(_fig11_text("mujoco"), origin="fig11", base_dir=base).run()[0].result
    assert theirs.columns()[0] == ours.columns()[0] and theirs.stopped is None
    steady = (ours.t > 1.1) & (ours.t < 10.3)
    assert np.all(theirs.in_contact[steady]) and np.all(ours.in_contact[steady])
    assert np.abs(theirs.f_ext[steady, 0] - ours.f_ext[steady, 0]).max() < 0.05 * 3.0
    assert np.allclose(theirs.q_d, ours.q_d)
    theirs.to_csv(str(tmp_path / "run.csv"))
    assert np.isfinite(theirs.lam).all() and (theirs.min_cable >= 0).all()
    for change, field in (("cables = \"elastic\"", "plant.cables"), ("motor_friction = true", "plant.motor_friction")):
        with pytest.raises(xjoint.XjointError, match=field):
            scenario.loads(_fig11_text("mujoco").replace("[plant]\n", f"[plant]\n{change}\n"), origin="fig11", base_dir=base)
    with pytest.raises(xjoint.XjointError, match="engine"):
        scenario.loads(_fig11_text("bullet"), origin="fig11", base_dir=base)
