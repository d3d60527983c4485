//! Contact along the body: gap gradients against finite differences, the
//! obstacle descriptions, energy with contacts and friction, a drop on a
//! half-plane, no tunnelling through thin obstacles in fuzzed fast motions,
//! and the statics on supports (complementarity, force balance, against the
//! compliant plant at rest).

use super::*;
use crate::model::contact::geometry::{dot, norm, scale, sub};
use crate::model::contact::statics::{supported_pose, supported_tensions, Push};
use crate::model::robot::Robot;
use crate::model::spec::RobotSpec;
use crate::sim::plant::{Plant, PlantOptions};

fn robot(name: &str) -> Robot {
    crate::model::presets::load(name).unwrap()
}

/// A copy of `robot` with other gravity, base angle and joint friction.
fn variant(robot: &Robot, gravity: [f64; 2], base_angle_deg: f64, f_v: f64) -> Robot {
    let mut spec = robot.spec().clone();
    spec.geometry.gravity = gravity;
    spec.geometry.base_angle = None;
    spec.geometry.base_angle_deg = Some(base_angle_deg);
    spec.friction.f_v = f_v;
    Robot::from_spec(spec).unwrap()
}

fn evaluated(robot: &Robot, alpha: &[f64]) -> crate::Data {
    let mut data = robot.create_data();
    robot.evaluate(&mut data, alpha, &vec![0.0; alpha.len()]).unwrap();
    data
}

/// Total energy: kinetic, gravity and springs, and the contacts' springs.
fn energy(robot: &Robot, model: &ContactModel, alpha: &[f64], alpha_dot: &[f64]) -> f64 {
    let data = evaluated(robot, alpha);
    let mut set = model.create_set();
    model.contacts_into(&data, alpha_dot, 0.0, &mut set).unwrap();
    robot.kinetic_energy(alpha, alpha_dot).unwrap() + robot.potential_energy(alpha).unwrap() + model.potential(&set)
}

/// The smallest gap of every body to every obstacle at alpha.
fn min_gap(robot: &Robot, model: &ContactModel, alpha: &[f64]) -> f64 {
    let data = evaluated(robot, alpha);
    let mut set = model.create_set();
    model.contacts_into(&data, &vec![0.0; alpha.len()], f64::INFINITY, &mut set).unwrap();
    set.points.iter().map(|c| c.gap).fold(f64::INFINITY, f64::min)
}

fn obstacles(specs: &[ObstacleSpec]) -> Vec<Obstacle> {
    compile_obstacles(specs).unwrap()
}

/// The normal Jacobian of every contact is the gradient of its gap (central
/// differences), and the surface point's Jacobian has the same normal part.
#[test]
fn contact_gap_gradients_match_finite_differences() {
    let robot = robot("3j3c-prototype");
    let n = robot.n_joints();
    let specs = vec![
        ObstacleSpec::HalfPlane { point: [0.06, 0.0], normal: [-1.0, 0.2] },
        ObstacleSpec::Circle { center: [-0.07, 0.09], radius: 0.012 },
        ObstacleSpec::Capsule { a: [-0.1, 0.2], b: [0.1, 0.16], radius: 0.003 },
        ObstacleSpec::Box { center: [0.09, 0.12], half_extents: [0.02, 0.04], angle_deg: 20.0 },
    ];
    let model = ContactModel::new(&robot, obstacles(&specs), ContactParams::default()).unwrap();
    let mut worst: f64 = 0.0;
    let mut checked = 0;
    for trial in 0..20 {
        let alpha: Vec<f64> = (0..n).map(|i| 0.5 * ((trial as f64) * 0.77 + (i as f64) * 1.9).sin()).collect();
        let data = evaluated(&robot, &alpha);
        let mut set = model.create_set();
        model.contacts_into(&data, &vec![0.0; n], f64::INFINITY, &mut set).unwrap();
        let gaps_at = |a: &[f64]| {
            let d = evaluated(&robot, a);
            let mut s = model.create_set();
            model.contacts_into(&d, &vec![0.0; n], f64::INFINITY, &mut s).unwrap();
            s.points.iter().map(|c| c.gap).collect::<Vec<f64>>()
        };
        let h = 1e-7;
        let mut fd = vec![vec![0.0; n]; set.points.len()];
        for j in 0..n {
            let (mut up, mut down) = (alpha.clone(), alpha.clone());
            up[j] += h;
            down[j] -= h;
            let (gu, gd) = (gaps_at(&up), gaps_at(&down));
            for c in 0..set.points.len() {
                fd[c][j] = (gu[c] - gd[c]) / (2.0 * h);
            }
        }
        for c in 0..set.points.len() {
            let a = set.normal_jacobian(c);
            let (jx, jy) = set.jacobian(c);
            let nrm = set.points[c].normal;
            // skip the ties between features (a bar parallel to a face): the gap is not differentiable there
            let jump = (0..n).map(|j| (fd[c][j] - a[j]).abs()).fold(0.0, f64::max);
            if jump > 1e-3 {
                continue;
            }
            checked += 1;
            for j in 0..n {
                assert!((a[j] - (nrm[0] * jx[j] + nrm[1] * jy[j])).abs() < 1e-14);
                worst = worst.max((fd[c][j] - a[j]).abs());
            }
        }
    }
    assert!(checked > 400, "only {checked} contacts checked");
    assert!(worst < 1e-7, "worst gap-gradient error {worst:.3e}");
    eprintln!("gap gradients: {checked} contacts, worst gap to central differences {worst:.2e} m/rad");
}

/// A pivot (a top bar's tip, also the end of two diagonal bars, and a pulley's centre) pressed
/// into an obstacle is one contact: its force at a penetration d is k d, and its joint torques are
/// those of k d on the pivot's material point (its Jacobian from the kinematics' twists).
#[test]
fn a_pressed_pivot_is_one_contact_of_force_k_times_depth() {
    let robot = robot("3j3c-prototype");
    let n = robot.n_joints();
    let alpha = [0.25, -0.15, 0.3];
    let data = evaluated(&robot, &alpha);
    let (depth, k) = (1e-3, 2e4);
    let half = 0.5 * robot.short_length();
    for pulleys in [false, true] {
        let params = ContactParams { stiffness: k, damping: 0.0, friction: 0.0, pulleys, ..Default::default() };
        let radius = if pulleys && robot.pulley_radius() > params.bar_radius { robot.pulley_radius() } else { params.bar_radius };
        // every tip of every top bar: C_k (left) and D_k (right), pressed outwards along its bar
        for frame in 1..=n {
            for side in [-1.0, 1.0] {
                let tip = MaterialPoint { frame, local: [side * half, 0.0] };
                let p = tip.position(&data);
                let (c, s) = (data.frame_angle(frame).cos(), data.frame_angle(frame).sin());
                let out = [side * c, side * s];
                let disc = 0.005;
                let centre = [p[0] + (disc + radius - depth) * out[0], p[1] + (disc + radius - depth) * out[1]];
                let shapes = [
                    ObstacleSpec::Circle { center: centre, radius: disc },
                    // a face across the bar's line, its free side towards the robot
                    ObstacleSpec::HalfPlane {
                        point: [p[0] + (radius - depth) * out[0], p[1] + (radius - depth) * out[1]],
                        normal: [-out[0], -out[1]],
                    },
                ];
                for shape in shapes {
                    let model = ContactModel::new(&robot, obstacles(std::slice::from_ref(&shape)), params.clone()).unwrap();
                    let mut set = model.create_set();
                    model.contacts_into(&data, &[0.0; 3], 0.0, &mut set).unwrap();
                    let touching: Vec<&ContactPoint> = set.points.iter().filter(|c| c.gap < -1e-6).collect();
                    // a half-plane across the bar may reach other tips too: only this pivot is asked about
                    let here: Vec<&ContactPoint> =
                        touching.iter().copied().filter(|c| norm(sub(sub(c.point, p), scale(-radius, c.normal))) < 1e-9).collect();
                    assert_eq!(
                        here.len(),
                        1,
                        "pulleys {pulleys}, frame {frame}, side {side}, {shape:?}: {} contacts at the pivot",
                        here.len()
                    );
                    let c = here[0];
                    assert!((c.normal_force - k * depth).abs() < 1e-9 * k * depth, "force {} vs k d = {}", c.normal_force, k * depth);
                    if matches!(shape, ObstacleSpec::Circle { .. }) {
                        assert_eq!(
                            touching.len(),
                            1,
                            "pulleys {pulleys}, frame {frame}, side {side}: the disc touches {} bodies",
                            touching.len()
                        );
                        // the torques of one force k d n on the pivot point
                        let mut torque = vec![0.0; n];
                        ContactModel::add_torques(&set, &mut torque);
                        for (j, t) in torque.iter().enumerate() {
                            let col = tip.column(&data, p, j);
                            let expected = k * depth * dot(col, c.normal);
                            assert!((t - expected).abs() < 1e-12, "torque {j}: {t} vs {expected}");
                        }
                    }
                }
            }
        }
    }
}

/// `[[obstacles]]` in a robot file: read, written back, validated with field-naming errors.
#[test]
fn obstacles_are_read_from_the_robot_file_and_checked() {
    let base = include_str!("../../../../../robots/3j3c-prototype.toml");
    let text = format!(
        "{base}\n[[obstacles]]\nshape = \"circle\"\ncenter = [-0.08, 0.09]\nradius = 0.01\n\n[[obstacles]]\nshape = \"box\"\ncenter = [0.1, 0.1]\nhalf_extents = [0.02, 0.05]\nangle_deg = 10.0\n\n[[obstacles]]\nshape = \"half-plane\"\npoint = [0.0, -0.01]\nnormal = [0.0, 2.0]\n"
    );
    let spec = RobotSpec::from_toml_str(&text, "test").unwrap();
    assert_eq!(spec.obstacles.len(), 3);
    let robot = Robot::from_spec(spec.clone()).unwrap();
    let model = ContactModel::from_robot(&robot, ContactParams::default()).unwrap();
    match model.obstacles()[2].core {
        Core::HalfPlane { normal, .. } => assert!((norm(normal) - 1.0).abs() < 1e-15),
        _ => panic!("expected a half-plane"),
    }
    let again = RobotSpec::from_toml_str(&spec.to_toml_string(), "test").unwrap();
    assert_eq!(again, spec);
    let bad = text.replace("radius = 0.01", "radius = -0.01");
    let err = Robot::from_spec(RobotSpec::from_toml_str(&bad, "test").unwrap()).unwrap_err();
    assert_eq!(err.field(), "obstacles[0].radius", "{err}");
    let unknown = text.replace("radius = 0.01", "radius = 0.01\nheight = 3.0");
    assert!(RobotSpec::from_toml_str(&unknown, "test").is_err());
    let params = ContactParams { stiffness: -1.0, ..Default::default() };
    assert_eq!(ContactModel::from_robot(&robot, params).unwrap_err().field(), "contact.stiffness");
}

/// Passive motion (no tension) into obstacles with damping and friction: the total
/// energy (kinetic, gravity, springs and the contacts' springs) never increases
/// from one plant step to the next, and the contacts take a good part of it.
#[test]
fn energy_never_increases_with_contacts_and_friction() {
    let robot = variant(&robot("3j3c-prototype"), [0.0, -9.81], 0.0, 0.0);
    let top = evaluated(&robot, &[0.0; 3]).ee[1];
    let specs = vec![
        ObstacleSpec::HalfPlane { point: [-0.05, 0.0], normal: [1.0, 0.0] },
        ObstacleSpec::Circle { center: [0.07, 0.12], radius: 0.01 },
        ObstacleSpec::Segment { a: [-0.2, top + 0.02], b: [0.2, top + 0.02] },
    ];
    let params = ContactParams { stiffness: 5e4, damping: 5.0, friction: 0.5, ..Default::default() };
    let model = ContactModel::new(&robot, obstacles(&specs), params).unwrap();
    assert!(min_gap(&robot, &model, &[0.0; 3]) > 0.0);
    let mut plant = Plant::new(&robot, PlantOptions::default()).unwrap();
    plant.set_contacts(Some(model.clone())).unwrap();
    plant.set_rest(&[0.0; 3]).unwrap();
    plant.set_joint_state(&[0.0; 3], &[6.0, -8.0, 12.0]).unwrap();
    plant.set_commands(&[0.0; 3]).unwrap();
    let e0 = energy(&robot, &model, plant.alpha(), plant.alpha_dot());
    let (mut previous, mut worst_rise, mut touching_steps) = (e0, f64::NEG_INFINITY, 0);
    let h = 1e-4;
    for _ in 0..5000 {
        plant.step(h, &mut |_: &crate::Data, _: &[f64]| [0.0; 3]).unwrap();
        touching_steps += usize::from(!plant.contacts().is_empty());
        let e = energy(&robot, &model, plant.alpha(), plant.alpha_dot());
        worst_rise = worst_rise.max(e - previous);
        previous = e;
    }
    assert!(touching_steps > 100, "only {touching_steps} steps in contact");
    assert!(worst_rise < 1e-9 * e0.abs().max(1.0), "energy rose by {worst_rise:.3e} J in one step");
    assert!(previous < e0 - 0.1 * (e0 - robot.potential_energy(&robot.rest_pose(None).unwrap().alpha).unwrap()));
    eprintln!(
        "energy with contacts: {e0:.6} J -> {previous:.6} J after 0.5 s, largest one-step rise {worst_rise:.2e} J, {touching_steps} steps in contact"
    );
}

/// A horizontal robot (base turned by -90 deg) released above a floor sags onto it and
/// comes to rest: the contact forces then balance gravity and the springs
/// (grad U = sum J_c^T f), and the rest pose is the rigid statics' supported pose up
/// to the contacts' compliance.
#[test]
fn a_robot_dropped_on_a_half_plane_rests_with_the_contact_forces_balancing_gravity() {
    let robot = variant(&robot("3j3c-prototype"), [0.0, -9.81], -90.0, 0.1);
    let n = robot.n_joints();
    let free = robot.rest_pose(None).unwrap();
    let data = evaluated(&robot, &free.alpha);
    // the floor 1 cm above the lowest point the free rest pose reaches with its end effector
    let floor = data.ee[1] + 0.01;
    let specs = vec![ObstacleSpec::HalfPlane { point: [0.0, floor], normal: [0.0, 1.0] }];
    // frictionless: regularised friction holds nothing at rest (tanh(0) = 0), it only
    // slows the final creep to the frictionless pose (v_t ~ v_eps f_t / (mu f_n))
    let params = ContactParams { stiffness: 1e5, damping: 30.0, friction: 0.0, ..Default::default() };
    let model = ContactModel::new(&robot, obstacles(&specs), params).unwrap();
    let mut plant = Plant::new(&robot, PlantOptions::default()).unwrap();
    plant.set_contacts(Some(model.clone())).unwrap();
    plant.set_rest(&vec![0.0; n]).unwrap();
    plant.set_commands(&vec![0.0; robot.n_cables()]).unwrap();
    let mut first_touch = None;
    let mut steps = 0;
    // up to 30 s: the last motion is a slow, overdamped sliding along the frictionless floor
    while steps < 300_000 {
        plant.step(1e-4, &mut |_: &crate::Data, _: &[f64]| [0.0; 3]).unwrap();
        if first_touch.is_none() && !plant.contacts().is_empty() {
            first_touch = Some(steps);
        }
        steps += 1;
        if steps % 1000 == 0 && plant.alpha_dot().iter().all(|v| v.abs() < 1e-6) {
            break;
        }
    }
    assert!(first_touch.is_some(), "never touched the floor");
    let (alpha, rate) = (plant.alpha().to_vec(), plant.alpha_dot().iter().fold(0.0_f64, |s, v| s.max(v.abs())));
    assert!(rate < 1e-6, "still moving at {rate:.3e} rad/s after {:.1} s", steps as f64 * 1e-4);
    // force balance at rest: the gradient of the potential against the contact torques
    let mut data = evaluated(&robot, &alpha);
    let mut set = model.create_set();
    model.contacts_into(&data, plant.alpha_dot(), 0.0, &mut set).unwrap();
    let mut torque = vec![0.0; n];
    ContactModel::add_torques(&set, &mut torque);
    let grad = data.potential_gradient.clone();
    let residual = (0..n).map(|i| (grad[i] - torque[i]).abs()).fold(0.0, f64::max);
    let scale = grad.amax();
    assert!(!set.is_empty());
    assert!(residual < 1e-4 * scale, "force balance residual {residual:.3e} N m of {scale:.3e}");
    // the rigid supported rest pose: the same pose up to the penetration f/k
    let rigid = supported_pose(&robot, &model, &vec![0.0; robot.n_cables()], Some(&alpha), &SupportOptions::default()).unwrap();
    let largest = rigid.supports.iter().map(|s| s.force).fold(0.0, f64::max);
    let compliance = largest / model.params().stiffness;
    let gap = alpha.iter().zip(&rigid.alpha).map(|(a, b)| (a - b).abs()).fold(0.0, f64::max);
    assert!(gap < 20.0 * compliance / robot.diagonal_length(), "plant and statics differ by {gap:.3e} rad");
    let normal_sum: f64 = set.points.iter().map(|c| c.normal_force).sum();
    let rigid_sum: f64 = rigid.supports.iter().map(|s| s.force).sum();
    assert!((normal_sum - rigid_sum).abs() < 0.02 * rigid_sum, "normal forces {normal_sum} vs {rigid_sum} N");
    let _ = &mut data;
    eprintln!(
        "drop on a half-plane: first touch at {:.4} s, at rest after {:.1} s the force balance residual {residual:.2e} N m (gravity torque {scale:.3e}), contacts {} carrying {normal_sum:.4} N (statics {rigid_sum:.4} N), pose {gap:.2e} rad from the rigid statics (compliance {compliance:.2e} m)",
        first_touch.unwrap() as f64 * 1e-4,
        steps as f64 * 1e-4,
        set.len()
    );
}

/// The deepest penetration at alpha as a share of the body's plus the obstacle's radius
/// (1: the cores meet, beyond which a body would pass through a thin obstacle), and in metres.
fn depth_share(robot: &Robot, model: &ContactModel, alpha: &[f64]) -> (f64, f64) {
    let data = evaluated(robot, alpha);
    let mut set = model.create_set();
    model.contacts_into(&data, &vec![0.0; alpha.len()], 0.0, &mut set).unwrap();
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

/// A deterministic sequence in [-1, 1).
struct Noise(u64);
impl Noise {
    fn next(&mut self) -> f64 {
        self.0 = self.0.wrapping_mul(6364136223846793005).wrapping_add(1442695040888963407);
        ((self.0 >> 11) as f64 / (1u64 << 53) as f64) * 2.0 - 1.0
    }
}

/// 1,000 fast passive motions (up to 20 rad/s per joint, no gravity) towards thin
/// obstacles (segments of radius 0.5 mm and discs of 1 mm) placed across the robot's
/// path: the step control never lets a body's core meet the obstacle's (which a
/// crossing would need), and the penetration stays under half of the body's plus the
/// obstacle's radius.
#[test]
fn no_tunnelling_through_thin_obstacles_in_1000_fast_motions() {
    let robot = variant(&robot("3j3c-prototype"), [0.0, 0.0], 0.0, 0.0);
    let n = robot.n_joints();
    // frictionless: at this stiffness the regularised friction's slope mu f_n / v_eps would
    // need ~1e5 substeps per step (its stiffness is tested by the energy test)
    let params = ContactParams {
        stiffness: 1e8,
        damping: 300.0,
        friction: 0.0,
        bar_radius: 0.002,
        ee_radius: 0.004,
        pulleys: true,
        ..Default::default()
    };
    let mut noise = Noise(7);
    let h = 2e-3; // one plant step per 2 ms: a body at 5 m/s travels 10 mm, four times the thinnest 2.5 mm
    let (mut worst, mut worst_m, mut needed, mut runs, mut touched, mut fastest) = (0.0_f64, 0.0_f64, 0, 0, 0, 0.0_f64);
    while runs < 1000 {
        let alpha0: Vec<f64> = (0..n).map(|_| 0.3 * noise.next()).collect();
        let rates: Vec<f64> = (0..n).map(|_| 20.0 * noise.next()).collect();
        let data = evaluated(&robot, &alpha0);
        // a thin obstacle 2 cm from a random top-bar centre, in a random direction
        let k = ((noise.next() + 1.0) * 0.5 * n as f64) as usize % n;
        let o = data.frame_origin(k + 1);
        let th = std::f64::consts::PI * noise.next();
        let centre = [o[0] + 0.02 * th.cos(), o[1] + 0.02 * th.sin()];
        let spec = if runs % 4 == 3 {
            ObstacleSpec::Circle { center: centre, radius: 0.001 }
        } else {
            let d = [-th.sin() * 0.05, th.cos() * 0.05];
            ObstacleSpec::Capsule { a: [centre[0] - d[0], centre[1] - d[1]], b: [centre[0] + d[0], centre[1] + d[1]], radius: 0.0005 }
        };
        let model = ContactModel::new(&robot, obstacles(&[spec]), params.clone()).unwrap();
        if min_gap(&robot, &model, &alpha0) < 1e-3 {
            continue; // starts in contact: draw again
        }
        let mut plant = Plant::new(&robot, PlantOptions::default()).unwrap();
        plant.set_contacts(Some(model.clone())).unwrap();
        plant.set_joint_state(&alpha0, &rates).unwrap();
        plant.set_commands(&vec![0.0; robot.n_cables()]).unwrap();
        plant.evaluate().unwrap();
        fastest = fastest.max(model.max_point_speed(plant.data(), &rates));
        let mut run_worst: f64 = 0.0;
        'run: for _ in 0..15 {
            // the plant's own substeps, observed one by one
            let m = plant.contact_substeps(h).unwrap();
            needed = needed.max(m);
            for _ in 0..m {
                plant.step(h / m as f64, &mut |_: &crate::Data, _: &[f64]| [0.0; 3]).unwrap();
                if plant.alpha().iter().any(|a| a.abs() > 2.5) {
                    break 'run; // folded past the bars' range: the geometry ends there
                }
                let (share, depth) = depth_share(&robot, &model, plant.alpha());
                run_worst = run_worst.max(share);
                worst_m = worst_m.max(depth);
            }
        }
        touched += usize::from(run_worst > 0.0);
        worst = worst.max(run_worst);
        runs += 1;
    }
    assert!(touched > 200, "only {touched} runs touched their obstacle");
    assert!(fastest * h > 0.0025, "no motion fast enough to cross the thinnest obstacle in one step");
    assert!(needed > 4, "the step control never split a step ({needed})");
    assert!(worst < 0.5, "penetration reached {worst:.3} of the radii");
    eprintln!(
        "fuzz: 1000 fast motions (fastest point {fastest:.2} m/s), {touched} touching, worst penetration {worst_m:.3e} m = {worst:.3} of the body-plus-obstacle radius (bound 0.5), up to {needed} substeps per 2 ms step"
    );
}

/// A circle pressed into the middle link's top bar at the free rest pose: the
/// supported rest pose meets the complementarity conditions and the force balance
/// to rounding, and the compliant plant settles at the same pose.
#[test]
fn supported_rest_pose_meets_complementarity_and_force_balance() {
    for (name, joint) in [("3j3c-prototype", 1usize), ("2j2c", 0), ("6j4c", 2)] {
        let robot = robot(name);
        let n = robot.n_joints();
        let zero = vec![0.0; robot.n_cables()];
        let free = robot.rest_pose(None).unwrap();
        let data = evaluated(&robot, &free.alpha);
        // a disc beyond the right tip D of the middle joint's top bar, along the bar, overlapping it by 3 mm
        let (c, s) = data.frame_trig[joint + 1];
        let p_d = {
            let o = data.frame_origin(joint + 1);
            let half = 0.5 * robot.short_length();
            [o[0] + c * half, o[1] + s * half]
        };
        let params = ContactParams { pulleys: false, ..Default::default() };
        let radius = 0.01;
        let reach = radius + params.bar_radius - 0.003;
        let centre = [p_d[0] + c * reach, p_d[1] + s * reach];
        let model = ContactModel::new(&robot, obstacles(&[ObstacleSpec::Circle { center: centre, radius }]), params).unwrap();
        let pose = supported_pose(&robot, &model, &zero, Some(&free.alpha), &SupportOptions::default()).unwrap();
        let carrying: Vec<&SupportForce> = pose.supports.iter().filter(|s| s.force > 0.0).collect();
        assert!(!carrying.is_empty(), "{name}: no support carries force");
        assert!(pose.residual < 1e-9, "{name}: force balance residual {:.3e} N m", pose.residual);
        assert!(pose.complementarity < 1e-9, "{name}: complementarity {:.3e}", pose.complementarity);
        assert!(pose.min_gap > -1e-12, "{name}: gap {:.3e}", pose.min_gap);
        assert!(pose.supports.iter().all(|s| s.force >= 0.0));
        // it is the energy minimum on the feasible side: feasible small perturbations raise Phi
        let phi = |a: &[f64]| robot.potential_energy(a).unwrap();
        let mut noise = Noise(3);
        for _ in 0..50 {
            let trial: Vec<f64> = pose.alpha.iter().map(|a| a + 1e-3 * noise.next()).collect();
            if min_gap(&robot, &model, &trial) >= 0.0 {
                assert!(phi(&trial) >= phi(&pose.alpha) - 1e-12, "{name}: a feasible neighbour has lower energy");
            }
        }
        // the compliant plant settles there, within the compliance
        let stiff = ContactParams { stiffness: 1e6, damping: 200.0, pulleys: false, ..Default::default() };
        let compliant = ContactModel::new(&robot, model.obstacles().to_vec(), stiff).unwrap();
        let mut plant = Plant::new(&robot, PlantOptions::default()).unwrap();
        plant.set_contacts(Some(compliant)).unwrap();
        plant.set_rest(&pose.alpha).unwrap();
        plant.set_commands(&zero).unwrap();
        for _ in 0..20000 {
            plant.step(1e-4, &mut |_: &crate::Data, _: &[f64]| [0.0; 3]).unwrap();
        }
        let force: f64 = carrying.iter().map(|s| s.force).sum();
        let gap = plant.alpha().iter().zip(&pose.alpha).map(|(a, b)| (a - b).abs()).fold(0.0, f64::max);
        let plant_force: f64 = plant.contacts().points.iter().map(|c| c.normal_force).sum();
        assert!(gap < 1e-3, "{name}: the plant rests {gap:.3e} rad away");
        assert!((plant_force - force).abs() < 0.01 * force, "{name}: plant force {plant_force} vs {force} N");
        eprintln!(
            "{name}: supported rest pose on a disc at joint {}: {} support(s), force {force:.4} N, residual {:.2e} N m, complementarity {:.2e}, {} SQP iterations; plant at rest {gap:.2e} rad away, force {plant_force:.4} N",
            joint + 1,
            carrying.len(),
            pose.residual,
            pose.complementarity,
            pose.iterations
        );
        let _ = n;
    }
}

/// The minimum tensions at a supported pose with a set push of the middle link: the
/// push is met exactly, the force balance to rounding, the tensions within bounds, and
/// without the push the supports never cost tension.
#[test]
fn minimum_tensions_with_a_supported_middle_link_hold_a_set_push() {
    // the fully actuated 3-X robot (4 cables on 3 joints): any push within the tension bounds
    let robot = robot("3x-fully-actuated");
    let alpha = vec![0.2, -0.1, 0.15];
    let data = evaluated(&robot, &alpha);
    // a box touching the right tip of joint 2's top bar, from the right
    let params = ContactParams { pulleys: false, ..Default::default() };
    let (c, s) = data.frame_trig[2];
    let o = data.frame_origin(2);
    let half = 0.5 * robot.short_length();
    let tip = [o[0] + c * half, o[1] + s * half];
    let half_box = [0.01, 0.03];
    let centre = [tip[0] + params.bar_radius + half_box[0], tip[1]];
    let spec = ObstacleSpec::Box { center: centre, half_extents: half_box, angle_deg: 0.0 };
    let model = ContactModel::new(&robot, obstacles(&[spec]), params).unwrap();
    let options = SupportOptions { touch_tolerance: 1e-6, tension_bounds: Some((2.0, Some(200.0))), ..Default::default() };
    let body = model.bodies().iter().position(|b| b.kind == BodyKind::TopBar(1)).unwrap();
    for push in [0.0, 2.0, 5.0] {
        let held = supported_tensions(&robot, &model, &alpha, &[Push { body, obstacle: 0, force: push }], &options);
        let held = match held {
            Ok(h) => h,
            Err(e) => panic!("push {push} N: {e}"),
        };
        assert!(held.residual < 1e-9, "push {push}: residual {:.3e} N m", held.residual);
        let f = held.supports.iter().find(|s| s.body == body).unwrap().force;
        assert!((f - push).abs() < 1e-9, "push {push}: force {f}");
        assert!(held.tensions.iter().all(|t| *t >= 2.0 - 1e-9 && *t <= 200.0 + 1e-9));
        eprintln!("push {push} N with joint 2's top bar: tensions {:?} N, residual {:.2e} N m", held.tensions, held.residual);
    }
    let free = supported_tensions(&robot, &model, &alpha, &[], &options).unwrap();
    let no_support = ContactModel::new(&robot, vec![], ContactParams::default()).unwrap();
    let alone = supported_tensions(&robot, &no_support, &alpha, &[], &options).unwrap();
    let cost = |t: &[f64]| t.iter().map(|v| v * v).sum::<f64>();
    assert!(cost(&free.tensions) <= cost(&alone.tensions) + 1e-6, "a support raised the tension");
    eprintln!("no push: tensions {:?} N with the support, {:?} N without", free.tensions, alone.tensions);
}

/// The 3-X robot's middle link pushes a box with a set force: the minimum tensions of the
/// supported statics for a 5 N push, held constant on the compliant plant (open loop), bring it
/// to rest at the pose with the force of the statics (within 5 %).
#[test]
fn a_middle_link_pushes_a_box_and_holds_the_set_force_under_the_minimum_tensions() {
    let robot = robot("3x-fully-actuated");
    let alpha = vec![0.2, -0.1, 0.15];
    let data = evaluated(&robot, &alpha);
    let params = ContactParams { stiffness: 1e5, damping: 100.0, pulleys: false, ..Default::default() };
    let (c, s) = data.frame_trig[2];
    let o = data.frame_origin(2);
    let half = 0.5 * robot.short_length();
    let tip = [o[0] + c * half, o[1] + s * half];
    let half_box = [0.01, 0.03];
    let centre = [tip[0] + params.bar_radius + half_box[0], tip[1]];
    let spec = ObstacleSpec::Box { center: centre, half_extents: half_box, angle_deg: 0.0 };
    let model = ContactModel::new(&robot, obstacles(&[spec]), params).unwrap();
    let options = SupportOptions { touch_tolerance: 1e-6, tension_bounds: Some((2.0, Some(200.0))), ..Default::default() };
    let body = model.bodies().iter().position(|b| b.kind == BodyKind::TopBar(1)).unwrap();
    let set_force = 5.0;
    let held = supported_tensions(&robot, &model, &alpha, &[Push { body, obstacle: 0, force: set_force }], &options).unwrap();
    let statics_total: f64 = held.supports.iter().map(|s| s.force).sum();
    let mut plant = Plant::new(&robot, PlantOptions::default()).unwrap();
    plant.set_contacts(Some(model.clone())).unwrap();
    plant.set_rest(&alpha).unwrap();
    plant.set_commands(&held.tensions).unwrap();
    let mut forces = Vec::new();
    for step in 0..20000 {
        plant.step(1e-4, &mut |_: &crate::Data, _: &[f64]| [0.0; 3]).unwrap();
        if step >= 15000 {
            forces.push(plant.contacts().points.iter().map(|c| c.normal_force).sum::<f64>());
        }
    }
    let (lo, hi) = forces.iter().fold((f64::INFINITY, f64::NEG_INFINITY), |(a, b), f| (a.min(*f), b.max(*f)));
    let moved = plant.alpha().iter().zip(&alpha).map(|(a, b)| (a - b).abs()).fold(0.0, f64::max);
    assert!((lo - statics_total).abs() < 0.05 * statics_total && (hi - statics_total).abs() < 0.05 * statics_total);
    assert!(moved < 1e-3, "the pose moved by {moved:.3e} rad");
    eprintln!(
        "push: set {set_force} N on joint 2's top bar (statics total {statics_total:.4} N over {} supports), plant over 1.5-2 s {lo:.4}..{hi:.4} N, pose moved {moved:.2e} rad",
        held.supports.len()
    );
}

/// Stability of the supported equilibrium of the push above, linearised: the plant's step
/// map x -> x+ (1 ms, constant tensions, compliant contacts) differenced about the rest state.
/// With the contact's friction (0.3) every eigenvalue is inside the unit circle (the slowest,
/// the sliding along the box face, decays in seconds: the regularised friction is a viscous
/// damping); without it that mode is less damped (the 3-X robot has no joint friction and the
/// contact damps the normal only). And
/// without the box the same tensions do not hold the pose (the box carries the push).
#[test]
fn the_supported_push_equilibrium_is_stable_when_linearised() {
    let robot = robot("3x-fully-actuated");
    let n = robot.n_joints();
    let alpha = vec![0.2, -0.1, 0.15];
    let data = evaluated(&robot, &alpha);
    let (c, s) = data.frame_trig[2];
    let o = data.frame_origin(2);
    let half = 0.5 * robot.short_length();
    let tip = [o[0] + c * half, o[1] + s * half];
    let mut radii = Vec::new();
    let mut rest_state = Vec::new();
    for friction in [0.3, 0.0] {
        let params = ContactParams { stiffness: 1e5, damping: 100.0, friction, pulleys: false, ..Default::default() };
        let centre = [tip[0] + params.bar_radius + 0.01, tip[1]];
        let model = ContactModel::new(
            &robot,
            obstacles(&[ObstacleSpec::Box { center: centre, half_extents: [0.01, 0.03], angle_deg: 0.0 }]),
            params,
        )
        .unwrap();
        let options = SupportOptions { touch_tolerance: 1e-6, tension_bounds: Some((2.0, Some(200.0))), ..Default::default() };
        let body = model.bodies().iter().position(|b| b.kind == BodyKind::TopBar(1)).unwrap();
        let held = supported_tensions(&robot, &model, &alpha, &[Push { body, obstacle: 0, force: 5.0 }], &options).unwrap();
        let run = |x: &[f64], steps: usize| {
            let mut p = Plant::new(&robot, PlantOptions::default()).unwrap();
            p.set_contacts(Some(model.clone())).unwrap();
            p.set_joint_state(&x[..n], &x[n..]).unwrap();
            p.set_commands(&held.tensions).unwrap();
            for _ in 0..steps {
                p.step(1e-4, &mut |_: &crate::Data, _: &[f64]| [0.0; 3]).unwrap();
            }
            [p.alpha(), p.alpha_dot()].concat()
        };
        // the compliant rest state (with friction; the frictionless one is linearised at the same state)
        let start: Vec<f64> = alpha.iter().copied().chain(std::iter::repeat_n(0.0, n)).collect();
        if friction > 0.0 {
            rest_state = run(&start, 30000);
            // nearly at rest: the last sliding creeps slowly under the regularised friction
            let rate = rest_state[n..].iter().fold(0.0_f64, |m, v| m.max(v.abs()));
            assert!(rate < 1e-3, "not at rest: {rate:.3e} rad/s");
        }
        let x0 = rest_state.clone();
        let h = 1e-7;
        let a = nalgebra::DMatrix::from_fn(2 * n, 2 * n, |i, j| {
            let (mut up, mut down) = (x0.clone(), x0.clone());
            up[j] += h;
            down[j] -= h;
            (run(&up, 10)[i] - run(&down, 10)[i]) / (2.0 * h)
        });
        radii.push(a.complex_eigenvalues().iter().map(|v| v.norm()).fold(0.0, f64::max));
        if friction > 0.0 {
            // without the box the same tensions do not hold the pose
            let mut free = Plant::new(&robot, PlantOptions::default()).unwrap();
            free.set_rest(&alpha).unwrap();
            free.set_commands(&held.tensions).unwrap();
            for _ in 0..1000 {
                free.step(1e-4, &mut |_: &crate::Data, _: &[f64]| [0.0; 3]).unwrap();
            }
            let drift = free.alpha().iter().zip(&alpha).map(|(a, b)| (a - b).abs()).fold(0.0, f64::max);
            assert!(drift > 1e-3, "the pose holds without its support ({drift:.2e} rad)");
        }
    }
    // with friction the slowest mode (the sliding along the face) decays, in 1 / -ln|lambda| ms
    assert!(radii[0] < 0.99995, "with friction: spectral radius {}", radii[0]);
    assert!(radii[1] > radii[0] && radii[1] < 1.0 + 1e-6, "without friction: spectral radius {}", radii[1]);
    eprintln!(
        "supported push equilibrium: spectral radius of the 1 ms step map {:.6} with friction 0.3 (slowest time constant {:.2} s), {:.8} without",
        radii[0],
        -1e-3 / radii[0].ln(),
        radii[1]
    );
}
