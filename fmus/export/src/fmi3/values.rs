//! The FMI 3.0 getters and setters: `fmi3Get{Type}` and `fmi3Set{Type}`. Float64, Int32 and
//! Boolean hold variables; the other types have none, so the shared type check refuses
//! every value reference of them.

use super::types::*;
use super::V;
use crate::ffi;
use crate::instance::Model;
use crate::variables::BaseType;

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

/// The `fmi3*` symbols of the getters and setters of every FMI 3.0 type, for one model. Expanded by
/// [`export_fmi3!`](crate::export_fmi3) inside its `fmi3_exports` module, whose names
/// (`M`, `Vr`, `ffi`, `why`, `B` and the FMI 3.0 C types) it uses.
#[doc(hidden)]
#[macro_export]
macro_rules! __fmi3_exports_values {
    () => {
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
    };
}
