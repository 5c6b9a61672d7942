//! What the bound's budgets buy (`uav_isac_sim::bound::Budget`): per pair of cell budgets
//! (the geometric capacity's, the tether's), the mean proven bound without and with the
//! tether and the seconds of one thread per episode, at points no sweep file uses, on
//! validation episodes (seeds 2³² + i; never the evaluation seeds 100–199). The pairs trade
//! one budget against the other; the record's budgets (`Budget::default()`) are the pair of
//! highest tethered bound at both points whose bound stays within 10 s per episode at K = 15
//! on a free core (`uav-isac bench planners`). Timings are of one thread, comparable within
//! one run of the table only. Run:
//! `cargo run --release -p uav-isac-sim --example tether_budget`; writes
//! results/tuning/tether_budget.tsv.

use std::fmt::Write as _;
use std::time::Instant;

use uav_isac_sim::bound::tether::episode_bound_tethered;
use uav_isac_sim::bound::{episode_bound, Budget};
use uav_isac_sim::env::IsacEnv;
use uav_isac_sim::params::SystemParams;

const EPISODES: u64 = 3;
const VALIDATION_SEED: u64 = 1 << 32;
/// (geometric cells, tether cells).
const PAIRS: [(usize, usize); 4] = [
    (15_000, 60_000),
    (30_000, 40_000),
    (50_000, 20_000),
    (50_000, 40_000),
];

fn main() {
    let mut tsv = String::from(
        "point\tgeo_cells\ttether_cells\tbound\ttethered_proven\tuntethered_s_per_episode\ttethered_s_per_episode\tsearch_finished\n",
    );
    for k in [10, 14] {
        let p = SystemParams {
            k_users: k,
            ..SystemParams::default()
        };
        let mut env = IsacEnv::new(p).expect("valid point");
        let seeds: Vec<u64> = (0..EPISODES).map(|i| VALIDATION_SEED + i).collect();
        for (geo_cells, tether_cells) in PAIRS {
            {
                let budget = Budget {
                    geo_cells,
                    tether_cells,
                    ..Budget::default()
                };
                let t = Instant::now();
                let untethered: f64 = seeds
                    .iter()
                    .map(|&s| episode_bound(&mut env, s, &budget).0)
                    .sum();
                let plain_s = t.elapsed().as_secs_f64() / EPISODES as f64;
                let t = Instant::now();
                let (mut sum, mut finished) = (0.0, 0);
                for &s in &seeds {
                    let (b, _, done) = episode_bound_tethered(&mut env, s, &budget);
                    sum += b;
                    finished += done as usize;
                }
                let secs = t.elapsed().as_secs_f64() / EPISODES as f64;
                let n = EPISODES as f64;
                let line = format!(
                    "k_users={k}\t{geo_cells}\t{tether_cells}\t{:.4}\t{:.4}\t{plain_s:.2}\t{secs:.2}\t{finished}/{EPISODES}",
                    untethered / n,
                    sum / n
                );
                println!("{line}");
                writeln!(tsv, "{line}").unwrap();
            }
        }
    }
    let path = concat!(
        env!("CARGO_MANIFEST_DIR"),
        "/../../results/tuning/tether_budget.tsv"
    );
    std::fs::write(path, tsv).expect("write results/tuning/tether_budget.tsv");
}
