//! Bindings of the time-domain simulation (`xjoint::sim`): conversion only.

use pyo3::prelude::*;
use pyo3::types::{PyBytes, PyDict};

use xjoint::sim::plant::{CableModel, ElasticCables, Integrator, JointStop, PlantOptions};
use xjoint::sim::sensors::{JointSource, SensorOptions};

use crate::{input, to_py, PyController, PyRobot, PyTrajectory};

fn bytes<'py>(py: Python<'py>, v: &[f64]) -> Bound<'py, PyBytes> {
    let mut out = Vec::with_capacity(8 * v.len());
    for x in v {
        out.extend_from_slice(&x.to_le_bytes());
    }
    PyBytes::new(py, &out)
}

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

/// Closed-loop simulation; returns the log as a dict (flat float64 arrays as bytes).
#[pyfunction]
#[pyo3(signature = (robot, controller, trajectory, alpha0, *, duration, control_period = 1e-3, substeps = 10,
                    integrator = "rk4", force_reference = None, wall = None, user_force = None, hand_path = None, hand_stiffness = 0.0,
                    hand_damping = 0.0, cables = "rigid", k = None, lambda_ = None, c_a = None, motor_friction = false,
                    f_max = None, joint_stops = Vec::new(), joints = "exact", joint_resolution = 0.0,
                    motor_resolution = 0.0, velocity_filter_hz = None, force_noise = 0.0, force_filter_hz = None,
                    estimator_elastic = false, estimator_stiffness_at_tension = false, seed = 0,
                    max_saturated_time = None, sensor_model = None))]
#[allow(clippy::too_many_arguments)]
pub(crate) fn simulate<'py>(
    py: Python<'py>,
    robot: &PyRobot,
    controller: &mut PyController,
    trajectory: &PyTrajectory,
    alpha0: Vec<f64>,
    duration: f64,
    control_period: f64,
    substeps: usize,
    integrator: &str,
    force_reference: Option<Vec<f64>>,
    wall: Option<(f64, f64, f64, f64, f64)>,
    user_force: Option<(f64, f64)>,
    hand_path: Option<PyRef<'py, PyTrajectory>>,
    hand_stiffness: f64,
    hand_damping: f64,
    cables: &str,
    k: Option<Vec<f64>>,
    lambda_: Option<Vec<f64>>,
    c_a: Option<Vec<f64>>,
    motor_friction: bool,
    f_max: Option<f64>,
    joint_stops: Vec<(usize, f64, f64, f64, f64)>,
    joints: &str,
    joint_resolution: f64,
    motor_resolution: f64,
    velocity_filter_hz: Option<f64>,
    force_noise: f64,
    force_filter_hz: Option<f64>,
    estimator_elastic: bool,
    estimator_stiffness_at_tension: bool,
    seed: u64,
    max_saturated_time: Option<f64>,
    sensor_model: Option<PyRef<'py, PyRobot>>,
) -> PyResult<Bound<'py, PyDict>> {
    let r = &robot.inner;
    // the sensors' estimator (Eq. 58 with its elastic parameters) works with the sensor model
    let estimator_robot = sensor_model.as_ref().map(|m| &m.inner).unwrap_or(r);
    let cable_model = match cables {
        "rigid" => CableModel::Rigid,
        "elastic" => CableModel::Elastic(elastic(r, "cables", false, &k, &lambda_, &c_a).map_err(to_py)?),
        "elastic-constant" => CableModel::Elastic(elastic(r, "cables", true, &k, &lambda_, &c_a).map_err(to_py)?),
        other => return Err(to_py(input("cables", format!("expected 'rigid', 'elastic' or 'elastic-constant', got '{other}'")))),
    };
    let source = match joints {
        "exact" => JointSource::Exact,
        "encoders" => JointSource::JointEncoders,
        "motor-encoders" => JointSource::MotorEncoders {
            elastic: if estimator_elastic {
                Some(elastic(estimator_robot, "estimator_elastic", false, &None, &None, &None).map_err(to_py)?)
            } else {
                None
            },
            stiffness_at_tension: estimator_stiffness_at_tension,
        },
        other => return Err(to_py(input("joints", format!("expected 'exact', 'encoders' or 'motor-encoders', got '{other}'")))),
    };
    let options = xjoint::sim::SimOptions {
        control_period,
        substeps,
        duration,
        wall: wall.map(|(position, normal_sign, stiffness, damping, friction)| xjoint::sim::Wall {
            position,
            normal_sign,
            stiffness,
            damping,
            friction,
        }),
        user_force: user_force.map(|(a, b)| [a, b]),
        hand: hand_path.map(|p| xjoint::sim::Hand { path: p.inner.clone(), stiffness: hand_stiffness, damping: hand_damping }),
        plant: PlantOptions {
            integrator: Integrator::parse(integrator).map_err(to_py)?,
            cables: cable_model,
            motor_friction,
            f_max,
            joint_stops: joint_stops
                .into_iter()
                .map(|(joint, lower, upper, stiffness, damping)| JointStop { joint, lower, upper, stiffness, damping })
                .collect(),
        },
        sensors: SensorOptions {
            joints: source,
            joint_resolution,
            motor_resolution,
            velocity_filter_hz,
            force_noise,
            force_filter_hz,
            seed,
        },
        sensor_model: sensor_model.map(|m| m.inner.clone()),
        max_saturated_time,
    };
    let (inner, traj) = (&mut controller.inner, &trajectory.inner);
    let log = py.detach(|| xjoint::sim::simulate(r, inner.as_mut(), traj, force_reference.as_deref(), &alpha0, &options)).map_err(to_py)?;
    let out = PyDict::new(py);
    out.set_item("rows", log.rows())?;
    out.set_item("t", bytes(py, &log.t))?;
    for (name, v) in [
        ("alpha", &log.alpha),
        ("alpha_dot", &log.alpha_dot),
        ("alpha_measured", &log.alpha_measured),
        ("alpha_dot_measured", &log.alpha_dot_measured),
        ("ee", &log.ee),
        ("q_d", &log.q_d),
        ("tensions", &log.tensions),
        ("cable_tensions", &log.cable_tensions),
        ("theta", &log.theta),
        ("elongation", &log.elongation),
        ("f_ext", &log.f_ext),
        ("f_measured", &log.f_measured),
        ("lambda", &log.lambda),
        ("w", &log.w),
        ("gamma", &log.gamma),
    ] {
        out.set_item(name, bytes(py, v))?;
    }
    out.set_item("w_dim", log.w_dim)?;
    out.set_item("gamma_dim", log.gamma_dim)?;
    out.set_item("min_cable", log.min_cable)?;
    out.set_item("saturated", log.saturated)?;
    out.set_item("clamped", log.clamped)?;
    out.set_item("in_contact", log.in_contact)?;
    out.set_item("stopped", log.stopped)?;
    Ok(out)
}

/// The third-order Butterworth low-pass of the sensors: its second-order
/// sections [[b0, b1, b2, 1, a1, a2], ...] and `signal` filtered from rest.
#[pyfunction]
pub(crate) fn butterworth3(cutoff_hz: f64, sample_rate_hz: f64, signal: Vec<f64>) -> PyResult<(Vec<Vec<f64>>, Vec<f64>)> {
    let mut f = xjoint::sim::sensors::Butterworth3::new(cutoff_hz, sample_rate_hz, 1).map_err(to_py)?;
    let sos = f.sections.iter().map(|s| vec![s.b[0], s.b[1], s.b[2], s.a[0], s.a[1], s.a[2]]).collect();
    let out = signal.iter().map(|u| f.filter(0, *u)).collect();
    Ok((sos, out))
}
