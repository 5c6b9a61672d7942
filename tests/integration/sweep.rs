//! The sweep orchestrator: expansion, dedupe, resume after SIGKILL, failure isolation,
//! concurrent sweeps, bad input, and the smoke profile of every shipped sweep.

use crate::common::{self, bin};
use std::path::{Path, PathBuf};
use std::process::Command;

use uav_isac::agents::Algo;
use uav_isac::sweep::exec::{parse_shard, shard_jobs};
use uav_isac::sweep::job::Layout;
use uav_isac::sweep::{JobKind, SweepFile};

/// `uav-isac sweep F --profile slow --jobs N --results DIR`, no progress display.
fn slow_sweep(f: &Path, jobs: usize, results: &Path) -> Command {
    let mut c = bin();
    c.arg("sweep")
        .arg(f)
        .args(["--profile", "slow", "--progress", "never"]);
    c.arg("--jobs")
        .arg(jobs.to_string())
        .arg("--results")
        .arg(results);
    c
}

/// `uav-isac sweep F --profile P --results DIR`, no progress display, run to its end.
fn run_sweep(f: &Path, profile: &str, results: &Path) -> std::process::Output {
    bin()
        .arg("sweep")
        .arg(f)
        .args(["--profile", profile, "--progress", "never", "--results"])
        .arg(results)
        .output()
        .unwrap()
}

fn tmpdir(name: &str) -> PathBuf {
    common::tmpdir("sweep", name)
}

fn sweep(text: &str) -> SweepFile {
    SweepFile::from_str(text, "test.yaml").unwrap()
}

fn count_results(dir: &Path) -> usize {
    std::fs::read_dir(dir.join("jobs"))
        .map(|r| {
            r.flatten()
                .filter(|e| {
                    e.file_name().to_string_lossy().ends_with(".parquet")
                        && !e.file_name().to_string_lossy().starts_with('.')
                })
                .count()
        })
        .unwrap_or(0)
}

#[test]
fn expansion_crosses_axes_and_zips_pairs() {
    let s = sweep(
        "name: t\naxes:\n  gamma_th_db: [0, 10]\n  sigma_req_m: [0.5, 1, 2]\npaired:\n  - mx: [2, 4]\n    my: [3, 5]\nschemes: [sags, sac]\nseeds: [0, 1]\nprofiles:\n  tiny:\n    sac_episodes: 2\n    a2c_episodes: 2\n    eval_episodes: 2\n",
    );
    let points = s.points();
    assert_eq!(points.len(), 2 * 3 * 2);
    // Paired values move together.
    for p in &points {
        let get = |n: &str| p.iter().find(|(k, _)| k == n).unwrap().1.as_f64().unwrap();
        assert_eq!(get("my") - get("mx"), 1.0);
    }
    // The smoke profile runs one seed; a profile without `seeds` uses the file's two.
    let smoke = s.expand("smoke", "test.yaml").unwrap();
    assert_eq!(
        smoke
            .jobs
            .iter()
            .filter(|j| j.spec.kind == JobKind::Train)
            .count(),
        12
    );
    let e = s.expand("tiny", "test.yaml").unwrap();
    let count = |k: JobKind, scheme: &str| {
        e.jobs
            .iter()
            .filter(|j| j.spec.kind == k && j.spec.scheme == scheme)
            .count()
    };
    assert_eq!(count(JobKind::Eval, "sags"), 12);
    assert_eq!(count(JobKind::Train, "sac"), 24);
    assert_eq!(count(JobKind::Eval, "sac"), 24);
    // Every learned evaluation depends on a training job of the same point and seed.
    for j in e
        .jobs
        .iter()
        .filter(|j| j.spec.kind == JobKind::Eval && j.spec.scheme == "sac")
    {
        let t = e
            .jobs
            .iter()
            .find(|t| Some(&t.id) == j.spec.depends_on.as_ref())
            .unwrap();
        assert_eq!(
            (t.spec.params.clone(), t.spec.seed),
            (j.spec.params.clone(), j.spec.seed)
        );
    }
    let mut ids: Vec<&String> = e.jobs.iter().map(|j| &j.id).collect();
    ids.sort();
    ids.dedup();
    assert_eq!(ids.len(), e.jobs.len(), "duplicate job ids");
}

#[test]
fn identical_jobs_across_sweeps_share_ids() {
    let root = Path::new(env!("CARGO_MANIFEST_DIR")).join("sweeps");
    let ids = |f: &str| -> Vec<String> {
        let s = SweepFile::load(&root.join(f)).unwrap();
        s.expand("quick", f)
            .unwrap()
            .jobs
            .into_iter()
            .map(|j| j.id)
            .collect()
    };
    let (g, s, u, k) = (
        ids("gamma_th.yaml"),
        ids("sigma_req.yaml"),
        ids("upa.yaml"),
        ids("users.yaml"),
    );
    // The default point (Γ_th 10 dB, σ_req 1 m, 4×4, K 6) is in all four: 14 jobs (3 trainings,
    // 11 evaluations: 10 schemes and the bound) common to every pair.
    let common = g
        .iter()
        .filter(|id| s.contains(id) && u.contains(id) && k.contains(id))
        .count();
    assert_eq!(common, 14);
}

/// The users sweep with Algorithm 1 (sweeps/users_algorithm1.yaml) selects exactly what
/// configs/sac_paper.yaml does: the same keys and values, so the two cannot drift apart.
#[test]
fn the_algorithm1_users_sweep_is_configs_sac_paper() {
    let root = Path::new(env!("CARGO_MANIFEST_DIR"));
    let sweep = SweepFile::load(&root.join("sweeps/users_algorithm1.yaml")).unwrap();
    let text = std::fs::read_to_string(root.join("configs/sac_paper.yaml")).unwrap();
    let paper: std::collections::BTreeMap<String, serde_yaml::Value> =
        serde_yaml::from_str(&text).unwrap();
    assert_eq!(sweep.overrides(Algo::SAC), &paper);
    assert!(sweep.schemes.contains(&"sac".to_string()));
    let e = sweep.expand("quick", "users_algorithm1.yaml").unwrap();
    let trainings = e
        .jobs
        .iter()
        .filter(|j| j.spec.kind == JobKind::Train)
        .count();
    assert_eq!(trainings, 5, "one SAC training per K");
    // `hp_file:` gives the ids of the keys written out: those of the committed paper record.
    let e = sweep.expand("paper-bf16", "users_algorithm1.yaml").unwrap();
    let k15 = e
        .jobs
        .iter()
        .find(|j| j.spec.kind == JobKind::Train && j.spec.params.k_users == 15)
        .unwrap();
    assert_eq!(k15.id, "f9a11aabfeeeb54f");
}

#[test]
fn a_learner_sections_hp_file_applies_first_and_its_errors_name_both_files() {
    let dir = tmpdir("hp_file");
    std::fs::create_dir_all(dir.join("sweeps")).unwrap();
    std::fs::write(dir.join("hp.yaml"), "batch_size: 64\ngamma: 0.9\n").unwrap();
    let load = |sac: &str| {
        let f = dir.join("sweeps/s.yaml");
        std::fs::write(&f, format!("name: h\nschemes: [sac]\nsac:\n{sac}")).unwrap();
        SweepFile::load(&f)
    };
    let s = load("  hp_file: ../hp.yaml\n  gamma: 0.95\n").unwrap();
    let get = |k: &str| s.overrides(Algo::SAC)[k].as_f64().unwrap();
    assert_eq!(
        (get("batch_size"), get("gamma")),
        (64.0, 0.95),
        "the section's keys win"
    );
    assert!(!s.overrides(Algo::SAC).contains_key("hp_file"));
    let e = load("  gamma: 0.95\n  hp_file: missing.yaml\n")
        .unwrap_err()
        .to_string();
    assert!(
        e.contains("s.yaml:5: sac.hp_file:") && e.contains("missing.yaml"),
        "{e}"
    );
    std::fs::write(dir.join("hp.yaml"), "batch_sise: 64\n").unwrap();
    let e = load("  hp_file: ../hp.yaml\n").unwrap_err().to_string();
    assert!(
        e.contains("sac.hp_file:") && e.contains("hp.yaml") && e.contains("batch_sise"),
        "{e}"
    );
    let e = load("  hp_file: 3\n").unwrap_err().to_string();
    assert!(e.contains("sac.hp_file: must be a path"), "{e}");
}

#[test]
fn kf_rand_readings_have_their_own_ids_and_leave_other_jobs_alone() {
    let text = |base: &str| {
        format!("name: r\n{base}axes:\n  sigma_req_m: [1]\nschemes: [sac, sags, kf-rand]\n")
    };
    let ids = |t: &str| -> Vec<(String, String)> {
        sweep(t)
            .expand("quick", "test.yaml")
            .unwrap()
            .jobs
            .into_iter()
            .map(|j| (format!("{:?} {}", j.spec.kind, j.spec.scheme), j.id))
            .collect()
    };
    let drawn = ids(&text(""));
    let threshold = ids(&text("base:\n  kf_rand_sensing: threshold\n"));
    for ((what, a), (_, b)) in drawn.iter().zip(&threshold) {
        assert_eq!(a == b, !what.contains("kf-rand"), "{what}: {a} vs {b}");
    }
    // The threshold reading is the one every job had before the parameter existed: its
    // evaluation at the default point keeps the id it had then.
    let kf = threshold.iter().find(|(w, _)| w == "Eval kf-rand").unwrap();
    assert_eq!(kf.1, "53c420383f3a84fc");
}

/// A scheme's settings: `<scheme>.<key>` for one scheme, a bare key for every scheme of the
/// sweep that has it; each changes only the jobs of the schemes that read it, a setting at
/// its default changes no id, and a bad one names the key and its line.
#[test]
fn scheme_settings_change_only_their_schemes_jobs_and_name_the_key_at_fault() {
    let text = |extra: &str| {
        format!("name: s\n{extra}schemes: [sac, kf-greedy, kf-search, rsac, bound]\n")
    };
    let jobs = |t: &str| -> Vec<(String, String, uav_isac::sweep::JobSpec)> {
        sweep(t)
            .expand("quick", "test.yaml")
            .unwrap()
            .jobs
            .into_iter()
            .map(|j| (format!("{:?} {}", j.spec.kind, j.spec.scheme), j.id, j.spec))
            .collect()
    };
    let plain = jobs(&text(""));
    let same = |a: &[(String, String, uav_isac::sweep::JobSpec)],
                b: &[(String, String, uav_isac::sweep::JobSpec)],
                changed: &[&str]| {
        assert_eq!(a.len(), b.len());
        for ((what, x, _), (_, y, _)) in a.iter().zip(b) {
            let reads = changed.iter().any(|c| what.ends_with(&format!(" {c}")));
            assert_eq!(x != y, reads, "{what}: {x} vs {y}");
        }
    };
    // The default budget, given, is the plain job.
    same(&plain, &jobs(&text("base:\n  kf-search.budget: 2\n")), &[]);
    same(
        &plain,
        &jobs(&text("base:\n  kf-search.budget: 3\n")),
        &["kf-search"],
    );
    // The bound's budgets are its settings: the default given is the plain job.
    same(&plain, &jobs(&text("base:\n  tether_cells: 40000\n")), &[]);
    same(
        &plain,
        &jobs(&text("base:\n  bound.tether_cells: 100000\n")),
        &["bound"],
    );
    // A shared key reaches every scheme that has it, R-SAC's training configuration too.
    let margin = jobs(&text("base:\n  planner_sinr_margin_db: 2\n"));
    same(&plain, &margin, &["kf-greedy", "kf-search", "rsac"]);
    let train = margin.iter().find(|(w, _, _)| w == "Train rsac").unwrap();
    let cfg = train.2.learner.as_ref().unwrap().to_section();
    assert!(
        uav_isac::yaml::to_inline(&cfg).contains("planner_sinr_margin_db: 2.0"),
        "{}",
        uav_isac::yaml::to_inline(&cfg)
    );
    // An axis of a setting is a column of the tables like a parameter's.
    let ladder = sweep(&text("paired:\n  - kf-search.budget: [1, 2]\n"))
        .expand("quick", "t")
        .unwrap();
    assert!(ladder.swept.contains(&"kf-search.budget".to_string()));
    let bad = |extra: &str| {
        SweepFile::from_str(&text(extra), "bad.yaml")
            .and_then(|s| s.expand("quick", "bad.yaml"))
            .unwrap_err()
            .to_string()
    };
    let e = bad("axes:\n  kf-search.budget: [0]\n");
    assert!(
        e.contains("bad.yaml:") && e.contains("kf-search.budget"),
        "{e}"
    );
    let e = SweepFile::from_str(
        "name: s\nbase:\n  planner_sinr_margin_db: 2\nschemes: [sac, sags]\n",
        "bad.yaml",
    )
    .unwrap_err()
    .to_string();
    assert!(
        e.contains("bad.yaml:3") && e.contains("none of which this sweep runs"),
        "{e}"
    );
    let e = bad("axes:\n  bound.min_half_cell_m: [0.1, -1]\n");
    assert!(
        e.contains("bad.yaml:") && e.contains("bound.min_half_cell_m") && e.contains("(0, 10] m"),
        "{e}"
    );
    let e = bad("base:\n  kf-sarch.budget: 2\n");
    assert!(e.contains("kf-sarch") && e.contains("valid schemes"), "{e}");
}

#[test]
fn shards_are_disjoint_cover_everything_and_keep_dependencies() {
    let s = sweep("name: t\naxes:\n  gamma_th_db: [0, 5, 10, 15]\nschemes: [sac, a2c, kf-rand]\n");
    let e = s.expand("smoke", "t").unwrap();
    let mut all = Vec::new();
    for i in 0..3 {
        let part = shard_jobs(&e.jobs, Some((i, 3)));
        for j in &part {
            if let Some(dep) = &j.spec.depends_on {
                assert!(
                    part.iter().any(|t| &t.id == dep),
                    "evaluation sharded away from its training"
                );
            }
        }
        all.extend(part.into_iter().map(|j| j.id));
    }
    all.sort();
    let mut want: Vec<String> = e.jobs.iter().map(|j| j.id.clone()).collect();
    want.sort();
    assert_eq!(all, want);
    assert!(
        parse_shard("3/3").is_err() && parse_shard("a/2").is_err() && parse_shard("0/0").is_err()
    );
    assert_eq!(parse_shard("1/4").unwrap(), (1, 4));
}

#[test]
fn bad_sweep_files_are_rejected_with_file_key_and_choices() {
    let dir = tmpdir("bad");
    let cases = [
        ("name: t\nschemes: [sags\n", "line"),
        ("name: t\nschemes: [sags]\nbogus: 1\n", "bogus"),
        ("name: t\nschemes: [nope]\n", "valid schemes"),
        ("name: t\nschemes: []\n", "schemes"),
        ("name: t\naxes:\n  colour: [1]\nschemes: [sags]\n", "colour"),
        ("name: t\naxes:\n  mx: []\nschemes: [sags]\n", "empty axis"),
        ("name: t\naxes:\n  mx: [0, 2]\nschemes: [sags]\n", "1..=32"),
        (
            "name: t\npaired:\n  - mx: [2, 3]\n    my: [2]\nschemes: [sags]\n",
            "equal length",
        ),
        (
            "name: t\nbase:\n  sigma_req_m: -1\nschemes: [sags]\n",
            "sigma_req_m",
        ),
        (
            "name: t\nschemes: [sac]\nsac:\n  batch_size: 0\n",
            "sac.batch_size",
        ),
    ];
    for (i, (text, needle)) in cases.iter().enumerate() {
        let f = dir.join(format!("bad{i}.yaml"));
        std::fs::write(&f, text).unwrap();
        let results = dir.join(format!("results{i}"));
        let o = bin()
            .arg("sweep")
            .arg(&f)
            .args(["--profile", "smoke", "--results"])
            .arg(&results)
            .output()
            .unwrap();
        let err = String::from_utf8_lossy(&o.stderr);
        assert!(!o.status.success(), "case {i} succeeded");
        assert!(
            err.contains(needle) && err.contains(&format!("bad{i}.yaml")),
            "case {i}: {err}"
        );
        assert!(!results.exists(), "case {i} wrote {}", results.display());
    }
    let f = dir.join("ok.yaml");
    std::fs::write(&f, "name: t\nschemes: [sags]\n").unwrap();
    let o = bin()
        .arg("sweep")
        .arg(&f)
        .args(["--profile", "huge"])
        .output()
        .unwrap();
    assert!(!o.status.success() && String::from_utf8_lossy(&o.stderr).contains("valid profiles"));
    let o = bin()
        .arg("sweep")
        .arg(&f)
        .args(["--jobs", "0"])
        .output()
        .unwrap();
    assert!(!o.status.success());
}

#[test]
fn every_shipped_sweep_runs_at_the_smoke_profile() {
    let root = Path::new(env!("CARGO_MANIFEST_DIR")).join("sweeps");
    let results = tmpdir("shipped");
    let mut files: Vec<PathBuf> = std::fs::read_dir(&root)
        .unwrap()
        .flatten()
        .map(|e| e.path())
        .filter(|p| p.extension().is_some_and(|e| e == "yaml"))
        .collect();
    files.sort();
    assert!(files.len() >= 7, "{files:?}");
    for f in files {
        let o = run_sweep(&f, "smoke", &results);
        assert!(
            o.status.success(),
            "{}: {}",
            f.display(),
            String::from_utf8_lossy(&o.stderr)
        );
        let name = SweepFile::load(&f).unwrap().name;
        let table =
            uav_isac::results::parquet::read_parquet(&results.join(format!("{name}.parquet")))
                .unwrap();
        assert!(table.height() > 0);
        let meta = uav_isac::results::parquet::read_parquet_metadata(
            &results.join(format!("{name}.parquet")),
            "sweep_spec",
        )
        .unwrap();
        assert!(meta.unwrap().contains(&name));
    }
}

/// A sweep whose jobs take long enough to be killed in the middle.
const SLOW: &str = "name: slow\naxes:\n  gamma_th_db: [0, 2, 4, 6, 8, 10, 12, 14]\nschemes: [kf-rand, kf-follow, sags]\nprofiles:\n  slow:\n    sac_episodes: 1\n    a2c_episodes: 1\n    eval_episodes: 400\n";

#[test]
fn a_killed_sweep_resumes_and_runs_every_job_exactly_once() {
    let dir = tmpdir("kill");
    let f = dir.join("slow.yaml");
    std::fs::write(&f, SLOW).unwrap();
    let results = dir.join("results");
    let mut child = slow_sweep(&f, 2, &results)
        .stderr(std::process::Stdio::null())
        .stdout(std::process::Stdio::null())
        .spawn()
        .unwrap();
    let start = std::time::Instant::now();
    while count_results(&results) < 3 && start.elapsed().as_secs() < 120 {
        std::thread::sleep(std::time::Duration::from_millis(20));
    }
    child.kill().unwrap(); // SIGKILL
    child.wait().unwrap();
    let before: Vec<(String, std::time::SystemTime)> = std::fs::read_dir(results.join("jobs"))
        .unwrap()
        .flatten()
        .filter(|e| !e.file_name().to_string_lossy().starts_with('.'))
        .map(|e| {
            (
                e.file_name().to_string_lossy().into_owned(),
                e.metadata().unwrap().modified().unwrap(),
            )
        })
        .collect();
    assert!(
        before.len() >= 3 && before.len() < 24,
        "killed after {} of 24 jobs",
        before.len()
    );
    // Every visible result is complete.
    for (name, _) in &before {
        uav_isac::results::parquet::read_parquet(&results.join("jobs").join(name)).unwrap();
    }
    let o = run_sweep(&f, "slow", &results);
    assert!(o.status.success(), "{}", String::from_utf8_lossy(&o.stderr));
    let out = String::from_utf8_lossy(&o.stdout);
    assert!(
        out.contains(&format!(
            "ran={} already_done={}",
            24 - before.len(),
            before.len()
        )),
        "{out}"
    );
    for (name, mtime) in &before {
        let now = std::fs::metadata(results.join("jobs").join(name))
            .unwrap()
            .modified()
            .unwrap();
        assert_eq!(&now, mtime, "{name} was run twice");
    }
    assert_eq!(count_results(&results), 24);
    let table = uav_isac::results::parquet::read_parquet(&results.join("slow.parquet")).unwrap();
    assert_eq!(table.height(), 24 * 400);
    let leftovers: Vec<String> = std::fs::read_dir(results.join("jobs"))
        .unwrap()
        .flatten()
        .map(|e| e.file_name().to_string_lossy().into_owned())
        .filter(|n| n.starts_with('.'))
        .collect();
    assert!(leftovers.is_empty(), "temporary files left: {leftovers:?}");
}

#[test]
fn two_concurrent_sweeps_share_the_work_without_corruption() {
    let dir = tmpdir("concurrent");
    let f = dir.join("slow.yaml");
    std::fs::write(&f, SLOW.replace("eval_episodes: 400", "eval_episodes: 100")).unwrap();
    let results = dir.join("results");
    let spawn = || slow_sweep(&f, 1, &results).output();
    let (a, b) = std::thread::scope(|s| {
        let a = s.spawn(spawn);
        let b = s.spawn(spawn);
        (a.join().unwrap().unwrap(), b.join().unwrap().unwrap())
    });
    for o in [&a, &b] {
        assert!(o.status.success(), "{}", String::from_utf8_lossy(&o.stderr));
    }
    let ran = |o: &std::process::Output| {
        let s = String::from_utf8_lossy(&o.stdout).into_owned();
        let line = s
            .lines()
            .find(|l| l.starts_with("sweep="))
            .unwrap()
            .to_string();
        line.split("ran=")
            .nth(1)
            .unwrap()
            .split(' ')
            .next()
            .unwrap()
            .parse::<usize>()
            .unwrap()
    };
    assert_eq!(
        ran(&a) + ran(&b),
        24,
        "jobs ran {} + {} times",
        ran(&a),
        ran(&b)
    );
    let table = uav_isac::results::parquet::read_parquet(&results.join("slow.parquet")).unwrap();
    assert_eq!(table.height(), 24 * 100);
}

#[test]
fn a_failed_job_is_recorded_and_the_rest_goes_on() {
    let dir = tmpdir("fail");
    let f = dir.join("f.yaml");
    std::fs::write(&f, "name: f\naxes:\n  gamma_th_db: [0, 10]\nschemes: [sac, kf-rand]\nsac:\n  learning_starts: 20\n  batch_size: 16\n").unwrap();
    let results = dir.join("results");
    let run = || run_sweep(&f, "smoke", &results);
    assert!(run().status.success());
    // Break one trained policy and forget the evaluations that used it.
    let e = SweepFile::load(&f).unwrap().expand("smoke", "f").unwrap();
    let layout = Layout::new(&results);
    let train = e
        .jobs
        .iter()
        .find(|j| j.spec.kind == JobKind::Train)
        .unwrap();
    std::fs::write(
        layout.run_dir(&train.id).join("policy.safetensors"),
        b"garbage",
    )
    .unwrap();
    for j in e.jobs.iter().filter(|j| j.spec.kind == JobKind::Eval) {
        std::fs::remove_file(layout.result(&j.id)).unwrap();
    }
    let o = run();
    assert!(
        !o.status.success(),
        "a sweep with a failed job must exit non-zero"
    );
    let out = String::from_utf8_lossy(&o.stdout);
    assert!(out.contains("ran=3") && out.contains("failed=1"), "{out}");
    let broken = e
        .jobs
        .iter()
        .find(|j| j.spec.depends_on.as_ref() == Some(&train.id))
        .unwrap();
    let msg = std::fs::read_to_string(layout.failed(&broken.id)).unwrap();
    assert!(msg.contains("policy.safetensors"), "{msg}");
    assert!(String::from_utf8_lossy(&o.stderr).contains(&broken.id));
}

#[test]
fn a_worker_runs_one_job_at_a_time() {
    // With one worker there is never more than one claim: a job waiting on a rayon pool inside
    // it (Parquet I/O, the evaluation pool) must not let its worker start another job.
    let dir = tmpdir("one-at-a-time");
    let f = dir.join("slow.yaml");
    std::fs::write(&f, SLOW.replace("eval_episodes: 400", "eval_episodes: 100")).unwrap();
    let results = dir.join("results");
    let mut child = slow_sweep(&f, 1, &results)
        .stdout(std::process::Stdio::null())
        .stderr(std::process::Stdio::null())
        .spawn()
        .unwrap();
    let mut max_claims = 0;
    while child.try_wait().unwrap().is_none() {
        let claims = std::fs::read_dir(results.join("claims"))
            .map(|r| {
                r.flatten()
                    .map(|e| e.file_name().to_string_lossy().into_owned())
                    // A claim is written to a temporary file and hard-linked into place: for a
                    // moment both names exist, and the temporary is not a second claim.
                    .filter(|n| n.ends_with(".claim") && !n.contains(uav_isac::io::TEMP_MARKER))
                    .count()
            })
            .unwrap_or(0);
        max_claims = max_claims.max(claims);
        std::thread::sleep(std::time::Duration::from_millis(2));
    }
    assert!(child.wait().unwrap().success());
    assert_eq!(count_results(&results), 24);
    assert!(
        max_claims <= 1,
        "one worker held {max_claims} claims at once"
    );
}

#[test]
fn slurm_scripts_are_shown_checked_and_leave_done_shards_out() {
    let dir = tmpdir("slurm");
    let results = dir.join("results");
    let slurm = |extra: &[&str]| {
        bin()
            .args([
                "sweep",
                "sweeps/smoke.yaml",
                "--profile",
                "smoke",
                "--slurm",
            ])
            .arg("--results")
            .arg(&results)
            .args(extra)
            .output()
            .unwrap()
    };
    let o = slurm(&[
        "--dry-run",
        "--shards",
        "4",
        "--max-parallel",
        "2",
        "--account",
        "proj-1",
        "--sbatch-arg=--qos=long",
    ]);
    assert!(o.status.success(), "{}", String::from_utf8_lossy(&o.stderr));
    let out = String::from_utf8_lossy(&o.stdout);
    for want in [
        "#SBATCH --array=0-3%2",
        "#SBATCH --signal=B:USR1@300",
        "#SBATCH --requeue",
        "srun --ntasks=1",
        "--shard \"${SLURM_ARRAY_TASK_ID}/4\"",
        "scontrol requeue",
        "collect",
        "--require-complete",
        "array_tasks=4",
        "#SBATCH --account=proj-1\n#SBATCH --qos=long\n",
    ] {
        assert!(out.contains(want), "missing {want:?} in\n{out}");
    }
    assert!(!results.exists(), "--dry-run wrote files");
    for (args, key) in [
        (vec!["--time", "4h"], "time"),
        (vec!["--cpus-per-task", "0"], "cpus-per-task"),
        (vec!["--partition", "a b"], "partition"),
        (vec!["--sbatch-arg", "qos=long"], "sbatch-arg"),
        (vec!["--shard", "0/2"], "--shard"),
    ] {
        let o = slurm(&args);
        let err = String::from_utf8_lossy(&o.stderr);
        assert_eq!(o.status.code(), Some(1), "{args:?}: {err}");
        assert!(err.contains(key), "{args:?}: {err}");
        assert!(!results.exists(), "{args:?} wrote files");
    }
    // Run shard 1 of 4 locally: the next submission leaves it out of the array.
    let o = bin()
        .args([
            "sweep",
            "sweeps/smoke.yaml",
            "--profile",
            "smoke",
            "--shard",
            "1/4",
        ])
        .args(["--progress", "never", "--results"])
        .arg(&results)
        .output()
        .unwrap();
    assert!(o.status.success(), "{}", String::from_utf8_lossy(&o.stderr));
    assert!(
        String::from_utf8_lossy(&o.stdout).contains("not_done=n/a"),
        "a shard merged tables"
    );
    let o = slurm(&["--shards", "4"]);
    let out = String::from_utf8_lossy(&o.stdout);
    assert!(o.status.success(), "{}", String::from_utf8_lossy(&o.stderr));
    assert!(out.contains("array_tasks=3"), "{out}");
    let script = std::fs::read_to_string(results.join("slurm/smoke/array.sbatch")).unwrap();
    assert!(script.contains("#SBATCH --array=0,2-3\n"), "{script}");
    assert!(
        out.contains("sbatch --parsable --dependency=afterany:ARRAY_JOB_ID"),
        "{out}"
    );
    std::fs::remove_dir_all(&dir).unwrap();
}

#[test]
fn stale_temporaries_are_removed_everywhere_under_results_and_live_ones_kept() {
    use uav_isac::sweep::exec::remove_stale_temporaries;
    let root = tmpdir("stale_tmp");
    // A pid that has just exited: its leftovers are stale.
    let mut child = Command::new("true").spawn().unwrap();
    let dead = child.id();
    child.wait().unwrap();
    let live = std::process::id();
    let files = [
        (
            format!("runs/abc/.policy.safetensors.tmp-{dead}-0.safetensors"),
            false,
        ),
        (format!("claims/.x.claim.tmp-{dead}-1.claim"), false),
        (format!(".sigma_req.parquet.tmp-{dead}-2.parquet"), false),
        (format!("jobs/.j.parquet.tmp-{dead}-3.parquet"), false),
        (format!("jobs/.k.parquet.tmp-{live}-4.parquet"), true),
        ("jobs/visible.parquet".to_string(), true),
    ];
    for (f, _) in &files {
        let p = root.join(f);
        std::fs::create_dir_all(p.parent().unwrap()).unwrap();
        std::fs::write(&p, "x").unwrap();
    }
    remove_stale_temporaries(&root);
    for (f, kept) in &files {
        assert_eq!(root.join(f).exists(), *kept, "{f}");
    }
}

#[test]
fn semantic_errors_name_the_line_of_the_key_and_suggest_a_name() {
    let err = |text: &str| {
        SweepFile::from_str(text, "f.yaml")
            .and_then(|s| s.expand("quick", "f.yaml").map(|_| ()))
            .unwrap_err()
            .to_string()
    };
    let e = err("name: t\naxes:\n  sigma_req: [0.1]\nschemes: [sags]\n");
    assert!(e.starts_with("f.yaml:3: axes.sigma_req:"), "{e}");
    assert!(e.contains("did you mean `sigma_req_m`?"), "{e}");
    let e = err(
        "name: t\nbase:\n  n_slots: 5\n  users_m: [[1, 2]]\naxes:\n  mx: [2]\nschemes: [sags]\n",
    );
    assert!(e.starts_with("f.yaml:4: base.users_m: at mx=2:"), "{e}");
    let e = err("name: t\npaired:\n  - mx: [2, 3]\n    my: [2, 0]\nschemes: [sags]\n");
    assert!(e.starts_with("f.yaml:4: paired.my: at mx=3, my=0:"), "{e}");
    let e = err("name: t\naxes:\n  mx: [2]\nschemes: [sags, ppo]\n");
    assert!(e.starts_with("f.yaml:4: schemes:"), "{e}");
}

/// `paper-bf16`: the paper's budget (10,000 episodes) with bf16 products; `paper` stays f32.
#[test]
fn the_paper_bf16_profile_is_the_paper_budget_in_bf16() {
    use uav_isac::nn::Precision;
    let s = sweep("name: p\naxes:\n  k_users: [6]\nschemes: [sac, rsac]\n");
    for (profile, precision) in [("paper-bf16", Precision::Bf16), ("paper", Precision::F32)] {
        let e = s.expand(profile, "test.yaml").unwrap();
        let train: Vec<_> = e
            .jobs
            .iter()
            .filter(|j| j.spec.kind == JobKind::Train)
            .collect();
        assert_eq!(train.len(), 2);
        for j in train {
            let learner = j.spec.learner.as_ref().unwrap();
            if let Some(c) = learner.get::<uav_isac::agents::sac::SacConfig>() {
                assert_eq!((j.spec.episodes, c.precision), (10_000, precision))
            } else if let Some(c) = learner.get::<uav_isac::agents::rsac::RsacConfig>() {
                assert_eq!((j.spec.episodes, c.sac.precision), (1_000, precision))
            } else {
                panic!("unexpected learner {learner:?}")
            }
        }
    }
}

#[test]
fn a_merge_never_drops_rows_of_jobs_whose_files_are_absent() {
    let dir = tmpdir("kept");
    let results = dir.join("results");
    let run = |cmd: &str, file: &Path| {
        let mut c = bin();
        c.arg(cmd).arg(file).args(["--profile", "smoke"]);
        if cmd == "sweep" {
            c.args(["--progress", "never"]);
        }
        let o = c.arg("--results").arg(&results).output().unwrap();
        assert!(o.status.success(), "{}", String::from_utf8_lossy(&o.stderr));
        String::from_utf8_lossy(&o.stdout).into_owned()
    };
    let smoke = Path::new("sweeps/smoke.yaml");
    run("sweep", smoke);
    let exp = SweepFile::load(smoke)
        .unwrap()
        .expand("smoke", "sweeps/smoke.yaml")
        .unwrap();
    let layout = Layout::new(&results);
    let train = exp
        .jobs
        .iter()
        .find(|j| j.spec.kind == JobKind::Train && j.spec.scheme == "sac")
        .unwrap();
    let curves = results.join("smoke_curves.parquet");
    let eval = results.join("smoke.parquet");
    let (curves_before, eval_before) = (
        std::fs::read(&curves).unwrap(),
        std::fs::read(&eval).unwrap(),
    );
    // A record whose training job file was lost (its rows live on in the merged curves).
    std::fs::remove_file(layout.result(&train.id)).unwrap();
    let out = run("collect", smoke);
    assert!(
        out.contains(&format!("kept {} as it is", curves.display())) && out.contains("1 job(s)"),
        "{out}"
    );
    assert!(out.contains("missing_jobs=1"), "{out}");
    assert_eq!(
        std::fs::read(&curves).unwrap(),
        curves_before,
        "curves rewritten"
    );
    assert_eq!(
        std::fs::read(&eval).unwrap(),
        eval_before,
        "evaluations rewritten"
    );
    // A sweep file that no longer has the scheme is another matter: its rows go.
    let edited = dir.join("smoke.yaml");
    let text = std::fs::read_to_string("sweeps/smoke.yaml").unwrap();
    std::fs::write(
        &edited,
        text.replace("schemes: [sac, a2c,", "schemes: [a2c,"),
    )
    .unwrap();
    let out = run("collect", &edited);
    assert!(
        out.contains(&format!("wrote {}", curves.display())),
        "{out}"
    );
    let merged = uav_isac::results::parquet::read_parquet(&curves).unwrap();
    let schemes = merged.column("scheme").unwrap().str().unwrap().clone();
    assert!(schemes.iter().flatten().all(|s| s != "sac"));
    std::fs::remove_dir_all(&dir).unwrap();
}

#[test]
fn an_external_schemes_job_files_are_merged_only_when_declared_for_the_sweep() {
    use uav_isac::eval::{episodes_frame, Actor};
    use uav_isac::results::table::Table;
    use uav_isac::schemes::external;
    use uav_isac::sweep::collect::collect;
    use uav_isac::sweep::job::write_result;
    let dir = tmpdir("external");
    let text = "name: t\nbase:\n  n_slots: 6\naxes:\n  k_users: [3, 4]\nschemes: [kf-rand]\n";
    let file = dir.join("t.yaml");
    std::fs::write(&file, text).unwrap();
    let exp = sweep(text).expand("smoke", "test.yaml").unwrap();
    let layout = Layout::new(dir.join("results"));
    let ran = run_sweep(&file, "smoke", &layout.root);
    assert!(
        ran.status.success(),
        "{}",
        String::from_utf8_lossy(&ran.stderr)
    );
    let ext = exp.external_jobs("mine");
    assert_eq!(ext.len(), 2, "one evaluation per grid point");
    // Its ids differ from the sweep's own jobs and from another external name's.
    assert!(ext
        .iter()
        .all(|(j, _)| exp.jobs.iter().all(|o| o.id != j.id)));
    assert_ne!(ext[0].0.id, exp.external_jobs("other")[0].0.id);
    // Stand-in results: the greedy planner's episodes, written under the external name.
    let greedy = Actor::load("kf-greedy".parse().unwrap(), None).unwrap();
    for (job, _) in &ext {
        let stats = greedy
            .evaluate(&job.spec.params, job.spec.episodes)
            .unwrap();
        let mut df = episodes_frame("mine", &stats).unwrap();
        write_result(job, &layout, &mut df, 0.0).unwrap();
    }
    let rows_of = |name: &str| {
        let t = Table::sweep_eval(&layout.root, "t").unwrap();
        t.strs("scheme")
            .unwrap()
            .iter()
            .filter(|s| *s == name)
            .count()
    };
    collect(&exp, &layout).unwrap();
    assert_eq!(rows_of("mine"), 0, "undeclared: not merged");
    external::declare(&layout.root, "mine", "Mine", "other-sweep").unwrap();
    collect(&exp, &layout).unwrap();
    assert_eq!(rows_of("mine"), 0, "declared for another sweep: not merged");
    external::declare(&layout.root, "mine", "Mine", "t").unwrap();
    let c = collect(&exp, &layout).unwrap();
    assert_eq!((c.written.len(), c.missing), (1, 0));
    assert_eq!(rows_of("mine"), 2 * 3);
    let t = Table::sweep_eval(&layout.root, "t").unwrap();
    assert!(t.schemes().is_ok());
    std::fs::remove_file(external::path(&layout.root)).unwrap();
    let e = t.schemes().unwrap_err().to_string();
    assert!(
        e.contains("unknown scheme `mine`") && e.contains("external.yaml"),
        "{e}"
    );
    std::fs::remove_dir_all(&dir).unwrap();
}

#[test]
fn holdout_jobs_judge_each_trainings_returned_and_final_policy_on_held_out_episodes() {
    let dir = tmpdir("holdout");
    let f = dir.join("h.yaml");
    let text = "name: h\naxes:\n  gamma_th_db: [0, 10]\nschemes: [sac, kf-rand]\nholdout_episodes: 3\nsac:\n  learning_starts: 20\n  batch_size: 16\n";
    std::fs::write(&f, text).unwrap();
    // Without the key the same sweep has the same jobs, and none of them is a holdout.
    let plain = sweep(&text.replace("holdout_episodes: 3\n", ""))
        .expand("smoke", "p")
        .unwrap();
    let e = SweepFile::load(&f).unwrap().expand("smoke", "h").unwrap();
    let (holdouts, baselines): (Vec<_>, Vec<_>) = e
        .jobs
        .iter()
        .filter(|j| j.spec.kind == JobKind::Holdout)
        .partition(|j| j.spec.depends_on.is_some());
    assert_eq!(holdouts.len(), 2, "one per training and point");
    assert_eq!(baselines.len(), 2, "one per baseline and point");
    assert!(baselines.iter().all(|j| j.spec.scheme == "kf-rand"));
    assert_eq!(e.jobs.len(), plain.jobs.len() + 4);
    assert!(plain.jobs.iter().all(|j| e.jobs.contains(j)));
    let zero = text.replace("holdout_episodes: 3", "holdout_episodes: 0");
    let err = SweepFile::from_str(&zero, "z.yaml")
        .and_then(|s| s.expand("smoke", "z.yaml"))
        .unwrap_err()
        .to_string();
    assert!(
        err.contains("z.yaml:5") && err.contains("holdout_episodes"),
        "{err}"
    );
    // The smoke profile caps the held-out episodes at 3 (a smoke sweep stays seconds); quick
    // takes the file's 100. A profile's own cap must be in range.
    let shipped =
        SweepFile::load(&Path::new(env!("CARGO_MANIFEST_DIR")).join("sweeps/moonshot.yaml"))
            .unwrap();
    for (profile, n) in [("smoke", 3), ("quick", 100)] {
        let e = shipped.expand(profile, "moonshot.yaml").unwrap();
        let held: Vec<usize> = e
            .jobs
            .iter()
            .filter(|j| j.spec.kind == JobKind::Holdout)
            .map(|j| j.spec.episodes)
            .collect();
        assert!(
            !held.is_empty() && held.iter().all(|&h| h == n),
            "{profile}: {held:?}"
        );
    }
    let capped = format!("{text}profiles:\n  tiny:\n    sac_episodes: 4\n    a2c_episodes: 8\n    eval_episodes: 3\n    holdout_episodes: 0\n");
    let err = SweepFile::from_str(&capped, "c.yaml")
        .unwrap_err()
        .to_string();
    assert!(
        err.contains("c.yaml") && err.contains("holdout_episodes: 0: valid range 1..=100000"),
        "{err}"
    );
    let results = dir.join("results");
    let o = run_sweep(&f, "smoke", &results);
    assert!(o.status.success(), "{}", String::from_utf8_lossy(&o.stderr));
    let t = uav_isac::results::parquet::read_parquet(&results.join("h_holdout.parquet")).unwrap();
    assert_eq!(
        t.height(),
        2 * 2 * 3 + 2 * 3,
        "2 points x (2 policies + the baseline) x 3 episodes"
    );
    let policies: Vec<&str> = t
        .column("policy")
        .unwrap()
        .str()
        .unwrap()
        .iter()
        .flatten()
        .collect();
    assert_eq!(policies.iter().filter(|p| **p == "final").count(), 6);
    assert_eq!(policies.iter().filter(|p| **p == "baseline").count(), 6);
    let seeds = t.column("seed").unwrap().i64().unwrap();
    let base = uav_isac::agents::validation::HOLDOUT_SEED_BASE as i64;
    assert!(seeds
        .into_no_null_iter()
        .all(|s| (base..base + 3).contains(&s)));
    let md = uav_isac::docs::render("holdout h gamma_th_db", &results).unwrap();
    assert_eq!(md.lines().count(), 2 + 2, "{md}");
    assert!(
        md.contains("| SAC (proposed) | 0 | 1 |") && md.contains("| SAC (proposed) | 10 | 1 |"),
        "{md}"
    );
    // Both policies against the best (here the only) baseline on the same episodes: the
    // returned policy's difference is its AoI minus KF-RAND's.
    let row = md.lines().nth(2).unwrap();
    let cells: Vec<&str> = row.split(" | ").collect();
    assert!(cells[7].starts_with("KF-RAND ("), "{row}");
    let num = |c: &str| {
        let first = c.split(' ').next().unwrap();
        first.trim_matches(['(', ')']).parse::<f64>().unwrap()
    };
    let kf_rand = num(cells[7].trim_start_matches("KF-RAND "));
    let diff = num(cells[8]);
    assert!(
        (num(cells[3]) - kf_rand - diff).abs() < 2e-3,
        "returned − best baseline is the difference of the means: {row}"
    );
    assert!(cells[9].contains(" ± "), "{row}");

    // A training recorded before runs kept their final policy: its holdout job judges the
    // returned policy alone, and the table says the final one was not kept. `--only-kinds`
    // reruns just that job.
    let old = holdouts
        .iter()
        .find(|j| j.spec.params.gamma_th_db == 0.0)
        .unwrap();
    let dep = old.spec.depends_on.clone().unwrap();
    std::fs::remove_file(
        results
            .join("runs")
            .join(&dep)
            .join("final_policy.safetensors"),
    )
    .unwrap();
    std::fs::remove_file(results.join("jobs").join(format!("{}.parquet", old.id))).unwrap();
    let only_holdouts = || {
        bin()
            .args([
                "sweep",
                f.to_str().unwrap(),
                "--profile",
                "smoke",
                "--progress",
                "never",
            ])
            .args([
                "--only-kinds",
                "holdout",
                "--results",
                results.to_str().unwrap(),
            ])
            .output()
            .unwrap()
    };
    let curve = std::fs::metadata(results.join("jobs").join(format!("{dep}.parquet")))
        .unwrap()
        .modified()
        .unwrap();
    let o = only_holdouts();
    assert!(o.status.success(), "{}", String::from_utf8_lossy(&o.stderr));
    let t = uav_isac::results::parquet::read_parquet(&results.join("h_holdout.parquet")).unwrap();
    assert_eq!(
        t.height(),
        2 * 2 * 3 + 2 * 3 - 3,
        "the old training's final policy is not judged"
    );
    let md = uav_isac::docs::render("holdout h gamma_th_db", &results).unwrap();
    assert!(
        md.contains("| SAC (proposed) | 0 | 1 (final kept by 0) | ") && md.contains("not kept"),
        "{md}"
    );
    let after = std::fs::metadata(results.join("jobs").join(format!("{dep}.parquet")));
    assert_eq!(
        after.unwrap().modified().unwrap(),
        curve,
        "no training reran"
    );
    // A holdout job whose training is not done waits, rather than failing.
    let other = holdouts
        .iter()
        .find(|j| j.spec.params.gamma_th_db == 10.0)
        .unwrap();
    let other_dep = other.spec.depends_on.clone().unwrap();
    std::fs::remove_file(results.join("jobs").join(format!("{other_dep}.parquet"))).unwrap();
    std::fs::remove_file(results.join("jobs").join(format!("{}.parquet", other.id))).unwrap();
    let o = only_holdouts();
    let err = String::from_utf8_lossy(&o.stderr);
    assert!(
        o.status.success() && err.contains("1 job(s)") && err.contains("wait"),
        "{err}"
    );
    assert!(!results
        .join("failed")
        .join(format!("{}.txt", other.id))
        .exists());
    assert!(!results
        .join("jobs")
        .join(format!("{other_dep}.parquet"))
        .exists());
    let o = bin()
        .args([
            "sweep",
            f.to_str().unwrap(),
            "--profile",
            "smoke",
            "--dry-run",
        ])
        .args(["--only-kinds", "holdout,audit"])
        .output()
        .unwrap();
    let err = String::from_utf8_lossy(&o.stderr);
    assert!(
        !o.status.success() && err.contains("audit") && err.contains("holdout"),
        "{err}"
    );
}
