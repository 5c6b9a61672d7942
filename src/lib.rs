//! uav-isac: Age-of-Information minimisation in UAV-enabled integrated sensing and
//! communication (ISAC) systems.
//!
//! This crate is the `uav-isac` binary and one door to the three library crates, whose
//! modules it re-exports under one name: the simulator ([`uav_isac_sim`]: [`params`],
//! [`physics`], [`beamforming`], [`env`], [`baselines`], [`episode`]), the learning layer
//! ([`uav_isac_rl`]: [`nn`], [`agents`]) and the experiment layer ([`uav_isac_lab`]:
//! [`schemes`], [`eval`], [`runs`], [`results`], [`sweep`], [`figures`], …).

pub use uav_isac_lab::{
    animate, bench, docs, eval, figures, learn_bench, results, runs, schemes, sweep, trace,
};
pub use uav_isac_rl::{agents, nn};
pub use uav_isac_sim::{
    baselines, beamforming, bound, env, episode, error, io, params, physics, stats, yaml, Error,
    Result, SystemParams,
};
