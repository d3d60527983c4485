"""Identification (seed 003 §5): the least squares and its sigma, the data preparation, and the
friction and cable stiffness found again from a simulated run of the identification trajectory."""

import copy
import os

import numpy as np
import pytest

import xjoint
from xjoint import ident, scenario

EXAMPLE = os.path.join(os.path.dirname(__file__), "..", "..", "examples", "seed003-sec5-identification.toml")


def test_least_squares_recovers_parameters_and_their_sigma():
    rng = np.random.default_rng(3)
    w = rng.standard_normal((2000, 3)) * [1.0, 10.0, 0.1]
    truth = np.array([1.5, -0.2, 30.0])
    noise = 0.05
    y = w @ truth + noise * rng.standard_normal(2000)
    res = ident.least_squares(w, y, ["a", "b", "c"])
    expected_sigma = noise * np.sqrt(np.diag(np.linalg.inv(w.T @ w)))
    np.testing.assert_allclose(res.sigma, expected_sigma, rtol=0.1)
    assert np.all(np.abs(res.values - truth) < 4.0 * res.sigma)
    assert abs(res.residual_rms - noise) < 0.1 * noise
    assert res["c"] == res.values[2]
    np.testing.assert_allclose(res.relative_sigma, 100.0 * res.sigma / np.abs(res.values))


def test_least_squares_names_what_is_wrong():
    w = np.ones((10, 2))
    with pytest.raises(ValueError, match="rank 1 < 2"):
        ident.least_squares(w, np.ones(10), ["a", "b"])
    w[:, 1] = 0.0
    with pytest.raises(ValueError, match="do not excite b"):
        ident.least_squares(w, np.ones(10), ["a", "b"])
    with pytest.raises(ValueError, match="more rows than parameters"):
        ident.least_squares(np.eye(2), np.ones(2), ["a", "b"])
    with pytest.raises(ValueError, match="finite"):
        ident.least_squares(np.array([[1.0], [np.nan], [2.0]]), np.ones(3), ["a"])
    with pytest.raises(ValueError, match="names"):
        ident.least_squares(np.eye(3)[:, :2], np.ones(3), ["a"])


@pytest.fixture(scope="module")
def one_sequence():
    """The first of the four sequences of the identification trajectory, simulated."""
    sc = scenario.load(EXAMPLE)
    data = copy.deepcopy(sc.data)
    data["trajectory"]["moves"] = data["trajectory"]["moves"][:13]  # a pause, then 6 motions and pauses
    run = scenario.Scenario(data, sc.origin, sc.base_dir).run()[0]
    assert run.result.stopped is None
    return run.robot, run.result


def test_simulated_plant_parameters_are_found_again(one_sequence):
    robot, result = one_sequence
    desc = robot.description()
    f_s, el = np.array(desc["friction"]["f_s"]), desc["elasticity"]
    s = ident.prepare(robot, ident.measurements_from_simulation(result), cutoff_hz=3.0)
    friction = ident.identify_friction(robot, s)
    np.testing.assert_allclose(friction.values, f_s, rtol=0.02)  # 0.3 % on the whole trajectory (report)
    variable = ident.identify_variable_stiffness(robot, s, friction.values)
    np.testing.assert_allclose(variable.group("k"), el["k"], rtol=0.02)
    np.testing.assert_allclose(variable.group("lambda"), el["lambda"], rtol=0.03)
    np.testing.assert_allclose(variable.group("c_a"), el["c_a"], rtol=0.05)
    # the constant-stiffness model still finds the friction; its stiffness lies within the
    # range k .. k + lambda t_max of the plant's model 2
    linear = ident.identify_linear_cables(robot, s)
    np.testing.assert_allclose(linear.group("f_s"), f_s, rtol=0.03)
    k = np.array(el["k"])
    assert np.all(linear.group("k") > k) and np.all(linear.group("k") < k + np.array(el["lambda"]) * 60.0)
    # seed 003 Figs. 4, 5, 7: friction explains the torques, model 2 the tensions
    gm, grf, gr = ident.torque_reconstruction(robot, s, friction.values)
    assert np.abs(gm - grf).mean() < 0.1 * np.abs(gm - gr).mean()
    lin = ident.tension_reconstruction(robot, s, friction.values, linear)
    var = ident.tension_reconstruction(robot, s, friction.values, variable)
    assert np.abs(var[0] - var[1]).mean() < 0.5 * np.abs(lin[0] - lin[1]).mean()
    # the true tensions of the plant, against those the identified model 2 rebuilds
    true_tc = np.array([np.interp(s.t, result.t, c) for c in result.cable_tensions.T]).T
    assert np.abs(var[1] - true_tc).mean() < 0.5


def test_camera_and_encoders_of_the_measurements(one_sequence):
    _, result = one_sequence
    a = ident.measurements_from_simulation(result, camera_rate=30.0, camera_noise=np.radians(1.0), seed=4)
    b = ident.measurements_from_simulation(result, camera_rate=30.0, camera_noise=np.radians(1.0), seed=4)
    np.testing.assert_array_equal(a.alpha_camera, b.alpha_camera)
    assert abs(np.median(np.diff(a.t_camera)) - 1.0 / 30.0) < 1e-12
    error = np.degrees(a.alpha_camera - np.array([np.interp(a.t_camera, result.t, c) for c in result.alpha.T]).T)
    assert 0.9 < error.std() < 1.1
    step = 2.0 * np.pi / 4096
    np.testing.assert_allclose(a.theta / step, np.round(a.theta / step), atol=1e-9)
    assert np.abs(a.theta - result.theta).max() <= step / 2 + 1e-12


def test_prepare_names_bad_input():
    robot = xjoint.Robot.preset("3x-fully-actuated")
    t = np.arange(0.0, 10.0, 0.002)
    tc = np.arange(0.0, 10.0, 1.0 / 30.0)
    good = ident.Measurements(t, np.zeros((t.size, 4)), np.zeros((t.size, 4)), tc, np.zeros((tc.size, 3)))
    with pytest.raises(ValueError, match="cutoff_hz"):
        ident.prepare(robot, good, cutoff_hz=20.0)
    with pytest.raises(ValueError, match="theta: expected shape"):
        ident.prepare(robot, ident.Measurements(t, np.zeros((t.size, 3)), good.f, tc, good.alpha_camera))
    with pytest.raises(ValueError, match="alpha_camera"):
        ident.prepare(robot, ident.Measurements(t, good.theta, good.f, tc, np.zeros((tc.size, 2))))
    with pytest.raises(ValueError, match="increasing"):
        ident.prepare(robot, ident.Measurements(t[::-1], good.theta, good.f, tc, good.alpha_camera))
    with pytest.raises(ValueError, match="f_s"):
        ident.identify_variable_stiffness(robot, ident.prepare(robot, good), [1.0, 2.0])


def test_cli_identifies_a_simulate_csv(one_sequence, tmp_path, capsys):
    import json

    from xjoint.cli import main

    robot, result = one_sequence
    csv = tmp_path / "run.csv"
    result.to_csv(str(csv))
    out = tmp_path / "ident.json"
    assert main(["identify", "3x-fully-actuated", str(csv), "-o", str(out)]) == 0
    fits = json.loads(out.read_text())
    friction = next(v for k, v in fits.items() if k.startswith("friction (rigid"))
    np.testing.assert_allclose(friction["values"], robot.description()["friction"]["f_s"], rtol=0.02)
    assert "stiffness growing with tension" in capsys.readouterr().out
    bad = tmp_path / "bad.csv"
    bad.write_text("t,x\n0,1\n1,2\n")
    assert main(["identify", "3x-fully-actuated", str(bad)]) == 2
    assert "missing column(s) theta0" in capsys.readouterr().err


def test_elongations_start_from_the_straight_pose_not_a_noisy_frame(one_sequence):
    """x_c = l(alpha) - l(0) + (r_d / R)(theta - theta_0): the first camera frame's noise must not
    shift every elongation (on these runs it would by up to 1.2 mm, on elongations of 3-5 mm)."""
    robot, result = one_sequence
    for seed in range(1, 6):
        s = ident.prepare(robot, ident.measurements_from_simulation(result, camera_noise=np.radians(1.0), seed=seed))
        true = np.array([np.interp(s.t, result.t, c) for c in result.elongation.T]).T
        assert np.all(np.abs((s.x_c - true).mean(axis=0)) < 0.15e-3), f"seed {seed}"


def test_runs_the_plant_clamped_are_refused(one_sequence):
    import dataclasses

    _, result = one_sequence
    clamped = dataclasses.replace(result, clamped=np.ones_like(result.clamped))
    with pytest.raises(ValueError, match="clamped"):
        ident.measurements_from_simulation(clamped)


def test_collinear_columns_are_named_as_such():
    w = np.column_stack([np.arange(10.0), 2.0 * np.arange(10.0)])
    with pytest.raises(ValueError, match="linearly dependent"):
        ident.least_squares(w, np.ones(10), ["a", "b"])


def test_joint_angles_from_the_motor_encoders(one_sequence):
    """Seed 003 §4.1: with the plant's own elongations both methods give back alpha; Eq. 58
    predicts those elongations from the forces; without them (inelastic) the estimate is worse."""
    robot, result = one_sequence
    idx = np.arange(0, len(result.t), 25)
    exact = ident.reconstruct_alpha(robot, result.theta[idx], result.elongation[idx], method="triangular")
    assert np.abs(exact - result.alpha[idx]).max() < 1e-7
    stepwise = ident.reconstruct_alpha(robot, result.theta, result.elongation)
    assert np.degrees(np.abs(stepwise - result.alpha)).mean() < 0.05
    el, f_s = robot.description()["elasticity"], robot.description()["friction"]["f_s"]
    x = ident.predicted_elongation(robot, result.t, result.theta, result.tensions, k=el["k"], lambda_=el["lambda"],
                                   c_a=el["c_a"], f_s=f_s)
    # Eq. 58 takes the stiffness at the motor force f, not the cable tension: ~30 % off on cable 4
    assert np.abs(x - result.elongation).mean() < 0.25 * np.abs(result.elongation).mean()
    at_tension = ident.predicted_elongation(robot, result.t, result.theta, result.tensions, k=el["k"],
                                            lambda_=el["lambda"], c_a=el["c_a"], f_s=f_s, stiffness_at_tension=True)
    assert np.abs(at_tension - result.elongation).mean() < 0.02 * np.abs(result.elongation).mean()
    with_model = ident.reconstruct_alpha(robot, result.theta[idx], x[idx], method="triangular")
    inelastic = ident.reconstruct_alpha(robot, result.theta[idx], None, method="triangular")
    assert np.abs(with_model - result.alpha[idx]).mean() < 0.3 * np.abs(inelastic - result.alpha[idx]).mean()
    with pytest.raises(ValueError, match="cable 2 .* must cross joint 1 and no joint above it"):
        ident.reconstruct_alpha(robot, result.theta[:3], method="triangular", cables=(2, 1, 0))
    with pytest.raises(ValueError, match="method"):
        ident.reconstruct_alpha(robot, result.theta[:3], method="newton")


def test_read_csv_refuses_another_robots_file_and_clamped_runs(one_sequence, tmp_path):
    robot, result = one_sequence
    csv = tmp_path / "run.csv"
    result.to_csv(str(csv))
    with pytest.raises(ident.IdentificationError, match="theta2, but the robot has 2 cables"):
        ident.read_csv(str(csv), 2, 2)
    names, table = result.columns()
    table = table.copy()
    table[:, names.index("clamped")] = 1.0
    np.savetxt(tmp_path / "clamped.csv", table, delimiter=",", header=",".join(names), comments="")
    with pytest.raises(ident.IdentificationError, match="clamped"):
        ident.read_csv(str(tmp_path / "clamped.csv"), robot.n_cables, robot.n_joints)
    (tmp_path / "text.csv").write_text("t,theta0\n0,abc\n")
    with pytest.raises(ident.IdentificationError, match="not a table of numbers"):
        ident.read_csv(str(tmp_path / "text.csv"), 1, 1)


def test_the_motor_encoder_estimator_offline_equals_the_sensors_of_a_simulation():
    """Seed 003 Eqs. 35 and 58 have one implementation (crates/xjoint/src/sim/estimator.rs):
    run offline (ident) on the motor angles and motor commands a simulation logged, it gives back
    the joint angles the simulation's sensors gave the controller; and its Eq. 35 step is the
    pseudo-inverse (Z^T)^+ written out with NumPy."""
    import xjoint
    from xjoint import trajectory

    robot = xjoint.Robot.preset("3x-fully-actuated")
    path = trajectory.cycloidal([0.0, 0.0, 0.0], [0.3, -0.2, 0.25], 1.0).pause(0.3)
    run = xjoint.simulate(robot, xjoint.JointCtc(robot, omega=11.0), path, duration=1.3, substeps=50,
                          plant=xjoint.PlantOptions(cables="elastic", motor_friction=True),
                          sensors=xjoint.SensorOptions(joints="motor-encoders", estimator_elastic=True))
    assert run.stopped is None
    el, f_s = robot.description()["elasticity"], robot.description()["friction"]["f_s"]
    x = ident.predicted_elongation(robot, run.t, run.theta, run.tensions, k=el["k"], lambda_=el["lambda"], c_a=el["c_a"],
                                   f_s=f_s)
    offline = ident.reconstruct_alpha(robot, run.theta, x)
    assert np.abs(offline - run.alpha_measured).max() < 1e-9
    assert np.degrees(np.abs(offline - run.alpha).max()) > 1e-3  # an estimate, not the true angles
    # Eq. 35 by NumPy: alpha += pinv(Z^T) (-(l_i - l_{i-1})), l = l(alpha_0) + x_c - (r_d / R)(theta - theta_0)
    act = robot.description()["actuation"]
    lengths = robot.cable_lengths(np.zeros(3)) + x - act["drum_radius"] / act["gear_ratio"] * (run.theta - run.theta[0])
    alpha, reference = np.zeros(3), [np.zeros(3)]
    for i in range(1, len(run.t)):
        alpha = alpha + np.linalg.pinv(robot.cable_matrix(alpha).T) @ (-(lengths[i] - lengths[i - 1]))
        reference.append(alpha)
    assert np.abs(offline - np.array(reference)).max() < 1e-10


def test_a_force_of_1e300_is_named_not_taken_for_a_rank_deficiency(one_sequence, tmp_path, capsys):
    """One 1e300 in a force column used to come back as "W has rank 1 < 2"."""
    from xjoint.cli import main

    robot, result = one_sequence
    csv = tmp_path / "run.csv"
    result.to_csv(str(csv))
    lines = csv.read_text().split("\n")
    names = lines[0].split(",")
    row = lines[40].split(",")
    row[names.index("f1")] = "1e300"
    lines[40] = ",".join(row)
    csv.write_text("\n".join(lines))
    assert main(["identify", "3x-fully-actuated", str(csv), "-o", str(tmp_path / "i.json")]) == 2
    err = capsys.readouterr().err
    assert "f1: sample 39 (t = " in err and "is 1e+300 N, out of range (|f1| <= 1e+06 N)" in err, err
    assert not (tmp_path / "i.json").exists()
