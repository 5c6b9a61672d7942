//! A2C's collection (Stable-Baselines3's `OnPolicyAlgorithm`): `n_envs` copies of the
//! environment step in lockstep for `n_steps`, with optional observation and reward
//! normalisation and bootstrapping through time limits; generalised advantage estimation turns
//! the rollout into one update. One [`Learner::advance`] is one rollout and its update.

use super::{A2c, A2cAlgorithm, Rollout, CHECKPOINT_KEY};
use crate::agents::algo::Algorithm;
use crate::agents::checkpoint::{Checkpoint, Persist};
use crate::agents::driver::{at_step, train_episode_seed, Feed, Learner};
use crate::agents::policy::LearnedPolicy;
use crate::error::Result;
use crate::nn::norm::RunningNorm;
use uav_isac_sim::env::{Env, VecEnv};

/// Buffers of one rollout besides the update's [`Rollout`]: per-row rewards, done flags and
/// values, and the network inputs and actions of one step of every environment.
struct RolloutBuffers {
    rollout: Rollout,
    rewards: Vec<f32>,
    dones: Vec<f32>,
    values: Vec<f32>,
    last_values: Vec<f32>,
    net_obs: Vec<f32>,
    actions: Vec<f32>,
    clipped: Vec<f32>,
    /// One observation's network input and value (bootstrapping through a time limit).
    net_one: Vec<f32>,
}

impl RolloutBuffers {
    fn new(ns: usize, ne: usize, od: usize, ad: usize) -> Self {
        let n = ns * ne;
        RolloutBuffers {
            rollout: Rollout {
                size: n,
                obs: vec![0.0; n * od],
                actions: vec![0.0; n * ad],
                returns: vec![0.0; n],
                advantages: vec![0.0; n],
            },
            rewards: vec![0.0; n],
            dones: vec![0.0; n],
            values: vec![0.0; n],
            last_values: vec![0.0; ne],
            net_obs: vec![0.0; ne * od],
            actions: vec![0.0; ne * ad],
            clipped: vec![0.0; ad],
            net_one: vec![0.0; od],
        }
    }
}

/// An A2C agent with its environments and the running state of their episodes.
pub struct A2cLearner<E> {
    agent: A2c,
    envs: VecEnv<E>,
    seed: u64,
    reward_norm: Option<RunningNorm>,
    /// Discounted returns of the running episodes (reward normalisation).
    disc_ret: Vec<f64>,
    /// The training-episode index each environment is on, and the next one to hand out.
    env_episode: Vec<u64>,
    next_episode: u64,
    ep_ret: Vec<f64>,
    ep_len: Vec<usize>,
    steps: usize,
    /// The environments must be reset from `env_episode` before they step.
    fresh: bool,
    buf: RolloutBuffers,
}

impl<E: Env + Clone> A2cLearner<E> {
    /// A fresh agent of run `seed` with `agent.cfg.n_envs` copies of `env`.
    pub fn new(agent: A2c, env: &E, seed: u64) -> Self {
        let cfg = &agent.cfg;
        let (ne, ns) = (cfg.n_envs, cfg.n_steps);
        A2cLearner {
            buf: RolloutBuffers::new(ns, ne, env.obs_dim(), env.act_dim()),
            reward_norm: cfg.normalize_reward.then(|| RunningNorm::new(1)),
            disc_ret: vec![0.0; ne],
            env_episode: (0..ne as u64).collect(),
            next_episode: ne as u64,
            ep_ret: vec![0.0; ne],
            ep_len: vec![0; ne],
            steps: 0,
            fresh: true,
            envs: VecEnv::new(env, ne),
            agent,
            seed,
        }
    }
}

impl<E: Env> A2cLearner<E> {
    /// Steps every environment once (row block t of the rollout), resetting the finished ones.
    fn collect_step(&mut self, t: usize, feed: &mut Feed) -> Result<()> {
        let (ne, od, ad) = (self.envs.len(), self.envs.obs_dim(), self.envs.act_dim());
        let gamma = self.agent.cfg.gamma as f32;
        let b = &mut self.buf;
        let rows = t * ne..(t + 1) * ne;
        if let Some(n) = self.agent.obs_norm.as_mut() {
            n.update(self.envs.obs(), ne);
        }
        self.agent.prepare(self.envs.obs(), &mut b.net_obs);
        b.rollout.obs[rows.start * od..rows.end * od].copy_from_slice(&b.net_obs);
        self.agent
            .values(&b.net_obs, ne, &mut b.values[rows.clone()]);
        self.agent.act(&b.net_obs, ne, false, &mut b.actions);
        b.rollout.actions[rows.start * ad..rows.end * ad].copy_from_slice(&b.actions);
        for e in 0..ne {
            for (c, a) in b.clipped.iter_mut().zip(&b.actions[e * ad..(e + 1) * ad]) {
                *c = a.clamp(-1.0, 1.0);
            }
            let out = self
                .envs
                .step(e, &b.clipped)
                .map_err(|err| at_step(err, self.steps))?;
            self.steps += 1;
            let mut r = out.reward as f32;
            self.ep_ret[e] += out.reward;
            self.ep_len[e] += 1;
            let done = out.terminated || out.truncated;
            if let Some(rn) = self.reward_norm.as_mut() {
                self.disc_ret[e] = self.disc_ret[e] * gamma as f64 + out.reward;
                rn.update(&[self.disc_ret[e] as f32], 1);
                r = rn.scale(r, 0);
                if done {
                    self.disc_ret[e] = 0.0;
                }
            }
            if out.truncated && !out.terminated {
                // Bootstrap through a time limit: r + γ V(s_final).
                let mut v = [0f32];
                self.agent.prepare(self.envs.obs_row(e), &mut b.net_one);
                self.agent.values(&b.net_one, 1, &mut v);
                r += gamma * v[0];
            }
            b.rewards[t * ne + e] = r;
            b.dones[t * ne + e] = done as u8 as f32;
            if done {
                feed.episode_done(self.steps, self.ep_ret[e], self.ep_len[e]);
                self.ep_ret[e] = 0.0;
                self.ep_len[e] = 0;
                self.env_episode[e] = self.next_episode;
                self.next_episode += 1;
                self.envs
                    .reset(e, train_episode_seed(self.seed, self.env_episode[e]));
            }
        }
        Ok(())
    }
}

/// Generalised advantage estimation over a rollout of `ns` steps × `ne` environments (rows
/// t·ne + e), bootstrapping from `last_values`; writes advantages and returns.
fn compute_gae(b: &mut RolloutBuffers, (ne, ns): (usize, usize), gamma: f32, lambda: f32) {
    for (e, &last) in b.last_values.iter().enumerate().take(ne) {
        let mut gae = 0.0f32;
        for t in (0..ns).rev() {
            let i = t * ne + e;
            let not_done = 1.0 - b.dones[i];
            let next_value = if t + 1 == ns { last } else { b.values[i + ne] };
            let delta = b.rewards[i] + gamma * next_value * not_done - b.values[i];
            gae = delta + gamma * lambda * not_done * gae;
            b.rollout.advantages[i] = gae;
            b.rollout.returns[i] = gae + b.values[i];
        }
    }
}

impl<E: Env> Learner for A2cLearner<E> {
    type Snapshot = A2c;
    type Agent = A2c;

    /// One rollout of whole n_steps × n_envs steps (the last may end past `max_steps`), then
    /// one update.
    fn advance(&mut self, max_steps: usize, feed: &mut Feed) -> Result<()> {
        if self.fresh {
            for e in 0..self.envs.len() {
                self.envs
                    .reset(e, train_episode_seed(self.seed, self.env_episode[e]));
            }
            self.fresh = false;
        }
        let (ne, ns) = (self.envs.len(), self.agent.cfg.n_steps);
        for t in 0..ns {
            self.collect_step(t, feed)?;
        }
        let b = &mut self.buf;
        self.agent.prepare(self.envs.obs(), &mut b.net_obs);
        self.agent.values(&b.net_obs, ne, &mut b.last_values);
        let cfg = &self.agent.cfg;
        compute_gae(b, (ne, ns), cfg.gamma as f32, cfg.gae_lambda as f32);
        if cfg.lr_anneal {
            // The fraction left at the rollout's start, so the first update uses `lr`.
            let start = self.steps - ns * ne;
            self.agent
                .set_lr_fraction(1.0 - start as f64 / max_steps as f64);
        }
        let m = self
            .agent
            .update(&b.rollout)
            .map_err(|e| at_step(e, self.steps))?;
        feed.updated(m);
        Ok(())
    }

    fn steps(&self) -> usize {
        self.steps
    }

    /// Fixed-length episodes in lockstep all start together every lcm(n_steps, episode length)
    /// steps.
    fn at_rest(&self) -> bool {
        self.ep_len.iter().all(|&l| l == 0)
    }

    fn save_to(&self, ck: &mut Checkpoint) {
        self.agent.save_to(ck, CHECKPOINT_KEY);
        if let Some(rn) = &self.reward_norm {
            rn.save_to(ck, "reward_norm");
        }
        ck.put_f64("discounted_return", &self.disc_ret);
        ck.put_u64s("env_seed", &self.env_episode);
        ck.put_u64("next_seed", self.next_episode);
    }

    fn load_from(&mut self, ck: &Checkpoint, _episodes: usize) -> Result<()> {
        let ne = self.envs.len();
        self.agent.load_from(ck, CHECKPOINT_KEY)?;
        if let Some(rn) = self.reward_norm.as_mut() {
            rn.load_from(ck, "reward_norm")?;
        }
        self.disc_ret
            .copy_from_slice(ck.f64("discounted_return", Some(ne))?);
        self.env_episode
            .copy_from_slice(ck.u64s("env_seed", Some(ne))?);
        self.next_episode = ck.u64("next_seed")?;
        self.steps = ck.usize("step")?;
        self.fresh = true;
        Ok(())
    }

    fn snapshot(&self) -> A2c {
        self.agent.clone()
    }

    fn policy(&self) -> LearnedPolicy {
        A2cAlgorithm::policy(&self.agent)
    }

    fn policy_of(&self, agent: &A2c) -> LearnedPolicy {
        A2cAlgorithm::policy(agent)
    }

    fn finish(self, best: Option<A2c>) -> A2c {
        best.unwrap_or(self.agent)
    }
}
