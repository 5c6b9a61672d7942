//! The tidy tables of a sweep, merged from its per-job results:
//! `<name>.parquet` (one row per job and evaluation episode), `<name>_curves.parquet` (training
//! curves) and `<name>_traces.parquet` (per-slot traces, when the sweep asks for them). Every
//! swept parameter is a column; every file carries the crate version, the git commit when known
//! and the sweep specification as key-value metadata.

use std::path::PathBuf;

use polars::prelude::*;

use super::expand::Expanded;
use super::job::{JobKind, Layout};
use crate::error::{Error, Result};
use crate::results::columns::job as columns;
use crate::results::{crate_version, meta, migrate, SweepTable};
use uav_isac_sim::yaml::Value;

/// Paths written and jobs not (yet) done.
#[derive(Debug, Clone, Default)]
pub struct Collected {
    /// Tables written.
    pub written: Vec<PathBuf>,
    /// Tables that already held what the merge gives (left untouched).
    pub unchanged: Vec<PathBuf>,
    /// Tables left as they were because rewriting them would drop the rows of jobs whose
    /// files are absent here (with how many such jobs): a merge never loses what it cannot
    /// rebuild.
    pub kept: Vec<(PathBuf, usize)>,
    /// Jobs of the sweep that are not done.
    pub missing: usize,
}

impl Collected {
    /// One line per table: `wrote`, `unchanged` or `kept` (with why).
    pub fn lines(&self) -> Vec<String> {
        let mut lines: Vec<String> = self
            .written
            .iter()
            .map(|p| format!("wrote {}", p.display()))
            .collect();
        lines.extend(
            self.unchanged
                .iter()
                .map(|p| format!("unchanged {}", p.display())),
        );
        lines.extend(self.kept.iter().map(|(p, n)| {
            format!(
                "kept {} as it is: it holds rows of {n} job(s) whose files are not in this results directory",
                p.display()
            )
        }));
        lines
    }
}

/// The job ids a merged table holds (empty when there is no such table or it cannot be read).
fn table_job_ids(path: &std::path::Path) -> std::collections::BTreeSet<String> {
    crate::results::parquet::read_parquet(path)
        .ok()
        .and_then(|df| {
            let ids = df.column(columns::JOB_ID).ok()?.str().ok()?.clone();
            Some(ids.iter().flatten().map(str::to_string).collect())
        })
        .unwrap_or_default()
}

/// The commit of the working directory's git checkout, when there is one.
pub fn git_commit() -> Option<String> {
    let out = std::process::Command::new("git")
        .args(["rev-parse", "HEAD"])
        .output()
        .ok()?;
    out.status
        .success()
        .then(|| String::from_utf8_lossy(&out.stdout).trim().to_string())
}

/// A grid value as a table cell: numbers as f64, everything else as its inline YAML.
enum Cell {
    Num(f64),
    Text(String),
}

fn cell(v: &Value) -> Cell {
    match v.as_f64() {
        Some(x) => Cell::Num(x),
        None => Cell::Text(uav_isac_sim::yaml::to_inline(v)),
    }
}

/// The swept parameters that some grid point gives a value that is not a number (a `null`
/// among numbers, a name): their columns are text at every point, so that every job's frame
/// has the same column types.
fn text_columns(exp: &Expanded) -> std::collections::BTreeSet<String> {
    exp.points
        .values()
        .flatten()
        .filter(|(_, v)| matches!(cell(v), Cell::Text(_)))
        .map(|(name, _)| name.clone())
        .collect()
}

/// Adds constant columns (job id, scheme, seed, swept parameters) to one job's frame; the
/// swept parameters of `text` as their inline YAML.
fn annotate(
    df: &mut DataFrame,
    exp: &Expanded,
    text: &std::collections::BTreeSet<String>,
    id: &str,
    path: &std::path::Path,
) -> Result<()> {
    let h = df.height();
    let job = exp
        .merged_jobs()
        .find(|j| j.id == id)
        .expect("job of this sweep");
    let mut cols = vec![
        Column::new(columns::JOB_ID.into(), vec![id; h]),
        Column::new(
            columns::TRAIN_SEED.into(),
            vec![
                if job.spec.depends_on.is_some() || job.spec.kind == JobKind::Train {
                    job.spec.seed as i64
                } else {
                    -1
                };
                h
            ],
        ),
    ];
    // Evaluation frames carry their scheme already.
    if !matches!(job.spec.kind, JobKind::Eval | JobKind::Holdout) {
        cols.push(Column::new(
            columns::SCHEME.into(),
            vec![job.spec.scheme.as_str(); h],
        ));
    }
    if let Some(point) = exp.points.get(id) {
        for (name, v) in point {
            let as_text = || vec![uav_isac_sim::yaml::to_inline(v); h];
            cols.push(match cell(v) {
                Cell::Num(_) if text.contains(name) => Column::new(name.as_str().into(), as_text()),
                Cell::Num(x) => Column::new(name.as_str().into(), vec![x; h]),
                Cell::Text(t) => Column::new(name.as_str().into(), vec![t; h]),
            });
        }
    }
    for c in cols {
        df.with_column(c).map_err(|e| Error::table(path, e))?;
    }
    Ok(())
}

/// Merges the done jobs of `exp` into `<root>/<name>*.parquet`, with the evaluations of the
/// external schemes `<root>/external.yaml` declares for this sweep.
pub fn collect(exp: &Expanded, layout: &Layout) -> Result<Collected> {
    let declared = crate::schemes::external::declared(&layout.root)?;
    let exp = &exp.clone().with_external(&declared);
    let mut out = Collected::default();
    let mut meta = vec![
        (meta::CRATE_VERSION, crate_version()),
        (meta::SWEEP, exp.name.clone()),
        (meta::SWEEP_SPEC, exp.spec_yaml.clone()),
        (meta::PROFILE, exp.profile.clone()),
    ];
    if let Some(c) = git_commit() {
        meta.push((meta::GIT_COMMIT, c));
    }
    let text = text_columns(exp);
    for table in SweepTable::ALL {
        let kind = match table {
            SweepTable::Eval => JobKind::Eval,
            SweepTable::Curves => JobKind::Train,
            SweepTable::Traces => JobKind::Trace,
            SweepTable::Snapshots => JobKind::Snapshot,
            SweepTable::Holdout => JobKind::Holdout,
        };
        let mut merged: Option<DataFrame> = None;
        let mut any = false;
        let mut absent = Vec::new();
        for job in exp.merged_jobs().filter(|j| j.spec.kind == kind) {
            any = true;
            let path = layout.result(&job.id);
            if !path.exists() {
                out.missing += 1;
                absent.push(job.id.as_str());
                continue;
            }
            let mut df = crate::results::parquet::read_parquet(&path)?;
            if kind == JobKind::Train {
                df = migrate::job_curve(df, &path)?;
            }
            annotate(&mut df, exp, &text, &job.id, &path)?;
            match &mut merged {
                None => merged = Some(df),
                Some(m) => {
                    m.vstack_mut(&df).map_err(|e| Error::table(&path, e))?;
                }
            }
        }
        if let (true, Some(mut df)) = (any, merged) {
            df.rechunk_mut();
            let path = table.path(&layout.root, &exp.name);
            if !absent.is_empty() {
                let held = table_job_ids(&path);
                let lost = absent.iter().filter(|id| held.contains(**id)).count();
                if lost > 0 {
                    out.kept.push((path, lost));
                    continue;
                }
            }
            // A table that already holds these rows is left as it is, so re-merging a
            // finished record (a fresh clone's `make figures`) changes no file.
            if super::verify::file_holds(&path, &df, &meta) {
                out.unchanged.push(path);
                continue;
            }
            crate::results::parquet::write_parquet(&path, &mut df, &meta)?;
            out.written.push(path);
        }
    }
    Ok(out)
}

/// The profile whose jobs `table` (a merged table) holds: its `profile` metadata, or, for a
/// table merged before that entry existed, the one profile at which the sweep specification it
/// records expands to every job id in it (None when several do — a table of baselines alone is
/// the same at every profile with the same evaluation episodes — or none does).
pub fn table_profile(table: &std::path::Path) -> Option<String> {
    use crate::results::parquet::{read_parquet, read_parquet_metadata};
    if let Some(p) = read_parquet_metadata(table, meta::PROFILE).ok().flatten() {
        return Some(p);
    }
    let spec = read_parquet_metadata(table, meta::SWEEP_SPEC)
        .ok()
        .flatten()?;
    let sweep = super::SweepFile::from_str(&spec, &table.display().to_string()).ok()?;
    let df = read_parquet(table).ok()?;
    let ids: std::collections::BTreeSet<String> = df
        .column(columns::JOB_ID)
        .ok()?
        .str()
        .ok()?
        .iter()
        .flatten()
        .map(str::to_string)
        .collect();
    let mut matching = sweep.profiles().into_keys().filter(|p| {
        sweep
            .expand(p, "")
            .is_ok_and(|e| ids.iter().all(|id| e.jobs.iter().any(|j| &j.id == id)))
    });
    let first = matching.next()?;
    matching.next().is_none().then_some(first)
}
