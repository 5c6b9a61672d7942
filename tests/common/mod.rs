//! Helpers shared by the integration tests that drive the binary.

use std::path::Path;
use std::process::{Command, Output};

pub fn bin() -> Command {
    Command::new(env!("CARGO_BIN_EXE_uav-isac"))
}

/// A tiny SAC training run into `out`: `episodes` episodes of 10 slots, [8, 8] networks.
pub fn train_tiny_sac(out: &Path, episodes: usize) -> Output {
    bin()
        .args([
            "train",
            "--algo",
            "sac",
            "--set",
            "n_slots=10",
            "--progress",
            "never",
        ])
        .args([
            "--hp",
            "hidden=[8, 8]",
            "--hp",
            "batch_size=8",
            "--episodes",
        ])
        .arg(episodes.to_string())
        .arg("--out")
        .arg(out)
        .output()
        .unwrap()
}
