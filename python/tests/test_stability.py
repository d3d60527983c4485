"""Closed-loop linearisation through the Python API."""

import numpy as np

import xjoint
from xjoint.report_stability import PAPER_2J2C_DEG, sweep_2j2c, unstable_interval


def _eq(robot, deg):
    a = np.radians([deg, deg])
    return robot.equilibrium({"x": robot.end_effector(a)[0]}, f_min=10.0, start=a)


def test_ctc_has_the_designed_poles_and_the_paper_instability():
    robot = xjoint.Robot.preset("2j2c")
    model = xjoint.linearize(robot, xjoint.TaskCtc(robot, outputs="x", omega=10.0), _eq(robot, 20.0))
    assert model.A.shape == (5, 5) and model.stable
    assert np.sum(np.abs(model.poles + 10.0) < 0.05) == 3
    assert not xjoint.linearize(robot, xjoint.TaskCtc(robot, outputs="x"), _eq(robot, 60.0)).stable
    assert xjoint.linearize(robot, xjoint.Pctc(robot, outputs="x"), _eq(robot, 60.0)).stable
    assert not xjoint.linearize(robot, xjoint.Pctc(robot, outputs="x"), _eq(robot, 74.0)).stable


def test_2j2c_intervals_beside_the_paper():
    s = sweep_2j2c(step_deg=0.5)
    ctc = unstable_interval(s["alpha_deg"], s["CTC"])
    pctc = unstable_interval(s["alpha_deg"], s["PCTC"])
    assert abs(ctc[0] - PAPER_2J2C_DEG["CTC"][0]) <= 1.0 and abs(ctc[1] - PAPER_2J2C_DEG["CTC"][1]) <= 1.0
    assert 70.0 < pctc[0] < pctc[1] < 78.0
    # the CTC boundaries are the sign changes of B_q and K_q (seed 001 Fig. 7)
    a = s["alpha_deg"]
    for key, bound in (("B_q", ctc[0]), ("K_q", ctc[1])):
        change = a[np.nonzero(np.diff(np.sign(s[key])))[0]]
        assert np.min(np.abs(change - bound)) <= 1.0


def test_admittance_and_joint_ctc_linearise():
    robot = xjoint.Robot.preset("4j3c-force")
    eq = robot.equilibrium({"x": -0.12, "y": 0.33}, f_min=10.0)
    m = xjoint.linearize(robot, xjoint.Admittance(robot, m_d=1.0, d_d=40.0, k_d=100.0), eq)
    assert m.A.shape == (14, 14) and np.all(np.isfinite(m.poles))
    robot = xjoint.Robot.preset("3x-fully-actuated")
    eq = robot.equilibrium({"alpha0": 0.3, "alpha1": -0.2, "alpha2": 0.4}, f_min=8.5)
    m = xjoint.linearize(robot, xjoint.JointCtc(robot, omega=11.0, friction_compensation=False), eq)
    assert m.stable, "the joint CTC of a fully actuated robot is stable"
    assert np.sum(np.abs(m.poles + 11.0) < 0.1) >= 6


def test_stability_map_of_the_degenerate_3j3c():
    robot = xjoint.Robot.preset("3j3c-degenerate")
    ax = np.linspace(-80, 80, 9)
    ctc = xjoint.stability_map(robot, lambda r: xjoint.TaskCtc(r, outputs="xy", omega=10.0), [ax, ax])
    pctc = xjoint.stability_map(robot, lambda r: xjoint.Pctc(r, outputs="xy", omega=10.0), [ax, ax])
    assert ctc.max_real.shape == (9, 9) and ctc.feasible.mean() > 0.95  # the straight pose is singular
    # seed 001 §3.3.2 and §4.3.2: CTC unstable on a large part, PCTC mostly stable
    assert ctc.unstable_share > 0.2 and pctc.unstable_share < 0.15
    # central symmetry of the joint-space map (seed 001 §3.3.2)
    both = ctc.feasible & ctc.feasible[::-1, ::-1]
    unstable = ctc.max_real > -1e-9
    np.testing.assert_array_equal(unstable[both], unstable[::-1, ::-1][both])
    # CTC is stable where alpha_I and alpha_II have opposite signs, far from the axes
    assert ctc.max_real[1, 7] < 0 and ctc.max_real[7, 1] < 0


def test_2j2c_y_and_gamma_are_stable_everywhere():
    from xjoint.report_stability import worst_pole_other_outputs

    worst = worst_pole_other_outputs(step_deg=10.0)
    assert len(worst) == 4 and max(worst.values()) < 0, worst


def test_sampled_model_at_the_control_period():
    robot = xjoint.Robot.preset("2j2c")
    eq = _eq(robot, 20.0)
    cont = xjoint.linearize(robot, xjoint.Pctc(robot, outputs="x"), eq)
    for period in (1e-3, 1e-4):
        disc = xjoint.linearize(robot, xjoint.Pctc(robot, outputs="x"), eq, period=period)
        assert disc.stable and disc.max_modulus < 1.0
    assert abs(disc.max_real - cont.max_real) < 0.02 * abs(cont.max_real)
    # a coarse period destabilises the loop the continuous analysis calls stable
    assert not xjoint.linearize(robot, xjoint.Pctc(robot, outputs="x", omega=10.0), eq, period=0.05).stable
