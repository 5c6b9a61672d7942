//! One function per subcommand: each takes its typed arguments, resolves them once and calls
//! the library; printing is the only thing done here.

use std::path::PathBuf;

use anyhow::{Context, Result};

use super::args::*;
use super::slurm::submit_slurm;
use uav_isac::agents::driver::{evaluate_returns, Hooks};
use uav_isac::agents::policy::PolicyFile;
use uav_isac::agents::run::run_config;
use uav_isac::agents::train::EpisodeRecord;
use uav_isac::agents::{Algo, AlgoConfig};
use uav_isac::env::pendulum::Pendulum;
use uav_isac::episode::summarize;
use uav_isac::eval::{episodes_frame, Actor};
use uav_isac::results::parquet as io;
use uav_isac::runs::{checkpoint_path, train_to_dir};
use uav_isac::sweep::collect::collect as collect_sweep;
use uav_isac::sweep::exec::{describe, parse_shard, run_sweep, shard_jobs, ExecOptions};
use uav_isac::sweep::job::Layout;
use uav_isac::sweep::plan::plan;
use uav_isac::sweep::SweepFile;
use uav_isac::{bench as benches, trace as traces, SystemParams};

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
    let actor = Actor::load_file(scheme, policy.as_deref(), which)?;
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
    let actor = Actor::load(scheme, policy.as_deref())?;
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

/// `uav-isac sweep`.
pub fn sweep(a: SweepArgs) -> Result<()> {
    let SweepArgs {
        files,
        profile,
        jobs,
        results,
        force,
        dry_run,
        shard,
        only_schemes,
        progress,
        progress_every,
        checkpoint_every,
        slurm,
    } = a;
    // Every file is resolved before anything runs: a bad one fails the command up front.
    // `full` keeps every job for the merged tables; `sweeps` holds the jobs to run.
    let (mut sweeps, mut full) = (Vec::new(), Vec::new());
    for file in &files {
        let sweep = SweepFile::load(file)?;
        let exp = sweep.expand(&profile, &file.display().to_string())?;
        let mut run = exp.clone();
        if !only_schemes.is_empty() {
            run.jobs
                .retain(|j| only_schemes.iter().any(|s| s.name() == j.spec.scheme));
            anyhow::ensure!(
                !run.jobs.is_empty(),
                "--only-schemes {}: {} has none of these schemes",
                only_schemes
                    .iter()
                    .map(|s| s.name())
                    .collect::<Vec<_>>()
                    .join(","),
                file.display()
            );
        }
        sweeps.push(run);
        full.push(exp);
    }
    let layout = Layout::new(&results);
    if slurm.slurm {
        anyhow::ensure!(
            shard.is_none(),
            "--slurm and --shard are exclusive: the array's tasks pick their shards"
        );
        anyhow::ensure!(
            files.len() == 1,
            "--slurm takes one sweep file ({} given): one job array per sweep",
            files.len()
        );
        return submit_slurm(
            &sweeps[0],
            &files[0],
            &profile,
            &layout,
            &slurm,
            checkpoint_every,
            dry_run,
        );
    }
    let shard = shard.as_deref().map(parse_shard).transpose()?;
    let jobs = match jobs {
        Some(0) => anyhow::bail!("invalid --jobs 0: must be >= 1"),
        Some(n) => n,
        None => std::thread::available_parallelism()
            .map(|n| n.get())
            .unwrap_or(1),
    };
    anyhow::ensure!(
        progress_every.is_finite() && progress_every >= 0.0,
        "invalid --progress-every {progress_every}: must be a number of seconds >= 0"
    );
    if dry_run {
        for exp in &sweeps {
            for line in describe(exp, &layout, shard) {
                println!("{line}");
            }
            let p = plan(&shard_jobs(&exp.jobs, shard), &layout, force);
            println!(
                "jobs={} done={} pending={} failed={} profile={profile} sweep={}",
                p.total, p.done, p.pending, p.failed, exp.name
            );
        }
        return Ok(());
    }
    // A training this machine cannot run (bf16 without AMX) is refused before any work.
    for (exp, file) in sweeps.iter().zip(&files) {
        for job in shard_jobs(&exp.jobs, shard) {
            if let Some(learner) = job
                .spec
                .learner
                .as_ref()
                .filter(|_| force || !layout.is_done(&job.id))
            {
                learner.validate().with_context(|| {
                    format!("{} at profile {profile}: {}", file.display(), job.label())
                })?;
            }
        }
    }
    let checkpoint = checkpoint_options(checkpoint_every)?;
    let opts = ExecOptions {
        jobs,
        force,
        shard,
        progress,
        progress_every: std::time::Duration::from_secs_f64(progress_every),
        checkpoint,
    };
    let mut failures = Vec::new();
    for (i, exp) in sweeps.iter().enumerate() {
        let p = plan(&shard_jobs(&exp.jobs, shard), &layout, force);
        eprintln!(
            "plan: sweep {} of {} ({}, profile {profile}): {} jobs, {} done, {} pending ({} trainings{}); {}",
            i + 1,
            sweeps.len(),
            exp.name,
            p.total,
            p.done,
            p.pending,
            p.pending_trainings,
            if p.failed > 0 {
                format!(", {} failed before", p.failed)
            } else {
                String::new()
            },
            p.describe_cost(jobs),
        );
        let summary = run_sweep(exp, &layout, &opts, &p)?;
        // A shard's tables would be partial: `collect` merges once every shard is done. So
        // would a sweep a stop request interrupted: its tables stay as they were.
        let not_done = if shard.is_none() && summary.interrupted.is_empty() {
            let collected = collect_sweep(&full[i], &layout)?;
            for line in collected.lines() {
                println!("{line}");
            }
            collected.missing.to_string()
        } else {
            "n/a".to_string()
        };
        println!(
            "sweep={} profile={profile} ran={} already_done={} failed={} claimed_elsewhere={} interrupted={} not_done={not_done}",
            exp.name,
            summary.ran.len(),
            summary.already_done,
            summary.failed.len(),
            summary.claimed_elsewhere.len(),
            summary.interrupted.len(),
        );
        if !summary.interrupted.is_empty() {
            return Err(SweepInterrupted(format!(
                "{} job(s) left by a stop request (trainings checkpointed); run the same command again to resume",
                summary.interrupted.len()
            ))
            .into());
        }
        if !summary.ok() {
            for (id, label, msg) in &summary.failed {
                eprintln!("failed: {label} {id}: {msg}");
            }
            failures.push(format!(
                "sweep {}: {} job(s) failed and {} were running elsewhere",
                exp.name,
                summary.failed.len(),
                summary.claimed_elsewhere.len()
            ));
        }
    }
    anyhow::ensure!(
        failures.is_empty(),
        "{}; see {}/failed/",
        failures.join("; "),
        results.display()
    );
    Ok(())
}

/// `uav-isac collect`.
pub fn collect(a: CollectArgs) -> Result<()> {
    let CollectArgs {
        file,
        profile,
        results,
        require_complete,
    } = a;
    let sweep = SweepFile::load(&file)?;
    let exp = sweep.expand(&profile, &file.display().to_string())?;
    let collected = collect_sweep(&exp, &Layout::new(&results))?;
    for line in collected.lines() {
        println!("{line}");
    }
    println!("missing_jobs={}", collected.missing);
    anyhow::ensure!(
        !require_complete || collected.missing == 0,
        "{} job(s) of sweep {} are not done; failures are in {}/failed/",
        collected.missing,
        exp.name,
        results.display()
    );
    Ok(())
}

/// `uav-isac summary`.
pub fn summary(a: SummaryArgs) -> Result<()> {
    let SummaryArgs {
        sweep,
        param,
        results,
    } = a;
    let t = uav_isac::results::table::Table::sweep_eval(&results, &sweep)?;
    print!("{}", uav_isac::figures::data::aoi_markdown(&t, &param)?);
    Ok(())
}

/// `uav-isac docs`.
pub fn docs(a: DocsArgs) -> Result<()> {
    let DocsArgs {
        files,
        results,
        check,
    } = a;
    let mut stale = Vec::new();
    for f in &files {
        for line in uav_isac::docs::refresh_file(f, &results, check)? {
            stale.push(format!("{}:{line}", f.display()));
        }
    }
    match (check, stale.is_empty()) {
        (_, true) => println!("generated tables up to date"),
        (false, false) => println!("rewrote tables at {}", stale.join(", ")),
        (true, false) => anyhow::bail!(
            "generated tables out of date at {} (run `uav-isac docs`)",
            stale.join(", ")
        ),
    }
    Ok(())
}

/// `uav-isac figures`.
pub fn figures(a: FiguresArgs) -> Result<()> {
    let FiguresArgs {
        results,
        out,
        only,
        strict,
    } = a;
    let done = uav_isac::figures::render_available(&results, &out, only.as_deref())?;
    for f in &done.written {
        println!("wrote {}", f.display());
    }
    for (name, e) in &done.skipped {
        eprintln!("not drawn: {name}: {e}");
    }
    anyhow::ensure!(
        !done.written.is_empty() || done.skipped.is_empty(),
        "no figure could be drawn from {}",
        results.display()
    );
    anyhow::ensure!(
        !strict || done.skipped.is_empty(),
        "{} figure(s) not drawn (--strict)",
        done.skipped.len()
    );
    Ok(())
}

/// `uav-isac verify`: one line per job (or table), then `identical=I differ=D`; non-zero exit
/// on any difference or on a job that could not be rerun.
pub fn verify(a: VerifyArgs) -> Result<()> {
    use uav_isac::sweep::verify::{
        compare_tables, done_job_ids, draw, is_external, jobs_by_id, verify_job,
    };
    let VerifyArgs {
        sample,
        seed,
        budget_s,
        jobs,
        results,
        sweeps,
        against,
    } = a;
    if let Some(b) = budget_s {
        anyhow::ensure!(
            b.is_finite() && b > 0.0,
            "invalid --budget-s {b}: must be a positive number of seconds"
        );
    }
    let (mut identical, mut differ, mut unverifiable) = (0usize, 0usize, 0usize);
    if let Some(other) = against {
        let tables = |dir: &PathBuf| -> Result<Vec<String>> {
            let mut names: Vec<String> = std::fs::read_dir(dir)
                .with_context(|| format!("{}: cannot list the results directory", dir.display()))?
                .filter_map(|e| e.ok())
                .map(|e| e.file_name().to_string_lossy().into_owned())
                .filter(|n| n.ends_with(".parquet") && !n.starts_with('.'))
                .collect();
            names.sort();
            Ok(names)
        };
        let (ours, theirs) = (tables(&results)?, tables(&other)?);
        for name in ours
            .iter()
            .chain(theirs.iter().filter(|n| !ours.contains(n)))
        {
            let (a, b) = (results.join(name), other.join(name));
            match (a.exists(), b.exists()) {
                (true, true) => match compare_tables(&a, &b) {
                    Ok(None) => {
                        identical += 1;
                        println!("identical {name}");
                    }
                    Ok(Some(d)) => {
                        differ += 1;
                        println!("DIFFERS {name}: {d}");
                    }
                    Err(e) => {
                        differ += 1;
                        println!("DIFFERS {name}: {e}");
                    }
                },
                (present_here, _) => {
                    differ += 1;
                    let missing = if present_here { &other } else { &results };
                    println!("DIFFERS {name}: not in {}", missing.display());
                }
            }
        }
        println!("identical={identical} differ={differ}");
        anyhow::ensure!(differ == 0, "{differ} table(s) differ");
        return Ok(());
    }
    let layout = Layout::new(&results);
    let specs = jobs_by_id(&sweeps)?;
    let chosen: Vec<String> = if jobs.is_empty() {
        let declared = uav_isac::schemes::external::declared(&results)?;
        let (external, done): (Vec<String>, Vec<String>) = done_job_ids(&layout)?
            .into_iter()
            .partition(|id| is_external(&layout, id, &declared));
        if !external.is_empty() {
            println!(
                "external={}: evaluations of schemes declared in {} (evaluated outside uav-isac, not rerun)",
                external.len(),
                uav_isac::schemes::external::path(&results).display()
            );
        }
        let eligible: Vec<&String> = done
            .iter()
            .filter(|id| match budget_s {
                None => true,
                Some(b) => layout.recorded_cost_s(id).is_some_and(|c| c <= b),
            })
            .collect();
        println!(
            "record={} done={} eligible={}{}",
            results.display(),
            done.len(),
            eligible.len(),
            budget_s.map_or(String::new(), |b| format!(
                " (recorded cost <= {b} core-seconds)"
            ))
        );
        let eligible: Vec<String> = eligible.into_iter().cloned().collect();
        // A check that reran nothing has confirmed nothing: say so, and fail.
        anyhow::ensure!(
            !eligible.is_empty() && sample > 0,
            "nothing to verify: {} of {} done job(s) of {} are eligible{} and --sample is {sample}",
            eligible.len(),
            done.len(),
            results.display(),
            budget_s.map_or(String::new(), |b| format!(" at --budget-s {b}"))
        );
        draw(&eligible, sample, seed)
    } else {
        jobs
    };
    let scratch = std::env::temp_dir().join(format!("uav-isac-verify-{}", std::process::id()));
    for id in &chosen {
        let Some(job) = specs.jobs.get(id) else {
            unverifiable += 1;
            let why = specs
                .describe_skipped()
                .map_or(String::new(), |s| format!(" ({s})"));
            println!(
                "UNVERIFIABLE {id}: no sweep file in {} defines this job at any profile{why}",
                sweeps.display()
            );
            continue;
        };
        let _ = std::fs::remove_dir_all(&scratch);
        let started = std::time::Instant::now();
        let recorded = layout
            .recorded_cost_s(id)
            .map_or("no recorded cost".into(), |c| format!("recorded {c:.1} s"));
        match verify_job(job, &layout, &scratch) {
            Ok(None) => {
                identical += 1;
                println!(
                    "identical {id} {} ({recorded}, now {:.1} s)",
                    job.label(),
                    started.elapsed().as_secs_f64()
                );
            }
            Ok(Some(d)) => {
                differ += 1;
                println!("DIFFERS {id} {}: {d}", job.label());
            }
            Err(e) => {
                unverifiable += 1;
                println!("UNVERIFIABLE {id} {}: {e}", job.label());
            }
        }
    }
    let _ = std::fs::remove_dir_all(&scratch);
    if unverifiable > 0 {
        println!("unverifiable={unverifiable}");
    }
    println!("identical={identical} differ={differ}");
    anyhow::ensure!(
        differ == 0 && unverifiable == 0,
        "{differ} job(s) differ from the record, {unverifiable} could not be rerun"
    );
    Ok(())
}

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
            points,
            no_timing,
        } => {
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
            let parsed: Vec<(String, Vec<(String, String)>)> = if points.is_empty() {
                benches::PLANNER_VALIDATION_POINTS
                    .iter()
                    .map(|(n, sets)| {
                        (
                            n.to_string(),
                            sets.iter()
                                .map(|(k, v)| (k.to_string(), v.to_string()))
                                .collect(),
                        )
                    })
                    .collect()
            } else {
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
                                    .with_context(|| {
                                        format!("invalid --point {s}: {kv} is not key=value")
                                    })
                            })
                            .collect::<Result<Vec<_>>>()?;
                        Ok((name.to_string(), sets))
                    })
                    .collect::<Result<Vec<_>>>()?
            };
            let borrowed: Vec<(&str, Vec<(&str, &str)>)> = parsed
                .iter()
                .map(|(n, sets)| {
                    (
                        n.as_str(),
                        sets.iter().map(|(k, v)| (k.as_str(), v.as_str())).collect(),
                    )
                })
                .collect();
            for line in benches::planners(&cfg, episodes, &borrowed, !no_timing)? {
                println!("{line}");
            }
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
    use uav_isac::learn_bench::{baseline_level, frame, run_all, table, BenchPoint};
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
    let level = |s: &str, bp: &BenchPoint| baseline_level(s, &bp.params, a.test_episodes);
    let levels: Vec<[(f64, f64); 2]> = points
        .iter()
        .map(|bp| Ok([level("kf-rand", bp)?, level("kf-greedy", bp)?]))
        .collect::<uav_isac::Result<_>>()?;
    let seeds: Vec<u64> = (0..a.seeds as u64).collect();
    print!(
        "{}",
        table(algo.name(), &points, &seeds, &a.budgets, &results, &levels)
    );
    Ok(())
}

/// An algorithm's hyperparameters: its defaults, then `--hp-file`, then the `--hp`
/// assignments.
fn hyper_config(
    hp_file: Option<&std::path::Path>,
    hp: &[String],
    algo: Algo,
) -> Result<AlgoConfig> {
    let base = match hp_file {
        Some(path) => AlgoConfig::from_file(algo, path)?,
        None => algo.default_config(),
    };
    Ok(base.with_assignments(hp)?)
}
