"""Bit-for-bit check of the C loop against the simulation of ``xjoint simulate``.

Runs ``examples/seed000-fig11-phfmc-wall.toml`` with the scenario runner that
``xjoint simulate`` uses (the core's closed-loop run) and compares the log that
``fig11_loop`` wrote through the C ABI (values at %.17g, which read back exactly):
the same motor tensions, joint angles, end-effector poses, true and measured
forces and contact flags at every control period.

    python examples/c/compare_fig11.py target/c/fig11.csv
"""

import os
import sys

import numpy as np

import xjoint.scenario as scenario

ROOT = os.path.dirname(os.path.dirname(os.path.dirname(os.path.abspath(__file__))))


def main(path: str) -> int:
    run = scenario.load(os.path.join(ROOT, "examples", "seed000-fig11-phfmc-wall.toml")).run()[0].result
    c = np.loadtxt(path, delimiter=",", skiprows=1)
    columns = {
        "alpha": (c[:, 1:5], run.alpha),
        "ee": (c[:, 5:8], run.ee),
        "tensions": (c[:, 8:11], run.tensions),
        "f_ext": (c[:, 11:13], run.f_ext),
        "f_measured": (c[:, 13:15], run.f_measured),
        "in_contact": (c[:, 15].astype(bool), run.in_contact),
    }
    failed = 0
    if c.shape[0] != run.t.shape[0]:
        print(f"FAIL: {c.shape[0]} rows from C, {run.t.shape[0]} from simulate")
        return 1
    for name, (from_c, from_sim) in columns.items():
        if np.array_equal(from_c, from_sim):
            print(f"{name}: equal bit for bit over {c.shape[0]} control periods")
        else:
            diff = np.abs(np.asarray(from_c, float) - np.asarray(from_sim, float))
            row = int(np.argmax(diff.max(axis=-1) if diff.ndim > 1 else diff))
            print(f"FAIL: {name} differs, largest {diff.max():.3e} at t = {run.t[row]:.3f} s")
            failed += 1
    print(f"compare_fig11: {len(columns) - failed} passed, {failed} failed")
    return 1 if failed else 0


if __name__ == "__main__":
    sys.exit(main(sys.argv[1]))
