//! The radar's tether on the AoI lower bound (docs/MODEL.md, "The radar's tether"): a
//! delivery in slot n resets to 1 only when slot n − 1 sensed, which needs the UAV within
//! R_max of the true target then; otherwise it resets to n − g[n−1] ≥ 2. So each slot n ≥ 3
//! offers two options — at most c₁[n] deliveries resetting to 1, where c₁ is the capacity over
//! the reachable positions near the target of slot n − 1, or at most c[n] resetting to 2 — and
//! the least AoI over option sequences (oldest first within each) bounds every policy's.
//! Constant RCS and line-of-sight channels only: under Swerling I the echo is unbounded, and
//! under Rician fading the capacity is the degrees-of-freedom count, which does not see
//! positions, so there the bound is [`super::least_aoi`]'s.

use std::collections::BinaryHeap;

use super::dof::{DofModel, DofSolver};
use super::Budget;
use crate::env::IsacEnv;
use crate::params::{Derived, SystemParams};
use crate::physics::radar::received_power_w;
use crate::physics::Xy;

/// Half side of the base cells tiling the band around the target's path.
pub const BASE_HALF_M: f64 = 10.0;

/// The horizontal distance from the target within which full power can sense (the radar
/// equation with ρ_T = 1 and G_AF ≤ M, since |aᴴv|² ≤ ‖a‖²‖v‖² = M for the unit-norm sensing
/// beam), or None where no distance is certain (Swerling I RCS, Rician channels).
pub fn tether_radius_m(p: &SystemParams, dv: &Derived) -> Option<f64> {
    if p.rcs_swerling != 0 || dv.rician_k.is_some() {
        return None;
    }
    let snr_at_1m = received_power_w(
        dv.p_max_w,
        dv.g_elem,
        dv.m_elems as f64,
        dv.wavelength_m,
        p.rcs_m2,
        1.0,
    ) * p.n_pulses as f64
        / dv.radar_noise_w;
    // A rounding margin that only widens the tether.
    let r_max = (snr_at_1m / dv.snr_th).powf(0.25) * (1.0 + 1e-9);
    Some(
        (r_max * r_max - p.altitude_m * p.altitude_m)
            .max(0.0)
            .sqrt(),
    )
}

/// A cell of the branch and bound: its proven capacity and the slots whose region it meets.
struct Cell {
    q: Xy,
    half: f64,
    cap: usize,
    slots: Vec<usize>,
    lam: Vec<f64>,
}

/// The tethered capacity's branch and bound: the band's geometry, the solver, and per slot
/// what is attained and what is kept.
struct Band<'a> {
    start: Xy,
    path: &'a [Xy],
    step: f64,
    radius: f64,
    c: &'a [usize],
    solver: DofSolver,
    /// Per slot, the capacity some centre in its region attains (no cell can prove less).
    attained: Vec<usize>,
    /// Per slot, the largest capacity of a kept cell that meets its region.
    kept: Vec<usize>,
}

impl Band<'_> {
    /// The slots n ≥ 3 whose region (reachable by slot n, within `radius + v δt` of the target
    /// of slot n − 1) meets the square of centre `q` and half side `half`.
    fn slots_of(&self, q: Xy, half: f64) -> Vec<usize> {
        let dist = |t: Xy| {
            let dx = ((q[0] - t[0]).abs() - half).max(0.0);
            let dy = ((q[1] - t[1]).abs() - half).max(0.0);
            dx.hypot(dy)
        };
        (3..=self.c.len())
            .filter(|&n| {
                dist(self.start) <= n as f64 * self.step * (1.0 + 1e-9)
                    && dist(self.path[n - 2]) <= self.radius + self.step * (1.0 + 1e-9)
            })
            .collect()
    }

    /// What is already certain at slot n: no cell can bring c₁[n] below what a centre in its
    /// region attains, nor below a kept cell's capacity.
    fn certain(&self, n: usize) -> usize {
        self.attained[n].max(self.kept[n])
    }

    /// A cell's capacity counts at slot n only up to c[n]: c₁ is at most c anyway.
    fn at_slot(&self, cap: usize, n: usize) -> usize {
        cap.min(self.c[n - 1])
    }

    /// The highest capacity that counts first: it sets c₁ wherever it is kept.
    fn priority(&self, cell: &Cell) -> usize {
        cell.slots
            .iter()
            .map(|&n| self.at_slot(cell.cap, n))
            .max()
            .unwrap_or(0)
    }

    /// The cell of centre `q` and half side `half` with its proven capacity (None if it meets
    /// no slot's region), starting from `lam` (a child's parent's λ; a base cell continues
    /// from the previous one with more iterations); what its centre attains is recorded.
    fn evaluate(&mut self, q: Xy, half: f64, lam: Option<&[f64]>) -> Option<Cell> {
        let slots = self.slots_of(q, half);
        if slots.is_empty() {
            return None;
        }
        if let Some(l) = lam {
            self.solver.set_lambda(l);
        }
        let pd = self.solver.point(q, if lam.is_some() { 2 } else { 30 });
        let low = self.solver.model().capacity(pd.lower);
        for n in self.slots_of(q, 0.0) {
            self.attained[n] = self.attained[n].max(low);
        }
        let lam = self.solver.lambda().to_vec();
        // A first bound at or below what every slot of the cell already has certain
        // closes it; the dearer second bound could not change c₁ then.
        let settled = slots.iter().map(|&n| self.certain(n)).min().unwrap_or(0);
        let enough = (settled + 1) as f64 * self.solver.model().per_user() * (1.0 - 1e-12);
        let upper = self.solver.cell_upper_unless(q, half, enough);
        let cap = self.solver.model().capacity(upper);
        Some(Cell {
            q,
            half,
            cap,
            slots,
            lam,
        })
    }
}

/// c₁[n] (index n − 1), at most `c[n]`: the largest proven capacity over the positions
/// reachable by slot n within `radius + v δt` of the target in slot n − 1 (slots 1 and 2: c).
/// The band around the target's path is tiled by cells of [`BASE_HALF_M`]; the cell of
/// highest capacity is split in four while that capacity exceeds, at some slot whose region
/// it meets, what is already certain there (what a centre in the region attains, or a kept
/// cell's capacity), down to `min_half_m`, within `cell_budget` evaluations. Every kept cell
/// keeps a proven capacity, so stopping anywhere is valid.
pub fn tethered_capacities(
    env: &IsacEnv,
    c: &[usize],
    radius: f64,
    cell_budget: usize,
    min_half_m: f64,
) -> Vec<usize> {
    let (p, dv) = (env.params(), env.derived());
    let n_slots = p.n_slots;
    let mut band = Band {
        start: env.uav(),
        path: env.target_path(),
        step: dv.uav_step_max_m,
        radius,
        c,
        solver: DofSolver::new(DofModel::new(dv, p.mx, p.my, p.altitude_m, env.users())),
        attained: vec![0usize; n_slots + 1],
        kept: vec![0usize; n_slots + 1],
    };
    let (mut cells, mut heap) = (Vec::new(), BinaryHeap::new());
    let n_base = (p.area_m / (2.0 * BASE_HALF_M)).ceil() as usize;
    for i in 0..n_base {
        for j in 0..n_base {
            let q = [(2 * i + 1) as f64, (2 * j + 1) as f64].map(|x| x * BASE_HALF_M);
            if let Some(cell) = band.evaluate(q, BASE_HALF_M, None) {
                heap.push((band.priority(&cell), cells.len()));
                cells.push(cell);
            }
        }
    }
    let mut budget = cell_budget;
    while let Some((_, idx)) = heap.pop() {
        let cell: &Cell = &cells[idx];
        let cap = cell.cap;
        let open = cell
            .slots
            .iter()
            .any(|&n| band.at_slot(cap, n) > band.certain(n));
        let h = cell.half / 2.0;
        if !open || budget < 4 || h < min_half_m {
            for &n in &cell.slots {
                band.kept[n] = band.kept[n].max(band.at_slot(cap, n));
            }
            continue;
        }
        let (q, lam) = (cell.q, cell.lam.clone());
        for (sx, sy) in [(-1.0, -1.0), (-1.0, 1.0), (1.0, -1.0), (1.0, 1.0)] {
            budget -= 1;
            let cq = [q[0] + sx * h, q[1] + sy * h];
            if let Some(child) = band.evaluate(cq, h, Some(&lam)) {
                heap.push((band.priority(&child), cells.len()));
                cells.push(child);
            }
        }
    }
    (1..=n_slots)
        .map(|n| {
            if n <= 2 {
                c[n - 1]
            } else {
                band.kept[n].min(c[n - 1])
            }
        })
        .collect()
}

/// One slot from sorted-descending `ages`: the `cap` oldest reset to `reset`, the rest + 1.
fn step(ages: &[u64], cap: usize, reset: u64) -> Vec<u64> {
    let mut next: Vec<u64> = ages
        .iter()
        .enumerate()
        .map(|(i, &a)| if i < cap { reset } else { a + 1 })
        .collect();
    next.sort_unstable_by(|a, b| b.cmp(a));
    next
}

/// The untethered relaxation's total AoI from `ages` over slots `from..` (0-based): every
/// option's capacity is at most c and its reset at least 1, so this bounds every completion.
fn relaxed_rest(ages: &[u64], c: &[usize], from: usize) -> u64 {
    let mut a = ages.to_vec();
    let mut total = 0;
    for &cap in &c[from..] {
        a = step(&a, cap, 1);
        total += a.iter().sum::<u64>();
    }
    total
}

/// Depth-first branch and bound over the option sequences.
struct Search<'a> {
    c: &'a [usize],
    c1: &'a [usize],
    best: u64,
    nodes: usize,
    node_budget: usize,
    open_floor: u64,
}

impl Search<'_> {
    fn dfs(&mut self, ages: &[u64], n: usize, so_far: u64) {
        if n == self.c.len() {
            self.best = self.best.min(so_far);
            return;
        }
        let floor = so_far + relaxed_rest(ages, self.c, n);
        if floor >= self.best {
            return;
        }
        if self.nodes >= self.node_budget {
            self.open_floor = self.open_floor.min(floor);
            return;
        }
        self.nodes += 1;
        let a = step(ages, self.c1[n], 1);
        let sum_a = a.iter().sum::<u64>();
        self.dfs(&a, n + 1, so_far + sum_a);
        // Where staying near the target costs no capacity, leaving it cannot help.
        if self.c[n] > self.c1[n] {
            let b = step(ages, self.c[n], 2);
            let sum_b = b.iter().sum::<u64>();
            self.dfs(&b, n + 1, so_far + sum_b);
        }
    }
}

/// The least time-average AoI of `k_users` identical users over the option sequences of
/// capacities `c` (reset 2) and `c1` (reset 1), oldest first; and whether the search finished
/// within `node_budget` nodes (if not, the value is the least bound of the nodes left open,
/// which is still a lower bound).
pub fn least_aoi_tethered(
    k_users: usize,
    c: &[usize],
    c1: &[usize],
    node_budget: usize,
) -> (f64, bool) {
    let mut s = Search {
        c,
        c1,
        best: u64::MAX,
        nodes: 0,
        node_budget,
        open_floor: u64::MAX,
    };
    // Slot 1: every age is 1 whatever happens (docs/MODEL.md, "AoI initial conditions").
    s.dfs(&vec![1u64; k_users], 1, k_users as u64);
    let total = s.best.min(s.open_floor);
    let slots = c.len().max(1);
    (
        total as f64 / (k_users * slots) as f64,
        s.open_floor == u64::MAX,
    )
}

/// The tethered bound of the episode of `seed`: (bound, c₁, whether its search finished); the
/// untethered bound where the tether is not certain ([`tether_radius_m`]).
pub fn episode_bound_tethered(
    env: &mut IsacEnv,
    seed: u64,
    budget: &Budget,
) -> (f64, Vec<usize>, bool) {
    let (untethered, c) = super::episode_bound(env, seed, budget);
    let Some(radius) = tether_radius_m(env.params(), env.derived()) else {
        return (untethered, c, true);
    };
    let c1 = tethered_capacities(env, &c, radius, budget.tether_cells, budget.min_half_cell_m);
    let (aoi, finished) = least_aoi_tethered(env.params().k_users, &c, &c1, budget.search_nodes);
    (aoi.max(untethered), c1, finished)
}
