//! Older versions' forms, brought up to the current one in one place. Each migration names the
//! change it undoes (the changes are listed in CHANGELOG.md); nothing else in the code knows
//! about old forms.

use std::path::Path;

use polars::prelude::*;

use super::columns::curve;
use crate::error::{Error, Result};
use uav_isac_rl::agents::{Algo, AlgoConfig};
use uav_isac_sim::baselines::kf_rand::KfRandConfig;
use uav_isac_sim::params::{SystemParams, MOVED_TO_SCHEMES};
use uav_isac_sim::yaml::{Mapping, Value};

/// A training job's curve as the merged `_curves` table holds it.
/// - Results of versions before 0.2.0 kept the machine's clocks (`wall_s`, `cpu_s`): dropped,
///   since a merged table holds only what the job's specification determines.
/// - Curves from before validation existed (0.1) have no `eval_mean_aoi`: a NaN column.
pub fn job_curve(df: DataFrame, path: &Path) -> Result<DataFrame> {
    let mut df = df.drop_many(curve::MACHINE_DEPENDENT);
    if df.column(curve::EVAL_MEAN_AOI).is_err() {
        let nan = Column::new(curve::EVAL_MEAN_AOI.into(), vec![f64::NAN; df.height()]);
        df.with_column(nan).map_err(|e| Error::table(path, e))?;
    }
    Ok(df)
}

/// A job's parameters and scheme settings as its specification hashes them: the parameters,
/// with the settings that were parameters until 0.2.0 (`params::MOVED_TO_SCHEMES`) where and
/// as they were then, so that no job id changed. KF-RAND's σ_logit and jitter follow
/// `logit_scale` in every job (at their defaults for every other scheme), then KF-RAND's
/// sensing reading for a KF-RAND job unless it is `threshold`; the planners' margins come last,
/// each only when not its default. They come from the job's settings or, for a training, from
/// its learner's section (R-SAC's margins), from which they are removed. Returns the
/// parameters and the settings left (those that never were parameters).
pub fn job_params_form(
    params: &SystemParams,
    scheme: &str,
    settings: &Mapping,
    learner_section: Option<&mut Mapping>,
) -> (Value, Mapping) {
    let mut left = settings.clone();
    if let Some(section) = learner_section {
        for name in MOVED_TO_SCHEMES {
            if let Some(v) = section.remove(name) {
                left.insert(name.into(), v);
            }
        }
    }
    let Value::Mapping(all) = uav_isac_sim::yaml::to_value_without(params, |_, _| false) else {
        unreachable!("parameters serialise to a mapping")
    };
    let kf_rand_default = KfRandConfig::default();
    let mut take = |name: &str| left.remove(name);
    let mut out = Mapping::new();
    for (k, v) in all {
        let after_logit_scale = k.as_str() == Some("logit_scale");
        out.insert(k, v);
        if after_logit_scale {
            let sigma = take("kf_rand_sigma_logit")
                .unwrap_or(Value::from(kf_rand_default.kf_rand_sigma_logit));
            let jitter =
                take("kf_rand_jitter_m").unwrap_or(Value::from(kf_rand_default.kf_rand_jitter_m));
            out.insert("kf_rand_sigma_logit".into(), sigma);
            out.insert("kf_rand_jitter_m".into(), jitter);
            let sensing = take("kf_rand_sensing").unwrap_or(Value::from("drawn"));
            if scheme == crate::schemes::kf_rand::SCHEME.name && sensing != "threshold" {
                out.insert("kf_rand_sensing".into(), sensing);
            }
        }
    }
    for name in ["planner_sinr_margin_db", "planner_sensing_margin_db"] {
        if let Some(v) = take(name) {
            out.insert(name.into(), v);
        }
    }
    (Value::Mapping(out), left)
}

/// Algorithms whose key every job specification carries, null unless the job trains it: the
/// form of every job id since the two learners existed. A later algorithm's key appears only in
/// its own training jobs, so adding one changes no existing id.
const KEYED_IN_EVERY_JOB: [Algo; 2] = [Algo::SAC, Algo::A2C];

/// The learner sections of a job specification, in registry order.
pub fn job_learner_sections(learner: Option<&AlgoConfig>) -> uav_isac_sim::yaml::Mapping {
    let mut m = uav_isac_sim::yaml::Mapping::new();
    for algo in Algo::all() {
        let own = learner.filter(|c| c.algo() == algo);
        if own.is_some() || KEYED_IN_EVERY_JOB.contains(&algo) {
            let v = own.map_or(uav_isac_sim::yaml::Value::Null, |c| c.to_section());
            m.insert(algo.name().into(), v);
        }
    }
    m
}

/// The model epoch a job file ran at: its `model_epoch` entry, or 1 for a file written before
/// that entry (every such file ran at epoch 1); None when the entry cannot be read as one.
pub fn model_epoch(recorded: Option<String>) -> Option<u32> {
    match recorded {
        None => Some(1),
        Some(v) => v.parse().ok(),
    }
}

/// The kernel level a training job file was trained at: its `trained_isa` entry, or for a file
/// written before that entry (0.2.0) `x86-64-v4`, the level of every machine the records were
/// trained on until then. A bf16 training recorded before the bf16 path was (AMX was then the
/// only one) gets `+amx`.
pub fn trained_isa(
    recorded: Option<String>,
    precision: Option<uav_isac_rl::nn::Precision>,
) -> String {
    let isa = recorded.unwrap_or_else(|| "x86-64-v4".to_string());
    if precision == Some(uav_isac_rl::nn::Precision::Bf16) && !isa.contains('+') {
        format!("{isa}+amx")
    } else {
        isa
    }
}
