//! A faithful port of Gymnasium's Pendulum-v1, the agents' validation task.
//!
//! g = 10, m = 1, l = 1, dt = 0.05, max speed 8, max torque 2. The cost θ̃² + 0.1 θ̇² + 0.001 u²
//! is taken on the pre-step state, θ̃ being θ wrapped to [−π, π); semi-implicit Euler (θ̇ first,
//! clipped to ±8, then θ). Observation [cos θ, sin θ, θ̇]; reset θ ~ U[−π, π], θ̇ ~ U[−1, 1];
//! truncated after 200 steps. Actions come in [−1, 1] like every [`Env`] here and are scaled to
//! torques in [−2, 2] (Gymnasium's action box), as Stable-Baselines3 rescales for SAC.

use rand::{Rng, SeedableRng};
use rand_chacha::ChaCha8Rng;

use super::{Env, StepOutcome};
use crate::error::{Error, Result};

/// Top angular speed (rad/s), Gymnasium's.
pub const MAX_SPEED: f64 = 8.0;
/// Top torque (N·m).
pub const MAX_TORQUE: f64 = 2.0;
/// Integration step (s).
pub const DT: f64 = 0.05;
/// Gravity (m/s²).
pub const G: f64 = 10.0;
/// Mass of the pendulum (kg).
pub const MASS: f64 = 1.0;
/// Length of the pendulum (m).
pub const LENGTH: f64 = 1.0;
/// Steps per episode (Gymnasium's `TimeLimit`).
pub const TIME_LIMIT: usize = 200;

/// θ wrapped to [−π, π) with a floored modulo (Gymnasium's `angle_normalize`).
pub fn angle_normalize(x: f64) -> f64 {
    use std::f64::consts::PI;
    (x + PI).rem_euclid(2.0 * PI) - PI
}

/// Gymnasium's Pendulum-v1, the agents' reference task.
#[derive(Debug, Clone)]
pub struct Pendulum {
    /// θ, the angle from upright (rad).
    pub theta: f64,
    /// θ̇, the angular speed (rad/s).
    pub theta_dot: f64,
    steps: usize,
}

impl Default for Pendulum {
    fn default() -> Self {
        Pendulum {
            theta: 0.0,
            theta_dot: 0.0,
            steps: 0,
        }
    }
}

impl Pendulum {
    fn observe(&self, obs: &mut [f32]) {
        obs[0] = self.theta.cos() as f32;
        obs[1] = self.theta.sin() as f32;
        obs[2] = self.theta_dot as f32;
    }

    /// One step with torque `u` (N·m, clipped to ±2); returns the reward −cost.
    pub fn step_torque(&mut self, u: f64) -> f64 {
        let u = u.clamp(-MAX_TORQUE, MAX_TORQUE);
        let cost =
            angle_normalize(self.theta).powi(2) + 0.1 * self.theta_dot.powi(2) + 0.001 * u * u;
        let acc = 3.0 * G / (2.0 * LENGTH) * self.theta.sin() + 3.0 / (MASS * LENGTH * LENGTH) * u;
        self.theta_dot = (self.theta_dot + acc * DT).clamp(-MAX_SPEED, MAX_SPEED);
        self.theta += self.theta_dot * DT;
        self.steps += 1;
        -cost
    }
}

impl Env for Pendulum {
    fn obs_dim(&self) -> usize {
        3
    }
    fn act_dim(&self) -> usize {
        1
    }
    fn reset(&mut self, seed: u64, obs: &mut [f32]) {
        let mut rng = ChaCha8Rng::seed_from_u64(seed);
        self.theta = rng.random_range(-std::f64::consts::PI..=std::f64::consts::PI);
        self.theta_dot = rng.random_range(-1.0..=1.0);
        self.steps = 0;
        self.observe(obs);
    }
    fn step(&mut self, action: &[f32], obs: &mut [f32]) -> Result<StepOutcome> {
        if action.len() != 1 {
            return Err(Error::Shape {
                what: "Pendulum action",
                expected: 1,
                got: action.len(),
            });
        }
        if !action[0].is_finite() {
            return Err(Error::NonFinite {
                quantity: "action".into(),
                location: format!("pendulum step {}", self.steps),
            });
        }
        let reward = self.step_torque(action[0].clamp(-1.0, 1.0) as f64 * MAX_TORQUE);
        self.observe(obs);
        Ok(StepOutcome {
            reward,
            terminated: false,
            truncated: self.steps >= TIME_LIMIT,
        })
    }
}
