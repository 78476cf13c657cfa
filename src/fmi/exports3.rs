//! The C ABI of FMI 3.0 Co-Simulation: the common functions (FMI 3.0 section 2.3) and the
//! Co-Simulation functions (section 4.2), exported under their plain `fmi3*` names beside
//! the `fmi2*` ones of [`super::exports`], over the same [`Instance`].
//!
//! The FMU declares no event mode (`hasEventMode = false`), no clocks, no structural
//! parameters, no intermediate update, no adjoint derivatives and scalar variables only
//! (every `nValues` equals `nValueReferences`). In that subset the FMI 3.0 calling sequence
//! of Co-Simulation is FMI 2.0's: *Instantiated* → `fmi3EnterInitializationMode` (which
//! takes the experiment, `fmi2SetupExperiment`'s arguments) → *InitializationMode* →
//! `fmi3ExitInitializationMode` → *StepMode* (`fmi3DoStep`, getters and setters of inputs)
//! → `fmi3Terminate` → *Terminated*, `fmi3Reset` from anywhere; a failed `fmi3DoStep`
//! returns `fmi3Discard` or `fmi3Error` and is not committed, and the FMU state functions
//! save, restore and serialise everything. So the instance, its checks and its error and
//! discard behaviour are shared; only the types and the logging callback differ
//! ([`Host::Fmi3`]).
//!
//! * `Float64` ↔ the model's Real variables, `Int32` ↔ Integer, `Int64` ↔ Enumeration
//!   (FMI 3.0 section 2.4.7.5: enumerations travel as `fmi3Int64`), `Boolean` ↔ Boolean,
//!   `String` ↔ String. The other types (`Float32`, `Int8` … `UInt64`, `Binary`, `Clock`)
//!   have no variables: `fmi3Error` with a message, like an unknown value reference.
//! * Functions of capabilities the FMU does not declare (event mode, clocks, configuration
//!   mode, output derivatives, adjoint derivatives, per-element variable dependencies,
//!   Model Exchange and Scheduled Execution instances and their functions) return
//!   `fmi3Error` (or null) and log why. All 75 functions of `fmi3Functions.h` are exported:
//!   hosts (FMPy) resolve every one when they load the library.
//!
//! Every body runs inside [`std::panic::catch_unwind`]; a null or foreign `fmi3Instance`
//! gets `fmi3Error` without a log message. The host contract on pointers is that of
//! [`super::exports`].

#![allow(non_snake_case)]
#![allow(clippy::missing_safety_doc)]
#![deny(unsafe_op_in_unsafe_fn)]

use super::calling_sequence::Call;
use super::instance::{Instance, InstantiateArgs};
use super::logging::Host;
use super::model_api::CoSimModel;
use super::types::{fmi2Status, Fmi2StatusKind};
use super::types3::{
    fmi3Boolean, fmi3Byte, fmi3FMUState, fmi3Float64, fmi3Instance, fmi3InstanceEnvironment,
    fmi3Int32, fmi3Int64, fmi3IntermediateUpdateCallback, fmi3LogMessageCallback, fmi3Status,
    fmi3String, fmi3ValueReference, from_bool3, status3, to_bool3, FMI3_ERROR, FMI3_FALSE,
    FMI3_VERSION,
};
use super::value_checks::Scalar;
use super::variables::{BaseType, Kind};
use std::ffi::{CStr, CString};
use std::os::raw::{c_char, c_void};
use std::panic::{catch_unwind, AssertUnwindSafe};

/// The model behind the exported FMU (the one of [`super::exports`]).
type Model = crate::model::FinModel;
type Inst = Instance<Model>;

fn guarded<R>(fallback: R, f: impl FnOnce() -> R) -> R {
    catch_unwind(AssertUnwindSafe(f)).unwrap_or(fallback)
}

/// The instance behind `c`, if `c` is non-null and points to a live instance.
///
/// # Safety
/// `c` must be null or a pointer returned by `fmi3InstantiateCoSimulation` not yet freed.
unsafe fn instance<'a>(c: fmi3Instance) -> Option<&'a Inst> {
    // SAFETY: per the host contract, c is null or a live Box<Inst>.
    let inst = unsafe { c.cast::<Inst>().cast_const().as_ref()? };
    inst.is_valid().then_some(inst)
}

/// Runs `f` on the instance, or returns `fmi3Error` for a bad instance or a panic.
fn on_instance(inst: Option<&Inst>, f: impl FnOnce(&Inst) -> fmi2Status) -> fmi3Status {
    status3(guarded(fmi2Status::Error, || match inst {
        Some(inst) => f(inst),
        None => fmi2Status::Error,
    }))
}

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

/// # Safety
/// A non-null `s` must be NUL-terminated.
unsafe fn c_str<'a>(s: fmi3String) -> Option<&'a str> {
    if s.is_null() {
        None
    } else {
        // SAFETY: per the function's contract.
        unsafe { CStr::from_ptr(s) }.to_str().ok()
    }
}

fn error(inst: &Inst, function: &str, why: &str) -> fmi2Status {
    inst.sink().error(&format!("{function}: {why}"));
    fmi2Status::Error
}

/// `file://` URI of a resource directory path (percent-encoding every byte outside the
/// unreserved set and `/`), for the FMI 2.0 form the instance parses.
fn file_uri(path: &[u8]) -> CString {
    let mut s = String::from("file://");
    for &b in path {
        if b.is_ascii_alphanumeric() || b"-._~/".contains(&b) {
            s.push(char::from(b));
        } else {
            s.push_str(&format!("%{b:02X}"));
        }
    }
    // Cannot fail: every byte is ASCII and NUL is percent-encoded.
    CString::new(s).unwrap_or_default()
}

// ---------------------------------------------------------------------------------------
// Section 2.3.1: inquire version, creation, destruction and logging
// ---------------------------------------------------------------------------------------

/// `fmi3GetVersion`: `"3.0"`.
#[no_mangle]
pub extern "C" fn fmi3GetVersion() -> *const c_char {
    guarded(std::ptr::null(), || FMI3_VERSION.as_ptr())
}

/// `fmi3SetDebugLogging`.
#[no_mangle]
pub unsafe extern "C" fn fmi3SetDebugLogging(
    c: fmi3Instance,
    loggingOn: fmi3Boolean,
    nCategories: usize,
    categories: *const fmi3String,
) -> fmi3Status {
    on_instance(unsafe { instance(c) }, |inst| {
        // SAFETY: host contract: `categories` has nCategories entries.
        let Some(cats) = (unsafe { slice(categories, nCategories) }) else {
            return error(inst, "fmi3SetDebugLogging", "categories is a null pointer");
        };
        // SAFETY: host contract: each entry is null or NUL-terminated.
        let names: Vec<Option<&str>> = cats.iter().map(|&s| unsafe { c_str(s) }).collect();
        inst.set_debug_logging(to_bool3(loggingOn), &names)
    })
}

/// Logs `message` through the host's callback before an instance exists.
fn log_without_instance(log: Option<fmi3LogMessageCallback>, env: *mut c_void, message: &CStr) {
    if let Some(log) = log {
        // SAFETY: the host's callback with NUL-terminated strings.
        unsafe {
            log(
                env,
                FMI3_ERROR,
                c"logStatusError".as_ptr(),
                message.as_ptr(),
            )
        };
    }
}

/// `fmi3InstantiateModelExchange`: null (Co-Simulation only).
#[no_mangle]
pub unsafe extern "C" fn fmi3InstantiateModelExchange(
    instanceName: fmi3String,
    instantiationToken: fmi3String,
    resourcePath: fmi3String,
    visible: fmi3Boolean,
    loggingOn: fmi3Boolean,
    instanceEnvironment: fmi3InstanceEnvironment,
    logMessage: Option<fmi3LogMessageCallback>,
) -> fmi3Instance {
    let _ = (
        instanceName,
        instantiationToken,
        resourcePath,
        visible,
        loggingOn,
    );
    guarded(std::ptr::null_mut(), || {
        log_without_instance(
            logMessage,
            instanceEnvironment,
            c"fmi3InstantiateModelExchange: this FMU supports only Co-Simulation",
        );
        std::ptr::null_mut()
    })
}

/// `fmi3InstantiateScheduledExecution`: null (Co-Simulation only).
#[no_mangle]
pub unsafe extern "C" fn fmi3InstantiateScheduledExecution(
    instanceName: fmi3String,
    instantiationToken: fmi3String,
    resourcePath: fmi3String,
    visible: fmi3Boolean,
    loggingOn: fmi3Boolean,
    instanceEnvironment: fmi3InstanceEnvironment,
    logMessage: Option<fmi3LogMessageCallback>,
    clockUpdate: *const c_void,
    lockPreemption: *const c_void,
    unlockPreemption: *const c_void,
) -> fmi3Instance {
    let _ = (
        instanceName,
        instantiationToken,
        resourcePath,
        visible,
        loggingOn,
    );
    let _ = (clockUpdate, lockPreemption, unlockPreemption);
    guarded(std::ptr::null_mut(), || {
        log_without_instance(
            logMessage,
            instanceEnvironment,
            c"fmi3InstantiateScheduledExecution: this FMU supports only Co-Simulation",
        );
        std::ptr::null_mut()
    })
}

/// `fmi3InstantiateCoSimulation`: null if `instanceName` is null or the instantiation
/// token does not match this binary. `eventModeUsed` and `earlyReturnAllowed` are accepted
/// and have no effect (the FMU has no events and never returns early), as are
/// `requiredIntermediateVariables` and `intermediateUpdate` (no intermediate update).
#[no_mangle]
pub unsafe extern "C" fn fmi3InstantiateCoSimulation(
    instanceName: fmi3String,
    instantiationToken: fmi3String,
    resourcePath: fmi3String,
    visible: fmi3Boolean,
    loggingOn: fmi3Boolean,
    eventModeUsed: fmi3Boolean,
    earlyReturnAllowed: fmi3Boolean,
    requiredIntermediateVariables: *const fmi3ValueReference,
    nRequiredIntermediateVariables: usize,
    instanceEnvironment: fmi3InstanceEnvironment,
    logMessage: Option<fmi3LogMessageCallback>,
    intermediateUpdate: Option<fmi3IntermediateUpdateCallback>,
) -> fmi3Instance {
    let _ = (visible, eventModeUsed, earlyReturnAllowed);
    let _ = (
        requiredIntermediateVariables,
        nRequiredIntermediateVariables,
    );
    let _ = intermediateUpdate;
    guarded(std::ptr::null_mut(), || {
        if instanceName.is_null() {
            log_without_instance(
                logMessage,
                instanceEnvironment,
                c"fmi3InstantiateCoSimulation: instanceName is a null pointer",
            );
            return std::ptr::null_mut();
        }
        // SAFETY: host contract: non-null strings are NUL-terminated.
        let (name, token, resources) = unsafe {
            (
                CStr::from_ptr(instanceName),
                c_str(instantiationToken),
                (!resourcePath.is_null())
                    .then(|| file_uri(CStr::from_ptr(resourcePath).to_bytes())),
            )
        };
        match Inst::instantiate(InstantiateArgs {
            instance_name: name,
            fmu_type: 1,
            guid: token,
            resource_location: resources.as_deref(),
            callbacks: Host::Fmi3 {
                environment: instanceEnvironment,
                log: logMessage,
            },
            logging_on: to_bool3(loggingOn),
        }) {
            Ok(inst) => Box::into_raw(inst).cast(),
            Err(_) => std::ptr::null_mut(),
        }
    })
}

/// `fmi3FreeInstance`: null is a no-op.
#[no_mangle]
pub unsafe extern "C" fn fmi3FreeInstance(c: fmi3Instance) {
    guarded((), || {
        // SAFETY: host contract on `c`.
        if unsafe { instance(c) }.is_some() {
            // SAFETY: `c` came from Box::into_raw and is freed once.
            drop(unsafe { Box::from_raw(c.cast::<Inst>()) });
        }
    });
}

// ---------------------------------------------------------------------------------------
// Section 2.3.2–2.3.4: initialization, event mode, termination, reset
// ---------------------------------------------------------------------------------------

/// `fmi3EnterInitializationMode`: the experiment (FMI 2.0's `fmi2SetupExperiment`), then
/// initialization mode.
#[no_mangle]
pub unsafe extern "C" fn fmi3EnterInitializationMode(
    c: fmi3Instance,
    toleranceDefined: fmi3Boolean,
    tolerance: fmi3Float64,
    startTime: fmi3Float64,
    stopTimeDefined: fmi3Boolean,
    stopTime: fmi3Float64,
) -> fmi3Status {
    on_instance(unsafe { instance(c) }, |inst| {
        let status = inst.setup_experiment(
            to_bool3(toleranceDefined).then_some(tolerance),
            startTime,
            to_bool3(stopTimeDefined).then_some(stopTime),
        );
        if status > fmi2Status::Warning {
            return status;
        }
        status.max(inst.enter_initialization_mode())
    })
}

/// `fmi3ExitInitializationMode`: the model is built here.
#[no_mangle]
pub unsafe extern "C" fn fmi3ExitInitializationMode(c: fmi3Instance) -> fmi3Status {
    on_instance(unsafe { instance(c) }, |inst| {
        inst.exit_initialization_mode()
    })
}

/// `fmi3Terminate`.
#[no_mangle]
pub unsafe extern "C" fn fmi3Terminate(c: fmi3Instance) -> fmi3Status {
    on_instance(unsafe { instance(c) }, |inst| inst.terminate())
}

/// `fmi3Reset`.
#[no_mangle]
pub unsafe extern "C" fn fmi3Reset(c: fmi3Instance) -> fmi3Status {
    on_instance(unsafe { instance(c) }, |inst| inst.reset())
}

/// Functions of capabilities the FMU does not declare: `fmi3Error` and a message.
macro_rules! unsupported {
    ($(#[$doc:meta])* $name:ident ( $($arg:ident : $ty:ty),* ) => $why:expr) => {
        $(#[$doc])*
        #[no_mangle]
        pub unsafe extern "C" fn $name(c: fmi3Instance, $($arg: $ty),*) -> fmi3Status {
            $(let _ = $arg;)*
            on_instance(unsafe { instance(c) }, |inst| error(inst, stringify!($name), $why))
        }
    };
}

const NO_EVENT_MODE: &str = "the FMU has no event mode (hasEventMode = false)";
const NO_CLOCKS: &str = "the FMU has no clocks";
const NO_CONFIGURATION: &str = "the FMU has no structural parameters (no configuration mode)";

unsupported!(
    /// `fmi3EnterEventMode`: no event mode.
    fmi3EnterEventMode() => NO_EVENT_MODE
);
unsupported!(
    /// `fmi3EnterStepMode`: only after event mode, which the FMU never enters.
    fmi3EnterStepMode() => NO_EVENT_MODE
);
unsupported!(
    /// `fmi3EvaluateDiscreteStates`: no event mode.
    fmi3EvaluateDiscreteStates() => NO_EVENT_MODE
);
unsupported!(
    /// `fmi3UpdateDiscreteStates`: no event mode.
    fmi3UpdateDiscreteStates(
        discreteStatesNeedUpdate: *mut fmi3Boolean,
        terminateSimulation: *mut fmi3Boolean,
        nominalsOfContinuousStatesChanged: *mut fmi3Boolean,
        valuesOfContinuousStatesChanged: *mut fmi3Boolean,
        nextEventTimeDefined: *mut fmi3Boolean,
        nextEventTime: *mut fmi3Float64
    ) => NO_EVENT_MODE
);
unsupported!(
    /// `fmi3EnterConfigurationMode`: no structural parameters.
    fmi3EnterConfigurationMode() => NO_CONFIGURATION
);
unsupported!(
    /// `fmi3ExitConfigurationMode`: no structural parameters.
    fmi3ExitConfigurationMode() => NO_CONFIGURATION
);
/// `fmi3GetDirectionalDerivative` (FMI 3.0 section 2.3.11): the derivatives of Float64
/// outputs with respect to Float64 inputs at the current state, as
/// `fmi2GetDirectionalDerivative` (scalars: `nSeed` = `nKnowns`, `nSensitivity` =
/// `nUnknowns`).
#[no_mangle]
pub unsafe extern "C" fn fmi3GetDirectionalDerivative(
    c: fmi3Instance,
    unknowns: *const fmi3ValueReference,
    nUnknowns: usize,
    knowns: *const fmi3ValueReference,
    nKnowns: usize,
    seed: *const fmi3Float64,
    nSeed: usize,
    sensitivity: *mut fmi3Float64,
    nSensitivity: usize,
) -> fmi3Status {
    on_instance(unsafe { instance(c) }, |inst| {
        const NAME: &str = "fmi3GetDirectionalDerivative";
        if nSeed != nKnowns || nSensitivity != nUnknowns {
            return error(
                inst,
                NAME,
                &format!(
                    "nSeed = {nSeed} for nKnowns = {nKnowns}, nSensitivity = {nSensitivity} \
                     for nUnknowns = {nUnknowns}: every variable of this FMU is a scalar"
                ),
            );
        }
        // SAFETY: host contract: arrays of the stated lengths.
        let (Some(u), Some(k), Some(s), Some(out)) = (unsafe {
            (
                slice(unknowns, nUnknowns),
                slice(knowns, nKnowns),
                slice(seed, nSeed),
                slice_mut(sensitivity, nSensitivity),
            )
        }) else {
            return error(
                inst,
                NAME,
                "unknowns[], knowns[], seed[] or sensitivity[] is a null pointer",
            );
        };
        inst.get_directional_derivative(u, k, s, out)
    })
}
unsupported!(
    /// `fmi3GetAdjointDerivative`: not provided.
    fmi3GetAdjointDerivative(
        unknowns: *const fmi3ValueReference,
        nUnknowns: usize,
        knowns: *const fmi3ValueReference,
        nKnowns: usize,
        seed: *const fmi3Float64,
        nSeed: usize,
        sensitivity: *mut fmi3Float64,
        nSensitivity: usize
    ) => "providesAdjointDerivatives = false"
);
unsupported!(
    /// `fmi3GetOutputDerivatives`: `maxOutputDerivativeOrder = 0`.
    fmi3GetOutputDerivatives(
        valueReferences: *const fmi3ValueReference,
        nValueReferences: usize,
        orders: *const fmi3Int32,
        values: *mut fmi3Float64,
        nValues: usize
    ) => "maxOutputDerivativeOrder = 0"
);
unsupported!(
    /// `fmi3GetNumberOfVariableDependencies`: dependencies are in the model description
    /// only (`providesPerElementDependencies = false`).
    fmi3GetNumberOfVariableDependencies(
        valueReference: fmi3ValueReference,
        nDependencies: *mut usize
    ) => "providesPerElementDependencies = false: the dependencies are those of the model description's ModelStructure"
);
unsupported!(
    /// `fmi3GetVariableDependencies`: see `fmi3GetNumberOfVariableDependencies`.
    fmi3GetVariableDependencies(
        dependent: fmi3ValueReference,
        elementIndicesOfDependent: *mut usize,
        independents: *mut fmi3ValueReference,
        elementIndicesOfIndependents: *mut usize,
        dependencyKinds: *mut i32,
        nDependencies: usize
    ) => "providesPerElementDependencies = false: the dependencies are those of the model description's ModelStructure"
);

// Clocks (section 2.3.7): there are none.
unsupported!(
    /// `fmi3GetClock`.
    fmi3GetClock(valueReferences: *const fmi3ValueReference, nValueReferences: usize, values: *mut fmi3Boolean) => NO_CLOCKS
);
unsupported!(
    /// `fmi3SetClock`.
    fmi3SetClock(valueReferences: *const fmi3ValueReference, nValueReferences: usize, values: *const fmi3Boolean) => NO_CLOCKS
);
unsupported!(
    /// `fmi3GetIntervalDecimal`.
    fmi3GetIntervalDecimal(valueReferences: *const fmi3ValueReference, nValueReferences: usize, intervals: *mut fmi3Float64, qualifiers: *mut i32) => NO_CLOCKS
);
unsupported!(
    /// `fmi3GetIntervalFraction`.
    fmi3GetIntervalFraction(valueReferences: *const fmi3ValueReference, nValueReferences: usize, counters: *mut u64, resolutions: *mut u64, qualifiers: *mut i32) => NO_CLOCKS
);
unsupported!(
    /// `fmi3GetShiftDecimal`.
    fmi3GetShiftDecimal(valueReferences: *const fmi3ValueReference, nValueReferences: usize, shifts: *mut fmi3Float64) => NO_CLOCKS
);
unsupported!(
    /// `fmi3GetShiftFraction`.
    fmi3GetShiftFraction(valueReferences: *const fmi3ValueReference, nValueReferences: usize, counters: *mut u64, resolutions: *mut u64) => NO_CLOCKS
);
unsupported!(
    /// `fmi3SetIntervalDecimal`.
    fmi3SetIntervalDecimal(valueReferences: *const fmi3ValueReference, nValueReferences: usize, intervals: *const fmi3Float64) => NO_CLOCKS
);
unsupported!(
    /// `fmi3SetIntervalFraction`.
    fmi3SetIntervalFraction(valueReferences: *const fmi3ValueReference, nValueReferences: usize, counters: *const u64, resolutions: *const u64) => NO_CLOCKS
);
unsupported!(
    /// `fmi3SetShiftDecimal`.
    fmi3SetShiftDecimal(valueReferences: *const fmi3ValueReference, nValueReferences: usize, shifts: *const fmi3Float64) => NO_CLOCKS
);
unsupported!(
    /// `fmi3SetShiftFraction`.
    fmi3SetShiftFraction(valueReferences: *const fmi3ValueReference, nValueReferences: usize, counters: *const u64, resolutions: *const u64) => NO_CLOCKS
);

// Model Exchange (section 3.2) and Scheduled Execution (section 5.2) functions: exported
// because hosts resolve every fmi3 function when they load the library; no such instance
// can exist.
const CO_SIMULATION_ONLY: &str = "this FMU supports only Co-Simulation";
unsupported!(
    /// `fmi3EnterContinuousTimeMode` (Model Exchange).
    fmi3EnterContinuousTimeMode() => CO_SIMULATION_ONLY
);
unsupported!(
    /// `fmi3CompletedIntegratorStep` (Model Exchange).
    fmi3CompletedIntegratorStep(noSetFMUStatePriorToCurrentPoint: fmi3Boolean, enterEventMode: *mut fmi3Boolean, terminateSimulation: *mut fmi3Boolean) => CO_SIMULATION_ONLY
);
unsupported!(
    /// `fmi3SetTime` (Model Exchange).
    fmi3SetTime(time: fmi3Float64) => CO_SIMULATION_ONLY
);
unsupported!(
    /// `fmi3SetContinuousStates` (Model Exchange).
    fmi3SetContinuousStates(continuousStates: *const fmi3Float64, nContinuousStates: usize) => CO_SIMULATION_ONLY
);
unsupported!(
    /// `fmi3GetContinuousStateDerivatives` (Model Exchange).
    fmi3GetContinuousStateDerivatives(derivatives: *mut fmi3Float64, nContinuousStates: usize) => CO_SIMULATION_ONLY
);
unsupported!(
    /// `fmi3GetEventIndicators` (Model Exchange).
    fmi3GetEventIndicators(eventIndicators: *mut fmi3Float64, nEventIndicators: usize) => CO_SIMULATION_ONLY
);
unsupported!(
    /// `fmi3GetContinuousStates` (Model Exchange).
    fmi3GetContinuousStates(continuousStates: *mut fmi3Float64, nContinuousStates: usize) => CO_SIMULATION_ONLY
);
unsupported!(
    /// `fmi3GetNominalsOfContinuousStates` (Model Exchange).
    fmi3GetNominalsOfContinuousStates(nominals: *mut fmi3Float64, nContinuousStates: usize) => CO_SIMULATION_ONLY
);
unsupported!(
    /// `fmi3GetNumberOfEventIndicators` (Model Exchange).
    fmi3GetNumberOfEventIndicators(nEventIndicators: *mut usize) => CO_SIMULATION_ONLY
);
unsupported!(
    /// `fmi3GetNumberOfContinuousStates` (Model Exchange).
    fmi3GetNumberOfContinuousStates(nContinuousStates: *mut usize) => CO_SIMULATION_ONLY
);
unsupported!(
    /// `fmi3ActivateModelPartition` (Scheduled Execution).
    fmi3ActivateModelPartition(clockReference: fmi3ValueReference, activationTime: fmi3Float64) => CO_SIMULATION_ONLY
);

// ---------------------------------------------------------------------------------------
// Section 2.3.5: getting and setting variable values
// ---------------------------------------------------------------------------------------

/// Checks `nValues` (scalars only) and, for the integer functions, that every variable is
/// of the function's kind (`Int32`: Integer, `Int64`: Enumeration).
fn check_values(
    inst: &Inst,
    function: &str,
    vrs: &[fmi3ValueReference],
    n_values: usize,
    enumeration: Option<bool>,
) -> Result<(), fmi2Status> {
    if n_values != vrs.len() {
        return Err(error(
            inst,
            function,
            &format!(
                "nValues = {n_values} but nValueReferences = {}: every variable of this FMU \
                 is a scalar",
                vrs.len()
            ),
        ));
    }
    if let Some(want) = enumeration {
        for &vr in vrs {
            if let Some(v) = <Model as CoSimModel>::info().variable(vr) {
                let is_enum = matches!(v.kind, Kind::Enumeration(_));
                if is_enum != want {
                    let (kind, other) = if is_enum {
                        ("an Enumeration", "fmi3GetInt64/fmi3SetInt64")
                    } else {
                        ("not an Enumeration", "fmi3GetInt32/fmi3SetInt32")
                    };
                    return Err(error(
                        inst,
                        function,
                        &format!("value reference {vr} ({}) is {kind}: use {other}", v.name),
                    ));
                }
            }
        }
    }
    Ok(())
}

#[allow(clippy::too_many_arguments)]
fn get_scalars<T>(
    c: fmi3Instance,
    function: &str,
    call: Call,
    base: BaseType,
    enumeration: Option<bool>,
    vr: *const fmi3ValueReference,
    nvr: usize,
    value: *mut T,
    n_values: usize,
    convert: impl Fn(Scalar) -> T,
) -> fmi3Status {
    on_instance(unsafe { instance(c) }, |inst| {
        // SAFETY: host contract: arrays of nvr / nValues elements.
        let (Some(vrs), Some(out)) = (unsafe { (slice(vr, nvr), slice_mut(value, n_values)) })
        else {
            return error(
                inst,
                function,
                "valueReferences[] or values[] is a null pointer",
            );
        };
        if let Err(s) = check_values(inst, function, vrs, n_values, enumeration) {
            return s;
        }
        inst.get_scalars(call, base, vrs, |i, v| out[i] = convert(v))
    })
}

#[allow(clippy::too_many_arguments)]
fn set_scalars<T: Copy>(
    c: fmi3Instance,
    function: &str,
    call: Call,
    base: BaseType,
    enumeration: Option<bool>,
    vr: *const fmi3ValueReference,
    nvr: usize,
    value: *const T,
    n_values: usize,
    convert: impl Fn(T) -> Option<Scalar>,
) -> fmi3Status {
    on_instance(unsafe { instance(c) }, |inst| {
        // SAFETY: host contract: arrays of nvr / nValues elements.
        let (Some(vrs), Some(vals)) = (unsafe { (slice(vr, nvr), slice(value, n_values)) }) else {
            return error(
                inst,
                function,
                "valueReferences[] or values[] is a null pointer",
            );
        };
        if let Err(s) = check_values(inst, function, vrs, n_values, enumeration) {
            return s;
        }
        let mut converted = Vec::with_capacity(vals.len());
        for (i, &v) in vals.iter().enumerate() {
            match convert(v) {
                Some(s) => converted.push(s),
                None => {
                    return error(
                        inst,
                        function,
                        &format!(
                            "the value for value reference {} is outside the 32-bit range \
                             of the model's enumerations",
                            vrs[i]
                        ),
                    )
                }
            }
        }
        inst.set_scalars(call, base, vrs, |i| converted[i])
    })
}

/// `fmi3GetFloat64`.
#[no_mangle]
pub unsafe extern "C" fn fmi3GetFloat64(
    c: fmi3Instance,
    valueReferences: *const fmi3ValueReference,
    nValueReferences: usize,
    values: *mut fmi3Float64,
    nValues: usize,
) -> fmi3Status {
    get_scalars(
        c,
        "fmi3GetFloat64",
        Call::GetReal,
        BaseType::Real,
        None,
        valueReferences,
        nValueReferences,
        values,
        nValues,
        |s| match s {
            Scalar::Real(x) => x,
            _ => f64::NAN,
        },
    )
}

/// `fmi3SetFloat64`.
#[no_mangle]
pub unsafe extern "C" fn fmi3SetFloat64(
    c: fmi3Instance,
    valueReferences: *const fmi3ValueReference,
    nValueReferences: usize,
    values: *const fmi3Float64,
    nValues: usize,
) -> fmi3Status {
    set_scalars(
        c,
        "fmi3SetFloat64",
        Call::SetReal,
        BaseType::Real,
        None,
        valueReferences,
        nValueReferences,
        values,
        nValues,
        |x| Some(Scalar::Real(x)),
    )
}

/// `fmi3GetInt32` (Integer variables).
#[no_mangle]
pub unsafe extern "C" fn fmi3GetInt32(
    c: fmi3Instance,
    valueReferences: *const fmi3ValueReference,
    nValueReferences: usize,
    values: *mut fmi3Int32,
    nValues: usize,
) -> fmi3Status {
    get_scalars(
        c,
        "fmi3GetInt32",
        Call::GetInteger,
        BaseType::Integer,
        Some(false),
        valueReferences,
        nValueReferences,
        values,
        nValues,
        |s| match s {
            Scalar::Integer(i) => i,
            _ => 0,
        },
    )
}

/// `fmi3SetInt32` (Integer variables).
#[no_mangle]
pub unsafe extern "C" fn fmi3SetInt32(
    c: fmi3Instance,
    valueReferences: *const fmi3ValueReference,
    nValueReferences: usize,
    values: *const fmi3Int32,
    nValues: usize,
) -> fmi3Status {
    set_scalars(
        c,
        "fmi3SetInt32",
        Call::SetInteger,
        BaseType::Integer,
        Some(false),
        valueReferences,
        nValueReferences,
        values,
        nValues,
        |i| Some(Scalar::Integer(i)),
    )
}

/// `fmi3GetInt64` (Enumeration variables).
#[no_mangle]
pub unsafe extern "C" fn fmi3GetInt64(
    c: fmi3Instance,
    valueReferences: *const fmi3ValueReference,
    nValueReferences: usize,
    values: *mut fmi3Int64,
    nValues: usize,
) -> fmi3Status {
    get_scalars(
        c,
        "fmi3GetInt64",
        Call::GetInteger,
        BaseType::Integer,
        Some(true),
        valueReferences,
        nValueReferences,
        values,
        nValues,
        |s| match s {
            Scalar::Integer(i) => i64::from(i),
            _ => 0,
        },
    )
}

/// `fmi3SetInt64` (Enumeration variables).
#[no_mangle]
pub unsafe extern "C" fn fmi3SetInt64(
    c: fmi3Instance,
    valueReferences: *const fmi3ValueReference,
    nValueReferences: usize,
    values: *const fmi3Int64,
    nValues: usize,
) -> fmi3Status {
    set_scalars(
        c,
        "fmi3SetInt64",
        Call::SetInteger,
        BaseType::Integer,
        Some(true),
        valueReferences,
        nValueReferences,
        values,
        nValues,
        |i| i32::try_from(i).ok().map(Scalar::Integer),
    )
}

/// `fmi3GetBoolean`.
#[no_mangle]
pub unsafe extern "C" fn fmi3GetBoolean(
    c: fmi3Instance,
    valueReferences: *const fmi3ValueReference,
    nValueReferences: usize,
    values: *mut fmi3Boolean,
    nValues: usize,
) -> fmi3Status {
    get_scalars(
        c,
        "fmi3GetBoolean",
        Call::GetBoolean,
        BaseType::Boolean,
        None,
        valueReferences,
        nValueReferences,
        values,
        nValues,
        |s| match s {
            Scalar::Boolean(b) => from_bool3(b),
            _ => FMI3_FALSE,
        },
    )
}

/// `fmi3SetBoolean`.
#[no_mangle]
pub unsafe extern "C" fn fmi3SetBoolean(
    c: fmi3Instance,
    valueReferences: *const fmi3ValueReference,
    nValueReferences: usize,
    values: *const fmi3Boolean,
    nValues: usize,
) -> fmi3Status {
    set_scalars(
        c,
        "fmi3SetBoolean",
        Call::SetBoolean,
        BaseType::Boolean,
        None,
        valueReferences,
        nValueReferences,
        values,
        nValues,
        |b| Some(Scalar::Boolean(to_bool3(b))),
    )
}

/// `fmi3GetString`: the strings stay valid until the next `fmi3GetString` on the instance.
#[no_mangle]
pub unsafe extern "C" fn fmi3GetString(
    c: fmi3Instance,
    valueReferences: *const fmi3ValueReference,
    nValueReferences: usize,
    values: *mut fmi3String,
    nValues: usize,
) -> fmi3Status {
    on_instance(unsafe { instance(c) }, |inst| {
        // SAFETY: host contract: arrays of nValueReferences / nValues elements.
        let (Some(vrs), Some(out)) = (unsafe {
            (
                slice(valueReferences, nValueReferences),
                slice_mut(values, nValues),
            )
        }) else {
            return error(
                inst,
                "fmi3GetString",
                "valueReferences[] or values[] is a null pointer",
            );
        };
        if let Err(s) = check_values(inst, "fmi3GetString", vrs, nValues, None) {
            return s;
        }
        inst.get_strings(vrs, |i, p| out[i] = p)
    })
}

/// `fmi3SetString`.
#[no_mangle]
pub unsafe extern "C" fn fmi3SetString(
    c: fmi3Instance,
    valueReferences: *const fmi3ValueReference,
    nValueReferences: usize,
    values: *const fmi3String,
    nValues: usize,
) -> fmi3Status {
    on_instance(unsafe { instance(c) }, |inst| {
        // SAFETY: host contract: arrays of nValueReferences / nValues elements.
        let (Some(vrs), Some(vals)) = (unsafe {
            (
                slice(valueReferences, nValueReferences),
                slice(values, nValues),
            )
        }) else {
            return error(
                inst,
                "fmi3SetString",
                "valueReferences[] or values[] is a null pointer",
            );
        };
        if let Err(s) = check_values(inst, "fmi3SetString", vrs, nValues, None) {
            return s;
        }
        // SAFETY: host contract: each entry is null or NUL-terminated.
        let strings: Vec<Option<&str>> = vals.iter().map(|&s| unsafe { c_str(s) }).collect();
        inst.set_strings(vrs, &strings)
    })
}

/// The getters and setters of types the model has no variables of.
macro_rules! no_variables {
    ($($get:ident, $set:ident, $t:ty, $name:literal;)*) => {$(
        unsupported!(
            #[doc = concat!("`", stringify!($get), "`: the FMU has no ", $name, " variables.")]
            $get(valueReferences: *const fmi3ValueReference, nValueReferences: usize, values: *mut $t, nValues: usize)
                => concat!("the FMU has no ", $name, " variables")
        );
        unsupported!(
            #[doc = concat!("`", stringify!($set), "`: the FMU has no ", $name, " variables.")]
            $set(valueReferences: *const fmi3ValueReference, nValueReferences: usize, values: *const $t, nValues: usize)
                => concat!("the FMU has no ", $name, " variables")
        );
    )*};
}

no_variables! {
    fmi3GetFloat32, fmi3SetFloat32, f32, "Float32";
    fmi3GetInt8, fmi3SetInt8, i8, "Int8";
    fmi3GetUInt8, fmi3SetUInt8, u8, "UInt8";
    fmi3GetInt16, fmi3SetInt16, i16, "Int16";
    fmi3GetUInt16, fmi3SetUInt16, u16, "UInt16";
    fmi3GetUInt32, fmi3SetUInt32, u32, "UInt32";
    fmi3GetUInt64, fmi3SetUInt64, u64, "UInt64";
}

unsupported!(
    /// `fmi3GetBinary`: the FMU has no Binary variables.
    fmi3GetBinary(valueReferences: *const fmi3ValueReference, nValueReferences: usize, valueSizes: *mut usize, values: *mut *const fmi3Byte, nValues: usize)
        => "the FMU has no Binary variables"
);
unsupported!(
    /// `fmi3SetBinary`: the FMU has no Binary variables.
    fmi3SetBinary(valueReferences: *const fmi3ValueReference, nValueReferences: usize, valueSizes: *const usize, values: *const *const fmi3Byte, nValues: usize)
        => "the FMU has no Binary variables"
);

// ---------------------------------------------------------------------------------------
// Section 2.3.6: getting and setting the complete FMU state
// ---------------------------------------------------------------------------------------

/// `fmi3GetFMUState`.
#[no_mangle]
pub unsafe extern "C" fn fmi3GetFMUState(
    c: fmi3Instance,
    FMUState: *mut fmi3FMUState,
) -> fmi3Status {
    on_instance(unsafe { instance(c) }, |inst| {
        // SAFETY: host contract: FMUState is null or points to an fmi3FMUState.
        match unsafe { FMUState.as_mut() } {
            // SAFETY: host contract: *FMUState is null or a live state of this FMU.
            Some(state) => unsafe { inst.get_fmu_state(state) },
            None => error(inst, "fmi3GetFMUState", "FMUState is a null pointer"),
        }
    })
}

/// `fmi3SetFMUState`.
#[no_mangle]
pub unsafe extern "C" fn fmi3SetFMUState(c: fmi3Instance, FMUState: fmi3FMUState) -> fmi3Status {
    // SAFETY: host contract: FMUState is null or a live state of this FMU.
    on_instance(unsafe { instance(c) }, |inst| unsafe {
        inst.set_fmu_state(FMUState)
    })
}

/// `fmi3FreeFMUState`.
#[no_mangle]
pub unsafe extern "C" fn fmi3FreeFMUState(
    c: fmi3Instance,
    FMUState: *mut fmi3FMUState,
) -> fmi3Status {
    on_instance(unsafe { instance(c) }, |inst| {
        // SAFETY: host contract: FMUState is null or points to an fmi3FMUState.
        match unsafe { FMUState.as_mut() } {
            // SAFETY: host contract: *FMUState is null or a live state of this FMU.
            Some(state) => unsafe { inst.free_fmu_state(state) },
            None => error(inst, "fmi3FreeFMUState", "FMUState is a null pointer"),
        }
    })
}

/// `fmi3SerializedFMUStateSize`.
#[no_mangle]
pub unsafe extern "C" fn fmi3SerializedFMUStateSize(
    c: fmi3Instance,
    FMUState: fmi3FMUState,
    size: *mut usize,
) -> fmi3Status {
    on_instance(unsafe { instance(c) }, |inst| {
        // SAFETY: host contract: size is null or writable.
        match unsafe { size.as_mut() } {
            // SAFETY: host contract: FMUState is null or a live state of this FMU.
            Some(size) => unsafe { inst.serialized_size(FMUState, size) },
            None => error(inst, "fmi3SerializedFMUStateSize", "size is a null pointer"),
        }
    })
}

/// `fmi3SerializeFMUState`.
#[no_mangle]
pub unsafe extern "C" fn fmi3SerializeFMUState(
    c: fmi3Instance,
    FMUState: fmi3FMUState,
    serializedState: *mut fmi3Byte,
    size: usize,
) -> fmi3Status {
    on_instance(unsafe { instance(c) }, |inst| {
        // SAFETY: host contract: serializedState has `size` writable bytes.
        match unsafe { slice_mut(serializedState, size) } {
            // SAFETY: host contract: FMUState is null or a live state of this FMU.
            Some(out) => unsafe { inst.serialize(FMUState, out) },
            None => error(
                inst,
                "fmi3SerializeFMUState",
                "serializedState is a null pointer",
            ),
        }
    })
}

/// `fmi3DeserializeFMUState`.
#[no_mangle]
pub unsafe extern "C" fn fmi3DeserializeFMUState(
    c: fmi3Instance,
    serializedState: *const fmi3Byte,
    size: usize,
    FMUState: *mut fmi3FMUState,
) -> fmi3Status {
    on_instance(unsafe { instance(c) }, |inst| {
        // SAFETY: host contract: serializedState has `size` bytes; FMUState is writable.
        let (bytes, state) = unsafe { (slice(serializedState, size), FMUState.as_mut()) };
        match (bytes, state) {
            // SAFETY: host contract: *FMUState is null or a live state of this FMU.
            (Some(bytes), Some(state)) => unsafe { inst.deserialize(bytes, state) },
            _ => error(
                inst,
                "fmi3DeserializeFMUState",
                "serializedState or FMUState is a null pointer",
            ),
        }
    })
}

// ---------------------------------------------------------------------------------------
// Section 4.2.1: Co-Simulation step
// ---------------------------------------------------------------------------------------

/// `fmi3DoStep` (FMI 3.0 section 4.2.1). The FMU never requests event handling, never
/// terminates the simulation and never returns early; `lastSuccessfulTime` is
/// `currentCommunicationPoint + communicationStepSize` after a successful step and the
/// start of the step after a failed one (which is not committed). The output arguments may
/// be null.
#[no_mangle]
pub unsafe extern "C" fn fmi3DoStep(
    c: fmi3Instance,
    currentCommunicationPoint: fmi3Float64,
    communicationStepSize: fmi3Float64,
    noSetFMUStatePriorToCurrentPoint: fmi3Boolean,
    eventHandlingNeeded: *mut fmi3Boolean,
    terminateSimulation: *mut fmi3Boolean,
    earlyReturn: *mut fmi3Boolean,
    lastSuccessfulTime: *mut fmi3Float64,
) -> fmi3Status {
    let _ = noSetFMUStatePriorToCurrentPoint;
    on_instance(unsafe { instance(c) }, |inst| {
        let status = inst.do_step(currentCommunicationPoint, communicationStepSize);
        let last = match status {
            fmi2Status::OK | fmi2Status::Warning => {
                currentCommunicationPoint + communicationStepSize
            }
            fmi2Status::Discard => {
                let mut t = currentCommunicationPoint;
                inst.get_real_status(Some(Fmi2StatusKind::LastSuccessfulTime), &mut t);
                t
            }
            _ => currentCommunicationPoint,
        };
        // SAFETY: host contract: each output pointer is null or writable.
        unsafe {
            for flag in [eventHandlingNeeded, terminateSimulation, earlyReturn] {
                if let Some(f) = flag.as_mut() {
                    *f = FMI3_FALSE;
                }
            }
            if let Some(t) = lastSuccessfulTime.as_mut() {
                *t = last;
            }
        }
        status
    })
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn resource_paths_become_file_uris() {
        assert_eq!(
            file_uri(b"/tmp/fmu x/resources/").to_str().unwrap(),
            "file:///tmp/fmu%20x/resources/"
        );
        let parsed = super::super::resource::parse_resource_location(
            file_uri(b"/tmp/a%b/").to_str().unwrap(),
        )
        .unwrap();
        assert_eq!(parsed, std::path::PathBuf::from("/tmp/a%b"));
    }
}
