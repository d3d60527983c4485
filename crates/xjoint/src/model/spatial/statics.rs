//! The tension-free relative equilibrium of a spatial robot under a steady base rotation
//! Omega (psi_dot = Omega held by the base motor, alpha_dot = 0): the alpha rows of
//! d(q, (Omega, 0)) vanish. They are the gradient of the amended potential
//! V(alpha) - Omega^2 / 2 M_psi,psi(alpha) (the centrifugal load; docs/spatial.rst), so the
//! solve is Newton on that gradient, its Hessian by central differences of the exact
//! gradient, with a step halved until the gradient's norm decreases. At Omega = 0 this is the
//! rest pose.

use crate::error::{Error, Result};
use crate::model::spatial::{SpatialData, SpatialRobot};

/// Options and result of [`SpatialRobot::relative_equilibrium`].
#[derive(Clone, Debug, PartialEq)]
pub struct RelativeEquilibrium {
    /// The joint angles [rad].
    pub alpha: Vec<f64>,
    /// The largest residual torque left [N m].
    pub residual: f64,
    /// Newton iterations used.
    pub iterations: usize,
}

impl SpatialRobot {
    /// The alpha rows of d at alpha with the base turning at `omega` (no tension).
    fn amended_gradient(&self, data: &mut SpatialData, alpha: &[f64], omega: f64, psi: f64) -> Result<Vec<f64>> {
        let nb = self.base_dof();
        let mut q = vec![0.0; self.n_dof()];
        let mut q_dot = vec![0.0; self.n_dof()];
        if nb == 1 {
            q[0] = psi;
            q_dot[0] = omega;
        }
        q[nb..].copy_from_slice(alpha);
        self.evaluate(data, &q, &q_dot)?;
        Ok(data.bias.as_slice()[nb..].to_vec())
    }

    /// The tension-free relative equilibrium at base rate `omega` [rad/s] (the rest pose at 0),
    /// from `start` (default: straight), at base angle `psi` (the equilibrium does not depend on
    /// it when gravity is along the base axis). A robot without a base takes only omega = 0.
    pub fn relative_equilibrium(&self, omega: f64, psi: f64, start: Option<&[f64]>) -> Result<RelativeEquilibrium> {
        if !omega.is_finite() || !psi.is_finite() {
            return Err(Error::input("omega", format!("omega and psi must be finite, got {omega} and {psi}")));
        }
        if self.base.is_none() && omega != 0.0 {
            return Err(Error::input("omega", "this robot has no base joint: only omega = 0 (its rest pose)"));
        }
        let n = self.n_joints();
        let mut alpha = match start {
            Some(s) => {
                crate::error::check_vector("start", s, n)?;
                s.to_vec()
            }
            None => vec![0.0; n],
        };
        let mut data = self.create_data();
        let norm = |v: &[f64]| v.iter().map(|x| x * x).sum::<f64>().sqrt();
        let mut r = self.amended_gradient(&mut data, &alpha, omega, psi)?;
        let eps = 1e-7;
        for iteration in 0..100 {
            if norm(&r) < 1e-12 {
                return Ok(RelativeEquilibrium { residual: r.iter().fold(0.0, |m, x| m.max(x.abs())), alpha, iterations: iteration });
            }
            let mut hessian = nalgebra::DMatrix::zeros(n, n);
            for j in 0..n {
                let mut a = alpha.clone();
                a[j] += eps;
                let up = self.amended_gradient(&mut data, &a, omega, psi)?;
                a[j] -= 2.0 * eps;
                let down = self.amended_gradient(&mut data, &a, omega, psi)?;
                for i in 0..n {
                    hessian[(i, j)] = (up[i] - down[i]) / (2.0 * eps);
                }
            }
            let hessian = (&hessian + hessian.transpose()) * 0.5;
            let step = hessian
                .lu()
                .solve(&nalgebra::DVector::from_column_slice(&r))
                .ok_or_else(|| Error::numerical("relative_equilibrium", format!("singular stiffness at alpha = {alpha:?}")))?;
            let mut t = 1.0;
            loop {
                let trial: Vec<f64> = alpha.iter().zip(step.iter()).map(|(a, s)| a - t * s).collect();
                if let Ok(rt) = self.amended_gradient(&mut data, &trial, omega, psi) {
                    if norm(&rt) < norm(&r) || t < 1e-6 {
                        alpha = trial;
                        r = rt;
                        break;
                    }
                }
                t *= 0.5;
                if t < 1e-9 {
                    return Err(Error::numerical("relative_equilibrium", format!("no descent from alpha = {alpha:?}")));
                }
            }
            if alpha.iter().any(|a| a.abs() > self.planar.alpha_limit) {
                return Err(Error::numerical(
                    "relative_equilibrium",
                    format!("left the joint range at omega = {omega} rad/s (alpha = {alpha:?}): the neck folds"),
                ));
            }
        }
        Err(Error::numerical("relative_equilibrium", format!("no convergence in 100 Newton steps at omega = {omega} rad/s")))
    }
}
