//! Bindings of the time-domain simulation (`xjoint::sim`): conversion only. The log comes
//! back as flat NumPy arrays that own the core's buffers (no copy).

use numpy::{PyArray1, PyArray2};
use pyo3::prelude::*;
use pyo3::types::{PyDict, PyList};
use xjoint::model::contact::ContactPoint;
use xjoint::sim::ForceSensor;

use xjoint::sim::plant::{CableModel, ElasticCables, Integrator, JointStop, PlantOptions};
use xjoint::sim::sensors::{JointSource, SensorOptions};
use xjoint::sim::ElongationPredictor;

use crate::control::{PyController, PyTrajectory};
use crate::convert::{array_of_rows, bad, optional_vector, rows, slice, vector};
use crate::errors::{guard, input, interruptible, to_py};
use crate::model::PyRobot;

fn elastic(
    robot: &xjoint::Robot,
    field: &str,
    constant: bool,
    k: &Option<Vec<f64>>,
    lambda: &Option<Vec<f64>>,
    c_a: &Option<Vec<f64>>,
) -> xjoint::Result<ElasticCables> {
    let nc = robot.n_cables();
    let mut e = match robot.elasticity() {
        Some(_) => ElasticCables::from_robot(robot, constant)?,
        None if k.is_some() => ElasticCables { k: vec![0.0; nc], lambda: vec![0.0; nc], c_a: vec![0.0; nc] },
        None => ElasticCables::from_robot(robot, constant)
            .map_err(|_| input(field, format!("robot '{}' has no [elasticity]: give k (and c_a, lambda)", robot.name())))?,
    };
    if let Some(v) = k {
        e.k = v.clone();
    }
    if let Some(v) = lambda {
        e.lambda = v.clone();
    }
    if let Some(v) = c_a {
        e.c_a = v.clone();
    }
    Ok(e)
}

/// A vertical wall x = position at the end effector (seed 000 §V): a spring-damper
/// along its normal, Coulomb friction along it (coefficient `friction`, smoothed
/// over 1 mm/s). `normal_sign` = +1 when the robot is on its + side (the wall on its left).
#[pyclass(frozen, eq, name = "Wall", module = "xjoint._native")]
#[derive(Clone, PartialEq)]
pub(crate) struct PyWall {
    #[pyo3(get)]
    position: f64,
    #[pyo3(get)]
    normal_sign: f64,
    /// [N/m]
    #[pyo3(get)]
    stiffness: f64,
    /// [N s/m]
    #[pyo3(get)]
    damping: f64,
    #[pyo3(get)]
    friction: f64,
}

#[pymethods]
impl PyWall {
    #[new]
    #[pyo3(signature = (position, normal_sign = 1.0, stiffness = 1e5, damping = 100.0, friction = 0.0))]
    fn new(position: f64, normal_sign: f64, stiffness: f64, damping: f64, friction: f64) -> PyResult<Self> {
        guard(|| Ok(PyWall { position, normal_sign, stiffness, damping, friction }))
    }

    fn __repr__(&self) -> PyResult<String> {
        guard(|| {
            Ok(format!(
                "Wall(position={}, normal_sign={}, stiffness={}, damping={}, friction={})",
                self.position, self.normal_sign, self.stiffness, self.damping, self.friction
            ))
        })
    }

    fn __deepcopy__(&self, _memo: &Bound<'_, PyAny>) -> PyResult<Self> {
        guard(|| Ok(self.clone()))
    }
}

/// An obstacle on joint `joint` (0-based, seed 001 §5.3): a one-sided spring-damper
/// outside [lower, upper] (radians; either may be infinite).
#[pyclass(frozen, eq, name = "JointStop", module = "xjoint._native")]
#[derive(Clone, PartialEq)]
pub(crate) struct PyJointStop {
    #[pyo3(get)]
    joint: usize,
    #[pyo3(get)]
    lower: f64,
    #[pyo3(get)]
    upper: f64,
    /// [N m/rad]
    #[pyo3(get)]
    stiffness: f64,
    /// [N m s/rad]
    #[pyo3(get)]
    damping: f64,
}

#[pymethods]
impl PyJointStop {
    #[new]
    #[pyo3(signature = (joint, lower = f64::NEG_INFINITY, upper = f64::INFINITY, stiffness = 100.0, damping = 1.0))]
    fn new(joint: usize, lower: f64, upper: f64, stiffness: f64, damping: f64) -> PyResult<Self> {
        guard(|| Ok(PyJointStop { joint, lower, upper, stiffness, damping }))
    }

    fn __repr__(&self) -> PyResult<String> {
        guard(|| {
            Ok(format!(
                "JointStop(joint={}, lower={}, upper={}, stiffness={}, damping={})",
                self.joint, self.lower, self.upper, self.stiffness, self.damping
            ))
        })
    }

    fn __deepcopy__(&self, _memo: &Bound<'_, PyAny>) -> PyResult<Self> {
        guard(|| Ok(self.clone()))
    }
}

/// The simulated robot. `cables`: "rigid" (default), "elastic" (seed 003 Eq. 54 with the
/// robot's [elasticity]) or "elastic-constant" (Eq. 39, lambda = 0); `k`, `lambda_`, `c_a`
/// override the robot's values. `motor_friction`: dry friction of seed 003 Eq. 37.
/// `f_max`: actuator limit (default the robot's). `joint_stops`: obstacles on joints.
#[pyclass(frozen, eq, name = "PlantOptions", module = "xjoint._native")]
#[derive(Clone, PartialEq)]
pub(crate) struct PyPlantOptions {
    #[pyo3(get)]
    cables: String,
    #[pyo3(get)]
    k: Option<Vec<f64>>,
    #[pyo3(get)]
    lambda_: Option<Vec<f64>>,
    #[pyo3(get)]
    c_a: Option<Vec<f64>>,
    #[pyo3(get)]
    motor_friction: bool,
    #[pyo3(get)]
    f_max: Option<f64>,
    #[pyo3(get)]
    joint_stops: Vec<PyJointStop>,
}

impl Default for PyPlantOptions {
    fn default() -> Self {
        PyPlantOptions {
            cables: "rigid".into(),
            k: None,
            lambda_: None,
            c_a: None,
            motor_friction: false,
            f_max: None,
            joint_stops: Vec::new(),
        }
    }
}

#[pymethods]
impl PyPlantOptions {
    #[new]
    #[pyo3(signature = (cables = "rigid", k = None, lambda_ = None, c_a = None, motor_friction = false, f_max = None,
                        joint_stops = Vec::new()))]
    fn new(
        cables: &str,
        k: Option<Vec<f64>>,
        lambda_: Option<Vec<f64>>,
        c_a: Option<Vec<f64>>,
        motor_friction: bool,
        f_max: Option<f64>,
        joint_stops: Vec<PyRef<'_, PyJointStop>>,
    ) -> PyResult<Self> {
        guard(|| {
            if !["rigid", "elastic", "elastic-constant"].contains(&cables) {
                return Err(to_py(input("plant.cables", format!("expected 'rigid', 'elastic' or 'elastic-constant', got '{cables}'"))));
            }
            let joint_stops = joint_stops.iter().map(|js| (**js).clone()).collect();
            Ok(PyPlantOptions { cables: cables.to_string(), k, lambda_, c_a, motor_friction, f_max, joint_stops })
        })
    }

    fn __repr__(&self) -> PyResult<String> {
        guard(|| {
            Ok(format!(
                "PlantOptions(cables={:?}, k={:?}, lambda_={:?}, c_a={:?}, motor_friction={}, f_max={:?}, joint_stops=[{} stops])",
                self.cables,
                self.k,
                self.lambda_,
                self.c_a,
                self.motor_friction,
                self.f_max,
                self.joint_stops.len()
            ))
        })
    }

    fn __deepcopy__(&self, _memo: &Bound<'_, PyAny>) -> PyResult<Self> {
        guard(|| Ok(self.clone()))
    }
}

/// Sensors. `joints`: "exact", "encoders" (diagonal-bar encoders, seed 001 Eq. 38, of
/// `joint_resolution` rad) or "motor-encoders" (seed 003 Eq. 35, motor encoders of
/// `motor_resolution` rad; `estimator_elastic` predicts the elongation with Eq. 58,
/// `estimator_stiffness_at_tension` with its stiffness at the cable tension instead of the
/// motor force, not in the paper). Velocities: backward difference then a third-order
/// Butterworth at `velocity_filter_hz` (seed 000 §V-A: 30 Hz). Force: Gaussian noise of
/// `force_noise` N then the filter at `force_filter_hz`. `seed` makes the noise repeat.
#[pyclass(frozen, eq, name = "SensorOptions", module = "xjoint._native")]
#[derive(Clone, PartialEq)]
pub(crate) struct PySensorOptions {
    #[pyo3(get)]
    joints: String,
    #[pyo3(get)]
    joint_resolution: f64,
    #[pyo3(get)]
    motor_resolution: f64,
    #[pyo3(get)]
    velocity_filter_hz: Option<f64>,
    #[pyo3(get)]
    force_noise: f64,
    #[pyo3(get)]
    force_filter_hz: Option<f64>,
    #[pyo3(get)]
    estimator_elastic: bool,
    #[pyo3(get)]
    estimator_stiffness_at_tension: bool,
    #[pyo3(get)]
    seed: u64,
}

impl Default for PySensorOptions {
    fn default() -> Self {
        PySensorOptions {
            joints: "exact".into(),
            joint_resolution: 0.0,
            motor_resolution: 0.0,
            velocity_filter_hz: None,
            force_noise: 0.0,
            force_filter_hz: None,
            estimator_elastic: false,
            estimator_stiffness_at_tension: false,
            seed: 0,
        }
    }
}

#[pymethods]
impl PySensorOptions {
    #[new]
    #[pyo3(signature = (joints = "exact", joint_resolution = 0.0, motor_resolution = 0.0, velocity_filter_hz = None,
                        force_noise = 0.0, force_filter_hz = None, estimator_elastic = false,
                        estimator_stiffness_at_tension = false, seed = 0))]
    #[allow(clippy::too_many_arguments)]
    fn new(
        joints: &str,
        joint_resolution: f64,
        motor_resolution: f64,
        velocity_filter_hz: Option<f64>,
        force_noise: f64,
        force_filter_hz: Option<f64>,
        estimator_elastic: bool,
        estimator_stiffness_at_tension: bool,
        seed: u64,
    ) -> PyResult<Self> {
        guard(|| {
            if !["exact", "encoders", "motor-encoders"].contains(&joints) {
                return Err(to_py(input("sensors.joints", format!("expected 'exact', 'encoders' or 'motor-encoders', got '{joints}'"))));
            }
            Ok(PySensorOptions {
                joints: joints.to_string(),
                joint_resolution,
                motor_resolution,
                velocity_filter_hz,
                force_noise,
                force_filter_hz,
                estimator_elastic,
                estimator_stiffness_at_tension,
                seed,
            })
        })
    }

    fn __repr__(&self) -> PyResult<String> {
        guard(|| {
            Ok(format!(
                "SensorOptions(joints={:?}, joint_resolution={}, motor_resolution={}, velocity_filter_hz={:?}, force_noise={}, \
                 force_filter_hz={:?}, estimator_elastic={}, estimator_stiffness_at_tension={}, seed={})",
                self.joints,
                self.joint_resolution,
                self.motor_resolution,
                self.velocity_filter_hz,
                self.force_noise,
                self.force_filter_hz,
                self.estimator_elastic,
                self.estimator_stiffness_at_tension,
                self.seed
            ))
        })
    }

    fn __deepcopy__(&self, _memo: &Bound<'_, PyAny>) -> PyResult<Self> {
        guard(|| Ok(self.clone()))
    }
}

/// The core's plant options from the Python `PlantOptions` for `robot` (the elastic cables'
/// parameters from its `[elasticity]` unless given); the planar and the spatial runs take them.
pub(crate) fn plant_options(robot: &xjoint::Robot, p: &PyPlantOptions, integrator: &str) -> PyResult<PlantOptions> {
    let cables = match p.cables.as_str() {
        "elastic" => CableModel::Elastic(elastic(robot, "plant.cables", false, &p.k, &p.lambda_, &p.c_a).map_err(to_py)?),
        "elastic-constant" => CableModel::Elastic(elastic(robot, "plant.cables", true, &p.k, &p.lambda_, &p.c_a).map_err(to_py)?),
        _ => CableModel::Rigid, // the constructor admits only these three words
    };
    Ok(PlantOptions {
        integrator: Integrator::parse(integrator).map_err(to_py)?,
        cables,
        motor_friction: p.motor_friction,
        f_max: p.f_max,
        joint_stops: p
            .joint_stops
            .iter()
            .map(|js| JointStop { joint: js.joint, lower: js.lower, upper: js.upper, stiffness: js.stiffness, damping: js.damping })
            .collect(),
    })
}

/// The core's sensor options from the Python `SensorOptions`; the motor-encoder estimator's
/// Eq. 58 takes the elastic parameters of `estimator_robot`.
pub(crate) fn sensor_options(estimator_robot: &xjoint::Robot, s: &PySensorOptions) -> PyResult<SensorOptions> {
    let joints = match s.joints.as_str() {
        "encoders" => JointSource::JointEncoders,
        "motor-encoders" => JointSource::MotorEncoders {
            elastic: if s.estimator_elastic {
                Some(elastic(estimator_robot, "sensors.estimator_elastic", false, &None, &None, &None).map_err(to_py)?)
            } else {
                None
            },
            stiffness_at_tension: s.estimator_stiffness_at_tension,
        },
        _ => JointSource::Exact, // the constructor admits only these three words
    };
    Ok(SensorOptions {
        joints,
        joint_resolution: s.joint_resolution,
        motor_resolution: s.motor_resolution,
        velocity_filter_hz: s.velocity_filter_hz,
        force_noise: s.force_noise,
        force_filter_hz: s.force_filter_hz,
        seed: s.seed,
    })
}

/// Closed-loop simulation; returns the log as a dict (flat NumPy arrays, row after row). Ctrl-C
/// stops it; `progress(done, total)` counts the control periods.
#[pyfunction]
#[pyo3(signature = (robot, controller, trajectory, alpha0, *, duration, control_period = 1e-3, substeps = 10,
                    integrator = "rk4", force_reference = None, wall = None, user_force = None, hand_path = None, hand_stiffness = 0.0,
                    hand_damping = 0.0, plant = None, sensors = None, max_saturated_time = None, sensor_model = None, progress = None,
                    obstacles = None, contact = None, force_sensor = None, obstacle_sensor = None))]
#[allow(clippy::too_many_arguments)]
pub(crate) fn simulate<'py>(
    py: Python<'py>,
    robot: &PyRobot,
    controller: &PyController,
    trajectory: &PyTrajectory,
    alpha0: &Bound<'py, PyAny>,
    duration: f64,
    control_period: f64,
    substeps: usize,
    integrator: &str,
    force_reference: Option<&Bound<'py, PyAny>>,
    wall: Option<PyRef<'py, PyWall>>,
    user_force: Option<(f64, f64)>,
    hand_path: Option<PyRef<'py, PyTrajectory>>,
    hand_stiffness: f64,
    hand_damping: f64,
    plant: Option<PyRef<'py, PyPlantOptions>>,
    sensors: Option<PyRef<'py, PySensorOptions>>,
    max_saturated_time: Option<f64>,
    sensor_model: Option<PyRef<'py, PyRobot>>,
    progress: Option<Bound<'py, PyAny>>,
    obstacles: Option<&Bound<'py, PyList>>,
    contact: Option<&Bound<'py, PyDict>>,
    force_sensor: Option<Vec<usize>>,
    obstacle_sensor: Option<usize>,
) -> PyResult<Bound<'py, PyDict>> {
    guard(|| {
        let alpha0 = vector(alpha0, "alpha0")?;
        let force_reference = optional_vector(force_reference, "force_reference")?;
        let (alpha0, force_reference) = (alpha0.as_slice(), slice(&force_reference));
        let r = &robot.inner;
        let p = plant.as_deref().cloned().unwrap_or_default();
        let s = sensors.as_deref().cloned().unwrap_or_default();
        // the sensors' estimator (Eq. 58 with its elastic parameters) works with the sensor model
        let estimator_robot = sensor_model.as_ref().map(|m| &m.inner).unwrap_or(r);
        let interrupt = xjoint::Interrupt::new();
        let options = xjoint::sim::SimOptions {
            control_period,
            substeps,
            duration,
            wall: wall.map(|w| xjoint::sim::Wall {
                position: w.position,
                normal_sign: w.normal_sign,
                stiffness: w.stiffness,
                damping: w.damping,
                friction: w.friction,
            }),
            user_force: user_force.map(|(a, b)| [a, b]),
            hand: hand_path.map(|path| xjoint::sim::Hand { path: path.inner.clone(), stiffness: hand_stiffness, damping: hand_damping }),
            plant: plant_options(r, &p, integrator)?,
            sensors: sensor_options(estimator_robot, &s)?,
            sensor_model: sensor_model.map(|m| m.inner.clone()),
            max_saturated_time,
            interrupt: Some(interrupt.clone()),
            // body contacts when obstacles or the contact law are given (the robot's own
            // [[obstacles]] when only the law is)
            contacts: if obstacles.is_some() || contact.is_some() {
                Some(crate::contact::contact_model(r, obstacles, contact)?)
            } else {
                None
            },
            force_sensor: match (force_sensor, obstacle_sensor) {
                (Some(_), Some(_)) => {
                    return Err(bad("force_sensor", "give either force_sensor (bodies) or obstacle_sensor (an obstacle), not both".into()))
                }
                (Some(bodies), None) => ForceSensor::Bodies(bodies),
                (None, Some(k)) => ForceSensor::Obstacle(k),
                (None, None) => ForceSensor::EndEffector,
            },
        };
        let mut inner = controller.write()?;
        let ctrl = inner.as_mut();
        let traj = &trajectory.inner;
        let log =
            interruptible(py, &interrupt, progress.as_ref(), || xjoint::sim::simulate(r, ctrl, traj, force_reference, alpha0, &options))?;
        log_dict(py, log)
    })
}

/// The log of a run as a dict of flat arrays (`xjoint.sim.SimResult` shapes them).
fn log_dict(py: Python<'_>, log: xjoint::sim::SimLog) -> PyResult<Bound<'_, PyDict>> {
    let out = PyDict::new(py);
    out.set_item("rows", log.rows())?;
    out.set_item("n_obstacles", log.n_obstacles)?;
    out.set_item("obstacle_forces", PyArray1::from_vec(py, log.obstacle_forces))?;
    out.set_item("contact_power", PyArray1::from_vec(py, log.contact_power))?;
    let c = &log.contacts;
    out.set_item("contact_row", PyArray1::from_vec(py, log.contact_rows.iter().map(|r| *r as i64).collect()))?;
    out.set_item("contact_body", PyArray1::from_vec(py, c.iter().map(|c| c.body as i64).collect()))?;
    out.set_item("contact_obstacle", PyArray1::from_vec(py, c.iter().map(|c| c.obstacle as i64).collect()))?;
    out.set_item("contact_feature", PyArray1::from_vec(py, c.iter().map(|c| c.feature as i64).collect()))?;
    out.set_item("contact_point", PyArray1::from_vec(py, c.iter().flat_map(|c| c.point).collect()))?;
    out.set_item("contact_normal", PyArray1::from_vec(py, c.iter().flat_map(|c| c.normal).collect()))?;
    for (name, f) in [
        ("contact_gap", (|c: &ContactPoint| c.gap) as fn(&ContactPoint) -> f64),
        ("contact_normal_velocity", |c| c.normal_velocity),
        ("contact_tangential_velocity", |c| c.tangential_velocity),
        ("contact_normal_force", |c| c.normal_force),
        ("contact_tangential_force", |c| c.tangential_force),
    ] {
        out.set_item(name, PyArray1::from_vec(py, c.iter().map(f).collect()))?;
    }
    out.set_item("t", PyArray1::from_vec(py, log.t))?;
    for (name, v) in [
        ("alpha", log.alpha),
        ("alpha_dot", log.alpha_dot),
        ("alpha_measured", log.alpha_measured),
        ("alpha_dot_measured", log.alpha_dot_measured),
        ("ee", log.ee),
        ("q_d", log.q_d),
        ("tensions", log.tensions),
        ("cable_tensions", log.cable_tensions),
        ("theta", log.theta),
        ("elongation", log.elongation),
        ("f_ext", log.f_ext),
        ("f_measured", log.f_measured),
        ("lambda", log.lambda),
        ("w", log.w),
        ("gamma", log.gamma),
    ] {
        out.set_item(name, PyArray1::from_vec(py, v))?;
    }
    out.set_item("w_dim", log.w_dim)?;
    out.set_item("gamma_dim", log.gamma_dim)?;
    out.set_item("min_cable", PyArray1::from_vec(py, log.min_cable))?;
    out.set_item("saturated", PyArray1::from_vec(py, log.saturated))?;
    out.set_item("clamped", PyArray1::from_vec(py, log.clamped))?;
    out.set_item("in_contact", PyArray1::from_vec(py, log.in_contact))?;
    out.set_item("stopped", log.stopped)?;
    Ok(out)
}

/// The second-order sections of a filter (one per row) and the signal it filtered.
type Filtered<'py> = (Bound<'py, PyArray2<f64>>, Bound<'py, PyArray1<f64>>);

/// The third-order Butterworth low-pass of the sensors: its second-order
/// sections [[b0, b1, b2, 1, a1, a2], ...] and `signal` filtered from rest.
#[pyfunction]
pub(crate) fn butterworth3<'py>(
    py: Python<'py>,
    cutoff_hz: f64,
    sample_rate_hz: f64,
    signal: &Bound<'py, PyAny>,
) -> PyResult<Filtered<'py>> {
    guard(|| {
        let signal = vector(signal, "signal")?;
        let mut f = xjoint::sim::sensors::Butterworth3::new(cutoff_hz, sample_rate_hz, 1).map_err(to_py)?;
        let sos: Vec<Vec<f64>> = f.sections.iter().map(|s| vec![s.b[0], s.b[1], s.b[2], s.a[0], s.a[1], s.a[2]]).collect();
        let out: Vec<f64> = signal.as_slice().iter().map(|u| f.filter(0, *u)).collect();
        Ok((array_of_rows(py, &sos, 6)?, PyArray1::from_vec(py, out)))
    })
}

/// Seed 003 Eq. 58 offline: the cable elongations at each sample (zero at the
/// first) from the sample times, motor angles and motor forces (rows per sample).
#[pyfunction]
#[pyo3(signature = (robot, t, theta, forces, *, k, lambda_, c_a, f_s, stiffness_at_tension = false))]
#[allow(clippy::too_many_arguments)]
pub(crate) fn predict_elongations<'py>(
    py: Python<'py>,
    robot: &PyRobot,
    t: &Bound<'py, PyAny>,
    theta: &Bound<'py, PyAny>,
    forces: &Bound<'py, PyAny>,
    k: &Bound<'py, PyAny>,
    lambda_: &Bound<'py, PyAny>,
    c_a: &Bound<'py, PyAny>,
    f_s: &Bound<'py, PyAny>,
    stiffness_at_tension: bool,
) -> PyResult<Bound<'py, PyArray2<f64>>> {
    guard(|| {
        let r = &robot.inner;
        let (t, theta, forces) = (vector(t, "t")?, rows(theta, "theta")?, rows(forces, "forces")?);
        let cables =
            ElasticCables { k: vector(k, "k")?.to_vec(), lambda: vector(lambda_, "lambda_")?.to_vec(), c_a: vector(c_a, "c_a")?.to_vec() };
        let mut predictor = ElongationPredictor::new(cables, vector(f_s, "f_s")?.to_vec(), r.c_s(), stiffness_at_tension).map_err(to_py)?;
        let x = xjoint::sim::predict_elongations(t.as_slice(), &theta, &forces, &mut predictor).map_err(to_py)?;
        array_of_rows(py, &x, x.first().map_or(r.n_cables(), Vec::len))
    })
}

/// Seed 003 Eq. 35 offline: the joint angles at each sample from `alpha0` at
/// the first, the motor angles and the elongations (None: inelastic cables).
#[pyfunction]
#[pyo3(signature = (robot, alpha0, theta, x_c = None))]
pub(crate) fn estimate_joint_angles<'py>(
    py: Python<'py>,
    robot: &PyRobot,
    alpha0: &Bound<'py, PyAny>,
    theta: &Bound<'py, PyAny>,
    x_c: Option<&Bound<'py, PyAny>>,
) -> PyResult<Bound<'py, PyArray2<f64>>> {
    guard(|| {
        let (alpha0, theta) = (vector(alpha0, "alpha0")?, rows(theta, "theta")?);
        let x_c = match x_c {
            Some(x) if !x.is_none() => Some(rows(x, "x_c")?),
            _ => None,
        };
        let alpha = xjoint::sim::estimate_joint_angles(&robot.inner, alpha0.as_slice(), &theta, x_c.as_deref()).map_err(to_py)?;
        array_of_rows(py, &alpha, alpha.first().map_or(robot.inner.n_joints(), Vec::len))
    })
}

/// Seed 003 Eq. 37 per unit static friction, (2 / pi) atan(c_s theta_dot), at every motor
/// rate given (the regressor of the friction identification): `model::friction::dry_friction`.
#[pyfunction]
pub(crate) fn dry_friction_sign<'py>(py: Python<'py>, c_s: f64, theta_dot: &Bound<'py, PyAny>) -> PyResult<Bound<'py, PyArray1<f64>>> {
    guard(|| {
        let v = vector(theta_dot, "theta_dot")?;
        Ok(PyArray1::from_vec(py, v.as_slice().iter().map(|&v| xjoint::model::friction::dry_friction(1.0, c_s, v)).collect()))
    })
}
