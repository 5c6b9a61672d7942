//! `sweep --slurm`: the Slurm submission path of the command line.

use anyhow::{Context, Result};

use super::args::SlurmArgs;
use super::runtime::checkpoint_interval;
use uav_isac::sweep::job::Layout;

/// `sweep --slurm`: writes the scripts and submits them or prints the commands; with
/// `--dry-run` only prints the scripts.
pub fn submit_slurm(
    exp: &uav_isac::sweep::expand::Expanded,
    file: &std::path::Path,
    profile: &str,
    layout: &Layout,
    a: &SlurmArgs,
    checkpoint_every: f64,
    dry_run: bool,
) -> Result<()> {
    use uav_isac::sweep::slurm;
    checkpoint_interval(checkpoint_every)?;
    let opts = slurm::SlurmOptions {
        partition: a.partition.clone(),
        account: a.account.clone(),
        extra: a.sbatch_arg.clone(),
        time: a.time.clone(),
        cpus_per_task: a.cpus_per_task,
        max_parallel: a.max_parallel,
        shards: a.shards,
        checkpoint_every_s: checkpoint_every,
        signal_lead_s: a.signal_lead,
        binary: std::env::current_exe().context("locating the uav-isac binary")?,
        workdir: std::env::current_dir().context("reading the working directory")?,
    };
    let plan = slurm::plan(exp, file, profile, layout, &opts)?;
    let summary = format!(
        "sweep={} profile={profile} shards={} array_tasks={} pending_jobs={}",
        exp.name,
        plan.n_shards,
        plan.tasks.len(),
        plan.pending_jobs
    );
    if dry_run {
        println!(
            "# {}
{}",
            plan.array_path().display(),
            plan.array_script
        );
        println!(
            "# {}
{}",
            plan.collect_path().display(),
            plan.collect_script
        );
        println!("{summary}");
        return Ok(());
    }
    slurm::write(&plan)?;
    println!("wrote {}", plan.array_path().display());
    println!("wrote {}", plan.collect_path().display());
    println!("{summary}");
    if a.submit {
        let (array, collect) = slurm::submit(&plan)?;
        if let Some(id) = array {
            println!("array_job={id}");
        }
        println!("collect_job={collect}");
        println!("logs: {}", plan.logs().display());
    } else {
        for c in slurm::commands(&plan) {
            println!("{c}");
        }
    }
    Ok(())
}
