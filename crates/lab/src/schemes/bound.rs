//! The AoI lower bound (`uav_isac_sim::bound`): evaluated like a baseline, but nothing acts.

use super::look::{style, Marker};
use super::{Acts, SchemeDef};

/// Its descriptor. Figures draw it as a shaded floor, not as a policy's line.
pub const SCHEME: SchemeDef = SchemeDef {
    name: "bound",
    label: "Lower bound",
    acts: Acts::Bound,
    settings: None,
    epoch: uav_isac_sim::bound::EPOCH,
    style: style((110, 110, 110), Marker::Square, (2, 10)),
};
