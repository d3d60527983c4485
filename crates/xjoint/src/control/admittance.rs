//! Admittance control on top of the PCTC (seed 000 Eqs. 31-35): a reference
//! driven by the measured force through a mass-damper-spring (Eq. 33), the wall
//! setting (K_d > 0) and the cobot setting (K_d = 0).

use super::task::{TaskController, TaskLaw};
use super::{check_dt, check_reference, Controller, Diagnostics, Gains, Measurement, Reference, TensionLimits};
use crate::error::{check_vector, Error, Result};
use crate::model::{Data, Outputs, Robot};

/// Seed 000 Eq. 33 along coordinate `k`, M_d (q_r'' - q_d'') + D_d (q_r' - q_d') + K_d (q_r - q_d) = f,
/// solved for q_r'': `reference_state` is [q_r (n), q_r' (n)], `r` the desired motion q_d, `f`
/// the measured force along the coordinate. The planar law and the spatial one
/// (`spatial_force.rs`) share it.
#[allow(clippy::too_many_arguments)]
pub(crate) fn admittance_acceleration(
    m_d: f64,
    d_d: f64,
    k_d: f64,
    reference_state: &[f64],
    n: usize,
    k: usize,
    r: &Reference,
    f: f64,
) -> f64 {
    let (qr, qrd) = (reference_state[k], reference_state[n + k]);
    r.q_ddot[k] + (f - d_d * (qrd - r.q_dot[k]) - k_d * (qr - r.q[k])) / m_d
}

/// Admittance control on top of the PCTC (seed 000 Eqs. 32-35): the PCTC
/// follows a reference q^r driven by the measured force through
/// M_d (q_r'' - q_d'') + D_d (q_r' - q_d') + K_d (q_r - q_d) = f_q.
/// Cobot mode: K_d = 0 and a constant desired position.
#[derive(Clone, Debug)]
pub struct Admittance {
    pctc: TaskController,
    m_d: Vec<f64>,
    d_d: Vec<f64>,
    k_d: Vec<f64>,
    /// [q_r (m), q_r' (m)]
    reference_state: Vec<f64>,
    started: bool,
    q_r_ddot: Vec<f64>,
    /// [q_r, q_r', PID integral], the state seen through the Controller interface.
    combined: Vec<f64>,
}

impl Admittance {
    /// The law on the coordinates `outputs`, with the PCTC's `gains` and, per coordinate, the
    /// desired inertia `m_d` (> 0), damping `d_d` and stiffness `k_d` (>= 0) of seed 000 Eq. 33;
    /// errors on a wrong length, a non-finite value or a wrong sign, and as [`TaskController::new`].
    pub fn new(
        robot: &Robot,
        outputs: Outputs,
        gains: Gains,
        m_d: Vec<f64>,
        d_d: Vec<f64>,
        k_d: Vec<f64>,
        limits: TensionLimits,
    ) -> Result<Self> {
        let m = outputs.len();
        check_vector("M_d", &m_d, m)?;
        check_vector("D_d", &d_d, m)?;
        check_vector("K_d", &k_d, m)?;
        if let Some(v) = m_d.iter().find(|v| **v <= 0.0) {
            return Err(Error::input("M_d", format!("must be > 0, got {v}")));
        }
        if d_d.iter().chain(k_d.iter()).any(|v| *v < 0.0) {
            return Err(Error::input("D_d / K_d", "must be >= 0"));
        }
        let pctc = TaskController::new(robot, TaskLaw::Pctc, outputs, gains, limits)?;
        Ok(Admittance {
            pctc,
            m_d,
            d_d,
            k_d,
            reference_state: vec![0.0; 2 * m],
            started: false,
            q_r_ddot: vec![0.0; m],
            combined: vec![0.0; 3 * m],
        })
    }

    /// The admittance reference position q_r (one value per controlled coordinate; its rate
    /// q_r_dot follows it in the state).
    pub fn reference_position(&self) -> &[f64] {
        &self.reference_state[..self.m_d.len()]
    }

    fn force_on(&self, m: &Measurement, k: usize) -> f64 {
        let row = self.pctc.core.outputs.rows()[k];
        m.force(row)
    }

    /// q_r'' from Eq. 33 at the current reference state.
    fn reference_acceleration(&mut self, m: &Measurement, r: &Reference) {
        let n = self.m_d.len();
        for k in 0..n {
            let f = self.force_on(m, k);
            self.q_r_ddot[k] = admittance_acceleration(self.m_d[k], self.d_d[k], self.k_d[k], &self.reference_state, n, k, r, f);
        }
    }

    fn pctc_output(&mut self, m: &Measurement) -> Result<()> {
        let n = self.m_d.len();
        let (q, rest) = self.reference_state.split_at(n);
        let reference = Reference { q, q_dot: &rest[..n], q_ddot: &self.q_r_ddot, force: None };
        self.pctc.compute_output(m, &reference)
    }

    fn refresh_combined(&mut self) {
        let n = self.m_d.len();
        self.combined[..2 * n].copy_from_slice(&self.reference_state);
        self.combined[2 * n..].copy_from_slice(&self.pctc.integral);
    }

    fn start_if_needed(&mut self, r: &Reference) {
        if !self.started {
            let n = self.m_d.len();
            self.reference_state[..n].copy_from_slice(r.q);
            self.reference_state[n..].copy_from_slice(r.q_dot);
            self.started = true;
            self.refresh_combined();
        }
    }
}

impl Controller for Admittance {
    fn adopt_evaluation(&mut self, data: &Data) -> bool {
        self.pctc.core.adopt(data)
    }
    fn n_state(&self) -> usize {
        3 * self.m_d.len()
    }
    fn state(&self) -> &[f64] {
        &self.combined
    }
    fn set_state(&mut self, state: &[f64]) -> Result<()> {
        let n = self.m_d.len();
        check_vector("controller state", state, 3 * n)?;
        self.reference_state.copy_from_slice(&state[..2 * n]);
        self.pctc.integral.copy_from_slice(&state[2 * n..]);
        self.started = true;
        self.refresh_combined();
        Ok(())
    }
    fn reset(&mut self) {
        self.pctc.reset();
        self.started = false;
        self.refresh_combined();
    }
    fn state_derivative(&mut self, m: &Measurement, r: &Reference, out: &mut [f64]) -> Result<()> {
        let n = self.m_d.len();
        check_reference(r, n)?;
        check_vector("state derivative (output)", out, 3 * n)?;
        self.start_if_needed(r);
        self.pctc.core.evaluate(m)?;
        self.reference_acceleration(m, r);
        for k in 0..n {
            out[k] = self.reference_state[n + k];
            out[n + k] = self.q_r_ddot[k];
            out[2 * n + k] = self.reference_state[k] - self.pctc.core.q[k];
        }
        Ok(())
    }
    fn output(&mut self, m: &Measurement, r: &Reference) -> Result<&[f64]> {
        check_reference(r, self.m_d.len())?;
        self.start_if_needed(r);
        self.pctc.core.evaluate(m)?;
        self.reference_acceleration(m, r);
        self.pctc_output(m)?;
        Ok(&self.pctc.diag.tensions)
    }
    fn step(&mut self, m: &Measurement, r: &Reference, dt: f64) -> Result<&[f64]> {
        check_dt(dt)?;
        let n = self.m_d.len();
        check_reference(r, n)?;
        self.start_if_needed(r);
        self.pctc.core.evaluate(m)?;
        // seed 000 Eq. 33: q_r'' from the previous q_r, q_r'; then q_r' and q_r
        self.reference_acceleration(m, r);
        // q_r' from q_r'', then q_r from the new q_r', then the PCTC's integral: checked first, so
        // that a failed step leaves the state as it was
        let next = |s: &Self, k: usize| {
            let v = s.reference_state[n + k] + s.q_r_ddot[k] * dt;
            let p = s.reference_state[k] + v * dt;
            (v, p, s.pctc.integral[k] + dt * (p - s.pctc.core.q[k]))
        };
        if let Some(k) = (0..n).find(|&k| {
            let (v, p, i) = next(self, k);
            !(v.is_finite() && p.is_finite() && i.is_finite())
        }) {
            return Err(super::state_overflow("admittance reference of coordinate", k, self.q_r_ddot[k]));
        }
        for k in 0..n {
            (self.reference_state[n + k], self.reference_state[k], self.pctc.integral[k]) = next(self, k);
        }
        self.refresh_combined();
        self.pctc_output(m)?;
        Ok(&self.pctc.diag.tensions)
    }
    fn diagnostics(&self) -> &Diagnostics {
        &self.pctc.diag
    }
    fn model(&self) -> &Robot {
        self.pctc.model()
    }
    fn reference_dim(&self) -> usize {
        self.pctc.reference_dim()
    }
    fn rest_state(&mut self, m: &Measurement, out: &mut [f64]) -> Result<()> {
        let n = self.m_d.len();
        check_vector("rest state (output)", out, 3 * n)?;
        self.pctc.core.evaluate(m)?;
        out.fill(0.0);
        out[..n].copy_from_slice(self.pctc.core.q.as_slice());
        Ok(())
    }
}

impl Admittance {
    /// The PID integral of the underlying PCTC.
    pub fn pctc_state(&self) -> &[f64] {
        &self.pctc.integral
    }
}
