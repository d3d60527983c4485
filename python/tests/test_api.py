"""The Python API: names, shapes, NumPy in and out, errors, consistency with finite differences."""

import numpy as np
import pytest

import xjoint

RNG = np.random.default_rng(7)


def test_presets_are_listed_and_load():
    names = xjoint.presets()
    assert {"2j2c", "3j3c-degenerate", "3j3c-prototype", "6j4c", "6j4c-degenerate", "4j3c-force",
            "3x-fully-actuated"} <= set(names)
    for name in names:
        robot = xjoint.Robot.preset(name)
        assert robot.name == name
        assert robot.n_joints >= 2 and robot.n_cables >= 2
        assert "# " in xjoint.preset_toml(name), "presets keep their source comments"


@pytest.mark.parametrize("name", xjoint.presets())
def test_shapes(name):
    robot = xjoint.Robot.preset(name)
    n, nc = robot.n_joints, robot.n_cables
    alpha = RNG.uniform(-1, 1, n)
    alpha_dot = RNG.uniform(-1, 1, n)
    assert robot.end_effector(alpha).shape == (3,)
    assert robot.jacobian(alpha, outputs="xy").shape == (2, n)
    assert robot.jacobian(alpha, outputs="gyx").shape == (3, n)
    assert robot.jacobian_dot_times(alpha, alpha_dot, outputs="xyg").shape == (3,)
    assert robot.cable_lengths(alpha).shape == (nc,)
    assert robot.cable_matrix(alpha).shape == (n, nc)
    assert robot.mass_matrix(alpha).shape == (n, n)
    assert robot.bias(alpha, alpha_dot).shape == (n,)
    assert robot.forward_dynamics(alpha, alpha_dot, np.full(nc, 10.0)).shape == (n,)
    assert robot.motor_angles(alpha).shape == (nc,)
    assert robot.joint_points(alpha).shape == (n, 4, 2)
    assert isinstance(robot.potential_energy(alpha), float)


def test_jacobian_rows_follow_the_outputs_order():
    robot = xjoint.Robot.preset("6j4c")
    alpha = RNG.uniform(-0.5, 0.5, 6)
    full = robot.jacobian(alpha, outputs="xyg")
    np.testing.assert_array_equal(robot.jacobian(alpha, outputs="gx"), full[[2, 0]])


def test_jacobian_against_finite_differences_through_the_api():
    robot = xjoint.Robot.preset("4j3c-force")
    alpha = RNG.uniform(-0.8, 0.8, 4)
    eps = 1e-6
    fd = np.column_stack(
        [(robot.end_effector(alpha + eps * e) - robot.end_effector(alpha - eps * e)) / (2 * eps) for e in np.eye(4)]
    )
    np.testing.assert_allclose(robot.jacobian(alpha, outputs="xyg"), fd, rtol=0, atol=1e-8)


def test_forward_and_inverse_dynamics_agree():
    robot = xjoint.Robot.preset("3x-fully-actuated")
    alpha, alpha_dot = RNG.uniform(-0.7, 0.7, 3), RNG.uniform(-1, 1, 3)
    f = np.array([20.0, 15.0, 12.0, 30.0])
    f_ext = np.array([0.5, -1.0])
    acc = robot.forward_dynamics(alpha, alpha_dot, f, f_ext=f_ext)
    torque = robot.inverse_dynamics(alpha, alpha_dot, acc)
    J = robot.jacobian(alpha, outputs="xy")
    np.testing.assert_allclose(torque, robot.cable_matrix(alpha) @ f + J.T @ f_ext, rtol=1e-10, atol=1e-12)


def test_straight_4j3c_end_effector_includes_the_offset():
    robot = xjoint.Robot.preset("4j3c-force")
    h = np.sqrt(0.1**2 - 0.05**2)
    np.testing.assert_allclose(robot.end_effector(np.zeros(4)), [0.0, 4 * h + 0.092, 0.0], atol=1e-15)
    # bending every joint to the left moves the end effector to -x (seed 000 Eq. 4 convention)
    assert robot.end_effector(np.full(4, 0.2))[0] < 0


def test_6j4c_base_orientation():
    robot = xjoint.Robot.preset("6j4c")
    x, y, g = robot.end_effector(np.zeros(6))
    assert g == pytest.approx(np.pi / 4)
    assert x == pytest.approx(-y) and y > 0


def test_replace_gives_a_validated_copy():
    robot = xjoint.Robot.preset("3j3c-prototype")
    light = robot.replace(f_v=0.0, gravity=(0.0, 0.0), k_left=[600, 600, 100])
    assert light.description()["friction"]["f_v"] == 0.0
    assert robot.description()["friction"]["f_v"] == 0.1, "the original is unchanged"
    alpha = np.array([0.1, 0.2, -0.3])
    # without gravity the potential gradient is the spring torque only
    assert not np.allclose(robot.bias(alpha, np.zeros(3)), light.bias(alpha, np.zeros(3)))
    with pytest.raises(ValueError, match="unknown parameter 'spring'"):
        robot.replace(spring=1.0)
    with pytest.raises(xjoint.XjointError, match=r"springs.k_left\[1\]: must be >= 0"):
        robot.replace(k_left=[600, -1, 100])
    rotated = robot.replace(base_angle=0.3)
    assert rotated.end_effector(np.zeros(3))[2] == pytest.approx(0.3)


def test_errors_name_the_quantity():
    robot = xjoint.Robot.preset("2j2c")
    with pytest.raises(xjoint.XjointError, match="alpha: expected 2 values, got 3"):
        robot.end_effector([0.0, 0.0, 0.0])
    with pytest.raises(xjoint.XjointError, match=r"alpha\[1\]: must be finite"):
        robot.cable_matrix([0.0, np.nan])
    with pytest.raises(ValueError, match="unknown coordinate 'z'"):
        robot.jacobian([0.0, 0.0], outputs="xz")
    with pytest.raises(xjoint.XjointError, match="unknown preset"):
        xjoint.Robot.preset("nope")


def test_bad_file_is_reported_with_its_path(tmp_path):
    text = xjoint.preset_toml("2j2c").replace('route = ["left", "left"]', 'route = ["left", "up"]')
    path = tmp_path / "bad.toml"
    path.write_text(text)
    with pytest.raises(xjoint.XjointError, match=r"cables\[0\] \('blue'\).route\[1\]: unknown routing word 'up'"):
        xjoint.Robot.from_toml(path)
    path.write_text("name = 'x'\njoints = 2\n[geometry\n")
    with pytest.raises(xjoint.XjointError, match="bad.toml"):
        xjoint.Robot.from_toml(path)


def test_encoder_angle_gives_back_alpha():
    robot = xjoint.Robot.preset("3j3c-prototype")
    alpha = np.array([0.3, -0.4, 0.5])
    geo = robot.joint_geometry(alpha)
    assert robot.alpha_from_encoder(geo[0]["phi"][0], on_left_bar=True) == pytest.approx(0.3, abs=1e-12)
    assert robot.alpha_from_encoder(geo[1]["psi"][0], on_left_bar=False) == pytest.approx(-0.4, abs=1e-12)


def test_energy_bookkeeping():
    robot = xjoint.Robot.preset("4j3c-force")
    alpha, alpha_dot = RNG.uniform(-0.5, 0.5, 4), RNG.uniform(-1, 1, 4)
    M = robot.mass_matrix(alpha)
    assert robot.kinetic_energy(alpha, alpha_dot) == pytest.approx(0.5 * alpha_dot @ M @ alpha_dot, rel=1e-12)
    ev = robot.evaluate(alpha, alpha_dot)
    np.testing.assert_allclose(ev.bias, ev.coriolis + ev.potential_gradient + ev.friction, rtol=1e-14)


def test_errors_carry_the_field_and_the_reason():
    """XjointError names the field or quantity at fault and the reason, as attributes, from the
    core (a bad description, a bad input) and from the Python layers (a scenario file)."""
    import pytest

    import xjoint
    from xjoint.scenario import ScenarioError

    with pytest.raises(xjoint.XjointError) as bad_input:
        xjoint.Robot.preset("2j2c").end_effector([0.1, 0.2, 0.3])
    assert (bad_input.value.field, bad_input.value.reason) == ("alpha", "expected 2 values, got 3")
    text = xjoint.preset_toml("2j2c").replace("k_left = ", "k_left = -", 1)
    with pytest.raises(xjoint.XjointError) as bad_file:
        xjoint.Robot.from_toml_string(text)
    assert bad_file.value.field.startswith("springs.k_left") and "must be >= 0" in bad_file.value.reason
    assert str(bad_file.value).startswith("invalid robot description: springs.k_left")
    scenario_error = ScenarioError("controller.kind: 'ctc' is now called 'task-ctc'")
    assert isinstance(scenario_error, xjoint.XjointError)
    assert (scenario_error.field, scenario_error.reason) == ("controller.kind", "'ctc' is now called 'task-ctc'")


def test_inputs_that_used_to_panic_or_pass_silently_are_named_errors():
    """Inputs that used to panic, at the Python edge: a named XjointError, never a PanicException."""
    import pytest

    import xjoint
    from xjoint import trajectory

    cases = [
        (lambda: xjoint.Robot.chain(2**63, 2), "n_joints"),
        (lambda: xjoint.distribute_tensions(np.array([[np.nan, 1.0]]), [0.5], lower=10.0), "A: entry (0, 0) is not finite"),
        (lambda: trajectory.cycloidal([0.0], [0.1], 1.0)(float("nan")), "t: times must be finite"),
        (lambda: xjoint.Robot.preset("2j2c").equilibrium({"x": 0.1}, max_iterations=-1), "max_iterations: must be >= 1"),
        (lambda: xjoint.ContactSupervisor(xjoint.Robot.preset("4j3c-force"), wall_normal_sign=float("nan")), "wall_normal_sign"),
    ]
    for call, expected in cases:
        with pytest.raises(xjoint.XjointError, match=expected.replace("(", r"\(").replace(")", r"\)")):
            call()
    robot = xjoint.Robot.preset("2j2c")
    x = float(robot.end_effector(np.radians([20.0, 20.0]))[0])
    with pytest.raises(xjoint.XjointError, match="longer than the duration"):
        xjoint.simulate(robot, xjoint.Pctc(robot, outputs="x"), trajectory.cycloidal([x], [x], 1.0), duration=0.5,
                        control_period=1.0)
    with pytest.raises(xjoint.XjointError, match="a run logs at most"):
        xjoint.simulate(robot, xjoint.Pctc(robot, outputs="x"), trajectory.cycloidal([x], [x], 1.0), duration=1e300)


def test_generated_routings_and_their_errors():
    import xjoint

    base = xjoint.Robot.preset("6j4c")
    assert xjoint.routing_strategies() == ["side-routed", "hybrid", "strut-routed"]
    hybrid = base.with_routing("hybrid", [2, 2, 2])
    # the 6J4C preset is the hybrid routing of three two-joint metamodules (cables in another order)
    assert sorted(c.route for c in hybrid.cables) == sorted(c.route for c in base.cables)
    assert np.allclose(hybrid.cable_lengths(np.full(6, 0.2)).sum(), base.cable_lengths(np.full(6, 0.2)).sum())
    for strategy in xjoint.routing_strategies():
        robot = base.with_routing(strategy, [1, 2, 3])
        assert robot.metamodules()[0] == [[0], [1, 2], [3, 4, 5]]
        assert robot.workspace_kind() == "tension-feasible"
    assert xjoint.metamodule_splits(6, 3, 2) == [[2, 2, 2]]
    assert len(xjoint.metamodule_splits(10, 3)) == 36
    with pytest.raises(xjoint.XjointError, match="unknown routing strategy 'zigzag'") as e:
        base.with_routing("zigzag", [2, 2, 2])
    assert e.value.field == "strategy"
    with pytest.raises(xjoint.XjointError, match=r"split\[1\]"):
        base.with_routing("hybrid", [2, 0, 4])
    with pytest.raises(xjoint.XjointError, match="k_left"):
        xjoint.Robot.preset("3x-fully-actuated").with_routing("hybrid", [2, 2])
    with pytest.raises(xjoint.XjointError, match="min_size"):
        xjoint.metamodule_splits(5, 3, 2)
    with pytest.raises(xjoint.XjointError, match=r"cables\[1\]"):
        base.with_cables([{"name": "a", "route": ["left"] * 6}, {"name": "b"}])
    with pytest.raises(xjoint.XjointError, match="route"):
        base.with_cables([{"name": "a", "route": ["left"] * 6}, {"name": "b", "route": ["up"] * 6}])
