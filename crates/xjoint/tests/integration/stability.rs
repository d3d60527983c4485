//! Closed-loop linearisation: the 2J2C results of seed 001 §3.3.1 and §4.3.1.

use xjoint::analysis::{linearize, max_real_part};
use xjoint::{presets, Controller, EquilibriumOptions, Gains, Outputs, Reference, Robot, Target, TaskController, TaskLaw, TensionLimits};

/// Largest real part of the closed-loop poles of the 2J2C at alpha_1 = alpha_2 = angle, q = x.
fn max_real(robot: &Robot, law: TaskLaw, angle: f64, omega: f64) -> f64 {
    let x = robot.end_effector(&[angle, angle]).unwrap()[0];
    let options = EquilibriumOptions { f_min: 10.0, start_alpha: Some(vec![angle, angle]), ..Default::default() };
    let eq = robot.equilibrium(&[Target::X(x)], &options).unwrap();
    let out = Outputs::parse("x").unwrap();
    let mut ctrl = TaskController::new(robot, law, out, Gains::from_omega(omega, 1), TensionLimits { f_min: 10.0, f_max: None }).unwrap();
    let r = Reference { q: &[x], q_dot: &[0.0], q_ddot: &[0.0], force: None };
    let a = linearize(robot, &mut ctrl, &eq.alpha, &[0.0], &r, None, 1e-6).unwrap();
    max_real_part(&a)
}

/// Unstable interval [first, last] (deg) on a grid of `step` deg over (0, 90).
fn unstable_interval(law: TaskLaw, step: f64) -> (f64, f64) {
    let robot = presets::load("2j2c").unwrap();
    let mut unstable = Vec::new();
    let mut deg = step;
    while deg < 90.0 {
        if max_real(&robot, law, deg.to_radians(), 10.0) > 1e-9 {
            unstable.push(deg);
        }
        deg += step;
    }
    (unstable[0], *unstable.last().unwrap())
}

#[test]
fn task_ctc_poles_contain_the_designed_triple_pole() {
    let robot = presets::load("2j2c").unwrap();
    let angle = 20f64.to_radians();
    let x = robot.end_effector(&[angle, angle]).unwrap()[0];
    let eq = robot.equilibrium(&[Target::X(x)], &EquilibriumOptions { f_min: 10.0, ..Default::default() }).unwrap();
    let mut ctrl = TaskController::new(
        &robot,
        TaskLaw::Ctc,
        Outputs::parse("x").unwrap(),
        Gains::from_omega(10.0, 1),
        TensionLimits { f_min: 10.0, f_max: None },
    )
    .unwrap();
    let r = Reference { q: &[x], q_dot: &[0.0], q_ddot: &[0.0], force: None };
    let a = linearize(&robot, &mut ctrl, &eq.alpha, &[0.0], &r, None, 1e-6).unwrap();
    assert_eq!(ctrl.state(), &[0.0]);
    let poles = a.complex_eigenvalues();
    let near = poles.iter().filter(|p| (p.re + 10.0).abs() < 0.05 && p.im.abs() < 0.05).count();
    assert_eq!(near, 3, "(s + w)^3 from K_p = 3w^2, K_d = 3w, K_i = w^3: {poles}");
}

#[test]
fn two_joint_robot_stability_intervals_of_seed001() {
    // seed 001 §3.3.1: CTC on q = x unstable for alpha in [45.8, 73.4] deg
    let (lo, hi) = unstable_interval(TaskLaw::Ctc, 0.25);
    assert!((lo - 45.8).abs() <= 1.0 && (hi - 73.4).abs() <= 1.0, "CTC unstable on [{lo}, {hi}] deg");
    // seed 001 §4.3.1: PCTC (f_v = 0.1) unstable for alpha in [71.6, 77.1] deg
    let (lo, hi) = unstable_interval(TaskLaw::Pctc, 0.25);
    assert!(lo > 70.0 && hi < 78.0, "PCTC unstable on [{lo}, {hi}] deg");
    println!("PCTC unstable on [{lo}, {hi}] deg (seed 001: [71.6, 77.1])");
}

#[test]
fn discrete_and_continuous_agree_as_the_period_goes_to_zero() {
    use xjoint::analysis::{linearize_discrete, max_modulus};
    let robot = presets::load("2j2c").unwrap();
    for (deg, law, stable) in [(20.0f64, TaskLaw::Pctc, true), (60.0, TaskLaw::Ctc, false)] {
        let angle = deg.to_radians();
        let x = robot.end_effector(&[angle, angle]).unwrap()[0];
        let options = EquilibriumOptions { f_min: 10.0, start_alpha: Some(vec![angle, angle]), ..Default::default() };
        let eq = robot.equilibrium(&[Target::X(x)], &options).unwrap();
        let make = || {
            TaskController::new(
                &robot,
                law,
                Outputs::parse("x").unwrap(),
                Gains::from_omega(10.0, 1),
                TensionLimits { f_min: 10.0, f_max: None },
            )
            .unwrap()
        };
        let r = Reference { q: &[x], q_dot: &[0.0], q_ddot: &[0.0], force: None };
        let continuous = max_real_part(&linearize(&robot, &mut make(), &eq.alpha, &[0.0], &r, None, 1e-6).unwrap());
        for period in [1e-3, 1e-4] {
            let ad = linearize_discrete(&robot, &mut make(), &eq.alpha, &[0.0], &r, None, period, 4, 1e-7).unwrap();
            let rate = max_modulus(&ad).ln() / period;
            assert_eq!(rate < 0.0, stable, "{law:?} at {deg} deg, period {period}");
            if period == 1e-4 {
                // agreement to first order in (pole x period): the zero-order hold delays by about T/2
                let tol = 0.02 * continuous.abs() + 2.0 * continuous * continuous * period;
                assert!((rate - continuous).abs() < tol, "{law:?} at {deg}: {rate} vs {continuous}");
            }
        }
    }
}

#[test]
fn closed_form_task_law_linearisation_matches_the_differenced_controller() {
    use xjoint::analysis::linearize_task_law;
    // degenerate and general robots, with gravity, springs and pulleys (prototype), several coordinates
    for (name, outputs, reduced) in [
        ("3j3c-degenerate", "xy", vec![0.5, -0.8]),
        ("3j3c-prototype", "xy", vec![0.2, -0.3]),
        ("6j4c", "xyg", vec![0.3, -0.2, 0.4]),
        ("2j2c", "y", vec![0.7]),
    ] {
        let robot = presets::load(name).unwrap();
        let out = Outputs::parse(outputs).unwrap();
        let m = out.len();
        let targets: Vec<Target> = reduced.iter().enumerate().map(|(g, v)| Target::Reduced(g, *v)).collect();
        let eq = robot.equilibrium(&targets, &EquilibriumOptions { f_min: 10.0, ..Default::default() }).unwrap();
        let ee = robot.end_effector(&eq.alpha).unwrap();
        let q: Vec<f64> = out.rows().iter().map(|r| ee[*r]).collect();
        let zeros = vec![0.0; m];
        let r = Reference { q: &q, q_dot: &zeros, q_ddot: &zeros, force: None };
        for law in [TaskLaw::Ctc, TaskLaw::Pctc] {
            let gains = Gains::from_omega(12.0, m);
            let mut ctrl = TaskController::new(&robot, law, out, gains.clone(), TensionLimits { f_min: 10.0, f_max: None }).unwrap();
            let differenced = linearize(&robot, &mut ctrl, &eq.alpha, &zeros, &r, None, 1e-6).unwrap();
            let closed = linearize_task_law(&robot, law, out, &gains, &eq.alpha, &eq.tensions, eq.min_cable).unwrap();
            let scale = differenced.amax();
            let err = (&differenced - &closed).amax() / scale;
            assert!(err < 1e-6, "{name} {law:?}: relative difference {err:e}");
        }
    }
}
