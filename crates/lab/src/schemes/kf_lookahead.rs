//! KF-LOOKAHEAD, ours: KF-GREEDY's plans searched a few slots deep
//! (`uav_isac_sim::baselines::kf_lookahead`).

use super::look::{style, Marker};
use super::settings::{defaults_of, planner_margins, refuse_unknown, Read, SettingsDef};
use super::{Acts, SchemeDef};
use crate::error::Result;
use uav_isac_sim::baselines::kf_greedy::PlannerMargins;
use uav_isac_sim::baselines::kf_lookahead::{KfLookahead, LookaheadConfig};
use uav_isac_sim::baselines::Policy;
use uav_isac_sim::yaml::Mapping;

/// Its descriptor.
pub const SCHEME: SchemeDef = SchemeDef {
    name: "kf-lookahead",
    label: "KF-LOOKAHEAD (ours)",
    acts: Acts::Baseline(|| Box::new(KfLookahead::default())),
    settings: Some(SettingsDef {
        docs: &[PlannerMargins::DOCS],
        read,
        defaults: defaults_of::<PlannerMargins>,
    }),
    epoch: 1,
    style: style((0, 150, 170), Marker::Square, (30, 6)),
};

fn read(given: &Mapping) -> Result<Read> {
    refuse_unknown(given, &[PlannerMargins::DOCS], "kf-lookahead.")?;
    let margins = planner_margins(given, "kf-lookahead.")?;
    Ok(Read {
        normalised: super::settings::non_default(&margins),
        bound: None,
        make: Some(std::sync::Arc::new(move || {
            Box::new(KfLookahead::new(LookaheadConfig {
                margins,
                ..LookaheadConfig::default()
            })) as Box<dyn Policy>
        })),
    })
}
