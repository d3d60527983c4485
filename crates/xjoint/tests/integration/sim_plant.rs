//! The plant of the simulation: elastic cables with motor dynamics (seed 003
//! §3.3) against the rigid-cable model, energy balance, joint stops, and the
//! rigid plant against the RK4 step the sampled linearisation uses.

use crate::support::no_force;

use xjoint::control::{Controller, Measurement, Reference};
use xjoint::sim::plant::{CableModel, ElasticCables, JointStop, Plant, PlantOptions};
use xjoint::{presets, Robot};

fn run(plant: &mut Plant, commands: &[f64], h: f64, duration: f64) {
    plant.set_commands(commands).unwrap();
    for _ in 0..(duration / h).round() as usize {
        plant.step(h, &mut no_force).unwrap();
    }
}

fn elastic(robot: &Robot, k: f64, c_a: f64) -> PlantOptions {
    let nc = robot.n_cables();
    PlantOptions {
        cables: CableModel::Elastic(ElasticCables { k: vec![k; nc], lambda: vec![0.0; nc], c_a: vec![c_a; nc] }),
        ..Default::default()
    }
}

#[test]
fn stiff_elastic_cables_approach_rigid_cables() {
    let robot = presets::load("3x-fully-actuated").unwrap();
    let f = [14.0, 11.0, 9.0, 12.0];
    let (h, t) = (1e-5, 0.4);
    let mut rigid = Plant::new(&robot, PlantOptions::default()).unwrap();
    rigid.set_rest(&[0.0; 3]).unwrap();
    run(&mut rigid, &f, h, t);
    let moved: f64 = rigid.alpha().iter().map(|a| a.abs()).fold(0.0, f64::max);
    assert!(moved > 0.05, "the commands should move the robot, max |alpha| = {moved}");
    let mut errors = Vec::new();
    for k in [1e5, 1e6] {
        let mut el = Plant::new(&robot, elastic(&robot, k, 2000.0)).unwrap();
        el.set_rest(&[0.0; 3]).unwrap();
        run(&mut el, &f, h, t);
        let e: f64 = el.alpha().iter().zip(rigid.alpha()).map(|(a, b)| (a - b).abs()).fold(0.0, f64::max);
        // the elongations are about f / k
        let x_max = el.elongation().iter().fold(0.0f64, |m, x| m.max(x.abs()));
        assert!(x_max < 5.0 * 20.0 / k, "elongation {x_max} for k = {k}");
        errors.push(e);
    }
    eprintln!("max |alpha| {moved:.3} rad; elastic - rigid errors for k = 1e5, 1e6: {errors:?}");
    assert!(errors[1] < 2e-3, "k = 1e6 N/m: max |alpha_elastic - alpha_rigid| = {}", errors[1]);
    assert!(errors[1] < 0.5 * errors[0], "no convergence as k grows: {errors:?}");
}

#[test]
fn elastic_plant_conserves_energy_without_dissipation() {
    let robot = presets::load("3x-fully-actuated").unwrap();
    assert_eq!(robot.f_v(), 0.0);
    let mut spec = robot.spec().clone();
    spec.actuation.motor_inertia = 0.0;
    let arm = Robot::from_spec(spec).unwrap();
    let k = 5000.0;
    let mut plant = Plant::new(&robot, elastic(&robot, k, 0.0)).unwrap();
    plant.set_rest(&[0.0; 3]).unwrap();
    let f = [12.0, 10.0, 9.0, 11.0];
    plant.set_commands(&f).unwrap();
    let (n, nc) = (3, 4);
    let ratio = robot.drum_radius() / robot.gear_ratio();
    let ia = robot.motor_inertia();
    let theta0: Vec<f64> = plant.state()[2 * n..2 * n + nc].to_vec();
    let energy = |p: &mut Plant| -> f64 {
        let x = p.state().to_vec();
        let (a, v) = (&x[..n], &x[n..2 * n]);
        let (th, thd) = (&x[2 * n..2 * n + nc], &x[2 * n + nc..]);
        let lengths = robot.cable_lengths(a).unwrap();
        let mut e = arm.kinetic_energy(a, v).unwrap() + arm.potential_energy(a).unwrap();
        for j in 0..nc {
            let xc = lengths[j] - robot.lengths_at_zero()[j] + ratio * th[j];
            e += 0.5 * ia * thd[j] * thd[j] + if xc > 0.0 { 0.5 * k * xc * xc } else { 0.0 };
            e -= f[j] * ratio * (th[j] - theta0[j]); // work of the motors
        }
        e
    };
    let e0 = energy(&mut plant);
    let mut drift: f64 = 0.0;
    let mut swing: f64 = 0.0;
    let h = 2e-5;
    for _ in 0..10 {
        for _ in 0..2500 {
            plant.step(h, &mut no_force).unwrap();
        }
        let e = energy(&mut plant);
        drift = drift.max((e - e0).abs());
        swing = swing.max(plant.alpha().iter().map(|a| a.abs()).fold(0.0, f64::max));
    }
    eprintln!("energy drift {drift:.3e} J, swing {swing:.3} rad");
    assert!(swing > 0.05, "the robot should move ({swing} rad)");
    assert!(drift < 1e-6, "energy drift {drift} J over 0.5 s");
}

#[test]
fn rigid_plant_matches_a_reference_rk4() {
    let robot = presets::load("4j3c-force").unwrap();
    let alpha = [0.1, 0.2, 0.15, -0.1];
    let f = [30.0, 25.0, 12.0];
    let mut plant = Plant::new(&robot, PlantOptions::default()).unwrap();
    plant.set_rest(&alpha).unwrap();
    plant.set_commands(&f).unwrap();
    let (mut a, mut v) = (alpha.to_vec(), vec![0.0; 4]);
    for _ in 0..200 {
        plant.step(1e-4, &mut no_force).unwrap();
        reference_rk4_step(&robot, &mut a, &mut v, &f, 1e-4);
    }
    for i in 0..4 {
        assert!((plant.alpha()[i] - a[i]).abs() < 1e-12 && (plant.alpha_dot()[i] - v[i]).abs() < 1e-10);
    }
    assert!((plant.alpha()[0] - alpha[0]).abs() > 1e-3, "the robot should move");
}

#[test]
fn a_joint_stop_blocks_the_joint() {
    let robot = presets::load("3j3c-prototype").unwrap();
    let stop = JointStop { joint: 0, lower: -0.1, upper: f64::INFINITY, stiffness: 200.0, damping: 2.0 };
    let opts = PlantOptions { joint_stops: vec![stop], ..Default::default() };
    let f = [5.0, 5.0, 25.0];
    let mut free = Plant::new(&robot, PlantOptions::default()).unwrap();
    free.set_rest(&[0.0; 3]).unwrap();
    let mut blocked = Plant::new(&robot, opts).unwrap();
    blocked.set_rest(&[0.0; 3]).unwrap();
    run(&mut free, &f, 1e-4, 1.0);
    run(&mut blocked, &f, 1e-4, 1.0);
    let (a_free, a_blk) = (free.alpha()[0], blocked.alpha()[0]);
    eprintln!("joint 0 free {a_free:.3}, blocked {a_blk:.3}, others {:?}", &blocked.alpha()[1..]);
    assert!(a_free.abs() > 0.2, "without the stop joint 0 moves further: {a_free}");
    assert!(a_free < -0.2, "the commands should bend joint 0 beyond the stop: {a_free}");
    assert!(a_blk > -0.1 - 0.02 && a_blk < -0.05, "joint 0 stays at the stop: {a_blk}");
    // the others still move
    assert!((blocked.alpha()[1] - 0.0).abs() > 1e-3 || (blocked.alpha()[2]).abs() > 1e-3);
}

#[test]
fn bad_plant_options_name_the_field() {
    let robot = presets::load("3j3c-prototype").unwrap();
    let stop = JointStop { joint: 5, lower: -1.0, upper: 1.0, stiffness: 1.0, damping: 0.0 };
    let e = Plant::new(&robot, PlantOptions { joint_stops: vec![stop], ..Default::default() }).unwrap_err();
    assert!(e.to_string().contains("plant.joint_stops[0]"), "{e}");
    let e = Plant::new(&robot, elastic(&robot, -1.0, 0.0)).unwrap_err();
    assert!(e.to_string().contains("plant.k"), "{e}");
    let e = ElasticCables::from_robot(&robot, false).unwrap_err();
    assert!(e.to_string().contains("elasticity"), "{e}");
}

/// Spectral radius of one semi-implicit Euler step on x'' + c x' + w^2 x = 0.
fn euler_step_radius(h: f64, c: f64, w: f64) -> f64 {
    let m = nalgebra::Matrix2::new(1.0 - h * h * w * w, h * (1.0 - h * c), -h * w * w, 1.0 - h * c);
    m.complex_eigenvalues().iter().map(|z| z.norm()).fold(0.0, f64::max)
}

#[test]
fn the_stable_steps_are_inside_the_stability_regions() {
    use xjoint::sim::plant::Integrator;
    for (c, w) in [(0.0, 500.0), (300.0, 500.0), (3000.0, 800.0), (100.0, 0.0)] {
        let h = Integrator::SemiImplicitEuler.stable_step(c, w);
        assert!(euler_step_radius(h, c, w) <= 1.0 + 1e-12, "c {c}, w {w}: radius {}", euler_step_radius(h, c, w));
        // the unmargined bound h c < 2, h^2 w^2 + 2 h c < 4, just beyond: unstable
        let w2 = w * w;
        let edge = if w2 > 0.0 { (-c + (c * c + 4.0 * w2).sqrt()) / w2 } else { 2.0 / c };
        let edge = edge.min(if c > 0.0 { 2.0 / c } else { f64::INFINITY });
        assert!(euler_step_radius(1.01 * edge, c, w) > 1.0, "c {c}, w {w}");
    }
    assert!(Integrator::parse("rk4").is_ok() && Integrator::parse("euler").is_err());
}

/// Semi-implicit Euler is first order: against a fine RK4 reference, halving
/// the step halves the error.
#[test]
fn semi_implicit_euler_converges_at_first_order() {
    use xjoint::sim::plant::Integrator;
    let robot = presets::load("4j3c-force").unwrap();
    let alpha = [0.1, 0.2, 0.15, -0.1];
    let f = [30.0, 25.0, 12.0];
    let final_state = |integrator, h: f64| {
        let mut plant = Plant::new(&robot, PlantOptions { integrator, ..Default::default() }).unwrap();
        plant.set_rest(&alpha).unwrap();
        run(&mut plant, &f, h, 0.2);
        plant.alpha().to_vec()
    };
    let reference = final_state(Integrator::Rk4, 1e-5);
    let error = |h| final_state(Integrator::SemiImplicitEuler, h).iter().zip(&reference).map(|(a, b)| (a - b).abs()).fold(0.0, f64::max);
    let (coarse, fine) = (error(2e-4), error(1e-4));
    let moved = (reference[0] - alpha[0]).abs();
    eprintln!("Euler error at 0.2 s: {coarse:.3e} rad (h = 0.2 ms), {fine:.3e} rad (0.1 ms); motion {moved:.3} rad");
    assert!(moved > 1e-2, "the robot should move");
    assert!((coarse / fine - 2.0).abs() < 0.3, "order 1: error ratio {}", coarse / fine);
    assert!(fine < 1e-2 * moved, "error {fine} rad for a motion of {moved} rad");
}

/// The 4J3C contact supervisor on the wall of seed 000 Fig. 11 (4 s: to the wall, then down along it).
fn wall_run(integrator: xjoint::sim::plant::Integrator, stiffness: f64) -> xjoint::Result<xjoint::sim::SimLog> {
    wall_run_sharing(integrator, stiffness, true)
}

/// A controller that evaluates every measurement itself (it never adopts the plant's evaluation).
#[derive(Clone)]
struct OwnEvaluation<C>(C);

impl<C: Controller + Clone + Send + Sync + 'static> Controller for OwnEvaluation<C> {
    fn n_state(&self) -> usize {
        self.0.n_state()
    }
    fn state(&self) -> &[f64] {
        self.0.state()
    }
    fn set_state(&mut self, state: &[f64]) -> xjoint::Result<()> {
        self.0.set_state(state)
    }
    fn reset(&mut self) {
        self.0.reset()
    }
    fn state_derivative(&mut self, m: &Measurement, r: &Reference, out: &mut [f64]) -> xjoint::Result<()> {
        self.0.state_derivative(m, r, out)
    }
    fn output(&mut self, m: &Measurement, r: &Reference) -> xjoint::Result<&[f64]> {
        self.0.output(m, r)
    }
    fn step(&mut self, m: &Measurement, r: &Reference, dt: f64) -> xjoint::Result<&[f64]> {
        self.0.step(m, r, dt)
    }
    fn diagnostics(&self) -> &xjoint::control::Diagnostics {
        self.0.diagnostics()
    }
    fn model(&self) -> &Robot {
        self.0.model()
    }
    fn reference_dim(&self) -> usize {
        self.0.reference_dim()
    }
}

/// `sharing`: the controller may take the plant's evaluation (ideal sensors), else it evaluates its own.
fn wall_run_sharing(integrator: xjoint::sim::plant::Integrator, stiffness: f64, sharing: bool) -> xjoint::Result<xjoint::sim::SimLog> {
    use xjoint::control::trajectory::{Profile, Trajectory};
    use xjoint::control::{ContactSupervisor, Phfmc, TaskController, TaskLaw};
    use xjoint::sim::{simulate, SimOptions, Wall};
    use xjoint::{Gains, Outputs, TensionLimits};
    let robot = presets::load("4j3c-force").unwrap();
    let eq = robot
        .equilibrium(
            &[xjoint::Target::X(-0.19), xjoint::Target::Y(0.34)],
            &xjoint::EquilibriumOptions { f_min: 10.0, ..Default::default() },
        )
        .unwrap();
    let mut tr = Trajectory::new(&[-0.19, 0.34]).unwrap();
    tr.move_to(&[-0.23, 0.34], 1.0, Profile::Cycloidal).unwrap().pause(1.0).unwrap();
    tr.move_to(&[-0.23, 0.30], 2.0, Profile::Cycloidal).unwrap();
    let limits = TensionLimits { f_min: 10.0, f_max: Some(92.3) };
    let xy = || Outputs::parse("xy").unwrap();
    let pctc = TaskController::new(&robot, TaskLaw::Pctc, xy(), Gains::from_omega(12.0, 2), limits.clone()).unwrap();
    let phfmc =
        Phfmc::new(&robot, xy(), Outputs::parse("x").unwrap(), Gains::from_omega(12.0, 1), vec![0.1], vec![10.0], false, limits).unwrap();
    let mut ctrl = ContactSupervisor::new(pctc, phfmc, 0.5, 1.0).unwrap();
    let options = SimOptions {
        duration: 4.0,
        wall: Some(Wall { position: -0.22, normal_sign: 1.0, stiffness, damping: 200.0, friction: 0.1 }),
        plant: PlantOptions { integrator, ..Default::default() },
        ..Default::default()
    };
    if sharing {
        simulate(&robot, &mut ctrl, &tr, Some(&[3.0]), &eq.alpha, &options)
    } else {
        simulate(&robot, &mut OwnEvaluation(ctrl), &tr, Some(&[3.0]), &eq.alpha, &options)
    }
}

/// With ideal sensors the controller takes the plant's evaluation at each
/// control instant instead of evaluating the same state again: the run is the
/// same to the last bit, through contact and both modes of the supervisor.
#[test]
fn sharing_the_plants_evaluation_leaves_the_run_unchanged() {
    use xjoint::sim::plant::Integrator;
    let shared = wall_run_sharing(Integrator::SemiImplicitEuler, 1e5, true).unwrap();
    let own = wall_run_sharing(Integrator::SemiImplicitEuler, 1e5, false).unwrap();
    assert!(shared.stopped.is_none() && shared.in_contact.iter().any(|c| *c), "the run reaches the wall");
    // compared as text: the log pads w with NaN in the PHFMC rows (one w entry against two)
    assert!(format!("{shared:?}") == format!("{own:?}"), "the logs differ");
}

/// One model evaluation per plant step (semi-implicit Euler) gives the same
/// wall run as RK4 at 10 kHz.
#[test]
fn semi_implicit_euler_follows_rk4_on_the_wall() {
    use xjoint::sim::plant::Integrator;
    let run = |integrator| {
        let log = wall_run(integrator, 1e5).unwrap();
        assert!(log.stopped.is_none(), "{:?}", log.stopped);
        log
    };
    let (rk4, euler) = (run(Integrator::Rk4), run(Integrator::SemiImplicitEuler));
    let ee_gap = rk4.ee.iter().zip(&euler.ee).map(|(a, b)| (a - b).abs()).fold(0.0, f64::max);
    // wall force over the last second (moving down along the wall at 3 N)
    let rows = rk4.t.len();
    let mean = |log: &xjoint::sim::SimLog| (rows - 1000..rows).map(|r| log.f_ext[2 * r]).sum::<f64>() / 1000.0;
    let (f_rk4, f_euler) = (mean(&rk4), mean(&euler));
    eprintln!("max end-effector gap {ee_gap:.2e} m; mean wall force RK4 {f_rk4:.4} N, Euler {f_euler:.4} N");
    assert!((f_rk4 - 3.0).abs() < 0.3, "PHFMC holds about 3 N ({f_rk4} N)");
    assert!(ee_gap < 2e-4, "end-effector paths differ by {ee_gap} m");
    assert!((f_rk4 - f_euler).abs() < 0.01 * f_rk4, "wall forces {f_rk4} vs {f_euler} N");
}

/// A wall too stiff for the plant step is refused before the run, naming the substeps needed.
#[test]
fn a_wall_too_stiff_for_the_plant_step_is_refused() {
    use xjoint::sim::plant::Integrator;
    for integrator in [Integrator::Rk4, Integrator::SemiImplicitEuler] {
        let e = wall_run(integrator, 1e9).unwrap_err().to_string();
        assert!(e.contains("substeps") && e.contains("wall contact") && e.contains(integrator.name()), "{e}");
    }
}

/// A sensor model of another robot size is refused before the run, naming the field.
#[test]
fn a_sensor_model_of_another_size_is_refused() {
    use xjoint::control::trajectory::Trajectory;
    use xjoint::control::{TaskController, TaskLaw};
    use xjoint::sim::{simulate, SimOptions};
    use xjoint::{Gains, Outputs, TensionLimits};
    let robot = presets::load("2j2c").unwrap();
    let limits = TensionLimits { f_min: 10.0, f_max: None };
    let mut ctrl = TaskController::new(&robot, TaskLaw::Pctc, Outputs::parse("x").unwrap(), Gains::from_omega(10.0, 1), limits).unwrap();
    let x = robot.end_effector(&[0.0, 0.0]).unwrap()[0];
    let tr = Trajectory::new(&[x]).unwrap();
    let options = SimOptions { duration: 0.01, sensor_model: Some(presets::load("3j3c-degenerate").unwrap()), ..Default::default() };
    let e = simulate(&robot, &mut ctrl, &tr, None, &[0.0, 0.0], &options).unwrap_err().to_string();
    assert!(e.contains("sensor_model") && e.contains("3 joints"), "{e}");
    // the same robot as its own sensor model runs
    let options = SimOptions { duration: 0.01, sensor_model: Some(robot.clone()), ..Default::default() };
    assert!(simulate(&robot, &mut ctrl, &tr, None, &[0.0, 0.0], &options).unwrap().stopped.is_none());
}

/// A textbook RK4 step of the rigid-cable robot on the public forward dynamics,
/// the tensions held: the reference the plant's integrator is held to.
fn reference_rk4_step(robot: &xjoint::Robot, alpha: &mut [f64], alpha_dot: &mut [f64], tensions: &[f64], h: f64) {
    let accel = |a: &[f64], v: &[f64]| robot.forward_dynamics(a, v, tensions, None).unwrap();
    let axpy = |x: &[f64], c: f64, d: &[f64]| -> Vec<f64> { x.iter().zip(d).map(|(x, d)| x + c * d).collect() };
    let (a0, v0) = (alpha.to_vec(), alpha_dot.to_vec());
    let k0 = accel(&a0, &v0);
    let (a1, v1) = (axpy(&a0, h / 2.0, &v0), axpy(&v0, h / 2.0, &k0));
    let k1 = accel(&a1, &v1);
    let (a2, v2) = (axpy(&a0, h / 2.0, &v1), axpy(&v0, h / 2.0, &k1));
    let k2 = accel(&a2, &v2);
    let (a3, v3) = (axpy(&a0, h, &v2), axpy(&v0, h, &k2));
    let k3 = accel(&a3, &v3);
    for i in 0..alpha.len() {
        alpha[i] = a0[i] + h / 6.0 * (v0[i] + 2.0 * v1[i] + 2.0 * v2[i] + v3[i]);
        alpha_dot[i] = v0[i] + h / 6.0 * (k0[i] + 2.0 * k1[i] + 2.0 * k2[i] + k3[i]);
    }
}
