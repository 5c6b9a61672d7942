//! Environments in the shape of Gymnasium: the UAV-ISAC MDP of Section III-B (and, for the
//! agents' validation, other tasks later), behind one allocation-free trait.

pub mod isac;
pub mod links;
pub mod observation;
pub mod pendulum;
pub mod residual;
pub mod scenario;
pub mod vector;

pub use isac::{Decision, IsacEnv, SlotInfo};
pub use vector::VecEnv;

use crate::error::Result;

/// What one step returns besides the observation.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct StepOutcome {
    /// r[n].
    pub reward: f64,
    /// The episode ended in a terminal state (do not bootstrap through it).
    pub terminated: bool,
    /// The episode was cut by a time limit (bootstrap through it).
    pub truncated: bool,
}

/// A continuous-control environment with boxes [−1, 1]^act_dim of actions. Observations are
/// written into caller-owned buffers so a training loop allocates nothing per step.
pub trait Env: Send {
    /// Length of an observation.
    fn obs_dim(&self) -> usize;
    /// Length of an action; each component lies in [−1, 1].
    fn act_dim(&self) -> usize;
    /// Starts episode `seed` and writes its first observation.
    fn reset(&mut self, seed: u64, obs: &mut [f32]);
    /// Applies `action` and writes the next observation. Errors on a non-finite action or a
    /// step after the episode ended.
    fn step(&mut self, action: &[f32], obs: &mut [f32]) -> Result<StepOutcome>;
}
