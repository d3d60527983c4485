//! Admittance control (seed 000 Eqs. 31-35): a reference driven by the
//! measured force through a mass-damper-spring (Eq. 33, [`admittance_offset_acceleration`]),
//! on top of the PCTC at the end effector ([`Admittance`]: the wall setting K_d > 0, the
//! cobot setting K_d = 0), or along the contact normal of a point of any link on top of
//! the joint-space CTC ([`LinkAdmittance`]: a middle link pushing an object with a set force).

use super::joint_ctc::{JointCtc, JointCtcOptions};
use super::task::{TaskController, TaskLaw};
use super::{check_dt, check_reference, Controller, Diagnostics, Gains, Measurement, Reference, TensionLimits};
use crate::error::{check_vector, Error, Result};
use crate::model::contact::Body;
use crate::model::{Data, Outputs, Robot};

/// Seed 000 Eq. 33 for one coordinate, written on the offset e = q_r - q_d of the
/// admittance reference from the desired one: M_d e'' + D_d e' + K_d e = f - f_d, with
/// `force_error` = f - f_d (f the measured force on the robot along the coordinate, f_d
/// the desired one, 0 for the end-effector admittance); returns e''.
#[inline]
pub fn admittance_offset_acceleration(m_d: f64, d_d: f64, k_d: f64, force_error: f64, e: f64, e_dot: f64) -> f64 {
    (force_error - d_d * e_dot - k_d * e) / m_d
}

fn check_admittance_parameters(m_d: &[f64], d_d: &[f64], k_d: &[f64]) -> Result<()> {
    if let Some(v) = m_d.iter().find(|v| !(**v > 0.0)) {
        return Err(Error::input("M_d", format!("must be > 0, got {v}")));
    }
    if d_d.iter().chain(k_d.iter()).any(|v| !(*v >= 0.0)) {
        return Err(Error::input("D_d / K_d", "must be >= 0"));
    }
    Ok(())
}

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
    r.q_ddot[k] + admittance_offset_acceleration(m_d, d_d, k_d, f, qr - r.q[k], qrd - r.q_dot[k])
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
        check_admittance_parameters(&m_d, &d_d, &k_d)?;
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

/// A point of one of the robot's bodies (`model::contact`), the point at `s` in [0, 1]
/// along the body's core segment (a circle's centre for a circle).
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct LinkPoint {
    /// The body ([`crate::model::contact::ContactModel::bodies`]).
    pub body: Body,
    /// Where along its core segment, 0 at its first end, 1 at its second.
    pub s: f64,
}

impl LinkPoint {
    /// The point's position [m] and its Jacobian along `direction` (direction . J, n values,
    /// into `out`) at the evaluated `data`.
    fn along(&self, data: &Data, direction: [f64; 2], out: &mut [f64]) -> f64 {
        let ends = self.body.ends(data);
        for (j, o) in out.iter_mut().enumerate() {
            let (column, _) = self.body.columns(data, ends, self.s, j);
            *o = direction[0] * column[0] + direction[1] * column[1];
        }
        let p = [ends.0[0] + self.s * (ends.1[0] - ends.0[0]), ends.0[1] + self.s * (ends.1[1] - ends.0[1])];
        direction[0] * p[0] + direction[1] * p[1]
    }
}

/// Admittance control of a link's contact force (seed 000 Eq. 33 on one coordinate) on
/// top of the joint-space CTC (seed 003 Eqs. 59-66) of a fully actuated robot.
///
/// The coordinate is u = n . p(alpha), p a point of a link ([`LinkPoint`]) and n the
/// contact normal (from the obstacle to the link, the direction the obstacle pushes it);
/// the force on it is the measured force on the link along n (`Measurement::f_ext` as
/// [f_x, f_y] in the base frame: in `sim::simulate`, the pushed obstacle's force on the robot,
/// `sim::ForceSensor::Obstacle`, or the contacts of chosen bodies, `sim::ForceSensor::Bodies`).
/// The reference is the desired joint motion alpha_d and, in `Reference::force`, the
/// desired force f_d of the obstacle on the link along n (the push the link exerts, > 0;
/// none: 0). The offset e = u_r - u_d of the admittance reference follows Eq. 33,
/// M_d e'' + D_d e' + K_d e = n . f - f_d ([`admittance_offset_acceleration`]), and moves
/// the joint reference along the least-norm joint motion of the coordinate:
/// alpha_r = alpha_d + J_u^+ e (J_u = n^T J_p at alpha_d, J_u^+ = J_u^T / (J_u J_u^T)),
/// with its rates e' and e'' likewise; the joint CTC tracks alpha_r. With K_d = 0 a rest
/// needs e' = 0 and e'' = 0, so n . f = f_d: the link holds the set force whatever the
/// contact's stiffness; the other joint motions follow alpha_d.
///
/// State: [e, e', the joint CTC's integrals (n)].
#[derive(Clone, Debug)]
pub struct LinkAdmittance {
    joint: JointCtc,
    point: LinkPoint,
    normal: [f64; 2],
    m_d: f64,
    d_d: f64,
    k_d: f64,
    /// [e, e', joint integrals]
    combined: Vec<f64>,
    e_ddot: f64,
    data: Data,
    /// J_u^+ at alpha_d.
    pinv: Vec<f64>,
    alpha_r: Vec<f64>,
    alpha_r_dot: Vec<f64>,
    alpha_r_ddot: Vec<f64>,
    zeros: Vec<f64>,
}

impl LinkAdmittance {
    /// The law on `point` along `normal` (normalised) with the joint CTC's `gains`, `limits` and
    /// `options`, and the admittance's M_d (> 0) [kg], D_d [N s/m] and K_d [N/m] (>= 0); errors on
    /// a point off its body (s outside [0, 1]), a zero or non-finite normal, bad parameters,
    /// and as [`JointCtc::new`] (a fully actuated robot).
    #[allow(clippy::too_many_arguments)]
    pub fn new(
        robot: &Robot,
        point: LinkPoint,
        normal: [f64; 2],
        m_d: f64,
        d_d: f64,
        k_d: f64,
        gains: Gains,
        limits: TensionLimits,
        options: JointCtcOptions,
    ) -> Result<Self> {
        if !(point.s >= 0.0 && point.s <= 1.0) {
            return Err(Error::input("point.s", format!("must be in [0, 1] (along the body), got {}", point.s)));
        }
        let norm = normal[0].hypot(normal[1]);
        if !(norm > 0.0 && norm.is_finite()) {
            return Err(Error::input("normal", format!("must be a finite non-zero vector, got {normal:?}")));
        }
        check_admittance_parameters(&[m_d], &[d_d], &[k_d])?;
        for (name, v) in [("M_d", m_d), ("D_d", d_d), ("K_d", k_d)] {
            if !v.is_finite() {
                return Err(Error::input(name, format!("must be finite, got {v}")));
            }
        }
        let n = robot.n_joints();
        if point.body.p0.frame > n || point.body.p1.frame > n {
            return Err(Error::input("point.body", format!("is a body of a robot with more than {n} joints")));
        }
        let joint = JointCtc::new(robot, gains, limits, options)?;
        Ok(LinkAdmittance {
            joint,
            point,
            normal: [normal[0] / norm, normal[1] / norm],
            m_d,
            d_d,
            k_d,
            combined: vec![0.0; 2 + n],
            e_ddot: 0.0,
            data: robot.create_data(),
            pinv: vec![0.0; n],
            alpha_r: vec![0.0; n],
            alpha_r_dot: vec![0.0; n],
            alpha_r_ddot: vec![0.0; n],
            zeros: vec![0.0; n],
        })
    }

    /// The admittance offset e = u_r - u_d [m] and its rate [m/s].
    pub fn offset(&self) -> (f64, f64) {
        (self.combined[0], self.combined[1])
    }

    /// The joint reference alpha_r the joint CTC tracks (at the last call).
    pub fn joint_reference(&self) -> &[f64] {
        &self.alpha_r
    }

    /// The unit contact normal the law acts along.
    pub fn normal(&self) -> [f64; 2] {
        self.normal
    }

    /// The measured force on the link along the normal, less the desired one.
    fn force_error(&self, m: &Measurement, r: &Reference) -> Result<f64> {
        let f = self.normal[0] * m.force(0) + self.normal[1] * m.force(1);
        let f_d = match r.force {
            None => 0.0,
            Some([f_d]) if f_d.is_finite() => *f_d,
            Some(other) => {
                return Err(Error::input("force reference", format!("expected one finite force [N] along the normal, got {other:?}")))
            }
        };
        Ok(f - f_d)
    }

    /// J_u^+ at alpha_d (the reference's joint angles).
    fn pseudo_inverse(&mut self, r: &Reference) -> Result<()> {
        self.joint.model().evaluate_for_control(&mut self.data, r.q, &self.zeros)?;
        self.point.along(&self.data, self.normal, &mut self.pinv);
        let jj: f64 = self.pinv.iter().map(|v| v * v).sum();
        if !(jj > 1e-18) {
            return Err(Error::numerical("link admittance", "the link point cannot move along the normal at this pose (J_u = 0)"));
        }
        self.pinv.iter_mut().for_each(|v| *v /= jj);
        Ok(())
    }

    /// e'' from Eq. 33 at the current state (and J_u^+ at the reference).
    fn offset_acceleration(&mut self, m: &Measurement, r: &Reference) -> Result<()> {
        check_reference(r, self.pinv.len())?;
        self.pseudo_inverse(r)?;
        let (e, e_dot) = (self.combined[0], self.combined[1]);
        self.e_ddot = admittance_offset_acceleration(self.m_d, self.d_d, self.k_d, self.force_error(m, r)?, e, e_dot);
        Ok(())
    }

    /// alpha_r and its rates from e, e', e'' (J_u^+ held at alpha_d).
    fn fill_joint_reference(&mut self, r: &Reference) {
        let (e, e_dot, e_ddot) = (self.combined[0], self.combined[1], self.e_ddot);
        for i in 0..self.pinv.len() {
            self.alpha_r[i] = r.q[i] + self.pinv[i] * e;
            self.alpha_r_dot[i] = r.q_dot[i] + self.pinv[i] * e_dot;
            self.alpha_r_ddot[i] = r.q_ddot[i] + self.pinv[i] * e_ddot;
        }
    }
}

impl Controller for LinkAdmittance {
    fn n_state(&self) -> usize {
        self.combined.len()
    }
    fn state(&self) -> &[f64] {
        &self.combined
    }
    fn set_state(&mut self, state: &[f64]) -> Result<()> {
        check_vector("controller state", state, self.combined.len())?;
        self.joint.set_state(&state[2..])?;
        self.combined.copy_from_slice(state);
        Ok(())
    }
    fn reset(&mut self) {
        self.joint.reset();
        self.combined.fill(0.0);
    }
    fn state_derivative(&mut self, m: &Measurement, r: &Reference, out: &mut [f64]) -> Result<()> {
        check_vector("state derivative (output)", out, self.combined.len())?;
        self.offset_acceleration(m, r)?;
        self.fill_joint_reference(r);
        out[0] = self.combined[1];
        out[1] = self.e_ddot;
        let inner = Reference { q: &self.alpha_r, q_dot: &self.alpha_r_dot, q_ddot: &self.alpha_r_ddot, force: None };
        self.joint.state_derivative(m, &inner, &mut out[2..])
    }
    fn output(&mut self, m: &Measurement, r: &Reference) -> Result<&[f64]> {
        self.offset_acceleration(m, r)?;
        self.fill_joint_reference(r);
        let inner = Reference { q: &self.alpha_r, q_dot: &self.alpha_r_dot, q_ddot: &self.alpha_r_ddot, force: None };
        self.joint.output(m, &inner)
    }
    fn step(&mut self, m: &Measurement, r: &Reference, dt: f64) -> Result<&[f64]> {
        check_dt(dt)?;
        self.offset_acceleration(m, r)?;
        // as the end-effector admittance: e' from e'', then e from the new e'
        let v = self.combined[1] + self.e_ddot * dt;
        let p = self.combined[0] + v * dt;
        if !(v.is_finite() && p.is_finite()) {
            return Err(super::state_overflow("link admittance offset", 0, self.e_ddot));
        }
        (self.combined[0], self.combined[1]) = (p, v);
        self.fill_joint_reference(r);
        let LinkAdmittance { joint, combined, alpha_r, alpha_r_dot, alpha_r_ddot, .. } = self;
        let inner = Reference { q: alpha_r, q_dot: alpha_r_dot, q_ddot: alpha_r_ddot, force: None };
        joint.step(m, &inner, dt)?;
        combined[2..].copy_from_slice(joint.state());
        Ok(&joint.diagnostics().tensions)
    }
    fn diagnostics(&self) -> &Diagnostics {
        self.joint.diagnostics()
    }
    fn model(&self) -> &Robot {
        self.joint.model()
    }
    fn reference_dim(&self) -> usize {
        self.pinv.len()
    }
}
