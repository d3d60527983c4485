"""Statics and tension distribution through the Python API."""

import numpy as np
import pytest

import xjoint
from xjoint.cli import main
from xjoint.papers.seed001 import REST_3J3C_PAPER_DEG, fmin_sweep_6j4c, rest_pose_3j3c_study

RNG = np.random.default_rng(3)


def test_rest_pose_is_a_stable_equilibrium():
    robot = xjoint.Robot.preset("3j3c-prototype")
    alpha = robot.rest_pose()
    assert alpha.shape == (3,)
    np.testing.assert_allclose(robot.static_residual(alpha, np.zeros(3)), 0.0, atol=1e-10)
    assert np.all(np.linalg.eigvalsh(robot.stiffness(alpha, np.zeros(3))) > 0)


def test_3j3c_rest_pose_beside_the_paper():
    study = rest_pose_3j3c_study()
    np.testing.assert_allclose(study["paper_deg"], REST_3J3C_PAPER_DEG)
    # the preset as stated does not give the paper's pose (documented in the report)
    assert np.abs(study["difference_deg"]).max() > 5.0
    # ... and two unstated parameters explain it
    ex = study["explanation"]
    assert ex["error_deg"] < 0.5
    assert 0.0 <= ex["base_lean_deg"] <= 6.0 and 0.04 <= ex["free_length_m"] <= 0.07


def test_equilibrium_targets_and_result_fields():
    robot = xjoint.Robot.preset("6j4c")
    eq = robot.equilibrium({"x": -0.26, "y": 0.36, "g": np.pi / 4}, f_min=10.0)
    np.testing.assert_allclose(robot.end_effector(eq.alpha), [-0.26, 0.36, np.pi / 4], atol=1e-12)
    assert eq.tensions[eq.min_cable] == pytest.approx(10.0, abs=1e-12)
    assert np.all(eq.tensions >= 10.0 - 1e-9)
    assert eq.residual < 1e-10 and eq.iterations > 0
    warm = robot.equilibrium({"x": -0.26, "y": 0.36, "g": np.pi / 4}, f_min=11.0, start=eq)
    assert warm.iterations < eq.iterations


def test_equilibrium_with_an_external_force():
    robot = xjoint.Robot.preset("4j3c-force")
    eq = robot.equilibrium({"x": -0.15, "y": 0.3}, f_min=10.0, f_ext=[3.0, 0.0])
    np.testing.assert_allclose(robot.static_residual(eq.alpha, eq.tensions, f_ext=[3.0, 0.0]), 0.0, atol=1e-9)
    free = robot.equilibrium({"x": -0.15, "y": 0.3}, f_min=10.0)
    assert not np.allclose(free.tensions, eq.tensions)


def test_joint_and_reduced_targets():
    robot = xjoint.Robot.preset("3j3c-prototype")
    a = robot.equilibrium({"alpha0": 0.2, "alpha2": -0.3}, f_min=10.0)
    b = robot.equilibrium({"reduced0": 0.2, "reduced1": -0.3}, f_min=10.0)
    np.testing.assert_allclose(a.alpha, b.alpha, atol=1e-10)
    with pytest.raises(ValueError, match="unknown key 'z'"):
        robot.equilibrium({"z": 1.0, "x": 0.0})
    with pytest.raises(xjoint.XjointError, match="needs n_cables - 1 = 2"):
        robot.equilibrium({"x": -0.05})
    with pytest.raises(xjoint.XjointError, match="no equilibrium"):
        robot.equilibrium({"x": -0.6, "y": 0.1})


def test_degenerate_equilibria_equal_angles_and_rank():
    robot = xjoint.Robot.preset("6j4c-degenerate")
    groups, T = robot.metamodules()
    assert groups == [[0, 1], [2, 3], [4, 5]]
    alpha_r = np.array([0.3, -0.4, 0.5])
    ee = robot.end_effector(T @ alpha_r)
    eq = robot.equilibrium({"x": ee[0], "y": ee[1], "g": ee[2]}, f_min=20.0)
    # the target may have several degenerate solutions; each has equal angles per metamodule
    for g in groups:
        np.testing.assert_allclose(eq.alpha[g], eq.alpha[g[0]], atol=1e-9)
    np.testing.assert_allclose(robot.end_effector(eq.alpha), ee, atol=1e-12)
    assert np.linalg.matrix_rank(robot.cable_matrix(eq.alpha), tol=1e-10) == robot.n_cables - 1


def test_projection_and_tda():
    robot = xjoint.Robot.preset("4j3c-force")
    for _ in range(20):
        alpha = RNG.uniform(-1, 1, 4)
        p = robot.projection(alpha)
        assert p.P.shape == (2, 4) and p.PZ.shape == (2, 3)
        assert np.all(p.n_pz > 0)
        np.testing.assert_allclose(p.PZ, p.P @ robot.cable_matrix(alpha), atol=1e-14)
        gamma = RNG.uniform(-2, 2, 2)
        lower = RNG.uniform(5, 15, 3)
        d = xjoint.distribute_tensions(p.PZ, gamma, lower=lower)
        np.testing.assert_allclose(p.PZ @ d.tensions, gamma, atol=1e-9)
        assert d.tensions[d.min_cable] == lower[d.min_cable]
        assert np.all(d.tensions >= lower - 1e-12)
        assert d.method == "closed-form"
        q = xjoint.distribute_tensions(p.PZ, gamma, lower=lower, upper=1e4, method="qp")
        np.testing.assert_allclose(q.tensions, d.tensions, rtol=1e-6)


def test_tda_bounds_are_reported():
    a = np.array([[0.03, -0.03, 0.0], [0.03, 0.0, -0.03]])
    with pytest.raises(xjoint.XjointError, match="upper bound"):
        xjoint.distribute_tensions(a, [3.0, -3.0], lower=10.0, upper=50.0)
    d = xjoint.distribute_tensions(a, [3.0, -3.0], lower=10.0, upper=50.0, saturate=True)
    assert d.saturated.any() and d.tensions.max() <= 50.0
    with pytest.raises(xjoint.XjointError, match="infeasible"):
        xjoint.distribute_tensions(np.array([[0.03, -0.03, 0.02, -0.01], [0, 0, 0.025, -0.025]]), [50.0, 0.0],
                                   lower=5.0, upper=80.0)


def test_6j4c_sweep_converges_and_z_loses_rank():
    sweep = fmin_sweep_6j4c(np.linspace(0, 1000, 21))
    change = np.abs(np.diff(sweep["alpha"], axis=0)).max(axis=1)
    assert change[-1] < change[0] / 5, "the angles converge as f_min grows"
    assert sweep["sigma_ratio"][-1] < sweep["sigma_ratio"][1] / 5, "Z tends to lose rank"
    assert np.all(np.abs(sweep["alpha"]) < np.pi / 2)


def test_cli_equilibrium_and_rest(capsys, tmp_path):
    out = tmp_path / "eq.png"
    assert main(["equilibrium", "6j4c", "--x", "-0.26", "--y", "0.36", "--gamma-deg", "45", "--f-min", "10",
                 "--plot", str(out)]) == 0
    text = capsys.readouterr().out
    assert "alpha = [" in text and "cable at f_min: green" in text and out.exists()
    assert main(["rest", "3j3c-prototype"]) == 0
    assert "0.421, 11.735, -45.572" in capsys.readouterr().out
    assert main(["equilibrium", "3j3c-prototype", "--joint-deg", "zero=3"]) == 2
    assert "expected I=DEG" in capsys.readouterr().err


def test_feasible_workspace_in_python_matches_the_equilibria():
    """The tension-feasible workspace through the API: its peak tensions are those of the
    equilibria, and a box of forces can only shrink it."""
    import xjoint

    robot = xjoint.Robot.preset("3j3c-prototype")
    axis = np.linspace(-60.0, 60.0, 5)
    free = xjoint.feasible_workspace(robot, axes=np.radians([axis, axis]), f_min=10.0, f_max=40.0)
    loaded = xjoint.feasible_workspace(robot, axes=np.radians([axis, axis]), f_min=10.0, f_max=40.0,
                                       forces=xjoint.box_forces(1.0, 1.0))
    assert free.kind == "tension-feasible" and free.alpha.shape == (5, 5, 3) and free.ee.shape == (5, 5, 3)
    assert np.all(free.feasible >= loaded.feasible) and loaded.share <= free.share
    eq = robot.equilibrium({"reduced0": np.radians(axis[1]), "reduced1": np.radians(axis[3])}, f_min=10.0)
    if free.feasible[1, 3]:
        assert free.max_tension[1, 3] == pytest.approx(eq.tensions.max(), abs=1e-6)
        np.testing.assert_allclose(free.alpha[1, 3], eq.alpha, atol=1e-8)
    full = xjoint.feasible_workspace(xjoint.Robot.preset("3x-fully-actuated"), axes=np.radians([np.linspace(-30, 30, 3)] * 3),
                                     f_min=2.0,
                                     f_max=60.0)
    assert full.kind == "wrench-feasible" and full.feasible.shape == (3, 3, 3) and full.area is None


def test_one_coordinate_under_two_names_and_crossed_bounds_are_refused():
    robot = xjoint.Robot.preset("4j3c-force")
    with pytest.raises(xjoint.XjointError, match="name the same coordinate"):
        robot.equilibrium({"x": -0.19, "g": 0.1, "gamma": 0.1})
    with pytest.raises(xjoint.XjointError, match="name the same coordinate"):
        robot.equilibrium({"alpha1": 0.1, "alpha01": 0.1})
    alpha = robot.rest_pose()
    with pytest.raises(xjoint.XjointError, match="upper bounds"):
        xjoint.distribute_tensions(np.array([[1.0, -1.0, 0.5], [0.0, 1.0, -1.0]]), [0.1, 0.2], lower=10.0, upper=5.0)
    with pytest.raises(xjoint.XjointError, match="can only pull"):
        robot.forward_dynamics(alpha, np.zeros(4), [-20.0, 15.0, 12.0])
