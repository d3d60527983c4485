//! Joint-space computed torque control of a fully actuated spatial robot (docs/spatial.rst):
//! the law of `joint_ctc.rs` (seed 003 Eqs. 59-66) on q = (psi, alpha), the base angle
//! driven by its own motor.
//!
//! w = q_dd_d + K_p e + K_d e_dot + K_i int e (seed 003 Eq. 59) on every coordinate of q;
//! Gamma = M w + d(q, 0) + friction(q_dot) (Eq. 66: the velocity products neglected), or
//! M w + d(q, q_dot) with `coriolis` (Eq. 61), M and d the spatial model's (3D bodies, motors,
//! base). The base row of Gamma is the base motor's torque, clamped at its limit (flagged); the
//! alpha rows go to the planar law's cable side (`joint_ctc::CableSide`: the motors' dry
//! friction compensated from the desired motion, the Eq. 65 lower bound, the tension
//! distribution on Z, f_max clamped). On the exact model, nothing clamped, the closed loop is
//! q_dd = w: per coordinate the designed PID poles ([`SpatialJointCtc::designed_state_matrix`]).

use nalgebra::{DMatrix, DVector};

use super::joint_ctc::{CableSide, JointReference};
use super::spatial_law::{SpatialLaw, SpatialMeasurement};
use super::{check_dt, check_reference, Diagnostics, Gains, JointCtcOptions, Reference, TensionLimits};
use crate::error::{check_vector, Error, Result};
use crate::model::spatial::{SpatialData, SpatialRobot};

/// Joint-space CTC of a fully actuated spatial robot (see the module's text).
#[derive(Clone, Debug)]
pub struct SpatialJointCtc {
    robot: SpatialRobot,
    data: SpatialData,
    /// The evaluation at (q, 0): gravity and springs without the velocity products.
    static_data: SpatialData,
    gains: Gains,
    options: JointCtcOptions,
    cables: CableSide,
    integral: Vec<f64>,
    gamma: DVector<f64>,
    gamma_alpha: DVector<f64>,
    w: DVector<f64>,
    zeros: Vec<f64>,
    diag: Diagnostics,
    base_torque: f64,
    base_saturated: bool,
}

impl SpatialJointCtc {
    /// The law for `robot` with one gain per coordinate of q (psi first with a base); errors
    /// unless the robot is fully actuated (n_cables = n_joints + 1), on gains of the wrong
    /// length, bad limits or a negative `t_min`.
    pub fn new(robot: &SpatialRobot, gains: Gains, limits: TensionLimits, options: JointCtcOptions) -> Result<Self> {
        limits.check()?;
        let (n, nc, nd) = (robot.n_joints(), robot.n_cables(), robot.n_dof());
        if nc != n + 1 {
            return Err(Error::input(
                "robot",
                format!("the joint-space CTC needs a fully actuated robot with n_cables = n_joints + 1, got {n} joints and {nc} cables"),
            ));
        }
        gains.check(nd)?;
        if !options.t_min.is_finite() || options.t_min < 0.0 {
            return Err(Error::input("t_min", format!("must be >= 0, got {}", options.t_min)));
        }
        Ok(SpatialJointCtc {
            data: robot.create_data(),
            static_data: robot.create_data(),
            cables: CableSide::new(&robot.drive, &limits, &options),
            gains,
            options,
            integral: vec![0.0; nd],
            gamma: DVector::zeros(nd),
            gamma_alpha: DVector::zeros(n),
            w: DVector::zeros(nd),
            zeros: vec![0.0; nd],
            diag: Diagnostics::new(nc, n, nd),
            base_torque: 0.0,
            base_saturated: false,
            robot: robot.clone(),
        })
    }

    /// The gains.
    pub fn gains(&self) -> &Gains {
        &self.gains
    }

    /// The options.
    pub fn options(&self) -> &JointCtcOptions {
        &self.options
    }

    /// The last output's diagnostics: tensions, Gamma of the alpha rows, w, saturated cables.
    pub fn diagnostics(&self) -> &Diagnostics {
        &self.diag
    }

    /// Whether the last base torque was clamped at the motor's limit.
    pub fn base_saturated(&self) -> bool {
        self.base_saturated
    }

    /// A of the closed loop s_dot = A s, s = (q, q_dot, integral), on the exact model with no
    /// input clamped, at rest: q_dd = w, so A = [[0, I, 0], [-K_p, -K_d, K_i], [-I, 0, 0]] and
    /// its eigenvalues are the roots of s^3 + K_d s^2 + K_p s + K_i of every coordinate.
    pub fn designed_state_matrix(&self) -> DMatrix<f64> {
        let nd = self.integral.len();
        let mut a = DMatrix::zeros(3 * nd, 3 * nd);
        for i in 0..nd {
            a[(i, nd + i)] = 1.0;
            a[(nd + i, i)] = -self.gains.kp[i];
            a[(nd + i, nd + i)] = -self.gains.kd[i];
            a[(nd + i, 2 * nd + i)] = self.gains.ki[i];
            a[(2 * nd + i, i)] = -1.0;
        }
        a
    }

    fn check_measurement(&self, m: &SpatialMeasurement, r: &Reference) -> Result<()> {
        let nd = self.integral.len();
        check_reference(r, nd)?;
        check_vector("q", m.q, nd)?;
        check_vector("q_dot", m.q_dot, nd)
    }

    fn compute(&mut self, m: &SpatialMeasurement, r: &Reference) -> Result<()> {
        let (nb, nd) = (self.robot.base_dof(), self.integral.len());
        self.robot.evaluate(&mut self.data, m.q, m.q_dot)?;
        // w (seed 003 Eq. 59) and Gamma = M w + d (Eqs. 61, 66)
        for i in 0..nd {
            let (e, ed) = (r.q[i] - m.q[i], r.q_dot[i] - m.q_dot[i]);
            self.diag.w[i] = self.gains.corrected_acceleration(i, r.q_ddot[i], e, ed, self.integral[i]);
        }
        self.w.copy_from_slice(&self.diag.w);
        self.gamma.gemv(1.0, &self.data.mass, &self.w, 0.0);
        if self.options.coriolis {
            self.gamma += &self.data.bias;
        } else {
            // d(q, 0) and the friction at the measured rates, without the velocity products
            self.robot.evaluate(&mut self.static_data, m.q, &self.zeros)?;
            self.gamma += &self.static_data.bias;
            for i in 0..self.robot.n_joints() {
                self.gamma[nb + i] += self.data.planar.friction[i];
            }
            if let Some(b) = self.robot.base() {
                self.gamma[0] += b.viscous * m.q_dot[0];
            }
        }
        // the base row: the base motor, clamped at its limit
        self.base_saturated = false;
        self.base_torque = 0.0;
        if let Some(b) = self.robot.base() {
            self.base_torque = self.gamma[0];
            if let Some(limit) = b.torque_max {
                if self.base_torque.abs() > limit {
                    self.base_torque = limit.copysign(self.base_torque);
                    self.base_saturated = true;
                }
            }
            if !self.base_torque.is_finite() {
                return Err(Error::numerical("base torque", format!("not finite ({})", self.base_torque)));
            }
        }
        // the alpha rows: the planar law's cable side on Z (the in-plane part's)
        self.gamma_alpha.copy_from(&self.gamma.rows(nb, nd - nb));
        let joints = JointReference { alpha: &m.q[nb..], q: &r.q[nb..], q_dot: &r.q_dot[nb..], q_ddot: &r.q_ddot[nb..] };
        self.cables.distribute(&self.robot.drive, &self.data.planar, joints, &mut self.gamma_alpha, &mut self.diag)
    }
}

impl SpatialLaw for SpatialJointCtc {
    fn law_robot(&self) -> &SpatialRobot {
        &self.robot
    }
    fn reference_dim(&self) -> usize {
        self.integral.len()
    }
    fn psi_index(&self) -> Option<usize> {
        self.robot.base().map(|_| 0)
    }
    fn turns_with_base(&self) -> bool {
        true
    }
    fn law_state(&self) -> &[f64] {
        &self.integral
    }
    fn law_set_state(&mut self, state: &[f64]) -> Result<()> {
        check_vector("state", state, self.integral.len())?;
        self.integral.copy_from_slice(state);
        Ok(())
    }
    fn law_state_derivative(&mut self, m: &SpatialMeasurement, r: &Reference, out: &mut [f64]) -> Result<()> {
        self.check_measurement(m, r)?;
        check_vector("state derivative (output)", out, self.integral.len())?;
        for (i, o) in out.iter_mut().enumerate() {
            *o = r.q[i] - m.q[i];
        }
        Ok(())
    }
    fn law_output(&mut self, m: &SpatialMeasurement, r: &Reference) -> Result<()> {
        self.check_measurement(m, r)?;
        self.compute(m, r)
    }
    fn law_step(&mut self, m: &SpatialMeasurement, r: &Reference, dt: f64) -> Result<()> {
        check_dt(dt)?;
        self.check_measurement(m, r)?;
        super::integrate("integral of the error on coordinate", &mut self.integral, dt, |i| r.q[i] - m.q[i])?;
        self.compute(m, r)
    }
    fn tensions(&self) -> &[f64] {
        &self.diag.tensions
    }
    fn base_torque(&self) -> f64 {
        self.base_torque
    }
    fn saturation(&self) -> (&[bool], bool) {
        (&self.diag.saturated, self.base_saturated)
    }
    fn reference_values(&mut self, q: &[f64], _q_dot: &[f64]) -> Result<Vec<f64>> {
        check_vector("q", q, self.integral.len())?;
        Ok(q.to_vec())
    }
    fn boxed_law(&self) -> Box<dyn SpatialLaw + Send + Sync> {
        Box::new(self.clone())
    }
}
