//! Model uncertainty (docs/MODEL.md, "Model uncertainty"): the paper's model is the exact zero
//! point, each new randomness is seeded, and its statistics match its definition.

use rand::SeedableRng;
use rand_chacha::ChaCha8Rng;
use uav_isac_sim::baselines::kf_greedy::{KfGreedy, PlannerMargins};
use uav_isac_sim::baselines::Policy;
use uav_isac_sim::env::links::UserLinks;
use uav_isac_sim::env::scenario::velocity_deviations;
use uav_isac_sim::env::{Decision, IsacEnv};
use uav_isac_sim::params::SystemParams;

fn with(sets: &[&str]) -> SystemParams {
    let sets: Vec<String> = sets.iter().map(|s| s.to_string()).collect();
    SystemParams::default().with_overrides(&sets).unwrap()
}

/// Per slot of episode `seed` under KF-GREEDY: (SINRs, received radar power, target position).
fn episode(p: &SystemParams, seed: u64) -> Vec<(Vec<f64>, f64, [f64; 2])> {
    episode_with(p, KfGreedy::default(), seed)
}

/// [`episode`] under `policy`.
fn episode_with(
    p: &SystemParams,
    mut policy: KfGreedy,
    seed: u64,
) -> Vec<(Vec<f64>, f64, [f64; 2])> {
    let mut env = IsacEnv::new(p.clone()).unwrap();
    env.reset_episode(seed);
    let mut d = Decision::new(p.k_users);
    let mut out = Vec::new();
    while !env.done() {
        policy.decide(&env, &mut d);
        env.step_decision(&d).unwrap();
        let i = env.info();
        out.push((i.sinr.clone(), i.p_r_w, i.target_m));
    }
    out
}

#[test]
fn the_papers_model_is_the_default_and_is_serialised_as_before() {
    let text = uav_isac_sim::yaml::to_string(&SystemParams::default());
    for key in ["target_accel_std_mps2", "rician_k_db", "rcs_swerling"] {
        assert!(!text.contains(key), "{key} serialised at its default");
    }
    let explicit = with(&[
        "target_accel_std_mps2=0",
        "rician_k_db=null",
        "rcs_swerling=0",
    ]);
    assert_eq!(explicit, SystemParams::default());
    let shown = uav_isac_sim::yaml::to_string(&with(&["rician_k_db=6"]));
    assert!(shown.contains("rician_k_db: 6"), "{shown}");
}

#[test]
fn bad_values_are_refused_naming_the_key_and_range() {
    for (set, key) in [
        ("target_accel_std_mps2=-1", "target_accel_std_mps2"),
        ("target_accel_std_mps2=.nan", "target_accel_std_mps2"),
        ("rician_k_db=100", "rician_k_db"),
        ("rician_k_db=.nan", "rician_k_db"),
        ("rcs_swerling=2", "rcs_swerling"),
        ("rcs_swerling=-1", "rcs_swerling"),
    ] {
        let e = SystemParams::default()
            .with_overrides(&[set.to_string()])
            .unwrap_err()
            .to_string();
        assert!(e.contains(key), "{set}: {e}");
    }
}

#[test]
fn each_randomness_is_seeded_and_changes_only_what_it_models() {
    let paper = SystemParams {
        n_slots: 20,
        ..SystemParams::default()
    };
    let base = episode(&paper, 100);
    for set in ["target_accel_std_mps2=2", "rician_k_db=3", "rcs_swerling=1"] {
        let p = SystemParams {
            n_slots: 20,
            ..with(&[set])
        };
        let (a, b, c) = (episode(&p, 100), episode(&p, 100), episode(&p, 101));
        assert_eq!(a, b, "{set}: same seed, same episode");
        assert_ne!(a, c, "{set}: another seed, another episode");
        assert_ne!(a, base, "{set}: the same as the paper's model");
        let same_path = a.iter().zip(&base).all(|(x, y)| x.2 == y.2);
        assert_eq!(same_path, !set.starts_with("target"), "{set}: target path");
    }
}

#[test]
fn swerling_one_is_exponential_with_the_papers_mean() {
    // The first slot of an episode, with and without fluctuation, under the same decision and
    // the same beam (the filter's prior): the received power's ratio is the slot's RCS over
    // σ_T, which must be Exp(1). (Later slots' beams differ once the filters have measured.)
    let (paper, fluct) = (SystemParams::default(), with(&["rcs_swerling=1"]));
    let mut envs = [
        IsacEnv::new(paper.clone()).unwrap(),
        IsacEnv::new(fluct).unwrap(),
    ];
    let mut policy = KfGreedy::default();
    let mut d = Decision::new(paper.k_users);
    let mut ratios = Vec::new();
    for seed in 0..2000 {
        envs.iter_mut().for_each(|e| e.reset_episode(seed));
        policy.decide(&envs[0], &mut d);
        let [p0, p1] = [0, 1].map(|i| {
            envs[i].step_decision(&d).unwrap();
            envs[i].info().p_r_w
        });
        if p0 > 0.0 {
            ratios.push(p1 / p0);
        }
    }
    let n = ratios.len() as f64;
    let mean = ratios.iter().sum::<f64>() / n;
    let var = ratios.iter().map(|r| (r - mean).powi(2)).sum::<f64>() / (n - 1.0);
    assert!(n > 1000.0, "{n} slots");
    // Exp(1): mean 1 and variance 1; 4 standard errors (the variance's is √(8/n)).
    assert!((mean - 1.0).abs() < 4.0 / n.sqrt(), "mean {mean} over {n}");
    assert!(
        (var - 1.0).abs() < 4.0 * (8.0 / n).sqrt(),
        "variance {var} over {n}"
    );
}

#[test]
fn rician_channels_have_the_k_factor_and_the_line_of_sight_power() {
    for k_db in [-3.0, 6.0] {
        let p = with(&[&format!("rician_k_db={k_db}")]);
        let dv = p.derived();
        let m = dv.m_elems;
        let users = [[300.0, 500.0], [900.0, 1200.0]];
        let mut links = UserLinks::new(users.len(), m);
        links.channels(&p, &dv, &users, [400.0, 400.0]);
        let mean = links.h.clone();
        let mut rng = ChaCha8Rng::seed_from_u64(5);
        let mut sinr = vec![0.0; users.len()];
        let (mut scattered, mut draws) = (0.0, 0usize);
        for _ in 0..2000 {
            links.faded_sinr(&dv, &mut rng, &mut sinr);
            scattered += links.h_faded[..m]
                .iter()
                .zip(&mean[..m])
                .map(|(h, h0)| (h - h0).norm_sqr())
                .sum::<f64>();
            draws += m;
        }
        let los: f64 = mean[..m].iter().map(|h| h.norm_sqr()).sum::<f64>() / m as f64;
        let scat = scattered / draws as f64;
        let kappa = 10f64.powf(k_db / 10.0);
        // K-factor and E|h|² = β per element (the paper's line-of-sight power), 3 % (the
        // scattered power's standard error is 1/√32000 ≈ 0.6 %).
        assert!(
            ((los / scat) / kappa - 1.0).abs() < 0.03,
            "K {} vs {kappa}",
            los / scat
        );
        let beta = uav_isac_sim::physics::channel::friis_gain(
            dv.g_elem,
            dv.g_user,
            dv.wavelength_m,
            links.geometry[0][0],
        );
        assert!(
            ((los + scat) / beta - 1.0).abs() < 0.03,
            "power {} vs β {beta}",
            los + scat
        );
    }
}

#[test]
fn the_targets_acceleration_has_the_stated_spread_and_the_speed_cap_holds() {
    let sigma = 0.7;
    let mut increments = Vec::new();
    for seed in 0..200 {
        let u = velocity_deviations(59, sigma, &mut ChaCha8Rng::seed_from_u64(seed));
        increments.extend(
            u.windows(2)
                .flat_map(|w| [w[1][0] - w[0][0], w[1][1] - w[0][1]]),
        );
    }
    let n = increments.len() as f64;
    let var = increments.iter().map(|x| x * x).sum::<f64>() / n;
    assert!(
        (var.sqrt() / sigma - 1.0).abs() < 4.0 / (2.0 * n).sqrt(),
        "σ {}",
        var.sqrt()
    );
    assert!(velocity_deviations(59, 0.0, &mut ChaCha8Rng::seed_from_u64(0)).is_empty());
    let p = with(&["target_accel_std_mps2=5"]);
    let dv = p.derived();
    for seed in 100..120 {
        let env = {
            let mut e = IsacEnv::new(p.clone()).unwrap();
            e.reset_episode(seed);
            e
        };
        for w in env.target_path().windows(2) {
            let step = (w[1][0] - w[0][0]).hypot(w[1][1] - w[0][1]);
            assert!(
                step <= dv.target_step_max_m * (1.0 + 1e-12),
                "seed {seed}: {step} m"
            );
            assert!(w[1].iter().all(|c| (0.0..=p.area_m).contains(c)));
        }
    }
}

#[test]
fn the_bound_stays_below_the_planner_under_every_uncertainty() {
    use uav_isac_sim::bound::evaluate_bound;
    use uav_isac_sim::episode::evaluate;
    let seeds: Vec<u64> = (100..106).collect();
    for set in ["rician_k_db=0", "rcs_swerling=1", "target_accel_std_mps2=3"] {
        let p = SystemParams {
            k_users: 12,
            n_slots: 30,
            ..with(&[set])
        };
        let bound = evaluate_bound(&p, &seeds, &uav_isac_sim::bound::Budget::default()).unwrap();
        let greedy = evaluate(&p, &seeds, || Box::new(KfGreedy::default())).unwrap();
        for (b, g) in bound.iter().zip(&greedy) {
            assert!(
                b.mean_aoi >= 1.0 && b.mean_aoi <= g.mean_aoi,
                "{set}: {b:?} {g:?}"
            );
        }
    }
}

#[test]
fn a_planner_sinr_margin_serves_users_above_the_threshold_by_it() {
    // In the paper's model the planned SINR is the realised one, so every user KF-GREEDY
    // serves with a 3 dB margin decodes at Γ_th + 3 dB; at the default 0 dB the planner is
    // unchanged (its decisions are those of a plain KF-GREEDY run).
    let margin = with(&["n_slots=20"]);
    let margins = PlannerMargins {
        planner_sinr_margin_db: 3.0,
        ..PlannerMargins::default()
    };
    let gamma = margin.derived().gamma_th;
    let mut env = IsacEnv::new(margin.clone()).unwrap();
    env.reset_episode(100);
    let (mut policy, mut d, mut served) = (KfGreedy::new(margins), Decision::new(6), 0);
    while !env.done() {
        policy.decide(&env, &mut d);
        env.step_decision(&d).unwrap();
        let i = env.info();
        // (A slot where nobody gains schedules user 0 with a vanishing share: not served.)
        for k in (0..6).filter(|&k| i.scheduled[k] && i.rho_users[k] > 1e-9) {
            assert!(
                i.sinr[k] >= gamma * 1.995,
                "user {k}: {}",
                i.sinr[k] / gamma
            );
            served += 1;
        }
    }
    assert!(served > 20, "{served} users served");
    let explicit = PlannerMargins {
        planner_sinr_margin_db: 0.0,
        planner_sensing_margin_db: 3.0,
    };
    assert_eq!(
        episode(&margin, 100),
        episode_with(&margin, KfGreedy::new(explicit), 100)
    );
    let e = PlannerMargins {
        planner_sinr_margin_db: -1.0,
        ..PlannerMargins::default()
    }
    .validate()
    .unwrap_err()
    .to_string();
    assert!(
        e.contains("planner_sinr_margin_db") && e.contains("0..=20"),
        "{e}"
    );
}

#[test]
fn the_matched_process_noise_adds_the_white_acceleration_and_is_a_no_op_at_sigma_a_0() {
    use nalgebra::{Matrix4, Vector4};
    use uav_isac_sim::physics::kalman::KalmanFilter;
    let mut kf = KalmanFilter::new(Vector4::zeros(), Matrix4::zeros(), 2.0, 0.25);
    kf.add_white_acceleration(3.0, 2.0);
    kf.predict();
    // Per axis q0² + σ_a² [[δt⁴, δt³], [δt³, δt²]] with σ_a = 3, δt = 2.
    assert_eq!(kf.cov[(0, 0)], 0.25 + 9.0 * 16.0);
    assert_eq!(kf.cov[(1, 3)], 9.0 * 8.0);
    assert_eq!(kf.cov[(3, 3)], 0.25 + 9.0 * 4.0);
    assert_eq!(kf.cov[(0, 1)], 0.0);
    // At σ_a = 0 the option changes nothing; under acceleration it changes the filter.
    let paper = with(&[]);
    assert_eq!(
        episode(&paper, 5),
        episode(&with(&["kf_matched_process_noise=true"]), 5)
    );
    let accel = with(&["target_accel_std_mps2=2"]);
    let matched = with(&["target_accel_std_mps2=2", "kf_matched_process_noise=true"]);
    assert_ne!(episode(&accel, 5), episode(&matched, 5));
    // Left out of the serialised parameters when false, so no job id changed.
    assert!(!paper.to_yaml().contains("kf_matched_process_noise"));
    assert!(matched.to_yaml().contains("kf_matched_process_noise"));
}
