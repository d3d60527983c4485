//! Motion planning: the natural cubic spline of a path's waypoints and the time-optimal path
//! parameterisation of the core (`xjoint::plan`), NumPy arrays in and out.

use numpy::{PyArray1, PyArray2, PyArrayMethods};
use pyo3::prelude::*;
use pyo3::types::PyDict;

use crate::convert::{array1, optional_vector, rows, slice, vector};
use crate::errors::{guard, to_py};
use crate::model::PyRobot;

/// A row-major (rows x width) array of `values`.
fn table<'py>(py: Python<'py>, values: Vec<f64>, width: usize) -> PyResult<Bound<'py, PyArray2<f64>>> {
    let rows = values.len() / width.max(1);
    PyArray1::from_vec(py, values).reshape([rows, width])
}

/// The rows of a 2-D argument flattened row-major, and their width: `width` values each when
/// given, else the first row's (an error naming the argument otherwise).
fn flat(ob: &Bound<'_, PyAny>, name: &str, width: Option<usize>) -> PyResult<(Vec<f64>, usize)> {
    let r = rows(ob, name)?;
    let width = width.unwrap_or_else(|| r.first().map_or(0, Vec::len));
    if let Some(k) = r.iter().position(|row| row.len() != width) {
        return Err(crate::convert::bad(name, format!("expected rows of {width} values, row {k} has {}", r[k].len())));
    }
    Ok((r.concat(), width))
}

/// q, dq/ds, d2q/ds2 at `grid` of the natural cubic spline through `waypoints` (K x n) at
/// `knots` (K values; None: uniform on [0, 1]).
#[pyfunction]
#[pyo3(signature = (waypoints, grid, knots = None))]
pub(crate) fn spline_path<'py>(
    py: Python<'py>,
    waypoints: &Bound<'py, PyAny>,
    grid: &Bound<'py, PyAny>,
    knots: Option<&Bound<'py, PyAny>>,
) -> PyResult<[Bound<'py, PyArray2<f64>>; 3]> {
    guard(|| {
        let (w, n) = flat(waypoints, "waypoints", None)?;
        let grid = vector(grid, "grid")?;
        let knots = optional_vector(knots, "s (waypoints)")?;
        let path = xjoint::plan::JointPath::from_waypoints(n, &w, slice(&knots), grid.as_slice()).map_err(to_py)?;
        Ok([table(py, path.q().to_vec(), n)?, table(py, path.q_s().to_vec(), n)?, table(py, path.q_ss().to_vec(), n)?])
    })
}

/// The time-optimal parameterisation of the path (s, q, q_s, q_ss at its grid points) from rest
/// to rest; a dict of arrays (s, s_dot, s_ddot, t, tensions, q, q_dot, q_ddot) and the duration.
#[pyfunction]
#[pyo3(signature = (robot, s, q, q_s, q_ss, *, t_min, t_max, velocity_limit = None, motor_speed_limit = None))]
#[allow(clippy::too_many_arguments)]
pub(crate) fn time_optimal<'py>(
    py: Python<'py>,
    robot: &PyRobot,
    s: &Bound<'py, PyAny>,
    q: &Bound<'py, PyAny>,
    q_s: &Bound<'py, PyAny>,
    q_ss: &Bound<'py, PyAny>,
    t_min: &Bound<'py, PyAny>,
    t_max: &Bound<'py, PyAny>,
    velocity_limit: Option<&Bound<'py, PyAny>>,
    motor_speed_limit: Option<&Bound<'py, PyAny>>,
) -> PyResult<Bound<'py, PyDict>> {
    guard(|| {
        let r = &robot.inner;
        let (n, m) = (r.n_joints(), r.n_cables());
        let path = xjoint::plan::JointPath::new(
            n,
            vector(s, "path.s")?.to_vec(),
            flat(q, "path.q", Some(n))?.0,
            flat(q_s, "path.q_s", Some(n))?.0,
            flat(q_ss, "path.q_ss", Some(n))?.0,
        )
        .map_err(to_py)?;
        let limits = xjoint::plan::PathLimits {
            t_min: vector(t_min, "t_min")?.to_vec(),
            t_max: vector(t_max, "t_max")?.to_vec(),
            joint_velocity: optional_vector(velocity_limit, "velocity_limit")?.map(|v| v.to_vec()),
            motor_speed: optional_vector(motor_speed_limit, "motor_speed_limit")?.map(|v| v.to_vec()),
        };
        let plan = py.detach(|| r.time_optimal(&path, &limits)).map_err(to_py)?;
        let d = PyDict::new(py);
        d.set_item("s", array1(py, &plan.s))?;
        d.set_item("s_dot", array1(py, &plan.s_dot))?;
        d.set_item("s_ddot", array1(py, &plan.s_ddot))?;
        d.set_item("t", array1(py, &plan.t))?;
        d.set_item("duration", plan.duration)?;
        d.set_item("tensions", table(py, plan.tensions, m)?)?;
        d.set_item("q", table(py, plan.q, n)?)?;
        d.set_item("q_dot", table(py, plan.q_dot, n)?)?;
        d.set_item("q_ddot", table(py, plan.q_ddot, n)?)?;
        Ok(d)
    })
}

/// Adds this file's functions to the module.
pub(crate) fn register(m: &Bound<'_, PyModule>) -> PyResult<()> {
    m.add_function(wrap_pyfunction!(spline_path, m)?)?;
    m.add_function(wrap_pyfunction!(time_optimal, m)?)?;
    Ok(())
}
