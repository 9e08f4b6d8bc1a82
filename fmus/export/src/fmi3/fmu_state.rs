//! FMI 3.0 FMU states: get, set, free, serialize and deserialize (the byte format of
//! [`crate::state`], shared with FMI 2.0).

use super::types::*;
use super::V;
use crate::ffi;
use crate::instance::Model;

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

/// The `fmi3*` symbols of the FMU-state entry points, for one model. Expanded by
/// [`export_fmi3!`](crate::export_fmi3) inside its `fmi3_exports` module, whose names
/// (`M`, `Vr`, `ffi`, `why`, `B` and the FMI 3.0 C types) it uses.
#[doc(hidden)]
#[macro_export]
macro_rules! __fmi3_exports_state {
    () => {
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
    };
}
