//! The tension-free relative equilibrium of a spatial robot under a steady base rotation
//! Omega (psi_dot = Omega held by the base motor, alpha_dot = 0): the alpha rows of
//! d(q, (Omega, 0)) vanish. They are the gradient of the amended potential
//! V(alpha) - Omega^2 / 2 M_psi,psi(alpha) (the centrifugal load; docs/spatial.rst), so the
//! solve minimises it, as the planar rest pose minimises V: Newton with a Levenberg-Marquardt
//! shift that keeps the step a descent direction (its Hessian by central differences of the
//! exact gradient) and a backtracking line search on the amended potential. The result is a
//! stable relative equilibrium (a minimum); at Omega = 0 it is the rest pose.

use nalgebra::{DMatrix, DVector};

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

    /// The amended potential V - Omega^2 / 2 M_psi,psi at the evaluation in `data`.
    fn amended_potential(&self, data: &SpatialData, omega: f64) -> f64 {
        let m = if self.base.is_some() { data.mass[(0, 0)] } else { 0.0 };
        data.potential_energy - 0.5 * omega * omega * m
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
        let max_abs = |v: &[f64]| v.iter().fold(0.0f64, |m, x| m.max(x.abs()));
        let mut gradient = self.amended_gradient(&mut data, &alpha, omega, psi)?;
        let mut energy = self.amended_potential(&data, omega);
        let eps = 1e-7;
        for iteration in 0..200 {
            let hessian = crate::math::central_differences(&alpha, n, eps, None, |a, out| {
                out.copy_from_slice(&self.amended_gradient(&mut data, a, omega, psi)?);
                Ok(())
            })?;
            let hessian = (&hessian + hessian.transpose()) * 0.5;
            let mut escape = None;
            if max_abs(&gradient) < 1e-11 {
                // stationary: a minimum, or a saddle to leave along its most negative curvature
                // (a straight symmetric neck that buckles has a zero gradient there)
                let eig = hessian.clone().symmetric_eigen();
                let (k, lowest) =
                    eig.eigenvalues.iter().enumerate().fold((0, f64::INFINITY), |b, (i, v)| if *v < b.1 { (i, *v) } else { b });
                if lowest > -1e-9 * eig.eigenvalues.amax().max(1e-12) {
                    return Ok(RelativeEquilibrium { residual: max_abs(&gradient), alpha, iterations: iteration });
                }
                escape = Some(eig.eigenvectors.column(k) * 0.05);
            }
            if let Some(step) = escape {
                let e0 = energy;
                let mut moved = false;
                for sign in [1.0, -1.0] {
                    let trial: Vec<f64> = alpha.iter().zip(step.iter()).map(|(a, s)| a + sign * s).collect();
                    let g = self.amended_gradient(&mut data, &trial, omega, psi)?;
                    let e = self.amended_potential(&data, omega);
                    if e < e0 {
                        (alpha, gradient, energy, moved) = (trial, g, e, true);
                        break;
                    }
                }
                if !moved {
                    return Err(Error::numerical(
                        "relative_equilibrium",
                        format!("a saddle at alpha = {alpha:?} that no step along its negative curvature leaves"),
                    ));
                }
                continue;
            }
            // the smallest shift that makes the Hessian positive definite: a descent step
            let scale = hessian.diagonal().abs().max().max(1e-12);
            let mut shift = 0.0;
            let step = loop {
                let shifted = &hessian + DMatrix::identity(n, n) * shift;
                if let Some(c) = shifted.cholesky() {
                    break c.solve(&DVector::from_column_slice(&gradient));
                }
                shift = if shift == 0.0 { 1e-8 * scale } else { shift * 10.0 };
                if shift > 1e12 * scale {
                    return Err(Error::numerical("relative_equilibrium", format!("no descent direction at alpha = {alpha:?}")));
                }
            };
            let slope: f64 = -step.iter().zip(&gradient).map(|(s, g)| s * g).sum::<f64>();
            let mut t = 1.0;
            let mut left_the_range = false;
            loop {
                let trial: Vec<f64> = alpha.iter().zip(step.iter()).map(|(a, s)| a - t * s).collect();
                let inside = trial.iter().all(|a| a.abs() < self.planar.alpha_limit);
                left_the_range |= !inside;
                if inside {
                    let g = self.amended_gradient(&mut data, &trial, omega, psi)?;
                    let e = self.amended_potential(&data, omega);
                    // Armijo, or (near the minimum, where V no longer resolves the decrease) a smaller gradient
                    if e <= energy + 1e-4 * t * slope
                        || (e - energy).abs() < 1e-14 * energy.abs().max(1.0) && max_abs(&g) < max_abs(&gradient)
                    {
                        alpha = trial;
                        gradient = g;
                        energy = e;
                        break;
                    }
                }
                t *= 0.5;
                if t < 1e-12 && left_the_range {
                    return Err(Error::numerical(
                        "relative_equilibrium",
                        format!(
                            "the potential keeps decreasing towards the joint limits (|alpha| < {:.1} deg) from alpha = {alpha:?}: \
                             the neck folds onto its stops (omega = {omega} rad/s)",
                            self.planar.alpha_limit.to_degrees()
                        ),
                    ));
                }
                if t < 1e-12 {
                    return Err(Error::numerical(
                        "relative_equilibrium",
                        format!("no decrease of the amended potential from alpha = {alpha:?} (omega = {omega} rad/s)"),
                    ));
                }
            }
        }
        Err(Error::numerical("relative_equilibrium", format!("no convergence in 200 Newton steps at omega = {omega} rad/s")))
    }
}
