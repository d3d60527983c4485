//! Python bindings of the xjoint core: conversion and error mapping only, one file per area:
//! `errors` (the error mapping, the GIL-free runners of long calls), `convert` (NumPy arrays,
//! TOML values), `model` (the robot), `evaluation` (the arrays of one evaluation), `control`
//! (controllers, trajectories), `analysis` (linearisations, maps, tension distribution), `sim`
//! (simulation, sensors, estimators), `spatial` (spatial robots), `spatial_maps` (their stability maps), `contact` (contact along the body), `settings` (the controller settings schema), `plan` (time-optimal path parameterisation). The public Python API lives in `python/xjoint`.

use pyo3::prelude::*;

mod analysis;
mod contact;
mod control;
mod convert;
mod errors;
mod evaluation;
mod model;
mod plan;
mod settings;
mod sim;
mod spatial;
mod spatial_maps;

#[pymodule]
fn _native(m: &Bound<'_, PyModule>) -> PyResult<()> {
    m.add("__version__", env!("CARGO_PKG_VERSION"))?;
    m.add("XjointError", m.py().get_type::<errors::XjointError>())?;
    m.add("InternalError", m.py().get_type::<errors::InternalError>())?;
    m.add_function(wrap_pyfunction!(errors::_debug_panic, m)?)?;
    m.add_class::<model::PyRobot>()?;
    contact::register(m)?;
    m.add_class::<evaluation::PyEvaluation>()?;
    m.add_function(wrap_pyfunction!(model::_robot_from_state, m)?)?;
    m.add_function(wrap_pyfunction!(model::_toml_parses, m)?)?;
    m.add_function(wrap_pyfunction!(model::presets, m)?)?;
    m.add_function(wrap_pyfunction!(model::scenario_robots, m)?)?;
    m.add_function(wrap_pyfunction!(model::preset_toml, m)?)?;
    m.add_function(wrap_pyfunction!(model::replaceable, m)?)?;
    m.add_function(wrap_pyfunction!(model::metamodule_splits, m)?)?;
    m.add_function(wrap_pyfunction!(model::routing_strategies, m)?)?;
    m.add_function(wrap_pyfunction!(model::alpha_from_encoder, m)?)?;
    m.add_class::<spatial::PySpatialRobot>()?;
    m.add_function(wrap_pyfunction!(spatial::spatial_presets, m)?)?;
    m.add_function(wrap_pyfunction!(spatial::spatial_preset_toml, m)?)?;
    m.add_function(wrap_pyfunction!(spatial::_spatial_robot_from_state, m)?)?;
    m.add_class::<spatial::PySpatialController>()?;
    m.add_function(wrap_pyfunction!(spatial::simulate_spatial, m)?)?;
    m.add_function(wrap_pyfunction!(spatial::linearize_spatial, m)?)?;
    m.add_function(wrap_pyfunction!(spatial::linearize_spatial_contact, m)?)?;
    m.add_class::<spatial::PySpatialWall>()?;
    m.add_class::<spatial::PySpatialJointController>()?;
    m.add_class::<spatial::PySpatialForceController>()?;
    m.add_function(wrap_pyfunction!(spatial::omega_map, m)?)?;
    m.add_function(wrap_pyfunction!(spatial::target_map, m)?)?;
    m.add_class::<control::PyController>()?;
    m.add_function(wrap_pyfunction!(settings::controller_settings, m)?)?;
    m.add_class::<control::PyTrajectory>()?;
    m.add_function(wrap_pyfunction!(analysis::workspace_kind, m)?)?;
    m.add_function(wrap_pyfunction!(analysis::map_status_names, m)?)?;
    m.add_function(wrap_pyfunction!(analysis::stability_map, m)?)?;
    m.add_function(wrap_pyfunction!(analysis::feasible_workspace, m)?)?;
    m.add_function(wrap_pyfunction!(analysis::box_vertices, m)?)?;
    m.add_function(wrap_pyfunction!(analysis::distribute_tensions, m)?)?;
    m.add_class::<sim::PyWall>()?;
    m.add_class::<sim::PyJointStop>()?;
    m.add_class::<sim::PyPlantOptions>()?;
    m.add_class::<sim::PySensorOptions>()?;
    m.add_function(wrap_pyfunction!(sim::simulate, m)?)?;
    m.add_function(wrap_pyfunction!(sim::butterworth3, m)?)?;
    m.add_function(wrap_pyfunction!(sim::predict_elongations, m)?)?;
    m.add_function(wrap_pyfunction!(sim::estimate_joint_angles, m)?)?;
    m.add_function(wrap_pyfunction!(sim::dry_friction_sign, m)?)?;
    plan::register(m)?;
    spatial_maps::register(m)?;
    Ok(())
}
