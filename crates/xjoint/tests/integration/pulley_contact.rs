//! Pulley contact (`model::pulleys`): the path with every pulley in contact is
//! seed 003 Eqs. 3-6; the taut model against a brute-force search over the
//! pulleys a cable may touch; Z and its derivative against finite differences
//! on both sides of a contact switch; the stiffness of taut cables; the
//! papers' model untouched by default.

use crate::support::{all_presets, random_vector};

use rand::{rngs::StdRng, SeedableRng};
use xjoint::{presets, Data, ParameterValue, PulleyContact, Robot};

fn taut(robot: &Robot) -> Robot {
    robot.replace(&[("pulley_contact", ParameterValue::Word("taut".into()))]).unwrap()
}

fn evaluated(robot: &Robot, alpha: &[f64], alpha_dot: &[f64]) -> Data {
    let mut data = robot.create_data();
    robot.evaluate(&mut data, alpha, alpha_dot).unwrap();
    data
}

/// Poses of every preset within +-1.2 rad where the taut model is defined (the chain does not curl back).
fn poses(robot: &Robot, count: usize, seed: u64) -> Vec<Vec<f64>> {
    let mut rng = StdRng::seed_from_u64(seed);
    (0..count).map(|_| random_vector(robot.n_joints(), 1.2, &mut rng)).filter(|a| robot.pulley_contact(a).is_ok()).collect()
}

#[test]
fn the_path_with_every_pulley_in_contact_is_seed_003_eqs_3_to_6() {
    for robot in all_presets() {
        let zero = vec![0.0; robot.n_joints()];
        for alpha in poses(&robot, 50, 1) {
            let lengths = robot.cable_lengths(&alpha).unwrap();
            for j in 0..robot.n_cables() {
                let path = robot.wrapped_path_length(j, &alpha).unwrap() - robot.wrapped_path_length(j, &zero).unwrap();
                let eqs = lengths[j] - robot.lengths_at_zero()[j];
                assert!((path - eqs).abs() < 1e-12, "{} cable {j} at {alpha:?}: path {path} vs Eqs. 3-6 {eqs}", robot.name());
            }
        }
    }
}

#[test]
fn taut_contacts_are_the_shortest_consistent_path_of_a_brute_force_search() {
    let mut switches = 0;
    for robot in all_presets() {
        let t = taut(&robot);
        for alpha in poses(&robot, 40, 2) {
            let contact = robot.pulley_contact(&alpha).unwrap();
            for (j, c) in contact.iter().enumerate() {
                let m = c.pulleys.len();
                // every subset of pulleys: a path is consistent when no wrap angle is negative and the rest lie clear
                let mut best: Option<(f64, Vec<bool>)> = None;
                for mask in 0..(1u32 << m) {
                    let active: Vec<bool> = (0..m).map(|k| mask & (1 << k) != 0).collect();
                    let (length, wraps, clear) = robot.path_touching(j, &alpha, &active).unwrap();
                    if clear && wraps.iter().all(|&w| w >= -1e-12) && best.as_ref().is_none_or(|(l, _)| length < *l) {
                        best = Some((length, active));
                    }
                }
                let (length, active) = best.expect("a consistent path exists");
                let (ours, _, _) = robot.path_touching(j, &alpha, &c.touched).unwrap();
                assert!(
                    (ours - length).abs() < 1e-12,
                    "{} cable {j} at {alpha:?}: {:?} vs brute force {active:?}",
                    robot.name(),
                    c.touched
                );
                // the taut model's length is that path's, and no longer than the papers'
                let l_taut = t.cable_lengths(&alpha).unwrap()[j];
                assert!((l_taut - ours).abs() < 1e-12);
                assert!(l_taut <= robot.wrapped_path_length(j, &alpha).unwrap() + 1e-12);
                // a pulley is left exactly where the papers' model gives it a negative wrap angle, if alone
                switches += c.touched.iter().filter(|t| !**t).count();
            }
        }
    }
    assert!(switches > 100, "the poses should leave many pulleys ({switches})");
}

/// A pose on a line where cable `j` changes the pulleys it touches, and the line's direction.
fn contact_switch(robot: &Robot, j: usize, seed: u64) -> Option<(Vec<f64>, Vec<f64>)> {
    let mut rng = StdRng::seed_from_u64(seed);
    for _ in 0..200 {
        let (a, b) = (random_vector(robot.n_joints(), 0.9, &mut rng), random_vector(robot.n_joints(), 0.9, &mut rng));
        let touched = |s: f64| -> Option<Vec<bool>> {
            let p: Vec<f64> = a.iter().zip(&b).map(|(x, y)| x + s * (y - x)).collect();
            robot.pulley_contact(&p).ok().map(|c| c[j].touched.clone())
        };
        let (Some(t0), Some(t1)) = (touched(0.0), touched(1.0)) else { continue };
        if t0 == t1 {
            continue;
        }
        let (mut lo, mut hi) = (0.0, 1.0);
        for _ in 0..60 {
            let mid = 0.5 * (lo + hi);
            match touched(mid) {
                Some(t) if t == t0 => lo = mid,
                Some(_) => hi = mid,
                None => break,
            }
        }
        let dir: Vec<f64> = a.iter().zip(&b).map(|(x, y)| y - x).collect();
        let at: Vec<f64> = a.iter().zip(&dir).map(|(x, d)| x + lo * d).collect();
        return Some((at, dir));
    }
    None
}

#[test]
fn z_and_its_derivative_match_finite_differences_on_both_sides_of_a_contact_switch() {
    let h = 1e-6;
    let mut checked = 0;
    for name in ["3x-fully-actuated", "3j3c-prototype", "6j4c"] {
        let robot = taut(&presets::load(name).unwrap());
        let n = robot.n_joints();
        for j in 0..robot.n_cables() {
            let Some((at, dir)) = contact_switch(&robot, j, 10 + j as u64) else { continue };
            let norm = dir.iter().map(|d| d * d).sum::<f64>().sqrt();
            let mut z_sides = Vec::new();
            for side in [-1.0, 1.0] {
                // 1e-3 rad from the switch: the differences of step 1e-6 stay on one side
                let alpha: Vec<f64> = at.iter().zip(&dir).map(|(a, d)| a + side * 1e-3 * d / norm).collect();
                let alpha_dot: Vec<f64> = (0..n).map(|i| 0.3 + 0.2 * i as f64 - 0.1 * side).collect();
                let data = evaluated(&robot, &alpha, &alpha_dot);
                for i in 0..n {
                    let mut p = alpha.clone();
                    let mut m = alpha.clone();
                    p[i] += h;
                    m[i] -= h;
                    let fd = -(robot.cable_lengths(&p).unwrap()[j] - robot.cable_lengths(&m).unwrap()[j]) / (2.0 * h);
                    assert!((data.z[(i, j)] - fd).abs() < 1e-7, "{name} cable {j}, Z[{i}] on side {side}: {} vs {fd}", data.z[(i, j)]);
                }
                // (Z_dot^T alpha_dot)_j = d/dt (Z(alpha + t alpha_dot)^T alpha_dot)_j
                let moved = |t: f64| -> f64 {
                    let a: Vec<f64> = alpha.iter().zip(&alpha_dot).map(|(x, v)| x + t * v).collect();
                    let d = evaluated(&robot, &a, &alpha_dot);
                    (0..n).map(|i| d.z[(i, j)] * alpha_dot[i]).sum()
                };
                let fd = (moved(h) - moved(-h)) / (2.0 * h);
                let ours = data.z_dot_t_alpha_dot[j];
                assert!((ours - fd).abs() < 1e-6 * (1.0 + fd.abs()), "{name} cable {j}, Z_dot^T alpha_dot on side {side}: {ours} vs {fd}");
                z_sides.push(data.z.column(j).iter().copied().collect::<Vec<f64>>());
                checked += 1;
            }
            // Z is continuous across the switch: 2e-3 rad apart, it moves by O(2e-3 |dZ|) only
            let jump = z_sides[0].iter().zip(&z_sides[1]).fold(0.0f64, |m, (a, b)| m.max((a - b).abs()));
            assert!(jump < 2e-3, "{name} cable {j}: Z jumps by {jump} across the switch");
        }
    }
    assert!(checked >= 12, "switches found on too few cables ({checked} sides)");
}

#[test]
fn the_stiffness_of_taut_cables_is_the_derivative_of_the_static_residual() {
    for name in ["3x-fully-actuated", "6j4c"] {
        let robot = taut(&presets::load(name).unwrap());
        let n = robot.n_joints();
        let tensions: Vec<f64> = (0..robot.n_cables()).map(|j| 10.0 + 7.0 * j as f64).collect();
        for alpha in poses(&robot, 10, 3) {
            let k = robot.stiffness(&alpha, &tensions, Some(&[1.0, -2.0])).unwrap();
            for i in 0..n {
                let h = 1e-6;
                let mut p = alpha.clone();
                let mut m = alpha.clone();
                p[i] += h;
                m[i] -= h;
                let rp = robot.static_residual(&p, &tensions, Some(&[1.0, -2.0])).unwrap();
                let rm = robot.static_residual(&m, &tensions, Some(&[1.0, -2.0])).unwrap();
                for r in 0..n {
                    let fd = (rp[r] - rm[r]) / (2.0 * h);
                    assert!((k[(r, i)] - fd).abs() < 1e-5 * (1.0 + fd.abs()), "{name} K[{r},{i}] at {alpha:?}: {} vs {fd}", k[(r, i)]);
                }
            }
        }
    }
}

#[test]
fn where_every_pulley_is_touched_the_taut_model_is_the_papers() {
    for robot in all_presets() {
        assert_eq!(robot.pulley_contact_model(), PulleyContact::Wrapped, "{}: the papers' model is the default", robot.name());
        let t = taut(&robot);
        for alpha in poses(&robot, 200, 4) {
            let contact = robot.pulley_contact(&alpha).unwrap();
            let alpha_dot = vec![0.5; robot.n_joints()];
            let (a, b) = (evaluated(&robot, &alpha, &alpha_dot), evaluated(&t, &alpha, &alpha_dot));
            for (j, c) in contact.iter().enumerate() {
                if c.touched.iter().all(|&x| x) {
                    for i in 0..robot.n_joints() {
                        assert!((a.z[(i, j)] - b.z[(i, j)]).abs() < 1e-12);
                    }
                    assert!((a.z_dot_t_alpha_dot[j] - b.z_dot_t_alpha_dot[j]).abs() < 1e-10);
                }
                // and touched exactly where the wrap angles of the papers' model are not negative, when all are
                if c.wrapped_angles.iter().all(|&w| w >= 0.0) {
                    assert!(c.touched.iter().all(|&x| x));
                }
            }
        }
    }
}

#[test]
fn a_route_that_jumps_sides_is_refused_by_the_taut_model_only() {
    let robot = presets::load("3x-fully-actuated").unwrap();
    let mut spec = robot.spec().clone();
    // red attached on the left of joint 3, but along the right side of joint 2: it would have to
    // jump from joint 2's right pivot to joint 3's left one
    let j = spec.cables.iter().position(|c| c.name == "red").unwrap();
    spec.cables[j].route = vec!["diagonal".into(), "right".into(), "left".into()];
    let wrapped = Robot::from_spec(spec.clone()).unwrap();
    let err = wrapped.pulley_contact(&[0.1, 0.2, 0.3]).unwrap_err().to_string();
    assert!(err.contains("cables[") && err.contains("route[1]") && err.contains("diagonal bar"), "{err}");
    spec.geometry.pulley_contact = Some("taut".into());
    let err = Robot::from_spec(spec.clone()).unwrap_err().to_string();
    assert!(err.contains("red") && err.contains("pulley_contact"), "{err}");
    spec.geometry.pulley_contact = Some("tight".into());
    let err = Robot::from_spec(spec).unwrap_err().to_string();
    assert!(err.contains("geometry.pulley_contact") && err.contains("\"taut\""), "{err}");
}
