"""The optimiser of design studies on a real Dask LocalCluster with two worker processes: its
best is at least as good as a brute-force grid of the same range; constraints hold at the
returned best; a restarted optimisation evaluates nothing stored; failing designs and a worker
killed mid-optimisation do not stop it or change its result."""

import math
import os
import signal
import threading
import time

import dask
import numpy as np
import pytest

from xjoint import study
from xjoint.optimize import changes_of, optimize, score

pytest.importorskip("distributed")
from distributed import Client, LocalCluster  # noqa: E402

# Both Dask modules run in one pytest-xdist worker, one after the other (in file order): each starts
# a LocalCluster of two processes, and test_optimize was seen to stall in a process where
# test_study's cluster ran first (optimize first, as in a serial run, passes).
pytestmark = pytest.mark.xdist_group("dask-clusters")

# 2J2C with the left springs in [200, 800]: the rest pose is straight (0 deg) only at
# k_left = 400 = k_right, and bends more on either side (22 deg at both ends); the workspace
# share on a 7-point axis is a step function (0.71 on [200, 234) and [344, 410), else 0.57 or 0.43)
METRICS = ["rest_pose_max_deg", "workspace_share"]
SETTINGS = {"grid": 7, "f_max": 60.0}


def _study(low: float = 200.0, high: float = 800.0) -> study.Study:
    return study.Study(robot="2j2c", parameters=[study.Parameter("k_left", low=low, high=high)], metrics=METRICS,
                       settings=SETTINGS, name="springs")


@pytest.fixture(scope="module")
def cluster():
    with LocalCluster(n_workers=2, threads_per_worker=1, processes=True, dashboard_address=":0") as c:
        yield c


@pytest.fixture(scope="module")
def brute():
    """Every metric at 61 points of [200, 800] (every 10 N/m), evaluated serially here."""
    s = _study()
    return [study.evaluate_design(s.base(), {"k_left": float(k)}, METRICS, s.settings) for k in np.linspace(200, 800, 61)]


def _stored_once(out: str, result) -> None:
    """The output holds one row per design, each evaluated design of the run among them."""
    keys = [r["design"] for r in study.read_results(out)]
    assert len(keys) == len(set(keys)), "a design was stored twice"
    assert {r["design"] for r in result.history} <= set(keys)


def test_the_best_is_at_least_as_good_as_a_brute_force_grid(cluster, brute, tmp_path):
    out = str(tmp_path / "out")
    lowest = min(r["rest_pose_max_deg"] for r in brute)  # 0 at k_left = 400, a point of the grid
    r = optimize(_study(), ("rest_pose_max_deg", "min"), output=out, scheduler=cluster.scheduler_address,
                 maxiter=15, popsize=10)
    # the unique optimum: within 1 N/m of k_left = 400 and 0.1 deg of the grid's best
    assert abs(r.x[0] - 400.0) < 1.0 and r.parameters == {"k_left": r.x[0]}
    assert r.value <= lowest + 0.1 and r.best["rest_pose_max_deg"] == r.value and r.best["error"] is None
    assert r.evaluated == len(r.history) == len(study.read_results(out)) and r.reused == 0
    assert 0 < r.evaluated <= r.nfev <= 16 * 10
    assert r.best in r.history and all(row["rest_pose_max_deg"] >= r.value for row in r.history)
    assert r.dashboard and r.dashboard.startswith("http")
    _stored_once(out, r)
    # a step function, maximised: the grid's best step (the optimiser ties it or finds a better one)
    widest = max(row["workspace_share"] for row in brute)
    w = optimize(_study(), ("workspace_share", "max"), output=str(tmp_path / "share"), scheduler=cluster.scheduler_address,
                 maxiter=4, popsize=8)
    assert w.value >= widest and w.value == max(row["workspace_share"] for row in w.history)


def test_constraints_hold_at_the_returned_best(cluster, brute, tmp_path):
    # the straightest rest pose bent at least 10 deg with a workspace share <= 0.6: the
    # unconstrained optimum (k_left = 400: 0 deg, share 0.71) violates both
    constraints = [("rest_pose_max_deg", ">=", 10.0), ("workspace_share", "<=", 0.6)]
    feasible = [row for row in brute if row["rest_pose_max_deg"] >= 10.0 and row["workspace_share"] <= 0.6]
    grid_best = min(row["rest_pose_max_deg"] for row in feasible)  # 10.09 at k_left = 550
    r = optimize(_study(), ("rest_pose_max_deg", "min"), constraints=constraints, output=str(tmp_path / "out"),
                 scheduler=cluster.scheduler_address, maxiter=15, popsize=10)
    assert r.best["rest_pose_max_deg"] >= 10.0 and r.best["workspace_share"] <= 0.6
    assert r.value <= grid_best
    # the constraints mattered: the optimiser met designs better for the objective alone
    assert any(row["rest_pose_max_deg"] < 10.0 for row in r.history)
    assert any(row["workspace_share"] > 0.6 for row in r.history)
    kept = [row for row in r.history if score(row, ("rest_pose_max_deg", "min"), constraints) < math.inf]
    assert r.value == min(row["rest_pose_max_deg"] for row in kept)


def test_a_restarted_optimisation_evaluates_nothing_stored(cluster, tmp_path, capsys):
    out = str(tmp_path / "out")
    kwargs = dict(output=out, scheduler=cluster.scheduler_address, popsize=6, seed=3)
    # an optimisation stopped after 3 generations, then continued to 6
    first = optimize(_study(), ("rest_pose_max_deg", "min"), maxiter=3, **kwargs)
    assert first.evaluated == len(first.history) > 0 and first.reused == 0
    second = optimize(_study(), ("rest_pose_max_deg", "min"), maxiter=6, **kwargs)
    assert [r["design"] for r in second.history[:len(first.history)]] == [r["design"] for r in first.history]
    assert second.reused == first.evaluated and second.evaluated == len(second.history) - len(first.history) > 0
    assert len(study.read_results(out)) == first.evaluated + second.evaluated
    # the same again: every design is read, none evaluated, the same result
    third = optimize(_study(), ("rest_pose_max_deg", "min"), maxiter=6, progress=True, **kwargs)
    assert third.evaluated == 0 and third.reused == len(second.history)
    printed = capsys.readouterr().out
    assert f"{len(second.history)} stored; dashboard {third.dashboard}" in printed
    assert f"generation 7: 0 designs evaluated, {len(second.history)} stored, best rest_pose_max_deg {third.value:.6g}" in printed
    assert [r["design"] for r in third.history] == [r["design"] for r in second.history]
    assert third.x == second.x and third.value == second.value
    _stored_once(out, third)
    # another seed searches elsewhere: new designs, none of the stored ones evaluated again
    other = optimize(_study(), ("rest_pose_max_deg", "min"), maxiter=2, **{**kwargs, "seed": 4})
    assert other.evaluated > 0
    _stored_once(out, other)


def test_failing_designs_score_inf_and_do_not_stop_the_optimisation(tmp_path):
    # k_left < 0 is an invalid robot: a third of the range fails; a cluster of its own (workers=2)
    out = str(tmp_path / "out")
    r = optimize(_study(-400.0, 800.0), ("rest_pose_max_deg", "min"), output=out, workers=2, maxiter=15, popsize=10)
    failed = [row for row in r.history if row["error"] is not None]
    assert failed and all("springs.k_left" in row["error"] and "must be >= 0" in row["error"] for row in failed)
    assert all(row["rest_pose_max_deg"] is None for row in failed)
    assert all(score(row, ("rest_pose_max_deg", "min")) == math.inf for row in failed)
    assert abs(r.x[0] - 400.0) < 1.0 and r.best["error"] is None
    stored = {row["design"]: row for row in study.read_results(out)}
    assert all(stored[row["design"]]["error"] == row["error"] for row in failed)  # stored with their message
    # every design failing: no best, no crash
    none = optimize(_study(-400.0, -100.0), ("rest_pose_max_deg", "min"), output=str(tmp_path / "none"), workers=2,
                    maxiter=2, popsize=4)
    assert none.best is None and none.x is None and none.value is None and none.parameters is None
    assert none.evaluated == len(none.history) > 0 and all(row["error"] for row in none.history)


def _executing(dask_worker) -> int:
    return len(dask_worker.state.executing)


def test_a_worker_killed_mid_optimisation_changes_nothing(cluster, tmp_path, monkeypatch):
    # 3J3C degenerate on a 161 x 161 grid: about 0.3 s a design
    s = study.Study(robot="3j3c-degenerate", parameters=[study.Parameter("k_left", low=150.0, high=700.0)],
                    metrics=["workspace_share"], settings={"grid": 161, "f_max": 60.0})
    kwargs = dict(maxiter=2, popsize=6, seed=1, batch=1)
    reference = optimize(s, ("workspace_share", "max"), output=str(tmp_path / "reference"),
                         scheduler=cluster.scheduler_address, **kwargs)
    out = str(tmp_path / "out")
    os.makedirs(out)
    submitted: list[str] = []
    submit = Client.submit

    def recording_submit(self, *args, **kw):
        submitted.append(kw["key"])
        return submit(self, *args, **kw)

    monkeypatch.setattr(Client, "submit", recording_submit)
    killed: list[int] = []
    # no retry by the scheduler: the task running on the killed worker comes back as KilledWorker
    with dask.config.set({"distributed.scheduler.allowed-failures": 0}), \
            LocalCluster(n_workers=2, threads_per_worker=1, processes=True, dashboard_address=":0") as c, \
            Client(c) as client:
        (address, pid), = list(client.run(os.getpid).items())[:1]

        def kill_one_while_it_evaluates_a_design() -> None:
            deadline = time.time() + 60.0
            while time.time() < deadline and not (any(f.endswith(".parquet") for f in os.listdir(out))
                                                  and client.run(_executing, workers=[address])[address] > 0):
                time.sleep(0.005)
            os.kill(pid, signal.SIGKILL)
            killed.append(sum(f.endswith(".parquet") for f in os.listdir(out)))  # designs stored at the kill

        killer = threading.Thread(target=kill_one_while_it_evaluates_a_design)
        killer.start()
        result = optimize(s, ("workspace_share", "max"), output=out, scheduler=c.scheduler_address, **kwargs)
        killer.join()
    assert killed and 1 <= killed[0] < reference.evaluated, f"the worker was killed mid-optimisation ({killed} stored then)"
    resubmitted = [k for k in submitted if k.count("-") == 2]  # design-<hash>-<retry>
    assert resubmitted, "the design lost with the worker was submitted again"
    assert result.evaluated == reference.evaluated == len(study.read_results(out))
    assert [r["design"] for r in result.history] == [r["design"] for r in reference.history]
    assert [r["workspace_share"] for r in result.history] == [r["workspace_share"] for r in reference.history]
    assert result.x == reference.x and result.value == reference.value


def test_the_decision_variables_and_the_arguments():
    # a per-joint range is one variable given to every joint, as Study.designs writes it; a
    # single value is held
    ranged = study.Study(robot="2j2c", parameters=[study.Parameter("k_left", low=200.0, high=800.0, per_joint=True),
                                                  study.Parameter("f_max", values=[70.0])], metrics=METRICS)
    gridded = study.Study(robot="2j2c", parameters=[study.Parameter("k_left", values=[300.0], per_joint=True),
                                                   study.Parameter("f_max", values=[70.0])], metrics=METRICS)
    assert changes_of(ranged, [300.0]) == gridded.designs()[0] == {"k_left": [300.0, 300.0], "f_max": 70.0}
    row = study.evaluate_design(ranged.base(), changes_of(ranged, [300.0]), METRICS, ranged.settings)
    assert row["error"] is None
    assert row["design"] == study.design_key(gridded.base(), gridded.designs()[0], METRICS, gridded.settings)
    # scores: a failure, a missing or non-finite metric, a violated constraint: +inf; "max" negates
    good = {"error": None, "rest_pose_max_deg": 5.0, "workspace_share": 0.5}
    assert score(good, ("rest_pose_max_deg", "min")) == 5.0 and score(good, ("workspace_share", "max")) == -0.5
    assert score({**good, "error": "XjointError: no"}, ("rest_pose_max_deg", "min")) == math.inf
    assert score({**good, "workspace_share": None}, ("rest_pose_max_deg", "min"), [("workspace_share", ">=", 0.1)]) == math.inf
    assert score({**good, "rest_pose_max_deg": math.nan}, ("rest_pose_max_deg", "min")) == math.inf
    assert score(good, ("rest_pose_max_deg", "min"), [("workspace_share", ">=", 0.6)]) == math.inf
    assert score(good, ("rest_pose_max_deg", "min"), [("workspace_share", "<=", 0.5)]) == 5.0
    cases = [(("speed", "min"), (), "objective: 'speed' is not a metric"),
             (("workspace_share", "up"), (), "objective: expected 'min' or 'max'"),
             (("workspace_share", "max"), [("speed", ">=", 1.0)], "constraints\\[0\\]: 'speed'"),
             (("workspace_share", "max"), [("workspace_share", ">", 1.0)], "constraints\\[0\\]: expected '>=' or '<='")]
    for objective, constraints, message in cases:
        with pytest.raises(study.StudyError, match=message):
            optimize(_study(), objective, constraints=constraints, output="unused")
    with pytest.raises(study.StudyError, match="parameters\\[0\\] \\(k_left\\): the optimiser needs a range"):
        optimize(study.Study(robot="2j2c", parameters=[study.Parameter("k_left", values=[1.0, 2.0])], metrics=METRICS),
                 ("workspace_share", "max"), output="unused")
