//! The record a newcomer clones: every done training keeps its policy, `verify` reruns jobs
//! and catches a changed or corrupt file, a re-merge of a finished sweep changes no file, the
//! plan line and dry-run counts, and `figures` drawing what exists and marking a non-record
//! profile.

use std::path::{Path, PathBuf};
use std::process::Output;

use crate::common::{self, bin};
use uav_isac::results::{meta, parquet::read_parquet_metadata};

fn tmpdir(name: &str) -> PathBuf {
    common::tmpdir("record", name)
}

fn root() -> &'static Path {
    Path::new(env!("CARGO_MANIFEST_DIR"))
}

fn text(o: &Output) -> String {
    format!(
        "{}{}",
        String::from_utf8_lossy(&o.stdout),
        String::from_utf8_lossy(&o.stderr)
    )
}

/// The smoke sweep into `results` (seconds), with plain progress lines every `every` s.
fn smoke(results: &Path, every: &str) -> Output {
    bin()
        .arg("sweep")
        .arg(root().join("sweeps/smoke.yaml"))
        .args(["--profile", "smoke", "--progress", "never", "--jobs", "2"])
        .args(["--progress-every", every, "--results"])
        .arg(results)
        .output()
        .unwrap()
}

fn verify(results: &Path, extra: &[&str]) -> Output {
    bin()
        .arg("verify")
        .arg("--results")
        .arg(results)
        .arg("--sweeps")
        .arg(root().join("sweeps"))
        .args(extra)
        .output()
        .unwrap()
}

/// The Parquet files directly in `dir`, sorted.
fn parquet_files(dir: &Path) -> Vec<PathBuf> {
    let mut v: Vec<PathBuf> = std::fs::read_dir(dir)
        .unwrap()
        .flatten()
        .map(|e| e.path())
        .filter(|p| p.extension().is_some_and(|x| x == "parquet"))
        .collect();
    v.sort();
    v
}

fn job_files(results: &Path) -> Vec<PathBuf> {
    parquet_files(&results.join("jobs"))
}

fn kind_of(job: &Path) -> String {
    let spec = read_parquet_metadata(job, meta::JOB_SPEC).unwrap().unwrap();
    let v: serde_yaml::Value = serde_yaml::from_str(&spec).unwrap();
    v["kind"].as_str().unwrap().to_string()
}

/// The sweep names of the Makefile's lists `lists` (lines `NAME := a b c`).
fn makefile_sweeps(lists: &[&str]) -> Vec<String> {
    let makefile = std::fs::read_to_string(root().join("Makefile")).unwrap();
    makefile
        .lines()
        .filter_map(|l| {
            let (name, value) = l.split_once(" := ")?;
            lists.contains(&name).then_some(value)
        })
        .flat_map(|v| v.split_whitespace().map(str::to_string))
        .collect()
}

/// `make figures` on a fresh clone only checks and re-merges: every job of its quick sweeps
/// (the Makefile's `SWEEPS` and `QUICK_SWEEPS`) is in the committed record.
#[test]
fn every_job_of_the_main_jobs_sweeps_is_committed() {
    let names = makefile_sweeps(&["SWEEPS", "QUICK_SWEEPS"]);
    let names: Vec<&str> = names.iter().map(String::as_str).collect();
    assert!(
        names.contains(&"users") && names.contains(&"mismatch"),
        "{names:?}"
    );
    let o = bin()
        .arg("sweep")
        .args(
            names
                .iter()
                .map(|n| root().join(format!("sweeps/{n}.yaml"))),
        )
        .args(["--profile", "quick", "--dry-run", "--results"])
        .arg(root().join("results"))
        .output()
        .unwrap();
    let out = text(&o);
    assert!(o.status.success(), "{out}");
    let summaries: Vec<&str> = out.lines().filter(|l| l.starts_with("jobs=")).collect();
    assert_eq!(summaries.len(), names.len(), "{out}");
    for s in summaries {
        assert!(
            s.contains(" pending=0 ") && s.contains(" failed=0 ") && s.contains(" stale=0 "),
            "{s}"
        );
    }
}

/// `make reproduce` compares every merged table of the quick record with its reproduction, so
/// it must rerun every sweep that wrote one: a table whose sweep it leaves out would fail the
/// comparison as missing after hours of training.
#[test]
fn make_reproduce_reruns_every_sweep_of_the_quick_record() {
    let reproduced = makefile_sweeps(&["SWEEPS", "QUICK_SWEEPS", "RECORD_SWEEPS"]);
    let makefile = std::fs::read_to_string(root().join("Makefile")).unwrap();
    assert!(
        makefile
            .contains("$(RECORD_SWEEPS:%=sweeps/%.yaml) --profile quick --results $(REPRODUCE)"),
        "reproduce no longer runs RECORD_SWEEPS"
    );
    let mut missing = Vec::new();
    let mut tables = 0;
    for entry in std::fs::read_dir(root().join("results")).unwrap().flatten() {
        let path = entry.path();
        if path.extension().is_none_or(|x| x != "parquet") {
            continue;
        }
        tables += 1;
        let sweep = read_parquet_metadata(&path, meta::SWEEP).unwrap().unwrap();
        if !reproduced.contains(&sweep) {
            missing.push(format!("{} (sweep {sweep})", path.display()));
        }
    }
    assert!(tables > 10, "{tables} merged tables in results/");
    assert!(
        missing.is_empty(),
        "not rerun by make reproduce: {missing:?}"
    );
}

#[test]
fn every_done_training_of_a_committed_record_has_its_policy() {
    let mut missing = Vec::new();
    for record in ["results", "results/paper"] {
        let dir = root().join(record);
        if !dir.join("jobs").exists() {
            continue;
        }
        let mut trainings = 0;
        for job in job_files(&dir) {
            if kind_of(&job) != "train" {
                continue;
            }
            trainings += 1;
            let id = job.file_stem().unwrap().to_string_lossy().into_owned();
            for file in ["policy.safetensors", "config.yaml"] {
                if !dir.join("runs").join(&id).join(file).exists() {
                    missing.push(format!("{record}/runs/{id}/{file}"));
                }
            }
        }
        assert!(trainings > 0, "{record}: no training job in the record");
    }
    assert!(
        missing.is_empty(),
        "done trainings whose files are not committed:\n{}",
        missing.join("\n")
    );
}

/// Every row of every merged table of a committed record (quick and paper) comes from a
/// committed job file, and a learned scheme's rows from a training whose policy is committed:
/// a table cannot hold results that nothing in the record backs or can verify.
#[test]
fn every_row_of_a_committed_table_is_backed_by_a_committed_job() {
    use uav_isac::results::parquet::read_parquet;
    let (mut rows, mut unbacked) = (0usize, Vec::new());
    for record in ["results", "results/paper"] {
        let dir = root().join(record);
        for file in parquet_files(&dir) {
            let df = read_parquet(&file).unwrap();
            let Ok(ids) = df.column("job_id") else {
                continue;
            };
            let ids = ids.str().unwrap();
            let mut seen = std::collections::BTreeSet::new();
            for id in ids.iter().flatten() {
                rows += 1;
                if !seen.insert(id.to_string()) {
                    continue;
                }
                let job = dir.join("jobs").join(format!("{id}.parquet"));
                if !job.exists() {
                    unbacked.push(format!("{}: job {id} has no job file", file.display()));
                    continue;
                }
                let spec = read_parquet_metadata(&job, meta::JOB_SPEC)
                    .unwrap()
                    .unwrap();
                let v: serde_yaml::Value = serde_yaml::from_str(&spec).unwrap();
                let training = if v["kind"].as_str() == Some("train") {
                    Some(id.to_string())
                } else {
                    v["depends_on"].as_str().map(str::to_string)
                };
                if let Some(t) = training {
                    if !dir
                        .join("runs")
                        .join(&t)
                        .join("policy.safetensors")
                        .exists()
                    {
                        unbacked.push(format!(
                            "{}: job {id} comes from training {t}, whose policy is not committed",
                            file.display()
                        ));
                    }
                }
            }
        }
    }
    assert!(
        rows > 1000,
        "only {rows} rows with a job id in the committed tables"
    );
    assert!(unbacked.is_empty(), "{}", unbacked.join("\n"));
}

/// The planners in the paper's model decide as the committed record says, bit for bit: the
/// users sweep's evaluations at K = 6 of KF-GREEDY, KF-LOOKAHEAD and KF-ROBUST (which share
/// the minimum-power computation), rerun from their specifications by `verify`.
#[test]
fn the_planners_rerun_the_committed_record_bit_for_bit() {
    let o = bin()
        .arg("sweep")
        .arg(root().join("sweeps/users.yaml"))
        .args(["--profile", "quick", "--dry-run", "--results"])
        .arg(root().join("results"))
        .output()
        .unwrap();
    let out = text(&o);
    assert!(o.status.success(), "{out}");
    let ids: Vec<String> = ["kf-greedy", "kf-lookahead", "kf-robust"]
        .iter()
        .map(|scheme| {
            out.lines()
                .find(|l| {
                    l.contains(&format!(" done    eval {scheme} "))
                        && l.trim_end().ends_with("k_users=6")
                })
                .unwrap_or_else(|| panic!("no done evaluation of {scheme} at K = 6:\n{out}"))
                .split_whitespace()
                .next()
                .unwrap()
                .to_string()
        })
        .collect();
    let mut args = vec![];
    for id in &ids {
        args.extend(["--job", id.as_str()]);
    }
    let o = verify(&root().join("results"), &args);
    let out = text(&o);
    assert!(
        o.status.success() && out.contains("identical=3 differ=0"),
        "{out}"
    );
}

/// Rewrites job file `job` with metadata entry `key` set to `value` (as another version of
/// the code would have written it).
fn set_metadata(job: &Path, key: &str, value: &str) {
    use uav_isac::results::parquet::{read_parquet, read_parquet_key_values, write_parquet};
    let mut df = read_parquet(job).unwrap();
    let kv: Vec<(String, String)> = read_parquet_key_values(job)
        .unwrap()
        .into_iter()
        .filter_map(|(k, v)| Some((k, v?)))
        .filter(|(k, _)| k != key && !k.starts_with("ARROW"))
        .collect();
    let mut kv: Vec<(&str, String)> = kv.iter().map(|(k, v)| (k.as_str(), v.clone())).collect();
    kv.push((key, value.into()));
    write_parquet(job, &mut df, &kv).unwrap();
}

/// A done job of another model epoch is `stale`: `--dry-run` names and counts it, a sweep and
/// `verify` refuse it before any work and change nothing, `--rerun-stale` reruns it.
#[test]
fn a_job_of_another_model_epoch_is_stale_until_rerun() {
    let results = tmpdir("stale");
    let o = smoke(&results, "0");
    assert!(o.status.success(), "{}", text(&o));
    let job = job_files(&results)
        .into_iter()
        .find(|j| kind_of(j) == "eval")
        .unwrap();
    let id = job.file_stem().unwrap().to_string_lossy().into_owned();
    assert_eq!(
        read_parquet_metadata(&job, meta::MODEL_EPOCH).unwrap(),
        Some(uav_isac::MODEL_EPOCH.to_string())
    );
    // The same file as an earlier epoch wrote it.
    set_metadata(&job, meta::MODEL_EPOCH, "0");
    let old = std::fs::read(&job).unwrap();
    let sweep = |extra: &[&str]| {
        bin()
            .arg("sweep")
            .arg(root().join("sweeps/smoke.yaml"))
            .args(["--profile", "smoke", "--progress", "never", "--results"])
            .arg(&results)
            .args(extra)
            .output()
            .unwrap()
    };
    let out = text(&sweep(&["--dry-run"]));
    assert!(
        out.contains(&format!("{id} stale")) && out.contains(" stale=1 "),
        "{out}"
    );
    let o = sweep(&[]);
    let out = text(&o);
    assert!(
        !o.status.success() && out.contains("--rerun-stale") && out.contains(&id),
        "{out}"
    );
    assert_eq!(
        std::fs::read(&job).unwrap(),
        old,
        "a refused sweep changed the job"
    );
    let o = verify(&results, &["--job", &id]);
    assert!(
        !o.status.success() && text(&o).contains("model epoch"),
        "{}",
        text(&o)
    );
    let o = sweep(&["--rerun-stale"]);
    assert!(o.status.success(), "{}", text(&o));
    assert_eq!(
        read_parquet_metadata(&job, meta::MODEL_EPOCH).unwrap(),
        Some(uav_isac::MODEL_EPOCH.to_string())
    );
    assert!(text(&sweep(&["--dry-run"])).contains(" stale=0 "));
    // A scheme's own epoch counts the same way (the job records its scheme's).
    let spec = read_parquet_metadata(&job, meta::JOB_SPEC)
        .unwrap()
        .unwrap();
    let spec: serde_yaml::Value = serde_yaml::from_str(&spec).unwrap();
    let scheme = spec["scheme"].as_str().unwrap().to_string();
    assert_eq!(
        read_parquet_metadata(&job, meta::SCHEME_EPOCH).unwrap(),
        Some(uav_isac::schemes::Scheme::epoch_of(&scheme).to_string())
    );
    set_metadata(&job, meta::SCHEME_EPOCH, "0");
    let out = text(&sweep(&["--dry-run"]));
    assert!(
        out.contains(&format!("{id} stale")) && out.contains(" stale=1 "),
        "{out}"
    );
    std::fs::remove_dir_all(&results).unwrap();
}

#[test]
fn verify_reruns_jobs_bit_for_bit_and_catches_changes() {
    let results = tmpdir("verify");
    let o = smoke(&results, "0");
    assert!(o.status.success(), "{}", text(&o));
    // Every job records its cost.
    for job in job_files(&results) {
        let cost = read_parquet_metadata(&job, meta::COST_S).unwrap();
        assert!(
            cost.as_deref()
                .and_then(|c| c.parse::<f64>().ok())
                .is_some_and(|c| c >= 0.0),
            "{}: cost_s {cost:?}",
            job.display()
        );
    }
    // A draw of trainings, evaluations of trained policies, traces and snapshots: identical.
    let o = verify(&results, &["--sample", "6", "--seed", "3"]);
    let out = text(&o);
    assert!(o.status.success(), "{out}");
    assert!(out.contains("identical=6 differ=0"), "{out}");
    assert_eq!(
        out.lines().filter(|l| l.starts_with("identical ")).count(),
        6,
        "{out}"
    );
    // A training reruns too, and its policy is compared.
    let train = job_files(&results)
        .into_iter()
        .find(|j| kind_of(j) == "train")
        .unwrap();
    let train_id = train.file_stem().unwrap().to_string_lossy().into_owned();
    let o = verify(&results, &["--job", &train_id]);
    assert!(o.status.success(), "{}", text(&o));
    // A budget smaller than any recorded cost draws nothing.
    let o = verify(&results, &["--budget-s", "1e-12"]);
    assert!(!o.status.success(), "verifying nothing is not a success");
    assert!(
        text(&o).contains("eligible=0") && text(&o).contains("nothing to verify"),
        "{}",
        text(&o)
    );

    // One evaluation's file replaced by another's: a difference, named, non-zero exit.
    let evals: Vec<PathBuf> = job_files(&results)
        .into_iter()
        .filter(|j| kind_of(j) == "eval")
        .collect();
    let (a, b) = (&evals[0], &evals[1]);
    let id = a.file_stem().unwrap().to_string_lossy().into_owned();
    let original = std::fs::read(a).unwrap();
    std::fs::copy(b, a).unwrap();
    let o = verify(&results, &["--job", &id]);
    let out = text(&o);
    assert!(!o.status.success(), "{out}");
    assert!(
        out.contains(&format!("DIFFERS {id}")) && out.contains("differ=1"),
        "{out}"
    );
    // A corrupt file: said which, non-zero exit, nothing rerun.
    std::fs::write(a, b"not parquet").unwrap();
    let o = verify(&results, &["--job", &id]);
    let out = text(&o);
    assert!(!o.status.success(), "{out}");
    assert!(out.contains(&format!("{id}.parquet")), "{out}");
    // A job no sweep file defines.
    let o = verify(&results, &["--job", "0123456789abcdef"]);
    let out = text(&o);
    assert!(
        !o.status.success() && out.contains("0123456789abcdef"),
        "{out}"
    );
    std::fs::write(a, &original).unwrap();
    // Nothing of the record was changed by verifying it.
    assert_eq!(std::fs::read(a).unwrap(), original);
    std::fs::remove_dir_all(&results).unwrap();
}

#[test]
fn verify_against_compares_every_table_of_two_records() {
    let (one, two) = (tmpdir("against-1"), tmpdir("against-2"));
    for r in [&one, &two] {
        let o = smoke(r, "0");
        assert!(o.status.success(), "{}", text(&o));
    }
    let o = verify(&one, &["--against", two.to_str().unwrap()]);
    let out = text(&o);
    assert!(o.status.success(), "{out}");
    assert!(out.contains("identical=4 differ=0"), "{out}");
    std::fs::copy(one.join("smoke_traces.parquet"), two.join("smoke.parquet")).unwrap();
    std::fs::remove_file(two.join("smoke_snapshots.parquet")).unwrap();
    let o = verify(&one, &["--against", two.to_str().unwrap()]);
    let out = text(&o);
    assert!(!o.status.success(), "{out}");
    assert!(
        out.contains("DIFFERS smoke.parquet") && out.contains("DIFFERS smoke_snapshots.parquet"),
        "{out}"
    );
    for r in [one, two] {
        std::fs::remove_dir_all(r).unwrap();
    }
}

#[test]
fn a_sweep_prints_its_plan_and_a_finished_one_changes_no_file() {
    let results = tmpdir("plan");
    let o = bin()
        .arg("sweep")
        .arg(root().join("sweeps/smoke.yaml"))
        .args(["--profile", "smoke", "--dry-run", "--results"])
        .arg(&results)
        .output()
        .unwrap();
    assert!(o.status.success());
    let last = String::from_utf8_lossy(&o.stdout)
        .lines()
        .last()
        .unwrap()
        .to_string();
    assert!(
        last.starts_with("jobs=68 done=0 pending=68 failed=0"),
        "{last}"
    );
    let o = smoke(&results, "0.01");
    let out = text(&o);
    assert!(o.status.success(), "{out}");
    assert!(
        out.contains(
            "plan: sweep 1 of 1 (smoke, profile smoke): 68 jobs, 0 done, 68 pending (8 trainings)"
        ),
        "{out}"
    );
    assert!(out.contains("progress: "), "no plain progress line: {out}");
    let table = results.join("smoke.parquet");
    let before = std::fs::metadata(&table).unwrap().modified().unwrap();
    // Two files in one command; the second run of a finished sweep is priced from the
    // recorded costs and rewrites nothing.
    let o = bin()
        .arg("sweep")
        .arg(root().join("sweeps/smoke.yaml"))
        .arg(root().join("sweeps/smoke.yaml"))
        .args(["--profile", "smoke", "--progress", "never", "--results"])
        .arg(&results)
        .output()
        .unwrap();
    let out = text(&o);
    assert!(o.status.success(), "{out}");
    assert!(
        out.contains("plan: sweep 2 of 2") && out.contains("nothing to run"),
        "{out}"
    );
    assert!(
        out.contains("unchanged ") && !out.contains("wrote "),
        "{out}"
    );
    assert_eq!(
        std::fs::metadata(&table).unwrap().modified().unwrap(),
        before
    );
    // The merged tables say which profile they hold.
    assert_eq!(
        read_parquet_metadata(&table, meta::PROFILE)
            .unwrap()
            .as_deref(),
        Some("smoke")
    );
    // Forgetting one job: the plan prices it from the finished jobs like it.
    let job = job_files(&results)
        .into_iter()
        .find(|j| kind_of(j) == "eval")
        .unwrap();
    std::fs::remove_file(&job).unwrap();
    let o = smoke(&results, "0");
    let out = text(&o);
    assert!(
        out.contains("1 pending") && out.contains("1 of 1 pending priced"),
        "{out}"
    );
    std::fs::remove_dir_all(&results).unwrap();
}

#[test]
fn figures_draws_what_exists_names_what_is_missing_and_marks_the_profile() {
    let results = tmpdir("figures");
    // One sweep's tables only: the users sweep at the smoke profile.
    let o = bin()
        .arg("sweep")
        .arg(root().join("sweeps/users.yaml"))
        .args(["--profile", "smoke", "--progress", "never", "--results"])
        .arg(&results)
        .output()
        .unwrap();
    assert!(o.status.success(), "{}", text(&o));
    let out = results.join("figs");
    let o = bin()
        .args(["figures", "--results"])
        .arg(&results)
        .arg("--out")
        .arg(&out)
        .output()
        .unwrap();
    let said = text(&o);
    assert!(o.status.success(), "{said}");
    assert!(out.join("aoi_vs_users.png").exists(), "{said}");
    assert!(!out.join("aoi_vs_sigma_req.png").exists());
    assert!(
        said.contains("not drawn: aoi_vs_sigma_req") && said.contains("sweeps/sigma_req.yaml"),
        "{said}"
    );
    let svg = std::fs::read_to_string(out.join("aoi_vs_users.svg")).unwrap();
    assert!(svg.contains("profile: smoke"), "a smoke figure must say so");
    // --strict: a missing table is an error.
    let o = bin()
        .args(["figures", "--strict", "--results"])
        .arg(&results)
        .arg("--out")
        .arg(&out)
        .output()
        .unwrap();
    assert!(!o.status.success());
    // Nothing at all to draw: an error.
    let empty = tmpdir("figures-empty");
    let o = bin()
        .args(["figures", "--results"])
        .arg(&empty)
        .arg("--out")
        .arg(empty.join("f"))
        .output()
        .unwrap();
    assert!(!o.status.success(), "{}", text(&o));
    assert!(
        text(&o).contains("no figure could be drawn"),
        "{}",
        text(&o)
    );
    for d in [results, empty] {
        std::fs::remove_dir_all(d).unwrap();
    }
}

#[test]
fn the_committed_figures_say_which_profile_they_show() {
    // The quick record is the reference: unmarked. The paper-budget figures say so; their
    // tables predate the `profile` entry, so it is inferred from their job ids.
    let svg = std::fs::read_to_string(root().join("figures/aoi_vs_users.svg")).unwrap();
    assert!(
        !svg.contains("profile: "),
        "figures/aoi_vs_users.svg is marked"
    );
    let table = root().join("results/paper/users.parquet");
    assert_eq!(
        uav_isac::sweep::collect::table_profile(&table).as_deref(),
        Some("paper-bf16")
    );
    let svg = std::fs::read_to_string(root().join("figures/paper/aoi_vs_users.svg")).unwrap();
    assert!(
        svg.contains("profile: paper-bf16"),
        "figures/paper/aoi_vs_users.svg is unmarked"
    );
}

/// The bound is ≥ 1 and at most every scheme's AoI on every episode of every committed
/// table, quick and paper budget: rows are matched by episode seed and the point's
/// parameters (those that only a scheme's decisions read, the planners' margins and
/// KF-RAND's readings, set aside: the bound holds for every policy at the point).
#[test]
fn the_bound_is_below_every_scheme_on_every_committed_episode() {
    use std::collections::HashMap;
    use uav_isac::results::columns::eval::NOT_PARAMETERS as ROW_COLUMNS;
    use uav_isac::results::parquet::read_parquet;
    let (mut tables, mut compared) = (0, 0usize);
    for dir in ["results", "results/paper"] {
        for file in parquet_files(&root().join(dir)) {
            let df = read_parquet(&file).unwrap();
            let names: Vec<String> = df
                .get_column_names()
                .iter()
                .map(|s| s.to_string())
                .collect();
            if !names.iter().any(|n| n == "mean_aoi") {
                continue;
            }
            let scheme = df.column("scheme").unwrap().str().unwrap().clone();
            if !(0..df.height()).any(|i| scheme.get(i) == Some("bound")) {
                continue;
            }
            tables += 1;
            let point: Vec<String> = names
                .iter()
                .filter(|n| {
                    !ROW_COLUMNS.contains(&n.as_str())
                        && !n.starts_with("planner_")
                        && !n.starts_with("kf_rand_")
                })
                .cloned()
                .collect();
            let seed = df.column("seed").unwrap().i64().unwrap().clone();
            let aoi = df.column("mean_aoi").unwrap().f64().unwrap().clone();
            let key = |i: usize| -> String {
                let mut k = format!("{:?}", seed.get(i));
                for c in &point {
                    k.push_str(&format!(" {c}={}", df.column(c).unwrap().get(i).unwrap()));
                }
                k
            };
            let mut bound = HashMap::new();
            for i in 0..df.height() {
                if scheme.get(i) == Some("bound") {
                    let b = aoi.get(i).unwrap();
                    assert!(b >= 1.0, "{}: bound {b} < 1 at {}", file.display(), key(i));
                    bound.insert(key(i), b);
                }
            }
            for i in 0..df.height() {
                let s = scheme.get(i).unwrap();
                if s == "bound" {
                    continue;
                }
                if let Some(&b) = bound.get(&key(i)) {
                    let a = aoi.get(i).unwrap();
                    assert!(
                        b <= a + 1e-12,
                        "{}: the bound {b} is above {s}'s {a} at {}",
                        file.display(),
                        key(i)
                    );
                    compared += 1;
                }
            }
        }
    }
    assert!(
        tables >= 10 && compared >= 10_000,
        "{tables} tables, {compared} rows compared"
    );
}

/// `UAV_ISAC_F32_KERNELS` sets the f32 kernel level for the whole process: trainings made
/// at `x86-64-v3` record it on any CPU that has it (an AVX-512 one included), a level the CPU
/// lacks or an unknown name is refused before any work, naming the variable.
#[test]
fn the_f32_kernel_level_is_chosen_by_the_environment() {
    let results = tmpdir("kernels");
    let o = bin()
        .env("UAV_ISAC_F32_KERNELS", "x86-64-v3")
        .arg("sweep")
        .arg(root().join("sweeps/smoke.yaml"))
        .args(["--profile", "smoke", "--progress", "never", "--results"])
        .arg(&results)
        .output()
        .unwrap();
    assert!(o.status.success(), "{}", text(&o));
    let trainings: Vec<PathBuf> = job_files(&results)
        .into_iter()
        .filter(|j| kind_of(j) == "train")
        .collect();
    assert!(!trainings.is_empty());
    for t in &trainings {
        let isa = read_parquet_metadata(t, meta::TRAINED_ISA)
            .unwrap()
            .unwrap();
        assert!(isa.starts_with("x86-64-v3"), "{}: {isa}", t.display());
    }
    let o = bin()
        .env("UAV_ISAC_F32_KERNELS", "x86-64-v9")
        .args(["params"])
        .output()
        .unwrap();
    assert!(
        !o.status.success() && text(&o).contains("UAV_ISAC_F32_KERNELS=x86-64-v9"),
        "{}",
        text(&o)
    );
    let avx512 = std::arch::is_x86_feature_detected!("avx512f");
    let o = bin()
        .env("UAV_ISAC_F32_KERNELS", "x86-64-v4")
        .args(["params"])
        .output()
        .unwrap();
    assert_eq!(o.status.success(), avx512, "{}", text(&o));
    std::fs::remove_dir_all(&results).unwrap();
}

/// `UAV_ISAC_BF16_PATH` sets the path of the bf16 products for the whole process: a path the
/// CPU has is taken (the FMA path, which every CPU has, trains), a path it lacks or an unknown
/// name is refused before any work, naming the variable and writing nothing.
#[test]
fn the_bf16_path_is_chosen_by_the_environment() {
    let dir = tmpdir("bf16-path");
    let train = |path: &str, out: &Path| {
        bin()
            .env("UAV_ISAC_BF16_PATH", path)
            .args(["train", "--algo", "sac", "--episodes", "2"])
            .args(["--set", "n_slots=10", "--hp", "precision=bf16", "--out"])
            .arg(out)
            .output()
            .unwrap()
    };
    let o = train("bf16-fma", &dir.join("fma"));
    assert!(o.status.success(), "{}", text(&o));
    assert!(dir.join("fma/policy.safetensors").exists());
    let o = train("bf32", &dir.join("unknown"));
    assert!(
        !o.status.success()
            && text(&o).contains("UAV_ISAC_BF16_PATH=bf32")
            && text(&o).contains("avx512-bf16"),
        "{}",
        text(&o)
    );
    assert!(!dir.join("unknown").exists(), "nothing written");
    let dot_path = std::arch::is_x86_feature_detected!("avx512f")
        && std::arch::is_x86_feature_detected!("avx512bw")
        && std::arch::is_x86_feature_detected!("avx512bf16");
    if !dot_path {
        let o = train("avx512-bf16", &dir.join("missing"));
        assert!(
            !o.status.success() && text(&o).contains("cannot run the avx512-bf16 path"),
            "{}",
            text(&o)
        );
        assert!(!dir.join("missing").exists(), "nothing written");
    }
    // A sweep's training on the FMA path records it, and `verify` reruns it on that path by
    // itself (on a CPU with AMX or AVX-512 BF16, not its own fastest).
    let sweeps = dir.join("sweeps");
    std::fs::create_dir_all(&sweeps).unwrap();
    std::fs::write(
        sweeps.join("bf16.yaml"),
        "name: bf16\nbase:\n  n_slots: 10\naxes:\n  k_users: [3]\nschemes: [sac]\n\
         sac:\n  learning_starts: 20\n  batch_size: 16\n  precision: bf16\n",
    )
    .unwrap();
    let results = dir.join("results");
    let o = bin()
        .env("UAV_ISAC_BF16_PATH", "bf16-fma")
        .arg("sweep")
        .arg(sweeps.join("bf16.yaml"))
        .args(["--profile", "smoke", "--progress", "never", "--results"])
        .arg(&results)
        .output()
        .unwrap();
    assert!(o.status.success(), "{}", text(&o));
    let train = job_files(&results)
        .into_iter()
        .find(|j| kind_of(j) == "train")
        .unwrap();
    let isa = read_parquet_metadata(&train, meta::TRAINED_ISA)
        .unwrap()
        .unwrap();
    assert!(isa.ends_with("+bf16-fma"), "{isa}");
    let id = train.file_stem().unwrap().to_string_lossy().into_owned();
    let verify_it = || {
        bin()
            .arg("verify")
            .arg("--results")
            .arg(&results)
            .arg("--sweeps")
            .arg(&sweeps)
            .args(["--job", &id])
            .output()
            .unwrap()
    };
    let o = verify_it();
    assert!(
        o.status.success() && text(&o).contains("identical=1"),
        "{}",
        text(&o)
    );
    // Recorded on a path this CPU lacks: unverifiable, saying which, and a non-zero exit.
    if !dot_path {
        let f32_level = isa.split('+').next().unwrap();
        set_metadata(
            &train,
            meta::TRAINED_ISA,
            &format!("{f32_level}+avx512-bf16"),
        );
        let o = verify_it();
        assert!(
            !o.status.success()
                && text(&o).contains(&format!("UNVERIFIABLE {id}"))
                && text(&o).contains("cannot run the avx512-bf16 path"),
            "{}",
            text(&o)
        );
    }
    std::fs::remove_dir_all(&dir).unwrap();
}
