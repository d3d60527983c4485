//! Statics: the total potential and its exact Hessian (the stiffness K of
//! seed 001 Eq. 12), the rest pose, metamodules and reduced angles (seed 001
//! Eqs. 3-5), and the equilibrium with minimum tension (seed 001 Eqs. 2, 39,
//! seed 000 Eqs. 29, 52).
//!
//! With constant tensions f and a constant end-effector force f_q, the static
//! residual is a gradient:
//!
//! ```text
//! d(alpha, 0) - Z f - J^T f_q = grad Phi,   Phi = U + sum_j f_j l_j - f_q . q(alpha)
//! ```
//!
//! (Z = -dl/dalpha, J = dq/dalpha), so the stiffness K = d(d - Z f - J^T f_q)/d alpha
//! is the Hessian of Phi, computed exactly: the springs and cables (one joint angle
//! each) give its diagonal in closed form, gravity and the end-effector force its
//! coupling through hyper-dual numbers.

mod equilibrium;
mod metamodules;
mod rest_pose;
mod stiffness;

pub(crate) use equilibrium::EquilibriumSolver;
pub use equilibrium::{Equilibrium, EquilibriumOptions, OverLimit, Target};
pub use metamodules::Metamodules;
pub use rest_pose::RestPose;
pub(crate) use stiffness::{static_residual_through, wrench};
