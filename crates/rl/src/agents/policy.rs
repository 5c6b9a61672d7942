//! Trained policies on disk (`policy.safetensors` + `config.yaml`) and the inference path: a
//! deterministic actor that needs no autograd graph and acts on the ISAC environment as a
//! [`Policy`].

use std::path::Path;

use serde::{Deserialize, Serialize};

use super::checkpoint::Persist;
use super::{Algo, AlgoConfig};
use crate::error::{Error, Result};
use crate::nn::norm::FrozenNorm;
use crate::nn::store::{self, F32Tensor, Tensors};
use crate::nn::{Mlp, MlpCache, Net, SetNet, SetNetCache};
use uav_isac_sim::baselines::kf_greedy::PlannerMargins;
use uav_isac_sim::baselines::Policy;
use uav_isac_sim::env::residual::{self, Corrector, ResidualBase};
use uav_isac_sim::env::{Decision, Env, IsacEnv};
use uav_isac_sim::params::SystemParams;

/// Everything needed to rebuild a trained agent and its environment (`config.yaml`).
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
#[serde(try_from = "RunConfigFile", into = "RunConfigFile")]
pub struct RunConfig {
    /// The run's seed.
    pub seed: u64,
    /// Training episodes.
    pub episodes: usize,
    /// Length of an observation.
    pub obs_dim: usize,
    /// Length of an action.
    pub act_dim: usize,
    /// The system parameters of the environment.
    pub params: SystemParams,
    /// The learner and its hyperparameters.
    pub learner: AlgoConfig,
    /// Crate version that trained it.
    pub version: String,
}

/// `config.yaml` as written: the algorithm's name, then its hyperparameters under its own key
/// (the form every run directory and job fingerprint has).
#[derive(Serialize, Deserialize)]
struct RunConfigFile {
    algo: Algo,
    seed: u64,
    episodes: usize,
    obs_dim: usize,
    act_dim: usize,
    /// The system parameters (read as a mapping: a file written before 0.2.0 also holds the
    /// schemes' settings that were parameters then, `MOVED_TO_SCHEMES`).
    params: uav_isac_sim::yaml::Mapping,
    /// The algorithm's section, under its name (and, in a file, any other key: refused).
    #[serde(flatten)]
    sections: uav_isac_sim::yaml::Mapping,
    version: String,
}

impl TryFrom<RunConfigFile> for RunConfig {
    type Error = String;
    fn try_from(f: RunConfigFile) -> std::result::Result<Self, String> {
        let mut sections = f.sections;
        let (params, moved) = split_moved_settings(f.params)?;
        // A missing section means the algorithm's defaults (as training reads it); another
        // algorithm's section is a contradiction, not something to ignore.
        let mut learner = match sections.remove(f.algo.name()) {
            Some(v) => AlgoConfig::from_section(f.algo, v)?,
            None => f.algo.default_config(),
        };
        // A setting a learner reads (R-SAC's planner margins) kept in the parameters by an
        // older file goes to its section; one it does not read was at its default for it.
        for (name, v) in moved {
            if let Ok(c) = learner.with_field(&name, v) {
                learner = c;
            }
        }
        if let Some(key) = sections.keys().next() {
            let key = uav_isac_sim::yaml::to_inline(key);
            return Err(if key.parse::<Algo>().is_ok() {
                format!(
                    "algo is {} but the file has another algorithm's section ({key})",
                    f.algo.name()
                )
            } else {
                format!(
                    "unknown field `{key}`; valid fields: algo, seed, episodes, obs_dim, act_dim, params, {}, version",
                    f.algo.name()
                )
            });
        }
        Ok(RunConfig {
            seed: f.seed,
            episodes: f.episodes,
            obs_dim: f.obs_dim,
            act_dim: f.act_dim,
            params,
            learner,
            version: f.version,
        })
    }
}

impl From<RunConfig> for RunConfigFile {
    fn from(c: RunConfig) -> Self {
        let mut sections = uav_isac_sim::yaml::Mapping::new();
        sections.insert(c.learner.algo().name().into(), c.learner.to_section());
        RunConfigFile {
            algo: c.learner.algo(),
            seed: c.seed,
            episodes: c.episodes,
            obs_dim: c.obs_dim,
            act_dim: c.act_dim,
            params: match uav_isac_sim::yaml::to_value_without(&c.params, |_, _| false) {
                uav_isac_sim::yaml::Value::Mapping(m) => m,
                _ => unreachable!("parameters serialise to a mapping"),
            },
            sections,
            version: c.version,
        }
    }
}

/// The parameters of a `config.yaml` and, apart, the schemes' settings an older file kept
/// among them (`uav_isac_sim::params::MOVED_TO_SCHEMES`).
fn split_moved_settings(
    mut params: uav_isac_sim::yaml::Mapping,
) -> std::result::Result<(SystemParams, Vec<(String, uav_isac_sim::yaml::Value)>), String> {
    let mut moved = Vec::new();
    for name in uav_isac_sim::params::MOVED_TO_SCHEMES {
        if let Some(v) = params.remove(name) {
            moved.push((name.to_string(), v));
        }
    }
    let params = uav_isac_sim::yaml::from_value(uav_isac_sim::yaml::Value::Mapping(params))
        .map_err(|e| format!("params: {e}"))?;
    Ok((params, moved))
}

impl RunConfig {
    /// The learner of the run.
    pub fn algo(&self) -> Algo {
        self.learner.algo()
    }

    /// Layer sizes of the actor (an MLP actor's).
    pub fn actor_sizes(&self) -> Vec<usize> {
        let out = self.learner.actor_outputs(self.act_dim);
        [
            vec![self.obs_dim],
            self.learner.hidden().to_vec(),
            vec![out],
        ]
        .concat()
    }

    /// Reads and checks `DIR/config.yaml`.
    pub fn load(dir: &Path) -> Result<Self> {
        let path = dir.join("config.yaml");
        if !path.is_file() {
            return Err(Error::param(
                "policy",
                dir.display(),
                "not a run directory (no config.yaml; `uav-isac train --out DIR` writes one)",
            ));
        }
        let cfg: RunConfig = uav_isac_sim::yaml::parse_file(&path)?;
        cfg.check().map_err(|e| Error::yaml(path.display(), e))?;
        Ok(cfg)
    }

    /// Checks that the parameters are valid and give the recorded dimensions, and that the
    /// hyperparameters are valid: a hand-edited `config.yaml` (another K, say) is refused
    /// before any weight is read.
    pub fn check(&self) -> Result<()> {
        let (obs_dim, act_dim) = self.learner.dims(&self.params)?;
        for (name, recorded, actual) in [
            ("obs_dim", self.obs_dim, obs_dim),
            ("act_dim", self.act_dim, act_dim),
        ] {
            if recorded != actual {
                return Err(Error::param(
                    name,
                    recorded,
                    format!(
                        "the parameters (k_users = {}) give {name} = {actual}; the file was \
                         edited or belongs to another run",
                        self.params.k_users
                    ),
                ));
            }
        }
        // The values only: a policy is evaluated in f32 on any CPU, whatever it trained at.
        self.learner.validate_values()
    }
}

/// Checks the tensors of `path` against what `cfg` says the file `which` holds: every
/// expected name present with its shape, nothing else.
fn check_tensors(cfg: &RunConfig, tensors: &Tensors, path: &Path, which: PolicyFile) -> Result<()> {
    let mut expected = cfg.learner.policy_tensors(cfg.obs_dim, cfg.act_dim);
    expected.retain(|(name, _, _)| which.holds(name));
    for (name, shape, required) in &expected {
        match tensors.get(name) {
            None if *required => {
                return Err(Error::tensor(path, format!("missing tensor `{name}`")))
            }
            Some(t) if t.shape != *shape => {
                return Err(Error::tensor(
                    path,
                    format!(
                        "tensor `{name}` has shape {:?}, but config.yaml gives {shape:?}",
                        t.shape
                    ),
                ))
            }
            _ => {}
        }
    }
    let mut unknown: Vec<&String> = tensors
        .keys()
        .filter(|k| !expected.iter().any(|(n, _, _)| n == *k))
        .collect();
    unknown.sort();
    if let Some(name) = unknown.first() {
        return Err(Error::tensor(
            path,
            format!(
                "unexpected tensor `{name}` for a {} run of config.yaml",
                cfg.algo().name()
            ),
        ));
    }
    Ok(())
}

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

/// A network that can act as a trained policy: SAC's MLP actor, R-SAC's set actor.
pub trait ActorNet: Net + Persist {
    /// The deterministic policy of this actor as learner `algo` trained it (`act_dim`: the
    /// action's length).
    fn learned_policy(&self, algo: Algo, act_dim: usize) -> LearnedPolicy;
}

impl ActorNet for Mlp {
    fn learned_policy(&self, algo: Algo, act_dim: usize) -> LearnedPolicy {
        LearnedPolicy::new(algo, self.clone(), act_dim)
    }
}

impl ActorNet for crate::nn::CandleNet<crate::nn::CandleMlp> {
    fn learned_policy(&self, algo: Algo, act_dim: usize) -> LearnedPolicy {
        LearnedPolicy::new(algo, self.to_mlp(), act_dim)
    }
}

impl ActorNet for SetNet {
    fn learned_policy(&self, algo: Algo, _act_dim: usize) -> LearnedPolicy {
        LearnedPolicy::residual(algo, self.clone())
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
    pub algo: Algo,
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
    fn holds(self, name: &str) -> bool {
        self == PolicyFile::Returned || name.starts_with("actor.") || name.starts_with("obs_norm.")
    }
}

impl LearnedPolicy {
    /// Loads `DIR/config.yaml` and `DIR/policy.safetensors`.
    pub fn load(dir: &Path) -> Result<(Self, RunConfig)> {
        Self::load_file(dir, PolicyFile::Returned)
    }

    /// Loads `DIR/config.yaml` and the policy file `which`.
    pub fn load_file(dir: &Path, which: PolicyFile) -> Result<(Self, RunConfig)> {
        let cfg = RunConfig::load(dir)?;
        let path = dir.join(which.file_name());
        let tensors = store::load(&path)?;
        check_tensors(&cfg, &tensors, &path, which)?;
        let policy = cfg.algo().load_policy(&cfg, &tensors, &path)?;
        Ok((policy, cfg))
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

    /// The policy of an MLP actor on the paper's observation, with the observation statistics
    /// when the file has them (SAC's and A2C's files).
    pub fn load_mlp(cfg: &RunConfig, tensors: &Tensors, path: &Path) -> Result<Self> {
        let actor = store::mlp_from_tensors("actor", &cfg.actor_sizes(), tensors, path)?;
        check_finite_params(&actor.params, path)?;
        let mut policy = LearnedPolicy::new(cfg.algo(), actor, cfg.act_dim);
        if let (Some(m), Some(sd)) = (tensors.get("obs_norm.mean"), tensors.get("obs_norm.std")) {
            let (mean, std) = (m.data.clone(), sd.data.clone());
            let ok = mean.len() == cfg.obs_dim
                && std.len() == cfg.obs_dim
                && std.iter().all(|x| *x > 0.0);
            if !ok || mean.iter().any(|x| !x.is_finite()) {
                return Err(Error::tensor(path, "malformed obs_norm tensors"));
            }
            policy.obs_norm = Some(FrozenNorm { mean, std });
        }
        Ok(policy)
    }

    /// The policy of an MLP actor on the paper's observation.
    pub fn new(algo: Algo, actor: Mlp, act_dim: usize) -> Self {
        let obs = vec![0.0; actor.input_dim()];
        Self::with_network(algo, Network::Mlp(actor), act_dim, obs)
    }

    /// A set actor's policy (R-SAC's, learner `algo`) correcting KF-GREEDY (its action length
    /// follows K).
    pub fn residual(algo: Algo, actor: SetNet) -> Self {
        Self::with_network(algo, Network::Set(actor), 0, Vec::new())
    }

    /// This policy's residual correcting `base`'s plans (R-SAC's; no effect on an MLP actor,
    /// which acts without a planner).
    pub fn correcting(mut self, base: ResidualBase, margins: PlannerMargins) -> Self {
        self.corrector = Corrector::new(base, margins);
        self
    }

    fn with_network(algo: Algo, actor: Network, act_dim: usize, obs: Vec<f32>) -> Self {
        LearnedPolicy {
            algo,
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
            *o = self.algo.deterministic(*mu);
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
