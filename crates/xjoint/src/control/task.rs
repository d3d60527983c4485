//! Task-space computed torque control (CTC, seed 001 Eqs. 10-11) and pseudo
//! computed torque control (PCTC, seed 001 Eqs. 30-32, seed 000 Eq. 35): one
//! [`TaskController`] running either [`TaskLaw`] with a PID on the task error.

use super::task_core::TaskCore;
use super::{check_dt, check_reference, Controller, Diagnostics, Gains, Measurement, Reference, TensionLimits};
use crate::error::{check_vector, Result};
use crate::model::{Data, Outputs, Robot};

/// Which task-space law a [`TaskController`] runs.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub enum TaskLaw {
    /// Computed torque control in task space (seed 001 Eqs. 10-11).
    Ctc,
    /// Pseudo computed torque control (seed 001 Eqs. 30-32).
    Pctc,
}

/// Task-space CTC or PCTC on the coordinates `outputs`, with a PID on the task error.
#[derive(Clone, Debug)]
pub struct TaskController {
    pub(super) core: TaskCore,
    pub(super) law: TaskLaw,
    pub(super) gains: Gains,
    pub(super) integral: Vec<f64>,
    pub(super) diag: Diagnostics,
}

impl TaskController {
    /// `law` on the coordinates `outputs`, with one gain per coordinate; errors unless the robot has
    /// n_cables = outputs + 1 cables and at least as many joints as outputs, on gains of the wrong
    /// length or bad limits.
    pub fn new(robot: &Robot, law: TaskLaw, outputs: Outputs, gains: Gains, limits: TensionLimits) -> Result<Self> {
        let core = TaskCore::new(robot, outputs, limits)?;
        let m = outputs.len();
        gains.check(m)?;
        let nc = robot.n_cables();
        Ok(TaskController { core, law, gains, integral: vec![0.0; m], diag: Diagnostics::new(nc, nc - 1, m) })
    }

    /// w = q_ddot_d + K_p e + K_d e_dot + K_i integral (seed 001 Eq. 10), into diag.w.
    fn corrected_acceleration(&mut self, r: &Reference) {
        for k in 0..self.integral.len() {
            let e = r.q[k] - self.core.q[k];
            let ed = r.q_dot[k] - self.core.q_dot[k];
            self.diag.w[k] = self.gains.corrected_acceleration(k, r.q_ddot[k], e, ed, self.integral[k]);
        }
    }

    pub(super) fn compute_output(&mut self, m: &Measurement, r: &Reference) -> Result<()> {
        self.corrected_acceleration(r);
        let force = m.wrench();
        let c = &mut self.core;
        match self.law {
            TaskLaw::Ctc => {
                // f = (J M^-1 Z)^+ (w - Jdot alpha_dot + J M^-1 (d - J^T f_q)) + lambda n (seed 001 Eq. 11)
                c.data.factor_mass()?;
                c.minv_z.copy_from(&c.data.z);
                c.data.solve_factored_matrix(&mut c.minv_z)?;
                c.a_ctc.gemm(1.0, &c.jq, &c.minv_z, 0.0);
                c.tmp_n.fill(0.0);
                c.pctc_torque(force); // tmp_n2 = d - J^T f_q
                c.data.solve_factored_vector(&mut c.tmp_n2)?;
                c.gamma.gemv(1.0, &c.jq, &c.tmp_n2, 0.0);
                for k in 0..c.gamma.len() {
                    c.gamma[k] += self.diag.w[k] - c.jdot[k];
                }
                c.distribute(true, &mut self.diag)
            }
            TaskLaw::Pctc => {
                // f = (PZ)^+ P (M J^+ (w - Jdot alpha_dot) + d - J^T f_q) + lambda n_PZ (seed 001 Eq. 32, seed 000 Eq. 35)
                c.project()?;
                for k in 0..c.tmp_m.len() {
                    c.tmp_m[k] = self.diag.w[k] - c.jdot[k];
                }
                c.jpinv_tmp_m()?;
                c.pctc_torque(force);
                c.gamma.gemv(1.0, &c.p, &c.tmp_n2, 0.0);
                c.distribute(false, &mut self.diag)
            }
        }
    }
}

impl Controller for TaskController {
    vector_state!(integral);
    fn adopt_evaluation(&mut self, data: &Data) -> bool {
        self.core.adopt(data)
    }
    fn task_law(&self) -> Option<(TaskLaw, Outputs, &Gains)> {
        Some((self.law, self.core.outputs, &self.gains))
    }
    fn state_derivative(&mut self, m: &Measurement, r: &Reference, out: &mut [f64]) -> Result<()> {
        check_reference(r, self.integral.len())?;
        check_vector("state derivative (output)", out, self.integral.len())?;
        self.core.evaluate(m)?;
        for k in 0..out.len() {
            out[k] = r.q[k] - self.core.q[k];
        }
        Ok(())
    }
    fn output(&mut self, m: &Measurement, r: &Reference) -> Result<&[f64]> {
        check_reference(r, self.integral.len())?;
        self.core.evaluate(m)?;
        self.compute_output(m, r)?;
        Ok(&self.diag.tensions)
    }
    fn step(&mut self, m: &Measurement, r: &Reference, dt: f64) -> Result<&[f64]> {
        check_dt(dt)?;
        check_reference(r, self.integral.len())?;
        self.core.evaluate(m)?;
        let q = &self.core.q;
        super::integrate("integral of the error on coordinate", &mut self.integral, dt, |k| r.q[k] - q[k])?;
        self.compute_output(m, r)?;
        Ok(&self.diag.tensions)
    }
    fn diagnostics(&self) -> &Diagnostics {
        &self.diag
    }
    fn model(&self) -> &Robot {
        &self.core.robot
    }
    fn reference_dim(&self) -> usize {
        self.integral.len()
    }
}
