//! Sweep files and their expansion: `base` overrides, `axes` (cross product), `paired` groups of
//! lists that vary together, `schemes`, replicate `seeds` and named budget `profiles` → a list of
//! [`JobSpec`]s, fully resolved (stage two of the configuration: derived values once, here).

use std::collections::BTreeMap;
use std::path::Path;

use serde::{Deserialize, Serialize};

use super::job::{Job, JobKind, JobSpec};
use crate::schemes::Scheme;
use uav_isac_rl::agents::{Algo, AlgoConfig};
use uav_isac_rl::nn::Precision;
use uav_isac_sim::error::{Error, Result};
use uav_isac_sim::params::SystemParams;
use uav_isac_sim::yaml::{self, Value};

/// Training and evaluation budget of a profile.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
#[serde(try_from = "ProfileForm", into = "ProfileForm")]
pub struct Profile {
    /// Training episodes per job, by learner name. A learner the profile names none for takes
    /// what its algorithm derives (R-SAC: a tenth of SAC's, at least 1; it starts from the
    /// planner, and a step costs more), or its jobs are an error.
    pub episodes: BTreeMap<String, usize>,
    /// Evaluation episodes (seeds 100, 101, …).
    pub eval_episodes: usize,
    /// Replicate training seeds 0..seeds (overrides the file's `seeds` when given).
    pub seeds: Option<usize>,
    /// Hidden widths of every learner's networks (default: each algorithm's own).
    pub hidden: Option<Vec<usize>>,
    /// Precision of every learner's training products (default: each algorithm's own, f32).
    pub precision: Option<Precision>,
}

/// The suffix of a learner's episodes key in a profile (`sac_episodes`).
const EPISODES_SUFFIX: &str = "_episodes";

/// A profile as written: each learner's episodes as `<name>_episodes` (the form of every
/// sweep file and table so far) or in one `episodes: {<name>: n}` map.
#[derive(Serialize, Deserialize)]
struct ProfileForm {
    #[serde(default, skip_serializing)]
    episodes: BTreeMap<String, usize>,
    /// `<name>_episodes` keys, in registry order when written (and, read, any other key:
    /// refused).
    #[serde(flatten)]
    keyed: yaml::Mapping,
    eval_episodes: usize,
    #[serde(default)]
    seeds: Option<usize>,
    #[serde(default)]
    hidden: Option<Vec<usize>>,
    #[serde(default, skip_serializing_if = "Option::is_none")]
    precision: Option<Precision>,
}

impl TryFrom<ProfileForm> for Profile {
    type Error = String;
    fn try_from(f: ProfileForm) -> std::result::Result<Self, String> {
        let mut episodes = f.episodes;
        for name in episodes.keys() {
            name.parse::<Algo>()
                .map_err(|e| format!("episodes.{name}: {e}"))?;
        }
        for (key, v) in f.keyed {
            let key = yaml::to_inline(&key);
            let learner = key
                .strip_suffix(EPISODES_SUFFIX)
                .filter(|n| n.parse::<Algo>().is_ok())
                .ok_or_else(|| {
                    let keyed: Vec<String> = Algo::all()
                        .iter()
                        .map(|a| format!("{}{EPISODES_SUFFIX}", a.name()))
                        .collect();
                    format!(
                        "unknown field `{key}`; valid fields: episodes, {}, eval_episodes, seeds, hidden, precision",
                        keyed.join(", ")
                    )
                })?;
            let n = yaml::from_value::<usize>(v).map_err(|e| format!("{key}: {e}"))?;
            if episodes.insert(learner.to_string(), n).is_some() {
                return Err(format!("{key}: also given in episodes.{learner}"));
            }
        }
        Ok(Profile {
            episodes,
            eval_episodes: f.eval_episodes,
            seeds: f.seeds,
            hidden: f.hidden,
            precision: f.precision,
        })
    }
}

impl From<Profile> for ProfileForm {
    fn from(p: Profile) -> Self {
        let mut keyed = yaml::Mapping::new();
        for algo in Algo::all() {
            if let Some(&n) = p.episodes.get(algo.name()) {
                keyed.insert(format!("{}{EPISODES_SUFFIX}", algo.name()).into(), n.into());
            }
        }
        ProfileForm {
            episodes: BTreeMap::new(),
            keyed,
            eval_episodes: p.eval_episodes,
            seeds: p.seeds,
            hidden: p.hidden,
            precision: p.precision,
        }
    }
}

impl Profile {
    /// Training episodes of `algo`'s jobs; an error naming the profile when it gives none.
    pub fn episodes(&self, algo: Algo, profile: &str) -> Result<usize> {
        algo.episodes(&self.episodes).ok_or_else(|| {
            Error::param(
                &format!("profiles.{profile}.{}{EPISODES_SUFFIX}", algo.name()),
                "none",
                "the profile names no training episodes for this learner",
            )
        })
    }
}

/// The built-in profiles; a sweep file may override them or add its own.
pub fn builtin_profiles() -> BTreeMap<String, Profile> {
    let p = |sac: usize, a2c: usize, eval, seeds, hidden: Option<Vec<usize>>| Profile {
        episodes: BTreeMap::from([
            (Algo::SAC.name().to_string(), sac),
            (Algo::A2C.name().to_string(), a2c),
        ]),
        eval_episodes: eval,
        seeds,
        hidden,
        precision: None,
    };
    // smoke: one seed and tiny networks, every code path in seconds. quick and paper use the
    // file's seeds.
    BTreeMap::from([
        ("smoke".to_string(), p(4, 8, 3, Some(1), Some(vec![16, 16]))),
        ("quick".to_string(), p(5_000, 100_000, 100, None, None)),
        // quick with bf16 products on the AMX unit (an error on CPUs without it).
        (
            "quick-bf16".to_string(),
            Profile {
                precision: Some(Precision::Bf16),
                ..p(5_000, 100_000, 100, None, None)
            },
        ),
        ("paper".to_string(), p(10_000, 10_000, 100, None, None)),
        // The paper's budget with bf16 products on the AMX unit (an error on CPUs without it:
        // use `paper`, the same protocol in f32).
        (
            "paper-bf16".to_string(),
            Profile {
                precision: Some(Precision::Bf16),
                ..p(10_000, 10_000, 100, None, None)
            },
        ),
    ])
}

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
    /// The defaults with the file's `base:` overrides (the parameter that failed, if one did).
    pub fn base_params(&self) -> std::result::Result<SystemParams, (String, Error)> {
        let mut base = SystemParams::default();
        for (name, v) in &self.base {
            base.set_value(name, v.clone())
                .map_err(|e| (name.clone(), e))?;
        }
        Ok(base)
    }
}

fn default_seeds() -> Vec<u64> {
    vec![0]
}

/// One grid point: the swept parameters' values, in a fixed order.
pub type Point = Vec<(String, Value)>;

/// The sweep expanded: its jobs and, per evaluation or trace job, the grid point.
#[derive(Debug, Clone)]
pub struct Expanded {
    pub name: String,
    pub jobs: Vec<Job>,
    /// Swept parameter names (table columns), in order.
    pub swept: Vec<String>,
    /// Grid point of every job id.
    pub points: BTreeMap<String, Point>,
    pub spec_yaml: String,
    /// The profile the jobs were expanded at.
    pub profile: String,
    /// Evaluation jobs of declared external schemes (`Expanded::with_external`): merged into
    /// the tables like the others, never run by the sweep (a binding writes them).
    pub external: Vec<Job>,
}

impl Expanded {
    /// Adds the evaluation jobs of the external schemes declared for this sweep: one per grid
    /// point, specified as a baseline's evaluation there (the point's parameters, the
    /// profile's evaluation episodes, seed 0), so its id says which episodes it holds.
    pub fn with_external(mut self, schemes: &[crate::schemes::external::ExternalScheme]) -> Self {
        for ext in schemes.iter().filter(|e| e.sweeps.contains(&self.name)) {
            for (job, point) in self.external_jobs(&ext.name) {
                if !self.external.iter().any(|j| j.id == job.id) {
                    self.points.insert(job.id.clone(), point);
                    self.external.push(job);
                }
            }
        }
        self
    }

    /// The evaluation job of external scheme `name` at each grid point, with the point, in
    /// the sweep's point order. A point's parameters are those of its evaluation jobs (a
    /// KF-RAND-only reading reset as for every other scheme).
    pub fn external_jobs(&self, name: &str) -> Vec<(Job, Point)> {
        let mut out: Vec<(Job, Point)> = Vec::new();
        for job in self.jobs.iter().filter(|j| j.spec.kind == JobKind::Eval) {
            let Some(point) = self.points.get(&job.id) else {
                continue;
            };
            if out.iter().any(|(_, p)| p == point) {
                continue;
            }
            let params = crate::schemes::job_params(name, &job.spec.params);
            let ext = Job::new(JobSpec {
                kind: JobKind::Eval,
                scheme: name.to_string(),
                params,
                seed: 0,
                episodes: job.spec.episodes,
                learner: None,
                depends_on: None,
            });
            out.push((ext, point.clone()));
        }
        out
    }

    /// Every job whose result the tables merge: the sweep's and the external schemes'.
    pub fn merged_jobs(&self) -> impl Iterator<Item = &Job> {
        self.jobs.iter().chain(&self.external)
    }
}

/// The top-level keys of a sweep file besides the learners' sections.
const SWEEP_FILE_FIELDS: &str = "name, description, base, axes, paired, schemes, seeds, \
                                 trace_seeds, snapshot_slot, profiles, train_at";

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
    fn section_of(&self, name: &str) -> &'static str {
        if self.axes.contains_key(name) {
            "axes"
        } else if self.paired.iter().any(|g| g.contains_key(name)) {
            "paired"
        } else {
            "base"
        }
    }

    /// An error about `key` (`section.name`, or a top-level key) at its line of the file.
    fn located(&self, origin: &str, key: &str, message: String) -> Error {
        let key = key.split(' ').next().unwrap_or(key);
        let (section, name) = match key.split_once('.') {
            Some((s, n)) => (Some(s), n),
            None => (None, key.split('[').next().unwrap_or(key)),
        };
        let line = key_line(&self.source, section, name);
        Error::Yaml {
            path: match line {
                Some(l) => format!("{origin}:{l}"),
                None => origin.to_string(),
            },
            message: format!("{key}: {message}"),
        }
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
            if uav_isac_sim::params::PARAM_DOCS.iter().all(|d| d.0 != name) {
                let e = Error::unknown(name, &SystemParams::valid_names());
                let key = format!("{}.{name}", self.section_of(name));
                return Err(self.located(origin, &key, e.to_string()));
            }
        }
        Ok(())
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

    /// Every algorithm's configuration at `profile`: defaults, the profile's widths and
    /// precision, then the file's overrides, validated (errors name the file's key).
    fn learners(&self, profile: &Profile, origin: &str) -> Result<Vec<AlgoConfig>> {
        let at = |key: String, e: Error| self.located(origin, &key, e.to_string());
        let mut learners = Vec::new();
        for algo in Algo::all() {
            let mut c = algo
                .default_config()
                .with_profile(profile.hidden.as_deref(), profile.precision);
            for (name, v) in self.overrides(algo) {
                c = c
                    .with_field(name, v.clone())
                    .map_err(|e| at(format!("{}.{name}", algo.name()), e))?;
            }
            // The values only: a specification is valid on any machine, so collect, verify and
            // dry runs work where the training could not (`sweep` checks the machine for the
            // trainings it is about to run).
            c.validate_values().map_err(|e| at(algo.name().into(), e))?;
            learners.push(c);
        }
        Ok(learners)
    }

    /// The parameters at `point`, validated; an invalid value names its key in `base:` or an
    /// axis, and the point.
    /// The parameters a learned scheme trains at for a point at `params` (`train_at`
    /// applied); a scheme that runs only at its training K may not change `k_users`.
    fn train_params(
        &self,
        params: &SystemParams,
        scheme: Scheme,
        origin: &str,
    ) -> Result<SystemParams> {
        let mut train = params.clone();
        for (name, v) in &self.train_at {
            train
                .set_value(name, v.clone())
                .and_then(|_| train.validate())
                .map_err(|e| self.located(origin, &format!("train_at.{name}"), e.to_string()))?;
        }
        let any_k = scheme.algo().is_some_and(Algo::runs_at_any_k);
        if scheme.is_learned() && !any_k && train.k_users != params.k_users {
            return Err(self.located(
                origin,
                "train_at.k_users",
                format!(
                    "{scheme} runs only at the K it trained at (k_users = {}), not at {}; only \
                     rsac trains once for any K",
                    train.k_users, params.k_users
                ),
            ));
        }
        Ok(train)
    }

    fn point_params(
        &self,
        base: &SystemParams,
        point: &Point,
        origin: &str,
    ) -> Result<SystemParams> {
        let at = |key: String, e: Error| self.located(origin, &key, e.to_string());
        let mut params = base.clone();
        for (name, v) in point {
            params
                .set_value(name, v.clone())
                .map_err(|e| at(format!("{}.{name}", self.section_of(name)), e))?;
        }
        params.validate().map_err(|e| match &e {
            Error::InvalidParam { name, .. } => {
                let key = format!("{}.{name}", self.section_of(name));
                let label = show_point(point);
                let label = if label.is_empty() {
                    "the base point".into()
                } else {
                    label
                };
                self.located(origin, &key, format!("at {label}: {e}"))
            }
            _ => at(format!("point {}", show_point(point)), e),
        })?;
        Ok(params)
    }

    /// Expands into jobs at `profile`; every parameter and hyperparameter is resolved and
    /// validated here, so a bad value fails before anything runs.
    ///
    /// Longer than a screen: resolution (profile, base, hyperparameters) and the nested
    /// point × scheme × seed expansion with their job kinds are kept in one reading order,
    /// the order in which job ids are made.
    pub fn expand(&self, profile_name: &str, origin: &str) -> Result<Expanded> {
        let profiles = self.profiles();
        let profile = profiles.get(profile_name).ok_or_else(|| Error::Yaml {
            path: origin.to_string(),
            message: format!(
                "unknown profile {profile_name:?}; valid profiles: {}",
                profiles.keys().cloned().collect::<Vec<_>>().join(", ")
            ),
        })?;
        let at = |key: String, e: Error| self.located(origin, &key, e.to_string());
        let base = self
            .base_params()
            .map_err(|(name, e)| at(format!("base.{name}"), e))?;
        let learners = self.learners(profile, origin)?;
        let seeds: Vec<u64> = match profile.seeds {
            Some(n) => (0..n as u64).collect(),
            None => self.seeds.clone(),
        };
        let swept: Vec<String> = self
            .points()
            .first()
            .map(|p| p.iter().map(|(n, _)| n.clone()).collect())
            .unwrap_or_default();
        let mut jobs: Vec<Job> = Vec::new();
        let mut points = BTreeMap::new();
        let mut push = |job: Job, point: &Point, jobs: &mut Vec<Job>| {
            points.insert(job.id.clone(), point.clone());
            if !jobs.iter().any(|j| j.id == job.id) {
                jobs.push(job);
            }
        };
        for point in self.points() {
            let params = self.point_params(&base, &point, origin)?;
            if let Some(slot) = self.snapshot_slot.filter(|&s| s >= params.n_slots) {
                let reason = format!("must be < n_slots = {}", params.n_slots);
                return Err(at(
                    "snapshot_slot".into(),
                    Error::param("snapshot_slot", slot, reason),
                ));
            }
            for scheme in &self.schemes {
                let parsed: Scheme = scheme.parse()?;
                let params = parsed.job_params(&params);
                let algo = parsed.algo();
                let learned = algo.is_some();
                let run_seeds: Vec<Option<u64>> = if learned {
                    seeds.iter().map(|&s| Some(s)).collect()
                } else {
                    vec![None]
                };
                let train_params = self.train_params(&params, parsed, origin)?;
                let episodes = match algo {
                    Some(algo) => {
                        Some(
                            profile
                                .episodes(algo, profile_name)
                                .map_err(|e| Error::Yaml {
                                    path: origin.to_string(),
                                    message: e.to_string(),
                                })?,
                        )
                    }
                    None => None,
                };
                for seed in run_seeds {
                    let train = algo.zip(seed).zip(episodes).map(|((algo, s), episodes)| {
                        let learner = learners.iter().find(|c| c.algo() == algo).cloned();
                        Job::new(JobSpec {
                            kind: JobKind::Train,
                            scheme: scheme.clone(),
                            params: train_params.clone(),
                            seed: s,
                            episodes,
                            learner,
                            depends_on: None,
                        })
                    });
                    let depends_on = train.as_ref().map(|t| t.id.clone());
                    if let Some(t) = train {
                        push(t, &point, &mut jobs);
                    }
                    let eval = Job::new(JobSpec {
                        kind: JobKind::Eval,
                        scheme: scheme.clone(),
                        params: params.clone(),
                        seed: seed.unwrap_or(0),
                        episodes: profile.eval_episodes,
                        learner: None,
                        depends_on: depends_on.clone(),
                    });
                    push(eval, &point, &mut jobs);
                    // The lower bound has an evaluation only: nothing acts, so no trajectory.
                    let trace_seeds: &[u64] = if parsed.is_bound() {
                        &[]
                    } else {
                        &self.trace_seeds
                    };
                    for &ts in trace_seeds {
                        let trace = Job::new(JobSpec {
                            kind: JobKind::Trace,
                            scheme: scheme.clone(),
                            params: params.clone(),
                            seed: ts,
                            episodes: 1,
                            learner: None,
                            depends_on: depends_on.clone(),
                        });
                        push(trace, &point, &mut jobs);
                        if let Some(slot) = self.snapshot_slot {
                            let snap = Job::new(JobSpec {
                                kind: JobKind::Snapshot,
                                scheme: scheme.clone(),
                                params: params.clone(),
                                seed: ts,
                                episodes: slot,
                                learner: None,
                                depends_on: depends_on.clone(),
                            });
                            push(snap, &point, &mut jobs);
                        }
                    }
                }
            }
        }
        Ok(Expanded {
            name: self.name.clone(),
            jobs,
            swept,
            points,
            spec_yaml: yaml::to_string(self),
            profile: profile_name.to_string(),
            external: Vec::new(),
        })
    }
}

/// `name=value, …` of a grid point.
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

pub fn show_point(point: &Point) -> String {
    point
        .iter()
        .map(|(n, v)| format!("{n}={}", yaml::to_inline(v)))
        .collect::<Vec<_>>()
        .join(", ")
}
