//! # fmi2-export
//!
//! The one FMI 2.0 co-simulation export layer of this project. A model crate describes
//! its variables once ([`ModelInfo`], [`Variable`]), implements [`Model`] (build from
//! parameters, one step, exact state encoding) and calls [`export_fmu!`]. This crate
//! supplies everything else, written once for every FMU:
//!
//! - all 34 `fmi2*` functions of the co-simulation API under their standard names, each
//!   checking its pointers and catching panics ([`ffi`]);
//! - the FMI 2.0 state machine: a call the standard forbids in the current state returns
//!   `fmi2Error` with a log message ([`instance`]);
//! - argument checks: unknown value references, wrong types, non-finite Reals, setting
//!   outputs or fixed parameters after initialization are refused and change nothing;
//! - logging through the importer's callback (which may be NULL) with the categories of
//!   [`description::LOG_CATEGORIES`] and `fmi2SetDebugLogging`;
//! - `fmi2Reset`, FMU state get/set/free and a versioned, checksummed serialization that
//!   rejects bytes of another FMU or version ([`state`]);
//! - `modelDescription.xml` and `documentation/index.html` generated from the same table,
//!   and a GUID derived from the interface ([`description`]).
//!
//! The layer never touches the host's floating-point environment or global state;
//! instances are independent heap objects.

pub mod description;
pub mod ffi;
pub mod instance;
pub mod state;
pub mod testing;
pub mod types;
pub mod variables;

pub use description::ModelInfo;
pub use instance::{FsmState, Instance, Logger, Model, Values};
pub use variables::{Causality, Kind, Variable};
