//! The seam between the physics and the FMI layer: the [`CoSimModel`] trait.
//!
//! The FMI glue ([`super::instance`], [`super::exports`]) owns only FMI bookkeeping: the
//! instance's state in the calling-sequence state machine (FMI 2.0 section 4.2.4), the
//! communication time, the stop time, logging, the strings handed out by `fmi2GetString`, and
//! the FMU-state container format. The model owns **every variable value** (inputs,
//! parameters, outputs, calculated parameters) and all physics.
//!
//! Before calling the model, the glue has already checked, from the model's variable table
//! ([`CoSimModel::info`]):
//!
//! * that the value reference exists and has the base type of the `fmi2Set*`/`fmi2Get*` call
//!   (enumerations travel through the `Integer` functions, as in FMI 2.0 section 2.2.3);
//! * that the variable may be set in the current state (FMI 2.0 section 4.2.4, the table of
//!   the calling sequence, and section 2.2.7 on causality/variability/initial);
//! * that a `Real` value is finite and within the declared `min`/`max`, that an `Integer`
//!   value is within `min`/`max`, and that an enumeration value is one of its items.
//!
//! The exported FMU is `Instance<crate::model::FinModel>` (see [`super::exports`]); the
//! fin's variable table, identity and documentation are `crate::model::INFO`, beside the
//! model that owns them.
//!
//! The model checks everything else (strict limits such as Mach > 1, combinations of
//! parameters, envelope limits of the method) and reports a violation as a [`ModelError`]
//! whose message names the variable and the limit.

use super::variables::{ModelInfo, ValueReference};
use std::fmt;

/// How bad a [`ModelError`] is; decides the `fmi2Status` the glue returns.
#[derive(Clone, Copy, Debug, PartialEq, Eq, Hash)]
pub enum Severity {
    /// Recoverable: the request cannot be honoured, but the model is intact and the master
    /// may carry on (e.g. the coupling iteration did not converge in `do_step`, or the flow
    /// condition is outside the method's envelope). Mapped to `fmi2Discard`.
    Discard,
    /// Not recoverable for this call (e.g. a non-finite response, an inconsistent parameter
    /// set). Mapped to `fmi2Error`.
    Error,
}

/// An error reported by the model. The message must be a complete sentence fragment that a
/// user understands without context, naming the variable and the violated limit, e.g.
/// `"Mach = 0.8 is not supersonic: Mach must be > 1"`. The glue prefixes it with the name
/// of the FMI function.
#[derive(Clone, Debug, PartialEq, Eq)]
pub struct ModelError {
    /// Recoverable or not.
    pub severity: Severity,
    /// What went wrong, naming the variable and the limit.
    pub message: String,
}

impl ModelError {
    /// A recoverable error ([`Severity::Discard`]).
    pub fn discard(message: impl Into<String>) -> Self {
        Self {
            severity: Severity::Discard,
            message: message.into(),
        }
    }

    /// A non-recoverable error ([`Severity::Error`]).
    pub fn error(message: impl Into<String>) -> Self {
        Self {
            severity: Severity::Error,
            message: message.into(),
        }
    }
}

impl fmt::Display for ModelError {
    fn fmt(&self, f: &mut fmt::Formatter<'_>) -> fmt::Result {
        f.write_str(&self.message)
    }
}

impl std::error::Error for ModelError {}

/// The log categories declared in `modelDescription.xml` (`<LogCategories>`, FMI 2.0
/// section 2.2.4). `fmi2SetDebugLogging` switches them on and off per instance.
#[derive(Clone, Copy, Debug, PartialEq, Eq, Hash)]
pub enum LogCategory {
    /// `logEvents`: noteworthy events of the model (equilibrium found, modes computed, ...).
    Events,
    /// `logStatusWarning`: messages accompanying `fmi2Warning`.
    StatusWarning,
    /// `logStatusDiscard`: messages accompanying `fmi2Discard`.
    StatusDiscard,
    /// `logStatusError`: messages accompanying `fmi2Error`.
    StatusError,
    /// `logAll`: verbose tracing (every FMI call, sub-step diagnostics).
    All,
}

impl LogCategory {
    /// Every category, in the order of the model description.
    pub const ALL: [LogCategory; 5] = [
        LogCategory::Events,
        LogCategory::StatusWarning,
        LogCategory::StatusDiscard,
        LogCategory::StatusError,
        LogCategory::All,
    ];

    /// The category's name in the model description and in the logger callback.
    pub const fn name(self) -> &'static str {
        match self {
            LogCategory::Events => "logEvents",
            LogCategory::StatusWarning => "logStatusWarning",
            LogCategory::StatusDiscard => "logStatusDiscard",
            LogCategory::StatusError => "logStatusError",
            LogCategory::All => "logAll",
        }
    }

    /// The category's name as a C string, for the logger callback.
    pub const fn c_name(self) -> &'static std::ffi::CStr {
        match self {
            LogCategory::Events => c"logEvents",
            LogCategory::StatusWarning => c"logStatusWarning",
            LogCategory::StatusDiscard => c"logStatusDiscard",
            LogCategory::StatusError => c"logStatusError",
            LogCategory::All => c"logAll",
        }
    }

    /// The description written to the model description.
    pub const fn description(self) -> &'static str {
        match self {
            LogCategory::Events => "Model events: structural model built, equilibrium found",
            LogCategory::StatusWarning => "Messages accompanying fmi2Warning",
            LogCategory::StatusDiscard => "Messages accompanying fmi2Discard",
            LogCategory::StatusError => "Messages accompanying fmi2Error",
            LogCategory::All => "Verbose trace of every FMI call and internal step",
        }
    }

    /// Looks a category up by its model-description name.
    pub fn from_name(name: &str) -> Option<Self> {
        Self::ALL.into_iter().find(|c| c.name() == name)
    }

    /// This category's bit in a category mask.
    pub const fn bit(self) -> u8 {
        1 << (self as u8)
    }
}

/// Where the model sends log messages. The glue's implementation forwards to the host's
/// `fmi2CallbackLogger` with the instance name, filtered by `fmi2SetDebugLogging`.
///
/// Check [`Logger::enabled`] before formatting an expensive message: in the step path the
/// glue neither allocates nor formats anything unless the category is enabled.
pub trait Logger {
    /// Whether a message of this category would reach the host.
    fn enabled(&self, category: LogCategory) -> bool;
    /// Sends a message (dropped when the category is disabled).
    fn log(&mut self, category: LogCategory, message: &str);
}

/// A [`Logger`] that drops everything (for tests and for model code run outside an FMU).
#[derive(Clone, Copy, Debug, Default)]
pub struct NullLogger;

impl Logger for NullLogger {
    fn enabled(&self, _category: LogCategory) -> bool {
        false
    }
    fn log(&mut self, _category: LogCategory, _message: &str) {}
}

/// The experiment set up by `fmi2SetupExperiment` (FMI 2.0 section 2.1.6).
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct Experiment {
    /// `startTime` \[s\].
    pub start_time: f64,
    /// `stopTime` \[s\], if `stopTimeDefined`.
    pub stop_time: Option<f64>,
    /// The master's relative `tolerance`, if `toleranceDefined`.
    pub tolerance: Option<f64>,
}

impl Default for Experiment {
    fn default() -> Self {
        Self {
            start_time: 0.0,
            stop_time: None,
            tolerance: None,
        }
    }
}

/// A model that the FMI 2.0 Co-Simulation glue can drive.
///
/// # Life cycle (FMI 2.0 section 4.2.4)
///
/// 1. [`CoSimModel::new`] (in `fmi2Instantiate` and `fmi2Reset`): every variable at its
///    start value from the variable table.
/// 2. `set_*` of parameters and inputs (state *instantiated* and *initialization mode*).
/// 3. [`CoSimModel::enter_initialization`] (`fmi2EnterInitializationMode`).
/// 4. `get_*` may now be called: calculated parameters and outputs must be computed from the
///    current parameters and inputs on demand (hence `&mut self` on the getters, so a model
///    can evaluate lazily and cache).
/// 5. [`CoSimModel::exit_initialization`] (`fmi2ExitInitializationMode`): the model is built
///    (structure, modes, initial equilibrium). After this, only inputs (and tunable
///    parameters, of which there are none now) are set.
/// 6. [`CoSimModel::do_step`] per communication step, `set_*` of inputs and `get_*` between.
///
/// # Contracts
///
/// * **Failed setters change nothing.** When `set_*` returns `Err`, the model is exactly as
///   before the call.
/// * **Getters of settable variables never fail.** The glue reads the old value before a
///   multi-value `fmi2Set*` call and writes it back if a later element is rejected, so that
///   a failed call leaves the instance untouched.
/// * **Transactional steps.** If [`CoSimModel::TRANSACTIONAL_STEP`] is `true`, a `do_step`
///   that returns `Err` must leave `self` exactly as it was before the call (the model
///   computes into scratch space and commits at the end). The glue then adds no copy to the
///   step path. If it is `false`, the glue keeps a backup copy, refreshed with
///   [`Clone::clone_from`] before every step (no allocation once the backup exists, but a
///   copy of the whole model per step), and swaps it back on failure.
/// * **Cheap `Clone`.** `Clone` is used by `fmi2GetFMUstate`/`fmi2SetFMUstate` (and per step
///   if the step is not transactional): keep large immutable data (finite-element matrices,
///   mode shapes) behind `Arc`, and implement `clone_from` to reuse allocations.
/// * **Serialisation round trip.** `deserialize(serialize(m))` continues bitwise identically
///   to `m`. The glue wraps the bytes in its own versioned, checksummed container
///   ([`super::state`]); the model's bytes should still start with a version of their own.
/// * **No global state, no panics.** All state lives in `self`; errors are `Err`, not
///   panics. (The glue catches panics anyway, logs them and puts the instance in the error
///   state, but that is a bug.)
pub trait CoSimModel: Clone + Send + 'static {
    /// Whether [`CoSimModel::do_step`] leaves `self` unchanged when it fails (see above).
    const TRANSACTIONAL_STEP: bool;

    /// The model's identity, variable table, enumeration types, default experiment and
    /// documentation (everything of `modelDescription.xml` that is the model's).
    fn info() -> &'static ModelInfo;

    /// A new model with every variable at its start value.
    fn new() -> Self;

    /// Reads a `Real` variable.
    fn get_real(&mut self, vr: ValueReference) -> Result<f64, ModelError>;
    /// Writes a `Real` variable. The value is finite and within the declared min/max.
    fn set_real(&mut self, vr: ValueReference, value: f64) -> Result<(), ModelError>;
    /// Writes several `Real` variables of one `fmi2SetReal` call together (`value(i)` for
    /// `vrs[i]`, each checked as for [`CoSimModel::set_real`]), transactionally: on `Err`
    /// none of them changed. `None`: the model does not handle this set together, and the
    /// glue sets them one by one (undoing the earlier ones if one fails), which is the
    /// default. A model whose inputs cost work to apply (a new operating point) applies a
    /// set of inputs at once here.
    fn set_reals(
        &mut self,
        vrs: &[ValueReference],
        value: &dyn Fn(usize) -> f64,
    ) -> Option<Result<(), ModelError>> {
        let _ = (vrs, value);
        None
    }
    /// Reads an `Integer` or `Enumeration` variable.
    fn get_integer(&mut self, vr: ValueReference) -> Result<i32, ModelError>;
    /// Writes an `Integer` or `Enumeration` variable. The value is within the declared
    /// min/max, or one of the enumeration's items.
    fn set_integer(&mut self, vr: ValueReference, value: i32) -> Result<(), ModelError>;
    /// Reads a `Boolean` variable.
    fn get_boolean(&mut self, vr: ValueReference) -> Result<bool, ModelError>;
    /// Writes a `Boolean` variable.
    fn set_boolean(&mut self, vr: ValueReference, value: bool) -> Result<(), ModelError>;

    /// Reads a `String` variable. The default says there are none.
    fn get_string(&mut self, vr: ValueReference) -> Result<&str, ModelError> {
        Err(ModelError::error(format!(
            "value reference {vr} is not a String variable of this model"
        )))
    }
    /// Writes a `String` variable. The default says there are none.
    fn set_string(&mut self, vr: ValueReference, value: &str) -> Result<(), ModelError> {
        let _ = value;
        Err(ModelError::error(format!(
            "value reference {vr} is not a String variable of this model"
        )))
    }

    /// `fmi2GetDirectionalDerivative` / `fmi3GetDirectionalDerivative` (FMI 2.0 section
    /// 2.1.9, FMI 3.0 section 2.3.11): `out[i]` = Σ_j ∂unknowns[i]/∂knowns[j] · seed[j] at
    /// the current state, the state held. The glue has checked that every known is a Real
    /// input and every unknown a Real output, and that the lengths match. The default says
    /// the model provides none.
    fn directional_derivative(
        &mut self,
        unknowns: &[ValueReference],
        knowns: &[ValueReference],
        seed: &[f64],
        out: &mut [f64],
    ) -> Result<(), ModelError> {
        let _ = (unknowns, knowns, seed, out);
        Err(ModelError::error(
            "this model provides no directional derivatives",
        ))
    }

    /// `fmi2EnterInitializationMode`: the experiment is known; parameters may still change.
    fn enter_initialization(&mut self, experiment: &Experiment) -> Result<(), ModelError>;

    /// `fmi2ExitInitializationMode`: validate the parameter set as a whole, build the model
    /// and its initial state. On `Err` the glue puts the instance into the error state
    /// (only `fmi2Reset`/`fmi2FreeInstance` help), so this need not be transactional.
    fn exit_initialization(&mut self, log: &mut dyn Logger) -> Result<(), ModelError>;

    /// `fmi2DoStep`: advance from `t` to `t + h` (`h > 0`) with the inputs held. The model
    /// sub-steps internally as it needs. See the transactional contract above.
    fn do_step(&mut self, t: f64, h: f64, log: &mut dyn Logger) -> Result<(), ModelError>;

    /// Appends the complete model state to `out`.
    fn serialize(&self, out: &mut Vec<u8>);

    /// Rebuilds a model from the bytes written by [`CoSimModel::serialize`]. Malformed bytes
    /// are an `Err`, never a panic.
    fn deserialize(bytes: &[u8]) -> Result<Self, ModelError>;
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn log_category_names_round_trip_and_bits_are_distinct() {
        let mut mask = 0u8;
        for c in LogCategory::ALL {
            assert_eq!(LogCategory::from_name(c.name()), Some(c));
            assert_eq!(c.c_name().to_str().ok(), Some(c.name()));
            assert_eq!(mask & c.bit(), 0);
            mask |= c.bit();
        }
        assert_eq!(LogCategory::from_name("logNothing"), None);
    }

    #[test]
    fn model_error_constructors() {
        let e = ModelError::discard("x");
        assert_eq!(e.severity, Severity::Discard);
        assert_eq!(e.to_string(), "x");
        assert_eq!(ModelError::error("y").severity, Severity::Error);
    }
}
