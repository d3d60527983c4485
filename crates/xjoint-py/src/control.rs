//! The controllers (`xjoint::Controller`) and the reference trajectories.

use pyo3::prelude::*;
use pyo3::types::PyDict;

use crate::analysis::state_space_dict;
use crate::convert::{matrix_rows, toml_table};
use crate::errors::{guard, input, interruptible_short, to_py};
use crate::model::PyRobot;

/// An admittance's (M_d, D_d, K_d).
type AdmittanceParameters = (Vec<f64>, Vec<f64>, Vec<f64>);
/// (q, q_dot, q_ddot) of a trajectory at given times, each a list of rows.
type TrajectorySamples = (Vec<Vec<f64>>, Vec<Vec<f64>>, Vec<Vec<f64>>);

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
            Ok(PyController { inner: std::sync::RwLock::new(inner), dim, outputs: config.outputs_text().map_err(to_py)?, admittance })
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
    fn admittance(&self) -> PyResult<Option<AdmittanceParameters>> {
        guard(|| Ok(self.admittance.as_ref().map(|[m, d, k]| (m.clone(), d.clone(), k.clone()))))
    }

    #[getter]
    fn n_state(&self) -> PyResult<usize> {
        guard(|| Ok(self.read()?.n_state()))
    }

    fn state(&self) -> PyResult<Vec<f64>> {
        guard(|| Ok(self.read()?.state().to_vec()))
    }

    fn set_state(&self, state: Vec<f64>) -> PyResult<()> {
        guard(|| self.write()?.set_state(&state).map_err(to_py))
    }

    fn reset(&self) -> PyResult<()> {
        guard(|| {
            self.write()?.reset();
            Ok(())
        })
    }

    /// One control period; returns the tensions.
    #[pyo3(signature = (alpha, alpha_dot, q, q_dot, q_ddot, *, force = None, f_ext = None, dt = 1e-3))]
    #[allow(clippy::too_many_arguments)]
    fn step(
        &self,
        alpha: Vec<f64>,
        alpha_dot: Vec<f64>,
        q: Vec<f64>,
        q_dot: Vec<f64>,
        q_ddot: Vec<f64>,
        force: Option<Vec<f64>>,
        f_ext: Option<Vec<f64>>,
        dt: f64,
    ) -> PyResult<Vec<f64>> {
        guard(|| {
            let m = xjoint::Measurement { alpha: &alpha, alpha_dot: &alpha_dot, f_ext: f_ext.as_deref() };
            let r = xjoint::Reference { q: &q, q_dot: &q_dot, q_ddot: &q_ddot, force: force.as_deref() };
            self.write()?.step(&m, &r, dt).map(|f| f.to_vec()).map_err(to_py)
        })
    }

    /// Tensions from the current state (no integration).
    #[pyo3(signature = (alpha, alpha_dot, q, q_dot, q_ddot, *, force = None, f_ext = None))]
    #[allow(clippy::too_many_arguments)]
    fn output(
        &self,
        alpha: Vec<f64>,
        alpha_dot: Vec<f64>,
        q: Vec<f64>,
        q_dot: Vec<f64>,
        q_ddot: Vec<f64>,
        force: Option<Vec<f64>>,
        f_ext: Option<Vec<f64>>,
    ) -> PyResult<Vec<f64>> {
        guard(|| {
            let m = xjoint::Measurement { alpha: &alpha, alpha_dot: &alpha_dot, f_ext: f_ext.as_deref() };
            let r = xjoint::Reference { q: &q, q_dot: &q_dot, q_ddot: &q_ddot, force: force.as_deref() };
            self.write()?.output(&m, &r).map(|f| f.to_vec()).map_err(to_py)
        })
    }

    /// Continuous-time derivative of the state.
    #[pyo3(signature = (alpha, alpha_dot, q, q_dot, q_ddot, *, force = None, f_ext = None))]
    #[allow(clippy::too_many_arguments)]
    fn state_derivative(
        &self,
        alpha: Vec<f64>,
        alpha_dot: Vec<f64>,
        q: Vec<f64>,
        q_dot: Vec<f64>,
        q_ddot: Vec<f64>,
        force: Option<Vec<f64>>,
        f_ext: Option<Vec<f64>>,
    ) -> PyResult<Vec<f64>> {
        guard(|| {
            let m = xjoint::Measurement { alpha: &alpha, alpha_dot: &alpha_dot, f_ext: f_ext.as_deref() };
            let r = xjoint::Reference { q: &q, q_dot: &q_dot, q_ddot: &q_ddot, force: force.as_deref() };
            let mut out = vec![0.0; self.read()?.n_state()];
            self.write()?.state_derivative(&m, &r, &mut out).map_err(to_py)?;
            Ok(out)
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
        alpha0: Vec<f64>,
        state0: Vec<f64>,
        q: Vec<f64>,
        q_dot: Vec<f64>,
        q_ddot: Vec<f64>,
        force: Option<Vec<f64>>,
        f_ext: Option<Vec<f64>>,
        wall_axis: Option<usize>,
        eps: f64,
        progress: Option<Bound<'py, PyAny>>,
    ) -> PyResult<Bound<'py, PyDict>> {
        guard(|| {
            let r = xjoint::Reference { q: &q, q_dot: &q_dot, q_ddot: &q_ddot, force: force.as_deref() };
            let contact = match wall_axis {
                None => xjoint::analysis::Contact::Free,
                Some(axis) => xjoint::analysis::Contact::Wall { axis },
            };
            let mut core = self.write()?;
            let (robot, ctrl) = (&robot.inner, core.as_mut());
            let ss = interruptible_short(py, progress.as_ref(), |i| {
                xjoint::analysis::linearize_state_space(robot, &mut *ctrl, &alpha0, &state0, &r, f_ext.as_deref(), contact, eps, Some(i))
            })?;
            state_space_dict(py, &ss)
        })
    }

    /// Task-space CTC / PCTC: the closed-form state matrix at a model equilibrium
    /// (the controller must return its tensions there).
    fn linearize_closed_form(&self, robot: &PyRobot, alpha0: Vec<f64>, tensions0: Vec<f64>) -> PyResult<Vec<Vec<f64>>> {
        guard(|| {
            let a =
                xjoint::analysis::linearize_task_controller(&robot.inner, self.write()?.as_mut(), &alpha0, &tensions0).map_err(to_py)?;
            Ok(matrix_rows(&a))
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
        alpha0: Vec<f64>,
        state0: Vec<f64>,
        q: Vec<f64>,
        q_dot: Vec<f64>,
        q_ddot: Vec<f64>,
        period: f64,
        substeps: usize,
        force: Option<Vec<f64>>,
        f_ext: Option<Vec<f64>>,
        eps: f64,
        progress: Option<Bound<'py, PyAny>>,
    ) -> PyResult<Bound<'py, PyDict>> {
        guard(|| {
            let r = xjoint::Reference { q: &q, q_dot: &q_dot, q_ddot: &q_ddot, force: force.as_deref() };
            let mut core = self.write()?;
            let (robot, ctrl) = (&robot.inner, core.as_mut());
            let ss = interruptible_short(py, progress.as_ref(), |i| {
                xjoint::analysis::linearize_discrete_state_space(
                    robot,
                    &mut *ctrl,
                    &alpha0,
                    &state0,
                    &r,
                    f_ext.as_deref(),
                    period,
                    substeps,
                    eps,
                    Some(i),
                )
            })?;
            state_space_dict(py, &ss)
        })
    }

    fn diagnostics<'py>(&self, py: Python<'py>) -> PyResult<Bound<'py, PyDict>> {
        guard(|| {
            let ctrl = self.read()?;
            let d = ctrl.diagnostics();
            let out = PyDict::new(py);
            out.set_item("tensions", d.tensions.clone())?;
            out.set_item("gamma", d.gamma.clone())?;
            out.set_item("w", d.w.clone())?;
            out.set_item("lam", d.lambda)?;
            out.set_item("min_cable", d.min_cable)?;
            out.set_item("saturated", d.saturated.clone())?;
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
    fn new(start: Vec<f64>) -> PyResult<Self> {
        guard(|| xjoint::control::trajectory::Trajectory::new(&start).map(|inner| PyTrajectory { inner }).map_err(to_py))
    }

    /// Adds a motion ("cycloidal" or "quintic").
    fn move_to(&mut self, target: Vec<f64>, duration: f64, profile: &str) -> PyResult<()> {
        guard(|| {
            let p = match profile {
                "cycloidal" => xjoint::control::trajectory::Profile::Cycloidal,
                "quintic" => xjoint::control::trajectory::Profile::Quintic,
                other => return Err(to_py(input("profile", format!("unknown '{other}'; use cycloidal or quintic")))),
            };
            self.inner.move_to(&target, duration, p).map(|_| ()).map_err(to_py)
        })
    }

    fn pause(&mut self, duration: f64) -> PyResult<()> {
        guard(|| self.inner.pause(duration).map(|_| ()).map_err(to_py))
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

    /// (q, q_dot, q_ddot) at every time of `t`, each a list of rows.
    fn evaluate(&self, t: Vec<f64>) -> PyResult<TrajectorySamples> {
        guard(|| {
            if let Some(bad) = t.iter().find(|v| !v.is_finite()) {
                return Err(to_py(input("t", format!("times must be finite, got {bad}"))));
            }
            let n = self.inner.dim();
            let (mut qs, mut vs, mut accs) = (Vec::with_capacity(t.len()), Vec::with_capacity(t.len()), Vec::with_capacity(t.len()));
            for ti in t {
                let (mut q, mut v, mut a) = (vec![0.0; n], vec![0.0; n], vec![0.0; n]);
                self.inner.eval_into(ti, &mut q, &mut v, &mut a);
                qs.push(q);
                vs.push(v);
                accs.push(a);
            }
            Ok((qs, vs, accs))
        })
    }
}
