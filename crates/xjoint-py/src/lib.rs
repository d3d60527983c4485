//! Python bindings of the xjoint core: conversion and error mapping only.
//! The public Python API (NumPy arrays, keyword options) lives in `python/xjoint`.

use pyo3::exceptions::PyValueError;
use pyo3::prelude::*;
use pyo3::types::PyDict;

pyo3::create_exception!(_native, XjointError, PyValueError, "An error reported by the xjoint core.");

fn to_py(e: xjoint::Error) -> PyErr {
    XjointError::new_err(e.to_string())
}

fn matrix_rows(m: &nalgebra::DMatrix<f64>) -> Vec<Vec<f64>> {
    (0..m.nrows()).map(|r| (0..m.ncols()).map(|c| m[(r, c)]).collect()).collect()
}

fn d2(x: xjoint::D2) -> (f64, f64, f64) {
    (x.v, x.d1, x.d2)
}

/// A validated X-joint robot (immutable).
#[pyclass(frozen, name = "Robot", module = "xjoint._native")]
struct PyRobot {
    inner: xjoint::Robot,
}

#[pymethods]
impl PyRobot {
    /// Reads a robot from TOML text; `origin` names it in error messages.
    #[staticmethod]
    #[pyo3(signature = (text, origin = "<string>"))]
    fn from_toml(text: &str, origin: &str) -> PyResult<Self> {
        xjoint::Robot::from_toml_str(text, origin).map(|inner| PyRobot { inner }).map_err(to_py)
    }

    /// Loads a built-in preset by name.
    #[staticmethod]
    fn preset(name: &str) -> PyResult<Self> {
        xjoint::presets::load(name).map(|inner| PyRobot { inner }).map_err(to_py)
    }

    /// A generated chain of X-joints (one left cable, n_cables - 1 right cables on metamodules).
    #[staticmethod]
    fn chain(n_joints: usize, n_cables: usize) -> PyResult<Self> {
        xjoint::presets::chain(n_joints, n_cables).map(|inner| PyRobot { inner }).map_err(to_py)
    }

    #[getter]
    fn name(&self) -> String {
        self.inner.name().to_string()
    }

    #[getter]
    fn n_joints(&self) -> usize {
        self.inner.n_joints()
    }

    #[getter]
    fn n_cables(&self) -> usize {
        self.inner.n_cables()
    }

    /// The description as TOML text (every value resolved as written).
    fn to_toml(&self) -> String {
        self.inner.spec().to_toml_string()
    }

    /// [(name, colour, side, attach (0-based), [segment case per joint], [route word per joint])]
    fn cables(&self) -> Vec<(String, String, String, usize, Vec<String>, Vec<String>)> {
        self.inner
            .cables()
            .iter()
            .map(|c| {
                let side = match c.side {
                    xjoint::Side::Left => "left",
                    xjoint::Side::Right => "right",
                };
                (
                    c.name.clone(),
                    c.color.clone(),
                    side.to_string(),
                    c.attach,
                    c.segments.iter().map(|s| s.case().to_string()).collect(),
                    c.segments.iter().map(|s| s.word().to_string()).collect(),
                )
            })
            .collect()
    }

    fn end_effector(&self, alpha: Vec<f64>) -> PyResult<Vec<f64>> {
        self.inner.end_effector(&alpha).map(|e| e.to_vec()).map_err(to_py)
    }

    fn cable_lengths(&self, alpha: Vec<f64>) -> PyResult<Vec<f64>> {
        self.inner.cable_lengths(&alpha).map_err(to_py)
    }

    fn motor_angles(&self, alpha: Vec<f64>) -> PyResult<Vec<f64>> {
        self.inner.motor_angles(&alpha).map_err(to_py)
    }

    /// Everything one evaluation gives, as a dict of lists.
    fn evaluate<'py>(&self, py: Python<'py>, alpha: Vec<f64>, alpha_dot: Vec<f64>) -> PyResult<Bound<'py, PyDict>> {
        let mut ws = self.inner.workspace();
        self.inner.update(&mut ws, &alpha, &alpha_dot).map_err(to_py)?;
        let out = PyDict::new(py);
        out.set_item("mass", matrix_rows(&ws.mass))?;
        out.set_item("bias", ws.bias.as_slice().to_vec())?;
        out.set_item("coriolis", ws.coriolis.as_slice().to_vec())?;
        out.set_item("potential_gradient", ws.potential_gradient.as_slice().to_vec())?;
        out.set_item("friction", ws.friction.as_slice().to_vec())?;
        out.set_item("potential_energy", ws.potential_energy)?;
        out.set_item("lengths", ws.lengths.as_slice().to_vec())?;
        out.set_item("z", matrix_rows(&ws.z))?;
        out.set_item("z_dot_t_alpha_dot", ws.z_dot_t_alpha_dot.as_slice().to_vec())?;
        out.set_item("ee", ws.ee.as_slice().to_vec())?;
        out.set_item("jacobian", matrix_rows(&ws.jacobian))?;
        out.set_item("jacobian_dot_alpha_dot", ws.jacobian_dot_alpha_dot.as_slice().to_vec())?;
        Ok(out)
    }

    #[pyo3(signature = (alpha, alpha_dot, tensions, f_ext = None))]
    fn forward_dynamics(
        &self,
        alpha: Vec<f64>,
        alpha_dot: Vec<f64>,
        tensions: Vec<f64>,
        f_ext: Option<Vec<f64>>,
    ) -> PyResult<Vec<f64>> {
        self.inner.forward_dynamics(&alpha, &alpha_dot, &tensions, f_ext.as_deref()).map_err(to_py)
    }

    fn inverse_dynamics(&self, alpha: Vec<f64>, alpha_dot: Vec<f64>, alpha_ddot: Vec<f64>) -> PyResult<Vec<f64>> {
        self.inner.inverse_dynamics(&alpha, &alpha_dot, &alpha_ddot).map_err(to_py)
    }

    fn kinetic_energy(&self, alpha: Vec<f64>, alpha_dot: Vec<f64>) -> PyResult<f64> {
        self.inner.kinetic_energy(&alpha, &alpha_dot).map_err(to_py)
    }

    fn potential_energy(&self, alpha: Vec<f64>) -> PyResult<f64> {
        self.inner.potential_energy(&alpha).map_err(to_py)
    }

    /// Per joint: dict of (value, d/dalpha, d2/dalpha2) for h, l_left, l_right, phi, psi.
    fn joint_geometry<'py>(&self, py: Python<'py>, alpha: Vec<f64>) -> PyResult<Vec<Bound<'py, PyDict>>> {
        let geos = self.inner.joint_geometries(&alpha).map_err(to_py)?;
        geos.iter()
            .map(|g| {
                let d = PyDict::new(py);
                d.set_item("h", d2(g.h))?;
                d.set_item("l_left", d2(g.l_left))?;
                d.set_item("l_right", d2(g.l_right))?;
                d.set_item("phi", d2(g.phi))?;
                d.set_item("psi", d2(g.psi))?;
                Ok(d)
            })
            .collect()
    }

    /// Per joint, world coordinates of the tips [A, B, C, D] (base left/right, top left/right).
    fn joint_points(&self, alpha: Vec<f64>) -> PyResult<Vec<[[f64; 2]; 4]>> {
        let pts = self.inner.joint_points(&alpha).map_err(to_py)?;
        Ok(pts.iter().map(|p| [p.a, p.b, p.c, p.d]).collect())
    }

    fn __repr__(&self) -> String {
        format!(
            "Robot('{}', n_joints={}, n_cables={})",
            self.inner.name(),
            self.inner.n_joints(),
            self.inner.n_cables()
        )
    }
}

/// Names of the built-in presets.
#[pyfunction]
fn presets() -> Vec<&'static str> {
    xjoint::presets::names()
}

/// TOML text of a built-in preset.
#[pyfunction]
fn preset_toml(name: &str) -> PyResult<&'static str> {
    xjoint::presets::text(name).map_err(to_py)
}

/// Joint angle from an encoder angle on the left (phi) or right (psi) diagonal bar (seed 001 Eq. 38).
#[pyfunction]
#[pyo3(signature = (angle, *, on_left_bar, diagonal_length, short_length))]
fn alpha_from_encoder(angle: f64, on_left_bar: bool, diagonal_length: f64, short_length: f64) -> f64 {
    xjoint::alpha_from_encoder(angle, on_left_bar, diagonal_length, short_length)
}

#[pymodule]
fn _native(m: &Bound<'_, PyModule>) -> PyResult<()> {
    m.add_class::<PyRobot>()?;
    m.add("XjointError", m.py().get_type::<XjointError>())?;
    m.add_function(wrap_pyfunction!(presets, m)?)?;
    m.add_function(wrap_pyfunction!(preset_toml, m)?)?;
    m.add_function(wrap_pyfunction!(alpha_from_encoder, m)?)?;
    Ok(())
}
