//! Spatial robots (docs/spatial.rst): X-joints bending in planes turned about the chain's
//! axis, an optional revolute base, tendons around the axis, in 3D.
//!
//! A [`SpatialRobot`] is built from the same description as a planar robot plus a
//! `[spatial]` table. It keeps the planar laws where they hold: each joint's X-joint geometry
//! (`joint.rs`), the cables' lengths and Z (`cables.rs`: a tendon around the axis crosses a
//! joint at its in-plane coordinate), the springs, the pivots' friction and the motors'
//! reflected inertia are evaluated by the planar code on the robot's in-plane part; the bodies
//! are laid out and their dynamics summed in 3D here. The planar robots are the special case
//! (every plane 0, no base), which the tests check against the planar evaluation.
//!
//! - `robot`: [`SpatialRobot`], the validation of `[spatial]`;
//! - `evaluate`: [`SpatialData`], the 3D kinematics (link frames, end-effector pose and its
//!   Jacobian), M and d from the bodies, forward dynamics and energies;
//! - `outputs`: the coordinates controllers and statics hold (x, y, z, psi, xl, yl, zl) and their kinematics;
//! - `equilibrium`: the equilibrium with minimum tension at targets, for any redundancy (SQP, Clarabel);
//! - `statics`: the tension-free relative equilibrium under a steady base rotation (the rest
//!   pose at zero rate).

mod equilibrium;
mod evaluate;
mod outputs;
mod robot;
mod statics;

pub use equilibrium::{SpatialEquilibrium, SpatialEquilibriumOptions};
pub use evaluate::SpatialData;
pub(crate) use outputs::OutputKinematics;
pub use outputs::{SpatialOutput, SPATIAL_OUTPUT_NAMES};
pub use robot::{BaseJoint, SpatialRobot, Tendon, SPATIAL_PRESETS};
pub use statics::RelativeEquilibrium;

#[cfg(test)]
mod tests;
