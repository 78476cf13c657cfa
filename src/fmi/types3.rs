//! The C types of the FMI 3.0 interface, as declared in `fmi3PlatformTypes.h` and
//! `fmi3FunctionTypes.h` (FMI 3.0 standard, section 2.2.2 "Platform Dependent Definitions",
//! section 2.2.3 "Status Returned by Functions" and section 2.3.1 "Creation, Destruction and
//! Logging of FMU Instances").
//!
//! `fmi3Boolean` is C99 `bool`; the host's booleans are received as `u8` (any non-zero byte
//! is true), since a byte other than 0 or 1 in a Rust `bool` would be undefined behaviour.
//! The status values are those of FMI 2.0 without `fmi2Pending`.

#![allow(non_camel_case_types, non_snake_case)]

use super::types::fmi2Status;
use std::os::raw::{c_char, c_int, c_uint, c_void};

/// `fmi3Instance`.
pub type fmi3Instance = *mut c_void;
/// `fmi3InstanceEnvironment`.
pub type fmi3InstanceEnvironment = *mut c_void;
/// `fmi3FMUState`.
pub type fmi3FMUState = *mut c_void;
/// `fmi3ValueReference`.
pub type fmi3ValueReference = c_uint;
/// `fmi3Float64`.
pub type fmi3Float64 = f64;
/// `fmi3Int32`.
pub type fmi3Int32 = i32;
/// `fmi3Int64`.
pub type fmi3Int64 = i64;
/// `fmi3Boolean` (C99 `bool`, received as a byte).
pub type fmi3Boolean = u8;
/// `fmi3String`.
pub type fmi3String = *const c_char;
/// `fmi3Byte`.
pub type fmi3Byte = u8;
/// `fmi3Status` as returned to the host (`fmi3OK` = 0 … `fmi3Fatal` = 4).
pub type fmi3Status = c_int;

/// `fmi3True`/`fmi3False` as written to host memory.
pub const FMI3_TRUE: fmi3Boolean = 1;
pub const FMI3_FALSE: fmi3Boolean = 0;

/// `fmi3Version`.
pub const FMI3_VERSION: &std::ffi::CStr = c"3.0";

/// `fmi3OK`, `fmi3Error`.
pub const FMI3_OK: fmi3Status = 0;
pub const FMI3_ERROR: fmi3Status = 3;

/// The FMI 3 status of an FMI 2 status (same values; `fmi2Pending` never occurs, the steps
/// are synchronous, and would be an error).
pub fn status3(s: fmi2Status) -> fmi3Status {
    match s {
        fmi2Status::Pending => FMI3_ERROR,
        s => s as fmi3Status,
    }
}

/// The FMI 2 status of an FMI 3 status value (for the logger's argument).
pub fn status2(s: fmi3Status) -> fmi2Status {
    match s {
        0 => fmi2Status::OK,
        1 => fmi2Status::Warning,
        2 => fmi2Status::Discard,
        4 => fmi2Status::Fatal,
        _ => fmi2Status::Error,
    }
}

/// `fmi3LogMessageCallback` (FMI 3.0 section 2.3.1): no format string, the message is
/// plain text.
pub type fmi3LogMessageCallback = unsafe extern "C" fn(
    instanceEnvironment: fmi3InstanceEnvironment,
    status: fmi3Status,
    category: fmi3String,
    message: fmi3String,
);

/// `fmi3IntermediateUpdateCallback` (unused: `providesIntermediateUpdate = false`).
pub type fmi3IntermediateUpdateCallback = unsafe extern "C" fn(
    instanceEnvironment: fmi3InstanceEnvironment,
    intermediateUpdateTime: fmi3Float64,
    intermediateVariableSetRequested: fmi3Boolean,
    intermediateVariableGetAllowed: fmi3Boolean,
    intermediateStepFinished: fmi3Boolean,
    canReturnEarly: fmi3Boolean,
    earlyReturnRequested: *mut fmi3Boolean,
    earlyReturnTime: *mut fmi3Float64,
);

/// A host boolean as `bool`.
pub fn to_bool3(b: fmi3Boolean) -> bool {
    b != FMI3_FALSE
}

/// A `bool` for host memory.
pub fn from_bool3(b: bool) -> fmi3Boolean {
    if b {
        FMI3_TRUE
    } else {
        FMI3_FALSE
    }
}
