//! The time-optimal parameterisation end to end: an analytic double integrator, and the 3-X
//! robot (seed 003) checked by its own forward dynamics.

use super::lp2::{normalise, Row};
use super::topp::{reachability, Failure, Stage};
use super::{JointPath, PathLimits};
use crate::model::presets;

/// A unit double integrator q'' = tau on q(s) = s, s in [0, 1], with |tau| <= a_max: one stage
/// row pair per grid point (u <= a_max, -u <= a_max) and the velocity bound x <= v^2.
fn double_integrator(np: usize, a_max: f64, v_max: f64) -> (Vec<f64>, Vec<Row>, Vec<Stage>) {
    let s: Vec<f64> = (0..np).map(|i| i as f64 / (np - 1) as f64).collect();
    let mut rows = Vec::new();
    let mut stages = Vec::new();
    for _ in 0..np {
        let start = rows.len();
        rows.push(normalise([1.0, 0.0, a_max]));
        rows.push(normalise([-1.0, 0.0, a_max]));
        stages.push(Stage { rows: start..rows.len(), x_max: v_max * v_max });
    }
    (s, rows, stages)
}

fn duration(s: &[f64], x: &[f64]) -> f64 {
    (0..s.len() - 1).map(|i| 2.0 * (s[i + 1] - s[i]) / (x[i].sqrt() + x[i + 1].sqrt())).sum()
}

#[test]
fn a_double_integrator_gets_bang_bang_and_the_trapezoid() {
    // bang-bang: accelerate to the middle and brake, T = 2 sqrt(L / a_max)
    let (s, rows, stages) = double_integrator(1001, 4.0, 1e4);
    let (x, u) = reachability(&s, &rows, &stages).unwrap();
    let exact = 2.0 * (1.0 / 4.0_f64).sqrt();
    let t = duration(&s, &x);
    assert!((t - exact).abs() < 2e-3 * exact, "bang-bang: {t} s vs {exact} s");
    assert!(u[..480].iter().all(|u| (u - 4.0).abs() < 1e-9) && u[520..1000].iter().all(|u| (u + 4.0).abs() < 1e-9));
    // with a speed limit: the trapezoid, T = L / v + v / a_max
    let (s, rows, stages) = double_integrator(1001, 4.0, 1.0);
    let (x, _) = reachability(&s, &rows, &stages).unwrap();
    let exact = 1.0 / 1.0 + 1.0 / 4.0;
    let t = duration(&s, &x);
    assert!((t - exact).abs() < 2e-3 * exact, "trapezoid: {t} s vs {exact} s");
    assert!(x.iter().all(|x| *x <= 1.0 + 1e-12));
    // no force at all: the path cannot be run (the end stage holds, but nothing moves)
    let (s, rows, stages) = double_integrator(11, 0.0, 1.0);
    let (x, _) = reachability(&s, &rows, &stages).unwrap();
    assert!(x.iter().all(|x| *x == 0.0));
    // a point where no u is admissible: -u <= -1 and u <= -2
    let (s, mut rows, stages) = double_integrator(11, 1.0, 1.0);
    rows[2 * 5] = normalise([1.0, 0.0, -2.0]);
    assert_eq!(reachability(&s, &rows, &stages), Err(Failure::Empty(5)));
}

fn grid(np: usize) -> Vec<f64> {
    (0..np).map(|i| i as f64 / (np - 1) as f64).collect()
}

fn limits(t_max: f64) -> PathLimits {
    PathLimits { t_min: vec![2.0; 4], t_max: vec![t_max; 4], joint_velocity: None, motor_speed: None }
}

#[test]
fn the_3x_robot_follows_its_path_with_tensions_within_bounds() {
    let robot = presets::load("3x-fully-actuated").unwrap();
    let waypoints = [0.0, 0.0, 0.0, 0.25, -0.15, 0.2, 0.1, 0.3, -0.2];
    let path = JointPath::from_waypoints(3, &waypoints, None, &grid(400)).unwrap();
    let plan = robot.time_optimal(&path, &limits(60.0)).unwrap();
    assert!(plan.duration > 0.01 && plan.duration < 10.0, "{}", plan.duration);
    assert_eq!((plan.s_dot[0], plan.s_dot[399]), (0.0, 0.0));
    let mut at_max = 0;
    for i in 0..400 {
        let t = &plan.tensions[4 * i..4 * i + 4];
        assert!(t.iter().all(|t| (2.0..=60.0).contains(t)), "point {i}: {t:?}");
        at_max += usize::from(t.iter().any(|t| *t > 60.0 - 1e-6));
        // the robot's forward dynamics under these tensions gives the path's acceleration
        let (q, qd, qdd) = (&plan.q[3 * i..3 * i + 3], &plan.q_dot[3 * i..3 * i + 3], &plan.q_ddot[3 * i..3 * i + 3]);
        let a = robot.forward_dynamics(q, qd, t, None).unwrap();
        for k in 0..3 {
            assert!((a[k] - qdd[k]).abs() < 1e-6 * (1.0 + qdd[k].abs()), "point {i} joint {k}: {} vs {}", a[k], qdd[k]);
        }
    }
    // time-optimal: most of the way some cable is at its upper bound
    assert!(at_max > 300, "{at_max} of 400 points with a cable at t_max");
    // times increase; the time stamps integrate s_dot
    assert!(plan.t.windows(2).all(|w| w[1] > w[0]));
    assert!((plan.t[399] - plan.duration).abs() == 0.0);
    // a higher t_max is faster
    let faster = robot.time_optimal(&path, &limits(120.0)).unwrap();
    assert!(faster.duration < 0.8 * plan.duration, "{} vs {}", faster.duration, plan.duration);
}

#[test]
fn velocity_limits_hold_on_the_path() {
    let robot = presets::load("3x-fully-actuated").unwrap();
    let path = JointPath::from_waypoints(3, &[0.0, 0.0, 0.0, 0.3, -0.2, 0.25], None, &grid(300)).unwrap();
    let free = robot.time_optimal(&path, &limits(60.0)).unwrap();
    let peak = free.q_dot.iter().fold(0.0_f64, |a, b| a.max(b.abs()));
    let mut lim = limits(60.0);
    lim.joint_velocity = Some(vec![0.5 * peak; 3]);
    let slow = robot.time_optimal(&path, &lim).unwrap();
    assert!(slow.q_dot.iter().all(|v| v.abs() <= 0.5 * peak * (1.0 + 1e-9)));
    assert!(slow.duration > free.duration * 1.2);
    // motor speeds: theta_dot = (R / r_d) Z^T q_dot
    let mut lim = limits(60.0);
    lim.motor_speed = Some(vec![20.0; 4]);
    let slow = robot.time_optimal(&path, &lim).unwrap();
    for i in 0..300 {
        let mut data = robot.create_data();
        robot.evaluate(&mut data, &slow.q[3 * i..3 * i + 3], &[0.0; 3]).unwrap();
        for j in 0..4 {
            let rate: f64 = (0..3).map(|k| data.z[(k, j)] * slow.q_dot[3 * i + k]).sum::<f64>() * robot.gear_ratio() / robot.drum_radius();
            assert!(rate.abs() <= 20.0 * (1.0 + 1e-9), "point {i} motor {j}: {rate} rad/s");
        }
    }
}

#[test]
fn infeasible_paths_and_bad_inputs_are_named() {
    let robot = presets::load("3x-fully-actuated").unwrap();
    // 5 N cannot hold the robot bent against its springs
    let path = JointPath::from_waypoints(3, &[0.0, 0.0, 0.0, 0.5, 0.5, 0.5], None, &grid(101)).unwrap();
    let err = robot.time_optimal(&path, &limits(5.0)).unwrap_err();
    assert_eq!(err.field(), "path");
    let reason = err.reason();
    assert!(reason.contains("even at rest at grid points") && reason.contains("tension facet") && reason.contains("at t_max"), "{reason}");
    // the first points (near the straight rest) can be held, the last not
    assert!(reason.contains("-100 (s = 0.") && !reason.contains("points 0-"), "{reason}");
    // beyond the joint limit
    let far = JointPath::from_waypoints(3, &[0.0, 0.0, 0.0, 0.1, 3.0, 0.0], None, &grid(11)).unwrap();
    let err = robot.time_optimal(&far, &limits(60.0)).unwrap_err();
    assert!(err.reason().starts_with("joint 1 reaches"), "{err}");
    // limits
    let mut bad = limits(60.0);
    bad.t_max[2] = 1.0;
    assert_eq!(robot.time_optimal(&path, &bad).unwrap_err().field(), "t_max[2]");
    bad = limits(60.0);
    bad.joint_velocity = Some(vec![1.0, 0.0, 1.0]);
    assert_eq!(robot.time_optimal(&path, &bad).unwrap_err().field(), "velocity_limit[1]");
    // a path of another robot's size, an unsorted grid
    assert_eq!(
        robot.time_optimal(&JointPath::from_waypoints(2, &[0.0; 4], None, &grid(5)).unwrap(), &limits(60.0)).unwrap_err().field(),
        "path"
    );
    assert_eq!(JointPath::new(1, vec![0.0, 1.0, 0.5], vec![0.0; 3], vec![0.0; 3], vec![0.0; 3]).unwrap_err().field(), "path.s[2]");
    // viscous joint friction is linear in s_dot
    let damped = robot.replace(&[("f_v", crate::ParameterValue::Number(0.01))]).unwrap();
    assert_eq!(damped.time_optimal(&path, &limits(60.0)).unwrap_err().field(), "friction.f_v");
    // no f_max on the robot and none given
    assert_eq!(PathLimits::of_robot(&robot).unwrap_err().field(), "t_max");
}

#[test]
fn random_paths_give_a_checked_plan_or_a_named_error() {
    use rand::rngs::StdRng;
    use rand::{Rng, SeedableRng};
    let robot = presets::load("3x-fully-actuated").unwrap();
    let mut rng = StdRng::seed_from_u64(30);
    let (mut solved, mut refused) = (0, 0);
    for case in 0..40 {
        let k = rng.random_range(2..6);
        let waypoints: Vec<f64> = (0..3 * k).map(|_| rng.random_range(-1.0..1.0)).collect();
        let np = rng.random_range(2..200);
        let Ok(path) = JointPath::from_waypoints(3, &waypoints, None, &grid(np)) else { panic!("case {case}: the spline") };
        let mut lim = limits(rng.random_range(4.0..100.0));
        if case % 3 == 0 {
            lim.joint_velocity = Some(vec![rng.random_range(0.1..5.0); 3]);
        }
        match robot.time_optimal(&path, &lim) {
            Ok(plan) => {
                solved += 1;
                assert!(plan.duration.is_finite() && plan.duration > 0.0, "case {case}");
                let all = [&plan.s_dot, &plan.s_ddot, &plan.t, &plan.tensions, &plan.q_dot, &plan.q_ddot];
                assert!(all.iter().all(|v| v.iter().all(|x| x.is_finite())), "case {case}: a non-finite value");
                assert!(plan.tensions.iter().all(|t| (2.0..=lim.t_max[0]).contains(t)), "case {case}");
            }
            Err(e) => {
                refused += 1;
                assert_eq!(e.field(), "path", "case {case}: {e}");
                assert!(e.reason().contains("grid point"), "case {case}: {e}");
            }
        }
    }
    assert!(solved > 5 && refused > 5, "{solved} solved, {refused} refused");
}
