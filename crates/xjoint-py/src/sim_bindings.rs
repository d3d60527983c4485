//! Bindings of the time-domain simulation (`xjoint::sim`).

use pyo3::prelude::*;
use pyo3::types::PyDict;

use crate::{to_py, PyController, PyRobot, PyTrajectory};

/// Closed-loop simulation; returns the log as a dict of lists.
#[pyfunction]
#[pyo3(signature = (robot, controller, trajectory, alpha0, *, duration, control_period = 1e-3, substeps = 10,
                    force_reference = None, wall = None, user_force = None))]
#[allow(clippy::too_many_arguments)]
pub(crate) fn simulate<'py>(
    py: Python<'py>,
    robot: &PyRobot,
    controller: &mut PyController,
    trajectory: &PyTrajectory,
    alpha0: Vec<f64>,
    duration: f64,
    control_period: f64,
    substeps: usize,
    force_reference: Option<Vec<f64>>,
    wall: Option<(f64, f64, f64, f64, f64)>,
    user_force: Option<(f64, f64)>,
) -> PyResult<Bound<'py, PyDict>> {
    let options = xjoint::sim::SimOptions {
        control_period,
        substeps,
        duration,
        wall: wall.map(|(position, normal_sign, stiffness, damping, friction)| xjoint::sim::Wall {
            position,
            normal_sign,
            stiffness,
            damping,
            friction,
        }),
        user_force: user_force.map(|(a, b)| [a, b]),
    };
    let log = xjoint::sim::simulate(
        &robot.inner,
        controller.inner.as_mut(),
        &trajectory.inner,
        force_reference.as_deref(),
        &alpha0,
        &options,
    )
    .map_err(to_py)?;
    let out = PyDict::new(py);
    out.set_item("t", log.t)?;
    out.set_item("alpha", log.alpha)?;
    out.set_item("alpha_dot", log.alpha_dot)?;
    out.set_item("ee", log.ee.iter().map(|e| e.to_vec()).collect::<Vec<_>>())?;
    out.set_item("q_d", log.q_d)?;
    out.set_item("tensions", log.tensions)?;
    out.set_item("f_ext", log.f_ext.iter().map(|e| e.to_vec()).collect::<Vec<_>>())?;
    out.set_item("saturated", log.saturated)?;
    out.set_item("in_contact", log.in_contact)?;
    out.set_item("stopped", log.stopped)?;
    Ok(out)
}

