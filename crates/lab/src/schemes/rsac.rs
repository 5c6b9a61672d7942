//! R-SAC, SAC correcting KF-GREEDY's plan (`uav_isac_rl::agents::rsac`); it reads the planners'
//! margins, since the plan it corrects does.

use super::look::{style, Marker};
use super::settings::{defaults_of, planner_margins, refuse_unknown, Read, SettingsDef};
use super::{Acts, SchemeDef};
use crate::error::Result;
use uav_isac_rl::agents::{rsac::RsacAlgorithm, Algo, Algorithm};
use uav_isac_sim::baselines::kf_greedy::PlannerMargins;
use uav_isac_sim::yaml::Mapping;

/// Its descriptor.
pub const SCHEME: SchemeDef = SchemeDef {
    name: RsacAlgorithm::NAME,
    label: "R-SAC (ours)",
    acts: Acts::Learned(Algo::RSAC),
    settings: Some(SettingsDef {
        docs: &[PlannerMargins::DOCS],
        read,
        defaults: defaults_of::<PlannerMargins>,
    }),
    epoch: 1,
    style: style((230, 120, 0), Marker::Circle, (4, 6)),
};

/// The margins of the plan it corrects; they go into its configuration (`rsac.` keys).
fn read(given: &Mapping) -> Result<Read> {
    refuse_unknown(given, &[PlannerMargins::DOCS], "rsac.")?;
    let margins = planner_margins(given, "rsac.")?;
    Ok(Read {
        normalised: super::settings::non_default(&margins),
        bound: None,
        make: None,
    })
}
