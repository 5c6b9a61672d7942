//! A scheme's settings: the keys of its own configuration (KF-RAND's readings, the planners'
//! margins, KF-SEARCH's budget, KF-ROBUST's options), which are not system parameters. A sweep
//! gives them in `base:`, `axes:` or `paired:` by their key (every scheme of the sweep that has
//! the key reads it) or as `<scheme>.<key>` (that scheme only); `evaluate --set` and
//! `--settings FILE` give them beside `--scheme`. A job carries its scheme's settings
//! normalised: checked, as the configuration writes them back, keys at their defaults left
//! out, so that giving a default changes no job id.

use serde::de::DeserializeOwned;
use serde::Serialize;

use super::PolicyMaker;
use crate::error::{Error, Result};
use uav_isac_sim::baselines::kf_greedy::PlannerMargins;
use uav_isac_sim::yaml::{self, Mapping, Value};

/// Name, unit and meaning of each key of one configuration.
pub type KeyDocs = &'static [(&'static str, &'static str, &'static str)];

/// What a scheme's settings are and how they are read.
pub struct SettingsDef {
    /// The keys, by configuration part (a scheme may combine several: KF-SEARCH's budget and
    /// the planners' margins).
    pub docs: &'static [KeyDocs],
    /// Checks settings (some of the keys; the others at their defaults) and gives them
    /// normalised, with the policy they make (None for a learner: its settings go into its
    /// configuration).
    pub read: fn(&Mapping) -> Result<Read>,
    /// Every key with its default value, in order.
    pub defaults: fn() -> Mapping,
}

impl SettingsDef {
    /// Whether `key` is one of its keys.
    pub fn has(&self, key: &str) -> bool {
        self.keys().any(|k| k == key)
    }

    /// Every key, in order.
    pub fn keys(&self) -> impl Iterator<Item = &'static str> + '_ {
        self.docs.iter().flat_map(|d| d.iter().map(|k| k.0))
    }
}

/// Settings read: normalised, and the policy maker of a baseline.
pub struct Read {
    /// The keys given whose value is not the default, as the configuration writes them.
    pub normalised: Mapping,
    /// A fresh policy with these settings (a baseline's; None for a learner and the bound).
    pub make: Option<PolicyMaker>,
    /// The lower bound's budgets with these settings (None for every other scheme).
    pub bound: Option<uav_isac_sim::bound::Budget>,
}

/// The configuration `T` with the entries of `given` that are its keys (`docs`) set, in
/// order; errors name the key (`<scheme>.<key>` with `prefix`) and the valid keys.
pub fn config_of<T: Serialize + DeserializeOwned + Default>(
    given: &Mapping,
    docs: KeyDocs,
    prefix: &str,
) -> Result<T> {
    let mut config = T::default();
    for (k, v) in given {
        let Some(key) = k.as_str() else {
            return Err(Error::param(
                prefix,
                yaml::to_inline(k),
                "a key must be a string",
            ));
        };
        if let Some(doc) = docs.iter().find(|d| d.0 == key) {
            config = yaml::with_field(&config, key, v.clone(), prefix, doc.2)?;
        }
    }
    Ok(config)
}

/// The keys of `given` that none of `parts` has: an error naming the first, with the valid
/// keys.
pub fn refuse_unknown(given: &Mapping, parts: &[KeyDocs], prefix: &str) -> Result<()> {
    for k in given.keys() {
        let key = k.as_str().unwrap_or_default();
        if !parts.iter().any(|d| d.iter().any(|e| e.0 == key)) {
            let valid: Vec<&str> = parts.iter().flat_map(|d| d.iter().map(|e| e.0)).collect();
            return Err(Error::unknown(
                &format!("{prefix}{}", yaml::to_inline(k)),
                &valid.join(", "),
            ));
        }
    }
    Ok(())
}

/// `config`'s entries whose value differs from the default's, in its order.
pub fn non_default<T: Serialize + Default>(config: &T) -> Mapping {
    let (Value::Mapping(all), Value::Mapping(default)) = (
        yaml::to_value_without(config, |_, _| false),
        yaml::to_value_without(&T::default(), |_, _| false),
    ) else {
        return Mapping::new();
    };
    all.into_iter()
        .filter(|(k, v)| default.get(k) != Some(v))
        .collect()
}

/// Every entry of `T`'s default configuration, in order.
pub fn defaults_of<T: Serialize + Default>() -> Mapping {
    match yaml::to_value_without(&T::default(), |_, _| false) {
        Value::Mapping(m) => m,
        _ => Mapping::new(),
    }
}

/// Settings as YAML text (a `--settings` file), as a mapping; `origin` names it in errors.
pub fn from_text(text: &str, origin: &str) -> Result<Mapping> {
    match yaml::parse::<Option<Mapping>>(text, origin)? {
        Some(m) => Ok(m),
        None => Ok(Mapping::new()),
    }
}

/// The planners' margins among `given` (its other keys are not theirs), checked.
pub fn planner_margins(given: &Mapping, prefix: &str) -> Result<PlannerMargins> {
    let margins: PlannerMargins = config_of(given, PlannerMargins::DOCS, prefix)?;
    margins.validate()?;
    Ok(margins)
}
