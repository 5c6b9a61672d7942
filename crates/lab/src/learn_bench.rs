//! The time-to-quality benchmark (`uav-isac bench learn`): how good a learned policy is after a
//! given number of core-seconds of training. Each run validates periodically (its
//! configuration's `validation`, on the validation episodes) and, at each validation point,
//! the policy the run would return if stopped there is scored on the evaluation episodes
//! 100…199. For each budget the score of the last validation point within the budget is
//! reported, as a mean over training seeds with the 95 % interval across them, beside KF-RAND
//! on the same episodes. Test scores never feed back into training.

use polars::prelude::*;
use rayon::prelude::*;

use crate::error::{Error, Result};
use crate::results::columns::bench_learn as b;
use crate::schemes::Scheme;
use uav_isac_rl::agents::policy::LearnedPolicy;
use uav_isac_rl::agents::run::train;
use uav_isac_rl::agents::run_config::RunConfig;
use uav_isac_rl::agents::train::EpisodeRecord;
use uav_isac_rl::Result as RlResult;
use uav_isac_sim::baselines::Policy;
use uav_isac_sim::env::IsacEnv;
use uav_isac_sim::episode::{eval_seeds, run_episode};
use uav_isac_sim::params::SystemParams;
use uav_isac_sim::stats::{ci95_half_width, mean};

/// One scored validation point of one run.
#[derive(Debug, Clone, PartialEq)]
pub struct LearnPoint {
    /// The grid point's label (e.g. `default`, `sigma_req_m=0.1`).
    pub point: String,
    /// The run's training seed.
    pub train_seed: u64,
    /// Training episodes done at this validation point.
    pub episode: usize,
    /// Core-seconds of training (validation included) at this point.
    pub cpu_s: f64,
    /// Validation AoI of the current policy.
    pub val_aoi: f64,
    /// Mean AoI on the evaluation episodes of the policy the run returns from here.
    pub test_aoi: f64,
}

/// A grid point to benchmark: a label and its system parameters.
#[derive(Debug, Clone)]
pub struct BenchPoint {
    /// The point's label (`default`, `name=value,...`).
    pub label: String,
    /// Its system parameters.
    pub params: SystemParams,
}

impl BenchPoint {
    /// `default`, or `name=value` assignments separated by commas, over the default parameters.
    pub fn parse(label: &str) -> Result<Self> {
        let sets: Vec<&str> = if label == "default" {
            vec![]
        } else {
            label.split(',').map(str::trim).collect()
        };
        Ok(BenchPoint {
            label: label.to_string(),
            params: SystemParams::default().with_overrides(&sets)?,
        })
    }
}

/// The AoI of `policy` on each evaluation episode 100, 101, …, on the calling thread.
fn episode_aoi(
    env: &mut IsacEnv,
    policy: &mut dyn Policy,
    episodes: usize,
) -> uav_isac_sim::Result<Vec<f64>> {
    eval_seeds(episodes)
        .into_iter()
        .map(|seed| Ok(run_episode(env, policy, seed, |_| {})?.mean_aoi))
        .collect()
}

/// Trains the run `cfg` until its core-seconds exceed `budget_s` (or its episodes end),
/// scoring every validation point on `test_episodes` evaluation episodes (0: validation
/// scores only, for tuning).
pub fn run_one(
    label: &str,
    cfg: &RunConfig,
    budget_s: f64,
    test_episodes: usize,
) -> Result<Vec<LearnPoint>> {
    let mut env = IsacEnv::new(cfg.params.clone())?;
    let n = cfg.params.n_slots as f64;
    let mut points = Vec::new();
    let mut probe = |r: &EpisodeRecord, policy: &mut LearnedPolicy| -> RlResult<bool> {
        points.push(LearnPoint {
            point: label.to_string(),
            train_seed: cfg.seed,
            episode: r.episode + 1,
            cpu_s: r.cpu_s,
            val_aoi: -r.eval_return / n,
            test_aoi: if test_episodes == 0 {
                f64::NAN
            } else {
                mean(&episode_aoi(&mut env, policy, test_episodes)?)
            },
        });
        Ok(r.cpu_s >= budget_s)
    };
    train(cfg, &mut |_| {}, None, Some(&mut probe))?;
    Ok(points)
}

/// Runs every (point, seed) pair on `jobs` threads, one run per thread.
pub fn run_all(
    runs: &[(String, RunConfig)],
    budget_s: f64,
    test_episodes: usize,
    jobs: usize,
) -> Result<Vec<LearnPoint>> {
    let pool = rayon::ThreadPoolBuilder::new()
        .num_threads(jobs)
        .build()
        .map_err(Error::pool)?;
    let per_run: Vec<Result<Vec<LearnPoint>>> = pool.install(|| {
        runs.par_iter()
            .with_max_len(1)
            .map(|(label, cfg)| run_one(label, cfg, budget_s, test_episodes))
            .collect()
    });
    let mut all = Vec::new();
    for r in per_run {
        all.extend(r?);
    }
    Ok(all)
}

/// The score of a run at `budget_s`: the last point within the budget (None if the run's
/// first validation came later).
pub fn at_budget(points: &[LearnPoint], budget_s: f64) -> Option<&LearnPoint> {
    points.iter().rfind(|p| p.cpu_s <= budget_s)
}

/// A baseline's mean AoI and 95 % half-width over the evaluation episodes at `params`.
pub fn baseline_level(scheme: &str, params: &SystemParams, episodes: usize) -> Result<(f64, f64)> {
    let mut env = IsacEnv::new(params.clone())?;
    let scheme: Scheme = scheme.parse()?;
    let aoi = episode_aoi(&mut env, scheme.baseline()?.as_mut(), episodes)?;
    Ok((mean(&aoi), ci95_half_width(&aoi)))
}

/// The reference levels a learning-budget table shows beside the learners: KF-RAND's and
/// KF-GREEDY's mean AoI and 95 % half-width over `episodes` evaluation episodes at `params`.
pub fn reference_levels(params: &SystemParams, episodes: usize) -> Result<[(f64, f64); 2]> {
    use crate::schemes::{kf_greedy, kf_rand};
    Ok([
        baseline_level(kf_rand::SCHEME.name, params, episodes)?,
        baseline_level(kf_greedy::SCHEME.name, params, episodes)?,
    ])
}

/// The scores of the runs of `seeds` at `point` within `budget_s` (seeds whose first
/// validation came later are left out).
fn budget_scores(results: &[LearnPoint], point: &str, seeds: &[u64], budget_s: f64) -> Vec<f64> {
    seeds
        .iter()
        .filter_map(|&s| {
            let run: Vec<LearnPoint> = results
                .iter()
                .filter(|r| r.point == point && r.train_seed == s)
                .cloned()
                .collect();
            at_budget(&run, budget_s).map(|p| p.test_aoi)
        })
        .collect()
}

fn mean_ci_cell(scores: &[f64]) -> String {
    if scores.is_empty() {
        "–".to_string()
    } else {
        format!("{:.2} ± {:.2}", mean(scores), ci95_half_width(scores))
    }
}

/// A Markdown table: per point and budget, the mean test AoI over training seeds ± the 95 %
/// interval across them (n = seeds that had validated within the budget), and the levels of
/// KF-RAND and KF-GREEDY (`levels[i]` = (KF-RAND, KF-GREEDY) at point i).
pub fn table(
    algo: &str,
    points: &[BenchPoint],
    seeds: &[u64],
    budgets_s: &[f64],
    results: &[LearnPoint],
    levels: &[[(f64, f64); 2]],
) -> String {
    let mut out = format!(
        "| point | budget (core-s) | {algo} AoI (mean ± 95 % CI over seeds) | n | KF-RAND AoI | KF-GREEDY AoI |\n|---|---|---|---|---|---|\n"
    );
    for (bp, [kr, kg]) in points.iter().zip(levels) {
        for &b in budgets_s {
            let scores = budget_scores(results, &bp.label, seeds, b);
            let cell = mean_ci_cell(&scores);
            out.push_str(&format!(
                "| {} | {b:.0} | {cell} | {} | {:.2} ± {:.2} | {:.3} ± {:.3} |\n",
                bp.label,
                scores.len(),
                kr.0,
                kr.1,
                kg.0,
                kg.1
            ));
        }
    }
    out
}

/// The README's form of the result: one row per point (in order of first appearance, with its
/// number of training seeds), one column per budget, and the levels of KF-RAND and KF-GREEDY
/// (`levels[i]` at point i).
pub fn budget_table(
    results: &[LearnPoint],
    budgets_s: &[f64],
    levels: &[[(f64, f64); 2]],
) -> String {
    let labels = point_labels(results);
    let budget_label = |b: f64| {
        if b % 60.0 == 0.0 {
            format!("{:.0} min", b / 60.0)
        } else {
            format!("{b:.0} s")
        }
    };
    let mut out = format!(
        "| point | {} | KF-RAND | KF-GREEDY |\n|---|{}---|---|\n",
        budgets_s
            .iter()
            .map(|&b| budget_label(b))
            .collect::<Vec<_>>()
            .join(" | "),
        "---|".repeat(budgets_s.len())
    );
    for (label, [kr, kg]) in labels.iter().zip(levels) {
        let mut seeds: Vec<u64> = results
            .iter()
            .filter(|r| &r.point == label)
            .map(|r| r.train_seed)
            .collect();
        seeds.sort_unstable();
        seeds.dedup();
        let cells: Vec<String> = budgets_s
            .iter()
            .map(|&b| mean_ci_cell(&budget_scores(results, label, &seeds, b)))
            .collect();
        out.push_str(&format!(
            "| {label} ({} seeds) | {} | {:.2} ± {:.2} | {:.2} ± {:.2} |\n",
            seeds.len(),
            cells.join(" | "),
            kr.0,
            kr.1,
            kg.0,
            kg.1
        ));
    }
    out
}

/// The distinct point labels of `results`, in order of first appearance.
pub fn point_labels(results: &[LearnPoint]) -> Vec<String> {
    let mut labels: Vec<String> = Vec::new();
    for r in results {
        if !labels.contains(&r.point) {
            labels.push(r.point.clone());
        }
    }
    labels
}

/// Reads back a table written by [`frame`] (`bench learn --out`).
pub fn read_points(path: &std::path::Path) -> Result<Vec<LearnPoint>> {
    let t = crate::results::table::Table {
        df: crate::results::parquet::read_parquet(path)?,
        path: path.to_path_buf(),
    };
    let point = t.strs(b::POINT)?;
    let seed = t.f64s(b::TRAIN_SEED)?;
    let episode = t.f64s(b::EPISODE)?;
    let cpu_s = t.f64s(b::CPU_S)?;
    let val_aoi = t.f64s(b::VAL_AOI)?;
    let test_aoi = t.f64s(b::TEST_AOI)?;
    Ok((0..t.height())
        .map(|i| LearnPoint {
            point: point[i].clone(),
            train_seed: seed[i] as u64,
            episode: episode[i] as usize,
            cpu_s: cpu_s[i],
            val_aoi: val_aoi[i],
            test_aoi: test_aoi[i],
        })
        .collect())
}

/// Every scored point as a table (for plots of AoI against core-seconds).
pub fn frame(results: &[LearnPoint]) -> Result<DataFrame> {
    let f = |g: fn(&LearnPoint) -> f64| results.iter().map(g).collect::<Vec<f64>>();
    DataFrame::new_infer_height(vec![
        Column::new(
            b::POINT.into(),
            results.iter().map(|r| r.point.clone()).collect::<Vec<_>>(),
        ),
        Column::new(
            b::TRAIN_SEED.into(),
            results
                .iter()
                .map(|r| r.train_seed as i64)
                .collect::<Vec<_>>(),
        ),
        Column::new(
            b::EPISODE.into(),
            results.iter().map(|r| r.episode as i64).collect::<Vec<_>>(),
        ),
        Column::new(b::CPU_S.into(), f(|r| r.cpu_s)),
        Column::new(b::VAL_AOI.into(), f(|r| r.val_aoi)),
        Column::new(b::TEST_AOI.into(), f(|r| r.test_aoi)),
    ])
    .map_err(|e| Error::table("<bench learn>", e))
}

#[cfg(test)]
mod tests {
    use super::*;

    fn point(seed: u64, cpu_s: f64, test_aoi: f64) -> LearnPoint {
        LearnPoint {
            point: "p".into(),
            train_seed: seed,
            episode: 0,
            cpu_s,
            val_aoi: f64::NAN,
            test_aoi,
        }
    }

    #[test]
    fn a_budget_takes_the_last_point_within_it() {
        let run = [point(0, 1.0, 5.0), point(0, 2.0, 4.0), point(0, 3.5, 3.0)];
        assert_eq!(at_budget(&run, 0.5), None);
        assert_eq!(at_budget(&run, 2.0).unwrap().test_aoi, 4.0);
        assert_eq!(at_budget(&run, 3.0).unwrap().test_aoi, 4.0);
        assert_eq!(at_budget(&run, 9.0).unwrap().test_aoi, 3.0);
    }

    #[test]
    fn the_table_averages_over_seeds_with_their_interval() {
        let bp = BenchPoint {
            label: "p".into(),
            params: SystemParams::default(),
        };
        let results = [point(0, 1.0, 2.0), point(1, 1.0, 4.0), point(1, 5.0, 1.0)];
        let levels = [[(2.5, 0.1), (1.2, 0.01)]];
        let t = table("sac", &[bp], &[0, 1], &[2.0, 0.5], &results, &levels);
        // Budget 2: seeds score 2 and 4 → mean 3, t(1) · sd / √2 = 12.706 · 1.414 / 1.414.
        assert!(
            t.contains("| p | 2 | 3.00 ± 12.71 | 2 | 2.50 ± 0.10 | 1.200 ± 0.010 |"),
            "{t}"
        );
        assert!(t.contains("| p | 0 | – | 0 |"), "{t}");
    }
}
