"""The Python call overhead of two builds of xjoint side by side (e.g. before and after a
change of the bindings), measured by alternating between them in one run.

Each build runs in a worker process of its own (two builds of one package cannot share a
process): ``--old`` and ``--new`` name a directory put first on the worker's ``sys.path`` (an
unpacked wheel; "installed": the package the interpreter finds). The parent asks the workers in
turn, old, new, old, new, ..., for one sample of a case (the mean time of a call over a batch),
so that both see the same machine load, and prints the median of each side's samples.

    python benchmarks/bench_overhead.py --old /tmp/xjoint-old --new installed

Cases (robot preset "4j3c-force"): ``Robot.evaluate``, a PCTC step
(``xjoint.Pctc(robot, outputs="xy").step``), a 61 x 61 stability map of that PCTC and a 1 s
closed-loop simulation (1 kHz control, RK4 at 10 kHz). ``--rust`` adds the core's own times
from its criterion benchmarks (``cargo bench -p xjoint``) when their results are on disk.
Figures only: nothing is asserted.
"""

from __future__ import annotations

import argparse
import json
import os
import statistics
import subprocess
import sys
import time
from typing import Any

CASES = ("evaluate", "evaluate_out", "native_evaluate", "native_evaluate_out", "pctc_step", "native_step",
         "native_step_out", "stability_map_61x61", "simulate_1s")
LABELS = {
    "evaluate": "Robot.evaluate",
    "evaluate_out": "Robot.evaluate(out=ev)",
    "native_evaluate": "_native evaluate",
    "native_evaluate_out": "_native evaluate(out=ev)",
    "pctc_step": "Pctc.step",
    "native_step": "_native Controller.step",
    "native_step_out": "_native step(out=f)",
    "stability_map_61x61": "stability_map 61x61",
    "simulate_1s": "simulate 1 s",
}
# calls per sample: the fast calls in batches, the long ones one at a time
BATCH = {c: 500 for c in CASES} | {"stability_map_61x61": 1, "simulate_1s": 1}
# criterion benchmark ids (crates/xjoint/benches) of the same computations in the core
RUST = {"evaluate": "4j3c-force: update (M, d, Z, J, Jdot*alpha_dot)", "pctc_step": "4j3c-force: PCTC step"}
RUST |= {"evaluate_out": RUST["evaluate"], "native_evaluate": RUST["evaluate"], "native_evaluate_out": RUST["evaluate"],
         "native_step": RUST["pctc_step"], "native_step_out": RUST["pctc_step"]}


def _setup() -> dict[str, Any]:
    import numpy as np

    import xjoint
    from xjoint import trajectory

    robot = xjoint.Robot.preset("4j3c-force")
    alpha = np.array([0.1, 0.2, 0.3, -0.2])
    alpha_dot = np.array([0.1, -0.1, 0.2, 0.0])
    ctrl = xjoint.Pctc(robot, outputs="xy")
    q = robot.end_effector(alpha)[:2] + [0.005, 0.0]
    # two alternating poses: a repeated one would reuse the controller's model evaluation
    poses = [alpha, alpha + [1e-4, 0.0, 0.0, 0.0]]
    counter = [0]

    def step() -> Any:
        counter[0] ^= 1
        return ctrl.step(poses[counter[0]], alpha_dot, q)

    # the bindings alone: the native calls from the caller's NumPy arrays (a build whose
    # bindings take lists is given lists, converted in the call as its Python layer did)
    nat, zeros = xjoint.Pctc(robot, outputs="xy")._native, np.zeros(2)
    takes_arrays = hasattr(robot._native, "parameters")
    arg = (lambda x: x) if takes_arrays else (lambda x: x.tolist())

    def native_step(**out: Any) -> Any:
        counter[0] ^= 1
        return nat.step(arg(poses[counter[0]]), arg(alpha_dot), arg(q), arg(zeros), arg(zeros), **out)

    eq = robot.equilibrium({"x": -0.12, "y": 0.33}, f_min=10.0)
    x0 = robot.end_effector(eq.alpha)[:2]
    path = trajectory.cycloidal(x0, x0 + [0.01, -0.01], 1.0)
    axes: list[Any] = [np.linspace(-60.0, 60.0, 61)] * 2
    cases: dict[str, Any] = {
        "evaluate": lambda: robot.evaluate(alpha, alpha_dot),
        "pctc_step": step,
        "native_evaluate": lambda: robot._native.evaluate(arg(alpha), arg(alpha_dot)),
        "native_step": native_step,
        "stability_map_61x61": lambda: xjoint.stability_map(robot, xjoint.Pctc(robot, outputs="xy"), axes),
        "simulate_1s": lambda: xjoint.simulate(robot, xjoint.Pctc(robot, outputs="xy"), path, duration=1.0,
                                               alpha0=eq.alpha),
    }
    try:  # a build whose evaluate writes into an earlier evaluation
        ev = robot.evaluate(alpha, alpha_dot, out=robot.evaluate(alpha, alpha_dot))
        cases["evaluate_out"] = lambda: robot.evaluate(alpha, alpha_dot, out=ev)
        cases["native_evaluate_out"] = lambda: robot._native.evaluate(alpha, alpha_dot, out=ev)
        f = np.empty(robot.n_cables)
        cases["native_step_out"] = lambda: native_step(out=f)
    except TypeError:
        pass
    return cases


def worker() -> None:
    """Answers requests on stdin, one per line: a case name, then the mean time of one call
    over a batch [s] on stdout (null when this build lacks the case)."""
    import xjoint

    cases = _setup()
    print(json.dumps({"ready": xjoint.__file__}), flush=True)
    for line in sys.stdin:
        name = line.strip()
        fn = cases.get(name)
        if fn is None:
            print(json.dumps(None), flush=True)
            continue
        n = BATCH[name]
        fn()  # warm
        t0 = time.perf_counter()
        for _ in range(n):
            fn()
        print(json.dumps((time.perf_counter() - t0) / n), flush=True)


def _start(site: str) -> subprocess.Popen[str]:
    env = dict(os.environ)
    if site != "installed":
        env["PYTHONPATH"] = os.path.abspath(site) + os.pathsep + env.get("PYTHONPATH", "")
    env["OMP_NUM_THREADS"] = "1"
    p = subprocess.Popen([sys.executable, __file__, "--worker"], stdin=subprocess.PIPE, stdout=subprocess.PIPE, text=True,
                         env=env)
    assert p.stdout is not None
    ready = json.loads(p.stdout.readline())
    print(f"# {site}: {ready['ready']}", file=sys.stderr)
    return p


def _ask(p: subprocess.Popen[str], name: str) -> float | None:
    assert p.stdin is not None and p.stdout is not None
    p.stdin.write(name + "\n")
    p.stdin.flush()
    return json.loads(p.stdout.readline())


def _rust_times(root: str) -> dict[str, float]:
    """The core's median times [s] from criterion's saved results (target/criterion), if any."""
    found = {}
    for folder, _, files in os.walk(os.path.join(root, "target", "criterion")):
        if os.path.basename(folder) == "new" and {"benchmark.json", "estimates.json"} <= set(files):
            with open(os.path.join(folder, "benchmark.json")) as f:
                full_id = json.load(f).get("full_id")
            with open(os.path.join(folder, "estimates.json")) as f:
                found[full_id] = json.load(f)["median"]["point_estimate"] * 1e-9
    return {case: found[bench_id] for case, bench_id in RUST.items() if bench_id in found}


def main() -> None:
    parser = argparse.ArgumentParser(description=__doc__.split("\n\n")[0])
    parser.add_argument("--old", help="a directory with the old build's package, or 'installed' (required)")
    parser.add_argument("--new", default="installed", help="a directory with the new build's package, or 'installed'")
    parser.add_argument("--rounds", type=int, default=61, help="samples per side of the fast cases")
    parser.add_argument("--slow-rounds", type=int, default=5, help="samples per side of the map and the simulation")
    parser.add_argument("--rust", action="store_true", help="add the core's criterion times (target/criterion)")
    parser.add_argument("--worker", action="store_true", help=argparse.SUPPRESS)
    args = parser.parse_args()
    if args.worker:
        worker()
        return
    if args.old is None:
        parser.error("--old is required")
    old, new = _start(args.old), _start(args.new)
    samples: dict[str, tuple[list[float], list[float]]] = {c: ([], []) for c in CASES}
    for case in CASES:
        rounds = args.rounds if BATCH[case] > 1 else args.slow_rounds
        for _ in range(rounds):  # alternating: old, new, old, new, ...
            for k, p in enumerate((old, new)):
                t = _ask(p, case)
                if t is not None:
                    samples[case][k].append(t)
    for p in (old, new):
        assert p.stdin is not None
        p.stdin.close()
        p.wait()
    rust = _rust_times(os.path.dirname(os.path.dirname(os.path.abspath(__file__)))) if args.rust else {}
    print("medians of samples taken alternately old/new in one run (4j3c-force)")
    print(f"{'case':<26} {'old':>12} {'new':>12} {'new/old':>8} {'Rust core':>12}")
    for case in CASES:
        o, n = (statistics.median(s) if s else None for s in samples[case])
        unit, scale = ("ms", 1e3) if BATCH[case] == 1 else ("us", 1e6)

        def cell(v: float | None, scale: float = scale, unit: str = unit) -> str:
            return f"{v * scale:9.2f} {unit}" if v is not None else f"{'-':>12}"

        ratio = f"{n / o:8.2f}" if o and n else f"{'-':>8}"
        print(f"{LABELS[case]:<26} {cell(o)} {cell(n)} {ratio} {cell(rust.get(case))}")


if __name__ == "__main__":
    main()
