//! The `ashlar` binary and the bench harness, as a user runs them (subprocesses).
//!
//! One test binary per area (modules inside) keeps linking to a few binaries; see the
//! README's "Tests" section.

#[path = "../common/mod.rs"]
mod common;

mod bench_harness;
mod bench_lighting;
mod commands;
