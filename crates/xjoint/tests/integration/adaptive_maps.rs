//! Adaptive maps (`refine: Some(step)`) held to the full grid: every point the
//! refinement evaluates is classified as on the full grid (status, stable or
//! not, feasible or not) with the same values; the points it fills differ from
//! the full grid only where a region is smaller than a coarse cell (the
//! refinement's own unit tests build such a case), and the unstable and
//! feasible shares agree within those points.

use crate::support::linspace;
use xjoint::analysis::maps::{reduced_angle_map, MapOptions, PointStatus, StabilityMap};
use xjoint::analysis::{feasible_workspace_map, WorkspaceMap, WorkspaceOptions};
use xjoint::{presets, Error, Gains, Outputs, Robot, TaskController, TaskLaw, TensionLimits};

fn pctc(robot: &Robot, outputs: Outputs) -> TaskController {
    TaskController::new(robot, TaskLaw::Pctc, outputs, Gains::from_omega(10.0, outputs.len()), TensionLimits { f_min: 10.0, f_max: None })
        .unwrap()
}

fn stability(robot: &Robot, axes: &[Vec<f64>], refine: Option<usize>, threads: usize) -> StabilityMap {
    let outputs = Outputs::parse("xy").unwrap();
    let options = MapOptions { threads, refine, ..Default::default() };
    reduced_angle_map(robot, &pctc(robot, outputs), outputs, axes, &options).unwrap()
}

fn unstable(m: &StabilityMap, p: usize) -> bool {
    m.feasible[p] && m.max_real[p] > -1e-9
}

/// Relative closeness of two results of the same point (NaN matches NaN).
fn close(a: f64, b: f64, tol: f64) -> bool {
    (a.is_nan() && b.is_nan()) || (a - b).abs() <= tol * b.abs().max(1.0)
}

#[test]
fn an_adaptive_stability_map_classifies_as_the_full_grid() {
    for name in ["3j3c-prototype", "3j3c-degenerate"] {
        let robot = presets::load(name).unwrap();
        let axis = linspace(-80f64.to_radians(), 80f64.to_radians(), 41);
        let axes = [axis.clone(), axis];
        let full = stability(&robot, &axes, None, 2);
        let fast = stability(&robot, &axes, Some(8), 2);
        assert!(full.evaluated.iter().all(|e| *e));
        let n = robot.n_joints();
        let (mut evaluated, mut differ) = (0, 0);
        for p in 0..41 * 41 {
            let same_class = full.status[p] == fast.status[p] && unstable(&full, p) == unstable(&fast, p);
            if fast.evaluated[p] {
                evaluated += 1;
                assert!(
                    same_class,
                    "{name} point {p}: {:?} {} vs full {:?} {}",
                    fast.status[p], fast.max_real[p], full.status[p], full.max_real[p]
                );
                assert!(close(fast.max_real[p], full.max_real[p], 1e-6), "{name} point {p}: {} vs {}", fast.max_real[p], full.max_real[p]);
                assert!(close(fast.det_jc[p], full.det_jc[p], 1e-9));
                for (a, b) in fast.alpha[p * n..(p + 1) * n].iter().zip(&full.alpha[p * n..(p + 1) * n]) {
                    assert!(close(*a, *b, 1e-7), "{name} point {p}: alpha {a} vs {b}");
                }
            } else {
                differ += usize::from(!same_class);
                // a filled point: the class of its cell, its values between its corners'
                assert_eq!(fast.feasible[p], fast.status[p] == PointStatus::Ok);
                assert_eq!(fast.max_real[p].is_nan(), !fast.feasible[p]);
            }
        }
        let feasible = full.feasible.iter().filter(|f| **f).count() as f64;
        let shares = (fast.unstable_share(), full.unstable_share());
        println!(
            "{name}: 41 x 41, coarse step 8: {evaluated} points evaluated of 1681, {differ} filled points classified otherwise; unstable share {:.4} vs {:.4}",
            shares.0, shares.1
        );
        assert!(evaluated < 1681 * 7 / 10, "{name}: {evaluated} of 1681 evaluated");
        // the filled points are an approximation: a boundary that crosses no evaluated point of a
        // coarse cell is not seen (18 of 1,681 on the prototype when this bound was set)
        assert!(differ <= 1681 / 50, "{name}: {differ} filled points differ from the full grid");
        assert!((shares.0 - shares.1).abs() <= (differ as f64 + 1.0) / feasible, "{name}: unstable share {shares:?}");
    }
}

#[test]
fn an_adaptive_map_does_not_depend_on_the_number_of_threads() {
    let robot = presets::load("3j3c-prototype").unwrap();
    let axis = linspace(-80f64.to_radians(), 80f64.to_radians(), 25);
    let axes = [axis.clone(), axis];
    let (one, two) = (stability(&robot, &axes, Some(4), 1), stability(&robot, &axes, Some(4), 2));
    assert_eq!(one.status, two.status);
    assert_eq!(one.evaluated, two.evaluated);
    let same = |a: &[f64], b: &[f64]| a.iter().zip(b).all(|(x, y)| x.to_bits() == y.to_bits() || (x.is_nan() && y.is_nan()));
    assert!(same(&one.max_real, &two.max_real) && same(&one.alpha, &two.alpha) && same(&one.det_jc, &two.det_jc));
}

fn workspace(robot: &Robot, axes: &[Vec<f64>], refine: Option<usize>) -> WorkspaceMap {
    let options = WorkspaceOptions { f_min: 5.0, f_max: 60.0, threads: 2, refine, ..Default::default() };
    feasible_workspace_map(robot, axes, &options).unwrap().1
}

#[test]
fn adaptive_workspaces_classify_as_the_full_grid() {
    // tension-feasible (2 reduced angles) and wrench-feasible (3 joint angles)
    for (name, points, step) in [("3j3c-prototype", 33, 8), ("3x-fully-actuated", 13, 4)] {
        let robot = presets::load(name).unwrap();
        let dims = robot.metamodules().groups.len();
        let axes = vec![linspace(-70f64.to_radians(), 70f64.to_radians(), points); dims];
        let full = workspace(&robot, &axes, None);
        let fast = workspace(&robot, &axes, Some(step));
        let total = full.feasible.len();
        let (mut evaluated, mut differ) = (0, 0);
        for p in 0..total {
            if fast.evaluated[p] {
                evaluated += 1;
                assert_eq!(fast.feasible[p], full.feasible[p], "{name} point {p}");
                assert!(close(fast.margin[p], full.margin[p], 1e-6), "{name} point {p}: margin {} vs {}", fast.margin[p], full.margin[p]);
                assert!(close(fast.max_tension[p], full.max_tension[p], 1e-6));
            } else {
                differ += usize::from(fast.feasible[p] != full.feasible[p]);
            }
        }
        println!(
            "{name}: {total} points, coarse step {step}: {evaluated} evaluated, {differ} filled points differ; share {:.4} vs {:.4}",
            fast.feasible_share(),
            full.feasible_share()
        );
        assert!(evaluated < total, "{name}: every point evaluated");
        assert!(differ <= total / 100, "{name}: {differ} filled points differ");
        assert!((fast.feasible_share() - full.feasible_share()).abs() <= (differ as f64 + 0.5) / total as f64);
    }
}

#[test]
fn a_coarse_step_below_two_is_refused_by_name() {
    let robot = presets::load("3j3c-prototype").unwrap();
    let outputs = Outputs::parse("xy").unwrap();
    let axis = linspace(-0.5, 0.5, 5);
    let axes = [axis.clone(), axis];
    for step in [0, 1] {
        let options = MapOptions { refine: Some(step), ..Default::default() };
        let e = reduced_angle_map(&robot, &pctc(&robot, outputs), outputs, &axes, &options).unwrap_err();
        assert!(matches!(&e, Error::Input { quantity, .. } if quantity == "refine"), "{e}");
        let e = feasible_workspace_map(&robot, &axes, &WorkspaceOptions { refine: Some(step), ..Default::default() }).unwrap_err();
        assert!(matches!(&e, Error::Input { quantity, .. } if quantity == "refine"), "{e}");
    }
}
