//! The analyses over a robot and a controller: the tension distribution, the linearised
//! closed loop (differenced, or in closed form for task-space CTC / PCTC) and the stability
//! map over reduced angles: thin entries over the core's functions, with the defaults of the
//! Python API.

use std::ffi::c_int;

use xjoint::analysis::maps::MapOptions;
use xjoint::{Outputs, Reference};

use crate::controller::XjController;
use crate::robot::{robot_ref, XjRobot};
use crate::{check_output, finite_scalar, input, optional_input, with_handle, write_output, Fault, Res};

/// How `xj_distribute_tensions` solves.
#[repr(C)]
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub enum XjTdaMethod {
    /// The closed form when it applies (one row fewer than columns, full rank, a null vector of
    /// one sign: `xjoint::closed_form_applies`), else the QP.
    XJ_TDA_AUTO = 0,
    /// f = A^+ gamma + lambda n_A (seed 000 Eq. 11): one degree of redundancy.
    XJ_TDA_CLOSED_FORM = 1,
    /// The least-norm QP with bounds (any redundancy).
    XJ_TDA_QP = 2,
}

/// A row-major `rows` x `cols` matrix of finite values as a core matrix.
unsafe fn matrix_in(p: *const f64, len: usize, rows: usize, cols: usize, what: &'static str) -> Res<nalgebra::DMatrix<f64>> {
    let v = unsafe { input(p, len, rows * cols, what)? };
    Ok(nalgebra::DMatrix::from_row_slice(rows, cols, v))
}

/// Writes a core matrix row-major into an output of `len` values (checked for rows x cols).
unsafe fn matrix_out(m: &nalgebra::DMatrix<f64>, out: *mut f64, len: usize, what: &'static str) -> Res<()> {
    let (rows, cols) = m.shape();
    check_output(out, len, rows * cols, what)?;
    for i in 0..rows {
        for j in 0..cols {
            // SAFETY: checked for rows * cols values
            unsafe { out.add(i * cols + j).write(m[(i, j)]) };
        }
    }
    Ok(())
}

/// Tensions f with A f = gamma and lower <= f (<= upper) of least norm, as
/// `xjoint.distribute_tensions`: `a` is A (`rows` x `cols` = n_cables, row-major, `n_a` =
/// rows cols values), `gamma` (rows), `lower` (cols) and the optional `upper` ((NULL, 0) or
/// cols) [N]; `saturate` (closed form only) clamps at upper instead of failing; `method` an
/// `XjTdaMethod` code. Writes the tensions into `tensions` (cols), the internal tension along
/// the null vector into `*lambda` (NaN for the QP, which has none; may be NULL) and the cable
/// nearest its lower bound (from 0) into `*min_cable` (may be NULL). Infeasible bounds are
/// XJ_ERR_INFEASIBLE.
/// Allocates: yes. Real-time: no.
#[no_mangle]
pub unsafe extern "C" fn xj_distribute_tensions(
    a: *const f64,
    n_a: usize,
    rows: usize,
    cols: usize,
    gamma: *const f64,
    n_gamma: usize,
    lower: *const f64,
    n_lower: usize,
    upper: *const f64,
    n_upper: usize,
    saturate: i32,
    method: i32,
    tensions: *mut f64,
    n_tensions: usize,
    lambda: *mut f64,
    min_cable: *mut i32,
) -> c_int {
    crate::guard(|| {
        if rows == 0 || cols == 0 {
            return Err(Fault::Invalid("A", "needs at least one row and one column"));
        }
        let a = unsafe { matrix_in(a, n_a, rows, cols, "A")? };
        let gamma = unsafe { input(gamma, n_gamma, rows, "gamma")? };
        let lower = unsafe { input(lower, n_lower, cols, "lower")? };
        let upper = unsafe { optional_input(upper, n_upper, &[cols], "upper")? };
        check_output(tensions, n_tensions, cols, "tensions")?;
        let closed = match method {
            0 => xjoint::closed_form_applies(&a)?,
            1 => true,
            2 => false,
            _ => return Err(Fault::Invalid("method", "not an XjTdaMethod code (0 to 2)")),
        };
        let (f, lam, min) = if closed {
            if rows + 1 != cols {
                return Err(Fault::Invalid("A", "the closed form needs N_c - 1 equations for N_c cables"));
            }
            let policy = if saturate != 0 { xjoint::UpperBound::Saturate } else { xjoint::UpperBound::Fail };
            let mut tda = xjoint::Tda::new(cols);
            let d = tda.solve(&a, gamma, lower, upper, policy)?;
            (d.tensions.as_slice().to_vec(), d.lambda, d.min_cable.map_or(-1, |k| k as i32))
        } else {
            if saturate != 0 {
                return Err(Fault::Invalid("saturate", "only the closed form saturates; the QP enforces the upper bounds"));
            }
            let mut qp = xjoint::QpTda::new(rows, cols, upper.is_some())?;
            let f = qp.solve(&a, gamma, lower, upper)?;
            let min = (0..cols).min_by(|x, y| (f[*x] - lower[*x]).total_cmp(&(f[*y] - lower[*y])));
            (f.as_slice().to_vec(), f64::NAN, min.map_or(-1, |k| k as i32))
        };
        unsafe {
            write_output(tensions, &f);
            if !lambda.is_null() {
                lambda.write(lam);
            }
            if !min_cable.is_null() {
                min_cable.write(min);
            }
        }
        Ok(())
    })
}

/// The continuous-time closed loop of `ctrl` on the plant `robot` (free motion) linearised
/// by central differences of step `eps` (1e-6 in the Python API) around the joint angles
/// `alpha0` (n_joints, at rest) with the controller state `state0` (n_state), the reference
/// `q`, `q_dot`, `q_ddot` (n_reference each), the desired force `f_desired` ((NULL, 0): the
/// table's) and the optional force on the end effector `f_ext` ((NULL, 0), 2 or 3 values), as
/// `xjoint.linearize`: the state matrix A (n_x x n_x, row-major, n_x = 2 n_joints + n_state:
/// the joint angles, their rates, the controller state) into `a` (`n_a` = n_x^2 values). The
/// poles are its eigenvalues. A point that is not an equilibrium of the loop is XJ_ERR_INVALID.
/// Allocates: yes. Real-time: no.
#[no_mangle]
pub unsafe extern "C" fn xj_controller_linearize(
    ctrl: *mut XjController,
    robot: *const XjRobot,
    alpha0: *const f64,
    n_alpha0: usize,
    state0: *const f64,
    n_state0: usize,
    q: *const f64,
    q_dot: *const f64,
    q_ddot: *const f64,
    n_reference: usize,
    f_desired: *const f64,
    n_f_desired: usize,
    f_ext: *const f64,
    n_f_ext: usize,
    eps: f64,
    a: *mut f64,
    n_a: usize,
) -> c_int {
    with_handle(ctrl, "ctrl", |c| {
        let robot = unsafe { robot_ref(robot)? };
        let (n, m, ns) = (robot.n_joints(), c.reference_dim, c.ctrl.n_state());
        let alpha0 = unsafe { input(alpha0, n_alpha0, n, "alpha0")? };
        let state0 = unsafe { input(state0, n_state0, ns, "state0")? };
        let q = unsafe { input(q, n_reference, m, "q")? };
        let qd = unsafe { input(q_dot, n_reference, m, "q_dot")? };
        let qdd = unsafe { input(q_ddot, n_reference, m, "q_ddot")? };
        let fd = if c.force_dim == 0 && n_f_desired == 0 {
            None
        } else {
            unsafe { optional_input(f_desired, n_f_desired, &[c.force_dim], "f_desired")? }
        };
        let fe = unsafe { optional_input(f_ext, n_f_ext, &[2, 3], "f_ext")? };
        finite_scalar(eps, "eps")?;
        if eps <= 0.0 {
            return Err(Fault::Invalid("eps", "must be > 0"));
        }
        let nx = 2 * n + ns;
        check_output(a, n_a, nx * nx, "a")?;
        let table = c.f_desired.clone();
        let force = match fd {
            Some(f) => Some(f),
            None if c.force_dim > 0 && !table.is_empty() => Some(table.as_slice()),
            None => None,
        };
        let r = Reference { q, q_dot: qd, q_ddot: qdd, force };
        let ss = xjoint::analysis::linearize_state_space(
            robot,
            c.ctrl.as_mut(),
            alpha0,
            state0,
            &r,
            fe,
            xjoint::analysis::Contact::Free,
            eps,
            None,
        )?;
        unsafe { matrix_out(&ss.a, a, n_a, "a") }
    })
}

/// The closed-form state matrix of a task-space CTC or PCTC (`ctrl`) on `robot` at a model
/// equilibrium: the joint angles `alpha0` (n_joints) and its tensions `tensions0` (n_cables)
/// (seed 001 Eqs. 20-25, 33-36; what the stability maps use; `xjoint.linearize(...,
/// closed_form=True)`), into `a` (n_x x n_x row-major, n_x = 2 n_joints + n_state).
/// Allocates: yes. Real-time: no.
#[no_mangle]
pub unsafe extern "C" fn xj_controller_linearize_closed_form(
    ctrl: *mut XjController,
    robot: *const XjRobot,
    alpha0: *const f64,
    n_alpha0: usize,
    tensions0: *const f64,
    n_tensions0: usize,
    a: *mut f64,
    n_a: usize,
) -> c_int {
    with_handle(ctrl, "ctrl", |c| {
        let robot = unsafe { robot_ref(robot)? };
        let (n, nc) = (robot.n_joints(), robot.n_cables());
        let alpha0 = unsafe { input(alpha0, n_alpha0, n, "alpha0")? };
        let tensions0 = unsafe { input(tensions0, n_tensions0, nc, "tensions0")? };
        let nx = 2 * n + c.ctrl.n_state();
        check_output(a, n_a, nx * nx, "a")?;
        let m = xjoint::analysis::linearize_task_controller(robot, c.ctrl.as_mut(), alpha0, tensions0)?;
        unsafe { matrix_out(&m, a, n_a, "a") }
    })
}

/// The stability map of a motion controller `ctrl` (task-ctc, pctc, admittance) on `robot`
/// over the grid of reduced angles [rad]: `n_axes` axes (one per metamodule), axis k of
/// `axis_lengths[k]` values, all of them one after the other in `axis_values` (`n_values` in
/// all). Equilibria with minimum tension `f_min` [N], `threads` workers (0: every core), the
/// closed-form linearisation (`closed_form` 1, task-space CTC / PCTC) or central differences
/// (0); `structural_zeros` poles at 0 left out (cobot). The grid is row-major, the last axis
/// fastest: `n_points` = the product of the lengths values into `max_real` (NaN where not
/// feasible), `feasible` (1 or 0), `det_jc`, `status` (0 ok, 1 no equilibrium, 2 singular
/// coordinates, 3 controller cannot hold, 4 numerical failure) and n_joints angles per point
/// into `alpha` (`n_alpha` = n_points n_joints). As `xjoint.stability_map`.
/// Allocates: yes. Real-time: no.
#[no_mangle]
pub unsafe extern "C" fn xj_stability_map(
    robot: *const XjRobot,
    ctrl: *mut XjController,
    axis_values: *const f64,
    n_values: usize,
    axis_lengths: *const usize,
    n_axes: usize,
    f_min: f64,
    threads: usize,
    closed_form: i32,
    structural_zeros: usize,
    max_real: *mut f64,
    feasible: *mut u8,
    det_jc: *mut f64,
    status: *mut u8,
    n_points: usize,
    alpha: *mut f64,
    n_alpha: usize,
) -> c_int {
    with_handle(ctrl, "ctrl", |c| {
        let robot = unsafe { robot_ref(robot)? };
        if axis_lengths.is_null() {
            return Err(Fault::Null("axis_lengths"));
        }
        if n_axes == 0 {
            return Err(Fault::Invalid("axis_lengths", "needs at least one axis"));
        }
        // SAFETY: n_axes values at axis_lengths
        let lengths = unsafe { std::slice::from_raw_parts(axis_lengths, n_axes) };
        let total: usize = lengths.iter().sum();
        let values = unsafe { input(axis_values, n_values, total, "axis_values")? };
        finite_scalar(f_min, "f_min")?;
        let mut axes = Vec::with_capacity(n_axes);
        let mut at = 0;
        for &len in lengths {
            axes.push(values[at..at + len].to_vec());
            at += len;
        }
        let points = lengths.iter().try_fold(1usize, |p, &l| p.checked_mul(l)).ok_or(Fault::Invalid("axis_lengths", "too many points"))?;
        let n = robot.n_joints();
        check_output(max_real, n_points, points, "max_real")?;
        check_output(feasible, n_points, points, "feasible")?;
        check_output(det_jc, n_points, points, "det_jc")?;
        check_output(status, n_points, points, "status")?;
        check_output(alpha, n_alpha, points * n, "alpha")?;
        if c.outputs.is_empty() {
            return Err(Fault::Invalid("ctrl", "a map over reduced angles is for motion controllers in task space, not joint-ctc"));
        }
        if c.force_dim > 0 {
            return Err(Fault::Invalid("ctrl", "a map over reduced angles is for motion controllers in free motion, not force control"));
        }
        let outputs = Outputs::parse(&c.outputs)?;
        let options = MapOptions { f_min, threads, structural_zeros, closed_form: closed_form != 0, interrupt: None, ..Default::default() };
        let map = xjoint::analysis::reduced_angle_map(robot, c.ctrl.as_ref(), outputs, &axes, &options)?;
        let flags: Vec<u8> = map.feasible.iter().map(|f| *f as u8).collect();
        let codes: Vec<u8> = map.status.iter().map(|s| *s as u8).collect();
        unsafe {
            write_output(max_real, &map.max_real);
            write_output(feasible, &flags);
            write_output(det_jc, &map.det_jc);
            write_output(status, &codes);
            write_output(alpha, &map.alpha);
        }
        Ok(())
    })
}
