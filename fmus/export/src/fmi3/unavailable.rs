//! The FMI 3.0 functions this FMU does not provide (model exchange, scheduled execution,
//! event mode, clocks, configuration mode, directional and adjoint derivatives, per-element
//! dependencies): exported because importers load every symbol; each returns `fmi3Error`
//! with the reason ([`super::why`]) in the log.

use super::types::*;
use super::V;
use crate::ffi;
use crate::instance::Model;

/// A function this FMU does not provide: `fmi3Error` with the reason in the log.
///
/// # Safety
/// `c` is NULL or a handle of this layer.
pub unsafe fn unavailable<M: Model>(c: fmi3Instance, func: &str, why: &str) -> fmi3Status {
    ffi::not_provided::<M>(V, c, func, why).into()
}

/// The `fmi3*` symbols of the entry points of what the FMU does not provide, for one model. Expanded by
/// [`export_fmi3!`](crate::export_fmi3) inside its `fmi3_exports` module, whose names
/// (`M`, `Vr`, `ffi`, `why`, `B` and the FMI 3.0 C types) it uses.
#[doc(hidden)]
#[macro_export]
macro_rules! __fmi3_exports_unavailable {
    () => {
        #[no_mangle]
        pub unsafe extern "C" fn fmi3EnterEventMode(c: fmi3Instance) -> fmi3Status {
            ffi::unavailable::<M>(c, "fmi3EnterEventMode", why::EVENT_MODE)
        }
        #[no_mangle]
        pub unsafe extern "C" fn fmi3GetClock(c: fmi3Instance, _vr: Vr, _nvr: usize, _v: *mut fmi3Clock) -> fmi3Status {
            ffi::unavailable::<M>(c, "fmi3GetClock", why::CLOCKS)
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
        #[no_mangle]
        pub unsafe extern "C" fn fmi3EnterStepMode(c: fmi3Instance) -> fmi3Status {
            ffi::unavailable::<M>(c, "fmi3EnterStepMode", why::EVENT_MODE)
        }
        #[no_mangle]
        pub unsafe extern "C" fn fmi3ActivateModelPartition(
            c: fmi3Instance,
            _clock: fmi3ValueReference,
            _t: fmi3Float64,
        ) -> fmi3Status {
            ffi::unavailable::<M>(c, "fmi3ActivateModelPartition", why::SCHEDULED_EXECUTION)
        }
    };
}
