//! What every layer sees of a learning algorithm. A learner is one implementation of
//! [`Algorithm`] (its name, configuration type, environment, training through the one driver,
//! saved tensors and their manifest, its policy for evaluation), in its own file, and one line
//! in `registry::BUILTIN` (or one `registry::register` call, for a learner outside this crate). Everything else — `config.yaml`,
//! job specifications, profiles, sweep files, the CLI — reaches a learner through its [`Algo`]
//! handle and its type-erased [`AlgoConfig`], and never names one.

use std::any::Any;
use std::collections::BTreeMap;
use std::path::Path;

use serde::de::DeserializeOwned;
use serde::Serialize;

use super::driver::{Hooks, Trained};
use super::policy::{LearnedPolicy, Learner, PolicyShape};
use super::validation::Validation;
use crate::error::{Error, Result};
use crate::nn::store::Tensors;
use crate::nn::Precision;
use uav_isac_sim::env::{Env, IsacEnv, StepOutcome};
use uav_isac_sim::params::SystemParams;
use uav_isac_sim::yaml::{self, Value};

/// One tensor a policy file holds: its name, its shape, and whether it must be there.
pub type TensorSpec = (String, Vec<usize>, bool);

/// An algorithm's hyperparameters: one struct with a documented default for every field, read
/// from and written to its section of a file (serde), and what the registry needs of it.
pub trait Hyperparams:
    std::fmt::Debug + Clone + PartialEq + Default + Serialize + DeserializeOwned + Send + Sync + 'static
{
    /// The algorithm these configure.
    const ALGO: Algo;
    /// Hidden layer widths of the actor (and critics).
    fn hidden(&self) -> &[usize];
    /// The precision of the training products (f32 unless the learner has the option).
    fn precision(&self) -> Precision {
        Precision::F32
    }
    /// Periodic validation and keep-best.
    fn validation(&self) -> &Validation;
    /// The periodic validation, to change.
    fn validation_mut(&mut self) -> &mut Validation;
    /// Applies a profile's network widths and precision (None: keep).
    fn set_profile(&mut self, hidden: Option<&[usize]>, precision: Option<Precision>);
    /// Checks every value, whatever the machine; errors name `<algo>.<field>`.
    fn validate_values(&self) -> Result<()>;
    /// [`Hyperparams::validate_values`] and whether this machine can train with them.
    fn validate(&self) -> Result<()>;
}

/// [`Hyperparams`] for a configuration struct with the fields every built-in learner has
/// (`hidden`, `validation`, `precision`) and its own `validate_values` and `validate`.
macro_rules! hyperparams {
    // `$inner`: the field holding hidden, validation and precision, when not the config.
    ($config:ty, $algo:expr $(, $inner:ident)?) => {
        impl $crate::agents::algo::Hyperparams for $config {
            const ALGO: $crate::agents::Algo = $algo;
            fn hidden(&self) -> &[usize] {
                &self$(.$inner)?.hidden
            }
            fn precision(&self) -> $crate::nn::Precision {
                self$(.$inner)?.precision
            }
            fn validation(&self) -> &$crate::agents::validation::Validation {
                &self$(.$inner)?.validation
            }
            fn validation_mut(&mut self) -> &mut $crate::agents::validation::Validation {
                &mut self$(.$inner)?.validation
            }
            fn set_profile(
                &mut self,
                hidden: Option<&[usize]>,
                precision: Option<$crate::nn::Precision>,
            ) {
                if let Some(h) = hidden {
                    self$(.$inner)?.hidden = h.to_vec();
                }
                if let Some(p) = precision {
                    self$(.$inner)?.precision = p;
                }
            }
            fn validate_values(&self) -> crate::error::Result<()> {
                <$config>::validate_values(self)
            }
            fn validate(&self) -> crate::error::Result<()> {
                <$config>::validate(self)
            }
        }
    };
}
pub(crate) use hyperparams;

/// A learning algorithm, as every layer that is not its own sees it.
pub trait Algorithm: Send + Sync + 'static {
    /// Its hyperparameters.
    type Config: Hyperparams;
    /// The trained agent a run returns.
    type Agent: Send + 'static;
    /// Its name on the command line, in files, in job specifications and scheme names.
    const NAME: &'static str;
    /// Whether its policies run at any number of users, not only at the K they trained at.
    const RUNS_AT_ANY_K: bool = false;

    /// The deterministic action component of an actor's mean output (tanh for a squashed
    /// Gaussian, a clip for a plain one).
    fn deterministic(mu: f32) -> f32;
    /// Width of an MLP actor's output for actions of `act_dim`.
    fn actor_outputs(act_dim: usize) -> usize;
    /// Training episodes when a profile names none for it, from the episodes it names (None:
    /// the profile must name them).
    fn derived_episodes(_named: &BTreeMap<String, usize>) -> Option<usize> {
        None
    }
    /// The observation and action lengths of its environment at `params`.
    fn dims(_cfg: &Self::Config, params: &SystemParams) -> Result<(usize, usize)> {
        let env = IsacEnv::new(params.clone())?;
        Ok((env.obs_dim(), env.act_dim()))
    }
    /// Trains for `max_steps` steps on the ISAC environment it learns on at `params`.
    fn train_isac(
        cfg: &Self::Config,
        params: &SystemParams,
        max_steps: usize,
        seed: u64,
        hooks: Hooks,
    ) -> Result<Trained<Self::Agent>> {
        Self::train(cfg, &IsacEnv::new(params.clone())?, max_steps, seed, hooks)
    }
    /// Trains on `env` for `max_steps` steps under the one driver (same seed: bit-identical).
    fn train<E: Env + Clone + 'static>(
        cfg: &Self::Config,
        env: &E,
        max_steps: usize,
        seed: u64,
        hooks: Hooks,
    ) -> Result<Trained<Self::Agent>>;
    /// The deterministic policy of a trained agent.
    fn policy(agent: &Self::Agent) -> LearnedPolicy;
    /// Writes the agent's networks to `path` (safetensors), as [`Algorithm::policy_tensors`]
    /// lists them.
    fn save(agent: &Self::Agent, path: &Path) -> Result<()>;
    /// Every tensor `policy.safetensors` holds for `cfg` at these dimensions (loading checks a
    /// file against it).
    fn policy_tensors(cfg: &Self::Config, obs_dim: usize, act_dim: usize) -> Vec<TensorSpec>;
    /// The policy of checked tensors (`shape`: what the run's `config.yaml` says they hold).
    fn load_policy(
        cfg: &Self::Config,
        shape: &PolicyShape,
        tensors: &Tensors,
        path: &Path,
    ) -> Result<LearnedPolicy>;
}

/// A learning algorithm: a handle on its registered [`Algorithm`] (equal, hashed, written and
/// read by name).
#[derive(Clone, Copy)]
pub struct Algo(&'static dyn Erased);

impl Algo {
    /// Whether both handles are of the same implementation (not only the same name).
    pub(crate) fn is_same(self, other: Algo) -> bool {
        std::ptr::addr_eq(self.0, other.0)
    }

    /// The handle of an algorithm.
    pub const fn of<A: Algorithm>(algorithm: &'static A) -> Algo {
        Algo(algorithm)
    }

    /// The learner's name (`sac`, `a2c`, `rsac`, or a registered one's).
    pub fn name(self) -> &'static str {
        self.0.name()
    }

    /// Whether its policies run at any number of users (R-SAC's set networks), not only at the
    /// K they trained at.
    pub fn runs_at_any_k(self) -> bool {
        self.0.runs_at_any_k()
    }

    /// The learner as its trained policies know it.
    pub fn learner(self) -> Learner {
        self.0.learner()
    }

    /// The algorithm's default configuration.
    pub fn default_config(self) -> AlgoConfig {
        self.0.default_config()
    }

    /// Its training episodes in a profile that names `named` (by algorithm name); None when
    /// the profile names none for it and it derives none.
    pub fn episodes(self, named: &BTreeMap<String, usize>) -> Option<usize> {
        named
            .get(self.name())
            .copied()
            .or_else(|| self.0.derived_episodes(named))
    }
}

impl PartialEq for Algo {
    fn eq(&self, other: &Self) -> bool {
        self.name() == other.name()
    }
}

impl Eq for Algo {}

impl std::hash::Hash for Algo {
    fn hash<H: std::hash::Hasher>(&self, state: &mut H) {
        self.name().hash(state)
    }
}

impl std::fmt::Debug for Algo {
    fn fmt(&self, f: &mut std::fmt::Formatter<'_>) -> std::fmt::Result {
        f.write_str(self.name())
    }
}

impl std::fmt::Display for Algo {
    fn fmt(&self, f: &mut std::fmt::Formatter<'_>) -> std::fmt::Result {
        f.write_str(self.name())
    }
}

impl Serialize for Algo {
    fn serialize<S: serde::Serializer>(&self, s: S) -> std::result::Result<S::Ok, S::Error> {
        s.serialize_str(self.name())
    }
}

/// One algorithm and its hyperparameters (of the algorithm's own [`Hyperparams`] type).
pub struct AlgoConfig {
    algo: Algo,
    /// Always of `algo`'s configuration type: only [`AlgoConfig::new`] builds one.
    hp: Box<dyn Any + Send + Sync>,
}

impl AlgoConfig {
    /// A configuration of its algorithm.
    pub fn new<C: Hyperparams>(hp: C) -> Self {
        AlgoConfig {
            algo: C::ALGO,
            hp: Box::new(hp),
        }
    }

    /// The learner this configuration is of.
    pub fn algo(&self) -> Algo {
        self.algo
    }

    /// The policy of a run's checked tensors, trained with this configuration.
    pub(crate) fn load_policy(
        &self,
        shape: &PolicyShape,
        tensors: &Tensors,
        path: &Path,
    ) -> Result<LearnedPolicy> {
        self.algo.0.load_policy(self, shape, tensors, path)
    }

    /// The hyperparameters, when they are of type `C`.
    pub fn get<C: Hyperparams>(&self) -> Option<&C> {
        self.hp.downcast_ref()
    }

    /// Checks every hyperparameter and whether this machine can train with them; errors name
    /// `<algo>.<field>`.
    pub fn validate(&self) -> Result<()> {
        self.algo.0.validate(self)
    }

    /// Checks every hyperparameter, whatever the machine (a job specification is valid
    /// anywhere; `validate` adds the machine before training).
    pub fn validate_values(&self) -> Result<()> {
        self.algo.0.validate_values(self)
    }

    /// The hidden layer widths of the actor (and critics).
    pub fn hidden(&self) -> &[usize] {
        self.algo.0.hidden(self)
    }

    /// The precision of its training products.
    pub fn precision(&self) -> Precision {
        self.algo.0.precision(self)
    }

    /// Its periodic validation and keep-best.
    pub fn validation(&self) -> &Validation {
        self.algo.0.validation(self)
    }

    /// Its periodic validation and keep-best, to change.
    pub fn validation_mut(&mut self) -> &mut Validation {
        self.algo.0.validation_mut(self)
    }

    /// Width of an MLP actor's output for actions of `act_dim`: SAC's (μ, log σ), A2C's μ.
    pub fn actor_outputs(&self, act_dim: usize) -> usize {
        self.algo.0.actor_outputs(act_dim)
    }

    /// Every tensor `policy.safetensors` holds for this configuration at these dimensions:
    /// name, shape, and whether it must be there (A2C's observation statistics exist only
    /// with `normalize_obs`). Loading checks a file against it.
    pub fn policy_tensors(&self, obs_dim: usize, act_dim: usize) -> Vec<TensorSpec> {
        self.algo.0.policy_tensors(self, obs_dim, act_dim)
    }

    /// The observation and action lengths a run of this configuration has at `params`.
    pub fn dims(&self, params: &SystemParams) -> Result<(usize, usize)> {
        self.algo.0.dims(self, params)
    }

    /// The configuration as its section of a file (the value under `sac:` or `a2c:` in
    /// `config.yaml`, a job specification or a sweep file).
    pub fn to_section(&self) -> Value {
        self.algo.0.to_section(self)
    }

    /// `algo`'s configuration from its section; a bad field is an error naming it.
    pub fn from_section(algo: Algo, v: Value) -> std::result::Result<Self, String> {
        algo.0
            .parse_section(v)
            .map_err(|e| format!("{}: {e}", algo.name()))
    }

    /// Applies a profile's network widths and precision (None: keep).
    pub fn with_profile(mut self, hidden: Option<&[usize]>, precision: Option<Precision>) -> Self {
        self.algo.0.set_profile(&mut self, hidden, precision);
        self
    }

    /// Sets hyperparameter `name` from YAML (a sweep file's `<algo>.<name>`).
    pub fn with_field(&self, name: &str, v: Value) -> Result<Self> {
        self.algo.0.with_field(self, name, v)
    }

    /// `name=value` overrides (values in YAML syntax, as `--set` for system parameters);
    /// unknown names and bad values name the algorithm.
    pub fn with_assignments(self, sets: &[String]) -> Result<Self> {
        self.algo.0.with_assignments(&self, sets)
    }

    /// `algo`'s configuration read from a YAML file (`--hp-file`), every key checked.
    pub fn from_file(algo: Algo, path: &Path) -> Result<Self> {
        let text = std::fs::read_to_string(path).map_err(|e| Error::io(path, e))?;
        Self::from_yaml(algo, &text, &path.display().to_string())
    }

    /// `algo`'s configuration parsed from YAML text, every key checked; errors name `origin`.
    pub fn from_yaml(algo: Algo, text: &str, origin: &str) -> Result<Self> {
        algo.0.parse_yaml(text, origin)
    }

    /// Trains on the ISAC environment the algorithm learns on at `params`, for `max_steps`
    /// steps under the one driver.
    pub fn train_isac(
        &self,
        params: &SystemParams,
        max_steps: usize,
        seed: u64,
        hooks: Hooks,
    ) -> Result<Trained<TrainedAgent>> {
        self.algo.0.train_isac(self, params, max_steps, seed, hooks)
    }

    /// Trains on any environment (Pendulum, a test's) for `max_steps` steps under the one
    /// driver. R-SAC trains only on the residual ISAC environment: on another it is an error
    /// before any step.
    pub fn train<E: Env + Clone + 'static>(
        &self,
        env: &E,
        max_steps: usize,
        seed: u64,
        hooks: Hooks,
    ) -> Result<Trained<TrainedAgent>> {
        let env = BoxedEnv(Box::new(env.clone()));
        self.algo.0.train_on(self, &env, max_steps, seed, hooks)
    }
}

impl Clone for AlgoConfig {
    fn clone(&self) -> Self {
        self.algo.0.clone_config(self)
    }
}

impl PartialEq for AlgoConfig {
    fn eq(&self, other: &Self) -> bool {
        self.algo == other.algo && self.algo.0.config_eq(self, other)
    }
}

impl std::fmt::Debug for AlgoConfig {
    fn fmt(&self, f: &mut std::fmt::Formatter<'_>) -> std::fmt::Result {
        self.algo.0.debug_config(self, f)
    }
}

/// A trained agent of any algorithm.
pub struct TrainedAgent {
    algo: Algo,
    /// Always of `algo`'s agent type.
    agent: Box<dyn Any + Send>,
}

impl TrainedAgent {
    /// The learner that trained the agent.
    pub fn algo(&self) -> Algo {
        self.algo
    }

    /// The deterministic policy of the trained actor.
    pub fn policy(&self) -> LearnedPolicy {
        self.algo.0.policy(self)
    }

    /// Writes the agent's networks to `path` (safetensors).
    pub fn save_policy(&self, path: &Path) -> Result<()> {
        self.algo.0.save(self, path)
    }

    /// The agent, when it is of type `A`.
    pub fn get<A: 'static>(&self) -> Option<&A> {
        self.agent.downcast_ref()
    }
}

/// An environment behind a box, so that one non-generic entry point trains any of them.
pub struct BoxedEnv(Box<dyn CloneEnv>);

/// An environment that clones into a box.
trait CloneEnv: Env {
    fn box_clone(&self) -> Box<dyn CloneEnv>;
}

impl<E: Env + Clone + 'static> CloneEnv for E {
    fn box_clone(&self) -> Box<dyn CloneEnv> {
        Box::new(self.clone())
    }
}

impl Clone for BoxedEnv {
    fn clone(&self) -> Self {
        BoxedEnv(self.0.box_clone())
    }
}

impl Env for BoxedEnv {
    fn obs_dim(&self) -> usize {
        self.0.obs_dim()
    }
    fn act_dim(&self) -> usize {
        self.0.act_dim()
    }
    fn reset(&mut self, seed: u64, obs: &mut [f32]) {
        self.0.reset(seed, obs)
    }
    fn step(&mut self, action: &[f32], obs: &mut [f32]) -> uav_isac_sim::Result<StepOutcome> {
        self.0.step(action, obs)
    }
}

/// [`Algorithm`] with its types erased, so that one handle type reaches every learner.
trait Erased: Send + Sync {
    fn name(&self) -> &'static str;
    fn runs_at_any_k(&self) -> bool;
    fn learner(&self) -> Learner;
    fn actor_outputs(&self, act_dim: usize) -> usize;
    fn derived_episodes(&self, named: &BTreeMap<String, usize>) -> Option<usize>;
    fn default_config(&self) -> AlgoConfig;
    fn clone_config(&self, c: &AlgoConfig) -> AlgoConfig;
    fn config_eq(&self, a: &AlgoConfig, b: &AlgoConfig) -> bool;
    fn debug_config(&self, c: &AlgoConfig, f: &mut std::fmt::Formatter<'_>) -> std::fmt::Result;
    fn validate(&self, c: &AlgoConfig) -> Result<()>;
    fn validate_values(&self, c: &AlgoConfig) -> Result<()>;
    fn hidden<'a>(&self, c: &'a AlgoConfig) -> &'a [usize];
    fn precision(&self, c: &AlgoConfig) -> Precision;
    fn validation<'a>(&self, c: &'a AlgoConfig) -> &'a Validation;
    fn validation_mut<'a>(&self, c: &'a mut AlgoConfig) -> &'a mut Validation;
    fn set_profile(&self, c: &mut AlgoConfig, hidden: Option<&[usize]>, p: Option<Precision>);
    fn to_section(&self, c: &AlgoConfig) -> Value;
    fn parse_section(&self, v: Value) -> std::result::Result<AlgoConfig, String>;
    fn parse_yaml(&self, text: &str, origin: &str) -> Result<AlgoConfig>;
    fn with_field(&self, c: &AlgoConfig, name: &str, v: Value) -> Result<AlgoConfig>;
    fn with_assignments(&self, c: &AlgoConfig, sets: &[String]) -> Result<AlgoConfig>;
    fn dims(&self, c: &AlgoConfig, params: &SystemParams) -> Result<(usize, usize)>;
    fn policy_tensors(&self, c: &AlgoConfig, obs_dim: usize, act_dim: usize) -> Vec<TensorSpec>;
    fn train_isac(
        &self,
        c: &AlgoConfig,
        params: &SystemParams,
        max_steps: usize,
        seed: u64,
        hooks: Hooks,
    ) -> Result<Trained<TrainedAgent>>;
    fn train_on(
        &self,
        c: &AlgoConfig,
        env: &BoxedEnv,
        max_steps: usize,
        seed: u64,
        hooks: Hooks,
    ) -> Result<Trained<TrainedAgent>>;
    fn policy(&self, a: &TrainedAgent) -> LearnedPolicy;
    fn save(&self, a: &TrainedAgent, path: &Path) -> Result<()>;
    fn load_policy(
        &self,
        c: &AlgoConfig,
        shape: &PolicyShape,
        tensors: &Tensors,
        path: &Path,
    ) -> Result<LearnedPolicy>;
}

/// The configuration of `c` as `A`'s type (the handle and the box always agree).
fn typed<A: Algorithm>(c: &AlgoConfig) -> &A::Config {
    c.hp.downcast_ref()
        .expect("an AlgoConfig holds its algorithm's configuration")
}

fn typed_mut<A: Algorithm>(c: &mut AlgoConfig) -> &mut A::Config {
    c.hp.downcast_mut()
        .expect("an AlgoConfig holds its algorithm's configuration")
}

fn agent_of<A: Algorithm>(a: &TrainedAgent) -> &A::Agent {
    a.agent
        .downcast_ref()
        .expect("a TrainedAgent holds its algorithm's agent")
}

/// A run's agent wrapped as a [`TrainedAgent`].
fn erased_run<A: Algorithm>(t: Trained<A::Agent>) -> Trained<TrainedAgent> {
    Trained {
        agent: TrainedAgent {
            algo: <A::Config as Hyperparams>::ALGO,
            agent: Box::new(t.agent),
        },
        final_policy: t.final_policy,
        records: t.records,
        resumed_at: t.resumed_at,
    }
}

impl<A: Algorithm> Erased for A {
    fn name(&self) -> &'static str {
        A::NAME
    }
    fn runs_at_any_k(&self) -> bool {
        A::RUNS_AT_ANY_K
    }
    fn learner(&self) -> Learner {
        Learner {
            name: self.name(),
            deterministic: A::deterministic,
        }
    }
    fn actor_outputs(&self, act_dim: usize) -> usize {
        A::actor_outputs(act_dim)
    }
    fn derived_episodes(&self, named: &BTreeMap<String, usize>) -> Option<usize> {
        A::derived_episodes(named)
    }
    fn default_config(&self) -> AlgoConfig {
        AlgoConfig::new(A::Config::default())
    }
    fn clone_config(&self, c: &AlgoConfig) -> AlgoConfig {
        AlgoConfig::new(typed::<A>(c).clone())
    }
    fn config_eq(&self, a: &AlgoConfig, b: &AlgoConfig) -> bool {
        match (a.get::<A::Config>(), b.get::<A::Config>()) {
            (Some(a), Some(b)) => a == b,
            _ => false,
        }
    }
    fn debug_config(&self, c: &AlgoConfig, f: &mut std::fmt::Formatter<'_>) -> std::fmt::Result {
        std::fmt::Debug::fmt(typed::<A>(c), f)
    }
    fn validate(&self, c: &AlgoConfig) -> Result<()> {
        typed::<A>(c).validate()
    }
    fn validate_values(&self, c: &AlgoConfig) -> Result<()> {
        typed::<A>(c).validate_values()
    }
    fn hidden<'a>(&self, c: &'a AlgoConfig) -> &'a [usize] {
        typed::<A>(c).hidden()
    }
    fn precision(&self, c: &AlgoConfig) -> Precision {
        typed::<A>(c).precision()
    }
    fn validation<'a>(&self, c: &'a AlgoConfig) -> &'a Validation {
        typed::<A>(c).validation()
    }
    fn validation_mut<'a>(&self, c: &'a mut AlgoConfig) -> &'a mut Validation {
        typed_mut::<A>(c).validation_mut()
    }
    fn set_profile(&self, c: &mut AlgoConfig, hidden: Option<&[usize]>, p: Option<Precision>) {
        typed_mut::<A>(c).set_profile(hidden, p)
    }
    fn to_section(&self, c: &AlgoConfig) -> Value {
        yaml::to_value_without(typed::<A>(c), |_, _| false)
    }
    fn parse_section(&self, v: Value) -> std::result::Result<AlgoConfig, String> {
        Ok(AlgoConfig::new(yaml::from_value::<A::Config>(v)?))
    }
    fn parse_yaml(&self, text: &str, origin: &str) -> Result<AlgoConfig> {
        Ok(AlgoConfig::new(yaml::parse::<A::Config>(text, origin)?))
    }
    fn with_field(&self, c: &AlgoConfig, name: &str, v: Value) -> Result<AlgoConfig> {
        let prefix = format!("{}.", A::NAME);
        let hp = yaml::with_field(typed::<A>(c), name, v, &prefix, "")?;
        Ok(AlgoConfig::new(hp))
    }
    fn with_assignments(&self, c: &AlgoConfig, sets: &[String]) -> Result<AlgoConfig> {
        let prefix = format!("{}.", A::NAME);
        let hp =
            yaml::apply_assignments(typed::<A>(c).clone(), sets, &prefix, "--hp batch_size=128")?;
        Ok(AlgoConfig::new(hp))
    }
    fn dims(&self, c: &AlgoConfig, params: &SystemParams) -> Result<(usize, usize)> {
        A::dims(typed::<A>(c), params)
    }
    fn policy_tensors(&self, c: &AlgoConfig, obs_dim: usize, act_dim: usize) -> Vec<TensorSpec> {
        A::policy_tensors(typed::<A>(c), obs_dim, act_dim)
    }
    fn train_isac(
        &self,
        c: &AlgoConfig,
        params: &SystemParams,
        max_steps: usize,
        seed: u64,
        hooks: Hooks,
    ) -> Result<Trained<TrainedAgent>> {
        A::train_isac(typed::<A>(c), params, max_steps, seed, hooks).map(erased_run::<A>)
    }
    fn train_on(
        &self,
        c: &AlgoConfig,
        env: &BoxedEnv,
        max_steps: usize,
        seed: u64,
        hooks: Hooks,
    ) -> Result<Trained<TrainedAgent>> {
        A::train(typed::<A>(c), env, max_steps, seed, hooks).map(erased_run::<A>)
    }
    fn policy(&self, a: &TrainedAgent) -> LearnedPolicy {
        A::policy(agent_of::<A>(a))
    }
    fn save(&self, a: &TrainedAgent, path: &Path) -> Result<()> {
        A::save(agent_of::<A>(a), path)
    }
    fn load_policy(
        &self,
        c: &AlgoConfig,
        shape: &PolicyShape,
        tensors: &Tensors,
        path: &Path,
    ) -> Result<LearnedPolicy> {
        A::load_policy(typed::<A>(c), shape, tensors, path)
    }
}

/// The tensors of an MLP named `prefix` with layer `sizes`: each layer's weight and bias.
pub fn mlp_tensors(prefix: &str, sizes: &[usize]) -> Vec<TensorSpec> {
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
}

/// Layer sizes of an MLP from `input` through `hidden` to `output`.
pub fn mlp_sizes(input: usize, hidden: &[usize], output: usize) -> Vec<usize> {
    [vec![input], hidden.to_vec(), vec![output]].concat()
}

impl From<Algo> for Learner {
    fn from(algo: Algo) -> Learner {
        algo.learner()
    }
}
