//! Workspace metrics: where the cables can hold the robot.
//!
//! - Fully actuated robots (N_c >= N_j and one metamodule per joint, so that
//!   each joint has its own cables; [`workspace_kind`]): the wrench-feasible
//!   workspace of the cable-robot literature (CASPR's `WrenchFeasible`
//!   condition): the poses alpha at which, for every end-effector force w of a
//!   given set, tensions in [f_min, f_max] balance gravity, the springs and w,
//!   Z f = d(alpha, 0) - J^T w (seed 003 Eq. 25 at rest). The set of balanced
//!   forces is a linear image of the tension box, so a polytope of forces is
//!   held if and only if its vertices are: the set is given by its vertices
//!   ([`box_vertices`] for a box).
//! - Underactuated robots: the tension-feasible workspace: the targets of the
//!   controlled coordinates (here the reduced angles, seed 001 Eqs. 3-5) whose
//!   equilibrium with minimum tension (seed 001 Eq. 39) exists with every
//!   tension in [f_min, f_max], under each force of the set.
//!
//! [`feasible_workspace_map`] chooses between the two. Per point: feasible or not, the tension margin, the largest tension, the
//! end-effector stiffness, the pose. Parallel over the rows of the grid.

use std::sync::atomic::{AtomicUsize, Ordering};

use nalgebra::{DMatrix, Matrix2, SymmetricEigen};

use crate::analysis::maps::grid_point;
use crate::error::{check_vector, Error, Result};
use crate::model::{EquilibriumOptions, Outputs, Robot, Target, Wrench};

/// Settings of a workspace map.
#[derive(Clone, Debug, PartialEq)]
pub struct WorkspaceOptions {
    /// Tension bounds [N] (f_max finite).
    pub f_min: f64,
    /// Highest tension [N] (finite).
    pub f_max: f64,
    /// The end-effector forces to hold at every point, [f_x, f_y] or [f_x, f_y, m_z]:
    /// the vertices of the force set (none: gravity and the springs only).
    pub forces: Vec<Vec<f64>>,
    /// Worker threads (0: one per available core).
    pub threads: usize,
    /// Newton iterations of each equilibrium solve (underactuated robots).
    pub max_iterations: usize,
    /// Set from another thread to stop the map between rows (the result is then `Error::Interrupted`).
    pub interrupt: Option<crate::Interrupt>,
    /// Adaptive refinement ([`crate::analysis::refine`]): `Some(step)` evaluates a coarse
    /// grid of every `step`-th point (step >= 2) and refines only the cells whose points
    /// disagree (feasible or not); `None`: every grid point.
    pub refine: Option<usize>,
}

impl Default for WorkspaceOptions {
    fn default() -> Self {
        WorkspaceOptions { f_min: 10.0, f_max: 100.0, forces: Vec::new(), threads: 0, max_iterations: 30, interrupt: None, refine: None }
    }
}

/// The vertices of the box of forces [-f_x, f_x] x [-f_y, f_y] (a zero half-width gives one value).
pub fn box_vertices(f_x: f64, f_y: f64) -> Vec<Vec<f64>> {
    let xs: Vec<f64> = if f_x == 0.0 { vec![0.0] } else { vec![-f_x, f_x] };
    let ys: Vec<f64> = if f_y == 0.0 { vec![0.0] } else { vec![-f_y, f_y] };
    xs.iter().flat_map(|x| ys.iter().map(move |y| vec![*x, *y])).collect()
}

/// A workspace map over a grid (row-major over the axes).
#[derive(Clone, Debug, PartialEq)]
pub struct WorkspaceMap {
    /// Number of grid points along each axis.
    pub shape: Vec<usize>,
    /// Every force of the set is held with tensions in [f_min, f_max].
    pub feasible: Vec<bool>,
    /// Tension margin [N], the smallest over the force set (>= 0 where feasible):
    /// fully actuated, the largest t with tensions in [f_min + t, f_max - t];
    /// underactuated (one cable at f_min by construction), f_max - the largest tension.
    /// NaN where no tensions exist at all.
    pub margin: Vec<f64>,
    /// The largest tension [N] over the force set: fully actuated, the smallest
    /// achievable peak tension; underactuated, that of the equilibrium. NaN where infeasible.
    pub max_tension: Vec<f64>,
    /// Smallest eigenvalue [N/m] of the end-effector translational stiffness
    /// (J K^-1 J^T)^-1 at constant tensions (seed 001 Eq. 12's K), with no force;
    /// negative: a statically unstable pose. NaN where infeasible.
    pub stiffness: Vec<f64>,
    /// Joint angles at each point (N_j per point; NaN where no equilibrium).
    pub alpha: Vec<f64>,
    /// End-effector pose [x, y, gamma] at each point (NaN where no equilibrium).
    pub ee: Vec<f64>,
    /// True at the points evaluated; false at those an adaptive map
    /// ([`WorkspaceOptions::refine`]) filled from the agreeing corners of their cell
    /// (`feasible` theirs; margin, peak tension, stiffness and angles interpolated, the pose
    /// at those angles).
    pub evaluated: Vec<bool>,
}

impl WorkspaceMap {
    /// Share of the grid points that are feasible.
    pub fn feasible_share(&self) -> f64 {
        self.feasible.iter().filter(|f| **f).count() as f64 / self.feasible.len().max(1) as f64
    }

    /// Area [m^2] in the (x, y) plane of the grid cells whose four corners are
    /// feasible (two-dimensional grids; None otherwise).
    pub fn feasible_area(&self) -> Option<f64> {
        let [rows, cols] = self.shape[..] else { return None };
        let mut area = 0.0;
        for i in 0..rows.saturating_sub(1) {
            for j in 0..cols.saturating_sub(1) {
                let corners = [i * cols + j, i * cols + j + 1, (i + 1) * cols + j + 1, (i + 1) * cols + j];
                if corners.iter().all(|&p| self.feasible[p]) {
                    // shoelace formula over the cell's image in the plane
                    let mut twice = 0.0;
                    for k in 0..4 {
                        let (a, b) = (corners[k], corners[(k + 1) % 4]);
                        twice += self.ee[3 * a] * self.ee[3 * b + 1] - self.ee[3 * b] * self.ee[3 * a + 1];
                    }
                    area += 0.5 * twice.abs();
                }
            }
        }
        Some(area)
    }
}

fn check_options(options: &WorkspaceOptions) -> Result<Vec<[f64; 3]>> {
    if !(options.f_min >= 0.0 && options.f_min.is_finite()) {
        return Err(Error::input("f_min", format!("must be finite and >= 0, got {}", options.f_min)));
    }
    if !(options.f_max > options.f_min && options.f_max.is_finite()) {
        return Err(Error::input("f_max", format!("must be finite and > f_min = {}, got {}", options.f_min, options.f_max)));
    }
    let mut forces = Vec::with_capacity(options.forces.len().max(1));
    for (k, f) in options.forces.iter().enumerate() {
        forces.push(Wrench::from_slice(&format!("forces[{k}]"), f)?.0);
    }
    if forces.is_empty() {
        forces.push([0.0; 3]);
    }
    Ok(forces)
}

fn check_axes(axes: &[Vec<f64>], expected: usize, what: &str) -> Result<Vec<usize>> {
    if axes.len() != expected {
        return Err(Error::input("axes", format!("expected {expected} axes ({what}), got {}", axes.len())));
    }
    let mut total: usize = 1;
    for (k, axis) in axes.iter().enumerate() {
        if axis.is_empty() {
            return Err(Error::input(format!("axes[{k}]"), "is empty"));
        }
        check_vector(&format!("axes[{k}]"), axis, axis.len())?;
        total = total
            .checked_mul(axis.len())
            .filter(|t| *t <= 50_000_000)
            .ok_or_else(|| Error::input("axes", "more than 50 million grid points"))?;
    }
    Ok(axes.iter().map(Vec::len).collect())
}

/// One grid point's results.
#[derive(Clone, Copy)]
struct Point {
    feasible: bool,
    margin: f64,
    max_tension: f64,
    stiffness: f64,
}

impl Point {
    const NONE: Point = Point { feasible: false, margin: f64::NAN, max_tension: f64::NAN, stiffness: f64::NAN };
}

/// Smallest eigenvalue of (J K^-1 J^T)^-1 for the x, y rows of J; NaN if K is singular.
fn translational_stiffness(robot: &Robot, alpha: &[f64], tensions: &[f64]) -> f64 {
    let (Ok(k), Ok(j)) = (robot.stiffness(alpha, tensions, None), robot.jacobian(alpha, Outputs::parse("xy").expect("valid letters")))
    else {
        return f64::NAN;
    };
    let Some(k_inv) = k.try_inverse() else { return f64::NAN };
    let c = &j * k_inv * j.transpose();
    let c = Matrix2::new(c[(0, 0)], c[(0, 1)], c[(1, 0)], c[(1, 1)]);
    let eig = SymmetricEigen::new(c).eigenvalues;
    // stiffness eigenvalues are 1 / compliance eigenvalues; the smallest is 1 / the largest
    // positive compliance, and a negative compliance is an unstable direction
    let (lo, hi) = (eig.min(), eig.max());
    if lo < 0.0 {
        1.0 / lo
    } else if hi > 0.0 {
        1.0 / hi
    } else {
        f64::NAN
    }
}

/// A point's results and its joint angles.
type PointResult = (Point, Vec<f64>);

/// Runs `point(worker state, flat index, warm start)` over the grid, rows in parallel.
fn run_rows<S, F>(
    shape: &[usize],
    threads: usize,
    interrupt: &Option<crate::Interrupt>,
    mut make: impl FnMut() -> Result<S>,
    point: F,
) -> Result<Vec<PointResult>>
where
    S: Send,
    F: Fn(&mut S, usize, &mut Option<Vec<f64>>) -> PointResult + Sync,
{
    let row_len = *shape.last().expect("at least one axis");
    let n_rows: usize = shape[..shape.len() - 1].iter().product();
    let threads = match threads {
        0 => std::thread::available_parallelism().map_or(1, |c| c.get()),
        t => t,
    }
    .min(n_rows)
    .max(1);
    let states: Vec<S> = (0..threads).map(|_| make()).collect::<Result<_>>()?;
    let next_row = AtomicUsize::new(0);
    if let Some(i) = interrupt {
        i.begin((n_rows * row_len) as u64);
    }
    let mut rows: Vec<(usize, Vec<PointResult>)> = std::thread::scope(|scope| {
        let workers: Vec<_> = states
            .into_iter()
            .map(|mut state| {
                let (next_row, point) = (&next_row, &point);
                scope.spawn(move || {
                    let mut out = Vec::new();
                    loop {
                        let row = next_row.fetch_add(1, Ordering::Relaxed);
                        if row >= n_rows || crate::interrupt::requested(interrupt) {
                            return out;
                        }
                        // the row's previous point warm-starts the next one
                        let mut warm = None;
                        let results = (0..row_len).map(|c| point(&mut state, row * row_len + c, &mut warm)).collect();
                        out.push((row, results));
                        if let Some(i) = interrupt {
                            i.advance(row_len as u64);
                        }
                    }
                })
            })
            .collect();
        workers.into_iter().flat_map(|w| w.join().expect("a workspace worker panicked")).collect()
    });
    if crate::interrupt::requested(interrupt) {
        return Err(Error::Interrupted { what: "workspace map".into() });
    }
    rows.sort_by_key(|(row, _)| *row);
    Ok(rows.into_iter().flat_map(|(_, r)| r).collect())
}

/// Every point of the grid ([`run_rows`]) or, with `refine`, those of the adaptive
/// refinement ([`run_refined`]); the points and which were evaluated.
#[allow(clippy::too_many_arguments)]
fn run_grid<S, F>(
    axes: &[Vec<f64>],
    shape: &[usize],
    threads: usize,
    interrupt: &Option<crate::Interrupt>,
    refine: Option<usize>,
    n: usize,
    make: impl FnMut() -> Result<S>,
    point: F,
) -> Result<(Vec<PointResult>, Vec<bool>)>
where
    S: Send,
    F: Fn(&mut S, usize, &mut Option<Vec<f64>>) -> PointResult + Sync,
{
    match refine {
        None => Ok((run_rows(shape, threads, interrupt, make, point)?, vec![true; shape.iter().product()])),
        Some(step) => run_refined(axes, shape, threads, interrupt, step, n, make, point),
    }
}

/// The adaptive map: each round's points in parallel, each solved without a warm start (its
/// result does not depend on the order), the others filled from their agreeing cell.
#[allow(clippy::too_many_arguments)]
fn run_refined<S, F>(
    axes: &[Vec<f64>],
    shape: &[usize],
    threads: usize,
    interrupt: &Option<crate::Interrupt>,
    step: usize,
    n: usize,
    mut make: impl FnMut() -> Result<S>,
    point: F,
) -> Result<(Vec<PointResult>, Vec<bool>)>
where
    S: Send,
    F: Fn(&mut S, usize, &mut Option<Vec<f64>>) -> PointResult + Sync,
{
    const CHUNK: usize = 4;
    crate::analysis::refine::check_step(step)?;
    let total: usize = shape.iter().product();
    let threads = match threads {
        0 => std::thread::available_parallelism().map_or(1, |c| c.get()),
        t => t,
    }
    .max(1);
    let mut states: Vec<S> = (0..threads).map(|_| make()).collect::<Result<_>>()?;
    if let Some(i) = interrupt {
        i.begin(total as u64);
    }
    let mut points: Vec<Option<PointResult>> = (0..total).map(|_| None).collect();
    let refinement = crate::analysis::refine::refine(shape, step, |batch| {
        let next = AtomicUsize::new(0);
        let parts: Vec<Vec<(usize, PointResult)>> = std::thread::scope(|scope| {
            let workers: Vec<_> = states
                .iter_mut()
                .map(|state| {
                    let (next, point) = (&next, &point);
                    scope.spawn(move || {
                        let mut mine = Vec::new();
                        loop {
                            let start = next.fetch_add(CHUNK, Ordering::Relaxed);
                            if start >= batch.len() || crate::interrupt::requested(interrupt) {
                                return mine;
                            }
                            for &p in &batch[start..(start + CHUNK).min(batch.len())] {
                                mine.push((p, point(state, p, &mut None)));
                                if let Some(i) = interrupt {
                                    i.advance(1);
                                }
                            }
                        }
                    })
                })
                .collect();
            workers.into_iter().map(|w| w.join().expect("a workspace worker panicked")).collect()
        });
        if crate::interrupt::requested(interrupt) {
            return Err(Error::Interrupted { what: "workspace map".into() });
        }
        let mut classes = Vec::with_capacity(batch.len());
        for (p, r) in parts.into_iter().flatten() {
            points[p] = Some(r);
        }
        for &p in batch {
            classes.push(points[p].as_ref().ok_or_else(|| Error::numerical("workspace map", "a point was not solved (a bug)"))?.0.feasible);
        }
        Ok(classes)
    })?;
    // the filled points: feasibility from their cell, the values interpolated from its corners
    let column = |f: &dyn Fn(&PointResult) -> f64| -> Vec<f64> { points.iter().map(|p| p.as_ref().map_or(f64::NAN, f)).collect() };
    let (mut margin, mut peak, mut stiffness) = (column(&|p| p.0.margin), column(&|p| p.0.max_tension), column(&|p| p.0.stiffness));
    let mut alpha: Vec<f64> = points.iter().flat_map(|p| p.as_ref().map_or(vec![f64::NAN; n], |p| p.1.clone())).collect();
    refinement.fill(axes, &mut margin);
    refinement.fill(axes, &mut peak);
    refinement.fill(axes, &mut stiffness);
    refinement.fill_rows(axes, &mut alpha, n);
    let mut out = Vec::with_capacity(total);
    let mut filled = 0u64;
    for p in 0..total {
        let feasible = match &points[p] {
            Some(r) => r.0.feasible,
            None => {
                filled += 1;
                points[refinement.class_source(p)].as_ref().is_some_and(|r| r.0.feasible)
            }
        };
        let result = Point { feasible, margin: margin[p], max_tension: peak[p], stiffness: stiffness[p] };
        out.push((result, alpha[p * n..(p + 1) * n].to_vec()));
    }
    if let Some(i) = interrupt {
        i.advance(filled);
    }
    Ok((out, refinement.evaluated))
}

fn assemble(shape: Vec<usize>, n: usize, (points, evaluated): (Vec<PointResult>, Vec<bool>), robot: &Robot) -> WorkspaceMap {
    let len = points.len();
    let mut map = WorkspaceMap {
        shape,
        feasible: Vec::with_capacity(len),
        margin: Vec::with_capacity(len),
        max_tension: Vec::with_capacity(len),
        stiffness: Vec::with_capacity(len),
        alpha: Vec::with_capacity(len * n),
        ee: Vec::with_capacity(len * 3),
        evaluated,
    };
    for (p, alpha) in points {
        map.feasible.push(p.feasible);
        map.margin.push(p.margin);
        map.max_tension.push(p.max_tension);
        map.stiffness.push(p.stiffness);
        let ee = if alpha.iter().all(|a| a.is_finite()) { robot.end_effector(&alpha).unwrap_or([f64::NAN; 3]) } else { [f64::NAN; 3] };
        map.alpha.extend(alpha);
        map.ee.extend(ee);
    }
    map
}

/// A linear program on the tensions f and one extra variable x at one pose
/// (Clarabel, built once per worker, re-solved with new Z and b):
/// optimise x subject to Z f = b, -f + e_lo x <= -f_min, f + e_hi x <= u.
/// The margin LP is max t with (e_lo, e_hi, u) = (1, 1, f_max): tensions in
/// [f_min + t, f_max - t]; the peak LP is min s with (0, -1, 0): f <= s.
struct TensionLp {
    n: usize,
    nc: usize,
    solver: clarabel::solver::DefaultSolver<f64>,
    values: Vec<f64>,
    b: Vec<f64>,
}

impl TensionLp {
    fn new(n: usize, nc: usize, (e_lo, e_hi): (f64, f64), (f_min, upper): (f64, f64), maximise: bool) -> Result<Self> {
        use clarabel::algebra::CscMatrix;
        use clarabel::solver::{DefaultSettingsBuilder, DefaultSolver, NonnegativeConeT, SupportedConeT, ZeroConeT};
        let rows = n + 2 * nc;
        let (mut colptr, mut rowval, mut values) = (vec![0usize], Vec::new(), Vec::new());
        for j in 0..nc {
            rowval.extend(0..n);
            values.extend(std::iter::repeat_n(0.0, n)); // Z's column, set at each solve
            rowval.extend([n + j, n + nc + j]);
            values.extend([-1.0, 1.0]);
            colptr.push(rowval.len());
        }
        rowval.extend(n..n + 2 * nc);
        values.extend(std::iter::repeat_n(e_lo, nc).chain(std::iter::repeat_n(e_hi, nc)));
        colptr.push(rowval.len());
        let a = CscMatrix::new(rows, nc + 1, colptr, rowval, values.clone());
        let p = CscMatrix::new(nc + 1, nc + 1, vec![0; nc + 2], vec![], vec![]);
        let mut q = vec![0.0; nc + 1];
        q[nc] = if maximise { -1.0 } else { 1.0 };
        let mut b = vec![0.0; rows];
        b[n..n + nc].fill(-f_min);
        b[n + nc..].fill(upper);
        let cones: Vec<SupportedConeT<f64>> = vec![ZeroConeT(n), NonnegativeConeT(2 * nc)];
        let settings = DefaultSettingsBuilder::default()
            .presolve_enable(false)
            .input_sparse_dropzeros(false)
            .verbose(false)
            .build()
            .map_err(|e| Error::numerical("LP settings", e.to_string()))?;
        let solver = DefaultSolver::new(&p, &q, &a, &b, &cones, settings).map_err(|e| Error::numerical("LP setup", format!("{e:?}")))?;
        Ok(TensionLp { n, nc, solver, values, b })
    }

    /// The optimal extra variable and the tensions, None when infeasible.
    fn solve(&mut self, z: &DMatrix<f64>, rhs: &[f64]) -> Option<(f64, Vec<f64>)> {
        use clarabel::solver::{IPSolver, SolverStatus};
        let (n, nc) = (self.n, self.nc);
        for j in 0..nc {
            for i in 0..n {
                self.values[j * (n + 2) + i] = z[(i, j)];
            }
        }
        self.b[..n].copy_from_slice(rhs);
        self.solver.update_A(&self.values).ok()?;
        self.solver.update_b(&self.b).ok()?;
        self.solver.solve();
        match self.solver.solution.status {
            SolverStatus::Solved | SolverStatus::AlmostSolved => Some((self.solver.solution.x[nc], self.solver.solution.x[..nc].to_vec())),
            _ => None,
        }
    }
}

/// Which workspace describes a robot.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub enum WorkspaceKind {
    /// Fully actuated: a map over the joint angles.
    WrenchFeasible,
    /// Underactuated: a map over the reduced angles.
    TensionFeasible,
}

impl WorkspaceKind {
    /// The kind's name: "wrench-feasible" or "tension-feasible".
    pub fn name(self) -> &'static str {
        match self {
            WorkspaceKind::WrenchFeasible => "wrench-feasible",
            WorkspaceKind::TensionFeasible => "tension-feasible",
        }
    }
}

/// Fully actuated (every joint a metamodule of its own, and at least as many
/// cables as joints: Z of full rank N_j, with N_c - N_j redundant cables; the
/// springs are the antagonists when N_c = N_j) or underactuated.
pub fn workspace_kind(robot: &Robot) -> WorkspaceKind {
    if robot.n_cables() >= robot.n_joints() && robot.metamodules().groups.len() == robot.n_joints() {
        WorkspaceKind::WrenchFeasible
    } else {
        WorkspaceKind::TensionFeasible
    }
}

/// The workspace map of the robot's kind ([`workspace_kind`]): axes over the
/// joint angles (fully actuated) or the reduced angles (underactuated).
pub fn feasible_workspace_map(robot: &Robot, axes: &[Vec<f64>], options: &WorkspaceOptions) -> Result<(WorkspaceKind, WorkspaceMap)> {
    let kind = workspace_kind(robot);
    let map = match kind {
        WorkspaceKind::WrenchFeasible => wrench_feasible_map(robot, axes, options)?,
        WorkspaceKind::TensionFeasible => tension_feasible_map(robot, axes, options)?,
    };
    Ok((kind, map))
}

/// The wrench-feasible workspace of a fully actuated robot over a grid of
/// joint angles (one axis per joint).
pub fn wrench_feasible_map(robot: &Robot, axes: &[Vec<f64>], options: &WorkspaceOptions) -> Result<WorkspaceMap> {
    let (n, nc) = (robot.n_joints(), robot.n_cables());
    if workspace_kind(robot) != WorkspaceKind::WrenchFeasible {
        return Err(Error::input(
            "robot",
            format!("the wrench-feasible workspace is for fully actuated robots (as many cables as joints or more, each joint a metamodule of its own; {n} joints, {nc} cables, {} metamodules): use the tension-feasible workspace", robot.metamodules().groups.len()),
        ));
    }
    let shape = check_axes(axes, n, "one per joint")?;
    let forces = check_options(options)?;
    let (f_min, f_max) = (options.f_min, options.f_max);
    let points = run_grid(
        axes,
        &shape,
        options.threads,
        &options.interrupt,
        options.refine,
        n,
        || {
            let margin = TensionLp::new(n, nc, (1.0, 1.0), (f_min, f_max), true)?;
            let peak = TensionLp::new(n, nc, (0.0, -1.0), (f_min, 0.0), false)?;
            Ok((robot.create_data(), margin, peak, vec![0.0; n]))
        },
        |(data, margin_lp, peak_lp, alpha), flat, _warm| {
            grid_point(axes, &shape, flat, alpha);
            if robot.evaluate(data, alpha, &vec![0.0; n]).is_err() {
                return (Point::NONE, vec![f64::NAN; n]);
            }
            // Z f = d(alpha, 0) - J^T w: gravity and springs (at rest: no Coriolis, no friction)
            let rhs = |w: &[f64; 3]| -> Vec<f64> {
                (0..n).map(|i| data.bias[i] - (0..3).map(|r| data.jacobian[(r, i)] * w[r]).sum::<f64>()).collect()
            };
            let mut result = Point { feasible: true, margin: f64::INFINITY, max_tension: f64::NEG_INFINITY, stiffness: f64::NAN };
            for w in &forces {
                let b = rhs(w);
                let Some((margin, _)) = margin_lp.solve(&data.z, &b) else {
                    return (Point::NONE, alpha.clone()); // no tensions >= f_min at all
                };
                result.margin = result.margin.min(margin);
                result.feasible &= margin >= 0.0;
                if result.feasible {
                    result.max_tension = result.max_tension.max(peak_lp.solve(&data.z, &b).map_or(f64::NAN, |(s, _)| s));
                }
            }
            if !result.feasible {
                result.max_tension = f64::NAN;
            } else if let Some((_, tensions)) = peak_lp.solve(&data.z, &rhs(&[0.0; 3])) {
                // the stiffness with no force, at the tensions of the smallest peak
                result.stiffness = translational_stiffness(robot, alpha, &tensions);
            }
            (result, alpha.clone())
        },
    )?;
    Ok(assemble(shape, n, points, robot))
}

/// The tension-feasible workspace of an underactuated robot over a grid of
/// reduced angles (one axis per metamodule, seed 001 Eqs. 3-5).
pub fn tension_feasible_map(robot: &Robot, axes: &[Vec<f64>], options: &WorkspaceOptions) -> Result<WorkspaceMap> {
    let n = robot.n_joints();
    let groups = robot.metamodules().groups.len();
    let shape = check_axes(axes, groups, "one per metamodule")?;
    let mut forces = check_options(options)?;
    // the nominal equilibrium (no force) first: it gives the pose, the stiffness and the warm start
    if forces[0] != [0.0; 3] {
        forces.insert(0, [0.0; 3]);
    }
    let (f_min, f_max) = (options.f_min, options.f_max);
    let points = run_grid(
        axes,
        &shape,
        options.threads,
        &options.interrupt,
        options.refine,
        n,
        || Ok(vec![0.0; groups]),
        |reduced, flat, warm| {
            grid_point(axes, &shape, flat, reduced);
            let targets: Vec<Target> = reduced.iter().enumerate().map(|(g, v)| Target::Reduced(g, *v)).collect();
            let mut result = Point { feasible: true, margin: f64::INFINITY, max_tension: f64::NEG_INFINITY, stiffness: f64::NAN };
            let mut pose = vec![f64::NAN; n];
            for (k, w) in forces.iter().enumerate() {
                let eq_options = EquilibriumOptions {
                    f_min,
                    f_ext: if k == 0 { None } else { Some(w.to_vec()) },
                    start_alpha: if k == 0 { warm.clone() } else { Some(pose.clone()) },
                    max_iterations: options.max_iterations,
                    ..Default::default()
                };
                match robot.equilibrium(&targets, &eq_options) {
                    Ok(eq) => {
                        let peak = eq.tensions.iter().copied().fold(f64::NEG_INFINITY, f64::max);
                        result.max_tension = result.max_tension.max(peak);
                        result.margin = result.margin.min(f_max - peak);
                        if k == 0 {
                            result.stiffness = translational_stiffness(robot, &eq.alpha, &eq.tensions);
                            *warm = Some(eq.alpha.clone());
                            pose = eq.alpha;
                        }
                    }
                    Err(_) => {
                        if k == 0 {
                            *warm = None;
                        }
                        return (Point::NONE, pose);
                    }
                }
            }
            result.feasible = result.margin >= 0.0;
            if !result.feasible {
                result.stiffness = f64::NAN;
            }
            (result, pose)
        },
    )?;
    Ok(assemble(shape, n, points, robot))
}
