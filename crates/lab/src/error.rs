//! The experiment layer's error type: result tables, figures, generated docs and thread
//! pools, with the learning layer's errors (and through them the simulator's) wrapped as they
//! came. Causes from other libraries (polars, plotters) are part of the message rather than a
//! separate source, so that a printed cause chain says each once.

use std::path::PathBuf;

pub use uav_isac_rl::error::SimError;
/// The learning layer's error, which [`Error::Rl`] wraps.
pub use uav_isac_rl::Error as RlError;

/// Everything that can go wrong in the experiment layer.
#[derive(Debug, thiserror::Error)]
pub enum Error {
    /// An error of the learning layer, or of the simulator below it.
    #[error(transparent)]
    Rl(#[from] RlError),
    /// A Parquet/DataFrame failure on a named file (or `<what>` for a table being built).
    #[error("{path}: {message}")]
    Table {
        /// The file (or `<what>` for a table being built).
        path: PathBuf,
        /// What is wrong.
        message: String,
    },
    /// A figure that cannot be drawn.
    #[error("figure {figure}: drawing failed: {message}")]
    Plot {
        /// The figure's name.
        figure: String,
        /// The drawing backend's error.
        message: String,
    },
    /// A thread pool that cannot be built.
    #[error("thread pool: {message}")]
    Pool {
        /// Why it could not be built.
        message: String,
    },
    /// A generated table's specification (a marker's text) that names no table.
    #[error("{message}")]
    DocSpec {
        /// What is wrong with it.
        message: String,
    },
    /// A generated-table marker in a Markdown file that cannot be used (`FILE:LINE`).
    #[error("{location}: {message}")]
    DocTable {
        /// `FILE:LINE` of the marker.
        location: String,
        /// What is wrong.
        message: String,
    },
}

/// The experiment layer's result type.
pub type Result<T, E = Error> = std::result::Result<T, E>;
/// The learning layer's result type (what a learner or a training driver returns).
pub type RlResult<T> = std::result::Result<T, RlError>;
/// The simulator's result type (what an environment or a policy returns).
pub type SimResult<T> = std::result::Result<T, SimError>;

/// A simulator error reaches this layer as the learning layer wraps it, so that each error
/// has one representation here.
impl From<SimError> for Error {
    fn from(e: SimError) -> Self {
        Error::Rl(RlError::Sim(e))
    }
}

impl Error {
    /// A parameter outside its valid range: [`SimError::InvalidParam`].
    pub fn param(name: &str, value: impl std::fmt::Display, reason: impl Into<String>) -> Self {
        SimError::param(name, value, reason).into()
    }

    /// An unknown name among `valid`, with the closest valid one as a hint.
    pub fn unknown(name: &str, valid: &str) -> Self {
        SimError::unknown(name, valid).into()
    }

    /// An I/O failure on the file `path`.
    pub fn io(path: impl Into<PathBuf>, source: std::io::Error) -> Self {
        SimError::io(path, source).into()
    }

    /// A YAML document at `path` that does not parse or does not match its shape.
    pub fn yaml(path: impl std::fmt::Display, message: impl std::fmt::Display) -> Self {
        RlError::yaml(path, message).into()
    }

    /// A table file `path` (or `<what>` being built) that cannot be written, read or used.
    pub fn table(path: impl Into<PathBuf>, e: impl std::fmt::Display) -> Self {
        Error::Table {
            path: path.into(),
            message: e.to_string(),
        }
    }

    /// A figure that cannot be drawn (the figure's name is set where it is known).
    pub fn plot(figure: &str, e: impl std::fmt::Debug) -> Self {
        Error::Plot {
            figure: figure.to_string(),
            message: format!("{e:?}"),
        }
    }

    /// A thread pool that cannot be built.
    pub fn pool(e: impl std::fmt::Display) -> Self {
        Error::Pool {
            message: e.to_string(),
        }
    }

    /// The simulator's error inside, if this is one.
    pub fn sim(&self) -> Option<&SimError> {
        match self {
            Error::Rl(RlError::Sim(e)) => Some(e),
            _ => None,
        }
    }

    /// Whether a training stopped on request after saving its checkpoint (run again to
    /// resume).
    pub fn is_interrupted(&self) -> bool {
        matches!(self, Error::Rl(e) if e.is_interrupted())
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn lower_layers_errors_are_kept_as_they_came() {
        let sim = SimError::param("k_users", 0, "valid range 1..=64");
        let text = sim.to_string();
        let e: Error = sim.into();
        assert_eq!(e.to_string(), text);
        assert!(matches!(e.sim(), Some(SimError::InvalidParam { name, .. }) if name == "k_users"));
        assert!(!e.is_interrupted());
        let rl = RlError::Interrupted {
            checkpoint: "c.safetensors".into(),
            episode: 3,
        };
        let text = rl.to_string();
        let e: Error = rl.into();
        assert!(e.is_interrupted() && e.sim().is_none());
        assert_eq!(e.to_string(), text);
        assert!(Error::table("t.parquet", "bad").sim().is_none());
    }
}
