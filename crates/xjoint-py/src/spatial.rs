//! Spatial robots (`xjoint::SpatialRobot`): read and validated once, pickled as their validated
//! description (JSON), evaluated from NumPy arrays into NumPy arrays.

use numpy::{PyArray1, PyArrayMethods};
use pyo3::prelude::*;
use pyo3::types::{PyBytes, PyDict};

use crate::convert::{array1, array2, optional_vector, vector};
use crate::errors::{guard, to_py};
use crate::model::{cable_rows, joint_geometry_dicts, parameters_dict, CableRow};

/// A validated spatial X-joint robot (immutable): joint planes, an optional revolute base,
/// tendons around the axis. `==` is the core's, the hash its fingerprint.
#[pyclass(frozen, eq, name = "SpatialRobot", module = "xjoint._native")]
pub(crate) struct PySpatialRobot {
    inner: xjoint::SpatialRobot,
}

impl PartialEq for PySpatialRobot {
    fn eq(&self, other: &Self) -> bool {
        self.inner == other.inner
    }
}

fn wrap(r: xjoint::Result<xjoint::SpatialRobot>) -> PyResult<PySpatialRobot> {
    r.map(|inner| PySpatialRobot { inner }).map_err(to_py)
}

#[pymethods]
impl PySpatialRobot {
    /// Reads a spatial robot from TOML text; `origin` names it in error messages.
    #[staticmethod]
    #[pyo3(signature = (text, origin = "<string>"))]
    fn from_toml(text: &str, origin: &str) -> PyResult<Self> {
        guard(|| wrap(xjoint::SpatialRobot::from_toml_str(text, origin)))
    }

    /// Loads a built-in spatial preset by name.
    #[staticmethod]
    fn preset(name: &str) -> PyResult<Self> {
        guard(|| wrap(xjoint::SpatialRobot::preset(name)))
    }

    /// The planar robot `robot` as a spatial one (every plane 0, no base).
    #[staticmethod]
    fn from_planar(robot: PyRef<'_, crate::model::PyRobot>) -> PyResult<Self> {
        guard(|| wrap(xjoint::SpatialRobot::from_planar(&robot.inner)))
    }

    /// Pickles as (_spatial_robot_from_state, (the validated description as JSON,)).
    fn __reduce__<'py>(&self, py: Python<'py>) -> PyResult<(Bound<'py, PyAny>, (Bound<'py, PyBytes>,))> {
        guard(|| {
            let state = serde_json::to_vec(self.inner.spec()).map_err(|e| {
                to_py(xjoint::Error::Numerical { quantity: "state".into(), reason: format!("the description did not serialise: {e}") })
            })?;
            Ok((py.import("xjoint._native")?.getattr("_spatial_robot_from_state")?, (PyBytes::new(py, &state),)))
        })
    }

    fn __hash__(&self) -> PyResult<u64> {
        guard(|| Ok(self.inner.fingerprint()))
    }

    #[getter]
    fn name(&self) -> PyResult<String> {
        guard(|| Ok(self.inner.name().to_string()))
    }

    #[getter]
    fn n_joints(&self) -> PyResult<usize> {
        guard(|| Ok(self.inner.n_joints()))
    }

    #[getter]
    fn n_cables(&self) -> PyResult<usize> {
        guard(|| Ok(self.inner.n_cables()))
    }

    /// Length of the state q ((psi, alpha) with a base, alpha without).
    #[getter]
    fn n_dof(&self) -> PyResult<usize> {
        guard(|| Ok(self.inner.n_dof()))
    }

    #[getter]
    fn has_base(&self) -> PyResult<bool> {
        guard(|| Ok(self.inner.base().is_some()))
    }

    /// The description as TOML text.
    fn to_toml(&self) -> PyResult<String> {
        guard(|| Ok(self.inner.spec().to_toml_string()))
    }

    /// The in-plane parameters (as `Robot.parameters`) under "planar", and the spatial ones:
    /// "joint_planes" [rad], "gravity" (3), "base" (None or a dict: axis, inertia, viscous,
    /// torque_max), "tendons" (per cable None or a dict: angle [rad], radius [m]).
    fn parameters<'py>(&self, py: Python<'py>) -> PyResult<Bound<'py, PyDict>> {
        guard(|| {
            let d = PyDict::new(py);
            d.set_item("planar", parameters_dict(py, self.inner.planar())?)?;
            d.set_item("joint_planes", array1(py, self.inner.planes()))?;
            d.set_item("gravity", array1(py, self.inner.gravity().as_slice()))?;
            match self.inner.base() {
                None => d.set_item("base", py.None())?,
                Some(b) => {
                    let base = PyDict::new(py);
                    base.set_item("axis", array1(py, b.axis.as_slice()))?;
                    base.set_item("inertia", b.inertia)?;
                    base.set_item("viscous", b.viscous)?;
                    base.set_item("torque_max", b.torque_max)?;
                    d.set_item("base", base)?;
                }
            }
            let tendons: Vec<Option<Bound<'py, PyDict>>> = self
                .inner
                .tendons()
                .iter()
                .map(|t| {
                    t.map(|t| -> PyResult<Bound<'py, PyDict>> {
                        let e = PyDict::new(py);
                        e.set_item("angle", t.angle)?;
                        e.set_item("radius", t.radius)?;
                        Ok(e)
                    })
                    .transpose()
                })
                .collect::<PyResult<_>>()?;
            d.set_item("tendons", tendons)?;
            Ok(d)
        })
    }

    /// The cables, as `Robot.cables`' rows.
    fn cables(&self) -> PyResult<Vec<CableRow>> {
        guard(|| Ok(cable_rows(self.inner.planar())))
    }

    /// The joint geometry at alpha (as `Robot.joint_geometry`).
    fn joint_geometry<'py>(&self, py: Python<'py>, alpha: &Bound<'py, PyAny>) -> PyResult<Vec<Bound<'py, PyDict>>> {
        guard(|| joint_geometry_dicts(py, self.inner.planar(), vector(alpha, "alpha")?.as_slice()))
    }

    /// The variable part of every cable length at alpha [m].
    fn cable_lengths<'py>(&self, py: Python<'py>, alpha: &Bound<'py, PyAny>) -> PyResult<Bound<'py, PyArray1<f64>>> {
        guard(|| Ok(array1(py, &self.inner.planar().cable_lengths(vector(alpha, "alpha")?.as_slice()).map_err(to_py)?)))
    }

    /// Everything one evaluation gives at (q, q_dot) (q_dot None: at rest), as a dict of arrays.
    #[pyo3(signature = (q, q_dot = None))]
    fn evaluate<'py>(&self, py: Python<'py>, q: &Bound<'py, PyAny>, q_dot: Option<&Bound<'py, PyAny>>) -> PyResult<Bound<'py, PyDict>> {
        guard(|| {
            let q = vector(q, "q")?;
            let v = optional_vector(q_dot, "q_dot")?;
            let zeros = vec![0.0; self.inner.n_dof()];
            let v = v.as_ref().map_or(zeros.as_slice(), |v| v.as_slice());
            let mut data = self.inner.create_data();
            self.inner.evaluate(&mut data, q.as_slice(), v).map_err(to_py)?;
            let d = PyDict::new(py);
            d.set_item("mass", array2(py, &data.mass))?;
            d.set_item("bias", array1(py, data.bias.as_slice()))?;
            d.set_item("z", array2(py, &data.z))?;
            d.set_item("lengths", array1(py, data.lengths.as_slice()))?;
            d.set_item("ee_position", array1(py, data.ee_position.as_slice()))?;
            d.set_item("ee_rotation", array2(py, &nalgebra::DMatrix::from_iterator(3, 3, data.ee_rotation.iter().copied())))?;
            d.set_item("jacobian", array2(py, &data.jacobian))?;
            d.set_item("jacobian_dot_q_dot", array1(py, data.jacobian_dot_q_dot.as_slice()))?;
            d.set_item("potential_energy", data.potential_energy)?;
            d.set_item("kinetic_energy", data.kinetic_energy)?;
            Ok(d)
        })
    }

    /// q_ddot under cable tensions [N] and the base motor's torque [N m].
    #[pyo3(signature = (q, q_dot, tensions, base_torque = 0.0))]
    fn forward_dynamics<'py>(
        &self,
        py: Python<'py>,
        q: &Bound<'py, PyAny>,
        q_dot: &Bound<'py, PyAny>,
        tensions: &Bound<'py, PyAny>,
        base_torque: f64,
    ) -> PyResult<Bound<'py, PyArray1<f64>>> {
        guard(|| {
            let (q, v, f) = (vector(q, "q")?, vector(q_dot, "q_dot")?, vector(tensions, "tensions")?);
            let mut data = self.inner.create_data();
            let qdd = self.inner.forward_dynamics(&mut data, q.as_slice(), v.as_slice(), f.as_slice(), base_torque).map_err(to_py)?;
            Ok(array1(py, &qdd))
        })
    }

    /// The homogeneous transforms of links 0..n at q, shape (n_joints + 1, 4, 4).
    fn link_frames<'py>(&self, py: Python<'py>, q: &Bound<'py, PyAny>) -> PyResult<Bound<'py, PyAny>> {
        guard(|| {
            let frames = self.inner.link_frames(vector(q, "q")?.as_slice()).map_err(to_py)?;
            // nalgebra is column-major: row-major 4 x 4 blocks for NumPy
            let flat: Vec<f64> = frames.iter().flat_map(|t| t.transpose().as_slice().to_vec()).collect();
            Ok(PyArray1::from_vec(py, flat).reshape([frames.len(), 4, 4])?.into_any())
        })
    }

    /// (alpha, largest residual torque, iterations) of the tension-free relative equilibrium at
    /// base rate `omega` [rad/s] (the rest pose at 0), base angle `psi`, from `start`.
    #[pyo3(signature = (omega = 0.0, psi = 0.0, start = None))]
    fn relative_equilibrium<'py>(
        &self,
        py: Python<'py>,
        omega: f64,
        psi: f64,
        start: Option<&Bound<'py, PyAny>>,
    ) -> PyResult<(Bound<'py, PyArray1<f64>>, f64, usize)> {
        guard(|| {
            let start = optional_vector(start, "start")?;
            let r = self.inner.relative_equilibrium(omega, psi, start.as_ref().map(|s| s.as_slice())).map_err(to_py)?;
            Ok((array1(py, &r.alpha), r.residual, r.iterations))
        })
    }

    fn __repr__(&self) -> PyResult<String> {
        guard(|| {
            Ok(format!(
                "SpatialRobot('{}', n_joints={}, n_cables={}, base={})",
                self.inner.name(),
                self.inner.n_joints(),
                self.inner.n_cables(),
                self.inner.base().is_some()
            ))
        })
    }
}

/// Names of the built-in spatial presets.
#[pyfunction]
pub(crate) fn spatial_presets() -> PyResult<Vec<&'static str>> {
    guard(|| Ok(xjoint::SpatialRobot::preset_names()))
}

/// TOML text of a built-in spatial preset.
#[pyfunction]
pub(crate) fn spatial_preset_toml(name: &str) -> PyResult<&'static str> {
    guard(|| xjoint::SpatialRobot::preset_text(name).map_err(to_py))
}

/// Unpickles a spatial robot (see `SpatialRobot.__reduce__`).
#[pyfunction]
pub(crate) fn _spatial_robot_from_state(state: &[u8]) -> PyResult<PySpatialRobot> {
    guard(|| {
        let spec: xjoint::RobotSpec = serde_json::from_slice(state)
            .map_err(|e| crate::convert::bad("state", format!("not the state of a pickled spatial robot: {e}")))?;
        wrap(xjoint::SpatialRobot::from_spec(spec))
    })
}
