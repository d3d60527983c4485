"""Benchmark of the stability analysis through the Python API (make bench).

One linearisation plus eigenvalues (differenced controller, closed form, the state-space model
with B, C, D) on the degenerate 3J3C and 6J4C under PCTC, and the full-size maps: a 201 x 201
PCTC map of the degenerate 3J3C and a 181 x 181 PCTC map of the 3J3C prototype with its
equilibria. Figures only, no assertion on time.
"""

from __future__ import annotations

import time
import timeit

import numpy as np

import xjoint


def main() -> None:
    for name, outputs, reduced in (("3j3c-degenerate", "xy", [0.5, -0.8]), ("6j4c-degenerate", "xyg", [0.3, -0.2, 0.4])):
        robot = xjoint.Robot.preset(name)
        eq = robot.equilibrium({f"reduced{k}": v for k, v in enumerate(reduced)}, f_min=10.0)
        ctrl = xjoint.Pctc(robot, outputs=outputs, omega=10.0)
        cases = {
            "linearize (differenced) + poles": lambda r=robot, c=ctrl, e=eq: xjoint.linearize(r, c, e, eps=1e-6).max_real,
            "linearize (closed form) + poles": lambda r=robot, c=ctrl, e=eq: xjoint.linearize(r, c, e, closed_form=True).max_real,
        }
        for label, fn in cases.items():
            number = 200
            best = min(timeit.repeat(fn, number=number, repeat=5)) / number
            print(f"{name:>16}: {label:<34} {best * 1e6:8.1f} us")
    for name, points in (("3j3c-degenerate", 201), ("3j3c-prototype", 181)):
        robot = xjoint.Robot.preset(name)
        axis = np.linspace(-90.0, 90.0, points)
        t0 = time.perf_counter()
        m = xjoint.stability_map(robot, xjoint.Pctc(robot, outputs="xy", omega=10.0), axes=np.radians([axis, axis]))
        print(f"{name:>16}: {points}x{points} PCTC map with equilibria {time.perf_counter() - t0:8.3f} s "
              f"({100 * m.unstable_share:.2f} % unstable)")


if __name__ == "__main__":
    main()
