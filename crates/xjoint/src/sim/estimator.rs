//! The joint angles from the motor encoders (seed 003 §4.1): the cable
//! elongations predicted from the motor forces (Eq. 58, [`ElongationPredictor`])
//! and the joint angles integrated from the motor angles and the elongations
//! (Eq. 35, [`JointAngleEstimator`]). One implementation, used online by the
//! sensors of a simulation (`sensors.rs`) and offline on recorded runs by
//! Python's `xjoint.ident` (through the bindings). Nothing here allocates after `new`.
//!
//! Signs: x_c = l_c - l_c0 + (r_d / R) theta (the corrected seed 003 Eq. 27, see
//! `plant.rs`), so a motor turn d theta and an elongation d x_c change the
//! cable's length by d l = d x_c - (r_d / R) d theta.

use nalgebra::DMatrix;

use crate::error::{check_vector, Error, Result};
use crate::math::{ldlt_in_place, ldlt_solve};
use crate::model::friction::dry_friction;
use crate::model::robot::Robot;
use crate::model::Data;
use crate::sim::plant::ElasticCables;

/// Seed 003 Eq. 58: x_c(t + dt) = x_c(t) + dt / c_a (t_c - (k + lambda f) x_c(t))
/// with t_c = f - f_s (2 / pi) atan(c_s theta_dot), from x_c = 0 at the start.
#[derive(Clone, Debug)]
pub struct ElongationPredictor {
    cables: ElasticCables,
    f_s: Vec<f64>,
    c_s: f64,
    stiffness_at_tension: bool,
    /// The predicted elongations [m], one per cable.
    pub x_c: Vec<f64>,
}

impl ElongationPredictor {
    /// `cables`: k, lambda (0: cable model 1), c_a per cable; `f_s`, `c_s`: the
    /// motor dry friction (Eq. 37). `stiffness_at_tension` takes the stiffness
    /// at the cable tension t_c (k + lambda t_c, as Eq. 54 does) where Eq. 58
    /// prints k + lambda f (not in the paper; closer to the plant when the
    /// friction is not small against k / lambda).
    pub fn new(cables: ElasticCables, f_s: Vec<f64>, c_s: f64, stiffness_at_tension: bool) -> Result<Self> {
        let nc = cables.k.len();
        for (name, v) in [("elastic.lambda", &cables.lambda), ("elastic.c_a", &cables.c_a), ("f_s", &f_s)] {
            check_vector(name, v, nc)?;
        }
        check_vector("elastic.k", &cables.k, nc)?;
        if let Some(c) = cables.c_a.iter().find(|c| !(**c > 0.0)) {
            return Err(Error::input("elastic.c_a", format!("Eq. 58 divides by the damping: every c_a must be > 0, got {c}")));
        }
        if !c_s.is_finite() {
            return Err(Error::input("c_s", format!("must be finite, got {c_s}")));
        }
        Ok(ElongationPredictor { cables, f_s, c_s, stiffness_at_tension, x_c: vec![0.0; nc] })
    }

    /// Back to zero elongation.
    pub fn reset(&mut self) {
        self.x_c.fill(0.0);
    }

    /// One step of length `dt` with the motor forces `forces` held over it and
    /// the motor rates `theta_dot` (from the encoders).
    pub fn step(&mut self, theta_dot: &[f64], forces: &[f64], dt: f64) {
        let e = &self.cables;
        for j in 0..self.x_c.len() {
            let f = forces[j];
            let t_c = f - dry_friction(self.f_s[j], self.c_s, theta_dot[j]);
            let at = if self.stiffness_at_tension { t_c } else { f };
            self.x_c[j] += dt / e.c_a[j] * (t_c - (e.k[j] + e.lambda[j] * at) * self.x_c[j]);
        }
    }
}

/// Seed 003 Eq. 35: alpha <- alpha + (Z^T)^+ [(r_d / R) d theta - d x_c], with
/// (Z^T)^+ = (Z Z^T)^-1 Z (Z of full row rank, N_c >= N_j) at the current estimate.
#[derive(Clone, Debug)]
pub struct JointAngleEstimator {
    /// The estimated joint angles [rad].
    pub alpha: Vec<f64>,
    data: Data,
    zeros: Vec<f64>,
    zzt: DMatrix<f64>,
    rhs: Vec<f64>,
    ratio: f64,
}

impl JointAngleEstimator {
    /// The estimator for `robot`, at alpha = 0 until [`JointAngleEstimator::start`]; errors when the
    /// robot has fewer cables than joints.
    pub fn new(robot: &Robot) -> Result<Self> {
        let (n, nc) = (robot.n_joints(), robot.n_cables());
        if nc < n {
            return Err(Error::input("sensors.joints", "motor-encoder estimation needs at least as many cables as joints"));
        }
        Ok(JointAngleEstimator {
            alpha: vec![0.0; n],
            data: robot.create_data(),
            zeros: vec![0.0; n],
            zzt: DMatrix::zeros(n, n),
            rhs: vec![0.0; n],
            ratio: robot.drum_radius() / robot.gear_ratio(),
        })
    }

    /// Starts the estimate at `alpha0` (seed 003: the robot straight at rest).
    pub fn start(&mut self, alpha0: &[f64]) -> Result<()> {
        check_vector("alpha0", alpha0, self.alpha.len())?;
        self.alpha.copy_from_slice(alpha0);
        Ok(())
    }

    /// One step: the motor angles moved by `d_theta` and the elongations by
    /// `d_x_c` (None: inelastic cables) since the last one.
    pub fn step(&mut self, robot: &Robot, d_theta: &[f64], d_x_c: Option<&[f64]>) -> Result<()> {
        let (n, nc) = (self.alpha.len(), d_theta.len());
        robot.evaluate(&mut self.data, &self.alpha, &self.zeros)?; // Z does not depend on velocities
        let z = &self.data.z;
        for i in 0..n {
            let mut s = 0.0;
            for j in 0..nc {
                let mut d = self.ratio * d_theta[j];
                if let Some(dx) = d_x_c {
                    d -= dx[j];
                }
                s += z[(i, j)] * d;
            }
            self.rhs[i] = s;
            for k in 0..n {
                let mut m = 0.0;
                for j in 0..nc {
                    m += z[(i, j)] * z[(k, j)];
                }
                self.zzt[(i, k)] = m;
            }
        }
        // L D L^T of Z Z^T and solve
        if !ldlt_in_place(&mut self.zzt) {
            return Err(Error::numerical("joint estimation", "Z Z^T is singular (seed 003 Eq. 35)"));
        }
        ldlt_solve(&self.zzt, &mut self.rhs);
        for i in 0..n {
            self.alpha[i] += self.rhs[i];
        }
        Ok(())
    }
}

/// Offline, on a recorded run: the elongations predicted by Eq. 58 at each
/// sample (zero at the first), from the sample times `t`, the motor angles
/// `theta` (one row per sample) and the motor forces `forces` (the force of
/// sample i - 1 held until sample i), with theta_dot by backward difference.
pub fn predict_elongations(
    t: &[f64],
    theta: &[Vec<f64>],
    forces: &[Vec<f64>],
    predictor: &mut ElongationPredictor,
) -> Result<Vec<Vec<f64>>> {
    let nc = predictor.x_c.len();
    check_rows("theta", theta, t.len(), nc)?;
    check_rows("forces", forces, t.len(), nc)?;
    predictor.reset();
    let mut theta_dot = vec![0.0; nc];
    let mut out = Vec::with_capacity(t.len());
    for i in 0..t.len() {
        if i > 0 {
            let dt = t[i] - t[i - 1];
            if !(dt > 0.0) {
                return Err(Error::input("t", format!("sample times must increase, got {} then {}", t[i - 1], t[i])));
            }
            for j in 0..nc {
                theta_dot[j] = (theta[i][j] - theta[i - 1][j]) / dt;
            }
            predictor.step(&theta_dot, &forces[i - 1], dt);
        }
        out.push(predictor.x_c.clone());
    }
    Ok(out)
}

/// The joint angles of a sampled loop from its motor encoders (seed 003 Eq. 35),
/// with the elongation increments of Eq. 58 when the cables are taken as elastic:
/// the estimator, the predictor and the buffers one sample needs, for the sensor
/// chain of a simulation and for a real robot's raw readings alike.
#[derive(Clone, Debug)]
pub struct MotorEncoderEstimate {
    /// The joint-angle estimator (Eq. 35).
    pub estimator: JointAngleEstimator,
    /// The elongation predictor (Eq. 58); `None`: x_c = 0.
    pub elongation: Option<ElongationPredictor>,
    theta_dot: Vec<f64>,
    x_c_prev: Vec<f64>,
    d_x_c: Vec<f64>,
}

impl MotorEncoderEstimate {
    /// `elastic`: the cables of Eq. 58 (None: x_c = 0, seed 003 tests 1-2);
    /// `stiffness_at_tension` as in [`ElongationPredictor::new`].
    pub fn new(robot: &Robot, elastic: Option<&ElasticCables>, stiffness_at_tension: bool) -> Result<Self> {
        let nc = robot.n_cables();
        let elongation = elastic
            .map(|e| {
                ElongationPredictor::new(e.clone(), robot.f_s().to_vec(), robot.c_s(), stiffness_at_tension)
                    .map_err(|err| Error::input("sensors.elastic", err.to_string()))
            })
            .transpose()?;
        Ok(MotorEncoderEstimate {
            estimator: JointAngleEstimator::new(robot)?,
            elongation,
            theta_dot: vec![0.0; nc],
            x_c_prev: vec![0.0; nc],
            d_x_c: vec![0.0; nc],
        })
    }

    /// Starts from the pose `alpha0` (the elongations from zero).
    pub fn start(&mut self, alpha0: &[f64]) -> Result<()> {
        if let Some(p) = &mut self.elongation {
            p.reset();
        }
        self.estimator.start(alpha0)
    }

    /// One sample: `d_theta` the motor-encoder increments since the last one,
    /// `commands` the motor forces held over it (Eq. 58), `dt` its length.
    /// Allocates nothing.
    pub fn step(&mut self, robot: &Robot, d_theta: &[f64], commands: &[f64], dt: f64) -> Result<&[f64]> {
        if let Some(predictor) = &mut self.elongation {
            // seed 003 Eq. 58, theta_dot from the encoder difference
            self.x_c_prev.copy_from_slice(&predictor.x_c);
            for (v, d) in self.theta_dot.iter_mut().zip(d_theta) {
                *v = d / dt;
            }
            predictor.step(&self.theta_dot, commands, dt);
            for j in 0..self.d_x_c.len() {
                self.d_x_c[j] = predictor.x_c[j] - self.x_c_prev[j];
            }
        }
        // seed 003 Eq. 35
        self.estimator.step(robot, d_theta, self.elongation.as_ref().map(|_| self.d_x_c.as_slice()))?;
        Ok(&self.estimator.alpha)
    }
}

/// Offline, on a recorded run: the joint angles by Eq. 35 at each sample, from
/// `alpha0` at the first, the motor angles `theta` and the elongations `x_c`
/// (None: inelastic cables), one row per sample.
pub fn estimate_joint_angles(robot: &Robot, alpha0: &[f64], theta: &[Vec<f64>], x_c: Option<&[Vec<f64>]>) -> Result<Vec<Vec<f64>>> {
    let nc = robot.n_cables();
    check_rows("theta", theta, theta.len(), nc)?;
    if let Some(x) = x_c {
        check_rows("x_c", x, theta.len(), nc)?;
    }
    let mut estimator = JointAngleEstimator::new(robot)?;
    estimator.start(alpha0)?;
    let (mut d_theta, mut d_x) = (vec![0.0; nc], vec![0.0; nc]);
    let mut out = Vec::with_capacity(theta.len());
    for i in 0..theta.len() {
        if i > 0 {
            for j in 0..nc {
                d_theta[j] = theta[i][j] - theta[i - 1][j];
                if let Some(x) = x_c {
                    d_x[j] = x[i][j] - x[i - 1][j];
                }
            }
            estimator.step(robot, &d_theta, x_c.map(|_| d_x.as_slice()))?;
        }
        out.push(estimator.alpha.clone());
    }
    Ok(out)
}

/// `rows` has `len` rows of `width` finite values.
fn check_rows(quantity: &str, rows: &[Vec<f64>], len: usize, width: usize) -> Result<()> {
    if rows.len() != len {
        return Err(Error::input(quantity, format!("expected {len} samples, got {}", rows.len())));
    }
    for (i, row) in rows.iter().enumerate() {
        check_vector(&format!("{quantity}[{i}]"), row, width)?;
    }
    Ok(())
}
