//! Running a sweep: shards, a rayon pool of single-threaded jobs under claims (`claim.rs`) with
//! progress (`progress.rs`), and failure isolation. A job is done exactly when its result file exists; a killed sweep leaves
//! only hidden temporary files and stale claims, both cleaned up by the next run.
//!
//! A stop request (the `stop` flag of [`ExecOptions::checkpoint`], set by SIGTERM/SIGUSR1)
//! makes running trainings checkpoint and return, lets short jobs finish, starts nothing new,
//! and is reported in [`Summary::interrupted`] so the binary can exit with its own code.

use std::io::Write;
use std::sync::atomic::{AtomicBool, Ordering};
use std::sync::Mutex;

use rayon::prelude::*;

pub use super::claim::remove_stale_temporaries;
use super::claim::{claim_or_wait, heartbeat};
use super::expand::{show_point, Expanded};
use super::job::{run_job, Job, JobKind, Layout};
pub use super::progress::ProgressMode;
use super::progress::Reporter;
use crate::error::{Error, Result};
use crate::runs::CheckpointOptions;

/// How a sweep runs: workers, reruns, its shard, progress and checkpoints.
#[derive(Debug, Clone)]
pub struct ExecOptions {
    /// Worker threads (each job runs single-threaded on one).
    pub jobs: usize,
    /// Rerun jobs that are already done.
    pub force: bool,
    /// `Some((i, n))`: run only the i-th of n disjoint slices.
    pub shard: Option<(usize, usize)>,
    /// Progress bars or plain lines.
    pub progress: ProgressMode,
    /// Without bars, a plain progress line this often (zero: none).
    pub progress_every: std::time::Duration,
    /// Checkpoint interval of training jobs and the stop flag.
    pub checkpoint: CheckpointOptions,
}

/// What a sweep run did.
#[derive(Debug, Clone, Default)]
pub struct Summary {
    /// Jobs this run finished.
    pub ran: Vec<String>,
    /// Jobs that were done before it started.
    pub already_done: usize,
    /// (job id, label, message)
    pub failed: Vec<(String, String, String)>,
    /// Jobs another live process was running.
    pub claimed_elsewhere: Vec<String>,
    /// Jobs left for a later run by a stop request: trainings that checkpointed, and jobs not
    /// started.
    pub interrupted: Vec<String>,
}

impl Summary {
    /// Whether every job it was given is done.
    pub fn ok(&self) -> bool {
        self.failed.is_empty() && self.claimed_elsewhere.is_empty() && self.interrupted.is_empty()
    }
}

/// Parses `I/N` with 0 ≤ I < N.
pub fn parse_shard(s: &str) -> Result<(usize, usize)> {
    let err = || Error::param("shard", s, "expected I/N with 0 <= I < N, e.g. --shard 0/4");
    let (i, n) = s.split_once('/').ok_or_else(err)?;
    let (i, n): (usize, usize) = (
        i.trim().parse().map_err(|_| err())?,
        n.trim().parse().map_err(|_| err())?,
    );
    if n == 0 || i >= n {
        return Err(err());
    }
    Ok((i, n))
}

/// A job's group: the training it depends on, or itself.
fn group(j: &Job) -> &str {
    j.spec.depends_on.as_deref().unwrap_or(&j.id)
}

/// The job groups that shards are dealt from, sorted.
pub fn group_keys(jobs: &[Job]) -> Vec<String> {
    let mut keys: Vec<String> = jobs.iter().map(|j| group(j).to_string()).collect();
    keys.sort();
    keys.dedup();
    keys
}

/// The jobs of shard `(i, n)`: jobs are grouped with the training job they depend on, groups
/// sorted by id and dealt round-robin, so a learned scheme's evaluation runs in the shard that
/// trains it.
pub fn shard_jobs(jobs: &[Job], shard: Option<(usize, usize)>) -> Vec<Job> {
    let Some((i, n)) = shard else {
        return jobs.to_vec();
    };
    let keys = group_keys(jobs);
    jobs.iter()
        .filter(|j| {
            keys.binary_search_by(|k| k.as_str().cmp(group(j)))
                .map(|k| k % n == i)
                .unwrap_or(false)
        })
        .cloned()
        .collect()
}

/// Runs the jobs of `exp` that are not done (all of them with `force`), weighing progress by
/// `plan`'s estimates (the plan of the same jobs: `plan(&shard_jobs(..), layout, force)`, which
/// the caller has already printed). Training jobs run first; a job whose training failed is
/// recorded as failed too. Errors here are about the
/// results directory itself; job failures go into the summary and `failed/<id>.txt`.
pub fn run_sweep(
    exp: &Expanded,
    layout: &Layout,
    opts: &ExecOptions,
    plan: &super::plan::Plan,
) -> Result<Summary> {
    std::fs::create_dir_all(layout.root.join("jobs"))
        .map_err(|e| Error::io(layout.root.join("jobs"), e))?;
    remove_stale_temporaries(&layout.root);
    let jobs = shard_jobs(&exp.jobs, opts.shard);
    let todo: Vec<&Job> = jobs
        .iter()
        .filter(|j| opts.force || !layout.is_done(&j.id))
        .collect();
    let pool = rayon::ThreadPoolBuilder::new()
        .num_threads(opts.jobs.max(1))
        .build()
        .map_err(|e| Error::param("jobs", opts.jobs, e.to_string()))?;
    let runner = Runner {
        layout,
        opts,
        reporter: Reporter::new(opts.progress, plan.cost_s.clone(), opts.jobs.max(1)),
        summary: Mutex::new(Summary {
            already_done: jobs.len() - todo.len(),
            ..Summary::default()
        }),
    };
    let beat_done = AtomicBool::new(false);
    std::thread::scope(|s| {
        s.spawn(|| heartbeat(&beat_done));
        s.spawn(|| runner.reporter.plain_lines(opts.progress_every, &beat_done));
        for phase in [JobKind::Train, JobKind::Eval] {
            let batch: Vec<&Job> = todo
                .iter()
                .copied()
                .filter(|j| (j.spec.kind == JobKind::Train) == (phase == JobKind::Train))
                .collect();
            pool.install(|| batch.par_iter().with_max_len(1).for_each(|j| runner.run(j)));
        }
        beat_done.store(true, Ordering::Relaxed);
    });
    runner.reporter.overall.finish_and_clear();
    for b in &runner.reporter.workers {
        b.finish_and_clear();
    }
    let mut s = runner.summary.into_inner().unwrap();
    s.ran.sort();
    s.failed.sort();
    s.interrupted.sort();
    Ok(s)
}

/// What every job of one run shares: where results go, the options, the progress reporter and
/// the summary the jobs add to.
struct Runner<'a> {
    layout: &'a Layout,
    opts: &'a ExecOptions,
    reporter: Reporter,
    summary: Mutex<Summary>,
}

impl Runner<'_> {
    /// Records `job` as failed with `msg`.
    fn fail(&self, job: &Job, msg: String) {
        record_failure(self.layout, job, &msg);
        self.reporter.finished(job, "FAILED");
        self.summary
            .lock()
            .unwrap()
            .failed
            .push((job.id.clone(), job.label(), msg));
    }

    /// Claims, runs and records one job (on the calling worker; the job itself runs isolated).
    fn run(&self, job: &Job) {
        let (layout, opts, reporter) = (self.layout, self.opts, &self.reporter);
        if opts.checkpoint.stop.load(Ordering::Relaxed) {
            self.summary
                .lock()
                .unwrap()
                .interrupted
                .push(job.id.clone());
            return;
        }
        if let Some(dep) = &job.spec.depends_on {
            if !layout.is_done(dep) {
                let why =
                    format!("its training job {dep} is not done (failed, or running elsewhere)");
                self.fail(job, why);
                return;
            }
        }
        let claim = match claim_or_wait(layout, &job.id, opts.force) {
            Ok(Some(c)) => c,
            Ok(None) if layout.is_done(&job.id) && !opts.force => {
                reporter.finished(job, "done elsewhere:");
                self.summary.lock().unwrap().already_done += 1;
                return;
            }
            Ok(None) => {
                reporter.finished(job, "claimed elsewhere:");
                let mut summary = self.summary.lock().unwrap();
                summary.claimed_elsewhere.push(job.id.clone());
                return;
            }
            Err(e) => {
                self.fail(job, e.to_string());
                return;
            }
        };
        reporter.started(job);
        if job.spec.kind == JobKind::Train
            && crate::runs::checkpoint_path(&layout.run_dir(&job.id)).exists()
        {
            let resuming = format!("resuming {} {} from its checkpoint", job.label(), job.id);
            reporter.line(resuming);
        }
        match run_isolated(job, layout, reporter, opts) {
            Outcome::Interrupted(e) => {
                reporter.line(format!("interrupted {} {}: {e}", job.label(), job.id));
                self.summary
                    .lock()
                    .unwrap()
                    .interrupted
                    .push(job.id.clone());
            }
            Outcome::Done => {
                let _ = std::fs::remove_file(layout.failed(&job.id));
                reporter.finished(job, "done");
                self.summary.lock().unwrap().ran.push(job.id.clone());
            }
            Outcome::Failed(msg) => self.fail(job, msg),
        }
        drop(claim);
    }
}

/// How one job's run ended.
enum Outcome {
    Done,
    /// Stopped on request after a checkpoint (the message says where).
    Interrupted(Error),
    /// An error or a panic, as the failure record states it.
    Failed(String),
}

/// Runs `job` on a plain thread of its own: rayon pools used inside it (polars' I/O pool, the
/// evaluation's one-thread pool) then block that thread instead of letting the sweep pool's
/// worker steal and nest further jobs while it waits. A panic is a failure of this job only.
fn run_isolated(job: &Job, layout: &Layout, reporter: &Reporter, opts: &ExecOptions) -> Outcome {
    let worker = rayon::current_thread_index();
    let result = std::thread::scope(|s| {
        s.spawn(|| {
            run_job(
                job,
                layout,
                &mut |d, t| reporter.advance(worker, d, t),
                &opts.checkpoint,
            )
        })
        .join()
    });
    match result {
        Ok(Ok(())) => Outcome::Done,
        Ok(Err(e)) if e.is_interrupted() => Outcome::Interrupted(e),
        Ok(Err(e)) => Outcome::Failed(e.to_string()),
        Err(p) => Outcome::Failed(format!(
            "panicked: {}",
            p.downcast_ref::<String>()
                .cloned()
                .or_else(|| p.downcast_ref::<&str>().map(|s| s.to_string()))
                .unwrap_or_default()
        )),
    }
}

fn record_failure(layout: &Layout, job: &Job, msg: &str) {
    let path = layout.failed(&job.id);
    let text = format!(
        "{}\n{}\n\n{}",
        job.label(),
        msg,
        uav_isac_sim::yaml::to_string(&job.spec)
    );
    let _ = uav_isac_sim::io::write_atomic(&path, |f| {
        f.write_all(text.as_bytes())
            .map_err(|e| Error::io(&path, e))
    });
}

/// One line per job for `--dry-run`: id, status, label, grid point.
pub fn describe(exp: &Expanded, layout: &Layout, shard: Option<(usize, usize)>) -> Vec<String> {
    shard_jobs(&exp.jobs, shard)
        .iter()
        .map(|j| {
            let status = if layout.is_stale(j) {
                "stale"
            } else if layout.is_done(&j.id) {
                "done"
            } else if layout.failed(&j.id).exists() {
                "failed"
            } else {
                "pending"
            };
            let point = exp.points.get(&j.id).map(show_point).unwrap_or_default();
            format!("{} {status:<7} {:<28} {point}", j.id, j.label())
        })
        .collect()
}
