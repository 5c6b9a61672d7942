//! R-SAC, SAC correcting KF-GREEDY's plan (`uav_isac_rl::agents::rsac`); it reads the planners'
//! margins, since the plan it corrects does.

use super::look::{style, Marker};
use super::{Acts, Knob, SchemeDef};
use uav_isac_rl::agents::{rsac::RsacAlgorithm, Algo, Algorithm};

/// Its descriptor.
pub const SCHEME: SchemeDef = SchemeDef {
    name: RsacAlgorithm::NAME,
    label: "R-SAC (ours)",
    acts: Acts::Learned(Algo::RSAC),
    settings: None,
    knobs: &[Knob::PlannerMargins],
    epoch: 1,
    style: style((230, 120, 0), Marker::Circle, (4, 6)),
};
