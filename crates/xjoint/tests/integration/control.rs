//! Controllers: equilibrium tensions at zero error, the equations each law
//! enforces, tension bounds.

use crate::support::{assert_close, random_vector};

use nalgebra::{DMatrix, DVector};
use rand::{rngs::StdRng, Rng, SeedableRng};
use xjoint::{
    presets, Admittance, ContactSupervisor, Controller, EquilibriumOptions, Gains, JointCtc, JointCtcOptions, Measurement, Outputs, Phfmc,
    Reference, Robot, Target, TaskController, TaskLaw, TensionLimits,
};

fn xy() -> Outputs {
    Outputs::parse("xy").unwrap()
}

fn limits(f_min: f64, f_max: Option<f64>) -> TensionLimits {
    TensionLimits { f_min, f_max }
}

fn equilibrium(robot: &Robot, targets: &[Target], f_min: f64, f_ext: Option<Vec<f64>>) -> xjoint::Equilibrium {
    robot.equilibrium(targets, &EquilibriumOptions { f_min, f_ext, ..Default::default() }).unwrap()
}

#[test]
fn every_controller_returns_the_equilibrium_tensions_at_zero_error() {
    let robot = presets::load("4j3c-force").unwrap();
    let eq = equilibrium(&robot, &[Target::X(-0.12), Target::Y(0.33)], 10.0, None);
    let ee = robot.end_effector(&eq.alpha).unwrap();
    let zero = [0.0; 4];
    let m = Measurement { alpha: &eq.alpha, alpha_dot: &zero, f_ext: None };
    let q = [ee[0], ee[1]];
    let r = Reference { q: &q, q_dot: &[0.0; 2], q_ddot: &[0.0; 2], force: None };
    let g = Gains::from_omega(12.0, 2);
    for law in [TaskLaw::Ctc, TaskLaw::Pctc] {
        let mut c = TaskController::new(&robot, law, xy(), g.clone(), limits(10.0, None)).unwrap();
        let f = c.step(&m, &r, 1e-3).unwrap().to_vec();
        assert_close(&f, &eq.tensions, 1e-9, &format!("{law:?}"));
    }
    let mut adm = Admittance::new(&robot, xy(), g.clone(), vec![1.0; 2], vec![40.0; 2], vec![100.0; 2], limits(10.0, None)).unwrap();
    assert_close(adm.step(&m, &r, 1e-3).unwrap(), &eq.tensions, 1e-9, "admittance");

    // PHFMC against a wall: the equilibrium holds a wall force on the robot
    let f_wall = vec![3.0, 0.0];
    let eq = equilibrium(&robot, &[Target::X(-0.15), Target::Y(0.3)], 10.0, Some(f_wall.clone()));
    let ee = robot.end_effector(&eq.alpha).unwrap();
    let m = Measurement { alpha: &eq.alpha, alpha_dot: &zero, f_ext: Some(&f_wall) };
    let q = [ee[0], ee[1]];
    let r = Reference { q: &q, q_dot: &[0.0; 2], q_ddot: &[0.0; 2], force: Some(&[3.0]) };
    let mut ph = Phfmc::new(
        &robot,
        xy(),
        Outputs::parse("x").unwrap(),
        Gains::from_omega(12.0, 1),
        vec![0.1],
        vec![10.0],
        false,
        limits(10.0, None),
    )
    .unwrap();
    assert_close(ph.step(&m, &r, 1e-3).unwrap(), &eq.tensions, 1e-9, "PHFMC");
    let pctc = TaskController::new(&robot, TaskLaw::Pctc, xy(), g, limits(10.0, None)).unwrap();
    let mut sup = ContactSupervisor::new(pctc, ph, 1.0, 1.0).unwrap();
    assert_close(sup.step(&m, &r, 1e-3).unwrap(), &eq.tensions, 1e-9, "supervisor");
    assert!(sup.in_contact(), "3 N on the wall is a contact");

    // joint-space CTC on the fully actuated robot: lower bound max(t_min, f_min) = 8.5 N at rest
    let robot = presets::load("3x-fully-actuated").unwrap();
    let eq = equilibrium(&robot, &[Target::Joint(0, 0.3), Target::Joint(1, -0.2), Target::Joint(2, 0.4)], 8.5, None);
    let mut ctc = JointCtc::new(&robot, Gains::from_omega(11.0, 3), limits(2.0, None), JointCtcOptions::default()).unwrap();
    let m = Measurement { alpha: &eq.alpha, alpha_dot: &[0.0; 3], f_ext: None };
    let r = Reference { q: &eq.alpha, q_dot: &[0.0; 3], q_ddot: &[0.0; 3], force: None };
    assert_close(ctc.step(&m, &r, 2e-3).unwrap(), &eq.tensions, 1e-9, "joint CTC");
}

fn random_state(robot: &Robot, rng: &mut StdRng) -> (Vec<f64>, Vec<f64>) {
    let n = robot.n_joints();
    (random_vector(n, 0.6, rng), random_vector(n, 0.5, rng))
}

#[test]
fn task_ctc_output_gives_q_ddot_equal_to_w() {
    let mut rng = StdRng::seed_from_u64(21);
    for (name, outputs) in [("4j3c-force", "xy"), ("6j4c", "xyg"), ("3x-fully-actuated", "xyg"), ("2j2c", "x")] {
        let robot = presets::load(name).unwrap();
        let out = Outputs::parse(outputs).unwrap();
        let mut c = TaskController::new(&robot, TaskLaw::Ctc, out, Gains::from_omega(10.0, out.len()), limits(10.0, None)).unwrap();
        let mut solved = 0;
        for _ in 0..40 {
            let (a, v) = random_state(&robot, &mut rng);
            let ee = robot.end_effector(&a).unwrap();
            let q: Vec<f64> = out.rows().iter().map(|r| ee[*r] + rng.random_range(-0.01..0.01)).collect();
            let qd: Vec<f64> = (0..out.len()).map(|_| rng.random_range(-0.1..0.1)).collect();
            let qdd: Vec<f64> = (0..out.len()).map(|_| rng.random_range(-1.0..1.0)).collect();
            let m = Measurement { alpha: &a, alpha_dot: &v, f_ext: None };
            let r = Reference { q: &q, q_dot: &qd, q_ddot: &qdd, force: None };
            let f = match c.step(&m, &r, 1e-3) {
                Ok(f) => f.to_vec(),
                // the null vector of J M^-1 Z can have mixed signs: CTC cannot keep
                // every cable taut there, which is reported (seed 001 §3)
                Err(xjoint::Error::Infeasible { .. }) => continue,
                Err(e) => panic!("{e}"),
            };
            solved += 1;
            let acc = robot.forward_dynamics(&a, &v, &f, None).unwrap();
            let j = robot.jacobian(&a, out).unwrap();
            let jd = robot.jacobian_dot_times(&a, &v, out).unwrap();
            let q_ddot = j * DVector::from_vec(acc) + jd;
            let w = &c.diagnostics().w;
            let scale = w.iter().fold(1.0f64, |m, x| m.max(x.abs()));
            assert_close(q_ddot.as_slice(), w, 1e-9 * scale, &format!("{name}: q_ddot = w"));
            assert!(f.iter().all(|x| *x >= 10.0 - 1e-9));
            let at_min = f.iter().filter(|x| (**x - 10.0).abs() < 1e-9).count();
            assert!(at_min >= 1, "{name}: one cable at f_min");
        }
        assert!(solved >= 5, "{name}: only {solved} feasible states");
    }
}

/// P, J^+ from scratch with nalgebra's SVD (independent of the controller's Jacobi code).
fn projection_and_pinv(robot: &Robot, a: &[f64], out: Outputs) -> (DMatrix<f64>, DMatrix<f64>) {
    let p = robot.projection(a).unwrap().p;
    let j = robot.jacobian(a, out).unwrap();
    let jp = j.clone().pseudo_inverse(1e-12).unwrap();
    (p, jp)
}

#[test]
fn pctc_and_phfmc_satisfy_their_projected_equations() {
    let mut rng = StdRng::seed_from_u64(22);
    let robot = presets::load("4j3c-force").unwrap();
    let out = xy();
    let mut pctc = TaskController::new(&robot, TaskLaw::Pctc, out, Gains::from_omega(10.0, 2), limits(10.0, None)).unwrap();
    let mut ph =
        Phfmc::new(&robot, out, Outputs::parse("x").unwrap(), Gains::from_omega(12.0, 1), vec![0.1], vec![10.0], true, limits(10.0, None))
            .unwrap();
    for _ in 0..20 {
        let (a, v) = random_state(&robot, &mut rng);
        let mut data = robot.create_data();
        robot.evaluate(&mut data, &a, &v).unwrap();
        let (p, jp) = projection_and_pinv(&robot, &a, out);
        let j = robot.jacobian(&a, out).unwrap();
        let jd = robot.jacobian_dot_times(&a, &v, out).unwrap();
        let ee = robot.end_effector(&a).unwrap();
        let q = [ee[0] + 0.01, ee[1] - 0.01];
        let r = Reference { q: &q, q_dot: &[0.05, 0.0], q_ddot: &[0.2, -0.3], force: Some(&[2.5]) };
        // seed 001 Eq. 31: P (M J^+ (w - Jdot alpha_dot) + d) = P Z f
        let m = Measurement { alpha: &a, alpha_dot: &v, f_ext: None };
        let f = DVector::from_column_slice(pctc.step(&m, &r, 1e-3).unwrap());
        let w = DVector::from_column_slice(&pctc.diagnostics().w);
        let lhs = &p * (&data.mass * (&jp * (&w - &jd)) + &data.bias);
        let rhs = &p * &data.z * &f;
        assert_close(lhs.as_slice(), rhs.as_slice(), 1e-10, "PCTC Eq. 31");
        // seed 000 Eq. 10 with E_p = y, E_f = x and the measured tangential force
        let f_ext = [2.0, 0.4];
        let m = Measurement { alpha: &a, alpha_dot: &v, f_ext: Some(&f_ext) };
        let integral_before = ph.state().to_vec();
        let f = DVector::from_column_slice(ph.step(&m, &r, 1e-3).unwrap());
        let s = ph.state();
        assert!((s[1] - integral_before[1] - 1e-3 * (2.5 - 2.0)).abs() < 1e-15, "force integral");
        let wp = ph.diagnostics().w[0];
        let h = 2.5 + 0.1 * (2.5 - 2.0) + 10.0 * s[1];
        let ep_w = DVector::from_vec(vec![0.0, wp]);
        let lhs = &p * (&data.mass * (&jp * (&ep_w - &jd)) + &data.bias);
        let rhs = &p * (&data.z * &f + j.transpose() * DVector::from_vec(vec![h, 0.4]));
        assert_close(lhs.as_slice(), rhs.as_slice(), 1e-10, "PHFMC Eq. 10");
    }
}

#[test]
fn outputs_stay_within_bounds_or_are_flagged() {
    let mut rng = StdRng::seed_from_u64(23);
    let robot = presets::load("4j3c-force").unwrap();
    let mut c = TaskController::new(&robot, TaskLaw::Pctc, xy(), Gains::from_omega(30.0, 2), limits(10.0, Some(60.0))).unwrap();
    let mut flagged = 0;
    for _ in 0..200 {
        let (a, v) = random_state(&robot, &mut rng);
        let ee = robot.end_effector(&a).unwrap();
        let q = [ee[0] + rng.random_range(-0.05..0.05), ee[1] + rng.random_range(-0.05..0.05)];
        let m = Measurement { alpha: &a, alpha_dot: &v, f_ext: None };
        let r = Reference { q: &q, q_dot: &[0.0; 2], q_ddot: &[0.0; 2], force: None };
        let f = c.step(&m, &r, 1e-3).unwrap().to_vec();
        let d = c.diagnostics();
        for (j, x) in f.iter().enumerate() {
            assert!(*x >= 10.0 - 1e-9 && *x <= 60.0 + 1e-9, "bounds {f:?}");
            if (*x - 60.0).abs() < 1e-12 {
                assert!(d.saturated[j], "a tension at f_max is flagged");
            }
        }
        let m = d.min_cable.unwrap();
        assert!((f[m] - 10.0).abs() < 1e-12);
        flagged += d.saturated.iter().filter(|s| **s).count();
    }
    assert!(flagged > 0, "the test reaches the upper bound");
}

#[test]
fn admittance_reference_follows_eq33() {
    let robot = presets::load("4j3c-force").unwrap();
    let eq = equilibrium(&robot, &[Target::X(-0.12), Target::Y(0.33)], 10.0, None);
    let ee = robot.end_effector(&eq.alpha).unwrap();
    let (md, dd, kd) = (2.0, 40.0, 0.0);
    let mut adm =
        Admittance::new(&robot, xy(), Gains::from_omega(12.0, 2), vec![md; 2], vec![dd; 2], vec![kd; 2], limits(10.0, None)).unwrap();
    let q = [ee[0], ee[1]];
    let r = Reference { q: &q, q_dot: &[0.0; 2], q_ddot: &[0.0; 2], force: None };
    let f_ext = [1.0, -0.5];
    let m = Measurement { alpha: &eq.alpha, alpha_dot: &[0.0; 4], f_ext: Some(&f_ext) };
    let dt = 1e-3;
    let mut v = [0.0f64; 2];
    let mut x = q;
    for _ in 0..5 {
        adm.step(&m, &r, dt).unwrap();
        for k in 0..2 {
            let acc = (f_ext[k] - dd * v[k]) / md;
            v[k] += acc * dt;
            x[k] += v[k] * dt;
        }
    }
    assert_close(adm.reference_position(), &x, 1e-15, "Eq. 33");
    // cobot mode: the reference velocity tends to D_d^-1 f
    for _ in 0..20000 {
        adm.step(&m, &r, dt).unwrap();
    }
    let s = adm.state();
    assert_close(&s[2..4], &[f_ext[0] / dd, f_ext[1] / dd], 1e-9, "cobot velocity D_d^-1 f");
}

#[test]
fn bad_configuration_is_an_error_not_a_panic() {
    let robot = presets::load("4j3c-force").unwrap();
    assert!(
        TaskController::new(&robot, TaskLaw::Pctc, Outputs::parse("xyg").unwrap(), Gains::from_omega(1.0, 3), limits(10.0, None)).is_err()
    );
    assert!(TaskController::new(&robot, TaskLaw::Pctc, xy(), Gains::from_omega(1.0, 3), limits(10.0, None)).is_err());
    assert!(TaskController::new(&robot, TaskLaw::Pctc, xy(), Gains::from_omega(1.0, 2), limits(10.0, Some(5.0))).is_err());
    assert!(JointCtc::new(&robot, Gains::from_omega(1.0, 4), limits(1.0, None), JointCtcOptions::default()).is_err());
    let mut c = TaskController::new(&robot, TaskLaw::Pctc, xy(), Gains::from_omega(1.0, 2), limits(10.0, None)).unwrap();
    let m = Measurement { alpha: &[0.0, f64::NAN, 0.0, 0.0], alpha_dot: &[0.0; 4], f_ext: None };
    let r = Reference { q: &[0.0, 0.3], q_dot: &[0.0; 2], q_ddot: &[0.0; 2], force: None };
    assert!(c.step(&m, &r, 1e-3).is_err());
    let m = Measurement { alpha: &[0.0; 4], alpha_dot: &[0.0; 4], f_ext: None };
    assert!(c.step(&m, &r, -1.0).is_err());
    let r = Reference { q: &[0.0], q_dot: &[0.0; 2], q_ddot: &[0.0; 2], force: None };
    assert!(c.step(&m, &r, 1e-3).is_err());
}

#[test]
fn a_shared_evaluation_gives_the_same_output_as_the_laws_own() {
    let robot = presets::load("3j3c-prototype").unwrap();
    let mut rng = StdRng::seed_from_u64(21);
    for law in [TaskLaw::Ctc, TaskLaw::Pctc] {
        let ctrl = TaskController::new(&robot, law, xy(), Gains::from_omega(12.0, 2), limits(10.0, None)).unwrap();
        for _ in 0..5 {
            let (alpha, alpha_dot) = random_state(&robot, &mut rng);
            let q: Vec<f64> = robot.end_effector(&alpha).unwrap()[..2].iter().map(|v| v + 0.01).collect();
            let r = Reference { q: &q, q_dot: &[0.1, -0.2], q_ddot: &[0.3, 0.0], force: None };
            let m = Measurement { alpha: &alpha, alpha_dot: &alpha_dot, f_ext: None };
            let (mut own, mut shared) = (ctrl.clone(), ctrl.clone());
            // tensions or the error (CTC may find no taut distribution), to compare exactly
            let outcome = |c: &mut TaskController, m: &Measurement| format!("{:?}", c.output(m, &r).map(|f| f.to_vec()));
            let expected = outcome(&mut own, &m);
            let mut data = robot.create_data();
            robot.evaluate(&mut data, &alpha, &alpha_dot).unwrap();
            assert!(shared.adopt_evaluation(&data), "{law:?}: the evaluation is taken");
            assert_eq!(outcome(&mut shared, &m), expected, "{law:?}");
            // a different measurement afterwards is evaluated anew, not read from the shared one
            let other: Vec<f64> = alpha.iter().map(|a| a + 0.05).collect();
            let m2 = Measurement { alpha: &other, alpha_dot: &alpha_dot, f_ext: None };
            assert_eq!(outcome(&mut shared, &m2), outcome(&mut own, &m2), "{law:?}: after a new measurement");
        }
    }
    // the force laws take it too: PHFMC (x on force, y on position) and the admittance on PCTC
    let boxed: Vec<Box<dyn Controller + Send + Sync>> = vec![
        Box::new(
            Phfmc::new(
                &robot,
                xy(),
                Outputs::parse("x").unwrap(),
                Gains::from_omega(12.0, 1),
                vec![0.1],
                vec![10.0],
                false,
                limits(10.0, None),
            )
            .unwrap(),
        ),
        Box::new(
            Admittance::new(&robot, xy(), Gains::from_omega(12.0, 2), vec![1.0; 2], vec![40.0; 2], vec![100.0; 2], limits(10.0, None))
                .unwrap(),
        ),
    ];
    for ctrl in boxed {
        let (alpha, alpha_dot) = random_state(&robot, &mut rng);
        let q: Vec<f64> = robot.end_effector(&alpha).unwrap()[..2].iter().map(|v| v + 0.01).collect();
        let r = Reference { q: &q, q_dot: &[0.1, -0.2], q_ddot: &[0.3, 0.0], force: Some(&[2.0]) };
        let m = Measurement { alpha: &alpha, alpha_dot: &alpha_dot, f_ext: Some(&[1.5, 0.2]) };
        let (mut own, mut shared) = (ctrl.boxed_clone(), ctrl.boxed_clone());
        let outcome = |c: &mut Box<dyn Controller + Send + Sync>| format!("{:?}", c.step(&m, &r, 1e-3).map(|f| f.to_vec()));
        let mut data = robot.create_data();
        robot.evaluate(&mut data, &alpha, &alpha_dot).unwrap();
        assert!(shared.adopt_evaluation(&data));
        assert_eq!(outcome(&mut shared), outcome(&mut own));
    }
    // a workspace of a modified copy of the robot (same sizes) is refused
    let mut spec = robot.spec().clone();
    spec.mass.short_bar *= 3.0;
    let heavier = Robot::from_spec(spec).unwrap();
    let mut ctrl = TaskController::new(&robot, TaskLaw::Pctc, xy(), Gains::from_omega(12.0, 2), limits(10.0, None)).unwrap();
    let mut data = heavier.create_data();
    heavier.evaluate(&mut data, &[0.2, -0.1, 0.15], &[0.3, 0.1, -0.2]).unwrap();
    assert!(!ctrl.adopt_evaluation(&data), "another robot's evaluation");
    // and one of a robot built anew from the same description is taken
    let twin = Robot::from_spec(robot.spec().clone()).unwrap();
    let mut data = twin.create_data();
    twin.evaluate(&mut data, &[0.2, -0.1, 0.15], &[0.3, 0.1, -0.2]).unwrap();
    assert!(ctrl.adopt_evaluation(&data), "the same robot's evaluation");
    // a workspace of another robot is refused
    let mut ctrl = TaskController::new(&robot, TaskLaw::Pctc, xy(), Gains::from_omega(12.0, 2), limits(10.0, None)).unwrap();
    let other = presets::load("2j2c").unwrap();
    let mut data = other.create_data();
    other.evaluate(&mut data, &[0.1, 0.2], &[0.0, 0.0]).unwrap();
    assert!(!ctrl.adopt_evaluation(&data));
}
