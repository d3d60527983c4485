//! Time-domain simulation of the closed loop: a [`Plant`] (rigid cables, or
//! elastic cables with motor dynamics, joint stops, actuator saturation)
//! integrated at a fine step (RK4 or semi-implicit Euler); the sensors
//! ([`crate::sim::sensors`]); a
//! controller of [`crate::control`] called at its own period with zero-order
//! hold (the same code the stability analysis linearises); a reference
//! trajectory; a wall at the end effector (spring-damper with Coulomb
//! friction), a constant user force or a user's hand (spring-damper pulling
//! the end effector along a path); body contacts with obstacles
//! (`model::contact`: any body of the robot on any obstacle, the compliant law
//! in the plant), logged per contact, and a force sensor on chosen bodies.
//!
//! Divergence (a non-finite state, a joint beyond pi, an infinite elastic
//! tension, tensions saturated for too long, a controller failure) stops the
//! run and is reported with the time and the reason; the log up to then is
//! returned. Once the log is reserved, a control period allocates nothing.

use crate::control::trajectory::Trajectory;
use crate::control::{Controller, Measurement, Reference};
use crate::error::{check_vector, Error, Result};
use crate::model::contact::{ContactModel, ContactPoint, ContactSet};
use crate::model::robot::Robot;
use crate::model::Data;
use crate::sim::plant::{Plant, PlantOptions};
use crate::sim::sensors::{SensorOptions, Sensors};

/// A wall x = position (vertical), the workspace on the side given by
/// `normal_sign` (+1: the robot is at x > position, the wall on its left).
#[derive(Clone, Debug, PartialEq)]
pub struct Wall {
    /// x coordinate of the wall in the base frame [m].
    pub position: f64,
    /// +1 or -1: the side of the wall the workspace is on.
    pub normal_sign: f64,
    /// Contact stiffness [N/m] and damping [N s/m] (seed 000 §VI: finite stiffness).
    pub stiffness: f64,
    /// Contact damping [N s/m].
    pub damping: f64,
    /// Coulomb friction coefficient along the wall, smoothed over 1 mm/s: a
    /// tangential damping of friction * normal force / (1 mm/s), which the
    /// step check of `simulate` (normal spring-damper only) does not cover.
    pub friction: f64,
}

/// A user's hand holding the end effector through a spring-damper and
/// moving along `path` ([x, y] of the hand over time).
#[derive(Clone, Debug, PartialEq)]
pub struct Hand {
    /// The hand's position [x, y] [m] over time.
    pub path: Trajectory,
    /// [N/m] and [N s/m].
    pub stiffness: f64,
    /// Damping of the hand's spring-damper [N s/m].
    pub damping: f64,
}

/// What the force sensor of the controller measures.
#[derive(Clone, Debug, PartialEq, Default)]
pub enum ForceSensor {
    /// The environment's force on the end effector (wall, user, hand) [f_x, f_y] (default).
    #[default]
    EndEffector,
    /// The total force [f_x, f_y] of the body contacts on these bodies (indices into
    /// [`ContactModel::bodies`]): a link's contact force, for a law that controls it.
    Bodies(Vec<usize>),
    /// The total force [f_x, f_y] of one obstacle (an index into [`ContactModel::obstacles`])
    /// on the robot, every body's contacts with it: a load cell holding the pushed object.
    /// A link's tip, the end of several bars (its top bar and the diagonals pivoted there), is
    /// one contact (`model::contact`), under the body that takes it: counted once.
    Obstacle(usize),
}

/// Simulation settings.
#[derive(Clone, Debug, PartialEq)]
pub struct SimOptions {
    /// Controller period [s] (1 ms by default).
    pub control_period: f64,
    /// Plant steps per control period.
    pub substeps: usize,
    /// Simulated time [s].
    pub duration: f64,
    /// A wall at the end effector; `None`: no wall.
    pub wall: Option<Wall>,
    /// Constant force on the end effector (a user's hand) [N].
    pub user_force: Option<[f64; 2]>,
    /// A user's hand pulling the end effector; `None`: no hand.
    pub hand: Option<Hand>,
    /// Plant settings.
    pub plant: PlantOptions,
    /// Sensor settings.
    pub sensors: SensorOptions,
    /// The robot model the sensors estimate with (the motor-encoder estimate
    /// of seed 003 Eq. 35, the encoder inversion, the friction of Eq. 58);
    /// None: the plant's robot. Seed 003 Table 3 runs a control whose model
    /// has no pulleys (r = 0) on the robot that has them.
    pub sensor_model: Option<Robot>,
    /// Stop when some cable stays saturated (controller clamp) longer than this [s].
    pub max_saturated_time: Option<f64>,
    /// Set from another thread to stop the run (checked every control period; `Error::Interrupted`).
    pub interrupt: Option<crate::Interrupt>,
    /// Contacts of the robot's bodies with obstacles in the plant (`Plant::set_contacts`);
    /// the log then holds every contact at each control instant.
    pub contacts: Option<ContactModel>,
    /// What the force sensor measures (the end effector's force, or the contacts' on some bodies).
    pub force_sensor: ForceSensor,
}

impl Default for SimOptions {
    fn default() -> Self {
        SimOptions {
            control_period: 1e-3,
            substeps: 10,
            duration: 1.0,
            wall: None,
            user_force: None,
            hand: None,
            plant: PlantOptions::default(),
            sensors: SensorOptions::default(),
            sensor_model: None,
            max_saturated_time: None,
            interrupt: None,
            contacts: None,
            force_sensor: ForceSensor::EndEffector,
        }
    }
}

/// Time series of a run, one row per control period, each quantity a flat
/// row-major array of `rows() x width`.
#[derive(Clone, Debug, Default, PartialEq)]
pub struct SimLog {
    /// Number of joints n.
    pub n_joints: usize,
    /// Number of cables.
    pub n_cables: usize,
    /// Time at the start of each control period [s].
    pub t: Vec<f64>,
    /// True joint angles and velocities (n per row).
    pub alpha: Vec<f64>,
    /// True joint velocities [rad/s] (n per row).
    pub alpha_dot: Vec<f64>,
    /// What the controller was given (measured or estimated), n per row.
    pub alpha_measured: Vec<f64>,
    /// Joint velocities the controller was given [rad/s], n per row.
    pub alpha_dot_measured: Vec<f64>,
    /// End-effector pose [x, y, gamma].
    pub ee: Vec<f64>,
    /// Reference position of the controlled coordinates (`q_dim` per row).
    pub q_d: Vec<f64>,
    /// Number of controlled coordinates (the width of `q_d`).
    pub q_dim: usize,
    /// Motor commands from the controller (n_cables per row) [N].
    pub tensions: Vec<f64>,
    /// Cable tensions in the plant (elastic: Eq. 54; rigid: commands less motor friction).
    pub cable_tensions: Vec<f64>,
    /// Motor angles [rad] and cable elongations [m].
    pub theta: Vec<f64>,
    /// Cable elongations [m] (n_cables per row; zero for rigid cables).
    pub elongation: Vec<f64>,
    /// True force on the end effector (wall + user) [N], 2 per row.
    pub f_ext: Vec<f64>,
    /// Force given to the controller (sensor), 2 per row.
    pub f_measured: Vec<f64>,
    /// Some cable clamped at f_max by the controller during the step.
    pub saturated: Vec<bool>,
    /// Some command clamped by the actuator limit.
    pub clamped: Vec<bool>,
    /// The contact supervisor was in PHFMC mode during the step.
    pub in_contact: Vec<bool>,
    /// Controller diagnostics: lambda, min cable (-1: none), w and Gamma
    /// (`w_dim`, `gamma_dim` per row: the largest over the run; NaN where a
    /// mode of the contact supervisor has fewer).
    pub lambda: Vec<f64>,
    /// The cable at its lower bound (-1: none).
    pub min_cable: Vec<i64>,
    /// Corrected accelerations w, `w_dim` per row.
    pub w: Vec<f64>,
    /// Width of a row of `w`.
    pub w_dim: usize,
    /// Torque vectors Gamma given to the tension distribution, `gamma_dim` per row.
    pub gamma: Vec<f64>,
    /// Width of a row of `gamma`.
    pub gamma_dim: usize,
    w_len: Vec<u8>,
    gamma_len: Vec<u8>,
    /// Number of obstacles of the contact model (0 without one).
    pub n_obstacles: usize,
    /// Force of each obstacle on the robot [f_x, f_y] at each control instant, 2 per obstacle per row.
    pub obstacle_forces: Vec<f64>,
    /// Power the body contacts dissipate at each control instant [W] (never positive,
    /// [`ContactModel::dissipated_power`]), 1 per row (none without contacts).
    pub contact_power: Vec<f64>,
    /// Every penetrating body contact at each control instant: body, obstacle, point,
    /// normal, gap, velocities and forces; `contact_rows` gives each one's row.
    pub contacts: Vec<ContactPoint>,
    /// The row (control period) of each entry of `contacts`.
    pub contact_rows: Vec<usize>,
    /// Why the run stopped early, if it did (time and reason).
    pub stopped: Option<(f64, String)>,
}

impl SimLog {
    /// Number of control periods logged.
    pub fn rows(&self) -> usize {
        self.t.len()
    }
    fn reserve(&mut self, rows: usize, n: usize, nc: usize) {
        self.n_joints = n;
        self.n_cables = nc;
        self.t.reserve(rows);
        for v in [&mut self.alpha, &mut self.alpha_dot, &mut self.alpha_measured, &mut self.alpha_dot_measured] {
            v.reserve(rows * n);
        }
        self.ee.reserve(3 * rows);
        for v in [&mut self.tensions, &mut self.cable_tensions, &mut self.theta, &mut self.elongation] {
            v.reserve(rows * nc);
        }
        self.f_ext.reserve(2 * rows);
        self.f_measured.reserve(2 * rows);
        self.saturated.reserve(rows);
        self.clamped.reserve(rows);
        self.in_contact.reserve(rows);
        self.lambda.reserve(rows);
        self.min_cable.reserve(rows);
        self.w_len.reserve(rows);
        self.gamma_len.reserve(rows);
    }

    /// Pads the rows of w and Gamma to a common width (NaN: not defined in that mode).
    fn square(&mut self) {
        fn pad(v: &mut Vec<f64>, lens: &[u8]) -> usize {
            let width = lens.iter().copied().max().unwrap_or(0) as usize;
            if lens.iter().all(|l| *l as usize == width) {
                return width;
            }
            let mut out = Vec::with_capacity(width * lens.len());
            let mut at = 0;
            for l in lens {
                let l = *l as usize;
                out.extend_from_slice(&v[at..at + l]);
                out.extend(std::iter::repeat_n(f64::NAN, width - l));
                at += l;
            }
            *v = out;
            width
        }
        self.w_dim = pad(&mut self.w, &self.w_len);
        self.gamma_dim = pad(&mut self.gamma, &self.gamma_len);
    }
}

fn wall_force(wall: &Wall, ee: [f64; 3], ee_vel: [f64; 2]) -> [f64; 2] {
    let penetration = (wall.position - ee[0]) * wall.normal_sign;
    if penetration <= 0.0 {
        return [0.0, 0.0];
    }
    let normal = (wall.stiffness * penetration - wall.damping * ee_vel[0] * wall.normal_sign).max(0.0);
    // Coulomb friction, smoothed over 1 mm/s
    let tangential = -wall.friction * normal * (ee_vel[1] / 1e-3).tanh();
    [normal * wall.normal_sign, tangential]
}

/// 1 / m_eff of the end effector along x at rest at `alpha`: J_x M^-1 J_x^T (the
/// wall's spring-damper acts on this mass).
fn normal_inverse_mass(robot: &Robot, alpha: &[f64]) -> Result<f64> {
    let mut data = robot.create_data();
    robot.evaluate(&mut data, alpha, &vec![0.0; alpha.len()])?;
    data.factor_mass()?;
    let jx = nalgebra::DVector::from_fn(alpha.len(), |i, _| data.jacobian[(0, i)]);
    let mut v = jx.clone();
    data.solve_factored_vector(&mut v)?;
    Ok(jx.dot(&v))
}

/// The environment's force on the end effector [f_x, f_y, 0] at the
/// evaluated `Data` (the options' user force, wall and hand); `hand` is the
/// hand's position and velocity now. Public for the C ABI's plant, which
/// applies the same force as [`simulate`]. Allocates nothing.
pub fn environment_force(options: &SimOptions, hand: Option<([f64; 2], [f64; 2])>, data: &Data, alpha_dot: &[f64]) -> [f64; 3] {
    let mut f = options.user_force.unwrap_or([0.0; 2]);
    if options.wall.is_none() && hand.is_none() {
        return [f[0], f[1], 0.0];
    }
    // end-effector velocity J alpha_dot (J column-major, 3 rows)
    let mut v = [0.0; 2];
    for (column, ad) in data.jacobian.as_slice().chunks_exact(3).zip(alpha_dot) {
        v[0] += column[0] * ad;
        v[1] += column[1] * ad;
    }
    if let Some(wall) = &options.wall {
        let fw = wall_force(wall, [data.ee[0], data.ee[1], data.ee[2]], v);
        f = [f[0] + fw[0], f[1] + fw[1]];
    }
    if let (Some(h), Some((p, pv))) = (&options.hand, hand) {
        for k in 0..2 {
            f[k] += h.stiffness * (p[k] - data.ee[k]) + h.damping * (pv[k] - v[k]);
        }
    }
    [f[0], f[1], 0.0]
}

fn check_options(robot: &Robot, options: &SimOptions) -> Result<()> {
    if !(options.control_period > 0.0 && options.control_period.is_finite()) {
        return Err(Error::input("control_period", format!("must be > 0, got {}", options.control_period)));
    }
    if !(options.duration > 0.0 && options.duration.is_finite()) {
        return Err(Error::input("duration", format!("must be > 0, got {}", options.duration)));
    }
    if options.substeps == 0 || options.substeps > MAX_SUBSTEPS {
        return Err(Error::input("substeps", format!("must be in 1..={MAX_SUBSTEPS}, got {}", options.substeps)));
    }
    if options.control_period > options.duration {
        return Err(Error::input(
            "control_period",
            format!(
                "{} s is longer than the duration {} s: the run would have no control period",
                options.control_period, options.duration
            ),
        ));
    }
    let rows = options.duration / options.control_period;
    if rows > MAX_LOG_ROWS as f64 {
        return Err(Error::input(
            "duration / control_period",
            format!("{rows:.3e} control periods; a run logs at most {MAX_LOG_ROWS:e} (split a longer run, or lengthen the period)"),
        ));
    }
    if let Some(w) = &options.wall {
        if !(w.normal_sign == 1.0 || w.normal_sign == -1.0) {
            return Err(Error::input("wall.normal_sign", format!("must be +1 or -1, got {}", w.normal_sign)));
        }
        for (name, v) in [("wall.stiffness", w.stiffness), ("wall.damping", w.damping), ("wall.friction", w.friction)] {
            if !(v >= 0.0 && v.is_finite()) {
                return Err(Error::input(name, format!("must be finite and >= 0, got {v}")));
            }
        }
        if !w.position.is_finite() {
            return Err(Error::input("wall.position", "must be finite"));
        }
    }
    if let Some(f) = &options.user_force {
        check_vector("user_force", f, 2)?;
    }
    if let Some(h) = &options.hand {
        if h.path.dim() != 2 {
            return Err(Error::input("hand.path", format!("must be a path of [x, y], got {} coordinates", h.path.dim())));
        }
        for (name, v) in [("hand.stiffness", h.stiffness), ("hand.damping", h.damping)] {
            if !(v >= 0.0 && v.is_finite()) {
                return Err(Error::input(name, format!("must be finite and >= 0, got {v}")));
            }
        }
    }
    if let Some(t) = options.max_saturated_time {
        if !(t > 0.0) {
            return Err(Error::input("max_saturated_time", format!("must be > 0, got {t}")));
        }
    }
    if let Some(c) = &options.contacts {
        if c.n_joints() != robot.n_joints() {
            return Err(Error::input(
                "contacts",
                format!("the contact model is for {} joints, the robot has {}", c.n_joints(), robot.n_joints()),
            ));
        }
    }
    if let ForceSensor::Bodies(bodies) = &options.force_sensor {
        let Some(model) = &options.contacts else {
            return Err(Error::input("force_sensor", "measures the contacts of bodies: the run needs a contact model (contacts)"));
        };
        if bodies.is_empty() {
            return Err(Error::input("force_sensor", "give at least one body"));
        }
        if let Some(b) = bodies.iter().find(|b| **b >= model.bodies().len()) {
            return Err(Error::input(
                "force_sensor",
                format!("body {b} does not exist: the contact model has {} bodies", model.bodies().len()),
            ));
        }
    }
    if let ForceSensor::Obstacle(k) = &options.force_sensor {
        let Some(model) = &options.contacts else {
            return Err(Error::input("force_sensor", "measures an obstacle's force: the run needs a contact model (contacts)"));
        };
        if *k >= model.obstacles().len() {
            return Err(Error::input(
                "force_sensor",
                format!("obstacle {k} does not exist: the contact model has {} obstacles", model.obstacles().len()),
            ));
        }
    }
    if let Some(m) = &options.sensor_model {
        if m.n_joints() != robot.n_joints() || m.n_cables() != robot.n_cables() {
            return Err(Error::input(
                "sensor_model",
                format!(
                    "has {} joints and {} cables, the plant's robot {} and {}",
                    m.n_joints(),
                    m.n_cables(),
                    robot.n_joints(),
                    robot.n_cables()
                ),
            ));
        }
    }
    Ok(())
}

/// The most control periods a run logs (its log is reserved up front).
pub const MAX_LOG_ROWS: usize = 20_000_000;
/// The most plant steps per control period.
pub const MAX_SUBSTEPS: usize = 100_000;

/// Runs the closed loop from (alpha0, alpha_dot = 0) following `trajectory`
/// (of the controlled coordinates, or of the joints for a joint-space law), the
/// controller starting from its reset state ([`Controller::reset`]).
pub fn simulate(
    robot: &Robot,
    ctrl: &mut dyn Controller,
    trajectory: &Trajectory,
    force_reference: Option<&[f64]>,
    alpha0: &[f64],
    options: &SimOptions,
) -> Result<SimLog> {
    let (n, nc) = (robot.n_joints(), robot.n_cables());
    check_vector("alpha0", alpha0, n)?;
    check_options(robot, options)?;
    crate::control::check_controller_robot(ctrl, robot)?;
    if trajectory.dim() != ctrl.reference_dim() {
        return Err(Error::input(
            "trajectory",
            format!("has {} coordinates, the controller follows {}", trajectory.dim(), ctrl.reference_dim()),
        ));
    }
    // every run starts from the controller's reset state (integrators at zero): a controller
    // used for a run before gives the same run again, not one from the last run's integrals
    ctrl.reset();
    let period = options.control_period;
    let mut plant = Plant::new(robot, options.plant.clone())?;
    plant.set_contacts(options.contacts.clone())?;
    plant.set_rest(alpha0)?;
    let mut contact_set = options.contacts.as_ref().map_or_else(ContactSet::default, |c| c.create_set());
    let h = period / options.substeps as f64;
    // explicit steps on stiff modes: the elastic cables (c_a Z^2 / M_m is large, seed 003
    // c_a = 3000 N s/m) and the wall contact
    let integrator = options.plant.integrator;
    let check = |what: &str, rate: f64, omega: f64| -> Result<()> {
        let limit = integrator.stable_step(rate, omega);
        if h > limit {
            let needed = (period / limit).ceil() as usize;
            return Err(Error::input(
                "substeps",
                format!(
                    "the plant step {h:.2e} s is above the {} stability limit {limit:.2e} s of {what} \
                     (damping rate {rate:.0} 1/s, frequency {omega:.0} rad/s): use substeps >= {needed}",
                    integrator.name()
                ),
            ));
        }
        Ok(())
    };
    if let Some((rate, omega)) = plant.fast_rates()? {
        check("the elastic cables", rate, omega)?;
    }
    if let Some(rate) = plant.motor_friction_rate()? {
        check("the motors' friction (its steepest slope: for the Stribeck law f_b / friction.stribeck_regularisation)", rate, 0.0)?;
    }
    if let Some(wall) = &options.wall {
        // the plant's model: for elastic cables the motors are not part of the robot's inertia
        let inverse_mass = normal_inverse_mass(plant.model_robot(), alpha0)?;
        check("the wall contact (at the start pose)", wall.damping * inverse_mass, (wall.stiffness * inverse_mass).sqrt())?;
    }
    let sensor_model = options.sensor_model.as_ref().unwrap_or(robot);
    let mut sensors = Sensors::new(sensor_model, options.sensors.clone(), period)?;
    let dim = trajectory.dim();
    let (mut q, mut qd, mut qdd) = (vec![0.0; dim], vec![0.0; dim], vec![0.0; dim]);
    let mut hand_buf = ([0.0; 2], [0.0; 2], [0.0; 2]);
    let mut theta = vec![0.0; nc];
    let mut theta_dot = vec![0.0; nc];
    let mut commands = vec![0.0; nc];
    let steps = (options.duration / period).round() as usize;
    let mut log = SimLog { q_dim: dim, ..Default::default() };
    log.reserve(steps, n, nc);
    if let Some(c) = &options.contacts {
        log.n_obstacles = c.obstacles().len();
        log.obstacle_forces.reserve(steps * 2 * log.n_obstacles);
        log.contact_power.reserve(steps);
    }
    let mut saturated_since: Option<f64> = None;
    let hand_at = |t: f64, buf: &mut ([f64; 2], [f64; 2], [f64; 2])| -> Option<([f64; 2], [f64; 2])> {
        options.hand.as_ref().map(|hd| {
            hd.path.eval_into(t, &mut buf.0, &mut buf.1, &mut buf.2);
            (buf.0, buf.1)
        })
    };
    if let Some(i) = &options.interrupt {
        i.begin(steps as u64);
    }
    for step in 0..steps {
        if let Some(i) = &options.interrupt {
            crate::interrupt::check(Some(i), "simulation")?;
            i.advance(1);
        }
        let t = step as f64 * period;
        // measure at the current state
        if let Err(e) = plant.evaluate() {
            log.stopped = Some((t, format!("plant: {e}")));
            break;
        }
        let hand_now = hand_at(t, &mut hand_buf);
        let fe = environment_force(options, hand_now, plant.data(), plant.alpha_dot());
        if let Some(model) = &options.contacts {
            // the body contacts at this control instant (penetrating ones, with the law's forces)
            if let Err(e) = model.contacts_into(plant.data(), plant.alpha_dot(), 0.0, &mut contact_set) {
                log.stopped = Some((t, format!("contacts: {e}")));
                break;
            }
        }
        let sensed = match &options.force_sensor {
            ForceSensor::EndEffector => [fe[0], fe[1]],
            ForceSensor::Bodies(bodies) => contact_set.force_on_bodies(bodies),
            ForceSensor::Obstacle(k) => contact_set.force_of_obstacle(*k),
        };
        plant.motors(&mut theta, &mut theta_dot);
        if let Err(e) = sensors.measure(sensor_model, plant.data(), plant.alpha_dot(), &theta, sensed, &commands) {
            log.stopped = Some((t, format!("sensors: {e}")));
            break;
        }
        trajectory.eval_into(t, &mut q, &mut qd, &mut qdd);
        if sensors.alpha == plant.alpha() && sensors.alpha_dot == plant.alpha_dot() {
            // ideal joint sensors: the controller measures the plant's state, so the
            // plant's evaluation is its own (taken only when its model is the plant's robot)
            ctrl.adopt_evaluation(plant.data());
        }
        let m = Measurement { alpha: &sensors.alpha, alpha_dot: &sensors.alpha_dot, f_ext: Some(&sensors.force) };
        let r = Reference { q: &q, q_dot: &qd, q_ddot: &qdd, force: force_reference };
        match ctrl.step(&m, &r, period) {
            Ok(f) => commands.copy_from_slice(f),
            Err(e) => {
                log.stopped = Some((t, format!("controller: {e}")));
                break;
            }
        }
        if let Err(e) = plant.set_commands(&commands) {
            log.stopped = Some((t, format!("plant: {e}")));
            break;
        }
        let d = ctrl.diagnostics();
        let data = plant.data();
        log.t.push(t);
        log.alpha.extend_from_slice(plant.alpha());
        log.alpha_dot.extend_from_slice(plant.alpha_dot());
        log.alpha_measured.extend_from_slice(&sensors.alpha);
        log.alpha_dot_measured.extend_from_slice(&sensors.alpha_dot);
        log.ee.extend_from_slice(&[data.ee[0], data.ee[1], data.ee[2]]);
        log.q_d.extend_from_slice(&q);
        log.tensions.extend_from_slice(&commands);
        log.theta.extend_from_slice(&theta);
        log.f_ext.extend_from_slice(&fe[..2]);
        log.f_measured.extend_from_slice(&sensors.force);
        let sat = d.saturated.iter().any(|s| *s);
        log.saturated.push(sat);
        log.clamped.push(plant.clamped);
        log.in_contact.push(d.in_contact);
        log.lambda.push(d.lambda);
        log.min_cable.push(d.min_cable.map_or(-1, |c| c as i64));
        if step == 0 {
            log.w.reserve(steps * d.w.len());
            log.gamma.reserve(steps * d.gamma.len());
        }
        log.w.extend_from_slice(&d.w);
        log.gamma.extend_from_slice(&d.gamma);
        log.w_len.push(d.w.len() as u8);
        log.gamma_len.push(d.gamma.len() as u8);
        if let Some(model) = &options.contacts {
            let start = log.obstacle_forces.len();
            log.obstacle_forces.resize(start + 2 * log.n_obstacles, 0.0);
            contact_set.forces_per_obstacle(&mut log.obstacle_forces[start..]);
            log.contact_power.push(model.dissipated_power(&contact_set));
            log.contacts.extend_from_slice(&contact_set.points);
            log.contact_rows.extend(std::iter::repeat_n(step, contact_set.points.len()));
        }
        // plant: substeps over the control period with the commands held (zero-order hold)
        let mut failure = None;
        for sub in 0..options.substeps {
            let ts = t + sub as f64 * h;
            let hand_s = hand_at(ts, &mut hand_buf);
            let mut external = |data: &Data, v: &[f64]| environment_force(options, hand_s, data, v);
            if let Err(e) = plant.step(h, &mut external) {
                failure = Some(format!("plant: {e}"));
                break;
            }
            if sub == 0 {
                log.cable_tensions.extend_from_slice(plant.tensions());
                log.elongation.extend_from_slice(plant.elongation());
            }
            if let Some((i, a)) = plant.alpha().iter().enumerate().find(|(_, a)| !a.is_finite() || a.abs() > std::f64::consts::PI) {
                failure = Some(format!("joint {i} left the workspace (alpha = {a:.3} rad)"));
                break;
            }
        }
        if log.cable_tensions.len() < log.t.len() * nc {
            log.cable_tensions.extend_from_slice(plant.tensions());
            log.elongation.extend_from_slice(plant.elongation());
        }
        if let Some(reason) = failure {
            log.stopped = Some((t + period, reason));
            break;
        }
        if sat {
            let since = *saturated_since.get_or_insert(t);
            if let Some(limit) = options.max_saturated_time {
                if t + period - since > limit {
                    log.stopped =
                        Some((t + period, format!("tensions saturated at f_max for more than {limit} s (since t = {since:.3} s)")));
                    break;
                }
            }
        } else {
            saturated_since = None;
        }
    }
    log.square();
    Ok(log)
}
