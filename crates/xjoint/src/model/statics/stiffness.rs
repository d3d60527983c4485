//! The total potential Phi and its exact Hessian, the stiffness K (seed 001 Eq. 12;
//! seed 000 Eq. 13), and the static residual d(alpha, 0) - Z f - J^T f_q, its gradient.

use nalgebra::DMatrix;
use num_dual::{DualNum, HyperDual64};

use crate::error::{check_vector, Error, Result};
use crate::model::cables::{segment_length_generic, segment_length_parts, Segment, SegmentInputs};
use crate::model::joint::{shape, JointGeometry};
use crate::model::pulleys::PulleyContact;
use crate::model::robot::Robot;
use crate::Interrupt;

/// Total potential Phi(alpha) = U + sum f_j l_j - f_q . q, generic over the scalar;
/// without `separable` only its terms that couple the joints (gravity and the
/// end-effector force), the springs and cables (each a function of one joint
/// angle) left out.
fn potential<D: DualNum<Primitive = f64> + Copy>(robot: &Robot, alpha: &[D], f: &[f64], f_q: &[f64], separable: bool) -> Result<D> {
    let (l, b, r) = (robot.diagonal_length, robot.short_length, robot.pulley_radius);
    let g = robot.gravity;
    let mut theta = D::from(robot.base_angle);
    let mut origin = (D::from(0.0), D::from(0.0));
    let mut phi_total = D::from(0.0);
    let mut lengths_term = D::from(0.0);
    let lift = |m: f64, p: (D, D)| -(p.0 * (m * g[0]) + p.1 * (m * g[1]));
    for (k, &a) in alpha.iter().enumerate() {
        let sh = shape(a, l, b);
        let (s, c) = theta.sin_cos();
        // a point rho * u of the joint frame, u = (-sin(a/2), cos(a/2))
        let at = |rho: D| {
            let (qx, qy) = (-(rho * sh.sin_half), rho * sh.cos_half);
            (origin.0 + c * qx - s * qy, origin.1 + s * qx + c * qy)
        };
        phi_total += lift(robot.short_bar_mass, at(sh.h));
        phi_total += lift(robot.left_diagonal_mass[k], at(sh.l_right * 0.5));
        phi_total += lift(robot.right_diagonal_mass[k], at(sh.l_left * 0.5));
        if separable {
            let sl = sh.l_left - robot.free_length_left[k];
            let sr = sh.l_right - robot.free_length_right[k];
            phi_total += sl * sl * (0.5 * robot.k_left[k]) + sr * sr * (0.5 * robot.k_right[k]);
            if robot.pulley_contact == PulleyContact::Wrapped {
                let (phi, psi) = sh.bar_angles();
                let inputs = SegmentInputs { l_left: sh.l_left, l_right: sh.l_right, phi, psi, h: sh.h, sin_half: sh.sin_half };
                for (j, cable) in robot.cables.iter().enumerate() {
                    if cable.segments[k] != Segment::None && f[j] != 0.0 {
                        lengths_term += segment_length_generic(cable.segments[k], &inputs, a, r) * f[j];
                    }
                }
            }
        }
        origin = at(sh.h);
        theta += a;
    }
    let (s, c) = theta.sin_cos();
    let ee = (origin.0 - s * robot.ee_offset, origin.1 + c * robot.ee_offset);
    phi_total += lift(robot.ee_mass, ee);
    let q = [ee.0, ee.1, theta];
    for (fq, qi) in f_q.iter().zip(q) {
        phi_total -= qi * *fq;
    }
    if robot.pulley_contact == PulleyContact::Taut {
        lengths_term += taut_lengths_term(robot, alpha, f)?;
    }
    Ok(phi_total + lengths_term)
}

/// sum_j f_j l_j of taut cables: each length couples the joints it crosses (`model::pulleys`).
fn taut_lengths_term<D: DualNum<Primitive = f64> + Copy>(robot: &Robot, alpha: &[D], f: &[f64]) -> Result<D> {
    let mut sum = D::from(0.0);
    for (j, &fj) in f.iter().enumerate() {
        if fj != 0.0 {
            sum += robot.taut_length(j, alpha)? * fj;
        }
    }
    Ok(sum)
}

/// Adds to `k` the Hessian of `phi` at alpha, one hyper-dual evaluation per pair of joints
/// (n^3 work: with `interrupt` set it stops between rows, `k` then incomplete).
fn add_hessian(
    k: &mut DMatrix<f64>,
    alpha: &[f64],
    interrupt: Option<&Interrupt>,
    phi: impl Fn(&[HyperDual64]) -> Result<HyperDual64>,
) -> Result<()> {
    let n = alpha.len();
    let mut x = vec![HyperDual64::from_re(0.0); n];
    for i in 0..n {
        if interrupt.is_some_and(Interrupt::is_set) {
            return Ok(());
        }
        for j in 0..=i {
            for (m, xm) in x.iter_mut().enumerate() {
                let e1 = if m == i { 1.0 } else { 0.0 };
                let e2 = if m == j { 1.0 } else { 0.0 };
                *xm = HyperDual64::new(alpha[m], e1, e2, 0.0);
            }
            let v = phi(&x)?.eps1eps2;
            k[(i, j)] += v;
            if i != j {
                k[(j, i)] += v;
            }
        }
    }
    Ok(())
}

/// The end-effector force as a 3-vector [f_x, f_y, m_z] (zero if none), checked.
pub(crate) fn wrench(f_ext: Option<&[f64]>) -> Result<[f64; 3]> {
    Ok(crate::model::Wrench::from_option("f_ext", f_ext)?.0)
}

impl Robot {
    /// Exact stiffness K = d/dalpha (d(alpha, 0) - Z f - J^T f_q) at constant
    /// tensions and external force (seed 001 Eq. 12; seed 000 Eq. 13).
    pub fn stiffness(&self, alpha: &[f64], tensions: &[f64], f_ext: Option<&[f64]>) -> Result<DMatrix<f64>> {
        crate::error::check_tensions("tensions", tensions, self.n_cables())?;
        let n = self.n_joints;
        let mut k = DMatrix::zeros(n, n);
        self.stiffness_into(&mut k, alpha, tensions, &wrench(f_ext)?, None)?;
        Ok(k)
    }

    /// [`Robot::stiffness`] into an n x n buffer (allocates only with gravity
    /// or an end-effector force, for their hyper-dual Hessian); `Error::Interrupted`
    /// when `interrupt` is set meanwhile.
    pub(crate) fn stiffness_into(
        &self,
        k: &mut DMatrix<f64>,
        alpha: &[f64],
        tensions: &[f64],
        wr: &[f64; 3],
        interrupt: Option<&Interrupt>,
    ) -> Result<()> {
        // finite values only: a Newton iterate may pass the joint range on its way (the rest
        // pose then says where its minimum lies)
        check_vector("alpha", alpha, self.n_joints())?;
        check_vector("tensions", tensions, self.n_cables())?;
        let wr = *wr;
        k.fill(0.0);
        // The springs and cables depend on one joint angle each: a diagonal Hessian from the
        // closed-form second derivatives, V = k (l - l0)^2 / 2 -> k (l'^2 + (l - l0) l''), f_j l_j -> f_j l_j''.
        for (i, &a) in alpha.iter().enumerate() {
            // only second derivatives are needed: no bar-angle values (acos) nor wrapped lengths (atan)
            let g = JointGeometry::evaluate(a, self.diagonal_length, self.short_length, false);
            let spring = |stiff: f64, l: crate::model::joint::D2, free: f64| stiff * (l.d1 * l.d1 + (l.v - free) * l.d2);
            k[(i, i)] =
                spring(self.k_left[i], g.l_left, self.free_length_left[i]) + spring(self.k_right[i], g.l_right, self.free_length_right[i]);
            if self.pulley_contact == PulleyContact::Wrapped {
                for (cable, f) in self.cables.iter().zip(tensions) {
                    k[(i, i)] += f * segment_length_parts(cable.segments[i], &g, a, self.pulley_radius, false).d2;
                }
            }
        }
        // Gravity, the end-effector force and taut cables couple the joints: exact Hessian by hyper-dual numbers.
        if self.gravity != [0.0, 0.0] || wr != [0.0; 3] || self.pulley_contact == PulleyContact::Taut {
            add_hessian(k, alpha, interrupt, |x| potential(self, x, tensions, &wr, false))?;
            crate::interrupt::check(interrupt, "stiffness")?;
        }
        if k.iter().any(|v| !v.is_finite()) {
            return Err(Error::numerical("stiffness", format!("non-finite Hessian at alpha = {alpha:?}")));
        }
        Ok(())
    }

    /// Static residual d(alpha, 0) - Z f - J^T f_q (the gradient of Phi).
    pub fn static_residual(&self, alpha: &[f64], tensions: &[f64], f_ext: Option<&[f64]>) -> Result<Vec<f64>> {
        crate::error::check_tensions("tensions", tensions, self.n_cables())?;
        let mut data = self.create_data();
        self.static_residual_with(&mut data, alpha, tensions, &wrench(f_ext)?)
    }

    pub(super) fn static_residual_with(&self, data: &mut crate::Data, alpha: &[f64], tensions: &[f64], wr: &[f64; 3]) -> Result<Vec<f64>> {
        let mut out = vec![0.0; self.n_joints];
        self.static_residual_into(data, alpha, tensions, wr, &vec![0.0; self.n_joints], &mut out)?;
        Ok(out)
    }

    /// The static residual into `out` (n values), allocation-free; `rest` holds n zeros.
    pub(super) fn static_residual_into(
        &self,
        data: &mut crate::Data,
        alpha: &[f64],
        tensions: &[f64],
        wr: &[f64; 3],
        rest: &[f64],
        out: &mut [f64],
    ) -> Result<()> {
        check_vector("tensions", tensions, self.n_cables())?;
        // the lean evaluation at rest: the torques, Z and J need neither the cable lengths nor the bar angles
        self.evaluate_for_control(data, alpha, rest)?;
        static_residual_of(data, tensions, wr, out);
        Ok(())
    }
}

/// The static residual d(alpha, 0) - Z f - J^T f_q from the evaluation at rest in `data`.
pub(super) fn static_residual_of(data: &crate::Data, tensions: &[f64], wr: &[f64; 3], out: &mut [f64]) {
    static_residual_through(data, data.z.as_slice(), tensions, wr, out);
}

/// The same with the transmission `z` (n x n_cables, column-major) in place of Z (capstan friction's Z_mu).
pub(crate) fn static_residual_through(data: &crate::Data, z: &[f64], tensions: &[f64], wr: &[f64; 3], out: &mut [f64]) {
    let n = out.len();
    let jac = data.jacobian.as_slice(); // column-major: Z n x nc, J 3 x n
    for (i, v) in out.iter_mut().enumerate() {
        *v = data.potential_gradient[i] - jac[3 * i] * wr[0] - jac[3 * i + 1] * wr[1] - jac[3 * i + 2] * wr[2];
    }
    for (z_j, f) in z.chunks_exact(n).zip(tensions) {
        for (v, z_ij) in out.iter_mut().zip(z_j) {
            *v -= z_ij * f;
        }
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    /// The split stiffness (closed-form diagonal + hyper-dual coupling) equals the
    /// hyper-dual Hessian of the whole potential.
    #[test]
    fn split_stiffness_equals_the_hessian_of_the_whole_potential() {
        for name in crate::model::presets::names() {
            let robot = crate::model::presets::load(name).unwrap();
            let n = robot.n_joints();
            for (f_ext, seed) in [([0.0; 3], 0.3), ([0.7, -1.3, 0.02], 1.1)] {
                let alpha: Vec<f64> = (0..n).map(|i| 0.5 * ((i as f64) * 1.3 + seed).sin()).collect();
                let f: Vec<f64> = (0..robot.n_cables()).map(|j| 12.0 + 5.0 * j as f64).collect();
                let k = robot.stiffness(&alpha, &f, Some(&f_ext)).unwrap();
                let mut reference = DMatrix::zeros(n, n);
                add_hessian(&mut reference, &alpha, None, |x| potential(&robot, x, &f, &f_ext, true)).unwrap();
                let gap = (&k - &reference).amax() / reference.amax();
                assert!(gap < 1e-12, "{name}: relative gap {gap}");
            }
        }
    }
}
