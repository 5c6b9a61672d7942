//! KF-GREEDY, ours: the one-slot planner (`uav_isac_sim::baselines::kf_greedy`).

use super::look::{style, Marker};
use super::{Acts, Knob, SchemeDef};
use uav_isac_sim::baselines::kf_greedy::KfGreedy;

/// Its descriptor.
pub const SCHEME: SchemeDef = SchemeDef {
    name: "kf-greedy",
    label: "KF-GREEDY (ours)",
    acts: Acts::Baseline(|| Box::new(KfGreedy::default())),
    settings: None,
    knobs: &[Knob::PlannerMargins],
    epoch: 1,
    style: style((120, 0, 140), Marker::TriangleDown, (24, 8)),
};
