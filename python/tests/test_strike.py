"""Trajectory optimisation on the full dynamics (xjoint.strike): the collocated motion checked by an
independent RK4 integration of the core's forward dynamics, tension bounds, rest at both ends,
the strike faster than a quasi-static motion, the errors of infeasible requests, the closed-loop
runner against xjoint.simulate and the frozen-time linearisation against xjoint.linearize."""

from __future__ import annotations

import numpy as np
import pytest

import xjoint
from xjoint import strike, trajectory

pytest.importorskip("casadi")

START, TARGET = [-0.19, 0.34], [-0.22, 0.31]


@pytest.fixture(scope="module")
def robot() -> xjoint.Robot:
    return xjoint.Robot.preset("4j3c-force")


@pytest.fixture(scope="module")
def p2p(robot: xjoint.Robot) -> strike.Plan:
    return strike.min_time(robot, START, TARGET, nodes=8)


@pytest.fixture(scope="module")
def hit(robot: xjoint.Robot) -> strike.Plan:
    return strike.strike(robot, START, TARGET, nodes=(6, 6), duration_bounds=((0.05, 0.4), (0.05, 0.4)),
                         ipopt={"max_iter": 120})


def test_jacobian_of_the_core_dynamics(robot: xjoint.Robot) -> None:
    """Central differences: the tension columns are M^-1 Z (the accelerations are linear in the
    tensions), the state columns agree with a Richardson-extrapolated larger-step reference."""
    eq = robot.equilibrium({"x": START[0], "y": START[1]}, f_min=10.0)
    n = robot.n_joints
    z = np.concatenate([eq.alpha + 0.05, np.full(n, 0.7), eq.tensions + 3.0])

    def acc(v: np.ndarray) -> np.ndarray:
        return robot.forward_dynamics(v[:n], v[n:2 * n], v[2 * n:])

    J = strike._fd_jacobian(acc, z)
    exact = np.linalg.solve(robot.mass_matrix(z[:n]), robot.cable_matrix(z[:n]))
    np.testing.assert_allclose(J[:, 2 * n:], exact, rtol=1e-6, atol=1e-8 * np.abs(exact).max())
    j1, j2 = strike._fd_jacobian(acc, z, 1e-3), strike._fd_jacobian(acc, z, 5e-4)
    reference = (4 * j2 - j1) / 3
    scale = np.abs(reference[:, :2 * n]).max()
    assert np.abs(J[:, :2 * n] - reference[:, :2 * n]).max() < 1e-5 * scale


def test_min_time_satisfies_the_dynamics_bounds_and_rest(robot: xjoint.Robot, p2p: strike.Plan) -> None:
    lo, hi = robot.parameters().f_min, robot.parameters().f_max
    assert hi is not None
    assert p2p.tensions.min() >= lo - 1e-6 and p2p.tensions.max() <= hi + 1e-6
    eq = robot.equilibrium({"x": START[0], "y": START[1]}, f_min=lo)
    np.testing.assert_allclose(p2p.alpha[0], eq.alpha, atol=1e-12)
    assert np.abs(p2p.alpha_dot[0]).max() == 0.0 and np.abs(p2p.alpha_dot[-1]).max() == 0.0
    assert np.abs(p2p.alpha_ddot[0]).max() < 1e-6 and np.abs(p2p.alpha_ddot[-1]).max() < 1e-4
    np.testing.assert_allclose(p2p.ee[-1, :2], TARGET, atol=1e-6)
    assert 0.02 < p2p.duration < 5.0
    # The independent check: RK4 (0.2 ms steps) of the core's dynamics with the planned tensions
    # from each node lands near the next node. Hermite-Simpson on 8 intervals of this stiff robot
    # (an open-loop mode near -1000 1/s) is accurate to about a milliradian, not to rounding.
    err = strike.rk4_check(p2p)
    excursion = np.abs(p2p.alpha - p2p.alpha[0]).max()
    speed = np.abs(p2p.alpha_dot).max()
    assert err[:, 0].max() < 0.05 * excursion, err
    assert err[:, 1].max() < 0.1 * speed, err
    # a wrong plan fails the same check: the tensions of another interval
    shifted = strike.Plan(**{**p2p.__dict__, "tensions": p2p.tensions[::-1]})
    assert strike.rk4_check(shifted)[:, 1].max() > 3 * err[:, 1].max()


def test_strike_beats_a_quasi_static_motion(robot: xjoint.Robot, hit: strike.Plan) -> None:
    lo, hi = robot.parameters().f_min, robot.parameters().f_max
    assert hit.hit is not None and hit.tensions.min() >= lo - 1e-6 and hit.tensions.max() <= hi + 1e-6
    np.testing.assert_allclose(hit.ee[hit.hit, :2], TARGET, atol=1e-6)
    assert np.abs(hit.alpha_dot[0]).max() == 0.0 and np.abs(hit.alpha_dot[-1]).max() == 0.0
    assert np.abs(hit.alpha_ddot[-1]).max() < 1e-4
    # the quasi-static motion along the same segment, a cycloid over the plan's own hit time:
    # its peak speed is 2 L / T, and zero at the target
    length = float(np.linalg.norm(np.subtract(TARGET, START)))
    assert hit.hit_speed > 2 * length / hit.phase_ends[0]
    err = strike.rk4_check(hit)
    assert err[:, 0].max() < 0.05 * np.abs(hit.alpha - hit.alpha[0]).max()


def test_infeasible_requests_name_the_binding_constraint(robot: xjoint.Robot) -> None:
    with pytest.raises(xjoint.XjointError, match="binding constraint is tensions within") as e:
        strike.min_time(robot, START, TARGET, t_max=40.0, nodes=4)
    assert e.value.field == "min_time"
    with pytest.raises(xjoint.XjointError, match="binding constraint is") as e:
        strike.min_time(robot, START, TARGET, nodes=4, duration_bounds=(0.002, 0.004), ipopt={"max_iter": 150})
    assert "no feasible motion found" in str(e.value)


def test_track_reproduces_simulate(robot: xjoint.Robot) -> None:
    """The closed-loop runner of a plan is xjoint.simulate's loop: the same rows on a cycloid."""
    eq = robot.equilibrium({"x": START[0], "y": START[1]}, f_min=10.0)
    p0 = robot.end_effector(eq.alpha)[:2]
    tr = trajectory.cycloidal(p0, p0 + [-0.03, -0.03], 0.2)
    run = xjoint.simulate(robot, xjoint.Pctc(robot, outputs="xy", omega=12.0, f_max=92.3), tr, duration=0.25,
                          alpha0=eq.alpha)

    class _Cycloid:
        alpha = eq.alpha[None]
        duration = 0.0

        @staticmethod
        def reference(outputs: str):  # type: ignore[no-untyped-def]
            return lambda t: tuple(np.asarray(v) for v in tr(t))

    mine = strike.track(robot, xjoint.Pctc(robot, outputs="xy", omega=12.0, f_max=92.3), _Cycloid, duration=0.25)  # type: ignore[arg-type]
    rows = len(run.t)
    np.testing.assert_allclose(mine.alpha[:rows], run.alpha, atol=1e-12)
    np.testing.assert_allclose(mine.tensions[:rows], run.tensions, atol=1e-9)


def test_frozen_time_poles_at_rest_match_linearize(robot: xjoint.Robot, p2p: strike.Plan) -> None:
    ctrl = xjoint.Pctc(robot, outputs="xy", omega=12.0, f_max=92.3)
    run = strike.track(robot, ctrl, p2p, duration=0.02)
    t, real = strike.frozen_time_poles(robot, ctrl, run, p2p, every=10)
    assert t[0] == 0.0
    eq = robot.equilibrium({"x": START[0], "y": START[1]}, f_min=10.0)
    at_rest = np.linalg.eigvals(xjoint.linearize(robot, xjoint.Pctc(robot, outputs="xy", omega=12.0, f_max=92.3), eq).A)
    assert abs(real[0] - at_rest.real.max()) < 1e-3


def test_plan_interpolation(p2p: strike.Plan) -> None:
    a, v, _ = p2p.state(p2p.t)
    np.testing.assert_allclose(a, p2p.alpha, atol=1e-12)
    np.testing.assert_allclose(v, p2p.alpha_dot, atol=1e-12)
    np.testing.assert_allclose(p2p.tension(p2p.t[::2]), p2p.tensions[::2], atol=1e-9)
    q, qd, _ = p2p.reference("xy")(p2p.duration + 1.0)
    np.testing.assert_allclose(q, p2p.ee[-1, :2], atol=1e-12)
    assert np.abs(qd).max() < 1e-12


def test_the_cli_plans_a_minimum_time_motion_as_the_api_does(tmp_path, robot: xjoint.Robot,  # type: ignore[no-untyped-def]
                                                              p2p: strike.Plan) -> None:
    import json

    from xjoint.cli import main

    out = tmp_path / "p2p"
    assert main(["plan", "min-time", "4j3c-force", "--start=-0.19,0.34", "--goal=-0.22,0.31", "--nodes", "8",
                 "-o", str(out)]) == 0
    summary = json.loads((out / "summary.json").read_text())
    assert summary["kind"] == "min-time" and summary["duration"] == pytest.approx(p2p.duration, rel=1e-9)
    table = np.loadtxt(out / "plan.csv", delimiter=",", skiprows=1)
    assert table.shape[0] == len(p2p.t)
    assert main(["plan", "strike", "4j3c-force", "--start=-0.19", "--target=-0.22,0.31",
                 "-o", str(tmp_path / "bad")]) == 2


def test_a_sampled_trajectory_follows_its_samples(robot: xjoint.Robot) -> None:
    """trajectory.sampled through samples of a cycloid every 5 ms reproduces the cycloid between
    them (quintic Hermite interpolation), and xjoint.simulate on it runs the cycloid's run."""
    eq = robot.equilibrium({"x": START[0], "y": START[1]}, f_min=10.0)
    p0 = robot.end_effector(eq.alpha)[:2]
    tr = trajectory.cycloidal(p0, p0 + [-0.03, -0.03], 0.2)
    times = np.linspace(0.0, 0.2, 41)
    sampled = trajectory.sampled(times, *tr(times))
    assert sampled.duration == pytest.approx(0.2, abs=1e-15)
    fine = np.linspace(0.0, 0.3, 3001)
    for mine, exact, scale in zip(sampled(fine), tr(fine), (1.0, 1.0, 1.0), strict=True):
        assert np.abs(mine - exact).max() < 1e-6 * scale * max(1.0, np.abs(exact).max())
    ctrl = xjoint.Pctc(robot, outputs="xy", omega=12.0, f_max=92.3)
    a = xjoint.simulate(robot, ctrl, tr, duration=0.25, alpha0=eq.alpha)
    b = xjoint.simulate(robot, ctrl, sampled, duration=0.25, alpha0=eq.alpha)
    assert np.abs(a.ee - b.ee).max() < 1e-8 and np.abs(a.tensions - b.tensions).max() < 1e-4  # measured 8.6e-10 m, 3.6e-6 N
    with pytest.raises(xjoint.XjointError, match="samples.q"):
        trajectory.sampled(times, np.zeros((41, 3)), np.zeros((41, 2)), np.zeros((41, 2)))
    with pytest.raises(xjoint.XjointError, match="increase strictly"):
        trajectory.sampled(np.r_[0.0, times[2:], 0.1], *tr(times))


def test_a_plan_runs_in_simulate_as_in_track(robot: xjoint.Robot, p2p: strike.Plan) -> None:
    """Plan.trajectory in xjoint.simulate (which takes every plant option) and strike.track's own
    loop: the same run on the rigid plant; and with elastic cables (seed 003 Table 2's order) the run
    still ends near the target (the plant options reach the plan's run)."""
    ctrl = xjoint.Pctc(robot, outputs="xy", omega=12.0, f_max=92.3)
    mine = strike.track(robot, ctrl, p2p)
    run = xjoint.simulate(robot, ctrl, p2p.trajectory("xy"), duration=p2p.duration + 0.2, alpha0=p2p.alpha[0])
    rows = min(len(run.t), len(mine.t))
    assert rows >= len(mine.t) - 1 and run.stopped is None  # the two loops round the last period apart
    assert np.abs(run.ee[:rows, :2] - mine.ee[:rows, :2]).max() < 1e-6
    assert np.abs(run.tensions[:rows] - mine.tensions[:rows]).max() < 1e-2
    elastic = xjoint.simulate(robot, ctrl, p2p.trajectory("xy"), duration=p2p.duration + 0.2, alpha0=p2p.alpha[0],
                              substeps=50,
                              plant=xjoint.PlantOptions(cables="elastic", k=[5000.0] * 3, lambda_=[100.0] * 3,
                                                        c_a=[3000.0] * 3))
    assert elastic.stopped is None and not np.allclose(elastic.ee, run.ee, atol=1e-9)
    assert np.linalg.norm(elastic.ee[-1, :2] - np.asarray(TARGET)) < 5e-3
    with pytest.raises(xjoint.XjointError, match="sample_period"):
        p2p.trajectory("xy", sample_period=0.0)
