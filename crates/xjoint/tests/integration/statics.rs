//! Statics: exact stiffness, rest pose, equilibria with minimum tension.

use xjoint::{presets, EquilibriumOptions, Robot, Target};

fn deg(v: &[f64]) -> Vec<f64> {
    v.iter().map(|x| x.to_degrees()).collect()
}

#[test]
fn stiffness_is_the_derivative_of_the_static_residual() {
    for name in presets::names() {
        let robot = presets::load(name).unwrap();
        let n = robot.n_joints();
        let alpha: Vec<f64> = (0..n).map(|i| 0.4 * ((i as f64) * 1.7 + 0.3).sin()).collect();
        let f: Vec<f64> = (0..robot.n_cables()).map(|j| 10.0 + 7.0 * j as f64).collect();
        let f_ext = [0.7, -1.3];
        let k = robot.stiffness(&alpha, &f, Some(&f_ext)).unwrap();
        let eps = 1e-6;
        let mut worst: f64 = 0.0;
        for i in 0..n {
            let mut ap = alpha.clone();
            ap[i] += eps;
            let mut am = alpha.clone();
            am[i] -= eps;
            let rp = robot.static_residual(&ap, &f, Some(&f_ext)).unwrap();
            let rm = robot.static_residual(&am, &f, Some(&f_ext)).unwrap();
            for r in 0..n {
                worst = worst.max(((rp[r] - rm[r]) / (2.0 * eps) - k[(r, i)]).abs());
            }
        }
        let rel = worst / k.amax();
        assert!(rel < 1e-6, "{name}: K rel. error {rel}");
        assert!((&k - k.transpose()).amax() < 1e-12 * k.amax(), "{name}: K symmetric");
    }
}

#[test]
fn rest_poses_are_stable_equilibria() {
    for name in presets::names() {
        let robot = presets::load(name).unwrap();
        for start in [None, Some(vec![0.5; robot.n_joints()]), Some(vec![-0.7; robot.n_joints()])] {
            let rest = robot.rest_pose(start.as_deref()).unwrap();
            assert!(rest.residual < 1e-10, "{name}: residual {}", rest.residual);
            assert!(rest.min_stiffness > 0.0, "{name}: stable");
            let r = robot.static_residual(&rest.alpha, &vec![0.0; robot.n_cables()], None).unwrap();
            assert!(r.iter().all(|v| v.abs() < 1e-10));
        }
    }
    let sym = presets::load("2j2c").unwrap().rest_pose(None).unwrap();
    assert!(sym.alpha.iter().all(|a| a.abs() < 1e-12), "symmetric robot without gravity rests straight");
}

#[test]
fn an_unstable_straight_pose_is_left_for_a_minimum() {
    // 3J3C prototype: one rest pose from every start
    let robot = presets::load("3j3c-prototype").unwrap();
    let a = robot.rest_pose(None).unwrap().alpha;
    let b = robot.rest_pose(Some(&[0.6, -0.6, 0.6])).unwrap().alpha;
    assert!(a.iter().zip(&b).all(|(x, y)| (x - y).abs() < 1e-8), "{:?} vs {:?}", deg(&a), deg(&b));
    // 4J3C: gravity makes the straight pose a saddle; two rest poses (bent right, bent left)
    let robot = presets::load("4j3c-force").unwrap();
    let right = robot.rest_pose(None).unwrap();
    let left = robot.rest_pose(Some(&[0.5; 4])).unwrap();
    assert!(right.alpha[0] < -0.3 && left.alpha[0] > 0.3, "{:?} {:?}", deg(&right.alpha), deg(&left.alpha));
}

fn equilibrium(robot: &Robot, targets: &[Target], f_min: f64) -> xjoint::Equilibrium {
    let options = EquilibriumOptions { f_min, ..Default::default() };
    robot.equilibrium(targets, &options).unwrap()
}

#[test]
fn equilibrium_satisfies_its_equations() {
    let robot = presets::load("6j4c").unwrap();
    let targets = [Target::X(-0.26), Target::Y(0.36), Target::Gamma(std::f64::consts::FRAC_PI_4)];
    let e = equilibrium(&robot, &targets, 10.0);
    let ee = robot.end_effector(&e.alpha).unwrap();
    assert!((ee[0] + 0.26).abs() < 1e-12 && (ee[1] - 0.36).abs() < 1e-12);
    assert!((ee[2] - std::f64::consts::FRAC_PI_4).abs() < 1e-12);
    assert!((e.tensions[e.min_cable] - 10.0).abs() < 1e-12);
    assert!(e.tensions.iter().all(|f| *f >= 10.0 - 1e-9));
    let r = robot.static_residual(&e.alpha, &e.tensions, None).unwrap();
    assert!(r.iter().all(|v| v.abs() < 1e-10), "residual {r:?}");
    assert!(e.residual < 1e-10);
}

#[test]
fn degenerate_robots_keep_equal_angles_in_each_metamodule() {
    // targets reached by a known degenerate pose alpha = T alpha_R
    let cases: [(&str, Vec<f64>); 3] =
        [("2j2c", vec![0.4]), ("3j3c-degenerate", vec![0.3, -0.5]), ("6j4c-degenerate", vec![0.3, -0.4, 0.5])];
    let cases = cases.map(|(name, reduced)| {
        let robot = presets::load(name).unwrap();
        let alpha = &robot.metamodules().t * nalgebra::DVector::from_vec(reduced);
        let ee = robot.end_effector(alpha.as_slice()).unwrap();
        let all = [Target::X(ee[0]), Target::Y(ee[1]), Target::Gamma(ee[2])];
        (name, all[..robot.n_cables() - 1].to_vec())
    });
    for (name, targets) in cases {
        let robot = presets::load(name).unwrap();
        let mm = robot.metamodules();
        assert_eq!(mm.groups.len(), robot.n_cables() - 1, "{name}: N_c - 1 metamodules");
        for f_min in [5.0, 10.0, 100.0] {
            let e = equilibrium(&robot, &targets, f_min);
            for g in &mm.groups {
                for &i in g {
                    assert!((e.alpha[i] - e.alpha[g[0]]).abs() < 1e-9, "{name}: equal angles {:?}", deg(&e.alpha));
                }
            }
            let mut data = robot.create_data();
            robot.evaluate(&mut data, &e.alpha, &vec![0.0; robot.n_joints()]).unwrap();
            let sv = data.z.clone().singular_values();
            let rank = sv.iter().filter(|s| **s > 1e-9 * sv.max()).count();
            assert_eq!(rank, robot.n_cables() - 1, "{name}: rank Z = N_c - 1, singular values {sv}");
        }
    }
}

#[test]
fn reduced_angle_and_joint_targets() {
    let robot = presets::load("3j3c-prototype").unwrap();
    // seed 001 Eq. 39: alpha_I = alpha_1 and alpha_II = alpha_3 fixed, alpha_2 free
    let e = equilibrium(&robot, &[Target::Reduced(0, 0.2), Target::Reduced(1, -0.3)], 10.0);
    assert!((e.alpha[0] - 0.2).abs() < 1e-12 && (e.alpha[2] + 0.3).abs() < 1e-12);
    let j = equilibrium(&robot, &[Target::Joint(0, 0.2), Target::Joint(2, -0.3)], 10.0);
    assert!((j.alpha[1] - e.alpha[1]).abs() < 1e-10);
}

#[test]
fn unreachable_targets_and_wrong_target_counts_are_errors() {
    let robot = presets::load("3j3c-prototype").unwrap();
    let options = EquilibriumOptions::default();
    let far = robot.equilibrium(&[Target::X(-0.5), Target::Y(0.1)], &options).unwrap_err();
    assert!(far.to_string().contains("equilibrium"), "{far}");
    let count = robot.equilibrium(&[Target::X(-0.05)], &options).unwrap_err();
    assert!(count.to_string().contains("needs n_cables - 1 = 2"), "{count}");
}

#[test]
fn warm_start_converges_in_few_iterations() {
    let robot = presets::load("6j4c").unwrap();
    let targets = [Target::X(-0.26), Target::Y(0.36), Target::Gamma(std::f64::consts::FRAC_PI_4)];
    let cold = equilibrium(&robot, &targets, 10.0);
    let options = EquilibriumOptions {
        f_min: 12.0,
        start_alpha: Some(cold.alpha.clone()),
        start_tensions: Some(cold.tensions.clone()),
        start_min_cable: Some(cold.min_cable),
        ..Default::default()
    };
    let warm = robot.equilibrium(&targets, &options).unwrap();
    assert!(warm.iterations <= 6, "warm start took {} iterations", warm.iterations);
    assert!(cold.iterations > warm.iterations);
}

#[test]
fn an_equilibrium_above_the_motor_limit_says_which_cable_and_by_how_much() {
    // 4J3C (f_max = 92.3 N): a sweep of targets along y = 0.25 m; the flag is set exactly
    // where the highest tension is above f_max, and names that cable
    let robot = presets::load("4j3c-force").unwrap();
    let f_max = robot.f_max().unwrap();
    let (mut over, mut within) = (0, 0);
    for k in 0..=24 {
        let x = -0.30 + 0.025 * k as f64;
        let Ok(eq) = robot.equilibrium(&[Target::X(x), Target::Y(0.25)], &EquilibriumOptions { f_min: 10.0, ..Default::default() }) else {
            continue;
        };
        let (highest, &tension) = eq.tensions.iter().enumerate().max_by(|a, b| a.1.total_cmp(b.1)).unwrap();
        match eq.over_f_max {
            Some(o) => {
                assert!(tension > f_max && o.cable == highest && o.tension == tension && o.f_max == f_max, "x = {x}: {o:?}");
                over += 1;
            }
            None => {
                assert!(tension <= f_max, "x = {x}: {tension} N not flagged");
                within += 1;
            }
        }
    }
    assert!(over > 0 && within > 0, "the sweep should cross the limit: {over} over, {within} within");
    // a robot that states no f_max flags nothing
    let unbounded = robot.replace(&[("f_max", xjoint::ParameterValue::Default)]).unwrap();
    assert_eq!(unbounded.f_max(), None);
    let eq = equilibrium(&unbounded, &[Target::X(-0.05), Target::Y(0.25)], 10.0);
    assert!(eq.over_f_max.is_none() && eq.tensions.iter().any(|&t| t > f_max));
}
