//! The binary's modules: argument types, one function per subcommand, the Slurm path.

pub mod args;
pub mod commands;
pub mod slurm;
