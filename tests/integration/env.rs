//! The environment and scenario: invariants of Sections II-A, III-B and IV-A, determinism, and
//! the behaviour of the SNR gate.

use rand::{Rng, SeedableRng};
use rand_chacha::ChaCha8Rng;
use uav_isac::env::scenario::{
    episode_rng, target_path_feasible, target_trajectory, STREAM_TARGET,
};
use uav_isac::env::{Decision, Env, IsacEnv};
use uav_isac::episode::{evaluate, run_episode, summarize};
use uav_isac::physics::norm2;
use uav_isac::schemes::Scheme;
use uav_isac::SystemParams;

fn trajectory_scenario() -> SystemParams {
    SystemParams {
        target_start_m: [300.0, 900.0],
        target_end_m: [900.0, 1300.0],
        ..SystemParams::default()
    }
}

/// Episode `seed`'s target path at `p`'s endpoints: 60 slots at 15 m/s.
fn target_path_of(p: &SystemParams, seed: u64, path: &mut Vec<[f64; 2]>) {
    let rng = &mut episode_rng(seed, STREAM_TARGET);
    let none = &mut episode_rng(seed, 99);
    target_trajectory(
        p.target_start_m,
        p.target_end_m,
        60,
        15.0,
        rng,
        0.0,
        none,
        p.area_m,
        path,
    );
}

#[test]
fn target_speed_capped_and_feasible_end_point_reached_on_1000_seeds() {
    let p = trajectory_scenario();
    assert!(target_path_feasible(&p));
    let mut path = Vec::new();
    let mut max_dev: f64 = 0.0;
    for seed in 0..1000 {
        target_path_of(&p, seed, &mut path);
        assert_eq!(path.len(), 60);
        for w in path.windows(2) {
            let v = norm2([w[1][0] - w[0][0], w[1][1] - w[0][1]]);
            assert!(v <= 15.0 + 1e-9, "seed {seed}: speed {v}");
        }
        let end = path[59];
        assert!(
            norm2([end[0] - 900.0, end[1] - 1300.0]) < 1e-9,
            "seed {seed}: ends at {end:?}"
        );
        // Perturbed: the path leaves the straight line somewhere.
        for q in &path {
            // distance to the line through start and end
            let (dx, dy) = (600.0, 400.0);
            let dev =
                ((q[0] - 300.0) * dy - (q[1] - 900.0) * dx).abs() / (dx * dx + dy * dy).sqrt();
            max_dev = max_dev.max(dev);
        }
    }
    assert!(
        max_dev > 1.0,
        "perturbation never moved the target off the line"
    );
}

#[test]
fn infeasible_default_path_keeps_the_speed_cap() {
    // 1131 m in 59 s needs 19.2 m/s > 15 m/s (docs/MODEL.md): the cap holds, the target runs
    // straight toward p_N at 15 m/s and ends 59·15 = 885 m along the diagonal.
    let p = SystemParams::default();
    assert!(!target_path_feasible(&p));
    let mut path = Vec::new();
    for seed in 0..1000 {
        target_path_of(&p, seed, &mut path);
        for w in path.windows(2) {
            let v = norm2([w[1][0] - w[0][0], w[1][1] - w[0][1]]);
            assert!(v <= 15.0 + 1e-9, "seed {seed}: speed {v}");
        }
        let travelled = norm2([path[59][0] - 350.0, path[59][1] - 350.0]);
        assert!((travelled - 885.0).abs() < 1e-6, "travelled {travelled}");
    }
}

#[test]
fn observation_and_action_dimensions_and_scales() {
    for k in [3, 6, 15] {
        let mut env = IsacEnv::new(SystemParams {
            k_users: k,
            ..SystemParams::default()
        })
        .unwrap();
        assert_eq!(env.obs_dim(), 5 * k + 14);
        assert_eq!(env.act_dim(), k + 4);
        let mut rng = ChaCha8Rng::seed_from_u64(k as u64);
        let mut obs = env.reset_vec(1);
        loop {
            assert!(
                obs.iter().all(|x| x.is_finite() && x.abs() <= 8.0),
                "obs out of scale: {obs:?}"
            );
            let a: Vec<f32> = (0..k + 4).map(|_| rng.random_range(-1.0..=1.0)).collect();
            let (o, r, term, trunc, info) = env.step_vec(&a).unwrap();
            assert!(r <= -1.0 + 1e-12 && !trunc);
            assert!((info.rho_target + info.rho_users.iter().sum::<f64>() - 1.0).abs() < 1e-12);
            obs = o;
            if term {
                break;
            }
        }
        assert_eq!(env.slots_done(), 60);
        assert!(
            env.step(&vec![0.0; k + 4], &mut obs).is_err(),
            "step after the end must fail"
        );
    }
}

#[test]
fn uav_step_never_exceeds_v_max_dt_and_stays_in_area() {
    let p = SystemParams::default();
    let mut env = IsacEnv::new(p.clone()).unwrap();
    let mut rng = ChaCha8Rng::seed_from_u64(5);
    let mut obs = vec![0.0; env.obs_dim()];
    for seed in 0..30 {
        env.reset(seed, &mut obs);
        let mut prev = env.uav();
        while !env.done() {
            // Extreme actions included: the corners of the box are √2 v_max δt away.
            let a: Vec<f32> = (0..env.act_dim())
                .map(|_| {
                    if rng.random_bool(0.5) {
                        1.0
                    } else {
                        rng.random_range(-1.0..=1.0)
                    }
                })
                .collect();
            env.step(&a, &mut obs).unwrap();
            let now = env.uav();
            assert!(norm2([now[0] - prev[0], now[1] - prev[1]]) <= 20.0 + 1e-9);
            assert!(now.iter().all(|c| (0.0..=1600.0).contains(c)));
            prev = now;
        }
    }
    // A decision asking for 1 km moves 20 m.
    env.reset_episode(0);
    let start = env.uav();
    let mut d = Decision::new(6);
    d.dp_m = [1000.0, 0.0];
    env.step_decision(&d).unwrap();
    assert!((env.uav()[0] - start[0] - 20.0).abs() < 1e-9);
}

#[test]
fn non_finite_action_is_an_error() {
    let mut env = IsacEnv::new(SystemParams::default()).unwrap();
    let mut obs = env.reset_vec(0);
    let mut a = vec![0.0f32; env.act_dim()];
    a[3] = f32::NAN;
    let e = env.step(&a, &mut obs).unwrap_err().to_string();
    assert!(e.contains("action component 3"), "{e}");
}

#[test]
fn same_seed_gives_bit_identical_traces() {
    let p = SystemParams::default();
    for scheme in Scheme::baselines() {
        let a =
            uav_isac::trace::trace_episode(&p, scheme.baseline().unwrap().as_mut(), 42).unwrap();
        let b =
            uav_isac::trace::trace_episode(&p, scheme.baseline().unwrap().as_mut(), 42).unwrap();
        assert!(a.equals_missing(&b), "{scheme}: traces differ");
        let c =
            uav_isac::trace::trace_episode(&p, scheme.baseline().unwrap().as_mut(), 43).unwrap();
        assert!(
            !a.equals_missing(&c),
            "{scheme}: different seeds gave the same trace"
        );
    }
}

#[test]
fn evaluation_does_not_depend_on_thread_count() {
    let p = SystemParams::default();
    let seeds: Vec<u64> = (100..116).collect();
    let one = rayon::ThreadPoolBuilder::new()
        .num_threads(1)
        .build()
        .unwrap();
    let two = rayon::ThreadPoolBuilder::new()
        .num_threads(2)
        .build()
        .unwrap();
    let a = one
        .install(|| evaluate(&p, &seeds, || sch("kf-rand").baseline().unwrap()))
        .unwrap();
    let b = two
        .install(|| evaluate(&p, &seeds, || sch("kf-rand").baseline().unwrap()))
        .unwrap();
    assert_eq!(a, b);
}

#[test]
fn below_the_gate_the_filter_only_predicts() {
    // σ_req = 1 µm makes SNR_th ≈ 1.1e11: no slot is ever reliable.
    let p = SystemParams {
        sigma_req_m: 1e-6,
        ..SystemParams::default()
    };
    let mut env = IsacEnv::new(p).unwrap();
    let mut policy = sch("kf-follow").baseline().unwrap();
    env.reset_episode(3);
    let mut expected = env.kf().state;
    let mut first = true;
    let mut d = Decision::new(6);
    while !env.done() {
        policy.decide(&env, &mut d);
        env.step_decision(&d).unwrap();
        if !first {
            expected = nalgebra::Vector4::new(
                expected[0] + expected[2],
                expected[1] + expected[3],
                expected[2],
                expected[3],
            );
        }
        first = false;
        assert!(!env.info().sensed);
        assert_eq!(env.kf().state, expected, "slot {}", env.info().slot);
    }
    // Nothing is ever generated after slot 1, so the AoI of decoding users grows as n − 1.
    assert!(env.time_average_aoi() > 10.0);
}

#[test]
fn above_the_gate_the_filter_tracks_the_target() {
    let p = SystemParams::default();
    let mut env = IsacEnv::new(p).unwrap();
    let mut policy = sch("kf-follow").baseline().unwrap();
    let mut errs = vec![];
    run_episode(&mut env, policy.as_mut(), 7, |env| {
        let i = env.info();
        if i.sensed {
            errs.push(norm2([
                i.kf_state[0] - i.target_m[0],
                i.kf_state[1] - i.target_m[1],
            ]));
        }
    })
    .unwrap();
    assert!(
        errs.len() > 50,
        "KF-FOLLOW sensed only {} of 60 slots",
        errs.len()
    );
    let worst = errs.iter().cloned().fold(0.0, f64::max);
    assert!(worst < 1.0, "posterior error up to {worst} m with sensing");
}

#[test]
fn cold_kalman_start_loses_the_target_with_a_narrow_beam() {
    // docs/MODEL.md, "KF initial state": with σ_req = 0.5 m, zero initial velocity lets the
    // target slip off a 6×6 beam while KF-RAND's UAV wanders, and many tracks are never
    // recovered; a locked start keeps every track.
    let seeds: Vec<u64> = (100..200).collect();
    let lost = |init: &str| {
        let p = SystemParams {
            mx: 6,
            my: 6,
            sigma_req_m: 0.5,
            ..SystemParams::default()
        }
        .with_overrides(&[format!("kf_init={init}")])
        .unwrap();
        let stats = evaluate(&p, &seeds, || sch("kf-rand").baseline().unwrap()).unwrap();
        stats.iter().filter(|s| s.frac_sensed < 0.5).count()
    };
    let (locked, cold) = (lost("locked"), lost("cold"));
    eprintln!("lost tracks: locked {locked}, cold {cold}");
    assert_eq!(locked, 0, "a locked start lost {locked} of 100 tracks");
    assert!(
        cold >= 25,
        "only {cold} of 100 cold starts lost their track"
    );
}

#[test]
fn schemes_rank_as_expected_at_the_defaults() {
    // Not the paper's claim but a sanity bound on the physics: every scheme's AoI lies between
    // the floor 1 and the never-updated ceiling (N+1)/2, and SAGS — which flies away from the
    // target — senses fewer slots than KF-FOLLOW.
    let p = SystemParams::default();
    let seeds: Vec<u64> = (100..130).collect();
    let mut sensed = std::collections::HashMap::new();
    for scheme in Scheme::baselines() {
        let stats = evaluate(&p, &seeds, || scheme.baseline().unwrap()).unwrap();
        let (m, ci) = summarize(&stats);
        assert!(
            (1.0..=30.5).contains(&m) && ci >= 0.0,
            "{scheme}: {m} ± {ci}"
        );
        sensed.insert(
            scheme,
            stats.iter().map(|s| s.frac_sensed).sum::<f64>() / 30.0,
        );
    }
    assert!(
        sensed[&sch("sags")] < sensed[&sch("kf-follow")],
        "{sensed:?}"
    );
}

fn sch(name: &str) -> Scheme {
    name.parse().unwrap()
}

#[test]
fn observations_stay_within_their_stated_bounds() {
    use uav_isac::env::Env;
    for (k, m) in [(3, 2), (6, 4), (15, 6)] {
        let p = SystemParams {
            k_users: k,
            mx: m,
            my: m,
            ..SystemParams::default()
        };
        let mut env = uav_isac::env::IsacEnv::new(p).unwrap();
        let (lo, hi) = env.observation_bounds();
        assert_eq!(lo.len(), env.obs_dim());
        let mut obs = vec![0.0; env.obs_dim()];
        let mut rng = <rand_chacha::ChaCha8Rng as rand::SeedableRng>::seed_from_u64(3);
        for seed in 100..110 {
            env.reset(seed, &mut obs);
            loop {
                for (i, o) in obs.iter().enumerate() {
                    assert!(
                        lo[i] <= *o && *o <= hi[i],
                        "K={k} feature {i}: {o} not in [{}, {}]",
                        lo[i],
                        hi[i]
                    );
                }
                let a: Vec<f32> = (0..env.act_dim())
                    .map(|_| rand::Rng::random_range(&mut rng, -1.0f32..1.0))
                    .collect();
                if env.step(&a, &mut obs).unwrap().terminated {
                    break;
                }
            }
        }
    }
}

/// The named layout covers every observation entry once and names what `observe` writes there.
#[test]
fn observation_layout_names_every_entry() {
    use uav_isac::env::observation::{action_layout, obs_dim, observation_layout, scale_coord};
    for k in [1, 3, 6, 15] {
        let mut seen = vec![0u32; obs_dim(k)];
        for p in observation_layout(k) {
            for i in 0..p.count {
                seen[p.start + i * p.stride] += 1;
            }
        }
        assert!(seen.iter().all(|&c| c == 1), "K = {k}: {seen:?}");
        let acts: usize = action_layout(k).iter().map(|p| p.count).sum();
        assert_eq!(acts, k + 4);
    }
    let params = uav_isac::SystemParams {
        k_users: 4,
        ..Default::default()
    };
    let mut env = uav_isac::env::IsacEnv::new(params.clone()).unwrap();
    let mut obs = env.reset_vec(101);
    for _ in 0..7 {
        obs = env
            .step_vec(&[0.3, -0.2, 0.1, 0.5, -0.5, 0.2, 0.9, 0.0])
            .unwrap()
            .0;
    }
    let part = |name: &str| {
        let p = observation_layout(4)
            .into_iter()
            .find(|p| p.name == name)
            .unwrap();
        (0..p.count)
            .map(|i| obs[p.start + i * p.stride])
            .collect::<Vec<f32>>()
    };
    let uav = env.uav();
    assert_eq!(
        part("uav_xy"),
        vec![
            scale_coord(uav[0], params.area_m) as f32,
            scale_coord(uav[1], params.area_m) as f32
        ]
    );
    let aoi: Vec<f32> = env.aoi().iter().map(|&a| a as f32 / 10.0).collect();
    assert_eq!(part("user_aoi"), aoi);
    assert_eq!(part("slot_fraction"), vec![7.0 / params.n_slots as f32]);
}
