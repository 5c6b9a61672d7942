//! A run directory's `config.yaml` ([`RunConfig`]: everything needed to rebuild a trained
//! agent and its environment) and loading the policies the directory holds against it.

use std::path::Path;

use serde::{Deserialize, Serialize};

use super::algo::{Algo, AlgoConfig};
use super::policy::{LearnedPolicy, PolicyFile, PolicyShape};
use crate::error::{Error, Result};
use crate::nn::store::{self, Tensors};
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

    /// What the run's policy files hold, as its learner loads them.
    pub fn policy_shape(&self) -> PolicyShape {
        PolicyShape {
            learner: self.algo().learner(),
            actor_sizes: self.actor_sizes(),
            obs_dim: self.obs_dim,
            act_dim: self.act_dim,
        }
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
        if !dir.is_dir() {
            return Err(Error::param(
                "policy",
                dir.display(),
                "no such directory (a run directory is what `uav-isac train --out DIR` writes)",
            ));
        }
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
        let policy = cfg
            .learner
            .load_policy(&cfg.policy_shape(), &tensors, &path)?;
        Ok((policy, cfg))
    }
}
