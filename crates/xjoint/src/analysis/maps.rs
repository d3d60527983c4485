//! Stability maps (seed 001 §3.3, §4.3; seed 000 Fig. 8): over a grid of
//! reduced angles, the equilibrium with minimum tension (alpha = T alpha_R
//! for degenerate robots; otherwise the first joint of each metamodule fixed
//! and the others from the statics, seed 001 Eq. 39, seed 000 Eq. 52), then
//! the closed-loop linearisation (closed form for task CTC / PCTC, else
//! [`crate::analysis::linearize`] on the controller itself) and its largest
//! real pole, with a [`PointStatus`] saying why a point is not a result.
//! Parallel over rows of the grid, warm-started along each row, with an
//! optional progress bar on stderr; an adaptive map ([`MapOptions::refine`])
//! warm-starts each point from the nearest equilibrium of an earlier round.

use std::io::Write;
use std::sync::atomic::{AtomicBool, AtomicUsize, Ordering};
use std::time::Duration;

use crate::analysis::poles::max_real_in_place;
use crate::analysis::task_law::controller_tensions_at_rest;
use crate::control::{Controller, Measurement, Reference};
use crate::error::{Error, Result};
use crate::model::robot::Robot;
use crate::model::statics::{EquilibriumOptions, Target};
use crate::model::Outputs;

/// Settings of a map.
#[derive(Clone, Debug, PartialEq)]
pub struct MapOptions {
    /// Lowest tension of the equilibria [N].
    pub f_min: f64,
    /// Worker threads (0: one per available core).
    pub threads: usize,
    /// Draw a progress bar on stderr.
    pub progress: bool,
    /// Relative step of the central differences.
    pub eps: f64,
    /// Poles at 0 that belong to the setting (cobot mode: one per coordinate),
    /// left out of the largest real part.
    pub structural_zeros: usize,
    /// Task-space CTC / PCTC: the closed-form linearisation
    /// ([`crate::analysis::linearize_task_law`], checked against the
    /// differenced controller in the tests) instead of central differences.
    pub closed_form: bool,
    /// Set from another thread to stop the map between rows (the result is then `Error::Interrupted`).
    pub interrupt: Option<crate::Interrupt>,
    /// Newton iterations of each equilibrium solve (per choice of the cable at
    /// f_min): warm-started solves converge in a few; where no taut
    /// equilibrium exists, a low cap keeps the map fast.
    pub max_iterations: usize,
    /// Adaptive refinement ([`crate::analysis::refine`]): `Some(step)` evaluates a coarse
    /// grid of every `step`-th point (step >= 2) and refines only the cells whose points
    /// disagree (status, stable or not); `None`: every grid point.
    pub refine: Option<usize>,
}

impl Default for MapOptions {
    fn default() -> Self {
        MapOptions {
            f_min: 10.0,
            threads: 0,
            progress: false,
            eps: 1e-6,
            structural_zeros: 0,
            closed_form: true,
            interrupt: None,
            max_iterations: 15,
            refine: None,
        }
    }
}

/// Why a grid point is, or is not, a stability result.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
#[repr(u8)]
pub enum PointStatus {
    /// A stability result: `max_real` holds the largest real part of the poles.
    Ok = 0,
    /// No equilibrium with every tension >= f_min (or the solver did not reach one).
    NoEquilibrium = 1,
    /// The controlled coordinates are singular there (J_q of rank < its rows).
    Singular = 2,
    /// The controller cannot hold the equilibrium: its tension distribution
    /// fails (a null vector of mixed signs) or returns other tensions.
    ControllerCannotHold = 3,
    /// The linearisation or the eigenvalues failed numerically.
    Numerical = 4,
}

impl PointStatus {
    /// Every status, in the order of their codes.
    pub const ALL: [PointStatus; 5] =
        [PointStatus::Ok, PointStatus::NoEquilibrium, PointStatus::Singular, PointStatus::ControllerCannotHold, PointStatus::Numerical];

    /// A short name of the status (the Python API's `STATUS_NAMES`).
    pub fn name(self) -> &'static str {
        match self {
            PointStatus::Ok => "ok",
            PointStatus::NoEquilibrium => "no equilibrium",
            PointStatus::Singular => "singular coordinates",
            PointStatus::ControllerCannotHold => "controller cannot hold",
            PointStatus::Numerical => "numerical failure",
        }
    }

    /// The status of a failed controller call: its tension distribution infeasible, or else numerical.
    fn of_controller(e: &Error) -> Self {
        match e {
            Error::Infeasible { .. } | Error::Input { .. } => PointStatus::ControllerCannotHold,
            _ => PointStatus::Numerical,
        }
    }
}

/// A map over the grid, row-major (the last axis fastest).
#[derive(Clone, Debug, PartialEq)]
pub struct StabilityMap {
    /// Number of grid points along each axis (one axis per metamodule).
    pub shape: Vec<usize>,
    /// Largest real part of the closed-loop poles; NaN where not feasible.
    pub max_real: Vec<f64>,
    /// False where no equilibrium with tensions >= f_min exists, the
    /// controlled coordinates are singular (J_q of rank < its rows) or the
    /// controller fails there: those points are not stability results
    /// (`status` says which).
    pub feasible: Vec<bool>,
    /// det(J_c), J_c = J_q T (seed 001 §4.3.2), for the singularity curve,
    /// at alpha = T alpha_R: exact for degenerate robots (q' = J_c alpha_R'),
    /// the degenerate-model proxy for the others.
    pub det_jc: Vec<f64>,
    /// Equilibrium joint angles at each point (NaN where not feasible), n per point.
    pub alpha: Vec<f64>,
    /// Why each point is or is not feasible (`feasible` is `status == Ok`).
    pub status: Vec<PointStatus>,
    /// True at the points evaluated; false at those an adaptive map
    /// ([`MapOptions::refine`]) filled from the agreeing corners of their cell
    /// (their status; `max_real`, `det_jc` and `alpha` interpolated).
    pub evaluated: Vec<bool>,
}

impl StabilityMap {
    /// Share of the feasible points that are unstable (largest real part > -1e-9).
    pub fn unstable_share(&self) -> f64 {
        let (mut total, mut unstable) = (0usize, 0usize);
        for (ok, v) in self.feasible.iter().zip(&self.max_real) {
            if *ok {
                total += 1;
                unstable += usize::from(*v > -1e-9);
            }
        }
        unstable as f64 / total as f64
    }
}

/// One grid point: equilibrium (warm-started), det(J_c), linearisation.
struct PointSolver<'a> {
    robot: &'a Robot,
    ctrl: Box<dyn Controller + Send + Sync>,
    outputs: Outputs,
    t: nalgebra::DMatrix<f64>,
    options: &'a MapOptions,
    data: crate::Data,
    /// The equilibrium solver's buffers and options (its start angles rewritten at each point).
    eq: crate::model::statics::EquilibriumSolver,
    eq_options: EquilibriumOptions,
    targets: Vec<Target>,
    /// alpha = T alpha_R at the point
    start: Vec<f64>,
    /// When `warm`, the solver holds the last equilibrium of this row (its
    /// angles, `eq.alpha`), with its cable at f_min and reduced angles here.
    warm: bool,
    warm_cable: usize,
    warm_reduced: Vec<f64>,
    /// Real and imaginary parts of the closed-loop poles.
    re: Vec<f64>,
    im: Vec<f64>,
    /// The closed-form linearisation's buffers, when it applies.
    linearizer: Option<crate::analysis::task_law::TaskLawLinearizer>,
    /// J_q and J_c = J_q T with their scratch
    jq: nalgebra::DMatrix<f64>,
    jc: nalgebra::DMatrix<f64>,
    scratch: nalgebra::DMatrix<f64>,
    /// the controlled coordinates at the point, and zeros (joint velocity, reference rates, controller state)
    q: Vec<f64>,
    zeros: Vec<f64>,
    /// the controller's designed poles, as first shifts of the QR iteration
    shifts: Vec<(f64, f64)>,
    /// the first joint of each metamodule
    first_joints: Vec<usize>,
}

impl<'a> PointSolver<'a> {
    /// A solver of one worker: its own copy of the controller, data and buffers.
    fn new(robot: &'a Robot, ctrl: &dyn Controller, outputs: Outputs, options: &'a MapOptions) -> Self {
        let meta = robot.metamodules();
        let n = robot.n_joints();
        let linearizer = match ctrl.task_law() {
            Some((law, own, gains)) if options.closed_form && options.structural_zeros == 0 => {
                crate::analysis::task_law::TaskLawLinearizer::new(robot, law, own, gains).ok()
            }
            _ => None,
        };
        let m = outputs.len();
        PointSolver {
            robot,
            ctrl: ctrl.boxed_clone(),
            outputs,
            t: meta.t.clone(),
            options,
            data: robot.create_data(),
            eq: crate::model::statics::EquilibriumSolver::new(robot),
            eq_options: EquilibriumOptions {
                f_min: options.f_min,
                max_iterations: options.max_iterations,
                start_alpha: Some(vec![0.0; n]),
                ..Default::default()
            },
            targets: vec![Target::Joint(0, 0.0); meta.groups.len()],
            start: vec![0.0; n],
            warm: false,
            warm_cable: 0,
            warm_reduced: vec![0.0; meta.groups.len()],
            re: vec![0.0; 2 * n + m + ctrl.n_state()],
            im: vec![0.0; 2 * n + m + ctrl.n_state()],
            linearizer,
            jq: nalgebra::DMatrix::zeros(m, n),
            jc: nalgebra::DMatrix::zeros(m, meta.t.ncols()),
            scratch: nalgebra::DMatrix::zeros(m, n),
            q: vec![0.0; m],
            zeros: vec![0.0; (2 * n + m).max(ctrl.n_state())],
            first_joints: meta.groups.iter().map(|g| g[0]).collect(),
            shifts: ctrl.task_law().map(|(_, _, gains)| crate::analysis::poles::designed_shifts(gains)).unwrap_or_default(),
        }
    }
}

impl PointSolver<'_> {
    /// (status, max real part, det J_c); the equilibrium angles into `alpha_out` (NaN without one).
    /// Allocates nothing when the warm-started equilibrium succeeds.
    fn solve(&mut self, reduced: &[f64], alpha_out: &mut [f64]) -> (PointStatus, f64, f64) {
        let n = self.robot.n_joints();
        for i in 0..n {
            self.start[i] = (0..reduced.len()).map(|g| self.t[(i, g)] * reduced[g]).sum();
        }
        // reduced angle g is the first joint of metamodule g (Target::Reduced), given directly
        for ((target, &v), &j) in self.targets.iter_mut().zip(reduced).zip(&self.first_joints) {
            *target = Target::Joint(j, v);
        }
        let start_alpha = self.eq_options.start_alpha.as_mut().expect("set at construction");
        if self.warm {
            // predictor: the previous equilibrium moved by T times the step of the reduced angles
            // (exact for a degenerate robot); the tensions from a least-squares fit at that pose
            for (i, a) in start_alpha.iter_mut().enumerate() {
                *a = self.eq.alpha[i] + (0..reduced.len()).map(|g| self.t[(i, g)] * (reduced[g] - self.warm_reduced[g])).sum::<f64>();
            }
            self.eq_options.start_min_cable = Some(self.warm_cable);
        } else {
            start_alpha.copy_from_slice(&self.start);
            self.eq_options.start_min_cable = None;
        }
        let solved = match self.robot.equilibrium_with(&mut self.data, &mut self.eq, &self.targets, &self.eq_options) {
            Ok(e) => Ok(e),
            Err(_) if self.warm => {
                // a failed warm start is retried from alpha = T alpha_R
                self.eq_options.start_alpha.as_mut().expect("set at construction").copy_from_slice(&self.start);
                self.eq_options.start_min_cable = None;
                self.robot.equilibrium_with(&mut self.data, &mut self.eq, &self.targets, &self.eq_options)
            }
            Err(e) => Err(e),
        };
        let Ok(solved) = solved else {
            self.warm = false;
            alpha_out.fill(f64::NAN);
            let det_jc = self.det_jc();
            return (PointStatus::NoEquilibrium, f64::NAN, det_jc);
        };
        let result = self.linearised_max_real(solved.min_cable);
        let det_jc = self.det_jc();
        self.warm = true;
        self.warm_cable = solved.min_cable;
        self.warm_reduced.copy_from_slice(reduced);
        alpha_out.copy_from_slice(&self.eq.alpha);
        match result {
            Ok(v) if v.is_finite() => (PointStatus::Ok, v, det_jc),
            Ok(_) => (PointStatus::Numerical, f64::NAN, det_jc),
            Err(status) => (status, f64::NAN, det_jc),
        }
    }

    /// det(J_c) at alpha = T alpha_R, from the evaluation in `Data` when it is
    /// there already (to 1e-12 rad: the equilibrium of a degenerate robot).
    fn det_jc(&mut self) -> f64 {
        let alpha = self.start.as_slice();
        if !self.data.holds_configuration_near(alpha, 1e-12)
            && self.robot.evaluate_for_control(&mut self.data, alpha, &self.zeros[..self.robot.n_joints()]).is_err()
        {
            return f64::NAN;
        }
        let (rows, n) = (self.outputs.rows(), self.robot.n_joints());
        if rows.len() != self.t.ncols() {
            return f64::NAN;
        }
        for r in 0..rows.len() {
            for g in 0..self.t.ncols() {
                self.jc[(r, g)] = (0..n).map(|i| self.data.jacobian[(rows[r], i)] * self.t[(i, g)]).sum::<f64>();
            }
        }
        crate::math::determinant_in_place(&mut self.jc)
    }

    /// At a singularity of the controlled coordinates (J_q of rank < its rows)
    /// the laws (J^+, (J M^-1 Z)^+) are undefined.
    fn is_regular(jq: &nalgebra::DMatrix<f64>, scratch: &mut nalgebra::DMatrix<f64>) -> bool {
        // on J_q itself: through J_q J_q^T, rounding (1e-16 of the largest eigenvalue) would
        // hide the test's 1e-18
        let (lo, hi) = crate::math::singular_value_range(jq, scratch);
        lo > 1e-9 * hi
    }

    /// The largest real part at the solver's equilibrium, its cable `min_cable` at f_min.
    fn linearised_max_real(&mut self, min_cable: usize) -> std::result::Result<f64, PointStatus> {
        let (alpha, tensions) = (self.eq.alpha.as_slice(), self.eq.tensions.as_slice());
        let n = self.robot.n_joints();
        let numerical = |_: Error| PointStatus::Numerical;
        // the equilibrium solver's last evaluation when it is at eq.alpha
        if !self.data.holds_configuration(alpha) {
            self.robot.evaluate_for_control(&mut self.data, alpha, &self.zeros[..n]).map_err(numerical)?;
        }
        let rows = self.outputs.rows();
        for (r, &row) in rows.iter().enumerate() {
            for j in 0..n {
                self.jq[(r, j)] = self.data.jacobian[(row, j)];
            }
            self.q[r] = self.data.ee[row];
        }
        if !Self::is_regular(&self.jq, &mut self.scratch) {
            return Err(PointStatus::Singular);
        }
        let m = rows.len();
        if let Some(lin) = &mut self.linearizer {
            // the closed form at the model equilibrium, its cable at f_min held
            lin.compute(self.robot, &mut self.data, alpha, tensions, min_cable).map_err(numerical)?;
            // the controller must hold the equilibrium (with the same cable at f_min); of
            // the same robot, it takes the evaluation at alpha (at rest) that `compute` left
            self.ctrl.adopt_evaluation(&self.data);
            let state = &self.zeros[..self.ctrl.n_state()];
            let cable =
                controller_tensions_at_rest(self.ctrl.as_mut(), alpha, tensions, &self.q, &self.zeros[..m], state, &self.zeros[..n])
                    .map_err(|e| PointStatus::of_controller(&e))?;
            if cable != min_cable {
                lin.compute(self.robot, &mut self.data, alpha, tensions, cable).map_err(numerical)?;
            }
            return lin.max_real_part(&mut self.re, &mut self.im, &self.shifts).map_err(numerical);
        }
        let r = Reference { q: &self.q, q_dot: &self.zeros[..m], q_ddot: &self.zeros[..m], force: None };
        let mut state0 = vec![0.0; self.ctrl.n_state()];
        let meas = Measurement { alpha, alpha_dot: &self.zeros[..n], f_ext: None };
        self.ctrl.rest_state(&meas, &mut state0).map_err(|e| PointStatus::of_controller(&e))?;
        let mut a = crate::analysis::linearize(self.robot, self.ctrl.as_mut(), alpha, &state0, &r, None, self.options.eps)
            .map_err(|e| PointStatus::of_controller(&e))?;
        max_real_in_place(&mut a, self.options.structural_zeros, &mut self.re, &mut self.im, &self.shifts).map_err(numerical)
    }
}

/// The stability map of `ctrl` (a task-space law on `outputs`) over the grid
/// of reduced angles `axes` (one axis per metamodule, radians).
pub fn reduced_angle_map(
    robot: &Robot,
    ctrl: &dyn Controller,
    outputs: Outputs,
    axes: &[Vec<f64>],
    options: &MapOptions,
) -> Result<StabilityMap> {
    crate::control::check_controller_robot(ctrl, robot)?;
    let meta = robot.metamodules();
    if axes.len() != meta.groups.len() {
        return Err(Error::input("axes", format!("the robot has {} metamodules, got {} axes", meta.groups.len(), axes.len())));
    }
    if let Some(k) = axes.iter().position(|a| a.is_empty() || a.iter().any(|v| !v.is_finite())) {
        return Err(Error::input("axes", format!("axis {k} must be a non-empty list of finite angles")));
    }
    if !(options.f_min.is_finite() && options.f_min >= 0.0) {
        return Err(Error::input("f_min", format!("must be finite and >= 0, got {}", options.f_min)));
    }
    if !(options.eps > 0.0 && options.eps.is_finite()) {
        return Err(Error::input("eps", format!("must be > 0, got {}", options.eps)));
    }
    if let Some((_, own, _)) = ctrl.task_law() {
        if own != outputs {
            return Err(Error::input("outputs", "must be the controller's own controlled coordinates"));
        }
    }
    let shape: Vec<usize> = axes.iter().map(Vec::len).collect();
    if let Some(step) = options.refine {
        return refined_map(robot, ctrl, outputs, axes, options, step, shape);
    }
    let total: usize = shape.iter().product();
    let row_len = *shape.last().unwrap_or(&1);
    let n_rows = total / row_len;
    let n = robot.n_joints();
    let threads = match options.threads {
        0 => std::thread::available_parallelism().map_or(1, |c| c.get()),
        t => t,
    }
    .min(n_rows)
    .max(1);
    let done = AtomicUsize::new(0);
    if let Some(i) = &options.interrupt {
        i.begin(total as u64);
    }
    let finished = AtomicBool::new(false);
    let next_row = AtomicUsize::new(0);
    type Row = (usize, RowResults);
    let mut rows: Vec<Row> = std::thread::scope(|scope| {
        let workers: Vec<_> = (0..threads)
            .map(|_| {
                let mut solver = PointSolver::new(robot, ctrl, outputs, options);
                let (done, next_row, shape) = (&done, &next_row, &shape);
                scope.spawn(move || {
                    let mut mine = Vec::new();
                    loop {
                        let row = next_row.fetch_add(1, Ordering::Relaxed);
                        if row >= n_rows || crate::interrupt::requested(&options.interrupt) {
                            return mine;
                        }
                        solver.warm = false;
                        let mut results = RowResults {
                            status: Vec::with_capacity(row_len),
                            max_real: Vec::with_capacity(row_len),
                            det_jc: Vec::with_capacity(row_len),
                            alpha: vec![0.0; row_len * n],
                        };
                        let mut reduced = vec![0.0; axes.len()];
                        for (j, alpha) in results.alpha.chunks_exact_mut(n).enumerate() {
                            grid_point(axes, shape, row * row_len + j, &mut reduced);
                            let (status, v, det) = solver.solve(&reduced, alpha);
                            results.status.push(status);
                            results.max_real.push(v);
                            results.det_jc.push(det);
                            done.fetch_add(1, Ordering::Relaxed);
                            if let Some(i) = &options.interrupt {
                                i.advance(1);
                            }
                        }
                        mine.push((row, results));
                    }
                })
            })
            .collect();
        if options.progress {
            let (done, finished) = (&done, &finished);
            scope.spawn(move || progress_bar(done, finished, total));
        }
        let mut all = Vec::with_capacity(n_rows);
        let mut failed = false;
        for w in workers {
            match w.join() {
                Ok(part) => all.extend(part),
                Err(_) => failed = true, // a bug: reported below, and the progress bar still ends
            }
        }
        finished.store(true, Ordering::Relaxed);
        if failed {
            None
        } else {
            Some(all)
        }
    })
    .ok_or_else(|| Error::numerical("stability map", "a worker thread failed (a bug: please report it)"))?;
    if crate::interrupt::requested(&options.interrupt) {
        return Err(Error::Interrupted { what: "stability map".into() });
    }
    rows.sort_by_key(|(row, _)| *row);
    let mut map = StabilityMap {
        shape,
        max_real: Vec::with_capacity(total),
        feasible: Vec::with_capacity(total),
        det_jc: Vec::with_capacity(total),
        alpha: Vec::with_capacity(total * n),
        status: Vec::with_capacity(total),
        evaluated: vec![true; total],
    };
    for (_, results) in rows {
        map.feasible.extend(results.status.iter().map(|s| *s == PointStatus::Ok));
        map.status.extend(results.status);
        map.max_real.extend(results.max_real);
        map.det_jc.extend(results.det_jc);
        map.alpha.extend(results.alpha);
    }
    Ok(map)
}

/// The class of a point for the adaptive refinement: its status, and for a result stable or not
/// (the threshold of [`StabilityMap::unstable_share`]).
fn point_class(status: PointStatus, max_real: f64) -> u8 {
    2 * status as u8 + u8::from(status == PointStatus::Ok && max_real > -1e-9)
}

/// A point's results: status, largest real part, det J_c, equilibrium angles, and the cable
/// at f_min of its equilibrium (None without one).
type PointResults = (PointStatus, f64, f64, Vec<f64>, Option<usize>);

/// The adaptive map ([`MapOptions::refine`]): the points of each round of the refinement
/// solved in parallel, each warm-started from the nearest point with an equilibrium of an
/// earlier round (complete before this round starts, so that a point's start does not depend
/// on the threads' scheduling) as the full grid's rows are, and from alpha = T alpha_R when
/// there is none or the warm start fails; the points not evaluated filled from their cell.
fn refined_map(
    robot: &Robot,
    ctrl: &dyn Controller,
    outputs: Outputs,
    axes: &[Vec<f64>],
    options: &MapOptions,
    step: usize,
    shape: Vec<usize>,
) -> Result<StabilityMap> {
    crate::analysis::refine::check_step(step)?;
    let total: usize = shape.iter().product();
    let n = robot.n_joints();
    let threads = match options.threads {
        0 => std::thread::available_parallelism().map_or(1, |c| c.get()),
        t => t,
    }
    .max(1);
    let mut solvers: Vec<PointSolver> = (0..threads).map(|_| PointSolver::new(robot, ctrl, outputs, options)).collect();
    let mut map = StabilityMap {
        shape: shape.clone(),
        max_real: vec![f64::NAN; total],
        feasible: Vec::new(),
        det_jc: vec![f64::NAN; total],
        alpha: vec![f64::NAN; total * n],
        status: vec![PointStatus::Numerical; total],
        evaluated: Vec::new(),
    };
    if let Some(i) = &options.interrupt {
        i.begin(total as u64);
    }
    // the cable at f_min of each point's equilibrium, once its round is done (the warm starts' sources)
    let mut min_cable: Vec<Option<usize>> = vec![None; total];
    let refinement = crate::analysis::refine::refine(&shape, step, |batch| {
        // a warm start within the coarse step: the coarse grid's points start cold
        let starts: Vec<Option<usize>> =
            batch.iter().map(|&p| crate::analysis::refine::nearest(&shape, p, step, |q| min_cable[q].is_some())).collect();
        let results = solve_points(&mut solvers, axes, &shape, batch, &starts, (&map.alpha, &min_cable), options)?;
        let mut classes = Vec::with_capacity(batch.len());
        for (&p, (status, v, det, alpha, cable)) in batch.iter().zip(results) {
            (map.status[p], map.max_real[p], map.det_jc[p]) = (status, v, det);
            map.alpha[p * n..(p + 1) * n].copy_from_slice(&alpha);
            min_cable[p] = cable;
            classes.push(point_class(status, v));
        }
        Ok(classes)
    })?;
    let mut filled = 0u64;
    for p in 0..total {
        if !refinement.evaluated[p] {
            map.status[p] = map.status[refinement.class_source(p)];
            filled += 1;
        }
    }
    refinement.fill(axes, &mut map.max_real);
    refinement.fill(axes, &mut map.det_jc);
    refinement.fill_rows(axes, &mut map.alpha, n);
    if let Some(i) = &options.interrupt {
        i.advance(filled);
    }
    map.feasible = map.status.iter().map(|s| *s == PointStatus::Ok).collect();
    map.evaluated = refinement.evaluated;
    Ok(map)
}

/// Solves the points `batch` (flat indices), one solver per thread, each warm-started from the
/// equilibrium (`known`: angles n per point, cable at f_min) of its point in `starts` when it
/// has one; results in the batch's order.
fn solve_points(
    solvers: &mut [PointSolver],
    axes: &[Vec<f64>],
    shape: &[usize],
    batch: &[usize],
    starts: &[Option<usize>],
    known: (&[f64], &[Option<usize>]),
    options: &MapOptions,
) -> Result<Vec<PointResults>> {
    const CHUNK: usize = 4;
    let next = AtomicUsize::new(0);
    let n_axes = axes.len();
    let parts: Option<Vec<Vec<(usize, PointResults)>>> = std::thread::scope(|scope| {
        let workers: Vec<_> = solvers
            .iter_mut()
            .map(|solver| {
                let next = &next;
                scope.spawn(move || {
                    let n = solver.robot.n_joints();
                    let mut mine = Vec::new();
                    let mut reduced = vec![0.0; n_axes];
                    loop {
                        let start = next.fetch_add(CHUNK, Ordering::Relaxed);
                        if start >= batch.len() || crate::interrupt::requested(&options.interrupt) {
                            return mine;
                        }
                        for (k, &p) in batch.iter().enumerate().take((start + CHUNK).min(batch.len())).skip(start) {
                            solver.warm = false;
                            if let Some(source) = starts[k] {
                                if let Some(cable) = known.1[source] {
                                    grid_point(axes, shape, source, &mut solver.warm_reduced);
                                    solver.eq.alpha.copy_from_slice(&known.0[source * n..(source + 1) * n]);
                                    (solver.warm, solver.warm_cable) = (true, cable);
                                }
                            }
                            grid_point(axes, shape, p, &mut reduced);
                            let mut alpha = vec![0.0; n];
                            let (status, v, det) = solver.solve(&reduced, &mut alpha);
                            let cable = solver.warm.then_some(solver.warm_cable);
                            mine.push((k, (status, v, det, alpha, cable)));
                            if let Some(i) = &options.interrupt {
                                i.advance(1);
                            }
                        }
                    }
                })
            })
            .collect();
        workers.into_iter().map(|w| w.join().ok()).collect()
    });
    let parts = parts.ok_or_else(|| Error::numerical("stability map", "a worker thread failed (a bug: please report it)"))?;
    if crate::interrupt::requested(&options.interrupt) {
        return Err(Error::Interrupted { what: "stability map".into() });
    }
    let mut out: Vec<Option<PointResults>> = (0..batch.len()).map(|_| None).collect();
    for (k, r) in parts.into_iter().flatten() {
        out[k] = Some(r);
    }
    out.into_iter().map(|r| r.ok_or_else(|| Error::numerical("stability map", "a point was not solved (a bug)"))).collect()
}

/// The coordinates of grid point `flat` (row-major over the axes) into `out`.
pub(super) fn grid_point(axes: &[Vec<f64>], shape: &[usize], mut flat: usize, out: &mut [f64]) {
    for k in (0..axes.len()).rev() {
        out[k] = axes[k][flat % shape[k]];
        flat /= shape[k];
    }
}

/// The results of one grid row.
struct RowResults {
    status: Vec<PointStatus>,
    max_real: Vec<f64>,
    det_jc: Vec<f64>,
    alpha: Vec<f64>,
}

fn progress_bar(done: &AtomicUsize, finished: &AtomicBool, total: usize) {
    let mut err = std::io::stderr();
    loop {
        let d = done.load(Ordering::Relaxed);
        let filled = 40 * d / total.max(1);
        let _ = write!(err, "\rstability map [{}{}] {d}/{total}", "#".repeat(filled), ".".repeat(40 - filled));
        let _ = err.flush();
        if finished.load(Ordering::Relaxed) || d >= total {
            let _ = writeln!(err);
            return;
        }
        std::thread::sleep(Duration::from_millis(200));
    }
}
