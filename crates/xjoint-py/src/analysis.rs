//! The analyses over a robot: the linearisations of a closed loop (state-space models), the
//! stability and workspace maps (arrays of the grid's shape), the tension distribution.

use numpy::PyArray2;
use pyo3::prelude::*;
use pyo3::types::PyDict;

use crate::control::PyController;
use crate::convert::{array1, array2, bad, grid_array, matrix, outputs, vector, vectors};
use crate::errors::{guard, interruptible, interruptible_short, to_py};
use crate::model::PyRobot;

/// A controller's core, as the linearisations take it (on the thread that runs them).
type Core<'a> = &'a mut (dyn xjoint::Controller + Send + Sync);

/// Where a closed loop is linearised: the joint angles, the controller's state, its
/// reference and the force on the end effector.
pub(crate) struct OperatingPoint<'a> {
    pub(crate) alpha0: &'a [f64],
    pub(crate) state0: &'a [f64],
    pub(crate) reference: xjoint::Reference<'a>,
    pub(crate) f_ext: Option<&'a [f64]>,
}

/// A state-space model as a dict of 2-D arrays and names.
fn state_space_dict<'py>(py: Python<'py>, ss: &xjoint::analysis::StateSpace) -> PyResult<Bound<'py, PyDict>> {
    let out = PyDict::new(py);
    for (key, m) in [("a", &ss.a), ("b", &ss.b), ("c", &ss.c), ("d", &ss.d)] {
        out.set_item(key, array2(py, m))?;
    }
    out.set_item("states", ss.states.clone())?;
    out.set_item("inputs", ss.inputs.clone())?;
    out.set_item("outputs", ss.outputs.clone())?;
    Ok(out)
}

/// The continuous-time model of plant + controller at `point` (`Controller.state_space`).
pub(crate) fn state_space<'py>(
    py: Python<'py>,
    robot: &xjoint::Robot,
    ctrl: Core<'_>,
    point: &OperatingPoint<'_>,
    contact: xjoint::analysis::Contact,
    eps: f64,
    progress: Option<&Bound<'py, PyAny>>,
) -> PyResult<Bound<'py, PyDict>> {
    let ss = interruptible_short(py, progress, |i| {
        xjoint::analysis::linearize_state_space(
            robot,
            &mut *ctrl,
            point.alpha0,
            point.state0,
            &point.reference,
            point.f_ext,
            contact,
            eps,
            Some(i),
        )
    })?;
    state_space_dict(py, &ss)
}

/// The closed-form state matrix of a task-space CTC / PCTC at a model equilibrium.
pub(crate) fn linearize_closed_form<'py>(
    py: Python<'py>,
    robot: &xjoint::Robot,
    ctrl: Core<'_>,
    alpha0: &[f64],
    tensions0: &[f64],
) -> PyResult<Bound<'py, PyArray2<f64>>> {
    let a = xjoint::analysis::linearize_task_controller(robot, ctrl, alpha0, tensions0).map_err(to_py)?;
    Ok(array2(py, &a))
}

/// The sampled closed loop over one control period (`Controller.linearize_discrete`).
#[allow(clippy::too_many_arguments)]
pub(crate) fn linearize_discrete<'py>(
    py: Python<'py>,
    robot: &xjoint::Robot,
    ctrl: Core<'_>,
    point: &OperatingPoint<'_>,
    period: f64,
    substeps: usize,
    eps: f64,
    progress: Option<&Bound<'py, PyAny>>,
) -> PyResult<Bound<'py, PyDict>> {
    let ss = interruptible_short(py, progress, |i| {
        xjoint::analysis::linearize_discrete_state_space(
            robot,
            &mut *ctrl,
            point.alpha0,
            point.state0,
            &point.reference,
            point.f_ext,
            period,
            substeps,
            eps,
            Some(i),
        )
    })?;
    state_space_dict(py, &ss)
}

/// Tension distribution for A f = Gamma with bounds: closed form for one degree
/// of redundancy and a null vector of one sign ("closed-form"), a QP otherwise ("qp").
/// Returns a dict.
#[pyfunction]
#[pyo3(signature = (a, gamma, lower, upper = None, *, saturate = false, method = "auto"))]
pub(crate) fn distribute_tensions<'py>(
    py: Python<'py>,
    a: &Bound<'py, PyAny>,
    gamma: &Bound<'py, PyAny>,
    lower: &Bound<'py, PyAny>,
    upper: Option<&Bound<'py, PyAny>>,
    saturate: bool,
    method: &str,
) -> PyResult<Bound<'py, PyDict>> {
    guard(|| {
        let a = matrix(a, "A")?;
        let gamma = vector(gamma, "gamma")?.to_vec();
        let lower = vector(lower, "lower")?.to_vec();
        let upper = match upper {
            Some(u) if !u.is_none() => Some(vector(u, "upper")?.to_vec()),
            _ => None,
        };
        let (m, nc) = a.shape();
        let closed = match method {
            "auto" => xjoint::closed_form_applies(&a).map_err(to_py)?,
            "closed-form" => true,
            "qp" => false,
            other => return Err(bad("method", format!("unknown '{other}'; use auto, closed-form or qp"))),
        };
        let out = PyDict::new(py);
        if closed {
            if m + 1 != nc {
                return Err(bad("A", format!("the closed form needs N_c - 1 equations for N_c cables, got {m} x {nc}")));
            }
            let policy = if saturate { xjoint::UpperBound::Saturate } else { xjoint::UpperBound::Fail };
            let mut tda = xjoint::Tda::new(nc);
            let d = tda.solve(&a, &gamma, &lower, upper.as_deref(), policy).map_err(to_py)?;
            out.set_item("tensions", array1(py, d.tensions.as_slice()))?;
            out.set_item("lam", d.lambda)?;
            out.set_item("min_cable", d.min_cable)?;
            out.set_item("saturated", array1(py, &d.saturated))?;
            out.set_item("null_vector", array1(py, d.null_vector.as_slice()))?;
            out.set_item("method", "closed-form")?;
        } else {
            if saturate {
                return Err(bad("saturate", "only the closed form saturates; the QP enforces the upper bounds".into()));
            }
            let mut qp = xjoint::QpTda::new(m, nc, upper.is_some()).map_err(to_py)?;
            let f = qp.solve(&a, &gamma, &lower, upper.as_deref()).map_err(to_py)?;
            let min_cable = (0..nc).min_by(|x, y| (f[*x] - lower[*x]).total_cmp(&(f[*y] - lower[*y])));
            out.set_item("tensions", array1(py, f.as_slice()))?;
            out.set_item("lam", None::<f64>)?;
            out.set_item("min_cable", min_cable)?;
            out.set_item("saturated", array1(py, &vec![false; nc]))?;
            out.set_item("null_vector", array1::<f64>(py, &[]))?;
            out.set_item("method", "qp")?;
        }
        Ok(out)
    })
}

/// Stability map over a grid of reduced angles (radians), in parallel; returns arrays of
/// the grid's shape. Ctrl-C stops it; `progress(done, total)` counts the grid points.
#[pyfunction]
#[pyo3(signature = (robot, controller, outputs, axes, *, f_min = 10.0, threads = 0, progress = None,
                    structural_zeros = 0, closed_form = true, refine = None))]
#[allow(clippy::too_many_arguments)]
pub(crate) fn stability_map<'py>(
    py: Python<'py>,
    robot: &PyRobot,
    controller: &PyController,
    outputs: &str,
    axes: &Bound<'py, PyAny>,
    f_min: f64,
    threads: usize,
    progress: Option<Bound<'py, PyAny>>,
    structural_zeros: usize,
    closed_form: bool,
    refine: Option<usize>,
) -> PyResult<Bound<'py, PyDict>> {
    guard(|| {
        let out = self::outputs(outputs)?;
        let axes = vectors(axes, "axes")?;
        let interrupt = xjoint::Interrupt::new();
        let options = xjoint::analysis::maps::MapOptions {
            f_min,
            threads,
            structural_zeros,
            closed_form,
            interrupt: Some(interrupt.clone()),
            refine,
            ..Default::default()
        };
        let ctrl_guard = controller.read()?;
        let (robot, ctrl) = (&robot.inner, ctrl_guard.as_ref());
        let map = interruptible(py, &interrupt, progress.as_ref(), || {
            xjoint::analysis::maps::reduced_angle_map(robot, ctrl, out, &axes, &options)
        })?;
        let shape = map.shape.clone();
        let d = PyDict::new(py);
        d.set_item("shape", shape.clone())?;
        d.set_item("max_real", grid_array(py, map.max_real, &shape, &[])?)?;
        d.set_item("feasible", grid_array(py, map.feasible, &shape, &[])?)?;
        d.set_item("det_jc", grid_array(py, map.det_jc, &shape, &[])?)?;
        d.set_item("alpha", grid_array(py, map.alpha, &shape, &[robot.n_joints()])?)?;
        d.set_item("status", grid_array(py, map.status.iter().map(|s| *s as u8).collect(), &shape, &[])?)?;
        d.set_item("evaluated", grid_array(py, map.evaluated, &shape, &[])?)?;
        Ok(d)
    })
}

/// The wrench-feasible workspace (fully actuated robots, axes over the joint angles) or
/// the tension-feasible workspace (underactuated, axes over the reduced angles), as arrays
/// of the grid's shape. Ctrl-C stops it; `progress(done, total)` counts the grid points.
#[pyfunction]
#[pyo3(signature = (robot, axes, *, f_min = 10.0, f_max = 100.0, forces = None, threads = 0, progress = None, refine = None))]
#[allow(clippy::too_many_arguments)]
pub(crate) fn feasible_workspace<'py>(
    py: Python<'py>,
    robot: &PyRobot,
    axes: &Bound<'py, PyAny>,
    f_min: f64,
    f_max: f64,
    forces: Option<&Bound<'py, PyAny>>,
    threads: usize,
    progress: Option<Bound<'py, PyAny>>,
    refine: Option<usize>,
) -> PyResult<Bound<'py, PyDict>> {
    guard(|| {
        let axes = vectors(axes, "axes")?;
        let forces = match forces {
            Some(f) if !f.is_none() => vectors(f, "forces")?,
            _ => Vec::new(),
        };
        let interrupt = xjoint::Interrupt::new();
        let options = xjoint::analysis::WorkspaceOptions {
            f_min,
            f_max,
            forces,
            threads,
            interrupt: Some(interrupt.clone()),
            refine,
            ..Default::default()
        };
        let r = &robot.inner;
        let (kind, map) =
            interruptible(py, &interrupt, progress.as_ref(), || xjoint::analysis::feasible_workspace_map(r, &axes, &options))?;
        let (share, area, shape) = (map.feasible_share(), map.feasible_area(), map.shape.clone());
        let d = PyDict::new(py);
        d.set_item("kind", kind.name())?;
        d.set_item("share", share)?;
        d.set_item("area", area)?;
        d.set_item("shape", shape.clone())?;
        d.set_item("feasible", grid_array(py, map.feasible, &shape, &[])?)?;
        d.set_item("margin", grid_array(py, map.margin, &shape, &[])?)?;
        d.set_item("max_tension", grid_array(py, map.max_tension, &shape, &[])?)?;
        d.set_item("stiffness", grid_array(py, map.stiffness, &shape, &[])?)?;
        d.set_item("alpha", grid_array(py, map.alpha, &shape, &[r.n_joints()])?)?;
        d.set_item("ee", grid_array(py, map.ee, &shape, &[3])?)?;
        d.set_item("evaluated", grid_array(py, map.evaluated, &shape, &[])?)?;
        Ok(d)
    })
}

/// The vertices of the force box [-f_x, f_x] x [-f_y, f_y], one per row.
#[pyfunction]
pub(crate) fn box_vertices(py: Python<'_>, f_x: f64, f_y: f64) -> PyResult<Bound<'_, PyArray2<f64>>> {
    guard(|| {
        let v = xjoint::analysis::box_vertices(f_x, f_y);
        let width = v.first().map_or(2, Vec::len);
        crate::convert::array_of_rows(py, &v, width)
    })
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
