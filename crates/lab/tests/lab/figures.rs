//! Every figure renders from small synthetic tables into PNG and SVG; missing or malformed
//! tables are clear errors.

use std::path::{Path, PathBuf};

use polars::prelude::*;
use uav_isac_lab::figures::{render, FIGURES};

fn tmpdir(name: &str) -> PathBuf {
    let d = std::env::temp_dir().join(format!("uav-isac-fig-{name}-{}", std::process::id()));
    let _ = std::fs::remove_dir_all(&d);
    std::fs::create_dir_all(&d).unwrap();
    d
}

fn write(dir: &Path, file: &str, cols: Vec<Column>) {
    let mut df = DataFrame::new_infer_height(cols).unwrap();
    // As `collect` writes them: the sweep's specification rides along (figures derive values
    // such as the SNR_th line from its base parameters).
    let spec = "name: test\nbase:\n  bandwidth_hz: 1.0e8\nschemes: [sac]\n".to_string();
    uav_isac_lab::results::parquet::write_parquet(
        &dir.join(file),
        &mut df,
        &[("sweep_spec", spec)],
    )
    .unwrap();
}

fn evaluation_table(dir: &Path, sweep: &str, param: &str, values: &[f64]) {
    evaluation_table_of(
        dir,
        sweep,
        param,
        values,
        &[
            "sac",
            "a2c",
            "sags",
            "kf-rand",
            "kf-follow",
            "rsac",
            "bound",
        ],
    );
}

fn evaluation_table_of(dir: &Path, sweep: &str, param: &str, values: &[f64], schemes: &[&str]) {
    let (mut s, mut x, mut aoi, mut seed) = (vec![], vec![], vec![], vec![]);
    for (si, scheme) in schemes.iter().enumerate() {
        for &v in values {
            for e in 0..5 {
                s.push(scheme.to_string());
                x.push(v);
                aoi.push(1.5 + si as f64 + 0.1 * v + 0.05 * e as f64);
                seed.push(100 + e as i64);
            }
        }
    }
    write(
        dir,
        &format!("{sweep}.parquet"),
        vec![
            Column::new("scheme".into(), s),
            Column::new(param.into(), x),
            Column::new("mean_aoi".into(), aoi),
            Column::new("seed".into(), seed),
        ],
    );
}

/// The mismatch sweep's table: the paper's point and one level of each kind of uncertainty at
/// K = 6 and 12, `rician_k_db` as text (null among numbers).
fn mismatch_table(dir: &Path) {
    let levels: [(f64, &str, f64); 5] = [
        (0.0, "null", 0.0),
        (2.0, "null", 0.0),
        (0.0, "10", 0.0),
        (0.0, "0", 0.0),
        (0.0, "null", 1.0),
    ];
    let (mut s, mut k, mut acc, mut ric, mut sw, mut aoi, mut seed, mut ts) = (
        vec![],
        vec![],
        vec![],
        vec![],
        vec![],
        vec![],
        vec![],
        vec![],
    );
    for (si, scheme) in ["sac", "kf-greedy", "bound"].iter().enumerate() {
        for kv in [6.0, 12.0] {
            for (li, l) in levels.iter().enumerate() {
                for e in 0..5 {
                    s.push(scheme.to_string());
                    k.push(kv);
                    acc.push(l.0);
                    ric.push(l.1.to_string());
                    sw.push(l.2);
                    aoi.push(1.0 + si as f64 + 0.3 * li as f64 + 0.05 * e as f64);
                    seed.push(100 + e as i64);
                    ts.push(if *scheme == "sac" { 0 } else { -1 });
                }
            }
        }
    }
    write(
        dir,
        "mismatch.parquet",
        vec![
            Column::new("scheme".into(), s),
            Column::new("k_users".into(), k),
            Column::new("target_accel_std_mps2".into(), acc),
            Column::new("rician_k_db".into(), ric),
            Column::new("rcs_swerling".into(), sw),
            Column::new("mean_aoi".into(), aoi),
            Column::new("seed".into(), seed),
            Column::new("train_seed".into(), ts),
        ],
    );
}

fn curves_table(dir: &Path, sweep: &str, param: &str, values: &[f64]) {
    let (mut s, mut x, mut steps, mut ret, mut seed) = (vec![], vec![], vec![], vec![], vec![]);
    for scheme in ["sac", "a2c"] {
        for &v in values {
            for sd in 0..2 {
                for e in 0..100 {
                    s.push(scheme.to_string());
                    x.push(v);
                    steps.push(60.0 * (e + 1) as f64);
                    ret.push(-600.0 + 4.0 * e as f64 - 10.0 * v + 5.0 * sd as f64);
                    seed.push(sd as i64);
                }
            }
        }
    }
    write(
        dir,
        &format!("{sweep}_curves.parquet"),
        vec![
            Column::new("scheme".into(), s),
            Column::new(param.into(), x),
            Column::new("env_steps".into(), steps),
            Column::new("return".into(), ret),
            Column::new("train_seed".into(), seed),
        ],
    );
}

fn traces_table(dir: &Path) {
    let mut c: Vec<Vec<f64>> = vec![vec![]; 11];
    let mut scheme = vec![];
    for &sigma in &[0.1, 0.5, 1.0, 2.0, 4.0] {
        for slot in 0..60 {
            for user in 0..6 {
                scheme.push("sac".to_string());
                let t = slot as f64;
                let row = [
                    sigma,
                    slot as f64,
                    user as f64,
                    300.0 + 10.0 * t,
                    900.0 + 5.0 * t - sigma * t,
                    300.0 + 10.0 * t,
                    900.0 + 6.7 * t,
                    600.0 + 150.0 * user as f64,
                    100.0 + 150.0 * user as f64,
                    10.0 / sigma,
                    30.0 + sigma,
                ];
                for (col, v) in c.iter_mut().zip(row) {
                    col.push(v);
                }
            }
        }
    }
    let names = [
        "sigma_req_m",
        "slot",
        "user",
        "uav_x",
        "uav_y",
        "target_x",
        "target_y",
        "user_x",
        "user_y",
        "snr_p",
        "sinr",
    ];
    let mut cols = vec![Column::new("scheme".into(), scheme)];
    cols.extend(
        names
            .iter()
            .zip(c)
            .map(|(n, v)| Column::new((*n).into(), v)),
    );
    write(dir, "trajectories_traces.parquet", cols);
}

fn snapshot_table(dir: &Path) {
    let (mut kind, mut x, mut y, mut v, mut ok, mut mx) =
        (vec![], vec![], vec![], vec![], vec![], vec![]);
    for m in [3.0, 6.0] {
        for i in 0..20 {
            for j in 0..20 {
                kind.push("eirp".to_string());
                x.push(40.0 + 80.0 * i as f64);
                y.push(40.0 + 80.0 * j as f64);
                v.push(30.0 - 0.5 * (i as f64 - 10.0).abs() * m);
                ok.push(false);
                mx.push(m);
            }
        }
        for (k, kd) in ["user", "user", "uav", "target"].iter().enumerate() {
            kind.push(kd.to_string());
            x.push(300.0 + 200.0 * k as f64);
            y.push(500.0);
            v.push(if k == 1 { f64::NEG_INFINITY } else { 12.0 });
            ok.push(k == 0);
            mx.push(m);
        }
    }
    write(
        dir,
        "snapshot_snapshots.parquet",
        vec![
            Column::new("kind".into(), kind),
            Column::new("x".into(), x),
            Column::new("y".into(), y),
            Column::new("value".into(), v),
            Column::new("ok".into(), ok),
            Column::new("mx".into(), mx),
        ],
    );
}

#[test]
fn every_figure_renders_to_png_and_svg() {
    let results = tmpdir("results");
    evaluation_table(
        &results,
        "gamma_th",
        "gamma_th_db",
        &[0.0, 5.0, 10.0, 15.0, 20.0],
    );
    evaluation_table(
        &results,
        "sigma_req",
        "sigma_req_m",
        &[0.1, 0.5, 1.0, 2.0, 4.0],
    );
    evaluation_table(&results, "upa", "mx", &[2.0, 3.0, 4.0, 5.0, 6.0]);
    evaluation_table(&results, "users", "k_users", &[3.0, 6.0, 9.0, 12.0, 15.0]);
    let any_k = [3.0, 6.0, 9.0, 12.0, 15.0, 20.0, 30.0];
    evaluation_table_of(
        &results,
        "any_k",
        "k_users",
        &any_k,
        &["bound", "kf-rand", "kf-greedy", "rsac"],
    );
    curves_table(&results, "gamma_th", "gamma_th_db", &[0.0, 10.0, 20.0]);
    curves_table(&results, "upa", "mx", &[2.0, 4.0, 6.0]);
    traces_table(&results);
    snapshot_table(&results);
    mismatch_table(&results);
    let out = results.join("figs");
    let written = render(&results, &out, None).unwrap();
    assert_eq!(written.len(), 2 * FIGURES.len());
    for fig in FIGURES {
        let png = std::fs::read(out.join(format!("{}.png", fig.name))).unwrap();
        assert_eq!(&png[1..4], b"PNG", "{}", fig.name);
        // 2100 × 1560 at IEEE single-column width, 600 dpi (the four-panel snapshot: 2 × 2
        // columns; the gap figure: two panels side by side).
        let (w, h) = match fig.name {
            "snapshots" => (4200, 4200),
            "aoi_gap_vs_users" => (4200, 1560),
            "aoi_vs_mismatch" => (6300, 3120),
            _ => (2100, 1560),
        };
        assert_eq!(u32::from_be_bytes(png[16..20].try_into().unwrap()), w);
        assert_eq!(u32::from_be_bytes(png[20..24].try_into().unwrap()), h);
        assert!(png.len() > 20_000, "{}: suspiciously small PNG", fig.name);
        let svg = std::fs::read_to_string(out.join(format!("{}.svg", fig.name))).unwrap();
        let expect: &[&str] = match fig.name {
            "aoi_vs_gamma_th" => &[
                "Average AoI (slots)",
                "SINR threshold",
                "SAC (proposed)",
                "KF-RAND",
                "SAGS",
                "A2C",
                "KF-FOLLOW",
            ],
            "aoi_vs_sigma_req" => &["Average AoI (slots)", "σ_req (m)", "SAC (proposed)"],
            "aoi_vs_upa" => &["UPA size", "KF-RAND"],
            "aoi_vs_users" => &["Number of users K", "SAGS", "R-SAC (ours)", "Lower bound"],
            "aoi_gap_vs_users" => &[
                "Number of users K",
                "AoI − lower bound (slots)",
                "schemes near it",
                "SAC (proposed)",
                "KF-GREEDY (ours)",
            ],
            "aoi_vs_any_k" => &[
                "Number of users K",
                "R-SAC (ours), trained once (K = 3…15)",
                "R-SAC (ours), trained per K",
                "KF-GREEDY (ours)",
            ],
            "training_gamma_th" => &[
                "Training steps",
                "Mean episode return",
                "SAC, Γ_th = 10 dB",
                "A2C, Γ_th = 0 dB",
            ],
            "training_upa" => &["Training steps", "SAC, 6×6"],
            "trajectories" => &[
                "x (m)",
                "y (m)",
                "Target path",
                "Users",
                "SAC, σ_req = 0.5 m",
            ],
            "snr_sinr_vs_sigma_req" => &[
                "Radar SNR_p (dB)",
                "Average user SINR (dB)",
                "SNR_th (left)",
            ],
            "snapshots" => &[
                "(a) Topology, 3×3 UPA",
                "(d) EIRP footprint, 6×6 UPA",
                "EIRP (dBm)",
                "12.0 dB",
                "no beam",
                "P_r = 12.0 dBm",
            ],
            "aoi_vs_mismatch" => &[
                "Target acceleration σ_a (m/s²), K = 6",
                "Rician K-factor (dB; LoS: line of sight), K = 12",
                "RCS fluctuation (Swerling case), K = 12",
                "LoS",
                "KF-GREEDY (ours)",
                "Lower bound",
            ],
            other => panic!("untested figure {other}"),
        };
        for e in expect {
            assert!(svg.contains(e), "{}: SVG lacks {e:?}", fig.name);
        }
        assert!(
            svg.contains("serif"),
            "{}: SVG text is not set in the serif font",
            fig.name
        );
    }
    // Nothing half-written is left behind.
    assert!(std::fs::read_dir(&out)
        .unwrap()
        .flatten()
        .all(|e| !e.file_name().to_string_lossy().starts_with('.')));
}

#[test]
fn missing_or_malformed_tables_are_clear_errors() {
    let results = tmpdir("missing");
    let e = render(&results, &results.join("f"), Some("aoi_vs_users"))
        .unwrap_err()
        .to_string();
    assert!(
        e.contains("users.parquet") && e.contains("sweeps/users.yaml"),
        "{e}"
    );
    write(
        &results,
        "users.parquet",
        vec![
            Column::new("scheme".into(), vec!["sac"]),
            Column::new("mean_aoi".into(), vec![1.0]),
        ],
    );
    let e = render(&results, &results.join("f"), Some("aoi_vs_users"))
        .unwrap_err()
        .to_string();
    assert!(e.contains("k_users") && e.contains("users.parquet"), "{e}");
    let e = render(&results, &results.join("f"), Some("nope"))
        .unwrap_err()
        .to_string();
    assert!(e.contains("valid figures"), "{e}");
    std::fs::write(results.join("upa.parquet"), b"not parquet").unwrap();
    let e = render(&results, &results.join("f"), Some("aoi_vs_upa"))
        .unwrap_err()
        .to_string();
    assert!(e.contains("upa.parquet"), "{e}");
}

#[test]
fn intervals_are_across_training_seeds_when_there_are_several() {
    use uav_isac_lab::figures::data::mean_ci_by_scheme;
    // Three training seeds whose means are 2, 3, 4, each over 50 near-identical episodes.
    let (mut schemes, mut x, mut y, mut seeds) = (vec![], vec![], vec![], vec![]);
    for (seed, level) in [(0.0, 2.0), (1.0, 3.0), (2.0, 4.0)] {
        for i in 0..50 {
            schemes.push("sac".to_string());
            x.push(1.0);
            y.push(level + 1e-3 * (i as f64 - 24.5));
            seeds.push(seed);
        }
    }
    let by_seed = mean_ci_by_scheme(&schemes, &x, &y, Some(&seeds));
    let (_, m, ci) = by_seed["sac"][0];
    assert!((m - 3.0).abs() < 1e-9, "{m}");
    // t(0.975, 2) · s / √3 with s = 1.
    let want = 4.302653 / 3f64.sqrt();
    assert!((ci - want).abs() < 1e-3, "ci {ci}, want {want}");
    let pooled = mean_ci_by_scheme(&schemes, &x, &y, None)["sac"][0].2;
    assert!(
        pooled < ci / 5.0,
        "pooling hides the seed spread: {pooled} vs {ci}"
    );
}

#[test]
fn keep_best_tables_compare_final_and_best_validation_and_count_kept_starts() {
    use uav_isac_lab::figures::data::keep_best_markdown;
    use uav_isac_lab::results::table::Table;
    let dir = tmpdir("keep-best");
    // Two R-SAC runs at x = 1: one improves then falls back (best at its second validation),
    // one never beats its first validation (a tie later keeps the first); one SAC run at x = 2.
    // Rows between validations carry NaN. A second parameter `q` separates the two R-SAC runs.
    let runs: [(&str, &str, f64, f64, &[f64]); 3] = [
        ("a", "rsac", 1.0, 5.0, &[1.20, 1.10, 1.30]),
        ("b", "rsac", 1.0, 7.0, &[1.15, 1.15, 1.40]),
        ("c", "sac", 2.0, 5.0, &[3.0, 2.0, 2.5]),
    ];
    let (mut job, mut s, mut x, mut ep, mut val) = (vec![], vec![], vec![], vec![], vec![]);
    let mut q = vec![];
    for (id, scheme, xv, qv, points) in runs {
        for (i, &v) in points.iter().enumerate() {
            for (e, y) in [(2 * i, f64::NAN), (2 * i + 1, v)] {
                job.push(id.to_string());
                s.push(scheme.to_string());
                x.push(xv);
                q.push(qv);
                ep.push(e as i64);
                val.push(y);
            }
        }
    }
    write(
        &dir,
        "kb_curves.parquet",
        vec![
            Column::new("job_id".into(), job),
            Column::new("scheme".into(), s),
            Column::new("p".into(), x),
            Column::new("q".into(), q),
            Column::new("episode".into(), ep),
            Column::new("eval_mean_aoi".into(), val),
        ],
    );
    let t = Table::load(&dir, "kb_curves.parquet", "kb").unwrap();
    let md = keep_best_markdown(&t, &["p"]).unwrap();
    let rows: Vec<&str> = md.lines().skip(2).collect();
    assert_eq!(rows.len(), 2, "{md}");
    // SAC first (the registry's order): final 2.5, best 2.0.
    assert!(
        rows[0].starts_with("| SAC (proposed) | 2 | 1 | 2.500 | 2.000 | +0.500 | 0 of 1 |"),
        "{md}"
    );
    // R-SAC: finals 1.30, 1.40; bests 1.10, 1.15; differences 0.20, 0.25; run b kept its first.
    assert!(
        rows[1].starts_with("| R-SAC (ours) | 1 | 2 | 1.350 | 1.125 | +0.225 ± "),
        "{md}"
    );
    assert!(rows[1].ends_with("| 1 of 2 |"), "{md}");
    // Over (p, q) each R-SAC run is its own point, in numeric order of q.
    let md = keep_best_markdown(&t, &["p", "q"]).unwrap();
    let rows: Vec<&str> = md.lines().collect();
    assert!(rows[0].starts_with("| scheme | p | q | runs |"), "{md}");
    assert_eq!(rows[1], "|---|---|---|---|---|---|---|---|", "{md}");
    assert_eq!(
        &rows[2..],
        [
            "| SAC (proposed) | 2 | 5 | 1 | 2.500 | 2.000 | +0.500 | 0 of 1 |",
            "| R-SAC (ours) | 1 | 5 | 1 | 1.300 | 1.100 | +0.200 | 0 of 1 |",
            "| R-SAC (ours) | 1 | 7 | 1 | 1.400 | 1.150 | +0.250 | 1 of 1 |",
        ],
        "{md}"
    );
    std::fs::remove_dir_all(&dir).unwrap();
}
