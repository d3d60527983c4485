//! The robot (`xjoint::Robot`): parsed and validated once, compared with the core's `==`,
//! pickled as its validated description (JSON of the spec, no TOML), evaluated from NumPy
//! arrays into NumPy arrays; and the module functions about robots (presets, routings,
//! replaceable parameters).

use numpy::{PyArray1, PyArray2, PyArrayMethods};
use pyo3::prelude::*;
use pyo3::types::{PyBytes, PyDict};

use crate::convert::{
    array1, array2, bad, borrowed, matrix_out, optional_vector, outputs, parameter_changes, rows, slice, toml_table, vector, vector_out,
    Vector,
};
use crate::errors::{guard, input, interruptible_short, to_py};
use crate::evaluation::PyEvaluation;

fn d2(x: xjoint::D2) -> (f64, f64, f64) {
    (x.v, x.d1, x.d2)
}

/// A cable as Python sees it: (name, colour, side, attach (0-based), [segment case per joint], [route word per joint]).
pub(crate) type CableRow = (String, String, String, usize, Vec<String>, Vec<String>);
/// (groups of joint indices, T) of the metamodules.
type Metamodules<'py> = (Vec<Vec<usize>>, Bound<'py, PyArray2<f64>>);
/// Per cable: its pulleys as (level, side), whether a taut cable touches each, the wrap angles.
type ContactRow<'py> = (Vec<(usize, &'static str)>, Bound<'py, PyArray1<bool>>, Bound<'py, PyArray1<f64>>);

/// A validated X-joint robot (immutable). `==` is the core's (every parameter equal),
/// the hash its fingerprint of the description; a pickle holds the validated description.
#[pyclass(frozen, eq, name = "Robot", module = "xjoint._native")]
pub(crate) struct PyRobot {
    pub(crate) inner: xjoint::Robot,
    /// The buffers of one evaluation, reused by the calls that evaluate the model (a thread
    /// that finds them in use makes its own).
    scratch: std::sync::Mutex<Option<xjoint::Data>>,
}

impl PartialEq for PyRobot {
    fn eq(&self, other: &Self) -> bool {
        self.inner == other.inner
    }
}

impl PyRobot {
    pub(crate) fn new(inner: xjoint::Robot) -> Self {
        PyRobot { inner, scratch: std::sync::Mutex::new(None) }
    }

    /// Runs `work` with this robot's evaluation buffers (or fresh ones while another thread has them).
    fn with_data<T>(&self, work: impl FnOnce(&mut xjoint::Data) -> xjoint::Result<T>) -> PyResult<T> {
        match self.scratch.try_lock() {
            Ok(mut slot) => work(slot.get_or_insert_with(|| self.inner.create_data())),
            Err(_) => work(&mut self.inner.create_data()),
        }
        .map_err(to_py)
    }
}

#[pymethods]
impl PyRobot {
    /// Reads a robot from TOML text; `origin` names it in error messages.
    #[staticmethod]
    #[pyo3(signature = (text, origin = "<string>"))]
    fn from_toml(text: &str, origin: &str) -> PyResult<Self> {
        guard(|| xjoint::Robot::from_toml_str(text, origin).map(PyRobot::new).map_err(to_py))
    }

    /// Loads a built-in preset by name.
    #[staticmethod]
    fn preset(name: &str) -> PyResult<Self> {
        guard(|| xjoint::presets::load(name).map(PyRobot::new).map_err(to_py))
    }

    /// A generated chain of X-joints (one left cable, n_cables - 1 right cables on metamodules).
    #[staticmethod]
    fn chain(n_joints: usize, n_cables: usize) -> PyResult<Self> {
        guard(|| xjoint::presets::chain(n_joints, n_cables).map(PyRobot::new).map_err(to_py))
    }

    /// Pickles as (_robot_from_state, (the validated description as JSON,)): no TOML text.
    fn __reduce__<'py>(&self, py: Python<'py>) -> PyResult<Pickled<'py>> {
        guard(|| pickled(py, self.inner.spec(), "_robot_from_state"))
    }

    /// The core's fingerprint of the description: equal robots have equal hashes.
    fn __hash__(&self) -> PyResult<u64> {
        guard(|| Ok(self.inner.fingerprint()))
    }

    /// A robot is immutable: its copies are itself.
    fn __copy__(slf: PyRef<'_, Self>) -> PyResult<PyRef<'_, Self>> {
        guard(move || Ok(slf))
    }

    fn __deepcopy__<'py>(slf: PyRef<'py, Self>, _memo: &Bound<'py, PyAny>) -> PyResult<PyRef<'py, Self>> {
        guard(move || Ok(slf))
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

    /// Every resolved parameter (the core's defaults applied), as a dict of numbers, words and arrays.
    fn parameters<'py>(&self, py: Python<'py>) -> PyResult<Bound<'py, PyDict>> {
        guard(|| parameters_dict(py, &self.inner))
    }

    /// [(name, colour, side, attach (0-based), [segment case per joint], [route word per joint])]
    fn cables(&self) -> PyResult<Vec<CableRow>> {
        guard(|| Ok(cable_rows(&self.inner)))
    }

    /// End-effector pose [x, y, gamma], into `out` when given.
    #[pyo3(signature = (alpha, *, out = None))]
    fn end_effector<'py>(
        &self,
        py: Python<'py>,
        alpha: &Bound<'py, PyAny>,
        out: Option<&Bound<'py, PyAny>>,
    ) -> PyResult<Bound<'py, PyArray1<f64>>> {
        guard(|| {
            let ee = self.inner.end_effector(vector(alpha, "alpha")?.as_slice()).map_err(to_py)?;
            vector_out(py, out, &ee)
        })
    }

    /// A copy with a generated cable routing (strategy name, joints per metamodule) and
    /// the parameters `changes` (as `replace`), validated once.
    fn with_routing(&self, strategy: &str, split: Vec<usize>, changes: &Bound<'_, PyDict>) -> PyResult<PyRobot> {
        guard(|| {
            let strategy = xjoint::RoutingStrategy::parse(strategy).map_err(to_py)?;
            let parsed = parameter_changes(changes)?;
            Ok(PyRobot::new(self.inner.with_routing(strategy, &split, &borrowed(&parsed)).map_err(to_py)?))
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
            Ok(PyRobot::new(self.inner.with_cables(specs, &borrowed(&parsed)).map_err(to_py)?))
        })
    }

    /// A modified copy, validated again: `changes` maps parameter names (see
    /// `replaceable()`) to a number, a list of numbers, a word or None (the default).
    fn replace(&self, changes: &Bound<'_, PyDict>) -> PyResult<PyRobot> {
        guard(|| {
            let parsed = parameter_changes(changes)?;
            Ok(PyRobot::new(self.inner.replace(&borrowed(&parsed)).map_err(to_py)?))
        })
    }

    /// The rows of the end-effector Jacobian for `outputs` (letters among x, y, g, in the
    /// order given), into `out` when given.
    #[pyo3(signature = (alpha, outputs, *, out = None))]
    fn jacobian<'py>(
        &self,
        py: Python<'py>,
        alpha: &Bound<'py, PyAny>,
        outputs: &str,
        out: Option<&Bound<'py, PyAny>>,
    ) -> PyResult<Bound<'py, PyArray2<f64>>> {
        guard(|| {
            let j = self.inner.jacobian(vector(alpha, "alpha")?.as_slice(), self::outputs(outputs)?).map_err(to_py)?;
            matrix_out(py, out, &j)
        })
    }

    /// J_dot alpha_dot for `outputs`.
    fn jacobian_dot_times<'py>(
        &self,
        py: Python<'py>,
        alpha: &Bound<'py, PyAny>,
        alpha_dot: &Bound<'py, PyAny>,
        outputs: &str,
    ) -> PyResult<Bound<'py, PyArray1<f64>>> {
        guard(|| {
            let (a, v) = (vector(alpha, "alpha")?, vector(alpha_dot, "alpha_dot")?);
            let jd = self.inner.jacobian_dot_times(a.as_slice(), v.as_slice(), self::outputs(outputs)?).map_err(to_py)?;
            Ok(array1(py, jd.as_slice()))
        })
    }

    /// The variable part of every cable length, into `out` when given.
    #[pyo3(signature = (alpha, *, out = None))]
    fn cable_lengths<'py>(
        &self,
        py: Python<'py>,
        alpha: &Bound<'py, PyAny>,
        out: Option<&Bound<'py, PyAny>>,
    ) -> PyResult<Bound<'py, PyArray1<f64>>> {
        guard(|| {
            let lengths = self.inner.cable_lengths(vector(alpha, "alpha")?.as_slice()).map_err(to_py)?;
            vector_out(py, out, &lengths)
        })
    }

    /// Per cable: its pulleys as (level, side), whether a taut cable touches each, and the
    /// wrap angles of the papers' model (every pulley in contact) [rad].
    fn pulley_contact<'py>(&self, py: Python<'py>, alpha: &Bound<'py, PyAny>) -> PyResult<Vec<ContactRow<'py>>> {
        guard(|| {
            let contacts = self.inner.pulley_contact(vector(alpha, "alpha")?.as_slice()).map_err(to_py)?;
            Ok(contacts
                .into_iter()
                .map(|c| {
                    let pulleys =
                        c.pulleys.iter().map(|&(level, side)| (level, if side == xjoint::Side::Left { "left" } else { "right" })).collect();
                    (pulleys, array1(py, &c.touched), array1(py, &c.wrapped_angles))
                })
                .collect())
        })
    }

    /// "wrapped" (the papers' model) or "taut".
    #[getter]
    fn pulley_contact_model(&self) -> PyResult<&'static str> {
        guard(|| Ok(self.inner.pulley_contact_model().word()))
    }

    fn motor_angles<'py>(&self, py: Python<'py>, alpha: &Bound<'py, PyAny>) -> PyResult<Bound<'py, PyArray1<f64>>> {
        guard(|| Ok(array1(py, &self.inner.motor_angles(vector(alpha, "alpha")?.as_slice()).map_err(to_py)?)))
    }

    /// Everything one evaluation gives (an `Evaluation` of NumPy arrays); `alpha_dot` None is
    /// at rest. With `out` (an `Evaluation` of a robot of the same size) its arrays are
    /// written in place and it is returned: a loop allocates nothing.
    #[pyo3(signature = (alpha, alpha_dot = None, *, out = None))]
    fn evaluate<'py>(
        &self,
        py: Python<'py>,
        alpha: &Bound<'py, PyAny>,
        alpha_dot: Option<&Bound<'py, PyAny>>,
        out: Option<&Bound<'py, PyAny>>,
    ) -> PyResult<Bound<'py, PyEvaluation>> {
        guard(|| {
            let a = vector(alpha, "alpha")?;
            let v = optional_vector(alpha_dot, "alpha_dot")?;
            match out {
                None => {
                    let zeros = vec![0.0; if v.is_none() { a.as_slice().len() } else { 0 }];
                    let v = v.as_ref().map_or(zeros.as_slice(), Vector::as_slice);
                    let ev = self.with_data(|data| {
                        self.inner.evaluate(data, a.as_slice(), v)?;
                        Ok(PyEvaluation::new(py, data))
                    })??;
                    Bound::new(py, ev)
                }
                Some(out) => {
                    let ev = out.cast::<PyEvaluation>().map_err(|_| {
                        bad(
                            "out",
                            format!(
                                "expected an Evaluation (of a robot with {} joints and {} cables)",
                                self.inner.n_joints(),
                                self.inner.n_cables()
                            ),
                        )
                    })?;
                    ev.get().evaluate_into(py, &self.inner, a, v)?;
                    Ok(ev.clone())
                }
            }
        })
    }

    /// alpha_ddot = M^-1 (Z f + J^T f_q - d), into `out` when given.
    #[pyo3(signature = (alpha, alpha_dot, tensions, f_ext = None, *, out = None))]
    fn forward_dynamics<'py>(
        &self,
        py: Python<'py>,
        alpha: &Bound<'py, PyAny>,
        alpha_dot: &Bound<'py, PyAny>,
        tensions: &Bound<'py, PyAny>,
        f_ext: Option<&Bound<'py, PyAny>>,
        out: Option<&Bound<'py, PyAny>>,
    ) -> PyResult<Bound<'py, PyArray1<f64>>> {
        guard(|| {
            let (a, v, f) = (vector(alpha, "alpha")?, vector(alpha_dot, "alpha_dot")?, vector(tensions, "tensions")?);
            let fe = optional_vector(f_ext, "f_ext")?;
            let mut acc = vec![0.0; self.inner.n_joints()];
            self.with_data(|data| {
                self.inner.evaluate(data, a.as_slice(), v.as_slice())?;
                self.inner.forward_dynamics_into(data, f.as_slice(), slice(&fe), &mut acc)
            })?;
            drop((a, v, f, fe));
            vector_out(py, out, &acc)
        })
    }

    /// Joint torques M alpha_ddot + d, into `out` when given.
    #[pyo3(signature = (alpha, alpha_dot, alpha_ddot, *, out = None))]
    fn inverse_dynamics<'py>(
        &self,
        py: Python<'py>,
        alpha: &Bound<'py, PyAny>,
        alpha_dot: &Bound<'py, PyAny>,
        alpha_ddot: &Bound<'py, PyAny>,
        out: Option<&Bound<'py, PyAny>>,
    ) -> PyResult<Bound<'py, PyArray1<f64>>> {
        guard(|| {
            let (a, v, acc) = (vector(alpha, "alpha")?, vector(alpha_dot, "alpha_dot")?, vector(alpha_ddot, "alpha_ddot")?);
            let n = self.inner.n_joints();
            let tau = self.with_data(|data| {
                self.inner.evaluate(data, a.as_slice(), v.as_slice())?;
                xjoint::error::check_vector("alpha_ddot", acc.as_slice(), n)?;
                Ok(&data.mass * nalgebra::DVector::from_column_slice(acc.as_slice()) + &data.bias)
            })?;
            drop((a, v, acc));
            vector_out(py, out, tau.as_slice())
        })
    }

    fn kinetic_energy(&self, alpha: &Bound<'_, PyAny>, alpha_dot: &Bound<'_, PyAny>) -> PyResult<f64> {
        guard(|| self.inner.kinetic_energy(vector(alpha, "alpha")?.as_slice(), vector(alpha_dot, "alpha_dot")?.as_slice()).map_err(to_py))
    }

    fn potential_energy(&self, alpha: &Bound<'_, PyAny>) -> PyResult<f64> {
        guard(|| self.inner.potential_energy(vector(alpha, "alpha")?.as_slice()).map_err(to_py))
    }

    /// Per joint: dict of (value, d/dalpha, d2/dalpha2) for h, l_left, l_right, phi, psi.
    fn joint_geometry<'py>(&self, py: Python<'py>, alpha: &Bound<'py, PyAny>) -> PyResult<Vec<Bound<'py, PyDict>>> {
        guard(|| joint_geometry_dicts(py, &self.inner, vector(alpha, "alpha")?.as_slice()))
    }

    /// Per joint, world coordinates of the tips [A, B, C, D] (base left/right, top left/right),
    /// shape (n_joints, 4, 2).
    fn joint_points<'py>(&self, py: Python<'py>, alpha: &Bound<'py, PyAny>) -> PyResult<Bound<'py, PyAny>> {
        guard(|| {
            let pts = self.inner.joint_points(vector(alpha, "alpha")?.as_slice()).map_err(to_py)?;
            let flat: Vec<f64> = pts.iter().flat_map(|p| [p.a, p.b, p.c, p.d]).flatten().collect();
            Ok(PyArray1::from_vec(py, flat).reshape([pts.len(), 4, 2])?.into_any())
        })
    }

    /// Rest pose (no tension): (alpha, residual, iterations, min_stiffness); Ctrl-C stops
    /// it, `progress(done, total)` is called as its iterations go (total: their cap).
    #[pyo3(signature = (start = None, *, progress = None))]
    #[allow(clippy::type_complexity)]
    fn rest_pose<'py>(
        &self,
        py: Python<'py>,
        start: Option<&Bound<'py, PyAny>>,
        progress: Option<Bound<'py, PyAny>>,
    ) -> PyResult<(Bound<'py, PyArray1<f64>>, f64, usize, f64)> {
        guard(|| {
            let start = optional_vector(start, "start")?.map(|s| s.to_vec());
            let r = interruptible_short(py, progress.as_ref(), |i| self.inner.rest_pose_with(start.as_deref(), Some(i)))?;
            Ok((PyArray1::from_vec(py, r.alpha), r.residual, r.iterations, r.min_stiffness))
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
        f_ext: Option<&Bound<'py, PyAny>>,
        start_alpha: Option<&Bound<'py, PyAny>>,
        start_tensions: Option<&Bound<'py, PyAny>>,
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
                f_ext: optional_vector(f_ext, "f_ext")?.map(|v| v.to_vec()),
                start_alpha: optional_vector(start_alpha, "start_alpha")?.map(|v| v.to_vec()),
                start_tensions: optional_vector(start_tensions, "start_tensions")?.map(|v| v.to_vec()),
                start_min_cable,
                max_iterations,
                tolerance,
                interrupt: None,
            };
            let e = interruptible_short(py, progress.as_ref(), |i| {
                self.inner.equilibrium(&parsed, &xjoint::EquilibriumOptions { interrupt: Some(i.clone()), ..options.clone() })
            })?;
            let out = PyDict::new(py);
            out.set_item("alpha", PyArray1::from_vec(py, e.alpha))?;
            out.set_item("tensions", PyArray1::from_vec(py, e.tensions))?;
            out.set_item("min_cable", e.min_cable)?;
            out.set_item("residual", e.residual)?;
            out.set_item("iterations", e.iterations)?;
            out.set_item("over_f_max", e.over_f_max.map(|o| (o.cable, o.tension, o.f_max)))?;
            Ok(out)
        })
    }

    /// P, PZ, n_PZ and the singular values of Z at alpha.
    fn projection<'py>(&self, py: Python<'py>, alpha: &Bound<'py, PyAny>) -> PyResult<Bound<'py, PyDict>> {
        guard(|| {
            let p = self.inner.projection(vector(alpha, "alpha")?.as_slice()).map_err(to_py)?;
            let out = PyDict::new(py);
            out.set_item("p", array2(py, &p.p))?;
            out.set_item("pz", array2(py, &p.pz))?;
            out.set_item("n_pz", array1(py, p.n_pz.as_slice()))?;
            out.set_item("singular_values", array1(py, p.singular_values.as_slice()))?;
            Ok(out)
        })
    }

    /// Exact stiffness K = d(d - Z f - J^T f_q)/d alpha.
    #[pyo3(signature = (alpha, tensions, f_ext = None))]
    fn stiffness<'py>(
        &self,
        py: Python<'py>,
        alpha: &Bound<'py, PyAny>,
        tensions: &Bound<'py, PyAny>,
        f_ext: Option<&Bound<'py, PyAny>>,
    ) -> PyResult<Bound<'py, PyArray2<f64>>> {
        guard(|| {
            let fe = optional_vector(f_ext, "f_ext")?;
            let k = self
                .inner
                .stiffness(vector(alpha, "alpha")?.as_slice(), vector(tensions, "tensions")?.as_slice(), slice(&fe))
                .map_err(to_py)?;
            Ok(array2(py, &k))
        })
    }

    /// d(alpha, 0) - Z f - J^T f_q.
    #[pyo3(signature = (alpha, tensions, f_ext = None))]
    fn static_residual<'py>(
        &self,
        py: Python<'py>,
        alpha: &Bound<'py, PyAny>,
        tensions: &Bound<'py, PyAny>,
        f_ext: Option<&Bound<'py, PyAny>>,
    ) -> PyResult<Bound<'py, PyArray1<f64>>> {
        guard(|| {
            let fe = optional_vector(f_ext, "f_ext")?;
            let r = self
                .inner
                .static_residual(vector(alpha, "alpha")?.as_slice(), vector(tensions, "tensions")?.as_slice(), slice(&fe))
                .map_err(to_py)?;
            Ok(PyArray1::from_vec(py, r))
        })
    }

    /// Z_mu of capstan friction (rows: joints, columns: cables); sliding "velocity", "reeling-in" or "paying-out".
    fn capstan_transmission<'py>(
        &self,
        py: Python<'py>,
        alpha: &Bound<'py, PyAny>,
        alpha_dot: &Bound<'py, PyAny>,
        sliding: &str,
    ) -> PyResult<Bound<'py, PyArray2<f64>>> {
        guard(|| {
            let sliding = xjoint::Sliding::parse(sliding).map_err(to_py)?;
            let z = self
                .inner
                .capstan_transmission(vector(alpha, "alpha")?.as_slice(), vector(alpha_dot, "alpha_dot")?.as_slice(), sliding)
                .map_err(to_py)?;
            Ok(array2(py, &z))
        })
    }

    /// d(alpha, 0) - Z_mu f - J^T f_q with every cable sliding as `sliding` says.
    #[pyo3(signature = (alpha, tensions, sliding, f_ext = None))]
    fn static_residual_with_friction<'py>(
        &self,
        py: Python<'py>,
        alpha: &Bound<'py, PyAny>,
        tensions: &Bound<'py, PyAny>,
        sliding: &str,
        f_ext: Option<&Bound<'py, PyAny>>,
    ) -> PyResult<Bound<'py, PyArray1<f64>>> {
        guard(|| {
            let sliding = xjoint::Sliding::parse(sliding).map_err(to_py)?;
            let fe = optional_vector(f_ext, "f_ext")?;
            let r = self
                .inner
                .static_residual_with_friction(
                    vector(alpha, "alpha")?.as_slice(),
                    vector(tensions, "tensions")?.as_slice(),
                    slice(&fe),
                    sliding,
                )
                .map_err(to_py)?;
            Ok(PyArray1::from_vec(py, r))
        })
    }

    /// (alpha, residual, iterations) of the pose the motor tensions hold, the cables sliding as `sliding` says.
    #[pyo3(signature = (tensions, sliding, f_ext = None, start = None, tolerance = 1e-10, max_iterations = 100))]
    #[allow(clippy::too_many_arguments)]
    fn pose_under_tensions<'py>(
        &self,
        py: Python<'py>,
        tensions: &Bound<'py, PyAny>,
        sliding: &str,
        f_ext: Option<&Bound<'py, PyAny>>,
        start: Option<&Bound<'py, PyAny>>,
        tolerance: f64,
        max_iterations: usize,
    ) -> PyResult<(Bound<'py, PyArray1<f64>>, f64, usize)> {
        guard(|| {
            let sliding = xjoint::Sliding::parse(sliding).map_err(to_py)?;
            let (fe, s) = (optional_vector(f_ext, "f_ext")?, optional_vector(start, "start")?);
            let e = self
                .inner
                .pose_under_tensions(vector(tensions, "tensions")?.as_slice(), slice(&fe), sliding, slice(&s), tolerance, max_iterations)
                .map_err(to_py)?;
            Ok((PyArray1::from_vec(py, e.alpha), e.residual, e.iterations))
        })
    }

    /// The motors' friction force [N] (the robot's law) along a motion sampled at `t` [s] with
    /// motor rates `theta_dot` [rad/s] (rows: samples, columns: cables), the bristles at rest first.
    fn motor_friction_along<'py>(
        &self,
        py: Python<'py>,
        t: &Bound<'py, PyAny>,
        theta_dot: &Bound<'py, PyAny>,
    ) -> PyResult<Bound<'py, PyArray2<f64>>> {
        guard(|| {
            let t = vector(t, "t")?.to_vec();
            let theta_dot = rows(theta_dot, "theta_dot")?;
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
            let mut out = vec![0.0; nc * t.len()];
            let mut column = vec![0.0; t.len()];
            for j in 0..nc {
                let v: Vec<f64> = theta_dot.iter().map(|row| row[j]).collect();
                friction.along(j, self.inner.f_s()[j], self.inner.c_s(), &t, &v, &mut column);
                for (k, f) in column.iter().enumerate() {
                    out[k * nc + j] = *f;
                }
            }
            PyArray1::from_vec(py, out).reshape([t.len(), nc])
        })
    }

    /// Cable-pulley friction coefficient of each cable (capstan).
    #[getter]
    fn capstan_mu<'py>(&self, py: Python<'py>) -> PyResult<Bound<'py, PyArray1<f64>>> {
        guard(|| Ok(array1(py, self.inner.capstan_mu())))
    }

    /// (groups of joint indices, T).
    fn metamodules<'py>(&self, py: Python<'py>) -> PyResult<Metamodules<'py>> {
        guard(|| {
            let m = self.inner.metamodules();
            Ok((m.groups, array2(py, &m.t)))
        })
    }

    fn __repr__(&self) -> PyResult<String> {
        guard(|| Ok(format!("Robot('{}', n_joints={}, n_cables={})", self.inner.name(), self.inner.n_joints(), self.inner.n_cables())))
    }
}

/// A pickle of a robot as (`constructor` of `xjoint._native`, (its validated description as JSON,)).
pub(crate) type Pickled<'py> = (Bound<'py, PyAny>, (Bound<'py, PyBytes>,));

/// [`Pickled`] of a description: no TOML text, the spec's serde form.
pub(crate) fn pickled<'py>(py: Python<'py>, spec: &xjoint::RobotSpec, constructor: &str) -> PyResult<Pickled<'py>> {
    let state = serde_json::to_vec(spec).map_err(|e| {
        to_py(xjoint::Error::Numerical { quantity: "state".into(), reason: format!("the description did not serialise: {e}") })
    })?;
    Ok((py.import("xjoint._native")?.getattr(constructor)?, (PyBytes::new(py, &state),)))
}

/// The description in the state of a pickled robot (`what`: "robot", "spatial robot").
pub(crate) fn spec_of_state(state: &[u8], what: &str) -> PyResult<xjoint::RobotSpec> {
    serde_json::from_slice(state).map_err(|e| bad("state", format!("not the state of a pickled {what}: {e}")))
}

/// Every resolved parameter of `robot` as a dict (`Robot.parameters`; the in-plane part of a `SpatialRobot`).
pub(crate) fn parameters_dict<'py>(py: Python<'py>, robot: &xjoint::Robot) -> PyResult<Bound<'py, PyDict>> {
    let p = robot.parameters();
    let d = PyDict::new(py);
    d.set_item("n_joints", p.n_joints)?;
    d.set_item("n_cables", p.n_cables)?;
    d.set_item("diagonal_length", p.diagonal_length)?;
    d.set_item("short_length", p.short_length)?;
    d.set_item("pulley_radius", p.pulley_radius)?;
    d.set_item("base_angle", p.base_angle)?;
    d.set_item("gravity", array1(py, &p.gravity))?;
    d.set_item("alpha_limit", p.alpha_limit)?;
    d.set_item("left_diagonal_mass", array1(py, &p.left_diagonal_mass))?;
    d.set_item("right_diagonal_mass", array1(py, &p.right_diagonal_mass))?;
    d.set_item("short_bar_mass", p.short_bar_mass)?;
    let inertia = match p.inertia_model {
        xjoint::InertiaModel::Rod => "rod",
        xjoint::InertiaModel::Point => "point",
    };
    d.set_item("inertia_model", inertia)?;
    d.set_item("ee_offset", p.ee_offset)?;
    d.set_item("ee_mass", p.ee_mass)?;
    d.set_item("ee_inertia", p.ee_inertia)?;
    d.set_item("k_left", array1(py, &p.k_left))?;
    d.set_item("k_right", array1(py, &p.k_right))?;
    d.set_item("free_length_left", array1(py, &p.free_length_left))?;
    d.set_item("free_length_right", array1(py, &p.free_length_right))?;
    d.set_item("f_v", p.f_v)?;
    d.set_item("motor_inertia", p.motor_inertia)?;
    d.set_item("gear_ratio", p.gear_ratio)?;
    d.set_item("drum_radius", p.drum_radius)?;
    d.set_item("reflected_inertia", p.reflected_inertia)?;
    d.set_item("f_min", p.f_min)?;
    d.set_item("f_max", p.f_max)?;
    d.set_item("f_s", array1(py, &p.f_s))?;
    d.set_item("c_s", p.c_s)?;
    d.set_item("capstan_mu", array1(py, &p.capstan_mu))?;
    Ok(d)
}

/// The cables of `robot` as rows (`Robot.cables`): a tendon around the axis has the side "around".
pub(crate) fn cable_rows(robot: &xjoint::Robot) -> Vec<CableRow> {
    robot
        .cables()
        .iter()
        .map(|c| {
            let side = match (c.segments[c.attach], c.side) {
                (xjoint::Segment::Around(_), _) => "around",
                (_, xjoint::Side::Left) => "left",
                (_, xjoint::Side::Right) => "right",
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

/// The joint geometry at `alpha` as dicts of (value, d1, d2) (`Robot.joint_geometry`).
pub(crate) fn joint_geometry_dicts<'py>(py: Python<'py>, robot: &xjoint::Robot, alpha: &[f64]) -> PyResult<Vec<Bound<'py, PyDict>>> {
    let geos = robot.joint_geometries(alpha).map_err(to_py)?;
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

/// The plant's robot and the controller's model of a scenario, from its `[robot]` and
/// `[controller]` tables (a dict of the scenario's tables), read by the core's scenario reader
/// (`xjoint::scenario`), the one the C ABI's `xj_controller_from_file` uses. A robot `file` is
/// relative to `base_dir`.
#[pyfunction]
pub(crate) fn scenario_robots(tables: &Bound<'_, PyDict>, base_dir: &str) -> PyResult<(PyRobot, PyRobot)> {
    guard(|| {
        let top = toml_table(tables)?;
        let read = xjoint::scenario::RobotAndController::from_tables(&top, std::path::Path::new(base_dir)).map_err(to_py)?;
        Ok((PyRobot::new(read.robot), PyRobot::new(read.model)))
    })
}

/// Names of the built-in presets.
#[pyfunction]
pub(crate) fn presets() -> PyResult<Vec<&'static str>> {
    guard(|| Ok(xjoint::presets::names()))
}

/// TOML text of a built-in preset.
#[pyfunction]
pub(crate) fn preset_toml(name: &str) -> PyResult<&'static str> {
    guard(|| xjoint::presets::text(name).map_err(to_py))
}

/// Joint angle from an encoder angle on the left (phi) or right (psi) diagonal bar (seed 001 Eq. 38).
#[pyfunction]
#[pyo3(signature = (angle, *, on_left_bar, diagonal_length, short_length))]
pub(crate) fn alpha_from_encoder(angle: f64, on_left_bar: bool, diagonal_length: f64, short_length: f64) -> PyResult<f64> {
    guard(|| Ok(xjoint::alpha_from_encoder(angle, on_left_bar, diagonal_length, short_length)))
}

/// Every split of `n_joints` joints into `groups` metamodules of at least `min_size` joints.
#[pyfunction]
#[pyo3(signature = (n_joints, groups, min_size = 1))]
pub(crate) fn metamodule_splits(n_joints: usize, groups: usize, min_size: usize) -> PyResult<Vec<Vec<usize>>> {
    guard(|| xjoint::metamodule_splits(n_joints, groups, min_size).map_err(to_py))
}

/// The names of the generated routing strategies.
#[pyfunction]
pub(crate) fn routing_strategies() -> PyResult<Vec<&'static str>> {
    guard(|| Ok(xjoint::RoutingStrategy::ALL.iter().map(|s| s.name()).collect()))
}

/// The parameter names `Robot.replace` takes.
#[pyfunction]
pub(crate) fn replaceable() -> PyResult<Vec<&'static str>> {
    guard(|| Ok(xjoint::REPLACEABLE.iter().map(|(name, _)| *name).collect()))
}

/// The robot a pickle holds (`Robot.__reduce__`): its validated description as JSON, rebuilt
/// with the core's constructor and validated again (no TOML is parsed).
#[pyfunction]
pub(crate) fn _robot_from_state(state: &[u8]) -> PyResult<PyRobot> {
    guard(|| xjoint::Robot::from_spec(spec_of_state(state, "robot")?).map(PyRobot::new).map_err(to_py))
}

/// A test hook: how many robot descriptions the core has parsed from TOML text in this
/// process (`xjoint::model::spec::toml_parses`).
#[pyfunction]
pub(crate) fn _toml_parses() -> PyResult<usize> {
    guard(|| Ok(xjoint::model::spec::toml_parses()))
}
