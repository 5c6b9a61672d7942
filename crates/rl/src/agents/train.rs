//! Training entry points: each algorithm's [`Learner`](super::driver::Learner) handed to the
//! one [`drive`] loop.

use super::a2c::{A2c, A2cConfig};
use super::driver::{drive, Hooks};
use super::off_policy::SacLearner;
use super::on_policy::A2cLearner;
use super::sac::{Sac, SacConfig};
use uav_isac_sim::env::Env;
use uav_isac_sim::error::Result;

pub use super::curve::{CurveColumn, CurveField, EpisodeRecord, UpdateMeans, CURVE_FIELDS};
pub use super::driver::{
    evaluate_returns, train_episode_seed, Checkpointing, Probe, Trained, TRAIN_SEED_BASE,
};

/// Trains SAC for `max_steps` environment steps (Algorithm 1, with the documented options of
/// [`SacConfig`]). `on_episode` sees every finished episode, `probe` every validation point.
/// Same seed → bit-identical agent and records. With `validation.keep_best` the returned
/// agent's actor is the best-validated one.
pub fn train_sac<E: Env + Clone>(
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
    run_sac(env, cfg, max_steps, seed, hooks)
}

/// [`train_sac`] with its hooks in one value: the one place a SAC learner is built.
pub fn run_sac<E: Env + Clone>(
    env: &E,
    cfg: SacConfig,
    max_steps: usize,
    seed: u64,
    hooks: Hooks,
) -> Result<Trained<Sac>> {
    let agent = Sac::new(cfg, env.obs_dim(), env.act_dim(), seed)?;
    let validation = agent.cfg.validation.clone();
    let learner = SacLearner::new(agent, env.clone(), seed, max_steps);
    drive(learner, env.clone(), &validation, max_steps, hooks)
}

/// Trains A2C for at least `max_steps` environment steps (whole rollouts of
/// n_steps × n_envs), with `n_envs` clones of `env` stepping in lockstep. Validation (and
/// `probe`) run after the first update at which another `validation.every_episodes` episodes
/// have finished; the validation return is stored in the latest record.
pub fn train_a2c<E: Env + Clone>(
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
    run_a2c(env, cfg, max_steps, seed, hooks)
}

/// [`train_a2c`] with its hooks in one value: the one place an A2C learner is built.
pub fn run_a2c<E: Env + Clone>(
    env: &E,
    cfg: A2cConfig,
    max_steps: usize,
    seed: u64,
    hooks: Hooks,
) -> Result<Trained<A2c>> {
    let agent = A2c::new(cfg, env.obs_dim(), env.act_dim(), seed)?;
    let validation = agent.cfg.validation.clone();
    let learner = A2cLearner::new(agent, env, seed);
    drive(learner, env.clone(), &validation, max_steps, hooks)
}
