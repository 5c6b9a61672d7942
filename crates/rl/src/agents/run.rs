//! A training run on the ISAC environment: its [`RunConfig`] resolved and checked, then the
//! environment and the agent built from it and trained.

use super::curve::EpisodeRecord;
use super::driver::{Checkpointing, Hooks, Probe, Trained};
use super::run_config::RunConfig;
use super::{AlgoConfig, TrainedAgent};
use crate::error::{Error, Result};

/// A finished run: its curve and its agent.
pub type TrainOutcome = Trained<TrainedAgent>;

/// Builds the [`RunConfig`] of a run (dimensions from the environment).
pub fn run_config(
    learner: AlgoConfig,
    params: uav_isac_sim::SystemParams,
    episodes: usize,
    seed: u64,
) -> Result<RunConfig> {
    learner.validate()?;
    let (obs_dim, act_dim) = learner.dims(&params)?;
    if !(1..=10_000_000).contains(&episodes) {
        return Err(Error::param(
            "episodes",
            episodes,
            "valid range 1..=10000000",
        ));
    }
    Ok(RunConfig {
        seed,
        episodes,
        obs_dim,
        act_dim,
        params,
        learner,
        version: env!("CARGO_PKG_VERSION").to_string(),
    })
}

/// Trains as `cfg` says; `on_episode` sees each finished episode, `probe` each validation
/// point.
pub fn train(
    cfg: &RunConfig,
    on_episode: &mut dyn FnMut(&EpisodeRecord),
    checkpointing: Option<&Checkpointing>,
    probe: Option<&mut Probe>,
) -> Result<TrainOutcome> {
    let steps = cfg.episodes * cfg.params.n_slots;
    let hooks = Hooks {
        on_episode,
        checkpointing,
        probe,
    };
    cfg.learner.train_isac(&cfg.params, steps, cfg.seed, hooks)
}
