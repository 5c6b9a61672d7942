//! The learning algorithms' registry: each algorithm's name, its configuration as one variant of
//! [`AlgoConfig`], how it trains (its [`Learner`](super::driver::Learner) under the one driver)
//! and what of it is saved. Every per-algorithm choice outside an algorithm's own files is made
//! here; adding a learner is its files plus one arm in each match below.

use std::path::Path;

use serde::{Deserialize, Serialize};

use super::a2c::{A2c, A2cConfig};
use super::driver::{Hooks, Trained};
use super::policy::{a2c_policy, save_a2c, save_rsac, save_sac, LearnedPolicy};
use super::rsac::{run_rsac, RsacConfig};
use super::sac::{Sac, SacConfig};
use super::train::{run_a2c, run_sac};
use super::validation::Validation;
use crate::nn::{Precision, SetNet};
use uav_isac_sim::env::Env;
use uav_isac_sim::error::{Error, Result};

/// The learning algorithms, by their command-line names.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Hash, Serialize, Deserialize)]
#[serde(rename_all = "lowercase")]
pub enum Algo {
    Sac,
    A2c,
    Rsac,
}

impl Algo {
    /// Every algorithm, in the order of help texts.
    pub const ALL: [Algo; 3] = [Algo::Sac, Algo::A2c, Algo::Rsac];

    pub fn name(self) -> &'static str {
        match self {
            Algo::Sac => "sac",
            Algo::A2c => "a2c",
            Algo::Rsac => "rsac",
        }
    }

    /// Whether its policies run at any number of users (R-SAC's set networks), not only at the
    /// K they trained at.
    pub fn runs_at_any_k(self) -> bool {
        matches!(self, Algo::Rsac)
    }

    /// The deterministic action component of an actor output: SAC's tanh(μ), A2C's clip(μ).
    pub fn deterministic(self, mu: f32) -> f32 {
        match self {
            Algo::Sac | Algo::Rsac => mu.tanh(),
            Algo::A2c => mu.clamp(-1.0, 1.0),
        }
    }

    /// The algorithm's default configuration.
    pub fn default_config(self) -> AlgoConfig {
        match self {
            Algo::Sac => AlgoConfig::Sac(SacConfig::default()),
            Algo::A2c => AlgoConfig::A2c(A2cConfig::default()),
            Algo::Rsac => AlgoConfig::Rsac(RsacConfig::default()),
        }
    }
}

impl std::str::FromStr for Algo {
    type Err = Error;
    fn from_str(s: &str) -> Result<Self> {
        Algo::ALL
            .into_iter()
            .find(|a| a.name() == s)
            .ok_or_else(|| {
                let names: Vec<_> = Algo::ALL.iter().map(|a| a.name()).collect();
                Error::param("algo", s, format!("valid algorithms: {}", names.join(", ")))
            })
    }
}

/// One algorithm and its hyperparameters.
#[derive(Debug, Clone, PartialEq)]
pub enum AlgoConfig {
    Sac(SacConfig),
    A2c(A2cConfig),
    Rsac(RsacConfig),
}

impl AlgoConfig {
    pub fn algo(&self) -> Algo {
        match self {
            AlgoConfig::Sac(_) => Algo::Sac,
            AlgoConfig::A2c(_) => Algo::A2c,
            AlgoConfig::Rsac(_) => Algo::Rsac,
        }
    }

    /// Checks every hyperparameter and whether this machine can train with them; errors name
    /// `<algo>.<field>`.
    pub fn validate(&self) -> Result<()> {
        match self {
            AlgoConfig::Sac(c) => c.validate(),
            AlgoConfig::A2c(c) => c.validate(),
            AlgoConfig::Rsac(c) => c.validate(),
        }
    }

    /// Checks every hyperparameter, whatever the machine (a job specification is valid
    /// anywhere; `validate` adds the machine before training).
    pub fn validate_values(&self) -> Result<()> {
        match self {
            AlgoConfig::Sac(c) => c.validate_values(),
            AlgoConfig::A2c(c) => c.validate_values(),
            AlgoConfig::Rsac(c) => c.validate_values(),
        }
    }

    /// The hidden layer widths of the actor (and critics).
    pub fn hidden(&self) -> &[usize] {
        match self {
            AlgoConfig::Sac(c) => &c.hidden,
            AlgoConfig::A2c(c) => &c.hidden,
            AlgoConfig::Rsac(c) => &c.hidden,
        }
    }

    pub fn validation(&self) -> &Validation {
        match self {
            AlgoConfig::Sac(c) => &c.validation,
            AlgoConfig::A2c(c) => &c.validation,
            AlgoConfig::Rsac(c) => &c.validation,
        }
    }

    pub fn validation_mut(&mut self) -> &mut Validation {
        match self {
            AlgoConfig::Sac(c) => &mut c.validation,
            AlgoConfig::A2c(c) => &mut c.validation,
            AlgoConfig::Rsac(c) => &mut c.validation,
        }
    }

    /// Width of the actor's output for actions of `act_dim`: SAC's (μ, log σ), A2C's μ.
    pub fn actor_outputs(&self, act_dim: usize) -> usize {
        match self {
            AlgoConfig::Sac(_) | AlgoConfig::Rsac(_) => 2 * act_dim,
            AlgoConfig::A2c(_) => act_dim,
        }
    }

    /// Every tensor `policy.safetensors` holds for this configuration at these dimensions:
    /// name, shape, and whether it must be there (A2C's observation statistics exist only
    /// with `normalize_obs`). Loading checks a file against it.
    pub fn policy_tensors(
        &self,
        obs_dim: usize,
        act_dim: usize,
    ) -> Vec<(String, Vec<usize>, bool)> {
        let sizes = |i: usize, o: usize| [vec![i], self.hidden().to_vec(), vec![o]].concat();
        let mlp = |prefix: &str, sizes: Vec<usize>| -> Vec<(String, Vec<usize>, bool)> {
            (0..sizes.len() - 1)
                .flat_map(|l| {
                    [
                        (
                            format!("{prefix}.{l}.weight"),
                            vec![sizes[l + 1], sizes[l]],
                            true,
                        ),
                        (format!("{prefix}.{l}.bias"), vec![sizes[l + 1]], true),
                    ]
                })
                .collect()
        };
        let set = |prefix: &str, n: &SetNet| -> Vec<(String, Vec<usize>, bool)> {
            n.parts()
                .into_iter()
                .flat_map(|(part, m)| mlp(&format!("{prefix}.{part}"), m.sizes))
                .collect()
        };
        let mut t = match self {
            AlgoConfig::Rsac(c) => set("actor", &c.networks(0)[0]),
            _ => mlp("actor", sizes(obs_dim, self.actor_outputs(act_dim))),
        };
        match self {
            AlgoConfig::Rsac(c) => {
                let critic = &c.networks(0)[1];
                for p in ["qf1", "qf2", "qf1_target", "qf2_target"] {
                    t.extend(set(p, critic));
                }
                t.push(("log_temperature".into(), vec![1], true));
                t
            }
            AlgoConfig::Sac(_) => {
                for p in ["qf1", "qf2", "qf1_target", "qf2_target"] {
                    t.extend(mlp(p, sizes(obs_dim + act_dim, 1)));
                }
                t.push(("log_temperature".into(), vec![1], true));
                t
            }
            AlgoConfig::A2c(c) => {
                t.extend(mlp("value", sizes(obs_dim, 1)));
                t.push(("log_std".into(), vec![act_dim], true));
                for stat in ["obs_norm.mean", "obs_norm.std"] {
                    t.push((stat.into(), vec![obs_dim], c.normalize_obs));
                }
                t
            }
        }
    }

    /// The configuration as its section of a file (the value under `sac:` or `a2c:` in
    /// `config.yaml`, a job specification or a sweep file).
    pub fn to_section(&self) -> uav_isac_sim::yaml::Value {
        let keep = |_: &str, _: &uav_isac_sim::yaml::Value| false;
        match self {
            AlgoConfig::Sac(c) => uav_isac_sim::yaml::to_value_without(c, keep),
            AlgoConfig::A2c(c) => uav_isac_sim::yaml::to_value_without(c, keep),
            AlgoConfig::Rsac(c) => uav_isac_sim::yaml::to_value_without(c, keep),
        }
    }

    /// `algo`'s configuration from its section; a bad field is an error naming it.
    pub fn from_section(
        algo: Algo,
        v: uav_isac_sim::yaml::Value,
    ) -> std::result::Result<Self, String> {
        use uav_isac_sim::yaml::from_value;
        let err = |e: String| format!("{}: {e}", algo.name());
        Ok(match algo {
            Algo::Sac => AlgoConfig::Sac(from_value(v).map_err(err)?),
            Algo::A2c => AlgoConfig::A2c(from_value(v).map_err(err)?),
            Algo::Rsac => AlgoConfig::Rsac(from_value(v).map_err(err)?),
        })
    }

    /// Applies a profile's network widths and precision (None: keep).
    pub fn with_profile(mut self, hidden: Option<&[usize]>, precision: Option<Precision>) -> Self {
        let (h, p) = match &mut self {
            AlgoConfig::Sac(c) => (&mut c.hidden, &mut c.precision),
            AlgoConfig::A2c(c) => (&mut c.hidden, &mut c.precision),
            AlgoConfig::Rsac(c) => (&mut c.hidden, &mut c.precision),
        };
        if let Some(hidden) = hidden {
            *h = hidden.to_vec();
        }
        if let Some(precision) = precision {
            *p = precision;
        }
        self
    }

    /// Sets hyperparameter `name` from YAML (a sweep file's `<algo>.<name>`).
    pub fn with_field(&self, name: &str, v: uav_isac_sim::yaml::Value) -> Result<Self> {
        let prefix = format!("{}.", self.algo().name());
        Ok(match self {
            AlgoConfig::Sac(c) => {
                AlgoConfig::Sac(uav_isac_sim::yaml::with_field(c, name, v, &prefix, "")?)
            }
            AlgoConfig::A2c(c) => {
                AlgoConfig::A2c(uav_isac_sim::yaml::with_field(c, name, v, &prefix, "")?)
            }
            AlgoConfig::Rsac(c) => {
                AlgoConfig::Rsac(uav_isac_sim::yaml::with_field(c, name, v, &prefix, "")?)
            }
        })
    }

    /// `name=value` overrides (values in YAML syntax, as `--set` for system parameters);
    /// unknown names and bad values name the algorithm.
    pub fn with_assignments(self, sets: &[String]) -> Result<Self> {
        let prefix = format!("{}.", self.algo().name());
        let hint = "--hp batch_size=128";
        Ok(match self {
            AlgoConfig::Sac(c) => AlgoConfig::Sac(uav_isac_sim::yaml::apply_assignments(
                c, sets, &prefix, hint,
            )?),
            AlgoConfig::A2c(c) => AlgoConfig::A2c(uav_isac_sim::yaml::apply_assignments(
                c, sets, &prefix, hint,
            )?),
            AlgoConfig::Rsac(c) => AlgoConfig::Rsac(uav_isac_sim::yaml::apply_assignments(
                c, sets, &prefix, hint,
            )?),
        })
    }

    /// `algo`'s configuration read from a YAML file (`--hp-file`), every key checked.
    pub fn from_file(algo: Algo, path: &Path) -> Result<Self> {
        let text = std::fs::read_to_string(path).map_err(|e| Error::io(path, e))?;
        Self::from_yaml(algo, &text, &path.display().to_string())
    }

    /// `algo`'s configuration parsed from YAML text, every key checked; errors name `origin`.
    pub fn from_yaml(algo: Algo, text: &str, origin: &str) -> Result<Self> {
        use uav_isac_sim::yaml::parse;
        Ok(match algo {
            Algo::Sac => AlgoConfig::Sac(parse(text, origin)?),
            Algo::A2c => AlgoConfig::A2c(parse(text, origin)?),
            Algo::Rsac => AlgoConfig::Rsac(parse(text, origin)?),
        })
    }

    /// Trains on `env` for `max_steps` steps under the one driver. R-SAC trains only on the
    /// residual environment (`uav_isac_sim::env::residual::ResidualEnv`): on another it is an
    /// error before any step.
    pub fn train<E: Env + Clone>(
        &self,
        env: &E,
        max_steps: usize,
        seed: u64,
        hooks: Hooks,
    ) -> Result<Trained<TrainedAgent>> {
        Ok(match self {
            AlgoConfig::Sac(c) => boxed(
                run_sac(env, c.clone(), max_steps, seed, hooks)?,
                TrainedAgent::Sac,
            ),
            AlgoConfig::A2c(c) => boxed(
                run_a2c(env, c.clone(), max_steps, seed, hooks)?,
                TrainedAgent::A2c,
            ),
            AlgoConfig::Rsac(c) => {
                let like = &c.networks(0)[0];
                let rows = like.rows_of(env.obs_dim());
                if rows.map(uav_isac_sim::env::residual::act_dim) != Some(env.act_dim()) {
                    return Err(Error::param(
                        "algo",
                        "rsac",
                        "R-SAC corrects the ISAC planner: it trains on the residual ISAC \
                         environment only",
                    ));
                }
                boxed(
                    run_rsac(env, c, max_steps, seed, hooks)?,
                    TrainedAgent::Rsac,
                )
            }
        })
    }
}

/// The trained agent of either algorithm.
pub enum TrainedAgent {
    Sac(Box<Sac>),
    A2c(Box<A2c>),
    Rsac(Box<Sac<SetNet>>),
}

impl TrainedAgent {
    /// The deterministic policy of the trained actor.
    pub fn policy(&self) -> LearnedPolicy {
        match self {
            TrainedAgent::Sac(a) => LearnedPolicy::new(Algo::Sac, a.actor.clone(), a.act_dim),
            TrainedAgent::A2c(a) => a2c_policy(a),
            TrainedAgent::Rsac(a) => LearnedPolicy::residual(a.actor.clone()),
        }
    }

    /// Writes the agent's networks to `path` (safetensors).
    pub fn save_policy(&self, path: &Path) -> Result<()> {
        match self {
            TrainedAgent::Sac(a) => save_sac(path, a),
            TrainedAgent::A2c(a) => save_a2c(path, a),
            TrainedAgent::Rsac(a) => save_rsac(path, a),
        }
    }
}

/// Wraps a run's agent as a [`TrainedAgent`].
fn boxed<A>(t: Trained<A>, wrap: fn(Box<A>) -> TrainedAgent) -> Trained<TrainedAgent> {
    Trained {
        agent: wrap(Box::new(t.agent)),
        records: t.records,
        resumed_at: t.resumed_at,
    }
}
