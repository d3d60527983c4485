//! The controllers (`xjoint::Controller`) and the reference trajectories: NumPy arrays in
//! (or lists), NumPy arrays out, or written into a caller's `out=` array.

use numpy::{PyArray1, PyArray2, PyArrayMethods};
use pyo3::prelude::*;
use pyo3::types::PyDict;

use crate::analysis;
use crate::convert::{array1, optional_vector, rows, slice, toml_table, vector, vector_out, Vector};
use crate::errors::{guard, input, to_py};
use crate::model::PyRobot;

/// An admittance's (M_d, D_d, K_d).
type AdmittanceParameters<'py> = (Bound<'py, PyArray1<f64>>, Bound<'py, PyArray1<f64>>, Bound<'py, PyArray1<f64>>);
/// (q, q_dot, q_ddot) of a trajectory at given times, each of shape (times, dim).
type TrajectorySamples<'py> = (Bound<'py, PyArray2<f64>>, Bound<'py, PyArray2<f64>>, Bound<'py, PyArray2<f64>>);

/// The reference of a step or a linearisation, converted.
pub(crate) struct ReferenceInputs<'py> {
    q: Vector<'py>,
    q_dot: Vector<'py>,
    q_ddot: Vector<'py>,
    force: Option<Vector<'py>>,
}

impl<'py> ReferenceInputs<'py> {
    pub(crate) fn new(
        q: &Bound<'py, PyAny>,
        q_dot: &Bound<'py, PyAny>,
        q_ddot: &Bound<'py, PyAny>,
        force: Option<&Bound<'py, PyAny>>,
    ) -> PyResult<Self> {
        Ok(ReferenceInputs {
            q: vector(q, "q")?,
            q_dot: vector(q_dot, "q_dot")?,
            q_ddot: vector(q_ddot, "q_ddot")?,
            force: optional_vector(force, "force")?,
        })
    }

    pub(crate) fn reference(&self) -> xjoint::Reference<'_> {
        xjoint::Reference { q: self.q.as_slice(), q_dot: self.q_dot.as_slice(), q_ddot: self.q_ddot.as_slice(), force: slice(&self.force) }
    }
}

/// A measurement and a reference, converted in the order of the arguments.
#[allow(clippy::too_many_arguments)]
fn step_inputs<'py>(
    alpha: &Bound<'py, PyAny>,
    alpha_dot: &Bound<'py, PyAny>,
    q: &Bound<'py, PyAny>,
    q_dot: &Bound<'py, PyAny>,
    q_ddot: &Bound<'py, PyAny>,
    force: Option<&Bound<'py, PyAny>>,
    f_ext: Option<&Bound<'py, PyAny>>,
) -> PyResult<(Vector<'py>, Vector<'py>, ReferenceInputs<'py>, Option<Vector<'py>>)> {
    let (a, v) = (vector(alpha, "alpha")?, vector(alpha_dot, "alpha_dot")?);
    let r = ReferenceInputs::new(q, q_dot, q_ddot, force)?;
    Ok((a, v, r, optional_vector(f_ext, "f_ext")?))
}

fn measurement<'a>(alpha: &'a Vector<'_>, alpha_dot: &'a Vector<'_>, f_ext: &'a Option<Vector<'_>>) -> xjoint::Measurement<'a> {
    xjoint::Measurement { alpha: alpha.as_slice(), alpha_dot: alpha_dot.as_slice(), f_ext: slice(f_ext) }
}

/// A controller of the core (task CTC, PCTC, PHFMC, admittance, supervisor, joint CTC).
/// Its core is locked by each call: a call that changes it (a step, a simulation, a
/// linearisation) is refused with an `XjointError` while another thread uses it, rather than
/// pyo3's "Already mutably borrowed"; maps only read it.
#[pyclass(frozen, name = "Controller", module = "xjoint._native")]
pub(crate) struct PyController {
    pub(crate) inner: std::sync::RwLock<Box<dyn xjoint::Controller + Send + Sync>>,
    /// The controlled coordinates as letters ("" for the joint CTC).
    pub(crate) outputs: String,
    /// An admittance's M_d, D_d, K_d (the analysis needs K_d), else None.
    admittance: Option<[Vec<f64>; 3]>,
    dim: usize,
}

impl PyController {
    /// The core for a call that changes it, refused while another thread uses it.
    pub(crate) fn write(&self) -> PyResult<std::sync::RwLockWriteGuard<'_, Box<dyn xjoint::Controller + Send + Sync>>> {
        match self.inner.try_write() {
            Ok(g) => Ok(g),
            Err(std::sync::TryLockError::Poisoned(p)) => Ok(p.into_inner()), // after an internal error
            Err(std::sync::TryLockError::WouldBlock) => Err(controller_in_use()),
        }
    }

    /// A controller built in Rust by another module (the link admittance of `contact.rs`),
    /// following a reference of `dim` coordinates.
    pub(crate) fn from_core(inner: Box<dyn xjoint::Controller + Send + Sync>, dim: usize) -> Self {
        PyController { inner: std::sync::RwLock::new(inner), outputs: String::new(), admittance: None, dim }
    }

    /// The core for a call that only reads it (a map: each of its threads runs a copy).
    pub(crate) fn read(&self) -> PyResult<std::sync::RwLockReadGuard<'_, Box<dyn xjoint::Controller + Send + Sync>>> {
        match self.inner.try_read() {
            Ok(g) => Ok(g),
            Err(std::sync::TryLockError::Poisoned(p)) => Ok(p.into_inner()),
            Err(std::sync::TryLockError::WouldBlock) => Err(controller_in_use()),
        }
    }
}

fn controller_in_use() -> PyErr {
    to_py(input(
        "controller",
        "in use by another thread (a step, simulation or linearisation still running): a controller and its state \
         belong to one thread at a time; give each thread its own controller"
            .into(),
    ))
}

#[pymethods]
impl PyController {
    /// The controller a `[controller]` table describes (`xjoint::ControllerConfig`): its
    /// keys as a dict (kind, outputs, omega, gains, limits, ...); what is left out takes
    /// the core's default for the kind.
    #[new]
    fn new(robot: &PyRobot, config: &Bound<'_, PyDict>) -> PyResult<Self> {
        guard(|| {
            let config = xjoint::ControllerConfig::from_table(toml_table(config)?).map_err(to_py)?;
            let inner = config.build(&robot.inner).map_err(to_py)?;
            let dim = config.reference_dim(&robot.inner).map_err(to_py)?;
            let admittance = match config.kind().map_err(to_py)? {
                xjoint::ControllerKind::Admittance => Some(config.admittance_parameters(dim).map_err(to_py)?),
                _ => None,
            };
            Ok(PyController {
                inner: std::sync::RwLock::new(inner),
                dim,
                outputs: config.outputs_text(&robot.inner).map_err(to_py)?,
                admittance,
            })
        })
    }

    #[getter]
    fn dim(&self) -> PyResult<usize> {
        guard(|| Ok(self.dim))
    }

    #[getter]
    fn outputs(&self) -> PyResult<&str> {
        guard(|| Ok(self.outputs.as_str()))
    }

    /// An admittance's (M_d, D_d, K_d), one value per coordinate; None for the other laws.
    #[getter]
    fn admittance<'py>(&self, py: Python<'py>) -> PyResult<Option<AdmittanceParameters<'py>>> {
        guard(|| Ok(self.admittance.as_ref().map(|[m, d, k]| (array1(py, m), array1(py, d), array1(py, k)))))
    }

    #[getter]
    fn n_state(&self) -> PyResult<usize> {
        guard(|| Ok(self.read()?.n_state()))
    }

    fn state<'py>(&self, py: Python<'py>) -> PyResult<Bound<'py, PyArray1<f64>>> {
        guard(|| Ok(array1(py, self.read()?.state())))
    }

    fn set_state(&self, state: &Bound<'_, PyAny>) -> PyResult<()> {
        guard(|| self.write()?.set_state(vector(state, "state")?.as_slice()).map_err(to_py))
    }

    fn reset(&self) -> PyResult<()> {
        guard(|| {
            self.write()?.reset();
            Ok(())
        })
    }

    /// One control period; returns the tensions (written into `out` when given).
    #[pyo3(signature = (alpha, alpha_dot, q, q_dot, q_ddot, *, force = None, f_ext = None, dt = 1e-3, out = None))]
    #[allow(clippy::too_many_arguments)]
    fn step<'py>(
        &self,
        py: Python<'py>,
        alpha: &Bound<'py, PyAny>,
        alpha_dot: &Bound<'py, PyAny>,
        q: &Bound<'py, PyAny>,
        q_dot: &Bound<'py, PyAny>,
        q_ddot: &Bound<'py, PyAny>,
        force: Option<&Bound<'py, PyAny>>,
        f_ext: Option<&Bound<'py, PyAny>>,
        dt: f64,
        out: Option<&Bound<'py, PyAny>>,
    ) -> PyResult<Bound<'py, PyArray1<f64>>> {
        guard(|| {
            let (a, v, r, fe) = step_inputs(alpha, alpha_dot, q, q_dot, q_ddot, force, f_ext)?;
            let mut core = self.write()?;
            let tensions = core.step(&measurement(&a, &v, &fe), &r.reference(), dt).map_err(to_py)?;
            drop((a, v, r, fe));
            vector_out(py, out, tensions)
        })
    }

    /// Tensions from the current state (no integration), written into `out` when given.
    #[pyo3(signature = (alpha, alpha_dot, q, q_dot, q_ddot, *, force = None, f_ext = None, out = None))]
    #[allow(clippy::too_many_arguments)]
    fn output<'py>(
        &self,
        py: Python<'py>,
        alpha: &Bound<'py, PyAny>,
        alpha_dot: &Bound<'py, PyAny>,
        q: &Bound<'py, PyAny>,
        q_dot: &Bound<'py, PyAny>,
        q_ddot: &Bound<'py, PyAny>,
        force: Option<&Bound<'py, PyAny>>,
        f_ext: Option<&Bound<'py, PyAny>>,
        out: Option<&Bound<'py, PyAny>>,
    ) -> PyResult<Bound<'py, PyArray1<f64>>> {
        guard(|| {
            let (a, v, r, fe) = step_inputs(alpha, alpha_dot, q, q_dot, q_ddot, force, f_ext)?;
            let mut core = self.write()?;
            let tensions = core.output(&measurement(&a, &v, &fe), &r.reference()).map_err(to_py)?;
            drop((a, v, r, fe));
            vector_out(py, out, tensions)
        })
    }

    /// Continuous-time derivative of the state.
    #[pyo3(signature = (alpha, alpha_dot, q, q_dot, q_ddot, *, force = None, f_ext = None))]
    #[allow(clippy::too_many_arguments)]
    fn state_derivative<'py>(
        &self,
        py: Python<'py>,
        alpha: &Bound<'py, PyAny>,
        alpha_dot: &Bound<'py, PyAny>,
        q: &Bound<'py, PyAny>,
        q_dot: &Bound<'py, PyAny>,
        q_ddot: &Bound<'py, PyAny>,
        force: Option<&Bound<'py, PyAny>>,
        f_ext: Option<&Bound<'py, PyAny>>,
    ) -> PyResult<Bound<'py, PyArray1<f64>>> {
        guard(|| {
            let (a, v, r, fe) = step_inputs(alpha, alpha_dot, q, q_dot, q_ddot, force, f_ext)?;
            let mut out = vec![0.0; self.read()?.n_state()];
            self.write()?.state_derivative(&measurement(&a, &v, &fe), &r.reference(), &mut out).map_err(to_py)?;
            Ok(PyArray1::from_vec(py, out))
        })
    }

    /// State-space model (A, B, C, D with names) of plant + this controller, in free motion
    /// or against a rigid wall on end-effector coordinate `wall_axis` (0 = x, 1 = y).
    /// Ctrl-C stops it; `progress(done, total)` counts the differenced columns.
    #[pyo3(signature = (robot, alpha0, state0, q, q_dot, q_ddot, *, force = None, f_ext = None, wall_axis = None, eps = 1e-6,
                        progress = None))]
    #[allow(clippy::too_many_arguments)]
    fn state_space<'py>(
        &self,
        py: Python<'py>,
        robot: &PyRobot,
        alpha0: &Bound<'py, PyAny>,
        state0: &Bound<'py, PyAny>,
        q: &Bound<'py, PyAny>,
        q_dot: &Bound<'py, PyAny>,
        q_ddot: &Bound<'py, PyAny>,
        force: Option<&Bound<'py, PyAny>>,
        f_ext: Option<&Bound<'py, PyAny>>,
        wall_axis: Option<usize>,
        eps: f64,
        progress: Option<Bound<'py, PyAny>>,
    ) -> PyResult<Bound<'py, PyDict>> {
        guard(|| {
            let (a, s) = (vector(alpha0, "alpha0")?, vector(state0, "state0")?);
            let r = ReferenceInputs::new(q, q_dot, q_ddot, force)?;
            let fe = optional_vector(f_ext, "f_ext")?;
            let contact = match wall_axis {
                None => xjoint::analysis::Contact::Free,
                Some(axis) => xjoint::analysis::Contact::Wall { axis },
            };
            let point =
                analysis::OperatingPoint { alpha0: a.as_slice(), state0: s.as_slice(), reference: r.reference(), f_ext: slice(&fe) };
            analysis::state_space(py, &robot.inner, self.write()?.as_mut(), &point, contact, eps, progress.as_ref())
        })
    }

    /// Task-space CTC / PCTC: the closed-form state matrix at a model equilibrium
    /// (the controller must return its tensions there).
    fn linearize_closed_form<'py>(
        &self,
        py: Python<'py>,
        robot: &PyRobot,
        alpha0: &Bound<'py, PyAny>,
        tensions0: &Bound<'py, PyAny>,
    ) -> PyResult<Bound<'py, PyArray2<f64>>> {
        guard(|| {
            let (a, f) = (vector(alpha0, "alpha0")?, vector(tensions0, "tensions0")?);
            analysis::linearize_closed_form(py, &robot.inner, self.write()?.as_mut(), a.as_slice(), f.as_slice())
        })
    }

    /// The sampled closed loop over one control period as a state-space model (A, B, C, D with
    /// names). Ctrl-C stops it; `progress(done, total)` counts the differenced columns.
    #[pyo3(signature = (robot, alpha0, state0, q, q_dot, q_ddot, *, period, substeps = 4, force = None, f_ext = None, eps = 1e-7,
                        progress = None))]
    #[allow(clippy::too_many_arguments)]
    fn linearize_discrete<'py>(
        &self,
        py: Python<'py>,
        robot: &PyRobot,
        alpha0: &Bound<'py, PyAny>,
        state0: &Bound<'py, PyAny>,
        q: &Bound<'py, PyAny>,
        q_dot: &Bound<'py, PyAny>,
        q_ddot: &Bound<'py, PyAny>,
        period: f64,
        substeps: usize,
        force: Option<&Bound<'py, PyAny>>,
        f_ext: Option<&Bound<'py, PyAny>>,
        eps: f64,
        progress: Option<Bound<'py, PyAny>>,
    ) -> PyResult<Bound<'py, PyDict>> {
        guard(|| {
            let (a, s) = (vector(alpha0, "alpha0")?, vector(state0, "state0")?);
            let r = ReferenceInputs::new(q, q_dot, q_ddot, force)?;
            let fe = optional_vector(f_ext, "f_ext")?;
            let point =
                analysis::OperatingPoint { alpha0: a.as_slice(), state0: s.as_slice(), reference: r.reference(), f_ext: slice(&fe) };
            analysis::linearize_discrete(py, &robot.inner, self.write()?.as_mut(), &point, period, substeps, eps, progress.as_ref())
        })
    }

    fn diagnostics<'py>(&self, py: Python<'py>) -> PyResult<Bound<'py, PyDict>> {
        guard(|| {
            let ctrl = self.read()?;
            let d = ctrl.diagnostics();
            let out = PyDict::new(py);
            out.set_item("tensions", array1(py, &d.tensions))?;
            out.set_item("gamma", array1(py, &d.gamma))?;
            out.set_item("w", array1(py, &d.w))?;
            out.set_item("lam", d.lambda)?;
            out.set_item("min_cable", d.min_cable)?;
            out.set_item("saturated", array1(py, &d.saturated))?;
            out.set_item("in_contact", d.in_contact)?;
            Ok(out)
        })
    }
}

/// Chained point-to-point motions and pauses.
#[pyclass(name = "Trajectory", module = "xjoint._native")]
#[derive(Clone)]
pub(crate) struct PyTrajectory {
    pub(crate) inner: xjoint::control::trajectory::Trajectory,
}

#[pymethods]
impl PyTrajectory {
    #[new]
    fn new(start: &Bound<'_, PyAny>) -> PyResult<Self> {
        guard(|| {
            xjoint::control::trajectory::Trajectory::new(vector(start, "start")?.as_slice())
                .map(|inner| PyTrajectory { inner })
                .map_err(to_py)
        })
    }

    /// Adds a motion ("cycloidal" or "quintic").
    fn move_to(&mut self, target: &Bound<'_, PyAny>, duration: f64, profile: &str) -> PyResult<()> {
        guard(|| {
            let p = match profile {
                "cycloidal" => xjoint::control::trajectory::Profile::Cycloidal,
                "quintic" => xjoint::control::trajectory::Profile::Quintic,
                other => return Err(to_py(input("profile", format!("unknown '{other}'; use cycloidal or quintic")))),
            };
            self.inner.move_to(vector(target, "target")?.as_slice(), duration, p).map(|_| ()).map_err(to_py)
        })
    }

    fn pause(&mut self, duration: f64) -> PyResult<()> {
        guard(|| self.inner.pause(duration).map(|_| ()).map_err(to_py))
    }

    /// Adds a sampled motion: times from the end so far, and q, q_dot, q_ddot of shape (len(t), dim).
    fn follow_samples(
        &mut self,
        t: &Bound<'_, PyAny>,
        q: &Bound<'_, PyAny>,
        q_dot: &Bound<'_, PyAny>,
        q_ddot: &Bound<'_, PyAny>,
    ) -> PyResult<()> {
        guard(|| {
            let t = vector(t, "samples.t")?;
            let dim = self.inner.dim();
            let flat = |ob: &Bound<'_, PyAny>, name: &str| -> PyResult<Vec<f64>> {
                let r = rows(ob, name)?;
                if r.len() != t.as_slice().len() || r.iter().any(|row| row.len() != dim) {
                    let width = r.first().map_or(0, Vec::len);
                    return Err(to_py(input(name, format!("expected shape ({}, {dim}), got ({}, {width})", t.as_slice().len(), r.len()))));
                }
                Ok(r.concat())
            };
            let (q, v, a) = (flat(q, "samples.q")?, flat(q_dot, "samples.q_dot")?, flat(q_ddot, "samples.q_ddot")?);
            self.inner.follow_samples(t.as_slice(), &q, &v, &a).map(|_| ()).map_err(to_py)
        })
    }

    #[getter]
    fn duration(&self) -> PyResult<f64> {
        guard(|| Ok(self.inner.duration()))
    }

    fn copy(&self) -> PyResult<Self> {
        guard(|| Ok(self.clone()))
    }

    #[getter]
    fn dim(&self) -> PyResult<usize> {
        guard(|| Ok(self.inner.dim()))
    }

    /// (q, q_dot, q_ddot) at every time of `t`, each of shape (len(t), dim).
    fn evaluate<'py>(&self, py: Python<'py>, t: &Bound<'py, PyAny>) -> PyResult<TrajectorySamples<'py>> {
        guard(|| {
            let t = vector(t, "t")?;
            if let Some(bad) = t.as_slice().iter().find(|v| !v.is_finite()) {
                return Err(to_py(input("t", format!("times must be finite, got {bad}"))));
            }
            let (k, n) = (t.as_slice().len(), self.inner.dim());
            let (mut qs, mut vs, mut accs) = (vec![0.0; k * n], vec![0.0; k * n], vec![0.0; k * n]);
            for (i, &ti) in t.as_slice().iter().enumerate() {
                let span = i * n..(i + 1) * n;
                self.inner.eval_into(ti, &mut qs[span.clone()], &mut vs[span.clone()], &mut accs[span]);
            }
            let shaped = |v: Vec<f64>| PyArray1::from_vec(py, v).reshape([k, n]);
            Ok((shaped(qs)?, shaped(vs)?, shaped(accs)?))
        })
    }
}
