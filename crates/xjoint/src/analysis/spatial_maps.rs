//! Stability maps of spatial robots under task control (PCTC, task CTC; docs/spatial.rst):
//! the largest real part of the closed loop's poles over a grid of two of the controller's
//! outputs' targets, or over a grid of two joint angles (the targets then the outputs at that
//! pose), at rest or with the base turning steadily at Omega. Every cell is
//! [`linearize_spatial`] at that point (the planar maps' equivalent is `maps.rs`); rows run in
//! parallel (`std::thread::scope`), each row warm-started along itself from a cold first cell,
//! so the map does not depend on the number of threads.

use std::sync::atomic::{AtomicUsize, Ordering};

use crate::analysis::spatial::{linearize_spatial, SpatialLinearization};
use crate::control::{SpatialOutput, SpatialTaskController};
use crate::error::{check_vector, Error, Result};
use crate::model::spatial::SpatialRobot;

/// The grid of a spatial stability map: two axes, each (index, values).
#[derive(Clone, Debug, PartialEq)]
pub enum SpatialGrid {
    /// The targets of two of the controller's outputs, the other outputs held at `targets`.
    Targets {
        /// The targets of every output (psi's is 0).
        targets: Vec<f64>,
        /// (index into the controller's outputs, target values) of the rows.
        first: (usize, Vec<f64>),
        /// (index into the controller's outputs, target values) of the columns.
        second: (usize, Vec<f64>),
    },
    /// Two joint angles, the other joints at `alpha`: at each cell the targets are the outputs
    /// at that pose (psi = 0, at rest) and the equilibrium's search starts from it.
    Joints {
        /// Every joint angle [rad] (the rest pose, say).
        alpha: Vec<f64>,
        /// (joint index, 0-based, angles [rad]) of the rows.
        first: (usize, Vec<f64>),
        /// (joint index, 0-based, angles [rad]) of the columns.
        second: (usize, Vec<f64>),
    },
}

/// One axis of a grid: (index of an output or a joint, its values).
type Axis = (usize, Vec<f64>);

impl SpatialGrid {
    fn axes(&self) -> (&Axis, &Axis) {
        match self {
            SpatialGrid::Targets { first, second, .. } | SpatialGrid::Joints { first, second, .. } => (first, second),
        }
    }
}

/// Settings of a spatial map.
#[derive(Clone, Debug, Default, PartialEq)]
pub struct SpatialMapOptions {
    /// The base rate [rad/s] (0: at rest).
    pub omega: f64,
    /// Worker threads (0: one per available core).
    pub threads: usize,
    /// Set from another thread to stop the map between cells (the result is then `Error::Interrupted`).
    pub interrupt: Option<crate::Interrupt>,
}

/// Why a cell is, or is not, a stability result.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
#[repr(u8)]
pub enum SpatialPointStatus {
    /// A stability result.
    Ok = 0,
    /// The targets cannot be held within the tension limits (or the base motor's).
    Infeasible = 1,
    /// The equilibrium's search did not converge (or the targets are out of reach).
    NoEquilibrium = 2,
}

impl SpatialPointStatus {
    /// Every status, in the order of their codes.
    pub const ALL: [SpatialPointStatus; 3] = [SpatialPointStatus::Ok, SpatialPointStatus::Infeasible, SpatialPointStatus::NoEquilibrium];

    /// A short name of the status.
    pub fn name(self) -> &'static str {
        match self {
            SpatialPointStatus::Ok => "ok",
            SpatialPointStatus::Infeasible => "beyond the limits",
            SpatialPointStatus::NoEquilibrium => "no equilibrium",
        }
    }
}

/// A spatial map, row-major over (first axis, second axis).
#[derive(Clone, Debug, PartialEq)]
pub struct SpatialStabilityMap {
    /// (points of the first axis, points of the second).
    pub shape: [usize; 2],
    /// The base rate [rad/s].
    pub omega: f64,
    /// Largest real part of the closed-loop poles; NaN where the cell has no result.
    pub max_real: Vec<f64>,
    /// The targets of every output at each cell, `m` per cell.
    pub targets: Vec<f64>,
    /// The equilibrium state q = (psi, alpha) at each cell, `n_dof` per cell (NaN without one).
    pub q: Vec<f64>,
    /// The tensions there [N], `n_cables` per cell (NaN without an equilibrium).
    pub tensions: Vec<f64>,
    /// Why each cell is or is not a result.
    pub status: Vec<SpatialPointStatus>,
    /// The reason of each cell without a result (None where it has one).
    pub reasons: Vec<Option<String>>,
}

impl SpatialStabilityMap {
    /// The share of the cells with a result that are unstable (largest real part > -1e-9);
    /// NaN when no cell has a result.
    pub fn unstable_share(&self) -> f64 {
        let ok: Vec<f64> = self.max_real.iter().zip(&self.status).filter(|(_, s)| **s == SpatialPointStatus::Ok).map(|(v, _)| *v).collect();
        ok.iter().filter(|v| **v > -1e-9).count() as f64 / ok.len() as f64
    }
}

/// One cell: its targets, and the linearisation or why there is none.
struct Cell {
    targets: Vec<f64>,
    result: Result<SpatialLinearization>,
}

/// The targets of the controller's outputs at the pose alpha (psi = 0, at rest).
fn targets_at_pose(robot: &SpatialRobot, controller: &mut SpatialTaskController, alpha: &[f64]) -> Result<Vec<f64>> {
    let nb = robot.base_dof();
    let mut q = vec![0.0; robot.n_dof()];
    q[nb..].copy_from_slice(alpha);
    let (y, _) = controller.task_values(&q, &vec![0.0; robot.n_dof()])?;
    Ok(y.to_vec())
}

/// The largest real part of the closed loop's poles of `controller` over `grid` (see the
/// module's doc). Errors for the whole map: a bad grid (an index out of range, the same index
/// twice, psi as an axis of targets, non-finite values, joint angles outside (-pi, pi)), a
/// controller of another robot, a base rate the loop cannot turn at; the cells without an
/// equilibrium have a status and a reason.
pub fn spatial_stability_map(
    robot: &SpatialRobot,
    controller: &SpatialTaskController,
    grid: &SpatialGrid,
    options: &SpatialMapOptions,
) -> Result<SpatialStabilityMap> {
    if controller.robot() != robot {
        return Err(Error::input("controller", "its model is another robot than this one"));
    }
    if !options.omega.is_finite() {
        return Err(Error::input("omega", format!("must be finite, got {}", options.omega)));
    }
    let (m, n, nd, nc) = (controller.outputs().len(), robot.n_joints(), robot.n_dof(), robot.n_cables());
    let (first, second) = grid.axes();
    let (limit, what) = match grid {
        SpatialGrid::Targets { targets, .. } => {
            check_vector("targets", targets, m)?;
            (m, "output")
        }
        SpatialGrid::Joints { alpha, .. } => {
            check_vector("alpha", alpha, n)?;
            (n, "joint")
        }
    };
    for (name, (k, values)) in [("first", first), ("second", second)] {
        if *k >= limit {
            return Err(Error::input(format!("axes.{name}"), format!("{what} index {k}, the map has {limit} {what}s")));
        }
        if values.is_empty() {
            return Err(Error::input(format!("axes.{name}"), "needs at least one value"));
        }
        check_vector(&format!("axes.{name}"), values, values.len())?;
        match grid {
            SpatialGrid::Targets { .. } if controller.outputs()[*k] == SpatialOutput::Psi => {
                return Err(Error::input(format!("axes.{name}"), "psi's target is 0 (the equilibrium is taken at psi = 0)"));
            }
            SpatialGrid::Joints { .. } => {
                if let Some(v) = values.iter().find(|v| v.abs() >= std::f64::consts::PI) {
                    return Err(Error::input(format!("axes.{name}"), format!("joint angles in (-pi, pi), got {v}")));
                }
            }
            _ => {}
        }
    }
    if first.0 == second.0 {
        return Err(Error::input("axes", format!("the two axes must be two different {what}s")));
    }
    let shape = [first.1.len(), second.1.len()];
    let threads = match options.threads {
        0 => std::thread::available_parallelism().map_or(1, |c| c.get()),
        t => t,
    }
    .clamp(1, shape[0]);
    if let Some(i) = &options.interrupt {
        i.begin((shape[0] * shape[1]) as u64);
    }
    let next_row = AtomicUsize::new(0);
    let solve_row = |row: usize, ctrl: &mut SpatialTaskController| -> Vec<Cell> {
        let mut start: Option<Vec<f64>> = None;
        let mut cells = Vec::with_capacity(shape[1]);
        for &b in &second.1 {
            let a = first.1[row];
            let cell = match grid {
                SpatialGrid::Targets { targets, .. } => {
                    let mut t = targets.clone();
                    t[first.0] = a;
                    t[second.0] = b;
                    // warm from the row's previous cell, cold when that fails (another branch is not taken silently)
                    let result = match linearize_spatial(robot, ctrl, &t, options.omega, start.as_deref()) {
                        Err(_) if start.is_some() => linearize_spatial(robot, ctrl, &t, options.omega, None),
                        other => other,
                    };
                    if let Ok(l) = &result {
                        start = Some(l.q[robot.base_dof()..].to_vec());
                    }
                    Cell { targets: t, result }
                }
                SpatialGrid::Joints { alpha, .. } => {
                    let mut pose = alpha.clone();
                    pose[first.0] = a;
                    pose[second.0] = b;
                    match targets_at_pose(robot, ctrl, &pose) {
                        Ok(t) => {
                            let result = linearize_spatial(robot, ctrl, &t, options.omega, Some(&pose));
                            Cell { targets: t, result }
                        }
                        Err(e) => Cell { targets: vec![f64::NAN; m], result: Err(e) },
                    }
                }
            };
            cells.push(cell);
            if let Some(i) = &options.interrupt {
                i.advance(1);
            }
        }
        cells
    };
    let rows: Option<Vec<(usize, Vec<Cell>)>> = std::thread::scope(|scope| {
        let workers: Vec<_> = (0..threads)
            .map(|_| {
                let (next_row, solve_row) = (&next_row, &solve_row);
                let mut ctrl = controller.clone();
                scope.spawn(move || {
                    let mut mine = Vec::new();
                    loop {
                        let row = next_row.fetch_add(1, Ordering::Relaxed);
                        if row >= shape[0] || crate::interrupt::requested(&options.interrupt) {
                            return mine;
                        }
                        mine.push((row, solve_row(row, &mut ctrl)));
                    }
                })
            })
            .collect();
        let mut all = Vec::with_capacity(shape[0]);
        let mut failed = false;
        for w in workers {
            match w.join() {
                Ok(part) => all.extend(part),
                Err(_) => failed = true,
            }
        }
        (!failed).then_some(all)
    });
    let mut rows = rows.ok_or_else(|| Error::numerical("spatial stability map", "a worker thread failed (a bug: please report it)"))?;
    if crate::interrupt::requested(&options.interrupt) {
        return Err(Error::Interrupted { what: "spatial stability map".into() });
    }
    rows.sort_by_key(|(row, _)| *row);
    let total = shape[0] * shape[1];
    let mut map = SpatialStabilityMap {
        shape,
        omega: options.omega,
        max_real: Vec::with_capacity(total),
        targets: Vec::with_capacity(total * m),
        q: Vec::with_capacity(total * nd),
        tensions: Vec::with_capacity(total * nc),
        status: Vec::with_capacity(total),
        reasons: Vec::with_capacity(total),
    };
    for cell in rows.into_iter().flat_map(|(_, cells)| cells) {
        map.targets.extend(&cell.targets);
        match cell.result {
            Ok(l) => {
                map.max_real.push(l.max_real_part());
                map.q.extend(&l.q);
                map.tensions.extend(&l.tensions);
                map.status.push(SpatialPointStatus::Ok);
                map.reasons.push(None);
            }
            // the caller's input (a base rate without a base, x among the outputs in rotation): the whole map's error
            Err(e @ Error::Input { .. }) => return Err(e),
            Err(e) => {
                map.max_real.push(f64::NAN);
                map.q.extend(std::iter::repeat_n(f64::NAN, nd));
                map.tensions.extend(std::iter::repeat_n(f64::NAN, nc));
                map.status.push(if matches!(e, Error::Infeasible { .. }) {
                    SpatialPointStatus::Infeasible
                } else {
                    SpatialPointStatus::NoEquilibrium
                });
                map.reasons.push(Some(e.to_string()));
            }
        }
    }
    Ok(map)
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::control::{Gains, TaskLaw, TensionLimits};

    fn controller(robot: &SpatialRobot, law: TaskLaw, outputs: &[SpatialOutput]) -> SpatialTaskController {
        let limits = TensionLimits { f_min: 10.0, f_max: Some(92.3) };
        SpatialTaskController::new(robot, law, outputs, Gains::from_omega(10.0, outputs.len()), limits).unwrap()
    }

    /// Over joint angles: every cell is `linearize_spatial` at the targets of that pose started
    /// from it, bit for bit, whatever the number of threads; the equilibrium holds those targets.
    #[test]
    fn each_joint_cell_is_the_linearisation_at_its_pose() {
        let robot = SpatialRobot::preset("4j3c-spatial").unwrap();
        let mut c = controller(&robot, TaskLaw::Pctc, &[SpatialOutput::Psi, SpatialOutput::LocalX, SpatialOutput::LocalY]);
        let rest = robot.relative_equilibrium(0.0, 0.0, None).unwrap().alpha;
        let grid = SpatialGrid::Joints {
            alpha: rest.clone(),
            first: (0, vec![rest[0] - 0.1, rest[0], rest[0] + 0.1]),
            second: (2, vec![rest[2], 0.2]),
        };
        let one = spatial_stability_map(&robot, &c, &grid, &SpatialMapOptions { threads: 1, ..Default::default() }).unwrap();
        let two = spatial_stability_map(&robot, &c, &grid, &SpatialMapOptions { threads: 2, ..Default::default() }).unwrap();
        assert_eq!(
            one.max_real.iter().map(|v| v.to_bits()).collect::<Vec<_>>(),
            two.max_real.iter().map(|v| v.to_bits()).collect::<Vec<_>>()
        );
        let SpatialGrid::Joints { first, second, .. } = &grid else { unreachable!() };
        let mut ok = 0;
        for (i, a) in first.1.iter().enumerate() {
            for (j, b) in second.1.iter().enumerate() {
                let k = i * 2 + j;
                let mut pose = rest.clone();
                pose[0] = *a;
                pose[2] = *b;
                let t = targets_at_pose(&robot, &mut c, &pose).unwrap();
                assert_eq!(&one.targets[3 * k..3 * k + 3], &t[..]);
                match linearize_spatial(&robot, &c, &t, 0.0, Some(&pose)) {
                    Ok(l) => {
                        ok += 1;
                        assert_eq!(one.max_real[k].to_bits(), l.max_real_part().to_bits());
                        assert_eq!(&one.q[5 * k..5 * k + 5], &l.q[..]);
                    }
                    Err(_) => assert!(one.max_real[k].is_nan() && one.reasons[k].is_some()),
                }
            }
        }
        assert!(ok >= 3, "{one:?}");
    }

    /// Over targets, warm-started along rows: each cell agrees with a cold `linearize_spatial`;
    /// a target out of reach is a cell without a result, with its reason.
    #[test]
    fn each_target_cell_is_the_linearisation_at_its_targets() {
        let robot = SpatialRobot::preset("4j3c-spatial").unwrap();
        let mut c = controller(&robot, TaskLaw::Ctc, &[SpatialOutput::Psi, SpatialOutput::LocalX, SpatialOutput::LocalY]);
        let rest = robot.relative_equilibrium(0.0, 0.0, None).unwrap().alpha;
        let t0 = targets_at_pose(&robot, &mut c, &rest).unwrap();
        let xs = vec![t0[1] - 0.01, t0[1], 2.0];
        let ys = vec![t0[2] - 0.005, t0[2]];
        let grid = SpatialGrid::Targets { targets: t0.clone(), first: (1, xs.clone()), second: (2, ys.clone()) };
        let map = spatial_stability_map(&robot, &c, &grid, &SpatialMapOptions::default()).unwrap();
        for (i, x) in xs.iter().enumerate() {
            for (j, y) in ys.iter().enumerate() {
                let k = i * ys.len() + j;
                let single = linearize_spatial(&robot, &c, &[0.0, *x, *y], 0.0, None);
                match single {
                    // CTC places each output's poles at -omega three times (a Jordan block of the
                    // differenced A): such an eigenvalue moves by the cube root of A's error (1e-9
                    // from the central differences: 1e-3), so two equilibria found from different
                    // starts, equal to 1e-15, give largest real parts 3.5e-3 apart here
                    Ok(l) => assert!(
                        (map.max_real[k] - l.max_real_part()).abs() < 1e-2,
                        "cell {k}: {} vs {}",
                        map.max_real[k],
                        l.max_real_part()
                    ),
                    Err(_) => assert_ne!(map.status[k], SpatialPointStatus::Ok),
                }
            }
        }
        // the row at the rest's targets is held (the row 1 cm lower in xl is not: CTC needs
        // more than f_max there, as the cold linearisations above say too)
        assert!(map.status[2..4].iter().all(|s| *s == SpatialPointStatus::Ok), "{map:?}");
        assert!(map.status[4..].iter().all(|s| *s != SpatialPointStatus::Ok) && map.reasons[4].is_some());
        let e = spatial_stability_map(
            &robot,
            &c,
            &SpatialGrid::Targets { targets: t0.clone(), first: (0, xs), second: (2, ys) },
            &SpatialMapOptions::default(),
        )
        .unwrap_err();
        assert_eq!(e.field(), "axes.first");
        let e = spatial_stability_map(&robot, &c, &grid, &SpatialMapOptions { omega: f64::NAN, ..Default::default() }).unwrap_err();
        assert_eq!(e.field(), "omega");
    }
}
