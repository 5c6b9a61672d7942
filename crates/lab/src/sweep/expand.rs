//! A sweep file expanded into jobs (stage two of the configuration: derived values once,
//! here): the profile resolved, every learner's configuration, the grid points, and per point
//! × scheme × seed the training, evaluation, trace and snapshot jobs, fully resolved.

use std::collections::BTreeMap;

use super::job::{Job, JobKind, JobSpec};
use super::profile::Profile;
use super::spec::SweepFile;
use crate::error::{Error, Result, SimError};
use crate::schemes::Scheme;
use uav_isac_rl::agents::{Algo, AlgoConfig};
use uav_isac_sim::params::SystemParams;
use uav_isac_sim::yaml::{self, Mapping};

use super::spec::Point;

/// The sweep expanded: its jobs and, per evaluation or trace job, the grid point.
#[derive(Debug, Clone)]
pub struct Expanded {
    /// The sweep's name.
    pub name: String,
    /// Its jobs, in the order their ids are made.
    pub jobs: Vec<Job>,
    /// Swept parameter names (table columns), in order.
    pub swept: Vec<String>,
    /// Grid point of every job id.
    pub points: BTreeMap<String, Point>,
    /// The sweep file as resolved (YAML), recorded in the merged tables.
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
    /// the sweep's point order. A point's parameters are those of its evaluation jobs (an
    /// external scheme has no settings).
    pub fn external_jobs(&self, name: &str) -> Vec<(Job, Point)> {
        let mut out: Vec<(Job, Point)> = Vec::new();
        for job in self.jobs.iter().filter(|j| j.spec.kind == JobKind::Eval) {
            let Some(point) = self.points.get(&job.id) else {
                continue;
            };
            if out.iter().any(|(_, p)| p == point) {
                continue;
            }
            let ext = Job::new(JobSpec {
                kind: JobKind::Eval,
                scheme: name.to_string(),
                params: job.spec.params.clone(),
                seed: 0,
                episodes: job.spec.episodes,
                learner: None,
                depends_on: None,
                settings: Default::default(),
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

impl SweepFile {
    /// Every algorithm's configuration at `profile`: defaults, the profile's widths and
    /// precision, then the file's overrides, validated (errors name the file's key).
    fn learners(&self, profile: &Profile, origin: &str) -> Result<Vec<AlgoConfig>> {
        let at = |key: String, e: &dyn std::fmt::Display| self.located(origin, &key, e.to_string());
        let mut learners = Vec::new();
        for algo in Algo::all() {
            let mut c = algo
                .default_config()
                .with_profile(profile.hidden.as_deref(), profile.precision);
            for (name, v) in self.overrides(algo) {
                c = c
                    .with_field(name, v.clone())
                    .map_err(|e| at(format!("{}.{name}", algo.name()), &e))?;
            }
            // The values only: a specification is valid on any machine, so collect, verify and
            // dry runs work where the training could not (`sweep` checks the machine for the
            // trainings it is about to run).
            c.validate_values()
                .map_err(|e| at(algo.name().into(), &e))?;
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
        let at = |key: String, e: &dyn std::fmt::Display| self.located(origin, &key, e.to_string());
        let mut params = base.clone();
        for (name, v) in point.iter().filter(|(n, _)| self.setting_of(n) == Ok(None)) {
            params
                .set_value(name, v.clone())
                .map_err(|e| at(format!("{}.{name}", self.section_of(name)), &e))?;
        }
        params.validate().map_err(|e| match &e {
            SimError::InvalidParam { name, .. } => {
                let key = format!("{}.{name}", self.section_of(name));
                let label = show_point(point);
                let label = if label.is_empty() {
                    "the base point".into()
                } else {
                    label
                };
                self.located(origin, &key, format!("at {label}: {e}"))
            }
            _ => at(format!("point {}", show_point(point)), &e),
        })?;
        Ok(params)
    }

    /// The settings of `scheme` at `point`, given in `base:` and by the point (a bare key for
    /// every scheme that has it, `<scheme>.<key>` for that scheme), read and normalised; an
    /// error names the key.
    fn scheme_settings(&self, scheme: Scheme, point: &Point, origin: &str) -> Result<Mapping> {
        let mut given = Mapping::new();
        let mut first_key = None;
        for (name, v) in self.base.iter().chain(point.iter().map(|(n, v)| (n, v))) {
            if let Ok(Some((targets, key))) = self.setting_of(name) {
                if targets.contains(&scheme) {
                    first_key.get_or_insert_with(|| name.clone());
                    given.insert(key.into(), v.clone());
                }
            }
        }
        let read = scheme.read_settings(&given).map_err(|e| {
            let name = first_key.clone().unwrap_or_else(|| scheme.name().into());
            let key = format!("{}.{name}", self.section_of(&name));
            let label = show_point(point);
            self.located(origin, &key, format!("at {label}: {e}"))
        })?;
        Ok(read.normalised)
    }

    /// Expands into jobs at `profile`; every parameter and hyperparameter is resolved and
    /// validated here, so a bad value fails before anything runs. Job ids are made in the
    /// order point × scheme × seed, each seed's training before its evaluations.
    pub fn expand(&self, profile_name: &str, origin: &str) -> Result<Expanded> {
        let profiles = self.profiles();
        let profile = profiles.get(profile_name).ok_or_else(|| {
            let valid = profiles.keys().cloned().collect::<Vec<_>>().join(", ");
            let message = format!("unknown profile {profile_name:?}; valid profiles: {valid}");
            Error::yaml(origin, message)
        })?;
        let base = self.base_params(origin)?;
        let plan = Plan {
            learners: self.learners(profile, origin)?,
            seeds: match profile.seeds {
                Some(n) => (0..n as u64).collect(),
                None => self.seeds.clone(),
            },
            // The file's held-out episodes, capped by the profile's.
            held_out: self
                .holdout_episodes
                .map(|n| profile.holdout_episodes.map_or(n, |cap| n.min(cap))),
            profile,
            profile_name,
            origin,
        };
        let swept: Vec<String> = self
            .points()
            .first()
            .map(|p| p.iter().map(|(n, _)| n.clone()).collect())
            .unwrap_or_default();
        let mut jobs: Vec<Job> = Vec::new();
        let mut points = BTreeMap::new();
        for point in self.points() {
            let params = self.point_params(&base, &point, origin)?;
            if let Some(slot) = self.snapshot_slot.filter(|&s| s >= params.n_slots) {
                let reason = format!("must be < n_slots = {}", params.n_slots);
                let e = Error::param("snapshot_slot", slot, reason);
                return Err(self.located(origin, "snapshot_slot", e.to_string()));
            }
            for scheme in &self.schemes {
                for job in self.scheme_jobs(&plan, &point, &params, scheme.parse()?)? {
                    points.insert(job.id.clone(), point.clone());
                    if !jobs.iter().any(|j| j.id == job.id) {
                        jobs.push(job);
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

    /// The jobs of `scheme` at a grid point (`params` its parameters): per training seed the
    /// training of a learned scheme, then the evaluation, the held-out judgement, the traces
    /// and snapshots.
    fn scheme_jobs(
        &self,
        plan: &Plan,
        point: &Point,
        params: &SystemParams,
        scheme: Scheme,
    ) -> Result<Vec<Job>> {
        let settings = self.scheme_settings(scheme, point, plan.origin)?;
        let algo = scheme.algo();
        let run_seeds: Vec<Option<u64>> = match algo {
            Some(_) => plan.seeds.iter().map(|&s| Some(s)).collect(),
            None => vec![None],
        };
        let train_params = self.train_params(params, scheme, plan.origin)?;
        let episodes = match algo {
            Some(algo) => Some(
                plan.profile
                    .episodes(algo, plan.profile_name)
                    .map_err(|e| Error::yaml(plan.origin, e))?,
            ),
            None => None,
        };
        let spec = |kind, seed, episodes, depends_on: &Option<String>| JobSpec {
            kind,
            scheme: scheme.name().to_string(),
            params: params.clone(),
            seed,
            episodes,
            learner: None,
            depends_on: depends_on.clone(),
            settings: settings.clone(),
        };
        let mut out = Vec::new();
        for seed in run_seeds {
            let train = algo.zip(seed).zip(episodes).map(|((algo, s), episodes)| {
                let learner = plan.learner_with(algo, &settings);
                learner.map(|learner| {
                    Job::new(JobSpec {
                        params: train_params.clone(),
                        learner,
                        ..spec(JobKind::Train, s, episodes, &None)
                    })
                })
            });
            let depends_on = match train.transpose()? {
                Some(t) => {
                    let id = t.id.clone();
                    out.push(t);
                    Some(id)
                }
                None => None,
            };
            let seed = seed.unwrap_or(0);
            out.push(Job::new(spec(
                JobKind::Eval,
                seed,
                plan.profile.eval_episodes,
                &depends_on,
            )));
            // On the held-out episodes: each training's two policies, and every baseline as
            // the reference they are judged against.
            let judged = scheme.is_learned() || !scheme.is_bound();
            if let Some(n) = plan.held_out.filter(|_| judged) {
                out.push(Job::new(spec(JobKind::Holdout, seed, n, &depends_on)));
            }
            // The lower bound has an evaluation only: nothing acts, so no trajectory.
            let trace_seeds: &[u64] = if scheme.is_bound() {
                &[]
            } else {
                &self.trace_seeds
            };
            for &ts in trace_seeds {
                out.push(Job::new(spec(JobKind::Trace, ts, 1, &depends_on)));
                if let Some(slot) = self.snapshot_slot {
                    out.push(Job::new(spec(JobKind::Snapshot, ts, slot, &depends_on)));
                }
            }
        }
        Ok(out)
    }
}

/// What every point of an expansion shares: the profile, the learners' configurations, the
/// training seeds and the held-out episodes.
struct Plan<'a> {
    profile: &'a Profile,
    profile_name: &'a str,
    origin: &'a str,
    learners: Vec<AlgoConfig>,
    seeds: Vec<u64>,
    held_out: Option<usize>,
}

impl Plan<'_> {
    /// `algo`'s configuration with the scheme's `settings` (R-SAC's planner margins) set.
    fn learner_with(&self, algo: Algo, settings: &Mapping) -> Result<Option<AlgoConfig>> {
        let Some(mut learner) = self.learners.iter().find(|c| c.algo() == algo).cloned() else {
            return Ok(None);
        };
        for (k, v) in settings {
            let key = k.as_str().unwrap_or_default();
            learner = learner.with_field(key, v.clone())?;
        }
        Ok(Some(learner))
    }
}

/// `name=value, …` of a grid point.
pub fn show_point(point: &Point) -> String {
    point
        .iter()
        .map(|(n, v)| format!("{n}={}", yaml::to_inline(v)))
        .collect::<Vec<_>>()
        .join(", ")
}
