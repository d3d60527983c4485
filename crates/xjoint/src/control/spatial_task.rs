//! Task-space CTC and PCTC on spatial robots (docs/spatial.rst): the laws of `task.rs`
//! (seed 001 Eqs. 10-11 and 30-32) on the spatial model, with the base motor as one more
//! input beside the cables.
//!
//! The inputs are u = (tau_psi, f): M q_ddot + d = e_psi tau_psi + Z f, where Z's base row is
//! zero (cables do not turn the base). With a base, one more coordinate is controlled than
//! without: m = n_cables (n_cables - 1 without a base).
//!
//! - PCTC: tau_d = M J^+ (w - J_dot q_dot) + d (seed 001 Eq. 32). The base motor gives the
//!   base row exactly, tau_psi = tau_d[psi]; the cables give the rest through the projection P
//!   on the n_c - 1 dominant left singular vectors of Z (which have no base component, Z's base
//!   row being zero) and the tension distribution, f = (PZ)^+ P tau_d + lambda n.
//! - CTC: J M^-1 (e_psi tau_psi + Z f) = w - J_dot q_dot + J M^-1 d (seed 001 Eq. 11). The base
//!   torque is eliminated by projecting on the complement of a = J M^-1 e_psi (a Householder
//!   basis H, m - 1 rows): H J M^-1 Z f = H Gamma goes to the tension distribution, then
//!   tau_psi = a . (Gamma - J M^-1 Z f) / |a|^2.
//!
//! The base torque is clamped at the motor's limit (flagged), as the tensions are at f_max.
//! Controlled coordinates ([`SpatialOutput`]): the end effector's x, y, z in the base frame,
//! the base angle psi, and xl, yl, zl, the end effector in the frame that turns with the base
//! (p_l = R^T p, R the base rotation): in steady rotation about a vertical axis these are
//! constant, so a relative equilibrium is an equilibrium of the closed loop.

use nalgebra::{DMatrix, DVector};

use super::tension::{Tda, UpperBound};
use super::{check_dt, check_reference, solve_spd, Gains, Reference, TaskLaw, TensionLimits};
use crate::error::{check_vector, Error, Result};
use crate::math::{complement_basis, DominantSubspace};
use crate::model::spatial::{OutputKinematics, SpatialData, SpatialRobot};
pub use crate::model::spatial::{SpatialOutput, SPATIAL_OUTPUT_NAMES};

/// Task CTC or PCTC on a spatial robot (see the module's text).
#[derive(Clone, Debug)]
pub struct SpatialTaskController {
    robot: SpatialRobot,
    data: SpatialData,
    law: TaskLaw,
    outputs: Vec<SpatialOutput>,
    gains: Gains,
    limits: TensionLimits,
    tda: Tda,
    subspace: DominantSubspace,
    p: DMatrix<f64>,
    pz: DMatrix<f64>,
    q: DVector<f64>,
    q_dot: DVector<f64>,
    jq: DMatrix<f64>,
    jdot: DVector<f64>,
    integral: Vec<f64>,
    w: DVector<f64>,
    lower: Vec<f64>,
    upper: Vec<f64>,
    tensions: Vec<f64>,
    base_torque: f64,
    base_saturated: bool,
    saturated: Vec<bool>,
    /// `data` holds a complete evaluation at data.q, data.q_dot (and the task quantities with it).
    evaluated: bool,
}

impl SpatialTaskController {
    /// `law` on `outputs`, with one gain per output. The robot needs n_cables = m (with a base)
    /// or m + 1 (without) and at least as many degrees of freedom as outputs; psi, xl, yl, zl
    /// need a base.
    pub fn new(robot: &SpatialRobot, law: TaskLaw, outputs: &[SpatialOutput], gains: Gains, limits: TensionLimits) -> Result<Self> {
        limits.check()?;
        let (nd, nc, m, nb) = (robot.n_dof(), robot.n_cables(), outputs.len(), robot.base_dof());
        if nc < 2 {
            return Err(Error::input("robot", "a controller needs at least two cables"));
        }
        if m + 1 != nc + nb {
            return Err(Error::input(
                "outputs",
                format!(
                    "{m} controlled coordinate(s) given; this robot controls n_cables{} = {}",
                    if nb == 1 { " (with its base motor)" } else { " - 1" },
                    nc + nb - 1
                ),
            ));
        }
        if m > nd {
            return Err(Error::input("outputs", format!("{m} coordinates for {nd} degrees of freedom")));
        }
        if nb == 0 {
            if let Some(o) = outputs.iter().find(|o| !matches!(o, SpatialOutput::X | SpatialOutput::Y | SpatialOutput::Z)) {
                return Err(Error::input("outputs", format!("'{}' needs a base joint; this robot has none", o.name())));
            }
        }
        for (k, o) in outputs.iter().enumerate() {
            if outputs[..k].contains(o) {
                return Err(Error::input("outputs", format!("'{}' is given twice", o.name())));
            }
        }
        gains.check(m)?;
        Ok(SpatialTaskController {
            data: robot.create_data(),
            law,
            outputs: outputs.to_vec(),
            gains,
            tda: Tda::new(nc),
            subspace: DominantSubspace::new(nd, nc),
            p: DMatrix::zeros(nc - 1, nd),
            pz: DMatrix::zeros(nc - 1, nc),
            q: DVector::zeros(m),
            q_dot: DVector::zeros(m),
            jq: DMatrix::zeros(m, nd),
            jdot: DVector::zeros(m),
            integral: vec![0.0; m],
            w: DVector::zeros(m),
            lower: vec![limits.f_min; nc],
            upper: vec![limits.f_max.unwrap_or(f64::INFINITY); nc],
            tensions: vec![limits.f_min; nc],
            base_torque: 0.0,
            base_saturated: false,
            saturated: vec![false; nc],
            evaluated: false,
            limits,
            robot: robot.clone(),
        })
    }

    /// The robot this controller's model is.
    pub fn robot(&self) -> &SpatialRobot {
        &self.robot
    }

    /// The controlled coordinates.
    pub fn outputs(&self) -> &[SpatialOutput] {
        &self.outputs
    }

    /// The law.
    pub fn law(&self) -> TaskLaw {
        self.law
    }

    /// The gains.
    pub fn gains(&self) -> &Gains {
        &self.gains
    }

    /// The integral of the task error (the controller's state).
    pub fn state(&self) -> &[f64] {
        &self.integral
    }

    /// Sets the integral of the task error.
    pub fn set_state(&mut self, state: &[f64]) -> Result<()> {
        check_vector("state", state, self.integral.len())?;
        self.integral.copy_from_slice(state);
        Ok(())
    }

    /// The tensions of the last output [N].
    pub fn tensions(&self) -> &[f64] {
        &self.tensions
    }

    /// The base motor's torque of the last output [N m] (0 without a base).
    pub fn base_torque(&self) -> f64 {
        self.base_torque
    }

    /// Whether the last base torque was clamped at the motor's limit.
    pub fn base_saturated(&self) -> bool {
        self.base_saturated
    }

    /// Cables clamped at f_max in the last output.
    pub fn saturated(&self) -> &[bool] {
        &self.saturated
    }

    /// The controlled coordinates' values and rates at (q, q_dot).
    pub fn task_values(&mut self, q: &[f64], q_dot: &[f64]) -> Result<(&[f64], &[f64])> {
        self.evaluate(q, q_dot)?;
        Ok((self.q.as_slice(), self.q_dot.as_slice()))
    }

    fn evaluate(&mut self, q: &[f64], q_dot: &[f64]) -> Result<()> {
        if self.evaluated && self.data.q.as_slice() == q && self.data.q_dot.as_slice() == q_dot {
            return Ok(());
        }
        self.evaluated = false;
        self.robot.evaluate(&mut self.data, q, q_dot)?;
        self.task_quantities(q, q_dot);
        self.evaluated = true;
        Ok(())
    }

    /// q, q_dot, J and J_dot q_dot of the outputs from the evaluation in `data`.
    fn task_quantities(&mut self, q: &[f64], q_dot: &[f64]) {
        let kinematics = OutputKinematics::new(&self.robot, &self.data, q, q_dot);
        for (k, o) in self.outputs.iter().enumerate() {
            let (value, row, bias) = kinematics.of(*o);
            self.q[k] = value;
            self.jdot[k] = bias;
            let mut rate = 0.0;
            for (j, x) in row.iter().enumerate() {
                self.jq[(k, j)] = *x;
                rate += x * q_dot[j];
            }
            self.q_dot[k] = rate;
        }
    }

    /// The integral's rate: the task error r.q - q (as `Controller::state_derivative`).
    pub fn state_derivative(&mut self, q: &[f64], q_dot: &[f64], r: &Reference, out: &mut [f64]) -> Result<()> {
        check_reference(r, self.integral.len())?;
        check_vector("state derivative (output)", out, self.integral.len())?;
        self.evaluate(q, q_dot)?;
        for (k, o) in out.iter_mut().enumerate() {
            *o = r.q[k] - self.q[k];
        }
        Ok(())
    }

    /// The inputs at (q, q_dot) for the reference, without advancing the state: the tensions
    /// ([`Self::tensions`]) and the base torque ([`Self::base_torque`]).
    pub fn output(&mut self, q: &[f64], q_dot: &[f64], r: &Reference) -> Result<()> {
        check_reference(r, self.integral.len())?;
        self.evaluate(q, q_dot)?;
        self.compute(r)
    }

    /// One control period: integrates the error over `dt`, then computes the inputs.
    pub fn step(&mut self, q: &[f64], q_dot: &[f64], r: &Reference, dt: f64) -> Result<()> {
        check_dt(dt)?;
        check_reference(r, self.integral.len())?;
        self.evaluate(q, q_dot)?;
        let qv = &self.q;
        super::integrate("integral of the error on coordinate", &mut self.integral, dt, |k| r.q[k] - qv[k])?;
        self.compute(r)
    }

    fn compute(&mut self, r: &Reference) -> Result<()> {
        let m = self.integral.len();
        for k in 0..m {
            let e = r.q[k] - self.q[k];
            let ed = r.q_dot[k] - self.q_dot[k];
            self.w[k] = self.gains.corrected_acceleration(k, r.q_ddot[k], e, ed, self.integral[k]);
        }
        self.distribute(None)
    }

    /// The PCTC with a given corrected acceleration `w` and a force `force` on the outputs that
    /// the robot should feel: tau_d = M J^+ (w - J_dot q_dot) + d - J^T force (seed 000 Eq. 12,
    /// the force laws of `spatial_force.rs`), at (q, q_dot).
    pub(crate) fn pctc_with_force(&mut self, q: &[f64], q_dot: &[f64], w: &[f64], force: &[f64]) -> Result<()> {
        debug_assert_eq!(self.law, TaskLaw::Pctc);
        self.evaluate(q, q_dot)?;
        self.w.copy_from_slice(w);
        self.distribute(Some(force))
    }

    fn distribute(&mut self, force: Option<&[f64]>) -> Result<()> {
        let has_base = self.robot.base().is_some();
        let d = &self.data;
        let (a, gamma, base) = match self.law {
            TaskLaw::Pctc => {
                // tau_d = M J^+ (w - J_dot q_dot) + d (seed 001 Eq. 32)
                let mut v = &self.w - &self.jdot;
                let mut jjt = &self.jq * self.jq.transpose();
                solve_spd(&mut jjt, &mut v, "J J^T")?;
                let mut tau = &d.mass * (self.jq.transpose() * v) + &d.bias;
                if let Some(f) = force {
                    tau -= self.jq.transpose() * DVector::from_column_slice(f);
                }
                self.subspace.compute(&d.z, &mut self.p)?;
                self.pz.gemm(1.0, &self.p, &d.z, 0.0);
                let gamma = &self.p * &tau;
                (self.pz.clone(), gamma, if has_base { BaseTorque::Exact(tau[0]) } else { BaseTorque::None })
            }
            TaskLaw::Ctc => {
                // J M^-1 (e_psi tau + Z f) = w - J_dot q_dot + J M^-1 d (seed 001 Eq. 11)
                let chol = d.mass.clone().cholesky().ok_or_else(|| Error::numerical("mass matrix", "not positive definite"))?;
                let a_f = &self.jq * chol.solve(&d.z);
                let gamma = &self.w - &self.jdot + &self.jq * chol.solve(&d.bias);
                if has_base {
                    let mut e0 = DVector::zeros(d.mass.nrows());
                    e0[0] = 1.0;
                    let a_tau = &self.jq * chol.solve(&e0);
                    // an orthonormal basis of the complement of a (its m - 1 rows)
                    let (m, rows) = (a_tau.len(), DMatrix::from_row_slice(1, a_tau.len(), a_tau.as_slice()));
                    let (mut basis, mut work) = (DMatrix::zeros(m, m - 1), DMatrix::zeros(m, 1));
                    if !complement_basis(&rows, &mut basis, &mut work) {
                        return Err(Error::numerical("J M^-1 e_psi", "zero: the outputs do not see the base"));
                    }
                    let h = basis.transpose();
                    (&h * &a_f, &h * &gamma, BaseTorque::Eliminated { a_tau, a_f, gamma })
                } else {
                    (a_f, gamma, BaseTorque::None)
                }
            }
        };
        let upper = if self.limits.f_max.is_some() { Some(&self.upper[..]) } else { None };
        let dist = self.tda.solve(&a, gamma.as_slice(), &self.lower, upper, UpperBound::Saturate)?;
        self.tensions.copy_from_slice(dist.tensions.as_slice());
        self.saturated.copy_from_slice(&dist.saturated);
        self.base_torque = match base {
            BaseTorque::None => 0.0,
            BaseTorque::Exact(t) => t,
            // tau_psi = a . (Gamma - J M^-1 Z f) / |a|^2
            BaseTorque::Eliminated { a_tau, a_f, gamma } => {
                let f = DVector::from_column_slice(&self.tensions);
                a_tau.dot(&(gamma - a_f * f)) / a_tau.norm_squared()
            }
        };
        self.base_saturated = false;
        if let Some(limit) = self.robot.base().and_then(|b| b.torque_max) {
            if self.base_torque.abs() > limit {
                self.base_torque = limit.copysign(self.base_torque);
                self.base_saturated = true;
            }
        }
        if !self.base_torque.is_finite() {
            return Err(Error::numerical("base torque", format!("not finite ({})", self.base_torque)));
        }
        Ok(())
    }
}

/// How a law gives the base torque.
enum BaseTorque {
    /// No base.
    None,
    /// PCTC: the base row of tau_d.
    Exact(f64),
    /// CTC: from the task equations once the tensions are known.
    Eliminated { a_tau: DVector<f64>, a_f: DMatrix<f64>, gamma: DVector<f64> },
}

#[cfg(test)]
mod tests {
    use super::*;

    /// The outputs' rates and J_dot q_dot are the derivatives of their values along a motion
    /// (central differences), for every kind of output, with a base turning.
    #[test]
    fn output_jacobians_are_derivatives() {
        let cases: [(&str, &[SpatialOutput]); 3] = [
            ("4j3c-spatial", &[SpatialOutput::X, SpatialOutput::Y, SpatialOutput::Z]),
            ("4j3c-spatial", &[SpatialOutput::Psi, SpatialOutput::LocalX, SpatialOutput::LocalY]),
            ("neck-6j4c-spatial", &[SpatialOutput::LocalZ, SpatialOutput::Psi, SpatialOutput::LocalX, SpatialOutput::Y]),
        ];
        for (name, outputs) in cases {
            let mut robot_spec = SpatialRobot::preset(name).unwrap().spec().clone();
            robot_spec.spatial.as_mut().unwrap().base.as_mut().unwrap().axis = vec![0.3, 1.0, -0.2];
            let robot = SpatialRobot::from_spec(robot_spec).unwrap();
            let m = outputs.len();
            let limits = TensionLimits { f_min: 10.0, f_max: None };
            let mut c = SpatialTaskController::new(&robot, TaskLaw::Pctc, outputs, Gains::from_omega(10.0, m), limits).unwrap();
            let nd = robot.n_dof();
            let q: Vec<f64> = (0..nd).map(|i| 0.3 * ((i as f64) * 1.7).sin() + 0.1).collect();
            let v: Vec<f64> = (0..nd).map(|i| 0.8 * ((i as f64) * 2.3).cos()).collect();
            let h = 1e-6;
            let at = |c: &mut SpatialTaskController, s: f64| {
                let qs: Vec<f64> = q.iter().zip(&v).map(|(a, b)| a + s * b).collect();
                let (y, yd) = c.task_values(&qs, &v).unwrap();
                (y.to_vec(), yd.to_vec())
            };
            let ((yp, ydp), (ym, ydm)) = (at(&mut c, h), at(&mut c, -h));
            let (_, yd) = at(&mut c, 0.0);
            let jdot = c.jdot.clone();
            for k in 0..m {
                let rate = (yp[k] - ym[k]) / (2.0 * h);
                let accel = (ydp[k] - ydm[k]) / (2.0 * h);
                assert!((rate - yd[k]).abs() < 1e-8, "{name} {:?}: rate {} vs {rate}", outputs[k], yd[k]);
                assert!((accel - jdot[k]).abs() < 1e-6, "{name} {:?}: J_dot q_dot {} vs {accel}", outputs[k], jdot[k]);
            }
        }
    }

    #[test]
    fn bad_outputs_are_refused_with_the_reason() {
        let robot = SpatialRobot::preset("4j3c-spatial").unwrap();
        let limits = TensionLimits { f_min: 10.0, f_max: None };
        let two = [SpatialOutput::X, SpatialOutput::Y];
        let err = SpatialTaskController::new(&robot, TaskLaw::Pctc, &two, Gains::from_omega(10.0, 2), limits.clone()).unwrap_err();
        assert!(err.to_string().contains("with its base motor"), "{err}");
        let twice = [SpatialOutput::X, SpatialOutput::X, SpatialOutput::Y];
        assert!(SpatialTaskController::new(&robot, TaskLaw::Pctc, &twice, Gains::from_omega(10.0, 3), limits.clone()).is_err());
        let planar = SpatialRobot::from_planar(&crate::presets::load("4j3c-force").unwrap()).unwrap();
        let err =
            SpatialTaskController::new(&planar, TaskLaw::Pctc, &[SpatialOutput::Psi, SpatialOutput::X], Gains::from_omega(10.0, 2), limits)
                .unwrap_err();
        assert!(err.to_string().contains("needs a base"), "{err}");
        assert!(SpatialOutput::parse("w").is_err());
    }
}
