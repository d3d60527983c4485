//! Inputs that used to panic, abort or be accepted silently (see also
//! benchmarks/bad_input_examples.py) are clear errors naming the quantity:
//! huge counts, runs whose log would not fit, a control period longer than the
//! run, unbounded substeps, an infinite tolerance, a wall normal of NaN, a
//! controller of another robot, a reference of the wrong size.

use xjoint::control::trajectory::Trajectory;
use xjoint::sim::{simulate, SimOptions};
use xjoint::{
    presets, ControllerConfig, ControllerKind, EquilibriumOptions, Gains, Outputs, Robot, RobotSpec, Target, TaskController, TaskLaw,
    TensionLimits,
};

fn message<T>(r: xjoint::Result<T>) -> String {
    match r {
        Ok(_) => panic!("accepted"),
        Err(e) => e.to_string(),
    }
}

#[test]
fn huge_counts_are_refused_before_anything_is_sized_from_them() {
    let mut spec = RobotSpec::from_toml_str(presets::text("2j2c").unwrap(), "2j2c").unwrap();
    spec.joints = 4_611_686_018_427_387_904;
    assert!(message(Robot::from_spec(spec)).contains("joints: at most 1000 X-joints"));
    assert!(message(presets::chain(usize::MAX, 2)).contains("n_joints"));
    assert!(message(presets::chain(100_000, 2)).contains("1 to 1000 joints"));
    assert_eq!(presets::chain(1000, 2).unwrap().n_joints(), 1000);
}

fn pctc_2j2c() -> (Robot, TaskController, Trajectory) {
    let robot = presets::load("2j2c").unwrap();
    let ctrl = TaskController::new(
        &robot,
        TaskLaw::Pctc,
        Outputs::parse("x").unwrap(),
        Gains::from_omega(10.0, 1),
        TensionLimits { f_min: 10.0, f_max: None },
    )
    .unwrap();
    let x = robot.end_effector(&[0.3, 0.3]).unwrap()[0];
    (robot, ctrl, Trajectory::new(&[x]).unwrap())
}

#[test]
fn runs_that_cannot_be_logged_or_have_no_period_are_refused() {
    let (robot, mut ctrl, path) = pctc_2j2c();
    let run = |ctrl: &mut TaskController, options: SimOptions| message(simulate(&robot, ctrl, &path, None, &[0.3, 0.3], &options));
    // (simulated time, control period, substeps) -> what the error names
    let cases = [
        ((1e300, 1e-3, 10), "duration / control_period"),
        ((1e9, 1e-3, 10), "a run logs at most"),
        ((1.0, 1e-12, 10), "control periods"),
        ((0.5, 1.0, 10), "longer than the duration"),
        ((0.5, 1e-3, 1_000_000_000), "substeps"),
    ];
    for ((simulated, control_period, substeps), expected) in cases {
        let options = SimOptions { duration: simulated, control_period, substeps, ..Default::default() };
        let e = run(&mut ctrl, options);
        assert!(e.contains(expected), "{e}");
    }
    let wrong = Trajectory::new(&[0.0, 0.0]).unwrap();
    let e = message(simulate(&robot, &mut ctrl, &wrong, None, &[0.3, 0.3], &SimOptions { duration: 0.5, ..Default::default() }));
    assert!(e.contains("trajectory: has 2 coordinates, the controller follows 1"), "{e}");
}

#[test]
fn a_controller_of_another_robot_is_refused() {
    let (robot, _, path) = pctc_2j2c();
    let other = presets::load("3j3c-prototype").unwrap();
    let mut foreign = ControllerConfig::of_kind(ControllerKind::Pctc).build(&other).unwrap();
    let e = message(simulate(&robot, foreign.as_mut(), &path, None, &[0.3, 0.3], &SimOptions { duration: 0.5, ..Default::default() }));
    assert!(e.contains("controller: made for a robot of 3 joints and 3 cables"), "{e}");
    let degenerate = presets::load("3j3c-degenerate").unwrap();
    let six = ControllerConfig { outputs: Some("xyg".into()), ..ControllerConfig::of_kind(ControllerKind::Pctc) };
    let map = xjoint::analysis::maps::reduced_angle_map(
        &other,
        six.build(&presets::load("6j4c").unwrap()).unwrap().as_ref(),
        Outputs::parse("xy").unwrap(),
        &[vec![0.0], vec![0.0]],
        &Default::default(),
    );
    assert!(message(map).contains("made for a robot of 6 joints"));
    // the same sizes, other parameters: a controller's own model is allowed (seed 003 Table 3)
    let own = ControllerConfig::of_kind(ControllerKind::Pctc).build(&degenerate).unwrap();
    assert!(xjoint::analysis::maps::reduced_angle_map(
        &other,
        own.as_ref(),
        Outputs::parse("xy").unwrap(),
        &[vec![0.0], vec![0.0]],
        &Default::default()
    )
    .is_ok());
}

#[test]
fn bad_solver_settings_and_signs_are_refused() {
    let robot = presets::load("2j2c").unwrap();
    let infinite = EquilibriumOptions { tolerance: f64::INFINITY, ..Default::default() };
    assert!(message(robot.equilibrium(&[Target::X(0.1)], &infinite)).contains("tolerance"));
    let none = EquilibriumOptions { max_iterations: 0, ..Default::default() };
    assert!(message(robot.equilibrium(&[Target::X(0.1)], &none)).contains("max_iterations"));
    let mut config = ControllerConfig::of_kind(ControllerKind::ContactSupervisor);
    config.wall_normal_sign = Some(f64::NAN);
    assert!(message(config.build(&presets::load("4j3c-force").unwrap())).contains("wall_normal_sign: must be +1 or -1"));
    let text = "kind = \"pctc\"\nomega = \"fast\"";
    assert!(message(ControllerConfig::from_toml_str(text)).contains("controller.omega: expected a number"));
    assert!(message(ControllerConfig::from_toml_str("kind = \"pid\"")).contains("controller.kind: unknown controller 'pid'"));
    assert!(message(ControllerConfig::from_toml_str("kind = \"pctc\"\nomga = 3.0")).contains("controller.omga: unknown key"));
}

#[test]
fn a_gravity_of_three_components_is_refused() {
    let text = presets::text("2j2c").unwrap().replacen("gravity = [0.0, 0.0]", "gravity = [0.0, -9.81, 1.0]", 1);
    assert_ne!(text, presets::text("2j2c").unwrap());
    let e = message(Robot::from_toml_str(&text, "2j2c"));
    assert!(e.contains("expected [g_x, g_y] (m/s^2), got 3 values"), "{e}");
    let two = presets::text("2j2c").unwrap().replacen("gravity = [0.0, 0.0]", "gravity = [0, -9.81]", 1);
    assert_eq!(Robot::from_toml_str(&two, "2j2c").unwrap().gravity(), [0.0, -9.81]);
}

#[test]
fn an_interrupt_stops_maps_and_runs() {
    use xjoint::analysis::maps::{reduced_angle_map, MapOptions};
    use xjoint::analysis::{tension_feasible_map, WorkspaceOptions};
    let interrupt = xjoint::Interrupt::new();
    interrupt.interrupt();
    let robot = presets::load("3j3c-prototype").unwrap();
    let ctrl = ControllerConfig::of_kind(ControllerKind::Pctc).build(&robot).unwrap();
    let axes = [vec![0.0, 0.1], vec![0.0, 0.1]];
    let maps = MapOptions { interrupt: Some(interrupt.clone()), ..Default::default() };
    assert!(matches!(
        reduced_angle_map(&robot, ctrl.as_ref(), Outputs::parse("xy").unwrap(), &axes, &maps),
        Err(xjoint::Error::Interrupted { .. })
    ));
    let ws = WorkspaceOptions { interrupt: Some(interrupt.clone()), ..Default::default() };
    assert!(matches!(tension_feasible_map(&robot, &axes, &ws), Err(xjoint::Error::Interrupted { .. })));
    let (robot, mut ctrl, path) = pctc_2j2c();
    let options = SimOptions { interrupt: Some(interrupt), ..Default::default() };
    assert!(matches!(simulate(&robot, &mut ctrl, &path, None, &[0.3, 0.3], &options), Err(xjoint::Error::Interrupted { .. })));
}

#[test]
fn a_rest_pose_past_the_joint_range_is_refused() {
    // ten 3-X joints with the 3-X robot's soft upper springs: gravity buckles the chain, and the
    // energy minimum lies past the joint stops (it used to come back at -356 deg)
    let base = presets::load("3x-fully-actuated").unwrap();
    let mut spec = base.spec().clone();
    spec.joints = 10;
    spec.springs.k_left = xjoint::model::spec::PerItem::Same(200.0);
    spec.springs.k_right = xjoint::model::spec::PerItem::Same(200.0);
    spec.friction.f_s = None;
    spec.elasticity = None;
    spec.cables = xjoint::routing_cables(xjoint::RoutingStrategy::Hybrid, &[3, 3, 4]).unwrap();
    let soft = Robot::from_spec(spec.clone()).unwrap();
    let m = message(soft.rest_pose(None));
    assert!(m.contains("joint range") && m.contains("geometry.joint_limit_deg"), "{m}");
    // stiff springs hold it: a rest pose inside the range
    spec.springs.k_left = xjoint::model::spec::PerItem::Same(5000.0);
    spec.springs.k_right = xjoint::model::spec::PerItem::Same(5000.0);
    let stiff = Robot::from_spec(spec).unwrap();
    let rest = stiff.rest_pose(None).unwrap();
    assert!(rest.alpha.iter().all(|a| a.abs() <= stiff.alpha_limit()), "{:?}", rest.alpha);
}

#[test]
fn a_motor_inertia_that_swamps_the_bars_is_named() {
    // motor_inertia = 1e30 used to come back as "mass matrix: not positive definite (check the masses)"
    let base = presets::text("3x-fully-actuated").unwrap();
    let text = base.replacen("motor_inertia = 1.0e-5", "motor_inertia = 1e30", 1);
    assert_ne!(text, base);
    let e = message(Robot::from_toml_str(&text, "3x"));
    assert!(e.contains("actuation.motor_inertia: 1e30 kg m^2 reflects") && e.contains("ill-conditioned"), "{e}");
    // a heavy but sane motor is accepted, and its mass matrix factors
    let heavy = Robot::from_toml_str(&base.replacen("motor_inertia = 1.0e-5", "motor_inertia = 1.0e-2", 1), "3x").unwrap();
    let mut data = heavy.create_data();
    heavy.evaluate(&mut data, &[0.1, -0.2, 0.3], &[0.0; 3]).unwrap();
    assert!(data.factor_mass().is_ok());
}

#[test]
fn an_interrupt_stops_rest_poses_equilibria_and_linearisations() {
    let interrupt = xjoint::Interrupt::new();
    interrupt.interrupt();
    let robot = presets::load("3j3c-prototype").unwrap();
    let interrupted = |e: xjoint::Error| matches!(e, xjoint::Error::Interrupted { .. });
    assert!(interrupted(robot.rest_pose_with(None, Some(&interrupt)).unwrap_err()));
    let options = EquilibriumOptions { interrupt: Some(interrupt.clone()), ..Default::default() };
    let targets = [Target::X(-0.05), Target::Y(0.25)];
    assert!(interrupted(robot.equilibrium(&targets, &options).unwrap_err()));
    let eq = robot.equilibrium(&targets, &EquilibriumOptions::default()).unwrap();
    let mut ctrl = ControllerConfig::of_kind(ControllerKind::Pctc).build(&robot).unwrap();
    let q = robot.end_effector(&eq.alpha).unwrap();
    let r = xjoint::Reference { q: &q[..2], q_dot: &[0.0; 2], q_ddot: &[0.0; 2], force: None };
    let state0 = vec![0.0; ctrl.n_state()];
    let sampled = xjoint::analysis::linearize_discrete_state_space(
        &robot,
        ctrl.as_mut(),
        &eq.alpha,
        &state0,
        &r,
        None,
        1e-3,
        100_000,
        1e-7,
        Some(&interrupt),
    );
    assert!(interrupted(sampled.unwrap_err()));
    // a time budget already spent is an interrupt too; an unset one lets the call finish and
    // reports every unit of its work done
    let spent = xjoint::Interrupt::with_deadline(std::time::Instant::now());
    assert!(interrupted(robot.rest_pose_with(None, Some(&spent)).unwrap_err()));
    let free = xjoint::Interrupt::new();
    robot.rest_pose_with(None, Some(&free)).unwrap();
    let (done, total) = free.progress();
    assert!(done == total && total > 0, "{done} of {total}");
}

#[test]
fn negative_gains_are_refused() {
    let robot = presets::load("3j3c-prototype").unwrap();
    for key in ["kp", "kd", "ki"] {
        let text = format!("kind = \"pctc\"\n{key} = [30.0, -1.0]");
        let e = message(ControllerConfig::from_toml_str(&text).unwrap().build(&robot));
        assert!(e.contains(&format!("controller.{key}[1]: must be finite and >= 0, got -1")), "{e}");
    }
    let e = message(
        ControllerConfig::from_toml_str("kind = \"phfmc\"\nki_force = -10.0").unwrap().build(&presets::load("4j3c-force").unwrap()),
    );
    assert!(e.contains("controller.ki_force[0]"), "{e}");
    assert!(ControllerConfig::from_toml_str("kind = \"pctc\"\nki = 0.0").unwrap().build(&robot).is_ok());
}
