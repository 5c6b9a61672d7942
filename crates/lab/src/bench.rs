//! Benchmarks that print their figures (`uav-isac bench env`). Timings are medians of several
//! runs on one thread.

use std::time::Instant;

use rand::{Rng, SeedableRng};
use rand_chacha::ChaCha8Rng;

use crate::error::{Error, Result};
use uav_isac_rl::agents::sac::SacNetwork;
use uav_isac_rl::nn::Precision;
use uav_isac_sim::env::{Env, IsacEnv};
use uav_isac_sim::params::SystemParams;

/// Environment steps per second with uniform-random actions, median of `runs` runs of
/// `steps` steps each, on the calling thread.
pub fn env_steps_per_s(params: &SystemParams, steps: usize, runs: usize) -> Result<f64> {
    let mut env = IsacEnv::new(params.clone())?;
    let mut obs = vec![0f32; env.obs_dim()];
    let mut rng = ChaCha8Rng::seed_from_u64(7);
    // Actions are drawn up front so the timing is the environment's alone.
    let actions: Vec<f32> = (0..4096 * env.act_dim())
        .map(|_| rng.random_range(-1.0..=1.0))
        .collect();
    let chunks: Vec<&[f32]> = actions.chunks(env.act_dim()).collect();
    let mut rates = Vec::with_capacity(runs);
    let mut seed = 0;
    for _ in 0..runs {
        env.reset(seed, &mut obs);
        let start = Instant::now();
        for s in 0..steps {
            if env.done() {
                seed += 1;
                env.reset(seed, &mut obs);
            }
            env.step(chunks[s % chunks.len()], &mut obs)?;
        }
        rates.push(steps as f64 / start.elapsed().as_secs_f64());
    }
    rates.sort_by(f64::total_cmp);
    Ok(rates[rates.len() / 2])
}

/// Median of `runs` timings of `f`, each returning (work units, seconds) → units per second.
fn median_rate(runs: usize, mut f: impl FnMut() -> Result<f64>) -> Result<f64> {
    let mut rates = Vec::with_capacity(runs);
    for _ in 0..runs {
        rates.push(f()?);
    }
    Ok(median(rates))
}

/// What a training benchmark measures: networks of two hidden layers of `hidden` units,
/// products in `precision`, timed `runs` times (the median is reported).
#[derive(Debug, Clone, Copy)]
pub struct Workload {
    /// Hidden width of each of the two layers.
    pub hidden: usize,
    /// Precision of the matrix products.
    pub precision: Precision,
    /// Timed runs (the median is reported).
    pub runs: usize,
}

/// KF-GREEDY's mean AoI ± 95 % CI on `episodes` validation episodes, directly and through the
/// agents' action box (`baselines::action_box`), at the defaults and at points no sweep file
/// uses: one `name value ± ci` line per point and reading.
pub fn expressible(episodes: usize) -> Result<Vec<String>> {
    use uav_isac_rl::agents::validation::validation_seeds;
    use uav_isac_sim::baselines::{action_box::ThroughActionBox, kf_greedy::KfGreedy};
    use uav_isac_sim::episode::{evaluate, summarize};
    let seeds = validation_seeds(episodes);
    let points = [
        ("default", vec![]),
        ("k10", vec![("k_users", "10")]),
        ("k14", vec![("k_users", "14")]),
        ("sigma0.3", vec![("sigma_req_m", "0.3")]),
        ("gamma7", vec![("gamma_th_db", "7")]),
    ];
    let mut out = Vec::new();
    for (label, sets) in points {
        let mut p = SystemParams::default();
        for (name, v) in sets {
            let v = uav_isac_sim::yaml::parse_value(v).map_err(|e| Error::param(name, v, e))?;
            p.set_value(name, v)?;
        }
        let direct = summarize(&evaluate(&p, &seeds, || Box::new(KfGreedy::default()))?);
        let boxed = summarize(&evaluate(&p, &seeds, || {
            Box::new(ThroughActionBox::new(KfGreedy::default()))
        })?);
        out.push(format!(
            "kf_greedy_aoi_{label} {:.3} ± {:.3}",
            direct.0, direct.1
        ));
        out.push(format!(
            "kf_greedy_through_action_box_aoi_{label} {:.3} ± {:.3}",
            boxed.0, boxed.1
        ));
    }
    Ok(out)
}

/// Observation and action lengths of the ISAC environment at `params`.
fn isac_dims(params: &SystemParams) -> Result<(usize, usize)> {
    let env = IsacEnv::new(params.clone())?;
    Ok((env.obs_dim(), env.act_dim()))
}

fn median(mut xs: Vec<f64>) -> f64 {
    xs.sort_by(f64::total_cmp);
    xs[xs.len() / 2]
}

/// SAC updates per second on random batches at the ISAC dimensions of `params`, on the fast
/// path's networks or, with `network` = `candle-mlp`, the same MLP written with candle-nn.
pub fn sac_updates_per_s(
    params: &SystemParams,
    w: Workload,
    network: uav_isac_rl::agents::sac::SacNetwork,
    updates: usize,
) -> Result<f64> {
    let Workload {
        hidden,
        precision,
        runs,
    } = w;
    use uav_isac_rl::agents::replay::Batch;
    use uav_isac_rl::agents::sac::{Sac, SacConfig, SacNetwork};
    let (od, ad) = isac_dims(params)?;
    let cfg = SacConfig {
        hidden: vec![hidden, hidden],
        precision,
        network,
        ..SacConfig::paper()
    };
    let agent = Sac::new(cfg.clone(), od, ad, 0)?;
    let mut rng = ChaCha8Rng::seed_from_u64(1);
    let mut batch = Batch::new(cfg.batch_size, od, ad);
    for v in [&mut batch.obs, &mut batch.next_obs, &mut batch.act] {
        v.iter_mut().for_each(|x| *x = rng.random_range(-1.0..1.0));
    }
    batch
        .reward
        .iter_mut()
        .for_each(|x| *x = -rng.random_range(1.0..5.0));
    fn rate<N: uav_isac_rl::nn::Net>(
        mut agent: Sac<N>,
        batch: &Batch,
        updates: usize,
        runs: usize,
    ) -> Result<f64> {
        median_rate(runs, || {
            let start = Instant::now();
            for _ in 0..updates {
                agent.update(batch)?;
            }
            Ok(updates as f64 / start.elapsed().as_secs_f64())
        })
    }
    match network {
        SacNetwork::Mlp => rate(agent, &batch, updates, runs),
        SacNetwork::CandleMlp => rate(
            agent.map_nets(|m| uav_isac_rl::nn::CandleNet::from_mlp(&m)),
            &batch,
            updates,
            runs,
        ),
    }
}

/// Steady-state training throughput of SAC on the ISAC environment with Algorithm 1's
/// schedule (one update per step, no validation), environment steps per second: the warm-up
/// before learning starts is timed separately and taken out. (The defaults update every
/// second step, so they run about twice as many environment steps per second.)
pub fn sac_env_steps_per_s(params: &SystemParams, w: Workload, steps: usize) -> Result<f64> {
    let Workload {
        hidden,
        precision,
        runs,
    } = w;
    use uav_isac_rl::agents::sac::SacConfig;
    let warmup = 256;
    let cfg = SacConfig {
        hidden: vec![hidden, hidden],
        learning_starts: warmup,
        precision,
        ..SacConfig::paper()
    };
    let time = |n: usize| -> Result<f64> {
        let mut env = IsacEnv::new(params.clone())?;
        let start = Instant::now();
        uav_isac_rl::agents::train::train_sac(
            &mut env,
            cfg.clone(),
            n,
            0,
            &mut |_| {},
            None,
            None,
        )?;
        Ok(start.elapsed().as_secs_f64())
    };
    median_rate(runs, || {
        let t0 = time(warmup)?;
        let t1 = time(warmup + steps)?;
        Ok(steps as f64 / (t1 - t0).max(1e-9))
    })
}

/// A2C training samples (environment steps) per second on the ISAC environment.
pub fn a2c_samples_per_s(params: &SystemParams, w: Workload, steps: usize) -> Result<f64> {
    let Workload {
        hidden,
        precision,
        runs,
    } = w;
    use uav_isac_rl::agents::a2c::A2cConfig;
    // Stable-Baselines3's schedule (8 environments, no validation), comparable across versions.
    let cfg = A2cConfig {
        hidden: vec![hidden, hidden],
        precision,
        ..A2cConfig::sb3()
    };
    median_rate(runs, || {
        let env = IsacEnv::new(params.clone())?;
        let start = Instant::now();
        let records = uav_isac_rl::agents::train::train_a2c(
            &env,
            cfg.clone(),
            steps,
            0,
            &mut |_| {},
            None,
            None,
        )?
        .records;
        let done = records
            .last()
            .map(|r| r.env_steps)
            .unwrap_or(steps)
            .max(steps);
        Ok(done as f64 / start.elapsed().as_secs_f64())
    })
}

/// Latency of one deterministic SAC policy forward pass (one observation), microseconds.
pub fn policy_inference_us(
    params: &SystemParams,
    hidden: usize,
    calls: usize,
    runs: usize,
) -> Result<f64> {
    use uav_isac_rl::agents::policy::LearnedPolicy;
    use uav_isac_rl::agents::Algo;
    use uav_isac_rl::nn::Mlp;
    let (od, ad) = isac_dims(params)?;
    let mut rng = ChaCha8Rng::seed_from_u64(2);
    let mut policy = LearnedPolicy::new(
        Algo::SAC,
        Mlp::new(&[od, hidden, hidden, 2 * ad], &mut rng),
        ad,
    );
    let obs: Vec<f32> = (0..od).map(|_| rng.random_range(-1.0..1.0)).collect();
    let mut action = vec![0f32; ad];
    let rate = median_rate(runs, || {
        let start = Instant::now();
        for _ in 0..calls {
            policy.act(std::hint::black_box(&obs), &mut action);
        }
        Ok(calls as f64 / start.elapsed().as_secs_f64())
    })?;
    Ok(1e6 / rate)
}

/// Writing and reading the checkpoint of a SAC run at the ISAC dimensions whose replay buffer
/// holds `transitions` transitions (the paper's budget is 600,000): (file bytes, median write
/// seconds, median read-and-restore seconds) over `runs` runs, in `dir`.
pub fn checkpoint_io(
    params: &SystemParams,
    transitions: usize,
    runs: usize,
    dir: &std::path::Path,
) -> Result<(u64, f64, f64)> {
    use uav_isac_rl::agents::checkpoint::{Checkpoint, Persist};
    use uav_isac_rl::agents::replay::ReplayBuffer;
    use uav_isac_rl::agents::sac::{Sac, SacConfig};
    let (od, ad) = isac_dims(params)?;
    let agent = Sac::new(SacConfig::paper(), od, ad, 0)?;
    let mut buffer = ReplayBuffer::new(transitions, od, ad);
    let mut rng = ChaCha8Rng::seed_from_u64(3);
    let (mut obs, mut act) = (vec![0f32; od], vec![0f32; ad]);
    for _ in 0..transitions {
        obs.iter_mut()
            .for_each(|x| *x = rng.random_range(-1.0..1.0));
        act.iter_mut()
            .for_each(|x| *x = rng.random_range(-1.0..1.0));
        buffer.push(&obs, &act, -1.0, &obs, false, 0.99);
    }
    let path = dir.join(format!(
        ".uav-isac-bench-{}.safetensors",
        std::process::id()
    ));
    let (mut write, mut read) = (Vec::new(), Vec::new());
    for _ in 0..runs.max(1) {
        let start = Instant::now();
        let mut ck = Checkpoint::new();
        agent.save_to(&mut ck, "agent");
        buffer.save_to(&mut ck, "replay");
        ck.save(&path, "bench")?;
        write.push(start.elapsed().as_secs_f64());
        let start = Instant::now();
        let ck = Checkpoint::load(&path, "bench")?;
        let mut a2 = agent.clone();
        a2.load_from(&ck, "agent")?;
        let mut b2 = ReplayBuffer::new(transitions, od, ad);
        b2.load_from(&ck, "replay")?;
        read.push(start.elapsed().as_secs_f64());
    }
    let bytes = std::fs::metadata(&path)
        .map_err(|e| crate::error::Error::io(&path, e))?
        .len();
    let _ = std::fs::remove_file(&path);
    Ok((bytes, median(write), median(read)))
}

/// The environment benchmark's points: the defaults (K = 6, 4×4) and the largest sweep point
/// (K = 15, 6×6).
pub fn env_points() -> Vec<(&'static str, SystemParams)> {
    [
        ("env_steps_per_s", 6, 4),
        ("env_steps_per_s_k15_m36", 15, 6),
    ]
    .into_iter()
    .map(|(name, k, m)| {
        let params = SystemParams {
            k_users: k,
            mx: m,
            my: m,
            ..SystemParams::default()
        };
        (name, params)
    })
    .collect()
}

/// `bench train`'s figures at `params`, as (name, formatted value): the workloads (about a
/// minute in all at `scale` = 1) are sized here, once.
pub fn train_report(
    params: &SystemParams,
    scale: f64,
    runs: usize,
) -> Result<Vec<(String, String)>> {
    let n = |x: f64| ((x * scale) as usize).max(1);
    let mut out = vec![(
        "env_steps_per_s".to_string(),
        format!("{:.0}", env_steps_per_s(params, n(200_000.0), runs)?),
    )];
    // bf16 figures beside the f32 ones, on the bf16 path this CPU runs (AMX tiles, AVX-512
    // BF16, or FMA on bf16-rounded operands), which the line before them names; the CPU's
    // other paths at [256, 256] after them.
    let precisions = vec![(Precision::F32, ""), (Precision::Bf16, "_bf16")];
    out.push((
        "bf16_path".into(),
        uav_isac_rl::nn::linalg::kernel_isa(Precision::Bf16),
    ));
    for &(precision, suffix) in &precisions {
        for (h, updates, steps) in [
            (64, 2000.0, 3000.0),
            (128, 1000.0, 2000.0),
            (256, 500.0, 1000.0),
        ] {
            let w = Workload {
                hidden: h,
                precision,
                runs,
            };
            let u = sac_updates_per_s(params, w, SacNetwork::Mlp, n(updates))?;
            out.push((format!("sac_updates_per_s_h{h}{suffix}"), format!("{u:.1}")));
            if precision == Precision::F32 {
                // The same update through candle-nn and its autograd (nn::candle_net).
                let c = sac_updates_per_s(params, w, SacNetwork::CandleMlp, n(updates / 4.0))?;
                out.push((format!("sac_updates_per_s_h{h}_candle"), format!("{c:.1}")));
            }
            let s = sac_env_steps_per_s(
                params,
                Workload {
                    hidden: h,
                    precision,
                    runs,
                },
                n(steps),
            )?;
            out.push((
                format!("sac_env_steps_per_s_h{h}{suffix}"),
                format!("{s:.1}"),
            ));
        }
    }
    for &(precision, suffix) in &precisions {
        let a = a2c_samples_per_s(
            params,
            Workload {
                hidden: 64,
                precision,
                runs,
            },
            n(40_000.0),
        )?;
        out.push((format!("a2c_samples_per_s_h64{suffix}"), format!("{a:.0}")));
    }
    out.extend(other_bf16_paths(params, runs, n(500.0))?);
    out.push((
        "policy_inference_us".into(),
        format!(
            "{:.2}",
            policy_inference_us(params, 256, n(20_000.0), runs)?
        ),
    ));
    Ok(out)
}

/// SAC updates per second at [256, 256] on each bf16 path this CPU has besides the one it
/// chooses (an AMX CPU also has AVX-512 BF16 and FMA), as `sac_updates_per_s_h256_<path>`.
fn other_bf16_paths(
    params: &SystemParams,
    runs: usize,
    updates: usize,
) -> Result<Vec<(String, String)>> {
    use uav_isac_rl::nn::precision::Bf16Path;
    let (chosen, setting) = (Bf16Path::detect(), Bf16Path::setting());
    let mut out = Vec::new();
    for path in Bf16Path::ALL {
        if path == chosen || path.available().is_err() {
            continue;
        }
        Bf16Path::set(path.name()).map_err(|why| Error::param("bf16 path", path.name(), why))?;
        let w = Workload {
            hidden: 256,
            precision: Precision::Bf16,
            runs,
        };
        let u = sac_updates_per_s(params, w, SacNetwork::Mlp, updates);
        Bf16Path::set(setting).map_err(|why| Error::param("bf16 path", setting, why))?;
        out.push((
            format!("sac_updates_per_s_h256_{}", path.name()),
            format!("{:.1}", u?),
        ));
    }
    Ok(out)
}

/// Where KF-LOOKAHEAD's settings are chosen: points that no sweep file uses (K and σ_req
/// between the swept values, a 5×4 array), on validation episodes.
pub const PLANNER_VALIDATION_POINTS: [(&str, &[(&str, &str)]); 5] = [
    ("k10", &[("k_users", "10")]),
    ("k14", &[("k_users", "14")]),
    ("k14_sigma0.2", &[("k_users", "14"), ("sigma_req_m", "0.2")]),
    ("k11_gamma13", &[("k_users", "11"), ("gamma_th_db", "13")]),
    ("k10_upa5x4", &[("k_users", "10"), ("mx", "5"), ("my", "4")]),
];

/// Evaluation episodes on which `bench planners` times the bound.
const BOUND_TIMED_EPISODES: usize = 10;

/// `bench planners`' line for the bound: its seconds of one thread per episode of `seeds` at
/// `params`, with the tether and without it.
fn bound_timing(params: &SystemParams, seeds: &[u64]) -> Result<String> {
    use uav_isac_sim::bound::{episode_bound, evaluate_bound, Budget};
    let t = std::time::Instant::now();
    evaluate_bound(params, seeds, &Budget::default())?;
    let with = t.elapsed().as_secs_f64();
    let mut env = uav_isac_sim::env::IsacEnv::new(params.clone())?;
    let t = std::time::Instant::now();
    for &seed in seeds {
        episode_bound(&mut env, seed, &Budget::default());
    }
    let without = t.elapsed().as_secs_f64();
    let n = seeds.len().max(1) as f64;
    Ok(format!(
        "bound_s_per_episode_k15 {:.2} (without the tether {:.2}; {} evaluation episodes)",
        with / n,
        without / n,
        seeds.len()
    ))
}

/// The planners and the bound (`bench planners`): the seconds of one thread per episode of
/// the bound at K = 15 (with and without the radar's tether), and that 100 evaluation
/// episodes take at K = 15 for KF-GREEDY, KF-LOOKAHEAD (`config`) and
/// KF-ROBUST, and KF-ROBUST's and KF-LOOKAHEAD's under Rician fading (κ = 1 dB, K = 8),
/// then at points no sweep file uses, on `episodes` validation episodes (never the evaluation
/// seeds), each planner's mean AoI and KF-LOOKAHEAD − KF-GREEDY paired per episode, with 95 %
/// intervals, beside the bound: each line to `emit` as soon as it is measured.
pub fn planners(
    config: &uav_isac_sim::baselines::kf_lookahead::LookaheadConfig,
    episodes: usize,
    points: &[(&str, Vec<(&str, &str)>)],
    timing: bool,
    emit: &mut (dyn FnMut(String) + Send),
) -> Result<()> {
    use uav_isac_rl::agents::validation::validation_seeds;
    use uav_isac_sim::baselines::{
        kf_greedy::KfGreedy, kf_lookahead::KfLookahead, kf_robust::KfRobust,
    };
    use uav_isac_sim::bound::evaluate_bound;
    use uav_isac_sim::episode::{eval_seeds, evaluate};
    use uav_isac_sim::stats::{ci95_half_width, mean};
    let k15 = SystemParams {
        k_users: 15,
        ..SystemParams::default()
    };
    let timed = |f: &dyn Fn() -> Result<()>| -> Result<f64> {
        let t = std::time::Instant::now();
        f()?;
        Ok(t.elapsed().as_secs_f64())
    };
    let seeds = eval_seeds(100);
    let pool = rayon::ThreadPoolBuilder::new()
        .num_threads(1)
        .build()
        .map_err(Error::pool)?;
    pool.install(|| -> Result<()> {
        if !timing {
            return Ok(());
        }
        emit(bound_timing(&k15, &seeds[..BOUND_TIMED_EPISODES])?);
        let g =
            timed(&|| Ok(evaluate(&k15, &seeds, || Box::new(KfGreedy::default())).map(|_| ())?))?;
        emit(format!("kf_greedy_s_per_100_episodes_k15 {g:.2}"));
        let l = timed(&|| {
            Ok(
                evaluate(&k15, &seeds, || Box::new(KfLookahead::new(config.clone())))
                    .map(|_| ())?,
            )
        })?;
        emit(format!("kf_lookahead_s_per_100_episodes_k15 {l:.2}"));
        let r =
            timed(&|| Ok(evaluate(&k15, &seeds, || Box::new(KfRobust::default())).map(|_| ())?))?;
        emit(format!(
            "kf_robust_s_per_100_episodes_k15 {r:.2} ({:.2} x kf-lookahead)",
            r / l
        ));
        let faded = SystemParams {
            k_users: 8,
            rician_k_db: Some(1.0),
            ..SystemParams::default()
        };
        let lf = timed(&|| {
            Ok(evaluate(&faded, &seeds, || {
                Box::new(KfLookahead::new(config.clone()))
            })
            .map(|_| ())?)
        })?;
        let rf =
            timed(&|| Ok(evaluate(&faded, &seeds, || Box::new(KfRobust::default())).map(|_| ())?))?;
        emit(format!(
            "rician_k1db_k8_s_per_100_episodes kf-lookahead {lf:.2} kf-robust {rf:.2} ({:.2} x)",
            rf / lf
        ));
        Ok(())
    })?;
    let seeds = validation_seeds(episodes);
    for (label, sets) in points {
        let p = point_params(sets)?;
        let aoi = |s: Vec<uav_isac_sim::episode::EpisodeStats>| -> Vec<f64> {
            s.iter().map(|e| e.mean_aoi).collect()
        };
        let greedy = aoi(evaluate(&p, &seeds, || Box::new(KfGreedy::default()))?);
        let look = aoi(evaluate(&p, &seeds, || {
            Box::new(KfLookahead::new(config.clone()))
        })?);
        let bound = aoi(evaluate_bound(
            &p,
            &seeds,
            &uav_isac_sim::bound::Budget::default(),
        )?);
        let diff: Vec<f64> = look.iter().zip(&greedy).map(|(a, b)| a - b).collect();
        emit(format!(
            "{label}: bound {:.3}  kf-greedy {:.3} ± {:.3}  kf-lookahead {:.3} ± {:.3}  paired difference {:+.4} ± {:.4}",
            mean(&bound),
            mean(&greedy),
            ci95_half_width(&greedy),
            mean(&look),
            ci95_half_width(&look),
            mean(&diff),
            ci95_half_width(&diff)
        ));
    }
    Ok(())
}

/// Points no sweep file uses where `bench search` finds KF-SEARCH's plateau: a small and a
/// large K with line of sight and a Rician point (κ = 5 dB) between the mismatch sweep's.
pub const SEARCH_VALIDATION_POINTS: [(&str, &[(&str, &str)]); 3] = [
    ("k7", &[("k_users", "7")]),
    ("k14", &[("k_users", "14")]),
    ("k10_rician5", &[("k_users", "10"), ("rician_k_db", "5")]),
];

/// KF-SEARCH at growing budgets (`bench search`): at each point, on `episodes` validation
/// episodes (never the evaluation seeds), KF-LOOKAHEAD's mean AoI and then, per budget level,
/// KF-SEARCH's mean AoI, its paired difference to the previous level (to KF-LOOKAHEAD for the
/// first) with 95 % intervals, and the seconds of one thread per episode, each line given to
/// `emit` as soon as it is measured (a study takes minutes per level). The plateau is the
/// first level whose difference to the previous one is not below zero.
pub fn search_budgets(
    budgets: &[u32],
    episodes: usize,
    points: &[(&str, Vec<(&str, &str)>)],
    emit: &mut (dyn FnMut(String) + Send),
) -> Result<()> {
    use uav_isac_rl::agents::validation::validation_seeds;
    use uav_isac_sim::baselines::kf_greedy::PlannerMargins;
    use uav_isac_sim::baselines::kf_lookahead::KfLookahead;
    use uav_isac_sim::baselines::kf_search::{KfSearch, SearchConfig};
    use uav_isac_sim::episode::evaluate;
    use uav_isac_sim::stats::{ci95_half_width, mean};
    let configs: Vec<SearchConfig> = budgets
        .iter()
        .map(|&budget| {
            let c = SearchConfig { budget };
            c.validate().map(|_| c)
        })
        .collect::<std::result::Result<_, _>>()?;
    let seeds = validation_seeds(episodes);
    let pool = rayon::ThreadPoolBuilder::new()
        .num_threads(1)
        .build()
        .map_err(Error::pool)?;
    pool.install(|| -> Result<()> {
        for (label, sets) in points {
            let p = point_params(sets)?;
            let aoi = |s: Vec<uav_isac_sim::episode::EpisodeStats>| -> Vec<f64> {
                s.iter().map(|e| e.mean_aoi).collect()
            };
            let mut previous = aoi(evaluate(&p, &seeds, || Box::new(KfLookahead::default()))?);
            emit(format!(
                "{label}: kf-lookahead {:.4} ± {:.4}",
                mean(&previous),
                ci95_half_width(&previous)
            ));
            for c in &configs {
                let t = std::time::Instant::now();
                let now = aoi(evaluate(&p, &seeds, || {
                    Box::new(KfSearch::new(c, PlannerMargins::default()))
                })?);
                let per_episode = t.elapsed().as_secs_f64() / episodes as f64;
                let diff: Vec<f64> = now.iter().zip(&previous).map(|(a, b)| a - b).collect();
                emit(format!(
                    "{label}: kf-search budget {} {:.4} ± {:.4}  paired difference to the previous {:+.4} ± {:.4}  {per_episode:.2} s per episode",
                    c.budget,
                    mean(&now),
                    ci95_half_width(&now),
                    mean(&diff),
                    ci95_half_width(&diff)
                ));
                previous = now;
            }
        }
        Ok(())
    })
}

/// The default parameters with `sets` (name, YAML value) applied, validated.
fn point_params(sets: &[(&str, &str)]) -> Result<SystemParams> {
    let mut p = SystemParams::default();
    for (name, v) in sets {
        let v = uav_isac_sim::yaml::parse_value(v).map_err(|e| Error::param(name, v, e))?;
        p.set_value(name, v)?;
    }
    p.validate()?;
    Ok(p)
}
