//! Python bindings of the xjoint core: conversion and error mapping only.
//! The public Python API (NumPy arrays, keyword options) lives in `python/xjoint`.

use pyo3::exceptions::PyValueError;
use pyo3::prelude::*;
use pyo3::types::PyDict;

pyo3::create_exception!(_native, XjointError, PyValueError, "An error reported by the xjoint core.");
pyo3::create_exception!(
    _native,
    InternalError,
    XjointError,
    "A bug of xjoint (a panic of the core caught at the binding boundary): please report it."
);

/// The core's error as `xjoint.XjointError` (a `ValueError`) with its message and the
/// attributes `field` (the field or quantity at fault) and `reason`.
pub(crate) fn to_py(e: xjoint::Error) -> PyErr {
    let err = XjointError::new_err(e.to_string());
    Python::attach(|py| {
        let value = err.value(py);
        // setting an attribute on a fresh exception instance cannot fail but for memory
        let _ = value.setattr("field", e.field());
        let _ = value.setattr("reason", e.reason());
    });
    err
}

/// Last-resort conversion at the binding boundary: a panic of the core (a bug, never bad
/// input) as `InternalError` rather than pyo3's `PanicException`. Every entry point's
/// body runs in it.
pub(crate) fn guard<T>(body: impl FnOnce() -> PyResult<T>) -> PyResult<T> {
    std::panic::catch_unwind(std::panic::AssertUnwindSafe(body)).unwrap_or_else(|payload| Err(internal_error(payload)))
}

/// The `InternalError` of a caught panic, with the panic's message.
fn internal_error(payload: Box<dyn std::any::Any + Send>) -> PyErr {
    let what = match (payload.downcast_ref::<&str>(), payload.downcast_ref::<String>()) {
        (Some(s), _) => s.to_string(),
        (_, Some(s)) => s.clone(),
        _ => "a panic without a message".to_string(),
    };
    let err = InternalError::new_err(format!("internal error, please report: {what}"));
    Python::attach(|py| {
        let value = err.value(py);
        let _ = value.setattr("field", "internal");
        let _ = value.setattr("reason", what);
    });
    err
}

/// Runs a long computation of the core in a thread of its own, without the GIL, while this
/// thread waits for it with the GIL released and, every 20 ms, takes the GIL to check for
/// signals and to call `progress(done, total)` (a Python callable, or None) when the
/// computation's count moved. On Ctrl-C (or an exception of `progress`) it sets
/// `interrupt`, the computation stops at its next check, and the exception is raised.
pub(crate) fn interruptible<T: Send>(
    py: Python<'_>,
    interrupt: &xjoint::Interrupt,
    progress: Option<&Bound<'_, PyAny>>,
    work: impl FnOnce() -> xjoint::Result<T> + Send,
) -> PyResult<T> {
    let ended = (std::sync::Mutex::new(false), std::sync::Condvar::new());
    let mut shown = (0, 0);
    let mut report = |now: (u64, u64)| -> PyResult<()> {
        match progress {
            Some(callback) if now != shown && now.1 > 0 => {
                shown = now;
                callback.call1(now).map(|_| ())
            }
            _ => Ok(()),
        }
    };
    std::thread::scope(|scope| {
        let ended = &ended;
        let handle = scope.spawn(move || {
            let result = work();
            *ended.0.lock().unwrap_or_else(|e| e.into_inner()) = true;
            ended.1.notify_all();
            result
        });
        let waited = loop {
            // wakes at once when the work ends (a panicked one is seen at the timeout)
            let finished = py.detach(|| {
                let flag = ended.0.lock().unwrap_or_else(|e| e.into_inner());
                let timeout = std::time::Duration::from_millis(20);
                *ended.1.wait_timeout_while(flag, timeout, |done| !*done).unwrap_or_else(|e| e.into_inner()).0
            });
            if finished || handle.is_finished() {
                break Ok(());
            }
            if let Err(e) = py.check_signals().and_then(|_| report(interrupt.progress())) {
                break Err(e);
            }
        };
        if waited.is_err() {
            interrupt.interrupt();
        }
        let joined = py.detach(|| handle.join());
        waited?;
        match joined {
            Ok(result) => {
                let value = result.map_err(to_py)?;
                report(interrupt.progress())?;
                Ok(value)
            }
            Err(payload) => Err(internal_error(payload)),
        }
    })
}

/// [`interruptible`] for a repeatable call that is usually short (an equilibrium, a rest
/// pose, a linearisation): run inline, without the GIL, under a 20 ms budget, which spares
/// short calls the thread; past the budget it starts again in [`interruptible`].
pub(crate) fn interruptible_short<T: Send>(
    py: Python<'_>,
    progress: Option<&Bound<'_, PyAny>>,
    mut work: impl FnMut(&xjoint::Interrupt) -> xjoint::Result<T> + Send,
) -> PyResult<T> {
    let budget = xjoint::Interrupt::with_deadline(std::time::Instant::now() + std::time::Duration::from_millis(20));
    match py.detach(|| work(&budget)) {
        Err(xjoint::Error::Interrupted { .. }) => {
            let interrupt = xjoint::Interrupt::new();
            interruptible(py, &interrupt, progress, || work(&interrupt))
        }
        done => done.map_err(to_py),
    }
}

fn matrix_rows(m: &nalgebra::DMatrix<f64>) -> Vec<Vec<f64>> {
    (0..m.nrows()).map(|r| (0..m.ncols()).map(|c| m[(r, c)]).collect()).collect()
}

mod settings;
mod sim_bindings;

/// A state-space model as a dict of row lists and names.
fn state_space_dict<'py>(py: Python<'py>, ss: &xjoint::analysis::StateSpace) -> PyResult<Bound<'py, PyDict>> {
    let out = PyDict::new(py);
    for (key, m) in [("a", &ss.a), ("b", &ss.b), ("c", &ss.c), ("d", &ss.d)] {
        out.set_item(key, matrix_rows(m))?;
    }
    out.set_item("states", ss.states.clone())?;
    out.set_item("inputs", ss.inputs.clone())?;
    out.set_item("outputs", ss.outputs.clone())?;
    Ok(out)
}

fn d2(x: xjoint::D2) -> (f64, f64, f64) {
    (x.v, x.d1, x.d2)
}

/// A validated X-joint robot (immutable).
/// A cable as Python sees it: (name, colour, side, attach (0-based), [segment case per joint], [route word per joint]).
type CableRow = (String, String, String, usize, Vec<String>, Vec<String>);
/// (groups of joint indices, T) of the metamodules.
type Metamodules = (Vec<Vec<usize>>, Vec<Vec<f64>>);
/// An admittance's (M_d, D_d, K_d).
type AdmittanceParameters = (Vec<f64>, Vec<f64>, Vec<f64>);
/// (q, q_dot, q_ddot) of a trajectory at given times, each a list of rows.
type TrajectorySamples = (Vec<Vec<f64>>, Vec<Vec<f64>>, Vec<Vec<f64>>);

#[pyclass(frozen, name = "Robot", module = "xjoint._native")]
pub(crate) struct PyRobot {
    pub(crate) inner: xjoint::Robot,
}

#[pymethods]
impl PyRobot {
    /// Reads a robot from TOML text; `origin` names it in error messages.
    #[staticmethod]
    #[pyo3(signature = (text, origin = "<string>"))]
    fn from_toml(text: &str, origin: &str) -> PyResult<Self> {
        guard(|| xjoint::Robot::from_toml_str(text, origin).map(|inner| PyRobot { inner }).map_err(to_py))
    }

    /// Loads a built-in preset by name.
    #[staticmethod]
    fn preset(name: &str) -> PyResult<Self> {
        guard(|| xjoint::presets::load(name).map(|inner| PyRobot { inner }).map_err(to_py))
    }

    /// A generated chain of X-joints (one left cable, n_cables - 1 right cables on metamodules).
    #[staticmethod]
    fn chain(n_joints: usize, n_cables: usize) -> PyResult<Self> {
        guard(|| xjoint::presets::chain(n_joints, n_cables).map(|inner| PyRobot { inner }).map_err(to_py))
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

    /// The description as TOML text (every value resolved as written).
    fn to_toml(&self) -> PyResult<String> {
        guard(|| Ok(self.inner.spec().to_toml_string()))
    }

    /// [(name, colour, side, attach (0-based), [segment case per joint], [route word per joint])]
    fn cables(&self) -> PyResult<Vec<CableRow>> {
        guard(|| {
            Ok(self
                .inner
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
                .collect())
        })
    }

    fn end_effector(&self, alpha: Vec<f64>) -> PyResult<Vec<f64>> {
        guard(|| self.inner.end_effector(&alpha).map(|e| e.to_vec()).map_err(to_py))
    }

    /// A copy with a generated cable routing (strategy name, joints per metamodule) and
    /// the parameters `changes` (as `replace`), validated once.
    fn with_routing(&self, strategy: &str, split: Vec<usize>, changes: &Bound<'_, PyDict>) -> PyResult<PyRobot> {
        guard(|| {
            let strategy = xjoint::RoutingStrategy::parse(strategy).map_err(to_py)?;
            let parsed = parameter_changes(changes)?;
            Ok(PyRobot { inner: self.inner.with_routing(strategy, &split, &borrowed(&parsed)).map_err(to_py)? })
        })
    }

    /// A copy with other cables (each a dict of a robot file's `[[cables]]` table) and the
    /// parameters `changes`, validated once.
    fn with_cables(&self, cables: Vec<Bound<'_, PyDict>>, changes: &Bound<'_, PyDict>) -> PyResult<PyRobot> {
        guard(|| {
            let mut specs = Vec::with_capacity(cables.len());
            for (k, c) in cables.iter().enumerate() {
                let table = toml_table(c)?;
                let spec: xjoint::model::spec::CableSpec = toml::Value::Table(table)
                    .try_into()
                    .map_err(|e: toml::de::Error| to_py(input(&format!("cables[{k}]"), e.message().to_string())))?;
                specs.push(spec);
            }
            let parsed = parameter_changes(changes)?;
            Ok(PyRobot { inner: self.inner.with_cables(specs, &borrowed(&parsed)).map_err(to_py)? })
        })
    }

    /// A modified copy, validated again: `changes` maps parameter names (see
    /// `replaceable()`) to a number, a list of numbers, a word or None (the default).
    fn replace(&self, changes: &Bound<'_, PyDict>) -> PyResult<PyRobot> {
        guard(|| {
            let parsed = parameter_changes(changes)?;
            Ok(PyRobot { inner: self.inner.replace(&borrowed(&parsed)).map_err(to_py)? })
        })
    }

    /// The rows of the end-effector Jacobian for `outputs` (letters among x, y, g, in the order given).
    fn jacobian(&self, alpha: Vec<f64>, outputs: &str) -> PyResult<Vec<Vec<f64>>> {
        guard(|| self.inner.jacobian(&alpha, self::outputs(outputs)?).map(|j| matrix_rows(&j)).map_err(to_py))
    }

    /// J_dot alpha_dot for `outputs`.
    fn jacobian_dot_times(&self, alpha: Vec<f64>, alpha_dot: Vec<f64>, outputs: &str) -> PyResult<Vec<f64>> {
        guard(|| self.inner.jacobian_dot_times(&alpha, &alpha_dot, self::outputs(outputs)?).map(|v| v.as_slice().to_vec()).map_err(to_py))
    }

    fn cable_lengths(&self, alpha: Vec<f64>) -> PyResult<Vec<f64>> {
        guard(|| self.inner.cable_lengths(&alpha).map_err(to_py))
    }

    /// Per cable: its pulleys as (level, side), whether a taut cable touches each, and the
    /// wrap angles of the papers' model (every pulley in contact) [rad].
    #[allow(clippy::type_complexity)]
    fn pulley_contact(&self, alpha: Vec<f64>) -> PyResult<Vec<(Vec<(usize, &'static str)>, Vec<bool>, Vec<f64>)>> {
        guard(|| {
            let contacts = self.inner.pulley_contact(&alpha).map_err(to_py)?;
            Ok(contacts
                .into_iter()
                .map(|c| {
                    let pulleys =
                        c.pulleys.iter().map(|&(level, side)| (level, if side == xjoint::Side::Left { "left" } else { "right" })).collect();
                    (pulleys, c.touched, c.wrapped_angles)
                })
                .collect())
        })
    }

    /// "wrapped" (the papers' model) or "taut".
    #[getter]
    fn pulley_contact_model(&self) -> PyResult<&'static str> {
        guard(|| Ok(self.inner.pulley_contact_model().word()))
    }

    fn motor_angles(&self, alpha: Vec<f64>) -> PyResult<Vec<f64>> {
        guard(|| self.inner.motor_angles(&alpha).map_err(to_py))
    }

    /// Everything one evaluation gives, as a dict of lists.
    fn evaluate<'py>(&self, py: Python<'py>, alpha: Vec<f64>, alpha_dot: Vec<f64>) -> PyResult<Bound<'py, PyDict>> {
        guard(|| {
            let mut data = self.inner.create_data();
            self.inner.evaluate(&mut data, &alpha, &alpha_dot).map_err(to_py)?;
            let out = PyDict::new(py);
            out.set_item("mass", matrix_rows(&data.mass))?;
            out.set_item("bias", data.bias.as_slice().to_vec())?;
            out.set_item("coriolis", data.coriolis.as_slice().to_vec())?;
            out.set_item("potential_gradient", data.potential_gradient.as_slice().to_vec())?;
            out.set_item("friction", data.friction.as_slice().to_vec())?;
            out.set_item("potential_energy", data.potential_energy)?;
            out.set_item("lengths", data.lengths.as_slice().to_vec())?;
            out.set_item("z", matrix_rows(&data.z))?;
            out.set_item("z_dot_t_alpha_dot", data.z_dot_t_alpha_dot.as_slice().to_vec())?;
            out.set_item("ee", data.ee.as_slice().to_vec())?;
            out.set_item("jacobian", matrix_rows(&data.jacobian))?;
            out.set_item("jacobian_dot_alpha_dot", data.jacobian_dot_alpha_dot.as_slice().to_vec())?;
            Ok(out)
        })
    }

    #[pyo3(signature = (alpha, alpha_dot, tensions, f_ext = None))]
    fn forward_dynamics(&self, alpha: Vec<f64>, alpha_dot: Vec<f64>, tensions: Vec<f64>, f_ext: Option<Vec<f64>>) -> PyResult<Vec<f64>> {
        guard(|| self.inner.forward_dynamics(&alpha, &alpha_dot, &tensions, f_ext.as_deref()).map_err(to_py))
    }

    fn inverse_dynamics(&self, alpha: Vec<f64>, alpha_dot: Vec<f64>, alpha_ddot: Vec<f64>) -> PyResult<Vec<f64>> {
        guard(|| self.inner.inverse_dynamics(&alpha, &alpha_dot, &alpha_ddot).map_err(to_py))
    }

    fn kinetic_energy(&self, alpha: Vec<f64>, alpha_dot: Vec<f64>) -> PyResult<f64> {
        guard(|| self.inner.kinetic_energy(&alpha, &alpha_dot).map_err(to_py))
    }

    fn potential_energy(&self, alpha: Vec<f64>) -> PyResult<f64> {
        guard(|| self.inner.potential_energy(&alpha).map_err(to_py))
    }

    /// Per joint: dict of (value, d/dalpha, d2/dalpha2) for h, l_left, l_right, phi, psi.
    fn joint_geometry<'py>(&self, py: Python<'py>, alpha: Vec<f64>) -> PyResult<Vec<Bound<'py, PyDict>>> {
        guard(|| {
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
        })
    }

    /// Per joint, world coordinates of the tips [A, B, C, D] (base left/right, top left/right).
    fn joint_points(&self, alpha: Vec<f64>) -> PyResult<Vec<[[f64; 2]; 4]>> {
        guard(|| {
            let pts = self.inner.joint_points(&alpha).map_err(to_py)?;
            Ok(pts.iter().map(|p| [p.a, p.b, p.c, p.d]).collect())
        })
    }

    /// Rest pose (no tension): (alpha, residual, iterations, min_stiffness); Ctrl-C stops
    /// it, `progress(done, total)` is called as its iterations go (total: their cap).
    #[pyo3(signature = (start = None, *, progress = None))]
    fn rest_pose(
        &self,
        py: Python<'_>,
        start: Option<Vec<f64>>,
        progress: Option<Bound<'_, PyAny>>,
    ) -> PyResult<(Vec<f64>, f64, usize, f64)> {
        guard(|| {
            let r = interruptible_short(py, progress.as_ref(), |i| self.inner.rest_pose_with(start.as_deref(), Some(i)))?;
            Ok((r.alpha, r.residual, r.iterations, r.min_stiffness))
        })
    }

    /// Equilibrium with minimum tension. `targets`: (kind, index, value) with
    /// kind in "x", "y", "gamma", "alpha", "reduced". Ctrl-C stops it; `progress(done, total)`
    /// counts its Newton iterations (total: n_cables x max_iterations).
    #[pyo3(signature = (targets, *, f_min, f_ext = None, start_alpha = None, start_tensions = None,
                        start_min_cable = None, max_iterations = 100, tolerance = 1e-10, progress = None))]
    #[allow(clippy::too_many_arguments)]
    fn equilibrium<'py>(
        &self,
        py: Python<'py>,
        targets: Vec<(String, usize, f64)>,
        f_min: f64,
        f_ext: Option<Vec<f64>>,
        start_alpha: Option<Vec<f64>>,
        start_tensions: Option<Vec<f64>>,
        start_min_cable: Option<usize>,
        max_iterations: i64,
        tolerance: f64,
        progress: Option<Bound<'py, PyAny>>,
    ) -> PyResult<Bound<'py, PyDict>> {
        guard(|| {
            let mut parsed = Vec::with_capacity(targets.len());
            for (kind, index, value) in targets {
                parsed.push(match kind.as_str() {
                    "x" => xjoint::Target::X(value),
                    "y" => xjoint::Target::Y(value),
                    "gamma" => xjoint::Target::Gamma(value),
                    "alpha" => xjoint::Target::Joint(index, value),
                    "reduced" => xjoint::Target::Reduced(index, value),
                    other => return Err(to_py(input("target", format!("unknown kind '{other}'")))),
                });
            }
            let max_iterations = usize::try_from(max_iterations)
                .map_err(|_| to_py(input("max_iterations", format!("must be >= 1, got {max_iterations}"))))?;
            let options = xjoint::EquilibriumOptions {
                f_min,
                f_ext,
                start_alpha,
                start_tensions,
                start_min_cable,
                max_iterations,
                tolerance,
                interrupt: None,
            };
            let e = interruptible_short(py, progress.as_ref(), |i| {
                self.inner.equilibrium(&parsed, &xjoint::EquilibriumOptions { interrupt: Some(i.clone()), ..options.clone() })
            })?;
            let out = PyDict::new(py);
            out.set_item("alpha", e.alpha)?;
            out.set_item("tensions", e.tensions)?;
            out.set_item("min_cable", e.min_cable)?;
            out.set_item("residual", e.residual)?;
            out.set_item("iterations", e.iterations)?;
            Ok(out)
        })
    }

    /// P, PZ, n_PZ and the singular values of Z at alpha.
    fn projection<'py>(&self, py: Python<'py>, alpha: Vec<f64>) -> PyResult<Bound<'py, PyDict>> {
        guard(|| {
            let p = self.inner.projection(&alpha).map_err(to_py)?;
            let out = PyDict::new(py);
            out.set_item("p", matrix_rows(&p.p))?;
            out.set_item("pz", matrix_rows(&p.pz))?;
            out.set_item("n_pz", p.n_pz.as_slice().to_vec())?;
            out.set_item("singular_values", p.singular_values.as_slice().to_vec())?;
            Ok(out)
        })
    }

    /// Exact stiffness K = d(d - Z f - J^T f_q)/d alpha.
    #[pyo3(signature = (alpha, tensions, f_ext = None))]
    fn stiffness(&self, alpha: Vec<f64>, tensions: Vec<f64>, f_ext: Option<Vec<f64>>) -> PyResult<Vec<Vec<f64>>> {
        guard(|| self.inner.stiffness(&alpha, &tensions, f_ext.as_deref()).map(|k| matrix_rows(&k)).map_err(to_py))
    }

    /// d(alpha, 0) - Z f - J^T f_q.
    #[pyo3(signature = (alpha, tensions, f_ext = None))]
    fn static_residual(&self, alpha: Vec<f64>, tensions: Vec<f64>, f_ext: Option<Vec<f64>>) -> PyResult<Vec<f64>> {
        guard(|| self.inner.static_residual(&alpha, &tensions, f_ext.as_deref()).map_err(to_py))
    }

    /// Z_mu of capstan friction (rows: joints, columns: cables); sliding "velocity", "reeling-in" or "paying-out".
    fn capstan_transmission(&self, alpha: Vec<f64>, alpha_dot: Vec<f64>, sliding: &str) -> PyResult<Vec<Vec<f64>>> {
        guard(|| {
            let sliding = xjoint::Sliding::parse(sliding).map_err(to_py)?;
            self.inner.capstan_transmission(&alpha, &alpha_dot, sliding).map(|z| matrix_rows(&z)).map_err(to_py)
        })
    }

    /// d(alpha, 0) - Z_mu f - J^T f_q with every cable sliding as `sliding` says.
    #[pyo3(signature = (alpha, tensions, sliding, f_ext = None))]
    fn static_residual_with_friction(
        &self,
        alpha: Vec<f64>,
        tensions: Vec<f64>,
        sliding: &str,
        f_ext: Option<Vec<f64>>,
    ) -> PyResult<Vec<f64>> {
        guard(|| {
            let sliding = xjoint::Sliding::parse(sliding).map_err(to_py)?;
            self.inner.static_residual_with_friction(&alpha, &tensions, f_ext.as_deref(), sliding).map_err(to_py)
        })
    }

    /// (alpha, residual, iterations) of the pose the motor tensions hold, the cables sliding as `sliding` says.
    #[pyo3(signature = (tensions, sliding, f_ext = None, start = None, tolerance = 1e-10, max_iterations = 100))]
    fn pose_under_tensions(
        &self,
        tensions: Vec<f64>,
        sliding: &str,
        f_ext: Option<Vec<f64>>,
        start: Option<Vec<f64>>,
        tolerance: f64,
        max_iterations: usize,
    ) -> PyResult<(Vec<f64>, f64, usize)> {
        guard(|| {
            let sliding = xjoint::Sliding::parse(sliding).map_err(to_py)?;
            let e = self
                .inner
                .pose_under_tensions(&tensions, f_ext.as_deref(), sliding, start.as_deref(), tolerance, max_iterations)
                .map_err(to_py)?;
            Ok((e.alpha, e.residual, e.iterations))
        })
    }

    /// The motors' friction force [N] (the robot's law) along a motion sampled at `t` [s] with
    /// motor rates `theta_dot` [rad/s] (rows: samples, columns: cables), the bristles at rest first.
    fn motor_friction_along(&self, t: Vec<f64>, theta_dot: Vec<Vec<f64>>) -> PyResult<Vec<Vec<f64>>> {
        guard(|| {
            let nc = self.inner.n_cables();
            if t.len() != theta_dot.len() {
                return Err(to_py(input("theta_dot", format!("expected one row per time ({}), got {}", t.len(), theta_dot.len()))));
            }
            if let Some(k) = theta_dot.iter().position(|row| row.len() != nc) {
                return Err(to_py(input(&format!("theta_dot[{k}]"), format!("expected {nc} rates (one per cable)"))));
            }
            if t.iter().chain(theta_dot.iter().flatten()).any(|v| !v.is_finite()) || t.windows(2).any(|w| w[1] < w[0]) {
                return Err(to_py(input("t, theta_dot", "expected finite values and non-decreasing times".to_string())));
            }
            let friction = self.inner.motor_friction();
            let mut out = vec![vec![0.0; nc]; t.len()];
            let mut column = vec![0.0; t.len()];
            for j in 0..nc {
                let v: Vec<f64> = theta_dot.iter().map(|row| row[j]).collect();
                friction.along(j, self.inner.f_s()[j], self.inner.c_s(), &t, &v, &mut column);
                for (row, f) in out.iter_mut().zip(&column) {
                    row[j] = *f;
                }
            }
            Ok(out)
        })
    }

    /// Cable-pulley friction coefficient of each cable (capstan).
    #[getter]
    fn capstan_mu(&self) -> PyResult<Vec<f64>> {
        guard(|| Ok(self.inner.capstan_mu().to_vec()))
    }

    /// (groups of joint indices, T).
    fn metamodules(&self) -> PyResult<Metamodules> {
        guard(|| {
            let m = self.inner.metamodules();
            Ok((m.groups, matrix_rows(&m.t)))
        })
    }

    fn __repr__(&self) -> PyResult<String> {
        guard(|| Ok(format!("Robot('{}', n_joints={}, n_cables={})", self.inner.name(), self.inner.n_joints(), self.inner.n_cables())))
    }
}

fn to_matrix(rows: &[Vec<f64>], name: &str) -> PyResult<nalgebra::DMatrix<f64>> {
    let r = rows.len();
    let c = rows.first().map_or(0, |x| x.len());
    if r == 0 || c == 0 || rows.iter().any(|x| x.len() != c) {
        return Err(to_py(input(name, "expected a non-empty rectangular matrix".into())));
    }
    for (i, row) in rows.iter().enumerate() {
        if let Some(j) = row.iter().position(|v| !v.is_finite()) {
            return Err(to_py(input(name, format!("entry ({i}, {j}) is not finite: {}", row[j]))));
        }
    }
    Ok(nalgebra::DMatrix::from_fn(r, c, |i, j| rows[i][j]))
}

/// Tension distribution for A f = Gamma with bounds: closed form for one degree
/// of redundancy ("closed-form"), a QP otherwise ("qp"). Returns a dict.
#[pyfunction]
#[pyo3(signature = (a, gamma, lower, upper = None, *, saturate = false, method = "auto"))]
fn distribute_tensions<'py>(
    py: Python<'py>,
    a: Vec<Vec<f64>>,
    gamma: Vec<f64>,
    lower: Vec<f64>,
    upper: Option<Vec<f64>>,
    saturate: bool,
    method: &str,
) -> PyResult<Bound<'py, PyDict>> {
    guard(|| {
        let a = to_matrix(&a, "A")?;
        let (m, nc) = a.shape();
        let closed = match method {
            "auto" => m + 1 == nc && a.clone().svd(false, false).singular_values.min() > 1e-12 * a.amax(),
            "closed-form" => true,
            "qp" => false,
            other => return Err(to_py(input("method", format!("unknown '{other}'; use auto, closed-form or qp")))),
        };
        let out = PyDict::new(py);
        if closed {
            if m + 1 != nc {
                return Err(to_py(input("A", format!("the closed form needs N_c - 1 equations for N_c cables, got {m} x {nc}"))));
            }
            let policy = if saturate { xjoint::UpperBound::Saturate } else { xjoint::UpperBound::Fail };
            let mut tda = xjoint::Tda::new(nc);
            let d = tda.solve(&a, &gamma, &lower, upper.as_deref(), policy).map_err(to_py)?;
            out.set_item("tensions", d.tensions.as_slice().to_vec())?;
            out.set_item("lam", d.lambda)?;
            out.set_item("min_cable", d.min_cable)?;
            out.set_item("saturated", d.saturated.clone())?;
            out.set_item("null_vector", d.null_vector.as_slice().to_vec())?;
            out.set_item("method", "closed-form")?;
        } else {
            if saturate {
                return Err(to_py(input("saturate", "only the closed form saturates; the QP enforces the upper bounds".into())));
            }
            let mut qp = xjoint::QpTda::new(m, nc, upper.is_some()).map_err(to_py)?;
            let f = qp.solve(&a, &gamma, &lower, upper.as_deref()).map_err(to_py)?;
            let min_cable = (0..nc).min_by(|x, y| (f[*x] - lower[*x]).total_cmp(&(f[*y] - lower[*y])));
            out.set_item("tensions", f.as_slice().to_vec())?;
            out.set_item("lam", None::<f64>)?;
            out.set_item("min_cable", min_cable)?;
            out.set_item("saturated", vec![false; nc])?;
            out.set_item("null_vector", Vec::<f64>::new())?;
            out.set_item("method", "qp")?;
        }
        Ok(out)
    })
}

fn outputs(text: &str) -> PyResult<xjoint::Outputs> {
    xjoint::Outputs::parse(text).map_err(to_py)
}

/// A Python value as TOML (what a scenario file would hold): bool, int, float, str, lists, dicts.
fn toml_value(key: &str, v: &Bound<'_, PyAny>) -> PyResult<toml::Value> {
    use pyo3::types::{PyBool, PyFloat, PyInt, PyList, PyString, PyTuple};
    if v.is_instance_of::<PyBool>() {
        Ok(toml::Value::Boolean(v.extract()?))
    } else if v.is_instance_of::<PyInt>() {
        Ok(toml::Value::Integer(v.extract()?))
    } else if v.is_instance_of::<PyFloat>() {
        Ok(toml::Value::Float(v.extract()?))
    } else if v.is_instance_of::<PyString>() {
        Ok(toml::Value::String(v.extract()?))
    } else if v.is_instance_of::<PyList>() || v.is_instance_of::<PyTuple>() {
        let items: Vec<Bound<'_, PyAny>> = v.try_iter()?.collect::<PyResult<_>>()?;
        Ok(toml::Value::Array(items.iter().map(|x| toml_value(key, x)).collect::<PyResult<_>>()?))
    } else if let Ok(d) = v.cast::<PyDict>() {
        Ok(toml::Value::Table(toml_table(d)?))
    } else if let Ok(x) = v.extract::<f64>() {
        Ok(toml::Value::Float(x)) // NumPy scalars
    } else {
        Err(to_py(input(key, format!("expected a number, a word, true/false, a list or a table, got {}", v.get_type().name()?))))
    }
}

/// A dict as a TOML table; keys whose value is None are left out (the default).
fn toml_table(d: &Bound<'_, PyDict>) -> PyResult<toml::Table> {
    let mut table = toml::Table::new();
    for (k, v) in d.iter() {
        let key: String = k.extract()?;
        if !v.is_none() {
            let value = toml_value(&key, &v)?;
            table.insert(key, value);
        }
    }
    Ok(table)
}

/// The parameter changes of `replace`: names to a number, a list of numbers, a word or None.
fn parameter_changes(changes: &Bound<'_, PyDict>) -> PyResult<Vec<(String, xjoint::ParameterValue)>> {
    let mut parsed = Vec::with_capacity(changes.len());
    for (key, value) in changes.iter() {
        let name: String = key.extract()?;
        let v = if value.is_none() {
            xjoint::ParameterValue::Default
        } else if let Ok(x) = value.extract::<f64>() {
            xjoint::ParameterValue::Number(x)
        } else if let Ok(w) = value.extract::<String>() {
            xjoint::ParameterValue::Word(w)
        } else if let Ok(list) = value.extract::<Vec<f64>>() {
            xjoint::ParameterValue::List(list)
        } else {
            return Err(to_py(input(&name, "expected a number, a list of numbers, a word or None".into())));
        };
        parsed.push((name, v));
    }
    Ok(parsed)
}

fn borrowed(parsed: &[(String, xjoint::ParameterValue)]) -> Vec<(&str, xjoint::ParameterValue)> {
    parsed.iter().map(|(n, v)| (n.as_str(), v.clone())).collect()
}

/// A bad-input error naming the quantity.
pub(crate) fn input(quantity: &str, reason: String) -> xjoint::Error {
    xjoint::Error::Input { quantity: quantity.into(), reason }
}

/// A controller of the core (task CTC, PCTC, PHFMC, admittance, supervisor, joint CTC).
/// Its core is locked by each call: a call that changes it (a step, a simulation, a
/// linearisation) is refused with an `XjointError` while another thread uses it, rather than
/// pyo3's "Already mutably borrowed"; maps only read it.
#[pyclass(frozen, name = "Controller", module = "xjoint._native")]
pub(crate) struct PyController {
    inner: std::sync::RwLock<Box<dyn xjoint::Controller + Send + Sync>>,
    /// The controlled coordinates as letters ("" for the joint CTC).
    outputs: String,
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

/// Stability map over a grid of reduced angles (radians), in parallel; returns flat arrays.
/// Ctrl-C stops it; `progress(done, total)` counts the grid points.
#[pyfunction]
#[pyo3(signature = (robot, controller, outputs, axes, *, f_min = 10.0, threads = 0, progress = None,
                    structural_zeros = 0, closed_form = true))]
#[allow(clippy::too_many_arguments)]
fn stability_map<'py>(
    py: Python<'py>,
    robot: &PyRobot,
    controller: &PyController,
    outputs: &str,
    axes: Vec<Vec<f64>>,
    f_min: f64,
    threads: usize,
    progress: Option<Bound<'py, PyAny>>,
    structural_zeros: usize,
    closed_form: bool,
) -> PyResult<Bound<'py, PyDict>> {
    guard(|| {
        let out = self::outputs(outputs)?;
        let interrupt = xjoint::Interrupt::new();
        let options = xjoint::analysis::maps::MapOptions {
            f_min,
            threads,
            structural_zeros,
            closed_form,
            interrupt: Some(interrupt.clone()),
            ..Default::default()
        };
        let ctrl_guard = controller.read()?;
        let (robot, ctrl) = (&robot.inner, ctrl_guard.as_ref());
        let map = interruptible(py, &interrupt, progress.as_ref(), || {
            xjoint::analysis::maps::reduced_angle_map(robot, ctrl, out, &axes, &options)
        })?;
        let d = PyDict::new(py);
        d.set_item("shape", map.shape)?;
        d.set_item("max_real", map.max_real)?;
        d.set_item("feasible", map.feasible)?;
        d.set_item("det_jc", map.det_jc)?;
        d.set_item("alpha", map.alpha)?;
        d.set_item("status", map.status.iter().map(|s| *s as u8).collect::<Vec<u8>>())?;
        Ok(d)
    })
}

/// The wrench-feasible workspace (fully actuated robots, axes over the joint angles) or
/// the tension-feasible workspace (underactuated, axes over the reduced angles). Ctrl-C
/// stops it; `progress(done, total)` counts the grid points.
#[pyfunction]
#[pyo3(signature = (robot, axes, *, f_min = 10.0, f_max = 100.0, forces = Vec::new(), threads = 0, progress = None))]
#[allow(clippy::too_many_arguments)]
fn feasible_workspace<'py>(
    py: Python<'py>,
    robot: &PyRobot,
    axes: Vec<Vec<f64>>,
    f_min: f64,
    f_max: f64,
    forces: Vec<Vec<f64>>,
    threads: usize,
    progress: Option<Bound<'py, PyAny>>,
) -> PyResult<Bound<'py, PyDict>> {
    guard(|| {
        let interrupt = xjoint::Interrupt::new();
        let options =
            xjoint::analysis::WorkspaceOptions { f_min, f_max, forces, threads, interrupt: Some(interrupt.clone()), ..Default::default() };
        let r = &robot.inner;
        let (kind, map) =
            interruptible(py, &interrupt, progress.as_ref(), || xjoint::analysis::feasible_workspace_map(r, &axes, &options))?;
        let d = PyDict::new(py);
        d.set_item("kind", kind.name())?;
        d.set_item("share", map.feasible_share())?;
        d.set_item("area", map.feasible_area())?;
        d.set_item("shape", map.shape)?;
        d.set_item("feasible", map.feasible)?;
        d.set_item("margin", map.margin)?;
        d.set_item("max_tension", map.max_tension)?;
        d.set_item("stiffness", map.stiffness)?;
        d.set_item("alpha", map.alpha)?;
        d.set_item("ee", map.ee)?;
        Ok(d)
    })
}

/// The vertices of the force box [-f_x, f_x] x [-f_y, f_y].
#[pyfunction]
fn box_vertices(f_x: f64, f_y: f64) -> PyResult<Vec<Vec<f64>>> {
    guard(|| Ok(xjoint::analysis::box_vertices(f_x, f_y)))
}

/// Names of the stability-map point statuses, indexed by their codes.
#[pyfunction]
fn map_status_names() -> PyResult<Vec<&'static str>> {
    guard(|| Ok(xjoint::analysis::maps::PointStatus::ALL.iter().map(|s| s.name()).collect()))
}

/// Names of the built-in presets.
#[pyfunction]
fn presets() -> PyResult<Vec<&'static str>> {
    guard(|| Ok(xjoint::presets::names()))
}

/// TOML text of a built-in preset.
#[pyfunction]
fn preset_toml(name: &str) -> PyResult<&'static str> {
    guard(|| xjoint::presets::text(name).map_err(to_py))
}

/// Joint angle from an encoder angle on the left (phi) or right (psi) diagonal bar (seed 001 Eq. 38).
#[pyfunction]
#[pyo3(signature = (angle, *, on_left_bar, diagonal_length, short_length))]
fn alpha_from_encoder(angle: f64, on_left_bar: bool, diagonal_length: f64, short_length: f64) -> PyResult<f64> {
    guard(|| Ok(xjoint::alpha_from_encoder(angle, on_left_bar, diagonal_length, short_length)))
}

/// Every split of `n_joints` joints into `groups` metamodules of at least `min_size` joints.
#[pyfunction]
#[pyo3(signature = (n_joints, groups, min_size = 1))]
fn metamodule_splits(n_joints: usize, groups: usize, min_size: usize) -> PyResult<Vec<Vec<usize>>> {
    guard(|| xjoint::metamodule_splits(n_joints, groups, min_size).map_err(to_py))
}

/// The names of the generated routing strategies.
#[pyfunction]
fn routing_strategies() -> PyResult<Vec<&'static str>> {
    guard(|| Ok(xjoint::RoutingStrategy::ALL.iter().map(|s| s.name()).collect()))
}

/// "wrench-feasible" (fully actuated) or "tension-feasible" (underactuated).
#[pyfunction]
fn workspace_kind(robot: &PyRobot) -> PyResult<&'static str> {
    guard(|| Ok(xjoint::analysis::workspace_kind(&robot.inner).name()))
}

/// A test hook: panics (in the calling thread, or in the worker thread of a long call when
/// `in_worker`), to show that a panic reaches Python as `InternalError`.
#[pyfunction]
#[pyo3(signature = (in_worker = false))]
fn _debug_panic(py: Python<'_>, in_worker: bool) -> PyResult<()> {
    guard(|| {
        if in_worker {
            interruptible(py, &xjoint::Interrupt::new(), None, || -> xjoint::Result<()> { panic!("the test hook _debug_panic (worker)") })
        } else {
            panic!("the test hook _debug_panic")
        }
    })
}

/// The parameter names `Robot.replace` takes.
#[pyfunction]
fn replaceable() -> PyResult<Vec<&'static str>> {
    guard(|| Ok(xjoint::REPLACEABLE.iter().map(|(name, _)| *name).collect()))
}

#[pymodule]
fn _native(m: &Bound<'_, PyModule>) -> PyResult<()> {
    m.add_class::<PyRobot>()?;
    m.add_class::<PyController>()?;
    m.add_class::<PyTrajectory>()?;
    m.add_class::<sim_bindings::PyWall>()?;
    m.add_class::<sim_bindings::PyJointStop>()?;
    m.add_class::<sim_bindings::PyPlantOptions>()?;
    m.add_class::<sim_bindings::PySensorOptions>()?;
    m.add("__version__", env!("CARGO_PKG_VERSION"))?;
    m.add("XjointError", m.py().get_type::<XjointError>())?;
    m.add("InternalError", m.py().get_type::<InternalError>())?;
    m.add_function(wrap_pyfunction!(presets, m)?)?;
    m.add_function(wrap_pyfunction!(settings::controller_settings, m)?)?;
    m.add_function(wrap_pyfunction!(_debug_panic, m)?)?;
    m.add_function(wrap_pyfunction!(replaceable, m)?)?;
    m.add_function(wrap_pyfunction!(metamodule_splits, m)?)?;
    m.add_function(wrap_pyfunction!(routing_strategies, m)?)?;
    m.add_function(wrap_pyfunction!(workspace_kind, m)?)?;
    m.add_function(wrap_pyfunction!(map_status_names, m)?)?;
    m.add_function(wrap_pyfunction!(stability_map, m)?)?;
    m.add_function(wrap_pyfunction!(feasible_workspace, m)?)?;
    m.add_function(wrap_pyfunction!(box_vertices, m)?)?;
    m.add_function(wrap_pyfunction!(preset_toml, m)?)?;
    m.add_function(wrap_pyfunction!(alpha_from_encoder, m)?)?;
    m.add_function(wrap_pyfunction!(distribute_tensions, m)?)?;
    m.add_function(wrap_pyfunction!(sim_bindings::simulate, m)?)?;
    m.add_function(wrap_pyfunction!(sim_bindings::butterworth3, m)?)?;
    m.add_function(wrap_pyfunction!(sim_bindings::predict_elongations, m)?)?;
    m.add_function(wrap_pyfunction!(sim_bindings::estimate_joint_angles, m)?)?;
    m.add_function(wrap_pyfunction!(sim_bindings::dry_friction_sign, m)?)?;
    Ok(())
}
