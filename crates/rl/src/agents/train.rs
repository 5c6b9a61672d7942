//! Typed training entry points of the built-in MLP learners (tests and benchmarks call them
//! with their own environments); the registry's [`Algorithm::train`] is the one place each
//! learner is built and handed to the one driver.

use super::a2c::{A2c, A2cAlgorithm, A2cConfig};
use super::algo::Algorithm;
use super::driver::Hooks;
use super::sac::{Sac, SacAlgorithm, SacConfig};
use crate::error::Result;
use uav_isac_sim::env::Env;

pub use super::curve::{CurveColumn, CurveField, EpisodeRecord, UpdateMeans, CURVE_FIELDS};
pub use super::driver::{
    evaluate_returns, train_episode_seed, Checkpointing, Probe, Trained, TRAIN_SEED_BASE,
};

/// Trains SAC for `max_steps` environment steps (Algorithm 1, with the documented options of
/// [`SacConfig`]). `on_episode` sees every finished episode, `probe` every validation point.
/// Same seed → bit-identical agent and records. With `validation.keep_best` the returned
/// agent's actor is the best-validated one.
pub fn train_sac<E: Env + Clone + 'static>(
    env: &mut E,
    cfg: SacConfig,
    max_steps: usize,
    seed: u64,
    on_episode: &mut dyn FnMut(&EpisodeRecord),
    checkpointing: Option<&Checkpointing>,
    probe: Option<&mut Probe>,
) -> Result<Trained<Sac>> {
    let hooks = Hooks {
        on_episode,
        checkpointing,
        probe,
    };
    SacAlgorithm::train(&cfg, env, max_steps, seed, hooks)
}

/// Trains A2C for at least `max_steps` environment steps (whole rollouts of
/// n_steps × n_envs), with `n_envs` clones of `env` stepping in lockstep. Validation (and
/// `probe`) run after the first update at which another `validation.every_episodes` episodes
/// have finished; the validation return is stored in the latest record.
pub fn train_a2c<E: Env + Clone + 'static>(
    env: &E,
    cfg: A2cConfig,
    max_steps: usize,
    seed: u64,
    on_episode: &mut dyn FnMut(&EpisodeRecord),
    checkpointing: Option<&Checkpointing>,
    probe: Option<&mut Probe>,
) -> Result<Trained<A2c>> {
    let hooks = Hooks {
        on_episode,
        checkpointing,
        probe,
    };
    A2cAlgorithm::train(&cfg, env, max_steps, seed, hooks)
}
