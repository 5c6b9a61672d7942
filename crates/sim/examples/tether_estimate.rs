//! The radar's tether on the AoI lower bound at points no sweep uses (docs/MODEL.md, "The
//! radar's tether"): per point, the bound without it (`bound`, what the record's rows hold),
//! the proven tethered bound (`uav_isac_sim::bound::tether`), and beside it an estimate, not a
//! proof, of what a perfectly tight c₁ would give (the largest point certificate over a 10 m
//! grid of positions in each slot's region: a proven capacity at each grid point, the
//! continuum between them not covered), to show how much of the tether the proof keeps. Also
//! the slots per episode where the tether binds (c₁ < c), and how many episodes' searches
//! finished within their node budget (an unfinished one is still a proven bound).
//!
//! Validation episodes only (seeds 2³² + i; never the evaluation seeds 100–199). Run:
//! `cargo run --release -p uav-isac-sim --example tether_estimate`; writes
//! results/tuning/tether_estimate.tsv.

use std::fmt::Write as _;

use uav_isac_sim::bound::dof::{DofModel, DofSolver};
use uav_isac_sim::bound::tether::{episode_bound_tethered, least_aoi_tethered, tether_radius_m};
use uav_isac_sim::bound::{capacities, least_aoi, Budget};
use uav_isac_sim::env::IsacEnv;
use uav_isac_sim::params::SystemParams;
use uav_isac_sim::physics::Xy;

const EPISODES: u64 = 10;
const VALIDATION_SEED: u64 = 1 << 32;
const GRID_M: f64 = 10.0;

/// Points no sweep file uses.
fn points() -> Vec<(&'static str, SystemParams)> {
    let at = |k, sigma| SystemParams {
        k_users: k,
        sigma_req_m: sigma,
        ..SystemParams::default()
    };
    vec![
        ("k_users=7", at(7, 1.0)),
        ("k_users=11", at(11, 1.0)),
        ("k_users=14", at(14, 1.0)),
        ("k_users=7 sigma_req_m=0.3", at(7, 0.3)),
        ("k_users=7 sigma_req_m=3", at(7, 3.0)),
    ]
}

fn tether_radius(env: &IsacEnv) -> f64 {
    tether_radius_m(env.params(), env.derived()).expect("constant RCS, line of sight")
}

/// The estimate of c₁[n] (index n − 1), at most `c[n]`: over the positions reachable by
/// slot n within `radius + step` of the target in slot n − 1, the largest capacity at the
/// points of a 10 m grid (each point's capacity is proven; the continuum between them is not
/// covered).
fn estimated_capacities(env: &IsacEnv, c: &[usize], radius: f64) -> Vec<usize> {
    let (p, dv) = (env.params(), env.derived());
    let (start, path, step) = (env.uav(), env.target_path().to_vec(), dv.uav_step_max_m);
    let mut solver = DofSolver::new(DofModel::new(dv, p.mx, p.my, p.altitude_m, env.users()));
    let n_cells = (p.area_m / GRID_M).ceil() as usize;
    let dist = |q: Xy, t: Xy| (q[0] - t[0]).hypot(q[1] - t[1]);
    let mut grid: Vec<(Xy, usize)> = Vec::new();
    for i in 0..n_cells {
        for j in 0..n_cells {
            let q = [(i as f64 + 0.5) * GRID_M, (j as f64 + 0.5) * GRID_M];
            if path.iter().any(|&t| dist(q, t) <= radius + step) {
                let upper = solver.point(q, 30).upper;
                grid.push((q, solver.model().capacity(upper)));
            }
        }
    }
    (1..=p.n_slots)
        .map(|n| {
            if n <= 2 {
                return c[n - 1];
            }
            let t = path[n - 2];
            let reach = n as f64 * step;
            let best = grid
                .iter()
                .filter(|&&(q, _)| dist(q, start) <= reach && dist(q, t) <= radius + step)
                .map(|g| g.1)
                .max()
                .unwrap_or(0);
            best.min(c[n - 1])
        })
        .collect()
}

fn main() {
    let mut out = String::from(
        "point\ttether_radius_m\tbound\ttethered_estimate\ttethered_proven\tslots_tether_binds\tsearch_finished\n",
    );
    for (name, params) in points() {
        let mut env = IsacEnv::new(params.clone()).unwrap();
        let radius = tether_radius(&env);
        let (mut b, mut t, mut tp, mut binds, mut finished) = (0.0, 0.0, 0.0, 0usize, 0);
        for i in 0..EPISODES {
            env.reset_episode(VALIDATION_SEED + i);
            let (p, dv) = (env.params().clone(), env.derived().clone());
            let c = capacities(&p, &dv, env.uav(), env.users(), &Budget::default());
            let estimated = estimated_capacities(&env, &c, radius);
            t += least_aoi_tethered(p.k_users, &c, &estimated, Budget::default().search_nodes).0;
            let (proven, c1, done) =
                episode_bound_tethered(&mut env, VALIDATION_SEED + i, &Budget::default());
            binds += c.iter().zip(&c1).filter(|(a, b)| a > b).count();
            b += least_aoi(p.k_users, &c);
            tp += proven;
            finished += done as usize;
        }
        let n = EPISODES as f64;
        let line = format!(
            "{name}\t{radius:.1}\t{:.4}\t{:.4}\t{:.4}\t{:.2}\t{finished}/{EPISODES}",
            b / n,
            t / n,
            tp / n,
            binds as f64 / n
        );
        println!("{line}");
        writeln!(out, "{line}").unwrap();
    }
    let path = concat!(
        env!("CARGO_MANIFEST_DIR"),
        "/../../results/tuning/tether_estimate.tsv"
    );
    std::fs::write(path, out).unwrap();
}
