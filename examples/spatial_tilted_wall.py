"""Push against a tilted wall with the admittance controller: the 4J3C robot of seed 000 on its
revolute base (``4j3c-spatial``) presses a plane whose normal is turned 25 degrees out of the
chain's plane, with a 3D force sensor at the end effector.

The wall goes through (-0.22, 0.34, 0.04) m, 4 cm out of the chain's plane at psi = 0 (the
planar wall of seed 000 Figs. 11-12, moved and turned about the vertical), 1e5 N/m and
200 N s/m. The robot starts held 3 cm in front of it; the
admittance (M_d = 2, D_d = 20, K_d = 100 per coordinate of the wall's frame, seed 000 §V-C1's)
moves its desired point 3 cm behind the wall along the normal in 1 s, so the robot presses with
K_d * 0.03 = 3 N (2.997 N with the wall's compliance in series), the base turning to follow the
tilted plane (psi about 0.18 rad at the end). Then: the steady normal force, the tensions, and the poles of the loop's
linearisation at the held pose.

Run it: ``.venv/bin/python examples/spatial_tilted_wall.py``.
"""

from __future__ import annotations

import numpy as np

import xjoint
from xjoint.trajectory import Trajectory


def run(tilt_deg: float = 25.0, delta: float = 0.03, k_d: float = 100.0) -> dict[str, float]:
    """The push, and its figures: the steady normal force and the set force [N], the tension
    range [N], the base angle at the end [rad], the largest real part of the poles [1/s]."""
    robot = xjoint.SpatialRobot.preset("4j3c-spatial")
    tilt = np.radians(tilt_deg)
    wall = xjoint.SpatialWall([-0.22, 0.34, 0.04], [np.cos(tilt), 0.0, np.sin(tilt)], stiffness=1e5, damping=200.0)
    start = wall.point + 0.03 * wall.normal
    held = robot.equilibrium({"x": start[0], "y": start[1], "z": start[2]}, f_min=10.0, f_max=92.3)
    ctrl = xjoint.SpatialAdmittance(robot, wall, omega=12.0, m_d=2.0, d_d=20.0, k_d=k_d, f_min=10.0, f_max=92.3)
    s0 = ctrl.coordinates(held.q)
    trajectory = Trajectory(s0).then([0.0, 0.0, -delta], 1.0, "quintic").pause(3.0)
    result = xjoint.simulate_spatial(robot, ctrl, trajectory, q0=held.q, wall=wall)
    steady = result.t > result.t[-1] - 0.5
    normal_force = result.force[steady] @ wall.normal
    state = np.r_[result.q[-1], result.q_dot[-1], ctrl.state]
    model = xjoint.linearize_spatial_contact(robot, ctrl, wall, [0.0, 0.0, -delta], state)
    return {
        "force": float(normal_force.mean()),
        "set_force": k_d * delta / (1.0 + k_d / wall.stiffness),
        "tension_min": float(result.tensions.min()),
        "tension_max": float(result.tensions.max()),
        "psi": float(result.q[-1, 0]),
        "max_real_part": model.max_real_part,
    }


def main() -> None:
    figures = run()
    error = abs(figures["force"] - figures["set_force"]) / figures["set_force"]
    print(f"steady normal force {figures['force']:.4f} N (set {figures['set_force']:.4f} N, error {100 * error:.3f} %)")
    print(f"tensions in [{figures['tension_min']:.2f}, {figures['tension_max']:.2f}] N; base angle {figures['psi']:.4f} rad")
    print(f"linearisation at the held pose: largest real part {figures['max_real_part']:.3f} 1/s")


if __name__ == "__main__":
    main()
