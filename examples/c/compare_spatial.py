"""Bit-for-bit check of the C loop of a spatial pick-and-place against ``simulate_spatial``.

Runs :func:`xjoint.papers.spatial.pick_and_place` (the core's closed-loop run of a spatial
robot), then ``spatial_pick_place`` with the same pick point (written with ``repr``, which
reads back exactly), and compares every logged value of every control period: q, the
tensions, the base torque and the controlled coordinates must be equal.

    python examples/c/compare_spatial.py target/c/spatial_pick_place target/c/spatial.csv
"""

import subprocess
import sys

import numpy as np

from xjoint.papers.spatial import pick_and_place


def main(binary: str, path: str) -> int:
    pp = pick_and_place()
    subprocess.run([binary, *(repr(float(v)) for v in pp.pick), path], check=True)
    c = np.loadtxt(path, delimiter=",", skiprows=1)
    run = pp.run
    ours = np.column_stack([run.t, run.q, run.tensions, run.base_torque, run.outputs])
    if c.shape != ours.shape:
        print(f"FAIL: {c.shape} values from C, {ours.shape} from simulate_spatial")
        return 1
    names = ["t"] + [f"q{i}" for i in range(run.q.shape[1])] + [f"f{j}" for j in range(run.tensions.shape[1])] + \
        ["base_torque"] + [f"y{k}" for k in range(run.outputs.shape[1])]
    failed = [n for k, n in enumerate(names) if not np.array_equal(c[:, k], ours[:, k])]
    for n in failed:
        k = names.index(n)
        print(f"FAIL: {n} differs, largest {np.abs(c[:, k] - ours[:, k]).max():.3e}")
    if failed:
        return 1
    print(f"the C loop equals simulate_spatial bit for bit: {c.shape[0]} control periods, {c.shape[1]} columns")
    return 0


if __name__ == "__main__":
    sys.exit(main(sys.argv[1], sys.argv[2]))
