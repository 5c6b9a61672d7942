//! SAC, the paper's proposed scheme (Algorithm 1; `uav_isac_rl::agents::sac`).

use super::look::{style, Marker};
use super::{Acts, SchemeDef};
use uav_isac_rl::agents::{sac::SacAlgorithm, Algo, Algorithm};

/// Its descriptor.
pub const SCHEME: SchemeDef = SchemeDef {
    name: SacAlgorithm::NAME,
    label: "SAC (proposed)",
    acts: Acts::Learned(Algo::SAC),
    settings: None,
    epoch: 1,
    style: style((0, 0, 0), Marker::Circle, (0, 0)),
};
