"""The time of one PCTC step of the 4J3C robot called from Python (a loop of STEPS calls of
``Controller.step``, with and without ``out=``), beside matlab/tests/test_step_time.m (Octave)
and examples/c/rt_latency.c (C). Printed, never asserted.

    python matlab/tests/step_time.py 10000
"""

import sys
import time

import numpy as np

import xjoint


def main(steps: int) -> int:
    r = xjoint.Robot.preset("4j3c-force")
    eq = r.equilibrium({"x": -0.19, "y": 0.34})
    c = xjoint.Pctc(r, outputs="xy", omega=12.0, f_min=10.0, f_max=92.3)
    a, ad, q = eq.alpha, np.zeros(4), np.array([-0.19, 0.34])
    out = np.zeros(3)
    c.step(a, ad, q)
    t0 = time.perf_counter()
    for _ in range(steps):
        c.step(a, ad, q)
    plain = (time.perf_counter() - t0) / steps * 1e6
    t0 = time.perf_counter()
    for _ in range(steps):
        c.step(a, ad, q, out=out)
    into = (time.perf_counter() - t0) / steps * 1e6
    print(f"one PCTC step of the 4J3C from Python ({steps} steps): {plain:.2f} us, {into:.2f} us with out=")
    return 0


if __name__ == "__main__":
    sys.exit(main(int(sys.argv[1]) if len(sys.argv) > 1 else 10000))
