//! Checking a record anyone can rerun: [`verify_job`] reruns a committed job from its
//! specification in a scratch directory and compares the result with the committed file;
//! [`compare_tables`] says whether two tables hold the same data. Data is compared bit for bit
//! (floats by their bits, so a NaN equals the same NaN), and so is every key-value metadata
//! entry but those of [`UNCOMPARED_META`], which record the machine or the checkout.

use std::collections::BTreeMap;
use std::path::{Path, PathBuf};

use polars::prelude::*;

use super::job::{run_job, Job, JobKind, Layout};
use super::spec::SweepFile;
use crate::error::{Error, Result};
use crate::results::meta;
use crate::results::parquet::{read_parquet, read_parquet_key_values};
use crate::runs::CheckpointOptions;
use crate::schemes::external::ExternalScheme;
use uav_isac_rl::agents::policy::PolicyFile;

/// Metadata that records the machine (a job's cost in seconds) or the checkout (the merged
/// tables' commit): not part of what a rerun must reproduce.
/// A training's instruction-set level and every job's epochs are checked before its rerun
/// ([`verify_job`]), so they are not compared either.
pub const UNCOMPARED_META: [&str; 5] = [
    meta::COST_S,
    meta::GIT_COMMIT,
    meta::TRAINED_ISA,
    meta::MODEL_EPOCH,
    meta::SCHEME_EPOCH,
];

/// The jobs the sweep files in `sweeps` (`*.yaml`) define at any of their profiles, by id:
/// the specifications a committed job file is rerun from.
#[derive(Debug, Default)]
pub struct Specs {
    /// Every job of every sweep file at every profile, by id.
    pub jobs: BTreeMap<String, Job>,
    /// (file, profile, reason) of each expansion this machine cannot make: their jobs cannot
    /// be rerun here.
    pub skipped: Vec<(PathBuf, String, String)>,
}

impl Specs {
    /// The skipped expansions in one line: the profiles, and the first reason.
    pub fn describe_skipped(&self) -> Option<String> {
        let first = self.skipped.first()?;
        let mut profiles: Vec<&str> = self.skipped.iter().map(|s| s.1.as_str()).collect();
        profiles.sort();
        profiles.dedup();
        Some(format!(
            "profile(s) {} not expanded on this machine, e.g. {} at {}: {}",
            profiles.join(", "),
            first.0.display(),
            first.1,
            first.2
        ))
    }
}

/// Expands every sweep file of `sweeps` at every profile it knows. A file that does not load
/// is an error; a profile this machine cannot run is recorded in [`Specs::skipped`].
pub fn jobs_by_id(sweeps: &Path) -> Result<Specs> {
    let mut files: Vec<PathBuf> = std::fs::read_dir(sweeps)
        .map_err(|e| Error::io(sweeps, e))?
        .filter_map(|e| e.ok().map(|e| e.path()))
        .filter(|p| p.extension().is_some_and(|x| x == "yaml"))
        .collect();
    files.sort();
    let mut specs = Specs::default();
    for file in files {
        let sweep = SweepFile::load(&file)?;
        for profile in sweep.profiles().keys() {
            match sweep.expand(profile, &file.display().to_string()) {
                Ok(exp) => {
                    for job in exp.jobs {
                        specs.jobs.entry(job.id.clone()).or_insert(job);
                    }
                }
                Err(e) => specs
                    .skipped
                    .push((file.clone(), profile.clone(), e.to_string())),
            }
        }
    }
    Ok(specs)
}

/// The ids of the done jobs of `layout` (its job files, hidden temporaries left out), sorted.
pub fn done_job_ids(layout: &Layout) -> Result<Vec<String>> {
    let dir = layout.root.join("jobs");
    let mut ids: Vec<String> = std::fs::read_dir(&dir)
        .map_err(|e| Error::io(&dir, e))?
        .filter_map(|e| e.ok())
        .filter_map(|e| {
            let name = e.file_name().to_string_lossy().into_owned();
            let id = name.strip_suffix(".parquet")?;
            (!id.starts_with('.')).then(|| id.to_string())
        })
        .collect();
    ids.sort();
    Ok(ids)
}

/// Whether done job `id` of `layout` is an evaluation of a declared external scheme (its
/// recorded specification names one): evaluated outside uav-isac, so not rerunnable here.
pub fn is_external(layout: &Layout, id: &str, declared: &[ExternalScheme]) -> bool {
    // Nothing declared: no job file needs reading.
    if declared.is_empty() {
        return false;
    }
    let spec = crate::results::parquet::read_parquet_metadata(&layout.result(id), meta::JOB_SPEC)
        .ok()
        .flatten();
    spec.and_then(|text| {
        let v: uav_isac_sim::yaml::Value = uav_isac_sim::yaml::parse(&text, id).ok()?;
        v.get("scheme")?.as_str().map(str::to_string)
    })
    .is_some_and(|scheme| declared.iter().any(|e| e.name == scheme))
}

/// The done jobs a `verify --sample` run draws from and the ones it draws.
#[derive(Debug, Clone)]
pub struct Drawn {
    /// Done evaluations of declared external schemes (never rerun here).
    pub external: usize,
    /// Done jobs that uav-isac ran.
    pub done: usize,
    /// Of those, the ones whose recorded cost is within the budget.
    pub eligible: usize,
    /// The `sample` drawn among the eligible ones, sorted.
    pub chosen: Vec<String>,
}

/// Draws `sample` of the done jobs of `layout` (external evaluations left out, and with
/// `budget_s` those that cost more core-seconds than it) by `seed`; the draw is empty when
/// nothing is eligible or `sample` is 0 ([`Drawn::require_some`] makes that the error it is:
/// a check that reruns nothing confirms nothing).
pub fn draw_done(
    layout: &Layout,
    sample: usize,
    seed: u64,
    budget_s: Option<f64>,
) -> Result<Drawn> {
    let declared = crate::schemes::external::declared(&layout.root)?;
    let (external, done): (Vec<String>, Vec<String>) = done_job_ids(layout)?
        .into_iter()
        .partition(|id| is_external(layout, id, &declared));
    let eligible: Vec<String> = done
        .iter()
        .filter(|id| budget_s.is_none_or(|b| layout.recorded_cost_s(id).is_some_and(|c| c <= b)))
        .cloned()
        .collect();
    Ok(Drawn {
        external: external.len(),
        done: done.len(),
        eligible: eligible.len(),
        chosen: draw(&eligible, sample, seed),
    })
}

impl Drawn {
    /// The drawn jobs, or the error that nothing was drawn from `layout` (`sample` and
    /// `budget_s`: what the draw was asked for, for the message).
    pub fn require_some(
        self,
        layout: &Layout,
        sample: usize,
        budget_s: Option<f64>,
    ) -> Result<Vec<String>> {
        if self.chosen.is_empty() {
            let at = budget_s.map_or(String::new(), |b| format!(" at --budget-s {b}"));
            return Err(Error::param(
                "--sample",
                sample,
                format!(
                    "nothing to verify: {} of {} done job(s) of {} are eligible{at}",
                    self.eligible,
                    self.done,
                    layout.root.display()
                ),
            ));
        }
        Ok(self.chosen)
    }
}

/// `None` when the tables at `a` and `b` hold the same data and metadata (but
/// [`UNCOMPARED_META`]); else the first difference, in words.
pub fn compare_tables(a: &Path, b: &Path) -> Result<Option<String>> {
    if let Some(d) = compare_frames(&read_parquet(a)?, &read_parquet(b)?) {
        return Ok(Some(d));
    }
    let kept = |path: &Path| -> Result<BTreeMap<String, Option<String>>> {
        Ok(read_parquet_key_values(path)?
            .into_iter()
            .filter(|(k, _)| !UNCOMPARED_META.contains(&k.as_str()))
            .collect())
    };
    let (ma, mb) = (kept(a)?, kept(b)?);
    let keys: std::collections::BTreeSet<&String> = ma.keys().chain(mb.keys()).collect();
    let differing = keys
        .into_iter()
        .find(|k| ma.get(*k) != mb.get(*k))
        .map(|k| format!("metadata `{k}` differs"));
    Ok(differing)
}

/// Whether the table at `path` already holds `df` with metadata `meta` (but
/// [`UNCOMPARED_META`]): rewriting it would change only the commit it records.
pub fn file_holds(path: &Path, df: &DataFrame, meta: &[(&str, String)]) -> bool {
    let Ok(on_disk) = read_parquet(path) else {
        return false;
    };
    let Ok(kv) = read_parquet_key_values(path) else {
        return false;
    };
    let kept = |it: Vec<(String, Option<String>)>| -> BTreeMap<String, Option<String>> {
        it.into_iter()
            .filter(|(k, _)| !UNCOMPARED_META.contains(&k.as_str()))
            .collect()
    };
    let ours = meta
        .iter()
        .map(|(k, v)| (k.to_string(), Some(v.clone())))
        .collect();
    // Compared as read back from Parquet, the form the file has (types and chunking as the
    // format stores them).
    let mut bytes = Vec::new();
    let mut ours_df = df.clone();
    if ParquetWriter::new(&mut bytes).finish(&mut ours_df).is_err() {
        return false;
    }
    let Ok(read_back) = ParquetReader::new(std::io::Cursor::new(bytes)).finish() else {
        return false;
    };
    // The writer's own entry (the Arrow schema) is not ours to compare: the frames are.
    let mut on_disk_meta = kept(kv);
    on_disk_meta.remove(ARROW_SCHEMA);
    compare_frames(&on_disk, &read_back).is_none() && on_disk_meta == kept(ours)
}

/// The metadata entry the Parquet writer adds by itself.
const ARROW_SCHEMA: &str = "ARROW:schema";

/// The first difference between two frames: shape, a column's name or type, or a value.
pub fn compare_frames(a: &DataFrame, b: &DataFrame) -> Option<String> {
    if a.shape() != b.shape() {
        return Some(format!("shape {:?} vs {:?}", a.shape(), b.shape()));
    }
    for (ca, cb) in a.columns().iter().zip(b.columns()) {
        if ca.name() != cb.name() {
            return Some(format!("column {:?} vs {:?}", ca.name(), cb.name()));
        }
        if ca.dtype() != cb.dtype() {
            return Some(format!(
                "column {}: type {} vs {}",
                ca.name(),
                ca.dtype(),
                cb.dtype()
            ));
        }
        let (sa, sb) = (ca.as_materialized_series(), cb.as_materialized_series());
        if sa.dtype().is_float() {
            let bits = |s: &Series| -> Vec<Option<u64>> {
                s.cast(&DataType::Float64)
                    .ok()
                    .and_then(|s| {
                        s.f64()
                            .ok()
                            .map(|c| c.iter().map(|v| v.map(f64::to_bits)).collect())
                    })
                    .unwrap_or_default()
            };
            let (xa, xb) = (bits(sa), bits(sb));
            if let Some(row) = (0..xa.len()).find(|&i| xa.get(i) != xb.get(i)) {
                let show = |v: Option<&Option<u64>>| match v.copied().flatten() {
                    Some(b) => format!("{:e}", f64::from_bits(b)),
                    None => "null".into(),
                };
                return Some(format!(
                    "column {} row {row}: {} vs {}",
                    ca.name(),
                    show(xa.get(row)),
                    show(xb.get(row))
                ));
            }
        } else if !sa.equals_missing(sb) {
            return Some(format!("column {}: values differ", ca.name()));
        }
    }
    None
}

/// Sets the kernels of the recorded `trained_isa` (`x86-64-v3+bf16-fma`: the f32 level before
/// `+`, the bf16 path after it) where they are not the process's: a CPU that has the recorded
/// level and path reruns them, whatever its widest ones. The guard restores the previous
/// settings; an error, naming what the CPU lacks, when it cannot run them.
fn recorded_kernels(recorded: &str) -> Result<Option<KernelLevelRestore>> {
    use uav_isac_rl::nn::{linalg, precision::Bf16Path};
    let mut parts = recorded.split('+');
    let (f32_recorded, bf16_recorded) = (parts.next().unwrap_or_default(), parts.next());
    // Restores both on every way out, the errors' included.
    let restore = KernelLevelRestore {
        f32_level: linalg::f32_kernel_level(),
        bf16_path: Bf16Path::setting(),
    };
    let lacks = |why: String| {
        Error::param(
            "trained_isa",
            recorded,
            format!("this training ran {recorded} kernels and {why}: rerun it on a {recorded} CPU"),
        )
    };
    let mut changed = false;
    if f32_recorded != linalg::f32_kernel_isa() {
        linalg::set_f32_kernel_level(f32_recorded).map_err(lacks)?;
        changed = true;
    }
    if let Some(path) = bf16_recorded.filter(|&p| p != Bf16Path::detect().name()) {
        Bf16Path::set(path).map_err(lacks)?;
        changed = true;
    }
    Ok(changed.then_some(restore))
}

/// The kernels `job` reruns at: its training's recorded f32 level and bf16 path (for a learned
/// policy's evaluation, the f32 level of the training it evaluates), set for the process until
/// the returned guard drops; an error when this CPU cannot run them.
fn kernel_level_for(job: &Job, layout: &Layout) -> Result<Option<KernelLevelRestore>> {
    let committed = layout.result(&job.id);
    let mut guard = None;
    if job.spec.kind != JobKind::Train {
        // A learned policy's evaluation runs its forward passes at the kernels its training
        // recorded (the records' evaluations ran where their trainings did).
        if let Some(dep) = &job.spec.depends_on {
            let training = layout.result(dep);
            if let Some(recorded) =
                crate::results::parquet::read_parquet_metadata(&training, meta::TRAINED_ISA)?
            {
                // Only its f32 level: evaluation has no bf16 products.
                guard = recorded_kernels(recorded.split('+').next().unwrap_or_default())?;
            }
        }
    }
    if job.spec.kind == JobKind::Train {
        let recorded = crate::results::migrate::trained_isa(
            crate::results::parquet::read_parquet_metadata(&committed, meta::TRAINED_ISA)?,
            job.spec.learner.as_ref().map(|l| l.precision()),
        );
        guard = recorded_kernels(&recorded)?;
        let here = super::job::trained_isa_here(&job.spec);
        if recorded != here {
            return Err(Error::param(
                "trained_isa",
                &recorded,
                format!(
                    "this training ran {recorded} kernels and this CPU runs {here} ones, whose \
                     products differ in their last bits (docs/MODEL.md, \"Bit-identity\"): rerun it \
                     on a {recorded} CPU"
                ),
            ));
        }
    }
    Ok(guard)
}

/// Copies the files of training `dep` that a rerun of a job depending on it reads
/// (`config.yaml` and its policies) from `layout` into `rerun`.
fn copy_training_files(layout: &Layout, rerun: &Layout, dep: &str) -> Result<()> {
    let (from, to) = (layout.run_dir(dep), rerun.run_dir(dep));
    std::fs::create_dir_all(&to).map_err(|e| Error::io(&to, e))?;
    for name in [
        "config.yaml",
        "policy.safetensors",
        "final_policy.safetensors",
    ] {
        let src = from.join(name);
        if name == "policy.safetensors" && !src.exists() {
            let why = format!(
                "the policy of training {dep}, which this job evaluates, is not in the record"
            );
            return Err(Error::io(
                &src,
                std::io::Error::new(std::io::ErrorKind::NotFound, why),
            ));
        }
        if src.exists() {
            std::fs::copy(&src, to.join(name)).map_err(|e| Error::io(&src, e))?;
        }
    }
    Ok(())
}

/// Reruns done job `job` of `layout` in the empty directory `scratch`, where the policy of the
/// training it depends on is copied first, and compares its result with the committed one
/// (for a training also the policy, when the record has it), at the f32 kernel level the
/// training recorded when this CPU has it. `Ok(None)`: identical.
pub fn verify_job(job: &Job, layout: &Layout, scratch: &Path) -> Result<Option<String>> {
    let committed = layout.result(&job.id);
    if !committed.exists() {
        return Err(Error::io(
            &committed,
            std::io::Error::new(std::io::ErrorKind::NotFound, "no such job file"),
        ));
    }
    // Read it before the rerun, so a corrupt file is reported as such and costs nothing.
    read_parquet(&committed)?;
    if layout.is_stale(job) {
        return Err(Error::param(
            "model_epoch",
            crate::results::parquet::read_parquet_metadata(&committed, meta::MODEL_EPOCH)?
                .unwrap_or_else(|| "1".into()),
            format!(
                "this job ran at another epoch than this build's (model epoch {}, {} epoch \
                 {}): rerun it (`sweep --rerun-stale`) instead of comparing",
                uav_isac_sim::MODEL_EPOCH,
                job.spec.scheme,
                crate::schemes::Scheme::epoch_of(&job.spec.scheme)
            ),
        ));
    }
    // Restores the process's f32 kernel level (the widest the CPU has) on every way out.
    let _level_guard = kernel_level_for(job, layout)?;
    let rerun = Layout::new(scratch);
    std::fs::create_dir_all(scratch.join("jobs")).map_err(|e| Error::io(scratch, e))?;
    if let Some(dep) = &job.spec.depends_on {
        copy_training_files(layout, &rerun, dep)?;
    }
    run_job(job, &rerun, &mut |_, _| {}, &CheckpointOptions::default())?;
    if let Some(d) = compare_tables(&committed, &rerun.result(&job.id))? {
        return Ok(Some(d));
    }
    if job.spec.kind == JobKind::Train {
        // Trainings recorded before final policies were written have only the returned one.
        for file in [PolicyFile::Returned, PolicyFile::Final] {
            let policy = |l: &Layout| l.run_dir(&job.id).join(file.file_name());
            if policy(layout).exists() {
                let read = |p: PathBuf| std::fs::read(&p).map_err(|e| Error::io(&p, e));
                if read(policy(layout))? != read(policy(&rerun))? {
                    return Ok(Some(format!("{} differs", file.file_name())));
                }
            }
        }
    }
    Ok(None)
}

/// The merged tables of two results directories compared bit for bit: per table file name
/// (those of either directory, in order), None when identical, else the first difference (a
/// table absent from one directory, or one that cannot be read, is a difference).
pub fn compare_dirs(ours: &Path, theirs: &Path) -> Result<Vec<(String, Option<String>)>> {
    let tables = |dir: &Path| -> Result<Vec<String>> {
        let mut names: Vec<String> = std::fs::read_dir(dir)
            .map_err(|e| Error::io(dir, e))?
            .filter_map(|e| e.ok())
            .map(|e| e.file_name().to_string_lossy().into_owned())
            .filter(|n| n.ends_with(".parquet") && !n.starts_with('.'))
            .collect();
        names.sort();
        Ok(names)
    };
    let (a, b) = (tables(ours)?, tables(theirs)?);
    let mut out = Vec::new();
    for name in a.iter().chain(b.iter().filter(|n| !a.contains(n))) {
        let (x, y) = (ours.join(name), theirs.join(name));
        let difference = match (x.exists(), y.exists()) {
            (true, true) => compare_tables(&x, &y).unwrap_or_else(|e| Some(e.to_string())),
            (present_here, _) => {
                let missing = if present_here { theirs } else { ours };
                Some(format!("not in {}", missing.display()))
            }
        };
        out.push((name.clone(), difference));
    }
    Ok(out)
}

/// `n` of `ids` (all when there are fewer) drawn without replacement by a generator seeded with
/// `seed`, returned sorted: the same record and seed give the same draw.
pub fn draw(ids: &[String], n: usize, seed: u64) -> Vec<String> {
    use rand::SeedableRng;
    let mut rng = rand_chacha::ChaCha8Rng::seed_from_u64(seed);
    let mut picked: Vec<String> = rand::seq::index::sample(&mut rng, ids.len(), n.min(ids.len()))
        .into_iter()
        .map(|i| ids[i].clone())
        .collect();
    picked.sort();
    picked
}

/// Restores the process's f32 kernel level and bf16 path when dropped (after a rerun at
/// recorded ones).
struct KernelLevelRestore {
    f32_level: &'static str,
    bf16_path: &'static str,
}

impl Drop for KernelLevelRestore {
    fn drop(&mut self) {
        let _ = uav_isac_rl::nn::linalg::set_f32_kernel_level(self.f32_level);
        let _ = uav_isac_rl::nn::precision::Bf16Path::set(self.bf16_path);
    }
}
