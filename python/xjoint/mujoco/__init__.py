"""MuJoCo interoperability: any xjoint robot (planar or spatial) as an MJCF model, the state conversion
between the joint angles alpha and MuJoCo's qpos / qvel, and MuJoCo as a plant for
xjoint's controllers. Every name is importable from ``xjoint.mujoco``; the modules:

- :mod:`xjoint.mujoco.export`: :func:`to_mjcf`, the robot as MJCF (how the X-joints, springs,
  cables and pulleys map to MuJoCo's bodies, tendons and motors is in its notes);
- :mod:`xjoint.mujoco.model`: :class:`MujocoRobot` (the exported model loaded, the exact
  alpha <-> qpos / qvel conversion, MuJoCo's model projected on the loop constraints),
  :class:`MujocoSpatialRobot` (the same for a spatial robot, its state q = (psi, alpha)) and
  :func:`forward_dynamics`;
- :mod:`xjoint.mujoco.plant`: :class:`Plant` and :func:`simulate` (MuJoCo as the plant of a
  closed loop, stepped from Python), :class:`MujocoRun`;
- :mod:`xjoint.mujoco.rendering`: :func:`render` (pictures by MuJoCo's offscreen renderer);
- :mod:`xjoint.mujoco.validation`: :func:`cross_validation` (xjoint against MuJoCo's own
  evaluation), :func:`trajectory_errors` and :func:`rigid_trajectory_end`.

MuJoCo itself is imported when a model is first loaded (offscreen EGL rendering unless
``MUJOCO_GL`` says otherwise); :func:`to_mjcf` needs only xjoint.

>>> import xjoint
>>> from xjoint.mujoco import to_mjcf
>>> xml = to_mjcf(xjoint.Robot.preset("2j2c"))
>>> xml.count('<connect '), xml.count('<motor ')
(2, 2)
"""

from .export import INTEGRATORS, PULLEY_MODES, MujocoError, to_mjcf
from .model import MujocoRobot, MujocoSpatialRobot, forward_dynamics
from .plant import MujocoRun, Plant, simulate
from .rendering import render
from .validation import Check, cross_validation, rigid_trajectory_end, trajectory_errors

__all__ = ["to_mjcf", "MujocoRobot", "MujocoSpatialRobot", "MujocoError", "forward_dynamics", "Plant", "MujocoRun",
           "simulate", "Check", "cross_validation", "rigid_trajectory_end", "trajectory_errors", "render", "INTEGRATORS",
           "PULLEY_MODES"]
