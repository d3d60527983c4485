"""MuJoCo as the plant of xjoint's controllers: :class:`Plant` (the exported model stepped
with the tensions held), :func:`simulate` (a closed loop in Python) and its log
:class:`MujocoRun`."""

from __future__ import annotations

import math
from dataclasses import dataclass
from typing import Any

import numpy as np
from numpy.typing import ArrayLike, NDArray

from ..robot import Robot
from .export import MujocoError
from .model import Array, MujocoRobot, _mujoco


class Plant:
    """MuJoCo as the plant of a closed loop: the robot's MJCF model (:func:`~xjoint.mujoco.to_mjcf`, same
    keywords, ``wall`` included) stepped at its ``timestep`` with the cable tensions held
    (zero-order hold) between two :meth:`step` calls.

    >>> import xjoint
    >>> plant = Plant(xjoint.Robot.preset("2j2c"))
    >>> plant.reset([0.2, 0.1])
    >>> plant.step([0.0, 0.0], 0.01)
    >>> round(plant.time, 6), plant.alpha.shape
    (0.01, (2,))
    """

    def __init__(self, robot: Robot, **options: Any):
        self.mj = MujocoRobot(robot, **options)
        self.robot = robot
        self.model = self.mj.model
        self.data = self.mj.make_data()
        mujoco = _mujoco()
        self._ee_geom = int(mujoco.mj_name2id(self.model, mujoco.mjtObj.mjOBJ_GEOM, "ee_contact"))

    @property
    def timestep(self) -> float:
        return float(self.model.opt.timestep)

    @property
    def time(self) -> float:
        return float(self.data.time)

    def reset(self, alpha: ArrayLike, alpha_dot: ArrayLike | None = None) -> None:
        """Back to time 0 at (alpha, alpha_dot) (default at rest), no tension."""
        _mujoco().mj_resetData(self.model, self.data)
        n = self.robot.n_joints
        self.mj.set_state(self.data, alpha, np.zeros(n) if alpha_dot is None else alpha_dot)

    def step(self, tensions: ArrayLike, duration: float) -> None:
        """Holds ``tensions`` [N] for ``duration`` [s] (a whole number of MuJoCo steps)."""
        if not (math.isfinite(duration) and duration >= 0):
            raise MujocoError(f"duration: must be a finite time >= 0 [s], got {duration}")
        steps = int(round(duration / self.timestep))
        if abs(steps * self.timestep - duration) > 1e-9 * max(duration, 1.0):
            raise MujocoError(f"duration: {duration} s is not a whole number of MuJoCo steps of {self.timestep} s")
        self.mj.set_tensions(self.data, tensions)
        if steps:
            _mujoco().mj_step(self.model, self.data, steps)
        if not np.all(np.isfinite(self.data.qpos)):
            raise MujocoError(f"plant: MuJoCo's state is not finite at t = {self.time:.4f} s (diverged)")

    @property
    def alpha(self) -> Array:
        return self.mj.alpha(self.data.qpos)

    @property
    def alpha_dot(self) -> Array:
        return self.mj.alpha_dot(self.data.qvel)

    @property
    def ee(self) -> Array:
        return self.mj.end_effector(self.data)

    def contact_force(self) -> Array:
        """[f_x, f_y] of the contacts on the end effector (the wall's push), world frame [N]."""
        mujoco = _mujoco()
        total = np.zeros(3)
        out = np.zeros(6)
        for i in range(self.data.ncon):
            con = self.data.contact[i]
            geoms = (int(con.geom[0]), int(con.geom[1])) if hasattr(con, "geom") else (int(con.geom1), int(con.geom2))
            if self._ee_geom not in geoms:
                continue
            mujoco.mj_contactForce(self.model, self.data, i, out)
            frame = np.asarray(con.frame).reshape(3, 3)
            force = frame.T @ out[:3]  # the force of geom 1 on geom 2, world frame
            total += force if geoms[1] == self._ee_geom else -force
        return total[:2]


@dataclass(frozen=True)
class MujocoRun:
    """The log of :func:`simulate`, one row per control period (as :class:`xjoint.SimResult`)."""

    t: Array
    alpha: Array
    alpha_dot: Array
    ee: Array
    tensions: Array
    """The controller's tensions [N] (MuJoCo clamps the motors to [0, f_max])."""
    f_ext: Array
    """Contact force on the end effector [N]."""
    in_contact: NDArray[np.bool_]
    q_d: Array | None = None
    """The reference of the controlled coordinates at each period (or of the joints)."""
    diagnostics: list[Any] | None = None
    """The controller's :class:`xjoint.control.Diagnostics` of each period."""

    def to_sim_result(self, robot: Robot, f_max: float | None = None) -> Any:
        """The log as an :class:`xjoint.SimResult` (what the scenario runner, the CSV writer and the
        figures take): ideal sensors (measured = true), rigid cables (cable tensions = commands
        clamped to [0, f_max], the motor angles of seed 003 Eq. 20, no elongation)."""
        from ..sim import SimResult

        if self.q_d is None or self.diagnostics is None:
            raise MujocoError("to_sim_result: a run of xjoint.mujoco.simulate carries its reference and diagnostics")
        n = len(self.t)
        upper = np.inf if f_max is None else float(f_max)
        cable = np.clip(self.tensions, 0.0, upper)
        diag = self.diagnostics
        return SimResult(
            t=self.t, alpha=self.alpha, alpha_dot=self.alpha_dot, alpha_measured=self.alpha, alpha_dot_measured=self.alpha_dot,
            ee=self.ee, q_d=self.q_d, tensions=self.tensions, cable_tensions=cable,
            theta=np.array([robot.motor_angles(a) for a in self.alpha]).reshape(n, robot.n_cables),
            elongation=np.zeros((n, robot.n_cables)), f_ext=self.f_ext, f_measured=self.f_ext,
            saturated=np.array([bool(np.any(d.saturated)) for d in diag], dtype=bool),
            clamped=np.any(cable != self.tensions, axis=1), in_contact=self.in_contact,
            lam=np.array([d.lam for d in diag], dtype=float),
            min_cable=np.array([-1 if d.min_cable is None else d.min_cable for d in diag], dtype=np.int64),
            w=_padded([d.w for d in diag], n), gamma=_padded([d.gamma for d in diag], n),
            stopped=None,
        )


def _padded(rows: list[Any], n: int) -> Array:
    """Rows of varying width (w has fewer entries while a force is controlled) in one table,
    NaN where a row has no value, as the core's log."""
    width = max((len(np.atleast_1d(r)) for r in rows), default=0)
    out = np.full((n, width), np.nan)
    for k, r in enumerate(rows):
        v = np.atleast_1d(np.asarray(r, dtype=float))
        out[k, : len(v)] = v
    return out


def simulate(robot: Robot, controller: Any, reference: Any, *, duration: float, alpha0: ArrayLike | None = None,
             control_period: float = 1e-3, plant: Plant | None = None, **options: Any) -> MujocoRun:
    """Runs an xjoint controller against MuJoCo: at every control period the controller's
    :meth:`step` reads the true joint angles and rates and the contact force on the end effector
    (ideal sensors), and its tensions are held over the period while MuJoCo steps.

    ``plant``: a :class:`Plant` (else one is made from ``options``, the keywords of
    :func:`~xjoint.mujoco.to_mjcf`). ``reference``: an :class:`xjoint.trajectory.Trajectory`. xjoint's own
    :func:`xjoint.simulate` runs its loop in the core, which takes no Python plant: this loop
    is the Python equivalent for MuJoCo (no encoder quantisation, filters or noise)."""
    if not (isinstance(duration, (int, float)) and math.isfinite(duration) and duration > 0):
        raise MujocoError(f"duration: must be a positive time [s], got {duration!r}")
    if not (isinstance(control_period, (int, float)) and math.isfinite(control_period) and 0 < control_period <= duration):
        raise MujocoError(f"control_period: must be in (0, duration], got {control_period!r}")
    if not callable(reference):
        raise MujocoError(f"reference: expected a trajectory (called at t for q, q_dot, q_ddot), got {type(reference).__name__}")
    plant = Plant(robot, **options) if plant is None else plant
    if plant.robot != robot:
        raise MujocoError("plant: made for another robot")
    n = robot.n_joints
    plant.reset(np.zeros(n) if alpha0 is None else alpha0)
    rows = int(round(duration / control_period))  # t = 0, T, ..., as xjoint.simulate logs
    log_t, log_a, log_v = np.zeros(rows), np.zeros((rows, n)), np.zeros((rows, n))
    log_ee, log_f, log_fe = np.zeros((rows, 3)), np.zeros((rows, robot.n_cables)), np.zeros((rows, 2))
    contact = np.zeros(rows, dtype=bool)
    log_qd: list[Array] = []
    diagnostics: list[Any] = []
    for k in range(rows):
        t = k * control_period
        alpha, alpha_dot = plant.alpha, plant.alpha_dot
        f_ext = plant.contact_force()
        ref = reference(t)
        tensions = controller.step(alpha, alpha_dot, ref, f_ext=f_ext, dt=control_period)
        log_t[k], log_a[k], log_v[k], log_ee[k], log_f[k], log_fe[k] = t, alpha, alpha_dot, plant.ee, tensions, f_ext
        contact[k] = bool(np.any(f_ext != 0.0))
        log_qd.append(np.atleast_1d(np.asarray(ref[0], dtype=float)))
        diagnostics.append(getattr(controller, "last", None))
        plant.step(tensions, control_period)
    return MujocoRun(log_t, log_a, log_v, log_ee, log_f, log_fe, contact, np.array(log_qd).reshape(rows, -1), diagnostics)


__all__ = ["Plant", "MujocoRun", "simulate"]
