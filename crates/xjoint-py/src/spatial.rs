//! Spatial robots (`xjoint::SpatialRobot`): read and validated once, pickled as their validated
//! description (JSON), evaluated from NumPy arrays into NumPy arrays; their task controller
//! (`SpatialController`), closed-loop simulation and stability (the linearisation at rest and in
//! steady rotation, the map over the base rate).

use numpy::{PyArray1, PyArrayMethods};
use pyo3::prelude::*;
use pyo3::types::PyDict;

use crate::convert::{array1, array2, optional_vector, vector};
use crate::errors::{guard, to_py};
use crate::model::{cable_rows, joint_geometry_dicts, parameters_dict, pickled, spec_of_state, CableRow, Pickled};

/// A validated spatial X-joint robot (immutable): joint planes, an optional revolute base,
/// tendons around the axis. `==` is the core's, the hash its fingerprint.
#[pyclass(frozen, eq, name = "SpatialRobot", module = "xjoint._native")]
pub(crate) struct PySpatialRobot {
    pub(crate) inner: xjoint::SpatialRobot,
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
    fn __reduce__<'py>(&self, py: Python<'py>) -> PyResult<Pickled<'py>> {
        guard(|| pickled(py, self.inner.spec(), "_spatial_robot_from_state"))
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
            d.set_item("z_dot_t_q_dot", array1(py, data.z_dot_t_q_dot.as_slice()))?;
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

    /// The equilibrium with minimum total tension holding `targets` ({output name: value}),
    /// tensions in [f_min, f_max] (f_max None: unbounded), the base turning at `omega`: a dict
    /// (q, tensions, base_torque, residual, iterations).
    #[pyo3(signature = (targets, f_min, f_max = None, omega = 0.0, start = None))]
    fn equilibrium<'py>(
        &self,
        py: Python<'py>,
        targets: Vec<(String, f64)>,
        f_min: f64,
        f_max: Option<f64>,
        omega: f64,
        start: Option<&Bound<'py, PyAny>>,
    ) -> PyResult<Bound<'py, PyDict>> {
        guard(|| {
            let targets = targets
                .iter()
                .map(|(name, v)| xjoint::control::SpatialOutput::parse(name).map(|o| (o, *v)))
                .collect::<xjoint::Result<Vec<_>>>()
                .map_err(to_py)?;
            let start = optional_vector(start, "start")?.map(|s| s.to_vec());
            let options = xjoint::model::spatial::SpatialEquilibriumOptions { f_min, f_max, omega, start };
            let e = py.detach(|| self.inner.equilibrium(&targets, &options)).map_err(to_py)?;
            let d = PyDict::new(py);
            d.set_item("q", array1(py, &e.q))?;
            d.set_item("tensions", array1(py, &e.tensions))?;
            d.set_item("base_torque", e.base_torque)?;
            d.set_item("residual", e.residual)?;
            d.set_item("iterations", e.iterations)?;
            Ok(d)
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
    guard(|| wrap(xjoint::SpatialRobot::from_spec(spec_of_state(state, "spatial robot")?)))
}

/// Task CTC or PCTC on a spatial robot (`xjoint::control::SpatialTaskController`).
#[pyclass(name = "SpatialController", module = "xjoint._native")]
pub(crate) struct PySpatialController {
    pub(crate) inner: xjoint::control::SpatialTaskController,
}

/// (values, rates) of the outputs.
type ValuesAndRates<'py> = (Bound<'py, PyArray1<f64>>, Bound<'py, PyArray1<f64>>);

fn reference<'a>(q: &'a [f64], q_dot: &'a [f64], q_ddot: &'a [f64]) -> xjoint::Reference<'a> {
    xjoint::Reference { q, q_dot, q_ddot, force: None }
}

#[pymethods]
impl PySpatialController {
    /// `law` ("pctc" or "task-ctc") on `outputs` (names among x, y, z, psi, xl, yl, zl) with
    /// the PID gains per output and the tension limits.
    #[new]
    #[pyo3(signature = (robot, law, outputs, kp, kd, ki, f_min, f_max = None))]
    #[allow(clippy::too_many_arguments)]
    fn new(
        robot: PyRef<'_, PySpatialRobot>,
        law: &str,
        outputs: Vec<String>,
        kp: Vec<f64>,
        kd: Vec<f64>,
        ki: Vec<f64>,
        f_min: f64,
        f_max: Option<f64>,
    ) -> PyResult<Self> {
        guard(|| {
            let law = match law {
                "pctc" => xjoint::TaskLaw::Pctc,
                "task-ctc" => xjoint::TaskLaw::Ctc,
                other => return Err(crate::convert::bad("law", format!("unknown law '{other}'; use \"pctc\" or \"task-ctc\""))),
            };
            let outputs =
                outputs.iter().map(|o| xjoint::control::SpatialOutput::parse(o)).collect::<xjoint::Result<Vec<_>>>().map_err(to_py)?;
            let gains = xjoint::Gains { kp, kd, ki };
            let limits = xjoint::TensionLimits { f_min, f_max };
            xjoint::control::SpatialTaskController::new(&robot.inner, law, &outputs, gains, limits)
                .map(|inner| PySpatialController { inner })
                .map_err(to_py)
        })
    }

    /// The controlled coordinates' names.
    #[getter]
    fn outputs(&self) -> PyResult<Vec<&'static str>> {
        guard(|| Ok(self.inner.outputs().iter().map(|o| o.name()).collect()))
    }

    /// The integral of the task error.
    #[getter]
    fn get_state<'py>(&self, py: Python<'py>) -> PyResult<Bound<'py, PyArray1<f64>>> {
        guard(|| Ok(array1(py, self.inner.state())))
    }

    #[setter]
    fn set_state(&mut self, state: Vec<f64>) -> PyResult<()> {
        guard(|| self.inner.set_state(&state).map_err(to_py))
    }

    /// The outputs' values and rates at (q, q_dot).
    fn task_values<'py>(&mut self, py: Python<'py>, q: &Bound<'py, PyAny>, q_dot: &Bound<'py, PyAny>) -> PyResult<ValuesAndRates<'py>> {
        guard(|| {
            let (q, v) = (vector(q, "q")?, vector(q_dot, "q_dot")?);
            let (y, yd) = self.inner.task_values(q.as_slice(), v.as_slice()).map_err(to_py)?;
            Ok((array1(py, y), array1(py, yd)))
        })
    }

    /// One control period: (tensions [N], base torque [N m]).
    #[pyo3(signature = (q, q_dot, r_q, r_q_dot, r_q_ddot, dt))]
    #[allow(clippy::too_many_arguments)]
    fn step<'py>(
        &mut self,
        py: Python<'py>,
        q: &Bound<'py, PyAny>,
        q_dot: &Bound<'py, PyAny>,
        r_q: &Bound<'py, PyAny>,
        r_q_dot: &Bound<'py, PyAny>,
        r_q_ddot: &Bound<'py, PyAny>,
        dt: f64,
    ) -> PyResult<(Bound<'py, PyArray1<f64>>, f64)> {
        guard(|| {
            let (q, v) = (vector(q, "q")?, vector(q_dot, "q_dot")?);
            let (rq, rv, ra) = (vector(r_q, "reference q")?, vector(r_q_dot, "reference q_dot")?, vector(r_q_ddot, "reference q_ddot")?);
            self.inner.step(q.as_slice(), v.as_slice(), &reference(rq.as_slice(), rv.as_slice(), ra.as_slice()), dt).map_err(to_py)?;
            Ok((array1(py, self.inner.tensions()), self.inner.base_torque()))
        })
    }

    /// The inputs without advancing the state: (tensions [N], base torque [N m]).
    fn output<'py>(
        &mut self,
        py: Python<'py>,
        q: &Bound<'py, PyAny>,
        q_dot: &Bound<'py, PyAny>,
        r_q: &Bound<'py, PyAny>,
        r_q_dot: &Bound<'py, PyAny>,
        r_q_ddot: &Bound<'py, PyAny>,
    ) -> PyResult<(Bound<'py, PyArray1<f64>>, f64)> {
        guard(|| {
            let (q, v) = (vector(q, "q")?, vector(q_dot, "q_dot")?);
            let (rq, rv, ra) = (vector(r_q, "reference q")?, vector(r_q_dot, "reference q_dot")?, vector(r_q_ddot, "reference q_ddot")?);
            self.inner.output(q.as_slice(), v.as_slice(), &reference(rq.as_slice(), rv.as_slice(), ra.as_slice())).map_err(to_py)?;
            Ok((array1(py, self.inner.tensions()), self.inner.base_torque()))
        })
    }
}

fn rows_array<'py>(py: Python<'py>, rows: &[Vec<f64>]) -> PyResult<Bound<'py, PyAny>> {
    let width = rows.first().map_or(0, |r| r.len());
    Ok(crate::convert::array_of_rows(py, rows, width)?.into_any())
}

/// The closed loop of a spatial robot (`xjoint::sim::simulate_spatial`): a dict of arrays.
#[pyfunction]
#[pyo3(signature = (robot, controller, trajectory, q0, q_dot0, *, duration, control_period, plant_step, spin = 0.0))]
#[allow(clippy::too_many_arguments)]
pub(crate) fn simulate_spatial<'py>(
    py: Python<'py>,
    robot: PyRef<'py, PySpatialRobot>,
    mut controller: PyRefMut<'py, PySpatialController>,
    trajectory: PyRef<'py, crate::control::PyTrajectory>,
    q0: &Bound<'py, PyAny>,
    q_dot0: &Bound<'py, PyAny>,
    duration: f64,
    control_period: f64,
    plant_step: f64,
    spin: f64,
) -> PyResult<Bound<'py, PyDict>> {
    guard(|| {
        let (q0, v0) = (vector(q0, "q0")?.to_vec(), vector(q_dot0, "q_dot0")?.to_vec());
        let options = xjoint::sim::SpatialSimOptions { duration, control_period, plant_step, spin };
        let (robot_inner, traj) = (robot.inner.clone(), trajectory.inner.clone());
        let ctrl = &mut controller.inner;
        let log = py.detach(|| xjoint::sim::simulate_spatial(&robot_inner, ctrl, &traj, &q0, &v0, &options)).map_err(to_py)?;
        let d = PyDict::new(py);
        d.set_item("t", array1(py, &log.t))?;
        d.set_item("q", rows_array(py, &log.q)?)?;
        d.set_item("q_dot", rows_array(py, &log.q_dot)?)?;
        d.set_item("outputs", rows_array(py, &log.outputs)?)?;
        d.set_item("reference", rows_array(py, &log.reference)?)?;
        d.set_item("tensions", rows_array(py, &log.tensions)?)?;
        d.set_item("base_torque", array1(py, &log.base_torque))?;
        let ee: Vec<Vec<f64>> = log.ee.iter().map(|p| p.to_vec()).collect();
        d.set_item("ee", rows_array(py, &ee)?)?;
        d.set_item("saturated", array1(py, &log.saturated))?;
        Ok(d)
    })
}

fn linearization_dict<'py>(py: Python<'py>, l: &xjoint::analysis::SpatialLinearization) -> PyResult<Bound<'py, PyDict>> {
    let d = PyDict::new(py);
    d.set_item("omega", l.omega)?;
    d.set_item("q", array1(py, &l.q))?;
    d.set_item("integral", array1(py, &l.integral))?;
    d.set_item("tensions", array1(py, &l.tensions))?;
    d.set_item("base_torque", l.base_torque)?;
    d.set_item("a", array2(py, &l.a))?;
    let poles: Vec<f64> = l.poles.iter().flat_map(|p| [p.0, p.1]).collect();
    d.set_item("poles", PyArray1::from_vec(py, poles).reshape([l.poles.len(), 2])?)?;
    Ok(d)
}

/// The closed loop's equilibrium at `targets` with the base turning at `omega`, and its
/// linearisation (`xjoint::analysis::linearize_spatial`), as a dict.
#[pyfunction]
#[pyo3(signature = (robot, controller, targets, omega = 0.0, start = None))]
pub(crate) fn linearize_spatial<'py>(
    py: Python<'py>,
    robot: PyRef<'py, PySpatialRobot>,
    controller: PyRef<'py, PySpatialController>,
    targets: &Bound<'py, PyAny>,
    omega: f64,
    start: Option<&Bound<'py, PyAny>>,
) -> PyResult<Bound<'py, PyDict>> {
    guard(|| {
        let targets = vector(targets, "targets")?;
        let start = optional_vector(start, "start")?;
        let l = xjoint::analysis::linearize_spatial(
            &robot.inner,
            &controller.inner,
            targets.as_slice(),
            omega,
            start.as_ref().map(|s| s.as_slice()),
        )
        .map_err(to_py)?;
        linearization_dict(py, &l)
    })
}

/// Per base rate: the linearisation's dict, or the reason no equilibrium was found (a string).
#[pyfunction]
pub(crate) fn omega_map<'py>(
    py: Python<'py>,
    robot: PyRef<'py, PySpatialRobot>,
    controller: PyRef<'py, PySpatialController>,
    targets: &Bound<'py, PyAny>,
    omegas: Vec<f64>,
) -> PyResult<Vec<Bound<'py, PyAny>>> {
    guard(|| {
        let targets = vector(targets, "targets")?.to_vec();
        let (r, c) = (robot.inner.clone(), controller.inner.clone());
        let results = py.detach(|| xjoint::analysis::omega_map(&r, &c, &targets, &omegas));
        results
            .iter()
            .map(|res| match res {
                Ok(l) => Ok(linearization_dict(py, l)?.into_any()),
                Err(e) => Ok(pyo3::types::PyString::new(py, &e.to_string()).into_any()),
            })
            .collect()
    })
}

/// The largest real part over a grid of two outputs' targets (`xjoint::analysis::target_map`):
/// rows of cells, each a number or the reason no equilibrium was found (a string).
#[pyfunction]
#[pyo3(signature = (robot, controller, targets, first, first_values, second, second_values, omega = 0.0))]
#[allow(clippy::too_many_arguments)]
pub(crate) fn target_map<'py>(
    py: Python<'py>,
    robot: PyRef<'py, PySpatialRobot>,
    controller: PyRef<'py, PySpatialController>,
    targets: &Bound<'py, PyAny>,
    first: usize,
    first_values: Vec<f64>,
    second: usize,
    second_values: Vec<f64>,
    omega: f64,
) -> PyResult<Vec<Vec<Bound<'py, PyAny>>>> {
    guard(|| {
        let targets = vector(targets, "targets")?.to_vec();
        let (r, c) = (robot.inner.clone(), controller.inner.clone());
        let rows = py
            .detach(|| xjoint::analysis::target_map(&r, &c, &targets, (first, &first_values), (second, &second_values), omega))
            .map_err(to_py)?;
        rows.iter()
            .map(|row| {
                row.iter()
                    .map(|cell| match cell {
                        Ok(v) => Ok(pyo3::types::PyFloat::new(py, *v).into_any()),
                        Err(e) => Ok(pyo3::types::PyString::new(py, &e.to_string()).into_any()),
                    })
                    .collect()
            })
            .collect()
    })
}
