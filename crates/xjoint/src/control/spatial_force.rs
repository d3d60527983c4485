//! Force control of spatial robots against a plane of any orientation (docs/spatial.rst): the
//! laws of `phfmc.rs` (seed 000 Eqs. 7-12) and `admittance.rs` (seed 000 Eqs. 32-35) with a 3D
//! force sensor, the hybrid split along the wall's normal.
//!
//! The wall's frame ([`WallFrame`]): a point o on the plane, the unit normal n (out of the wall,
//! towards the robot) and two tangents t1, t2 = n x t1; R = [t1 t2 n]. The controlled
//! coordinates are the end effector in that frame, s = R^T (p - o) (s_3 the distance from the
//! plane), then any further outputs of [`SpatialOutput`] (`extra`, position-controlled; psi for
//! a robot on its base with one more cable, for instance). The measured force F (on the robot,
//! base frame) is R^T F in the wall's frame.
//!
//! Both laws are the spatial PCTC (`spatial_task.rs`) on the outputs (x, y, z, extra...) in
//! the base frame, the wall frame's quantities turned into the base frame by R (J_s = R^T J_p,
//! so J_s^+ = J_p^+ R and M J_s^+ R^T a = M J_p^+ a: the law is the same in either frame).
//!
//! - PHFMC: s_1, s_2 and the extras position-controlled (PID, w), s_3 force-controlled:
//!   tau_d = M J^+ (E_p w - J_dot q_dot) + d - J^T (E_f h + E_p f_p) (seed 000 Eq. 12) with
//!   h = f_d + K_pf (f_d - f_n) + K_if int (f_d - f_n) (Eq. 9), f_n the measured normal force and
//!   f_p the measured tangential force (with `tangential_force`) or 0. The base row exact, the
//!   cables through the projection and the tension distribution, as the spatial PCTC.
//! - Admittance: the PCTC follows q_r, driven by the measured force through
//!   M_d (q_r'' - q_d'') + D_d (q_r' - q_d') + K_d (q_r - q_d) = f per coordinate of the wall's
//!   frame (f = R^T F; 0 on the extras) (seed 000 Eq. 33). With q_d a distance delta behind the
//!   wall, the robot presses with K_d3 (q_r3 - q_d3) (seed 000 §IV-A).
//!
//! With isotropic PCTC gains on x, y, z (the default) both laws do not depend on how the wall
//! is turned in the base frame, only on the robot's pose relative to it.

use nalgebra::{Matrix3, Vector3};

use super::admittance::admittance_acceleration;
use super::phfmc::force_command;
use super::spatial_law::{SpatialLaw, SpatialMeasurement};
use super::{check_dt, check_reference, Gains, Reference, SpatialOutput, SpatialTaskController, TaskLaw, TensionLimits};
use crate::error::{check_vector, Error, Result};
use crate::model::spatial::SpatialRobot;

/// A plane's frame: a point on it, the unit normal (out of the wall, towards the robot) and the
/// tangents (see the module's text).
#[derive(Clone, Debug, PartialEq)]
pub struct WallFrame {
    /// A point of the plane, the frame's origin o [m].
    pub point: Vector3<f64>,
    /// Columns t1, t2, n.
    pub rotation: Matrix3<f64>,
}

impl WallFrame {
    /// The frame of the plane through `point` with normal `normal` (normalised), t1 the part of
    /// `tangent` normal to it (normalised), t2 = n x t1. Errors on a non-finite value, a zero
    /// normal or a tangent along the normal.
    pub fn new(point: [f64; 3], normal: [f64; 3], tangent: [f64; 3]) -> Result<Self> {
        for (name, v) in [("wall.point", point), ("wall.normal", normal), ("wall.tangent", tangent)] {
            check_vector(name, &v, 3)?;
        }
        let n = Vector3::from(normal);
        if !(n.norm() > 1e-12) {
            return Err(Error::input("wall.normal", "must not be zero"));
        }
        let n = n / n.norm();
        let t = Vector3::from(tangent);
        let t1 = t - n * n.dot(&t);
        if !(t1.norm() > 1e-9 * t.norm().max(1e-300)) || !(t.norm() > 1e-12) {
            return Err(Error::input("wall.tangent", "must not be zero or along the normal"));
        }
        let t1 = t1 / t1.norm();
        let t2 = n.cross(&t1);
        Ok(WallFrame { point: Vector3::from(point), rotation: Matrix3::from_columns(&[t1, t2, n]) })
    }

    /// The unit normal n.
    pub fn normal(&self) -> Vector3<f64> {
        self.rotation.column(2).into()
    }

    /// A point's coordinates in the frame, R^T (p - o): s_3 is its distance from the plane
    /// (negative behind it).
    pub fn coordinates(&self, p: &Vector3<f64>) -> Vector3<f64> {
        self.rotation.transpose() * (p - self.point)
    }

    /// The point of base-frame coordinates from its coordinates in the frame, o + R s.
    pub fn point_of(&self, s: &Vector3<f64>) -> Vector3<f64> {
        self.point + self.rotation * s
    }
}

/// The spatial PCTC on (x, y, z, extra...) in the base frame, which both laws drive.
fn inner_pctc(robot: &SpatialRobot, extra: &[SpatialOutput], gains: Gains, limits: TensionLimits) -> Result<SpatialTaskController> {
    if let Some(o) = extra.iter().find(|o| matches!(o, SpatialOutput::X | SpatialOutput::Y | SpatialOutput::Z)) {
        return Err(Error::input("extra", format!("'{}' is one of the wall frame's coordinates already", o.name())));
    }
    let mut outputs = vec![SpatialOutput::X, SpatialOutput::Y, SpatialOutput::Z];
    outputs.extend_from_slice(extra);
    SpatialTaskController::new(robot, TaskLaw::Pctc, &outputs, gains, limits)
}

/// The controlled coordinates (wall frame, then the extras) of the PCTC's outputs (base frame)
/// and their rates: (values, rates).
fn wall_coordinates(frame: &WallFrame, y: &[f64], y_dot: &[f64], s: &mut [f64], s_dot: &mut [f64]) {
    let p = frame.coordinates(&Vector3::new(y[0], y[1], y[2]));
    let v = frame.rotation.transpose() * Vector3::new(y_dot[0], y_dot[1], y_dot[2]);
    s[..3].copy_from_slice(p.as_slice());
    s_dot[..3].copy_from_slice(v.as_slice());
    s[3..].copy_from_slice(&y[3..]);
    s_dot[3..].copy_from_slice(&y_dot[3..]);
}

/// Turns the first three entries (a vector in the wall's frame) into the base frame, R a.
fn to_base(frame: &WallFrame, a: &mut [f64]) {
    let b = frame.rotation * Vector3::new(a[0], a[1], a[2]);
    a[..3].copy_from_slice(b.as_slice());
}

/// The measured force in the wall's frame, R^T F.
fn measured_in_wall(frame: &WallFrame, m: &SpatialMeasurement) -> Vector3<f64> {
    frame.rotation.transpose() * Vector3::from(m.force_or_zero())
}

/// Pseudo hybrid force/motion control on a spatial robot against a plane (see the module's text).
#[derive(Clone, Debug)]
pub struct SpatialPhfmc {
    pctc: SpatialTaskController,
    frame: WallFrame,
    /// PID gains of the position-controlled coordinates: s_1, s_2, then the extras.
    gains: Gains,
    /// Force gains K_pf and K_if (seed 000 Eq. 9).
    kp_force: f64,
    ki_force: f64,
    tangential_force: bool,
    /// [integrals of the position errors (s_1, s_2, extras), integral of the normal force error]
    state: Vec<f64>,
    s: Vec<f64>,
    s_dot: Vec<f64>,
    w: Vec<f64>,
    force: Vec<f64>,
}

impl SpatialPhfmc {
    /// The law against the plane `frame`, position control of s_1, s_2 and `extra` with `gains`
    /// (m - 1 values: s_1, s_2, the extras), force control along the normal with `kp_force`,
    /// `ki_force`; `tangential_force`: the measured tangential force is fed forward (friction
    /// along the wall). The robot controls 3 + extra.len() coordinates (as the spatial PCTC:
    /// n_cables with a base, n_cables - 1 without).
    #[allow(clippy::too_many_arguments)]
    pub fn new(
        robot: &SpatialRobot,
        frame: WallFrame,
        extra: &[SpatialOutput],
        gains: Gains,
        kp_force: f64,
        ki_force: f64,
        tangential_force: bool,
        limits: TensionLimits,
    ) -> Result<Self> {
        let m = 3 + extra.len();
        gains.check(m - 1)?;
        for (name, v) in [("kp_force", kp_force), ("ki_force", ki_force)] {
            if !(v.is_finite() && v >= 0.0) {
                return Err(Error::input(name, format!("must be finite and >= 0, got {v}")));
            }
        }
        // the PCTC's own PID is not used (the law gives it w): zero gains of the right length
        let pctc = inner_pctc(robot, extra, Gains { kp: vec![0.0; m], kd: vec![0.0; m], ki: vec![0.0; m] }, limits)?;
        Ok(SpatialPhfmc {
            pctc,
            frame,
            gains,
            kp_force,
            ki_force,
            tangential_force,
            state: vec![0.0; m],
            s: vec![0.0; m],
            s_dot: vec![0.0; m],
            w: vec![0.0; m],
            force: vec![0.0; m],
        })
    }

    /// The wall's frame the law controls in.
    pub fn frame(&self) -> &WallFrame {
        &self.frame
    }

    /// Index into the reference of the position-controlled coordinate `i` (s_1, s_2, extras).
    fn position_index(i: usize) -> usize {
        if i < 2 {
            i
        } else {
            i + 1
        }
    }

    fn check(&self, r: &Reference) -> Result<f64> {
        check_reference(r, self.s.len())?;
        match r.force {
            Some(f) => {
                check_vector("reference force", f, 1)?;
                Ok(f[0])
            }
            None => Err(Error::input("reference force", "the spatial PHFMC needs the desired normal force (one value)")),
        }
    }

    fn evaluate(&mut self, m: &SpatialMeasurement) -> Result<()> {
        let (y, y_dot) = self.pctc.task_values(m.q, m.q_dot)?;
        wall_coordinates(&self.frame, y, y_dot, &mut self.s, &mut self.s_dot);
        Ok(())
    }

    fn derivative_into(&self, m: &SpatialMeasurement, r: &Reference, f_d: f64, out: &mut [f64]) {
        let np = self.s.len() - 1;
        for (i, o) in out[..np].iter_mut().enumerate() {
            let k = Self::position_index(i);
            *o = r.q[k] - self.s[k];
        }
        out[np] = f_d - measured_in_wall(&self.frame, m)[2];
    }

    fn compute(&mut self, m: &SpatialMeasurement, r: &Reference, f_d: f64) -> Result<()> {
        let np = self.s.len() - 1;
        // seed 000 Eq. 9: w on the position-controlled coordinates (E_p w), 0 along the normal
        self.w.fill(0.0);
        for i in 0..np {
            let k = Self::position_index(i);
            let (e, ed) = (r.q[k] - self.s[k], r.q_dot[k] - self.s_dot[k]);
            self.w[k] = self.gains.corrected_acceleration(i, r.q_ddot[k], e, ed, self.state[i]);
        }
        // f = E_f h + E_p f_p in the wall's frame (the extras feel no force)
        let measured = measured_in_wall(&self.frame, m);
        self.force.fill(0.0);
        self.force[2] = force_command(f_d, self.kp_force, self.ki_force, measured[2], self.state[np]);
        if self.tangential_force {
            self.force[0] = measured[0];
            self.force[1] = measured[1];
        }
        to_base(&self.frame, &mut self.w);
        to_base(&self.frame, &mut self.force);
        self.pctc.pctc_with_force(m.q, m.q_dot, &self.w, &self.force)
    }
}

impl SpatialLaw for SpatialPhfmc {
    fn law_robot(&self) -> &SpatialRobot {
        self.pctc.robot()
    }
    fn reference_dim(&self) -> usize {
        self.s.len()
    }
    fn force_dim(&self) -> usize {
        1
    }
    fn psi_index(&self) -> Option<usize> {
        self.pctc.outputs().iter().position(|o| *o == SpatialOutput::Psi)
    }
    fn turns_with_base(&self) -> bool {
        false
    }
    fn law_state(&self) -> &[f64] {
        &self.state
    }
    fn law_set_state(&mut self, state: &[f64]) -> Result<()> {
        check_vector("state", state, self.state.len())?;
        self.state.copy_from_slice(state);
        Ok(())
    }
    fn law_state_derivative(&mut self, m: &SpatialMeasurement, r: &Reference, out: &mut [f64]) -> Result<()> {
        let f_d = self.check(r)?;
        check_vector("state derivative (output)", out, self.state.len())?;
        self.evaluate(m)?;
        self.derivative_into(m, r, f_d, out);
        Ok(())
    }
    fn law_output(&mut self, m: &SpatialMeasurement, r: &Reference) -> Result<()> {
        let f_d = self.check(r)?;
        self.evaluate(m)?;
        self.compute(m, r, f_d)
    }
    fn law_step(&mut self, m: &SpatialMeasurement, r: &Reference, dt: f64) -> Result<()> {
        check_dt(dt)?;
        let f_d = self.check(r)?;
        self.evaluate(m)?;
        let mut rate = vec![0.0; self.state.len()];
        self.derivative_into(m, r, f_d, &mut rate);
        super::integrate("integral of the position and force errors, entry", &mut self.state, dt, |i| rate[i])?;
        self.compute(m, r, f_d)
    }
    fn tensions(&self) -> &[f64] {
        self.pctc.tensions()
    }
    fn base_torque(&self) -> f64 {
        self.pctc.base_torque()
    }
    fn saturation(&self) -> (&[bool], bool) {
        SpatialLaw::saturation(&self.pctc)
    }
    fn reference_values(&mut self, q: &[f64], q_dot: &[f64]) -> Result<Vec<f64>> {
        wall_reference_values(&mut self.pctc, &self.frame, q, q_dot)
    }
    fn boxed_law(&self) -> Box<dyn SpatialLaw + Send + Sync> {
        Box::new(self.clone())
    }
}

/// The outputs at (q, q_dot) in the wall's frame: what a force law's log records (both laws).
fn wall_reference_values(pctc: &mut SpatialTaskController, frame: &WallFrame, q: &[f64], q_dot: &[f64]) -> Result<Vec<f64>> {
    let (y, y_dot) = pctc.task_values(q, q_dot)?;
    let (mut s, mut s_dot) = (vec![0.0; y.len()], vec![0.0; y.len()]);
    wall_coordinates(frame, y, y_dot, &mut s, &mut s_dot);
    Ok(s)
}

/// Admittance control on top of the spatial PCTC against a plane (see the module's text).
#[derive(Clone, Debug)]
pub struct SpatialAdmittance {
    pctc: SpatialTaskController,
    frame: WallFrame,
    m_d: Vec<f64>,
    d_d: Vec<f64>,
    k_d: Vec<f64>,
    /// [q_r, q_r'] in the wall's frame (then the extras)
    reference_state: Vec<f64>,
    started: bool,
    q_r_ddot: Vec<f64>,
    /// [q_r, q_r', the PCTC's integral]: the state seen through [`SpatialLaw`].
    combined: Vec<f64>,
    /// the PCTC's reference in the base frame: q, q_dot, q_ddot
    base_reference: [Vec<f64>; 3],
}

impl SpatialAdmittance {
    /// The law against the plane `frame` on s_1, s_2, s_3 and `extra`, with the PCTC's `gains`
    /// (on x, y, z, extra in the base frame) and, per coordinate (s_1, s_2, s_3, extras), the
    /// desired inertia `m_d` (> 0), damping `d_d` and stiffness `k_d` (>= 0) of seed 000 Eq. 33.
    #[allow(clippy::too_many_arguments)]
    pub fn new(
        robot: &SpatialRobot,
        frame: WallFrame,
        extra: &[SpatialOutput],
        gains: Gains,
        m_d: Vec<f64>,
        d_d: Vec<f64>,
        k_d: Vec<f64>,
        limits: TensionLimits,
    ) -> Result<Self> {
        let m = 3 + extra.len();
        check_vector("M_d", &m_d, m)?;
        check_vector("D_d", &d_d, m)?;
        check_vector("K_d", &k_d, m)?;
        if let Some(v) = m_d.iter().find(|v| **v <= 0.0) {
            return Err(Error::input("M_d", format!("must be > 0, got {v}")));
        }
        if let Some(v) = d_d.iter().chain(k_d.iter()).find(|v| **v < 0.0) {
            return Err(Error::input("D_d / K_d", format!("must be >= 0, got {v}")));
        }
        let pctc = inner_pctc(robot, extra, gains, limits)?;
        Ok(SpatialAdmittance {
            pctc,
            frame,
            m_d,
            d_d,
            k_d,
            reference_state: vec![0.0; 2 * m],
            started: false,
            q_r_ddot: vec![0.0; m],
            combined: vec![0.0; 3 * m],
            base_reference: [vec![0.0; m], vec![0.0; m], vec![0.0; m]],
        })
    }

    /// The wall's frame the law controls in.
    pub fn frame(&self) -> &WallFrame {
        &self.frame
    }

    /// The admittance reference q_r (wall frame, then the extras).
    pub fn reference_position(&self) -> &[f64] {
        &self.reference_state[..self.m_d.len()]
    }

    /// The force the law sets along coordinate k at the current reference and desired
    /// position: K_d (q_r - q_d) (seed 000 §IV-A), on the robot.
    pub fn set_force(&self, k: usize, desired: f64) -> f64 {
        self.k_d[k] * (self.reference_state[k] - desired)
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

    fn refresh_combined(&mut self) {
        let n = self.m_d.len();
        self.combined[..2 * n].copy_from_slice(&self.reference_state);
        self.combined[2 * n..].copy_from_slice(self.pctc.state());
    }

    /// q_r'' from Eq. 33 at the current reference state.
    fn reference_acceleration(&mut self, m: &SpatialMeasurement, r: &Reference) {
        let n = self.m_d.len();
        let f = measured_in_wall(&self.frame, m);
        for k in 0..n {
            let force = if k < 3 { f[k] } else { 0.0 };
            self.q_r_ddot[k] = admittance_acceleration(self.m_d[k], self.d_d[k], self.k_d[k], &self.reference_state, n, k, r, force);
        }
    }

    /// The PCTC's reference in the base frame from q_r, q_r', q_r''.
    fn fill_base_reference(&mut self) {
        let n = self.m_d.len();
        let [q, qd, qdd] = &mut self.base_reference;
        q.copy_from_slice(&self.reference_state[..n]);
        qd.copy_from_slice(&self.reference_state[n..]);
        qdd.copy_from_slice(&self.q_r_ddot);
        let p = self.frame.point_of(&Vector3::new(q[0], q[1], q[2]));
        q[..3].copy_from_slice(p.as_slice());
        to_base(&self.frame, qd);
        to_base(&self.frame, qdd);
    }
}

impl SpatialLaw for SpatialAdmittance {
    fn law_robot(&self) -> &SpatialRobot {
        self.pctc.robot()
    }
    fn reference_dim(&self) -> usize {
        self.m_d.len()
    }
    fn psi_index(&self) -> Option<usize> {
        self.pctc.outputs().iter().position(|o| *o == SpatialOutput::Psi)
    }
    fn turns_with_base(&self) -> bool {
        false
    }
    fn law_state(&self) -> &[f64] {
        &self.combined
    }
    fn law_set_state(&mut self, state: &[f64]) -> Result<()> {
        let n = self.m_d.len();
        check_vector("controller state", state, 3 * n)?;
        self.pctc.set_state(&state[2 * n..])?;
        self.reference_state.copy_from_slice(&state[..2 * n]);
        self.started = true;
        self.refresh_combined();
        Ok(())
    }
    fn law_state_derivative(&mut self, m: &SpatialMeasurement, r: &Reference, out: &mut [f64]) -> Result<()> {
        let n = self.m_d.len();
        check_reference(r, n)?;
        check_vector("state derivative (output)", out, 3 * n)?;
        self.start_if_needed(r);
        self.reference_acceleration(m, r);
        self.fill_base_reference();
        let [q, qd, qdd] = &self.base_reference;
        self.pctc.state_derivative(m.q, m.q_dot, &Reference { q, q_dot: qd, q_ddot: qdd, force: None }, &mut out[2 * n..])?;
        out[..n].copy_from_slice(&self.reference_state[n..]);
        out[n..2 * n].copy_from_slice(&self.q_r_ddot);
        Ok(())
    }
    fn law_output(&mut self, m: &SpatialMeasurement, r: &Reference) -> Result<()> {
        check_reference(r, self.m_d.len())?;
        self.start_if_needed(r);
        self.reference_acceleration(m, r);
        self.fill_base_reference();
        let [q, qd, qdd] = &self.base_reference;
        self.pctc.output(m.q, m.q_dot, &Reference { q, q_dot: qd, q_ddot: qdd, force: None })
    }
    fn law_step(&mut self, m: &SpatialMeasurement, r: &Reference, dt: f64) -> Result<()> {
        check_dt(dt)?;
        let n = self.m_d.len();
        check_reference(r, n)?;
        self.start_if_needed(r);
        // seed 000 Eq. 33: q_r'' from the previous q_r, q_r'; then q_r' and q_r (checked first,
        // so that a failed step leaves the state as it was)
        self.reference_acceleration(m, r);
        let next = |s: &Self, k: usize| {
            let v = s.reference_state[n + k] + s.q_r_ddot[k] * dt;
            (v, s.reference_state[k] + v * dt)
        };
        if let Some(k) = (0..n).find(|&k| {
            let (v, p) = next(self, k);
            !(v.is_finite() && p.is_finite())
        }) {
            return Err(super::state_overflow("admittance reference of coordinate", k, self.q_r_ddot[k]));
        }
        for k in 0..n {
            (self.reference_state[n + k], self.reference_state[k]) = next(self, k);
        }
        self.fill_base_reference();
        let [q, qd, qdd] = &self.base_reference;
        let result = self.pctc.step(m.q, m.q_dot, &Reference { q, q_dot: qd, q_ddot: qdd, force: None }, dt);
        self.refresh_combined();
        result
    }
    fn tensions(&self) -> &[f64] {
        self.pctc.tensions()
    }
    fn base_torque(&self) -> f64 {
        self.pctc.base_torque()
    }
    fn saturation(&self) -> (&[bool], bool) {
        SpatialLaw::saturation(&self.pctc)
    }
    fn reference_values(&mut self, q: &[f64], q_dot: &[f64]) -> Result<Vec<f64>> {
        wall_reference_values(&mut self.pctc, &self.frame, q, q_dot)
    }
    fn boxed_law(&self) -> Box<dyn SpatialLaw + Send + Sync> {
        Box::new(self.clone())
    }
}
