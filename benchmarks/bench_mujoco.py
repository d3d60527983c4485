"""xjoint's plant against MuJoCo on the same robots, in the same run: speed and accuracy.

Every planar preset, made frictionless (f_v = 0, no dry friction), is released at rest from its
rest pose offset by 0.3 sin(1.3 i + 0.5) rad on joint i, with zero tensions (a passive swing under
gravity and the springs)
and integrated for ``--duration`` seconds (10 s) at the same time step ``--dt`` (0.2 ms):

- xjoint: the core's rigid plant through the C ABI (``libxjoint_c.so``, ``xj_plant_step(h, k)``:
  k steps per call, no Python per step), RK4 and semi-implicit Euler;
- MuJoCo: ``mj_step(model, data, nstep=k)`` on the :func:`xjoint.mujoco.to_mjcf` export (the
  export's settings: the loop equalities as stiff as MuJoCo allows, Newton solver to 1e-12), with
  MuJoCo's RK4, Euler and implicitfast.

Both are stepped in chunks of 0.1 s; only the stepping calls are timed, the samples between the
chunks are not, and in CPU time of the calling thread (``time.thread_time``: the time another
process takes the core is not counted, so a loaded machine slows both engines alike, through
its caches only). The engines alternate chunk by chunk. Accuracy, over the run, each engine's state read back as joint angles:

- ``loop``: the largest violation of the closed chains [m]: MuJoCo's equality residuals
  (``efc_pos`` of its connect constraints); xjoint integrates the joint angles themselves
  (minimal coordinates), so its loops close exactly (0 by construction);
- ``energy``: the largest |E(t) - E(0)| over the run divided by the largest kinetic energy,
  E = T + V of the core's model (``Robot.kinetic_energy + potential_energy``) at the engine's
  joint angles and velocities (MuJoCo's, read back exactly from qpos, qvel); for MuJoCo also with
  its own energy (``data.energy``, its flag enabled by the export);
- ``tendon``: the largest difference [m] between MuJoCo's tendon lengths and the core's cable
  lengths at the same joint angles (MuJoCo's model of the cables against xjoint's);
- ``vs ref``: the largest joint-angle difference [rad] from a reference run (xjoint RK4 at dt / 4).

Run: .venv/bin/python benchmarks/bench_mujoco.py [--presets 4j3c-force,...] [--duration 10]
[--dt 2e-4] [--lib target/release/libxjoint_c.so] [--markdown]  (make bench-mujoco builds the C
library and runs it).
"""

from __future__ import annotations

import argparse
import ctypes as C
import math
import os
import platform
import sys
import time
from dataclasses import dataclass, field

import numpy as np

import xjoint
from xjoint.mujoco import MujocoRobot

HERE = os.path.dirname(os.path.abspath(__file__))
ROOT = os.path.dirname(HERE)
PLANAR = ["2j2c", "3j3c-degenerate", "3j3c-prototype", "3x-fully-actuated", "4j3c-force", "6j4c-degenerate", "6j4c"]
P = C.POINTER(C.c_double)
S = C.c_size_t
CHUNK = 0.1  # [s] stepped per call, between two samples
AMPLITUDE = 0.3  # [rad] of the start's offset from the rest pose


class PlantOptions(C.Structure):
    _fields_ = [("cables", C.c_int32), ("integrator", C.c_int32), ("motor_friction", C.c_int32), ("f_max", C.c_double),
                ("joint_stops", C.c_void_p), ("n_joint_stops", S)]


def load_library(path: str) -> C.CDLL:
    lib = C.CDLL(path)
    lib.xj_robot_from_toml.argtypes = [C.c_char_p, C.POINTER(C.c_void_p)]
    lib.xj_robot_free.argtypes = [C.c_void_p]
    lib.xj_plant_options_default.argtypes = [C.POINTER(PlantOptions)]
    lib.xj_plant_new.argtypes = [C.c_void_p, C.POINTER(PlantOptions), C.POINTER(C.c_void_p)]
    lib.xj_plant_free.argtypes = [C.c_void_p]
    lib.xj_plant_set_rest.argtypes = [C.c_void_p, P, S]
    lib.xj_plant_step.argtypes = [C.c_void_p, C.c_double, S]
    lib.xj_plant_observe.argtypes = [C.c_void_p, P, S, P, S, P, S, P, S]
    lib.xj_last_error.argtypes = [C.c_char_p, S]
    return lib


def check(lib: C.CDLL, status: int, what: str) -> None:
    if status != 0:
        buf = C.create_string_buffer(512)
        lib.xj_last_error(buf, 512)
        raise RuntimeError(f"{what}: status {status}: {buf.value.decode()}")


def ptr(a: np.ndarray) -> C._Pointer[C.c_double]:
    return a.ctypes.data_as(P)


@dataclass
class Run:
    """One engine on one robot: its stepping time and its samples."""

    engine: str
    chunks: list[float] = field(default_factory=list)  # [s] per chunk of steps
    steps: int = 0
    alpha: list[np.ndarray] = field(default_factory=list)
    alpha_dot: list[np.ndarray] = field(default_factory=list)
    loop: float = 0.0
    tendon: float = 0.0
    own_energy: list[float] = field(default_factory=list)


class XjointEngine:
    """The core's plant through the C ABI, at rest at alpha0 with zero tensions."""

    def __init__(self, lib: C.CDLL, robot: xjoint.Robot, integrator: int, alpha0: np.ndarray, dt: float):
        self.lib, self.n, self.dt = lib, robot.n_joints, dt
        self.robot_handle, self.plant = C.c_void_p(), C.c_void_p()
        check(lib, lib.xj_robot_from_toml(robot.to_toml().encode(), C.byref(self.robot_handle)), "xj_robot_from_toml")
        opts = PlantOptions()
        check(lib, lib.xj_plant_options_default(C.byref(opts)), "xj_plant_options_default")
        opts.integrator = integrator
        check(lib, lib.xj_plant_new(self.robot_handle, C.byref(opts), C.byref(self.plant)), "xj_plant_new")
        a0 = np.ascontiguousarray(alpha0, dtype=float)
        check(lib, lib.xj_plant_set_rest(self.plant, ptr(a0), self.n), "xj_plant_set_rest")
        self.a, self.v, self.ee, self.f = np.zeros(self.n), np.zeros(self.n), np.zeros(3), np.zeros(2)

    def step(self, k: int) -> None:
        check(self.lib, self.lib.xj_plant_step(self.plant, self.dt, k), "xj_plant_step")

    def sample(self, run: Run) -> None:
        check(self.lib, self.lib.xj_plant_observe(self.plant, ptr(self.a), self.n, ptr(self.v), self.n, ptr(self.ee), 3,
                                                  ptr(self.f), 2), "xj_plant_observe")
        run.alpha.append(self.a.copy())
        run.alpha_dot.append(self.v.copy())

    def close(self) -> None:
        self.lib.xj_plant_free(self.plant)
        self.lib.xj_robot_free(self.robot_handle)


class MujocoEngine:
    """MuJoCo's mj_step on the to_mjcf export, at rest at alpha0 with zero controls."""

    def __init__(self, robot: xjoint.Robot, integrator: str, alpha0: np.ndarray, dt: float):
        import mujoco
        self.mujoco = mujoco
        self.mj = MujocoRobot(robot, timestep=dt, integrator=integrator, visual=False)
        self.model = self.mj.model
        self.data = self.mj.make_data(alpha0)
        self.robot = robot

    def step(self, k: int) -> None:
        self.mujoco.mj_step(self.model, self.data, nstep=k)

    def sample(self, run: Run) -> None:
        d, mj = self.data, self.mj
        self.mujoco.mj_forward(self.model, d)  # efc and tendon lengths at this state
        a, v = mj.state(d)
        run.alpha.append(a)
        run.alpha_dot.append(v)
        eq = np.asarray(d.efc_type[: d.nefc]) == self.mujoco.mjtConstraint.mjCNSTR_EQUALITY
        if eq.any():
            run.loop = max(run.loop, float(np.max(np.abs(np.asarray(d.efc_pos[: d.nefc])[eq]))))
        if np.all(np.abs(a) < math.pi):
            run.tendon = max(run.tendon, float(np.max(np.abs(mj.cable_lengths(d) - self.robot.cable_lengths(a)))))
        run.own_energy.append(float(d.energy[0] + d.energy[1]))

    def close(self) -> None:
        pass


def energy_drift(robot: xjoint.Robot, run: Run) -> float:
    e = np.array([robot.kinetic_energy(a, v) + robot.potential_energy(a) for a, v in zip(run.alpha, run.alpha_dot)])
    t = np.array([robot.kinetic_energy(a, v) for a, v in zip(run.alpha, run.alpha_dot)])
    return float(np.max(np.abs(e - e[0])) / max(float(np.max(t)), 1e-300))


def own_drift(robot: xjoint.Robot, run: Run) -> float:
    if not run.own_energy:
        return 0.0
    e = np.array(run.own_energy)
    t = np.array([robot.kinetic_energy(a, v) for a, v in zip(run.alpha, run.alpha_dot)])
    return float(np.max(np.abs(e - e[0])) / max(float(np.max(t)), 1e-300))


def reference(lib: C.CDLL, robot: xjoint.Robot, alpha0: np.ndarray, dt: float, chunks: int, k: int) -> Run:
    """xjoint RK4 at dt / 4, sampled at the same instants."""
    run, eng = Run("reference"), XjointEngine(lib, robot, 0, alpha0, dt / 4)
    eng.sample(run)
    for _ in range(chunks):
        eng.step(4 * k)
        eng.sample(run)
    eng.close()
    return run


def bench_robot(lib: C.CDLL, name: str, duration: float, dt: float) -> tuple[xjoint.Robot, list[Run]]:
    robot = xjoint.Robot.preset(name).replace(f_v=0.0, f_s=None)
    n = robot.n_joints
    # a swing about the rest pose (the stable equilibrium of the springs and gravity)
    alpha0 = robot.rest_pose() + np.array([AMPLITUDE * math.sin(1.3 * i + 0.5) for i in range(n)])
    k = round(CHUNK / dt)
    chunks = round(duration / CHUNK)
    engines: list[tuple[Run, XjointEngine | MujocoEngine]] = [
        (Run("xjoint RK4"), XjointEngine(lib, robot, 0, alpha0, dt)),
        (Run("xjoint semi-implicit Euler"), XjointEngine(lib, robot, 1, alpha0, dt)),
        (Run("MuJoCo RK4"), MujocoEngine(robot, "RK4", alpha0, dt)),
        (Run("MuJoCo Euler"), MujocoEngine(robot, "Euler", alpha0, dt)),
        (Run("MuJoCo implicitfast"), MujocoEngine(robot, "implicitfast", alpha0, dt)),
    ]
    failed: set[str] = set()
    for run, eng in engines:
        eng.sample(run)
    for _ in range(chunks):  # the engines alternate chunk by chunk
        for run, eng in engines:
            if run.engine in failed:
                continue
            t0 = time.thread_time()
            try:
                eng.step(k)
            except Exception as e:  # a diverging run: reported, the others go on
                print(f"  {name} {run.engine}: stopped: {e}", file=sys.stderr)
                failed.add(run.engine)
                continue
            run.chunks.append(time.thread_time() - t0)
            run.steps += k
            eng.sample(run)
    for _, eng in engines:
        eng.close()
    ref = reference(lib, robot, alpha0, dt, chunks, k)
    runs = []
    for run, _ in engines:
        if run.engine in failed:
            run.steps = 0
        m = min(len(run.alpha), len(ref.alpha))
        run.vs_ref = float(np.max(np.abs(np.array(run.alpha[:m]) - np.array(ref.alpha[:m]))))  # type: ignore[attr-defined]
        runs.append(run)
    return robot, runs


def main() -> None:
    ap = argparse.ArgumentParser(description=__doc__.split("\n")[0])
    ap.add_argument("--presets", default=",".join(PLANAR))
    ap.add_argument("--duration", type=float, default=10.0)
    ap.add_argument("--dt", type=float, default=2e-4)
    ap.add_argument("--lib", default=os.path.join(ROOT, "target", "release", "libxjoint_c.so"))
    ap.add_argument("--markdown", action="store_true", help="print the README's table")
    args = ap.parse_args()
    import mujoco
    lib = load_library(args.lib)
    load = os.getloadavg()[0] if hasattr(os, "getloadavg") else float("nan")
    print(f"# {platform.processor() or platform.machine()}, {os.cpu_count()} cores, load {load:.2f}; "
          f"MuJoCo {mujoco.__version__}, xjoint {xjoint.__version__}; dt = {args.dt:g} s, {args.duration:g} s passive")
    rows = []
    for name in args.presets.split(","):
        robot, runs = bench_robot(lib, name, args.duration, args.dt)
        for run in runs:
            rate = run.steps / sum(run.chunks) if run.chunks else float("nan")
            drift = energy_drift(robot, run) if run.steps else float("nan")
            own = own_drift(robot, run) if run.engine.startswith("MuJoCo") and run.steps else float("nan")
            rows.append((name, run.engine, rate, 1e6 / rate if rate == rate else float("nan"), run.loop, drift, own,
                         run.tendon, run.vs_ref))  # type: ignore[attr-defined]
            print(f"{name:18s} {run.engine:27s} {rate:10.0f} steps/s {1e6 / rate:8.2f} us/step  loop {run.loop:8.1e} m  "
                  f"energy {drift:8.1e} (own {own:8.1e})  tendon {run.tendon:8.1e} m  vs ref {run.vs_ref:8.1e} rad",  # type: ignore[attr-defined]
                  flush=True)
    if args.markdown:
        print()
        print("| preset | engine | steps/s | us/step | loop violation [m] | energy drift / max T | tendon vs core [m] | "
              "vs reference [rad] |")
        print("| --- | --- | --- | --- | --- | --- | --- | --- |")
        for name, engine, rate, us, loop, drift, own, tendon, vs in rows:
            own_s = f" (own: {own:.1e})" if own == own else ""
            print(f"| {name} | {engine} | {rate:,.0f} | {us:.2f} | {loop:.1e} | {drift:.1e}{own_s} | {tendon:.1e} | {vs:.1e} |")


if __name__ == "__main__":
    main()
