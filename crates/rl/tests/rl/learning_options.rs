//! The options that speed up learning (docs/MODEL.md, "Learning-speed options"): n-step
//! targets against hand-computed returns, periodic validation and best-policy selection,
//! and that Algorithm 1's configuration serialises as before (job ids unchanged).

use rand::SeedableRng;
use uav_isac_rl::agents::a2c::A2cConfig;
use uav_isac_rl::agents::policy::LearnedPolicy;
use uav_isac_rl::agents::replay::{Batch, NStep, ReplayBuffer};
use uav_isac_rl::agents::sac::SacConfig;
use uav_isac_rl::agents::train::{evaluate_returns, train_a2c, train_sac, EpisodeRecord};
use uav_isac_rl::agents::validation::{Validation, VALIDATION_SEED_BASE};
use uav_isac_rl::agents::Algo;
use uav_isac_sim::env::IsacEnv;
use uav_isac_sim::stats::mean;
use uav_isac_sim::SystemParams;

/// Pushes a 5-step episode (observation i = [i], reward i + 1) through an n-step window and
/// returns every stored transition (obs, reward, next_obs, done, discount), in order.
fn transitions(n: usize, gamma: f64, terminated: bool) -> Vec<(f32, f32, f32, f32, f32)> {
    let mut buffer = ReplayBuffer::new(16, 1, 1);
    let mut w = NStep::new(n, gamma);
    for i in 0..5 {
        let last = i == 4;
        w.push(
            &mut buffer,
            &[i as f32],
            &[0.0],
            (i + 1) as f64,
            &[(i + 1) as f32],
            terminated && last,
            last,
        );
    }
    assert_eq!(w.pending(), 0, "the episode end flushes the window");
    assert_eq!(buffer.len(), 5, "every step starts one transition");
    // Read the ring back in order by sampling every index: with capacity 16 and 5 rows, a
    // batch of uniform draws covers them; sort by observation.
    let mut batch = Batch::new(256, 1, 1);
    let mut rng = rand_chacha::ChaCha8Rng::seed_from_u64(1);
    buffer.sample(&mut rng, &mut batch);
    let mut rows: Vec<(f32, f32, f32, f32, f32)> = (0..256)
        .map(|b| {
            (
                batch.obs[b],
                batch.reward[b],
                batch.next_obs[b],
                batch.done[b],
                batch.discount[b],
            )
        })
        .collect();
    rows.sort_by(|a, b| a.0.total_cmp(&b.0));
    rows.dedup_by(|a, b| a.0 == b.0);
    assert_eq!(rows.len(), 5);
    rows
}

#[test]
fn n_step_transitions_match_hand_computed_returns() {
    // γ = 0.5, rewards 1..5, n = 3, terminated after step 4:
    // t0: 1 + 0.5·2 + 0.25·3 = 2.75, bootstraps from s3 with γ³ = 0.125
    // t1: 2 + 0.5·3 + 0.25·4 = 4.5,  from s4
    // t2: 3 + 0.5·4 + 0.25·5 = 6.25, from s5 (terminal)
    // t3: 4 + 0.5·5 = 6.5, γ² = 0.25; t4: 5, γ = 0.5 (both terminal)
    let r = transitions(3, 0.5, true);
    let want = [
        (0.0, 2.75, 3.0, 0.0, 0.125),
        (1.0, 4.5, 4.0, 0.0, 0.125),
        (2.0, 6.25, 5.0, 1.0, 0.125),
        (3.0, 6.5, 5.0, 1.0, 0.25),
        (4.0, 5.0, 5.0, 1.0, 0.5),
    ];
    assert_eq!(r, want);
    // A truncated episode flushes the same way but never marks a terminal.
    let r = transitions(3, 0.5, false);
    assert!(r.iter().all(|t| t.3 == 0.0), "{r:?}");
    // n = 1 is the one-step transition with discount γ.
    let r = transitions(1, 0.9, true);
    for (i, t) in r.iter().enumerate() {
        assert_eq!(
            *t,
            (
                i as f32,
                (i + 1) as f32,
                (i + 1) as f32,
                (i == 4) as u8 as f32,
                0.9
            )
        );
    }
}

fn small_sac() -> SacConfig {
    SacConfig {
        hidden: vec![16, 16],
        batch_size: 32,
        learning_starts: 60,
        ..SacConfig::paper()
    }
}

#[test]
fn validation_records_scores_and_keep_best_returns_the_best_actor() {
    let p = SystemParams::default();
    let v = Validation {
        every_episodes: 2,
        episodes: 3,
        keep_best: true,
    };
    let cfg = SacConfig {
        validation: v.clone(),
        ..small_sac()
    };
    let mut env = IsacEnv::new(p.clone()).unwrap();
    let t = train_sac(&mut env, cfg, 7 * p.n_slots, 1, &mut |_| {}, None, None).unwrap();
    let scored: Vec<&EpisodeRecord> = t
        .records
        .iter()
        .filter(|r| !r.eval_return.is_nan())
        .collect();
    // After episodes 2, 4, 6 and the last one (7).
    let at: Vec<usize> = scored.iter().map(|r| r.episode + 1).collect();
    assert_eq!(at, vec![2, 4, 6, 7]);
    assert!(t.records.windows(2).all(|w| w[0].cpu_s <= w[1].cpu_s));
    let best = scored
        .iter()
        .map(|r| r.eval_return)
        .fold(f64::NEG_INFINITY, f64::max);
    // The returned actor scores exactly the best validation return on the same episodes.
    let mut policy = LearnedPolicy::new(Algo::SAC, t.agent.actor.clone(), t.agent.act_dim);
    let mut venv = IsacEnv::new(p.clone()).unwrap();
    let again = mean(
        &evaluate_returns(&mut venv, v.episodes, VALIDATION_SEED_BASE, |o, a| {
            policy.act(o, a)
        })
        .unwrap(),
    );
    assert_eq!(again.to_bits(), best.to_bits());

    // Without keep_best the last actor is returned, and validation does not change training.
    let plain = |validation: Validation| {
        let cfg = SacConfig {
            validation,
            ..small_sac()
        };
        let mut env = IsacEnv::new(p.clone()).unwrap();
        train_sac(&mut env, cfg, 5 * p.n_slots, 1, &mut |_| {}, None, None).unwrap()
    };
    let (a, b) = (
        plain(Validation::OFF),
        plain(Validation {
            keep_best: false,
            ..v.clone()
        }),
    );
    assert_eq!(a.agent.actor.params, b.agent.actor.params);
    assert!(a.records.iter().all(|r| r.eval_return.is_nan()));

    // A2C validates at rollout boundaries once another block of episodes has finished.
    let a2c = A2cConfig {
        hidden: vec![8, 8],
        n_envs: 2,
        validation: Validation {
            every_episodes: 4,
            episodes: 2,
            keep_best: true,
        },
        ..A2cConfig::default()
    };
    let env = IsacEnv::new(p.clone()).unwrap();
    let t = train_a2c(&env, a2c, 10 * p.n_slots, 0, &mut |_| {}, None, None).unwrap();
    let n = t.records.iter().filter(|r| !r.eval_return.is_nan()).count();
    assert_eq!(n, 3, "after 4, 8 and the last (10) episodes");
}

#[test]
fn probe_sees_each_validation_point_and_can_end_the_run() {
    let p = SystemParams::default();
    let cfg = SacConfig {
        validation: Validation {
            every_episodes: 1,
            episodes: 1,
            keep_best: false,
        },
        ..small_sac()
    };
    let mut env = IsacEnv::new(p.clone()).unwrap();
    let mut seen = Vec::new();
    let mut probe = |r: &EpisodeRecord, _: &mut LearnedPolicy| {
        seen.push(r.episode);
        Ok(r.episode == 2)
    };
    let t = train_sac(
        &mut env,
        cfg,
        10 * p.n_slots,
        0,
        &mut |_| {},
        None,
        Some(&mut probe),
    )
    .unwrap();
    assert_eq!(seen, vec![0, 1, 2]);
    assert_eq!(
        t.records.len(),
        3,
        "the probe ended the run after episode 3"
    );
}

#[test]
fn options_are_validated_with_their_names() {
    let bad = [
        (
            SacConfig {
                n_step: 0,
                ..SacConfig::default()
            },
            "sac.n_step",
        ),
        (
            SacConfig {
                reward_scale: 0.0,
                ..SacConfig::default()
            },
            "sac.reward_scale",
        ),
        (
            SacConfig {
                validation: Validation {
                    every_episodes: 0,
                    episodes: 5,
                    keep_best: true,
                },
                ..SacConfig::default()
            },
            "sac.validation.keep_best",
        ),
        (
            SacConfig {
                validation: Validation {
                    every_episodes: 5,
                    episodes: 0,
                    keep_best: false,
                },
                ..SacConfig::default()
            },
            "sac.validation.episodes",
        ),
    ];
    for (cfg, name) in bad {
        let e = cfg.validate().unwrap_err().to_string();
        assert!(e.contains(name), "{e}");
    }
}

#[test]
fn algorithm_1_serialises_without_the_new_options() {
    let yaml = uav_isac_sim::yaml::to_string(&SacConfig::paper());
    for key in ["n_step", "reward_scale", "validation"] {
        assert!(!yaml.contains(key), "{key} in {yaml}");
    }
    // The defaults are not Algorithm 1, and say so in their serialised form.
    let yaml = uav_isac_sim::yaml::to_string(&SacConfig::default());
    assert_ne!(SacConfig::default(), SacConfig::paper());
    assert!(yaml.contains("validation"), "{yaml}");
}

#[test]
fn shipped_paper_configuration_is_algorithm_1() {
    let path =
        std::path::Path::new(env!("CARGO_MANIFEST_DIR")).join("../../configs/sac_paper.yaml");
    let cfg: SacConfig = uav_isac_sim::yaml::parse_file(&path).unwrap();
    assert_eq!(cfg, SacConfig::paper());
}

#[test]
fn a2c_learning_rate_annealing_is_deterministic_and_changes_the_run() {
    let p = SystemParams::default();
    let env = IsacEnv::new(p.clone()).unwrap();
    let run = |lr_anneal: bool| {
        let cfg = A2cConfig {
            hidden: vec![8, 8],
            n_envs: 2,
            lr_anneal,
            ..A2cConfig::default()
        };
        train_a2c(&env, cfg, 6 * p.n_slots, 3, &mut |_| {}, None, None)
            .unwrap()
            .agent
    };
    let (a, b, c) = (run(true), run(true), run(false));
    assert_eq!(a.actor.params, b.actor.params);
    assert_ne!(a.actor.params, c.actor.params);
    // Off in Stable-Baselines3's recipe, and then left out of the serialised form (its job
    // ids unchanged); on in the defaults.
    let yaml = uav_isac_sim::yaml::to_string(&A2cConfig::sb3());
    assert!(
        !yaml.contains("lr_anneal") && !yaml.contains("validation"),
        "{yaml}"
    );
    assert!(A2cConfig::default().lr_anneal && A2cConfig::default().validation.keep_best);
}
