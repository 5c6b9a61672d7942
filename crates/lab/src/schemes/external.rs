//! Schemes evaluated outside uav-isac: a policy a user trained elsewhere (Python, any
//! framework), evaluated on our episodes by a binding (`uav_isac.evaluate_sweep`). A results
//! directory declares them in `external.yaml` — name, label and the sweeps they were
//! evaluated on — so that their job files are merged into those sweeps' tables and drawn in
//! the figures with an automatic style. A scheme in a table that is neither registered nor
//! declared is an error, never dropped.

use std::collections::BTreeMap;
use std::path::{Path, PathBuf};

use serde::{Deserialize, Serialize};

use super::Scheme;
use crate::error::{Error, Result};

/// The declarations' file in a results directory.
pub const FILE: &str = "external.yaml";

/// One declared external scheme.
#[derive(Debug, Clone, PartialEq, Eq, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct Declaration {
    /// Label in legends and tables.
    pub label: String,
    /// The sweeps (by name) whose tables hold this scheme's evaluations.
    pub sweeps: Vec<String>,
}

/// A declared external scheme with its name.
#[derive(Debug, Clone, PartialEq, Eq)]
pub struct ExternalScheme {
    /// Name in job specifications and tables (`ppo-mine`).
    pub name: String,
    /// Label in legends and tables.
    pub label: String,
    /// The sweeps it was evaluated on.
    pub sweeps: Vec<String>,
}

/// The path of `root`'s declarations.
pub fn path(root: &Path) -> PathBuf {
    root.join(FILE)
}

/// Checks an external scheme's name and label: a name of lowercase letters, digits and `-`
/// (it names rows and job specifications), not a registered scheme's, and a label that no
/// registered scheme has.
pub fn validate(name: &str, label: &str) -> Result<()> {
    let ok = !name.is_empty()
        && name.len() <= 40
        && name.starts_with(|c: char| c.is_ascii_lowercase())
        && name
            .chars()
            .all(|c| c.is_ascii_lowercase() || c.is_ascii_digit() || c == '-');
    if !ok {
        return Err(Error::param(
            "scheme",
            format!("{name:?}"),
            "an external scheme's name is 1 to 40 lowercase letters, digits and `-`, starting with a letter",
        ));
    }
    if name.parse::<Scheme>().is_ok() {
        return Err(Error::param(
            "scheme",
            name,
            format!(
                "a registered scheme's name; an external scheme needs its own (registered: {})",
                Scheme::valid_names()
            ),
        ));
    }
    let label = label.trim();
    if label.is_empty() || label.len() > 60 {
        return Err(Error::param(
            "label",
            format!("{label:?}"),
            "1 to 60 characters",
        ));
    }
    if let Some(s) = Scheme::all().find(|s| s.label() == label) {
        return Err(Error::param(
            "label",
            label,
            format!("the label of registered scheme {s}"),
        ));
    }
    Ok(())
}

/// The external schemes `root` declares, by name (none when it has no `external.yaml`). A
/// file that does not parse, or an entry with a bad name or label, is an error naming it.
pub fn declared(root: &Path) -> Result<Vec<ExternalScheme>> {
    let file = path(root);
    if !file.exists() {
        return Ok(Vec::new());
    }
    let decls: BTreeMap<String, Declaration> = uav_isac_sim::yaml::parse_file(&file)?;
    decls
        .into_iter()
        .map(|(name, d)| {
            validate(&name, &d.label)
                .map_err(|e| Error::yaml(file.display(), format!("entry `{name}`: {e}")))?;
            Ok(ExternalScheme {
                name,
                label: d.label,
                sweeps: d.sweeps,
            })
        })
        .collect()
}

/// Declares `name` (with `label`) as evaluated on sweep `sweep` in `root`, keeping every other
/// declaration; the file is replaced atomically. Re-declaring a name with another label
/// relabels it.
pub fn declare(root: &Path, name: &str, label: &str, sweep: &str) -> Result<()> {
    validate(name, label)?;
    let mut decls: BTreeMap<String, Declaration> = declared(root)?
        .into_iter()
        .map(|s| {
            let d = Declaration {
                label: s.label,
                sweeps: s.sweeps,
            };
            (s.name, d)
        })
        .collect();
    let d = decls.entry(name.to_string()).or_insert(Declaration {
        label: label.trim().to_string(),
        sweeps: Vec::new(),
    });
    d.label = label.trim().to_string();
    if !d.sweeps.iter().any(|s| s == sweep) {
        d.sweeps.push(sweep.to_string());
        d.sweeps.sort();
    }
    let text = format!(
        "# Schemes evaluated outside uav-isac (uav_isac.evaluate_sweep); their job files are\n\
         # merged into the tables of the sweeps listed, and drawn with an automatic style.\n{}",
        uav_isac_sim::yaml::to_string(&decls)
    );
    uav_isac_sim::io::write_atomic(&path(root), |f| {
        use std::io::Write;
        f.write_all(text.as_bytes())
            .map_err(|e| Error::io(path(root), e))
    })
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn names_and_labels_are_checked() {
        assert!(validate("ppo-mine", "PPO (mine)").is_ok());
        for (name, label) in [
            ("sac", "x"),
            ("PPO", "x"),
            ("ppo mine", "x"),
            ("", "x"),
            ("ppo", ""),
            ("ppo", "A2C"),
        ] {
            assert!(validate(name, label).is_err(), "{name:?} {label:?}");
        }
    }

    #[test]
    fn declare_adds_sweeps_and_keeps_the_others() {
        let dir = std::env::temp_dir().join(format!("uav-isac-ext-{}", std::process::id()));
        let _ = std::fs::remove_dir_all(&dir);
        assert!(declared(&dir).unwrap().is_empty());
        declare(&dir, "ppo-mine", "PPO (mine)", "users").unwrap();
        declare(&dir, "dqn", "DQN", "users").unwrap();
        declare(&dir, "ppo-mine", "PPO (mine)", "gamma_th").unwrap();
        let d = declared(&dir).unwrap();
        assert_eq!(d.len(), 2);
        assert_eq!(d[1].name, "ppo-mine");
        assert_eq!(d[1].sweeps, ["gamma_th", "users"]);
        std::fs::write(path(&dir), "sac:\n  label: S\n  sweeps: []\n").unwrap();
        let e = declared(&dir).unwrap_err().to_string();
        assert!(e.contains("external.yaml") && e.contains("sac"), "{e}");
        std::fs::remove_dir_all(&dir).unwrap();
    }
}
