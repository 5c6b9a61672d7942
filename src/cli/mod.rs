//! The binary's modules: argument types, one function per subcommand, what they share at run
//! time, the Slurm path.

pub mod args;
pub mod commands;
pub mod runtime;
pub mod slurm;
