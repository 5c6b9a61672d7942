//! What the subcommands share at run time: progress bars, the stop flag the signals set,
//! checkpoint options, and the error a stopped sweep ends with.

use std::sync::atomic::AtomicBool;
use std::sync::Arc;

use anyhow::Result;

use uav_isac::runs::CheckpointOptions;
use uav_isac::sweep::exec::ProgressMode;

/// An indicatif bar per `--progress auto|always|never` (auto: only when stderr is a terminal).
pub fn progress_bar(mode: ProgressMode, len: u64) -> indicatif::ProgressBar {
    use indicatif::{ProgressBar, ProgressDrawTarget, ProgressStyle};
    let target = match mode {
        ProgressMode::Auto => ProgressDrawTarget::stderr(),
        ProgressMode::Always => {
            ProgressDrawTarget::term_like_with_hz(Box::new(console::Term::stderr()), 10)
        }
        ProgressMode::Never => ProgressDrawTarget::hidden(),
    };
    let bar = ProgressBar::with_draw_target(Some(len), target);
    bar.set_style(
        ProgressStyle::with_template("{bar:30} {pos}/{len} episodes  {per_sec}  ETA {eta}  {msg}")
            .expect("valid template"),
    );
    bar
}

/// The stop flag, set by SIGTERM, SIGUSR1 and SIGINT; a second SIGINT exits at once.
pub fn stop_flag() -> Result<Arc<AtomicBool>> {
    use signal_hook::consts::{SIGINT, SIGTERM, SIGUSR1};
    let flag = Arc::new(AtomicBool::new(false));
    signal_hook::flag::register_conditional_shutdown(SIGINT, 130, flag.clone())?;
    for sig in [SIGINT, SIGTERM, SIGUSR1] {
        signal_hook::flag::register(sig, flag.clone())?;
    }
    Ok(flag)
}

/// `--checkpoint-every SECONDS`, checked.
pub fn checkpoint_interval(every_s: f64) -> Result<std::time::Duration> {
    anyhow::ensure!(
        every_s.is_finite() && (0.0..=1e7).contains(&every_s),
        "invalid --checkpoint-every {every_s}: valid range 0..=10000000 seconds (0: every episode)"
    );
    Ok(std::time::Duration::from_secs_f64(every_s))
}

/// `--checkpoint-every SECONDS` as options with the process's stop flag (installs the signal
/// handlers).
pub fn checkpoint_options(every_s: f64) -> Result<CheckpointOptions> {
    Ok(CheckpointOptions {
        every: checkpoint_interval(every_s)?,
        stop: stop_flag()?,
    })
}

/// A sweep that stopped on a signal with jobs left (exit code [`EXIT_INTERRUPTED`]).
#[derive(Debug)]
pub struct SweepInterrupted(pub String);

impl std::fmt::Display for SweepInterrupted {
    fn fmt(&self, f: &mut std::fmt::Formatter<'_>) -> std::fmt::Result {
        f.write_str(&self.0)
    }
}

impl std::error::Error for SweepInterrupted {}
