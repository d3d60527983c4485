//! Spatial robots (docs/spatial.rst): the model from a preset or a TOML description, its state
//! length n_dof (psi first with a base), evaluation, forward dynamics, the rest pose; the task
//! controller (PCTC or task CTC on x, y, z, psi, xl, yl, zl, the base motor as one more input)
//! and the ideal rigid-cable plant's RK4 step, so that a C loop gives the numbers of
//! `simulate_spatial`'s default plant bit for bit. The whole closed loop with any spatial law,
//! the plant's and sensors' options and a wall is `spatial_run.rs` (`xj_simulate_spatial`).

use std::ffi::{c_char, c_int};

use xjoint::control::{SpatialOutput, SpatialTaskController};
use xjoint::{Gains, Reference, SpatialData, SpatialRobot, TaskLaw, TensionLimits};

use crate::{
    check_output, copy_last_error, finite_scalar, free_handle, input, make_handle, text, with_handle, write_output, write_scalar,
    ErrorSlot, Fault, Handle,
};

/// A spatial robot and the buffers of one evaluation (opaque).
pub struct XjSpatialRobot {
    robot: SpatialRobot,
    data: SpatialData,
    evaluated: bool,
    slot: ErrorSlot,
}

impl Handle for XjSpatialRobot {
    fn slot(&mut self) -> &mut ErrorSlot {
        &mut self.slot
    }
}

impl XjSpatialRobot {
    fn new(robot: SpatialRobot) -> Self {
        XjSpatialRobot { data: robot.create_data(), robot, evaluated: false, slot: ErrorSlot::new() }
    }

    /// The robot.
    pub(crate) fn robot(&self) -> &SpatialRobot {
        &self.robot
    }
}

/// A built-in spatial robot by preset name ("4j3c-spatial", "neck-6j4c-spatial") into `*out`.
/// Allocates: yes. Real-time: no.
#[no_mangle]
pub unsafe extern "C" fn xj_spatial_robot_from_preset(name: *const c_char, out: *mut *mut XjSpatialRobot) -> c_int {
    unsafe { make_handle(out, || Ok(XjSpatialRobot::new(SpatialRobot::preset(text(name, "name")?)?))) }
}

/// A spatial robot from the text of a robot description with a `[spatial]` table (TOML,
/// NUL-terminated) into `*out`.
/// Allocates: yes. Real-time: no.
#[no_mangle]
pub unsafe extern "C" fn xj_spatial_robot_from_toml(toml_text: *const c_char, out: *mut *mut XjSpatialRobot) -> c_int {
    unsafe { make_handle(out, || Ok(XjSpatialRobot::new(SpatialRobot::from_toml_str(text(toml_text, "toml_text")?, "<C string>")?))) }
}

/// Frees a spatial robot (NULL: nothing to do); controllers made from it keep their own copy.
/// Allocates: no (frees). Real-time: no.
#[no_mangle]
pub unsafe extern "C" fn xj_spatial_robot_free(robot: *mut XjSpatialRobot) -> c_int {
    unsafe { free_handle(robot) }
}

/// The last error message of this handle (NUL-terminated, truncated to `cap` bytes).
/// Allocates: no. Real-time: yes.
#[no_mangle]
pub unsafe extern "C" fn xj_spatial_robot_last_error(robot: *mut XjSpatialRobot, buf: *mut c_char, cap: usize) -> c_int {
    unsafe { copy_last_error(robot, buf, cap) }
}

/// The state length n_dof (n_joints, plus 1 with a base: psi first), the joints and the cables.
/// Allocates: no. Real-time: yes.
#[no_mangle]
pub unsafe extern "C" fn xj_spatial_robot_sizes(
    robot: *mut XjSpatialRobot,
    n_dof: *mut usize,
    n_joints: *mut usize,
    n_cables: *mut usize,
) -> c_int {
    with_handle(robot, "robot", |r| unsafe {
        write_scalar(n_dof, r.robot.n_dof(), "n_dof")?;
        write_scalar(n_joints, r.robot.n_joints(), "n_joints")?;
        write_scalar(n_cables, r.robot.n_cables(), "n_cables")
    })
}

/// Evaluates the model at (q, q_dot) (n_dof each) and writes the end-effector position (3
/// values, `ee`) and the mass matrix (n_dof x n_dof row-major, `mass`, optional: NULL, 0).
/// Allocates: yes (the spatial evaluation is not allocation-free yet). Real-time: no.
#[no_mangle]
pub unsafe extern "C" fn xj_spatial_robot_evaluate(
    robot: *mut XjSpatialRobot,
    q: *const f64,
    n_q: usize,
    q_dot: *const f64,
    n_q_dot: usize,
    ee: *mut f64,
    n_ee: usize,
    mass: *mut f64,
    n_mass: usize,
) -> c_int {
    with_handle(robot, "robot", |r| {
        let nd = r.robot.n_dof();
        let (q, v) = unsafe { (input(q, n_q, nd, "q")?, input(q_dot, n_q_dot, nd, "q_dot")?) };
        check_output(ee, n_ee, 3, "ee")?;
        if !mass.is_null() || n_mass != 0 {
            check_output(mass, n_mass, nd * nd, "mass")?;
        }
        r.evaluated = false;
        r.robot.evaluate(&mut r.data, q, v)?;
        r.evaluated = true;
        unsafe { write_output(ee, r.data.ee_position.as_slice()) };
        if !mass.is_null() {
            for i in 0..nd {
                for j in 0..nd {
                    // SAFETY: checked for nd * nd values
                    unsafe { mass.add(i * nd + j).write(r.data.mass[(i, j)]) };
                }
            }
        }
        Ok(())
    })
}

/// q_ddot (n_dof) at (q, q_dot) under the cable tensions (n_cables) [N] and the base torque [N m].
/// Allocates: yes. Real-time: no.
#[no_mangle]
pub unsafe extern "C" fn xj_spatial_robot_forward_dynamics(
    robot: *mut XjSpatialRobot,
    q: *const f64,
    n_q: usize,
    q_dot: *const f64,
    n_q_dot: usize,
    tensions: *const f64,
    n_tensions: usize,
    base_torque: f64,
    q_ddot: *mut f64,
    n_q_ddot: usize,
) -> c_int {
    with_handle(robot, "robot", |r| {
        let (nd, nc) = (r.robot.n_dof(), r.robot.n_cables());
        let (q, v) = unsafe { (input(q, n_q, nd, "q")?, input(q_dot, n_q_dot, nd, "q_dot")?) };
        let f = unsafe { input(tensions, n_tensions, nc, "tensions")? };
        finite_scalar(base_torque, "base_torque")?;
        check_output(q_ddot, n_q_ddot, nd, "q_ddot")?;
        let a = r.robot.forward_dynamics(&mut r.data, q, v, f, base_torque)?;
        unsafe { write_output(q_ddot, &a) };
        Ok(())
    })
}

/// The rest pose (n_joints joint angles, no tension, the base at rest) into `alpha`.
/// Allocates: yes. Real-time: no.
#[no_mangle]
pub unsafe extern "C" fn xj_spatial_robot_rest_pose(robot: *mut XjSpatialRobot, alpha: *mut f64, n_alpha: usize) -> c_int {
    with_handle(robot, "robot", |r| {
        check_output(alpha, n_alpha, r.robot.n_joints(), "alpha")?;
        let rest = r.robot.relative_equilibrium(0.0, 0.0, None)?;
        unsafe { write_output(alpha, &rest.alpha) };
        Ok(())
    })
}

/// One RK4 step of `h` [s] of the rigid-cable plant under constant tensions and base torque:
/// (q, q_dot) (n_dof each) are advanced in place (the step of `simulate_spatial` on its default
/// plant: rigid cables, no motor friction).
/// Allocates: yes. Real-time: no.
#[no_mangle]
pub unsafe extern "C" fn xj_spatial_robot_rk4_step(
    robot: *mut XjSpatialRobot,
    q: *mut f64,
    n_q: usize,
    q_dot: *mut f64,
    n_q_dot: usize,
    tensions: *const f64,
    n_tensions: usize,
    base_torque: f64,
    h: f64,
) -> c_int {
    with_handle(robot, "robot", |r| {
        let (nd, nc) = (r.robot.n_dof(), r.robot.n_cables());
        check_output(q, n_q, nd, "q")?;
        check_output(q_dot, n_q_dot, nd, "q_dot")?;
        let f = unsafe { input(tensions, n_tensions, nc, "tensions")? };
        finite_scalar(base_torque, "base_torque")?;
        finite_scalar(h, "h")?;
        if h <= 0.0 {
            return Err(Fault::Invalid("h", "must be a step > 0"));
        }
        // SAFETY: checked for NULL and length above; the caller's buffers, not aliased by `f`
        let (qs, vs) = unsafe { (std::slice::from_raw_parts_mut(q, nd), std::slice::from_raw_parts_mut(q_dot, nd)) };
        crate::finite(qs, "q")?;
        crate::finite(vs, "q_dot")?;
        xjoint::sim::spatial::rk4_step(&r.robot, &mut r.data, qs, vs, f, base_torque, h)?;
        Ok(())
    })
}

/// A task controller of a spatial robot (opaque).
pub struct XjSpatialController {
    controller: SpatialTaskController,
    tensions: Vec<f64>,
    slot: ErrorSlot,
}

impl Handle for XjSpatialController {
    fn slot(&mut self) -> &mut ErrorSlot {
        &mut self.slot
    }
}

/// A task controller of `robot` into `*out`: `law` "pctc" or "task-ctc"; `outputs` the
/// controlled coordinates separated by commas among x, y, z, psi, xl, yl, zl (n_cables of them
/// with a base, n_cables - 1 without); PID gains K_p = 3 omega^2, K_d = 3 omega, K_i = omega^3;
/// tensions in [f_min, f_max] (f_max infinite: no upper limit).
/// Allocates: yes. Real-time: no.
#[no_mangle]
pub unsafe extern "C" fn xj_spatial_controller_new(
    robot: *const XjSpatialRobot,
    law: *const c_char,
    outputs: *const c_char,
    omega: f64,
    f_min: f64,
    f_max: f64,
    out: *mut *mut XjSpatialController,
) -> c_int {
    unsafe {
        make_handle(out, || {
            if robot.is_null() {
                return Err(Fault::Null("robot"));
            }
            crate::check_live(robot, "robot")?;
            // SAFETY: a live spatial robot handle made by this library
            let robot = &(*robot).robot;
            let law = match text(law, "law")? {
                "pctc" => TaskLaw::Pctc,
                "task-ctc" => TaskLaw::Ctc,
                _ => return Err(Fault::Invalid("law", "use \"pctc\" or \"task-ctc\"")),
            };
            let outputs: Vec<SpatialOutput> =
                text(outputs, "outputs")?.split(',').map(SpatialOutput::parse).collect::<xjoint::Result<_>>()?;
            finite_scalar(omega, "omega")?;
            finite_scalar(f_min, "f_min")?;
            if f_max.is_nan() {
                return Err(Fault::Invalid("f_max", "must be a number (infinity: no upper limit)"));
            }
            let m = outputs.len();
            let gains = Gains::from_omega(omega, m);
            let limits = TensionLimits { f_min, f_max: if f_max.is_infinite() { None } else { Some(f_max) } };
            let controller = SpatialTaskController::new(robot, law, &outputs, gains, limits)?;
            Ok(XjSpatialController { tensions: vec![0.0; robot.n_cables()], controller, slot: ErrorSlot::new() })
        })
    }
}

/// Frees a spatial controller (NULL: nothing to do).
/// Allocates: no (frees). Real-time: no.
#[no_mangle]
pub unsafe extern "C" fn xj_spatial_controller_free(controller: *mut XjSpatialController) -> c_int {
    unsafe { free_handle(controller) }
}

/// The last error message of this handle (NUL-terminated, truncated to `cap` bytes).
/// Allocates: no. Real-time: yes.
#[no_mangle]
pub unsafe extern "C" fn xj_spatial_controller_last_error(controller: *mut XjSpatialController, buf: *mut c_char, cap: usize) -> c_int {
    unsafe { copy_last_error(controller, buf, cap) }
}

/// One control period of `dt` [s] at the measured (q, q_dot) (n_dof each) for the reference
/// (r_q, r_q_dot, r_q_ddot) of the outputs (m each): the tensions (n_cables) [N] into `tensions`
/// and the base torque [N m] into `*base_torque`.
/// Allocates: yes. Real-time: no.
#[no_mangle]
pub unsafe extern "C" fn xj_spatial_controller_step(
    controller: *mut XjSpatialController,
    q: *const f64,
    n_q: usize,
    q_dot: *const f64,
    n_q_dot: usize,
    r_q: *const f64,
    r_q_dot: *const f64,
    r_q_ddot: *const f64,
    m: usize,
    dt: f64,
    tensions: *mut f64,
    n_tensions: usize,
    base_torque: *mut f64,
) -> c_int {
    with_handle(controller, "controller", |c| {
        let nd = c.controller.robot().n_dof();
        let nm = c.controller.outputs().len();
        let (q, v) = unsafe { (input(q, n_q, nd, "q")?, input(q_dot, n_q_dot, nd, "q_dot")?) };
        let (rq, rv, ra) = unsafe { (input(r_q, m, nm, "r_q")?, input(r_q_dot, m, nm, "r_q_dot")?, input(r_q_ddot, m, nm, "r_q_ddot")?) };
        check_output(tensions, n_tensions, c.tensions.len(), "tensions")?;
        if base_torque.is_null() {
            return Err(Fault::Null("base_torque"));
        }
        finite_scalar(dt, "dt")?;
        c.controller.step(q, v, &Reference { q: rq, q_dot: rv, q_ddot: ra, force: None }, dt)?;
        c.tensions.copy_from_slice(c.controller.tensions());
        unsafe {
            write_output(tensions, &c.tensions);
            write_scalar(base_torque, c.controller.base_torque(), "base_torque")
        }
    })
}

/// The controlled coordinates' values (m) at (q, q_dot) into `values`.
/// Allocates: yes. Real-time: no.
#[no_mangle]
pub unsafe extern "C" fn xj_spatial_controller_task_values(
    controller: *mut XjSpatialController,
    q: *const f64,
    n_q: usize,
    q_dot: *const f64,
    n_q_dot: usize,
    values: *mut f64,
    n_values: usize,
) -> c_int {
    with_handle(controller, "controller", |c| {
        let nd = c.controller.robot().n_dof();
        let (q, v) = unsafe { (input(q, n_q, nd, "q")?, input(q_dot, n_q_dot, nd, "q_dot")?) };
        check_output(values, n_values, c.controller.outputs().len(), "values")?;
        let (y, _) = c.controller.task_values(q, v)?;
        unsafe { write_output(values, y) };
        Ok(())
    })
}
