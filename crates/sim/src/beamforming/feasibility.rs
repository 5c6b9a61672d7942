//! Whether a set of users can reach Γ together from one UAV position, within a power budget:
//! with the best linear beams (minimum-power beamforming) and with the paper's RZF directions
//! and the best powers for them. What the AoI bound's certificate is checked against, and how
//! much of what optimal beams can serve RZF can (docs/MODEL.md, "The AoI lower bound").

use super::rzf::{cholesky_in_place, cholesky_solve, rzf_alpha, RzfWorkspace};
use crate::physics::geometry::inner;
use crate::physics::C64;

/// A feasibility test's answer.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum Servable {
    /// Served within the budget.
    Yes,
    /// Proven not: the least total power exceeds the budget (or none exists).
    No,
    /// The iteration did not settle within its limit.
    Undecided,
}

/// Iterations of the fixed points below before a test answers `Undecided`.
const MAX_ITERATIONS: usize = 2000;

/// Yates' standard interference function from zero: p ← T(p) rises monotonically to the least
/// fixed point when one exists, so a total above `budget` at any step proves there is none
/// within it. `step` writes T(p) into its second argument.
fn least_powers(n: usize, budget: f64, mut step: impl FnMut(&[f64], &mut [f64])) -> Servable {
    let (mut p, mut next) = (vec![0.0; n], vec![0.0; n]);
    for _ in 0..MAX_ITERATIONS {
        step(&p, &mut next);
        let total: f64 = next.iter().sum();
        if !(total <= budget) {
            return Servable::No;
        }
        let change = next
            .iter()
            .zip(&p)
            .map(|(a, b)| (a - b).abs())
            .fold(0.0, f64::max);
        std::mem::swap(&mut p, &mut next);
        if change <= 1e-12 * total {
            return Servable::Yes;
        }
    }
    Servable::Undecided
}

/// Minimum-power beamforming (Schubert & Boche): in the dual uplink with MMSE receivers,
/// q_k ← Γ / (h_kᴴ (ξ²I + Σ_{j≠k} q_j h_j h_jᴴ)⁻¹ h_k); the least total uplink power equals
/// the least downlink power of any linear beams. `h` holds K rows of M entries.
pub fn optimal_beams_serve(
    h: &[C64],
    m: usize,
    set: &[usize],
    gamma: f64,
    noise_w: f64,
    p_max_w: f64,
) -> Servable {
    let (mut r, mut y) = (
        vec![C64::new(0.0, 0.0); m * m],
        vec![C64::new(0.0, 0.0); m * set.len()],
    );
    least_powers(set.len(), p_max_w, |q, next| {
        r.iter_mut().for_each(|x| *x = C64::new(0.0, 0.0));
        for i in 0..m {
            r[i * m + i] = C64::new(noise_w, 0.0);
        }
        for (&qk, &k) in q.iter().zip(set) {
            let hk = &h[k * m..(k + 1) * m];
            for i in 0..m {
                for j in 0..=i {
                    r[i * m + j] += hk[i] * hk[j].conj() * qk;
                }
            }
        }
        cholesky_in_place(&mut r, m);
        let cols = set.len();
        for (c, &k) in set.iter().enumerate() {
            for i in 0..m {
                y[i * cols + c] = h[k * m + i];
            }
        }
        cholesky_solve(&r, m, &mut y, cols);
        for (c, &k) in set.iter().enumerate() {
            let t: f64 = (0..m)
                .map(|i| (h[k * m + i].conj() * y[i * cols + c]).re)
                .sum();
            // h_kᴴ R₋ₖ⁻¹ h_k = t / (1 − q_k t) (Sherman–Morrison).
            next[c] = gamma * (1.0 - q[c] * t) / t;
        }
    })
}

/// The paper's RZF directions for `set` (Eqs. rzf_matrix, v_user; α from the whole budget on
/// the users, floored at `alpha_floor`) with the least powers that bring every user to Γ:
/// p_k ← Γ (Σ_{j≠k} p_j |h_kᴴv_j|² + ξ²) / |h_kᴴv_k|². Any power split is one the paper's
/// softmax can take, so this is what its action space can serve at that position.
pub fn rzf_serves(
    h: &[C64],
    m: usize,
    set: &[usize],
    gamma: f64,
    noise_w: f64,
    p_max_w: f64,
    alpha_floor: f64,
) -> Servable {
    let k_users = h.len() / m;
    let mut scheduled = vec![false; k_users];
    set.iter().for_each(|&k| scheduled[k] = true);
    let mut v = vec![C64::new(0.0, 0.0); k_users * m];
    let alpha = rzf_alpha(set.len(), noise_w, p_max_w, alpha_floor);
    RzfWorkspace::new(k_users, m).directions(h, &scheduled, alpha, &mut v);
    // gain[a][b] = |h_aᴴ v_b|² over the set.
    let gain: Vec<Vec<f64>> = set
        .iter()
        .map(|&a| {
            set.iter()
                .map(|&b| inner(&h[a * m..(a + 1) * m], &v[b * m..(b + 1) * m]).norm_sqr())
                .collect()
        })
        .collect();
    least_powers(set.len(), p_max_w, |p, next| {
        for (a, row) in gain.iter().enumerate() {
            let interference: f64 = row
                .iter()
                .zip(p)
                .enumerate()
                .filter(|(b, _)| *b != a)
                .map(|(_, (g, pb))| g * pb)
                .sum();
            next[a] = gamma * (interference + noise_w) / row[a];
        }
    })
}
