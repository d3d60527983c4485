"""Real-time factor of the simulator on the 4J3C PHFMC wall scenario (seed 000 Fig. 11):
30 s simulated, 1 kHz control, 10 kHz plant by RK4 and by semi-implicit Euler (the goal set for
the simulator: >= 200x real time). Run: .venv/bin/python benchmarks/bench_sim.py [--ideal]  (--ideal: exact sensors)."""

import os
import sys
import time

from xjoint import scenario

HERE = os.path.dirname(os.path.abspath(__file__))
PATH = os.path.join(HERE, "..", "examples", "seed000-fig11-phfmc-wall.toml")


def main() -> None:
    sc = scenario.load(PATH)
    data = dict(sc.data)
    if "--ideal" in sys.argv:
        data["sensors"] = {}
    for integrator in ("rk4", "semi-implicit-euler"):
        data["simulation"] = {**sc.data["simulation"], "duration": 30.0, "control_period": 1e-3, "substeps": 10,
                              "integrator": integrator}
        s = scenario.Scenario(data, sc.origin, sc.base_dir)
        best = float("inf")
        for _ in range(3):
            robot, ctrl, ref, kw = s.build(data)
            t0 = time.perf_counter()
            res = scenario.simulate(robot, ctrl, ref, **kw)
            best = min(best, time.perf_counter() - t0)
        assert res.stopped is None, res.stopped
        print(f"4J3C PHFMC wall, 30 s at 1 kHz / 10 kHz {integrator}: {best:.3f} s wall clock, "
              f"{30.0 / best:.0f}x real time")


if __name__ == "__main__":
    main()
