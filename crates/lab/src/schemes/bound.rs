//! The AoI lower bound (`uav_isac_sim::bound`): evaluated like a baseline, but nothing acts.
//! Its settings are its searches' budgets (`uav_isac_sim::bound::Budget`): more only
//! tightens, and the record's rows are at the defaults.

use super::look::{style, Marker};
use super::settings::{config_of, defaults_of, non_default, refuse_unknown, Read, SettingsDef};
use super::{Acts, SchemeDef};
use crate::error::Result;
use uav_isac_sim::bound::Budget;
use uav_isac_sim::yaml::Mapping;

/// Its descriptor. Figures draw it as a shaded floor, not as a policy's line.
pub const SCHEME: SchemeDef = SchemeDef {
    name: "bound",
    label: "Lower bound",
    acts: Acts::Bound,
    settings: Some(SettingsDef {
        docs: &[Budget::DOCS],
        read,
        defaults: defaults_of::<Budget>,
    }),
    epoch: uav_isac_sim::bound::EPOCH,
    style: style((110, 110, 110), Marker::Square, (2, 10)),
};

fn read(given: &Mapping) -> Result<Read> {
    refuse_unknown(given, &[Budget::DOCS], "bound.")?;
    let budget: Budget = config_of(given, Budget::DOCS, "bound.")?;
    budget.validate()?;
    Ok(Read {
        normalised: non_default(&budget),
        make: None,
        bound: Some(budget),
    })
}
