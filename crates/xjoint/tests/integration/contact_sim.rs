//! Closed-loop runs with body contacts (`simulate` with a contact model): the contacts
//! logged per control instant, the force balance at a steady state against the supported
//! statics, the contacts' power never positive, and a middle link pushing an object with
//! a set force under the link admittance.

use xjoint::control::trajectory::Trajectory;
use xjoint::control::{LinkAdmittance, LinkPoint};
use xjoint::model::contact::statics::supported_pose;
use xjoint::model::contact::{compile_obstacles, BodyKind, ContactModel, ContactParams, ObstacleSpec, SupportOptions};
use xjoint::sim::{simulate, ForceSensor, SimLog, SimOptions};
use xjoint::{presets, Gains, JointCtc, JointCtcOptions, Robot, TensionLimits};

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
/// top of the joint CTC), the force sensor holding the box (`ForceSensor::Obstacle`: the bar's
/// tip D is also the end of joint 2's diagonal A-D and joint 3's B-C, three bodies touching
/// the box there). Over the last second the box's push along the normal stays within 2 % of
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
    let sim = SimOptions {
        duration,
        contacts: Some(model.clone()),
        force_sensor: ForceSensor::Obstacle(0),
        ..Default::default()
    };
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
    let mut ctrl = JointCtc::new(
        &robot,
        Gains::from_omega(11.0, 3),
        TensionLimits { f_min: 2.0, f_max: None },
        JointCtcOptions::default(),
    )
    .unwrap();
    let no_model = SimOptions { duration: 0.01, force_sensor: ForceSensor::Bodies(vec![0]), ..Default::default() };
    let e = simulate(&robot, &mut ctrl, &hold(&alpha, 0.01), None, &alpha, &no_model).unwrap_err().to_string();
    assert!(e.contains("force_sensor") && e.contains("contact model"), "{e}");
    let far = SimOptions { duration: 0.01, contacts: Some(model.clone()), force_sensor: ForceSensor::Bodies(vec![999]), ..Default::default() };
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

