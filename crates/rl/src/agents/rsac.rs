//! R-SAC (ours, not in the paper; docs/MODEL.md, "R-SAC"): SAC that learns a correction to the
//! KF-GREEDY planner (or to KF-LOOKAHEAD, `planner`), with networks whose size does not depend
//! on K.
//!
//! - **Residual on the planner** (Silver et al. 2018, "Residual Policy Learning"): the action is
//!   a [`Residual`](uav_isac_sim::baselines::kf_greedy::Residual) of the planner's decision
//!   (`uav_isac_sim::env::residual`). The actor's mean head starts at zero, so the untrained
//!   deterministic policy *is* the planner; the critics train alone for `actor_burn_in`
//!   updates before the actor moves, and keep-best validation keeps the planner-level policy
//!   until a better one is found.
//! - **Permutation-invariant networks** ([`SetNet`], Deep Sets): a shared encoder per user,
//!   mean- and max-pooled with the global features; one policy trains on a mix of K
//!   (`k_users_train`) and runs at any K.
//!
//! The update itself is [`Sac`]'s, on these networks; collection is SAC's ([`SacLearner`]).

use rand::SeedableRng;
use rand_chacha::ChaCha8Rng;
use serde::{Deserialize, Serialize};

use std::path::Path;

use super::algo::{mlp_tensors, TensorSpec};
use super::driver::{drive, Hooks, Trained};
use super::policy::LearnedPolicy;
use super::sac::learner::SacLearner;
use super::sac::{save_sac_like, Sac, SacConfig};
use super::validation::Validation;
use super::{check_precision, hyper_err};
use crate::error::{Error, Result, SimError};
use crate::nn::store::Tensors;
use crate::nn::{Precision, SetNet, SetShape};
use uav_isac_sim::baselines::kf_greedy::PlannerMargins;
use uav_isac_sim::env::residual::{
    self, KMix, ResidualBase, ResidualEnv, GLOBAL_ACTIONS, GLOBAL_FEATURES, USER_FEATURES,
};
use uav_isac_sim::env::Env;
use uav_isac_sim::params::SystemParams;

/// Every R-SAC hyperparameter: SAC's update, which R-SAC runs on its set networks, with the
/// set networks' width and the residual start's.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
#[serde(from = "RsacConfigFile", into = "RsacConfigFile")]
pub struct RsacConfig {
    /// The SAC update. Its hidden widths are the per-user encoder's and the head's (ReLU),
    /// actor and critics. A file sets the fields of [`RsacConfigFile`]; the others are fixed:
    /// `learning_starts` 0 (no uniform warm-up: the actor explores around the planner from
    /// the first step) and SAC's paper values ([`RsacConfig::validate_values`] refuses others).
    pub sac: SacConfig,
    /// E, width of a user's embedding (the pooled context is 2E: mean and max).
    pub embed: usize,
    /// Training episodes draw K uniformly from [lo, hi] (null: the parameters' k_users).
    pub k_users_train: Option<[usize; 2]>,
    /// Initial log σ of the actor (its bias): the exploration around the planner at the start.
    pub init_log_std: f64,
    /// The planner whose plan the residual corrects: `kf-greedy` or `kf-lookahead`.
    pub planner: ResidualBase,
    /// The margins of the planner's plans (the planning schemes' setting).
    pub margins: PlannerMargins,
}

impl Default for RsacConfig {
    fn default() -> Self {
        RsacConfig {
            sac: SacConfig {
                hidden: vec![64],
                gamma: 0.95,
                lr_actor: 3e-4,
                lr_critic: 1e-3,
                lr_temperature: 1e-3,
                tau: 0.01,
                batch_size: 128,
                buffer_size: 1_000_000,
                update_every: 2,
                gradient_steps: 1,
                init_temperature: 0.05,
                target_entropy: None,
                actor_burn_in: 1000,
                action_l2: 0.1,
                validation: Validation {
                    every_episodes: 10,
                    episodes: 20,
                    keep_best: true,
                },
                precision: Precision::F32,
                ..fixed_sac()
            },
            embed: 32,
            k_users_train: None,
            init_log_std: -1.5,
            planner: ResidualBase::KfGreedy,
            margins: PlannerMargins::default(),
        }
    }
}

/// The SAC configuration whose fields R-SAC does not expose: SAC's paper values, and no
/// uniform warm-up.
fn fixed_sac() -> SacConfig {
    SacConfig {
        learning_starts: 0,
        ..SacConfig::paper()
    }
}

/// An R-SAC section as files and job specifications write it: its keys in this order, so the
/// job ids of R-SAC runs are those of every earlier version (`planner` is written only when it
/// is not the default). The SAC fields are [`SacConfig`]'s of the same name.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
#[serde(default, deny_unknown_fields)]
pub struct RsacConfigFile {
    /// Hidden widths of the per-user encoder and of the head (ReLU), actor and critics.
    hidden: Vec<usize>,
    /// E, width of a user's embedding.
    embed: usize,
    /// Training episodes draw K uniformly from [lo, hi] (null: the parameters' k_users).
    k_users_train: Option<[usize; 2]>,
    /// γ, discount factor.
    gamma: f64,
    /// Actor learning rate.
    lr_actor: f64,
    /// Critic learning rate.
    lr_critic: f64,
    /// Temperature learning rate.
    lr_temperature: f64,
    /// Soft-update coefficient of the target critics.
    tau: f64,
    /// Mini-batch size.
    batch_size: usize,
    /// Replay capacity.
    buffer_size: usize,
    /// Environment steps between update rounds.
    update_every: usize,
    /// Gradient steps per update round.
    gradient_steps: usize,
    /// κ_0, initial temperature.
    init_temperature: f64,
    /// Target entropy; `null` means −dim(A).
    target_entropy: Option<f64>,
    /// Initial log σ of the actor (its bias): the exploration around the planner at the start.
    init_log_std: f64,
    /// Updates that train the critics alone before the actor moves.
    actor_burn_in: usize,
    /// λ of the penalty λ·E‖a‖² that pulls the actor toward the zero residual (the planner).
    action_l2: f64,
    /// Periodic validation and best-policy selection.
    validation: Validation,
    /// Matrix products: `f32`, or `bf16` on AMX.
    precision: Precision,
    /// The planner the residual corrects: `kf-greedy` (default) or `kf-lookahead`.
    #[serde(skip_serializing_if = "ResidualBase::is_default")]
    planner: ResidualBase,
    /// The planner's margin on Γ_th, dB (the planning schemes' setting; written only when not
    /// the default 0).
    #[serde(skip_serializing_if = "is_default_sinr_margin")]
    planner_sinr_margin_db: f64,
    /// The planner's margin on SNR_th at the predicted target, dB (written only when not the
    /// default).
    #[serde(skip_serializing_if = "is_default_sensing_margin")]
    planner_sensing_margin_db: f64,
}

fn is_default_sinr_margin(v: &f64) -> bool {
    *v == PlannerMargins::default().planner_sinr_margin_db
}

fn is_default_sensing_margin(v: &f64) -> bool {
    *v == PlannerMargins::default().planner_sensing_margin_db
}

impl Default for RsacConfigFile {
    fn default() -> Self {
        RsacConfig::default().into()
    }
}

impl From<RsacConfig> for RsacConfigFile {
    fn from(c: RsacConfig) -> Self {
        let s = c.sac;
        RsacConfigFile {
            hidden: s.hidden,
            embed: c.embed,
            k_users_train: c.k_users_train,
            gamma: s.gamma,
            lr_actor: s.lr_actor,
            lr_critic: s.lr_critic,
            lr_temperature: s.lr_temperature,
            tau: s.tau,
            batch_size: s.batch_size,
            buffer_size: s.buffer_size,
            update_every: s.update_every,
            gradient_steps: s.gradient_steps,
            init_temperature: s.init_temperature,
            target_entropy: s.target_entropy,
            init_log_std: c.init_log_std,
            actor_burn_in: s.actor_burn_in,
            action_l2: s.action_l2,
            validation: s.validation,
            precision: s.precision,
            planner: c.planner,
            planner_sinr_margin_db: c.margins.planner_sinr_margin_db,
            planner_sensing_margin_db: c.margins.planner_sensing_margin_db,
        }
    }
}

impl From<RsacConfigFile> for RsacConfig {
    fn from(f: RsacConfigFile) -> Self {
        RsacConfig {
            sac: SacConfig {
                hidden: f.hidden,
                gamma: f.gamma,
                lr_actor: f.lr_actor,
                lr_critic: f.lr_critic,
                lr_temperature: f.lr_temperature,
                tau: f.tau,
                batch_size: f.batch_size,
                buffer_size: f.buffer_size,
                update_every: f.update_every,
                gradient_steps: f.gradient_steps,
                init_temperature: f.init_temperature,
                target_entropy: f.target_entropy,
                actor_burn_in: f.actor_burn_in,
                action_l2: f.action_l2,
                validation: f.validation,
                precision: f.precision,
                ..fixed_sac()
            },
            embed: f.embed,
            k_users_train: f.k_users_train,
            init_log_std: f.init_log_std,
            planner: f.planner,
            margins: PlannerMargins {
                planner_sinr_margin_db: f.planner_sinr_margin_db,
                planner_sensing_margin_db: f.planner_sensing_margin_db,
            },
        }
    }
}

impl RsacConfig {
    /// The training mix of K, if any.
    pub fn k_mix(&self) -> Option<KMix> {
        self.k_users_train.map(|[lo, hi]| KMix { lo, hi })
    }

    /// Checks every value and whether this machine can train at `precision`.
    pub fn validate(&self) -> Result<()> {
        self.validate_values()?;
        check_precision("rsac", self.sac.precision)
    }

    /// Checks every value, whatever the machine; the error names `rsac.<parameter>` and the
    /// valid range. A job specification is checked so on any machine; [`RsacConfig::validate`]
    /// adds the machine before training.
    pub fn validate_values(&self) -> Result<()> {
        let e = |n: &str, v: &dyn std::fmt::Display, r: &str| Err(hyper_err("rsac", n, v, r));
        if self.sac.hidden.is_empty() || self.sac.hidden.iter().any(|&h| h == 0 || h > 4096) {
            let h = format!("{:?}", self.sac.hidden);
            return e("hidden", &h, "one or more widths in 1..=4096");
        }
        if !(1..=4096).contains(&self.embed) {
            return e("embed", &self.embed, "valid range 1..=4096");
        }
        for (name, v) in [
            (
                "planner_sinr_margin_db",
                self.margins.planner_sinr_margin_db,
            ),
            (
                "planner_sensing_margin_db",
                self.margins.planner_sensing_margin_db,
            ),
        ] {
            if !(0.0..=20.0).contains(&v) {
                return e(name, &v, "valid range 0..=20 dB");
            }
        }
        if let Some([lo, hi]) = self.k_users_train {
            if !(1 <= lo && lo <= hi && hi <= 64) {
                let v = format!("[{lo}, {hi}]");
                return e("k_users_train", &v, "[lo, hi] with 1 <= lo <= hi <= 64");
            }
        }
        if !(self.init_log_std.is_finite() && (-20.0..=2.0).contains(&self.init_log_std)) {
            return e("init_log_std", &self.init_log_std, "must lie in [-20, 2]");
        }
        // The SAC fields a file cannot set are at their fixed values (else the file form,
        // and so the job id, would not say what trains).
        let exposed = RsacConfig::from(RsacConfigFile::from(self.clone()));
        if exposed.sac != self.sac {
            let fixed = fixed_sac();
            return e(
                "sac",
                &"a configuration",
                &format!(
                    "only the keys of an rsac section may differ from R-SAC's fixed SAC values \
                     (learning_starts {}, log_std_min {}, log_std_max {}, actor_uses_min_q {}, \
                     n_step {}, reward_scale {}, network mlp)",
                    fixed.learning_starts,
                    fixed.log_std_min,
                    fixed.log_std_max,
                    fixed.actor_uses_min_q,
                    fixed.n_step,
                    fixed.reward_scale
                ),
            );
        }
        // SAC's checks, their errors named as this section's keys.
        self.sac.validate_values().map_err(|err| match err {
            Error::Sim(SimError::InvalidParam {
                name,
                value,
                reason,
            }) => Error::param(&name.replacen("sac.", "rsac.", 1), value, reason),
            other => other,
        })
    }

    /// Fresh networks [actor, critic 1, critic 2] from `seed`. The actor's outputs are two
    /// groups (means, log σ), each [move and margin | one priority per user]; its means start
    /// at zero (the planner), its log σ at `init_log_std`. The critics read the action as
    /// extra inputs (global part) and row extras (each user's priority with its row).
    pub fn networks(&self, seed: u64) -> [SetNet; 3] {
        let mut init = ChaCha8Rng::seed_from_u64(seed);
        let shape = SetShape {
            global_dim: GLOBAL_FEATURES,
            row_dim: USER_FEATURES,
            extra_dim: 0,
            row_extra_dim: 0,
            groups: 2,
            global_out: GLOBAL_ACTIONS,
            row_out: 1,
        };
        let critic = SetShape {
            extra_dim: GLOBAL_ACTIONS,
            row_extra_dim: 1,
            groups: 1,
            global_out: 1,
            row_out: 0,
            ..shape
        };
        let mut net = |s: SetShape| {
            SetNet::new(s, &self.sac.hidden, self.embed, &mut init)
                .with_precision(self.sac.precision)
        };
        let mut actor = net(shape);
        let log_std = self.init_log_std as f32;
        for row in [false, true] {
            actor.init_outputs(row, 0, 0.0, Some(0.0));
            actor.init_outputs(row, 1, 0.0, Some(log_std));
        }
        let qf1 = net(critic);
        let qf2 = net(critic);
        [actor, qf1, qf2]
    }
}

/// R-SAC in the learners' registry (`rsac`): set networks on the residual ISAC environment,
/// whose policies run at any number of users.
pub struct RsacAlgorithm;

/// R-SAC's handle in the learners' registry.
pub const RSAC: super::Algo = super::Algo::of(&RsacAlgorithm);

super::algo::hyperparams!(RsacConfig, RSAC, sac);

impl super::algo::Algorithm for RsacAlgorithm {
    type Config = RsacConfig;
    type Agent = Sac<SetNet>;
    const NAME: &'static str = "rsac";
    const RUNS_AT_ANY_K: bool = true;

    fn deterministic(mu: f32) -> f32 {
        mu.tanh()
    }
    fn actor_outputs(act_dim: usize) -> usize {
        2 * act_dim
    }
    /// A tenth of SAC's, at least 1: it starts from the planner, and a step costs more (the
    /// planner plans every slot).
    fn derived_episodes(named: &std::collections::BTreeMap<String, usize>) -> Option<usize> {
        named
            .get(super::sac::SAC.name())
            .map(|&sac| (sac / 10).max(1))
    }
    /// The residual environment's, at the largest K of the training mix.
    fn dims(cfg: &RsacConfig, params: &SystemParams) -> Result<(usize, usize)> {
        let rows = cfg.k_mix().map_or(params.k_users, |m| m.hi);
        Ok((residual::obs_dim(rows), residual::act_dim(rows)))
    }
    fn train_isac(
        cfg: &RsacConfig,
        params: &SystemParams,
        max_steps: usize,
        seed: u64,
        hooks: Hooks,
    ) -> Result<Trained<Sac<SetNet>>> {
        let env =
            ResidualEnv::new(params.clone(), cfg.k_mix())?.correcting(cfg.planner, cfg.margins);
        Self::train(cfg, &env, max_steps, seed, hooks)
    }
    /// On the residual ISAC environment only: on another it is an error before any step.
    fn train<E: Env + Clone + 'static>(
        cfg: &RsacConfig,
        env: &E,
        max_steps: usize,
        seed: u64,
        hooks: Hooks,
    ) -> Result<Trained<Sac<SetNet>>> {
        cfg.validate()?;
        let nets = cfg.networks(seed);
        let rows = nets[0].rows_of(env.obs_dim());
        if rows.map(residual::act_dim) != Some(env.act_dim()) {
            return Err(Error::param(
                "algo",
                RsacAlgorithm::NAME,
                "R-SAC corrects the ISAC planner: it trains on the residual ISAC environment only",
            ));
        }
        let agent = Sac::from_nets(cfg.sac.clone(), env.obs_dim(), env.act_dim(), nets, seed)?;
        let validation = agent.cfg.validation.clone();
        let learner = SacLearner::new(RSAC, agent, env.clone(), seed, max_steps)
            .correcting(cfg.planner, cfg.margins);
        drive(learner, env.clone(), &validation, max_steps, hooks)
    }
    /// The actor on KF-GREEDY's plans: the agent alone does not say which planner it trained
    /// on. The training's own policies and [`RsacAlgorithm::load_policy`]'s correct the
    /// configured `planner`.
    fn policy(agent: &Sac<SetNet>) -> LearnedPolicy {
        LearnedPolicy::residual(RSAC, agent.actor.clone())
    }
    /// Each set network as its parts' layers.
    fn save(agent: &Sac<SetNet>, path: &Path) -> Result<()> {
        save_sac_like(path, agent, crate::nn::store::set_net_tensors)
    }
    fn policy_tensors(cfg: &RsacConfig, _obs: usize, _act: usize) -> Vec<TensorSpec> {
        let set = |prefix: &str, n: &SetNet| -> Vec<TensorSpec> {
            n.parts()
                .into_iter()
                .flat_map(|(part, m)| mlp_tensors(&format!("{prefix}.{part}"), &m.sizes))
                .collect()
        };
        let [actor, critic, _] = cfg.networks(0);
        let mut t = set("actor", &actor);
        for p in ["qf1", "qf2", "qf1_target", "qf2_target"] {
            t.extend(set(p, &critic));
        }
        t.push(("log_temperature".into(), vec![1], true));
        t
    }
    fn load_policy(
        cfg: &RsacConfig,
        _shape: &super::policy::PolicyShape,
        tensors: &Tensors,
        path: &Path,
    ) -> Result<LearnedPolicy> {
        let like = &cfg.networks(0)[0];
        let actor = crate::nn::store::set_net_from_tensors("actor", like, tensors, path)?;
        super::policy::check_finite_params(&actor.params, path)?;
        Ok(LearnedPolicy::residual(RSAC, actor).correcting(cfg.planner, cfg.margins))
    }
}
