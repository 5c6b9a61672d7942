//! KF-RAND, the paper's random-action baseline around the filtered target
//! (`uav_isac_sim::baselines::kf_rand`).

use super::look::{style, Marker};
use super::{Acts, Knob, SchemeDef};
use uav_isac_sim::baselines::kf_rand::KfRand;

/// Its descriptor.
pub const SCHEME: SchemeDef = SchemeDef {
    name: "kf-rand",
    label: "KF-RAND",
    acts: Acts::Baseline(|| Box::new(KfRand::default())),
    settings: None,
    knobs: &[Knob::KfRandSensing],
    epoch: 1,
    style: style((0, 140, 70), Marker::Diamond, (40, 12)),
};
