"""Simulation: seed 001 Fig. 8 behaviour, the link with the linear analysis, cobot motion."""

import numpy as np
import pytest

import xjoint
from xjoint import trajectory


def _eq(robot, deg):
    a = np.radians([deg, deg])
    return robot.equilibrium({"x": robot.end_effector(a)[0]}, f_min=10.0, start=a)


def test_fig8_ctc_diverges_and_pctc_does_not():
    robot = xjoint.Robot.preset("2j2c")
    x_end = robot.end_effector(np.radians([60.0, 60.0]))[0]
    path = trajectory.cycloidal([0.0], [x_end], 6.0)
    ctc = xjoint.simulate(robot, xjoint.TaskCtc(robot, outputs="x", omega=10.0, f_max=140.0), path, duration=8.0)
    assert ctc.stopped is not None and ctc.saturated.any()
    first = np.degrees(ctc.alpha[np.argmax(ctc.saturated)])
    assert np.all((first > 38.0) & (first < 48.0)), first
    last = np.degrees(ctc.alpha[-1])
    assert np.all((last > 40.0) & (last < 50.0)), last
    pctc = xjoint.simulate(robot, xjoint.Pctc(robot, outputs="x", omega=10.0, f_max=140.0), path, duration=8.0)
    assert pctc.stopped is None and not pctc.saturated.any()
    np.testing.assert_allclose(np.degrees(pctc.alpha[-1]), [60.0, 60.0], atol=0.05)


def test_simulated_decay_matches_the_dominant_pole():
    robot = xjoint.Robot.preset("2j2c")
    eq = _eq(robot, 20.0)
    x = robot.end_effector(eq.alpha)[0]
    model = xjoint.linearize(robot, xjoint.Pctc(robot, outputs="x", omega=10.0), eq)
    rate = model.poles().real.max()
    run = xjoint.simulate(robot, xjoint.Pctc(robot, outputs="x", omega=10.0), trajectory.Trajectory([x]), duration=3.0,
                          alpha0=eq.alpha + [1e-4, -1e-4], control_period=1e-4, substeps=2)
    dev = np.linalg.norm(run.alpha - eq.alpha, axis=1)
    sel = (run.t > 0.8) & (run.t < 2.5)
    fitted = np.polyfit(run.t[sel], np.log(dev[sel]), 1)[0]
    assert abs(fitted - rate) < 0.1 * abs(rate), (fitted, rate)
    # a configuration the analysis calls unstable grows
    eq = _eq(robot, 60.0)
    x = robot.end_effector(eq.alpha)[0]
    assert not xjoint.linearize(robot, xjoint.TaskCtc(robot, outputs="x"), eq).stable
    run = xjoint.simulate(robot, xjoint.TaskCtc(robot, outputs="x"), trajectory.Trajectory([x]), duration=1.0,
                          alpha0=eq.alpha + [1e-6, -1e-6])
    grew = np.linalg.norm(run.alpha[-1] - eq.alpha) > 1e-3 or run.stopped is not None
    assert grew


def test_cobot_moves_at_force_over_damping():
    robot = xjoint.Robot.preset("4j3c-force")
    eq = robot.equilibrium({"x": -0.12, "y": 0.33}, f_min=10.0)
    q = robot.end_effector(eq.alpha)[:2]
    ctrl = xjoint.Admittance(robot, m_d=1.0, d_d=40.0, k_d=0.0, omega=12.0)
    run = xjoint.simulate(robot, ctrl, trajectory.Trajectory(q), duration=1.5, alpha0=eq.alpha, user_force=[1.0, 0.0])
    assert run.stopped is None
    v = np.gradient(run.ee[:, 0], run.t)
    assert abs(v[-100:].mean() - 1.0 / 40.0) < 0.05 / 40.0, v[-100:].mean()


def test_admittance_and_phfmc_on_the_wall():
    robot = xjoint.Robot.preset("4j3c-force")
    eq = robot.equilibrium({"x": -0.20, "y": 0.25}, f_min=10.0)
    wall = xjoint.Wall(position=-0.22, normal_sign=1.0, stiffness=1e5, damping=200.0)
    # admittance: desired position 0.03 m behind the wall, K_d = 100 N/m -> 3 N (seed 000 §IV-A)
    path = trajectory.cycloidal([-0.20, 0.25], [-0.25, 0.25], 2.0)
    run = xjoint.simulate(robot, xjoint.Admittance(robot, m_d=1.0, d_d=40.0, k_d=100.0, omega=12.0), path,
                          duration=5.0, alpha0=eq.alpha, wall=wall)
    assert run.stopped is None
    assert abs(run.f_ext[-1, 0] - 3.0) < 0.05 * 3.0
    # contact supervisor: PCTC to the wall, then PHFMC holds 3 N while moving down along it
    path = trajectory.cycloidal([-0.20, 0.25], [-0.23, 0.25], 1.0).pause(1.0).then([-0.23, 0.15], 3.0).pause(1.0)
    run = xjoint.simulate(robot, xjoint.ContactSupervisor(robot, f_desired=3.0, omega=12.0), path, duration=6.0,
                          alpha0=eq.alpha, wall=wall)
    moving = (run.t > 2.5) & (run.t < 5.0)
    assert run.in_contact[moving].all()
    assert np.abs(run.f_ext[moving, 0] - 3.0).max() < 0.1
    assert abs(run.ee[-1, 1] - 0.15) < 1e-3


def test_butterworth_matches_scipy():
    from scipy import signal

    from xjoint import _native

    rng = np.random.default_rng(3)
    x = rng.normal(size=400).tolist()
    for fc, fs in ((30.0, 1000.0), (30.0, 500.0), (5.0, 10000.0)):
        sos, y = _native.butterworth3(fc, fs, x)
        ref = signal.butter(3, fc, fs=fs, output="sos")
        # same overall transfer function (the split into sections may differ)
        b, a = signal.sos2tf(np.asarray(sos))
        rb, ra = signal.sos2tf(ref)
        np.testing.assert_allclose(b, rb, rtol=1e-9, atol=1e-15)
        np.testing.assert_allclose(a, ra, rtol=1e-9, atol=1e-12)
        np.testing.assert_allclose(y, signal.sosfilt(ref, x), rtol=1e-8, atol=1e-12)
    with pytest.raises(xjoint.XjointError, match="filter_hz"):
        _native.butterworth3(600.0, 1000.0, [0.0])


def _wall_run(**sensors):
    from xjoint.sim import SensorOptions

    robot = xjoint.Robot.preset("4j3c-force")
    eq = robot.equilibrium({"x": -0.20, "y": 0.25}, f_min=10.0)
    wall = xjoint.Wall(position=-0.22, normal_sign=1.0, stiffness=1e5, damping=200.0)
    path = trajectory.cycloidal([-0.20, 0.25], [-0.25, 0.25], 1.0)
    return xjoint.simulate(robot, xjoint.Admittance(robot, m_d=1.0, d_d=40.0, k_d=100.0, omega=12.0), path,
                           duration=3.0, alpha0=eq.alpha, wall=wall, sensors=SensorOptions(**sensors))


def test_sensor_noise_repeats_with_its_seed_and_is_filtered():
    opts = dict(joints="encoders", joint_resolution=2 * np.pi / 2**19, velocity_filter_hz=30.0, force_noise=0.5,
                force_filter_hz=30.0)
    a, b, c = _wall_run(seed=1, **opts), _wall_run(seed=1, **opts), _wall_run(seed=2, **opts)
    assert a.stopped is None
    np.testing.assert_array_equal(a.f_measured, b.f_measured)
    assert np.abs(a.f_measured - c.f_measured).max() > 1e-3
    # the measured angles are within an encoder step of the truth (in alpha, about 2 steps)
    assert np.abs(a.alpha_measured - a.alpha).max() < 4 * 2 * np.pi / 2**19
    # the filter removes most of the 0.5 N noise: residual about the true force
    resid = (a.f_measured - a.f_ext)[a.t > 2.0, 0]
    assert resid.std() < 0.5 * 0.5, resid.std()
    # and the run still settles at K_d delta = 3 N
    assert abs(a.f_ext[-200:, 0].mean() - 3.0) < 0.15


def test_elastic_3x_joint_ctc_with_motor_encoder_estimate():
    from xjoint.sim import PlantOptions, SensorOptions

    robot = xjoint.Robot.preset("3x-fully-actuated")
    path = trajectory.cycloidal([0.0, 0.0, 0.0], np.radians([30.0, 30.0, 30.0]), 2.0).pause(1.0)
    runs = {}
    for cables in ("rigid", "elastic"):
        ctrl = xjoint.JointCtc(robot, omega=11.0, t_min=8.5)
        runs[cables] = xjoint.simulate(robot, ctrl, path, duration=3.0, control_period=2e-3, substeps=120,
                                       plant=PlantOptions(cables=cables, motor_friction=True),
                                       sensors=SensorOptions(joints="motor-encoders", motor_resolution=2 * np.pi / 4096))
    rigid, el = runs["rigid"], runs["elastic"]
    assert rigid.stopped is None and el.stopped is None, (rigid.stopped, el.stopped)
    # rigid cables: the estimate from the motor encoders is close to the truth
    assert np.degrees(np.abs(rigid.alpha_measured - rigid.alpha)).mean() < 0.2
    # elastic cables stretch under tension and the x_c = 0 estimate is worse
    assert el.elongation.max() > 1e-3
    e_el = np.degrees(np.abs(el.alpha_measured - el.alpha)).mean()
    assert e_el > 2 * np.degrees(np.abs(rigid.alpha_measured - rigid.alpha)).mean(), e_el
    # the cable tensions follow the commands less friction and motor inertia (seed 003 Eq. 29), positive
    assert (el.cable_tensions >= 0).all() and el.cable_tensions[-100:].mean() > 5.0


def test_elastic_cables_with_semi_implicit_euler_check_the_step_and_follow_rk4():
    from xjoint.sim import PlantOptions

    robot = xjoint.Robot.preset("3x-fully-actuated")
    path = trajectory.cycloidal([0.0, 0.0, 0.0], np.radians([20.0, -10.0, 15.0]), 1.0)
    plant = PlantOptions(cables="elastic", motor_friction=True)
    # too coarse a plant step for the stiff cable modes: refused, naming the substeps needed
    with pytest.raises(ValueError, match=r"semi-implicit Euler stability limit .* of the elastic cables .*substeps >= \d+"):
        xjoint.simulate(robot, xjoint.JointCtc(robot, omega=11.0, t_min=8.5), path, duration=1.0,
                        control_period=2e-3, substeps=4, integrator="semi-implicit-euler", plant=plant)
    runs = {name: xjoint.simulate(robot, xjoint.JointCtc(robot, omega=11.0, t_min=8.5), path, duration=1.2,
                                  control_period=2e-3, substeps=200, integrator=name, plant=plant)
            for name in ("rk4", "semi-implicit-euler")}
    a, b = runs["rk4"], runs["semi-implicit-euler"]
    assert a.stopped is None and b.stopped is None, (a.stopped, b.stopped)
    assert np.degrees(np.abs(a.alpha)).max() > 15.0  # the robot moves
    assert np.degrees(np.abs(a.alpha - b.alpha)).max() < 0.01  # measured 1.5e-4 deg
    assert np.abs(a.cable_tensions - b.cable_tensions).max() < 0.05  # measured 3.4e-3 N


def test_the_sensor_model_gives_the_estimator_its_cable_parameters():
    """simulate(..., sensor_model=): Eq. 58's elastic parameters come from the sensor model, so a
    plant described without [elasticity] (rigid cables) can still run the elastic estimator."""
    from xjoint.sim import PlantOptions, SensorOptions

    model = xjoint.Robot.preset("3x-fully-actuated")
    text = xjoint.preset_toml("3x-fully-actuated")
    text = text[:text.index("[elasticity]")]  # the last table of the preset
    plant = xjoint.Robot.from_toml_string(text)
    assert "elasticity" not in plant.description()
    path = trajectory.cycloidal([0.0, 0.0, 0.0], np.radians([20.0, 20.0, 20.0]), 1.0)
    sensors = SensorOptions(joints="motor-encoders", estimator_elastic=True)
    with pytest.raises(xjoint.XjointError, match="elasticity"):
        xjoint.simulate(plant, xjoint.JointCtc(plant), path, duration=1.0, control_period=2e-3, sensors=sensors,
                        plant=PlantOptions(motor_friction=True))
    run = xjoint.simulate(plant, xjoint.JointCtc(model), path, duration=1.0, control_period=2e-3, sensors=sensors,
                          plant=PlantOptions(motor_friction=True), sensor_model=model)
    assert run.stopped is None
    # the rigid plant does not stretch, so the elastic estimate (x_c > 0 under tension) is the worse one here
    assert np.degrees(np.abs(run.alpha_measured - run.alpha)).mean() > 0.01


def test_eq58_with_the_stiffness_at_the_tension_follows_the_elastic_plant():
    """SensorOptions(estimator_stiffness_at_tension=True): Eq. 58 with k + lambda t_c instead of
    k + lambda f estimates alpha far better on the elastic plant (friction ~ k / lambda)."""
    from xjoint.sim import PlantOptions, SensorOptions

    robot = xjoint.Robot.preset("3x-fully-actuated")
    path = trajectory.cycloidal([0.0, 0.0, 0.0], np.radians([40.0, 40.0, 40.0]), 2.0).pause(0.5)
    errors = {}
    for at_tension in (False, True):
        sensors = SensorOptions(joints="motor-encoders", estimator_elastic=True, estimator_stiffness_at_tension=at_tension)
        run = xjoint.simulate(robot, xjoint.JointCtc(robot, f_max=100.0), path, duration=2.5, control_period=2e-3,
                              substeps=450, integrator="semi-implicit-euler", sensors=sensors,
                              plant=PlantOptions(cables="elastic", motor_friction=True, f_max=100.0))
        assert run.stopped is None
        errors[at_tension] = np.degrees(np.abs(run.alpha_measured - run.alpha)).mean()
    assert errors[True] < 0.3 * errors[False], errors


def test_a_controller_run_twice_gives_the_same_run():
    """simulate starts the controller from its reset state: a PCTC whose integrators a first run
    left nonzero gives the same second run (before, the second run started from the first's
    integrals and differed by 6e-5 rad in gamma on this motion)."""
    robot = xjoint.Robot.preset("4j3c-force")
    eq = robot.equilibrium({"x": -0.19, "y": 0.34}, f_min=10.0)
    p0 = robot.end_effector(eq.alpha)[:2]
    tr = trajectory.cycloidal(p0, p0 + [-0.03, -0.03], 0.2)
    ctrl = xjoint.Pctc(robot, outputs="xy", omega=12.0, f_max=92.3)
    first = xjoint.simulate(robot, ctrl, tr, duration=0.25, alpha0=eq.alpha)
    assert np.abs(ctrl.state).max() > 0.0  # the run left its integrals
    second = xjoint.simulate(robot, ctrl, tr, duration=0.25, alpha0=eq.alpha)
    np.testing.assert_array_equal(first.alpha, second.alpha)
    np.testing.assert_array_equal(first.tensions, second.tensions)
