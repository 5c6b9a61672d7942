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
pub mod settings;

use std::fmt;
use std::str::FromStr;

use crate::error::{Error, Result};
use uav_isac_rl::agents::Algo;
use uav_isac_sim::baselines::Policy;
use uav_isac_sim::yaml::Mapping;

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

/// One registered scheme.
pub struct SchemeDef {
    /// Name in files and on the command line (serde form; it feeds job ids, so it never
    /// changes).
    pub name: &'static str,
    /// Label in legends and tables.
    pub label: &'static str,
    /// What acts for it: a baseline, a learner or the bound.
    pub acts: Acts,
    /// Its settings beyond the system parameters, if it has any, and how to read them.
    pub settings: Option<settings::SettingsDef>,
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
    /// Its settings' description (None: it has none).
    pub fn settings(self) -> Option<&'static settings::SettingsDef> {
        self.def().settings.as_ref()
    }

    /// Reads `given` settings (some of its keys): normalised, with a baseline's policy maker.
    /// A scheme without settings accepts only none; an error names the scheme or the key.
    pub fn read_settings(self, given: &Mapping) -> Result<settings::Read> {
        match self.settings() {
            Some(def) => (def.read)(given),
            None if given.is_empty() => Ok(settings::Read {
                normalised: Mapping::new(),
                make: None,
                bound: None,
            }),
            None => {
                let have: Vec<&str> = Scheme::all()
                    .filter(|s| s.settings().is_some())
                    .map(|s| s.name())
                    .collect();
                Err(Error::param(
                    "settings",
                    self.name(),
                    format!(
                        "{self} has no settings; schemes with settings: {}",
                        have.join(", ")
                    ),
                ))
            }
        }
    }

    /// The names of every scheme, comma separated (for error messages).
    pub fn valid_names() -> String {
        Scheme::all()
            .map(|s| s.name())
            .collect::<Vec<_>>()
            .join(", ")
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
