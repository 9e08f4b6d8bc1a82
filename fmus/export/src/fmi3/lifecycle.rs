//! The FMI 3.0 lifecycle: `fmi3GetVersion`, instantiation (co-simulation; model exchange
//! and scheduled execution are refused), `fmi3FreeInstance`, `fmi3SetDebugLogging`,
//! initialization mode, `fmi3Terminate` and `fmi3Reset`.

use super::types::*;
use super::{why, V};
use crate::ffi::{self, cstr, slice};
use crate::instance::{refuse, Callback, LogSink, Model, Status};
use std::os::raw::c_char;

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

/// The `fmi3*` symbols of the lifecycle entry points, for one model. Expanded by
/// [`export_fmi3!`](crate::export_fmi3) inside its `fmi3_exports` module, whose names
/// (`M`, `Vr`, `ffi`, `why`, `B` and the FMI 3.0 C types) it uses.
#[doc(hidden)]
#[macro_export]
macro_rules! __fmi3_exports_lifecycle {
    () => {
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
        pub unsafe extern "C" fn fmi3Terminate(c: fmi3Instance) -> fmi3Status {
            ffi::terminate::<M>(c)
        }
        #[no_mangle]
        pub unsafe extern "C" fn fmi3Reset(c: fmi3Instance) -> fmi3Status {
            ffi::reset::<M>(c)
        }
    };
}
