"""Benchmark of the Python API through the bindings (make bench).

Prints the mean time per call of one full evaluation (M, d, Z, J,
J_dot alpha_dot), of the end-effector pose and of forward dynamics, on the
4J3C preset and on a generated 26-joint, 4-cable chain. Figures only: no
assertion on time (speed goals live in benchmarks, not in tests).
"""

from __future__ import annotations

import itertools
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


def bench_statics() -> None:
    robot = xjoint.Robot.preset("6j4c")
    target = {"x": -0.26, "y": 0.36, "g": np.pi / 4}
    eq = robot.equilibrium(target, f_min=10.0)
    p = robot.projection(eq.alpha)
    gamma = np.array([0.5, -0.2, 0.1])
    cases = {
        "distribute_tensions (closed form)": lambda: xjoint.distribute_tensions(p.PZ, gamma, lower=10.0),
        "equilibrium, warm start (f_min 11 N)": lambda: robot.equilibrium(target, f_min=11.0, start=eq),
        "equilibrium, cold": lambda: robot.equilibrium(target, f_min=10.0),
    }
    for name, fn in cases.items():
        number = 200
        best = min(timeit.repeat(fn, number=number, repeat=3)) / number
        print(f"{'6j4c':>12} {name:<40} {best * 1e6:9.2f} us/call")


def bench_control() -> None:
    robot = xjoint.Robot.preset("4j3c-force")
    alpha = np.array([0.1, 0.2, 0.3, -0.2])
    alpha_dot = np.array([0.1, -0.1, 0.2, 0.0])
    q = robot.end_effector(alpha)[:2] + [0.005, 0.0]
    f_ext = [2.0, 0.1]
    controllers = {
        "TaskCtc": xjoint.TaskCtc(robot),
        "Pctc": xjoint.Pctc(robot),
        "Phfmc": xjoint.Phfmc(robot, f_desired=3.0),
        "Admittance": xjoint.Admittance(robot),
        "ContactSupervisor": xjoint.ContactSupervisor(robot, f_desired=3.0),
    }
    # two alternating measurements: a repeated one would reuse the controller's model evaluation
    alphas = itertools.cycle([alpha, alpha + [1e-4, 0.0, 0.0, 0.0]])
    for name, ctrl in controllers.items():
        fn = lambda c=ctrl: c.step(next(alphas), alpha_dot, q, f_ext=f_ext)  # noqa: E731
        best = min(timeit.repeat(fn, number=2000, repeat=5)) / 2000
        print(f"{'4j3c-force':>12} {name + '.step':<40} {best * 1e6:9.2f} us/call")
    chain = xjoint.Robot.chain(26, 4)
    a = 0.05 * np.sin(0.7 * np.arange(26))
    ctrl = xjoint.Pctc(chain, outputs="xyg")
    ref = chain.end_effector(a) - [0.0, 0.01, 0.0]
    chain_alphas = itertools.cycle([a, a + 1e-4])
    best = min(timeit.repeat(lambda: ctrl.step(next(chain_alphas), np.zeros(26), ref), number=500, repeat=5)) / 500
    print(f"{'chain-26j4c':>12} {'Pctc.step':<40} {best * 1e6:9.2f} us/call")


def bench_simulation() -> None:
    import time

    from xjoint import trajectory

    robot = xjoint.Robot.preset("4j3c-force")
    eq = robot.equilibrium({"x": -0.20, "y": 0.25}, f_min=10.0)
    wall = xjoint.Wall(position=-0.22, normal_sign=1.0, stiffness=1e5, damping=200.0)
    path = trajectory.cycloidal([-0.20, 0.25], [-0.23, 0.25], 1.0)
    for _ in range(4):
        path = path.then([-0.23, 0.12], 3.0).pause(1.0).then([-0.23, 0.30], 3.0)
    for integrator, label in (("rk4", "RK4"), ("semi-implicit-euler", "Euler")):
        t0 = time.perf_counter()
        run = xjoint.simulate(robot, xjoint.ContactSupervisor(robot, f_desired=3.0, omega=12.0), path, duration=30.0,
                              alpha0=eq.alpha, wall=wall, control_period=1e-3, substeps=10, integrator=integrator)
        wall_time = time.perf_counter() - t0
        print(f"{'4j3c-force':>12} {f'PHFMC wall, 30 s (1 kHz / 10 kHz {label})':<40} {wall_time:9.3f} s "
              f"= {30.0 / wall_time:.0f}x real time (stopped: {run.stopped})")


def main() -> None:
    bench("4j3c-force", xjoint.Robot.preset("4j3c-force"))
    bench("chain-26j4c", xjoint.Robot.chain(26, 4))
    bench_statics()
    bench_control()
    bench_simulation()


if __name__ == "__main__":
    main()
