//! Logging through the host's callback (FMI 2.0 section 2.1.5; FMI 3.0 section 2.3.1):
//! the FMI 2.0 `fmi2CallbackLogger` or the FMI 3.0 `fmi3LogMessageCallback`, the instance
//! name, and the enabled log categories.

use super::calling_sequence::Call;
use super::model_api::{LogCategory, Logger, ModelError, Severity};
use super::types::{fmi2CallbackFunctions, fmi2Status};
use super::types3::{fmi3InstanceEnvironment, fmi3LogMessageCallback, status3};
use std::ffi::{CStr, CString};

/// All category bits.
pub(super) const ALL_CATEGORIES: u8 = LogCategory::Events.bit()
    | LogCategory::StatusWarning.bit()
    | LogCategory::StatusDiscard.bit()
    | LogCategory::StatusError.bit()
    | LogCategory::All.bit();
/// The categories on when debug logging is off: the status messages.
pub(super) const STATUS_CATEGORIES: u8 = LogCategory::StatusWarning.bit()
    | LogCategory::StatusDiscard.bit()
    | LogCategory::StatusError.bit();

/// The host an instance reports to: the FMI 2.0 callbacks (`fmi2CallbackLogger`, a
/// `printf` format), or the FMI 3.0 instance environment and `fmi3LogMessageCallback`
/// (plain text). The instance's calling sequence and checks are the same for both; an
/// FMI 3.0 host reads the function names of the messages in their FMI 3.0 form
/// ([`fmi3_message`]).
#[derive(Clone, Copy, Debug)]
pub enum Host {
    Fmi2(fmi2CallbackFunctions),
    Fmi3 {
        environment: fmi3InstanceEnvironment,
        log: Option<fmi3LogMessageCallback>,
    },
}

impl From<fmi2CallbackFunctions> for Host {
    fn from(c: fmi2CallbackFunctions) -> Self {
        Host::Fmi2(c)
    }
}

/// The FMI 3.0 name of the FMI 2.0 function a message of the glue starts with (the glue
/// names its calls in FMI 2.0 terms, [`Call::name`]); other text is unchanged.
pub fn fmi3_message(message: &str) -> String {
    const RENAMED: [(&str, &str); 12] = [
        ("fmi2SetupExperiment", "fmi3EnterInitializationMode"),
        ("fmi2GetReal", "fmi3GetFloat64"),
        ("fmi2SetReal", "fmi3SetFloat64"),
        ("fmi2GetInteger", "fmi3GetInt32/fmi3GetInt64"),
        ("fmi2SetInteger", "fmi3SetInt32/fmi3SetInt64"),
        ("fmi2Instantiate", "fmi3InstantiateCoSimulation"),
        ("fmi2GetFMUstate", "fmi3GetFMUState"),
        ("fmi2SetFMUstate", "fmi3SetFMUState"),
        ("fmi2FreeFMUstate", "fmi3FreeFMUState"),
        ("fmi2SerializedFMUstateSize", "fmi3SerializedFMUStateSize"),
        ("fmi2SerializeFMUstate", "fmi3SerializeFMUState"),
        ("fmi2DeSerializeFMUstate", "fmi3DeserializeFMUState"),
    ];
    let mut out = message.to_string();
    for (old, new) in RENAMED {
        out = out.replace(old, new);
    }
    out.replace("fmi2", "fmi3")
}

/// The logger: the host's callback, the instance name, and the enabled categories.
pub struct Sink<'a> {
    name: &'a CStr,
    callbacks: &'a Host,
    mask: u8,
}

impl<'a> Sink<'a> {
    /// A sink for `name`, with the categories of `mask` enabled.
    pub fn new(name: &'a CStr, callbacks: &'a Host, mask: u8) -> Self {
        Self {
            name,
            callbacks,
            mask,
        }
    }

    pub(super) fn status_of(category: LogCategory) -> fmi2Status {
        match category {
            LogCategory::Events | LogCategory::All => fmi2Status::OK,
            LogCategory::StatusWarning => fmi2Status::Warning,
            LogCategory::StatusDiscard => fmi2Status::Discard,
            LogCategory::StatusError => fmi2Status::Error,
        }
    }

    /// Sends `message` to the host if `category` is enabled, always as the argument of a
    /// `"%s"` format (FMI 2.0 section 2.1.5: the message is a `printf` format; passing the
    /// text as the format would let a `%` in it read arbitrary memory).
    pub fn emit(&self, category: LogCategory, status: fmi2Status, message: &str) {
        if !self.enabled(category) {
            return;
        }
        let callbacks = match self.callbacks {
            Host::Fmi2(c) => c,
            Host::Fmi3 { environment, log } => {
                let Some(log) = log else { return };
                // Cannot fail: the interior NULs are replaced.
                let text =
                    CString::new(fmi3_message(message).replace('\0', " ")).unwrap_or_default();
                // SAFETY: `log` is the host's fmi3LogMessageCallback; both strings are
                // NUL-terminated and outlive the call.
                unsafe {
                    log(
                        *environment,
                        status3(status),
                        category.c_name().as_ptr(),
                        text.as_ptr(),
                    );
                }
                return;
            }
        };
        let Some(logger) = callbacks.logger else {
            return;
        };
        // Cannot fail: the interior NULs are replaced.
        let text = CString::new(message.replace('\0', " ")).unwrap_or_default();
        // SAFETY: `logger` is the host's fmi2CallbackLogger; every pointer argument is a
        // valid NUL-terminated string that outlives the call, and the one variadic argument
        // matches the "%s" conversion.
        unsafe {
            logger(
                callbacks.componentEnvironment,
                self.name.as_ptr(),
                status,
                category.c_name().as_ptr(),
                c"%s".as_ptr(),
                text.as_ptr(),
            );
        }
    }

    /// Logs an error (category `logStatusError`).
    pub fn error(&self, message: &str) {
        self.emit(LogCategory::StatusError, fmi2Status::Error, message);
    }

    pub(super) fn warning(&self, message: &str) {
        self.emit(LogCategory::StatusWarning, fmi2Status::Warning, message);
    }

    /// Logs `f()` under `logAll`, formatting only if that category is on.
    pub(super) fn trace(&self, f: impl FnOnce() -> String) {
        if self.enabled(LogCategory::All) {
            self.emit(LogCategory::All, fmi2Status::OK, &f());
        }
    }

    /// Logs a model error for `call` and returns the matching status.
    pub(super) fn model_error(&self, call: Call, e: &ModelError) -> fmi2Status {
        match e.severity {
            Severity::Discard => {
                self.emit(
                    LogCategory::StatusDiscard,
                    fmi2Status::Discard,
                    &format!("{}: {}", call.name(), e.message),
                );
                fmi2Status::Discard
            }
            Severity::Error => {
                self.error(&format!("{}: {}", call.name(), e.message));
                fmi2Status::Error
            }
        }
    }
}

impl Logger for Sink<'_> {
    fn enabled(&self, category: LogCategory) -> bool {
        self.mask & (category.bit() | LogCategory::All.bit()) != 0
    }
    fn log(&mut self, category: LogCategory, message: &str) {
        self.emit(category, Self::status_of(category), message);
    }
}
