//! xjoint: model, simulate, control and identify tendon-driven manipulators
//! built from stacked X-joints (anti-parallelogram tensegrity joints).
//!
//! The core is pure Rust and allocation-free on its hot paths: a [`Robot`] is
//! an immutable, validated model compiled from a TOML description
//! ([`RobotSpec`]); evaluations write into a reusable [`Data`].
//!
//! ```
//! let robot = xjoint::presets::load("3j3c-prototype").unwrap();
//! let mut data = robot.create_data();
//! robot.evaluate(&mut data, &[0.1, 0.2, -0.3], &[0.0; 3]).unwrap();
//! assert_eq!(data.z.shape(), (3, 3));
//! ```
//!
//! Conventions: SI units and radians; base frame x right, y up; positive
//! alpha bends a joint to the left (-x); Z[i, j] = -d l_j / d alpha_i.

#![warn(missing_docs)]

/// Evaluates `$body` with the constant `$N` equal to the number of joints `$n`
/// when the code is compiled for that size (2, 3, 4 or 6 joints, the presets'),
/// else with `$N = 0`, the general loops (see `model::evaluate::joint_count`). With N
/// known, loops over slices of length N unroll and lose their bounds checks.
macro_rules! with_joint_count {
    ($n:expr, $N:ident => $body:expr) => {
        match $n {
            2 => {
                const $N: usize = 2;
                $body
            }
            3 => {
                const $N: usize = 3;
                $body
            }
            4 => {
                const $N: usize = 4;
                $body
            }
            6 => {
                const $N: usize = 6;
                $body
            }
            _ => {
                const $N: usize = 0;
                $body
            }
        }
    };
}

pub mod analysis;
pub mod control;
pub mod error;
mod interrupt;
mod math;
pub mod model;
pub mod plan;
pub mod scenario;
pub mod sim;

pub use analysis::{Contact, StateSpace};
pub use control::tension::{closed_form_applies, null_vector_of_one_sign, projection, Distribution, Projection, QpTda, Tda, UpperBound};
pub use control::{
    Admittance, ContactSupervisor, Controller, ControllerConfig, ControllerKind, Diagnostics, Gains, JointCtc, JointCtcOptions,
    Measurement, Phfmc, Reference, TaskController, TaskLaw, TensionLimits,
};
pub use error::{Error, Result};
pub use interrupt::Interrupt;
pub use model::{
    alpha_from_encoder, metamodule_splits, presets, routing_cables, Cable, CableContact, CablePath, Data, Elasticity, Equilibrium,
    EquilibriumOptions, InertiaModel, JointGeometry, Metamodules, Outputs, OverLimit, ParameterValue, Parameters, PulleyContact, RestPose,
    Robot, RobotSpec, RoutingStrategy, Segment, Side, Sliding, SpatialData, SpatialRobot, Target, D2, MAX_CABLES, MAX_JOINTS, REPLACEABLE,
};

/// A counting global allocator for the unit tests that check a hot path
/// allocates nothing (the file is shared with the integration tests).
#[cfg(test)]
#[path = "../tests/support/counting_allocator.rs"]
pub(crate) mod allocation_count;
