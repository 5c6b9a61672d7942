//! Age of Information (Section II-D): generation time g[n], the per-user AoI recursion and
//! its averages. Slots are numbered n = 1..N as in the paper.

/// Generation time, Eq. (update_generation): g[1] = 1; for n ≥ 2, g[n] = n when the slot's
/// measurement is reliable (SNR_p[n] ≥ SNR_th), else g[n−1].
pub fn generation_time(n: usize, sensed: bool, g_prev: usize) -> usize {
    if n == 1 || sensed {
        n
    } else {
        g_prev
    }
}

/// AoI recursion, Eq. (aoi_update): Δ_k[1] = 1; for n ≥ 2, Δ_k[n] = n − g[n−1] when user k
/// decodes (Γ_k[n] ≥ Γ_th), else Δ_k[n−1] + 1.
pub fn aoi_next(n: usize, decoded: bool, g_prev: usize, aoi_prev: u32) -> u32 {
    if n == 1 {
        1
    } else if decoded {
        (n - g_prev) as u32
    } else {
        aoi_prev + 1
    }
}

/// Per-slot average over users, Δ̄[n] = (1/K) Σ_k Δ_k[n].
pub fn mean_aoi(aoi: &[u32]) -> f64 {
    aoi.iter().map(|&a| a as f64).sum::<f64>() / aoi.len() as f64
}

/// AoI state of all users across an episode.
#[derive(Debug, Clone, PartialEq)]
pub struct AoiTracker {
    /// g[n] after the last slot (0 before the first).
    pub generation: usize,
    /// Δ_k[n] after the last slot.
    pub aoi: Vec<u32>,
    /// Σ_n Δ̄[n] so far, for the time average Δ̄ = (1/N) Σ_n Δ̄[n].
    sum_mean: f64,
    slots: usize,
}

impl AoiTracker {
    /// State before slot 1.
    pub fn new(k_users: usize) -> Self {
        AoiTracker {
            generation: 0,
            aoi: vec![0; k_users],
            sum_mean: 0.0,
            slots: 0,
        }
    }

    /// Resets to the state before slot 1.
    pub fn reset(&mut self) {
        self.generation = 0;
        self.aoi.iter_mut().for_each(|a| *a = 0);
        self.sum_mean = 0.0;
        self.slots = 0;
    }

    /// Advances to slot n (1-based): decoding uses g[n−1], so the AoI is updated before g.
    /// Returns Δ̄[n].
    pub fn step(&mut self, n: usize, sensed: bool, decoded: impl Fn(usize) -> bool) -> f64 {
        let g_prev = self.generation;
        for (k, a) in self.aoi.iter_mut().enumerate() {
            *a = aoi_next(n, decoded(k), g_prev, *a);
        }
        self.generation = generation_time(n, sensed, g_prev);
        let m = mean_aoi(&self.aoi);
        self.sum_mean += m;
        self.slots += 1;
        m
    }

    /// Time-averaged AoI over the slots so far, Δ̄ = (1/N) Σ_n Δ̄[n] (Eq. problem's objective).
    pub fn time_average(&self) -> f64 {
        if self.slots == 0 {
            0.0
        } else {
            self.sum_mean / self.slots as f64
        }
    }
}
