"""Benchmark of the time-optimal path parameterisation (make bench): xjoint.time_optimal (TOPP-RA
in the Rust core) against toppra 0.6.10 on three paths of the 3-X robot (seed 003) with 1,000
grid points, tensions in [2, 60] N. toppra is fed by xjoint's public inverse dynamics and cable
matrix (the 12 facets of the tension zonotope built in NumPy, once per grid point)
and uses its Seidel solver with collocation, the core's discretisation. Each timed call goes from
the path to the parameterisation (for the joint paths, from the waypoints: the spline included;
xjoint's also distributes the tensions at every point). The two alternate in one run; the
figures are medians. Figures only, no assertion on time.

    .venv/bin/python benchmarks/bench_topp.py [--rounds 15]
"""

from __future__ import annotations

import argparse
import itertools
import statistics
import time

import numpy as np
import toppra

import xjoint
from xjoint.plan import JointPath

ROBOT = xjoint.Robot.preset("3x-fully-actuated")
T_MIN, T_MAX, N_GRID = 2.0, 60.0, 1000
LOWER, UPPER = np.full(ROBOT.n_cables, T_MIN), np.full(ROBOT.n_cables, T_MAX)


PAIRS = np.array(list(itertools.combinations(range(ROBOT.n_cables), 2))).T


def facets(q: np.ndarray) -> tuple[np.ndarray, np.ndarray]:
    """Z [T_MIN, T_MAX]^m as F tau <= g: for 3 joints the normal of each pair of Z's columns is
    their cross product; both signs, offsets from the support function."""
    z = ROBOT.cable_matrix(q)
    a, b = z[:, PAIRS[0]], z[:, PAIRS[1]]
    nu = np.array([a[1] * b[2] - a[2] * b[1], a[2] * b[0] - a[0] * b[2], a[0] * b[1] - a[1] * b[0]]).T
    nu /= np.sqrt((nu * nu).sum(axis=1))[:, None]
    f = np.vstack([nu, -nu])
    g = f @ (z @ (0.5 * (LOWER + UPPER))) + np.abs(f @ (z * (0.5 * (UPPER - LOWER)))).sum(axis=1)
    return f, g


class Facets:
    """toppra asks for F(q) at every grid point, then g(q): both from one evaluation per point."""

    def __init__(self) -> None:
        self.cache: dict[bytes, tuple[np.ndarray, np.ndarray]] = {}

    def __call__(self, q: np.ndarray) -> tuple[np.ndarray, np.ndarray]:
        key = q.tobytes()
        if key not in self.cache:
            self.cache[key] = facets(q)
        return self.cache[key]


class GivenPath(toppra.interpolator.AbstractGeometricPath):
    """A path known at the grid points only (q, q', q'' given)."""

    def __init__(self, path: JointPath):
        self.p = path

    def __call__(self, s, order=0):
        return [self.p.q, self.p.q_s, self.p.q_ss][order][np.searchsorted(self.p.s, s)]

    @property
    def dof(self):
        return ROBOT.n_joints

    @property
    def path_interval(self):
        return np.array([self.p.s[0], self.p.s[-1]])


def solve_toppra(path, grid: np.ndarray) -> float:
    cached = Facets()
    constraint = toppra.constraint.SecondOrderConstraint(
        ROBOT.inverse_dynamics, lambda q: cached(q)[0], lambda q: cached(q)[1], dof=ROBOT.n_joints,
        discretization_scheme=toppra.constraint.DiscretizationType.Collocation)
    algorithm = toppra.algorithm.TOPPRA([constraint], path, gridpoints=grid, solver_wrapper="seidel")
    _, sd, _ = algorithm.compute_parameterization(0, 0)
    return float(np.sum(2.0 * np.diff(grid) / (sd[:-1] + sd[1:])))


def task_line() -> JointPath:
    """The end effector on a straight line, converted to joint space by Newton's method."""
    qa, qb = np.array([0.15, -0.1, 0.2]), np.array([-0.2, 0.2, -0.1])
    xa, xb = ROBOT.end_effector(qa), ROBOT.end_effector(qb)
    s = np.linspace(0.0, 1.0, N_GRID)
    q, q_s, q_ss = (np.zeros((N_GRID, 3)) for _ in range(3))
    guess = qa.copy()
    for i, si in enumerate(s):
        for _ in range(20):
            err = xa + si * (xb - xa) - ROBOT.end_effector(guess)
            if np.abs(err).max() < 1e-13:
                break
            guess = guess + np.linalg.solve(ROBOT.jacobian(guess, "xyg"), err)
        j = ROBOT.jacobian(guess, "xyg")
        q[i], q_s[i] = guess, np.linalg.solve(j, xb - xa)
        q_ss[i] = np.linalg.solve(j, -ROBOT.jacobian_dot_times(guess, q_s[i], "xyg"))
    return JointPath.given(s, q, q_s, q_ss)


def main() -> None:
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("--rounds", type=int, default=15)
    args = parser.parse_args()
    grid = np.linspace(0.0, 1.0, N_GRID)
    line = task_line()
    joint_paths = {
        "joint line": np.array([[0.2, -0.1, 0.15], [-0.25, 0.2, -0.2]]),
        "curved joint path": np.array([[0.0, 0.0, 0.0], [0.3, -0.2, 0.1], [0.1, 0.25, -0.2], [-0.2, 0.1, 0.2]]),
    }
    cases = {}
    for name, w in joint_paths.items():
        knots = np.linspace(0.0, 1.0, len(w))
        cases[name] = (
            lambda w=w: xjoint.time_optimal(ROBOT, w, t_min=T_MIN, t_max=T_MAX, grid=N_GRID).duration,
            lambda w=w, k=knots: solve_toppra(toppra.SplineInterpolator(k, w, bc_type="natural"), grid),
        )
    cases["task-space line"] = (
        lambda: xjoint.time_optimal(ROBOT, line, t_min=T_MIN, t_max=T_MAX).duration,
        lambda: solve_toppra(GivenPath(line), line.s),
    )
    print(f"3x-fully-actuated, {N_GRID} grid points, tensions in [{T_MIN}, {T_MAX}] N, {args.rounds} rounds, medians")
    print(f"{'path':<18} {'xjoint [ms]':>12} {'toppra [ms]':>12} {'speed-up':>9} "
          f"{'T xjoint [s]':>13} {'T toppra [s]':>13} {'rel. diff':>9}")
    for name, (ours, theirs) in cases.items():
        times: dict[str, list[float]] = {"xjoint": [], "toppra": []}
        durations = {}
        for _ in range(args.rounds):
            for label, fn in (("xjoint", ours), ("toppra", theirs)):
                t0 = time.perf_counter()
                durations[label] = fn()
                times[label].append(time.perf_counter() - t0)
        a, b = statistics.median(times["xjoint"]), statistics.median(times["toppra"])
        rel = (durations["xjoint"] - durations["toppra"]) / durations["toppra"]
        print(f"{name:<18} {a * 1e3:12.3f} {b * 1e3:12.2f} {b / a:8.1f}x {durations['xjoint']:13.6f} "
              f"{durations['toppra']:13.6f} {rel:+9.1e}")


if __name__ == "__main__":
    main()
