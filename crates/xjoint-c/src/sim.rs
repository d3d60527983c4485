//! The closed-loop run of the core (`xjoint::sim::simulate`, what `xjoint.simulate` and
//! `xjoint simulate` run): plant, sensors and controller over time, and its log as a handle
//! whose series are read by name.

use std::ffi::{c_char, c_int};

use xjoint::sim::{SimLog, SimOptions};

use crate::controller::XjController;
use crate::plant::{plant_options, XjPlantOptions, XjWall};
use crate::robot::{robot_ref, XjRobot};
use crate::sensors::{sensor_options, XjSensorOptions};
use crate::trajectory::XjTrajectory;
use crate::{
    check_live, check_output, copy_last_error, finite, free_handle, input, optional_input, text, with_handle, write_output, write_scalar,
    ErrorSlot, Fault, Handle, Res,
};

/// Settings of a closed-loop run (`xj_sim_options_default` fills the defaults of
/// `xjoint.simulate`: 1 ms control period, 10 plant steps per period, rigid cables, RK4,
/// ideal sensors, no wall, no user force).
#[repr(C)]
#[derive(Clone, Copy, Debug)]
pub struct XjSimOptions {
    /// Simulated time [s].
    pub duration: f64,
    /// Controller period [s].
    pub control_period: f64,
    /// Plant steps per control period.
    pub substeps: usize,
    /// The plant (cables, integrator, motor friction, actuator limit, joint stops).
    pub plant: XjPlantOptions,
    /// The sensors (their estimator uses the controller's model, as `xjoint.simulate`).
    pub sensors: XjSensorOptions,
    /// A wall at the end effector, or NULL.
    pub wall: *const XjWall,
    /// A constant user force [f_x, f_y] [N] on the end effector: `has_user_force` 1 applies it.
    pub user_force: [f64; 2],
    pub has_user_force: i32,
    /// Stop when some cable stays at f_max longer than this [s]; 0: never.
    pub max_saturated_time: f64,
}

/// A finished run (opaque): its log, read by series name.
pub struct XjRun {
    log: SimLog,
    slot: ErrorSlot,
}

impl Handle for XjRun {
    fn slot(&mut self) -> &mut ErrorSlot {
        &mut self.slot
    }
}

/// The defaults of `xjoint.simulate` (duration 1 s).
/// Allocates: no. Real-time: yes.
#[no_mangle]
pub unsafe extern "C" fn xj_sim_options_default(options: *mut XjSimOptions) -> c_int {
    crate::guard(|| {
        let mut sensors = std::mem::MaybeUninit::<XjSensorOptions>::uninit();
        let s = unsafe { crate::sensors::xj_sensor_options_default(sensors.as_mut_ptr()) };
        if s != crate::OK {
            return Err(Fault::State("the default sensor options"));
        }
        let o = XjSimOptions {
            duration: 1.0,
            control_period: 1e-3,
            substeps: 10,
            plant: XjPlantOptions::DEFAULT,
            // SAFETY: written by xj_sensor_options_default
            sensors: unsafe { sensors.assume_init() },
            wall: std::ptr::null(),
            user_force: [0.0; 2],
            has_user_force: 0,
            max_saturated_time: 0.0,
        };
        unsafe { write_scalar(options, o, "options") }
    })
}

/// Runs `ctrl` on the plant of `robot` following `trajectory` (of the controlled coordinates,
/// or of the joints for joint-ctc) from `alpha0` (n_joints) [rad] at rest, with the desired
/// forces `force_reference` (n_force values; (NULL, 0): the controller table's `f_desired`), as
/// `xjoint.simulate` (the sensors estimate with the controller's own model). The log into
/// `*out` (free it with `xj_run_free`); a run that diverged is returned too, with the time
/// and reason in `xj_run_stopped`. The controller's state is advanced by the run.
/// Allocates: yes. Real-time: no.
#[no_mangle]
pub unsafe extern "C" fn xj_simulate(
    robot: *const XjRobot,
    ctrl: *mut XjController,
    trajectory: *const XjTrajectory,
    force_reference: *const f64,
    n_force_reference: usize,
    alpha0: *const f64,
    n_alpha0: usize,
    options: *const XjSimOptions,
    out: *mut *mut XjRun,
) -> c_int {
    if out.is_null() {
        return crate::guard(|| Err(Fault::Null("out")));
    }
    // SAFETY: non-NULL, the caller's contract
    unsafe { out.write(std::ptr::null_mut()) };
    let mut log = None;
    let status = with_handle(ctrl, "ctrl", |c| {
        let robot = unsafe { robot_ref(robot)? };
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
        let alpha0 = unsafe { input(alpha0, n_alpha0, robot.n_joints(), "alpha0")? };
        // one desired force per force-controlled coordinate of the controller (none for a motion law)
        let fr = unsafe { optional_input(force_reference, n_force_reference, &[c.force_dim], "force_reference")? };
        finite(&[o.duration, o.control_period, o.max_saturated_time, o.user_force[0], o.user_force[1]], "options")?;
        if o.max_saturated_time < 0.0 {
            return Err(Fault::Invalid("options.max_saturated_time", "must be >= 0 (0: never stop)"));
        }
        let wall = if o.wall.is_null() {
            None
        } else {
            // SAFETY: non-NULL, the caller's contract
            let w = unsafe { &*o.wall };
            finite(&[w.position, w.normal_sign, w.stiffness, w.damping, w.friction], "options.wall")?;
            Some(xjoint::sim::Wall {
                position: w.position,
                normal_sign: w.normal_sign,
                stiffness: w.stiffness,
                damping: w.damping,
                friction: w.friction,
            })
        };
        let model = c.ctrl.model().clone();
        let table = c.f_desired.clone();
        let force = match fr {
            Some(f) => Some(f),
            None if !table.is_empty() => Some(table.as_slice()),
            None => None,
        };
        let options = SimOptions {
            control_period: o.control_period,
            substeps: o.substeps,
            duration: o.duration,
            wall,
            user_force: (o.has_user_force != 0).then_some(o.user_force),
            hand: None,
            plant: plant_options(robot, &o.plant)?,
            sensors: sensor_options(&model, &o.sensors)?,
            sensor_model: Some(model),
            max_saturated_time: (o.max_saturated_time > 0.0).then_some(o.max_saturated_time),
            interrupt: None,
            // body contacts are not in the C ABI's options yet: the end effector's force sensor
            ..SimOptions::default()
        };
        log = Some(xjoint::sim::simulate(robot, c.ctrl.as_mut(), traj, force, alpha0, &options)?);
        Ok(())
    });
    if let Some(log) = log {
        // SAFETY: as above
        unsafe { out.write(crate::new_handle(XjRun { log, slot: ErrorSlot::new() })) };
    }
    status
}

/// Frees a run (NULL: nothing to do).
/// Allocates: no (frees). Real-time: no.
#[no_mangle]
pub unsafe extern "C" fn xj_run_free(run: *mut XjRun) -> c_int {
    unsafe { free_handle(run) }
}

/// The last error message of this run (NUL-terminated, truncated to `cap` bytes).
/// Allocates: no. Real-time: yes.
#[no_mangle]
pub unsafe extern "C" fn xj_run_last_error(run: *mut XjRun, buf: *mut c_char, cap: usize) -> c_int {
    unsafe { copy_last_error(run, buf, cap) }
}

/// The number of control periods logged into `*rows`; `*stopped` (may be NULL) 1 when the
/// run stopped early (diverged), with the time [s] into `*time` (may be NULL) and the reason
/// into `reason` (NUL-terminated, truncated to `cap` bytes; (NULL, 0) skips it).
/// Allocates: no. Real-time: yes.
#[no_mangle]
pub unsafe extern "C" fn xj_run_rows(
    run: *mut XjRun,
    rows: *mut usize,
    stopped: *mut i32,
    time: *mut f64,
    reason: *mut c_char,
    cap: usize,
) -> c_int {
    with_handle(run, "run", |r| {
        unsafe { write_scalar(rows, r.log.rows(), "rows")? };
        let (flag, t, why) = match &r.log.stopped {
            Some((t, why)) => (1, *t, why.as_str()),
            None => (0, f64::NAN, ""),
        };
        unsafe {
            if !stopped.is_null() {
                stopped.write(flag);
            }
            if !time.is_null() {
                time.write(t);
            }
        }
        if !reason.is_null() {
            if cap == 0 {
                return Err(Fault::Size { what: "reason", expected: 1, got: 0 });
            }
            let bytes = why.as_bytes();
            let mut k = bytes.len().min(cap - 1);
            while !why.is_char_boundary(k) {
                k -= 1;
            }
            // SAFETY: room for cap >= k + 1 bytes
            unsafe {
                std::ptr::copy_nonoverlapping(bytes.as_ptr(), reason.cast::<u8>(), k);
                *reason.add(k) = 0;
            }
        }
        Ok(())
    })
}

/// The values of a series, `rows` x width, row-major (one row per control period).
fn series<'a>(log: &'a SimLog, name: &str) -> Res<(Series<'a>, usize)> {
    let (n, nc) = (log.n_joints, log.n_cables);
    Ok(match name {
        "t" => (Series::F(&log.t), 1),
        "alpha" => (Series::F(&log.alpha), n),
        "alpha_dot" => (Series::F(&log.alpha_dot), n),
        "alpha_measured" => (Series::F(&log.alpha_measured), n),
        "alpha_dot_measured" => (Series::F(&log.alpha_dot_measured), n),
        "ee" => (Series::F(&log.ee), 3),
        "q_d" => (Series::F(&log.q_d), log.q_dim),
        "tensions" => (Series::F(&log.tensions), nc),
        "cable_tensions" => (Series::F(&log.cable_tensions), nc),
        "theta" => (Series::F(&log.theta), nc),
        "elongation" => (Series::F(&log.elongation), nc),
        "f_ext" => (Series::F(&log.f_ext), 2),
        "f_measured" => (Series::F(&log.f_measured), 2),
        "lambda" => (Series::F(&log.lambda), 1),
        "w" => (Series::F(&log.w), log.w_dim),
        "gamma" => (Series::F(&log.gamma), log.gamma_dim),
        "min_cable" => (Series::I(&log.min_cable), 1),
        "saturated" => (Series::B(&log.saturated), 1),
        "clamped" => (Series::B(&log.clamped), 1),
        "in_contact" => (Series::B(&log.in_contact), 1),
        _ => {
            return Err(Fault::Invalid(
                "name",
                "not a series: t, alpha, alpha_dot, alpha_measured, alpha_dot_measured, ee, q_d, tensions, \
                 cable_tensions, theta, elongation, f_ext, f_measured, lambda, w, gamma, min_cable, saturated, \
                 clamped, in_contact",
            ))
        }
    })
}

enum Series<'a> {
    F(&'a [f64]),
    I(&'a [i64]),
    B(&'a [bool]),
}

/// The width of series `name` (values per control period) into `*width`.
/// Allocates: no. Real-time: yes.
#[no_mangle]
pub unsafe extern "C" fn xj_run_width(run: *mut XjRun, name: *const c_char, width: *mut usize) -> c_int {
    with_handle(run, "run", |r| {
        let (_, w) = series(&r.log, unsafe { text(name, "name")? })?;
        unsafe { write_scalar(width, w, "width") }
    })
}

/// Series `name` of the log into `out` (`len` = rows x width values, row-major: the values of
/// one control period together): the times `t` [s]; the true joint angles `alpha` and rates
/// `alpha_dot`, those the controller was given `alpha_measured`, `alpha_dot_measured`
/// (n_joints); the end-effector pose `ee` [x, y, gamma]; the reference `q_d`; the motor
/// commands `tensions` and the plant's `cable_tensions`, the motor angles `theta` and the
/// elongations `elongation` (n_cables); the true force on the end effector `f_ext` and the
/// measured one `f_measured` (2); `lambda`, `w`, `gamma` (NaN where a mode has fewer); and as
/// 0 / 1 (or the cable, -1 for none) `min_cable`, `saturated`, `clamped`, `in_contact`.
/// Allocates: no. Real-time: yes.
#[no_mangle]
pub unsafe extern "C" fn xj_run_series(run: *mut XjRun, name: *const c_char, out: *mut f64, len: usize) -> c_int {
    with_handle(run, "run", |r| {
        let (s, w) = series(&r.log, unsafe { text(name, "name")? })?;
        check_output(out, len, r.log.rows() * w, "out")?;
        match s {
            Series::F(v) => unsafe { write_output(out, v) },
            Series::I(v) => {
                for (k, x) in v.iter().enumerate() {
                    // SAFETY: checked for rows values
                    unsafe { out.add(k).write(*x as f64) };
                }
            }
            Series::B(v) => {
                for (k, x) in v.iter().enumerate() {
                    // SAFETY: as above
                    unsafe { out.add(k).write(f64::from(u8::from(*x))) };
                }
            }
        }
        Ok(())
    })
}
