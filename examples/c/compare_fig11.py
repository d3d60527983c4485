"""Bit-for-bit check of the C loop against the simulation of ``xjoint simulate``.

Runs ``examples/seed000-fig11-phfmc-wall.toml`` with the scenario runner that
``xjoint simulate`` uses (the core's closed-loop run) and compares, column by
column, the table ``xjoint simulate`` writes (``SimResult.columns``) with the log
that ``fig11_loop`` wrote through the C ABI (the same columns at %.17g, which
read back exactly): every value of every control period must be equal (NaN
where both pad w or Gamma).

    python examples/c/compare_fig11.py target/c/fig11.csv
"""

import os
import sys

import numpy as np

import xjoint.scenario as scenario

ROOT = os.path.dirname(os.path.dirname(os.path.dirname(os.path.abspath(__file__))))


def main(path: str) -> int:
    run = scenario.load(os.path.join(ROOT, "examples", "seed000-fig11-phfmc-wall.toml")).run()[0].result
    names, table = run.columns()
    with open(path) as f:
        c_names = f.readline().strip().split(",")
    c_table = np.loadtxt(path, delimiter=",", skiprows=1)
    failed = 0
    if c_names != names:
        print(f"FAIL: the columns differ:\n  C:        {c_names}\n  simulate: {names}")
        return 1
    if c_table.shape != table.shape:
        print(f"FAIL: {c_table.shape} values from C, {table.shape} from simulate")
        return 1
    for k, name in enumerate(names):
        if not np.array_equal(c_table[:, k], table[:, k], equal_nan=True):
            diff = np.abs(c_table[:, k] - table[:, k])
            row = int(np.nanargmax(diff)) if np.isfinite(diff).any() else 0
            print(f"FAIL: {name} differs, largest {np.nanmax(diff):.3e} at t = {run.t[row]:.3f} s")
            failed += 1
    print(f"{len(names)} columns x {table.shape[0]} control periods: "
          f"{'equal bit for bit' if not failed else 'NOT equal'} to the run of xjoint simulate")
    print(f"compare_fig11: {len(names) - failed} passed, {failed} failed")
    return 1 if failed else 0


if __name__ == "__main__":
    sys.exit(main(sys.argv[1]))
