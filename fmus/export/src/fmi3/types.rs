//! The FMI 3.0 C types (`fmi3PlatformTypes.h`, `fmi3FunctionTypes.h`) as Rust declares
//! them for the exported functions.

#![allow(non_camel_case_types)]

use std::os::raw::{c_char, c_void};

/// `fmi3Instance`: the instance pointer handed to the importer.
pub type fmi3Instance = *mut c_void;
/// `fmi3InstanceEnvironment`: the importer's opaque pointer, passed back to the logger.
pub type fmi3InstanceEnvironment = *mut c_void;
/// `fmi3FMUState`: an opaque snapshot handle.
pub type fmi3FMUState = *mut c_void;
/// `fmi3ValueReference`.
pub type fmi3ValueReference = u32;
/// `fmi3Float32`.
pub type fmi3Float32 = f32;
/// `fmi3Float64`.
pub type fmi3Float64 = f64;
/// `fmi3Int8`.
pub type fmi3Int8 = i8;
/// `fmi3UInt8`.
pub type fmi3UInt8 = u8;
/// `fmi3Int16`.
pub type fmi3Int16 = i16;
/// `fmi3UInt16`.
pub type fmi3UInt16 = u16;
/// `fmi3Int32`.
pub type fmi3Int32 = i32;
/// `fmi3UInt32`.
pub type fmi3UInt32 = u32;
/// `fmi3Int64`.
pub type fmi3Int64 = i64;
/// `fmi3UInt64`.
pub type fmi3UInt64 = u64;
/// `fmi3Boolean`: C `bool`, declared here as its byte so that a byte other than 0 or 1 from
/// a careless importer is read as "true" instead of being undefined behaviour; written as
/// 0 or 1. (A `bool` and a `u8` are passed alike in the C ABIs.)
pub type fmi3Boolean = u8;
/// `fmi3Char`.
pub type fmi3Char = c_char;
/// `fmi3String`.
pub type fmi3String = *const c_char;
/// `fmi3Byte`.
pub type fmi3Byte = u8;
/// `fmi3Binary`.
pub type fmi3Binary = *const u8;
/// `fmi3Clock`: C `bool` (as [`fmi3Boolean`]).
pub type fmi3Clock = u8;
/// `fmi3DependencyKind` (a C enum).
pub type fmi3DependencyKind = std::os::raw::c_int;
/// `fmi3IntervalQualifier` (a C enum).
pub type fmi3IntervalQualifier = std::os::raw::c_int;

/// `fmi3Status`.
#[repr(C)]
#[derive(Clone, Copy, Debug, PartialEq, Eq, PartialOrd, Ord)]
pub enum fmi3Status {
    /// All well.
    OK = 0,
    /// Something questionable, results usable.
    Warning = 1,
    /// The call was refused; the instance can go on.
    Discard = 2,
    /// The call failed; see the log.
    Error = 3,
    /// The instance is unusable.
    Fatal = 4,
}

/// `fmi3LogMessageCallback` (the message is plain text, not a format).
pub type fmi3LogMessageCallback =
    Option<unsafe extern "C" fn(fmi3InstanceEnvironment, fmi3Status, fmi3String, fmi3String)>;

/// `fmi3IntermediateUpdateCallback` (never called: `providesIntermediateUpdate="false"`).
pub type fmi3IntermediateUpdateCallback = Option<
    unsafe extern "C" fn(
        fmi3InstanceEnvironment,
        fmi3Float64,
        fmi3Boolean,
        fmi3Boolean,
        fmi3Boolean,
        fmi3Boolean,
        *mut fmi3Boolean,
        *mut fmi3Float64,
    ),
>;

/// `fmi3ClockUpdateCallback` (scheduled execution; never called).
pub type fmi3ClockUpdateCallback = Option<unsafe extern "C" fn(fmi3InstanceEnvironment)>;
/// `fmi3LockPreemptionCallback` (scheduled execution; never called).
pub type fmi3LockPreemptionCallback = Option<unsafe extern "C" fn()>;
/// `fmi3UnlockPreemptionCallback` (scheduled execution; never called).
pub type fmi3UnlockPreemptionCallback = Option<unsafe extern "C" fn()>;
