//! Workspace metrics held to independent computations: the one-joint,
//! two-cable robot by hand (the range of z . f over the tension box), the
//! 3-X robot's wrench feasibility against the QP tension distribution at
//! sampled poses and forces, and the tension-feasible workspace against the
//! equilibrium solver point by point.

use crate::support::linspace;
use rand::{rngs::StdRng, Rng, SeedableRng};
use xjoint::analysis::{
    box_vertices, feasible_workspace_map, tension_feasible_map, workspace_kind, wrench_feasible_map, WorkspaceKind, WorkspaceOptions,
};
use xjoint::{presets, EquilibriumOptions, QpTda, Target};

/// The interval of z . f over the box [lo, hi]^2.
fn range(z: [f64; 2], lo: f64, hi: f64) -> (f64, f64) {
    let ends = |zj: f64| if zj >= 0.0 { (zj * lo, zj * hi) } else { (zj * hi, zj * lo) };
    let (a, b) = (ends(z[0]), ends(z[1]));
    (a.0 + b.0, a.1 + b.1)
}

/// The boundary between `ok` (where `holds`) and `bad`, by bisection.
fn bisect(holds: impl Fn(f64) -> bool, mut ok: f64, mut bad: f64) -> f64 {
    for _ in 0..200 {
        let mid = 0.5 * (ok + bad);
        if holds(mid) {
            ok = mid
        } else {
            bad = mid
        }
    }
    ok
}

/// Largest t with b in the range over [f_min + t, f_max - t] (NaN if none at t = 0).
fn margin_by_hand(z: [f64; 2], b: f64, f_min: f64, f_max: f64) -> f64 {
    let holds = |t: f64| {
        let (lo, hi) = range(z, f_min + t, f_max - t);
        lo <= b && b <= hi
    };
    if holds(0.0) {
        bisect(holds, 0.0, 0.5 * (f_max - f_min) + 1e-12)
    } else {
        f64::NAN
    }
}

/// Smallest s with b in the range over [f_min, s].
fn peak_by_hand(z: [f64; 2], b: f64, f_min: f64, f_max: f64) -> f64 {
    bisect(
        |s| {
            let (lo, hi) = range(z, f_min, s);
            lo <= b && b <= hi
        },
        f_max,
        f_min,
    )
}

#[test]
fn one_joint_two_cables_by_hand() {
    let robot = presets::chain(1, 2).unwrap();
    let axis = linspace(-1.2, 1.2, 25);
    for forces in [vec![], vec![vec![0.0, -3.0]]] {
        let options = WorkspaceOptions { f_min: 5.0, f_max: 60.0, forces: forces.clone(), threads: 2, ..Default::default() };
        let map = wrench_feasible_map(&robot, std::slice::from_ref(&axis), &options).unwrap();
        let w = forces.first().cloned().unwrap_or(vec![0.0, 0.0]);
        let mut data = robot.create_data();
        let mut feasible = 0;
        for (p, a) in axis.iter().enumerate() {
            robot.evaluate(&mut data, &[*a], &[0.0]).unwrap();
            let z = [data.z[(0, 0)], data.z[(0, 1)]];
            let b = data.bias[0] - data.jacobian[(0, 0)] * w[0] - data.jacobian[(1, 0)] * w[1];
            let margin = margin_by_hand(z, b, 5.0, 60.0);
            assert_eq!(map.feasible[p], margin >= 0.0, "alpha {a}: map {} vs hand {margin}", map.margin[p]);
            if margin >= 0.0 {
                feasible += 1;
                assert!((map.margin[p] - margin).abs() < 1e-6, "alpha {a}: margin {} vs {margin}", map.margin[p]);
                let peak = peak_by_hand(z, b, 5.0, 60.0);
                assert!((map.max_tension[p] - peak).abs() < 1e-5, "alpha {a}: peak {} vs {peak}", map.max_tension[p]);
            }
        }
        assert!(feasible > 5 && feasible < axis.len(), "a boundary inside the grid: {feasible} of {} feasible", axis.len());
    }
}

#[test]
fn wrench_feasibility_agrees_with_the_qp_distribution() {
    let robot = presets::load("3x-fully-actuated").unwrap();
    let (f_min, f_max) = (2.0, 60.0);
    let forces = box_vertices(2.0, 2.0);
    let mut rng = StdRng::seed_from_u64(5);
    let mut qp = QpTda::new(3, 4, true).unwrap();
    let mut data = robot.create_data();
    let (mut agree, mut feasible) = (0, 0);
    for _ in 0..60 {
        let alpha: Vec<f64> = (0..3).map(|_| rng.random_range(-0.9..0.9)).collect();
        let axes: Vec<Vec<f64>> = alpha.iter().map(|a| vec![*a]).collect();
        let options = WorkspaceOptions { f_min, f_max, forces: forces.clone(), threads: 1, ..Default::default() };
        let map = wrench_feasible_map(&robot, &axes, &options).unwrap();
        if map.margin[0].abs() < 1e-3 {
            continue; // on the boundary: two solvers' tolerances may differ
        }
        robot.evaluate(&mut data, &alpha, &[0.0; 3]).unwrap();
        let by_qp = forces.iter().all(|w| {
            let b: Vec<f64> = (0..3).map(|i| data.bias[i] - data.jacobian[(0, i)] * w[0] - data.jacobian[(1, i)] * w[1]).collect();
            qp.solve(&data.z, &b, &[f_min; 4], Some(&[f_max; 4])).is_ok()
        });
        assert_eq!(map.feasible[0], by_qp, "alpha {alpha:?}: margin {}", map.margin[0]);
        agree += 1;
        feasible += usize::from(by_qp);
    }
    assert!(agree > 40 && feasible > 5 && feasible < agree, "{feasible} of {agree} poses feasible");
}

/// As many cables as joints (the 3-X robot without its long left cable, seed 003 §2.2's
/// "minimum of three active cables"; the springs are the antagonists): the tensions are
/// unique, Z f = b solved directly, and the pose is feasible iff they all lie in the bounds.
#[test]
fn square_routing_is_wrench_feasible_by_direct_solution() {
    let base = presets::load("3x-fully-actuated").unwrap();
    let mut spec = base.spec().clone();
    spec.cables.retain(|c| c.name != "green");
    spec.friction.f_s = None;
    spec.elasticity = None;
    let robot = xjoint::Robot::from_spec(spec).unwrap();
    assert_eq!(workspace_kind(&robot), WorkspaceKind::WrenchFeasible);
    assert_eq!(workspace_kind(&presets::load("3j3c-prototype").unwrap()), WorkspaceKind::TensionFeasible);
    let (f_min, f_max) = (2.0, 60.0);
    let axis = linspace(-60f64.to_radians(), 60f64.to_radians(), 13);
    let options = WorkspaceOptions { f_min, f_max, threads: 2, ..Default::default() };
    let (kind, map) = feasible_workspace_map(&robot, &[axis.clone(), axis.clone(), axis.clone()], &options).unwrap();
    assert_eq!(kind, WorkspaceKind::WrenchFeasible);
    let mut data = robot.create_data();
    let (mut feasible, mut compared) = (0, 0);
    for p in 0..13usize.pow(3) {
        let alpha = [axis[p / 169], axis[p / 13 % 13], axis[p % 13]];
        robot.evaluate(&mut data, &alpha, &[0.0; 3]).unwrap();
        let f = data.z.clone().lu().solve(&data.bias).expect("Z is invertible");
        let margin = f.iter().map(|fj| (fj - f_min).min(f_max - fj)).fold(f64::INFINITY, f64::min);
        if margin.abs() < 1e-6 {
            continue;
        }
        compared += 1;
        assert_eq!(map.feasible[p], margin > 0.0, "alpha {alpha:?}: tensions {f:?}");
        if map.feasible[p] {
            assert!((map.margin[p] - margin).abs() < 1e-6, "margin {} vs {margin}", map.margin[p]);
            assert!((map.max_tension[p] - f.max()).abs() < 1e-6);
        }
        feasible += usize::from(margin > 0.0);
    }
    // the springs are the only antagonists: few poses hold every tension above f_min
    assert!(compared > 2000 && feasible > 10 && feasible < compared / 4, "{feasible} of {compared} poses feasible");
}

#[test]
fn tension_feasibility_follows_the_equilibria() {
    let robot = presets::load("3j3c-prototype").unwrap();
    let axis = linspace(-60f64.to_radians(), 60f64.to_radians(), 7);
    let (f_min, f_max) = (10.0, 40.0);
    let forces = vec![vec![1.5, 0.0], vec![0.0, -1.5]];
    let options = WorkspaceOptions { f_min, f_max, forces: forces.clone(), threads: 2, ..Default::default() };
    let map = tension_feasible_map(&robot, &[axis.clone(), axis.clone()], &options).unwrap();
    let loose = tension_feasible_map(&robot, &[axis.clone(), axis.clone()], &WorkspaceOptions { f_max: 1e4, ..options.clone() }).unwrap();
    let mut feasible = 0;
    for p in 0..49 {
        assert!(!map.feasible[p] || loose.feasible[p], "point {p}: a lower f_max cannot add feasible points");
        let targets = [Target::Reduced(0, axis[p / 7]), Target::Reduced(1, axis[p % 7])];
        let mut peak = f64::NEG_INFINITY;
        let mut exists = true;
        for w in [None, Some(forces[0].clone()), Some(forces[1].clone())] {
            match robot.equilibrium(&targets, &EquilibriumOptions { f_min, f_ext: w, ..Default::default() }) {
                Ok(eq) => peak = peak.max(eq.tensions.iter().copied().fold(f64::NEG_INFINITY, f64::max)),
                Err(_) => exists = false,
            }
        }
        assert_eq!(loose.feasible[p], exists, "point {p}: equilibria exist under every force");
        if exists {
            assert!((map.max_tension[p] - peak).abs() < 1e-6, "point {p}: peak {} vs {peak}", map.max_tension[p]);
            assert_eq!(map.feasible[p], peak <= f_max);
            assert_eq!(map.stiffness[p].is_finite(), map.feasible[p], "point {p}: the stiffness where feasible");
        }
        feasible += usize::from(map.feasible[p]);
    }
    assert!(feasible > 3 && feasible < 49, "{feasible} of 49 feasible");
    let area = map.feasible_area().unwrap();
    assert!(area > 0.0 && area < loose.feasible_area().unwrap() + 1e-15);
}

#[test]
fn bad_workspace_requests_are_errors() {
    let under = presets::load("3j3c-degenerate").unwrap();
    let err = wrench_feasible_map(&under, &vec![vec![0.0]; 3], &WorkspaceOptions::default()).unwrap_err();
    assert!(err.to_string().contains("fully actuated"), "{err}");
    let full = presets::load("3x-fully-actuated").unwrap();
    let bad_max = WorkspaceOptions { f_max: f64::INFINITY, ..Default::default() };
    assert!(wrench_feasible_map(&full, &vec![vec![0.0]; 3], &bad_max).unwrap_err().to_string().contains("f_max"));
    let bad_force = WorkspaceOptions { forces: vec![vec![1.0]], ..Default::default() };
    assert!(wrench_feasible_map(&full, &vec![vec![0.0]; 3], &bad_force).unwrap_err().to_string().contains("forces[0]"));
    assert!(tension_feasible_map(&under, &[vec![0.0]], &WorkspaceOptions::default()).unwrap_err().to_string().contains("axes"));
}
