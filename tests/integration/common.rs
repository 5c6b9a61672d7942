//! Helpers shared by the integration tests' modules.

use std::path::{Path, PathBuf};
use std::process::{Command, Output};

/// The `uav-isac` binary built for these tests.
pub fn bin() -> Command {
    Command::new(env!("CARGO_BIN_EXE_uav-isac"))
}

/// An empty scratch directory `uav-isac-{module}-{name}-{pid}` under the system's temp dir;
/// the module's name keeps two modules' tests of the same name apart.
pub fn tmpdir(module: &str, name: &str) -> PathBuf {
    let d = std::env::temp_dir().join(format!("uav-isac-{module}-{name}-{}", std::process::id()));
    let _ = std::fs::remove_dir_all(&d);
    std::fs::create_dir_all(&d).unwrap();
    d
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
