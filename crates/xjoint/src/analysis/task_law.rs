//! The closed-form linearisation of task CTC and PCTC at an equilibrium (seed
//! 001 Eqs. 20-25, 33-36), a second implementation the tests compare with the
//! differenced controller and which the stability maps use for speed, on
//! preallocated buffers (`TaskLawLinearizer`), with the deflation of the
//! designed poles (`Deflation`).

use nalgebra::DMatrix;

use super::poles::*;
use crate::control::{Controller, Measurement, Reference};
use crate::error::{check_vector, Error, Result};
use crate::model::Robot;

/// The closed-form state matrix ([`linearize_task_law`]) of a task-space CTC
/// or PCTC controller at a model equilibrium (alpha0, tensions0) without
/// external force. The controller runs there first: it must return the
/// equilibrium tensions, and the cable it holds at f_min sets the active set.
pub fn linearize_task_controller(robot: &Robot, ctrl: &mut dyn Controller, alpha0: &[f64], tensions0: &[f64]) -> Result<DMatrix<f64>> {
    let (law, outputs, gains) = match ctrl.task_law() {
        Some((law, outputs, gains)) => (law, outputs, gains.clone()),
        None => return Err(Error::input("controller", "the closed-form linearisation exists for task-space CTC and PCTC only")),
    };
    check_vector("tensions0", tensions0, robot.n_cables())?;
    let ee = robot.end_effector(alpha0)?;
    let q: Vec<f64> = outputs.rows().iter().map(|&r| ee[r]).collect();
    let (zeros, still, state) = (vec![0.0; q.len()], vec![0.0; robot.n_joints()], vec![0.0; ctrl.n_state()]);
    let cable = controller_tensions_at_rest(ctrl, alpha0, tensions0, &q, &zeros, &state, &still)?;
    linearize_task_law(robot, law, outputs, &gains, alpha0, tensions0, cable)
}

/// Runs `ctrl` at rest at alpha0 (zero velocity, controller state `state`, all
/// zeros, reference q held): it must return `tensions0`; the cable it holds at
/// f_min, which sets the active set. Its tension distribution can fail where a
/// model equilibrium exists (a null vector of mixed signs): no stability result there.
#[allow(clippy::too_many_arguments)]
pub(crate) fn controller_tensions_at_rest(
    ctrl: &mut dyn Controller,
    alpha0: &[f64],
    tensions0: &[f64],
    q: &[f64],
    zeros: &[f64],
    state: &[f64],
    still: &[f64],
) -> Result<usize> {
    let r = Reference { q, q_dot: zeros, q_ddot: zeros, force: None };
    ctrl.set_state(state)?;
    let f = ctrl.output(&Measurement { alpha: alpha0, alpha_dot: still, f_ext: None }, &r)?;
    let scale = 1.0 + tensions0.iter().fold(0.0f64, |a, b| a.max(b.abs()));
    if f.iter().zip(tensions0).any(|(a, b)| (a - b).abs() > 1e-6 * scale) {
        return Err(Error::input(
            "equilibrium",
            "the controller does not return the equilibrium tensions there (not a model equilibrium without external force?)",
        ));
    }
    ctrl.diagnostics().min_cable.ok_or_else(|| Error::numerical("linearisation", "no cable at f_min"))
}

/// The state matrix of task-space CTC or PCTC with a PID (gains `gains`) at a
/// model equilibrium (alpha0, tensions0, cable `min_cable` at f_min, no
/// external force), in closed form: a second implementation, independent of
/// the controller code, which the tests check against [`linearize`], and
/// which the stability maps use for speed.
///
/// At an equilibrium, w = 0, alpha_dot = 0 and Z f0 = d(alpha0), so the
/// derivatives of P, J^+, J M^-1 multiply zero: the linearised laws are
/// P (Z df - K da - D da' - M J^+ dw) = 0 for PCTC (seed 001 Eqs. 33-36) and
/// J M^-1 (Z df - K da - D da') = dw for CTC (Eqs. 20-25), with df = 0 on the
/// cable held at f_min, K the stiffness at constant tension (seed 001 Eq. 12)
/// and D the viscous friction. The state is [alpha, alpha_dot, PID integral].
pub fn linearize_task_law(
    robot: &Robot,
    law: crate::control::TaskLaw,
    outputs: crate::model::Outputs,
    gains: &crate::control::Gains,
    alpha0: &[f64],
    tensions0: &[f64],
    min_cable: usize,
) -> Result<DMatrix<f64>> {
    let mut lin = TaskLawLinearizer::new(robot, law, outputs, gains)?;
    lin.compute(robot, &mut robot.create_data(), alpha0, tensions0, min_cable)?;
    Ok(lin.a)
}

/// The buffers of [`linearize_task_law`], so that a stability map allocates
/// nothing per point: `compute` leaves the state matrix in `a`, and
/// `max_real_part` gives its largest real pole.
pub(crate) struct TaskLawLinearizer {
    law: crate::control::TaskLaw,
    rows: Vec<usize>,
    gains: crate::control::Gains,
    /// a zero joint velocity, and the viscous friction coefficients
    zeros: Vec<f64>,
    friction: Vec<f64>,
    subspace: crate::math::DominantSubspace,
    /// stiffness K, L D L^T factor of M, H = G X - I, an n x n product
    k: DMatrix<f64>,
    mass_factor: DMatrix<f64>,
    h: DMatrix<f64>,
    /// J_q (m x n), X (m x n: P or J M^-1), J J^T (m x m), W (m x m: P M J^+ or I)
    j: DMatrix<f64>,
    x: DMatrix<f64>,
    jjt: DMatrix<f64>,
    w_map: DMatrix<f64>,
    /// J^+ and M J^+ (n x m), G = Z S^-1 E and G W (n x m)
    j_pinv: DMatrix<f64>,
    m_j_pinv: DMatrix<f64>,
    g: DMatrix<f64>,
    gw: DMatrix<f64>,
    /// S (nc x nc) and S^-1 E (nc x m)
    s: DMatrix<f64>,
    s_inv_e: DMatrix<f64>,
    column: Vec<f64>,
    /// the state matrix (2n + m square)
    a: DMatrix<f64>,
    /// the deflation of the designed poles, where the law and gains allow it
    deflation: Option<Deflation>,
}

/// Buffers of [`TaskLawLinearizer::max_real_part`]'s deflation of the designed poles.
///
/// Task-space CTC makes q'' = w exactly, so with the PID the rows C =
/// blockdiag(L J, L J, L) of the closed loop (L = I) obey C A = A_d C, A_d the
/// designed task dynamics [[0, I, 0], [-Kp, -Kd, Ki], [-I, 0, 0]]: the
/// eigenvalues of A are the designed poles (the PID cubics' roots) and those of
/// A on ker C, V^T A V with V an orthonormal basis of ker C (seed 001 Eqs.
/// 21-25: the transmission zeros). PCTC satisfies P M (alpha'' - J^+ w) = 0
/// only, so alpha'' - J^+ w lies along M^-1 U, U the complement of P's rows:
/// the combinations L q with L J M^-1 U = 0 (2m - n of them when positive)
/// follow the designed dynamics when the gains are the same for every
/// coordinate. The identity is checked at every point (to rounding), else the
/// whole matrix goes to the QR iteration.
struct Deflation {
    /// number of deflated combinations
    k: usize,
    l: DMatrix<f64>,
    lj: DMatrix<f64>,
    /// PCTC: U (n x (n - m)), J M^-1 U (m x (n - m)) and its transpose
    u: DMatrix<f64>,
    jmu_t: DMatrix<f64>,
    lt: DMatrix<f64>,
    /// L Kp L^T, L Kd L^T, L Ki L^T
    kp: DMatrix<f64>,
    kd: DMatrix<f64>,
    ki: DMatrix<f64>,
    /// ker(L J) in R^n, ker(L) in R^m, and the scratch of their bases
    ker_lj: DMatrix<f64>,
    ker_l: DMatrix<f64>,
    work_n_m: DMatrix<f64>,
    work_m: DMatrix<f64>,
    work_n_k: DMatrix<f64>,
    work_m_k: DMatrix<f64>,
    column: Vec<f64>,
    /// V^T A V
    b: DMatrix<f64>,
    /// the largest real part of the designed poles
    designed_max_real: f64,
}

impl Deflation {
    fn new(law: crate::control::TaskLaw, n: usize, m: usize, gains: &crate::control::Gains) -> Option<Self> {
        let uniform = |v: &[f64]| v.iter().all(|x| *x == v[0]);
        let k = match law {
            crate::control::TaskLaw::Ctc => m,
            crate::control::TaskLaw::Pctc if 2 * m > n && uniform(&gains.kp) && uniform(&gains.kd) && uniform(&gains.ki) => 2 * m - n,
            crate::control::TaskLaw::Pctc => return None,
        };
        let mut designed_max_real = f64::NEG_INFINITY;
        for r in 0..m {
            designed_max_real = pid_roots(gains.kp[r], gains.kd[r], gains.ki[r])?.iter().map(|z| z.0).fold(designed_max_real, f64::max);
        }
        let size = 2 * n + m;
        let r = size - 3 * k;
        let u_cols = n.saturating_sub(m);
        Some(Deflation {
            k,
            l: DMatrix::zeros(k, m),
            lj: DMatrix::zeros(k, n),
            u: DMatrix::zeros(n, u_cols),
            jmu_t: DMatrix::zeros(u_cols, m),
            lt: DMatrix::zeros(m, k),
            kp: DMatrix::zeros(k, k),
            kd: DMatrix::zeros(k, k),
            ki: DMatrix::zeros(k, k),
            ker_lj: DMatrix::zeros(n, n - k),
            ker_l: DMatrix::zeros(m, m - k),
            work_n_m: DMatrix::zeros(n, m),
            work_m: DMatrix::zeros(m, u_cols),
            work_n_k: DMatrix::zeros(n, k),
            work_m_k: DMatrix::zeros(m, k),
            column: vec![0.0; n],
            b: DMatrix::zeros(r, r),
            designed_max_real,
        })
    }

    /// The largest real part of the poles of `a` by deflating the designed
    /// ones; None where the identity C A = A_d C does not hold (to rounding).
    #[allow(clippy::too_many_arguments)]
    fn max_real(
        &mut self,
        law: crate::control::TaskLaw,
        gains: &crate::control::Gains,
        a: &DMatrix<f64>,
        j: &DMatrix<f64>,
        p: &DMatrix<f64>,
        mass_factor: &DMatrix<f64>,
        re: &mut [f64],
        im: &mut [f64],
    ) -> Result<Option<f64>> {
        let (m, n) = j.shape();
        let (k, size) = (self.k, 2 * n + m);
        match law {
            crate::control::TaskLaw::Ctc => self.l.fill_with_identity(),
            crate::control::TaskLaw::Pctc => {
                // U: the complement of P's rows; L: the combinations with L J M^-1 U = 0
                if !crate::math::complement_basis(p, &mut self.u, &mut self.work_n_m) {
                    return Ok(None);
                }
                for c in 0..n - m {
                    self.column.copy_from_slice(self.u.column(c).as_slice());
                    crate::math::ldlt_solve(mass_factor, &mut self.column);
                    for r in 0..m {
                        self.jmu_t[(c, r)] = (0..n).map(|i| j[(r, i)] * self.column[i]).sum();
                    }
                }
                if !crate::math::complement_basis(&self.jmu_t, &mut self.lt, &mut self.work_m) {
                    return Ok(None);
                }
                self.l.tr_copy_from(&self.lt);
            }
        }
        self.lj.gemm(1.0, &self.l, j, 0.0);
        for r in 0..k {
            for c in 0..k {
                let project = |g: &[f64]| (0..m).map(|q| self.l[(r, q)] * g[q] * self.l[(c, q)]).sum::<f64>();
                self.kp[(r, c)] = project(&gains.kp);
                self.kd[(r, c)] = project(&gains.kd);
                self.ki[(r, c)] = project(&gains.ki);
            }
        }
        // C A - A_d C, C = blockdiag(L J, L J, L), A_d = [[0, I, 0], [-Kp, -Kd, Ki], [-I, 0, 0]]. With
        // A's first and last block rows [0, I, 0] and [-J, 0, 0] (as `compute` writes them), the
        // first and last block rows of the identity hold exactly: only L J [Aa, Ar, Ai] is checked.
        let tolerance = 1e-11 * (1.0 + a.amax()) * (1.0 + self.lj.amax());
        for col in 0..size {
            for r in 0..k {
                let ca: f64 = (0..n).map(|i| self.lj[(r, i)] * a[(n + i, col)]).sum();
                let ad: f64 = (0..k)
                    .map(|s| match col {
                        c if c < n => -self.kp[(r, s)] * self.lj[(s, c)],
                        c if c < 2 * n => -self.kd[(r, s)] * self.lj[(s, c - n)],
                        c => self.ki[(r, s)] * self.l[(s, c - 2 * n)],
                    })
                    .sum();
                if !((ca - ad).abs() <= tolerance) {
                    return Ok(None);
                }
            }
        }
        // A on ker C: V = blockdiag(N, N, N2), N = ker(L J), N2 = ker(L), and V^T A V =
        // [[0, I, 0], [N^T Aa N, N^T Ar N, N^T Ai N2], [-N2^T J N, 0, 0]]
        if !crate::math::complement_basis(&self.lj, &mut self.ker_lj, &mut self.work_n_k)
            || !crate::math::complement_basis(&self.l, &mut self.ker_l, &mut self.work_m_k)
        {
            return Ok(None);
        }
        let r = size - 3 * k;
        if r == 0 {
            return Ok(Some(self.designed_max_real));
        }
        let (p, p2) = (n - k, m - k);
        let (nn, n2) = (&self.ker_lj, &self.ker_l);
        // B[row, col] = sum over a, b of left[a, row] A[a0 + a, b0 + b] right[b, col]
        let project = |left: &DMatrix<f64>, row: usize, a0: usize, b0: usize, right: &DMatrix<f64>, col: usize| -> f64 {
            let mut sum = 0.0;
            for a_i in 0..left.nrows() {
                let inner: f64 = (0..right.nrows()).map(|b_i| a[(a0 + a_i, b0 + b_i)] * right[(b_i, col)]).sum();
                sum += left[(a_i, row)] * inner;
            }
            sum
        };
        self.b.fill(0.0);
        for i in 0..p {
            self.b[(i, p + i)] = 1.0;
            for c in 0..p {
                self.b[(p + i, c)] = project(nn, i, n, 0, nn, c);
                self.b[(p + i, p + c)] = project(nn, i, n, n, nn, c);
            }
            for c in 0..p2 {
                self.b[(p + i, 2 * p + c)] = project(nn, i, n, 2 * n, n2, c);
            }
        }
        for i in 0..p2 {
            for c in 0..p {
                self.b[(2 * p + i, c)] = project(n2, i, 2 * n, 0, nn, c);
            }
        }
        crate::math::eigenvalues_in_place(&mut self.b, re, im)?;
        Ok(Some(re[..r].iter().copied().fold(self.designed_max_real, f64::max)))
    }
}

impl TaskLawLinearizer {
    pub(crate) fn new(
        robot: &Robot,
        law: crate::control::TaskLaw,
        outputs: crate::model::Outputs,
        gains: &crate::control::Gains,
    ) -> Result<Self> {
        let (n, nc, m) = (robot.n_joints(), robot.n_cables(), outputs.len());
        if m + 1 != nc {
            return Err(Error::input("outputs", format!("need n_cables - 1 = {} outputs, got {m}", nc - 1)));
        }
        gains.check(m)?;
        let size = 2 * n + m;
        Ok(TaskLawLinearizer {
            law,
            rows: outputs.rows().to_vec(),
            gains: gains.clone(),
            zeros: vec![0.0; n],
            friction: vec![0.0; n],
            subspace: crate::math::DominantSubspace::new(n, nc),
            k: DMatrix::zeros(n, n),
            mass_factor: DMatrix::zeros(n, n),
            h: DMatrix::zeros(n, n),
            j: DMatrix::zeros(m, n),
            x: DMatrix::zeros(m, n),
            jjt: DMatrix::zeros(m, m),
            w_map: DMatrix::zeros(m, m),
            j_pinv: DMatrix::zeros(n, m),
            m_j_pinv: DMatrix::zeros(n, m),
            g: DMatrix::zeros(n, m),
            gw: DMatrix::zeros(n, m),
            s: DMatrix::zeros(nc, nc),
            s_inv_e: DMatrix::zeros(nc, m),
            column: vec![0.0; n.max(nc)],
            a: DMatrix::zeros(size, size),
            deflation: Deflation::new(law, n, m, gains),
        })
    }

    /// The largest real part of the poles of the last `compute`: the designed
    /// poles deflated where [`Deflation`] applies (`self.a` kept), else the QR
    /// iteration on `self.a` (overwritten) with them as first shifts (`hints`).
    pub(crate) fn max_real_part(&mut self, re: &mut [f64], im: &mut [f64], hints: &[(f64, f64)]) -> Result<f64> {
        if let Some(d) = self.deflation.as_mut() {
            if let Some(v) = d.max_real(self.law, &self.gains, &self.a, &self.j, &self.x, &self.mass_factor, re, im)? {
                return Ok(v);
            }
        }
        max_real_in_place(&mut self.a, 0, re, im, hints)
    }

    /// The state matrix at (alpha0, tensions0, cable `min_cable` at f_min) into
    /// `self.a`, from the model evaluation in `data`: kept when it is already at
    /// alpha0 (M, Z and J do not depend on the velocity), made otherwise.
    pub(crate) fn compute(
        &mut self,
        robot: &Robot,
        data: &mut crate::Data,
        alpha0: &[f64],
        tensions0: &[f64],
        min_cable: usize,
    ) -> Result<()> {
        let (n, nc, m) = (robot.n_joints(), robot.n_cables(), self.rows.len());
        check_vector("tensions0", tensions0, nc)?;
        if min_cable >= nc {
            return Err(Error::input("min_cable", format!("must be a cable index < {nc}, got {min_cable}")));
        }
        robot.stiffness_into(&mut self.k, alpha0, tensions0, &[0.0; 3], None)?;
        if !data.holds_configuration(alpha0) {
            robot.evaluate_for_control(data, alpha0, &self.zeros)?;
        }
        let data = &*data;
        for (r, &row) in self.rows.iter().enumerate() {
            for c in 0..n {
                self.j[(r, c)] = data.jacobian[(row, c)];
            }
        }
        self.mass_factor.copy_from(&data.mass);
        if !crate::math::ldlt_in_place(&mut self.mass_factor) {
            return Err(Error::numerical("mass matrix", "not positive definite"));
        }
        let singular = || Error::numerical("linearisation", "singular tension equations (a kinematic singularity?)");
        // rows of the tension equations: S df = [E rhs; 0], S = [[X Z], [e_min^T]]
        match self.law {
            crate::control::TaskLaw::Pctc => {
                self.subspace.compute(&data.z, &mut self.x)?; // P
                                                              // J^+ = J^T (J J^T)^-1, row by row of its transpose
                for r in 0..m {
                    for q in 0..m {
                        self.jjt[(r, q)] = (0..n).map(|c| self.j[(r, c)] * self.j[(q, c)]).sum();
                    }
                }
                if !crate::math::ldlt_in_place(&mut self.jjt) {
                    return Err(singular());
                }
                for c in 0..n {
                    let b = &mut self.column[..m];
                    b.copy_from_slice(self.j.column(c).as_slice());
                    crate::math::ldlt_solve(&self.jjt, b);
                    for r in 0..m {
                        self.j_pinv[(c, r)] = b[r];
                    }
                }
                self.m_j_pinv.gemm(1.0, &data.mass, &self.j_pinv, 0.0);
                self.w_map.gemm(1.0, &self.x, &self.m_j_pinv, 0.0); // P M J^+
            }
            crate::control::TaskLaw::Ctc => {
                // X = J M^-1, row by row
                for r in 0..m {
                    let b = &mut self.column[..n];
                    for c in 0..n {
                        b[c] = self.j[(r, c)];
                    }
                    crate::math::ldlt_solve(&self.mass_factor, b);
                    for c in 0..n {
                        self.x[(r, c)] = b[c];
                    }
                }
                self.w_map.fill_with_identity();
            }
        }
        self.s.fill(0.0);
        self.s.view_mut((0, 0), (m, nc)).gemm(1.0, &self.x, &data.z, 0.0);
        self.s[(m, min_cable)] = 1.0;
        self.s_inv_e.fill_with_identity(); // E: the first m columns of the identity
        if !crate::math::solve_in_place(&mut self.s, &mut self.s_inv_e) {
            return Err(singular());
        }
        self.g.gemm(1.0, &data.z, &self.s_inv_e, 0.0); // Z S^-1 E
                                                       // dalpha'' = M^-1 [(G X - I)(K da + D da') + G W dw], dw = -Kp J da - Kd J da' + Ki z
        self.h.gemm(1.0, &self.g, &self.x, 0.0);
        for i in 0..n {
            self.h[(i, i)] -= 1.0;
        }
        self.gw.gemm(1.0, &self.g, &self.w_map, 0.0);
        let size = 2 * n + m;
        self.a.fill(0.0);
        let (h, gw, j, k, gains) = (&self.h, &self.gw, &self.j, &self.k, &self.gains);
        // the viscous friction coefficients (the evaluated friction torque at unit rate)
        let friction = &mut self.friction;
        for (c, joint) in data.joints.iter().enumerate() {
            friction[c] = robot.viscous_friction_coefficient(joint);
        }
        let a = self.a.as_mut_slice(); // column-major: the columns of each block are contiguous
        for c in 0..size {
            let col = &mut a[c * size..(c + 1) * size];
            let (top, rest) = col.split_at_mut(n);
            let (acc, bottom) = rest.split_at_mut(n);
            if c < n {
                for i in 0..n {
                    acc[i] = (0..n).map(|l| h[(i, l)] * k[(l, c)]).sum::<f64>()
                        - (0..m).map(|r| gw[(i, r)] * gains.kp[r] * j[(r, c)]).sum::<f64>();
                }
                for r in 0..m {
                    bottom[r] = -j[(r, c)];
                }
            } else if c < 2 * n {
                let cc = c - n;
                top[cc] = 1.0;
                for i in 0..n {
                    acc[i] = h[(i, cc)] * friction[cc] - (0..m).map(|r| gw[(i, r)] * gains.kd[r] * j[(r, cc)]).sum::<f64>();
                }
            } else {
                let r = c - 2 * n;
                for i in 0..n {
                    acc[i] = gw[(i, r)] * gains.ki[r];
                }
            }
            crate::math::ldlt_solve(&self.mass_factor, acc);
        }
        if self.a.iter().any(|v| !v.is_finite()) {
            return Err(Error::numerical("linearisation", "non-finite matrix"));
        }
        Ok(())
    }
}

#[cfg(test)]
mod tests {
    /// The designed poles: a triple -omega for from_omega, otherwise roots of the PID cubic.
    #[test]
    fn designed_shifts_are_the_roots_of_the_pid_cubic() {
        let gains = crate::control::Gains::from_omega(12.0, 2);
        assert_eq!(super::designed_shifts(&gains), vec![(-24.0, 144.0), (-24.0, 144.0), (-24.0, 144.0), (-24.0, 144.0)]);
        for (kp, kd, ki) in [(50.0, 9.0, 40.0), (5.0, 1.0, 30.0), (300.0, 40.0, 10.0)] {
            let gains = crate::control::Gains { kp: vec![kp], kd: vec![kd], ki: vec![ki] };
            let mut roots = Vec::new();
            for (sum, product) in super::designed_shifts(&gains) {
                // the pair's roots, complex or real
                let disc = sum * sum / 4.0 - product;
                let (re, im) = (sum / 2.0, disc.abs().sqrt());
                if disc >= 0.0 {
                    roots.extend([(re + im, 0.0), (re - im, 0.0)]);
                } else {
                    roots.extend([(re, im), (re, -im)]);
                }
            }
            // three roots of the cubic (a real pair's second entry repeats the first)
            let cubic = |(r, i): (f64, f64)| {
                let s = nalgebra::Complex::new(r, i);
                (s * s * s + s * s * kd + s * kp + ki).norm()
            };
            assert!(roots.iter().all(|z| cubic(*z) < 1e-8 * (1.0 + ki + kp * 10.0)), "{roots:?}");
        }
    }

    /// The deflated designed poles and the QR iteration on the whole closed loop
    /// give the same largest real part (CTC and PCTC on the degenerate and
    /// prototype robots); the deflation applies to CTC always and to PCTC where
    /// 2 m > n with uniform gains.
    #[test]
    fn deflated_max_real_part_equals_the_whole_spectrum() {
        use crate::control::TaskLaw;
        for (name, outputs) in [("2j2c", "x"), ("3j3c-degenerate", "xy"), ("3j3c-prototype", "xy"), ("6j4c-degenerate", "xyg")] {
            let robot = crate::model::presets::load(name).unwrap();
            let out = crate::Outputs::parse(outputs).unwrap();
            let (n, m) = (robot.n_joints(), out.len());
            let groups = robot.metamodules().groups.len();
            for law in [TaskLaw::Ctc, TaskLaw::Pctc] {
                let omega = 12.0;
                let gains = crate::Gains::from_omega(omega, m);
                let mut lin = super::TaskLawLinearizer::new(&robot, law, out, &gains).unwrap();
                let expect_deflation = law == TaskLaw::Ctc || 2 * m > n;
                assert_eq!(lin.deflation.is_some(), expect_deflation, "{name} {law:?}");
                let mut checked = 0;
                for seed in 0..12 {
                    let targets: Vec<crate::model::statics::Target> = (0..groups)
                        .map(|g| crate::model::statics::Target::Reduced(g, 1.2 * ((seed * 7 + g * 3) as f64 * 0.61).sin()))
                        .collect();
                    let Ok(eq) =
                        robot.equilibrium(&targets, &crate::model::statics::EquilibriumOptions { f_min: 10.0, ..Default::default() })
                    else {
                        continue;
                    };
                    if lin.compute(&robot, &mut robot.create_data(), &eq.alpha, &eq.tensions, eq.min_cable).is_err() {
                        continue;
                    }
                    let whole = super::max_real_part(&lin.a);
                    let size = 2 * n + m;
                    let (mut re, mut im) = (vec![0.0; size], vec![0.0; size]);
                    if let Some(d) = lin.deflation.as_mut() {
                        let fast = d.max_real(law, &lin.gains, &lin.a, &lin.j, &lin.x, &lin.mass_factor, &mut re, &mut im).unwrap();
                        let fast = fast.unwrap_or_else(|| panic!("{name} {law:?}: the identity C A = A_d C failed"));
                        // the designed triple pole is known to eps^(1/3) only by the whole QR
                        let tol = if (whole + omega).abs() < 0.5 { 2e-3 } else { 1e-8 * (1.0 + whole.abs()) };
                        assert!((fast - whole).abs() < tol, "{name} {law:?} seed {seed}: {fast} vs {whole}");
                    }
                    assert!((lin.max_real_part(&mut re, &mut im, &[]).unwrap() - whole).abs() < 2e-3);
                    checked += 1;
                }
                assert!(checked >= 6, "{name} {law:?}: only {checked} equilibria");
            }
        }
    }
}
