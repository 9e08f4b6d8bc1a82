//! # fmi-export-layer
//!
//! The one co-simulation export layer of this project, for FMI 2.0 and FMI 3.0 from the
//! same model. A model crate describes its variables once ([`ModelInfo`], [`Variable`],
//! best as one [`variable_table!`] row per variable),
//! implements [`Model`] (build from parameters, one step, exact state encoding) and calls
//! [`export_fmu!`]. This crate supplies everything else, written once for every FMU:
//!
//! - all 34 `fmi2*` functions of FMI 2.0 co-simulation ([`fmi2`]) and all 75 `fmi3*`
//!   functions of FMI 3.0 ([`fmi3`]; co-simulation works, the rest returns `fmi3Error`)
//!   under their standard names, in one binary: the two versions' symbols differ, so one
//!   shared library serves both FMUs of a model;
//! - the co-simulation state machine of both versions: a call the standard forbids in the
//!   current state returns Error with a log message ([`instance`]);
//! - argument checks, shared by both versions ([`ffi`], [`instance`]): unknown value
//!   references, wrong types, arrays where scalars are, non-finite Reals, values outside
//!   `min`/`max`, setting outputs or fixed parameters after initialization are refused
//!   and change nothing;
//! - logging through the importer's callback (which may be NULL) with the categories of
//!   [`description::LOG_CATEGORIES`] and SetDebugLogging;
//! - Reset, FMU state get/set/free and a versioned, checksummed serialization that
//!   rejects bytes of another FMU or version ([`state`]); the bytes are the same in both
//!   versions;
//! - `modelDescription.xml` of both versions and `documentation/index.html` generated
//!   from the same table, and a GUID (FMI 3.0: instantiation token) derived from the
//!   interface ([`description`]).
//!
//! The layer never touches the host's floating-point environment or global state;
//! instances are independent heap objects.

pub mod description;
pub mod ffi;
pub mod fmi2;
pub mod fmi3;
pub mod instance;
pub mod state;
pub mod status;
pub mod table;
pub mod testing;
pub mod values;
pub mod variables;

pub use description::ModelInfo;
pub use instance::{FmiVersion, FsmState, Instance, Logger, Model, Status, Values};
pub use values::Value;
pub use variables::{BaseType, Causality, Kind, Variable};

/// Exports a [`Model`] as both an FMI 2.0 and an FMI 3.0 co-simulation FMU from one
/// cdylib: [`export_fmi2!`] and [`export_fmi3!`]. Use once per cdylib crate.
#[macro_export]
macro_rules! export_fmu {
    ($model:ty) => {
        $crate::export_fmi2!($model);
        $crate::export_fmi3!($model);
    };
}
