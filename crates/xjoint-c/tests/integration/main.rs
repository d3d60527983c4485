//! The C ABI's integration tests, one module per area, built as one test binary (one
//! LTO link instead of five). `tests/no_alloc.rs` stays a binary of its own: it installs
//! a counting global allocator.

mod equivalence;
mod header;
mod plant;
mod raw_sensors;
mod simulate_equality;
mod spatial_run;
mod time_optimal;
