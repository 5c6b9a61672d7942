//! The workspace's integration tests: the binary and the umbrella crate, one test binary with a
//! module per subject (as ripgrep's tests are), so the whole workspace is linked once rather
//! than once per file. The layers' own tests live beside them in `crates/*/tests`.
//!
//! `tests/extending.rs` stays a binary of its own: it registers a toy learner process-wide,
//! and the sweep and scheme code that these modules exercise iterates over every registered
//! learner.

mod common;

mod agents;
mod animate;
mod cli;
mod docs;
mod env;
mod isa;
mod layout;
mod record;
mod resume;
mod rsac;
mod run_dirs;
mod sweep;
