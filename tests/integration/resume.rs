//! Training checkpoints: a run stopped (by the stop flag, SIGTERM or SIGKILL) and started again
//! ends bit-identical to the uninterrupted run — agent, curve and result files.

use crate::common::{self, bin};
use std::path::{Path, PathBuf};
use std::process::{Command, Stdio};
use std::sync::atomic::{AtomicBool, Ordering};
use std::sync::Arc;
use std::time::{Duration, Instant};

use uav_isac::agents::a2c::A2cConfig;
use uav_isac::agents::sac::SacConfig;
use uav_isac::agents::train::{train_a2c, train_sac, Checkpointing, EpisodeRecord};
use uav_isac::agents::validation::Validation;
use uav_isac::env::IsacEnv;
use uav_isac::error::RlError as Error;
use uav_isac::SystemParams;

/// Sets `flag` (as a signal handler would) when episode `episode` ends.
fn stop_at(flag: &AtomicBool, episode: usize) -> impl FnMut(&EpisodeRecord) + '_ {
    move |r| {
        if r.episode == episode {
            flag.store(true, Ordering::Relaxed)
        }
    }
}

fn tmpdir(name: &str) -> PathBuf {
    common::tmpdir("resume", name)
}

/// Everything of a curve but the wall clock, as bits.
fn curve_bits(r: &[EpisodeRecord]) -> Vec<[u64; 11]> {
    r.iter()
        .map(|x| {
            [
                x.episode as u64,
                x.env_steps as u64,
                x.episode_return.to_bits(),
                x.length as u64,
                x.updates_mean.critic_loss.to_bits(),
                x.updates_mean.actor_loss.to_bits(),
                x.updates_mean.temperature_loss.to_bits(),
                x.updates_mean.temperature.to_bits(),
                x.updates_mean.entropy.to_bits(),
                x.updates as u64,
                x.eval_return.to_bits(),
            ]
        })
        .collect()
}

fn checkpointing(path: &Path, stop: &Arc<AtomicBool>) -> Checkpointing {
    Checkpointing {
        path: path.to_path_buf(),
        every: Duration::ZERO,
        stop: stop.clone(),
        fingerprint: "test-run".into(),
    }
}

#[test]
fn sac_stopped_and_resumed_equals_uninterrupted() {
    let dir = tmpdir("sac");
    let p = SystemParams::default();
    // Every option that carries state across episodes: n-step window, best-validated actor.
    let cfg = SacConfig {
        hidden: vec![32, 32],
        batch_size: 32,
        learning_starts: 100,
        n_step: 3,
        reward_scale: 0.5,
        validation: Validation {
            every_episodes: 3,
            episodes: 2,
            keep_best: true,
        },
        ..SacConfig::default()
    };
    let steps = 12 * p.n_slots;
    let mut env = IsacEnv::new(p.clone()).unwrap();
    let reference = train_sac(&mut env, cfg.clone(), steps, 3, &mut |_| {}, None, None).unwrap();

    let path = dir.join("ck.safetensors");
    let stop = Arc::new(AtomicBool::new(false));
    let ck = checkpointing(&path, &stop);
    let mut env = IsacEnv::new(p.clone()).unwrap();
    let flag = stop.clone();
    let err = train_sac(
        &mut env,
        cfg.clone(),
        steps,
        3,
        &mut stop_at(&flag, 4),
        Some(&ck),
        None,
    )
    .unwrap_err();
    assert!(
        matches!(err, Error::Interrupted { episode: 5, .. }),
        "{err}"
    );
    assert!(path.exists());
    stop.store(false, Ordering::Relaxed);
    // A fresh environment: nothing but the checkpoint carries over.
    let mut env = IsacEnv::new(p.clone()).unwrap();
    let resumed = train_sac(
        &mut env,
        cfg.clone(),
        steps,
        3,
        &mut |_| {},
        Some(&ck),
        None,
    )
    .unwrap();
    assert_eq!(resumed.resumed_at, Some(5));
    let (a, b) = (&reference.agent, &resumed.agent);
    assert_eq!(a.actor.params, b.actor.params);
    assert_eq!(a.qf[0].params, b.qf[0].params);
    assert_eq!(a.qf[1].params, b.qf[1].params);
    assert_eq!(a.qf_target[0].params, b.qf_target[0].params);
    assert_eq!(a.qf_target[1].params, b.qf_target[1].params);
    assert_eq!(a.log_temperature.to_bits(), b.log_temperature.to_bits());
    assert_eq!(a.updates, b.updates);
    assert_eq!(curve_bits(&reference.records), curve_bits(&resumed.records));

    // Another run's checkpoint is refused, naming the file.
    let other = Checkpointing {
        fingerprint: "another-run".into(),
        ..ck.clone()
    };
    let mut env = IsacEnv::new(p).unwrap();
    let e = train_sac(&mut env, cfg, steps, 3, &mut |_| {}, Some(&other), None)
        .unwrap_err()
        .to_string();
    assert!(
        e.contains("different run") && e.contains("ck.safetensors"),
        "{e}"
    );
    std::fs::remove_dir_all(&dir).unwrap();
}

#[test]
fn a2c_stopped_and_resumed_equals_uninterrupted() {
    let dir = tmpdir("a2c");
    let p = SystemParams {
        n_slots: 20,
        ..SystemParams::default()
    };
    let cfg = A2cConfig {
        hidden: vec![16, 16],
        n_envs: 2,
        normalize_obs: true,
        normalize_reward: true,
        validation: Validation {
            every_episodes: 4,
            episodes: 2,
            keep_best: true,
        },
        ..A2cConfig::default()
    };
    let steps = 16 * p.n_slots;
    let env = IsacEnv::new(p.clone()).unwrap();
    let reference = train_a2c(&env, cfg.clone(), steps, 2, &mut |_| {}, None, None).unwrap();

    let path = dir.join("ck.safetensors");
    let stop = Arc::new(AtomicBool::new(false));
    let ck = checkpointing(&path, &stop);
    let flag = stop.clone();
    let err = train_a2c(
        &env,
        cfg.clone(),
        steps,
        2,
        &mut stop_at(&flag, 4),
        Some(&ck),
        None,
    )
    .unwrap_err();
    // Both environments end their episodes together: the stop lands after episode 6.
    assert!(
        matches!(err, Error::Interrupted { episode: 6, .. }),
        "{err}"
    );
    stop.store(false, Ordering::Relaxed);
    let env = IsacEnv::new(p).unwrap();
    let resumed = train_a2c(&env, cfg, steps, 2, &mut |_| {}, Some(&ck), None).unwrap();
    assert_eq!(resumed.resumed_at, Some(6));
    let (a, b) = (&reference.agent, &resumed.agent);
    assert_eq!(a.actor.params, b.actor.params);
    assert_eq!(a.value.params, b.value.params);
    assert_eq!(a.log_std, b.log_std);
    assert_eq!(a.obs_norm, b.obs_norm);
    assert_eq!(curve_bits(&reference.records), curve_bits(&resumed.records));
    std::fs::remove_dir_all(&dir).unwrap();
}

const TRAIN_ARGS: [&str; 10] = [
    "train",
    "--algo",
    "sac",
    "--episodes",
    "40",
    "--hp",
    "hidden=[64,64]",
    "--progress",
    "never",
    "--checkpoint-every=0",
];

fn wait_for(path: &Path, limit: Duration) {
    let start = Instant::now();
    while !path.exists() {
        assert!(start.elapsed() < limit, "{} never appeared", path.display());
        std::thread::sleep(Duration::from_millis(20));
    }
}

/// R-SAC (set networks on the residual environment, a mix of K): the same protocol.
const RSAC_TRAIN_ARGS: [&str; 14] = [
    "train",
    "--algo",
    "rsac",
    "--episodes",
    "30",
    "--hp",
    "k_users_train=[3, 7]",
    "--hp",
    "actor_burn_in=20",
    "--hp",
    "batch_size=32",
    "--progress",
    "never",
    "--checkpoint-every=0",
];

#[test]
fn cli_train_survives_sigterm_and_sigkill() {
    survives_sigterm_and_sigkill("cli", &TRAIN_ARGS);
}

#[test]
fn cli_rsac_train_survives_sigterm_and_sigkill() {
    survives_sigterm_and_sigkill("cli-rsac", &RSAC_TRAIN_ARGS);
}

fn survives_sigterm_and_sigkill(name: &str, args: &[&str]) {
    let dir = tmpdir(name);
    let reference = dir.join("reference");
    let o = bin()
        .args(args)
        .arg("--out")
        .arg(&reference)
        .output()
        .unwrap();
    assert!(o.status.success(), "{}", String::from_utf8_lossy(&o.stderr));
    assert!(!reference.join("checkpoint.safetensors").exists());
    let want = std::fs::read(reference.join("policy.safetensors")).unwrap();

    for signal in ["TERM", "KILL"] {
        let out = dir.join(signal);
        let child = bin()
            .args(args)
            .arg("--out")
            .arg(&out)
            .stdout(Stdio::piped())
            .stderr(Stdio::piped())
            .spawn()
            .unwrap();
        wait_for(&out.join("checkpoint.safetensors"), Duration::from_secs(60));
        // Past the random warm-up, into the updates.
        std::thread::sleep(Duration::from_millis(400));
        let s = Command::new("kill")
            .arg(format!("-{signal}"))
            .arg(child.id().to_string())
            .status()
            .unwrap();
        assert!(s.success());
        let o = child.wait_with_output().unwrap();
        let stderr = String::from_utf8_lossy(&o.stderr);
        if signal == "TERM" {
            assert_eq!(o.status.code(), Some(75), "{stderr}");
            assert!(stderr.contains("run the same command again"), "{stderr}");
        } else {
            assert_eq!(o.status.code(), None, "SIGKILL ends the process");
        }
        assert!(!out.join("policy.safetensors").exists());
        let o = bin().args(args).arg("--out").arg(&out).output().unwrap();
        let stdout = String::from_utf8_lossy(&o.stdout);
        assert!(o.status.success(), "{}", String::from_utf8_lossy(&o.stderr));
        assert!(stdout.contains("resumed_at_episode="), "{stdout}");
        assert!(
            !stdout.contains("resumed_at_episode=0\n"),
            "resumed from the start: {stdout}"
        );
        let got = std::fs::read(out.join("policy.safetensors")).unwrap();
        assert!(
            got == want,
            "{signal}: resumed policy differs from the uninterrupted one"
        );
        assert!(!out.join("checkpoint.safetensors").exists());
    }
    std::fs::remove_dir_all(&dir).unwrap();
}

const SWEEP: &str = "\
name: resume
base:
  n_slots: 30
schemes: [sac, kf-rand]
profiles:
  resume: {sac_episodes: 60, a2c_episodes: 10, eval_episodes: 5, seeds: 1, hidden: [64, 64]}
";

#[test]
fn a_sweep_stopped_by_sigterm_resumes_to_the_same_tables() {
    let dir = tmpdir("sweep");
    let f = dir.join("resume.yaml");
    std::fs::write(&f, SWEEP).unwrap();
    let run = |results: &Path| {
        let mut c = bin();
        c.arg("sweep")
            .arg(&f)
            .args([
                "--profile",
                "resume",
                "--jobs",
                "1",
                "--progress",
                "never",
                "--checkpoint-every",
                "0",
                "--results",
            ])
            .arg(results);
        c
    };
    let reference = dir.join("reference");
    let o = run(&reference).output().unwrap();
    assert!(o.status.success(), "{}", String::from_utf8_lossy(&o.stderr));

    let results = dir.join("stopped");
    let child = run(&results)
        .stdout(Stdio::piped())
        .stderr(Stdio::piped())
        .spawn()
        .unwrap();
    let runs = results.join("runs");
    let start = Instant::now();
    let checkpoint = loop {
        let found = std::fs::read_dir(&runs).ok().and_then(|d| {
            d.flatten()
                .map(|e| e.path().join("checkpoint.safetensors"))
                .find(|p| p.exists())
        });
        if let Some(p) = found {
            break p;
        }
        assert!(start.elapsed() < Duration::from_secs(60), "no checkpoint");
        std::thread::sleep(Duration::from_millis(20));
    };
    std::thread::sleep(Duration::from_millis(300));
    Command::new("kill")
        .arg("-TERM")
        .arg(child.id().to_string())
        .status()
        .unwrap();
    let o = child.wait_with_output().unwrap();
    let stdout = String::from_utf8_lossy(&o.stdout);
    assert_eq!(
        o.status.code(),
        Some(75),
        "{stdout}{}",
        String::from_utf8_lossy(&o.stderr)
    );
    assert!(
        stdout.contains("interrupted=") && !stdout.contains("interrupted=0"),
        "{stdout}"
    );
    assert!(checkpoint.exists(), "the stop left no checkpoint");
    assert!(
        !results.join("resume.parquet").exists(),
        "an interrupted sweep merged a partial table"
    );
    assert!(
        std::fs::read_dir(results.join("claims"))
            .map(|d| d.count())
            .unwrap_or(0)
            == 0,
        "claims left behind"
    );
    let o = run(&results).output().unwrap();
    assert!(o.status.success(), "{}", String::from_utf8_lossy(&o.stderr));
    assert!(!checkpoint.exists());
    for table in ["resume.parquet", "resume_curves.parquet"] {
        let (a, b) = (
            std::fs::read(reference.join(table)).unwrap(),
            std::fs::read(results.join(table)).unwrap(),
        );
        assert!(a == b, "{table} differs after the resume");
    }
    std::fs::remove_dir_all(&dir).unwrap();
}
