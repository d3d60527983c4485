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

/// Three reduced angles (the 10-joint neck of the benchmarks, PCTC on x, y, gamma): each refined
/// point warm-started from a neighbour's equilibrium. Where the adaptive map and the full grid
/// find the same equilibrium, they classify it alike. They may differ, and each equilibrium
/// either finds is then checked on the model (torque residual, tensions >= f_min): (a) only one
/// finds an equilibrium, the other's solver missing it (the full grid cold-starts every point
/// after a failure in its row, the adaptive map starts from its nearest earlier equilibrium), or
/// (b) both find one, on two branches (the 10 joints' statics at 3 reduced angles have several
/// solutions, and a warm start stays on its neighbour's).
#[test]
fn an_adaptive_map_of_three_reduced_angles_warm_starts_to_the_full_grids_equilibria() {
    let robot = presets::chain(10, 4).unwrap();
    let outputs = Outputs::parse("xyg").unwrap();
    let points = 11;
    let axis = linspace(-60f64.to_radians(), 60f64.to_radians(), points);
    let axes = [axis.clone(), axis.clone(), axis];
    let map = |refine| {
        let options = MapOptions { threads: 2, refine, ..Default::default() };
        reduced_angle_map(&robot, &pctc(&robot, outputs), outputs, &axes, &options).unwrap()
    };
    let (full, fast) = (map(None), map(Some(4)));
    let n = robot.n_joints();
    let groups = robot.metamodules().groups;
    // an equilibrium of a map at point p, checked on the model without the solver: its three
    // reduced angles, and tensions (linear in the torques, d(alpha, 0) = Z f: least squares
    // over the n torque equations) that balance it exactly, the lowest at f_min
    let nc = robot.n_cables();
    let check_equilibrium = |m: &StabilityMap, p: usize| {
        let alpha = &m.alpha[p * n..(p + 1) * n];
        for (k, g) in groups.iter().enumerate() {
            assert!((alpha[g[0]] - axes[k][p / points.pow(2 - k as u32) % points]).abs() < 1e-12, "point {p}: reduced angle {k}");
        }
        let at_rest = robot.static_residual(alpha, &vec![0.0; nc], None).unwrap();
        let z = nalgebra::DMatrix::from_fn(n, nc, |i, j| {
            let mut unit = vec![0.0; nc];
            unit[j] = 1.0;
            at_rest[i] - robot.static_residual(alpha, &unit, None).unwrap()[i]
        });
        let d = nalgebra::DVector::from_column_slice(&at_rest);
        let f = z.clone().svd(true, true).solve(&d, 1e-12).unwrap();
        let residual = (&z * &f - &d).amax();
        // the solver accepts 1e-7 N m at its iteration cap (1e3 x its tolerance); not an equilibrium: ~0.1 N m
        assert!(residual < 1e-6, "point {p}: torque residual {residual:e} N m");
        let lowest = f.min();
        assert!((lowest - 10.0).abs() < 1e-6, "point {p}: lowest tension {lowest} N, f_min 10 N");
    };
    let (mut evaluated, mut same, mut branches, mut only_fast, mut only_full) = (0, 0, 0, 0, 0);
    for p in 0..full.status.len() {
        if !fast.evaluated[p] {
            continue;
        }
        evaluated += 1;
        let has = |m: &StabilityMap| m.alpha[p * n].is_finite();
        let (a_fast, a_full) = (&fast.alpha[p * n..(p + 1) * n], &full.alpha[p * n..(p + 1) * n]);
        match (has(&fast), has(&full)) {
            (true, true) if a_fast.iter().zip(a_full).all(|(a, b)| close(*a, *b, 1e-7)) => {
                same += 1;
                assert_eq!(fast.status[p], full.status[p], "point {p}");
                assert_eq!(unstable(&fast, p), unstable(&full, p), "point {p}: {} vs {}", fast.max_real[p], full.max_real[p]);
            }
            (true, true) => {
                branches += 1;
                check_equilibrium(&fast, p);
                check_equilibrium(&full, p);
            }
            (false, false) => assert_eq!(fast.status[p], full.status[p], "point {p}"),
            (true, false) => {
                only_fast += 1;
                check_equilibrium(&fast, p);
            }
            (false, true) => {
                only_full += 1;
                check_equilibrium(&full, p);
            }
        }
    }
    println!(
        "chain(10, 4), {points}^3, coarse step 4: {evaluated} of {} points evaluated; the same equilibrium at {same}, \
         two branches at {branches}, an equilibrium only in the adaptive map at {only_fast}, only on the full grid at \
         {only_full}; unstable share {:.4} vs {:.4}",
        full.status.len(),
        fast.unstable_share(),
        full.unstable_share()
    );
    // 1,206 evaluated, 1,069 the same, 2 on two branches, 94 only adaptive, 9 only full when written
    assert!(evaluated < full.status.len() && same > evaluated * 8 / 10, "{same} of {evaluated}");
    assert!(branches <= evaluated / 100, "{branches} points on two branches");
    // the unstable shares differ by the points classified otherwise (evaluated or filled) at most
    let differ = (0..full.status.len()).filter(|&p| full.status[p] != fast.status[p] || unstable(&full, p) != unstable(&fast, p)).count();
    let feasible = full.feasible.iter().filter(|f| **f).count().min(fast.feasible.iter().filter(|f| **f).count()) as f64;
    let shares = (fast.unstable_share(), full.unstable_share());
    assert!((shares.0 - shares.1).abs() <= differ as f64 / feasible, "unstable share {shares:?}, {differ} points differ");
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
