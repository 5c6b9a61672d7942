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
    /// The part's name (a feature's, or an action's).
    pub name: &'static str,
    /// Index of its first entry.
    pub start: usize,
    /// Number of entries.
    pub count: usize,
    /// Distance between consecutive entries.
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

/// The quantity a feature holds; [`crate::env::IsacEnv::observe`] computes each.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum Quantity {
    /// The UAV's position.
    UavXy,
    /// Each user's 3-D distance from the UAV.
    UserDistance,
    /// Each user's azimuth ψ_k.
    UserAzimuth,
    /// Each user's elevation ϑ_k.
    UserElevation,
    /// Each user's SINR margin over Γ_th in the last slot.
    UserSinrMargin,
    /// Each user's AoI Δ_k.
    UserAoi,
    /// The Kalman position estimate of the target.
    KfXy,
    /// The Kalman velocity estimate of the target.
    KfVelocity,
    /// The radar SNR's margin over SNR_th in the last slot.
    SnrPMargin,
    /// The Kalman covariance's diagonal.
    KfVariance,
    /// The Kalman covariance's trace.
    KfVarianceTotal,
    /// The mean AoI over users.
    MeanAoi,
    /// The fraction of the episode's slots completed.
    SlotFraction,
}

/// The bounds of a feature's entries, resolved against the parameters by [`Bound::range`].
#[derive(Debug, Clone, Copy, PartialEq)]
pub enum Bound {
    /// Fixed bounds.
    Fixed(f64, f64),
    /// ±[`LOG_FEATURE_CLIP`], the clip of the dB- and log-valued features.
    LogClip,
    /// [0, √(2 + (H/area)²)]: the 3-D distance to a point of the area, over the area's side.
    Distance,
    /// [0, N/10]: an age can reach at most the episode's N slots.
    Aoi,
}

impl Bound {
    /// The bounds at parameters `p`.
    pub fn range(&self, p: &crate::params::SystemParams) -> (f64, f64) {
        match *self {
            Bound::Fixed(lo, hi) => (lo, hi),
            Bound::LogClip => (-LOG_FEATURE_CLIP, LOG_FEATURE_CLIP),
            Bound::Distance => (0.0, (2.0 + (p.altitude_m / p.area_m).powi(2)).sqrt()),
            Bound::Aoi => (0.0, scale_aoi(p.n_slots as f64)),
        }
    }
    /// The bounds as the docs write them.
    pub fn describe(&self) -> String {
        match *self {
            Bound::Fixed(lo, hi) => format!("[{lo}, {hi}]").replace('-', "−"),
            Bound::LogClip => format!("[−{LOG_FEATURE_CLIP}, {LOG_FEATURE_CLIP}]"),
            Bound::Distance => "[0, √(2 + (H/area)²)]".into(),
            Bound::Aoi => "[0, N/10]".into(),
        }
    }
}

/// One feature of the observation: `entries` values (per user when `per_user`), what they
/// mean and how they are scaled, and their bounds.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct Feature {
    /// What the feature holds.
    pub quantity: Quantity,
    /// Its name (`observation_layout`, the docs' table).
    pub name: &'static str,
    /// One entry per user (the per-user features of one user are consecutive).
    pub per_user: bool,
    /// Entries of a feature that is not per user.
    pub entries: usize,
    /// What the entries mean and how they are scaled.
    pub doc: &'static str,
    /// The entries' bounds (`observation_bounds`).
    pub bound: Bound,
}

const fn feature(
    quantity: Quantity,
    name: &'static str,
    per_user: bool,
    entries: usize,
    bound: Bound,
    doc: &'static str,
) -> Feature {
    Feature {
        quantity,
        name,
        per_user,
        entries,
        doc,
        bound,
    }
}

/// The observation's features in the paper's order (Eq. state_vec): what `observe()` writes,
/// what `observation_bounds()` bounds and what docs/MODEL.md's table lists. The per-user
/// features form one block, user by user. The KF's estimate is not confined to the area: its
/// position gets ±3 (up to one area-width outside) and its velocity ±10 × the top speed.
pub const FEATURES: [Feature; 13] = [
    feature(
        Quantity::UavXy,
        "uav_xy",
        false,
        2,
        Bound::Fixed(-1.0, 1.0),
        "UAV position, 2x/area − 1",
    ),
    feature(
        Quantity::UserDistance,
        "user_distance",
        true,
        1,
        Bound::Distance,
        "3-D distance UAV–user / area side",
    ),
    feature(
        Quantity::UserAzimuth,
        "user_azimuth",
        true,
        1,
        Bound::Fixed(-1.0, 1.0),
        "azimuth ψ_k / π",
    ),
    feature(
        Quantity::UserElevation,
        "user_elevation",
        true,
        1,
        Bound::Fixed(-1.0, 1.0),
        "elevation ϑ_k / (π/2)",
    ),
    feature(
        Quantity::UserSinrMargin,
        "user_sinr_margin",
        true,
        1,
        Bound::LogClip,
        "(Γ_k[dB] − Γ_th[dB]) / 10 of the last slot, clipped to ±3",
    ),
    feature(
        Quantity::UserAoi,
        "user_aoi",
        true,
        1,
        Bound::Aoi,
        "AoI Δ_k / 10",
    ),
    feature(
        Quantity::KfXy,
        "kf_xy",
        false,
        2,
        Bound::Fixed(-3.0, 3.0),
        "Kalman position estimate of the target, 2x/area − 1",
    ),
    feature(
        Quantity::KfVelocity,
        "kf_velocity",
        false,
        2,
        Bound::Fixed(-10.0, 10.0),
        "Kalman velocity estimate / V_max^T",
    ),
    feature(
        Quantity::SnrPMargin,
        "snr_p_margin",
        false,
        1,
        Bound::LogClip,
        "(SNR_p[dB] − SNR_th[dB]) / 10 of the last slot, clipped",
    ),
    feature(
        Quantity::KfVariance,
        "kf_variance",
        false,
        4,
        Bound::LogClip,
        "log10 of the Kalman covariance's diagonal / 2, clipped",
    ),
    feature(
        Quantity::KfVarianceTotal,
        "kf_variance_total",
        false,
        1,
        Bound::LogClip,
        "log10 of the covariance's trace / 2, clipped",
    ),
    feature(
        Quantity::MeanAoi,
        "mean_aoi",
        false,
        1,
        Bound::Aoi,
        "mean AoI over users / 10",
    ),
    feature(
        Quantity::SlotFraction,
        "slot_fraction",
        false,
        1,
        Bound::Fixed(0.0, 1.0),
        "slots completed / N",
    ),
];

/// Each feature of [`FEATURES`] at K users with where its entries are: the parts cover each of
/// the 5K + 14 entries once, in `observe()`'s order.
pub fn observation_features(k_users: usize) -> impl Iterator<Item = (Part, &'static Feature)> {
    let user_width = FEATURES.iter().filter(|f| f.per_user).count();
    let mut at = 0;
    let mut user_block = None;
    FEATURES.iter().map(move |f| {
        let part = if f.per_user {
            // The block starts where its first feature comes; feature j sits at offset j.
            let (block_start, offset) = user_block.get_or_insert((at, 0));
            let start = *block_start + *offset;
            *offset += 1;
            if *offset == user_width {
                at = *block_start + user_width * k_users;
            }
            Part {
                name: f.name,
                start,
                count: k_users,
                stride: user_width,
                doc: f.doc,
            }
        } else {
            let part = Part::run(f.name, at, f.entries, f.doc);
            at += f.entries;
            part
        };
        (part, f)
    })
}

/// The observation's layout at K users, in [`crate::env::IsacEnv::observe`]'s order (the
/// Python package's `obs_layout`); the parts cover each of the 5K + 14 entries once.
pub fn observation_layout(k_users: usize) -> Vec<Part> {
    observation_features(k_users).map(|(p, _)| p).collect()
}

/// The bounds of every entry at parameters `p`, in `observe()`'s order.
pub fn observation_bounds(p: &crate::params::SystemParams) -> (Vec<f32>, Vec<f32>) {
    let n = obs_dim(p.k_users);
    let (mut lo, mut hi) = (vec![0.0f32; n], vec![0.0f32; n]);
    for (part, f) in observation_features(p.k_users) {
        let (l, h) = f.bound.range(p);
        for i in 0..part.count {
            lo[part.start + i * part.stride] = l as f32;
            hi[part.start + i * part.stride] = h as f32;
        }
    }
    (lo, hi)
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
