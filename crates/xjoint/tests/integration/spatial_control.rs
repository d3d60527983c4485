//! The spatial controllers beside the task CTC/PCTC: the joint-space CTC with the base motor
//! on a fully actuated robot on a base, and the PHFMC and the admittance with a 3D force sensor
//! against a wall tilted out of the chain's plane, in the spatial closed loop (`sim/spatial.rs`),
//! with the contact's force balance and the linearisation at the held pose.

use nalgebra::Vector3;
use xjoint::analysis::{linearize_spatial, linearize_spatial_contact};
use xjoint::control::trajectory::{Profile, Trajectory};
use xjoint::control::{SpatialAdmittance, SpatialJointCtc, SpatialLaw, SpatialOutput, SpatialPhfmc, WallFrame};
use xjoint::model::spatial::SpatialEquilibriumOptions;
use xjoint::sim::{simulate_spatial, simulate_spatial_with, SpatialLog, SpatialSimOptions, SpatialWall};
use xjoint::{Gains, JointCtcOptions, SpatialRobot, TensionLimits};

/// The 3-X fully actuated robot of seed 003 (3 joints, 4 cables) on the base of `4j3c-spatial`
/// (a vertical axis, 5e-3 kg m^2, 5 N m): its bending fully actuated by the cables, psi by the
/// base motor. The default spatial plant has no motor friction: the law runs without friction
/// compensation.
fn fully_actuated_on_a_base() -> SpatialRobot {
    let text = xjoint::presets::text("3x-fully-actuated").unwrap().to_string()
        + "\n[spatial]\njoint_planes_deg = 0.0\n\n[spatial.base]\naxis = [0.0, 1.0, 0.0]\ninertia = 5e-3\nviscous = 0.01\ntorque_max = 5.0\n";
    SpatialRobot::from_toml_str(&text, "3x-fully-actuated on a base").unwrap()
}

const JOINT_LIMITS: TensionLimits = TensionLimits { f_min: 2.0, f_max: Some(150.0) };
const JOINT_OPTIONS: JointCtcOptions = JointCtcOptions { friction_compensation: false, coriolis: false, t_min: 0.0 };

fn max_abs(v: impl Iterator<Item = f64>) -> f64 {
    v.fold(0.0f64, |m, x| m.max(x.abs()))
}

/// Joint CTC with the base motor: psi turns 60 degrees while the three joints bend, and back;
/// every coordinate follows its reference, the tensions stay within [f_min, f_max], nothing
/// is clamped, and the base motor did the turning.
#[test]
fn joint_ctc_tracks_psi_and_the_bending() {
    let robot = fully_actuated_on_a_base();
    let rest = robot.relative_equilibrium(0.0, 0.0, None).unwrap().alpha;
    let mut q0 = vec![0.0];
    q0.extend(&rest);
    let mut goal = q0.clone();
    goal[0] = 60f64.to_radians();
    for (g, d) in goal[1..].iter_mut().zip([0.15, -0.1, 0.2]) {
        *g += d;
    }
    let mut traj = Trajectory::new(&q0).unwrap();
    traj.pause(0.2).unwrap().move_to(&goal, 1.5, Profile::Quintic).unwrap().pause(0.5).unwrap();
    traj.move_to(&q0, 1.5, Profile::Quintic).unwrap().pause(0.5).unwrap();
    let mut ctrl = SpatialJointCtc::new(&robot, Gains::from_omega(15.0, 4), JOINT_LIMITS, JOINT_OPTIONS).unwrap();
    let options = SpatialSimOptions { duration: traj.duration(), control_period: 1e-3, plant_step: 2e-4, spin: 0.0 };
    let log = simulate_spatial(&robot, &mut ctrl, &traj, &q0, &[0.0; 4], &options).unwrap();
    let errors: Vec<f64> = log.outputs.iter().zip(&log.reference).map(|(y, r)| max_abs(y.iter().zip(r).map(|(a, b)| a - b))).collect();
    let mean = errors.iter().sum::<f64>() / errors.len() as f64;
    let max = max_abs(errors.iter().copied());
    let (lo, hi) = log.tensions.iter().flatten().fold((f64::INFINITY, 0.0f64), |(lo, hi), f| (lo.min(*f), hi.max(*f)));
    let psi_max = log.q.iter().map(|q| q[0]).fold(f64::NEG_INFINITY, f64::max);
    let torque_max = max_abs(log.base_torque.iter().copied());
    eprintln!(
        "joint CTC: tracking error mean {mean:.3e} max {max:.3e} rad; tensions [{lo:.2}, {hi:.2}] N; psi max {psi_max:.4} rad; base torque max {torque_max:.3} N m"
    );
    assert!(max < 5e-3 && mean < 1e-3, "tracking error mean {mean:e}, max {max:e} rad");
    assert!(lo >= 2.0 - 1e-9 && hi <= 150.0 + 1e-9, "tensions in [{lo}, {hi}]");
    assert!(!log.saturated.iter().any(|s| *s), "an input was clamped");
    assert!((psi_max - goal[0]).abs() < 5e-3, "psi reached {psi_max} of {}", goal[0]);
    assert!(torque_max > 1e-3, "the base motor turned the base ({torque_max} N m)");
}

/// On the exact model, nothing clamped, the joint CTC's loop is q_dd = w: the poles of its
/// linearisation (central differences of the whole loop, the base, the cables' tension
/// distribution and the plant included) are the designed PID poles of every coordinate, and
/// the integral holds gravity at a bent pose with psi turned... at psi = 0 (the equilibrium's).
#[test]
fn joint_ctc_linearisation_has_the_designed_poles() {
    let robot = fully_actuated_on_a_base();
    let ctrl = SpatialJointCtc::new(&robot, Gains::from_omega(15.0, 4), JOINT_LIMITS, JOINT_OPTIONS).unwrap();
    let rest = robot.relative_equilibrium(0.0, 0.0, None).unwrap().alpha;
    let targets = [0.0, rest[0] + 0.15, rest[1] - 0.1, rest[2] + 0.2];
    let lin = linearize_spatial(&robot, &ctrl, &targets, 0.0, None).unwrap();
    for (a, b) in lin.q.iter().zip(&targets) {
        assert!((a - b).abs() < 1e-9, "held pose {:?} vs {targets:?}", lin.q);
    }
    let designed = ctrl.designed_state_matrix().complex_eigenvalues();
    let mut ours: Vec<(f64, f64)> = lin.poles.clone();
    let mut theirs: Vec<(f64, f64)> = designed.iter().map(|c| (c.re, c.im)).collect();
    let key = |p: &(f64, f64)| (p.0 * 1e6).round() as i64 * 1_000_000 + (p.1 * 1e3).round() as i64;
    ours.sort_by_key(key);
    theirs.sort_by_key(key);
    eprintln!("joint CTC poles: {ours:?}");
    for (a, b) in ours.iter().zip(&theirs) {
        let d = ((a.0 - b.0).powi(2) + (a.1 - b.1).powi(2)).sqrt();
        assert!(d < 1e-3 * (b.0.hypot(b.1)), "pole {a:?} vs designed {b:?}");
    }
    assert!(lin.max_real_part() < 0.0);
}

#[test]
fn joint_ctc_refuses_an_underactuated_robot_and_bad_gains() {
    let spatial = SpatialRobot::preset("4j3c-spatial").unwrap();
    let err = SpatialJointCtc::new(&spatial, Gains::from_omega(10.0, 5), JOINT_LIMITS, JOINT_OPTIONS).unwrap_err().to_string();
    assert!(err.contains("fully actuated") && err.contains("4 joints and 3 cables"), "{err}");
    let robot = fully_actuated_on_a_base();
    assert!(SpatialJointCtc::new(&robot, Gains::from_omega(10.0, 3), JOINT_LIMITS, JOINT_OPTIONS).is_err());
}

/// The tilted wall: through the point (-0.22, 0.34, 0.04), 4 cm out of the chain's plane (x-y at
/// psi = 0), its normal turned 25 degrees out of that plane about the vertical, 1e5 N/m and
/// 200 N s/m (the planar scenario's wall of seed 000 Fig. 11). The end effector pressing the
/// wall stays at about that point (the wall is stiff), which the base reaches at psi = 0.18.
fn tilted_wall() -> SpatialWall {
    let tilt = 25f64.to_radians();
    let frame = WallFrame::new([-0.22, 0.34, 0.04], [tilt.cos(), 0.0, tilt.sin()], [0.0, 1.0, 0.0]).unwrap();
    SpatialWall::new(frame, 1e5, 200.0).unwrap()
}

const FORCE_LIMITS: TensionLimits = TensionLimits { f_min: 10.0, f_max: Some(92.3) };

/// q of the 4J3C robot on its base held at `point` (the equilibrium of least tension).
fn held_at(robot: &SpatialRobot, point: &Vector3<f64>) -> Vec<f64> {
    let targets = [(SpatialOutput::X, point.x), (SpatialOutput::Y, point.y), (SpatialOutput::Z, point.z)];
    let options = SpatialEquilibriumOptions { f_min: 10.0, f_max: Some(92.3), omega: 0.0, start: None };
    robot.equilibrium(&targets, &options).unwrap().q
}

/// The normal force of the last `seconds` of a run (mean) and its spread (max - min).
fn steady_normal_force(log: &SpatialLog, wall: &SpatialWall, seconds: f64) -> (f64, f64) {
    let n = wall.frame.normal();
    let t_end = *log.t.last().unwrap();
    let f: Vec<f64> = log.t.iter().zip(&log.force).filter(|(t, _)| **t > t_end - seconds).map(|(_, f)| Vector3::from(*f).dot(&n)).collect();
    let mean = f.iter().sum::<f64>() / f.len() as f64;
    let spread = f.iter().fold(f64::NEG_INFINITY, |m, x| m.max(*x)) - f.iter().fold(f64::INFINITY, |m, x| m.min(*x));
    (mean, spread)
}

/// The force balance at the contact, at the last row of a run at rest: the force sensor reads
/// the wall's spring k e n (e the end effector's penetration, from its logged position; no
/// tangential part on the frictionless wall), and the inputs, the wall's force through J_v^T and
/// the model's gravity and springs balance: [tau_psi; Z f] + J_v^T F = d(q, 0).
fn check_contact_balance(robot: &SpatialRobot, log: &SpatialLog, wall: &SpatialWall) -> f64 {
    let last = log.t.len() - 1;
    let (q, f, force) = (&log.q[last], &log.tensions[last], Vector3::from(log.force[last]));
    let p = Vector3::from(log.ee[last]);
    let spring = wall.frame.normal() * wall.stiffness * wall.penetration(&p);
    let speed = Vector3::from(log.ee_velocity[last]).norm();
    assert!(speed < 1e-4, "at rest at the end ({speed:e} m/s)");
    assert!((force - spring).norm() < 1e-3 * spring.norm() + 200.0 * speed, "sensor {force:?} vs the wall's spring {spring:?}");
    let mut data = robot.create_data();
    let nd = robot.n_dof();
    robot.evaluate(&mut data, q, &vec![0.0; nd]).unwrap();
    let mut worst = 0.0f64;
    for i in 0..nd {
        let cables: f64 = if i == 0 { log.base_torque[last] } else { (0..f.len()).map(|j| data.z[(i, j)] * f[j]).sum() };
        let contact: f64 = (0..3).map(|r| data.jacobian[(r, i)] * force[r]).sum();
        let residual = cables + contact - data.bias[i];
        worst = worst.max(residual.abs());
    }
    assert!(worst < 2e-3, "the static balance at the contact is off by {worst:e} N m");
    worst
}

/// Admittance on the PCTC against the tilted wall: the desired point 3 cm behind the wall along
/// its normal, K_d = 100 N/m there, so the robot presses with K_d * 0.03 = 3 N (seed 000 §IV-A;
/// 2.997 N with the wall's compliance in series). The run starts 3 cm in front of the wall: the
/// steady normal force is within 5 % of the set force, the contact's force balance holds, the
/// tensions stay within bounds, and the loop's linearisation at the held pose is stable.
#[test]
fn admittance_presses_a_tilted_wall_with_the_set_force() {
    let robot = SpatialRobot::preset("4j3c-spatial").unwrap();
    let wall = tilted_wall();
    let n = wall.frame.normal();
    let start = wall.frame.point + 0.03 * n;
    let q0 = held_at(&robot, &start);
    let gains = Gains::from_omega(12.0, 3);
    let mut ctrl =
        SpatialAdmittance::new(&robot, wall.frame.clone(), &[], gains, vec![2.0; 3], vec![20.0; 3], vec![100.0; 3], FORCE_LIMITS).unwrap();
    let s0 = ctrl.reference_values(&q0, &[0.0; 5]).unwrap();
    assert!((s0[2] - 0.03).abs() < 1e-6 && s0[0].abs() < 1e-6 && s0[1].abs() < 1e-6, "start in the wall's frame {s0:?}");
    let delta = 0.03;
    let mut traj = Trajectory::new(&s0).unwrap();
    traj.move_to(&[0.0, 0.0, -delta], 1.0, Profile::Quintic).unwrap().pause(3.0).unwrap();
    let options = SpatialSimOptions { duration: traj.duration(), control_period: 1e-3, plant_step: 2e-4, spin: 0.0 };
    let log = simulate_spatial_with(&robot, &mut ctrl, &traj, &q0, &[0.0; 5], &options, Some(&wall), &[]).unwrap();
    let set = 100.0 * delta / (1.0 + 100.0 / wall.stiffness);
    let (force, spread) = steady_normal_force(&log, &wall, 0.5);
    let error = (force - set).abs() / set;
    let (lo, hi) = log.tensions.iter().flatten().fold((f64::INFINITY, 0.0f64), |(lo, hi), f| (lo.min(*f), hi.max(*f)));
    let balance = check_contact_balance(&robot, &log, &wall);
    let psi = log.q.last().unwrap()[0];
    eprintln!(
        "admittance: steady normal force {force:.4} N (set {set:.4} N, error {:.3} %, spread {spread:.2e} N); tensions [{lo:.2}, {hi:.2}] N; psi {psi:.4} rad; balance {balance:.1e} N m",
        100.0 * error
    );
    assert!(error < 0.05, "steady force {force} N vs {set} N");
    assert!(lo >= 10.0 - 1e-9 && hi <= 92.3 + 1e-9, "tensions in [{lo}, {hi}]");
    assert!(!log.saturated.iter().any(|s| *s));
    assert!(psi > 0.1, "the base turned to the wall's point out of the chain's plane ({psi} rad)");
    // the tangential position held on the wall
    let s_end = log.outputs.last().unwrap();
    assert!(s_end[0].abs() < 1e-4 && s_end[1].abs() < 1e-4, "on the wall at {s_end:?}");
    // the linearisation at the held pose, from the run's last state
    let last = log.t.len() - 1;
    let mut state = log.q[last].clone();
    state.extend(&log.q_dot[last]);
    state.extend(ctrl.law_state());
    let lin = linearize_spatial_contact(&robot, &ctrl, &wall, &[0.0, 0.0, -delta], &[], &state).unwrap();
    let mut data = robot.create_data();
    robot.evaluate(&mut data, &lin.q, &[0.0; 5]).unwrap();
    let held = wall.stiffness * wall.penetration(&data.ee_position);
    eprintln!("admittance: linearisation max real part {:.4} 1/s, force at the equilibrium {held:.4} N", lin.max_real_part());
    assert!((held - force).abs() < 1e-3 * set, "the equilibrium's force {held} vs the run's {force}");
    assert!(lin.max_real_part() < 0.0, "poles {:?}", lin.poles);
}

/// PHFMC against the tilted wall: s_1, s_2 held by the PID, 3 N along the normal by the PI on
/// the 3D sensor's normal force (K_pf = 0.1, K_if = 10, seed 000 Fig. 11's). From 2 mm in front
/// of the wall, the steady normal force is within 5 % of 3 N (the integral makes it exact), the
/// contact's force balance holds and the loop's linearisation there is stable.
#[test]
fn phfmc_holds_the_normal_force_on_a_tilted_wall() {
    let robot = SpatialRobot::preset("4j3c-spatial").unwrap();
    let wall = tilted_wall();
    let start = wall.frame.point + 0.002 * wall.frame.normal();
    let q0 = held_at(&robot, &start);
    let mut ctrl = SpatialPhfmc::new(&robot, wall.frame.clone(), &[], Gains::from_omega(12.0, 2), 0.1, 10.0, false, FORCE_LIMITS).unwrap();
    let s0 = ctrl.reference_values(&q0, &[0.0; 5]).unwrap();
    let mut traj = Trajectory::new(&s0).unwrap();
    traj.pause(3.0).unwrap();
    let options = SpatialSimOptions { duration: traj.duration(), control_period: 1e-3, plant_step: 2e-4, spin: 0.0 };
    let desired = 3.0;
    let log = simulate_spatial_with(&robot, &mut ctrl, &traj, &q0, &[0.0; 5], &options, Some(&wall), &[desired]).unwrap();
    let (force, spread) = steady_normal_force(&log, &wall, 0.5);
    let error = (force - desired).abs() / desired;
    let (lo, hi) = log.tensions.iter().flatten().fold((f64::INFINITY, 0.0f64), |(lo, hi), f| (lo.min(*f), hi.max(*f)));
    let balance = check_contact_balance(&robot, &log, &wall);
    eprintln!(
        "PHFMC: steady normal force {force:.4} N (desired {desired} N, error {:.3} %, spread {spread:.2e} N); tensions [{lo:.2}, {hi:.2}] N; balance {balance:.1e} N m",
        100.0 * error
    );
    assert!(error < 0.05, "steady force {force} N vs {desired} N");
    assert!(lo >= 10.0 - 1e-9 && hi <= 92.3 + 1e-9, "tensions in [{lo}, {hi}]");
    let s_end = log.outputs.last().unwrap();
    assert!(s_end[0].abs() < 1e-4 && s_end[1].abs() < 1e-4, "on the wall at {s_end:?}");
    let last = log.t.len() - 1;
    let mut state = log.q[last].clone();
    state.extend(&log.q_dot[last]);
    state.extend(ctrl.law_state());
    let lin = linearize_spatial_contact(&robot, &ctrl, &wall, &s0, &[desired], &state).unwrap();
    let mut data = robot.create_data();
    robot.evaluate(&mut data, &lin.q, &[0.0; 5]).unwrap();
    let held = wall.stiffness * wall.penetration(&data.ee_position);
    eprintln!("PHFMC: linearisation max real part {:.4} 1/s, force at the equilibrium {held:.4} N", lin.max_real_part());
    assert!((held - desired).abs() < 1e-6, "the equilibrium's force {held} N");
    assert!(lin.max_real_part() < 0.0, "poles {:?}", lin.poles);
}

/// The wall frame and the wall refuse what is not a plane or a spring, naming the field; the
/// loop refuses a plant step that cannot resolve the contact.
#[test]
fn bad_walls_are_refused_with_the_reason() {
    let err = WallFrame::new([0.0; 3], [0.0; 3], [1.0, 0.0, 0.0]).unwrap_err().to_string();
    assert!(err.contains("wall.normal"), "{err}");
    let err = WallFrame::new([0.0; 3], [1.0, 0.0, 0.0], [2.0, 0.0, 0.0]).unwrap_err().to_string();
    assert!(err.contains("wall.tangent"), "{err}");
    let err = WallFrame::new([f64::NAN, 0.0, 0.0], [1.0, 0.0, 0.0], [0.0, 1.0, 0.0]).unwrap_err().to_string();
    assert!(err.contains("wall.point"), "{err}");
    let frame = WallFrame::new([0.0; 3], [1.0, 0.0, 0.0], [0.0, 1.0, 0.0]).unwrap();
    let err = SpatialWall::new(frame.clone(), -1.0, 0.0).unwrap_err().to_string();
    assert!(err.contains("wall.stiffness"), "{err}");
    let robot = SpatialRobot::preset("4j3c-spatial").unwrap();
    let wall = tilted_wall();
    let q0 = held_at(&robot, &(wall.frame.point + 0.01 * wall.frame.normal()));
    let mut ctrl = SpatialPhfmc::new(&robot, wall.frame.clone(), &[], Gains::from_omega(12.0, 2), 0.1, 10.0, false, FORCE_LIMITS).unwrap();
    let s0 = ctrl.reference_values(&q0, &[0.0; 5]).unwrap();
    let traj = Trajectory::new(&s0).unwrap();
    let stiff = SpatialWall::new(wall.frame.clone(), 1e9, 1e5).unwrap();
    let options = SpatialSimOptions { duration: 0.01, control_period: 1e-3, plant_step: 2e-4, spin: 0.0 };
    let err = simulate_spatial_with(&robot, &mut ctrl, &traj, &q0, &[0.0; 5], &options, Some(&stiff), &[3.0]).unwrap_err().to_string();
    assert!(err.contains("plant_step") && err.contains("stability limit"), "{err}");
    let err = simulate_spatial_with(&robot, &mut ctrl, &traj, &q0, &[0.0; 5], &options, Some(&wall), &[]).unwrap_err().to_string();
    assert!(err.contains("desired_force"), "{err}");
}
