//! The robot (`xjoint::Robot`) and the module functions about robots: presets, routings,
//! replaceable parameters.

use pyo3::prelude::*;
use pyo3::types::PyDict;

use crate::convert::{borrowed, matrix_rows, outputs, parameter_changes, toml_table};
use crate::errors::{guard, input, interruptible_short, to_py};

fn d2(x: xjoint::D2) -> (f64, f64, f64) {
    (x.v, x.d1, x.d2)
}

/// A cable as Python sees it: (name, colour, side, attach (0-based), [segment case per joint], [route word per joint]).
type CableRow = (String, String, String, usize, Vec<String>, Vec<String>);
/// (groups of joint indices, T) of the metamodules.
type Metamodules = (Vec<Vec<usize>>, Vec<Vec<f64>>);

/// A validated X-joint robot (immutable).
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
