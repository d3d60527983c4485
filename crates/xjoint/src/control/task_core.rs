//! What the task-space laws share (task CTC, PCTC, PHFMC, admittance): the
//! controller's own model evaluation, the task quantities q, q', J, J' alpha',
//! the projection P and PZ (seed 001 §4.1), the pseudo-inverses and the call
//! to the tension distribution, on buffers allocated once.

use nalgebra::{DMatrix, DVector};

use super::tension::{Tda, UpperBound};
use super::{solve_spd, Diagnostics, Measurement, TensionLimits};
use crate::error::{Error, Result};
use crate::math::DominantSubspace;
use crate::model::{Data, Outputs, Robot, Wrench};

/// Buffers and computations shared by the task-space laws.
#[derive(Clone, Debug)]
pub(super) struct TaskCore {
    pub(super) robot: Robot,
    pub(super) data: Data,
    pub(super) outputs: Outputs,
    pub(super) limits: TensionLimits,
    pub(super) tda: Tda,
    // task quantities
    pub(super) q: DVector<f64>,
    pub(super) q_dot: DVector<f64>,
    pub(super) jq: DMatrix<f64>,
    pub(super) jdot: DVector<f64>,
    // projection
    pub(super) subspace: DominantSubspace,
    pub(super) p: DMatrix<f64>,
    pub(super) pz: DMatrix<f64>,
    // pseudo-inverse and dynamics
    pub(super) jjt: DMatrix<f64>,
    pub(super) tmp_m: DVector<f64>,
    pub(super) tmp_n: DVector<f64>,
    pub(super) tmp_n2: DVector<f64>,
    pub(super) minv_z: DMatrix<f64>,
    pub(super) a_ctc: DMatrix<f64>,
    pub(super) gamma: DVector<f64>,
    pub(super) lower: Vec<f64>,
    pub(super) upper: Vec<f64>,
    /// `data` holds a complete evaluation at data.alpha, data.alpha_dot.
    pub(super) evaluated: bool,
}

impl TaskCore {
    pub(super) fn new(robot: &Robot, outputs: Outputs, limits: TensionLimits) -> Result<Self> {
        limits.check()?;
        let (n, nc, m) = (robot.n_joints(), robot.n_cables(), outputs.len());
        if nc < 2 {
            return Err(Error::input("robot", "a controller needs at least two cables"));
        }
        if m + 1 != nc {
            return Err(Error::input(
                "outputs",
                format!("{m} controlled coordinate(s) given; this robot controls n_cables - 1 = {}", nc - 1),
            ));
        }
        if m > n {
            return Err(Error::input("outputs", format!("{m} coordinates for {n} joints")));
        }
        Ok(TaskCore {
            robot: robot.clone(),
            data: robot.create_data(),
            outputs,
            tda: Tda::new(nc),
            q: DVector::zeros(m),
            q_dot: DVector::zeros(m),
            jq: DMatrix::zeros(m, n),
            jdot: DVector::zeros(m),
            subspace: DominantSubspace::new(n, nc),
            p: DMatrix::zeros(nc - 1, n),
            pz: DMatrix::zeros(nc - 1, nc),
            jjt: DMatrix::zeros(m, m),
            tmp_m: DVector::zeros(m),
            tmp_n: DVector::zeros(n),
            tmp_n2: DVector::zeros(n),
            minv_z: DMatrix::zeros(n, nc),
            a_ctc: DMatrix::zeros(m, nc),
            gamma: DVector::zeros(nc - 1),
            lower: vec![limits.f_min; nc],
            upper: vec![limits.f_max.unwrap_or(f64::INFINITY); nc],
            evaluated: false,
            limits,
        })
    }

    /// Evaluates the model and the task quantities at the measurement.
    pub(super) fn evaluate(&mut self, m: &Measurement) -> Result<()> {
        // `output` and `state_derivative` at the same measurement share one evaluation
        // (the task quantities below depend on alpha and alpha_dot only)
        let same = self.evaluated && self.data.alpha.as_slice() == m.alpha && self.data.alpha_dot.as_slice() == m.alpha_dot;
        if !same {
            self.evaluated = false;
            self.robot.evaluate_for_control(&mut self.data, m.alpha, m.alpha_dot)?;
            self.task_quantities();
        }
        Wrench::from_option("f_ext", m.f_ext)?;
        Ok(())
    }

    /// q, q_dot, J_q and J_dot alpha_dot of the controlled coordinates from the
    /// evaluation in `data` (at data.alpha, data.alpha_dot), which then counts as this law's.
    pub(super) fn task_quantities(&mut self) {
        let n = self.robot.n_joints();
        for (k, &row) in self.outputs.rows().iter().enumerate() {
            self.q[k] = self.data.ee[row];
            self.jdot[k] = self.data.jacobian_dot_alpha_dot[row];
            let mut v = 0.0;
            for i in 0..n {
                self.jq[(k, i)] = self.data.jacobian[(row, i)];
                v += self.data.jacobian[(row, i)] * self.data.alpha_dot[i];
            }
            self.q_dot[k] = v;
        }
        self.evaluated = true;
    }

    /// Takes another evaluation of this robot (see [`Controller::adopt_evaluation`]).
    pub(super) fn adopt(&mut self, data: &Data) -> bool {
        if !data.is_evaluated() || !self.data.copy_from(data) {
            return false;
        }
        self.task_quantities();
        true
    }

    /// P: an orthonormal basis of the N_c - 1 dominant left singular vectors
    /// of Z (seed 001 §4.1), as rows; PZ. Any basis of that subspace gives the
    /// same tensions through the TDA, so the basis itself does not matter.
    pub(super) fn project(&mut self) -> Result<()> {
        self.subspace.compute(&self.data.z, &mut self.p)?;
        self.pz.gemm(1.0, &self.p, &self.data.z, 0.0);
        Ok(())
    }

    /// tmp_n <- J^+ v = J^T (J J^T)^-1 v, for v in tmp_m.
    pub(super) fn jpinv_tmp_m(&mut self) -> Result<()> {
        let m = self.jq.nrows();
        for i in 0..m {
            for k in 0..=i {
                let v = self.jq.row(i).dot(&self.jq.row(k));
                self.jjt[(i, k)] = v;
                self.jjt[(k, i)] = v;
            }
        }
        solve_spd(&mut self.jjt, &mut self.tmp_m, "J J^T")?;
        self.tmp_n.gemv_tr(1.0, &self.jq, &self.tmp_m, 0.0);
        Ok(())
    }

    /// tmp_n2 <- M tmp_n + d - J^T f (f: force on the robot in the full x, y, gamma order).
    pub(super) fn pctc_torque(&mut self, force: [f64; 3]) {
        self.tmp_n2.gemv(1.0, &self.data.mass, &self.tmp_n, 0.0);
        self.tmp_n2 += &self.data.bias;
        let n = self.robot.n_joints();
        for (row, fr) in force.iter().enumerate() {
            if *fr != 0.0 {
                for i in 0..n {
                    self.tmp_n2[i] -= self.data.jacobian[(row, i)] * fr;
                }
            }
        }
    }

    /// Tensions from the TDA on (A, Gamma); fills the diagnostics.
    pub(super) fn distribute(&mut self, use_ctc_matrix: bool, diag: &mut Diagnostics) -> Result<()> {
        let a = if use_ctc_matrix { &self.a_ctc } else { &self.pz };
        let upper = if self.limits.f_max.is_some() { Some(&self.upper[..]) } else { None };
        let d = self.tda.solve(a, self.gamma.as_slice(), &self.lower, upper, UpperBound::Saturate)?;
        diag.tensions.copy_from_slice(d.tensions.as_slice());
        diag.gamma.copy_from_slice(self.gamma.as_slice());
        diag.lambda = d.lambda;
        diag.min_cable = d.min_cable;
        diag.saturated.copy_from_slice(&d.saturated);
        Ok(())
    }
}
