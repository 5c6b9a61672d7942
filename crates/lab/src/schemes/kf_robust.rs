//! KF-ROBUST, ours: the one-slot planner that knows the uncertainty's statistics
//! (`uav_isac_sim::baselines::kf_robust`); its settings come from YAML (`evaluate --settings`).

use super::look::{style, Marker};
use super::settings::{config_of, defaults_of, non_default, refuse_unknown, Read, SettingsDef};
use super::{Acts, SchemeDef};
use crate::error::Result;
use uav_isac_sim::baselines::kf_robust::{KfRobust, RobustConfig};
use uav_isac_sim::baselines::Policy;
use uav_isac_sim::yaml::Mapping;

/// Its descriptor.
pub const SCHEME: SchemeDef = SchemeDef {
    name: "kf-robust",
    label: "KF-ROBUST (ours)",
    acts: Acts::Baseline(|| Box::new(KfRobust::default())),
    settings: Some(SettingsDef {
        docs: &[RobustConfig::DOCS],
        read,
        defaults: defaults_of::<RobustConfig>,
    }),
    epoch: 1,
    style: style((170, 0, 60), Marker::Diamond, (18, 4)),
};

fn read(given: &Mapping) -> Result<Read> {
    refuse_unknown(given, &[RobustConfig::DOCS], "kf-robust.")?;
    let config: RobustConfig = config_of(given, RobustConfig::DOCS, "kf-robust.")?;
    config.validate()?;
    Ok(Read {
        normalised: non_default(&config),
        bound: None,
        make: Some(std::sync::Arc::new(move || {
            Box::new(KfRobust::new(config.clone())) as Box<dyn Policy>
        })),
    })
}
