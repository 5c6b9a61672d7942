//! Copies of one environment stepped side by side, each on its own episode seed, with their
//! current observations in one row-major buffer: the rollouts of on-policy learners and the
//! Python package's vector environment both step through it. When to reset a finished copy,
//! and with which seed, is the caller's (same-step for A2C, next-step for Gymnasium).

use super::{Env, StepOutcome};
use crate::error::Result;

/// `n` environments and their observations (`n × obs_dim`).
#[derive(Debug, Clone)]
pub struct VecEnv<E> {
    envs: Vec<E>,
    obs: Vec<f32>,
    seeds: Vec<u64>,
    obs_dim: usize,
}

impl<E: Env + Clone> VecEnv<E> {
    /// `n` clones of `env`, not yet reset.
    pub fn new(env: &E, n: usize) -> Self {
        VecEnv {
            obs: vec![0.0; n * env.obs_dim()],
            seeds: vec![0; n],
            obs_dim: env.obs_dim(),
            envs: vec![env.clone(); n],
        }
    }
}

impl<E: Env> VecEnv<E> {
    /// Number of copies.
    pub fn len(&self) -> usize {
        self.envs.len()
    }
    /// Whether there is no copy.
    pub fn is_empty(&self) -> bool {
        self.envs.is_empty()
    }
    /// Length of one copy's observation.
    pub fn obs_dim(&self) -> usize {
        self.obs_dim
    }
    /// Length of one copy's action.
    pub fn act_dim(&self) -> usize {
        self.envs[0].act_dim()
    }
    /// Every copy's current observation, row i for copy i.
    pub fn obs(&self) -> &[f32] {
        &self.obs
    }
    /// Copy i's current observation.
    pub fn obs_row(&self, i: usize) -> &[f32] {
        &self.obs[i * self.obs_dim..(i + 1) * self.obs_dim]
    }
    /// The seed copy i was last reset with.
    pub fn seed(&self, i: usize) -> u64 {
        self.seeds[i]
    }
    /// Copy i.
    pub fn env(&self, i: usize) -> &E {
        &self.envs[i]
    }
    /// Starts episode `seed` on copy i; its row becomes the first observation.
    pub fn reset(&mut self, i: usize, seed: u64) {
        self.seeds[i] = seed;
        let d = self.obs_dim;
        self.envs[i].reset(seed, &mut self.obs[i * d..(i + 1) * d]);
    }
    /// Steps copy i; its row becomes the next observation (the final one when the episode
    /// ended: reset it before stepping it again).
    pub fn step(&mut self, i: usize, action: &[f32]) -> Result<StepOutcome> {
        let d = self.obs_dim;
        self.envs[i].step(action, &mut self.obs[i * d..(i + 1) * d])
    }
}
