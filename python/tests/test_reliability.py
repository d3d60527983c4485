"""Ctrl-C and progress in every long call, the last-resort conversion of a panic of
the core, and what a controller shared between threads gives. No timed assertion: each
interrupted call's progress shows the core stopped short of its work."""

import _thread
import contextlib
import pathlib
import re
import signal
import threading

import numpy as np
import pytest

import xjoint
from xjoint import _native


@contextlib.contextmanager
def python_sigint():
    """Python's own SIGINT handler, as in a terminal: a process started in the background by a
    shell without job control inherits SIGINT ignored, and interrupt_main then does nothing."""
    previous = signal.signal(signal.SIGINT, signal.default_int_handler)
    try:
        yield
    finally:
        signal.signal(signal.SIGINT, previous)


def interrupted(call, after=0.3):
    """Runs ``call(progress)`` with a SIGINT ``after`` seconds in; returns the progress reports
    seen (the call must raise KeyboardInterrupt)."""
    seen = []
    timer = threading.Timer(after, lambda: _thread.interrupt_main(signal.SIGINT))
    with python_sigint():
        timer.start()
        try:
            with pytest.raises(KeyboardInterrupt):
                call(lambda done, total: seen.append((done, total)))
        finally:
            timer.cancel()
            timer.join()
    return seen


def test_ctrl_c_stops_a_rest_pose_an_equilibrium_and_linearisations():
    big = xjoint.Robot.chain(200, 2)  # a Hessian of 0.15 s, hundreds of them in all
    robot = xjoint.Robot.preset("3j3c-prototype")
    eq = robot.equilibrium({"x": -0.05, "y": 0.25}, f_min=10.0)
    ctrl = xjoint.Pctc(robot)
    calls = {
        "rest pose": lambda p: big.rest_pose_info(progress=p),
        "equilibrium": lambda p: big.equilibrium({"x": 0.05}, progress=p),
        # 10^5 RK4 substeps for each of the sampled model's columns
        "sampled linearisation": lambda p: xjoint.linearize(robot, ctrl, eq, dt=1e-3, substeps=100_000, progress=p),
    }
    for name, call in calls.items():
        seen = interrupted(call)
        assert seen, f"{name}: no progress reported"
        done, total = seen[-1]
        assert 0 < done < total, f"{name}: stopped at {done} of {total}"
    # the objects still work
    assert xjoint.linearize(robot, ctrl, eq, dt=1e-3, substeps=4).stable
    assert robot.rest_pose().shape == (3,)


def test_progress_reaches_the_total_and_takes_a_bar_or_a_callable(capfd):
    robot = xjoint.Robot.preset("3j3c-prototype")
    ctrl = xjoint.Pctc(robot)
    eq = robot.equilibrium({"x": -0.05, "y": 0.25}, f_min=10.0)
    seen = []
    xjoint.stability_map(robot, ctrl, axes=np.radians([np.linspace(-30, 30, 7)] * 2), progress=lambda d, t: seen.append((d, t)))
    assert seen[-1] == (49, 49)
    seen.clear()
    traj = xjoint.trajectory.cycloidal(robot.end_effector(eq.alpha)[:2], [-0.05, 0.25], 0.5)
    xjoint.simulate(robot, ctrl, traj, duration=0.5, alpha0=eq.alpha, progress=lambda d, t: seen.append((d, t)))
    assert seen[-1] == (500, 500)
    seen.clear()
    xjoint.feasible_workspace(robot, axes=np.radians([np.linspace(-30, 30, 5)] * 2), progress=lambda d, t: seen.append((d, t)))
    assert seen[-1] == (25, 25)
    seen.clear()
    targets = [{"x": x} for x in np.linspace(-0.05, 0.05, 4)]
    xjoint.stability_path(xjoint.Robot.preset("2j2c"), xjoint.Pctc(xjoint.Robot.preset("2j2c"), outputs="x"), targets,
                          progress=lambda d, t: seen.append((d, t)))
    assert seen == [(1, 4), (2, 4), (3, 4), (4, 4)]
    xjoint.stability_map(robot, ctrl, axes=np.radians([np.linspace(-30, 30, 7)] * 2), progress=True)
    assert "stability map [########################################] 49/49" in capfd.readouterr().err
    with pytest.raises(xjoint.XjointError, match="progress: expected True, False, None or a callable"):
        robot.rest_pose_info(progress="yes")


def test_an_exception_of_the_progress_callable_stops_the_call():
    robot = xjoint.Robot.preset("3j3c-prototype")

    def fail(done, total):
        raise RuntimeError(f"stop at {done}")

    with pytest.raises(RuntimeError, match="stop at"):
        xjoint.stability_map(robot, xjoint.Pctc(robot), axes=np.radians([np.linspace(-90, 90, 301)] * 2), progress=fail)


@pytest.mark.xdist_group("dask-clusters")  # a LocalCluster: in the worker of the Dask modules
def test_a_study_stops_on_ctrl_c(tmp_path):
    """The study's loop waits in Python (Dask futures): a SIGINT once the first design is
    stored raises KeyboardInterrupt, the local cluster is closed on the way out, and the
    designs stored so far are kept (a later run resumes)."""
    values = list(np.linspace(200, 1000, 40))
    s = xjoint.study.Study(robot="3j3c-degenerate", parameters=[xjoint.study.Parameter("k_left", values=values)],
                           metrics=["pctc_unstable_share"], settings={"grid": 61})
    out = tmp_path / "out"

    def interrupt_after_the_first_part():
        while not list(out.glob("*.parquet")):
            threading.Event().wait(0.05)
        _thread.interrupt_main(signal.SIGINT)

    watcher = threading.Thread(target=interrupt_after_the_first_part, daemon=True)
    watcher.start()
    with python_sigint(), pytest.raises(KeyboardInterrupt):
        xjoint.study.run(s, str(out), workers=1, batch=1)
    stored = xjoint.study.read_results(str(out))
    assert 0 < len(stored) < len(values)


def test_a_panic_of_the_core_is_an_internal_error():
    for in_worker in (False, True):
        with pytest.raises(xjoint.InternalError) as info:
            _native._debug_panic(in_worker)
        e = info.value
        assert isinstance(e, xjoint.XjointError) and type(e).__name__ == "InternalError"  # not pyo3's PanicException
        assert str(e).startswith("internal error, please report: the test hook _debug_panic")
        assert e.field == "internal" and "_debug_panic" in e.reason


def test_every_binding_entry_point_runs_in_the_guard():
    """The last-resort conversion is one function, `guard`, that every #[pymethods] method
    and #[pyfunction] of the bindings runs its body in (checked on the source)."""
    src = pathlib.Path(__file__).resolve().parents[2] / "crates" / "xjoint-py" / "src"
    unguarded, count = [], 0
    for path in src.glob("*.rs"):
        lines = path.read_text().split("\n")
        in_methods = pending_function = False
        for i, line in enumerate(lines):
            if line.startswith("#[pymethods]"):
                in_methods = True
            elif in_methods and line == "}" and lines[i - 1].startswith("    }"):
                in_methods = False
            pending_function |= line.startswith("#[pyfunction]")
            m = re.match(r"^( *)(pub(\(crate\))? )?fn (\w+)", line)
            if not m or not ((in_methods and m.group(1) == "    ") or (m.group(1) == "" and pending_function)):
                continue
            pending_function = False
            j = i
            while not lines[j].rstrip().endswith("{"):
                j += 1
            count += 1
            if "guard(" not in lines[j + 1] and m.group(4) != "_debug_panic":
                unguarded.append(f"{path.name}: {m.group(4)}")
    assert count > 60 and not unguarded, unguarded


def test_a_controller_shared_with_a_running_simulation_is_refused_by_name():
    robot = xjoint.Robot.preset("3j3c-prototype")
    ctrl = xjoint.Pctc(robot)
    eq = robot.equilibrium({"x": -0.05, "y": 0.25}, f_min=10.0)
    traj = xjoint.trajectory.cycloidal(robot.end_effector(eq.alpha)[:2], [-0.05, 0.25], 5.0)
    started, errors = threading.Event(), []

    def run():
        try:
            xjoint.simulate(robot, ctrl, traj, duration=5.0, substeps=50, alpha0=eq.alpha,
                            progress=lambda d, t: started.set())
        except BaseException as e:  # noqa: BLE001 - reported below
            errors.append(e)

    worker = threading.Thread(target=run)
    worker.start()
    assert started.wait(30)
    try:
        with pytest.raises(xjoint.XjointError, match="controller: in use by another thread") as info:
            ctrl.step(eq.alpha, np.zeros(3), robot.end_effector(eq.alpha)[:2])
        assert info.value.field == "controller"
        with pytest.raises(xjoint.XjointError, match="in use by another thread"):
            xjoint.simulate(robot, ctrl, traj, duration=0.1, alpha0=eq.alpha)
    finally:
        worker.join()
    assert not errors
    # a robot is immutable: shared by threads, it gives the same results
    results = []
    threads = [threading.Thread(target=lambda: results.append(robot.rest_pose().tolist())) for _ in range(4)]
    for t in threads:
        t.start()
    for t in threads:
        t.join()
    assert len(results) == 4 and all(r == results[0] for r in results)


def test_the_cli_reports_an_internal_error_on_one_line(monkeypatch, capsys):
    from xjoint import cli

    def panicking(name):
        _native._debug_panic()

    monkeypatch.setattr(cli, "load_robot", panicking)
    assert cli.main(["info", "2j2c"]) == cli.EXIT_INTERNAL
    err = capsys.readouterr().err.strip().split("\n")
    assert err == ["xjoint: internal error, please report: the test hook _debug_panic"]

    def broken(name):
        raise RuntimeError("a bug of the Python layer")

    monkeypatch.setattr(cli, "load_robot", broken)
    assert cli.main(["rest", "2j2c"]) == cli.EXIT_INTERNAL
    assert capsys.readouterr().err == "xjoint: internal error, please report: RuntimeError: a bug of the Python layer\n"


def test_a_failed_write_is_one_line_and_leaves_no_partial_file(tmp_path, capsys):
    from xjoint import cli

    full = tmp_path / "full.png"
    full.symlink_to("/dev/full")  # every write fails with ENOSPC
    assert cli.main(["draw", "2j2c", "-o", str(full)]) == cli.EXIT_BAD_INPUT
    assert capsys.readouterr().err == f"xjoint: error: -o: could not write {full}: No space left on device\n"
    assert cli.main(["export-mjcf", "2j2c", "-o", str(tmp_path / "missing" / "robot.xml")]) == cli.EXIT_BAD_INPUT
    assert "could not write" in capsys.readouterr().err
    # a write that fails half-way: the file is not left behind, nor its temporary
    target = tmp_path / "out.csv"
    with pytest.raises(xjoint.XjointError, match="could not write"):
        with cli.output_file(str(target)) as path:
            with open(path, "w") as fh:
                fh.write("t,alpha0\n0,")
            raise OSError(28, "No space left on device")
    assert list(tmp_path.iterdir()) == [full]
    with cli.output_file(str(target)) as path:
        pathlib.Path(path).write_text("t\n0\n")
    assert target.read_text() == "t\n0\n" and sorted(p.name for p in tmp_path.iterdir()) == ["full.png", "out.csv"]


def test_an_equilibrium_the_motors_cannot_hold_is_flagged_and_every_caller_says_so(tmp_path, capsys):
    """4J3C, f_max = 92.3 N: the equilibrium at (-0.05, 0.25) m needs 222 N on the red cable.
    The result names the cable, its tension and the limit; the CLI warns; a scenario refuses to
    start there; a pose within the limit is not flagged."""
    robot = xjoint.Robot.preset("4j3c-force")
    f_max = robot.parameters().f_max
    eq = robot.equilibrium({"x": -0.05, "y": 0.25}, f_min=10.0)
    assert eq.over_f_max is not None and eq.over_f_max.f_max == f_max
    assert eq.over_f_max.tension == eq.tensions.max() > f_max and eq.over_f_max.cable == int(eq.tensions.argmax())
    within = robot.equilibrium({"x": -0.25, "y": 0.25}, f_min=10.0)
    assert within.over_f_max is None and within.tensions.max() <= f_max
    from xjoint import cli, scenario
    assert cli.main(["equilibrium", "4j3c-force", "--x", "-0.05", "--y", "0.25"]) == 0
    err = capsys.readouterr().err
    assert "warning: cable red needs 222" in err and "f_max = 92.3 N" in err, err
    text = ('[robot]\npreset = "4j3c-force"\nstart = { x = -0.05, y = 0.25 }\n[controller]\nkind = "pctc"\n'
            '[trajectory]\nkind = "hold"\n')
    with pytest.raises(scenario.ScenarioError, match=r"robot.start: the equilibrium needs 222.\d N on cable red, above"):
        scenario.loads(text, origin="s.toml").run()


_STUDY = """name = "t"
robot = "2j2c"
[[parameters]]
name = "k_left"
values = [200.0, 400.0]
[metrics]
names = ["workspace_share"]
grid = 9
"""


def _top(line: str, text: str) -> str:
    """``text`` with a top-level ``line`` (before its first table)."""
    return text.replace('robot = "2j2c"', 'robot = "2j2c"\n' + line)


_LHS = _STUDY.replace('values = [200.0, 400.0]', 'low = 200.0\nhigh = 400.0') + '[sampling]\nmethod = "lhs"\nsamples = 4\n'


@pytest.mark.parametrize("text, field", [
    (_top('metrics = ["x"]', _STUDY.replace('[metrics]\nnames = ["workspace_share"]\ngrid = 9', '')),
     "metrics: expected a table"),
    (_STUDY.replace('robot = "2j2c"', 'robot = ["2j2c"]'), "robot:"),
    (_STUDY.replace('robot = "2j2c"', 'robot = 5'), "robot:"),
    (_STUDY + '[routings]\nname = "a"\n', "routings:"),
    (_top("parameters = 3", _STUDY.replace('[[parameters]]\nname = "k_left"\nvalues = [200.0, 400.0]\n', '')),
     "parameters: expected an array of tables"),
    (_LHS.replace("low = 200.0", 'low = "abc"'), "parameters[0].low:"),
    (_LHS.replace("low = 200.0", "low = 500.0"), "parameters[0]: low must be below high"),
    (_LHS.replace("samples = 4", "samples = 0"), "sampling.samples:"),
    (_LHS.replace("samples = 4", "samples = 1.5"), "sampling.samples:"),
    (_LHS.replace("high = 400.0", "high = inf"), "parameters[0].high:"),
    (_STUDY.replace("grid = 9", 'grid = "x"'), "metrics.grid:"),
    (_STUDY.replace("grid = 9", "grid = 2.5"), "metrics.grid:"),
    (_STUDY.replace("grid = 9", "grid = 9\nrange_deg = 0"), "metrics.range_deg:"),
    (_STUDY.replace("grid = 9", "grid = 9\nrange_deg = -90"), "metrics.range_deg:"),
    (_STUDY.replace("grid = 9", "grid = 9\nrange_deg = 1e6"), "metrics.range_deg:"),
    (_STUDY.replace("grid = 9", "grid = 9\nf_min = 80.0\nf_max = 60.0"), "metrics.f_min: must be below"),
    (_STUDY.replace("grid = 9", "grid = 9\nomega = -1.0"), "metrics.omega:"),
    (_STUDY.replace("values = [200.0, 400.0]", 'values = [200.0, 400.0]\nper_joint = "yes"'), "parameters[0].per_joint:"),
    (_STUDY.replace("values = [200.0, 400.0]", 'values = [200.0, "a"]'), "parameters[0].values[1]:"),
    (_STUDY + '[[parameters]]\nname = "k_left"\nvalues = [1.0]\n', "parameters[1].name: 'k_left' is given twice"),
    (_STUDY.replace('names = ["workspace_share"]', 'names = ["workspace_share", "workspace_share"]'),
     "metrics.names: 'workspace_share' is given twice"),
    (b"name = \"t\xff\"\n", "not UTF-8"),
])
def test_a_malformed_study_file_is_refused_at_load_by_its_field(tmp_path, capsys, text, field):
    """Each class of malformed study file found by the fuzzing: `xjoint study` exits 2 with the
    field's path in the message, before any design runs (not 70, "internal error")."""
    from xjoint import cli

    path = tmp_path / "s.toml"
    path.write_bytes(text if isinstance(text, bytes) else text.encode())
    assert cli.main(["study", str(path), "-o", str(tmp_path / "out")]) == 2
    err = capsys.readouterr().err
    assert field in err and "internal error" not in err, err
    assert not (tmp_path / "out").exists() or not any((tmp_path / "out").iterdir())


@pytest.mark.parametrize("argv, field", [
    (["study", "{study}", "--workers", "-1"], "workers: expected an integer >= 1"),
    (["optimize", "{lhs}", "--objective", "workspace_share:max", "--workers", "-2"], "workers: expected an integer >= 1"),
    (["optimize", "{lhs}", "--objective", "workspace_share:max", "--maxiter", "-1"], "maxiter: expected an integer >= 1"),
    (["optimize", "{lhs}", "--objective", "workspace_share:max", "--seed", "-1"], "seed: expected an integer >= 0"),
    (["study", "{study}", "--scheduler", "tcp://127.0.0.1:9"], "scheduler: cannot reach"),
])
def test_bad_cluster_options_are_refused_by_name_without_hanging(tmp_path, capsys, argv, field):
    """--workers -1 used to hang, an unreachable scheduler waited 30 s without a word."""
    from xjoint import cli

    (tmp_path / "s.toml").write_text(_STUDY)
    (tmp_path / "l.toml").write_text(_LHS)
    argv = [a.format(study=tmp_path / "s.toml", lhs=tmp_path / "l.toml") for a in argv] + ["-o", str(tmp_path / "out")]
    assert cli.main(argv) == 2
    err = capsys.readouterr().err
    assert field in err, err


def test_a_robot_file_that_is_not_a_path_or_not_a_regular_file_is_refused(tmp_path):
    """An integer was taken by open() for a file descriptor (read and closed); a FIFO blocked."""
    import os

    with pytest.raises(xjoint.XjointError, match="expected a path"):
        xjoint.Robot.from_toml(5)  # type: ignore[arg-type]
    fifo = tmp_path / "robot.toml"
    os.mkfifo(fifo)
    with pytest.raises(xjoint.XjointError, match="not a regular file"):
        xjoint.Robot.from_toml(fifo)
    from xjoint import scenario
    with pytest.raises(scenario.ScenarioError, match="not a regular file"):
        scenario.load(str(fifo))
    (tmp_path / "latin1.toml").write_bytes(b'[robot]\npreset = "2j2c\xe9"\n')
    with pytest.raises(scenario.ScenarioError, match="not UTF-8"):
        scenario.load(str(tmp_path / "latin1.toml"))


def test_command_line_numbers_and_files_of_the_wrong_kind_are_bad_input_not_internal_errors(tmp_path, capsys):
    """Non-numbers and non-finite numbers in options, a run viewed with outputs it does not
    have, a UTF-16 identification file: exit 2 naming the option or the file (they were
    exit 70, "internal error")."""
    from xjoint import cli

    run = tmp_path / "run"
    examples = pathlib.Path(__file__).resolve().parents[2] / "examples"
    assert cli.main(["simulate", str(examples / "seed001-fig8-2j2c.toml"), "-o", str(run)]) == 0
    csv = sorted(run.glob("*.csv"))[0]
    (tmp_path / "u16.csv").write_bytes(csv.read_text().encode("utf-16"))
    (tmp_path / "s.toml").write_text(_LHS)
    cases = [
        (["equilibrium", "2j2c", "--joint-deg", "0=abc"], "--joint-deg: expected I=DEG, got 'abc'"),
        (["equilibrium", "2j2c", "--x", "nan"], "--x: expected a finite number"),
        (["workspace", "3x-fully-actuated", "--force-box", "1,x", "--grid", "3"], "--force-box: expected numbers"),
        (["optimize", str(tmp_path / "s.toml"), "--objective", "workspace_share:max", "--constraint", "rest_pose_max_deg>=1e",
          "-o", str(tmp_path / "o")], "--constraint: expected METRIC>=VALUE"),
        (["view", str(csv), "--robot", "2j2c", "--outputs", "xyg", "-o", str(tmp_path / "v.html")], "outputs: 'xyg' names 3"),
        (["identify", "2j2c", str(tmp_path / "u16.csv")], "not UTF-8"),
    ]
    for argv, message in cases:
        try:
            code = cli.main(argv)
        except SystemExit as e:  # argparse's own refusal of an option's type: exit 2 too
            code = e.code
        err = capsys.readouterr().err
        assert code == 2 and message in err and "internal error" not in err, (argv, code, err)


def test_the_stability_command_counts_the_points_without_a_result_as_the_map_does(tmp_path, capsys):
    """`xjoint stability` printed every point without a result as "without a taut equilibrium",
    whatever the map's reason; it now gives the map's own counts by status."""
    from xjoint import cli

    assert cli.main(["stability", "4j3c-force", "--grid", "11", "-o", str(tmp_path)]) == 0
    out = capsys.readouterr().out
    data = np.load(next(tmp_path.glob("*.npz")))
    counts = np.bincount(data["status"].ravel(), minlength=len(xjoint.stability.STATUS_NAMES))
    without = int((~data["feasible"]).sum())
    assert f"({without} points without a result" in out, out
    for name, count in zip(xjoint.stability.STATUS_NAMES[1:], counts[1:]):
        assert (f"{count} {name}" in out) == (count > 0), (name, count, out)
