//! KF-ROBUST, ours: the one-slot planner that knows the uncertainty's statistics
//! (`uav_isac_sim::baselines::kf_robust`); its settings come from YAML (`evaluate --settings`).

use super::look::{style, Marker};
use super::{Acts, PolicyMaker, SchemeDef};
use crate::error::Result;
use uav_isac_sim::baselines::kf_robust::{KfRobust, RobustConfig};
use uav_isac_sim::baselines::Policy;

/// Its descriptor.
pub const SCHEME: SchemeDef = SchemeDef {
    name: "kf-robust",
    label: "KF-ROBUST (ours)",
    acts: Acts::Baseline(|| Box::new(KfRobust::default())),
    settings: Some(settings),
    knobs: &[],
    epoch: 1,
    style: style((170, 0, 60), Marker::Diamond, (18, 4)),
};

fn settings(text: &str, origin: &str) -> Result<PolicyMaker> {
    let config = RobustConfig::from_yaml(text, origin)?;
    Ok(std::sync::Arc::new(move || {
        Box::new(KfRobust::new(config.clone())) as Box<dyn Policy>
    }))
}
