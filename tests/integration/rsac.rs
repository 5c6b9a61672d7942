//! R-SAC: its networks ignore the order and the number of users, its untrained policy is the
//! planner, and a policy trained on a mix of K runs at any K.

use crate::common;

use rand::{Rng, SeedableRng};
use rand_chacha::ChaCha8Rng;
use uav_isac::agents::policy::LearnedPolicy;
use uav_isac::agents::rsac::RsacConfig;
use uav_isac::agents::Algo;
use uav_isac::baselines::kf_greedy::KfGreedy;
use uav_isac::baselines::kf_lookahead::KfLookahead;
use uav_isac::baselines::Policy;
use uav_isac::env::residual::{
    act_dim, obs_dim, ResidualBase, ResidualEnv, GLOBAL_FEATURES, USER_FEATURES,
};
use uav_isac::env::{Decision, Env, IsacEnv};
use uav_isac::nn::{Net, NetCache, SetNet};
use uav_isac::SystemParams;

fn outputs(net: &SetNet, input: &[f32]) -> Vec<f32> {
    let mut cache = Default::default();
    Net::forward(net, input, 1, &mut cache);
    NetCache::output(&cache).to_vec()
}

/// `input` = [globals | k rows | extra | k row extras] with rows and row extras in the order
/// `perm`.
fn permuted(input: &[f32], k: usize, extra: usize, row_extra: usize, perm: &[usize]) -> Vec<f32> {
    let (g, f) = (GLOBAL_FEATURES, USER_FEATURES);
    let mut out = input[..g].to_vec();
    for &r in perm {
        out.extend_from_slice(&input[g + r * f..g + (r + 1) * f]);
    }
    let at = g + k * f;
    out.extend_from_slice(&input[at..at + extra]);
    for &r in perm {
        let at = g + k * f + extra + r * row_extra;
        out.extend_from_slice(&input[at..at + row_extra]);
    }
    out
}

/// The actor's output with its per-user outputs in the order `perm` (2 groups of
/// [3 global | k per-user]).
fn permuted_output(out: &[f32], k: usize, perm: &[usize]) -> Vec<f32> {
    let w = 3 + k;
    let mut p = Vec::new();
    for q in 0..2 {
        p.extend_from_slice(&out[q * w..q * w + 3]);
        for &r in perm {
            p.push(out[q * w + 3 + r]);
        }
    }
    p
}

fn close(a: &[f32], b: &[f32]) -> bool {
    a.len() == b.len()
        && a.iter()
            .zip(b)
            .all(|(x, y)| (x - y).abs() <= 1e-5 * (1.0 + y.abs()))
}

#[test]
fn actor_and_critic_are_equivariant_in_the_users_and_ignore_padding() {
    let cfg = RsacConfig::default();
    let [mut actor, critic, _] = cfg.networks(3);
    // A trained-looking actor: the zero-initialised mean heads would hide a dependence.
    let mut rng = ChaCha8Rng::seed_from_u64(9);
    actor
        .params
        .iter_mut()
        .for_each(|p| *p += rng.random_range(-0.1..0.1));
    let k = 6;
    let mut env = ResidualEnv::new(SystemParams::default(), None).unwrap();
    let mut obs = vec![0.0; env.obs_dim()];
    env.reset(100, &mut obs);
    // A few slots in, so ages and SINRs differ between users.
    for _ in 0..5 {
        let a: Vec<f32> = (0..env.act_dim()).map(|i| 0.3 - 0.1 * i as f32).collect();
        env.step(&a, &mut obs).unwrap();
    }
    let perm = [4, 0, 5, 2, 1, 3];
    let action: Vec<f32> = (0..3 + k).map(|i| 0.9 - 0.2 * i as f32).collect();
    let critic_in = [&obs[..], &action[..]].concat();
    for (net, input, extra, row_extra) in [(&actor, obs.clone(), 0, 0), (&critic, critic_in, 3, 1)]
    {
        let base = outputs(net, &input);
        let got = outputs(net, &permuted(&input, k, extra, row_extra, &perm));
        let want = if extra == 0 {
            permuted_output(&base, k, &perm)
        } else {
            base.clone()
        };
        assert!(
            close(&got, &want),
            "a permutation of the users is not a permutation of the outputs"
        );
        // Two absent rows (presence flag 0, any features) change nothing else.
        let f = USER_FEATURES;
        let mut padded = input[..GLOBAL_FEATURES + k * f].to_vec();
        padded.extend((0..2 * f).map(|i| if i % f == 0 { 0.0 } else { 7.0 }));
        let tail = &input[GLOBAL_FEATURES + k * f..];
        padded.extend_from_slice(&tail[..extra]);
        padded.extend_from_slice(&tail[extra..]);
        padded.extend(std::iter::repeat_n(0.5, 2 * row_extra));
        let out = outputs(net, &padded);
        let unpadded: Vec<f32> = if extra == 0 {
            // The padded rows' outputs are 0; the others are unchanged.
            let w = 3 + k + 2;
            assert!([0, 1]
                .iter()
                .all(|&q| out[q * w + 3 + k] == 0.0 && out[q * w + 4 + k] == 0.0));
            (0..2)
                .flat_map(|q| out[q * w..q * w + 3 + k].to_vec())
                .collect()
        } else {
            out
        };
        assert!(close(&unpadded, &base), "padding changed the output");
        // But a user's features matter.
        let mut changed = input.clone();
        changed[GLOBAL_FEATURES + 2 * f + 7] += 1.0;
        assert!(
            !close(&outputs(net, &changed), &base),
            "the output ignores the users"
        );
    }
}

/// Reordering the users of a layout reorders the R-SAC policy's per-user decisions (the
/// planner's shares it corrects) and changes nothing else.
#[test]
fn reordering_the_users_reorders_the_decision() {
    let [mut actor, _, _] = RsacConfig::default().networks(5);
    let mut rng = ChaCha8Rng::seed_from_u64(2);
    actor
        .params
        .iter_mut()
        .for_each(|p| *p += rng.random_range(-0.05..0.05));
    let users = vec![
        [200.0, 300.0],
        [800.0, 900.0],
        [500.0, 1200.0],
        [1100.0, 400.0],
    ];
    let perm = [2, 0, 3, 1];
    let params = |u: Vec<[f64; 2]>| SystemParams {
        k_users: 4,
        users_m: Some(u),
        ..SystemParams::default()
    };
    let run = |p: SystemParams| {
        let mut env = IsacEnv::new(p).unwrap();
        env.reset_episode(101);
        let mut policy = LearnedPolicy::residual(Algo::RSAC, actor.clone());
        let mut out = Vec::new();
        for _ in 0..8 {
            let mut d = Decision::new(4);
            policy.decide(&env, &mut d);
            env.step_decision(&d).unwrap();
            out.push(d);
        }
        out
    };
    // Equal up to rounding: the pools sum the users in another order.
    let same = |a: f64, b: f64| a == b || (a - b).abs() <= 1e-6 * (1.0 + b.abs());
    let a = run(params(users.clone()));
    let b = run(params(perm.iter().map(|&i| users[i]).collect()));
    let mut moved = false;
    for (x, y) in a.iter().zip(&b) {
        assert!(same(x.dp_m[0], y.dp_m[0]) && same(x.dp_m[1], y.dp_m[1]));
        assert!(same(x.logit_target, y.logit_target));
        for (j, &i) in perm.iter().enumerate() {
            assert!(
                same(x.logits[i], y.logits[j]),
                "{:?} vs {:?}",
                x.logits,
                y.logits
            );
        }
        moved |= x.dp_m != [0.0, 0.0];
    }
    assert!(moved);
}

#[test]
fn the_untrained_policy_is_the_planner_on_recorded_states() {
    for (k, seed) in [(6, 100), (12, 101), (3, 102)] {
        let params = SystemParams {
            k_users: k,
            ..SystemParams::default()
        };
        let mut env = IsacEnv::new(params).unwrap();
        env.reset_episode(seed);
        let [actor, _, _] = RsacConfig::default().networks(seed);
        let mut policy = LearnedPolicy::residual(Algo::RSAC, actor);
        let mut planner = KfGreedy::default();
        let mut slots = 0;
        while !env.done() {
            let (mut mine, mut theirs) = (Decision::new(k), Decision::new(k));
            policy.decide(&env, &mut mine);
            planner.decide(&env, &mut theirs);
            assert_eq!(mine, theirs, "K = {k}, slot {slots}");
            env.step_decision(&theirs).unwrap();
            slots += 1;
        }
        assert_eq!(slots, env.params().n_slots);
    }
}

#[test]
fn on_kf_lookahead_the_untrained_policy_and_the_zero_residual_are_kf_lookahead() {
    for (k, seed) in [(6, 103), (9, 104)] {
        let params = SystemParams {
            k_users: k,
            ..SystemParams::default()
        };
        // The policy on recorded states.
        let mut env = IsacEnv::new(params.clone()).unwrap();
        env.reset_episode(seed);
        let [actor, _, _] = RsacConfig::default().networks(seed);
        let mut policy = LearnedPolicy::residual(Algo::RSAC, actor)
            .correcting(ResidualBase::KfLookahead, Default::default());
        let (mut planner, mut greedy) = (KfLookahead::default(), KfGreedy::default());
        let mut differs_from_greedy = false;
        while !env.done() {
            let (mut mine, mut theirs, mut g) =
                (Decision::new(k), Decision::new(k), Decision::new(k));
            policy.decide(&env, &mut mine);
            planner.decide(&env, &mut theirs);
            greedy.decide(&env, &mut g);
            assert_eq!(mine, theirs, "K = {k}, slot {}", env.slots_done());
            differs_from_greedy |= g != theirs;
            env.step_decision(&theirs).unwrap();
        }
        // Else this test could not tell the two bases apart.
        assert!(
            differs_from_greedy,
            "K = {k}: KF-LOOKAHEAD planned as KF-GREEDY"
        );
        // The residual environment stepped with zero actions, beside KF-LOOKAHEAD.
        let mut residual = ResidualEnv::new(params.clone(), None)
            .unwrap()
            .correcting(ResidualBase::KfLookahead, Default::default());
        let mut reference = IsacEnv::new(params).unwrap();
        let mut obs = vec![0f32; residual.obs_dim()];
        residual.reset(seed, &mut obs);
        reference.reset_episode(seed);
        let zero = vec![0f32; act_dim(k)];
        let mut planner = KfLookahead::default();
        while !reference.done() {
            let mut d = Decision::new(k);
            planner.decide(&reference, &mut d);
            reference.step_decision(&d).unwrap();
            residual.step(&zero, &mut obs).unwrap();
            assert_eq!(residual.isac().aoi(), reference.aoi(), "K = {k}");
            assert_eq!(residual.isac().uav(), reference.uav(), "K = {k}");
        }
    }
}

#[test]
fn the_residual_environment_pads_a_mix_of_k() {
    let mix = uav_isac::env::residual::KMix { lo: 3, hi: 9 };
    let mut env = ResidualEnv::new(SystemParams::default(), Some(mix)).unwrap();
    assert_eq!(env.obs_dim(), obs_dim(9));
    let mut seen = std::collections::BTreeSet::new();
    let mut obs = vec![0.0; env.obs_dim()];
    for seed in 0..40 {
        env.reset(seed, &mut obs);
        let k = env.isac().params().k_users;
        seen.insert(k);
        for r in 0..9 {
            let present = obs[GLOBAL_FEATURES + r * USER_FEATURES];
            assert_eq!(present, if r < k { 1.0 } else { 0.0 }, "K = {k}, row {r}");
        }
    }
    assert_eq!(seen, (3..=9).collect(), "every K of the mix is drawn");
    let bad = SystemParams {
        users_m: Some(vec![[0.0, 0.0]; 6]),
        ..SystemParams::default()
    };
    let e = ResidualEnv::new(bad, Some(mix)).unwrap_err().to_string();
    assert!(e.contains("k_users_train") && e.contains("users_m"), "{e}");
}

/// Train at a mix of K, evaluate at a K never trained on; an MLP scheme refuses another K.
#[test]
fn a_policy_trained_on_a_mix_of_k_evaluates_at_any_k() {
    let dir = std::env::temp_dir().join(format!("uav-isac-anyk-{}", std::process::id()));
    let _ = std::fs::remove_dir_all(&dir);
    let run = dir.join("rsac");
    let o = common::bin()
        .args([
            "train",
            "--algo",
            "rsac",
            "--episodes",
            "3",
            "--progress",
            "never",
        ])
        .args(["--set", "n_slots=10", "--set", "k_users=4"])
        .args(["--hp", "k_users_train=[3, 5]", "--hp", "batch_size=16"])
        // Past the actor's burn-in, and the final policy (not a kept-best untrained one): the
        // policy evaluated below is no longer the planner.
        .args([
            "--hp",
            "actor_burn_in=2",
            "--hp",
            "validation={every_episodes: 0}",
        ])
        .arg("--out")
        .arg(&run)
        .output()
        .unwrap();
    assert!(o.status.success(), "{}", String::from_utf8_lossy(&o.stderr));
    let mut differs = false;
    for k in ["2", "30"] {
        let planner = common::bin()
            .args(["evaluate", "--scheme", "kf-greedy", "--episodes", "2"])
            .args(["--set", &format!("k_users={k}"), "--set", "n_slots=10"])
            .output()
            .unwrap();
        let o = common::bin()
            .args([
                "evaluate",
                "--scheme",
                "rsac",
                "--episodes",
                "2",
                "--policy",
            ])
            .arg(&run)
            .args(["--set", &format!("k_users={k}")])
            .output()
            .unwrap();
        let stdout = String::from_utf8_lossy(&o.stdout);
        assert!(o.status.success(), "{}", String::from_utf8_lossy(&o.stderr));
        assert!(stdout.contains("mean_aoi="), "{stdout}");
        differs |= stdout.lines().last() != String::from_utf8_lossy(&planner.stdout).lines().last();
    }
    assert!(
        differs,
        "the trained residual policy acts exactly as the planner"
    );
    let sac = dir.join("sac");
    let o = common::train_tiny_sac(&sac, 2);
    assert!(o.status.success(), "{}", String::from_utf8_lossy(&o.stderr));
    let o = common::bin()
        .args(["evaluate", "--scheme", "sac", "--episodes", "2", "--policy"])
        .arg(&sac)
        .args(["--set", "k_users=9"])
        .output()
        .unwrap();
    let stderr = String::from_utf8_lossy(&o.stderr);
    assert!(!o.status.success());
    assert!(stderr.contains("trained for k_users = 6"), "{stderr}");
    std::fs::remove_dir_all(&dir).unwrap();
}

/// `train_at`: a scheme that runs at any K trains once for every point; a scheme that runs
/// only at its training K is refused, naming the key and its line, before any job exists.
#[test]
fn a_sweep_trains_rsac_once_for_every_k_and_refuses_it_for_sac() {
    use uav_isac::sweep::{JobKind, SweepFile};
    let text = |scheme: &str| {
        format!(
            "name: t\naxes:\n  k_users: [3, 9, 30]\ntrain_at:\n  k_users: 12\nschemes: [kf-greedy, {scheme}]\n"
        )
    };
    let file = SweepFile::from_str(&text("rsac"), "t.yaml").unwrap();
    let exp = file.expand("smoke", "t.yaml").unwrap();
    let trains: Vec<_> = exp
        .jobs
        .iter()
        .filter(|j| j.spec.kind == JobKind::Train)
        .collect();
    assert_eq!(trains.len(), 1, "one training job for the three points");
    assert_eq!(trains[0].spec.params.k_users, 12);
    let evals: Vec<usize> = exp
        .jobs
        .iter()
        .filter(|j| j.spec.kind == JobKind::Eval && j.spec.scheme == "rsac")
        .map(|j| {
            assert_eq!(j.spec.depends_on.as_deref(), Some(trains[0].id.as_str()));
            j.spec.params.k_users
        })
        .collect();
    assert_eq!(evals, [3, 9, 30]);
    let file = SweepFile::from_str(&text("sac"), "t.yaml").unwrap();
    let e = file.expand("smoke", "t.yaml").unwrap_err().to_string();
    assert!(
        e.contains("t.yaml:5") && e.contains("train_at.k_users"),
        "{e}"
    );
    assert!(e.contains("only rsac trains once for any K"), "{e}");
}

/// R-SAC's configuration embeds SAC's: its file form keeps the R-SAC keys in their order (the
/// job ids), reads back to the same configuration, and a SAC field R-SAC does not expose,
/// set in code, is refused rather than silently left out of the file.
#[test]
fn rsac_config_embeds_sacs_and_refuses_what_its_file_cannot_say() {
    let cfg = RsacConfig::default();
    let text = uav_isac::yaml::to_string(&cfg);
    let keys: Vec<&str> = text
        .lines()
        .filter(|l| !l.starts_with([' ', '-']))
        .filter_map(|l| l.split(':').next())
        .collect();
    assert_eq!(&keys[..4], &["hidden", "embed", "k_users_train", "gamma"]);
    assert_eq!(keys.last(), Some(&"precision"));
    assert!(!keys.contains(&"learning_starts") && !keys.contains(&"n_step"));
    let back: RsacConfig = uav_isac::yaml::parse(&text, "rsac.yaml").unwrap();
    assert_eq!(back, cfg);
    assert_eq!(cfg.sac.learning_starts, 0);
    cfg.validate_values().unwrap();
    let mut hidden = cfg.clone();
    hidden.sac.n_step = 3;
    let err = hidden.validate_values().unwrap_err().to_string();
    assert!(
        err.contains("rsac.sac") && err.contains("n_step 1"),
        "{err}"
    );
    // The planner key is written only when it is not KF-GREEDY (so earlier job ids hold), and
    // read back; an unknown planner is an error naming the valid ones.
    let on_lookahead = RsacConfig {
        planner: ResidualBase::KfLookahead,
        ..cfg.clone()
    };
    let text = uav_isac::yaml::to_string(&on_lookahead);
    assert!(text.ends_with("planner: kf-lookahead\n"), "{text}");
    let back: RsacConfig = uav_isac::yaml::parse(&text, "rsac.yaml").unwrap();
    assert_eq!(back, on_lookahead);
    let bad = text.replace("kf-lookahead", "kf-rand");
    let err = uav_isac::yaml::parse::<RsacConfig>(&bad, "rsac.yaml")
        .unwrap_err()
        .to_string();
    assert!(
        err.contains("rsac.yaml") && err.contains("kf-greedy") && err.contains("kf-lookahead"),
        "{err}"
    );
}
