//! The crate's one error type. Every fallible library call returns it; the binary prints it as a
//! single `error: …` line and exits non-zero.

use std::path::PathBuf;

/// Everything that can go wrong in polebench, each variant saying what and where.
#[derive(Debug, thiserror::Error)]
pub enum Error {
    /// A value given by the user (flag, config key, state component) is unusable.
    #[error("invalid {what}: {detail}")]
    InvalidInput { what: String, detail: String },

    /// The environment was stepped after its episode ended.
    #[error("episode already finished (terminated or truncated); call reset() before stepping again")]
    EpisodeFinished,

    /// Reading or writing a file failed.
    #[error("{path}: {source}")]
    Io {
        path: PathBuf,
        #[source]
        source: std::io::Error,
    },

    /// A file exists but its contents are not what polebench wrote.
    #[error("{path}: {detail}")]
    Corrupt { path: PathBuf, detail: String },

    /// A numerical procedure failed to produce a trustworthy answer.
    #[error("{0}")]
    Numerical(String),
}

impl Error {
    /// Shorthand for [`Error::InvalidInput`].
    pub fn invalid(what: impl Into<String>, detail: impl Into<String>) -> Self {
        Error::InvalidInput { what: what.into(), detail: detail.into() }
    }

    /// Shorthand for [`Error::Io`].
    pub fn io(path: impl Into<PathBuf>, source: std::io::Error) -> Self {
        Error::Io { path: path.into(), source }
    }
}

/// The crate's result type.
pub type Result<T> = std::result::Result<T, Error>;
