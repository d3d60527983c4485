//! The time-optimal path parameterisation (TOPP-RA in the core, `xjoint::plan`): a thin entry
//! with the defaults of `xjoint.time_optimal` in Python, for design tools that rate many paths
//! without Python.

use std::ffi::c_int;

use xjoint::plan::{JointPath, PathLimits};

use crate::robot::XjRobot;
use crate::{check_output, input, optional_input, with_handle, write_output, write_scalar, Fault};

/// An optional output of `len` values: (NULL, 0) to leave it out, else exactly `expected`.
fn optional_output(p: *mut f64, len: usize, expected: usize, what: &'static str) -> Result<bool, Fault> {
    if p.is_null() && len == 0 {
        return Ok(false);
    }
    check_output(p, len, expected, what)?;
    Ok(true)
}

/// The fastest rest-to-rest motion along the joint path through `waypoints` (`k` poses of
/// n_joints angles [rad], row-major, `n_waypoints` = k n_joints values, k >= 2) joined by the
/// natural cubic spline over the `knots` ((NULL, 0): uniform on [0, 1], or k increasing
/// values), sampled at `grid` uniform points over the knots (grid >= 2), as
/// `xjoint.time_optimal`: tensions in [`t_min`, `t_max`] (n_cables values each [N]), the
/// optional joint-rate limits `velocity_limit` ((NULL, 0) or n_joints values [rad/s]) and
/// motor-speed limits `motor_speed_limit` ((NULL, 0) or n_cables values [rad/s]). Writes the
/// duration [s] into `*duration` and, each optional ((NULL, 0) leaves it out), the time stamps
/// into `t` (grid values), ds/dt into `s_dot` (grid), the tensions into `tensions` (grid
/// n_cables, row-major) and the joint angles into `q` (grid n_joints, row-major). An infeasible
/// path is XJ_ERR_INVALID with the grid points and the binding tension facet in the message; a
/// robot that is not fully actuated, or has joint viscous friction, is XJ_ERR_INVALID too.
/// Allocates: yes. Real-time: no.
#[no_mangle]
pub unsafe extern "C" fn xj_time_optimal(
    robot: *mut XjRobot,
    waypoints: *const f64,
    n_waypoints: usize,
    knots: *const f64,
    n_knots: usize,
    grid: usize,
    t_min: *const f64,
    n_t_min: usize,
    t_max: *const f64,
    n_t_max: usize,
    velocity_limit: *const f64,
    n_velocity_limit: usize,
    motor_speed_limit: *const f64,
    n_motor_speed_limit: usize,
    duration: *mut f64,
    t: *mut f64,
    n_t: usize,
    s_dot: *mut f64,
    n_s_dot: usize,
    tensions: *mut f64,
    n_tensions: usize,
    q: *mut f64,
    n_q: usize,
) -> c_int {
    with_handle(robot, "robot", |r| {
        let (n, m) = (r.robot.n_joints(), r.robot.n_cables());
        if n_waypoints < 2 * n || !n_waypoints.is_multiple_of(n) {
            return Err(Fault::Invalid("waypoints", "expected at least two poses of n_joints angles (k n_joints values)"));
        }
        let k = n_waypoints / n;
        let waypoints = unsafe { input(waypoints, n_waypoints, k * n, "waypoints")? };
        let knots = unsafe { optional_input(knots, n_knots, &[k], "knots")? };
        if grid < 2 {
            return Err(Fault::Invalid("grid", "needs at least two points"));
        }
        if grid > 10_000_000 {
            return Err(Fault::Invalid("grid", "at most 10^7 points"));
        }
        let limits = PathLimits {
            t_min: unsafe { input(t_min, n_t_min, m, "t_min")? }.to_vec(),
            t_max: unsafe { input(t_max, n_t_max, m, "t_max")? }.to_vec(),
            joint_velocity: unsafe { optional_input(velocity_limit, n_velocity_limit, &[n], "velocity_limit")? }.map(<[f64]>::to_vec),
            motor_speed: unsafe { optional_input(motor_speed_limit, n_motor_speed_limit, &[m], "motor_speed_limit")? }.map(<[f64]>::to_vec),
        };
        let want = [
            optional_output(t, n_t, grid, "t")?,
            optional_output(s_dot, n_s_dot, grid, "s_dot")?,
            optional_output(tensions, n_tensions, grid * m, "tensions")?,
            optional_output(q, n_q, grid * n, "q")?,
        ];
        if duration.is_null() {
            return Err(Fault::Null("duration"));
        }
        // the grid uniform over the knots' range, as the Python API's
        let (lo, hi) = knots.map_or((0.0, 1.0), |kn| (kn[0], kn[k - 1]));
        let s: Vec<f64> = (0..grid).map(|i| lo + (hi - lo) * i as f64 / (grid - 1) as f64).collect();
        let path = JointPath::from_waypoints(n, waypoints, knots, &s)?;
        let plan = r.robot.time_optimal(&path, &limits)?;
        unsafe {
            write_scalar(duration, plan.duration, "duration")?;
            for (wanted, out, values) in
                [(want[0], t, &plan.t), (want[1], s_dot, &plan.s_dot), (want[2], tensions, &plan.tensions), (want[3], q, &plan.q)]
            {
                if wanted {
                    write_output(out, values);
                }
            }
        }
        Ok(())
    })
}
