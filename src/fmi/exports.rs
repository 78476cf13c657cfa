//! The C ABI: every function of the FMI 2.0 common interface (section 2.1) and of the
//! Co-Simulation interface (section 4.2), exported under its plain `fmi2*` name (a binary FMU
//! without function-name prefix, section 2.1.1).
//!
//! That is 34 functions: 25 common (`fmi2GetTypesPlatform` … `fmi2GetDirectionalDerivative`)
//! and 9 for Co-Simulation (`fmi2SetRealInputDerivatives` … `fmi2GetStringStatus`). The
//! Model-Exchange functions are not exported.
//!
//! Each function converts its C arguments (null pointers, `fmi2Boolean`, C strings, arrays
//! with their lengths) and calls [`Instance`]; its whole body runs inside
//! [`std::panic::catch_unwind`], so no Rust panic unwinds into the host (which would be
//! undefined behaviour). A null or foreign `fmi2Component` gets `fmi2Error` without a log
//! message (there is no instance to log through).
//!
//! # Safety contract with the host
//! The functions that take pointers are `unsafe extern "C"`: as in any C API, the host must pass valid pointers: arrays of the stated length, NUL-
//! terminated strings, components from `fmi2Instantiate` not yet freed, FMU states from
//! `fmi2GetFMUstate`/`fmi2DeSerializeFMUstate` not yet freed. Null pointers are detected.

#![allow(non_snake_case)]
// The safety contract of every `unsafe extern "C" fn` below is the host contract above.
#![allow(clippy::missing_safety_doc)]
#![deny(unsafe_op_in_unsafe_fn)]

use super::calling_sequence::Call;
use super::instance::{Instance, InstantiateArgs};
use super::types::{
    fmi2Boolean, fmi2Byte, fmi2CallbackFunctions, fmi2Component, fmi2FMUstate, fmi2Integer,
    fmi2Real, fmi2Status, fmi2String, fmi2ValueReference, from_bool, to_bool, Fmi2StatusKind,
    FMI2_TYPES_PLATFORM, FMI2_VERSION,
};
use super::value_checks::Scalar;
use super::variables::BaseType;
use std::ffi::CStr;
use std::os::raw::{c_char, c_int};
use std::panic::{catch_unwind, AssertUnwindSafe};

/// The model behind the exported FMU.
type Model = crate::model::FinModel;
type Inst = Instance<Model>;

/// Runs `f`, turning a panic into `fallback`.
fn guarded<R>(fallback: R, f: impl FnOnce() -> R) -> R {
    catch_unwind(AssertUnwindSafe(f)).unwrap_or(fallback)
}

/// The instance behind `c`, if `c` is non-null and points to a live instance.
///
/// # Safety
/// `c` must be null or a pointer returned by `fmi2Instantiate` and not yet freed.
unsafe fn instance<'a>(c: fmi2Component) -> Option<&'a Inst> {
    // SAFETY: per the host contract, c is null or a live Box<Inst> from fmi2Instantiate.
    let inst = unsafe { c.cast::<Inst>().cast_const().as_ref()? };
    inst.is_valid().then_some(inst)
}

/// Runs `f` on the instance (from [`instance`]), or returns `fmi2Error` for a bad
/// component or a panic.
fn on_instance(inst: Option<&Inst>, f: impl FnOnce(&Inst) -> fmi2Status) -> fmi2Status {
    guarded(fmi2Status::Error, || match inst {
        Some(inst) => f(inst),
        None => fmi2Status::Error,
    })
}

/// A slice from a C array, or `None` if the pointer is null while `n > 0`.
///
/// # Safety
/// A non-null `p` must point to `n` initialised elements.
unsafe fn slice<'a, T>(p: *const T, n: usize) -> Option<&'a [T]> {
    if n == 0 {
        Some(&[])
    } else if p.is_null() {
        None
    } else {
        // SAFETY: per the function's contract.
        Some(unsafe { std::slice::from_raw_parts(p, n) })
    }
}

/// A mutable slice from a C array, or `None` if the pointer is null while `n > 0`.
///
/// # Safety
/// A non-null `p` must point to `n` writable elements.
unsafe fn slice_mut<'a, T>(p: *mut T, n: usize) -> Option<&'a mut [T]> {
    if n == 0 {
        Some(&mut [])
    } else if p.is_null() {
        None
    } else {
        // SAFETY: per the function's contract.
        Some(unsafe { std::slice::from_raw_parts_mut(p, n) })
    }
}

/// A C string as `&str`, `None` if null or not UTF-8.
///
/// # Safety
/// A non-null `s` must be NUL-terminated.
unsafe fn c_str<'a>(s: fmi2String) -> Option<&'a str> {
    if s.is_null() {
        None
    } else {
        // SAFETY: per the function's contract.
        unsafe { CStr::from_ptr(s) }.to_str().ok()
    }
}

fn null_argument(inst: &Inst, call: Call, what: &str) -> fmi2Status {
    inst.sink()
        .error(&format!("{}: {what} is a null pointer", call.name()));
    fmi2Status::Error
}

// ---------------------------------------------------------------------------------------
// Section 2.1.4: inquire platform and version
// ---------------------------------------------------------------------------------------

/// `fmi2GetTypesPlatform`: `"default"`.
#[no_mangle]
pub extern "C" fn fmi2GetTypesPlatform() -> *const c_char {
    guarded(std::ptr::null(), || FMI2_TYPES_PLATFORM.as_ptr())
}

/// `fmi2GetVersion`: `"2.0"`.
#[no_mangle]
pub extern "C" fn fmi2GetVersion() -> *const c_char {
    guarded(std::ptr::null(), || FMI2_VERSION.as_ptr())
}

// ---------------------------------------------------------------------------------------
// Section 2.1.5: creation, destruction and logging
// ---------------------------------------------------------------------------------------

/// `fmi2SetDebugLogging`.
#[no_mangle]
pub unsafe extern "C" fn fmi2SetDebugLogging(
    c: fmi2Component,
    loggingOn: fmi2Boolean,
    nCategories: usize,
    categories: *const fmi2String,
) -> fmi2Status {
    on_instance(unsafe { instance(c) }, |inst| {
        // SAFETY: host contract: `categories` has nCategories entries.
        let Some(cats) = (unsafe { slice(categories, nCategories) }) else {
            return null_argument(inst, Call::SetDebugLogging, "categories");
        };
        // SAFETY: host contract: each entry is null or NUL-terminated.
        let names: Vec<Option<&str>> = cats.iter().map(|&s| unsafe { c_str(s) }).collect();
        inst.set_debug_logging(to_bool(loggingOn), &names)
    })
}

/// `fmi2Instantiate`: returns null if `fmuType` is not `fmi2CoSimulation`, if the GUID
/// does not match this binary, or if `functions` or `instanceName` is null.
#[no_mangle]
pub unsafe extern "C" fn fmi2Instantiate(
    instanceName: fmi2String,
    fmuType: c_int,
    fmuGUID: fmi2String,
    fmuResourceLocation: fmi2String,
    functions: *const fmi2CallbackFunctions,
    visible: fmi2Boolean,
    loggingOn: fmi2Boolean,
) -> fmi2Component {
    let _ = visible;
    guarded(std::ptr::null_mut(), || {
        // SAFETY: host contract: `functions` is null or a valid struct, copied here.
        let Some(callbacks) = (unsafe { functions.as_ref() }).copied() else {
            return std::ptr::null_mut();
        };
        if instanceName.is_null() {
            if let Some(logger) = callbacks.logger {
                // SAFETY: a valid logger call with "%s" and one string argument.
                unsafe {
                    logger(
                        callbacks.componentEnvironment,
                        c"".as_ptr(),
                        fmi2Status::Error,
                        c"logStatusError".as_ptr(),
                        c"%s".as_ptr(),
                        c"fmi2Instantiate: instanceName is a null pointer".as_ptr(),
                    );
                }
            }
            return std::ptr::null_mut();
        }
        // SAFETY: host contract: non-null strings are NUL-terminated.
        let (name, guid, resources) = unsafe {
            (
                CStr::from_ptr(instanceName),
                c_str(fmuGUID),
                (!fmuResourceLocation.is_null()).then(|| CStr::from_ptr(fmuResourceLocation)),
            )
        };
        match Inst::instantiate(InstantiateArgs {
            instance_name: name,
            fmu_type: fmuType,
            guid,
            resource_location: resources,
            callbacks: callbacks.into(),
            logging_on: to_bool(loggingOn),
        }) {
            Ok(inst) => Box::into_raw(inst).cast(),
            Err(_) => std::ptr::null_mut(),
        }
    })
}

/// `fmi2FreeInstance`: null is a no-op.
#[no_mangle]
pub unsafe extern "C" fn fmi2FreeInstance(c: fmi2Component) {
    guarded((), || {
        // SAFETY: host contract on `c`.
        if unsafe { instance(c) }.is_some() {
            // SAFETY: `c` came from Box::into_raw in fmi2Instantiate and is freed once.
            drop(unsafe { Box::from_raw(c.cast::<Inst>()) });
        }
    });
}

// ---------------------------------------------------------------------------------------
// Section 2.1.6: initialization, termination, and resetting
// ---------------------------------------------------------------------------------------

/// `fmi2SetupExperiment`.
#[no_mangle]
pub unsafe extern "C" fn fmi2SetupExperiment(
    c: fmi2Component,
    toleranceDefined: fmi2Boolean,
    tolerance: fmi2Real,
    startTime: fmi2Real,
    stopTimeDefined: fmi2Boolean,
    stopTime: fmi2Real,
) -> fmi2Status {
    on_instance(unsafe { instance(c) }, |inst| {
        inst.setup_experiment(
            to_bool(toleranceDefined).then_some(tolerance),
            startTime,
            to_bool(stopTimeDefined).then_some(stopTime),
        )
    })
}

/// `fmi2EnterInitializationMode`.
#[no_mangle]
pub unsafe extern "C" fn fmi2EnterInitializationMode(c: fmi2Component) -> fmi2Status {
    on_instance(unsafe { instance(c) }, |inst| {
        inst.enter_initialization_mode()
    })
}

/// `fmi2ExitInitializationMode`.
#[no_mangle]
pub unsafe extern "C" fn fmi2ExitInitializationMode(c: fmi2Component) -> fmi2Status {
    on_instance(unsafe { instance(c) }, |inst| {
        inst.exit_initialization_mode()
    })
}

/// `fmi2Terminate`.
#[no_mangle]
pub unsafe extern "C" fn fmi2Terminate(c: fmi2Component) -> fmi2Status {
    on_instance(unsafe { instance(c) }, |inst| inst.terminate())
}

/// `fmi2Reset`.
#[no_mangle]
pub unsafe extern "C" fn fmi2Reset(c: fmi2Component) -> fmi2Status {
    on_instance(unsafe { instance(c) }, |inst| inst.reset())
}

// ---------------------------------------------------------------------------------------
// Section 2.1.7: getting and setting variable values
// ---------------------------------------------------------------------------------------

fn get_scalars<T>(
    c: fmi2Component,
    call: Call,
    base: BaseType,
    vr: *const fmi2ValueReference,
    nvr: usize,
    value: *mut T,
    convert: impl Fn(Scalar) -> T,
) -> fmi2Status {
    on_instance(unsafe { instance(c) }, |inst| {
        // SAFETY: host contract: arrays of nvr elements.
        let (Some(vrs), Some(out)) = (unsafe { (slice(vr, nvr), slice_mut(value, nvr)) }) else {
            return null_argument(inst, call, "vr[] or value[]");
        };
        inst.get_scalars(call, base, vrs, |i, v| out[i] = convert(v))
    })
}

fn set_scalars<T: Copy>(
    c: fmi2Component,
    call: Call,
    base: BaseType,
    vr: *const fmi2ValueReference,
    nvr: usize,
    value: *const T,
    convert: impl Fn(T) -> Scalar,
) -> fmi2Status {
    on_instance(unsafe { instance(c) }, |inst| {
        // SAFETY: host contract: arrays of nvr elements.
        let (Some(vrs), Some(vals)) = (unsafe { (slice(vr, nvr), slice(value, nvr)) }) else {
            return null_argument(inst, call, "vr[] or value[]");
        };
        inst.set_scalars(call, base, vrs, |i| convert(vals[i]))
    })
}

/// `fmi2GetReal`.
#[no_mangle]
pub unsafe extern "C" fn fmi2GetReal(
    c: fmi2Component,
    vr: *const fmi2ValueReference,
    nvr: usize,
    value: *mut fmi2Real,
) -> fmi2Status {
    get_scalars(
        c,
        Call::GetReal,
        BaseType::Real,
        vr,
        nvr,
        value,
        |s| match s {
            Scalar::Real(x) => x,
            _ => f64::NAN,
        },
    )
}

/// `fmi2GetInteger` (also enumerations).
#[no_mangle]
pub unsafe extern "C" fn fmi2GetInteger(
    c: fmi2Component,
    vr: *const fmi2ValueReference,
    nvr: usize,
    value: *mut fmi2Integer,
) -> fmi2Status {
    get_scalars(
        c,
        Call::GetInteger,
        BaseType::Integer,
        vr,
        nvr,
        value,
        |s| match s {
            Scalar::Integer(i) => i,
            _ => 0,
        },
    )
}

/// `fmi2GetBoolean`.
#[no_mangle]
pub unsafe extern "C" fn fmi2GetBoolean(
    c: fmi2Component,
    vr: *const fmi2ValueReference,
    nvr: usize,
    value: *mut fmi2Boolean,
) -> fmi2Status {
    get_scalars(
        c,
        Call::GetBoolean,
        BaseType::Boolean,
        vr,
        nvr,
        value,
        |s| match s {
            Scalar::Boolean(b) => from_bool(b),
            _ => 0,
        },
    )
}

/// `fmi2GetString`: the strings stay valid until the next `fmi2GetString` on the instance.
#[no_mangle]
pub unsafe extern "C" fn fmi2GetString(
    c: fmi2Component,
    vr: *const fmi2ValueReference,
    nvr: usize,
    value: *mut fmi2String,
) -> fmi2Status {
    on_instance(unsafe { instance(c) }, |inst| {
        // SAFETY: host contract: arrays of nvr elements.
        let (Some(vrs), Some(out)) = (unsafe { (slice(vr, nvr), slice_mut(value, nvr)) }) else {
            return null_argument(inst, Call::GetString, "vr[] or value[]");
        };
        inst.get_strings(vrs, |i, p| out[i] = p)
    })
}

/// `fmi2SetReal`.
#[no_mangle]
pub unsafe extern "C" fn fmi2SetReal(
    c: fmi2Component,
    vr: *const fmi2ValueReference,
    nvr: usize,
    value: *const fmi2Real,
) -> fmi2Status {
    set_scalars(
        c,
        Call::SetReal,
        BaseType::Real,
        vr,
        nvr,
        value,
        Scalar::Real,
    )
}

/// `fmi2SetInteger` (also enumerations).
#[no_mangle]
pub unsafe extern "C" fn fmi2SetInteger(
    c: fmi2Component,
    vr: *const fmi2ValueReference,
    nvr: usize,
    value: *const fmi2Integer,
) -> fmi2Status {
    set_scalars(
        c,
        Call::SetInteger,
        BaseType::Integer,
        vr,
        nvr,
        value,
        Scalar::Integer,
    )
}

/// `fmi2SetBoolean`.
#[no_mangle]
pub unsafe extern "C" fn fmi2SetBoolean(
    c: fmi2Component,
    vr: *const fmi2ValueReference,
    nvr: usize,
    value: *const fmi2Boolean,
) -> fmi2Status {
    set_scalars(
        c,
        Call::SetBoolean,
        BaseType::Boolean,
        vr,
        nvr,
        value,
        |b| Scalar::Boolean(to_bool(b)),
    )
}

/// `fmi2SetString`.
#[no_mangle]
pub unsafe extern "C" fn fmi2SetString(
    c: fmi2Component,
    vr: *const fmi2ValueReference,
    nvr: usize,
    value: *const fmi2String,
) -> fmi2Status {
    on_instance(unsafe { instance(c) }, |inst| {
        // SAFETY: host contract: arrays of nvr elements.
        let (Some(vrs), Some(vals)) = (unsafe { (slice(vr, nvr), slice(value, nvr)) }) else {
            return null_argument(inst, Call::SetString, "vr[] or value[]");
        };
        // SAFETY: host contract: each entry is null or NUL-terminated.
        let strings: Vec<Option<&str>> = vals.iter().map(|&s| unsafe { c_str(s) }).collect();
        inst.set_strings(vrs, &strings)
    })
}

// ---------------------------------------------------------------------------------------
// Section 2.1.8: getting and setting the complete FMU state
// ---------------------------------------------------------------------------------------

/// `fmi2GetFMUstate`.
#[no_mangle]
pub unsafe extern "C" fn fmi2GetFMUstate(
    c: fmi2Component,
    FMUstate: *mut fmi2FMUstate,
) -> fmi2Status {
    on_instance(unsafe { instance(c) }, |inst| {
        // SAFETY: host contract: FMUstate is null or points to an fmi2FMUstate.
        match unsafe { FMUstate.as_mut() } {
            // SAFETY: host contract: *FMUstate is null or a live state of this FMU.
            Some(state) => unsafe { inst.get_fmu_state(state) },
            None => null_argument(inst, Call::GetFmuState, "FMUstate"),
        }
    })
}

/// `fmi2SetFMUstate`.
#[no_mangle]
pub unsafe extern "C" fn fmi2SetFMUstate(c: fmi2Component, FMUstate: fmi2FMUstate) -> fmi2Status {
    // SAFETY: host contract: FMUstate is null or a live state of this FMU.
    on_instance(unsafe { instance(c) }, |inst| unsafe {
        inst.set_fmu_state(FMUstate)
    })
}

/// `fmi2FreeFMUstate`.
#[no_mangle]
pub unsafe extern "C" fn fmi2FreeFMUstate(
    c: fmi2Component,
    FMUstate: *mut fmi2FMUstate,
) -> fmi2Status {
    on_instance(unsafe { instance(c) }, |inst| {
        // SAFETY: host contract: FMUstate is null or points to an fmi2FMUstate.
        match unsafe { FMUstate.as_mut() } {
            // SAFETY: host contract: *FMUstate is null or a live state of this FMU.
            Some(state) => unsafe { inst.free_fmu_state(state) },
            None => null_argument(inst, Call::FreeFmuState, "FMUstate"),
        }
    })
}

/// `fmi2SerializedFMUstateSize`.
#[no_mangle]
pub unsafe extern "C" fn fmi2SerializedFMUstateSize(
    c: fmi2Component,
    FMUstate: fmi2FMUstate,
    size: *mut usize,
) -> fmi2Status {
    on_instance(unsafe { instance(c) }, |inst| {
        // SAFETY: host contract: size is null or writable.
        match unsafe { size.as_mut() } {
            // SAFETY: host contract: FMUstate is null or a live state of this FMU.
            Some(size) => unsafe { inst.serialized_size(FMUstate, size) },
            None => null_argument(inst, Call::SerializedFmuStateSize, "size"),
        }
    })
}

/// `fmi2SerializeFMUstate`.
#[no_mangle]
pub unsafe extern "C" fn fmi2SerializeFMUstate(
    c: fmi2Component,
    FMUstate: fmi2FMUstate,
    serializedState: *mut fmi2Byte,
    size: usize,
) -> fmi2Status {
    on_instance(unsafe { instance(c) }, |inst| {
        // SAFETY: host contract: serializedState has `size` writable bytes.
        match unsafe { slice_mut(serializedState.cast::<u8>(), size) } {
            // SAFETY: host contract: FMUstate is null or a live state of this FMU.
            Some(out) => unsafe { inst.serialize(FMUstate, out) },
            None => null_argument(inst, Call::SerializeFmuState, "serializedState"),
        }
    })
}

/// `fmi2DeSerializeFMUstate`.
#[no_mangle]
pub unsafe extern "C" fn fmi2DeSerializeFMUstate(
    c: fmi2Component,
    serializedState: *const fmi2Byte,
    size: usize,
    FMUstate: *mut fmi2FMUstate,
) -> fmi2Status {
    on_instance(unsafe { instance(c) }, |inst| {
        // SAFETY: host contract: serializedState has `size` bytes; FMUstate is writable.
        let (bytes, state) =
            unsafe { (slice(serializedState.cast::<u8>(), size), FMUstate.as_mut()) };
        match (bytes, state) {
            // SAFETY: host contract: *FMUstate is null or a live state of this FMU.
            (Some(bytes), Some(state)) => unsafe { inst.deserialize(bytes, state) },
            _ => null_argument(
                inst,
                Call::DeSerializeFmuState,
                "serializedState or FMUstate",
            ),
        }
    })
}

// ---------------------------------------------------------------------------------------
// Section 2.1.9: partial derivatives
// ---------------------------------------------------------------------------------------

/// `fmi2GetDirectionalDerivative`: the derivatives of Real outputs with respect to Real
/// inputs at the current state ([`Instance::get_directional_derivative`]).
#[no_mangle]
pub unsafe extern "C" fn fmi2GetDirectionalDerivative(
    c: fmi2Component,
    vUnknown_ref: *const fmi2ValueReference,
    nUnknown: usize,
    vKnown_ref: *const fmi2ValueReference,
    nKnown: usize,
    dvKnown: *const fmi2Real,
    dvUnknown: *mut fmi2Real,
) -> fmi2Status {
    on_instance(unsafe { instance(c) }, |inst| {
        // SAFETY: host contract: arrays of nUnknown / nKnown elements.
        let (Some(unknowns), Some(knowns), Some(seed), Some(out)) = (unsafe {
            (
                slice(vUnknown_ref, nUnknown),
                slice(vKnown_ref, nKnown),
                slice(dvKnown, nKnown),
                slice_mut(dvUnknown, nUnknown),
            )
        }) else {
            return null_argument(
                inst,
                Call::GetDirectionalDerivative,
                "vUnknown_ref[], vKnown_ref[], dvKnown[] or dvUnknown[]",
            );
        };
        inst.get_directional_derivative(unknowns, knowns, seed, out)
    })
}

// ---------------------------------------------------------------------------------------
// Section 4.2.1: transfer of input / output values and parameters
// ---------------------------------------------------------------------------------------

/// `fmi2SetRealInputDerivatives`: not supported (`canInterpolateInputs = false`).
#[no_mangle]
pub unsafe extern "C" fn fmi2SetRealInputDerivatives(
    c: fmi2Component,
    vr: *const fmi2ValueReference,
    nvr: usize,
    order: *const fmi2Integer,
    value: *const fmi2Real,
) -> fmi2Status {
    let _ = (vr, order, value);
    on_instance(unsafe { instance(c) }, |inst| {
        inst.unsupported(
            Call::SetRealInputDerivatives,
            nvr,
            "canInterpolateInputs = false: inputs are held constant over a step",
        )
    })
}

/// `fmi2GetRealOutputDerivatives`: not supported (`maxOutputDerivativeOrder = 0`).
#[no_mangle]
pub unsafe extern "C" fn fmi2GetRealOutputDerivatives(
    c: fmi2Component,
    vr: *const fmi2ValueReference,
    nvr: usize,
    order: *const fmi2Integer,
    value: *mut fmi2Real,
) -> fmi2Status {
    let _ = (vr, order, value);
    on_instance(unsafe { instance(c) }, |inst| {
        inst.unsupported(
            Call::GetRealOutputDerivatives,
            nvr,
            "maxOutputDerivativeOrder = 0",
        )
    })
}

// ---------------------------------------------------------------------------------------
// Section 4.2.2: computation
// ---------------------------------------------------------------------------------------

/// `fmi2DoStep`. `noSetFMUStatePriorToCurrentPoint` is ignored (no history is kept).
#[no_mangle]
pub unsafe extern "C" fn fmi2DoStep(
    c: fmi2Component,
    currentCommunicationPoint: fmi2Real,
    communicationStepSize: fmi2Real,
    noSetFMUStatePriorToCurrentPoint: fmi2Boolean,
) -> fmi2Status {
    let _ = noSetFMUStatePriorToCurrentPoint;
    on_instance(unsafe { instance(c) }, |inst| {
        inst.do_step(currentCommunicationPoint, communicationStepSize)
    })
}

/// `fmi2CancelStep`: always `fmi2Error` (allowed only in *stepInProgress*, never entered).
#[no_mangle]
pub unsafe extern "C" fn fmi2CancelStep(c: fmi2Component) -> fmi2Status {
    on_instance(unsafe { instance(c) }, |inst| {
        inst.unsupported(Call::CancelStep, 1, "steps are synchronous")
    })
}

// ---------------------------------------------------------------------------------------
// Section 4.2.3: retrieving status information from the slave
// ---------------------------------------------------------------------------------------

/// `fmi2GetStatus`.
///
/// `value` is declared as `int*` (the C enum's representation), so no Rust enum reference
/// to host memory is ever formed.
#[no_mangle]
pub unsafe extern "C" fn fmi2GetStatus(
    c: fmi2Component,
    s: c_int,
    value: *mut c_int,
) -> fmi2Status {
    on_instance(unsafe { instance(c) }, |inst| {
        // SAFETY: host contract: value is null or writable.
        match unsafe { value.as_mut() } {
            Some(v) => {
                let mut last = fmi2Status::OK;
                let status = inst.get_status(Fmi2StatusKind::from_raw(s), &mut last);
                if status == fmi2Status::OK {
                    *v = last as c_int;
                }
                status
            }
            None => null_argument(inst, Call::GetStatus, "value"),
        }
    })
}

/// `fmi2GetRealStatus`.
#[no_mangle]
pub unsafe extern "C" fn fmi2GetRealStatus(
    c: fmi2Component,
    s: c_int,
    value: *mut fmi2Real,
) -> fmi2Status {
    on_instance(unsafe { instance(c) }, |inst| {
        // SAFETY: host contract: value is null or writable.
        match unsafe { value.as_mut() } {
            Some(v) => inst.get_real_status(Fmi2StatusKind::from_raw(s), v),
            None => null_argument(inst, Call::GetRealStatus, "value"),
        }
    })
}

/// `fmi2GetIntegerStatus`: FMI 2.0 defines no integer status (`fmi2Discard`).
#[no_mangle]
pub unsafe extern "C" fn fmi2GetIntegerStatus(
    c: fmi2Component,
    s: c_int,
    value: *mut fmi2Integer,
) -> fmi2Status {
    let _ = value;
    on_instance(unsafe { instance(c) }, |inst| {
        inst.get_integer_status(Fmi2StatusKind::from_raw(s))
    })
}

/// `fmi2GetBooleanStatus`.
#[no_mangle]
pub unsafe extern "C" fn fmi2GetBooleanStatus(
    c: fmi2Component,
    s: c_int,
    value: *mut fmi2Boolean,
) -> fmi2Status {
    on_instance(unsafe { instance(c) }, |inst| {
        // SAFETY: host contract: value is null or writable.
        match unsafe { value.as_mut() } {
            Some(v) => {
                let mut b = false;
                let status = inst.get_boolean_status(Fmi2StatusKind::from_raw(s), &mut b);
                if status == fmi2Status::OK {
                    *v = from_bool(b);
                }
                status
            }
            None => null_argument(inst, Call::GetBooleanStatus, "value"),
        }
    })
}

/// `fmi2GetStringStatus`: `fmi2Discard` (there is never a pending step).
#[no_mangle]
pub unsafe extern "C" fn fmi2GetStringStatus(
    c: fmi2Component,
    s: c_int,
    value: *mut fmi2String,
) -> fmi2Status {
    on_instance(unsafe { instance(c) }, |inst| {
        // SAFETY: host contract: value is null or writable.
        if let Some(v) = unsafe { value.as_mut() } {
            *v = c"".as_ptr();
        }
        inst.get_string_status(Fmi2StatusKind::from_raw(s))
    })
}
