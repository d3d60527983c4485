"""The closed loop's cost per control period (issue 34), split by a fit over 1 to 20 plant steps
per period into the plant's RK4 step and the rest (sensors, controller, log, bookkeeping).

The 4J3C preset under PCTC on x, y, 1 ms control period (``crates/xjoint/examples/period_cost.rs``),
ideal sensors and the scenario's sensors (19-bit encoders, 30 Hz filters, force noise). Two
measures, each minus a run of one period (the set-up):

- instructions (valgrind's callgrind, ``Ir``): exact, independent of the machine's load;
- CPU time of the process (``getrusage`` of the child: the load's waiting left out), the best of
  ``--repeat`` runs, alternating the substep counts.

A least-squares line cost = rest + substeps x plant step gives both parts; the rest is set
beside the PCTC step's own count from ``benchmarks/instruction_counts.json`` (a 4J3C PCTC step
with its model evaluation: in the loop with ideal sensors it adopts the plant's evaluation).

Run: cargo build --release -p xjoint --example period_cost &&
     .venv/bin/python benchmarks/bench_period.py [--binary PATH] [--seconds 2] [--repeat 3] [--no-callgrind]
Figures only: nothing is asserted.
"""

from __future__ import annotations

import argparse
import json
import os
import re
import resource
import subprocess
import tempfile

import numpy as np

HERE = os.path.dirname(os.path.abspath(__file__))
BINARY = os.path.join(os.path.dirname(HERE), "target", "release", "examples", "period_cost")
SUBSTEPS = (1, 2, 5, 10, 15, 20)


def cpu_seconds(cmd: list[str]) -> float:
    before = resource.getrusage(resource.RUSAGE_CHILDREN)
    subprocess.run(cmd, check=True, capture_output=True)
    after = resource.getrusage(resource.RUSAGE_CHILDREN)
    return (after.ru_utime - before.ru_utime) + (after.ru_stime - before.ru_stime)


def instructions(cmd: list[str], tmp: str) -> int:
    out = os.path.join(tmp, "callgrind.out")
    run = subprocess.run(["valgrind", "--tool=callgrind", f"--callgrind-out-file={out}", *cmd],
                         capture_output=True, text=True, check=True)
    m = re.search(r"Collected\s*:\s*(\d+)", run.stderr)
    assert m is not None, run.stderr[-2000:]
    return int(m.group(1))


def fit(label: str, unit: str, per_period: dict[int, float], controller: float | None) -> None:
    k = np.array(sorted(per_period), dtype=float)
    y = np.array([per_period[int(s)] for s in k])
    step, rest = np.polyfit(k, y, 1)
    worst = np.max(np.abs(y - (rest + step * k)))
    line = f"{label:34s} plant step {step:10.1f} {unit}   rest {rest:9.1f} {unit}   (largest misfit {worst:.1f} {unit})"
    if controller is not None:
        line += f"   rest / PCTC step {rest / controller:.2f}"
    print(line, flush=True)


def main() -> None:
    ap = argparse.ArgumentParser(description=__doc__.split("\n")[0])
    ap.add_argument("--binary", default=BINARY)
    ap.add_argument("--seconds", type=float, default=2.0, help="simulated time per CPU-time run")
    ap.add_argument("--repeat", type=int, default=3)
    ap.add_argument("--no-callgrind", action="store_true")
    args = ap.parse_args()
    print(f"# {os.cpu_count()} cores, load {os.getloadavg()[0]:.2f}; {args.binary}")
    with open(os.path.join(HERE, "instruction_counts.json"), encoding="utf-8") as f:
        pctc = json.load(f)["instructions"]["pctc-step"]
    for sensors in ([], ["sensors"]):
        name = "scenario sensors" if sensors else "ideal sensors"
        if not args.no_callgrind:
            with tempfile.TemporaryDirectory() as tmp:
                base = {k: instructions([args.binary, str(k), "0.001", *sensors], tmp) for k in SUBSTEPS}
                counts = {k: (instructions([args.binary, str(k), "1", *sensors], tmp) - base[k]) / 999 for k in SUBSTEPS}
            fit(f"{name}, instructions", "Ir", counts, pctc)
        periods = round(args.seconds / 1e-3)
        best: dict[int, float] = {k: float("inf") for k in SUBSTEPS}
        for _ in range(args.repeat):
            for k in SUBSTEPS:
                setup = cpu_seconds([args.binary, str(k), "0.001", *sensors])
                run = cpu_seconds([args.binary, str(k), str(args.seconds), *sensors])
                best[k] = min(best[k], (run - setup) / (periods - 1) * 1e6)
        fit(f"{name}, CPU time", "us", best, None)


if __name__ == "__main__":
    main()
