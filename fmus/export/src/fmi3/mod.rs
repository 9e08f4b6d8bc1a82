//! FMI 3.0 co-simulation: the C types, generic implementations of the `fmi3*` functions
//! (thin wrappers over the shared [`crate::ffi`] core and [`Instance`](crate::Instance), the same checks
//! as FMI 2.0), the 3.0 `modelDescription.xml`, and the
//! [`export_fmi3!`](crate::export_fmi3) macro that exports all 75 functions of
//! `fmi3Functions.h` for one model.
//!
//! What FMI 3.0 adds over FMI 2.0 and this FMU does not provide (model exchange,
//! scheduled execution, event mode, clocks, configuration mode, intermediate update,
//! directional and adjoint derivatives, per-element dependencies, arrays) is exported too,
//! because importers load every symbol, and returns `fmi3Error` with a log message naming
//! the capability flag (or NULL, for the other interface types' instantiate functions).
//!
//! One file per group of functions, each with its generic implementations and the part of
//! [`export_fmi3!`](crate::export_fmi3) that exports the group's symbols: `lifecycle`
//! (instantiation, initialization, terminate, reset, logging), `values` (getters and
//! setters of every type), `fmu_state` (FMU states and their serialization), `step`
//! (`fmi3DoStep`, output derivatives) and `unavailable` (what the FMU does not provide).

pub mod types;
pub mod xml;

mod fmu_state;
mod lifecycle;
mod step;
mod unavailable;
mod values;

pub use fmu_state::*;
pub use lifecycle::*;
pub use step::*;
pub use unavailable::*;
pub use values::*;

use crate::status::{FmiVersion, Status};
use types::fmi3Status;

const V: FmiVersion = FmiVersion::V3;

/// All 75 functions of `fmi3Functions.h` (FMI 3.0.2); fmpy loads every one of them.
pub const FMI3_FUNCTIONS: [&str; 75] = [
    "fmi3GetVersion",
    "fmi3SetDebugLogging",
    "fmi3InstantiateModelExchange",
    "fmi3InstantiateCoSimulation",
    "fmi3InstantiateScheduledExecution",
    "fmi3FreeInstance",
    "fmi3EnterInitializationMode",
    "fmi3ExitInitializationMode",
    "fmi3EnterEventMode",
    "fmi3Terminate",
    "fmi3Reset",
    "fmi3GetFloat32",
    "fmi3GetFloat64",
    "fmi3GetInt8",
    "fmi3GetUInt8",
    "fmi3GetInt16",
    "fmi3GetUInt16",
    "fmi3GetInt32",
    "fmi3GetUInt32",
    "fmi3GetInt64",
    "fmi3GetUInt64",
    "fmi3GetBoolean",
    "fmi3GetString",
    "fmi3GetBinary",
    "fmi3GetClock",
    "fmi3SetFloat32",
    "fmi3SetFloat64",
    "fmi3SetInt8",
    "fmi3SetUInt8",
    "fmi3SetInt16",
    "fmi3SetUInt16",
    "fmi3SetInt32",
    "fmi3SetUInt32",
    "fmi3SetInt64",
    "fmi3SetUInt64",
    "fmi3SetBoolean",
    "fmi3SetString",
    "fmi3SetBinary",
    "fmi3SetClock",
    "fmi3GetNumberOfVariableDependencies",
    "fmi3GetVariableDependencies",
    "fmi3GetFMUState",
    "fmi3SetFMUState",
    "fmi3FreeFMUState",
    "fmi3SerializedFMUStateSize",
    "fmi3SerializeFMUState",
    "fmi3DeserializeFMUState",
    "fmi3GetDirectionalDerivative",
    "fmi3GetAdjointDerivative",
    "fmi3EnterConfigurationMode",
    "fmi3ExitConfigurationMode",
    "fmi3GetIntervalDecimal",
    "fmi3GetIntervalFraction",
    "fmi3GetShiftDecimal",
    "fmi3GetShiftFraction",
    "fmi3SetIntervalDecimal",
    "fmi3SetIntervalFraction",
    "fmi3SetShiftDecimal",
    "fmi3SetShiftFraction",
    "fmi3EvaluateDiscreteStates",
    "fmi3UpdateDiscreteStates",
    "fmi3EnterContinuousTimeMode",
    "fmi3CompletedIntegratorStep",
    "fmi3SetTime",
    "fmi3SetContinuousStates",
    "fmi3GetContinuousStateDerivatives",
    "fmi3GetEventIndicators",
    "fmi3GetContinuousStates",
    "fmi3GetNominalsOfContinuousStates",
    "fmi3GetNumberOfEventIndicators",
    "fmi3GetNumberOfContinuousStates",
    "fmi3EnterStepMode",
    "fmi3GetOutputDerivatives",
    "fmi3DoStep",
    "fmi3ActivateModelPartition",
];

/// Why a function that does not apply is refused (the log message's reason).
pub mod why {
    #![allow(missing_docs)]
    pub const MODEL_EXCHANGE: &str = "model exchange is not provided (the FMU has no <ModelExchange> element)";
    pub const SCHEDULED_EXECUTION: &str =
        "scheduled execution is not provided (the FMU has no <ScheduledExecution> element)";
    pub const EVENT_MODE: &str =
        "event mode is not provided (hasEventMode=\"false\"; the FMU is in Step Mode after fmi3ExitInitializationMode)";
    pub const CLOCKS: &str = "clocks are not provided (the FMU has no Clock variables)";
    pub const CONFIGURATION: &str = "configuration mode is not provided (the FMU has no structural parameters)";
    pub const DIRECTIONAL: &str = "directional derivatives are not provided (providesDirectionalDerivatives=\"false\")";
    pub const ADJOINT: &str = "adjoint derivatives are not provided (providesAdjointDerivatives=\"false\")";
    pub const DEPENDENCIES: &str =
        "per-element dependencies are not provided (providesPerElementDependencies=\"false\"; see ModelStructure)";
    pub const EVALUATE: &str = "fmi3EvaluateDiscreteStates is not provided (providesEvaluateDiscreteStates=\"false\")";
}

/// Implements all 75 FMI 3.0 functions for a [`Model`](crate::Model) type under their
/// standard names, plus `reach_fmu_model_description_fmi3` and
/// `reach_fmu_documentation_fmi3` for the packager. [`export_fmu!`](crate::export_fmu)
/// calls it together with [`export_fmi2!`](crate::export_fmi2).
#[macro_export]
macro_rules! export_fmi3 {
    ($model:ty) => {
        /// The exported FMI 3.0 functions (callable from Rust too, e.g. in tests).
        pub mod fmi3_exports {
            #![allow(non_snake_case, clippy::missing_safety_doc, clippy::too_many_arguments)]
            use super::*;
            use std::os::raw::c_char;
            use $crate::fmi3 as ffi;
            use $crate::fmi3::types::*;
            use $crate::fmi3::why;
            use $crate::BaseType as B;
            type M = $model;
            type Vr = *const fmi3ValueReference;

            /// The generated FMI 3.0 modelDescription.xml (NUL-terminated, static).
            #[no_mangle]
            pub extern "C" fn reach_fmu_model_description_fmi3() -> *const c_char {
                static XML: std::sync::OnceLock<std::ffi::CString> = std::sync::OnceLock::new();
                XML.get_or_init(|| {
                    std::ffi::CString::new(<M as $crate::Model>::info().model_description_xml_fmi3())
                        .unwrap_or_default()
                })
                .as_ptr()
            }
            /// The generated documentation/index.html of the FMI 3.0 FMU.
            #[no_mangle]
            pub extern "C" fn reach_fmu_documentation_fmi3() -> *const c_char {
                static HTML: std::sync::OnceLock<std::ffi::CString> = std::sync::OnceLock::new();
                HTML.get_or_init(|| {
                    std::ffi::CString::new(<M as $crate::Model>::info().documentation_html($crate::FmiVersion::V3))
                        .unwrap_or_default()
                })
                .as_ptr()
            }

            $crate::__fmi3_exports_lifecycle!();
            $crate::__fmi3_exports_values!();
            $crate::__fmi3_exports_state!();
            $crate::__fmi3_exports_step!();
            $crate::__fmi3_exports_unavailable!();
        }
    };
}

impl From<Status> for fmi3Status {
    fn from(s: Status) -> Self {
        match s {
            Status::OK => fmi3Status::OK,
            Status::Warning => fmi3Status::Warning,
            Status::Discard => fmi3Status::Discard,
            Status::Error => fmi3Status::Error,
            Status::Fatal => fmi3Status::Fatal,
        }
    }
}
