//! The C-ABI core both versions' exported functions go through, written once: pointer and
//! array checks, the instance-handle check, panic catching, instantiation checks, the
//! typed getters and setters, and the six FMU-state functions. [`crate::fmi2`] and
//! [`crate::fmi3`] are thin wrappers that adapt the argument lists and the status type.
//!
//! Every function here checks its pointers, catches panics and returns a [`Status`]; none
//! unwinds into the importer.

use crate::description::ModelInfo;
use crate::instance::{refuse, Callback, FmiVersion, FsmState, Instance, LogSink, Model, Op, Status, INSTANCE_MAGIC};
use crate::state::{Snapshot, SNAPSHOT_MAGIC};
use crate::variables::BaseType;
use std::ffi::CStr;
use std::os::raw::{c_char, c_void};
use std::panic::{catch_unwind, AssertUnwindSafe};

/// A NUL-terminated UTF-8 string, or `None` for NULL or invalid UTF-8.
///
/// # Safety
/// `p` is NULL or points to a NUL-terminated string.
pub(crate) unsafe fn cstr<'a>(p: *const c_char) -> Option<&'a str> {
    if p.is_null() {
        None
    } else {
        CStr::from_ptr(p).to_str().ok()
    }
}

/// An input array of `n` elements (`n == 0` needs no pointer), or `None` for NULL.
///
/// # Safety
/// `p` is NULL or points to `n` elements.
pub(crate) unsafe fn slice<'a, T>(p: *const T, n: usize) -> Option<&'a [T]> {
    if n == 0 {
        Some(&[])
    } else if p.is_null() {
        None
    } else {
        Some(std::slice::from_raw_parts(p, n))
    }
}

/// An output array of `n` elements, or `None` for NULL.
///
/// # Safety
/// `p` is NULL or points to `n` writable elements.
pub(crate) unsafe fn slice_mut<'a, T>(p: *mut T, n: usize) -> Option<&'a mut [T]> {
    if n == 0 {
        Some(&mut [])
    } else if p.is_null() {
        None
    } else {
        Some(std::slice::from_raw_parts_mut(p, n))
    }
}

/// The message of a caught panic.
fn panic_text(p: &(dyn std::any::Any + Send)) -> String {
    p.downcast_ref::<&str>()
        .map(|s| s.to_string())
        .or_else(|| p.downcast_ref::<String>().cloned())
        .unwrap_or_else(|| "unknown panic".into())
}

/// Validates the instance handle (not NULL, an instance of this layer, created through
/// `version`), runs `f` with panics caught, logs and returns.
///
/// # Safety
/// `c` is NULL or a handle returned by this layer's instantiate functions, not yet freed.
pub(crate) unsafe fn call<M: Model>(
    version: FmiVersion,
    c: *mut c_void,
    func: &str,
    f: impl FnOnce(&mut Instance<M>) -> Op<Status>,
) -> Status {
    if c.is_null() {
        return Status::Error;
    }
    let inst = c as *mut Instance<M>;
    if (*inst).magic != INSTANCE_MAGIC {
        return Status::Error;
    }
    let r = catch_unwind(AssertUnwindSafe(|| {
        let i = &mut *inst;
        if i.version != version {
            return refuse(format!(
                "the instance was created through FMI {}, not FMI {}",
                i.version.number(),
                version.number()
            ));
        }
        if i.fsm == FsmState::Fatal {
            return refuse("the instance is in state fatal after an internal error");
        }
        f(i)
    }));
    match r {
        Ok(op) => (*inst).finish(func, op),
        Err(p) => {
            let what = panic_text(&*p);
            let i = &mut *inst;
            i.fsm = FsmState::Fatal;
            i.finish(func, Err((Status::Fatal, format!("internal error (panic): {what}"))))
        }
    }
}

/// Refuses a function the FMU does not provide (FMI 3.0 model exchange, clocks, event
/// mode, ...), after the same handle checks as every other call.
///
/// # Safety
/// As [`call`].
pub(crate) unsafe fn not_provided<M: Model>(version: FmiVersion, c: *mut c_void, func: &str, why: &str) -> Status {
    call::<M>(version, c, func, |_| refuse(why.to_string()))
}

/// The checks both versions make before creating an instance: a non-blank instance name
/// and the instantiation token (FMI 2.0 GUID) of this binary; `own` holds the version's
/// own checks (fmuType; eventModeUsed, ...), made between the two. Returns the new
/// instance, or NULL after logging the reason through `callback`.
///
/// # Safety
/// The pointers are NULL or valid C strings.
#[allow(clippy::too_many_arguments)] // the FMI C function's parameters
pub(crate) unsafe fn instantiate<M: Model>(
    version: FmiVersion,
    func: &str,
    token_name: &str,
    instance_name: *const c_char,
    token: *const c_char,
    callback: Callback,
    env: *mut c_void,
    logging_on: bool,
    own: impl FnOnce(&ModelInfo) -> Result<(), String>,
) -> *mut c_void {
    let r = catch_unwind(AssertUnwindSafe(|| {
        let name = cstr(instance_name).unwrap_or("");
        let sink = LogSink::new(callback, env, name, logging_on);
        let fail = |msg: String| {
            sink.log(Status::Error, 0, &format!("{func}: {msg}"));
            std::ptr::null_mut()
        };
        let info = M::info();
        if name.trim().is_empty() {
            return fail("instanceName must be a non-empty string".into());
        }
        if let Err(e) = own(info) {
            return fail(e);
        }
        let ours = info.guid();
        match cstr(token) {
            Some(g) if g == ours => {}
            other => {
                return fail(format!(
                    "{token_name} {} does not match this binary's {ours}: modelDescription.xml and binary are from different builds",
                    other.unwrap_or("(NULL)")
                ))
            }
        }
        let inst: Instance<M> = Instance::new(version, sink);
        Box::into_raw(Box::new(inst)) as *mut c_void
    }));
    r.unwrap_or(std::ptr::null_mut())
}

/// Frees an instance of either version (NULL and foreign handles are ignored).
///
/// # Safety
/// `c` is NULL or a handle returned by this layer, not yet freed.
pub(crate) unsafe fn free_instance<M: Model>(c: *mut c_void) {
    if c.is_null() {
        return;
    }
    let inst = c as *mut Instance<M>;
    if (*inst).magic != INSTANCE_MAGIC {
        return;
    }
    let _ = catch_unwind(AssertUnwindSafe(|| {
        (*inst).magic = 0;
        drop(Box::from_raw(inst));
    }));
}

/// The typed getters: `nvr` value references into `nvalues` values. Every variable of the
/// layer is a scalar, so `nvalues` must equal `nvr` (FMI 2.0 passes one count for both).
///
/// # Safety
/// As [`call`]; the arrays hold `nvr` / `nvalues` elements.
#[allow(clippy::too_many_arguments)] // the FMI C function's parameters
pub(crate) unsafe fn get<M: Model, T>(
    version: FmiVersion,
    c: *mut c_void,
    func: &str,
    ty: BaseType,
    vr: *const u32,
    nvr: usize,
    out: *mut T,
    nvalues: usize,
    conv: impl Fn(f64) -> T,
) -> Status {
    call::<M>(version, c, func, |i| {
        if nvalues != nvr {
            return refuse(scalars_only(nvr, nvalues));
        }
        let (Some(vr), Some(out)) = (slice(vr, nvr), slice_mut(out, nvr)) else { return refuse("NULL array") };
        i.get(func, ty, vr, &mut |k, x| out[k] = conv(x))
    })
}

/// The typed setters, as [`get`].
///
/// # Safety
/// As [`get`].
#[allow(clippy::too_many_arguments)] // the FMI C function's parameters
pub(crate) unsafe fn set<M: Model, T: Copy>(
    version: FmiVersion,
    c: *mut c_void,
    func: &str,
    ty: BaseType,
    vr: *const u32,
    nvr: usize,
    values: *const T,
    nvalues: usize,
    conv: impl Fn(T) -> f64,
) -> Status {
    call::<M>(version, c, func, |i| {
        if nvalues != nvr {
            return refuse(scalars_only(nvr, nvalues));
        }
        let (Some(vr), Some(v)) = (slice(vr, nvr), slice(values, nvr)) else { return refuse("NULL array") };
        let vals: Vec<f64> = v.iter().map(|&x| conv(x)).collect();
        i.set(func, ty, vr, &vals)
    })
}

fn scalars_only(nvr: usize, nvalues: usize) -> String {
    format!("{nvr} value references but {nvalues} values: every variable of this FMU is a scalar (no arrays)")
}

unsafe fn snapshot_ref<'a, M: Model>(s: *mut c_void) -> Op<&'a mut Snapshot<M>> {
    if s.is_null() {
        return refuse("FMUState is NULL");
    }
    let p = s as *mut Snapshot<M>;
    if (*p).magic != SNAPSHOT_MAGIC {
        return refuse("FMUState was not created by this FMU (or was freed)");
    }
    Ok(&mut *p)
}

/// GetFMUState: allocates a snapshot, or overwrites `*state` if it is one.
///
/// # Safety
/// As [`call`]; `state` is NULL or points to NULL or a snapshot of this FMU.
pub(crate) unsafe fn get_fmu_state<M: Model>(
    version: FmiVersion,
    c: *mut c_void,
    func: &str,
    state: *mut *mut c_void,
) -> Status {
    call::<M>(version, c, func, |i| {
        i.check_state(func, crate::instance::allowed::FMU_STATE)?;
        if state.is_null() {
            return refuse("FMUState pointer is NULL");
        }
        if (*state).is_null() {
            *state = Box::into_raw(Box::new(i.snapshot())) as *mut c_void;
        } else {
            *snapshot_ref::<M>(*state)? = i.snapshot();
        }
        Ok(Status::OK)
    })
}

/// SetFMUState.
///
/// # Safety
/// As [`get_fmu_state`].
pub(crate) unsafe fn set_fmu_state<M: Model>(
    version: FmiVersion,
    c: *mut c_void,
    func: &str,
    state: *mut c_void,
) -> Status {
    call::<M>(version, c, func, |i| {
        i.check_state(func, crate::instance::allowed::FMU_STATE)?;
        let s = snapshot_ref::<M>(state)?;
        i.restore(s);
        Ok(Status::OK)
    })
}

/// FreeFMUState (a NULL `*state` is a no-op; `*state` is NULL afterwards).
///
/// # Safety
/// As [`get_fmu_state`].
pub(crate) unsafe fn free_fmu_state<M: Model>(
    version: FmiVersion,
    c: *mut c_void,
    func: &str,
    state: *mut *mut c_void,
) -> Status {
    call::<M>(version, c, func, |i| {
        i.check_state(func, crate::instance::allowed::FMU_STATE)?;
        if state.is_null() {
            return refuse("FMUState pointer is NULL");
        }
        if (*state).is_null() {
            return Ok(Status::OK);
        }
        let s = snapshot_ref::<M>(*state)?;
        s.magic = 0;
        drop(Box::from_raw(s as *mut Snapshot<M>));
        *state = std::ptr::null_mut();
        Ok(Status::OK)
    })
}

/// SerializedFMUStateSize.
///
/// # Safety
/// As [`get_fmu_state`]; `size` is NULL or writable.
pub(crate) unsafe fn serialized_fmu_state_size<M: Model>(
    version: FmiVersion,
    c: *mut c_void,
    func: &str,
    state: *mut c_void,
    size: *mut usize,
) -> Status {
    call::<M>(version, c, func, |i| {
        i.check_state(func, crate::instance::allowed::FMU_STATE)?;
        let s = snapshot_ref::<M>(state)?;
        if size.is_null() {
            return refuse("size pointer is NULL");
        }
        *size = s.bytes().len();
        Ok(Status::OK)
    })
}

/// SerializeFMUState: `size` must be what SerializedFMUStateSize said.
///
/// # Safety
/// As [`get_fmu_state`]; `bytes` holds `size` writable bytes.
pub(crate) unsafe fn serialize_fmu_state<M: Model>(
    version: FmiVersion,
    c: *mut c_void,
    func: &str,
    size_func: &str,
    state: *mut c_void,
    bytes: *mut u8,
    size: usize,
) -> Status {
    call::<M>(version, c, func, |i| {
        i.check_state(func, crate::instance::allowed::FMU_STATE)?;
        let s = snapshot_ref::<M>(state)?;
        let b = s.bytes();
        if b.len() != size {
            return refuse(format!("buffer holds {size} bytes, the state needs {} ({size_func})", b.len()));
        }
        let Some(out) = slice_mut(bytes, size) else { return refuse("bytes is NULL") };
        out.copy_from_slice(b);
        Ok(Status::OK)
    })
}

/// DeserializeFMUState: bytes of another FMU, format version, truncated or corrupt bytes
/// are refused with a message saying which, and `*state` is left as it was.
///
/// # Safety
/// As [`get_fmu_state`]; `bytes` holds `size` bytes.
pub(crate) unsafe fn deserialize_fmu_state<M: Model>(
    version: FmiVersion,
    c: *mut c_void,
    func: &str,
    bytes: *const u8,
    size: usize,
    state: *mut *mut c_void,
) -> Status {
    call::<M>(version, c, func, |i| {
        i.check_state(func, crate::instance::allowed::FMU_STATE)?;
        let Some(b) = slice(bytes, size) else { return refuse("bytes is NULL") };
        if state.is_null() {
            return refuse("FMUState pointer is NULL");
        }
        let snap = Snapshot::<M>::from_bytes(b).map_err(|e| (Status::Error, e))?;
        if (*state).is_null() {
            *state = Box::into_raw(Box::new(snap)) as *mut c_void;
        } else {
            *snapshot_ref::<M>(*state)? = snap;
        }
        Ok(Status::OK)
    })
}
