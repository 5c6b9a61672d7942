//! A2C, the paper's second learned scheme (Section IV-A; `uav_isac_rl::agents::a2c`).

use super::look::{style, Marker};
use super::{Acts, SchemeDef};
use uav_isac_rl::agents::{a2c::A2cAlgorithm, Algo, Algorithm};

/// Its descriptor.
pub const SCHEME: SchemeDef = SchemeDef {
    name: A2cAlgorithm::NAME,
    label: "A2C",
    acts: Acts::Learned(Algo::A2C),
    settings: None,
    epoch: 1,
    style: style((0, 90, 181), Marker::Square, (40, 20)),
};
