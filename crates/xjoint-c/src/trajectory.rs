//! Reference trajectories: point-to-point motions (cycloidal or quintic)
//! chained with pauses, the `[trajectory] moves` of a scenario file.

use std::ffi::{c_char, c_int};

use xjoint::control::trajectory::{Profile, Trajectory};

use crate::{check_output, copy_last_error, finite, free_handle, input, make_handle, with_handle, ErrorSlot, Fault, Handle};

/// A reference trajectory (opaque).
pub struct XjTrajectory {
    pub(crate) trajectory: Trajectory,
    slot: ErrorSlot,
}

impl Handle for XjTrajectory {
    fn slot(&mut self) -> &mut ErrorSlot {
        &mut self.slot
    }
}

/// The time law of a motion.
#[repr(C)]
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub enum XjProfile {
    /// s = tau - sin(2 pi tau) / (2 pi).
    XJ_CYCLOIDAL = 0,
    /// s = 10 tau^3 - 15 tau^4 + 6 tau^5.
    XJ_QUINTIC = 1,
}

/// A trajectory that starts (and stays, until a motion is added) at `start` (`dim` values) into `*out`.
/// Allocates: yes. Real-time: no.
#[no_mangle]
pub unsafe extern "C" fn xj_trajectory_new(start: *const f64, dim: usize, out: *mut *mut XjTrajectory) -> c_int {
    unsafe {
        make_handle(out, || {
            if dim == 0 {
                return Err(Fault::Invalid("dim", "needs at least one coordinate"));
            }
            let s = input(start, dim, dim, "start")?;
            Ok(XjTrajectory { trajectory: Trajectory::new(s)?, slot: ErrorSlot::new() })
        })
    }
}

/// Frees a trajectory (NULL: nothing to do).
/// Allocates: no (frees). Real-time: no.
#[no_mangle]
pub unsafe extern "C" fn xj_trajectory_free(trajectory: *mut XjTrajectory) -> c_int {
    unsafe { free_handle(trajectory) }
}

/// The last error message of this trajectory (NUL-terminated, truncated to `cap` bytes).
/// Allocates: no. Real-time: yes.
#[no_mangle]
pub unsafe extern "C" fn xj_trajectory_last_error(trajectory: *mut XjTrajectory, buf: *mut c_char, cap: usize) -> c_int {
    unsafe { copy_last_error(trajectory, buf, cap) }
}

/// Adds a motion to `target` (dim values) in `duration` [s] with the time law `profile` (an `XjProfile` code).
/// Allocates: yes. Real-time: no.
#[no_mangle]
pub unsafe extern "C" fn xj_trajectory_move_to(
    trajectory: *mut XjTrajectory,
    target: *const f64,
    dim: usize,
    duration: f64,
    profile: i32,
) -> c_int {
    with_handle(trajectory, "trajectory", |t| {
        let target = unsafe { input(target, dim, t.trajectory.dim(), "target")? };
        finite(&[duration], "duration")?;
        let profile = match profile {
            0 => Profile::Cycloidal,
            1 => Profile::Quintic,
            _ => return Err(Fault::Invalid("profile", "not an XjProfile code (0 or 1)")),
        };
        t.trajectory.move_to(target, duration, profile)?;
        Ok(())
    })
}

/// Adds a pause of `duration` [s].
/// Allocates: yes. Real-time: no.
#[no_mangle]
pub unsafe extern "C" fn xj_trajectory_pause(trajectory: *mut XjTrajectory, duration: f64) -> c_int {
    with_handle(trajectory, "trajectory", |t| {
        finite(&[duration], "duration")?;
        t.trajectory.pause(duration)?;
        Ok(())
    })
}

/// The total duration [s] into `*duration`.
/// Allocates: no. Real-time: yes.
#[no_mangle]
pub unsafe extern "C" fn xj_trajectory_duration(trajectory: *mut XjTrajectory, duration: *mut f64) -> c_int {
    with_handle(trajectory, "trajectory", |t| unsafe { crate::write_scalar(duration, t.trajectory.duration(), "duration") })
}

/// Position, velocity and acceleration at time `t` [s] (held outside [0, duration]) into `q`, `q_dot`, `q_ddot` (dim each).
/// Allocates: no. Real-time: yes.
#[no_mangle]
pub unsafe extern "C" fn xj_trajectory_eval(
    trajectory: *mut XjTrajectory,
    t: f64,
    q: *mut f64,
    q_dot: *mut f64,
    q_ddot: *mut f64,
    dim: usize,
) -> c_int {
    with_handle(trajectory, "trajectory", |tr| {
        finite(&[t], "t")?;
        let d = tr.trajectory.dim();
        check_output(q, dim, d, "q")?;
        check_output(q_dot, dim, d, "q_dot")?;
        check_output(q_ddot, dim, d, "q_ddot")?;
        // SAFETY: three distinct outputs of d values each (the caller's contract: no overlap)
        let (q, qd, qdd) = unsafe {
            (std::slice::from_raw_parts_mut(q, d), std::slice::from_raw_parts_mut(q_dot, d), std::slice::from_raw_parts_mut(q_ddot, d))
        };
        tr.trajectory.eval_into(t, q, qd, qdd);
        Ok(())
    })
}
