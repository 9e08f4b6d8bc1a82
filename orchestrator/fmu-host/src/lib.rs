//! `fmu-host`: imports FMI 2.0 and 3.0 co-simulation FMUs through the `fmi` crate and runs them.
//!
//! | module | concept |
//! | --- | --- |
//! | [`archive`] | an FMU zip checked before anything is extracted (zip-slip, bombs, links) |
//! | [`cache`] | one extraction of each FMU file per process |
//! | [`load`] | loading an FMU: archive, version, variables, binary, instance |
//! | [`fmu`] | one imported and instantiated FMU, FMI 2.0 or 3.0 behind one interface: every call's status checked, errors that name the call, the instance, the file, the time and the FMU's last log line |
//! | [`fmi3`] | FMI 3.0 co-simulation instances on the raw bindings (states included) |
//! | [`md3`] | reading an FMI 3.0 modelDescription.xml (the `fmi` crate 0.8's reader refuses standard attributes) |
//! | [`var`] | its variables (type, causality, variability, start) |
//! | [`pyfmu`] | pythonfmu FMUs: libpython loaded globally before their binary |
//! | [`logcap`] | FMU log messages through `log`, the last line per instance kept for errors |
//! | [`interface`] | checking an FMU against an expected set of variables |
//! | [`system`] | FMUs wired from an SSP system structure into a typed value store |
//! | [`simulate`] | one FMU from an input CSV to an output CSV, as `fmpy simulate` does |
//! | [`cosim`] | plain co-simulation of a system, and `.ssp` export |
//! | [`files`] | atomic file writes |
//!
//! The crate knows nothing of the reaching experiment: it is a small FMI master that a
//! protocol (the `reach` crate) drives.

// `FmuCallError` (128 bytes: names, the FMU's last log line, times) is the error of every
// FMI call; it is returned once, when a run stops: boxing it would only change the API.
#![allow(clippy::result_large_err)]

pub mod archive;
pub mod cache;
pub mod cosim;
pub mod files;
pub mod fmi3;
pub mod fmu;
pub mod interface;
pub mod load;
pub mod logcap;
pub mod md3;
pub mod pyfmu;
pub mod simulate;
mod store;
pub mod system;
pub mod var;
mod wiring;

pub use fmu::{Fmu, FmuCallError};
pub use load::LoadError;
pub use system::{BoolSlot, RealSlot, Slot, Sources, System};
pub use var::{Causality, Initial, VarInfo, VarType, Variability};
