//! The state vector s[n] of Eq. (state_vec), 5K + 14 features in the paper's order, each
//! scaled to O(1) (the scalings are listed in docs/MODEL.md, "Observation scaling").

use crate::params::lin_to_db;

/// Clip bound of the dB-valued and log-valued features.
pub const LOG_FEATURE_CLIP: f64 = 3.0;

/// Observation length 5K + 14.
pub fn obs_dim(k_users: usize) -> usize {
    5 * k_users + 14
}

/// A horizontal coordinate in [0, area] mapped to [−1, 1].
pub fn scale_coord(x_m: f64, area_m: f64) -> f64 {
    2.0 * x_m / area_m - 1.0
}

/// A linear power ratio as its dB margin over a reference, in units of 10 dB, clipped:
/// 0 at the threshold, ±1 at ±10 dB; a zero ratio maps to the lower clip.
pub fn scale_db_margin(lin: f64, reference_db: f64) -> f64 {
    if lin <= 0.0 {
        return -LOG_FEATURE_CLIP;
    }
    ((lin_to_db(lin) - reference_db) / 10.0).clamp(-LOG_FEATURE_CLIP, LOG_FEATURE_CLIP)
}

/// A variance in m² (or (m/s)²) as log10 / 2 (log of the standard deviation), clipped.
pub fn scale_variance(var: f64) -> f64 {
    if var <= 0.0 {
        return -LOG_FEATURE_CLIP;
    }
    (var.log10() / 2.0).clamp(-LOG_FEATURE_CLIP, LOG_FEATURE_CLIP)
}

/// AoI in slots, divided by 10 (typical ages are 1–20 slots).
pub fn scale_aoi(aoi: f64) -> f64 {
    aoi / 10.0
}
