//! Which jobs of an expanded sweep a command runs, and the checks before any of them runs: the
//! `--only-schemes` / `--only-kinds` selection, done jobs of another epoch (stale), and
//! trainings this machine cannot run. The `sweep` command and the Python package share them.

use std::collections::HashSet;

use super::exec::shard_jobs;
use super::job::{JobKind, Layout};
use super::Expanded;
use crate::error::{Error, Result};
use crate::schemes::Scheme;

/// A subset of a sweep's jobs by scheme and by kind (empty: no restriction).
#[derive(Debug, Clone, Default)]
pub struct Selection {
    /// Only the jobs of these schemes.
    pub schemes: Vec<Scheme>,
    /// Only the jobs of these kinds.
    pub kinds: Vec<JobKind>,
}

/// The jobs of `exp` that `sel` keeps (`origin` names the sweep file in errors), and how many
/// of them wait for a training that is neither done nor selected (those are left out: they
/// would only fail). An error when nothing is left.
pub fn select(
    exp: &Expanded,
    sel: &Selection,
    layout: &Layout,
    origin: &str,
) -> Result<(Expanded, usize)> {
    let mut run = exp.clone();
    if !sel.schemes.is_empty() {
        run.jobs
            .retain(|j| sel.schemes.iter().any(|s| s.name() == j.spec.scheme));
        if run.jobs.is_empty() {
            let names: Vec<&str> = sel.schemes.iter().map(|s| s.name()).collect();
            return Err(Error::param(
                "--only-schemes",
                names.join(","),
                format!("{origin} has none of these schemes"),
            ));
        }
    }
    let mut waiting = 0;
    if !sel.kinds.is_empty() {
        run.jobs.retain(|j| sel.kinds.contains(&j.spec.kind));
        let ids: HashSet<String> = run.jobs.iter().map(|j| j.id.clone()).collect();
        let before = run.jobs.len();
        run.jobs.retain(|j| match &j.spec.depends_on {
            Some(dep) => ids.contains(dep) || layout.is_done(dep),
            None => true,
        });
        waiting = before - run.jobs.len();
        if run.jobs.is_empty() {
            let names: Vec<&str> = sel.kinds.iter().map(|k| k.name()).collect();
            return Err(Error::param(
                "--only-kinds",
                names.join(","),
                format!("{origin} has no jobs of these kinds ready to run"),
            ));
        }
    }
    Ok((run, waiting))
}

/// The done jobs of `sweeps` (within `shard`) that ran at another model epoch or another
/// epoch of their scheme, as `id label`.
pub fn stale_jobs(
    sweeps: &[Expanded],
    layout: &Layout,
    shard: Option<(usize, usize)>,
) -> Vec<String> {
    sweeps
        .iter()
        .flat_map(|e| shard_jobs(&e.jobs, shard))
        .filter(|j| layout.is_stale(j))
        .map(|j| format!("{} {}", j.id, j.label()))
        .collect()
}

/// Refuses stale jobs (before any work) unless they are to be rerun (`rerun`).
pub fn refuse_stale(stale: &[String], rerun: bool) -> Result<()> {
    if stale.is_empty() || rerun {
        return Ok(());
    }
    Err(Error::param(
        "record",
        format!("{} stale job(s)", stale.len()),
        format!(
            "done job(s) ran at another model epoch than this build's ({}) or at another epoch \
             of their scheme, e.g. {}: rerun them with --rerun-stale (the physics or a scheme \
             changed since; CHANGELOG.md says how)",
            uav_isac_sim::MODEL_EPOCH,
            stale[..stale.len().min(3)].join("; ")
        ),
    ))
}

/// Refuses a training of `exp` (within `shard`) that this machine cannot run and that is to
/// run (not done, or `force`), naming the sweep file `origin`, the profile and the job.
pub fn refuse_untrainable(
    exp: &Expanded,
    layout: &Layout,
    shard: Option<(usize, usize)>,
    force: bool,
    origin: &str,
) -> Result<()> {
    for job in shard_jobs(&exp.jobs, shard) {
        let to_run = force || !layout.is_done(&job.id);
        if let Some(learner) = job.spec.learner.as_ref().filter(|_| to_run) {
            learner.validate().map_err(|e| {
                Error::yaml(
                    origin,
                    format!("at profile {}: {}: {e}", exp.profile, job.label()),
                )
            })?;
        }
    }
    Ok(())
}
