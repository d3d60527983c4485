"""The time-optimal path parameterisation (xjoint.time_optimal, TOPP-RA in the core) against
toppra 0.6.10 on three paths of the 3-X robot (seed 003), toppra fed only by xjoint's public
inverse dynamics and cable matrix (``xjoint.plan.toppra_reference``: the tension zonotope's facets
built in NumPy, independently of the core's, and given to toppra as F tau <= g). Every grid
point's tensions are then checked by an independent tension distribution (scipy's linprog)."""

from __future__ import annotations

import json

import numpy as np
import pytest
from scipy.optimize import linprog

import xjoint
from xjoint.plan import JointPath

toppra = pytest.importorskip("toppra")

ROBOT = xjoint.Robot.preset("3x-fully-actuated")
T_MIN, T_MAX = 2.0, 60.0
N_GRID = 1000


def toppra_duration(path: JointPath, velocity_limit: float | None = None) -> float | None:
    """toppra's optimal duration on the same grid and constraints (collocation, as the core)."""
    out = xjoint.plan.toppra_reference(ROBOT, path, t_min=T_MIN, t_max=T_MAX, velocity_limit=velocity_limit)
    return None if out is None else out[1]


def task_line_path(n: int) -> JointPath:
    """The end effector on a straight line (x, y, gamma linear in s) between the poses of two
    joint configurations, converted to joint space by Newton's method on the pose (the robot has
    3 joints for 3 outputs): q(s), q' = J^-1 x', q'' = -J^-1 (J_dot q') (x'' = 0)."""
    qa, qb = np.array([0.15, -0.1, 0.2]), np.array([-0.2, 0.2, -0.1])
    xa, xb = ROBOT.end_effector(qa), ROBOT.end_effector(qb)
    s = np.linspace(0.0, 1.0, n)
    q, q_s, q_ss = np.zeros((n, 3)), np.zeros((n, 3)), np.zeros((n, 3))
    guess = qa.copy()
    for i, si in enumerate(s):
        target = xa + si * (xb - xa)
        for _ in range(20):
            err = target - ROBOT.end_effector(guess)
            if np.abs(err).max() < 1e-13:
                break
            guess = guess + np.linalg.solve(ROBOT.jacobian(guess, "xyg"), err)
        j = ROBOT.jacobian(guess, "xyg")
        q[i] = guess
        q_s[i] = np.linalg.solve(j, xb - xa)
        q_ss[i] = np.linalg.solve(j, -ROBOT.jacobian_dot_times(guess, q_s[i], "xyg"))
    assert np.abs(ROBOT.end_effector(q[-1]) - xb).max() < 1e-10
    return JointPath.given(s, q, q_s, q_ss)


PATHS = {
    "joint line": lambda: JointPath.from_waypoints([[0.2, -0.1, 0.15], [-0.25, 0.2, -0.2]], N_GRID),
    "curved joint path": lambda: JointPath.from_waypoints(
        [[0.0, 0.0, 0.0], [0.3, -0.2, 0.1], [0.1, 0.25, -0.2], [-0.2, 0.1, 0.2]], N_GRID),
    "task-space line": lambda: task_line_path(N_GRID),
}


def independent_tda_margin(z: np.ndarray, tau: np.ndarray) -> float:
    """The largest d with Z t = tau, T_MIN + d <= t <= T_MAX - d (linprog); >= 0 when tensions
    within the bounds exist, its negative the least violation of the bounds otherwise."""
    m = z.shape[1]
    # variables (t, d): max d s.t. Z t = tau, -t + d <= -T_MIN, t + d <= T_MAX
    a_ub = np.block([[-np.eye(m), np.ones((m, 1))], [np.eye(m), np.ones((m, 1))]])
    b_ub = np.concatenate([np.full(m, -T_MIN), np.full(m, T_MAX)])
    res = linprog(np.r_[np.zeros(m), -1.0], A_ub=a_ub, b_ub=b_ub, A_eq=np.c_[z, np.zeros(3)], b_eq=tau,
                  bounds=[(None, None)] * (m + 1), method="highs")
    assert res.status == 0, res.message
    return -res.fun


@pytest.mark.parametrize("name", list(PATHS))
def test_duration_matches_toppra_and_tensions_hold(name: str) -> None:
    path = PATHS[name]()
    plan = xjoint.time_optimal(ROBOT, path, t_min=T_MIN, t_max=T_MAX)
    reference = toppra_duration(path)
    assert reference is not None
    assert abs(plan.duration - reference) <= 0.005 * reference, f"{name}: {plan.duration} s vs toppra {reference} s"
    # rest to rest, increasing time stamps summing to the duration
    assert plan.s_dot[0] == 0.0 and plan.s_dot[-1] == 0.0
    assert np.all(np.diff(plan.t) > 0.0) and plan.t[-1] == plan.duration
    np.testing.assert_allclose(plan.q_dot, path.q_s * plan.s_dot[:, None], atol=1e-12)
    # every grid point: the returned tensions within bounds and giving the motion's forces, and an
    # independent distribution of the inverse dynamics finds tensions within the bounds
    margins = []
    for i in range(len(plan.s)):
        z = ROBOT.cable_matrix(plan.q[i])
        tau = ROBOT.inverse_dynamics(plan.q[i], plan.q_dot[i], plan.q_ddot[i])
        t = plan.tensions[i]
        assert np.all(t >= T_MIN) and np.all(t <= T_MAX), f"{name} point {i}: {t}"
        np.testing.assert_allclose(z @ t, tau, atol=1e-6 * (1.0 + np.abs(tau).max()))
        margins.append(independent_tda_margin(z, tau))
    # time-optimal: the bounds are reached (margin ~0) and never exceeded beyond rounding
    assert min(margins) > -1e-6, f"{name}: linprog needs the bounds violated by {-min(margins)} N"
    assert np.median(margins) < 1e-3, f"{name}: median margin {np.median(margins)} N: not at the limits"


def test_velocity_limits_match_toppra() -> None:
    path = PATHS["curved joint path"]()
    plan = xjoint.time_optimal(ROBOT, path, t_min=T_MIN, t_max=T_MAX, velocity_limit=2.0)
    reference = toppra_duration(path, velocity_limit=2.0)
    assert reference is not None
    assert abs(plan.duration - reference) <= 0.005 * reference
    assert np.abs(plan.q_dot).max() <= 2.0 * (1 + 1e-9)
    assert plan.duration > xjoint.time_optimal(ROBOT, path, t_min=T_MIN, t_max=T_MAX).duration * 1.05


def test_a_fifth_cable_parallel_to_another_matches_toppra() -> None:
    # the 3-X robot with the green cable doubled: parallel generators (pairs that repeat a normal,
    # a dependent pair) and two degrees of redundancy (the tensions from the QP distribution)
    text = xjoint.preset_toml("3x-fully-actuated")
    text = text[: text.index("[elasticity]")].replace("16.18]", "16.18, 16.18]")  # f_s, one per cable
    green2 = '[[cables]]\nname = "green2"\nroute = ["left", "left", "left"]\n\n'
    text = text.replace("[actuation]", green2 + "[actuation]")
    robot = xjoint.Robot.from_toml_string(text)
    assert robot.n_cables == 5
    path = PATHS["joint line"]()
    plan = xjoint.time_optimal(robot, path, t_min=T_MIN, t_max=T_MAX)
    out = xjoint.plan.toppra_reference(robot, path, t_min=T_MIN, t_max=T_MAX)
    assert out is not None
    reference = out[1]
    assert abs(plan.duration - reference) <= 0.005 * reference, f"{plan.duration} s vs toppra {reference} s"
    for i in range(0, len(plan.s), 10):
        t = plan.tensions[i]
        assert np.all(t >= T_MIN) and np.all(t <= T_MAX), f"point {i}: {t}"
        tau = robot.inverse_dynamics(plan.q[i], plan.q_dot[i], plan.q_ddot[i])
        np.testing.assert_allclose(robot.cable_matrix(plan.q[i]) @ t, tau, atol=1e-6 * (1.0 + np.abs(tau).max()))


def test_the_spline_is_scipys_natural_spline_as_toppra_uses_it() -> None:
    waypoints = np.array([[0.0, 0.0, 0.0], [0.3, -0.2, 0.1], [0.1, 0.25, -0.2], [-0.2, 0.1, 0.2]])
    knots = np.array([0.0, 0.2, 0.7, 1.5])
    path = JointPath.from_waypoints(waypoints, 301, knots=knots)
    spline = toppra.SplineInterpolator(knots, waypoints, bc_type="natural")
    for order, ours in enumerate([path.q, path.q_s, path.q_ss]):
        np.testing.assert_allclose(ours, spline(path.s, order), atol=1e-11)


def test_an_infeasible_path_names_the_grid_points_and_the_binding_cables() -> None:
    path = JointPath.from_waypoints([[0.0, 0.0, 0.0], [0.5, 0.5, 0.5]], 101)
    with pytest.raises(xjoint.XjointError) as info:
        xjoint.time_optimal(ROBOT, path, t_min=T_MIN, t_max=5.0)
    assert info.value.field == "path"
    reason = info.value.reason
    assert "even at rest at grid points" in reason and "tension facet" in reason and "at t_max" in reason, reason
    # toppra agrees that it is infeasible
    assert xjoint.plan.toppra_reference(ROBOT, path, t_min=T_MIN, t_max=5.0) is None


def test_bad_inputs_are_named() -> None:
    with pytest.raises(xjoint.XjointError, match="joint 1 reaches"):
        xjoint.time_optimal(ROBOT, [[0.0, 0.0, 0.0], [0.1, 3.0, 0.0]], t_max=T_MAX, grid=11)
    with pytest.raises(xjoint.XjointError) as info:
        xjoint.time_optimal(ROBOT, [[0.0, 0.0, 0.0], [0.1, 0.1, 0.0]], grid=11)
    assert info.value.field == "t_max"  # the preset has no f_max
    with pytest.raises(xjoint.XjointError) as info:
        xjoint.time_optimal(ROBOT, [[0.0, 0.0, 0.0], [0.1, 0.1, 0.0]], t_max=[60.0, 60.0], grid=11)
    assert info.value.field == "t_max"
    with pytest.raises(xjoint.XjointError) as info:
        xjoint.time_optimal(ROBOT, [[0.0, 0.0], [0.1, 0.1]], t_max=T_MAX, grid=11)
    assert info.value.field == "path.q" and "rows of 3 values" in info.value.reason
    with pytest.raises(xjoint.XjointError) as info:
        xjoint.time_optimal(ROBOT, [[0.0, 0.0, 0.0], [0.1, 0.1, 0.0]], t_max=T_MAX, velocity_limit=-1.0, grid=11)
    assert info.value.field == "velocity_limit[0]"
    result = xjoint.time_optimal(ROBOT, [[0.0, 0.0, 0.0], [0.1, 0.1, 0.0]], t_max=T_MAX, grid=11)
    with pytest.raises(AttributeError):
        result.duration = 0.0  # type: ignore[misc]


def test_the_cli_writes_the_plan_that_the_api_gives_and_the_player_reads_it(tmp_path) -> None:  # type: ignore[no-untyped-def]
    from xjoint.cli import main
    from xjoint.view import Track

    out = tmp_path / "plan"
    waypoints = "0,0,0;17,-11,14"
    assert main(["plan", "path", "3x-fully-actuated", "--waypoints-deg", waypoints, "--t-min", "2", "--t-max", "60",
                 "--grid", "300", "-o", str(out)]) == 0
    summary = json.loads((out / "summary.json").read_text())
    api = xjoint.time_optimal(ROBOT, np.radians([[0, 0, 0], [17, -11, 14]]), t_min=T_MIN, t_max=T_MAX, grid=300)
    assert summary["duration"] == api.duration and summary["kind"] == "time-optimal path"
    track = Track.read_csv(str(out / "plan.csv"), ROBOT)
    np.testing.assert_allclose(track.t, api.t, rtol=1e-9, atol=1e-12)
    np.testing.assert_allclose(track.alpha, api.q, rtol=1e-9, atol=1e-12)
    assert track.tensions.shape == (300, 4) and track.tensions.min() >= T_MIN and track.tensions.max() <= T_MAX
    assert (out / "plan.png").stat().st_size > 1000
    # bad input: named, exit 2
    for argv in (["--waypoints-deg", "0,0,0"], ["--waypoints-deg", "0,0,0;1,2"], ["--waypoints-deg", "0,0;1,2"],
                 ["--waypoints-deg", "0,0,0;1,x,2"], ["--waypoints-deg", "0,0,0;90,0,0", "--t-max", "3"]):
        assert main(["plan", "path", "3x-fully-actuated", *argv, "-o", str(tmp_path / "bad")]) == 2, argv


def test_the_strike_time_metric_is_the_time_optimal_duration_of_the_motions_first_leg() -> None:
    from xjoint import study

    settings = {**study.DEFAULT_SETTINGS, "f_min": T_MIN, "f_max": T_MAX, "motion": [-0.1, -0.05, 5.0],
                "motion_start_deg": [10.0, 10.0, 10.0]}
    value = study.METRICS["strike_time"](ROBOT, settings, {})
    # by hand: the same start, the equilibrium at the target, the same TOPP
    start, reference = study.motion_reference(ROBOT, settings)
    q1 = reference(settings["motion_duration"])[0]
    goal = ROBOT.equilibrium(dict(zip("xyg", q1)), f_min=T_MIN, start=start.alpha)
    np.testing.assert_allclose(ROBOT.end_effector(goal.alpha), q1, atol=1e-9)
    plan = xjoint.time_optimal(ROBOT, [start.alpha, goal.alpha], t_min=T_MIN, t_max=T_MAX, grid=400)
    assert value == plan.duration and 0.0 < value < 1.0
    # stronger motors strike faster
    faster = study.METRICS["strike_time"](ROBOT, {**settings, "f_max": 2 * T_MAX}, {})
    assert faster < value
    # an underactuated design: named
    with pytest.raises(study.StudyError, match="strike_time.*not fully actuated"):
        study.METRICS["strike_time"](xjoint.Robot.preset("4j3c-force"), settings, {})
