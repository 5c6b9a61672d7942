//! SAGS, the paper's static-UAV baseline (`uav_isac_sim::baselines::sags`).

use super::look::{style, Marker};
use super::{Acts, SchemeDef};
use uav_isac_sim::baselines::sags::Sags;

/// Its descriptor.
pub const SCHEME: SchemeDef = SchemeDef {
    name: "sags",
    label: "SAGS",
    acts: Acts::Baseline(|| Box::new(Sags)),
    settings: None,
    epoch: 1,
    style: style((200, 30, 30), Marker::Triangle, (12, 12)),
};
