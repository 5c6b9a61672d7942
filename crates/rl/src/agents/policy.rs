//! Trained policies and the inference path: a deterministic actor that needs no autograd graph
//! and acts on the ISAC environment as a [`Policy`]. It knows its learner only as a
//! [`Learner`] (a name and how a mean becomes an action), so the learner interface that returns
//! policies is not imported back (loading a run directory is `run_config`'s).

use std::path::Path;

use super::checkpoint::Persist;
use crate::error::{Error, Result};
use crate::nn::norm::FrozenNorm;
use crate::nn::store::{self, F32Tensor, Tensors};
use crate::nn::{Mlp, MlpCache, Net, SetNet, SetNetCache};
use uav_isac_sim::baselines::kf_greedy::PlannerMargins;
use uav_isac_sim::baselines::Policy;
use uav_isac_sim::env::residual::{self, Corrector, ResidualBase};
use uav_isac_sim::env::{Decision, Env, IsacEnv};

/// Fails, naming the file, when a loaded actor has a parameter that is not finite.
pub fn check_finite_params(params: &[f32], path: &Path) -> Result<()> {
    if params.iter().any(|p| !p.is_finite()) {
        return Err(Error::non_finite(
            "actor parameter",
            path.display().to_string(),
        ));
    }
    Ok(())
}

/// The learner that trained an actor, as the actor's policy needs it.
#[derive(Debug, Clone, Copy)]
pub struct Learner {
    /// The learner's registered name (`sac`, `a2c`, `rsac`, …).
    pub name: &'static str,
    /// The deterministic action component of an actor output: SAC's tanh(μ), A2C's clip(μ).
    pub deterministic: fn(f32) -> f32,
}

impl PartialEq for Learner {
    /// Registered names are unique, so the name identifies the learner.
    fn eq(&self, other: &Learner) -> bool {
        self.name == other.name
    }
}

/// What a run's `config.yaml` says a policy file holds: the learner and the actor's shape
/// (learners load their actors by it; `RunConfig::policy_shape` gives it).
#[derive(Debug, Clone)]
pub struct PolicyShape {
    /// The learner that trained the actor.
    pub learner: Learner,
    /// Layer sizes of an MLP actor (input, hidden layers, output).
    pub actor_sizes: Vec<usize>,
    /// Length of an observation.
    pub obs_dim: usize,
    /// Length of an action.
    pub act_dim: usize,
}

/// A network that can act as a trained policy: SAC's MLP actor, R-SAC's set actor.
pub trait ActorNet: Net + Persist {
    /// The deterministic policy of this actor as `learner` trained it (`act_dim`: the
    /// action's length).
    fn learned_policy(&self, learner: Learner, act_dim: usize) -> LearnedPolicy;
}

impl ActorNet for Mlp {
    fn learned_policy(&self, learner: Learner, act_dim: usize) -> LearnedPolicy {
        LearnedPolicy::new(learner, self.clone(), act_dim)
    }
}

impl ActorNet for crate::nn::CandleNet<crate::nn::CandleMlp> {
    fn learned_policy(&self, learner: Learner, act_dim: usize) -> LearnedPolicy {
        LearnedPolicy::new(learner, self.to_mlp(), act_dim)
    }
}

impl ActorNet for SetNet {
    fn learned_policy(&self, learner: Learner, _act_dim: usize) -> LearnedPolicy {
        LearnedPolicy::residual(learner, self.clone())
    }
}

/// The actor's network: an MLP on the paper's observation, or R-SAC's set network on the
/// residual observation (with the planner it corrects).
#[derive(Debug, Clone)]
pub enum Network {
    /// An MLP actor (SAC, A2C).
    Mlp(Mlp),
    /// R-SAC's set actor.
    Set(SetNet),
}

/// A trained actor acting deterministically: tanh(μ) for SAC and R-SAC, clip(μ) for A2C.
#[derive(Debug, Clone)]
pub struct LearnedPolicy {
    /// The learner that trained the actor (it says how a mean becomes an action).
    pub learner: Learner,
    /// The actor's network.
    pub actor: Network,
    /// Observation mean and standard deviation when the agent normalised its inputs.
    pub obs_norm: Option<FrozenNorm>,
    net_obs: Vec<f32>,
    act_dim: usize,
    cache: MlpCache,
    set_cache: SetNetCache,
    /// R-SAC's planner and its plan of the slot.
    corrector: Corrector,
    obs: Vec<f32>,
    action: Vec<f32>,
}

/// The two policies a run directory holds.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Hash)]
pub enum PolicyFile {
    /// `policy.safetensors`: the whole agent the run returned (keep-best's snapshot when
    /// validation kept one); what evaluation, traces and snapshots load.
    Returned,
    /// `final_policy.safetensors`: the actor as training ended (and its observation
    /// statistics), to judge beside the returned one.
    Final,
}

impl PolicyFile {
    /// The file's name in a run directory.
    pub fn file_name(self) -> &'static str {
        match self {
            PolicyFile::Returned => "policy.safetensors",
            PolicyFile::Final => "final_policy.safetensors",
        }
    }

    /// Whether this file holds the tensor `name` of the run's manifest: all of them, or the
    /// actor's and the observation statistics.
    pub(crate) fn holds(self, name: &str) -> bool {
        self == PolicyFile::Returned || name.starts_with("actor.") || name.starts_with("obs_norm.")
    }
}

impl LearnedPolicy {
    /// The policy of an MLP actor on the paper's observation, with the observation statistics
    /// when the file has them (SAC's and A2C's files).
    pub fn load_mlp(shape: &PolicyShape, tensors: &Tensors, path: &Path) -> Result<Self> {
        let actor = store::mlp_from_tensors("actor", &shape.actor_sizes, tensors, path)?;
        check_finite_params(&actor.params, path)?;
        let mut policy = LearnedPolicy::new(shape.learner, actor, shape.act_dim);
        if let (Some(m), Some(sd)) = (tensors.get("obs_norm.mean"), tensors.get("obs_norm.std")) {
            let (mean, std) = (m.data.clone(), sd.data.clone());
            let ok = mean.len() == shape.obs_dim
                && std.len() == shape.obs_dim
                && std.iter().all(|x| *x > 0.0);
            if !ok || mean.iter().any(|x| !x.is_finite()) {
                return Err(Error::tensor(path, "malformed obs_norm tensors"));
            }
            policy.obs_norm = Some(FrozenNorm { mean, std });
        }
        Ok(policy)
    }

    /// Writes the actor (and the observation statistics) to `path`: a
    /// [`PolicyFile::Final`] file, read back by [`LearnedPolicy::load_file`].
    pub fn save(&self, path: &Path) -> Result<()> {
        let mut t = Tensors::new();
        match &self.actor {
            Network::Mlp(m) => store::mlp_tensors("actor", m, &mut t),
            Network::Set(n) => store::set_net_tensors("actor", n, &mut t),
        }
        if let Some(n) = &self.obs_norm {
            t.insert("obs_norm.mean".into(), F32Tensor::vector(&n.mean));
            t.insert("obs_norm.std".into(), F32Tensor::vector(&n.std));
        }
        store::save(path, &t)
    }

    /// The policy of an MLP actor on the paper's observation.
    pub fn new(learner: impl Into<Learner>, actor: Mlp, act_dim: usize) -> Self {
        let obs = vec![0.0; actor.input_dim()];
        Self::with_network(learner.into(), Network::Mlp(actor), act_dim, obs)
    }

    /// A set actor's policy (R-SAC's, trained by `learner`) correcting KF-GREEDY (its action
    /// length follows K).
    pub fn residual(learner: impl Into<Learner>, actor: SetNet) -> Self {
        Self::with_network(learner.into(), Network::Set(actor), 0, Vec::new())
    }

    /// This policy's residual correcting `base`'s plans (R-SAC's; no effect on an MLP actor,
    /// which acts without a planner).
    pub fn correcting(mut self, base: ResidualBase, margins: PlannerMargins) -> Self {
        self.corrector = Corrector::new(base, margins);
        self
    }

    fn with_network(learner: Learner, actor: Network, act_dim: usize, obs: Vec<f32>) -> Self {
        LearnedPolicy {
            learner,
            actor,
            act_dim,
            cache: MlpCache::default(),
            set_cache: SetNetCache::default(),
            corrector: Corrector::default(),
            net_obs: obs.clone(),
            obs,
            action: vec![0.0; act_dim],
            obs_norm: None,
        }
    }

    /// Length of an action (R-SAC's: 0, its length follows the number of users).
    pub fn act_dim(&self) -> usize {
        self.act_dim
    }

    /// Length of the observation the actor reads (None: any number of users, R-SAC's).
    pub fn obs_dim(&self) -> Option<usize> {
        match &self.actor {
            Network::Mlp(m) => Some(m.input_dim()),
            Network::Set(_) => None,
        }
    }

    /// Whether the policy runs at any number of users (else only at its training K).
    pub fn any_k(&self) -> bool {
        matches!(self.actor, Network::Set(_))
    }

    /// The deterministic action for one observation (no allocation after the first call);
    /// `out` is as long as the action.
    pub fn act(&mut self, obs: &[f32], out: &mut [f32]) {
        let head = match (&self.actor, &self.obs_norm) {
            (Network::Mlp(actor), Some(norm)) => {
                norm.apply(obs, &mut self.net_obs);
                actor.forward(&self.net_obs, 1, &mut self.cache);
                self.cache.output()
            }
            (Network::Mlp(actor), None) => {
                actor.forward(obs, 1, &mut self.cache);
                self.cache.output()
            }
            (Network::Set(actor), _) => {
                actor.forward(obs, 1, &mut self.set_cache);
                crate::nn::NetCache::output(&self.set_cache)
            }
        };
        // The means come first in every actor's output.
        for (o, mu) in out.iter_mut().zip(head) {
            *o = (self.learner.deterministic)(*mu);
        }
    }
}

impl Policy for LearnedPolicy {
    fn reset(&mut self, _seed: u64) {}
    fn decide(&mut self, env: &IsacEnv, out: &mut Decision) {
        let mut obs = std::mem::take(&mut self.obs);
        let mut action = std::mem::take(&mut self.action);
        match self.actor {
            Network::Mlp(_) => {
                obs.resize(env.obs_dim(), 0.0);
                env.observe(&mut obs);
                self.act(&obs, &mut action);
                // The action is finite and of the right length by construction.
                env.action_to_decision(&action, out)
                    .expect("actor output is a valid action");
            }
            Network::Set(_) => {
                let rows = env.params().k_users;
                obs.resize(residual::obs_dim(rows), 0.0);
                action.resize(residual::act_dim(rows), 0.0);
                self.corrector.observe(env, rows, &mut obs);
                self.act(&obs, &mut action);
                let d = self
                    .corrector
                    .decision(env, &action)
                    .expect("actor output is a valid residual of an observed plan");
                out.clone_from(d);
            }
        }
        self.obs = obs;
        self.action = action;
    }
}
