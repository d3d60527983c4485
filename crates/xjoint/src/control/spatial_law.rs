//! What the spatial plant (`sim/spatial.rs`) and the spatial stability analysis
//! (`analysis/spatial.rs`) need from a spatial controller ([`SpatialLaw`]), the interface of
//! [`super::SpatialTaskController`] (task CTC, PCTC), [`super::SpatialJointCtc`] and the force
//! laws [`super::SpatialPhfmc`], [`super::SpatialAdmittance`]; and what a spatial controller
//! measures ([`SpatialMeasurement`]).
//!
//! As for the planar `Controller` trait, every law has an internal state with an explicit
//! time derivative and an output that is an explicit function of that state, the measurement
//! and the reference: `law_state_derivative` and `law_output` are what the linearisation
//! differences, `law_step` integrates the state over one control period.

use super::{Reference, SpatialOutput};
use crate::error::Result;
use crate::model::spatial::SpatialRobot;

/// What a spatial controller measures: the state and, with a force sensor, the force on the
/// end effector in the base frame.
#[derive(Clone, Copy, Debug)]
pub struct SpatialMeasurement<'a> {
    /// q = (psi, alpha) with a base, alpha without [rad].
    pub q: &'a [f64],
    /// Its rates [rad/s].
    pub q_dot: &'a [f64],
    /// The 3D force sensor: the force on the end effector [f_x, f_y, f_z] in the base frame [N]
    /// (None: no sensor, read as zero).
    pub force: Option<[f64; 3]>,
}

impl SpatialMeasurement<'_> {
    /// The measured force, zero without a sensor.
    pub fn force_or_zero(&self) -> [f64; 3] {
        self.force.unwrap_or([0.0; 3])
    }
}

/// A control law of a spatial robot: inputs (tensions, base torque) from a measurement and a
/// reference of `reference_dim` coordinates (and `force_dim` desired forces).
pub trait SpatialLaw {
    /// The robot this controller's model is.
    fn law_robot(&self) -> &SpatialRobot;
    /// The number of reference coordinates.
    fn reference_dim(&self) -> usize;
    /// The number of desired forces the reference carries (`Reference::force`); 0 by default.
    fn force_dim(&self) -> usize {
        0
    }
    /// The index of the base angle psi among the reference coordinates, if it is one of them
    /// (a steady base rotation is added to its reference).
    fn psi_index(&self) -> Option<usize>;
    /// Whether every reference coordinate but psi is constant when the robot turns rigidly
    /// with its base (x and z are not: they turn with it): a steady rotation is then an
    /// equilibrium of the loop in the turning coordinates.
    fn turns_with_base(&self) -> bool;
    /// The controller's state (PID integrals, admittance reference, ...).
    fn law_state(&self) -> &[f64];
    /// Sets the state.
    fn law_set_state(&mut self, state: &[f64]) -> Result<()>;
    /// The state's time derivative at (measurement, reference).
    fn law_state_derivative(&mut self, m: &SpatialMeasurement, r: &Reference, out: &mut [f64]) -> Result<()>;
    /// The inputs at (measurement, reference) without advancing the state ([`Self::tensions`],
    /// [`Self::base_torque`]).
    fn law_output(&mut self, m: &SpatialMeasurement, r: &Reference) -> Result<()>;
    /// One control period: integrates the state over `dt`, then computes the inputs.
    fn law_step(&mut self, m: &SpatialMeasurement, r: &Reference, dt: f64) -> Result<()>;
    /// The tensions of the last output [N].
    fn tensions(&self) -> &[f64];
    /// The base torque of the last output [N m] (0 without a base).
    fn base_torque(&self) -> f64;
    /// The cables clamped at f_max and whether the base torque was clamped at its limit, in
    /// the last output.
    fn saturation(&self) -> (&[bool], bool);
    /// Whether some input of the last output was clamped at its limit.
    fn any_saturated(&self) -> bool {
        let (cables, base) = self.saturation();
        base || cables.iter().any(|s| *s)
    }
    /// The values of the reference coordinates at (q, q_dot) (what the log records).
    fn reference_values(&mut self, q: &[f64], q_dot: &[f64]) -> Result<Vec<f64>>;
    /// A boxed copy, its state included.
    fn boxed_law(&self) -> Box<dyn SpatialLaw + Send + Sync>;
}

impl SpatialLaw for super::SpatialTaskController {
    fn law_robot(&self) -> &SpatialRobot {
        self.robot()
    }
    fn reference_dim(&self) -> usize {
        self.outputs().len()
    }
    fn psi_index(&self) -> Option<usize> {
        self.outputs().iter().position(|o| *o == SpatialOutput::Psi)
    }
    fn turns_with_base(&self) -> bool {
        !self.outputs().iter().any(|o| matches!(o, SpatialOutput::X | SpatialOutput::Z))
    }
    fn law_state(&self) -> &[f64] {
        self.state()
    }
    fn law_set_state(&mut self, state: &[f64]) -> Result<()> {
        self.set_state(state)
    }
    fn law_state_derivative(&mut self, m: &SpatialMeasurement, r: &Reference, out: &mut [f64]) -> Result<()> {
        self.state_derivative(m.q, m.q_dot, r, out)
    }
    fn law_output(&mut self, m: &SpatialMeasurement, r: &Reference) -> Result<()> {
        self.output(m.q, m.q_dot, r)
    }
    fn law_step(&mut self, m: &SpatialMeasurement, r: &Reference, dt: f64) -> Result<()> {
        self.step(m.q, m.q_dot, r, dt)
    }
    fn tensions(&self) -> &[f64] {
        self.tensions()
    }
    fn base_torque(&self) -> f64 {
        self.base_torque()
    }
    fn saturation(&self) -> (&[bool], bool) {
        (self.saturated(), self.base_saturated())
    }
    fn reference_values(&mut self, q: &[f64], q_dot: &[f64]) -> Result<Vec<f64>> {
        Ok(self.task_values(q, q_dot)?.0.to_vec())
    }
    fn boxed_law(&self) -> Box<dyn SpatialLaw + Send + Sync> {
        Box::new(self.clone())
    }
}
