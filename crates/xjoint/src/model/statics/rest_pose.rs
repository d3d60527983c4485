//! The rest pose: no tension, the springs and gravity only (a local minimum of the
//! potential energy, by Newton's method with a Levenberg-Marquardt shift).

use nalgebra::{DMatrix, DVector};

use crate::error::{Error, Result};
use crate::model::robot::Robot;
use crate::Interrupt;

/// The iteration cap of [`Robot::rest_pose`].
const REST_POSE_ITERATIONS: usize = 300;

/// The rest pose: all tensions zero.
#[derive(Clone, Debug, PartialEq)]
pub struct RestPose {
    /// Joint angles of the rest pose [rad].
    pub alpha: Vec<f64>,
    /// Largest absolute torque residual [N m].
    pub residual: f64,
    /// Newton iterations taken.
    pub iterations: usize,
    /// Smallest eigenvalue of the stiffness (> 0: a stable rest pose).
    pub min_stiffness: f64,
}

impl Robot {
    /// The rest pose (no tension: springs and gravity only), a local minimum of
    /// the potential energy reached from `start` (default: straight) by a
    /// Newton method with a Levenberg-Marquardt shift and an energy line search.
    pub fn rest_pose(&self, start: Option<&[f64]>) -> Result<RestPose> {
        self.rest_pose_with(start, None)
    }

    /// [`Robot::rest_pose`] that stops with `Error::Interrupted` when `interrupt` is set
    /// (checked in every iteration and every row of the Hessian); its progress counts the
    /// iterations against the cap of 300.
    pub fn rest_pose_with(&self, start: Option<&[f64]>, interrupt: Option<&Interrupt>) -> Result<RestPose> {
        if let Some(i) = interrupt {
            i.begin(REST_POSE_ITERATIONS as u64);
        }
        let done = |r: RestPose| {
            if let Some(i) = interrupt {
                i.finish();
            }
            Ok(r)
        };
        let n = self.n_joints;
        let mut alpha = match start {
            Some(s) => {
                self.check_alpha(s)?;
                s.to_vec()
            }
            None => vec![0.0; n],
        };
        let zero_f = vec![0.0; self.n_cables()];
        let mut data = self.create_data();
        let energy = |a: &[f64]| -> Result<f64> { self.potential_energy(a) };
        let mut u = energy(&alpha)?;
        for iteration in 0..REST_POSE_ITERATIONS {
            crate::interrupt::check(interrupt, "rest pose")?;
            if let Some(i) = interrupt {
                i.advance(1);
            }
            let grad = DVector::from_vec(self.static_residual_with(&mut data, &alpha, &zero_f, &[0.0; 3])?);
            let mut k = DMatrix::zeros(n, n);
            self.stiffness_into(&mut k, &alpha, &zero_f, &[0.0; 3], interrupt)?;
            let gmax = grad.amax();
            if gmax < 1e-11 {
                let eig = k.clone().symmetric_eigen();
                let (imin, min_stiffness) =
                    eig.eigenvalues.iter().enumerate().fold((0, f64::INFINITY), |m, (i, v)| if *v < m.1 { (i, *v) } else { m });
                if min_stiffness > 0.0 {
                    // a minimum of the energy past the joint range is no rest pose: the bars
                    // meet their stops first (e.g. a long chain buckling under gravity)
                    if let Some((i, a)) = alpha.iter().enumerate().find(|(_, a)| a.abs() > self.alpha_limit() + 1e-9) {
                        return Err(Error::numerical(
                            "rest pose",
                            format!(
                                "the springs do not hold the robot within its joint range: the energy minimum found puts joint {} at {:.1} deg, past the limit of {:.1} deg (geometry.joint_limit_deg); stiffer springs or lighter bars keep it in range",
                                i + 1,
                                a.to_degrees(),
                                self.alpha_limit().to_degrees()
                            ),
                        ));
                    }
                    return done(RestPose { alpha, residual: gmax, iterations: iteration, min_stiffness });
                }
                // A saddle or a maximum (e.g. a straight robot buckling under gravity):
                // leave it along the direction of negative stiffness.
                let dir = eig.eigenvectors.column(imin);
                let trial: Vec<f64> = alpha.iter().zip(dir.iter()).map(|(a, d)| a + 0.05 * d).collect();
                alpha = trial;
                u = energy(&alpha)?;
                continue;
            }
            // Newton direction on the Hessian shifted until positive definite
            let mut shift = 0.0;
            let step = loop {
                let h = &k + DMatrix::identity(n, n) * shift;
                if let Some(ch) = h.cholesky() {
                    break ch.solve(&(-&grad));
                }
                shift = if shift == 0.0 { 1e-6 * (1.0 + k.amax()) } else { shift * 10.0 };
                if shift > 1e12 {
                    return Err(Error::numerical("rest pose", "could not find a descent direction"));
                }
            };
            if shift == 0.0 && gmax < 1e-6 {
                // close to a minimum: full Newton steps (the energy no longer
                // resolves the decrease, its changes are at the rounding level)
                for (a, s) in alpha.iter_mut().zip(step.iter()) {
                    *a += s;
                }
                u = energy(&alpha)?;
                continue;
            }
            // backtracking line search on the energy, joint steps of at most 0.5 rad
            let slope = grad.dot(&step);
            let mut t = (0.5 / step.amax()).min(1.0);
            let mut accepted = false;
            for _ in 0..60 {
                let trial: Vec<f64> = alpha.iter().zip(step.iter()).map(|(a, s)| a + t * s).collect();
                let ut = energy(&trial)?;
                if ut <= u + 1e-4 * t * slope {
                    alpha = trial;
                    u = ut;
                    accepted = true;
                    break;
                }
                t *= 0.5;
            }
            if !accepted {
                if gmax < 1e-8 {
                    // at the rounding level of the energy: the gradient is as small as it gets
                    let min_stiffness = k.symmetric_eigenvalues().min();
                    if min_stiffness > 0.0 {
                        return done(RestPose { alpha, residual: gmax, iterations: iteration, min_stiffness });
                    }
                }
                return Err(Error::numerical("rest pose", format!("line search failed at alpha = {alpha:?} (gradient {gmax:.3e} N m)")));
            }
        }
        Err(Error::numerical("rest pose", format!("no convergence in {REST_POSE_ITERATIONS} iterations")))
    }
}
