//! What a running sweep shows: an overall bar and one bar per worker on a terminal, plain log
//! lines elsewhere (`--progress auto|always|never`). The overall bar and the periodic plain
//! line measure work, not jobs: each job weighs its estimated cost ([`super::plan`]) and a
//! running one counts with the share of its episodes done, so the ETA moves while a long
//! training runs.

use std::collections::BTreeMap;
use std::sync::atomic::{AtomicBool, AtomicUsize, Ordering};
use std::sync::Mutex;
use std::time::{Duration, Instant};

use indicatif::{MultiProgress, ProgressBar, ProgressDrawTarget, ProgressStyle};

use super::job::Job;
use crate::error::{Error, Result};

/// How progress is shown.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum ProgressMode {
    /// Bars when stderr is a terminal, plain log lines otherwise.
    Auto,
    /// Bars always (drawn to stderr).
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

pub(super) struct Reporter {
    multi: Option<MultiProgress>,
    pub(super) overall: ProgressBar,
    pub(super) workers: Vec<ProgressBar>,
    total: usize,
    finished: AtomicUsize,
    start: Instant,
    /// Estimated core-seconds of each job to run.
    cost_s: BTreeMap<String, f64>,
    /// The work done so far, in estimated core-seconds: finished jobs, and each running job's
    /// share (by worker).
    work: Mutex<Work>,
}

#[derive(Default)]
struct Work {
    finished_s: f64,
    running: BTreeMap<usize, (f64, f64)>,
}

impl Work {
    fn done_s(&self) -> f64 {
        self.finished_s + self.running.values().map(|(c, f)| c * f).sum::<f64>()
    }
}

/// Bar units per estimated core-second.
const UNITS: f64 = 1000.0;

impl Reporter {
    /// A reporter for jobs whose estimated costs are `cost_s` (one entry per job to run).
    pub(super) fn new(mode: ProgressMode, cost_s: BTreeMap<String, f64>, workers: usize) -> Self {
        let target = match mode {
            ProgressMode::Auto => ProgressDrawTarget::stderr(),
            ProgressMode::Always => {
                ProgressDrawTarget::term_like_with_hz(Box::new(console::Term::stderr()), 10)
            }
            ProgressMode::Never => ProgressDrawTarget::hidden(),
        };
        let bars = !target.is_hidden();
        let multi = bars.then(|| MultiProgress::with_draw_target(target));
        let total_s: f64 = cost_s.values().sum();
        let overall = ProgressBar::new((total_s * UNITS).ceil().max(1.0) as u64);
        overall.set_style(
            ProgressStyle::with_template(
                "{bar:30} {msg} jobs  {percent:>3}% of the estimated work  elapsed {elapsed}  ETA {eta}",
            )
            .expect("template"),
        );
        overall.set_message(format!("0/{}", cost_s.len()));
        let mut worker_bars = Vec::new();
        if let Some(m) = &multi {
            let overall = m.add(overall.clone());
            // Elapsed and ETA advance between job events too.
            overall.enable_steady_tick(Duration::from_secs(1));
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
            total: cost_s.len(),
            finished: AtomicUsize::new(0),
            start: Instant::now(),
            cost_s,
            work: Mutex::new(Work::default()),
        }
    }

    pub(super) fn line(&self, text: String) {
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

    fn cost(&self, job: &Job) -> f64 {
        self.cost_s.get(&job.id).copied().unwrap_or(1.0)
    }

    fn show_work(&self, work: &Work) {
        self.overall.set_position((work.done_s() * UNITS) as u64);
    }

    pub(super) fn started(&self, job: &Job) {
        if let Some(i) = rayon::current_thread_index() {
            let mut w = self.work.lock().unwrap();
            w.running.insert(i, (self.cost(job), 0.0));
        }
        if let Some(b) = self.worker() {
            b.set_prefix(format!("w{}", rayon::current_thread_index().unwrap_or(0)));
            b.set_position(0);
            b.set_length(job.spec.episodes.max(1) as u64);
            b.set_message(format!("{} {}", job.label(), &job.id[..8]));
        }
    }

    pub(super) fn advance(&self, worker: Option<usize>, done: usize, total: usize) {
        if let Some(i) = worker {
            let mut w = self.work.lock().unwrap();
            if let Some(r) = w.running.get_mut(&i) {
                r.1 = (done as f64 / total.max(1) as f64).min(1.0);
            }
            self.show_work(&w);
        }
        if let Some(b) = worker.and_then(|i| self.workers.get(i)) {
            b.set_length(total as u64);
            b.set_position(done as u64);
        }
    }

    pub(super) fn finished(&self, job: &Job, outcome: &str) {
        let n = self.finished.fetch_add(1, Ordering::Relaxed) + 1;
        {
            let mut w = self.work.lock().unwrap();
            if let Some(i) = rayon::current_thread_index() {
                w.running.remove(&i);
            }
            w.finished_s += self.cost(job);
            self.show_work(&w);
        }
        self.overall.set_message(format!("{n}/{}", self.total));
        // The time is the sweep's so far, not the job's (a job's own cost is its `cost_s`).
        self.line(format!(
            "[{n}/{}] {outcome} {} {} (at {})",
            self.total,
            job.label(),
            job.id,
            super::plan::show_duration(self.start.elapsed().as_secs_f64())
        ));
    }

    /// One plain line: jobs finished, the share of the estimated work done, elapsed, ETA.
    pub(super) fn status_line(&self) -> String {
        let total_s: f64 = self.cost_s.values().sum();
        let done_s = self.work.lock().unwrap().done_s();
        let share = if total_s > 0.0 {
            (done_s / total_s).min(1.0)
        } else {
            1.0
        };
        let elapsed = self.start.elapsed().as_secs_f64();
        let eta = if share > 0.0 {
            super::plan::show_duration(elapsed * (1.0 - share) / share)
        } else {
            "unknown".into()
        };
        format!(
            "progress: {}/{} jobs, {:.0} % of the estimated work, elapsed {}, ETA {eta}",
            self.finished.load(Ordering::Relaxed),
            self.total,
            100.0 * share,
            super::plan::show_duration(elapsed),
        )
    }

    /// Without bars, prints [`Reporter::status_line`] every `every` until `stop` is set.
    pub(super) fn plain_lines(&self, every: Duration, stop: &AtomicBool) {
        if self.multi.is_some() || every.is_zero() {
            return;
        }
        let mut last = Instant::now();
        while !stop.load(Ordering::Relaxed) {
            std::thread::sleep(Duration::from_millis(50).min(every));
            if last.elapsed() >= every {
                last = Instant::now();
                eprintln!("{}", self.status_line());
            }
        }
    }
}
