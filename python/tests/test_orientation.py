"""The 4J4C orientation robot (seed 000 §VII's extra tendon): its routing, the wall scenario
(PHFMC on x, PCTC's law on y and gamma) and the stability on the wall."""

import os
import re

import numpy as np
import pytest

import xjoint
from xjoint import scenario
from xjoint.report import orientation

HERE = os.path.dirname(__file__)
SCENARIO = os.path.join(HERE, "..", "..", "examples", orientation.SCENARIO)


@pytest.fixture(scope="module")
def robot():
    return xjoint.Robot.preset("4j4c-orientation")


@pytest.fixture(scope="module")
def run():
    runs = scenario.load(SCENARIO).run()
    assert len(runs) == 1 and runs[0].result.stopped is None
    return runs[0]


def test_gamma_row_of_the_jacobian_against_finite_differences(robot):
    rng = np.random.default_rng(3)
    for _ in range(5):
        alpha = rng.uniform(-0.8, 0.8, robot.n_joints)
        J = robot.jacobian(alpha, "xyg")
        h = 1e-6
        fd = np.array([(robot.end_effector(alpha + h * e)[2] - robot.end_effector(alpha - h * e)[2]) / (2 * h)
                       for e in np.eye(robot.n_joints)])
        assert np.allclose(J[2], fd, atol=1e-8)
        # each X-joint turns its top bar by its own angle: gamma is their sum
        assert np.isclose(robot.end_effector(alpha)[2], alpha.sum(), atol=1e-12)


def test_routing_controls_x_y_gamma_where_the_alternative_cannot(robot):
    mine = orientation.routing_check(robot, points=5)
    assert mine.equilibria == mine.points
    assert mine.rank3 == mine.positive == mine.preload_within == mine.equilibria
    assert mine.regular == mine.equilibria
    other = orientation.routing_check(orientation.alternative_robot(), points=5)
    assert other.equilibria < mine.equilibria, "fewer equilibria with tensions >= f_min"
    assert other.preload_within < other.equilibria, "somewhere its preload alone needs more than f_max"
    assert other.smallest_share < 0.25 * mine.smallest_share


def test_wall_run_holds_the_force_and_tracks_y_and_gamma(run):
    m = orientation.push_metrics(run, "xyg", "x", 3.0)
    assert m.window[1] - m.window[0] > 5.0, "most of the push is in the window"
    assert m.force_error < 0.05, f"force within 5 % after settling: {m.force_error:.3f}"
    assert m.tracking_error["y"] < 1e-3
    assert np.degrees(m.tracking_error["g"]) < 1.0
    assert np.ptp(run.result.q_d[:, 2]) > np.radians(15.0), "gamma turns during the push"
    f_max = run.robot.parameters().f_max
    assert 10.0 - 1e-9 <= m.tension_range[0] and m.tension_range[1] <= f_max
    # the wall's force balances the measured one on average (no bias from the filter or the noise)
    r = run.result
    window = (r.t >= m.window[0]) & (r.t <= m.window[1])
    assert abs(r.f_measured[window, 0].mean() - r.f_ext[window, 0].mean()) < 0.02


def test_wall_map_cells_are_the_linearisations_at_their_equilibria(robot):
    phfmc = xjoint.Phfmc(robot, outputs="xyg", force_outputs="x", omega=12.0, kp_force=0.1, ki_force=10.0,
                         f_desired=[3.0])
    ys = np.linspace(0.34, 0.37, 4)
    gammas = np.radians(np.linspace(45.0, 65.0, 4))
    m = orientation.wall_map(robot, phfmc, -0.20, 3.0, ys, gammas)
    assert m.feasible.sum() >= 4 and m.held.any()
    checked = 0
    for i, j in zip(*np.nonzero(m.feasible)):
        target = {"x": -0.20, "y": ys[i], "g": gammas[j]}
        eq = robot.equilibrium(target, f_ext=[3.0, 0.0])  # cold start, not the map's warm start
        assert np.allclose(eq.alpha, m.alpha[i, j], atol=1e-7)
        assert np.allclose(robot.end_effector(eq.alpha), [-0.20, ys[i], gammas[j]], atol=1e-9)
        lin = xjoint.linearize(robot, phfmc, eq, contact="x")
        assert np.isclose(m.max_real[i, j], lin.max_real, rtol=1e-6, atol=1e-9)
        assert np.isclose(lin.max_real, np.linalg.eigvals(lin.A).real.max(), rtol=1e-6, atol=1e-9)  # NumPy's eigenvalues
        assert m.over_f_max[i, j] == (eq.tensions.max() > robot.parameters().f_max)
        checked += 1
    assert checked == m.feasible.sum()
    # a cell without equilibrium has none from a cold start either
    for i, j in zip(*np.nonzero(~m.feasible)):
        with pytest.raises(xjoint.XjointError):
            robot.equilibrium({"x": -0.20, "y": ys[i], "g": gammas[j]}, f_ext=[3.0, 0.0])


def test_next_to_sign_change_marks_the_cells_a_zero_level_crosses():
    v = np.array([[1.0, 2.0, -1.0, -2.0],
                  [1.0, 1.0, 1.0, np.nan]])
    near = orientation.next_to_sign_change(v)
    # row 0: 2 | -1 crosses; column 2: -1 over 1 crosses; NaN crosses nothing
    expected = np.array([[False, True, True, False],
                         [False, False, True, False]])
    assert np.array_equal(near, expected)
    assert not orientation.next_to_sign_change(np.ones((3, 3, 3))).any()


def test_the_quick_section_writes_its_figures_and_the_runs_numbers(tmp_path, run):
    body = orientation.orientation_section(str(tmp_path), quick=True, runs=[run])  # the run of the fixture, drawn here
    for name in ("orientation-run.png", "orientation-wall-map.png", "orientation-wall-map.svg",
                 "orientation-pctc-map.png"):
        assert (tmp_path / name).stat().st_size > 1000, name
        assert f"src='{name}'" in body or name.endswith(".svg")
    assert body.startswith("<section id='orientation'>") and body.endswith("</section>")
    # the numbers printed are the run's (the scenario is deterministic: its noise is seeded)
    m = orientation.push_metrics(run, "xyg", "x", 3.0)
    assert f"{100 * m.force_error:.1f} % / {100 * m.force_error_measured:.1f} % of 3 N" in body
    assert f"y: {m.tracking_error['y'] * 1e3:.2f} mm, gamma: {np.degrees(m.tracking_error['g']):.2f} deg" in body
    assert f"{m.tension_range[0]:.1f} to {m.tension_range[1]:.1f} N" in body
    # the routing table: every grid point of the chosen routing has an equilibrium, the alternative not
    assert "<th>4j4c-orientation</th><td>125 of 125</td>" in body
    assert not re.search(r"\bnan\b", body, re.IGNORECASE), "no NaN printed"
    # the PCTC map's shares as printed, from the map rebuilt here; det(J_c) = det(J_q T) at
    # alpha = T alpha_R (the maps' singularity curve, at the grid's reduced angles)
    pctc = xjoint.Pctc(run.robot, outputs="xyg", omega=12.0)
    axis = np.radians(np.linspace(-40.0, 40.0, 9))
    pm = xjoint.stability_map(run.robot, pctc, axes=[np.radians([-20.0, 0.0, 20.0]), axis, axis])
    assert f"{100 * pm.unstable_share:.1f} % of the feasible points unstable" in body
    unstable = pm.feasible & (pm.stable == 0.0)
    near = orientation.next_to_sign_change(pm.det_jc)
    assert f"{int(np.sum(unstable & near))} of the {int(unstable.sum())} unstable points" in body
    _, T = run.robot.metamodules()
    for idx in list(zip(*np.nonzero(unstable)))[:5]:
        alpha = T @ np.array([pm.axes[k][i] for k, i in enumerate(idx)])
        assert np.isclose(np.linalg.det(run.robot.jacobian(alpha, "xyg") @ T), pm.det_jc[idx], rtol=1e-8, atol=1e-14)
