//! The sensors of a spatial run ([`SpatialSensors`]): the planar sensors' laws (`sensors.rs`)
//! on the in-plane part, called, not copied: the joints' encoders (diagonal-bar encoders,
//! quantised, seed 001 Eq. 38) or the motor encoders with seed 003 Eq. 35 (and Eq. 58), the
//! velocities by backward difference and the third-order Butterworth (seed 000 §V-A), the 3D
//! force sensor with seeded noise and the same low-pass on its three components. The base angle
//! psi has its own encoder on the base axis (an assumption: the papers have no base), of the
//! joints' resolution when the joints are measured by encoders (exact otherwise), its rate
//! differentiated and filtered as the joints' rates are.

use crate::error::Result;
use crate::model::spatial::{SpatialData, SpatialRobot};
use crate::sim::sensors::{quantise, Butterworth3, JointSource, SensorOptions, Sensors};

/// The base joint's encoder: quantised angle, backward difference, low-pass.
#[derive(Clone, Debug)]
struct BaseEncoder {
    resolution: f64,
    differentiate: bool,
    filter: Option<Butterworth3>,
    previous: f64,
    started: bool,
}

/// The state of a spatial run's sensors.
#[derive(Clone, Debug)]
pub struct SpatialSensors {
    joints: Sensors,
    base: Option<BaseEncoder>,
    period: f64,
    /// Measured q = (psi, alpha) [rad].
    pub q: Vec<f64>,
    /// Measured q_dot [rad/s].
    pub q_dot: Vec<f64>,
    /// Measured force on the end effector, base frame [N].
    pub force: [f64; 3],
}

impl SpatialSensors {
    /// The sensors of `robot` sampling every `period` [s]; errors as [`Sensors::new`] does.
    pub fn new(robot: &SpatialRobot, options: SensorOptions, period: f64) -> Result<Self> {
        let estimates = !matches!(options.joints, JointSource::Exact);
        let joints = Sensors::with_force_channels(&robot.drive, options.clone(), period, 3)?;
        let base = match robot.base() {
            None => None,
            Some(_) => Some(BaseEncoder {
                resolution: if options.joints == JointSource::Exact { 0.0 } else { options.joint_resolution },
                differentiate: options.velocity_filter_hz.is_some() || estimates,
                filter: options.velocity_filter_hz.map(|f| Butterworth3::new(f, 1.0 / period, 1)).transpose()?,
                previous: 0.0,
                started: false,
            }),
        };
        Ok(SpatialSensors { joints, base, period, q: vec![0.0; robot.n_dof()], q_dot: vec![0.0; robot.n_dof()], force: [0.0; 3] })
    }

    /// One sample: `data` is the evaluation at the true state (q, q_dot), `theta_true` the true
    /// motor angles, `force` the true force on the end effector, `commands` the motor forces
    /// of the previous period (seed 003 Eq. 58).
    pub fn measure(
        &mut self,
        robot: &SpatialRobot,
        data: &SpatialData,
        theta_true: &[f64],
        force: [f64; 3],
        commands: &[f64],
    ) -> Result<()> {
        let nb = robot.base_dof();
        self.joints.measure_joints(&robot.drive, &data.planar, &data.q_dot[nb..], theta_true, commands)?;
        self.q[nb..].copy_from_slice(&self.joints.alpha);
        self.q_dot[nb..].copy_from_slice(&self.joints.alpha_dot);
        if let Some(b) = &mut self.base {
            let (psi, psi_dot) = (data.q[0], data.q_dot[0]);
            let measured = quantise(psi, b.resolution);
            let first = !b.started;
            b.started = true;
            let mut rate = if b.differentiate && !first { (measured - b.previous) / self.period } else { psi_dot };
            if let Some(filter) = &mut b.filter {
                if first {
                    filter.reset_to(&[psi_dot]);
                }
                rate = filter.filter(0, rate);
            }
            b.previous = measured;
            self.q[0] = measured;
            self.q_dot[0] = rate;
        }
        let mut f = force;
        self.joints.measure_force(&mut f);
        self.force = f;
        Ok(())
    }
}
