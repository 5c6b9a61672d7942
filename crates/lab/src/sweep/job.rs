//! A job: a fully resolved specification (parameters, scheme, budget, seed) whose id is a hash of
//! its canonical YAML form, so identical jobs from different sweeps are one job. Running a job
//! writes `jobs/<id>.parquet` last, by rename: a job is done exactly when that file exists.

use std::path::PathBuf;

use polars::prelude::{Column, DataFrame};
use serde::{Deserialize, Serialize};
use sha2::{Digest, Sha256};

use crate::error::{Error, Result};
use crate::eval::{episodes_frame, Actor};
use crate::results::columns::{curve, holdout};
use crate::results::{crate_version, meta};
use crate::runs::{curve_frame, train_to_dir, CheckpointOptions};
use crate::schemes::Scheme;
use uav_isac_rl::agents::policy::PolicyFile;
use uav_isac_rl::agents::{Algo, AlgoConfig};
use uav_isac_sim::params::SystemParams;

/// What a job does.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Hash, Serialize, Deserialize)]
#[serde(rename_all = "lowercase")]
pub enum JobKind {
    /// Train a learned scheme; result: its training curve (and the run directory).
    Train,
    /// Evaluate a scheme on `episodes` evaluation episodes; result: one row per episode.
    Eval,
    /// One episode's per-slot trace (evaluation seed `seed`).
    Trace,
    /// Topology and EIRP footprint at slot `episodes` of evaluation episode `seed`.
    Snapshot,
    /// A training's returned and final policies on `episodes` held-out validation episodes;
    /// result: one row per policy (column `policy`) and episode.
    Holdout,
}

impl JobKind {
    /// Every kind, in the order job specifications list them.
    pub const ALL: [JobKind; 5] = [
        JobKind::Train,
        JobKind::Eval,
        JobKind::Trace,
        JobKind::Snapshot,
        JobKind::Holdout,
    ];

    /// The kind as job specifications write it (`train`, `eval`, `trace`, `snapshot`,
    /// `holdout`).
    pub fn name(self) -> &'static str {
        match self {
            JobKind::Train => "train",
            JobKind::Eval => "eval",
            JobKind::Trace => "trace",
            JobKind::Snapshot => "snapshot",
            JobKind::Holdout => "holdout",
        }
    }
}

impl std::str::FromStr for JobKind {
    type Err = Error;
    fn from_str(s: &str) -> Result<Self> {
        JobKind::ALL
            .into_iter()
            .find(|k| k.name() == s)
            .ok_or_else(|| {
                let valid: Vec<&str> = JobKind::ALL.iter().map(|k| k.name()).collect();
                Error::param("job kind", s, format!("valid kinds: {}", valid.join(", ")))
            })
    }
}

/// Everything that determines a job's result.
#[derive(Debug, Clone, PartialEq, Serialize)]
#[serde(into = "JobSpecForm")]
pub struct JobSpec {
    /// What it does.
    pub kind: JobKind,
    /// The scheme it trains, evaluates or traces.
    pub scheme: String,
    /// The system parameters it runs at.
    pub params: SystemParams,
    /// Train: the run seed. Eval: the training seed of a learned scheme (0 for baselines).
    /// Trace: the evaluation episode seed.
    pub seed: u64,
    /// Train: training episodes. Eval: evaluation episodes. Trace: 1. Snapshot: the slot.
    pub episodes: usize,
    /// Train: the algorithm and its hyperparameters.
    pub learner: Option<AlgoConfig>,
    /// The training job a learned scheme's evaluation or trace needs.
    pub depends_on: Option<String>,
    /// The scheme's settings, normalised (`schemes::settings`: keys at their defaults left
    /// out); empty for a scheme without settings.
    pub settings: uav_isac_sim::yaml::Mapping,
}

/// A job specification in its canonical form, the text its id hashes: the learner's
/// hyperparameters under its algorithm's key (`results::migrate::job_learner_sections` says
/// which keys every job carries, null when it does not train), the parameters with the
/// settings that were parameters (`results::migrate::job_params_form`), and the other settings
/// under `settings` when there are any.
#[derive(Serialize)]
struct JobSpecForm {
    kind: JobKind,
    scheme: String,
    params: uav_isac_sim::yaml::Value,
    #[serde(skip_serializing_if = "uav_isac_sim::yaml::Mapping::is_empty")]
    settings: uav_isac_sim::yaml::Mapping,
    seed: u64,
    episodes: usize,
    #[serde(flatten)]
    sections: uav_isac_sim::yaml::Mapping,
    depends_on: Option<String>,
}

impl From<JobSpec> for JobSpecForm {
    fn from(j: JobSpec) -> Self {
        let mut sections = crate::results::migrate::job_learner_sections(j.learner.as_ref());
        let section = j
            .learner
            .as_ref()
            .and_then(|l| sections.get_mut(l.algo().name()))
            .and_then(|v| v.as_mapping_mut());
        let (params, settings) =
            crate::results::migrate::job_params_form(&j.params, &j.scheme, &j.settings, section);
        JobSpecForm {
            sections,
            kind: j.kind,
            scheme: j.scheme,
            params,
            settings,
            seed: j.seed,
            episodes: j.episodes,
            depends_on: j.depends_on,
        }
    }
}

/// A job with its id.
#[derive(Debug, Clone, PartialEq)]
pub struct Job {
    /// The first 16 hex digits of the SHA-256 of its canonical specification.
    pub id: String,
    /// Its specification.
    pub spec: JobSpec,
}

impl Job {
    /// The job of `spec`, its id computed.
    pub fn new(spec: JobSpec) -> Self {
        let canonical = uav_isac_sim::yaml::to_string(&spec);
        let digest = Sha256::digest(canonical.as_bytes());
        let id = digest
            .iter()
            .take(8)
            .map(|b| format!("{b:02x}"))
            .collect::<String>();
        Job { id, spec }
    }

    /// A short human label: `train sac seed 0`, `eval kf-rand`.
    pub fn label(&self) -> String {
        format!(
            "{} {} seed {}",
            self.spec.kind.name(),
            self.spec.scheme,
            self.spec.seed
        )
    }
}

/// The results directory's layout.
#[derive(Debug, Clone)]
pub struct Layout {
    /// The results directory.
    pub root: PathBuf,
}

impl Layout {
    /// The layout of the results directory `root`.
    pub fn new(root: impl Into<PathBuf>) -> Self {
        Layout { root: root.into() }
    }
    /// The job's final result; its existence means "done".
    pub fn result(&self, id: &str) -> PathBuf {
        self.root.join("jobs").join(format!("{id}.parquet"))
    }
    /// A training job's run directory (policy, config, curve).
    pub fn run_dir(&self, id: &str) -> PathBuf {
        self.root.join("runs").join(id)
    }
    /// A failed job's record (`failed/<id>.txt`).
    pub fn failed(&self, id: &str) -> PathBuf {
        self.root.join("failed").join(format!("{id}.txt"))
    }
    /// A running job's claim (`claims/<id>.claim`).
    pub fn claim(&self, id: &str) -> PathBuf {
        self.root.join("claims").join(format!("{id}.claim"))
    }
    /// Whether job `id` is done (its result exists).
    pub fn is_done(&self, id: &str) -> bool {
        self.result(id).exists()
    }
    /// Whether done `job` ran at another model epoch than this build's
    /// (`uav_isac_sim::MODEL_EPOCH`) or at another epoch of its scheme (`Scheme::epoch`):
    /// what it recorded may no longer be what the code gives. A file whose epochs cannot be
    /// read counts as stale.
    pub fn is_stale(&self, job: &Job) -> bool {
        let path = self.result(&job.id);
        let epoch = |key| {
            crate::results::parquet::read_parquet_metadata(&path, key)
                .ok()
                .and_then(crate::results::migrate::model_epoch)
        };
        path.exists()
            && (epoch(meta::MODEL_EPOCH) != Some(uav_isac_sim::MODEL_EPOCH)
                || epoch(meta::SCHEME_EPOCH)
                    != Some(crate::schemes::Scheme::epoch_of(&job.spec.scheme)))
    }
    /// The seconds of one core that done job `id` took, as its result records them (None:
    /// not done, or written before costs were recorded).
    pub fn recorded_cost_s(&self, id: &str) -> Option<f64> {
        crate::results::parquet::read_parquet_metadata(&self.result(id), meta::COST_S)
            .ok()
            .flatten()
            .and_then(|v| v.parse().ok())
    }
}

/// Runs `job` single-threaded and writes its result. `progress(done, total)` is called as the
/// job advances (episodes). A training job checkpoints into its run directory as `ckpt` says
/// and resumes from a checkpoint it finds there.
pub fn run_job(
    job: &Job,
    layout: &Layout,
    progress: &mut dyn FnMut(usize, usize),
    ckpt: &CheckpointOptions,
) -> Result<()> {
    let spec = &job.spec;
    let started = std::time::Instant::now();
    let mut cost_s = None;
    let mut df = match spec.kind {
        JobKind::Train => {
            let algo: Algo = spec.scheme.parse()?;
            let learner = spec.learner.clone().unwrap_or(algo.default_config());
            if learner.algo() != algo {
                return Err(Error::param(
                    "job_spec",
                    learner.algo().name(),
                    format!("scheme {} trains {}", spec.scheme, algo.name()),
                ));
            }
            let cfg = uav_isac_rl::agents::run::run_config(
                learner,
                spec.params.clone(),
                spec.episodes,
                spec.seed,
            )?;
            let total = spec.episodes;
            let outcome = train_to_dir(
                &cfg,
                &layout.run_dir(&job.id),
                &mut |r| progress(r.episode + 1, total),
                ckpt,
            )?;
            cost_s = outcome.records.last().map(|r| r.wall_s);
            // Wall time stays in the run directory's curve: a result is a function of its spec.
            curve_frame(&outcome.records, spec.params.n_slots)?.drop_many(curve::MACHINE_DEPENDENT)
        }
        JobKind::Eval => {
            let actor = actor_for(spec, layout)?;
            let stats = single_threaded(|| actor.evaluate(&spec.params, spec.episodes))??;
            progress(spec.episodes, spec.episodes);
            episodes_frame(&spec.scheme, &stats)?
        }
        JobKind::Holdout => {
            let seeds = uav_isac_rl::agents::validation::holdout_seeds(spec.episodes);
            // What is judged: a baseline's one policy (the reference), or a training's
            // returned policy and its final one. A training recorded before runs kept their
            // final policy has only the returned one; its held-out rows say so by having no
            // `final` policy.
            let judged = match &spec.depends_on {
                None => vec![(actor_for(spec, layout)?, holdout::BASELINE)],
                Some(dep) => {
                    let mut judged = Vec::new();
                    for which in [PolicyFile::Returned, PolicyFile::Final] {
                        let kept = layout.run_dir(dep).join(which.file_name()).exists();
                        if which == PolicyFile::Final && !kept {
                            continue;
                        }
                        let actor = actor_of_file(spec, layout, which)?;
                        judged.push((actor, holdout::policy_name(which)));
                    }
                    judged
                }
            };
            let mut frames = Vec::new();
            for (actor, name) in judged {
                let stats = single_threaded(|| actor.evaluate_on(&spec.params, &seeds))??;
                let mut df = episodes_frame(&spec.scheme, &stats)?;
                df.with_column(Column::new(holdout::POLICY.into(), vec![name; df.height()]))
                    .map_err(|e| Error::table("<holdout>", e))?;
                frames.push(df);
            }
            progress(spec.episodes, spec.episodes);
            let mut df = frames.remove(0);
            for f in &frames {
                df.vstack_mut(f).map_err(|e| Error::table("<holdout>", e))?;
            }
            df
        }
        JobKind::Trace => {
            let mut policy = actor_for(spec, layout)?.make()?;
            let df = crate::trace::trace_episode(&spec.params, policy.as_mut(), spec.seed)?;
            progress(1, 1);
            df
        }
        JobKind::Snapshot => {
            let mut policy = actor_for(spec, layout)?.make()?;
            let df =
                crate::trace::snapshot(&spec.params, policy.as_mut(), spec.seed, spec.episodes)?;
            progress(1, 1);
            df
        }
    };
    let cost_s = cost_s.unwrap_or_else(|| started.elapsed().as_secs_f64());
    write_result(job, layout, &mut df, cost_s)
}

/// Writes `df` as done job `job`'s result file (atomically: the job is done when it appears),
/// with its id, specification, the crate version, what it cost (`cost_s` core-seconds) and, for
/// a training, the instruction-set level of its kernels.
/// The sweep's jobs and an external scheme's evaluations (written by a binding) alike.
pub fn write_result(job: &Job, layout: &Layout, df: &mut DataFrame, cost_s: f64) -> Result<()> {
    let _ = df.rechunk_mut();
    let mut meta = vec![
        (meta::JOB_ID, job.id.clone()),
        (meta::JOB_SPEC, uav_isac_sim::yaml::to_string(&job.spec)),
        (meta::CRATE_VERSION, crate_version()),
        (meta::COST_S, format!("{cost_s}")),
        (meta::MODEL_EPOCH, uav_isac_sim::MODEL_EPOCH.to_string()),
        (
            meta::SCHEME_EPOCH,
            crate::schemes::Scheme::epoch_of(&job.spec.scheme).to_string(),
        ),
    ];
    if job.spec.kind == JobKind::Train {
        meta.push((meta::TRAINED_ISA, trained_isa_here(&job.spec)));
    }
    crate::results::parquet::write_parquet(&layout.result(&job.id), df, &meta)
}

/// The kernel level a training job runs at on this CPU (`Precision::kernel_isa`: the f32
/// level, and at bf16 the bf16 path).
pub fn trained_isa_here(spec: &JobSpec) -> String {
    uav_isac_rl::nn::linalg::kernel_isa(
        spec.learner
            .as_ref()
            .map_or(uav_isac_rl::nn::Precision::F32, |l| l.precision()),
    )
}

/// A job's actor: a baseline, or the trained actor of the job it depends on.
fn actor_for(spec: &JobSpec, layout: &Layout) -> Result<Actor> {
    actor_of_file(spec, layout, PolicyFile::Returned)
}

/// As [`actor_for`], with the training's policy file `which`.
fn actor_of_file(spec: &JobSpec, layout: &Layout, which: PolicyFile) -> Result<Actor> {
    let scheme: Scheme = spec.scheme.parse()?;
    let dir = match (scheme.is_learned(), &spec.depends_on) {
        (true, Some(dep)) => Some(layout.run_dir(dep)),
        (true, None) => {
            return Err(Error::param(
                "depends_on",
                "none",
                "a learned scheme needs its training job",
            ))
        }
        (false, _) => None,
    };
    if dir.is_none() && !spec.settings.is_empty() {
        if let Some(actor) = Actor::of_read(scheme, scheme.read_settings(&spec.settings)?) {
            return Ok(actor);
        }
    }
    Actor::load_file(scheme, dir.as_deref(), which)
}

/// Runs `f` on a fresh one-thread pool: a job is single-threaded whatever pool it is run from.
fn single_threaded<T: Send>(f: impl FnOnce() -> T + Send) -> Result<T> {
    let pool = rayon::ThreadPoolBuilder::new()
        .num_threads(1)
        .build()
        .map_err(Error::pool)?;
    Ok(pool.install(f))
}
