"""Spatial motion, the step seed 000 §VII plans ("a revolute joint at the base to enable spatial
motion") and seed 000 §VI's open question (stability at high velocities): the 4J3C robot of
seed 000 on a revolute base (preset ``4j3c-spatial``, the base's values assumed). The papers
give no number to compare with; these are xjoint's own results, computed here and assembled by
:mod:`xjoint.report`.

- :func:`pick_and_place`: a pick-and-place in 3D under PCTC on (x, y, z) with the base motor;
- :func:`rotation_stability`: the closed loop holding a point in the turning frame (outputs
  psi, xl, yl) while the base turns steadily, over the base rate, with the robot's tension
  limits and with them lifted;
- :func:`task_space_maps`: the same loop's stability over a grid of the point's targets (xl, yl)
  at a few base rates.
"""

from __future__ import annotations

import math
from dataclasses import dataclass

import numpy as np

from ..spatial import OmegaMap, SpatialController, SpatialRobot, SpatialRun, TargetMap, omega_map, simulate_spatial, target_map
from ..trajectory import Trajectory

PRESET = "4j3c-spatial"


@dataclass(frozen=True)
class PickAndPlace:
    """A pick-and-place run and what it shows."""

    run: SpatialRun
    pick: np.ndarray
    """The pick point [m]."""
    mean_error: float
    """Mean end-effector tracking error over the run [m]."""
    max_error: float
    tension_range: tuple[float, float]
    """Smallest and largest tension of the run [N]."""
    limits: tuple[float, float | None]
    """The robot's tension limits [N]."""
    max_base_torque: float
    """Largest base motor torque [N m]."""
    base_limit: float | None
    turn: float
    """The base's largest angle [rad]."""


def pick_and_place(*, turn_deg: float = 60.0, lower: float = 0.03, closer: float = 0.02, omega: float = 10.0) -> PickAndPlace:
    """From the rest pose, to a point ``turn_deg`` around the axis, ``lower`` [m] lower and
    ``closer`` [m] nearer the axis, in 1.5 s (quintic), a 0.5 s stop, and back, under PCTC on
    (x, y, z) with triple poles at -``omega``; RK4 at 0.2 ms, control at 1 ms."""
    robot = SpatialRobot.preset(PRESET)
    ctrl = SpatialController(robot, outputs=("x", "y", "z"), omega=omega)
    q0 = np.r_[0.0, robot.rest_pose()]
    start = ctrl.task_values(q0, np.zeros(robot.n_dof))[0]
    radius = math.hypot(start[0], start[2]) - closer
    angle = math.atan2(-start[2], start[0]) + math.radians(turn_deg)
    pick = np.array([radius * math.cos(angle), start[1] - lower, -radius * math.sin(angle)])
    traj = Trajectory(start).pause(0.5).then(pick, 1.5, "quintic").pause(0.5).then(start, 1.5, "quintic").pause(0.5)
    run = simulate_spatial(robot, ctrl, traj, q0=q0)
    error = run.tracking_error
    p = robot.parameters()
    base = p.base
    return PickAndPlace(
        run=run, pick=pick, mean_error=float(error.mean()), max_error=float(error.max()),
        tension_range=(float(run.tensions.min()), float(run.tensions.max())), limits=(p.planar.f_min, p.planar.f_max),
        max_base_torque=float(np.abs(run.base_torque).max()), base_limit=None if base is None else base.torque_max,
        turn=float(run.q[:, 0].max()),
    )


@dataclass(frozen=True)
class RotationStability:
    """The closed loop over the base rate (see :func:`rotation_stability`)."""

    limited: OmegaMap
    """With the robot's tension limits."""
    unlimited: OmegaMap
    """With f_max lifted."""
    targets: np.ndarray
    """(psi, xl, yl): the rest pose's end effector in the turning frame."""

    @property
    def limit_reached(self) -> float | None:
        """The smallest base rate where the targets cannot be held within the tension limits."""
        bad = [w for w, r in zip(self.limited.omegas, self.limited.reasons) if r is not None]
        return float(bad[0]) if bad else None


def rotation_stability(omegas: np.ndarray | None = None) -> RotationStability:
    """PCTC on (psi, xl, yl) holding the rest pose's end-effector point while the base turns at
    each rate of ``omegas`` (default 0 to 40 rad/s by 0.5), with the preset's tension limits and
    without f_max."""
    w = np.arange(0.0, 40.0 + 1e-9, 0.5) if omegas is None else np.asarray(omegas, dtype=float)
    robot = SpatialRobot.preset(PRESET)
    outputs = ("psi", "xl", "yl")
    ctrl = SpatialController(robot, outputs=outputs)
    q0 = np.r_[0.0, robot.rest_pose()]
    y = ctrl.task_values(q0, np.zeros(robot.n_dof))[0]
    targets = np.array([0.0, y[1], y[2]])
    unlimited = SpatialController(robot, outputs=outputs, f_max=math.inf)
    return RotationStability(limited=omega_map(robot, ctrl, targets, w), unlimited=omega_map(robot, unlimited, targets, w),
                             targets=targets)


def task_space_maps(omegas: tuple[float, ...] = (0.0, 6.0), points: int = 25) -> list[TargetMap]:
    """PCTC on (psi, xl, yl): stability over a grid of (xl, yl) targets, 12 cm by 10 cm around
    the rest pose's end effector (``points`` by about 0.85 ``points``), at each base rate of
    ``omegas``, within the preset's tension limits."""
    robot = SpatialRobot.preset(PRESET)
    ctrl = SpatialController(robot, outputs=("psi", "xl", "yl"))
    y = ctrl.task_values(np.r_[0.0, robot.rest_pose()], np.zeros(robot.n_dof))[0]
    axes = {"xl": y[1] + np.linspace(-0.06, 0.06, points), "yl": y[2] + np.linspace(-0.06, 0.04, max(3, int(0.85 * points)))}
    return [target_map(robot, ctrl, [0.0, y[1], y[2]], axes, omega=w) for w in omegas]
