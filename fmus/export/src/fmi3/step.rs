//! FMI 3.0 co-simulation stepping: `fmi3DoStep` and `fmi3GetOutputDerivatives`.

use super::types::*;
use super::V;
use crate::ffi;
use crate::instance::{refuse, Model};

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

/// The `fmi3*` symbols of the co-simulation stepping entry points, for one model. Expanded by
/// [`export_fmi3!`](crate::export_fmi3) inside its `fmi3_exports` module, whose names
/// (`M`, `Vr`, `ffi`, `why`, `B` and the FMI 3.0 C types) it uses.
#[doc(hidden)]
#[macro_export]
macro_rules! __fmi3_exports_step {
    () => {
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
    };
}
