//! KF-SEARCH, ours: the deep causal search with one budget knob
//! (`uav_isac_sim::baselines::kf_search`); its settings come from YAML (`evaluate --settings`).

use super::look::{style, Marker};
use super::{Acts, Knob, PolicyMaker, SchemeDef};
use crate::error::Result;
use uav_isac_sim::baselines::kf_search::{KfSearch, SearchConfig};
use uav_isac_sim::baselines::Policy;

/// Its descriptor.
pub const SCHEME: SchemeDef = SchemeDef {
    name: "kf-search",
    label: "KF-SEARCH (ours)",
    acts: Acts::Baseline(|| Box::new(KfSearch::default())),
    settings: Some(settings),
    knobs: &[Knob::PlannerMargins],
    epoch: 1,
    style: style((60, 60, 200), Marker::Cross, (10, 3)),
};

fn settings(text: &str, origin: &str) -> Result<PolicyMaker> {
    let config = SearchConfig::from_yaml(text, origin)?;
    Ok(std::sync::Arc::new(move || {
        Box::new(KfSearch::new(&config)) as Box<dyn Policy>
    }))
}
