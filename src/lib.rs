//! uav-isac: Age-of-Information minimisation in UAV-enabled integrated sensing and
//! communication (ISAC) systems.
//!
//! The layout mirrors the paper: [`physics`] is Section II (geometry, channel, radar, Kalman
//! filter, AoI, scenario), [`beamforming`] is the post-processing of Section III-C, [`env`] is
//! the MDP of Section III-B, [`baselines`] the compared schemes of Section IV-A, [`eval`] the
//! evaluation protocol. Modelling choices where the paper is silent are in docs/MODEL.md.

pub mod agents;
pub mod baselines;
pub mod beamforming;
pub mod bench;
pub mod docs;
pub mod env;
pub mod error;
pub mod eval;
pub mod figures;
pub mod io;
pub mod learn_bench;
pub mod nn;
pub mod params;
pub mod physics;
pub mod schemes;
pub mod stats;
pub mod sweep;
pub mod trace;
pub mod yaml;

pub use error::{Error, Result};
pub use params::SystemParams;
