"""Spatial robots against MuJoCo: every spatial preset exported by xjoint.mujoco.to_mjcf
(each X-joint's bodies in its plane's frame, the base hinge, the tendons around the axis)
and evaluated by MuJoCo itself, as test_mujoco.py does for the planar robots.

MuJoCo closes the X-joint loops by soft constraints, so its model is compared on the loop
manifold: its M, bias, passive and actuator forces projected with G = d qvel / d q_dot
(:meth:`xjoint.mujoco.MujocoSpatialRobot.reduced`), the loops as rigid constraints.

``python python/tests/test_mujoco_spatial.py [states]`` prints the largest differences over
``states`` random states per robot (default 200, as the tests), the figures the tests bound.
"""

from __future__ import annotations

import sys

import numpy as np
import pytest

import xjoint

mujoco = pytest.importorskip("mujoco")
if not hasattr(xjoint, "SpatialRobot"):  # pragma: no cover - the core's spatial model is not built in
    pytest.skip("xjoint.SpatialRobot is not available", allow_module_level=True)

from xjoint.mujoco import (  # noqa: E402
    MujocoError,
    MujocoSpatialRobot,
    forward_dynamics,
    rigid_trajectory_end,
    to_mjcf,
    trajectory_errors,
)

SPATIAL = xjoint.spatial_presets()
"""4j3c-spatial (pulleys and their wraps, side routes, motor joints, a vertical base) and
neck-6j4c-spatial (planes at 0 and 90 deg, tendons around the axis)."""


def _edited(preset: str, *changes: tuple[str, str]) -> str:
    text = xjoint.spatial_preset_toml(preset)
    for old, new in changes:
        assert old in text, old
        text = text.replace(old, new, 1)
    return text


VARIANTS = {
    # the planes turned from joint to joint on the robot with pulleys and side routes (the cables'
    # attachment pulleys in turned planes), a tilted base axis, a base angle, gravity with a z part,
    # an end-effector inertia
    "4j3c-twisted": lambda: _edited(
        "4j3c-spatial",
        ("joint_planes_deg = 0.0", "gravity = [1.0, -9.6, 1.5]\njoint_planes_deg = [20.0, 50.0, 95.0, -40.0]\n#"),
        ("axis = [0.0, 1.0, 0.0]", "axis = [0.2, 1.0, 0.1]"),
        ("short_length = 0.050", "short_length = 0.050\nbase_angle = 0.3"),
        ("mass = 0.248", "mass = 0.248\ninertia = 1e-3")),
    # the left springs 3-5 % softer than the right ones: the neck leans at rest, in both of its
    # planes, and further out when it spins
    "neck-leaning": lambda: _edited(
        "neck-6j4c-spatial",
        ("k_left = [3000.0, 3000.0, 2400.0, 2400.0, 1200.0, 1200.0]",
         "k_left = [2850.0, 2900.0, 2300.0, 2300.0, 1150.0, 1150.0]")),
    # point masses (no rotary inertia: MuJoCo's floor of 1e-14 kg m^2 instead) on turned planes
    "4j3c-twisted-point": lambda: VARIANTS["4j3c-twisted"]().replace('inertia = "rod"', 'inertia = "point"', 1),
    # no base joint (q = alpha)
    "neck-fixed": lambda: _edited(
        "neck-6j4c-spatial",
        ("[spatial.base]\naxis = [0.0, 1.0, 0.0]\ninertia = 5e-3\nviscous = 0.01\ntorque_max = 5.0", "")),
}
"""Robots that are not presets: built from a preset's TOML text."""

ROBOTS = SPATIAL + list(VARIANTS)
OMEGA = 2.0
"""The steady base rate [rad/s] of the relative equilibrium."""


def robot_of(name: str):
    if name in VARIANTS:
        return xjoint.SpatialRobot.from_toml_string(VARIANTS[name](), origin=name)
    return xjoint.SpatialRobot.preset(name)


def rel(a: np.ndarray, b: np.ndarray) -> float:
    return float(np.abs(np.asarray(a) - np.asarray(b)).max() / max(np.abs(b).max(), 1e-300))


def tension_range(robot) -> tuple[float, float]:
    p = robot.parameters().planar
    f_max = p.f_max if p.f_max is not None else 40.0
    return min(p.f_min, f_max), f_max


def base_torque_range(robot) -> float:
    base = robot.parameters().base
    if base is None:
        return 0.0
    return base.torque_max if base.torque_max is not None else 1.0


def states(robot, count: int, seed: int):
    """Random (q, q_dot, tensions, base torque): alpha in [-1.2, 1.2] rad, psi anywhere, rates in
    [-3, 3] rad/s (psi_dot too), tensions within [f_min, f_max], a base torque within its limit."""
    rng = np.random.default_rng(seed)
    n, nc = robot.n_joints, robot.n_cables
    lo, hi = tension_range(robot)
    t_max = base_torque_range(robot)
    out = []
    for _ in range(count):
        alpha, alpha_dot = rng.uniform(-1.2, 1.2, n), rng.uniform(-3.0, 3.0, n)
        if robot.has_base:
            q = np.concatenate([[rng.uniform(-np.pi, np.pi)], alpha])
            q_dot = np.concatenate([[rng.choice([-1.0, 1.0]) * rng.uniform(0.5, 3.0)], alpha_dot])
        else:
            q, q_dot = alpha, alpha_dot
        out.append((q, q_dot, rng.uniform(lo, hi, nc), float(rng.uniform(-t_max, t_max))))
    return out


_MODELS: dict[str, tuple] = {}


def model(name: str):
    """(robot, MujocoSpatialRobot) of a spatial preset or variant, loaded once."""
    if name not in _MODELS:
        robot = robot_of(name)
        _MODELS[name] = (robot, MujocoSpatialRobot(robot))
    return _MODELS[name]


# ---- the measurements (each test bounds some; __main__ prints them all) ------------------
def dynamics_errors(name: str, count: int, seed: int = 2) -> dict[str, float]:
    """Largest differences of M, kinetic and potential energy, and forward dynamics (q_ddot)."""
    robot, mj = model(name)
    worst: dict[str, float] = {}

    def note(key: str, value: float) -> None:
        worst[key] = max(worst.get(key, 0.0), float(value))

    for q, q_dot, tensions, torque in states(robot, count, seed):
        ev = robot.evaluate(q, q_dot)
        data = mj.make_data(q, q_dot)
        m_q, _ = mj.reduced(data, q, q_dot)
        note("M (relative)", rel(m_q, ev.mass))
        note("kinetic energy (relative)", abs(data.energy[1] - ev.kinetic_energy) / max(ev.kinetic_energy, 1e-12))
        note("potential energy [J] / max(1, |U|)", abs(data.energy[0] - ev.potential_energy) / max(1.0, abs(ev.potential_energy)))
        expected = robot.forward_dynamics(q, q_dot, tensions, base_torque=torque)
        note("forward dynamics (relative)", rel(forward_dynamics(mj, q, q_dot, tensions, base_torque=torque), expected))
    return worst


def kinematics_errors(name: str, count: int, seed: int = 1) -> dict[str, float]:
    """Largest differences of the state conversion, the link frames, the end effector, its
    Jacobian and J_dot q_dot, the cable lengths and Z, the springs."""
    robot, mj = model(name)
    m = mj.model
    worst: dict[str, float] = {}

    def note(key: str, value: float) -> None:
        worst[key] = max(worst.get(key, 0.0), float(value))

    n = robot.n_joints
    for q, q_dot, _, _ in states(robot, count, seed):
        data = mj.make_data(q, q_dot)
        q_back, q_dot_back = mj.state(data)
        note("q, q_dot round trip", max(np.abs(q_back - q).max(), np.abs(q_dot_back - q_dot).max()))
        note("loop constraints at qpos(q) [m]", np.abs(data.efc_pos[: data.nefc]).max())
        note("link frames", np.abs(mj.link_frames(data) - robot.link_frames(q)).max())
        ev = robot.evaluate(q, q_dot)
        position, rotation = mj.end_effector(data)
        note("end-effector position [m]", np.abs(position - ev.ee_position).max())
        note("end-effector rotation", np.abs(rotation - ev.ee_rotation).max())
        # the Jacobian (linear rows, angular rows) and J_dot q_dot of the end effector
        g = mj.tangent(q)
        jp, jr = np.zeros((3, m.nv)), np.zeros((3, m.nv))
        mujoco.mj_jacSite(m, data, jp, jr, mj.ee_site)
        jac = np.vstack([jp, jr]) @ g
        note("end-effector Jacobian (relative)", rel(jac, ev.jacobian))
        if hasattr(mujoco, "mj_jacDot"):
            dp, dr = np.zeros((3, m.nv)), np.zeros((3, m.nv))
            body = int(m.site_bodyid[mj.ee_site])
            mujoco.mj_jacDot(m, data, dp, dr, data.site_xpos[mj.ee_site], body)
            jdot = np.vstack([dp, dr]) @ data.qvel + np.vstack([jp, jr]) @ mj.qacc_bias(q, q_dot)
            note("J_dot q_dot (relative)", rel(jdot, ev.jacobian_dot_q_dot))
        # cable lengths (variable part) and Z = -dl/dq from MuJoCo's tendons
        note("cable lengths [m]", np.abs(mj.cable_lengths(data) - ev.lengths).max())
        z = -(mj.cable_jacobian(data) @ g).T
        note("Z (relative)", rel(z, ev.z))
        if robot.has_base:
            note("Z's base row [m]", np.abs(z[0]).max())
        geo = robot.joint_geometry(q[1:] if robot.has_base else q)
        for i in range(n):
            for side in ("left", "right"):
                t = mujoco.mj_name2id(m, mujoco.mjtObj.mjOBJ_TENDON, f"spring{i + 1}_{side}")
                if t >= 0:
                    note("spring lengths [m]", abs(data.ten_length[t] - geo[i][f"l_{side}"][0]))
    return worst


def _residual(mj: MujocoSpatialRobot, q: np.ndarray, q_dot: np.ndarray, torque: float) -> np.ndarray:
    """MuJoCo's generalised force on the loop manifold at (q, q_dot), no tension, the base motor
    at ``torque``: zero at a (relative) equilibrium."""
    data = mujoco.MjData(mj.model)
    mj.set_tensions(data, np.zeros(mj.robot.n_cables), torque)
    mj.set_state(data, q, q_dot)
    return mj.reduced(data, q, q_dot)[1]


def equilibrium_error(name: str, omega: float) -> tuple[float, float]:
    """(largest residual [N m], Newton step [rad]) of MuJoCo's model at xjoint's relative
    equilibrium under a steady base rate omega at psi = 0.4 (0: the rest pose), no tension: the
    alpha rows of MuJoCo's generalised force on the loops (qfrc_passive + qfrc_actuator -
    qfrc_bias, with qvel = the base rate; the base motor holds psi), and the step to MuJoCo's own
    equilibrium by MuJoCo's stiffness (central differences of those rows)."""
    robot, mj = model(name)
    psi = 0.4 if robot.has_base else 0.0
    alpha = np.asarray(robot.relative_equilibrium(omega, psi=psi).alpha, dtype=float)
    n = robot.n_joints
    assert robot.has_base or omega == 0.0

    def alpha_rows(a: np.ndarray) -> np.ndarray:
        if robot.has_base:
            q, q_dot = np.concatenate([[psi], a]), np.concatenate([[omega], np.zeros(n)])
            return _residual(mj, q, q_dot, 0.0)[1:]
        return _residual(mj, a, np.zeros(n), 0.0)

    h = 1e-6
    stiffness = np.column_stack([-(alpha_rows(alpha + h * e) - alpha_rows(alpha - h * e)) / (2 * h) for e in np.eye(n)])
    residual = alpha_rows(alpha)
    step = np.linalg.solve(stiffness, residual)
    return float(np.abs(residual).max()), float(np.abs(step).max())


# ---- the tests -------------------------------------------------------------------------
STATES = 200
"""Random states per robot (all of them take about 0.4 s per robot: no test here is slow)."""


@pytest.mark.parametrize("name", ROBOTS)
def test_forward_dynamics(name):
    """q_ddot at 200 random states (psi_dot and the bending rates nonzero, tensions within
    [f_min, f_max], a base torque within its limit), the loops rigid: xjoint's against MuJoCo's
    to 1e-9, and M and the energies (measured: 3e-11, 2e-12 and 2e-15)."""
    worst = dynamics_errors(name, STATES, seed=20)
    assert worst["forward dynamics (relative)"] < 1e-9, worst
    assert worst["M (relative)"] < 1e-9, worst
    assert worst["kinetic energy (relative)"] < 1e-9, worst
    assert worst["potential energy [J] / max(1, |U|)"] < 1e-9, worst


@pytest.mark.parametrize("name", ROBOTS)
def test_kinematics_lengths_and_z(name):
    """At 200 random poses: Z (xjoint's evaluate(q).z against MuJoCo's tendon Jacobians through
    qvel = G q_dot; its base row zero), the cable and spring lengths, the link frames, the end
    effector's pose, Jacobian and J_dot q_dot, the state conversion and the loops closed by it."""
    worst = kinematics_errors(name, STATES, seed=21)
    for key, bound in [("q, q_dot round trip", 1e-14), ("loop constraints at qpos(q) [m]", 1e-12), ("link frames", 1e-12),
                       ("end-effector position [m]", 1e-12), ("end-effector rotation", 1e-12),
                       ("end-effector Jacobian (relative)", 1e-9), ("cable lengths [m]", 1e-12), ("Z (relative)", 1e-9),
                       ("Z's base row [m]", 1e-12), ("spring lengths [m]", 1e-12), ("J_dot q_dot (relative)", 1e-9)]:
        if key in worst:
            assert worst[key] < bound, (key, worst)
    assert "Z (relative)" in worst and "J_dot q_dot (relative)" in worst


@pytest.mark.parametrize("name", ROBOTS)
def test_rest_pose(name):
    """MuJoCo's forces vanish at xjoint's rest pose (relative_equilibrium(0)): within 1e-6 rad of
    MuJoCo's own rest pose."""
    residual, step = equilibrium_error(name, 0.0)
    assert step < 1e-6, (residual, step)
    assert residual < 1e-9, (residual, step)


@pytest.mark.parametrize("name", ROBOTS)
def test_relative_equilibrium_under_a_steady_base_rotation(name):
    """At xjoint's relative equilibrium for psi_dot = 2 rad/s (the base motor holding the rate),
    MuJoCo's forces vanish: the centrifugal load is the same in both models; and it is not the
    rest pose (the check can fail)."""
    robot, _ = model(name)
    if not robot.has_base:
        pytest.skip("no base joint")
    residual, step = equilibrium_error(name, OMEGA)
    assert step < 1e-6, (residual, step)
    assert residual < 1e-9, (residual, step)
    rest = robot.relative_equilibrium(0.0, psi=0.4).alpha
    spinning = robot.relative_equilibrium(OMEGA, psi=0.4).alpha
    if name != "neck-6j4c-spatial":  # (its symmetric neck stands straight, spinning or not)
        assert np.abs(spinning - rest).max() > 1e-3


@pytest.mark.parametrize("motion", ["free", "driven"])
@pytest.mark.parametrize("name", ROBOTS)
def test_trajectories_converge_as_the_step_halves(name, motion):
    """MuJoCo's trajectory (RK4, the soft loops) from near the rest pose, the base spinning at
    1.5 rad/s, converges to xjoint's rigid one (DOP853) at second order as the step halves:
    free for 0.5 s, or for 0.25 s under tensions and a base torque held (measured: 4.0 times
    smaller per halving, 4e-8 rad at 5e-5 s at most)."""
    robot = robot_of(name)
    rng = np.random.default_rng(11)
    n = robot.n_joints
    psi = 0.4 if robot.has_base else 0.0
    alpha0 = robot.relative_equilibrium(0.0, psi=psi).alpha + rng.uniform(-0.2, 0.2, n)
    alpha_dot0 = rng.uniform(-1.0, 1.0, n)
    q0, q_dot0 = (np.r_[psi, alpha0], np.r_[1.5, alpha_dot0]) if robot.has_base else (alpha0, alpha_dot0)
    tensions = np.zeros(robot.n_cables) if motion == "free" else rng.uniform(5.0, 20.0, robot.n_cables)
    torque = 0.05 if robot.has_base and motion == "driven" else 0.0
    duration = 0.5 if motion == "free" else 0.25
    errors = trajectory_errors(robot, q0, q_dot0, tensions, duration, (2e-4, 1e-4, 5e-5), base_torque=torque)
    end = rigid_trajectory_end(robot, q0, q_dot0, tensions, duration, base_torque=torque)
    assert np.abs(end - q0).max() > 0.1  # it moved
    for coarse, fine in zip(errors, errors[1:]):
        assert fine < coarse / 3.5 or fine < 2e-8, errors
    assert errors[-1] < 1e-7, errors


@pytest.mark.parametrize("name", ROBOTS)
def test_a_wrench_on_the_end_effector(name):
    """forward_dynamics with f_ext = [f, m] (world frame) on the end effector: xjoint's q_ddot plus
    M^-1 J^T w, J the end effector's Jacobian (linear rows, then angular)."""
    robot, mj = model(name)
    rng = np.random.default_rng(9)
    for q, q_dot, tensions, torque in states(robot, 5, seed=8):
        wrench = rng.uniform(-5.0, 5.0, 6)
        ev = robot.evaluate(q, q_dot)
        free = robot.forward_dynamics(q, q_dot, tensions, base_torque=torque)
        expected = free + np.linalg.solve(ev.mass, ev.jacobian.T @ wrench)
        assert rel(forward_dynamics(mj, q, q_dot, tensions, wrench, base_torque=torque), expected) < 1e-9
        expected = free + np.linalg.solve(ev.mass, ev.jacobian[:3].T @ wrench[:3])
        assert rel(forward_dynamics(mj, q, q_dot, tensions, wrench[:3], base_torque=torque), expected) < 1e-9
    with pytest.raises(MujocoError, match="f_ext"):
        forward_dynamics(mj, q, q_dot, tensions, wrench[:2])


PLANAR_TWINS = ["2j2c", "4j3c-force", "3j3c-prototype"]


@pytest.mark.parametrize("how", ["toml", "from_planar"])
@pytest.mark.parametrize("preset", PLANAR_TWINS)
def test_flat_spatial_robot_exports_the_planar_numbers(preset, how):
    """A spatial robot with every plane at 0 and no base (a planar preset's TOML with a
    ``[spatial]`` table of planes at 0, or SpatialRobot.from_planar) exports a model whose numbers
    are the planar robot's: its lengths, Z, M and forward dynamics are the planar xjoint's, and
    those of the planar export."""
    planar = xjoint.Robot.preset(preset)
    if how == "toml":
        spatial = xjoint.SpatialRobot.from_toml_string(xjoint.preset_toml(preset) + "\n[spatial]\njoint_planes_deg = 0.0\n")
    else:
        spatial = xjoint.SpatialRobot.from_planar(planar)
    assert not spatial.has_base and spatial.n_dof == planar.n_joints
    assert np.all(np.asarray(spatial.parameters().joint_planes) == 0.0)
    mj, flat = MujocoSpatialRobot(spatial), xjoint.mujoco.MujocoRobot(planar)
    for alpha, alpha_dot, tensions, _ in states(spatial, 6, seed=4):
        data, data_flat = mj.make_data(alpha, alpha_dot), flat.make_data(alpha, alpha_dot)
        ev = planar.evaluate(alpha, alpha_dot)
        assert np.abs(mj.cable_lengths(data) - ev.lengths).max() < 1e-12
        assert np.abs(mj.cable_lengths(data) - flat.cable_lengths(data_flat)).max() < 1e-12
        assert np.abs(-(mj.cable_jacobian(data) @ mj.tangent(alpha)).T - ev.z).max() < 1e-12
        m_q, _ = mj.reduced(data, alpha, alpha_dot)
        assert rel(m_q, ev.mass) < 1e-9
        expected = planar.forward_dynamics(alpha, alpha_dot, tensions)
        assert rel(forward_dynamics(mj, alpha, alpha_dot, tensions), expected) < 1e-9
        assert rel(forward_dynamics(flat, alpha, alpha_dot, tensions), expected) < 1e-9
        position, rotation = mj.end_effector(data)
        x, y, gamma = planar.end_effector(alpha)
        assert np.abs(position - [x, y, 0.0]).max() < 1e-12
        assert np.abs(rotation[:2, :2] - [[np.cos(gamma), -np.sin(gamma)], [np.sin(gamma), np.cos(gamma)]]).max() < 1e-12
    # the same model as the planar export, but for the spatial sites and the rods' 3D inertia
    assert (mj.model.nq, mj.model.nv, mj.model.neq, mj.model.nu, mj.model.ntendon) == \
        (flat.model.nq, flat.model.nv, flat.model.neq, flat.model.nu, flat.model.ntendon)


@pytest.mark.parametrize("name", ROBOTS)
def test_export_structure(name):
    """The hinges (three per joint, the base, the motors), the base hinge's armature, damping and
    motor, the gravity, a guide per link for each tendon around the axis; each joint's bodies in a
    frame turned by its plane's twist."""
    robot = robot_of(name)
    xml = to_mjcf(robot)
    planes = np.asarray(robot.parameters().joint_planes)
    assert xml.count("<frame ") == int(planes[0] != 0.0) + int(np.count_nonzero(np.diff(planes)))
    m = mujoco.MjModel.from_xml_string(xml)
    assert m.nq == m.nv == 3 * robot.n_joints + (1 if robot.has_base else 0) + len(
        [j for j in range(m.njnt) if mujoco.mj_id2name(m, mujoco.mjtObj.mjOBJ_JOINT, j).startswith("motor")])
    if robot.has_base:
        base = robot.parameters().base
        j = mujoco.mj_name2id(m, mujoco.mjtObj.mjOBJ_JOINT, "base")
        assert m.dof_armature[m.jnt_dofadr[j]] == base.inertia and m.dof_damping[m.jnt_dofadr[j]] == base.viscous
        a = mujoco.mj_name2id(m, mujoco.mjtObj.mjOBJ_ACTUATOR, "base")
        assert a == m.nu - 1 and m.actuator_gear[a, 0] == 1.0
        if base.torque_max is not None:
            assert list(m.actuator_ctrlrange[a]) == [-base.torque_max, base.torque_max]
    assert np.allclose(m.opt.gravity, robot.parameters().gravity, rtol=0, atol=0)
    for j, (cable, tendon) in enumerate(zip(robot.cables, robot.parameters().tendons)):
        guides = [k for k in range(robot.n_joints + 1)
                  if mujoco.mj_name2id(m, mujoco.mjtObj.mjOBJ_SITE, f"cable{j}_guide{k}") >= 0]
        crossed = sum(1 for word in cable.route if word != "none")
        assert guides == (list(range(crossed + 1)) if tendon is not None else [])


def test_bad_state_arguments_name_the_field():
    robot = xjoint.SpatialRobot.preset(SPATIAL[0])
    mj = MujocoSpatialRobot(robot)
    with pytest.raises(MujocoError, match="q: expected"):
        mj.qpos(np.zeros(robot.n_dof + 1))
    with pytest.raises(MujocoError, match="q_dot: must be finite"):
        mj.qvel(np.zeros(robot.n_dof), np.full(robot.n_dof, np.nan))
    flat = MujocoSpatialRobot(xjoint.SpatialRobot.from_toml_string(xjoint.preset_toml("2j2c")))
    with pytest.raises(MujocoError, match="base_torque"):
        flat.set_tensions(flat.make_data(), [1.0, 1.0], 0.5)


def test_offscreen_pictures_of_a_spatial_robot():
    """MuJoCo's offscreen renderer draws a spatial robot at its states q: not blank, the bent and
    turned pose unlike the straight one."""
    from xjoint.mujoco import render

    robot = robot_of("neck-6j4c-spatial")
    bent = np.r_[0.8, np.full(robot.n_joints, 0.35)]
    straight, turned = render(robot, [np.zeros(robot.n_dof), bent], width=160, height=160)
    assert straight.shape == turned.shape == (160, 160, 3) and straight.std() > 2.0 and turned.std() > 2.0
    assert np.abs(straight.astype(int) - turned.astype(int)).mean() > 0.5


def _report(count: int) -> None:  # pragma: no cover - a command, not a test
    for name in ROBOTS:
        rows = {**kinematics_errors(name, count, seed=21), **dynamics_errors(name, count, seed=20)}
        for omega in (0.0, OMEGA) if model(name)[0].has_base else (0.0,):
            residual, step = equilibrium_error(name, omega)
            rows[f"equilibrium at omega = {omega} rad/s: residual [N m]"] = residual
            rows[f"equilibrium at omega = {omega} rad/s: Newton step [rad]"] = step
        print(f"{name} ({count} states)")
        for key, value in rows.items():
            print(f"  {key:60s} {value:.3e}")


if __name__ == "__main__":  # pragma: no cover
    _report(int(sys.argv[1]) if len(sys.argv) > 1 else 200)


def test_the_export_command_takes_spatial_robots(tmp_path) -> None:
    import mujoco

    from xjoint.cli import main

    out = tmp_path / "neck.xml"
    assert main(["export-mjcf", "neck-6j4c-spatial", "-o", str(out)]) == 0
    model = mujoco.MjModel.from_xml_path(str(out))
    assert mujoco.mj_name2id(model, mujoco.mjtObj.mjOBJ_JOINT, "base") >= 0
    toml = tmp_path / "spatial.toml"
    toml.write_text(xjoint.spatial_preset_toml("4j3c-spatial"))
    assert main(["export-mjcf", str(toml), "-o", str(tmp_path / "mine.xml")]) == 0
    assert mujoco.mj_name2id(mujoco.MjModel.from_xml_path(str(tmp_path / "mine.xml")), mujoco.mjtObj.mjOBJ_JOINT, "base") >= 0
