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
use uav_isac_sim::yaml;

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
        for (name, v) in point {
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

    /// Expands into jobs at `profile`; every parameter and hyperparameter is resolved and
    /// validated here, so a bad value fails before anything runs.
    ///
    /// Longer than a screen: resolution (profile, base, hyperparameters) and the nested
    /// point × scheme × seed expansion with their job kinds are kept in one reading order,
    /// the order in which job ids are made.
    pub fn expand(&self, profile_name: &str, origin: &str) -> Result<Expanded> {
        let profiles = self.profiles();
        let profile = profiles.get(profile_name).ok_or_else(|| {
            let valid = profiles.keys().cloned().collect::<Vec<_>>().join(", ");
            let message = format!("unknown profile {profile_name:?}; valid profiles: {valid}");
            Error::yaml(origin, message)
        })?;
        let at = |key: String, e: &dyn std::fmt::Display| self.located(origin, &key, e.to_string());
        let base = self.base_params(origin)?;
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
        // The file's held-out episodes, capped by the profile's.
        let held_out = self
            .holdout_episodes
            .map(|n| profile.holdout_episodes.map_or(n, |cap| n.min(cap)));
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
                    &Error::param("snapshot_slot", slot, reason),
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
                    Some(algo) => Some(
                        profile
                            .episodes(algo, profile_name)
                            .map_err(|e| Error::yaml(origin, e))?,
                    ),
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
                    // On the held-out episodes: each training's two policies, and every
                    // baseline as the reference they are judged against.
                    let judged = learned || !parsed.is_bound();
                    if let Some(n) = held_out.filter(|_| judged) {
                        let holdout = Job::new(JobSpec {
                            kind: JobKind::Holdout,
                            scheme: scheme.clone(),
                            params: params.clone(),
                            seed: seed.unwrap_or(0),
                            episodes: n,
                            learner: None,
                            depends_on: depends_on.clone(),
                        });
                        push(holdout, &point, &mut jobs);
                    }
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
pub fn show_point(point: &Point) -> String {
    point
        .iter()
        .map(|(n, v)| format!("{n}={}", yaml::to_inline(v)))
        .collect::<Vec<_>>()
        .join(", ")
}
