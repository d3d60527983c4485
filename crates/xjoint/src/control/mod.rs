//! Controllers: task-space CTC (seed 001 Eqs. 10-11), PCTC (seed 001 Eqs.
//! 30-32), PHFMC (seed 000 Eqs. 7-12), admittance on PCTC (seed 000 Eqs.
//! 32-35), joint-space CTC of the 3-X robot (seed 003 Eqs. 59-66) and the
//! contact supervisor (seed 000 §V-B).
//!
//! Every law has an internal state with an explicit time derivative (PID
//! integrals, the admittance reference) and an output that is an explicit
//! function of that state, the measurement and the reference:
//! `state_derivative` and `output` are what the stability analysis
//! linearises; `step` integrates the state over one control period and
//! returns the output, allocating nothing.

use nalgebra::{DMatrix, DVector};

use crate::error::{check_vector, Error, Result};
use crate::linalg::{ldlt_in_place, ldlt_solve, DominantSubspace};
use crate::robot::Robot;
use crate::tension::{Tda, UpperBound};
use crate::workspace::{Outputs, Workspace};

/// PID gains, one value per controlled coordinate.
#[derive(Clone, Debug, PartialEq)]
pub struct Gains {
    pub kp: Vec<f64>,
    pub kd: Vec<f64>,
    pub ki: Vec<f64>,
}

impl Gains {
    /// K_p = 3 w^2, K_d = 3 w, K_i = w^3 (seed 001 §3.1, seed 003 §6.1): a triple pole at -w.
    pub fn from_omega(omega: f64, dim: usize) -> Self {
        Gains { kp: vec![3.0 * omega * omega; dim], kd: vec![3.0 * omega; dim], ki: vec![omega.powi(3); dim] }
    }

    fn check(&self, dim: usize) -> Result<()> {
        for (name, v) in [("kp", &self.kp), ("kd", &self.kd), ("ki", &self.ki)] {
            check_vector(&format!("gains.{name}"), v, dim)?;
        }
        Ok(())
    }
}

/// What the controller measures.
#[derive(Clone, Copy, Debug)]
pub struct Measurement<'a> {
    pub alpha: &'a [f64],
    pub alpha_dot: &'a [f64],
    /// Force applied on the robot at the end effector, [f_x, f_y] (or with m_z),
    /// as measured by the sensor in the base frame.
    pub f_ext: Option<&'a [f64]>,
}

/// What the controller should follow: positions, velocities and
/// accelerations of the controlled coordinates (joint angles for the joint
/// CTC), and for force control the desired forces.
#[derive(Clone, Copy, Debug)]
pub struct Reference<'a> {
    pub q: &'a [f64],
    pub q_dot: &'a [f64],
    pub q_ddot: &'a [f64],
    /// PHFMC: desired force on each force-controlled coordinate [N] (force on the robot).
    pub force: Option<&'a [f64]>,
}

/// What a step computed, for the caller to inspect or log.
#[derive(Clone, Debug, PartialEq)]
pub struct Diagnostics {
    /// Cable tensions returned [N].
    pub tensions: Vec<f64>,
    /// The torque vector given to the tension distribution (dimension of its equations).
    pub gamma: Vec<f64>,
    /// Corrected acceleration w of the controlled coordinates.
    pub w: Vec<f64>,
    /// Internal tension lambda_F along the null vector.
    pub lambda: f64,
    /// The cable at its lower bound.
    pub min_cable: Option<usize>,
    /// Cables clamped at f_max.
    pub saturated: Vec<bool>,
    /// Contact supervisor: true while the PHFMC is active.
    pub in_contact: bool,
}

impl Diagnostics {
    fn new(nc: usize, n_gamma: usize, n_w: usize) -> Self {
        Diagnostics {
            tensions: vec![0.0; nc],
            gamma: vec![0.0; n_gamma],
            w: vec![0.0; n_w],
            lambda: 0.0,
            min_cable: None,
            saturated: vec![false; nc],
            in_contact: false,
        }
    }
}

/// A boxed copy of a controller (one per thread in parallel maps), for every
/// `Clone` law.
pub trait BoxedClone {
    fn boxed_clone(&self) -> Box<dyn Controller + Send + Sync>;
}

impl<T: Controller + Clone + Send + Sync + 'static> BoxedClone for T {
    fn boxed_clone(&self) -> Box<dyn Controller + Send + Sync> {
        Box::new(self.clone())
    }
}

/// The interface of every controller.
pub trait Controller: BoxedClone {
    /// Size of the internal state.
    fn n_state(&self) -> usize;
    fn state(&self) -> &[f64];
    fn set_state(&mut self, state: &[f64]) -> Result<()>;
    /// Zero integrators; the admittance reference restarts at the next reference.
    fn reset(&mut self);
    /// Continuous-time derivative of the state.
    fn state_derivative(&mut self, m: &Measurement, r: &Reference, out: &mut [f64]) -> Result<()>;
    /// Tensions from the current state, the measurement and the reference.
    fn output(&mut self, m: &Measurement, r: &Reference) -> Result<&[f64]>;
    /// One control period: integrate the state over dt, then return the output.
    fn step(&mut self, m: &Measurement, r: &Reference, dt: f64) -> Result<&[f64]>;
    fn diagnostics(&self) -> &Diagnostics;
    /// The internal state at rest at `m` with zero tracking error, into `out`:
    /// zero integrals; the admittance reference at the measured position.
    fn rest_state(&mut self, m: &Measurement, out: &mut [f64]) -> Result<()> {
        let _ = m;
        check_vector("rest state (output)", out, self.n_state())?;
        out.fill(0.0);
        Ok(())
    }
    /// For task-space CTC / PCTC: the law, its coordinates and gains (the
    /// closed-form linearisation of [`crate::stability::linearize_task_law`]).
    fn task_law(&self) -> Option<(TaskLaw, Outputs, &Gains)> {
        None
    }
    /// Whether the closed loop of this law can be linearised (it can, unless
    /// it hides a discrete mode that the state does not carry).
    fn check_linearizable(&self) -> Result<()> {
        Ok(())
    }
    /// Takes `ws`, an evaluation of the law's own robot model, so that a next
    /// measurement at its joint angles and velocities is not evaluated again
    /// (the stability maps share their evaluation this way; any other
    /// measurement is evaluated as usual). False, with nothing taken, for a
    /// workspace of another robot or a law that does not take one (the
    /// task-space laws do: [`TaskController`], [`Phfmc`], [`Admittance`] and
    /// [`ContactSupervisor`]; the joint-space CTC does not).
    fn adopt_evaluation(&mut self, ws: &Workspace) -> bool {
        let _ = ws;
        false
    }
}

/// The state accessors of a law whose whole state is one vector field
/// (PID or PI integrals), shared by the `Controller` impls below.
macro_rules! vector_state {
    ($field:ident) => {
        fn n_state(&self) -> usize {
            self.$field.len()
        }
        fn state(&self) -> &[f64] {
            &self.$field
        }
        fn set_state(&mut self, state: &[f64]) -> Result<()> {
            check_vector("controller state", state, self.$field.len())?;
            self.$field.copy_from_slice(state);
            Ok(())
        }
        fn reset(&mut self) {
            self.$field.fill(0.0);
        }
    };
}

/// Tension bounds shared by the laws.
#[derive(Clone, Debug, PartialEq)]
pub struct TensionLimits {
    pub f_min: f64,
    pub f_max: Option<f64>,
}

impl TensionLimits {
    fn check(&self) -> Result<()> {
        if !self.f_min.is_finite() || self.f_min < 0.0 {
            return Err(Error::input("f_min", format!("must be finite and >= 0, got {}", self.f_min)));
        }
        if let Some(f) = self.f_max {
            if !(f > self.f_min) {
                return Err(Error::input("f_max", format!("must be > f_min = {}, got {f}", self.f_min)));
            }
        }
        Ok(())
    }
}

/// Solves S x = b for a small symmetric positive definite S in a buffer (overwritten).
fn solve_spd(buffer: &mut DMatrix<f64>, b: &mut DVector<f64>, what: &str) -> Result<()> {
    if !ldlt_in_place(buffer) {
        return Err(Error::numerical(what, "singular (a kinematic singularity?)"));
    }
    ldlt_solve(buffer, b.as_mut_slice());
    Ok(())
}

/// Buffers and computations shared by the task-space laws.
#[derive(Clone, Debug)]
struct TaskCore {
    robot: Robot,
    ws: Workspace,
    outputs: Outputs,
    limits: TensionLimits,
    tda: Tda,
    // task quantities
    q: DVector<f64>,
    q_dot: DVector<f64>,
    jq: DMatrix<f64>,
    jdot: DVector<f64>,
    // projection
    subspace: DominantSubspace,
    p: DMatrix<f64>,
    pz: DMatrix<f64>,
    // pseudo-inverse and dynamics
    jjt: DMatrix<f64>,
    tmp_m: DVector<f64>,
    tmp_n: DVector<f64>,
    tmp_n2: DVector<f64>,
    minv_z: DMatrix<f64>,
    a_ctc: DMatrix<f64>,
    gamma: DVector<f64>,
    lower: Vec<f64>,
    upper: Vec<f64>,
    /// `ws` holds a complete evaluation at ws.alpha, ws.alpha_dot.
    evaluated: bool,
}

impl TaskCore {
    fn new(robot: &Robot, outputs: Outputs, limits: TensionLimits) -> Result<Self> {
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
            ws: robot.workspace(),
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
    fn evaluate(&mut self, m: &Measurement) -> Result<()> {
        // `output` and `state_derivative` at the same measurement share one evaluation
        // (the task quantities below depend on alpha and alpha_dot only)
        let same = self.evaluated && self.ws.alpha.as_slice() == m.alpha && self.ws.alpha_dot.as_slice() == m.alpha_dot;
        if !same {
            self.evaluated = false;
            self.robot.update_for_control(&mut self.ws, m.alpha, m.alpha_dot)?;
            self.task_quantities();
        }
        if let Some(f) = m.f_ext {
            if f.len() != 2 && f.len() != 3 {
                return Err(Error::input("f_ext", format!("expected [f_x, f_y] or [f_x, f_y, m_z], got {} values", f.len())));
            }
            check_vector("f_ext", f, f.len())?;
        }
        Ok(())
    }

    /// q, q_dot, J_q and J_dot alpha_dot of the controlled coordinates from the
    /// evaluation in `ws` (at ws.alpha, ws.alpha_dot), which then counts as this law's.
    fn task_quantities(&mut self) {
        let n = self.robot.n_joints();
        for (k, &row) in self.outputs.rows().iter().enumerate() {
            self.q[k] = self.ws.ee[row];
            self.jdot[k] = self.ws.jacobian_dot_alpha_dot[row];
            let mut v = 0.0;
            for i in 0..n {
                self.jq[(k, i)] = self.ws.jacobian[(row, i)];
                v += self.ws.jacobian[(row, i)] * self.ws.alpha_dot[i];
            }
            self.q_dot[k] = v;
        }
        self.evaluated = true;
    }

    /// Takes another evaluation of this robot (see [`Controller::adopt_evaluation`]).
    fn adopt(&mut self, ws: &Workspace) -> bool {
        if !ws.is_evaluated() || !self.ws.copy_from(ws) {
            return false;
        }
        self.task_quantities();
        true
    }

    /// P: an orthonormal basis of the N_c - 1 dominant left singular vectors
    /// of Z (seed 001 §4.1), as rows; PZ. Any basis of that subspace gives the
    /// same tensions through the TDA, so the basis itself does not matter.
    fn project(&mut self) -> Result<()> {
        self.subspace.compute(&self.ws.z, &mut self.p)?;
        self.pz.gemm(1.0, &self.p, &self.ws.z, 0.0);
        Ok(())
    }

    /// tmp_n <- J^+ v = J^T (J J^T)^-1 v, for v in tmp_m.
    fn jpinv_tmp_m(&mut self) -> Result<()> {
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
    fn pctc_torque(&mut self, force: [f64; 3]) {
        self.tmp_n2.gemv(1.0, &self.ws.mass, &self.tmp_n, 0.0);
        self.tmp_n2 += &self.ws.bias;
        let n = self.robot.n_joints();
        for (row, fr) in force.iter().enumerate() {
            if *fr != 0.0 {
                for i in 0..n {
                    self.tmp_n2[i] -= self.ws.jacobian[(row, i)] * fr;
                }
            }
        }
    }

    /// Tensions from the TDA on (A, Gamma); fills the diagnostics.
    fn distribute(&mut self, use_ctc_matrix: bool, diag: &mut Diagnostics) -> Result<()> {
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

fn measured_force(f: Option<&[f64]>) -> [f64; 3] {
    match f {
        None => [0.0; 3],
        Some(f) => [f[0], f[1], if f.len() > 2 { f[2] } else { 0.0 }],
    }
}

fn check_reference(r: &Reference, dim: usize) -> Result<()> {
    check_vector("reference q", r.q, dim)?;
    check_vector("reference q_dot", r.q_dot, dim)?;
    check_vector("reference q_ddot", r.q_ddot, dim)
}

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
    core: TaskCore,
    law: TaskLaw,
    gains: Gains,
    integral: Vec<f64>,
    diag: Diagnostics,
}

impl TaskController {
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
            self.diag.w[k] = r.q_ddot[k] + self.gains.kp[k] * e + self.gains.kd[k] * ed + self.gains.ki[k] * self.integral[k];
        }
    }

    fn compute_output(&mut self, m: &Measurement, r: &Reference) -> Result<()> {
        self.corrected_acceleration(r);
        let force = measured_force(m.f_ext);
        let c = &mut self.core;
        match self.law {
            TaskLaw::Ctc => {
                // f = (J M^-1 Z)^+ (w - Jdot alpha_dot + J M^-1 (d - J^T f_q)) + lambda n (seed 001 Eq. 11)
                c.ws.factor_mass()?;
                c.minv_z.copy_from(&c.ws.z);
                c.ws.solve_factored_matrix(&mut c.minv_z)?;
                c.a_ctc.gemm(1.0, &c.jq, &c.minv_z, 0.0);
                c.tmp_n.fill(0.0);
                c.pctc_torque(force); // tmp_n2 = d - J^T f_q
                c.ws.solve_factored_vector(&mut c.tmp_n2)?;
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
    fn adopt_evaluation(&mut self, ws: &Workspace) -> bool {
        self.core.adopt(ws)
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
        for k in 0..self.integral.len() {
            self.integral[k] += dt * (r.q[k] - self.core.q[k]);
        }
        self.compute_output(m, r)?;
        Ok(&self.diag.tensions)
    }
    fn diagnostics(&self) -> &Diagnostics {
        &self.diag
    }
}

fn check_dt(dt: f64) -> Result<()> {
    if dt.is_finite() && dt > 0.0 {
        Ok(())
    } else {
        Err(Error::input("dt", format!("must be > 0, got {dt}")))
    }
}

/// Pseudo hybrid force/motion control (seed 000 Eqs. 7-12).
#[derive(Clone, Debug)]
pub struct Phfmc {
    core: TaskCore,
    /// Indices into `outputs` of the position-controlled coordinates (E_p).
    position: Vec<usize>,
    /// Indices into `outputs` of the force-controlled coordinates (E_f).
    force: Vec<usize>,
    gains: Gains,
    /// Force gains K_p2 and K_i2 (seed 000 Eq. 9).
    kp_force: Vec<f64>,
    ki_force: Vec<f64>,
    /// Use the measured force along the position-controlled coordinates as f_qp (friction along the wall).
    tangential_force: bool,
    /// [integral of the position error (p), integral of the force error (f)]
    state: Vec<f64>,
    diag: Diagnostics,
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
        m.f_ext.map_or(0.0, |f| if row < f.len() { f[row] } else { 0.0 })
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
            let w = r.q_ddot[k] + self.gains.kp[i] * e + self.gains.kd[i] * ed + self.gains.ki[i] * self.state[i];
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
            let measured = m.f_ext.map_or(0.0, |f| if row < f.len() { f[row] } else { 0.0 });
            force[row] = fd[i] + self.kp_force[i] * (fd[i] - measured) + self.ki_force[i] * self.state[np + i];
        }
        if self.tangential_force {
            for &k in &self.position {
                let row = c.outputs.rows()[k];
                force[row] = m.f_ext.map_or(0.0, |f| if row < f.len() { f[row] } else { 0.0 });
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
    fn adopt_evaluation(&mut self, ws: &Workspace) -> bool {
        self.core.adopt(ws)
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
        for (i, &k) in self.position.iter().enumerate() {
            self.state[i] += dt * (r.q[k] - self.core.q[k]);
        }
        for (i, &k) in self.force.iter().enumerate() {
            let measured = self.measured(m, k);
            self.state[np + i] += dt * (fd[i] - measured);
        }
        self.compute_output(m, r)?;
        Ok(&self.diag.tensions)
    }
    fn diagnostics(&self) -> &Diagnostics {
        &self.diag
    }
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
    pub fn new(robot: &Robot, outputs: Outputs, gains: Gains, m_d: Vec<f64>, d_d: Vec<f64>, k_d: Vec<f64>, limits: TensionLimits) -> Result<Self> {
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

    /// The admittance reference (q_r, q_r_dot).
    pub fn reference_position(&self) -> &[f64] {
        &self.reference_state[..self.m_d.len()]
    }

    fn force_on(&self, m: &Measurement, k: usize) -> f64 {
        let row = self.pctc.core.outputs.rows()[k];
        m.f_ext.map_or(0.0, |f| if row < f.len() { f[row] } else { 0.0 })
    }

    /// q_r'' from Eq. 32 at the current reference state.
    fn reference_acceleration(&mut self, m: &Measurement, r: &Reference) {
        let n = self.m_d.len();
        for k in 0..n {
            let (qr, qrd) = (self.reference_state[k], self.reference_state[n + k]);
            let f = self.force_on(m, k);
            self.q_r_ddot[k] = r.q_ddot[k] + (f - self.d_d[k] * (qrd - r.q_dot[k]) - self.k_d[k] * (qr - r.q[k])) / self.m_d[k];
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
    fn adopt_evaluation(&mut self, ws: &Workspace) -> bool {
        self.pctc.core.adopt(ws)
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
        for k in 0..n {
            self.reference_state[n + k] += self.q_r_ddot[k] * dt;
            self.reference_state[k] += self.reference_state[n + k] * dt;
            self.pctc.integral[k] += dt * (self.reference_state[k] - self.pctc.core.q[k]);
        }
        self.refresh_combined();
        self.pctc_output(m)?;
        Ok(&self.pctc.diag.tensions)
    }
    fn diagnostics(&self) -> &Diagnostics {
        &self.pctc.diag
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

/// PCTC until contact, then PHFMC; back to PCTC when the desired position
/// leaves the wall (seed 000 §V-B).
#[derive(Clone, Debug)]
pub struct ContactSupervisor {
    pctc: TaskController,
    phfmc: Phfmc,
    /// Contact is detected when the measured force along the wall normal exceeds this [N].
    threshold: f64,
    /// Index in `outputs` of the coordinate normal to the wall, and the sign of
    /// the wall normal (+1: the workspace is on the + side of the wall).
    normal: usize,
    normal_sign: f64,
    in_contact: bool,
    /// [PCTC integrals, PHFMC integrals], the state seen through the Controller interface.
    combined: Vec<f64>,
}

impl ContactSupervisor {
    pub fn new(pctc: TaskController, phfmc: Phfmc, threshold: f64, normal_sign: f64) -> Result<Self> {
        if phfmc.force.len() != 1 {
            return Err(Error::input("force_outputs", "the supervisor needs exactly one force-controlled coordinate"));
        }
        if pctc.core.outputs != phfmc.core.outputs || pctc.core.robot != phfmc.core.robot {
            return Err(Error::input("controller", "the supervisor's PCTC and PHFMC must control the same coordinates of the same robot"));
        }
        if !(threshold > 0.0) {
            return Err(Error::input("contact_threshold", format!("must be > 0, got {threshold}")));
        }
        let normal = phfmc.force[0];
        let combined = vec![0.0; pctc.n_state() + phfmc.n_state()];
        Ok(ContactSupervisor { pctc, phfmc, threshold, normal, normal_sign: normal_sign.signum(), in_contact: false, combined })
    }

    fn refresh_state(&mut self) {
        let a = self.pctc.n_state();
        self.combined[..a].copy_from_slice(self.pctc.state());
        self.combined[a..].copy_from_slice(self.phfmc.state());
    }

    pub fn in_contact(&self) -> bool {
        self.in_contact
    }

    fn update_mode(&mut self, m: &Measurement, r: &Reference) -> Result<()> {
        check_reference(r, self.phfmc.core.outputs.len())?;
        // the end-effector position from the active law's evaluation, which its step then reuses
        let row = self.phfmc.core.outputs.rows()[self.normal];
        let core = if self.in_contact { &mut self.phfmc.core } else { &mut self.pctc.core };
        core.evaluate(m)?;
        let q = core.ws.ee[row];
        let push = m.f_ext.map_or(0.0, |f| if row < f.len() { f[row] } else { 0.0 }) * self.normal_sign;
        if !self.in_contact && push > self.threshold {
            self.in_contact = true;
            self.phfmc.reset();
        } else if self.in_contact && (r.q[self.normal] - q) * self.normal_sign > 0.0 {
            // the desired position left the wall: back to motion control
            self.in_contact = false;
            self.pctc.reset();
        }
        Ok(())
    }
}

impl Controller for ContactSupervisor {
    fn n_state(&self) -> usize {
        self.pctc.n_state() + self.phfmc.n_state()
    }
    fn state(&self) -> &[f64] {
        &self.combined
    }
    fn set_state(&mut self, state: &[f64]) -> Result<()> {
        let a = self.pctc.n_state();
        check_vector("controller state", state, self.n_state())?;
        self.pctc.set_state(&state[..a])?;
        self.phfmc.set_state(&state[a..])?;
        self.refresh_state();
        Ok(())
    }
    fn reset(&mut self) {
        self.pctc.reset();
        self.phfmc.reset();
        self.in_contact = false;
        self.refresh_state();
    }
    /// The active law takes it (the other one, if the mode switches, evaluates itself).
    fn adopt_evaluation(&mut self, ws: &Workspace) -> bool {
        if self.in_contact {
            self.phfmc.adopt_evaluation(ws)
        } else {
            self.pctc.adopt_evaluation(ws)
        }
    }
    fn check_linearizable(&self) -> Result<()> {
        Err(Error::input(
            "controller",
            "the contact supervisor switches between two laws on its hidden contact mode: linearise its PCTC (free motion) or its PHFMC (on a wall)",
        ))
    }
    fn state_derivative(&mut self, m: &Measurement, r: &Reference, out: &mut [f64]) -> Result<()> {
        let a = self.pctc.n_state();
        check_vector("state derivative (output)", out, self.n_state())?;
        let (o1, o2) = out.split_at_mut(a);
        if self.in_contact {
            o1.fill(0.0);
            self.phfmc.state_derivative(m, r, o2)
        } else {
            o2.fill(0.0);
            self.pctc.state_derivative(m, r, o1)
        }
    }
    fn output(&mut self, m: &Measurement, r: &Reference) -> Result<&[f64]> {
        if self.in_contact {
            self.phfmc.output(m, r)
        } else {
            self.pctc.output(m, r)
        }
    }
    fn step(&mut self, m: &Measurement, r: &Reference, dt: f64) -> Result<&[f64]> {
        self.update_mode(m, r)?;
        if self.in_contact {
            self.phfmc.diag.in_contact = true;
            self.phfmc.step(m, r, dt)?;
        } else {
            self.pctc.diag.in_contact = false;
            self.pctc.step(m, r, dt)?;
        }
        self.refresh_state();
        Ok(&self.diagnostics().tensions)
    }
    fn diagnostics(&self) -> &Diagnostics {
        if self.in_contact {
            &self.phfmc.diag
        } else {
            &self.pctc.diag
        }
    }
}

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
    ws: Workspace,
    ws_desired: Workspace,
    gains: Gains,
    limits: TensionLimits,
    options: JointCtcOptions,
    tda: Tda,
    integral: Vec<f64>,
    gamma: DVector<f64>,
    tmp: DVector<f64>,
    theta_dot: Vec<f64>,
    theta_ddot: Vec<f64>,
    lower: Vec<f64>,
    upper: Vec<f64>,
    diag: Diagnostics,
}

impl JointCtc {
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
            ws: robot.workspace(),
            ws_desired: robot.workspace(),
            gains,
            options,
            tda: Tda::new(nc),
            integral: vec![0.0; n],
            gamma: DVector::zeros(n),
            tmp: DVector::zeros(n),
            theta_dot: vec![0.0; nc],
            theta_ddot: vec![0.0; nc],
            lower: vec![0.0; nc],
            upper: vec![limits.f_max.unwrap_or(f64::INFINITY); nc],
            limits,
            diag: Diagnostics::new(nc, n, n),
        })
    }

    fn compute_output(&mut self, m: &Measurement, r: &Reference) -> Result<()> {
        let (n, nc) = (self.robot.n_joints(), self.robot.n_cables());
        // desired motor velocities and accelerations from the desired joint motion
        // (seed 003 §6.2: theta_d replaces the noisy measurement), Eq. 21 and its derivative
        self.robot.update(&mut self.ws_desired, r.q, r.q_dot)?;
        let k = self.robot.gear_ratio / self.robot.drum_radius;
        for j in 0..nc {
            let (mut v, mut a) = (0.0, self.ws_desired.z_dot_t_alpha_dot[j]);
            for i in 0..n {
                v += self.ws_desired.z[(i, j)] * r.q_dot[i];
                a += self.ws_desired.z[(i, j)] * r.q_ddot[i];
            }
            self.theta_dot[j] = k * v;
            self.theta_ddot[j] = k * a;
        }
        // w (Eq. 59) and Gamma = M w + g (+ c) + Z f_friction (Eqs. 61, 66)
        for i in 0..n {
            let e = r.q[i] - m.alpha[i];
            let ed = r.q_dot[i] - m.alpha_dot[i];
            self.diag.w[i] = r.q_ddot[i] + self.gains.kp[i] * e + self.gains.kd[i] * ed + self.gains.ki[i] * self.integral[i];
            self.tmp[i] = self.diag.w[i];
        }
        self.gamma.gemv(1.0, &self.ws.mass, &self.tmp, 0.0);
        for i in 0..n {
            self.gamma[i] += self.ws.potential_gradient[i] + self.ws.friction[i];
            if self.options.coriolis {
                self.gamma[i] += self.ws.coriolis[i];
            }
        }
        let (f_s, c_s) = (&self.robot.f_s, self.robot.c_s);
        for j in 0..nc {
            let friction = if self.options.friction_compensation {
                2.0 / std::f64::consts::PI * (c_s * self.theta_dot[j]).atan() * f_s[j]
            } else {
                0.0
            };
            if friction != 0.0 {
                for i in 0..n {
                    self.gamma[i] += self.ws.z[(i, j)] * friction;
                }
            }
            // Eq. 65: f_j >= max(t_min + friction + (R/r_d) I_a theta_ddot, f_min)
            let inertial = k * self.robot.motor_inertia * self.theta_ddot[j];
            self.lower[j] = (self.options.t_min + friction + inertial).max(self.limits.f_min);
        }
        let upper = if self.limits.f_max.is_some() { Some(&self.upper[..]) } else { None };
        let d = self.tda.solve(&self.ws.z, self.gamma.as_slice(), &self.lower, upper, UpperBound::Saturate)?;
        self.diag.tensions.copy_from_slice(d.tensions.as_slice());
        self.diag.gamma.copy_from_slice(self.gamma.as_slice());
        self.diag.lambda = d.lambda;
        self.diag.min_cable = d.min_cable;
        self.diag.saturated.copy_from_slice(&d.saturated);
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
        self.robot.update(&mut self.ws, m.alpha, m.alpha_dot)?;
        self.compute_output(m, r)?;
        Ok(&self.diag.tensions)
    }
    fn step(&mut self, m: &Measurement, r: &Reference, dt: f64) -> Result<&[f64]> {
        check_dt(dt)?;
        check_reference(r, self.integral.len())?;
        self.robot.update(&mut self.ws, m.alpha, m.alpha_dot)?;
        for i in 0..self.integral.len() {
            self.integral[i] += dt * (r.q[i] - m.alpha[i]);
        }
        self.compute_output(m, r)?;
        Ok(&self.diag.tensions)
    }
    fn diagnostics(&self) -> &Diagnostics {
        &self.diag
    }
}
