//! Contact along the body (`xjoint::model::contact`): the contacts of a pose, the
//! supported rest pose, the minimum tensions with supports, and a passive plant run
//! with the contact forces logged. Conversion only; the Python API is `xjoint.contact`.

use numpy::{PyArray2, PyArrayMethods};
use pyo3::prelude::*;
use pyo3::types::{PyDict, PyList};

use xjoint::model::contact::statics::{supported_pose as core_supported_pose, supported_tensions as core_supported_tensions, Push};
use xjoint::model::contact::{compile_obstacles, ContactModel, ContactParams, ContactSet, ObstacleSpec, SupportForce, SupportOptions};

use crate::convert::{array1, bad, optional_vector, slice, toml_table, vector};
use crate::errors::{guard, to_py};
use crate::model::PyRobot;

/// Registers the module's functions.
pub(crate) fn register(m: &Bound<'_, PyModule>) -> PyResult<()> {
    m.add_function(wrap_pyfunction!(contact_bodies, m)?)?;
    m.add_function(wrap_pyfunction!(contact_points, m)?)?;
    m.add_function(wrap_pyfunction!(supported_pose, m)?)?;
    m.add_function(wrap_pyfunction!(supported_tensions, m)?)?;
    m.add_function(wrap_pyfunction!(simulate_contact, m)?)?;
    m.add_function(wrap_pyfunction!(link_admittance, m)?)?;
    m.add_function(wrap_pyfunction!(linearize_supported, m)?)?;
    Ok(())
}

/// The contact model: the robot's `[[obstacles]]` or the given list of tables, and the law's parameters.
pub(crate) fn contact_model(
    robot: &xjoint::Robot,
    obstacles: Option<&Bound<'_, PyList>>,
    params: Option<&Bound<'_, PyDict>>,
) -> PyResult<ContactModel> {
    let mut p = ContactParams::default();
    if let Some(d) = params {
        for (key, value) in d.iter() {
            let key: String = key.extract()?;
            let field = format!("contact.{key}");
            match key.as_str() {
                "pulleys" => p.pulleys = value.extract().map_err(|_| bad(&field, "must be a bool".into()))?,
                _ => {
                    let v: f64 = value.extract().map_err(|_| bad(&field, "must be a number".into()))?;
                    match key.as_str() {
                        "stiffness" => p.stiffness = v,
                        "damping" => p.damping = v,
                        "friction" => p.friction = v,
                        "slip_velocity" => p.slip_velocity = v,
                        "bar_radius" => p.bar_radius = v,
                        "ee_radius" => p.ee_radius = v,
                        other => {
                            return Err(bad(
                                &format!("contact.{other}"),
                                "unknown parameter; use stiffness, damping, friction, slip_velocity, bar_radius, ee_radius, pulleys".into(),
                            ))
                        }
                    }
                }
            }
        }
    }
    match obstacles {
        None => ContactModel::from_robot(robot, p).map_err(to_py),
        Some(list) => {
            let mut specs = Vec::with_capacity(list.len());
            for (i, item) in list.iter().enumerate() {
                let field = format!("obstacles[{i}]");
                let table = item.cast::<PyDict>().map_err(|_| bad(&field, "must be a dict (a [[obstacles]] table)".into()))?;
                let value = toml::Value::Table(toml_table(table)?);
                specs.push(value.try_into::<ObstacleSpec>().map_err(|e| bad(&field, e.to_string()))?);
            }
            ContactModel::new(robot, compile_obstacles(&specs).map_err(to_py)?, p).map_err(to_py)
        }
    }
}

/// The contacts of a set as a list of dicts.
fn contacts_list<'py>(py: Python<'py>, model: &ContactModel, set: &ContactSet) -> PyResult<Bound<'py, PyList>> {
    let out = PyList::empty(py);
    let n = model.n_joints();
    for (i, c) in set.points.iter().enumerate() {
        let d = PyDict::new(py);
        d.set_item("body", c.body)?;
        d.set_item("label", model.bodies()[c.body].kind.label())?;
        d.set_item("obstacle", c.obstacle)?;
        d.set_item("feature", c.feature)?;
        d.set_item("gap", c.gap)?;
        d.set_item("normal", array1(py, &c.normal))?;
        d.set_item("point", array1(py, &c.point))?;
        d.set_item("normal_velocity", c.normal_velocity)?;
        d.set_item("tangential_velocity", c.tangential_velocity)?;
        d.set_item("normal_force", c.normal_force)?;
        d.set_item("tangential_force", c.tangential_force)?;
        d.set_item("force", array1(py, &c.force()))?;
        let (jx, jy) = set.jacobian(i);
        let rows = vec![jx.to_vec(), jy.to_vec()];
        d.set_item("jacobian", PyArray2::from_vec2(py, &rows).map_err(|e| bad("jacobian", e.to_string()))?)?;
        d.set_item("normal_jacobian", array1(py, set.normal_jacobian(i)))?;
        debug_assert_eq!(jx.len(), n);
        out.append(d)?;
    }
    Ok(out)
}

fn supports_list<'py>(py: Python<'py>, supports: &[SupportForce]) -> PyResult<Bound<'py, PyList>> {
    let out = PyList::empty(py);
    for s in supports {
        let d = PyDict::new(py);
        d.set_item("body", s.body)?;
        d.set_item("label", &s.label)?;
        d.set_item("obstacle", s.obstacle)?;
        d.set_item("feature", s.feature)?;
        d.set_item("gap", s.gap)?;
        d.set_item("point", array1(py, &s.point))?;
        d.set_item("normal", array1(py, &s.normal))?;
        d.set_item("force", s.force)?;
        out.append(d)?;
    }
    Ok(out)
}

/// The robot's bodies for contact: label, radius, and whether it is a circle.
#[pyfunction]
#[pyo3(signature = (robot, *, contact = None))]
pub(crate) fn contact_bodies<'py>(py: Python<'py>, robot: &PyRobot, contact: Option<&Bound<'py, PyDict>>) -> PyResult<Bound<'py, PyList>> {
    guard(|| {
        let model = contact_model(&robot.inner, Some(&PyList::empty(py)), contact)?;
        let out = PyList::empty(py);
        for b in model.bodies() {
            let d = PyDict::new(py);
            d.set_item("label", b.kind.label())?;
            d.set_item("radius", b.radius)?;
            d.set_item("circle", b.is_circle())?;
            out.append(d)?;
        }
        Ok(out)
    })
}

/// The contacts (gap below `margin`) at (alpha, alpha_dot) with their Jacobians and forces.
#[pyfunction]
#[pyo3(signature = (robot, alpha, alpha_dot = None, *, obstacles = None, contact = None, margin = 0.0))]
pub(crate) fn contact_points<'py>(
    py: Python<'py>,
    robot: &PyRobot,
    alpha: &Bound<'py, PyAny>,
    alpha_dot: Option<&Bound<'py, PyAny>>,
    obstacles: Option<&Bound<'py, PyList>>,
    contact: Option<&Bound<'py, PyDict>>,
    margin: f64,
) -> PyResult<Bound<'py, PyList>> {
    guard(|| {
        let r = &robot.inner;
        let model = contact_model(r, obstacles, contact)?;
        let alpha = vector(alpha, "alpha")?.to_vec();
        let rates = optional_vector(alpha_dot, "alpha_dot")?;
        let rates = slice(&rates).map(|s| s.to_vec()).unwrap_or_else(|| vec![0.0; r.n_joints()]);
        if margin.is_nan() {
            return Err(bad("margin", "must be a number, got NaN".into()));
        }
        let mut data = r.create_data();
        r.evaluate(&mut data, &alpha, &rates).map_err(to_py)?;
        let mut set = model.create_set();
        model.contacts_into(&data, &rates, margin, &mut set).map_err(to_py)?;
        contacts_list(py, &model, &set)
    })
}

fn options(margin: Option<f64>, touch_tolerance: Option<f64>, bounds: Option<(f64, Option<f64>)>) -> SupportOptions {
    let mut o = SupportOptions::default();
    if let Some(m) = margin {
        o.margin = m;
    }
    if let Some(t) = touch_tolerance {
        o.touch_tolerance = t;
    }
    o.tension_bounds = bounds;
    o
}

/// The rest pose under constant tensions with the bodies resting on obstacles.
#[pyfunction]
#[pyo3(signature = (robot, tensions = None, start = None, *, obstacles = None, contact = None, margin = None))]
pub(crate) fn supported_pose<'py>(
    py: Python<'py>,
    robot: &PyRobot,
    tensions: Option<&Bound<'py, PyAny>>,
    start: Option<&Bound<'py, PyAny>>,
    obstacles: Option<&Bound<'py, PyList>>,
    contact: Option<&Bound<'py, PyDict>>,
    margin: Option<f64>,
) -> PyResult<Bound<'py, PyDict>> {
    guard(|| {
        let r = &robot.inner;
        let model = contact_model(r, obstacles, contact)?;
        let t = optional_vector(tensions, "tensions")?;
        let t = slice(&t).map(|s| s.to_vec()).unwrap_or_else(|| vec![0.0; r.n_cables()]);
        let s = optional_vector(start, "start")?;
        let pose = core_supported_pose(r, &model, &t, slice(&s), &options(margin, None, None)).map_err(to_py)?;
        let d = PyDict::new(py);
        d.set_item("alpha", array1(py, &pose.alpha))?;
        d.set_item("supports", supports_list(py, &pose.supports)?)?;
        d.set_item("residual", pose.residual)?;
        d.set_item("complementarity", pose.complementarity)?;
        d.set_item("min_gap", pose.min_gap)?;
        d.set_item("iterations", pose.iterations)?;
        Ok(d)
    })
}

/// The minimum tensions holding `alpha` with the touching contacts as supports; `pushes`
/// are (body, obstacle, force) triples setting some normal forces.
#[pyfunction]
#[pyo3(signature = (robot, alpha, pushes = Vec::new(), *, obstacles = None, contact = None, f_min = None, f_max = None, touch_tolerance = None))]
#[allow(clippy::too_many_arguments)]
pub(crate) fn supported_tensions<'py>(
    py: Python<'py>,
    robot: &PyRobot,
    alpha: &Bound<'py, PyAny>,
    pushes: Vec<(usize, usize, f64)>,
    obstacles: Option<&Bound<'py, PyList>>,
    contact: Option<&Bound<'py, PyDict>>,
    f_min: Option<f64>,
    f_max: Option<f64>,
    touch_tolerance: Option<f64>,
) -> PyResult<Bound<'py, PyDict>> {
    guard(|| {
        let r = &robot.inner;
        let model = contact_model(r, obstacles, contact)?;
        let alpha = vector(alpha, "alpha")?.to_vec();
        let pushes: Vec<Push> = pushes.into_iter().map(|(body, obstacle, force)| Push { body, obstacle, force }).collect();
        let bounds = if f_min.is_some() || f_max.is_some() { Some((f_min.unwrap_or(r.f_min()), f_max.or(r.f_max()))) } else { None };
        let held = core_supported_tensions(r, &model, &alpha, &pushes, &options(None, touch_tolerance, bounds)).map_err(to_py)?;
        let d = PyDict::new(py);
        d.set_item("tensions", array1(py, &held.tensions))?;
        d.set_item("supports", supports_list(py, &held.supports)?)?;
        d.set_item("residual", held.residual)?;
        Ok(d)
    })
}

/// A passive run of the rigid-cable plant with constant tensions and body contacts (RK4,
/// the contact step control), logging every `step`: t, alpha, alpha_dot, the force of each
/// obstacle on the robot [f_x, f_y], the number of penetrating contacts and the substeps taken.
#[pyfunction]
#[pyo3(signature = (robot, alpha0, alpha_dot0 = None, tensions = None, *, duration, step = 1e-3, obstacles = None, contact = None))]
#[allow(clippy::too_many_arguments)]
pub(crate) fn simulate_contact<'py>(
    py: Python<'py>,
    robot: &PyRobot,
    alpha0: &Bound<'py, PyAny>,
    alpha_dot0: Option<&Bound<'py, PyAny>>,
    tensions: Option<&Bound<'py, PyAny>>,
    duration: f64,
    step: f64,
    obstacles: Option<&Bound<'py, PyList>>,
    contact: Option<&Bound<'py, PyDict>>,
) -> PyResult<Bound<'py, PyDict>> {
    guard(|| {
        let r = &robot.inner;
        let n = r.n_joints();
        let model = contact_model(r, obstacles, contact)?;
        let no = model.obstacles().len();
        if !(step > 0.0 && step.is_finite() && duration > 0.0 && duration.is_finite()) {
            return Err(bad("step", format!("step and duration must be finite and > 0, got {step} and {duration}")));
        }
        let rows = (duration / step).round() as usize;
        if rows > xjoint::sim::MAX_LOG_ROWS {
            return Err(bad("duration / step", format!("{rows} rows, more than {}", xjoint::sim::MAX_LOG_ROWS)));
        }
        let alpha0 = vector(alpha0, "alpha0")?.to_vec();
        let v0 = optional_vector(alpha_dot0, "alpha_dot0")?;
        let v0 = slice(&v0).map(|s| s.to_vec()).unwrap_or_else(|| vec![0.0; n]);
        let t = optional_vector(tensions, "tensions")?;
        let t = slice(&t).map(|s| s.to_vec()).unwrap_or_else(|| vec![0.0; r.n_cables()]);
        let mut plant = xjoint::sim::plant::Plant::new(r, Default::default()).map_err(to_py)?;
        plant.set_contacts(Some(model)).map_err(to_py)?;
        plant.set_joint_state(&alpha0, &v0).map_err(to_py)?;
        plant.set_commands(&t).map_err(to_py)?;
        let (mut ts, mut alpha, mut rates, mut forces, mut count, mut substeps) =
            (Vec::new(), Vec::new(), Vec::new(), Vec::new(), Vec::new(), Vec::new());
        let mut per = vec![0.0; 2 * no];
        let mut stopped: Option<String> = None;
        for k in 0..rows {
            ts.push(k as f64 * step);
            alpha.extend_from_slice(plant.alpha());
            rates.extend_from_slice(plant.alpha_dot());
            if let Err(e) = plant.step(step, &mut |_: &xjoint::Data, _: &[f64]| [0.0; 3]) {
                per.fill(f64::NAN);
                forces.extend_from_slice(&per);
                count.push(0usize);
                substeps.push(0usize);
                stopped = Some(format!("{:.6} s: {e}", k as f64 * step));
                break;
            }
            plant.contacts().forces_per_obstacle(&mut per);
            forces.extend_from_slice(&per);
            count.push(plant.contacts().len());
            substeps.push(plant.last_substeps());
        }
        let m = ts.len();
        let d = PyDict::new(py);
        let reshape = |v: Vec<f64>, w: usize| numpy::PyArray1::from_vec(py, v).reshape([m, w]);
        d.set_item("t", array1(py, &ts))?;
        d.set_item("alpha", reshape(alpha, n)?)?;
        d.set_item("alpha_dot", reshape(rates, n)?)?;
        d.set_item("obstacle_forces", reshape(forces, 2 * no)?)?;
        d.set_item("contacts", array1(py, &count.iter().map(|c| *c as i64).collect::<Vec<i64>>()))?;
        d.set_item("substeps", array1(py, &substeps.iter().map(|c| *c as i64).collect::<Vec<i64>>()))?;
        d.set_item("stopped", stopped)?;
        Ok(d)
    })
}

/// The link admittance (`xjoint::control::LinkAdmittance`) on the point at `s` of body `body`
/// along `normal`, over the joint CTC with a triple pole at -omega.
#[pyfunction]
#[pyo3(signature = (robot, body, normal, *, s = 1.0, m_d = 5.0, d_d = 400.0, k_d = 0.0, omega = 30.0, f_min = 2.0,
                    f_max = None, t_min = 0.0, friction_compensation = false, coriolis = true, contact = None))]
#[allow(clippy::too_many_arguments)]
pub(crate) fn link_admittance<'py>(
    py: Python<'py>,
    robot: &PyRobot,
    body: usize,
    normal: (f64, f64),
    s: f64,
    m_d: f64,
    d_d: f64,
    k_d: f64,
    omega: f64,
    f_min: f64,
    f_max: Option<f64>,
    t_min: f64,
    friction_compensation: bool,
    coriolis: bool,
    contact: Option<&Bound<'py, PyDict>>,
) -> PyResult<crate::control::PyController> {
    guard(|| {
        let r = &robot.inner;
        let model = contact_model(r, Some(&PyList::empty(py)), contact)?;
        let Some(b) = model.bodies().get(body) else {
            return Err(bad(
                "body",
                format!("{body} does not exist: the robot has {} bodies (xjoint.contact.bodies)", model.bodies().len()),
            ));
        };
        if !(omega > 0.0 && omega.is_finite()) {
            return Err(bad("omega", format!("must be finite and > 0, got {omega}")));
        }
        let law = xjoint::control::LinkAdmittance::new(
            r,
            xjoint::control::LinkPoint { body: *b, s },
            [normal.0, normal.1],
            m_d,
            d_d,
            k_d,
            xjoint::Gains::from_omega(omega, r.n_joints()),
            xjoint::TensionLimits { f_min, f_max },
            xjoint::JointCtcOptions { friction_compensation, coriolis, t_min },
        )
        .map_err(to_py)?;
        Ok(crate::control::PyController::from_core(Box::new(law), r.n_joints()))
    })
}

/// The closed loop of `controller` at a supported equilibrium (`xjoint::analysis::supported`):
/// the equilibrium from (alpha0, state0) under the reference, then A there.
#[pyfunction]
#[pyo3(signature = (robot, controller, alpha0, state0, q, q_dot, q_ddot, *, force = None, model = "compliant", obstacles = None,
                    contact = None, force_sensor = None, obstacle_sensor = None, touch = 1e-4, eps = 1e-6))]
#[allow(clippy::too_many_arguments)]
pub(crate) fn linearize_supported<'py>(
    py: Python<'py>,
    robot: &PyRobot,
    controller: &crate::control::PyController,
    alpha0: &Bound<'py, PyAny>,
    state0: &Bound<'py, PyAny>,
    q: &Bound<'py, PyAny>,
    q_dot: &Bound<'py, PyAny>,
    q_ddot: &Bound<'py, PyAny>,
    force: Option<&Bound<'py, PyAny>>,
    model: &str,
    obstacles: Option<&Bound<'py, PyList>>,
    contact: Option<&Bound<'py, PyDict>>,
    force_sensor: Option<Vec<usize>>,
    obstacle_sensor: Option<usize>,
    touch: f64,
    eps: f64,
) -> PyResult<Bound<'py, PyDict>> {
    guard(|| {
        use xjoint::analysis::{linearize_supported as core_linearize_supported, SupportModel, SupportedOptions};
        use xjoint::sim::ForceSensor;
        let r = &robot.inner;
        let contacts = contact_model(r, obstacles, contact)?;
        let (a, s) = (vector(alpha0, "alpha0")?, vector(state0, "state0")?);
        let reference = crate::control::ReferenceInputs::new(q, q_dot, q_ddot, force)?;
        let model = match model {
            "compliant" => SupportModel::Compliant,
            "constrained" => SupportModel::Constrained,
            other => return Err(bad("model", format!("unknown contact model '{other}'; use 'compliant' or 'constrained'"))),
        };
        let force_sensor = match (force_sensor, obstacle_sensor) {
            (None, None) => ForceSensor::EndEffector,
            (Some(bodies), None) => ForceSensor::Bodies(bodies),
            (None, Some(k)) => ForceSensor::Obstacle(k),
            (Some(_), Some(_)) => return Err(bad("force_sensor", "give force_sensor (bodies) or obstacle_sensor, not both".into())),
        };
        let options = SupportedOptions { model, force_sensor, touch, eps, ..Default::default() };
        let lin = core_linearize_supported(
            r,
            controller.write()?.as_mut(),
            &contacts,
            a.as_slice(),
            s.as_slice(),
            &reference.reference(),
            &options,
        )
        .map_err(to_py)?;
        let out = PyDict::new(py);
        out.set_item("a", crate::convert::array2(py, &lin.a))?;
        out.set_item("states", lin.states.clone())?;
        out.set_item("alpha", array1(py, &lin.alpha))?;
        out.set_item("state", array1(py, &lin.state))?;
        out.set_item("tangent", crate::convert::array2(py, &lin.tangent))?;
        out.set_item("residual", lin.residual)?;
        out.set_item("iterations", lin.iterations)?;
        let supports: Vec<SupportForce> = lin
            .contacts
            .iter()
            .map(|c| SupportForce {
                body: c.body,
                label: contacts.bodies()[c.body].kind.label(),
                obstacle: c.obstacle,
                feature: c.feature,
                gap: c.gap,
                point: c.point,
                normal: c.normal,
                force: c.normal_force,
            })
            .collect();
        out.set_item("supports", supports_list(py, &supports)?)?;
        Ok(out)
    })
}
