"""Capstan friction from Python: Z_mu, the static hysteresis, the scenario's robot changes,
the joint CTC with and without it in its model, and the identification of mu (the core's
laws are tested in crates/xjoint/tests/capstan.rs)."""

import copy
import os

import numpy as np
import pytest

import xjoint
from xjoint import ident
from xjoint.scenario import Scenario, ScenarioError, load

EXAMPLES = os.path.join(os.path.dirname(__file__), "..", "..", "examples")


def test_capstan_transmission_and_the_two_ends_of_the_hysteresis():
    robot = xjoint.Robot.preset("3x-fully-actuated")
    assert np.all(robot.capstan_mu == 0.0)
    alpha, alpha_dot = np.radians([20.0, -10.0, 15.0]), np.array([0.5, -0.3, 0.2])
    assert np.array_equal(robot.capstan_transmission(alpha, alpha_dot), robot.cable_matrix(alpha))
    rough = robot.replace(capstan_mu=0.2)
    z_mu = rough.capstan_transmission(alpha, alpha_dot)
    assert z_mu.shape == (3, 4) and not np.allclose(z_mu, robot.cable_matrix(alpha))
    f = np.array([20.0, 15.0, 15.0, 25.0])
    ends = [rough.pose_under_tensions(f, sliding=s) for s in ("reeling-in", "paying-out")]
    plain = robot.pose_under_tensions(f)
    for end, s in zip(ends, ("reeling-in", "paying-out"), strict=True):
        assert np.abs(rough.static_residual_with_friction(end, f, s)).max() < 1e-9
    assert np.abs(ends[0] - ends[1]).max() > np.radians(0.5)
    assert np.all(np.minimum(ends[0], ends[1]) - 1e-9 <= plain) and np.all(plain <= np.maximum(ends[0], ends[1]) + 1e-9)
    with pytest.raises(xjoint.XjointError, match="sliding"):
        rough.pose_under_tensions(f, sliding="sideways")


def _scenario(path: str, changes: dict, model: dict | None = None, variant: int | None = None, rigid: bool = True) -> Scenario:
    sc = load(os.path.join(EXAMPLES, path))
    data = copy.deepcopy(sc.data)
    data["robot"]["changes"] = changes
    if model is not None:
        data["controller"]["model"] = model
    if rigid:
        data["plant"]["cables"] = "rigid"
        data["simulation"]["substeps"] = 10
    if variant is not None:
        data["variants"] = [data["variants"][variant]]
    return Scenario(data, sc.origin, sc.base_dir)


def test_a_joint_ctc_that_models_the_pulley_friction_tracks_better():
    # seed 003 §7, test 2, the plant's pulleys with mu = 0.1: the controller without it in its model
    # (its Z) against the one with it (Z_mu at the desired velocities)
    errors = {}
    for label, model in (("without", {"capstan_mu": 0.0}), ("with", None)):
        r = _scenario("seed003-sec7-3x-joint-ctc.toml", {"capstan_mu": 0.1}, model, variant=1).run()[0].result
        assert r.stopped is None
        errors[label] = np.degrees(np.abs(r.q_d - r.alpha)).mean()
    plain = _scenario("seed003-sec7-3x-joint-ctc.toml", {"capstan_mu": 0.0}, None, variant=1).run()[0].result
    e0 = np.degrees(np.abs(plain.q_d - plain.alpha)).mean()
    assert e0 < errors["with"] < errors["without"]


def test_scenario_robot_changes_are_checked():
    sc = _scenario("seed003-sec7-3x-joint-ctc.toml", {"capstan_mu": -1.0})
    with pytest.raises(ScenarioError, match=r"robot.changes.*capstan_mu"):
        sc.build(sc.data)


def test_the_identification_recovers_mu_from_a_simulated_run():
    # the identification trajectory of seed 003 §5 on a rigid-cable plant with the preset's motor
    # friction and capstan friction, motor encoders of 12 bits, an exact camera
    truth = np.array([0.05, 0.1, 0.15, 0.2])
    run = _scenario("seed003-sec5-identification.toml", {"capstan_mu": truth.tolist()}).run()[0]
    s = ident.prepare(run.robot, ident.measurements_from_simulation(run.result, camera_noise=0.0, seed=1))
    fit = ident.identify_capstan(run.robot, s)
    mu = fit.group("mu")
    # the blue cable wraps only its base pulley, by a few degrees: weakly excited, it is left out
    assert np.all(np.abs(mu[1:] - truth[1:]) / truth[1:] < 0.10), mu
    f_s = np.asarray(run.robot.description()["friction"]["f_s"])
    assert np.all(np.abs(fit.group("f_s") - f_s) / f_s < 0.05)
    # friction alone takes the pulleys' friction for motor friction growing with the cable's pulleys
    alone = ident.identify_friction(run.robot, s).values
    assert alone[2] > 1.3 * f_s[2]
    # one mu for all cables
    run = _scenario("seed003-sec5-identification.toml", {"capstan_mu": 0.1}).run()[0]
    s = ident.prepare(run.robot, ident.measurements_from_simulation(run.result, camera_noise=0.0, seed=1))
    shared = ident.identify_capstan(run.robot, s, per_cable=False)
    assert shared.names[0] == "mu" and abs(shared["mu"] - 0.1) < 0.01
