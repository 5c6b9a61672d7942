//! Run loops: seeding, step budgets, warm-up, update schedule, per-episode records and error
//! context. The algorithms ([`Sac`], [`A2c`]) only know how to update on a batch.

use std::time::Instant;

use rand::{Rng, SeedableRng};
use rand_chacha::ChaCha8Rng;

use super::a2c::{A2c, A2cConfig, A2cMetrics, Rollout};
use super::replay::{Batch, ReplayBuffer};
use super::sac::{Sac, SacConfig, SacMetrics};
use crate::env::Env;
use crate::error::{Error, Result};

/// Training episode seeds start here, far from the evaluation seeds 100…199.
pub const TRAIN_SEED_BASE: u64 = 1 << 40;

/// Seed of training episode `episode` of run `run_seed`: a fresh layout every episode.
pub fn train_episode_seed(run_seed: u64, episode: u64) -> u64 {
    TRAIN_SEED_BASE + (run_seed << 24) + episode
}

/// One row of a training curve.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct EpisodeRecord {
    pub episode: usize,
    /// Environment steps done when the episode ended.
    pub env_steps: usize,
    pub episode_return: f64,
    pub length: usize,
    pub wall_s: f64,
    /// Means over the updates since the previous record (NaN when there were none).
    /// SAC: L_Q; A2C: value loss.
    pub critic_loss: f64,
    /// SAC: L_π; A2C: policy loss.
    pub actor_loss: f64,
    /// SAC: L_κ; A2C: NaN.
    pub temperature_loss: f64,
    /// SAC: κ; A2C: NaN.
    pub temperature: f64,
    /// SAC: −E log π; A2C: Gaussian entropy.
    pub entropy: f64,
    pub updates: usize,
}

#[derive(Default)]
struct Window {
    sums: [f64; 5],
    n: usize,
}

impl Window {
    fn add(&mut self, v: [f64; 5]) {
        for (s, x) in self.sums.iter_mut().zip(v) {
            *s += x;
        }
        self.n += 1;
    }
    fn take(&mut self) -> ([f64; 5], usize) {
        let n = self.n;
        let out = self
            .sums
            .map(|s| if n == 0 { f64::NAN } else { s / n as f64 });
        *self = Window::default();
        (out, n)
    }
}

fn record(
    episode: usize,
    env_steps: usize,
    ret: f64,
    length: usize,
    start: &Instant,
    w: &mut Window,
) -> EpisodeRecord {
    let ([critic_loss, actor_loss, temperature_loss, temperature, entropy], updates) = w.take();
    EpisodeRecord {
        episode,
        env_steps,
        episode_return: ret,
        length,
        wall_s: start.elapsed().as_secs_f64(),
        critic_loss,
        actor_loss,
        temperature_loss,
        temperature,
        entropy,
        updates,
    }
}

/// Adds the environment step to a non-finite error's location.
fn at_step(e: Error, step: usize) -> Error {
    match e {
        Error::NonFinite { quantity, location } => Error::NonFinite {
            quantity,
            location: format!("{location} (environment step {step})"),
        },
        other => other,
    }
}

/// Trains SAC for `max_steps` environment steps (Algorithm 1). `on_episode` sees every
/// finished episode. Same seed → bit-identical agent and records.
pub fn train_sac<E: Env>(
    env: &mut E,
    cfg: SacConfig,
    max_steps: usize,
    seed: u64,
    on_episode: &mut dyn FnMut(&EpisodeRecord),
) -> Result<(Sac, Vec<EpisodeRecord>)> {
    let (od, ad) = (env.obs_dim(), env.act_dim());
    let mut agent = Sac::new(cfg, od, ad, seed)?;
    let cfg = agent.cfg.clone();
    let mut buffer = ReplayBuffer::new(cfg.buffer_size.min(max_steps.max(cfg.batch_size)), od, ad);
    let mut batch = Batch::new(cfg.batch_size, od, ad);
    let mut explore = ChaCha8Rng::seed_from_u64(seed);
    explore.set_stream(2);
    let mut replay_rng = ChaCha8Rng::seed_from_u64(seed);
    replay_rng.set_stream(3);
    let (mut obs, mut next_obs, mut action) = (vec![0f32; od], vec![0f32; od], vec![0f32; ad]);
    let start = Instant::now();
    let mut records = Vec::new();
    let mut window = Window::default();
    let (mut episode, mut ep_ret, mut ep_len) = (0usize, 0.0, 0usize);
    env.reset(train_episode_seed(seed, 0), &mut obs);
    for step in 0..max_steps {
        if step < cfg.learning_starts {
            action
                .iter_mut()
                .for_each(|a| *a = explore.random_range(-1.0..=1.0));
        } else {
            agent.act(&obs, false, &mut action);
        }
        let out = env
            .step(&action, &mut next_obs)
            .map_err(|e| at_step(e, step))?;
        buffer.push(&obs, &action, out.reward, &next_obs, out.terminated);
        ep_ret += out.reward;
        ep_len += 1;
        if step >= cfg.learning_starts
            && (step + 1) % cfg.update_every == 0
            && buffer.len() >= cfg.batch_size
        {
            for _ in 0..cfg.gradient_steps {
                buffer.sample(&mut replay_rng, &mut batch);
                let m: SacMetrics = agent.update(&batch).map_err(|e| at_step(e, step))?;
                window.add([
                    m.critic_loss,
                    m.actor_loss,
                    m.temperature_loss,
                    m.temperature,
                    m.entropy,
                ]);
            }
        }
        if out.terminated || out.truncated {
            let r = record(episode, step + 1, ep_ret, ep_len, &start, &mut window);
            on_episode(&r);
            records.push(r);
            episode += 1;
            ep_ret = 0.0;
            ep_len = 0;
            env.reset(train_episode_seed(seed, episode as u64), &mut obs);
        } else {
            std::mem::swap(&mut obs, &mut next_obs);
        }
    }
    Ok((agent, records))
}

/// Trains A2C for at least `max_steps` environment steps (whole rollouts of
/// n_steps × n_envs), with `n_envs` clones of `env` stepping in lockstep.
pub fn train_a2c<E: Env + Clone>(
    env: &E,
    cfg: A2cConfig,
    max_steps: usize,
    seed: u64,
    on_episode: &mut dyn FnMut(&EpisodeRecord),
) -> Result<(A2c, Vec<EpisodeRecord>)> {
    let (od, ad) = (env.obs_dim(), env.act_dim());
    let mut agent = A2c::new(cfg, od, ad, seed)?;
    let cfg = agent.cfg.clone();
    let (ne, ns) = (cfg.n_envs, cfg.n_steps);
    let mut envs: Vec<E> = (0..ne).map(|_| env.clone()).collect();
    let mut obs = vec![0f32; ne * od];
    let mut next_seed = 0u64;
    for (e, env) in envs.iter_mut().enumerate() {
        env.reset(
            train_episode_seed(seed, next_seed),
            &mut obs[e * od..(e + 1) * od],
        );
        next_seed += 1;
    }
    let gamma = cfg.gamma as f32;
    let lambda = cfg.gae_lambda as f32;
    let n = ns * ne;
    let mut rollout = Rollout {
        size: n,
        obs: vec![0.0; n * od],
        actions: vec![0.0; n * ad],
        returns: vec![0.0; n],
        advantages: vec![0.0; n],
    };
    let (mut rewards, mut dones, mut values) = (vec![0f32; n], vec![0f32; n], vec![0f32; n]);
    let (mut actions, mut clipped, mut next_obs) =
        (vec![0f32; ne * ad], vec![0f32; ad], vec![0f32; od]);
    let mut v_one = [0f32];
    let (mut net_obs, mut net_one) = (vec![0f32; ne * od], vec![0f32; od]);
    let mut reward_norm = cfg
        .normalize_reward
        .then(|| super::a2c::RunningNorm::new(1));
    let mut disc_ret = vec![0f64; ne];
    let mut last_values = vec![0f32; ne];
    let (mut ep_ret, mut ep_len) = (vec![0.0; ne], vec![0usize; ne]);
    let start = Instant::now();
    let mut records = Vec::new();
    let mut window = Window::default();
    let (mut steps, mut episode) = (0usize, 0usize);
    while steps < max_steps {
        for t in 0..ns {
            let rows = t * ne..(t + 1) * ne;
            if let Some(n) = agent.obs_norm.as_mut() {
                n.update(&obs, ne);
            }
            agent.prepare(&obs, &mut net_obs);
            rollout.obs[rows.start * od..rows.end * od].copy_from_slice(&net_obs);
            agent.values(&net_obs, ne, &mut values[rows.clone()]);
            agent.act(&net_obs, ne, false, &mut actions);
            rollout.actions[rows.start * ad..rows.end * ad].copy_from_slice(&actions);
            for (e, env) in envs.iter_mut().enumerate() {
                for (c, a) in clipped.iter_mut().zip(&actions[e * ad..(e + 1) * ad]) {
                    *c = a.clamp(-1.0, 1.0);
                }
                let out = env
                    .step(&clipped, &mut next_obs)
                    .map_err(|err| at_step(err, steps))?;
                steps += 1;
                let mut r = out.reward as f32;
                ep_ret[e] += out.reward;
                ep_len[e] += 1;
                let done = out.terminated || out.truncated;
                if let Some(rn) = reward_norm.as_mut() {
                    disc_ret[e] = disc_ret[e] * gamma as f64 + out.reward;
                    rn.update(&[disc_ret[e] as f32], 1);
                    r = (r as f64 / (rn.var[0] + 1e-8).sqrt()).clamp(-10.0, 10.0) as f32;
                    if done {
                        disc_ret[e] = 0.0;
                    }
                }
                if out.truncated && !out.terminated {
                    // Bootstrap through a time limit: r + γ V(s_final).
                    agent.prepare(&next_obs, &mut net_one);
                    agent.values(&net_one, 1, &mut v_one);
                    r += gamma * v_one[0];
                }
                rewards[t * ne + e] = r;
                dones[t * ne + e] = done as u8 as f32;
                if done {
                    let rec = record(episode, steps, ep_ret[e], ep_len[e], &start, &mut window);
                    on_episode(&rec);
                    records.push(rec);
                    episode += 1;
                    ep_ret[e] = 0.0;
                    ep_len[e] = 0;
                    env.reset(
                        train_episode_seed(seed, next_seed),
                        &mut obs[e * od..(e + 1) * od],
                    );
                    next_seed += 1;
                } else {
                    obs[e * od..(e + 1) * od].copy_from_slice(&next_obs);
                }
            }
        }
        agent.prepare(&obs, &mut net_obs);
        agent.values(&net_obs, ne, &mut last_values);
        for e in 0..ne {
            let mut gae = 0.0f32;
            for t in (0..ns).rev() {
                let i = t * ne + e;
                let not_done = 1.0 - dones[i];
                let next_value = if t + 1 == ns {
                    last_values[e]
                } else {
                    values[i + ne]
                };
                let delta = rewards[i] + gamma * next_value * not_done - values[i];
                gae = delta + gamma * lambda * not_done * gae;
                rollout.advantages[i] = gae;
                rollout.returns[i] = gae + values[i];
            }
        }
        let m: A2cMetrics = agent.update(&rollout).map_err(|e| at_step(e, steps))?;
        window.add([m.value_loss, m.policy_loss, f64::NAN, f64::NAN, m.entropy]);
    }
    Ok((agent, records))
}

/// Mean return of `episodes` episodes of a deterministic policy (`act(obs, action)`), seeds
/// `seed0`, `seed0 + 1`, …
pub fn evaluate_returns<E: Env>(
    env: &mut E,
    episodes: usize,
    seed0: u64,
    mut act: impl FnMut(&[f32], &mut [f32]),
) -> Result<Vec<f64>> {
    let (mut obs, mut next, mut action) = (
        vec![0f32; env.obs_dim()],
        vec![0f32; env.obs_dim()],
        vec![0f32; env.act_dim()],
    );
    let mut returns = Vec::with_capacity(episodes);
    for i in 0..episodes {
        env.reset(seed0 + i as u64, &mut obs);
        let mut ret = 0.0;
        loop {
            act(&obs, &mut action);
            action.iter_mut().for_each(|a| *a = a.clamp(-1.0, 1.0));
            let out = env.step(&action, &mut next)?;
            ret += out.reward;
            std::mem::swap(&mut obs, &mut next);
            if out.terminated || out.truncated {
                break;
            }
        }
        returns.push(ret);
    }
    Ok(returns)
}
