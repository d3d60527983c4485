"""An xjoint robot and its MuJoCo model (:class:`MujocoRobot`): the exact conversion between
the joint angles alpha and MuJoCo's qpos / qvel, MuJoCo's model projected on the loop
constraints, its forward dynamics with rigid loops (:func:`forward_dynamics`) and its tendon
Jacobians.

With phi the angle of the left bar (``robot.joint_geometry``), the hinges of joint i are
q_left = phi(alpha) - phi(0) and q_top = q_right = alpha - q_left, so alpha = q_left + q_top
exactly, and qvel = G alpha_dot with G from phi' (:meth:`MujocoRobot.qpos`,
:meth:`MujocoRobot.qvel`, :meth:`MujocoRobot.alpha`).
"""

from __future__ import annotations

import math
import os
from typing import Any

import numpy as np
from numpy.typing import ArrayLike, NDArray

from ..robot import Robot
from .export import MujocoError, _params, to_mjcf

Array = NDArray[np.float64]

# MuJoCo picks its OpenGL platform when it is first imported: offscreen EGL (Debian's Mesa gives a
# software one, no display needed) for :func:`xjoint.mujoco.render`, unless the user chose one
os.environ.setdefault("MUJOCO_GL", "egl")


def _mujoco() -> Any:
    try:
        import mujoco
    except ImportError:  # pragma: no cover - mujoco is a test dependency
        raise MujocoError("mujoco: the MuJoCo Python package is not installed (pip install mujoco)") from None
    return mujoco


class MujocoRobot:
    """An xjoint robot and its MuJoCo model, with the exact state conversion.

    ``MujocoRobot(robot, **options)`` exports the robot with :func:`~xjoint.mujoco.to_mjcf` (same keywords)
    and loads it; ``model`` is the ``mujoco.MjModel``, ``xml`` the MJCF text.

    >>> import numpy as np, xjoint
    >>> mj = MujocoRobot(xjoint.Robot.preset("2j2c"))
    >>> a = np.array([0.3, -0.2])
    >>> bool(np.allclose(mj.alpha(mj.qpos(a)), a, atol=1e-15))
    True
    """

    def __init__(self, robot: Robot, **options: Any):
        mujoco = _mujoco()
        self.robot = robot
        self.options = dict(options)
        self.xml = to_mjcf(robot, **options)
        self.model = mujoco.MjModel.from_xml_string(self.xml)
        m = self.model
        n = robot.n_joints

        def jid(name: str) -> int:
            return int(mujoco.mj_name2id(m, mujoco.mjtObj.mjOBJ_JOINT, name))

        self._qadr = np.array([[m.jnt_qposadr[jid(f"j{i}_{s}")] for s in ("left", "top", "right")] for i in range(1, n + 1)])
        self._vadr = np.array([[m.jnt_dofadr[jid(f"j{i}_{s}")] for s in ("left", "top", "right")] for i in range(1, n + 1)])
        self._phi0 = np.array([g["phi"][0] for g in robot.joint_geometry(np.zeros(n))])
        motors = [jid(f"motor{j}") for j in range(robot.n_cables)]
        self._motor_q = np.array([m.jnt_qposadr[k] for k in motors if k >= 0], dtype=int)
        self._motor_v = np.array([m.jnt_dofadr[k] for k in motors if k >= 0], dtype=int)
        self._lengths_at_zero = robot.cable_lengths(np.zeros(n))
        self._base_angle = _params(robot).base_angle

        def tid(name: str) -> int:
            return int(mujoco.mj_name2id(m, mujoco.mjtObj.mjOBJ_TENDON, name))

        def aid(name: str) -> int:
            return int(mujoco.mj_name2id(m, mujoco.mjtObj.mjOBJ_ACTUATOR, name))

        self.cable_tendons = [tid(f"cable{j}") for j in range(robot.n_cables)]
        self.pulley_tendons = [tid(f"cable{j}_pulleys") for j in range(robot.n_cables)]
        # per actuator, the cable it belongs to (the tension is its control)
        self._actuator_cable = np.full(m.nu, -1, dtype=int)
        for j in range(robot.n_cables):
            for name in (f"cable{j}", f"cable{j}_pulleys"):
                a = aid(name)
                if a >= 0:
                    self._actuator_cable[a] = j
        self.ee_site = int(mujoco.mj_name2id(m, mujoco.mjtObj.mjOBJ_SITE, "ee"))
        data = mujoco.MjData(m)
        mujoco.mj_forward(m, data)
        self._length_offset = self._raw_lengths(data) - robot.cable_lengths(np.zeros(n))

    # ---- state conversion ------------------------------------------------
    def _alpha_checked(self, alpha: ArrayLike, name: str = "alpha") -> Array:
        a = np.asarray(alpha, dtype=float)
        if a.shape != (self.robot.n_joints,):
            raise MujocoError(f"{name}: expected {self.robot.n_joints} values, got shape {a.shape}")
        if not np.all(np.isfinite(a)):
            raise MujocoError(f"{name}: must be finite")
        return a

    def _phi(self, alpha: Array) -> Array:
        """phi, phi', phi'' per joint, shape (n, 3), from xjoint's joint geometry."""
        return np.array([g["phi"] for g in self.robot.joint_geometry(alpha)])

    def qpos(self, alpha: ArrayLike) -> Array:
        """MuJoCo's qpos at joint angles alpha: q_left = phi - phi(0), q_top = q_right = alpha - q_left."""
        a = self._alpha_checked(alpha)
        q_left = self._phi(a)[:, 0] - self._phi0
        q = np.zeros(self.model.nq)
        q[self._qadr[:, 0]] = q_left
        q[self._qadr[:, 1]] = a - q_left
        q[self._qadr[:, 2]] = a - q_left
        if self._motor_q.size:  # the motors (r > 0 with motor inertia): x = -(l - l(0))
            q[self._motor_q] = -(self.robot.cable_lengths(a) - self._lengths_at_zero)
        return q

    def tangent(self, alpha: ArrayLike) -> Array:
        """G = d qvel / d alpha_dot, shape (nv, n): qvel = G alpha_dot on the loop constraints."""
        a = self._alpha_checked(alpha)
        d1 = self._phi(a)[:, 1]
        g = np.zeros((self.model.nv, self.robot.n_joints))
        idx = np.arange(self.robot.n_joints)
        g[self._vadr[:, 0], idx] = d1
        g[self._vadr[:, 1], idx] = 1.0 - d1
        g[self._vadr[:, 2], idx] = 1.0 - d1
        if self._motor_v.size:  # x_dot = Z^T alpha_dot
            g[self._motor_v, :] = self.robot.cable_matrix(a).T
        return g

    def qvel(self, alpha: ArrayLike, alpha_dot: ArrayLike) -> Array:
        """MuJoCo's qvel at (alpha, alpha_dot)."""
        return self.tangent(alpha) @ self._alpha_checked(alpha_dot, "alpha_dot")

    def qacc_bias(self, alpha: ArrayLike, alpha_dot: ArrayLike) -> Array:
        """G_dot alpha_dot: qacc = G alpha_ddot + G_dot alpha_dot on the loop constraints."""
        a = self._alpha_checked(alpha)
        v = self._alpha_checked(alpha_dot, "alpha_dot")
        d2 = self._phi(a)[:, 2] * v * v
        out = np.zeros(self.model.nv)
        out[self._vadr[:, 0]] = d2
        out[self._vadr[:, 1]] = -d2
        out[self._vadr[:, 2]] = -d2
        if self._motor_v.size:  # x_ddot = Z^T alpha_ddot + Z_dot^T alpha_dot
            out[self._motor_v] = self.robot.evaluate(a, v).z_dot_t_alpha_dot
        return out

    def alpha(self, qpos: ArrayLike) -> Array:
        """Joint angles from qpos: the angle of each top bar on its base bar, q_left + q_top."""
        q = np.asarray(qpos, dtype=float)
        return np.asarray(q[self._qadr[:, 0]] + q[self._qadr[:, 1]])

    def alpha_dot(self, qvel: ArrayLike) -> Array:
        v = np.asarray(qvel, dtype=float)
        return np.asarray(v[self._vadr[:, 0]] + v[self._vadr[:, 1]])

    # ---- data ------------------------------------------------------------
    def make_data(self, alpha: ArrayLike | None = None, alpha_dot: ArrayLike | None = None) -> Any:
        """A new ``mujoco.MjData`` at (alpha, alpha_dot) (default straight, at rest), forwarded."""
        mujoco = _mujoco()
        data = mujoco.MjData(self.model)
        n = self.robot.n_joints
        self.set_state(data, np.zeros(n) if alpha is None else alpha, np.zeros(n) if alpha_dot is None else alpha_dot)
        return data

    def set_state(self, data: Any, alpha: ArrayLike, alpha_dot: ArrayLike) -> None:
        """Writes qpos, qvel of (alpha, alpha_dot) into ``data`` and runs ``mj_forward``."""
        data.qpos[:] = self.qpos(alpha)
        data.qvel[:] = self.qvel(alpha, alpha_dot)
        _mujoco().mj_forward(self.model, data)

    def set_tensions(self, data: Any, tensions: ArrayLike) -> None:
        """The cable tensions [N] as the controls of the cables' motors."""
        f = np.asarray(tensions, dtype=float)
        if f.shape != (self.robot.n_cables,):
            raise MujocoError(f"tensions: expected {self.robot.n_cables} values, got shape {f.shape}")
        data.ctrl[:] = f[self._actuator_cable]

    def _raw_lengths(self, data: Any) -> Array:
        out = np.array([data.ten_length[t] for t in self.cable_tendons])
        for j, t in enumerate(self.pulley_tendons):
            if t >= 0:
                out[j] += data.ten_length[t]
        return out

    def cable_lengths(self, data: Any) -> Array:
        """Variable part of each cable length as xjoint counts it (spatial plus pulley tendon,
        less the constant segments), after ``mj_forward`` (or a step)."""
        return self._raw_lengths(data) - self._length_offset

    def cable_jacobian(self, data: Any) -> Array:
        """d l / d qvel of every cable (rows: cables), from MuJoCo's tendon Jacobians."""
        ten_j = _tendon_jacobian(self.model, data)
        out = np.array([ten_j[t] for t in self.cable_tendons])
        for j, t in enumerate(self.pulley_tendons):
            if t >= 0:
                out[j] += ten_j[t]
        return out

    def end_effector(self, data: Any) -> Array:
        """[x, y, gamma] of the end-effector site; gamma, the angle of its frame, not wrapped to
        (-pi, pi] (the base angle plus the turns of the top bars, as xjoint counts it)."""
        pos = np.asarray(data.site_xpos[self.ee_site])
        mat = np.asarray(data.site_xmat[self.ee_site]).reshape(3, 3)
        turns = self._base_angle + float(np.sum(self.alpha(data.qpos)))
        frame = math.atan2(mat[1, 0], mat[0, 0])
        return np.array([pos[0], pos[1], frame + 2.0 * math.pi * round((turns - frame) / (2.0 * math.pi))])

    def state(self, data: Any) -> tuple[Array, Array]:
        """(alpha, alpha_dot) of ``data``."""
        return self.alpha(data.qpos), self.alpha_dot(data.qvel)

    # ---- the model's own dynamics on the constraint manifold ---------------
    def reduced(self, data: Any, alpha: ArrayLike, alpha_dot: ArrayLike) -> tuple[Array, Array]:
        """(M_alpha, tau) of MuJoCo's model at the state of ``data`` (set by :meth:`set_state`
        at alpha, alpha_dot), projected on the loop constraints: M_alpha = G^T M G and
        tau = G^T (qfrc_actuator + qfrc_passive + qfrc_applied - qfrc_bias - M G_dot alpha_dot),
        so that M_alpha alpha_ddot = tau is MuJoCo's model with rigid loops."""
        mujoco = _mujoco()
        nv = self.model.nv
        full = np.zeros((nv, nv))
        if hasattr(data, "qM"):  # MuJoCo 3: mj_fullM(m, dst, qM)
            mujoco.mj_fullM(self.model, full, data.qM)
        else:
            mujoco.mj_fullM(self.model, data, full)
        g = self.tangent(alpha)
        force = np.asarray(data.qfrc_actuator) + np.asarray(data.qfrc_passive) + np.asarray(data.qfrc_applied) \
            - np.asarray(data.qfrc_bias)
        tau = g.T @ (force - full @ self.qacc_bias(alpha, alpha_dot))
        return g.T @ full @ g, tau


def _tendon_jacobian(model: Any, data: Any) -> Array:
    """The tendon Jacobians as a dense (ntendon, nv) array (MuJoCo keeps them sparse, rows by model.ten_J_*)."""
    values = np.asarray(data.ten_J)
    if values.size == model.ntendon * model.nv and not hasattr(model, "ten_J_colind"):
        return values.reshape(model.ntendon, model.nv)
    out = np.zeros((model.ntendon, model.nv))
    for t in range(model.ntendon):
        adr, nnz = int(model.ten_J_rowadr[t]), int(model.ten_J_rownnz[t])
        out[t, model.ten_J_colind[adr:adr + nnz]] = values[adr:adr + nnz]
    return out


def forward_dynamics(mj: MujocoRobot, alpha: ArrayLike, alpha_dot: ArrayLike, tensions: ArrayLike,
                     f_ext: ArrayLike | None = None) -> Array:
    """alpha_ddot of MuJoCo's model with rigid loops (:meth:`MujocoRobot.reduced`), the
    tensions on the cables' motors and ``f_ext`` = [f_x, f_y(, m_z)] on the end-effector site."""
    mujoco = _mujoco()
    data = mujoco.MjData(mj.model)
    mj.set_tensions(data, tensions)
    if f_ext is not None:
        fe = np.asarray(f_ext, dtype=float)
        if fe.shape not in ((2,), (3,)):
            raise MujocoError(f"f_ext: expected [f_x, f_y] or [f_x, f_y, m_z], got shape {fe.shape}")
        data.qpos[:] = mj.qpos(alpha)
        mujoco.mj_kinematics(mj.model, data)
        mujoco.mj_comPos(mj.model, data)
        body = int(mj.model.site_bodyid[mj.ee_site])
        torque = np.array([0.0, 0.0, fe[2] if fe.shape == (3,) else 0.0])
        qfrc = np.zeros(mj.model.nv)
        mujoco.mj_applyFT(mj.model, data, np.array([fe[0], fe[1], 0.0]), torque, data.site_xpos[mj.ee_site], body, qfrc)
        data.qfrc_applied[:] = qfrc
    mj.set_state(data, alpha, alpha_dot)
    m_a, tau = mj.reduced(data, alpha, alpha_dot)
    return np.asarray(np.linalg.solve(m_a, tau))


__all__ = ["MujocoRobot", "forward_dynamics"]
