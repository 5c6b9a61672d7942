//! The AoI lower bound against what policies reach: never above any non-learned scheme on
//! every episode of several parameter points, and on tiny instances never above — and, where
//! its relaxations are tight, equal to — the exact optimum over a discretised action set; and
//! the same for the bound with the radar's tether, which is never below the bound without it.

use uav_isac_sim::baselines::{
    kf_follow::KfFollow, kf_greedy::KfGreedy, kf_lookahead::KfLookahead, kf_rand::KfRand,
    kf_search::KfSearch, sags::Sags, Policy,
};
use uav_isac_sim::bound::tether::{episode_bound_tethered, least_aoi_tethered, tether_radius_m};
use uav_isac_sim::bound::{capacities, episode_bound, evaluate_bound, least_aoi, Budget};
use uav_isac_sim::env::{Decision, IsacEnv};
use uav_isac_sim::episode::{eval_seeds, evaluate};
use uav_isac_sim::params::SystemParams;

fn point(sets: &[&str]) -> SystemParams {
    SystemParams::default().with_overrides(sets).unwrap()
}

type MakePolicy = fn() -> Box<dyn Policy>;

fn baselines() -> Vec<(&'static str, MakePolicy)> {
    vec![
        ("sags", || Box::new(Sags)),
        ("kf-rand", || Box::new(KfRand::default())),
        ("kf-follow", || Box::new(KfFollow)),
        ("kf-greedy", || Box::new(KfGreedy::default())),
        ("kf-lookahead", || Box::new(KfLookahead::default())),
    ]
}

/// The bound is ≥ 1 and ≤ every baseline's AoI on every episode, at the smoke sweep's points
/// and at points where it is above the floor (few antennas, many users, a tight power budget).
#[test]
fn the_bound_is_below_every_baseline_on_every_episode() {
    let points: Vec<(SystemParams, usize)> = vec![
        // The smoke sweep's four points (Γ_th 5, 10 dB × 2×2, 3×3, N = 10).
        (point(&["n_slots=10", "gamma_th_db=5", "mx=2", "my=2"]), 3),
        (point(&["n_slots=10", "gamma_th_db=5", "mx=3", "my=3"]), 3),
        (point(&["n_slots=10", "gamma_th_db=10", "mx=2", "my=2"]), 3),
        (point(&["n_slots=10", "gamma_th_db=10", "mx=3", "my=3"]), 3),
        (point(&["mx=2", "my=2"]), 8),
        (point(&["k_users=30"]), 4),
        (point(&["gamma_th_db=30", "k_users=9"]), 8),
        (point(&["mx=1", "my=1", "k_users=4", "gamma_th_db=0"]), 8),
        // Where only the geometric capacity binds (the paper's array and power).
        (point(&["k_users=12", "n_slots=30"]), 2),
        (point(&["k_users=15", "n_slots=30"]), 2),
    ];
    // The untethered layer: the tethered bound above it has its own test below.
    let untethered = Budget {
        tether: false,
        ..Budget::default()
    };
    let mut above_floor = 0;
    for (params, episodes) in &points {
        let seeds = eval_seeds(*episodes);
        let bound = evaluate_bound(params, &seeds, &untethered).unwrap();
        for b in &bound {
            assert!(b.mean_aoi >= 1.0, "seed {}: bound {}", b.seed, b.mean_aoi);
            above_floor += (b.mean_aoi > 1.0) as usize;
        }
        for (name, make) in baselines() {
            let stats = evaluate(params, &seeds, make).unwrap();
            for (b, s) in bound.iter().zip(&stats) {
                assert!(
                    b.mean_aoi <= s.mean_aoi,
                    "{name} seed {} at {params:?}: bound {} > {}",
                    s.seed,
                    b.mean_aoi,
                    s.mean_aoi
                );
            }
        }
    }
    assert!(
        above_floor >= 20,
        "only {above_floor} episodes above the floor"
    );
}

/// The noise-limited capacity falls with the power budget and the UAV's reach grows it.
#[test]
fn capacities_grow_with_reach_and_fall_with_the_budget() {
    let mut env = IsacEnv::new(point(&["gamma_th_db=35", "k_users=12"])).unwrap();
    env.reset_episode(100);
    let (p, dv) = (env.params().clone(), env.derived().clone());
    let c = capacities(&p, &dv, env.uav(), env.users(), &Budget::default());
    assert!(c.windows(2).all(|w| w[0] <= w[1]), "{c:?}");
    assert!(c[0] < 12, "{c:?}");
    let weak = point(&["gamma_th_db=35", "k_users=12", "p_max_dbm=10"]);
    let cw = capacities(
        &weak,
        &weak.derived(),
        env.uav(),
        env.users(),
        &Budget::default(),
    );
    assert!(
        cw.iter().zip(&c).all(|(a, b)| a <= b) && cw != c,
        "{cw:?} vs {c:?}"
    );
    let still = point(&["gamma_th_db=35", "k_users=12", "uav_speed_max_mps=0"]);
    let cs = capacities(
        &still,
        &still.derived(),
        env.uav(),
        env.users(),
        &Budget::default(),
    );
    assert!(cs.iter().all(|&x| x == cs[0]) && cs[0] == c[0], "{cs:?}");
}

/// The exact optimum of the episode over a discretised action set: every sequence of moves
/// (stay or a full step along ±x, ±y), sensing logits and scheduled sets (equal logits),
/// depth first; a branch stops once even AoI 1 in every remaining slot cannot beat `best`.
fn exhaustive(env: &IsacEnv, actions: &[Decision], best: &mut f64) {
    let (n, done) = (env.params().n_slots as f64, env.slots_done() as f64);
    let sum = env.time_average_aoi() * done;
    if (sum + (n - done)) / n >= *best {
        return;
    }
    if env.done() {
        *best = sum / n;
        return;
    }
    for d in actions {
        let mut e = env.clone();
        e.step_decision(d).unwrap();
        exhaustive(&e, actions, best);
    }
}

fn action_grid(env: &IsacEnv) -> Vec<Decision> {
    let k = env.params().k_users;
    let step = env.derived().uav_step_max_m;
    let moves = [
        [0.0, 0.0],
        [step, 0.0],
        [-step, 0.0],
        [0.0, step],
        [0.0, -step],
    ];
    let mut out = Vec::new();
    for dp in moves {
        for logit_target in [-3.0, 0.0, 3.0] {
            for set in 1..(1u32 << k) {
                let mut d = Decision::new(k);
                d.dp_m = dp;
                d.logit_target = logit_target;
                for (i, l) in d.logits.iter_mut().enumerate() {
                    *l = if set >> i & 1 == 1 {
                        0.0
                    } else {
                        f64::NEG_INFINITY
                    };
                }
                d.tau = 0.0;
                out.push(d);
            }
        }
    }
    out
}

#[test]
fn on_tiny_instances_the_bound_is_the_exact_optimum_where_its_relaxations_are_tight() {
    let users = "users_m=[[380, 350], [350, 390], [320, 330]]";
    // (parameters, whether the derivation says the bound is reached: every slot can sense and
    // c[n] users can decode together at some grid action).
    let cases = [
        (
            vec![
                "k_users=2",
                "n_slots=4",
                "mx=1",
                "my=1",
                "users_m=[[380, 350], [350, 390]]",
            ],
            true,
        ),
        (vec!["k_users=3", "n_slots=3", "mx=4", "my=4", users], true),
        (
            vec![
                "k_users=3",
                "n_slots=3",
                "mx=1",
                "my=1",
                users,
                "gamma_th_db=0",
            ],
            true,
        ),
        (
            vec![
                "k_users=3",
                "n_slots=3",
                "mx=1",
                "my=1",
                users,
                "gamma_th_db=-5",
            ],
            true,
        ),
        (
            vec![
                "k_users=3",
                "n_slots=3",
                "mx=2",
                "my=1",
                users,
                "gamma_th_db=20",
            ],
            false,
        ),
    ];
    for (sets, tight) in cases {
        let params = point(&sets);
        for seed in [100, 101] {
            let mut env = IsacEnv::new(params.clone()).unwrap();
            let (bound, c) = episode_bound(&mut env, seed, &Budget::default());
            env.reset_episode(seed);
            let mut exact = f64::INFINITY;
            exhaustive(&env, &action_grid(&env), &mut exact);
            assert!(
                bound <= exact + 1e-12,
                "{sets:?} seed {seed}: bound {bound} > exact {exact}"
            );
            if tight {
                assert!(
                    (exact - bound).abs() < 1e-12,
                    "{sets:?} seed {seed}: bound {bound}, exact {exact}, c {c:?}"
                );
            }
            assert_eq!(bound, least_aoi(params.k_users, &c));
        }
    }
}

/// The tethered bound is ≥ the bound without the tether and ≤ every baseline's AoI (KF-SEARCH
/// included) on every episode; it is above the untethered bound on some episodes where many
/// users crowd the array; it falls back to the untethered bound where the tether is not
/// certain (Swerling I, Rician channels).
#[test]
fn the_tethered_bound_lies_between_the_bound_and_every_baseline() {
    let points: Vec<(SystemParams, usize)> = vec![
        (point(&["n_slots=30"]), 2),
        (point(&["k_users=14", "n_slots=30"]), 2),
        (point(&["k_users=12", "n_slots=30", "sigma_req_m=0.3"]), 2),
        (point(&["k_users=12", "n_slots=20", "rcs_swerling=1"]), 1),
        (point(&["k_users=12", "n_slots=20", "rician_k_db=3"]), 1),
    ];
    let mut above = 0;
    for (params, episodes) in &points {
        let seeds = eval_seeds(*episodes);
        let mut env = IsacEnv::new(params.clone()).unwrap();
        let certain = tether_radius_m(params, env.derived()).is_some();
        let mut makers = baselines();
        makers.push(("kf-search", || Box::new(KfSearch::default())));
        let stats: Vec<_> = makers
            .iter()
            .map(|(name, make)| (*name, evaluate(params, &seeds, make).unwrap()))
            .collect();
        for (i, &seed) in seeds.iter().enumerate() {
            let (untethered, _) = episode_bound(&mut env, seed, &Budget::default());
            let (tethered, _, _) = episode_bound_tethered(&mut env, seed, &Budget::default());
            assert!(tethered >= untethered, "seed {seed} at {params:?}");
            if !certain {
                assert_eq!(tethered, untethered, "no tether without a certain radius");
            }
            above += (tethered > untethered + 1e-9) as usize;
            for (name, s) in &stats {
                assert!(
                    tethered <= s[i].mean_aoi,
                    "{name} seed {seed} at {params:?}: tethered bound {tethered} > {}",
                    s[i].mean_aoi
                );
            }
        }
    }
    assert!(above >= 2, "the tether raised only {above} episodes");
}

/// On tiny instances the tethered bound is ≤ the exact optimum, where the tether binds
/// (a radar too weak to sense from every reachable position: σ_req of a few centimetres) and
/// where it does not; and the search over option sequences is exact on small cases
/// (checked against every sequence).
#[test]
fn on_tiny_instances_the_tethered_bound_is_below_the_exact_optimum() {
    let users = "users_m=[[380, 350], [350, 390], [320, 330]]";
    let cases = [
        vec![
            "k_users=2",
            "n_slots=4",
            "mx=1",
            "my=1",
            "users_m=[[380, 350], [350, 390]]",
        ],
        vec![
            "k_users=3",
            "n_slots=3",
            "mx=2",
            "my=1",
            users,
            "sigma_req_m=0.06",
        ],
        vec![
            "k_users=3",
            "n_slots=3",
            "mx=1",
            "my=1",
            users,
            "gamma_th_db=0",
            "sigma_req_m=0.05",
        ],
        vec!["k_users=3", "n_slots=3", "mx=4", "my=4", users],
    ];
    for sets in cases {
        let params = point(&sets);
        for seed in [100, 101] {
            let mut env = IsacEnv::new(params.clone()).unwrap();
            let (tethered, _, finished) =
                episode_bound_tethered(&mut env, seed, &Budget::default());
            assert!(finished);
            env.reset_episode(seed);
            let mut exact = f64::INFINITY;
            exhaustive(&env, &action_grid(&env), &mut exact);
            assert!(
                tethered <= exact + 1e-12,
                "{sets:?} seed {seed}: tethered bound {tethered} > exact {exact}"
            );
        }
    }
    // The search against every option sequence of a small case.
    let (k, c, c1) = (4, vec![4, 2, 3, 3, 2, 4, 3], vec![4, 1, 1, 3, 1, 2, 3]);
    let mut best = f64::INFINITY;
    for mask in 0u32..(1 << c.len()) {
        let (mut ages, mut total) = (vec![1u64; k], k as u64);
        for n in 1..c.len() {
            let (cap, reset) = if mask >> n & 1 == 1 {
                (c[n], 2)
            } else {
                (c1[n], 1)
            };
            ages.sort_unstable_by(|a, b| b.cmp(a));
            for (i, a) in ages.iter_mut().enumerate() {
                *a = if i < cap { reset } else { *a + 1 };
            }
            total += ages.iter().sum::<u64>();
        }
        best = best.min(total as f64 / (k * c.len()) as f64);
    }
    let (searched, finished) = least_aoi_tethered(k, &c, &c1, Budget::default().search_nodes);
    assert!(finished);
    assert_eq!(searched, best);
    assert!(searched > least_aoi(k, &c));
}

/// The bound's budgets only tighten it: with the geometric budget fixed, more tether cells
/// give a bound at least as high, on an episode where the tether binds; and a budget the
/// bound cannot run is refused naming its key.
#[test]
fn a_larger_tether_budget_only_raises_the_bound() {
    let params = point(&["k_users=14", "n_slots=30"]);
    let mut env = IsacEnv::new(params.clone()).unwrap();
    let at = |env: &mut IsacEnv, tether_cells| {
        let budget = Budget {
            tether_cells,
            ..Budget::default()
        };
        episode_bound_tethered(env, 100, &budget).0
    };
    let (none, default, more) = (
        at(&mut env, 0),
        at(&mut env, Budget::default().tether_cells),
        at(&mut env, 100_000),
    );
    assert!(
        none <= default && default <= more,
        "{none} {default} {more}"
    );
    assert!(
        default > episode_bound(&mut env, 100, &Budget::default()).0,
        "the tether binds on this episode"
    );
    let bad = Budget {
        min_half_cell_m: -1.0,
        ..Budget::default()
    };
    let e = evaluate_bound(&params, &[100], &bad)
        .unwrap_err()
        .to_string();
    assert!(e.contains("bound.min_half_cell_m"), "{e}");
}
