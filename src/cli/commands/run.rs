//! The subcommands that act on one environment, policy or run: `params`, `evaluate`, `train`,
//! `trace`, `animate` and `pendulum`.

use anyhow::{Context, Result};

use super::hyper_config;
use crate::cli::args::*;
use crate::cli::runtime::*;
use uav_isac::agents::driver::{evaluate_returns, Hooks};
use uav_isac::agents::policy::PolicyFile;
use uav_isac::agents::run::run_config;
use uav_isac::agents::train::EpisodeRecord;
use uav_isac::env::pendulum::Pendulum;
use uav_isac::episode::summarize;
use uav_isac::eval::{episodes_frame, Actor};
use uav_isac::results::parquet as io;
use uav_isac::runs::{checkpoint_path, train_to_dir};
use uav_isac::{trace as traces, SystemParams};

/// Evaluation episodes of the Pendulum validation use seeds 1e9, 1e9 + 1, … (never trained on).
const PENDULUM_EVAL_SEED: u64 = 1_000_000_000;

/// `uav-isac params`.
pub fn params(a: ParamsArgs) -> Result<()> {
    let ParamsArgs { p } = a;
    print!("{}", p.resolve()?.to_annotated_yaml());
    Ok(())
}

/// `uav-isac evaluate`.
pub fn evaluate(a: EvaluateArgs) -> Result<()> {
    let EvaluateArgs {
        scheme,
        policy,
        episodes,
        validation,
        holdout,
        final_policy,
        settings,
        out,
        threads,
        p,
    } = a;
    anyhow::ensure!(
        (1..=100_000).contains(&episodes),
        "invalid --episodes {episodes}: valid range 1..=100000"
    );
    let seeds = if validation {
        uav_isac::agents::validation::validation_seeds(episodes)
    } else if holdout {
        uav_isac::agents::validation::holdout_seeds(episodes)
    } else {
        uav_isac::episode::eval_seeds(episodes)
    };
    if let Some(path) = &out {
        anyhow::ensure!(
            path.extension().is_some_and(|e| e == "parquet"),
            "--out {}: expected a .parquet file name",
            path.display()
        );
    }
    let pool = rayon::ThreadPoolBuilder::new()
        .num_threads(threads.unwrap_or(0))
        .build()
        .context("building the thread pool")?;
    let which = if final_policy {
        PolicyFile::Final
    } else {
        PolicyFile::Returned
    };
    let (actor, sets) = Actor::with_assignments(
        scheme,
        policy.as_deref(),
        which,
        settings.as_deref(),
        &p.sets,
    )?;
    let p = ParamArgs { sets, ..p };
    let params = p.resolve_over(actor.base_params())?;
    let stats = pool.install(|| actor.evaluate_on(&params, &seeds))?;
    let name = scheme.name();
    let (mean, ci) = summarize(&stats);
    if let Some(path) = out {
        let mut df = episodes_frame(name, &stats)?;
        io::write_parquet(
            &path,
            &mut df,
            &[(uav_isac::results::meta::PARAMS, params.to_yaml())],
        )?;
        println!("wrote {} episodes to {}", stats.len(), path.display());
    }
    println!("scheme={name} episodes={}", stats.len());
    println!("mean_aoi={mean:.6} ci95={ci:.6}");
    Ok(())
}

/// `uav-isac train`.
pub fn train(a: TrainArgs) -> Result<()> {
    let TrainArgs {
        algo,
        episodes,
        seed,
        out,
        hp,
        hp_file,
        progress,
        checkpoint_every,
        p,
    } = a;
    let ckpt = checkpoint_options(checkpoint_every)?;
    let params = p.resolve()?;
    let learner = hyper_config(hp_file.as_deref(), &hp, algo)?;
    let cfg = run_config(learner, params, episodes, seed)?;
    let bar = progress_bar(progress, episodes as u64);
    if checkpoint_path(&out).exists() {
        eprintln!("resuming from {}", checkpoint_path(&out).display());
    }
    let mut recent = std::collections::VecDeque::new();
    let mut on_episode = |r: &EpisodeRecord| {
        recent.push_back(r.episode_return);
        if recent.len() > 20 {
            recent.pop_front();
        }
        let m = recent.iter().sum::<f64>() / recent.len() as f64;
        bar.set_message(format!(
            "return(20) {m:.1}  AoI {:.2}",
            -m / cfg.params.n_slots as f64
        ));
        bar.inc(1);
        if bar.is_hidden() && (r.episode + 1).is_multiple_of(50) {
            eprintln!(
                "episode {} steps {} mean return(20) {m:.2} ({:.0} s)",
                r.episode + 1,
                r.env_steps,
                r.wall_s
            );
        }
    };
    let outcome = train_to_dir(&cfg, &out, &mut on_episode, &ckpt)?;
    bar.finish_and_clear();
    if let Some(e) = outcome.resumed_at {
        println!("resumed_at_episode={e}");
    }
    let last: Vec<f64> = outcome
        .records
        .iter()
        .rev()
        .take(50)
        .map(|r| -r.episode_return / cfg.params.n_slots as f64)
        .collect();
    println!(
        "wrote {}/policy.safetensors, final_policy.safetensors, config.yaml, curve.parquet",
        out.display()
    );
    println!("train_mean_aoi_last50={:.4}", uav_isac::stats::mean(&last));
    Ok(())
}

/// `uav-isac trace`.
pub fn trace(a: TraceArgs) -> Result<()> {
    let TraceArgs {
        scheme,
        policy,
        seed,
        out,
        p,
    } = a;
    let (actor, sets) = Actor::with_assignments(
        scheme,
        policy.as_deref(),
        PolicyFile::Returned,
        None,
        &p.sets,
    )?;
    let p = ParamArgs { sets, ..p };
    let params = p.resolve_over(actor.base_params())?;
    actor.check_params(&params)?;
    let mut df = traces::trace_episode(&params, actor.make()?.as_mut(), seed)?;
    io::write_parquet(
        &out,
        &mut df,
        &[(uav_isac::results::meta::PARAMS, params.to_yaml())],
    )?;
    println!("wrote {} rows to {}", df.height(), out.display());
    Ok(())
}

/// `uav-isac animate`.
pub fn animate(a: AnimateArgs) -> Result<()> {
    let AnimateArgs {
        scheme,
        policy,
        seed,
        fps,
        still,
        out,
        p,
    } = a;
    // The output's kind follows --still; its extension must say the same, before any work.
    let ext = out
        .extension()
        .map(|e| e.to_string_lossy().to_lowercase())
        .unwrap_or_default();
    let want = if still.is_some() { "png" } else { "gif" };
    anyhow::ensure!(
        ext == want,
        "--out {}: {} writes a .{want} file (got {}){}",
        out.display(),
        if still.is_some() {
            "--still"
        } else {
            "an animation"
        },
        if ext.is_empty() {
            "no extension".to_string()
        } else {
            format!(".{ext}")
        },
        if still.is_some() {
            ""
        } else {
            "; add --still SLOT for one PNG frame"
        }
    );
    let learned = scheme.iter().filter(|s| s.is_learned()).count();
    anyhow::ensure!(
        learned == policy.len(),
        "give one --policy DIR per learned --scheme ({learned} learned, {} --policy)",
        policy.len()
    );
    let mut dirs = policy.iter();
    let mut panels = Vec::new();
    for s in scheme {
        let dir = if s.is_learned() { dirs.next() } else { None };
        panels.push((s, Actor::load(s, dir.map(|d| d.as_path()))?));
    }
    let base = panels
        .iter()
        .find(|(s, _)| s.is_learned())
        .map_or_else(SystemParams::default, |(_, a)| a.base_params());
    let params = p.resolve_over(base)?;
    let output = match still {
        Some(slot) => uav_isac::animate::Output::Still { slot },
        None => uav_isac::animate::Output::Gif { fps },
    };
    let frames = uav_isac::animate::animate(&panels, &params, seed, output, &out)?;
    println!("wrote {frames} frames to {}", out.display());
    Ok(())
}

/// `uav-isac pendulum`.
pub fn pendulum(a: PendulumArgs) -> Result<()> {
    let PendulumArgs {
        algo,
        steps,
        seed,
        hp,
    } = a;
    anyhow::ensure!(
        (1..=100_000_000).contains(&steps),
        "invalid --steps {steps}: valid range 1..=100000000"
    );
    let mut env = Pendulum::default();
    let mut last = std::time::Instant::now();
    let mut log = |r: &EpisodeRecord| {
        if last.elapsed().as_secs_f64() > 5.0 {
            last = std::time::Instant::now();
            eprintln!(
                "episode {} steps {} return {:.1} ({:.0} s)",
                r.episode, r.env_steps, r.episode_return, r.wall_s
            );
        }
    };
    let learner = algo.default_config().with_assignments(&hp)?;
    let hooks = Hooks {
        on_episode: &mut log,
        checkpointing: None,
        probe: None,
    };
    // The trained agent's deterministic policy, as `evaluate` runs a saved one.
    let mut policy = learner.train(&env, steps, seed, hooks)?.agent.policy();
    let returns = evaluate_returns(&mut env, 10, PENDULUM_EVAL_SEED, |o, a| policy.act(o, a))?;
    let (m, ci) = (
        uav_isac::stats::mean(&returns),
        uav_isac::stats::ci95_half_width(&returns),
    );
    println!(
        "algo={} steps={steps} seed={seed} eval_episodes=10 ci95={ci:.3}",
        algo.name()
    );
    println!("mean_return={m:.3}");
    Ok(())
}
