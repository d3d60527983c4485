//! The equilibrium with minimum tension of a spatial robot at targets on some outputs, for any
//! degree of redundancy (docs/spatial.rst): the configuration q and the tensions f that hold
//! the outputs on their targets, at rest or in steady rotation (the base's row is the base
//! motor's, reported as its torque), with the least total tension in [f_min, f_max]:
//!
//!   min sum f  subject to  Z_alpha(q) f = d_alpha(q, q_dot),  y(q) = y*,  f_min <= f <= f_max,
//!
//! q_dot = (Omega, 0) (the centrifugal load; 0 at rest). With r = n_cables - (targets on the
//! joints) free tensions, the minimum is where r cables reach a bound, not necessarily f_min for
//! exactly one (the planar `EquilibriumSolver` holds one cable at f_min: redundancy 1).
//!
//! Solved by sequential quadratic programming: at each iterate the constraints are linearised
//! in q (central differences of the exact residual, with the tensions of the iterate) and the
//! tensions enter exactly; the subproblem (the tensions' sum, a small proximal term on the step
//! of q, the bounds and a trust region on q) is a QP solved by Clarabel. Near the solution the
//! active bounds settle and the iteration is Newton's method on the remaining equations.

use clarabel::algebra::CscMatrix;
use clarabel::solver::{DefaultSettingsBuilder, DefaultSolver, IPSolver, NonnegativeConeT, SolverStatus, ZeroConeT};

use crate::error::{check_vector, Error, Result};
use crate::model::spatial::{OutputKinematics, SpatialData, SpatialOutput, SpatialRobot};

/// The result of [`SpatialRobot::equilibrium`].
#[derive(Clone, Debug, PartialEq)]
pub struct SpatialEquilibrium {
    /// The configuration (psi, alpha) [rad].
    pub q: Vec<f64>,
    /// The cable tensions [N].
    pub tensions: Vec<f64>,
    /// The base motor's torque that holds psi [N m] (0 without a base).
    pub base_torque: f64,
    /// The largest residual of the equations (torques [N m] and targets [m or rad]).
    pub residual: f64,
    /// SQP iterations.
    pub iterations: usize,
}

/// Tension limits and start of [`SpatialRobot::equilibrium`].
#[derive(Clone, Debug, PartialEq)]
pub struct SpatialEquilibriumOptions {
    /// Lowest tension [N].
    pub f_min: f64,
    /// Highest tension [N] (None: unbounded).
    pub f_max: Option<f64>,
    /// The base's steady rate [rad/s] (0: at rest).
    pub omega: f64,
    /// A starting configuration q (default: the tension-free relative equilibrium).
    pub start: Option<Vec<f64>>,
}

/// A dense matrix as Clarabel's compressed-column one.
fn csc(rows: usize, cols: usize, value: impl Fn(usize, usize) -> f64) -> CscMatrix<f64> {
    let (mut colptr, mut rowval, mut nzval) = (vec![0usize], Vec::new(), Vec::new());
    for j in 0..cols {
        for i in 0..rows {
            let v = value(i, j);
            if v != 0.0 {
                rowval.push(i);
                nzval.push(v);
            }
        }
        colptr.push(rowval.len());
    }
    CscMatrix::new(rows, cols, colptr, rowval, nzval)
}

impl SpatialRobot {
    /// The equilibrium with minimum total tension holding `targets` (pairs of an output and its
    /// value); see the module's text. psi is free when a target fixes it (psi, x or z with a
    /// base), else held at 0.
    pub fn equilibrium(&self, targets: &[(SpatialOutput, f64)], options: &SpatialEquilibriumOptions) -> Result<SpatialEquilibrium> {
        let (nd, nb, n, nc) = (self.n_dof(), self.base_dof(), self.n_joints(), self.n_cables());
        let SpatialEquilibriumOptions { f_min, f_max, omega, start } = options;
        let (f_min, omega) = (*f_min, *omega);
        if !(f_min.is_finite() && f_min >= 0.0) {
            return Err(Error::input("f_min", format!("must be finite and >= 0, got {f_min}")));
        }
        if let Some(u) = f_max {
            if !(*u > f_min) {
                return Err(Error::input("f_max", format!("must be > f_min = {f_min}, got {u}")));
            }
        }
        if targets.is_empty() {
            return Err(Error::input("targets", "give at least one target"));
        }
        for (k, (o, v)) in targets.iter().enumerate() {
            if !v.is_finite() {
                return Err(Error::input("targets", format!("the target of '{}' must be finite, got {v}", o.name())));
            }
            if targets[..k].iter().any(|(p, _)| p == o) {
                return Err(Error::input("targets", format!("'{}' is given twice", o.name())));
            }
            if nb == 0 && !matches!(o, SpatialOutput::X | SpatialOutput::Y | SpatialOutput::Z) {
                return Err(Error::input("targets", format!("'{}' needs a base joint; this robot has none", o.name())));
            }
        }
        if !omega.is_finite() || (omega != 0.0 && nb == 0) {
            return Err(Error::input("omega", format!("a finite base rate, 0 without a base, got {omega}")));
        }
        let free_psi = nb == 1 && targets.iter().any(|(o, _)| matches!(o, SpatialOutput::Psi | SpatialOutput::X | SpatialOutput::Z));
        if omega != 0.0 && free_psi && targets.iter().any(|(o, _)| matches!(o, SpatialOutput::X | SpatialOutput::Z)) {
            return Err(Error::input("omega", "x and z turn with the base in steady rotation: use xl, yl, zl"));
        }
        let first = if free_psi { 0 } else { nb };
        let k = nd - first; // unknown coordinates of q
        let mut q = match start {
            Some(s) => {
                check_vector("start", s, nd)?;
                s.clone()
            }
            None => self.targets_start(targets, first, omega),
        };
        let mut f = vec![f_min; nc];
        let mut data = self.create_data();
        let m = targets.len();
        let neq = n + m;
        let trust = 0.2; // rad, on each coordinate of a step
        for iteration in 0..100 {
            let (z, residual) = self.statics_residual(&mut data, &q, &f, omega, targets)?;
            // d residual / d q (free coordinates) with the tensions held
            let mut trial = q.clone();
            let jac = crate::math::central_differences(&q[first..], neq, 1e-7, None, |free, out| {
                trial[first..].copy_from_slice(free);
                out.copy_from_slice(&self.statics_residual(&mut data, &trial, &f, omega, targets)?.1);
                Ok(())
            })?;
            // QP in (dq, f, s+, s-): min sum f + mu sum (s+ + s-) + rho/2 |dq|^2 + eps/2 |f - f_k|^2,
            //   residual + J dq + Z (f - f_k) + s+ - s- = 0 (Z in the joints' rows only),
            //   f_min <= f <= f_max, |dq| <= trust, s >= 0
            // (elastic: the slacks keep every subproblem feasible; mu, above the multipliers,
            // makes them vanish wherever the linearised equations can be met)
            let (rho, eps, mu) = (1e-6, 1e-9, 1e6);
            let nv = k + nc + 2 * neq;
            let p = csc(nv, nv, |i, j| {
                if i != j {
                    0.0
                } else if i < k {
                    rho
                } else {
                    eps
                }
            });
            let cost: Vec<f64> = (0..nv)
                .map(|i| {
                    if i < k {
                        0.0
                    } else if i < k + nc {
                        1.0 - eps * f[i - k]
                    } else {
                        mu
                    }
                })
                .collect();
            let upper = if f_max.is_some() { nc } else { 0 };
            let bound_rows = nc + upper + 2 * k + 2 * neq;
            let a = csc(neq + bound_rows, nv, |i, j| {
                if i < neq {
                    return if j < k {
                        jac[(i, j)]
                    } else if j < k + nc {
                        if i < n {
                            z[i][j - k]
                        } else {
                            0.0
                        }
                    } else if j == k + nc + i {
                        1.0
                    } else if j == k + nc + neq + i {
                        -1.0
                    } else {
                        0.0
                    };
                }
                // rows of the cone s >= 0 of Clarabel: b - A x >= 0
                let r = i - neq;
                if r < nc {
                    -f64::from(j == k + r) // f >= f_min
                } else if r < nc + upper {
                    f64::from(j == k + r - nc) // f <= f_max
                } else if r < nc + upper + 2 * k {
                    let t = r - nc - upper;
                    if t < k {
                        f64::from(j == t) // dq <= trust
                    } else {
                        -f64::from(j == t - k) // -dq <= trust
                    }
                } else {
                    -f64::from(j == k + nc + (r - nc - upper - 2 * k)) // s >= 0
                }
            });
            let mut b = Vec::with_capacity(neq + bound_rows);
            for i in 0..neq {
                // residual + J dq + Z f - Z f_k + s+ - s- = 0  ->  J dq + Z f + s+ - s- = Z f_k - residual
                let zf: f64 = if i < n { (0..nc).map(|j| z[i][j] * f[j]).sum() } else { 0.0 };
                b.push(zf - residual[i]);
            }
            b.extend(std::iter::repeat_n(-f_min, nc));
            if let Some(u) = f_max {
                b.extend(std::iter::repeat_n(*u, nc));
            }
            b.extend(std::iter::repeat_n(trust, 2 * k));
            b.extend(std::iter::repeat_n(0.0, 2 * neq));
            let cones = [ZeroConeT(neq), NonnegativeConeT(bound_rows)];
            let settings = DefaultSettingsBuilder::default()
                .verbose(false)
                .build()
                .map_err(|e| Error::numerical("equilibrium QP settings", e.to_string()))?;
            let mut solver = DefaultSolver::new(&p, &cost, &a, &b, &cones, settings)
                .map_err(|e| Error::numerical("equilibrium QP", format!("{e:?}")))?;
            solver.solve();
            if !matches!(solver.solution.status, SolverStatus::Solved | SolverStatus::AlmostSolved) {
                return Err(Error::numerical(
                    "equilibrium",
                    format!("the QP subproblem failed near q = {q:?} (status {:?})", solver.solution.status),
                ));
            }
            let x = &solver.solution.x;
            let step = x[..k].iter().fold(0.0f64, |s, v| s.max(v.abs()));
            for j in 0..k {
                q[first + j] += x[j];
            }
            let f_change = x[k..k + nc].iter().zip(&f).fold(0.0f64, |s, (a, b)| s.max((a - b).abs()));
            let slack = x[k + nc..].iter().fold(0.0f64, |s, v| s.max(v.abs()));
            // clamp the interior point's rounding into the bounds
            for (fj, xj) in f.iter_mut().zip(&x[k..k + nc]) {
                *fj = xj.max(f_min).min(f_max.unwrap_or(f64::INFINITY));
            }
            if q[nb..].iter().any(|a| a.abs() >= self.planar.alpha_limit) {
                return Err(Error::numerical("equilibrium", format!("left the joint range at q = {q:?}: the targets are out of reach")));
            }
            if step < 1e-11 && f_change < 1e-7 && slack > 1e-6 {
                // the linearised equations cannot be met within the bounds: the targets cannot be held
                return Err(Error::Infeasible {
                    reason: format!(
                        "no tensions in [{f_min}, {}] N hold the targets (the closest pose q = {q:?} leaves a residual)",
                        f_max.map_or("inf".to_string(), |u| u.to_string())
                    ),
                });
            }
            if step < 1e-11 && f_change < 1e-7 {
                let (_, residual) = self.statics_residual(&mut data, &q, &f, omega, targets)?;
                let worst = residual.iter().fold(0.0f64, |s, v| s.max(v.abs()));
                if worst < 1e-8 {
                    let base_torque = if nb == 1 {
                        // the base motor holds the base row: tau = d_psi (Z's base row is zero)
                        data.bias[0]
                    } else {
                        0.0
                    };
                    return Ok(SpatialEquilibrium { q, tensions: f, base_torque, residual: worst, iterations: iteration + 1 });
                }
            }
        }
        Err(Error::numerical("equilibrium", format!("no convergence in 100 iterations (q = {q:?}, f = {f:?})")))
    }

    /// A start that meets the targets (as the planar `targets_start`): Gauss-Newton on the
    /// targets from a few poses, the joints' angles kept equal inside each metamodule
    /// (alpha = T alpha_R, the degenerate robot's solution that the equilibrium approaches as
    /// the tensions grow, seed 001 §2.3) when the targets on the joints are as many as the
    /// metamodules, least-norm steps otherwise; the solution with the smallest largest angle.
    fn targets_start(&self, targets: &[(SpatialOutput, f64)], first: usize, omega: f64) -> Vec<f64> {
        use nalgebra::{DMatrix, DVector};
        let (nd, nb, n) = (self.n_dof(), self.base_dof(), self.n_joints());
        let on_joints = targets.len() - usize::from(first == 0 && nb == 1);
        let mm = self.planar.metamodules();
        let t_alpha = if mm.groups.len() == on_joints { mm.t } else { DMatrix::identity(n, n) };
        // q = T_full r: the free psi (if any) then alpha = T r_alpha
        let kr = t_alpha.ncols() + usize::from(first == 0);
        let t = DMatrix::from_fn(nd, kr, |i, j| match (i < nb, first == 0) {
            (true, true) => f64::from(j == 0),
            (true, false) => 0.0,
            (false, true) => {
                if j == 0 {
                    0.0
                } else {
                    t_alpha[(i - nb, j - 1)]
                }
            }
            (false, false) => t_alpha[(i - nb, j)],
        });
        let mut v = vec![0.0; nd];
        if nb == 1 {
            v[0] = omega;
        }
        let mut data = self.create_data();
        let starts: [fn(usize) -> f64; 4] = [|_| 0.0, |_| 0.3, |_| -0.3, |i| if i % 2 == 0 { 0.3 } else { -0.3 }];
        let mut best: Option<(f64, Vec<f64>)> = None;
        for start in starts {
            let mut r = DVector::from_fn(kr, |i, _| if first == 0 && i == 0 { 0.0 } else { start(i) });
            for _ in 0..100 {
                let q: Vec<f64> = (&t * &r).iter().copied().collect();
                if self.evaluate(&mut data, &q, &v).is_err() {
                    break;
                }
                let kinematics = OutputKinematics::new(self, &data, &q, &v);
                let mut jac = DMatrix::zeros(targets.len(), nd);
                let mut err = DVector::zeros(targets.len());
                for (k, (o, value)) in targets.iter().enumerate() {
                    let (y, row, _) = kinematics.of(*o);
                    err[k] = value - y;
                    for (j, x) in row.iter().enumerate() {
                        jac[(k, j)] = *x;
                    }
                }
                if err.amax() < 1e-10 {
                    let size = q[nb..].iter().fold(0.0f64, |m, a| m.max(a.abs()));
                    if size < self.planar.alpha_limit && best.as_ref().is_none_or(|b| size < b.0) {
                        best = Some((size, q));
                    }
                    break;
                }
                let Ok(step) = (&jac * &t).svd(true, true).solve(&err, 1e-10) else { break };
                let scale = (0.2 / step.amax().max(1e-300)).min(1.0);
                r += step * scale;
            }
        }
        best.map(|b| b.1).unwrap_or_else(|| {
            let mut q = vec![0.0; nd];
            if let Ok(rest) = self.relative_equilibrium(omega, 0.0, None) {
                q[nb..].copy_from_slice(&rest.alpha);
            }
            q
        })
    }

    /// (Z_alpha rows as a table, residual) at (q, f): [Z_alpha f - d_alpha(q, (omega, 0)); y - y*];
    /// `data` holds the evaluation at q afterwards.
    fn statics_residual(
        &self,
        data: &mut SpatialData,
        q: &[f64],
        f: &[f64],
        omega: f64,
        targets: &[(SpatialOutput, f64)],
    ) -> Result<(Vec<Vec<f64>>, Vec<f64>)> {
        let (nd, nb, n, nc) = (self.n_dof(), self.base_dof(), self.n_joints(), self.n_cables());
        let mut v = vec![0.0; nd];
        if nb == 1 {
            v[0] = omega;
        }
        self.evaluate(data, q, &v)?;
        let z: Vec<Vec<f64>> = (0..n).map(|i| (0..nc).map(|j| data.z[(nb + i, j)]).collect()).collect();
        let mut out: Vec<f64> = (0..n).map(|i| (0..nc).map(|j| z[i][j] * f[j]).sum::<f64>() - data.bias[nb + i]).collect();
        let kinematics = OutputKinematics::new(self, data, q, &v);
        for (o, target) in targets {
            out.push(kinematics.of(*o).0 - target);
        }
        Ok((z, out))
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    fn options(f_min: f64, f_max: Option<f64>) -> SpatialEquilibriumOptions {
        SpatialEquilibriumOptions { f_min, f_max, omega: 0.0, start: None }
    }

    /// The 4J3C robot on its base at psi = 0 is the planar robot: with targets on (xl, yl) its
    /// equilibrium with minimum tension is the planar one (redundancy 1: one cable at f_min).
    #[test]
    fn redundancy_one_is_the_planar_equilibrium() {
        let spatial = SpatialRobot::preset("4j3c-spatial").unwrap();
        let planar = crate::presets::load("4j3c-force").unwrap();
        let targets = [(SpatialOutput::LocalX, -0.19), (SpatialOutput::LocalY, 0.34)];
        let ours = spatial.equilibrium(&targets, &options(10.0, Some(92.3))).unwrap();
        let theirs = planar.equilibrium(&[crate::Target::X(-0.19), crate::Target::Y(0.34)], &crate::EquilibriumOptions::default()).unwrap();
        for (a, b) in ours.q[1..].iter().zip(&theirs.alpha) {
            assert!((a - b).abs() < 1e-7, "{:?} vs {:?}", ours.q, theirs.alpha);
        }
        for (a, b) in ours.tensions.iter().zip(&theirs.tensions) {
            assert!((a - b).abs() < 1e-5, "{:?} vs {:?}", ours.tensions, theirs.tensions);
        }
        assert!(ours.base_torque.abs() < 1e-9);
    }

    /// Redundancy 2 (the neck's 4 tendons, 2 targets): against brute force, every choice of two
    /// cables at f_min with the other tensions and the pose solved by Newton's method (central
    /// differences), the feasible one with the least total tension.
    #[test]
    fn redundancy_two_against_every_pair_at_f_min() {
        let robot = SpatialRobot::preset("neck-6j4c-spatial").unwrap();
        let targets = [(SpatialOutput::LocalX, 0.06), (SpatialOutput::LocalZ, -0.04)];
        let ours = robot.equilibrium(&targets, &options(10.0, None)).unwrap();
        let at_min = ours.tensions.iter().filter(|f| (*f - 10.0).abs() < 1e-6).count();
        assert!(at_min >= 2, "{:?}", ours.tensions);
        let mut best = f64::INFINITY;
        let mut data = robot.create_data();
        for a in 0..4 {
            for b in a + 1..4 {
                let free: Vec<usize> = (0..4).filter(|j| *j != a && *j != b).collect();
                // unknowns: alpha (6) and the two free tensions; start from our solution's neighbourhood
                let mut x: Vec<f64> = ours.q[1..].iter().map(|v| v * 0.9).collect();
                x.extend([40.0, 40.0]);
                let residual = |data: &mut SpatialData, x: &[f64]| {
                    let mut q = vec![0.0];
                    q.extend(&x[..6]);
                    let mut f = vec![10.0; 4];
                    f[free[0]] = x[6];
                    f[free[1]] = x[7];
                    robot.statics_residual(data, &q, &f, 0.0, &targets).unwrap().1
                };
                let mut converged = false;
                for _ in 0..50 {
                    let r = residual(&mut data, &x);
                    if r.iter().fold(0.0f64, |s, v| s.max(v.abs())) < 1e-10 {
                        converged = true;
                        break;
                    }
                    let mut jac = nalgebra::DMatrix::zeros(8, 8);
                    for j in 0..8 {
                        let h = 1e-7 * x[j].abs().max(1.0);
                        let (mut xp, mut xm) = (x.clone(), x.clone());
                        xp[j] += h;
                        xm[j] -= h;
                        let (rp, rm) = (residual(&mut data, &xp), residual(&mut data, &xm));
                        for i in 0..8 {
                            jac[(i, j)] = (rp[i] - rm[i]) / (2.0 * h);
                        }
                    }
                    let Some(step) = jac.lu().solve(&nalgebra::DVector::from_vec(r)) else { break };
                    for j in 0..8 {
                        x[j] -= step[j];
                    }
                }
                if converged && x[6] >= 10.0 - 1e-9 && x[7] >= 10.0 - 1e-9 && x[..6].iter().all(|a| a.abs() < 1.5) {
                    best = best.min(20.0 + x[6] + x[7]);
                }
            }
        }
        let total: f64 = ours.tensions.iter().sum();
        assert!((total - best).abs() < 1e-6, "ours {total} ({:?}), brute force {best}", ours.tensions);
    }

    #[test]
    fn bad_targets_are_refused() {
        let robot = SpatialRobot::preset("4j3c-spatial").unwrap();
        let twice = [(SpatialOutput::LocalX, 0.1), (SpatialOutput::LocalX, 0.1)];
        assert!(robot.equilibrium(&twice, &options(10.0, None)).unwrap_err().to_string().contains("twice"));
        let spin = SpatialEquilibriumOptions { omega: 2.0, ..options(10.0, None) };
        assert!(robot.equilibrium(&[(SpatialOutput::X, 0.1), (SpatialOutput::Y, 0.3), (SpatialOutput::Z, 0.0)], &spin).is_err());
        let far = [(SpatialOutput::LocalX, 2.0), (SpatialOutput::LocalY, 0.3)];
        assert!(robot.equilibrium(&far, &options(10.0, Some(92.3))).is_err());
    }
}
