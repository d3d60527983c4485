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
        guard(|| law_step(py, &mut self.inner, q, q_dot, (r_q, r_q_dot, r_q_ddot), None, None, dt))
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

/// A borrowed spatial controller of any kind, as the core's [`xjoint::control::SpatialLaw`].
enum LawRef<'py> {
    Task(PyRefMut<'py, PySpatialController>),
    Joint(PyRefMut<'py, PySpatialJointController>),
    Force(PyRefMut<'py, PySpatialForceController>),
}

impl LawRef<'_> {
    fn of<'py>(ob: &Bound<'py, PyAny>) -> PyResult<LawRef<'py>> {
        if let Ok(c) = ob.cast::<PySpatialController>() {
            return Ok(LawRef::Task(c.try_borrow_mut()?));
        }
        if let Ok(c) = ob.cast::<PySpatialJointController>() {
            return Ok(LawRef::Joint(c.try_borrow_mut()?));
        }
        if let Ok(c) = ob.cast::<PySpatialForceController>() {
            return Ok(LawRef::Force(c.try_borrow_mut()?));
        }
        Err(crate::convert::bad(
            "controller",
            format!("expected a SpatialController, SpatialJointController or SpatialForceController, got {}", ob.get_type().name()?),
        ))
    }

    fn law(&mut self) -> &mut (dyn xjoint::control::SpatialLaw + Send + Sync) {
        match self {
            LawRef::Task(c) => &mut c.inner,
            LawRef::Joint(c) => &mut c.inner,
            LawRef::Force(c) => c.inner.law_mut(),
        }
    }
}

/// The closed loop of a spatial robot (`xjoint::sim::simulate_spatial_on`), with a wall at the
/// end effector, the desired forces of a force law, the planar plant's and sensors' options: a
/// dict of arrays.
#[pyfunction]
#[pyo3(signature = (robot, controller, trajectory, q0, q_dot0, *, duration, control_period, plant_step, spin = 0.0, wall = None, desired_force = None,
                    plant = None, sensors = None))]
#[allow(clippy::too_many_arguments)]
pub(crate) fn simulate_spatial<'py>(
    py: Python<'py>,
    robot: PyRef<'py, PySpatialRobot>,
    controller: &Bound<'py, PyAny>,
    trajectory: PyRef<'py, crate::control::PyTrajectory>,
    q0: &Bound<'py, PyAny>,
    q_dot0: &Bound<'py, PyAny>,
    duration: f64,
    control_period: f64,
    plant_step: f64,
    spin: f64,
    wall: Option<PyRef<'py, PySpatialWall>>,
    desired_force: Option<Vec<f64>>,
    plant: Option<PyRef<'py, crate::sim::PyPlantOptions>>,
    sensors: Option<PyRef<'py, crate::sim::PySensorOptions>>,
) -> PyResult<Bound<'py, PyDict>> {
    guard(|| {
        let (q0, v0) = (vector(q0, "q0")?.to_vec(), vector(q_dot0, "q_dot0")?.to_vec());
        let options = xjoint::sim::SpatialSimOptions { duration, control_period, plant_step, spin };
        // the planar plant's and sensors' options, read on the in-plane part (its cables, [elasticity])
        let in_plane = robot.inner.planar();
        let setup = xjoint::sim::SpatialPlantOptions {
            plant: crate::sim::plant_options(in_plane, &plant.as_deref().cloned().unwrap_or_default(), "rk4")?,
            sensors: crate::sim::sensor_options(in_plane, &sensors.as_deref().cloned().unwrap_or_default())?,
        };
        let (robot_inner, traj) = (robot.inner.clone(), trajectory.inner.clone());
        let wall = wall.map(|w| w.inner.clone());
        let desired_force = desired_force.unwrap_or_default();
        let mut law = LawRef::of(controller)?;
        let ctrl = law.law();
        let log = py
            .detach(|| {
                xjoint::sim::simulate_spatial_on(&robot_inner, ctrl, &traj, &q0, &v0, &options, &setup, wall.as_ref(), &desired_force)
            })
            .map_err(to_py)?;
        let d = PyDict::new(py);
        d.set_item("t", array1(py, &log.t))?;
        d.set_item("q", rows_array(py, &log.q)?)?;
        d.set_item("q_dot", rows_array(py, &log.q_dot)?)?;
        d.set_item("outputs", rows_array(py, &log.outputs)?)?;
        d.set_item("reference", rows_array(py, &log.reference)?)?;
        d.set_item("tensions", rows_array(py, &log.tensions)?)?;
        d.set_item("base_torque", array1(py, &log.base_torque))?;
        let rows3 = |v: &[[f64; 3]]| -> Vec<Vec<f64>> { v.iter().map(|p| p.to_vec()).collect() };
        d.set_item("ee", rows_array(py, &rows3(&log.ee))?)?;
        d.set_item("ee_velocity", rows_array(py, &rows3(&log.ee_velocity))?)?;
        d.set_item("force", rows_array(py, &rows3(&log.force))?)?;
        d.set_item("saturated", array1(py, &log.saturated))?;
        d.set_item("cable_tensions", rows_array(py, &log.cable_tensions)?)?;
        d.set_item("elongation", rows_array(py, &log.elongation)?)?;
        d.set_item("clamped", array1(py, &log.clamped))?;
        d.set_item("q_measured", rows_array(py, &log.q_measured)?)?;
        d.set_item("q_dot_measured", rows_array(py, &log.q_dot_measured)?)?;
        d.set_item("force_measured", rows_array(py, &rows3(&log.force_measured))?)?;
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
    controller: &Bound<'py, PyAny>,
    targets: &Bound<'py, PyAny>,
    omega: f64,
    start: Option<&Bound<'py, PyAny>>,
) -> PyResult<Bound<'py, PyDict>> {
    guard(|| {
        let targets = vector(targets, "targets")?;
        let start = optional_vector(start, "start")?;
        let mut law = LawRef::of(controller)?;
        let l =
            xjoint::analysis::linearize_spatial(&robot.inner, law.law(), targets.as_slice(), omega, start.as_ref().map(|s| s.as_slice()))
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

/// The equilibrium of a force law's loop against `wall` near the state `start` (q, q_dot, the
/// controller's state) and its linearisation (`xjoint::analysis::linearize_spatial_contact`).
#[pyfunction]
#[pyo3(signature = (robot, controller, wall, targets, desired_force, start))]
pub(crate) fn linearize_spatial_contact<'py>(
    py: Python<'py>,
    robot: PyRef<'py, PySpatialRobot>,
    controller: &Bound<'py, PyAny>,
    wall: PyRef<'py, PySpatialWall>,
    targets: &Bound<'py, PyAny>,
    desired_force: Vec<f64>,
    start: &Bound<'py, PyAny>,
) -> PyResult<Bound<'py, PyDict>> {
    guard(|| {
        let (targets, start) = (vector(targets, "targets")?, vector(start, "start")?);
        let mut law = LawRef::of(controller)?;
        let l = xjoint::analysis::linearize_spatial_contact(
            &robot.inner,
            law.law(),
            &wall.inner,
            targets.as_slice(),
            &desired_force,
            start.as_slice(),
        )
        .map_err(to_py)?;
        linearization_dict(py, &l)
    })
}

/// A compliant plane wall at the end effector (`xjoint::sim::SpatialWall`): a point on it, its
/// normal (towards the robot), a tangent (t1 its part in the plane, t2 = n x t1), the contact's
/// stiffness [N/m] and damping [N s/m].
#[pyclass(frozen, name = "SpatialWall", module = "xjoint._native")]
pub(crate) struct PySpatialWall {
    pub(crate) inner: xjoint::sim::SpatialWall,
}

fn vector3(ob: &Bound<'_, PyAny>, name: &str) -> PyResult<[f64; 3]> {
    let v = vector(ob, name)?;
    let s = v.as_slice();
    if s.len() != 3 {
        return Err(crate::convert::bad(name, format!("expected 3 values [x, y, z], got {}", s.len())));
    }
    Ok([s[0], s[1], s[2]])
}

#[pymethods]
impl PySpatialWall {
    #[new]
    #[pyo3(signature = (point, normal, tangent, stiffness, damping))]
    fn new(
        point: &Bound<'_, PyAny>,
        normal: &Bound<'_, PyAny>,
        tangent: &Bound<'_, PyAny>,
        stiffness: f64,
        damping: f64,
    ) -> PyResult<Self> {
        guard(|| {
            let frame = xjoint::control::WallFrame::new(
                vector3(point, "wall.point")?,
                vector3(normal, "wall.normal")?,
                vector3(tangent, "wall.tangent")?,
            )
            .map_err(to_py)?;
            xjoint::sim::SpatialWall::new(frame, stiffness, damping).map(|inner| PySpatialWall { inner }).map_err(to_py)
        })
    }

    /// The point of the plane [m].
    #[getter]
    fn point<'py>(&self, py: Python<'py>) -> PyResult<Bound<'py, PyArray1<f64>>> {
        guard(|| Ok(array1(py, self.inner.frame.point.as_slice())))
    }

    /// The frame's rotation: columns t1, t2, n.
    #[getter]
    fn rotation<'py>(&self, py: Python<'py>) -> PyResult<Bound<'py, PyAny>> {
        guard(|| {
            let r = self.inner.frame.rotation;
            Ok(array2(py, &nalgebra::DMatrix::from_iterator(3, 3, r.iter().copied())).into_any())
        })
    }

    #[getter]
    fn stiffness(&self) -> PyResult<f64> {
        guard(|| Ok(self.inner.stiffness))
    }

    #[getter]
    fn damping(&self) -> PyResult<f64> {
        guard(|| Ok(self.inner.damping))
    }

    /// The penetration of the point p behind the plane [m] (negative in front).
    fn penetration(&self, p: &Bound<'_, PyAny>) -> PyResult<f64> {
        guard(|| Ok(self.inner.penetration(&nalgebra::Vector3::from(vector3(p, "p")?))))
    }

    /// The wall's force on the end effector at p moving at p_dot [N].
    fn force<'py>(&self, py: Python<'py>, p: &Bound<'py, PyAny>, p_dot: &Bound<'py, PyAny>) -> PyResult<Bound<'py, PyArray1<f64>>> {
        guard(|| {
            let f = self.inner.force(&nalgebra::Vector3::from(vector3(p, "p")?), &nalgebra::Vector3::from(vector3(p_dot, "p_dot")?));
            Ok(array1(py, f.as_slice()))
        })
    }
}

/// Joint-space CTC with the base motor on a fully actuated spatial robot
/// (`xjoint::control::SpatialJointCtc`).
#[pyclass(name = "SpatialJointController", module = "xjoint._native")]
pub(crate) struct PySpatialJointController {
    pub(crate) inner: xjoint::control::SpatialJointCtc,
}

/// The inputs of a spatial law's last output: (tensions [N], base torque [N m]).
fn inputs<'py>(py: Python<'py>, law: &dyn xjoint::control::SpatialLaw) -> (Bound<'py, PyArray1<f64>>, f64) {
    (array1(py, law.tensions()), law.base_torque())
}

/// One control period of a spatial law (`force`: the 3D sensor's reading, `desired_force`: the
/// force law's desired forces).
#[allow(clippy::too_many_arguments)]
fn law_step<'py>(
    py: Python<'py>,
    law: &mut dyn xjoint::control::SpatialLaw,
    q: &Bound<'py, PyAny>,
    q_dot: &Bound<'py, PyAny>,
    reference: (&Bound<'py, PyAny>, &Bound<'py, PyAny>, &Bound<'py, PyAny>),
    force: Option<&Bound<'py, PyAny>>,
    desired_force: Option<Vec<f64>>,
    dt: f64,
) -> PyResult<(Bound<'py, PyArray1<f64>>, f64)> {
    let (q, v) = (vector(q, "q")?, vector(q_dot, "q_dot")?);
    let (rq, rv, ra) =
        (vector(reference.0, "reference q")?, vector(reference.1, "reference q_dot")?, vector(reference.2, "reference q_ddot")?);
    let force = force.map(|f| vector3(f, "force")).transpose()?;
    let r = xjoint::Reference { q: rq.as_slice(), q_dot: rv.as_slice(), q_ddot: ra.as_slice(), force: desired_force.as_deref() };
    let m = xjoint::control::SpatialMeasurement { q: q.as_slice(), q_dot: v.as_slice(), force };
    law.law_step(&m, &r, dt).map_err(to_py)?;
    Ok(inputs(py, law))
}

#[pymethods]
impl PySpatialJointController {
    /// The PID gains per coordinate of q (psi first), the tension limits, the options of the
    /// planar joint CTC (motor dry-friction compensation, Coriolis terms, t_min [N]).
    #[new]
    #[pyo3(signature = (robot, kp, kd, ki, f_min, f_max = None, *, friction_compensation = false, coriolis = false, t_min = 0.0))]
    #[allow(clippy::too_many_arguments)]
    fn new(
        robot: PyRef<'_, PySpatialRobot>,
        kp: Vec<f64>,
        kd: Vec<f64>,
        ki: Vec<f64>,
        f_min: f64,
        f_max: Option<f64>,
        friction_compensation: bool,
        coriolis: bool,
        t_min: f64,
    ) -> PyResult<Self> {
        guard(|| {
            let options = xjoint::JointCtcOptions { friction_compensation, coriolis, t_min };
            xjoint::control::SpatialJointCtc::new(
                &robot.inner,
                xjoint::Gains { kp, kd, ki },
                xjoint::TensionLimits { f_min, f_max },
                options,
            )
            .map(|inner| PySpatialJointController { inner })
            .map_err(to_py)
        })
    }

    /// The integral of the joint errors.
    #[getter]
    fn get_state<'py>(&self, py: Python<'py>) -> PyResult<Bound<'py, PyArray1<f64>>> {
        guard(|| Ok(array1(py, xjoint::control::SpatialLaw::law_state(&self.inner))))
    }

    #[setter]
    fn set_state(&mut self, state: Vec<f64>) -> PyResult<()> {
        guard(|| xjoint::control::SpatialLaw::law_set_state(&mut self.inner, &state).map_err(to_py))
    }

    /// The designed closed loop's A (q_dd = w on every coordinate).
    fn designed_state_matrix<'py>(&self, py: Python<'py>) -> PyResult<Bound<'py, PyAny>> {
        guard(|| Ok(array2(py, &self.inner.designed_state_matrix()).into_any()))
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
        guard(|| law_step(py, &mut self.inner, q, q_dot, (r_q, r_q_dot, r_q_ddot), None, None, dt))
    }
}

/// The PHFMC or the admittance against a plane.
#[derive(Clone, Debug)]
pub(crate) enum ForceLaw {
    Phfmc(xjoint::control::SpatialPhfmc),
    Admittance(xjoint::control::SpatialAdmittance),
}

impl ForceLaw {
    fn law(&self) -> &dyn xjoint::control::SpatialLaw {
        match self {
            ForceLaw::Phfmc(c) => c,
            ForceLaw::Admittance(c) => c,
        }
    }

    fn law_mut(&mut self) -> &mut (dyn xjoint::control::SpatialLaw + Send + Sync) {
        match self {
            ForceLaw::Phfmc(c) => c,
            ForceLaw::Admittance(c) => c,
        }
    }
}

/// Force control of a spatial robot against a plane with a 3D force sensor:
/// `xjoint::control::SpatialPhfmc` (kind "phfmc") or `SpatialAdmittance` (kind "admittance").
#[pyclass(name = "SpatialForceController", module = "xjoint._native")]
pub(crate) struct PySpatialForceController {
    pub(crate) inner: ForceLaw,
}

#[pymethods]
impl PySpatialForceController {
    /// `kind` against the plane of `wall`, controlling its frame's s_1, s_2, s_3 and the
    /// `extra` outputs. PHFMC: `kp`, `kd`, `ki` for s_1, s_2 and the extras, the force gains;
    /// admittance: `kp`, `kd`, `ki` of the PCTC on x, y, z and the extras, and M_d, D_d, K_d
    /// per coordinate (s_1, s_2, s_3, extras).
    #[new]
    #[pyo3(signature = (robot, kind, wall, extra, kp, kd, ki, f_min, f_max = None, *, kp_force = 0.0, ki_force = 0.0, tangential_force = false, m_d = None, d_d = None, k_d = None))]
    #[allow(clippy::too_many_arguments)]
    fn new(
        robot: PyRef<'_, PySpatialRobot>,
        kind: &str,
        wall: PyRef<'_, PySpatialWall>,
        extra: Vec<String>,
        kp: Vec<f64>,
        kd: Vec<f64>,
        ki: Vec<f64>,
        f_min: f64,
        f_max: Option<f64>,
        kp_force: f64,
        ki_force: f64,
        tangential_force: bool,
        m_d: Option<Vec<f64>>,
        d_d: Option<Vec<f64>>,
        k_d: Option<Vec<f64>>,
    ) -> PyResult<Self> {
        guard(|| {
            let extra =
                extra.iter().map(|o| xjoint::control::SpatialOutput::parse(o)).collect::<xjoint::Result<Vec<_>>>().map_err(to_py)?;
            let (gains, limits, frame) = (xjoint::Gains { kp, kd, ki }, xjoint::TensionLimits { f_min, f_max }, wall.inner.frame.clone());
            let inner = match kind {
                "phfmc" => ForceLaw::Phfmc(
                    xjoint::control::SpatialPhfmc::new(&robot.inner, frame, &extra, gains, kp_force, ki_force, tangential_force, limits)
                        .map_err(to_py)?,
                ),
                "admittance" => {
                    let m = 3 + extra.len();
                    let need = |v: Option<Vec<f64>>, name: &str| {
                        v.ok_or_else(|| crate::convert::bad(name, format!("the admittance needs {m} values (s_1, s_2, s_3, extras)")))
                    };
                    let (m_d, d_d, k_d) = (need(m_d, "m_d")?, need(d_d, "d_d")?, need(k_d, "k_d")?);
                    ForceLaw::Admittance(
                        xjoint::control::SpatialAdmittance::new(&robot.inner, frame, &extra, gains, m_d, d_d, k_d, limits)
                            .map_err(to_py)?,
                    )
                }
                other => return Err(crate::convert::bad("kind", format!("unknown force law '{other}'; use \"phfmc\" or \"admittance\""))),
            };
            Ok(PySpatialForceController { inner })
        })
    }

    /// "phfmc" or "admittance".
    #[getter]
    fn kind(&self) -> PyResult<&'static str> {
        guard(|| {
            Ok(match self.inner {
                ForceLaw::Phfmc(_) => "phfmc",
                ForceLaw::Admittance(_) => "admittance",
            })
        })
    }

    /// The controller's state (PHFMC: the position and force error integrals; admittance: q_r,
    /// q_r' in the wall's frame and the PCTC's integral).
    #[getter]
    fn get_state<'py>(&self, py: Python<'py>) -> PyResult<Bound<'py, PyArray1<f64>>> {
        guard(|| Ok(array1(py, self.inner.law().law_state())))
    }

    #[setter]
    fn set_state(&mut self, state: Vec<f64>) -> PyResult<()> {
        guard(|| self.inner.law_mut().law_set_state(&state).map_err(to_py))
    }

    /// The end effector in the wall's frame (s_1, s_2, s_3), then the extras, at (q, q_dot).
    fn coordinates<'py>(
        &mut self,
        py: Python<'py>,
        q: &Bound<'py, PyAny>,
        q_dot: &Bound<'py, PyAny>,
    ) -> PyResult<Bound<'py, PyArray1<f64>>> {
        guard(|| {
            let (q, v) = (vector(q, "q")?, vector(q_dot, "q_dot")?);
            Ok(array1(py, &self.inner.law_mut().reference_values(q.as_slice(), v.as_slice()).map_err(to_py)?))
        })
    }

    /// One control period with the 3D sensor's `force` (on the end effector, base frame [N]) and
    /// the PHFMC's desired normal force: (tensions [N], base torque [N m]).
    #[pyo3(signature = (q, q_dot, r_q, r_q_dot, r_q_ddot, dt, *, force = None, desired_force = None))]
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
        force: Option<&Bound<'py, PyAny>>,
        desired_force: Option<Vec<f64>>,
    ) -> PyResult<(Bound<'py, PyArray1<f64>>, f64)> {
        guard(|| law_step(py, self.inner.law_mut(), q, q_dot, (r_q, r_q_dot, r_q_ddot), force, desired_force, dt))
    }
}
