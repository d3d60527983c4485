//! The model: a robot description (`spec`, TOML) compiled into an immutable,
//! validated [`Robot`] (`robot`, `presets`), and its evaluation into a
//! reusable [`Data`] (the model/data split of Pinocchio and MuJoCo).
//!
//! - `spec`: the file format (serde), unknown keys rejected;
//! - `parameters`: every resolved parameter of a robot, defaults applied ([`Robot::parameters`]);
//! - `robot`: validation with field-naming messages, the immutable model;
//! - `presets`: the papers' robots (compiled in from `robots/*.toml`) and generated chains;
//! - `replace`: a modified copy of a robot ([`Robot::replace`]), validated again;
//! - `routing`: generated cable routings (side-routed, hybrid, strut-routed) and metamodule splits;
//! - `joint`: the geometry of one X-joint with exact first and second derivatives;
//! - `cables`: routing words -> segments over pulleys (seed 003 Eqs. 3-6), lengths, motor angles;
//! - `pulleys`: which pulleys a taut cable touches, and its length and Z when it leaves some (the "taut" contact model);
//! - `capstan`: capstan friction of the cables on their pulleys, the effective transmission Z_mu;
//! - `kinematics`: end-effector pose and Jacobian (of the coordinates [`Outputs`] selects), drawing points;
//! - `data`: the buffers an evaluation writes ([`Data`]);
//! - `evaluate`: [`Robot::evaluate`], frames, J, J_dot alpha_dot, Z, M and d in O(n^2);
//! - `dynamics`: forward and inverse dynamics, energies;
//! - `statics`: potential and exact stiffness, rest pose, metamodules, equilibrium with minimum tension;
//! - `friction`: the joint viscous and motor dry friction laws;
//! - `wrench`: the end-effector force f_q, checked once;
//! - `contact`: obstacles, the bodies as capsules, distances, contact points and Jacobians, the contact law, statics on supports;
//! - `spatial`: spatial robots ([`SpatialRobot`]: joint planes, a revolute base, tendons around the axis) in 3D.

pub mod cables;
pub mod capstan;
pub mod contact;
pub mod data;
pub mod dynamics;
mod evaluate;
pub mod friction;
pub mod joint;
pub mod kinematics;
pub mod parameters;
pub mod presets;
pub mod pulleys;
pub mod replace;
pub mod robot;
pub mod routing;
pub mod spatial;
pub mod spec;
pub mod statics;
pub mod wrench;

pub use cables::{Segment, Side};
pub use capstan::Sliding;
pub use data::Data;
pub(crate) use evaluate::joint_count;
pub use joint::{alpha_from_encoder, JointGeometry, D2};
pub use kinematics::Outputs;
pub use parameters::Parameters;
pub use pulleys::{CableContact, CablePath, PulleyContact};
pub use replace::{ParameterValue, REPLACEABLE};
pub use robot::{Cable, Elasticity, InertiaModel, Robot, MAX_CABLES, MAX_JOINTS};
pub use routing::{metamodule_splits, routing_cables, RoutingStrategy};
pub use spatial::{BaseJoint, RelativeEquilibrium, SpatialData, SpatialRobot, Tendon};
pub use spec::RobotSpec;
pub use statics::{Equilibrium, EquilibriumOptions, Metamodules, OverLimit, RestPose, Target};
pub use wrench::Wrench;
