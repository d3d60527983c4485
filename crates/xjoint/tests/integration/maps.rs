//! Stability maps held to a point-by-point reference: at every point of a small
//! map, the map's answer (warm-started equilibria, the closed-form
//! linearisation, deflated designed poles, the hand-written QR iteration) is
//! the one of a fresh equilibrium solve, the differenced controller and
//! nalgebra's eigenvalues; and the map is the same with one or two threads.

use crate::support::linspace;

use xjoint::analysis::linearize;
use xjoint::analysis::maps::{reduced_angle_map, MapOptions, PointStatus, StabilityMap};
use xjoint::{presets, Controller, EquilibriumOptions, Gains, Outputs, Reference, Robot, Target, TaskController, TaskLaw, TensionLimits};

fn pctc(robot: &Robot, outputs: Outputs) -> TaskController {
    TaskController::new(robot, TaskLaw::Pctc, outputs, Gains::from_omega(10.0, outputs.len()), TensionLimits { f_min: 10.0, f_max: None })
        .unwrap()
}

fn map(robot: &Robot, ctrl: &TaskController, outputs: Outputs, threads: usize) -> StabilityMap {
    let axis: Vec<f64> = linspace(-80f64.to_radians(), 80f64.to_radians(), 9);
    let options = MapOptions { f_min: 10.0, threads, ..Default::default() };
    reduced_angle_map(robot, ctrl, outputs, &[axis.clone(), axis], &options).unwrap()
}

/// Largest real part of the eigenvalues by nalgebra's (allocating) Schur decomposition.
fn nalgebra_max_real(a: &nalgebra::DMatrix<f64>) -> f64 {
    a.complex_eigenvalues().iter().map(|z| z.re).fold(f64::NEG_INFINITY, f64::max)
}

#[test]
fn map_points_equal_the_differenced_linearisation_at_a_fresh_equilibrium() {
    for name in ["3j3c-degenerate", "3j3c-prototype"] {
        let robot = presets::load(name).unwrap();
        let outputs = Outputs::parse("xy").unwrap();
        let ctrl = pctc(&robot, outputs);
        let m = map(&robot, &ctrl, outputs, 2);
        let n = robot.n_joints();
        let axis = linspace(-80f64.to_radians(), 80f64.to_radians(), 9);
        let (mut checked, mut unstable) = (0, 0);
        for p in 0..m.max_real.len() {
            let reduced = [axis[p / 9], axis[p % 9]];
            let options = EquilibriumOptions { f_min: 10.0, ..Default::default() };
            let fresh = robot.equilibrium(&[Target::Reduced(0, reduced[0]), Target::Reduced(1, reduced[1])], &options);
            if m.status[p] == PointStatus::NoEquilibrium {
                assert!(fresh.is_err(), "{name} point {p}: the map finds no equilibrium, a fresh solve does");
                continue;
            }
            if !m.feasible[p] {
                continue;
            }
            let eq = fresh.unwrap_or_else(|e| panic!("{name} point {p}: the map has an equilibrium, a fresh solve fails: {e}"));
            let alpha = &m.alpha[p * n..(p + 1) * n];
            for (a, b) in alpha.iter().zip(&eq.alpha) {
                assert!((a - b).abs() < 1e-8, "{name} point {p}: equilibrium {alpha:?} vs {:?}", eq.alpha);
            }
            let ee = robot.end_effector(&eq.alpha).unwrap();
            let r = Reference { q: &[ee[0], ee[1]], q_dot: &[0.0; 2], q_ddot: &[0.0; 2], force: None };
            let mut differenced = pctc(&robot, outputs);
            let a = linearize(&robot, &mut differenced, &eq.alpha, &[0.0; 2], &r, None, 1e-6).unwrap();
            let reference = nalgebra_max_real(&a);
            let tol = 1e-4 * reference.abs().max(1.0);
            assert!((m.max_real[p] - reference).abs() < tol, "{name} point {p}: map {} vs reference {reference}", m.max_real[p]);
            checked += 1;
            unstable += usize::from(reference > 1e-9);
            assert_eq!(differenced.state(), &[0.0; 2]);
        }
        assert!(checked > 40, "{name}: only {checked} feasible points of 81");
        println!("{name}: {checked} points checked, {unstable} unstable");
    }
}

#[test]
fn a_map_does_not_depend_on_the_number_of_threads() {
    let robot = presets::load("3j3c-prototype").unwrap();
    let outputs = Outputs::parse("xy").unwrap();
    let ctrl = pctc(&robot, outputs);
    let (one, two) = (map(&robot, &ctrl, outputs, 1), map(&robot, &ctrl, outputs, 2));
    assert_eq!(one.status, two.status);
    let same = |a: &[f64], b: &[f64]| a.iter().zip(b).all(|(x, y)| x.to_bits() == y.to_bits() || (x.is_nan() && y.is_nan()));
    assert!(same(&one.max_real, &two.max_real) && same(&one.alpha, &two.alpha) && same(&one.det_jc, &two.det_jc));
}

#[test]
fn a_map_refuses_axes_that_do_not_match_the_metamodules() {
    let robot = presets::load("3j3c-degenerate").unwrap();
    let outputs = Outputs::parse("xy").unwrap();
    let err = reduced_angle_map(&robot, &pctc(&robot, outputs), outputs, &[vec![0.0, 0.1]], &MapOptions::default()).unwrap_err();
    assert!(err.to_string().contains("axes"), "{err}");
}
