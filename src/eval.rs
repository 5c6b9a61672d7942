//! The evaluation protocol of Section IV-A: every scheme runs the same episodes (layout and
//! target-path seeds 100, 101, …), one row per episode, mean AoI with a 95 % confidence
//! interval.

use polars::prelude::*;
use rayon::prelude::*;

use std::path::{Path, PathBuf};

use crate::agents::policy::LearnedPolicy;
use crate::baselines::Policy;
use crate::env::{Decision, IsacEnv};
use crate::error::{Error, Result};
use crate::params::{lin_to_db, SystemParams};
use crate::schemes::Scheme;
use crate::stats::{ci95_half_width, mean};

/// First evaluation seed; episode e of an evaluation uses seed 100 + e.
pub const EVAL_SEED_BASE: u64 = 100;

/// The evaluation seeds 100, 101, …, 100 + episodes − 1.
pub fn eval_seeds(episodes: usize) -> Vec<u64> {
    (0..episodes as u64).map(|e| EVAL_SEED_BASE + e).collect()
}

/// What one episode yields for the result tables.
#[derive(Debug, Clone, PartialEq)]
pub struct EpisodeStats {
    pub seed: u64,
    /// Δ̄, the time-averaged AoI over users and slots.
    pub mean_aoi: f64,
    /// 10 log10 of the linear mean of Γ_k over all users and slots.
    pub mean_sinr_db: f64,
    /// 10 log10 of the linear mean of SNR_p over the slots.
    pub mean_snr_p_db: f64,
    /// Fraction of slots with SNR_p ≥ SNR_th.
    pub frac_sensed: f64,
    /// Fraction of user-slots with Γ_k ≥ Γ_th.
    pub frac_sinr_ok: f64,
    /// Σ_n r[n].
    pub episode_return: f64,
}

/// Runs episode `seed` of `policy` to the end; `on_slot` sees the environment after each slot.
pub fn run_episode(
    env: &mut IsacEnv,
    policy: &mut dyn Policy,
    seed: u64,
    mut on_slot: impl FnMut(&IsacEnv),
) -> Result<EpisodeStats> {
    env.reset_episode(seed);
    policy.reset(seed);
    let k = env.params().k_users;
    let gamma_th = env.derived().gamma_th;
    let mut d = Decision::new(k);
    let (mut sinr_sum, mut snr_sum, mut sensed, mut ok, mut ret) = (0.0, 0.0, 0usize, 0usize, 0.0);
    while !env.done() {
        policy.decide(env, &mut d);
        let out = env.step_decision(&d)?;
        let info = env.info();
        if !out.reward.is_finite() {
            return Err(Error::NonFinite {
                quantity: "reward".into(),
                location: format!("seed {seed} slot {}", info.slot),
            });
        }
        sinr_sum += info.sinr.iter().sum::<f64>();
        ok += info.sinr.iter().filter(|&&g| g >= gamma_th).count();
        snr_sum += info.snr_p;
        sensed += info.sensed as usize;
        ret += out.reward;
        on_slot(env);
    }
    let n = env.slots_done() as f64;
    Ok(EpisodeStats {
        seed,
        mean_aoi: env.time_average_aoi(),
        mean_sinr_db: lin_to_db(sinr_sum / (n * k as f64)),
        mean_snr_p_db: lin_to_db(snr_sum / n),
        frac_sensed: sensed as f64 / n,
        frac_sinr_ok: ok as f64 / (n * k as f64),
        episode_return: ret,
    })
}

/// Runs `make_policy()` on every seed, in parallel over the current rayon pool; the result is
/// in seed order and does not depend on the number of threads.
pub fn evaluate(
    params: &SystemParams,
    seeds: &[u64],
    make_policy: impl Fn() -> Box<dyn Policy> + Sync + Send,
) -> Result<Vec<EpisodeStats>> {
    let env = IsacEnv::new(params.clone())?;
    seeds
        .par_iter()
        .map_init(
            || (env.clone(), make_policy()),
            |(env, policy), &seed| run_episode(env, policy.as_mut(), seed, |_| {}),
        )
        .collect()
}

/// Mean AoI and its 95 % confidence half-width over episodes.
pub fn summarize(stats: &[EpisodeStats]) -> (f64, f64) {
    let aoi: Vec<f64> = stats.iter().map(|s| s.mean_aoi).collect();
    (mean(&aoi), ci95_half_width(&aoi))
}

/// The per-episode statistics after `scheme` and `seed`, as (column name, values): the one
/// list of the evaluation table's columns.
pub fn episode_columns(stats: &[EpisodeStats]) -> Vec<(&'static str, Vec<f64>)> {
    let col = |f: fn(&EpisodeStats) -> f64| stats.iter().map(f).collect::<Vec<f64>>();
    vec![
        ("mean_aoi", col(|s| s.mean_aoi)),
        ("mean_sinr_db", col(|s| s.mean_sinr_db)),
        ("mean_snr_p_db", col(|s| s.mean_snr_p_db)),
        ("frac_sensed", col(|s| s.frac_sensed)),
        ("frac_sinr_ok", col(|s| s.frac_sinr_ok)),
        ("episode_return", col(|s| s.episode_return)),
    ]
}

/// One row per episode: scheme, seed, mean_aoi, mean_sinr_db, mean_snr_p_db, frac_sensed,
/// frac_sinr_ok, episode_return.
pub fn episodes_frame(scheme: &str, stats: &[EpisodeStats]) -> Result<DataFrame> {
    let mut columns = vec![
        Column::new("scheme".into(), vec![scheme; stats.len()]),
        Column::new(
            "seed".into(),
            stats.iter().map(|s| s.seed as i64).collect::<Vec<i64>>(),
        ),
    ];
    for (name, values) in episode_columns(stats) {
        columns.push(Column::new(name.into(), values));
    }
    DataFrame::new_infer_height(columns).map_err(|e| Error::table("<episodes>", e))
}

/// What acts for a scheme: a baseline, or the trained actor of a run directory. The command
/// line (`evaluate`, `trace`), the sweep's jobs and any binding get their policies here.
#[derive(Debug, Clone)]
pub enum Actor {
    Baseline(Scheme),
    Learned {
        policy: LearnedPolicy,
        /// The run directory and the parameters it was trained at.
        dir: PathBuf,
        trained: Box<SystemParams>,
    },
}

impl Actor {
    /// The actor of `scheme`: a baseline (no `run_dir`), or the policy in `run_dir`, which
    /// must hold a run of the scheme's algorithm.
    pub fn load(scheme: Scheme, run_dir: Option<&Path>) -> Result<Self> {
        match (scheme.algo(), run_dir) {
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
                let (policy, cfg) = LearnedPolicy::load(dir)?;
                if policy.algo != algo {
                    return Err(Error::param(
                        "policy",
                        dir.display(),
                        format!("holds a {} policy, not {scheme}", policy.algo.name()),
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
            Actor::Baseline(_) => SystemParams::default(),
            Actor::Learned { trained, .. } => (**trained).clone(),
        }
    }

    /// Fails when `params` change what a learned actor sees (the number of users).
    pub fn check_params(&self, params: &SystemParams) -> Result<()> {
        match self {
            Actor::Learned { dir, trained, .. } if trained.k_users != params.k_users => {
                Err(Error::param(
                    "k_users",
                    params.k_users,
                    format!(
                        "the policy in {} was trained for k_users = {}",
                        dir.display(),
                        trained.k_users
                    ),
                ))
            }
            _ => Ok(()),
        }
    }

    /// A fresh policy.
    pub fn make(&self) -> Box<dyn Policy> {
        match self {
            Actor::Baseline(s) => s.baseline().expect("a baseline scheme makes its policy"),
            Actor::Learned { policy, .. } => Box::new(policy.clone()),
        }
    }

    /// Evaluates this actor on the evaluation episodes 100, 101, … at `params` (over the
    /// current rayon pool; the result does not depend on its size).
    pub fn evaluate(&self, params: &SystemParams, episodes: usize) -> Result<Vec<EpisodeStats>> {
        self.check_params(params)?;
        evaluate(params, &eval_seeds(episodes), || self.make())
    }
}
