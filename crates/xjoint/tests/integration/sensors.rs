//! The sensors of the simulation held to what they model: the Butterworth
//! filter's gains (unit at DC, 1/sqrt(2) at the cutoff, third-order roll-off),
//! the diagonal-bar encoders inverted to the joint angles (seed 001 Eq. 38),
//! seeded force noise of the stated deviation, and the joint angles integrated
//! from the motor encoders (seed 003 Eq. 35) converging to the true ones at
//! first order in the step.

use xjoint::sim::sensors::{Butterworth3, JointSource, SensorOptions, Sensors};
use xjoint::{presets, Robot};

/// Steady-state amplitude of the filter's response to a unit sine at `f_hz`.
fn amplitude(f_hz: f64, rate: f64) -> f64 {
    let mut filter = Butterworth3::new(30.0, rate, 1).unwrap();
    let n = (20.0 * rate) as usize; // 20 s: transients gone
    let mut peak = 0.0f64;
    for i in 0..n {
        let y = filter.filter(0, (2.0 * std::f64::consts::PI * f_hz * i as f64 / rate).sin());
        if i > n - (rate / f_hz) as usize * 4 {
            peak = peak.max(y.abs());
        }
    }
    peak
}

#[test]
fn the_butterworth_filter_has_its_gains() {
    let rate = 1000.0;
    let mut filter = Butterworth3::new(30.0, rate, 1).unwrap();
    let last = (0..2000).map(|_| filter.filter(0, 1.0)).last().unwrap();
    assert!((last - 1.0).abs() < 1e-9, "unit DC gain: {last}");
    // the bilinear transform is prewarped at the cutoff: -3 dB there exactly
    let at_cutoff = amplitude(30.0, rate);
    assert!((at_cutoff - 0.5f64.sqrt()).abs() < 0.005, "gain at the cutoff {at_cutoff}");
    // third order: about 1/1000 a decade above (the bilinear transform attenuates more)
    let decade = amplitude(300.0, rate);
    assert!(decade < 1.2e-3 && decade > 1e-5, "gain a decade above {decade}");
    assert!(Butterworth3::new(600.0, rate, 1).is_err(), "a cutoff above Nyquist is refused");
}

fn sensors(robot: &Robot, options: SensorOptions) -> Sensors {
    Sensors::new(robot, options, 1e-3).unwrap()
}

#[test]
fn joint_encoders_give_the_joint_angles_to_their_resolution() {
    let robot = presets::load("3j3c-prototype").unwrap();
    let alpha = [0.31, -0.22, 0.45];
    let mut data = robot.create_data();
    robot.evaluate(&mut data, &alpha, &[0.0; 3]).unwrap();
    let theta = robot.motor_angles(&alpha).unwrap();
    for (resolution, tol) in [(0.0, 1e-12), (2.0 * std::f64::consts::PI / 2f64.powi(19), 4e-5)] {
        let options = SensorOptions { joints: JointSource::JointEncoders, joint_resolution: resolution, ..Default::default() };
        let mut s = sensors(&robot, options);
        s.measure(&robot, &data, &[0.0; 3], &theta, [0.0; 2], &[0.0; 3]).unwrap();
        for i in 0..3 {
            assert!((s.alpha[i] - alpha[i]).abs() < tol, "resolution {resolution}: joint {i}: {} vs {}", s.alpha[i], alpha[i]);
        }
        if resolution > 0.0 {
            assert!(s.alpha.iter().zip(&alpha).any(|(m, a)| m != a), "a quantised encoder is not exact");
        }
    }
}

#[test]
fn force_noise_is_seeded_and_has_its_deviation() {
    let robot = presets::load("4j3c-force").unwrap();
    let mut data = robot.create_data();
    robot.evaluate(&mut data, &[0.0; 4], &[0.0; 4]).unwrap();
    let theta = vec![0.0; 3];
    let record = |seed: u64| -> Vec<f64> {
        let mut s = sensors(&robot, SensorOptions { force_noise: 0.5, seed, ..Default::default() });
        (0..20000)
            .map(|_| {
                s.measure(&robot, &data, &[0.0; 4], &theta, [2.0, -1.0], &[0.0; 3]).unwrap();
                s.force[0] - 2.0
            })
            .collect()
    };
    let a = record(7);
    let mean = a.iter().sum::<f64>() / a.len() as f64;
    let std = (a.iter().map(|x| (x - mean).powi(2)).sum::<f64>() / (a.len() - 1) as f64).sqrt();
    assert!(mean.abs() < 0.02 && (std - 0.5).abs() < 0.015, "mean {mean}, deviation {std} (0.5 N)");
    assert_eq!(a, record(7), "the same seed repeats the noise");
    assert_ne!(a, record(8), "another seed gives other noise");
}

/// The largest error of the motor-encoder estimate along a smooth motion of
/// the rigid-cable robot sampled in `steps` steps.
fn motor_encoder_error(robot: &Robot, steps: usize) -> f64 {
    let options = SensorOptions { joints: JointSource::MotorEncoders { elastic: None, stiffness_at_tension: false }, ..Default::default() };
    let mut s = sensors(robot, options);
    let mut data = robot.create_data();
    let mut worst = 0.0f64;
    for k in 0..=steps {
        let u = k as f64 / steps as f64;
        let alpha = [0.4 * u, -0.3 * u * u, 0.35 * (1.0 - (3.0 * u).cos())];
        robot.evaluate(&mut data, &alpha, &[0.0; 3]).unwrap();
        let theta = robot.motor_angles(&alpha).unwrap();
        s.measure(robot, &data, &[0.0; 3], &theta, [0.0; 2], &vec![0.0; robot.n_cables()]).unwrap();
        worst = s.alpha.iter().zip(&alpha).fold(worst, |m, (e, a)| m.max((e - a).abs()));
    }
    worst
}

#[test]
fn motor_encoders_give_the_joint_angles_at_first_order_in_the_step() {
    let robot = presets::load("3x-fully-actuated").unwrap();
    let (coarse, fine) = (motor_encoder_error(&robot, 200), motor_encoder_error(&robot, 400));
    assert!(coarse < 2e-3, "error {coarse} rad with 200 steps");
    let order = (coarse / fine).log2();
    assert!((order - 1.0).abs() < 0.2, "errors {coarse} and {fine}: order {order}, not 1");
}

#[test]
fn a_period_that_is_not_finite_and_positive_is_refused_by_name() {
    let robot = presets::load("4j3c-force").unwrap();
    for period in [0.0, -1e-3, f64::NAN, f64::INFINITY] {
        match Sensors::new(&robot, SensorOptions::default(), period) {
            Err(e) => assert_eq!(e.field(), "period", "{e}"),
            Ok(_) => panic!("period {period} was accepted"),
        }
    }
}
