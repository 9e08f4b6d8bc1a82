//! The one error type of the crate.

use thiserror::Error;

/// Everything that can go wrong in the learner: a bad configuration, a bad step input,
/// or a saved state that cannot be restored.
#[derive(Debug, Clone, PartialEq, Error)]
pub enum LearnerError {
    /// A configuration field is out of its allowed domain.
    #[error("invalid learner configuration: `{field}` {reason}")]
    InvalidConfig {
        /// Name of the offending [`crate::LearnerConfig`] field.
        field: &'static str,
        /// What is wrong with it.
        reason: String,
    },
    /// A step input is not finite, or `ability` lies outside [0, 1]. The learner state is unchanged.
    #[error("invalid step input: `{field}` = {value} {reason}; the learner state is unchanged")]
    InvalidInput {
        /// Name of the offending [`crate::StepInput`] field.
        field: &'static str,
        /// The rejected value.
        value: f64,
        /// Why it was rejected.
        reason: &'static str,
    },
    /// The bytes do not start with the learner-state magic header.
    #[error("not a reach-learner state: the magic header is missing")]
    BadMagic,
    /// The bytes are a learner state of another format version.
    #[error("unsupported reach-learner state format version {found} (this build reads version {expected})")]
    UnsupportedVersion {
        /// Version found in the header.
        found: u32,
        /// Version this build reads and writes.
        expected: u32,
    },
    /// The bytes end before the state does (or carry extra bytes after it).
    #[error("learner state has the wrong length: {found} bytes, expected {expected}")]
    WrongLength {
        /// Number of bytes given.
        found: usize,
        /// Number of bytes a state of this configuration has.
        expected: usize,
    },
    /// The checksum over the state does not match: the bytes were altered.
    #[error("learner state checksum mismatch: the bytes are corrupt")]
    Checksum,
    /// The state decodes but its content is inconsistent.
    #[error("corrupt learner state: {0}")]
    Corrupt(String),
}
