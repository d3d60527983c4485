//! Statics: the total potential and its exact Hessian (the stiffness K of
//! seed 001 Eq. 12), the rest pose, metamodules and reduced angles (seed 001
//! Eqs. 3-5), and the equilibrium with minimum tension (seed 001 Eqs. 2, 39,
//! seed 000 Eqs. 29, 52).
//!
//! With constant tensions f and a constant end-effector force f_q, the static
//! residual is a gradient:
//!
//! ```text
//! d(alpha, 0) - Z f - J^T f_q = grad Phi,   Phi = U + sum_j f_j l_j - f_q . q(alpha)
//! ```
//!
//! (Z = -dl/dalpha, J = dq/dalpha), so the stiffness K = d(d - Z f - J^T f_q)/d alpha
//! is the Hessian of Phi, computed exactly: the springs and cables (one joint angle
//! each) give its diagonal in closed form, gravity and the end-effector force its
//! coupling through hyper-dual numbers.

use nalgebra::{DMatrix, DVector};
use num_dual::{DualNum, HyperDual64};

use crate::cables::{segment_length, segment_length_generic, Segment, SegmentInputs};
use crate::error::{check_vector, Error, Result};
use crate::joint::shape;
use crate::robot::Robot;

/// Total potential Phi(alpha) = U + sum f_j l_j - f_q . q, generic over the scalar;
/// without `separable` only its terms that couple the joints (gravity and the
/// end-effector force), the springs and cables (each a function of one joint
/// angle) left out.
fn potential<D: DualNum<Primitive = f64> + Copy>(robot: &Robot, alpha: &[D], f: &[f64], f_q: &[f64], separable: bool) -> D {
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
            let (phi, psi) = sh.bar_angles();
            let inputs = SegmentInputs { l_left: sh.l_left, l_right: sh.l_right, phi, psi };
            for (j, cable) in robot.cables.iter().enumerate() {
                if cable.segments[k] != Segment::None && f[j] != 0.0 {
                    lengths_term += segment_length_generic(cable.segments[k], &inputs, a, r) * f[j];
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
    phi_total + lengths_term
}

/// Adds to `k` the Hessian of `phi` at alpha, one hyper-dual evaluation per pair of joints.
fn add_hessian(k: &mut DMatrix<f64>, alpha: &[f64], phi: impl Fn(&[HyperDual64]) -> HyperDual64) {
    let n = alpha.len();
    let mut x = vec![HyperDual64::from_re(0.0); n];
    for i in 0..n {
        for j in 0..=i {
            for (m, xm) in x.iter_mut().enumerate() {
                let e1 = if m == i { 1.0 } else { 0.0 };
                let e2 = if m == j { 1.0 } else { 0.0 };
                *xm = HyperDual64::new(alpha[m], e1, e2, 0.0);
            }
            let v = phi(&x).eps1eps2;
            k[(i, j)] += v;
            if i != j {
                k[(j, i)] += v;
            }
        }
    }
}

/// The end-effector force as a 3-vector [f_x, f_y, m_z] (zero if none), checked.
pub(crate) fn wrench(f_ext: Option<&[f64]>) -> Result<[f64; 3]> {
    match f_ext {
        None => Ok([0.0; 3]),
        Some(f) if f.len() == 2 || f.len() == 3 => {
            check_vector("f_ext", f, f.len())?;
            Ok([f[0], f[1], if f.len() == 3 { f[2] } else { 0.0 }])
        }
        Some(f) => Err(Error::input("f_ext", format!("expected [f_x, f_y] or [f_x, f_y, m_z], got {} values", f.len()))),
    }
}

/// A joint group sharing the same set of side-routed cables (seed 001 §2.1).
#[derive(Clone, Debug, PartialEq)]
pub struct Metamodules {
    /// Joint indices of each metamodule, from the base.
    pub groups: Vec<Vec<usize>>,
    /// T (n_joints x n_groups) with alpha = T alpha_R for degenerate robots (seed 001 Eq. 3).
    pub t: DMatrix<f64>,
}

/// One target of an equilibrium: an end-effector coordinate or a joint angle.
#[derive(Clone, Copy, Debug, PartialEq)]
pub enum Target {
    X(f64),
    Y(f64),
    Gamma(f64),
    /// Angle of joint i (0-based).
    Joint(usize, f64),
    /// Reduced angle of metamodule g (0-based): the angle of its first joint
    /// (seed 001 Eq. 39 fixes alpha_I = alpha_1 and alpha_II = alpha_3).
    Reduced(usize, f64),
}

/// Options of the equilibrium solver.
#[derive(Clone, Debug, PartialEq)]
pub struct EquilibriumOptions {
    /// Lowest tension [N]; at the solution one cable is at f_min.
    pub f_min: f64,
    /// External force at the end effector [f_x, f_y] or [f_x, f_y, m_z].
    pub f_ext: Option<Vec<f64>>,
    /// Start (warm start): joint angles, and optionally tensions and the cable held at f_min.
    pub start_alpha: Option<Vec<f64>>,
    pub start_tensions: Option<Vec<f64>>,
    pub start_min_cable: Option<usize>,
    /// Newton iterations per choice of the cable at f_min.
    pub max_iterations: usize,
    /// Tolerance on the torque residual [N m].
    pub tolerance: f64,
}

impl Default for EquilibriumOptions {
    fn default() -> Self {
        EquilibriumOptions {
            f_min: 10.0,
            f_ext: None,
            start_alpha: None,
            start_tensions: None,
            start_min_cable: None,
            max_iterations: 100,
            tolerance: 1e-10,
        }
    }
}

/// A static equilibrium.
#[derive(Clone, Debug, PartialEq)]
pub struct Equilibrium {
    pub alpha: Vec<f64>,
    pub tensions: Vec<f64>,
    /// The cable held at f_min.
    pub min_cable: usize,
    /// Largest absolute torque residual of d(alpha, 0) - Z f - J^T f_q [N m].
    pub residual: f64,
    /// Newton iterations (all choices of the cable at f_min tried included).
    pub iterations: usize,
}

/// The rest pose: all tensions zero.
#[derive(Clone, Debug, PartialEq)]
pub struct RestPose {
    pub alpha: Vec<f64>,
    /// Largest absolute torque residual [N m].
    pub residual: f64,
    pub iterations: usize,
    /// Smallest eigenvalue of the stiffness (> 0: a stable rest pose).
    pub min_stiffness: f64,
}

impl Robot {
    /// Exact stiffness K = d/dalpha (d(alpha, 0) - Z f - J^T f_q) at constant
    /// tensions and external force (seed 001 Eq. 12; seed 000 Eq. 13).
    pub fn stiffness(&self, alpha: &[f64], tensions: &[f64], f_ext: Option<&[f64]>) -> Result<DMatrix<f64>> {
        let n = self.n_joints;
        let mut k = DMatrix::zeros(n, n);
        self.stiffness_into(&mut k, alpha, tensions, &wrench(f_ext)?)?;
        Ok(k)
    }

    /// [`Robot::stiffness`] into an n x n buffer (allocates only with gravity
    /// or an end-effector force, for their hyper-dual Hessian).
    pub(crate) fn stiffness_into(&self, k: &mut DMatrix<f64>, alpha: &[f64], tensions: &[f64], wr: &[f64; 3]) -> Result<()> {
        self.check_alpha(alpha)?;
        check_vector("tensions", tensions, self.n_cables())?;
        let wr = *wr;
        k.fill(0.0);
        // The springs and cables depend on one joint angle each: a diagonal Hessian from the
        // closed-form second derivatives, V = k (l - l0)^2 / 2 -> k (l'^2 + (l - l0) l''), f_j l_j -> f_j l_j''.
        for (i, &a) in alpha.iter().enumerate() {
            let g = self.joint_geometry(a);
            let spring = |stiff: f64, l: crate::joint::D2, free: f64| stiff * (l.d1 * l.d1 + (l.v - free) * l.d2);
            k[(i, i)] = spring(self.k_left[i], g.l_left, self.free_length_left[i]) + spring(self.k_right[i], g.l_right, self.free_length_right[i]);
            for (cable, f) in self.cables.iter().zip(tensions) {
                k[(i, i)] += f * segment_length(cable.segments[i], &g, a, self.pulley_radius).d2;
            }
        }
        // Gravity and the end-effector force couple the joints: exact Hessian by hyper-dual numbers.
        if self.gravity != [0.0, 0.0] || wr != [0.0; 3] {
            add_hessian(k, alpha, |x| potential(self, x, tensions, &wr, false));
        }
        if k.iter().any(|v| !v.is_finite()) {
            return Err(Error::numerical("stiffness", format!("non-finite Hessian at alpha = {alpha:?}")));
        }
        Ok(())
    }


    /// Static residual d(alpha, 0) - Z f - J^T f_q (the gradient of Phi).
    pub fn static_residual(&self, alpha: &[f64], tensions: &[f64], f_ext: Option<&[f64]>) -> Result<Vec<f64>> {
        let mut ws = self.workspace();
        self.static_residual_in(&mut ws, alpha, tensions, &wrench(f_ext)?)
    }

    fn static_residual_in(
        &self,
        ws: &mut crate::Workspace,
        alpha: &[f64],
        tensions: &[f64],
        wr: &[f64; 3],
    ) -> Result<Vec<f64>> {
        check_vector("tensions", tensions, self.n_cables())?;
        let zero = vec![0.0; self.n_joints];
        // the lean evaluation: the torques, Z and J need neither the cable lengths nor the bar angles
        self.update_for_control(ws, alpha, &zero)?;
        Ok((0..self.n_joints)
            .map(|i| {
                let mut v = ws.potential_gradient[i];
                for (j, f) in tensions.iter().enumerate() {
                    v -= ws.z[(i, j)] * f;
                }
                for (row, f) in wr.iter().enumerate() {
                    v -= ws.jacobian[(row, i)] * f;
                }
                v
            })
            .collect())
    }

    /// Metamodules: joints grouped by the set of cables routed along their sides.
    pub fn metamodules(&self) -> Metamodules {
        let n = self.n_joints;
        let key = |i: usize| -> Vec<(usize, &'static str)> {
            self.cables
                .iter()
                .enumerate()
                .filter(|(_, c)| matches!(c.segments[i].word(), "left" | "right"))
                .map(|(j, c)| (j, c.segments[i].word()))
                .collect()
        };
        let mut groups: Vec<Vec<usize>> = Vec::new();
        let mut last_key = None;
        for i in 0..n {
            let k = key(i);
            if last_key.as_ref() == Some(&k) {
                groups.last_mut().expect("a group exists").push(i);
            } else {
                groups.push(vec![i]);
                last_key = Some(k);
            }
        }
        let mut t = DMatrix::zeros(n, groups.len());
        for (g, joints) in groups.iter().enumerate() {
            for &i in joints {
                t[(i, g)] = 1.0;
            }
        }
        Metamodules { groups, t }
    }

    /// The rest pose (no tension: springs and gravity only), a local minimum of
    /// the potential energy reached from `start` (default: straight) by a
    /// Newton method with a Levenberg-Marquardt shift and an energy line search.
    pub fn rest_pose(&self, start: Option<&[f64]>) -> Result<RestPose> {
        let n = self.n_joints;
        let mut alpha = match start {
            Some(s) => {
                self.check_alpha(s)?;
                s.to_vec()
            }
            None => vec![0.0; n],
        };
        let zero_f = vec![0.0; self.n_cables()];
        let mut ws = self.workspace();
        let energy = |a: &[f64]| -> Result<f64> { self.potential_energy(a) };
        let mut u = energy(&alpha)?;
        for iteration in 0..300 {
            let grad = DVector::from_vec(self.static_residual_in(&mut ws, &alpha, &zero_f, &[0.0; 3])?);
            let k = self.stiffness(&alpha, &zero_f, None)?;
            let gmax = grad.amax();
            if gmax < 1e-11 {
                let eig = k.clone().symmetric_eigen();
                let (imin, min_stiffness) = eig
                    .eigenvalues
                    .iter()
                    .enumerate()
                    .fold((0, f64::INFINITY), |m, (i, v)| if *v < m.1 { (i, *v) } else { m });
                if min_stiffness > 0.0 {
                    return Ok(RestPose { alpha, residual: gmax, iterations: iteration, min_stiffness });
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
                        return Ok(RestPose { alpha, residual: gmax, iterations: iteration, min_stiffness });
                    }
                }
                return Err(Error::numerical(
                    "rest pose",
                    format!("line search failed at alpha = {alpha:?} (gradient {gmax:.3e} N m)"),
                ));
            }
        }
        Err(Error::numerical("rest pose", "no convergence in 300 iterations"))
    }

    /// Static equilibrium with minimum tension for the given targets
    /// (seed 001 Eqs. 2, 39; seed 000 Eqs. 29, 52): unknowns alpha and f,
    /// equations d(alpha, 0) = Z f + J^T f_q, the targets, and one cable at
    /// f_min. Each choice of that cable is a square nonlinear system solved by
    /// Newton's method; the feasible one (every f >= f_min) of least norm is kept.
    pub fn equilibrium(&self, targets: &[Target], options: &EquilibriumOptions) -> Result<Equilibrium> {
        self.equilibrium_in(&mut self.workspace(), targets, options)
    }

    /// [`Robot::equilibrium`] on a caller's workspace (for the stability maps' many solves).
    pub(crate) fn equilibrium_in(&self, ws: &mut crate::Workspace, targets: &[Target], options: &EquilibriumOptions) -> Result<Equilibrium> {
        let (n, nc) = (self.n_joints, self.n_cables());
        if targets.len() + 1 != nc {
            return Err(Error::input(
                "target",
                format!(
                    "{} target value(s) given; this robot needs n_cables - 1 = {} (one more equation holds a cable at f_min)",
                    targets.len(),
                    nc - 1
                ),
            ));
        }
        if !options.f_min.is_finite() || options.f_min < 0.0 {
            return Err(Error::input("f_min", format!("must be finite and >= 0, got {}", options.f_min)));
        }
        let metamodules = if targets.iter().any(|t| matches!(t, Target::Reduced(..))) { Some(self.metamodules()) } else { None };
        let mut rows = Vec::with_capacity(targets.len());
        for t in targets {
            let row = match *t {
                Target::X(v) => (TargetRow::Ee(0), v),
                Target::Y(v) => (TargetRow::Ee(1), v),
                Target::Gamma(v) => (TargetRow::Ee(2), v),
                Target::Joint(i, v) => {
                    if i >= n {
                        return Err(Error::input("target", format!("joint index {i} out of range (robot has {n} joints)")));
                    }
                    (TargetRow::Joint(i), v)
                }
                Target::Reduced(g, v) => {
                    let groups = &metamodules.as_ref().expect("computed for reduced targets").groups;
                    let joint = groups.get(g).map(|j| j[0]).ok_or_else(|| {
                        Error::input("target", format!("reduced angle {g} out of range (robot has {} metamodules)", groups.len()))
                    })?;
                    (TargetRow::Joint(joint), v)
                }
            };
            if !row.1.is_finite() {
                return Err(Error::input("target", format!("{t:?}: value must be finite")));
            }
            rows.push(row);
        }
        let wr = wrench(options.f_ext.as_deref())?;
        let alpha0 = match &options.start_alpha {
            Some(a) => {
                self.check_alpha(a)?;
                a.clone()
            }
            // the least-norm inverse kinematics of the targets from the straight pose
            None => self.targets_start(&rows),
        };
        let f0 = match &options.start_tensions {
            Some(f) => {
                check_vector("start tensions", f, nc)?;
                f.clone()
            }
            None => vec![options.f_min.max(1.0); nc],
        };
        // Try the warm-start cable first; the feasible choice is generically unique.
        let mut order: Vec<usize> = (0..nc).collect();
        if let Some(c) = options.start_min_cable.filter(|c| *c < nc) {
            order.retain(|x| *x != c);
            order.insert(0, c);
        }
        let mut best: Option<Equilibrium> = None;
        let mut iterations = 0;
        let mut attempts = Vec::new();
        for &cable in &order {
            match self.newton_equilibrium(ws, &rows, cable, &alpha0, &f0, &wr, options) {
                Ok((alpha, f, res, it)) => {
                    iterations += it;
                    let lowest = f.iter().cloned().fold(f64::INFINITY, f64::min);
                    if lowest >= options.f_min - 1e-7 * (1.0 + options.f_min) {
                        let norm: f64 = f.iter().map(|x| x * x).sum();
                        let better = best.as_ref().is_none_or(|b| norm < b.tensions.iter().map(|x| x * x).sum::<f64>());
                        if better {
                            best = Some(Equilibrium { alpha, tensions: f, min_cable: cable, residual: res, iterations: 0 });
                        }
                        if options.start_min_cable == Some(cable) {
                            break; // warm start confirmed
                        }
                    } else {
                        let (j, v) = f.iter().enumerate().fold((0, f64::INFINITY), |m, (j, v)| if *v < m.1 { (j, *v) } else { m });
                        attempts.push(format!(
                            "'{}' at f_min: cable '{}' would need {v:.3} N",
                            self.cables[cable].name, self.cables[j].name
                        ));
                    }
                }
                Err((msg, it)) => {
                    iterations += it;
                    attempts.push(format!("'{}' at f_min: {msg}", self.cables[cable].name));
                }
            }
        }
        match best {
            Some(mut e) => {
                e.iterations = iterations;
                Ok(e)
            }
            None => Err(Error::numerical(
                "equilibrium",
                format!(
                    "no equilibrium with every tension >= f_min = {} N for {:?}: {}",
                    options.f_min,
                    targets,
                    attempts.join("; ")
                ),
            )),
        }
    }

    /// A start for the equilibrium solver: joint angles that meet the targets,
    /// found by Gauss-Newton from the straight pose. When the robot has as many
    /// metamodules as targets, the angles are kept equal inside each metamodule
    /// (alpha = T alpha_R): the degenerate-robot solution, which the
    /// equilibrium approaches as the tensions grow (seed 001 §2.3). Otherwise
    /// the least-norm steps of the pseudo-inverse are used.
    fn targets_start(&self, rows: &[(TargetRow, f64)]) -> Vec<f64> {
        let n = self.n_joints;
        let mm = self.metamodules();
        let t = if mm.groups.len() == rows.len() { mm.t } else { DMatrix::identity(n, n) };
        let k = t.ncols();
        // several starts (the straight pose is singular for y): keep the solution
        // with the smallest largest angle
        let starts: [fn(usize) -> f64; 4] = [|_| 0.0, |_| 0.3, |_| -0.3, |i| if i % 2 == 0 { 0.3 } else { -0.3 }];
        let mut best: Option<(f64, Vec<f64>)> = None;
        let mut ws = self.workspace();
        for start in starts {
            let reduced = DVector::from_fn(k, |i, _| start(i));
            if let Some(alpha) = self.solve_targets(&mut ws, rows, &t, reduced) {
                let size = alpha.iter().fold(0.0f64, |m, a| m.max(a.abs()));
                if size < self.alpha_limit && best.as_ref().is_none_or(|b| size < b.0) {
                    best = Some((size, alpha));
                }
            }
        }
        best.map(|b| b.1).unwrap_or_else(|| vec![0.0; n])
    }

    /// Gauss-Newton on the targets in the coordinates alpha = T r; None if it does not converge.
    fn solve_targets(
        &self,
        ws: &mut crate::Workspace,
        rows: &[(TargetRow, f64)],
        t: &DMatrix<f64>,
        mut reduced: DVector<f64>,
    ) -> Option<Vec<f64>> {
        let n = self.n_joints;
        let zero = vec![0.0; n];
        let mut alpha = (t * &reduced).as_slice().to_vec();
        for _ in 0..100 {
            self.update(ws, &alpha, &zero).ok()?;
            let m = rows.len();
            let mut jac = DMatrix::zeros(m, n);
            let mut err = DVector::zeros(m);
            for (k, (row, value)) in rows.iter().enumerate() {
                match row {
                    TargetRow::Ee(r) => {
                        for i in 0..n {
                            jac[(k, i)] = ws.jacobian[(*r, i)];
                        }
                        err[k] = value - ws.ee[*r];
                    }
                    TargetRow::Joint(i) => {
                        jac[(k, *i)] = 1.0;
                        err[k] = value - alpha[*i];
                    }
                }
            }
            if err.amax() < 1e-10 {
                return Some(alpha);
            }
            let step = (&jac * t).svd(true, true).solve(&err, 1e-10).ok()?;
            let scale = (0.2 / step.amax().max(1e-300)).min(1.0);
            reduced += step * scale;
            alpha.copy_from_slice((t * &reduced).as_slice());
        }
        None
    }

    #[allow(clippy::too_many_arguments, clippy::type_complexity)]
    fn newton_equilibrium(
        &self,
        ws: &mut crate::Workspace,
        rows: &[(TargetRow, f64)],
        cable: usize,
        alpha0: &[f64],
        f0: &[f64],
        wr: &[f64; 3],
        options: &EquilibriumOptions,
    ) -> std::result::Result<(Vec<f64>, Vec<f64>, f64, usize), (String, usize)> {
        let (n, nc) = (self.n_joints, self.n_cables());
        let size = n + nc;
        let mut alpha = alpha0.to_vec();
        let mut f = f0.to_vec();
        f[cable] = options.f_min;
        // the model at the start pose, evaluated once for the tension fit and the first residual
        let mut evaluated = self.static_residual_in(ws, &alpha, &vec![0.0; nc], wr);
        if options.start_tensions.is_none() {
            // tensions that best balance the start pose with this cable at f_min
            if let Ok(g) = &evaluated {
                let others: Vec<usize> = (0..nc).filter(|j| *j != cable).collect();
                // Z's other columns and the torque they must balance
                let system = || {
                    let a = DMatrix::from_fn(n, others.len(), |i, k| ws.z[(i, others[k])]);
                    (a, DVector::from_fn(n, |i, _| g[i] - ws.z[(i, cable)] * options.f_min))
                };
                // QR when those columns are independent (the usual case), else the SVD's least-norm fit
                let (mut a, mut b) = system();
                let fit = if crate::linalg::least_squares_in_place(&mut a, &mut b) {
                    Some(b.rows(0, others.len()).clone_owned())
                } else {
                    let (a, b) = system();
                    a.svd(true, true).solve(&b, 1e-12).ok()
                };
                if let Some(x) = fit {
                    for (k, &j) in others.iter().enumerate() {
                        f[j] = x[k].max(options.f_min);
                    }
                }
            }
        }
        let targets_and_cable = |ws: &crate::Workspace, r: &[f64], a: &[f64], f: &[f64]| -> DVector<f64> {
            let mut out = DVector::zeros(size);
            for i in 0..n {
                out[i] = r[i];
            }
            for (m, (row, value)) in rows.iter().enumerate() {
                out[n + m] = match row {
                    TargetRow::Ee(k) => ws.ee[*k] - value,
                    TargetRow::Joint(i) => a[*i] - value,
                };
            }
            out[size - 1] = f[cable] - options.f_min;
            out
        };
        let residuals = |ws: &mut crate::Workspace, a: &[f64], f: &[f64]| -> Result<DVector<f64>> {
            let r = self.static_residual_in(ws, a, f, wr)?;
            Ok(targets_and_cable(ws, &r, a, f))
        };
        let merit = |r: &DVector<f64>| r.norm_squared();
        let fail = |e: Error| e.to_string();
        // the residual at the start from that evaluation (made with zero tensions): minus Z f
        let mut r = match evaluated.as_mut() {
            Ok(g) => {
                for (i, gi) in g.iter_mut().enumerate() {
                    *gi -= (0..nc).map(|j| ws.z[(i, j)] * f[j]).sum::<f64>();
                }
                targets_and_cable(ws, g, &alpha, &f)
            }
            Err(_) => residuals(ws, &alpha, &f).map_err(|e| (fail(e), 0))?,
        };
        for it in 0..options.max_iterations {
            let torque_res = r.rows(0, n).amax();
            let other_res = r.rows(n, nc).amax();
            if torque_res < options.tolerance && other_res < 1e-12 {
                if let Some((i, a)) = alpha.iter().enumerate().find(|(_, a)| a.abs() > self.alpha_limit) {
                    return Err((
                        format!("joint {i} at {:.1} deg, beyond the joint limit {:.1} deg", a.to_degrees(), self.alpha_limit.to_degrees()),
                        it,
                    ));
                }
                return Ok((alpha, f, torque_res, it));
            }
            // Jacobian [[K, -Z], [J_t, 0], [0, e_cable]]
            let k = self.stiffness(&alpha, &f, Some(wr)).map_err(|e| (fail(e), it))?;
            let mut jac = DMatrix::zeros(size, size);
            jac.view_mut((0, 0), (n, n)).copy_from(&k);
            for i in 0..n {
                for j in 0..nc {
                    jac[(i, n + j)] = -ws.z[(i, j)];
                }
            }
            for (m, (row, _)) in rows.iter().enumerate() {
                match row {
                    TargetRow::Ee(kk) => {
                        for i in 0..n {
                            jac[(n + m, i)] = ws.jacobian[(*kk, i)];
                        }
                    }
                    TargetRow::Joint(i) => jac[(n + m, *i)] = 1.0,
                }
            }
            jac[(size - 1, n + cable)] = 1.0;
            let step = match jac.clone().lu().solve(&(-&r)) {
                Some(s) if s.iter().all(|v| v.is_finite()) && s.amax() < 1e8 => s,
                _ => {
                    // singular Jacobian (e.g. dy/dalpha = 0 on a straight robot):
                    // a Levenberg-Marquardt step instead
                    let jt = jac.transpose();
                    let mut normal = &jt * &jac;
                    let mu = 1e-8 * (1.0 + normal.diagonal().amax());
                    for i in 0..size {
                        normal[(i, i)] += mu;
                    }
                    match normal.cholesky() {
                        Some(ch) => ch.solve(&(-(&jt * &r))),
                        None => return Err(("singular Newton system (target at a singularity or unreachable)".into(), it)),
                    }
                }
            };
            // damped step: joint steps of at most 0.3 rad, backtracking on the merit
            let alpha_step = step.rows(0, n).amax();
            let mut t = if alpha_step > 0.3 { 0.3 / alpha_step } else { 1.0 };
            let m0 = merit(&r);
            let mut accepted = false;
            // 10 halvings: a step shorter than 1e-3 of Newton's is a stall
            for _ in 0..10 {
                let ta: Vec<f64> = (0..n).map(|i| alpha[i] + t * step[i]).collect();
                let tf: Vec<f64> = (0..nc).map(|j| f[j] + t * step[n + j]).collect();
                if let Ok(tr) = residuals(ws, &ta, &tf) {
                    if merit(&tr) < (1.0 - 1e-4 * t) * m0 || merit(&tr) < 1e-28 {
                        alpha = ta;
                        f = tf;
                        r = tr;
                        accepted = true;
                        break;
                    }
                }
                t *= 0.5;
            }
            if !accepted {
                return Err((format!("Newton stalled (residual {:.3e})", m0.sqrt()), it));
            }
        }
        let res = r.rows(0, n).amax();
        if res < options.tolerance * 1e3 && r.rows(n, nc).amax() < 1e-9 {
            return Ok((alpha, f, res, options.max_iterations));
        }
        Err((format!("no convergence (residual {res:.3e} N m)"), options.max_iterations))
    }
}

#[derive(Clone, Copy, Debug, PartialEq)]
enum TargetRow {
    Ee(usize),
    Joint(usize),
}

#[cfg(test)]
mod tests {
    use super::*;

    /// The split stiffness (closed-form diagonal + hyper-dual coupling) equals the
    /// hyper-dual Hessian of the whole potential.
    #[test]
    fn split_stiffness_equals_the_hessian_of_the_whole_potential() {
        for name in crate::presets::names() {
            let robot = crate::presets::load(name).unwrap();
            let n = robot.n_joints();
            for (f_ext, seed) in [([0.0; 3], 0.3), ([0.7, -1.3, 0.02], 1.1)] {
                let alpha: Vec<f64> = (0..n).map(|i| 0.5 * ((i as f64) * 1.3 + seed).sin()).collect();
                let f: Vec<f64> = (0..robot.n_cables()).map(|j| 12.0 + 5.0 * j as f64).collect();
                let k = robot.stiffness(&alpha, &f, Some(&f_ext)).unwrap();
                let mut reference = DMatrix::zeros(n, n);
                add_hessian(&mut reference, &alpha, |x| potential(&robot, x, &f, &f_ext, true));
                let gap = (&k - &reference).amax() / reference.amax();
                assert!(gap < 1e-12, "{name}: relative gap {gap}");
            }
        }
    }
}
