//! Stability maps of spatial robots (`xjoint::analysis::spatial_stability_map`): over two
//! outputs' targets or two joint angles, at rest or at a base rate; run without the GIL, Ctrl-C
//! stops it between cells.

use pyo3::prelude::*;
use pyo3::types::PyDict;

use crate::convert::{array1, bad, vector};
use crate::errors::{guard, interruptible};
use crate::spatial::{PySpatialController, PySpatialRobot};

/// The map as a dict: shape, omega, max_real, targets, q, tensions (flat, row-major), status
/// (codes of `spatial_map_status_names`), reasons (None or a string per cell).
#[pyfunction]
#[pyo3(signature = (robot, controller, kind, base, first, first_values, second, second_values, *, omega = 0.0, threads = 0, progress = None))]
#[allow(clippy::too_many_arguments)]
pub(crate) fn spatial_stability_map<'py>(
    py: Python<'py>,
    robot: PyRef<'py, PySpatialRobot>,
    controller: PyRef<'py, PySpatialController>,
    kind: &str,
    base: &Bound<'py, PyAny>,
    first: usize,
    first_values: &Bound<'py, PyAny>,
    second: usize,
    second_values: &Bound<'py, PyAny>,
    omega: f64,
    threads: usize,
    progress: Option<&Bound<'py, PyAny>>,
) -> PyResult<Bound<'py, PyDict>> {
    guard(|| {
        use xjoint::analysis::{SpatialGrid, SpatialMapOptions};
        let base = vector(base, "base")?.to_vec();
        let first = (first, vector(first_values, "axes.first")?.to_vec());
        let second = (second, vector(second_values, "axes.second")?.to_vec());
        let grid = match kind {
            "targets" => SpatialGrid::Targets { targets: base, first, second },
            "joints" => SpatialGrid::Joints { alpha: base, first, second },
            other => return Err(bad("kind", format!("'targets' or 'joints', got '{other}'"))),
        };
        let (r, c) = (robot.inner.clone(), controller.inner.clone());
        let interrupt = xjoint::Interrupt::new();
        let options = SpatialMapOptions { omega, threads, interrupt: Some(interrupt.clone()) };
        let map = interruptible(py, &interrupt, progress, || xjoint::analysis::spatial_stability_map(&r, &c, &grid, &options))?;
        let d = PyDict::new(py);
        d.set_item("shape", (map.shape[0], map.shape[1]))?;
        d.set_item("omega", map.omega)?;
        d.set_item("max_real", array1(py, &map.max_real))?;
        d.set_item("targets", array1(py, &map.targets))?;
        d.set_item("q", array1(py, &map.q))?;
        d.set_item("tensions", array1(py, &map.tensions))?;
        let codes: Vec<u8> = map.status.iter().map(|s| *s as u8).collect();
        d.set_item("status", array1(py, &codes))?;
        d.set_item("reasons", map.reasons.clone())?;
        Ok(d)
    })
}

/// The names of the cells' status codes, in the order of their codes.
#[pyfunction]
pub(crate) fn spatial_map_status_names() -> PyResult<Vec<&'static str>> {
    guard(|| Ok(xjoint::analysis::SpatialPointStatus::ALL.iter().map(|s| s.name()).collect()))
}

pub(crate) fn register(m: &Bound<'_, PyModule>) -> PyResult<()> {
    m.add_function(wrap_pyfunction!(spatial_stability_map, m)?)?;
    m.add_function(wrap_pyfunction!(spatial_map_status_names, m)?)?;
    Ok(())
}
