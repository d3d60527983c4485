"""Parallel efficiency: the maps on 1 and 2 threads, adaptive and full; a 24-design study on 1
and 2 Dask workers, with its per-design overhead against the designs' own compute.

- Maps: the PCTC stability map of ``Robot.chain(10, 4)`` (x, y, gamma; three reduced angles over
  +-60 deg) on a 15^3 grid, full and adaptive, and its 61^3 grid adaptive (``--big``: also the
  61^3 full grid, several minutes); the tension-feasible workspace of the 3-X prototype on a
  181^2 grid. Each on 1 and 2 threads, alternating (1, 2, 1, 2, ...), the best of ``--repeat``
  runs; efficiency = t(1) / (2 t(2)).
- Study: 24 designs of the 3J3C degenerate robot (6 x 4 spring stiffnesses), the PCTC unstable
  share and the workspace share on 41 x 41 grids. Each design's own compute is
  ``evaluate_design`` in this process (its ``seconds``); the study on a LocalCluster of 1 and of 2
  worker processes (started before the clock starts: its start-up is given apart); overhead per
  design = (wall clock x workers - the designs' compute) / designs.

Run: .venv/bin/python benchmarks/bench_parallel.py [--repeat 2] [--big] [--no-study]
(the figures depend on the machine's load: it is printed first).
"""

from __future__ import annotations

import argparse
import os
import shutil
import tempfile
import time

import numpy as np

import xjoint
from xjoint import study


def timed(f):  # type: ignore[no-untyped-def]
    t0 = time.perf_counter()
    out = f()
    return time.perf_counter() - t0, out


def alternate(label: str, run, repeat: int) -> tuple[float, float]:  # type: ignore[no-untyped-def]
    """Best wall-clock time on 1 and on 2 threads, alternating."""
    best = {1: float("inf"), 2: float("inf")}
    for _ in range(repeat):
        for threads in (1, 2):
            t, _ = timed(lambda threads=threads: run(threads))
            best[threads] = min(best[threads], t)
    t1, t2 = best[1], best[2]
    print(f"{label:58s} 1 thread {t1:8.3f} s   2 threads {t2:8.3f} s   speed-up {t1 / t2:4.2f}   "
          f"efficiency {t1 / (2 * t2):5.1%}", flush=True)
    return t1, t2


def maps(repeat: int, big: bool) -> None:
    neck = xjoint.Robot.chain(10, 4)
    ctrl = xjoint.Pctc(neck, outputs="xyg", omega=10.0)

    def neck_map(points: int, refine: int | None):  # type: ignore[no-untyped-def]
        axes = [np.radians(np.linspace(-60, 60, points))] * 3
        return lambda threads: xjoint.stability_map(neck, ctrl, axes=axes, threads=threads, refine=refine)

    full = xjoint.stability_map(neck, ctrl, axes=[np.radians(np.linspace(-60, 60, 15))] * 3, threads=2)
    fast = xjoint.stability_map(neck, ctrl, axes=[np.radians(np.linspace(-60, 60, 15))] * 3, threads=2, refine=4)
    assert fast.evaluated is not None
    agree = np.mean((full.status == fast.status) & (full.stable == fast.stable) | (np.isnan(full.stable) & np.isnan(fast.stable)))
    print(f"chain(10, 4) 15^3 PCTC: refine=4 evaluates {fast.evaluated.mean():.1%} of the points; classification "
          f"agrees on {agree:.2%}; unstable share {fast.unstable_share:.4f} (full grid {full.unstable_share:.4f})")
    alternate("chain(10, 4) PCTC map 15^3, full grid", neck_map(15, None), repeat)
    alternate("chain(10, 4) PCTC map 15^3, refine=4", neck_map(15, 4), repeat)
    alternate("chain(10, 4) PCTC map 61^3, refine=8", neck_map(61, 8), 1)
    if big:
        alternate("chain(10, 4) PCTC map 61^3, full grid", neck_map(61, None), 1)
    proto = xjoint.Robot.preset("3j3c-prototype")
    axes = [np.radians(np.linspace(-90, 90, 181))] * 2
    alternate("3j3c-prototype tension-feasible workspace 181^2", lambda t: xjoint.feasible_workspace(
        proto, axes=axes, f_max=60.0, threads=t), repeat)
    alternate("3j3c-prototype tension-feasible workspace 181^2, refine=8", lambda t: xjoint.feasible_workspace(
        proto, axes=axes, f_max=60.0, threads=t, refine=8), repeat)


def studies() -> None:
    s = study.Study(robot="3j3c-degenerate",
                    parameters=[study.Parameter("k_left", low=200.0, high=800.0, count=6, per_joint=True),
                                study.Parameter("k_right", low=200.0, high=800.0, count=4, per_joint=True)],
                    metrics=["pctc_unstable_share", "workspace_share"], settings={"grid": 41, "f_min": 10.0, "f_max": 60.0},
                    name="bench-parallel")
    designs = list(s.designs())
    assert len(designs) == 24, len(designs)
    base = s.base()
    own = sum(study.evaluate_design(base, c, list(s.metrics), {**study.DEFAULT_SETTINGS, **s.settings})["seconds"]
              for c in designs)
    print(f"study, 24 designs: the designs' own compute in this process {own:.2f} s ({own / 24 * 1e3:.0f} ms per design)")
    walls = {}
    for workers in (1, 2):
        out = tempfile.mkdtemp(prefix="xjoint-bench-study-")
        try:
            t0 = time.perf_counter()
            with study.dask_client(None, workers) as client:
                start = time.perf_counter() - t0
                todo = {study.design_key(base, c, list(s.metrics), {**study.DEFAULT_SETTINGS, **s.settings}): c
                        for c in designs}
                t1 = time.perf_counter()
                study.evaluate_on_cluster(client, base, todo, list(s.metrics), {**study.DEFAULT_SETTINGS, **s.settings}, out,
                                          on_row=lambda key, row: None)
                wall = time.perf_counter() - t1
            rows = study.read_results(out)
            assert len(rows) == 24, len(rows)
            worker_seconds = sum(r["seconds"] for r in rows)
            walls[workers] = wall
            print(f"study on {workers} worker(s): {wall:.2f} s wall clock (cluster start-up {start:.2f} s apart); the designs "
                  f"took {worker_seconds:.2f} s on the workers; overhead per design "
                  f"{(wall * workers - own) / 24 * 1e3:+.0f} ms against this process's compute, "
                  f"{(wall * workers - worker_seconds) / 24 * 1e3:+.0f} ms against the workers' own", flush=True)
        finally:
            shutil.rmtree(out, ignore_errors=True)
    print(f"study: speed-up {walls[1] / walls[2]:.2f} on 2 workers, efficiency {walls[1] / (2 * walls[2]):.1%}")


def main() -> None:
    ap = argparse.ArgumentParser(description=__doc__.split("\n")[0])
    ap.add_argument("--repeat", type=int, default=2)
    ap.add_argument("--big", action="store_true", help="also the 61^3 full grid (minutes)")
    ap.add_argument("--no-study", action="store_true")
    args = ap.parse_args()
    print(f"# {os.cpu_count()} cores, load {os.getloadavg()[0]:.2f}")
    maps(args.repeat, args.big)
    if not args.no_study:
        studies()


if __name__ == "__main__":
    main()
