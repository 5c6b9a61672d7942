//! KF-LOOKAHEAD, ours: KF-GREEDY's plans searched a few slots deep
//! (`uav_isac_sim::baselines::kf_lookahead`).

use super::look::{style, Marker};
use super::{Acts, Knob, SchemeDef};
use uav_isac_sim::baselines::kf_lookahead::KfLookahead;

/// Its descriptor.
pub const SCHEME: SchemeDef = SchemeDef {
    name: "kf-lookahead",
    label: "KF-LOOKAHEAD (ours)",
    acts: Acts::Baseline(|| Box::new(KfLookahead::default())),
    settings: None,
    knobs: &[Knob::PlannerMargins],
    epoch: 1,
    style: style((0, 150, 170), Marker::Square, (30, 6)),
};
