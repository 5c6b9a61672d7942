//! Benchmarks that print their figures (`uav-isac bench env`). Timings are medians of several
//! runs on one thread.

use std::time::Instant;

use rand::{Rng, SeedableRng};
use rand_chacha::ChaCha8Rng;

use crate::env::{Env, IsacEnv};
use crate::error::Result;
use crate::params::SystemParams;

/// Environment steps per second with uniform-random actions, median of `runs` runs of
/// `steps` steps each, on the calling thread.
pub fn env_steps_per_s(params: &SystemParams, steps: usize, runs: usize) -> Result<f64> {
    let mut env = IsacEnv::new(params.clone())?;
    let mut obs = vec![0f32; env.obs_dim()];
    let mut rng = ChaCha8Rng::seed_from_u64(7);
    // Actions are drawn up front so the timing is the environment's alone.
    let actions: Vec<f32> = (0..4096 * env.act_dim()).map(|_| rng.random_range(-1.0..=1.0)).collect();
    let chunks: Vec<&[f32]> = actions.chunks(env.act_dim()).collect();
    let mut rates = Vec::with_capacity(runs);
    let mut seed = 0;
    for _ in 0..runs {
        env.reset(seed, &mut obs);
        let start = Instant::now();
        for s in 0..steps {
            if env.done() {
                seed += 1;
                env.reset(seed, &mut obs);
            }
            env.step(chunks[s % chunks.len()], &mut obs)?;
        }
        rates.push(steps as f64 / start.elapsed().as_secs_f64());
    }
    rates.sort_by(f64::total_cmp);
    Ok(rates[rates.len() / 2])
}
