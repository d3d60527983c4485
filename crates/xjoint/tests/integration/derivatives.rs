//! Exact derivatives against central finite differences, for every preset at
//! random configurations; M symmetric positive definite; energy conservation.

use crate::support::{all_presets, random_vector};

use nalgebra::{DMatrix, DVector};
use rand::{rngs::StdRng, SeedableRng};
use xjoint::{presets, Outputs, Robot};

const EPS: f64 = 1e-6;
const TOL: f64 = 1e-6;

fn random_state(robot: &Robot, rng: &mut StdRng) -> (Vec<f64>, Vec<f64>) {
    let n = robot.n_joints();
    let alpha = random_vector(n, 1.2, rng);
    let alpha_dot = random_vector(n, 2.0, rng);
    (alpha, alpha_dot)
}

fn shifted(v: &[f64], dir: &[f64], h: f64) -> Vec<f64> {
    v.iter().zip(dir).map(|(a, d)| a + h * d).collect()
}

fn unit(n: usize, i: usize) -> Vec<f64> {
    let mut e = vec![0.0; n];
    e[i] = 1.0;
    e
}

/// max |a - b| / max(max |b|, floor): a relative error on the whole object.
fn rel_err(a: &[f64], b: &[f64], floor: f64) -> f64 {
    let scale = b.iter().fold(floor, |m, v| m.max(v.abs()));
    a.iter().zip(b).fold(0.0f64, |m, (x, y)| m.max((x - y).abs())) / scale
}

#[test]
fn jacobian_and_its_derivative_match_finite_differences() {
    let mut rng = StdRng::seed_from_u64(1);
    for robot in all_presets() {
        let n = robot.n_joints();
        let mut data = robot.create_data();
        for _ in 0..10 {
            let (alpha, alpha_dot) = random_state(&robot, &mut rng);
            robot.evaluate(&mut data, &alpha, &alpha_dot).unwrap();
            let ee = robot.end_effector(&alpha).unwrap();
            for r in 0..3 {
                assert!((data.ee[r] - ee[r]).abs() < 1e-13, "{}: workspace and closed-form EE agree", robot.name());
            }
            let mut fd = vec![0.0; 3 * n];
            for i in 0..n {
                let p = robot.end_effector(&shifted(&alpha, &unit(n, i), EPS)).unwrap();
                let m = robot.end_effector(&shifted(&alpha, &unit(n, i), -EPS)).unwrap();
                for r in 0..3 {
                    fd[r * n + i] = (p[r] - m[r]) / (2.0 * EPS);
                }
            }
            let exact: Vec<f64> = (0..3).flat_map(|r| (0..n).map(move |i| (r, i))).map(|(r, i)| data.jacobian[(r, i)]).collect();
            let e = rel_err(&exact, &fd, 1e-3);
            assert!(e < TOL, "{}: J rel. error {e}", robot.name());

            // J_dot alpha_dot = d/dt (J alpha_dot) along alpha + t alpha_dot
            let all = Outputs::parse("xyg").unwrap();
            let jp = robot.jacobian(&shifted(&alpha, &alpha_dot, EPS), all).unwrap();
            let jm = robot.jacobian(&shifted(&alpha, &alpha_dot, -EPS), all).unwrap();
            let v = DVector::from_column_slice(&alpha_dot);
            let fd = (jp * &v - jm * &v) / (2.0 * EPS);
            let e = rel_err(data.jacobian_dot_alpha_dot.as_slice(), fd.as_slice(), 1e-3);
            assert!(e < TOL, "{}: J_dot alpha_dot rel. error {e}", robot.name());
        }
    }
}

#[test]
fn cable_matrix_and_its_derivative_match_finite_differences() {
    let mut rng = StdRng::seed_from_u64(2);
    for robot in all_presets() {
        let (n, nc) = (robot.n_joints(), robot.n_cables());
        let mut data = robot.create_data();
        for _ in 0..10 {
            let (alpha, alpha_dot) = random_state(&robot, &mut rng);
            robot.evaluate(&mut data, &alpha, &alpha_dot).unwrap();
            let lengths = robot.cable_lengths(&alpha).unwrap();
            assert!(rel_err(data.lengths.as_slice(), &lengths, 1e-3) < 1e-14);
            let mut fd = DMatrix::zeros(n, nc);
            for i in 0..n {
                let p = robot.cable_lengths(&shifted(&alpha, &unit(n, i), EPS)).unwrap();
                let m = robot.cable_lengths(&shifted(&alpha, &unit(n, i), -EPS)).unwrap();
                for j in 0..nc {
                    fd[(i, j)] = -(p[j] - m[j]) / (2.0 * EPS);
                }
            }
            let e = rel_err(data.z.as_slice(), fd.as_slice(), 1e-3);
            assert!(e < TOL, "{}: Z rel. error {e}", robot.name());

            let mut wp = robot.create_data();
            let mut wm = robot.create_data();
            robot.evaluate(&mut wp, &shifted(&alpha, &alpha_dot, EPS), &alpha_dot).unwrap();
            robot.evaluate(&mut wm, &shifted(&alpha, &alpha_dot, -EPS), &alpha_dot).unwrap();
            let v = DVector::from_column_slice(&alpha_dot);
            let fd = (wp.z.transpose() * &v - wm.z.transpose() * &v) / (2.0 * EPS);
            let e = rel_err(data.z_dot_t_alpha_dot.as_slice(), fd.as_slice(), 1e-3);
            assert!(e < TOL, "{}: Z_dot^T alpha_dot rel. error {e}", robot.name());
        }
    }
}

#[test]
fn spring_and_gravity_torques_are_the_gradient_of_the_potential() {
    let mut rng = StdRng::seed_from_u64(3);
    for robot in all_presets() {
        let n = robot.n_joints();
        let mut data = robot.create_data();
        for _ in 0..10 {
            let (alpha, _) = random_state(&robot, &mut rng);
            robot.evaluate(&mut data, &alpha, &vec![0.0; n]).unwrap();
            let fd: Vec<f64> = (0..n)
                .map(|i| {
                    let p = robot.potential_energy(&shifted(&alpha, &unit(n, i), EPS)).unwrap();
                    let m = robot.potential_energy(&shifted(&alpha, &unit(n, i), -EPS)).unwrap();
                    (p - m) / (2.0 * EPS)
                })
                .collect();
            let e = rel_err(data.potential_gradient.as_slice(), &fd, 1e-2);
            assert!(e < TOL, "{}: potential gradient rel. error {e}", robot.name());
            // at zero velocity, d is the potential gradient
            assert!(rel_err(data.bias.as_slice(), data.potential_gradient.as_slice(), 1e-2) < 1e-15);
        }
    }
}

#[test]
fn coriolis_matches_lagrange_with_finite_differences_of_m() {
    // c = M_dot alpha_dot - 1/2 d(alpha_dot^T M alpha_dot)/d alpha
    let mut rng = StdRng::seed_from_u64(4);
    for robot in all_presets() {
        let n = robot.n_joints();
        let mut data = robot.create_data();
        let mut wp = robot.create_data();
        let mut wm = robot.create_data();
        let zero = vec![0.0; n];
        for _ in 0..10 {
            let (alpha, alpha_dot) = random_state(&robot, &mut rng);
            robot.evaluate(&mut data, &alpha, &alpha_dot).unwrap();
            let v = DVector::from_column_slice(&alpha_dot);
            robot.evaluate(&mut wp, &shifted(&alpha, &alpha_dot, EPS), &zero).unwrap();
            robot.evaluate(&mut wm, &shifted(&alpha, &alpha_dot, -EPS), &zero).unwrap();
            let m_dot_v = (&wp.mass - &wm.mass) / (2.0 * EPS) * &v;
            let mut grad = DVector::zeros(n);
            for i in 0..n {
                robot.evaluate(&mut wp, &shifted(&alpha, &unit(n, i), EPS), &zero).unwrap();
                robot.evaluate(&mut wm, &shifted(&alpha, &unit(n, i), -EPS), &zero).unwrap();
                grad[i] = 0.5 * (v.dot(&(&wp.mass * &v)) - v.dot(&(&wm.mass * &v))) / (2.0 * EPS);
            }
            let fd = m_dot_v - grad;
            let e = rel_err(data.coriolis.as_slice(), fd.as_slice(), 1e-4);
            assert!(e < TOL, "{}: Coriolis rel. error {e}", robot.name());
        }
    }
}

#[test]
fn mass_matrix_is_symmetric_positive_definite() {
    let mut rng = StdRng::seed_from_u64(5);
    for robot in all_presets() {
        let mut data = robot.create_data();
        for _ in 0..20 {
            let (alpha, alpha_dot) = random_state(&robot, &mut rng);
            robot.evaluate(&mut data, &alpha, &alpha_dot).unwrap();
            let m = &data.mass;
            assert!((m - m.transpose()).amax() == 0.0, "{}: M symmetric", robot.name());
            let eig = m.clone().symmetric_eigen().eigenvalues;
            assert!(eig.min() > 0.0, "{}: M positive definite, eigenvalues {eig}", robot.name());
        }
    }
}

/// Energy-conserving copy of a robot: no friction, no motor friction.
fn frictionless(name: &str) -> Robot {
    let mut spec = presets::load(name).unwrap().spec().clone();
    spec.friction.f_v = 0.0;
    spec.friction.f_s = None;
    Robot::from_spec(spec).unwrap()
}

#[test]
fn energy_is_conserved_in_free_motion() {
    for name in presets::names() {
        let robot = frictionless(name);
        let n = robot.n_joints();
        let zero_f = vec![0.0; robot.n_cables()];
        let mut data = robot.create_data();
        let accel = |data: &mut xjoint::Data, a: &[f64], v: &[f64]| -> Vec<f64> {
            robot.evaluate(data, a, v).unwrap();
            let mut out = vec![0.0; n];
            robot.forward_dynamics_into(data, &zero_f, None, &mut out).unwrap();
            out
        };
        let mut a: Vec<f64> = (0..n).map(|i| 0.4 * ((i as f64) * 1.3).sin()).collect();
        let mut v: Vec<f64> = (0..n).map(|i| 0.5 * ((i as f64) * 0.7).cos()).collect();
        let energy = |a: &[f64], v: &[f64]| robot.kinetic_energy(a, v).unwrap() + robot.potential_energy(a).unwrap();
        let e0 = energy(&a, &v);
        let h = 1e-4;
        let (mut emin, mut emax) = (e0, e0);
        for _ in 0..10_000 {
            // classical RK4 on (alpha, alpha_dot)
            let k1a = v.clone();
            let k1v = accel(&mut data, &a, &v);
            let a2 = shifted(&a, &k1a, h / 2.0);
            let v2 = shifted(&v, &k1v, h / 2.0);
            let k2v = accel(&mut data, &a2, &v2);
            let a3 = shifted(&a, &v2, h / 2.0);
            let v3 = shifted(&v, &k2v, h / 2.0);
            let k3v = accel(&mut data, &a3, &v3);
            let a4 = shifted(&a, &v3, h);
            let v4 = shifted(&v, &k3v, h);
            let k4v = accel(&mut data, &a4, &v4);
            for i in 0..n {
                a[i] += h / 6.0 * (k1a[i] + 2.0 * v2[i] + 2.0 * v3[i] + v4[i]);
                v[i] += h / 6.0 * (k1v[i] + 2.0 * k2v[i] + 2.0 * k3v[i] + k4v[i]);
            }
            let e = energy(&a, &v);
            emin = emin.min(e);
            emax = emax.max(e);
        }
        let swing = (energy(&a, &v) - e0).abs() / e0.abs();
        assert!(swing < 1e-6, "{name}: relative energy drift {swing}");
        assert!((emax - emin) / e0.abs() < 1e-6, "{name}: energy range {emin}..{emax}");
        assert!(a.iter().any(|x| x.abs() > 1e-3), "{name}: the robot moved");
    }
}
