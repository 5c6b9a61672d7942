//! uav-isac's learning layer, generic over [`uav_isac_sim::env::Env`]: [`nn`] holds the
//! dense networks with their hand-written gradients and optimisers (f32 through gemm, bf16 on
//! AMX tiles), [`agents`] SAC (Algorithm 1) and A2C under one training driver, their
//! checkpoints and their policies on disk.

// Every public item is documented (clippy -D warnings in `make test` makes a missing doc an
// error).
#![warn(missing_docs)]

pub mod agents;
pub mod error;
pub mod nn;

pub use error::{Error, Result};
