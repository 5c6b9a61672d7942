//! What a sweep will cost before it runs: its jobs done, failed and pending, and the
//! core-seconds each pending job should take, estimated from the costs that finished jobs of
//! the same kind, scheme, budget and number of users recorded in the results directory.

use std::collections::BTreeMap;

use super::job::{Job, JobKind, Layout};
use super::verify::done_job_ids;
use crate::results::meta;
use crate::results::parquet::read_parquet_key_values;

/// The jobs of a sweep by status, with the estimated cost of the pending ones.
#[derive(Debug, Clone, Default)]
pub struct Plan {
    /// Jobs in all.
    pub total: usize,
    /// Jobs done (stale ones included).
    pub done: usize,
    /// Done jobs of another model epoch (`Layout::is_stale`).
    pub stale: usize,
    /// Pending jobs whose last attempt failed (`failed/<id>.txt`).
    pub failed: usize,
    /// Jobs not done.
    pub pending: usize,
    /// Trainings among them.
    pub pending_trainings: usize,
    /// Estimated core-seconds of each pending job (a job with no finished like it gets the
    /// median estimate of its kind, else one second).
    pub cost_s: BTreeMap<String, f64>,
    /// Pending jobs whose estimate comes from finished jobs like them.
    pub estimated: usize,
    /// Pending jobs with no finished job of their kind to price them from (one second each in
    /// `cost_s`, a placeholder for weighing progress, not an estimate).
    pub unpriced: usize,
}

impl Plan {
    /// The estimated core-seconds of all pending jobs.
    pub fn pending_cost_s(&self) -> f64 {
        self.cost_s.values().sum()
    }
}

/// What makes two jobs cost alike: kind, scheme, episodes and number of users.
type CostKey = (String, String, usize, Option<u64>);

fn key_of(kind: &str, scheme: &str, episodes: usize, k_users: Option<u64>) -> CostKey {
    (kind.to_string(), scheme.to_string(), episodes, k_users)
}

/// The recorded costs of every done job of `layout` by cost key (jobs without a recorded cost
/// or a readable specification left out).
fn recorded_costs(layout: &Layout) -> BTreeMap<CostKey, Vec<f64>> {
    let mut costs: BTreeMap<CostKey, Vec<f64>> = BTreeMap::new();
    for id in done_job_ids(layout).unwrap_or_default() {
        let Ok(kv) = read_parquet_key_values(&layout.result(&id)) else {
            continue;
        };
        let get = |k: &str| {
            kv.iter()
                .find(|(key, _)| key == k)
                .and_then(|(_, v)| v.clone())
        };
        let (Some(spec), Some(cost)) = (get(meta::JOB_SPEC), get(meta::COST_S)) else {
            continue;
        };
        let (Ok(spec), Ok(cost)) = (uav_isac_sim::yaml::parse_value(&spec), cost.parse::<f64>())
        else {
            continue;
        };
        let text = |v: &uav_isac_sim::yaml::Value| v.as_str().unwrap_or_default().to_string();
        let key = key_of(
            &text(&spec["kind"]),
            &text(&spec["scheme"]),
            spec["episodes"].as_u64().unwrap_or(0) as usize,
            spec["params"]["k_users"].as_u64(),
        );
        costs.entry(key).or_default().push(cost);
    }
    costs
}

fn median(v: &mut [f64]) -> Option<f64> {
    if v.is_empty() {
        return None;
    }
    v.sort_by(f64::total_cmp);
    Some(v[v.len() / 2])
}

/// The plan of `jobs` (a sweep's, or one shard's) over `layout`.
pub fn plan(jobs: &[Job], layout: &Layout, force: bool) -> Plan {
    let mut costs = recorded_costs(layout);
    let mut by_kind: BTreeMap<String, Vec<f64>> = BTreeMap::new();
    for ((kind, ..), v) in &costs {
        by_kind.entry(kind.clone()).or_default().extend(v);
    }
    let kind_median: BTreeMap<String, f64> = by_kind
        .into_iter()
        .filter_map(|(k, mut v)| median(&mut v).map(|m| (k, m)))
        .collect();
    let mut p = Plan {
        total: jobs.len(),
        ..Plan::default()
    };
    for job in jobs {
        if !force && layout.is_done(&job.id) {
            p.done += 1;
            p.stale += layout.is_stale(job) as usize;
            continue;
        }
        p.pending += 1;
        if layout.failed(&job.id).exists() {
            p.failed += 1;
        }
        if job.spec.kind == JobKind::Train {
            p.pending_trainings += 1;
        }
        let kind = job.spec.kind.name();
        let key = key_of(
            kind,
            &job.spec.scheme,
            job.spec.episodes,
            Some(job.spec.params.k_users as u64),
        );
        let like = costs.get_mut(&key).and_then(|v| median(v));
        if like.is_some() {
            p.estimated += 1;
        }
        let fallback = kind_median.get(kind).copied();
        if like.is_none() && fallback.is_none() {
            p.unpriced += 1;
        }
        let cost = like.or(fallback).unwrap_or(1.0);
        p.cost_s.insert(job.id.clone(), cost);
    }
    p
}

impl Plan {
    /// The plan line's estimate in words: the core-time of the pending jobs, and on `workers`
    /// workers, with how much of it is priced from finished jobs like them.
    pub fn describe_cost(&self, workers: usize) -> String {
        if self.pending == 0 {
            return "nothing to run".into();
        }
        if self.unpriced == self.pending {
            return "cost unknown (no finished job in the results directory to price it from)"
                .into();
        }
        let cost = self.pending_cost_s();
        let mut text = format!(
            "estimated {} of one core, about {} on {} worker(s) ({} of {} pending priced from finished jobs like them",
            show_duration(cost),
            show_duration(cost / workers.min(self.pending).max(1) as f64),
            workers,
            self.estimated,
            self.pending,
        );
        if self.unpriced > 0 {
            text += &format!(", {} not priced", self.unpriced);
        }
        text + ")"
    }
}

/// Seconds as a person reads them: `42 s`, `12 min`, `3.4 h`.
pub fn show_duration(s: f64) -> String {
    let s = if s > 0.0 { s } else { 0.0 };
    if s < 90.0 {
        format!("{s:.0} s")
    } else if s < 5400.0 {
        format!("{:.0} min", s / 60.0)
    } else {
        format!("{:.1} h", s / 3600.0)
    }
}
