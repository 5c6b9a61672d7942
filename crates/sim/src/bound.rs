//! A proven lower bound on an episode's time-average AoI (docs/MODEL.md, "The AoI lower
//! bound"): no policy choosing the paper's actions — even one that knows the target's whole
//! path and every user's position in advance — can do better on that episode.
//!
//! Two relaxations, each of which can only lower the optimum:
//! 1. A decoding user's AoI resets to 1 instead of n − g[n−1] ≥ 1 (Eq. aoi_update): sensing
//!    no longer matters, and the radar may get no power.
//! 2. In slot n any set of at most c[n] users may decode, where c[n] is an upper bound on the
//!    size of every set that can meet Γ_th together in slot n: from the degrees of freedom of
//!    M antennas (uplink–downlink duality, valid for every linear beamformer and so for RZF)
//!    and from the noise-limited power budget at the UAV positions reachable by slot n.
//!
//! With identical users and a per-slot capacity, serving the oldest users first is optimal
//! ([`least_aoi`]), so the bound is computed exactly for the relaxed problem.

pub mod dof;
pub mod tether;

use crate::env::IsacEnv;
use crate::episode::EpisodeStats;
use crate::error::{Error, Result};
use crate::params::{Derived, SystemParams};
use crate::physics::channel::friis_gain;
use crate::physics::Xy;
use serde::{Deserialize, Serialize};

/// Relative margin on the capacity tests against floating-point rounding: a set counts as
/// servable when it is within this factor of the boundary (the bound only loosens).
const ROUNDING: f64 = 1e-9;

/// Cells per side of the grid that covers the area for the noise-limited capacity.
pub const GRID_CELLS: usize = 64;

/// What the bound's searches may spend per episode: the bound's settings (`bound.<key>` in
/// a sweep, `evaluate --scheme bound --set <key>=…`). Every budget only tightens: each search
/// keeps a proven bound at every moment, so stopping anywhere is valid. The defaults are the
/// record's, chosen on validation episodes (`cargo run --release -p uav-isac-sim --example
/// tether_budget`, results/tuning/tether_budget.tsv).
#[derive(Clone, Copy, Debug, PartialEq, Serialize, Deserialize)]
#[serde(default, deny_unknown_fields)]
pub struct Budget {
    /// Cell evaluations of the geometric capacity's branch and bound beyond its 64 × 64 base
    /// grid (about 0.1 ms each at K = 15 on one core).
    pub geo_cells: usize,
    /// Cell evaluations of the tethered capacity's branch and bound beyond its base cells
    /// ([`tether::tethered_capacities`]).
    pub tether_cells: usize,
    /// Nodes the search over the tether's option sequences may expand
    /// ([`tether::least_aoi_tethered`]); past it the least bound of the open nodes is taken.
    pub search_nodes: usize,
    /// The smallest half side, in metres, that either branch and bound splits a cell to.
    pub min_half_cell_m: f64,
    /// Whether the bound counts the radar's tether ([`tether::episode_bound_tethered`]); on in
    /// the record's rows since bound epoch 3. Off gives the untethered bound of epoch 2.
    pub tether: bool,
}

impl Default for Budget {
    fn default() -> Self {
        Budget {
            geo_cells: 50_000,
            tether_cells: 40_000,
            search_nodes: 2_000_000,
            min_half_cell_m: 0.05,
            tether: true,
        }
    }
}

impl Budget {
    /// Name, unit and meaning of every setting.
    pub const DOCS: &'static [(&'static str, &'static str, &'static str)] = &[
        (
            "geo_cells",
            "-",
            "cell evaluations of the geometric capacity's branch and bound per episode (0..); more only tightens",
        ),
        (
            "tether_cells",
            "-",
            "cell evaluations of the radar tether's branch and bound per episode (0..); more only tightens",
        ),
        (
            "search_nodes",
            "-",
            "nodes of the search over the tether's option sequences per episode (1..); more only tightens",
        ),
        (
            "min_half_cell_m",
            "m",
            "smallest half side a cell is split to (0 < x <= 10)",
        ),
        (
            "tether",
            "-",
            "count the radar's tether (true or false): a delivery resets to 1 only after a slot that sensed",
        ),
    ];

    /// Refuses a node budget of 0 (the search could not start) and a smallest cell outside
    /// (0, 10] m (10 m: the tether's base cells), naming the key and the range.
    pub fn validate(&self) -> Result<()> {
        if self.search_nodes == 0 {
            return Err(Error::param(
                "bound.search_nodes",
                self.search_nodes,
                "the search needs at least 1 node per episode",
            ));
        }
        let h = self.min_half_cell_m;
        if !(h > 0.0 && h <= tether::BASE_HALF_M) {
            return Err(Error::param(
                "bound.min_half_cell_m",
                h,
                format!(
                    "the smallest half side of a cell must be in (0, {}] m",
                    tether::BASE_HALF_M
                ),
            ));
        }
        Ok(())
    }
}

/// The bound's own epoch (`SchemeDef::epoch` in the lab): 2 since the geometric capacity, 3
/// since the radar's tether is on by default.
pub const EPOCH: u32 = 3;

/// The most users that any linear beamformer can bring to Γ_k ≥ Γ_th together with M
/// antennas: in the dual uplink with MMSE receivers Σ_k Γ_k/(1+Γ_k) = tr(S(S+ξ²I)⁻¹) < M, so
/// n Γ_th < M (1 + Γ_th) (docs/MODEL.md). The inequality is strict with a slack of at least
/// M ξ²/(μ_max + ξ²) — about 10⁻⁵ relative at the model's largest SNR, far above rounding —
/// so the f64 test is safe. At most `k_users`.
pub fn capacity_dof(m_elems: usize, gamma_th: f64, k_users: usize) -> usize {
    let m = m_elems as f64;
    (0..=k_users)
        .rev()
        .find(|&n| (n as f64) * gamma_th < m * (1.0 + gamma_th))
        .unwrap_or(0)
}

/// The largest set that the noise-limited budget admits when user k's squared distance to
/// the UAV is at least `d2_min[k]`: every served user needs ρ_k ≥ Γ_th ξ² / (P_max ‖h_k‖²)
/// (Cauchy–Schwarz on unit-norm directions, interference ≥ 0) and Σ ρ_k ≤ 1, so the cheapest
/// users first give the largest count. `need` is scratch.
fn noise_limited_count(dv: &Derived, d2_min: &[f64], need: &mut Vec<f64>) -> usize {
    need.clear();
    need.extend(d2_min.iter().map(|&d2| {
        let norm_h2 =
            dv.m_elems as f64 * friis_gain(dv.g_elem, dv.g_user, dv.wavelength_m, d2.sqrt());
        dv.gamma_th * dv.noise_w / (dv.p_max_w * norm_h2) * (1.0 - ROUNDING)
    }));
    need.sort_by(f64::total_cmp);
    let mut total = 0.0;
    let mut count = 0;
    for r in need.iter() {
        total += r;
        if total > 1.0 {
            break;
        }
        count += 1;
    }
    count
}

/// c[n] for n = 1..N: the least of [`capacity_dof`], the geometric degrees of freedom
/// ([`dof::geometric_capacities`]) and the noise-limited count maximised over every UAV
/// position reachable by slot n (within n v_max δt of `uav_start`, inside the area). The maximum over a continuum is bounded by a grid: for a cell of half-diagonal r
/// around q₀, every point q of it has |q − u_k| ≥ |q₀ − u_k| − r, so the count at those
/// smaller distances bounds the count anywhere in the cell.
///
/// With Rician channels (model uncertainty) a faded channel may be stronger than its line of
/// sight, so the noise-limited count no longer bounds anything: c[n] is the degrees-of-freedom
/// count alone, which holds for every channel.
pub fn capacities(
    p: &SystemParams,
    dv: &Derived,
    uav_start: Xy,
    users: &[Xy],
    budget: &Budget,
) -> Vec<usize> {
    let k = users.len();
    let dof = capacity_dof(dv.m_elems, dv.gamma_th, k);
    if dv.rician_k.is_some() {
        return vec![dof; p.n_slots];
    }
    let geometric = dof::geometric_capacities(
        dof::DofModel::new(dv, p.mx, p.my, p.altitude_m, users),
        p.area_m,
        uav_start,
        dv.uav_step_max_m,
        p.n_slots,
        dof::Search {
            base_cells: GRID_CELLS,
            min_half_m: budget.min_half_cell_m,
            budget: budget.geo_cells,
        },
    );
    let side = p.area_m / GRID_CELLS as f64;
    let half_diag = side * std::f64::consts::FRAC_1_SQRT_2;
    let h2 = p.altitude_m * p.altitude_m;
    // (distance from the start to the cell's square, the cell's count), nearest cells first.
    let mut cells = Vec::with_capacity(GRID_CELLS * GRID_CELLS);
    let (mut d2_min, mut need) = (vec![0.0; k], Vec::with_capacity(k));
    for i in 0..GRID_CELLS {
        for j in 0..GRID_CELLS {
            let (x0, y0) = (i as f64 * side, j as f64 * side);
            let centre = [x0 + side / 2.0, y0 + side / 2.0];
            for (d2, u) in d2_min.iter_mut().zip(users) {
                let horizontal = ((centre[0] - u[0]).hypot(centre[1] - u[1]) - half_diag).max(0.0);
                *d2 = horizontal * horizontal + h2;
            }
            let count = noise_limited_count(dv, &d2_min, &mut need);
            let dx = (x0 - uav_start[0]).max(uav_start[0] - x0 - side).max(0.0);
            let dy = (y0 - uav_start[1]).max(uav_start[1] - y0 - side).max(0.0);
            cells.push((dx.hypot(dy), count));
        }
    }
    cells.sort_by(|a, b| a.0.total_cmp(&b.0));
    let step = dv.uav_step_max_m;
    let (mut best, mut next) = (0usize, 0usize);
    (1..=p.n_slots)
        .map(|n| {
            let reach = n as f64 * step * (1.0 + ROUNDING);
            while next < cells.len() && cells[next].0 <= reach {
                best = best.max(cells[next].1);
                next += 1;
            }
            best.min(dof).min(geometric[n - 1])
        })
        .collect()
}

/// The least time-average AoI of `k_users` identical users when slot n (1-based) can serve at
/// most `capacity[n−1]` of them and a served user's AoI becomes 1: serve the oldest first.
/// Optimal because, with ages sorted, the oldest-first step from ages x gives sorted ages
/// elementwise no larger than any step from ages y ≥ x (docs/MODEL.md), so by induction every
/// slot's sum is least. Slot 1's AoI is 1 for all (Eq. aoi_update).
pub fn least_aoi(k_users: usize, capacity: &[usize]) -> f64 {
    let mut ages = vec![1u64; k_users];
    let mut total = k_users as f64;
    for &c in capacity.iter().skip(1) {
        ages.sort_unstable_by(|a, b| b.cmp(a));
        for (i, a) in ages.iter_mut().enumerate() {
            *a = if i < c { 1 } else { *a + 1 };
        }
        total += ages.iter().sum::<u64>() as f64;
    }
    total / (k_users * capacity.len().max(1)) as f64
}

/// The bound without the radar's tether for the episode of `seed` at the environment's
/// parameters, with its capacities.
pub fn episode_bound(env: &mut IsacEnv, seed: u64, budget: &Budget) -> (f64, Vec<usize>) {
    env.reset_episode(seed);
    let (p, dv) = (env.params(), env.derived());
    let c = capacities(p, dv, env.uav(), env.users(), budget);
    (least_aoi(p.k_users, &c), c)
}

/// The bound within `budget` (the record's at the default [`Budget`]: with the radar's tether,
/// [`tether::episode_bound_tethered`], where `budget.tether`; without it, [`episode_bound`]) on
/// each of `seeds`, as evaluation rows: `mean_aoi` is the bound and `episode_return` the
/// matching −N Δ̄; the columns that describe what a policy did (SINR,
/// radar SNR, fractions) are NaN, which the result tables write as null.
pub fn evaluate_bound(
    params: &SystemParams,
    seeds: &[u64],
    budget: &Budget,
) -> Result<Vec<EpisodeStats>> {
    budget.validate()?;
    let mut env = IsacEnv::new(params.clone())?;
    Ok(seeds
        .iter()
        .map(|&seed| {
            let aoi = if budget.tether {
                tether::episode_bound_tethered(&mut env, seed, budget).0
            } else {
                episode_bound(&mut env, seed, budget).0
            };
            EpisodeStats {
                seed,
                mean_aoi: aoi,
                mean_sinr_db: f64::NAN,
                mean_snr_p_db: f64::NAN,
                frac_sensed: f64::NAN,
                frac_sinr_ok: f64::NAN,
                episode_return: -aoi * params.n_slots as f64,
            }
        })
        .collect())
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn oldest_first_with_full_capacity_is_the_floor_and_with_one_alternates() {
        assert_eq!(least_aoi(4, &[4; 10]), 1.0);
        // Two users, one per slot: ages (1,1), then (1,2) every slot after.
        assert_eq!(least_aoi(2, &[1; 4]), (2.0 + 3.0 * 3.0) / 8.0);
        // No capacity at all: ages 1, 2, 3.
        assert_eq!(least_aoi(3, &[0; 3]), 2.0);
    }

    #[test]
    fn degrees_of_freedom_follow_the_duality_limit() {
        // Γ_th = 10: n · 10/11 < M.
        assert_eq!(capacity_dof(16, 10.0, 64), 17);
        assert_eq!(capacity_dof(4, 10.0, 64), 4);
        // The boundary n Γ/(1+Γ) = M itself is out: one antenna serves one user at 0 dB.
        assert_eq!(capacity_dof(1, 1.0, 64), 1);
        assert_eq!(capacity_dof(16, 1.0, 64), 31);
        assert_eq!(capacity_dof(16, 10.0, 6), 6);
    }
}
