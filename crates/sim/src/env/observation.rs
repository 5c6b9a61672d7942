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

/// A named part of a flat vector: `count` entries at `start`, `start + stride`, … (stride 1:
/// consecutive). Per-user features of the observation are strided: user k's five features
/// are consecutive, so feature j of every user is `start = 2 + j`, `stride = 5`.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub struct Part {
    pub name: &'static str,
    pub start: usize,
    pub count: usize,
    pub stride: usize,
    /// What the entries mean and how they are scaled.
    pub doc: &'static str,
}

impl Part {
    /// `count` consecutive entries at `start`.
    const fn run(name: &'static str, start: usize, count: usize, doc: &'static str) -> Self {
        Part {
            name,
            start,
            count,
            stride: 1,
            doc,
        }
    }
}

/// The per-user features in [`crate::env::IsacEnv::observe`]'s order.
pub const USER_FEATURES: [(&str, &str); 5] = [
    ("user_distance", "3-D distance UAV–user / area side"),
    ("user_azimuth", "azimuth ψ_k / π"),
    ("user_elevation", "elevation ϑ_k / (π/2)"),
    (
        "user_sinr_margin",
        "(Γ_k[dB] − Γ_th[dB]) / 10 of the last slot, clipped to ±3",
    ),
    ("user_aoi", "AoI Δ_k / 10"),
];

/// The observation's layout at K users, in [`crate::env::IsacEnv::observe`]'s order (the
/// Python package's `obs_layout`); the parts cover each of the 5K + 14 entries once.
pub fn observation_layout(k_users: usize) -> Vec<Part> {
    let mut parts = vec![Part::run("uav_xy", 0, 2, "UAV position, 2x/area − 1")];
    for (j, (name, doc)) in USER_FEATURES.iter().enumerate() {
        parts.push(Part {
            name,
            start: 2 + j,
            count: k_users,
            stride: USER_FEATURES.len(),
            doc,
        });
    }
    let s = 2 + USER_FEATURES.len() * k_users;
    parts.extend([
        Part::run(
            "kf_xy",
            s,
            2,
            "Kalman position estimate of the target, 2x/area − 1",
        ),
        Part::run(
            "kf_velocity",
            s + 2,
            2,
            "Kalman velocity estimate / V_max^T",
        ),
        Part::run(
            "snr_p_margin",
            s + 4,
            1,
            "(SNR_p[dB] − SNR_th[dB]) / 10 of the last slot, clipped",
        ),
        Part::run(
            "kf_variance",
            s + 5,
            4,
            "log10 of the Kalman covariance's diagonal / 2, clipped",
        ),
        Part::run(
            "kf_variance_total",
            s + 9,
            1,
            "log10 of the covariance's trace / 2, clipped",
        ),
        Part::run("mean_aoi", s + 10, 1, "mean AoI over users / 10"),
        Part::run("slot_fraction", s + 11, 1, "slots completed / N"),
    ]);
    debug_assert_eq!(s + 12, obs_dim(k_users));
    parts
}

/// The action's layout at K users (docs/MODEL.md, "Action"): K + 4 entries in [−1, 1].
pub fn action_layout(k_users: usize) -> Vec<Part> {
    vec![
        Part::run(
            "move",
            0,
            2,
            "UAV displacement / (v_max δt), clipped to the disc",
        ),
        Part::run("sense_logit", 2, 1, "sensing logit ℓ_T / logit_scale"),
        Part::run(
            "user_logits",
            3,
            k_users,
            "users' power logits ℓ_k / logit_scale",
        ),
        Part::run(
            "schedule_threshold",
            3 + k_users,
            1,
            "scheduling threshold τ / logit_scale",
        ),
    ]
}
