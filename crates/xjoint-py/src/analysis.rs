//! The analyses over a robot: stability and workspace maps, the tension distribution, the
//! state-space models of the linearisations.

use pyo3::prelude::*;
use pyo3::types::PyDict;

use crate::control::PyController;
use crate::convert::{matrix_rows, outputs, to_matrix};
use crate::errors::{guard, input, interruptible, to_py};
use crate::model::PyRobot;

/// A state-space model as a dict of row lists and names.
pub(crate) fn state_space_dict<'py>(py: Python<'py>, ss: &xjoint::analysis::StateSpace) -> PyResult<Bound<'py, PyDict>> {
    let out = PyDict::new(py);
    for (key, m) in [("a", &ss.a), ("b", &ss.b), ("c", &ss.c), ("d", &ss.d)] {
        out.set_item(key, matrix_rows(m))?;
    }
    out.set_item("states", ss.states.clone())?;
    out.set_item("inputs", ss.inputs.clone())?;
    out.set_item("outputs", ss.outputs.clone())?;
    Ok(out)
}

/// Tension distribution for A f = Gamma with bounds: closed form for one degree
/// of redundancy ("closed-form"), a QP otherwise ("qp"). Returns a dict.
#[pyfunction]
#[pyo3(signature = (a, gamma, lower, upper = None, *, saturate = false, method = "auto"))]
pub(crate) fn distribute_tensions<'py>(
    py: Python<'py>,
    a: Vec<Vec<f64>>,
    gamma: Vec<f64>,
    lower: Vec<f64>,
    upper: Option<Vec<f64>>,
    saturate: bool,
    method: &str,
) -> PyResult<Bound<'py, PyDict>> {
    guard(|| {
        let a = to_matrix(&a, "A")?;
        let (m, nc) = a.shape();
        let closed = match method {
            "auto" => m + 1 == nc && a.clone().svd(false, false).singular_values.min() > 1e-12 * a.amax(),
            "closed-form" => true,
            "qp" => false,
            other => return Err(to_py(input("method", format!("unknown '{other}'; use auto, closed-form or qp")))),
        };
        let out = PyDict::new(py);
        if closed {
            if m + 1 != nc {
                return Err(to_py(input("A", format!("the closed form needs N_c - 1 equations for N_c cables, got {m} x {nc}"))));
            }
            let policy = if saturate { xjoint::UpperBound::Saturate } else { xjoint::UpperBound::Fail };
            let mut tda = xjoint::Tda::new(nc);
            let d = tda.solve(&a, &gamma, &lower, upper.as_deref(), policy).map_err(to_py)?;
            out.set_item("tensions", d.tensions.as_slice().to_vec())?;
            out.set_item("lam", d.lambda)?;
            out.set_item("min_cable", d.min_cable)?;
            out.set_item("saturated", d.saturated.clone())?;
            out.set_item("null_vector", d.null_vector.as_slice().to_vec())?;
            out.set_item("method", "closed-form")?;
        } else {
            if saturate {
                return Err(to_py(input("saturate", "only the closed form saturates; the QP enforces the upper bounds".into())));
            }
            let mut qp = xjoint::QpTda::new(m, nc, upper.is_some()).map_err(to_py)?;
            let f = qp.solve(&a, &gamma, &lower, upper.as_deref()).map_err(to_py)?;
            let min_cable = (0..nc).min_by(|x, y| (f[*x] - lower[*x]).total_cmp(&(f[*y] - lower[*y])));
            out.set_item("tensions", f.as_slice().to_vec())?;
            out.set_item("lam", None::<f64>)?;
            out.set_item("min_cable", min_cable)?;
            out.set_item("saturated", vec![false; nc])?;
            out.set_item("null_vector", Vec::<f64>::new())?;
            out.set_item("method", "qp")?;
        }
        Ok(out)
    })
}

/// Stability map over a grid of reduced angles (radians), in parallel; returns flat arrays.
/// Ctrl-C stops it; `progress(done, total)` counts the grid points.
#[pyfunction]
#[pyo3(signature = (robot, controller, outputs, axes, *, f_min = 10.0, threads = 0, progress = None,
                    structural_zeros = 0, closed_form = true))]
#[allow(clippy::too_many_arguments)]
pub(crate) fn stability_map<'py>(
    py: Python<'py>,
    robot: &PyRobot,
    controller: &PyController,
    outputs: &str,
    axes: Vec<Vec<f64>>,
    f_min: f64,
    threads: usize,
    progress: Option<Bound<'py, PyAny>>,
    structural_zeros: usize,
    closed_form: bool,
) -> PyResult<Bound<'py, PyDict>> {
    guard(|| {
        let out = self::outputs(outputs)?;
        let interrupt = xjoint::Interrupt::new();
        let options = xjoint::analysis::maps::MapOptions {
            f_min,
            threads,
            structural_zeros,
            closed_form,
            interrupt: Some(interrupt.clone()),
            ..Default::default()
        };
        let ctrl_guard = controller.read()?;
        let (robot, ctrl) = (&robot.inner, ctrl_guard.as_ref());
        let map = interruptible(py, &interrupt, progress.as_ref(), || {
            xjoint::analysis::maps::reduced_angle_map(robot, ctrl, out, &axes, &options)
        })?;
        let d = PyDict::new(py);
        d.set_item("shape", map.shape)?;
        d.set_item("max_real", map.max_real)?;
        d.set_item("feasible", map.feasible)?;
        d.set_item("det_jc", map.det_jc)?;
        d.set_item("alpha", map.alpha)?;
        d.set_item("status", map.status.iter().map(|s| *s as u8).collect::<Vec<u8>>())?;
        Ok(d)
    })
}

/// The wrench-feasible workspace (fully actuated robots, axes over the joint angles) or
/// the tension-feasible workspace (underactuated, axes over the reduced angles). Ctrl-C
/// stops it; `progress(done, total)` counts the grid points.
#[pyfunction]
#[pyo3(signature = (robot, axes, *, f_min = 10.0, f_max = 100.0, forces = Vec::new(), threads = 0, progress = None))]
#[allow(clippy::too_many_arguments)]
pub(crate) fn feasible_workspace<'py>(
    py: Python<'py>,
    robot: &PyRobot,
    axes: Vec<Vec<f64>>,
    f_min: f64,
    f_max: f64,
    forces: Vec<Vec<f64>>,
    threads: usize,
    progress: Option<Bound<'py, PyAny>>,
) -> PyResult<Bound<'py, PyDict>> {
    guard(|| {
        let interrupt = xjoint::Interrupt::new();
        let options =
            xjoint::analysis::WorkspaceOptions { f_min, f_max, forces, threads, interrupt: Some(interrupt.clone()), ..Default::default() };
        let r = &robot.inner;
        let (kind, map) =
            interruptible(py, &interrupt, progress.as_ref(), || xjoint::analysis::feasible_workspace_map(r, &axes, &options))?;
        let d = PyDict::new(py);
        d.set_item("kind", kind.name())?;
        d.set_item("share", map.feasible_share())?;
        d.set_item("area", map.feasible_area())?;
        d.set_item("shape", map.shape)?;
        d.set_item("feasible", map.feasible)?;
        d.set_item("margin", map.margin)?;
        d.set_item("max_tension", map.max_tension)?;
        d.set_item("stiffness", map.stiffness)?;
        d.set_item("alpha", map.alpha)?;
        d.set_item("ee", map.ee)?;
        Ok(d)
    })
}

/// The vertices of the force box [-f_x, f_x] x [-f_y, f_y].
#[pyfunction]
pub(crate) fn box_vertices(f_x: f64, f_y: f64) -> PyResult<Vec<Vec<f64>>> {
    guard(|| Ok(xjoint::analysis::box_vertices(f_x, f_y)))
}

/// Names of the stability-map point statuses, indexed by their codes.
#[pyfunction]
pub(crate) fn map_status_names() -> PyResult<Vec<&'static str>> {
    guard(|| Ok(xjoint::analysis::maps::PointStatus::ALL.iter().map(|s| s.name()).collect()))
}

/// "wrench-feasible" (fully actuated) or "tension-feasible" (underactuated).
#[pyfunction]
pub(crate) fn workspace_kind(robot: &PyRobot) -> PyResult<&'static str> {
    guard(|| Ok(xjoint::analysis::workspace_kind(&robot.inner).name()))
}
