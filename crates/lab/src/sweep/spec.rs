//! Sweep files as written: `base` overrides, `axes` (cross product), `paired` groups of lists
//! that vary together, `schemes`, replicate `seeds`, budget `profiles` ([`super::profile`]),
//! each learner's section, and every check of them with the line of the key at fault; their
//! expansion into jobs is [`super::expand`].

use std::collections::BTreeMap;
use std::path::Path;

use serde::{Deserialize, Serialize};

use super::profile::{builtin_profiles, Profile};
use crate::error::{Error, Result};
use crate::schemes::Scheme;
use uav_isac_rl::agents::{Algo, AlgoConfig};
use uav_isac_sim::params::SystemParams;
use uav_isac_sim::yaml::{self, Value};

/// One grid point: the swept parameters' values, in a fixed order.
pub type Point = Vec<(String, Value)>;

/// A sweep file as written.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
pub struct SweepFile {
    /// Name of the sweep: names its tables `results/<name>.parquet`.
    pub name: String,
    /// The file's text (for the line of a key in error messages).
    #[serde(skip)]
    pub source: String,
    /// What the sweep is for (free text).
    #[serde(default)]
    pub description: String,
    /// Parameter overrides applied to every job.
    #[serde(default)]
    pub base: BTreeMap<String, Value>,
    /// Parameters crossed with each other: name → list of values.
    #[serde(default)]
    pub axes: BTreeMap<String, Vec<Value>>,
    /// Groups of parameters whose lists vary together (equal lengths), crossed with the axes.
    #[serde(default)]
    pub paired: Vec<BTreeMap<String, Vec<Value>>>,
    /// Schemes to run at every point.
    pub schemes: Vec<String>,
    /// Replicate training seeds of the learned schemes.
    #[serde(default = "default_seeds")]
    pub seeds: Vec<u64>,
    /// Also write a per-slot trace of these evaluation seeds for every point and scheme.
    #[serde(default)]
    pub trace_seeds: Vec<u64>,
    /// Also write the topology and EIRP footprint of this slot (0-based) of each trace seed.
    #[serde(default)]
    pub snapshot_slot: Option<usize>,
    /// Also judge every training's two policies, the one it returned (keep-best's) and the
    /// final one, on this many held-out validation episodes at each point it is evaluated at,
    /// beside every baseline on the same episodes (a `holdout` job per training and point, and
    /// per baseline and point; `<name>_holdout.parquet`). Absent: no such jobs, and the file's
    /// recorded form is as before the key existed.
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub holdout_episodes: Option<usize>,
    /// Profiles added to (or replacing) the built-in smoke, quick and paper.
    #[serde(default)]
    pub profiles: BTreeMap<String, Profile>,
    /// Each learner's hyperparameter overrides, under its name (`sac:`, `a2c:`, `rsac:`). In
    /// any learner section, `hp_file: PATH` (relative to the sweep file) names a file as
    /// `--hp-file` reads it; its keys apply first, the section's own after them, so the job ids
    /// are those of the keys written out.
    #[serde(flatten)]
    pub learners: LearnerSections,
    /// Parameters at which the learned schemes train, overriding the point's: each trains
    /// once there (one job for every point) and is evaluated at every point. Only a scheme
    /// that runs at any number of users may train at another `k_users` than it is evaluated.
    #[serde(default)]
    pub train_at: BTreeMap<String, Value>,
}

impl SweepFile {
    /// The defaults with the file's `base:` overrides; a bad one is an error at its line of
    /// the file `origin`.
    pub fn base_params(&self, origin: &str) -> Result<SystemParams> {
        let mut base = SystemParams::default();
        for (name, v) in self
            .base
            .iter()
            .filter(|(n, _)| self.setting_of(n) == Ok(None))
        {
            base.set_value(name, v.clone())
                .map_err(|e| self.located(origin, &format!("base.{name}"), e.to_string()))?;
        }
        Ok(base)
    }
}

fn default_seeds() -> Vec<u64> {
    vec![0]
}

/// The top-level keys of a sweep file besides the learners' sections.
const SWEEP_FILE_FIELDS: &str = "name, description, base, axes, paired, schemes, seeds, \
                                 trace_seeds, snapshot_slot, holdout_episodes, profiles, \
                                 train_at";

/// The learners' sections of a sweep file: each registered learner's hyperparameter overrides
/// under its name. Written in registry order, the built-in learners' always (the form of every
/// table's recorded sweep so far), another's when given; read, any other key is an error.
#[derive(Debug, Clone, PartialEq, Default)]
pub struct LearnerSections(BTreeMap<String, BTreeMap<String, Value>>);

impl Serialize for LearnerSections {
    fn serialize<S: serde::Serializer>(&self, s: S) -> std::result::Result<S::Ok, S::Error> {
        use serde::ser::SerializeMap;
        let empty = BTreeMap::new();
        let mut m = s.serialize_map(None)?;
        for algo in Algo::all() {
            let given = self.0.get(algo.name());
            if given.is_some() || uav_isac_rl::agents::BUILTIN.contains(&algo) {
                m.serialize_entry(algo.name(), given.unwrap_or(&empty))?;
            }
        }
        m.end()
    }
}

impl<'de> Deserialize<'de> for LearnerSections {
    fn deserialize<D: serde::Deserializer<'de>>(d: D) -> std::result::Result<Self, D::Error> {
        use serde::de::Error as _;
        let raw = BTreeMap::<String, Value>::deserialize(d)?;
        let mut sections = BTreeMap::new();
        for (key, v) in raw {
            if key.parse::<Algo>().is_err() {
                return Err(D::Error::custom(format!(
                    "unknown field `{key}`; valid fields: {SWEEP_FILE_FIELDS}, or a learner's \
                     section ({})",
                    Algo::names()
                )));
            }
            let section = match v {
                Value::Null => BTreeMap::new(),
                v => yaml::from_value(v).map_err(|e| {
                    D::Error::custom(format!("{key}: a map of hyperparameters: {e}"))
                })?,
            };
            sections.insert(key, section);
        }
        Ok(LearnerSections(sections))
    }
}

impl SweepFile {
    /// The file's hyperparameter overrides of `algo` (its section; empty when none).
    pub fn overrides(&self, algo: Algo) -> &BTreeMap<String, Value> {
        static EMPTY: BTreeMap<String, Value> = BTreeMap::new();
        self.learners.0.get(algo.name()).unwrap_or(&EMPTY)
    }

    fn overrides_mut(&mut self, algo: Algo) -> &mut BTreeMap<String, Value> {
        self.learners.0.entry(algo.name().to_string()).or_default()
    }

    /// Replaces each learner section's `hp_file:` by the keys of the file it names (every key
    /// checked as `--hp-file` checks it), the section's own keys after them.
    fn inline_hp_files(&mut self, origin: &str) -> Result<()> {
        let dir = Path::new(origin).parent().unwrap_or(Path::new(""));
        for algo in Algo::all() {
            let Some(value) = self.overrides(algo).get(HP_FILE_KEY).cloned() else {
                continue;
            };
            let key = format!("{}.{HP_FILE_KEY}", algo.name());
            let at = |e: String| self.located(origin, &key, e);
            let path = dir.join(
                value
                    .as_str()
                    .ok_or_else(|| at("must be a path, relative to the sweep file".into()))?,
            );
            let text =
                std::fs::read_to_string(&path).map_err(|e| at(Error::io(&path, e).to_string()))?;
            let hp_origin = path.display().to_string();
            AlgoConfig::from_yaml(algo, &text, &hp_origin).map_err(|e| at(e.to_string()))?;
            let keys: BTreeMap<String, Value> =
                yaml::parse(&text, &hp_origin).map_err(|e| at(e.to_string()))?;
            let section = self.overrides_mut(algo);
            section.remove(HP_FILE_KEY);
            let own = std::mem::replace(section, keys);
            section.extend(own);
        }
        Ok(())
    }
}

/// The learner-section key naming a hyperparameter file (`SweepFile::learners`).
pub const HP_FILE_KEY: &str = "hp_file";

impl SweepFile {
    /// Reads a sweep file; errors name the file, line and column.
    pub fn load(path: &Path) -> Result<Self> {
        let text = std::fs::read_to_string(path).map_err(|e| Error::io(path, e))?;
        Self::from_str(&text, &path.display().to_string())
    }

    /// Parses a sweep file's text; `origin` is its path: errors name it, and a learner
    /// section's `hp_file:` is relative to its directory.
    pub fn from_str(text: &str, origin: &str) -> Result<Self> {
        let mut s: SweepFile = yaml::parse(text, origin)?;
        s.source = text.to_string();
        s.inline_hp_files(origin)?;
        s.check(origin)?;
        Ok(s)
    }

    /// Where parameter `name` is set in the file: `axes`, `paired` or `base`.
    pub(super) fn section_of(&self, name: &str) -> &'static str {
        if self.axes.contains_key(name) {
            "axes"
        } else if self.paired.iter().any(|g| g.contains_key(name)) {
            "paired"
        } else {
            "base"
        }
    }

    /// An error about `key` (`section.name`, or a top-level key) at its line of the file.
    pub(super) fn located(&self, origin: &str, key: &str, message: String) -> Error {
        let key = key.split(' ').next().unwrap_or(key);
        let (section, name) = match key.split_once('.') {
            Some((s, n)) => (Some(s), n),
            None => (None, key.split('[').next().unwrap_or(key)),
        };
        let path = match key_line(&self.source, section, name) {
            Some(l) => format!("{origin}:{l}"),
            None => origin.to_string(),
        };
        Error::yaml(path, format!("{key}: {message}"))
    }

    fn check(&self, origin: &str) -> Result<()> {
        let bad = |key: &str, msg: String| Err(self.located(origin, key, msg));
        if self.name.is_empty()
            || !self
                .name
                .chars()
                .all(|c| c.is_ascii_alphanumeric() || c == '_' || c == '-')
        {
            return bad(
                "name",
                format!(
                    "{:?} must be non-empty letters, digits, '_' or '-'",
                    self.name
                ),
            );
        }
        if self.schemes.is_empty() {
            return bad(
                "schemes",
                format!("empty; valid schemes: {}", Scheme::valid_names()),
            );
        }
        for s in &self.schemes {
            if s.parse::<Scheme>().is_err() {
                return bad(
                    "schemes",
                    format!(
                        "unknown scheme {s:?}; valid schemes: {}",
                        Scheme::valid_names()
                    ),
                );
            }
        }
        if self.snapshot_slot.is_some() && self.trace_seeds.is_empty() {
            return bad(
                "snapshot_slot",
                "needs trace_seeds (the episodes to snapshot)".into(),
            );
        }
        if self.seeds.is_empty() {
            return bad("seeds", "empty list".into());
        }
        if let Some(n) = self.holdout_episodes.filter(|n| !(1..=100_000).contains(n)) {
            return bad("holdout_episodes", format!("{n}: valid range 1..=100000"));
        }
        for (name, values) in &self.axes {
            if values.is_empty() {
                return bad(&format!("axes.{name}"), "empty axis".into());
            }
        }
        for (g, group) in self.paired.iter().enumerate() {
            let lens: Vec<usize> = group.values().map(|v| v.len()).collect();
            if group.is_empty() || lens.contains(&0) || lens.windows(2).any(|w| w[0] != w[1]) {
                return bad(
                    &format!("paired[{g}]"),
                    format!("lists must be non-empty and of equal length, got {lens:?}"),
                );
            }
        }
        let mut seen = std::collections::BTreeSet::new();
        let all_names = self
            .axes
            .keys()
            .chain(self.paired.iter().flat_map(|g| g.keys()));
        for name in all_names {
            if !seen.insert(name.clone()) {
                return bad(name, "swept twice (in axes and/or paired)".into());
            }
            self.setting_of(name).map_err(|e| {
                let key = format!("{}.{name}", self.section_of(name));
                self.located(origin, &key, e)
            })?;
        }
        for name in self.base.keys() {
            self.setting_of(name)
                .map_err(|e| self.located(origin, &format!("base.{name}"), e))?;
        }
        Ok(())
    }

    /// What a key of `base`, `axes` or `paired` sets: None for a system parameter; for a
    /// scheme setting, the schemes of this sweep it is given to and the setting's key (a bare
    /// key goes to every scheme of the sweep that has it, `<scheme>.<key>` to that scheme).
    /// An error for a key that is neither, or that no scheme of the sweep reads.
    pub(super) fn setting_of<'a>(
        &self,
        name: &'a str,
    ) -> std::result::Result<Option<(Vec<Scheme>, &'a str)>, String> {
        if uav_isac_sim::params::PARAM_DOCS.iter().any(|d| d.0 == name) {
            return Ok(None);
        }
        let schemes: Vec<Scheme> = self.schemes.iter().filter_map(|s| s.parse().ok()).collect();
        let (targets, key): (Vec<Scheme>, &str) = match name.split_once('.') {
            Some((scheme, key)) => {
                let scheme: Scheme = scheme.parse().map_err(|e: Error| e.to_string())?;
                if !schemes.contains(&scheme) {
                    return Err(format!("{scheme} is not among this sweep's schemes"));
                }
                (vec![scheme], key)
            }
            None => (
                schemes
                    .iter()
                    .copied()
                    .filter(|s| s.settings().is_some_and(|d| d.has(name)))
                    .collect(),
                name,
            ),
        };
        let has = |s: &Scheme| s.settings().is_some_and(|d| d.has(key));
        if !targets.is_empty() && targets.iter().all(has) {
            return Ok(Some((targets, key)));
        }
        let mut valid = SystemParams::valid_names();
        for s in &schemes {
            if let Some(d) = s.settings() {
                let keys: Vec<&str> = d.keys().collect();
                valid.push_str(&format!(", {s}.{{{}}}", keys.join(", ")));
            }
        }
        let readers: Vec<&str> = Scheme::all()
            .filter(|s| s.settings().is_some_and(|d| d.has(key)))
            .map(|s| s.name())
            .collect();
        if name.contains('.') || readers.is_empty() {
            Err(Error::unknown(name, &valid).to_string())
        } else {
            Err(format!(
                "a setting of {}, none of which this sweep runs",
                readers.join(", ")
            ))
        }
    }

    /// All profiles: built-in ones, then the file's.
    pub fn profiles(&self) -> BTreeMap<String, Profile> {
        let mut p = builtin_profiles();
        p.extend(self.profiles.clone());
        p
    }

    /// The grid points: the cross product of the axes and the paired groups.
    pub fn points(&self) -> Vec<Point> {
        let mut points: Vec<Point> = vec![vec![]];
        for (name, values) in &self.axes {
            points = points
                .into_iter()
                .flat_map(|p| {
                    values
                        .iter()
                        .map(move |v| [p.clone(), vec![(name.clone(), v.clone())]].concat())
                })
                .collect();
        }
        for group in &self.paired {
            let len = group.values().next().map(|v| v.len()).unwrap_or(0);
            points = points
                .into_iter()
                .flat_map(|p| {
                    (0..len).map(move |i| {
                        let mut q = p.clone();
                        q.extend(group.iter().map(|(n, v)| (n.clone(), v[i].clone())));
                        q
                    })
                })
                .collect();
        }
        points
    }
}

/// The 1-based line of key `name` in `text`: under top-level `section:` when given (a deeper
/// indented line, or a `- name:` item of a list such as `paired`), else a top-level key.
fn key_line(text: &str, section: Option<&str>, name: &str) -> Option<usize> {
    let is_key = |l: &str, k: &str| {
        let t = l.trim_start().trim_start_matches("- ");
        t.strip_prefix(k)
            .is_some_and(|r| r.trim_start().starts_with(':'))
    };
    let lines: Vec<&str> = text.lines().collect();
    match section {
        None => lines
            .iter()
            .position(|l| is_key(l, name) && !l.starts_with(' ')),
        Some(sec) => {
            let start = lines
                .iter()
                .position(|l| !l.starts_with(' ') && is_key(l, sec))?;
            lines[start + 1..]
                .iter()
                .take_while(|l| {
                    l.starts_with(' ')
                        || l.starts_with('-')
                        || l.trim().is_empty()
                        || l.trim_start().starts_with('#')
                })
                .position(|l| is_key(l, name))
                .map(|i| start + 1 + i)
        }
    }
    .map(|i| i + 1)
}
