//! The result tables' contract: each table's file name ([`SweepTable`]), its columns
//! ([`columns`]) and its metadata keys ([`meta`]) are defined here once. The sweep writes
//! through it; figures, generated docs, `bench learn` and the Python package read through it
//! ([`table::Table`]). Tables and job specifications of older versions are brought up to the
//! current form in one place, [`migrate`].

pub mod columns;
pub mod migrate;
pub mod parquet;
pub mod table;

use std::path::{Path, PathBuf};

/// A sweep's merged tables, `<sweep><suffix>` in the results directory, by the kind of job
/// they merge.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum SweepTable {
    /// Evaluations: one row per episode (`<sweep>.parquet`).
    Eval,
    /// Trainings: one row per training episode.
    Curves,
    /// Traces: one row per slot and user.
    Traces,
    /// Snapshots: topology and EIRP at one slot.
    Snapshots,
    /// Held-out judgements: one row per training, policy and held-out episode.
    Holdout,
}

impl SweepTable {
    /// Every table, in the order `collect` writes them.
    pub const ALL: [SweepTable; 5] = [
        SweepTable::Eval,
        SweepTable::Curves,
        SweepTable::Traces,
        SweepTable::Snapshots,
        SweepTable::Holdout,
    ];

    /// What follows the sweep's name in the table's file name.
    pub fn suffix(self) -> &'static str {
        match self {
            SweepTable::Eval => ".parquet",
            SweepTable::Curves => "_curves.parquet",
            SweepTable::Traces => "_traces.parquet",
            SweepTable::Snapshots => "_snapshots.parquet",
            SweepTable::Holdout => "_holdout.parquet",
        }
    }

    /// The file name of `sweep`'s table.
    pub fn file_name(self, sweep: &str) -> String {
        format!("{sweep}{}", self.suffix())
    }

    /// Where `sweep`'s table is under `results`.
    pub fn path(self, results: &Path, sweep: &str) -> PathBuf {
        results.join(self.file_name(sweep))
    }
}

/// Key-value metadata keys of the tables.
pub mod meta {
    /// Every table: the crate version that wrote it.
    pub const CRATE_VERSION: &str = "crate_version";
    /// Merged tables: the commit of the checkout, when known.
    pub const GIT_COMMIT: &str = "git_commit";
    /// Merged tables: the sweep's name and its specification (YAML).
    pub const SWEEP: &str = "sweep";
    /// Merged tables: the sweep's specification (YAML).
    pub const SWEEP_SPEC: &str = "sweep_spec";
    /// Merged tables: the budget profile their jobs ran at (`quick` for the committed record;
    /// figures drawn from another profile say which in a corner).
    pub const PROFILE: &str = "profile";
    /// A job's result: its id and canonical specification (YAML).
    pub const JOB_ID: &str = "job_id";
    /// A job's result: its canonical specification (YAML).
    pub const JOB_SPEC: &str = "job_spec";
    /// A job's result: the seconds of one core its run took (a training: its wall time over
    /// every resume, validations included; other jobs: the wall time of their one thread).
    /// Machine-dependent, so the one metadata key `verify` does not compare; it prices a
    /// sweep's plan and selects what `verify --budget-s` reruns.
    pub const COST_S: &str = "cost_s";
    /// A training job's result: the instruction-set level of the f32 kernels it trained with
    /// (`uav_isac_rl::nn::linalg::f32_kernel_isa`). Job files written before the key were all
    /// trained at `x86-64-v4` ([`super::migrate::trained_isa`]).
    pub const TRAINED_ISA: &str = "trained_isa";
    /// Job files: the simulator's model epoch the job ran at (`uav_isac_sim::MODEL_EPOCH`).
    /// A job file written before the key (0.2.0) ran at epoch 1
    /// ([`super::migrate::model_epoch`]). A done job of another epoch is `stale`.
    pub const MODEL_EPOCH: &str = "model_epoch";
    /// Job files: the scheme's own epoch (`Scheme::epoch`) the job ran at. A job file
    /// written before the key (0.2.0) ran at epoch 1 ([`super::migrate::model_epoch`] reads
    /// both). A done job of another epoch is `stale`.
    pub const SCHEME_EPOCH: &str = "scheme_epoch";
    /// A run directory's curve: the run's configuration (YAML).
    pub const CONFIG: &str = "config";
    /// `evaluate --out` and `trace --out`: the parameters (YAML).
    pub const PARAMS: &str = "params";
}

/// The crate version written into every table.
pub fn crate_version() -> String {
    env!("CARGO_PKG_VERSION").to_string()
}
