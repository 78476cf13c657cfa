//! One FMU instance: the Co-Simulation state machine, the checks of every call against the
//! variable table, logging through the host's callback, and FMU-state snapshots.
//!
//! This module is safe Rust over a generic [`CoSimModel`]; [`super::exports`] converts the C
//! arguments and calls it. FMI 2.0 references: section 4.2.4 "State Machine of Calling
//! Sequence from Master to Slave" (the states and the table of which function may be called
//! in which state), section 2.1.5 (instantiation and logging), section 2.1.7 (getting and
//! setting variable values), section 2.1.8 (FMU state), section 4.2.2 (`fmi2DoStep`),
//! section 4.2.3 (status information).
//!
//! # Policy
//!
//! * A call not allowed in the current state returns `fmi2Error` and logs a message naming
//!   the function and the state; the state does not change (nothing was done).
//! * A call with bad arguments (unknown value reference, wrong type, value out of bounds,
//!   non-contiguous communication point, ...) returns `fmi2Error` and changes nothing.
//! * A value the model rejects in `fmi2Set*` returns `fmi2Error` or `fmi2Discard` (the
//!   model's [`Severity`]) and changes nothing: earlier elements of the same call are undone.
//! * A failed `fmi2DoStep` is never committed: `fmi2Discard` enters *stepFailed* (restore a
//!   saved state with `fmi2SetFMUstate` to retry, or terminate), `fmi2Error` enters *error*.
//!   `fmi2LastSuccessfulTime` stays at the start of the failed step.
//! * A failure in `fmi2EnterInitializationMode`/`fmi2ExitInitializationMode` enters *error*.
//! * A panic inside the model is caught, logged, and puts the instance into *error*
//!   (`fmi2Reset` recovers). No failure affects another instance, so `fmi2Fatal` is never
//!   returned.
//! * Messages of category `logStatusError`, `logStatusDiscard` and `logStatusWarning` reach
//!   the host even when the instance was created with `loggingOn = fmi2False` (they are not
//!   debug messages); `fmi2SetDebugLogging` can switch any category off.
//! * The instance is guarded by a mutex taken with `try_lock`: two threads calling into the
//!   same instance at once, or a logger callback that re-enters it, get `fmi2Error` instead
//!   of undefined behaviour or a deadlock. Different instances never share anything.

use super::calling_sequence::{allowed_list, Call, Phase};
use super::logging::{Host, Sink, ALL_CATEGORIES, STATUS_CATEGORIES};
use super::model_api::{CoSimModel, Experiment, LogCategory, ModelError, Severity};
use super::state::{self, Reader, StateFormatError, Writer};
use super::types::{fmi2FMUstate, fmi2Status, Fmi2StatusKind};
use super::value_checks::{check_value, lookup, model_get, model_set, settable, Scalar};
use super::variables::ValueReference;
use super::variables::{BaseType, Causality};
use std::ffi::{CStr, CString};
use std::panic::{catch_unwind, AssertUnwindSafe};
use std::path::PathBuf;
use std::sync::atomic::{AtomicU8, Ordering};
use std::sync::{Mutex, TryLockError};

/// Marks a live [`Instance`] (checked on every call, to catch a stale or foreign pointer).
const INSTANCE_MAGIC: u64 = u64::from_le_bytes(*b"AFINinst");
/// Marks a live [`Snapshot`].
const SNAPSHOT_MAGIC: u64 = u64::from_le_bytes(*b"AFINsnap");

/// The FMI bookkeeping of an instance, saved and restored with the model in FMU states.
#[derive(Clone, Copy, Debug, PartialEq)]
struct Glue {
    phase: Phase,
    /// The communication time: where the next `fmi2DoStep` must start.
    time: f64,
    experiment: Experiment,
    last_successful_time: f64,
    last_step_status: fmi2Status,
}

impl Glue {
    fn fresh() -> Self {
        Self {
            phase: Phase::Instantiated,
            time: 0.0,
            experiment: Experiment::default(),
            last_successful_time: 0.0,
            last_step_status: fmi2Status::OK,
        }
    }

    fn write(&self, w: &mut Writer<'_>) {
        w.u8(self.phase as u8);
        w.f64(self.time);
        w.f64(self.experiment.start_time);
        w.opt_f64(self.experiment.stop_time);
        w.opt_f64(self.experiment.tolerance);
        w.f64(self.last_successful_time);
        w.u8(self.last_step_status as u8);
    }

    fn read(r: &mut Reader<'_>) -> Result<Self, StateFormatError> {
        let phase = Phase::from_u8(r.u8("phase")?)
            .ok_or(StateFormatError::InvalidValue { field: "phase" })?;
        let time = r.f64("time")?;
        let start_time = r.f64("start time")?;
        let stop_time = r.opt_f64("stop time")?;
        let tolerance = r.opt_f64("tolerance")?;
        let last_successful_time = r.f64("last successful time")?;
        let last_step_status = match r.u8("last step status")? {
            0 => fmi2Status::OK,
            1 => fmi2Status::Warning,
            2 => fmi2Status::Discard,
            3 => fmi2Status::Error,
            _ => {
                return Err(StateFormatError::InvalidValue {
                    field: "last step status",
                })
            }
        };
        Ok(Self {
            phase,
            time,
            experiment: Experiment {
                start_time,
                stop_time,
                tolerance,
            },
            last_successful_time,
            last_step_status,
        })
    }
}

/// The mutable part of an instance, behind its mutex.
struct Inner<M> {
    model: M,
    glue: Glue,
    /// Copy of the model before the current step, for models whose step is not
    /// transactional (kept between steps so `clone_from` can reuse its allocations).
    backup: Option<M>,
    /// The strings returned by the last `fmi2GetString`.
    strings: Vec<CString>,
    /// Old values of a multi-value `fmi2Set*` call in progress (capacity kept).
    undo: Vec<(ValueReference, Scalar)>,
}

/// A copy of an instance's state (`fmi2FMUstate`).
pub struct Snapshot<M> {
    magic: u64,
    glue: Glue,
    model: M,
    /// The serialised form, computed by `fmi2SerializedFMUstateSize` and reused by
    /// `fmi2SerializeFMUstate`.
    serialized: Option<Vec<u8>>,
}

/// One FMU instance (what `fmi2Component` points to).
pub struct Instance<M: CoSimModel> {
    magic: u64,
    name: CString,
    callbacks: Host,
    log_mask: AtomicU8,
    model_hash: u128,
    resource_dir: Option<PathBuf>,
    inner: Mutex<Inner<M>>,
}

/// Why `fmi2Instantiate` refused.
#[derive(Clone, Debug, PartialEq, Eq)]
pub enum InstantiateError {
    /// Model Exchange (or an undefined `fmi2Type`) was requested.
    NotCoSimulation(i32),
    /// The GUID did not match.
    GuidMismatch {
        /// What the host passed.
        given: String,
    },
}

/// What `fmi2Instantiate` received, converted to Rust.
pub struct InstantiateArgs<'a> {
    /// `instanceName`.
    pub instance_name: &'a CStr,
    /// `fmuType` as passed.
    pub fmu_type: i32,
    /// `fmuGUID` (`None` if null or not UTF-8).
    pub guid: Option<&'a str>,
    /// `fmuResourceLocation` (`None` if null).
    pub resource_location: Option<&'a CStr>,
    /// The host's callbacks (copied).
    pub callbacks: Host,
    /// `loggingOn`.
    pub logging_on: bool,
}

fn finite_or(x: f64, what: &str) -> Result<f64, String> {
    if x.is_finite() {
        Ok(x)
    } else {
        Err(format!("{what} = {x} is not finite"))
    }
}

/// Relative tolerance of the communication-point check.
const TIME_TOLERANCE: f64 = 1e-12;

fn same_time(a: f64, b: f64) -> bool {
    (a - b).abs() <= TIME_TOLERANCE * a.abs().max(b.abs()).max(1.0)
}

fn panic_text(payload: &(dyn std::any::Any + Send)) -> &str {
    if let Some(s) = payload.downcast_ref::<&str>() {
        s
    } else if let Some(s) = payload.downcast_ref::<String>() {
        s
    } else {
        "unknown panic payload"
    }
}

impl<M: CoSimModel> Instance<M> {
    /// `fmi2Instantiate`: checks the interface type and the GUID, parses the resource
    /// location (a warning only if it cannot be parsed: the model needs no resources), and
    /// creates an instance with every variable at its start value.
    pub fn instantiate(args: InstantiateArgs<'_>) -> Result<Box<Self>, InstantiateError> {
        let mask = if args.logging_on {
            ALL_CATEGORIES
        } else {
            STATUS_CATEGORIES
        };
        let sink = Sink::new(args.instance_name, &args.callbacks, mask);
        let model_hash = super::model_description::guid_hash(M::info());
        let expected = super::model_description::guid_from_hash(model_hash);
        if args.fmu_type != 1 {
            sink.error(&format!(
                "fmi2Instantiate: fmuType = {} requested, but {} supports only Co-Simulation \
                 (fmi2CoSimulation = 1)",
                args.fmu_type,
                M::info().model_identifier
            ));
            return Err(InstantiateError::NotCoSimulation(args.fmu_type));
        }
        match args.guid {
            Some(g) if g == expected => {}
            other => {
                let given = other.unwrap_or("(null or not UTF-8)").to_string();
                sink.error(&format!(
                    "fmi2Instantiate: GUID mismatch: the host passed {given}, this binary \
                     implements {expected}; the modelDescription.xml does not belong to this \
                     binary"
                ));
                return Err(InstantiateError::GuidMismatch { given });
            }
        }
        let resource_dir = match args.resource_location.map(CStr::to_str) {
            None => None,
            Some(Ok(uri)) => match super::resource::parse_resource_location(uri) {
                Ok(p) => Some(p),
                Err(e) => {
                    sink.warning(&format!(
                        "fmi2Instantiate: fmuResourceLocation '{uri}' not understood ({e}); \
                         ignored, as this model needs no resources"
                    ));
                    None
                }
            },
            Some(Err(_)) => {
                sink.warning(
                    "fmi2Instantiate: fmuResourceLocation is not UTF-8; ignored, as this \
                     model needs no resources",
                );
                None
            }
        };
        sink.trace(|| {
            format!(
                "fmi2Instantiate: instance created (resources: {})",
                resource_dir
                    .as_ref()
                    .map_or("none".to_string(), |p| p.display().to_string())
            )
        });
        Ok(Box::new(Self {
            magic: INSTANCE_MAGIC,
            name: args.instance_name.to_owned(),
            callbacks: args.callbacks,
            log_mask: AtomicU8::new(mask),
            model_hash,
            resource_dir,
            inner: Mutex::new(Inner {
                model: M::new(),
                glue: Glue::fresh(),
                backup: None,
                strings: Vec::new(),
                undo: Vec::new(),
            }),
        }))
    }

    /// Whether this looks like a live instance (the magic number is intact).
    pub fn is_valid(&self) -> bool {
        self.magic == INSTANCE_MAGIC
    }

    /// The unpacked resources directory, if the host gave one that could be parsed.
    pub fn resource_dir(&self) -> Option<&std::path::Path> {
        self.resource_dir.as_deref()
    }

    /// The logger of this instance.
    pub fn sink(&self) -> Sink<'_> {
        Sink::new(
            &self.name,
            &self.callbacks,
            self.log_mask.load(Ordering::Relaxed),
        )
    }

    /// Runs `f` under the instance's lock after checking that `call` is allowed in the
    /// current state; catches panics.
    fn call(
        &self,
        call: Call,
        f: impl FnOnce(&mut Inner<M>, &mut Sink<'_>) -> fmi2Status,
    ) -> fmi2Status {
        let mut sink = self.sink();
        let mut guard = match self.inner.try_lock() {
            Ok(g) => g,
            Err(TryLockError::WouldBlock) => {
                sink.error(&format!(
                    "{}: called while another call on this instance is in progress \
                     (concurrent or re-entrant use of one instance is not allowed)",
                    call.name()
                ));
                return fmi2Status::Error;
            }
            Err(TryLockError::Poisoned(p)) => {
                self.inner.clear_poison();
                let mut g = p.into_inner();
                g.glue.phase = Phase::Error;
                g
            }
        };
        let phase = guard.glue.phase;
        if !call.allowed_in(phase) {
            sink.error(&format!(
                "{}: illegal call sequence: not allowed in state {} (allowed in: {})",
                call.name(),
                phase.name(),
                allowed_list(call.allowed())
            ));
            return fmi2Status::Error;
        }
        let inner: &mut Inner<M> = &mut guard;
        match catch_unwind(AssertUnwindSafe(|| f(inner, &mut sink))) {
            Ok(status) => status,
            Err(payload) => {
                guard.glue.phase = Phase::Error;
                sink.error(&format!(
                    "{}: internal error (panic: {}); the instance is now in state error: \
                     call fmi2Reset or fmi2FreeInstance",
                    call.name(),
                    panic_text(payload.as_ref())
                ));
                fmi2Status::Error
            }
        }
    }

    /// `fmi2SetDebugLogging`. `categories` holds the names (`None` for a null or non-UTF-8
    /// entry).
    pub fn set_debug_logging(&self, logging_on: bool, categories: &[Option<&str>]) -> fmi2Status {
        self.call(Call::SetDebugLogging, |_, sink| {
            let mut bits = 0u8;
            for c in categories {
                match c.and_then(LogCategory::from_name) {
                    Some(cat) => bits |= cat.bit(),
                    None => {
                        let known: Vec<&str> = LogCategory::ALL.iter().map(|c| c.name()).collect();
                        sink.error(&format!(
                            "fmi2SetDebugLogging: unknown log category '{}' (known: {})",
                            c.unwrap_or("(null)"),
                            known.join(", ")
                        ));
                        return fmi2Status::Error;
                    }
                }
            }
            let old = self.log_mask.load(Ordering::Relaxed);
            let new = match (logging_on, categories.is_empty()) {
                (true, true) => ALL_CATEGORIES,
                (true, false) => bits,
                (false, true) => 0,
                (false, false) => old & !bits,
            };
            self.log_mask.store(new, Ordering::Relaxed);
            fmi2Status::OK
        })
    }

    /// `fmi2SetupExperiment`.
    pub fn setup_experiment(
        &self,
        tolerance: Option<f64>,
        start_time: f64,
        stop_time: Option<f64>,
    ) -> fmi2Status {
        self.call(Call::SetupExperiment, |inner, sink| {
            let checked = (|| {
                let start = finite_or(start_time, "startTime")?;
                let stop = stop_time.map(|s| finite_or(s, "stopTime")).transpose()?;
                let tol = tolerance.map(|s| finite_or(s, "tolerance")).transpose()?;
                if let Some(s) = stop {
                    if s < start {
                        return Err(format!("stopTime = {s} is before startTime = {start}"));
                    }
                }
                Ok((start, stop, tol))
            })();
            match checked {
                Ok((start, stop, tol)) => {
                    inner.glue.experiment = Experiment {
                        start_time: start,
                        stop_time: stop,
                        tolerance: tol,
                    };
                    inner.glue.time = start;
                    inner.glue.last_successful_time = start;
                    sink.trace(|| {
                        format!("fmi2SetupExperiment: startTime = {start}, stopTime = {stop:?}")
                    });
                    fmi2Status::OK
                }
                Err(msg) => {
                    sink.error(&format!("fmi2SetupExperiment: {msg}"));
                    fmi2Status::Error
                }
            }
        })
    }

    /// `fmi2EnterInitializationMode`.
    pub fn enter_initialization_mode(&self) -> fmi2Status {
        self.call(Call::EnterInitializationMode, |inner, sink| {
            let experiment = inner.glue.experiment;
            match inner.model.enter_initialization(&experiment) {
                Ok(()) => {
                    inner.glue.phase = Phase::InitializationMode;
                    fmi2Status::OK
                }
                Err(e) => {
                    inner.glue.phase = Phase::Error;
                    sink.model_error(Call::EnterInitializationMode, &ModelError::error(e.message))
                }
            }
        })
    }

    /// `fmi2ExitInitializationMode`: the model is built here.
    pub fn exit_initialization_mode(&self) -> fmi2Status {
        self.call(Call::ExitInitializationMode, |inner, sink| {
            match inner.model.exit_initialization(sink) {
                Ok(()) => {
                    inner.glue.phase = Phase::StepComplete;
                    fmi2Status::OK
                }
                Err(e) => {
                    inner.glue.phase = Phase::Error;
                    sink.model_error(Call::ExitInitializationMode, &ModelError::error(e.message))
                }
            }
        })
    }

    /// `fmi2Terminate`.
    pub fn terminate(&self) -> fmi2Status {
        self.call(Call::Terminate, |inner, _| {
            inner.glue.phase = Phase::Terminated;
            fmi2Status::OK
        })
    }

    /// `fmi2Reset`: back to the state right after `fmi2Instantiate` (start values); the
    /// logging settings are kept.
    pub fn reset(&self) -> fmi2Status {
        self.call(Call::Reset, |inner, _| {
            inner.model = M::new();
            inner.glue = Glue::fresh();
            inner.backup = None;
            inner.strings.clear();
            fmi2Status::OK
        })
    }

    /// `fmi2GetReal`/`fmi2GetInteger`/`fmi2GetBoolean`: checks every value reference first,
    /// then reads; `store(i, value)` writes the i-th result.
    pub fn get_scalars(
        &self,
        call: Call,
        base: BaseType,
        vrs: &[ValueReference],
        mut store: impl FnMut(usize, Scalar),
    ) -> fmi2Status {
        self.call(call, |inner, sink| {
            for &vr in vrs {
                if let Err(msg) = lookup(M::info(), call, base, vr) {
                    sink.error(&msg);
                    return fmi2Status::Error;
                }
            }
            for (i, &vr) in vrs.iter().enumerate() {
                match model_get(&mut inner.model, base, vr) {
                    Ok(v) => store(i, v),
                    Err(e) => return sink.model_error(call, &e),
                }
            }
            fmi2Status::OK
        })
    }

    /// `fmi2SetReal`/`fmi2SetInteger`/`fmi2SetBoolean`: checks every element against the
    /// variable table first, then sets them in order; if the model rejects one, the ones
    /// before it are restored, so a failed call changes nothing.
    pub fn set_scalars(
        &self,
        call: Call,
        base: BaseType,
        vrs: &[ValueReference],
        value: impl Fn(usize) -> Scalar,
    ) -> fmi2Status {
        self.call(call, |inner, sink| {
            let phase = inner.glue.phase;
            for (i, &vr) in vrs.iter().enumerate() {
                let checked = lookup(M::info(), call, base, vr).and_then(|v| {
                    settable(v, phase)
                        .and_then(|()| check_value(v, value(i)))
                        .map_err(|m| format!("{}: {m}", call.name()))
                });
                if let Err(msg) = checked {
                    sink.error(&msg);
                    return fmi2Status::Error;
                }
            }
            if vrs.len() == 1 {
                return match model_set(&mut inner.model, vrs[0], value(0)) {
                    Ok(()) => fmi2Status::OK,
                    Err(e) => sink.model_error(call, &e),
                };
            }
            if base == BaseType::Real {
                let real = |i: usize| match value(i) {
                    Scalar::Real(x) => x,
                    _ => f64::NAN,
                };
                match inner.model.set_reals(vrs, &real) {
                    Some(Ok(())) => return fmi2Status::OK,
                    Some(Err(e)) => return sink.model_error(call, &e),
                    None => {}
                }
            }
            inner.undo.clear();
            let mut failure = None;
            for (i, &vr) in vrs.iter().enumerate() {
                let result = model_get(&mut inner.model, base, vr)
                    .and_then(|old| model_set(&mut inner.model, vr, value(i)).map(|()| old));
                match result {
                    Ok(old) => inner.undo.push((vr, old)),
                    Err(e) => {
                        failure = Some(e);
                        break;
                    }
                }
            }
            match failure {
                None => fmi2Status::OK,
                Some(e) => {
                    while let Some((vr, old)) = inner.undo.pop() {
                        // Restoring a value the model held a moment ago cannot fail by the
                        // trait's contract; if it did, say so.
                        if let Err(u) = model_set(&mut inner.model, vr, old) {
                            sink.error(&format!(
                                "{}: could not restore value reference {vr}: {}",
                                call.name(),
                                u.message
                            ));
                        }
                    }
                    sink.model_error(call, &e)
                }
            }
        })
    }

    /// `fmi2GetString`: the returned pointers stay valid until the next `fmi2GetString` on
    /// this instance (and at least until the next call of any kind, FMI 2.0 section 2.1.7).
    pub fn get_strings(
        &self,
        vrs: &[ValueReference],
        mut store: impl FnMut(usize, *const std::os::raw::c_char),
    ) -> fmi2Status {
        let call = Call::GetString;
        self.call(call, |inner, sink| {
            for &vr in vrs {
                if let Err(msg) = lookup(M::info(), call, BaseType::String, vr) {
                    sink.error(&msg);
                    return fmi2Status::Error;
                }
            }
            inner.strings.clear();
            for &vr in vrs {
                match inner.model.get_string(vr) {
                    // Cannot fail: the interior NULs are replaced.
                    Ok(s) => inner
                        .strings
                        .push(CString::new(s.replace('\0', " ")).unwrap_or_default()),
                    Err(e) => return sink.model_error(call, &e),
                }
            }
            for (i, s) in inner.strings.iter().enumerate() {
                store(i, s.as_ptr());
            }
            fmi2Status::OK
        })
    }

    /// `fmi2SetString` (`None` for a null or non-UTF-8 value).
    pub fn set_strings(&self, vrs: &[ValueReference], values: &[Option<&str>]) -> fmi2Status {
        let call = Call::SetString;
        self.call(call, |inner, sink| {
            let phase = inner.glue.phase;
            for (&vr, value) in vrs.iter().zip(values) {
                let checked = lookup(M::info(), call, BaseType::String, vr).and_then(|v| {
                    settable(v, phase)
                        .and_then(|()| match value {
                            Some(_) => Ok(()),
                            None => Err(format!("{}: the value is null or not UTF-8", v.name)),
                        })
                        .map_err(|m| format!("{}: {m}", call.name()))
                });
                if let Err(msg) = checked {
                    sink.error(&msg);
                    return fmi2Status::Error;
                }
            }
            let mut undo: Vec<(ValueReference, String)> = Vec::new();
            for (&vr, value) in vrs.iter().zip(values) {
                let old = match inner.model.get_string(vr) {
                    Ok(s) => s.to_string(),
                    Err(e) => return sink.model_error(call, &e),
                };
                if let Err(e) = inner.model.set_string(vr, value.unwrap_or("")) {
                    // Restores values the model itself returned and accepted a moment ago;
                    // the error reported is the one that stopped the call.
                    for (vr, old) in undo.iter().rev() {
                        let _ = inner.model.set_string(*vr, old);
                    }
                    return sink.model_error(call, &e);
                }
                undo.push((vr, old));
            }
            fmi2Status::OK
        })
    }

    /// `fmi2GetDirectionalDerivative` (FMI 2.0 section 2.1.9; also FMI 3.0's): checks that
    /// every known is a Real input and every unknown a Real output (what the model
    /// structure's dependencies speak of), then asks the model; `seed` has one value per
    /// known, `out` one per unknown.
    pub fn get_directional_derivative(
        &self,
        unknowns: &[ValueReference],
        knowns: &[ValueReference],
        seed: &[f64],
        out: &mut [f64],
    ) -> fmi2Status {
        let call = Call::GetDirectionalDerivative;
        self.call(call, |inner, sink| {
            let info = M::info();
            for (list, causality, what) in [
                (knowns, Causality::Input, "known"),
                (unknowns, Causality::Output, "unknown"),
            ] {
                for &vr in list {
                    match info.variable(vr) {
                        Some(v)
                            if v.causality == causality && v.kind.base_type() == BaseType::Real => {
                        }
                        Some(v) => {
                            sink.error(&format!(
                                "{}: the {what} value reference {vr} ({}) is not a Real {}: \
                                 the derivatives are those of the Real outputs with respect \
                                 to the Real inputs",
                                call.name(),
                                v.name,
                                causality.name()
                            ));
                            return fmi2Status::Error;
                        }
                        None => {
                            sink.error(&format!(
                                "{}: the {what} value reference {vr} is not a variable of \
                                 this model",
                                call.name()
                            ));
                            return fmi2Status::Error;
                        }
                    }
                }
            }
            if seed.len() != knowns.len() || out.len() != unknowns.len() {
                sink.error(&format!(
                    "{}: {} seed values for {} knowns, {} results for {} unknowns",
                    call.name(),
                    seed.len(),
                    knowns.len(),
                    out.len(),
                    unknowns.len()
                ));
                return fmi2Status::Error;
            }
            match inner
                .model
                .directional_derivative(unknowns, knowns, seed, out)
            {
                Ok(()) => fmi2Status::OK,
                Err(e) => sink.model_error(call, &e),
            }
        })
    }

    /// `fmi2DoStep` (FMI 2.0 section 4.2.2). No allocation unless something is logged.
    pub fn do_step(&self, t: f64, h: f64) -> fmi2Status {
        self.call(Call::DoStep, |inner, sink| {
            let glue = &mut inner.glue;
            if !t.is_finite() || !same_time(t, glue.time) {
                sink.error(&format!(
                    "fmi2DoStep: currentCommunicationPoint = {t} does not continue from the \
                     instance's time {} (where the previous step ended)",
                    glue.time
                ));
                return fmi2Status::Error;
            }
            if !(h > 0.0 && h.is_finite()) {
                sink.error(&format!(
                    "fmi2DoStep: communicationStepSize = {h} must be positive and finite"
                ));
                return fmi2Status::Error;
            }
            let end = t + h;
            if let Some(stop) = glue.experiment.stop_time {
                if end > stop && !same_time(end, stop) {
                    sink.error(&format!(
                        "fmi2DoStep: the step to t = {end} goes past stopTime = {stop} set in \
                         fmi2SetupExperiment"
                    ));
                    return fmi2Status::Error;
                }
            }
            sink.trace(|| format!("fmi2DoStep: t = {t}, h = {h}"));
            let result = if M::TRANSACTIONAL_STEP {
                inner.model.do_step(t, h, sink)
            } else {
                match &mut inner.backup {
                    Some(b) => b.clone_from(&inner.model),
                    None => inner.backup = Some(inner.model.clone()),
                }
                let r = inner.model.do_step(t, h, sink);
                if r.is_err() {
                    if let Some(b) = &mut inner.backup {
                        std::mem::swap(&mut inner.model, b);
                    }
                }
                r
            };
            let glue = &mut inner.glue;
            match result {
                Ok(()) => {
                    glue.time = end;
                    glue.last_successful_time = end;
                    glue.last_step_status = fmi2Status::OK;
                    fmi2Status::OK
                }
                Err(e) => {
                    let (phase, status) = match e.severity {
                        Severity::Discard => (Phase::StepFailed, fmi2Status::Discard),
                        Severity::Error => (Phase::Error, fmi2Status::Error),
                    };
                    glue.phase = phase;
                    glue.last_step_status = status;
                    let e = ModelError {
                        severity: e.severity,
                        message: format!(
                            "step from t = {t} to {end} not committed (the instance keeps its \
                             state at t = {t}; now in state {}): {}",
                            phase.name(),
                            e.message
                        ),
                    };
                    sink.model_error(Call::DoStep, &e)
                }
            }
        })
    }

    /// The functions the capability flags rule out (`fmi2CancelStep`,
    /// `fmi2SetRealInputDerivatives`, `fmi2GetRealOutputDerivatives`,
    /// `fmi2GetDirectionalDerivative`): `fmi2Error` with a message; a call with no values
    /// is a harmless no-op and returns `fmi2OK`.
    pub fn unsupported(&self, call: Call, n_values: usize, why: &str) -> fmi2Status {
        self.call(call, |_, sink| {
            if n_values == 0 {
                return fmi2Status::OK;
            }
            sink.error(&format!("{}: not supported: {why}", call.name()));
            fmi2Status::Error
        })
    }

    fn status_not_available(
        sink: &Sink<'_>,
        call: Call,
        kind: Option<Fmi2StatusKind>,
    ) -> fmi2Status {
        match kind {
            None => {
                sink.error(&format!("{}: undefined fmi2StatusKind", call.name()));
                fmi2Status::Error
            }
            Some(k) => {
                sink.emit(
                    LogCategory::StatusDiscard,
                    fmi2Status::Discard,
                    &format!(
                        "{}: status kind {k:?} is not available through this function (or \
                         only while a step is pending, which never happens here)",
                        call.name()
                    ),
                );
                fmi2Status::Discard
            }
        }
    }

    /// `fmi2GetStatus`: `fmi2DoStepStatus` gives the status of the last `fmi2DoStep`.
    pub fn get_status(&self, kind: Option<Fmi2StatusKind>, value: &mut fmi2Status) -> fmi2Status {
        self.call(Call::GetStatus, |inner, sink| match kind {
            Some(Fmi2StatusKind::DoStepStatus) => {
                *value = inner.glue.last_step_status;
                fmi2Status::OK
            }
            _ => Self::status_not_available(sink, Call::GetStatus, kind),
        })
    }

    /// `fmi2GetRealStatus`: `fmi2LastSuccessfulTime` is the end of the last committed step.
    pub fn get_real_status(&self, kind: Option<Fmi2StatusKind>, value: &mut f64) -> fmi2Status {
        self.call(Call::GetRealStatus, |inner, sink| match kind {
            Some(Fmi2StatusKind::LastSuccessfulTime) => {
                *value = inner.glue.last_successful_time;
                fmi2Status::OK
            }
            _ => Self::status_not_available(sink, Call::GetRealStatus, kind),
        })
    }

    /// `fmi2GetIntegerStatus`: FMI 2.0 defines no integer status.
    pub fn get_integer_status(&self, kind: Option<Fmi2StatusKind>) -> fmi2Status {
        self.call(Call::GetIntegerStatus, |_, sink| {
            Self::status_not_available(sink, Call::GetIntegerStatus, kind)
        })
    }

    /// `fmi2GetBooleanStatus`: `fmi2Terminated` is always false (the model never asks the
    /// master to end the simulation, so after `fmi2Discard` a retry is possible).
    pub fn get_boolean_status(&self, kind: Option<Fmi2StatusKind>, value: &mut bool) -> fmi2Status {
        self.call(Call::GetBooleanStatus, |_, sink| match kind {
            Some(Fmi2StatusKind::Terminated) => {
                *value = false;
                fmi2Status::OK
            }
            _ => Self::status_not_available(sink, Call::GetBooleanStatus, kind),
        })
    }

    /// `fmi2GetStringStatus`: `fmi2PendingStatus` exists only while a step is pending.
    pub fn get_string_status(&self, kind: Option<Fmi2StatusKind>) -> fmi2Status {
        self.call(Call::GetStringStatus, |_, sink| {
            Self::status_not_available(sink, Call::GetStringStatus, kind)
        })
    }

    /// Checks an `fmi2FMUstate` handed in by the host.
    ///
    /// # Safety
    /// `state` must be null or a pointer returned by this library's `fmi2GetFMUstate` or
    /// `fmi2DeSerializeFMUstate` for the same model type and not yet freed.
    unsafe fn snapshot<'s>(state: fmi2FMUstate) -> Option<&'s mut Snapshot<M>> {
        let p = state.cast::<Snapshot<M>>();
        // SAFETY: per the function's contract, p is null or a live Snapshot<M>.
        let s = unsafe { p.as_mut()? };
        (s.magic == SNAPSHOT_MAGIC).then_some(s)
    }

    fn bad_state_pointer(sink: &Sink<'_>, call: Call) -> fmi2Status {
        sink.error(&format!(
            "{}: FMUstate is null or not a live state of this FMU",
            call.name()
        ));
        fmi2Status::Error
    }

    /// `fmi2GetFMUstate`: a copy of the model and of the FMI bookkeeping; if `*state` is a
    /// state of this FMU, it is overwritten in place.
    ///
    /// # Safety
    /// `*state` must be null or a live state of this FMU (returned by `fmi2GetFMUstate` or
    /// `fmi2DeSerializeFMUstate` of this FMU and not yet freed).
    pub unsafe fn get_fmu_state(&self, state: &mut fmi2FMUstate) -> fmi2Status {
        self.call(Call::GetFmuState, |inner, sink| {
            if state.is_null() {
                let snap = Box::new(Snapshot {
                    magic: SNAPSHOT_MAGIC,
                    glue: inner.glue,
                    model: inner.model.clone(),
                    serialized: None,
                });
                *state = Box::into_raw(snap).cast();
                return fmi2Status::OK;
            }
            // SAFETY: per this function's contract.
            match unsafe { Self::snapshot(*state) } {
                Some(snap) => {
                    snap.glue = inner.glue;
                    snap.model.clone_from(&inner.model);
                    snap.serialized = None;
                    fmi2Status::OK
                }
                None => Self::bad_state_pointer(sink, Call::GetFmuState),
            }
        })
    }

    /// `fmi2SetFMUstate`: restores model, state-machine state and time.
    ///
    /// # Safety
    /// `state` must be null or a live state of this FMU.
    pub unsafe fn set_fmu_state(&self, state: fmi2FMUstate) -> fmi2Status {
        self.call(Call::SetFmuState, |inner, sink| {
            // SAFETY: per this function's contract.
            match unsafe { Self::snapshot(state) } {
                Some(snap) => {
                    inner.model.clone_from(&snap.model);
                    inner.glue = snap.glue;
                    fmi2Status::OK
                }
                None => Self::bad_state_pointer(sink, Call::SetFmuState),
            }
        })
    }

    /// `fmi2FreeFMUstate`: frees `*state` and sets it to null (null is a no-op).
    ///
    /// # Safety
    /// `*state` must be null or a live state of this FMU.
    pub unsafe fn free_fmu_state(&self, state: &mut fmi2FMUstate) -> fmi2Status {
        self.call(Call::FreeFmuState, |_, sink| {
            if state.is_null() {
                return fmi2Status::OK;
            }
            // SAFETY: per this function's contract.
            match unsafe { Self::snapshot(*state) } {
                Some(snap) => {
                    snap.magic = 0;
                    // SAFETY: the pointer came from Box::into_raw of a Snapshot<M>.
                    drop(unsafe { Box::from_raw(snap as *mut Snapshot<M>) });
                    *state = std::ptr::null_mut();
                    fmi2Status::OK
                }
                None => Self::bad_state_pointer(sink, Call::FreeFmuState),
            }
        })
    }

    fn encode_snapshot(model_hash: u128, snap: &Snapshot<M>) -> Vec<u8> {
        let mut payload = Vec::new();
        let mut w = Writer::new(&mut payload);
        snap.glue.write(&mut w);
        let mut model_bytes = Vec::new();
        snap.model.serialize(&mut model_bytes);
        w.bytes(&model_bytes);
        state::encode(model_hash, &payload)
    }

    /// `fmi2SerializedFMUstateSize`.
    ///
    /// # Safety
    /// `state` must be null or a live state of this FMU.
    pub unsafe fn serialized_size(&self, state: fmi2FMUstate, size: &mut usize) -> fmi2Status {
        self.call(Call::SerializedFmuStateSize, |_, sink| {
            // SAFETY: per this function's contract.
            match unsafe { Self::snapshot(state) } {
                Some(snap) => {
                    let bytes = Self::encode_snapshot(self.model_hash, snap);
                    *size = bytes.len();
                    snap.serialized = Some(bytes);
                    fmi2Status::OK
                }
                None => Self::bad_state_pointer(sink, Call::SerializedFmuStateSize),
            }
        })
    }

    /// `fmi2SerializeFMUstate`: `out` must have exactly the size reported by
    /// `fmi2SerializedFMUstateSize`.
    ///
    /// # Safety
    /// `state` must be null or a live state of this FMU.
    pub unsafe fn serialize(&self, state: fmi2FMUstate, out: &mut [u8]) -> fmi2Status {
        self.call(Call::SerializeFmuState, |_, sink| {
            // SAFETY: per this function's contract.
            let Some(snap) = (unsafe { Self::snapshot(state) }) else {
                return Self::bad_state_pointer(sink, Call::SerializeFmuState);
            };
            let bytes = match snap.serialized.take() {
                Some(b) => b,
                None => Self::encode_snapshot(self.model_hash, snap),
            };
            let status = if bytes.len() == out.len() {
                out.copy_from_slice(&bytes);
                fmi2Status::OK
            } else {
                sink.error(&format!(
                    "fmi2SerializeFMUstate: size = {} but the state needs {} bytes (the value \
                     of fmi2SerializedFMUstateSize)",
                    out.len(),
                    bytes.len()
                ));
                fmi2Status::Error
            };
            snap.serialized = Some(bytes);
            status
        })
    }

    /// `fmi2DeSerializeFMUstate`: checks the container (magic, version, model, length,
    /// checksum) and the payload, then stores the state in `*state` (in place if it already
    /// is a state of this FMU, else newly allocated). On any error `*state` is untouched.
    ///
    /// # Safety
    /// `*state` must be null or a live state of this FMU.
    pub unsafe fn deserialize(&self, bytes: &[u8], state: &mut fmi2FMUstate) -> fmi2Status {
        self.call(Call::DeSerializeFmuState, |_, sink| {
            let decoded = (|| -> Result<(Glue, M), String> {
                let payload = state::decode(self.model_hash, bytes).map_err(|e| e.to_string())?;
                let mut r = Reader::new(payload);
                let glue = Glue::read(&mut r).map_err(|e| e.to_string())?;
                let model_bytes = r.byte_string("model").map_err(|e| e.to_string())?;
                r.finish().map_err(|e| e.to_string())?;
                let model = M::deserialize(model_bytes)
                    .map_err(|e| format!("model state not loaded: {}", e.message))?;
                Ok((glue, model))
            })();
            let (glue, model) = match decoded {
                Ok(x) => x,
                Err(msg) => {
                    sink.error(&format!("fmi2DeSerializeFMUstate: {msg}; nothing loaded"));
                    return fmi2Status::Error;
                }
            };
            if !state.is_null() {
                // SAFETY: per this function's contract.
                return match unsafe { Self::snapshot(*state) } {
                    Some(snap) => {
                        snap.glue = glue;
                        snap.model = model;
                        snap.serialized = None;
                        fmi2Status::OK
                    }
                    None => Self::bad_state_pointer(sink, Call::DeSerializeFmuState),
                };
            }
            let snap = Box::new(Snapshot {
                magic: SNAPSHOT_MAGIC,
                glue,
                model,
                serialized: None,
            });
            *state = Box::into_raw(snap).cast();
            fmi2Status::OK
        })
    }
}

impl<M: CoSimModel> Drop for Instance<M> {
    fn drop(&mut self) {
        self.magic = 0;
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::fmi::model_api::Logger;
    use crate::fmi::types::fmi2CallbackFunctions;
    use crate::fmi::variables::ModelInfo;
    use crate::model::variables::vr;

    /// A minimal non-transactional model for the glue's own tests: its step always mutates
    /// first and fails when `q` is above 1e6.
    #[derive(Clone, Debug, PartialEq)]
    struct Toy {
        q: f64,
        x: f64,
        steps: u32,
    }

    impl CoSimModel for Toy {
        const TRANSACTIONAL_STEP: bool = false;
        /// The fin's table, so that the glue's checks (types, bounds, enumerations, GUID)
        /// are exercised on a real one.
        fn info() -> &'static ModelInfo {
            &crate::model::INFO
        }
        fn new() -> Self {
            Toy {
                q: 0.0,
                x: 0.0,
                steps: 0,
            }
        }
        fn get_real(&mut self, vr: ValueReference) -> Result<f64, ModelError> {
            Ok(match vr {
                vr::Q => self.q,
                _ => self.x,
            })
        }
        fn set_real(&mut self, vr: ValueReference, value: f64) -> Result<(), ModelError> {
            if vr == vr::MACH && value <= 1.0 {
                return Err(ModelError::error(format!("Mach = {value}: must be > 1")));
            }
            if vr == vr::Q {
                self.q = value;
            }
            Ok(())
        }
        fn get_integer(&mut self, _: ValueReference) -> Result<i32, ModelError> {
            Ok(0)
        }
        fn set_integer(&mut self, _: ValueReference, _: i32) -> Result<(), ModelError> {
            Ok(())
        }
        fn get_boolean(&mut self, _: ValueReference) -> Result<bool, ModelError> {
            Ok(false)
        }
        fn set_boolean(&mut self, _: ValueReference, _: bool) -> Result<(), ModelError> {
            Ok(())
        }
        fn enter_initialization(&mut self, _: &Experiment) -> Result<(), ModelError> {
            Ok(())
        }
        fn exit_initialization(&mut self, _: &mut dyn Logger) -> Result<(), ModelError> {
            Ok(())
        }
        fn do_step(&mut self, _t: f64, h: f64, _: &mut dyn Logger) -> Result<(), ModelError> {
            self.x += h;
            self.steps += 1;
            if self.q == 13.0 {
                panic!("toy panic");
            }
            if self.q > 1e7 {
                return Err(ModelError::error("toy response not finite"));
            }
            if self.q > 1e6 {
                return Err(ModelError::discard("q too high for the toy"));
            }
            Ok(())
        }
        fn serialize(&self, out: &mut Vec<u8>) {
            let mut w = Writer::new(out);
            w.f64(self.q);
            w.f64(self.x);
            w.u32(self.steps);
        }
        fn deserialize(bytes: &[u8]) -> Result<Self, ModelError> {
            let mut r = Reader::new(bytes);
            let read = |r: &mut Reader<'_>| -> Result<Toy, StateFormatError> {
                Ok(Toy {
                    q: r.f64("q")?,
                    x: r.f64("x")?,
                    steps: r.u32("steps")?,
                })
            };
            read(&mut r).map_err(|e| ModelError::error(e.to_string()))
        }
    }

    fn callbacks() -> fmi2CallbackFunctions {
        fmi2CallbackFunctions {
            logger: None,
            allocateMemory: None,
            freeMemory: None,
            stepFinished: None,
            componentEnvironment: std::ptr::null_mut(),
        }
    }

    fn toy() -> Box<Instance<Toy>> {
        let guid = crate::fmi::model_description::guid(&crate::model::INFO);
        Instance::<Toy>::instantiate(InstantiateArgs {
            instance_name: c"toy",
            fmu_type: 1,
            guid: Some(&guid),
            resource_location: None,
            callbacks: callbacks().into(),
            logging_on: false,
        })
        .unwrap()
    }

    fn set_real(inst: &Instance<Toy>, vrs: &[u32], vals: &[f64]) -> fmi2Status {
        inst.set_scalars(Call::SetReal, BaseType::Real, vrs, |i| {
            Scalar::Real(vals[i])
        })
    }

    fn phase(inst: &Instance<Toy>) -> Phase {
        inst.inner.lock().unwrap().glue.phase
    }

    #[test]
    fn allowed_table_spot_checks() {
        assert!(Call::DoStep.allowed_in(Phase::StepComplete));
        assert!(!Call::DoStep.allowed_in(Phase::StepFailed));
        assert!(Call::SetFmuState.allowed_in(Phase::StepFailed));
        assert!(!Call::GetReal.allowed_in(Phase::Instantiated));
        assert!(!Call::CancelStep.allowed_in(Phase::StepComplete));
        assert!(allowed_list(Call::CancelStep.allowed()).contains("stepInProgress"));
        for p in Phase::ALL {
            assert_eq!(Phase::from_u8(p as u8), Some(p));
        }
    }

    #[test]
    fn instantiate_rejects_model_exchange_and_wrong_guid() {
        let r = Instance::<Toy>::instantiate(InstantiateArgs {
            instance_name: c"x",
            fmu_type: 0,
            guid: None,
            resource_location: None,
            callbacks: callbacks().into(),
            logging_on: true,
        });
        assert!(matches!(r, Err(InstantiateError::NotCoSimulation(0))));
        let r = Instance::<Toy>::instantiate(InstantiateArgs {
            instance_name: c"x",
            fmu_type: 1,
            guid: Some("{00000000-0000-0000-0000-000000000000}"),
            resource_location: Some(c"file:///tmp/r/"),
            callbacks: callbacks().into(),
            logging_on: true,
        });
        assert!(matches!(r, Err(InstantiateError::GuidMismatch { .. })));
    }

    #[test]
    fn multi_set_failure_is_undone() {
        let inst = toy();
        assert_eq!(set_real(&inst, &[vr::Q], &[5.0]), fmi2Status::OK);
        // q is set first, then Mach is rejected by the model: q must be restored.
        assert_eq!(
            set_real(&inst, &[vr::Q, vr::MACH], &[7.0, 0.5]),
            fmi2Status::Error
        );
        assert_eq!(inst.inner.lock().unwrap().model.q, 5.0);
        // Checked by the glue before the model sees anything.
        assert_eq!(
            set_real(&inst, &[vr::Q, vr::Q], &[7.0, f64::NAN]),
            fmi2Status::Error
        );
        assert_eq!(set_real(&inst, &[vr::Q], &[-1.0]), fmi2Status::Error);
        assert_eq!(set_real(&inst, &[12345], &[1.0]), fmi2Status::Error);
        assert_eq!(
            inst.set_scalars(Call::SetInteger, BaseType::Integer, &[vr::Q], |_| {
                Scalar::Integer(1)
            }),
            fmi2Status::Error
        );
        assert_eq!(inst.inner.lock().unwrap().model.q, 5.0);
        assert_eq!(phase(&inst), Phase::Instantiated);
    }

    #[test]
    fn enumeration_and_integer_bounds_checked_by_glue() {
        let inst = toy();
        let set_int = |vr: u32, v: i32| {
            inst.set_scalars(Call::SetInteger, BaseType::Integer, &[vr], |_| {
                Scalar::Integer(v)
            })
        };
        assert_eq!(set_int(vr::PISTON_COEFFICIENTS, 4), fmi2Status::OK);
        assert_eq!(set_int(vr::PISTON_COEFFICIENTS, 5), fmi2Status::Error);
        assert_eq!(set_int(vr::MODES, 17), fmi2Status::Error);
        assert_eq!(set_int(vr::MODES, 0), fmi2Status::Error);
        assert_eq!(set_int(vr::MODES, 16), fmi2Status::OK);
    }

    #[test]
    fn non_transactional_model_is_rolled_back_on_failed_step() {
        let inst = toy();
        assert_eq!(inst.setup_experiment(None, 0.0, None), fmi2Status::OK);
        assert_eq!(inst.enter_initialization_mode(), fmi2Status::OK);
        assert_eq!(inst.exit_initialization_mode(), fmi2Status::OK);
        assert_eq!(inst.do_step(0.0, 0.5), fmi2Status::OK);
        let before = inst.inner.lock().unwrap().model.clone();
        assert_eq!(set_real(&inst, &[vr::Q], &[2e6]), fmi2Status::OK);
        let before_q = inst.inner.lock().unwrap().model.clone();
        assert_eq!(inst.do_step(0.5, 0.5), fmi2Status::Discard);
        assert_eq!(inst.inner.lock().unwrap().model, before_q);
        assert_eq!(before_q.x, before.x);
        assert_eq!(phase(&inst), Phase::StepFailed);
        let mut t = 0.0;
        assert_eq!(
            inst.get_real_status(Some(Fmi2StatusKind::LastSuccessfulTime), &mut t),
            fmi2Status::OK
        );
        assert_eq!(t, 0.5);
        let mut s = fmi2Status::OK;
        assert_eq!(
            inst.get_status(Some(Fmi2StatusKind::DoStepStatus), &mut s),
            fmi2Status::OK
        );
        assert_eq!(s, fmi2Status::Discard);
        assert_eq!(
            inst.do_step(0.5, 0.5),
            fmi2Status::Error,
            "illegal in stepFailed"
        );
        assert_eq!(inst.terminate(), fmi2Status::OK);
        assert_eq!(inst.reset(), fmi2Status::OK);
        assert_eq!(phase(&inst), Phase::Instantiated);
        assert_eq!(inst.inner.lock().unwrap().model, Toy::new());
    }

    #[test]
    fn model_panic_and_model_error_enter_the_error_state() {
        let inst = toy();
        assert_eq!(inst.setup_experiment(None, 0.0, Some(1.0)), fmi2Status::OK);
        assert_eq!(inst.enter_initialization_mode(), fmi2Status::OK);
        assert_eq!(inst.exit_initialization_mode(), fmi2Status::OK);
        assert_eq!(set_real(&inst, &[vr::Q], &[13.0]), fmi2Status::OK);
        let before = inst.inner.lock().unwrap().model.clone();
        assert_eq!(inst.do_step(0.0, 0.1), fmi2Status::Error);
        assert_eq!(phase(&inst), Phase::Error);
        // The non-transactional model was mid-step: only reset helps, and it works.
        assert_eq!(inst.do_step(0.0, 0.1), fmi2Status::Error);
        let mut v = 0.0;
        let got = inst.get_scalars(Call::GetReal, BaseType::Real, &[vr::Q], |_, s| {
            if let Scalar::Real(x) = s {
                v = x;
            }
        });
        assert_eq!((got, v), (fmi2Status::OK, before.q));
        assert_eq!(inst.reset(), fmi2Status::OK);
        assert_eq!(phase(&inst), Phase::Instantiated);
        // A model error (not a discard) in a step: error state, not committed.
        assert_eq!(inst.enter_initialization_mode(), fmi2Status::OK);
        assert_eq!(inst.exit_initialization_mode(), fmi2Status::OK);
        assert_eq!(set_real(&inst, &[vr::Q], &[2e7]), fmi2Status::OK);
        let before = inst.inner.lock().unwrap().model.clone();
        assert_eq!(inst.do_step(0.0, 0.1), fmi2Status::Error);
        assert_eq!(inst.inner.lock().unwrap().model, before);
        assert_eq!(phase(&inst), Phase::Error);
        let mut t = -1.0;
        assert_eq!(
            inst.get_real_status(Some(Fmi2StatusKind::LastSuccessfulTime), &mut t),
            fmi2Status::Error,
            "status functions are not available in state error"
        );
    }

    #[test]
    fn fmu_state_restores_phase_and_time() {
        let inst = toy();
        assert_eq!(inst.enter_initialization_mode(), fmi2Status::OK);
        assert_eq!(inst.exit_initialization_mode(), fmi2Status::OK);
        assert_eq!(inst.do_step(0.0, 0.25), fmi2Status::OK);
        let mut s: fmi2FMUstate = std::ptr::null_mut();
        // SAFETY: null or states from this instance only.
        unsafe {
            assert_eq!(inst.get_fmu_state(&mut s), fmi2Status::OK);
            assert_eq!(inst.terminate(), fmi2Status::OK);
            assert_eq!(inst.set_fmu_state(s), fmi2Status::OK);
            assert_eq!(phase(&inst), Phase::StepComplete);
            assert_eq!(inst.do_step(0.25, 0.25), fmi2Status::OK);
            let mut size = 0;
            assert_eq!(inst.serialized_size(s, &mut size), fmi2Status::OK);
            let mut buf = vec![0u8; size];
            assert_eq!(inst.serialize(s, &mut buf), fmi2Status::OK);
            let mut s2: fmi2FMUstate = std::ptr::null_mut();
            assert_eq!(inst.deserialize(&buf, &mut s2), fmi2Status::OK);
            assert_eq!(inst.set_fmu_state(s2), fmi2Status::OK);
            assert_eq!(inst.inner.lock().unwrap().glue.time, 0.25);
            assert_eq!(inst.inner.lock().unwrap().model.steps, 1);
            assert_eq!(inst.free_fmu_state(&mut s), fmi2Status::OK);
            assert_eq!(inst.free_fmu_state(&mut s2), fmi2Status::OK);
        }
    }

    #[test]
    fn concurrent_call_on_same_instance_is_refused() {
        let inst = toy();
        let _guard = inst.inner.lock().unwrap();
        assert_eq!(inst.terminate(), fmi2Status::Error);
    }

    #[test]
    fn time_tolerance() {
        assert!(same_time(1.0, 1.0 + 1e-13));
        assert!(!same_time(1.0, 1.0 + 1e-11));
        assert!(same_time(1e6, 1e6 + 1e-7));
        assert!(same_time(0.0, 1e-13));
    }
}
