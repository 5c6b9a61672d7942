//! Advantage actor-critic (A2C, Section IV-A's baseline): on-policy, the same state, action and
//! reward as SAC, no entropy regularisation by default. Gaussian policy with a
//! state-independent log σ, n-step returns with optional GAE(λ), value-loss coefficient, global
//! gradient-norm clipping, RMSprop (Stable-Baselines3's A2C recipe).

pub mod learner;

use rand::SeedableRng;
use rand_chacha::ChaCha8Rng;
use rand_distr::{Distribution, StandardNormal};
use serde::{Deserialize, Serialize};

use super::curve::UpdateMeans;
use super::validation::Validation;
use super::{check_all_finite, check_finite, check_precision, hyper_err};
use crate::error::Result;
use crate::nn::norm::RunningNorm;
use crate::nn::{GradClip, Mlp, MlpCache, Precision, RmsProp};

const HALF_LN_2PI: f32 = 0.918_938_5;

/// Every A2C hyperparameter, defaults from Stable-Baselines3 except the entropy coefficient
/// (0: the paper's A2C has no entropy regularisation).
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
#[serde(default, deny_unknown_fields)]
pub struct A2cConfig {
    /// Hidden layer widths of the policy and value networks (ReLU).
    pub hidden: Vec<usize>,
    /// RMSprop learning rate.
    pub lr: f64,
    /// γ, discount factor.
    pub gamma: f64,
    /// λ of generalised advantage estimation (1 = plain n-step returns).
    pub gae_lambda: f64,
    /// Steps per environment copy between updates.
    pub n_steps: usize,
    /// Environment copies stepping in lockstep.
    pub n_envs: usize,
    /// Weight of the value loss.
    pub vf_coef: f64,
    /// Weight of the entropy bonus.
    pub ent_coef: f64,
    /// Global gradient-norm clip.
    pub max_grad_norm: f64,
    /// RMSprop smoothing constant α.
    pub rms_alpha: f64,
    /// RMSprop ε.
    pub rms_eps: f64,
    /// Initial state-independent log σ.
    pub log_std_init: f64,
    /// Normalise advantages per update batch.
    pub normalize_advantage: bool,
    /// Normalise observations by running mean and variance (Stable-Baselines3's VecNormalize),
    /// clipped to ±10; the statistics are saved with the policy.
    #[serde(skip_serializing_if = "is_false")]
    pub normalize_obs: bool,
    /// Scale rewards by the running standard deviation of the discounted return (VecNormalize's
    /// `norm_reward`), clipped to ±10.
    #[serde(skip_serializing_if = "is_false")]
    pub normalize_reward: bool,
    /// Anneal the learning rate linearly from `lr` to 0 over the run (Stable-Baselines3's
    /// linear schedule), so late updates cannot undo a learned policy.
    #[serde(skip_serializing_if = "is_false")]
    pub lr_anneal: bool,
    /// Periodic evaluation on validation episodes and best-policy selection (off by default).
    #[serde(skip_serializing_if = "Validation::is_off")]
    pub validation: Validation,
    /// Matrix products of the training updates: `f32`, or `bf16` operands with f32 sums on
    /// the CPU's AMX unit (an error where the CPU has none); see docs/MODEL.md.
    #[serde(skip_serializing_if = "Precision::is_f32")]
    pub precision: Precision,
}

/// Off-by-default options are left out of the serialised form, so adding one does not change
/// the job ids of existing sweeps.
fn is_false(b: &bool) -> bool {
    !*b
}

impl Default for A2cConfig {
    /// The measured defaults (docs/MODEL.md, "A2C details"): Stable-Baselines3's recipe with
    /// 16 environments, γ = 0.95, a linearly annealed learning rate and the best-validated
    /// policy.
    fn default() -> Self {
        A2cConfig {
            n_envs: 16,
            gamma: 0.95,
            lr_anneal: true,
            validation: Validation {
                every_episodes: 1000,
                episodes: 20,
                keep_best: true,
            },
            ..A2cConfig::sb3()
        }
    }
}

impl A2cConfig {
    /// Stable-Baselines3's A2C with no entropy bonus: the paper's A2C as first run here, before
    /// the defaults were measured for time to quality (CHANGELOG.md).
    pub fn sb3() -> Self {
        A2cConfig {
            hidden: vec![64, 64],
            lr: 7e-4,
            gamma: 0.99,
            gae_lambda: 1.0,
            n_steps: 5,
            n_envs: 8,
            vf_coef: 0.5,
            ent_coef: 0.0,
            max_grad_norm: 0.5,
            rms_alpha: 0.99,
            rms_eps: 1e-5,
            log_std_init: 0.0,
            normalize_advantage: false,
            normalize_obs: false,
            normalize_reward: false,
            lr_anneal: false,
            validation: Validation::OFF,
            precision: Precision::F32,
        }
    }

    /// Checks every value and whether this machine can train at `precision`.
    pub fn validate(&self) -> Result<()> {
        self.validate_values()?;
        check_precision("a2c", self.precision)
    }

    /// Checks every value, whatever the machine; the error names `a2c.<parameter>` and the
    /// valid range. A job specification is checked so on any machine; [`A2cConfig::validate`]
    /// adds the machine before training.
    pub fn validate_values(&self) -> Result<()> {
        let e = |n: &str, v: &dyn std::fmt::Display, r: &str| Err(hyper_err("a2c", n, v, r));
        if self.hidden.is_empty() || self.hidden.iter().any(|&h| h == 0 || h > 8192) {
            return e(
                "hidden",
                &format!("{:?}", self.hidden),
                "one or more widths in 1..=8192",
            );
        }
        if !(self.lr > 0.0 && self.lr < 1.0) {
            return e("lr", &self.lr, "must lie in (0, 1)");
        }
        if !(self.gamma > 0.0 && self.gamma <= 1.0) {
            return e("gamma", &self.gamma, "must lie in (0, 1]");
        }
        if !(0.0..=1.0).contains(&self.gae_lambda) {
            return e("gae_lambda", &self.gae_lambda, "must lie in [0, 1]");
        }
        if self.n_steps == 0 || self.n_envs == 0 {
            return e("n_steps", &self.n_steps, "n_steps and n_envs must be >= 1");
        }
        for (n, v) in [("vf_coef", self.vf_coef), ("ent_coef", self.ent_coef)] {
            if !(v >= 0.0 && v.is_finite()) {
                return e(n, &v, "must be finite and >= 0");
            }
        }
        if !(self.max_grad_norm > 0.0) {
            return e("max_grad_norm", &self.max_grad_norm, "must be > 0");
        }
        if !(self.rms_alpha > 0.0 && self.rms_alpha < 1.0) {
            return e("rms_alpha", &self.rms_alpha, "must lie in (0, 1)");
        }
        if !(self.rms_eps > 0.0) {
            return e("rms_eps", &self.rms_eps, "must be > 0");
        }
        if !self.log_std_init.is_finite() {
            return e("log_std_init", &self.log_std_init, "must be finite");
        }
        self.validation.validate("a2c")
    }
}

/// One on-policy batch: n_steps × n_envs rows.
#[derive(Debug, Clone, Default)]
pub struct Rollout {
    /// Rows (n_steps × n_envs).
    pub size: usize,
    /// The observations, row-major.
    pub obs: Vec<f32>,
    /// The sampled (unclipped) actions.
    pub actions: Vec<f32>,
    /// Return targets for the value function.
    pub returns: Vec<f32>,
    /// Advantage estimates (GAE), one per row.
    pub advantages: Vec<f32>,
}

/// An A2C agent: actor, value network, log σ, optimisers and its own RNG.
#[derive(Debug, Clone)]
pub struct A2c {
    /// Its hyperparameters.
    pub cfg: A2cConfig,
    /// Length of an observation.
    pub obs_dim: usize,
    /// Length of an action.
    pub act_dim: usize,
    /// s ↦ μ.
    pub actor: Mlp,
    /// State-independent log σ.
    pub log_std: Vec<f32>,
    /// s ↦ V(s).
    pub value: Mlp,
    actor_opt: RmsProp,
    log_std_opt: RmsProp,
    value_opt: RmsProp,
    rng: ChaCha8Rng,
    actor_cache: MlpCache,
    value_cache: MlpCache,
    g_actor: Vec<f32>,
    g_log_std: Vec<f32>,
    g_value: Vec<f32>,
    d_mu: Vec<f32>,
    d_v: Vec<f32>,
    /// Observation statistics when `normalize_obs`.
    pub obs_norm: Option<RunningNorm>,
    /// Updates done so far.
    pub updates: u64,
}

impl A2c {
    /// Sets the learning rate of every optimiser to `cfg.lr · fraction` (annealing).
    pub fn set_lr_fraction(&mut self, fraction: f64) {
        let lr = (self.cfg.lr * fraction) as f32;
        for opt in [
            &mut self.actor_opt,
            &mut self.log_std_opt,
            &mut self.value_opt,
        ] {
            opt.lr = lr;
        }
    }

    /// Fresh networks for `obs_dim` → `act_dim` from `seed`; `cfg` is checked first.
    pub fn new(cfg: A2cConfig, obs_dim: usize, act_dim: usize, seed: u64) -> Result<Self> {
        cfg.validate()?;
        let mut init = ChaCha8Rng::seed_from_u64(seed);
        let sizes = |i: usize, o: usize| [vec![i], cfg.hidden.clone(), vec![o]].concat();
        let mut actor = Mlp::new(&sizes(obs_dim, act_dim), &mut init);
        // Small initial means, as SB3's orthogonal init with gain 0.01 on the policy head.
        actor.scale_last_layer(0.01);
        let actor = actor.with_precision(cfg.precision);
        let value = Mlp::new(&sizes(obs_dim, 1), &mut init).with_precision(cfg.precision);
        let mut rng = ChaCha8Rng::seed_from_u64(seed);
        rng.set_stream(1);
        let (lr, a, eps) = (cfg.lr as f32, cfg.rms_alpha as f32, cfg.rms_eps as f32);
        Ok(A2c {
            actor_opt: RmsProp::new(actor.n_params(), lr, a, eps),
            log_std_opt: RmsProp::new(act_dim, lr, a, eps),
            value_opt: RmsProp::new(value.n_params(), lr, a, eps),
            log_std: vec![cfg.log_std_init as f32; act_dim],
            actor,
            value,
            rng,
            actor_cache: MlpCache::default(),
            value_cache: MlpCache::default(),
            g_actor: vec![],
            g_log_std: vec![],
            g_value: vec![],
            d_mu: vec![],
            d_v: vec![],
            obs_norm: cfg.normalize_obs.then(|| RunningNorm::new(obs_dim)),
            updates: 0,
            obs_dim,
            act_dim,
            cfg,
        })
    }

    /// Actions for `batch` observations: μ when `deterministic`, else μ + σ ε (unclipped; the
    /// caller clips to the action box).
    pub fn act(&mut self, obs: &[f32], batch: usize, deterministic: bool, out: &mut [f32]) {
        self.actor.forward(obs, batch, &mut self.actor_cache);
        let a = self.act_dim;
        for (i, (o, mu)) in out.iter_mut().zip(self.actor_cache.output()).enumerate() {
            let e: f32 = if deterministic {
                0.0
            } else {
                StandardNormal.sample(&mut self.rng)
            };
            *o = mu + self.log_std[i % a].exp() * e;
        }
    }

    /// Raw observations → the network's inputs (normalised when `normalize_obs`).
    pub fn prepare(&self, raw: &[f32], out: &mut [f32]) {
        match &self.obs_norm {
            Some(n) => n.apply(raw, out),
            None => out.copy_from_slice(raw),
        }
    }

    /// V(s) for `batch` observations.
    pub fn values(&mut self, obs: &[f32], batch: usize, out: &mut [f32]) {
        self.value.forward(obs, batch, &mut self.value_cache);
        out.copy_from_slice(self.value_cache.output());
    }

    /// One update: L = −E[A log π(a|s)] + c_v E[(V(s) − R)²] − c_e H[π]; gradients clipped to a
    /// global norm, one RMSprop step.
    // The batch index runs over several arrays at once (actions, advantages, the heads).
    #[allow(clippy::needless_range_loop)]
    pub fn update(&mut self, r: &Rollout) -> Result<UpdateMeans> {
        self.updates += 1;
        let (n, a) = (r.size, self.act_dim);
        let nf = n as f32;
        let mut adv = r.advantages.clone();
        if self.cfg.normalize_advantage && n > 1 {
            let m = adv.iter().sum::<f32>() / nf;
            let s = (adv.iter().map(|x| (x - m) * (x - m)).sum::<f32>() / (nf - 1.0)).sqrt();
            adv.iter_mut().for_each(|x| *x = (*x - m) / (s + 1e-8));
        }
        self.actor.forward(&r.obs, n, &mut self.actor_cache);
        self.d_mu.resize(n * a, 0.0);
        self.g_log_std.clear();
        self.g_log_std.resize(a, 0.0);
        let mut policy_loss = 0.0f64;
        for b in 0..n {
            let mut log_pi = 0.0;
            for j in 0..a {
                let (mu, ls) = (self.actor_cache.output()[b * a + j], self.log_std[j]);
                let inv_var = (-2.0 * ls).exp();
                let diff = r.actions[b * a + j] - mu;
                log_pi += -0.5 * diff * diff * inv_var - ls - HALF_LN_2PI;
                // ∂(−A log π)/∂μ = −A (a − μ)/σ²; ∂/∂log σ = −A ((a − μ)²/σ² − 1).
                self.d_mu[b * a + j] = -adv[b] * diff * inv_var / nf;
                self.g_log_std[j] += -adv[b] * (diff * diff * inv_var - 1.0) / nf;
            }
            policy_loss -= (adv[b] * log_pi) as f64 / n as f64;
        }
        let entropy: f64 = self
            .log_std
            .iter()
            .map(|&ls| ls as f64 + 0.5 + HALF_LN_2PI as f64)
            .sum();
        let ent_coef = self.cfg.ent_coef as f32;
        self.g_log_std.iter_mut().for_each(|g| *g -= ent_coef);

        self.value.forward(&r.obs, n, &mut self.value_cache);
        self.d_v.resize(n, 0.0);
        let mut value_loss = 0.0f64;
        let vf = self.cfg.vf_coef as f32;
        for b in 0..n {
            let err = self.value_cache.output()[b] - r.returns[b];
            value_loss += (err as f64).powi(2) / n as f64;
            self.d_v[b] = 2.0 * vf * err / nf;
        }
        self.g_actor.clear();
        self.g_actor.resize(self.actor.n_params(), 0.0);
        self.actor.backward(
            &mut self.actor_cache,
            &self.d_mu,
            Some(&mut self.g_actor),
            None,
        );
        self.g_value.clear();
        self.g_value.resize(self.value.n_params(), 0.0);
        self.value.backward(
            &mut self.value_cache,
            &self.d_v,
            Some(&mut self.g_value),
            None,
        );

        let step = self.updates;
        check_finite(policy_loss, "policy loss", step)?;
        check_finite(value_loss, "value loss", step)?;
        let grad_norm = GradClip::clip(
            &mut [&mut self.g_actor, &mut self.g_log_std, &mut self.g_value],
            self.cfg.max_grad_norm as f32,
        );
        check_finite(grad_norm as f64, "gradient norm", step)?;
        self.actor_opt.step(&mut self.actor.params, &self.g_actor);
        self.log_std_opt.step(&mut self.log_std, &self.g_log_std);
        self.value_opt.step(&mut self.value.params, &self.g_value);
        check_all_finite(&self.actor.params, "policy parameters", step)?;
        check_all_finite(&self.log_std, "log-std parameters", step)?;
        check_all_finite(&self.value.params, "value parameters", step)?;
        Ok(UpdateMeans {
            critic_loss: value_loss,
            actor_loss: policy_loss,
            temperature_loss: f64::NAN,
            temperature: f64::NAN,
            entropy,
        })
    }
}

impl super::checkpoint::Persist for A2c {
    fn save_to(&self, ck: &mut super::checkpoint::Checkpoint, p: &str) {
        self.actor.save_to(ck, &format!("{p}.actor"));
        ck.put_f32(&format!("{p}.log_std"), &self.log_std);
        self.value.save_to(ck, &format!("{p}.value"));
        self.actor_opt.save_to(ck, &format!("{p}.actor_opt"));
        self.log_std_opt.save_to(ck, &format!("{p}.log_std_opt"));
        self.value_opt.save_to(ck, &format!("{p}.value_opt"));
        self.rng.save_to(ck, &format!("{p}.rng"));
        if let Some(n) = &self.obs_norm {
            n.save_to(ck, &format!("{p}.obs_norm"));
        }
        ck.put_u64(&format!("{p}.updates"), self.updates);
    }
    fn load_from(&mut self, ck: &super::checkpoint::Checkpoint, p: &str) -> Result<()> {
        self.actor.load_from(ck, &format!("{p}.actor"))?;
        let a = self.log_std.len();
        self.log_std
            .copy_from_slice(ck.f32(&format!("{p}.log_std"), Some(a))?);
        self.value.load_from(ck, &format!("{p}.value"))?;
        self.actor_opt.load_from(ck, &format!("{p}.actor_opt"))?;
        self.log_std_opt
            .load_from(ck, &format!("{p}.log_std_opt"))?;
        self.value_opt.load_from(ck, &format!("{p}.value_opt"))?;
        self.rng.load_from(ck, &format!("{p}.rng"))?;
        if let Some(n) = self.obs_norm.as_mut() {
            n.load_from(ck, &format!("{p}.obs_norm"))?;
        }
        self.updates = ck.u64(&format!("{p}.updates"))?;
        Ok(())
    }
}

/// A2C in the learners' registry (`a2c`): MLP networks on the paper's observation, `n_envs`
/// clones of the environment in lockstep.
pub struct A2cAlgorithm;

/// A2C's handle in the learners' registry.
pub const A2C: super::Algo = super::Algo::of(&A2cAlgorithm);

/// The checkpoint key of an A2C agent's networks and optimisers.
pub const CHECKPOINT_KEY: &str = "a2c";

super::algo::hyperparams!(A2cConfig, A2C);

impl super::algo::Algorithm for A2cAlgorithm {
    type Config = A2cConfig;
    type Agent = A2c;
    const NAME: &'static str = "a2c";

    fn deterministic(mu: f32) -> f32 {
        mu.clamp(-1.0, 1.0)
    }
    fn actor_outputs(act_dim: usize) -> usize {
        act_dim
    }
    /// Whole rollouts of n_steps × n_envs, at least `max_steps` steps. Validation (and the
    /// probe) run after the first update at which another `validation.every_episodes`
    /// episodes have finished; the validation return is stored in the latest record.
    fn train<E: uav_isac_sim::env::Env + Clone + 'static>(
        cfg: &A2cConfig,
        env: &E,
        max_steps: usize,
        seed: u64,
        hooks: super::driver::Hooks,
    ) -> Result<super::driver::Trained<A2c>> {
        let agent = A2c::new(cfg.clone(), env.obs_dim(), env.act_dim(), seed)?;
        let validation = agent.cfg.validation.clone();
        let learner = learner::A2cLearner::new(agent, env, seed);
        super::driver::drive(learner, env.clone(), &validation, max_steps, hooks)
    }
    /// Its actor and observation statistics.
    fn policy(agent: &A2c) -> super::policy::LearnedPolicy {
        let mut p = super::policy::LearnedPolicy::new(A2C, agent.actor.clone(), agent.act_dim);
        p.obs_norm = agent.obs_norm.as_ref().map(|n| n.frozen());
        p
    }
    /// The networks and log σ (and the observation statistics with `normalize_obs`).
    fn save(agent: &A2c, path: &std::path::Path) -> Result<()> {
        use crate::nn::store::{self, F32Tensor, Tensors};
        let mut t = Tensors::new();
        store::mlp_tensors("actor", &agent.actor, &mut t);
        store::mlp_tensors("value", &agent.value, &mut t);
        if let Some(n) = &agent.obs_norm {
            let frozen = n.frozen();
            t.insert("obs_norm.mean".into(), F32Tensor::vector(&frozen.mean));
            t.insert("obs_norm.std".into(), F32Tensor::vector(&frozen.std));
        }
        t.insert("log_std".into(), F32Tensor::vector(&agent.log_std));
        store::save(path, &t)
    }
    fn policy_tensors(
        cfg: &A2cConfig,
        obs_dim: usize,
        act_dim: usize,
    ) -> Vec<super::algo::TensorSpec> {
        use super::algo::{mlp_sizes, mlp_tensors};
        let mut t = mlp_tensors("actor", &mlp_sizes(obs_dim, &cfg.hidden, act_dim));
        t.extend(mlp_tensors("value", &mlp_sizes(obs_dim, &cfg.hidden, 1)));
        t.push(("log_std".into(), vec![act_dim], true));
        for stat in ["obs_norm.mean", "obs_norm.std"] {
            t.push((stat.into(), vec![obs_dim], cfg.normalize_obs));
        }
        t
    }
    fn load_policy(
        _cfg: &A2cConfig,
        shape: &super::policy::PolicyShape,
        tensors: &crate::nn::store::Tensors,
        path: &std::path::Path,
    ) -> Result<super::policy::LearnedPolicy> {
        super::policy::LearnedPolicy::load_mlp(shape, tensors, path)
    }
}
