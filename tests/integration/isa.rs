//! What stays bit-identical across x86-64 instruction-set levels: the same binary run natively
//! (AVX-512 here) and under `qemu-x86_64 -cpu Haswell` (AVX2 + FMA, no AVX-512) must give the same
//! evaluation tables, for a baseline and for a trained policy. Training is not in this list:
//! gemm picks its f32 micro-kernel by instruction set at run time, and the training products'
//! last bits differ between the two (docs/MODEL.md, "Bit-identity"). Skips, saying why, without
//! qemu-user.

use std::path::Path;
use std::process::Command;

const BIN: &str = env!("CARGO_BIN_EXE_uav-isac");

fn qemu() -> Option<&'static str> {
    let ok = Command::new("qemu-x86_64")
        .arg("--version")
        .output()
        .is_ok_and(|o| o.status.success());
    ok.then_some("qemu-x86_64")
}

/// Runs the binary natively or under qemu as a Haswell CPU; returns the table it wrote.
fn run(emulated: bool, args: &[&str], out: &Path) -> polars::prelude::DataFrame {
    let mut c = if emulated {
        let mut c = Command::new("qemu-x86_64");
        c.args(["-cpu", "Haswell", BIN]);
        c
    } else {
        Command::new(BIN)
    };
    let o = c.args(args).arg("--out").arg(out).output().unwrap();
    assert!(o.status.success(), "{}", String::from_utf8_lossy(&o.stderr));
    uav_isac::results::parquet::read_parquet(out).unwrap()
}

#[test]
fn evaluation_is_bit_identical_on_avx2_and_avx512() {
    if qemu().is_none() {
        eprintln!("skipped: qemu-x86_64 (Debian's qemu-user) is not installed");
        return;
    }
    let dir = std::env::temp_dir().join(format!("uav-isac-isa-{}", std::process::id()));
    let _ = std::fs::remove_dir_all(&dir);
    std::fs::create_dir_all(&dir).unwrap();
    let run_dir = dir.join("run");
    let o = Command::new(BIN)
        .args([
            "train",
            "--algo",
            "sac",
            "--episodes",
            "2",
            "--set",
            "n_slots=10",
        ])
        .args([
            "--hp",
            "hidden=[32, 32]",
            "--hp",
            "batch_size=8",
            "--progress",
            "never",
        ])
        .arg("--out")
        .arg(&run_dir)
        .output()
        .unwrap();
    assert!(o.status.success(), "{}", String::from_utf8_lossy(&o.stderr));
    let policy = run_dir.to_str().unwrap();
    let cases: [(&str, Vec<&str>); 2] = [
        (
            "kf-greedy",
            vec!["evaluate", "--scheme", "kf-greedy", "--episodes", "2"],
        ),
        (
            "trained sac",
            vec![
                "evaluate",
                "--scheme",
                "sac",
                "--policy",
                policy,
                "--episodes",
                "2",
            ],
        ),
    ];
    for (name, args) in cases {
        let native = run(false, &args, &dir.join(format!("{name}-native.parquet")));
        let haswell = run(true, &args, &dir.join(format!("{name}-haswell.parquet")));
        assert!(
            native.equals(&haswell),
            "{name}: AVX2 and AVX-512 tables differ"
        );
    }
}
