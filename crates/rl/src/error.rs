//! The learning layer's error type: what can go wrong in networks, training and run files,
//! with the simulator's errors wrapped as they came (their message and source unchanged).

use std::path::PathBuf;

/// The simulator's error, which [`Error::Sim`] wraps.
pub use uav_isac_sim::Error as SimError;

/// Everything that can go wrong in the learning layer.
#[derive(Debug, thiserror::Error)]
pub enum Error {
    /// An error of the simulator (a parameter, a YAML file, an I/O failure, a non-finite
    /// value, a buffer of the wrong length).
    #[error(transparent)]
    Sim(#[from] SimError),
    /// A tensor (safetensors) that cannot be written, read or used.
    #[error("{path}: {message}")]
    Tensor {
        /// The file.
        path: PathBuf,
        /// What is wrong.
        message: String,
    },
    /// A training checkpoint that cannot be written, read or used for this run.
    #[error("checkpoint {path}: {message}")]
    Checkpoint {
        /// The checkpoint file.
        path: PathBuf,
        /// What is wrong.
        message: String,
    },
    /// Training stopped on request (SIGTERM, SIGUSR1, SIGINT) after saving a checkpoint.
    #[error("interrupted after episode {episode}; state saved in {checkpoint} (run the same command again to resume)")]
    Interrupted {
        /// Where the state was saved.
        checkpoint: PathBuf,
        /// Finished episodes at the stop.
        episode: usize,
    },
}

/// The learning layer's result type.
pub type Result<T, E = Error> = std::result::Result<T, E>;

impl Error {
    /// A parameter (or hyperparameter) outside its valid range: [`SimError::InvalidParam`].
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
        SimError::Yaml {
            path: path.to_string(),
            message: message.to_string(),
        }
        .into()
    }

    /// A non-finite `quantity` at `location` (an update, a file).
    pub fn non_finite(quantity: impl Into<String>, location: impl Into<String>) -> Self {
        SimError::NonFinite {
            quantity: quantity.into(),
            location: location.into(),
        }
        .into()
    }

    /// A tensor file `path` that cannot be written, read or used.
    pub fn tensor(path: impl Into<PathBuf>, e: impl std::fmt::Display) -> Self {
        Error::Tensor {
            path: path.into(),
            message: e.to_string(),
        }
    }

    /// Whether training stopped on request after saving its checkpoint (run again to resume).
    pub fn is_interrupted(&self) -> bool {
        matches!(self, Error::Interrupted { .. })
    }
}
