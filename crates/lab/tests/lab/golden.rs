//! Golden trainings: each registered learner trained from seed 0 for eight short episodes at
//! two points (the paper's model, and every kind of model uncertainty at once) with small
//! networks, digested bit for bit: every parameter of the actor it returns, and what that
//! actor decides and realises on two evaluation episodes. The digests are committed
//! (`tests/golden/learners.tsv`) with the model epoch and each learner's scheme epoch; a
//! change to a learner's arithmetic (an update, the replay, the network, the kernels' order of
//! sums) changes them, and then its epoch must change too. The f32 kernels are pinned to
//! x86-64-v3, the level the committed records train at, so an AVX-512 CPU computes the same
//! bits; a CPU without AVX2 and FMA cannot, and the test says so and passes without checking.

use uav_isac_lab::schemes::{Scheme, REGISTRY};
use uav_isac_rl::agents::a2c::A2cConfig;
use uav_isac_rl::agents::policy::Network;
use uav_isac_rl::agents::rsac::RsacConfig;
use uav_isac_rl::agents::run::{run_config, train};
use uav_isac_rl::agents::sac::SacConfig;
use uav_isac_rl::agents::validation::Validation;
use uav_isac_rl::agents::AlgoConfig;
use uav_isac_sim::env::IsacEnv;
use uav_isac_sim::episode::Digest;
use uav_isac_sim::{SystemParams, MODEL_EPOCH};

const GOLDEN: &str = concat!(env!("CARGO_MANIFEST_DIR"), "/tests/golden/learners.tsv");
const BLESS: &str =
    "UAV_ISAC_BLESS_GOLDEN=1 cargo test --release -p uav-isac-lab --test lab golden";

fn points() -> [(&'static str, SystemParams); 2] {
    let short = SystemParams {
        k_users: 4,
        n_slots: 12,
        ..SystemParams::default()
    };
    [
        ("paper", short.clone()),
        (
            "uncertain",
            SystemParams {
                target_accel_std_mps2: 1.0,
                rician_k_db: Some(3.0),
                rcs_swerling: 1,
                ..short
            },
        ),
    ]
}

/// A small configuration of learner `name`: SAC's updates from the third episode (R-SAC's from
/// the first, as it always starts), a validation
/// every four episodes (keep-best on), networks of a few dozen units.
fn config(name: &str) -> AlgoConfig {
    let validation = Validation {
        every_episodes: 4,
        episodes: 2,
        keep_best: true,
    };
    let sac = SacConfig {
        hidden: vec![24, 24],
        batch_size: 16,
        learning_starts: 24,
        validation: validation.clone(),
        ..SacConfig::default()
    };
    match name {
        "sac" => AlgoConfig::new(sac),
        "a2c" => AlgoConfig::new(A2cConfig {
            hidden: vec![16, 16],
            n_envs: 2,
            validation,
            ..A2cConfig::default()
        }),
        "rsac" => {
            let d = RsacConfig::default();
            AlgoConfig::new(RsacConfig {
                sac: SacConfig {
                    hidden: sac.hidden,
                    batch_size: sac.batch_size,
                    validation: sac.validation,
                    ..d.sac
                },
                embed: 8,
                ..d
            })
        }
        other => panic!("learner `{other}` has no golden configuration here: add one"),
    }
}

/// (learner, point, its scheme epoch, digest) for every registered learner and point.
fn digests() -> Vec<(String, String, u32, u64)> {
    let mut out = Vec::new();
    for (point, params) in points() {
        let mut env = IsacEnv::new(params.clone()).unwrap();
        for def in REGISTRY.iter().filter(|d| Scheme::of(d).is_learned()) {
            let scheme = Scheme::of(def);
            let cfg = run_config(config(scheme.name()), params.clone(), 8, 0).unwrap();
            let outcome = train(&cfg, &mut |_| {}, None, None).unwrap();
            let mut policy = outcome.agent.policy();
            let mut d = Digest::default();
            let actor = match &policy.actor {
                Network::Mlp(m) => &m.params,
                Network::Set(n) => &n.params,
            };
            actor.iter().for_each(|&w| d.word(w.to_bits() as u64));
            for seed in [100, 101] {
                d.episode(&mut env, &mut policy, seed).unwrap();
            }
            out.push((scheme.name().into(), point.into(), scheme.epoch(), d.0));
        }
    }
    out
}

fn render(rows: &[(String, String, u32, u64)]) -> String {
    let mut s = format!("# model epoch {MODEL_EPOCH}\nlearner\tpoint\tepoch\tdigest\n");
    for (learner, point, epoch, d) in rows {
        s.push_str(&format!("{learner}\t{point}\t{epoch}\t{d:016x}\n"));
    }
    s
}

#[test]
fn golden_trainings_are_unchanged_within_their_epochs() {
    if let Err(why) = uav_isac_rl::nn::linalg::set_f32_kernel_level("x86-64-v3") {
        eprintln!("golden trainings not checked: {why}");
        return;
    }
    let now = render(&digests());
    if std::env::var_os("UAV_ISAC_BLESS_GOLDEN").is_some() {
        std::fs::write(GOLDEN, &now).unwrap();
        return;
    }
    let committed = std::fs::read_to_string(GOLDEN)
        .unwrap_or_else(|e| panic!("{GOLDEN}: {e} (write it with {BLESS})"));
    let first = committed.lines().next().unwrap_or_default();
    assert_eq!(
        first,
        format!("# model epoch {MODEL_EPOCH}"),
        "{GOLDEN} is of another model epoch, or corrupt: bless it ({BLESS})"
    );
    let (now_rows, old_rows): (Vec<&str>, Vec<&str>) = (
        now.lines().skip(2).collect(),
        committed.lines().skip(2).collect(),
    );
    let key = |r: &str| r.split('\t').take(3).collect::<Vec<_>>().join("\t");
    let unmatched: Vec<&str> = now_rows
        .iter()
        .filter(|r| !old_rows.iter().any(|o| key(o) == key(r)))
        .copied()
        .collect();
    assert!(
        unmatched.is_empty() && now_rows.len() == old_rows.len(),
        "the golden file's rows are not this build's learners, points and epochs (a learner \
         added, or its epoch bumped): bless it ({BLESS}): {unmatched:?}"
    );
    let changed: Vec<&str> = now_rows
        .iter()
        .filter(|r| !old_rows.contains(r))
        .copied()
        .collect();
    assert!(
        changed.is_empty(),
        "what these learners train changed while their epochs did not (bump the scheme's \
         epoch, with a CHANGELOG line, and bless: {BLESS}): {changed:?}"
    );
}
