//! The core's integration tests, one module per area, built as one test binary: every
//! test binary is linked with (thin) LTO, and one link instead of fifteen saves minutes
//! of a fresh `make test`. Run one area with a filter: `cargo test --release --test
//! integration capstan::`. (`tests/no_alloc.rs` stays a binary of its own: it installs
//! a counting global allocator.)

mod support;

mod adaptive_maps;
mod capstan;
mod contact_sim;
mod control;
mod derivatives;
mod feasible_workspace;
mod fuzz;
mod invariants;
mod limits;
mod maps;
mod orientation;
mod pulley_contact;
mod sensors;
mod sim_plant;
mod spatial_control;
mod stability;
mod statics;
mod structure;
mod tension;
mod validation;
