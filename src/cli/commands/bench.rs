//! `uav-isac bench`: the benchmarks, each printing its figures (timings are medians of
//! several runs, single-threaded unless stated).

use std::path::PathBuf;

use anyhow::{Context, Result};

use super::hyper_config;
use crate::cli::args::*;
use uav_isac::agents::run::run_config;
use uav_isac::results::parquet as io;
use uav_isac::{bench as benches, SystemParams};

/// `uav-isac bench ...`.
pub fn bench(what: BenchWhat) -> Result<()> {
    match what {
        BenchWhat::Learn(args) => bench_learn(args),
        BenchWhat::Train { runs, scale } => bench_train(runs, scale),
        BenchWhat::Checkpoint {
            transitions,
            runs,
            dir,
        } => bench_checkpoint(transitions, runs, dir),
        BenchWhat::Env { steps, runs } => bench_env(steps, runs),
        BenchWhat::Planners {
            episodes,
            horizon,
            beam_width,
            terminal_weight,
            sensing_penalty,
            tie_orders,
            power_weight,
            points,
            no_timing,
        } => {
            anyhow::ensure!(
                tie_orders <= 16,
                "invalid --tie-orders {tie_orders}: valid range 0..=16"
            );
            anyhow::ensure!(
                (1..=10_000).contains(&episodes),
                "invalid --episodes {episodes}: valid range 1..=10000"
            );
            let mut cfg = uav_isac::baselines::kf_lookahead::LookaheadConfig::default();
            if let Some(h) = horizon {
                anyhow::ensure!(
                    (1..=10).contains(&h),
                    "invalid --horizon {h}: valid range 1..=10"
                );
                cfg.horizon = h;
            }
            if let Some(b) = beam_width {
                anyhow::ensure!(
                    (1..=50).contains(&b),
                    "invalid --beam-width {b}: valid range 1..=50"
                );
                cfg.beam_width = b;
            }
            if let Some(w) = terminal_weight {
                anyhow::ensure!(
                    w.is_finite() && w >= 0.0,
                    "invalid --terminal-weight {w}: must be finite and >= 0"
                );
                cfg.terminal_weight = w;
            }
            if let Some(w) = sensing_penalty {
                anyhow::ensure!(
                    w.is_finite() && w >= 0.0,
                    "invalid --sensing-penalty {w}: must be finite and >= 0"
                );
                cfg.sensing_penalty = w;
            }
            anyhow::ensure!(
                power_weight.is_finite() && power_weight >= 0.0,
                "invalid --power-weight {power_weight}: must be finite and >= 0"
            );
            cfg.power_weight = power_weight;
            cfg.tie_orders = tie_orders;
            let parsed = parse_points(&points, &benches::PLANNER_VALIDATION_POINTS)?;
            let borrowed = borrow_points(&parsed);
            // Each line as it is measured: the whole bench takes tens of minutes.
            benches::planners(&cfg, episodes, &borrowed, !no_timing, &mut |line| {
                println!("{line}")
            })?;
            Ok(())
        }
        BenchWhat::Search {
            episodes,
            budgets,
            points,
        } => {
            anyhow::ensure!(
                (1..=10_000).contains(&episodes),
                "invalid --episodes {episodes}: valid range 1..=10000"
            );
            anyhow::ensure!(!budgets.is_empty(), "--budgets: give at least one level");
            let parsed = parse_points(&points, &benches::SEARCH_VALIDATION_POINTS)?;
            let mut emit = |line: String| println!("{line}");
            benches::search_budgets(&budgets, episodes, &borrow_points(&parsed), &mut emit)?;
            Ok(())
        }
        BenchWhat::Expressible { episodes } => {
            anyhow::ensure!(
                (1..=10_000).contains(&episodes),
                "invalid --episodes {episodes}: valid range 1..=10000"
            );
            for line in benches::expressible(episodes)? {
                println!("{line}");
            }
            Ok(())
        }
    }
}

/// A point: its name and its (parameter, YAML value) settings.
type Point = (String, Vec<(String, String)>);

/// `--point name:key=value,key=value` options, or `defaults` when none is given.
fn parse_points(points: &[String], defaults: &[(&str, &[(&str, &str)])]) -> Result<Vec<Point>> {
    if points.is_empty() {
        return Ok(defaults
            .iter()
            .map(|(n, sets)| {
                (
                    n.to_string(),
                    sets.iter()
                        .map(|(k, v)| (k.to_string(), v.to_string()))
                        .collect(),
                )
            })
            .collect());
    }
    points
        .iter()
        .map(|s| {
            let (name, rest) = s.split_once(':').with_context(|| {
                format!("invalid --point {s}: expected name:key=value,key=value")
            })?;
            let sets = rest
                .split(',')
                .filter(|x| !x.is_empty())
                .map(|kv| {
                    kv.split_once('=')
                        .map(|(k, v)| (k.to_string(), v.to_string()))
                        .with_context(|| format!("invalid --point {s}: {kv} is not key=value"))
                })
                .collect::<Result<Vec<_>>>()?;
            Ok((name.to_string(), sets))
        })
        .collect()
}

/// The points as the library's borrowed form.
fn borrow_points(parsed: &[Point]) -> Vec<(&str, Vec<(&str, &str)>)> {
    parsed
        .iter()
        .map(|(n, sets)| {
            (
                n.as_str(),
                sets.iter().map(|(k, v)| (k.as_str(), v.as_str())).collect(),
            )
        })
        .collect()
}

/// `uav-isac bench train`.
fn bench_train(runs: usize, scale: f64) -> Result<()> {
    anyhow::ensure!(
        runs >= 1 && scale > 0.0 && scale <= 1000.0,
        "--runs must be >= 1 and --scale in (0, 1000]"
    );
    let pool = rayon::ThreadPoolBuilder::new().num_threads(1).build()?;
    pool.install(|| -> Result<()> {
        for (name, value) in benches::train_report(&SystemParams::default(), scale, runs)? {
            println!("{name} {value}");
        }
        Ok(())
    })
}

/// `uav-isac bench checkpoint`.
fn bench_checkpoint(transitions: usize, runs: usize, dir: PathBuf) -> Result<()> {
    anyhow::ensure!(
        (1..=100_000_000).contains(&transitions) && runs >= 1,
        "--transitions must be in 1..=100000000 and --runs >= 1"
    );
    let (bytes, write_s, read_s) =
        benches::checkpoint_io(&SystemParams::default(), transitions, runs, &dir)?;
    println!("checkpoint_bytes {bytes}");
    println!("checkpoint_write_s {write_s:.3}");
    println!("checkpoint_read_s {read_s:.3}");
    Ok(())
}

/// `uav-isac bench env`.
fn bench_env(steps: usize, runs: usize) -> Result<()> {
    anyhow::ensure!(steps >= 1 && runs >= 1, "--steps and --runs must be >= 1");
    for (name, params) in benches::env_points() {
        let rate = benches::env_steps_per_s(&params, steps, runs)?;
        println!("{name} {rate:.0}");
    }
    Ok(())
}

/// `bench learn`: every (point, seed) run on its own thread, then the Markdown table.
fn bench_learn(a: LearnArgs) -> Result<()> {
    use uav_isac::learn_bench::{frame, reference_levels, run_all, table, BenchPoint};
    let algo = a.algo;
    anyhow::ensure!(
        (1..=1000).contains(&a.seeds),
        "invalid --seeds {}: valid range 1..=1000",
        a.seeds
    );
    anyhow::ensure!(
        !a.budgets.is_empty() && a.budgets.iter().all(|b| *b > 0.0 && b.is_finite()),
        "invalid --budgets: one or more finite core-second values > 0"
    );
    anyhow::ensure!(
        a.test_episodes <= 100_000,
        "invalid --test-episodes {}: valid range 0..=100000",
        a.test_episodes
    );
    let labels = if a.points.is_empty() {
        vec![
            "default".into(),
            "sigma_req_m=0.1".into(),
            "k_users=15".into(),
        ]
    } else {
        a.points.clone()
    };
    let mut points = Vec::new();
    for label in &labels {
        points.push(BenchPoint::parse(label).with_context(|| format!("--point {label}"))?);
    }
    let mut runs = Vec::new();
    for bp in &points {
        for seed in 0..a.seeds as u64 {
            // A configuration without validation (Algorithm 1) is scored at the defaults'
            // validation points, which do not change its training.
            let mut learner = hyper_config(a.hp_file.as_deref(), &a.hp, algo)?;
            if !learner.validation().enabled() {
                learner.validation_mut().every_episodes =
                    algo.default_config().validation().every_episodes;
            }
            let cfg = run_config(learner, bp.params.clone(), a.max_episodes, seed)?;
            runs.push((bp.label.clone(), cfg));
        }
    }
    let jobs = a
        .jobs
        .unwrap_or_else(|| std::thread::available_parallelism().map_or(1, |n| n.get()));
    anyhow::ensure!(jobs >= 1, "invalid --jobs 0: must be >= 1");
    let budget = a.budgets.iter().cloned().fold(0.0, f64::max);
    eprintln!(
        "bench learn: {} runs of {} on {jobs} threads, up to {budget:.0} core-s each",
        runs.len(),
        algo.name()
    );
    let results = run_all(&runs, budget, a.test_episodes, jobs)?;
    if let Some(path) = &a.out {
        io::write_parquet(path, &mut frame(&results)?, &[])?;
    }
    if a.test_episodes == 0 {
        println!("validation scores only: see --out");
        return Ok(());
    }
    let levels: Vec<[(f64, f64); 2]> = points
        .iter()
        .map(|bp| reference_levels(&bp.params, a.test_episodes))
        .collect::<uav_isac::Result<_>>()?;
    let seeds: Vec<u64> = (0..a.seeds as u64).collect();
    print!(
        "{}",
        table(algo.name(), &points, &seeds, &a.budgets, &results, &levels)
    );
    Ok(())
}
