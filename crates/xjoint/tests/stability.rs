//! Closed-loop linearisation: the 2J2C results of seed 001 §3.3.1 and §4.3.1.

use xjoint::stability::{linearize, max_real_part};
use xjoint::{presets, Controller, EquilibriumOptions, Gains, Outputs, Reference, Robot, TaskController, TaskLaw, Target, TensionLimits};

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
    let mut ctrl = TaskController::new(&robot, TaskLaw::Ctc, Outputs::parse("x").unwrap(), Gains::from_omega(10.0, 1), TensionLimits { f_min: 10.0, f_max: None }).unwrap();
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
