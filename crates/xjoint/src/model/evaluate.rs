//! The evaluation of the model into a [`Data`] (its buffers, allocated once per
//! robot as Pinocchio's Data / MuJoCo's mjData), allocating nothing.
//!
//! [`Robot::evaluate`] fills, for given alpha and alpha_dot:
//! - kinematics: the end-effector pose, its Jacobian J (rows x, y, gamma) and
//!   J_dot * alpha_dot;
//! - cables: the variable lengths, Z (seed 003 Eq. 22) and Z_dot^T alpha_dot;
//! - dynamics: M (bars, end effector and reflected motor inertia, seed 003
//!   Eq. 24), and d = c + g + f_r in M alpha_ddot + d = Z f + J^T f_q
//!   (seed 001 Eq. 1, seed 000 Eq. 5), with the potential energy.
//!
//! Bodies. Each joint i carries three moving bodies: its left and right
//! diagonal bars and its top bar (the base bar of joint 1 is fixed); the end
//! effector adds a body at the offset point. For a body with mass m, rotary
//! inertia I, centre p and angle theta, the equations of motion are
//! sum_b J_p^T m (J_p alpha_ddot + J_dot_p alpha_dot) + J_theta^T I (...)
//! (Lagrange for planar rigid bodies), which gives M and the Coriolis vector c
//! exactly from body Jacobians and velocity-product accelerations.

use nalgebra::Vector3;

use crate::error::{all_finite, Error, Result};
use crate::model::cables::segment_length_parts;
use crate::model::data::Data;
use crate::model::joint::{JointGeometry, D2, P2};
use crate::model::robot::{InertiaModel, Robot};
/// Sums over a set of bodies used by the composite-body dynamics.
#[derive(Clone, Copy, Debug, Default, PartialEq)]
pub(super) struct Aggregate {
    /// total mass, first moment sum m p, second moment sum (m |p|^2 + I)
    m: f64,
    c: [f64; 2],
    q: f64,
    /// sum m bias, sum (m (S p).bias + I angular bias)
    b: [f64; 2],
    sb: f64,
    /// own-column terms of a joint's bodies: sum m t, sum (m (S p).t + I beta'),
    /// sum (m |t|^2 + I beta'^2), sum (m t.bias + I beta' angular bias)
    v1: [f64; 2],
    w: f64,
    e: f64,
    tb: f64,
}

impl Aggregate {
    #[inline(always)]
    fn add_body(&mut self, m: f64, inertia: f64, p: [f64; 2], bias: [f64; 2], angle_bias: f64) {
        let sp = perp(p);
        self.m += m;
        self.c = [self.c[0] + m * p[0], self.c[1] + m * p[1]];
        self.q += m * (p[0] * p[0] + p[1] * p[1]) + inertia;
        self.b = [self.b[0] + m * bias[0], self.b[1] + m * bias[1]];
        self.sb += m * (sp[0] * bias[0] + sp[1] * bias[1]) + inertia * angle_bias;
    }

    /// Adds the bodies of `other` as bodies beyond the next joint down.
    #[inline(always)]
    fn merge(&mut self, other: &Aggregate) {
        self.m += other.m;
        self.c = [self.c[0] + other.c[0], self.c[1] + other.c[1]];
        self.q += other.q;
        self.b = [self.b[0] + other.b[0], self.b[1] + other.b[1]];
        self.sb += other.sb;
    }
}

/// Mass-weighted sums over the bodies of one joint whose centres lie on the
/// ray rho(alpha) u(alpha) of the joint frame, u = (-sin(alpha/2), cos(alpha/2))
/// (the two diagonal bars and the top bar). With w = (cos(alpha/2), sin(alpha/2)),
/// u' = -w/2 and w' = u/2, a centre q = rho u has q' = rho' u - (rho/2) w and
/// q'' = (rho'' - rho/4) u - rho' w, so every quadratic term of the
/// composite-body sums reduces to the scalars below:
/// q.q = rho^2, q.q' = rho rho', q x q' = rho^2/2, q x q'' = rho rho',
/// |q'|^2 = rho'^2 + rho^2/4, q'.q'' = rho' rho'' + rho rho'/4.
/// One moment point (sum m rho) u then replaces three body kinematics.
#[derive(Clone, Copy, Debug, Default)]
struct RaySums {
    m: f64,
    /// sum m rho, with its first and second derivative
    first: D2,
    /// sum m rho^2, sum m rho rho', sum m rho'^2, sum m rho' rho''
    rho_rho: f64,
    rho_rho1: f64,
    rho1_rho1: f64,
    rho1_rho2: f64,
    /// sum I, sum I beta', sum I beta'^2, sum I beta'', sum I beta' beta''
    inertia: f64,
    inertia_slope: f64,
    inertia_slope2: f64,
    inertia_curvature: f64,
    inertia_slope_curvature: f64,
}

impl RaySums {
    #[inline(always)]
    fn add(&mut self, rho: D2, m: f64, inertia: f64, slope: f64, curvature: f64) {
        self.m += m;
        self.first = D2 { v: self.first.v + m * rho.v, d1: self.first.d1 + m * rho.d1, d2: self.first.d2 + m * rho.d2 };
        self.rho_rho += m * rho.v * rho.v;
        self.rho_rho1 += m * rho.v * rho.d1;
        self.rho1_rho1 += m * rho.d1 * rho.d1;
        self.rho1_rho2 += m * rho.d1 * rho.d2;
        self.inertia += inertia;
        self.inertia_slope += inertia * slope;
        self.inertia_slope2 += inertia * slope * slope;
        self.inertia_curvature += inertia * curvature;
        self.inertia_slope_curvature += inertia * slope * curvature;
    }

    /// The joint's aggregate in the frame (origin o, rotation (c, s), angular
    /// velocity omega, origin bias a_o) at joint rate r, from the moment point
    /// Q = (sum m rho) u: the sums of `Aggregate::add_body` over the three
    /// bodies and their own-column terms (the `Aggregate` fields), with
    /// p = o + R q, t = R q' and bias = a_o - omega^2 R q + 2 omega r S R q' + r^2 R q''.
    #[inline(always)]
    fn aggregate(&self, origin: [f64; 2], (c, s): (f64, f64), omega: f64, frame_bias: [f64; 2], moment: &P2, rate: f64) -> Aggregate {
        let rq = rotate(c, s, [moment.x.v, moment.y.v]);
        let rq1 = rotate(c, s, [moment.x.d1, moment.y.d1]);
        let rq2 = rotate(c, s, [moment.x.d2, moment.y.d2]);
        let (srq, srq1) = (perp(rq), perp(rq1));
        let so = perp(origin);
        let dot = |a: [f64; 2], b: [f64; 2]| a[0] * b[0] + a[1] * b[1];
        let r2 = rate * rate;
        // sum m bias = m a_o - omega^2 R Q + 2 omega r S R Q' + r^2 R Q''
        let b = [
            self.m * frame_bias[0] - omega * omega * rq[0] + 2.0 * omega * rate * srq1[0] + r2 * rq2[0],
            self.m * frame_bias[1] - omega * omega * rq[1] + 2.0 * omega * rate * srq1[1] + r2 * rq2[1],
        ];
        Aggregate {
            m: self.m,
            c: [self.m * origin[0] + rq[0], self.m * origin[1] + rq[1]],
            // sum m |o + R q|^2 + I
            q: self.m * dot(origin, origin) + 2.0 * dot(origin, rq) + self.rho_rho + self.inertia,
            b,
            // sum m (S p).bias + I beta'' r^2: (S o).sum m bias + (S R Q).a_o + (2 omega r + r^2) sum m rho rho'
            sb: dot(so, b) + dot(srq, frame_bias) + (2.0 * omega * rate + r2) * self.rho_rho1 + r2 * self.inertia_curvature,
            v1: rq1,
            // sum m (S p).t + I beta' = (S o).R Q' + sum m rho^2 / 2 + sum I beta'
            w: dot(so, rq1) + 0.5 * self.rho_rho + self.inertia_slope,
            // sum m |t|^2 + I beta'^2
            e: self.rho1_rho1 + 0.25 * self.rho_rho + self.inertia_slope2,
            // sum m t.bias + I beta' beta'' r^2 = R Q'.a_o - omega^2 sum m rho rho' + r^2 sum m (rho' rho'' + rho rho' / 4) + ...
            tb: dot(rq1, frame_bias) - omega * omega * self.rho_rho1
                + r2 * (self.rho1_rho2 + 0.25 * self.rho_rho1)
                + r2 * self.inertia_slope_curvature,
        }
    }
}

#[inline(always)]
fn half(x: D2) -> D2 {
    D2 { v: 0.5 * x.v, d1: 0.5 * x.d1, d2: 0.5 * x.d2 }
}
/// The number of joints: N when the code is compiled for N joints
/// (loops of known length, unrolled: `with_joint_count!`), else `n` (N = 0).
#[inline(always)]
pub(crate) fn joint_count<const N: usize>(n: usize) -> usize {
    if N == 0 {
        n
    } else {
        N
    }
}

#[inline(always)]
fn rotate(angle_cos: f64, angle_sin: f64, v: [f64; 2]) -> [f64; 2] {
    [angle_cos * v[0] - angle_sin * v[1], angle_sin * v[0] + angle_cos * v[1]]
}

#[inline(always)]
fn perp(v: [f64; 2]) -> [f64; 2] {
    [-v[1], v[0]]
}

/// A point given in the frame of joint `k`: its position, and its
/// acceleration at alpha_ddot = 0 ("bias"), from the frame's origin o, rotation
/// (c, s), angular velocity omega and origin bias; `rate` is alpha_dot_k when
/// the point moves with alpha_k (its derivatives q', q'' in `q`).
struct PointKinematics {
    p: [f64; 2],
    bias: [f64; 2],
    /// dp/dalpha_k = R q'
    own_column: [f64; 2],
}

#[inline(always)]
fn point_in_frame(origin: [f64; 2], (c, s): (f64, f64), omega: f64, frame_bias: [f64; 2], q: &P2, rate: f64) -> PointKinematics {
    let rq = rotate(c, s, [q.x.v, q.y.v]);
    let rq1 = rotate(c, s, [q.x.d1, q.y.d1]);
    let rq2 = rotate(c, s, [q.x.d2, q.y.d2]);
    let srq1 = perp(rq1);
    // o_ddot - w^2 R q + 2 w a_dot S R q' + a_dot^2 R q''
    let bias = [
        frame_bias[0] - omega * omega * rq[0] + 2.0 * omega * rate * srq1[0] + rate * rate * rq2[0],
        frame_bias[1] - omega * omega * rq[1] + 2.0 * omega * rate * srq1[1] + rate * rate * rq2[1],
    ];
    PointKinematics { p: [origin[0] + rq[0], origin[1] + rq[1]], bias, own_column: rq1 }
}

impl Robot {
    /// The evaluation buffers ([`Data`]) sized for this robot.
    pub fn create_data(&self) -> Data {
        Data::new(self)
    }

    /// Evaluates kinematics, cables and dynamics at (alpha, alpha_dot) into `data`.
    /// Allocates nothing. Fails on a wrong length, a non-finite input or a
    /// non-finite result.
    pub fn evaluate(&self, data: &mut Data, alpha: &[f64], alpha_dot: &[f64]) -> Result<()> {
        self.evaluate_with(data, alpha, alpha_dot, true)
    }

    /// As [`Robot::evaluate`] but without what a controller does not use: the
    /// cable lengths and the bar-angle values phi.v, psi.v are left NaN (their
    /// atan and acos skipped); M, d, Z, J and J_dot alpha_dot are the same.
    /// For the controllers' private `Data`, the rigid-cable plant steps,
    /// the static residual and the closed-form linearisation.
    pub(crate) fn evaluate_for_control(&self, data: &mut Data, alpha: &[f64], alpha_dot: &[f64]) -> Result<()> {
        self.evaluate_with(data, alpha, alpha_dot, false)
    }

    fn evaluate_with(&self, data: &mut Data, alpha: &[f64], alpha_dot: &[f64], lengths: bool) -> Result<()> {
        if data.n != self.n_joints || data.nc != self.n_cables() {
            return Err(Error::input("data", "was made for another robot"));
        }
        #[cfg(target_arch = "x86_64")]
        if std::arch::is_x86_feature_detected!("avx2") {
            // SAFETY: the CPU has AVX2 (checked just above; std caches the answer)
            return with_joint_count!(self.n_joints, N => unsafe { self.evaluate_avx2::<N>(data, alpha, alpha_dot, lengths) });
        }
        with_joint_count!(self.n_joints, N => self.evaluate_sized::<N>(data, alpha, alpha_dot, lengths))
    }

    /// The same evaluation compiled for CPUs with AVX2, chosen at run time (the
    /// portable build targets baseline x86-64, SSE2). Its three-operand, wider
    /// instructions run the same IEEE operations in the same order, so the
    /// results are the same bits: AVX2 does not enable FMA and rustc never fuses
    /// a multiply and an add on its own, so keep `fma` and fast-math intrinsics
    /// out of this path. The wall run's evaluations take 16 % fewer instructions.
    /// Everything it calls on the way is `#[inline(always)]`, so it is compiled
    /// for AVX2 too (only sincos, atan and acos stay calls).
    #[cfg(target_arch = "x86_64")]
    #[target_feature(enable = "avx2")]
    fn evaluate_avx2<const N: usize>(&self, data: &mut Data, alpha: &[f64], alpha_dot: &[f64], lengths: bool) -> Result<()> {
        self.evaluate_sized::<N>(data, alpha, alpha_dot, lengths)
    }

    #[inline(always)]
    fn evaluate_sized<const N: usize>(&self, data: &mut Data, alpha: &[f64], alpha_dot: &[f64], lengths: bool) -> Result<()> {
        let n = joint_count::<N>(self.n_joints);
        crate::error::check_vector("alpha", alpha, n)?;
        crate::error::check_vector("alpha_dot", alpha_dot, n)?;
        data.alpha[..n].copy_from_slice(&alpha[..n]);
        data.alpha_dot[..n].copy_from_slice(&alpha_dot[..n]);
        data.factored = false; // the factor of M belongs to the previous evaluation
        data.evaluated = false;
        // the sines and cosines first (calls), then the joints' algebra in one
        // loop without calls, where the joints' sqrt and division chains overlap
        // (1.2 % fewer instructions in the wall run, and faster)
        let joints = &mut data.joints[..n];
        for (g, &a) in joints.iter_mut().zip(&alpha[..n]) {
            (g.sin_half, g.cos_half) = crate::model::joint::half_angle_sincos(a);
        }
        for (g, &a) in joints.iter_mut().zip(&alpha[..n]) {
            *g = JointGeometry::from_half_angle(a, g.sin_half, g.cos_half, self.diagonal_length, self.short_length, lengths);
        }
        self.update_frames::<N>(data, alpha_dot);
        if self.pulley_contact == crate::model::PulleyContact::Taut {
            self.update_cables_taut(data, &alpha[..n], &alpha_dot[..n])?;
        } else {
            self.update_cables::<N>(data, alpha, alpha_dot, lengths);
        }
        self.update_dynamics::<N>(data, alpha_dot);
        // four independent tests (no short circuit), of known lengths where N is known
        let nc = self.n_cables();
        let finite = all_finite(&data.mass.as_slice()[..n * n])
            & all_finite(&data.bias.as_slice()[..n])
            & all_finite(&data.z.as_slice()[..n * nc])
            & all_finite(&data.z_dot_t_alpha_dot.as_slice()[..nc]);
        if !finite {
            return Err(Error::numerical("dynamics", format!("non-finite M or d at alpha = {alpha:?}")));
        }
        data.evaluated = true;
        Ok(())
    }

    /// Frame origins, rotations, angular velocities and biases up the chain,
    /// the twists V_k, and the end-effector pose, Jacobian and J_dot alpha_dot,
    /// in O(n): a point beyond joint j has the Jacobian column V_j + S p.
    #[inline(always)]
    fn update_frames<const N: usize>(&self, data: &mut Data, alpha_dot: &[f64]) {
        let n = joint_count::<N>(self.n_joints);
        // slices of the known length (n joints, n + 1 frames): no bounds checks in the loop
        let (joints, alpha, alpha_dot, twists) = (&data.joints[..n], &data.alpha[..n], &alpha_dot[..n], &mut data.twists[..n]);
        let origin = &mut data.frame_origin[..=n];
        let angle = &mut data.frame_angle[..=n];
        let trig = &mut data.frame_trig[..=n];
        let omega = &mut data.frame_omega[..=n];
        let bias = &mut data.frame_bias[..=n];
        origin[0] = [0.0, 0.0];
        angle[0] = self.base_angle;
        trig[0] = self.base_trig;
        omega[0] = 0.0;
        bias[0] = [0.0, 0.0];
        for k in 0..n {
            let top = point_in_frame(origin[k], trig[k], omega[k], bias[k], &joints[k].top, alpha_dot[k]);
            origin[k + 1] = top.p;
            bias[k + 1] = top.bias;
            let sp = perp(top.p);
            twists[k] = [top.own_column[0] - sp[0], top.own_column[1] - sp[1]];
            angle[k + 1] = angle[k] + alpha[k];
            // compose rotations: (theta_k + alpha_k) without calling sin/cos
            let (ck, sk) = trig[k];
            let (ca, sa) = (joints[k].cos_alpha, joints[k].sin_alpha);
            trig[k + 1] = (ck * ca - sk * sa, sk * ca + ck * sa);
            omega[k + 1] = omega[k] + alpha_dot[k];
        }
        // End effector: the offset point h_o along the normal of the last top bar.
        let tip = P2 { x: crate::model::joint::D2::default(), y: crate::model::joint::D2 { v: self.ee_offset, d1: 0.0, d2: 0.0 } };
        let ee = point_in_frame(origin[n], trig[n], omega[n], bias[n], &tip, 0.0);
        data.ee = Vector3::new(ee.p[0], ee.p[1], angle[n]);
        let sp = perp(ee.p);
        let jac = &mut data.jacobian.as_mut_slice()[..3 * n]; // column-major, 3 rows
        for (column, v) in jac.chunks_exact_mut(3).zip(twists.iter()) {
            column[0] = v[0] + sp[0];
            column[1] = v[1] + sp[1];
            column[2] = 1.0;
        }
        data.jacobian_dot_alpha_dot = Vector3::new(ee.bias[0], ee.bias[1], 0.0);
    }

    #[inline(always)]
    fn update_cables<const N: usize>(&self, data: &mut Data, alpha: &[f64], alpha_dot: &[f64], lengths: bool) {
        let n = joint_count::<N>(self.n_joints);
        let (joints, alpha, alpha_dot) = (&data.joints[..n], &alpha[..n], &alpha_dot[..n]);
        let z = data.z.as_mut_slice(); // column-major, n rows: Z[(i, j)] = z[i + j n]
        for (((cable, column), length_j), z_dot_j) in self
            .cables
            .iter()
            .zip(z.chunks_exact_mut(n))
            .zip(data.lengths.as_mut_slice().iter_mut())
            .zip(data.z_dot_t_alpha_dot.as_mut_slice().iter_mut())
        {
            let (mut length, mut z_dot) = (0.0, 0.0);
            let (segments, column) = (&cable.segments[..n], &mut column[..n]);
            for i in 0..n {
                let s = segment_length_parts(segments[i], &joints[i], alpha[i], self.pulley_radius, lengths);
                length += s.v;
                column[i] = -s.d1;
                // (Z_dot^T alpha_dot)_j = sum_i dZ_ij/dt alpha_dot_i, with dZ_ij/dt = -l_j'' alpha_dot_i
                z_dot -= s.d2 * alpha_dot[i] * alpha_dot[i];
            }
            *length_j = length;
            *z_dot_j = z_dot;
        }
    }

    /// Lengths, Z and Z_dot^T alpha_dot of taut cables (dual numbers over the
    /// whole path: a taut cable's length couples the joints where it leaves a
    /// pulley). Not on the allocation-free path: the papers' wrapped model is.
    #[inline(never)]
    fn update_cables_taut(&self, data: &mut Data, alpha: &[f64], alpha_dot: &[f64]) -> Result<()> {
        let n = alpha.len();
        for j in 0..self.n_cables() {
            let column = &mut data.z.as_mut_slice()[j * n..(j + 1) * n];
            let (length, z_dot) = self.taut_cable_into(j, alpha, alpha_dot, column)?;
            data.lengths[j] = length;
            data.z_dot_t_alpha_dot[j] = z_dot;
        }
        Ok(())
    }

    /// M, c, gravity and spring torques, friction and the potential energy, in
    /// O(n^2) by composite bodies.
    ///
    /// A body beyond joint i (in a joint k > i, or the end effector) moves
    /// rigidly with the top bar of joint i when alpha_i changes: its Jacobian
    /// column is V_i + S p (S the 90 deg rotation, p its centre, V_i =
    /// dO_{i+1}/dalpha_i - S O_{i+1}) and its angular column is 1. So the
    /// entries of M = sum_b m_b J_b^T J_b + I_b J_theta^T J_theta need, for the
    /// bodies beyond joint a, only their total mass, first moment sum m p and
    /// second moment sum (m |p|^2 + I); the bodies of joint a itself add their
    /// own column t_b = R q_b'. The Coriolis vector (sum_b J_b^T m_b J_dot_b
    /// alpha_dot) and gravity follow the same pattern. The three bodies of a
    /// joint lie on one ray, so their sums come from one moment point
    /// ([`RaySums`]).
    #[inline(always)]
    fn update_dynamics<const N: usize>(&self, data: &mut Data, alpha_dot: &[f64]) {
        let n = joint_count::<N>(self.n_joints);
        let g = self.gravity;
        // slices of the known length: no bounds checks in the loops
        let (joints, alpha_dot, twists, aggregates) = (&data.joints[..n], &alpha_dot[..n], &data.twists[..n], &mut data.aggregates[..n]);
        let (frame_origin, frame_trig, frame_omega, frame_bias) =
            (&data.frame_origin[..n], &data.frame_trig[..n], &data.frame_omega[..n], &data.frame_bias[..n]);
        let coriolis = &mut data.coriolis.as_mut_slice()[..n];
        let gradient = &mut data.potential_gradient.as_mut_slice()[..n];
        let friction = &mut data.friction.as_mut_slice()[..n];
        let (left_mass, right_mass) = (&self.left_diagonal_mass[..n], &self.right_diagonal_mass[..n]);
        let (k_left, k_right) = (&self.k_left[..n], &self.k_right[..n]);
        let (free_left, free_right) = (&self.free_length_left[..n], &self.free_length_right[..n]);
        let rod = self.inertia_model == InertiaModel::Rod;
        let diag_inertia = if rod { self.diagonal_length.powi(2) / 12.0 } else { 0.0 };
        let short_inertia = if rod { self.short_length.powi(2) / 12.0 } else { 0.0 };
        let mut spring_energy = 0.0;
        for k in 0..n {
            let geo = &joints[k];
            let rate = alpha_dot[k];
            let (m_left, m_right, m_top) = (left_mass[k], right_mass[k], self.short_bar_mass);
            // The three bars' centres lie on the ray rho u of the joint (module doc of
            // joint.rs): the left bar's at l_r / 2, the right bar's at l_l / 2, the top
            // bar's at h. (rho, mass, rotary inertia, angle slope, angle curvature)
            let bars = [
                (half(geo.l_right), m_left, m_left * diag_inertia, geo.phi.d1, geo.phi.d2),
                (half(geo.l_left), m_right, m_right * diag_inertia, geo.psi.d1, geo.psi.d2),
                (geo.h, m_top, m_top * short_inertia, 1.0, 0.0),
            ];
            let mut sums = RaySums::default();
            for (rho, m, inertia, slope, curvature) in bars {
                sums.add(rho, m, inertia, slope, curvature);
            }
            let moment = geo.along(&sums.first);
            aggregates[k] = sums.aggregate(frame_origin[k], frame_trig[k], frame_omega[k], frame_bias[k], &moment, rate);
            // Springs on both sides (seed 003 §2.1: their lengths are l_l and l_r).
            let stretch_l = geo.l_left.v - free_left[k];
            let stretch_r = geo.l_right.v - free_right[k];
            gradient[k] = k_left[k] * stretch_l * geo.l_left.d1 + k_right[k] * stretch_r * geo.l_right.d1;
            spring_energy += 0.5 * (k_left[k] * stretch_l * stretch_l + k_right[k] * stretch_r * stretch_r);
            // Viscous friction at the four pivots (seed 001 §2.2).
            friction[k] = self.viscous_friction_coefficient(geo) * rate;
        }
        // The end effector is beyond every joint (it turns with the last top bar).
        let mut above = Aggregate::default();
        if self.ee_mass > 0.0 || self.ee_inertia > 0.0 {
            let bias = [data.jacobian_dot_alpha_dot[0], data.jacobian_dot_alpha_dot[1]];
            above.add_body(self.ee_mass, self.ee_inertia, [data.ee[0], data.ee[1]], bias, 0.0);
        }
        // M is built in its upper triangle (column a, rows c <= a: contiguous in
        // the column-major storage), then mirrored.
        let mass = &mut data.mass.as_mut_slice()[..n * n];
        for a in (0..n).rev() {
            let va = twists[a];
            let own = aggregates[a];
            let sc = perp(above.c);
            let va_sc = va[0] * sc[0] + va[1] * sc[1];
            let column = &mut mass[a * n..a * n + a + 1];
            for (vc, m_ca) in twists[..a].iter().zip(column.iter_mut()) {
                *m_ca = above.m * (va[0] * vc[0] + va[1] * vc[1])
                    + va_sc
                    + vc[0] * sc[0]
                    + vc[1] * sc[1]
                    + above.q
                    + vc[0] * own.v1[0]
                    + vc[1] * own.v1[1]
                    + own.w;
            }
            column[a] = above.m * (va[0] * va[0] + va[1] * va[1]) + 2.0 * va_sc + above.q + own.e;
            coriolis[a] = va[0] * above.b[0] + va[1] * above.b[1] + above.sb + own.tb;
            gradient[a] -= above.m * (va[0] * g[0] + va[1] * g[1]) + sc[0] * g[0] + sc[1] * g[1] + own.v1[0] * g[0] + own.v1[1] * g[1];
            above.merge(&own);
        }
        // potential energy of the springs and of gravity: -g . sum m p over every body
        data.potential_energy = spring_energy - (g[0] * above.c[0] + g[1] * above.c[1]);
        // Reflected motor inertia: I_a (R/r_d)^2 Z Z^T and I_a (R/r_d)^2 Z Z_dot^T alpha_dot
        // (seed 003 Eqs. 24, 26; Lagrange gives Z (Z_dot^T alpha_dot) for the Coriolis part).
        let motor = self.motor_inertia * (self.gear_ratio / self.drum_radius).powi(2);
        if motor != 0.0 {
            let z = data.z.as_slice(); // column-major, n rows: Z[(i, j)] = z[i + j n]
            for (column, &z_dot) in z.chunks_exact(n).zip(data.z_dot_t_alpha_dot.as_slice().iter()) {
                // one cable's share I_a (R/r_d)^2 z_j z_j^T, upper triangle (rows c <= a of column a)
                for (a, &z_a) in column.iter().enumerate() {
                    let scaled = motor * z_a;
                    for (m_ca, &z_c) in mass[a * n..a * n + a + 1].iter_mut().zip(column) {
                        *m_ca += scaled * z_c;
                    }
                    coriolis[a] += scaled * z_dot;
                }
            }
        }
        // Mirror the upper triangle.
        for a in 0..n {
            for c in 0..a {
                mass[a + c * n] = mass[c + a * n];
            }
        }
        for (k, d) in data.bias.as_mut_slice()[..n].iter_mut().enumerate() {
            *d = coriolis[k] + gradient[k] + friction[k];
        }
    }
}

#[cfg(test)]
mod tests {
    use crate::model::robot::InertiaModel;
    use crate::presets;

    /// Kinetic and potential energy summed body by body from the drawn bar tips
    /// (`Robot::joint_points`, `Robot::end_effector`), velocities by central
    /// differences: an independent reference for M, the gravity terms and the
    /// spring energy of the composite-body evaluation.
    fn body_energies(robot: &crate::Robot, alpha: &[f64], alpha_dot: &[f64]) -> (f64, f64) {
        let eps = 1e-6;
        let at = |s: f64| -> Vec<f64> { alpha.iter().zip(alpha_dot).map(|(a, v)| a + s * v).collect() };
        let (ap, am) = (at(eps), at(-eps));
        let (pp, pm, p0) = (robot.joint_points(&ap).unwrap(), robot.joint_points(&am).unwrap(), robot.joint_points(alpha).unwrap());
        let mid = |p: [f64; 2], q: [f64; 2]| [(p[0] + q[0]) / 2.0, (p[1] + q[1]) / 2.0];
        let angle = |p: [f64; 2], q: [f64; 2]| (q[1] - p[1]).atan2(q[0] - p[0]);
        let rod = robot.inertia_model == InertiaModel::Rod;
        let (l, b) = (robot.diagonal_length, robot.short_length);
        let (mut kinetic, mut potential, mut springs) = (0.0, 0.0, 0.0);
        let g = robot.gravity;
        let mut body = |m: f64, inertia: f64, centre: [[f64; 2]; 3], theta: [f64; 2]| {
            let v = [(centre[0][0] - centre[1][0]) / (2.0 * eps), (centre[0][1] - centre[1][1]) / (2.0 * eps)];
            let w = (theta[0] - theta[1]) / (2.0 * eps);
            kinetic += 0.5 * m * (v[0] * v[0] + v[1] * v[1]) + 0.5 * inertia * w * w;
            potential -= m * (g[0] * centre[2][0] + g[1] * centre[2][1]);
        };
        for k in 0..robot.n_joints() {
            let (jp, jm, j0) = (pp[k], pm[k], p0[k]);
            let bars = [
                (robot.left_diagonal_mass[k], if rod { l * l / 12.0 } else { 0.0 }, [jp.a, jm.a, j0.a], [jp.d, jm.d, j0.d]),
                (robot.right_diagonal_mass[k], if rod { l * l / 12.0 } else { 0.0 }, [jp.b, jm.b, j0.b], [jp.c, jm.c, j0.c]),
                (robot.short_bar_mass, if rod { b * b / 12.0 } else { 0.0 }, [jp.c, jm.c, j0.c], [jp.d, jm.d, j0.d]),
            ];
            for (m, unit_inertia, from, to) in bars {
                let centre = [mid(from[0], to[0]), mid(from[1], to[1]), mid(from[2], to[2])];
                body(m, m * unit_inertia, centre, [angle(from[0], to[0]), angle(from[1], to[1])]);
            }
            // springs along the sides A-C and B-D
            let side = |p: [f64; 2], q: [f64; 2]| ((q[0] - p[0]).powi(2) + (q[1] - p[1]).powi(2)).sqrt();
            let (sl, sr) = (side(j0.a, j0.c) - robot.free_length_left[k], side(j0.b, j0.d) - robot.free_length_right[k]);
            springs += 0.5 * (robot.k_left[k] * sl * sl + robot.k_right[k] * sr * sr);
        }
        let (ep, em, e0) = (robot.end_effector(&ap).unwrap(), robot.end_effector(&am).unwrap(), robot.end_effector(alpha).unwrap());
        body(robot.ee_mass, robot.ee_inertia, [[ep[0], ep[1]], [em[0], em[1]], [e0[0], e0[1]]], [ep[2], em[2]]);
        (kinetic, potential + springs)
    }

    /// The evaluation compiled for a fixed number of joints (loops unrolled), the
    /// one `Robot::evaluate` dispatches to, and (on CPUs with AVX2) the AVX2 copy
    /// do the same arithmetic in the same order as the general portable one:
    /// equal to the last bit, for every preset (2, 3, 4 and 6 joints), two poses
    /// and both variants.
    #[test]
    fn sized_and_avx2_evaluations_equal_the_general_portable_one_exactly() {
        let fields = |data: &super::Data| {
            format!(
                "{:?} {:?} {:?} {:?} {:?} {:?} {:?} {:?} {:?} {:?}",
                data.mass,
                data.bias,
                data.z,
                data.z_dot_t_alpha_dot,
                data.lengths,
                data.jacobian,
                data.jacobian_dot_alpha_dot,
                data.ee,
                data.potential_energy,
                data.joints
            )
        };
        for name in presets::names() {
            let robot = presets::load(name).unwrap();
            let n = robot.n_joints();
            for (scale, lengths) in [(0.3, true), (0.3, false), (1.0, true), (1.0, false)] {
                let alpha: Vec<f64> = (0..n).map(|k| scale * (k as f64 + 1.0).sin()).collect();
                let alpha_dot: Vec<f64> = (0..n).map(|k| 0.7 * (2.0 * k as f64 + 0.5).cos()).collect();
                let case = format!("{name}, alpha scale {scale}, lengths {lengths}");
                let mut general = robot.create_data();
                robot.evaluate_sized::<0>(&mut general, &alpha, &alpha_dot, lengths).unwrap();
                let mut sized = robot.create_data();
                with_joint_count!(n, N => robot.evaluate_sized::<N>(&mut sized, &alpha, &alpha_dot, lengths)).unwrap();
                assert_eq!(fields(&sized), fields(&general), "{case}: sized");
                // what `Robot::evaluate` takes on this CPU (AVX2 or not)
                let mut dispatched = robot.create_data();
                robot.evaluate_with(&mut dispatched, &alpha, &alpha_dot, lengths).unwrap();
                assert_eq!(fields(&dispatched), fields(&general), "{case}: dispatched");
                #[cfg(target_arch = "x86_64")]
                if std::arch::is_x86_feature_detected!("avx2") {
                    let mut wide = robot.create_data();
                    // SAFETY: the CPU has AVX2 (checked just above)
                    unsafe { robot.evaluate_avx2::<0>(&mut wide, &alpha, &alpha_dot, lengths) }.unwrap();
                    assert_eq!(fields(&wide), fields(&general), "{case}: AVX2, general");
                }
            }
        }
    }

    #[test]
    fn energies_match_a_body_by_body_sum_over_the_drawn_bars() {
        let mut checked = 0;
        for name in presets::names() {
            let robot = presets::load(name).unwrap();
            let n = robot.n_joints();
            let mut data = robot.create_data();
            for trial in 0..5 {
                let alpha: Vec<f64> = (0..n).map(|i| 0.9 * ((1.7 * i as f64 + 2.3 * trial as f64 + 0.4).sin())).collect();
                let alpha_dot: Vec<f64> = (0..n).map(|i| 1.5 * ((0.9 * i as f64 - 1.1 * trial as f64).cos())).collect();
                robot.evaluate(&mut data, &alpha, &alpha_dot).unwrap();
                let mv = &data.mass * nalgebra::DVector::from_column_slice(&alpha_dot);
                let kinetic: f64 = 0.5 * alpha_dot.iter().zip(mv.iter()).map(|(a, b)| a * b).sum::<f64>();
                // the motors' share: 1/2 I_a (R / r_d)^2 |Z^T alpha_dot|^2 (seed 003 Eq. 24)
                let zt_v = data.z.transpose() * nalgebra::DVector::from_column_slice(&alpha_dot);
                let motor = 0.5 * robot.motor_inertia * (robot.gear_ratio / robot.drum_radius).powi(2) * zt_v.norm_squared();
                let (kin_ref, pot_ref) = body_energies(&robot, &alpha, &alpha_dot);
                let scale = kin_ref.abs() + 1e-9;
                assert!((kinetic - motor - kin_ref).abs() < 1e-7 * scale, "{name}: kinetic {} vs {kin_ref}", kinetic - motor);
                let pot_scale = pot_ref.abs() + 1e-9;
                assert!(
                    (data.potential_energy - pot_ref).abs() < 1e-10 * pot_scale.max(1.0),
                    "{name}: potential {} vs {pot_ref}",
                    data.potential_energy
                );
                checked += 1;
            }
        }
        assert!(checked >= 10);
    }
}
