"""Pictures of an exported robot by MuJoCo's offscreen renderer (:func:`render`)."""

from __future__ import annotations

from collections.abc import Sequence
from typing import Any

import numpy as np
from numpy.typing import ArrayLike, NDArray

from ..robot import Robot
from ..spatial import SpatialRobot
from .export import MujocoError
from .model import MujocoRobot, MujocoSpatialRobot, _mujoco


def render(robot: Robot | SpatialRobot, poses: Sequence[ArrayLike], *, width: int = 400, height: int = 400, wall: Any = None,
           margin: float = 1.25) -> list[NDArray[np.uint8]]:
    """Pictures of the exported robot at each joint-angle vector of ``poses``, by MuJoCo's
    offscreen renderer (``MUJOCO_GL``, default EGL), viewed square-on to the plane of motion
    with every tendon drawn (springs and cables), the same framing for all; ``wall`` as in
    :func:`~xjoint.mujoco.to_mjcf`. Raises :class:`~xjoint.mujoco.MujocoError` when no offscreen OpenGL context can be made.
    A spatial robot (:class:`xjoint.SpatialRobot`): its poses are its states q (psi first with a
    base), viewed obliquely from above the plane z = 0."""
    mujoco = _mujoco()
    options: dict[str, Any] = {"visual": True}
    if wall is not None:
        options["wall"] = wall
    mj = MujocoSpatialRobot(robot, **options) if isinstance(robot, SpatialRobot) else MujocoRobot(robot, **options)
    poses = [np.asarray(p, dtype=float) for p in poses]
    if not poses:
        raise MujocoError("poses: give at least one pose")
    cam = mujoco.MjvCamera()
    cam.type = mujoco.mjtCamera.mjCAMERA_FREE
    if isinstance(robot, SpatialRobot):  # framed on every site (the bar tips, the guides, the end effector) at every pose
        sites = [mj.make_data(pose).site_xpos for pose in poses]
        points = np.array([pt for xpos in sites for pt in xpos])
        cam.lookat[:] = points.mean(axis=0)
        cam.distance = margin * 2.0 * max(float(np.ptp(points, axis=0).max()), 0.05)
        cam.azimuth, cam.elevation = 100.0, -60.0  # (MuJoCo's free camera has z up: mostly down the z axis, y up)
    else:
        points = np.array([pt for pose in poses for joint in robot.joint_points(pose) for pt in joint]
                          + [robot.end_effector(pose)[:2] for pose in poses])
        cam.lookat[:] = [points[:, 0].mean(), points[:, 1].mean(), 0.0]
        cam.distance = margin * 2.0 * max(float(np.ptp(points[:, 0])), float(np.ptp(points[:, 1])), 0.05)
        cam.azimuth, cam.elevation = 90.0, -90.0  # looking down the z axis: x to the right, y up
    scene = mujoco.MjvOption()
    scene.flags[mujoco.mjtVisFlag.mjVIS_TENDON] = 1
    try:
        renderer = mujoco.Renderer(mj.model, int(height), int(width))
    except Exception as e:
        raise MujocoError(f"render: no offscreen OpenGL context ({type(e).__name__}: {e}); set MUJOCO_GL to egl or "
                          "osmesa with Mesa installed") from None
    images = []
    try:
        for pose in poses:
            data = mj.make_data(pose)
            mujoco.mj_forward(mj.model, data)
            renderer.update_scene(data, camera=cam, scene_option=scene)
            images.append(np.asarray(renderer.render()).copy())
    finally:
        renderer.close()
    return images


__all__ = ["render"]
