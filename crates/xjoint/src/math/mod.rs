//! Small dense linear algebra on caller buffers, one routine per file, for the
//! hot paths that must not allocate (a controller step, a simulation step, a
//! stability-map point). nalgebra's decompositions allocate their results, and
//! its generic Cholesky and Schur cost more than the whole computation at these
//! sizes (2 to 26 joints); the tests (`tests.rs`) hold every routine to
//! nalgebra's.
//!
//! - `differences`: Jacobians by central differences (allocating; the linearisations and Newton steps);
//! - `ldlt`: L D L^T (square-root-free Cholesky) factorisation and solve of the
//!   mass matrix and the small SPD systems of the pseudo-inverses;
//! - `elimination`: Gaussian elimination with partial pivoting (determinant, solve);
//! - `qr`: Householder QR (complement bases, least squares);
//! - `singular_values`: one-sided Jacobi singular values (smallest and largest);
//! - `symmetric_eigen`: cyclic Jacobi eigen-decomposition and the dominant left
//!   singular subspace of Z (seed 001 §4.1, the projection P of PCTC and PHFMC);
//! - `eigenvalues`: eigenvalues of a general matrix (balancing, Hessenberg,
//!   Francis double-shift QR with optional shift hints), for the closed-loop poles.

mod differences;
mod eigenvalues;
mod elimination;
mod ldlt;
mod qr;
mod singular_values;
mod symmetric_eigen;
#[cfg(test)]
mod tests;

pub(crate) use differences::central_differences;
pub(crate) use eigenvalues::{eigenvalues_in_place, eigenvalues_with_shifts};
pub(crate) use elimination::{determinant_in_place, solve_in_place};
pub(crate) use ldlt::{ldlt_in_place, ldlt_solve};
pub(crate) use qr::{complement_basis, least_squares_in_place};
pub(crate) use singular_values::singular_value_range;
pub(crate) use symmetric_eigen::DominantSubspace;
