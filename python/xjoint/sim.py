"""Time-domain simulation of the closed loop: rigid-cable plant (RK4 at a fine
step), the controller at its own period with zero-order hold, a reference
trajectory, an optional wall and a user's force.

>>> import numpy as np, xjoint
>>> from xjoint import trajectory
>>> robot = xjoint.Robot.preset("2j2c")
>>> x_end = robot.end_effector(np.radians([30.0, 30.0]))[0]
>>> run = xjoint.simulate(robot, xjoint.Pctc(robot, outputs="x"), trajectory.cycloidal([0.0], [x_end], 2.0),
...                       duration=2.5)
>>> run.stopped is None, bool(abs(run.ee[-1, 0] - x_end) < 1e-4)
(True, True)
"""

from __future__ import annotations

from dataclasses import dataclass
from typing import Any

import numpy as np
from numpy.typing import ArrayLike, NDArray

from . import _native
from .robot import Robot
from .trajectory import Trajectory

Array = NDArray[np.float64]


@dataclass(frozen=True)
class Wall:
    """A vertical wall x = position; ``normal_sign`` = +1 when the robot is on its + side (wall on the left)."""

    position: float
    normal_sign: float = 1.0
    stiffness: float = 1e5
    damping: float = 100.0
    friction: float = 0.0


@dataclass(frozen=True)
class SimResult:
    """Time series, one row per control period."""

    t: Array
    alpha: Array
    alpha_dot: Array
    ee: Array
    """End-effector pose [x, y, gamma]."""
    q_d: Array
    tensions: Array
    f_ext: Array
    """Force on the end effector (wall and user) [N]."""
    saturated: NDArray[np.bool_]
    in_contact: NDArray[np.bool_]
    stopped: tuple[float, str] | None
    """(time, reason) when the run stopped early (divergence), else None."""

    def to_csv(self, path: str) -> None:
        """Writes the log as CSV (one row per control period)."""
        n, nc = self.alpha.shape[1], self.tensions.shape[1]
        cols = [self.t[:, None], self.alpha, self.alpha_dot, self.ee, self.q_d, self.tensions, self.f_ext,
                self.saturated[:, None].astype(float), self.in_contact[:, None].astype(float)]
        names = (["t"] + [f"alpha{i}" for i in range(n)] + [f"alpha_dot{i}" for i in range(n)] + ["x", "y", "gamma"]
                 + [f"q_d{i}" for i in range(self.q_d.shape[1])] + [f"f{j}" for j in range(nc)]
                 + ["f_ext_x", "f_ext_y", "saturated", "in_contact"])
        np.savetxt(path, np.hstack(cols), delimiter=",", header=",".join(names), comments="", fmt="%.9g")


def simulate(robot: Robot, controller: Any, reference: Trajectory, *, duration: float, alpha0: ArrayLike | None = None,
             control_period: float = 1e-3, substeps: int = 10, force_reference: ArrayLike | None = None,
             wall: Wall | None = None, user_force: ArrayLike | None = None) -> SimResult:
    """Runs ``controller`` on ``robot`` following ``reference`` (controlled coordinates,
    or joint angles for :class:`xjoint.JointCtc`) from ``alpha0`` at rest (default straight).
    ``force_reference``: desired forces of a PHFMC / supervisor."""
    a0 = np.zeros(robot.n_joints) if alpha0 is None else np.asarray(alpha0, dtype=float)
    fr = getattr(controller, "_f_desired", None) if force_reference is None else np.atleast_1d(force_reference).tolist()
    w = None if wall is None else (wall.position, wall.normal_sign, wall.stiffness, wall.damping, wall.friction)
    uf = None if user_force is None else tuple(float(v) for v in user_force)
    raw = _native.simulate(robot._native, controller._native, reference._native, a0.tolist(), duration=duration,
                           control_period=control_period, substeps=substeps, force_reference=fr, wall=w,
                           user_force=uf)
    n, nc = robot.n_joints, robot.n_cables

    def arr(key: str, width: int) -> Array:
        return np.asarray(raw[key], dtype=float).reshape(-1, width)

    return SimResult(
        t=np.asarray(raw["t"]), alpha=arr("alpha", n), alpha_dot=arr("alpha_dot", n), ee=arr("ee", 3),
        q_d=arr("q_d", reference._native.dim), tensions=arr("tensions", nc), f_ext=arr("f_ext", 2),
        saturated=np.asarray(raw["saturated"], dtype=bool), in_contact=np.asarray(raw["in_contact"], dtype=bool),
        stopped=None if raw["stopped"] is None else (float(raw["stopped"][0]), str(raw["stopped"][1])),
    )


__all__ = ["Wall", "SimResult", "simulate"]
