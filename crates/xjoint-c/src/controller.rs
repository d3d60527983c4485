//! Controllers configured from the text of a scenario's `[controller]` table
//! (the core's `ControllerConfig`): step, reset, state, diagnostics.

use std::ffi::{c_char, c_int};

use xjoint::{Controller, ControllerConfig, ControllerKind, Measurement, Reference};

use crate::robot::{robot_ref, XjRobot};
use crate::{
    check_output, copy_last_error, finite_scalar, free_handle, input, make_handle, optional_input, text, with_handle, write_output,
    write_scalar, ErrorSlot, Fault, Handle, Res,
};

/// A controller (opaque): one of the six laws with its state and diagnostics.
pub struct XjController {
    pub(crate) ctrl: Box<dyn Controller + Send + Sync>,
    kind: ControllerKind,
    pub(crate) n: usize,
    pub(crate) nc: usize,
    pub(crate) reference_dim: usize,
    pub(crate) force_dim: usize,
    /// The table's `f_desired` (empty if it has none), used when a step gives no force reference.
    pub(crate) f_desired: Vec<f64>,
    /// The controlled coordinates ("xy", ...; "" for joint-ctc), as the configuration resolved them.
    pub(crate) outputs: String,
    stepped: bool,
    slot: ErrorSlot,
}

impl Handle for XjController {
    fn slot(&mut self) -> &mut ErrorSlot {
        &mut self.slot
    }
}

/// The controllers, as `XjControllerKind` codes (the names of the scenario files).
#[repr(C)]
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub enum XjControllerKind {
    /// "task-ctc": task-space computed torque control (seed 001 Eqs. 10-11).
    XJ_TASK_CTC = 0,
    /// "pctc": pseudo computed torque control (seed 001 Eqs. 30-32).
    XJ_PCTC = 1,
    /// "phfmc": pseudo hybrid force/motion control (seed 000 Eqs. 7-12).
    XJ_PHFMC = 2,
    /// "admittance": admittance control on PCTC (seed 000 Eqs. 31-35).
    XJ_ADMITTANCE = 3,
    /// "contact-supervisor": PCTC until contact, then PHFMC (seed 000 §V-B).
    XJ_CONTACT_SUPERVISOR = 4,
    /// "joint-ctc": joint-space CTC of the fully actuated 3-X robot (seed 003 Eqs. 59-66).
    XJ_JOINT_CTC = 5,
}

/// The sizes of a controller's inputs and outputs.
#[repr(C)]
#[derive(Clone, Copy, Debug, Default)]
pub struct XjControllerSizes {
    /// Joints of the measurement (alpha, alpha_dot).
    pub n_joints: usize,
    /// Cables: the tensions out.
    pub n_cables: usize,
    /// The reference q, q_dot, q_ddot: the controlled coordinates, or the joints for joint-ctc.
    pub n_reference: usize,
    /// The force reference (phfmc, contact-supervisor: the force-controlled coordinates; else 0).
    pub n_force: usize,
    /// The internal state (PID integrals, admittance reference).
    pub n_state: usize,
    /// An upper bound of the diagnostics' Gamma and w lengths (for their buffers).
    pub max_gamma: usize,
    pub max_w: usize,
}

/// What the last step computed (`xj_controller_diagnostics`).
#[repr(C)]
#[derive(Clone, Copy, Debug, Default)]
pub struct XjDiagnostics {
    /// Internal tension lambda along the null vector [N].
    pub lambda: f64,
    /// The cable at its lower bound f_min (from 0), -1 for none.
    pub min_cable: i32,
    /// Contact supervisor: 1 while the PHFMC is active, else 0.
    pub in_contact: i32,
    /// 1 when some cable was clamped at f_max, else 0.
    pub any_saturated: i32,
    /// Lengths of Gamma (the torques given to the tension distribution) and of
    /// w (the corrected accelerations) at the last step.
    pub n_gamma: usize,
    pub n_w: usize,
}

fn kind_code(kind: ControllerKind) -> XjControllerKind {
    match kind {
        ControllerKind::TaskCtc => XjControllerKind::XJ_TASK_CTC,
        ControllerKind::Pctc => XjControllerKind::XJ_PCTC,
        ControllerKind::Phfmc => XjControllerKind::XJ_PHFMC,
        ControllerKind::Admittance => XjControllerKind::XJ_ADMITTANCE,
        ControllerKind::ContactSupervisor => XjControllerKind::XJ_CONTACT_SUPERVISOR,
        ControllerKind::JointCtc => XjControllerKind::XJ_JOINT_CTC,
    }
}

/// The controller a configuration describes, for `robot` (its own copy of the model).
fn build(robot: &xjoint::Robot, config: &ControllerConfig) -> Res<XjController> {
    let kind = config.kind()?;
    // the size and finiteness of the desired force as the ABI's statuses (the core checks them too)
    let force_dim = config.force_dim()?;
    if let Some(given) = &config.f_desired {
        let values = given.expand(force_dim).ok_or(Fault::Size {
            what: "controller.f_desired",
            expected: force_dim,
            got: given.len_given().unwrap_or(1),
        })?;
        crate::finite(&values, "controller.f_desired")?;
    }
    let f_desired = config.desired_force()?.unwrap_or_default();
    let outputs = config.outputs_text(robot)?;
    let ctrl = config.build(robot)?;
    let (n, nc) = (robot.n_joints(), robot.n_cables());
    Ok(XjController {
        reference_dim: ctrl.reference_dim(),
        ctrl,
        kind,
        n,
        nc,
        force_dim,
        f_desired,
        outputs,
        stepped: false,
        slot: ErrorSlot::new(),
    })
}

fn from_table_text(robot: &xjoint::Robot, table_text: &str) -> Res<XjController> {
    let table: toml::Table = toml::from_str(table_text)
        .map_err(|e: toml::de::Error| xjoint::Error::Parse { origin: "controller".into(), message: e.message().into() })?;
    if table.contains_key("model") {
        return Err(Fault::Invalid("controller.model", "not read here: build the controller's own robot and pass it instead"));
    }
    build(robot, &ControllerConfig::from_table(table)?)
}

/// A controller for `robot` from the text of a `[controller]` table (its keys,
/// without the header, NUL-terminated), as in a scenario file: `kind` and the
/// settings of that kind (omega, kp, f_min, f_max, outputs, force_outputs, ...;
/// what is left out takes the kind's default). `f_desired` (phfmc,
/// contact-supervisor) is the force reference of the steps that give none.
/// The controller keeps its own copy of the model: `robot` may be freed after.
/// Allocates: yes. Real-time: no.
#[no_mangle]
pub unsafe extern "C" fn xj_controller_from_toml(robot: *const XjRobot, table_text: *const c_char, out: *mut *mut XjController) -> c_int {
    unsafe { make_handle(out, || from_table_text(robot_ref(robot)?, text(table_text, "table_text")?)) }
}

/// The robot and the controller of a scenario file (`path`, NUL-terminated): the
/// robot of its `[robot]` table (`preset` or `file`, relative to the scenario's
/// folder, with its `changes`) into `*robot`, and the controller of its
/// `[controller]` table into `*ctrl`, built on the controller's own model
/// (`[controller.model]`'s changes, else the robot), as `xjoint simulate` builds
/// them. The other tables (start, trajectory, plant, sensors) are the caller's.
/// Both are NULL on an error; free both.
/// Allocates: yes. Real-time: no.
#[no_mangle]
pub unsafe extern "C" fn xj_controller_from_file(path: *const c_char, robot: *mut *mut XjRobot, ctrl: *mut *mut XjController) -> c_int {
    crate::guard(|| {
        if robot.is_null() {
            return Err(Fault::Null("robot"));
        }
        if ctrl.is_null() {
            return Err(Fault::Null("ctrl"));
        }
        // SAFETY: non-NULL, the caller's contract
        unsafe {
            robot.write(std::ptr::null_mut());
            ctrl.write(std::ptr::null_mut());
        }
        let path = unsafe { text(path, "path")? };
        let scenario = xjoint::scenario::RobotAndController::from_file(std::path::Path::new(path))?;
        let c = build(&scenario.model, &scenario.config)?;
        let r = XjRobot::new(scenario.robot);
        // SAFETY: as above
        unsafe {
            robot.write(crate::new_handle(r));
            ctrl.write(crate::new_handle(c));
        }
        Ok(())
    })
}

/// Frees a controller (NULL: nothing to do).
/// Allocates: no (frees). Real-time: no.
#[no_mangle]
pub unsafe extern "C" fn xj_controller_free(ctrl: *mut XjController) -> c_int {
    unsafe { free_handle(ctrl) }
}

/// The last error message of this controller (NUL-terminated, truncated to `cap` bytes).
/// Allocates: no. Real-time: yes.
#[no_mangle]
pub unsafe extern "C" fn xj_controller_last_error(ctrl: *mut XjController, buf: *mut c_char, cap: usize) -> c_int {
    unsafe { copy_last_error(ctrl, buf, cap) }
}

/// The controller's kind, an `XjControllerKind` code.
/// Allocates: no. Real-time: yes.
#[no_mangle]
pub unsafe extern "C" fn xj_controller_kind(ctrl: *mut XjController, kind: *mut i32) -> c_int {
    with_handle(ctrl, "ctrl", |c| unsafe { write_scalar(kind, kind_code(c.kind) as i32, "kind") })
}

/// The controlled coordinates as a NUL-terminated text into `buf` (room for `cap` bytes):
/// letters among x, y, g (gamma) in the order of the reference, "" for joint-ctc (its
/// reference is the joint angles).
/// Allocates: no. Real-time: yes.
#[no_mangle]
pub unsafe extern "C" fn xj_controller_outputs(ctrl: *mut XjController, buf: *mut c_char, cap: usize) -> c_int {
    with_handle(ctrl, "ctrl", |c| {
        if buf.is_null() {
            return Err(Fault::Null("buf"));
        }
        let bytes = c.outputs.as_bytes();
        if cap < bytes.len() + 1 {
            return Err(Fault::TooSmall { what: "buf", needed: bytes.len() + 1, got: cap });
        }
        // SAFETY: room for cap >= len + 1 bytes
        unsafe {
            std::ptr::copy_nonoverlapping(bytes.as_ptr(), buf.cast::<u8>(), bytes.len());
            *buf.add(bytes.len()) = 0;
        }
        Ok(())
    })
}

/// The sizes of the controller's buffers.
/// Allocates: no. Real-time: yes.
#[no_mangle]
pub unsafe extern "C" fn xj_controller_sizes(ctrl: *mut XjController, sizes: *mut XjControllerSizes) -> c_int {
    with_handle(ctrl, "ctrl", |c| {
        let s = XjControllerSizes {
            n_joints: c.n,
            n_cables: c.nc,
            n_reference: c.reference_dim,
            n_force: c.force_dim,
            n_state: c.ctrl.n_state(),
            max_gamma: c.n + c.nc,
            max_w: c.n + 3,
        };
        unsafe { write_scalar(sizes, s, "sizes") }
    })
}

/// One control period: from the measured joint angles `alpha` [rad] and
/// velocities `alpha_dot` [rad/s] (n_joints each), the measured force on the
/// robot at the end effector `f_ext` [N] ((NULL, 0) without a force sensor, or
/// 2 or 3 values in the base frame), the reference `q`, `q_dot`, `q_ddot`
/// (n_reference each: [m] or [rad] for gamma, and their rates; the joints for
/// joint-ctc), the desired force `f_desired` [N] on the force-controlled
/// coordinates (n_force values, or (NULL, 0) for the table's f_desired; a table
/// without one needs it in every step) and the
/// period `dt` [s]: integrates the state over dt and writes the motor
/// tensions [N] into `tensions` (n_cables). On an error `tensions` is not
/// written: keep the last safe tensions, or stop.
/// Allocates: no. Real-time: yes.
#[no_mangle]
pub unsafe extern "C" fn xj_controller_step(
    ctrl: *mut XjController,
    alpha: *const f64,
    n_alpha: usize,
    alpha_dot: *const f64,
    n_alpha_dot: usize,
    f_ext: *const f64,
    n_f_ext: usize,
    q: *const f64,
    q_dot: *const f64,
    q_ddot: *const f64,
    n_reference: usize,
    f_desired: *const f64,
    n_f_desired: usize,
    dt: f64,
    tensions: *mut f64,
    n_tensions: usize,
) -> c_int {
    with_handle(ctrl, "ctrl", |c| {
        let (n, m) = (c.n, c.reference_dim);
        let a = unsafe { input(alpha, n_alpha, n, "alpha")? };
        let ad = unsafe { input(alpha_dot, n_alpha_dot, n, "alpha_dot")? };
        let fe = unsafe { optional_input(f_ext, n_f_ext, &[2, 3], "f_ext")? };
        let q = unsafe { input(q, n_reference, m, "q")? };
        let qd = unsafe { input(q_dot, n_reference, m, "q_dot")? };
        let qdd = unsafe { input(q_ddot, n_reference, m, "q_ddot")? };
        let fd = if c.force_dim == 0 && n_f_desired == 0 {
            None // no force reference for this kind: the pointer is not read
        } else {
            unsafe { optional_input(f_desired, n_f_desired, &[c.force_dim], "f_desired")? }
        };
        finite_scalar(dt, "dt")?;
        if dt <= 0.0 {
            return Err(Fault::Invalid("dt", "must be > 0"));
        }
        check_output(tensions, n_tensions, c.nc, "tensions")?;
        let force = match fd {
            Some(f) => Some(f),
            // the table's f_desired; without one the core refuses the step (no desired force)
            None if c.force_dim > 0 && !c.f_desired.is_empty() => Some(c.f_desired.as_slice()),
            None => None,
        };
        let meas = Measurement { alpha: a, alpha_dot: ad, f_ext: fe };
        let r = Reference { q, q_dot: qd, q_ddot: qdd, force };
        c.stepped = false;
        let f = c.ctrl.step(&meas, &r, dt)?;
        unsafe { write_output(tensions, f) };
        c.stepped = true;
        Ok(())
    })
}

/// Zeroes the integrators; the admittance reference restarts at the next reference.
/// Allocates: no. Real-time: yes.
#[no_mangle]
pub unsafe extern "C" fn xj_controller_reset(ctrl: *mut XjController) -> c_int {
    with_handle(ctrl, "ctrl", |c| {
        c.ctrl.reset();
        Ok(())
    })
}

/// Copies the internal state (n_state values) into `state`.
/// Allocates: no. Real-time: yes.
#[no_mangle]
pub unsafe extern "C" fn xj_controller_get_state(ctrl: *mut XjController, state: *mut f64, n_state: usize) -> c_int {
    with_handle(ctrl, "ctrl", |c| {
        check_output(state, n_state, c.ctrl.n_state(), "state")?;
        unsafe { write_output(state, c.ctrl.state()) };
        Ok(())
    })
}

/// Sets the internal state (n_state finite values).
/// Allocates: no. Real-time: yes.
#[no_mangle]
pub unsafe extern "C" fn xj_controller_set_state(ctrl: *mut XjController, state: *const f64, n_state: usize) -> c_int {
    with_handle(ctrl, "ctrl", |c| {
        let s = unsafe { input(state, n_state, c.ctrl.n_state(), "state")? };
        c.ctrl.set_state(s)?;
        Ok(())
    })
}

/// The diagnostics of the last successful step into `*out`; Gamma into `gamma`
/// (room for `cap_gamma` values, at least out->n_gamma), w into `w` (`cap_w`),
/// the per-cable saturation flags (1: clamped at f_max) into `saturated`
/// (n_cables). Each array is optional: (NULL, 0) skips it. `*out` is written
/// before a too small array returns XJ_ERR_SIZE.
/// Allocates: no. Real-time: yes.
#[no_mangle]
pub unsafe extern "C" fn xj_controller_diagnostics(
    ctrl: *mut XjController,
    out: *mut XjDiagnostics,
    gamma: *mut f64,
    cap_gamma: usize,
    w: *mut f64,
    cap_w: usize,
    saturated: *mut u8,
    n_saturated: usize,
) -> c_int {
    with_handle(ctrl, "ctrl", |c| {
        if !c.stepped {
            return Err(Fault::State("no successful step yet: call xj_controller_step first"));
        }
        let d = c.ctrl.diagnostics();
        let summary = XjDiagnostics {
            lambda: d.lambda,
            min_cable: d.min_cable.map_or(-1, |k| k as i32),
            in_contact: d.in_contact as i32,
            any_saturated: d.saturated.iter().any(|s| *s) as i32,
            n_gamma: d.gamma.len(),
            n_w: d.w.len(),
        };
        unsafe { write_scalar(out, summary, "out")? };
        optional_array(gamma, cap_gamma, &d.gamma, "gamma")?;
        optional_array(w, cap_w, &d.w, "w")?;
        if !saturated.is_null() || n_saturated != 0 {
            check_output(saturated, n_saturated, c.nc, "saturated")?;
            for (k, s) in d.saturated.iter().enumerate() {
                // SAFETY: checked for n_cables values
                unsafe { saturated.add(k).write(*s as u8) };
            }
        }
        Ok(())
    })
}

/// Writes `src` into an optional output of capacity `cap` ((NULL, 0) skips).
fn optional_array(p: *mut f64, cap: usize, src: &[f64], what: &'static str) -> Res<()> {
    if p.is_null() {
        return if cap == 0 { Ok(()) } else { Err(Fault::Null(what)) };
    }
    if cap < src.len() {
        return Err(Fault::TooSmall { what, needed: src.len(), got: cap });
    }
    unsafe { write_output(p, src) };
    Ok(())
}
