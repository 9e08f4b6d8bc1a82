//! The two plain types every layer shares: the FMI version of an instance and the status
//! of a call (a leaf: it imports nothing of the crate; the C ABI's status types convert from
//! [`Status`] in [`crate::fmi2`] and [`crate::fmi3`]).

/// The FMI version an instance was created through (by `fmi2Instantiate` or
/// `fmi3InstantiateCoSimulation`); it selects names in messages and the getter rule.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub enum FmiVersion {
    /// FMI 2.0.
    V2,
    /// FMI 3.0.
    V3,
}

impl FmiVersion {
    /// The function-name prefix, `fmi2` or `fmi3`.
    pub fn prefix(self) -> &'static str {
        match self {
            FmiVersion::V2 => "fmi2",
            FmiVersion::V3 => "fmi3",
        }
    }
    /// `2.0` or `3.0`.
    pub fn number(self) -> &'static str {
        match self {
            FmiVersion::V2 => "2.0",
            FmiVersion::V3 => "3.0",
        }
    }
}

/// The status of a call in both versions (`fmi2Status` and `fmi3Status` number these five
/// the same; FMI 2.0's `fmi2Pending` is never returned).
#[derive(Clone, Copy, Debug, PartialEq, Eq, PartialOrd, Ord)]
pub enum Status {
    /// All well.
    OK,
    /// Something questionable, results usable.
    Warning,
    /// The call was refused; the instance can go on.
    Discard,
    /// The call failed; see the log.
    Error,
    /// The instance is unusable.
    Fatal,
}
