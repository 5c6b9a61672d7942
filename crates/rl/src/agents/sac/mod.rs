//! Soft Actor-Critic as in Algorithm 1 (Section III-D): tanh-squashed Gaussian actor, twin
//! critics with target copies, automatic temperature κ toward a target entropy.
//!
//! One [`Sac::update`] is one gradient step of each phase — [`Sac::critic_loss`],
//! [`Sac::actor_loss`], [`Sac::temperature_loss`], [`Sac::soft_update`] — in that order, the
//! actor seeing the freshly updated critics. Gradients are computed by hand (no graph), each
//! phase only for the parameters it updates.

pub mod learner;

use rand::SeedableRng;
use rand_chacha::ChaCha8Rng;
use rand_distr::{Distribution, StandardNormal};
use serde::{Deserialize, Serialize};

use super::curve::UpdateMeans;
use super::replay::Batch;
use super::squashed_gaussian;
use super::validation::Validation;
use super::{check_all_finite, check_finite, check_precision, hyper_err, norm_sq};
use crate::error::Result;
use crate::nn::store::{self, F32Tensor, Tensors};
use crate::nn::{Adam, Mlp, Net, NetCache, Precision};
use std::path::Path;

/// Every SAC hyperparameter. Defaults: the paper's where it gives them (γ, learning rates, η_s),
/// Stable-Baselines3's otherwise.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
#[serde(default, deny_unknown_fields)]
pub struct SacConfig {
    /// Hidden layer widths of the actor and of each critic (ReLU).
    pub hidden: Vec<usize>,
    /// γ, discount factor (Table I: 0.99).
    pub gamma: f64,
    /// η_θ, actor learning rate (Table I: 3e-4).
    pub lr_actor: f64,
    /// η_φ, critic learning rate (Table I: 3e-4).
    pub lr_critic: f64,
    /// η_κ, temperature learning rate (Table I: 3e-4).
    pub lr_temperature: f64,
    /// η_s, soft-update coefficient of the target critics (Table I: 0.01).
    pub tau: f64,
    /// D, mini-batch size.
    pub batch_size: usize,
    /// Replay capacity (≥ total training steps keeps every transition).
    pub buffer_size: usize,
    /// Uniform-random actions for this many steps before learning starts.
    pub learning_starts: usize,
    /// I_update, environment steps between update rounds.
    pub update_every: usize,
    /// J, gradient steps per update round.
    pub gradient_steps: usize,
    /// κ_0, initial temperature.
    pub init_temperature: f64,
    /// H_tar, target entropy; `null` means −dim(A).
    pub target_entropy: Option<f64>,
    /// Lower clamp of the actor's log σ.
    pub log_std_min: f64,
    /// Upper clamp of the actor's log σ.
    pub log_std_max: f64,
    /// Use min(Q1, Q2) in the actor loss (standard SAC); false uses Q1 alone, as Eq. (actor_loss).
    pub actor_uses_min_q: bool,
    /// n of the n-step TD target (1: Eq. (td_target_time) as written); see docs/MODEL.md.
    #[serde(skip_serializing_if = "is_one")]
    pub n_step: usize,
    /// Rewards are multiplied by this before they enter the replay buffer (1: as written).
    #[serde(skip_serializing_if = "is_unit")]
    pub reward_scale: f64,
    /// Periodic evaluation on validation episodes and best-policy selection (off: as written).
    #[serde(skip_serializing_if = "Validation::is_off")]
    pub validation: Validation,
    /// Matrix products of the training updates: `f32`, or `bf16` operands with f32 sums on
    /// the CPU's AMX unit (an error where the CPU has none); see docs/MODEL.md.
    #[serde(skip_serializing_if = "Precision::is_f32")]
    pub precision: Precision,
    /// Updates that train the critics alone before the actor and temperature move (0: from
    /// the first, as written); a policy that starts well keeps acting as it is meanwhile.
    #[serde(skip_serializing_if = "is_zero")]
    pub actor_burn_in: usize,
    /// λ of a penalty λ·E‖a‖² in the actor loss, toward the zero action (0: none, as
    /// written); for a residual policy, a pull toward the policy it corrects.
    #[serde(skip_serializing_if = "is_zero_f64")]
    pub action_l2: f64,
    /// The networks: `mlp` (the fast path: hand-written gradients, f32 or bf16) or `candle-mlp`
    /// (the same MLP written with candle-nn and trained through candle's autograd: slower, f32
    /// only; `nn::candle_net`). Both start from the same weights and save the same tensors.
    #[serde(skip_serializing_if = "SacNetwork::is_mlp")]
    pub network: SacNetwork,
}

/// The networks a SAC agent trains.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Default, Serialize, Deserialize)]
#[serde(rename_all = "kebab-case")]
pub enum SacNetwork {
    /// [`Mlp`]: hand-written forward and backward passes.
    #[default]
    Mlp,
    /// [`crate::nn::CandleMlp`]: candle-nn layers and candle's autograd.
    CandleMlp,
}

impl SacNetwork {
    fn is_mlp(&self) -> bool {
        *self == SacNetwork::Mlp
    }
}

/// Options at their Algorithm 1 value are left out of the serialised form, so adding one does
/// not change the job ids of existing runs.
fn is_one(n: &usize) -> bool {
    *n == 1
}
fn is_zero_f64(x: &f64) -> bool {
    *x == 0.0
}
fn is_zero(n: &usize) -> bool {
    *n == 0
}
fn is_unit(x: &f64) -> bool {
    *x == 1.0
}

impl Default for SacConfig {
    /// The measured defaults (docs/MODEL.md, "Learning-speed options"): Algorithm 1 with
    /// the options that made it learn faster per core-second.
    fn default() -> Self {
        SacConfig {
            hidden: vec![128, 128],
            gamma: 0.95,
            lr_actor: 1e-3,
            lr_critic: 1e-3,
            lr_temperature: 1e-3,
            update_every: 2,
            validation: Validation {
                every_episodes: 10,
                episodes: 20,
                keep_best: true,
            },
            ..SacConfig::paper()
        }
    }
}

impl SacConfig {
    /// Algorithm 1 as written, with Table I's values and Stable-Baselines3's where the paper
    /// gives none (docs/MODEL.md, "SAC details"); `--hp-file` of `configs/sac_paper.yaml`.
    pub fn paper() -> Self {
        SacConfig {
            hidden: vec![256, 256],
            gamma: 0.99,
            lr_actor: 3e-4,
            lr_critic: 3e-4,
            lr_temperature: 3e-4,
            tau: 0.01,
            batch_size: 256,
            buffer_size: 1_000_000,
            learning_starts: 1000,
            update_every: 1,
            gradient_steps: 1,
            init_temperature: 1.0,
            target_entropy: None,
            log_std_min: -20.0,
            log_std_max: 2.0,
            actor_uses_min_q: true,
            n_step: 1,
            reward_scale: 1.0,
            validation: Validation::OFF,
            precision: Precision::F32,
            actor_burn_in: 0,
            action_l2: 0.0,
            network: SacNetwork::Mlp,
        }
    }

    /// Checks every value and whether this machine can train at `precision`.
    pub fn validate(&self) -> Result<()> {
        self.validate_values()?;
        check_precision("sac", self.precision)
    }

    /// Checks every value, whatever the machine; the error names `sac.<parameter>` and the
    /// valid range. A job specification is checked so on any machine; [`SacConfig::validate`]
    /// adds the machine before training.
    pub fn validate_values(&self) -> Result<()> {
        let e = |n: &str, v: &dyn std::fmt::Display, r: &str| Err(hyper_err("sac", n, v, r));
        if self.hidden.is_empty() || self.hidden.iter().any(|&h| h == 0 || h > 8192) {
            return e(
                "hidden",
                &format!("{:?}", self.hidden),
                "one or more widths in 1..=8192",
            );
        }
        if !(self.gamma > 0.0 && self.gamma <= 1.0) {
            return e("gamma", &self.gamma, "must lie in (0, 1]");
        }
        for (n, v) in [
            ("lr_actor", self.lr_actor),
            ("lr_critic", self.lr_critic),
            ("lr_temperature", self.lr_temperature),
        ] {
            if !(v > 0.0 && v < 1.0) {
                return e(n, &v, "must lie in (0, 1)");
            }
        }
        if !(self.tau > 0.0 && self.tau <= 1.0) {
            return e("tau", &self.tau, "must lie in (0, 1]");
        }
        if self.batch_size == 0 {
            return e("batch_size", &0, "must be >= 1");
        }
        if self.buffer_size < self.batch_size {
            return e("buffer_size", &self.buffer_size, "must be >= batch_size");
        }
        if self.update_every == 0 {
            return e("update_every", &0, "must be >= 1");
        }
        if self.gradient_steps == 0 {
            return e("gradient_steps", &0, "must be >= 1");
        }
        if !(self.init_temperature > 0.0 && self.init_temperature.is_finite()) {
            return e(
                "init_temperature",
                &self.init_temperature,
                "must be finite and > 0",
            );
        }
        if !(self.log_std_min < self.log_std_max) {
            return e("log_std_min", &self.log_std_min, "must be < log_std_max");
        }
        if let Some(h) = self.target_entropy.filter(|h| !h.is_finite()) {
            return e("target_entropy", &h, "must be finite or null");
        }
        if !(1..=100).contains(&self.n_step) {
            return e("n_step", &self.n_step, "valid range 1..=100");
        }
        if !(self.action_l2 >= 0.0 && self.action_l2.is_finite()) {
            return e("action_l2", &self.action_l2, "must be finite and >= 0");
        }
        if !(self.reward_scale > 0.0 && self.reward_scale.is_finite()) {
            return e("reward_scale", &self.reward_scale, "must be finite and > 0");
        }
        if self.network == SacNetwork::CandleMlp && self.precision != Precision::F32 {
            return e(
                "network",
                &"candle-mlp",
                "runs in f32 only (precision: f32)",
            );
        }
        self.validation.validate("sac")
    }
}

/// Preallocated buffers of one update.
#[derive(Debug, Clone, Default)]
struct Workspace<C> {
    actor: C,
    /// The twin critics' caches.
    q: [C; 2],
    noise: Vec<f32>,
    action: Vec<f32>,
    log_pi: Vec<f32>,
    sa: Vec<f32>,
    y: Vec<f32>,
    /// ∂L/∂Q per critic.
    d_q: [Vec<f32>; 2],
    d_sa: Vec<f32>,
    d_action: Vec<f32>,
    d_log_pi: Vec<f32>,
    d_head: Vec<f32>,
    /// The critics' parameter gradients.
    g_q: [Vec<f32>; 2],
    g_actor: Vec<f32>,
}

/// A SAC agent: networks (MLPs, or any [`Net`]), optimisers, temperature and its own RNG.
#[derive(Debug, Clone)]
pub struct Sac<N: Net = Mlp> {
    /// Its hyperparameters.
    pub cfg: SacConfig,
    /// Length of an observation.
    pub obs_dim: usize,
    /// Length of an action.
    pub act_dim: usize,
    /// π_θ: s ↦ [μ, log σ].
    pub actor: N,
    /// Q_φ1, Q_φ2: the twin critics (s, a) ↦ Q.
    pub qf: [N; 2],
    /// Q̄_φ1, Q̄_φ2: their target copies.
    pub qf_target: [N; 2],
    /// log κ (optimised in log space so κ stays positive).
    pub log_temperature: f32,
    /// The entropy the temperature steers toward.
    pub target_entropy: f32,
    actor_opt: Adam,
    qf_opt: [Adam; 2],
    temperature_opt: Adam,
    rng: ChaCha8Rng,
    ws: Workspace<N::Cache>,
    act_cache: N::Cache,
    /// Updates done so far.
    pub updates: u64,
}

impl Sac {
    /// MLP networks initialised from `seed` (PyTorch-style), target critics = critics.
    pub fn new(cfg: SacConfig, obs_dim: usize, act_dim: usize, seed: u64) -> Result<Self> {
        cfg.validate()?;
        let mut init = ChaCha8Rng::seed_from_u64(seed);
        let sizes = |i: usize, o: usize| [vec![i], cfg.hidden.clone(), vec![o]].concat();
        let net =
            |o: &[usize], init: &mut ChaCha8Rng| Mlp::new(o, init).with_precision(cfg.precision);
        let actor = net(&sizes(obs_dim, 2 * act_dim), &mut init);
        let qf1 = net(&sizes(obs_dim + act_dim, 1), &mut init);
        let qf2 = net(&sizes(obs_dim + act_dim, 1), &mut init);
        Sac::from_nets(cfg, obs_dim, act_dim, [actor, qf1, qf2], seed)
    }
}

impl<N: Net> Sac<N> {
    /// The agent with each network converted by `f`: optimiser states, temperature, random
    /// stream and update count kept, caches fresh.
    pub fn map_nets<M: Net>(self, f: impl Fn(N) -> M) -> Sac<M> {
        let [q1, q2] = self.qf;
        let [t1, t2] = self.qf_target;
        Sac {
            cfg: self.cfg,
            obs_dim: self.obs_dim,
            act_dim: self.act_dim,
            actor: f(self.actor),
            qf: [f(q1), f(q2)],
            qf_target: [f(t1), f(t2)],
            log_temperature: self.log_temperature,
            target_entropy: self.target_entropy,
            actor_opt: self.actor_opt,
            qf_opt: self.qf_opt,
            temperature_opt: self.temperature_opt,
            rng: self.rng,
            ws: Workspace::default(),
            act_cache: M::Cache::default(),
            updates: self.updates,
        }
    }

    /// An agent with these initial networks ([actor, critic 1, critic 2]); target critics =
    /// critics; the agent's own random stream from `seed`.
    pub fn from_nets(
        cfg: SacConfig,
        obs_dim: usize,
        act_dim: usize,
        [actor, qf1, qf2]: [N; 3],
        seed: u64,
    ) -> Result<Self> {
        cfg.validate()?;
        let mut rng = ChaCha8Rng::seed_from_u64(seed);
        rng.set_stream(1);
        Ok(Sac {
            target_entropy: cfg.target_entropy.unwrap_or(-(act_dim as f64)) as f32,
            log_temperature: (cfg.init_temperature as f32).ln(),
            actor_opt: Adam::new(actor.n_params(), cfg.lr_actor as f32),
            qf_opt: [
                Adam::new(qf1.n_params(), cfg.lr_critic as f32),
                Adam::new(qf2.n_params(), cfg.lr_critic as f32),
            ],
            temperature_opt: Adam::new(1, cfg.lr_temperature as f32),
            qf_target: [qf1.clone(), qf2.clone()],
            actor,
            qf: [qf1, qf2],
            rng,
            ws: Workspace::default(),
            act_cache: N::Cache::default(),
            updates: 0,
            obs_dim,
            act_dim,
            cfg,
        })
    }

    /// κ.
    pub fn temperature(&self) -> f32 {
        self.log_temperature.exp()
    }

    fn log_std_bounds(&self) -> (f32, f32) {
        (self.cfg.log_std_min as f32, self.cfg.log_std_max as f32)
    }

    /// Action for one observation: tanh(μ) when `deterministic`, else a sample.
    pub fn act(&mut self, obs: &[f32], deterministic: bool, out: &mut [f32]) {
        let a = self.act_dim;
        self.actor.forward(obs, 1, &mut self.act_cache);
        let noise: Vec<f32> = if deterministic {
            vec![0.0; a]
        } else {
            (0..a)
                .map(|_| StandardNormal.sample(&mut self.rng))
                .collect()
        };
        let mut lp = [0.0];
        squashed_gaussian::sample(
            self.act_cache.output(),
            a,
            self.log_std_bounds(),
            &noise,
            out,
            &mut lp,
        );
    }

    /// Fresh actions a ~ π(·|s) for the batch `obs` into ws.action / ws.log_pi (ws.actor holds
    /// the forward pass, ws.noise the ε).
    fn sample_actions(&mut self, obs: &[f32], batch: usize) {
        let a = self.act_dim;
        self.actor.forward(obs, batch, &mut self.ws.actor);
        self.ws.noise.resize(batch * a, 0.0);
        for n in self.ws.noise.iter_mut() {
            *n = StandardNormal.sample(&mut self.rng);
        }
        self.ws.action.resize(batch * a, 0.0);
        self.ws.log_pi.resize(batch, 0.0);
        let bounds = self.log_std_bounds();
        squashed_gaussian::sample(
            self.ws.actor.output(),
            a,
            bounds,
            &self.ws.noise,
            &mut self.ws.action,
            &mut self.ws.log_pi,
        );
    }

    /// ws.sa = [obs, ws.action] row by row.
    fn concat_obs_action(&mut self, obs: &[f32], action: &[f32], batch: usize) {
        let (o, a) = (self.obs_dim, self.act_dim);
        self.ws.sa.resize(batch * (o + a), 0.0);
        for b in 0..batch {
            let row = &mut self.ws.sa[b * (o + a)..(b + 1) * (o + a)];
            row[..o].copy_from_slice(&obs[b * o..(b + 1) * o]);
            row[o..].copy_from_slice(&action[b * a..(b + 1) * a]);
        }
    }

    /// One update on `batch`: critics, actor, temperature, targets.
    pub fn update(&mut self, batch: &Batch) -> Result<UpdateMeans> {
        self.updates += 1;
        let (critic_loss, _q_mean) = self.critic_loss(batch)?;
        if self.updates <= self.cfg.actor_burn_in as u64 {
            self.soft_update();
            // The actor has not moved: its loss and entropy are not measured in the burn-in.
            return Ok(UpdateMeans {
                critic_loss,
                actor_loss: 0.0,
                temperature_loss: 0.0,
                temperature: self.temperature() as f64,
                entropy: 0.0,
            });
        }
        let (actor_loss, entropy) = self.actor_loss(batch)?;
        let temperature_loss = self.temperature_loss(entropy)?;
        self.soft_update();
        Ok(UpdateMeans {
            critic_loss,
            actor_loss,
            temperature_loss,
            temperature: self.temperature() as f64,
            entropy,
        })
    }

    /// Eqs. (td_target_time), (critic_loss_time): y = r + γ(1 − done)[min_j Q̄_j(s′, a′) − κ log π(a′|s′)]
    /// (γ is the transition's own discount: γ^m for an m-step transition),
    /// L_Q = ½ Σ_i E[(Q_i(s, a) − y)²]; one Adam step for each critic. Returns (L_Q, mean Q1).
    pub fn critic_loss(&mut self, batch: &Batch) -> Result<(f64, f64)> {
        let n = batch.size;
        let kappa = self.temperature();
        self.sample_actions(&batch.next_obs, n);
        let next_action = std::mem::take(&mut self.ws.action);
        self.concat_obs_action(&batch.next_obs, &next_action, n);
        self.ws.action = next_action;
        for (target, cache) in self.qf_target.iter().zip(&mut self.ws.q) {
            target.forward(&self.ws.sa, n, cache);
        }
        self.ws.y.resize(n, 0.0);
        for b in 0..n {
            let q_next =
                self.ws.q[0].output()[b].min(self.ws.q[1].output()[b]) - kappa * self.ws.log_pi[b];
            self.ws.y[b] = batch.reward[b] + batch.discount[b] * (1.0 - batch.done[b]) * q_next;
        }

        self.concat_obs_action(&batch.obs, &batch.act, n);
        let mut loss = 0.0f64;
        let ws = &mut self.ws;
        for ((critic, cache), g) in self.qf.iter().zip(&mut ws.q).zip(&mut ws.g_q) {
            critic.forward(&ws.sa, n, cache);
            // One ∂L/∂Q buffer serves both critics: each backward is done before the next.
            let d_q = &mut ws.d_q[0];
            d_q.resize(n, 0.0);
            for ((d, &q), &y) in d_q.iter_mut().zip(&cache.output()[..n]).zip(&ws.y) {
                let err = q - y;
                loss += 0.5 * (err as f64).powi(2) / n as f64;
                *d = err / n as f32;
            }
            g.clear();
            g.resize(critic.n_params(), 0.0);
            critic.backward(cache, d_q, Some(g), None);
        }
        let q_mean = ws.q[0].output()[..n]
            .iter()
            .fold(0.0f64, |m, &q| m + q as f64 / n as f64);
        check_finite(loss, "critic loss", self.updates)?;
        check_finite(
            norm_sq(&ws.g_q[0]) + norm_sq(&ws.g_q[1]),
            "critic gradient",
            self.updates,
        )?;
        for ((opt, critic), g) in self.qf_opt.iter_mut().zip(&mut self.qf).zip(&ws.g_q) {
            opt.step(critic.params_mut(), g);
        }
        for (i, critic) in self.qf.iter().enumerate() {
            let what = format!("critic {} parameters", i + 1);
            check_all_finite(critic.params(), &what, self.updates)?;
        }
        Ok((loss, q_mean))
    }

    /// Eq. (actor_loss_time): L_π = E[κ log π(a|s) − Q(s, a)], a ~ π(·|s) reparameterised, Q the
    /// minimum of the twin critics (or Q1, see [`SacConfig::actor_uses_min_q`]); one Adam step.
    /// The critics are differentiated for their input only. Returns (L_π, −mean log π).
    pub fn actor_loss(&mut self, batch: &Batch) -> Result<(f64, f64)> {
        let (n, o, a) = (batch.size, self.obs_dim, self.act_dim);
        let kappa = self.temperature();
        self.sample_actions(&batch.obs, n);
        let action = std::mem::take(&mut self.ws.action);
        self.concat_obs_action(&batch.obs, &action, n);
        self.ws.action = action;
        for (critic, cache) in self.qf.iter().zip(&mut self.ws.q) {
            critic.forward(&self.ws.sa, n, cache);
        }
        let mut loss = 0.0f64;
        let mut entropy = 0.0f64;
        for d_q in &mut self.ws.d_q {
            d_q.resize(n, 0.0);
        }
        for b in 0..n {
            let (q1, q2) = (self.ws.q[0].output()[b], self.ws.q[1].output()[b]);
            let use_q1 = !self.cfg.actor_uses_min_q || q1 <= q2;
            let q = if use_q1 { q1 } else { q2 };
            loss += (kappa * self.ws.log_pi[b] - q) as f64 / n as f64;
            entropy -= self.ws.log_pi[b] as f64 / n as f64;
            self.ws.d_q[0][b] = if use_q1 { -1.0 / n as f32 } else { 0.0 };
            self.ws.d_q[1][b] = if use_q1 { 0.0 } else { -1.0 / n as f32 };
        }
        // ∂L/∂a through the critics (input gradients only); Q1 alone unless the minimum is used.
        self.ws.d_action.clear();
        self.ws.d_action.resize(n * a, 0.0);
        self.ws.d_sa.resize(n * (o + a), 0.0);
        let used = if self.cfg.actor_uses_min_q { 2 } else { 1 };
        let ws = &mut self.ws;
        for ((critic, cache), dq) in self.qf.iter().zip(&mut ws.q).zip(&ws.d_q).take(used) {
            critic.backward(cache, dq, None, Some(&mut ws.d_sa));
            for b in 0..n {
                for j in 0..a {
                    ws.d_action[b * a + j] += ws.d_sa[b * (o + a) + o + j];
                }
            }
        }
        let l2 = self.cfg.action_l2 as f32;
        if l2 > 0.0 {
            for (d, a) in self.ws.d_action.iter_mut().zip(&self.ws.action) {
                loss += (l2 * a * a) as f64 / n as f64;
                *d += 2.0 * l2 * a / n as f32;
            }
        }
        self.ws.d_log_pi.clear();
        self.ws.d_log_pi.resize(n, kappa / n as f32);
        self.ws.d_head.resize(n * 2 * a, 0.0);
        let bounds = self.log_std_bounds();
        squashed_gaussian::backward(
            self.ws.actor.output(),
            a,
            bounds,
            &self.ws.noise,
            &self.ws.action,
            &self.ws.d_action,
            &self.ws.d_log_pi,
            &mut self.ws.d_head,
        );
        self.ws.g_actor.clear();
        self.ws.g_actor.resize(self.actor.n_params(), 0.0);
        self.actor.backward(
            &mut self.ws.actor,
            &self.ws.d_head,
            Some(&mut self.ws.g_actor),
            None,
        );
        check_finite(loss, "actor loss", self.updates)?;
        check_finite(norm_sq(&self.ws.g_actor), "actor gradient", self.updates)?;
        self.actor_opt
            .step(self.actor.params_mut(), &self.ws.g_actor);
        check_all_finite(self.actor.params(), "actor parameters", self.updates)?;
        Ok((loss, entropy))
    }

    /// Eq. (temp_loss_general): L_κ = E[κ(−log π − H_tar)], differentiated in log κ
    /// (∂L/∂log κ = κ (H − H_tar) with H = −E log π from the actor phase); one Adam step.
    pub fn temperature_loss(&mut self, entropy: f64) -> Result<f64> {
        let kappa = self.temperature() as f64;
        let gap = entropy - self.target_entropy as f64;
        let loss = kappa * gap;
        check_finite(loss, "temperature loss", self.updates)?;
        let mut lt = [self.log_temperature];
        self.temperature_opt.step(&mut lt, &[(kappa * gap) as f32]);
        self.log_temperature = lt[0];
        check_finite(self.log_temperature as f64, "temperature", self.updates)?;
        Ok(loss)
    }

    /// Eq. (soft): φ̄_i ← η_s φ_i + (1 − η_s) φ̄_i.
    pub fn soft_update(&mut self) {
        let tau = self.cfg.tau as f32;
        for (target, critic) in self.qf_target.iter_mut().zip(&self.qf) {
            target.soft_update_from(critic, tau);
        }
    }
}

impl<N: Net + super::checkpoint::Persist> super::checkpoint::Persist for Sac<N> {
    fn save_to(&self, ck: &mut super::checkpoint::Checkpoint, p: &str) {
        self.actor.save_to(ck, &format!("{p}.actor"));
        // Tensor names qf1, qf2 (and _target, _opt) as checkpoints have always had them.
        for (i, q) in self.qf.iter().enumerate() {
            q.save_to(ck, &format!("{p}.qf{}", i + 1));
        }
        for (i, q) in self.qf_target.iter().enumerate() {
            q.save_to(ck, &format!("{p}.qf{}_target", i + 1));
        }
        self.actor_opt.save_to(ck, &format!("{p}.actor_opt"));
        for (i, opt) in self.qf_opt.iter().enumerate() {
            opt.save_to(ck, &format!("{p}.qf{}_opt", i + 1));
        }
        self.temperature_opt
            .save_to(ck, &format!("{p}.temperature_opt"));
        ck.put_f32(&format!("{p}.log_temperature"), &[self.log_temperature]);
        self.rng.save_to(ck, &format!("{p}.rng"));
        ck.put_u64(&format!("{p}.updates"), self.updates);
    }
    fn load_from(&mut self, ck: &super::checkpoint::Checkpoint, p: &str) -> Result<()> {
        self.actor.load_from(ck, &format!("{p}.actor"))?;
        for (i, q) in self.qf.iter_mut().enumerate() {
            q.load_from(ck, &format!("{p}.qf{}", i + 1))?;
        }
        for (i, q) in self.qf_target.iter_mut().enumerate() {
            q.load_from(ck, &format!("{p}.qf{}_target", i + 1))?;
        }
        self.actor_opt.load_from(ck, &format!("{p}.actor_opt"))?;
        for (i, opt) in self.qf_opt.iter_mut().enumerate() {
            opt.load_from(ck, &format!("{p}.qf{}_opt", i + 1))?;
        }
        self.temperature_opt
            .load_from(ck, &format!("{p}.temperature_opt"))?;
        self.log_temperature = ck.f32(&format!("{p}.log_temperature"), Some(1))?[0];
        self.rng.load_from(ck, &format!("{p}.rng"))?;
        self.updates = ck.u64(&format!("{p}.updates"))?;
        Ok(())
    }
}

/// SAC in the learners' registry (`sac`): MLP networks on the paper's observation.
pub struct SacAlgorithm;

/// Writes a SAC agent's five networks (each by `tensors`) and its temperature to `path`.
pub fn save_sac_like<N: Net>(
    path: &Path,
    agent: &Sac<N>,
    tensors: fn(&str, &N, &mut Tensors),
) -> Result<()> {
    let mut t = Tensors::new();
    for (name, net) in [
        ("actor", &agent.actor),
        ("qf1", &agent.qf[0]),
        ("qf2", &agent.qf[1]),
        ("qf1_target", &agent.qf_target[0]),
        ("qf2_target", &agent.qf_target[1]),
    ] {
        tensors(name, net, &mut t);
    }
    t.insert(
        "log_temperature".into(),
        F32Tensor::vector(&[agent.log_temperature]),
    );
    store::save(path, &t)
}

/// SAC's handle in the learners' registry.
pub const SAC: super::Algo = super::Algo::of(&SacAlgorithm);

/// The checkpoint key of a SAC agent's networks, optimisers and temperature (R-SAC's too).
pub const CHECKPOINT_KEY: &str = "sac";

super::algo::hyperparams!(SacConfig, SAC);

impl super::algo::Algorithm for SacAlgorithm {
    type Config = SacConfig;
    type Agent = Sac;
    const NAME: &'static str = "sac";

    fn deterministic(mu: f32) -> f32 {
        mu.tanh()
    }
    fn actor_outputs(act_dim: usize) -> usize {
        2 * act_dim
    }
    fn train<E: uav_isac_sim::env::Env + Clone + 'static>(
        cfg: &SacConfig,
        env: &E,
        max_steps: usize,
        seed: u64,
        hooks: super::driver::Hooks,
    ) -> Result<super::driver::Trained<Sac>> {
        use super::driver::{drive, Trained};
        use learner::SacLearner;
        let agent = Sac::new(cfg.clone(), env.obs_dim(), env.act_dim(), seed)?;
        let validation = agent.cfg.validation.clone();
        match cfg.network {
            SacNetwork::Mlp => {
                let learner = SacLearner::new(SAC, agent, env.clone(), seed, max_steps);
                drive(learner, env.clone(), &validation, max_steps, hooks)
            }
            SacNetwork::CandleMlp => {
                let agent = agent.map_nets(|m| crate::nn::CandleNet::from_mlp(&m));
                let learner = SacLearner::new(SAC, agent, env.clone(), seed, max_steps);
                let t = drive(learner, env.clone(), &validation, max_steps, hooks)?;
                Ok(Trained {
                    agent: t.agent.map_nets(|n| n.to_mlp()),
                    final_policy: t.final_policy,
                    records: t.records,
                    resumed_at: t.resumed_at,
                })
            }
        }
    }
    fn policy(agent: &Sac) -> super::policy::LearnedPolicy {
        super::policy::LearnedPolicy::new(SAC, agent.actor.clone(), agent.act_dim)
    }
    fn save(agent: &Sac, path: &std::path::Path) -> Result<()> {
        save_sac_like(path, agent, crate::nn::store::mlp_tensors)
    }
    fn policy_tensors(
        cfg: &SacConfig,
        obs_dim: usize,
        act_dim: usize,
    ) -> Vec<super::algo::TensorSpec> {
        use super::algo::{mlp_sizes, mlp_tensors};
        let mut t = mlp_tensors("actor", &mlp_sizes(obs_dim, &cfg.hidden, 2 * act_dim));
        let critic = mlp_sizes(obs_dim + act_dim, &cfg.hidden, 1);
        for p in ["qf1", "qf2", "qf1_target", "qf2_target"] {
            t.extend(mlp_tensors(p, &critic));
        }
        t.push(("log_temperature".into(), vec![1], true));
        t
    }
    fn load_policy(
        _cfg: &SacConfig,
        shape: &super::policy::PolicyShape,
        tensors: &crate::nn::store::Tensors,
        path: &std::path::Path,
    ) -> Result<super::policy::LearnedPolicy> {
        super::policy::LearnedPolicy::load_mlp(shape, tensors, path)
    }
}
