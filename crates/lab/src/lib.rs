//! uav-isac's experiment layer: the [`schemes`] registry, the evaluation protocol
//! ([`eval`]), run directories ([`runs`]), per-slot traces ([`trace`]), the result tables'
//! contract ([`results`]), the sweep orchestrator ([`sweep`]), the paper's [`figures`], the
//! generated tables of the docs ([`docs`]) and the benchmarks ([`bench`], [`learn_bench`]).

// Every public item is documented (clippy -D warnings in `make test` makes a missing doc an
// error).
#![warn(missing_docs)]

pub mod animate;
pub mod bench;
pub mod docs;
pub mod error;
pub mod eval;
pub mod figures;
pub mod learn_bench;
pub mod results;
pub mod runs;
pub mod schemes;
pub mod sweep;
pub mod trace;

pub use error::{Error, Result};
