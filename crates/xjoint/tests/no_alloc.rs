//! Evaluating the model and forward dynamics in a workspace allocates nothing
//! (a counting global allocator checks it).

#[path = "support/counting_allocator.rs"]
mod counting_allocator;
use counting_allocator::allocations;

#[test]
fn update_and_forward_dynamics_do_not_allocate() {
    for name in xjoint::presets::names() {
        let robot = xjoint::presets::load(name).unwrap();
        let n = robot.n_joints();
        let mut data = robot.create_data();
        let alpha: Vec<f64> = (0..n).map(|i| 0.2 * (i as f64).sin()).collect();
        let alpha_dot = vec![0.3; n];
        let tensions = vec![15.0; robot.n_cables()];
        let f_ext = [1.0, -2.0];
        let mut acc = vec![0.0; n];
        let before = allocations();
        for _ in 0..10 {
            robot.evaluate(&mut data, &alpha, &alpha_dot).unwrap();
            robot.forward_dynamics_into(&mut data, &tensions, Some(&f_ext), &mut acc).unwrap();
        }
        let after = allocations();
        assert_eq!(after - before, 0, "{name}: allocations in the hot path");
    }
}

#[test]
fn closed_form_tension_distribution_does_not_allocate() {
    let robot = xjoint::presets::load("6j4c").unwrap();
    let p = robot.projection(&[0.1, 0.2, -0.1, 0.3, 0.2, -0.2]).unwrap();
    let mut tda = xjoint::Tda::new(4);
    let gamma = [0.5, -0.2, 0.1];
    let lower = [10.0; 4];
    let upper = [500.0; 4];
    tda.solve(&p.pz, &gamma, &lower, Some(&upper), xjoint::UpperBound::Saturate).unwrap();
    let before = allocations();
    for _ in 0..10 {
        tda.solve(&p.pz, &gamma, &lower, Some(&upper), xjoint::UpperBound::Saturate).unwrap();
    }
    assert_eq!(allocations() - before, 0);
}

#[test]
fn qp_resolve_allocations_are_counted() {
    // Clarabel re-solves with updated data; report how many allocations a re-solve makes.
    let robot = xjoint::presets::load("6j4c").unwrap();
    let p = robot.projection(&[0.1, 0.2, -0.1, 0.3, 0.2, -0.2]).unwrap();
    let mut qp = xjoint::QpTda::new(3, 4, true).unwrap();
    let (gamma, lower, upper) = ([0.5, -0.2, 0.1], [10.0; 4], [500.0; 4]);
    qp.solve(&p.pz, &gamma, &lower, Some(&upper)).unwrap();
    let before = allocations();
    let f = qp.solve(&p.pz, &gamma, &lower, Some(&upper)).unwrap();
    let count = allocations() - before;
    println!("QP re-solve: {count} allocations inside Clarabel");
    assert!(f.len() == 4);
}

#[test]
fn controller_steps_do_not_allocate() {
    use xjoint::{
        Admittance, Controller, Gains, JointCtc, JointCtcOptions, Measurement, Outputs, Phfmc, Reference, TaskController, TaskLaw,
        TensionLimits,
    };
    let robot = xjoint::presets::load("4j3c-force").unwrap();
    let xy = Outputs::parse("xy").unwrap();
    let lim = TensionLimits { f_min: 10.0, f_max: Some(92.3) };
    let alpha = [0.1, 0.2, 0.3, -0.2];
    let ee = robot.end_effector(&alpha).unwrap();
    let q = [ee[0] + 0.01, ee[1]];
    let f_ext = [2.0, 0.1];
    let m = Measurement { alpha: &alpha, alpha_dot: &[0.1, -0.1, 0.2, 0.0], f_ext: Some(&f_ext) };
    let r = Reference { q: &q, q_dot: &[0.0; 2], q_ddot: &[0.0; 2], force: Some(&[3.0]) };
    let mut controllers: Vec<Box<dyn Controller>> = vec![
        Box::new(TaskController::new(&robot, TaskLaw::Ctc, xy, Gains::from_omega(10.0, 2), lim.clone()).unwrap()),
        Box::new(TaskController::new(&robot, TaskLaw::Pctc, xy, Gains::from_omega(10.0, 2), lim.clone()).unwrap()),
        Box::new(
            Phfmc::new(&robot, xy, Outputs::parse("x").unwrap(), Gains::from_omega(12.0, 1), vec![0.1], vec![10.0], true, lim.clone())
                .unwrap(),
        ),
        Box::new(
            Admittance::new(&robot, xy, Gains::from_omega(12.0, 2), vec![1.0; 2], vec![40.0; 2], vec![100.0; 2], lim.clone()).unwrap(),
        ),
    ];
    for c in controllers.iter_mut() {
        let _ = c.step(&m, &r, 1e-3);
        let before = allocations();
        for _ in 0..10 {
            let _ = c.step(&m, &r, 1e-3);
        }
        assert_eq!(allocations() - before, 0, "a controller step allocated");
    }
    let robot = xjoint::presets::load("3x-fully-actuated").unwrap();
    let mut ctc =
        JointCtc::new(&robot, Gains::from_omega(11.0, 3), TensionLimits { f_min: 2.0, f_max: None }, JointCtcOptions::default()).unwrap();
    let m = Measurement { alpha: &[0.1, 0.2, 0.3], alpha_dot: &[0.1, 0.0, -0.1], f_ext: None };
    let r = Reference { q: &[0.12, 0.2, 0.3], q_dot: &[0.1, 0.1, 0.0], q_ddot: &[0.5, 0.0, 0.0], force: None };
    ctc.step(&m, &r, 2e-3).unwrap();
    let before = allocations();
    for _ in 0..10 {
        ctc.step(&m, &r, 2e-3).unwrap();
    }
    assert_eq!(allocations() - before, 0, "the joint CTC step allocated");
}
