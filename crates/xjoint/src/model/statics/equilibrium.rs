//! The static equilibrium with minimum tension (seed 001 Eqs. 2, 39; seed 000 Eqs. 29,
//! 52): its targets and options, Newton's method for each choice of the cable at f_min,
//! and the solver's reusable buffers (`EquilibriumSolver`, allocation-free warm starts).

use nalgebra::{DMatrix, DVector};

use super::stiffness::{static_residual_of, wrench};
use crate::error::{check_vector, Error, Result};
use crate::model::robot::Robot;
use crate::Interrupt;

/// One target of an equilibrium: an end-effector coordinate or a joint angle.
#[derive(Clone, Copy, Debug, PartialEq)]
pub enum Target {
    /// End-effector x coordinate in the base frame [m].
    X(f64),
    /// End-effector y coordinate in the base frame [m].
    Y(f64),
    /// End-effector orientation gamma [rad].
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
    /// Start tensions [N], one per cable; by default fitted to the start pose.
    pub start_tensions: Option<Vec<f64>>,
    /// The cable (0-based) to try first at f_min.
    pub start_min_cable: Option<usize>,
    /// Newton iterations per choice of the cable at f_min.
    pub max_iterations: usize,
    /// Tolerance on the torque residual [N m].
    pub tolerance: f64,
    /// Set from another thread to stop the solve (`Error::Interrupted`); its progress
    /// counts Newton iterations against n_cables x max_iterations.
    pub interrupt: Option<Interrupt>,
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
            interrupt: None,
        }
    }
}

/// A static equilibrium.
#[derive(Clone, Debug, PartialEq)]
pub struct Equilibrium {
    /// Joint angles [rad].
    pub alpha: Vec<f64>,
    /// Cable tensions [N], one per cable.
    pub tensions: Vec<f64>,
    /// The cable held at f_min.
    pub min_cable: usize,
    /// Largest absolute torque residual of d(alpha, 0) - Z f - J^T f_q [N m].
    pub residual: f64,
    /// Newton iterations (all choices of the cable at f_min tried included).
    pub iterations: usize,
    /// The most loaded cable when its tension exceeds the robot's motor limit `f_max`: the
    /// pose is an equilibrium of the model, but these motors cannot hold it. `None` when
    /// every tension is within `f_max` (or the robot states no `f_max`).
    pub over_f_max: Option<OverLimit>,
}

/// A cable whose tension exceeds the motors' limit.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct OverLimit {
    /// The cable (0-based).
    pub cable: usize,
    /// Its tension [N].
    pub tension: f64,
    /// The limit it exceeds [N].
    pub f_max: f64,
}

impl OverLimit {
    /// The most loaded of `tensions` when it is above `f_max`.
    pub fn of(tensions: &[f64], f_max: Option<f64>) -> Option<OverLimit> {
        let f_max = f_max?;
        let (cable, &tension) = tensions.iter().enumerate().max_by(|a, b| a.1.total_cmp(b.1))?;
        (tension > f_max).then_some(OverLimit { cable, tension, f_max })
    }
}

impl Robot {
    /// Static equilibrium with minimum tension for the given targets
    /// (seed 001 Eqs. 2, 39; seed 000 Eqs. 29, 52): unknowns alpha and f,
    /// equations d(alpha, 0) = Z f + J^T f_q, the targets, and one cable at
    /// f_min. Each choice of that cable is a square nonlinear system solved by
    /// Newton's method; the feasible one (every f >= f_min) of least norm is kept.
    pub fn equilibrium(&self, targets: &[Target], options: &EquilibriumOptions) -> Result<Equilibrium> {
        let mut solver = EquilibriumSolver::new(self);
        let solved = self.equilibrium_with(&mut self.create_data(), &mut solver, targets, options)?;
        Ok(Equilibrium {
            over_f_max: OverLimit::of(&solver.tensions, self.f_max()),
            alpha: solver.alpha,
            tensions: solver.tensions,
            min_cable: solved.min_cable,
            residual: solved.residual,
            iterations: solved.iterations,
        })
    }

    /// [`Robot::equilibrium`] on a caller's `Data` and solver buffers, which
    /// hold the equilibrium on success (`solver.alpha`, `solver.tensions`).
    /// Allocates nothing when it succeeds from a given start (the stability maps'
    /// many solves).
    pub(crate) fn equilibrium_with(
        &self,
        data: &mut crate::Data,
        sv: &mut EquilibriumSolver,
        targets: &[Target],
        options: &EquilibriumOptions,
    ) -> Result<SolvedEquilibrium> {
        let (n, nc) = (self.n_joints, self.n_cables());
        if sv.zero.len() != n || sv.zero_f.len() != nc {
            return Err(Error::input("equilibrium solver", "was made for another robot"));
        }
        if nc > n + 1 {
            return Err(Error::input(
                "robot",
                format!(
                    "{nc} cables on {n} joints: one cable at f_min leaves n_cables - 1 = {} targets for {n} joint angles, \
                     which over-determine them (with more than n + 1 cables the minimum-tension problem is a linear \
                     program in the internal tensions, not handled here)",
                    nc - 1
                ),
            ));
        }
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
        if !(options.tolerance > 0.0 && options.tolerance.is_finite()) {
            return Err(Error::input("tolerance", format!("must be finite and > 0, got {}", options.tolerance)));
        }
        if options.max_iterations == 0 {
            return Err(Error::input("max_iterations", "must be >= 1"));
        }
        let metamodules = if targets.iter().any(|t| matches!(t, Target::Reduced(..))) { Some(self.metamodules()) } else { None };
        sv.rows.clear();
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
            sv.rows.push(row);
        }
        let wr = wrench(options.f_ext.as_deref())?;
        match &options.start_alpha {
            Some(a) => {
                self.check_alpha(a)?;
                sv.start_alpha.copy_from_slice(a);
            }
            // the least-norm inverse kinematics of the targets from the straight pose
            None => sv.start_alpha.copy_from_slice(&self.targets_start(&sv.rows)),
        }
        match &options.start_tensions {
            Some(f) => {
                check_vector("start tensions", f, nc)?;
                sv.start_f.copy_from_slice(f);
            }
            None => sv.start_f.fill(options.f_min.max(1.0)),
        }
        // Try the warm-start cable first; the feasible choice is generically unique.
        sv.order.clear();
        let first = options.start_min_cable.filter(|c| *c < nc);
        sv.order.extend(first.into_iter().chain((0..nc).filter(|c| Some(*c) != first)));
        // (cable at f_min, residual, squared norm of the tensions) of the best feasible solution
        let mut best: Option<(usize, f64, f64)> = None;
        let mut iterations = 0;
        let mut attempts = Vec::new();
        if let Some(i) = &options.interrupt {
            i.begin((nc * options.max_iterations) as u64);
        }
        for k in 0..nc {
            let cable = sv.order[k];
            let outcome = self.newton_equilibrium(data, sv, cable, &wr, options);
            crate::interrupt::check(options.interrupt.as_ref(), "equilibrium")?;
            if let Some(i) = &options.interrupt {
                // the iterations this choice of cable did not need
                let end = ((k + 1) * options.max_iterations) as u64;
                i.advance(end.saturating_sub(i.progress().0));
            }
            match outcome {
                Ok((res, it)) => {
                    iterations += it;
                    let lowest = sv.f.iter().cloned().fold(f64::INFINITY, f64::min);
                    if lowest >= options.f_min - 1e-7 * (1.0 + options.f_min) {
                        let norm: f64 = sv.f.iter().map(|x| x * x).sum();
                        if best.is_none_or(|b| norm < b.2) {
                            best = Some((cable, res, norm));
                            sv.alpha.copy_from_slice(&sv.iterate_alpha);
                            sv.tensions.copy_from_slice(&sv.f);
                        }
                        if options.start_min_cable == Some(cable) {
                            break; // warm start confirmed
                        }
                    } else {
                        let (j, v) = sv.f.iter().enumerate().fold((0, f64::INFINITY), |m, (j, v)| if *v < m.1 { (j, *v) } else { m });
                        attempts
                            .push(format!("'{}' at f_min: cable '{}' would need {v:.3} N", self.cables[cable].name, self.cables[j].name));
                    }
                }
                Err((msg, it)) => {
                    iterations += it;
                    attempts.push(format!("'{}' at f_min: {msg}", self.cables[cable].name));
                }
            }
        }
        if let Some(i) = &options.interrupt {
            i.finish();
        }
        match best {
            Some((min_cable, residual, _)) => Ok(SolvedEquilibrium { min_cable, residual, iterations }),
            None => Err(Error::numerical(
                "equilibrium",
                format!("no equilibrium with every tension >= f_min = {} N for {:?}: {}", options.f_min, targets, attempts.join("; ")),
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
        let mut data = self.create_data();
        for start in starts {
            let reduced = DVector::from_fn(k, |i, _| start(i));
            if let Some(alpha) = self.solve_targets(&mut data, rows, &t, reduced) {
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
        data: &mut crate::Data,
        rows: &[(TargetRow, f64)],
        t: &DMatrix<f64>,
        mut reduced: DVector<f64>,
    ) -> Option<Vec<f64>> {
        let n = self.n_joints;
        let zero = vec![0.0; n];
        let mut alpha = (t * &reduced).as_slice().to_vec();
        for _ in 0..100 {
            self.evaluate(data, &alpha, &zero).ok()?;
            let m = rows.len();
            let mut jac = DMatrix::zeros(m, n);
            let mut err = DVector::zeros(m);
            for (k, (row, value)) in rows.iter().enumerate() {
                match row {
                    TargetRow::Ee(r) => {
                        for i in 0..n {
                            jac[(k, i)] = data.jacobian[(*r, i)];
                        }
                        err[k] = value - data.ee[*r];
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

    /// Newton's method on the square system of one choice of the cable at f_min,
    /// from the solver's start; the solution is left in `sv.iterate_alpha`, `sv.f`.
    /// Ok((torque residual, iterations)) or Err((reason, iterations)).
    fn newton_equilibrium(
        &self,
        data: &mut crate::Data,
        sv: &mut EquilibriumSolver,
        cable: usize,
        wr: &[f64; 3],
        options: &EquilibriumOptions,
    ) -> std::result::Result<(f64, usize), (String, usize)> {
        let (n, nc) = (self.n_joints, self.n_cables());
        let size = n + nc;
        let fail = |e: Error| e.to_string();
        sv.iterate_alpha.copy_from_slice(&sv.start_alpha);
        sv.f.copy_from_slice(&sv.start_f);
        sv.f[cable] = options.f_min;
        // the model at the start pose, evaluated once for the tension fit and the first residual
        self.evaluate_for_control(data, &sv.iterate_alpha, &sv.zero).map_err(|e| (fail(e), 0))?;
        if options.start_tensions.is_none() {
            static_residual_of(data, &sv.zero_f, wr, &mut sv.torques);
            // tensions that best balance the start pose with this cable at f_min: Z's other
            // columns and the torque they must balance
            let z = data.z.as_slice(); // column-major, n rows
            let system = |a: &mut DMatrix<f64>, b: &mut DVector<f64>| {
                for (k, j) in (0..nc).filter(|j| *j != cable).enumerate() {
                    a.column_mut(k).copy_from_slice(&z[j * n..(j + 1) * n]);
                }
                for i in 0..n {
                    b[i] = sv.torques[i] - z[i + cable * n] * options.f_min;
                }
            };
            system(&mut sv.fit_a, &mut sv.fit_b);
            // QR when those columns are independent (the usual case), else the SVD's least-norm fit
            let others = (0..nc).filter(|j| *j != cable).enumerate();
            if crate::math::least_squares_in_place(&mut sv.fit_a, &mut sv.fit_b) {
                for (k, j) in others {
                    sv.f[j] = sv.fit_b[k].max(options.f_min);
                }
            } else {
                system(&mut sv.fit_a, &mut sv.fit_b);
                if let Ok(x) = sv.fit_a.clone().svd(true, true).solve(&sv.fit_b, 1e-12) {
                    for (k, j) in others {
                        sv.f[j] = x[k].max(options.f_min);
                    }
                }
            }
        }
        static_residual_of(data, &sv.f, wr, &mut sv.torques);
        targets_and_cable(data, &sv.rows, cable, options.f_min, &sv.torques, &sv.iterate_alpha, &sv.f, &mut sv.residual);
        for it in 0..options.max_iterations {
            let torque_res = sv.residual.rows(0, n).amax();
            let other_res = sv.residual.rows(n, nc).amax();
            if torque_res < options.tolerance && other_res < 1e-12 {
                if let Some((i, a)) = sv.iterate_alpha.iter().enumerate().find(|(_, a)| a.abs() > self.alpha_limit) {
                    return Err((
                        format!("joint {i} at {:.1} deg, beyond the joint limit {:.1} deg", a.to_degrees(), self.alpha_limit.to_degrees()),
                        it,
                    ));
                }
                return Ok((torque_res, it));
            }
            // Jacobian [[K, -Z], [J_t, 0], [0, e_cable]]
            if let Some(i) = &options.interrupt {
                i.advance(1);
            }
            self.stiffness_into(&mut sv.stiffness, &sv.iterate_alpha, &sv.f, wr, options.interrupt.as_ref()).map_err(|e| (fail(e), it))?;
            let jac = &mut sv.jac;
            jac.fill(0.0);
            jac.view_mut((0, 0), (n, n)).copy_from(&sv.stiffness);
            for i in 0..n {
                for j in 0..nc {
                    jac[(i, n + j)] = -data.z[(i, j)];
                }
            }
            for (m, (row, _)) in sv.rows.iter().enumerate() {
                match row {
                    TargetRow::Ee(kk) => {
                        for i in 0..n {
                            jac[(n + m, i)] = data.jacobian[(*kk, i)];
                        }
                    }
                    TargetRow::Joint(i) => jac[(n + m, *i)] = 1.0,
                }
            }
            jac[(size - 1, n + cable)] = 1.0;
            sv.jac_work.copy_from(jac);
            for i in 0..size {
                sv.step[(i, 0)] = -sv.residual[i];
            }
            let solved = crate::math::solve_in_place(&mut sv.jac_work, &mut sv.step);
            if !(solved && crate::error::all_finite(sv.step.as_slice()) && sv.step.amax() < 1e8) {
                // singular Jacobian (e.g. dy/dalpha = 0 on a straight robot):
                // a Levenberg-Marquardt step instead
                let jt = sv.jac.transpose();
                let mut normal = &jt * &sv.jac;
                let mu = 1e-8 * (1.0 + normal.diagonal().amax());
                for i in 0..size {
                    normal[(i, i)] += mu;
                }
                match normal.cholesky() {
                    Some(ch) => sv.step.column_mut(0).copy_from(&ch.solve(&(-(&jt * &sv.residual)))),
                    None => return Err(("singular Newton system (target at a singularity or unreachable)".into(), it)),
                }
            }
            // damped step: joint steps of at most 0.3 rad, backtracking on the merit
            let alpha_step = sv.step.rows(0, n).amax();
            let mut t = if alpha_step > 0.3 { 0.3 / alpha_step } else { 1.0 };
            let m0 = sv.residual.norm_squared();
            let mut accepted = false;
            // 10 halvings: a step shorter than 1e-3 of Newton's is a stall
            for _ in 0..10 {
                for i in 0..n {
                    sv.trial_alpha[i] = sv.iterate_alpha[i] + t * sv.step[(i, 0)];
                }
                for j in 0..nc {
                    sv.trial_f[j] = sv.f[j] + t * sv.step[(n + j, 0)];
                }
                if self.static_residual_into(data, &sv.trial_alpha, &sv.trial_f, wr, &sv.zero, &mut sv.torques).is_ok() {
                    targets_and_cable(
                        data,
                        &sv.rows,
                        cable,
                        options.f_min,
                        &sv.torques,
                        &sv.trial_alpha,
                        &sv.trial_f,
                        &mut sv.trial_residual,
                    );
                    let merit = sv.trial_residual.norm_squared();
                    if merit < (1.0 - 1e-4 * t) * m0 || merit < 1e-28 {
                        std::mem::swap(&mut sv.iterate_alpha, &mut sv.trial_alpha);
                        std::mem::swap(&mut sv.f, &mut sv.trial_f);
                        std::mem::swap(&mut sv.residual, &mut sv.trial_residual);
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
        let res = sv.residual.rows(0, n).amax();
        if res < options.tolerance * 1e3 && sv.residual.rows(n, nc).amax() < 1e-9 {
            return Ok((res, options.max_iterations));
        }
        Err((format!("no convergence (residual {res:.3e} N m)"), options.max_iterations))
    }
}

/// The equilibrium equations' residual: the torques, the targets and the cable at f_min.
#[allow(clippy::too_many_arguments)]
fn targets_and_cable(
    data: &crate::Data,
    rows: &[(TargetRow, f64)],
    cable: usize,
    f_min: f64,
    torques: &[f64],
    alpha: &[f64],
    f: &[f64],
    out: &mut DVector<f64>,
) {
    let n = torques.len();
    out.rows_mut(0, n).copy_from_slice(torques);
    for (m, (row, value)) in rows.iter().enumerate() {
        out[n + m] = match row {
            TargetRow::Ee(k) => data.ee[*k] - value,
            TargetRow::Joint(i) => alpha[*i] - value,
        };
    }
    let last = out.len() - 1;
    out[last] = f[cable] - f_min;
}

/// The result of [`Robot::equilibrium_with`]; the angles and tensions are in the solver.
#[derive(Clone, Copy, Debug, PartialEq)]
pub(crate) struct SolvedEquilibrium {
    pub(crate) min_cable: usize,
    pub(crate) residual: f64,
    pub(crate) iterations: usize,
}

/// Buffers of the equilibrium solver for one robot, reused from one solve to
/// the next (a stability map solves one equilibrium per grid point).
#[derive(Clone, Debug)]
pub(crate) struct EquilibriumSolver {
    /// The equilibrium of the last successful solve.
    pub(crate) alpha: Vec<f64>,
    pub(crate) tensions: Vec<f64>,
    rows: Vec<(TargetRow, f64)>,
    order: Vec<usize>,
    start_alpha: Vec<f64>,
    start_f: Vec<f64>,
    /// Newton's iterate and trial point
    iterate_alpha: Vec<f64>,
    f: Vec<f64>,
    trial_alpha: Vec<f64>,
    trial_f: Vec<f64>,
    torques: Vec<f64>,
    residual: DVector<f64>,
    trial_residual: DVector<f64>,
    jac: DMatrix<f64>,
    jac_work: DMatrix<f64>,
    step: DMatrix<f64>,
    stiffness: DMatrix<f64>,
    fit_a: DMatrix<f64>,
    fit_b: DVector<f64>,
    zero: Vec<f64>,
    zero_f: Vec<f64>,
}

impl EquilibriumSolver {
    pub(crate) fn new(robot: &Robot) -> Self {
        let (n, nc) = (robot.n_joints(), robot.n_cables());
        let size = n + nc;
        EquilibriumSolver {
            alpha: vec![0.0; n],
            tensions: vec![0.0; nc],
            rows: Vec::with_capacity(nc),
            order: Vec::with_capacity(nc),
            start_alpha: vec![0.0; n],
            start_f: vec![0.0; nc],
            iterate_alpha: vec![0.0; n],
            f: vec![0.0; nc],
            trial_alpha: vec![0.0; n],
            trial_f: vec![0.0; nc],
            torques: vec![0.0; n],
            residual: DVector::zeros(size),
            trial_residual: DVector::zeros(size),
            jac: DMatrix::zeros(size, size),
            jac_work: DMatrix::zeros(size, size),
            step: DMatrix::zeros(size, 1),
            stiffness: DMatrix::zeros(n, n),
            fit_a: DMatrix::zeros(n, nc.saturating_sub(1)),
            fit_b: DVector::zeros(n),
            zero: vec![0.0; n],
            zero_f: vec![0.0; nc],
        }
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

    /// A warm-started equilibrium on reused buffers allocates nothing (the maps
    /// solve one per grid point), and gives the allocating solver's answer.
    #[test]
    fn warm_started_equilibrium_on_buffers_does_not_allocate() {
        let robot = crate::model::presets::load("3j3c-degenerate").unwrap();
        assert_eq!(robot.gravity, [0.0, 0.0], "gravity's hyper-dual Hessian allocates: pick a robot without");
        let options = EquilibriumOptions { f_min: 10.0, ..Default::default() };
        let groups = robot.metamodules().groups;
        let targets = [Target::Joint(groups[0][0], 0.3), Target::Joint(groups[1][0], -0.2)];
        let reference = robot.equilibrium(&targets, &options).unwrap();
        let mut data = robot.create_data();
        let mut solver = EquilibriumSolver::new(&robot);
        let moved: Vec<f64> = reference.alpha.iter().map(|a| a + 0.01).collect();
        let warm = EquilibriumOptions { start_alpha: Some(moved), start_min_cable: Some(reference.min_cable), ..options };
        robot.equilibrium_with(&mut data, &mut solver, &targets, &warm).unwrap(); // first use sizes the buffers
        let before = crate::allocation_count::allocations();
        let solved = robot.equilibrium_with(&mut data, &mut solver, &targets, &warm).unwrap();
        assert_eq!(crate::allocation_count::allocations() - before, 0, "allocations in a warm-started solve");
        assert_eq!(solved.min_cable, reference.min_cable);
        for (a, b) in solver.alpha.iter().zip(&reference.alpha).chain(solver.tensions.iter().zip(&reference.tensions)) {
            assert!((a - b).abs() < 1e-9 * (1.0 + b.abs()), "{a} vs {b}");
        }
    }

    /// More cables than joints + 1: a clear error, not a panic.
    #[test]
    fn equilibrium_of_a_robot_with_more_than_n_plus_one_cables_is_a_clear_error() {
        let base = crate::model::presets::load("2j2c").unwrap();
        let mut spec = base.spec().clone();
        for (k, route) in [["left", "right"], ["right", "left"]].iter().enumerate() {
            let mut cable = spec.cables[0].clone();
            cable.name = format!("extra {k}");
            cable.color = None;
            cable.route = route.iter().map(|w| w.to_string()).collect();
            cable.attach_joint = None;
            spec.cables.push(cable);
        }
        let robot = Robot::from_spec(spec).unwrap();
        assert_eq!((robot.n_joints(), robot.n_cables()), (2, 4));
        let targets = [Target::Joint(0, 0.1), Target::Joint(1, -0.1), Target::X(0.0)];
        let message = robot.equilibrium(&targets, &EquilibriumOptions::default()).unwrap_err().to_string();
        assert!(message.contains("4 cables on 2 joints"), "{message}");
    }
}
