//! The agents learn, are deterministic, and stop on non-finite numbers.

use uav_isac::agents::a2c::A2cConfig;
use uav_isac::agents::policy::LearnedPolicy;
use uav_isac::agents::run::run_config;
use uav_isac::agents::sac::SacConfig;
use uav_isac::agents::train::{evaluate_returns, train_a2c, train_sac};
use uav_isac::agents::AlgoConfig;
use uav_isac::env::pendulum::Pendulum;
use uav_isac::env::{Env, StepOutcome};
use uav_isac::nn::Precision;
use uav_isac::runs::{train_to_dir, CheckpointOptions};
use uav_isac::stats::mean;
use uav_isac::SystemParams;

const EVAL_SEED: u64 = 1_000_000_000;

fn random_policy_return() -> f64 {
    // Uniform-random torques on the same evaluation episodes.
    use rand::{Rng, SeedableRng};
    let mut rng = rand_chacha::ChaCha8Rng::seed_from_u64(9);
    let mut env = Pendulum::default();
    mean(
        &evaluate_returns(&mut env, 10, EVAL_SEED, |_, a| {
            a[0] = rng.random_range(-1.0..=1.0)
        })
        .unwrap(),
    )
}

#[test]
fn sac_learns_pendulum_quickly() {
    sac_learns_pendulum(Precision::F32);
}

#[test]
fn sac_learns_pendulum_quickly_in_bf16() {
    if let Err(why) = Precision::Bf16.check() {
        eprintln!("skipped: {why}");
        return;
    }
    sac_learns_pendulum(Precision::Bf16);
}

fn sac_learns_pendulum(precision: Precision) {
    // Shortened validation: [64, 64], lr 1e-3 (rl-zoo's Pendulum setting), 8000 steps.
    let cfg = SacConfig {
        hidden: vec![64, 64],
        lr_actor: 1e-3,
        lr_critic: 1e-3,
        lr_temperature: 1e-3,
        precision,
        ..SacConfig::default()
    };
    let mut env = Pendulum::default();
    let t = train_sac(&mut env, cfg, 8000, 0, &mut |_| {}, None, None).unwrap();
    let (mut agent, records) = (t.agent, t.records);
    assert_eq!(records.len(), 40);
    let trained =
        mean(&evaluate_returns(&mut env, 10, EVAL_SEED, |o, a| agent.act(o, true, a)).unwrap());
    let random = random_policy_return();
    eprintln!("SAC [64,64] {precision} 8k steps: {trained:.1}; random: {random:.1}");
    assert!(random < -900.0, "random policy scored {random}");
    assert!(
        trained > -400.0,
        "SAC ({precision}) did not learn: mean return {trained} (random {random})"
    );
}

#[test]
fn same_seed_gives_bit_identical_training() {
    let p = SystemParams::default();
    let cfg = SacConfig {
        hidden: vec![32, 32],
        batch_size: 32,
        learning_starts: 60,
        ..SacConfig::default()
    };
    let run = || {
        let mut env = uav_isac::env::IsacEnv::new(p.clone()).unwrap();
        let t = train_sac(&mut env, cfg.clone(), 240, 5, &mut |_| {}, None, None).unwrap();
        (t.agent, t.records)
    };
    let ((a, ra), (b, rb)) = (run(), run());
    assert_eq!(a.actor.params, b.actor.params);
    assert_eq!(a.qf[0].params, b.qf[0].params);
    let strip = |r: &[uav_isac::agents::train::EpisodeRecord]| {
        r.iter()
            .map(|x| {
                (
                    x.episode_return.to_bits(),
                    x.updates_mean.critic_loss.to_bits(),
                    x.updates_mean.entropy.to_bits(),
                )
            })
            .collect::<Vec<_>>()
    };
    assert_eq!(strip(&ra), strip(&rb));
    let c = {
        let mut env = uav_isac::env::IsacEnv::new(p.clone()).unwrap();
        train_sac(&mut env, cfg.clone(), 240, 6, &mut |_| {}, None, None)
            .unwrap()
            .agent
    };
    assert_ne!(a.actor.params, c.actor.params);

    let a2c = A2cConfig {
        n_envs: 2,
        ..A2cConfig::default()
    };
    let env = uav_isac::env::IsacEnv::new(p.clone()).unwrap();
    let x = train_a2c(&env, a2c.clone(), 300, 1, &mut |_| {}, None, None)
        .unwrap()
        .agent;
    let y = train_a2c(&env, a2c, 300, 1, &mut |_| {}, None, None)
        .unwrap()
        .agent;
    assert_eq!(x.actor.params, y.actor.params);
    assert_eq!(x.log_std, y.log_std);
}

/// Pendulum whose reward turns NaN at a given step.
#[derive(Clone, Default)]
struct PoisonedPendulum {
    inner: Pendulum,
    steps: usize,
    poison_at: usize,
}

impl Env for PoisonedPendulum {
    fn obs_dim(&self) -> usize {
        3
    }
    fn act_dim(&self) -> usize {
        1
    }
    fn reset(&mut self, seed: u64, obs: &mut [f32]) {
        self.inner.reset(seed, obs)
    }
    fn step(&mut self, action: &[f32], obs: &mut [f32]) -> uav_isac::error::SimResult<StepOutcome> {
        self.steps += 1;
        let mut out = self.inner.step(action, obs)?;
        if self.steps >= self.poison_at {
            out.reward = f64::NAN;
        }
        Ok(out)
    }
}

#[test]
fn nan_in_training_stops_with_step_and_quantity() {
    let cfg = SacConfig {
        hidden: vec![16],
        batch_size: 8,
        learning_starts: 10,
        ..SacConfig::default()
    };
    let mut env = PoisonedPendulum {
        poison_at: 50,
        ..Default::default()
    };
    let err = train_sac(&mut env, cfg, 500, 0, &mut |_| {}, None, None)
        .unwrap_err()
        .to_string();
    assert!(
        err.contains("critic loss") && err.contains("environment step"),
        "{err}"
    );
    let env = PoisonedPendulum {
        poison_at: 30,
        ..Default::default()
    };
    let a2c = A2cConfig {
        hidden: vec![16],
        n_envs: 1,
        ..A2cConfig::default()
    };
    let err = train_a2c(&env, a2c, 500, 0, &mut |_| {}, None, None)
        .unwrap_err()
        .to_string();
    assert!(
        err.contains("value loss") || err.contains("policy loss"),
        "{err}"
    );
}

#[test]
fn run_directory_round_trip() {
    let dir = std::env::temp_dir().join(format!("uav-isac-run-{}", std::process::id()));
    let _ = std::fs::remove_dir_all(&dir);
    let sac = SacConfig {
        hidden: vec![32, 32],
        batch_size: 32,
        learning_starts: 60,
        ..SacConfig::default()
    };
    let cfg = run_config(AlgoConfig::new(sac), SystemParams::default(), 4, 0).unwrap();
    let outcome = train_to_dir(&cfg, &dir, &mut |_| {}, &CheckpointOptions::default()).unwrap();
    let (mut loaded, loaded_cfg) = LearnedPolicy::load(&dir).unwrap();
    assert_eq!(loaded_cfg, cfg);
    let mut fresh = outcome.agent.policy();
    let obs: Vec<f32> = (0..cfg.obs_dim).map(|i| (i as f32 * 0.37).sin()).collect();
    let (mut a, mut b) = (vec![0.0; cfg.act_dim], vec![0.0; cfg.act_dim]);
    loaded.act(&obs, &mut a);
    fresh.act(&obs, &mut b);
    assert_eq!(a, b, "the saved policy acts differently");
    let curve = uav_isac::results::parquet::read_parquet(&dir.join("curve.parquet")).unwrap();
    assert_eq!(curve.height(), 4);
    // No temporary files are left behind.
    let names: Vec<String> = std::fs::read_dir(&dir)
        .unwrap()
        .map(|e| e.unwrap().file_name().to_string_lossy().into_owned())
        .collect();
    assert!(names.iter().all(|n| !n.contains(".tmp")), "{names:?}");
    assert!(SacConfig {
        batch_size: 0,
        ..SacConfig::default()
    }
    .validate()
    .unwrap_err()
    .to_string()
    .contains("sac.batch_size"));
    assert!(A2cConfig {
        gamma: 1.5,
        ..A2cConfig::default()
    }
    .validate()
    .unwrap_err()
    .to_string()
    .contains("a2c.gamma"));
}

#[test]
fn a2c_with_observation_normalisation_round_trips() {
    let dir = std::env::temp_dir().join(format!("uav-isac-a2c-norm-{}", std::process::id()));
    let _ = std::fs::remove_dir_all(&dir);
    let a2c = A2cConfig {
        hidden: vec![16, 16],
        n_envs: 2,
        normalize_obs: true,
        normalize_reward: true,
        ..A2cConfig::default()
    };
    let cfg = run_config(AlgoConfig::new(a2c), SystemParams::default(), 6, 0).unwrap();
    let outcome = train_to_dir(&cfg, &dir, &mut |_| {}, &CheckpointOptions::default()).unwrap();
    let (mut loaded, _) = LearnedPolicy::load(&dir).unwrap();
    assert!(
        loaded.obs_norm.is_some(),
        "normalisation statistics were not saved"
    );
    let mut fresh = outcome.agent.policy();
    let obs: Vec<f32> = (0..cfg.obs_dim).map(|i| (i as f32 * 0.29).cos()).collect();
    let (mut a, mut b) = (vec![0.0; cfg.act_dim], vec![0.0; cfg.act_dim]);
    loaded.act(&obs, &mut a);
    fresh.act(&obs, &mut b);
    assert_eq!(a, b);
    // Off-by-default options do not appear in the serialised config (job ids stay stable).
    assert!(!uav_isac::yaml::to_string(&A2cConfig::default()).contains("normalize_obs"));
}

/// bf16 training is deterministic too (the tile unit sums in a fixed order), and it is a
/// different computation from f32 (the products really run on the tile unit).
#[test]
fn bf16_training_is_bit_identical_across_runs() {
    if let Err(why) = Precision::Bf16.check() {
        eprintln!("skipped: {why}");
        return;
    }
    let p = SystemParams::default();
    let sac = |precision| {
        let cfg = SacConfig {
            hidden: vec![32, 32],
            batch_size: 32,
            learning_starts: 60,
            precision,
            ..SacConfig::default()
        };
        let mut env = uav_isac::env::IsacEnv::new(p.clone()).unwrap();
        train_sac(&mut env, cfg, 240, 5, &mut |_| {}, None, None)
            .unwrap()
            .agent
    };
    let (a, b) = (sac(Precision::Bf16), sac(Precision::Bf16));
    assert_eq!(a.actor.params, b.actor.params);
    assert_eq!(a.qf[1].params, b.qf[1].params);
    assert_ne!(a.actor.params, sac(Precision::F32).actor.params);

    let env = uav_isac::env::IsacEnv::new(p.clone()).unwrap();
    let a2c = |precision| {
        let cfg = A2cConfig {
            n_envs: 4,
            precision,
            ..A2cConfig::default()
        };
        train_a2c(&env, cfg, 400, 1, &mut |_| {}, None, None)
            .unwrap()
            .agent
    };
    let (x, y) = (a2c(Precision::Bf16), a2c(Precision::Bf16));
    assert_eq!(x.actor.params, y.actor.params);
    assert_ne!(x.actor.params, a2c(Precision::F32).actor.params);
}
