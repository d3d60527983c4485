//! The closed loop of a spatial robot (`xjoint::sim::simulate_spatial_on`, what
//! `xjoint.simulate_spatial` and a spatial scenario run): any spatial controller from a TOML
//! table (PCTC, task CTC, joint CTC with the base motor, PHFMC, admittance against a plane of
//! any orientation), the plant's and sensors' options of the planar run, a compliant plane wall,
//! and the log as a handle whose series are read by name. State lengths come from the robot
//! (n_dof = n_joints + 1 with a base).

use std::ffi::{c_char, c_int};

use xjoint::control::{SpatialAdmittance, SpatialJointCtc, SpatialLaw, SpatialOutput, SpatialPhfmc, SpatialTaskController, WallFrame};
use xjoint::sim::{SpatialLog, SpatialPlantOptions, SpatialSimOptions, SpatialWall};
use xjoint::{Error, Gains, JointCtcOptions, SpatialRobot, TaskLaw, TensionLimits};

use crate::plant::{plant_options, XjPlantOptions};
use crate::sensors::{sensor_options, XjSensorOptions};
use crate::spatial::XjSpatialRobot;
use crate::trajectory::XjTrajectory;
use crate::{
    check_live, check_output, copy_last_error, finite, free_handle, input, make_handle, optional_input, text, with_handle, write_output,
    write_scalar, ErrorSlot, Fault, Handle, Res,
};

/// A spatial controller of any law (opaque), for `xj_simulate_spatial`.
pub struct XjSpatialLaw {
    law: Box<dyn SpatialLaw>,
    slot: ErrorSlot,
}

impl Handle for XjSpatialLaw {
    fn slot(&mut self) -> &mut ErrorSlot {
        &mut self.slot
    }
}

/// The core's error for a bad `quantity` of the table.
fn bad(quantity: &str, reason: impl Into<String>) -> Error {
    Error::Input { quantity: quantity.to_string(), reason: reason.into() }
}

const LAW_KEYS: &[&str] = &[
    "kind",
    "outputs",
    "extra",
    "omega",
    "f_min",
    "f_max",
    "wall",
    "kp_force",
    "ki_force",
    "tangential_force",
    "m_d",
    "d_d",
    "k_d",
    "friction_compensation",
    "coriolis",
    "t_min",
];

fn number(t: &toml::Table, key: &str, default: Option<f64>) -> xjoint::Result<f64> {
    match t.get(key) {
        None => default.ok_or_else(|| bad(key, "is required")),
        Some(v) => v
            .as_float()
            .or_else(|| v.as_integer().map(|i| i as f64))
            .filter(|x| x.is_finite())
            .ok_or_else(|| bad(key, format!("must be a finite number, got {v}"))),
    }
}

fn flag(t: &toml::Table, key: &str) -> xjoint::Result<bool> {
    match t.get(key) {
        None => Ok(false),
        Some(v) => v.as_bool().ok_or_else(|| bad(key, format!("must be true or false, got {v}"))),
    }
}

fn numbers(t: &toml::Table, key: &str) -> xjoint::Result<Option<Vec<f64>>> {
    let Some(v) = t.get(key) else { return Ok(None) };
    let bad = || bad(key, format!("must be an array of finite numbers, got {v}"));
    let items = v.as_array().ok_or_else(bad)?;
    items
        .iter()
        .map(|x| x.as_float().or_else(|| x.as_integer().map(|i| i as f64)).filter(|x| x.is_finite()).ok_or_else(bad))
        .collect::<xjoint::Result<Vec<_>>>()
        .map(Some)
}

fn outputs(t: &toml::Table, key: &str) -> xjoint::Result<Vec<SpatialOutput>> {
    let Some(v) = t.get(key) else { return Ok(Vec::new()) };
    let items = v.as_array().ok_or_else(|| bad(key, format!("must be an array of output names, got {v}")))?;
    items
        .iter()
        .map(|x| x.as_str().ok_or_else(|| bad(key, format!("must hold names (strings), got {x}"))).and_then(SpatialOutput::parse))
        .collect()
}

fn vector3(t: &toml::Table, key: &str, field: &str) -> xjoint::Result<[f64; 3]> {
    let v = numbers(t, key).map_err(|_| bad(field, "must be 3 finite numbers"))?.ok_or_else(|| bad(field, "is required"))?;
    v.try_into().map_err(|v: Vec<f64>| bad(field, format!("must be 3 numbers, got {}", v.len())))
}

/// The law a TOML table describes on `robot` (see `xj_spatial_law_from_toml`).
fn law_from_table(robot: &SpatialRobot, text: &str) -> xjoint::Result<Box<dyn SpatialLaw>> {
    let t: toml::Table = text.parse().map_err(|e: toml::de::Error| bad("table", e.message().to_string()))?;
    if let Some(k) = t.keys().find(|k| !LAW_KEYS.contains(&k.as_str())) {
        return Err(bad(k, format!("not a setting of the spatial controllers ({})", LAW_KEYS.join(", "))));
    }
    let kind = t.get("kind").and_then(|v| v.as_str()).ok_or_else(|| bad("kind", "is required: a string"))?;
    let omega = number(&t, "omega", Some(10.0))?;
    let f_min = number(&t, "f_min", None)?;
    let f_max = if t.contains_key("f_max") { Some(number(&t, "f_max", None)?) } else { None };
    let limits = TensionLimits { f_min, f_max };
    let frame = || -> xjoint::Result<WallFrame> {
        let w =
            t.get("wall").and_then(|v| v.as_table()).ok_or_else(|| bad("wall", "a force law needs wall = { point, normal, tangent }"))?;
        if let Some(k) = w.keys().find(|k| !["point", "normal", "tangent"].contains(&k.as_str())) {
            return Err(bad(&format!("wall.{k}"), "not a key of the wall's frame (point, normal, tangent)"));
        }
        WallFrame::new(vector3(w, "point", "wall.point")?, vector3(w, "normal", "wall.normal")?, vector3(w, "tangent", "wall.tangent")?)
    };
    let extra = outputs(&t, "extra")?;
    Ok(match kind {
        "pctc" | "task-ctc" => {
            let outs = outputs(&t, "outputs")?;
            let law = if kind == "pctc" { TaskLaw::Pctc } else { TaskLaw::Ctc };
            Box::new(SpatialTaskController::new(robot, law, &outs, Gains::from_omega(omega, outs.len()), limits)?)
        }
        "joint-ctc" => {
            let options = JointCtcOptions {
                friction_compensation: flag(&t, "friction_compensation")?,
                coriolis: flag(&t, "coriolis")?,
                t_min: number(&t, "t_min", Some(0.0))?,
            };
            Box::new(SpatialJointCtc::new(robot, Gains::from_omega(omega, robot.n_dof()), limits, options)?)
        }
        "phfmc" => Box::new(SpatialPhfmc::new(
            robot,
            frame()?,
            &extra,
            Gains::from_omega(omega, 2 + extra.len()),
            number(&t, "kp_force", Some(0.0))?,
            number(&t, "ki_force", Some(0.0))?,
            flag(&t, "tangential_force")?,
            limits,
        )?),
        "admittance" => {
            let m = 3 + extra.len();
            let need = |key: &str| -> xjoint::Result<Vec<f64>> {
                numbers(&t, key)?.ok_or_else(|| bad(key, format!("the admittance needs {m} values (s_1, s_2, s_3, extras)")))
            };
            Box::new(SpatialAdmittance::new(
                robot,
                frame()?,
                &extra,
                Gains::from_omega(omega, m),
                need("m_d")?,
                need("d_d")?,
                need("k_d")?,
                limits,
            )?)
        }
        other => return Err(bad("kind", format!("'{other}': use pctc, task-ctc, joint-ctc, phfmc or admittance"))),
    })
}

/// A spatial controller of `robot` from a TOML table into `*out`: `kind` ("pctc", "task-ctc":
/// `outputs` among x, y, z, psi, xl, yl, zl; "joint-ctc": joint CTC on q = (psi, alpha) with
/// the base motor, `friction_compensation`, `coriolis`, `t_min`; "phfmc", "admittance": against
/// the plane `wall = { point, normal, tangent }`, `extra` outputs, PHFMC's `kp_force`,
/// `ki_force`, `tangential_force`, the admittance's `m_d`, `d_d`, `k_d`); PID gains from
/// `omega` (default 10 rad/s: K_p = 3 omega^2, K_d = 3 omega, K_i = omega^3, the Python
/// classes' default); tensions in [`f_min`, `f_max`] (no `f_max`: no upper limit). Errors name
/// the key.
/// Allocates: yes. Real-time: no.
#[no_mangle]
pub unsafe extern "C" fn xj_spatial_law_from_toml(
    robot: *const XjSpatialRobot,
    toml_text: *const c_char,
    out: *mut *mut XjSpatialLaw,
) -> c_int {
    unsafe {
        make_handle(out, || {
            if robot.is_null() {
                return Err(Fault::Null("robot"));
            }
            check_live(robot, "robot")?;
            // SAFETY: a live spatial robot handle made by this library
            let robot = (*robot).robot();
            let law = law_from_table(robot, text(toml_text, "toml_text")?)?;
            Ok(XjSpatialLaw { law, slot: ErrorSlot::new() })
        })
    }
}

/// Frees a spatial controller made by `xj_spatial_law_from_toml` (NULL: nothing to do).
/// Allocates: no (frees). Real-time: no.
#[no_mangle]
pub unsafe extern "C" fn xj_spatial_law_free(law: *mut XjSpatialLaw) -> c_int {
    unsafe { free_handle(law) }
}

/// The last error message of this handle (NUL-terminated, truncated to `cap` bytes).
/// Allocates: no. Real-time: yes.
#[no_mangle]
pub unsafe extern "C" fn xj_spatial_law_last_error(law: *mut XjSpatialLaw, buf: *mut c_char, cap: usize) -> c_int {
    unsafe { copy_last_error(law, buf, cap) }
}

/// The number of coordinates the law's trajectory gives (its outputs; q for joint-ctc; the
/// wall's frame then the extras for the force laws) into `*m`, and the desired forces it takes
/// (1 for PHFMC: the normal force; 0 otherwise) into `*n_force` (may be NULL).
/// Allocates: no. Real-time: yes.
#[no_mangle]
pub unsafe extern "C" fn xj_spatial_law_sizes(law: *mut XjSpatialLaw, m: *mut usize, n_force: *mut usize) -> c_int {
    with_handle(law, "law", |c| {
        let l = &c.law;
        unsafe {
            write_scalar(m, l.reference_dim(), "m")?;
            if !n_force.is_null() {
                n_force.write(l.force_dim());
            }
        }
        Ok(())
    })
}

/// A compliant plane wall at the end effector: through `point` with the normal `normal` (out of
/// the wall, towards the robot; its length does not matter) and the tangent `tangent` (made
/// normal to it), a spring-damper of `stiffness` [N/m] and `damping` [N s/m] along the normal
/// that only pushes (frictionless).
#[repr(C)]
#[derive(Clone, Copy, Debug)]
pub struct XjSpatialWall {
    pub point: [f64; 3],
    pub normal: [f64; 3],
    pub tangent: [f64; 3],
    pub stiffness: f64,
    pub damping: f64,
}

/// Settings of a spatial run (`xj_spatial_sim_options_default`: those of
/// `xjoint.simulate_spatial`: 1 ms control period, 0.2 ms plant step, no spin, rigid cables,
/// ideal sensors, no wall).
#[repr(C)]
#[derive(Clone, Copy, Debug)]
pub struct XjSpatialSimOptions {
    /// Simulated time [s].
    pub duration: f64,
    /// Controller period [s].
    pub control_period: f64,
    /// The plant's RK4 step [s] (the control period is a whole number of them).
    pub plant_step: f64,
    /// A steady base rotation added to the reference of a `psi` output [rad/s].
    pub spin: f64,
    /// The plant (cables, motor friction, actuator limit, joint stops; the integrator must be RK4).
    pub plant: XjPlantOptions,
    /// The sensors.
    pub sensors: XjSensorOptions,
    /// A wall at the end effector, or NULL.
    pub wall: *const XjSpatialWall,
}

/// The defaults of `xjoint.simulate_spatial` (duration 1 s).
/// Allocates: no. Real-time: yes.
#[no_mangle]
pub unsafe extern "C" fn xj_spatial_sim_options_default(options: *mut XjSpatialSimOptions) -> c_int {
    crate::guard(|| {
        let mut sensors = std::mem::MaybeUninit::<XjSensorOptions>::uninit();
        let s = unsafe { crate::sensors::xj_sensor_options_default(sensors.as_mut_ptr()) };
        if s != crate::OK {
            return Err(Fault::State("the default sensor options"));
        }
        let o = XjSpatialSimOptions {
            duration: 1.0,
            control_period: 1e-3,
            plant_step: 2e-4,
            spin: 0.0,
            plant: XjPlantOptions::DEFAULT,
            // SAFETY: written by xj_sensor_options_default
            sensors: unsafe { sensors.assume_init() },
            wall: std::ptr::null(),
        };
        unsafe { write_scalar(options, o, "options") }
    })
}

/// A finished spatial run (opaque): its log, read by series name.
pub struct XjSpatialRun {
    log: SpatialLog,
    n_dof: usize,
    n_cables: usize,
    slot: ErrorSlot,
}

impl Handle for XjSpatialRun {
    fn slot(&mut self) -> &mut ErrorSlot {
        &mut self.slot
    }
}

/// Runs `law` on the plant of `robot` following `trajectory` (`xj_spatial_law_sizes`'
/// coordinates; held at its end) from (q0, q_dot0) (n_dof each: psi first with a base) with
/// the desired forces `desired_force` ((NULL, 0) for the laws without), as
/// `xjoint.simulate_spatial` does, bit for bit. The log into `*out` (free it with
/// `xj_spatial_run_free`). The law's state is advanced by the run.
/// Allocates: yes. Real-time: no.
#[no_mangle]
pub unsafe extern "C" fn xj_simulate_spatial(
    robot: *const XjSpatialRobot,
    law: *mut XjSpatialLaw,
    trajectory: *const XjTrajectory,
    q0: *const f64,
    n_q0: usize,
    q_dot0: *const f64,
    n_q_dot0: usize,
    desired_force: *const f64,
    n_desired_force: usize,
    options: *const XjSpatialSimOptions,
    out: *mut *mut XjSpatialRun,
) -> c_int {
    if out.is_null() {
        return crate::guard(|| Err(Fault::Null("out")));
    }
    // SAFETY: non-NULL, the caller's contract
    unsafe { out.write(std::ptr::null_mut()) };
    let mut done = None;
    let status = with_handle(law, "law", |c| {
        if robot.is_null() {
            return Err(Fault::Null("robot"));
        }
        check_live(robot, "robot")?;
        // SAFETY: a live spatial robot handle made by this library
        let robot = unsafe { (*robot).robot() };
        if trajectory.is_null() {
            return Err(Fault::Null("trajectory"));
        }
        check_live(trajectory, "trajectory")?;
        // SAFETY: a live trajectory handle
        let traj = unsafe { &(*trajectory).trajectory };
        if options.is_null() {
            return Err(Fault::Null("options"));
        }
        // SAFETY: non-NULL, the caller's contract
        let o = unsafe { &*options };
        let nd = robot.n_dof();
        let (q0, v0) = unsafe { (input(q0, n_q0, nd, "q0")?, input(q_dot0, n_q_dot0, nd, "q_dot0")?) };
        let force = unsafe { optional_input(desired_force, n_desired_force, &[n_desired_force], "desired_force")? }.unwrap_or(&[]);
        finite(&[o.duration, o.control_period, o.plant_step, o.spin], "options")?;
        let wall = if o.wall.is_null() {
            None
        } else {
            // SAFETY: non-NULL, the caller's contract
            let w = unsafe { &*o.wall };
            Some(SpatialWall::new(WallFrame::new(w.point, w.normal, w.tangent)?, w.stiffness, w.damping)?)
        };
        let in_plane = robot.planar();
        let setup = SpatialPlantOptions { plant: plant_options(in_plane, &o.plant)?, sensors: sensor_options(in_plane, &o.sensors)? };
        let timing = SpatialSimOptions { duration: o.duration, control_period: o.control_period, plant_step: o.plant_step, spin: o.spin };
        let log = xjoint::sim::simulate_spatial_on(robot, c.law.as_mut(), traj, q0, v0, &timing, &setup, wall.as_ref(), force)?;
        done = Some(XjSpatialRun { log, n_dof: nd, n_cables: robot.n_cables(), slot: ErrorSlot::new() });
        Ok(())
    });
    if let Some(run) = done {
        // SAFETY: as above
        unsafe { out.write(crate::new_handle(run)) };
    }
    status
}

/// Frees a spatial run (NULL: nothing to do).
/// Allocates: no (frees). Real-time: no.
#[no_mangle]
pub unsafe extern "C" fn xj_spatial_run_free(run: *mut XjSpatialRun) -> c_int {
    unsafe { free_handle(run) }
}

/// The last error message of this run (NUL-terminated, truncated to `cap` bytes).
/// Allocates: no. Real-time: yes.
#[no_mangle]
pub unsafe extern "C" fn xj_spatial_run_last_error(run: *mut XjSpatialRun, buf: *mut c_char, cap: usize) -> c_int {
    unsafe { copy_last_error(run, buf, cap) }
}

/// The number of control periods logged into `*rows`.
/// Allocates: no. Real-time: yes.
#[no_mangle]
pub unsafe extern "C" fn xj_spatial_run_rows(run: *mut XjSpatialRun, rows: *mut usize) -> c_int {
    with_handle(run, "run", |r| unsafe { write_scalar(rows, r.log.t.len(), "rows") })
}

const SPATIAL_SERIES: &str = "not a series: t, q, q_dot, q_measured, q_dot_measured, outputs, reference, tensions, \
                              cable_tensions, elongation, base_torque, ee, ee_velocity, force, force_measured, saturated, clamped";

/// Series `name`'s values of row k, appended to `out`.
fn row_values(run: &XjSpatialRun, name: &str, k: usize, out: &mut Vec<f64>) -> Res<()> {
    let l = &run.log;
    match name {
        "t" => out.push(l.t[k]),
        "q" => out.extend(&l.q[k]),
        "q_dot" => out.extend(&l.q_dot[k]),
        "q_measured" => out.extend(&l.q_measured[k]),
        "q_dot_measured" => out.extend(&l.q_dot_measured[k]),
        "outputs" => out.extend(&l.outputs[k]),
        "reference" => out.extend(&l.reference[k]),
        "tensions" => out.extend(&l.tensions[k]),
        "cable_tensions" => out.extend(&l.cable_tensions[k]),
        "elongation" => out.extend(&l.elongation[k]),
        "base_torque" => out.push(l.base_torque[k]),
        "ee" => out.extend(&l.ee[k]),
        "ee_velocity" => out.extend(&l.ee_velocity[k]),
        "force" => out.extend(&l.force[k]),
        "force_measured" => out.extend(&l.force_measured[k]),
        "saturated" => out.push(f64::from(u8::from(l.saturated[k]))),
        "clamped" => out.push(f64::from(u8::from(l.clamped[k]))),
        _ => return Err(Fault::Invalid("name", SPATIAL_SERIES)),
    }
    Ok(())
}

fn width(run: &XjSpatialRun, name: &str) -> Res<usize> {
    let m = run.log.reference.first().map_or(0, |r| r.len());
    Ok(match name {
        "t" | "base_torque" | "saturated" | "clamped" => 1,
        "q" | "q_dot" | "q_measured" | "q_dot_measured" => run.n_dof,
        "outputs" | "reference" => m,
        "tensions" | "cable_tensions" | "elongation" => run.n_cables,
        "ee" | "ee_velocity" | "force" | "force_measured" => 3,
        _ => return Err(Fault::Invalid("name", SPATIAL_SERIES)),
    })
}

/// The width of series `name` (values per control period) into `*width`.
/// Allocates: no. Real-time: yes.
#[no_mangle]
pub unsafe extern "C" fn xj_spatial_run_width(run: *mut XjSpatialRun, name: *const c_char, width_out: *mut usize) -> c_int {
    with_handle(run, "run", |r| {
        let w = width(r, unsafe { text(name, "name")? })?;
        unsafe { write_scalar(width_out, w, "width") }
    })
}

/// Series `name` of the log into `out` (`len` = rows x width values, row-major): the times `t`
/// [s]; the true state `q`, `q_dot` and what the controller measured, `q_measured`,
/// `q_dot_measured` (n_dof); the controlled coordinates `outputs` and their `reference`; the
/// motor commands `tensions`, the plant's `cable_tensions` and `elongation` (n_cables); the
/// `base_torque` [N m]; the end effector's position `ee` and velocity `ee_velocity`, the wall's
/// true `force` on it and the sensor's `force_measured` (3, base frame); as 0 / 1 `saturated`
/// (the controller clamped an input) and `clamped` (the plant's actuator limit).
/// Allocates: yes. Real-time: no.
#[no_mangle]
pub unsafe extern "C" fn xj_spatial_run_series(run: *mut XjSpatialRun, name: *const c_char, out: *mut f64, len: usize) -> c_int {
    with_handle(run, "run", |r| {
        let name = unsafe { text(name, "name")? };
        let w = width(r, name)?;
        check_output(out, len, r.log.t.len() * w, "out")?;
        let mut values = Vec::with_capacity(r.log.t.len() * w);
        for k in 0..r.log.t.len() {
            row_values(r, name, k, &mut values)?;
        }
        unsafe { write_output(out, &values) };
        Ok(())
    })
}
