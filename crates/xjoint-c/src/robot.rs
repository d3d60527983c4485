//! Robots: from a preset, a TOML description or a generated chain; sizes; the
//! model evaluation (end effector, J, Z, M, d); the equilibrium with minimum tension.

use std::ffi::{c_char, c_int};

use xjoint::{Data, EquilibriumOptions, Robot, Target};

use crate::{
    check_output, copy_last_error, finite_scalar, free_handle, input, make_handle, optional_input, text, with_handle, write_output,
    write_scalar, ErrorSlot, Fault, Handle, Res,
};

/// A robot model and the buffers of one evaluation (opaque).
pub struct XjRobot {
    pub(crate) robot: Robot,
    data: Data,
    evaluated: bool,
    slot: ErrorSlot,
}

impl Handle for XjRobot {
    fn slot(&mut self) -> &mut ErrorSlot {
        &mut self.slot
    }
}

impl XjRobot {
    pub(crate) fn new(robot: Robot) -> Self {
        XjRobot { data: robot.create_data(), robot, evaluated: false, slot: ErrorSlot::new() }
    }

    fn evaluated(&self) -> Res<&Data> {
        if self.evaluated {
            Ok(&self.data)
        } else {
            Err(Fault::State("no evaluation yet: call xj_robot_evaluate first (or the last one failed)"))
        }
    }
}

/// The robot behind a handle, for the constructors of the other handles.
pub(crate) unsafe fn robot_ref<'a>(r: *const XjRobot) -> Res<&'a Robot> {
    if r.is_null() {
        return Err(Fault::Null("robot"));
    }
    crate::check_live(r, "robot")?;
    // SAFETY: a live robot handle made by this library
    Ok(unsafe { &(*r).robot })
}

/// The kind of an equilibrium target.
#[repr(C)]
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub enum XjTargetKind {
    /// End-effector x [m].
    XJ_TARGET_X = 0,
    /// End-effector y [m].
    XJ_TARGET_Y = 1,
    /// End-effector angle gamma [rad].
    XJ_TARGET_GAMMA = 2,
    /// Angle of joint `index` (from 0) [rad].
    XJ_TARGET_JOINT = 3,
    /// Reduced angle of metamodule `index` (from 0) [rad] (seed 001 Eq. 39).
    XJ_TARGET_REDUCED = 4,
}

/// One equilibrium target: `kind` is an `XjTargetKind`, `index` the joint or
/// metamodule for the last two kinds (else 0).
#[repr(C)]
#[derive(Clone, Copy, Debug)]
pub struct XjTarget {
    pub kind: i32,
    pub index: u32,
    pub value: f64,
}

/// A built-in robot by preset name ("4j3c-force", "3j3c-prototype", "6j4c", ...) into `*out`
/// (NULL on error; the message from `xj_last_error`).
/// Allocates: yes. Real-time: no.
#[no_mangle]
pub unsafe extern "C" fn xj_robot_from_preset(name: *const c_char, out: *mut *mut XjRobot) -> c_int {
    unsafe { make_handle(out, || Ok(XjRobot::new(xjoint::presets::load(text(name, "name")?)?))) }
}

/// A robot from the text of a robot description (TOML, NUL-terminated) into `*out`.
/// Allocates: yes. Real-time: no.
#[no_mangle]
pub unsafe extern "C" fn xj_robot_from_toml(toml_text: *const c_char, out: *mut *mut XjRobot) -> c_int {
    unsafe { make_handle(out, || Ok(XjRobot::new(Robot::from_toml_str(text(toml_text, "toml_text")?, "<C string>")?))) }
}

/// A generated chain of `n_joints` joints and `n_cables` cables (the hybrid routing) into `*out`.
/// Allocates: yes. Real-time: no.
#[no_mangle]
pub unsafe extern "C" fn xj_robot_chain(n_joints: usize, n_cables: usize, out: *mut *mut XjRobot) -> c_int {
    unsafe { make_handle(out, || Ok(XjRobot::new(xjoint::presets::chain(n_joints, n_cables)?))) }
}

/// Frees a robot (NULL: nothing to do). Controllers, sensors and plants made
/// from it keep their own copy of the model and stay valid.
/// Allocates: no (frees). Real-time: no.
#[no_mangle]
pub unsafe extern "C" fn xj_robot_free(robot: *mut XjRobot) -> c_int {
    unsafe { free_handle(robot) }
}

/// The last error message of this robot handle (NUL-terminated, truncated to `cap` bytes).
/// Allocates: no. Real-time: yes.
#[no_mangle]
pub unsafe extern "C" fn xj_robot_last_error(robot: *mut XjRobot, buf: *mut c_char, cap: usize) -> c_int {
    unsafe { copy_last_error(robot, buf, cap) }
}

/// The number of joints, of cables and of end-effector outputs (3: x, y, gamma).
/// Allocates: no. Real-time: yes.
#[no_mangle]
pub unsafe extern "C" fn xj_robot_sizes(robot: *mut XjRobot, n_joints: *mut usize, n_cables: *mut usize, n_outputs: *mut usize) -> c_int {
    with_handle(robot, "robot", |r| unsafe {
        write_scalar(n_joints, r.robot.n_joints(), "n_joints")?;
        write_scalar(n_cables, r.robot.n_cables(), "n_cables")?;
        write_scalar(n_outputs, 3, "n_outputs")
    })
}

/// Evaluates the model at the joint angles `alpha` [rad] and velocities
/// `alpha_dot` [rad/s] (n_joints each) into the handle; read the results with
/// `xj_robot_end_effector`, `_jacobian`, `_cable_matrix`, `_mass_matrix`, `_bias`.
/// Allocates: no. Real-time: yes.
#[no_mangle]
pub unsafe extern "C" fn xj_robot_evaluate(
    robot: *mut XjRobot,
    alpha: *const f64,
    n_alpha: usize,
    alpha_dot: *const f64,
    n_alpha_dot: usize,
) -> c_int {
    with_handle(robot, "robot", |r| {
        let n = r.robot.n_joints();
        let a = unsafe { input(alpha, n_alpha, n, "alpha")? };
        let ad = unsafe { input(alpha_dot, n_alpha_dot, n, "alpha_dot")? };
        r.evaluated = false;
        r.robot.evaluate(&mut r.data, a, ad)?;
        r.evaluated = true;
        Ok(())
    })
}

/// The end-effector pose [x, y, gamma] [m, m, rad] of the last evaluation (`len` = 3).
/// Allocates: no. Real-time: yes.
#[no_mangle]
pub unsafe extern "C" fn xj_robot_end_effector(robot: *mut XjRobot, out: *mut f64, len: usize) -> c_int {
    with_handle(robot, "robot", |r| {
        let d = r.evaluated()?;
        check_output(out, len, 3, "out")?;
        unsafe { write_output(out, d.ee.as_slice()) };
        Ok(())
    })
}

/// The end-effector pose [x, y, gamma] [m, m, rad] at the joint angles `alpha` (n_joints) by
/// the closed-form kinematics, without an evaluation (the Python API's `Robot.end_effector`;
/// the evaluation's pose, `xj_robot_end_effector`, is the same to rounding), into `out` (3).
/// Allocates: no. Real-time: yes.
#[no_mangle]
pub unsafe extern "C" fn xj_robot_end_effector_at(
    robot: *mut XjRobot,
    alpha: *const f64,
    n_alpha: usize,
    out: *mut f64,
    len: usize,
) -> c_int {
    with_handle(robot, "robot", |r| {
        let a = unsafe { input(alpha, n_alpha, r.robot.n_joints(), "alpha")? };
        check_output(out, len, 3, "out")?;
        let ee = r.robot.end_effector(a)?;
        unsafe { write_output(out, &ee[..]) };
        Ok(())
    })
}

/// Writes an n_rows x n_cols matrix (column-major in the core) row-major into `out`.
fn write_row_major(m: &nalgebra::DMatrix<f64>, out: *mut f64) {
    let (rows, cols) = m.shape();
    for i in 0..rows {
        for j in 0..cols {
            // SAFETY: checked by the caller for rows * cols values
            unsafe { out.add(i * cols + j).write(m[(i, j)]) };
        }
    }
}

/// The end-effector Jacobian J (3 x n_joints, row-major, rows x, y, gamma) of
/// the last evaluation (`len` = 3 n_joints).
/// Allocates: no. Real-time: yes.
#[no_mangle]
pub unsafe extern "C" fn xj_robot_jacobian(robot: *mut XjRobot, out: *mut f64, len: usize) -> c_int {
    with_handle(robot, "robot", |r| {
        let d = r.evaluated()?;
        check_output(out, len, 3 * r.robot.n_joints(), "out")?;
        write_row_major(&d.jacobian, out);
        Ok(())
    })
}

/// The cable matrix Z (n_joints x n_cables, row-major), Z[i, j] = -d l_j / d alpha_i,
/// of the last evaluation (`len` = n_joints n_cables).
/// Allocates: no. Real-time: yes.
#[no_mangle]
pub unsafe extern "C" fn xj_robot_cable_matrix(robot: *mut XjRobot, out: *mut f64, len: usize) -> c_int {
    with_handle(robot, "robot", |r| {
        let d = r.evaluated()?;
        check_output(out, len, r.robot.n_joints() * r.robot.n_cables(), "out")?;
        write_row_major(&d.z, out);
        Ok(())
    })
}

/// The mass matrix M (n_joints x n_joints, row-major) of the last evaluation (`len` = n_joints^2).
/// Allocates: no. Real-time: yes.
#[no_mangle]
pub unsafe extern "C" fn xj_robot_mass_matrix(robot: *mut XjRobot, out: *mut f64, len: usize) -> c_int {
    with_handle(robot, "robot", |r| {
        let d = r.evaluated()?;
        let n = r.robot.n_joints();
        check_output(out, len, n * n, "out")?;
        write_row_major(&d.mass, out);
        Ok(())
    })
}

/// The bias vector d (n_joints), M alpha_ddot + d = Z f + J^T f_q, of the last evaluation.
/// Allocates: no. Real-time: yes.
#[no_mangle]
pub unsafe extern "C" fn xj_robot_bias(robot: *mut XjRobot, out: *mut f64, len: usize) -> c_int {
    with_handle(robot, "robot", |r| {
        let d = r.evaluated()?;
        check_output(out, len, r.robot.n_joints(), "out")?;
        unsafe { write_output(out, d.bias.as_slice()) };
        Ok(())
    })
}

/// The static equilibrium with minimum tension (one cable at `f_min` [N]) that
/// meets `n_targets` = n_cables - 1 targets, under the optional external force
/// `f_ext` ((NULL, 0), or 2 or 3 values [N, N, N m]), from the optional start
/// `start_alpha` ((NULL, 0) or n_joints values): the joint angles into
/// `alpha_out` (n_joints), the tensions into `tensions_out` (n_cables), the
/// cable at f_min into `*min_cable` and the largest torque residual [N m] into `*residual`.
/// For start poses, not for a control loop.
/// Allocates: yes. Real-time: no.
#[no_mangle]
pub unsafe extern "C" fn xj_robot_equilibrium(
    robot: *mut XjRobot,
    targets: *const XjTarget,
    n_targets: usize,
    f_min: f64,
    f_ext: *const f64,
    n_f_ext: usize,
    start_alpha: *const f64,
    n_start_alpha: usize,
    alpha_out: *mut f64,
    n_alpha_out: usize,
    tensions_out: *mut f64,
    n_tensions_out: usize,
    min_cable: *mut u32,
    residual: *mut f64,
) -> c_int {
    with_handle(robot, "robot", |r| {
        let (n, nc) = (r.robot.n_joints(), r.robot.n_cables());
        if targets.is_null() {
            return Err(Fault::Null("targets"));
        }
        if n_targets + 1 != nc {
            return Err(Fault::Size { what: "targets", expected: nc.saturating_sub(1), got: n_targets });
        }
        finite_scalar(f_min, "f_min")?;
        let f_ext = unsafe { optional_input(f_ext, n_f_ext, &[2, 3], "f_ext")? };
        let start = unsafe { optional_input(start_alpha, n_start_alpha, &[n], "start_alpha")? };
        check_output(alpha_out, n_alpha_out, n, "alpha_out")?;
        check_output(tensions_out, n_tensions_out, nc, "tensions_out")?;
        if min_cable.is_null() {
            return Err(Fault::Null("min_cable"));
        }
        if residual.is_null() {
            return Err(Fault::Null("residual"));
        }
        // SAFETY: n_targets values at `targets`
        let given = unsafe { std::slice::from_raw_parts(targets, n_targets) };
        let mut list = Vec::with_capacity(given.len());
        for t in given {
            finite_scalar(t.value, "targets.value")?;
            let index = t.index as usize;
            list.push(match t.kind {
                0 => Target::X(t.value),
                1 => Target::Y(t.value),
                2 => Target::Gamma(t.value),
                3 => Target::Joint(index, t.value),
                4 => Target::Reduced(index, t.value),
                _ => return Err(Fault::Invalid("targets.kind", "not an XjTargetKind (0 to 4)")),
            });
        }
        let options =
            EquilibriumOptions { f_min, f_ext: f_ext.map(<[f64]>::to_vec), start_alpha: start.map(<[f64]>::to_vec), ..Default::default() };
        let eq = r.robot.equilibrium(&list, &options)?;
        unsafe {
            write_output(alpha_out, &eq.alpha);
            write_output(tensions_out, &eq.tensions);
            min_cable.write(eq.min_cable as u32);
            residual.write(eq.residual);
        }
        Ok(())
    })
}

/// The forward dynamics alpha_ddot = M^-1 (Z f + J^T f_q - d) [rad/s^2] (n_joints) at the
/// joint angles `alpha` and velocities `alpha_dot` (n_joints each) under the tensions
/// `tensions` [N] (n_cables, each >= 0) and the optional force on the end effector `f_ext`
/// ((NULL, 0), or 2 or 3 values [N, N, N m]), into `alpha_ddot`. The model is evaluated into
/// the handle on the way (the getters then read this evaluation).
/// Allocates: no. Real-time: yes.
#[no_mangle]
pub unsafe extern "C" fn xj_robot_forward_dynamics(
    robot: *mut XjRobot,
    alpha: *const f64,
    n_alpha: usize,
    alpha_dot: *const f64,
    n_alpha_dot: usize,
    tensions: *const f64,
    n_tensions: usize,
    f_ext: *const f64,
    n_f_ext: usize,
    alpha_ddot: *mut f64,
    n_alpha_ddot: usize,
) -> c_int {
    with_handle(robot, "robot", |r| {
        let (n, nc) = (r.robot.n_joints(), r.robot.n_cables());
        let a = unsafe { input(alpha, n_alpha, n, "alpha")? };
        let ad = unsafe { input(alpha_dot, n_alpha_dot, n, "alpha_dot")? };
        let f = unsafe { input(tensions, n_tensions, nc, "tensions")? };
        let fe = unsafe { optional_input(f_ext, n_f_ext, &[2, 3], "f_ext")? };
        check_output(alpha_ddot, n_alpha_ddot, n, "alpha_ddot")?;
        // SAFETY: checked for n values
        let out = unsafe { std::slice::from_raw_parts_mut(alpha_ddot, n) };
        r.evaluated = false;
        r.robot.evaluate(&mut r.data, a, ad)?;
        r.evaluated = true;
        r.robot.forward_dynamics_into(&mut r.data, f, fe, out)?;
        Ok(())
    })
}

/// The rest pose (no tension: springs and gravity only), a stable equilibrium reached from
/// the optional `start` ((NULL, 0): straight, or n_joints angles [rad]): the joint angles into
/// `alpha_out` (n_joints) and the largest torque residual [N m] into `*residual` (may be NULL).
/// Allocates: yes. Real-time: no.
#[no_mangle]
pub unsafe extern "C" fn xj_robot_rest_pose(
    robot: *mut XjRobot,
    start: *const f64,
    n_start: usize,
    alpha_out: *mut f64,
    n_alpha_out: usize,
    residual: *mut f64,
) -> c_int {
    with_handle(robot, "robot", |r| {
        let n = r.robot.n_joints();
        let start = unsafe { optional_input(start, n_start, &[n], "start")? };
        check_output(alpha_out, n_alpha_out, n, "alpha_out")?;
        let rest = r.robot.rest_pose(start)?;
        unsafe {
            write_output(alpha_out, &rest.alpha);
            if !residual.is_null() {
                residual.write(rest.residual);
            }
        }
        Ok(())
    })
}
