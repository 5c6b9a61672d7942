//! The simulator's error type: every fallible public function of this crate returns
//! [`Result`]. The layers above wrap it in their own (`uav_isac_rl::Error`,
//! `uav_isac_lab::Error`).
//!
//! Messages are written for the person who typed the bad value: they name the parameter (or
//! file, or key) and the valid range, so the binary can print them unchanged.

use std::path::PathBuf;

/// Everything that can go wrong in the simulator.
#[derive(Debug, thiserror::Error)]
pub enum Error {
    /// A parameter is outside its valid range or inconsistent with another one.
    #[error("invalid parameter `{name}` = {value}: {reason}")]
    InvalidParam {
        /// The parameter (or `section.key`).
        name: String,
        /// The value given, as text.
        value: String,
        /// Why it is invalid, with the valid range.
        reason: String,
    },
    /// A `--set` name or YAML key that no parameter has (`hint`: " (did you mean …?)" when a
    /// valid name is close).
    #[error("unknown parameter `{name}`{hint}; valid names: {valid}")]
    UnknownParam {
        /// The name given.
        name: String,
        /// " (did you mean …?)", or empty.
        hint: String,
        /// The valid names, comma separated.
        valid: String,
    },
    /// A YAML document that does not parse or does not match the expected shape.
    #[error("{path}: {message}")]
    Yaml {
        /// The file (`FILE:LINE` when the line is known) or the document's origin.
        path: String,
        /// What is wrong.
        message: String,
    },
    /// An I/O failure on a named file. The OS error is part of the message (not a separate
    /// cause), so a printed cause chain says it once.
    #[error("{path}: {err}")]
    Io {
        /// The file.
        path: PathBuf,
        /// The operating system's error.
        err: std::io::Error,
    },
    /// A non-finite value appeared where a finite one is required.
    #[error("non-finite {quantity} at {location}")]
    NonFinite {
        /// What was not finite (a loss, a gradient, a parameter, an action).
        quantity: String,
        /// Where: an update, an environment step, a file.
        location: String,
    },
    /// An action or observation buffer of the wrong length.
    #[error("{what}: expected length {expected}, got {got}")]
    Shape {
        /// The buffer.
        what: &'static str,
        /// The length it must have.
        expected: usize,
        /// The length it had.
        got: usize,
    },
}

/// The simulator's result type.
pub type Result<T, E = Error> = std::result::Result<T, E>;

impl Error {
    /// A parameter `name` whose `value` is invalid for `reason`.
    pub fn param(name: &str, value: impl std::fmt::Display, reason: impl Into<String>) -> Self {
        Error::InvalidParam {
            name: name.to_string(),
            value: value.to_string(),
            reason: reason.into(),
        }
    }

    /// An unknown name among `valid` (comma separated), with the closest valid one as a hint.
    pub fn unknown(name: &str, valid: &str) -> Self {
        let bare = name.rsplit('.').next().unwrap_or(name);
        let prefix = &name[..name.len() - bare.len()];
        let hint = valid
            .split(',')
            .map(str::trim)
            .filter(|v| !v.is_empty())
            .map(|v| (edit_distance(bare, v), v))
            .filter(|&(d, v)| d <= 3.max(bare.len() / 3) || v.starts_with(bare))
            .min()
            .map(|(_, v)| format!(" (did you mean `{prefix}{v}`?)"))
            .unwrap_or_default();
        Error::UnknownParam {
            name: name.to_string(),
            hint,
            valid: valid.to_string(),
        }
    }

    /// An I/O failure on the file `path`.
    pub fn io(path: impl Into<PathBuf>, source: std::io::Error) -> Self {
        Error::Io {
            path: path.into(),
            err: source,
        }
    }
}

/// Levenshtein distance between two names (for "did you mean" hints).
fn edit_distance(a: &str, b: &str) -> usize {
    let b: Vec<char> = b.chars().collect();
    let mut row: Vec<usize> = (0..=b.len()).collect();
    for (i, ca) in a.chars().enumerate() {
        let mut prev = row[0];
        row[0] = i + 1;
        for (j, &cb) in b.iter().enumerate() {
            let cur = row[j + 1];
            row[j + 1] = (prev + (ca != cb) as usize).min(row[j] + 1).min(cur + 1);
            prev = cur;
        }
    }
    row[b.len()]
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn unknown_names_suggest_the_closest_valid_one() {
        let e = Error::unknown("sigma_req", "k_users, sigma_req_m, gamma_th_db").to_string();
        assert!(e.contains("did you mean `sigma_req_m`?"), "{e}");
        let e = Error::unknown("sac.batchsize", "hidden, batch_size, tau").to_string();
        assert!(e.contains("did you mean `sac.batch_size`?"), "{e}");
        let e = Error::unknown("zzzzzz", "k_users, mx").to_string();
        assert!(!e.contains("did you mean"), "{e}");
        assert_eq!(edit_distance("kitten", "sitting"), 3);
    }
}
