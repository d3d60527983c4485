//! Motion planning along a path: the time-optimal path parameterisation of fully actuated
//! robots (TOPP-RA, Pham & Pham 2018) under cable-tension limits, joint-rate and motor-speed
//! limits and the joint limits. One algorithm per file:
//!
//! - `zonotope.rs`: the generalised forces the cables can exert, Z [t_min, t_max]^m, as
//!   facets {tau : N tau <= h};
//! - `lp2.rs`: linear programmes in two variables (Seidel's incremental algorithm), the
//!   stage problems of TOPP-RA, written by hand for speed;
//! - `spline.rs`: the natural cubic spline through a path's waypoints;
//! - `topp.rs`: the path's constraints per grid point, the backward (controllable sets) and
//!   forward (greedy) passes, times and tensions.
//!
//! ```
//! use xjoint::plan::{JointPath, PathLimits};
//! let robot = xjoint::presets::load("3x-fully-actuated").unwrap();
//! let grid: Vec<f64> = (0..=200).map(|i| i as f64 / 200.0).collect();
//! let path = JointPath::from_waypoints(3, &[0.0, 0.0, 0.0, 0.3, -0.2, 0.25], None, &grid).unwrap();
//! let limits = PathLimits { t_min: vec![2.0; 4], t_max: vec![60.0; 4], joint_velocity: None, motor_speed: None };
//! let plan = robot.time_optimal(&path, &limits).unwrap();
//! assert!(plan.duration > 0.0 && plan.tensions.iter().all(|t| (2.0..=60.0).contains(t)));
//! ```

mod lp2;
mod spline;
mod topp;
mod zonotope;

pub use topp::{JointPath, PathLimits, TimeOptimal};
pub use zonotope::Zonotope;

#[cfg(test)]
mod tests;
