//! uav-isac's simulator: the system of the paper up to the agent's interface.
//!
//! The layout mirrors the paper: [`params`] holds Table I, [`physics`] is Section II
//! (geometry, channel, radar, Kalman filter, AoI), [`beamforming`] is the post-processing of
//! Section III-C, [`env`] the MDP of Section III-B (with the episode layouts of
//! [`env::scenario`]), [`baselines`] the compared schemes of Section IV-A behind the
//! [`baselines::Policy`] trait, and [`episode`] one evaluation episode of a policy. Modelling
//! choices where the paper is silent are in docs/MODEL.md.

// Every public item is documented (clippy -D warnings in `make test` makes a missing doc an
// error).
#![warn(missing_docs)]

pub mod baselines;
pub mod beamforming;
pub mod bound;
pub mod env;
pub mod episode;
pub mod error;
pub mod io;
pub mod params;
pub mod physics;
pub mod stats;
pub mod yaml;

pub use error::{Error, Result};
pub use params::SystemParams;
