"""The instruction-count guard: the core's hot paths counted by valgrind's callgrind (``Ir``,
instructions executed) and compared with the committed baseline ``benchmarks/instruction_counts.json``.

Each case of ``crates/xjoint/examples/instruction_counts.rs`` (the 4J3C model evaluation, a 4J3C
PCTC step, a 4J3C rigid-plant RK4 step, the 3-X prototype's 21 x 21 PCTC map on one thread) runs
twice under callgrind, with its repetitions and with none; the difference divided by the
repetitions is the count per repetition (the set-up left out). Instruction counts do not depend
on the machine's load or on timing: the workloads are single-threaded and deterministic, the
toolchain is pinned by rust-toolchain.toml. They do depend on the CPU's features (the model
evaluation has an AVX2 copy chosen at run time), so the baseline records them, and on another
kind of CPU the guard says so and skips (``make bench-baseline`` there writes a baseline for it).

    python benchmarks/instruction_counts.py [--binary PATH] [--update] [--tolerance 0.05]

Exits 1 when a case needs more than ``tolerance`` (5 %) more instructions than the baseline;
``--update`` (``make bench-baseline``) writes the baseline from this run, deliberately.
"""

from __future__ import annotations

import argparse
import json
import os
import platform
import re
import subprocess
import sys
import tempfile

HERE = os.path.dirname(os.path.abspath(__file__))
ROOT = os.path.dirname(HERE)
BASELINE = os.path.join(HERE, "instruction_counts.json")
BINARY = os.path.join(ROOT, "target", "release", "examples", "instruction_counts")
CASES = {"evaluate": 2000, "pctc-step": 2000, "plant-step": 500, "map-21": 1}


def cpu_features() -> list[str]:
    """The CPU flags that choose code paths at run time (x86-64 Linux; else none)."""
    try:
        with open("/proc/cpuinfo", encoding="utf-8") as f:
            flags = next((line.split(":", 1)[1].split() for line in f if line.startswith("flags")), [])
    except OSError:
        flags = []
    return sorted(set(flags) & {"avx2", "fma"})


def instructions(binary: str, case: str, reps: int, tmp: str) -> int:
    out = os.path.join(tmp, f"callgrind.{case}.{reps}")
    cmd = ["valgrind", "--tool=callgrind", f"--callgrind-out-file={out}", binary, case, str(reps)]
    run = subprocess.run(cmd, capture_output=True, text=True, check=False)
    if run.returncode != 0:
        sys.exit(f"error: {' '.join(cmd)} failed ({run.returncode}):\n{run.stderr[-2000:]}")
    m = re.search(r"Collected\s*:\s*(\d+)", run.stderr)
    if m is None:
        sys.exit(f"error: no 'Collected' line in callgrind's output:\n{run.stderr[-2000:]}")
    return int(m.group(1))


def valgrind_version() -> str:
    try:
        return subprocess.run(["valgrind", "--version"], capture_output=True, text=True, check=True).stdout.strip()
    except (OSError, subprocess.CalledProcessError):
        sys.exit("error: valgrind is not installed (tools/system-packages.sh test installs it)")


def toolchain() -> str:
    with open(os.path.join(ROOT, "rust-toolchain.toml"), encoding="utf-8") as f:
        m = re.search(r'channel\s*=\s*"([^"]+)"', f.read())
    return m.group(1) if m else "unknown"


def main() -> int:
    ap = argparse.ArgumentParser(description=__doc__.split("\n")[0])
    ap.add_argument("--binary", default=BINARY)
    ap.add_argument("--baseline", default=BASELINE)
    ap.add_argument("--update", action="store_true", help="write the baseline from this run")
    ap.add_argument("--tolerance", type=float, default=0.05)
    args = ap.parse_args()
    if not os.path.isfile(args.binary):
        sys.exit(f"error: {args.binary} not found (cargo build --release --locked -p xjoint --example instruction_counts)")
    version = valgrind_version()
    counts: dict[str, float] = {}
    with tempfile.TemporaryDirectory() as tmp:
        for case, reps in CASES.items():
            counts[case] = (instructions(args.binary, case, reps, tmp) - instructions(args.binary, case, 0, tmp)) / reps
    meta = {"toolchain": toolchain(), "cpu_features": cpu_features(), "machine": platform.machine(), "valgrind": version}
    if args.update:
        with open(args.baseline, "w", encoding="utf-8") as f:
            json.dump({**meta, "repetitions": CASES, "instructions": {k: round(v, 1) for k, v in counts.items()}}, f, indent=2)
            f.write("\n")
        for case, ir in counts.items():
            print(f"{case:12s} {ir:14,.1f} instructions per repetition (baseline written)")
        return 0
    with open(args.baseline, encoding="utf-8") as f:
        base = json.load(f)
    if base.get("toolchain") != meta["toolchain"]:  # the pinned toolchain moved: the baseline moves with it
        print(f"error: the baseline was counted with toolchain {base.get('toolchain')!r}, rust-toolchain.toml pins "
              f"{meta['toolchain']!r}: make bench-baseline, and commit it with the upgrade", file=sys.stderr)
        return 1
    for key in ("cpu_features", "machine"):
        if base.get(key) != meta[key]:  # another kind of CPU runs other code paths: not comparable, not a regression
            print(f"instruction-count guard skipped: the baseline was counted with {key} = {base.get(key)!r}, this "
                  f"machine has {meta[key]!r} (make bench-baseline writes one for it)")
            return 0
    failed = []
    for case, ir in counts.items():
        ref = base["instructions"].get(case)
        if ref is None:
            failed.append(f"{case}: not in the baseline (make bench-baseline)")
            continue
        change = ir / ref - 1.0
        verdict = "FAIL" if change > args.tolerance else "ok"
        print(f"{case:12s} {ir:14,.1f} instructions per repetition, baseline {ref:14,.1f}: {100 * change:+6.2f} %  {verdict}")
        if change > args.tolerance:
            failed.append(f"{case}: {100 * change:+.2f} % instructions (more than {100 * args.tolerance:.0f} %)")
    if failed:
        print("instruction-count guard failed:\n  " + "\n  ".join(failed)
              + "\n(a deliberate change: make bench-baseline, and commit benchmarks/instruction_counts.json)", file=sys.stderr)
        return 1
    return 0


if __name__ == "__main__":
    sys.exit(main())
