"""An xjoint robot and its MuJoCo model (:class:`MujocoRobot`): the exact conversion between
the joint angles alpha and MuJoCo's qpos / qvel, MuJoCo's model projected on the loop
constraints, its forward dynamics with rigid loops (:func:`forward_dynamics`) and its tendon
Jacobians.

With phi the angle of the left bar (``robot.joint_geometry``), the hinges of joint i are
q_left = phi(alpha) - phi(0) and q_top = q_right = alpha - q_left, so alpha = q_left + q_top
exactly, and qvel = G alpha_dot with G from phi' (:meth:`MujocoRobot.qpos`,
:meth:`MujocoRobot.qvel`, :meth:`MujocoRobot.alpha`). A spatial robot's
(:class:`MujocoSpatialRobot`) hinges are the same in each joint's plane, and psi is the base
hinge's angle: q = (psi, alpha) <-> qpos / qvel.
"""

from __future__ import annotations

import math
import os
from typing import Any

import numpy as np
from numpy.typing import ArrayLike, NDArray

from ..robot import Robot
from ..spatial import SpatialRobot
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

    def __init__(self, robot: Robot | SpatialRobot, **options: Any):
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
            g[self._motor_v, :] = self._cable_matrix(a).T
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
            out[self._motor_v] = self._z_dot_t(a, v)
        return out

    def _cable_matrix(self, alpha: Array) -> Array:
        """Z(alpha), shape (n, n_cables)."""
        return np.asarray(self.robot.cable_matrix(alpha))

    def _z_dot_t(self, alpha: Array, alpha_dot: Array) -> Array:
        """Z_dot^T alpha_dot, shape (n_cables,)."""
        robot = self.robot
        assert isinstance(robot, Robot)  # (MujocoSpatialRobot has its own)
        return np.asarray(robot.evaluate(alpha, alpha_dot).z_dot_t_alpha_dot)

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


class MujocoSpatialRobot(MujocoRobot):
    """A spatial xjoint robot (:class:`xjoint.SpatialRobot`) and its MuJoCo model: the state is
    q = (psi, alpha_1 .. alpha_n) with a base joint, q = alpha without one (``robot.n_dof``
    values), psi MuJoCo's ``base`` hinge. Every joint's hinges are the planar ones in its plane,
    so the conversion of alpha is :class:`MujocoRobot`'s; psi is the base hinge's qpos and qvel.

    ``MujocoSpatialRobot(robot, **options)`` exports the robot with :func:`~xjoint.mujoco.to_mjcf`
    (same keywords) and loads it. :meth:`qpos`, :meth:`qvel`, :meth:`tangent`,
    :meth:`qacc_bias`, :meth:`make_data`, :meth:`set_state` and :meth:`reduced` take q and
    q_dot; :meth:`alpha` and :meth:`alpha_dot` still give the joint angles and :meth:`q`,
    :meth:`q_dot` the whole state.

    >>> import numpy as np, xjoint
    >>> mj = MujocoSpatialRobot(xjoint.SpatialRobot.preset("neck-6j4c-spatial"))
    >>> q = np.r_[0.5, np.full(6, 0.2)]
    >>> bool(np.allclose(mj.q(mj.qpos(q)), q, atol=1e-15)), mj.tangent(q).shape == (mj.model.nv, 7)
    (True, True)
    """

    def __init__(self, robot: SpatialRobot, **options: Any):
        super().__init__(robot, **options)
        mujoco = _mujoco()
        m = self.model
        self.has_base = bool(robot.has_base)
        self.n_dof = robot.n_joints + (1 if self.has_base else 0)
        base = int(mujoco.mj_name2id(m, mujoco.mjtObj.mjOBJ_JOINT, "base"))
        if self.has_base != (base >= 0):
            raise MujocoError("robot: the exported model's base joint does not match robot.has_base")
        self._base_q = int(m.jnt_qposadr[base]) if base >= 0 else -1
        self._base_v = int(m.jnt_dofadr[base]) if base >= 0 else -1
        actuator = int(mujoco.mj_name2id(m, mujoco.mjtObj.mjOBJ_ACTUATOR, "base"))
        self._base_actuator = actuator
        self.link_sites = [int(mujoco.mj_name2id(m, mujoco.mjtObj.mjOBJ_SITE, f"link{k}"))
                           for k in range(robot.n_joints + 1)]

    # ---- state conversion ------------------------------------------------
    def _q_checked(self, q: ArrayLike, name: str = "q") -> Array:
        a = np.asarray(q, dtype=float)
        if a.shape != (self.n_dof,):
            raise MujocoError(f"{name}: expected {self.n_dof} values (psi, alpha...) , got shape {a.shape}"
                              if self.has_base else f"{name}: expected {self.n_dof} values, got shape {a.shape}")
        if not np.all(np.isfinite(a)):
            raise MujocoError(f"{name}: must be finite")
        return a

    def _alphas(self, q: Array) -> Array:
        return q[1:] if self.has_base else q

    def _with_psi(self, alpha: Array) -> Array:
        return np.concatenate([[0.0], alpha]) if self.has_base else alpha

    def _cable_matrix(self, alpha: Array) -> Array:
        z = np.asarray(self.robot.evaluate(self._with_psi(alpha), np.zeros(self.n_dof)).z)
        return z[1:] if self.has_base else z

    def _z_dot_t(self, alpha: Array, alpha_dot: Array) -> Array:
        """Z_dot^T alpha_dot: the core's when its evaluation gives it, else a central difference
        of Z^T alpha_dot along alpha_dot (Z depends on alpha alone; truncation and rounding
        about 1e-11 relative at a step of 1e-5 rad)."""
        ev = self.robot.evaluate(self._with_psi(alpha), self._with_psi(alpha_dot))
        for name in ("z_dot_t_q_dot", "z_dot_t_alpha_dot"):
            if hasattr(ev, name):
                return np.asarray(getattr(ev, name))
        speed = float(np.abs(alpha_dot).max())
        if speed == 0.0:
            return np.zeros(self.robot.n_cables)
        h = 1e-5 / speed
        up, down = self._cable_matrix(alpha + h * alpha_dot), self._cable_matrix(alpha - h * alpha_dot)
        return np.asarray((up - down).T @ alpha_dot / (2.0 * h))

    def qpos(self, q: ArrayLike) -> Array:
        """MuJoCo's qpos at q: psi on the base hinge, every joint's hinges as :meth:`MujocoRobot.qpos`."""
        v = self._q_checked(q)
        out = super().qpos(self._alphas(v))
        if self.has_base:
            out[self._base_q] = v[0]
        return out

    def tangent(self, q: ArrayLike) -> Array:
        """G = d qvel / d q_dot, shape (nv, n_dof): qvel = G q_dot on the loop constraints."""
        v = self._q_checked(q)
        g = super().tangent(self._alphas(v))
        if not self.has_base:
            return g
        out = np.zeros((self.model.nv, self.n_dof))
        out[:, 1:] = g
        out[self._base_v, 0] = 1.0
        return out

    def qvel(self, q: ArrayLike, q_dot: ArrayLike) -> Array:
        """MuJoCo's qvel at (q, q_dot)."""
        return self.tangent(q) @ self._q_checked(q_dot, "q_dot")

    def qacc_bias(self, q: ArrayLike, q_dot: ArrayLike) -> Array:
        """G_dot q_dot: qacc = G q_ddot + G_dot q_dot on the loop constraints (psi enters linearly)."""
        v, w = self._q_checked(q), self._q_checked(q_dot, "q_dot")
        return super().qacc_bias(self._alphas(v), self._alphas(w))

    def q(self, qpos: ArrayLike) -> Array:
        """The state q from qpos: (psi, alpha) with a base, alpha without."""
        a = self.alpha(qpos)
        return np.concatenate([[float(np.asarray(qpos)[self._base_q])], a]) if self.has_base else a

    def q_dot(self, qvel: ArrayLike) -> Array:
        """q_dot from qvel."""
        a = self.alpha_dot(qvel)
        return np.concatenate([[float(np.asarray(qvel)[self._base_v])], a]) if self.has_base else a

    # ---- data ------------------------------------------------------------
    def make_data(self, q: ArrayLike | None = None, q_dot: ArrayLike | None = None) -> Any:
        """A new ``mujoco.MjData`` at (q, q_dot) (default straight, at rest), forwarded."""
        data = _mujoco().MjData(self.model)
        zero = np.zeros(self.n_dof)
        self.set_state(data, zero if q is None else q, zero if q_dot is None else q_dot)
        return data

    def set_state(self, data: Any, q: ArrayLike, q_dot: ArrayLike) -> None:
        """Writes qpos, qvel of (q, q_dot) into ``data`` and runs ``mj_forward``."""
        data.qpos[:] = self.qpos(q)
        data.qvel[:] = self.qvel(q, q_dot)
        _mujoco().mj_forward(self.model, data)

    def set_tensions(self, data: Any, tensions: ArrayLike, base_torque: float = 0.0) -> None:
        """The cable tensions [N] as the controls of the cables' motors, and the base torque [N m]
        as the base motor's (MuJoCo clamps it to +-torque_max when the robot states one)."""
        super().set_tensions(data, tensions)
        if self._base_actuator >= 0:
            data.ctrl[self._base_actuator] = float(base_torque)
        elif base_torque != 0.0:
            raise MujocoError("base_torque: the robot has no base joint")

    def state(self, data: Any) -> tuple[Array, Array]:
        """(q, q_dot) of ``data``."""
        return self.q(data.qpos), self.q_dot(data.qvel)

    def link_frames(self, data: Any) -> Array:
        """The links' frames as MuJoCo places them, shape (n + 1, 4, 4) (as
        ``SpatialRobot.link_frames``: link 0 the base bar, link k the top bar of joint k)."""
        out = np.zeros((len(self.link_sites), 4, 4))
        for k, site in enumerate(self.link_sites):
            out[k, :3, :3] = np.asarray(data.site_xmat[site]).reshape(3, 3)
            out[k, :3, 3] = data.site_xpos[site]
            out[k, 3, 3] = 1.0
        return out

    def end_effector(self, data: Any) -> tuple[Array, Array]:  # type: ignore[override]
        """(position (3,), rotation (3, 3)) of the end effector: its point and the last link's frame."""
        return (np.array(data.site_xpos[self.ee_site]), np.asarray(data.site_xmat[self.ee_site]).reshape(3, 3).copy())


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
                     f_ext: ArrayLike | None = None, *, base_torque: float = 0.0) -> Array:
    """alpha_ddot of MuJoCo's model with rigid loops (:meth:`MujocoRobot.reduced`), the
    tensions on the cables' motors and ``f_ext`` = [f_x, f_y(, m_z)] on the end-effector site.
    With a :class:`MujocoSpatialRobot`, ``alpha`` and ``alpha_dot`` are its q and q_dot (psi
    first with a base), the result q_ddot, ``base_torque`` [N m] the base motor's control and
    ``f_ext`` = [f_x, f_y, f_z(, m_x, m_y, m_z)] in the world frame."""
    mujoco = _mujoco()
    data = mujoco.MjData(mj.model)
    spatial = isinstance(mj, MujocoSpatialRobot)
    if isinstance(mj, MujocoSpatialRobot):
        mj.set_tensions(data, tensions, base_torque)
    else:
        if base_torque != 0.0:
            raise MujocoError("base_torque: a planar robot has no base joint")
        mj.set_tensions(data, tensions)
    if f_ext is not None:
        fe = np.asarray(f_ext, dtype=float)
        shapes = ((3,), (6,)) if spatial else ((2,), (3,))
        if fe.shape not in shapes:
            raise MujocoError("f_ext: expected [f_x, f_y, f_z] or [f_x, f_y, f_z, m_x, m_y, m_z], got shape "
                              f"{fe.shape}" if spatial else
                              f"f_ext: expected [f_x, f_y] or [f_x, f_y, m_z], got shape {fe.shape}")
        if spatial:
            force, torque = fe[:3], (fe[3:] if fe.shape == (6,) else np.zeros(3))
        else:
            force, torque = np.array([fe[0], fe[1], 0.0]), np.array([0.0, 0.0, fe[2] if fe.shape == (3,) else 0.0])
        data.qpos[:] = mj.qpos(alpha)
        mujoco.mj_kinematics(mj.model, data)
        mujoco.mj_comPos(mj.model, data)
        body = int(mj.model.site_bodyid[mj.ee_site])
        qfrc = np.zeros(mj.model.nv)
        mujoco.mj_applyFT(mj.model, data, force, torque, data.site_xpos[mj.ee_site], body, qfrc)
        data.qfrc_applied[:] = qfrc
    mj.set_state(data, alpha, alpha_dot)
    m_a, tau = mj.reduced(data, alpha, alpha_dot)
    return np.asarray(np.linalg.solve(m_a, tau))


__all__ = ["MujocoRobot", "MujocoSpatialRobot", "forward_dynamics"]
