//! End-effector kinematics (seed 000 Eq. 4, seed 001 Eqs. 6-8) and the world
//! coordinates of every bar tip, for drawing.

use nalgebra::{DMatrix, DVector};

use crate::error::{Error, Result};
use crate::model::joint::JointGeometry;
use crate::model::robot::Robot;

/// World coordinates of the bars of one joint: tips A, B (base bar), C, D (top bar).
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct JointPoints {
    /// Left tip A of the base bar [m].
    pub a: [f64; 2],
    /// Right tip B of the base bar [m].
    pub b: [f64; 2],
    /// Left tip C of the top bar [m].
    pub c: [f64; 2],
    /// Right tip D of the top bar [m].
    pub d: [f64; 2],
}

impl Robot {
    /// End-effector pose [x, y, gamma]: the offset point h_o along the outward
    /// normal of the last top bar, gamma = base angle + sum(alpha).
    /// (Seed 000 Eq. 4 writes -cos(gamma_n) h_o for y, a sign slip: the offset
    /// lies along the normal (-sin gamma_n, cos gamma_n), consistent with its x term.)
    pub fn end_effector(&self, alpha: &[f64]) -> Result<[f64; 3]> {
        self.check_alpha(alpha)?;
        let (mut x, mut y, mut angle) = (0.0, 0.0, self.base_angle);
        for &a in alpha {
            let h = self.joint_geometry(a).h.v;
            // seed 000 Eq. 4: step h along the direction gamma_{i-1} + alpha_i / 2
            x -= (angle + a / 2.0).sin() * h;
            y += (angle + a / 2.0).cos() * h;
            angle += a;
        }
        Ok([x - angle.sin() * self.ee_offset, y + angle.cos() * self.ee_offset, angle])
    }

    /// Jacobian of the chosen end-effector coordinates (rows in `outputs` order).
    pub fn jacobian(&self, alpha: &[f64], outputs: Outputs) -> Result<DMatrix<f64>> {
        let mut data = self.create_data();
        self.evaluate(&mut data, alpha, &vec![0.0; self.n_joints()])?;
        Ok(select_rows(&data.jacobian, outputs))
    }

    /// J_dot * alpha_dot for the chosen coordinates.
    pub fn jacobian_dot_times(&self, alpha: &[f64], alpha_dot: &[f64], outputs: Outputs) -> Result<DVector<f64>> {
        let mut data = self.create_data();
        self.evaluate(&mut data, alpha, alpha_dot)?;
        Ok(DVector::from_iterator(outputs.len(), outputs.rows().iter().map(|&r| data.jacobian_dot_alpha_dot[r])))
    }

    /// Geometry of every joint at alpha (h, side lengths, phi, psi and their derivatives).
    pub fn joint_geometries(&self, alpha: &[f64]) -> Result<Vec<JointGeometry>> {
        self.check_alpha(alpha)?;
        Ok(alpha.iter().map(|&a| self.joint_geometry(a)).collect())
    }

    /// World coordinates of the bar tips of every joint, for drawing.
    pub fn joint_points(&self, alpha: &[f64]) -> Result<Vec<JointPoints>> {
        self.check_alpha(alpha)?;
        let mut out = Vec::with_capacity(alpha.len());
        let (mut origin, mut angle) = ([0.0, 0.0], self.base_angle);
        for &a in alpha {
            let tips = JointGeometry::tips(a, self.diagonal_length, self.short_length);
            let (s, c) = angle.sin_cos();
            let world = |p: [f64; 2]| [origin[0] + c * p[0] - s * p[1], origin[1] + s * p[0] + c * p[1]];
            let jp = JointPoints { a: world(tips[0]), b: world(tips[1]), c: world(tips[2]), d: world(tips[3]) };
            origin = [(jp.c[0] + jp.d[0]) / 2.0, (jp.c[1] + jp.d[1]) / 2.0];
            angle += a;
            out.push(jp);
        }
        Ok(out)
    }
}

/// Rows of a 3 x n (x, y, gamma) matrix in the order of `outputs`.
pub fn select_rows(full: &DMatrix<f64>, outputs: Outputs) -> DMatrix<f64> {
    DMatrix::from_fn(outputs.len(), full.ncols(), |r, c| full[(outputs.rows()[r], c)])
}

/// Which end-effector coordinates a Jacobian or a controller uses.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub struct Outputs {
    rows: [usize; 3],
    len: usize,
}

impl Outputs {
    /// Parses a string of coordinate letters among "x", "y" and "g" (gamma),
    /// in the order wanted, e.g. "xy", "xyg", "g".
    pub fn parse(text: &str) -> Result<Self> {
        let mut rows = [0; 3];
        let mut len = 0;
        for ch in text.chars() {
            let row = match ch {
                'x' => 0,
                'y' => 1,
                'g' => 2,
                _ => {
                    return Err(Error::input(
                        "outputs",
                        format!("unknown coordinate '{ch}' in \"{text}\"; use letters among \"x\", \"y\", \"g\" (gamma)"),
                    ))
                }
            };
            if rows[..len].contains(&row) {
                return Err(Error::input("outputs", format!("coordinate '{ch}' is repeated in \"{text}\"")));
            }
            rows[len] = row;
            len += 1;
        }
        if len == 0 {
            return Err(Error::input("outputs", "give at least one coordinate among \"x\", \"y\", \"g\""));
        }
        Ok(Outputs { rows, len })
    }

    /// Row indices into (x, y, gamma).
    pub fn rows(&self) -> &[usize] {
        &self.rows[..self.len]
    }

    /// Number of coordinates selected (1 to 3).
    pub fn len(&self) -> usize {
        self.len
    }

    /// Always false: a parsed `Outputs` has at least one coordinate.
    pub fn is_empty(&self) -> bool {
        self.len == 0
    }
}
