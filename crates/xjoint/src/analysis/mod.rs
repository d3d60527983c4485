//! Stability analysis of the closed loop, from the controllers' own code:
//!
//! - `linearize`: the continuous-time state-space model (A, B, C, D with named
//!   signals) by central differences of `Controller::output` and
//!   `Controller::state_derivative` and the plant, in free motion, cobot mode
//!   or on a rigid wall ([`Contact`]);
//! - `sampled`: the sampled-data loop over one control period (the
//!   controller's discrete `step`, the plant by RK4 with zero-order hold);
//! - `task_law`: the closed-form linearisation of task CTC / PCTC at an
//!   equilibrium (seed 001 Eqs. 20-25, 33-36), a second implementation the
//!   tests compare with the differenced one, and the deflation of the designed poles;
//! - `poles`: largest real part / modulus of the eigenvalues, the designed
//!   poles of a PID as QR shifts;
//! - `maps`: stability maps over a grid of reduced angles (parallel);
//! - `spatial_maps`: the same for spatial robots, over two outputs' targets or two joint angles (parallel);
//! - `supported`: the closed loop at a supported equilibrium (bodies resting on obstacles),
//!   the active contacts compliant or as holonomic constraints;
//! - `feasible_workspace`: the wrench-feasible (fully actuated) and tension-feasible
//!   (underactuated) workspaces over a grid, with margins, peak tensions and stiffness.

pub mod feasible_workspace;
pub mod linearize;
pub mod maps;
pub mod poles;
pub(crate) mod refine;
pub mod sampled;
pub mod spatial;
pub mod spatial_maps;
pub mod supported;
pub mod task_law;

pub use feasible_workspace::{
    box_vertices, feasible_workspace_map, tension_feasible_map, workspace_kind, wrench_feasible_map, WorkspaceKind, WorkspaceMap,
    WorkspaceOptions,
};
pub use linearize::{linearize, linearize_state_space, Contact, StateSpace};
pub use maps::{reduced_angle_map, MapOptions, PointStatus, StabilityMap};
pub use poles::{max_modulus, max_real_excluding, max_real_part};
pub use sampled::{linearize_discrete, linearize_discrete_state_space};
pub use spatial::{linearize_spatial, linearize_spatial_contact, omega_map, target_map, SpatialLinearization};
pub use spatial_maps::{spatial_stability_map, SpatialGrid, SpatialMapOptions, SpatialPointStatus, SpatialStabilityMap};
pub use supported::{linearize_supported, SupportModel, SupportedLinearization, SupportedOptions};
pub use task_law::{linearize_task_controller, linearize_task_law};
