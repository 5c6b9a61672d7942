//! The subcommands of the experiment record: `sweep`, `collect`, `summary`, `docs` and
//! `figures`.

use anyhow::{Context, Result};

use crate::cli::args::*;
use crate::cli::runtime::*;
use crate::cli::slurm::submit_slurm;
use uav_isac::sweep::collect::collect as collect_sweep;
use uav_isac::sweep::exec::{describe, parse_shard, run_sweep, shard_jobs, ExecOptions};
use uav_isac::sweep::job::Layout;
use uav_isac::sweep::plan::plan;
use uav_isac::sweep::SweepFile;

/// `uav-isac sweep`.
pub fn sweep(a: SweepArgs) -> Result<()> {
    let SweepArgs {
        files,
        profile,
        jobs,
        results,
        force,
        rerun_stale,
        dry_run,
        shard,
        only_schemes,
        only_kinds,
        progress,
        progress_every,
        checkpoint_every,
        slurm,
    } = a;
    // Every file is resolved before anything runs: a bad one fails the command up front.
    // `full` keeps every job for the merged tables; `sweeps` holds the jobs to run.
    let layout = Layout::new(&results);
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
        if !only_kinds.is_empty() {
            run.jobs.retain(|j| only_kinds.contains(&j.spec.kind));
            // A job whose training neither is done nor runs now would only fail: it waits.
            let ids: std::collections::HashSet<String> =
                run.jobs.iter().map(|j| j.id.clone()).collect();
            let before = run.jobs.len();
            run.jobs.retain(|j| match &j.spec.depends_on {
                Some(dep) => ids.contains(dep) || layout.is_done(dep),
                None => true,
            });
            if run.jobs.len() < before {
                eprintln!(
                    "{}: {} job(s) of these kinds wait for a training that is not done; left pending",
                    file.display(),
                    before - run.jobs.len()
                );
            }
            anyhow::ensure!(
                !run.jobs.is_empty(),
                "--only-kinds {}: {} has no jobs of these kinds ready to run",
                only_kinds
                    .iter()
                    .map(|k| k.name())
                    .collect::<Vec<_>>()
                    .join(","),
                file.display()
            );
        }
        sweeps.push(run);
        full.push(exp);
    }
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
                "jobs={} done={} pending={} failed={} stale={} profile={profile} sweep={}",
                p.total, p.done, p.pending, p.failed, p.stale, exp.name
            );
        }
        return Ok(());
    }
    // Done jobs of another model epoch may no longer be what the code gives: refused before
    // any work unless they are to be rerun.
    let stale: Vec<String> = sweeps
        .iter()
        .flat_map(|e| shard_jobs(&e.jobs, shard))
        .filter(|j| layout.is_stale(j))
        .map(|j| format!("{} {}", j.id, j.label()))
        .collect();
    anyhow::ensure!(
        stale.is_empty() || force || rerun_stale,
        "{} done job(s) ran at another model epoch than this build's ({}) or at another epoch of \
         their scheme, e.g. {}: rerun them with --rerun-stale (the physics or a scheme changed \
         since; CHANGELOG.md says how)",
        stale.len(),
        uav_isac::MODEL_EPOCH,
        stale[..stale.len().min(3)].join("; ")
    );
    // A training this machine cannot run is refused before any work.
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
        if rerun_stale && !force {
            let mut again = exp.clone();
            again.jobs.retain(|j| layout.is_stale(j));
            if !again.jobs.is_empty() {
                let forced = ExecOptions {
                    force: true,
                    ..opts.clone()
                };
                let q = plan(&shard_jobs(&again.jobs, shard), &layout, true);
                eprintln!("rerunning {} stale job(s) of {}", q.pending, exp.name);
                let s = run_sweep(&again, &layout, &forced, &q)?;
                anyhow::ensure!(
                    s.ok() && s.interrupted.is_empty(),
                    "sweep {}: rerunning its stale jobs failed or was interrupted",
                    exp.name
                );
            }
        }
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
