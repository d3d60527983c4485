"""The bindings layer: NumPy arrays in and out (read in place, or written into ``out=``), one
validated robot that pickles without TOML and compares, and its resolved parameters."""

from __future__ import annotations

import copy
import math
import pickle

import numpy as np
import pytest

import xjoint
from xjoint import _native


def test_pickled_robots_are_equal_and_parse_no_toml():
    robots = [xjoint.Robot.preset(name) for name in xjoint.presets()]
    robots += [xjoint.Robot.chain(8, 3), robots[0].replace(f_v=0.02, gravity=(0.0, -9.7))]
    before = _native._toml_parses()
    for robot in robots:
        for protocol in range(pickle.HIGHEST_PROTOCOL + 1):
            again = pickle.loads(pickle.dumps(robot, protocol=protocol))
            assert isinstance(again, xjoint.Robot) and again == robot and hash(again) == hash(robot)
        native = pickle.loads(pickle.dumps(robot._native))
        assert native == robot._native and hash(native) == hash(robot._native)
        n = robot.n_joints
        alpha, alpha_dot = 0.2 * np.sin(np.arange(n) + 1.0), 0.3 * np.cos(np.arange(n))
        a, b = robot.evaluate(alpha, alpha_dot), again.evaluate(alpha, alpha_dot)
        for name in ("mass", "bias", "z", "jacobian", "ee", "lengths", "z_dot_t_alpha_dot", "jacobian_dot_alpha_dot"):
            assert getattr(a, name).tobytes() == getattr(b, name).tobytes(), name
        assert a.potential_energy == b.potential_energy
    assert _native._toml_parses() == before
    assert copy.deepcopy(robots[0]) is robots[0] and copy.copy(robots[0]) is robots[0]


def test_robot_equality_and_hash():
    a, b = xjoint.Robot.preset("4j3c-force"), xjoint.Robot.preset("4j3c-force")
    assert a == b and hash(a) == hash(b) and a._native == b._native
    assert xjoint.Robot.from_toml_string(xjoint.preset_toml("4j3c-force")) == a
    changed = a.replace(f_v=0.5)
    assert changed != a and a != "4j3c-force"
    assert a.replace(f_v=a.parameters().f_v) == a  # the same value again: an equal robot
    assert len({a, b, changed}) == 2


def _per(value, n):
    return [float(v) for v in value] if isinstance(value, list) else [float(value)] * n


def test_the_parameters_are_the_descriptions_with_the_file_formats_defaults():
    """Robot.parameters() (the core's resolved values, which the MuJoCo export reads) against an
    independent reading of the TOML description with the defaults the file format documents."""
    for name in xjoint.presets():
        robot = xjoint.Robot.preset(name)
        p, d, n = robot.parameters(), robot.description(), robot.n_joints
        g, m, sp, act = d["geometry"], d["mass"], d["springs"], d["actuation"]
        ee = d.get("end_effector", {})
        base = g.get("base_angle")
        base = math.radians(g.get("base_angle_deg", 0.0)) if base is None else base
        assert p.n_joints == n
        assert (p.diagonal_length, p.short_length, p.pulley_radius) == (g["diagonal_length"], g["short_length"],
                                                                         g.get("pulley_radius", 0.0))
        assert p.base_angle == pytest.approx(base, abs=1e-15)
        assert tuple(p.gravity) == tuple(g["gravity"])
        assert list(p.left_diagonal_mass) == _per(m["left_diagonal_bar"], n)
        assert list(p.right_diagonal_mass) == _per(m["right_diagonal_bar"], n)
        assert p.short_bar_mass == m["short_bar"] and p.inertia_model == m.get("inertia", "rod")
        assert (p.ee_offset, p.ee_mass, p.ee_inertia) == (ee.get("offset", 0.0), ee.get("mass", 0.0), ee.get("inertia", 0.0))
        assert list(p.k_left) == _per(sp["k_left"], n) and list(p.k_right) == _per(sp["k_right"], n)
        free = sp["free_length"]
        assert list(p.free_length_left) == _per(sp.get("free_length_left", free), n)
        assert list(p.free_length_right) == _per(sp.get("free_length_right", free), n)
        assert p.f_v == d.get("friction", {}).get("f_v", 0.0) and p.f_max == act.get("f_max")
        armature = act.get("motor_inertia", 0.0) * (act.get("gear_ratio", 1.0) / act["drum_radius"]) ** 2
        assert p.reflected_inertia == pytest.approx(armature, rel=1e-15, abs=0.0)
        with pytest.raises(ValueError):
            p.k_left[0] = 1.0  # a read-only view


def test_arrays_in_and_out():
    robot = xjoint.Robot.preset("4j3c-force")
    alpha = np.array([0.1, -0.2, 0.3, 0.05])
    ee = robot.end_effector(alpha)
    assert isinstance(ee, np.ndarray) and ee.dtype == np.float64 and ee.shape == (3,)
    # lists, ints and strided arrays are converted; the results are the same bits
    strided = np.zeros(8)
    strided[::2] = alpha
    for same in (alpha.tolist(), tuple(alpha), strided[::2], alpha.astype(">f8")):
        assert robot.end_effector(same).tobytes() == ee.tobytes()
    assert robot.end_effector([0, 0, 0, 0]).tobytes() == robot.end_effector(np.zeros(4)).tobytes()
    with pytest.raises(xjoint.XjointError, match=r"alpha: expected a 1-D array, got shape \(2, 2\)") as e:
        robot.end_effector(np.zeros((2, 2)))
    assert e.value.field == "alpha"
    with pytest.raises(xjoint.XjointError, match="alpha: expected 4 values, got 2"):
        robot.end_effector([0.1, 0.2])
    with pytest.raises(xjoint.XjointError, match=r"alpha\[1\]: must be finite"):
        robot.end_effector([0.1, np.nan, 0.0, 0.0])
    with pytest.raises(xjoint.XjointError, match="alpha: expected a 1-D array of numbers, got str"):
        robot.end_effector("abcd")


def test_out_arrays_are_written_and_returned():
    robot = xjoint.Robot.preset("4j3c-force")
    alpha, alpha_dot, tensions = np.array([0.1, -0.2, 0.3, 0.05]), np.array([0.2, 0.0, -0.1, 0.3]), np.full(3, 20.0)
    out = np.empty(3)
    assert robot.end_effector(alpha, out=out) is out and out.tobytes() == robot.end_effector(alpha).tobytes()
    jac = np.empty((2, 4))
    assert robot.jacobian(alpha, "xy", out=jac) is jac and np.array_equal(jac, robot.jacobian(alpha))
    lengths = np.empty(3)
    assert robot.cable_lengths(alpha, out=lengths) is lengths and np.array_equal(lengths, robot.cable_lengths(alpha))
    acc = np.empty(4)
    assert robot.forward_dynamics(alpha, alpha_dot, tensions, out=acc) is acc
    tau = np.empty(4)
    assert robot.inverse_dynamics(alpha, alpha_dot, acc, out=tau) is tau
    ev = robot.evaluate(alpha, alpha_dot)
    np.testing.assert_allclose(tau, ev.z @ tensions, atol=1e-9)
    for bad, message in [(np.empty(4), r"out: expected a C-contiguous float64 array of shape \(3,\), got shape \(4,\)"),
                         (np.empty(3, dtype=np.float32), r"out: expected .* shape \(3,\), got an array of float32"),
                         ([0.0, 0.0, 0.0], r"out: expected .* shape \(3,\), got list"),
                         (np.empty(6)[::2], "out: .*non-contiguous")]:
        with pytest.raises(xjoint.XjointError, match=message):
            robot.end_effector(alpha, out=bad)
    three = xjoint.Robot.preset("3j3c-prototype")
    shared = alpha[:3].copy()
    expected = three.end_effector(shared)
    assert three.end_effector(shared, out=shared) is shared and shared.tobytes() == expected.tobytes()
    frozen = np.empty(3)
    frozen.flags.writeable = False
    with pytest.raises(xjoint.XjointError, match="out: is read-only"):
        robot.end_effector(alpha, out=frozen)


def test_an_evaluation_is_rewritten_in_place():
    robot = xjoint.Robot.preset("4j3c-force")
    a1, a2 = np.array([0.1, -0.2, 0.3, 0.05]), np.array([-0.3, 0.1, 0.0, 0.2])
    ev = robot.evaluate(a1)
    mass = ev.mass
    assert robot.evaluate(a2, np.zeros(4), out=ev) is ev and ev.mass is mass
    fresh = robot.evaluate(a2)
    for name in ("mass", "bias", "coriolis", "potential_gradient", "friction", "lengths", "z", "z_dot_t_alpha_dot",
                 "ee", "jacobian", "jacobian_dot_alpha_dot"):
        assert getattr(ev, name).tobytes() == getattr(fresh, name).tobytes(), name
    assert ev.potential_energy == fresh.potential_energy
    assert ev.mass.flags.c_contiguous and ev.z.shape == (4, 3) and ev.jacobian.shape == (3, 4)
    with pytest.raises(xjoint.XjointError, match="out: expected an Evaluation of a robot with 2 joints and 2 cables"):
        xjoint.Robot.preset("2j2c").evaluate([0.0, 0.0], out=ev)


def test_controller_steps_into_out():
    robot = xjoint.Robot.preset("4j3c-force")
    eq = robot.equilibrium({"x": -0.12, "y": 0.33}, f_min=10.0)
    nat = _native.Controller(robot._native, {"kind": "pctc", "outputs": "xy"})
    q = robot.end_effector(eq.alpha)[:2]
    out = np.empty(3)
    f = nat.step(eq.alpha, np.zeros(4), q, np.zeros(2), np.zeros(2), out=out)
    assert f is out and np.allclose(f, eq.tensions, atol=1e-9)
    listed = nat.step(eq.alpha.tolist(), [0, 0, 0, 0], q.tolist(), [0.0, 0.0], [0.0, 0.0])
    assert isinstance(listed, np.ndarray) and np.allclose(listed, eq.tensions, atol=1e-9)
    assert nat.output(eq.alpha, np.zeros(4), q, np.zeros(2), np.zeros(2), out=out) is out
