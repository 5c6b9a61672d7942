//! Run directories: a training run start to finish — train as its [`RunConfig`] says and write
//! `policy.safetensors` (the policy the run returned), `final_policy.safetensors` (the actor as
//! training ended), `config.yaml` and `curve.parquet` into the directory, only when
//! training succeeded, each file atomically. While it trains, the run keeps
//! `checkpoint.safetensors` there and resumes from it when started again; the checkpoint is
//! removed once the run's files are written.

use std::path::Path;
use std::sync::atomic::AtomicBool;
use std::sync::Arc;
use std::time::Duration;

use polars::prelude::*;

use crate::error::{Error, Result};
use uav_isac_rl::agents::driver::Checkpointing;
use uav_isac_rl::agents::policy::PolicyFile;
use uav_isac_rl::agents::run::{train, TrainOutcome};
use uav_isac_rl::agents::run_config::RunConfig;
use uav_isac_rl::agents::train::EpisodeRecord;

/// How a run directory's training checkpoints itself. Execution settings only: the result is
/// the same whatever they are.
#[derive(Debug, Clone)]
pub struct CheckpointOptions {
    /// Least time between two checkpoints (zero: every episode boundary).
    pub every: Duration,
    /// Set to ask the run to checkpoint at its next episode boundary and stop.
    pub stop: Arc<AtomicBool>,
}

impl Default for CheckpointOptions {
    fn default() -> Self {
        CheckpointOptions {
            every: Duration::from_secs(300),
            stop: Arc::new(AtomicBool::new(false)),
        }
    }
}

/// The checkpoint file of a run directory.
pub fn checkpoint_path(dir: &Path) -> std::path::PathBuf {
    dir.join("checkpoint.safetensors")
}

/// One row per episode: episode, env_steps, return, mean_aoi (= −return / N), wall_s, the
/// means over the episode's updates of the losses, temperature and entropy, updates, cpu_s and
/// eval_mean_aoi (the validation AoI where the episode was followed by a validation, else NaN;
/// last, so that curves of older versions extended by a NaN column line up).
pub fn curve_frame(records: &[EpisodeRecord], n_slots: usize) -> Result<DataFrame> {
    use uav_isac_rl::agents::curve::{CurveColumn, CURVE_FIELDS};
    let n = n_slots as f64;
    let mut columns = Vec::new();
    for f in &CURVE_FIELDS {
        let values = || records.iter().map(f.get);
        for c in f.columns {
            columns.push(match *c {
                CurveColumn::Int(name) => Column::new(
                    name.into(),
                    values().map(|v| v as i64).collect::<Vec<i64>>(),
                ),
                CurveColumn::Float(name) => {
                    Column::new(name.into(), values().collect::<Vec<f64>>())
                }
                CurveColumn::AoiOfReturn(name) => {
                    Column::new(name.into(), values().map(|v| -v / n).collect::<Vec<f64>>())
                }
            });
        }
    }
    DataFrame::new_infer_height(columns).map_err(|e| Error::table("<curve>", e))
}

/// Trains and writes the run directory: `config.yaml`, `curve.parquet`,
/// `final_policy.safetensors`, `policy.safetensors` (last, so a directory with a policy is a
/// finished run). Resumes from the directory's
/// checkpoint when there is one. If training fails nothing but the checkpoint is written.
pub fn train_to_dir(
    cfg: &RunConfig,
    dir: &Path,
    on_episode: &mut dyn FnMut(&EpisodeRecord),
    opts: &CheckpointOptions,
) -> Result<TrainOutcome> {
    let yaml = uav_isac_sim::yaml::to_string(cfg);
    let checkpointing = Checkpointing {
        path: checkpoint_path(dir),
        every: opts.every,
        stop: opts.stop.clone(),
        fingerprint: yaml.clone(),
    };
    let outcome = train(cfg, on_episode, Some(&checkpointing), None)?;
    uav_isac_sim::io::write_atomic(&dir.join("config.yaml"), |f| {
        use std::io::Write;
        f.write_all(yaml.as_bytes())
            .map_err(|e| Error::io(dir.join("config.yaml"), e))
    })?;
    let mut curve = curve_frame(&outcome.records, cfg.params.n_slots)?;
    crate::results::parquet::write_parquet(
        &dir.join("curve.parquet"),
        &mut curve,
        &[(crate::results::meta::CONFIG, yaml)],
    )?;
    outcome
        .final_policy
        .save(&dir.join(PolicyFile::Final.file_name()))?;
    outcome
        .agent
        .save_policy(&dir.join(PolicyFile::Returned.file_name()))?;
    match std::fs::remove_file(&checkpointing.path) {
        Err(e) if e.kind() != std::io::ErrorKind::NotFound => {
            return Err(Error::io(&checkpointing.path, e))
        }
        _ => {}
    }
    Ok(outcome)
}
