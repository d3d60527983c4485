"""Design studies on a real Dask LocalCluster with two worker processes: the results equal a
serial run of the same designs; a failing design is a row with its message; a study
restarted on its output evaluates nothing stored; a worker killed mid-study loses no design."""

import os
import signal
import threading
import time

import pytest

from xjoint import study

pytest.importorskip("distributed")
from distributed import Client, LocalCluster  # noqa: E402

# Both Dask modules run in one pytest-xdist worker, one after the other (in file order): each starts
# a LocalCluster of two processes, and test_optimize was seen to stall in a process where
# test_study's cluster ran first (optimize first, as in a serial run, passes).
pytestmark = pytest.mark.xdist_group("dask-clusters")


def _study(values: list[float], grid: int = 15) -> study.Study:
    # 2J2C: a one-axis map per design, a fraction of a second each
    return study.Study(robot="2j2c", parameters=[study.Parameter("k_left", values=values)],
                       metrics=["workspace_share", "pctc_unstable_share"], settings={"grid": grid, "f_max": 60.0, "outputs": "x"},
                       name="springs")


def _by_design(rows: list[dict]) -> dict[str, dict]:
    return {r["design"]: {k: v for k, v in r.items() if k != "seconds"} for r in rows}


@pytest.fixture(scope="module")
def cluster():
    with LocalCluster(n_workers=2, threads_per_worker=1, processes=True, dashboard_address=":0") as c:
        yield c


def test_a_study_on_the_cluster_equals_a_serial_run_and_keeps_failures(cluster, tmp_path):
    s = _study([200.0, 400.0, -50.0, 600.0])  # k_left < 0 is an invalid robot
    result = study.run(s, str(tmp_path / "out"), scheduler=cluster.scheduler_address)
    assert result.evaluated == 4 and len(result.rows) == 4
    serial = [study.evaluate_design(s.base(), d, s.metrics, s.settings) for d in s.designs()]
    assert _by_design(result.rows) == _by_design(serial)
    failed = [r for r in result.rows if r["error"] is not None]
    assert len(failed) == 1 and "springs.k_left" in failed[0]["error"] and "must be >= 0" in failed[0]["error"]
    assert failed[0]["workspace_share"] is None
    good = [r for r in result.rows if r["error"] is None]
    assert all(0.0 < r["workspace_share"] <= 1.0 and 0.0 <= r["pctc_unstable_share"] <= 1.0 for r in good)


def test_a_restarted_study_evaluates_nothing_stored(cluster, tmp_path):
    out = str(tmp_path / "out")
    first = study.run(_study([200.0, 400.0]), out, scheduler=cluster.scheduler_address)
    assert first.evaluated == 2
    # the same study again: nothing to do; a larger one: only its new designs
    assert study.run(_study([200.0, 400.0]), out, scheduler=cluster.scheduler_address).evaluated == 0
    bigger = study.run(_study([200.0, 400.0, 800.0]), out, scheduler=cluster.scheduler_address)
    assert bigger.evaluated == 1 and len(bigger.rows) == 3
    # other metric settings are other designs
    assert study.run(_study([200.0], grid=9), out, scheduler=cluster.scheduler_address).evaluated == 1


def test_a_worker_killed_mid_study_loses_no_design(tmp_path):
    # 3J3C degenerate on an 81 x 81 grid: about 0.2 s a design, 12 designs on two workers
    s = study.Study(robot="3j3c-degenerate", parameters=[study.Parameter("k_left", values=[150.0 + 50.0 * k for k in range(12)])],
                    metrics=["workspace_share", "pctc_unstable_share"], settings={"grid": 81, "f_max": 60.0})
    out = str(tmp_path / "out")
    killed: list[int] = []
    with LocalCluster(n_workers=2, threads_per_worker=1, processes=True, dashboard_address=":0") as c, \
            Client(c) as client:
        pids = list(client.run(os.getpid).values())

        def kill_one_after_the_first_result() -> None:
            deadline = time.time() + 60.0
            while time.time() < deadline and not any(f.endswith(".parquet") for f in os.listdir(out)):
                time.sleep(0.01)
            os.kill(pids[0], signal.SIGKILL)
            killed.append(sum(f.endswith(".parquet") for f in os.listdir(out)))  # designs stored at the kill

        os.makedirs(out)
        killer = threading.Thread(target=kill_one_after_the_first_result)
        killer.start()
        result = study.run(s, out, scheduler=c.scheduler_address, batch=1)
        killer.join()
    assert killed and 1 <= killed[0] < 12, f"the worker was killed mid-study ({killed} designs stored then)"
    assert result.evaluated == 12 and len(result.rows) == 12
    serial = [study.evaluate_design(s.base(), d, s.metrics, s.settings) for d in s.designs()]
    assert _by_design(result.rows) == _by_design(serial)


def test_study_files_and_errors(tmp_path):
    path = tmp_path / "s.toml"
    path.write_text('robot = "2j2c"\n[[parameters]]\nname = "k_left"\nlow = 200.0\nhigh = 600.0\n'
                    '[metrics]\nnames = ["rest_pose_max_deg"]\n[sampling]\nmethod = "sobol"\nsamples = 4\n')
    s = study.load(str(path))
    designs = s.designs()
    assert len(designs) == 4 and all(200.0 <= d["k_left"] <= 600.0 for d in designs)
    with pytest.raises(study.StudyError, match="parameters\\[0\\].name: 'spring'"):
        study.Study(robot="2j2c", parameters=[study.Parameter("spring", values=[1.0])], metrics=["workspace_share"])
    with pytest.raises(study.StudyError, match="metrics.names: unknown 'speed'"):
        study.Study(robot="2j2c", parameters=[], metrics=["speed"])
    rows = [{"design": "a", "x": 1.0, "y": 1.0, "error": None}, {"design": "b", "x": 2.0, "y": 0.5, "error": None},
            {"design": "c", "x": 0.5, "y": 0.5, "error": None}]
    assert [r["design"] for r in study.pareto_front(rows, {"x": "max", "y": "max"})] == ["a", "b"]


def test_the_study_command_runs_an_example(tmp_path, capsys):
    from xjoint.cli import main

    example = os.path.join(os.path.dirname(__file__), "..", "..", "examples", "studies", "seed001-3j3c-springs.toml")
    small = tmp_path / "small.toml"
    small.write_text(open(example).read().replace("count = 4", "count = 2").replace("grid = 41", "grid = 11"))
    assert main(["study", str(small), "-o", str(tmp_path / "out"), "--workers", "2"]) == 0
    assert "4 designs stored" in capsys.readouterr().out
    rows = study.read_results(str(tmp_path / "out"))
    assert len(rows) == 4 and all(r["error"] is None for r in rows)


EXAMPLES = os.path.join(os.path.dirname(__file__), "..", "..", "examples", "studies")


def test_routing_studies_from_their_files(cluster, tmp_path):
    import json

    import numpy as np

    import xjoint

    routing = study.load(os.path.join(EXAMPLES, "seed003-10j4c-routing.toml"))
    designs = routing.designs()
    # three strategies x the 15 splits of 10 joints into 3 metamodules of >= 2 joints (C(6, 2))
    assert len(designs) == 45 and len({json.dumps(d, sort_keys=True) for d in designs}) == 45
    assert {d["routing"]["strategy"] for d in designs} == set(xjoint.routing_strategies())
    assert all(sum(d["routing"]["split"]) == 10 and min(d["routing"]["split"]) >= 2 for d in designs)
    # the base file's own routing is the hybrid 3-3-4 design: same robot, same key
    base = routing.base()
    hybrid = study.build_design(routing.base(), {"routing": {"strategy": "hybrid", "split": [3, 3, 4]}})
    assert [c.route for c in hybrid.cables] == [c.route for c in base.cables]
    cables = study.load(os.path.join(EXAMPLES, "seed003-3x-cables.toml"))
    counts = sorted({len(d["routing"]["cables"]) for d in cables.designs()})
    assert counts == [3, 4, 5, 6] and len(cables.designs()) == 8
    # a few designs of each on the cluster, small grids: rows equal the serial evaluation
    import dataclasses

    small = dataclasses.replace(routing, routings=routing.routings[::11], settings={**routing.settings, "grid": 3})
    run = study.run(small, str(tmp_path / "routing"), scheduler=cluster.scheduler_address)
    assert run.evaluated == len(small.designs()) == 5
    serial = [study.evaluate_design(small.base(), d, small.metrics, small.settings) for d in small.designs()]
    assert _by_design(run.rows) == _by_design(serial)
    for row in run.rows:
        assert row["workspace_share"] is not None and 0.0 <= row["workspace_share"] <= 1.0
        assert row["pctc_unstable_share"] is not None
        # a motion that failed names its metric; the other metrics of the row are kept
        if row["motion_max_tension"] is None:
            assert "motion_max_tension: " in row["error"]
    # the wrench-feasible share grows (weakly) with the cables added to the 3-X robot
    shares = {}
    for d in cables.designs():
        robot = study.build_design(cables.base(), d)
        assert robot.workspace_kind() == "wrench-feasible"
        row = study.evaluate_design(cables.base(), d, cables.metrics, {**cables.settings, "grid": 5})
        shares[(robot.n_cables, d["f_max"])] = row["workspace_share"]
    for f_max in (60.0, 100.0):
        assert shares[(3, f_max)] == 0.0 < shares[(4, f_max)]
        assert shares[(4, f_max)] <= shares[(5, f_max)] + 1e-12
    assert np.all([shares[(n, 60.0)] <= shares[(n, 100.0)] for n in (3, 4, 5, 6)])


def test_the_motion_metric_follows_a_pctc_run():
    import numpy as np

    from xjoint import Pctc, Robot, simulate

    robot = Robot.preset("3j3c-prototype")
    settings = {**study.DEFAULT_SETTINGS, "motion": [0.1, -0.05, 0.0], "motion_start_deg": [35.0, -30.0]}
    row = study.evaluate_design(robot, {}, ["motion_max_tension", "motion_max_error"], settings)
    assert row["error"] is None
    # the same run by hand: the start equilibrium, the out-and-back quintic, PCTC within the motors' bounds
    start, reference = study.motion_reference(robot, settings)
    assert np.allclose(np.degrees([start.alpha[0], start.alpha[2]]), [35.0, -30.0])
    q0 = reference(0.0)[0]
    assert np.allclose(reference(1.0)[0] - q0, [0.1 * 0.36, -0.05 * 0.36], atol=0.02)  # the neck is about 0.36 m
    end = reference.duration
    assert np.allclose(reference(end)[0], q0)
    run = simulate(robot, Pctc(robot, outputs="xy", omega=10.0, f_min=10.0, f_max=92.3), reference,
                   duration=reference.duration + 0.5, alpha0=start.alpha)
    assert run.stopped is None
    assert row["motion_max_tension"] == run.cable_tensions.max() <= 92.3
    assert row["motion_max_error"] == np.abs(run.ee[:, :2] - run.q_d).max()
    # a start the robot cannot hold fails the motion metrics alone, with the reason
    bad = study.evaluate_design(robot, {}, ["motion_max_tension", "workspace_share"],
                                {**settings, "motion_start_deg": [85.0, 85.0], "grid": 3})
    assert bad["motion_max_tension"] is None and bad["workspace_share"] is not None
    assert bad["error"].startswith("motion_max_tension: ")


def test_bad_routings_are_named():
    with pytest.raises(study.StudyError, match=r"routings\[0\]"):
        study.Study(robot="2j2c", parameters=[], metrics=["workspace_share"], routings=[{"strategy": "hybrid"}])
    with pytest.raises(study.StudyError, match=r"routing.strategies\[1\]"):
        study.generated_routings(["hybrid", "zigzag"], 4, 2)
    # a split the base robot's per-joint lists do not fit is a failed row, with the field named
    row = study.evaluate_design(study.Robot.preset("3x-fully-actuated"),
                                {"routing": {"strategy": "hybrid", "split": [2, 2]}}, ["workspace_share"], study.DEFAULT_SETTINGS)
    assert row["workspace_share"] is None and "k_left" in row["error"]


def test_a_design_split_across_the_workers_gives_the_whole_maps(cluster, tmp_path):
    # one design with 2-D maps (3J3C: two reduced angles), its maps cut into 3 pieces of rows
    s = study.Study(robot="3j3c-prototype", parameters=[study.Parameter("f_v", values=[0.1, 0.2])],
                    metrics=["pctc_unstable_share", "ctc_unstable_share", "workspace_share", "workspace_area"],
                    settings={"grid": 13, "range_deg": 60.0})
    whole = study.run(s, str(tmp_path / "whole"), scheduler=cluster.scheduler_address)
    with Client(cluster.scheduler_address) as client:
        client.get_task_stream()  # start recording
        split = study.run(s, str(tmp_path / "split"), scheduler=cluster.scheduler_address, chunks=3)
        stream = client.get_task_stream()
    assert _by_design(split.rows) == _by_design(whole.rows)
    assert all(r["error"] is None and r["workspace_area"] > 0 for r in split.rows)
    pieces = [t for t in stream if "piece" in t["key"]]
    # 2 designs x (2 stability maps + 1 workspace) x 3 pieces, on both workers
    assert len(pieces) == 18, [t["key"] for t in stream]
    assert len({t["worker"] for t in pieces}) == 2
    # serially (outside a task) the pieces run here, with the same values
    row = study.evaluate_design(s.base(), {"f_v": 0.1}, s.metrics, s.settings, chunks=4)
    stored = [r for r in whole.rows if r["parameters"] == row["parameters"]][0]
    assert {m: row[m] for m in s.metrics} == {m: stored[m] for m in s.metrics}
    with pytest.raises(study.StudyError, match="chunks"):
        study.run(s, str(tmp_path / "bad"), scheduler=cluster.scheduler_address, chunks=0)


def test_the_optimize_command(tmp_path, capsys):
    from xjoint.cli import main

    path = tmp_path / "opt.toml"
    path.write_text('robot = "2j2c"\n[[parameters]]\nname = "k_left"\nlow = 200.0\nhigh = 800.0\n'
                    '[metrics]\nnames = ["rest_pose_max_deg", "workspace_share"]\ngrid = 7\nf_max = 60.0\n')
    args = ["optimize", str(path), "--objective", "rest_pose_max_deg:min", "--constraint", "workspace_share>=0.1",
            "-o", str(tmp_path / "out"), "--workers", "2", "--maxiter", "3", "--popsize", "4"]
    assert main(args) == 0
    out = capsys.readouterr().out
    assert "best rest_pose_max_deg = " in out and "k_left" in out
    assert main([*args[:3], "rest_pose_max_deg:lowest", *args[4:]]) == 2
    assert "--objective" in capsys.readouterr().err


def test_the_number_of_joints_as_a_design_parameter(tmp_path):
    # chains of 4 and 6 joints, hybrid routings of two metamodules; per-joint springs follow the count
    path = tmp_path / "joints.toml"
    path.write_text('robot = "3j3c-prototype"\n[routing]\nstrategies = ["hybrid"]\ngroups = 2\nmin_size = 2\njoints = [4, 6]\n'
                    '[[parameters]]\nname = "k_left"\nvalues = [600.0]\nper_joint = true\n'
                    '[metrics]\nnames = ["workspace_share"]\ngrid = 5\n')
    s = study.load(str(path))
    designs = s.designs()
    assert [d["routing"]["split"] for d in designs] == [[2, 2], [2, 4], [3, 3], [4, 2]]
    assert [len(d["k_left"]) for d in designs] == [4, 6, 6, 6]
    rows = [study.evaluate_design(s.base(), d, s.metrics, s.settings) for d in designs]
    # the 3J3C prototype's k_right and diagonal-bar masses are per joint (3 values): the rows say which list does not fit
    assert all(r["workspace_share"] is None and "(one per joint), got 3" in r["error"] for r in rows), [r["error"] for r in rows]
    more = {"left_diagonal_mass": 0.026, "right_diagonal_mass": 0.026}
    fixed = [study.evaluate_design(s.base(), {**d, **more, "k_right": d["k_left"]}, s.metrics, s.settings) for d in designs]
    assert all(r["error"] is None and 0.0 < r["workspace_share"] <= 1.0 for r in fixed), [r["error"] for r in fixed]
    robots = [study.build_design(s.base(), {**d, **more, "k_right": d["k_left"]}) for d in designs]
    assert [r.n_joints for r in robots] == [4, 6, 6, 6]


def test_the_designs_travel_as_robots_not_toml(cluster, tmp_path, monkeypatch):
    """24 designs on the cluster: the workers parse no robot TOML (each task gets the base robot
    pickled as its validated description), and the client parses it a fixed number of times, not
    once per design. Counted by the core's hook (_native._toml_parses) in every process."""
    from xjoint import _native

    s = _study(list(range(200, 680, 20)), grid=9)  # 24 designs
    assert len(s.designs()) == 24
    client = Client(cluster.scheduler_address)
    try:
        before_workers = client.run(_native._toml_parses)
        before_client = _native._toml_parses()
        result = study.run(s, str(tmp_path / "out"), scheduler=cluster.scheduler_address)
        after_workers = client.run(_native._toml_parses)
        after_client = _native._toml_parses()
    finally:
        client.close()
    assert result.evaluated == 24 and all(r["error"] is None for r in result.rows)
    worker_parses = sum(after_workers[w] - before_workers.get(w, 0) for w in after_workers)
    assert worker_parses == 0, f"{worker_parses} TOML parses on the workers for 24 designs"
    # the client reads the base preset a few times (Study.base, designs), never per design
    assert after_client - before_client <= 4, after_client - before_client


_INTERRUPTED_STUDY = """name = "interrupted"
robot = "2j2c"
[[parameters]]
name = "k_left"
values = [{values}]
[metrics]
names = ["workspace_share", "pctc_unstable_share"]
grid = 121
f_max = 60.0
outputs = "x"
"""


@pytest.mark.parametrize("stop", [signal.SIGINT, signal.SIGTERM])
def test_a_study_stopped_keeps_every_design_it_reported_and_resumes(tmp_path, stop):
    """`xjoint study` stopped by Ctrl-C (SIGINT to the process group, as a terminal sends it) or
    SIGTERM after some designs are reported done: each of them is on disk, the message says how
    many and how to resume, with no traceback; the same command again evaluates only the others."""
    import subprocess
    import sys

    values = [100.0 + 25.0 * k for k in range(16)]
    path = tmp_path / "interrupted.toml"
    path.write_text(_INTERRUPTED_STUDY.format(values=", ".join(map(str, values))))
    out = tmp_path / "out"
    command = [sys.executable, "-m", "xjoint.cli", "study", str(path), "-o", str(out), "--workers", "1"]
    # SIGINT as a terminal leaves it (a pytest-xdist worker ignores it, and children inherit that)
    proc = subprocess.Popen(command, stdout=subprocess.PIPE, stderr=subprocess.PIPE, start_new_session=True,
                            preexec_fn=lambda: signal.signal(signal.SIGINT, signal.SIG_DFL))
    seen, reported = b"", 0
    deadline = time.time() + 120.0
    while reported < 3 and time.time() < deadline and proc.poll() is None:
        seen += os.read(proc.stdout.fileno(), 4096)
        counts = [int(c.split(b"/")[0]) for c in seen.replace(b"\n", b"\r").split(b"\r") if c.endswith(b"designs")
                  and c.split(b"/")[0].isdigit()]
        reported = max(counts, default=0)
    assert 3 <= reported < len(values), f"the study did not report 3 designs done in time: {seen!r}"
    if stop == signal.SIGINT:
        os.killpg(proc.pid, signal.SIGINT)
    else:
        proc.send_signal(signal.SIGTERM)
    rest, err = proc.communicate(timeout=60)
    err_text = err.decode()
    assert proc.returncode == 130, err_text
    assert "Traceback" not in err_text, err_text
    stored = study.read_results(str(out))
    assert len(stored) >= reported and len({r["design"] for r in stored}) == len(stored)
    assert f"{len(stored)} of {len(values)} designs are stored in {out}" in err_text, err_text
    # the same command again: only the designs not stored, and no design twice
    again = subprocess.run(command, capture_output=True, text=True, timeout=300)
    assert again.returncode == 0, again.stderr
    assert f"({len(values) - len(stored)} evaluated now" in again.stdout, again.stdout
    rows = study.read_results(str(out))
    assert len(rows) == len(values) == len({r["design"] for r in rows})


def test_results_as_a_flat_table_one_column_per_parameter(tmp_path):
    s = study.Study(robot="2j2c", parameters=[study.Parameter("k_left", values=[200.0, 400.0], per_joint=True),
                                             study.Parameter("k_right", values=[300.0])],
                    metrics=["workspace_share"], settings={"grid": 11, "f_max": 60.0, "outputs": "x"}, name="flat")
    out = tmp_path / "out"
    out.mkdir()
    rows = [study.evaluate_design(s.base(), d, s.metrics, s.settings) for d in s.designs()]
    study._write_part(str(out), rows, s.metrics)
    table = study.results_table(str(out))
    n = study.build_design(s.base(), s.designs()[0]).n_joints
    columns = ["design", *(f"k_left[{i}]" for i in range(n)), "k_right", "workspace_share", "error", "seconds"]
    assert table.column_names == columns, table.column_names
    frame = table.to_pylist()
    assert sorted(r["k_left[0]"] for r in frame) == [200.0, 400.0] and all(r["k_right"] == 300.0 for r in frame)
    by_design = {r["design"]: r for r in rows}
    assert all(r["workspace_share"] == by_design[r["design"]]["workspace_share"] for r in frame)
    assert study.results_table(str(tmp_path / "none")).num_rows == 0
