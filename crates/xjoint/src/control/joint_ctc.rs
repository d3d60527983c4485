//! Joint-space computed torque control of the fully actuated 3-X robot
//! (seed 003 Eqs. 59-66): PID on the joint angles, motor dry-friction
//! compensation, the Eq. 65 lower bound on the tensions and the f_max clamp; with a
//! model that has capstan friction on its pulleys, the tensions through Z_mu.

use nalgebra::DVector;

use super::tension::{Tda, UpperBound};
use super::{check_dt, check_reference, Controller, Diagnostics, Gains, Measurement, Reference, TensionLimits};
use crate::error::{check_vector, Error, Result};
use crate::model::friction::dry_friction;
use crate::model::{Data, Robot, Sliding};

/// Options of the joint-space CTC of seed 003 §6.
#[derive(Clone, Debug, PartialEq)]
pub struct JointCtcOptions {
    /// Compensate the motor dry friction f_s (seed 003 Eq. 66; tests 2 and 3).
    pub friction_compensation: bool,
    /// Include the Coriolis terms (Eq. 61) instead of neglecting them (Eq. 66).
    pub coriolis: bool,
    /// Minimum cable tension t_min of Eq. 64 [N] (8.5 N in seed 003).
    pub t_min: f64,
}

impl Default for JointCtcOptions {
    fn default() -> Self {
        JointCtcOptions { friction_compensation: true, coriolis: false, t_min: 8.5 }
    }
}

/// Joint-space computed torque control of a fully actuated robot (seed 003
/// Eqs. 59-66): w = alpha_d'' + k_v e' + k_p e + k_i int e;
/// Gamma = M w + g (+ c) + Z f_friction(theta_d'); tensions by the TDA on Z
/// with the friction-aware lower bound of Eq. 65 and the f_max clamp.
#[derive(Clone, Debug)]
pub struct JointCtc {
    robot: Robot,
    data: Data,
    gains: Gains,
    options: JointCtcOptions,
    cables: CableSide,
    integral: Vec<f64>,
    gamma: DVector<f64>,
    tmp: DVector<f64>,
    diag: Diagnostics,
}

impl JointCtc {
    /// The law for `robot`, with one gain per joint; errors unless the robot is fully actuated
    /// (n_cables = n_joints + 1), on gains of the wrong length, bad limits or a negative `t_min`.
    pub fn new(robot: &Robot, gains: Gains, limits: TensionLimits, options: JointCtcOptions) -> Result<Self> {
        limits.check()?;
        let (n, nc) = (robot.n_joints(), robot.n_cables());
        if nc != n + 1 {
            return Err(Error::input(
                "robot",
                format!("the joint-space CTC needs a fully actuated robot with n_cables = n_joints + 1, got {n} joints and {nc} cables"),
            ));
        }
        gains.check(n)?;
        if !options.t_min.is_finite() || options.t_min < 0.0 {
            return Err(Error::input("t_min", format!("must be >= 0, got {}", options.t_min)));
        }
        Ok(JointCtc {
            robot: robot.clone(),
            data: robot.create_data(),
            cables: CableSide::new(robot, &limits, &options),
            gains,
            options,
            integral: vec![0.0; n],
            gamma: DVector::zeros(n),
            tmp: DVector::zeros(n),
            diag: Diagnostics::new(nc, n, n),
        })
    }

    fn compute_output(&mut self, m: &Measurement, r: &Reference) -> Result<()> {
        let n = self.robot.n_joints();
        // w (Eq. 59) and Gamma = M w + g (+ c) (Eqs. 61, 66)
        for i in 0..n {
            let e = r.q[i] - m.alpha[i];
            let ed = r.q_dot[i] - m.alpha_dot[i];
            self.diag.w[i] = self.gains.corrected_acceleration(i, r.q_ddot[i], e, ed, self.integral[i]);
            self.tmp[i] = self.diag.w[i];
        }
        self.gamma.gemv(1.0, &self.data.mass, &self.tmp, 0.0);
        for i in 0..n {
            self.gamma[i] += self.data.potential_gradient[i] + self.data.friction[i];
            if self.options.coriolis {
                self.gamma[i] += self.data.coriolis[i];
            }
        }
        let joints = JointReference { alpha: m.alpha, q: r.q, q_dot: r.q_dot, q_ddot: r.q_ddot };
        self.cables.distribute(&self.robot, &self.data, joints, &mut self.gamma, &mut self.diag)
    }
}

/// The measured joint angles and the desired joint motion, for the cable side.
#[derive(Clone, Copy, Debug)]
pub(crate) struct JointReference<'a> {
    /// measured
    pub(crate) alpha: &'a [f64],
    /// desired
    pub(crate) q: &'a [f64],
    pub(crate) q_dot: &'a [f64],
    pub(crate) q_ddot: &'a [f64],
}

/// The cable side of the joint-space CTC (seed 003 Eqs. 21, 64-66), shared by the planar law and
/// the spatial one (`spatial_joint_ctc.rs`): the desired motor rates from the desired joint
/// motion, the motors' dry-friction compensation added to Gamma, the Eq. 65 lower bounds, and
/// the tension distribution of Gamma on Z (Z_mu with capstan friction), f_max clamped.
#[derive(Clone, Debug)]
pub(crate) struct CableSide {
    desired_data: Data,
    tda: Tda,
    theta_dot: Vec<f64>,
    theta_ddot: Vec<f64>,
    lower: Vec<f64>,
    upper: Vec<f64>,
    /// Z_mu of the model's capstan friction at the measured pose and the desired velocities.
    z_mu: nalgebra::DMatrix<f64>,
    /// The friction compensation and t_min of the law's options, f_min and f_max of its limits.
    friction_compensation: bool,
    t_min: f64,
    f_min: f64,
    bounded: bool,
}

impl CableSide {
    pub(crate) fn new(robot: &Robot, limits: &TensionLimits, options: &JointCtcOptions) -> Self {
        let (n, nc) = (robot.n_joints(), robot.n_cables());
        CableSide {
            desired_data: robot.create_data(),
            tda: Tda::new(nc),
            theta_dot: vec![0.0; nc],
            theta_ddot: vec![0.0; nc],
            lower: vec![0.0; nc],
            upper: vec![limits.f_max.unwrap_or(f64::INFINITY); nc],
            z_mu: nalgebra::DMatrix::zeros(n, nc),
            friction_compensation: options.friction_compensation,
            t_min: options.t_min,
            f_min: limits.f_min,
            bounded: limits.f_max.is_some(),
        }
    }

    /// The tensions that give the joint torques `gamma` (the friction compensation added to
    /// it) into `diag`; `data`: the robot's evaluation at the measured pose.
    pub(crate) fn distribute(
        &mut self,
        robot: &Robot,
        data: &Data,
        joints: JointReference,
        gamma: &mut DVector<f64>,
        diag: &mut Diagnostics,
    ) -> Result<()> {
        let (n, nc) = (robot.n_joints(), robot.n_cables());
        // desired motor velocities and accelerations from the desired joint motion
        // (seed 003 §6.2: theta_d replaces the noisy measurement), Eq. 21 and its derivative.
        robot.evaluate(&mut self.desired_data, joints.q, joints.q_dot)?;
        let k = robot.gear_ratio / robot.drum_radius;
        for j in 0..nc {
            let (mut v, mut a) = (0.0, self.desired_data.z_dot_t_alpha_dot[j]);
            for i in 0..n {
                v += self.desired_data.z[(i, j)] * joints.q_dot[i];
                a += self.desired_data.z[(i, j)] * joints.q_ddot[i];
            }
            self.theta_dot[j] = k * v;
            self.theta_ddot[j] = k * a;
        }
        // a model with capstan friction on the pulleys transmits the tensions through Z_mu
        // (model::capstan), the sliding taken from the desired motion as the motor friction is
        let z = if robot.has_capstan() {
            robot.capstan_transmission_into(self.z_mu.as_mut_slice(), data.z.as_slice(), joints.alpha, joints.q_dot, Sliding::Velocity)?;
            &self.z_mu
        } else {
            &data.z
        };
        let (f_s, c_s) = (&robot.f_s, robot.c_s);
        for j in 0..nc {
            let friction = if self.friction_compensation { dry_friction(f_s[j], c_s, self.theta_dot[j]) } else { 0.0 };
            if friction != 0.0 {
                for i in 0..n {
                    gamma[i] += z[(i, j)] * friction;
                }
            }
            // Eq. 65: f_j >= max(t_min + friction + (R/r_d) I_a theta_ddot, f_min)
            let inertial = k * robot.motor_inertia * self.theta_ddot[j];
            self.lower[j] = (self.t_min + friction + inertial).max(self.f_min);
        }
        let upper = if self.bounded { Some(&self.upper[..]) } else { None };
        let d = self.tda.solve(z, gamma.as_slice(), &self.lower, upper, UpperBound::Saturate)?;
        diag.tensions.copy_from_slice(d.tensions.as_slice());
        diag.gamma.copy_from_slice(gamma.as_slice());
        diag.lambda = d.lambda;
        diag.min_cable = d.min_cable;
        diag.saturated.copy_from_slice(&d.saturated);
        Ok(())
    }
}

impl Controller for JointCtc {
    vector_state!(integral);
    fn state_derivative(&mut self, m: &Measurement, r: &Reference, out: &mut [f64]) -> Result<()> {
        let n = self.integral.len();
        check_reference(r, n)?;
        check_vector("alpha", m.alpha, n)?;
        check_vector("state derivative (output)", out, n)?;
        for i in 0..n {
            out[i] = r.q[i] - m.alpha[i];
        }
        Ok(())
    }
    fn output(&mut self, m: &Measurement, r: &Reference) -> Result<&[f64]> {
        check_reference(r, self.integral.len())?;
        self.robot.evaluate(&mut self.data, m.alpha, m.alpha_dot)?;
        self.compute_output(m, r)?;
        Ok(&self.diag.tensions)
    }
    fn step(&mut self, m: &Measurement, r: &Reference, dt: f64) -> Result<&[f64]> {
        check_dt(dt)?;
        check_reference(r, self.integral.len())?;
        self.robot.evaluate(&mut self.data, m.alpha, m.alpha_dot)?;
        super::integrate("integral of the error on joint", &mut self.integral, dt, |i| r.q[i] - m.alpha[i])?;
        self.compute_output(m, r)?;
        Ok(&self.diag.tensions)
    }
    fn diagnostics(&self) -> &Diagnostics {
        &self.diag
    }
    fn model(&self) -> &Robot {
        &self.robot
    }
    fn reference_dim(&self) -> usize {
        self.robot.n_joints()
    }
}
