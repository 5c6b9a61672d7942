//! One function per subcommand: each takes its typed arguments, resolves them once and calls
//! the library; printing is the only thing done here. By what they act on: one run
//! ([`run`]), the experiment record ([`sweep`], [`verify`]) and the benchmarks ([`bench`]).

mod bench;
mod run;
mod sweep;
mod verify;

pub use bench::bench;
pub use run::{animate, evaluate, params, pendulum, trace, train};
pub use sweep::{collect, docs, figures, summary, sweep};
pub use verify::verify;

use anyhow::Result;

use uav_isac::agents::{Algo, AlgoConfig};

/// An algorithm's hyperparameters: its defaults, then `--hp-file`, then the `--hp`
/// assignments.
fn hyper_config(
    hp_file: Option<&std::path::Path>,
    hp: &[String],
    algo: Algo,
) -> Result<AlgoConfig> {
    let base = match hp_file {
        Some(path) => AlgoConfig::from_file(algo, path)?,
        None => algo.default_config(),
    };
    Ok(base.with_assignments(hp)?)
}
