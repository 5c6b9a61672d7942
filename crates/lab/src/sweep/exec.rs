//! Running a sweep: shards, claim files, a rayon pool of single-threaded jobs, progress, and
//! failure isolation. A job is done exactly when its result file exists; a killed sweep leaves
//! only hidden temporary files and stale claims, both cleaned up by the next run.
//!
//! A stop request (the `stop` flag of [`ExecOptions::checkpoint`], set by SIGTERM/SIGUSR1)
//! makes running trainings checkpoint and return, lets short jobs finish, starts nothing new,
//! and is reported in [`Summary::interrupted`] so the binary can exit with its own code.

use std::collections::HashSet;
use std::io::Write;
use std::path::{Path, PathBuf};
use std::sync::atomic::{AtomicBool, AtomicUsize, Ordering};
use std::sync::Mutex;
use std::time::{Duration, Instant, SystemTime};

use indicatif::{MultiProgress, ProgressBar, ProgressDrawTarget, ProgressStyle};
use rayon::prelude::*;

use super::job::{run_job, Job, JobKind, Layout};
use super::spec::{show_point, Expanded};
use crate::runs::CheckpointOptions;
use uav_isac_sim::error::{Error, Result};

/// A live holder refreshes its claims' modification time this often…
const CLAIM_HEARTBEAT: Duration = Duration::from_secs(30);
/// …so a claim untouched this long was left by a dead process, on whatever host.
const CLAIM_STALE_AFTER: Duration = Duration::from_secs(600);

/// How progress is shown.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum ProgressMode {
    /// Bars when stderr is a terminal, plain log lines otherwise.
    Auto,
    Always,
    /// Plain log lines only.
    Never,
}

impl std::str::FromStr for ProgressMode {
    type Err = Error;
    fn from_str(s: &str) -> Result<Self> {
        match s {
            "auto" => Ok(ProgressMode::Auto),
            "always" => Ok(ProgressMode::Always),
            "never" => Ok(ProgressMode::Never),
            _ => Err(Error::param(
                "progress",
                s,
                "valid values: auto, always, never",
            )),
        }
    }
}

#[derive(Debug, Clone)]
pub struct ExecOptions {
    /// Worker threads (each job runs single-threaded on one).
    pub jobs: usize,
    /// Rerun jobs that are already done.
    pub force: bool,
    /// `Some((i, n))`: run only the i-th of n disjoint slices.
    pub shard: Option<(usize, usize)>,
    pub progress: ProgressMode,
    /// Checkpoint interval of training jobs and the stop flag.
    pub checkpoint: CheckpointOptions,
}

/// What a sweep run did.
#[derive(Debug, Clone, Default)]
pub struct Summary {
    pub ran: Vec<String>,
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

/// The claims this process holds, refreshed by [`heartbeat`].
static HELD_CLAIMS: Mutex<Option<HashSet<PathBuf>>> = Mutex::new(None);

/// A claim on a job by this process, removed when dropped.
struct Claim(PathBuf);

impl Claim {
    fn new(path: PathBuf) -> Self {
        HELD_CLAIMS
            .lock()
            .unwrap()
            .get_or_insert_with(HashSet::new)
            .insert(path.clone());
        Claim(path)
    }
}

impl Drop for Claim {
    fn drop(&mut self) {
        if let Some(set) = HELD_CLAIMS.lock().unwrap().as_mut() {
            set.remove(&self.0);
        }
        let _ = std::fs::remove_file(&self.0);
    }
}

/// Refreshes the modification time of every held claim until `done`.
fn heartbeat(done: &AtomicBool) {
    let mut last = Instant::now();
    while !done.load(Ordering::Relaxed) {
        std::thread::sleep(Duration::from_millis(100));
        if last.elapsed() < CLAIM_HEARTBEAT {
            continue;
        }
        last = Instant::now();
        let held: Vec<PathBuf> = HELD_CLAIMS
            .lock()
            .unwrap()
            .iter()
            .flatten()
            .cloned()
            .collect();
        for p in held {
            if let Ok(f) = std::fs::File::options().append(true).open(&p) {
                let _ = f.set_modified(SystemTime::now());
            }
        }
    }
}

fn hostname() -> String {
    std::fs::read_to_string("/proc/sys/kernel/hostname")
        .map(|s| s.trim().to_string())
        .unwrap_or_default()
}

/// Whether a claim file was left by a dead process: its pid is gone from this host, or (any
/// host, e.g. a requeued cluster task on another node) it has missed its heartbeats.
fn claim_is_stale(path: &Path) -> bool {
    let silent = std::fs::metadata(path)
        .and_then(|m| m.modified())
        .ok()
        .and_then(|t| t.elapsed().ok())
        .is_some_and(|age| age > CLAIM_STALE_AFTER);
    if silent {
        return true;
    }
    let Ok(text) = std::fs::read_to_string(path) else {
        return false;
    };
    let mut it = text.split_whitespace();
    let (Some(pid), Some(host)) = (it.next(), it.next()) else {
        return false;
    };
    host == hostname() && !Path::new(&format!("/proc/{pid}")).exists()
}

/// Claims `id`; None when a live process holds it. The claim file is written complete under a
/// temporary name and hard-linked into place, which fails if the claim exists: another process
/// never reads a half-written claim.
fn try_claim(layout: &Layout, id: &str) -> Result<Option<Claim>> {
    let path = layout.claim(id);
    if let Some(dir) = path.parent() {
        std::fs::create_dir_all(dir).map_err(|e| Error::io(dir, e))?;
    }
    let tmp = uav_isac_sim::io::temp_sibling(&path);
    if let Err(e) = std::fs::write(&tmp, format!("{} {}\n", std::process::id(), hostname())) {
        // A full disk can leave a partial file: nothing of a failed claim stays behind.
        let _ = std::fs::remove_file(&tmp);
        return Err(Error::io(&tmp, e));
    }
    let mut claimed = None;
    for _ in 0..2 {
        match std::fs::hard_link(&tmp, &path) {
            Ok(()) => {
                claimed = Some(Claim::new(path.clone()));
                break;
            }
            Err(e) if e.kind() == std::io::ErrorKind::AlreadyExists => {
                if claim_is_stale(&path) {
                    let _ = std::fs::remove_file(&path);
                    continue;
                }
                break;
            }
            Err(e) => {
                let _ = std::fs::remove_file(&tmp);
                return Err(Error::io(&path, e));
            }
        }
    }
    let _ = std::fs::remove_file(&tmp);
    Ok(claimed)
}

/// Claims `id`, or, while another live process holds it, waits for that process to finish it.
/// None: the job was finished elsewhere (or its claim is held by another host past the wait).
fn claim_or_wait(layout: &Layout, id: &str, force: bool) -> Result<Option<Claim>> {
    let deadline = Instant::now() + std::time::Duration::from_secs(7 * 24 * 3600);
    loop {
        if let Some(c) = try_claim(layout, id)? {
            if layout.is_done(id) && !force {
                // Finished by the holder between our check and our claim.
                return Ok(None);
            }
            return Ok(Some(c));
        }
        if (layout.is_done(id) && !force) || Instant::now() > deadline {
            return Ok(None);
        }
        std::thread::sleep(std::time::Duration::from_millis(200));
    }
}

/// Removes the hidden temporary files that killed writers left anywhere under the results
/// directory (tables, job results, run directories, claims; never visible as results).
/// A file is removed only when the process that made it is no longer alive on this host.
pub fn remove_stale_temporaries(root: &Path) {
    let pid = std::process::id();
    let mut dirs = vec![root.to_path_buf()];
    while let Some(dir) = dirs.pop() {
        let Ok(entries) = std::fs::read_dir(&dir) else {
            continue;
        };
        for e in entries.flatten() {
            let path = e.path();
            if e.file_type().is_ok_and(|t| t.is_dir()) {
                dirs.push(path);
                continue;
            }
            let name = e.file_name().to_string_lossy().into_owned();
            if let Some(owner) = uav_isac_sim::io::temp_owner(&name) {
                if owner != pid && !Path::new(&format!("/proc/{owner}")).exists() {
                    let _ = std::fs::remove_file(&path);
                }
            }
        }
    }
}

struct Reporter {
    multi: Option<MultiProgress>,
    overall: ProgressBar,
    workers: Vec<ProgressBar>,
    total: usize,
    finished: AtomicUsize,
    start: Instant,
}

impl Reporter {
    fn new(mode: ProgressMode, total: usize, workers: usize) -> Self {
        let target = match mode {
            ProgressMode::Auto => ProgressDrawTarget::stderr(),
            ProgressMode::Always => {
                ProgressDrawTarget::term_like_with_hz(Box::new(console::Term::stderr()), 10)
            }
            ProgressMode::Never => ProgressDrawTarget::hidden(),
        };
        let bars = !target.is_hidden();
        let multi = bars.then(|| MultiProgress::with_draw_target(target));
        let overall = ProgressBar::new(total as u64);
        overall.set_style(
            ProgressStyle::with_template("{bar:30} {pos}/{len} jobs  elapsed {elapsed}  ETA {eta}")
                .expect("template"),
        );
        let mut worker_bars = Vec::new();
        if let Some(m) = &multi {
            let overall = m.add(overall.clone());
            overall.tick();
            for _ in 0..workers {
                let b = m.add(ProgressBar::new(1));
                b.set_style(
                    ProgressStyle::with_template("  {prefix:>3} {bar:20} {pos}/{len} {msg}")
                        .expect("template"),
                );
                worker_bars.push(b);
            }
        } else {
            overall.set_draw_target(ProgressDrawTarget::hidden());
        }
        Reporter {
            multi,
            overall,
            workers: worker_bars,
            total,
            finished: AtomicUsize::new(0),
            start: Instant::now(),
        }
    }

    fn line(&self, text: String) {
        match &self.multi {
            Some(m) => {
                let _ = m.println(text);
            }
            None => eprintln!("{text}"),
        }
    }

    fn worker(&self) -> Option<&ProgressBar> {
        rayon::current_thread_index().and_then(|i| self.workers.get(i))
    }

    fn started(&self, job: &Job) {
        if let Some(b) = self.worker() {
            b.set_prefix(format!("w{}", rayon::current_thread_index().unwrap_or(0)));
            b.set_position(0);
            b.set_length(job.spec.episodes.max(1) as u64);
            b.set_message(format!("{} {}", job.label(), &job.id[..8]));
        }
    }

    fn advance(&self, worker: Option<usize>, done: usize, total: usize) {
        if let Some(b) = worker.and_then(|i| self.workers.get(i)) {
            b.set_length(total as u64);
            b.set_position(done as u64);
        }
    }

    fn finished(&self, job: &Job, outcome: &str) {
        let n = self.finished.fetch_add(1, Ordering::Relaxed) + 1;
        self.overall.inc(1);
        self.line(format!(
            "[{n}/{}] {outcome} {} {} ({:.0} s)",
            self.total,
            job.label(),
            job.id,
            self.start.elapsed().as_secs_f64()
        ));
    }
}

/// Runs the jobs of `exp` that are not done (all of them with `force`). Training jobs run
/// first; a job whose training failed is recorded as failed too. Errors here are about the
/// results directory itself; job failures go into the summary and `failed/<id>.txt`.
///
/// Longer than a screen: the per-job closure (claim, dependency check, run on its own thread,
/// record) shares the summary, reporter and stop flag with the scheduling loop around it.
pub fn run_sweep(exp: &Expanded, layout: &Layout, opts: &ExecOptions) -> Result<Summary> {
    std::fs::create_dir_all(layout.root.join("jobs"))
        .map_err(|e| Error::io(layout.root.join("jobs"), e))?;
    remove_stale_temporaries(&layout.root);
    let jobs = shard_jobs(&exp.jobs, opts.shard);
    let todo: Vec<&Job> = jobs
        .iter()
        .filter(|j| opts.force || !layout.is_done(&j.id))
        .collect();
    let summary = Mutex::new(Summary {
        already_done: jobs.len() - todo.len(),
        ..Summary::default()
    });
    let pool = rayon::ThreadPoolBuilder::new()
        .num_threads(opts.jobs.max(1))
        .build()
        .map_err(|e| Error::param("jobs", opts.jobs, e.to_string()))?;
    let reporter = Reporter::new(opts.progress, todo.len(), opts.jobs.max(1));
    let fail = |job: &Job, msg: String| {
        record_failure(layout, job, &msg);
        reporter.finished(job, "FAILED");
        summary
            .lock()
            .unwrap()
            .failed
            .push((job.id.clone(), job.label(), msg));
    };
    let stop = &opts.checkpoint.stop;
    let run_one = |job: &Job| {
        if stop.load(Ordering::Relaxed) {
            summary.lock().unwrap().interrupted.push(job.id.clone());
            return;
        }
        if let Some(dep) = &job.spec.depends_on {
            if !layout.is_done(dep) {
                fail(
                    job,
                    format!("its training job {dep} is not done (failed, or running elsewhere)"),
                );
                return;
            }
        }
        let claim = match claim_or_wait(layout, &job.id, opts.force) {
            Ok(Some(c)) => c,
            Ok(None) if layout.is_done(&job.id) && !opts.force => {
                reporter.finished(job, "done elsewhere:");
                summary.lock().unwrap().already_done += 1;
                return;
            }
            Ok(None) => {
                reporter.finished(job, "claimed elsewhere:");
                summary
                    .lock()
                    .unwrap()
                    .claimed_elsewhere
                    .push(job.id.clone());
                return;
            }
            Err(e) => {
                fail(job, e.to_string());
                return;
            }
        };
        reporter.started(job);
        if job.spec.kind == JobKind::Train
            && crate::runs::checkpoint_path(&layout.run_dir(&job.id)).exists()
        {
            reporter.line(format!(
                "resuming {} {} from its checkpoint",
                job.label(),
                job.id
            ));
        }
        let outcome = match run_isolated(job, layout, &reporter, opts) {
            Outcome::Interrupted(e) => {
                reporter.line(format!("interrupted {} {}: {e}", job.label(), job.id));
                summary.lock().unwrap().interrupted.push(job.id.clone());
                return;
            }
            Outcome::Done => Ok(()),
            Outcome::Failed(msg) => Err(msg),
        };
        match outcome {
            Ok(()) => {
                let _ = std::fs::remove_file(layout.failed(&job.id));
                reporter.finished(job, "done");
                summary.lock().unwrap().ran.push(job.id.clone());
            }
            Err(msg) => fail(job, msg),
        }
        drop(claim);
    };
    let beat_done = AtomicBool::new(false);
    std::thread::scope(|s| {
        s.spawn(|| heartbeat(&beat_done));
        for phase in [JobKind::Train, JobKind::Eval] {
            let batch: Vec<&Job> = todo
                .iter()
                .copied()
                .filter(|j| (j.spec.kind == JobKind::Train) == (phase == JobKind::Train))
                .collect();
            pool.install(|| batch.par_iter().with_max_len(1).for_each(|j| run_one(j)));
        }
        beat_done.store(true, Ordering::Relaxed);
    });
    reporter.overall.finish_and_clear();
    for b in &reporter.workers {
        b.finish_and_clear();
    }
    let mut s = summary.into_inner().unwrap();
    s.ran.sort();
    s.failed.sort();
    s.interrupted.sort();
    Ok(s)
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
        Ok(Err(e @ Error::Interrupted { .. })) => Outcome::Interrupted(e),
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
            let status = if layout.is_done(&j.id) {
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

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn a_claim_from_another_host_expires_without_heartbeat() {
        let root = std::env::temp_dir().join(format!("uav-isac-claims-{}", std::process::id()));
        let layout = Layout::new(&root);
        let path = layout.claim("abc");
        std::fs::create_dir_all(path.parent().unwrap()).unwrap();
        std::fs::write(&path, "1 some-other-node\n").unwrap();
        assert!(
            try_claim(&layout, "abc").unwrap().is_none(),
            "a fresh claim of another host must be respected"
        );
        let old = SystemTime::now() - CLAIM_STALE_AFTER - Duration::from_secs(5);
        std::fs::File::options()
            .append(true)
            .open(&path)
            .unwrap()
            .set_modified(old)
            .unwrap();
        let claim = try_claim(&layout, "abc").unwrap();
        assert!(claim.is_some(), "a silent claim should be taken over");
        let text = std::fs::read_to_string(&path).unwrap();
        assert!(text.starts_with(&std::process::id().to_string()), "{text}");
        drop(claim);
        assert!(!path.exists(), "dropping a claim removes it");
        std::fs::remove_dir_all(&root).unwrap();
    }
}
