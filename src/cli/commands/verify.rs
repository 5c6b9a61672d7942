//! `uav-isac verify`: committed jobs rerun and compared, or two results directories'
//! tables compared.

use anyhow::Result;

use crate::cli::args::*;
use uav_isac::sweep::job::Layout;

/// `uav-isac verify`: one line per job (or table), then `identical=I differ=D`; non-zero exit
/// on any difference or on a job that could not be rerun.
pub fn verify(a: VerifyArgs) -> Result<()> {
    use uav_isac::sweep::verify::{
        compare_dirs, done_job_ids, draw, is_external, jobs_by_id, verify_job,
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
        for (name, difference) in compare_dirs(&results, &other)? {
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
