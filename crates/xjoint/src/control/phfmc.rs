//! Pseudo hybrid force/motion control (seed 000 Eqs. 7-12): PID on the
//! position-controlled coordinates (E_p), PI on the force-controlled ones (E_f),
//! through the PCTC projection with lambda_alpha = 0.

use super::task_core::TaskCore;
use super::{check_dt, check_reference, Controller, Diagnostics, Gains, Measurement, Reference, TensionLimits};
use crate::error::{check_vector, Error, Result};
use crate::model::{Data, Outputs, Robot};

/// The force law of seed 000 Eq. 9, h = f_d + K_p2 (f_d - f) + K_i2 int (f_d - f), from the
/// desired and measured forces and the error's integral; the planar PHFMC and the spatial one
/// (`spatial_force.rs`) share it.
pub(crate) fn force_command(desired: f64, kp: f64, ki: f64, measured: f64, integral: f64) -> f64 {
    desired + kp * (desired - measured) + ki * integral
}

/// Pseudo hybrid force/motion control (seed 000 Eqs. 7-12).
#[derive(Clone, Debug)]
pub struct Phfmc {
    pub(super) core: TaskCore,
    /// Indices into `outputs` of the position-controlled coordinates (E_p).
    pub(super) position: Vec<usize>,
    /// Indices into `outputs` of the force-controlled coordinates (E_f).
    pub(super) force: Vec<usize>,
    pub(super) gains: Gains,
    /// Force gains K_p2 and K_i2 (seed 000 Eq. 9).
    kp_force: Vec<f64>,
    ki_force: Vec<f64>,
    /// Use the measured force along the position-controlled coordinates as f_qp (friction along the wall).
    tangential_force: bool,
    /// [integral of the position error (p), integral of the force error (f)]
    state: Vec<f64>,
    pub(super) diag: Diagnostics,
}

impl Phfmc {
    /// `force_coords`: the coordinates of `outputs` that are force-controlled
    /// (e.g. "x" against a vertical wall); the others are position-controlled.
    #[allow(clippy::too_many_arguments)]
    pub fn new(
        robot: &Robot,
        outputs: Outputs,
        force_coords: Outputs,
        gains: Gains,
        kp_force: Vec<f64>,
        ki_force: Vec<f64>,
        tangential_force: bool,
        limits: TensionLimits,
    ) -> Result<Self> {
        let core = TaskCore::new(robot, outputs, limits)?;
        let mut force = Vec::new();
        for row in force_coords.rows() {
            match outputs.rows().iter().position(|r| r == row) {
                Some(k) => force.push(k),
                None => return Err(Error::input("force_outputs", "each force-controlled coordinate must be one of the outputs")),
            }
        }
        let position: Vec<usize> = (0..outputs.len()).filter(|k| !force.contains(k)).collect();
        if position.is_empty() {
            return Err(Error::input("force_outputs", "at least one coordinate must stay position-controlled"));
        }
        gains.check(position.len())?;
        check_vector("kp_force", &kp_force, force.len())?;
        check_vector("ki_force", &ki_force, force.len())?;
        let nc = robot.n_cables();
        let dim = position.len() + force.len();
        Ok(Phfmc {
            core,
            diag: Diagnostics::new(nc, nc - 1, position.len()),
            state: vec![0.0; dim],
            position,
            force,
            gains,
            kp_force,
            ki_force,
            tangential_force,
        })
    }

    fn measured(&self, m: &Measurement, k: usize) -> f64 {
        let row = self.core.outputs.rows()[k];
        m.force(row)
    }

    fn check_ref(&self, r: &Reference) -> Result<()> {
        check_reference(r, self.core.outputs.len())?;
        match r.force {
            Some(f) => check_vector("reference force", f, self.force.len()),
            None => Err(Error::input("reference force", "PHFMC needs the desired force of each force-controlled coordinate")),
        }
    }

    fn compute_output(&mut self, m: &Measurement, r: &Reference) -> Result<()> {
        let np = self.position.len();
        let fd = r.force.unwrap_or(&[]);
        let c = &mut self.core;
        // seed 000 Eq. 9: w_qp (PID) and h_qf (PI on the measured force)
        c.tmp_m.fill(0.0);
        for (i, &k) in self.position.iter().enumerate() {
            let e = r.q[k] - c.q[k];
            let ed = r.q_dot[k] - c.q_dot[k];
            let w = self.gains.corrected_acceleration(i, r.q_ddot[k], e, ed, self.state[i]);
            self.diag.w[i] = w;
            c.tmp_m[k] = w; // E_p w_qp
        }
        for k in 0..c.tmp_m.len() {
            c.tmp_m[k] -= c.jdot[k];
        }
        c.jpinv_tmp_m()?;
        // f_q = E_f h_qf + E_p f_qp in the (x, y, gamma) order
        let mut force = [0.0; 3];
        for (i, &k) in self.force.iter().enumerate() {
            let row = c.outputs.rows()[k];
            let measured = m.force(row);
            force[row] = force_command(fd[i], self.kp_force[i], self.ki_force[i], measured, self.state[np + i]);
        }
        if self.tangential_force {
            for &k in &self.position {
                let row = c.outputs.rows()[k];
                force[row] = m.force(row);
            }
        }
        // Gamma = P (M J^+ (E_p w - Jdot alpha_dot) + d - J^T (E_f h + E_p f_qp)) (seed 000 Eq. 12)
        c.pctc_torque(force);
        c.project()?;
        c.gamma.gemv(1.0, &c.p, &c.tmp_n2, 0.0);
        c.distribute(false, &mut self.diag)
    }

    fn derivative_into(&self, m: &Measurement, r: &Reference, out: &mut [f64]) {
        let np = self.position.len();
        for (i, &k) in self.position.iter().enumerate() {
            out[i] = r.q[k] - self.core.q[k];
        }
        let fd = r.force.unwrap_or(&[]);
        for (i, &k) in self.force.iter().enumerate() {
            out[np + i] = fd[i] - self.measured(m, k);
        }
    }
}

impl Controller for Phfmc {
    vector_state!(state);
    fn adopt_evaluation(&mut self, data: &Data) -> bool {
        self.core.adopt(data)
    }
    fn state_derivative(&mut self, m: &Measurement, r: &Reference, out: &mut [f64]) -> Result<()> {
        self.check_ref(r)?;
        check_vector("state derivative (output)", out, self.state.len())?;
        self.core.evaluate(m)?;
        self.derivative_into(m, r, out);
        Ok(())
    }
    fn output(&mut self, m: &Measurement, r: &Reference) -> Result<&[f64]> {
        self.check_ref(r)?;
        self.core.evaluate(m)?;
        self.compute_output(m, r)?;
        Ok(&self.diag.tensions)
    }
    fn step(&mut self, m: &Measurement, r: &Reference, dt: f64) -> Result<&[f64]> {
        check_dt(dt)?;
        self.check_ref(r)?;
        self.core.evaluate(m)?;
        let np = self.position.len();
        let fd = r.force.unwrap_or(&[]);
        // the position integrals, then the force integrals: [position errors, force errors]
        let (position, force, q) = (&self.position, &self.force, &self.core.q);
        let measured: [f64; 3] = std::array::from_fn(|i| force.get(i).map_or(0.0, |&k| self.measured(m, k)));
        let rate = |i: usize| if i < np { r.q[position[i]] - q[position[i]] } else { fd[i - np] - measured[i - np] };
        super::integrate("integral of the position and force errors, entry", &mut self.state, dt, rate)?;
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
        self.core.outputs.len()
    }
}
