//! FMI 3.0 co-simulation: the C types, generic implementations of the `fmi3*` functions
//! (thin wrappers over the shared [`crate::ffi`] core and [`Instance`], the same checks
//! as FMI 2.0), the 3.0 `modelDescription.xml`, and the
//! [`export_fmi3!`](crate::export_fmi3) macro that exports all 75 functions of
//! `fmi3Functions.h` for one model.
//!
//! What FMI 3.0 adds over FMI 2.0 and this FMU does not provide (model exchange,
//! scheduled execution, event mode, clocks, configuration mode, intermediate update,
//! directional and adjoint derivatives, per-element dependencies, arrays) is exported too,
//! because importers load every symbol, and returns `fmi3Error` with a log message naming
//! the capability flag (or NULL, for the other interface types' instantiate functions).

pub mod types;
pub mod xml;

use crate::ffi::{self, cstr, slice};
use crate::instance::{refuse, Callback, FmiVersion, LogSink, Model, Status};
use crate::variables::BaseType;
use std::os::raw::c_char;
use types::*;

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

/// `fmi3GetVersion`.
pub fn version() -> *const c_char {
    c"3.0".as_ptr()
}

/// `fmi3InstantiateCoSimulation`.
///
/// # Safety
/// Pointers as the FMI 3.0 standard specifies (NULL strings are refused).
#[allow(clippy::too_many_arguments)] // the FMI C function's parameters
pub unsafe fn instantiate<M: Model>(
    instance_name: fmi3String,
    token: fmi3String,
    _resource_path: fmi3String,
    _visible: fmi3Boolean,
    logging_on: fmi3Boolean,
    event_mode_used: fmi3Boolean,
    _early_return_allowed: fmi3Boolean,
    _required_intermediate: *const fmi3ValueReference,
    n_required_intermediate: usize,
    env: fmi3InstanceEnvironment,
    log: fmi3LogMessageCallback,
    _intermediate_update: fmi3IntermediateUpdateCallback,
) -> fmi3Instance {
    ffi::instantiate::<M>(
        V,
        "fmi3InstantiateCoSimulation",
        "instantiationToken",
        instance_name,
        token,
        Callback::Fmi3(log),
        env,
        logging_on != 0,
        |_| {
            if event_mode_used != 0 {
                return Err(format!("eventModeUsed = true, but {}", why::EVENT_MODE));
            }
            if n_required_intermediate != 0 {
                return Err(format!(
                    "{n_required_intermediate} requiredIntermediateVariables, but no variable supports intermediate update (providesIntermediateUpdate=\"false\")"
                ));
            }
            Ok(())
        },
    )
}

/// `fmi3InstantiateModelExchange` and `fmi3InstantiateScheduledExecution`: the FMU has
/// neither interface; logs why and returns NULL.
///
/// # Safety
/// `instance_name` is NULL or a C string.
pub unsafe fn refuse_instantiate(
    func: &str,
    why: &str,
    instance_name: fmi3String,
    logging_on: fmi3Boolean,
    env: fmi3InstanceEnvironment,
    log: fmi3LogMessageCallback,
) -> fmi3Instance {
    let _ = std::panic::catch_unwind(std::panic::AssertUnwindSafe(|| {
        let sink = LogSink::new(Callback::Fmi3(log), env, cstr(instance_name).unwrap_or(""), logging_on != 0);
        sink.log(Status::Error, 0, &format!("{func}: {why}"));
    }));
    std::ptr::null_mut()
}

/// `fmi3FreeInstance`.
///
/// # Safety
/// `c` is NULL or a handle of this layer, not yet freed.
pub unsafe fn free_instance<M: Model>(c: fmi3Instance) {
    ffi::free_instance::<M>(c)
}

/// A function this FMU does not provide: `fmi3Error` with the reason in the log.
///
/// # Safety
/// `c` is NULL or a handle of this layer.
pub unsafe fn unavailable<M: Model>(c: fmi3Instance, func: &str, why: &str) -> fmi3Status {
    ffi::not_provided::<M>(V, c, func, why).into()
}

/// `fmi3SetDebugLogging` (`nCategories = 0`: all categories).
///
/// # Safety
/// FMI 3.0 pointer rules.
pub unsafe fn set_debug_logging<M: Model>(
    c: fmi3Instance,
    on: fmi3Boolean,
    n: usize,
    cats: *const fmi3String,
) -> fmi3Status {
    ffi::call::<M>(V, c, "fmi3SetDebugLogging", |i| {
        let Some(cats) = slice(cats, n) else { return refuse("categories is NULL") };
        let mut names = Vec::with_capacity(n);
        for &p in cats {
            match cstr(p) {
                Some(s) => names.push(s),
                None => return refuse("a category is NULL or not UTF-8"),
            }
        }
        i.set_debug_logging(on != 0, &names)
    })
    .into()
}

/// `fmi3EnterInitializationMode`: the experiment's start and stop time are checked as
/// FMI 2.0's `fmi2SetupExperiment` checks them.
///
/// # Safety
/// FMI 3.0 pointer rules.
pub unsafe fn enter_initialization_mode<M: Model>(
    c: fmi3Instance,
    _tolerance_defined: fmi3Boolean,
    _tolerance: fmi3Float64,
    start: fmi3Float64,
    stop_defined: fmi3Boolean,
    stop: fmi3Float64,
) -> fmi3Status {
    ffi::call::<M>(V, c, "fmi3EnterInitializationMode", |i| {
        i.enter_initialization_mode(Some((start, (stop_defined != 0).then_some(stop))))
    })
    .into()
}

/// `fmi3ExitInitializationMode` (to Step Mode).
///
/// # Safety
/// FMI 3.0 pointer rules.
pub unsafe fn exit_initialization_mode<M: Model>(c: fmi3Instance) -> fmi3Status {
    ffi::call::<M>(V, c, "fmi3ExitInitializationMode", |i| i.exit_initialization_mode()).into()
}

/// `fmi3Terminate`.
///
/// # Safety
/// FMI 3.0 pointer rules.
pub unsafe fn terminate<M: Model>(c: fmi3Instance) -> fmi3Status {
    ffi::call::<M>(V, c, "fmi3Terminate", |i| i.terminate()).into()
}

/// `fmi3Reset`.
///
/// # Safety
/// FMI 3.0 pointer rules.
pub unsafe fn reset<M: Model>(c: fmi3Instance) -> fmi3Status {
    ffi::call::<M>(V, c, "fmi3Reset", |i| i.reset()).into()
}

/// The `fmi3Get{Type}` functions: `nValues` must equal `nValueReferences` (scalars only).
///
/// # Safety
/// FMI 3.0 pointer rules.
#[allow(clippy::too_many_arguments)] // the FMI C function's parameters
pub unsafe fn get<M: Model, T>(
    c: fmi3Instance,
    func: &str,
    ty: BaseType,
    vr: *const fmi3ValueReference,
    nvr: usize,
    out: *mut T,
    nvalues: usize,
    conv: impl Fn(f64) -> T,
) -> fmi3Status {
    ffi::get::<M, T>(V, c, func, ty, vr, nvr, out, nvalues, conv).into()
}

/// The `fmi3Set{Type}` functions: `nValues` must equal `nValueReferences` (scalars only).
///
/// # Safety
/// FMI 3.0 pointer rules.
#[allow(clippy::too_many_arguments)] // the FMI C function's parameters
pub unsafe fn set<M: Model, T: Copy>(
    c: fmi3Instance,
    func: &str,
    ty: BaseType,
    vr: *const fmi3ValueReference,
    nvr: usize,
    values: *const T,
    nvalues: usize,
    conv: impl Fn(T) -> f64,
) -> fmi3Status {
    ffi::set::<M, T>(V, c, func, ty, vr, nvr, values, nvalues, conv).into()
}

/// `fmi3GetFloat64`.
///
/// # Safety
/// FMI 3.0 pointer rules.
pub unsafe fn get_float64<M: Model>(c: fmi3Instance, vr: *const u32, nvr: usize, v: *mut f64, nv: usize) -> fmi3Status {
    get::<M, f64>(c, "fmi3GetFloat64", BaseType::Real, vr, nvr, v, nv, |x| x)
}

/// `fmi3SetFloat64`.
///
/// # Safety
/// FMI 3.0 pointer rules.
pub unsafe fn set_float64<M: Model>(
    c: fmi3Instance,
    vr: *const u32,
    nvr: usize,
    v: *const f64,
    nv: usize,
) -> fmi3Status {
    set::<M, f64>(c, "fmi3SetFloat64", BaseType::Real, vr, nvr, v, nv, |x| x)
}

/// `fmi3GetInt32`.
///
/// # Safety
/// FMI 3.0 pointer rules.
pub unsafe fn get_int32<M: Model>(c: fmi3Instance, vr: *const u32, nvr: usize, v: *mut i32, nv: usize) -> fmi3Status {
    get::<M, i32>(c, "fmi3GetInt32", BaseType::Integer, vr, nvr, v, nv, |x| x as i32)
}

/// `fmi3SetInt32`.
///
/// # Safety
/// FMI 3.0 pointer rules.
pub unsafe fn set_int32<M: Model>(c: fmi3Instance, vr: *const u32, nvr: usize, v: *const i32, nv: usize) -> fmi3Status {
    set::<M, i32>(c, "fmi3SetInt32", BaseType::Integer, vr, nvr, v, nv, f64::from)
}

/// `fmi3GetBoolean`.
///
/// # Safety
/// FMI 3.0 pointer rules.
pub unsafe fn get_boolean<M: Model>(
    c: fmi3Instance,
    vr: *const u32,
    nvr: usize,
    v: *mut fmi3Boolean,
    nv: usize,
) -> fmi3Status {
    get::<M, fmi3Boolean>(c, "fmi3GetBoolean", BaseType::Boolean, vr, nvr, v, nv, |x| (x != 0.0) as u8)
}

/// `fmi3SetBoolean` (any non-zero byte is true).
///
/// # Safety
/// FMI 3.0 pointer rules.
pub unsafe fn set_boolean<M: Model>(
    c: fmi3Instance,
    vr: *const u32,
    nvr: usize,
    v: *const fmi3Boolean,
    nv: usize,
) -> fmi3Status {
    set::<M, fmi3Boolean>(c, "fmi3SetBoolean", BaseType::Boolean, vr, nvr, v, nv, |x| if x != 0 { 1.0 } else { 0.0 })
}

/// `fmi3GetFMUState`.
///
/// # Safety
/// FMI 3.0 pointer rules.
pub unsafe fn get_fmu_state<M: Model>(c: fmi3Instance, s: *mut fmi3FMUState) -> fmi3Status {
    ffi::get_fmu_state::<M>(V, c, "fmi3GetFMUState", s).into()
}

/// `fmi3SetFMUState`.
///
/// # Safety
/// FMI 3.0 pointer rules.
pub unsafe fn set_fmu_state<M: Model>(c: fmi3Instance, s: fmi3FMUState) -> fmi3Status {
    ffi::set_fmu_state::<M>(V, c, "fmi3SetFMUState", s).into()
}

/// `fmi3FreeFMUState`.
///
/// # Safety
/// FMI 3.0 pointer rules.
pub unsafe fn free_fmu_state<M: Model>(c: fmi3Instance, s: *mut fmi3FMUState) -> fmi3Status {
    ffi::free_fmu_state::<M>(V, c, "fmi3FreeFMUState", s).into()
}

/// `fmi3SerializedFMUStateSize`.
///
/// # Safety
/// FMI 3.0 pointer rules.
pub unsafe fn serialized_fmu_state_size<M: Model>(c: fmi3Instance, s: fmi3FMUState, size: *mut usize) -> fmi3Status {
    ffi::serialized_fmu_state_size::<M>(V, c, "fmi3SerializedFMUStateSize", s, size).into()
}

/// `fmi3SerializeFMUState`.
///
/// # Safety
/// FMI 3.0 pointer rules.
pub unsafe fn serialize_fmu_state<M: Model>(
    c: fmi3Instance,
    s: fmi3FMUState,
    b: *mut fmi3Byte,
    size: usize,
) -> fmi3Status {
    ffi::serialize_fmu_state::<M>(V, c, "fmi3SerializeFMUState", "fmi3SerializedFMUStateSize", s, b, size).into()
}

/// `fmi3DeserializeFMUState`. The byte format is the FMI 2.0 one: bytes serialized by the
/// FMI 2.0 interface of the same model are accepted too.
///
/// # Safety
/// FMI 3.0 pointer rules.
pub unsafe fn deserialize_fmu_state<M: Model>(
    c: fmi3Instance,
    b: *const fmi3Byte,
    size: usize,
    s: *mut fmi3FMUState,
) -> fmi3Status {
    ffi::deserialize_fmu_state::<M>(V, c, "fmi3DeserializeFMUState", b, size, s).into()
}

/// `fmi3GetOutputDerivatives`: `maxOutputDerivativeOrder="0"`, so only the empty call
/// succeeds (in Step Mode and Terminated).
///
/// # Safety
/// FMI 3.0 pointer rules.
pub unsafe fn get_output_derivatives<M: Model>(c: fmi3Instance, nvr: usize, nvalues: usize) -> fmi3Status {
    ffi::call::<M>(V, c, "fmi3GetOutputDerivatives", |i| {
        if nvalues != nvr {
            return refuse(format!("{nvr} value references but {nvalues} values"));
        }
        i.output_derivatives("fmi3GetOutputDerivatives", nvr)
    })
    .into()
}

/// `fmi3DoStep`: never an event, early return or termination request; `lastSuccessfulTime`
/// is the instance's time after the call (`currentCommunicationPoint` if the call did not
/// reach the instance); each output pointer may be NULL.
///
/// # Safety
/// FMI 3.0 pointer rules.
#[allow(clippy::too_many_arguments)] // the FMI C function's parameters
pub unsafe fn do_step<M: Model>(
    c: fmi3Instance,
    t: fmi3Float64,
    h: fmi3Float64,
    _no_set_prior: fmi3Boolean,
    event_handling_needed: *mut fmi3Boolean,
    terminate_simulation: *mut fmi3Boolean,
    early_return: *mut fmi3Boolean,
    last_successful_time: *mut fmi3Float64,
) -> fmi3Status {
    // Defined even when the call is refused before it reaches the instance (or panics).
    for p in [event_handling_needed, terminate_simulation, early_return] {
        if !p.is_null() {
            *p = 0;
        }
    }
    if !last_successful_time.is_null() {
        *last_successful_time = t;
    }
    ffi::call::<M>(V, c, "fmi3DoStep", |i| {
        let r = i.do_step(t, h);
        if !last_successful_time.is_null() {
            *last_successful_time = i.time();
        }
        if r.is_ok() && i.model_terminated() && !terminate_simulation.is_null() {
            *terminate_simulation = 1;
        }
        r
    })
    .into()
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

            // Common functions.
            #[no_mangle]
            pub extern "C" fn fmi3GetVersion() -> *const c_char {
                ffi::version()
            }
            #[no_mangle]
            pub unsafe extern "C" fn fmi3SetDebugLogging(
                c: fmi3Instance,
                on: fmi3Boolean,
                n: usize,
                cats: *const fmi3String,
            ) -> fmi3Status {
                ffi::set_debug_logging::<M>(c, on, n, cats)
            }
            #[no_mangle]
            pub unsafe extern "C" fn fmi3InstantiateModelExchange(
                name: fmi3String,
                _token: fmi3String,
                _res: fmi3String,
                _visible: fmi3Boolean,
                logging: fmi3Boolean,
                env: fmi3InstanceEnvironment,
                log: fmi3LogMessageCallback,
            ) -> fmi3Instance {
                ffi::refuse_instantiate("fmi3InstantiateModelExchange", why::MODEL_EXCHANGE, name, logging, env, log)
            }
            #[no_mangle]
            pub unsafe extern "C" fn fmi3InstantiateCoSimulation(
                name: fmi3String,
                token: fmi3String,
                res: fmi3String,
                visible: fmi3Boolean,
                logging: fmi3Boolean,
                event_mode_used: fmi3Boolean,
                early_return_allowed: fmi3Boolean,
                required: Vr,
                n_required: usize,
                env: fmi3InstanceEnvironment,
                log: fmi3LogMessageCallback,
                update: fmi3IntermediateUpdateCallback,
            ) -> fmi3Instance {
                ffi::instantiate::<M>(
                    name,
                    token,
                    res,
                    visible,
                    logging,
                    event_mode_used,
                    early_return_allowed,
                    required,
                    n_required,
                    env,
                    log,
                    update,
                )
            }
            #[no_mangle]
            pub unsafe extern "C" fn fmi3InstantiateScheduledExecution(
                name: fmi3String,
                _token: fmi3String,
                _res: fmi3String,
                _visible: fmi3Boolean,
                logging: fmi3Boolean,
                env: fmi3InstanceEnvironment,
                log: fmi3LogMessageCallback,
                _clock: fmi3ClockUpdateCallback,
                _lock: fmi3LockPreemptionCallback,
                _unlock: fmi3UnlockPreemptionCallback,
            ) -> fmi3Instance {
                ffi::refuse_instantiate(
                    "fmi3InstantiateScheduledExecution",
                    why::SCHEDULED_EXECUTION,
                    name,
                    logging,
                    env,
                    log,
                )
            }
            #[no_mangle]
            pub unsafe extern "C" fn fmi3FreeInstance(c: fmi3Instance) {
                ffi::free_instance::<M>(c)
            }
            #[no_mangle]
            pub unsafe extern "C" fn fmi3EnterInitializationMode(
                c: fmi3Instance,
                td: fmi3Boolean,
                tol: fmi3Float64,
                t0: fmi3Float64,
                sd: fmi3Boolean,
                t1: fmi3Float64,
            ) -> fmi3Status {
                ffi::enter_initialization_mode::<M>(c, td, tol, t0, sd, t1)
            }
            #[no_mangle]
            pub unsafe extern "C" fn fmi3ExitInitializationMode(c: fmi3Instance) -> fmi3Status {
                ffi::exit_initialization_mode::<M>(c)
            }
            #[no_mangle]
            pub unsafe extern "C" fn fmi3EnterEventMode(c: fmi3Instance) -> fmi3Status {
                ffi::unavailable::<M>(c, "fmi3EnterEventMode", why::EVENT_MODE)
            }
            #[no_mangle]
            pub unsafe extern "C" fn fmi3Terminate(c: fmi3Instance) -> fmi3Status {
                ffi::terminate::<M>(c)
            }
            #[no_mangle]
            pub unsafe extern "C" fn fmi3Reset(c: fmi3Instance) -> fmi3Status {
                ffi::reset::<M>(c)
            }

            // Getters and setters: Float64, Int32 and Boolean hold variables; the other
            // types have none, so the shared type check refuses every value reference.
            #[no_mangle]
            pub unsafe extern "C" fn fmi3GetFloat32(
                c: fmi3Instance,
                vr: Vr,
                nvr: usize,
                v: *mut fmi3Float32,
                nv: usize,
            ) -> fmi3Status {
                ffi::get::<M, _>(c, "fmi3GetFloat32", B::Float32, vr, nvr, v, nv, |x| x as f32)
            }
            #[no_mangle]
            pub unsafe extern "C" fn fmi3GetFloat64(
                c: fmi3Instance,
                vr: Vr,
                nvr: usize,
                v: *mut fmi3Float64,
                nv: usize,
            ) -> fmi3Status {
                ffi::get_float64::<M>(c, vr, nvr, v, nv)
            }
            #[no_mangle]
            pub unsafe extern "C" fn fmi3GetInt8(
                c: fmi3Instance,
                vr: Vr,
                nvr: usize,
                v: *mut fmi3Int8,
                nv: usize,
            ) -> fmi3Status {
                ffi::get::<M, _>(c, "fmi3GetInt8", B::Int8, vr, nvr, v, nv, |x| x as i8)
            }
            #[no_mangle]
            pub unsafe extern "C" fn fmi3GetUInt8(
                c: fmi3Instance,
                vr: Vr,
                nvr: usize,
                v: *mut fmi3UInt8,
                nv: usize,
            ) -> fmi3Status {
                ffi::get::<M, _>(c, "fmi3GetUInt8", B::UInt8, vr, nvr, v, nv, |x| x as u8)
            }
            #[no_mangle]
            pub unsafe extern "C" fn fmi3GetInt16(
                c: fmi3Instance,
                vr: Vr,
                nvr: usize,
                v: *mut fmi3Int16,
                nv: usize,
            ) -> fmi3Status {
                ffi::get::<M, _>(c, "fmi3GetInt16", B::Int16, vr, nvr, v, nv, |x| x as i16)
            }
            #[no_mangle]
            pub unsafe extern "C" fn fmi3GetUInt16(
                c: fmi3Instance,
                vr: Vr,
                nvr: usize,
                v: *mut fmi3UInt16,
                nv: usize,
            ) -> fmi3Status {
                ffi::get::<M, _>(c, "fmi3GetUInt16", B::UInt16, vr, nvr, v, nv, |x| x as u16)
            }
            #[no_mangle]
            pub unsafe extern "C" fn fmi3GetInt32(
                c: fmi3Instance,
                vr: Vr,
                nvr: usize,
                v: *mut fmi3Int32,
                nv: usize,
            ) -> fmi3Status {
                ffi::get_int32::<M>(c, vr, nvr, v, nv)
            }
            #[no_mangle]
            pub unsafe extern "C" fn fmi3GetUInt32(
                c: fmi3Instance,
                vr: Vr,
                nvr: usize,
                v: *mut fmi3UInt32,
                nv: usize,
            ) -> fmi3Status {
                ffi::get::<M, _>(c, "fmi3GetUInt32", B::UInt32, vr, nvr, v, nv, |x| x as u32)
            }
            #[no_mangle]
            pub unsafe extern "C" fn fmi3GetInt64(
                c: fmi3Instance,
                vr: Vr,
                nvr: usize,
                v: *mut fmi3Int64,
                nv: usize,
            ) -> fmi3Status {
                ffi::get::<M, _>(c, "fmi3GetInt64", B::Int64, vr, nvr, v, nv, |x| x as i64)
            }
            #[no_mangle]
            pub unsafe extern "C" fn fmi3GetUInt64(
                c: fmi3Instance,
                vr: Vr,
                nvr: usize,
                v: *mut fmi3UInt64,
                nv: usize,
            ) -> fmi3Status {
                ffi::get::<M, _>(c, "fmi3GetUInt64", B::UInt64, vr, nvr, v, nv, |x| x as u64)
            }
            #[no_mangle]
            pub unsafe extern "C" fn fmi3GetBoolean(
                c: fmi3Instance,
                vr: Vr,
                nvr: usize,
                v: *mut fmi3Boolean,
                nv: usize,
            ) -> fmi3Status {
                ffi::get_boolean::<M>(c, vr, nvr, v, nv)
            }
            #[no_mangle]
            pub unsafe extern "C" fn fmi3GetString(
                c: fmi3Instance,
                vr: Vr,
                nvr: usize,
                v: *mut fmi3String,
                nv: usize,
            ) -> fmi3Status {
                ffi::get::<M, _>(c, "fmi3GetString", B::String, vr, nvr, v, nv, |_| std::ptr::null())
            }
            #[no_mangle]
            pub unsafe extern "C" fn fmi3GetBinary(
                c: fmi3Instance,
                vr: Vr,
                nvr: usize,
                _sizes: *mut usize,
                v: *mut fmi3Binary,
                nv: usize,
            ) -> fmi3Status {
                ffi::get::<M, _>(c, "fmi3GetBinary", B::Binary, vr, nvr, v, nv, |_| std::ptr::null())
            }
            #[no_mangle]
            pub unsafe extern "C" fn fmi3GetClock(
                c: fmi3Instance,
                _vr: Vr,
                _nvr: usize,
                _v: *mut fmi3Clock,
            ) -> fmi3Status {
                ffi::unavailable::<M>(c, "fmi3GetClock", why::CLOCKS)
            }
            #[no_mangle]
            pub unsafe extern "C" fn fmi3SetFloat32(
                c: fmi3Instance,
                vr: Vr,
                nvr: usize,
                v: *const fmi3Float32,
                nv: usize,
            ) -> fmi3Status {
                ffi::set::<M, _>(c, "fmi3SetFloat32", B::Float32, vr, nvr, v, nv, f64::from)
            }
            #[no_mangle]
            pub unsafe extern "C" fn fmi3SetFloat64(
                c: fmi3Instance,
                vr: Vr,
                nvr: usize,
                v: *const fmi3Float64,
                nv: usize,
            ) -> fmi3Status {
                ffi::set_float64::<M>(c, vr, nvr, v, nv)
            }
            #[no_mangle]
            pub unsafe extern "C" fn fmi3SetInt8(
                c: fmi3Instance,
                vr: Vr,
                nvr: usize,
                v: *const fmi3Int8,
                nv: usize,
            ) -> fmi3Status {
                ffi::set::<M, _>(c, "fmi3SetInt8", B::Int8, vr, nvr, v, nv, f64::from)
            }
            #[no_mangle]
            pub unsafe extern "C" fn fmi3SetUInt8(
                c: fmi3Instance,
                vr: Vr,
                nvr: usize,
                v: *const fmi3UInt8,
                nv: usize,
            ) -> fmi3Status {
                ffi::set::<M, _>(c, "fmi3SetUInt8", B::UInt8, vr, nvr, v, nv, f64::from)
            }
            #[no_mangle]
            pub unsafe extern "C" fn fmi3SetInt16(
                c: fmi3Instance,
                vr: Vr,
                nvr: usize,
                v: *const fmi3Int16,
                nv: usize,
            ) -> fmi3Status {
                ffi::set::<M, _>(c, "fmi3SetInt16", B::Int16, vr, nvr, v, nv, f64::from)
            }
            #[no_mangle]
            pub unsafe extern "C" fn fmi3SetUInt16(
                c: fmi3Instance,
                vr: Vr,
                nvr: usize,
                v: *const fmi3UInt16,
                nv: usize,
            ) -> fmi3Status {
                ffi::set::<M, _>(c, "fmi3SetUInt16", B::UInt16, vr, nvr, v, nv, f64::from)
            }
            #[no_mangle]
            pub unsafe extern "C" fn fmi3SetInt32(
                c: fmi3Instance,
                vr: Vr,
                nvr: usize,
                v: *const fmi3Int32,
                nv: usize,
            ) -> fmi3Status {
                ffi::set_int32::<M>(c, vr, nvr, v, nv)
            }
            #[no_mangle]
            pub unsafe extern "C" fn fmi3SetUInt32(
                c: fmi3Instance,
                vr: Vr,
                nvr: usize,
                v: *const fmi3UInt32,
                nv: usize,
            ) -> fmi3Status {
                ffi::set::<M, _>(c, "fmi3SetUInt32", B::UInt32, vr, nvr, v, nv, f64::from)
            }
            #[no_mangle]
            pub unsafe extern "C" fn fmi3SetInt64(
                c: fmi3Instance,
                vr: Vr,
                nvr: usize,
                v: *const fmi3Int64,
                nv: usize,
            ) -> fmi3Status {
                ffi::set::<M, _>(c, "fmi3SetInt64", B::Int64, vr, nvr, v, nv, |x| x as f64)
            }
            #[no_mangle]
            pub unsafe extern "C" fn fmi3SetUInt64(
                c: fmi3Instance,
                vr: Vr,
                nvr: usize,
                v: *const fmi3UInt64,
                nv: usize,
            ) -> fmi3Status {
                ffi::set::<M, _>(c, "fmi3SetUInt64", B::UInt64, vr, nvr, v, nv, |x| x as f64)
            }
            #[no_mangle]
            pub unsafe extern "C" fn fmi3SetBoolean(
                c: fmi3Instance,
                vr: Vr,
                nvr: usize,
                v: *const fmi3Boolean,
                nv: usize,
            ) -> fmi3Status {
                ffi::set_boolean::<M>(c, vr, nvr, v, nv)
            }
            #[no_mangle]
            pub unsafe extern "C" fn fmi3SetString(
                c: fmi3Instance,
                vr: Vr,
                nvr: usize,
                v: *const fmi3String,
                nv: usize,
            ) -> fmi3Status {
                ffi::set::<M, _>(c, "fmi3SetString", B::String, vr, nvr, v, nv, |_| 0.0)
            }
            #[no_mangle]
            pub unsafe extern "C" fn fmi3SetBinary(
                c: fmi3Instance,
                vr: Vr,
                nvr: usize,
                _sizes: *const usize,
                v: *const fmi3Binary,
                nv: usize,
            ) -> fmi3Status {
                ffi::set::<M, _>(c, "fmi3SetBinary", B::Binary, vr, nvr, v, nv, |_| 0.0)
            }
            #[no_mangle]
            pub unsafe extern "C" fn fmi3SetClock(
                c: fmi3Instance,
                _vr: Vr,
                _nvr: usize,
                _v: *const fmi3Clock,
            ) -> fmi3Status {
                ffi::unavailable::<M>(c, "fmi3SetClock", why::CLOCKS)
            }

            // Dependencies.
            #[no_mangle]
            pub unsafe extern "C" fn fmi3GetNumberOfVariableDependencies(
                c: fmi3Instance,
                _vr: fmi3ValueReference,
                _n: *mut usize,
            ) -> fmi3Status {
                ffi::unavailable::<M>(c, "fmi3GetNumberOfVariableDependencies", why::DEPENDENCIES)
            }
            #[no_mangle]
            pub unsafe extern "C" fn fmi3GetVariableDependencies(
                c: fmi3Instance,
                _dependent: fmi3ValueReference,
                _ed: *mut usize,
                _independents: *mut fmi3ValueReference,
                _ei: *mut usize,
                _kinds: *mut fmi3DependencyKind,
                _n: usize,
            ) -> fmi3Status {
                ffi::unavailable::<M>(c, "fmi3GetVariableDependencies", why::DEPENDENCIES)
            }

            // FMU state.
            #[no_mangle]
            pub unsafe extern "C" fn fmi3GetFMUState(c: fmi3Instance, s: *mut fmi3FMUState) -> fmi3Status {
                ffi::get_fmu_state::<M>(c, s)
            }
            #[no_mangle]
            pub unsafe extern "C" fn fmi3SetFMUState(c: fmi3Instance, s: fmi3FMUState) -> fmi3Status {
                ffi::set_fmu_state::<M>(c, s)
            }
            #[no_mangle]
            pub unsafe extern "C" fn fmi3FreeFMUState(c: fmi3Instance, s: *mut fmi3FMUState) -> fmi3Status {
                ffi::free_fmu_state::<M>(c, s)
            }
            #[no_mangle]
            pub unsafe extern "C" fn fmi3SerializedFMUStateSize(
                c: fmi3Instance,
                s: fmi3FMUState,
                size: *mut usize,
            ) -> fmi3Status {
                ffi::serialized_fmu_state_size::<M>(c, s, size)
            }
            #[no_mangle]
            pub unsafe extern "C" fn fmi3SerializeFMUState(
                c: fmi3Instance,
                s: fmi3FMUState,
                b: *mut fmi3Byte,
                size: usize,
            ) -> fmi3Status {
                ffi::serialize_fmu_state::<M>(c, s, b, size)
            }
            #[no_mangle]
            pub unsafe extern "C" fn fmi3DeserializeFMUState(
                c: fmi3Instance,
                b: *const fmi3Byte,
                size: usize,
                s: *mut fmi3FMUState,
            ) -> fmi3Status {
                ffi::deserialize_fmu_state::<M>(c, b, size, s)
            }

            // Derivatives, configuration mode, clocks, event mode: not provided.
            #[no_mangle]
            pub unsafe extern "C" fn fmi3GetDirectionalDerivative(
                c: fmi3Instance,
                _u: Vr,
                _nu: usize,
                _k: Vr,
                _nk: usize,
                _seed: *const fmi3Float64,
                _ns: usize,
                _sens: *mut fmi3Float64,
                _nsens: usize,
            ) -> fmi3Status {
                ffi::unavailable::<M>(c, "fmi3GetDirectionalDerivative", why::DIRECTIONAL)
            }
            #[no_mangle]
            pub unsafe extern "C" fn fmi3GetAdjointDerivative(
                c: fmi3Instance,
                _u: Vr,
                _nu: usize,
                _k: Vr,
                _nk: usize,
                _seed: *const fmi3Float64,
                _ns: usize,
                _sens: *mut fmi3Float64,
                _nsens: usize,
            ) -> fmi3Status {
                ffi::unavailable::<M>(c, "fmi3GetAdjointDerivative", why::ADJOINT)
            }
            #[no_mangle]
            pub unsafe extern "C" fn fmi3EnterConfigurationMode(c: fmi3Instance) -> fmi3Status {
                ffi::unavailable::<M>(c, "fmi3EnterConfigurationMode", why::CONFIGURATION)
            }
            #[no_mangle]
            pub unsafe extern "C" fn fmi3ExitConfigurationMode(c: fmi3Instance) -> fmi3Status {
                ffi::unavailable::<M>(c, "fmi3ExitConfigurationMode", why::CONFIGURATION)
            }
            #[no_mangle]
            pub unsafe extern "C" fn fmi3GetIntervalDecimal(
                c: fmi3Instance,
                _vr: Vr,
                _n: usize,
                _i: *mut fmi3Float64,
                _q: *mut fmi3IntervalQualifier,
            ) -> fmi3Status {
                ffi::unavailable::<M>(c, "fmi3GetIntervalDecimal", why::CLOCKS)
            }
            #[no_mangle]
            pub unsafe extern "C" fn fmi3GetIntervalFraction(
                c: fmi3Instance,
                _vr: Vr,
                _n: usize,
                _cnt: *mut fmi3UInt64,
                _res: *mut fmi3UInt64,
                _q: *mut fmi3IntervalQualifier,
            ) -> fmi3Status {
                ffi::unavailable::<M>(c, "fmi3GetIntervalFraction", why::CLOCKS)
            }
            #[no_mangle]
            pub unsafe extern "C" fn fmi3GetShiftDecimal(
                c: fmi3Instance,
                _vr: Vr,
                _n: usize,
                _s: *mut fmi3Float64,
            ) -> fmi3Status {
                ffi::unavailable::<M>(c, "fmi3GetShiftDecimal", why::CLOCKS)
            }
            #[no_mangle]
            pub unsafe extern "C" fn fmi3GetShiftFraction(
                c: fmi3Instance,
                _vr: Vr,
                _n: usize,
                _cnt: *mut fmi3UInt64,
                _res: *mut fmi3UInt64,
            ) -> fmi3Status {
                ffi::unavailable::<M>(c, "fmi3GetShiftFraction", why::CLOCKS)
            }
            #[no_mangle]
            pub unsafe extern "C" fn fmi3SetIntervalDecimal(
                c: fmi3Instance,
                _vr: Vr,
                _n: usize,
                _i: *const fmi3Float64,
            ) -> fmi3Status {
                ffi::unavailable::<M>(c, "fmi3SetIntervalDecimal", why::CLOCKS)
            }
            #[no_mangle]
            pub unsafe extern "C" fn fmi3SetIntervalFraction(
                c: fmi3Instance,
                _vr: Vr,
                _n: usize,
                _cnt: *const fmi3UInt64,
                _res: *const fmi3UInt64,
            ) -> fmi3Status {
                ffi::unavailable::<M>(c, "fmi3SetIntervalFraction", why::CLOCKS)
            }
            #[no_mangle]
            pub unsafe extern "C" fn fmi3SetShiftDecimal(
                c: fmi3Instance,
                _vr: Vr,
                _n: usize,
                _s: *const fmi3Float64,
            ) -> fmi3Status {
                ffi::unavailable::<M>(c, "fmi3SetShiftDecimal", why::CLOCKS)
            }
            #[no_mangle]
            pub unsafe extern "C" fn fmi3SetShiftFraction(
                c: fmi3Instance,
                _vr: Vr,
                _n: usize,
                _cnt: *const fmi3UInt64,
                _res: *const fmi3UInt64,
            ) -> fmi3Status {
                ffi::unavailable::<M>(c, "fmi3SetShiftFraction", why::CLOCKS)
            }
            #[no_mangle]
            pub unsafe extern "C" fn fmi3EvaluateDiscreteStates(c: fmi3Instance) -> fmi3Status {
                ffi::unavailable::<M>(c, "fmi3EvaluateDiscreteStates", why::EVALUATE)
            }
            #[no_mangle]
            pub unsafe extern "C" fn fmi3UpdateDiscreteStates(
                c: fmi3Instance,
                _discrete_states_need_update: *mut fmi3Boolean,
                _terminate: *mut fmi3Boolean,
                _nominals_changed: *mut fmi3Boolean,
                _values_changed: *mut fmi3Boolean,
                _next_event_defined: *mut fmi3Boolean,
                _next_event_time: *mut fmi3Float64,
            ) -> fmi3Status {
                ffi::unavailable::<M>(c, "fmi3UpdateDiscreteStates", why::EVENT_MODE)
            }

            // Model exchange: not provided.
            #[no_mangle]
            pub unsafe extern "C" fn fmi3EnterContinuousTimeMode(c: fmi3Instance) -> fmi3Status {
                ffi::unavailable::<M>(c, "fmi3EnterContinuousTimeMode", why::MODEL_EXCHANGE)
            }
            #[no_mangle]
            pub unsafe extern "C" fn fmi3CompletedIntegratorStep(
                c: fmi3Instance,
                _p: fmi3Boolean,
                _e: *mut fmi3Boolean,
                _t: *mut fmi3Boolean,
            ) -> fmi3Status {
                ffi::unavailable::<M>(c, "fmi3CompletedIntegratorStep", why::MODEL_EXCHANGE)
            }
            #[no_mangle]
            pub unsafe extern "C" fn fmi3SetTime(c: fmi3Instance, _t: fmi3Float64) -> fmi3Status {
                ffi::unavailable::<M>(c, "fmi3SetTime", why::MODEL_EXCHANGE)
            }
            #[no_mangle]
            pub unsafe extern "C" fn fmi3SetContinuousStates(
                c: fmi3Instance,
                _x: *const fmi3Float64,
                _n: usize,
            ) -> fmi3Status {
                ffi::unavailable::<M>(c, "fmi3SetContinuousStates", why::MODEL_EXCHANGE)
            }
            #[no_mangle]
            pub unsafe extern "C" fn fmi3GetContinuousStateDerivatives(
                c: fmi3Instance,
                _d: *mut fmi3Float64,
                _n: usize,
            ) -> fmi3Status {
                ffi::unavailable::<M>(c, "fmi3GetContinuousStateDerivatives", why::MODEL_EXCHANGE)
            }
            #[no_mangle]
            pub unsafe extern "C" fn fmi3GetEventIndicators(
                c: fmi3Instance,
                _z: *mut fmi3Float64,
                _n: usize,
            ) -> fmi3Status {
                ffi::unavailable::<M>(c, "fmi3GetEventIndicators", why::MODEL_EXCHANGE)
            }
            #[no_mangle]
            pub unsafe extern "C" fn fmi3GetContinuousStates(
                c: fmi3Instance,
                _x: *mut fmi3Float64,
                _n: usize,
            ) -> fmi3Status {
                ffi::unavailable::<M>(c, "fmi3GetContinuousStates", why::MODEL_EXCHANGE)
            }
            #[no_mangle]
            pub unsafe extern "C" fn fmi3GetNominalsOfContinuousStates(
                c: fmi3Instance,
                _x: *mut fmi3Float64,
                _n: usize,
            ) -> fmi3Status {
                ffi::unavailable::<M>(c, "fmi3GetNominalsOfContinuousStates", why::MODEL_EXCHANGE)
            }
            #[no_mangle]
            pub unsafe extern "C" fn fmi3GetNumberOfEventIndicators(c: fmi3Instance, _n: *mut usize) -> fmi3Status {
                ffi::unavailable::<M>(c, "fmi3GetNumberOfEventIndicators", why::MODEL_EXCHANGE)
            }
            #[no_mangle]
            pub unsafe extern "C" fn fmi3GetNumberOfContinuousStates(c: fmi3Instance, _n: *mut usize) -> fmi3Status {
                ffi::unavailable::<M>(c, "fmi3GetNumberOfContinuousStates", why::MODEL_EXCHANGE)
            }

            // Co-simulation.
            #[no_mangle]
            pub unsafe extern "C" fn fmi3EnterStepMode(c: fmi3Instance) -> fmi3Status {
                ffi::unavailable::<M>(c, "fmi3EnterStepMode", why::EVENT_MODE)
            }
            #[no_mangle]
            pub unsafe extern "C" fn fmi3GetOutputDerivatives(
                c: fmi3Instance,
                _vr: Vr,
                nvr: usize,
                _orders: *const fmi3Int32,
                _v: *mut fmi3Float64,
                nv: usize,
            ) -> fmi3Status {
                ffi::get_output_derivatives::<M>(c, nvr, nv)
            }
            #[no_mangle]
            pub unsafe extern "C" fn fmi3DoStep(
                c: fmi3Instance,
                t: fmi3Float64,
                h: fmi3Float64,
                no_set_prior: fmi3Boolean,
                event: *mut fmi3Boolean,
                terminate: *mut fmi3Boolean,
                early: *mut fmi3Boolean,
                last: *mut fmi3Float64,
            ) -> fmi3Status {
                ffi::do_step::<M>(c, t, h, no_set_prior, event, terminate, early, last)
            }

            // Scheduled execution: not provided.
            #[no_mangle]
            pub unsafe extern "C" fn fmi3ActivateModelPartition(
                c: fmi3Instance,
                _clock: fmi3ValueReference,
                _t: fmi3Float64,
            ) -> fmi3Status {
                ffi::unavailable::<M>(c, "fmi3ActivateModelPartition", why::SCHEDULED_EXECUTION)
            }
        }
    };
}
