//! KF-FOLLOW, ours: fly to the filtered target, serve everyone (`uav_isac_sim::baselines::kf_follow`).

use super::look::{style, Marker};
use super::{Acts, SchemeDef};
use uav_isac_sim::baselines::kf_follow::KfFollow;

/// Its descriptor.
pub const SCHEME: SchemeDef = SchemeDef {
    name: "kf-follow",
    label: "KF-FOLLOW (ours)",
    acts: Acts::Baseline(|| Box::new(KfFollow)),
    settings: None,
    epoch: 1,
    style: style((150, 90, 0), Marker::Cross, (6, 18)),
};
