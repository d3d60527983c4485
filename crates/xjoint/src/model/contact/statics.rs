//! Statics on supports: the robot at rest with some bodies resting on
//! obstacles, a complementarity problem (Signorini's conditions):
//!
//!   grad Phi(alpha) = sum_c lambda_c a_c(alpha)^T,   lambda_c >= 0,  g_c(alpha) >= 0,  lambda_c g_c = 0,
//!
//! with Phi = U + f.l the potential of gravity, springs and constant tensions f
//! (`statics/stiffness.rs`: its gradient is the static residual d - Z f), g_c the gap
//! of contact c and a_c = dg_c/dalpha = n_c^T J_c its normal Jacobian; lambda_c is
//! the normal force of the support. These are the KKT conditions of
//! min Phi(alpha) subject to g(alpha) >= 0 (rigid supports, frictionless: a
//! compliant contact at rest carries no friction either, as tanh(0) = 0).
//!
//! [`supported_pose`] solves them by sequential quadratic programming: at each
//! iterate the QP min 1/2 d^T K d + grad Phi^T d subject to g + a d >= 0 and
//! |d_i| <= a trust radius (Clarabel), whose constraint multipliers are the
//! forces; then Newton's method on the active set's equations (finite-difference
//! Jacobian) polishes the force balance to rounding.
//!
//! [`supported_tensions`] is the minimum-tension equilibrium at a supported
//! pose: min |f|^2 / 2 subject to Z f + sum_c lambda_c a_c^T = grad U, f in
//! [f_min, f_max], lambda_c >= 0 on the touching contacts (0 on the others:
//! complementarity), some lambda_c possibly set (a link pushing with a given force).

use clarabel::algebra::CscMatrix;
use clarabel::solver::{DefaultSettingsBuilder, DefaultSolver, IPSolver, NonnegativeConeT, SolverStatus, SupportedConeT, ZeroConeT};
use nalgebra::{DMatrix, DVector};

use crate::error::{check_vector, Error, Result};
use crate::model::contact::{ContactModel, ContactSet, V2};
use crate::model::robot::Robot;

/// Settings of the supported statics.
#[derive(Clone, Debug, PartialEq)]
pub struct SupportOptions {
    /// Contacts with a gap below this are candidates [m] (default 2 cm).
    pub margin: f64,
    /// Largest joint step of one SQP iteration [rad] (default 0.1).
    pub max_step: f64,
    /// SQP iteration cap (default 200).
    pub max_iterations: usize,
    /// A contact touches (may carry force) when |gap| <= this [m] (default 1e-7).
    pub touch_tolerance: f64,
    /// Tension bounds [f_min, f_max] of [`supported_tensions`] (default: the robot's).
    pub tension_bounds: Option<(f64, Option<f64>)>,
}

impl Default for SupportOptions {
    fn default() -> Self {
        SupportOptions { margin: 0.02, max_step: 0.1, max_iterations: 200, touch_tolerance: 1e-7, tension_bounds: None }
    }
}

/// The force of one support on the robot.
#[derive(Clone, Debug, PartialEq)]
pub struct SupportForce {
    /// Index of the body in [`ContactModel::bodies`].
    pub body: usize,
    /// The body's label ("joint 2 top bar").
    pub label: String,
    /// Index of the obstacle.
    pub obstacle: usize,
    /// End of the bar for a half-plane (0 or 1), else 0.
    pub feature: usize,
    /// Gap at the solution [m] (>= 0).
    pub gap: f64,
    /// Contact point on the body's surface [m].
    pub point: V2,
    /// Unit normal from the obstacle to the body.
    pub normal: V2,
    /// Normal force lambda >= 0 on the body [N].
    pub force: f64,
}

/// A rest pose on supports.
#[derive(Clone, Debug, PartialEq)]
pub struct SupportedPose {
    /// Joint angles [rad].
    pub alpha: Vec<f64>,
    /// The candidate contacts (gap below the margin) with their forces (0 when not touching).
    pub supports: Vec<SupportForce>,
    /// Force balance: max |grad Phi - sum lambda a^T| [N m].
    pub residual: f64,
    /// Complementarity: max |lambda g| [N m].
    pub complementarity: f64,
    /// Smallest gap over the candidates [m] (>= 0 up to rounding).
    pub min_gap: f64,
    /// SQP iterations taken.
    pub iterations: usize,
}

/// The minimum tensions holding a supported pose.
#[derive(Clone, Debug, PartialEq)]
pub struct SupportedTensions {
    /// Cable tensions [N].
    pub tensions: Vec<f64>,
    /// The touching contacts and their forces.
    pub supports: Vec<SupportForce>,
    /// Force balance: max |grad U - Z f - sum lambda a^T| [N m].
    pub residual: f64,
}

/// A normal force imposed on the contact of `body` with `obstacle` (a link pushing an object).
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct Push {
    /// Index of the body.
    pub body: usize,
    /// Index of the obstacle.
    pub obstacle: usize,
    /// The normal force [N], >= 0.
    pub force: f64,
}

/// The QP min 1/2 x^T P x + q^T x subject to E x = e (`eq` rows) and G x <= h, by Clarabel;
/// returns x and the multipliers of the inequalities (>= 0).
fn solve_qp(
    p: &DMatrix<f64>,
    q: &[f64],
    eq: Option<(&DMatrix<f64>, &[f64])>,
    g: &DMatrix<f64>,
    h: &[f64],
    what: &str,
) -> Result<(Vec<f64>, Vec<f64>)> {
    let nx = q.len();
    let m_eq = eq.map_or(0, |(e, _)| e.nrows());
    let rows = m_eq + g.nrows();
    let a = DMatrix::from_fn(rows, nx, |i, j| if i < m_eq { eq.expect("rows").0[(i, j)] } else { g[(i - m_eq, j)] });
    let csc = |m: &DMatrix<f64>, upper: bool| {
        let (mut colptr, mut rowval, mut nzval) = (vec![0usize], Vec::new(), Vec::new());
        for j in 0..m.ncols() {
            for i in 0..m.nrows() {
                if (!upper || i <= j) && m[(i, j)] != 0.0 {
                    rowval.push(i);
                    nzval.push(m[(i, j)]);
                }
            }
            colptr.push(rowval.len());
        }
        CscMatrix::new(m.nrows(), m.ncols(), colptr, rowval, nzval)
    };
    let mut b = Vec::with_capacity(rows);
    if let Some((_, e)) = eq {
        b.extend_from_slice(e);
    }
    b.extend_from_slice(h);
    let mut cones: Vec<SupportedConeT<f64>> = Vec::new();
    if m_eq > 0 {
        cones.push(ZeroConeT(m_eq));
    }
    if g.nrows() > 0 {
        cones.push(NonnegativeConeT(g.nrows()));
    }
    let settings = DefaultSettingsBuilder::default()
        .verbose(false)
        .tol_gap_abs(1e-10)
        .tol_gap_rel(1e-10)
        .tol_feas(1e-10)
        .build()
        .map_err(|e| Error::numerical(what, format!("QP settings: {e}")))?;
    let mut solver = DefaultSolver::new(&csc(p, true), q, &csc(&a, false), &b, &cones, settings)
        .map_err(|e| Error::numerical(what, format!("QP setup: {e:?}")))?;
    solver.solve();
    match solver.solution.status {
        SolverStatus::Solved | SolverStatus::AlmostSolved => Ok((solver.solution.x.clone(), solver.solution.z[m_eq..].to_vec())),
        status => Err(Error::Infeasible { reason: format!("{what}: the QP has no solution (Clarabel status {status:?})") }),
    }
}

/// Contact identity: (body, obstacle, feature).
type Key = (usize, usize, usize);

fn key_of(set: &ContactSet, i: usize) -> Key {
    let c = &set.points[i];
    (c.body, c.obstacle, c.feature)
}

/// The contacts at alpha (at rest) with a gap below `margin`.
fn contacts_at(robot: &Robot, model: &ContactModel, alpha: &[f64], margin: f64) -> Result<ContactSet> {
    let n = robot.n_joints();
    let mut data = robot.create_data();
    robot.evaluate(&mut data, alpha, &vec![0.0; n])?;
    let mut set = model.create_set();
    model.contacts_into(&data, &vec![0.0; n], margin, &mut set)?;
    Ok(set)
}

fn check_model(robot: &Robot, model: &ContactModel) -> Result<()> {
    if model.n_joints() != robot.n_joints() {
        return Err(Error::input("contact model", format!("is for {} joints, the robot has {}", model.n_joints(), robot.n_joints())));
    }
    Ok(())
}

fn support_forces(model: &ContactModel, set: &ContactSet, forces: &[f64]) -> Vec<SupportForce> {
    set.points
        .iter()
        .zip(forces)
        .map(|(c, &f)| SupportForce {
            body: c.body,
            label: model.bodies()[c.body].kind.label(),
            obstacle: c.obstacle,
            feature: c.feature,
            gap: c.gap,
            point: c.point,
            normal: c.normal,
            force: f,
        })
        .collect()
}

/// grad Phi - sum lambda_c a_c^T at alpha for the contacts `keys` (their gaps too); None when a key is gone.
fn kkt_residual(
    robot: &Robot,
    model: &ContactModel,
    tensions: &[f64],
    alpha: &[f64],
    keys: &[Key],
    lambda: &[f64],
) -> Result<Option<(Vec<f64>, Vec<f64>)>> {
    let mut r = robot.static_residual(alpha, tensions, None)?;
    let set = contacts_at(robot, model, alpha, f64::INFINITY)?;
    let mut gaps = Vec::with_capacity(keys.len());
    for (key, l) in keys.iter().zip(lambda) {
        let Some(i) = (0..set.points.len()).find(|&i| key_of(&set, i) == *key) else { return Ok(None) };
        for (rk, a) in r.iter_mut().zip(set.normal_jacobian(i)) {
            *rk -= l * a;
        }
        gaps.push(set.points[i].gap);
    }
    Ok(Some((r, gaps)))
}

/// The rest pose under constant tensions `tensions` (zeros: the springs and gravity only)
/// with the robot's bodies resting on the obstacles of `model` (module doc), from `start`
/// (default: straight). Fails when the start penetrates so deep that no step reaches a
/// free pose, or when the iteration does not converge.
pub fn supported_pose(
    robot: &Robot,
    model: &ContactModel,
    tensions: &[f64],
    start: Option<&[f64]>,
    options: &SupportOptions,
) -> Result<SupportedPose> {
    check_model(robot, model)?;
    let n = robot.n_joints();
    check_vector("tensions", tensions, robot.n_cables())?;
    if !(options.margin > 0.0 && options.max_step > 0.0 && options.touch_tolerance >= 0.0) {
        return Err(Error::input("support options", "margin and max_step must be > 0, touch_tolerance >= 0"));
    }
    let mut alpha = match start {
        Some(s) => {
            robot.check_alpha(s)?;
            s.to_vec()
        }
        None => vec![0.0; n],
    };
    let mut iterations = 0;
    let mut converged = false;
    let (mut lambda, mut lambda_keys): (Vec<f64>, Vec<Key>) = (Vec::new(), Vec::new());
    while iterations < options.max_iterations {
        iterations += 1;
        let grad = robot.static_residual(&alpha, tensions, None)?;
        let mut k = robot.stiffness(&alpha, tensions, None)?;
        k = 0.5 * (&k + k.transpose());
        // the QP needs a convex model: shift K until positive definite
        let lowest = k.clone().symmetric_eigenvalues().min();
        let floor = 1e-6 * (1.0 + k.amax());
        if lowest < floor {
            k += DMatrix::identity(n, n) * (floor - lowest);
        }
        let set = contacts_at(robot, model, &alpha, options.margin)?;
        let m = set.points.len();
        // g + a d >= 0  ->  -a d <= g;  |d_i| <= max_step
        let mut gm = DMatrix::zeros(m + 2 * n, n);
        let mut h = vec![0.0; m + 2 * n];
        for c in 0..m {
            for (j, a) in set.normal_jacobian(c).iter().enumerate() {
                gm[(c, j)] = -a;
            }
            h[c] = set.points[c].gap;
        }
        for j in 0..n {
            gm[(m + j, j)] = 1.0;
            gm[(m + n + j, j)] = -1.0;
            h[m + j] = options.max_step;
            h[m + n + j] = options.max_step;
        }
        let (d, z) = solve_qp(&k, &grad, None, &gm, &h, "supported pose")?;
        lambda = z[..m].to_vec();
        lambda_keys = (0..m).map(|c| key_of(&set, c)).collect();
        for (a, s) in alpha.iter_mut().zip(&d) {
            *a += s;
        }
        let step = d.iter().fold(0.0_f64, |s, v| s.max(v.abs()));
        if step < 1e-11 {
            converged = true;
            break;
        }
    }
    if !converged {
        return Err(Error::numerical("supported pose", format!("no convergence in {} SQP iterations", options.max_iterations)));
    }
    // the final contacts and forces at the final alpha
    let mut set = contacts_at(robot, model, &alpha, options.margin)?;
    let scale = 1.0 + lambda.iter().fold(0.0_f64, |s, v| s.max(v.abs()));
    let force_of = |key: Key| lambda_keys.iter().position(|k| *k == key).map_or(0.0, |i| lambda[i]);
    let active: Vec<usize> = (0..set.points.len()).filter(|&c| force_of(key_of(&set, c)) > 1e-9 * scale).collect();
    let mut forces = vec![0.0; set.points.len()];
    for &c in &active {
        forces[c] = force_of(key_of(&set, c));
    }
    // Newton on the active set: grad Phi - sum lambda a^T = 0, g_A = 0 (finite-difference Jacobian in alpha)
    let keys: Vec<Key> = active.iter().map(|&c| key_of(&set, c)).collect();
    let mut lam: Vec<f64> = active.iter().map(|&c| forces[c]).collect();
    let mut x = alpha.clone();
    let size = n + keys.len();
    let norm_of = |r: &[f64], g: &[f64]| r.iter().chain(g).fold(0.0_f64, |s, v| s.max(v.abs()));
    if let Some((r, g)) = kkt_residual(robot, model, tensions, &x, &keys, &lam)? {
        let mut best = norm_of(&r, &g);
        for _ in 0..8 {
            if best < 1e-14 {
                break;
            }
            let (r0, g0) = kkt_residual(robot, model, tensions, &x, &keys, &lam)?.expect("keys checked");
            let mut jac = DMatrix::zeros(size, size);
            let hstep = 1e-6;
            for j in 0..n {
                let (mut up, mut down) = (x.clone(), x.clone());
                up[j] += hstep;
                down[j] -= hstep;
                let (Some((ru, gu)), Some((rd, gd))) =
                    (kkt_residual(robot, model, tensions, &up, &keys, &lam)?, kkt_residual(robot, model, tensions, &down, &keys, &lam)?)
                else {
                    break;
                };
                for i in 0..n {
                    jac[(i, j)] = (ru[i] - rd[i]) / (2.0 * hstep);
                }
                for i in 0..keys.len() {
                    jac[(n + i, j)] = (gu[i] - gd[i]) / (2.0 * hstep);
                }
            }
            let set_x = contacts_at(robot, model, &x, f64::INFINITY)?;
            for (c, key) in keys.iter().enumerate() {
                let i = (0..set_x.points.len()).find(|&i| key_of(&set_x, i) == *key).expect("keys checked");
                for (row, a) in set_x.normal_jacobian(i).iter().enumerate() {
                    jac[(row, n + c)] = -a;
                }
            }
            let rhs = DVector::from_iterator(size, r0.iter().chain(&g0).map(|v| -v));
            let Some(dx) = jac.lu().solve(&rhs) else { break };
            let trial_x: Vec<f64> = x.iter().zip(dx.iter()).map(|(a, d)| a + d).collect();
            let trial_l: Vec<f64> = lam.iter().zip(dx.iter().skip(n)).map(|(l, d)| l + d).collect();
            match kkt_residual(robot, model, tensions, &trial_x, &keys, &trial_l)? {
                Some((r, g)) if norm_of(&r, &g) < best && trial_l.iter().all(|l| *l >= 0.0) => {
                    best = norm_of(&r, &g);
                    x = trial_x;
                    lam = trial_l;
                }
                _ => break,
            }
        }
        // keep the polished point only if every other candidate stays open
        let polished = contacts_at(robot, model, &x, options.margin)?;
        if polished.points.iter().all(|c| c.gap >= -1e-12) {
            alpha = x;
            set = polished;
            forces = vec![0.0; set.points.len()];
            for (key, l) in keys.iter().zip(&lam) {
                if let Some(i) = (0..set.points.len()).find(|&i| key_of(&set, i) == *key) {
                    forces[i] = *l;
                }
            }
        }
    }
    let mut residual = robot.static_residual(&alpha, tensions, None)?;
    for (c, f) in forces.iter().enumerate() {
        for (r, a) in residual.iter_mut().zip(set.normal_jacobian(c)) {
            *r -= f * a;
        }
    }
    let complementarity = set.points.iter().zip(&forces).fold(0.0_f64, |s, (c, f)| s.max((c.gap * f).abs()));
    let min_gap = set.points.iter().fold(f64::INFINITY, |s, c| s.min(c.gap));
    Ok(SupportedPose {
        residual: residual.iter().fold(0.0_f64, |s, v| s.max(v.abs())),
        supports: support_forces(model, &set, &forces),
        alpha,
        complementarity,
        min_gap,
        iterations,
    })
}

/// The minimum tensions (min |f|^2 / 2) holding the robot at `alpha` with the
/// touching contacts of `model` as supports (module doc); `pushes` set the
/// normal force of some contacts. Tension bounds: the robot's f_min and f_max.
pub fn supported_tensions(
    robot: &Robot,
    model: &ContactModel,
    alpha: &[f64],
    pushes: &[Push],
    options: &SupportOptions,
) -> Result<SupportedTensions> {
    check_model(robot, model)?;
    robot.check_alpha(alpha)?;
    let (n, nc) = (robot.n_joints(), robot.n_cables());
    let all = contacts_at(robot, model, alpha, options.margin)?;
    if let Some(c) = all.points.iter().find(|c| c.gap < -options.touch_tolerance) {
        return Err(Error::input(
            "alpha",
            format!(
                "the {} penetrates obstacle {} by {:.3e} m: a supported pose has every gap >= 0",
                model.bodies()[c.body].kind.label(),
                c.obstacle,
                -c.gap
            ),
        ));
    }
    let touching: Vec<usize> = (0..all.points.len()).filter(|&c| all.points[c].gap <= options.touch_tolerance).collect();
    for (i, p) in pushes.iter().enumerate() {
        if !(p.force >= 0.0 && p.force.is_finite()) {
            return Err(Error::input(format!("pushes[{i}].force"), format!("must be finite and >= 0, got {}", p.force)));
        }
        if !touching.iter().any(|&c| all.points[c].body == p.body && all.points[c].obstacle == p.obstacle) {
            return Err(Error::input(
                format!("pushes[{i}]"),
                format!("body {} does not touch obstacle {} at this pose (gap > {} m)", p.body, p.obstacle, options.touch_tolerance),
            ));
        }
    }
    let m = touching.len();
    let nx = nc + m;
    let mut data = robot.create_data();
    robot.evaluate(&mut data, alpha, &vec![0.0; n])?;
    let grad_u = robot.static_residual(alpha, &vec![0.0; nc], None)?;
    // equalities: Z f + sum lambda a^T = grad U; pushed contacts lambda_c = force
    let pushed: Vec<(usize, f64)> = touching
        .iter()
        .enumerate()
        .filter_map(|(k, &c)| {
            pushes.iter().find(|p| p.body == all.points[c].body && p.obstacle == all.points[c].obstacle).map(|p| (k, p.force))
        })
        .collect();
    let mut e = DMatrix::zeros(n + pushed.len(), nx);
    let mut rhs = grad_u.clone();
    for i in 0..n {
        for j in 0..nc {
            e[(i, j)] = data.z[(i, j)];
        }
        for (k, &c) in touching.iter().enumerate() {
            e[(i, nc + k)] = all.normal_jacobian(c)[i];
        }
    }
    for (r, &(k, f)) in pushed.iter().enumerate() {
        e[(n + r, nc + k)] = 1.0;
        rhs.push(f);
    }
    // inequalities: f >= f_min, f <= f_max, lambda >= 0
    let (lower, upper) = options.tension_bounds.unwrap_or((robot.f_min(), robot.f_max()));
    if !(lower.is_finite() && upper.is_none_or(|u| u >= lower)) {
        return Err(Error::input("tension_bounds", format!("need a finite f_min <= f_max, got {lower} and {upper:?}")));
    }
    let rows = nc + if upper.is_some() { nc } else { 0 } + m;
    let mut g = DMatrix::zeros(rows, nx);
    let mut h = vec![0.0; rows];
    for j in 0..nc {
        g[(j, j)] = -1.0;
        h[j] = -lower;
    }
    let mut row = nc;
    if let Some(f_max) = upper {
        for j in 0..nc {
            g[(row + j, j)] = 1.0;
            h[row + j] = f_max;
        }
        row += nc;
    }
    for k in 0..m {
        g[(row + k, nc + k)] = -1.0;
    }
    // objective |f|^2 / 2, and a tiny weight on the forces so that they are unique
    let mut p = DMatrix::zeros(nx, nx);
    for j in 0..nx {
        p[(j, j)] = if j < nc { 1.0 } else { 1e-9 };
    }
    let (x, _) = solve_qp(&p, &vec![0.0; nx], Some((&e, &rhs)), &g, &h, "supported tensions").map_err(|err| match err {
        Error::Infeasible { .. } => Error::Infeasible {
            reason: format!(
                "no tensions in [f_min, f_max] = [{}, {:?}] N hold this pose with its {m} touching contacts{}",
                lower,
                upper,
                if pushes.is_empty() { "" } else { " and the pushes asked" }
            ),
        },
        other => other,
    })?;
    let (mut tensions, mut forces) = (x[..nc].to_vec(), x[nc..].to_vec());
    // polish: the equalities solved exactly with the bounds the QP met held fixed (min-norm on the rest)
    polish_equalities(&e, &rhs, &mut tensions, &mut forces, lower, upper, &pushed);
    let mut residual = grad_u;
    for i in 0..n {
        for j in 0..nc {
            residual[i] -= data.z[(i, j)] * tensions[j];
        }
        for (k, &c) in touching.iter().enumerate() {
            residual[i] -= forces[k] * all.normal_jacobian(c)[i];
        }
    }
    let mut sub_set = ContactSet { n, ..Default::default() };
    for &c in &touching {
        sub_set.points.push(all.points[c]);
    }
    Ok(SupportedTensions {
        tensions,
        supports: support_forces(model, &sub_set, &forces),
        residual: residual.iter().fold(0.0_f64, |s, v| s.max(v.abs())),
    })
}

/// The interior point's solution meets the equalities to its tolerance only: move the free
/// variables (not at a bound, not pushed) by the least-norm correction that meets them to rounding.
fn polish_equalities(
    e: &DMatrix<f64>,
    rhs: &[f64],
    tensions: &mut [f64],
    forces: &mut [f64],
    f_min: f64,
    f_max: Option<f64>,
    pushed: &[(usize, f64)],
) {
    let nc = tensions.len();
    let x: Vec<f64> = tensions.iter().chain(forces.iter()).copied().collect();
    let scale = 1.0 + x.iter().fold(0.0_f64, |s, v| s.max(v.abs()));
    // the variables at a bound (or pushed) are held there, the others are free
    let bound: Vec<Option<f64>> = (0..x.len())
        .map(|j| {
            if j < nc {
                if (x[j] - f_min).abs() < 1e-7 * scale {
                    Some(f_min)
                } else {
                    f_max.filter(|u| (x[j] - u).abs() < 1e-7 * scale)
                }
            } else if let Some((_, f)) = pushed.iter().find(|(k, _)| *k + nc == j) {
                Some(*f)
            } else if x[j].abs() < 1e-7 * scale {
                Some(0.0)
            } else {
                None
            }
        })
        .collect();
    let mut x = x;
    for (j, b) in bound.iter().enumerate() {
        if let Some(v) = b {
            x[j] = *v;
        }
    }
    let free: Vec<usize> = (0..x.len()).filter(|&j| bound[j].is_none()).collect();
    if free.is_empty() {
        return;
    }
    let xv = DVector::from_column_slice(&x);
    let r = DVector::from_column_slice(rhs) - e * &xv;
    let ef = DMatrix::from_fn(e.nrows(), free.len(), |i, k| e[(i, free[k])]);
    // least-norm correction: dx = Ef^T (Ef Ef^T)^+ r
    let Ok(pinv) = (&ef * ef.transpose()).pseudo_inverse(1e-14) else { return };
    let dx = ef.transpose() * (pinv * r);
    for (k, &j) in free.iter().enumerate() {
        x[j] += dx[k];
    }
    tensions.copy_from_slice(&x[..nc]);
    forces.copy_from_slice(&x[nc..]);
}
