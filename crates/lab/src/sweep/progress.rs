//! What a running sweep shows: an overall bar and one bar per worker on a terminal, plain log
//! lines elsewhere (`--progress auto|always|never`).

use std::sync::atomic::{AtomicUsize, Ordering};
use std::time::Instant;

use indicatif::{MultiProgress, ProgressBar, ProgressDrawTarget, ProgressStyle};

use super::job::Job;
use uav_isac_sim::error::{Error, Result};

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

pub(super) struct Reporter {
    multi: Option<MultiProgress>,
    pub(super) overall: ProgressBar,
    pub(super) workers: Vec<ProgressBar>,
    total: usize,
    finished: AtomicUsize,
    start: Instant,
}

impl Reporter {
    pub(super) fn new(mode: ProgressMode, total: usize, workers: usize) -> Self {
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

    pub(super) fn started(&self, job: &Job) {
        if let Some(b) = self.worker() {
            b.set_prefix(format!("w{}", rayon::current_thread_index().unwrap_or(0)));
            b.set_position(0);
            b.set_length(job.spec.episodes.max(1) as u64);
            b.set_message(format!("{} {}", job.label(), &job.id[..8]));
        }
    }

    pub(super) fn advance(&self, worker: Option<usize>, done: usize, total: usize) {
        if let Some(b) = worker.and_then(|i| self.workers.get(i)) {
            b.set_length(total as u64);
            b.set_position(done as u64);
        }
    }

    pub(super) fn finished(&self, job: &Job, outcome: &str) {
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
