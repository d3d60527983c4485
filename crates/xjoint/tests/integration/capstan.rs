//! Capstan friction (`model::capstan`): the forces' transmission is Z without
//! friction; friction only dissipates; the static hysteresis of one joint
//! against its closed form; mu = 0 leaves everything to the last bit.

use crate::support::{all_presets, random_vector};

use rand::{rngs::StdRng, SeedableRng};
use xjoint::{presets, ParameterValue, Robot, Sliding};

fn with(robot: &Robot, changes: &[(&str, ParameterValue)]) -> Robot {
    robot.replace(changes).unwrap()
}

fn mu(value: f64) -> (&'static str, ParameterValue) {
    ("capstan_mu", ParameterValue::Number(value))
}

fn z_of(robot: &Robot, alpha: &[f64], alpha_dot: &[f64]) -> nalgebra::DMatrix<f64> {
    let mut data = robot.create_data();
    robot.evaluate(&mut data, alpha, alpha_dot).unwrap();
    data.z.clone()
}

#[test]
fn without_friction_the_forces_on_the_pulleys_give_z() {
    // mu = 1e-15 runs the force computation (mu = 0 keeps Z itself): the work of the
    // cable's forces on the pulleys and the tip is -t dl/dalpha, in both contact models
    let mut rng = StdRng::seed_from_u64(5);
    for robot in all_presets() {
        for contact in ["wrapped", "taut"] {
            let r = with(&robot, &[mu(1e-15), ("pulley_contact", ParameterValue::Word(contact.into()))]);
            for _ in 0..20 {
                let alpha = random_vector(r.n_joints(), 1.0, &mut rng);
                let alpha_dot = random_vector(r.n_joints(), 2.0, &mut rng);
                let Ok(z_mu) = r.capstan_transmission(&alpha, &alpha_dot, Sliding::Velocity) else { continue };
                let z = z_of(&r, &alpha, &alpha_dot);
                let err = (&z_mu - &z).abs().max();
                assert!(err < 1e-12, "{} ({contact}) at {alpha:?}: |Z_mu - Z| = {err:e}", r.name());
            }
        }
    }
}

#[test]
fn capstan_friction_only_dissipates() {
    // the power the cables give the robot, alpha_dot^T Z_mu f, is at most the frictionless
    // alpha_dot^T Z f: the pulleys take (t_in - t_out) v >= 0 at every contact
    let mut rng = StdRng::seed_from_u64(6);
    let mut strictly = 0;
    for robot in all_presets() {
        let r = with(&robot, &[mu(0.3)]);
        for _ in 0..30 {
            let alpha = random_vector(r.n_joints(), 1.0, &mut rng);
            let alpha_dot = random_vector(r.n_joints(), 2.0, &mut rng);
            let f: Vec<f64> = (0..r.n_cables()).map(|j| 5.0 + 10.0 * j as f64).collect();
            let z_mu = r.capstan_transmission(&alpha, &alpha_dot, Sliding::Velocity).unwrap();
            let z = z_of(&r, &alpha, &alpha_dot);
            let power = |z: &nalgebra::DMatrix<f64>| -> f64 {
                (0..r.n_joints()).map(|i| alpha_dot[i] * (0..r.n_cables()).map(|j| z[(i, j)] * f[j]).sum::<f64>()).sum()
            };
            let (with_friction, without) = (power(&z_mu), power(&z));
            assert!(with_friction <= without + 1e-12, "{} at {alpha:?}: {with_friction} > {without}", r.name());
            if with_friction < without - 1e-6 {
                strictly += 1;
            }
        }
    }
    assert!(strictly > 100, "friction should dissipate at most states ({strictly})");
}

/// One joint pulled by one cable on its right (seed 003 case b) against its springs, which
/// bend it to the left at rest: the cable then wraps its base pulley (on the outside of the bend).
fn one_joint() -> Robot {
    let text = r#"
name = "one-joint"
joints = 1
[geometry]
diagonal_length = 0.1
short_length = 0.05
pulley_radius = 0.007
gravity = [0.0, 0.0]
[mass]
short_bar = 0.1
left_diagonal_bar = 0.02
right_diagonal_bar = 0.02
[springs]
k_left = 400.0
k_right = 400.0
free_length = 0.07
free_length_left = 0.05
free_length_right = 0.11
[[cables]]
name = "right"
route = ["right"]
[actuation]
drum_radius = 0.02
f_min = 1.0
[friction]
capstan_mu = 0.25
"#;
    Robot::from_toml_str(text, "one-joint").unwrap()
}

#[test]
fn the_static_hysteresis_of_one_joint_is_its_closed_form() {
    // the cable wraps the base pulley by theta(alpha) = alpha/2 + asin(r / l_r(alpha)) (the
    // turn from the vertical to the tangent towards the tip, seed 003 Eq. 4): at rest the
    // springs balance t Z with t = f exp(-mu s theta), s = +1 reeling in, -1 paying out
    let robot = one_joint();
    let (l, b, r, mu) = (0.1f64, 0.05f64, 0.007f64, 0.25f64);
    let theta = |a: f64| {
        let lr = (l * l - b * b * (a / 2.0).cos().powi(2)).sqrt() + b * (a / 2.0).sin();
        a / 2.0 + (r / lr).asin()
    };
    let frictionless = with(&robot, &[mu_zero()]);
    let f = 8.0;
    let closed_form = |s: f64| -> f64 {
        // spring torque d(alpha) = Z(alpha) t: bisection on the frictionless model's own residual
        let g = |a: f64| frictionless.static_residual(&[a], &[f * (-mu * s * theta(a)).exp()], None).unwrap()[0];
        let (mut lo, mut hi) = (-1.5, 1.5);
        assert!(g(lo).signum() != g(hi).signum());
        for _ in 0..200 {
            let mid = 0.5 * (lo + hi);
            if g(mid).signum() == g(lo).signum() {
                lo = mid;
            } else {
                hi = mid;
            }
        }
        0.5 * (lo + hi)
    };
    let reeling = robot.pose_under_tensions(&[f], None, Sliding::ReelingIn, None, 1e-12, 50).unwrap();
    let paying = robot.pose_under_tensions(&[f], None, Sliding::PayingOut, None, 1e-12, 50).unwrap();
    let plain = frictionless.pose_under_tensions(&[f], None, Sliding::ReelingIn, None, 1e-12, 50).unwrap();
    let (a_in, a_out) = (closed_form(1.0), closed_form(-1.0));
    assert!(theta(a_in) > 0.05 && theta(a_out) > 0.05, "the cable must wrap its pulley: {a_in}, {a_out}");
    assert!((reeling.alpha[0] - a_in).abs() < 1e-9, "reeling in: {} vs {a_in}", reeling.alpha[0]);
    assert!((paying.alpha[0] - a_out).abs() < 1e-9, "paying out: {} vs {a_out}", paying.alpha[0]);
    // the frictionless pose lies inside the band, and the band is wide: degrees, not rounding
    let width = (a_out - a_in).to_degrees();
    assert!(a_in.min(a_out) < plain.alpha[0] && plain.alpha[0] < a_in.max(a_out));
    assert!(width.abs() > 1.0, "hysteresis width {width} deg");
    // and Sliding::Velocity has no direction at rest
    let err = robot.pose_under_tensions(&[f], None, Sliding::Velocity, None, 1e-12, 50).unwrap_err().to_string();
    assert!(err.contains("sliding"), "{err}");
}

fn mu_zero() -> (&'static str, ParameterValue) {
    mu(0.0)
}

#[test]
fn mu_zero_is_the_model_without_friction_to_the_last_bit() {
    let robot = presets::load("3x-fully-actuated").unwrap();
    let zero = with(&robot, &[mu_zero()]);
    assert!(!zero.has_capstan());
    let mut rng = StdRng::seed_from_u64(7);
    for _ in 0..20 {
        let alpha = random_vector(3, 1.0, &mut rng);
        let alpha_dot = random_vector(3, 2.0, &mut rng);
        let f = [10.0, 20.0, 15.0, 12.0];
        let a = robot.forward_dynamics(&alpha, &alpha_dot, &f, None).unwrap();
        let b = zero.forward_dynamics(&alpha, &alpha_dot, &f, None).unwrap();
        assert_eq!(a, b);
        let z = z_of(&robot, &alpha, &alpha_dot);
        let z_mu = zero.capstan_transmission(&alpha, &alpha_dot, Sliding::Velocity).unwrap();
        assert_eq!(z, z_mu);
    }
}

#[test]
fn bad_friction_coefficients_are_named() {
    let robot = presets::load("3x-fully-actuated").unwrap();
    for (value, words) in [(-0.1, "friction.capstan_mu"), (5.0, "at most 2")] {
        let err = robot.replace(&[mu(value)]).unwrap_err().to_string();
        assert!(err.contains(words) && err.contains("capstan_mu"), "{err}");
    }
    let err = robot.replace(&[("capstan_mu", ParameterValue::List(vec![0.1, 0.2]))]).unwrap_err().to_string();
    assert!(err.contains("one per cable"), "{err}");
    let err = robot.replace(&[("capstan_velocity", ParameterValue::Number(0.0))]).unwrap_err().to_string();
    assert!(err.contains("friction.capstan_velocity"), "{err}");
}

/// The power balance of every cable: its friction takes alpha_dot^T (Z - Z_mu) e_j >= 0 per
/// unit tension, at 2,000 random states per preset and contact model (before the sliding speed
/// had the tangent point's motion on its turning pulley, 1-2 % of the states injected power).
#[test]
fn capstan_friction_dissipates_on_every_cable_at_thousands_of_states() {
    let mut rng = StdRng::seed_from_u64(7);
    for robot in all_presets() {
        for contact in ["wrapped", "taut"] {
            let r = with(&robot, &[mu(0.3), ("pulley_contact", ParameterValue::Word(contact.into()))]);
            let (mut tried, mut worst) = (0, 0.0f64);
            for _ in 0..2000 {
                let alpha = random_vector(r.n_joints(), 1.0, &mut rng);
                let alpha_dot = random_vector(r.n_joints(), 3.0, &mut rng);
                let Ok(z_mu) = r.capstan_transmission(&alpha, &alpha_dot, Sliding::Velocity) else { continue };
                let z = z_of(&r, &alpha, &alpha_dot);
                tried += 1;
                for j in 0..r.n_cables() {
                    let loss: f64 = (0..r.n_joints()).map(|i| alpha_dot[i] * (z[(i, j)] - z_mu[(i, j)])).sum();
                    worst = worst.min(loss);
                }
            }
            eprintln!("{} ({contact}): {tried} states, worst friction power per unit tension {worst:e} W/N", r.name());
            assert!(tried > 1000, "{} ({contact}): only {tried} states evaluated", r.name());
            assert!(worst > -1e-12, "{} ({contact}): friction injects {worst:e} W per newton", r.name());
        }
    }
}
