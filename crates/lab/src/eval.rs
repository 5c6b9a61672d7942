//! The evaluation protocol of Section IV-A: every scheme runs the same episodes (layout and
//! target-path seeds 100, 101, …), one row per episode, mean AoI with a 95 % confidence
//! interval.

use std::path::{Path, PathBuf};

use polars::prelude::*;

use crate::error::{Error, Result};
use crate::results::columns::eval as c;
use crate::schemes::Scheme;
use uav_isac_rl::agents::policy::{LearnedPolicy, PolicyFile};
use uav_isac_sim::baselines::Policy;
use uav_isac_sim::bound::{evaluate_bound, Budget};
use uav_isac_sim::episode::{eval_seeds, evaluate, EpisodeStats};
use uav_isac_sim::params::SystemParams;

/// The per-episode statistics after `scheme` and `seed`, as (column name, values): the one
/// list of the evaluation table's columns.
pub fn episode_columns(stats: &[EpisodeStats]) -> Vec<(&'static str, Vec<f64>)> {
    let col = |f: fn(&EpisodeStats) -> f64| stats.iter().map(f).collect::<Vec<f64>>();
    vec![
        (c::MEAN_AOI, col(|s| s.mean_aoi)),
        (c::MEAN_SINR_DB, col(|s| s.mean_sinr_db)),
        (c::MEAN_SNR_P_DB, col(|s| s.mean_snr_p_db)),
        (c::FRAC_SENSED, col(|s| s.frac_sensed)),
        (c::FRAC_SINR_OK, col(|s| s.frac_sinr_ok)),
        (c::EPISODE_RETURN, col(|s| s.episode_return)),
    ]
}

/// One row per episode: scheme, seed, mean_aoi, mean_sinr_db, mean_snr_p_db, frac_sensed,
/// frac_sinr_ok, episode_return.
/// A NaN statistic (one that has no meaning for the scheme, as the lower bound's SINR) is
/// written as null.
pub fn episodes_frame(scheme: &str, stats: &[EpisodeStats]) -> Result<DataFrame> {
    let mut columns = vec![
        Column::new(c::SCHEME.into(), vec![scheme; stats.len()]),
        Column::new(
            c::SEED.into(),
            stats.iter().map(|s| s.seed as i64).collect::<Vec<i64>>(),
        ),
    ];
    for (name, values) in episode_columns(stats) {
        columns.push(if values.iter().any(|v| v.is_nan()) {
            let nullable: Vec<Option<f64>> =
                values.iter().map(|v| (!v.is_nan()).then_some(*v)).collect();
            Column::new(name.into(), nullable)
        } else {
            Column::new(name.into(), values)
        });
    }
    DataFrame::new_infer_height(columns).map_err(|e| Error::table("<episodes>", e))
}

/// What acts for a scheme: a baseline, or the trained actor of a run directory. The command
/// line (`evaluate`, `trace`), the sweep's jobs and any binding get their policies here.
// One actor per evaluation: the learned variant's size costs nothing worth a box.
#[allow(clippy::large_enum_variant)]
#[derive(Debug, Clone)]
pub enum Actor {
    /// A baseline: the scheme makes its own policy.
    Baseline(Scheme),
    /// A baseline with settings of its own (`evaluate --settings`).
    Configured {
        /// The scheme.
        scheme: Scheme,
        /// Makes its policy with those settings.
        make: Maker,
    },
    /// The lower bound within its budgets (its settings; the record's are the defaults).
    Bound(uav_isac_sim::bound::Budget),
    /// A trained policy of a run directory.
    Learned {
        /// The deterministic policy.
        policy: LearnedPolicy,
        /// The run directory and the parameters it was trained at.
        dir: PathBuf,
        /// The parameters it trained at.
        trained: Box<SystemParams>,
    },
}

/// A baseline's policy maker with its settings ([`crate::schemes::PolicyMaker`]).
#[derive(Clone)]
pub struct Maker(pub crate::schemes::PolicyMaker);

impl std::fmt::Debug for Maker {
    fn fmt(&self, f: &mut std::fmt::Formatter<'_>) -> std::fmt::Result {
        f.write_str("Maker(..)")
    }
}

impl Actor {
    /// The actor of `scheme` (a baseline, or the policy in `run_dir`) with settings: those of
    /// the YAML file `file`, then the `name=value` assignments of `sets` that are the scheme's
    /// settings. Returns it with the assignments left, the system parameters'.
    pub fn with_assignments(
        scheme: Scheme,
        run_dir: Option<&Path>,
        which: PolicyFile,
        file: Option<&Path>,
        sets: &[String],
    ) -> Result<(Self, Vec<String>)> {
        let mut given = match file {
            Some(path) => {
                let origin = path.display().to_string();
                let text = std::fs::read_to_string(path).map_err(|e| Error::io(path, e))?;
                let given = crate::schemes::settings::from_text(&text, &origin)?;
                // The file's own keys checked first, so that an error names the file.
                scheme
                    .read_settings(&given)
                    .map_err(|e| Error::yaml(origin, e.to_string()))?;
                given
            }
            None => Default::default(),
        };
        let mut params = Vec::new();
        for set in sets {
            let name = set.split_once('=').map_or(set.as_str(), |(n, _)| n.trim());
            if run_dir.is_none() && scheme.settings().is_some_and(|d| d.has(name)) {
                let (_, value) = set.split_once('=').unwrap_or_default();
                let v = uav_isac_sim::yaml::parse_value(value.trim())
                    .map_err(|e| Error::param(name, value, format!("not a YAML value: {e}")))?;
                given.insert(name.into(), v);
            } else if let Some(owner) = Scheme::all()
                .find(|s| s.settings().is_some_and(|d| d.has(name)))
                .filter(|_| !uav_isac_sim::params::SystemParams::has_key(name))
            {
                // Not a parameter but another scheme's setting: say whose.
                return Err(Error::param(
                    name,
                    set.split_once('=').map_or("", |(_, v)| v.trim()),
                    format!("a setting of {owner}, not of {scheme}"),
                ));
            } else {
                params.push(set.clone());
            }
        }
        Ok((Self::with_settings(scheme, run_dir, which, given)?, params))
    }

    /// The actor of `scheme` (a baseline, or the policy in `run_dir`) with the scheme's
    /// settings `given` (none: its defaults). An unknown key, a value out of its range, or
    /// settings for a learned scheme are refused naming the key.
    pub fn with_settings(
        scheme: Scheme,
        run_dir: Option<&Path>,
        which: PolicyFile,
        given: uav_isac_sim::yaml::Mapping,
    ) -> Result<Self> {
        if given.is_empty() {
            return Self::load_file(scheme, run_dir, which);
        }
        if run_dir.is_some() {
            return Err(Error::param(
                "settings",
                scheme.name(),
                "a trained policy's settings are its training's (config.yaml)",
            ));
        }
        Self::of_read(scheme, scheme.read_settings(&given)?).ok_or_else(|| {
            Error::param(
                "settings",
                scheme.name(),
                "a learned scheme acts through --policy",
            )
        })
    }

    /// The actor that settings `read` of `scheme` describe: a configured baseline or the
    /// bound with its budgets (None for a learned scheme).
    pub fn of_read(scheme: Scheme, read: crate::schemes::settings::Read) -> Option<Self> {
        match (read.make, read.bound) {
            (Some(make), _) => Some(Actor::Configured {
                scheme,
                make: Maker(make),
            }),
            (None, Some(budget)) => Some(Actor::Bound(budget)),
            (None, None) => None,
        }
    }

    /// The actor of `scheme`: a baseline (no `run_dir`), or the policy in `run_dir`, which
    /// must hold a run of the scheme's algorithm.
    pub fn load(scheme: Scheme, run_dir: Option<&Path>) -> Result<Self> {
        Self::load_file(scheme, run_dir, PolicyFile::Returned)
    }

    /// As [`Actor::load`], with the run directory's policy file `which` (the returned or the
    /// final policy).
    pub fn load_file(scheme: Scheme, run_dir: Option<&Path>, which: PolicyFile) -> Result<Self> {
        match (scheme.algo(), run_dir) {
            (None, None) if scheme.is_bound() => Ok(Actor::Bound(Budget::default())),
            (None, None) => Ok(Actor::Baseline(scheme)),
            (None, Some(dir)) => Err(Error::param(
                "policy",
                dir.display(),
                format!("{scheme} is a baseline; a run directory is only for a learned scheme"),
            )),
            (Some(_), None) => Err(Error::param(
                "policy",
                "none",
                format!("{scheme} needs the run directory of a trained policy"),
            )),
            (Some(algo), Some(dir)) => {
                let (policy, cfg) = LearnedPolicy::load_file(dir, which)?;
                if cfg.algo() != algo {
                    return Err(Error::param(
                        "policy",
                        dir.display(),
                        format!("holds a {} policy, not {scheme}", cfg.algo().name()),
                    ));
                }
                Ok(Actor::Learned {
                    policy,
                    dir: dir.to_path_buf(),
                    trained: Box::new(cfg.params),
                })
            }
        }
    }

    /// The parameters a run of this actor starts from: a learned actor's training parameters,
    /// the defaults for a baseline.
    pub fn base_params(&self) -> SystemParams {
        match self {
            Actor::Baseline(_) | Actor::Configured { .. } | Actor::Bound(_) => {
                SystemParams::default()
            }
            Actor::Learned { trained, .. } => (**trained).clone(),
        }
    }

    /// Fails when `params` change what a learned actor sees (the number of users), unless
    /// the actor reads any number of users (R-SAC).
    pub fn check_params(&self, params: &SystemParams) -> Result<()> {
        match self {
            Actor::Learned {
                dir,
                trained,
                policy,
            } if trained.k_users != params.k_users && !policy.any_k() => Err(Error::param(
                "k_users",
                params.k_users,
                format!(
                    "the policy in {} was trained for k_users = {}",
                    dir.display(),
                    trained.k_users
                ),
            )),
            _ => Ok(()),
        }
    }

    /// A fresh policy (an error for the lower bound, which has none).
    pub fn make(&self) -> Result<Box<dyn Policy>> {
        match self {
            Actor::Baseline(s) => s.baseline(),
            Actor::Bound(_) => Scheme::of(&crate::schemes::bound::SCHEME).baseline(),
            Actor::Configured { make, .. } => Ok((make.0)()),
            Actor::Learned { policy, .. } => Ok(Box::new(policy.clone())),
        }
    }

    /// Evaluates this actor on the evaluation episodes 100, 101, … at `params` (over the
    /// current rayon pool; the result does not depend on its size). The lower bound's rows
    /// come from `sim::bound`.
    pub fn evaluate(&self, params: &SystemParams, episodes: usize) -> Result<Vec<EpisodeStats>> {
        self.evaluate_on(params, &eval_seeds(episodes))
    }

    /// [`Actor::evaluate`] on the episodes of `seeds` (validation episodes, for tuning a
    /// scheme without looking at the reported ones).
    pub fn evaluate_on(&self, params: &SystemParams, seeds: &[u64]) -> Result<Vec<EpisodeStats>> {
        self.check_params(params)?;
        let seeds = seeds.to_vec();
        let stats = match self {
            Actor::Bound(budget) => evaluate_bound(params, &seeds, budget),
            Actor::Baseline(s) => {
                let s = *s;
                evaluate(params, &seeds, move || {
                    s.baseline().expect("a baseline scheme makes its policy")
                })
            }
            Actor::Configured { make, .. } => evaluate(params, &seeds, || (make.0)()),
            Actor::Learned { policy, .. } => evaluate(params, &seeds, || {
                Box::new(policy.clone()) as Box<dyn Policy>
            }),
        };
        Ok(stats?)
    }
}
