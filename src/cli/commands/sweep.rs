//! The subcommands of the experiment record: `sweep`, `collect`, `summary`, `docs` and
//! `figures`.

use anyhow::Result;

use crate::cli::args::*;
use crate::cli::runtime::*;
use crate::cli::slurm::submit_slurm;
use uav_isac::sweep::collect::collect as collect_sweep;
use uav_isac::sweep::exec::{describe, parse_shard, run_sweep, shard_jobs, ExecOptions};
use uav_isac::sweep::job::Layout;
use uav_isac::sweep::plan::plan;
use uav_isac::sweep::select::{refuse_stale, refuse_untrainable, select, stale_jobs, Selection};
use uav_isac::sweep::{Expanded, SweepFile};

/// `uav-isac sweep`.
pub fn sweep(a: SweepArgs) -> Result<()> {
    let layout = Layout::new(&a.results);
    let selection = Selection {
        schemes: a.only_schemes.clone(),
        kinds: a.only_kinds.clone(),
    };
    // Every file is resolved before anything runs: a bad one fails the command up front.
    // `full` keeps every job for the merged tables; `sweeps` holds the jobs to run.
    let (mut sweeps, mut full) = (Vec::new(), Vec::new());
    for file in &a.files {
        let origin = file.display().to_string();
        let exp = SweepFile::load(file)?.expand(&a.profile, &origin)?;
        let (run, waiting) = select(&exp, &selection, &layout, &origin)?;
        if waiting > 0 {
            eprintln!(
                "{origin}: {waiting} job(s) of these kinds wait for a training that is not done; left pending"
            );
        }
        sweeps.push(run);
        full.push(exp);
    }
    if a.slurm.slurm {
        anyhow::ensure!(
            a.shard.is_none(),
            "--slurm and --shard are exclusive: the array's tasks pick their shards"
        );
        anyhow::ensure!(
            a.files.len() == 1,
            "--slurm takes one sweep file ({} given): one job array per sweep",
            a.files.len()
        );
        return submit_slurm(
            &sweeps[0],
            &a.files[0],
            &a.profile,
            &layout,
            &a.slurm,
            a.checkpoint_every,
            a.dry_run,
        );
    }
    let shard = a.shard.as_deref().map(parse_shard).transpose()?;
    let jobs = match a.jobs {
        Some(0) => anyhow::bail!("invalid --jobs 0: must be >= 1"),
        Some(n) => n,
        None => std::thread::available_parallelism()
            .map(|n| n.get())
            .unwrap_or(1),
    };
    anyhow::ensure!(
        a.progress_every.is_finite() && a.progress_every >= 0.0,
        "invalid --progress-every {}: must be a number of seconds >= 0",
        a.progress_every
    );
    if a.dry_run {
        for exp in &sweeps {
            for line in describe(exp, &layout, shard) {
                println!("{line}");
            }
            let p = plan(&shard_jobs(&exp.jobs, shard), &layout, a.force);
            println!(
                "jobs={} done={} pending={} failed={} stale={} profile={} sweep={}",
                p.total, p.done, p.pending, p.failed, p.stale, a.profile, exp.name
            );
        }
        return Ok(());
    }
    refuse_stale(
        &stale_jobs(&sweeps, &layout, shard),
        a.force || a.rerun_stale,
    )?;
    for (exp, file) in sweeps.iter().zip(&a.files) {
        refuse_untrainable(exp, &layout, shard, a.force, &file.display().to_string())?;
    }
    let opts = ExecOptions {
        jobs,
        force: a.force,
        shard,
        progress: a.progress,
        progress_every: std::time::Duration::from_secs_f64(a.progress_every),
        checkpoint: checkpoint_options(a.checkpoint_every)?,
    };
    let mut failures = Vec::new();
    for (i, exp) in sweeps.iter().enumerate() {
        let what = format!("sweep {} of {}", i + 1, sweeps.len());
        if let Some(failure) = run_one(exp, &full[i], &what, &layout, &opts, &a)? {
            failures.push(failure);
        }
    }
    anyhow::ensure!(
        failures.is_empty(),
        "{}; see {}/failed/",
        failures.join("; "),
        a.results.display()
    );
    Ok(())
}

/// Runs one selected sweep `exp` (its stale jobs first under `--rerun-stale`), merges the
/// tables of `full` when every job had its turn, and prints the plan and the summary; the
/// failures' line, if any failed.
fn run_one(
    exp: &Expanded,
    full: &Expanded,
    what: &str,
    layout: &Layout,
    opts: &ExecOptions,
    a: &SweepArgs,
) -> Result<Option<String>> {
    let (shard, profile) = (opts.shard, &a.profile);
    let p = plan(&shard_jobs(&exp.jobs, shard), layout, opts.force);
    let failed_before = if p.failed > 0 {
        format!(", {} failed before", p.failed)
    } else {
        String::new()
    };
    eprintln!(
        "plan: {what} ({}, profile {profile}): {} jobs, {} done, {} pending ({} trainings{failed_before}); {}",
        exp.name,
        p.total,
        p.done,
        p.pending,
        p.pending_trainings,
        p.describe_cost(opts.jobs),
    );
    if a.rerun_stale && !opts.force {
        let mut again = exp.clone();
        again.jobs.retain(|j| layout.is_stale(j));
        if !again.jobs.is_empty() {
            let forced = ExecOptions {
                force: true,
                ..opts.clone()
            };
            let q = plan(&shard_jobs(&again.jobs, shard), layout, true);
            eprintln!("rerunning {} stale job(s) of {}", q.pending, exp.name);
            let s = run_sweep(&again, layout, &forced, &q)?;
            anyhow::ensure!(
                s.ok() && s.interrupted.is_empty(),
                "sweep {}: rerunning its stale jobs failed or was interrupted",
                exp.name
            );
        }
    }
    let summary = run_sweep(exp, layout, opts, &p)?;
    // A shard's tables would be partial: `collect` merges once every shard is done. So would a
    // sweep a stop request interrupted: its tables stay as they were.
    let not_done = if shard.is_none() && summary.interrupted.is_empty() {
        let collected = collect_sweep(full, layout)?;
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
    if summary.ok() {
        return Ok(None);
    }
    for (id, label, msg) in &summary.failed {
        eprintln!("failed: {label} {id}: {msg}");
    }
    Ok(Some(format!(
        "sweep {}: {} job(s) failed and {} were running elsewhere",
        exp.name,
        summary.failed.len(),
        summary.claimed_elsewhere.len()
    )))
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
