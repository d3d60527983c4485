//! xj_time_optimal: the same plan as the core's `Robot::time_optimal` on the same path, bit
//! for bit (the Python API's too, which calls the same function), and bad inputs refused by
//! name.

use std::ffi::CString;

use xjoint::plan::{JointPath, PathLimits};
use xjoint_c::*;

const OK: i32 = XjStatus::XJ_OK as i32;

fn last_error() -> String {
    let mut msg = [0 as std::ffi::c_char; 512];
    assert_eq!(unsafe { xj_last_error(msg.as_mut_ptr(), 512) }, OK);
    unsafe { std::ffi::CStr::from_ptr(msg.as_ptr()) }.to_str().unwrap().to_string()
}

#[test]
fn the_abi_plans_what_the_core_plans_and_names_bad_inputs() {
    let name = CString::new("3x-fully-actuated").unwrap();
    let mut r = std::ptr::null_mut();
    assert_eq!(unsafe { xj_robot_from_preset(name.as_ptr(), &mut r) }, OK);
    let waypoints = [0.0, 0.0, 0.0, 0.3, -0.2, 0.1, -0.1, 0.25, -0.2];
    let (t_min, t_max, grid) = ([2.0; 4], [60.0; 4], 300usize);
    let (mut duration, mut t, mut s_dot, mut tensions, mut q) =
        (0.0, vec![0.0; grid], vec![0.0; grid], vec![0.0; grid * 4], vec![0.0; grid * 3]);
    let call = |wp: &[f64],
                grid: usize,
                t_max: &[f64],
                vel: &[f64],
                duration: &mut f64,
                t: &mut [f64],
                s_dot: &mut [f64],
                tensions: &mut [f64],
                q: &mut [f64]| unsafe {
        xj_time_optimal(
            r,
            wp.as_ptr(),
            wp.len(),
            std::ptr::null(),
            0,
            grid,
            t_min.as_ptr(),
            4,
            t_max.as_ptr(),
            t_max.len(),
            if vel.is_empty() { std::ptr::null() } else { vel.as_ptr() },
            vel.len(),
            std::ptr::null(),
            0,
            duration,
            t.as_mut_ptr(),
            t.len(),
            s_dot.as_mut_ptr(),
            s_dot.len(),
            tensions.as_mut_ptr(),
            tensions.len(),
            q.as_mut_ptr(),
            q.len(),
        )
    };
    assert_eq!(call(&waypoints, grid, &t_max, &[], &mut duration, &mut t, &mut s_dot, &mut tensions, &mut q), OK, "{}", last_error());
    // the core on the same path
    let robot = xjoint::presets::load("3x-fully-actuated").unwrap();
    let s: Vec<f64> = (0..grid).map(|i| i as f64 / (grid - 1) as f64).collect();
    let path = JointPath::from_waypoints(3, &waypoints, None, &s).unwrap();
    let limits = PathLimits { t_min: t_min.to_vec(), t_max: t_max.to_vec(), joint_velocity: None, motor_speed: None };
    let plan = robot.time_optimal(&path, &limits).unwrap();
    assert_eq!(duration.to_bits(), plan.duration.to_bits());
    assert_eq!((t.clone(), s_dot.clone(), tensions.clone(), q.clone()), (plan.t, plan.s_dot, plan.tensions, plan.q));
    assert!(duration > 0.0 && tensions.iter().all(|f| (2.0..=60.0).contains(f)));
    // a joint-rate limit only slows it
    let mut slower = 0.0;
    assert_eq!(call(&waypoints, grid, &t_max, &[1.0, 1.0, 1.0], &mut slower, &mut t, &mut s_dot, &mut tensions, &mut q), OK);
    assert!(slower > duration, "{slower} vs {duration}");
    // refused, by name
    let bad: [(&[f64], usize, &[f64], &str); 5] = [
        (&waypoints[..3], grid, &t_max, "waypoints"),
        (&waypoints[..8], grid, &t_max, "waypoints"),
        (&waypoints, 1, &t_max, "grid"),
        (&waypoints, grid, &t_max[..3], "t_max"),
        (&waypoints, grid, &[2.5; 4], "path"), // no motion within [2, 2.5] N
    ];
    for (wp, g, tm, field) in bad {
        let status = call(wp, g, tm, &[], &mut slower, &mut t, &mut s_dot, &mut tensions, &mut q);
        assert_ne!(status, OK, "{field}");
        assert!(last_error().contains(field), "{field}: {}", last_error());
    }
    // a too-short output, NaN in a waypoint
    let status = call(&waypoints, grid, &t_max, &[], &mut slower, &mut t[..10], &mut s_dot, &mut tensions, &mut q);
    assert_eq!(status, XjStatus::XJ_ERR_SIZE as i32);
    let mut nan = waypoints;
    nan[4] = f64::NAN;
    assert_eq!(call(&nan, grid, &t_max, &[], &mut slower, &mut t, &mut s_dot, &mut tensions, &mut q), XjStatus::XJ_ERR_NON_FINITE as i32);
    unsafe { xj_robot_free(r) };
}
