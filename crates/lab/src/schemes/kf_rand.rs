//! KF-RAND, the paper's random-action baseline around the filtered target
//! (`uav_isac_sim::baselines::kf_rand`).

use super::look::{style, Marker};
use super::settings::{config_of, defaults_of, non_default, refuse_unknown, Read, SettingsDef};
use super::{Acts, SchemeDef};
use crate::error::Result;
use uav_isac_sim::baselines::kf_rand::{KfRand, KfRandConfig};
use uav_isac_sim::baselines::Policy;
use uav_isac_sim::yaml::Mapping;

/// Its descriptor.
pub const SCHEME: SchemeDef = SchemeDef {
    name: "kf-rand",
    label: "KF-RAND",
    acts: Acts::Baseline(|| Box::new(KfRand::default())),
    settings: Some(SettingsDef {
        docs: &[KfRandConfig::DOCS],
        read,
        defaults: defaults_of::<KfRandConfig>,
    }),
    epoch: 1,
    style: style((0, 140, 70), Marker::Diamond, (40, 12)),
};

fn read(given: &Mapping) -> Result<Read> {
    refuse_unknown(given, &[KfRandConfig::DOCS], "kf-rand.")?;
    let config: KfRandConfig = config_of(given, KfRandConfig::DOCS, "kf-rand.")?;
    config.validate()?;
    Ok(Read {
        normalised: non_default(&config),
        bound: None,
        make: Some(std::sync::Arc::new(move || {
            Box::new(KfRand::new(config.clone())) as Box<dyn Policy>
        })),
    })
}
