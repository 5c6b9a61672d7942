//! `uav-isac verify`: committed jobs rerun and compared, or two results directories'
//! tables compared.

use anyhow::Result;

use std::path::Path;

use crate::cli::args::*;
use uav_isac::sweep::job::Layout;
use uav_isac::sweep::verify::{compare_dirs, draw_done, jobs_by_id, verify_job};

/// `uav-isac verify`: one line per job (or table), then `identical=I differ=D`; non-zero exit
/// on any difference or on a job that could not be rerun.
pub fn verify(a: VerifyArgs) -> Result<()> {
    if let Some(b) = a.budget_s {
        anyhow::ensure!(
            b.is_finite() && b > 0.0,
            "invalid --budget-s {b}: must be a positive number of seconds"
        );
    }
    match &a.against {
        Some(other) => verify_against(&a.results, other),
        None => verify_jobs(&a),
    }
}

/// `verify --against DIR`: every table of both directories compared.
fn verify_against(results: &Path, other: &Path) -> Result<()> {
    let (mut identical, mut differ) = (0usize, 0usize);
    for (name, difference) in compare_dirs(results, other)? {
        match difference {
            None => {
                identical += 1;
                println!("identical {name}");
            }
            Some(d) => {
                differ += 1;
                println!("DIFFERS {name}: {d}");
            }
        }
    }
    println!("identical={identical} differ={differ}");
    anyhow::ensure!(differ == 0, "{differ} table(s) differ");
    Ok(())
}

/// `verify [--job ID ...] [--sample N]`: committed jobs rerun from their specifications.
fn verify_jobs(a: &VerifyArgs) -> Result<()> {
    let layout = Layout::new(&a.results);
    let specs = jobs_by_id(&a.sweeps)?;
    let chosen: Vec<String> = if a.jobs.is_empty() {
        let d = draw_done(&layout, a.sample, a.seed, a.budget_s)?;
        if d.external > 0 {
            println!(
                "external={}: evaluations of schemes declared in {} (evaluated outside uav-isac, not rerun)",
                d.external,
                uav_isac::schemes::external::path(&a.results).display()
            );
        }
        let within = a.budget_s.map_or(String::new(), |b| {
            format!(" (recorded cost <= {b} core-seconds)")
        });
        println!(
            "record={} done={} eligible={}{within}",
            a.results.display(),
            d.done,
            d.eligible
        );
        d.require_some(&layout, a.sample, a.budget_s)?
    } else {
        a.jobs.clone()
    };
    let scratch = std::env::temp_dir().join(format!("uav-isac-verify-{}", std::process::id()));
    let (mut identical, mut differ, mut unverifiable) = (0usize, 0usize, 0usize);
    for id in &chosen {
        let Some(job) = specs.jobs.get(id) else {
            unverifiable += 1;
            let why = specs
                .describe_skipped()
                .map_or(String::new(), |s| format!(" ({s})"));
            println!(
                "UNVERIFIABLE {id}: no sweep file in {} defines this job at any profile{why}",
                a.sweeps.display()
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
                let now = started.elapsed().as_secs_f64();
                println!(
                    "identical {id} {} ({recorded}, now {now:.1} s)",
                    job.label()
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
