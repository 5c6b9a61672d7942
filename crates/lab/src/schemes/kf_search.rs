//! KF-SEARCH, ours: the deep causal search with one budget knob
//! (`uav_isac_sim::baselines::kf_search`); its settings come from YAML (`evaluate --settings`).

use super::look::{style, Marker};
use super::settings::{
    config_of, defaults_of, non_default, planner_margins, refuse_unknown, Read, SettingsDef,
};
use super::{Acts, SchemeDef};
use crate::error::Result;
use uav_isac_sim::baselines::kf_greedy::PlannerMargins;
use uav_isac_sim::baselines::kf_search::{KfSearch, SearchConfig};
use uav_isac_sim::baselines::Policy;
use uav_isac_sim::yaml::Mapping;

/// Its descriptor.
pub const SCHEME: SchemeDef = SchemeDef {
    name: "kf-search",
    label: "KF-SEARCH (ours)",
    acts: Acts::Baseline(|| Box::new(KfSearch::default())),
    settings: Some(SettingsDef {
        docs: &[SearchConfig::DOCS, PlannerMargins::DOCS],
        read,
        defaults: search_defaults,
    }),
    epoch: 1,
    style: style((60, 60, 200), Marker::Cross, (10, 3)),
};

fn search_defaults() -> Mapping {
    let mut m = defaults_of::<SearchConfig>();
    m.extend(defaults_of::<PlannerMargins>());
    m
}

fn read(given: &Mapping) -> Result<Read> {
    refuse_unknown(
        given,
        &[SearchConfig::DOCS, PlannerMargins::DOCS],
        "kf-search.",
    )?;
    let config: SearchConfig = config_of(given, SearchConfig::DOCS, "kf-search.")?;
    config.validate()?;
    let margins = planner_margins(given, "kf-search.")?;
    let mut normalised = non_default(&config);
    normalised.extend(non_default(&margins));
    Ok(Read {
        normalised,
        bound: None,
        make: Some(std::sync::Arc::new(move || {
            Box::new(KfSearch::new(&config, margins)) as Box<dyn Policy>
        })),
    })
}
