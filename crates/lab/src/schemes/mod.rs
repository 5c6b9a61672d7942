//! The schemes that act on the ISAC environment. Each scheme has one descriptor
//! ([`SchemeDef`]) in its own file here: its name (on the command line, in sweep files, job
//! specifications and result tables), its label, its figure style, what acts (a learning
//! algorithm, a baseline policy or the bound), how its settings are read, the parameters its
//! jobs depend on, and its epoch. [`REGISTRY`] lists them, one line each; figures, styles,
//! job ids and the docs read them from there. Schemes evaluated outside uav-isac are declared
//! per results directory ([`external`]).

pub mod a2c;
pub mod bound;
pub mod external;
pub mod kf_follow;
pub mod kf_greedy;
pub mod kf_lookahead;
pub mod kf_rand;
pub mod kf_robust;
pub mod kf_search;
pub mod look;
pub mod rsac;
pub mod sac;
pub mod sags;

use std::fmt;
use std::str::FromStr;

use crate::error::{Error, Result};
use uav_isac_rl::agents::Algo;
use uav_isac_sim::baselines::Policy;
use uav_isac_sim::params::{KfRandSensing, SystemParams};

/// What acts for a scheme.
#[derive(Clone, Copy)]
pub enum Acts {
    /// A policy trained by this algorithm (a run directory or a sweep's training job).
    Learned(Algo),
    /// A policy that needs no training.
    Baseline(fn() -> Box<dyn Policy>),
    /// No policy: a proven lower bound on every policy's AoI per episode (`sim::bound`).
    Bound,
}

/// Makes a fresh policy of a baseline with its settings, for every episode.
pub type PolicyMaker = std::sync::Arc<dyn Fn() -> Box<dyn Policy> + Send + Sync>;

/// Reads a baseline's settings from YAML text (`origin` names it in errors), checked.
pub type SettingsReader = fn(text: &str, origin: &str) -> Result<PolicyMaker>;

/// A group of `SystemParams` fields that only some schemes' decisions read. A job of a scheme
/// that does not read it has it at its neutral value ([`Knob::neutral`]), so varying it in a
/// sweep changes only the jobs of the schemes that read it.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub enum Knob {
    /// The planners' margins (`planner_sinr_margin_db`, `planner_sensing_margin_db`).
    PlannerMargins,
    /// KF-RAND's sensing reading (`kf_rand_sensing`).
    KfRandSensing,
}

impl Knob {
    /// Every knob.
    const ALL: [Knob; 2] = [Knob::PlannerMargins, Knob::KfRandSensing];

    /// Sets this knob's fields of `p` to the value a job of a scheme that does not read it has:
    /// the margins' defaults; for `kf_rand_sensing`, `threshold`, the reading left out of the
    /// serialised form, so that adding the parameter changed no other scheme's job ids.
    fn neutral(self, p: &mut SystemParams) {
        match self {
            Knob::PlannerMargins => {
                let d = SystemParams::default();
                p.planner_sinr_margin_db = d.planner_sinr_margin_db;
                p.planner_sensing_margin_db = d.planner_sensing_margin_db;
            }
            Knob::KfRandSensing => p.kf_rand_sensing = KfRandSensing::Threshold,
        }
    }
}

/// One registered scheme.
pub struct SchemeDef {
    /// Name in files and on the command line (serde form; it feeds job ids, so it never
    /// changes).
    pub name: &'static str,
    /// Label in legends and tables.
    pub label: &'static str,
    /// What acts for it: a baseline, a learner or the bound.
    pub acts: Acts,
    /// A baseline whose settings a file may give (`evaluate --settings`): how to read them.
    pub settings: Option<SettingsReader>,
    /// The parameter groups beyond the physics that its decisions read.
    pub knobs: &'static [Knob],
    /// Its own epoch, beside the simulator's `MODEL_EPOCH`: bumped (with a CHANGELOG line)
    /// when what the scheme decides or computes changes while the simulator does not; a done
    /// job of another epoch is stale. 1 unless the scheme says otherwise.
    pub epoch: u32,
    /// How every figure draws it (a test checks that any two differ in colour and dash).
    pub style: look::SchemeStyle,
}

/// Every scheme, in legend and table order: one line per scheme.
pub static REGISTRY: [SchemeDef; 11] = [
    sac::SCHEME,
    a2c::SCHEME,
    sags::SCHEME,
    kf_rand::SCHEME,
    kf_follow::SCHEME,
    kf_greedy::SCHEME,
    kf_lookahead::SCHEME,
    kf_robust::SCHEME,
    kf_search::SCHEME,
    rsac::SCHEME,
    bound::SCHEME,
];

/// The parameters a job of scheme `name` (registered or external) is specified by
/// ([`Scheme::job_params`]): every [`Knob`] the scheme does not read at its neutral value, so
/// tuning a knob changes no job of a scheme that ignores it. An external scheme reads none.
pub fn job_params(name: &str, params: &SystemParams) -> SystemParams {
    let reads = REGISTRY
        .iter()
        .find(|d| d.name == name)
        .map_or(&[][..], |d| d.knobs);
    let mut p = params.clone();
    for knob in Knob::ALL.into_iter().filter(|k| !reads.contains(k)) {
        knob.neutral(&mut p);
    }
    p
}

/// A registered scheme; compares and orders by its place in [`REGISTRY`].
#[derive(Clone, Copy)]
pub struct Scheme(usize);

impl Scheme {
    /// Every scheme, in legend order.
    pub fn all() -> impl Iterator<Item = Scheme> {
        (0..REGISTRY.len()).map(Scheme)
    }
    /// The schemes that act without training (every baseline policy; not the bound).
    pub fn baselines() -> impl Iterator<Item = Scheme> {
        Scheme::all().filter(|s| matches!(s.def().acts, Acts::Baseline(_)))
    }
    fn def(self) -> &'static SchemeDef {
        &REGISTRY[self.0]
    }
    /// Its name in job specifications and tables.
    pub fn name(self) -> &'static str {
        self.def().name
    }
    /// Its label in legends and tables.
    pub fn label(self) -> &'static str {
        self.def().label
    }
    /// The learning algorithm of a learned scheme.
    pub fn algo(self) -> Option<Algo> {
        match self.def().acts {
            Acts::Learned(a) => Some(a),
            Acts::Baseline(_) | Acts::Bound => None,
        }
    }
    /// The lower bound: evaluated like a baseline, but nothing acts, so it has no trace.
    pub fn is_bound(self) -> bool {
        matches!(self.def().acts, Acts::Bound)
    }
    /// Whether it trains (a learner's scheme).
    pub fn is_learned(self) -> bool {
        self.algo().is_some()
    }
    /// A fresh policy of a baseline; a learned scheme's policy comes from its run directory.
    pub fn baseline(self) -> Result<Box<dyn Policy>> {
        match self.def().acts {
            Acts::Baseline(make) => Ok(make()),
            Acts::Learned(_) => Err(Error::param(
                "scheme",
                self.name(),
                "a learned scheme acts through a trained policy (--policy DIR)",
            )),
            Acts::Bound => Err(Error::param(
                "scheme",
                self.name(),
                "the lower bound is not a policy: it has an evaluation, no trajectory",
            )),
        }
    }
    /// A policy maker with the settings in `text` (from `origin`), for a baseline that has
    /// settings; an error naming the scheme otherwise, or the key at fault.
    pub fn with_settings(self, text: &str, origin: &str) -> Result<PolicyMaker> {
        let read = self.def().settings.ok_or_else(|| {
            let have: Vec<&str> = Scheme::all()
                .filter(|s| s.def().settings.is_some())
                .map(|s| s.name())
                .collect();
            Error::param(
                "settings",
                origin,
                format!(
                    "{self} has no settings; schemes with settings: {}",
                    have.join(", ")
                ),
            )
        })?;
        read(text, origin)
    }

    /// The names of every scheme, comma separated (for error messages).
    pub fn valid_names() -> String {
        Scheme::all()
            .map(|s| s.name())
            .collect::<Vec<_>>()
            .join(", ")
    }
    /// The parameters that a job of this scheme is specified by ([`job_params`]).
    pub fn job_params(self, params: &SystemParams) -> SystemParams {
        job_params(self.name(), params)
    }

    /// How every figure draws it.
    pub fn style(self) -> look::SchemeStyle {
        self.def().style
    }

    /// The registered scheme of descriptor `def` (one of [`REGISTRY`]'s).
    pub fn of(def: &SchemeDef) -> Scheme {
        Scheme::all()
            .find(|s| s.name() == def.name)
            .expect("every descriptor is in the registry")
    }

    /// Its own epoch ([`SchemeDef::epoch`]).
    pub fn epoch(self) -> u32 {
        self.def().epoch
    }

    /// The epoch of scheme `name`'s jobs: a registered scheme's own, 1 for any other.
    pub fn epoch_of(name: &str) -> u32 {
        Scheme::all()
            .find(|s| s.name() == name)
            .map_or(1, |s| s.epoch())
    }

    /// The registered scheme of this algorithm.
    pub fn of_algo(algo: Algo) -> Scheme {
        Scheme::all()
            .find(|s| s.algo() == Some(algo))
            .expect("every algorithm is a registered scheme")
    }
}

/// A scheme as tables and legends show it: a registered one, or an external one that a
/// results directory declares (the `usize` is its place among them, for its automatic style).
#[derive(Clone, Debug)]
pub enum Shown {
    /// A scheme of the registry.
    Registered(Scheme),
    /// A declared external scheme and its place among them.
    External(external::ExternalScheme, usize),
}

impl Shown {
    /// Its name in tables.
    pub fn name(&self) -> &str {
        match self {
            Shown::Registered(s) => s.name(),
            Shown::External(e, _) => &e.name,
        }
    }
    /// Its label in legends and tables.
    pub fn label(&self) -> &str {
        match self {
            Shown::Registered(s) => s.label(),
            Shown::External(e, _) => &e.label,
        }
    }
    /// The lower bound (drawn as a floor).
    pub fn is_bound(&self) -> bool {
        matches!(self, Shown::Registered(s) if s.is_bound())
    }
    /// One of our learned schemes (an external scheme's training is not ours to know).
    pub fn is_learned(&self) -> bool {
        matches!(self, Shown::Registered(s) if s.is_learned())
    }
}

/// Every scheme the tables of results directory `root` may hold, in legend and table order:
/// the registered ones, then the external schemes declared there.
pub fn shown(root: &std::path::Path) -> Result<Vec<Shown>> {
    let mut all: Vec<Shown> = Scheme::all().map(Shown::Registered).collect();
    all.extend(
        external::declared(root)?
            .into_iter()
            .enumerate()
            .map(|(i, e)| Shown::External(e, i)),
    );
    Ok(all)
}

impl PartialEq for Scheme {
    fn eq(&self, other: &Self) -> bool {
        self.0 == other.0
    }
}
impl Eq for Scheme {}
impl PartialOrd for Scheme {
    fn partial_cmp(&self, other: &Self) -> Option<std::cmp::Ordering> {
        Some(self.cmp(other))
    }
}
impl Ord for Scheme {
    fn cmp(&self, other: &Self) -> std::cmp::Ordering {
        self.0.cmp(&other.0)
    }
}
impl std::hash::Hash for Scheme {
    fn hash<H: std::hash::Hasher>(&self, state: &mut H) {
        self.0.hash(state)
    }
}

impl fmt::Debug for Scheme {
    fn fmt(&self, f: &mut fmt::Formatter<'_>) -> fmt::Result {
        write!(f, "Scheme({})", self.name())
    }
}

impl fmt::Display for Scheme {
    fn fmt(&self, f: &mut fmt::Formatter<'_>) -> fmt::Result {
        f.write_str(self.name())
    }
}

impl FromStr for Scheme {
    type Err = Error;
    fn from_str(s: &str) -> Result<Self, Error> {
        Scheme::all().find(|x| x.name() == s).ok_or_else(|| {
            Error::param(
                "scheme",
                s,
                format!("valid schemes: {}", Scheme::valid_names()),
            )
        })
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn names_and_labels_are_distinct() {
        let all: Vec<Scheme> = Scheme::all().collect();
        for (i, a) in all.iter().enumerate() {
            assert_eq!(a.name().parse::<Scheme>().unwrap(), *a);
            for b in &all[i + 1..] {
                assert_ne!(a.name(), b.name());
                assert_ne!(a.label(), b.label());
            }
        }
    }

    #[test]
    fn every_algorithm_is_a_scheme_and_baselines_make_policies() {
        for algo in Algo::all() {
            assert_eq!(Scheme::of_algo(algo).name(), algo.name());
        }
        for s in Scheme::all() {
            assert_eq!(
                s.baseline().is_ok(),
                !s.is_learned() && !s.is_bound(),
                "{s}"
            );
        }
        let e = "ppo".parse::<Scheme>().unwrap_err().to_string();
        assert!(e.contains("kf-greedy") && e.contains("sac"), "{e}");
    }
}
