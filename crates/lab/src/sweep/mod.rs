//! The experiment-sweep orchestrator: a declarative sweep file (YAML) expands into a grid of
//! fully resolved, content-addressed jobs ([`spec`] the file, [`profile`] its budgets,
//! [`expand`] the expansion, [`job`]); [`exec`] runs the ones not yet
//! done on a rayon pool with claim files, atomic results and failure isolation; [`collect`]
//! merges the per-job results into the tidy tables people read; [`slurm`] turns a sweep into
//! an sbatch job array of shards for a cluster; [`plan`] prices a sweep before it runs,
//! [`select`] picks and checks the jobs a command runs, and [`verify`] reruns committed jobs
//! to check a record.

mod claim;
pub mod collect;
pub mod exec;
pub mod expand;
pub mod job;
pub mod plan;
pub mod profile;
mod progress;
pub mod select;
pub mod slurm;
pub mod spec;
pub mod verify;

pub use expand::Expanded;
pub use job::{Job, JobKind, JobSpec};
pub use profile::Profile;
pub use spec::Point;
pub use spec::SweepFile;
