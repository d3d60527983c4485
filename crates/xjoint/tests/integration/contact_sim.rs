//! Closed-loop runs with body contacts (`simulate` with a contact model): the contacts
//! logged per control instant, the force balance at a steady state against the supported
//! statics, the energy balance of a strike (the loss is the contacts' dissipation), no missed
//! contact in fuzzed fast motions, and a middle link pushing an object with
//! a set force under the link admittance.

use rand::rngs::StdRng;
use rand::{Rng, SeedableRng};
use xjoint::analysis::{linearize_supported, SupportModel, SupportedLinearization, SupportedOptions};
use xjoint::control::trajectory::{Profile, Trajectory};
use xjoint::control::{LinkAdmittance, LinkPoint};
use xjoint::control::{TaskController, TaskLaw};
use xjoint::model::contact::statics::supported_pose;
use xjoint::model::contact::{compile_obstacles, BodyKind, ContactModel, ContactParams, ContactSet, Core, ObstacleSpec, SupportOptions};
use xjoint::sim::{simulate, ForceSensor, Plant, PlantOptions, SimLog, SimOptions};
use xjoint::{presets, Controller, Gains, JointCtc, JointCtcOptions, Measurement, Outputs, Reference, Robot, TensionLimits};

use crate::support;

/// The 3-X robot at a middle pose and a box touching the right tip of joint 2's top bar
/// from the right (the scene of the supported statics' push tests).
fn scene(params: ContactParams) -> (Robot, Vec<f64>, ContactModel, usize) {
    let robot = presets::load("3x-fully-actuated").unwrap();
    let alpha = vec![0.2, -0.1, 0.15];
    let mut data = robot.create_data();
    robot.evaluate(&mut data, &alpha, &[0.0; 3]).unwrap();
    let bare = ContactModel::new(&robot, vec![], params.clone()).unwrap();
    let body = bare.bodies().iter().position(|b| b.kind == BodyKind::TopBar(1)).unwrap();
    // the right tip D of the top bar (its second end)
    let tip = bare.bodies()[body].p1.position(&data);
    let half_box = [0.01, 0.03];
    let centre = [tip[0] + params.bar_radius + half_box[0], tip[1]];
    let spec = ObstacleSpec::Box { center: centre, half_extents: half_box, angle_deg: 0.0 };
    let model = ContactModel::new(&robot, compile_obstacles(&[spec]).unwrap(), params).unwrap();
    (robot, alpha, model, body)
}

fn hold(alpha: &[f64], duration: f64) -> Trajectory {
    let mut t = Trajectory::new(alpha).unwrap();
    t.pause(duration).unwrap();
    t
}

/// Total normal force of the contacts logged on `row`.
fn normal_force(log: &SimLog, row: usize) -> f64 {
    log.contacts.iter().zip(&log.contact_rows).filter(|(_, r)| **r == row).map(|(c, _)| c.normal_force).sum()
}

/// max over joints of |Z t + sum J_c^T f_c - grad U| at `row` (rest: the force balance).
fn balance_residual(robot: &Robot, model: &ContactModel, log: &SimLog, row: usize) -> (f64, f64) {
    let (n, nc) = (robot.n_joints(), robot.n_cables());
    let alpha = &log.alpha[row * n..(row + 1) * n];
    let tensions = &log.cable_tensions[row * nc..(row + 1) * nc];
    let mut data = robot.create_data();
    robot.evaluate(&mut data, alpha, &vec![0.0; n]).unwrap();
    let mut set = model.create_set();
    model.contacts_into(&data, &vec![0.0; n], 0.0, &mut set).unwrap();
    let mut residual: Vec<f64> = (0..n).map(|i| -data.potential_gradient[i]).collect();
    for i in 0..n {
        for j in 0..nc {
            residual[i] += data.z[(i, j)] * tensions[j];
        }
    }
    // the logged contact forces (the law's at the logged state) through the Jacobians at the same pose
    let logged: Vec<_> = log.contacts.iter().zip(&log.contact_rows).filter(|(_, r)| **r == row).map(|(c, _)| *c).collect();
    assert_eq!(logged.len(), set.len(), "the contacts logged on row {row} are those of its pose");
    let mut contact_torque = vec![0.0; n];
    for (k, c) in logged.iter().enumerate() {
        let (jx, jy) = set.jacobian(k);
        let f = c.force();
        for i in 0..n {
            contact_torque[i] += jx[i] * f[0] + jy[i] * f[1];
        }
    }
    let scale = contact_torque.iter().fold(0.0_f64, |m, v| m.max(v.abs()));
    let worst = residual.iter().zip(&contact_torque).fold(0.0_f64, |m, (r, c)| m.max((r + c).abs()));
    (worst, scale)
}

/// A joint CTC (PD and gravity compensation: no integral, which would wind up against the
/// box) asked to move joint 2's top bar 3 mm into the box comes to rest pressing on it.
/// At that steady state the logged tensions and contact forces balance gravity to 1e-3 of
/// the contact torque, and the rigid supported statics under the same (constant) tensions
/// rest at the same pose (within the contact's compliance) with the same support force.
/// The contacts' dissipated power is never positive over the run, and negative while the
/// bar strikes the box.
#[test]
fn a_joint_ctc_pressing_a_link_on_a_box_rests_as_the_supported_statics() {
    let params = ContactParams { stiffness: 1e5, damping: 100.0, pulleys: false, ..Default::default() };
    let (robot, alpha, model, body) = scene(params.clone());
    let n = robot.n_joints();
    // the joint motion that closes the gap of the tip's contact by 3 mm (along its gradient)
    let mut data = robot.create_data();
    robot.evaluate(&mut data, &alpha, &[0.0; 3]).unwrap();
    let mut set = model.create_set();
    model.contacts_into(&data, &[0.0; 3], 1e-3, &mut set).unwrap();
    let k = set.points.iter().position(|c| c.body == body).expect("the tip touches the box");
    let a = set.normal_jacobian(k).to_vec();
    let aa: f64 = a.iter().map(|v| v * v).sum();
    let target: Vec<f64> = (0..n).map(|i| alpha[i] - 3e-3 * a[i] / aa).collect();
    let mut gains = Gains::from_omega(11.0, n);
    gains.ki = vec![0.0; n];
    let limits = TensionLimits { f_min: 2.0, f_max: None };
    let options = JointCtcOptions { friction_compensation: false, coriolis: true, t_min: 0.0 };
    let mut ctrl = JointCtc::new(&robot, gains, limits, options).unwrap();
    let duration = 3.0;
    let sim = SimOptions { duration, contacts: Some(model.clone()), ..Default::default() };
    let log = simulate(&robot, &mut ctrl, &hold(&target, duration), None, &alpha, &sim).unwrap();
    assert!(log.stopped.is_none(), "{:?}", log.stopped);
    let last = log.rows() - 1;
    assert_eq!(log.n_obstacles, 1);
    assert_eq!(log.obstacle_forces.len(), 2 * log.rows());
    assert_eq!(log.contact_power.len(), log.rows());
    // at rest
    let rate = log.alpha_dot[last * n..].iter().fold(0.0_f64, |m, v| m.max(v.abs()));
    assert!(rate < 1e-5, "not at rest: {rate:e} rad/s");
    let pressed = normal_force(&log, last);
    assert!(pressed > 1.0, "the bar does not press on the box ({pressed} N)");
    // the force balance with the logged quantities
    let (worst, scale) = balance_residual(&robot, &model, &log, last);
    assert!(worst < 1e-3 * scale, "force balance residual {worst:e} N m against a contact torque of {scale:e}");
    // the supported statics under the same tensions, from the run's pose
    let tensions = &log.cable_tensions[last * robot.n_cables()..];
    let support = SupportOptions { touch_tolerance: 1e-6, ..Default::default() };
    let pose = supported_pose(&robot, &model, tensions, Some(&log.alpha[last * n..]), &support).unwrap();
    let statics_force: f64 = pose.supports.iter().map(|s| s.force).sum();
    let moved = pose.alpha.iter().zip(&log.alpha[last * n..]).fold(0.0_f64, |m, (a, b)| m.max((a - b).abs()));
    // the compliant contact penetrates f / k: the rigid pose differs by about that over the lever
    let penetration = pressed / params.stiffness;
    assert!(moved < 20.0 * penetration / 0.03, "supported pose {moved:e} rad from the run's (penetration {penetration:e} m)");
    assert!((statics_force - pressed).abs() < 0.01 * pressed, "support force {statics_force} N vs the run's {pressed} N");
    // friction and damping never create energy; the strike dissipates
    let most = log.contact_power.iter().fold(f64::NEG_INFINITY, |m, p| m.max(*p));
    let least = log.contact_power.iter().fold(f64::INFINITY, |m, p| m.min(*p));
    assert!(most <= 1e-12, "a contact created energy: {most:e} W");
    assert!(least < -1e-6, "no dissipation logged ({least:e} W)");
    eprintln!(
        "joint CTC pressing a box: {pressed:.4} N at rest (statics {statics_force:.4} N, pose {moved:.2e} rad apart), \
         balance residual {worst:.2e} N m of {scale:.3} N m, contact power in [{least:.3e}, {most:.1e}] W"
    );
}

/// The must-show of body contact: the 3-X robot's middle link (joint 2's top bar) pushes the
/// box and holds a set force under the link admittance (Eq. 33 along the contact normal on
/// top of the joint CTC), the force sensor holding the box (`ForceSensor::Obstacle`; the bar's
/// tip D, also the end of joint 2's diagonal A-D and joint 3's B-C, is one contact, the top bar's). Over the last second the box's push along the normal stays within 2 % of
/// the set force (5 N, and 8 N in a second run); the measured force is the box's; the
/// tensions stay within [f_min, f_max]; the contacts never create energy.
#[test]
fn a_middle_link_holds_a_set_push_under_the_link_admittance() {
    let params = ContactParams { pulleys: false, ..Default::default() };
    let (robot, alpha, model, body) = scene(params);
    let n = robot.n_joints();
    let point = LinkPoint { body: model.bodies()[body], s: 1.0 };
    let limits = TensionLimits { f_min: 2.0, f_max: Some(200.0) };
    let options = JointCtcOptions { friction_compensation: false, coriolis: true, t_min: 0.0 };
    let duration = 3.0;
    let sim = SimOptions { duration, contacts: Some(model.clone()), force_sensor: ForceSensor::Obstacle(0), ..Default::default() };
    for set_force in [5.0, 8.0] {
        let mut ctrl =
            LinkAdmittance::new(&robot, point, [-1.0, 0.0], 5.0, 400.0, 0.0, Gains::from_omega(30.0, n), limits.clone(), options.clone())
                .unwrap();
        let log = simulate(&robot, &mut ctrl, &hold(&alpha, duration), Some(&[set_force]), &alpha, &sim).unwrap();
        assert!(log.stopped.is_none(), "{:?}", log.stopped);
        let rows = log.rows();
        // the box's force on the robot along the normal n = (-1, 0)
        let tail: Vec<f64> = (rows - 1000..rows).map(|r| -log.obstacle_forces[2 * r]).collect();
        let (lo, hi) = tail.iter().fold((f64::INFINITY, f64::NEG_INFINITY), |(a, b), f| (a.min(*f), b.max(*f)));
        assert!((lo - set_force).abs() < 0.02 * set_force && (hi - set_force).abs() < 0.02 * set_force, "{lo}..{hi} N for {set_force} N");
        // the (ideal) sensor measured the box's force, the sum of its logged contacts' forces
        let last = rows - 1;
        assert_eq!(&log.f_measured[2 * last..2 * last + 2], &log.obstacle_forces[2 * last..2 * last + 2]);
        let summed: f64 = log.contacts.iter().zip(&log.contact_rows).filter(|(_, r)| **r == last).map(|(c, _)| c.force()[0]).sum();
        assert!((summed - log.obstacle_forces[2 * last]).abs() < 1e-12, "contacts {summed} N, box {} N", log.obstacle_forces[2 * last]);
        assert!(log.contacts.iter().zip(&log.contact_rows).any(|(c, r)| *r == last && c.body == body), "the top bar does not touch");
        assert!(log.cable_tensions.iter().all(|t| (2.0 - 1e-9..=200.0 + 1e-9).contains(t)));
        assert!(log.contact_power.iter().all(|p| *p <= 1e-12));
        let nc = robot.n_cables();
        eprintln!(
            "link admittance, set {set_force} N: last second {lo:.4}..{hi:.4} N, tensions at the end {:?} N, pose moved {:.2e} rad",
            &log.cable_tensions[(rows - 1) * nc..],
            log.alpha[(rows - 1) * n..].iter().zip(&alpha).fold(0.0_f64, |m, (a, b)| m.max((a - b).abs()))
        );
    }
}

/// Bad contact options are refused by name before the run.
#[test]
fn a_force_sensor_on_bodies_needs_a_contact_model_and_existing_bodies() {
    let (robot, alpha, model, _) = scene(ContactParams::default());
    let mut ctrl =
        JointCtc::new(&robot, Gains::from_omega(11.0, 3), TensionLimits { f_min: 2.0, f_max: None }, JointCtcOptions::default()).unwrap();
    let no_model = SimOptions { duration: 0.01, force_sensor: ForceSensor::Bodies(vec![0]), ..Default::default() };
    let e = simulate(&robot, &mut ctrl, &hold(&alpha, 0.01), None, &alpha, &no_model).unwrap_err().to_string();
    assert!(e.contains("force_sensor") && e.contains("contact model"), "{e}");
    let far =
        SimOptions { duration: 0.01, contacts: Some(model.clone()), force_sensor: ForceSensor::Bodies(vec![999]), ..Default::default() };
    let e = simulate(&robot, &mut ctrl, &hold(&alpha, 0.01), None, &alpha, &far).unwrap_err().to_string();
    assert!(e.contains("force_sensor") && e.contains("999"), "{e}");
    let no_box = SimOptions { duration: 0.01, contacts: Some(model), force_sensor: ForceSensor::Obstacle(1), ..Default::default() };
    let e = simulate(&robot, &mut ctrl, &hold(&alpha, 0.01), None, &alpha, &no_box).unwrap_err().to_string();
    assert!(e.contains("force_sensor") && e.contains("obstacle 1"), "{e}");
    let other = presets::load("2j2c").unwrap();
    let wrong = ContactModel::new(&other, vec![], ContactParams::default()).unwrap();
    let mismatch = SimOptions { duration: 0.01, contacts: Some(wrong), ..Default::default() };
    let e = simulate(&robot, &mut ctrl, &hold(&alpha, 0.01), None, &alpha, &mismatch).unwrap_err().to_string();
    assert!(e.contains("contacts"), "{e}");
}

/// The deepest penetration of the contacts in `set`, as a share of the body's plus the
/// obstacle's thinnest half width (1: the cores meet, which a body must pass to cross a thin
/// obstacle), and in metres.
fn deepest(model: &ContactModel, set: &ContactSet) -> (f64, f64) {
    let mut most = (0.0_f64, 0.0_f64);
    for c in &set.points {
        let reach = model.bodies()[c.body].radius
            + match model.obstacles()[c.obstacle].core {
                Core::Rounded { radius, core } => radius + core.half[0].min(core.half[1]),
                Core::HalfPlane { .. } => f64::INFINITY,
            };
        most = (most.0.max(-c.gap / reach), most.1.max(-c.gap));
    }
    most
}

/// No missed contact: 1,000 fast closed-loop motions of the 3-X robot (a joint CTC with poles at
/// -60 rad/s and tensions within [2, 200] N, on gearless motors, tracking a quintic move of up to 1.2 rad per joint in 40 ms, body points up to
/// several m/s) against a thin obstacle (a segment of radius 0.5 mm, or a disc of 1 mm, one run
/// in four) put at a random point of a random body at the move's middle pose, so that it lies in
/// the robot's path. The controller runs every 2 ms and the plant takes 2 ms steps, in which the
/// fastest body travels several times the thinnest obstacle-plus-body radius: only the plant's
/// step control keeps it from crossing. The plant's substeps are observed one by one; the
/// penetration stays under half of the body's plus the obstacle's radius (the bound asserted;
/// a crossing needs 1).
#[test]
fn no_missed_contact_in_1000_fast_closed_loop_motions_against_thin_obstacles() {
    // gearless motors: through the 25:1 gears the motors' reflected inertia (15.6 kg per cable)
    // makes an impact at 5 m/s sink v sqrt(m / k) ~ 2 mm into the contact's spring, whatever the
    // step (docs/contact.rst); the step control is what this test is about
    let mut spec = presets::load("3x-fully-actuated").unwrap().spec().clone();
    spec.actuation.gear_ratio = 1.0;
    let robot = Robot::from_spec(spec).unwrap();
    let n = robot.n_joints();
    // frictionless: at this stiffness the regularised friction's slope would need ~1e5 substeps
    // per step (as the plant's own fuzz test)
    let params = ContactParams {
        stiffness: 1e8,
        damping: 300.0,
        friction: 0.0,
        bar_radius: 0.002,
        ee_radius: 0.004,
        pulleys: true,
        ..Default::default()
    };
    let bound = 0.5;
    let (period, move_time, steps) = (2e-3, 0.04, 25);
    let options = JointCtcOptions { friction_compensation: false, coriolis: true, t_min: 0.0 };
    let mut rng = StdRng::seed_from_u64(31);
    let (mut worst, mut worst_m, mut runs, mut touched, mut fastest, mut needed) = (0.0_f64, 0.0_f64, 0, 0, 0.0_f64, 0);
    let mut set = ContactModel::new(&robot, vec![], params.clone()).unwrap().create_set();
    let zeros = vec![0.0; n];
    while runs < 1000 {
        let alpha0: Vec<f64> = (0..n).map(|_| rng.random_range(-0.3..0.3)).collect();
        let target: Vec<f64> = alpha0.iter().map(|a| (a + rng.random_range(-1.0..1.0_f64)).clamp(-1.2, 1.2)).collect();
        let mut trajectory = Trajectory::new(&alpha0).unwrap();
        trajectory.move_to(&target, move_time, Profile::Quintic).unwrap();
        trajectory.pause(1.0).unwrap();
        // a thin obstacle at a body's point at the middle of the move
        let middle: Vec<f64> = alpha0.iter().zip(&target).map(|(a, b)| 0.5 * (a + b)).collect();
        let mut data = robot.create_data();
        robot.evaluate(&mut data, &middle, &zeros).unwrap();
        let bare = ContactModel::new(&robot, vec![], params.clone()).unwrap();
        let body = bare.bodies()[rng.random_range(0..bare.bodies().len())];
        let (a, b) = body.ends(&data);
        let s = rng.random_range(0.0..1.0);
        let centre = [a[0] + s * (b[0] - a[0]), a[1] + s * (b[1] - a[1])];
        let th = rng.random_range(-std::f64::consts::PI..std::f64::consts::PI);
        let spec = if runs % 4 == 3 {
            ObstacleSpec::Circle { center: centre, radius: 0.001 }
        } else {
            let d = [0.05 * th.cos(), 0.05 * th.sin()];
            ObstacleSpec::Capsule { a: [centre[0] - d[0], centre[1] - d[1]], b: [centre[0] + d[0], centre[1] + d[1]], radius: 0.0005 }
        };
        let model = ContactModel::new(&robot, compile_obstacles(&[spec]).unwrap(), params.clone()).unwrap();
        robot.evaluate(&mut data, &alpha0, &zeros).unwrap();
        model.contacts_into(&data, &zeros, f64::INFINITY, &mut set).unwrap();
        if set.points.iter().any(|c| c.gap < 1e-3) {
            continue; // starts in contact: draw again
        }
        let mut plant = Plant::new(&robot, PlantOptions::default()).unwrap();
        plant.set_contacts(Some(model.clone())).unwrap();
        plant.set_rest(&alpha0).unwrap();
        let limits = TensionLimits { f_min: 2.0, f_max: Some(200.0) };
        let mut ctrl = JointCtc::new(&robot, Gains::from_omega(60.0, n), limits, options.clone()).unwrap();
        let (mut q, mut qd, mut qdd) = (vec![0.0; n], vec![0.0; n], vec![0.0; n]);
        let mut run_worst: f64 = 0.0;
        'run: for step in 0..steps {
            plant.evaluate().unwrap();
            fastest = fastest.max(model.max_point_speed(plant.data(), plant.alpha_dot()));
            trajectory.eval_into(step as f64 * period, &mut q, &mut qd, &mut qdd);
            let (alpha, alpha_dot) = (plant.alpha().to_vec(), plant.alpha_dot().to_vec());
            let m = Measurement { alpha: &alpha, alpha_dot: &alpha_dot, f_ext: None };
            let r = Reference { q: &q, q_dot: &qd, q_ddot: &qdd, force: None };
            let tensions = ctrl.step(&m, &r, period).unwrap().to_vec();
            plant.set_commands(&tensions).unwrap();
            // the plant's own substeps, observed one by one
            let count = plant.contact_substeps(period).unwrap();
            needed = needed.max(count);
            for _ in 0..count {
                plant.step(period / count as f64, &mut support::no_force).unwrap();
                if plant.alpha().iter().any(|a| a.abs() > 2.5) {
                    break 'run; // folded past the bars' range: the geometry ends there
                }
                // the contacts at the start of that substep (the plant's own evaluation)
                let (share, depth) = deepest(&model, plant.contacts());
                run_worst = run_worst.max(share);
                worst_m = worst_m.max(depth);
            }
        }
        touched += usize::from(run_worst > 0.0);
        worst = worst.max(run_worst);
        runs += 1;
    }
    let thinnest = params.bar_radius.min(params.ee_radius) + 0.0005;
    assert!(touched > 300, "only {touched} runs touched their obstacle");
    assert!(fastest * period > 2.0 * thinnest, "no motion fast enough to cross the thinnest obstacle in one step ({fastest} m/s)");
    assert!(needed > 4, "the step control never split a step ({needed})");
    assert!(worst < bound, "penetration reached {worst:.3} of the radii (bound {bound}; fastest point {fastest:.2} m/s)");
    eprintln!(
        "closed-loop fuzz: 1000 fast motions (fastest point {fastest:.2} m/s, {:.1} thinnest radii per 2 ms step), {touched} touching, \
         deepest penetration {worst_m:.3e} m = {worst:.3} of the body-plus-obstacle radius (bound {bound}), up to {needed} substeps per step",
        fastest * period / thinnest
    );
}

/// The energy balance of a closed-loop strike on the box: the 3-X robot (no joint friction, the
/// plant without motor friction) under a joint CTC swings joint 2's top bar into the box in
/// 0.15 s (a quintic move 5 mm past the face) and presses there. Over each control period the
/// tensions t are held, so their work is a potential, t . l(alpha) (Z = -(dl/dalpha)^T); the
/// total E = T + V + U_c + t . l (U_c the contacts' springs) changes by the contacts'
/// non-conservative work only. Each period's change is never positive beyond the
/// integrator's error, and summed over the run it is the integral of the logged dissipated
/// power (trapezoids over the 0.1 ms control instants) within 5 %.
#[test]
fn a_closed_loop_strike_on_a_box_loses_exactly_the_energy_its_contacts_dissipate() {
    // frictionless: the regularised friction's power swings within microseconds as the
    // sliding reverses, which samples 1 ms apart do not integrate (its energy is the plant's
    // own test)
    let params = ContactParams { stiffness: 1e5, damping: 100.0, friction: 0.0, pulleys: false, ..Default::default() };
    let (robot, alpha, model, body) = scene(params);
    let n = robot.n_joints();
    let mut data = robot.create_data();
    robot.evaluate(&mut data, &alpha, &[0.0; 3]).unwrap();
    let mut set = model.create_set();
    model.contacts_into(&data, &[0.0; 3], 1e-3, &mut set).unwrap();
    let k = set.points.iter().position(|c| c.body == body).expect("the tip touches the box");
    let a = set.normal_jacobian(k).to_vec();
    let aa: f64 = a.iter().map(|v| v * v).sum();
    // start 2 cm away from the box (along the gap's gradient), end 5 mm into it
    let start: Vec<f64> = (0..n).map(|i| alpha[i] + 0.02 * a[i] / aa).collect();
    let target: Vec<f64> = (0..n).map(|i| alpha[i] - 5e-3 * a[i] / aa).collect();
    let mut trajectory = Trajectory::new(&start).unwrap();
    trajectory.move_to(&target, 0.15, Profile::Quintic).unwrap();
    trajectory.pause(1.0).unwrap();
    let mut gains = Gains::from_omega(20.0, n);
    gains.ki = vec![0.0; n];
    let options = JointCtcOptions { friction_compensation: false, coriolis: true, t_min: 0.0 };
    let mut ctrl = JointCtc::new(&robot, gains, TensionLimits { f_min: 2.0, f_max: None }, options).unwrap();
    // 0.1 ms control periods: the power jumps when a contact starts (-c v_n^2 at g = 0), which
    // trapezoids integrate to first order only (at 1 ms they are 18 % off, at 0.2 ms 5 %)
    let (period, duration) = (1e-4, 0.4);
    let sim = SimOptions { duration, control_period: period, substeps: 1, contacts: Some(model.clone()), ..Default::default() };
    let log = simulate(&robot, &mut ctrl, &trajectory, None, &start, &sim).unwrap();
    assert!(log.stopped.is_none(), "{:?}", log.stopped);
    let nc = robot.n_cables();
    let energy = |row: usize, tensions: &[f64]| -> f64 {
        let (q, v) = (&log.alpha[row * n..(row + 1) * n], &log.alpha_dot[row * n..(row + 1) * n]);
        let mut d = robot.create_data();
        robot.evaluate(&mut d, q, &vec![0.0; n]).unwrap();
        let mut s = model.create_set();
        model.contacts_into(&d, &vec![0.0; n], 0.0, &mut s).unwrap();
        let cables: f64 = robot.cable_lengths(q).unwrap().iter().zip(tensions).map(|(l, t)| l * t).sum();
        robot.kinetic_energy(q, v).unwrap() + robot.potential_energy(q).unwrap() + model.potential(&s) + cables
    };
    let (mut lost, mut dissipated, mut rise, mut scale) = (0.0, 0.0, f64::NEG_INFINITY, 0.0_f64);
    for row in 0..log.rows() - 1 {
        let t = &log.cable_tensions[row * nc..(row + 1) * nc];
        let change = energy(row + 1, t) - energy(row, t);
        lost += change;
        rise = rise.max(change);
        dissipated += 0.5 * period * (log.contact_power[row] + log.contact_power[row + 1]);
        let v = &log.alpha_dot[row * n..(row + 1) * n];
        scale = scale.max(robot.kinetic_energy(&log.alpha[row * n..(row + 1) * n], v).unwrap());
    }
    let touching = (0..log.rows()).filter(|r| log.contact_rows.contains(r)).count();
    assert!(touching > 1000, "the bar touched the box on {touching} control periods only");
    assert!(dissipated < -1e-4 * scale, "the strike dissipated {dissipated:e} J only (kinetic energy up to {scale:e} J)");
    assert!(rise < 1e-6 * scale, "the energy rose by {rise:e} J over a period (kinetic energy up to {scale:e} J)");
    assert!((lost - dissipated).abs() < 0.05 * dissipated.abs(), "energy lost {lost:e} J, dissipated {dissipated:e} J");
    eprintln!(
        "closed-loop strike: kinetic energy up to {scale:.3e} J, energy lost {lost:.4e} J, contacts dissipated {dissipated:.4e} J \
         (trapezoids), largest rise over a period {rise:.1e} J, {touching} periods touching"
    );
}

/// The link admittance pushing the box with 5 N (the scene above), measured by the box's
/// sensor, at its supported equilibrium: the linearisation of `analysis::supported`.
fn pushing(stiffness: f64, model: SupportModel) -> (SupportedLinearization, Robot, ContactModel, LinkAdmittance, Vec<f64>) {
    let params = ContactParams { stiffness, damping: 20.0, pulleys: false, ..Default::default() };
    let (robot, alpha, contacts, body) = scene(params);
    let n = robot.n_joints();
    let point = LinkPoint { body: contacts.bodies()[body], s: 1.0 };
    let options = JointCtcOptions { friction_compensation: false, coriolis: true, t_min: 0.0 };
    let limits = TensionLimits { f_min: 2.0, f_max: Some(200.0) };
    let mut ctrl = LinkAdmittance::new(&robot, point, [-1.0, 0.0], 5.0, 400.0, 0.0, Gains::from_omega(30.0, n), limits, options).unwrap();
    let zeros = vec![0.0; n];
    let force = [5.0];
    let r = Reference { q: &alpha, q_dot: &zeros, q_ddot: &zeros, force: Some(&force) };
    let state0 = vec![0.0; ctrl.n_state()];
    let opts = SupportedOptions { model, force_sensor: ForceSensor::Obstacle(0), ..Default::default() };
    let lin = linearize_supported(&robot, &mut ctrl, &contacts, &alpha, &state0, &r, &opts).unwrap();
    (lin, robot, contacts, ctrl, alpha)
}

fn eigenvalues(a: &nalgebra::DMatrix<f64>) -> Vec<nalgebra::Complex<f64>> {
    a.complex_eigenvalues().iter().copied().collect()
}

/// The largest distance from a pole of `of` to the nearest of `among`, relative to the pole.
fn pole_gap(of: &[nalgebra::Complex<f64>], among: &[nalgebra::Complex<f64>]) -> f64 {
    of.iter().map(|p| among.iter().map(|q| (p - q).norm()).fold(f64::INFINITY, f64::min) / (1.0 + p.norm())).fold(0.0, f64::max)
}

/// The supported equilibrium of the link admittance pushing the box: the constrained model
/// (the box contact as a holonomic constraint, reduced coordinates, the force a multiplier)
/// holds the set 5 N exactly and is the compliant model's limit: as k grows from 1e4 to 1e7 N/m
/// every constrained pole has a compliant pole nearer and nearer (about as 1 / k), the compliant
/// model's two more poles (the contact's spring) growing as sqrt(k).
#[test]
fn the_supported_linearisation_with_constraints_is_the_stiff_limit_of_the_compliant_one() {
    let (rigid, robot, ..) = pushing(2e4, SupportModel::Constrained);
    let n = robot.n_joints();
    assert_eq!(rigid.contacts.len(), 1, "one contact at the tip (the pivot counted once)");
    assert!(
        (rigid.contacts[0].normal_force - 5.0).abs() < 1e-8,
        "the admittance rests at the set force: {}",
        rigid.contacts[0].normal_force
    );
    assert!(rigid.residual < 1e-9);
    assert_eq!(rigid.a.nrows(), 2 * (n - 1) + 2 + n);
    let constrained = eigenvalues(&rigid.a);
    let mut gaps = Vec::new();
    let mut fastest = Vec::new();
    for k in [1e4, 1e5, 1e6, 1e7] {
        let (soft, ..) = pushing(k, SupportModel::Compliant);
        assert_eq!(soft.a.nrows(), 2 * n + 2 + n);
        assert!((soft.contacts.iter().map(|c| c.normal_force).sum::<f64>() - 5.0).abs() < 1e-6);
        let compliant = eigenvalues(&soft.a);
        gaps.push(pole_gap(&constrained, &compliant));
        fastest.push(compliant.iter().map(|p| p.norm()).fold(0.0, f64::max));
    }
    eprintln!("supported linearisation: constrained poles {constrained:.4?}");
    eprintln!("  relative gap to the compliant poles at k = 1e4..1e7 N/m: {gaps:.3?}; fastest compliant pole {fastest:.3?} rad/s");
    for w in gaps.windows(2) {
        assert!(w[1] < 0.5 * w[0], "the gap does not shrink with k: {gaps:?}");
    }
    assert!(gaps[3] < 1e-3, "at k = 1e7 N/m the constrained poles are {:.3e} from the compliant ones", gaps[3]);
    assert!(fastest[3] > 20.0 * fastest[0].min(fastest[1]), "the contact's spring poles do not grow: {fastest:?}");
}

/// The compliant model's poles against the simulated plant: the closed loop stepped by the
/// plant (`sim::Plant`, RK4 with its contact step control) with the controller's own output held
/// over each step dt and its state integrated by Euler, over 0.2 ms, differenced about the
/// equilibrium; log(mu) / 0.2 ms of its eigenvalues converge to the poles of A (k = 2e4 N/m) as
/// dt shrinks, at first order (the hold and Euler's step).
#[test]
fn the_supported_poles_match_a_differenced_simulation_of_the_plant() {
    let (lin, robot, contacts, mut ctrl, alpha_d) = pushing(2e4, SupportModel::Compliant);
    let n = robot.n_joints();
    let ns = ctrl.n_state();
    let zeros = vec![0.0; n];
    let force = [5.0];
    let r = Reference { q: &alpha_d, q_dot: &zeros, q_ddot: &zeros, force: Some(&force) };
    let poles = eigenvalues(&lin.a);
    let x0: Vec<f64> = lin.alpha.iter().copied().chain(zeros.iter().copied()).chain(lin.state.iter().copied()).collect();
    let mut set = contacts.create_set();
    let mut gaps = Vec::new();
    for steps in [20, 80] {
        let horizon = 2e-4;
        let dt = horizon / steps as f64;
        let mut flow = |x: &[f64]| -> Vec<f64> {
            let mut plant = Plant::new(&robot, PlantOptions::default()).unwrap();
            plant.set_contacts(Some(contacts.clone())).unwrap();
            plant.set_joint_state(&x[..n], &x[n..2 * n]).unwrap();
            let mut z = x[2 * n..].to_vec();
            let mut dz = vec![0.0; ns];
            for _ in 0..steps {
                plant.evaluate().unwrap();
                contacts.contacts_into(plant.data(), plant.alpha_dot(), 0.0, &mut set).unwrap();
                let sensed = set.force_of_obstacle(0);
                ctrl.set_state(&z).unwrap();
                let m = Measurement { alpha: plant.alpha(), alpha_dot: plant.alpha_dot(), f_ext: Some(&sensed) };
                let t = ctrl.output(&m, &r).unwrap().to_vec();
                ctrl.state_derivative(&m, &r, &mut dz).unwrap();
                plant.set_commands(&t).unwrap();
                plant.step(dt, &mut support::no_force).unwrap();
                for (zi, d) in z.iter_mut().zip(&dz) {
                    *zi += dt * d;
                }
            }
            [plant.alpha(), plant.alpha_dot(), &z].concat()
        };
        let moved = flow(&x0).iter().zip(&x0).fold(0.0_f64, |m, (a, b)| m.max((a - b).abs()));
        assert!(moved < 1e-9, "the equilibrium moves in the simulation by {moved:.3e}");
        let h = 1e-7;
        let phi = nalgebra::DMatrix::from_fn(x0.len(), x0.len(), |i, j| {
            let (mut up, mut down) = (x0.clone(), x0.clone());
            up[j] += h;
            down[j] -= h;
            (flow(&up)[i] - flow(&down)[i]) / (2.0 * h)
        });
        let simulated: Vec<nalgebra::Complex<f64>> = eigenvalues(&phi).iter().map(|mu| mu.ln() / horizon).collect();
        gaps.push(pole_gap(&poles, &simulated).max(pole_gap(&simulated, &poles)));
        if steps == 80 {
            eprintln!("supported poles {poles:.4?}\n  from the differenced simulation (dt {dt:.1e} s): {simulated:.4?}");
        }
    }
    eprintln!("  largest relative gap at dt = 1e-5 and 2.5e-6 s: {gaps:?}");
    assert!(gaps[1] < 0.4 * gaps[0], "no first-order convergence: {gaps:?}");
    assert!(gaps[1] < 2e-3, "gap {:.3e} at dt = 2.5e-6 s", gaps[1]);
}

/// The 3J3C prototype under PCTC on (x, y) (underactuated: one joint motion is not controlled)
/// with a tip of its middle link leaning on a disc beside it, on the side where the uncontrolled
/// motion takes the tip: the disc holds what PCTC leaves free.
fn leaning_at(
    model: SupportModel,
    stiffness: f64,
    alpha: &[f64],
    omega: f64,
) -> (SupportedLinearization, Robot, ContactModel, TaskController, Vec<f64>) {
    let robot = presets::load("3j3c-prototype").unwrap();
    let n = robot.n_joints();
    let alpha = alpha.to_vec();
    let mut data = robot.create_data();
    robot.evaluate(&mut data, &alpha, &[0.0; 3]).unwrap();
    let target = vec![data.ee[0], data.ee[1]];
    let mut ctrl = TaskController::new(
        &robot,
        TaskLaw::Pctc,
        Outputs::parse("xy").unwrap(),
        Gains::from_omega(omega, 2),
        TensionLimits { f_min: 5.0, f_max: None },
    )
    .unwrap();
    // the free acceleration at rest on the target: along the motion PCTC does not control
    let zeros2 = [0.0; 2];
    let r = Reference { q: &target, q_dot: &zeros2, q_ddot: &zeros2, force: None };
    let m = Measurement { alpha: &alpha, alpha_dot: &[0.0; 3], f_ext: None };
    let t = ctrl.output(&m, &r).unwrap().to_vec();
    let acc = robot.forward_dynamics(&alpha, &[0.0; 3], &t, None).unwrap();
    let params = ContactParams { stiffness, damping: 5.0, pulleys: false, ..Default::default() };
    let bare = ContactModel::new(&robot, vec![], params.clone()).unwrap();
    let bar = bare.bodies()[bare.bodies().iter().position(|b| b.kind == BodyKind::TopBar(1)).unwrap()];
    let (c_tip, d_tip) = bar.ends(&data);
    let axis = [(d_tip[0] - c_tip[0]) / robot.short_length(), (d_tip[1] - c_tip[1]) / robot.short_length()];
    // the tips' acceleration along the bar (a rigid bar's tips share it)
    let along: f64 = (0..n)
        .map(|j| {
            let (c, _) = bar.columns(&data, (c_tip, d_tip), 1.0, j);
            (c[0] * axis[0] + c[1] * axis[1]) * acc[j]
        })
        .sum();
    let (tip, out) = if along > 0.0 { (d_tip, axis) } else { (c_tip, [-axis[0], -axis[1]]) };
    let radius = 0.005;
    let centre = [tip[0] + (radius + params.bar_radius) * out[0], tip[1] + (radius + params.bar_radius) * out[1]];
    let contacts =
        ContactModel::new(&robot, compile_obstacles(&[ObstacleSpec::Circle { center: centre, radius }]).unwrap(), params).unwrap();
    let opts = SupportedOptions { model, ..Default::default() };
    let lin = linearize_supported(&robot, &mut ctrl, &contacts, &alpha, &[0.0; 2], &r, &opts).unwrap();
    (lin, robot, contacts, ctrl, target)
}

/// Stability of supported poses of two presets. The 3-X robot pushing the box with its middle
/// link (the link admittance over the joint CTC, 5 N) is stable in both contact models, whose
/// poles agree (k = 1e6 N/m). The 3J3C prototype leaning a tip of its middle link on a disc
/// under PCTC (poles of the PID at -20 rad/s) is not: the disc carries a force > 0 and the pose
/// keeps the PCTC target, but one real pole is > 0 in both models; the closed loop on the plant
/// (k = 2e4 N/m), started 1e-6 rad from that equilibrium, leaves it at that pole's rate.
#[test]
fn supported_poses_of_two_presets_under_pctc_and_the_joint_ctc() {
    let largest_real = |a: &nalgebra::DMatrix<f64>| eigenvalues(a).iter().map(|p| p.re).fold(f64::NEG_INFINITY, f64::max);
    let (push_rigid, ..) = pushing(1e6, SupportModel::Constrained);
    let (push_soft, ..) = pushing(1e6, SupportModel::Compliant);
    let alpha = [0.15, 0.1, -0.05];
    let (lean_rigid, robot, ..) = leaning_at(SupportModel::Constrained, 1e6, &alpha, 20.0);
    let (lean_soft, _, contacts, mut ctrl, target) = leaning_at(SupportModel::Compliant, 2e4, &alpha, 20.0);
    let mut data = robot.create_data();
    robot.evaluate(&mut data, &lean_rigid.alpha, &[0.0; 3]).unwrap();
    assert!((data.ee[0] - target[0]).abs() < 1e-9 && (data.ee[1] - target[1]).abs() < 1e-9, "the PCTC target is not kept");
    assert_eq!(lean_rigid.contacts.len(), 1);
    let lean_force = lean_rigid.contacts[0].normal_force;
    assert!(lean_force > 1e-3, "the disc carries {lean_force} N");
    let (lean_stiff, ..) = leaning_at(SupportModel::Compliant, 1e6, &alpha, 20.0);
    let stiff_force: f64 = lean_stiff.contacts.iter().map(|c| c.normal_force).sum();
    assert!((stiff_force - lean_force).abs() < 1e-2 * lean_force, "compliant {stiff_force} N, constrained {lean_force} N");
    let lean_gap = pole_gap(&eigenvalues(&lean_rigid.a), &eigenvalues(&lean_stiff.a));
    assert!(lean_gap < 1e-2, "leaning: constrained poles {lean_gap:.3e} from the compliant ones");
    let (r_push_rigid, r_push_soft) = (largest_real(&push_rigid.a), largest_real(&push_soft.a));
    assert!(r_push_rigid < 0.0 && r_push_soft < 0.0, "pushing: largest real parts {r_push_rigid}, {r_push_soft}");
    let push_gap = pole_gap(&eigenvalues(&push_rigid.a), &eigenvalues(&push_soft.a));
    assert!(push_gap < 1e-2, "pushing: constrained poles {push_gap:.3e} from the compliant ones");
    let (r_lean_rigid, r_lean_soft) = (largest_real(&lean_rigid.a), largest_real(&lean_soft.a));
    assert!(r_lean_rigid > 0.1 && r_lean_soft > 0.1, "leaning: {r_lean_rigid}, {r_lean_soft}");
    // the closed loop on the plant from the compliant equilibrium, perturbed
    let zeros2 = [0.0; 2];
    let r = Reference { q: &target, q_dot: &zeros2, q_ddot: &zeros2, force: None };
    let mut plant = Plant::new(&robot, PlantOptions::default()).unwrap();
    plant.set_contacts(Some(contacts.clone())).unwrap();
    let start: Vec<f64> = lean_soft.alpha.iter().map(|a| a + 1e-6).collect();
    plant.set_joint_state(&start, &[0.0; 3]).unwrap();
    let mut z = lean_soft.state.clone();
    let mut dz = vec![0.0; 2];
    let dt = 1e-4;
    let mut deviation = Vec::new();
    for step in 0..30_000 {
        plant.evaluate().unwrap();
        ctrl.set_state(&z).unwrap();
        let m = Measurement { alpha: plant.alpha(), alpha_dot: plant.alpha_dot(), f_ext: None };
        let t = ctrl.output(&m, &r).unwrap().to_vec();
        ctrl.state_derivative(&m, &r, &mut dz).unwrap();
        plant.set_commands(&t).unwrap();
        plant.step(dt, &mut support::no_force).unwrap();
        for (zi, d) in z.iter_mut().zip(&dz) {
            *zi += dt * d;
        }
        if (step + 1) % 10_000 == 0 {
            deviation.push(plant.alpha().iter().zip(&lean_soft.alpha).fold(0.0_f64, |m, (a, b)| m.max((a - b).abs())));
        }
    }
    let rate = (deviation[2] / deviation[1]).ln(); // over the third second
    assert!(deviation[2] < 1e-2, "left the linear range: {deviation:?}");
    assert!((rate - r_lean_soft).abs() < 0.05 * r_lean_soft, "the simulation leaves at {rate:.4} /s, the pole is {r_lean_soft:.4} /s");
    eprintln!(
        "3-X pushing (link admittance): largest real part {r_push_rigid:.4} (constrained), {r_push_soft:.4} (compliant, k = 1e6), poles {push_gap:.1e} apart\n\
         3J3C leaning (PCTC, -20 rad/s): disc {lean_force:.4} N (compliant k = 1e6: {stiff_force:.4} N, poles {lean_gap:.1e} apart), largest real part {r_lean_rigid:.4} (constrained), {r_lean_soft:.4} (compliant, k = 2e4); \
         the plant leaves the equilibrium at {rate:.4} /s (deviation {} rad at 1, 2, 3 s)",
        deviation.iter().map(|d| format!("{d:.2e}")).collect::<Vec<_>>().join(", ")
    );
}
