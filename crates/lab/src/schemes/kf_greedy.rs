//! KF-GREEDY, ours: the one-slot planner (`uav_isac_sim::baselines::kf_greedy`).

use super::look::{style, Marker};
use super::settings::{defaults_of, planner_margins, refuse_unknown, Read, SettingsDef};
use super::{Acts, SchemeDef};
use crate::error::Result;
use uav_isac_sim::baselines::kf_greedy::KfGreedy;
use uav_isac_sim::baselines::kf_greedy::PlannerMargins;
use uav_isac_sim::baselines::Policy;
use uav_isac_sim::yaml::Mapping;

/// Its descriptor.
pub const SCHEME: SchemeDef = SchemeDef {
    name: "kf-greedy",
    label: "KF-GREEDY (ours)",
    acts: Acts::Baseline(|| Box::new(KfGreedy::default())),
    settings: Some(SettingsDef {
        docs: &[PlannerMargins::DOCS],
        read,
        defaults: defaults_of::<PlannerMargins>,
    }),
    epoch: 1,
    style: style((120, 0, 140), Marker::TriangleDown, (24, 8)),
};

fn read(given: &Mapping) -> Result<Read> {
    refuse_unknown(given, &[PlannerMargins::DOCS], "kf-greedy.")?;
    let margins = planner_margins(given, "kf-greedy.")?;
    Ok(Read {
        normalised: super::settings::non_default(&margins),
        bound: None,
        make: Some(std::sync::Arc::new(move || {
            Box::new(KfGreedy::new(margins)) as Box<dyn Policy>
        })),
    })
}
