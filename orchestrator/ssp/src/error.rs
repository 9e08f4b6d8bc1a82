//! Errors reading a system file.

use std::path::{Path, PathBuf};

/// Errors reading a system file. Every variant names the file.
#[derive(Debug, thiserror::Error)]
pub enum SspError {
    #[error("cannot read {path}: {source}")]
    Io {
        path: PathBuf,
        #[source]
        source: std::io::Error,
    },
    #[error("{path}: malformed XML near byte {pos}: {msg}")]
    Xml { path: PathBuf, pos: u64, msg: String },
    #[error("{path}: {msg}")]
    Invalid { path: PathBuf, msg: String },
}

pub(crate) fn invalid(path: &Path, msg: impl Into<String>) -> SspError {
    SspError::Invalid { path: path.to_owned(), msg: msg.into() }
}
