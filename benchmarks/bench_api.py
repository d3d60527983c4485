"""Benchmark of the Python API through the bindings (make bench).

Prints the mean time per call of one full evaluation (M, d, Z, J,
J_dot alpha_dot), of the end-effector pose and of forward dynamics, on the
4J3C preset and on a generated 26-joint, 4-cable chain. Figures only: no
assertion on time (speed goals live in benchmarks, not in tests).
"""

from __future__ import annotations

import timeit

import numpy as np

import xjoint


def bench(label: str, robot: xjoint.Robot) -> None:
    n = robot.n_joints
    alpha = 0.3 * np.sin(0.9 * np.arange(n))
    alpha_dot = 0.5 * np.cos(0.4 * np.arange(n))
    tensions = np.full(robot.n_cables, 20.0)
    cases = {
        "evaluate (M, d, Z, J, Jdot*alpha_dot)": lambda: robot.evaluate(alpha, alpha_dot),
        "end_effector": lambda: robot.end_effector(alpha),
        "forward_dynamics": lambda: robot.forward_dynamics(alpha, alpha_dot, tensions),
    }
    for name, fn in cases.items():
        number = 2000
        best = min(timeit.repeat(fn, number=number, repeat=5)) / number
        print(f"{label:>12} {name:<40} {best * 1e6:9.2f} us/call")


def main() -> None:
    bench("4j3c-force", xjoint.Robot.preset("4j3c-force"))
    bench("chain-26j4c", xjoint.Robot.chain(26, 4))


if __name__ == "__main__":
    main()
