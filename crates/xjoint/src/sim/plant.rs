//! The simulated robot (plant): rigid cables (seed 001 Eq. 1, seed 003 Eq.
//! 25, tensions = motor forces) or elastic cables with motor dynamics (seed
//! 003 §3.3 and §5.6: state alpha, alpha_dot, theta, theta_dot; Eqs. 27-30,
//! tension of Eq. 39 or 54), motor dry friction (Eq. 37), actuator saturation
//! at f_max and joint stops (an obstacle blocking a joint, seed 001 §5.3).
//!
//! Sign convention for the motors: theta > 0 winds the cable up (seed 003
//! Eq. 20: theta = -(R / r_d) (l_c - l_c0) for a rigid cable). Eq. 27 as
//! printed, x_c = l_c - l_c0 - (r_d/R) theta, contradicts Eq. 20 (it gives
//! theta = +(R/r_d)(l_c - l_c0) at zero elongation), so the elongation used
//! here is x_c = l_c - l_c0 + (r_d / R) theta: zero for a rigid cable with
//! Eq. 20, positive (tension) when the motor winds the cable up. Eq. 28 as
//! printed matches neither (it is the derivative of minus this x_c); with
//! this convention the x_c terms of Eqs. 28, 31, 32, 34, 35, 60 and 61 take
//! the opposite sign, e.g. Eq. 32 reads Z (f - f_fric - I_a (R/r_d)^2 x_c'').
//!
//! One RK4 step allocates nothing.

use nalgebra::DVector;

use crate::error::{all_finite, check_vector, Error, Result};
use crate::model::contact::{ContactModel, ContactSet};
use crate::model::friction::{dry_friction, MotorFrictionModel};
use crate::model::robot::Robot;
use crate::model::{joint_count, Data, Sliding};

/// Elastic cable parameters (seed 003 Eq. 54; lambda = 0 gives Eq. 39).
#[derive(Clone, Debug, PartialEq)]
pub struct ElasticCables {
    /// Stiffness k [N/m] per cable.
    pub k: Vec<f64>,
    /// Tension dependence lambda [1/m] per cable (stiffness k + lambda t_c).
    pub lambda: Vec<f64>,
    /// Damping c_a [N s/m] per cable.
    pub c_a: Vec<f64>,
}

impl ElasticCables {
    /// The parameters stored in the robot description (`[elasticity]`);
    /// `constant` drops lambda (Eq. 39 with the same k).
    pub fn from_robot(robot: &Robot, constant: bool) -> Result<Self> {
        let e = robot
            .elasticity()
            .ok_or_else(|| Error::input("plant.cables", format!("robot '{}' has no [elasticity] section", robot.name())))?;
        Ok(ElasticCables { k: e.k.clone(), lambda: if constant { vec![0.0; e.k.len()] } else { e.lambda.clone() }, c_a: e.c_a.clone() })
    }

    fn check(&self, nc: usize) -> Result<()> {
        for (name, v) in [("plant.k", &self.k), ("plant.lambda", &self.lambda), ("plant.c_a", &self.c_a)] {
            check_vector(name, v, nc)?;
            if let Some(x) = v.iter().find(|x| **x < 0.0) {
                return Err(Error::input(name, format!("must be >= 0, got {x}")));
            }
        }
        if let Some(j) = (0..nc).find(|j| self.k[*j] <= 0.0) {
            return Err(Error::input("plant.k", format!("cable {j}: stiffness must be > 0, got {}", self.k[j])));
        }
        Ok(())
    }

    /// Tension of cable j at elongation x and rate x_dot: t = (k + lambda t) x + c_a x_dot
    /// (seed 003 Eq. 54) solved for t, zero when slack (a cable cannot push).
    /// None when 1 - lambda x <= 0 (infinite tension).
    #[inline]
    pub fn tension(&self, j: usize, x: f64, x_dot: f64) -> Option<f64> {
        if x <= 0.0 {
            return Some(0.0);
        }
        let den = 1.0 - self.lambda[j] * x;
        if den <= 1e-6 {
            return None;
        }
        Some(((self.k[j] * x + self.c_a[j] * x_dot) / den).max(0.0))
    }
}

/// How the cables are modelled.
#[derive(Clone, Debug, PartialEq, Default)]
pub enum CableModel {
    /// Inextensible cables: the motor force is the cable tension (default).
    #[default]
    Rigid,
    /// Elastic cables between the motors and the robot.
    Elastic(ElasticCables),
}

/// A one-sided stop on a joint angle: a spring-damper that only pushes
/// (an obstacle, seed 001 §5.3). `lower` / `upper` may be infinite.
#[derive(Clone, Debug, PartialEq)]
pub struct JointStop {
    /// Index of the joint (0-based).
    pub joint: usize,
    /// Lowest free angle [rad]; the stop pushes below it.
    pub lower: f64,
    /// Highest free angle [rad]; the stop pushes above it.
    pub upper: f64,
    /// [N m/rad] and [N m s/rad].
    pub stiffness: f64,
    /// Damping of the stop [N m s/rad].
    pub damping: f64,
}

impl JointStop {
    /// The stop's torque on its joint at angle q and rate q_dot: a spring-damper beyond the
    /// free range that only pushes back (zero inside it).
    #[inline]
    pub fn torque(&self, q: f64, q_dot: f64) -> f64 {
        if q > self.upper {
            (-self.stiffness * (q - self.upper) - self.damping * q_dot).min(0.0)
        } else if q < self.lower {
            (self.stiffness * (self.lower - q) - self.damping * q_dot).max(0.0)
        } else {
            0.0
        }
    }
}

/// How the plant state is advanced over one plant step.
#[derive(Clone, Copy, Debug, PartialEq, Eq, Default)]
pub enum Integrator {
    /// Classical fourth-order Runge-Kutta: four model evaluations per step.
    #[default]
    Rk4,
    /// Semi-implicit Euler: the velocities from the accelerations
    /// at the start of the step, then the positions from the new velocities
    /// (as MuJoCo's default). One model evaluation per step, first order
    /// (not symplectic here: the velocities are not the canonical momenta
    /// M alpha_dot).
    SemiImplicitEuler,
}

impl Integrator {
    /// Parses "rk4" or "semi-implicit-euler" (the words of the scenario files).
    pub fn parse(word: &str) -> Result<Self> {
        match word {
            "rk4" => Ok(Integrator::Rk4),
            "semi-implicit-euler" => Ok(Integrator::SemiImplicitEuler),
            other => Err(Error::input("integrator", format!("expected \"rk4\" or \"semi-implicit-euler\", got \"{other}\""))),
        }
    }

    /// The integrator's name in messages.
    pub fn name(self) -> &'static str {
        match self {
            Integrator::Rk4 => "RK4",
            Integrator::SemiImplicitEuler => "semi-implicit Euler",
        }
    }

    /// Largest stable step for a mode with damping rate `rate` [1/s] and
    /// frequency `omega` [rad/s], with a margin. RK4: h rate < 2.78 and
    /// h omega < 2.83 (its stability region on the axes), 2.5 taken. Semi-implicit
    /// Euler on x'' + c x' + w^2 x = 0: the step matrix has determinant 1 - h c
    /// and trace 2 - h c - h^2 w^2, stable (Jury) for h c < 2 and
    /// h^2 w^2 + 2 h c < 4; 0.9 of the step at either axis (bound 0.81 * 4).
    pub fn stable_step(self, rate: f64, omega: f64) -> f64 {
        match self {
            Integrator::Rk4 => (2.5 / rate).min(2.5 / omega),
            Integrator::SemiImplicitEuler => {
                // the positive root of w^2 h^2 + 2 c h = bound, written without cancellation
                let (c, bound) = (rate, 0.81 * 4.0);
                let h = bound / (c + (c * c + bound * omega * omega).sqrt());
                h.min(0.9 * 2.0 / c)
            }
        }
    }
}

/// Plant settings.
#[derive(Clone, Debug, PartialEq, Default)]
pub struct PlantOptions {
    /// The integration method of a plant step.
    pub integrator: Integrator,
    /// Rigid or elastic cables.
    pub cables: CableModel,
    /// Motor dry friction f_s, c_s of the robot (seed 003 Eq. 37).
    pub motor_friction: bool,
    /// Actuator limit: commands are clamped to [0, f_max] (None: only to >= 0;
    /// the robot's own limit is `Robot::f_max`).
    pub f_max: Option<f64>,
    /// One-sided stops on joint angles (obstacles).
    pub joint_stops: Vec<JointStop>,
}

impl PlantOptions {
    /// Checks the options against `robot` (its joints, cables and motor inertia) and returns the
    /// elastic-cable parameters (None for rigid cables) and the actuator limit (infinite when
    /// none): errors on invalid elastic-cable parameters, elastic cables without motor inertia,
    /// an invalid joint stop or f_max <= 0. The planar and the spatial plants take them so.
    pub(crate) fn validate(&self, robot: &Robot) -> Result<(Option<ElasticCables>, f64)> {
        let (n, nc) = (robot.n_joints(), robot.n_cables());
        let elastic = match &self.cables {
            CableModel::Rigid => None,
            CableModel::Elastic(e) => {
                e.check(nc)?;
                if robot.motor_inertia() <= 0.0 {
                    return Err(Error::input(
                        "plant.cables",
                        "elastic cables need motor dynamics: the robot's actuation.motor_inertia must be > 0",
                    ));
                }
                Some(e.clone())
            }
        };
        for (s, stop) in self.joint_stops.iter().enumerate() {
            let field = format!("plant.joint_stops[{s}]");
            if stop.joint >= n {
                return Err(Error::input(&field, format!("joint {} does not exist ({n} joints, counted from 0)", stop.joint)));
            }
            if stop.lower.is_nan() || stop.upper.is_nan() || stop.lower >= stop.upper {
                return Err(Error::input(&field, format!("needs lower < upper, got {} and {}", stop.lower, stop.upper)));
            }
            if !(stop.stiffness > 0.0 && stop.stiffness.is_finite() && stop.damping >= 0.0 && stop.damping.is_finite()) {
                return Err(Error::input(&field, "stiffness must be > 0 and damping >= 0 (finite)"));
            }
        }
        let f_max = self.f_max.unwrap_or(f64::INFINITY);
        if f_max.is_nan() || f_max <= 0.0 {
            return Err(Error::input("plant.f_max", format!("must be > 0, got {f_max}")));
        }
        Ok((elastic, f_max))
    }
}

/// What the state derivative needs (immutable during a run).
#[derive(Clone, Debug)]
struct PlantModel {
    /// The model of the robot side: for elastic cables without the motor
    /// inertia (seed 003 Eq. 30 uses M_m), else the robot itself (Eq. 25).
    robot: Robot,
    options: PlantOptions,
    elastic: Option<ElasticCables>,
    n: usize,
    nc: usize,
    /// r_d / R [m/rad].
    ratio: f64,
    /// Motor inertia I_a of the original robot [kg m^2].
    motor_inertia: f64,
    /// Cable lengths at alpha = 0 (l_c0 of seed 003 Eq. 27).
    l0: Vec<f64>,
    /// Contacts of the bodies with obstacles (`model::contact`), when set.
    contacts: Option<ContactModel>,
}

/// External wrench [f_x, f_y, m_z] at the end effector from the evaluated
/// `Data` and the joint velocities (a wall, a hand). During rigid-cable
/// steps the `Data` holds the dynamics only: read the pose, J and the
/// velocities, not the cable lengths or bar-angle values (NaN there).
pub type External<'a> = dyn FnMut(&Data, &[f64]) -> [f64; 3] + 'a;

/// Buffers of one derivative evaluation.
#[derive(Clone, Debug)]
struct Eval {
    data: Data,
    /// `data` holds an evaluation at data.alpha, data.alpha_dot (the measurement at
    /// a control instant and the first plant step share it)...
    fresh: bool,
    /// ... with the cable lengths and bar-angle values (`Robot::evaluate`), not
    /// only the dynamics (`Robot::evaluate_for_control`).
    complete: bool,
    rhs: DVector<f64>,
    tensions: Vec<f64>,
    elongation: Vec<f64>,
    /// Z_mu of capstan friction (n x n_cables, column-major), when the cables have it.
    z_mu: Vec<f64>,
    /// The body contacts of the last derivative.
    contact: ContactSet,
}

impl Eval {
    /// Evaluates the model at (alpha, alpha_dot) unless `data` already holds that
    /// evaluation; `complete`: with the cable lengths and bar-angle values
    /// (elastic cables, motor angles and sensors need them; the rigid-cable
    /// dynamics does not).
    fn evaluate(&mut self, robot: &Robot, alpha: &[f64], alpha_dot: &[f64], complete: bool) -> Result<()> {
        let cached = self.fresh && (self.complete || !complete) && self.data.alpha == alpha && self.data.alpha_dot == alpha_dot;
        if !cached {
            self.fresh = false;
            if complete {
                robot.evaluate(&mut self.data, alpha, alpha_dot)?;
            } else {
                robot.evaluate_for_control(&mut self.data, alpha, alpha_dot)?;
            }
            (self.fresh, self.complete) = (true, complete);
        }
        Ok(())
    }
}

/// The friction force of motor j of `robot` at rate `rate` [rad/s at the motor] (the robot's
/// law, `model::friction`); with LuGre its bristle state is x[bristles + j], whose rate goes
/// into out[bristles + j]. The planar and the spatial plants call it.
#[inline]
pub(crate) fn motor_friction_force(robot: &Robot, j: usize, rate: f64, x: &[f64], out: &mut [f64], bristles: usize) -> f64 {
    let friction = robot.motor_friction();
    let (f_s, c_s) = (robot.f_s()[j], robot.c_s());
    if friction.model == MotorFrictionModel::Atan {
        return dry_friction(f_s, c_s, rate);
    }
    let lugre = friction.states(robot.n_cables()) > 0;
    let z = if lugre { x[bristles + j] } else { 0.0 };
    let (force, z_dot) = friction.force(j, f_s, c_s, rate, z);
    if lugre {
        out[bristles + j] = z_dot;
    }
    force
}

impl PlantModel {
    /// Time derivative of the state `x` with the motor commands held.
    fn derivative(&self, e: &mut Eval, commands: &[f64], x: &[f64], external: &mut External, out: &mut [f64]) -> Result<[f64; 3]> {
        with_joint_count!(self.n, N => self.derivative_sized::<N>(e, commands, x, external, out))
    }

    fn derivative_sized<const N: usize>(
        &self,
        e: &mut Eval,
        commands: &[f64],
        x: &[f64],
        external: &mut External,
        out: &mut [f64],
    ) -> Result<[f64; 3]> {
        let (n, nc) = (joint_count::<N>(self.n), self.nc);
        let (a, v) = (&x[..n], &x[n..2 * n]);
        e.evaluate(&self.robot, a, v, self.elastic.is_some())?;
        let data = &mut e.data;
        // factor M first: its chain of divisions (one per column) then overlaps
        // with the independent work on the right-hand side below
        data.factor_mass()?;
        let fe = external(data, v);
        let friction = self.robot.motor_friction();
        // LuGre's bristle deflections, after the other states
        let bristles = x.len() - friction.states(nc);
        out[bristles..].fill(0.0); // held when the plant runs without motor friction
        match &self.elastic {
            None => {
                for j in 0..nc {
                    let mut f = commands[j];
                    if self.options.motor_friction {
                        // rigid cable: theta_dot = (R/r_d) Z^T alpha_dot (Eq. 21); f - f_friction (Eq. 32, x_c = 0)
                        let mut zv = 0.0;
                        for i in 0..n {
                            zv += data.z[(i, j)] * v[i];
                        }
                        f -= motor_friction_force(&self.robot, j, zv / self.ratio, x, out, bristles);
                    }
                    // a cable pulls only: friction larger than the command leaves it slack
                    e.tensions[j] = f.max(0.0);
                    e.elongation[j] = 0.0;
                }
            }
            Some(el) => {
                let (theta, theta_dot) = (&x[2 * n..2 * n + nc], &x[2 * n + nc..2 * n + 2 * nc]);
                for j in 0..nc {
                    let mut zv = 0.0;
                    for i in 0..n {
                        zv += data.z[(i, j)] * v[i];
                    }
                    // elongation and its rate (Eq. 27 with the sign of Eq. 20, module doc)
                    let xc = data.lengths[j] - self.l0[j] + self.ratio * theta[j];
                    let xc_dot = -zv + self.ratio * theta_dot[j];
                    let t = el.tension(j, xc, xc_dot).ok_or_else(|| {
                        Error::numerical(
                            "cable tension",
                            format!("cable {j}: elongation {xc:.4e} m reached 1/lambda (seed 003 Eq. 54 has no finite tension)"),
                        )
                    })?;
                    e.tensions[j] = t;
                    e.elongation[j] = xc;
                    let mut f = commands[j];
                    if self.options.motor_friction {
                        f -= motor_friction_force(&self.robot, j, theta_dot[j], x, out, bristles);
                    }
                    // motor: I_a theta_ddot = (r_d/R) (f - t_c - f_friction) (Eq. 29)
                    out[2 * n + j] = theta_dot[j];
                    out[2 * n + nc + j] = self.ratio * (f - t) / self.motor_inertia;
                }
            }
        }
        // robot: M alpha_ddot + d = Z t_c + J^T f_e + stops (Eq. 30, or Eq. 25 for rigid cables);
        // with capstan friction on the pulleys Z_mu t_c (model::capstan)
        // column-major: Z n x nc, J 3 x n; slices of the known length n
        let z = if self.robot.has_capstan() {
            self.robot.capstan_transmission_into(&mut e.z_mu, data.z.as_slice(), a, v, Sliding::Velocity)?;
            &e.z_mu[..]
        } else {
            data.z.as_slice()
        };
        let (jac, bias) = (&data.jacobian.as_slice()[..3 * n], &data.bias.as_slice()[..n]);
        let rhs = &mut e.rhs.as_mut_slice()[..n];
        for i in 0..n {
            rhs[i] = -bias[i] + jac[3 * i] * fe[0] + jac[3 * i + 1] * fe[1] + jac[3 * i + 2] * fe[2];
        }
        for (z_j, &t) in z.chunks_exact(n).zip(e.tensions.iter()) {
            let z_j = &z_j[..n];
            for i in 0..n {
                rhs[i] += z_j[i] * t;
            }
        }
        for stop in &self.options.joint_stops {
            e.rhs[stop.joint] += stop.torque(a[stop.joint], v[stop.joint]);
        }
        if let Some(contacts) = &self.contacts {
            // contact forces on any body: J_c^T (f_n n + f_t t) (model::contact)
            contacts.contacts_into(data, v, 0.0, &mut e.contact)?;
            ContactModel::add_torques(&e.contact, &mut e.rhs.as_mut_slice()[..n]);
        }
        data.solve_factored_vector(&mut e.rhs)?;
        out[..n].copy_from_slice(v);
        out[n..2 * n].copy_from_slice(&e.rhs.as_slice()[..n]);
        if !all_finite(out) {
            return Err(Error::numerical("plant state derivative", "non-finite value"));
        }
        Ok(fe)
    }
}

/// The simulated robot: state, model and buffers.
#[derive(Clone, Debug)]
pub struct Plant {
    model: PlantModel,
    eval: Eval,
    f_max: f64,
    /// State [alpha, alpha_dot, (theta, theta_dot), (z)]: the motors of elastic cables, LuGre's bristles.
    x: Vec<f64>,
    k: [Vec<f64>; 4],
    stage: Vec<f64>,
    commands: Vec<f64>,
    /// Cable tensions and elongations at the start of the last step.
    tensions: Vec<f64>,
    elongation: Vec<f64>,
    /// Some command was clamped at the last `set_commands`.
    pub clamped: bool,
    /// The body contacts at the start of the last step.
    contacts_at_start: ContactSet,
    /// Plant substeps the last step took (more than one with body contacts in motion).
    substeps: usize,
}

impl Plant {
    /// The plant of `robot` with `options`, its state zero (alpha = 0, at rest) until [`Plant::set_rest`];
    /// errors on invalid elastic-cable parameters, elastic cables without motor inertia, an
    /// invalid joint stop or f_max <= 0.
    pub fn new(robot: &Robot, options: PlantOptions) -> Result<Self> {
        let (n, nc) = (robot.n_joints(), robot.n_cables());
        let (elastic, f_max) = options.validate(robot)?;
        let model_robot = if elastic.is_some() {
            let mut spec = robot.spec().clone();
            spec.actuation.motor_inertia = 0.0;
            Robot::from_spec(spec)?
        } else {
            robot.clone()
        };
        // [alpha, alpha_dot], the motors [theta, theta_dot] of elastic cables, LuGre's bristles
        let len = if elastic.is_some() { 2 * n + 2 * nc } else { 2 * n } + robot.motor_friction().states(nc);
        let model = PlantModel {
            n,
            nc,
            ratio: robot.drum_radius() / robot.gear_ratio(),
            motor_inertia: robot.motor_inertia(),
            l0: robot.lengths_at_zero.clone(),
            robot: model_robot,
            options,
            elastic,
            contacts: None,
        };
        Ok(Plant {
            eval: Eval {
                data: model.robot.create_data(),
                fresh: false,
                complete: false,
                rhs: DVector::zeros(n),
                tensions: vec![0.0; nc],
                elongation: vec![0.0; nc],
                z_mu: vec![0.0; n * nc],
                contact: ContactSet::default(),
            },
            model,
            f_max,
            x: vec![0.0; len],
            k: [vec![0.0; len], vec![0.0; len], vec![0.0; len], vec![0.0; len]],
            stage: vec![0.0; len],
            commands: vec![0.0; nc],
            tensions: vec![0.0; nc],
            elongation: vec![0.0; nc],
            clamped: false,
            contacts_at_start: ContactSet::default(),
            substeps: 1,
        })
    }

    /// The robot the plant integrates (for elastic cables, without the motor
    /// inertia, which the motor states carry).
    pub fn model_robot(&self) -> &Robot {
        &self.model.robot
    }

    /// True for elastic cables (motor states in the plant state).
    pub fn is_elastic(&self) -> bool {
        self.model.elastic.is_some()
    }

    /// Sets the robot at rest at alpha0; for elastic cables the motors are
    /// placed so that every elongation is zero (seed 003 Eq. 20).
    pub fn set_rest(&mut self, alpha0: &[f64]) -> Result<()> {
        let (n, nc) = (self.model.n, self.model.nc);
        check_vector("alpha0", alpha0, n)?;
        self.x.fill(0.0);
        self.x[..n].copy_from_slice(alpha0);
        self.evaluate()?;
        if self.model.elastic.is_some() {
            for j in 0..nc {
                self.x[2 * n + j] = -(self.eval.data.lengths[j] - self.model.l0[j]) / self.model.ratio;
            }
        }
        self.elongation.fill(0.0);
        self.tensions.fill(0.0);
        Ok(())
    }

    /// Sets the joint angles and rates of a rigid-cable plant, as the sampled
    /// linearisation does at the start of each control period. Elastic cables
    /// refuse it: their motor states would be left undefined.
    pub fn set_joint_state(&mut self, alpha: &[f64], alpha_dot: &[f64]) -> Result<()> {
        let n = self.model.n;
        if self.model.elastic.is_some() {
            return Err(Error::input("plant", "set_joint_state needs rigid cables (the motor states of elastic cables are not given)"));
        }
        check_vector("alpha", alpha, n)?;
        check_vector("alpha_dot", alpha_dot, n)?;
        self.x[..n].copy_from_slice(alpha);
        self.x[n..2 * n].copy_from_slice(alpha_dot);
        Ok(())
    }

    /// For elastic cables, an upper bound of the fast rates of the robot side
    /// at the current pose: the largest eigenvalues (lambda_max(M_m^-1 Z C_a Z^T),
    /// sqrt(lambda_max(M_m^-1 Z K Z^T))) [1/s, rad/s]. Eq. 54 stiffens a cable
    /// under tension: t = (k x + c_a x') / (1 - lambda x) with 1 - lambda x =
    /// k / (k + lambda t), so its damping is c_a (1 + lambda t / k) and its
    /// stiffness k (1 + lambda t / k)^2; both are taken at the largest tension
    /// (the plant's f_max, else the robot's). [`Integrator::stable_step`] gives
    /// the step these rates allow. None for rigid cables.
    pub fn fast_rates(&mut self) -> Result<Option<(f64, f64)>> {
        if self.model.elastic.is_none() {
            return Ok(None);
        }
        self.evaluate()?;
        let e = self.model.elastic.as_ref().expect("checked above");
        let (n, nc) = (self.model.n, self.model.nc);
        let t_max = if self.f_max.is_finite() { Some(self.f_max) } else { self.model.robot.f_max() };
        let stiffening: Vec<f64> = (0..nc).map(|j| 1.0 + e.lambda[j] * t_max.unwrap_or(0.0) / e.k[j]).collect();
        let damping: Vec<f64> = (0..nc).map(|j| e.c_a[j] * stiffening[j]).collect();
        let stiffness: Vec<f64> = (0..nc).map(|j| e.k[j] * stiffening[j] * stiffening[j]).collect();
        let data = &mut self.eval.data;
        data.factor_mass()?;
        let mut out = [0.0; 2];
        for (slot, coef) in [(0, &damping), (1, &stiffness)] {
            let mut c = nalgebra::DMatrix::zeros(n, n);
            for i in 0..n {
                for k in 0..n {
                    c[(i, k)] = (0..nc).map(|j| data.z[(i, j)] * coef[j] * data.z[(k, j)]).sum::<f64>();
                }
            }
            data.solve_factored_matrix(&mut c)?;
            // M^-1 Z C Z^T is similar to a symmetric positive semi-definite matrix: real eigenvalues
            out[slot] = c.complex_eigenvalues().iter().map(|v| v.norm()).fold(0.0, f64::max);
        }
        Ok(Some((out[0], out[1].max(0.0).sqrt())))
    }

    /// An upper bound of the damping rate [1/s] that the motors' static friction law puts
    /// on the plant through its steepest slope c_j ([`MotorFriction::max_slope`], the
    /// Stribeck law's g(0) / v_eps at rest): with elastic cables on each motor,
    /// (r_d / R) c_j / I_a; with rigid cables on the robot at the current pose,
    /// lambda_max(M^-1 Z diag(c_j R / r_d) Z^T) (theta_dot = (R / r_d) Z^T alpha_dot).
    /// [`Integrator::stable_step`] gives the step it allows. None without motor friction
    /// or with LuGre (its bristles are a state).
    ///
    /// [`MotorFriction::max_slope`]: crate::model::friction::MotorFriction::max_slope
    pub fn motor_friction_rate(&mut self) -> Result<Option<f64>> {
        if !self.model.options.motor_friction {
            return Ok(None);
        }
        let robot = &self.model.robot;
        let friction = robot.motor_friction();
        let (n, nc, ratio) = (self.model.n, self.model.nc, self.model.ratio);
        let mut slope = vec![0.0; nc];
        for (j, c) in slope.iter_mut().enumerate() {
            match friction.max_slope(j, robot.f_s()[j], robot.c_s()) {
                Some(v) => *c = v,
                None => return Ok(None),
            }
        }
        if self.model.elastic.is_some() {
            return Ok(Some(slope.iter().map(|c| ratio * c / self.model.motor_inertia).fold(0.0, f64::max)));
        }
        self.evaluate()?;
        let data = &mut self.eval.data;
        data.factor_mass()?;
        let mut c = nalgebra::DMatrix::zeros(n, n);
        for i in 0..n {
            for k in 0..n {
                c[(i, k)] = (0..nc).map(|j| data.z[(i, j)] * slope[j] / ratio * data.z[(k, j)]).sum::<f64>();
            }
        }
        data.solve_factored_matrix(&mut c)?;
        // M^-1 Z C Z^T is similar to a symmetric positive semi-definite matrix: real eigenvalues
        Ok(Some(c.complex_eigenvalues().iter().map(|v| v.norm()).fold(0.0, f64::max)))
    }

    /// Joint angles [rad].
    pub fn alpha(&self) -> &[f64] {
        &self.x[..self.model.n]
    }
    /// Joint velocities [rad/s].
    pub fn alpha_dot(&self) -> &[f64] {
        &self.x[self.model.n..2 * self.model.n]
    }
    /// The whole state [alpha, alpha_dot, (theta, theta_dot), (z)]: the motors of elastic
    /// cables, LuGre's bristle deflections.
    pub fn state(&self) -> &[f64] {
        &self.x
    }
    /// Cable tensions at the start of the last step (rigid: the clamped commands less friction).
    pub fn tensions(&self) -> &[f64] {
        &self.tensions
    }
    /// Cable elongations x_c at the start of the last step (zero for rigid cables).
    pub fn elongation(&self) -> &[f64] {
        &self.elongation
    }
    /// The `Data` of the last evaluation: complete after [`Plant::evaluate`];
    /// after a rigid-cable [`Plant::step`] its cable lengths and bar-angle
    /// values are not evaluated (NaN), as the rigid dynamics does not use them.
    pub fn data(&self) -> &Data {
        &self.eval.data
    }

    /// Motor angles and velocities [rad, rad/s]; for rigid cables from seed
    /// 003 Eqs. 20-21 at the last evaluation: call [`Plant::evaluate`] first
    /// (after a rigid-cable step the lengths are not evaluated and theta is NaN).
    pub fn motors(&self, theta: &mut [f64], theta_dot: &mut [f64]) {
        let (n, nc, ratio) = (self.model.n, self.model.nc, self.model.ratio);
        if self.model.elastic.is_some() {
            theta.copy_from_slice(&self.x[2 * n..2 * n + nc]);
            theta_dot.copy_from_slice(&self.x[2 * n + nc..2 * n + 2 * nc]);
        } else {
            let data = &self.eval.data;
            for j in 0..nc {
                theta[j] = -(data.lengths[j] - self.model.l0[j]) / ratio;
                let mut v = 0.0;
                for i in 0..n {
                    v += data.z[(i, j)] * self.x[n + i];
                }
                theta_dot[j] = v / ratio;
            }
        }
    }

    /// Evaluates the model at the current state into its `Data`.
    pub fn evaluate(&mut self) -> Result<()> {
        let n = self.model.n;
        self.eval.evaluate(&self.model.robot, &self.x[..n], &self.x[n..2 * n], true)
    }

    /// Holds new motor commands, clamped to [0, f_max] (actuator saturation).
    pub fn set_commands(&mut self, commands: &[f64]) -> Result<()> {
        check_vector("tensions", commands, self.model.nc)?;
        self.clamped = false;
        for (c, f) in self.commands.iter_mut().zip(commands) {
            let v = f.clamp(0.0, self.f_max);
            self.clamped |= v != *f;
            *c = v;
        }
        Ok(())
    }

    /// Motor commands held [N], after clamping.
    pub fn commands(&self) -> &[f64] {
        &self.commands
    }

    /// Contacts of the robot's bodies with obstacles (`model::contact`), or none.
    /// With contacts, [`Plant::step`] splits its step so that no body point moves
    /// more than a fifth of the thinnest obstacle-plus-body thickness, and the
    /// stiffest touching contact's spring-damper stays well inside the
    /// integrator's stability region ([`Plant::contact_substeps`]).
    pub fn set_contacts(&mut self, contacts: Option<ContactModel>) -> Result<()> {
        if let Some(c) = &contacts {
            if c.n_joints() != self.model.n {
                return Err(Error::input(
                    "contacts",
                    format!("the contact model is for {} joints, the plant has {}", c.n_joints(), self.model.n),
                ));
            }
            self.eval.contact = c.create_set();
            self.contacts_at_start = c.create_set();
        }
        self.model.contacts = contacts;
        self.eval.fresh = false;
        Ok(())
    }

    /// The contact model, if set.
    pub fn contact_model(&self) -> Option<&ContactModel> {
        self.model.contacts.as_ref()
    }

    /// The body contacts (penetrating ones, with their forces) at the start of the last step.
    pub fn contacts(&self) -> &ContactSet {
        &self.contacts_at_start
    }

    /// Substeps the last [`Plant::step`] took.
    pub fn last_substeps(&self) -> usize {
        self.substeps
    }

    /// The number of substeps a step of length h takes with body contacts: the
    /// larger of (i) the travel bound, the fastest body point's speed bound times h
    /// over a fifth of the thinnest obstacle-plus-body radius (so that a body cannot
    /// cross a thin obstacle between two force evaluations), and (ii) the contact
    /// bound, h over the stable step of the stiffest contact within the travel of one
    /// step ([`Integrator::stable_step`] halved) for the frequency sqrt(k w_n) and the
    /// rate c w_n + mu f_n w_t / v_eps (the regularised friction is a viscous damping
    /// mu f_n / v_eps at low sliding speed), with w_n, w_t the inverse masses
    /// b M^-1 b^T along the normal and the tangent and f_n the force the contact may
    /// reach within one substep (its penetration grown by the fastest point's travel in it). [`Plant::step`]
    /// takes the count again before each substep. Allocates nothing.
    pub fn contact_substeps(&mut self, h: f64) -> Result<usize> {
        let n = self.model.n;
        let Some(contacts) = &self.model.contacts else { return Ok(1) };
        self.eval.evaluate(&self.model.robot, &self.x[..n], &self.x[n..2 * n], false)?;
        let data = &mut self.eval.data;
        let v = &self.x[n..2 * n];
        let speed = contacts.max_point_speed(data, v);
        let travel = 0.2 * contacts.thinnest();
        let mut count = (h * speed / travel).ceil().max(1.0);
        // how much deeper a contact may get within one such substep (at most `travel`)
        let reach = speed * h / count;
        // the contacts a body may reach within this step
        contacts.contacts_into(data, v, speed * h + 1e-9, &mut self.eval.contact)?;
        if !self.eval.contact.points.is_empty() {
            data.factor_mass()?;
            let p = contacts.params();
            let (mut rate, mut omega): (f64, f64) = (0.0, 0.0);
            let set = &self.eval.contact;
            for i in 0..set.points.len() {
                let c = &set.points[i];
                // inverse masses along the normal and the tangent: w = b M^-1 b^T
                let (jx, jy) = set.jacobian(i);
                let t = [-c.normal[1], c.normal[0]];
                let mut w = [0.0; 2];
                for (slot, dir) in [(0, c.normal), (1, t)] {
                    let b = &mut self.eval.rhs.as_mut_slice()[..n];
                    for j in 0..n {
                        b[j] = dir[0] * jx[j] + dir[1] * jy[j];
                    }
                    data.solve_factored_vector(&mut self.eval.rhs)?;
                    w[slot] = (0..n).map(|j| (dir[0] * jx[j] + dir[1] * jy[j]) * self.eval.rhs[j]).sum();
                }
                // the normal force this step may reach, and the regularised friction's
                // viscous slope mu f_n / v_eps (the stiffest term when sliding slowly)
                let f_n = p.stiffness * ((-c.gap).max(0.0) + reach) + p.damping * c.normal_velocity.abs();
                rate = rate.max(p.damping * w[0] + p.friction * f_n / p.slip_velocity * w[1]);
                omega = omega.max((p.stiffness * w[0]).sqrt());
            }
            if rate > 0.0 || omega > 0.0 {
                let stable = 0.5 * self.model.options.integrator.stable_step(rate, omega);
                count = count.max((h / stable).ceil());
            }
        }
        if !(count <= crate::sim::MAX_SUBSTEPS as f64) {
            return Err(Error::numerical(
                "contact substeps",
                format!("a step of {h:e} s needs {count:e} substeps (body speed {speed:.3e} m/s), more than {}", crate::sim::MAX_SUBSTEPS),
            ));
        }
        self.eval.fresh = false; // the contact buffers were used at another margin
        Ok(count as usize)
    }

    /// One step of length h with the commands held, by the integrator of the
    /// options; returns the external wrench at the start of the step. With
    /// body contacts the step is split as [`Plant::contact_substeps`] says.
    /// Allocates nothing.
    pub fn step(&mut self, h: f64, external: &mut External) -> Result<[f64; 3]> {
        if self.model.contacts.is_none() {
            return self.step_once(h, external, false);
        }
        // the substep count is taken again before each substep (the contacts deepen within a step)
        let (mut remaining, mut taken, mut fe) = (h, 0, [0.0; 3]);
        loop {
            let count = self.contact_substeps(remaining)?;
            let dt = remaining / count as f64;
            let f = self.step_once(dt, external, taken == 0)?;
            if taken == 0 {
                fe = f;
            }
            taken += 1;
            if count == 1 {
                break;
            }
            remaining -= dt;
            if taken >= crate::sim::MAX_SUBSTEPS {
                return Err(Error::numerical(
                    "contact substeps",
                    format!("a step of {h:e} s took more than {} substeps", crate::sim::MAX_SUBSTEPS),
                ));
            }
        }
        self.substeps = taken;
        Ok(fe)
    }

    /// One integrator step; `record`: keep the body contacts at its start.
    fn step_once(&mut self, h: f64, external: &mut External, record: bool) -> Result<[f64; 3]> {
        let len = self.x.len();
        let (n, nc) = (self.model.n, self.model.nc);
        let Plant { model, eval, x, k, stage, commands, tensions, elongation, contacts_at_start, .. } = self;
        let [k0, k1, k2, k3] = k;
        let fe = model.derivative(eval, commands, x, external, k0)?;
        if record {
            contacts_at_start.copy_from(&eval.contact);
        }
        tensions.copy_from_slice(&eval.tensions);
        elongation.copy_from_slice(&eval.elongation);
        if model.options.integrator == Integrator::SemiImplicitEuler {
            // velocities first, then positions with the new velocities:
            // [alpha | alpha_dot] and, for elastic cables, [theta | theta_dot]
            let motors = if model.elastic.is_some() { nc } else { 0 };
            for (pos, vel, count) in [(0, n, n), (2 * n, 2 * n + nc, motors)] {
                for i in 0..count {
                    x[vel + i] += h * k0[vel + i];
                    x[pos + i] += h * x[vel + i];
                }
            }
            // LuGre's bristles: explicit Euler
            for i in 2 * n + 2 * motors..len {
                x[i] += h * k0[i];
            }
            return Ok(fe);
        }
        for i in 0..len {
            stage[i] = x[i] + 0.5 * h * k0[i];
        }
        model.derivative(eval, commands, stage, external, k1)?;
        for i in 0..len {
            stage[i] = x[i] + 0.5 * h * k1[i];
        }
        model.derivative(eval, commands, stage, external, k2)?;
        for i in 0..len {
            stage[i] = x[i] + h * k2[i];
        }
        model.derivative(eval, commands, stage, external, k3)?;
        for i in 0..len {
            x[i] += h / 6.0 * (k0[i] + 2.0 * k1[i] + 2.0 * k2[i] + k3[i]);
        }
        Ok(fe)
    }
}
