//! Capstan friction between the cables and their pulleys: the tension drops
//! along a cable that slides over a pulley, t_out = t_in exp(-mu theta) in the
//! direction of sliding (Euler-Eytelwein), so the joints do not see the motor
//! tension, and what they see depends on the direction of motion.
//!
//! With friction the cable's torque is no longer -t dl/dalpha; it is the work of
//! the forces the cable applies to the robot: at each pulley the pull of its two
//! tangents, t_out d_out - t_in d_in at the axle, and the friction moment
//! sigma r (t_out - t_in) on the pulley's bar; at the attachment -t d. Per unit
//! motor tension this gives the columns of an effective transmission matrix
//! Z_mu (tau = Z_mu f), equal to Z when mu = 0 (the tests check it; the code
//! then keeps Z itself, to the last bit).
//!
//! The sliding direction over each pulley is that of the cable there: it slides
//! towards the motor at v_k = -d/dt (length of the path beyond pulley k). In the
//! dynamics the sign is regularised, tanh(v_k / v_0) with `capstan_velocity`
//! v_0; the statics take one direction for the whole cable (reeling in or paying
//! out: the two ends of the hysteresis). The wrap angles are those of the
//! robot's contact model (`model::pulleys`); an arc the wrapped model makes
//! negative has no contact, hence no friction.
//!
//! Assumed: the motor-side inertia (the reflected motor inertia of rigid cables)
//! is transmitted without friction, as the kinematic Z ties the motors to the
//! joints; the friction acts on the tension the motor applies.

use num_dual::Dual64;

use crate::error::{Error, Result};
use crate::model::pulleys::{path_contacts, Pt};
use crate::model::robot::Robot;
use crate::model::Side;

/// The direction the cables slide over their pulleys.
#[derive(Clone, Copy, Debug, PartialEq)]
pub enum Sliding {
    /// From the joint velocities, over each pulley, with the regularised sign tanh(v / v_0) (the dynamics).
    Velocity,
    /// Every cable reeled in (sliding towards its motor): the tension drops towards the joints.
    ReelingIn,
    /// Every cable paid out: the tension grows towards the joints.
    PayingOut,
}

impl Sliding {
    /// Parses "velocity", "reeling-in" (or "in") and "paying-out" (or "out"); errors on any other word.
    pub fn parse(word: &str) -> Result<Self> {
        match word {
            "velocity" => Ok(Sliding::Velocity),
            "reeling-in" | "in" => Ok(Sliding::ReelingIn),
            "paying-out" | "out" => Ok(Sliding::PayingOut),
            other => {
                Err(Error::invalid("sliding", format!("unknown direction '{other}'; use \"reeling-in\", \"paying-out\" or \"velocity\"")))
            }
        }
    }
}

impl Robot {
    /// The effective transmission Z_mu (n x n_cables, tau = Z_mu f for motor tensions f)
    /// at (alpha, alpha_dot) with capstan friction, into `z` (column-major); Z itself for
    /// cables without friction (see the module text).
    pub fn capstan_transmission_into(
        &self,
        z: &mut [f64],
        kinematic_z: &[f64],
        alpha: &[f64],
        alpha_dot: &[f64],
        sliding: Sliding,
    ) -> Result<()> {
        let n = self.n_joints;
        for j in 0..self.n_cables() {
            let column = &mut z[j * n..(j + 1) * n];
            if self.capstan_mu[j] == 0.0 {
                column.copy_from_slice(&kinematic_z[j * n..(j + 1) * n]);
            } else {
                self.capstan_column(j, alpha, alpha_dot, sliding, column)?;
            }
        }
        Ok(())
    }

    /// [`Robot::capstan_transmission_into`], allocating: an n x n_cables matrix, column j for cable j.
    pub fn capstan_transmission(&self, alpha: &[f64], alpha_dot: &[f64], sliding: Sliding) -> Result<nalgebra::DMatrix<f64>> {
        crate::error::check_vector("alpha_dot", alpha_dot, self.n_joints)?;
        let mut data = self.create_data();
        self.evaluate(&mut data, alpha, alpha_dot)?;
        let mut z = nalgebra::DMatrix::zeros(self.n_joints, self.n_cables());
        self.capstan_transmission_into(z.as_mut_slice(), data.z.as_slice(), alpha, alpha_dot, sliding)?;
        Ok(z)
    }

    /// The capstan column of cable `j`: the torques of its forces per unit motor tension.
    fn capstan_column(&self, j: usize, alpha: &[f64], alpha_dot: &[f64], sliding: Sliding, column: &mut [f64]) -> Result<()> {
        let path = self.path_of(j)?;
        let active = self.contacts_in_model(j, alpha)?;
        let r = self.pulley_radius;
        let fail = |why: String| Error::numerical(format!("capstan friction of cable '{}'", self.cables[j].name), why);
        // the contacts (active pulleys, then the tip) and their levels and sides
        let mut places: Vec<(usize, Side)> = path.pulleys.iter().zip(&active).filter(|(_, &on)| on).map(|(&p, _)| p).collect();
        places.push(path.end);
        let nodes = |alpha: &[Dual64]| -> Vec<(Pt<Dual64>, f64)> {
            let (centres, sig, end) = self.centres(path, alpha);
            (0..centres.len()).filter(|&k| active[k]).map(|k| (centres[k], sig[k])).chain([(end, 0.0)]).collect()
        };
        // one pass along alpha_dot: the geometry, and the rate of the length beyond each contact
        let along: Vec<Dual64> = alpha.iter().zip(alpha_dot).map(|(&a, &v)| Dual64::new(a, v)).collect();
        let at = nodes(&along);
        let contacts = path_contacts(&at, r).map_err(fail)?;
        let m = contacts.len(); // contacts, the tip last
        let mut beyond = Dual64::from_re(0.0); // length of the path beyond the contact
        let mut sign = vec![0.0; m];
        for k in (0..m).rev() {
            beyond += contacts[k].segment;
            // The cable's speed towards the motor relative to pulley k, at its leaving tangent
            // point: the free length beyond that point changes by material passing it and by the
            // point moving along the pulley (r times the rate of its angle on the pulley's bar,
            // in the wrapping sense s): v = -(d beyond/dt + s r (d angle(leave)/dt - omega_bar)).
            // Without the second term the friction's direction is wrong at slow sliding and can
            // inject power (reel power below joint power).
            let along_pulley = if k + 1 < m {
                let (lx, ly) = contacts[k].leave;
                let turn_rate = (lx.re * ly.eps - ly.re * lx.eps) / (lx.re * lx.re + ly.re * ly.re);
                let bar_rate: f64 = alpha_dot[..places[k].0].iter().sum();
                at[k].1 * r * (turn_rate - bar_rate)
            } else {
                0.0
            };
            let v = -(beyond.eps + along_pulley); // sliding speed towards the motor over contact k
            sign[k] = match sliding {
                Sliding::Velocity => (v / self.capstan_velocity).tanh(),
                Sliding::ReelingIn => 1.0,
                Sliding::PayingOut => -1.0,
            };
            beyond += contacts[k].wrap * r;
        }
        // tensions per unit motor tension, and the forces at the axles and the moments on the bars
        let mu = self.capstan_mu[j];
        let mut t = 1.0;
        let mut forces: Vec<([f64; 2], f64)> = Vec::with_capacity(m);
        for (k, c) in contacts.iter().enumerate() {
            let (arrive, leave) = ([c.arrive.0.re, c.arrive.1.re], [c.leave.0.re, c.leave.1.re]);
            if k + 1 == m {
                forces.push(([-t * arrive[0], -t * arrive[1]], 0.0)); // the tip is pulled back along the cable
            } else {
                let t_out = t * (-mu * sign[k] * c.wrap.re.max(0.0)).exp();
                let sigma = at[k].1;
                forces.push(([t_out * leave[0] - t * arrive[0], t_out * leave[1] - t * arrive[1]], sigma * r * (t_out - t)));
                t = t_out;
            }
        }
        // tau_i = sum_k F_k . dp_k/dalpha_i + M_k dtheta_k/dalpha_i (the bar of level l turns with joints i < l)
        column.fill(0.0);
        let reach = self.cables[j].attach + 1;
        let mut seed: Vec<Dual64> = alpha.iter().map(|&a| Dual64::from_re(a)).collect();
        for i in 0..reach {
            seed[i].eps = 1.0;
            let moved = nodes(&seed);
            seed[i].eps = 0.0;
            column[i] = forces
                .iter()
                .zip(&moved)
                .zip(&places)
                .map(|(((f, moment), (p, _)), &(level, _))| f[0] * p.0.eps + f[1] * p.1.eps + if i < level { *moment } else { 0.0 })
                .sum();
        }
        if column.iter().any(|v| !v.is_finite()) {
            return Err(fail(format!("non-finite transmission at alpha = {alpha:?}")));
        }
        Ok(())
    }
}

/// The pose where motor tensions hold the robot with capstan friction: one end of the static hysteresis.
#[derive(Clone, Debug, PartialEq)]
pub struct FrictionEquilibrium {
    /// Joint angles of the equilibrium [rad].
    pub alpha: Vec<f64>,
    /// Largest absolute torque residual of d(alpha, 0) - Z_mu f - J^T f_q [N m].
    pub residual: f64,
    /// Newton iterations taken.
    pub iterations: usize,
}

impl Robot {
    /// The static residual d(alpha, 0) - Z_mu f - J^T f_q with every cable sliding as
    /// `sliding` says (reeling in or paying out: at rest the dynamics' sign is 0).
    pub fn static_residual_with_friction(
        &self,
        alpha: &[f64],
        tensions: &[f64],
        f_ext: Option<&[f64]>,
        sliding: Sliding,
    ) -> Result<Vec<f64>> {
        crate::error::check_tensions("tensions", tensions, self.n_cables())?;
        let mut data = self.create_data();
        let mut z = vec![0.0; self.n_joints * self.n_cables()];
        let mut out = vec![0.0; self.n_joints];
        self.friction_residual_into(&mut data, &mut z, alpha, tensions, &crate::model::statics::wrench(f_ext)?, sliding, &mut out)?;
        Ok(out)
    }

    #[allow(clippy::too_many_arguments)]
    fn friction_residual_into(
        &self,
        data: &mut crate::Data,
        z: &mut [f64],
        alpha: &[f64],
        tensions: &[f64],
        wr: &[f64; 3],
        sliding: Sliding,
        out: &mut [f64],
    ) -> Result<()> {
        if sliding == Sliding::Velocity {
            return Err(Error::invalid("sliding", "at rest the cables slide in no direction: give \"reeling-in\" or \"paying-out\""));
        }
        crate::error::check_vector("tensions", tensions, self.n_cables())?;
        let rest = vec![0.0; self.n_joints];
        self.evaluate(data, alpha, &rest)?;
        self.capstan_transmission_into(z, data.z.as_slice(), alpha, &rest, sliding)?;
        crate::model::statics::static_residual_through(data, z, tensions, wr, out);
        Ok(())
    }

    /// The pose where the motor tensions `tensions` hold the robot (with the force
    /// `f_ext` on the end effector), every cable sliding as `sliding` says: the two
    /// directions give the two ends of the static hysteresis of capstan friction (the
    /// same pose without it). Newton's method from `start` (default straight) with a
    /// central-difference Jacobian and a backtracking step, to `tolerance` [N m].
    pub fn pose_under_tensions(
        &self,
        tensions: &[f64],
        f_ext: Option<&[f64]>,
        sliding: Sliding,
        start: Option<&[f64]>,
        tolerance: f64,
        max_iterations: usize,
    ) -> Result<FrictionEquilibrium> {
        // a pose held by a cable that pushes is no pose: a cable buckles (slack) instead
        crate::error::check_tensions("tensions", tensions, self.n_cables())?;
        let n = self.n_joints;
        if !(tolerance > 0.0 && tolerance.is_finite()) {
            return Err(Error::invalid("tolerance", format!("must be a positive number of N m, got {tolerance}")));
        }
        let wr = crate::model::statics::wrench(f_ext)?;
        let mut alpha = match start {
            Some(a) => {
                self.check_alpha(a)?;
                a.to_vec()
            }
            None => vec![0.0; n],
        };
        let mut data = self.create_data();
        let mut z = vec![0.0; n * self.n_cables()];
        let mut r = vec![0.0; n];
        let mut trial = vec![0.0; n];
        let norm = |v: &[f64]| v.iter().fold(0.0f64, |m, x| m.max(x.abs()));
        self.friction_residual_into(&mut data, &mut z, &alpha, tensions, &wr, sliding, &mut r)?;
        for iteration in 0..=max_iterations {
            if norm(&r) <= tolerance {
                return Ok(FrictionEquilibrium { alpha, residual: norm(&r), iterations: iteration });
            }
            if iteration == max_iterations {
                break;
            }
            // K = dr/dalpha by central differences (Z_mu has no closed-form derivative here)
            let h = 1e-7;
            let mut k = nalgebra::DMatrix::zeros(n, n);
            let (mut plus, mut minus) = (vec![0.0; n], vec![0.0; n]);
            for i in 0..n {
                let mut a = alpha.clone();
                a[i] += h;
                self.friction_residual_into(&mut data, &mut z, &a, tensions, &wr, sliding, &mut plus)?;
                a[i] -= 2.0 * h;
                self.friction_residual_into(&mut data, &mut z, &a, tensions, &wr, sliding, &mut minus)?;
                for row in 0..n {
                    k[(row, i)] = (plus[row] - minus[row]) / (2.0 * h);
                }
            }
            let step = k
                .lu()
                .solve(&nalgebra::DVector::from_column_slice(&r))
                .ok_or_else(|| Error::numerical("pose under tensions", format!("singular stiffness at alpha = {alpha:?}")))?;
            let mut scale = 1.0;
            loop {
                for i in 0..n {
                    trial[i] = (alpha[i] - scale * step[i]).clamp(-self.alpha_limit, self.alpha_limit);
                }
                self.friction_residual_into(&mut data, &mut z, &trial, tensions, &wr, sliding, &mut plus)?;
                if norm(&plus) < norm(&r) || scale < 1e-6 {
                    break;
                }
                scale *= 0.5;
            }
            alpha.copy_from_slice(&trial);
            r.copy_from_slice(&plus);
        }
        Err(Error::numerical(
            "pose under tensions",
            format!("no equilibrium within {max_iterations} iterations (residual {:.3e} N m at alpha = {alpha:?})", norm(&r)),
        ))
    }
}
