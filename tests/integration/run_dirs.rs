//! Everything read from a run directory or a checkpoint is checked before use: an edited
//! config, truncated or reshaped weights, another run's files — each a one-line error naming
//! the file, never a panic.

use std::path::{Path, PathBuf};
use std::process::Output;

use crate::common::{self, bin};

fn tmpdir(name: &str) -> PathBuf {
    common::tmpdir("rundirs", name)
}

/// A tiny finished run of `algo` with hidden widths `h`.
fn train(algo: &str, out: &Path, h: usize, extra: &[&str]) {
    let o = bin()
        .args(["train", "--algo", algo, "--episodes", "2", "--seed", "1"])
        .args(["--set", "n_slots=10", "--progress", "never", "--hp"])
        .arg(format!("hidden=[{h}, {h}]"))
        .args(extra)
        .arg("--out")
        .arg(out)
        .output()
        .unwrap();
    assert!(o.status.success(), "{}", String::from_utf8_lossy(&o.stderr));
}

fn copy_run(from: &Path, to: &Path) {
    std::fs::create_dir_all(to).unwrap();
    for f in ["config.yaml", "policy.safetensors", "curve.parquet"] {
        std::fs::copy(from.join(f), to.join(f)).unwrap();
    }
}

fn evaluate(scheme: &str, dir: &Path) -> Output {
    bin()
        .args([
            "evaluate",
            "--scheme",
            scheme,
            "--episodes",
            "1",
            "--policy",
        ])
        .arg(dir)
        .output()
        .unwrap()
}

/// Fails with one error line that contains each of `needles`, and no panic.
fn assert_clear_error(o: &Output, needles: &[&str], case: &str) {
    let err = String::from_utf8_lossy(&o.stderr);
    assert!(!o.status.success(), "{case}: succeeded");
    assert!(!err.contains("panicked"), "{case}: {err}");
    let errors: Vec<&str> = err.lines().filter(|l| l.starts_with("error")).collect();
    assert_eq!(errors.len(), 1, "{case}: {err}");
    for n in needles {
        assert!(errors[0].contains(n), "{case}: `{n}` not in {err}");
    }
}

fn edit(path: &Path, from: &str, to: &str) {
    let text = std::fs::read_to_string(path).unwrap();
    assert!(text.contains(from), "{from:?} not in {}", path.display());
    std::fs::write(path, text.replacen(from, to, 1)).unwrap();
}

#[test]
fn corrupted_run_directories_are_clear_errors() {
    let root = tmpdir("corrupt");
    let (sac, a2c, narrow) = (root.join("sac"), root.join("a2c"), root.join("narrow"));
    train(
        "sac",
        &sac,
        16,
        &["--hp", "batch_size=8", "--hp", "learning_starts=5"],
    );
    train("a2c", &a2c, 16, &[]);
    train(
        "sac",
        &narrow,
        8,
        &["--hp", "batch_size=8", "--hp", "learning_starts=5"],
    );
    assert!(evaluate("sac", &sac).status.success());

    type Corrupt = fn(&Path, &Path, &Path);
    let cases: [(&str, Corrupt, &[&str]); 9] = [
        (
            "config of another K",
            |d, _, _| edit(&d.join("config.yaml"), "k_users: 6", "k_users: 9"),
            &["config.yaml", "obs_dim", "k_users = 9"],
        ),
        (
            "config of other widths",
            |d, _, _| edit(&d.join("config.yaml"), "- 16\n", "- 32\n"),
            &["policy.safetensors", "shape"],
        ),
        (
            "config of another algorithm",
            |d, _, _| edit(&d.join("config.yaml"), "algo: sac", "algo: a2c"),
            &["config.yaml", "another algorithm"],
        ),
        (
            "section renamed to the other algorithm",
            |d, _, _| {
                edit(&d.join("config.yaml"), "algo: sac", "algo: a2c");
                edit(&d.join("config.yaml"), "\nsac:", "\na2c:");
            },
            &["config.yaml"],
        ),
        (
            "truncated weights",
            |d, _, _| {
                let p = d.join("policy.safetensors");
                let bytes = std::fs::read(&p).unwrap();
                std::fs::write(&p, &bytes[..bytes.len() / 2]).unwrap();
            },
            &["policy.safetensors"],
        ),
        (
            "empty weights",
            |d, _, _| std::fs::write(d.join("policy.safetensors"), b"").unwrap(),
            &["policy.safetensors"],
        ),
        (
            "weights of other widths",
            |d, _, n| {
                std::fs::copy(n.join("policy.safetensors"), d.join("policy.safetensors")).unwrap();
            },
            &["policy.safetensors", "shape"],
        ),
        (
            "weights of another algorithm",
            |d, a, _| {
                std::fs::copy(a.join("policy.safetensors"), d.join("policy.safetensors")).unwrap();
            },
            &["policy.safetensors", "tensor"],
        ),
        (
            "malformed config",
            |d, _, _| std::fs::write(d.join("config.yaml"), "algo: [").unwrap(),
            &["config.yaml"],
        ),
    ];
    for (i, (case, corrupt, needles)) in cases.iter().enumerate() {
        let dir = root.join(format!("case{i}"));
        copy_run(&sac, &dir);
        corrupt(&dir, &a2c, &narrow);
        assert_clear_error(&evaluate("sac", &dir), needles, case);
    }
}

#[test]
fn corrupted_checkpoints_are_clear_errors() {
    use uav_isac::agents::checkpoint::Checkpoint;
    let root = tmpdir("checkpoint");
    let train_into = |out: &Path| common::train_tiny_sac(out, 3);
    let finished = root.join("finished");
    assert!(train_into(&finished).status.success());
    // The run's fingerprint is its resolved configuration, as in config.yaml.
    let fingerprint = std::fs::read_to_string(finished.join("config.yaml")).unwrap();
    let mut partial = Checkpoint::new();
    partial.put_u64("step", 10);
    type Case<'a> = (&'a str, Box<dyn Fn(&Path) + 'a>, &'a [&'a str]);
    let cases: [Case; 3] = [
        (
            "not a checkpoint",
            Box::new(|p| std::fs::write(p, b"not a checkpoint").unwrap()),
            &["checkpoint"],
        ),
        (
            "another run's checkpoint",
            Box::new(|p| partial.save(p, "algo: a2c").unwrap()),
            &["checkpoint", "different run"],
        ),
        (
            "this run's checkpoint, arrays missing",
            Box::new(|p| partial.save(p, &fingerprint).unwrap()),
            &["checkpoint"],
        ),
    ];
    for (i, (case, write, needles)) in cases.iter().enumerate() {
        let run = root.join(format!("case{i}"));
        std::fs::create_dir_all(&run).unwrap();
        write(&run.join("checkpoint.safetensors"));
        assert_clear_error(&train_into(&run), needles, case);
        assert!(
            !run.join("policy.safetensors").exists(),
            "{case}: a failed resume wrote a policy"
        );
    }
}

/// The mean AoI `evaluate` prints for `args`.
fn evaluated_aoi(args: &[&str], dir: &Path) -> f64 {
    let o = bin()
        .arg("evaluate")
        .args(args)
        .arg("--policy")
        .arg(dir)
        .output()
        .unwrap();
    assert!(o.status.success(), "{}", String::from_utf8_lossy(&o.stderr));
    let out = String::from_utf8_lossy(&o.stdout);
    let line = out.lines().find(|l| l.starts_with("mean_aoi=")).unwrap();
    line["mean_aoi=".len()..]
        .split(' ')
        .next()
        .unwrap()
        .parse()
        .unwrap()
}

#[test]
fn a_run_keeps_its_final_policy_beside_the_returned_one() {
    use polars::prelude::*;
    let root = tmpdir("final");
    let run = root.join("a2c");
    // A2C at K = 3 with two validation points, of which keep-best keeps the first.
    let o = bin()
        .args(["train", "--algo", "a2c", "--episodes", "30", "--seed", "1"])
        .args([
            "--set",
            "n_slots=20",
            "--set",
            "k_users=3",
            "--progress",
            "never",
        ])
        .args(["--hp", "hidden=[16, 16]"])
        .args([
            "--hp",
            "validation={every_episodes: 5, episodes: 3, keep_best: true}",
        ])
        .arg("--out")
        .arg(&run)
        .output()
        .unwrap();
    assert!(o.status.success(), "{}", String::from_utf8_lossy(&o.stderr));
    let curve = ParquetReader::new(std::fs::File::open(run.join("curve.parquet")).unwrap())
        .finish()
        .unwrap();
    let scores: Vec<f64> = curve
        .column("eval_mean_aoi")
        .unwrap()
        .f64()
        .unwrap()
        .into_no_null_iter()
        .filter(|v| v.is_finite())
        .collect();
    let best = scores.iter().copied().fold(f64::INFINITY, f64::min);
    let last = *scores.last().unwrap();
    assert!(
        best < last,
        "this run's last validation is its best: {scores:?}"
    );
    // On the episodes training validated on, each file scores what the curve recorded for it.
    let validation = ["--scheme", "a2c", "--validation", "--episodes", "3"];
    let returned = evaluated_aoi(&validation, &run);
    let fin = evaluated_aoi(&[&validation[..], &["--final"]].concat(), &run);
    assert!(
        (returned - best).abs() < 1e-5,
        "returned {returned}, kept {best}"
    );
    assert!(
        (fin - last).abs() < 1e-5,
        "final {fin}, last validation {last}"
    );
    // Held-out episodes are other episodes than those.
    let holdout = ["--scheme", "a2c", "--holdout", "--episodes", "3", "--final"];
    assert_ne!(evaluated_aoi(&holdout, &run), fin);
    // A run directory without the final policy says which file is missing.
    std::fs::remove_file(run.join("final_policy.safetensors")).unwrap();
    let o = bin()
        .args([
            "evaluate",
            "--scheme",
            "a2c",
            "--episodes",
            "1",
            "--final",
            "--policy",
        ])
        .arg(&run)
        .output()
        .unwrap();
    assert_clear_error(&o, &["final_policy.safetensors"], "final policy missing");
}
