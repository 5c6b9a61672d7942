//! Golden episodes: the first slots of fixed episodes at three parameter points (the paper's
//! model, twelve users, and every kind of model uncertainty at once), for every scheme the simulator holds
//! (the baselines and the bound), digested bit for bit — each slot's decision and what the
//! slot realised (SINRs, radar SNR, sensing, every AoI). The digests are committed with the
//! model epoch they belong to (`uav_isac_sim::MODEL_EPOCH`) and each scheme's own epoch (1,
//! the bound's `bound::EPOCH`); a change to the physics or to a planner changes them, and then
//! an epoch must change too (the test's message says how to bless).

use uav_isac_sim::baselines::{
    kf_follow::KfFollow, kf_greedy::KfGreedy, kf_lookahead::KfLookahead, kf_rand::KfRand,
    kf_robust::KfRobust, kf_search::KfSearch, sags::Sags, Policy,
};
use uav_isac_sim::bound::tether::episode_bound_tethered;
use uav_isac_sim::bound::{episode_bound, Budget, EPOCH as BOUND_EPOCH};
use uav_isac_sim::env::IsacEnv;
use uav_isac_sim::episode::Digest;
use uav_isac_sim::params::SystemParams;
use uav_isac_sim::MODEL_EPOCH;

const GOLDEN: &str = concat!(env!("CARGO_MANIFEST_DIR"), "/tests/golden/episodes.tsv");
const SEEDS: [u64; 2] = [100, 101];

fn points() -> Vec<(&'static str, SystemParams)> {
    vec![
        (
            "paper",
            SystemParams {
                n_slots: 12,
                ..SystemParams::default()
            },
        ),
        // Where the bound's geometric capacity binds.
        (
            "crowded",
            SystemParams {
                k_users: 12,
                n_slots: 12,
                ..SystemParams::default()
            },
        ),
        (
            "uncertain",
            SystemParams {
                k_users: 4,
                n_slots: 12,
                target_accel_std_mps2: 1.0,
                rician_k_db: Some(3.0),
                rcs_swerling: 1,
                ..SystemParams::default()
            },
        ),
    ]
}

/// Makes a fresh policy.
type Make = Box<dyn Fn() -> Box<dyn Policy>>;

fn policies() -> Vec<(&'static str, Make)> {
    vec![
        ("sags", Box::new(|| Box::new(Sags))),
        ("kf-rand", Box::new(|| Box::new(KfRand::default()))),
        ("kf-follow", Box::new(|| Box::new(KfFollow))),
        ("kf-greedy", Box::new(|| Box::new(KfGreedy::default()))),
        (
            "kf-lookahead",
            Box::new(|| Box::new(KfLookahead::default())),
        ),
        ("kf-robust", Box::new(|| Box::new(KfRobust::default()))),
        ("kf-search", Box::new(|| Box::new(KfSearch::default()))),
    ]
}

/// (scheme, point, the scheme's epoch, digest) for every scheme and point.
fn digests() -> Vec<(String, String, u32, u64)> {
    let mut out = Vec::new();
    for (point, params) in points() {
        let mut env = IsacEnv::new(params).unwrap();
        for (scheme, make) in policies() {
            let mut d = Digest::default();
            for seed in SEEDS {
                d.episode(&mut env, make().as_mut(), seed).unwrap();
            }
            out.push((scheme.to_string(), point.to_string(), 1, d.0));
        }
        let mut d = Digest::default();
        for seed in SEEDS {
            // Both layers: the untethered capacities and the tethered bound on them.
            let (_, capacity) = episode_bound(&mut env, seed, &Budget::default());
            capacity.iter().for_each(|&c| d.word(c as u64));
            let (aoi, tethered, finished) =
                episode_bound_tethered(&mut env, seed, &Budget::default());
            d.f(aoi);
            tethered.iter().for_each(|&c| d.word(c as u64));
            d.word(finished as u64);
        }
        out.push(("bound".to_string(), point.to_string(), BOUND_EPOCH, d.0));
    }
    out
}

fn render(rows: &[(String, String, u32, u64)]) -> String {
    let mut s = format!("# model epoch {MODEL_EPOCH}\nscheme\tpoint\tepoch\tdigest\n");
    for (scheme, point, epoch, d) in rows {
        s.push_str(&format!("{scheme}\t{point}\t{epoch}\t{d:016x}\n"));
    }
    s
}

/// The epoch column of a rendered row.
fn epoch_of(row: &str) -> Option<&str> {
    row.split('\t').nth(2)
}

#[test]
fn golden_episodes_are_unchanged_within_a_model_epoch() {
    let now = render(&digests());
    if std::env::var_os("UAV_ISAC_BLESS_GOLDEN").is_some() {
        std::fs::write(GOLDEN, &now).unwrap();
        return;
    }
    let committed = std::fs::read_to_string(GOLDEN).expect("the committed golden episodes");
    let epoch = committed
        .lines()
        .next()
        .and_then(|l| l.strip_prefix("# model epoch "))
        .and_then(|e| e.parse::<u32>().ok())
        .expect("the golden file's first line names its model epoch");
    assert_eq!(
        epoch, MODEL_EPOCH,
        "MODEL_EPOCH is {MODEL_EPOCH} but the golden episodes are of epoch {epoch}: bless them \
         (UAV_ISAC_BLESS_GOLDEN=1 cargo test -p uav-isac-sim --test sim golden)"
    );
    assert_eq!(
        now.lines().count(),
        committed.lines().count(),
        "the golden file's rows are not this build's schemes and points: bless it \
         (UAV_ISAC_BLESS_GOLDEN=1 cargo test -p uav-isac-sim --test sim golden)"
    );
    let rows: Vec<(&str, &str)> = now.lines().zip(committed.lines()).skip(2).collect();
    let new_epoch: Vec<&str> = rows
        .iter()
        .filter(|(a, b)| epoch_of(a) != epoch_of(b))
        .map(|(a, _)| *a)
        .collect();
    assert!(
        new_epoch.is_empty(),
        "a scheme's epoch changed: bless the golden file \
         (UAV_ISAC_BLESS_GOLDEN=1 cargo test -p uav-isac-sim --test sim golden): {new_epoch:?}"
    );
    let changed: Vec<&str> = rows
        .iter()
        .filter(|(a, b)| a != b)
        .map(|(a, _)| *a)
        .collect();
    assert!(
        changed.is_empty(),
        "what these schemes decide or realise changed while their epochs (MODEL_EPOCH \
         {MODEL_EPOCH}, the scheme's own) did not (bump one, with a CHANGELOG line, and bless \
         the golden file): {changed:?}"
    );
}
