//! Controllers: task-space CTC (seed 001 Eqs. 10-11), PCTC (seed 001 Eqs.
//! 30-32), PHFMC (seed 000 Eqs. 7-12), admittance on PCTC (seed 000 Eqs.
//! 32-35), joint-space CTC of the 3-X robot (seed 003 Eqs. 59-66) and the
//! contact supervisor (seed 000 §V-B).
//!
//! Every law has an internal state with an explicit time derivative (PID
//! integrals, the admittance reference) and an output that is an explicit
//! function of that state, the measurement and the reference:
//! `state_derivative` and `output` are what the stability analysis
//! linearises; `step` integrates the state over one control period and
//! returns the output, allocating nothing.

use nalgebra::{DMatrix, DVector};

use crate::error::{check_vector, Error, Result};
use crate::math::{ldlt_in_place, ldlt_solve};
use crate::model::{Data, Outputs, Robot, Wrench};

/// PID gains, one value per controlled coordinate.
#[derive(Clone, Debug, PartialEq)]
pub struct Gains {
    /// Proportional gains K_p [1/s^2].
    pub kp: Vec<f64>,
    /// Derivative gains K_d [1/s].
    pub kd: Vec<f64>,
    /// Integral gains K_i [1/s^3].
    pub ki: Vec<f64>,
}

impl Gains {
    /// K_p = 3 w^2, K_d = 3 w, K_i = w^3 (seed 001 §3.1, seed 003 §6.1): a triple pole at -w.
    pub fn from_omega(omega: f64, dim: usize) -> Self {
        Gains { kp: vec![3.0 * omega * omega; dim], kd: vec![3.0 * omega; dim], ki: vec![omega.powi(3); dim] }
    }

    /// The PID law of every controller, for coordinate `k`: the corrected
    /// acceleration w = q_ddot_d + K_p e + K_d e_dot + K_i integral(e)
    /// (seed 001 Eq. 10, seed 000 Eq. 9, seed 003 Eq. 59).
    #[inline(always)]
    pub fn corrected_acceleration(&self, k: usize, q_ddot_d: f64, e: f64, e_dot: f64, integral: f64) -> f64 {
        q_ddot_d + self.kp[k] * e + self.kd[k] * e_dot + self.ki[k] * integral
    }

    /// Each gain vector has `dim` finite values (the error names `gains.kp`, ...).
    pub(crate) fn check(&self, dim: usize) -> Result<()> {
        for (name, v) in [("kp", &self.kp), ("kd", &self.kd), ("ki", &self.ki)] {
            check_vector(&format!("gains.{name}"), v, dim)?;
        }
        Ok(())
    }
}

/// What the controller measures.
#[derive(Clone, Copy, Debug)]
pub struct Measurement<'a> {
    /// Measured joint angles [rad].
    pub alpha: &'a [f64],
    /// Measured joint velocities [rad/s].
    pub alpha_dot: &'a [f64],
    /// Force applied on the robot at the end effector, [f_x, f_y] (or with m_z),
    /// as measured by the sensor in the base frame.
    pub f_ext: Option<&'a [f64]>,
}

impl Measurement<'_> {
    /// The measured force along end-effector coordinate `row` (0: x, 1: y, 2:
    /// gamma), zero without a force sensor.
    #[inline]
    pub fn force(&self, row: usize) -> f64 {
        Wrench::component_of(self.f_ext, row)
    }

    /// The measured wrench [f_x, f_y, m_z], zero without a force sensor.
    #[inline]
    pub fn wrench(&self) -> [f64; 3] {
        [self.force(0), self.force(1), self.force(2)]
    }
}

/// What the controller should follow: positions, velocities and
/// accelerations of the controlled coordinates (joint angles for the joint
/// CTC), and for force control the desired forces.
#[derive(Clone, Copy, Debug)]
pub struct Reference<'a> {
    /// Desired positions of the controlled coordinates (x, y [m], gamma or joint angles [rad]).
    pub q: &'a [f64],
    /// Desired velocities of the controlled coordinates [m/s or rad/s].
    pub q_dot: &'a [f64],
    /// Desired accelerations of the controlled coordinates [m/s^2 or rad/s^2].
    pub q_ddot: &'a [f64],
    /// PHFMC: desired force on each force-controlled coordinate [N] (force on the robot).
    pub force: Option<&'a [f64]>,
}

/// What a step computed, for the caller to inspect or log.
#[derive(Clone, Debug, PartialEq)]
pub struct Diagnostics {
    /// Cable tensions returned [N].
    pub tensions: Vec<f64>,
    /// The torque vector given to the tension distribution (dimension of its equations).
    pub gamma: Vec<f64>,
    /// Corrected acceleration w of the controlled coordinates.
    pub w: Vec<f64>,
    /// Internal tension lambda_F along the null vector.
    pub lambda: f64,
    /// The cable at its lower bound.
    pub min_cable: Option<usize>,
    /// Cables clamped at f_max.
    pub saturated: Vec<bool>,
    /// Contact supervisor: true while the PHFMC is active.
    pub in_contact: bool,
}

impl Diagnostics {
    fn new(nc: usize, n_gamma: usize, n_w: usize) -> Self {
        Diagnostics {
            tensions: vec![0.0; nc],
            gamma: vec![0.0; n_gamma],
            w: vec![0.0; n_w],
            lambda: 0.0,
            min_cable: None,
            saturated: vec![false; nc],
            in_contact: false,
        }
    }
}

/// A boxed copy of a controller (one per thread in parallel maps), for every
/// `Clone` law.
pub trait BoxedClone {
    /// A boxed copy of this controller, its state included.
    fn boxed_clone(&self) -> Box<dyn Controller + Send + Sync>;
}

impl<T: Controller + Clone + Send + Sync + 'static> BoxedClone for T {
    fn boxed_clone(&self) -> Box<dyn Controller + Send + Sync> {
        Box::new(self.clone())
    }
}

/// The interface of every controller.
pub trait Controller: BoxedClone {
    /// Size of the internal state.
    fn n_state(&self) -> usize;
    /// The internal state (`n_state` values).
    fn state(&self) -> &[f64];
    /// Sets the internal state; errors unless `state` has `n_state` finite values.
    fn set_state(&mut self, state: &[f64]) -> Result<()>;
    /// Zero integrators; the admittance reference restarts at the next reference.
    fn reset(&mut self);
    /// Continuous-time derivative of the state.
    fn state_derivative(&mut self, m: &Measurement, r: &Reference, out: &mut [f64]) -> Result<()>;
    /// Tensions from the current state, the measurement and the reference.
    fn output(&mut self, m: &Measurement, r: &Reference) -> Result<&[f64]>;
    /// One control period: integrate the state over dt, then return the output.
    fn step(&mut self, m: &Measurement, r: &Reference, dt: f64) -> Result<&[f64]>;
    /// What the last output computed.
    fn diagnostics(&self) -> &Diagnostics;
    /// The robot model the law was made for (its own model, which may differ
    /// from the plant's in its parameters, not in its sizes).
    fn model(&self) -> &Robot;
    /// Size of the reference: the controlled coordinates, or the joints for a joint-space law.
    fn reference_dim(&self) -> usize;
    /// The internal state at rest at `m` with zero tracking error, into `out`:
    /// zero integrals; the admittance reference at the measured position.
    fn rest_state(&mut self, m: &Measurement, out: &mut [f64]) -> Result<()> {
        let _ = m;
        check_vector("rest state (output)", out, self.n_state())?;
        out.fill(0.0);
        Ok(())
    }
    /// For task-space CTC / PCTC: the law, its coordinates and gains (the
    /// closed-form linearisation of [`crate::analysis::linearize_task_law`]).
    fn task_law(&self) -> Option<(TaskLaw, Outputs, &Gains)> {
        None
    }
    /// Whether the closed loop of this law can be linearised (it can, unless
    /// it hides a discrete mode that the state does not carry).
    fn check_linearizable(&self) -> Result<()> {
        Ok(())
    }
    /// Takes `data`, an evaluation of the law's own robot model, so that a next
    /// measurement at its joint angles and velocities is not evaluated again
    /// (the stability maps share their evaluation this way; any other
    /// measurement is evaluated as usual). False, with nothing taken, for a
    /// `Data` of another robot or a law that does not take one (the
    /// task-space laws do: [`TaskController`], [`Phfmc`], [`Admittance`] and
    /// [`ContactSupervisor`]; the joint-space CTC does not).
    fn adopt_evaluation(&mut self, data: &Data) -> bool {
        let _ = data;
        false
    }
}

/// The state accessors of a law whose whole state is one vector field
/// (PID or PI integrals), shared by the `Controller` impls below.
macro_rules! vector_state {
    ($field:ident) => {
        fn n_state(&self) -> usize {
            self.$field.len()
        }
        fn state(&self) -> &[f64] {
            &self.$field
        }
        fn set_state(&mut self, state: &[f64]) -> Result<()> {
            check_vector("controller state", state, self.$field.len())?;
            self.$field.copy_from_slice(state);
            Ok(())
        }
        fn reset(&mut self) {
            self.$field.fill(0.0);
        }
    };
}

/// The controllers by name: one name per law, the same in Rust, Python
/// (`xjoint.TaskCtc`, ...), scenario files (`[controller] kind`) and the CLI.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub enum ControllerKind {
    /// Task-space computed torque control (seed 001 Eqs. 10-11): [`TaskController`] with [`TaskLaw::Ctc`].
    TaskCtc,
    /// Pseudo computed torque control (seed 001 Eqs. 30-32): [`TaskController`] with [`TaskLaw::Pctc`].
    Pctc,
    /// Pseudo hybrid force/motion control (seed 000 Eqs. 7-12): [`Phfmc`].
    Phfmc,
    /// Admittance control on PCTC (seed 000 Eqs. 31-35): [`Admittance`].
    Admittance,
    /// PCTC until contact, then PHFMC (seed 000 §V-B): [`ContactSupervisor`].
    ContactSupervisor,
    /// Joint-space CTC of the fully actuated 3-X robot (seed 003 Eqs. 59-66): [`JointCtc`].
    JointCtc,
}

impl ControllerKind {
    /// Every kind, in the order of the variants.
    pub const ALL: [ControllerKind; 6] = [
        ControllerKind::TaskCtc,
        ControllerKind::Pctc,
        ControllerKind::Phfmc,
        ControllerKind::Admittance,
        ControllerKind::ContactSupervisor,
        ControllerKind::JointCtc,
    ];

    /// The name of the law in scenario files, Python and the CLI, e.g. "task-ctc".
    pub fn name(self) -> &'static str {
        match self {
            ControllerKind::TaskCtc => "task-ctc",
            ControllerKind::Pctc => "pctc",
            ControllerKind::Phfmc => "phfmc",
            ControllerKind::Admittance => "admittance",
            ControllerKind::ContactSupervisor => "contact-supervisor",
            ControllerKind::JointCtc => "joint-ctc",
        }
    }

    /// The kind named `name`; the error names the field `kind` and lists the names.
    pub fn parse(name: &str) -> Result<Self> {
        Self::ALL.into_iter().find(|k| k.name() == name).ok_or_else(|| {
            let names: Vec<&str> = Self::ALL.iter().map(|k| k.name()).collect();
            Error::input("kind", format!("unknown controller '{name}'; use one of {}", names.join(", ")))
        })
    }

    /// Whether the law controls the joint angles rather than end-effector coordinates.
    pub fn is_joint_space(self) -> bool {
        self == ControllerKind::JointCtc
    }
}

/// That `ctrl` was made for a robot of the sizes of `robot` (its model may
/// differ in parameters: seed 003 Table 3 controls without pulleys).
pub(crate) fn check_controller_robot(ctrl: &dyn Controller, robot: &Robot) -> Result<()> {
    let model = ctrl.model();
    if model.n_joints() != robot.n_joints() || model.n_cables() != robot.n_cables() {
        return Err(Error::input(
            "controller",
            format!(
                "made for a robot of {} joints and {} cables ('{}'), this one has {} and {} ('{}')",
                model.n_joints(),
                model.n_cables(),
                model.name(),
                robot.n_joints(),
                robot.n_cables(),
                robot.name()
            ),
        ));
    }
    Ok(())
}

/// Tension bounds shared by the laws.
#[derive(Clone, Debug, PartialEq)]
pub struct TensionLimits {
    /// Lowest tension a law returns [N].
    pub f_min: f64,
    /// Highest tension [N]: the tensions are clamped there; `None`: unbounded.
    pub f_max: Option<f64>,
}

impl TensionLimits {
    fn check(&self) -> Result<()> {
        if !self.f_min.is_finite() || self.f_min < 0.0 {
            return Err(Error::input("f_min", format!("must be finite and >= 0, got {}", self.f_min)));
        }
        if let Some(f) = self.f_max {
            if !(f > self.f_min) {
                return Err(Error::input("f_max", format!("must be > f_min = {}, got {f}", self.f_min)));
            }
        }
        Ok(())
    }
}

/// Solves S x = b for a small symmetric positive definite S in a buffer (overwritten).
fn solve_spd(buffer: &mut DMatrix<f64>, b: &mut DVector<f64>, what: &str) -> Result<()> {
    if !ldlt_in_place(buffer) {
        return Err(Error::numerical(what, "singular (a kinematic singularity?)"));
    }
    ldlt_solve(buffer, b.as_mut_slice());
    Ok(())
}

fn check_reference(r: &Reference, dim: usize) -> Result<()> {
    check_vector("reference q", r.q, dim)?;
    check_vector("reference q_dot", r.q_dot, dim)?;
    check_vector("reference q_ddot", r.q_ddot, dim)
}

/// `state[k] += dt * rate(k)` for every k, or, when some result would not be finite (a
/// reference or force of ~1e308), an error naming `what` with the state left as it was:
/// a step never carries an infinite state into the next.
fn integrate(what: &str, state: &mut [f64], dt: f64, rate: impl Fn(usize) -> f64) -> Result<()> {
    if let Some(k) = (0..state.len()).find(|&k| !(state[k] + dt * rate(k)).is_finite()) {
        return Err(state_overflow(what, k, rate(k)));
    }
    for (k, s) in state.iter_mut().enumerate() {
        *s += dt * rate(k);
    }
    Ok(())
}

/// The error of a controller state that would overflow.
#[cold]
fn state_overflow(what: &str, k: usize, rate: f64) -> Error {
    Error::numerical(
        format!("controller state ({what} {k})"),
        format!("its integral would not be finite (the error it integrates is {rate:e}): the reference or the measurement is out of range; the state is left as it was"),
    )
}

fn check_dt(dt: f64) -> Result<()> {
    if dt.is_finite() && dt > 0.0 {
        Ok(())
    } else {
        Err(Error::input("dt", format!("must be > 0, got {dt}")))
    }
}

mod admittance;
pub mod config;
mod contact_supervisor;
mod joint_ctc;
mod phfmc;
pub mod spatial_force;
pub mod spatial_joint_ctc;
pub mod spatial_law;
pub mod spatial_task;
mod task;
mod task_core;
pub mod tension;
pub mod trajectory;

pub use admittance::{admittance_offset_acceleration, Admittance, LinkAdmittance, LinkPoint};
pub use config::ControllerConfig;
pub use contact_supervisor::ContactSupervisor;
pub use joint_ctc::{JointCtc, JointCtcOptions};
pub use phfmc::Phfmc;
pub use spatial_force::{SpatialAdmittance, SpatialPhfmc, WallFrame};
pub use spatial_joint_ctc::SpatialJointCtc;
pub use spatial_law::{SpatialLaw, SpatialMeasurement};
pub use spatial_task::{SpatialOutput, SpatialTaskController};
pub use task::{TaskController, TaskLaw};
