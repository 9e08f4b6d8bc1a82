//! FMI 2.0 co-simulation: the C types, generic implementations of all 34 `fmi2*`
//! functions (thin wrappers over the shared [`crate::ffi`] core and [`Instance`]), the
//! 2.0 `modelDescription.xml`, and the [`export_fmi2!`](crate::export_fmi2) macro that
//! instantiates them for one model under the standard's symbol names.

pub mod types;
pub mod xml;

use crate::ffi::{self, cstr, slice};
use crate::instance::{refuse, Callback, FmiVersion, Instance, Model, Status};
use crate::variables::BaseType;
use std::os::raw::c_char;
use types::*;

const V: FmiVersion = FmiVersion::V2;

/// The 34 function names an FMI 2.0 co-simulation FMU must export (what fmpy loads).
pub const FMI2_CS_FUNCTIONS: [&str; 34] = [
    "fmi2GetTypesPlatform",
    "fmi2GetVersion",
    "fmi2SetDebugLogging",
    "fmi2Instantiate",
    "fmi2FreeInstance",
    "fmi2SetupExperiment",
    "fmi2EnterInitializationMode",
    "fmi2ExitInitializationMode",
    "fmi2Terminate",
    "fmi2Reset",
    "fmi2GetReal",
    "fmi2GetInteger",
    "fmi2GetBoolean",
    "fmi2GetString",
    "fmi2SetReal",
    "fmi2SetInteger",
    "fmi2SetBoolean",
    "fmi2SetString",
    "fmi2GetFMUstate",
    "fmi2SetFMUstate",
    "fmi2FreeFMUstate",
    "fmi2SerializedFMUstateSize",
    "fmi2SerializeFMUstate",
    "fmi2DeSerializeFMUstate",
    "fmi2GetDirectionalDerivative",
    "fmi2SetRealInputDerivatives",
    "fmi2GetRealOutputDerivatives",
    "fmi2DoStep",
    "fmi2CancelStep",
    "fmi2GetStatus",
    "fmi2GetRealStatus",
    "fmi2GetIntegerStatus",
    "fmi2GetBooleanStatus",
    "fmi2GetStringStatus",
];

/// `fmi2GetTypesPlatform`.
pub fn types_platform() -> *const c_char {
    c"default".as_ptr()
}

/// `fmi2GetVersion`.
pub fn version() -> *const c_char {
    c"2.0".as_ptr()
}

unsafe fn call<M: Model>(
    c: fmi2Component,
    func: &str,
    f: impl FnOnce(&mut Instance<M>) -> crate::instance::Op<Status>,
) -> fmi2Status {
    ffi::call::<M>(V, c, func, f).into()
}

/// `fmi2Instantiate`.
///
/// # Safety
/// Pointers as the FMI 2.0 standard specifies (NULL is tolerated and refused).
pub unsafe fn instantiate<M: Model>(
    instance_name: fmi2String,
    fmu_type: fmi2Type,
    guid: fmi2String,
    _resource_location: fmi2String,
    functions: *const fmi2CallbackFunctions,
    _visible: fmi2Boolean,
    logging_on: fmi2Boolean,
) -> fmi2Component {
    if functions.is_null() {
        return std::ptr::null_mut();
    }
    let f = &*functions;
    ffi::instantiate::<M>(
        V,
        "fmi2Instantiate",
        "GUID",
        instance_name,
        guid,
        Callback::Fmi2(f.logger),
        f.component_environment,
        logging_on != 0,
        |info| {
            if fmu_type == FMI2_COSIMULATION {
                Ok(())
            } else {
                Err(format!("{} supports co-simulation only (fmuType = {fmu_type})", info.model_identifier))
            }
        },
    )
}

/// `fmi2FreeInstance`.
///
/// # Safety
/// `c` must be NULL or a pointer returned by [`instantiate`] and not yet freed.
pub unsafe fn free_instance<M: Model>(c: fmi2Component) {
    ffi::free_instance::<M>(c)
}

/// `fmi2SetDebugLogging`.
///
/// # Safety
/// FMI 2.0 pointer rules.
pub unsafe fn set_debug_logging<M: Model>(
    c: fmi2Component,
    on: fmi2Boolean,
    n: usize,
    cats: *const fmi2String,
) -> fmi2Status {
    call::<M>(c, "fmi2SetDebugLogging", |i| {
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
}

/// `fmi2SetupExperiment`.
///
/// # Safety
/// FMI 2.0 pointer rules.
pub unsafe fn setup_experiment<M: Model>(
    c: fmi2Component,
    _tolerance_defined: fmi2Boolean,
    _tolerance: fmi2Real,
    start: fmi2Real,
    stop_defined: fmi2Boolean,
    stop: fmi2Real,
) -> fmi2Status {
    call::<M>(c, "fmi2SetupExperiment", |i| i.setup_experiment(start, (stop_defined != 0).then_some(stop)))
}

/// `fmi2EnterInitializationMode`.
///
/// # Safety
/// FMI 2.0 pointer rules.
pub unsafe fn enter_initialization_mode<M: Model>(c: fmi2Component) -> fmi2Status {
    call::<M>(c, "fmi2EnterInitializationMode", |i| i.enter_initialization_mode(None))
}

/// `fmi2ExitInitializationMode`.
///
/// # Safety
/// FMI 2.0 pointer rules.
pub unsafe fn exit_initialization_mode<M: Model>(c: fmi2Component) -> fmi2Status {
    call::<M>(c, "fmi2ExitInitializationMode", |i| i.exit_initialization_mode())
}

/// `fmi2Terminate`.
///
/// # Safety
/// FMI 2.0 pointer rules.
pub unsafe fn terminate<M: Model>(c: fmi2Component) -> fmi2Status {
    call::<M>(c, "fmi2Terminate", |i| i.terminate())
}

/// `fmi2Reset`.
///
/// # Safety
/// FMI 2.0 pointer rules.
pub unsafe fn reset<M: Model>(c: fmi2Component) -> fmi2Status {
    call::<M>(c, "fmi2Reset", |i| i.reset())
}

/// `fmi2GetReal`.
///
/// # Safety
/// FMI 2.0 pointer rules.
pub unsafe fn get_real<M: Model>(
    c: fmi2Component,
    vr: *const fmi2ValueReference,
    n: usize,
    out: *mut fmi2Real,
) -> fmi2Status {
    ffi::get::<M, _>(V, c, "fmi2GetReal", BaseType::Real, vr, n, out, n, |x| x).into()
}

/// `fmi2GetInteger`.
///
/// # Safety
/// FMI 2.0 pointer rules.
pub unsafe fn get_integer<M: Model>(
    c: fmi2Component,
    vr: *const fmi2ValueReference,
    n: usize,
    out: *mut fmi2Integer,
) -> fmi2Status {
    ffi::get::<M, _>(V, c, "fmi2GetInteger", BaseType::Integer, vr, n, out, n, |x| x as fmi2Integer).into()
}

/// `fmi2GetBoolean`.
///
/// # Safety
/// FMI 2.0 pointer rules.
pub unsafe fn get_boolean<M: Model>(
    c: fmi2Component,
    vr: *const fmi2ValueReference,
    n: usize,
    out: *mut fmi2Boolean,
) -> fmi2Status {
    ffi::get::<M, _>(V, c, "fmi2GetBoolean", BaseType::Boolean, vr, n, out, n, |x| (x != 0.0) as fmi2Boolean).into()
}

/// `fmi2GetString` (these models have no String variables).
///
/// # Safety
/// FMI 2.0 pointer rules.
pub unsafe fn get_string<M: Model>(
    c: fmi2Component,
    vr: *const fmi2ValueReference,
    n: usize,
    out: *mut fmi2String,
) -> fmi2Status {
    ffi::get::<M, _>(V, c, "fmi2GetString", BaseType::String, vr, n, out, n, |_| std::ptr::null()).into()
}

/// `fmi2SetReal`.
///
/// # Safety
/// FMI 2.0 pointer rules.
pub unsafe fn set_real<M: Model>(
    c: fmi2Component,
    vr: *const fmi2ValueReference,
    n: usize,
    v: *const fmi2Real,
) -> fmi2Status {
    ffi::set::<M, _>(V, c, "fmi2SetReal", BaseType::Real, vr, n, v, n, |x| x).into()
}

/// `fmi2SetInteger`.
///
/// # Safety
/// FMI 2.0 pointer rules.
pub unsafe fn set_integer<M: Model>(
    c: fmi2Component,
    vr: *const fmi2ValueReference,
    n: usize,
    v: *const fmi2Integer,
) -> fmi2Status {
    ffi::set::<M, _>(V, c, "fmi2SetInteger", BaseType::Integer, vr, n, v, n, f64::from).into()
}

/// `fmi2SetBoolean`.
///
/// # Safety
/// FMI 2.0 pointer rules.
pub unsafe fn set_boolean<M: Model>(
    c: fmi2Component,
    vr: *const fmi2ValueReference,
    n: usize,
    v: *const fmi2Boolean,
) -> fmi2Status {
    ffi::set::<M, _>(V, c, "fmi2SetBoolean", BaseType::Boolean, vr, n, v, n, |x| if x != 0 { 1.0 } else { 0.0 }).into()
}

/// `fmi2SetString` (no String variables).
///
/// # Safety
/// FMI 2.0 pointer rules.
pub unsafe fn set_string<M: Model>(
    c: fmi2Component,
    vr: *const fmi2ValueReference,
    n: usize,
    v: *const fmi2String,
) -> fmi2Status {
    ffi::set::<M, _>(V, c, "fmi2SetString", BaseType::String, vr, n, v, n, |_| 0.0).into()
}

/// `fmi2GetFMUstate`: allocates a snapshot, or overwrites `*state` if it is one.
///
/// # Safety
/// FMI 2.0 pointer rules.
pub unsafe fn get_fmu_state<M: Model>(c: fmi2Component, state: *mut fmi2FMUstate) -> fmi2Status {
    ffi::get_fmu_state::<M>(V, c, "fmi2GetFMUstate", state).into()
}

/// `fmi2SetFMUstate`.
///
/// # Safety
/// FMI 2.0 pointer rules.
pub unsafe fn set_fmu_state<M: Model>(c: fmi2Component, state: fmi2FMUstate) -> fmi2Status {
    ffi::set_fmu_state::<M>(V, c, "fmi2SetFMUstate", state).into()
}

/// `fmi2FreeFMUstate`.
///
/// # Safety
/// FMI 2.0 pointer rules.
pub unsafe fn free_fmu_state<M: Model>(c: fmi2Component, state: *mut fmi2FMUstate) -> fmi2Status {
    ffi::free_fmu_state::<M>(V, c, "fmi2FreeFMUstate", state).into()
}

/// `fmi2SerializedFMUstateSize`.
///
/// # Safety
/// FMI 2.0 pointer rules.
pub unsafe fn serialized_fmu_state_size<M: Model>(
    c: fmi2Component,
    state: fmi2FMUstate,
    size: *mut usize,
) -> fmi2Status {
    ffi::serialized_fmu_state_size::<M>(V, c, "fmi2SerializedFMUstateSize", state, size).into()
}

/// `fmi2SerializeFMUstate`.
///
/// # Safety
/// FMI 2.0 pointer rules.
pub unsafe fn serialize_fmu_state<M: Model>(
    c: fmi2Component,
    state: fmi2FMUstate,
    bytes: *mut fmi2Byte,
    size: usize,
) -> fmi2Status {
    ffi::serialize_fmu_state::<M>(
        V,
        c,
        "fmi2SerializeFMUstate",
        "fmi2SerializedFMUstateSize",
        state,
        bytes as *mut u8,
        size,
    )
    .into()
}

/// `fmi2DeSerializeFMUstate`.
///
/// # Safety
/// FMI 2.0 pointer rules.
pub unsafe fn deserialize_fmu_state<M: Model>(
    c: fmi2Component,
    bytes: *const fmi2Byte,
    size: usize,
    state: *mut fmi2FMUstate,
) -> fmi2Status {
    ffi::deserialize_fmu_state::<M>(V, c, "fmi2DeSerializeFMUstate", bytes as *const u8, size, state).into()
}

/// `fmi2GetDirectionalDerivative`: not provided (`providesDirectionalDerivative="false"`).
///
/// # Safety
/// FMI 2.0 pointer rules.
pub unsafe fn get_directional_derivative<M: Model>(c: fmi2Component) -> fmi2Status {
    call::<M>(c, "fmi2GetDirectionalDerivative", |i| {
        i.check_state("fmi2GetDirectionalDerivative", crate::instance::allowed::DIRECTIONAL)?;
        refuse("directional derivatives are not provided (providesDirectionalDerivative=\"false\")")
    })
}

/// `fmi2SetRealInputDerivatives`: only the empty call succeeds (`canInterpolateInputs="false"`).
///
/// # Safety
/// FMI 2.0 pointer rules.
pub unsafe fn set_real_input_derivatives<M: Model>(c: fmi2Component, n: usize) -> fmi2Status {
    call::<M>(c, "fmi2SetRealInputDerivatives", |i| {
        i.check_state("fmi2SetRealInputDerivatives", crate::instance::allowed::SET_INPUT_DERIVATIVES)?;
        if n == 0 {
            Ok(Status::OK)
        } else {
            refuse("input derivatives are not supported (canInterpolateInputs=\"false\")")
        }
    })
}

/// `fmi2GetRealOutputDerivatives`: only the empty call succeeds (`maxOutputDerivativeOrder="0"`).
///
/// # Safety
/// FMI 2.0 pointer rules.
pub unsafe fn get_real_output_derivatives<M: Model>(c: fmi2Component, n: usize) -> fmi2Status {
    call::<M>(c, "fmi2GetRealOutputDerivatives", |i| i.output_derivatives("fmi2GetRealOutputDerivatives", n))
}

/// `fmi2DoStep`.
///
/// # Safety
/// FMI 2.0 pointer rules.
pub unsafe fn do_step<M: Model>(c: fmi2Component, t: fmi2Real, h: fmi2Real, _no_set_prior: fmi2Boolean) -> fmi2Status {
    call::<M>(c, "fmi2DoStep", |i| i.do_step(t, h))
}

/// `fmi2CancelStep`: there is never an asynchronous step to cancel.
///
/// # Safety
/// FMI 2.0 pointer rules.
pub unsafe fn cancel_step<M: Model>(c: fmi2Component) -> fmi2Status {
    call::<M>(c, "fmi2CancelStep", |i| {
        i.check_state("fmi2CancelStep", crate::instance::allowed::CANCEL_STEP)?;
        Ok(Status::OK)
    })
}

/// The `fmi2Get*Status` family. Only `fmi2LastSuccessfulTime` (Real) and
/// `fmi2Terminated` (Boolean: the model ended the simulation) are available; other kinds return
/// `fmi2Discard` as the standard prescribes for unavailable information.
///
/// # Safety
/// FMI 2.0 pointer rules.
pub unsafe fn get_status<M: Model>(
    c: fmi2Component,
    func: &str,
    kind: fmi2StatusKind,
    mut write: impl FnMut(&Instance<M>) -> bool,
) -> fmi2Status {
    call::<M>(c, func, |i| {
        i.check_state(func, crate::instance::allowed::GET_STATUS)?;
        let _ = kind;
        Ok(if write(i) { Status::OK } else { Status::Discard })
    })
}

/// The time of the last completed step (for `fmi2GetRealStatus`).
pub fn instance_time<M: Model>(i: &Instance<M>) -> f64 {
    i.time()
}

/// Implements the 34 FMI 2.0 co-simulation functions for a [`Model`](crate::Model) type,
/// under their standard (unprefixed) names, plus `reach_fmu_model_description` and
/// `reach_fmu_documentation` that return the generated XML and HTML for the packager.
/// [`export_fmu!`](crate::export_fmu) calls it together with
/// [`export_fmi3!`](crate::export_fmi3).
#[macro_export]
macro_rules! export_fmi2 {
    ($model:ty) => {
        /// The exported FMI 2.0 functions (callable from Rust too, e.g. in tests).
        pub mod fmi2_exports {
            #![allow(non_snake_case, clippy::missing_safety_doc)]
            use super::*;
            use std::os::raw::c_char;
            use $crate::fmi2 as ffi;
            use $crate::fmi2::types::*;
            type M = $model;

            /// The generated FMI 2.0 modelDescription.xml (NUL-terminated, static).
            #[no_mangle]
            pub extern "C" fn reach_fmu_model_description() -> *const c_char {
                static XML: std::sync::OnceLock<std::ffi::CString> = std::sync::OnceLock::new();
                XML.get_or_init(|| {
                    std::ffi::CString::new(<M as $crate::Model>::info().model_description_xml()).unwrap_or_default()
                })
                .as_ptr()
            }
            /// The generated documentation/index.html of the FMI 2.0 FMU.
            #[no_mangle]
            pub extern "C" fn reach_fmu_documentation() -> *const c_char {
                static HTML: std::sync::OnceLock<std::ffi::CString> = std::sync::OnceLock::new();
                HTML.get_or_init(|| {
                    std::ffi::CString::new(<M as $crate::Model>::info().documentation_html($crate::FmiVersion::V2))
                        .unwrap_or_default()
                })
                .as_ptr()
            }
            #[no_mangle]
            pub extern "C" fn fmi2GetTypesPlatform() -> *const c_char {
                ffi::types_platform()
            }
            #[no_mangle]
            pub extern "C" fn fmi2GetVersion() -> *const c_char {
                ffi::version()
            }
            #[no_mangle]
            pub unsafe extern "C" fn fmi2SetDebugLogging(
                c: fmi2Component,
                on: fmi2Boolean,
                n: usize,
                cats: *const fmi2String,
            ) -> fmi2Status {
                ffi::set_debug_logging::<M>(c, on, n, cats)
            }
            #[no_mangle]
            pub unsafe extern "C" fn fmi2Instantiate(
                name: fmi2String,
                ty: fmi2Type,
                guid: fmi2String,
                res: fmi2String,
                f: *const fmi2CallbackFunctions,
                visible: fmi2Boolean,
                logging: fmi2Boolean,
            ) -> fmi2Component {
                ffi::instantiate::<M>(name, ty, guid, res, f, visible, logging)
            }
            #[no_mangle]
            pub unsafe extern "C" fn fmi2FreeInstance(c: fmi2Component) {
                ffi::free_instance::<M>(c)
            }
            #[no_mangle]
            pub unsafe extern "C" fn fmi2SetupExperiment(
                c: fmi2Component,
                td: fmi2Boolean,
                tol: fmi2Real,
                t0: fmi2Real,
                sd: fmi2Boolean,
                t1: fmi2Real,
            ) -> fmi2Status {
                ffi::setup_experiment::<M>(c, td, tol, t0, sd, t1)
            }
            #[no_mangle]
            pub unsafe extern "C" fn fmi2EnterInitializationMode(c: fmi2Component) -> fmi2Status {
                ffi::enter_initialization_mode::<M>(c)
            }
            #[no_mangle]
            pub unsafe extern "C" fn fmi2ExitInitializationMode(c: fmi2Component) -> fmi2Status {
                ffi::exit_initialization_mode::<M>(c)
            }
            #[no_mangle]
            pub unsafe extern "C" fn fmi2Terminate(c: fmi2Component) -> fmi2Status {
                ffi::terminate::<M>(c)
            }
            #[no_mangle]
            pub unsafe extern "C" fn fmi2Reset(c: fmi2Component) -> fmi2Status {
                ffi::reset::<M>(c)
            }
            #[no_mangle]
            pub unsafe extern "C" fn fmi2GetReal(
                c: fmi2Component,
                vr: *const fmi2ValueReference,
                n: usize,
                v: *mut fmi2Real,
            ) -> fmi2Status {
                ffi::get_real::<M>(c, vr, n, v)
            }
            #[no_mangle]
            pub unsafe extern "C" fn fmi2GetInteger(
                c: fmi2Component,
                vr: *const fmi2ValueReference,
                n: usize,
                v: *mut fmi2Integer,
            ) -> fmi2Status {
                ffi::get_integer::<M>(c, vr, n, v)
            }
            #[no_mangle]
            pub unsafe extern "C" fn fmi2GetBoolean(
                c: fmi2Component,
                vr: *const fmi2ValueReference,
                n: usize,
                v: *mut fmi2Boolean,
            ) -> fmi2Status {
                ffi::get_boolean::<M>(c, vr, n, v)
            }
            #[no_mangle]
            pub unsafe extern "C" fn fmi2GetString(
                c: fmi2Component,
                vr: *const fmi2ValueReference,
                n: usize,
                v: *mut fmi2String,
            ) -> fmi2Status {
                ffi::get_string::<M>(c, vr, n, v)
            }
            #[no_mangle]
            pub unsafe extern "C" fn fmi2SetReal(
                c: fmi2Component,
                vr: *const fmi2ValueReference,
                n: usize,
                v: *const fmi2Real,
            ) -> fmi2Status {
                ffi::set_real::<M>(c, vr, n, v)
            }
            #[no_mangle]
            pub unsafe extern "C" fn fmi2SetInteger(
                c: fmi2Component,
                vr: *const fmi2ValueReference,
                n: usize,
                v: *const fmi2Integer,
            ) -> fmi2Status {
                ffi::set_integer::<M>(c, vr, n, v)
            }
            #[no_mangle]
            pub unsafe extern "C" fn fmi2SetBoolean(
                c: fmi2Component,
                vr: *const fmi2ValueReference,
                n: usize,
                v: *const fmi2Boolean,
            ) -> fmi2Status {
                ffi::set_boolean::<M>(c, vr, n, v)
            }
            #[no_mangle]
            pub unsafe extern "C" fn fmi2SetString(
                c: fmi2Component,
                vr: *const fmi2ValueReference,
                n: usize,
                v: *const fmi2String,
            ) -> fmi2Status {
                ffi::set_string::<M>(c, vr, n, v)
            }
            #[no_mangle]
            pub unsafe extern "C" fn fmi2GetFMUstate(c: fmi2Component, s: *mut fmi2FMUstate) -> fmi2Status {
                ffi::get_fmu_state::<M>(c, s)
            }
            #[no_mangle]
            pub unsafe extern "C" fn fmi2SetFMUstate(c: fmi2Component, s: fmi2FMUstate) -> fmi2Status {
                ffi::set_fmu_state::<M>(c, s)
            }
            #[no_mangle]
            pub unsafe extern "C" fn fmi2FreeFMUstate(c: fmi2Component, s: *mut fmi2FMUstate) -> fmi2Status {
                ffi::free_fmu_state::<M>(c, s)
            }
            #[no_mangle]
            pub unsafe extern "C" fn fmi2SerializedFMUstateSize(
                c: fmi2Component,
                s: fmi2FMUstate,
                size: *mut usize,
            ) -> fmi2Status {
                ffi::serialized_fmu_state_size::<M>(c, s, size)
            }
            #[no_mangle]
            pub unsafe extern "C" fn fmi2SerializeFMUstate(
                c: fmi2Component,
                s: fmi2FMUstate,
                b: *mut fmi2Byte,
                size: usize,
            ) -> fmi2Status {
                ffi::serialize_fmu_state::<M>(c, s, b, size)
            }
            #[no_mangle]
            pub unsafe extern "C" fn fmi2DeSerializeFMUstate(
                c: fmi2Component,
                b: *const fmi2Byte,
                size: usize,
                s: *mut fmi2FMUstate,
            ) -> fmi2Status {
                ffi::deserialize_fmu_state::<M>(c, b, size, s)
            }
            #[no_mangle]
            pub unsafe extern "C" fn fmi2GetDirectionalDerivative(
                c: fmi2Component,
                _u: *const fmi2ValueReference,
                _nu: usize,
                _z: *const fmi2ValueReference,
                _nz: usize,
                _dv: *const fmi2Real,
                _dz: *mut fmi2Real,
            ) -> fmi2Status {
                ffi::get_directional_derivative::<M>(c)
            }
            #[no_mangle]
            pub unsafe extern "C" fn fmi2SetRealInputDerivatives(
                c: fmi2Component,
                _vr: *const fmi2ValueReference,
                n: usize,
                _o: *const fmi2Integer,
                _v: *const fmi2Real,
            ) -> fmi2Status {
                ffi::set_real_input_derivatives::<M>(c, n)
            }
            #[no_mangle]
            pub unsafe extern "C" fn fmi2GetRealOutputDerivatives(
                c: fmi2Component,
                _vr: *const fmi2ValueReference,
                n: usize,
                _o: *const fmi2Integer,
                _v: *mut fmi2Real,
            ) -> fmi2Status {
                ffi::get_real_output_derivatives::<M>(c, n)
            }
            #[no_mangle]
            pub unsafe extern "C" fn fmi2DoStep(
                c: fmi2Component,
                t: fmi2Real,
                h: fmi2Real,
                p: fmi2Boolean,
            ) -> fmi2Status {
                ffi::do_step::<M>(c, t, h, p)
            }
            #[no_mangle]
            pub unsafe extern "C" fn fmi2CancelStep(c: fmi2Component) -> fmi2Status {
                ffi::cancel_step::<M>(c)
            }
            #[no_mangle]
            pub unsafe extern "C" fn fmi2GetStatus(
                c: fmi2Component,
                k: fmi2StatusKind,
                v: *mut fmi2Status,
            ) -> fmi2Status {
                ffi::get_status::<M>(c, "fmi2GetStatus", k, |_| {
                    let _ = v;
                    false
                })
            }
            #[no_mangle]
            pub unsafe extern "C" fn fmi2GetRealStatus(
                c: fmi2Component,
                k: fmi2StatusKind,
                v: *mut fmi2Real,
            ) -> fmi2Status {
                ffi::get_status::<M>(c, "fmi2GetRealStatus", k, |i| {
                    if k == FMI2_LAST_SUCCESSFUL_TIME && !v.is_null() {
                        *v = ffi::instance_time(i);
                        true
                    } else {
                        false
                    }
                })
            }
            #[no_mangle]
            pub unsafe extern "C" fn fmi2GetIntegerStatus(
                c: fmi2Component,
                k: fmi2StatusKind,
                _v: *mut fmi2Integer,
            ) -> fmi2Status {
                ffi::get_status::<M>(c, "fmi2GetIntegerStatus", k, |_| false)
            }
            #[no_mangle]
            pub unsafe extern "C" fn fmi2GetBooleanStatus(
                c: fmi2Component,
                k: fmi2StatusKind,
                v: *mut fmi2Boolean,
            ) -> fmi2Status {
                ffi::get_status::<M>(c, "fmi2GetBooleanStatus", k, |i| {
                    if k == FMI2_TERMINATED && !v.is_null() {
                        *v = i.model_terminated() as fmi2Boolean;
                        true
                    } else {
                        false
                    }
                })
            }
            #[no_mangle]
            pub unsafe extern "C" fn fmi2GetStringStatus(
                c: fmi2Component,
                k: fmi2StatusKind,
                _v: *mut fmi2String,
            ) -> fmi2Status {
                ffi::get_status::<M>(c, "fmi2GetStringStatus", k, |_| false)
            }
        }
    };
}

impl From<Status> for fmi2Status {
    fn from(s: Status) -> Self {
        match s {
            Status::OK => fmi2Status::OK,
            Status::Warning => fmi2Status::Warning,
            Status::Discard => fmi2Status::Discard,
            Status::Error => fmi2Status::Error,
            Status::Fatal => fmi2Status::Fatal,
        }
    }
}
