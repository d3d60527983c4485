"""Pulley contact from Python: Robot.pulley_contact, the taut model and its errors (the
geometry itself is tested in crates/xjoint/tests/pulley_contact.rs)."""

import numpy as np
import pytest

import xjoint
from xjoint.papers.pulley_contact import contact_map, contact_shares


def test_pulley_contact_reports_the_pulleys_a_taut_cable_leaves():
    robot = xjoint.Robot.preset("3x-fully-actuated")
    assert robot.pulley_contact_model == "wrapped"
    straight = robot.pulley_contact(np.zeros(3))
    assert [c.cable.name for c in straight] == [c.name for c in robot.cables]
    assert [len(c.pulleys) for c in straight] == [c.attach + 1 for c in robot.cables]
    assert all(c.all_touched for c in straight)
    # bending joint 1 to the right (alpha < 0) takes blue, attached on its right, off its base pulley
    bent = robot.pulley_contact(np.radians([-30.0, 0.0, 0.0]))
    blue = bent[0]
    assert blue.pulleys == [(0, "right")] and not blue.touched[0] and blue.wrapped_angles[0] < 0


def test_the_taut_model_shortens_the_cables_that_leave_a_pulley_and_keeps_the_others():
    robot = xjoint.Robot.preset("3x-fully-actuated")
    taut = robot.replace(pulley_contact="taut")
    assert taut.pulley_contact_model == "taut"
    alpha = np.radians([-30.0, 20.0, 10.0])
    zero = np.zeros(3)
    wrapped = robot.cable_lengths(alpha) - robot.cable_lengths(zero)
    shorter = taut.cable_lengths(alpha) - taut.cable_lengths(zero)
    for c, w, t in zip(robot.pulley_contact(alpha), wrapped, shorter, strict=True):
        if c.all_touched:
            assert t == pytest.approx(w, abs=1e-12)
        else:
            assert t < w - 1e-6
    # the taut robot runs everything the wrapped one does: an equilibrium and its stiffness
    # an equilibrium of the taut robot: where green leaves a pulley, its tensions are not the papers'
    pose = {"alpha0": 0.2, "alpha1": 0.1, "alpha2": 0.15}
    ours, theirs = taut.equilibrium(pose, f_min=5.0), robot.equilibrium(pose, f_min=5.0)
    touched = [c.all_touched for c in robot.pulley_contact(ours.alpha)]
    assert touched == [True, True, True, False]
    assert ours.residual < 1e-8 and np.abs(ours.tensions - theirs.tensions).max() > 1.0
    assert np.allclose(taut.static_residual(ours.alpha, ours.tensions), 0.0, atol=1e-8)
    k = taut.stiffness(alpha, np.full(4, 10.0))
    assert np.all(np.isfinite(k)) and np.allclose(k, k.T, atol=1e-9)


def test_bad_contact_models_and_routes_are_named():
    robot = xjoint.Robot.preset("3x-fully-actuated")
    with pytest.raises(xjoint.XjointError, match=r"geometry.pulley_contact.*\"taut\""):
        robot.replace(pulley_contact="tight")
    cables = [{"name": c.name, "route": list(c.route)} for c in robot.cables]
    cables[2]["route"] = ["diagonal", "right", "left"]
    jumping = robot.with_cables(cables)
    with pytest.raises(xjoint.XjointError, match=r"route\[1\].*diagonal bar"):
        jumping.pulley_contact(np.zeros(3))
    with pytest.raises(xjoint.XjointError, match="pulley_contact"):
        robot.with_cables(cables, pulley_contact="taut")


def test_mujoco_export_refuses_the_taut_model():
    from xjoint.mujoco import MujocoError, to_mjcf

    with pytest.raises(MujocoError, match="pulley_contact"):
        to_mjcf(xjoint.Robot.preset("3x-fully-actuated").replace(pulley_contact="taut"))


def test_contact_shares_and_maps_count_what_pulley_contact_says():
    robot = xjoint.Robot.preset("3j3c-prototype")
    s = contact_shares(robot, poses=30, seed=1)
    assert s.poses == 30 and len(s.touched) == robot.n_cables
    assert all(np.all((0 <= t) & (t <= 1)) for t in s.touched)
    assert np.all(s.max_shortening >= 0)
    m = contact_map(robot, 0, points=5)
    assert m.touched.shape == (5, 5, len(m.pulleys)) and m.defined.all()
    alpha = np.zeros(3)
    alpha[0], alpha[1] = m.angles[1], m.angles[3]
    assert np.array_equal(m.touched[1, 3], robot.pulley_contact(alpha)[0].touched)
