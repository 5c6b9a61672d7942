//! SAC's collection (Algorithm 1's inner loop, Stable-Baselines3's `OffPolicyAlgorithm`): one
//! environment steps, every transition goes into the replay buffer (through n-step returns),
//! and after the warm-up `gradient_steps` updates on replayed batches follow every
//! `update_every` steps. One [`Learner::advance`] is one episode.

use rand::{Rng, SeedableRng};
use rand_chacha::ChaCha8Rng;

use super::{Sac, CHECKPOINT_KEY};
use crate::agents::checkpoint::{Checkpoint, Persist};
use crate::agents::driver::{at_step, train_episode_seed, Feed, Learner};
use crate::agents::policy::{ActorNet, LearnedPolicy};
use crate::agents::replay::{Batch, NStep, ReplayBuffer};
use crate::agents::Algo;
use crate::error::Result;
use crate::nn::Mlp;
use uav_isac_sim::baselines::kf_greedy::PlannerMargins;
use uav_isac_sim::env::residual::ResidualBase;
use uav_isac_sim::env::Env;

/// A SAC agent with its environment, replay buffer and random streams.
pub struct SacLearner<E, N: ActorNet = Mlp> {
    /// The learner it trains for (SAC, or R-SAC's SAC on set networks): its policies' kind.
    algo: Algo,
    agent: Sac<N>,
    env: E,
    seed: u64,
    buffer: ReplayBuffer,
    n_step: NStep,
    batch: Batch,
    /// Uniform actions of the warm-up.
    explore: ChaCha8Rng,
    /// Which transitions a batch replays.
    replay_rng: ChaCha8Rng,
    obs: Vec<f32>,
    next_obs: Vec<f32>,
    action: Vec<f32>,
    step: usize,
    /// The environment must be reset from the next episode's seed before it steps.
    at_episode_start: bool,
    /// The planner a residual (set-network) policy corrects, when not KF-GREEDY.
    base: ResidualBase,
    /// The margins of that planner's plans.
    margins: PlannerMargins,
}

impl<E: Env, N: ActorNet> SacLearner<E, N> {
    /// A fresh agent of run `seed` on `env` for learner `algo`, its buffer sized for
    /// `max_steps`.
    pub fn new(algo: Algo, agent: Sac<N>, env: E, seed: u64, max_steps: usize) -> Self {
        let (od, ad) = (env.obs_dim(), env.act_dim());
        let cfg = &agent.cfg;
        let stream = |s: u64| {
            let mut rng = ChaCha8Rng::seed_from_u64(seed);
            rng.set_stream(s);
            rng
        };
        SacLearner {
            algo,
            buffer: ReplayBuffer::new(cfg.buffer_size.min(max_steps.max(cfg.batch_size)), od, ad),
            n_step: NStep::new(cfg.n_step, cfg.gamma),
            batch: Batch::new(cfg.batch_size, od, ad),
            explore: stream(2),
            replay_rng: stream(3),
            obs: vec![0.0; od],
            next_obs: vec![0.0; od],
            action: vec![0.0; ad],
            step: 0,
            at_episode_start: true,
            base: ResidualBase::default(),
            margins: PlannerMargins::default(),
            agent,
            env,
            seed,
        }
    }

    /// This learner with its policies correcting `base`'s plans (R-SAC on the residual
    /// environment of the same base).
    pub fn correcting(mut self, base: ResidualBase, margins: PlannerMargins) -> Self {
        self.base = base;
        self.margins = margins;
        self
    }

    /// One gradient step per `gradient_steps` on replayed batches, when the schedule says so.
    fn maybe_update(&mut self, feed: &mut Feed) -> Result<()> {
        let cfg = &self.agent.cfg;
        let step = self.step;
        if step < cfg.learning_starts
            || !(step + 1).is_multiple_of(cfg.update_every)
            || self.buffer.len() < cfg.batch_size
        {
            return Ok(());
        }
        for _ in 0..cfg.gradient_steps {
            self.buffer.sample(&mut self.replay_rng, &mut self.batch);
            let m = self
                .agent
                .update(&self.batch)
                .map_err(|e| at_step(e, step))?;
            feed.updated(m);
        }
        Ok(())
    }
}

impl<E: Env, N: ActorNet> Learner for SacLearner<E, N> {
    type Snapshot = N;
    type Agent = Sac<N>;

    fn advance(&mut self, max_steps: usize, feed: &mut Feed) -> Result<()> {
        if self.at_episode_start {
            let seed = train_episode_seed(self.seed, feed.episodes() as u64);
            self.env.reset(seed, &mut self.obs);
            self.at_episode_start = false;
        }
        let (mut ret, mut length) = (0.0, 0);
        while self.step < max_steps {
            if self.step < self.agent.cfg.learning_starts {
                let explore = &mut self.explore;
                self.action
                    .iter_mut()
                    .for_each(|a| *a = explore.random_range(-1.0..=1.0));
            } else {
                self.agent.act(&self.obs, false, &mut self.action);
            }
            let out = self
                .env
                .step(&self.action, &mut self.next_obs)
                .map_err(|e| at_step(e, self.step))?;
            let episode_end = out.terminated || out.truncated;
            self.n_step.push(
                &mut self.buffer,
                &self.obs,
                &self.action,
                out.reward * self.agent.cfg.reward_scale,
                &self.next_obs,
                out.terminated,
                episode_end,
            );
            ret += out.reward;
            length += 1;
            self.maybe_update(feed)?;
            self.step += 1;
            if episode_end {
                feed.episode_done(self.step, ret, length);
                self.at_episode_start = true;
                return Ok(());
            }
            std::mem::swap(&mut self.obs, &mut self.next_obs);
        }
        Ok(())
    }

    fn steps(&self) -> usize {
        self.step
    }

    fn at_rest(&self) -> bool {
        self.at_episode_start
    }

    fn save_to(&self, ck: &mut Checkpoint) {
        self.agent.save_to(ck, CHECKPOINT_KEY);
        self.buffer.save_to(ck, "replay");
        self.explore.save_to(ck, "explore_rng");
        self.replay_rng.save_to(ck, "replay_rng");
    }

    fn load_from(&mut self, ck: &Checkpoint, _episodes: usize) -> Result<()> {
        self.agent.load_from(ck, CHECKPOINT_KEY)?;
        self.buffer.load_from(ck, "replay")?;
        self.explore.load_from(ck, "explore_rng")?;
        self.replay_rng.load_from(ck, "replay_rng")?;
        self.step = ck.usize("step")?;
        self.at_episode_start = true;
        Ok(())
    }

    fn snapshot(&self) -> N {
        self.agent.actor.clone()
    }

    fn policy(&self) -> LearnedPolicy {
        self.policy_of(&self.agent.actor)
    }

    fn policy_of(&self, actor: &N) -> LearnedPolicy {
        let policy = actor.learned_policy(self.algo.learner(), self.agent.act_dim);
        if self.base.is_default() && self.margins == PlannerMargins::default() {
            policy
        } else {
            policy.correcting(self.base, self.margins)
        }
    }

    fn finish(mut self, best: Option<N>) -> Sac<N> {
        if let Some(actor) = best {
            self.agent.actor = actor;
        }
        self.agent
    }
}
