"""xjoint held to MuJoCo's own evaluation of the exported model: :func:`cross_validation` (its
rows :class:`Check`), and the convergence of MuJoCo's free trajectories to xjoint's rigid ones
(:func:`trajectory_errors`, :func:`rigid_trajectory_end`)."""

from __future__ import annotations

from collections.abc import Sequence
from dataclasses import dataclass

import numpy as np
from numpy.typing import ArrayLike

from ..robot import Robot
from ..spatial import SpatialRobot
from .export import MujocoError
from .model import Array, MujocoRobot, MujocoSpatialRobot, _mujoco, forward_dynamics


@dataclass(frozen=True)
class Check:
    """One row of :func:`cross_validation`: the largest difference between xjoint and MuJoCo."""

    quantity: str
    robot: str
    difference: float
    tolerance: float

    @property
    def passed(self) -> bool:
        return bool(self.difference <= self.tolerance)


def _relative(a: ArrayLike, b: ArrayLike) -> float:
    a, b = np.asarray(a, dtype=float), np.asarray(b, dtype=float)
    return float(np.abs(a - b).max() / max(float(np.abs(b).max()), 1e-300))


def cross_validation(robot: Robot, *, states: int = 5, seed: int = 0, timestep: float = 2e-4) -> list[Check]:
    """xjoint against MuJoCo's own evaluation of the exported model at random states
    (alpha in [-1.2, 1.2] rad, rates in [-3, 3] rad/s, tensions in [0, 40] N, an end-effector
    force and moment in [-5, 5]): the largest differences, with the tolerances the tests hold
    them to. Then the rest pose: MuJoCo's forces there, and the drift of 0.5 s of MuJoCo from it.

    >>> import xjoint
    >>> all(c.passed for c in cross_validation(xjoint.Robot.preset("2j2c"), states=2))
    True
    """
    mujoco = _mujoco()
    mj = MujocoRobot(robot, timestep=timestep)
    m = mj.model
    rng = np.random.default_rng(seed)
    n, nc = robot.n_joints, robot.n_cables
    worst: dict[str, float] = {}

    def note(key: str, value: float) -> None:
        worst[key] = max(worst.get(key, 0.0), float(value))

    site = {mujoco.mj_id2name(m, mujoco.mjtObj.mjOBJ_SITE, k): k for k in range(m.nsite)}
    for _ in range(states):
        alpha, alpha_dot = rng.uniform(-1.2, 1.2, n), rng.uniform(-3.0, 3.0, n)
        tensions, f_ext = rng.uniform(0.0, 40.0, nc), rng.uniform(-5.0, 5.0, 3)
        data = mj.make_data(alpha, alpha_dot)
        pts = robot.joint_points(alpha)
        tips = max(float(np.abs(data.site_xpos[site[f"t{i + j // 2}_{('left', 'right')[j % 2]}"]][:2] - pts[i][j]).max())
                   for i in range(n) for j in range(4))
        note("bar tips [m]", tips)
        note("end-effector pose [m, rad]", float(np.abs(mj.end_effector(data) - robot.end_effector(alpha)).max()))
        note("loop and motor constraints at qpos(alpha) [m]", float(np.abs(data.efc_pos[: data.nefc]).max()))
        ev = robot.evaluate(alpha, alpha_dot)
        note("cable lengths [m]", float(np.abs(mj.cable_lengths(data) - ev.lengths).max()))
        note("Z [m]", float(np.abs(-(mj.cable_jacobian(data) @ mj.tangent(alpha)).T - ev.z).max()))
        m_alpha, _ = mj.reduced(data, alpha, alpha_dot)
        note("M (relative)", _relative(m_alpha, ev.mass))
        kinetic = robot.kinetic_energy(alpha, alpha_dot)
        note("kinetic energy (relative)", abs(data.energy[1] - kinetic) / kinetic)
        potential = robot.potential_energy(alpha)
        note("potential energy [J] / max(1, |U|)", abs(data.energy[0] - potential) / max(1.0, abs(potential)))
        expected = robot.forward_dynamics(alpha, alpha_dot, tensions, f_ext)
        note("forward dynamics (relative)", _relative(forward_dynamics(mj, alpha, alpha_dot, tensions, f_ext), expected))
    rest = robot.rest_pose()
    data = mj.make_data(rest)
    note("forces at xjoint's rest pose [N m]", float(np.abs(mj.reduced(data, rest, np.zeros(n))[1]).max()))
    mujoco.mj_step(m, data, int(round(0.5 / timestep)))
    note(f"drift from the rest pose in 0.5 s at {timestep:g} s [rad]", float(np.abs(mj.alpha(data.qpos) - rest).max()))
    tolerance = {"M (relative)": 1e-9, "kinetic energy (relative)": 1e-9, "potential energy [J] / max(1, |U|)": 1e-9,
                 "forward dynamics (relative)": 1e-9, "forces at xjoint's rest pose [N m]": 1e-9}
    return [Check(key, robot.name, value, tolerance.get(key, 1e-6 if key.startswith("drift") else 1e-12))
            for key, value in worst.items()]


def rigid_trajectory_end(robot: Robot | SpatialRobot, alpha0: ArrayLike, alpha_dot0: ArrayLike, tensions: ArrayLike,
                         duration: float, *, base_torque: float = 0.0) -> Array:
    """alpha at ``duration`` of xjoint's own dynamics (rigid loops, tensions held), integrated
    by SciPy's DOP853 to rtol 1e-12. A spatial robot: its q and q_dot (psi first with a base),
    the base torque held too; the result is q."""
    from scipy.integrate import solve_ivp

    f = np.asarray(tensions, dtype=float)
    if isinstance(robot, SpatialRobot):
        spatial = robot
        n = spatial.n_dof

        def rhs(_t: float, y: Array) -> Array:
            return np.concatenate([y[n:], spatial.forward_dynamics(y[:n], y[n:], f, base_torque)])
    else:
        planar = robot
        n = planar.n_joints
        if base_torque != 0.0:
            raise MujocoError("base_torque: a planar robot has no base joint")

        def rhs(_t: float, y: Array) -> Array:
            return np.concatenate([y[n:], planar.forward_dynamics(y[:n], y[n:], f)])

    y0 = np.concatenate([np.asarray(alpha0, dtype=float), np.asarray(alpha_dot0, dtype=float)])
    return np.asarray(solve_ivp(rhs, (0.0, duration), y0, method="DOP853", rtol=1e-12, atol=1e-13).y[:n, -1])


def trajectory_errors(robot: Robot | SpatialRobot, alpha0: ArrayLike, alpha_dot0: ArrayLike, tensions: ArrayLike,
                      duration: float, timesteps: Sequence[float] = (2e-4, 1e-4, 5e-5), *,
                      base_torque: float = 0.0) -> list[float]:
    """The largest ``|alpha|`` difference at ``duration`` between MuJoCo (the exported model at each
    of ``timesteps``, RK4, the tensions held) and :func:`rigid_trajectory_end`. A spatial robot:
    ``|q|`` from q0 = ``alpha0``, q_dot0 = ``alpha_dot0``, the base torque held."""
    mujoco = _mujoco()
    f = np.asarray(tensions, dtype=float)
    expected = rigid_trajectory_end(robot, alpha0, alpha_dot0, f, duration, base_torque=base_torque)
    errors = []
    for dt in timesteps:
        if isinstance(robot, SpatialRobot):
            ms = MujocoSpatialRobot(robot, timestep=dt, visual=False)
            data = ms.make_data(alpha0, alpha_dot0)
            ms.set_tensions(data, f, base_torque)
            mujoco.mj_step(ms.model, data, int(round(duration / dt)))
            errors.append(float(np.abs(ms.q(data.qpos) - expected).max()))
            continue
        mj = MujocoRobot(robot, timestep=dt, visual=False)
        data = mj.make_data(alpha0, alpha_dot0)
        mj.set_tensions(data, f)
        mujoco.mj_step(mj.model, data, int(round(duration / dt)))
        errors.append(float(np.abs(mj.alpha(data.qpos) - expected).max()))
    return errors


__all__ = ["Check", "cross_validation", "rigid_trajectory_end", "trajectory_errors"]
