//! The `uav-isac` command line: a thin layer over the library. Errors are printed with their
//! full cause chain and exit non-zero: 1 for an error, 75 ([`EXIT_INTERRUPTED`]) when a
//! signal stopped training after a checkpoint — run the same command again to resume.

mod cli;

use clap::Parser;

use cli::args::{Cli, Command};
use cli::commands;
use cli::runtime::SweepInterrupted;
/// Exit code of a run stopped by SIGTERM/SIGUSR1/SIGINT after saving its checkpoint
/// (EX_TEMPFAIL: "try again"); the Slurm scripts requeue a task that exits with it.
use uav_isac::sweep::slurm::EXIT_INTERRUPTED;

/// The environment variable that sets the f32 kernel level.
const F32_KERNELS_VAR: &str = "UAV_ISAC_F32_KERNELS";
/// The environment variable that sets the path of the bf16 products.
const BF16_PATH_VAR: &str = "UAV_ISAC_BF16_PATH";

fn main() {
    // Output piped into a reader that stops early (`| head`) ends the process as it ends any
    // Unix tool, instead of a panic in whichever thread printed next. A sweep ended so resumes
    // as after any kill: results are written by rename, claims expire.
    // SAFETY: restoring the default disposition of one signal before any thread starts.
    unsafe {
        libc::signal(libc::SIGPIPE, libc::SIG_DFL);
    }
    let cli = Cli::parse();
    // The f32 kernel level, for the whole process (`UAV_ISAC_F32_KERNELS`: auto, x86-64-v3,
    // x86-64-v4; docs/USAGE.md); refused before any work when the CPU lacks it.
    if let Some(level) = std::env::var_os(F32_KERNELS_VAR) {
        let level = level.to_string_lossy();
        if let Err(why) = uav_isac::nn::linalg::set_f32_kernel_level(&level) {
            eprintln!("error: {F32_KERNELS_VAR}={level}: {why}");
            std::process::exit(1);
        }
    }
    // The bf16 products' path (`UAV_ISAC_BF16_PATH`: auto, amx, avx512-bf16, bf16-fma), the
    // same way.
    if let Some(path) = std::env::var_os(BF16_PATH_VAR) {
        let path = path.to_string_lossy();
        if let Err(why) = uav_isac::nn::precision::Bf16Path::set(&path) {
            eprintln!("error: {BF16_PATH_VAR}={path}: {why}");
            std::process::exit(1);
        }
    }
    let result = match cli.command {
        Command::Params(a) => commands::params(a),
        Command::Evaluate(a) => commands::evaluate(a),
        Command::Train(a) => commands::train(a),
        Command::Trace(a) => commands::trace(a),
        Command::Animate(a) => commands::animate(a),
        Command::Pendulum(a) => commands::pendulum(a),
        Command::Sweep(a) => commands::sweep(a),
        Command::Collect(a) => commands::collect(a),
        Command::Summary(a) => commands::summary(a),
        Command::Docs(a) => commands::docs(a),
        Command::Figures(a) => commands::figures(a),
        Command::Verify(a) => commands::verify(a),
        Command::Bench { what } => commands::bench(what),
    };
    if let Err(e) = result {
        let interrupted = e.downcast_ref::<SweepInterrupted>().is_some()
            || e.downcast_ref::<uav_isac::Error>()
                .is_some_and(uav_isac::Error::is_interrupted)
            || e.downcast_ref::<uav_isac::error::RlError>()
                .is_some_and(uav_isac::error::RlError::is_interrupted);
        if interrupted {
            eprintln!("stopped: {e:#}");
            std::process::exit(EXIT_INTERRUPTED);
        }
        eprintln!("error: {e:#}");
        std::process::exit(1);
    }
}
