//! The binary: output contracts that scripts rely on, and errors that change nothing on disk.

use crate::common::{self, bin};

fn tmpdir(name: &str) -> std::path::PathBuf {
    common::tmpdir("cli", name)
}

#[test]
fn evaluate_prints_mean_and_ci_last_and_writes_parquet() {
    let dir = tmpdir("eval");
    let out = dir.join("e.parquet");
    let o = bin()
        .args([
            "evaluate",
            "--scheme",
            "kf-rand",
            "--episodes",
            "8",
            "--out",
        ])
        .arg(&out)
        .output()
        .unwrap();
    assert!(o.status.success(), "{}", String::from_utf8_lossy(&o.stderr));
    let stdout = String::from_utf8(o.stdout).unwrap();
    let last = stdout.lines().last().unwrap();
    let (m, ci) = last
        .strip_prefix("mean_aoi=")
        .and_then(|r| r.split_once(" ci95="))
        .unwrap_or_else(|| panic!("last line {last:?}"));
    let (m, ci): (f64, f64) = (m.parse().unwrap(), ci.parse().unwrap());
    assert!(m >= 1.0 && ci > 0.0);
    let df = uav_isac::results::parquet::read_parquet(&out).unwrap();
    assert_eq!(df.height(), 8);
    let names: Vec<String> = df
        .get_column_names()
        .iter()
        .map(|s| s.to_string())
        .collect();
    for c in [
        "scheme",
        "seed",
        "mean_aoi",
        "mean_sinr_db",
        "mean_snr_p_db",
        "frac_sensed",
        "frac_sinr_ok",
    ] {
        assert!(names.iter().any(|n| n == c), "missing column {c}");
    }
    let aoi = df.column("mean_aoi").unwrap().f64().unwrap();
    let mean = (0..8).map(|i| aoi.get(i).unwrap()).sum::<f64>() / 8.0;
    assert!((mean - m).abs() < 1e-5);
    // --validation: the training's validation episodes, never the reported 100, 101, …
    let val = dir.join("v.parquet");
    let o = bin()
        .args(["evaluate", "--scheme", "kf-rand", "--episodes", "3"])
        .args(["--validation", "--out"])
        .arg(&val)
        .output()
        .unwrap();
    assert!(o.status.success(), "{}", String::from_utf8_lossy(&o.stderr));
    let df = uav_isac::results::parquet::read_parquet(&val).unwrap();
    let seeds = df.column("seed").unwrap().i64().unwrap();
    let base = uav_isac::agents::validation::VALIDATION_SEED_BASE as i64;
    let got: Vec<i64> = (0..3).map(|i| seeds.get(i).unwrap()).collect();
    assert_eq!(got, [base, base + 1, base + 2]);
}

#[test]
fn trace_has_exact_columns_types_and_params_metadata() {
    use polars::prelude::DataType;
    let dir = tmpdir("trace");
    let out = dir.join("t.parquet");
    let o = bin()
        .args([
            "trace",
            "--scheme",
            "sags",
            "--seed",
            "5",
            "--set",
            "k_users=3",
            "--out",
        ])
        .arg(&out)
        .output()
        .unwrap();
    assert!(o.status.success(), "{}", String::from_utf8_lossy(&o.stderr));
    let df = uav_isac::results::parquet::read_parquet(&out).unwrap();
    let names: Vec<String> = df
        .get_column_names()
        .iter()
        .map(|s| s.to_string())
        .collect();
    assert_eq!(
        names,
        uav_isac::trace::TRACE_COLUMNS.map(String::from).to_vec()
    );
    assert_eq!(df.height(), 60 * 3);
    for c in df.columns() {
        let want = match c.name().as_str() {
            "slot" | "user" | "aoi" => DataType::Int64,
            "scheduled" | "sensed" => DataType::Boolean,
            _ => DataType::Float64,
        };
        assert_eq!(c.dtype(), &want, "column {}", c.name());
    }
    let yaml = uav_isac::results::parquet::read_parquet_metadata(&out, "params")
        .unwrap()
        .unwrap();
    let p = uav_isac::SystemParams::from_yaml_str(&yaml, "metadata").unwrap();
    assert_eq!(p.k_users, 3);
    // SAGS schedules exactly one user per slot.
    let sched = df.column("scheduled").unwrap().bool().unwrap();
    assert_eq!(sched.sum().unwrap() as usize, 60);
}

#[test]
fn bad_input_fails_cleanly_and_writes_nothing() {
    let dir = tmpdir("bad");
    let out = dir.join("never.parquet");
    for args in [
        vec!["evaluate", "--scheme", "nope"],
        vec!["evaluate", "--scheme", "sags", "--set", "mx=0"],
        vec!["evaluate", "--scheme", "sags", "--set", "colour=blue"],
        vec!["evaluate", "--scheme", "sags", "--episodes", "0"],
        vec![
            "trace",
            "--scheme",
            "sags",
            "--seed",
            "1",
            "--set",
            "sigma_req_m=-2",
        ],
        vec!["params", "--params", "/nonexistent/p.yaml"],
    ] {
        let o = bin().args(&args).arg("--out").arg(&out).output().unwrap();
        // `params` has no --out: clap rejects it, which is also a clean failure.
        assert!(!o.status.success(), "{args:?} succeeded");
        let err = String::from_utf8_lossy(&o.stderr);
        assert!(err.contains("error"), "{args:?}: {err}");
        assert!(!err.contains("panicked"), "{args:?} panicked: {err}");
    }
    assert_eq!(
        std::fs::read_dir(&dir).unwrap().count(),
        0,
        "a failed command left files"
    );
    let o = bin()
        .args(["evaluate", "--scheme", "sags", "--set", "mx=0"])
        .output()
        .unwrap();
    let err = String::from_utf8_lossy(&o.stderr);
    assert!(err.contains("mx") && err.contains("1..=32"), "{err}");
    let o = bin()
        .args(["params", "--params", "/nonexistent/p.yaml"])
        .output()
        .unwrap();
    assert!(String::from_utf8_lossy(&o.stderr).contains("/nonexistent/p.yaml"));
}

#[test]
fn params_prints_yaml_with_units() {
    let o = bin()
        .args(["params", "--set", "gamma_th_db=15"])
        .output()
        .unwrap();
    assert!(o.status.success());
    let s = String::from_utf8(o.stdout).unwrap();
    assert!(s.contains("gamma_th_db: 15.0  # [dB]"), "{s}");
}

/// The subcommand names listed under "Commands:" in a help text (without `help`).
fn listed_subcommands(help: &str) -> Vec<String> {
    help.lines()
        .skip_while(|l| !l.starts_with("Commands:"))
        .skip(1)
        .take_while(|l| l.starts_with("  "))
        .filter_map(|l| l.split_whitespace().next().map(String::from))
        .filter(|n| n != "help")
        .collect()
}

#[test]
fn every_subcommand_has_help() {
    let top = bin().arg("--help").output().unwrap();
    assert!(top.status.success());
    let subs = listed_subcommands(&String::from_utf8(top.stdout).unwrap());
    assert!(subs.len() >= 11, "{subs:?}");
    let mut checked = 0;
    for sub in &subs {
        let o = bin().args([sub.as_str(), "--help"]).output().unwrap();
        let text = String::from_utf8(o.stdout).unwrap();
        assert!(o.status.success(), "{sub} --help failed");
        assert!(
            text.contains(&format!("Usage: uav-isac {sub}")),
            "{sub}: {text}"
        );
        checked += 1;
        for nested in listed_subcommands(&text) {
            let o = bin()
                .args([sub.as_str(), &nested, "--help"])
                .output()
                .unwrap();
            let t = String::from_utf8(o.stdout).unwrap();
            assert!(
                o.status.success() && t.contains(&format!("Usage: uav-isac {sub} {nested}")),
                "{sub} {nested}: {t}"
            );
            checked += 1;
        }
    }
    assert!(checked >= 14, "{checked} help texts");
}

#[test]
fn docs_check_names_a_stale_table_and_docs_rewrites_it() {
    let dir = tmpdir("docs");
    let md = dir.join("page.md");
    let stale = "# Page\n\n<!-- table: aoi sigma_req sigma_req_m -->\n| typed | by hand |\n<!-- /table -->\n";
    std::fs::write(&md, stale).unwrap();
    let results = concat!(env!("CARGO_MANIFEST_DIR"), "/results");
    let o = bin()
        .args(["docs", "--check", "--results", results])
        .arg(&md)
        .output()
        .unwrap();
    assert!(!o.status.success());
    let err = String::from_utf8(o.stderr).unwrap();
    assert!(err.contains("page.md:3"), "{err}");
    assert_eq!(
        std::fs::read_to_string(&md).unwrap(),
        stale,
        "--check changed the file"
    );
    let o = bin()
        .args(["docs", "--results", results])
        .arg(&md)
        .output()
        .unwrap();
    assert!(o.status.success(), "{}", String::from_utf8_lossy(&o.stderr));
    let new = std::fs::read_to_string(&md).unwrap();
    assert!(
        new.contains("| SAC (proposed) |") && !new.contains("typed"),
        "{new}"
    );
    let o = bin()
        .args(["docs", "--check", "--results", results])
        .arg(&md)
        .output()
        .unwrap();
    assert!(o.status.success());
}

#[test]
fn bench_learn_prints_a_table_per_point_and_budget_and_writes_the_points() {
    let dir = tmpdir("learn");
    let out = dir.join("learn.parquet");
    let o = bin()
        .args([
            "bench",
            "learn",
            "--seeds",
            "2",
            "--budgets",
            "0.2,0.4",
            "--point",
            "default",
            "--point",
            "k_users=3,sigma_req_m=2",
            "--hp",
            "hidden=[8,8]",
            "--hp",
            "batch_size=16",
            "--hp",
            "learning_starts=60",
            "--hp",
            "validation={every_episodes: 1, episodes: 2}",
            "--test-episodes",
            "3",
            "--max-episodes",
            "30",
            "--jobs",
            "2",
            "--out",
        ])
        .arg(&out)
        .output()
        .unwrap();
    assert!(o.status.success(), "{}", String::from_utf8_lossy(&o.stderr));
    let stdout = String::from_utf8(o.stdout).unwrap();
    let rows: Vec<&str> = stdout
        .lines()
        .filter(|l| l.starts_with("| default") || l.starts_with("| k_users"))
        .collect();
    assert_eq!(rows.len(), 4, "{stdout}");
    assert!(stdout.contains("sac AoI"), "{stdout}");
    let df = uav_isac::results::parquet::read_parquet(&out).unwrap();
    assert!(df.height() >= 4, "{df}");
    for c in [
        "point",
        "train_seed",
        "episode",
        "cpu_s",
        "val_aoi",
        "test_aoi",
    ] {
        assert!(df.column(c).is_ok(), "{c}");
    }

    // Bad values are refused before any work, naming the option.
    for (args, needle) in [
        (vec!["--budgets", "0"], "--budgets"),
        (vec!["--point", "k_users=0"], "k_users"),
        (vec!["--hp", "n_step=0"], "sac.n_step"),
    ] {
        let o = bin().args(["bench", "learn"]).args(&args).output().unwrap();
        let err = String::from_utf8_lossy(&o.stderr);
        assert!(
            !o.status.success() && err.contains(needle),
            "{args:?}: {err}"
        );
    }
    std::fs::remove_dir_all(&dir).unwrap();
}

/// `precision: bf16` on a machine without the tile unit (simulated by UAV_ISAC_DISABLE_AMX)
/// trains through the next path it has (AVX-512 BF16, else FMA on bf16-rounded operands); an
/// unknown precision is refused before any work, naming the key, and writes nothing.
#[test]
fn bf16_without_amx_trains_and_an_unknown_precision_writes_nothing() {
    let dir = tmpdir("bf16");
    for algo in ["sac", "a2c"] {
        let out = dir.join(format!("{algo}-bf16"));
        let o = bin()
            .env("UAV_ISAC_DISABLE_AMX", "1")
            .args([
                "train",
                "--algo",
                algo,
                "--episodes",
                "2",
                "--hp",
                "precision=bf16",
            ])
            .arg("--out")
            .arg(&out)
            .output()
            .unwrap();
        let err = String::from_utf8_lossy(&o.stderr);
        assert!(o.status.success(), "{algo} bf16: {err}");
        assert!(
            out.join("policy.safetensors").exists(),
            "{algo} bf16 wrote no policy"
        );
    }
    let out = dir.join("sac-bf32");
    let o = bin()
        .args([
            "train",
            "--algo",
            "sac",
            "--episodes",
            "2",
            "--hp",
            "precision=bf32",
        ])
        .arg("--out")
        .arg(&out)
        .output()
        .unwrap();
    let err = String::from_utf8_lossy(&o.stderr);
    assert!(
        !o.status.success() && err.contains("expected `f32` or `bf16`"),
        "sac bf32: {err}"
    );
    assert!(!out.exists(), "{} was created", out.display());
    std::fs::remove_dir_all(&dir).unwrap();
}

/// A planner's own settings (`evaluate --settings`, KF-ROBUST's and KF-SEARCH's): an unknown
/// key, a sample count of 0, a reliability target outside (0, 1), a search budget of 0, and
/// the bound's smallest cell of 0 m and node budget of 0 are each one clear error naming the
/// key and its range, and nothing is written; a scheme without settings says which have them.
#[test]
fn planner_settings_are_checked_before_any_work() {
    let dir = tmpdir("settings");
    std::fs::create_dir_all(&dir).unwrap();
    for (scheme, name, yaml, needle) in [
        ("kf-robust", "unknown", "samples: 64\nhorizon: 3\n", "unknown parameter `kf-robust.horizon`"),
        ("kf-robust", "zero", "samples: 0\n", "kf-robust.samples` = 0: Monte Carlo draws per slot must be in 1..=100000"),
        (
            "kf-robust",
            "reliability",
            "sensing_reliabilities: [0.9, 1.5]\n",
            "kf-robust.sensing_reliabilities` = 1.5: each reliability target must be in the open interval (0, 1)",
        ),
        ("kf-search", "budget", "budget: 0\n", "kf-search.budget` = 0: the budget level must be in 1..=8"),
        ("bound", "cell", "min_half_cell_m: 0\n", "bound.min_half_cell_m` = 0: the smallest half side of a cell must be in (0, 10] m"),
        ("bound", "nodes", "search_nodes: 0\n", "bound.search_nodes` = 0: the search needs at least 1 node per episode"),
    ] {
        let file = dir.join(format!("{name}.yaml"));
        std::fs::write(&file, yaml).unwrap();
        let out = dir.join(format!("{name}.parquet"));
        let o = bin()
            .args(["evaluate", "--scheme", scheme, "--episodes", "1", "--settings"])
            .arg(&file)
            .arg("--out")
            .arg(&out)
            .output()
            .unwrap();
        let err = String::from_utf8_lossy(&o.stderr);
        assert!(!o.status.success() && err.contains(needle), "{name}: {err}");
        assert!(err.contains(&file.display().to_string()), "{err}");
        assert!(!out.exists(), "{} was written", out.display());
    }
    let good = dir.join("good.yaml");
    std::fs::write(&good, "samples: 16\norder: age\n").unwrap();
    let o = bin()
        .args([
            "evaluate",
            "--scheme",
            "kf-robust",
            "--episodes",
            "1",
            "--settings",
        ])
        .arg(&good)
        .args(["--set", "rician_k_db=3", "--set", "n_slots=5"])
        .output()
        .unwrap();
    assert!(o.status.success(), "{}", String::from_utf8_lossy(&o.stderr));
    let o = bin()
        .args([
            "evaluate",
            "--scheme",
            "kf-greedy",
            "--episodes",
            "1",
            "--settings",
        ])
        .arg(&good)
        .output()
        .unwrap();
    let err = String::from_utf8_lossy(&o.stderr);
    assert!(
        !o.status.success() && err.contains("unknown parameter `kf-greedy.samples`"),
        "{err}"
    );
    // Another scheme's setting given with --set is named as such.
    let o = bin()
        .args(["evaluate", "--scheme", "kf-greedy", "--episodes", "1"])
        .args(["--set", "tether_cells=5"])
        .output()
        .unwrap();
    let err = String::from_utf8_lossy(&o.stderr);
    assert!(
        !o.status.success()
            && err.contains("`tether_cells` = 5: a setting of bound, not of kf-greedy"),
        "{err}"
    );
    std::fs::remove_dir_all(&dir).unwrap();
}
