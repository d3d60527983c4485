//! Physics invariants of the model on every preset. With constant cable tensions t the cables'
//! work is a potential, t . l(alpha) (Z = -(dl/dalpha)^T), so along the model's own forward
//! dynamics E = T + V + t . l is conserved without friction, and never increases with the
//! pivots' viscous friction (friction never creates energy). RK4 at 0.1 ms for 0.2 s.

use rand::{rngs::StdRng, SeedableRng};
use xjoint::{ParameterValue, Robot};

use crate::support::{all_presets, random_vector};

fn total_energy(robot: &Robot, alpha: &[f64], v: &[f64], tensions: &[f64]) -> f64 {
    let cables: f64 = robot.cable_lengths(alpha).unwrap().iter().zip(tensions).map(|(l, t)| l * t).sum();
    robot.kinetic_energy(alpha, v).unwrap() + robot.potential_energy(alpha).unwrap() + cables
}

fn rk4_step(robot: &Robot, alpha: &mut [f64], v: &mut [f64], tensions: &[f64], h: f64) {
    let n = alpha.len();
    let f = |a: &[f64], w: &[f64]| robot.forward_dynamics(a, w, tensions, None).unwrap();
    let shifted = |x: &[f64], dx: &[f64], s: f64| -> Vec<f64> { (0..n).map(|i| x[i] + s * dx[i]).collect() };
    let (a1, v1) = (alpha.to_vec(), v.to_vec());
    let k1 = f(&a1, &v1);
    let (a2, v2) = (shifted(&a1, &v1, h / 2.0), shifted(&v1, &k1, h / 2.0));
    let k2 = f(&a2, &v2);
    let (a3, v3) = (shifted(&a1, &v2, h / 2.0), shifted(&v1, &k2, h / 2.0));
    let k3 = f(&a3, &v3);
    let (a4, v4) = (shifted(&a1, &v3, h), shifted(&v1, &k3, h));
    let k4 = f(&a4, &v4);
    for i in 0..n {
        alpha[i] += h / 6.0 * (v1[i] + 2.0 * v2[i] + 2.0 * v3[i] + v4[i]);
        v[i] += h / 6.0 * (k1[i] + 2.0 * k2[i] + 2.0 * k3[i] + k4[i]);
    }
}

/// The energies along 0.2 s of motion from a random state, with constant tensions of 5-15 N.
fn energies(robot: &Robot, rng: &mut StdRng) -> (Vec<f64>, f64) {
    let n = robot.n_joints();
    let mut alpha = random_vector(n, 0.4, rng);
    let mut v = random_vector(n, 1.0, rng);
    let tensions: Vec<f64> = random_vector(robot.n_cables(), 5.0, rng).iter().map(|t| 10.0 + t).collect();
    let scale = robot.kinetic_energy(&alpha, &v).unwrap().max(1e-3);
    let mut out = vec![total_energy(robot, &alpha, &v, &tensions)];
    for _ in 0..2000 {
        rk4_step(robot, &mut alpha, &mut v, &tensions, 1e-4);
        out.push(total_energy(robot, &alpha, &v, &tensions));
    }
    (out, scale)
}

fn with_friction(robot: &Robot, f_v: f64) -> Robot {
    robot.replace(&[("f_v", ParameterValue::Number(f_v)), ("motor_viscous", ParameterValue::Number(0.0))]).unwrap()
}

#[test]
fn without_friction_the_energy_with_constant_tensions_is_conserved_on_every_preset() {
    let mut rng = StdRng::seed_from_u64(41);
    for robot in all_presets() {
        let robot = with_friction(&robot, 0.0);
        for _ in 0..3 {
            let (e, scale) = energies(&robot, &mut rng);
            let drift = e.iter().map(|x| (x - e[0]).abs()).fold(0.0, f64::max) / scale;
            assert!(drift < 1e-6, "{}: energy drift {drift:e} of the kinetic energy over 0.2 s", robot.name());
        }
    }
}

#[test]
fn with_viscous_friction_the_energy_never_increases_on_every_preset() {
    let mut rng = StdRng::seed_from_u64(42);
    for robot in all_presets() {
        let robot = with_friction(&robot, 0.02);
        for _ in 0..3 {
            let (e, scale) = energies(&robot, &mut rng);
            let rise = e.windows(2).map(|w| w[1] - w[0]).fold(f64::NEG_INFINITY, f64::max) / scale;
            assert!(rise < 1e-9, "{}: the energy rose by {rise:e} of the kinetic energy in one step", robot.name());
            assert!(e[e.len() - 1] < e[0], "{}: friction dissipated nothing", robot.name());
        }
    }
}
