"""Inputs that used to end in a panic, a traceback, a NaN or a hang, each run in a subprocess
of its own: what it gave before the reliability work (recorded then) and what it gives now (the
last line of its error or output, its exit status, or how long Ctrl-C took).

    .venv/bin/python benchmarks/bad_input_examples.py [--markdown]

The hangs are run with a SIGINT one second in: "KeyboardInterrupt N s after Ctrl-C" is the
time from the signal to the end of the process."""

from __future__ import annotations

import os
import signal
import subprocess
import sys
import tempfile
import textwrap
import time

BIN = os.path.dirname(sys.executable)
XJOINT = os.path.join(BIN, "xjoint")

PRELUDE = """
import signal
signal.signal(signal.SIGINT, signal.default_int_handler)  # even if started with SIGINT ignored
import numpy as np, xjoint, threading
from xjoint import _native
r3 = xjoint.Robot.preset("3j3c-prototype")
eq3 = r3.equilibrium({"x": -0.05, "y": 0.25}, f_min=10.0)
hold3 = xjoint.trajectory.cycloidal(r3.end_effector(eq3.alpha)[:2], [-0.05, 0.25], 0.5)
text2 = xjoint.preset_toml("2j2c")
"""

# (example, before (the issue), code: Python, or a list: a command line; "sigint": Ctrl-C after 1 s)
EXAMPLES: list[tuple[str, str, object, bool]] = [
    ("joints = 4611686018427387904", "PanicException: capacity overflow",
     "xjoint.Robot.from_toml_string(text2.replace('joints = 2', 'joints = 4611686018427387904', 1))", False),
    ("Robot.chain(2**63, 2)", "PanicException: capacity overflow", "xjoint.Robot.chain(2**63, 2)", False),
    ("simulate(duration=1e300)", "PanicException",
     "xjoint.simulate(r3, xjoint.Pctc(r3), hold3, duration=1e300, alpha0=eq3.alpha)", False),
    ("NaN in distribute_tensions' matrix", "PanicException: Singular value was NaN",
     "xjoint.distribute_tensions([[np.nan, 1.0, 1.0], [0.0, 1.0, -1.0]], [0.0, 0.0])", False),
    ("joints = 10000000000, scalar masses", "abort: memory allocation failed (SIGABRT)",
     "xjoint.Robot.from_toml_string(text2.replace('joints = 2', 'joints = 10000000000', 1))", False),
    ("Robot.chain(100000, 2), then an evaluation", "abort (n x n matrix)",
     "xjoint.Robot.chain(100000, 2).mass_matrix(np.zeros(100000))", False),
    ("simulate(duration=1e9)", "abort (the log allocated up front)",
     "xjoint.simulate(r3, xjoint.Pctc(r3), hold3, duration=1e9, alpha0=eq3.alpha)", False),
    ("simulate(control_period=1e-12)", "abort",
     "xjoint.simulate(r3, xjoint.Pctc(r3), hold3, duration=1.0, control_period=1e-12, alpha0=eq3.alpha)", False),
    ("CLI: xjoint info on joints = 10000000000", "exit 134 (abort)", ["info", "{tmp}/huge.toml"], False),
    ("linearize(dt=1e-3, substeps=10**9)", "never answers",
     "xjoint.linearize(r3, xjoint.Pctc(r3), eq3, dt=1e-3, substeps=10**9)", False),
    ("linearize(dt=1e-3, substeps=10**5), Ctrl-C", "(no Ctrl-C in linearisations)",
     "xjoint.linearize(r3, xjoint.Pctc(r3), eq3, dt=1e-3, substeps=10**5)", True),
    ("200-joint rest_pose_info, Ctrl-C", "104 s, Ctrl-C ignored",
     "xjoint.Robot.chain(200, 2).rest_pose_info()", True),
    ("200-joint equilibrium, Ctrl-C", "(no Ctrl-C in equilibria)",
     "xjoint.Robot.chain(200, 2).equilibrium({'x': 0.05})", True),
    ("10^7-point map, Ctrl-C", "runs on, no way out",
     "xjoint.stability_map(r3, xjoint.Pctc(r3), axes=np.radians([np.linspace(-90, 90, 3163)] * 2))", True),
    ("control period > duration", "0 rows, stopped=None; CLI 'completed'",
     "xjoint.simulate(r3, xjoint.Pctc(r3), hold3, duration=0.5, control_period=1.0, alpha0=eq3.alpha)", False),
    ("reference of the wrong size", "'stopped' at t = 0, exit 0",
     "xjoint.simulate(r3, xjoint.Pctc(r3), xjoint.trajectory.cycloidal([0, 0, 0], [0, 0, 0], 1.0), duration=0.5,"
     "alpha0=eq3.alpha)", False),
    ("trajectory at t = NaN", "its end point", "print(hold3(float('nan')))", False),
    ("map with another robot's controller", "every point 'singular'",
     "_native.stability_map(r3._native, xjoint.Pctc(xjoint.Robot.preset('6j4c'), outputs='xyg')._native, 'xy',"
     "[[0.0]] * 2)", False),
    ("equilibrium tolerance = inf", "a non-equilibrium",
     "r3.equilibrium({'x': -0.05, 'y': 0.25}, tolerance=float('inf'))", False),
    ("supervisor wall_normal_sign = nan", "accepted",
     "xjoint.ContactSupervisor(xjoint.Robot.preset('4j3c-force'), wall_normal_sign=float('nan'))", False),
    ("gravity = [0, -9.81, 1]", "silently 2 components",
     "xjoint.Robot.from_toml_string(text2.replace('gravity = [0.0, 0.0]', 'gravity = [0, -9.81, 1]', 1))", False),
    ("CLI: --f-ext a,b", "traceback", ["equilibrium", "2j2c", "--x", "0.05", "--f-ext", "a,b"], False),
    ("CLI: stability --grid -1", "traceback", ["stability", "2j2c", "--outputs", "x", "--grid", "-1", "-o", "{tmp}/st"], False),
    ("CLI: stability --grid 1", "a partial .npz",
     ["stability", "2j2c", "--outputs", "x", "--grid", "1", "-o", "{tmp}/st"], False),
    ("CLI: draw -o x.unknownext", "traceback", ["draw", "2j2c", "-o", "{tmp}/x.unknownext"], False),
    ("CLI: a robot file that is not UTF-8", "UnicodeDecodeError traceback", ["info", "{tmp}/latin1.toml"], False),
    ("CLI: an empty identification CSV", "KeyError: 't'", ["identify", "3x-fully-actuated", "{tmp}/empty.csv"], False),
    ("CLI: NaN in t", "traceback", ["identify", "3x-fully-actuated", "{tmp}/nan_t.csv"], False),
    ("CLI: a 2-row camera file", "SciPy's 'padlen' ValueError",
     ["identify", "3x-fully-actuated", "{tmp}/run.csv", "--camera", "{tmp}/camera2.csv"], False),
    ("CLI: scenario integer beyond 64 bits", "NumPy TypeError traceback",
     ["simulate", "{tmp}/big_int.toml", "-o", "{tmp}/sim1"], False),
    ("CLI: bad [output] entry", "traceback after the CSVs were written",
     ["simulate", "{tmp}/bad_output.toml", "-o", "{tmp}/sim2"], False),
    ("max_iterations = -1", "OverflowError: can't convert negative int to unsigned",
     "r3.equilibrium({'x': -0.05, 'y': 0.25}, max_iterations=-1)", False),
    ("one 1e300 in a force column", "'W has rank ... ' (a rank deficiency)",
     ["identify", "3x-fully-actuated", "{tmp}/force_1e300.csv"], False),
    ("motor_inertia = 1e30", "'mass matrix: not positive definite (check the masses)'",
     "xjoint.Robot.from_toml_string(xjoint.preset_toml('3x-fully-actuated').replace("
     "'motor_inertia = 1.0e-5', 'motor_inertia = 1e30', 1))", False),
    ("alpha = 1e300 rad", "accepted everywhere", "print(r3.end_effector([1e300, 0.0, 0.0]))", False),
    ("CLI: rest --start-deg 179", "a rest pose beyond the joint limit",
     ["rest", "3j3c-prototype", "--start-deg", "179,0,0"], False),
    ("negative gains", "accepted", "xjoint.Pctc(r3, kp=[30.0, -1.0])", False),
    ("controller shared with a running simulate", "'Already (mutably) borrowed'",
     textwrap.dedent("""
         c = xjoint.Pctc(r3)
         long = xjoint.trajectory.cycloidal(r3.end_effector(eq3.alpha)[:2], [-0.05, 0.25], 5.0)
         started = threading.Event()
         t = threading.Thread(target=lambda: xjoint.simulate(r3, c, long, duration=5.0, substeps=50, alpha0=eq3.alpha,
                                                             progress=lambda d, n: started.set()))
         t.start(); started.wait()
         try:
             c.step(eq3.alpha, np.zeros(3), r3.end_effector(eq3.alpha)[:2])
         finally:
             t.join()
     """), False),
    ("a panic of the core (test hook)", "PanicException (a BaseException)", "_native._debug_panic(True)", False),
    ("CLI: draw -o /dev/full (as full.png -> /dev/full)", "'wrote /dev/full', exit 0",
     ["draw", "2j2c", "-o", "{tmp}/full.png"], False),
]


def make_files(tmp: str) -> None:
    """The files the command-line examples read."""
    import numpy as np

    import xjoint

    text2 = xjoint.preset_toml("2j2c")
    with open(f"{tmp}/huge.toml", "w") as fh:
        fh.write(text2.replace("joints = 2", "joints = 10000000000", 1))
    with open(f"{tmp}/latin1.toml", "wb") as fh:
        fh.write(text2.replace('name = "2j2c"', 'name = "2j2c-\xe9"', 1).encode("latin-1"))
    open(f"{tmp}/empty.csv", "w").close()
    robot = xjoint.Robot.preset("3x-fully-actuated")
    ctrl = xjoint.JointCtc(robot)
    path = xjoint.trajectory.cycloidal([0.0, 0.0, 0.0], [0.3, -0.2, 0.2], 4.0)
    run = xjoint.simulate(robot, ctrl, path, duration=4.0, control_period=2e-3)
    run.to_csv(f"{tmp}/run.csv")
    lines = open(f"{tmp}/run.csv").read().split("\n")
    names = lines[0].split(",")

    def with_cell(name: str, row: int, value: str, out: str) -> None:
        cells = lines[row].split(",")
        cells[names.index(name)] = value
        with open(out, "w") as fh:
            fh.write("\n".join(lines[:row] + [",".join(cells)] + lines[row + 1:]))

    with_cell("t", 5, "nan", f"{tmp}/nan_t.csv")
    with_cell("f1", 40, "1e300", f"{tmp}/force_1e300.csv")
    with open(f"{tmp}/camera2.csv", "w") as fh:
        fh.write("t,alpha0,alpha1,alpha2\n0,0,0,0\n0.03,0,0,0\n")
    base = open("examples/seed001-fig8-2j2c.toml").read()
    with open(f"{tmp}/big_int.toml", "w") as fh:
        fh.write(base.replace("duration = 8.0", "duration = 8.0\nsubsteps = 100000000000000000000", 1))
    with open(f"{tmp}/bad_output.toml", "w") as fh:
        fh.write(base.replace('panels = ["q", "tensions", "alpha"]', 'panels = ["q", "tension", "alpha"]', 1))
    if not os.path.lexists(f"{tmp}/full.png"):
        os.symlink("/dev/full", f"{tmp}/full.png")
    del np


def run(code: object, sigint: bool, tmp: str) -> str:
    if isinstance(code, list):
        cmd = [XJOINT] + [c.format(tmp=tmp) for c in code]
    else:
        cmd = [sys.executable, "-c", PRELUDE + str(code)]
    env = dict(os.environ, RUST_BACKTRACE="0")
    p = subprocess.Popen(cmd, stdout=subprocess.PIPE, stderr=subprocess.PIPE, text=True, env=env)
    try:
        if sigint:
            try:
                p.wait(timeout=1.0)
            except subprocess.TimeoutExpired:
                p.send_signal(signal.SIGINT)
                sent = time.perf_counter()
                out, err = p.communicate(timeout=60)
                waited = time.perf_counter() - sent
                last = [ln for ln in err.strip().split("\n") if ln][-1:] or [""]
                return f"{last[0]} {waited:.2f} s after Ctrl-C (exit {p.returncode})"
        out, err = p.communicate(timeout=120)
    except subprocess.TimeoutExpired:
        p.kill()
        p.communicate()
        return "TIMEOUT (120 s)"
    lines = [ln for ln in err.strip().split("\n") if ln and not ln.startswith(("thread ", "note: ", "the test hook"))]
    text = lines[-1] if lines else (out.strip().split("\n")[-1] if out.strip() else "")
    return f"{text} (exit {p.returncode})"


def main() -> None:
    markdown = "--markdown" in sys.argv
    with tempfile.TemporaryDirectory() as tmp:
        make_files(tmp)
        rows = [(name, before, run(code, sigint, tmp).replace(tmp, "TMP")) for name, before, code, sigint in EXAMPLES]
    if markdown:
        print("| example | before | now |\n| --- | --- | --- |")
        for name, before, now in rows:
            print(f"| {name} | {before} | {now.replace('|', '/')} |")
    else:
        for name, before, now in rows:
            print(f"{name}\n    before: {before}\n    now:    {now}")


if __name__ == "__main__":
    main()
