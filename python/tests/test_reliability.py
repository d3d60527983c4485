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
